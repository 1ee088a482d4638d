"""Resonances and peak amplitudes of a start-up or shut-down sweep (Tang 2020, sect. III, Table 3).

The rig sampled at 1 kHz and took a Blackman-windowed FFT; the resonance frequencies are the peaks
of the acceleration spectrum and the acceleration amplitudes are the largest time-domain values while
the excitation frequency passes near each resonance.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from flipflow_opt._validation import ParameterError, check_int_range
from flipflow_opt.body.spectrum import Spectrum, amplitude_spectrum, find_resonances, peak_amplitude_near


def _fs(df: pd.DataFrame) -> float:
    t = df["t_s"].to_numpy()
    dt = np.diff(t)
    if t.size < 3 or not np.allclose(dt, dt[0], rtol=1e-9, atol=1e-12):
        raise ParameterError("df.t_s", "non-uniform time column", "uniformly sampled (use simulate_sweep's sample_hz)")
    return 1.0 / dt[0]


def sweep_spectrum(df: pd.DataFrame, column: str = "ax1_g", window: str = "blackman") -> Spectrum:
    """Amplitude spectrum of one column of a sweep DataFrame (uniformly sampled)."""
    if column not in df.columns:
        raise ParameterError("column", column, f"one of {list(df.columns)}")
    return amplitude_spectrum(df[column].to_numpy(), fs_hz=_fs(df), window=window)


def analyse_sweep(df: pd.DataFrame, *, n_resonances: int = 2, direction: str = "x", f_min_hz: float = 2.0,
                  f_max_hz: float | None = None, rel_band: float = 0.25,
                  window: str = "blackman") -> pd.DataFrame:
    """Resonances of a sweep and the frames' peak responses near each.

    The resonance frequencies are the ``n_resonances`` most prominent peaks of the fixed frame's
    acceleration spectrum in ``[f_min_hz, f_max_hz]``; the floating frame's spectrum peaks are
    reported beside them. Near each resonance (instantaneous excitation frequency within
    ``±rel_band`` of it and closer to it than to the other resonances) the largest absolute
    accelerations [g] and displacements [m] of both frames are reported with their times.

    Returns a DataFrame with one row per resonance: ``resonance, freq_hz, freq_floating_hz,
    acc_fixed_g, acc_floating_g, t_acc_fixed_s, t_acc_floating_s, disp_fixed_m, disp_floating_m,
    spectrum_fixed_g, spectrum_floating_g``.
    """
    check_int_range("n_resonances", n_resonances, 1, 10)
    if direction not in ("x", "y"):
        raise ParameterError("direction", direction, "'x' or 'y'")
    a = "ax" if direction == "x" else "ay"
    d = "x" if direction == "x" else "y"
    s1 = sweep_spectrum(df, f"{a}1_g", window)
    s2 = sweep_spectrum(df, f"{a}2_g", window)
    fmax = f_max_hz if f_max_hz is not None else float(df["freq_hz"].max())
    r1 = find_resonances(s1, n_resonances, f_min_hz, fmax)
    r2 = find_resonances(s2, n_resonances, f_min_hz, fmax)
    t = df["t_s"].to_numpy()
    finst = df["freq_hz"].to_numpy()
    rows = []
    for i, fr in enumerate(r1.freq_hz):
        others = [f for j, f in enumerate(r1.freq_hz) if j != i]
        row = {"resonance": i + 1, "freq_hz": float(fr), "freq_floating_hz": float(r2.freq_hz[i]),
               "spectrum_fixed_g": float(r1.amplitude[i]), "spectrum_floating_g": float(r2.amplitude[i])}
        for frame, name in ((1, "fixed"), (2, "floating")):
            acc, t_acc = peak_amplitude_near(t, df[f"{a}{frame}_g"].to_numpy(), finst, fr, others, rel_band)
            disp, _ = peak_amplitude_near(t, df[f"{d}{frame}_m"].to_numpy(), finst, fr, others, rel_band)
            row[f"acc_{name}_g"] = acc
            row[f"t_acc_{name}_s"] = t_acc
            row[f"disp_{name}_m"] = disp
        rows.append(row)
    return pd.DataFrame(rows)
