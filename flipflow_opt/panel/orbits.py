"""Per-period peaks: one definition for an orbit's periods and a window's.

A period's peaks are its largest deflection, displacement, velocity, raw acceleration, von Mises stress,
mid-span and edge stresses and axial stress range over the panel (:func:`period_peaks`). The velocity and the
raw acceleration are over every step of the period where its record has the step peaks (a one-period record:
the orbit's and the window's periods alike), else over its samples (a period cut out of a longer record). The
filtered acceleration of a period is the peak of the low-passed magnitude with the period filtered together
with its two neighbours (:func:`filtered_peak_g`): in a window the recorded periods before and after it (so the
first and the latest recorded period have none), in an orbit its neighbours on the orbit. A period-1 orbit's
figures are its one period's peaks (the whole-orbit figure of :func:`flipflow_opt.panel.result.build_result`,
with the orbit filtered periodically: ``tests/test_statistical_steady_state.py`` measures the two definitions'
difference on an orbit). The twin of a window is lifted by :func:`twin_perturbation`.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from scipy.signal import butter

from flipflow_opt.panel.lowpass import filtered_magnitude_peaks
from flipflow_opt.panel.result import GROSS, THROW, end_kinematics, throw_scale
from flipflow_opt.panel.spec import G0
from flipflow_opt.panel.stress_peaks import kinematic_peaks, stress_peaks

PEAK_KEYS = ("max_deflection_m", "max_displacement_m", "max_velocity_m_s", "max_acceleration_raw_g",
             "max_stress_pa", "mid_stress_pa", "edge_stress_pa", "stress_range_pa", "tension_free_fraction")
#: the key of a period's per-node sampled acceleration peaks in :func:`period_peaks`' dict
NODE_PEAKS = "node_acceleration_m_s2"
#: the key of a period's signed axial surface stress history ``(time, 4n)`` [Pa] in :func:`period_peaks`' dict
AXIAL = "axial_stress_pa"
#: the per-period figures read beside the headline (:func:`filtered_extras`, the keys of
#: :mod:`flipflow_opt.panel.result`): the gross motion's peak acceleration and the throw number; a window's
#: statistics cover them, its run-in and stationarity test do not
FILTERED_EXTRAS = (GROSS, THROW)
#: every per-period figure with statistics: :data:`PEAK_KEYS`, the filtered acceleration and the extras
STAT_KEYS = PEAK_KEYS + ("max_acceleration_g",) + FILTERED_EXTRAS


def twin_perturbation(n_nodes: int, amplitude_m: float) -> np.ndarray:
    """The twin's lift of the nodes: ``amplitude · sin(π s/L)`` (zero at the clamped ends) [m]."""
    return amplitude_m * np.sin(np.pi * np.linspace(0.0, 1.0, n_nodes))


def period_peaks(spec, motion, settings, xs, ys, rec, nrec, ramp_t: float, t0: float, period: float,
                 step_peaks=None, axial: bool = True):
    """Peaks of one recorded period (every summary quantity but the filtered acceleration; under
    :data:`NODE_PEAKS` each node's largest sampled acceleration magnitude [m/s²], under :data:`AXIAL` the signed
    axial surface stresses of the fatigue count) and its accelerations resampled
    uniformly at ``record_hz``, ``(peaks, ax, ay)``. ``step_peaks``: the squared raw peaks ``(|a|², |v|²)`` per
    node over every step of the period, or None (the samples' only); ``axial``: whether to return the axial
    history (an orbit's means do not count fatigue). The record's end columns of velocity and acceleration are
    set to the prescribed motion's in place, as :func:`flipflow_opt.panel.result.build_result` sets them."""
    rt, rx, ry, rvx, rvy, rax, ray = (r[:nrec] for r in rec)
    n = spec.n_elements
    ve, ae = end_kinematics(motion, rt, ramp_t)
    rvx[:, 0], rvy[:, 0], rvx[:, n], rvy[:, n] = ve[:, 0], ve[:, 1], ve[:, 2], ve[:, 3]
    rax[:, 0], ray[:, 0], rax[:, n], ray[:, n] = ae[:, 0], ae[:, 1], ae[:, 2], ae[:, 3]
    a2_node = np.empty(n + 1)
    defl, disp, v_peak, a_peak = kinematic_peaks(rx, ry, rvx, rvy, rax, ray, np.asarray(xs, float),
                                                 np.asarray(ys, float), a2_node)
    sp = stress_peaks(spec, rx, ry, axial=axial)
    if step_peaks is not None:
        a_peak = max(a_peak, float(np.sqrt(step_peaks[0][1:-1].max())))
        v_peak = max(v_peak, float(np.sqrt(step_peaks[1][1:-1].max())))
    peaks = {"max_deflection_m": float(defl), "max_displacement_m": float(disp), "max_velocity_m_s": float(v_peak),
             "max_acceleration_raw_g": float(a_peak) / G0,
             "max_stress_pa": float(sp["vm_max"].max()), "mid_stress_pa": sp["mid"], "edge_stress_pa": sp["edge"],
             "stress_range_pa": float((sp["s1_max"] - sp["s1_min"]).max()),
             "tension_free_fraction": float(sp["tension_free_fraction"])}
    n_u = max(int(round(period * settings.record_hz)), 8)
    tu = t0 + np.arange(n_u) * (period / n_u)
    peaks[NODE_PEAKS] = np.sqrt(a2_node)
    if axial:
        peaks[AXIAL] = sp["s1"]
    if nrec >= n_u and np.max(np.abs(rt[:n_u] - tu)) <= 1e-6 * period / n_u:  # recorded on the uniform grid
        return peaks, rax[:n_u], ray[:n_u]
    j = np.clip(np.searchsorted(rt, tu, side="right"), 1, nrec - 1)
    w = np.clip((tu - rt[j - 1]) / (rt[j] - rt[j - 1]), 0.0, 1.0)[:, None]
    return peaks, rax[j - 1] + w * (rax[j] - rax[j - 1]), ray[j - 1] + w * (ray[j] - ray[j - 1])


