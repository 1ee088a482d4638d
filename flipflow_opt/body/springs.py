"""Linear viscoelastic spring models as complex stiffnesses.

A linear viscoelastic spring in the frequency domain is a complex stiffness ``K*(ω)`` with the
force ``f(t) = Re(K*(ω)·U·e^{iωt})`` for a displacement ``u(t) = Re(U·e^{iωt})`` (Tang 2020, sect. II.A):

- Kelvin–Voigt: ``K* = k + iωr``;
- Generalized Maxwell (Tang 2020, eq 6): ``K* = K_static + Σ k_i·iωτ_i/(1 + iωτ_i)``, ``τ_i = r_i/k_i``;
- fractional (Tang 2020, eq 3): see :mod:`flipflow_opt.body.fractional`.

Every model offers ``complex_stiffness(freq_hz)`` (vectorised), ``static_stiffness`` [N/m],
``equivalent_damping(freq_hz)`` = ``Im K*/ω`` [N·s/m] and ``loss_factor(freq_hz)`` = ``Im K*/Re K*``,
which is all that :func:`flipflow_opt.body.steady_response` needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flipflow_opt._validation import ParameterError, check_nonnegative, check_positive


def _omega(freq_hz) -> np.ndarray:
    return 2.0 * np.pi * np.asarray(freq_hz, dtype=float)


class _ComplexStiffnessMixin:
    """Derived quantities shared by all complex-stiffness models."""

    def complex_stiffness(self, freq_hz):  # pragma: no cover - interface
        raise NotImplementedError

    def equivalent_damping(self, freq_hz):
        """Equivalent viscous damping ``Im K*(iω)/ω`` [N·s/m] at ``freq_hz`` [Hz] (> 0)."""
        w = _omega(freq_hz)
        if np.any(w <= 0):
            raise ParameterError("freq_hz", freq_hz, "> 0 for an equivalent viscous damping")
        return np.imag(self.complex_stiffness(freq_hz)) / w

    def loss_factor(self, freq_hz):
        """Loss factor ``η = Im K*/Re K*`` [-] at ``freq_hz`` [Hz]."""
        g = self.complex_stiffness(freq_hz)
        return np.imag(g) / np.real(g)


@dataclass(frozen=True)
class KelvinVoigtSpring(_ComplexStiffnessMixin):
    """Kelvin–Voigt spring: stiffness ``k`` [N/m] in parallel with a viscous damper ``r`` [N·s/m].

    ``K*(ω) = k + iωr`` (Tang 2020, eq 21).
    """

    k: float
    r: float = 0.0

    def __post_init__(self):
        check_positive("k", self.k)
        check_nonnegative("r", self.r)

    @property
    def static_stiffness(self) -> float:
        """Stiffness at zero frequency [N/m]."""
        return float(self.k)

    def complex_stiffness(self, freq_hz):
        """Complex stiffness ``k + iωr`` [N/m] at ``freq_hz`` [Hz], shaped like ``freq_hz``."""
        return self.k + 1j * _omega(freq_hz) * self.r


@dataclass(frozen=True)
class GeneralizedMaxwellSpring(_ComplexStiffnessMixin):
    """Static spring ``static_stiffness`` [N/m] in parallel with Maxwell cells (``k_i`` [N/m] in series
    with ``r_i`` [N·s/m]); Tang 2020, eqs 5–6.

    ``K*(ω) = static_stiffness + Σ k_i·iωτ_i/(1 + iωτ_i)`` with relaxation times ``τ_i = r_i/k_i`` [s].
    In the time domain each cell has one internal state, the damper elongation ``q_i`` with
    ``r_i·q̇_i = k_i·(u − q_i)``; the cell force is ``k_i·(u − q_i)``.
    """

    static_stiffness: float
    k_i: tuple = field(default=())
    r_i: tuple = field(default=())

    def __post_init__(self):
        check_positive("static_stiffness", self.static_stiffness)
        k = tuple(float(v) for v in np.atleast_1d(np.asarray(self.k_i, dtype=float)))
        r = tuple(float(v) for v in np.atleast_1d(np.asarray(self.r_i, dtype=float)))
        if len(k) != len(r):
            raise ParameterError("r_i", self.r_i, f"the same length as k_i ({len(k)})")
        for i, (ki, ri) in enumerate(zip(k, r)):
            check_positive(f"k_i[{i}]", ki)
            check_positive(f"r_i[{i}]", ri)
        object.__setattr__(self, "k_i", k)
        object.__setattr__(self, "r_i", r)

    @property
    def n_cells(self) -> int:
        """Number of Maxwell cells."""
        return len(self.k_i)

    @property
    def tau_i(self) -> np.ndarray:
        """Relaxation times ``r_i/k_i`` [s]."""
        return np.asarray(self.r_i) / np.asarray(self.k_i)

    @property
    def high_frequency_stiffness(self) -> float:
        """Stiffness as ω → ∞: ``static_stiffness + Σ k_i`` [N/m]."""
        return float(self.static_stiffness + np.sum(self.k_i))

    def complex_stiffness(self, freq_hz):
        """Complex stiffness [N/m] at ``freq_hz`` [Hz], shaped like ``freq_hz``."""
        w = _omega(freq_hz)
        out = np.full(w.shape, self.static_stiffness, dtype=complex)
        for ki, taui in zip(self.k_i, self.tau_i):
            iwt = 1j * w * taui
            out = out + ki * iwt / (1.0 + iwt)
        return out
