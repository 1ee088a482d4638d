"""Outputs of a panel simulation: envelopes over the recorded steady cycles, distributions, summary."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.signal import butter, sosfiltfilt

from flipflow_opt.panel.fatigue import element_of_column, life_hours, reversals
from flipflow_opt.panel.spec import G0, PanelSpec
from flipflow_opt.panel.stress_peaks import stress_peaks

SUMMARY_KEYS = ("max_deflection_m", "max_displacement_m", "max_velocity_m_s", "max_acceleration_g",
                "max_acceleration_raw_g", "max_stress_pa", "mid_stress_pa", "edge_stress_pa", "stress_range_pa",
                "tension_free_fraction", "fatigue_life_h", "fatigue_element", "fatigue_position_m")


@dataclass(frozen=True)
class PanelResult:
    """Result of :func:`simulate_panel`.

    ``status`` is ``"ok"`` or ``"failed: <cause>"`` (then ``summary`` values are None and the tables
    empty). ``orbit`` is ``"period-k"`` when the run settled on an orbit of k excitation periods (then
    ``converged`` and ``period_multiple = k``; the outputs are over the whole orbit), ``"chaotic"`` or
    ``"unsettled"`` when the cycle cap was hit first (a perturbed twin tells them apart; the peaks are then
    a high percentile of the per-period peaks over a window, ``info["window"]``, and not converged),
    ``"unchecked"`` for a fixed number of cycles, None for a failed run.

    Attributes
    ----------
    summary : dict
        ``max_deflection_m`` (normal to the chord between the ends, static sag included),
        ``max_displacement_m`` (from the static loaded shape), ``max_velocity_m_s``,
        ``max_acceleration_g`` (after the low-pass filter), ``max_acceleration_raw_g``,
        ``max_stress_pa`` (von Mises at the surfaces incl. bending), ``mid_stress_pa`` (at the mid-span
        section), ``edge_stress_pa`` (at the clamp sections, :func:`section_stresses`), ``stress_range_pa``
        (largest range over a cycle of the axial surface stress), plus ``converged, period_multiple, steps,
        cycles, wall_time_s``.
    nodes : pandas.DataFrame
        Per node along the mid-section: ``s_m`` (reference arc length), static shape, and envelopes
        ``max_deflection_m, max_displacement_m, max_velocity_m_s, max_acceleration_m_s2,
        max_acceleration_g, max_acceleration_raw_g`` (paper Figs 11–12 a, b).
    elements : pandas.DataFrame
        Per element: ``s_mid_m``, ``max_stress_pa``, ``min_axial_stress_pa``, ``max_axial_stress_pa``,
        ``stress_range_pa`` (Figs 11–12 c).
    """

    status: str
    converged: bool
    period_multiple: int | None
    summary: dict
    nodes: pd.DataFrame = field(repr=False)
    elements: pd.DataFrame = field(repr=False)
    steps: int = 0
    cycles: int = 0
    wall_time_s: float = 0.0
    dt_s: float | None = None
    info: dict = field(default_factory=dict, repr=False)
    history: dict = field(default_factory=dict, repr=False)
    orbit: str | None = None

    @property
    def ok(self) -> bool:
        """True unless the run failed."""
        return self.status == "ok"


#: the summary's figures read beside the headline acceleration: the gross motion's peak acceleration magnitude
#: (the low-pass at the panel's ``gross_motion_hz``) [g], and the panel's throw number, the classical screen's
#: figure at the mid-span node: its peak normal acceleration at the headline's bandwidth over ``g·cos(incline)``
GROSS, THROW = "max_acceleration_gross_g", "throw_number"


def throw_scale(spec: PanelSpec) -> float:
    """``1/(g·cos incline)`` of the throw number [s²/m]."""
    return 1.0 / (G0 * math.cos(math.radians(spec.incline_deg)))

def failed_result(spec: PanelSpec, cause: str, *, steps: int, cycles: int, wall_time_s: float) -> PanelResult:
    """A failed run: the cause, no numbers."""
    summary = {k: None for k in SUMMARY_KEYS}
    summary.update(converged=False, period_multiple=None, orbit=None, steps=steps, cycles=cycles,
                   wall_time_s=wall_time_s)
    return PanelResult(status=f"failed: {cause}", converged=False, period_multiple=None, summary=summary,
                       nodes=pd.DataFrame(), elements=pd.DataFrame(), steps=steps, cycles=cycles,
                       wall_time_s=wall_time_s)


def _ramp(t, ramp_T):
    r = np.ones_like(t)
    rd = np.zeros_like(t)
    rdd = np.zeros_like(t)
    if ramp_T > 0:
        on = t < ramp_T
        a = math.pi / ramp_T
        r[on] = 0.5 * (1 - np.cos(a * t[on]))
        rd[on] = 0.5 * a * np.sin(a * t[on])
        rdd[on] = 0.5 * a * a * np.cos(a * t[on])
    return r, rd, rdd


def end_kinematics(motion, t, ramp_T):
    """Velocity and acceleration of the four end channels with the run-in ramp, shape ``(n, 4)``."""
    u, v, a = motion.evaluate(t)
    r, rd, rdd = (q[:, None] for q in _ramp(np.asarray(t, float), ramp_T))
    return r * v + rd * u, r * a + 2 * rd * v + rdd * u


def _periodic_lowpass(sig, fs, cutoff, order):
    """Zero-phase Butterworth low-pass of a periodic record (tiled three times, middle kept)."""
    if cutoff >= 0.5 * fs:
        return sig.copy()
    sos = butter(order, cutoff, fs=fs, output="sos")
    n = sig.shape[0]
    tiled = np.concatenate([sig, sig, sig], axis=0)
    return sosfiltfilt(sos, tiled, axis=0)[n: 2 * n]


def turning_angles(spec: PanelSpec, x, y) -> np.ndarray:
    """Turning angles ``θ_j`` [rad] at the nodes ``(..., n+1)``: between neighbouring elements inside, between
    the clamp's tangent and the end element at the ends (wrapped to ±π)."""
    dx = np.diff(x, axis=-1)
    dy = np.diff(y, axis=-1)
    phi = np.arctan2(dy, dx)
    phi_l, phi_r, _, _ = spec.clamp_geometry()
    left = np.full(phi.shape[:-1] + (1,), phi_l)
    right = np.full(phi.shape[:-1] + (1,), phi_r)
    ext = np.concatenate([left, phi, right], axis=-1)
    return np.angle(np.exp(1j * np.diff(ext, axis=-1)))


