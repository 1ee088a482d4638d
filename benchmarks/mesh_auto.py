"""``n_elements = "auto"`` against twice its count at the verification points.

Points: ``Design.from_paper()``, a thin (2.5 mm), very slack (30 mm) panel on the same machine, the machine's
panel one-way without the material pressure at its slack and at 6 mm (``benchmarks/steady_state_cost.py``), the base
design and every corner of each optimisation study's box (``benchmarks/study_corners.py``'s points, shared
corners once). For each point, the count the rule resolves (``flipflow_opt/panel/mesh.py``: a 40-element pilot
run's peak tension, the bending length, the slack's fold), then the headline figures at that count and at twice
it. A point passes when every figure (the filtered acceleration, the velocity, the peak, mid-span and edge stresses,
the stress range and the deflection) lies within 1 % of its twice-the-elements value, or, for a design without an
orbit, within the two runs' combined interval (``|a − b| ≤ w_a + w_b``). A point that is ``unsettled`` at either
count has no figure to judge and is listed without a verdict.

    python benchmarks/mesh_auto.py [--processes 2] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from _common import machine_info
from study_corners import optimise_configs, study_points

from flipflow_opt.panel import mesh
from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline.batch import evaluate_many
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import end_motion

FIGURES = ("panel_max_acceleration_g", "panel_max_velocity_m_s", "panel_max_stress_pa", "panel_mid_stress_pa",
           "panel_edge_stress_pa", "panel_stress_range_pa", "panel_max_deflection_m")
TOLERANCE = 0.01


def points():
    paper = Design.from_paper()
    one = dataclasses.replace(paper, coupling="one-way")
    out = {"from_paper": paper,
           "thin 2.5 mm, slack 30 mm": dataclasses.replace(paper, panel=dataclasses.replace(
               paper.panel, thickness_m=0.0025, slack_m=0.030)),
           "one-way, no pressure": dataclasses.replace(one, load=Load(model="none")),
           "one-way, no pressure, 6 mm slack": dataclasses.replace(
               one, load=Load(model="none"), panel=dataclasses.replace(one.panel, slack_m=0.006))}
    seen = set()
    for cfg in optimise_configs():
        for label, d in study_points(cfg):
            key = repr(d)
            if key not in seen:
                seen.add(key)
                out[label] = d
    return out


def resolved_count(d) -> int:
    _, _, motion = end_motion(d)
    return mesh.elements_for(d.panel, mesh.pilot_tension(d.panel, motion, d.solver))


def verdict(a: dict, b: dict) -> tuple[bool, str, float]:
    worst, which, ok = 0.0, "", True
    for k in FIGURES:
        va, vb = a[k], b[k]
        rel = abs(va / vb - 1.0)
        if rel > worst:
            worst, which = rel, k
        if rel > TOLERANCE:
            wa = 0.5 * (a[f"{k}_ci_high"] - a[f"{k}_ci_low"])
            wb = 0.5 * (b[f"{k}_ci_high"] - b[f"{k}_ci_low"])
            if not (abs(va - vb) <= wa + wb and (wa > 0 or wb > 0)):
                ok = False
    return ok, which, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=None)
    args = ap.parse_args()
    print(machine_info())
    pts = points()
    if args.only:
        pts = {k: v for k, v in pts.items() if any(s in k for s in args.only)}
    counts = {name: resolved_count(d) for name, d in pts.items()}
    runs = []
    for name, d in pts.items():
        for n in (counts[name], 2 * counts[name]):
            runs.append(dataclasses.replace(d, panel=dataclasses.replace(d.panel, n_elements=n)))
    t0 = time.perf_counter()
    recs = evaluate_many(runs, processes=args.processes, cache=None)
    wall = time.perf_counter() - t0
    print(f"\n{len(pts)} points, {len(runs)} evaluations in {wall:.0f} s\n")
    print("| point | n (auto) | orbit (n / 2n) | worst figure | change to 2n | verdict")
    print("|---|---:|---|---|---:|---|")
    fails = unjudged = 0
    for i, name in enumerate(pts):
        a, b = recs[2 * i], recs[2 * i + 1]
        if a["status"] != "ok" or b["status"] != "ok":
            print(f"| {name} | {counts[name]} | {a['status']} / {b['status']} | | | failed |")
            fails += 1
            continue
        ok, which, worst = verdict(a, b)
        if "unsettled" in (a["panel_orbit"], b["panel_orbit"]):
            unjudged += 1
            word = "no verdict (unsettled)"
        else:
            fails += not ok
            word = "pass" if ok else "FAIL"
        print(f"| {name} | {counts[name]} | {a['panel_orbit']} / {b['panel_orbit']} | {which.removeprefix('panel_')} "
              f"| {100 * worst:.2f} % | {word} |")
    judged = len(pts) - unjudged
    print(f"\n{judged - fails} of {judged} points pass (1 %, or the combined interval without an orbit); {unjudged} "
          "unsettled at the budget (no figure to judge).")


if __name__ == "__main__":
    main()
