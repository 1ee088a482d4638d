"""Design of experiments and sensitivity measures.

References: the defining stratification of a Latin hypercube (one point per stratum, in ``x`` or
``log x``) and of a base-2 Sobol' net; the closed-form Sobol' indices of the Ishigami function
(Ishigami & Homma 1990; Saltelli et al. 2008, sect. 4.6) with ``a = 7, b = 0.1``; hand computations of
the percentage reduction and the elasticity.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from surrogates.doe import latin_hypercube, sobol_sample
from surrogates.errors import SurrogateError
from surrogates.sensitivity import (
    SobolResult,
    elasticity,
    model_elasticity,
    percentage_reduction,
    sobol_indices,
)

BOUNDS = [(-2.0, 3.0), (10.0, 20.0), (0.5, 0.75)]
SAMPLERS = [latin_hypercube, sobol_sample]


# ---- DOE -------------------------------------------------------------------------------------


@pytest.mark.parametrize("sampler", SAMPLERS, ids=lambda s: s.__name__)
def test_samples_inside_bounds_and_reproducible(sampler):
    x = sampler(BOUNDS, 37, seed=5)
    assert x.shape == (37, 3)
    low, high = np.array(BOUNDS).T
    assert np.all(x >= low) and np.all(x <= high)
    np.testing.assert_array_equal(sampler(BOUNDS, 37, seed=5), x)
    assert not np.allclose(sampler(BOUNDS, 37, seed=6), x)


def test_lhs_one_point_per_stratum():
    n = 50
    x = latin_hypercube(BOUNDS, n, seed=1)
    for j, (lo, hi) in enumerate(BOUNDS):
        strata = np.floor((x[:, j] - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n)), j


def test_lhs_log_strata_equal_in_log_space():
    n = 40
    bounds = [(1e-3, 10.0), (2.0, 5.0)]
    x = latin_hypercube(bounds, n, seed=3, log=[True, False])
    lo, hi = bounds[0]
    strata = np.floor((np.log(x[:, 0]) - math.log(lo)) / (math.log(hi) - math.log(lo)) * n).astype(int)
    assert sorted(strata) == list(range(n))
    lin = np.floor((x[:, 1] - 2.0) / 3.0 * n).astype(int)
    assert sorted(lin) == list(range(n))
    # the linear strata of the log variable are far from one per stratum: most points lie low
    assert np.mean(x[:, 0] < 1.0) > 0.7
    assert np.all((x[:, 0] >= lo) & (x[:, 0] <= hi))
    both = latin_hypercube(bounds, n, seed=3, log=True)
    assert np.all((both[:, 1] >= 2.0) & (both[:, 1] <= 5.0))


def test_sobol_balance_power_of_two():
    n = 64
    x = sobol_sample(BOUNDS, n, seed=2)
    u = (x - np.array(BOUNDS)[:, 0]) / np.ptp(np.array(BOUNDS), axis=1)
    for j in range(3):
        for level in (2, 8, 64):  # every dyadic interval holds n/level points
            counts = np.bincount(np.floor(u[:, j] * level).astype(int), minlength=level)
            assert np.all(counts == n // level), (j, level)
    # dimensions 1 and 2 form a (0, m, 2)-net: every 1/8 × 1/8 elementary box holds one point
    cells = np.floor(u[:, 0] * 8).astype(int) * 8 + np.floor(u[:, 1] * 8).astype(int)
    assert sorted(cells) == list(range(64))


def test_sobol_non_power_of_two_is_warning_free_prefix():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        x = sobol_sample(BOUNDS, 20, seed=9)
        full = sobol_sample(BOUNDS, 32, seed=9)
    np.testing.assert_array_equal(x, full[:20])


@pytest.mark.parametrize("sampler", SAMPLERS, ids=lambda s: s.__name__)
def test_dict_bounds_return_names(sampler):
    x, names = sampler({"k1": (1.0, 2.0), "m2": (3.0, 4.0)}, 8, seed=0)
    assert names == ["k1", "m2"] and x.shape == (8, 2)
    np.testing.assert_array_equal(x, sampler([(1.0, 2.0), (3.0, 4.0)], 8, seed=0))


@pytest.mark.parametrize("sampler", SAMPLERS, ids=lambda s: s.__name__)
def test_doe_errors(sampler):
    with pytest.raises(SurrogateError, match=r"bounds\[1\].*low < high"):
        sampler([(0.0, 1.0), (2.0, 2.0)], 4, seed=0)
    with pytest.raises(SurrogateError, match=r"bounds\[0\].*finite"):
        sampler([(0.0, np.inf)], 4, seed=0)
    with pytest.raises(SurrogateError, match=r"bounds\['a'\].*finite"):
        sampler({"a": (np.nan, 1.0)}, 4, seed=0)
    with pytest.raises(SurrogateError, match="n = 0"):
        sampler(BOUNDS, 0, seed=0)
    with pytest.raises(SurrogateError, match="n = 2.5"):
        sampler(BOUNDS, 2.5, seed=0)
    with pytest.raises(SurrogateError, match=r"bounds\[0\].*low > 0"):
        sampler(BOUNDS, 4, seed=0, log=True)
    with pytest.raises(SurrogateError, match=r"bounds\[0\].*low > 0"):
        sampler([(0.0, 1.0), (1.0, 2.0)], 4, seed=0, log=[True, False])
    with pytest.raises(SurrogateError, match="log"):
        sampler(BOUNDS, 4, seed=0, log=[True])
    with pytest.raises(SurrogateError, match="seed"):
        sampler(BOUNDS, 4, seed=None)
    with pytest.raises(SurrogateError, match="bounds"):
        sampler([], 4, seed=0)
    with pytest.raises(SurrogateError, match="pair"):
        sampler([(0.0, 1.0, 2.0)], 4, seed=0)


# ---- Sobol' indices ---------------------------------------------------------------------------

A, B = 7.0, 0.1


def ishigami(X):
    return np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])


def ishigami_indices():
    """Closed forms: V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = 8b²π⁸/225."""
    pi4, pi8 = math.pi**4, math.pi**8
    v = A**2 / 8 + B * pi4 / 5 + B**2 * pi8 / 18 + 0.5
    v1, v2, v3 = 0.5 * (1 + B * pi4 / 5) ** 2, A**2 / 8, 0.0
    v13 = 8 * B**2 * pi8 / 225
    return np.array([v1, v2, v3]) / v, np.array([v1 + v13, v2, v3 + v13]) / v


@pytest.fixture(scope="module")
def ishigami_result():
    return sobol_indices(ishigami, [(-math.pi, math.pi)] * 3, 2**13, seed=2024)


def test_ishigami_closed_forms():
    s1, st = ishigami_indices()
    np.testing.assert_allclose(s1, [0.3139, 0.4424, 0.0], atol=5e-5)
    np.testing.assert_allclose(st, [0.5576, 0.4424, 0.2437], atol=5e-5)


def test_ishigami_sobol_indices(ishigami_result):
    r = ishigami_result
    s1, st = ishigami_indices()
    assert isinstance(r, SobolResult)
    assert r.names == ("x1", "x2", "x3")
    assert r.n_evaluations == 2**13 * 5
    np.testing.assert_allclose(r.S1, s1, atol=0.02)
    np.testing.assert_allclose(r.ST, st, atol=0.02)


def test_ishigami_bootstrap_covers_truth(ishigami_result):
    r = ishigami_result
    s1, st = ishigami_indices()
    assert np.all(r.S1_conf > 0) and np.all(r.ST_conf > 0)
    assert np.all(np.abs(r.S1 - s1) <= r.S1_conf)
    assert np.all(np.abs(r.ST - st) <= r.ST_conf)
    assert np.all(r.S1_conf < 0.05) and np.all(r.ST_conf < 0.05)


def test_sobol_counts_reproducible_and_names():
    calls = []

    def func(x):
        calls.append(x.shape)
        return x[:, 0] + 2.0 * x[:, 1]

    r = sobol_indices(func, {"p": (0.0, 1.0), "q": (0.0, 1.0)}, 256, seed=1, n_bootstrap=50)
    assert calls == [(256 * 4, 2)] and r.n_evaluations == 1024
    assert r.names == ("p", "q")
    # additive linear model: S1 = ST = (1, 4)/5
    np.testing.assert_allclose(r.S1, [0.2, 0.8], atol=0.02)
    np.testing.assert_allclose(r.ST, [0.2, 0.8], atol=0.02)
    again = sobol_indices(func, {"p": (0.0, 1.0), "q": (0.0, 1.0)}, 256, seed=1, n_bootstrap=50)
    np.testing.assert_array_equal(again.S1, r.S1)
    np.testing.assert_array_equal(again.ST_conf, r.ST_conf)
    other = sobol_indices(func, {"p": (0.0, 1.0), "q": (0.0, 1.0)}, 256, seed=2, n_bootstrap=50)
    assert not np.array_equal(other.S1, r.S1)
    assert set(r.as_dict()) == {"p", "q"}
    with pytest.raises(AttributeError):
        r.S1 = None


def test_sobol_errors():
    box = [(0.0, 1.0)] * 2
    with pytest.raises(SurrogateError, match="shape"):
        sobol_indices(lambda x: x, box, 16, seed=0)
    with pytest.raises(SurrogateError, match="non-finite"):
        sobol_indices(lambda x: np.full(x.shape[0], np.nan), box, 16, seed=0)
    with pytest.raises(SurrogateError, match="constant"):
        sobol_indices(lambda x: np.ones(x.shape[0]), box, 16, seed=0)
    with pytest.raises(SurrogateError, match="n = 1"):
        sobol_indices(lambda x: x[:, 0], box, 1, seed=0)
    with pytest.raises(SurrogateError, match="conf"):
        sobol_indices(lambda x: x[:, 0], box, 16, seed=0, conf=1.0)
    with pytest.raises(SurrogateError, match="n_bootstrap"):
        sobol_indices(lambda x: x[:, 0], box, 16, seed=0, n_bootstrap=1)
    with pytest.raises(SurrogateError, match="low < high"):
        sobol_indices(lambda x: x[:, 0], [(1.0, 0.0)], 16, seed=0)


# ---- percentage reduction and elasticity ------------------------------------------------------


def test_percentage_reduction_by_hand():
    x, r = percentage_reduction([3.0, 1.0, 2.0, 4.0], [7.0, 10.0, 8.0, 12.0])
    np.testing.assert_array_equal(x, [1.0, 2.0, 3.0, 4.0])
    # 100·(10 − y)/10 for y = 10, 8, 7, 12
    np.testing.assert_allclose(r, [0.0, 20.0, 30.0, -20.0], rtol=1e-15)
    _, neg = percentage_reduction([0.0, 1.0], [-4.0, -3.0])
    np.testing.assert_allclose(neg, [0.0, 25.0])  # 100·(−4 − (−3))/(−4)


def test_percentage_reduction_errors():
    with pytest.raises(SurrogateError, match="lengths 2 and 3"):
        percentage_reduction([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(SurrogateError, match="y\\(x_low\\) = 0"):
        percentage_reduction([2.0, 1.0], [1.0, 0.0])
    with pytest.raises(SurrogateError, match="finite"):
        percentage_reduction([1.0, np.nan], [1.0, 2.0])
    with pytest.raises(SurrogateError, match="empty"):
        percentage_reduction([], [])


def test_elasticity_by_hand():
    # y = 3·x² has elasticity 2 everywhere; y = 5·x⁻¹ has −1
    x = np.array([0.5, 1.0, 4.0])
    np.testing.assert_allclose(elasticity(x, 3 * x**2, 6 * x), [2.0, 2.0, 2.0], rtol=1e-15)
    np.testing.assert_allclose(elasticity(x, 5 / x, -5 / x**2), [-1.0, -1.0, -1.0], rtol=1e-15)
    assert elasticity(2.0, 8.0, 3.0) == pytest.approx(0.75)  # (2/8)·3
    with pytest.raises(SurrogateError, match="y != 0"):
        elasticity([1.0, 2.0], [1.0, 0.0], [1.0, 1.0])
    with pytest.raises(SurrogateError, match="broadcast"):
        elasticity([1.0, 2.0], [1.0, 2.0, 3.0], 1.0)
    with pytest.raises(SurrogateError, match="dydx"):
        elasticity(1.0, 1.0, np.inf)


def test_model_elasticity_duck_typed():
    class Power:
        def predict(self, x):
            return 2.0 * np.asarray(x) ** 1.5

        def derivative(self, x):
            return 3.0 * np.asarray(x) ** 0.5

    np.testing.assert_allclose(model_elasticity(Power(), [0.3, 2.0]), [1.5, 1.5], rtol=1e-14)

    class NoDerivative:
        def predict(self, x):
            return x

    with pytest.raises(SurrogateError, match="derivative"):
        model_elasticity(NoDerivative(), [1.0])
