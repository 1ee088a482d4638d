"""Undamped modes of the two-frame body: closed form per direction, and both directions with a chord spring
(the panels) between the frames."""

from __future__ import annotations

import math

import numpy as np

from flipflow_opt._validation import ParameterError, check_positive


def undamped_modes_hz(m1: float, m2: float, k1: float, k2: float) -> tuple[float, float]:
    """Natural frequencies [Hz] of ``m1`` [kg] on ``k1`` [N/m] coupled to ``m2`` [kg] by ``k2`` [N/m].

    Roots of ``det(K − ω² M) = m1·m2·ω⁴ − (m1·k2 + m2·(k1 + k2))·ω² + k1·k2 = 0`` (eq 21 without
    damping and force), returned ascending.
    """
    for name, v in (("m1", m1), ("m2", m2), ("k1", k1), ("k2", k2)):
        check_positive(name, v)
    a = m1 * m2
    b = m1 * k2 + m2 * (k1 + k2)
    c = k1 * k2
    disc = math.sqrt(b * b - 4.0 * a * c)
    # numerically stable pair of roots
    w2_high = (b + disc) / (2.0 * a)
    w2_low = c / (a * w2_high)
    return (math.sqrt(w2_low) / (2 * math.pi), math.sqrt(w2_high) / (2 * math.pi))


def frames_with_chord_modes_hz(m1: float, m2: float, k1: tuple[float, float], k2: tuple[float, float],
                               chord=None, added_mass: tuple[float, float] = (0.0, 0.0),
                               mass_coupling=None) -> np.ndarray:
    """Natural frequencies [Hz] of the two frames in x and y together (dofs ``x1, y1, x2, y2``) with a spring
    ``chord`` (2 × 2 [N/m], rows and columns x, y: the force on frame 2 changes by ``−chord·(u2 − u1)``) between
    them beside the shear springs, and ``added_mass`` [kg] on frames 1 and 2; ascending, four values.
    ``mass_coupling`` (2 × 2 [kg], frames 1 and 2, the same in x and y) is added to the frames' mass matrix
    besides: a body carried between the frames, as a panel whose inertia follows its ends' interpolation.

    ``k1 = (k1x, k1y)`` and ``k2 = (k2x, k2y)`` are the isolation and shear springs. Without a chord the x and
    y pairs are those of :func:`undamped_modes_hz`. A chord with cross terms (a sagging panel, the follower
    pressure) couples x and y; an unsymmetric one (the pressure's ``±p/2``) is not conservative, and the
    frequencies are then ``|Im λ|/2π`` of the first-order system's eigenvalues ``λ``."""
    for name, v in (("m1", m1), ("m2", m2), ("k1x", k1[0]), ("k1y", k1[1]), ("k2x", k2[0]), ("k2y", k2[1])):
        check_positive(name, v)
    c = np.zeros((2, 2)) if chord is None else np.asarray(chord, dtype=float)
    if c.shape != (2, 2) or not np.all(np.isfinite(c)):
        raise ParameterError("chord", chord, "a finite 2 × 2 stiffness [N/m]")
    ma, mb = (float(v) for v in added_mass)
    if ma < 0 or mb < 0:
        raise ParameterError("added_mass", added_mass, "two masses >= 0 [kg]")
    k_iso = np.diag(k1)
    k_sh = np.diag(k2) + c
    k = np.block([[k_iso + k_sh, -k_sh], [-k_sh, k_sh]])
    m = np.diag([m1 + ma, m1 + ma, m2 + mb, m2 + mb])
    if mass_coupling is not None:
        mc = np.asarray(mass_coupling, dtype=float)
        if mc.shape != (2, 2) or not np.all(np.isfinite(mc)) or mc[0, 1] != mc[1, 0]:
            raise ParameterError("mass_coupling", mass_coupling, "a finite symmetric 2 × 2 mass [kg]")
        m = m + np.kron(mc, np.eye(2))
        if np.any(np.linalg.eigvalsh(m) <= 0):
            raise ParameterError("mass_coupling", mass_coupling, "a coupling that leaves the mass matrix positive")
    a = np.linalg.solve(m, k)
    if np.allclose(k, k.T, rtol=0.0, atol=1e-12 * np.abs(k).max()):
        w2 = np.linalg.eigvals(a).real
        if np.any(w2 <= 0):
            raise ParameterError("chord", chord, "a stiffness that leaves the frames stable (a mode has ω² ≤ 0)")
        return np.sort(np.sqrt(w2)) / (2 * math.pi)
    first_order = np.block([[np.zeros((4, 4)), np.eye(4)], [-a, np.zeros((4, 4))]])
    lam = np.linalg.eigvals(first_order)
    if np.any(lam.real > 1e-9 * np.abs(lam).max()):
        raise ParameterError("chord", chord, "a stiffness that leaves the frames stable (flutter: Re λ > 0)")
    w = np.sort(np.abs(lam.imag))[::2]  # the conjugate pairs
    return w / (2 * math.pi)
