"""The panel strip's solver: the one-way strip driven by prescribed end motions, run to steady state.

Sequence: static loaded equilibrium (ends at rest), run-in from it with the end motion ramped in over
``ramp_cycles`` (``½(1 − cos πt/T_r)``), then periods of the excitation under the steady-state driver
(:mod:`flipflow_opt.panel.driver`): an orbit of k = 1 … ``max_period`` periods (``orbit = "period-k"``, its k
periods recorded for the outputs), or a recorded window of per-period peaks whose statistics are the figures
(``"chaotic"``, ``"quasi-periodic"`` or ``"unsettled"``, the ``window_percentile`` of the per-period peaks with
a bootstrap interval, within the budget ``max_cycles``). The time step is the IMEX one of
:mod:`flipflow_opt.panel.implicit` (the default: viscosity and bending linearly implicit, the step ∝ h) or the
explicit central difference's.
Static equilibrium: Newton's method on the banded force balance (:mod:`flipflow_opt.panel.static`).
The step is ``T/n`` and is halved whenever it exceeds ``safety`` × the stable limit of the current state
(re-estimated every step), so it is never above the limit and the period boundaries stay exact.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from flipflow_opt._validation import ParameterError, check_int_range, check_positive, check_range
from flipflow_opt.panel import kernel, mesh, orbits
from flipflow_opt.panel.bed import bed_figures
from flipflow_opt.panel.driver import run_to_steady_state, strip_summary, window_info
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.motion import HarmonicEndMotion, SampledEndMotion
from flipflow_opt.panel.parameters import GX, GY, L0, NODE_MASS, formulation_code, kernel_parameters
from flipflow_opt.panel.result import PanelResult, build_result, failed_result
from flipflow_opt.panel.spec import PanelSpec
from flipflow_opt.panel.static import newton_static

#: the figures a window's stopping and unsettled rules apply to by default (:class:`SolverSettings`)
CI_FIGURES = ("max_acceleration_g", "max_velocity_m_s", "max_stress_pa", "stress_range_pa")


@dataclass(frozen=True)
class SolverSettings:
    """Settings of :func:`simulate_panel`.

    Parameters
    ----------
    formulation : {"explicit", "imex"}
        Time integration: ``"imex"`` (the default), the central difference with the viscosity and the
        bending stiffness linearly implicit (:mod:`flipflow_opt.panel.implicit`: a banded solve per step;
        the step follows the membrane's wave speed, ∝ h); ``"explicit"``, the central difference of the
        whole force (the verification reference and benchmark baseline: its stable step falls as h² with
        Kelvin–Voigt damping and bending).
    imex_lag_tol : float
        The IMEX matrix's factor is kept from step to step until an element has turned by more than this
        [rad] or changed its length by more than this (relative) since it was factored (1e-2; 0: every
        step; the stability bound of :func:`~flipflow_opt.panel.implicit.lag_tolerance` caps it). A forced
        ``dt_s`` or a ``safety`` above 0.9 refactors on every step. See :mod:`flipflow_opt.panel.implicit`.
    dt_s : float, optional
        Forced time step [s]; rounded so that a period holds a whole number of steps. A step above the
        stable limit is an error unless ``allow_unstable`` (for tests).
    allow_unstable : bool
        Accept a forced step above the stable limit.
    safety : float
        Fraction of the stable limit the automatic step may reach (0.9).
    ramp_cycles : float
        Run-in ramp length in excitation periods (3).
    min_cycles : int
        Periods before steady-state checks may succeed (6).
    max_cycles : int
        The budget (800): the most periods a run simulates, the run-in, the window, the twin's periods and the
        two periods recorded at the end of a window included (:mod:`flipflow_opt.panel.driver`). An orbit
        confirmed within it is exact; a run that finds none ends with a window's statistics.
    steady_tol : float
        Relative tolerance of the periodicity check on positions and velocities (1e-4).
    confirm : int
        Consecutive period boundaries that must pass the check (2).
    max_period : int
        Longest orbit looked for, in excitation periods (8): snapping panels settle on period-2, 4 and 8
        orbits; the smallest period that passes the check is the orbit's.
    window_percentile : float
        The headline of a window: this percentile (95th) of the per-period peaks
        (:mod:`flipflow_opt.panel.statistics`).
    ci_half_width, unsettled_half_width : float
        A window ends once the 95 % interval of every figure of ``ci_figures`` has a relative half-width within
        ``ci_half_width`` (0.02); a run whose half-width is above ``unsettled_half_width`` (0.05) at the budget's
        end is ``"unsettled"``.
    ci_figures : tuple of str
        The figures those rules apply to (:data:`CI_FIGURES`: the filtered acceleration the studies rank by,
        the velocity and the two stress figures their limits are on); every figure gets its interval.
    bootstrap_seed : int
        Seed of the moving-block bootstrap's resampling (0).
    twin_periods, twin_perturbation_m, twin_growth : int, float, float
        The perturbed twin runs beside the window, from the first stationary check, for up to ``twin_periods``
        (40) periods, lifted by ``twin_perturbation_m`` (1e-7 m); a separation reaching ``twin_growth`` (1e3)
        × the lift makes a stationary motion ``"chaotic"`` (the twin stops there), else ``"quasi-periodic"``.
    start_perturbation_m : float
        Lift of the initial state's interior nodes, ``start_perturbation_m · sin(π s/L)`` [m] above the static
        shape (0, the default: the static shape itself), so that a design can be started from two states.
    n_cycles : int, optional
        Run exactly this many periods (no steady-state detection; the last one is recorded).
    filter_hz, filter_order : float, int
        Zero-phase Butterworth low-pass of the accelerations before their peaks are taken (400 Hz, 4th
        order: the rig sampled at 1 kHz).
    record_hz : float
        Sampling rate of the recorded cycles [Hz] (20 kHz, ≥ 10× the filter cut-off); the raw peaks of
        acceleration and velocity are taken over every step regardless.
    static_tol : float
        Residual force of the static solution relative to the load on one element (1e-9).
    divergence_span_factor : float
        A displacement from the static shape beyond this × span counts as diverged (5).
    """

    formulation: str = "imex"
    imex_lag_tol: float = 1e-2
    dt_s: float | None = None
    allow_unstable: bool = False
    safety: float = 0.9
    ramp_cycles: float = 3.0
    min_cycles: int = 6
    max_cycles: int = 800
    steady_tol: float = 1e-4
    confirm: int = 2
    max_period: int = 8
    window_percentile: float = 95.0
    ci_half_width: float = 0.02
    unsettled_half_width: float = 0.05
    ci_figures: tuple = CI_FIGURES
    bootstrap_seed: int = 0
    twin_periods: int = 40
    twin_perturbation_m: float = 1e-7
    twin_growth: float = 1e3
    start_perturbation_m: float = 0.0
    n_cycles: int | None = None
    filter_hz: float = 400.0
    filter_order: int = 4
    record_hz: float = 20_000.0
    static_tol: float = 1e-9
    static_max_steps: int = 5_000_000
    divergence_span_factor: float = 5.0

    def __post_init__(self):
        formulation_code(self.formulation)
        check_range("imex_lag_tol", self.imex_lag_tol, 0.0, 0.1)
        if self.dt_s is not None:
            check_positive("dt_s", self.dt_s)
        check_range("safety", self.safety, 0.0, 1.0, low_open=True)
        check_range("ramp_cycles", self.ramp_cycles, 0.0, 1000.0)
        check_int_range("min_cycles", self.min_cycles, 1, 100_000)
        check_int_range("max_cycles", self.max_cycles, 3, 100_000)
        check_positive("steady_tol", self.steady_tol)
        check_int_range("confirm", self.confirm, 1, 100)
        check_int_range("max_period", self.max_period, 1, 64)
        check_range("window_percentile", self.window_percentile, 50.0, 100.0)
        check_range("ci_half_width", self.ci_half_width, 0.0, 1.0, low_open=True)
        check_range("unsettled_half_width", self.unsettled_half_width, self.ci_half_width, 1e6)
        check_int_range("bootstrap_seed", self.bootstrap_seed, 0, 2**32 - 1)
        if isinstance(self.ci_figures, str) or not self.ci_figures \
                or not set(self.ci_figures) <= set(orbits.STAT_KEYS):
            raise ParameterError("ci_figures", self.ci_figures, f"a non-empty list of {list(orbits.STAT_KEYS)}")
        object.__setattr__(self, "ci_figures", tuple(self.ci_figures))
        check_int_range("twin_periods", self.twin_periods, 1, 10_000)
        check_positive("twin_perturbation_m", self.twin_perturbation_m)
        check_range("twin_growth", self.twin_growth, 1.0, 1e12, low_open=True)
        check_range("start_perturbation_m", self.start_perturbation_m, 0.0, 1.0)
        if self.n_cycles is not None:
            check_int_range("n_cycles", self.n_cycles, 1, 100_000)
        check_positive("filter_hz", self.filter_hz)
        check_int_range("filter_order", self.filter_order, 1, 12)
        check_positive("record_hz", self.record_hz)
        if self.record_hz < 4 * self.filter_hz:
            raise ParameterError("record_hz", self.record_hz, f">= 4 × filter_hz = {4 * self.filter_hz}")
        check_positive("static_tol", self.static_tol)
        check_positive("divergence_span_factor", self.divergence_span_factor)
        need = max(self.min_cycles, math.floor(self.ramp_cycles) + 2) + self.confirm + 2
        if self.n_cycles is None and self.max_cycles < need:
            raise ParameterError("max_cycles", self.max_cycles,
                                 f">= {need} (min_cycles, ramp, confirm and two recorded periods), else no run can "
                                 "settle")


def initial_guess(spec: PanelSpec) -> tuple[np.ndarray, np.ndarray]:
    """Node positions on a parabolic sag whose polygon has the reference length (slack), equally spaced
    along its arc, so every element starts unstretched; straight (a slight sag) for no slack.

    Nodes equally spaced in x would stretch the steep end elements by several per cent against the flat
    middle ones on a deep sag, and Newton would start from nodal forces of hundreds of N/m."""
    n = spec.n_elements
    xi = np.linspace(0.0, 1.0, n + 1)
    if spec.slack_m <= 0:
        return spec.span_m * xi, -4e-3 * spec.span_m * xi * (1.0 - xi)
    from scipy.optimize import brentq

    fine = np.linspace(0.0, 1.0, 40 * n + 1)

    def shape(f):
        xs, ys = spec.span_m * fine, -4.0 * f * fine * (1.0 - fine)
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(xs), np.diff(ys)))])
        return xs, ys, arc

    def excess(f):
        return shape(f)[2][-1] - spec.reference_length_m

    f0 = math.sqrt(3.0 * spec.span_m * spec.slack_m / 8.0)  # the shallow-sag estimate
    hi = f0
    while excess(hi) < 0:
        hi *= 2.0
    xs, ys, arc = shape(brentq(excess, 0.0, hi, xtol=1e-12 * spec.span_m))
    target = np.linspace(0.0, arc[-1], n + 1)
    return np.interp(target, arc, xs), np.interp(target, arc, ys)


#: meshes finer than this start Newton from the static shape of a mesh of COARSE_STATIC_ELEMENTS, interpolated
FINE_STATIC_ELEMENTS = 120
COARSE_STATIC_ELEMENTS = 60


def _coarse_start(spec: PanelSpec, settings) -> tuple[np.ndarray, np.ndarray]:
    """Initial guess of a fine mesh: the static shape of a coarse mesh, interpolated (cubic spline) along the
    reference arc length (the nodes are equally spaced in it on both meshes)."""
    from scipy.interpolate import CubicSpline

    xc, yc, _, _ = static_equilibrium(dataclasses.replace(spec, n_elements=COARSE_STATIC_ELEMENTS), settings)
    sc = np.linspace(0.0, 1.0, xc.size)
    sf = np.linspace(0.0, 1.0, spec.n_elements + 1)
    x, y = CubicSpline(sc, xc)(sf), CubicSpline(sc, yc)(sf)
    x[0], y[0], x[-1], y[-1] = xc[0], yc[0], xc[-1], yc[-1]
    return x, y


def static_roundoff_floor(spec: PanelSpec) -> float:
    """The residual force [N per m of width] below which rounding forbids Newton to go: positions carry a
    relative error ε, so an element's stretch is off by ``ε·span/l0`` and its turning angle by about as much,
    giving nodal forces off by ``ε·span·(E0·t/l0 + D/l0³)`` (the bending term grows as n³). Four times that
    is the static tolerance of fine meshes, where it exceeds ``static_tol`` × the element load (about 200
    elements and more with the default panel; at 480 the residual stalls near 9e-9 of the element load)."""
    l0 = spec.reference_length_m / spec.n_elements
    e0t = spec.material.initial_modulus * spec.thickness_m
    return 4.0 * np.finfo(float).eps * spec.span_m * (e0t / l0 + spec.bending_stiffness / l0**3)


def static_equilibrium(spec: PanelSpec, settings: SolverSettings = SolverSettings()):
    """Static loaded equilibrium ``(x, y, residual, steps)`` with both ends at rest.

    Newton's method (:func:`~flipflow_opt.panel.static.newton_static`) from a parabolic sag of the right
    length, or, for meshes over :data:`FINE_STATIC_ELEMENTS` elements, from the interpolated static shape
    of a coarse mesh (mesh sequencing: the parabola is too far from the clamps' boundary layers of a fine
    mesh for Newton, and dynamic relaxation then needs minutes); dynamic relaxation is the fallback.
    Raises FloatingPointError naming a non-finite state or the residual left."""
    prm = kernel_parameters(spec)
    x, y = (_coarse_start(spec, settings) if spec.n_elements > FINE_STATIC_ELEMENTS else initial_guess(spec))
    scale = (spec.pressure_pa * prm[L0] + prm[NODE_MASS] * spec.gravity_m_s2
             + spec.material.initial_modulus * spec.thickness_m * 1e-4)
    tol = max(settings.static_tol * scale, static_roundoff_floor(spec))
    ok, res, steps = newton_static(prm, x, y, tol)
    if not ok:  # fall back to dynamic relaxation, then polish
        x, y = initial_guess(spec)
        relax_steps, _ = kernel.relax(x, y, prm, settings.static_max_steps, 1e-3 * scale, 0.7)
        ok, res, steps = newton_static(prm, x, y, tol)
        steps += relax_steps
        if not ok:
            relax_steps, res = kernel.relax(x, y, prm, settings.static_max_steps, tol, 0.7)
            steps += relax_steps
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.isfinite(res)):
        raise FloatingPointError("static equilibrium not found: the state became non-finite (NaN or inf) — the "
                                 "strip cannot carry its load as specified (e.g. far too thin for the pressure)")
    if res > tol:
        raise FloatingPointError(f"static equilibrium not found (residual {res / scale:.3g} of the element load)")
    return x, y, res / scale, steps


def stable_step(spec: PanelSpec, x, y, vx=None, vy=None, formulation: str = "explicit") -> float:
    """Stable step [s] of a state (Gershgorin bound, see :mod:`kernel`): the central difference's, or the
    membrane's alone for ``formulation = "imex"`` (:mod:`flipflow_opt.panel.implicit`)."""
    prm = kernel_parameters(spec, formulation)
    n = x.size
    z = np.zeros(n)
    vx = z if vx is None else np.asarray(vx, float)
    vy = z if vy is None else np.asarray(vy, float)
    return kernel.forces(np.asarray(x, float), np.asarray(y, float), vx, vy, np.empty(n), np.empty(n), prm, True,
                         kernel.work_buffers(n))[0]


def _motion_arrays(motion):
    empty_t = np.zeros(2)
    empty_c = np.zeros((4, 1, 4))
    if isinstance(motion, SampledEndMotion) and motion.period_s is not None:
        motion = motion.to_harmonic()
    if isinstance(motion, HarmonicEndMotion):
        c = motion.coefficients()
        fcoef = np.stack([c.real, c.imag], axis=-1)
        return 0, 2 * math.pi * motion.freq_hz, fcoef, empty_t, empty_c, motion.period_s, motion
    if isinstance(motion, SampledEndMotion):
        s = motion.spline()
        return 1, 0.0, np.zeros((1, 4, 2)), np.asarray(s.x, float), np.ascontiguousarray(s.c), None, motion
    raise ParameterError("end_motion", motion, "a HarmonicEndMotion or SampledEndMotion")


def simulate_panel(spec: PanelSpec, end_motion, settings: SolverSettings = SolverSettings(), *,
                   period_s: float | None = None, load: Load | None = None) -> PanelResult:
    """Simulate the panel strip driven by ``end_motion`` to its periodic steady state.

    Parameters
    ----------
    spec : PanelSpec
    end_motion : HarmonicEndMotion or SampledEndMotion
        Prescribed motion of the two ends (periodic, or a non-periodic sampled series).
    settings : SolverSettings
    period_s : float, optional
        Period of the steady-state checks for a non-periodic sampled motion (default: none, and the
        motion's duration is run once and recorded).
    load : Load, optional
        The material (:mod:`flipflow_opt.panel.load`); it replaces ``spec.pressure_pa``. None: the spec's
        pressure as a follower load.

    Returns
    -------
    PanelResult
        Envelopes, distributions and summary; a failed run has
        ``status = "failed: <cause>"`` and no numbers.
    """
    if not isinstance(spec, PanelSpec):
        raise ParameterError("spec", spec, "a PanelSpec")
    if not isinstance(settings, SolverSettings):
        raise ParameterError("settings", settings, "a SolverSettings")
    if load is not None and not isinstance(load, Load):
        raise ParameterError("load", load, "a Load or None")
    t_wall = time.perf_counter()
    settings = reading_settings(spec, settings)
    bed_kg_m2 = 0.0
    if load is not None:
        spec = dataclasses.replace(spec, pressure_pa=load.follower_pressure_pa)
        bed_kg_m2 = load.bed_mass_kg_m2
    # a bed's mesh from the pilot of the panel carrying it as a dead weight
    spec = dataclasses.replace(spec, n_elements=mesh.resolve(bed_static_spec(spec, bed_kg_m2), end_motion,
                                                             settings).n_elements)
    _, _, _, pc_t, _, period, motion = _motion_arrays(end_motion)
    if period is None:
        if period_s is None:
            # a non-periodic series: run it once over its duration, from the static shape, no ramp
            settings = dataclasses.replace(settings, n_cycles=1, ramp_cycles=0.0)
        period = period_s if period_s is not None else float(pc_t[-1] - pc_t[0])
        check_positive("period_s", period)
    stepper, (xs, ys, res, static_steps, dtc0) = _stepper(spec, end_motion, settings, period, bed_kg_m2,
                                                          load.restitution if load is not None else 0.0)
    out = run_to_steady_state(stepper, settings, first_check=first_check(period, settings.ramp_cycles * period,
                                                                          settings.min_cycles))
    if not out.ok:
        return failed_result(spec, f"{kernel.STATUS_TEXT[out.code]} at t = {stepper.t:.6g} s (cycle {out.cycles})",
                             steps=out.steps, cycles=out.cycles, wall_time_s=time.perf_counter() - t_wall)
    rec, state = out.record, stepper.state
    window = out.window
    result = build_result(spec, motion, settings, xs, ys, rec.arrays, rec.nrec, np.sqrt(rec.peaks[0]),
                          np.sqrt(rec.peaks[1]), rec.t0, rec.duration, period, converged=out.settled,
                          period_multiple=out.multiple, orbit=out.orbit, steps=out.steps, cycles=out.cycles,
                          wall_time_s=time.perf_counter() - t_wall, dt_s=stepper.dt,
                          n_halvings=int(state[kernel.HALVINGS]), min_stable_dt_s=float(state[kernel.MIN_STABLE_DT]),
                          static_residual=res, static_steps=static_steps, stable_dt_static_s=dtc0)
    twin_fac = window.get("twin_factorisations", 0) if window is not None else 0
    info = {**result.info, "imex_factorisations": stepper.factorisations + twin_fac,
            "cycles_to_settle": out.cycles_to_settle}
    summary = strip_summary(out, STRIP, {**result.summary, **stepper.bed_figures(rec)}, settings.ci_figures)
    if window is not None:
        info["window"] = window_info(window, STRIP)
    return dataclasses.replace(result, summary=summary, info=info)


def reading_settings(spec: PanelSpec, settings: SolverSettings) -> SolverSettings:
    """``settings`` with the panel's accelerometer bandwidth (``spec.accelerometer_hz``, when set) as the
    headline acceleration's low-pass ``filter_hz``."""
    if spec.accelerometer_hz is None or spec.accelerometer_hz == settings.filter_hz:
        return settings
    return dataclasses.replace(settings, filter_hz=spec.accelerometer_hz)


def period_slice(t, t0: float, period: float, j: int) -> tuple[int, int]:
    """The samples ``[i0, i1)`` of period ``j`` of a record with sample times ``t`` from ``t0`` [s]."""
    a = t0 + j * period
    i0, i1 = np.searchsorted(t, [a - 1e-9 * period, a + period - 1e-9 * period])
    return int(i0), int(i1)


def _stepper(spec: PanelSpec, end_motion, settings: SolverSettings, period: float, bed_kg_m2: float = 0.0,
             restitution: float = 0.0):
    """The strip's stepper from its static state at the IMEX (or explicit) step of ``settings``, and
    ``(xs, ys, static residual, static steps, stable step of the static state)``; with a bed of ``bed_kg_m2``
    [kg/m²] (restitution ``restitution``) on its interior nodes, at rest on the static shape of its dead
    weight (:func:`bed_static_spec`)."""
    # the factor lags only for the solver's own steps within 0.9 of the stable limit (implicit.lag_tolerance)
    lag = settings.imex_lag_tol if settings.dt_s is None and settings.safety <= 0.9 else 0.0
    prm = kernel_parameters(spec, settings.formulation, lag)
    xs, ys, res, static_steps = static_equilibrium(bed_static_spec(spec, bed_kg_m2), settings)
    dtc0 = stable_step(spec, xs, ys, formulation=settings.formulation)
    if settings.dt_s is not None:
        n_per = max(1, int(round(period / settings.dt_s)))
        if period / n_per > dtc0 and not settings.allow_unstable:
            raise ParameterError("dt_s", settings.dt_s, f"<= the stable limit {dtc0:.4g} s of the static state "
                                 "(or set allow_unstable=True)")
    else:
        n_per = int(math.ceil(period / (0.8 * settings.safety * dtc0)))
    z = np.zeros_like(xs)
    y0 = start_shape(ys, settings)
    bed = None
    if bed_kg_m2 > 0.0:
        bed = bed_arrays(y0, bed_kg_m2, restitution, prm)
    stepper = strip_stepper(spec, end_motion, settings, prm, xs, ys, period, period / n_per, xs.copy(), y0, z,
                            z.copy(), bed)
    return stepper, (xs, ys, res, static_steps, dtc0)


def bed_arrays(y, bed_kg_m2: float, restitution: float, prm) -> tuple:
    """The ``(state, parameters, accumulators)`` of :func:`kernel.run_segment`'s bed: ``bed_kg_m2`` [kg/m²] on the
    interior nodes at heights ``y``, at rest and carrying its weight, for the kernel parameters ``prm``."""
    mb = bed_kg_m2 * prm[L0]
    return (kernel.bed_state(y, mb, prm[GX], prm[GY]), np.array([mb, restitution]), np.zeros(kernel.BED_ACC_SIZE))


def bed_static_spec(spec: PanelSpec, bed_kg_m2: float) -> PanelSpec:
    """The panel whose static state is that of ``spec`` carrying a bed of ``bed_kg_m2`` [kg/m²] at rest: its areal
    mass raised by the bed's (a dead weight), ``spec`` itself without a bed."""
    if bed_kg_m2 <= 0.0:
        return spec
    mat = spec.material
    return dataclasses.replace(spec, material=dataclasses.replace(mat, rho=mat.rho + bed_kg_m2 / spec.thickness_m))


def record_after_ramp(spec: PanelSpec, end_motion, settings: SolverSettings, n_periods: int):
    """The strip driven by the periodic ``end_motion`` from its static state: ``n_periods`` recorded after the
    run-in ramp (a :class:`StripRecord`), or None if the run fails. For pilots (:mod:`flipflow_opt.panel.mesh`)."""
    _, _, _, _, _, period, _ = _motion_arrays(end_motion)
    stepper, _ = _stepper(spec, end_motion, settings, period)
    code, _ = stepper.settle_to(int(math.ceil(settings.ramp_cycles)))
    if code != kernel.OK:
        return None
    code, _, rec = stepper.record(n_periods)
    return rec if code == kernel.OK else None


def first_check(period: float, ramp_t: float, min_cycles: int) -> int:
    """The first period boundary at which a one-way run's periodicity check may pass: after ``min_cycles``
    periods and more than one period after the end of the run-in ramp ``ramp_t`` [s]."""
    k = min_cycles
    while k * period <= ramp_t + period:
        k += 1
    return k


#: the name of the one-way run's single strip in the driver's per-strip figures
STRIP = "strip"
_NO_RECORD = (False, 1.0, np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)),
              np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1), np.zeros(1))
