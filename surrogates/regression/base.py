"""The base of the one-variable regression models: fields, statistics, evaluation, report.

:class:`RegressionModel` holds a fit (coefficients in the paper's form, their covariance and correlation,
n, RSS, TSS, the domain, the identifiability flags) and everything computed from it. Fitting lives in
:mod:`surrogates.regression.fitting`, the model forms in :mod:`surrogates.regression.forms`, the JSON round
trip in :mod:`surrogates.regression.serialisation`.

Validity domain
---------------
:attr:`~RegressionModel.domain` is the fitted x-range ``(min x, max x)``. :meth:`~RegressionModel.predict`
and :meth:`~RegressionModel.derivative` warn with :class:`~surrogates.errors.SurrogateDomainWarning` for
any x outside it (a relative tolerance :data:`DOMAIN_RTOL` of the span is allowed at the ends), raise
:class:`~surrogates.errors.SurrogateDomainError` with ``strict=True``; :meth:`~RegressionModel.in_domain`
returns the boolean mask. :meth:`~RegressionModel.casadi` builds a symbolic expression and cannot check:
bound x to the domain in the optimisation problem.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from surrogates._checks import _short
from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning, SurrogateError
from surrogates.regression.fitting import fit_model

__all__ = ["DOMAIN_RTOL", "MIN_POINTS_MARGIN", "RegressionModel"]


DOMAIN_RTOL = 1e-9
"""Tolerance, relative to the x-span, by which x may pass the ends of the domain without a warning."""

MIN_POINTS_MARGIN = 3
""":func:`select_model` fits a form with p coefficients only with ``n ≥ p + MIN_POINTS_MARGIN`` points."""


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
    flags : list of str
        Identifiability problems found at fit time (empty when identifiable), a property; stored as the
        tuple ``_flags`` (written by :meth:`fit` and :meth:`from_json`).
    """

    coefficients: tuple[float, ...]
    covariance: tuple[tuple[float, ...], ...]
    correlation: tuple[tuple[float, ...], ...]
    n: int
    rss: float
    tss: float
    domain: tuple[float, float]
    _flags: tuple[str, ...] = ()  # read it as flags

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
        object.__setattr__(self, "_flags", tuple(str(s) for s in self._flags))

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
    def fit(cls, x, y) -> RegressionModel:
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
        return fit_model(cls, x, y)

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
    def corr(self) -> np.ndarray:
        """Correlation matrix of the coefficients: a ``p × p`` array in the order of :attr:`param_names`."""
        return np.array(self.correlation)

    @property
    def flags(self) -> list[str]:
        """Identifiability problems, each stating its reason (empty list when identifiable)."""
        return list(self._flags)

    @property
    def identifiable(self) -> bool:
        """True when no identifiability check failed (see the module docstring)."""
        return not self._flags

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
            "reason": None if ok else "; ".join(self._flags),
            "coefficients": coefficients,
            "flags": self.flags,
        }

    # ----------------------------------------------------------------------------------- JSON

    def to_json(self) -> str:
        """Strict JSON text (non-finite numbers as the strings ``"inf"``, ``"-inf"``, ``"nan"``)."""
        from surrogates.regression.serialisation import to_json  # imports the forms, which import this module

        return to_json(self)

    @classmethod
    def from_json(cls, text: str) -> RegressionModel:
        """Inverse of :meth:`to_json` (exact: same coefficients, same predictions).

        On :class:`RegressionModel` itself it dispatches on the ``"model"`` field, as :func:`model_from_json`.
        """
        from surrogates.regression.serialisation import from_json

        return from_json(cls, text)
