"""The coupled deck's model, set up once per machine: the frames, one strip per orientation, and the compiled
loop that steps them together (:mod:`flipflow_opt.deck.kernel`), for the steady state
(:mod:`flipflow_opt.deck.steady_state`) and the run-up (:mod:`flipflow_opt.deck.runup`).

What the model takes and leaves is stated in :mod:`flipflow_opt.deck`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from flipflow_opt._validation import ParameterError, check_positive, check_range
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.stepping import M1, M2, STATE, VX1, VY1, exciter_force, frame_parameters
from flipflow_opt.deck import kernel as ck
from flipflow_opt.deck.spec import Deck
from flipflow_opt.panel import kernel, mesh
from flipflow_opt.panel.bed import bed_figures
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.motion import HarmonicEndMotion
from flipflow_opt.panel.parameters import GX, GY, NODE_MASS, kernel_parameters
from flipflow_opt.panel.solver import (
    SolverSettings,
    bed_arrays,
    bed_static_spec,
    reading_settings,
    stable_step,
    start_shape,
    static_equilibrium,
    strip_stepper,
)
from flipflow_opt.panel.spec import G0, PanelSpec

#: the frames' recorded channels (positions, then centred velocities, then accelerations)
FRAME_CHANNELS = ("x1", "x2", "y1", "y2")


def end_amplitudes(r, orientation: str, i: int = 0) -> tuple:
    """The complex amplitudes ``(left x, left y, right x, right y)`` of a strip's ends for the frames' response
    ``r`` (a :class:`~flipflow_opt.body.steady.SteadyResponse`)."""
    f = (r.x1[i], r.y1[i], r.x2[i], r.y2[i])
    return f if orientation == "fixed_to_floating" else (f[2], f[3], f[0], f[1])


def resolved_panel(body, exciter, panel: PanelSpec, settings: SolverSettings, operating_hz: float,
                   load: Load | None = None) -> PanelSpec:
    """``panel`` with ``n_elements = "auto"`` resolved (:func:`flipflow_opt.panel.mesh.resolve`) by a pilot of
    the fixed→floating strip under the body's own steady response at ``operating_hz`` (with a bed, of the panel
    carrying it as a dead weight: :func:`~flipflow_opt.panel.solver.bed_static_spec`); ``panel`` itself when it
    has a count."""
    if not mesh.is_auto(panel):
        return panel
    from flipflow_opt.body.steady import steady_response

    r = steady_response(body, np.array([operating_hz]), exciter)
    motion = HarmonicEndMotion(operating_hz, *end_amplitudes(r, "fixed_to_floating"))
    if load is None:
        return mesh.resolve(panel, motion, settings)
    panel = dataclasses.replace(panel, pressure_pa=load.follower_pressure_pa)
    pilot = mesh.resolve(bed_static_spec(panel, load.bed_mass_kg_m2), motion, settings)
    return dataclasses.replace(panel, n_elements=pilot.n_elements)


class RecordedEnds:
    """A strip's end kinematics as recorded (the ``motion`` that :func:`~flipflow_opt.panel.result.build_result`
    and :func:`~flipflow_opt.panel.orbits.period_peaks` ask for): ``evaluate(t)`` → displacements, velocities
    and accelerations of the four end channels, interpolated in the record."""

    def __init__(self, t, u, v, a):
        self.t, self.u, self.v, self.a = (np.asarray(z, float) for z in (t, u, v, a))

    def evaluate(self, t):
        t = np.asarray(t, float)
        return tuple(np.column_stack([np.interp(t, self.t, z[:, j]) for j in range(4)])
                     for z in (self.u, self.v, self.a))


@dataclasses.dataclass
class DeckState:
    """The coupled system's state: per strip (first axis) node positions and half-step velocities, the frames'
    (:data:`flipflow_opt.body.stepping.STATE`), the Maxwell cells', the kernel's state vector, the strips'
    factor buffers, and per strip its bed's state and accumulators (:data:`flipflow_opt.panel.kernel.BED_ROWS`,
    :data:`~flipflow_opt.panel.kernel.BED_ACC_SIZE`; one unused column without a bed)."""

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    fs: np.ndarray
    q: np.ndarray
    kstate: np.ndarray
    bufs: dict
    bed: np.ndarray
    bed_acc: np.ndarray

    @property
    def t(self) -> float:
        return float(self.kstate[kernel.TIME])

    def copy(self) -> DeckState:
        return DeckState(self.x.copy(), self.y.copy(), self.vx.copy(), self.vy.copy(), self.fs.copy(), self.q.copy(),
                         self.kstate.copy(), {k: v.copy() for k, v in self.bufs.items()}, self.bed.copy(),
                         self.bed_acc.copy())

    def assign(self, other: DeckState) -> None:
        """Take ``other``'s values into this state's arrays (in place)."""
        for name in ("x", "y", "vx", "vy", "fs", "q", "kstate", "bed", "bed_acc"):
            getattr(self, name)[...] = getattr(other, name)
        for k, v in other.bufs.items():
            self.bufs[k][...] = v

    def snapshot(self, period: float) -> np.ndarray:
        """Positions (strips, frames, cells), then velocities × ``period``: the periodicity check's vector; with
        beds, their heights above their nodes and their velocities × ``period`` after them."""
        snap = [self.x.ravel(), self.y.ravel(), self.fs[:4], self.q, self.vx.ravel() * period,
                self.vy.ravel() * period, self.fs[VX1:] * period]
        if self.bed.shape[2] == self.x.shape[1]:
            b = self.bed[:, :, 1:-1]
            snap += [(b[:, kernel.BED_Y] - self.y[:, 1:-1]).ravel(), b[:, kernel.BED_VX].ravel() * period,
                     b[:, kernel.BED_VY].ravel() * period]
        return np.concatenate(snap)


#: the parts of a machine the coupled deck is built from (the keyword arguments of :class:`CoupledDeck`,
#: :func:`flipflow_opt.deck.simulate_coupled` and :func:`flipflow_opt.deck.simulate_coupled_runup`)
PARTS = {"body": ScreenBody, "exciter": Exciter, "panel": PanelSpec, "deck": Deck, "settings": SolverSettings,
         "load": Load}


def check_parts(**parts) -> None:
    """A ParameterError naming the first of ``parts`` (:data:`PARTS`) that is not of its type (``load`` may be
    None)."""
    for name, value in parts.items():
        if not isinstance(value, PARTS[name]) and not (name == "load" and value is None):
            raise ParameterError(name, value, f"a {PARTS[name].__name__}")


class CoupledDeck:
    """The frames (``body``, with ``deck.lump_mass`` the panels' mass added: :meth:`Deck.lumped_body`) and the
    deck's strips (``panel``, ``deck``), driven by ``exciter`` at ``operating_hz`` [Hz] and integrated with
    ``settings``, ready to step (``coupling_factor``, ``hold_y``: see :func:`flipflow_opt.deck.simulate_coupled`).

    Attributes: ``spec``, ``settings``, ``orients``, ``xs, ys`` (the strip's static shape), ``dt`` (the step:
    the operating period over a whole number of steps within the static state's stable limit), ``fprm, k_i,
    tau_i`` (the frames, their masses less the strips'), ``fe_static`` (one strip's static end forces, N per m of
    width), ``cw`` (width × count × coupling factor per strip) and the energy sums ``energy``."""

    def __init__(self, body: ScreenBody, exciter: Exciter, panel: PanelSpec, deck: Deck, settings: SolverSettings,
                 operating_hz: float, coupling_factor: float = 1.0, hold_y: bool = False, load: Load | None = None):
        check_parts(body=body, exciter=exciter, panel=panel, deck=deck, settings=settings, load=load)
        settings = reading_settings(panel, settings)
        if load is not None:
            panel = dataclasses.replace(panel, pressure_pa=load.follower_pressure_pa)
        self.load = load
        self.bed_kg_m2 = load.bed_mass_kg_m2 if load is not None else 0.0
        material = panel.pressure_pa / G0 if load is None else load.material_kg_m2
        check_positive("operating_hz", operating_hz)
        check_range("coupling_factor", coupling_factor, 0.0, 1.0)
        if settings.formulation != "imex":
            raise ParameterError("solver.formulation", settings.formulation, "'imex' for the coupled deck")
        if settings.dt_s is not None:
            raise ParameterError("solver.dt_s", settings.dt_s, "unset for the coupled deck (it sets its own step)")
        self.settings, self.spec, self.deck, self.exciter = settings, panel, deck, exciter
        self.operating_hz = operating_hz
        self.coupling_factor, self.hold_y = coupling_factor, bool(hold_y)
        self.body = deck.lumped_body(body, panel, material)
        self.period = 1.0 / operating_hz
        self.omega = 2 * math.pi * operating_hz
        self.orients = deck.distinct_orientations()
        ns = self.ns = len(self.orients)
        lag = settings.imex_lag_tol if settings.safety <= 0.9 else 0.0
        self.prm = kernel_parameters(self.spec, "imex", lag)
        self.xs, self.ys, _, _ = static_equilibrium(bed_static_spec(self.spec, self.bed_kg_m2), settings)
        n1 = self.n1 = self.xs.size
        self.dtc0 = stable_step(self.spec, self.xs, self.ys, formulation="imex")
        self.dt = self.period / int(math.ceil(self.period / (0.8 * settings.safety * self.dtc0)))
        geo = np.zeros((kernel.GEO_ROWS, n1))
        fxs, fys, zero = np.empty(n1), np.empty(n1), np.zeros(n1)
        kernel.imex_forces(self.xs, self.ys, zero, zero, fxs, fys, self.prm, geo)
        self.fe_static = np.zeros(4)
        ck.end_forces_explicit(self.xs, zero, zero, fxs, fys, self.prm, self.fe_static)
        self.fprm, self.k_i, self.tau_i = frame_parameters(self.body, exciter)
        self.cw = np.array([coupling_factor * self.deck.width_m * self.deck.count(o) for o in self.orients])
        self.emap = np.array([ck.END_MAP[o] for o in self.orients], dtype=np.int64)
        strip_mass = self.prm[NODE_MASS] * n1  # per m of width: the kernel's node masses
        frame_mass = (M1, M2)  # of the frame whose x an end map entry names (X1 = 0, X2 = 1)
        for s in range(ns):
            for a in (0, 2):  # each frame a strip touches carried half of it
                self.fprm[frame_mass[self.emap[s, a]]] -= 0.5 * self.cw[s] * strip_mass
        if self.fprm[M1] <= 0.0 or self.fprm[M2] <= 0.0:
            raise ParameterError("deck", self.deck, "strips heavier than the frames (frame masses less the strips: "
                                 f"{self.fprm[M1]:.3g}, {self.fprm[M2]:.3g} kg)")
        self.offs = np.array([[0.0, 0.0, self.spec.span_m, 0.0]] * ns)
        self.fest = np.tile(self.fe_static, (ns, 1))
        self.div_limit = settings.divergence_span_factor * self.spec.span_m
        self.energy = np.zeros(len(ck.ENERGY))
        restitution = load.restitution if load is not None else 0.0
        self.bed_prm = bed_arrays(self.ys, self.bed_kg_m2, restitution, self.prm)[1]
        d1, d2, d3 = np.zeros(1), np.zeros((1, 1)), np.zeros((ns, 1, 1))
        self._no_rec = (False, 1.0, d1, d2, d2, d3, d3, d3, d3, d3, d3, d3, np.zeros((ns, 1)), np.zeros((ns, 1)))

    def state(self, t0: float = 0.0, dt_prev: float | None = None) -> DeckState:
        """Everything at rest at ``t0``: the strips in their static shape (lifted by the settings'
        ``start_perturbation_m``: :func:`~flipflow_opt.panel.solver.start_shape`), the frames and cells at zero."""
        x, y = np.tile(self.xs, (self.ns, 1)), np.tile(start_shape(self.ys, self.settings), (self.ns, 1))
        if self.has_bed:
            bed = np.stack([kernel.bed_state(y[s], self.bed_prm[kernel.BED_MASS], self.prm[GX], self.prm[GY])
                            for s in range(self.ns)])
        else:
            bed = np.zeros((self.ns, kernel.BED_ROWS, 1))
        return DeckState(x, y, np.zeros_like(x), np.zeros_like(x), np.zeros(len(STATE)), np.zeros(self.k_i.size),
                         kernel.run_state(t0, self.dt if dt_prev is None else dt_prev),
                         ck.strip_buffers(self.ns, self.n1), bed, np.zeros((self.ns, kernel.BED_ACC_SIZE)))

    @property
    def has_bed(self) -> bool:
        """Whether the strips carry a bed (:mod:`flipflow_opt.panel.load`)."""
        return self.bed_kg_m2 > 0.0

    def bed_figures(self, acc) -> dict:
        """A strip's bed figures from its accumulators ``acc`` (:func:`flipflow_opt.panel.bed.bed_figures`)."""
        return bed_figures(acc, self.bed_prm[kernel.BED_MASS], self.spec.n_elements, self.spec.span_m)

    def run(self, st: DeckState, t_end: float, rec=None, speed=None):
        """Advance ``st`` to ``t_end`` (``rec``: the record arrays of :meth:`record_arrays`; ``speed``: the exciter's
        ``(w0, w1, ramp)``, default the operating speed). Returns ``(status, steps, n_recorded)``."""
        w0, w1, ramp = speed if speed is not None else (self.omega, self.omega, 0.0)
        r = self._no_rec if rec is None else (True, rec["dt"], rec["t"], rec["f"], rec["q"], rec["x"], rec["y"],
                                               rec["vx"], rec["vy"], rec["ax"], rec["ay"], rec["r"], rec["peak_a"],
                                               rec["peak_v"])
        b = st.bufs
        return ck.run_coupled(st.fs, st.q, self.fprm, self.k_i, self.tau_i, w0, w1, ramp, st.x, st.y, st.vx, st.vy,
                              self.prm, self.emap, self.cw, self.fest, self.offs, st.kstate, t_end, self.dt,
                              self.settings.safety, self.xs, self.ys, self.div_limit, self.hold_y, b["blk"], b["qx"],
                              b["qy"], b["geo"], b["ref"], b["endc"], b["colx"], b["coly"], b["gx"], b["gy"],
                              b["smat"], self.energy, st.bed, self.bed_prm, st.bed_acc, b["cwk"], *r)

    def record_arrays(self, duration: float, rec_hz: float) -> dict:
        """Record arrays for ``duration`` [s] sampled at ``rec_hz`` (or every step, if coarser)."""
        rec_dt = self.period / math.ceil(self.period / max(1.0 / rec_hz, self.dt))
        cap = int(math.ceil(duration / rec_dt)) + 8
        ns, n1 = self.ns, self.n1
        return {"dt": rec_dt, "t": np.zeros(cap), "f": np.zeros((cap, 12)), "q": np.zeros((cap, max(self.k_i.size, 1))),
                **{k: np.zeros((ns, cap, n1)) for k in ("x", "y", "vx", "vy", "ax", "ay")},
                "r": np.zeros((ns, cap, 4)), "peak_a": np.zeros((ns, n1)), "peak_v": np.zeros((ns, n1))}

    def strip_record(self, rec: dict, nrec: int, s: int):
        """Strip ``s``'s record as the panel solver's ``(t, x, y, vx, vy, ax, ay)`` list and its
        :class:`RecordedEnds`."""
        t = rec["t"][:nrec]
        p = [t] + [rec[k][s, :nrec] for k in ("x", "y", "vx", "vy", "ax", "ay")]
        span = self.spec.span_m
        ends = RecordedEnds(t, *(np.column_stack([a[:, 0], b[:, 0], a[:, -1] - off, b[:, -1]])
                                 for a, b, off in ((p[1], p[2], span), (p[3], p[4], 0.0), (p[5], p[6], 0.0))))
        return p, ends

    def run_in(self, r, n_periods: int):
        """The one-way solver's run-in of every strip driven by the frames' harmonic response ``r``: the end motion
        ramped over ``ramp_cycles``, ``n_periods`` periods from the static shape. Returns ``(status, state at
        n_periods·T, steps)``; the frames and cells are put at their harmonic state there."""
        st = self.state(0.0)
        period = self.period
        dts, steps = [], 0
        for s, o in enumerate(self.orients):
            motion = HarmonicEndMotion(self.operating_hz, *end_amplitudes(r, o))
            bed = (st.bed[s], self.bed_prm, st.bed_acc[s]) if self.has_bed else None
            strip = strip_stepper(self.spec, motion, self.settings, self.prm, self.xs, self.ys, period, self.dt,
                                  st.x[s], st.y[s], st.vx[s], st.vy[s], bed)
            for k in range(1, n_periods + 1):
                code, n = strip.settle_to(k)
                steps += n
                if code != kernel.OK:
                    return code, None, steps
            dts.append(strip.dt)
        t0 = n_periods * period
        dt = min(dts)
        amp = np.array([r.x1[0], r.x2[0], r.y1[0], r.y2[0]])
        w = self.omega
        st.fs[:4] = np.real(amp * np.exp(1j * w * t0))
        st.fs[VX1:] = np.real(1j * w * amp * np.exp(1j * w * (t0 - 0.5 * dt)))
        st.q[:] = np.real((amp[0] - amp[1]) / (1.0 + 1j * w * self.tau_i) * np.exp(1j * w * t0))
        st.kstate[:] = kernel.run_state(t0, dt)
        self.dt = dt
        return kernel.OK, st, steps

    def rest_start(self, speed=None) -> DeckState:
        """Everything at rest at t = 0, the frames' half-step velocities the central difference's start
        ``v(−h/2) = −h/2·a(0)`` under the exciter at ``speed`` (default the operating speed)."""
        st = self.state(0.0)
        w0, w1, ramp = speed if speed is not None else (self.omega, self.omega, 0.0)
        f0 = np.zeros(4)
        exciter_force(self.fprm, 0.0, w0, w1, ramp, f0)
        st.fs[VX1] = -0.5 * self.dt * f0[0] / self.fprm[M1]
        st.fs[VY1] = 0.0 if self.hold_y else -0.5 * self.dt * f0[1] / self.fprm[M1]
        return st
