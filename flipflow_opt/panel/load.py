"""The material on the panel: the paper's pressure, a bed of mass that is thrown and lands, or nothing.

- ``model = "pressure"``: the eq 27 load of Tang et al. (2020), ``P = m(g + α)/A``, a massless follower pressure
  on the panel's upper face (425.78 Pa at 18 t/h).
- ``model = "bed"``: the bed as lumped masses, one per interior node of the strip, ``mass_kg_m2 · l0`` per m of
  width. Along the deck's normal a node's bed moves with it while their contact is compressive, flies
  ballistically under gravity when it would turn tensile, and lands with an impact that conserves momentum and
  keeps the share ``restitution²`` of the normal approach energy. While in contact it does not slide along the
  panel; in flight its velocity along the deck is ballistic too, and on landing it takes the node's (a plastic
  tangential impact). The impulses are applied at the step (:func:`flipflow_opt.panel.kernel.bed_impulses`).
- ``model = "none"``: the panel carries only itself.

The classical reference of a plastic bed on a rigid plate driven at ``A sin ωt``: it leaves when the plate's
downward acceleration reaches ``g``, at ``sin φ₀ = 1/Γ`` with ``Γ = Aω²/g`` (:func:`takeoff_phase`), and lands
at the first root after it of ``Γ(sin φ − sin φ₀) − Γ cos φ₀ (φ − φ₀) + ½(φ − φ₀)² = 0`` (:func:`landing_phase`;
Mehta & Luck, *Phys. Rev. Lett.* 65 (1990) 393).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from flipflow_opt._validation import ParameterError, check_nonnegative, check_positive, check_range
from flipflow_opt.panel.spec import G0, pressure_from_capacity

LOAD_MODELS = ("pressure", "bed", "none")
#: the bulk density of a moist fine-coal bed [kg/m³]: 43.4 kg/m² (eq 27 at 18 t/h with α = 0) is then 5.1 cm
#: deep. An assumption of this project (fine coal's loose bulk density is commonly quoted at 800–900 kg/m³).
FINE_COAL_BULK_DENSITY = 850.0


@dataclass(frozen=True)
class Load:
    """The material on the panel (module docstring).

    Parameters
    ----------
    model : {"pressure", "bed", "none"}
        How the material acts ("pressure").
    pressure_pa : float
        The eq 27 pressure [Pa] (425.78): the load of ``"pressure"``, and the bed's default weight.
    mass_kg_m2 : float or None
        The bed's areal mass [kg/m²]; None: ``pressure_pa / g`` (eq 27 with α = 0: 43.4 kg/m² for 425.78 Pa).
    restitution : float
        The bed's coefficient of restitution normal to the panel, in [0, 1] (0: a wet fine-coal bed lands
        plastically; an assumption, flagged by :attr:`restitution_assumed`).
    bulk_density_kg_m3 : float
        The bed's bulk density [kg/m³] (:data:`FINE_COAL_BULK_DENSITY`), for its depth.
    """

    model: str = "pressure"
    pressure_pa: float = 425.78
    mass_kg_m2: float | None = None
    restitution: float = 0.0
    bulk_density_kg_m3: float = FINE_COAL_BULK_DENSITY

    def __post_init__(self):
        if self.model not in LOAD_MODELS:
            raise ParameterError("model", self.model, f"one of {LOAD_MODELS}")
        check_nonnegative("pressure_pa", self.pressure_pa)
        if self.mass_kg_m2 is not None:
            check_nonnegative("mass_kg_m2", self.mass_kg_m2)
        check_range("restitution", self.restitution, 0.0, 1.0)
        check_positive("bulk_density_kg_m3", self.bulk_density_kg_m3)
        if self.model == "bed" and not self.areal_mass_kg_m2 > 0.0:
            raise ParameterError("mass_kg_m2", self.areal_mass_kg_m2, "> 0 for a bed (mass_kg_m2, or pressure_pa/g)")

    @classmethod
    def from_capacity(cls, capacity_t_h: float, screen_area_m2: float, residence_s: float, *,
                      model: str = "bed", collision_acceleration_m_s2: float = 0.0, **kw) -> Load:
        """The load of a feed rate: the material on the screen, ``capacity_t_h`` [t/h] × ``residence_s`` [s] on
        ``screen_area_m2`` [m²], as the bed's areal mass, and its eq 27 pressure with the collision acceleration
        ``collision_acceleration_m_s2`` [m/s²] (:func:`flipflow_opt.panel.spec.pressure_from_capacity`; the
        paper's 425.78 Pa at 18 t/h states neither its residence time nor its area). ``kw``: the other fields."""
        pressure = pressure_from_capacity(capacity_t_h, screen_area_m2, residence_s, collision_acceleration_m_s2)
        mass = capacity_t_h * 1000.0 / 3600.0 * residence_s / screen_area_m2
        return cls(model=model, pressure_pa=pressure, mass_kg_m2=mass, **kw)

    @property
    def areal_mass_kg_m2(self) -> float:
        """The bed's areal mass [kg/m²]: ``mass_kg_m2``, or ``pressure_pa / g``."""
        return self.pressure_pa / G0 if self.mass_kg_m2 is None else float(self.mass_kg_m2)

    @property
    def depth_m(self) -> float:
        """The bed's depth at its bulk density [m]."""
        return self.areal_mass_kg_m2 / self.bulk_density_kg_m3

    @property
    def follower_pressure_pa(self) -> float:
        """The pressure the panel carries as a follower load [Pa]: ``pressure_pa`` for ``"pressure"``, else 0."""
        return self.pressure_pa if self.model == "pressure" else 0.0

    @property
    def material_kg_m2(self) -> float:
        """The material's mass on the panel [kg/m²]: the eq 27 pressure's ``p/g``, the bed's, 0 for ``"none"``."""
        if self.model == "pressure":
            return self.pressure_pa / G0
        return self.bed_mass_kg_m2

    @property
    def bed_mass_kg_m2(self) -> float:
        """The areal mass carried as a bed [kg/m²]: :attr:`areal_mass_kg_m2` for ``"bed"``, else 0."""
        return self.areal_mass_kg_m2 if self.model == "bed" else 0.0

    def describe(self) -> str:
        """A line for reports, e.g. ``"eq 27 pressure 425.78 Pa"`` or ``"bed 43.42 kg/m² (5.1 cm), restitution 0"``."""
        if self.model == "pressure":
            return f"eq 27 pressure {self.pressure_pa:g} Pa"
        if self.model == "bed":
            return (f"bed {self.areal_mass_kg_m2:.4g} kg/m² ({100 * self.depth_m:.2g} cm), "
                    f"restitution {self.restitution:g}")
        return "none (the panel's weight only)"

    @property
    def restitution_assumed(self) -> bool:
        """Whether the restitution is the default's assumption (a plastic landing)."""
        return self.model == "bed" and self.restitution == 0.0


def takeoff_phase(gamma: float) -> float:
    """The phase ``φ₀`` [rad] in ``(0, π/2]`` at which a plastic bed leaves a rigid plate driven at ``A sin φ``
    (``φ = ωt``): ``sin φ₀ = 1/Γ``, ``Γ = Aω²/g`` (module docstring). Raises ParameterError for ``Γ < 1`` (the
    bed never leaves)."""
    if not gamma >= 1.0:
        raise ParameterError("gamma", gamma, ">= 1 (below it the plate never accelerates down at g)")
    return math.asin(1.0 / gamma)


def flight_gap(phi: float, gamma: float) -> float:
    """The Mehta–Luck flight function ``Γ(sin φ − sin φ₀) − Γ cos φ₀ (φ − φ₀) + ½(φ − φ₀)²``: the bed's height
    above the plate is ``−g/ω²`` times it (negative in flight, zero at take-off and landing)."""
    p0 = takeoff_phase(gamma)
    d = phi - p0
    return gamma * (math.sin(phi) - math.sin(p0)) - gamma * math.cos(p0) * d + 0.5 * d * d


def landing_phase(gamma: float, *, step: float = 1e-3) -> float:
    """The phase [rad] at which the bed that left at :func:`takeoff_phase` lands: the first root after take-off of
    :func:`flight_gap`, bracketed by a scan of ``step`` [rad] and refined by ``brentq``."""
    p0 = takeoff_phase(gamma)
    a = p0 + step
    while flight_gap(a, gamma) >= 0.0:  # the gap starts at third order: step past the take-off's touch
        a += step
    b = a
    while flight_gap(b, gamma) < 0.0:
        a, b = b, b + step
        if b - p0 > 200.0 * math.pi:
            raise RuntimeError(f"no landing within 100 periods at gamma = {gamma}")
    return brentq(flight_gap, a, b, args=(gamma,), xtol=1e-14, rtol=1e-14)


__all__ = ["FINE_COAL_BULK_DENSITY", "LOAD_MODELS", "Load", "flight_gap", "landing_phase", "takeoff_phase"]
