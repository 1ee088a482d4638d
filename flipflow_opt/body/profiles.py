"""Exciter speed profiles ``ω(t)`` for start-up and shut-down sweeps.

Each profile is a frozen dataclass with numeric parameters; :meth:`omega` gives ``ω(t)`` [rad/s] and
``ω̇(t)`` [rad/s²] for numeric or CasADi ``t`` [s] (the same expression feeds the integrator and the
post-processing). The phase of the exciter is ``θ = ∫ω dt`` (integrated as a state).

The paper's simulation swept 0–25 Hz over 6 s (Tang 2020, sect. III, Fig 6) without stating the
shape; :class:`LinearRamp` with those numbers is this project's default assumption.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flipflow_opt._validation import ParameterError, check_nonnegative, check_positive

TWO_PI = 2.0 * np.pi


def _ops(t):
    """casadi for symbolic ``t``, numpy otherwise."""
    try:
        import casadi as cs

        if isinstance(t, (cs.SX, cs.MX, cs.DM)):
            return cs
    except ImportError:  # pragma: no cover
        pass
    return None


@dataclass(frozen=True)
class LinearRamp:
    """Linear ramp of the rotation frequency from ``f_start_hz`` to ``f_end_hz`` [Hz] over
    ``ramp_s`` [s], then constant."""

    f_start_hz: float = 0.0
    f_end_hz: float = 25.0
    ramp_s: float = 6.0
    kind = "linear_ramp"

    def __post_init__(self):
        check_nonnegative("f_start_hz", self.f_start_hz)
        check_nonnegative("f_end_hz", self.f_end_hz)
        check_positive("ramp_s", self.ramp_s)
        if self.f_start_hz == self.f_end_hz:
            raise ParameterError("f_end_hz", self.f_end_hz, f"different from f_start_hz = {self.f_start_hz}")

    @property
    def params(self) -> tuple:
        """Numeric parameter vector of the CasADi graph."""
        return (TWO_PI * self.f_start_hz, TWO_PI * self.f_end_hz, self.ramp_s)

    @staticmethod
    def expression(t, p):
        """``(ω, ω̇)`` [rad/s, rad/s²] for parameters ``p = (ω0, ω1, T)``."""
        cs = _ops(t)
        w0, w1, T = p[0], p[1], p[2]
        rate = (w1 - w0) / T
        if cs is not None:
            on = t < T
            return cs.if_else(on, w0 + rate * t, w1), cs.if_else(on, rate, 0)
        t = np.asarray(t, dtype=float)
        on = t < T
        return np.where(on, w0 + rate * t, w1), np.where(on, rate, 0.0)

    @property
    def f_initial_hz(self) -> float:
        """Rotation frequency at t = 0 [Hz]."""
        return self.f_start_hz

    def omega(self, t):
        """``(ω, ω̇)`` at ``t`` [s]."""
        return self.expression(t, self.params)


@dataclass(frozen=True)
class MotorRise:
    """Induction-motor-like first-order rise ``ω = ω_end·(1 − e^{−t/T})`` with time constant
    ``time_constant_s`` [s]."""

    f_end_hz: float = 25.0
    time_constant_s: float = 1.5
    kind = "motor_rise"

    def __post_init__(self):
        check_positive("f_end_hz", self.f_end_hz)
        check_positive("time_constant_s", self.time_constant_s)

    @property
    def params(self) -> tuple:
        """Numeric parameter vector of the CasADi graph."""
        return (TWO_PI * self.f_end_hz, self.time_constant_s, 0.0)

    @staticmethod
    def expression(t, p):
        """``(ω, ω̇)`` for parameters ``p = (ω_end, T, unused)``."""
        cs = _ops(t)
        exp = cs.exp if cs is not None else np.exp
        w1, T = p[0], p[1]
        e = exp(-t / T)
        return w1 * (1 - e), w1 * e / T

    @property
    def f_initial_hz(self) -> float:
        """Rotation frequency at t = 0 [Hz]."""
        return 0.0

    def omega(self, t):
        """``(ω, ω̇)`` at ``t`` [s]."""
        return self.expression(t, self.params)


@dataclass(frozen=True)
class CoastDown:
    """Shut-down: exponential coast-down ``ω = ω_start·e^{−t/T}`` from ``f_start_hz`` [Hz] with time
    constant ``time_constant_s`` [s] (windage and bearing friction of a freely running exciter)."""

    f_start_hz: float = 25.0
    time_constant_s: float = 2.0
    kind = "coast_down"

    def __post_init__(self):
        check_positive("f_start_hz", self.f_start_hz)
        check_positive("time_constant_s", self.time_constant_s)

    @property
    def params(self) -> tuple:
        """Numeric parameter vector of the CasADi graph."""
        return (TWO_PI * self.f_start_hz, self.time_constant_s, 0.0)

    @staticmethod
    def expression(t, p):
        """``(ω, ω̇)`` for parameters ``p = (ω_start, T, unused)``."""
        cs = _ops(t)
        exp = cs.exp if cs is not None else np.exp
        w0, T = p[0], p[1]
        e = exp(-t / T)
        return w0 * e, -w0 * e / T

    @property
    def f_initial_hz(self) -> float:
        """Rotation frequency at t = 0 [Hz]."""
        return self.f_start_hz

    def omega(self, t):
        """``(ω, ω̇)`` at ``t`` [s]."""
        return self.expression(t, self.params)


PROFILES = {cls.kind: cls for cls in (LinearRamp, MotorRise, CoastDown)}
