"""Prescribed motions of the panel's two ends (the beams of the fixed and the floating frame).

Channels, in this order: left end x, left end y, right end x, right end y [m], displacements from the
rest positions ``(0, 0)`` and ``(span, 0)``. By the pipeline's convention the left end rides on the fixed
frame (``x1, y1``) and the right end on the floating frame (``x2, y2``); x runs along the strip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flipflow_opt._validation import ParameterError, check_positive

CHANNELS = ("left_x", "left_y", "right_x", "right_y")


def _complex_harmonics(name, value) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=complex))
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "a finite complex amplitude [m] or a sequence of them (harmonics 1, 2, …)")
    return arr


@dataclass(frozen=True)
class HarmonicEndMotion:
    """Periodic end motion ``u(t) = Re(Σ_k U_k·e^{i·k·ω·t})`` with ``ω = 2π·freq_hz``.

    Each of ``left_x, left_y, right_x, right_y`` is a complex amplitude [m] of the first harmonic (as
    ``steady_response`` gives), or a sequence of complex amplitudes of harmonics 1, 2, …
    """

    freq_hz: float
    left_x: object = 0j
    left_y: object = 0j
    right_x: object = 0j
    right_y: object = 0j

    def __post_init__(self):
        check_positive("freq_hz", self.freq_hz)
        n = 0
        for name in CHANNELS:
            n = max(n, _complex_harmonics(name, getattr(self, name)).size)
        if n > 200:
            raise ParameterError("harmonics", n, "at most 200 harmonics")

    @property
    def period_s(self) -> float:
        """Period [s]."""
        return 1.0 / self.freq_hz

    def coefficients(self) -> np.ndarray:
        """Complex coefficients, shape ``(n_harmonics, 4)``."""
        arrs = [_complex_harmonics(n, getattr(self, n)) for n in CHANNELS]
        k = max(a.size for a in arrs)
        out = np.zeros((k, 4), dtype=complex)
        for j, a in enumerate(arrs):
            out[: a.size, j] = a
        return out

    def evaluate(self, t_s):
        """Displacement, velocity and acceleration of the four channels at ``t_s`` [s]: arrays of
        shape ``(len(t), 4)`` [m, m/s, m/s²]."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        c = self.coefficients()
        k = np.arange(1, c.shape[0] + 1)
        w = 2 * np.pi * self.freq_hz * k
        e = np.exp(1j * np.outer(t, w))  # (n_t, K)
        u = np.real(e @ c)
        v = np.real((e * (1j * w)) @ c)
        a = np.real((e * (-(w**2))) @ c)
        return u, v, a


@dataclass(frozen=True)
class SampledEndMotion:
    """End motion from sampled time series [m] at times ``t_s`` [s] (strictly increasing).

    With ``period_s`` the samples cover one period (``t_s`` uniform on ``[t0, t0 + period_s)``) and are
    turned into their exact trigonometric interpolant (:meth:`to_harmonic`); without it a cubic spline
    passes through the samples and the ends hold their last position after the last sample.
    """

    t_s: object
    left_x: object
    left_y: object
    right_x: object
    right_y: object
    period_s: float | None = None

    def __post_init__(self):
        t = np.asarray(self.t_s, dtype=float)
        if t.ndim != 1 or t.size < 4 or not np.all(np.isfinite(t)):
            raise ParameterError("t_s", f"array of shape {t.shape}", "at least 4 finite times [s]")
        if np.any(np.diff(t) <= 0):
            raise ParameterError("t_s", "non-increasing times", "strictly increasing")
        for name in CHANNELS:
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != t.shape:
                raise ParameterError(name, f"array of shape {a.shape}", f"the same shape as t_s {t.shape}")
            if not np.all(np.isfinite(a)):
                bad = int(np.flatnonzero(~np.isfinite(a))[0])
                raise ParameterError(name, f"non-finite value {a[bad]} at index {bad}", "finite displacements [m]")
        if self.period_s is not None:
            check_positive("period_s", self.period_s)
            dt = np.diff(t)
            if not np.allclose(dt, dt[0], rtol=1e-9) or abs(t.size * dt[0] - self.period_s) > 1e-9 * self.period_s:
                raise ParameterError("t_s", "samples",
                                     f"uniform over one period [t0, t0 + {self.period_s}) for a periodic motion")

    def to_harmonic(self) -> HarmonicEndMotion:
        """The periodic motion as harmonics (mean removed: the ends oscillate about their rest positions)."""
        if self.period_s is None:
            raise ParameterError("period_s", None, "set for a periodic sampled motion")
        t = np.asarray(self.t_s, dtype=float)
        n = t.size
        coefs = {}
        for name in CHANNELS:
            a = np.asarray(getattr(self, name), dtype=float)
            spec = np.fft.rfft(a) / n
            k = np.arange(spec.size)
            # shift to phase at t = 0 and scale to one-sided amplitudes
            spec = spec * np.exp(-2j * np.pi * k * t[0] / self.period_s)
            amp = 2.0 * spec[1:]
            if n % 2 == 0:
                amp[-1] /= 2.0
            coefs[name] = amp
        return HarmonicEndMotion(1.0 / self.period_s, *(coefs[c] for c in CHANNELS))

    def spline(self):
        """``scipy.interpolate.CubicSpline`` of the four channels (non-periodic use)."""
        from scipy.interpolate import CubicSpline

        t = np.asarray(self.t_s, dtype=float)
        return CubicSpline(t, np.column_stack([np.asarray(getattr(self, c), dtype=float) for c in CHANNELS]))

    def evaluate(self, t_s):
        """Displacement, velocity, acceleration of the four channels at ``t_s`` [s], shape ``(n, 4)``."""
        if self.period_s is not None:
            return self.to_harmonic().evaluate(t_s)
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        s = self.spline()
        tc = np.clip(t, s.x[0], s.x[-1])
        inside = ((t >= s.x[0]) & (t <= s.x[-1]))[:, None]
        return s(tc), s(tc, 1) * inside, s(tc, 2) * inside
