"""``report.md`` of the panel study."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline.calibration_bracket import FIGURE_TOLERANCE, settled_runs
from flipflow_opt.pipeline.evaluation import natural_frequencies_hz
from flipflow_opt.reference import FIG11_ACCELERATION_G, PANEL_REDUCTION_PCT, PANEL_STEADY
from flipflow_opt.study.confidence import fatigue_note
from flipflow_opt.study.plots import markdown_table, orbit_of, orbit_table

_SENS = ["panel_max_displacement_m", "panel_max_velocity_m_s", "panel_max_acceleration_g", "panel_max_stress_pa",
         "panel_mid_stress_pa", "panel_edge_stress_pa"]


def _reduction(df, col) -> tuple[dict, str]:
    """Reduction [%] of each maximum from the lowest to the highest value of ``col`` over the settled
    runs, and the interval actually used."""
    ok = settled_runs(df).sort_values(col)
    if len(ok) < 2:
        return {}, "n/a (fewer than two settled runs)"
    first, last = ok.iloc[0], ok.iloc[-1]
    return ({m: 100.0 * (float(first[m]) - float(last[m])) / float(first[m]) for m in _SENS},
            f"{first[col]:g}→{last[col]:g}, {len(ok)} settled runs")


def _fmt(v, scale=1.0, digits=4):
    return "—" if v is None or (isinstance(v, float) and np.isnan(v)) else f"{float(v) * scale:.{digits}g}"


def write_panel_report(stage: Path, *, cfg, design, cal, point, point_rec, sweep_xi, sweep_z, freq, m0e_body,
                       figures, bracket_rows=(), bracket=None) -> None:
    """Write ``report.md`` into ``stage``."""
    p = design.panel
    m0e = design.exciter.m0e
    lines = [
        f"# Panel at the steady working condition vs Tang 2020 (study `{cfg.study.name or 'tang2020_panel'}`)", "",
        cfg.study.description or "", "",
        f"Config hash `{cfg.config_hash()[:16]}`; provenance in `provenance.json`.", "",
        "## Design", "",
        markdown_table([
            {"part": "body", "value": f"Table 2 masses and stiffnesses, xi_x = {design.body.xi_x_effective:.4g}, "
                                      f"z_x = {design.body.z_x:g} "
                                      f"(r1x = {design.body.r1x:.4g}, r2x = {design.body.r2x:.4g} N·s/m)"},
            {"part": "operating frequency", "value": f"{design.operating_hz:g} Hz "
                                                     "(assumed: the paper's \"about 13 Hz\")"},
            {"part": "exciter", "value": f"m0e = {_fmt(m0e)} kg·m"},
            {"part": "panel", "value": f"span {p.span_m:g} m, width {design.deck.width_m:g} m, "
                                       f"thickness {p.thickness_m * 1e3:.4g} mm, "
                                       f"slack {p.slack_m * 1e3:.4g} mm, {p.n_elements} elements, "
                                       f"load: {design.load.describe()}"},
            {"part": "panel damping", "value": f"Kelvin–Voigt loss factor {p.loss_factor:g} and carrier damping ratio "
                                               f"{p.carrier_damping_ratio:g} at {p.damping_ref_hz:g} Hz (assumed)"},
            {"part": "accelerations", "value": f"{design.solver.filter_order}th-order Butterworth at "
                                               f"{design.solver.filter_hz:g} Hz"},
        ]), "",
    ]
    lines += _inputs_table(cfg, design, m0e_body)
    if point_rec is not None and point_rec.get("panel_fatigue_life_h") is not None:
        lines += ["## Fatigue at the steady condition", "", fatigue_note(point_rec, design.panel.fatigue), ""]
    if cal is not None:
        rows = []
        for r in cal.table():
            rows.append({"kind": r["kind"], "name": r["name"], "model": _fmt(r.get("value")),
                         "paper": _fmt(r.get("target")), "rel. error": "" if r.get("rel_error") is None
                         else f"{100 * r['rel_error']:+.1f} %", "bounds": r.get("bounds", "")})
        frozen_keys = ["panel.span_m", "deck.width_m", "panel.loss_factor", "panel.carrier_damping_ratio",
                       "panel.n_elements", "load.pressure_pa", "solver.filter_hz", "operating_hz", "body.xi_x",
                       "body.z_x"]
        lines += [
            "## Calibration", "",
            f"Least squares on relative residuals from the best of {len(cal.starts)} starting points "
            f"({cal.n_evaluations} evaluations; {cal.message}; success: {cal.success}); the reading of each figure is "
            "stated above.", "",
            markdown_table(rows), "",
            "Frozen before the fit (the full list is in `calibration.json`): "
            + ", ".join(f"`{k}` = {cal.frozen[k]}" for k in frozen_keys if k in cal.frozen) + ".", "",
        ]
        bad = [r for r in cal.residuals if r["rel_error"] is not None and abs(r["rel_error"]) > 0.05]
        if bad:
            lines += ["The fit does not reach all fitted figures within 5 %: "
                      + ", ".join(f"`{r['name']}` {100 * r['rel_error']:+.0f} %" for r in bad)
                      + ". These residuals are the honest distance between this strip model and the paper's FE model "
                      "with the stated frozen assumptions; `calibration_starts.csv` shows the cost at every start (the "
                      "response is rugged: snapping panels change their period multiple with their parameters).", ""]
        lines += bound_notes(cal.fitted)
        if bracket is not None:
            lines += bracket_section(bracket, bracket_rows, list(cal.fitted))
    else:
        lines += _paper_figures_without_fit(cfg, point_rec)
    if m0e is not None and cfg.calibration.eccentric_moment != "table3" and abs(m0e / m0e_body - 1.0) <= 1e-3:
        lines += [f"Eccentric moment {m0e:.5g} kg·m, the body study's Table 3 calibration ({m0e_body:.5g} kg·m): one "
                  "machine for the body and the panel.", ""]
    elif m0e is not None and cfg.calibration.eccentric_moment != "table3":  # another exciter than the body's
        lines += [f"Eccentric moment of this steady condition {m0e:.4g} kg·m against {m0e_body:.4g} kg·m from the body "
                  f"study's Table 3 calibration: ratio {m0e / m0e_body:.2f}. Both cannot hold for one machine: either "
                  "the start-up test ran at a lower exciter setting than the steady condition, or this strip model "
                  "needs more excitation than the paper's FE model to reach its panel figures (no material inertia "
                  "on the panel, plane strain, assumed span and damping).", ""]
    lines += ["## Calibrated point", "",
              markdown_table([{"metric": k, "value": _fmt(v) if not isinstance(v, (bool, str)) else str(v)}
                              for k, v in point_rec.items()]), ""]
    (red_xi, span_xi), (red_z, span_z) = _reduction(sweep_xi, "xi_x"), _reduction(sweep_z, "z_x")
    sens_rows = []
    for m in _SENS:
        sens_rows.append({"metric": m, f"model ξ {span_xi} [%]": _fmt(red_xi.get(m), digits=3),
                          "paper ξ [%]": PANEL_REDUCTION_PCT["xi"].get(m, ""),
                          f"model z {span_z} [%]": _fmt(red_z.get(m), digits=3),
                          "paper z [%]": PANEL_REDUCTION_PCT["z"].get(m, "")})
    acc_red = red_xi.get("panel_max_acceleration_g")
    acc_text = "n/a" if acc_red is None else ("falls" if acc_red > 0 else "does not fall")
    stress_red = red_xi.get("panel_max_stress_pa")
    if stress_red is None:
        stress_text = "n/a"
    else:
        least = abs(stress_red) < min(abs(red_xi[m]) for m in _SENS[:3])
        stress_text = (f"changes by {stress_red:.3g} % over ξ, "
                       f"{'the least' if least else 'not the least'} sensitive of the maxima")
    (xi_lo, g_lo), (xi_hi, g_hi) = FIG11_ACCELERATION_G.items()
    fig11 = f"{g_lo:g} g at ξ = {xi_lo:g} and {g_hi:g} g at ξ = {xi_hi:g}"
    fig11_change = 100.0 * (g_hi / g_lo - 1.0)
    modes, anti = natural_frequencies_hz(design.effective_body(), design.operating_hz)
    n_failed = int((sweep_xi["status"] != "ok").sum() + (sweep_z["status"] != "ok").sum())
    n_unsettled = int(((sweep_xi["status"] == "ok") & (sweep_xi["panel_converged"] == False)).sum()  # noqa: E712
                      + ((sweep_z["status"] == "ok") & (sweep_z["panel_converged"] == False)).sum())  # noqa: E712
    lines += [
        "## Damping sweeps", "",
        "Reduction of each maximum from the lowest to the highest damping value (positive: it falls), paper "
        "sect. IV.D / Fig 15 beside it; data in `sweep_xi.csv`, `sweep_z.csv` (all metrics, reused by the "
        "regressions study), figures `sweep_xi`, `sweep_z`, `distributions_xi`, `distributions_z`.", "",
        markdown_table(sens_rows), "",
        f"- Paper: \"accelerations of the screen panel can be effectively adjusted by the damping ratio\" — model: "
        f"the maximum acceleration {acc_text} over ξ ({_fmt(acc_red, digits=3)} %).",
        f"- Paper: \"low sensitivities of maximum stresses\" ({PANEL_REDUCTION_PCT['xi']['panel_max_stress_pa']:g} % "
        f"over ξ) — model: the maximum stress {stress_text}.",
        f"- Paper (held out): {fig11} on the mid-section ({fig11_change:+.0f} %; its text says "
        f"{PANEL_REDUCTION_PCT['xi']['panel_max_acceleration_g']:g} %) — model: "
        + " and ".join(f"{_fmt(_at(sweep_xi, 'xi_x', xi, 'panel_max_acceleration_g'), digits=3)} g"
                       for xi in FIG11_ACCELERATION_G) + ".",
        f"- Sweep points that failed: {n_failed}; that did not settle to a periodic state: {n_unsettled} (marked in "
        "the figures, left out of the reductions above). The sweeps set the y groups equal to the x ones "
        "(ξy = ξx, zy = zx, as the paper's working condition).", "",
        "Orbit of every sweep point (`period-k`: settled on an orbit of k excitation periods, its peaks taken over "
        "the whole orbit; `unsettled`: the cycle cap came first):", "",
        orbit_table(sweep_xi, "xi_x"), "", orbit_table(sweep_z, "z_x"), "",
        "## Operating frequency", "",
        "The steady response is very sensitive to the operating frequency between the fixed frame's "
        f"anti-resonance ({anti:.2f} Hz) and the second mode ({modes[1]:.2f} Hz) of this design's body:", "",
        markdown_table([{"operating_hz": r["operating_hz"],
                         "rel. disp. x [mm]": _fmt(r["relative_displacement_x_m"], 1e3),
                         "phase [deg]": _fmt(r["phase_difference_x_deg"]),
                         "panel acc. [g]": _fmt(r["panel_max_acceleration_g"]),
                         "panel max stress [kPa]": _fmt(r["panel_max_stress_pa"], 1e-3),
                         "orbit": orbit_of(r)} for r in freq.to_dict("records")]), "",
        "## Figures", "", *[f"- `{n}.png` / `{n}.svg`" for n in figures], "",
    ]
    (stage / "report.md").write_text("\n".join(lines), encoding="utf-8")


def _at(df, col, value, metric):
    sel = df[np.isclose(df[col].astype(float), value) & (df["status"] == "ok")]
    return float(sel[metric].iloc[0]) if len(sel) else None


def bound_notes(fitted: dict, rel_tol: float = 1e-6) -> list[str]:
    """A warning for each fitted unknown that ended on a bound (``fitted``: name → (value, (low, high))): the fit
    would have gone further, and the bound — a physical limit of the calibration — is not widened to follow it."""
    out = []
    for name, (value, (lo, hi)) in fitted.items():
        tol = rel_tol * max(abs(hi - lo), 1e-300)
        side = "upper" if abs(value - hi) <= tol else ("lower" if abs(value - lo) <= tol else None)
        if side:
            out.append(f"**`{name}` ended on its {side} bound ({value:.6g})**: the fit would go further. The bounds "
                       "are the calibration's physical limits; they are not widened to follow it — the residuals "
                       "above are what this machine reaches within them.")
    return out + [""] if out else []


def bracket_section(grid, rows, unknowns) -> list[str]:
    """The report's section on the grid over the bounds (``calibration_bracket``)."""
    tol = f"{FIGURE_TOLERANCE:.0%}".replace("%", " %")
    out = ["### What the bounds reach", "",
           f"A {len(grid)}-point grid over the bounds of {', '.join(f'`{u}`' for u in unknowns)} "
           f"({len(settled_runs(grid))} settled runs; `bracket.csv`), for every fitted or held-out figure the fit "
           f"misses by more than {tol}: the range over the settled grid points and the point closest to the paper's "
           "value (`bracket_summary.csv`).", ""]
    if not rows:
        return out + [f"The fit is within {tol} of every fitted and held-out figure.", ""]
    table = []
    for r in rows:
        inside = r.get("paper_inside_range")
        table.append({"figure": r["figure"], "paper": _fmt(r["paper"]), "fitted": _fmt(r["fitted"]),
                      "grid range": f"{_fmt(r.get('grid_min'))} … {_fmt(r.get('grid_max'))}",
                      "closest": f"{_fmt(r.get('closest'))} ({100 * r['closest_rel_error']:+.1f} %)"
                      if r.get("closest") is not None else "—",
                      "at": r.get("closest_at", "—"),
                      "paper's value": "—" if inside is None else ("inside the range" if inside
                                                                   else "outside: not reached in the bounds")})
    out += [markdown_table(table), ""]
    out_of_reach = [r["figure"] for r in rows if r.get("reachable_within_tolerance") is False]
    if out_of_reach:
        out += [f"No point of the bounds comes within {tol} of " + ", ".join(f"`{f}`" for f in out_of_reach)
                + ": with the fixed inputs stated above, that is a finding about this machine, not a reason to "
                "widen the bounds or free a fixed input.", ""]
    return out


