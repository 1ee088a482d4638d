"""The screen deck: the panels on the machine — how many, how wide, which way round.

A flip-flow screen's deck is a row of panels along the screen, each stretched between a beam of the fixed
frame and a beam of the floating frame; the beams alternate, so the panels alternate too: one runs from a
fixed beam to a floating one (``"fixed_to_floating"``, the strip of :mod:`flipflow_opt.panel` with its left
end on the fixed frame), the next from a floating beam to a fixed one (``"floating_to_fixed"``, the mirror
image). The paper gives the screen's size (Table 2: 1.2 m long, 0.84 m wide) but not its panels; the
defaults here — four panels across the 1.2 m at today's 0.30 m span, as wide as the screen, alternating —
are this project's assumption (:meth:`Deck.for_screen`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from flipflow_opt._validation import ParameterError, check_int_range, check_positive
from flipflow_opt.body.params import ScreenBody
from flipflow_opt.panel.spec import G0, PanelSpec

ORIENTATIONS = ("fixed_to_floating", "floating_to_fixed")
PATTERNS = ("alternate", *ORIENTATIONS)
#: the screen's length and width [m] (Tang 2020, Table 2)
SCREEN_LENGTH_M = 1.2
SCREEN_WIDTH_M = 0.84


@dataclass(frozen=True)
class Deck:
    """The panels on the machine.

    Parameters
    ----------
    n_panels : int
        Number of panels along the screen (4: the screen's 1.2 m over the 0.30 m span; assumed).
    width_m : float
        Width of each panel across the screen [m] (0.84, the screen's width in Table 2).
    pattern : str
        Orientations along the screen: ``"alternate"`` (fixed→floating, floating→fixed, …, as the beams
        alternate on a flip-flow screen), or every panel ``"fixed_to_floating"`` or ``"floating_to_fixed"``.
    lump_mass : bool
        Add the panels' and the material's mass to the frames, half to each (off by default: Table 2's frame
        masses are taken as measured, with the panels on). The damping groups ξ, z stay the design variables,
        so the physical dampers follow the heavier frames.
    """

    n_panels: int = 4
    width_m: float = SCREEN_WIDTH_M
    pattern: str = "alternate"
    lump_mass: bool = False

    def __post_init__(self):
        check_int_range("n_panels", self.n_panels, 1, 1000)
        check_positive("width_m", self.width_m)
        if self.pattern not in PATTERNS:
            raise ParameterError("pattern", self.pattern, f"one of {list(PATTERNS)}")
        if not isinstance(self.lump_mass, bool):
            raise ParameterError("lump_mass", self.lump_mass, "True or False")

    @classmethod
    def for_screen(cls, length_m: float = SCREEN_LENGTH_M, span_m: float = 0.30, **kw) -> Deck:
        """As many panels of ``span_m`` as fit along a screen of ``length_m`` [m] (beams taken as thin)."""
        check_positive("length_m", length_m)
        check_positive("span_m", span_m)
        n = math.floor(length_m / span_m + 1e-9)
        if n < 1:
            raise ParameterError("span_m", span_m, f"<= the screen length {length_m} m")
        return cls(n_panels=n, **kw)

    def orientations(self) -> tuple[str, ...]:
        """The orientation of each panel along the screen."""
        if self.pattern == "alternate":
            return tuple(ORIENTATIONS[i % 2] for i in range(self.n_panels))
        return (self.pattern,) * self.n_panels

    def distinct_orientations(self) -> tuple[str, ...]:
        """The deck's distinct orientations, in the order they first appear along the screen (one strip each in
        the coupled deck)."""
        return tuple(dict.fromkeys(self.orientations()))

    def count(self, orientation: str) -> int:
        """How many panels have ``orientation``."""
        if orientation not in ORIENTATIONS:
            raise ParameterError("orientation", orientation, f"one of {list(ORIENTATIONS)}")
        return self.orientations().count(orientation)

    def panel_mass_kg(self, panel: PanelSpec, material_kg_m2: float | None = None) -> float:
        """Mass of one panel with the material on it [kg]: ``(ρ·t·L₀ + m_mat·span)·width``, the material's areal
        mass ``m_mat`` [kg/m²] given, or the pressure's ``p/g``."""
        mat = panel.pressure_pa / G0 if material_kg_m2 is None else material_kg_m2
        return (panel.mass_per_area * panel.reference_length_m + mat * panel.span_m) * self.width_m

    def lumped_body(self, body: ScreenBody, panel: PanelSpec, material_kg_m2: float | None = None) -> ScreenBody:
        """The frames as the evaluation takes them: ``body`` itself, or with :attr:`lump_mass` the panels' and the
        material's mass (:meth:`panel_mass_kg`) added, half to each frame."""
        if not self.lump_mass:
            return body
        add = 0.5 * self.panel_mass_kg(panel, material_kg_m2) * self.n_panels
        return dataclasses.replace(body, m1=body.m1 + add, m2=body.m2 + add)
