"""Optuna studies of a :class:`Problem`: samplers, storage, exact budget, resume, local parallelism.

The budget counts finished trials: complete, plus failed with an evaluation failure reason. A trial
left running by a killed process is failed as stale (``stale = True``) when the study is opened again
and is not counted. Workers take a file lock around "count the trials, ask a new one", so several
local processes can never overshoot the budget; each worker has its own seed derived from the study's.
"""

from __future__ import annotations

import contextlib
import fcntl
import multiprocessing as mp
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.problem import Problem
from flipflow_opt.pipeline.cache import code_version
from flipflow_opt.pipeline.evaluation import evaluate

METHODS = ("tpe", "nsga2", "random", "grid")


@dataclass(frozen=True)
class MethodSpec:
    """Search method and its options."""

    name: str = "tpe"
    n_startup_trials: int = 10
    population_size: int = 20
    grid_points: int = 7

    def __post_init__(self):
        if self.name not in METHODS:
            raise ParameterError("method", self.name, f"one of {METHODS}")


def derived_seed(seed: int, worker: int) -> int:
    """Seed of worker ``worker`` (0 is the study's own seed)."""
    if worker == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(worker)]).generate_state(1)[0])


def make_sampler(problem: Problem, method: MethodSpec, seed: int):
    """The Optuna sampler of a method."""
    if method.name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=method.n_startup_trials, multivariate=True)
    if method.name == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=method.population_size)
    if method.name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.GridSampler(grid_space(problem, method), seed=seed)


def grid_space(problem: Problem, method: MethodSpec) -> dict:
    """The grid of a grid search: ``grid_points`` values per variable (log-spaced where asked)."""
    out = {}
    for v in problem.variables:
        pts = (np.geomspace(v.low, v.high, method.grid_points) if v.log
               else np.linspace(v.low, v.high, method.grid_points))
        out[v.name] = [float(p) for p in pts]
    return out


def distributions(problem: Problem) -> dict:
    """Optuna distributions of the variables."""
    return {v.name: FloatDistribution(v.low, v.high, log=v.log) for v in problem.variables}


def open_storage(url: str):
    """Optuna storage from a URL: ``journal:PATH`` (default kind, safe for local processes) or any RDB URL
    (``sqlite:///…``, ``postgresql://…``). Raises ParameterError naming the storage on failure."""
    try:
        if url.startswith("journal:"):
            from optuna.storages import JournalStorage
            from optuna.storages.journal import JournalFileBackend

            path = Path(url.removeprefix("journal:"))
            path.parent.mkdir(parents=True, exist_ok=True)
            return JournalStorage(JournalFileBackend(str(path)))
        return optuna.storages.RDBStorage(url, heartbeat_interval=10, grace_period=30)
    except Exception as err:  # noqa: BLE001 - any failure to open is a bad storage
        raise ParameterError("storage", url, f"a storage that can be opened ({type(err).__name__}: {err})") from None


def counted(trials) -> int:
    """Finished trials towards the budget: complete, or failed with an evaluation failure reason."""
    return sum(1 for t in trials if t.state == TrialState.COMPLETE
               or (t.state == TrialState.FAIL and "fail_reason" in t.user_attrs and not t.user_attrs.get("stale")))


def fail_stale(study) -> int:
    """Fail every trial left RUNNING (by a killed process) as stale; returns how many."""
    n = 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study._storage.set_trial_user_attr(t._trial_id, "stale", True)
        study._storage.set_trial_state_values(t._trial_id, state=TrialState.FAIL)
        n += 1
    return n


@contextlib.contextmanager
def _file_lock(path: Path | None):
    if path is None:
        yield
        return
    with open(path, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def run_trial(study, problem: Problem, trial, *, quiet: bool, budget: int) -> None:
    """Evaluate one asked trial and tell the result (a failed evaluation is a failed trial with its reason)."""
    t0 = time.perf_counter()
    try:
        design = problem.design(trial.params)
        rec = evaluate(design)
    except ParameterError as err:
        rec = {"status": f"failed: {err}"}
    objs, cons = problem.assess(rec)
    trial.set_user_attr("metrics", rec)
    trial.set_user_attr("code_version", code_version())
    trial.set_user_attr("duration_s", time.perf_counter() - t0)
    if objs is None:
        trial.set_user_attr("fail_reason", rec["status"].removeprefix("failed: "))
        study.tell(trial, state=TrialState.FAIL)
        text = rec["status"]
    else:
        trial.set_user_attr("constraints", cons)
        for i, c in enumerate(cons):  # read by the TPE and NSGA-II samplers (Optuna >= 5)
            trial.set_constraint(f"c{i:02d}", c)
        study.tell(trial, objs)
        feas = all(c <= 0 for c in cons)
        text = ", ".join(f"{o.metric} = {v:.4g}" for o, v in zip(problem.objectives, objs)) + \
            ("" if feas else " (infeasible)")
    if not quiet:
        print(f"  trial {trial.number}: {text}", file=sys.stderr, flush=True)


def _worker(storage_url: str, study_name: str, problem: Problem, method: MethodSpec, budget: int, seed: int,
            lock_path: str | None, quiet: bool) -> int:
    storage = open_storage(storage_url)
    sampler = make_sampler(problem, method, seed)
    study = optuna.load_study(study_name=study_name, storage=storage, sampler=sampler)
    should_stop = getattr(sampler, "should_stop", None)  # a sampler may end the study early (converged)
    dists = distributions(problem)
    done = 0
    while True:
        with _file_lock(Path(lock_path) if lock_path else None):
            trials = study.get_trials(deepcopy=False)
            running = sum(1 for t in trials if t.state == TrialState.RUNNING)
            if counted(trials) + running >= budget:
                break
            if should_stop is not None and should_stop(study):
                break
            trial = study.ask(dists)
        run_trial(study, problem, trial, quiet=quiet, budget=budget)
        done += 1
    return done


def _worker_entry(args) -> int:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return _worker(*args)


def run_study(problem: Problem, method: MethodSpec, *, storage_url: str, study_name: str, budget: int, seed: int,
              jobs: int = 1, lock_path: str | None = None, quiet: bool = False) -> optuna.Study:
    """Run (or resume) a study to exactly ``budget`` finished trials with ``jobs`` local processes."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    args = [(storage_url, study_name, problem, method, budget, derived_seed(seed, j), lock_path, quiet)
            for j in range(jobs)]
    if jobs == 1:
        _worker(*args[0])
    else:
        ctx = mp.get_context("fork")
        with ctx.Pool(jobs) as pool:
            pool.map(_worker_entry, args)
    return optuna.load_study(study_name=study_name, storage=open_storage(storage_url))


__all__ = ["METHODS", "MethodSpec", "counted", "derived_seed", "fail_stale", "grid_space", "make_sampler",
           "open_storage", "run_study", "run_trial"]