def node_stiffness(spec: PanelSpec) -> np.ndarray:
    """Rotational stiffness ``k_j`` [N·m/rad per m] of the discrete elastica's nodes: ``D/l0`` inside, the
    clamps' end stiffnesses at the ends (the kernel's)."""
    n = spec.n_elements
    l0 = spec.reference_length_m / n
    _, _, k_l, k_r = spec.clamp_geometry()
    k = np.full(n + 1, spec.bending_stiffness / l0)
    k[0], k[-1] = k_l, k_r
    return k


def nodal_curvature(spec: PanelSpec, x, y) -> np.ndarray:
    """Curvature ``κ_j = M_j/D = k_j·θ_j/D`` [1/m] at the nodes (0 without bending): inside ``θ_j/l0``; at a
    clamp the clamp moment over D (``θ/(l0/2)`` for a rigid clamp, 0 for a pin)."""
    theta = turning_angles(spec, x, y)
    d = spec.bending_stiffness
    if d <= 0.0:
        return np.zeros_like(theta)
    return theta * node_stiffness(spec) / d


def surface_stresses(spec: PanelSpec, x, y):
    """Von Mises and axial Cauchy stress [Pa] at both surfaces of every element, shapes
    ``(..., n_elements, 4)`` (two surfaces × the element's two end nodes), for positions ``(..., n+1)`` (a
    ``"auto"`` count is the positions')."""
    from flipflow_opt.panel.mesh import of_state

    spec = of_state(spec, x)
    mat = spec.material
    n = spec.n_elements
    l0 = spec.reference_length_m / n
    dx = np.diff(x, axis=-1)
    dy = np.diff(y, axis=-1)
    lam = np.hypot(dx, dy) / l0
    kappa = nodal_curvature(spec, x, y)
    h = 0.5 * spec.thickness_m
    cols = []
    for kap in (kappa[..., :-1], kappa[..., 1:]):
        for z in (h, -h):
            cols.append(lam - z * kap)
    lam_s = np.stack(cols, axis=-1)
    s1, _ = mat.cauchy_stress(lam_s)
    return mat.von_mises(lam_s), s1


