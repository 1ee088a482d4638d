"""Runs that reach the cycle cap without settling: chaos against slow transients, and peaks that do not
depend on the window.

At the cap the solver continues for ``window`` more periods, recording each one, and runs a **perturbed
twin** beside the first ``twin_periods`` of them: the same state with the interior nodes lifted by
``twin_perturbation_m · sin(π s/L)``. If the largest separation of the two, at the period boundaries,
reaches ``twin_growth`` × the perturbation, the motion is sensitive to its initial state: ``"chaotic"``;
otherwise (the separation decays, or grows less: a slow transient, a quasi-periodic motion, an orbit
longer than ``max_period``) ``"unsettled"``. For both, every reported peak is the ``percentile``-th
percentile of the per-period peaks over the window — not the last two periods, and not a maximum, which
grows with the window for a chaotic motion. The filtered acceleration of a period is filtered together
with its two neighbours (no wrap-around), so the first and last period of the window give no filtered
acceleration peak.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, sosfiltfilt

from flipflow_opt.panel.result import end_kinematics, section_stresses, surface_stresses
from flipflow_opt.panel.spec import G0

PEAK_KEYS = ("max_deflection_m", "max_displacement_m", "max_velocity_m_s", "max_acceleration_raw_g",
             "max_stress_pa", "mid_stress_pa", "edge_stress_pa", "stress_range_pa")


def twin_perturbation(n_nodes: int, amplitude_m: float) -> np.ndarray:
    """The twin's lift of the nodes: ``amplitude · sin(π s/L)`` (zero at the clamped ends) [m]."""
    return amplitude_m * np.sin(np.pi * np.linspace(0.0, 1.0, n_nodes))


def period_peaks(spec, motion, settings, xs, ys, rec, nrec, ramp_t: float, t0: float, period: float):
    """Peaks of one recorded period (every summary quantity but the filtered acceleration) and its
    accelerations resampled uniformly at ``record_hz``, ``(peaks, ax, ay)``."""
    rt, rx, ry, rvx, rvy, rax, ray = (r[:nrec].copy() for r in rec)
    n = spec.n_elements
    ve, ae = end_kinematics(motion, rt, ramp_t)
    rvx[:, 0], rvy[:, 0], rvx[:, n], rvy[:, n] = ve[:, 0], ve[:, 1], ve[:, 2], ve[:, 3]
    rax[:, 0], ray[:, 0], rax[:, n], ray[:, n] = ae[:, 0], ae[:, 1], ae[:, 2], ae[:, 3]
    cx, cy = rx[:, n] - rx[:, 0], ry[:, n] - ry[:, 0]
    defl = (cx[:, None] * (ry - ry[:, :1]) - cy[:, None] * (rx - rx[:, :1])) / np.hypot(cx, cy)[:, None]
    vm, s1 = surface_stresses(spec, rx, ry)
    mid, edge = section_stresses(vm)
    peaks = {"max_deflection_m": float(np.abs(defl).max()),
             "max_displacement_m": float(np.hypot(rx - xs, ry - ys).max()),
             "max_velocity_m_s": float(np.hypot(rvx, rvy).max()),
             "max_acceleration_raw_g": float(np.hypot(rax, ray).max() / G0),
             "max_stress_pa": float(vm.max()), "mid_stress_pa": mid, "edge_stress_pa": edge,
             "stress_range_pa": float((s1.max(axis=0) - s1.min(axis=0)).max())}
    n_u = max(int(round(period * settings.record_hz)), 8)
    tu = t0 + np.arange(n_u) * (period / n_u)
    ax = np.column_stack([np.interp(tu, rt, rax[:, i]) for i in range(n + 1)])
    ay = np.column_stack([np.interp(tu, rt, ray[:, i]) for i in range(n + 1)])
    return peaks, ax, ay


def filtered_peak_g(prev, cur, nxt, settings, period: float) -> float:
    """Peak of the low-passed acceleration magnitude [g] of the middle one of three consecutive periods
    (``(ax, ay)`` each), filtered as one record with the zero-phase Butterworth of the settings."""
    n_u = cur[0].shape[0]
    fs = n_u / period
    ax = np.concatenate([prev[0], cur[0], nxt[0]], axis=0)
    ay = np.concatenate([prev[1], cur[1], nxt[1]], axis=0)
    if settings.filter_hz < 0.5 * fs:
        sos = butter(settings.filter_order, settings.filter_hz, fs=fs, output="sos")
        ax, ay = sosfiltfilt(sos, ax, axis=0), sosfiltfilt(sos, ay, axis=0)
    mid = slice(prev[0].shape[0], prev[0].shape[0] + n_u)
    return float(np.hypot(ax[mid], ay[mid]).max() / G0)


def window_summary(per_period: list[dict], filtered_g: list[float], percentile: float) -> dict:
    """The reported peaks of an unsettled or chaotic run: the ``percentile``-th percentile of each per-period
    peak over the window."""
    out = {k: float(np.percentile([p[k] for p in per_period], percentile)) for k in PEAK_KEYS}
    out["max_acceleration_g"] = float(np.percentile(filtered_g, percentile)) if filtered_g else None
    return out


__all__ = ["PEAK_KEYS", "filtered_peak_g", "period_peaks", "twin_perturbation", "window_summary"]