#: the bed arguments of :func:`kernel.run_segment` of a strip without a bed (nothing is written to them)
_NO_BED = (np.zeros((kernel.BED_ROWS, 1)), np.zeros(2), np.zeros(kernel.BED_ACC_SIZE))


@dataclass(frozen=True)
class StripRecord:
    """Recorded periods of a strip: the record arrays ``(t, x, y, vx, vy, ax, ay)`` of :func:`kernel.run_segment`
    with ``nrec`` samples, the raw squared peaks ``(|a|², |v|²)`` per node, the start ``t0`` and ``duration`` [s],
    and a bed's accumulators over the record (:data:`kernel.BED_ACC_SIZE`, None without a bed)."""

    arrays: list
    nrec: int
    peaks: list
    t0: float
    duration: float
    bed_acc: np.ndarray | None = None


def start_shape(ys, settings: SolverSettings) -> np.ndarray:
    """The initial heights of a strip from its static heights ``ys``: lifted by
    ``settings.start_perturbation_m · sin(π s/L)`` (:func:`flipflow_opt.panel.orbits.twin_perturbation`)."""
    y = np.array(ys, dtype=float)
    if settings.start_perturbation_m:
        y += orbits.twin_perturbation(y.size, settings.start_perturbation_m)
    return y


def strip_stepper(spec: PanelSpec, end_motion, settings: SolverSettings, prm, xs, ys, period: float, dt: float, x, y,
                  vx, vy, bed=None) -> StripStepper:
    """A :class:`StripStepper` of the strip ``spec`` (kernel parameters ``prm``, static shape ``xs, ys``) driven by
    ``end_motion`` with the run-in ramp of ``settings``, at the base step ``dt`` [s], from the positions ``x, y``
    and half-step velocities ``vx, vy`` (advanced in place) at t = 0; ``bed``: ``(state, parameters,
    accumulators)`` of :func:`kernel.run_segment`'s bed, or None."""
    mode, omega, fcoef, pc_t, pc_c, _, motion = _motion_arrays(end_motion)
    common = (prm, mode, omega, fcoef, pc_t, pc_c, settings.ramp_cycles * period, spec.span_m, settings.safety,
              settings.dt_s is not None, settings.allow_unstable, xs, ys,
              settings.divergence_span_factor * spec.span_m)
    return StripStepper(spec, motion, settings, common, period, dt, x, y, vx, vy, kernel.run_state(), bed)