def section_stresses(vm) -> tuple[float, float]:
    """Peak von Mises stress [Pa] at two fixed sections, from ``surface_stresses``' ``(time, n, 4)`` array
    (columns: left node +h, −h; right node +h, −h of each element): **mid-span** (node n/2 for even n, the
    mean of the two elements meeting there; the centre element's two nodes for odd n) and the **clamp
    sections** (the end elements at their clamp nodes, where the clamp moment acts; the larger of the two
    ends). Both are sections of the strip, not elements, so they converge as the mesh is refined."""
    n = vm.shape[-2]
    if n % 2 == 0:
        mid = 0.5 * (vm[..., n // 2 - 1, 2:].max(axis=-1) + vm[..., n // 2, :2].max(axis=-1))
    else:
        mid = vm[..., n // 2, :].max(axis=-1)
    edge = np.maximum(vm[..., 0, :2].max(axis=-1), vm[..., n - 1, 2:].max(axis=-1))
    return float(mid.max()), float(edge.max())


def fatigue_figures(spec: PanelSpec, columns, duration_s: float, *, closed: bool) -> dict:
    """The strip's fatigue figures from the reversals of its element columns over ``duration_s``
    (:func:`flipflow_opt.panel.fatigue.life_hours`): ``fatigue_life_h`` (the shortest), ``fatigue_element`` (its
    element, 0 at the fixed-frame end) and ``fatigue_position_m`` (that element's middle along the unstretched
    strip)."""
    life, col = life_hours(columns, duration_s, spec.fatigue, closed)
    e = element_of_column(col)
    return {"fatigue_life_h": float(life), "fatigue_element": int(e),
            "fatigue_position_m": float((e + 0.5) * spec.reference_length_m / spec.n_elements)}


def build_result(spec, motion, settings, xs, ys, rec, nrec, peak_a, peak_v, t_start, duration, period, *, converged,
                 period_multiple, orbit=None,
                 steps, cycles, wall_time_s, dt_s, n_halvings, min_stable_dt_s, static_residual, static_steps,
                 stable_dt_static_s) -> PanelResult:
    """Envelopes and summary from the recorded steps."""
    rt, rx, ry, rvx, rvy, rax, ray = (r[:nrec] for r in rec)
    n = spec.n_elements
    ramp_T = settings.ramp_cycles * period
    ve, ae = end_kinematics(motion, rt, ramp_T)
    rvx[:, 0], rvy[:, 0], rvx[:, n], rvy[:, n] = ve[:, 0], ve[:, 1], ve[:, 2], ve[:, 3]
    rax[:, 0], ray[:, 0], rax[:, n], ray[:, n] = ae[:, 0], ae[:, 1], ae[:, 2], ae[:, 3]
    # deflection normal to the chord between the ends
    cx, cy = rx[:, n] - rx[:, 0], ry[:, n] - ry[:, 0]
    cl = np.hypot(cx, cy)
    defl = (cx[:, None] * (ry - ry[:, :1]) - cy[:, None] * (rx - rx[:, :1])) / cl[:, None]
    disp = np.hypot(rx - xs, ry - ys)
    vel = np.hypot(rvx, rvy)
    acc_raw = np.hypot(rax, ray)
    # raw peaks over every step for the free nodes, over the samples for the prescribed ends
    vel_peak = vel.max(axis=0)
    acc_raw_peak = acc_raw.max(axis=0)
    vel_peak[1:-1] = np.maximum(vel_peak[1:-1], peak_v[1:-1])
    acc_raw_peak[1:-1] = np.maximum(acc_raw_peak[1:-1], peak_a[1:-1])
    # uniform resampling (steps may have been halved) and zero-phase low-pass
    n_u = max(int(round(duration * settings.record_hz)), rt.size, 8)
    tu = t_start + np.arange(n_u) * (duration / n_u)
    axu = np.column_stack([np.interp(tu, rt, rax[:, i]) for i in range(n + 1)])
    ayu = np.column_stack([np.interp(tu, rt, ray[:, i]) for i in range(n + 1)])
    fs = n_u / duration
    fay = _periodic_lowpass(ayu, fs, settings.filter_hz, settings.filter_order)
    acc_f = np.hypot(_periodic_lowpass(axu, fs, settings.filter_hz, settings.filter_order), fay)
    gross = np.hypot(_periodic_lowpass(axu, fs, spec.gross_motion_hz, settings.filter_order),
                     _periodic_lowpass(ayu, fs, spec.gross_motion_hz, settings.filter_order))
    sp = stress_peaks(spec, rx, ry, axial=True)
    fatigue = fatigue_figures(spec, [reversals(c) for c in sp["s1"].T], duration,
                              closed=orbit is not None and orbit.startswith("period-"))
    vm_el = sp["vm_max"].max(axis=1)
    s1_max = sp["s1_max"].max(axis=1)
    s1_min = sp["s1_min"].min(axis=1)
    srange = (sp["s1_max"] - sp["s1_min"]).max(axis=-1)
    l0 = spec.reference_length_m / n
    s = np.arange(n + 1) * l0
    nodes = pd.DataFrame({
        "s_m": s, "x_static_m": xs, "y_static_m": ys,
        "max_deflection_m": np.abs(defl).max(axis=0), "max_displacement_m": disp.max(axis=0),
        "max_velocity_m_s": vel_peak, "max_acceleration_m_s2": acc_f.max(axis=0),
        "max_acceleration_g": acc_f.max(axis=0) / G0, "max_acceleration_raw_g": acc_raw_peak / G0,
    })
    elements = pd.DataFrame({"s_mid_m": 0.5 * (s[:-1] + s[1:]), "max_stress_pa": vm_el,
                             "min_axial_stress_pa": s1_min, "max_axial_stress_pa": s1_max, "stress_range_pa": srange})
    mid_vm, edge_vm = sp["mid"], sp["edge"]
    summary = {
        "max_deflection_m": float(nodes["max_deflection_m"].max()),
        "max_displacement_m": float(nodes["max_displacement_m"].max()),
        "max_velocity_m_s": float(nodes["max_velocity_m_s"].max()),
        "max_acceleration_g": float(nodes["max_acceleration_g"].max()),
        "max_acceleration_raw_g": float(nodes["max_acceleration_raw_g"].max()),
        GROSS: float(gross.max() / G0),
        THROW: float(np.abs(fay[:, n // 2]).max() * throw_scale(spec)),
        "max_stress_pa": float(vm_el.max()),
        "mid_stress_pa": mid_vm,
        "edge_stress_pa": edge_vm,
        "stress_range_pa": float(srange.max()),
        "tension_free_fraction": float(sp["tension_free_fraction"]),
        **fatigue,
        "converged": bool(converged), "period_multiple": period_multiple, "orbit": orbit, "steps": int(steps),
        "cycles": int(cycles),
        "wall_time_s": float(wall_time_s),
    }
    info = {"dt_s": dt_s, "n_halvings": n_halvings, "min_stable_dt_s": min_stable_dt_s,
            "stable_dt_static_s": stable_dt_static_s, "static_residual": static_residual,
            "static_steps": static_steps, "recorded_steps": int(nrec), "recorded_duration_s": duration,
            "node_steps": int(steps) * (n + 1)}
    history = {"t_s": rt.copy(), "x_m": rx.copy(), "y_m": ry.copy()}
    return PanelResult(status="ok", converged=bool(converged), period_multiple=period_multiple, summary=summary,
                       nodes=nodes, elements=elements, steps=int(steps), cycles=int(cycles),
                       wall_time_s=float(wall_time_s), dt_s=dt_s, info=info, history=history, orbit=orbit)
