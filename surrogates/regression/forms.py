"""The paper's regression forms (Tang 2020, sect. IV.C) and their registry :data:`MODELS`.

- :class:`ExponentialDecay`: ``y = y0 + A1·exp(−x/tau1)`` (Tang 2020, eq 30), ``tau1 > 0`` [unit of x];
- :class:`ExponentialLinear`: ``y = p1·exp(−x/p2) + p3 + p4·x`` (Tang 2020, eq 31), ``p2 > 0`` [unit of x];
- :class:`Linear`: ``y = a + b·x`` (the paper's linear regressions, sect. IV.C).

Each form supplies the hooks of :class:`~surrogates.regression.base.RegressionModel`: the function, its
derivative and CasADi expression, the scaled fit, its Jacobian and the map back to the paper's
coefficients (with its derivative, for the covariance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from surrogates.errors import SurrogateError
from surrogates.regression.base import RegressionModel
from surrogates.regression.fitting import _fit_projected_exponential, _lstsq

__all__ = ["MODELS", "ExponentialDecay", "ExponentialLinear", "Linear"]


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

