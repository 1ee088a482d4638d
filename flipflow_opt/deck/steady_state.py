"""The two-way coupled periodic steady state of the deck: the frames and the panels, each loading the other
(the model: :mod:`flipflow_opt.deck`).

The run starts from the one-way solution (default ``start = "one-way"``): the frames at the body's harmonic
steady response at the operating frequency (the Maxwell cells at theirs), each strip after the one-way solver's
run-in with that motion (ramp and ``run_in_cycles`` more periods), so the frames' lightly damped modes need not
ring down from rest; ``start = "rest"`` starts both from rest (for comparison). It then runs period by period to
a steady state of the whole system by the driver's rules (:mod:`flipflow_opt.panel.driver`; the budget
``max_cycles`` counts the run-in): an orbit, or a window of per-period peaks and their statistics.

A run without an orbit takes the frames' figures from its window too: ``harmonics`` is the window's
fundamental (the mean of the per-period fundamentals, which over whole periods is the fundamental of the
window), and ``info["beam_metrics"]`` the ``window_percentile`` of each per-period beam metric
(:func:`~flipflow_opt.deck.forces.beam_metrics` of every window period); an orbit's are over its recorded
periods.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from flipflow_opt._validation import ParameterError, check_int_range
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.steady import SteadyResponse, steady_response
from flipflow_opt.body.stepping import M1, M2
from flipflow_opt.deck import kernel as ck
from flipflow_opt.deck.forces import beam_forces, beam_metrics, integral, panel_power, static_preload
from flipflow_opt.deck.model import FRAME_CHANNELS, CoupledDeck, DeckState, resolved_panel
from flipflow_opt.deck.spec import Deck
from flipflow_opt.panel import kernel, orbits
from flipflow_opt.panel.driver import run_to_steady_state, strip_summary, window_info
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.result import build_result
from flipflow_opt.panel.solver import SolverSettings, period_slice, reading_settings
from flipflow_opt.panel.spec import PanelSpec

STARTS = ("one-way", "rest")


@dataclass(frozen=True)
class CoupledResult:
    """The coupled steady state (:func:`simulate_coupled`).

    ``panels``: a :class:`~flipflow_opt.panel.result.PanelResult` per orientation; ``harmonics``: the frames'
    fundamental complex amplitudes ``x1, x2, y1, y2`` [m] over the recorded periods (a
    :class:`~flipflow_opt.body.steady.SteadyResponse`); ``frames``: the recorded frame motion; ``reactions``:
    per orientation the recorded forces of one strip on its beams ``(F_x,L, F_y,L, F_x,R, F_y,R)`` [N per m of
    width, static part included]; ``beams``: the force on each beam of the deck [N]
    (:func:`~flipflow_opt.deck.forces.beam_forces`); ``energy``: the recorded periods' energy sums [J]
    (:data:`flipflow_opt.deck.kernel.ENERGY`, and per orientation the strips' ``panel_power``
    integrals per m of width, with ``panel_net_j`` their total over the deck)."""

    status: str
    orbit: str | None = None
    converged: bool = False
    period_multiple: int | None = None
    panels: dict = field(default_factory=dict)
    harmonics: SteadyResponse | None = None
    frames: pd.DataFrame | None = None
    reactions: dict = field(default_factory=dict)
    beams: list = field(default_factory=list)
    energy: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def fundamental(t, sig, freq_hz, duration):
    """Complex amplitude of the ``freq_hz`` component of ``sig`` sampled at ``t`` over ``duration`` (a whole
    number of periods): ``2/D·∫ sig·e^{−iωt} dt`` by the closed trapezoid rule (exact for a trigonometric
    polynomial sampled uniformly)."""
    return complex(2.0 / duration * integral(t, sig * np.exp(-2j * math.pi * freq_hz * t), duration))


def simulate_coupled(body: ScreenBody, exciter: Exciter, panel: PanelSpec, deck: Deck,
                     settings: SolverSettings, operating_hz: float, *,
                     coupling_factor: float = 1.0, start: str = "one-way", run_in_cycles: int = 2,
                     record_hz: float | None = None, hold_y: bool = False, load: Load | None = None) -> CoupledResult:
    """The two-way coupled periodic steady state of a machine (module docstring).

    With ``settings.n_cycles`` set, the run takes that many periods (the run-in included; at least the run-in
    and one more), records the last one and checks no periodicity (orbit ``"unchecked"``), as
    :func:`flipflow_opt.panel.simulate_panel` does: a cheap setting for tests, never for figures.

    Parameters
    ----------
    body, exciter : ScreenBody, Exciter
        The frames (with ``deck.lump_mass`` the panels' mass is added to them) and the exciter.
    panel, deck : PanelSpec, Deck
        One panel and the panels on the machine.
    settings : SolverSettings
        The panels' time integration (the IMEX formulation, no forced step).
    operating_hz : float
        The exciter's speed [Hz].
    coupling_factor : float
        Scales the strips' presence on the frames — their end forces and the mass taken off the frames (1: the
        coupled deck; 0: the frames do not see the panels, which then follow the one-way body response).
    start : {"one-way", "rest"}
        Where the run starts (module docstring).
    run_in_cycles : int
        Periods of the one-way run-in after the ramp (``start = "one-way"``).
    record_hz : float, optional
        Sampling rate of the recorded periods (default ``settings.record_hz``; a rate above the step rate
        records every step).
    hold_y : bool
        Hold the frames in y (their y motion zero, the panels' vertical forces taken by the ground): a
        verification switch (the mirror symmetry of the two orientations), not a machine.
    load : Load, optional
        The material on the panels (:mod:`flipflow_opt.panel.load`; it replaces ``panel.pressure_pa``). None:
        the panel's pressure as a follower load. A bed rides on every strip; its figures join each panel's
        summary and ``energy["bed_impact_loss_j"]`` is its landings' loss over the recorded periods [J].
    """
    t_wall = time.perf_counter()
    if start not in STARTS:
        raise ParameterError("start", start, f"one of {list(STARTS)}")
    check_int_range("run_in_cycles", run_in_cycles, 0, 1000)
    settings = reading_settings(panel, settings)
    panel = resolved_panel(body, exciter, panel, settings, operating_hz, load)
    m = CoupledDeck(body, exciter, panel, deck, settings, operating_hz, coupling_factor, hold_y, load)
    period, f = m.period, operating_hz
    r = steady_response(m.body, np.array([f]), exciter)
    if hold_y:
        r = dataclasses.replace(r, y1=0.0 * r.y1, y2=0.0 * r.y2)
    steps, k_run_in = 0, 0
    if start == "one-way":
        k_run_in = int(math.ceil(settings.ramp_cycles)) + run_in_cycles
        code, st, steps = m.run_in(r, k_run_in)
        if code != kernel.OK:
            return CoupledResult(status=f"failed: {kernel.STATUS_TEXT[code]} in the one-way run-in")
    else:
        st = m.rest_start()
    rec_hz = record_hz if record_hz is not None else settings.record_hz
    stepper = DeckStepper(m, st, rec_hz)
    # the check may pass from two coupled periods on, and not before min_cycles (the run-in included)
    first = max(k_run_in + max(settings.min_cycles - k_run_in, 2), settings.min_cycles)
    out = run_to_steady_state(stepper, settings, first_check=first, k_start=k_run_in, steps=steps)
    steps, k, window = out.steps, out.cycles, out.window
    if not out.ok:
        return CoupledResult(status=f"failed: {kernel.STATUS_TEXT[out.code]} at t = {stepper.t:.6g} s (cycle {k})",
                             info={"steps": steps, "cycles": k})
    converged, multiple, orbit = out.settled, out.multiple, out.orbit
    rec, nrec, duration = out.record.arrays, out.record.nrec, out.record.duration
    t_rec = rec["t"][:nrec]
    panels, reactions, panel_energy = {}, {}, {}
    rsettings = dataclasses.replace(settings, ramp_cycles=0.0)
    for s, o in enumerate(m.orients):
        prec, ends = m.strip_record(rec, nrec, s)
        res = build_result(m.spec, ends, rsettings, m.xs, m.ys, [z.copy() for z in prec], nrec,
                           np.sqrt(rec["peak_a"][s]), np.sqrt(rec["peak_v"][s]), t_rec[0], duration, period,
                           converged=converged, period_multiple=multiple, orbit=orbit, steps=steps, cycles=k,
                           wall_time_s=time.perf_counter() - t_wall, dt_s=m.dt,
                           n_halvings=int(st.kstate[kernel.HALVINGS]),
                           min_stable_dt_s=float(st.kstate[kernel.MIN_STABLE_DT]), static_residual=0.0,
                           static_steps=0, stable_dt_static_s=m.dtc0)
        summary = {**res.summary, **stepper.bed_figures(out.record, s)}
        panels[o] = dataclasses.replace(res, summary=strip_summary(out, o, summary, settings.ci_figures))
        reactions[o] = rec["r"][s, :nrec].copy()
        pw = panel_power(m.spec, prec[1], prec[2], prec[3], prec[4])
        panel_energy[o] = {k_: integral(t_rec, v, duration) for k_, v in pw.items()}
    fr = rec["f"][:nrec]
    frames = pd.DataFrame({"t_s": t_rec, **{f"{c}_m": fr[:, j] for j, c in enumerate(FRAME_CHANNELS)},
                           **{f"v{c}_m_s": fr[:, 4 + j] for j, c in enumerate(FRAME_CHANNELS)}})
    beams = beam_forces(deck, t_rec, reactions)
    if window is not None and window["extras"]:
        ex = window["extras"]
        amps = [np.array([np.mean([e["fundamentals"][j] for e in ex])]) for j in range(4)]
        beam_figs = {k: (float(np.percentile([e["beams"][k] for e in ex], settings.window_percentile))
                         if ex[0]["beams"][k] is not None else None) for k in ex[0]["beams"]}
    else:
        amps = [np.array([fundamental(t_rec, fr[:, j], f, duration)]) for j in range(4)]
        beam_figs = beam_metrics(beams)
    harmonics = SteadyResponse(np.array([f]), *amps)
    en = dict(zip(ck.ENERGY, (float(e) for e in m.energy)))
    en["panels"] = panel_energy
    if m.has_bed:
        en["bed_impact_loss_j"] = float(np.dot(m.cw, out.record.bed_acc[:, kernel.BED_LOSS]))
    en["panel_net_j"] = float(sum(m.cw[s] * (panel_energy[o]["dissipation_w"] - panel_energy[o]["pressure_w"]
                                             - panel_energy[o]["weight_w"]) for s, o in enumerate(m.orients)))
    twin_fac = window.get("twin_factorisations", 0) if window is not None else 0
    info = {"cycles": k, "cycles_to_settle": out.cycles_to_settle, "run_in_cycles": k_run_in,
            "coupled_cycles": k - k_run_in, "start": start, "coupling_factor": coupling_factor, "steps": steps,
            "dt_s": m.dt, "node_steps": steps * m.n1 * m.ns, "imex_factorisations": stepper.factorisations + twin_fac,
            "wall_time_s": time.perf_counter() - t_wall, "frame_masses_kg": (float(m.fprm[M1]), float(m.fprm[M2])),
            "static_end_forces_n_per_m": m.fe_static.tolist(),
            "static_preload": static_preload(m.body, deck, m.fe_static), "beam_metrics": beam_figs}
    if window is not None:
        info["window"] = window_info(window)
    return CoupledResult(status="ok", orbit=orbit, converged=converged, period_multiple=multiple, panels=panels,
                         harmonics=harmonics, frames=frames, reactions=reactions,
                         beams=beams, energy=en, info=info)


@dataclass(frozen=True)
class DeckRecord:
    """Recorded periods of the coupled deck: :meth:`CoupledDeck.record_arrays` with ``nrec`` samples from ``t0``
    over ``duration`` [s]."""

    arrays: dict
    nrec: int
    t0: float
    duration: float
    bed_acc: np.ndarray | None = None


class DeckStepper:
    """The coupled deck ``m`` in the state ``st``, for :func:`flipflow_opt.panel.driver.run_to_steady_state`,
    recording at ``rec_hz``. The settling adopts any halving of the step into ``m.dt``, which the twin shares."""

    def __init__(self, m: CoupledDeck, st: DeckState, rec_hz: float):
        self.m, self.st, self.rec_hz, self.period = m, st, rec_hz, m.period
        self.panel = m.spec
        self.reference = np.concatenate([np.tile(m.xs, m.ns), np.tile(m.ys, m.ns), np.zeros(4 + m.k_i.size)])

    @property
    def t(self) -> float:
        return self.st.t

    @property
    def factorisations(self) -> int:
        return int(self.st.kstate[kernel.FACTORISED])

    def settle_to(self, k: int):
        code, n, _ = self.m.run(self.st, k * self.period)
        if code == kernel.OK:
            self.adopt_step()
        return code, n

    def adopt_step(self) -> None:
        self.m.dt = self.period / int(round(self.period / self.st.kstate[kernel.DT_PREV]))

    def advance(self, n: int):
        code, steps, _ = self.m.run(self.st, self.st.t + n * self.period)
        return code, steps

    def record(self, n: int):
        """``n`` periods recorded, the energy sums restarted (:attr:`CoupledDeck.energy` holds the record's)."""
        duration = n * self.period
        rec = self.m.record_arrays(duration, self.rec_hz)
        self.m.energy[:] = 0.0
        self.st.bed_acc[:] = 0.0
        t0 = self.st.t
        code, steps, nrec = self.m.run(self.st, t0 + duration, rec)
        return code, steps, DeckRecord(rec, nrec, t0, duration, self.st.bed_acc.copy() if self.m.has_bed else None)

    def bed_figures(self, rec: DeckRecord, s: int) -> dict:
        """Strip ``s``'s bed figures over the record (:func:`flipflow_opt.panel.bed.bed_figures`), ``{}`` without a
        bed."""
        return {} if rec.bed_acc is None else self.m.bed_figures(rec.bed_acc[s])

    def snapshot(self):
        return self.st.snapshot(self.period)

    def save(self):
        return self.st.copy(), self.m.dt

    def restore(self, saved) -> None:
        st, self.m.dt = saved
        self.st.assign(st)

    def perturbed(self, amplitude_m: float) -> DeckStepper:
        twin = self.st.copy()
        lift = orbits.twin_perturbation(self.m.n1, amplitude_m)
        twin.y += lift
        if self.m.has_bed:  # the beds ride on their lifted nodes
            twin.bed[:, kernel.BED_Y] += lift
        return DeckStepper(self.m, twin, self.rec_hz)

    def separation(self, other: DeckStepper) -> float:
        return float(max(np.max(np.abs(self.st.x - other.st.x)), np.max(np.abs(self.st.y - other.st.y))))

    def period_peaks(self, rec: DeckRecord, part=None) -> dict:
        m, arrays, nrec, t0 = self.m, rec.arrays, rec.nrec, rec.t0
        if part is not None:
            i0, i1 = period_slice(arrays["t"][:nrec], rec.t0, self.period, part[0])
            arrays = {"t": arrays["t"][i0:i1], **{k: arrays[k][:, i0:i1] for k in ("x", "y", "vx", "vy", "ax", "ay")}}
            t0, nrec = rec.t0 + part[0] * self.period, i1 - i0
        out = {}
        for s, o in enumerate(m.orients):
            prec, ends = m.strip_record(arrays, nrec, s)
            step = (arrays["peak_a"][s], arrays["peak_v"][s]) if part is None else None
            out[o] = orbits.period_peaks(m.spec, ends, m.settings, m.xs, m.ys, prec, nrec, 0.0, t0, self.period, step,
                                         axial=part is None)
            out[o][0].update(self.bed_figures(rec, s))  # a part of an orbit: the orbit's
        return out

    def period_extras(self, rec: DeckRecord) -> dict:
        """The frames' fundamental complex amplitudes ``(x1, x2, y1, y2)`` of the period and its beam metrics."""
        m, a, nrec = self.m, rec.arrays, rec.nrec
        t, fr = a["t"][:nrec], a["f"][:nrec]
        fund = [fundamental(t, fr[:, j], 1.0 / self.period, self.period) for j in range(4)]
        reactions = {o: a["r"][s, :nrec] for s, o in enumerate(m.orients)}
        return {"fundamentals": fund, "beams": beam_metrics(beam_forces(m.deck, t, reactions))}


__all__ = ["CoupledResult", "fundamental", "simulate_coupled"]
