"""One design in, one metrics record out: body steady response → panel end motions → panel FEM.

Metric names carry their unit; x is the screen's main vibration direction. Frame 1 is the fixed frame
(exciter, isolation springs), frame 2 the floating frame; the panel's left end rides on the fixed-frame
beam and its right end on the floating-frame beam.
"""

from __future__ import annotations

import math
import traceback

import numpy as np

from flipflow_opt.body.modes import undamped_modes_hz
from flipflow_opt.body.profiles import LinearRamp
from flipflow_opt.body.steady import G0, steady_response
from flipflow_opt.body.sweep import simulate_sweep
from flipflow_opt.deck import simulate_coupled, simulate_coupled_runup
from flipflow_opt.deck.spec import ORIENTATIONS
from flipflow_opt.panel.bed import BED_KEYS
from flipflow_opt.panel.driver import settled
from flipflow_opt.panel.motion import HarmonicEndMotion
from flipflow_opt.panel.solver import simulate_panel
from flipflow_opt.pipeline.design import Design

#: the headline panel figures: the worse orientation's, each with its statistics (``panel_tension_free_fraction``:
#: the share of a period in which the mid-span membrane tension is below
#: :data:`flipflow_opt.panel.stress_peaks.TENSION_FREE_N_M`, the panel hanging free;
#: ``panel_max_acceleration_g`` read at the panel's accelerometer bandwidth, ``panel_max_acceleration_gross_g``
#: at its gross motion's, ``panel_throw_number`` the mid-span's peak normal acceleration over ``g·cos(incline)``:
#: :mod:`flipflow_opt.panel.result`)
HEADLINE_METRICS = (
    "panel_max_displacement_m", "panel_max_deflection_m", "panel_max_velocity_m_s", "panel_max_acceleration_g",
    "panel_max_acceleration_raw_g", "panel_max_stress_pa", "panel_mid_stress_pa", "panel_edge_stress_pa",
    "panel_stress_range_pa", "panel_tension_free_fraction", "panel_max_acceleration_gross_g", "panel_throw_number",
)
PANEL_METRICS = HEADLINE_METRICS + ("panel_converged", "panel_period_multiple", "panel_orbit", "panel_n_elements")
BODY_METRICS = (
    "fixed_frame_acceleration_x_g", "floating_frame_acceleration_x_g", "fixed_frame_acceleration_y_g",
    "floating_frame_acceleration_y_g", "relative_displacement_x_m", "phase_difference_x_deg",
    "shear_spring_power_w", "isolation_spring_power_w", "r1x_n_s_m", "r2x_n_s_m", "shear_loss_factor_x",
    "transmitted_force_n", "startup_max_displacement_m", "resonance_margin_hz", "antiresonance_margin_hz",
    "fixed_frame_throw_number", "floating_frame_throw_number",
)
#: per panel orientation, the panel peaks (two-way: each orientation's strip; one-way: the one strip it runs, the
#: fixed→floating one, and None for the other)
ORIENTATION_METRICS = tuple(f"panel_{o}_{k.removeprefix('panel_')}" for o in ORIENTATIONS for k in HEADLINE_METRICS)
#: the worst beam of each frame: the peak magnitude and the largest peak-to-peak of the panels' force on it (two-way)
BEAM_METRICS = ("fixed_beam_reaction_peak_n", "fixed_beam_reaction_range_n", "floating_beam_reaction_peak_n",
                "floating_beam_reaction_range_n")
#: the start-up with the panels attached (``StartupSettings.with_panels``; None otherwise)
RUNUP_METRICS = ("startup_coupled_max_displacement_m", "startup_panel_max_stress_pa")
#: the statistics of each headline panel figure over its per-period peaks (:mod:`flipflow_opt.panel.driver`): the
#: mean, the window's maximum and the 95 % interval of the headline (an orbit's: its figure, a zero-width
#: interval), and ``panel_ci_half_width`` the largest relative half-width over the figures
STATISTIC_SUFFIXES = ("mean", "window_max", "ci_low", "ci_high")
STATISTIC_METRICS = (tuple(f"{m}_{s}" for m in HEADLINE_METRICS for s in STATISTIC_SUFFIXES)
                     + ("panel_ci_half_width",))