def filtered_peak_g(prev, cur, nxt, settings, period: float) -> float:
    """Peak of the low-passed acceleration magnitude [g] of the middle one of three consecutive periods
    (``(ax, ay)`` each, or ``(ax, ay, node_peaks)`` with :data:`NODE_PEAKS`' bound of the period), filtered as
    one record with the zero-phase Butterworth of the settings over the period and :func:`filter_margin` samples
    of each neighbour.

    The nodes are filtered in the order of their largest unfiltered magnitude, and a node whose unfiltered
    peak times the filter's gain bound (:func:`lowpass_gain`) is below the largest filtered peak so far is
    skipped: it cannot exceed it, so the peak is the one of filtering every node."""
    n_u = cur[0].shape[0]
    fs = n_u / period
    m = filter_margin(settings, fs, n_u)
    if settings.filter_hz >= 0.5 * fs:
        return float(np.hypot(cur[0], cur[1]).max() / G0)
    sos = lowpass_sos(settings.filter_order, settings.filter_hz, fs)
    gain = lowpass_gain(settings.filter_order, settings.filter_hz, fs)
    if len(prev) > 2 and len(cur) > 2 and len(nxt) > 2:  # linear resampling never exceeds the samples' magnitude
        raw = np.maximum(np.maximum(prev[2], cur[2]), nxt[2])
    else:
        raw = np.maximum(np.maximum(np.hypot(prev[0][n_u - m:], prev[1][n_u - m:]).max(axis=0),
                                    np.hypot(cur[0], cur[1]).max(axis=0)),
                         np.hypot(nxt[0][:m], nxt[1][:m]).max(axis=0))
    top = int(np.argmax(raw))
    best = float(filtered_magnitude_peaks(sos, prev, cur, nxt, [top], m)[0])
    rest = np.flatnonzero(gain * raw >= best)
    rest = rest[rest != top]
    if rest.size:
        best = max(best, float(filtered_magnitude_peaks(sos, prev, cur, nxt, rest, m).max()))
    return best / G0


@functools.lru_cache(maxsize=8)
def _with_filter(settings, filter_hz: float):
    """``settings`` with the low-pass at ``filter_hz`` (made once per pair, not per period)."""
    return dataclasses.replace(settings, filter_hz=filter_hz)


def filtered_extras(prev, cur, nxt, settings, period: float, spec) -> dict:
    """The :data:`FILTERED_EXTRAS` of the middle one of three consecutive periods (as :func:`filtered_peak_g`):
    the peak magnitude through the low-pass at the panel's ``gross_motion_hz`` [g], and the throw number from the
    mid-span node's (the strip's middle node) peak ``|a_y|`` through the headline's low-pass
    (:func:`flipflow_opt.panel.result.throw_scale`)."""
    gross = filtered_peak_g(prev, cur, nxt, _with_filter(settings, spec.gross_motion_hz), period)
    n_u = cur[0].shape[0]
    fs = n_u / period
    mid = cur[1].shape[1] // 2
    if settings.filter_hz >= 0.5 * fs:
        return {GROSS: gross, THROW: float(np.abs(cur[1][:, mid]).max() * throw_scale(spec))}
    m = filter_margin(settings, fs, n_u)
    sos = lowpass_sos(settings.filter_order, settings.filter_hz, fs)
    ys = [(np.zeros((p[1].shape[0], 1)), p[1][:, mid:mid + 1]) for p in (prev, cur, nxt)]
    return {GROSS: gross, THROW: float(filtered_magnitude_peaks(sos, *ys, [0], m)[0]) * throw_scale(spec)}


@functools.lru_cache(maxsize=32)
def lowpass_sos(order: int, cutoff_hz: float, fs: float) -> np.ndarray:
    """The Butterworth low-pass of :func:`filtered_peak_g` as second-order sections."""
    return butter(order, cutoff_hz, fs=fs, output="sos")


@functools.lru_cache(maxsize=32)
def lowpass_gain(order: int, cutoff_hz: float, fs: float) -> float:
    """A bound on ``|filtered| / max|input|`` of the zero-phase filter: ``1.001·‖g‖₁`` with ``g`` the
    forward–backward impulse response, the one-way response ``h`` correlated with itself (the margin covers the
    padding's e⁻²⁰ tail)."""
    from scipy.signal import sosfilt

    n = int(math.ceil(40.0 * fs / cutoff_hz)) + 16
    imp = np.zeros(n)
    imp[0] = 1.0
    h = sosfilt(lowpass_sos(order, cutoff_hz, fs), imp)
    return 1.001 * float(np.abs(np.correlate(h, h, "full")).sum())


def filter_margin(settings, fs: float, n_u: int) -> int:
    """Samples of each neighbouring period filtered with a period: ``10/filter_hz`` seconds (the Butterworth's
    response decays by e⁻²⁰ and more in that time for orders up to 12), at most a period."""
    return int(min(n_u, math.ceil(10.0 / settings.filter_hz * fs)))


__all__ = ["AXIAL", "FILTERED_EXTRAS", "GROSS", "THROW", "NODE_PEAKS", "PEAK_KEYS", "STAT_KEYS", "filter_margin",
           "filtered_extras", "filtered_peak_g", "lowpass_gain",
           "lowpass_sos", "period_peaks", "twin_perturbation"]
