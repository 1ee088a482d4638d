"""Benchmark of the panel solver: the compiled (numba) kernel against a plain-numpy implementation.

One panel strip (``PanelSpec()`` defaults, 60 elements) driven at 13 Hz by the paper-like end motion
of the body model (``ScreenBody.from_paper(xi_x=0.1, z_x=10.0)``, ``Exciter.eccentric(0.04)``, the
first harmonics of ``x1, y1`` on the left end and ``x2, y2`` on the right end), run for exactly
``--cycles`` excitation periods (``SolverSettings(n_cycles=...)``, the last one recorded):

(a) ``simulate_panel`` with the compiled ``kernel.run_segment``: the first call of the process
    (numba JIT or on-disk cache load included) reported separately, then best of ``--repeats``;
(b) the same full ``simulate_panel`` pipeline with ``kernel.run_segment`` replaced by
    ``panel_numpy_baseline.run_segment_numpy`` (the same equations in numpy, vectorised over
    elements/nodes, stepping in a Python loop), best of ``--numpy-repeats`` (1 by default).

``kernel.run_segment`` is wrapped with a timer in both cases, so the time spent stepping is reported
besides the whole call (static solution, stepping, envelopes and filtering). Work is counted in
node-steps = steps × (n_elements + 1).

Targets: numpy / compiled time-stepping ≥ 15×, compiled ≥ 20 million node-steps/s (time stepping),
and the summary metrics of (a) and (b) equal to 1e-6 relative; the script exits with 1 if the
metrics disagree (or a run fails), and reports the speed targets as met or not.

    python benchmarks/bench_panel.py [--cycles 20] [--repeats 5] [--numpy-repeats 1]
"""

from __future__ import annotations

import argparse
import sys
import time
from unittest import mock

from _common import machine_info
from panel_numpy_baseline import run_segment_numpy

from flipflow_opt.body import Exciter, ScreenBody, steady_response
from flipflow_opt.panel import HarmonicEndMotion, PanelSpec, SolverSettings, kernel, simulate_panel

FREQ_HZ = 13.0
METRICS = ("max_deflection_m", "max_displacement_m", "max_velocity_m_s", "max_acceleration_g",
           "max_acceleration_raw_g", "max_stress_pa", "mid_stress_pa", "edge_stress_pa", "stress_range_pa")
TOL = 1e-6
TARGET_RATIO = 15.0
TARGET_RATE = 20e6  # node-steps/s of the compiled time stepping


def end_motion() -> HarmonicEndMotion:
    """First-harmonic end motion at 13 Hz from the body model (left: fixed frame, right: floating frame)."""
    r = steady_response(ScreenBody.from_paper(xi_x=0.1, z_x=10.0), [FREQ_HZ], Exciter.eccentric(0.04))
    return HarmonicEndMotion(FREQ_HZ, r.x1[0], r.y1[0], r.x2[0], r.y2[0])


class Timed:
    """Wraps a ``run_segment`` implementation and accumulates its wall time and calls."""

    def __init__(self, fn):
        self.fn, self.seconds, self.calls = fn, 0.0, 0

    def __call__(self, *args):
        t0 = time.perf_counter()
        try:
            return self.fn(*args)
        finally:
            self.seconds += time.perf_counter() - t0
            self.calls += 1


def timed_run(impl, spec, motion, settings):
    """``(whole-call time, run_segment time, run_segment calls, result)`` of one ``simulate_panel``."""
    timer = Timed(impl)
    with mock.patch.object(kernel, "run_segment", timer):
        t0 = time.perf_counter()
        res = simulate_panel(spec, motion, settings)
        total = time.perf_counter() - t0
    if not res.ok:
        raise RuntimeError(f"simulate_panel failed: {res.status}")
    return total, timer.seconds, timer.calls, res


