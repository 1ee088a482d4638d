"""The cost of an evaluation at the default settings (``n_elements = "auto"``, the statistical steady state)
against the fixed 320 elements of model version 4, on the same designs in one run.

Designs: ``Design.from_paper()`` two-way (periodic), and one-way with the frames' motion unchanged the three
panels of the chaotic-panel table in ``docs/panel.md``: as calibrated (the eq 27 pressure), without the material
pressure, and without it at 6 mm of slack. Printed per design and setting: the orbit, the filtered panel
acceleration with its interval, the element count, the wall time and the ratio of the two settings' times.
Last, the strongly chaotic panel's budget stepped with no statistics (``n_cycles = max_cycles``): the floor
under its cost.

    python benchmarks/steady_state_cost.py [--repeats 1]
"""

from __future__ import annotations

import argparse
import dataclasses

from _common import best_of, machine_info

from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import evaluate


def designs() -> dict:
    d = Design.from_paper()
    one = dataclasses.replace(d, coupling="one-way")
    return {"from_paper, two-way": d,
            "one-way, as calibrated": one,
            "one-way, no pressure": dataclasses.replace(one, load=Load(model="none")),
            "one-way, no pressure, 6 mm slack": dataclasses.replace(
                one, load=Load(model="none"), panel=dataclasses.replace(one.panel, slack_m=0.006))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    print(machine_info())
    evaluate(dataclasses.replace(Design.from_paper(), coupling="one-way",
                                 panel=dataclasses.replace(Design.from_paper().panel, n_elements=20)))  # compile
    print("\n| design | setting | elements | orbit | acceleration [g] (95 % interval) | time [s] | ratio |")
    print("|---|---|---:|---|---|---:|---:|")
    for name, d in designs().items():
        times = {}
        for label, n in (("320 elements (v4)", 320), ("auto (default)", "auto")):
            dd = dataclasses.replace(d, panel=dataclasses.replace(d.panel, n_elements=n))
            t, rec = best_of(lambda dd=dd: evaluate(dd), args.repeats)
            times[label] = t
            lo, hi = rec["panel_max_acceleration_g_ci_low"], rec["panel_max_acceleration_g_ci_high"]
            ci = "exact" if lo == hi else f"[{lo:.3g}, {hi:.3g}]"
            ratio = "" if label.startswith("320") else f"{times['320 elements (v4)'] / t:.1f}×"
            print(f"| {name} | {label} | {rec['panel_n_elements']} | {rec['panel_orbit']} | "
                  f"{rec['panel_max_acceleration_g']:.4g} {ci} | {t:.1f} | {ratio} |", flush=True)
    # the floor under the budget: its periods stepped with nothing recorded but the last (no statistics)
    d = designs()["one-way, no pressure, 6 mm slack"]
    fixed = dataclasses.replace(d, solver=dataclasses.replace(d.solver, n_cycles=d.solver.max_cycles))
    t, rec = best_of(lambda: evaluate(fixed), args.repeats)
    print(f"\nstepping floor of that design's budget ({d.solver.max_cycles} periods, n_cycles, no statistics, "
          f"{rec['panel_n_elements']} elements): {t:.1f} s")


if __name__ == "__main__":
    main()
