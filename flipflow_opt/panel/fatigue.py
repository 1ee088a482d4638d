"""Fatigue of the panel by rainflow counting and Miner's rule.

The signal is the signed axial Cauchy stress ``σ1`` at the upper and lower faces of each element at both of its
end nodes (membrane ± bending: the four columns of :func:`flipflow_opt.panel.result.surface_stresses`). Its
reversals are counted into cycles by ``rainflow`` (ASTM E1049-85 §5.4.4): an orbit closed-loop (the series
turned to start at its largest value and closed there, so every cycle is whole), a window or a fixed run open,
its residue as half cycles. Each cycle of amplitude ``S_a`` (half its range) uses ``1/N`` of the life, with
Basquin's curve ``N = (S_a/S_f)^(−m)`` (Miner's rule: ``D = Σ n_i/N_i``). No mean-stress correction by default;
``mean_stress = "goodman"`` takes ``S_a/(1 − S_m/S_u)`` for a tensile mean ``S_m`` (a compressive mean is not
corrected, and a mean at or above ``S_u`` has no life). The life [h] is ``duration/(3600·D)``; the panel's is
the shortest over its element columns.

The default curve is an **assumption**: no published stress-life (Basquin) fit of a cast polyurethane screen
elastomer was found for this project, so ``S_f = 20 MPa`` (about a cast polyurethane's tensile strength) and
``m = 8`` (within the 6–12 of polymers' stress-life slopes) stand in, and every report says so
(:attr:`Fatigue.assumed`). Set ``[machine.panel.fatigue]`` from a test of the mat's own compound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flipflow_opt._jit import njit
from flipflow_opt._validation import ParameterError, check_positive

MEAN_STRESS = ("none", "goodman")
#: the source of the default curve
ASSUMED = "assumed (no published stress-life fit of cast polyurethane found)"


@dataclass(frozen=True)
class Fatigue:
    """Basquin's stress-life curve of the panel's elastomer and the mean-stress rule (module docstring).

    Parameters
    ----------
    strength_coefficient_pa : float
        ``S_f`` [Pa]: the stress amplitude of a one-cycle life (2e7, assumed).
    exponent : float
        ``m``, the curve's slope in ``N = (S_a/S_f)^(−m)`` (8, assumed).
    mean_stress : {"none", "goodman"}
        The mean-stress correction ("none").
    ultimate_strength_pa : float
        ``S_u`` [Pa] of the Goodman correction (3e7, assumed).
    source : str
        Where the curve comes from (:data:`ASSUMED` for the defaults).
    """

    strength_coefficient_pa: float = 2.0e7
    exponent: float = 8.0
    mean_stress: str = "none"
    ultimate_strength_pa: float = 3.0e7
    source: str = ASSUMED

    def __post_init__(self):
        check_positive("strength_coefficient_pa", self.strength_coefficient_pa)
        check_positive("exponent", self.exponent)
        check_positive("ultimate_strength_pa", self.ultimate_strength_pa)
        if self.mean_stress not in MEAN_STRESS:
            raise ParameterError("mean_stress", self.mean_stress, f"one of {list(MEAN_STRESS)}")

    @property
    def assumed(self) -> bool:
        """Whether the curve is the unsourced default."""
        return self.source == ASSUMED

    def equivalent_amplitude(self, amplitude, mean):
        """The amplitude [Pa] the curve is read at: ``S_a``, or Goodman's ``S_a/(1 − S_m/S_u)`` (inf at or above
        ``S_u``)."""
        a = np.asarray(amplitude, float)
        if self.mean_stress == "none":
            return a
        m = np.maximum(np.asarray(mean, float), 0.0)
        f = 1.0 - m / self.ultimate_strength_pa
        return np.where(f > 0, a / np.where(f > 0, f, 1.0), np.inf)

    def damage(self, ranges, means, counts) -> float:
        """Miner's sum of cycles ``(range [Pa], mean [Pa], count)``."""
        sa = self.equivalent_amplitude(0.5 * np.asarray(ranges, float), means)
        return float(np.sum(np.asarray(counts, float) * (sa / self.strength_coefficient_pa) ** self.exponent))