#: the panel's fatigue (:mod:`flipflow_opt.panel.fatigue`): the shortest life over the elements of every strip
#: [h], its element (0 at the fixed-frame end) and position along the strip [m], and whether the stress-life
#: curve is the unsourced default (``panel_fatigue_assumed``)
FATIGUE_METRICS = ("panel_fatigue_life_h", "panel_fatigue_element", "panel_fatigue_position_m",
                   "panel_fatigue_assumed")
#: the bed's figures (:mod:`flipflow_opt.panel.bed`; a window's with the statistics' suffixes) and its depth (None
#: without a bed: ``Design.load.model`` other than "bed")
BED_METRICS = BED_KEYS + ("bed_depth_m",)
BED_STATISTIC_METRICS = tuple(f"{m}_{s}" for m in BED_KEYS for s in STATISTIC_SUFFIXES)
#: per panel orientation, the bed's figures (as :data:`ORIENTATION_METRICS`: one-way only the fixed→floating one);
#: the headline ``bed_*`` is the larger of the orientations, each figure on its own, with that strip's statistics
BED_ORIENTATION_METRICS = tuple(f"bed_{o}_{k.removeprefix('bed_')}" for o in ORIENTATIONS for k in BED_KEYS)
METRICS = (PANEL_METRICS + STATISTIC_METRICS + FATIGUE_METRICS + BODY_METRICS + ORIENTATION_METRICS + BEAM_METRICS
           + RUNUP_METRICS + BED_METRICS + BED_STATISTIC_METRICS + BED_ORIENTATION_METRICS + ("coupling", "status"))
#: Numeric metrics (what constraints and calibration targets may name).
NUMERIC_METRICS = tuple(m for m in METRICS
                        if m not in ("status", "panel_converged", "panel_period_multiple", "panel_orbit",
                                     "panel_n_elements", "coupling", "panel_fatigue_assumed"))

_PANEL_KEYS = {
    "panel_max_displacement_m": "max_displacement_m", "panel_max_deflection_m": "max_deflection_m",
    "panel_max_velocity_m_s": "max_velocity_m_s", "panel_max_acceleration_g": "max_acceleration_g",
    "panel_max_acceleration_raw_g": "max_acceleration_raw_g", "panel_max_stress_pa": "max_stress_pa",
    "panel_mid_stress_pa": "mid_stress_pa", "panel_edge_stress_pa": "edge_stress_pa",
    "panel_stress_range_pa": "stress_range_pa", "panel_tension_free_fraction": "tension_free_fraction",
    "panel_max_acceleration_gross_g": "max_acceleration_gross_g", "panel_throw_number": "throw_number",
}


def end_motion(design: Design):
    """Steady body response at the operating frequency and the panel end motion it prescribes."""
    body = design.effective_body()
    r = steady_response(body, np.array([design.operating_hz]), design.exciter)
    motion = HarmonicEndMotion(design.operating_hz, r.x1[0], r.y1[0], r.x2[0], r.y2[0])
    return body, r, motion


def _peak_magnitude(a: complex, b: complex) -> float:
    """Largest ``sqrt(Re(A e^{iωt})² + Re(B e^{iωt})²)`` over a cycle."""
    return math.sqrt(0.5 * (abs(a) ** 2 + abs(b) ** 2) + 0.5 * abs(a * a + b * b))


