"""What the load model does to the machine, one-way and two-way: which panels reach the flip regime.

At ``Design.from_paper()`` — with the frames' motion unchanged (``--coupling one-way``), or on the coupled deck
(``--coupling two-way``, the worse orientation's figures) — for the three load models
(the eq 27 pressure, the plastic bed of the same mass, no material): the machine's panel, a slack × thickness
grid around it, and the feed rate at the machine's panel (0.25–1.5× the paper's 425.78 Pa, as the pressure or
as the bed's mass). Printed per design: the orbit, the panel's filtered acceleration and velocity, its deflection,
stress range and tension-free share, the frames' relative motion and phase, and the bed's figures. The flip
regime is taken as the panel hanging tension-free for part of a period at above 20 g.

The budget is ``--max-cycles`` periods (default 300, below the solver's 800: a table over 40 designs, the chaotic
ones' intervals wider; ``panel_ci_half_width`` is printed).

    python benchmarks/load_regimes.py [--coupling one-way] [--max-cycles 300] [--elements auto] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from _common import machine_info

from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline.batch import evaluate_many
from flipflow_opt.pipeline.design import Design

PAPER_PA = 425.78
SLACKS_MM = (0.0, 1.443, 5.0, 10.0)
THICKNESSES_MM = (3.0, 4.405, 10.0)
FEEDS = (0.25, 0.5, 1.5)


def loads(feed: float = 1.0) -> dict:
    p = feed * PAPER_PA
    return {"pressure": Load(pressure_pa=p), "bed": Load(model="bed", pressure_pa=p), "none": Load(model="none")}


def designs(max_cycles: int, coupling: str = "one-way", elements="auto") -> list[tuple]:
    base = Design.from_paper(coupling=coupling)
    base = dataclasses.replace(base, solver=dataclasses.replace(base.solver, max_cycles=max_cycles),
                               panel=dataclasses.replace(base.panel, n_elements=elements))
    out = []
    for slack in SLACKS_MM:
        for thick in THICKNESSES_MM:
            panel = dataclasses.replace(base.panel, slack_m=slack * 1e-3, thickness_m=thick * 1e-3)
            for name, load in loads().items():
                out.append((name, slack, thick, 1.0, dataclasses.replace(base, panel=panel, load=load)))
    for feed in FEEDS:
        for name, load in loads(feed).items():
            if name != "none":
                out.append((name, 1.443, 4.405, feed, dataclasses.replace(base, load=load)))
    return out


def fmt(v, spec: str) -> str:
    return "—" if v is None else format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max-cycles", type=int, default=300)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--coupling", choices=("one-way", "two-way"), default="one-way")
    ap.add_argument("--elements", default="auto", help="elements per strip, or auto (the solver's resolution)")
    args = ap.parse_args()
    elements = args.elements if args.elements == "auto" else int(args.elements)
    print(machine_info())
    rows = designs(args.max_cycles, args.coupling, elements)
    t0 = time.perf_counter()
    recs = evaluate_many([d for *_, d in rows], processes=args.jobs, cache=None)
    print(f"\n{len(rows)} designs {args.coupling} in {time.perf_counter() - t0:.0f} s (max_cycles {args.max_cycles}, "
          f"elements {args.elements})\n")
    print("| load | slack [mm] | thickness [mm] | feed | orbit | acc. [g] | gross [g] | panel throw | vel. [m/s] | "
          "defl. [mm] | stress range [kPa] | tension-free | rel. x [mm] | phase [°] | bed airborne | throw [mm] | "
          "half-width | flips |")
    print("|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for (name, slack, thick, feed, _), r in zip(rows, recs):
        if r["status"] != "ok":
            print(f"| {name} | {slack:g} | {thick:g} | {feed:g} | {r['status']} |" + " |" * 13)
            continue
        flips = r["panel_tension_free_fraction"] > 0.0 and r["panel_max_acceleration_g"] > 20.0
        throw = r["bed_throw_height_m"]
        print(f"| {name} | {slack:g} | {thick:g} | {feed:g} | {r['panel_orbit']} | "
              f"{r['panel_max_acceleration_g']:.1f} | {r['panel_max_acceleration_gross_g']:.1f} | "
              f"{r['panel_throw_number']:.1f} | {r['panel_max_velocity_m_s']:.2f} | "
              f"{1e3 * r['panel_max_deflection_m']:.1f} | {1e-3 * r['panel_stress_range_pa']:.0f} | "
              f"{r['panel_tension_free_fraction']:.2f} | {1e3 * r['relative_displacement_x_m']:.2f} | "
              f"{r['phase_difference_x_deg']:.0f} | {fmt(r['bed_airborne_fraction'], '.2f')} | "
              f"{fmt(None if throw is None else 1e3 * throw, '.1f')} | {fmt(r['panel_ci_half_width'], '.3f')} | "
              f"{'yes' if flips else 'no'} |", flush=True)


if __name__ == "__main__":
    main()
