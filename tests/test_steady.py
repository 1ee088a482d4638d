"""Steady response against independent references: time integration of eq (21), the closed-form
undamped eigenfrequencies, the paper's Table 3 and finite differences of the CasADi graph."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flipflow_opt.body.modes import undamped_modes_hz
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.springs import GeneralizedMaxwellSpring, KelvinVoigtSpring
from flipflow_opt.body.steady import (
    steady_casadi_function,
    steady_casadi_jacobian,
    steady_peaks_hz,
    steady_response,
    two_mass_response,
)

M1, M2 = 69.257, 9.686


def _harmonic_fit(t, y, omega):
    """Complex amplitude X of y ≈ Re(X e^{iωt}) + c by linear least squares."""
    a = np.column_stack([np.cos(omega * t), -np.sin(omega * t), np.ones_like(t)])
    (re, im, _), *_ = np.linalg.lstsq(a, y, rcond=None)
    return re + 1j * im


def _integrate_one_direction(m1, m2, k1, r1, k2, r2, cells, force, omega, phase, start):
    """Independent time integration of one direction of eq (21): ``F cos(ωt − phase)`` on m1; the
    shear spring is ``k2, r2`` plus Maxwell cells ``(k_i, tau_i)`` with damper states.

    It starts from the state of the claimed steady solution ``start = (X1, X2)`` (complex amplitudes of
    ``Re(X e^{iωt})``; the cells' states ``Q = U/(1 + iωτ)`` of ``U = X1 − X2``) and runs 14 periods: a
    periodic solution of this linear damped system is unique, so the integration stays on it if the claim
    is right and rings (at the frames' natural frequencies, decaying over seconds) if it is wrong; the
    complex amplitude fitted over the last 10 periods is compared with the claim."""
    k_i = np.array([c[0] for c in cells])
    tau_i = np.array([c[1] for c in cells])

    def rhs(t, s):
        x1, x2, v1, v2 = s[:4]
        q = s[4:]
        u = x1 - x2
        fs = k2 * u + r2 * (v1 - v2) + np.sum(k_i * (u - q))
        a1 = (force * math.cos(omega * t - phase) - k1 * x1 - r1 * v1 - fs) / m1
        a2 = fs / m2
        return np.concatenate([[v1, v2, a1, a2], (u - q) / tau_i])

    x1c, x2c = start
    q0 = [((x1c - x2c) / (1 + 1j * omega * tau)).real for tau in tau_i]
    s0 = np.array([x1c.real, x2c.real, (1j * omega * x1c).real, (1j * omega * x2c).real, *q0])
    n_per = 40
    period = 2 * math.pi / omega
    t_end = 14 * period
    t_eval = np.arange(t_end - 10 * period, t_end, period / n_per)
    sol = solve_ivp(rhs, (0.0, t_end), s0, method="DOP853", rtol=1e-11, atol=1e-14, t_eval=t_eval)
    assert sol.success
    return _harmonic_fit(sol.t, sol.y[0], omega), _harmonic_fit(sol.t, sol.y[1], omega)


def test_the_integration_check_detects_a_wrong_steady_solution():
    """The check above is not vacuous: a claim 1 % off in amplitude (or 1° off in phase) leaves a transient
    that the fit over the last 10 periods sees above the tests' 0.1 % tolerance."""
    body = ScreenBody.from_paper(xi_x=0.03, z_x=12.0)
    exc = Exciter.eccentric(0.02)
    fr = 12.8
    w = 2 * math.pi * fr
    r = steady_response(body, np.array([fr]), exc)
    s1, s2 = r.x1[0], r.x2[0]
    for bad in (1.01, np.exp(1j * math.radians(1.0))):
        x1, x2 = _integrate_one_direction(body.m1, body.m2, body.k1x, body.r1x, body.k2x, body.r2x, [],
                                          exc.m0e * w**2, w, 0.0, (s1 * bad, s2 * bad))
        assert max(abs(x1 - s1) / abs(s1), abs(x2 - s2) / abs(s2)) > 1e-3


PARAMETER_SETS = [
    dict(k1=140_000.0, k2=60_000.0, xi=0.03, z=12.0),  # Table 2
    dict(k1=140_000.0, k2=60_000.0, xi=0.10, z=10.0),  # paper's steady working condition
    dict(k1=90_000.0, k2=85_000.0, xi=0.20, z=25.0),
]
FREQUENCIES = [6.0, 12.8, 20.0]


@pytest.mark.parametrize("ps", PARAMETER_SETS)
def test_kelvin_voigt_steady_equals_long_time_integration(ps):
    body = ScreenBody.from_paper(k1x=ps["k1"], k2x=ps["k2"], xi_x=ps["xi"], z_x=ps["z"])
    exc = Exciter.eccentric(0.02)
    f = np.array(FREQUENCIES)
    r = steady_response(body, f, exc)
    for j, fr in enumerate(f):
        w = 2 * math.pi * fr
        F = exc.m0e * w**2
        for d, phase in (("x", 0.0), ("y", math.pi / 2)):  # F sin ωt = F cos(ωt − π/2)
            k1 = body.k1x if d == "x" else body.k1y
            k2 = body.k2x if d == "x" else body.k2y
            r1 = body.r1x if d == "x" else body.r1y
            r2 = body.r2x if d == "x" else body.r2y
            S1, S2 = (r.x1[j], r.x2[j]) if d == "x" else (r.y1[j], r.y2[j])
            X1, X2 = _integrate_one_direction(body.m1, body.m2, k1, r1, k2, r2, [], F, w, phase, (S1, S2))
            # complex amplitudes (amplitude and phase together) within 0.1 %
            assert abs(X1 - S1) / abs(S1) < 1e-3, (d, fr)
            assert abs(X2 - S2) / abs(S2) < 1e-3, (d, fr)


@pytest.mark.parametrize("ps", PARAMETER_SETS)
def test_maxwell_cells_steady_equals_long_time_integration(ps):
    """The complex-stiffness solution with a Generalized Maxwell shear spring against the cell
    states integrated in time."""
    k1, k2 = ps["k1"], ps["k2"]
    r1 = ps["z"] * ps["xi"] * 2 * M2 * math.sqrt(k1 / M1)
    cells = [(0.1 * k2, 0.002), (0.05 * k2, 0.02), (0.03 * k2, 0.2)]
    shear = GeneralizedMaxwellSpring(k2, [c[0] for c in cells], [c[0] * c[1] for c in cells])
    iso = KelvinVoigtSpring(k1, r1)
    for fr in FREQUENCIES:
        w = 2 * math.pi * fr
        F = 300.0
        S1, S2 = two_mass_response(M1, M2, iso.complex_stiffness(fr), shear.complex_stiffness(fr), F, w)
        X1, X2 = _integrate_one_direction(M1, M2, k1, r1, k2, 0.0, cells, F, w, 0.0, (S1, S2))
        assert abs(X1 - S1) / abs(S1) < 1e-3, fr
        assert abs(X2 - S2) / abs(S2) < 1e-3, fr


def test_light_damping_peaks_converge_to_eigenfrequencies():
    body = ScreenBody.from_paper(xi_x=1e-4, z_x=10.0)
    exact = undamped_modes_hz(body.m1, body.m2, body.k1x, body.k2x)
    peaks = steady_peaks_hz(body, Exciter.constant_force(100.0), quantity="displacement", frame=1)
    assert len(peaks) == 2
    np.testing.assert_allclose(peaks, exact, rtol=1e-4)


def test_eigenfrequencies_solve_the_determinant():
    """Independent check of the closed form: det(K − ω²M) vanishes there."""
    f1, f2 = undamped_modes_hz(M1, M2, 140_000.0, 60_000.0)
    for f in (f1, f2):
        w2 = (2 * math.pi * f) ** 2
        det = (140_000 + 60_000 - M1 * w2) * (60_000 - M2 * w2) - 60_000.0**2
        assert abs(det) / (200_000 * 60_000) < 1e-12


def test_table2_steady_resonances_within_5_percent_of_experiment():
    peaks = steady_peaks_hz(ScreenBody.from_paper(), Exciter.constant_force(100.0), quantity="displacement", frame=1)
    assert len(peaks) == 2
    np.testing.assert_allclose(peaks, [6.320, 13.430], rtol=0.05)


def test_derived_quantities_and_ranges():
    body = ScreenBody.from_paper()
    f = np.linspace(1.0, 25.0, 500)
    r = steady_response(body, f, Exciter.eccentric(0.02))
    assert r.x1.shape == f.shape
    pd_ = r.phase_difference_x_deg
    assert np.all((pd_ >= 0) & (pd_ <= 180))
    np.testing.assert_allclose(r.relative_displacement_x, np.abs(r.x1 - r.x2))
    np.testing.assert_allclose(r.amplitude_difference_x, np.abs(r.x1) - np.abs(r.x2))
    # below the first resonance the frames move together, above the second they oppose
    assert pd_[0] < 5 and pd_[-1] > 150
    # shape preserved for 2-D input
    r2 = steady_response(body, f.reshape(20, 25), Exciter.eccentric(0.02))
    np.testing.assert_allclose(r2.x1.ravel(), r.x1)


def test_printed_eq23_denominator_differs_from_eq21():
    """Documents the discrepancy: the paper's printed denominator of eq (23) is not the determinant
    of eq (21) (extra r2²ω² and (k1 − k2 − m1ω²) r2 terms)."""
    body = ScreenBody.from_paper(xi_x=0.2)
    k1, k2, r1, r2, m1, m2 = body.k1x, body.k2x, body.r1x, body.r2x, body.m1, body.m2
    w = 2 * math.pi * 13.0
    printed = ((k1 - m1 * w**2) * (k2 - m2 * w**2) + (-k2 * m2 + r2**2 - r1 * r2) * w**2
               + 1j * w * ((k2 - m2 * w**2) * r1 + (k1 - k2 - m1 * w**2) * r2))
    F = 100.0
    X1, _ = two_mass_response(m1, m2, k1 + 1j * w * r1, k2 + 1j * w * r2, F, w)
    X1_printed = F * (k2 - m2 * w**2 + 1j * w * r2) / printed
    assert abs(X1_printed - X1) / abs(X1) > 0.01


@pytest.mark.parametrize("parametrisation", ["dampers", "groups"])
def test_casadi_function_matches_numpy_and_finite_differences(parametrisation):
    body = ScreenBody.from_paper(xi_x=0.1, z_x=10.0)
    exc = Exciter.eccentric(0.03)
    fr = 13.1
    F = float(exc.force_amplitude(fr))
    d = (body.r1x, body.r2x) if parametrisation == "dampers" else (body.z_x, body.xi_x)
    args = [fr, body.m1, body.m2, body.k1x, body.k2x, *d, F]
    out = [float(v) for v in steady_casadi_function(parametrisation)(*args)]
    r = steady_response(body, np.array([fr]), exc)
    np.testing.assert_allclose(out[0] + 1j * out[1], r.x1[0], rtol=1e-12)
    np.testing.assert_allclose(out[2] + 1j * out[3], r.x2[0], rtol=1e-12)
    np.testing.assert_allclose(out[6], r.relative_displacement_x[0], rtol=1e-12)
    np.testing.assert_allclose(out[7], r.phase_difference_x_deg[0], rtol=1e-12)

    jac_fun = steady_casadi_jacobian(parametrisation)
    y, jac = (np.asarray(v) for v in jac_fun(*args))
    for j in range(4):  # k1, k2, d1, d2 are args 3..6
        pj = args[3 + j]
        h = 1e-5 * abs(pj)
        up, dn = list(args), list(args)
        up[3 + j] += h
        dn[3 + j] -= h
        fd = (np.asarray(jac_fun(*up)[0]) - np.asarray(jac_fun(*dn)[0])).ravel() / (2 * h)
        # compare scaled sensitivities p·dy/dp: central differences are accurate to ~1e-8 of each |y|
        a, b = jac[:, j] * pj, fd * pj
        tol = 1e-7 * np.abs(y).ravel() + 1e-5 * np.abs(b)
        assert np.all(np.abs(a - b) <= tol), (j, a, b)
