"""Where every input of a design comes from: the paper, this project's assumption, a calibration, the study's
config or a design variable (for design reviews: ``report.md`` and ``best.json`` of optimisation studies).

The sources describe :meth:`Design.from_paper`; a value that differs from it is marked as set by the config,
and a design variable's path as a design variable.
"""

from __future__ import annotations

import dataclasses

from flipflow_opt.pipeline import calibrated
from flipflow_opt.pipeline.design import Design, get_path

#: the panel's fitted inputs: fitted on the coupled deck to the figures of ``calibrated.FITTED``
PANEL_FIT = (f"fitted on the {calibrated.COUPLING} coupled deck to the paper's steady-condition "
             f"{', '.join(calibrated.FITTED)} (ξ = 0.1, z = 10, {calibrated.OPERATING_HZ:g} Hz); held out: "
             f"{', '.join(calibrated.HELD_OUT)} (flipflow_opt/pipeline/calibrated.py, docs/ledger.md)")
#: the eccentric moment: the body study's, not refitted for the panel
EXCITER_FIT = ("the body study's calibration on the paper's Table 3 (studies/tang2020_body.toml), "
               "not refitted for the panel (flipflow_opt/pipeline/calibrated.py)")

#: the source of each input of Design.from_paper() (a dotted path, or a prefix ending in ".")
SOURCES = {
    "body.m1": "paper, Table 2", "body.m2": "paper, Table 2",
    "body.k1x": "paper, Table 2", "body.k1y": "paper, Table 2 (k1y = k1x)",
    "body.k2x": "paper, Table 2", "body.k2y": "paper, Table 2 (k2y = 2·k2x)",
    "body.xi_x": "paper, steady working condition (sect. IV.B)", "body.z_x": "paper, steady working condition",
    "body.xi_y": "paper, steady working condition (ξy = ξx)", "body.z_y": "paper, steady working condition (zy = zx)",
    "exciter.m0e": EXCITER_FIT,
    "panel.slack_m": PANEL_FIT, "panel.thickness_m": PANEL_FIT,
    "load.pressure_pa": "paper, eq (27) at 18 t/h",
    "load.model": "paper: the eq (27) pressure, a massless follower load",
    "load.restitution": "assumed: a wet fine-coal bed lands plastically (used by the bed model only)",
    "load.bulk_density_kg_m3": "assumed: fine coal's loose bulk density, 800–900 kg/m³ (the bed's depth only)",
    "panel.pressure_pa": "derived: the load's follower pressure",
    "panel.material.state": "model choice: plane strain (a wide panel's mid-section)",
    "panel.material.": "paper, Table 1 (Mooney–Rivlin polyurethane)",
    "panel.gravity_m_s2": "standard gravity", "panel.incline_deg": "assumed: horizontal deck",
    "panel.bending": "model choice: bending stiffness on",
    "panel.span_m": "assumed (the paper gives no panel geometry)",
    "deck.width_m": "paper, Table 2 (screen width)",
    "deck.n_panels": "assumed: the screen's 1.2 m length (Table 2) over the 0.30 m span",
    "deck.pattern": "assumed: alternating, as the beams alternate on a flip-flow screen",
    "deck.lump_mass": "model choice: Table 2's frame masses taken as measured with the panels on",
    "panel.loss_factor": "assumed (the paper gives no panel damping)",
    "panel.carrier_damping_ratio": "assumed (the paper gives no panel damping)",
    "panel.damping_ref_hz": "assumed", "panel.n_elements": "numerical setting",
    "panel.left_clamp": "assumed: rigid, horizontal (how the panels are held, docs/panel.md)",
    "panel.right_clamp": "assumed: rigid, horizontal (how the panels are held, docs/panel.md)",
    "operating_hz": "assumed (the paper: 'about 13 Hz')",
}


def _leaves(obj, prefix=""):
    """``(path, value)`` of the scalar fields of nested dataclasses (None sub-objects as one leaf)."""
    for f in dataclasses.fields(obj):
        if not f.init:
            continue
        v = getattr(obj, f.name)
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v) and not path.endswith("_clamp"):
            yield from _leaves(v, path + ".")
        else:
            yield path, v


def _source(path: str) -> str | None:
    if path in SOURCES:
        return SOURCES[path]
    for key, src in SOURCES.items():
        if key.endswith(".") and path.startswith(key):
            return src
    return None


def input_provenance(design: Design, variables: dict | None = None, ties: dict | None = None) -> dict:
    """``{path: {"value", "source"}}`` of the physical inputs of ``design`` (body, exciter, panel, load, operating
    frequency; solver settings are numerical and left out; unset optional inputs are omitted).
    ``variables``: ``{path: name}`` of the study's design variables; ``ties``: ``{y path: (x path, factor)}``
    in force."""
    variables = variables or {}
    ties = ties or {}
    paper = Design.from_paper()
    out = {}
    for part in ("body", "exciter", "panel", "load"):
        obj = getattr(design, part)
        if obj is None:
            continue
        for path, value in _leaves(obj, part + "."):
            out[path] = value
    out["operating_hz"] = design.operating_hz
    rows = {}
    for path, value in out.items():
        if value is None:
            continue
        if path in variables:
            src = f"design variable `{variables[path]}`"
        elif path in ties:
            x, factor = ties[path]
            src = f"tied: {factor:g} × `{x}`" + (f" (design variable `{variables[x]}`)" if x in variables else "")
        else:
            try:
                ref = get_path(paper, path)
            except ValueError:
                ref = object()
            src = _source(path) if ref == value else "set in the study's config"
            if src is None:
                src = "assumed (project default)" if ref == value else "set in the study's config"
        rows[path] = {"value": value if isinstance(value, (int, float, str, bool, type(None))) else repr(value),
                      "source": src}
    return rows
