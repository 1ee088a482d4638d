"""Multivariate surrogates (GP and cubic RBF): one suite parametrised over both classes.

References: an analytic test function ``f(x) = sin(π·x1) + 2·x2² + x1·x3`` on ``[0, 1]³`` (Q² on an
independent Latin-hypercube test set and by cross-validation); central finite differences of
``predict`` for the CasADi gradient; a JSON file round trip.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from surrogates.doe import latin_hypercube
from surrogates.errors import SurrogateError
from surrogates.multivariate import (
    GaussianProcess,
    RBFSurrogate,
    SurrogateDomainError,
    SurrogateDomainWarning,
    surrogate_from_json,
)

casadi = pytest.importorskip("casadi")

BOX = [(0.0, 1.0)] * 3
CLASSES = [GaussianProcess, RBFSurrogate]


def f(X):
    X = np.atleast_2d(X)
    return np.sin(math.pi * X[:, 0]) + 2.0 * X[:, 1] ** 2 + X[:, 0] * X[:, 2]


def q2(y, pred):
    return 1.0 - np.sum((y - pred) ** 2) / np.sum((y - np.mean(y)) ** 2)


@pytest.fixture(scope="module")
def data():
    X = latin_hypercube(BOX, 60, seed=11)
    Xt = latin_hypercube(BOX, 500, seed=12)
    return X, f(X), Xt, f(Xt)


@pytest.fixture(scope="module", params=CLASSES, ids=lambda c: c.__name__)
def model(request, data):
    X, y, _, _ = data
    return request.param.fit(X, y, seed=3, domain=BOX)


def test_fit_attributes(model, data):
    X, y, _, _ = data
    assert model.dim == 3 and model.n_train == 60
    assert model.domain == BOX
    np.testing.assert_array_equal(model.X_train, X)
    np.testing.assert_array_equal(model.y_train, y)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_default_domain_is_training_box(cls, data):
    X, y, _, _ = data
    m = cls.fit(X, y)
    assert m.domain == [(float(lo), float(hi)) for lo, hi in zip(X.min(0), X.max(0))]
    assert m.in_domain(X).all()
    assert not m.in_domain([0.0, 0.0, 0.0])  # LHS points never reach the box corners


def test_predict_shapes(model, data):
    X, _, Xt, _ = data
    batch = model.predict(Xt[:7])
    assert isinstance(batch, np.ndarray) and batch.shape == (7,)
    single = model.predict(Xt[3])
    assert isinstance(single, float)
    assert single == pytest.approx(batch[3], rel=1e-12, abs=1e-12)
    assert model.predict(Xt[3:4]).shape == (1,)
    assert model.predict(np.empty((0, 3))).shape == (0,)
    assert model.predict(Xt[3].tolist()) == single


def test_accuracy_on_test_set_and_cv(model, data):
    _, _, Xt, yt = data
    assert q2(yt, model.predict(Xt)) >= 0.95
    loo = model.cross_validate()
    assert loo["k"] == 60 and loo["predictions"].shape == (60,)
    assert loo["q2"] >= 0.95
    assert loo["rmse"] == pytest.approx(math.sqrt(loo["press"] / 60))
    kfold = model.cross_validate(k=5, seed=1)
    assert kfold["k"] == 5 and kfold["q2"] >= 0.95
    assert model.cross_validate(k=5, seed=1)["q2"] == kfold["q2"]  # seeded folds


def test_reproduces_training_points(model, data):
    X, y, _, _ = data
    # the RBF interpolates; the GP's 1e-6 nugget floor leaves residuals of a few 1e-3·std(y)
    tol = 5e-3 if isinstance(model, GaussianProcess) else 1e-9
    np.testing.assert_allclose(model.predict(X), y, rtol=0, atol=tol * np.std(y))


def test_gp_std_small_at_data_larger_away():
    X = latin_hypercube([(0.0, 1.0), (0.0, 1.0)], 12, seed=4)
    y = np.sin(3.0 * X[:, 0]) + X[:, 1] ** 2
    gp = GaussianProcess.fit(X, y, seed=0, domain=[(0.0, 2.0), (0.0, 1.0)])  # data fill the left half
    mean, std = gp.predict(X, return_std=True)
    assert mean.shape == std.shape == (12,)
    assert std.max() < 1e-2 * np.std(y)
    m_far, s_far = gp.predict([1.8, 0.5], return_std=True)
    assert isinstance(s_far, float) and isinstance(m_far, float)
    assert s_far > 10.0 * std.max()
    assert m_far == gp.predict([1.8, 0.5])


def test_gp_hyperparameters_and_seed(data):
    X, y, _, _ = data
    a = GaussianProcess.fit(X, y, seed=7)
    b = GaussianProcess.fit(X, y, seed=7)
    assert a.hyperparameters == b.hyperparameters
    hp = a.hyperparameters
    assert len(hp["length_scales"]) == 3
    assert 1e-6 <= hp["noise_variance"] <= 1.0
    assert np.isfinite(a.log_marginal_likelihood)
    fixed = GaussianProcess.fit(X, y, noise=1e-4)
    assert fixed.hyperparameters["noise_variance"] == 1e-4


def test_json_file_round_trip(model, data, tmp_path):
    _, _, Xt, _ = data
    path = tmp_path / "model.json"
    path.write_text(model.to_json())
    text = path.read_text()
    back = type(model).from_json(text)
    assert back.domain == model.domain and back.n_train == model.n_train
    np.testing.assert_allclose(back.predict(Xt), model.predict(Xt), rtol=0, atol=1e-12)
    np.testing.assert_allclose(surrogate_from_json(text).predict(Xt), model.predict(Xt), rtol=0, atol=1e-12)
    if isinstance(model, GaussianProcess):
        np.testing.assert_allclose(back.predict(Xt, return_std=True)[1], model.predict(Xt, return_std=True)[1],
                                   rtol=0, atol=1e-12)
        assert back.hyperparameters == model.hyperparameters


def test_json_rejects_other_type(model):
    other = RBFSurrogate if isinstance(model, GaussianProcess) else GaussianProcess
    with pytest.raises(SurrogateError, match="type"):
        other.from_json(model.to_json())
    with pytest.raises(SurrogateError, match="JSON"):
        type(model).from_json("{not json")


@pytest.mark.parametrize("sym", ["SX", "MX"])
def test_casadi_value_and_gradient(model, data, sym):
    _, _, Xt, _ = data
    S = getattr(casadi, sym)
    x = S.sym("x", 3)
    expr = model.casadi(x)
    F = casadi.Function("F", [x], [expr, casadi.jacobian(expr, x)])
    h = 1e-4
    for p in Xt[:5]:
        value, grad = F(p)
        assert float(value) == pytest.approx(model.predict(p), rel=1e-9, abs=1e-9)
        fd = np.array([(model.predict(p + h * e) - model.predict(p - h * e)) / (2 * h) for e in np.eye(3)])
        np.testing.assert_allclose(np.asarray(grad).ravel(), fd, rtol=1e-5, atol=1e-5)
    # a row vector and a plain array work too
    assert float(model.casadi(casadi.DM(Xt[0]).T)) == pytest.approx(model.predict(Xt[0]), rel=1e-9, abs=1e-9)
    assert float(model.casadi(Xt[0])) == pytest.approx(model.predict(Xt[0]), rel=1e-9, abs=1e-9)
    with pytest.raises(SurrogateError, match="length d = 3"):
        model.casadi(S.sym("z", 2))


def test_outside_domain_warns_or_raises(model):
    with pytest.warns(SurrogateDomainWarning, match="outside the domain"):
        model.predict([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5]])
    with pytest.raises(SurrogateDomainError, match="outside the domain"):
        model.predict([1.5, 0.5, 0.5], strict=True)
    assert issubclass(SurrogateDomainError, SurrogateError)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.predict([1.0, 0.0, 1.0], strict=True)  # the box corner is inside
    np.testing.assert_array_equal(model.in_domain([[0.5, 0.5, 0.5], [0.5, -0.1, 0.5]]), [True, False])


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_bad_training_input(cls, data):
    X, y, _, _ = data
    with pytest.raises(SurrogateError, match="60 rows but y has 59"):
        cls.fit(X, y[:-1])
    Xn = X.copy()
    Xn[4, 1] = np.nan
    with pytest.raises(SurrogateError, match="X has a non-finite"):
        cls.fit(Xn, y)
    yn = y.copy()
    yn[2] = np.inf
    with pytest.raises(SurrogateError, match="y has a non-finite"):
        cls.fit(X, yn)
    with pytest.raises(SurrogateError, match="d = 1"):
        cls.fit(X[:, :1], y)
    with pytest.raises(SurrogateError, match="d = 7"):
        cls.fit(np.hstack([X, X[:, :3], X[:, :1]]), y)
    with pytest.raises(SurrogateError, match="needs at least d \\+ 2 = 5"):
        cls.fit(X[:4], y[:4])
    with pytest.raises(SurrogateError, match="must be 2-D"):
        cls.fit(X[:, 0], y)
    with pytest.raises(SurrogateError, match="y is constant"):
        cls.fit(X, np.ones(60))
    with pytest.raises(SurrogateError, match="outside domain"):
        cls.fit(X, y, domain=[(0.0, 0.5)] * 3)
    with pytest.raises(SurrogateError, match="domain has 2 pairs"):
        cls.fit(X, y, domain=[(0.0, 1.0)] * 2)
    with pytest.raises(SurrogateError, match="unknown"):
        cls.fit(X, y, bogus=1)
    with pytest.raises(SurrogateError, match="seed"):
        cls.fit(X, y, seed=-1)
    Xc = X.copy()
    Xc[:, 2] = 0.5
    with pytest.raises(SurrogateError, match="column 2 is constant"):
        cls.fit(Xc, y)


def test_bad_prediction_input(model):
    with pytest.raises(SurrogateError, match="single point must have shape \\(3,\\)"):
        model.predict([0.5, 0.5])
    with pytest.raises(SurrogateError, match="must have d = 3 columns"):
        model.predict(np.full((4, 2), 0.5))
    with pytest.raises(SurrogateError, match="non-finite"):
        model.predict([0.5, np.nan, 0.5])
    with pytest.raises(SurrogateError, match="k = 1"):
        model.cross_validate(k=1)
    with pytest.raises(SurrogateError, match="k = 61"):
        model.cross_validate(k=61)


def test_model_specific_errors(data):
    X, y, _, _ = data
    with pytest.raises(SurrogateError, match="duplicate"):
        RBFSurrogate.fit(np.vstack([X, X[:1]]), np.r_[y, y[:1]])
    RBFSurrogate.fit(np.vstack([X, X[:1]]), np.r_[y, y[:1]], smoothing=1e-6)  # smoothing copes
    GaussianProcess.fit(np.vstack([X, X[:1]]), np.r_[y, y[:1]])  # the nugget copes
    with pytest.raises(SurrogateError, match="smoothing"):
        RBFSurrogate.fit(X, y, smoothing=-1.0)
    with pytest.raises(SurrogateError, match="noise"):
        GaussianProcess.fit(X, y, noise=0.0)
    with pytest.raises(SurrogateError, match="length_scale_bounds"):
        GaussianProcess.fit(X, y, length_scale_bounds=(1.0, 0.1))
    planar = np.column_stack([X[:, 0], X[:, 1], X[:, 0] + X[:, 1]])
    with pytest.raises(SurrogateError, match="hyperplane"):
        RBFSurrogate.fit(planar, y)


def test_six_variables():
    box = [(1.0, 3.0)] * 6
    X = latin_hypercube(box, 40, seed=2)
    y = X @ np.arange(1.0, 7.0) + 0.1 * X[:, 0] * X[:, 5]
    Xt = latin_hypercube(box, 100, seed=3)
    yt = Xt @ np.arange(1.0, 7.0) + 0.1 * Xt[:, 0] * Xt[:, 5]
    for cls in CLASSES:
        m = cls.fit(X, y, domain=box)
        assert m.dim == 6 and q2(yt, m.predict(Xt)) >= 0.99