def best_run(impl, spec, motion, settings, repeats):
    """Best whole-call time and best stepping time over ``repeats`` runs, with the last result."""
    runs = [timed_run(impl, spec, motion, settings) for _ in range(repeats)]
    return min(r[0] for r in runs), min(r[1] for r in runs), runs[-1][2], runs[-1][3]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cycles", type=int, default=20, help="excitation periods for both implementations")
    ap.add_argument("--elements", type=int, default=60, help="elements of the strip")
    ap.add_argument("--repeats", type=int, default=5, help="best of N warm runs of the compiled kernel")
    ap.add_argument("--numpy-repeats", type=int, default=1, help="best of N runs of the numpy baseline")
    args = ap.parse_args(argv)

    print(machine_info())
    import numba

    print(f"numba {numba.__version__}")
    spec = PanelSpec(n_elements=args.elements)
    settings = SolverSettings(formulation="explicit", n_cycles=args.cycles)  # the numpy baseline's scheme
    motion = end_motion()
    nn = spec.n_elements + 1
    print(f"\npanel: PanelSpec() defaults, {spec.n_elements} elements ({nn} nodes), {args.cycles} cycles at "
          f"{FREQ_HZ:g} Hz, end motion from ScreenBody.from_paper(xi_x=0.1, z_x=10.0), Exciter.eccentric(0.04)")

    compiled = kernel.run_segment
    t_first, k_first, _, _ = timed_run(compiled, spec, motion, settings)
    t_c, k_c, calls, r_c = best_run(compiled, spec, motion, settings, args.repeats)
    t_n, k_n, _, r_n = best_run(run_segment_numpy, spec, motion, settings, args.numpy_repeats)
    if r_n.steps != r_c.steps:
        print(f"FAIL: step counts differ ({r_c.steps} compiled, {r_n.steps} numpy)", file=sys.stderr)
        return 1
    steps = r_c.steps
    node_steps = steps * nn
    print(f"steps {steps} (dt = {r_c.dt_s:.6g} s, {r_c.info['n_halvings']} halvings, {calls} run_segment calls), "
          f"node-steps {node_steps:,}")

    print(f"\n{'implementation':34s} {'whole call [s]':>14s} {'stepping [s]':>12s} {'µs/step':>8s} "
          f"{'Mnode-steps/s whole':>19s} {'stepping':>9s}")
    rows = [("(a) compiled, first call", t_first, k_first),
            (f"(a) compiled, best of {args.repeats}", t_c, k_c),
            (f"(b) numpy baseline, best of {args.numpy_repeats}", t_n, k_n)]
    for name, tw, ts in rows:
        print(f"{name:34s} {tw:14.3f} {ts:12.3f} {ts / steps * 1e6:8.2f} {node_steps / tw / 1e6:19.2f} "
              f"{node_steps / ts / 1e6:9.2f}")
    ratio_step, ratio_whole = k_n / k_c, t_n / t_c
    rate = node_steps / k_c
    ok_ratio, ok_rate = ratio_step >= TARGET_RATIO, rate >= TARGET_RATE
    print(f"\nnon-stepping part of a warm call (static solve, envelopes, filter): {(t_c - k_c) * 1e3:.1f} ms")
    print(f"speed-up numpy / compiled, time stepping : {ratio_step:8.1f}x  "
          f"(target >= {TARGET_RATIO:g}x: {'met' if ok_ratio else 'NOT met'})")
    print(f"speed-up numpy / compiled, whole call    : {ratio_whole:8.1f}x")
    print(f"compiled time stepping                   : {rate / 1e6:8.1f} M node-steps/s  "
          f"(target >= {TARGET_RATE / 1e6:g} M: {'met' if ok_rate else 'NOT met'})")

    print(f"\n{'summary metric':24s} {'compiled':>16s} {'numpy':>16s} {'rel. diff':>10s}")
    worst = 0.0
    for key in METRICS:
        a, b = r_c.summary[key], r_n.summary[key]
        d = abs(b - a) / max(abs(a), 1e-300)
        worst = max(worst, d)
        print(f"{key:24s} {a:16.9g} {b:16.9g} {d:10.2e}")
    print(f"largest relative difference: {worst:.2e}  (tolerance {TOL:g})")
    if worst > TOL:
        print("FAIL: the implementations disagree", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