def body_metrics(design: Design, body, r) -> dict:
    """Frame, rubber and ground metrics of the steady response ``r`` at the operating frequency. The frames' throw
    numbers are the classical screen's: the peak acceleration normal to the deck (the frames' y) over the
    normal component of gravity, ``a_y / (g·cos incline)``."""
    f = design.operating_hz
    w = 2 * math.pi * f
    x1, x2, y1, y2 = r.x1[0], r.x2[0], r.y1[0], r.y2[0]
    k1x, k1y = (body.isolation_spring(d).complex_stiffness(f) for d in ("x", "y"))
    k2x, k2y = (body.shear_spring(d).complex_stiffness(f) for d in ("x", "y"))
    # mean dissipated power of a complex spring with amplitude U: ½·ω·Im(K*)·|U|²
    shear = 0.5 * w * (np.imag(k2x) * abs(x1 - x2) ** 2 + np.imag(k2y) * abs(y1 - y2) ** 2)
    iso = 0.5 * w * (np.imag(k1x) * abs(x1) ** 2 + np.imag(k1y) * abs(y1) ** 2)
    return {
        "fixed_frame_acceleration_x_g": w * w * abs(x1) / G0,
        "floating_frame_acceleration_x_g": w * w * abs(x2) / G0,
        "fixed_frame_acceleration_y_g": w * w * abs(y1) / G0,
        "floating_frame_acceleration_y_g": w * w * abs(y2) / G0,
        "fixed_frame_throw_number": w * w * abs(y1) / (G0 * math.cos(math.radians(design.panel.incline_deg))),
        "floating_frame_throw_number": w * w * abs(y2) / (G0 * math.cos(math.radians(design.panel.incline_deg))),
        "relative_displacement_x_m": abs(x1 - x2),
        "phase_difference_x_deg": float(r.phase_difference_x_deg[0]),
        "shear_spring_power_w": float(shear),
        "isolation_spring_power_w": float(iso),
        "r1x_n_s_m": float(body.r1x),
        "r2x_n_s_m": float(body.r2x),
        "shear_loss_factor_x": float(np.imag(k2x) / np.real(k2x)),
        "transmitted_force_n": _peak_magnitude(complex(k1x * x1), complex(k1y * y1)),
        **frequency_margins(body, f),
    }


def natural_frequencies_hz(body, f_hz: float) -> tuple:
    """The x direction's two natural frequencies and the fixed frame's anti-resonance ``√(k2x/m2)/2π`` [Hz], with
    the springs' storage stiffnesses at ``f_hz`` (undamped modes of eq 21,
    :func:`flipflow_opt.body.modes.undamped_modes_hz`): ``(modes, anti)``."""
    k1 = float(np.real(body.isolation_spring("x").complex_stiffness(f_hz)))
    k2 = float(np.real(body.shear_spring("x").complex_stiffness(f_hz)))
    return undamped_modes_hz(body.m1, body.m2, k1, k2), math.sqrt(k2 / body.m2) / (2 * math.pi)


def frequency_margins(body, f_hz: float) -> dict:
    """Distances [Hz] of the operating frequency ``f_hz`` from the x direction's two natural frequencies
    (``resonance_margin_hz``, to the nearer) and from the fixed frame's anti-resonance ``√(k2x/m2)/2π``
    (``antiresonance_margin_hz``), with the springs' storage stiffnesses at ``f_hz`` (undamped modes of
    eq 21, :func:`flipflow_opt.body.modes.undamped_modes_hz`). A frequency converter setting or motor slip
    moves the operating point; these say how far it may move before the response changes character."""
    modes, anti = natural_frequencies_hz(body, f_hz)
    return {"resonance_margin_hz": float(min(abs(f_hz - fm) for fm in modes)),
            "antiresonance_margin_hz": float(abs(f_hz - anti))}


def startup_max_displacement(design: Design, body) -> float:
    """Largest |x1| of a start-up sweep (linear ramp from rest to the operating frequency, then one
    second at it) while passing through the first resonance: from the time the excitation frequency
    enters ``(1 − rel_band)·f1`` (f1 the first undamped mode) until it reaches the fixed frame's
    anti-resonance ``sqrt(k2x/m2)/2π`` (or the end of the ramp), so that the peak that lags behind the
    resonance is included; the whole sweep if the operating frequency stays below that window."""
    s = design.startup
    f_op = design.operating_hz
    ramp = f_op / s.ramp_rate_hz_s
    df = simulate_sweep(body, design.exciter, LinearRamp(0.0, f_op, ramp), duration_s=ramp + 1.0, sample_hz=s.sample_hz)
    f1 = body.undamped_modes_hz("x")[0]
    f_anti = body.p2_rad_s("x") / (2 * math.pi)
    f = df["freq_hz"].to_numpy()
    t = df["t_s"].to_numpy()
    start = (1.0 - s.rel_band) * f1
    near = (f >= start) & ((f <= f_anti) | (t <= ramp) & (f_anti <= start))
    x1 = np.abs(df["x1_m"].to_numpy())
    return float(x1[near].max() if near.any() else x1.max())


