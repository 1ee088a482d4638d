"""The frames' explicit step of the coupled deck (flipflow_opt/body/stepping.py) against the CasADi sweep of
the same frames (CVODES, rtol 1e-8) and against the closed-form steady response."""

import numpy as np
import pytest

from flipflow_opt.body import stepping
from flipflow_opt.body.params import Exciter, FractionalShearParams, ScreenBody
from flipflow_opt.body.profiles import LinearRamp
from flipflow_opt.body.steady import steady_response
from flipflow_opt.body.sweep import simulate_sweep

BODIES = {
    "kelvin_voigt": ScreenBody.from_paper(xi_x=0.1, z_x=10.0),
    "fractional": ScreenBody.from_paper(shear_x=FractionalShearParams(C=300.0, beta=0.5)),
}


@pytest.mark.parametrize("name", sorted(BODIES))
def test_a_run_up_matches_the_casadi_sweep_at_second_order(name):
    """A start-up from rest, 0 → 13 Hz over 1.5 s then constant: every frame displacement at every 1 kHz sample
    within 1e-4 of the largest (the Maxwell cells' exact update against CVODES for the fractional spring), and
    the error falls as h² (measured: 4.0× per halving, through the ramp's end where ω̇ jumps)."""
    body, exciter = BODIES[name], Exciter.eccentric(0.04)
    ramp = LinearRamp(0.0, 13.0, 1.5)
    ref = simulate_sweep(body, exciter, ramp, duration_s=2.5, rtol=1e-11, atol=1e-14)
    errors = []
    for dt in (2e-5, 1e-5):
        got = stepping.integrate_frames(body, exciter, ramp=ramp, duration_s=2.5, dt_s=dt)
        assert len(got) == len(ref)
        errors.append(max(np.max(np.abs(got[c].to_numpy() - ref[c].to_numpy())) / np.abs(ref[c]).max()
                          for c in ("x1_m", "x2_m", "y1_m", "y2_m")))
    assert errors[1] < 1e-4
    assert errors[0] / errors[1] > 3.5


def test_the_steady_state_is_the_harmonic_response():
    """At a constant 13 Hz the frames settle on the closed-form steady response (eq 21): amplitude and phase of
    x1, x2, y1, y2 over the last period of 40 s within 1e-3."""
    body, exciter = BODIES["fractional"], Exciter.eccentric(0.04)
    f = 13.0
    got = stepping.integrate_frames(body, exciter, freq_hz=f, duration_s=40.0, dt_s=2e-5, sample_hz=1000.0)
    r = steady_response(body, np.array([f]), exciter)
    last = got[got["t_s"] > 40.0 - 1.0 / f - 1e-9]
    w = 2 * np.pi * f
    for c, key in (("x1_m", "x1"), ("x2_m", "x2"), ("y1_m", "y1"), ("y2_m", "y2")):
        z = getattr(r, key)[0]
        expected = (z * np.exp(1j * w * last["t_s"].to_numpy())).real
        assert np.max(np.abs(last[c].to_numpy() - expected)) < 1e-3 * abs(z), c


def test_bad_arguments_are_named():
    body, exciter = BODIES["kelvin_voigt"], Exciter.eccentric(0.04)
    with pytest.raises(ValueError, match="freq_hz"):
        stepping.integrate_frames(body, exciter, duration_s=1.0)
    with pytest.raises(ValueError, match="sample_hz"):
        stepping.integrate_frames(body, exciter, freq_hz=13.0, duration_s=1.0, dt_s=3e-5, sample_hz=1000.0)
