"""Fitting the regression forms: scaling, starting values, Levenberg–Marquardt, covariance, identifiability.

Fitting
-------
``Model.fit(x, y)`` works on ``x̃ = (x − c)/s`` with ``s = max x − min x`` (the x-span) and ``c = min x``
for the exponentials (so ``x̃ ∈ [0, 1]`` and ``exp(−x̃/τ̃)`` lies in ``(0, 1]`` for every ``τ̃ > 0``: it
never overflows) or ``c = mean x`` for :class:`~surrogates.regression.Linear`; ``y`` is standardised
likewise. The decay length is fitted as ``ln τ̃`` (``τ̃ = tau1/s``, resp. ``p2/s``) so it stays positive.
Starting values need no hints: the models are linear in all coefficients but the decay length, so for a
log-spaced grid of ``τ̃ ∈ [0.01, 100]`` the linear coefficients are solved by linear least squares
(variable projection); Levenberg–Marquardt (``scipy.optimize.least_squares(method="lm")``, as in the
paper) is started from up to three local minima of that profile and the best optimum is kept. The
coefficients are then transformed back to the paper's form. Should every optimum decay so fast that the
paper's amplitude at x = 0, ``A(min x)·exp(min x/τ)``, overflows (``|min x|/τ > 700``; only for an
exponential that dies out within the first sample), the fit is redone with a bounded trust-region solver
at ``τ ≥ |min x|/700`` and flagged. :class:`~surrogates.regression.Linear` is solved in closed form
(ordinary least squares).

Uncertainty: ``covariance = MSR·(JᵀJ)⁻¹`` with ``J = ∂ŷ/∂θ`` at the optimum; it is computed on the scaled
problem and mapped to the paper's coefficients by the exact linear change of variables (delta method),
which equals ``MSR·(JᵀJ)⁻¹`` in the paper's coefficients but avoids their bad scaling.

Identifiability
---------------
A fit is *identifiable* when :attr:`~surrogates.regression.RegressionModel.flags` is empty. The checks use
the scaled, **centred coefficients** (the exponential amplitude at ``x = min x``, the decay length, the
slope, …), because the paper's ``A1``, ``p1``, ``a`` and ``p3`` are values extrapolated to ``x = 0``,
which can lie far outside the data: their correlations and relative errors then reflect the choice of the
origin, not a lack of information (a shift of x would change them, not the fitted curve). A fit is
flagged when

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
:meth:`~surrogates.regression.RegressionModel.summary` reports its coefficients as ``None`` with the reason.

The functions here take the model class ``cls`` and use only its class attributes and hooks
(``param_names``, ``_centre``, ``_fit_scaled``, ``_unscale``, ``_jac_scaled``, ``_f``, …); they do not
import the model classes.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from surrogates._checks import _as_1d, _short
from surrogates.errors import SurrogateError

__all__ = ["CONDITION_LIMIT", "CORRELATION_LIMIT", "RELATIVE_STDERR_LIMIT", "TAU_SPAN_LIMIT", "fit_model"]


RELATIVE_STDERR_LIMIT = 1.0
"""Largest relative standard error (1.0 = 100 %) of a shape coefficient of an identifiable fit."""

CORRELATION_LIMIT = 0.999
"""Largest |correlation| between two centred coefficients of an identifiable fit."""

TAU_SPAN_LIMIT = 100.0
"""An identifiable decay length lies within ``[span/TAU_SPAN_LIMIT, TAU_SPAN_LIMIT·span]``."""

CONDITION_LIMIT = 1e12
"""Largest condition number of the column-equilibrated Jacobian before ``JᵀJ`` counts as singular."""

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
    m = 0.5 * (m + m.T)  # a covariance from matrix products is symmetric only to rounding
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


# ------------------------------------------------------------------------------------------- fitting


def fit_model(cls, x, y):
    """Least-squares fit of the form ``cls`` to ``(x, y)``: the work of :meth:`RegressionModel.fit`.

    Validates the data, scales them, fits the scaled coefficients (``cls._fit_scaled``), maps them and
    their covariance to the paper's form, runs the identifiability checks and returns the frozen model.
    """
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
    _check_representable(cls, theta, lo, hi)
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

    issues = _identifiability(cls, t, cov_t, corr_t, cond, converged, message, x, s)
    if at_bound:
        tn = cls.param_names[cls._tau_index]
        issues.append(
            f"{tn} is held at its lower bound |min x|/{_EXP_LIMIT:g} = {theta[cls._tau_index]:.4g}: the "
            f"unconstrained optimum decays faster, which the paper's form ({cls.reference}) cannot represent"
        )
    return cls(coefficients=tuple(theta), covariance=cov, correlation=corr, n=n, rss=rss, tss=tss,
               domain=(lo, hi), _flags=tuple(issues))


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
                label = _shape_label(cls, i)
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

def _shape_label(cls, i: int) -> str:
    name = cls.param_names[i]
    return name if i == cls._tau_index else f"{name} (exponential amplitude at x = min x)"