def _failed(reason: str) -> dict:
    rec = {m: None for m in METRICS}
    rec["status"] = f"failed: {reason}"
    return rec


def evaluate(design: Design) -> dict:
    """Metrics record of one design (names in :data:`METRICS`, units in the names).

    ``status`` is ``"ok"``, or ``"failed: <reason>"`` with every other value None (a failed or diverged
    evaluation is never a number). ``panel_converged`` is whether the panel's run is an answer: an orbit, or a
    stationary chaotic or quasi-periodic motion (:func:`flipflow_opt.panel.driver.settled`); an ``"unsettled"``
    run is ``"ok"`` but flagged, and the studies treat it as infeasible by default. Deterministic.
    """
    return evaluate_with_panel(design)[0]


def evaluate_with_panel(design: Design):
    """:func:`evaluate` that also returns the panel's :class:`PanelResult` (None when the evaluation
    failed before or in the panel run), for callers that need its distributions as well."""
    if not isinstance(design, Design):
        raise TypeError(f"evaluate() takes a Design, got {type(design).__name__}")
    if design.coupling == "two-way":
        rec, coupled = evaluate_coupled(design)
        return rec, (None if coupled is None or not coupled.ok else coupled.panels[worst_orientation(coupled)])
    try:
        body, r, motion = end_motion(design)
        rec = _frame_record(design, body, r)
        res = simulate_panel(design.panel, motion, design.solver, load=design.load)
    except Exception as err:  # noqa: BLE001 - any failure of the models is a failed design
        return _failed(f"{type(err).__name__}: {err}".splitlines()[0] + _where(err)), None
    if not res.ok:
        return _failed(res.status.removeprefix("failed: ")), res
    for name, key in _PANEL_KEYS.items():
        rec[name] = float(res.summary[key])
        rec[f"panel_fixed_to_floating_{name.removeprefix('panel_')}"] = rec[name]
    rec.update(_statistics([res.summary]))
    rec.update(_fatigue([res.summary], design))
    rec.update(_bed({ORIENTATIONS[0]: res.summary}, design))
    return _finish(rec, design, res), res


def _bed(summaries: dict, design: Design) -> dict:
    """The :data:`BED_METRICS`, :data:`BED_STATISTIC_METRICS` and :data:`BED_ORIENTATION_METRICS` of the strips'
    summaries by orientation (None without a bed, and for an orientation not run)."""
    out = dict.fromkeys(BED_METRICS + BED_STATISTIC_METRICS + BED_ORIENTATION_METRICS)
    if design.load.model != "bed":
        return out
    out["bed_depth_m"] = design.load.depth_m
    for key in BED_KEYS:
        for o, sm in summaries.items():
            out[f"bed_{o}_{key.removeprefix('bed_')}"] = float(sm[key])
        src = max(summaries.values(), key=lambda sm: sm[key])
        out[key] = float(src[key])
        for suffix in STATISTIC_SUFFIXES:
            v = src.get(f"{key}_{suffix}")
            out[f"{key}_{suffix}"] = None if v is None else float(v)
    return out


def _fatigue(summaries, design: Design) -> dict:
    """The :data:`FATIGUE_METRICS` of the strips' summaries: the shortest life's."""
    worst = min(summaries, key=lambda sm: sm["fatigue_life_h"])
    return {"panel_fatigue_life_h": float(worst["fatigue_life_h"]),
            "panel_fatigue_element": int(worst["fatigue_element"]),
            "panel_fatigue_position_m": float(worst["fatigue_position_m"]),
            "panel_fatigue_assumed": bool(design.panel.fatigue.assumed)}


def _statistics(summaries) -> dict:
    """The :data:`STATISTIC_METRICS` of the strips' summaries: each figure's from the strip whose figure is the
    headline (the larger), the half-width the largest (None if a strip has none)."""
    out = {}
    for name, key in _PANEL_KEYS.items():
        src = max(summaries, key=lambda sm: sm[key])
        for suffix in STATISTIC_SUFFIXES:
            v = src.get(f"{key}_{suffix}")
            out[f"{name}_{suffix}"] = None if v is None else float(v)
    widths = [sm.get("ci_half_width") for sm in summaries]
    out["panel_ci_half_width"] = None if None in widths else float(max(widths))
    return out


