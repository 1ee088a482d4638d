"""The IMEX formulation of the panel against the explicit one (``SolverSettings.formulation``).

1. Stable step [µs] at the static state of ``Design.from_paper()``'s panel for 60–480 elements: explicit
   with the default damping, with bending off, with η = 0, with both off; IMEX at the default damping.
   Slopes of log dt against log h.
2. Cost of one step (µs, node-steps per second) of both kernels, ``kernel.run_segment`` timed alone over a
   run of ``--periods`` excitation periods each (``n_cycles``), and their ratio.
3. Equal accuracy: ``evaluate`` of ``Design.from_paper()`` with both formulations at ``--elements``
   (default 120; ``--elements 240`` takes minutes for the explicit one): wall time, its ratio, and every
   reported peak of both (they must agree within 2 %).

    python benchmarks/bench_imex.py [--elements 120] [--periods 6]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from unittest import mock

import numpy as np
from _common import machine_info
from bench_panel import Timed

from flipflow_opt.panel import SolverSettings, kernel, simulate_panel, stable_step, static_equilibrium
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import end_motion, evaluate

COUNTS = (60, 120, 240, 480)
PEAKS = ("panel_max_acceleration_g", "panel_max_displacement_m", "panel_max_velocity_m_s", "panel_mid_stress_pa",
         "panel_edge_stress_pa")


def stable_steps(panel):
    rows = {"explicit": [], "explicit, bending off": [], "explicit, eta = 0": [], "explicit, both off": [],
            "imex": []}
    variants = {"explicit": ({}, "explicit"), "explicit, bending off": ({"bending": False}, "explicit"),
                "explicit, eta = 0": ({"loss_factor": 0.0}, "explicit"),
                "explicit, both off": ({"bending": False, "loss_factor": 0.0}, "explicit"), "imex": ({}, "imex")}
    for n in COUNTS:
        for name, (kw, form) in variants.items():
            sp = dataclasses.replace(panel, n_elements=n, **kw)
            x, y, _, _ = static_equilibrium(sp)
            rows[name].append(stable_step(sp, x, y, formulation=form))
    h = np.array([panel.reference_length_m / n for n in COUNTS])
    print("\n| setting | " + " | ".join(f"{n} el." for n in COUNTS) + " | slope |")
    print("|---|" + "---:|" * (len(COUNTS) + 1))
    for name, dts in rows.items():
        slope = np.polyfit(np.log(h), np.log(dts), 1)[0]
        print(f"| {name} | " + " | ".join(f"{1e6 * d:.3g}" for d in dts) + f" | {slope:.2f} |")


def step_cost(design, periods):
    print("\n| elements | explicit µs/step | IMEX µs/step | ratio | explicit M node-steps/s | IMEX M node-steps/s |")
    print("|---:|---:|---:|---:|---:|---:|")
    motion = end_motion(design)[-1]
    for n in (120, 240):
        panel = dataclasses.replace(design.panel, n_elements=n)
        out = {}
        for form in ("explicit", "imex"):
            settings = SolverSettings(formulation=form, n_cycles=periods)
            simulate_panel(panel, motion, dataclasses.replace(settings, n_cycles=1))  # compile / load
            timer = Timed(kernel.run_segment)  # the stepping alone, as benchmarks/bench_panel.py
            with mock.patch.object(kernel, "run_segment", timer):
                r = simulate_panel(panel, motion, settings)
            out[form] = (timer.seconds / r.steps, r.steps * (n + 1) / timer.seconds)
        (ue, re_), (ui, ri) = out["explicit"], out["imex"]
        print(f"| {n} | {1e6 * ue:.1f} | {1e6 * ui:.1f} | {ui / ue:.2f} | {re_ / 1e6:.2f} | {ri / 1e6:.2f} |")


def equal_accuracy(design, n):
    d = dataclasses.replace(design, panel=dataclasses.replace(design.panel, n_elements=n))
    res = {}
    for form in ("explicit", "imex"):
        dd = dataclasses.replace(d, solver=dataclasses.replace(d.solver, formulation=form))
        evaluate(dataclasses.replace(dd, panel=dataclasses.replace(dd.panel, n_elements=20)))  # compile / load
        t0 = time.perf_counter()
        m = evaluate(dd)
        res[form] = (time.perf_counter() - t0, m)
    (we, me), (wi, mi) = res["explicit"], res["imex"]
    print(f"\nevaluate(Design.from_paper()) at {n} elements: explicit {we:.2f} s, IMEX {wi:.2f} s, "
          f"explicit / IMEX = {we / wi:.2f}; orbits {me['panel_orbit']} / {mi['panel_orbit']}")
    print("| peak | explicit | IMEX | IMEX / explicit − 1 |")
    print("|---|---:|---:|---:|")
    worst = 0.0
    for k in PEAKS:
        dev = mi[k] / me[k] - 1
        worst = max(worst, abs(dev))
        print(f"| {k} | {me[k]:.5g} | {mi[k]:.5g} | {100 * dev:+.2f} % |")
    print(f"largest difference {100 * worst:.2f} % ({'within' if worst < 0.02 else 'NOT within'} 2 %)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=120)
    ap.add_argument("--periods", type=int, default=6)
    args = ap.parse_args()
    print(machine_info())
    design = Design.from_paper()
    stable_steps(design.panel)
    step_cost(design, args.periods)
    equal_accuracy(design, args.elements)


if __name__ == "__main__":
    main()
