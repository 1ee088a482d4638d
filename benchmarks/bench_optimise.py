"""Full-model evaluations that the surrogate method, TPE, NSGA-II and random search need to come within 1 % of
the grid optimum on the two-variable test problem (k2x, operating frequency, panel stress <= 500 kPa;
20 elements, 10 cycles), then study throughput with --jobs 1 and --jobs 2 (journal file) and with 1, 2 and
4 ``flipflow worker`` processes on one PostgreSQL study (when a server URL is given).

Run: python benchmarks/bench_optimise.py [--seeds 1 2 3 4 5] [--budget 200]
         [--postgres postgresql://user:pw@127.0.0.1/db]   (a role that may create databases)
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np
import pandas as pd
from _common import machine_info

from flipflow_opt.pipeline import evaluate_many
from flipflow_opt.study.config import load_config, parse_config
from flipflow_opt.study.optimise_study import RunOptions, run_optimise_study

TWO = Path(__file__).resolve().parents[1] / "tests" / "data" / "two_variable.toml"
METHODS = ("surrogate", "tpe", "nsga2", "random")


def grid_optimum(n: int = 25) -> float:
    pb = load_config(TWO).build_problem()
    K, F = np.linspace(50_000, 62_000, n), np.linspace(13.0, 13.5, n)
    recs = evaluate_many([pb.design({"k2x": k, "operating_hz": f}) for k in K for f in F], processes=2, quiet=True)
    acc = np.array([r["panel_max_acceleration_g"] for r in recs])
    st = np.array([r["panel_max_stress_pa"] for r in recs])
    return float(np.max(np.where(st <= 500_000.0, acc, -np.inf)))


def evaluations_to_target(method: str, seed: int, budget: int, target: float, root: Path) -> tuple[int | None, float, int]:
    """(evaluations until the best feasible is within 1 % of ``target`` or None, best value, evaluations run)."""
    d = load_config(TWO).model_dump(mode="json")
    d["method"].update(name=method, n_trials=budget)
    d["study"].update(seed=seed, name=f"{method}{seed}")
    out = run_optimise_study(parse_config(d, "bench"), root / f"{method}{seed}", quiet=True)
    df = pd.read_csv(out / "trials.csv").sort_values("trial")
    vals = np.where(df["feasible"], df["panel_max_acceleration_g"], -np.inf)
    hit = np.flatnonzero(np.maximum.accumulate(vals) >= 0.99 * target)
    return (int(hit[0]) + 1 if hit.size else None), float(vals.max()), len(df)


def _fresh_database(url: str) -> tuple[str, callable]:
    import psycopg
    from sqlalchemy.engine import make_url

    base = make_url(url)
    name = f"flipflow_bench_{uuid.uuid4().hex[:8]}"
    info = dict(host=base.host or "127.0.0.1", port=base.port or 5432, user=base.username, password=base.password,
                dbname=base.database)
    with psycopg.connect(**info, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')

    def drop():
        with psycopg.connect(**info, autocommit=True) as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')

    return base.set(database=name).render_as_string(hide_password=False), drop


def full_model_config(root: Path) -> Path:
    """The two-variable problem on the full model (default panel and solver settings)."""
    text = TWO.read_text()
    cheap = "[machine.panel]\nn_elements = 20\n[machine.solver]\nn_cycles = 10\n"
    if cheap not in text:
        raise RuntimeError(f"{TWO} no longer has the cheap settings this benchmark removes")
    p = root / "two_variable_full.toml"
    p.write_text(text.replace(cheap, ""))
    return p


def worker_throughput(url: str, workers: int, trials: int, cwd: Path, config: Path = TWO) -> float:
    """Trials per second of ``workers`` worker processes finishing one study of ``trials`` trials, from the first
    timed trial's start to the last one's end."""
    db, drop = _fresh_database(url)
    try:
        cmd = [sys.executable, "-m", "flipflow_opt.study.cli", "worker", str(config), "--storage", db, "--name", "w",
               "--n-trials", str(trials), "--quiet"]
        # the study is created (and numba's cache warmed) by one short run before timing
        subprocess.run(cmd[:-3] + ["--n-trials", "1", "--quiet"], check=True, cwd=cwd)
        procs = [subprocess.Popen(cmd, cwd=cwd) for _ in range(workers)]
        if any(p.wait() != 0 for p in procs):
            raise RuntimeError("a worker failed")
        # steady-state rate from the storage's own timestamps (process start-up and imports excluded)
        import optuna

        from flipflow_opt.optimise.runner import open_storage

        timed = [t for t in optuna.load_study(study_name="w", storage=open_storage(db)).trials if t.number > 0]
        span = (max(t.datetime_complete for t in timed) - min(t.datetime_start for t in timed)).total_seconds()
        return len(timed) / span
    finally:
        drop()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--budget", type=int, default=200)
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    ap.add_argument("--throughput-trials", type=int, default=40)
    ap.add_argument("--full-model-trials", type=int, default=16, help="trials of the full-model worker throughput")
    ap.add_argument("--postgres", default=os.environ.get("FLIPFLOW_TEST_POSTGRES_URL"),
                    help="PostgreSQL URL of a role that may create databases (default $FLIPFLOW_TEST_POSTGRES_URL)")
    args = ap.parse_args(argv)
    print(machine_info())
    target = grid_optimum()
    print(f"grid optimum (25 x 25, stress <= 500 kPa): {target:.3f} g; 1 % target {0.99 * target:.3f} g")
    root = Path(tempfile.mkdtemp(prefix="bench-opt-"))
    med = {}
    try:
        for method in args.methods:
            counts = []
            for s in args.seeds:
                n, best, ran = evaluations_to_target(method, s, args.budget, target, root)
                counts.append(n)
                print(f"{method:9s} seed {s}: {'not reached' if n is None else f'{n:4d} evaluations'} "
                      f"(best {best:.3f} g in {ran} evaluations)", flush=True)
            reached = [c if c is not None else args.budget + 1 for c in counts]
            med[method] = float(np.median(reached))
            print(f"{method:9s} median evaluations to the target: {med[method]:.0f}"
                  f"{' (not reached counts as budget + 1)' if None in counts else ''}", flush=True)
        if "random" in med:
            for method in [m for m in med if m != "random"]:
                ratio = med[method] / med["random"]
                print(f"{method} / random: {ratio:.2f} (goal <= 0.33: {'met' if ratio <= 1 / 3 else 'NOT met'})")
        cfg = load_config(TWO)
        rates = {}
        for jobs in (1, 2):
            out = root / f"jobs{jobs}"
            t0 = time.perf_counter()
            run_optimise_study(cfg, out, quiet=True, options=RunOptions(n_trials=args.throughput_trials, jobs=jobs))
            rates[jobs] = args.throughput_trials / (time.perf_counter() - t0)
            print(f"journal --jobs {jobs}: {rates[jobs]:.2f} trials/s", flush=True)
        print(f"throughput ratio jobs 2 / jobs 1: {rates[2] / rates[1]:.2f}x")
        if args.postgres:
            for label, config, n in (("cheap model", TWO, args.throughput_trials),
                                     ("full model", full_model_config(root), args.full_model_trials)):
                pg = {}
                for w in (1, 2, 4):
                    pg[w] = worker_throughput(args.postgres, w, n + 1, root, config)
                    print(f"PostgreSQL {w} worker(s), {label}: {pg[w]:.2f} trials/s ({pg[w] / pg[1]:.2f}x one worker)",
                          flush=True)
        else:
            print("PostgreSQL workers: skipped (give --postgres URL or set FLIPFLOW_TEST_POSTGRES_URL)")
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
