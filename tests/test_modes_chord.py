"""Modes of the two frames with a chord spring (the panels) between them (flipflow_opt/body/modes.py), against
the closed form of each direction and against the circulatory (follower) case's known behaviour."""

import numpy as np
import pytest

from flipflow_opt.body.modes import frames_with_chord_modes_hz, undamped_modes_hz
from flipflow_opt.body.params import ScreenBody

B = ScreenBody.from_paper(xi_x=0.1, z_x=10.0)
K1, K2 = (B.k1x, B.k1y), (B.k2x, B.k2y)


def _closed_form(m1, m2, kx, ky):
    return np.sort([*undamped_modes_hz(m1, m2, B.k1x, kx), *undamped_modes_hz(m1, m2, B.k1y, ky)])


def test_without_a_chord_the_directions_are_the_closed_forms():
    got = frames_with_chord_modes_hz(B.m1, B.m2, K1, K2)
    assert np.allclose(got, _closed_form(B.m1, B.m2, B.k2x, B.k2y), rtol=1e-12)


def test_a_chord_along_x_adds_to_the_shear_spring_and_the_mass_to_the_frames():
    got = frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, chord=[[3000.0, 0.0], [0.0, 400.0]], added_mass=(1.5, 2.5))
    assert np.allclose(got, _closed_form(B.m1 + 1.5, B.m2 + 2.5, B.k2x + 3000.0, B.k2y + 400.0), rtol=1e-12)


def test_a_small_follower_term_on_separated_modes_moves_them_at_second_order():
    """A circulatory chord ``[[k, a], [−a, k]]`` (the follower pressure's ``∓p/2``): on modes that the x and y
    stiffnesses keep apart the frequencies stay real and move by O(a²); halving ``a`` quarters the shift."""
    base = frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, chord=np.diag([2000.0, 2000.0]))
    shifts = []
    for a in (400.0, 200.0):
        got = frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, chord=[[2000.0, a], [-a, 2000.0]])
        shifts.append(np.max(np.abs(got / base - 1)))
    assert 0 < shifts[1] < 1e-3
    assert shifts[0] / shifts[1] == pytest.approx(4.0, rel=0.05)


def test_a_follower_term_on_coincident_modes_flutters():
    """Equal x and y springs make each mode double; any circulatory term then splits it into a growing and a
    decaying pair (flutter), which is refused rather than reported as a frequency."""
    with pytest.raises(ValueError, match="flutter"):
        frames_with_chord_modes_hz(B.m1, B.m2, (B.k1x, B.k1x), (B.k2x, B.k2x), chord=[[0.0, 50.0], [-50.0, 0.0]])


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="chord"):
        frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, chord=[1.0, 2.0])
    with pytest.raises(ValueError, match="added_mass"):
        frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, added_mass=(-1.0, 0.0))
    with pytest.raises(ValueError, match="stable"):
        frames_with_chord_modes_hz(B.m1, B.m2, K1, K2, chord=np.diag([-1e6, 0.0]))
