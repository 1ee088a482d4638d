"""Mooney–Rivlin polyurethane of the screen panel (Tang 2020, eq 28, Table 1).

Strain energy per reference volume ``W = C10·(Ī1 − 3) + C01·(Ī2 − 3) + (J − 1)²/D1``. The printed eq (28)
writes the volumetric term as ``(J − 1)/D1``, which is not a valid energy (its derivative at J = 1 is not
zero); the usual form is squared. With Table 1's ``D1 = 1e-6 Pa⁻¹`` the bulk modulus ``2/D1`` would be
only 2 MPa (ν ≈ 0.26 against an initial shear modulus of 1.16 MPa), far from the near-incompressibility of
polyurethane (ν ≈ 0.49) that the paper itself states. This model therefore takes the material as
incompressible (J = 1) and keeps ``D1`` only as a documented, unused parameter.

The strip of the panel's mid-section is a wide panel, so its default deformation state is **plane
strain** (no strain across the width, λ2 = 1, λ3 = 1/λ, traction-free faces σ3 = 0):

    W(λ) = (C10 + C01)·(λ² + λ⁻² − 2),   P = dW/dλ = 2(C10 + C01)(λ − λ⁻³),
    dP/dλ = 2(C10 + C01)(1 + 3λ⁻⁴),        initial modulus 4μ = 8(C10 + C01),  μ = 2(C10 + C01),

with Cauchy stresses ``σ1 = 2(λ² − λ⁻²)(C10 + C01)`` along the strip and ``σ2 = 2(1 − λ⁻²)(C10 + C01·λ²)``
across it. The alternative ``uniaxial`` state (λ2 = λ3 = λ^-1/2, σ2 = σ3 = 0) is offered for comparison:
``P = 2C10(λ − λ⁻²) + 2C01(1 − λ⁻³)``, initial modulus 3μ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flipflow_opt._validation import ParameterError, check_nonnegative, check_positive

STATES = ("plane_strain", "uniaxial")


@dataclass(frozen=True)
class MooneyRivlin:
    """Incompressible Mooney–Rivlin material (Tang 2020, Table 1 defaults).

    Parameters
    ----------
    C10, C01 : float
        Mooney–Rivlin constants [Pa] (``Coef(1)``, ``Coef(2)`` of Table 1).
    D1 : float
        Compressibility [1/Pa] of eq (28); recorded but not used (incompressible model, see module notes).
    rho : float
        Density [kg/m³].
    state : {"plane_strain", "uniaxial"}
        Deformation state of the strip.
    """

    C10: float = 460e3
    C01: float = 120e3
    D1: float = 1e-6
    rho: float = 1200.0
    state: str = "plane_strain"

    def __post_init__(self):
        for name in ("C10", "C01"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v):
                raise ParameterError(name, v, "a finite real number [Pa]")
        if self.C10 + self.C01 <= 0 or self.C10 < 0 and self.state == "uniaxial":
            raise ParameterError("C10 + C01", self.C10 + self.C01,
                                 f"> 0 (initial shear modulus 2(C10 + C01) must be positive; C10 = {self.C10}, "
                                 f"C01 = {self.C01})")
        check_nonnegative("D1", self.D1)
        check_positive("rho", self.rho)
        if self.state not in STATES:
            raise ParameterError("state", self.state, f"one of {STATES}")
        if self.initial_modulus <= 0:
            raise ParameterError("initial_modulus", self.initial_modulus, "> 0")

    @property
    def shear_modulus(self) -> float:
        """Initial shear modulus ``μ = 2(C10 + C01)`` [Pa]."""
        return 2.0 * (self.C10 + self.C01)

    @property
    def initial_modulus(self) -> float:
        """Small-strain modulus along the strip ``dP/dλ`` at λ = 1 [Pa]: 4μ (plane strain), 3μ (uniaxial)."""
        return float(self.tangent(1.0))

    @property
    def state_code(self) -> int:
        """0 plane strain, 1 uniaxial (for the compiled kernel)."""
        return STATES.index(self.state)

    def strain_energy(self, lam):
        """Strain energy per reference volume ``W(λ)`` [J/m³]."""
        lam = np.asarray(lam, dtype=float)
        if self.state == "plane_strain":
            return (self.C10 + self.C01) * (lam**2 + lam**-2 - 2.0)
        return self.C10 * (lam**2 + 2.0 / lam - 3.0) + self.C01 * (2.0 * lam + lam**-2 - 3.0)

    def nominal_stress(self, lam):
        """First Piola–Kirchhoff stress along the strip ``P = dW/dλ`` [Pa] (force per reference area)."""
        lam = np.asarray(lam, dtype=float)
        if self.state == "plane_strain":
            return 2.0 * (self.C10 + self.C01) * (lam - lam**-3)
        return 2.0 * self.C10 * (lam - lam**-2) + 2.0 * self.C01 * (1.0 - lam**-3)

    def tangent(self, lam):
        """Tangent modulus ``dP/dλ`` [Pa]."""
        lam = np.asarray(lam, dtype=float)
        if self.state == "plane_strain":
            return 2.0 * (self.C10 + self.C01) * (1.0 + 3.0 * lam**-4)
        return 2.0 * self.C10 * (1.0 + 2.0 * lam**-3) + 6.0 * self.C01 * lam**-4

    def cauchy_stress(self, lam):
        """Cauchy stresses ``(σ1, σ2)`` [Pa] along and across the strip (σ3 = 0)."""
        lam = np.asarray(lam, dtype=float)
        s1 = lam * self.nominal_stress(lam)
        if self.state == "plane_strain":
            s2 = 2.0 * (1.0 - lam**-2) * (self.C10 + self.C01 * lam**2)
        else:
            s2 = np.zeros_like(s1)
        return s1, s2

    def von_mises(self, lam):
        """Equivalent (von Mises) stress [Pa] of the state at stretch λ."""
        s1, s2 = self.cauchy_stress(lam)
        return np.sqrt(s1 * s1 - s1 * s2 + s2 * s2)
