"""The bed's cost per simulated period at the same mesh and step (the target: at most 1.3× the bare panel's).

The machine's panel (``Design.from_paper()``, no material pressure), one-way with the frames' motion unchanged,
at a fixed element count: two steppers from the same static shape at the same base step (the solver's own for
that shape, its lagged IMEX factor on), advanced ``--periods`` periods by the kernel — the panel alone and the
panel carrying the default plastic bed (``Load(model="bed")``, its weight on at the start). Printed: the steps
taken, the time per period and per step (the best of interleaved repeats), and the ratio, measured in one run.

    python benchmarks/bed_cost.py [--elements 130] [--periods 40] [--repeats 7]
"""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np
from _common import best_of, machine_info

from flipflow_opt.panel import kernel
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.parameters import kernel_parameters
from flipflow_opt.panel.solver import bed_arrays, stable_step, start_shape, static_equilibrium, strip_stepper
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import end_motion


def stepper(panel, motion, settings, bed_kg_m2: float):
    """A strip stepper at the solver's base step of the bare panel's static shape, with a bed of ``bed_kg_m2``."""
    prm = kernel_parameters(panel, settings.formulation, settings.imex_lag_tol)
    xs, ys, _, _ = static_equilibrium(panel, settings)
    period = motion.period_s
    n_per = int(math.ceil(period / (0.8 * settings.safety * stable_step(panel, xs, ys, formulation="imex"))))
    y0 = start_shape(ys, settings)
    bed = bed_arrays(y0, bed_kg_m2, 0.0, prm) if bed_kg_m2 > 0.0 else None
    z = np.zeros_like(xs)
    return strip_stepper(panel, motion, settings, prm, xs, ys, period, period / n_per, xs.copy(), y0, z, z.copy(),
                         bed)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", type=int, default=130)
    ap.add_argument("--periods", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    print(machine_info())
    d = Design.from_paper(coupling="one-way")
    _, _, motion = end_motion(d)
    panel = dataclasses.replace(d.panel, n_elements=args.elements, pressure_pa=0.0)
    bed_kg_m2 = Load(model="bed").bed_mass_kg_m2
    stepper(dataclasses.replace(panel, n_elements=20), motion, d.solver, bed_kg_m2).advance(1)  # compile
    print(f"\n{args.elements} elements, {args.periods} periods, bed {bed_kg_m2:.4g} kg/m²\n")
    print("| load | steps | time [s] | per period [ms] | per step [µs] |")
    print("|---|---:|---:|---:|---:|")
    # interleaved repeats, the best of each (the machine is noisy: both loads see the same conditions)
    best, steps = {"none": float("inf"), "bed": float("inf")}, {}
    for _ in range(args.repeats):
        for name, mass in (("none", 0.0), ("bed", bed_kg_m2)):
            t, (code, n) = best_of(lambda mass=mass: stepper(panel, motion, d.solver, mass).advance(args.periods), 1)
            assert code == kernel.OK, kernel.STATUS_TEXT[code]
            best[name], steps[name] = min(best[name], t), n
    per = {}
    for name in ("none", "bed"):
        t = best[name]
        per[name] = (t / args.periods, t / steps[name])
        print(f"| {name} | {steps[name]} | {t:.2f} | {1e3 * per[name][0]:.1f} | {1e6 * per[name][1]:.2f} |")
    print(f"\nbed / none: {per['bed'][0] / per['none'][0]:.2f}× per period, {per['bed'][1] / per['none'][1]:.2f}× "
          "per step")


if __name__ == "__main__":
    main()