class StripStepper:
    """The one-way strip driven by its end motion, for :func:`flipflow_opt.panel.driver.run_to_steady_state`:
    node positions ``x, y``, half-step velocities ``vx, vy``, the run's state vector (:func:`kernel.run_state`)
    and the base step ``dt``, advanced by :func:`kernel.run_segment` with the arguments ``common``."""

    def __init__(self, spec, motion, settings, common, period, dt, x, y, vx, vy, state, bed=None):
        self.spec, self.motion, self.settings, self.common, self.period = spec, motion, settings, common, period
        self.dt, self.x, self.y, self.vx, self.vy, self.state = dt, x, y, vx, vy, state
        self.bed = bed  # (state, parameters, accumulators) or None
        self.xs, self.ys = common[11], common[12]
        self.reference = np.concatenate([self.xs, self.ys])
        self.panel = spec

    @property
    def t(self) -> float:
        return float(self.state[kernel.TIME])

    @property
    def factorisations(self) -> int:
        return int(self.state[kernel.FACTORISED])

    def _run(self, t_end, record=_NO_RECORD):
        return kernel.run_segment(self.x, self.y, self.vx, self.vy, self.state, t_end, self.dt, *self.common, *record,
                                  *(self.bed if self.bed is not None else _NO_BED))

    def settle_to(self, k: int):
        code, n, _ = self._run(k * self.period)
        if code == kernel.OK:
            self.adopt_step()
        return code, n

    def adopt_step(self) -> None:
        prev = self.state[kernel.DT_PREV]
        self.dt = self.period / int(round(self.period / (prev if prev > 0 else self.dt)))  # keeps any halving

    def advance(self, n: int):
        code, steps, _ = self._run(self.state[kernel.TIME] + n * self.period)
        return code, steps

    def record(self, n: int):
        """``n`` periods sampled at ``record_hz`` (or every step if coarser), the raw peaks over every step."""
        period = self.period
        rec_dt = period / math.ceil(period / max(1.0 / self.settings.record_hz, self.dt))
        cap = int(math.ceil(n * period / rec_dt)) + 8
        nn = self.x.size
        arrays = [np.zeros(cap)] + [np.zeros((cap, nn)) for _ in range(6)]
        peaks = [np.zeros(nn), np.zeros(nn)]
        t0 = self.state[kernel.TIME]
        if self.bed is not None:
            self.bed[2][:] = 0.0
        code, steps, nrec = self._run(t0 + n * period, (True, rec_dt, *arrays, *peaks))
        acc = self.bed[2].copy() if self.bed is not None else None
        return code, steps, StripRecord(arrays, nrec, peaks, t0, n * period, acc)

    def bed_figures(self, rec: StripRecord) -> dict:
        """The bed's figures over the record (:func:`flipflow_opt.panel.bed.bed_figures`), or ``{}`` without a
        bed."""
        if self.bed is None or rec.bed_acc is None:
            return {}
        return bed_figures(rec.bed_acc, self.bed[1][kernel.BED_MASS], self.spec.n_elements, self.spec.span_m)

    def snapshot(self):
        snap = [self.x, self.y, self.vx * self.period, self.vy * self.period]
        if self.bed is not None:  # the beds' heights above their nodes and their velocities
            b = self.bed[0]
            snap += [b[kernel.BED_Y, 1:-1] - self.y[1:-1], b[kernel.BED_VX, 1:-1] * self.period,
                     b[kernel.BED_VY, 1:-1] * self.period]
        return np.concatenate(snap)

    def _arrays(self):
        extra = (self.bed[0], self.bed[2]) if self.bed is not None else ()
        return (self.x, self.y, self.vx, self.vy, self.state) + extra

    def save(self):
        return tuple(a.copy() for a in self._arrays()) + (self.dt,)

    def restore(self, saved) -> None:
        *arrays, self.dt = saved
        for a, b in zip(self._arrays(), arrays):
            a[:] = b

    def perturbed(self, amplitude_m: float) -> StripStepper:
        lift = orbits.twin_perturbation(self.x.size, amplitude_m)
        bed = None
        if self.bed is not None:  # the beds ride on their lifted nodes
            state, prm, acc = self.bed
            bed = (state.copy(), prm, acc.copy())
            bed[0][kernel.BED_Y] += lift
        return StripStepper(self.spec, self.motion, self.settings, self.common, self.period, self.dt, self.x.copy(),
                            self.y + lift, self.vx.copy(), self.vy.copy(), self.state.copy(), bed)

    def separation(self, other: StripStepper) -> float:
        return float(max(np.max(np.abs(self.x - other.x)), np.max(np.abs(self.y - other.y))))

    def period_peaks(self, rec: StripRecord, part=None) -> dict:
        arrays, nrec, t0, step = rec.arrays, rec.nrec, rec.t0, rec.peaks
        if part is not None:
            (i0, i1), t0, step = period_slice(arrays[0][:nrec], rec.t0, self.period, part[0]), \
                rec.t0 + part[0] * self.period, None
            arrays, nrec = [a[i0:i1] for a in arrays], i1 - i0
        peaks, ax, ay = orbits.period_peaks(self.spec, self.motion, self.settings, self.xs, self.ys, arrays, nrec,
                                            self.settings.ramp_cycles * self.period, t0, self.period, step,
                                            axial=part is None)
        peaks.update(self.bed_figures(rec))  # a part of an orbit: the orbit's
        return {STRIP: (peaks, ax, ay)}

    def period_extras(self, rec: StripRecord) -> dict:
        return {}