def cycles(reversals, closed: bool):
    """Rainflow cycles ``(ranges, means, counts)`` of a series of reversals (``rainflow.extract_cycles``); with
    ``closed`` the series is one period of a periodic signal, counted closed-loop."""
    import rainflow

    x = np.asarray(reversals, float)
    if x.size < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    if closed:
        i = int(np.argmax(x))
        x = np.concatenate([x[i:], x[:i], x[i:i + 1]])
    out = list(rainflow.extract_cycles(x))
    if not out:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    rng, mean, count, _, _ = (np.array(c, float) for c in zip(*out))
    return rng, mean, count


def reversals(series) -> np.ndarray:
    """The turning points of a series (its first and last values included): what rainflow counting reads."""
    x = np.asarray(series, float)
    if x.size < 3:
        return x.copy()
    d = np.diff(x)
    keep = np.r_[True, np.sign(d[1:]) * np.sign(d[:-1]) < 0, True]
    keep[1:-1] &= d[:-1] != 0
    return x[keep]


def life_hours(columns, duration_s: float, fatigue: Fatigue, closed: bool) -> tuple[float, int]:
    """The shortest life [h] over ``columns`` (a list of reversal series, one per element column, over
    ``duration_s``) and the column it is at. Columns are counted in the order of a bound on their damage,
    ``(n_reversals − 1)/2`` cycles of the column's largest amplitude, and a column whose bound is below the
    largest damage so far is skipped: it cannot be the shortest life."""
    check_positive("duration_s", duration_s)
    bound = np.zeros(len(columns))
    for j, c in enumerate(columns):
        if len(c) >= 2:
            amp = 0.5 * (float(np.max(c)) - float(np.min(c)))
            sa = float(fatigue.equivalent_amplitude(amp, float(np.max(c))))
            bound[j] = 0.5 * (len(c) - 1) * (sa / fatigue.strength_coefficient_pa) ** fatigue.exponent
    best, where = 0.0, int(np.argmax(bound)) if len(columns) else -1
    for j in np.argsort(bound)[::-1]:
        if bound[j] <= best:
            break
        d = fatigue.damage(*cycles(columns[j], closed))
        if d > best:
            best, where = d, int(j)
    life = duration_s / (3600.0 * best) if best > 0 else math.inf
    return life, where


@njit
def stream_reversals(s1, state, direction, buf, count, tag, tags):
    """Append the turning points of the columns of ``s1`` (time, columns) to ``buf`` (columns, capacity), each
    with the period index ``tag`` in ``tags``, continuing the running extreme ``state`` and its ``direction``
    (+1 rising, −1 falling, 0 not yet known) of each column across calls; returns False when a column's
    capacity would overflow (nothing is lost: call again with a larger buffer from the same point)."""
    nt, nc = s1.shape
    cap = buf.shape[1]
    for c in range(nc):
        cur = state[c]
        d = direction[c]
        k = count[c]
        for t in range(nt):
            v = s1[t, c]
            if k == 0:  # the series' first value is its first reversal
                buf[c, 0] = v
                tags[c, 0] = tag
                k = 1
                cur = v
            elif d == 0:
                if v != cur:
                    d = 1 if v > cur else -1
                    cur = v
            elif (v - cur) * d >= 0.0:  # on in the same direction
                cur = v
            else:  # turned: the running extreme is a reversal
                if k >= cap:
                    return False
                buf[c, k] = cur
                tags[c, k] = tag
                k += 1
                d = -d
                cur = v
        state[c] = cur
        direction[c] = d
        count[c] = k
    return True


@njit
def drop_small_cycles(buf, tags, count, gates):
    """In place, per column ``c`` of the reversal buffer: remove the closed cycles of rainflow's four-point rule
    whose range is below ``gates[c]``. A closed cycle is counted whatever follows it, so every other cycle's count
    is unchanged; what is lost is the damage of the removed ones."""
    for c in range(buf.shape[0]):
        g = gates[c]
        m = 0
        for j in range(count[c]):
            buf[c, m] = buf[c, j]
            tags[c, m] = tags[c, j]
            m += 1
            while m >= 4:
                inner = abs(buf[c, m - 2] - buf[c, m - 3])
                if inner < g and inner <= abs(buf[c, m - 3] - buf[c, m - 4]) and \
                        inner <= abs(buf[c, m - 1] - buf[c, m - 2]):
                    buf[c, m - 3] = buf[c, m - 1]
                    tags[c, m - 3] = tags[c, m - 1]
                    m -= 2
                else:
                    break
        count[c] = m


