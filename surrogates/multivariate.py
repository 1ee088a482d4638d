"""Multivariate surrogates for 2–6 design variables: a Gaussian process and a cubic RBF.

Both work on scaled inputs — the domain box (by default the training box) is mapped to ``[0, 1]^d``
— and on standardised outputs ``(y − mean y)/std y``, and follow one small contract:

* ``Model.fit(X, y, seed=0, domain=None, **options)`` → fitted instance (X (n, d), y (n,));
* ``predict(X, strict=False)`` → shape (m,) for (m, d) input, a float for a single point of
  shape (d,); outside the domain a :class:`SurrogateDomainWarning`, or a
  :class:`SurrogateDomainError` (a :class:`SurrogateError`) with ``strict=True``;
* ``domain`` (list of (low, high)), ``in_domain(X)``, ``n_train``, ``dim``;
* ``cross_validate(k=None, seed=0)`` → ``{"q2", "rmse", "press", "k", "predictions"}``;
* ``to_json()`` / ``from_json(text)`` (exact round trip), :func:`surrogate_from_json` dispatches;
* ``casadi(x)`` → CasADi expression of the predicted mean for a length-``d`` SX/MX/DM vector.

Enforced: ``2 <= d <= 6`` and ``n >= d + 2`` finite training points; the RBF additionally needs
distinct points when it interpolates (``smoothing = 0``).
"""

from __future__ import annotations

import json
import math
import warnings
from typing import Any, ClassVar

import numpy as np
from scipy import linalg, optimize
from scipy.spatial.distance import cdist

from surrogates.doe import check_count, check_seed, parse_bounds
from surrogates.errors import SurrogateError

try:  # one warning/error class for the whole package when surrogates.errors provides them
    from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning
except ImportError:  # pragma: no cover - only if errors.py carries SurrogateError alone

    class SurrogateDomainWarning(UserWarning):
        """A surrogate was evaluated outside the box it was fitted on (extrapolation)."""

    class SurrogateDomainError(SurrogateError):
        """A surrogate evaluated outside its domain with ``strict=True``."""


__all__ = ["GaussianProcess", "RBFSurrogate", "SurrogateDomainError", "SurrogateDomainWarning", "surrogate_from_json"]

MIN_DIM, MAX_DIM = 2, 6
_FORMAT = 1
_DOMAIN_RTOL = 1e-10  # points this far (relative to the width) outside the box still count as inside


def _matrix(name: str, value: object) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SurrogateError(f"{name} = {value!r} is invalid: must be an array of numbers") from None
    return a


def _check_finite(name: str, a: np.ndarray) -> None:
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise SurrogateError(f"{name} has a non-finite entry {a[tuple(bad)]!r} at index {tuple(int(i) for i in bad)}")


def _standardise(y: np.ndarray) -> tuple[float, float]:
    mean, std = float(np.mean(y)), float(np.std(y))
    return mean, (std if std > 0.0 else 1.0)


