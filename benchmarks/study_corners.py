"""Verification at the design points the optimisation studies use, on the model they rank designs by.

For every optimisation config given (default: every ``kind = "optimise"`` study under ``studies/``) the
points are the base design and every corner of the config's box, with the config's ties (corners shared by
several studies are evaluated once). Each point is evaluated three ways:

- ``base``: the config's own settings (the default mesh and settling rules);
- ``mesh``: ``--mesh-factor`` (2) × the elements;
- ``settle``: a stricter settling rule, the cycle cap ``1.5 × max_cycles + 1`` and ``steady_tol / 10``.

Printed per point: the orbit and the figures the studies rank or cap (the filtered panel acceleration, the
stress range, the peak stress) with the panel's displacement and velocity at each setting, and the largest
relative change of those figures from ``base``. The verdict is the largest change over the points that settle at every
setting; a point that does not is listed with its figures and left out (studies treat it as infeasible).
Not a timing benchmark; wall time per setting is printed.

    python benchmarks/study_corners.py [studies/quickstart.toml ...] [--processes 2] [--mesh-factor 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import time
from pathlib import Path

from _common import machine_info

from flipflow_opt.pipeline.batch import evaluate_many
from flipflow_opt.pipeline.cache import design_key
from flipflow_opt.study.config import load_config

FIGURES = {"acc. [g]": ("panel_max_acceleration_g", 1.0), "range [kPa]": ("panel_stress_range_pa", 1e-3),
           "max σ [kPa]": ("panel_max_stress_pa", 1e-3), "disp. [mm]": ("panel_max_displacement_m", 1e3),
           "vel. [m/s]": ("panel_max_velocity_m_s", 1.0)}
STUDIES = Path(__file__).resolve().parent.parent / "studies"


def optimise_configs() -> list[Path]:
    """The optimisation studies under ``studies/``."""
    out = []
    for p in sorted(STUDIES.glob("*.toml")):
        if load_config(p).study.kind == "optimise":
            out.append(p)
    return out


def study_points(path: Path):
    """``(label, design)``: the base design and the corners of the config's box (ties applied)."""
    problem = load_config(path).build_problem()
    yield f"{path.stem}: base", problem.base
    names = [v.name for v in problem.variables]
    for corner in itertools.product(*[(v.low, v.high) for v in problem.variables]):
        label = ", ".join(f"{n} {x:g}" for n, x in zip(names, corner))
        yield f"{path.stem}: {label}", problem.design(dict(zip(names, corner)))


def variants(d, mesh_factor: int):
    s = d.solver
    finer = dataclasses.replace(d.panel, n_elements=mesh_factor * d.panel.n_elements)
    return {"base": d,
            "mesh": dataclasses.replace(d, panel=finer),
            "settle": dataclasses.replace(d, solver=dataclasses.replace(
                s, max_cycles=int(1.5 * s.max_cycles) + 1, steady_tol=s.steady_tol / 10))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("configs", nargs="*", type=Path)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--mesh-factor", type=int, default=2)
    args = ap.parse_args()
    print(machine_info())
    configs = args.configs or optimise_configs()
    pts, seen = [], {}
    for path in configs:
        for label, d in study_points(path):
            key = design_key(d)
            if key in seen:
                seen[key][0].append(label)
            else:
                seen[key] = ([label], d)
                pts.append(key)
    kinds = ("base", "mesh", "settle")
    recs = {}
    for kind in kinds:
        designs = [variants(seen[k][1], args.mesh_factor)[kind] for k in pts]
        t0 = time.perf_counter()
        for k, r in zip(pts, evaluate_many(designs, processes=args.processes, cache=None, quiet=True)):
            recs[(k, kind)] = r
        print(f"{kind}: {len(designs)} evaluations in {time.perf_counter() - t0:.0f} s", flush=True)
    v0 = variants(seen[pts[0]][1], args.mesh_factor)
    base, settle = v0["base"], v0["settle"].solver
    print(f"\nbase: {base.panel.n_elements} elements, cap {base.solver.max_cycles}, tol {base.solver.steady_tol:g}; "
          f"mesh: {v0['mesh'].panel.n_elements} elements; settle: cap {settle.max_cycles}, "
          f"tol {settle.steady_tol:g}; coupling {base.coupling}\n")
    print("| point | orbit (base / mesh / settle) | " + " | ".join(f"{h} base / mesh / settle" for h in FIGURES)
          + " | largest change: mesh | settle |")
    print("|---|---|" + "---:|" * (len(FIGURES) + 2))
    worst = {"mesh": (0.0, ""), "settle": (0.0, "")}
    left_out = []
    for k in pts:
        labels, _ = seen[k]
        rows = [recs[(k, kind)] for kind in kinds]
        name = " = ".join(labels)
        if any(r["status"] != "ok" for r in rows):
            print(f"| {name} | " + " / ".join(r["status"] for r in rows) + " |" + " |" * (len(FIGURES) + 2))
            left_out.append(name)
            continue
        cells = [" / ".join(f"{r[m] * s:.4g}" for r in rows) for m, s in FIGURES.values()]
        settled = all(x["panel_converged"] for x in rows)
        if not settled:
            left_out.append(name)
        changes = []
        for kind, r in zip(kinds[1:], rows[1:]):
            ch = max(abs(r[m] / rows[0][m] - 1) for m, _ in FIGURES.values() if rows[0][m])
            changes.append(f"{100 * ch:.2f} %")
            if settled and ch > worst[kind][0]:
                worst[kind] = (ch, name)
        print(f"| {name} | " + " / ".join(r["panel_orbit"] for r in rows) + " | " + " | ".join(cells)
              + " | " + " | ".join(changes) + " |")
    print()
    for kind, (ch, name) in worst.items():
        print(f"largest change, {kind}, over the points that settle at every setting: {100 * ch:.2f} % ({name})")
    print(f"left out (failed or unsettled at a setting): {len(left_out)} of {len(pts)}"
          + "".join(f"\n  {n}" for n in left_out))


if __name__ == "__main__":
    main()
