"""The zero-phase low-pass of a window's filtered acceleration in one compiled pass.

:func:`filtered_magnitude_peaks` is ``scipy.signal.sosfiltfilt`` (odd padding of its default length, the steady
initial conditions of ``sosfilt_zi``, direct form II transposed sections) applied to the chosen node columns of
three consecutive periods joined, with the peak of the filtered magnitude over the middle period returned per
column. The arithmetic is the same as scipy's, in the same order, so the figures agree with it to the last bit
(``tests/test_lowpass.py``); the loop runs over time outside and the columns inside, so the columns vectorise.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.signal import sosfilt_zi

from flipflow_opt._jit import njit


@functools.lru_cache(maxsize=32)
def _padding(sos_bytes: bytes, n_sections: int) -> tuple[np.ndarray, int]:
    sos = np.frombuffer(sos_bytes).reshape(n_sections, 6)
    ntaps = 2 * n_sections + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return np.ascontiguousarray(sosfilt_zi(sos)), 3 * ntaps


def padding(sos: np.ndarray) -> tuple[np.ndarray, int]:
    """``(zi, padlen)`` of ``sosfiltfilt`` for ``sos``: the steady state per unit input of each section (``(n_sections,
    2)``) and the default odd padding's length."""
    sos = np.ascontiguousarray(sos, dtype=float)
    return _padding(sos.tobytes(), sos.shape[0])


@njit
def _sections(buf, sos, zi, start, stop, step):
    """Filter the rows ``start, start+step, …`` (to ``stop``, exclusive) of ``buf (time, cols)`` in place by the
    cascade ``sos``, each column starting from ``zi · buf[start]`` (scipy's ``_sosfilt`` arithmetic)."""
    ns = sos.shape[0]
    k = buf.shape[1]
    z0 = np.empty((ns, k))
    z1 = np.empty((ns, k))
    for s in range(ns):
        for c in range(k):
            z0[s, c] = zi[s, 0] * buf[start, c]
            z1[s, c] = zi[s, 1] * buf[start, c]
    for t in range(start, stop, step):
        for s in range(ns):
            b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
            for c in range(k):
                x = buf[t, c]
                y = b0 * x + z0[s, c]
                z0[s, c] = b1 * x - a1 * y + z1[s, c]
                z1[s, c] = b2 * x - a2 * y
                buf[t, c] = y


@njit
def _peaks(sos, zi, padlen, pax, pay, cax, cay, nax, nay, cols, m, out):
    n_u = cax.shape[0]
    k = cols.size
    length = n_u + 2 * m
    total = length + 2 * padlen
    buf = np.empty((total, 2 * k))
    for t in range(length):
        for i in range(k):
            j = cols[i]
            if t < m:
                buf[padlen + t, i] = pax[n_u - m + t, j]
                buf[padlen + t, k + i] = pay[n_u - m + t, j]
            elif t < m + n_u:
                buf[padlen + t, i] = cax[t - m, j]
                buf[padlen + t, k + i] = cay[t - m, j]
            else:
                buf[padlen + t, i] = nax[t - m - n_u, j]
                buf[padlen + t, k + i] = nay[t - m - n_u, j]
    first, last = padlen, padlen + length - 1
    for p in range(1, padlen + 1):  # odd extension: 2·x[0] − x[p], 2·x[−1] − x[−1−p]
        for c in range(2 * k):
            buf[first - p, c] = 2.0 * buf[first, c] - buf[first + p, c]
            buf[last + p, c] = 2.0 * buf[last, c] - buf[last - p, c]
    _sections(buf, sos, zi, 0, total, 1)
    _sections(buf, sos, zi, total - 1, -1, -1)
    for i in range(k):
        out[i] = 0.0
    for t in range(padlen + m, padlen + m + n_u):
        for i in range(k):
            a = buf[t, i]
            b = buf[t, k + i]
            v = np.hypot(a, b)
            if v > out[i]:
                out[i] = v


def filtered_magnitude_peaks(sos, prev, cur, nxt, cols, margin: int) -> np.ndarray:
    """Per node column of ``cols``: the peak over the middle period of ``hypot(sosfiltfilt(ax), sosfiltfilt(ay))``
    [input units], the three periods' ``(ax, ay)`` arrays ``(time, nodes)`` joined with ``margin`` samples of
    each neighbour (``prev``'s last, ``nxt``'s first) as :func:`flipflow_opt.panel.orbits.filtered_peak_g`
    joins them."""
    sos = np.ascontiguousarray(sos, dtype=float)
    zi, padlen = padding(sos)
    n_u = cur[0].shape[0]
    if n_u + 2 * margin <= padlen:
        raise ValueError(f"a record of {n_u + 2 * margin} samples is too short for the padding of {padlen}")
    cols = np.ascontiguousarray(cols, dtype=np.int64)
    out = np.empty(cols.size)
    arrays = [np.ascontiguousarray(a, dtype=float) for a in (prev[0], prev[1], cur[0], cur[1], nxt[0], nxt[1])]
    _peaks(sos, zi, padlen, *arrays, cols, margin, out)
    return out


__all__ = ["filtered_magnitude_peaks", "padding"]