class _Surrogate:
    """Shared machinery: validation, scaling, domain checks, CV, JSON. Subclasses add the model."""

    _PARAMS: ClassVar[tuple[str, ...]] = ()

    def __init__(self, X, y, low, high, params, weights=None, y_scale=None):
        # private: use fit() or from_json(); inputs are validated there
        self._X, self._y = X, y
        self._low, self._high = low, high
        self._U = self._scale(X)
        self._y_mean, self._y_std = _standardise(y) if y_scale is None else y_scale
        self._params = {k: np.array(v, dtype=float) for k, v in params.items()}
        self._setup((y - self._y_mean) / self._y_std, weights)

    # ---- contract -------------------------------------------------------------------------
    @classmethod
    def fit(cls, X, y, seed=0, *, domain=None, **options):
        """Fit the surrogate to ``n`` points ``X`` (n, d) with values ``y`` (n,).

        Parameters
        ----------
        X : array_like, shape (n, d)
            Finite training inputs, ``2 <= d <= 6``, ``n >= d + 2``.
        y : array_like, shape (n,)
            Finite training values, not all equal.
        seed : int, optional
            Seed of any random step of the fit (the GP's multi-start; the RBF has none).
        domain : sequence of (low, high), optional
            The box mapped to ``[0, 1]^d`` and checked by :meth:`predict`; must contain ``X``.
            Default: the training box ``[min X, max X]`` per column (every column must vary).
        **options
            Model options, see the class docstring.

        Returns
        -------
        Fitted instance.

        Raises
        ------
        SurrogateError
            Bad shapes, non-finite values, mismatched lengths, ``d`` outside 2–6, too few points,
            constant ``y``, a domain not containing ``X``, bad options.
        """
        X, y = cls._check_training(X, y)
        seed = check_seed(seed)
        low, high = cls._check_domain(domain, X)
        y_scale = _standardise(y)
        U = (X - low) / (high - low)
        params = cls._optimise(U, (y - y_scale[0]) / y_scale[1], seed, **options)
        return cls(X, y, low, high, params, y_scale=y_scale)

    @property
    def dim(self) -> int:
        """Number of input variables ``d``."""
        return self._X.shape[1]

    @property
    def n_train(self) -> int:
        """Number of training points."""
        return self._X.shape[0]

    @property
    def domain(self) -> list[tuple[float, float]]:
        """The box mapped to ``[0, 1]^d``: one (low, high) per variable."""
        return [(float(lo), float(hi)) for lo, hi in zip(self._low, self._high)]

    @property
    def X_train(self) -> np.ndarray:
        """Copy of the training inputs."""
        return self._X.copy()

    @property
    def y_train(self) -> np.ndarray:
        """Copy of the training values."""
        return self._y.copy()

    def in_domain(self, X):
        """Whether points lie in :attr:`domain` (to a relative 1e-10 of the width).

        Parameters
        ----------
        X : array_like, shape (m, d) or (d,)

        Returns
        -------
        ndarray of bool, shape (m,), or bool for a single point.
        """
        P, single = self._points(X)
        inside = self._inside(P)
        return bool(inside[0]) if single else inside

    def predict(self, X, strict=False):
        """Predicted mean at ``X``.

        Parameters
        ----------
        X : array_like, shape (m, d) or (d,)
            Finite points.
        strict : bool, optional
            Raise instead of warning for points outside :attr:`domain`.

        Returns
        -------
        ndarray, shape (m,), or float for a single point of shape (d,).

        Raises
        ------
        SurrogateError
            Wrong dimension or shape, non-finite values.
        SurrogateDomainError
            Points outside the domain with ``strict`` (a subclass of SurrogateError).

        Warns
        -----
        SurrogateDomainWarning
            Points outside the domain (extrapolation) without ``strict``.
        """
        P, single = self._points(X)
        self._guard(P, strict)
        mean = self._mean(self._scale(P))
        return float(mean[0]) if single else mean

    def cross_validate(self, k=None, seed=0) -> dict[str, Any]:
        """k-fold or leave-one-out cross-validation.

        Every fold refits on the other points with this model's hyperparameters (not re-optimised)
        and this model's input scaling (:attr:`domain`); the output standardisation is recomputed
        from the fold's training values.

        Parameters
        ----------
        k : int, optional
            Number of folds, ``2 <= k <= n_train``; ``None`` (default) or ``n_train`` is
            leave-one-out. Folds are a seeded random partition (sizes differ by at most one).
        seed : int, optional
            Seed of the partition (unused for leave-one-out).

        Returns
        -------
        dict
            ``q2`` = 1 − PRESS/TSS, ``rmse`` = sqrt(PRESS/n), ``press`` (sum of squared CV errors),
            ``k`` (folds used) and ``predictions`` (the n out-of-fold predictions, training order).
        """
        n = self.n_train
        k = n if k is None else check_count(k, "k", 2)
        if k > n:
            raise SurrogateError(f"k = {k!r} is invalid: must be <= n_train = {n}")
        seed = check_seed(seed)
        order = np.arange(n) if k == n else np.random.default_rng(seed).permutation(n)
        folds = np.array_split(order, k)
        if n - max(f.size for f in folds) < self.dim + 1:
            raise SurrogateError(f"k = {k} leaves fewer than d + 1 = {self.dim + 1} training points per fold")
        pred = np.empty(n)
        for test in folds:
            train = np.setdiff1d(np.arange(n), test)
            model = type(self)(self._X[train], self._y[train], self._low, self._high, self._params)
            pred[test] = model._mean(self._U[test])
        press = float(np.sum((self._y - pred) ** 2))
        tss = float(np.sum((self._y - self._y.mean()) ** 2))
        return {"q2": 1.0 - press / tss, "rmse": math.sqrt(press / n), "press": press, "k": k, "predictions": pred}

    def to_json(self) -> str:
        """The fitted model as JSON text (floats written with full round-trip precision)."""
        state = {
            "type": type(self).__name__,
            "format": _FORMAT,
            "low": self._low.tolist(),
            "high": self._high.tolist(),
            "X": self._X.tolist(),
            "y": self._y.tolist(),
            "y_scale": [self._y_mean, self._y_std],
            "params": {k: np.asarray(self._params[k]).tolist() for k in self._PARAMS},
            "weights": self._weights.tolist(),
        }
        return json.dumps(state)

    @classmethod
    def from_json(cls, text: str):
        """Rebuild a model written by :meth:`to_json`; predictions are identical.

        Raises
        ------
        SurrogateError
            Not valid JSON, another model type or format, missing or malformed fields.
        """
        try:
            state = json.loads(text)
        except (TypeError, ValueError) as exc:
            raise SurrogateError(f"text is not valid JSON: {exc}") from None
        if not isinstance(state, dict) or state.get("type") != cls.__name__:
            found = state.get("type") if isinstance(state, dict) else type(state).__name__
            raise SurrogateError(f"JSON type = {found!r} is invalid: expected {cls.__name__!r}")
        if state.get("format") != _FORMAT:
            raise SurrogateError(f"JSON format = {state.get('format')!r} is invalid: expected {_FORMAT}")
        try:
            X, y = cls._check_training(state["X"], state["y"])
            low, high = cls._check_domain(list(zip(state["low"], state["high"])), X)
            y_scale = tuple(float(v) for v in state["y_scale"])
            params = {k: np.asarray(state["params"][k], dtype=float) for k in cls._PARAMS}
            weights = np.asarray(state["weights"], dtype=float)
            if weights.shape != (cls._n_weights(*X.shape),):
                raise SurrogateError(f"JSON weights have shape {weights.shape}: expected ({cls._n_weights(*X.shape)},)")
            return cls(X, y, low, high, params, weights=weights, y_scale=y_scale)
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, SurrogateError):
                raise
            raise SurrogateError(f"JSON state is malformed: {exc!r}") from None

    def casadi(self, x):
        """CasADi expression of the predicted mean (no domain check).

        Parameters
        ----------
        x : casadi.SX, casadi.MX, casadi.DM or array_like
            ``d`` entries (a (d, 1) or (1, d) vector).

        Returns
        -------
        1×1 expression of the same CasADi type, differentiable (e.g. ``casadi.jacobian``).
        """
        import casadi as ca

        if not isinstance(x, (ca.SX, ca.MX, ca.DM)):
            x = ca.DM(np.asarray(x, dtype=float).reshape(-1, 1))
        if x.numel() != self.dim or min(x.shape) != 1:
            raise SurrogateError(f"x has shape {x.shape}: must be a vector of length d = {self.dim}")
        x = ca.reshape(x, self.dim, 1)
        u = (x - ca.DM(self._low)) / ca.DM(self._high - self._low)
        return self._y_mean + self._y_std * self._casadi_std(ca, u)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dim={self.dim}, n_train={self.n_train})"

    # ---- helpers -----------------------------------------------------------------------------
    @classmethod
    def _check_training(cls, X, y) -> tuple[np.ndarray, np.ndarray]:
        X, y = _matrix("X", X), _matrix("y", y)
        if X.ndim != 2:
            raise SurrogateError(f"X has shape {X.shape}: must be 2-D (n, d)")
        if y.ndim != 1:
            raise SurrogateError(f"y has shape {y.shape}: must be 1-D (n,)")
        n, d = X.shape
        if y.size != n:
            raise SurrogateError(f"X has {n} rows but y has {y.size} values: must match")
        if not MIN_DIM <= d <= MAX_DIM:
            raise SurrogateError(f"X has d = {d} columns: {cls.__name__} supports {MIN_DIM} <= d <= {MAX_DIM}")
        if n < d + 2:
            raise SurrogateError(f"X has n = {n} points: needs at least d + 2 = {d + 2}")
        _check_finite("X", X)
        _check_finite("y", y)
        if np.all(y == y[0]):
            raise SurrogateError(f"y is constant ({y[0]!r}): nothing to fit")
        return X, y

    @staticmethod
    def _check_domain(domain, X) -> tuple[np.ndarray, np.ndarray]:
        if domain is None:
            low, high = X.min(axis=0), X.max(axis=0)
            flat = np.flatnonzero(high <= low)
            if flat.size:
                raise SurrogateError(f"X column {int(flat[0])} is constant ({low[flat[0]]!r}): cannot scale it; pass domain=")
            return low, high
        low, high, _, _ = parse_bounds(domain)
        if low.size != X.shape[1]:
            raise SurrogateError(f"domain has {low.size} pairs: must have d = {X.shape[1]}")
        tol = _DOMAIN_RTOL * (high - low)
        outside = np.any((X < low - tol) | (X > high + tol), axis=1)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            raise SurrogateError(f"X[{i}] = {X[i].tolist()} lies outside domain = {list(zip(low.tolist(), high.tolist()))}")
        return low, high

    def _points(self, X) -> tuple[np.ndarray, bool]:
        P = _matrix("X", X)
        d = self.dim
        if P.ndim == 1:
            if P.size != d:
                raise SurrogateError(f"X has shape {P.shape}: a single point must have shape ({d},)")
            P, single = P[None, :], True
        elif P.ndim == 2:
            if P.shape[1] != d:
                raise SurrogateError(f"X has shape {P.shape}: must have d = {d} columns")
            single = False
        else:
            raise SurrogateError(f"X has shape {P.shape}: must be (m, {d}) or ({d},)")
        _check_finite("X", P)
        return P, single

    def _inside(self, P: np.ndarray) -> np.ndarray:
        tol = _DOMAIN_RTOL * (self._high - self._low)
        return np.all((P >= self._low - tol) & (P <= self._high + tol), axis=1)

    def _guard(self, P: np.ndarray, strict: bool) -> None:
        inside = self._inside(P)
        if inside.all():
            return
        i = int(np.flatnonzero(~inside)[0])
        msg = (
            f"{int((~inside).sum())} of {P.shape[0]} points lie outside the domain {self.domain} "
            f"(first: X[{i}] = {P[i].tolist()}): extrapolating"
        )
        if strict:
            raise SurrogateDomainError(msg)
        warnings.warn(msg, SurrogateDomainWarning, stacklevel=3)

    def _scale(self, P: np.ndarray) -> np.ndarray:
        return (P - self._low) / (self._high - self._low)

    def _mean(self, U: np.ndarray) -> np.ndarray:
        return self._y_mean + self._y_std * self._mean_std(U)

    # ---- subclass hooks ----------------------------------------------------------------------
    @classmethod
    def _optimise(cls, U, ys, seed, **options) -> dict[str, np.ndarray]:
        raise NotImplementedError

    @staticmethod
    def _n_weights(n: int, d: int) -> int:
        raise NotImplementedError

    def _setup(self, ys: np.ndarray, weights: np.ndarray | None) -> None:
        raise NotImplementedError

    def _mean_std(self, U: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _casadi_std(self, ca, u):
        raise NotImplementedError


def _option_range(name: str, value: object) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise SurrogateError(f"{name} = {value!r} is invalid: must be a (low, high) pair") from None
    if not (0.0 < lo <= hi < math.inf):
        raise SurrogateError(f"{name} = {value!r} is invalid: must satisfy 0 < low <= high < inf")
    return lo, hi


class GaussianProcess(_Surrogate):
    """Gaussian-process regression with an anisotropic squared-exponential kernel.

    On scaled inputs ``u`` and standardised outputs, the prior is zero-mean with covariance
    ``k(u, u') = σf²·exp(−½ Σ_i ((u_i − u'_i)/ℓ_i)²) + σn²·δ(u, u')``. The hyperparameters
    ``(ℓ_1 … ℓ_d, σf², σn²)`` maximise the log marginal likelihood (L-BFGS-B on their logarithms,
    analytic gradient), started from ``ℓ = 0.5, σf² = 1, σn² = 1e-4`` (clipped to the bounds) and
    ``n_restarts`` points drawn log-uniformly in the bounds by ``np.random.default_rng(seed)``;
    the best optimum wins. Cholesky factorisation via :func:`scipy.linalg.cho_factor`.

    Options of :meth:`fit`
    ----------------------
    n_restarts : int, default 5
        Random starts in addition to the default start.
    length_scale_bounds : (float, float), default (1e-2, 1e2)
        In scaled units (the domain has width 1).
    signal_variance_bounds : (float, float), default (1e-2, 1e2)
        Relative to the variance of ``y``.
    noise_bounds : (float, float), default (1e-6, 1.0)
        Nugget/noise variance relative to the variance of ``y``. The 1e-6 floor keeps the
        covariance conditioned (≈1e10 for 60 dense points in 3-D) so that the mean and its CasADi
        gradient carry ~1e-11 rounding instead of ~1e-9 (1e-8 floor); deterministic data are then
        reproduced at the training points to a few 1e-3·std(y) (a nugget regression, not an
        exact interpolant — fix ``noise`` lower for that).
    noise : float, optional
        Fix the relative noise variance (> 0) instead of estimating it.

    ``predict(X, return_std=True)`` also returns the predictive standard deviation of the latent
    function (noise excluded), in the units of ``y``.
    """

    _PARAMS = ("length_scales", "signal_variance", "noise_variance")

    @property
    def hyperparameters(self) -> dict[str, Any]:
        """Length scales (scaled units), signal and noise variances (relative to var y)."""
        return {
            "length_scales": tuple(float(v) for v in self._params["length_scales"]),
            "signal_variance": float(self._params["signal_variance"]),
            "noise_variance": float(self._params["noise_variance"]),
        }

    @property
    def log_marginal_likelihood(self) -> float:
        """Log marginal likelihood of the standardised training values at the fitted hyperparameters."""
        return self._lml

    def predict(self, X, return_std=False, strict=False):
        """Predicted mean, and optionally the predictive standard deviation, at ``X``.

        Parameters
        ----------
        X : array_like, shape (m, d) or (d,)
        return_std : bool, optional
            Also return the standard deviation of the latent function (noise excluded).
        strict : bool, optional
            Raise instead of warning for points outside :attr:`domain`.

        Returns
        -------
        mean : ndarray (m,) or float
        std : ndarray (m,) or float
            Only with ``return_std``.
        """
        if not return_std:
            return super().predict(X, strict=strict)
        P, single = self._points(X)
        self._guard(P, strict)
        U = self._scale(P)
        mean = self._mean(U)
        v = linalg.solve_triangular(self._chol, self._cross(U).T, lower=True, check_finite=False)
        var = np.maximum(self._params["signal_variance"] - np.sum(v * v, axis=0), 0.0)
        std = self._y_std * np.sqrt(var)
        return (float(mean[0]), float(std[0])) if single else (mean, std)

    # ---- fit ---------------------------------------------------------------------------------
    @classmethod
    def _optimise(cls, U, ys, seed, n_restarts=5, length_scale_bounds=(1e-2, 1e2),
                  signal_variance_bounds=(1e-2, 1e2), noise_bounds=(1e-6, 1.0), noise=None, **unknown):
        if unknown:
            raise SurrogateError(f"unknown GaussianProcess option(s): {sorted(unknown)}")
        n_restarts = check_count(n_restarts, "n_restarts", 0)
        ell_b = _option_range("length_scale_bounds", length_scale_bounds)
        sf_b = _option_range("signal_variance_bounds", signal_variance_bounds)
        if noise is None:
            sn_b = _option_range("noise_bounds", noise_bounds)
        else:
            if isinstance(noise, bool) or not isinstance(noise, (int, float, np.floating)) or not 0 < noise < math.inf:
                raise SurrogateError(f"noise = {noise!r} is invalid: must be a finite number > 0")
            sn_b = None
        n, d = U.shape
        D = (U[:, None, :] - U[None, :, :]) ** 2  # (n, n, d)
        log_bounds = [np.log(ell_b)] * d + [np.log(sf_b)] + ([np.log(sn_b)] if sn_b else [])
        lb, ub = np.array([b[0] for b in log_bounds]), np.array([b[1] for b in log_bounds])
        start = np.r_[np.full(d, np.log(0.5)), 0.0, [np.log(1e-4)] if sn_b else []]
        rng = np.random.default_rng(seed)
        starts = [np.clip(start, lb, ub)] + [rng.uniform(lb, ub) for _ in range(n_restarts)]
        fixed = None if sn_b else float(noise)

        best = None
        for theta0 in starts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                res = optimize.minimize(_nlml, theta0, args=(D, ys, fixed), jac=True, method="L-BFGS-B",
                                        bounds=list(zip(lb, ub)))
            if np.isfinite(res.fun) and (best is None or res.fun < best.fun):
                best = res
        if best is None or best.fun >= _FAIL:
            raise SurrogateError("GaussianProcess fit failed: no start gave a positive-definite covariance")
        theta = best.x
        return {
            "length_scales": np.exp(theta[:d]),
            "signal_variance": np.array(np.exp(theta[d])),
            "noise_variance": np.array(np.exp(theta[d + 1]) if fixed is None else fixed),
        }

    @staticmethod
    def _n_weights(n: int, d: int) -> int:
        return n

    def _setup(self, ys, weights):
        p = self._params
        p["signal_variance"] = np.asarray(p["signal_variance"], dtype=float).reshape(())
        p["noise_variance"] = np.asarray(p["noise_variance"], dtype=float).reshape(())
        p["length_scales"] = np.asarray(p["length_scales"], dtype=float).reshape(self.dim)
        self._V = self._U / p["length_scales"]
        K = p["signal_variance"] * np.exp(-0.5 * cdist(self._V, self._V, "sqeuclidean"))
        K[np.diag_indices_from(K)] += p["noise_variance"]
        try:
            self._chol = linalg.cholesky(K, lower=True, check_finite=False)
        except linalg.LinAlgError:
            raise SurrogateError("GaussianProcess covariance is not positive definite; raise the noise bounds") from None
        alpha = linalg.cho_solve((self._chol, True), ys, check_finite=False)
        self._weights = alpha if weights is None else weights
        self._lml = float(-0.5 * ys @ alpha - np.sum(np.log(np.diag(self._chol))) - 0.5 * ys.size * math.log(2 * math.pi))

    def _cross(self, U):
        V = U / self._params["length_scales"]
        return self._params["signal_variance"] * np.exp(-0.5 * cdist(V, self._V, "sqeuclidean"))

    def _mean_std(self, U):
        # row-wise sums (not a BLAS product) make a point's prediction independent of its batch
        return np.sum(self._cross(U) * self._weights, axis=1)

    def _casadi_std(self, ca, u):
        n = self.n_train
        v = u / ca.DM(self._params["length_scales"])
        diff = ca.repmat(v.T, n, 1) - ca.DM(self._V)
        k = float(self._params["signal_variance"]) * ca.exp(-0.5 * ca.sum2(diff * diff))
        return ca.dot(ca.DM(self._weights), k)


_FAIL = 1e25


def _nlml(theta, D, y, fixed_noise):
    """Negative log marginal likelihood and its gradient in the log-hyperparameters."""
    n, _, d = D.shape
    ell2 = np.exp(2.0 * theta[:d])
    sf2 = math.exp(theta[d])
    sn2 = math.exp(theta[d + 1]) if fixed_noise is None else fixed_noise
    Kf = sf2 * np.exp(-0.5 * (D @ (1.0 / ell2)))
    K = Kf + sn2 * np.eye(n)
    try:
        L = linalg.cholesky(K, lower=True, check_finite=False)
    except linalg.LinAlgError:
        return _FAIL, np.zeros_like(theta)
    alpha = linalg.cho_solve((L, True), y, check_finite=False)
    value = 0.5 * y @ alpha + np.sum(np.log(np.diag(L))) + 0.5 * n * math.log(2 * math.pi)
    W = np.outer(alpha, alpha) - linalg.cho_solve((L, True), np.eye(n), check_finite=False)
    WK = W * Kf
    grad = np.empty_like(theta)
    grad[:d] = -0.5 * np.einsum("ij,ijk->k", WK, D) / ell2
    grad[d] = -0.5 * np.sum(WK)
    if fixed_noise is None:
        grad[d + 1] = -0.5 * sn2 * np.trace(W)
    if not (np.isfinite(value) and np.all(np.isfinite(grad))):
        return _FAIL, np.zeros_like(theta)
    return value, grad


class RBFSurrogate(_Surrogate):
    """Cubic radial-basis-function surrogate with a linear polynomial tail.

    On scaled inputs ``u`` and standardised outputs,
    ``s(u) = Σ_j c_j·‖u − u_j‖³ + b_0 + Σ_i b_i·u_i`` with ``(Φ + λI) c + P b = y``, ``Pᵀ c = 0``
    (``Φ_jk = ‖u_j − u_k‖³``, ``P = [1, U]``). The cubic kernel is conditionally positive definite
    of order 2, so the saddle-point system is non-singular for distinct points not all on one
    hyperplane. ``λ = 0`` interpolates; ``λ > 0`` smooths noisy data. There is nothing random:
    ``seed`` is accepted (and validated) only for the common contract.

    Options of :meth:`fit`
    ----------------------
    smoothing : float, default 0.0
        ``λ >= 0`` added to the kernel diagonal, in standardised-output units.
    """

    _PARAMS = ("smoothing",)

    @property
    def hyperparameters(self) -> dict[str, Any]:
        """``{"kernel": "cubic", "smoothing": λ}``."""
        return {"kernel": "cubic", "smoothing": float(self._params["smoothing"])}

    @classmethod
    def _optimise(cls, U, ys, seed, smoothing=0.0, **unknown):
        if unknown:
            raise SurrogateError(f"unknown RBFSurrogate option(s): {sorted(unknown)}")
        if isinstance(smoothing, bool) or not isinstance(smoothing, (int, float, np.floating)) or not 0 <= smoothing < math.inf:
            raise SurrogateError(f"smoothing = {smoothing!r} is invalid: must be a finite number >= 0")
        if smoothing == 0 and np.unique(U, axis=0).shape[0] < U.shape[0]:
            raise SurrogateError("X has duplicate points: the RBF cannot interpolate them; use smoothing > 0")
        return {"smoothing": np.array(float(smoothing))}

    @staticmethod
    def _n_weights(n: int, d: int) -> int:
        return n + d + 1

    def _setup(self, ys, weights):
        self._params["smoothing"] = np.asarray(self._params["smoothing"], dtype=float).reshape(())
        n, d = self._U.shape
        if weights is not None:
            self._weights = weights
            return
        P = np.hstack([np.ones((n, 1)), self._U])
        if np.linalg.matrix_rank(P) < d + 1:
            raise SurrogateError("X lies on a hyperplane: the linear tail of the RBF is not determined")
        A = np.zeros((n + d + 1, n + d + 1))
        A[:n, :n] = cdist(self._U, self._U) ** 3
        A[np.arange(n), np.arange(n)] += self._params["smoothing"]
        A[:n, n:] = P
        A[n:, :n] = P.T
        rhs = np.r_[ys, np.zeros(d + 1)]
        try:
            self._weights = linalg.solve(A, rhs, assume_a="sym", check_finite=False)
        except linalg.LinAlgError:
            raise SurrogateError("RBF system is singular (duplicate or degenerate points)") from None

    def _mean_std(self, U):
        n = self.n_train
        c, b = self._weights[:n], self._weights[n:]
        # row-wise sums (not a BLAS product) make a point's prediction independent of its batch
        return np.sum(cdist(U, self._U) ** 3 * c, axis=1) + b[0] + np.sum(U * b[1:], axis=1)

    def _casadi_std(self, ca, u):
        n = self.n_train
        c, b = self._weights[:n], self._weights[n:]
        diff = ca.repmat(u.T, n, 1) - ca.DM(self._U)
        r2 = ca.sum2(diff * diff)
        # r³ = (r²)^1.5 keeps the derivative finite (zero) at the nodes, unlike sqrt(r²)³
        return ca.dot(ca.DM(c), r2**1.5) + float(b[0]) + ca.dot(ca.DM(b[1:]), u)


_TYPES = {cls.__name__: cls for cls in (GaussianProcess, RBFSurrogate)}


def surrogate_from_json(text: str):
    """Rebuild any surrogate of this module from :meth:`to_json` text (dispatch on its ``type``)."""
    try:
        kind = json.loads(text).get("type")
    except (TypeError, ValueError, AttributeError):
        raise SurrogateError("text is not a JSON object written by a surrogate's to_json()") from None
    if kind not in _TYPES:
        raise SurrogateError(f"JSON type = {kind!r} is invalid: expected one of {sorted(_TYPES)}")
    return _TYPES[kind].from_json(text)