class ReversalStream:
    """The reversals of every element column of a strip over the recorded periods of a window, each tagged
    with its period (:func:`stream_reversals`); :meth:`columns` gives them from a period on, closed with each
    column's running extreme.

    The memory is bounded: a column never holds more than ``max_capacity`` reversals. When one would, the
    closed cycles smaller than a gate are dropped (:func:`drop_small_cycles`; the gate starts at 10⁻³ of each
    column's range and doubles until the fullest column is half empty), and ``gate_fraction`` records the
    largest gate used (0: nothing dropped). With the stress-life exponent ``m`` a dropped cycle carries at
    most ``gate_fraction^m`` of the damage of the column's largest (10⁻²⁴ at 10⁻³ and m = 8). Only a stress
    that reverses at nearly every sample, such as a chattering bed's, fills a column; a column that has no
    closed cycles to drop (a steadily growing swing) may grow past the bound."""

    #: the default bound on a column's reversals (16 bytes each with its tag)
    MAX_CAPACITY = 16384

    def __init__(self, n_columns: int, capacity: int = 64, max_capacity: int = MAX_CAPACITY):
        self.state = np.zeros(n_columns)
        self.direction = np.zeros(n_columns, dtype=np.int64)
        self.count = np.zeros(n_columns, dtype=np.int64)
        self.buf = np.zeros((n_columns, capacity))
        self.tags = np.zeros((n_columns, capacity), dtype=np.int64)
        self.max_capacity = max(int(max_capacity), 8)
        self.gate_fraction = 0.0

    def add(self, s1, period: int) -> None:
        """Stream one period's ``s1`` (time, columns)."""
        s1 = np.ascontiguousarray(s1, dtype=float)
        while True:
            saved = (self.state.copy(), self.direction.copy(), self.count.copy())
            if stream_reversals(s1, self.state, self.direction, self.buf, self.count, period, self.tags):
                return
            self.state, self.direction, self.count = saved
            grow = min(self.buf.shape[1], self.max_capacity - self.buf.shape[1])
            if grow <= 0:
                self._compress()
                if self.count.max() <= self.buf.shape[1] // 2:
                    continue
                grow = self.buf.shape[1]  # nothing to drop (no closed cycles): the bound gives way
            self.buf = np.concatenate([self.buf, np.zeros_like(self.buf[:, :grow])], axis=1)
            self.tags = np.concatenate([self.tags, np.zeros_like(self.tags[:, :grow])], axis=1)

    def _compress(self) -> None:
        """Drop small closed cycles until the fullest column is at most half full (class docstring)."""
        cap = self.buf.shape[1]
        k = self.count
        span = np.array([np.ptp(np.r_[self.buf[c, :k[c]], self.state[c]]) if k[c] else 0.0
                         for c in range(self.buf.shape[0])])
        frac = max(1e-3, self.gate_fraction)
        while True:
            drop_small_cycles(self.buf, self.tags, self.count, frac * span)
            self.gate_fraction = max(self.gate_fraction, frac)
            if self.count.max() <= cap // 2 or frac >= 1.0:
                return
            frac *= 2.0

    def columns(self, first_period: int = 0) -> list:
        """Per column, its reversals from ``first_period`` on, with the running extreme appended."""
        out = []
        for c in range(self.buf.shape[0]):
            k = int(self.count[c])
            sel = self.tags[c, :k] >= first_period
            out.append(np.r_[self.buf[c, :k][sel], self.state[c]] if k else np.zeros(0))
        return out


def element_of_column(column: int) -> int:
    """The element of an element column (four per element)."""
    return column // 4


__all__ = ["ASSUMED", "MEAN_STRESS", "Fatigue", "ReversalStream", "cycles", "drop_small_cycles", "element_of_column",
           "life_hours", "reversals", "stream_reversals"]
