"""Undamped modes of the two-frame body (closed form)."""

from __future__ import annotations

import math

from flipflow_opt._validation import check_positive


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
