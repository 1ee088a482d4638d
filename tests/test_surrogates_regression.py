"""Regression surrogates of the paper's damping-effect forms (Tang 2020, sect. IV.C, eqs 30–34).

References, independent of the implementation: the model formulas re-typed here; the closed-form ordinary
least squares line with its standard errors and correlation, RSS/TSS/R²/MSR typed in by hand (eqs 32–34);
``cov = MSR·(JᵀJ)⁻¹`` with a central finite-difference Jacobian in the paper's coefficients; central finite
differences for the slope and the elasticity; Student's t quantile from scipy for the interval coverage;
the AICc formula re-typed here. The coverage study counts, per coefficient, how often the 95 % interval
``coef ± t_{0.975, dof}·stderr`` holds the true value over 300 seeded replicates: it must lie in 88–99 %.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings

import numpy as np
import pytest
from scipy.stats import t as student_t

from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning, SurrogateError
from surrogates.regression import (
    CORRELATION_LIMIT,
    MODELS,
    RELATIVE_STDERR_LIMIT,
    TAU_SPAN_LIMIT,
    ExponentialDecay,
    ExponentialLinear,
    Linear,
    ModelSelection,
    aicc,
    model_from_json,
    select_model,
)

# ------------------------------------------------------------------------------ re-typed model forms


def decay(x, y0, A1, tau1):
    """Tang 2020, eq 30."""
    return y0 + A1 * np.exp(-x / tau1)


def explin(x, p1, p2, p3, p4):
    """Tang 2020, eq 31."""
    return p1 * np.exp(-x / p2) + p3 + p4 * x


def line(x, a, b):
    return a + b * x


FORMS = {ExponentialDecay: decay, ExponentialLinear: explin, Linear: line}

# Well-posed cases with the paper's ranges: eq 30 over the damping ratio ξ ∈ [0.03, 0.2] (a maximum
# acceleration of ≈39 g at ξ = 0.03 falling towards ≈31 g, τ inside the range), eq 31 over the relative
# damping z ∈ [10, 25], a line over z. Noise: a few % of the response range (sd below).
CASES = {
    ExponentialDecay: (np.linspace(0.03, 0.2, 15), (31.0, 14.6, 0.05), 0.02),
    ExponentialLinear: (np.linspace(10.0, 25.0, 16), (56.0, 3.0, 1.0, 0.1), 0.02),
    Linear: (np.linspace(10.0, 25.0, 12), (2.0, -0.05), 0.03),
}


def noisy(cls, seed, rel_noise=None):
    x, truth, rel = CASES[cls]
    y_true = FORMS[cls](x, *truth)
    sd = (rel if rel_noise is None else rel_noise) * np.ptp(y_true)
    return x, y_true + np.random.default_rng(seed).normal(0.0, sd, x.size), np.array(truth)


MODEL_CLASSES = [ExponentialDecay, ExponentialLinear, Linear]


# ------------------------------------------------------------------------------ coefficient recovery


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_noise_free_data_recover_the_coefficients(cls):
    x, truth, _ = CASES[cls]
    m = cls.fit(x, FORMS[cls](x, *truth))
    np.testing.assert_allclose(m.coefficients, truth, rtol=1e-7)
    assert list(m.params) == list(cls.param_names)
    assert m.r2 == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_noisy_data_recover_the_coefficients_within_their_standard_errors(cls):
    x, y, truth = noisy(cls, seed=11)
    m = cls.fit(x, y)
    se = np.array(list(m.stderr.values()))
    assert np.all(np.abs(np.array(m.coefficients) - truth) <= 4.0 * se)
    assert np.all(se / np.abs(truth) < 0.25)  # informative, not just consistent
    assert m.identifiable and m.flags == []
    assert m.r2 > 0.95
    assert (m.n, m.dof) == (x.size, x.size - len(truth))
    assert m.domain == (x.min(), x.max())


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_95_percent_intervals_cover_the_truth_in_88_to_99_percent_of_replicates(cls):
    replicates = 300
    hits = np.zeros(len(CASES[cls][1]))
    for seed in range(replicates):
        x, y, truth = noisy(cls, seed=1000 + seed)
        m = cls.fit(x, y)
        q = student_t.ppf(0.975, x.size - truth.size)
        se = np.array(list(m.stderr.values()))
        hits += np.abs(np.array(m.coefficients) - truth) <= q * se
    coverage = hits / replicates
    assert np.all((coverage >= 0.88) & (coverage <= 0.99)), dict(zip(cls.param_names, coverage))


def test_conf_int_is_coef_plus_minus_t_stderr():
    x, y, _ = noisy(ExponentialDecay, seed=3)
    m = ExponentialDecay.fit(x, y)
    q = student_t.ppf(0.95, m.dof)  # 90 % two-sided
    for k, (lo, hi) in m.conf_int(0.90).items():
        assert lo == pytest.approx(m.params[k] - q * m.stderr[k], rel=1e-12)
        assert hi == pytest.approx(m.params[k] + q * m.stderr[k], rel=1e-12)
    with pytest.raises(SurrogateError, match="level"):
        m.conf_int(95)


# ---------------------------------------------------------------------------- eqs 32–34 by hand


def test_linear_fit_statistics_against_hand_computed_ols():
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    y = np.array([2.1, 3.9, 6.2, 7.8, 10.1])
    # by hand: x̄ = 3, ȳ = 6.02, Sxx = 10, Sxy = 19.9 → b = 1.99, a = ȳ − b·x̄ = 0.05;
    # fitted 2.04, 4.03, 6.02, 8.01, 10.00 → residuals 0.06, −0.13, 0.18, −0.21, 0.10
    a, b = 0.05, 1.99
    rss = 0.06**2 + 0.13**2 + 0.18**2 + 0.21**2 + 0.10**2  # = 0.107 (eq 33)
    tss = 3.92**2 + 2.12**2 + 0.18**2 + 1.78**2 + 4.08**2  # = 39.708
    msr = rss / (5 - 2)  # eq 34
    m = Linear.fit(x, y)
    assert m.params["a"] == pytest.approx(a, rel=1e-10)
    assert m.params["b"] == pytest.approx(b, rel=1e-12)
    assert m.rss == pytest.approx(0.107, rel=1e-10) and rss == pytest.approx(0.107, rel=1e-12)
    assert m.tss == pytest.approx(tss, rel=1e-12)
    assert m.r2 == pytest.approx(1.0 - 0.107 / 39.708, rel=1e-12)  # eq 32
    assert m.msr == pytest.approx(msr, rel=1e-10)
    assert m.dof == 3
    # OLS: se(b) = sqrt(MSR/Sxx), se(a) = sqrt(MSR·(1/n + x̄²/Sxx)), corr(a, b) = −x̄/sqrt(Sxx/n + x̄²)
    assert m.stderr["b"] == pytest.approx(math.sqrt(msr / 10.0), rel=1e-10)
    assert m.stderr["a"] == pytest.approx(math.sqrt(msr * (1 / 5 + 9 / 10)), rel=1e-10)
    assert m.corr[0, 1] == pytest.approx(-3.0 / math.sqrt(2.0 + 9.0), rel=1e-10)
    assert m.corr[1, 0] == m.corr[0, 1] and m.corr[0, 0] == 1.0


def _fd_jacobian(f, x, coef, rel=1e-6):
    cols = []
    for i, c in enumerate(coef):
        h = rel * abs(c)
        up, dn = list(coef), list(coef)
        up[i], dn[i] = c + h, c - h
        cols.append((f(x, *up) - f(x, *dn)) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize("cls", [ExponentialDecay, ExponentialLinear], ids=lambda c: c.name)
def test_nonlinear_statistics_and_covariance_from_a_finite_difference_jacobian(cls):
    x, y, _ = noisy(cls, seed=5)
    m = cls.fit(x, y)
    c = m.coefficients
    resid = FORMS[cls](x, *c) - y
    rss = float(resid @ resid)
    tss = float(np.sum((y - y.mean()) ** 2))
    assert m.rss == pytest.approx(rss, rel=1e-12)
    assert m.r2 == pytest.approx(1 - rss / tss, rel=1e-12)
    assert m.msr == pytest.approx(rss / (x.size - len(c)), rel=1e-12)
    j = _fd_jacobian(FORMS[cls], x, c)
    cov = rss / (x.size - len(c)) * np.linalg.inv(j.T @ j)
    np.testing.assert_allclose(list(m.stderr.values()), np.sqrt(np.diag(cov)), rtol=1e-5)
    sd = np.sqrt(np.diag(cov))
    np.testing.assert_allclose(m.corr, cov / np.outer(sd, sd), atol=1e-6)


# ------------------------------------------------------------------------- derivative, elasticity


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_derivative_and_elasticity_against_central_differences(cls):
    x, y, _ = noisy(cls, seed=7)
    m = cls.fit(x, y)
    lo, hi = m.domain
    h = 1e-3 * (hi - lo)
    xs = np.linspace(lo + 2 * h, hi - 2 * h, 9)

    def central(step):
        return (m.predict(xs + step) - m.predict(xs - step)) / (2 * step)

    fd = (4 * central(h / 2) - central(h)) / 3  # Richardson: O(h⁴), exact enough where dy/dx crosses 0
    np.testing.assert_allclose(m.derivative(xs), fd, rtol=1e-6)
    np.testing.assert_allclose(m.elasticity(xs), xs / m.predict(xs) * fd, rtol=1e-6)
    assert isinstance(m.derivative(float(xs[3])), float)


# ------------------------------------------------------------------- automatic starting values


@pytest.mark.parametrize("y_scale", [1e-2, 10.0, 1e5])
@pytest.mark.parametrize("x_range", [(0.03, 0.2), (10.0, 25.0)], ids=["xi", "z"])
@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_fits_need_no_starting_values_on_any_scale(cls, x_range, y_scale):
    lo, hi = x_range
    span = hi - lo
    x = np.linspace(lo, hi, 14)
    truth = {  # shapes in units of the span, amplitudes in units of y_scale
        ExponentialDecay: (y_scale, 2 * y_scale * math.exp(lo / (0.25 * span)), 0.25 * span),
        ExponentialLinear: (2 * y_scale * math.exp(lo / (0.2 * span)), 0.2 * span, y_scale, 0.5 * y_scale / span),
        Linear: (y_scale, -0.5 * y_scale / span),
    }[cls]
    y_true = FORMS[cls](x, *truth)
    y = y_true + np.random.default_rng(2).normal(0.0, 0.005 * np.ptp(y_true), x.size)
    m = cls.fit(x, y)
    rss_truth = float(np.sum((y_true - y) ** 2))
    assert m.rss <= rss_truth * (1 + 1e-9)  # reached (at least) the least-squares optimum near the truth
    se = np.array(list(m.stderr.values()))
    assert np.all(np.abs(np.array(m.coefficients) - truth) <= 5.0 * se)
    assert m.identifiable, m.flags
    assert m.r2 > 0.999


# ----------------------------------------------------------------------------- identifiability


@pytest.mark.parametrize("seed", range(5))
def test_nearly_linear_exponential_is_flagged_not_identifiable(seed):
    # τ = 1000 × span: over [0.03, 0.2] the exponential is a straight line plus a curvature far below the noise
    x = np.linspace(0.03, 0.2, 15)
    y_true = decay(x, 1.0, 50.0, 1000 * 0.17)
    y = y_true + np.random.default_rng(seed).normal(0.0, 0.005 * np.ptp(y_true), x.size)
    m = ExponentialDecay.fit(x, y)
    assert not m.identifiable
    assert m.flags and all(isinstance(f, str) and f for f in m.flags)
    s = m.summary()
    assert s["status"] == "not identifiable" and s["identifiable"] is False
    assert s["coefficients"] == {"y0": None, "A1": None, "tau1": None}
    assert s["reason"] == "; ".join(m.flags)
    assert any(w in s["reason"] for w in ("nearly linear", "relative standard error", "corr(", "rank-deficient"))
    # the curve itself is still a faithful surrogate within the domain
    assert np.max(np.abs(m.predict(x) - y_true)) < 4 * 0.005 * np.ptp(y_true)


def test_tau_far_beyond_the_span_is_flagged_with_its_reason():
    x = np.linspace(0.0, 1.0, 12)
    m = ExponentialDecay.fit(x, decay(x, 1.0, 5e3, 1e4))  # exact data, τ = 1e4 × span
    assert any("nearly linear" in f and f"{TAU_SPAN_LIMIT:g}" in f for f in m.flags), m.flags


def test_well_posed_exponential_is_identifiable_and_summary_reports_coefficients():
    x, y, truth = noisy(ExponentialDecay, seed=4)
    m = ExponentialDecay.fit(x, y)
    assert m.identifiable and m.flags == []
    s = m.summary()
    assert s["status"] == "ok" and s["reason"] is None
    assert s["reference"] == "Tang 2020, eq 30"
    for k in ("y0", "A1", "tau1"):
        assert s["coefficients"][k]["value"] == m.params[k]
        assert s["coefficients"][k]["stderr"] == m.stderr[k]
    assert s["coefficients"]["tau1"]["rel_stderr"] < RELATIVE_STDERR_LIMIT
    assert (s["r2"], s["rss"], s["msr"], s["dof"]) == (m.r2, m.rss, m.msr, m.dof)


def test_identifiability_ignores_the_correlation_created_by_extrapolating_a1_to_x_zero():
    # z ∈ [10, 25] with τ = 1: A1 is the amplitude at x = 0, e^10 times the one seen in the data, so
    # corr(A1, tau1) in the paper's coefficients is ≈ −1, yet the curve is sharply determined.
    x = np.linspace(10.0, 25.0, 15)
    y_true = decay(x, 1.0, 2.0 * math.exp(10.0), 1.0)
    y = y_true + np.random.default_rng(0).normal(0.0, 0.01 * np.ptp(y_true), x.size)
    m = ExponentialDecay.fit(x, y)
    assert abs(m.corr[1, 2]) > CORRELATION_LIMIT
    assert m.identifiable, m.flags
    assert m.stderr["tau1"] / m.params["tau1"] < 0.1


def test_too_few_distinct_x_and_first_sample_spikes_are_flagged():
    m = ExponentialDecay.fit([0.0, 0.0, 0.0, 1.0, 1.0, 1.0], [2.0, 2.1, 1.9, 1.0, 1.1, 0.9])
    assert any("2 distinct x" in f for f in m.flags)
    x = np.linspace(10.0, 25.0, 12)
    y = 1.0 + 0.01 * x
    y[0] += 5.0  # only the first sample departs from a line: an exponential dying out within one sample
    for cls in (ExponentialDecay, ExponentialLinear):
        m = cls.fit(x, y)  # no overflow of the paper's amplitude at x = 0: the decay length is bounded
        assert not m.identifiable and any("first sample" in f for f in m.flags)
        assert all(math.isfinite(v) for v in m.coefficients)


# -------------------------------------------------------------------------- JSON, CasADi, domain


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_json_round_trip_is_exact(cls):
    x, y, _ = noisy(cls, seed=9)
    m = cls.fit(x, y)
    text = m.to_json()
    record = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    assert record["model"] == cls.name
    for back in (cls.from_json(text), model_from_json(text)):
        assert type(back) is cls
        assert back.params == m.params and back.stderr == m.stderr and back.flags == m.flags
        assert (back.n, back.rss, back.domain) == (m.n, m.rss, m.domain)
        xs = np.linspace(*m.domain, 23)
        assert np.array_equal(back.predict(xs), m.predict(xs))
        assert np.array_equal(back.corr, m.corr)
        assert back == m


def test_json_round_trip_keeps_undefined_standard_errors_and_flags():
    m = ExponentialDecay.fit([0.0, 0.0, 0.0, 1.0, 1.0, 1.0], [2.0, 2.1, 1.9, 1.0, 1.1, 0.9])
    back = model_from_json(m.to_json())
    assert back.flags == m.flags and not back.identifiable
    for k in m.param_names:
        a, b = m.stderr[k], back.stderr[k]
        assert a == b or (math.isnan(a) and math.isnan(b))


def test_json_errors_name_the_problem():
    text = Linear.fit([0.0, 1.0, 2.0], [1.0, 2.0, 2.9]).to_json()
    with pytest.raises(SurrogateError, match="'Linear'.*model_from_json"):
        ExponentialDecay.from_json(text)
    bad = json.loads(text)
    bad["model"] = "Quadratic"
    with pytest.raises(SurrogateError, match="Quadratic"):
        model_from_json(json.dumps(bad))
    with pytest.raises(SurrogateError, match="not JSON"):
        model_from_json("{not json")


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_casadi_expression_equals_predict_and_derivative(cls):
    import casadi as ca

    x, y, _ = noisy(cls, seed=13)
    m = cls.fit(x, y)
    xs = np.linspace(*m.domain, 7)
    for sym in (ca.SX.sym("x"), ca.MX.sym("x")):
        expr = m.casadi(sym)
        f = ca.Function("f", [sym], [expr, ca.jacobian(expr, sym)])
        val = np.array([float(f(v)[0]) for v in xs])
        slope = np.array([float(f(v)[1]) for v in xs])
        np.testing.assert_allclose(val, m.predict(xs), rtol=1e-13)
        np.testing.assert_allclose(slope, m.derivative(xs), rtol=1e-12, atol=1e-14 * np.max(np.abs(slope)))


def test_domain_mask_warning_and_strict_error():
    x, y, _ = noisy(ExponentialDecay, seed=1)
    m = ExponentialDecay.fit(x, y)
    lo, hi = m.domain
    probe = np.array([lo - 0.01, lo, 0.5 * (lo + hi), hi, hi + 0.01])
    assert m.in_domain(probe).tolist() == [False, True, True, True, False]
    assert m.in_domain(hi * (1 + 1e-15))  # rounding at the ends is tolerated
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m.predict(probe[1:4])
        m.predict(probe[1:4], strict=True)
        m.derivative(probe[1:4])
    with pytest.warns(SurrogateDomainWarning, match="outside the validity domain"):
        out = m.predict(probe)
    assert np.all(np.isfinite(out)) and out.shape == (5,)
    with pytest.warns(SurrogateDomainWarning):
        m.derivative(hi + 1.0)
    with pytest.raises(SurrogateDomainError, match="outside the validity domain"):
        m.predict(probe, strict=True)
    assert issubclass(SurrogateDomainError, SurrogateError) and issubclass(SurrogateError, ValueError)
    with pytest.raises(SurrogateError, match="finite"):
        m.predict([lo, math.nan])


def test_fitted_models_are_frozen():
    m = Linear.fit([0.0, 1.0, 2.0], [1.0, 2.0, 2.9])
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.rss = 0.0
    m.params["a"] = 99.0  # a copy
    assert m.params["a"] != 99.0


# ------------------------------------------------------------------------------------ select_model


def _aicc_by_hand(rss, n, p):
    k = p + 1
    return n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)


@pytest.mark.parametrize(
    "name, x, truth, rel",
    [
        ("ExponentialDecay", np.linspace(0.03, 0.2, 15), (31.0, 14.6, 0.05), 0.01),
        ("ExponentialLinear", np.linspace(10.0, 25.0, 16), (56.0, 3.0, 1.0, 0.1), 0.01),
        ("Linear", np.linspace(10.0, 25.0, 12), (2.0, -0.05), 0.02),
    ],
)
def test_select_model_picks_the_true_form_and_says_why(name, x, truth, rel):
    f = {"ExponentialDecay": decay, "ExponentialLinear": explin, "Linear": line}[name]
    y_true = f(x, *truth)
    y = y_true + np.random.default_rng(21).normal(0.0, rel * np.ptp(y_true), x.size)
    sel = select_model(x, y)
    assert isinstance(sel, ModelSelection)
    assert sel.winner_name == name and type(sel.winner) is MODELS[name]
    assert sel.reason.startswith(f"{name}: lowest AICc (") and "LOO-RMSE" in sel.reason
    assert "\n" not in sel.reason and sel.cv == "LOO"
    table = sel.table
    assert [r["model"] for r in table][0] == name and len(table) == 3
    for r in table:
        assert r["status"] == "fitted"
        assert r["aicc"] == pytest.approx(_aicc_by_hand(r["rss"], x.size, r["p"]), rel=1e-12)
        assert r["cv_rmse"] > 0
    assert [r["aicc"] for r in table] == sorted(r["aicc"] for r in table)
    assert table[0]["delta_aicc"] == 0.0
    # the LOO RMSE is the refit-without-the-point error, re-computed here for the winner
    pred = []
    for i in range(x.size):
        keep = np.arange(x.size) != i
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SurrogateDomainWarning)
            pred.append(MODELS[name].fit(x[keep], y[keep]).predict(x[i]))
    assert table[0]["cv_rmse"] == pytest.approx(math.sqrt(np.mean((np.array(pred) - y) ** 2)), rel=1e-9)


def test_select_model_minimum_points_and_cross_validation_rules():
    x = np.linspace(0.03, 0.2, 9)
    y = decay(x, 31.0, 14.6, 0.05) + np.random.default_rng(0).normal(0.0, 0.1, x.size)
    sel = select_model(x, y)  # n = 9 < 10: no cross-validation by default
    assert sel.cv is None and "RMSE" not in sel.reason
    assert all(r["cv_rmse"] is None for r in sel.table)
    assert select_model(x, y, cv=3).cv == "3-fold"
    assert select_model(x, y, cv="loo").table[0]["cv_rmse"] > 0
    # minimum n = p + 3: ExponentialLinear 7, ExponentialDecay 6, Linear 5
    assert (ExponentialLinear.min_points(), ExponentialDecay.min_points(), Linear.min_points()) == (7, 6, 5)
    status = {r["model"]: r["status"] for r in select_model(x[:6], y[:6]).table}
    assert status == {"ExponentialDecay": "fitted", "Linear": "fitted", "ExponentialLinear": "skipped"}
    sel = select_model(x[:5], y[:5])
    assert sel.winner_name == "Linear" and sel.reason.startswith("Linear: only candidate fitted")
    skipped = [r for r in sel.table if r["status"] == "skipped"]
    assert len(skipped) == 2 and all("points needed" in r["note"] for r in skipped)
    with pytest.raises(SurrogateError, match="n = 4"):
        select_model(x[:4], y[:4])
    with pytest.raises(SurrogateError, match="cv"):
        select_model(x, y, cv=1)


def test_select_model_rejects_unknown_names():
    x = np.linspace(0.0, 1.0, 8)
    with pytest.raises(SurrogateError, match="'Quadratic'"):
        select_model(x, x, candidates=("Linear", "Quadratic"))
    with pytest.raises(SurrogateError, match="candidates"):
        select_model(x, x, candidates=())


def test_aicc_formula_and_its_domain():
    assert aicc(0.5, 12, 3) == pytest.approx(_aicc_by_hand(0.5, 12, 3), rel=1e-15)
    with pytest.raises(SurrogateError, match="n = 5"):
        aicc(0.5, 5, 3)


# -------------------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("cls", MODEL_CLASSES, ids=lambda c: c.name)
def test_bad_input_is_rejected_with_the_argument_named(cls):
    p = len(cls.param_names)
    x = np.linspace(0.0, 1.0, 8)
    y = 1.0 + x
    with pytest.raises(SurrogateError, match=r"len\(x\) = 8, len\(y\) = 7"):
        cls.fit(x, y[:-1])
    with pytest.raises(SurrogateError, match=rf"n = {p} .*p = {p}"):
        cls.fit(x[:p], y[:p])
    for bad in (math.nan, math.inf, -math.inf):
        xb = x.copy()
        xb[3] = bad
        with pytest.raises(SurrogateError, match=r"x\[3\] = "):
            cls.fit(xb, y)
        yb = y.copy()
        yb[5] = bad
        with pytest.raises(SurrogateError, match=r"y\[5\] = "):
            cls.fit(x, yb)
    with pytest.raises(SurrogateError, match="2 distinct"):
        cls.fit(np.full(8, 0.1), y)
    with pytest.raises(SurrogateError, match="1-D"):
        cls.fit(x.reshape(2, 4), y.reshape(2, 4))
    with pytest.raises(SurrogateError, match="real numbers"):
        cls.fit("abc", y)


def test_select_model_rejects_bad_data():
    x = np.linspace(0.0, 1.0, 8)
    with pytest.raises(SurrogateError, match="len"):
        select_model(x, x[:-1])
    with pytest.raises(SurrogateError, match="2 distinct"):
        select_model(np.ones(8), x)
    with pytest.raises(SurrogateError, match=r"y\[0\]"):
        select_model(x, np.r_[np.nan, x[1:]])