def _reading(cfg) -> str:
    """How the paper's maximum deflection is read in this study (by the metric its calibration names)."""
    names = set(cfg.calibration.targets) | set(cfg.calibration.held_out)
    mm = 1e3 * PANEL_STEADY["panel_max_displacement_m"]
    if "panel_max_deflection_m" in names:
        return (f"The {mm:g} mm is compared with `panel_max_deflection_m`, the deflection normal to the chord "
                "between the beams with the static sag included: the paper's \"maximum deformation ... in the middle "
                f"of the screen panel with the deflection of {mm:g} mm\" is an FE nephogram's deformation from the "
                "flat, unloaded panel.")
    return (f"The {mm:g} mm is compared with `panel_max_displacement_m`, the largest displacement from the static "
            "loaded shape (the motion about the loaded shape, without the static sag that "
            "`panel_max_deflection_m` includes).")


def _inputs_table(cfg, design, m0e_body) -> list[str]:
    """What is fixed (from the paper, from the body study, as an assumption), what is fitted and what is held out,
    stated before any fit."""
    c = cfg.calibration
    b, p, deck, sv = design.body, design.panel, design.deck, design.solver
    m = p.material
    fitted = set(c.unknowns) if c.enabled else set()

    def status(path, default):
        return "fitted" if path in fitted else default

    m0e_src = ("fixed from the body study (Table 3 calibration, computed in this run)"
               if c.eccentric_moment == "table3" else "set in the config")
    rows = [
        {"input": "Table 1: Mooney–Rivlin C10, C01, density", "value": f"{m.C10:g} Pa, {m.C01:g} Pa, {m.rho:g} kg/m³",
         "status": "fixed from the paper"},
        {"input": "Table 2: m1, m2, k1x, k2x", "value": f"{b.m1:g} kg, {b.m2:g} kg, {b.k1x:g} N/m, {b.k2x:g} N/m",
         "status": "fixed from the paper"},
        {"input": "load (eq 27 at 18 t/h)", "value": design.load.describe(),
         "status": "fixed from the paper" if design.load == Load() else "set in the config"},
        {"input": "exciter eccentric moment", "value": f"{design.exciter.m0e:.5g} kg·m (Table 3: {m0e_body:.5g})",
         "status": status("exciter.m0e", m0e_src)},
        {"input": "steady condition: damping, frequency",
         "value": f"ξ = {b.xi_x_effective:.4g}, z = {b.z_x:g} (sect. IV.B states ξ = 0.1, z = 10 for the panel "
                  f"figures), {design.operating_hz:g} Hz (\"about 13 Hz\")", "status": "chosen, stated"},
        {"input": "panel loss factor, carrier damping", "value": f"{p.loss_factor:g}, {p.carrier_damping_ratio:g} at "
                                                                f"{p.damping_ref_hz:g} Hz",
         "status": "fixed assumption (the paper gives no panel damping)"},
        {"input": "acceleration filter", "value": f"{sv.filter_order}th-order Butterworth at {sv.filter_hz:g} Hz",
         "status": "fixed assumption (the rig sampled at 1 kHz)"},
        {"input": "span, deck", "value": f"{p.span_m:g} m; {deck.n_panels} panels, {deck.width_m:g} m wide, "
                                         f"{deck.pattern}", "status": "fixed assumption"},
        {"input": "coupling", "value": design.coupling, "status": "model choice"},
        {"input": "panel thickness", "value": f"{1e3 * p.thickness_m:.4g} mm",
         "status": status("panel.thickness_m", "fixed")},
        {"input": "panel slack", "value": f"{1e3 * p.slack_m:.4g} mm", "status": status("panel.slack_m", "fixed")},
        {"input": "clamps", "value": f"left {p.left_clamp}, right {p.right_clamp}", "status": "fixed assumption"},
    ]
    for name, bounds in c.unknowns.items():
        if c.enabled and name not in ("exciter.m0e", "panel.thickness_m", "panel.slack_m"):
            rows.append({"input": name, "value": "", "status": f"fitted in {bounds}"})
    fig = [{"figure": n, "paper": f"{v:.5g}", "role": "fitted" if c.enabled else "target (not fitted in this run)"}
           for n, v in c.targets.items()]
    fig += [{"figure": n, "paper": f"{v:.5g}", "role": "held out"} for n, v in c.held_out.items()]
    bounds = "; ".join(f"`{k}` in [{v[0]:g}, {v[1]:g}]" for k, v in c.unknowns.items()) if c.enabled else "none"
    return ["## What is fixed, what is fitted, what is held out", "",
            "Stated before the fit (changing a fixed input needs a physical argument written next to the change). "
            f"Fitted unknowns: {bounds}.", "", markdown_table(rows), "", markdown_table(fig), "", _reading(cfg), ""]


def _paper_figures_without_fit(cfg, point_rec) -> list[str]:
    """The configured targets and held-out figures beside the model's, when the calibration is disabled."""
    c = cfg.calibration
    rows = []
    for kind, group in (("target (not fitted in this run)", c.targets), ("held out", c.held_out)):
        for name, paper in group.items():
            model = point_rec.get(name)
            rel = "" if model is None or not paper else f"{100 * (model / paper - 1):+.1f} %"
            rows.append({"kind": kind, "name": name, "model": _fmt(model), "paper": _fmt(paper), "rel. error": rel})
    return ["## The paper's figures at this design", "",
            "Calibration disabled (`[calibration] enabled = false`): the configured design is used as is — with the "
            "defaults, `Design.from_paper()`'s panel slack, thickness and eccentric moment "
            "(`flipflow_opt/pipeline/calibrated.py`). "
            "The figures below are the model's at that design against the paper's; none was fitted in this run.", "",
            markdown_table(rows), ""]
