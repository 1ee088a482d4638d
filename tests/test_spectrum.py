"""Tests of flipflow_opt.body.spectrum against closed-form references.

References: a sinusoid ``A·sin(2πft+φ)`` has a one-sided amplitude ``A`` at ``f``; linear interpolation
reproduces linear functions exactly and has error ``<= h²/8·max|x''|``; a chirp with a known
amplitude envelope has a known largest ``|x|`` near each envelope maximum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.body.spectrum import (
    Resonances,
    Spectrum,
    amplitude_spectrum,
    find_resonances,
    peak_amplitude_near,
    resample_uniform,
)

FS = 1000.0  # [Hz], Tang 2020 sect. III
T = 20.0  # [s]
BIN = 1.0 / T  # FFT bin width [Hz]


def _t(fs=FS, duration=T):
    return np.arange(int(round(duration * fs))) / fs


def _two_tone(f1, f2, a1=0.35, a2=1.0, noise=0.01, seed=1234):
    t = _t()
    rng = np.random.default_rng(seed)
    return (a1 * np.sin(2 * np.pi * f1 * t + 0.3) + a2 * np.sin(2 * np.pi * f2 * t + 1.1)
            + noise * rng.standard_normal(t.size))


# --------------------------------------------------------------------------------------------------
# amplitude_spectrum
# --------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("window, rtol", [("boxcar", 1e-6), ("blackman", 1e-3)])
def test_on_bin_sine_peak_equals_amplitude(window, rtol):
    a, f = 1.7, 13.4  # 13.4 Hz = bin 268 for T = 20 s
    x = a * np.sin(2 * np.pi * f * _t() + 0.4) + 0.2  # offset removed by detrend
    s = amplitude_spectrum(x, FS, window=window)
    assert isinstance(s, Spectrum)
    assert s.n_samples == x.size and s.fs_hz == FS and s.window == window
    assert s.freq_hz.shape == s.amplitude.shape == (x.size // 2 + 1,)
    assert s.bin_width_hz == pytest.approx(BIN, rel=1e-12)
    k = int(np.argmax(s.amplitude))
    assert s.freq_hz[k] == pytest.approx(f, abs=1e-9)
    assert s.amplitude[k] == pytest.approx(a, rel=rtol)
    # The periodic Blackman window spans ±2 bins: the on-bin peak is exact to round-off.
    assert s.amplitude[k] == pytest.approx(a, rel=1e-9)


def test_dc_and_nyquist_not_doubled():
    n = 1000
    t = np.arange(n) / FS
    x = 0.5 + 0.25 * np.cos(np.pi * FS * t)  # DC 0.5 and a Nyquist cosine 0.25·(-1)^n
    s = amplitude_spectrum(x, FS, window="boxcar", detrend=False)
    assert s.amplitude[0] == pytest.approx(0.5, rel=1e-12)
    assert s.freq_hz[-1] == pytest.approx(FS / 2)
    assert s.amplitude[-1] == pytest.approx(0.25, rel=1e-12)


def test_zero_padding_keeps_on_bin_amplitude_and_refines_grid():
    a, f = 0.9, 6.3
    x = a * np.sin(2 * np.pi * f * _t())
    s = amplitude_spectrum(x, FS, n_fft=4 * x.size)
    assert s.n_fft == 4 * x.size
    assert s.bin_width_hz == pytest.approx(BIN / 4)
    assert s.resolution_hz == pytest.approx(BIN)
    k = int(np.argmax(s.amplitude))
    assert s.freq_hz[k] == pytest.approx(f, abs=1e-9)
    assert s.amplitude[k] == pytest.approx(a, rel=1e-9)


def test_other_scipy_window_and_tuple_spec():
    a, f = 2.0, 10.0
    x = a * np.sin(2 * np.pi * f * _t())
    for w in ("hann", ("kaiser", 8.0)):
        s = amplitude_spectrum(x, FS, window=w)
        assert s.amplitude.max() == pytest.approx(a, rel=1e-3)


# --------------------------------------------------------------------------------------------------
# find_resonances
# --------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("f1, f2", [
    (6.3, 13.4),  # on-bin
    (6.32, 13.43),  # Tang 2020 Table 3 experiment values: 0.4 and 0.6 bin off
    (6.325, 13.425),  # half a bin off (worst scalloping)
    (6.31, 13.44),
])
def test_two_tone_blackman_resonances(f1, f2):
    a1, a2 = 0.35, 1.0
    s = amplitude_spectrum(_two_tone(f1, f2, a1, a2), FS, window="blackman")
    r = find_resonances(s, n=2, f_min_hz=1.0, f_max_hz=50.0)
    assert isinstance(r, Resonances) and len(r) == 2
    assert np.all(np.diff(r.freq_hz) > 0)
    assert np.all(np.abs(r.freq_hz - [f1, f2]) < BIN)  # within one FFT bin 1/T
    # Gaussian (log-parabolic) interpolation of the Blackman main lobe: sub-bin accuracy.
    assert np.all(np.abs(r.freq_hz - [f1, f2]) < 0.02 * BIN)
    np.testing.assert_allclose(r.amplitude, [a1, a2], rtol=0.02)


def test_resonances_ranked_by_prominence_and_band_limits():
    # Three tones: the weakest one is dropped for n = 2; a band keeps only one.
    t = _t()
    x = (0.35 * np.sin(2 * np.pi * 6.3 * t) + 1.0 * np.sin(2 * np.pi * 13.4 * t)
         + 0.05 * np.sin(2 * np.pi * 30.0 * t))
    s = amplitude_spectrum(x, FS)
    r = find_resonances(s, n=2)
    np.testing.assert_allclose(r.freq_hz, [6.3, 13.4], atol=0.02 * BIN)
    r1 = find_resonances(s, n=1, f_min_hz=10.0, f_max_hz=40.0)
    np.testing.assert_allclose(r1.freq_hz, [13.4], atol=0.02 * BIN)
    r3 = find_resonances(s, n=3)
    np.testing.assert_allclose(r3.amplitude, [0.35, 1.0, 0.05], rtol=1e-3)


def test_min_separation_merges_close_peaks():
    t = _t()
    x = 1.0 * np.sin(2 * np.pi * 13.0 * t) + 0.6 * np.sin(2 * np.pi * 13.6 * t)  # 12 bins apart
    s = amplitude_spectrum(x, FS)
    r = find_resonances(s, n=2, min_separation_hz=0.2)
    np.testing.assert_allclose(r.freq_hz, [13.0, 13.6], atol=0.02 * BIN)
    with pytest.raises(ParameterError) as exc:
        find_resonances(s, n=2, min_separation_hz=1.0)
    assert exc.value.field == "n"


# --------------------------------------------------------------------------------------------------
# resample_uniform
# --------------------------------------------------------------------------------------------------

def _nonuniform_t(seed=7, n=4000):
    rng = np.random.default_rng(seed)
    return 0.013 + np.cumsum(rng.uniform(0.5e-3, 1.5e-3, n))


def test_resample_linear_exact_and_grid():
    t = _nonuniform_t()
    x = 3.0 - 2.5 * t
    tu, xu = resample_uniform(t, x, fs_hz=FS)
    assert tu[0] == t[0]
    np.testing.assert_allclose(np.diff(tu), 1.0 / FS, rtol=0, atol=1e-12)
    assert tu[-1] <= t[-1] and t[-1] - tu[-1] < 1.0 / FS
    np.testing.assert_allclose(xu, 3.0 - 2.5 * tu, rtol=0, atol=1e-12)


def test_resample_sine_within_interpolation_bound():
    t = _nonuniform_t()
    a, f = 1.0, 13.4
    x = a * np.sin(2 * np.pi * f * t)
    tu, xu = resample_uniform(t, x, fs_hz=FS)
    h = np.max(np.diff(t))
    bound = h**2 / 8.0 * a * (2 * np.pi * f) ** 2  # linear-interpolation error bound
    err = np.max(np.abs(xu - a * np.sin(2 * np.pi * f * tu)))
    assert err <= bound + 1e-12
    assert err > 0.0  # it is an interpolation, not the exact function


def test_resample_exact_multiple_keeps_end_point():
    t = np.linspace(0.0, 1.0, 37)
    tu, xu = resample_uniform(t, t**2, fs_hz=100.0)
    assert tu.size == 101 and tu[-1] == pytest.approx(1.0, abs=1e-12)


# --------------------------------------------------------------------------------------------------
# peak_amplitude_near
# --------------------------------------------------------------------------------------------------

SWEEP_RATE = 1.0  # [Hz/s], inst. frequency f(t) = SWEEP_RATE·t
SIGMA_F = 0.5  # [Hz], envelope bump width in frequency
BUMPS = ((6.5, 0.35), (13.0, 1.0))  # (centre frequency [Hz], peak amplitude)


def _chirp():
    t = _t(duration=20.0)
    f_inst = SWEEP_RATE * t
    env = sum(a * np.exp(-0.5 * ((f_inst - fc) / SIGMA_F) ** 2) for fc, a in BUMPS)
    x = env * np.sin(np.pi * SWEEP_RATE * t**2 + 0.7)  # phase 2π∫f dt
    return t, x, f_inst


@pytest.mark.parametrize("k", [0, 1])
def test_peak_amplitude_near_chirp(k):
    t, x, f_inst = _chirp()
    fc, a = BUMPS[k]
    others = [b[0] for j, b in enumerate(BUMPS) if j != k]
    peak, t_peak = peak_amplitude_near(t, x, f_inst, fc, others_hz=others)
    # Envelope maximum at t_c = fc/SWEEP_RATE; a carrier crest lies within a quarter period 1/(4fc)
    # of it, sampled to within half a sample (phase error ≤ π·fc/FS).
    t_c = fc / SWEEP_RATE
    sigma_t = SIGMA_F / SWEEP_RATE
    dt_max = 1.0 / (4.0 * fc) + 1.0 / FS
    lower = a * math.exp(-0.5 * (dt_max / sigma_t) ** 2) * math.cos(math.pi * fc / FS)
    assert lower <= peak <= a * (1.0 + 1e-9)
    assert abs(t_peak - t_c) <= dt_max
    assert lower / a > 0.99  # the reference itself is tight


def test_peak_amplitude_near_others_excludes_neighbour_and_callable_freq():
    t, x, f_inst = _chirp()
    # A ±100 % band around 6.5 Hz reaches the 13 Hz bump (amplitude 1) unless 13 Hz is listed.
    peak_all, t_all = peak_amplitude_near(t, x, lambda tt: SWEEP_RATE * tt, 6.5, rel_band=1.0)
    assert peak_all > 0.99 and abs(t_all - 13.0) < 0.1
    peak, t_peak = peak_amplitude_near(t, x, f_inst, 6.5, others_hz=(13.0,), rel_band=1.0)
    assert peak <= 0.35 * (1 + 1e-9) and abs(t_peak - 6.5) < 0.1


# --------------------------------------------------------------------------------------------------
# Bad inputs
# --------------------------------------------------------------------------------------------------

def _field(excinfo):
    return excinfo.value.field


def test_bad_inputs_resample():
    t = np.array([0.0, 0.001, 0.0005, 0.002])
    with pytest.raises(ParameterError) as e:
        resample_uniform(t, np.zeros(4))
    assert _field(e) == "t_s" and "increasing" in str(e.value)
    for fs in (0.0, -1.0, float("nan")):
        with pytest.raises(ParameterError) as e:
            resample_uniform([0.0, 1.0], [0.0, 1.0], fs_hz=fs)
        assert _field(e) == "fs_hz"
    with pytest.raises(ParameterError) as e:
        resample_uniform([0.0, 1.0, 2.0], [0.0, 1.0])
    assert _field(e) == "signal" and "length" in str(e.value)


def test_bad_inputs_spectrum():
    x = np.sin(np.arange(100.0))
    with pytest.raises(ParameterError) as e:
        amplitude_spectrum(x, fs_hz=0.0)
    assert _field(e) == "fs_hz"
    with pytest.raises(ParameterError) as e:
        amplitude_spectrum(x, window="no-such-window")
    assert _field(e) == "window"
    with pytest.raises(ParameterError) as e:
        amplitude_spectrum(x, n_fft=50)
    assert _field(e) == "n_fft"
    with pytest.raises(ParameterError) as e:
        amplitude_spectrum(x, detrend="quadratic")
    assert _field(e) == "detrend"
    with pytest.raises(ParameterError) as e:
        amplitude_spectrum(np.ones((10, 2)))
    assert _field(e) == "signal"


def test_too_many_peaks_requested():
    x = np.sin(2 * np.pi * 13.4 * _t())
    s = amplitude_spectrum(x, FS)
    with pytest.raises(ParameterError) as e:
        find_resonances(s, n=2)
    assert _field(e) == "n" and "n = 2" in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(ParameterError) as e:
        find_resonances(s, n=1, f_min_hz=20.0, f_max_hz=10.0)
    assert _field(e) == "f_max_hz"
    with pytest.raises(ParameterError) as e:
        find_resonances(s, n=0)
    assert _field(e) == "n"


def test_peak_near_bad_inputs():
    t, x, f_inst = _chirp()
    with pytest.raises(ParameterError) as e:  # 40 Hz is never reached by the 0–20 Hz sweep
        peak_amplitude_near(t, x, f_inst, 40.0)
    assert _field(e) == "resonance_hz" and "40.0" in str(e.value)
    with pytest.raises(ParameterError) as e:
        peak_amplitude_near(t, x[:-1], f_inst, 6.5)
    assert _field(e) == "signal"
    with pytest.raises(ParameterError) as e:
        peak_amplitude_near(t, x, f_inst[:-1], 6.5)
    assert _field(e) == "inst_freq_hz"
    with pytest.raises(ParameterError) as e:
        peak_amplitude_near(t[::-1], x, f_inst, 6.5)
    assert _field(e) == "t_s"
    with pytest.raises(ParameterError) as e:
        peak_amplitude_near(t, x, f_inst, 6.5, rel_band=0.0)
    assert _field(e) == "rel_band"
    with pytest.raises(ParameterError) as e:
        peak_amplitude_near(t, x, f_inst, 6.5, others_hz=(6.5,))
    assert _field(e) == "others_hz"
