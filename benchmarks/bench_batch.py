"""Designs per second of ``evaluate_many`` for a batch of 32 designs with 1 and 2 processes.

Run: python benchmarks/bench_batch.py [--n 32] [--elements 60]
The designs are ``Design.from_paper()`` with the damping ratio xi_x spread over [0.05, 0.20] (so no
two are alike); the cache is off. Prints both rates and their ratio (target >= 1.7x on 2 cores).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

import numpy as np
from _common import machine_info

from flipflow_opt.pipeline import Design, evaluate, evaluate_many


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--elements", type=int, default=60)
    args = ap.parse_args(argv)
    print(machine_info())
    base = Design.from_paper()
    base = dataclasses.replace(base, panel=dataclasses.replace(base.panel, n_elements=args.elements))
    designs = [dataclasses.replace(base, body=dataclasses.replace(base.body, xi_x=float(x)))
               for x in np.linspace(0.05, 0.20, args.n)]
    evaluate(designs[0])  # JIT/cache warm-up outside the timing
    rates, recs = {}, {}
    for procs in (1, 2):
        t0 = time.perf_counter()
        recs[procs] = evaluate_many(designs, processes=procs, cache=None, quiet=True)
        dt = time.perf_counter() - t0
        rates[procs] = args.n / dt
        failed = sum(r["status"] != "ok" for r in recs[procs])
        print(f"processes {procs}: {dt:7.2f} s for {args.n} designs = {rates[procs]:.3f} designs/s ({failed} failed)")
    same = recs[1] == recs[2]
    ratio = rates[2] / rates[1]
    print(f"ratio 2 / 1 processes: {ratio:.2f}x  (target >= 1.7x: {'met' if ratio >= 1.7 else 'NOT met'})")
    print(f"records identical between 1 and 2 processes: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
