"""Run-up with the panels attached: the start-up sweep of the body, coupled (issue 16, item 5).

The exciter's speed rises linearly from rest to the operating frequency at ``StartupSettings.ramp_rate_hz_s``
and stays there for one second, as the body's start-up sweep (:func:`flipflow_opt.pipeline.evaluation.
startup_max_displacement`), but the frames carry the deck's strips (:class:`~flipflow_opt.pipeline.
coupled_model.CoupledDeck`: the coupled steady state's model), all starting from rest in the installed static
state. Reported: the passage amplitude (the largest ``|x1|`` while the speed passes the first resonance, the
window of the one-way figure) and, per orientation and as the worst of them, the panels' peak von Mises stress
and peak raw acceleration over the whole run-up (from the record at ``record_hz``, in chunks so that memory
stays small).

Cost: the run-up is about 4 s of machine time at the panel's step (for the paper's 13 Hz at 25 Hz in 6 s:
3.1 s of ramp and 1 s at speed, about 53 operating periods), against 37 periods for a coupled steady state —
about 1.5 × its cost, every evaluation that asks for it (``StartupSettings.with_panels``).
"""

from __future__ import annotations

import math
import time

import numpy as np

from flipflow_opt.panel import kernel
from flipflow_opt.panel.result import surface_stresses
from flipflow_opt.panel.spec import G0
from flipflow_opt.pipeline.coupled_model import CoupledDeck


def simulate_coupled_runup(design, *, coupling_factor: float = 1.0, chunk_s: float = 0.1,
                           record_hz: float | None = None) -> dict:
    """The coupled run-up of ``design`` (module docstring). Returns a dict with ``status``,
    ``startup_coupled_max_displacement_m``, ``startup_panel_max_stress_pa`` (the worse orientation),
    ``per_orientation`` (``{o: {"max_stress_pa", "max_acceleration_raw_g", "t_max_stress_s"}}``), the frames'
    record ``t_s, x1_m, freq_hz`` (every ``record_hz`` sample) and ``info`` (steps, wall time).
    ``coupling_factor`` as :func:`flipflow_opt.pipeline.coupled.simulate_coupled` (0: the frames alone, the
    body's own sweep)."""
    t_wall = time.perf_counter()
    m = CoupledDeck(design, coupling_factor)
    s = design.startup
    f_op = design.operating_hz
    ramp = f_op / s.ramp_rate_hz_s
    speed = (0.0, 2 * math.pi * f_op, ramp)
    t_total = ramp + 1.0
    rec_hz = record_hz if record_hz is not None else m.settings.record_hz
    st = m.rest_start(speed)
    n_chunk = max(1, int(round(chunk_s / m.dt)))
    per = {o: {"max_stress_pa": 0.0, "max_acceleration_raw_g": 0.0, "t_max_stress_s": None} for o in m.orients}
    t_f, x1 = [], []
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
        x1.append(rec["f"][:nrec, 0])
        for i, o in enumerate(m.orients):
            vm, _ = surface_stresses(m.spec, rec["x"][i, :nrec], rec["y"][i, :nrec])
            peak = vm.max(axis=(1, 2))
            j = int(np.argmax(peak))
            p = per[o]
            if peak[j] > p["max_stress_pa"]:
                p["max_stress_pa"], p["t_max_stress_s"] = float(peak[j]), float(t[j])
            p["max_acceleration_raw_g"] = max(p["max_acceleration_raw_g"],
                                              float(np.sqrt(rec["peak_a"][i].max()) / G0))
    t_f, x1 = np.concatenate(t_f), np.concatenate(x1)
    freq = np.where(t_f < ramp, f_op * t_f / ramp, f_op)
    f1 = m.body.undamped_modes_hz("x")[0]
    f_anti = m.body.p2_rad_s("x") / (2 * math.pi)
    start = (1.0 - s.rel_band) * f1
    near = (freq >= start) & ((freq <= f_anti) | (t_f <= ramp) & (f_anti <= start))
    passage = float(np.abs(x1[near]).max() if near.any() else np.abs(x1).max())
    return {"status": "ok", "startup_coupled_max_displacement_m": passage,
            "startup_panel_max_stress_pa": max(p["max_stress_pa"] for p in per.values()),
            "per_orientation": per, "t_s": t_f, "x1_m": x1, "freq_hz": freq,
            "info": {"steps": steps, "duration_s": t_total, "node_steps": steps * m.n1 * m.ns,
                     "wall_time_s": time.perf_counter() - t_wall}}


__all__ = ["simulate_coupled_runup"]