def integrate_from_state(spec: PanelSpec, x0, y0, vx0, vy0, duration_s: float, *, end_motion=None,
                         dt_s: float | None = None, allow_unstable: bool = False, safety: float = 0.9,
                         record_hz: float = 20_000.0, formulation: str = "explicit", imex_lag_tol: float = 1e-2):
    """Integrate the strip from a given state (velocities at t = 0) for ``duration_s`` [s], ends fixed
    at their initial positions or following ``end_motion`` (no ramp). For verification and studies of
    free vibration.

    Returns ``(status_text, history)`` with ``history`` = dict of ``t_s``, ``x_m``, ``y_m``, ``vx_m_s``,
    ``vy_m_s`` sampled at ``record_hz`` (velocities synchronised with positions), ``steps``, ``dt_s``.
    """
    check_positive("duration_s", duration_s)
    check_positive("record_hz", record_hz)
    x = np.array(x0, dtype=float)
    y = np.array(y0, dtype=float)
    n = spec.n_elements
    if x.shape != (n + 1,) or y.shape != (n + 1,):
        raise ParameterError("x0", f"array of shape {x.shape}", f"shape ({n + 1},)")
    dtc0 = stable_step(spec, x, y, formulation=formulation)
    prm = kernel_parameters(spec, formulation, imex_lag_tol if dt_s is None and safety <= 0.9 else 0.0)
    if dt_s is not None:
        check_positive("dt_s", dt_s)
        if dt_s > dtc0 and not allow_unstable:
            raise ParameterError("dt_s", dt_s, f"<= the stable limit {dtc0:.4g} s (or allow_unstable=True)")
        dt = dt_s
    else:
        dt = 0.8 * safety * dtc0
    n_steps = max(1, int(math.ceil(duration_s / dt * (1.0 - 1e-12))))  # a whole ratio is not bumped by rounding
    dt = duration_s / n_steps
    if end_motion is None:
        # fixed ends at their initial positions: a 'sampled' motion of constant offsets
        t_knots = np.array([0.0, 1.0, 2.0, 3.0]) * max(duration_s, 1.0)
        off = [x[0], y[0], x[n] - spec.span_m, y[n]]
        end_motion = SampledEndMotion(t_knots, *(np.full(4, o) for o in off))
    mode, omega, fcoef, pc_t, pc_c, _, _ = _motion_arrays(end_motion)
    # half-step velocities from the initial ones: v(-dt/2) ≈ v(0) - a(0)·dt/2 is applied implicitly by
    # starting with dt_prev = 0 (the first update uses half a step)
    vx = np.array(vx0, dtype=float)
    vy = np.array(vy0, dtype=float)
    state = kernel.run_state()
    rec_dt = max(1.0 / record_hz, dt)
    cap = int(math.ceil(duration_s / rec_dt)) + 8
    rec = [np.zeros(cap)] + [np.zeros((cap, n + 1)) for _ in range(6)]
    peaks = [np.zeros(n + 1), np.zeros(n + 1)]
    code, steps, nrec = kernel.run_segment(
        x, y, vx, vy, state, duration_s, dt, prm, mode, omega, fcoef, pc_t, pc_c, 0.0, spec.span_m, safety,
        dt_s is not None, allow_unstable, x.copy(), y.copy(), 1e300, True, rec_dt, *rec, *peaks, *_NO_BED)
    hist = {"t_s": rec[0][:nrec], "x_m": rec[1][:nrec], "y_m": rec[2][:nrec], "vx_m_s": rec[3][:nrec],
            "vy_m_s": rec[4][:nrec], "steps": steps, "dt_s": dt}
    return kernel.STATUS_TEXT[code], hist
