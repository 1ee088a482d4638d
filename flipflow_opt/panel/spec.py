"""Panel parameters (Tang 2020, sect. II.B; the paper gives no panel geometry or damping)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flipflow_opt._validation import ParameterError, check_int_range, check_nonnegative, check_positive, check_range
from flipflow_opt.panel.fatigue import Fatigue
from flipflow_opt.panel.material import MooneyRivlin

G0 = 9.80665  # [m/s²]


def pressure_from_capacity(capacity_t_h: float, screen_area_m2: float, residence_s: float,
                           collision_acceleration_m_s2: float = 0.0, g_m_s2: float = G0) -> float:
    """Normal pressure ``P = m(g + a)/A`` [Pa] of eq (27) from a feed rate.

    ``m`` [kg] is the material on the screen: ``capacity_t_h`` [t/h] × ``residence_s`` [s] on the screen
    area ``screen_area_m2`` [m²]; ``a`` is the collision acceleration between particles and panel [m/s²].
    The paper's 425.78 Pa at 18 t/h does not state its residence time or area.
    """
    check_positive("capacity_t_h", capacity_t_h)
    check_positive("screen_area_m2", screen_area_m2)
    check_positive("residence_s", residence_s)
    check_nonnegative("collision_acceleration_m_s2", collision_acceleration_m_s2)
    mass = capacity_t_h * 1000.0 / 3600.0 * residence_s
    return mass * (g_m_s2 + collision_acceleration_m_s2) / screen_area_m2


@dataclass(frozen=True)
class Clamp:
    """How one end of the panel is held in its beam profile.

    Parameters
    ----------
    angle_deg : float
        Direction of the clamp's tangent [deg], positive inclined *down into the span* at either end (so a
        symmetric installation has equal angles at both ends); 0 is horizontal. Within ±89°.
    rotational_stiffness : float
        Rotational stiffness of the clamp [N·m/rad per m of width]; ``inf`` is a rigid clamp, 0 a pin.
        The clamp acts in series with the half element next to it (``1/k = l0/(2D) + 1/k_r``), so ``inf``
        reproduces the rigid clamp of the discrete elastica and 0 the pinned end.
    """

    angle_deg: float = 0.0
    rotational_stiffness: float = math.inf

    def __post_init__(self):
        check_range("angle_deg", self.angle_deg, -89.0, 89.0)
        k = self.rotational_stiffness
        if isinstance(k, bool) or not isinstance(k, (int, float)) or math.isnan(k) or k < 0:
            raise ParameterError("rotational_stiffness", k, ">= 0 [N·m/rad per m] (inf: rigid)")

    @classmethod
    def flat_jaw(cls, jaw_length_m: float, thickness_m: float, youngs_modulus_pa: float,
                 angle_deg: float = 0.0) -> Clamp:
        """A panel end pressed flat between two rigid jaws (a clamp bar on the beam's top face), as a
        lower bound of its rotational stiffness ``k_r = E·c³/(3·t)`` [N·m/rad per m].

        Each half of the clamped thickness ``t`` is a Winkler layer of modulus ``E/(t/2)`` under one jaw of
        length ``c``; rotating the clamped length about its middle compresses it by ``θ·s`` at distance
        ``s``, and both faces together resist ``2·(2E/t)·c³/12``. ``E`` is the unconfined compression
        modulus (3μ for an incompressible material); friction and the confinement of a thin layer only
        stiffen it, so the estimate is a floor.
        """
        check_positive("jaw_length_m", jaw_length_m)
        check_positive("thickness_m", thickness_m)
        check_positive("youngs_modulus_pa", youngs_modulus_pa)
        return cls(angle_deg=angle_deg, rotational_stiffness=youngs_modulus_pa * jaw_length_m**3 / (3.0 * thickness_m))

    @property
    def rigid(self) -> bool:
        """Whether the clamp is rigid (infinite rotational stiffness)."""
        return math.isinf(self.rotational_stiffness)

    def end_stiffness(self, bending_stiffness: float, l0: float) -> float:
        """Rotational stiffness of the end node of the discrete elastica [N·m/rad per m]: the clamp in series
        with the half element ``2D/l0`` (0 without bending)."""
        if bending_stiffness <= 0.0:
            return 0.0
        half = 2.0 * bending_stiffness / l0
        if self.rigid:
            return half
        if self.rotational_stiffness == 0.0:
            return 0.0
        return 1.0 / (1.0 / half + 1.0 / self.rotational_stiffness)


@dataclass(frozen=True)
class PanelSpec:
    """Screen panel strip between the fixed-frame and the floating-frame beam.

    The model is the panel's mid-section, per unit width: a planar, geometrically nonlinear strip
    (membrane + bending) whose stress-free reference is straight with length ``span_m + slack_m``; its
    ends are clamped (horizontal tangent) to the beams, which are ``span_m`` apart at rest.

    Parameters (defaults are this project's assumptions; the paper gives none of them)
    ----------
    span_m : float
        Clear distance between the two beams at rest [m] (0.30).
    width_m
        Not a panel field any more: the panels' width is the deck's
        (:class:`flipflow_opt.deck.Deck`); giving it raises an error that says so.
    thickness_m : float
        Panel thickness [m] (0.006).
    slack_m : float
        Installed length change [m]: > 0 slack (reference longer than the span), < 0 pre-stretch (0.005).
    n_elements : int or "auto"
        Number of elements of the strip (320, the mesh-converged default: ``docs/panel.md``, "Mesh study"), or
        ``"auto"``: resolved when a run is set up from the strip's own length scales
        (:mod:`flipflow_opt.panel.mesh`).
    material : MooneyRivlin
        Table 1 polyurethane.
    pressure_pa : float
        Normal (follower) pressure of the material on the panel, eq (27) [Pa] (425.78 at 18 t/h).
    gravity_m_s2 : float
        Gravity for the self-weight [m/s²] (0 switches it off).
    incline_deg : float
        Screen inclination [deg]: gravity is rotated by this angle in the strip's plane (0).
    loss_factor : float
        Kelvin–Voigt (stiffness-proportional) part of the material damping: loss factor η at
        ``damping_ref_hz``; membrane and bending stresses get a viscous part ``E0·(η/ω_ref)·rate``
        (0.01). It damps the mesh's high-frequency modes (needed for mesh convergence of snapping
        responses) and lowers the stable step roughly as ``1/(ω_max²·η/ω_ref)``.
    carrier_damping_ratio : float
        Mass-proportional part: damping ratio at ``damping_ref_hz`` of a damping of the motion relative
        to the straight line between the moving ends (0.05). Together the two form a Rayleigh damping
        of about 3 % of critical at the panel's first modes (25–40 Hz); the paper gives none.
    damping_ref_hz : float
        Reference frequency of both damping parameters [Hz] (13).
    bending : bool
        Include the bending stiffness ``D = E0·t³/12`` (True); False gives a pure membrane (tests).
    left_clamp, right_clamp : Clamp
        How the ends are held: the left end on the fixed-frame beam, the right one on the floating-frame
        beam. Default rigid and horizontal: the ends are pressed flat onto the beams' top faces, and even
        the floor :meth:`Clamp.flat_jaw` of such a jaw is rigid for the panel (``docs/panel.md``).
    fatigue : Fatigue
        The elastomer's stress-life curve (:mod:`flipflow_opt.panel.fatigue`; the default is an assumption).
    accelerometer_hz : float or None
        Bandwidth the panel's acceleration is read at [Hz]: the cut-off of the zero-phase low-pass of the
        reported ``max_acceleration_g`` (None, the default: the solver's ``filter_hz``, 400 Hz — the paper's
        measuring chain sampled at 1 kHz, sect. III; its accelerometers reach 4 kHz). Landing beds put impulses
        into a node's acceleration, so its peak depends on this bandwidth (``docs/panel.md``).
    gross_motion_hz : float
        Cut-off of the panel's gross motion [Hz]: the same low-pass at this frequency gives
        ``max_acceleration_gross_g`` beside the headline (100, a few harmonics of the 13 Hz drive).
    """

    span_m: float = 0.30
    thickness_m: float = 0.006
    slack_m: float = 0.005
    n_elements: int | str = "auto"
    material: MooneyRivlin = field(default_factory=MooneyRivlin)
    pressure_pa: float = 425.78
    gravity_m_s2: float = G0
    incline_deg: float = 0.0
    loss_factor: float = 0.01
    carrier_damping_ratio: float = 0.05
    damping_ref_hz: float = 13.0
    bending: bool = True
    left_clamp: Clamp = field(default_factory=Clamp)
    right_clamp: Clamp = field(default_factory=Clamp)
    fatigue: Fatigue = field(default_factory=Fatigue)
    accelerometer_hz: float | None = None
    gross_motion_hz: float = 100.0

    def __post_init__(self):
        check_positive("span_m", self.span_m)
        check_positive("thickness_m", self.thickness_m)
        check_range("slack_m", self.slack_m, -0.5 * self.span_m, 2.0 * self.span_m)
        if self.span_m + self.slack_m <= 0:
            raise ParameterError("slack_m", self.slack_m, "> −span_m (span_m + slack_m must be > 0)")
        if self.n_elements != "auto":
            check_int_range("n_elements", self.n_elements, 4, 2000)
        if not isinstance(self.material, MooneyRivlin):
            raise ParameterError("material", self.material, "a MooneyRivlin")
        check_nonnegative("pressure_pa", self.pressure_pa)
        check_nonnegative("gravity_m_s2", self.gravity_m_s2)
        check_range("incline_deg", self.incline_deg, -89.0, 89.0)
        check_nonnegative("loss_factor", self.loss_factor)
        check_nonnegative("carrier_damping_ratio", self.carrier_damping_ratio)
        check_positive("damping_ref_hz", self.damping_ref_hz)
        if not isinstance(self.bending, bool):
            raise ParameterError("bending", self.bending, "True or False")
        for name in ("left_clamp", "right_clamp"):
            if not isinstance(getattr(self, name), Clamp):
                raise ParameterError(name, getattr(self, name), "a Clamp")
        if not isinstance(self.fatigue, Fatigue):
            raise ParameterError("fatigue", self.fatigue, "a Fatigue")
        if self.accelerometer_hz is not None:
            check_positive("accelerometer_hz", self.accelerometer_hz)
        check_positive("gross_motion_hz", self.gross_motion_hz)

    @property
    def reference_length_m(self) -> float:
        """Stress-free length ``span + slack`` [m]."""
        return self.span_m + self.slack_m

    @property
    def mass_per_area(self) -> float:
        """Panel mass per unit area ``ρ·t`` [kg/m²]."""
        return self.material.rho * self.thickness_m

    @property
    def bending_stiffness(self) -> float:
        """Bending stiffness per unit width ``E0·t³/12`` [N·m] (0 without bending)."""
        return self.material.initial_modulus * self.thickness_m**3 / 12.0 if self.bending else 0.0

    def clamp_geometry(self) -> tuple[float, float, float, float]:
        """``(phi_left, phi_right, k_left, k_right)``: the clamp tangent directions [rad] along the strip
        (left to right) and the rotational stiffnesses of the end nodes [N·m/rad per m]
        (:meth:`Clamp.end_stiffness`)."""
        l0 = self.reference_length_m / self.n_elements
        d = self.bending_stiffness
        return (-math.radians(self.left_clamp.angle_deg), math.radians(self.right_clamp.angle_deg),
                self.left_clamp.end_stiffness(d, l0), self.right_clamp.end_stiffness(d, l0))