def _frame_record(design: Design, body, r) -> dict:
    """A record with the frame, start-up and run-up metrics of the frames' response ``r`` filled."""
    rec = {m: None for m in METRICS}
    rec.update(body_metrics(design, body, r))
    rec["startup_max_displacement_m"] = startup_max_displacement(design, body) if design.startup.enabled else None
    rec.update(runup_metrics(design))
    return rec


def _finish(rec: dict, design: Design, res) -> dict:
    """The orbit, mesh, coupling and status entries of a record whose panel run ``res`` succeeded."""
    rec.update(panel_converged=settled(res.orbit), panel_period_multiple=res.period_multiple,
               panel_orbit=res.orbit, panel_n_elements=elements_used(res), coupling=design.coupling,
               status="ok")
    return rec


def elements_used(res) -> int:
    """The element count a panel run used (``n_elements = "auto"`` resolved): of a
    :class:`~flipflow_opt.panel.result.PanelResult` or of a :class:`~flipflow_opt.deck.CoupledResult`'s strips."""
    strip = next(iter(res.panels.values())) if hasattr(res, "panels") else res
    return int(len(strip.elements))


def runup_metrics(design: Design) -> dict:
    """The coupled run-up's metrics (:data:`RUNUP_METRICS`) when ``design.startup.with_panels``, else None; a failed
    run-up fails the evaluation (raises)."""
    if not design.startup.with_panels:
        return dict.fromkeys(RUNUP_METRICS)
    s = design.startup
    out = simulate_coupled_runup(**design.parts(), ramp_rate_hz_s=s.ramp_rate_hz_s, rel_band=s.rel_band)
    if out["status"] != "ok":
        raise FloatingPointError(out["status"])
    return {k: out[k] for k in RUNUP_METRICS}


def worst_orientation(coupled) -> str:
    """The orientation whose strip has the highest filtered peak acceleration (the headline's strip)."""
    return max(coupled.panels, key=lambda o: coupled.panels[o].summary["max_acceleration_g"])


def evaluate_coupled(design: Design):
    """:func:`evaluate` of ``design.coupling = "two-way"``, with the
    :class:`~flipflow_opt.deck.CoupledResult` (None when it failed before the coupled run).

    The frame metrics come from the coupled run's fundamental (the body's rubber and ground figures with the
    frames' coupled amplitudes), the panel metrics per orientation from each strip, the headline ``panel_max_*``
    from the screen's worst case (the larger of the orientations, each figure on its own, with that strip's
    statistics), and the beam metrics from the panels' forces on the beams (``CoupledResult.info["beam_metrics"]``:
    over an orbit's record, or the window's percentiles of per-period figures). The start-up
    figure is the body's own sweep's; with ``startup.with_panels`` the coupled run-up's are added
    (:func:`runup_metrics`)."""
    try:
        res = simulate_coupled(**design.parts())
        rec = _frame_record(design, design.effective_body(), res.harmonics) if res.ok else None
    except Exception as err:  # noqa: BLE001 - any failure of the models is a failed design
        return _failed(f"{type(err).__name__}: {err}".splitlines()[0] + _where(err)), None
    if not res.ok:
        return _failed(res.status.removeprefix("failed: ")), res
    for name, key in _PANEL_KEYS.items():
        for o, p in res.panels.items():
            rec[f"panel_{o}_{name.removeprefix('panel_')}"] = float(p.summary[key])
        rec[name] = max(float(p.summary[key]) for p in res.panels.values())
    strips = [p.summary for p in res.panels.values()]
    rec.update(_statistics(strips))
    rec.update(_fatigue(strips, design))
    rec.update(_bed({o: p.summary for o, p in res.panels.items()}, design))
    rec.update(res.info["beam_metrics"])
    return _finish(rec, design, res), res


def _where(err: Exception) -> str:
    tb = traceback.extract_tb(err.__traceback__)
    return f" (in {tb[-1].name})" if tb else ""
