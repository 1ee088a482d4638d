"""Tests of the fractional shear spring (Tang 2020, eqs 3-20) against independent references.

References used: closed-form values of the Oustaloup approximation (H(0) = ωb^β, H(∞) = ωh^β,
|H(i·sqrt(ωb·ωh))| = (ωb·ωh)^(β/2)), eqs 8-9 re-typed here, scipy.signal.freqs_zpk / residue for the
rational function, numpy's principal complex power for (iω)^β, and synthetic data for the fit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from flipflow_opt._validation import ParameterError
from flipflow_opt.body.fractional import (
    FractionalFit,
    FractionalSpring,
    OustaloupApproximation,
    fit_fractional_spring,
)
from flipflow_opt.body.springs import GeneralizedMaxwellSpring

BETAS = (0.05, 0.2, 0.5, 0.8, 0.95)
ORDERS = (1, 3, 5, 10)
BANDS = ((0.01, 1000.0), (1.0, 10.0), (1e-3, 1e3))  # 5, 1 and 6 decades


def _rel(a, b):
    a = np.asarray(a)
    b = np.asarray(b)
    return np.max(np.abs(a - b) / np.abs(b))


# --------------------------------------------------------------------------------------------------
# Oustaloup approximation
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", BETAS)
@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("band", BANDS)
def test_oustaloup_exact_values(beta, order, band):
    spring = FractionalSpring(K0=1.0e4, C=300.0, beta=beta, band_hz=band, order=order)
    h = spring.oustaloup()
    wb, wh = 2 * math.pi * band[0], 2 * math.pi * band[1]
    tol = 1e-10
    assert abs(h.evaluate(0.0) / wb**beta - 1) < tol
    assert abs(h.evaluate(1e30) / wh**beta - 1) < tol
    assert abs(h.evaluate(np.inf) / wh**beta - 1) < tol
    assert abs(h.gain / wh**beta - 1) < tol
    wu = math.sqrt(wb * wh)
    assert abs(abs(h.evaluate(1j * wu)) / (wb * wh) ** (beta / 2) - 1) < tol
    # static and high-frequency stiffness of the rational form
    assert abs(spring.static_stiffness / (1.0e4 + 300.0 * wb**beta) - 1) < tol
    assert abs(spring.complex_stiffness(0.0) / spring.static_stiffness - 1) < tol
    assert abs(spring.high_frequency_stiffness / (1.0e4 + 300.0 * wh**beta) - 1) < tol


@pytest.mark.parametrize("beta", (0.3, 0.7))
@pytest.mark.parametrize("order", (2, 5))
def test_oustaloup_corner_frequencies_eqs_8_9(beta, order):
    band = (0.05, 500.0)
    h = FractionalSpring(K0=0.0, C=1.0, beta=beta, band_hz=band, order=order).oustaloup()
    wb, wh = 2 * math.pi * band[0], 2 * math.pi * band[1]
    n = order
    zeros = [wb * (wh / wb) ** ((i + n + 0.5 * (1 - beta)) / (2 * n + 1)) for i in range(-n, n + 1)]
    poles = [wb * (wh / wb) ** ((i + n + 0.5 * (1 + beta)) / (2 * n + 1)) for i in range(-n, n + 1)]
    assert h.n_pairs == 2 * n + 1
    np.testing.assert_allclose(h.zeros_rad_s, zeros, rtol=1e-12)
    np.testing.assert_allclose(h.poles_rad_s, poles, rtol=1e-12)
    # interlacing: z_0 < p_0 < z_1 < p_1 < ...
    merged = np.empty(2 * h.n_pairs)
    merged[0::2] = h.zeros_rad_s
    merged[1::2] = h.poles_rad_s
    assert np.all(np.diff(merged) > 0)
    # evaluate() against scipy's zpk frequency response (zeros/poles at s = -corner)
    w = np.logspace(-3, 5, 50)
    _, ref = signal.freqs_zpk(-h.zeros_rad_s, -h.poles_rad_s, h.gain, worN=w)
    assert _rel(h.evaluate(1j * w), ref) < 1e-12
    # vectorised, shape preserved
    s = (1j * w).reshape(5, 10)
    assert h.evaluate(s).shape == (5, 10)
    # read-only storage
    with pytest.raises(ValueError):
        h.zeros_rad_s[0] = 1.0


SLOPE_CASES = [((0.01, 1000.0), 4), ((0.01, 1000.0), 5), ((1e-3, 1e3), 10), ((0.1, 1e3), 4), ((1.0, 1e4), 8)]


@pytest.mark.parametrize("beta", (0.1, 0.3, 0.5, 0.7, 0.9))
@pytest.mark.parametrize("band,order", SLOPE_CASES)
def test_oustaloup_in_band_slope(beta, band, order):
    h = FractionalSpring(K0=0.0, C=1.0, beta=beta, band_hz=band, order=order).oustaloup()
    wu = 2 * math.pi * math.sqrt(band[0] * band[1])
    w1, w2 = wu / math.sqrt(10.0), wu * math.sqrt(10.0)  # one decade, symmetric about the centre
    slope_db_per_decade = 20 * np.log10(abs(h.evaluate(1j * w2)) / abs(h.evaluate(1j * w1)))
    assert abs(slope_db_per_decade - 20 * beta) < 0.2


# With a 4-decade band the centre is only 2 decades from the band edges and the phase at the centre falls
# short of 90β by ~1.02° for β = 0.9, independently of N (1.0206° at N=4, 1.031° at N=20): a finite-band
# effect of the Oustaloup construction (see the next test). So the 1° check uses β <= 0.8 for 4 decades.
PHASE_CASES = [(band, order, beta) for band, order in SLOPE_CASES for beta in (0.1, 0.3, 0.5, 0.7, 0.8, 0.9)
               if not (math.log10(band[1] / band[0]) < 5 and beta > 0.8)]


@pytest.mark.parametrize("band,order,beta", PHASE_CASES)
def test_oustaloup_centre_phase(band, order, beta):
    h = FractionalSpring(K0=0.0, C=1.0, beta=beta, band_hz=band, order=order).oustaloup()
    wu = 2 * math.pi * math.sqrt(band[0] * band[1])
    phase_deg = np.degrees(np.angle(h.evaluate(1j * wu)))
    assert abs(phase_deg - 90 * beta) < 1.0


def test_oustaloup_centre_phase_deficit_is_a_band_effect():
    # The centre-phase deficit at beta = 0.9 shrinks with the band width, not with N.
    beta = 0.9
    deficits = {}
    for decades in (4, 5, 6):
        for order in (4, 20):
            h = FractionalSpring(K0=0.0, C=1.0, beta=beta, band_hz=(1.0, 10.0**decades), order=order).oustaloup()
            wu = 2 * math.pi * 10.0 ** (decades / 2)
            deficits[decades, order] = 90 * beta - np.degrees(np.angle(h.evaluate(1j * wu)))
    assert 1.0 < deficits[4, 4] < 1.1 and 1.0 < deficits[4, 20] < 1.1
    assert deficits[5, 4] < 0.4 and deficits[6, 20] < 0.15
    assert all(d > 0 for d in deficits.values())


# --------------------------------------------------------------------------------------------------
# Rational vs exact
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", (0.1, 0.3, 0.5, 0.7, 0.9))
@pytest.mark.parametrize("K0", (0.0, 2.0e4))
def test_rational_vs_exact_in_band(beta, K0):
    band = (0.01, 1000.0)  # 5 decades
    spring = FractionalSpring(K0=K0, C=500.0, beta=beta, band_hz=band, order=5)
    fc = math.sqrt(band[0] * band[1])
    f = np.logspace(math.log10(fc) - 1, math.log10(fc) + 1, 201)  # inner two decades
    g_rat = spring.complex_stiffness(f)
    g_ex = spring.exact_stiffness(f)
    assert np.max(np.abs(np.abs(g_rat) / np.abs(g_ex) - 1)) < 0.02  # within 2 % in magnitude
    assert np.max(np.abs(np.degrees(np.angle(g_rat) - np.angle(g_ex)))) < 2.0  # within 2° in phase


def test_exact_stiffness_against_complex_power():
    spring = FractionalSpring(K0=1.5e4, C=800.0, beta=0.37)
    f = np.array([-20.0, -0.3, 0.0, 0.01, 1.0, 13.0, 250.0])
    w = 2 * np.pi * f
    ref = 1.5e4 + 800.0 * (1j * w + 0j) ** 0.37  # numpy principal branch
    np.testing.assert_allclose(spring.exact_stiffness(f), ref, rtol=1e-13, atol=1e-9)
    assert spring.exact_stiffness(f).shape == f.shape
    assert spring.complex_stiffness(f.reshape(7, 1)).shape == (7, 1)
    assert np.ndim(spring.complex_stiffness(5.0)) == 0


def test_mixin_damping_and_loss_factor():
    spring = FractionalSpring(K0=2e4, C=600.0, beta=0.5)
    f = np.array([1.0, 10.0, 13.0])
    g = spring.complex_stiffness(f)
    np.testing.assert_allclose(spring.equivalent_damping(f), g.imag / (2 * np.pi * f), rtol=1e-14)
    np.testing.assert_allclose(spring.loss_factor(f), g.imag / g.real, rtol=1e-14)
    assert np.all(spring.equivalent_damping(f) > 0)


# --------------------------------------------------------------------------------------------------
# Generalized Maxwell realisation
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", BETAS)
@pytest.mark.parametrize("order", (1, 2, 5, 10))
@pytest.mark.parametrize("band", BANDS)
def test_maxwell_cells_match_rational_form(beta, order, band):
    spring = FractionalSpring(K0=3.0e4, C=1.2e3, beta=beta, band_hz=band, order=order)
    gm = spring.maxwell_cells()
    assert isinstance(gm, GeneralizedMaxwellSpring)
    assert gm.n_cells == 2 * order + 1
    assert all(k > 0 for k in gm.k_i) and all(r > 0 for r in gm.r_i)
    assert abs(gm.static_stiffness / spring.static_stiffness - 1) < 1e-12
    assert abs(gm.high_frequency_stiffness / spring.high_frequency_stiffness - 1) < 1e-10
    np.testing.assert_allclose(np.sort(1.0 / gm.tau_i), spring.oustaloup().poles_rad_s, rtol=1e-12)
    f = np.logspace(math.log10(band[0]) - 2, math.log10(band[1]) + 2, 300)  # band and beyond
    assert _rel(gm.complex_stiffness(f), spring.complex_stiffness(f)) < 1e-10


def test_maxwell_cells_zero_K0_and_against_scipy_residue():
    spring = FractionalSpring(K0=0.0, C=250.0, beta=0.6, band_hz=(0.1, 100.0), order=2)
    h = spring.oustaloup()
    num = h.gain * np.poly(-h.zeros_rad_s)
    den = np.poly(-h.poles_rad_s)
    r, p, k = signal.residue(num, den)
    order_ = np.argsort(np.abs(p))  # poles at -p_i, ascending in p_i
    _, res = h.partial_fractions()
    np.testing.assert_allclose(res, r[order_].real, rtol=1e-7)
    assert abs(k[0] / h.gain - 1) < 1e-12
    assert np.all(res < 0)
    gm = spring.maxwell_cells()
    np.testing.assert_allclose(gm.k_i, -250.0 * res / h.poles_rad_s, rtol=1e-14)
    f = np.logspace(-3, 4, 100)
    assert _rel(gm.complex_stiffness(f), spring.complex_stiffness(f)) < 1e-10


# --------------------------------------------------------------------------------------------------
# from_static_stiffness
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("beta", (0.2, 0.5, 0.8))
def test_from_static_stiffness(beta):
    k_static = 30000.0  # one of two shear springs, Tang 2020 Table 2 (k2 = 60 000 N/m total)
    spring = FractionalSpring.from_static_stiffness(k_static, C=400.0, beta=beta, band_hz=(0.05, 500.0), order=6)
    assert abs(spring.static_stiffness / k_static - 1) < 1e-12
    assert abs(spring.maxwell_cells().static_stiffness / k_static - 1) < 1e-12
    assert abs(spring.complex_stiffness(0.0) / k_static - 1) < 1e-12
    wb = 2 * math.pi * 0.05
    assert abs(spring.K0 - (k_static - 400.0 * wb**beta)) < 1e-9 * k_static
    assert spring.order == 6 and spring.band_hz == (0.05, 500.0)


def test_from_static_stiffness_limit_and_too_large_C():
    beta, band = 0.5, (0.01, 1000.0)
    wb = 2 * math.pi * band[0]
    c_max = 1000.0 / wb**beta
    spring = FractionalSpring.from_static_stiffness(1000.0, C=c_max, beta=beta, band_hz=band)
    assert spring.K0 == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ParameterError) as exc:
        FractionalSpring.from_static_stiffness(1000.0, C=1.01 * c_max, beta=beta, band_hz=band)
    assert exc.value.field == "C"
    assert "C" in str(exc.value) and "static stiffness" in str(exc.value)
    with pytest.raises(ParameterError) as exc:
        FractionalSpring.from_static_stiffness(-1.0, C=1.0, beta=beta)
    assert "k_static" in str(exc.value)


# --------------------------------------------------------------------------------------------------
# Fit
# --------------------------------------------------------------------------------------------------


def _synthetic(K0, C, beta, f):
    g = K0 + C * (2j * np.pi * f) ** beta
    return np.abs(g), np.degrees(np.angle(g))


F_FIT = np.logspace(-1, 2, 31)  # 0.1-100 Hz, 31 points
W_MID = 2 * np.pi * math.sqrt(0.1 * 100.0)


@pytest.mark.parametrize("beta", (0.2, 0.5, 0.8))
def test_fit_noise_free(beta):
    K0 = 4.0e4
    C = 0.7 * K0 / W_MID**beta  # fractional part comparable to K0 at mid-band
    g_abs, phi = _synthetic(K0, C, beta, F_FIT)
    fit = fit_fractional_spring(F_FIT, g_abs, phi, band_hz=(0.01, 1000.0), order=6)
    assert isinstance(fit, FractionalFit)
    assert abs(fit.K0 / K0 - 1) < 1e-6
    assert abs(fit.C / C - 1) < 1e-6
    assert abs(fit.beta / beta - 1) < 1e-6
    assert fit.residual_rms < 1e-9
    assert fit.n_points == F_FIT.size
    assert isinstance(fit.spring, FractionalSpring)
    assert fit.spring.order == 6 and fit.spring.K0 == fit.K0 and fit.spring.beta == fit.beta


@pytest.mark.parametrize("K0,C,beta", [(0.0, 300.0, 0.5), (1e6, 1e3, 0.05), (1e6, 1e3, 0.95),
                                       (10.0, 1e5, 0.3), (5e4, 1.0, 0.9)])
def test_fit_noise_free_awkward_scales(K0, C, beta):
    # starting values must work without tuning: K0 on its bound, tiny loss angles, |G| scales
    g_abs, phi = _synthetic(K0, C, beta, F_FIT)
    fit = fit_fractional_spring(F_FIT, g_abs, phi)
    assert abs(fit.K0 - K0) < 1e-6 * max(K0, C * W_MID**beta)
    assert abs(fit.C / C - 1) < 1e-6
    assert abs(fit.beta / beta - 1) < 1e-6


def _noisy(K0, C, beta, f, seed, level=0.01):
    g = K0 + C * (2j * np.pi * f) ** beta
    rng = np.random.default_rng(seed)
    g = g * (1 + level * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / math.sqrt(2))
    return g, np.abs(g), np.degrees(np.angle(g))


@pytest.mark.parametrize("beta", (0.2, 0.5, 0.8))
def test_fit_with_one_percent_noise(beta):
    K0 = 4.0e4
    C = K0 / W_MID**beta
    g_true = K0 + C * (2j * np.pi * F_FIT) ** beta
    g_meas, g_abs, phi = _noisy(K0, C, beta, F_FIT, seed=20200207)
    fit = fit_fractional_spring(F_FIT, g_abs, phi)
    # Parameters within 5 %. (Over 200 seeds on this data set the 95th percentile of |ΔC/C| is 5 % for
    # beta = 0.2, 1.6 % for 0.5 and 1.1 % for 0.8: for small beta, K0 and C·ω^β are nearly collinear.)
    assert abs(fit.K0 / K0 - 1) < 0.05
    assert abs(fit.C / C - 1) < 0.05
    assert abs(fit.beta / beta - 1) < 0.05
    # the fitted curve is closer to the truth than the 1 % noise
    g_fit = fit.spring.exact_stiffness(F_FIT)
    assert np.max(np.abs(g_fit / g_true - 1)) < 0.01
    assert 0.005 < fit.residual_rms < 0.015

    # the optimiser reaches (at least) the true parameters' cost: no local-minimum failure
    def cost(k0, c, b):
        g = k0 + c * (2j * np.pi * F_FIT) ** b
        return np.sum(np.abs((g - g_meas) / np.abs(g_meas)) ** 2)

    assert cost(fit.K0, fit.C, fit.beta) <= cost(K0, C, beta) * (1 + 1e-12)


def test_fit_weights_and_eq4_data():
    # supplier data as storage stiffness K_i and loss angle (Tang 2020, eq 4): |G| = sqrt(K² + (K tan φ)²)
    K0, C, beta = 2.0e4, 900.0, 0.45
    f = np.array([0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0])
    g = K0 + C * (2j * np.pi * f) ** beta
    storage, phi = g.real, np.degrees(np.angle(g))
    g_abs = np.sqrt(storage**2 + (storage * np.tan(np.radians(phi))) ** 2)
    w = np.array([1.0, 1.0, 0.0, 2.0, 1.0, 1.0, 0.5])
    g_abs_bad = g_abs.copy()
    g_abs_bad[2] *= 1.5  # an outlier with zero weight is ignored
    fit = fit_fractional_spring(f, g_abs_bad, phi, weights=w)
    assert abs(fit.K0 / K0 - 1) < 1e-6 and abs(fit.C / C - 1) < 1e-6 and abs(fit.beta / beta - 1) < 1e-6


# --------------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------------

GOOD = dict(K0=1e4, C=500.0, beta=0.5, band_hz=(0.01, 1000.0), order=5)


@pytest.mark.parametrize("field,value,name", [
    ("beta", 0.0, "beta"), ("beta", -0.1, "beta"), ("beta", 1.0, "beta"), ("beta", 1.5, "beta"),
    ("beta", float("nan"), "beta"),
    ("C", 0.0, "C"), ("C", -1.0, "C"), ("C", float("inf"), "C"),
    ("K0", -1.0, "K0"), ("K0", float("nan"), "K0"),
    ("band_hz", (10.0, 10.0), "band_hz"), ("band_hz", (100.0, 10.0), "band_hz"),
    ("band_hz", (0.0, 10.0), "band_hz"), ("band_hz", (-1.0, 10.0), "band_hz"),
    ("band_hz", (1.0, float("inf")), "band_hz"), ("band_hz", (1.0,), "band_hz"), ("band_hz", 5.0, "band_hz"),
    ("order", 0, "order"), ("order", 21, "order"), ("order", 2.5, "order"), ("order", 5.0, "order"),
    ("order", True, "order"),
])
def test_spring_validation(field, value, name):
    with pytest.raises(ParameterError) as exc:
        FractionalSpring(**{**GOOD, field: value})
    assert name in str(exc.value)
    assert exc.value.field.startswith(name)


def test_spring_is_frozen_and_normalised():
    s = FractionalSpring(K0=1, C=2, beta=0.5, band_hz=[0.1, 10], order=np.int64(3))
    assert s.band_hz == (0.1, 10.0) and isinstance(s.order, int)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.C = 3.0


def test_oustaloup_validation():
    with pytest.raises(ParameterError, match="poles_rad_s"):
        OustaloupApproximation([1.0, 2.0], [1.5], 1.0)
    with pytest.raises(ParameterError, match="zeros_rad_s"):
        OustaloupApproximation([-1.0], [1.5], 1.0)
    with pytest.raises(ParameterError, match="gain"):
        OustaloupApproximation([1.0], [1.5], 0.0)


_F = np.array([1.0, 2.0, 5.0, 10.0])
_G = np.array([1e4, 1.1e4, 1.2e4, 1.3e4])
_P = np.array([10.0, 12.0, 14.0, 16.0])


@pytest.mark.parametrize("kwargs,name", [
    (dict(freq_hz=_F[:3], dynamic_stiffness=_G, loss_angle_deg=_P[:3]), "dynamic_stiffness"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P[:3]), "loss_angle_deg"),
    (dict(freq_hz=_F[:2], dynamic_stiffness=_G[:2], loss_angle_deg=_P[:2]), "freq_hz"),
    (dict(freq_hz=[1.0, np.nan, 5.0, 10.0], dynamic_stiffness=_G, loss_angle_deg=_P), "freq_hz"),
    (dict(freq_hz=[0.0, 2.0, 5.0, 10.0], dynamic_stiffness=_G, loss_angle_deg=_P), "freq_hz"),
    (dict(freq_hz=[-1.0, 2.0, 5.0, 10.0], dynamic_stiffness=_G, loss_angle_deg=_P), "freq_hz"),
    (dict(freq_hz=_F, dynamic_stiffness=[1e4, 0.0, 1e4, 1e4], loss_angle_deg=_P), "dynamic_stiffness"),
    (dict(freq_hz=_F, dynamic_stiffness=[1e4, np.inf, 1e4, 1e4], loss_angle_deg=_P), "dynamic_stiffness"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=[0.0, 12.0, 14.0, 16.0]), "loss_angle_deg"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=[10.0, 90.0, 14.0, 16.0]), "loss_angle_deg"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=[10.0, -5.0, 14.0, 16.0]), "loss_angle_deg"),
    (dict(freq_hz=_F.reshape(2, 2), dynamic_stiffness=_G, loss_angle_deg=_P), "freq_hz"),
    (dict(freq_hz=["a", "b", "c", "d"], dynamic_stiffness=_G, loss_angle_deg=_P), "freq_hz"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P, weights=[1.0, 1.0, 1.0]), "weights"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P, weights=[1.0, -1.0, 1.0, 1.0]), "weights"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P, weights=[1.0, 0.0, 0.0, 1.0]), "weights"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P, band_hz=(10.0, 1.0)), "band_hz"),
    (dict(freq_hz=_F, dynamic_stiffness=_G, loss_angle_deg=_P, order=0), "order"),
])
def test_fit_validation(kwargs, name):
    with pytest.raises(ParameterError) as exc:
        fit_fractional_spring(**kwargs)
    assert name in str(exc.value)
