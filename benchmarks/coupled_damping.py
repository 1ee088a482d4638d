"""How rubber damping trades panel acceleration against stress, one-way against two-way (the paper's question).

``Design.from_paper()`` at z = 10 and 13 Hz for ξ = 0.03 … 0.2 (``--xi``), evaluated with ``coupling =
"one-way"`` and ``"two-way"`` at ``--elements`` (320, the mesh-converged default): the headline panel
acceleration, stress and stress range (the studies' cap), each orientation's acceleration, the relative
amplitude ``|x1 − x2|`` and the orbit; then the fall from the first to the last ξ of each, beside the
paper's (acceleration −11.8 % in the text, −18 % in Fig 11; stress −1.2 %). Runs the designs in ``--jobs``
processes.

    python benchmarks/coupled_damping.py [--xi 0.03 0.05 0.1 0.15 0.2] [--elements 320] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
from concurrent.futures import ProcessPoolExecutor

from _common import machine_info

from flipflow_opt.body.params import ScreenBody
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import evaluate

KEYS = ("panel_max_acceleration_g", "panel_max_stress_pa", "panel_stress_range_pa",
        "panel_fixed_to_floating_max_acceleration_g", "panel_floating_to_fixed_max_acceleration_g",
        "relative_displacement_x_m", "panel_orbit")


def design(xi, coupling, n):
    base = Design.from_paper()
    return dataclasses.replace(base, body=ScreenBody.from_paper(xi_x=xi, z_x=10.0), coupling=coupling,
                               panel=dataclasses.replace(base.panel, n_elements=n))


def run(args):
    xi, coupling, n = args
    rec = evaluate(design(xi, coupling, n))
    return xi, coupling, {k: rec.get(k) for k in KEYS} | {"status": rec["status"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--xi", type=float, nargs="+", default=[0.03, 0.05, 0.1, 0.15, 0.2])
    ap.add_argument("--elements", type=int, default=320)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    print(machine_info())
    jobs = [(xi, c, args.elements) for c in ("one-way", "two-way") for xi in args.xi]
    with ProcessPoolExecutor(args.jobs) as ex:
        out = list(ex.map(run, jobs))
    print("\n| coupling | ξ | panel max acc. [g] | max stress [kPa] | stress range [kPa] | fixed→floating [g] | "
          "floating→fixed [g] | |x1 − x2| [mm] | orbit |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    res = {}
    for xi, c, r in out:
        res[(c, xi)] = r
        if r["status"] != "ok":
            print(f"| {c} | {xi:g} | {r['status']} |")
            continue
        ff = r["panel_floating_to_fixed_max_acceleration_g"]
        print(f"| {c} | {xi:g} | {r['panel_max_acceleration_g']:.2f} | {r['panel_max_stress_pa'] / 1e3:.1f} | "
              f"{r['panel_stress_range_pa'] / 1e3:.1f} | {r['panel_fixed_to_floating_max_acceleration_g']:.2f} | "
              f"{'—' if ff is None else f'{ff:.2f}'} | "
              f"{1e3 * r['relative_displacement_x_m']:.3f} | {r['panel_orbit']} |")
    lo, hi = min(args.xi), max(args.xi)
    print(f"\nfall from ξ = {lo:g} to {hi:g} (paper: acceleration −11.8 % text / −18 % Fig 11, stress −1.2 %):")
    for c in ("one-way", "two-way"):
        a, b = res[(c, lo)], res[(c, hi)]
        if a["status"] == b["status"] == "ok":
            fa = 100 * (b["panel_max_acceleration_g"] / a["panel_max_acceleration_g"] - 1)
            fs = 100 * (b["panel_max_stress_pa"] / a["panel_max_stress_pa"] - 1)
            fg = 100 * (b["panel_stress_range_pa"] / a["panel_stress_range_pa"] - 1)
            fr = 100 * (b["relative_displacement_x_m"] / a["relative_displacement_x_m"] - 1)
            print(f"  {c}: acceleration {fa:+.1f} %, stress {fs:+.1f} %, stress range {fg:+.1f} %, "
                  f"|x1 − x2| {fr:+.1f} %")


if __name__ == "__main__":
    main()
