"""NSGA-II pre-screening on the three-objective design study ``studies/pareto.toml`` (maximise panel
acceleration, minimise panel stress and fixed-frame acceleration under their caps): the hypervolume of the
feasible trials after the study's budget, plain NSGA-II (``prescreen = 1``) against pre-screened, per seed.
The evidence behind ``prescreen = 0`` (automatic) running several objectives as plain NSGA-II
(docs/benchmarks.md §5).

Run: python benchmarks/bench_pareto_prescreen.py [--seeds 0 2 3] [--prescreen 1 8] [--jobs 1]
(about 1.5 min per study with --jobs 1)
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from _common import hypervolume, machine_info

from flipflow_opt.study.config import load_config, parse_config
from flipflow_opt.study.optimise_study import RunOptions, run_optimise_study

PARETO = Path(__file__).resolve().parents[1] / "studies" / "pareto.toml"
#: hypervolume reference point in the minimised objectives: −acceleration [g], stress [kPa], frame acceleration [g]
REFERENCE = (0.0, 1000.0, 2.0)


def front_hypervolume(trials: pd.DataFrame) -> tuple[float, float]:
    """Hypervolume of the feasible complete trials (objectives of ``studies/pareto.toml``) and their best
    panel acceleration [g]."""
    f = trials[trials["feasible"] & (trials["state"] == "COMPLETE")]
    F = np.column_stack([-f["panel_max_acceleration_g"], f["panel_max_stress_pa"] / 1e3,
                         f["fixed_frame_acceleration_x_g"]])
    return hypervolume(F, REFERENCE), float(f["panel_max_acceleration_g"].max())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 2, 3])
    ap.add_argument("--prescreen", type=int, nargs="+", default=[1, 8])
    ap.add_argument("--jobs", type=int, default=1)  # 1: deterministic (parallel workers depend on timing)
    args = ap.parse_args(argv)
    base = load_config(PARETO).model_dump(mode="json")
    objectives = [o["metric"] for o in base["objectives"]]
    if objectives != ["panel_max_acceleration_g", "panel_max_stress_pa", "fixed_frame_acceleration_x_g"]:
        print(f"studies/pareto.toml's objectives changed ({objectives}): update REFERENCE", file=sys.stderr)
        return 2
    print(machine_info())
    print(f"studies/pareto.toml, {base['method']['n_trials']} trials, --jobs {args.jobs}; hypervolume of the "
          f"feasible trials, reference {REFERENCE} (-g, kPa, g)")
    print(f"{'seed':>4s} " + " ".join(f"{f'prescreen {k}':>22s}" for k in args.prescreen))
    with tempfile.TemporaryDirectory(prefix="bench-pareto-") as root:
        for seed in args.seeds:
            row = []
            for k in args.prescreen:
                data = {**base, "study": {**base["study"], "seed": seed}, "method": {**base["method"], "prescreen": k}}
                cfg = parse_config(data, "pareto")
                out = run_optimise_study(cfg, Path(root) / f"s{seed}-k{k}", quiet=True,
                                         options=RunOptions(jobs=args.jobs))
                hv, best = front_hypervolume(pd.read_csv(out / "trials.csv"))
                row.append(f"{hv:10.0f} ({best:5.1f} g)")
            print(f"{seed:4d} " + " ".join(f"{c:>22s}" for c in row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
