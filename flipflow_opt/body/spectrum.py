"""Amplitude spectra and resonance read-out of measured or simulated accelerations.

Mirrors the measurement chain of Tang 2020, sect. III: accelerations sampled at 1 kHz, a
Blackman-windowed FFT, and two resonances with their acceleration amplitudes read off (Table 3).

- :func:`resample_uniform` puts a (possibly non-uniformly sampled, e.g. adaptive-step ODE) signal on
  a uniform grid by linear interpolation;
- :func:`amplitude_spectrum` is the one-sided amplitude spectrum, corrected by the window's coherent
  gain so that a stationary sinusoid of amplitude ``A`` on a bin shows a peak ``A``;
- :func:`find_resonances` picks the ``n`` most prominent peaks and refines each by parabolic
  interpolation of the log-amplitude (Gaussian interpolation, sub-bin accuracy);
- :func:`peak_amplitude_near` is the largest time-domain ``|signal|`` while a start-up sweep passes
  near one resonance.

All functions are pure; bad arguments raise :class:`~flipflow_opt._validation.ParameterError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.signal

from flipflow_opt._validation import (
    ParameterError,
    check_int_range,
    check_nonnegative,
    check_positive,
    check_range,
)

__all__ = [
    "Resonances",
    "Spectrum",
    "amplitude_spectrum",
    "find_resonances",
    "peak_amplitude_near",
    "resample_uniform",
]

_DETREND_TYPES = {"none": None, "constant": "constant", "linear": "linear"}


def _detrend_type(detrend) -> str | None:
    if detrend is None or isinstance(detrend, (bool, np.bool_)):
        return "constant" if detrend else None
    if isinstance(detrend, str) and detrend.lower() in _DETREND_TYPES:
        return _DETREND_TYPES[detrend.lower()]
    raise ParameterError("detrend", detrend, "True, False, 'constant' or 'linear'")


def _as_1d_finite(field: str, values, min_len: int = 1) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field, values, "a 1-D array of finite real numbers") from None
    if arr.ndim != 1:
        raise ParameterError(field, f"array of shape {arr.shape}", "a 1-D array")
    if arr.size < min_len:
        raise ParameterError(field, f"array of length {arr.size}", f"at least {min_len} samples")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(field, f"array with {int(np.sum(~np.isfinite(arr)))} non-finite entries",
                             "finite real numbers only")
    return arr


def _check_increasing(field: str, t: np.ndarray) -> None:
    dt = np.diff(t)
    if np.any(dt <= 0.0):
        i = int(np.argmax(dt <= 0.0))
        raise ParameterError(field, f"array with t[{i + 1}] = {t[i + 1]!r} <= t[{i}] = {t[i]!r}",
                             "strictly increasing")


def _readonly(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, dtype=float, copy=True)
    arr.flags.writeable = False
    return arr


# --------------------------------------------------------------------------------------------------
# Resampling
# --------------------------------------------------------------------------------------------------

def resample_uniform(t_s, signal, fs_hz: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    """Linearly interpolate a sampled signal onto a uniform time grid.

    Parameters
    ----------
    t_s : array_like, shape (m,)
        Sample times [s], strictly increasing, ``m >= 2``.
    signal : array_like, shape (m,)
        Signal values at ``t_s`` [any unit].
    fs_hz : float
        Output sampling frequency [Hz] (> 0); default 1000 Hz as in Tang 2020, sect. III.

    Returns
    -------
    t_uniform : ndarray, shape (k,)
        ``t_s[0] + i/fs_hz`` for ``i = 0..k-1``, the last point not beyond ``t_s[-1]`` [s].
    signal_uniform : ndarray, shape (k,)
        ``numpy.interp(t_uniform, t_s, signal)`` [unit of ``signal``].
    """
    fs = check_positive("fs_hz", fs_hz)
    t = _as_1d_finite("t_s", t_s, min_len=2)
    x = _as_1d_finite("signal", signal)
    if x.shape != t.shape:
        raise ParameterError("signal", f"array of length {x.size}", f"the same length as t_s ({t.size})")
    _check_increasing("t_s", t)
    duration = t[-1] - t[0]
    # The tiny relative slack keeps the end point when the duration is an exact multiple of 1/fs.
    k = int(math.floor(duration * fs * (1.0 + 1e-12) + 1e-9)) + 1
    t_u = t[0] + np.arange(k) / fs
    t_u = np.minimum(t_u, t[-1])  # guard the last point against round-off past the end
    return t_u, np.interp(t_u, t, x)


# --------------------------------------------------------------------------------------------------
# Amplitude spectrum
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Spectrum:
    """One-sided, coherent-gain-corrected amplitude spectrum.

    Attributes
    ----------
    freq_hz : ndarray, shape (n_fft//2 + 1,)
        Bin frequencies [Hz], ``0 .. fs_hz/2``.
    amplitude : ndarray, shape (n_fft//2 + 1,)
        Amplitude [unit of the signal]: a stationary sinusoid of amplitude ``A`` on bin ``k`` gives
        ``amplitude[k] = A``; the DC entry is the (windowed) mean.
    fs_hz : float
        Sampling frequency [Hz].
    window : str or tuple
        Window specification passed to :func:`scipy.signal.get_window`.
    n_samples : int
        Number of signal samples (window length).
    n_fft : int or None
        FFT length (``None`` means ``n_samples``, i.e. no zero padding).
    """

    freq_hz: np.ndarray
    amplitude: np.ndarray
    fs_hz: float
    window: str | tuple
    n_samples: int
    n_fft: int | None = None

    @property
    def bin_width_hz(self) -> float:
        """Bin spacing ``fs_hz / n_fft`` [Hz]."""
        return self.fs_hz / (self.n_fft if self.n_fft is not None else self.n_samples)

    @property
    def resolution_hz(self) -> float:
        """Rayleigh resolution ``fs_hz / n_samples = 1/T`` [Hz] (independent of zero padding)."""
        return self.fs_hz / self.n_samples


def amplitude_spectrum(signal, fs_hz: float = 1000.0, window: str | tuple = "blackman",
                       detrend: bool | str = True, n_fft: int | None = None) -> Spectrum:
    """One-sided amplitude spectrum of a uniformly sampled signal (Tang 2020, sect. III).

    ``amplitude[k] = 2·|X_k| / Σw`` with ``X = rfft(w·x, n_fft)`` and ``w`` the periodic (DFT-even)
    window from :func:`scipy.signal.get_window`; DC and (for even ``n_fft``) Nyquist bins are not
    doubled. Dividing by the coherent gain ``Σw`` makes a sinusoid of amplitude ``A`` whose frequency
    lies on a bin read ``A`` (exactly for Blackman away from DC/Nyquist, since the periodic Blackman
    window's DFT spans only ±2 bins); off-bin it reads low by the window's scalloping loss, which
    :func:`find_resonances` corrects by interpolation.

    Parameters
    ----------
    signal : array_like, shape (n,)
        Uniformly sampled signal, ``n >= 4`` [any unit, e.g. m/s² or g].
    fs_hz : float
        Sampling frequency [Hz] (> 0).
    window : str or tuple
        Any :func:`scipy.signal.get_window` specification (``"blackman"``, ``"boxcar"``, ``"hann"``,
        ``("kaiser", 8.0)``, ...).
    detrend : bool or {"constant", "linear"}
        Remove the mean (``True``/``"constant"``) or a least-squares line (``"linear"``) before
        windowing; ``False`` keeps the signal as is.
    n_fft : int, optional
        FFT length for zero padding (``>= n``); default ``n``.

    Returns
    -------
    Spectrum
    """
    fs = check_positive("fs_hz", fs_hz)
    x = _as_1d_finite("signal", signal, min_len=4)
    n = x.size
    dtype = _detrend_type(detrend)
    if dtype is not None:
        x = scipy.signal.detrend(x, type=dtype)
    if n_fft is None:
        nfft = n
    else:
        nfft = check_int_range("n_fft", n_fft, n, 2**31 - 1)
    try:
        w = scipy.signal.get_window(window, n, fftbins=True)
    except (ValueError, TypeError) as exc:
        raise ParameterError("window", window, f"a scipy.signal.get_window specification ({exc})") from None
    w = np.asarray(w, dtype=float)
    gain = float(np.sum(w))
    if not gain > 0.0:
        raise ParameterError("window", window, "a window with a positive sum (coherent gain)")
    spec = np.abs(np.fft.rfft(w * x, n=nfft)) / gain
    spec[1:] *= 2.0
    if nfft % 2 == 0:
        spec[-1] /= 2.0  # Nyquist bin is not mirrored
    freq = np.fft.rfftfreq(nfft, d=1.0 / fs)
    return Spectrum(freq_hz=_readonly(freq), amplitude=_readonly(spec), fs_hz=fs, window=window,
                    n_samples=n, n_fft=None if n_fft is None else nfft)


# --------------------------------------------------------------------------------------------------
# Resonance peaks
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Resonances:
    """Resonance peaks of a spectrum, ascending in frequency.

    Attributes
    ----------
    freq_hz : ndarray, shape (n,)
        Interpolated peak frequencies [Hz].
    amplitude : ndarray, shape (n,)
        Interpolated peak amplitudes [unit of the spectrum].
    """

    freq_hz: np.ndarray
    amplitude: np.ndarray

    def __len__(self) -> int:
        return int(self.freq_hz.size)


def _log_parabola(a_m: float, a_0: float, a_p: float) -> tuple[float, float]:
    """Vertex of the parabola through ``ln a`` at bins -1, 0, +1: (offset [bins], amplitude)."""
    tiny = np.finfo(float).tiny
    lm, l0, lp = (math.log(max(v, tiny)) for v in (a_m, a_0, a_p))
    denom = lm - 2.0 * l0 + lp
    if denom >= 0.0:  # flat or not a strict maximum: keep the bin
        return 0.0, a_0
    p = 0.5 * (lm - lp) / denom
    p = min(max(p, -0.5), 0.5)
    return p, math.exp(l0 - 0.25 * (lm - lp) * p)


def find_resonances(spectrum: Spectrum, n: int = 2, f_min_hz: float | None = None,
                    f_max_hz: float | None = None, min_separation_hz: float = 1.0,
                    min_rel_prominence: float = 0.01) -> Resonances:
    """The ``n`` most prominent spectral peaks in ``[f_min_hz, f_max_hz]``, sub-bin refined.

    Peaks are found with :func:`scipy.signal.find_peaks` (``distance`` from ``min_separation_hz``)
    and ranked by prominence; the ``n`` best are each refined by a parabola through the
    log-amplitude of the peak bin and its two neighbours (exact for a Gaussian lobe, a close model of
    the Blackman main lobe), giving frequency and amplitude with sub-bin accuracy.
    For a Blackman window the residual error is < 0.01 bin in frequency and ≈ 1 % in amplitude
    (at half-bin offset); with ``"boxcar"`` off-bin tones are biased (up to ~0.15 bin, ~27 %
    amplitude), so use a tapered window when the tone is not on a bin.

    Parameters
    ----------
    spectrum : Spectrum
        From :func:`amplitude_spectrum`.
    n : int
        Number of peaks (>= 1); default 2 (the two resonances of Tang 2020, Table 3).
    f_min_hz, f_max_hz : float, optional
        Search band [Hz]; default the whole spectrum. Peaks at the band edges are not counted.
    min_separation_hz : float
        Minimum distance between peaks [Hz] (>= 0).
    min_rel_prominence : float
        Peaks with a prominence below ``min_rel_prominence`` × the largest amplitude in the band are
        ignored (in [0, 1)); this keeps round-off ripple and far side lobes from counting as peaks.

    Returns
    -------
    Resonances
        Frequencies [Hz] ascending and their amplitudes.

    Raises
    ------
    ParameterError
        Bad arguments, or fewer than ``n`` peaks in the band (``field == "n"``).
    """
    if not isinstance(spectrum, Spectrum):
        raise ParameterError("spectrum", type(spectrum).__name__, "a Spectrum from amplitude_spectrum")
    n = check_int_range("n", n, 1, 10**9)
    sep = check_nonnegative("min_separation_hz", min_separation_hz)
    rel_prom = check_range("min_rel_prominence", min_rel_prominence, 0.0, 1.0, high_open=True)
    freq = np.asarray(spectrum.freq_hz, dtype=float)
    amp = np.asarray(spectrum.amplitude, dtype=float)
    lo = freq[0] if f_min_hz is None else check_nonnegative("f_min_hz", f_min_hz)
    hi = freq[-1] if f_max_hz is None else check_positive("f_max_hz", f_max_hz)
    if f_min_hz is not None and f_max_hz is not None and not lo < hi:
        raise ParameterError("f_max_hz", f_max_hz, f"> f_min_hz ({f_min_hz})")
    idx = np.flatnonzero((freq >= lo) & (freq <= hi))
    if idx.size < 3:
        raise ParameterError("f_max_hz" if f_max_hz is not None else "f_min_hz",
                             f_max_hz if f_max_hz is not None else f_min_hz,
                             f"a band [f_min_hz, f_max_hz] holding at least 3 bins "
                             f"(bin width {spectrum.bin_width_hz:g} Hz)")
    i0 = int(idx[0])
    band = amp[i0:int(idx[-1]) + 1]
    df = spectrum.bin_width_hz
    distance = max(1, int(math.ceil(sep / df - 1e-9)))
    floor = rel_prom * float(np.max(band))
    peaks, props = scipy.signal.find_peaks(band, distance=distance, prominence=0.0)
    prom = props["prominences"]
    keep = prom > floor if floor > 0.0 else prom > 0.0
    peaks, prom = peaks[keep], prom[keep]
    if peaks.size < n:
        raise ParameterError("n", n, f"<= the number of peaks found in [{lo:g}, {hi:g}] Hz "
                                     f"({peaks.size}, prominence > {rel_prom:g} x max amplitude)")
    best = np.sort(peaks[np.argsort(prom, kind="stable")[::-1][:n]]) + i0
    f_out = np.empty(n)
    a_out = np.empty(n)
    for j, k in enumerate(best):
        p, a = _log_parabola(amp[k - 1], amp[k], amp[k + 1])
        f_out[j] = freq[k] + p * df
        a_out[j] = a
    order = np.argsort(f_out)
    return Resonances(freq_hz=_readonly(f_out[order]), amplitude=_readonly(a_out[order]))


# --------------------------------------------------------------------------------------------------
# Time-domain peak near a resonance
# --------------------------------------------------------------------------------------------------

def peak_amplitude_near(t_s, signal, inst_freq_hz: Callable | np.ndarray, resonance_hz: float,
                        others_hz: Sequence[float] = (), rel_band: float = 0.25) -> tuple[float, float]:
    """Largest ``|signal|`` while the excitation frequency is near one resonance.

    The window is the set of samples where the instantaneous excitation frequency ``f(t)`` satisfies
    ``|f - resonance_hz| <= rel_band·resonance_hz`` and ``|f - resonance_hz| < |f - f_o|`` for every
    ``f_o`` in ``others_hz``: the "largest time-domain acceleration amplitude near each resonance" of
    a start-up sweep (Tang 2020, sect. III, Table 3).

    Parameters
    ----------
    t_s : array_like, shape (m,)
        Sample times [s], strictly increasing.
    signal : array_like, shape (m,)
        Response, e.g. acceleration [m/s² or g].
    inst_freq_hz : array_like, shape (m,), or callable
        Instantaneous excitation frequency [Hz] at ``t_s``, or a function ``f(t_s) -> array``.
    resonance_hz : float
        Resonance of interest [Hz] (> 0).
    others_hz : sequence of float
        Other resonances [Hz] (> 0, different from ``resonance_hz``) whose neighbourhood is excluded.
    rel_band : float
        Half-width of the band relative to ``resonance_hz`` (in (0, 1]).

    Returns
    -------
    peak_abs_value : float
        ``max |signal|`` over the window [unit of ``signal``].
    time_of_peak_s : float
        Time of that sample [s].
    """
    t = _as_1d_finite("t_s", t_s)
    x = _as_1d_finite("signal", signal)
    if x.shape != t.shape:
        raise ParameterError("signal", f"array of length {x.size}", f"the same length as t_s ({t.size})")
    if t.size > 1:
        _check_increasing("t_s", t)
    f_res = check_positive("resonance_hz", resonance_hz)
    band = check_range("rel_band", rel_band, 0.0, 1.0, low_open=True)
    f_inst = inst_freq_hz(t) if callable(inst_freq_hz) else inst_freq_hz
    f_inst = np.broadcast_to(np.asarray(f_inst, dtype=float), t.shape) if np.ndim(f_inst) == 0 else f_inst
    f_inst = _as_1d_finite("inst_freq_hz", f_inst)
    if f_inst.shape != t.shape:
        raise ParameterError("inst_freq_hz", f"array of length {f_inst.size}",
                             f"the same length as t_s ({t.size})")
    others = np.atleast_1d(np.asarray(others_hz, dtype=float)) if np.size(others_hz) else np.empty(0)
    if others.ndim != 1 or not np.all(np.isfinite(others)) or np.any(others <= 0.0):
        raise ParameterError("others_hz", others_hz, "a sequence of finite frequencies > 0")
    if np.any(others == f_res):
        raise ParameterError("others_hz", others_hz, f"frequencies different from resonance_hz ({f_res})")
    dist = np.abs(f_inst - f_res)
    mask = dist <= band * f_res
    for f_o in others:
        mask &= dist < np.abs(f_inst - f_o)
    if not np.any(mask):
        raise ParameterError(
            "resonance_hz", resonance_hz,
            f"a frequency whose band ±{band:g}·resonance_hz (closer to it than to others_hz) is visited "
            f"by inst_freq_hz (range [{f_inst.min():g}, {f_inst.max():g}] Hz)")
    sel = np.flatnonzero(mask)
    i = int(sel[np.argmax(np.abs(x[sel]))])
    return float(abs(x[i])), float(t[i])
