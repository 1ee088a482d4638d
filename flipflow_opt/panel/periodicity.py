"""The orbit rules' periodicity check at the period boundaries (shared by the one-way panel solver and the
coupled deck).

The state at a period boundary (positions, then velocities × period) repeats the state k periods earlier,
for some k = 1 … ``max_period``, within ``steady_tol`` on ``confirm`` consecutive boundaries; the smallest such
k is the orbit's period. Positions are compared relative to their largest deviation from the reference (the
static state), velocities relative to their largest value. A difference that still contracts (ratio ρ) is
``err·ρ/(1 − ρ)`` away from the limit cycle, and that tail must pass too; a difference over a divisor of k
that still shrinks means the state is closing in on that shorter orbit, so k does not pass yet.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class PeriodicityCheck:
    """Period-boundary snapshots and the check of the module docstring.

    Parameters
    ----------
    max_period, steady_tol, confirm
        As :class:`flipflow_opt.panel.solver.SolverSettings`.
    reference : array
        The positions the deviations are measured from (the first ``reference.size`` entries of a snapshot).
    """

    def __init__(self, max_period: int, steady_tol: float, confirm: int, reference):
        self.periods = range(1, max_period + 1)
        self.steady_tol = steady_tol
        self.confirm = confirm
        self.reference = np.asarray(reference, float)
        self.snaps = deque(maxlen=max_period + 1)
        self.passes = dict.fromkeys(self.periods, 0)
        self.err_prev = dict.fromkeys(self.periods)
        self.multiple = None

    def add(self, snap) -> None:
        """Record the state at a period boundary."""
        self.snaps.append(np.asarray(snap, float))

    def check(self) -> bool:
        """Check the latest snapshot; True once an orbit is confirmed (its period in :attr:`multiple`)."""
        snap = self.snaps[-1]
        npos = self.reference.size
        scale = max(np.max(np.abs(snap[:npos] - self.reference)), 1e-12)
        scale_v = max(np.max(np.abs(snap[npos:])), 1e-12)
        errs = {}
        for m in self.periods:
            if len(self.snaps) > m:
                d = snap - self.snaps[-1 - m]
                errs[m] = max(np.max(np.abs(d[:npos])) / scale, np.max(np.abs(d[npos:])) / scale_v)
        oks = {}
        for m, err in errs.items():
            prev = self.err_prev[m]
            rho = err / prev if prev else 0.0
            tail = err * rho / (1.0 - rho) if rho < 1.0 else np.inf
            oks[m] = err < self.steady_tol and tail < self.steady_tol
        for m in errs:
            if oks[m] and any(m % d == 0 and self.err_prev[d] and errs[d] < 0.95 * self.err_prev[d]
                              for d in range(1, m) if d in errs):
                oks[m] = False
            self.passes[m] = self.passes[m] + 1 if oks[m] else 0
            self.err_prev[m] = errs[m]
        for m in self.periods:
            if self.passes[m] >= self.confirm:
                self.multiple = m
                return True
        return False
