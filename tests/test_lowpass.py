"""The compiled zero-phase filter of a window's acceleration against ``scipy.signal.sosfiltfilt``."""

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from flipflow_opt.panel.lowpass import filtered_magnitude_peaks, padding


def _periods(rng, n_u, nodes):
    t = np.arange(3 * n_u)[:, None]
    base = np.sin(2 * np.pi * t / n_u * np.arange(1, nodes + 1)) + rng.standard_normal((3 * n_u, nodes))
    ax, ay = base, np.roll(base, 7, axis=0) * 0.5 + rng.standard_normal((3 * n_u, nodes))
    return [(ax[i * n_u:(i + 1) * n_u], ay[i * n_u:(i + 1) * n_u]) for i in range(3)]


@pytest.mark.parametrize("order, margin", [(4, 60), (3, 200), (8, 25)])
def test_filtered_magnitude_peaks_is_scipys_sosfiltfilt_to_the_bit(order, margin):
    rng = np.random.default_rng(order)
    n_u, nodes = 200, 9
    prev, cur, nxt = _periods(rng, n_u, nodes)
    sos = butter(order, 0.05, output="sos")
    ax = np.concatenate([prev[0][n_u - margin:], cur[0], nxt[0][:margin]])
    ay = np.concatenate([prev[1][n_u - margin:], cur[1], nxt[1][:margin]])
    mid = slice(margin, margin + n_u)
    want = np.hypot(sosfiltfilt(sos, ax, axis=0)[mid], sosfiltfilt(sos, ay, axis=0)[mid]).max(axis=0)
    cols = [6, 0, 3]
    got = filtered_magnitude_peaks(sos, prev, cur, nxt, cols, margin)
    assert np.array_equal(got, want[cols])
    assert np.array_equal(filtered_magnitude_peaks(sos, prev, cur, nxt, np.arange(nodes), margin), want)


def test_padding_is_sosfiltfilts_default():
    sos = butter(3, 0.1, output="sos")  # an odd order: a first-order section with b2 = a2 = 0
    zi, padlen = padding(sos)
    assert zi.shape == (2, 2)
    assert padlen == 3 * (2 * 2 + 1 - 1)


def test_a_record_shorter_than_the_padding_is_refused():
    sos = butter(4, 0.1, output="sos")
    short = [(np.zeros((4, 2)), np.zeros((4, 2)))] * 3
    with pytest.raises(ValueError, match="too short"):
        filtered_magnitude_peaks(sos, *short, [0], 2)
