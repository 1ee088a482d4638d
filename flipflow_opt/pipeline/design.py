"""A design: the body with its springs, the exciter, the panel, the operating point and solver settings."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from flipflow_opt._validation import ParameterError, check_positive
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.deck.spec import Deck
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.solver import SolverSettings
from flipflow_opt.panel.spec import PanelSpec
from flipflow_opt.pipeline import calibrated


@dataclass(frozen=True)
class StartupSettings:
    """Start-up sweep of the ``startup_max_displacement_m`` metric: a linear ramp from rest to the
    operating frequency at ``ramp_rate_hz_s`` [Hz/s] (default the paper's 25 Hz in 6 s), sampled at
    ``sample_hz``; the resonance window is ``±rel_band`` around the first undamped mode. ``with_panels``
    also runs the start-up with the deck's panels attached (:func:`flipflow_opt.deck.simulate_coupled_runup`:
    ``startup_coupled_max_displacement_m``, ``startup_panel_max_stress_pa``; about 1.5 × a coupled steady
    state's cost)."""

    ramp_rate_hz_s: float = 25.0 / 6.0
    sample_hz: float = 1000.0
    rel_band: float = 0.25
    enabled: bool = True
    with_panels: bool = False

    def __post_init__(self):
        check_positive("ramp_rate_hz_s", self.ramp_rate_hz_s)
        check_positive("sample_hz", self.sample_hz)
        check_positive("rel_band", self.rel_band)
        for name in ("enabled", "with_panels"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "True or False")


#: the ways the panels and the frames interact (:attr:`Design.coupling`)
COUPLINGS = ("one-way", "two-way")


@dataclass(frozen=True)
class Design:
    """One flip-flow screen design at its steady operating point.

    Parameters
    ----------
    body : ScreenBody
        Frames and rubber springs (Kelvin–Voigt, or a fractional x shear spring).
    exciter : Exciter
        Eccentric moment (or constant force) of the exciter.
    panel : PanelSpec
        The screen panel. Its ``pressure_pa`` is the load's follower pressure (the eq 27 pressure of
        ``"pressure"``, else 0), whatever the panel is given: set the material with ``load``.
    operating_hz : float
        Exciter speed at the steady working condition [Hz].
    solver : SolverSettings
        Panel solver settings.
    startup : StartupSettings
        The start-up sweep of ``startup_max_displacement_m``.
    deck : Deck
        The panels on the machine: their number, width, orientations and whether their mass is lumped onto
        the frames (:class:`~flipflow_opt.deck.Deck`).
    load : Load
        The material on the panel (:mod:`flipflow_opt.panel.load`): the paper's eq 27 pressure (the default), a
        bed that is thrown and lands (``"bed"``; one-way for now), or none.
    coupling : {"two-way", "one-way"}
        ``"two-way"`` (the default; the machine of ``Design.from_paper()`` is calibrated on it): the frames and
        one strip per panel orientation integrated together, the panels' end forces on the beams
        (:func:`flipflow_opt.deck.simulate_coupled`); ``"one-way"`` (the paper's model): the body's steady
        response prescribes the panel's end motion and the panel does not load the frames.
    """

    body: ScreenBody
    exciter: Exciter
    panel: PanelSpec
    operating_hz: float = 13.0
    solver: SolverSettings = field(default_factory=SolverSettings)
    startup: StartupSettings = field(default_factory=StartupSettings)
    deck: Deck = field(default_factory=Deck)
    coupling: str = calibrated.COUPLING
    load: Load = field(default_factory=Load)

    def __post_init__(self):
        for name, cls in (("body", ScreenBody), ("exciter", Exciter), ("panel", PanelSpec),
                          ("solver", SolverSettings), ("startup", StartupSettings), ("deck", Deck), ("load", Load)):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, getattr(self, name), f"a {cls.__name__}")
        check_positive("operating_hz", self.operating_hz)
        if self.coupling not in COUPLINGS:
            raise ParameterError("coupling", self.coupling, f"one of {list(COUPLINGS)}")
        # the panel's pressure is the load's (whatever the panel was given)
        if self.panel.pressure_pa != self.load.follower_pressure_pa:
            object.__setattr__(self, "panel", dataclasses.replace(self.panel,
                                                                  pressure_pa=self.load.follower_pressure_pa))

    @property
    def material_kg_m2(self) -> float:
        """The material's mass on the panel [kg/m²] (:attr:`Load.material_kg_m2`)."""
        return self.load.material_kg_m2

    @classmethod
    def from_paper(cls, **overrides) -> Design:
        """The paper's machine at its steady working condition: Table 2 masses and stiffnesses with
        ξ = 0.1, z = 10 (sect. IV.B), 425.78 Pa, 13 Hz, the body study's eccentric moment and the panel
        (slack, thickness) calibrated on the two-way coupled deck (:mod:`flipflow_opt.pipeline.calibrated`)."""
        kw = {
            "body": ScreenBody.from_paper(xi_x=0.1, z_x=10.0),
            "exciter": Exciter.eccentric(calibrated.M0E),
            "panel": PanelSpec(slack_m=calibrated.SLACK_M, thickness_m=calibrated.THICKNESS_M),
            "operating_hz": calibrated.OPERATING_HZ,
        }
        kw.update(overrides)
        return cls(**kw)

    def effective_body(self) -> ScreenBody:
        """The body used in the evaluation (with the deck's panel mass lumped onto the frames if asked:
        :meth:`Deck.lumped_body`)."""
        return self.deck.lumped_body(self.body, self.panel, self.material_kg_m2)

    def parts(self) -> dict:
        """The machine's parts as the deck layer takes them (:mod:`flipflow_opt.deck`): ``body`` (the frames as
        given: the deck lumps its own mass), ``exciter``, ``panel``, ``deck``, ``settings`` (the solver),
        ``operating_hz`` and ``load``; e.g. ``simulate_coupled(**design.parts())``."""
        return {"body": self.body, "exciter": self.exciter, "panel": self.panel, "deck": self.deck,
                "settings": self.solver, "operating_hz": self.operating_hz, "load": self.load}

    def replace_path(self, path: str, value) -> Design:
        """A copy with one nested field changed, e.g. ``"panel.slack_m"`` or ``"exciter.m0e"``."""
        return replace_path(self, path, value)


def replace_path(obj, path: str, value):
    """``dataclasses.replace`` along a dotted path of nested frozen dataclasses. A design's ``panel.pressure_pa``
    is the load's (:class:`Design`): the path is refused, naming ``load.pressure_pa``."""
    if isinstance(obj, Design) and path == "panel.pressure_pa":
        raise ParameterError(path, value, "set through load.pressure_pa (the panel's pressure is the load's)")
    head, _, rest = path.partition(".")
    if not dataclasses.is_dataclass(obj) or head not in {f.name for f in dataclasses.fields(obj) if f.init}:
        raise ParameterError(path, value, f"a path of {type(obj).__name__} fields "
                             f"({', '.join(f.name for f in dataclasses.fields(obj) if f.init)})")
    if rest:
        return dataclasses.replace(obj, **{head: replace_path(getattr(obj, head), rest, value)})
    return dataclasses.replace(obj, **{head: value})


def get_path(obj, path: str):
    """The value of a dotted path of nested dataclass fields."""
    for part in path.split("."):
        if not dataclasses.is_dataclass(obj) or not hasattr(obj, part):
            raise ParameterError(path, None, f"a path of {type(obj).__name__} fields")
        obj = getattr(obj, part)
    return obj
