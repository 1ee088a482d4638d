"""One-variable regression surrogates: the paper's damping-effect forms (Tang 2020, sect. IV.C).

Models (``x`` the input, e.g. a damping ratio ξ [-] or a relative damping z [-]; ``y`` a response in its
own unit; every coefficient carries the unit that makes its term a ``y``):

- :class:`ExponentialDecay`: ``y = y0 + A1·exp(−x/tau1)`` (Tang 2020, eq 30), ``tau1 > 0`` [unit of x];
- :class:`ExponentialLinear`: ``y = p1·exp(−x/p2) + p3 + p4·x`` (Tang 2020, eq 31), ``p2 > 0`` [unit of x];
- :class:`Linear`: ``y = a + b·x`` (the paper's linear regressions, sect. IV.C).

Goodness of fit (Tang 2020, eqs 32–34): ``R² = 1 − RSS/TSS``, ``RSS = Σ (ŷ_i − y_i)²``,
``MSR = RSS/dof`` with ``dof = n − p`` (``p`` coefficients, ``n`` points).

Fitting
-------
``Model.fit(x, y)`` works on ``x̃ = (x − c)/s`` with ``s = max x − min x`` (the x-span) and ``c = min x``
for the exponentials (so ``x̃ ∈ [0, 1]`` and ``exp(−x̃/τ̃)`` lies in ``(0, 1]`` for every ``τ̃ > 0``: it
never overflows) or ``c = mean x`` for :class:`Linear`; ``y`` is standardised likewise. The decay length
is fitted as ``ln τ̃`` (``τ̃ = tau1/s``, resp. ``p2/s``) so it stays positive. Starting values need no
hints: the models are linear in all coefficients but the decay length, so for a log-spaced grid of
``τ̃ ∈ [0.01, 100]`` the linear coefficients are solved by linear least squares (variable projection);
Levenberg–Marquardt (``scipy.optimize.least_squares(method="lm")``, as in the paper) is started from up to
three local minima of that profile and the best optimum is kept. The coefficients are then transformed
back to the paper's form. Should every optimum decay so fast that the paper's amplitude at x = 0,
``A(min x)·exp(min x/τ)``, overflows (``|min x|/τ > 700``; only for an exponential that dies out within the
first sample), the fit is redone with a bounded trust-region solver at ``τ ≥ |min x|/700`` and flagged.
:class:`Linear` is solved in closed form (ordinary least squares).

Uncertainty: ``cov = MSR·(JᵀJ)⁻¹`` with ``J = ∂ŷ/∂θ`` at the optimum; it is computed on the scaled
problem and mapped to the paper's coefficients by the exact linear change of variables (delta method),
which equals ``MSR·(JᵀJ)⁻¹`` in the paper's coefficients but avoids their bad scaling.

Identifiability
---------------
A fit is *identifiable* when :attr:`~RegressionModel.flags` is empty. The checks use the scaled,
**centred coefficients** (the exponential amplitude at ``x = min x``, the decay length, the slope, …),
because the paper's ``A1``, ``p1``, ``a`` and ``p3`` are values extrapolated to ``x = 0``, which can lie
far outside the data: their correlations and relative errors then reflect the choice of the origin, not a
lack of information (a shift of x would change them, not the fitted curve). A fit is flagged when

- Levenberg–Marquardt did not converge, or fewer distinct x values than coefficients were given;
- the Jacobian is (numerically) rank-deficient: condition number of the column-equilibrated ``J`` above
  :data:`CONDITION_LIMIT`;
- a *shape* coefficient — the decay length (``tau1``, ``p2``) or the exponential amplitude at ``min x`` —
  has a relative standard error above :data:`RELATIVE_STDERR_LIMIT` (100 %). Offsets (``y0``, ``p3``,
  ``a``) and slopes (``p4``, ``b``) are not tested: a true value of 0 gives them an infinite relative
  error in a perfectly posed fit;
- two centred coefficients correlate with ``|corr| >`` :data:`CORRELATION_LIMIT` (0.999);
- the decay length is more than :data:`TAU_SPAN_LIMIT` (100) times the x-span (the exponential is nearly
  linear over the data) or less than 1/:data:`TAU_SPAN_LIMIT` of it (it dies out within the first sample).

A non-identifiable fit still predicts (the fitted *curve* is determined by the data), but
:meth:`~RegressionModel.summary` reports its coefficients as ``None`` with the reason.

Validity domain
---------------
:attr:`~RegressionModel.domain` is the fitted x-range ``(min x, max x)``. :meth:`~RegressionModel.predict`
and :meth:`~RegressionModel.derivative` warn with :class:`~surrogates.errors.SurrogateDomainWarning` for
any x outside it (a relative tolerance :data:`DOMAIN_RTOL` of the span is allowed at the ends), raise
:class:`~surrogates.errors.SurrogateDomainError` with ``strict=True``; :meth:`~RegressionModel.in_domain`
returns the boolean mask. :meth:`~RegressionModel.casadi` builds a symbolic expression and cannot check:
bound x to the domain in the optimisation problem.

Model choice
------------
:func:`select_model` fits candidates with at least ``p + 3`` points (the smallest n for which the AICc
correction ``2k(k+1)/(n − k − 1)``, ``k = p + 1``, is finite), ranks them by AICc and adds a
cross-validation RMSE (leave-one-out when ``n ≥`` :data:`CV_MIN_N`).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.optimize import least_squares

from surrogates._checks import _as_1d, _short
from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning, SurrogateError

__all__ = [
    "CONDITION_LIMIT",
    "CORRELATION_LIMIT",
    "CV_MIN_N",
    "DOMAIN_RTOL",
    "MIN_POINTS_MARGIN",
    "MODELS",
    "RELATIVE_STDERR_LIMIT",
    "TAU_SPAN_LIMIT",
    "CandidateResult",
    "ExponentialDecay",
    "ExponentialLinear",
    "Linear",
    "ModelSelection",
    "RegressionModel",
    "aicc",
    "model_from_json",
    "select_model",
]

RELATIVE_STDERR_LIMIT = 1.0
"""Largest relative standard error (1.0 = 100 %) of a shape coefficient of an identifiable fit."""

CORRELATION_LIMIT = 0.999
"""Largest |correlation| between two centred coefficients of an identifiable fit."""

TAU_SPAN_LIMIT = 100.0
"""An identifiable decay length lies within ``[span/TAU_SPAN_LIMIT, TAU_SPAN_LIMIT·span]``."""

CONDITION_LIMIT = 1e12
"""Largest condition number of the column-equilibrated Jacobian before ``JᵀJ`` counts as singular."""

DOMAIN_RTOL = 1e-9
"""Tolerance, relative to the x-span, by which x may pass the ends of the domain without a warning."""

CV_MIN_N = 10
""":func:`select_model` adds a leave-one-out RMSE by default from this many points on."""

MIN_POINTS_MARGIN = 3
""":func:`select_model` fits a form with p coefficients only with ``n ≥ p + MIN_POINTS_MARGIN`` points."""

JSON_FORMAT = "surrogates.regression"
JSON_VERSION = 1

_TAU_GRID = np.geomspace(1e-2, 1e2, 49)  # candidate τ̃ = τ/span for the starting values
_EXP_LIMIT = 700.0  # |min x|/τ above which A1 = A(min x)·exp(min x/τ) or exp(−min x/τ) leave the float range
_N_STARTS = 3
_MAX_NFEV = 1000


# ---------------------------------------------------------------------------------------- validation


def _check_xy(x: object, y: object, p: int, model: str) -> tuple[np.ndarray, np.ndarray]:
    x = _as_1d("x", x)
    y = _as_1d("y", y)
    if x.size != y.size:
        raise SurrogateError(f"len(x) = {x.size}, len(y) = {y.size} is invalid: x and y must have the same length")
    if x.size <= p:
        raise SurrogateError(
            f"n = {x.size} is invalid for {model}: needs more points than its p = {p} coefficients (n > p)"
        )
    if np.ptp(x) <= 0.0:
        raise SurrogateError(f"x = {_short(x)} is invalid: needs at least 2 distinct values")
    return x, y


def _json_float(v: float) -> float | str:
    v = float(v)
    return v if math.isfinite(v) else repr(v)  # 'inf', '-inf', 'nan': strict JSON has no such numbers


def _from_json_float(field: str, v: object) -> float:
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):
        return float(v)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SurrogateError(f"{field} = {v!r} is invalid: must be a number")
    return float(v)


# -------------------------------------------------------------------------------------- linear algebra


def _normal_inverse(jac: np.ndarray) -> tuple[np.ndarray | None, float]:
    """``(JᵀJ)⁻¹`` via the SVD of the column-equilibrated J, and its condition number (None if singular)."""
    d = np.linalg.norm(jac, axis=0)
    if not np.all(d > 0) or not np.all(np.isfinite(jac)):
        return None, math.inf
    _, sv, vt = np.linalg.svd(jac / d, full_matrices=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    if cond > CONDITION_LIMIT:
        return None, cond
    inv = (vt.T / sv**2) @ vt
    return inv / np.outer(d, d), cond


def _correlation(m: np.ndarray) -> np.ndarray:
    sd = np.sqrt(np.diag(m))
    with np.errstate(divide="ignore", invalid="ignore"):
        c = m / np.outer(sd, sd)
    c = np.clip(c, -1.0, 1.0)
    np.fill_diagonal(c, 1.0)
    return c


def _lstsq(basis: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    beta = np.linalg.lstsq(basis, y, rcond=None)[0]
    r = basis @ beta - y
    return beta, float(r @ r)


def _fit_projected_exponential(xt: np.ndarray, yt: np.ndarray, fixed: list[np.ndarray], k_e: int, v_min: float):
    """Fit ``ỹ = Σ_j β_j·B_j`` with ``B_{k_e} = exp(−x̃/v)`` and the ``fixed`` columns elsewhere.

    Starting values: for a log grid of ``v`` the ``β`` solve a linear least-squares problem; LM on
    ``(β, ln v)`` starts from the best local minima of that profile. Optima with ``v < v_min`` (where the
    paper's amplitude at x = 0 would overflow) are discarded; if no start gives an admissible optimum, the
    fit is redone by a bounded trust-region solver with ``v ≥ v_min``.

    Returns ``(β, v, converged, message, at_bound)``.
    """

    def basis(v: float) -> np.ndarray:
        cols = list(fixed)
        cols.insert(k_e, np.exp(-xt / v))
        return np.column_stack(cols)

    def v_of(z: np.ndarray) -> float:
        return math.exp(min(max(z[-1], -700.0), 700.0))

    def resid(z: np.ndarray) -> np.ndarray:
        return basis(v_of(z)) @ z[:-1] - yt

    def jac(z: np.ndarray) -> np.ndarray:
        v = v_of(z)
        b = basis(v)
        return np.column_stack([b, z[k_e] * b[:, k_e] * xt / v])  # ∂/∂ln v of β·exp(−x̃/v)

    grid_v = _TAU_GRID[_TAU_GRID >= v_min]
    if grid_v.size < 3:
        grid_v = v_min * np.geomspace(1.0, 1e4, 9)
    grid = [_lstsq(basis(v), yt) for v in grid_v]
    rss = np.array([g[1] for g in grid])
    m = len(rss)
    minima = [i for i in range(m) if (i == 0 or rss[i] <= rss[i - 1]) and (i == m - 1 or rss[i] <= rss[i + 1])]
    starts = [np.append(grid[i][0], math.log(grid_v[i])) for i in sorted(minima, key=lambda j: rss[j])[:_N_STARTS]]
    opts = dict(jac=jac, x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=_MAX_NFEV)
    best = None
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        for z0 in starts:
            res = least_squares(resid, z0, method="lm", **opts)
            if np.all(np.isfinite(res.x)) and v_of(res.x) >= v_min and (best is None or res.cost < best.cost):
                best = res
        at_bound = best is None
        if at_bound:
            lb = np.full(starts[0].size, -np.inf)
            lb[-1] = math.log(v_min)
            z0 = starts[0].copy()
            z0[-1] = max(z0[-1], lb[-1] + 1e-9)
            best = least_squares(resid, z0, method="trf", bounds=(lb, np.inf), **opts)
    if not np.all(np.isfinite(best.x)):
        raise SurrogateError("y is invalid: the least-squares solver produced no finite optimum from any start")
    return best.x[:-1], max(v_of(best.x), v_min), bool(best.status > 0), str(best.message), at_bound


# ------------------------------------------------------------------------------------------- models


@dataclass(frozen=True)
class RegressionModel:
    """Base of the fitted one-variable regression models (do not instantiate; use ``Model.fit``).

    Attributes
    ----------
    coefficients : tuple of float
        Fitted coefficients in the order of :attr:`param_names` (paper's form, units of x and y).
    covariance : tuple of tuple of float
        Their covariance ``MSR·(JᵀJ)⁻¹`` (``inf``/``nan`` when ``JᵀJ`` is singular).
    correlation : tuple of tuple of float
        Their correlation matrix (same order).
    n : int
        Number of data points.
    rss, tss : float
        Residual and total sum of squares [unit of y²] (Tang 2020, eq 33 and eq 32).
    domain : tuple of float
        Fitted x-range ``(min x, max x)``: the validity domain.
    issues : tuple of str
        Identifiability problems found at fit time (empty when identifiable); see :attr:`flags`.
    """

    coefficients: tuple[float, ...]
    covariance: tuple[tuple[float, ...], ...]
    correlation: tuple[tuple[float, ...], ...]
    n: int
    rss: float
    tss: float
    domain: tuple[float, float]
    issues: tuple[str, ...] = ()

    name: ClassVar[str] = ""
    param_names: ClassVar[tuple[str, ...]] = ()
    equation: ClassVar[str] = ""
    reference: ClassVar[str] = ""
    _tau_index: ClassVar[int | None] = None  # index of the decay length, if any
    _shape_indices: ClassVar[tuple[int, ...]] = ()  # coefficients with a relative-stderr check

    def __post_init__(self):
        if type(self) is RegressionModel:
            raise TypeError("RegressionModel is abstract: use ExponentialDecay, ExponentialLinear or Linear")
        p = len(self.param_names)
        coef = tuple(float(v) for v in self.coefficients)
        if len(coef) != p or not all(math.isfinite(v) for v in coef):
            raise SurrogateError(f"coefficients = {self.coefficients!r} is invalid: must be {p} finite numbers")
        for field in ("covariance", "correlation"):
            m = np.asarray(getattr(self, field), dtype=float)
            if m.shape != (p, p):
                raise SurrogateError(f"{field} has shape {m.shape}: must be ({p}, {p}) for {self.name}")
            object.__setattr__(self, field, tuple(tuple(float(v) for v in row) for row in m))
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n <= p:
            raise SurrogateError(f"n = {self.n!r} is invalid: must be an integer > p = {p}")
        lo, hi = (float(v) for v in self.domain)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise SurrogateError(f"domain = {self.domain!r} is invalid: must be finite (low, high) with low < high")
        for field in ("rss", "tss"):
            v = float(getattr(self, field))
            if not (math.isfinite(v) and v >= 0.0):
                raise SurrogateError(f"{field} = {getattr(self, field)!r} is invalid: must be finite and >= 0")
            object.__setattr__(self, field, v)
        if self._tau_index is not None and coef[self._tau_index] <= 0.0:
            name = self.param_names[self._tau_index]
            raise SurrogateError(f"{name} = {coef[self._tau_index]!r} is invalid: must be > 0")
        object.__setattr__(self, "coefficients", coef)
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "domain", (lo, hi))
        object.__setattr__(self, "issues", tuple(str(s) for s in self.issues))

    # ---------------------------------------------------------------- model-specific pieces

    @staticmethod
    def _f(c, x):  # pragma: no cover - interface
        raise NotImplementedError

    @staticmethod
    def _df(c, x):  # pragma: no cover - interface
        raise NotImplementedError

    @staticmethod
    def _symbolic(c, x, ca):  # pragma: no cover - interface
        raise NotImplementedError

    @staticmethod
    def _centre(x: np.ndarray) -> float:
        return float(np.min(x))

    @classmethod
    def _fit_scaled(cls, xt, yt, v_min):  # pragma: no cover - interface
        """Scaled coefficients θ̃ (decay length as τ̃ ≥ v_min, not its log), converged, message, at_bound."""
        raise NotImplementedError

    @staticmethod
    def _jac_scaled(t, xt):  # pragma: no cover - interface
        """``∂ỹ/∂θ̃`` (n × p)."""
        raise NotImplementedError

    @staticmethod
    def _unscale(t, c, s, ym, ys):  # pragma: no cover - interface
        """Paper coefficients θ(θ̃) and ``G = ∂θ/∂θ̃`` for ``x̃ = (x − c)/s``, ``ỹ = (y − ym)/ys``."""
        raise NotImplementedError

    # --------------------------------------------------------------------------------- fitting

    @classmethod
    def min_points(cls) -> int:
        """Fewest points :func:`select_model` fits this form with: ``p + 3`` (finite AICc)."""
        return len(cls.param_names) + MIN_POINTS_MARGIN

    @classmethod
    def fit(cls, x, y) -> "RegressionModel":
        """Least-squares fit of the model to ``(x, y)``.

        Parameters
        ----------
        x, y : array_like, shape (n,)
            Finite data, same length, ``n > p`` (p = number of coefficients), at least 2 distinct x.

        Returns
        -------
        RegressionModel
            The fitted, frozen model of this class (see :attr:`flags` for identifiability).

        Raises
        ------
        SurrogateError
            For invalid data, or when the fitted coefficients cannot be represented in the paper's form
            (an exponential with ``|min x|/τ > 700``, whose amplitude at x = 0 overflows: shift x towards 0).
        """
        if cls is RegressionModel:
            raise TypeError("RegressionModel is abstract: use ExponentialDecay, ExponentialLinear or Linear")
        p = len(cls.param_names)
        x, y = _check_xy(x, y, p, cls.name)
        n = x.size
        lo, hi = float(np.min(x)), float(np.max(x))
        s = hi - lo
        c = cls._centre(x)
        ym = float(np.mean(y))
        ys = float(np.std(y))
        if not ys > 0.0:
            ys = abs(ym) if ym != 0.0 else 1.0
        xt, yt = (x - c) / s, (y - ym) / ys

        v_min = abs(lo) / (_EXP_LIMIT * s)  # smallest τ/span for which A1 = A(min x)·exp(min x/τ) is finite
        t, converged, message, at_bound = cls._fit_scaled(xt, yt, v_min)
        theta, g = cls._unscale(t, c, s, ym, ys)
        cls._check_representable(theta, lo, hi)
        resid = cls._f(theta, x) - y
        rss = float(resid @ resid)
        tss = float(np.sum((y - ym) ** 2))
        dof = n - p

        inv, cond = _normal_inverse(cls._jac_scaled(t, xt))
        if inv is None:
            cov_t = np.full((p, p), math.nan)
            np.fill_diagonal(cov_t, math.inf)
            cov = cov_t.copy()
            corr = np.full((p, p), math.nan)
            np.fill_diagonal(corr, 1.0)
            corr_t = corr
        else:
            cov_t = rss / ys**2 / dof * inv
            with np.errstate(over="ignore", invalid="ignore"):
                cov = g @ cov_t @ g.T
                corr = _correlation(g @ inv @ g.T)  # from (JᵀJ)⁻¹: defined even when RSS = 0
            corr_t = _correlation(inv)

        issues = cls._identifiability(t, cov_t, corr_t, cond, converged, message, x, s)
        if at_bound:
            tn = cls.param_names[cls._tau_index]
            issues.append(
                f"{tn} is held at its lower bound |min x|/{_EXP_LIMIT:g} = {theta[cls._tau_index]:.4g}: the "
                f"unconstrained optimum decays faster, which the paper's form ({cls.reference}) cannot represent"
            )
        return cls(coefficients=tuple(theta), covariance=cov, correlation=corr, n=n, rss=rss, tss=tss,
                   domain=(lo, hi), issues=tuple(issues))

    @classmethod
    def _check_representable(cls, theta: np.ndarray, lo: float, hi: float) -> None:
        names = cls.param_names
        bad = [f"{k} = {v!r}" for k, v in zip(names, theta) if not math.isfinite(v)]
        if cls._tau_index is not None:
            tau = theta[cls._tau_index]
            ratio = abs(lo) / tau if tau > 0 else math.inf  # the amplitude at x = 0 is A(min x)·exp(min x/τ)
            if not ratio <= _EXP_LIMIT:
                tn = names[cls._tau_index]
                raise SurrogateError(
                    f"x = [{lo:.6g}, {hi:.6g}] is invalid for {cls.name}: the fitted {tn} = {tau:.4g} gives "
                    f"|min x|/{tn} = {ratio:.3g} > {_EXP_LIMIT:g}, so the paper's form ({cls.reference}) "
                    f"overflows; shift x towards 0 (e.g. fit x − {lo:.6g})"
                )
        if bad:
            raise SurrogateError(f"y is invalid for {cls.name}: the fit gives non-finite {', '.join(bad)}")

    @classmethod
    def _identifiability(cls, t, cov_t, corr_t, cond, converged, message, x, span) -> list[str]:
        names = cls.param_names
        p = len(names)
        issues = []
        if not converged:
            issues.append(f"Levenberg–Marquardt did not converge ({message})")
        distinct = np.unique(x).size
        if distinct < p:
            issues.append(f"only {distinct} distinct x values for p = {p} coefficients")
        if not math.isfinite(cond) or cond > CONDITION_LIMIT:
            issues.append(
                f"the Jacobian is rank-deficient (condition number {cond:.3g} > {CONDITION_LIMIT:.0e}): "
                f"standard errors undefined"
            )
        else:
            se_t = np.sqrt(np.diag(cov_t))
            for i in cls._shape_indices:
                rel = se_t[i] / abs(t[i]) if t[i] != 0 else math.inf
                if rel > RELATIVE_STDERR_LIMIT:
                    label = cls._shape_label(i)
                    issues.append(
                        f"relative standard error of {label} is {100 * rel:.3g} % > {100 * RELATIVE_STDERR_LIMIT:g} %"
                    )
            off = np.abs(corr_t - np.eye(p))
            i, j = np.unravel_index(int(np.nanargmax(off)), off.shape) if p > 1 else (0, 0)
            if p > 1 and off[i, j] > CORRELATION_LIMIT:
                issues.append(
                    f"|corr({names[min(i, j)]}, {names[max(i, j)]})| = {off[i, j]:.6f} > {CORRELATION_LIMIT} "
                    f"(centred coefficients)"
                )
        if cls._tau_index is not None:
            tn = names[cls._tau_index]
            ratio = t[cls._tau_index]  # τ̃ = τ/span
            tau = ratio * span
            if ratio > TAU_SPAN_LIMIT:
                issues.append(
                    f"{tn} = {tau:.4g} is {ratio:.3g} × the x-span {span:.4g} (> {TAU_SPAN_LIMIT:g}×): "
                    f"the exponential is nearly linear over the domain"
                )
            elif ratio < 1.0 / TAU_SPAN_LIMIT:
                issues.append(
                    f"{tn} = {tau:.4g} is only {ratio:.3g} × the x-span {span:.4g} (< 1/{TAU_SPAN_LIMIT:g}): "
                    f"the exponential dies out within the first sample"
                )
        return issues

    @classmethod
    def _shape_label(cls, i: int) -> str:
        name = cls.param_names[i]
        return name if i == cls._tau_index else f"{name} (exponential amplitude at x = min x)"

    # ----------------------------------------------------------------------------- statistics

    @property
    def p(self) -> int:
        """Number of coefficients."""
        return len(self.param_names)

    @property
    def dof(self) -> int:
        """Degrees of freedom ``n − p`` (Tang 2020, eq 34)."""
        return self.n - self.p

    @property
    def msr(self) -> float:
        """Mean square of residuals ``RSS/dof`` [unit of y²] (Tang 2020, eq 34)."""
        return self.rss / self.dof

    @property
    def r2(self) -> float:
        """Coefficient of determination ``1 − RSS/TSS`` (Tang 2020, eq 32); nan for constant y."""
        return 1.0 - self.rss / self.tss if self.tss > 0 else math.nan

    @property
    def params(self) -> dict[str, float]:
        """Coefficients by name (a fresh dict)."""
        return dict(zip(self.param_names, self.coefficients))

    @property
    def stderr(self) -> dict[str, float]:
        """Standard errors ``sqrt(diag(MSR·(JᵀJ)⁻¹))`` by name (``inf`` when not defined)."""
        return dict(zip(self.param_names, (math.sqrt(max(self.covariance[i][i], 0.0)) for i in range(self.p))))

    @property
    def cov(self) -> np.ndarray:
        """Covariance matrix of the coefficients, ``p × p`` in the order of :attr:`param_names`."""
        return np.array(self.covariance)

    @property
    def corr(self) -> np.ndarray:
        """Correlation matrix of the coefficients: a ``p × p`` array in the order of :attr:`param_names`."""
        return np.array(self.correlation)

    @property
    def flags(self) -> list[str]:
        """Identifiability problems, each stating its reason (empty list when identifiable)."""
        return list(self.issues)

    @property
    def identifiable(self) -> bool:
        """True when no identifiability check failed (see the module docstring)."""
        return not self.issues

    def conf_int(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Wald intervals ``coef ± t_{(1+level)/2, dof}·stderr`` by name."""
        from scipy.stats import t as student_t

        if isinstance(level, bool) or not isinstance(level, (int, float)) or not 0.0 < level < 1.0:
            raise SurrogateError(f"level = {level!r} is invalid: must be a number in (0, 1)")
        q = float(student_t.ppf(0.5 + 0.5 * level, self.dof))
        return {k: (v - q * e, v + q * e) for (k, v), e in zip(self.params.items(), self.stderr.values())}

    # ---------------------------------------------------------------------------- evaluation

    def in_domain(self, x) -> np.ndarray:
        """Boolean mask (same shape as x): x inside :attr:`domain` (± ``DOMAIN_RTOL``·span)."""
        xa = np.asarray(x, dtype=float)
        lo, hi = self.domain
        tol = DOMAIN_RTOL * (hi - lo)
        return (xa >= lo - tol) & (xa <= hi + tol)

    def _input(self, x, strict: bool, what: str):
        try:
            xa = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise SurrogateError(f"x = {_short(x)} is invalid: must be a number or an array of numbers") from None
        if not np.all(np.isfinite(xa)):
            raise SurrogateError(f"x = {_short(xa)} is invalid: must be finite")
        inside = self.in_domain(xa)
        if not np.all(inside):
            out = xa[~inside]
            msg = (f"{self.name}.{what}: {out.size} of {xa.size} x outside the validity domain "
                   f"[{self.domain[0]:.6g}, {self.domain[1]:.6g}] (e.g. x = {out.flat[0]:.6g}): extrapolation")
            if strict:
                raise SurrogateDomainError(f"x = {_short(xa)} is invalid: {msg}")
            warnings.warn(msg, SurrogateDomainWarning, stacklevel=3)
        return xa

    @staticmethod
    def _output(values, xa: np.ndarray):
        return float(values) if xa.ndim == 0 else np.asarray(values, dtype=float)

    def predict(self, x, *, strict: bool = False):
        """Model value ``y(x)`` [unit of y].

        Parameters
        ----------
        x : float or array_like
            Input(s) [unit of x]; finite.
        strict : bool
            Raise :class:`~surrogates.errors.SurrogateDomainError` instead of warning
            (:class:`~surrogates.errors.SurrogateDomainWarning`) for x outside :attr:`domain`.

        Returns
        -------
        float or ndarray
            A float for a scalar x, else an array of x's shape.
        """
        xa = self._input(x, strict, "predict")
        return self._output(self._f(self.coefficients, xa), xa)

    def derivative(self, x, *, strict: bool = False):
        """Analytic slope ``dy/dx`` [unit of y per unit of x]; domain handling as :meth:`predict`."""
        xa = self._input(x, strict, "derivative")
        return self._output(self._df(self.coefficients, xa) + 0.0 * xa, xa)

    def elasticity(self, x, *, strict: bool = False):
        """Elasticity ``(x/y)·dy/dx = d ln y/d ln x`` [-] (a normalised sensitivity, cf. Tang 2020, sect. IV.D)."""
        xa = self._input(x, strict, "elasticity")
        with np.errstate(divide="ignore", invalid="ignore"):
            e = xa * self._df(self.coefficients, xa) / self._f(self.coefficients, xa)
        return self._output(e, xa)

    def casadi(self, x):
        """CasADi expression of the fitted model in the symbol ``x`` (``casadi.SX``/``MX``/``DM`` or a float).

        No domain check is possible on a symbol: bound x to :attr:`domain` in the optimisation problem.
        """
        import casadi as ca

        return self._symbolic(self.coefficients, x, ca)

    # --------------------------------------------------------------------------------- report

    def summary(self) -> dict:
        """Report record: equation, fit statistics (eqs 32–34), domain and coefficients.

        When the fit is not identifiable, ``status`` is ``"not identifiable"``, ``reason`` joins the
        :attr:`flags`, and every entry of ``coefficients`` is ``None``: the coefficient values are not
        meaningful then (the fitted curve still is, within :attr:`domain`).
        """
        ok = self.identifiable
        coefficients = {}
        for (k, v), e in zip(self.params.items(), self.stderr.values()):
            rel = e / abs(v) if v != 0 else math.inf
            coefficients[k] = {"value": v, "stderr": e, "rel_stderr": rel} if ok else None
        return {
            "model": self.name,
            "equation": self.equation,
            "reference": self.reference,
            "n": self.n,
            "p": self.p,
            "dof": self.dof,
            "domain": list(self.domain),
            "r2": self.r2,
            "rss": self.rss,
            "msr": self.msr,
            "identifiable": ok,
            "status": "ok" if ok else "not identifiable",
            "reason": None if ok else "; ".join(self.issues),
            "coefficients": coefficients,
            "flags": self.flags,
        }

    # ----------------------------------------------------------------------------------- JSON

    def to_json(self) -> str:
        """Strict JSON text (non-finite numbers as the strings ``"inf"``, ``"-inf"``, ``"nan"``)."""
        record = {
            "format": JSON_FORMAT,
            "version": JSON_VERSION,
            "model": self.name,
            "params": {k: _json_float(v) for k, v in self.params.items()},
            "covariance": [[_json_float(v) for v in row] for row in self.covariance],
            "correlation": [[_json_float(v) for v in row] for row in self.correlation],
            "n": self.n,
            "rss": _json_float(self.rss),
            "tss": _json_float(self.tss),
            "domain": [_json_float(v) for v in self.domain],
            "flags": list(self.issues),
        }
        return json.dumps(record, allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> "RegressionModel":
        """Inverse of :meth:`to_json` (exact: same coefficients, same predictions)."""
        record = _parse_json(text)
        if cls is RegressionModel:
            return _model_class(record.get("model"), "model")._from_record(record)
        if record.get("model") != cls.name:
            raise SurrogateError(
                f"model = {record.get('model')!r} is invalid for {cls.name}.from_json: use model_from_json"
            )
        return cls._from_record(record)

    @classmethod
    def _from_record(cls, record: dict) -> "RegressionModel":
        params = record.get("params")
        if not isinstance(params, dict) or set(params) != set(cls.param_names):
            raise SurrogateError(f"params = {params!r} is invalid: must hold exactly {list(cls.param_names)}")
        try:
            matrix = {k: [[_from_json_float(k, v) for v in row] for row in record[k]]
                      for k in ("covariance", "correlation")}
            return cls(
                coefficients=tuple(_from_json_float(f"params.{k}", params[k]) for k in cls.param_names),
                covariance=matrix["covariance"],
                correlation=matrix["correlation"],
                n=record["n"],
                rss=_from_json_float("rss", record["rss"]),
                tss=_from_json_float("tss", record["tss"]),
                domain=tuple(_from_json_float("domain", v) for v in record["domain"]),
                issues=tuple(record.get("flags", ())),
            )
        except (KeyError, TypeError) as exc:
            raise SurrogateError(f"text is invalid: a {cls.name} record needs {exc}") from None


@dataclass(frozen=True)
class ExponentialDecay(RegressionModel):
    """``y = y0 + A1·exp(−x/tau1)`` (Tang 2020, eq 30).

    ``y0`` [unit of y] is the asymptote for x → ∞, ``A1`` [unit of y] the exponential amplitude at
    ``x = 0`` (extrapolated), ``tau1 > 0`` [unit of x] the decay length. Scaled coefficients
    ``θ̃ = (u0, u1, τ̃)`` of ``ỹ = u0 + u1·exp(−x̃/τ̃)``, ``x̃ = (x − min x)/span``.
    """

    name: ClassVar[str] = "ExponentialDecay"
    param_names: ClassVar[tuple[str, ...]] = ("y0", "A1", "tau1")
    equation: ClassVar[str] = "y = y0 + A1*exp(-x/tau1)"
    reference: ClassVar[str] = "Tang 2020, eq 30"
    _tau_index: ClassVar[int | None] = 2
    _shape_indices: ClassVar[tuple[int, ...]] = (1, 2)

    @staticmethod
    def _f(c, x):
        return c[0] + c[1] * np.exp(-x / c[2])

    @staticmethod
    def _df(c, x):
        return -(c[1] / c[2]) * np.exp(-x / c[2])

    @staticmethod
    def _symbolic(c, x, ca):
        return c[0] + c[1] * ca.exp(-x / c[2])

    @classmethod
    def _fit_scaled(cls, xt, yt, v_min):
        (u0, u1), v, ok, msg, at_bound = _fit_projected_exponential(xt, yt, [np.ones_like(xt)], 1, v_min)
        return np.array([u0, u1, v]), ok, msg, at_bound

    @staticmethod
    def _jac_scaled(t, xt):
        e = np.exp(-xt / t[2])
        return np.column_stack([np.ones_like(xt), e, t[1] * e * xt / t[2] ** 2])

    @staticmethod
    def _unscale(t, c, s, ym, ys):
        u0, u1, v = t
        with np.errstate(over="ignore"):
            big = np.exp(c / (s * v))  # A1 = A(min x)·exp(min x/tau1)
        theta = np.array([ym + ys * u0, ys * u1 * big, s * v])
        g = np.zeros((3, 3))
        g[0, 0] = ys
        g[1, 1] = ys * big
        with np.errstate(over="ignore", invalid="ignore"):  # an overflowing A1 is caught by _check_representable
            g[1, 2] = ys * u1 * big * (-c / (s * v**2))
        g[2, 2] = s
        return theta, g


@dataclass(frozen=True)
class ExponentialLinear(RegressionModel):
    """``y = p1·exp(−x/p2) + p3 + p4·x`` (Tang 2020, eq 31).

    ``p1`` [unit of y] is the exponential amplitude at ``x = 0`` (extrapolated), ``p2 > 0`` [unit of x]
    the decay length, ``p3`` [unit of y] the linear part's intercept at ``x = 0``, ``p4`` [unit of y per
    unit of x] its slope. Scaled coefficients ``θ̃ = (q1, τ̃, q3, q4)`` of
    ``ỹ = q1·exp(−x̃/τ̃) + q3 + q4·x̃``, ``x̃ = (x − min x)/span``.
    """

    name: ClassVar[str] = "ExponentialLinear"
    param_names: ClassVar[tuple[str, ...]] = ("p1", "p2", "p3", "p4")
    equation: ClassVar[str] = "y = p1*exp(-x/p2) + p3 + p4*x"
    reference: ClassVar[str] = "Tang 2020, eq 31"
    _tau_index: ClassVar[int | None] = 1
    _shape_indices: ClassVar[tuple[int, ...]] = (0, 1)

    @staticmethod
    def _f(c, x):
        return c[0] * np.exp(-x / c[1]) + c[2] + c[3] * x

    @staticmethod
    def _df(c, x):
        return -(c[0] / c[1]) * np.exp(-x / c[1]) + c[3]

    @staticmethod
    def _symbolic(c, x, ca):
        return c[0] * ca.exp(-x / c[1]) + c[2] + c[3] * x

    @classmethod
    def _fit_scaled(cls, xt, yt, v_min):
        (q1, q3, q4), v, ok, msg, at_bound = _fit_projected_exponential(xt, yt, [np.ones_like(xt), xt], 0, v_min)
        return np.array([q1, v, q3, q4]), ok, msg, at_bound

    @staticmethod
    def _jac_scaled(t, xt):
        e = np.exp(-xt / t[1])
        return np.column_stack([e, t[0] * e * xt / t[1] ** 2, np.ones_like(xt), xt])

    @staticmethod
    def _unscale(t, c, s, ym, ys):
        q1, v, q3, q4 = t
        with np.errstate(over="ignore"):
            big = np.exp(c / (s * v))  # p1 = A(min x)·exp(min x/p2)
        theta = np.array([ys * q1 * big, s * v, ym + ys * (q3 - q4 * c / s), ys * q4 / s])
        g = np.zeros((4, 4))
        g[0, 0] = ys * big
        with np.errstate(over="ignore", invalid="ignore"):  # an overflowing p1 is caught by _check_representable
            g[0, 1] = ys * q1 * big * (-c / (s * v**2))
        g[1, 1] = s
        g[2, 2] = ys
        g[2, 3] = -ys * c / s
        g[3, 3] = ys / s
        return theta, g


@dataclass(frozen=True)
class Linear(RegressionModel):
    """``y = a + b·x`` (the paper's linear regressions, Tang 2020, sect. IV.C).

    ``a`` [unit of y] is the intercept at ``x = 0``, ``b`` [unit of y per unit of x] the slope. Solved in
    closed form on ``x̃ = (x − mean x)/span``, where the scaled coefficients are uncorrelated.
    """

    name: ClassVar[str] = "Linear"
    param_names: ClassVar[tuple[str, ...]] = ("a", "b")
    equation: ClassVar[str] = "y = a + b*x"
    reference: ClassVar[str] = "Tang 2020, sect. IV.C (linear regression)"

    @staticmethod
    def _f(c, x):
        return c[0] + c[1] * x

    @staticmethod
    def _df(c, x):
        return c[1] + 0.0 * x

    @staticmethod
    def _symbolic(c, x, ca):
        return c[0] + c[1] * x

    @staticmethod
    def _centre(x):
        return float(np.mean(x))

    @classmethod
    def _fit_scaled(cls, xt, yt, v_min):
        beta, _ = _lstsq(np.column_stack([np.ones_like(xt), xt]), yt)
        return beta, True, "closed form", False

    @staticmethod
    def _jac_scaled(t, xt):
        return np.column_stack([np.ones_like(xt), xt])

    @staticmethod
    def _unscale(t, c, s, ym, ys):
        a, b = t
        theta = np.array([ym + ys * (a - b * c / s), ys * b / s])
        g = np.array([[ys, -ys * c / s], [0.0, ys / s]])
        return theta, g


MODELS: dict[str, type[RegressionModel]] = {
    "ExponentialDecay": ExponentialDecay,
    "ExponentialLinear": ExponentialLinear,
    "Linear": Linear,
}
"""Registry of the regression forms by name (the ``"model"`` field of their JSON)."""


def _model_class(name: object, argument: str) -> type[RegressionModel]:
    if isinstance(name, type) and name in MODELS.values():
        return name
    if isinstance(name, str) and name in MODELS:
        return MODELS[name]
    raise SurrogateError(f"{argument} = {name!r} is invalid: unknown model (known: {', '.join(MODELS)})")


def _parse_json(text: str) -> dict:
    if not isinstance(text, (str, bytes, bytearray)):
        raise SurrogateError(f"text = {_short(text)} is invalid: must be JSON text")
    try:
        record = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SurrogateError(f"text is invalid: not JSON ({exc})") from None
    if not isinstance(record, dict):
        raise SurrogateError(f"text = {_short(text)} is invalid: must hold a JSON object")
    if record.get("format", JSON_FORMAT) != JSON_FORMAT or record.get("version", JSON_VERSION) != JSON_VERSION:
        raise SurrogateError(
            f"format/version = {record.get('format')!r}/{record.get('version')!r} is invalid: "
            f"expected {JSON_FORMAT!r}/{JSON_VERSION}"
        )
    return record


def model_from_json(text: str) -> RegressionModel:
    """Rebuild a fitted model from :meth:`RegressionModel.to_json` text, dispatching on its ``"model"`` field."""
    record = _parse_json(text)
    return _model_class(record.get("model"), "model")._from_record(record)


# ---------------------------------------------------------------------------------- model choice


def aicc(rss: float, n: int, p: int) -> float:
    """Corrected Akaike criterion of a least-squares fit with p coefficients.

    ``AICc = n·ln(RSS/n) + 2k + 2k(k+1)/(n − k − 1)`` with ``k = p + 1`` (the coefficients and the noise
    variance); needs ``n > k + 1 = p + 2``. Lower is better; only differences between models fitted to the
    same data matter.
    """
    k = p + 1
    if n - k - 1 <= 0:
        raise SurrogateError(f"n = {n} is invalid for AICc with p = {p}: needs n > p + 2")
    if not rss > 0.0:
        raise SurrogateError(f"rss = {rss!r} is invalid for AICc: must be > 0")
    return n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)


@dataclass(frozen=True)
class CandidateResult:
    """One row of a :class:`ModelSelection`.

    Attributes
    ----------
    name : str
        Model name (key of :data:`MODELS`).
    status : str
        ``"fitted"``, ``"skipped"`` (fewer than :meth:`~RegressionModel.min_points` points) or ``"failed"``.
    model : RegressionModel or None
        The fit on all data (None unless fitted).
    aicc, delta_aicc : float
        AICc and its excess over the winner's (nan unless fitted).
    cv_rmse : float or None
        Cross-validation RMSE [unit of y] (None without cross-validation; nan when a fold failed).
    note : str
        Why a candidate was skipped or failed, or its identifiability flags.
    """

    name: str
    status: str
    model: RegressionModel | None = None
    aicc: float = math.nan
    delta_aicc: float = math.nan
    cv_rmse: float | None = None
    note: str = ""


@dataclass(frozen=True)
class ModelSelection:
    """Result of :func:`select_model`.

    Attributes
    ----------
    candidates : tuple of CandidateResult
        Ranked: fitted identifiable models by AICc, then fitted non-identifiable ones by AICc, then
        failed and skipped ones.
    winner : RegressionModel
        The chosen fit (``candidates[0].model``).
    reason : str
        One line stating why it won.
    cv : str or None
        ``"LOO"``, ``"k-fold"`` (e.g. ``"5-fold"``) or None.
    """

    candidates: tuple[CandidateResult, ...]
    winner: RegressionModel
    reason: str
    cv: str | None = None

    @property
    def winner_name(self) -> str:
        return self.winner.name

    @property
    def table(self) -> list[dict]:
        """Ranking table, one dict per candidate (``pandas.DataFrame(selection.table)`` for a report)."""
        rows = []
        for rank, c in enumerate(self.candidates, start=1):
            m = c.model
            rows.append({
                "rank": rank if c.status == "fitted" else None,
                "model": c.name,
                "status": c.status,
                "p": len(MODELS[c.name].param_names),
                "min_n": MODELS[c.name].min_points(),
                "identifiable": m.identifiable if m is not None else None,
                "r2": m.r2 if m is not None else None,
                "rss": m.rss if m is not None else None,
                "msr": m.msr if m is not None else None,
                "aicc": c.aicc,
                "delta_aicc": c.delta_aicc,
                "cv_rmse": c.cv_rmse,
                "note": c.note,
            })
        return rows


def _folds(n: int, x: np.ndarray, cv: object) -> tuple[list[np.ndarray], str] | tuple[None, None]:
    if cv is None:
        cv = "loo" if n >= CV_MIN_N else False
    if cv is False:
        return None, None
    if cv == "loo":
        return [np.array([i]) for i in range(n)], "LOO"
    if isinstance(cv, (int, np.integer)) and not isinstance(cv, bool) and 2 <= cv <= n:
        order = np.argsort(x, kind="stable")
        return [order[i::cv] for i in range(int(cv))], f"{int(cv)}-fold"  # interleaved in x
    raise SurrogateError(f"cv = {cv!r} is invalid: must be None (auto), False, 'loo' or an integer in [2, n = {n}]")


def _cv_rmse(cls: type[RegressionModel], x: np.ndarray, y: np.ndarray, folds: list[np.ndarray]) -> float:
    pred = np.empty_like(y)
    for test in folds:
        train = np.ones(y.size, dtype=bool)
        train[test] = False
        try:
            m = cls.fit(x[train], y[train])
        except SurrogateError:
            return math.nan
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SurrogateDomainWarning)  # held-out end points extrapolate
            pred[test] = m.predict(x[test])
    return float(np.sqrt(np.mean((pred - y) ** 2)))


def select_model(x, y, candidates=("ExponentialDecay", "ExponentialLinear", "Linear"), cv=None) -> ModelSelection:
    """Fit candidate forms and choose one by AICc.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Data as for :meth:`RegressionModel.fit`.
    candidates : sequence of str or model classes
        Names from :data:`MODELS` (unknown names raise :class:`SurrogateError`). A form is fitted only
        with ``n ≥ p + 3`` points (:meth:`~RegressionModel.min_points`), the fewest with a finite AICc.
    cv : None, False, "loo" or int
        Cross-validation: None = leave-one-out when ``n ≥`` :data:`CV_MIN_N`, else none; ``"loo"``;
        an integer k for k-fold with folds interleaved in sorted x; False for none. The CV RMSE is
        reported (table and reason), it does not decide.

    Returns
    -------
    ModelSelection
        Winner = lowest AICc among the identifiable fits (among all fits if none is identifiable);
        ``AICc`` uses ``RSS`` floored at ``n·(8·eps·max|y|)²`` so that exact fits stay comparable.
    """
    if isinstance(candidates, (str, type)):
        candidates = (candidates,)
    classes = [_model_class(c, "candidates") for c in candidates]
    if not classes:
        raise SurrogateError("candidates = () is invalid: needs at least one model name")
    x = _as_1d("x", x)
    y = _as_1d("y", y)
    if x.size != y.size:
        raise SurrogateError(f"len(x) = {x.size}, len(y) = {y.size} is invalid: x and y must have the same length")
    n = x.size
    if np.ptp(x) <= 0.0:
        raise SurrogateError(f"x = {_short(x)} is invalid: needs at least 2 distinct values")
    if all(n < c.min_points() for c in classes):
        need = ", ".join(f"{c.name} {c.min_points()}" for c in classes)
        raise SurrogateError(f"n = {n} is invalid: too few points for every candidate (minimum n = p + 3: {need})")
    folds, cv_label = _folds(n, x, cv)
    floor = n * (8.0 * np.finfo(float).eps * max(float(np.max(np.abs(y))), np.finfo(float).tiny)) ** 2

    fitted, others = [], []
    for cls in dict.fromkeys(classes):  # unique, in order
        if n < cls.min_points():
            others.append(CandidateResult(cls.name, "skipped",
                                          note=f"n = {n} < {cls.min_points()} (p + 3) points needed"))
            continue
        try:
            m = cls.fit(x, y)
        except SurrogateError as exc:  # data are valid (checked above): a form-specific failure
            others.append(CandidateResult(cls.name, "failed", note=str(exc)))
            continue
        score = aicc(max(m.rss, floor), n, m.p)
        rmse = _cv_rmse(cls, x, y, folds) if folds is not None else None
        fitted.append(CandidateResult(cls.name, "fitted", m, score, math.nan, rmse, "; ".join(m.issues)))
    if not fitted:
        raise SurrogateError(f"y is invalid: no candidate could be fitted ({'; '.join(c.note for c in others)})")

    fitted.sort(key=lambda c: (not c.model.identifiable, c.aicc))
    best = fitted[0]
    ranked = [CandidateResult(c.name, c.status, c.model, c.aicc, c.aicc - best.aicc, c.cv_rmse, c.note)
              for c in fitted] + others
    return ModelSelection(tuple(ranked), best.model, _reason(fitted, others, cv_label), cv_label)


def _reason(fitted: list[CandidateResult], others: list[CandidateResult], cv_label: str | None) -> str:
    best = fitted[0]
    rivals = sorted(fitted[1:], key=lambda c: c.aicc)
    if not rivals:
        left = ", ".join(f"{c.name} {c.status}" for c in others)
        text = f"{best.name}: only candidate fitted (AICc {best.aicc:.1f}{'; ' + left if left else ''})"
    elif best.aicc <= rivals[0].aicc:
        text = f"{best.name}: lowest AICc ({best.aicc:.1f} vs {rivals[0].aicc:.1f} for {rivals[0].name})"
    else:
        text = (f"{best.name}: lowest AICc among identifiable fits ({best.aicc:.1f}; {rivals[0].name} has "
                f"{rivals[0].aicc:.1f} but is not identifiable)")
    if best.cv_rmse is not None:
        text += f", {cv_label}-RMSE {best.cv_rmse:.3g}"
    if not best.model.identifiable:
        text += "; no candidate is identifiable"
    return text
