"""Run-up with the panels attached: the start-up sweep of the body, coupled.

The exciter's speed rises linearly from rest to the operating frequency at ``ramp_rate_hz_s`` and stays there
for one second, as the body's start-up sweep (:func:`flipflow_opt.pipeline.evaluation.startup_max_displacement`),
but the frames carry the deck's strips (:class:`~flipflow_opt.deck.model.CoupledDeck`: the coupled steady
state's model), all starting from rest in the installed static state. Reported: the passage amplitude (the
largest ``|x1|`` while the speed passes the first resonance, the window of the one-way figure) and, per
orientation and as the worst of them, the panels' peak von Mises stress and peak raw acceleration over the whole
run-up (from the record at ``record_hz``, in chunks so that memory stays small).

Cost: the run-up is about 4 s of machine time at the panel's step (for the paper's 13 Hz at 25 Hz in 6 s:
3.1 s of ramp and 1 s at speed, about 53 operating periods), against 37 periods for a coupled steady state —
about 1.5 × its cost, every evaluation that asks for it (``StartupSettings.with_panels``).
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from flipflow_opt._validation import ParameterError, check_positive
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.profiles import LinearRamp
from flipflow_opt.deck.model import CoupledDeck, resolved_panel
from flipflow_opt.deck.spec import Deck
from flipflow_opt.panel import kernel
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.result import surface_stresses
from flipflow_opt.panel.solver import SolverSettings, reading_settings
from flipflow_opt.panel.spec import G0, PanelSpec

#: the start-up's default rate [Hz/s]: the paper's 0–25 Hz in 6 s
RAMP_RATE_HZ_S = 25.0 / 6.0


def simulate_coupled_runup(body: ScreenBody, exciter: Exciter, panel: PanelSpec, deck: Deck,
                           settings: SolverSettings, operating_hz: float, *,
                           ramp_rate_hz_s: float = RAMP_RATE_HZ_S, rel_band: float = 0.25,
                           coupling_factor: float = 1.0, profile=None, duration_s: float | None = None,
                           chunk_s: float = 0.1, record_hz: float | None = None, sample_hz: float = 1000.0,
                           load: Load | None = None) -> dict:
    """The coupled run-up of a machine (its parts as :func:`flipflow_opt.deck.simulate_coupled`'s; module
    docstring): from rest to ``operating_hz`` at ``ramp_rate_hz_s`` [Hz/s], the passage window ``±rel_band``
    around the first undamped mode. Returns a dict with ``status``,
    ``startup_coupled_max_displacement_m``, ``startup_panel_max_stress_pa`` (the worse orientation),
    ``per_orientation`` (``{o: {"max_stress_pa", "max_acceleration_raw_g", "t_max_stress_s"}}``), the frames'
    record ``t_s, x1_m, freq_hz`` (every ``record_hz`` sample) and ``info`` (steps, wall time).
    ``coupling_factor`` as :func:`flipflow_opt.deck.simulate_coupled` (0: the frames alone, the body's own
    sweep). ``profile``: another :class:`~flipflow_opt.body.profiles.LinearRamp` of the speed (from
    rest; e.g. Table 3's 0–25 Hz in 6 s), run for ``duration_s`` (default its ramp + 1 s). ``sweep``: the frames'
    record every ``1/sample_hz`` in the columns of :func:`flipflow_opt.body.sweep.simulate_sweep` (``t_s,
    freq_hz, x1_m …, vx1_m_s …, ax1_m_s2 …, ax1_g …``), for :func:`flipflow_opt.body.analyse_sweep`.
    ``load``: the material on the panels, as :func:`flipflow_opt.deck.simulate_coupled`'s (a bed rides on every
    strip from rest: ``per_orientation`` then has its figures over the run-up, :mod:`flipflow_opt.panel.bed`)."""
    t_wall = time.perf_counter()
    check_positive("ramp_rate_hz_s", ramp_rate_hz_s)
    check_positive("rel_band", rel_band)
    settings = reading_settings(panel, settings)
    panel = resolved_panel(body, exciter, panel, settings, operating_hz, load)
    m = CoupledDeck(body, exciter, panel, deck, settings, operating_hz, coupling_factor, load=load)
    if profile is None:
        profile = LinearRamp(0.0, operating_hz, operating_hz / ramp_rate_hz_s)
    if getattr(profile, "kind", None) != "linear_ramp" or profile.f_start_hz != 0.0:
        raise ParameterError("profile", profile, "a LinearRamp from rest (f_start_hz = 0)")
    f_op, ramp = profile.f_end_hz, profile.ramp_s
    speed = profile.params
    t_total = duration_s if duration_s is not None else ramp + 1.0
    check_positive("duration_s", t_total)
    rec_hz = record_hz if record_hz is not None else m.settings.record_hz
    st = m.rest_start(speed)
    n_chunk = max(1, int(round(chunk_s / m.dt)))
    per = {o: {"max_stress_pa": 0.0, "max_acceleration_raw_g": 0.0, "t_max_stress_s": None} for o in m.orients}
    t_f, frames = [], []
    steps = 0
    n_total = int(math.ceil(t_total / m.dt))
    done = 0
    while done < n_total:
        n = min(n_chunk, n_total - done)
        t_end = (done + n) * m.dt
        rec = m.record_arrays(n * m.dt, rec_hz)
        code, ns, nrec = m.run(st, t_end, rec, speed)
        steps += ns
        if code != kernel.OK:
            return {"status": f"failed: {kernel.STATUS_TEXT[code]} at t = {st.t:.6g} s of the run-up",
                    "info": {"steps": steps}}
        done += n
        t = rec["t"][:nrec]
        t_f.append(t)
        frames.append(rec["f"][:nrec].copy())
        for i, o in enumerate(m.orients):
            vm, _ = surface_stresses(m.spec, rec["x"][i, :nrec], rec["y"][i, :nrec])
            peak = vm.max(axis=(1, 2))
            j = int(np.argmax(peak))
            p = per[o]
            if peak[j] > p["max_stress_pa"]:
                p["max_stress_pa"], p["t_max_stress_s"] = float(peak[j]), float(t[j])
            p["max_acceleration_raw_g"] = max(p["max_acceleration_raw_g"],
                                              float(np.sqrt(rec["peak_a"][i].max()) / G0))
    if m.has_bed:
        for s, o in enumerate(m.orients):
            per[o].update(m.bed_figures(st.bed_acc[s]))
    t_f, frames = np.concatenate(t_f), np.concatenate(frames)
    x1 = frames[:, 0]
    freq = np.where(t_f < ramp, f_op * t_f / ramp, f_op)
    f1 = m.body.undamped_modes_hz("x")[0]
    f_anti = m.body.p2_rad_s("x") / (2 * math.pi)
    start = (1.0 - rel_band) * f1
    near = (freq >= start) & ((freq <= f_anti) | (t_f <= ramp) & (f_anti <= start))
    passage = float(np.abs(x1[near]).max() if near.any() else np.abs(x1).max())
    return {"status": "ok", "startup_coupled_max_displacement_m": passage,
            "startup_panel_max_stress_pa": max(p["max_stress_pa"] for p in per.values()),
            "per_orientation": per, "t_s": t_f, "x1_m": x1, "freq_hz": freq,
            "sweep": _sweep_frame(t_f, freq, frames, sample_hz),
            "info": {"steps": steps, "duration_s": t_total, "node_steps": steps * m.n1 * m.ns,
                     "wall_time_s": time.perf_counter() - t_wall}}


def _sweep_frame(t, freq, frames, sample_hz):
    """The frames' record resampled at ``sample_hz`` in the columns of the body's sweep DataFrame."""
    tu = np.arange(0.0, t[-1] + 0.5 / sample_hz, 1.0 / sample_hz)
    cols = {"t_s": tu, "freq_hz": np.interp(tu, t, freq)}
    for j, c in enumerate(("x1", "x2", "y1", "y2")):  # the record's frame channels: x1, x2, y1, y2
        cols[f"{c}_m"] = np.interp(tu, t, frames[:, j])
        cols[f"v{c}_m_s"] = np.interp(tu, t, frames[:, 4 + j])
        cols[f"a{c}_m_s2"] = np.interp(tu, t, frames[:, 8 + j])
    df = pd.DataFrame(cols)
    for c in ("ax1", "ax2", "ay1", "ay2"):
        df[f"{c}_g"] = df[f"{c}_m_s2"] / G0
    df.attrs.update({"sample_hz": sample_hz, "coupled": True})
    return df


__all__ = ["simulate_coupled_runup"]
