"""Optuna studies of a :class:`Problem`: samplers, storage, exact budget, resume, local parallelism.

The budget counts finished trials: complete, plus failed with an evaluation failure reason. A trial
whose process is gone (or whose heartbeat stopped) is failed as stale (``stale = True``, with its
``stale_reason``) and not counted: :mod:`flipflow_opt.optimise.liveness`. Workers take a lock around
"count the trials, ask a new one", so several processes can never overshoot the budget; every process
that joins a study takes a join number from the storage and a seed derived from it (:func:`join_study`).
"""

from __future__ import annotations

import datetime
import fcntl
import multiprocessing as mp
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.distributed import AdvisoryLock, is_postgres, redact_url, worker_id
from flipflow_opt.optimise.liveness import claim, fail_stale_trials, heartbeat
from flipflow_opt.optimise.prescreen import (
    DEFAULT_PRESCREEN,
    MAX_TRAIN,
    MIN_TRAIN,
    N_RESTARTS,
    PrescreenedChildGeneration,
    automatic_prescreen,
)
from flipflow_opt.optimise.problem import Problem
from flipflow_opt.optimise.storage_check import CheckedJournalFileBackend, StorageDamaged, check_sqlite
from flipflow_opt.pipeline.cache import code_version

METHODS = ("tpe", "nsga2", "random", "grid", "surrogate")


@dataclass(frozen=True)
class MethodSpec:
    """Search method and its options (``n_doe``, ``tolerance`` and ``max_elasticity`` — pairs
    ``(variable, bound)`` — are the surrogate method's: see :mod:`flipflow_opt.optimise.surrogate_sampler`)."""

    name: str = "tpe"
    n_startup_trials: int = 10
    population_size: int = 20
    grid_points: int = 7
    n_doe: int = 0  # 0: automatic (4·d + 2)
    tolerance: float = 0.005  # surrogate/full-model agreement that stops the surrogate method
    max_elasticity: tuple = ()
    prescreen: int = 0  # NSGA-II: candidates per evaluated child (1: plain NSGA-II; 0: automatic_prescreen)

    def __post_init__(self):
        if self.name not in METHODS:
            raise ParameterError("method", self.name, f"one of {METHODS}")
        if int(self.prescreen) < 0:
            raise ParameterError("method.prescreen", self.prescreen,
                                 "an integer >= 0 (1: plain NSGA-II; 0: automatic, 8 for one objective, 1 for several)")


TPE_MULTIVARIATE = True  # TPE models the variables jointly (code, not config: recorded by sampler_settings)


def derived_seed(seed: int, worker: int) -> int:
    """Seed of worker ``worker`` (0 is the study's own seed)."""
    if worker == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(worker)]).generate_state(1)[0])


def make_sampler(problem: Problem, method: MethodSpec, seed: int):
    """The Optuna sampler of a method."""
    if method.name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=method.n_startup_trials,
                                          multivariate=TPE_MULTIVARIATE)
    if method.name == "nsga2":
        return nsga2_sampler(method.population_size, seed,
                             method.prescreen or automatic_prescreen(len(problem.directions)))
    if method.name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if method.name == "surrogate":
        from flipflow_opt.optimise.surrogate_sampler import SurrogateSampler

        return SurrogateSampler(distributions(problem), problem.directions, seed=seed, n_doe=method.n_doe,
                                tolerance=method.tolerance, max_elasticity=dict(method.max_elasticity))
    # every worker must order the grid alike (a grid point's id is its place in the shuffled grid)
    return _GridSampler(grid_space(problem, method), seed=0)


#: NSGA-II's variation operators: BLX-α crossover (α = 0.5) and Deb's polynomial mutation (distribution index
#: 20) applied to every variable. Optuna's default mutation redraws a variable uniformly over its whole range,
#: which on a thin constraint-active optimum makes NSGA-II little better than random search; a local mutation
#: refines around the parents (docs/benchmarks.md §5 has the comparison and the multi-objective check).
NSGA2_BLX_ALPHA = 0.5
NSGA2_MUTATION_ETA = 20.0


def nsga2_sampler(population_size: int, seed: int | None,
                  prescreen: int = DEFAULT_PRESCREEN) -> optuna.samplers.NSGAIISampler:
    """Optuna's NSGA-II with the operators above (Deb et al. 2002 for the polynomial mutation); each child is
    the best of ``prescreen`` candidates by Gaussian-process surrogates (:mod:`flipflow_opt.optimise.prescreen`;
    1: plain NSGA-II, every candidate evaluated)."""
    from optuna.samplers.nsgaii import BLXAlphaCrossover, PolynomialMutation

    with warnings.catch_warnings():  # PolynomialMutation is marked experimental in Optuna 5
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        sampler = optuna.samplers.NSGAIISampler(seed=seed, population_size=population_size,
                                                crossover=BLXAlphaCrossover(alpha=NSGA2_BLX_ALPHA),
                                                mutation=PolynomialMutation(eta=NSGA2_MUTATION_ETA), mutation_prob=1.0)
    if prescreen > 1:
        # wraps the sampler's own child generation (its operators and random state, which reseed_rng reseeds);
        # the constructor's child_generation_strategy argument would need Optuna's private strategy class
        sampler._child_generation_strategy = PrescreenedChildGeneration(sampler._child_generation_strategy,
                                                                        prescreen, seed=seed)
    return sampler


def sampler_settings(method: MethodSpec) -> dict:
    """The sampler a method runs with, for provenance (the operators are code, not config: a study resumed
    by another version may have run with others, and each trial records its code version)."""
    if method.name == "tpe":
        return {"sampler": "optuna.TPESampler", "n_startup_trials": method.n_startup_trials,
                "multivariate": TPE_MULTIVARIATE}
    if method.name == "nsga2":
        return {"sampler": "optuna.NSGAIISampler", "population_size": method.population_size,
                "crossover": f"BLXAlpha(alpha={NSGA2_BLX_ALPHA:g})", "mutation": f"Polynomial(eta={NSGA2_MUTATION_ETA:g})",
                "mutation_prob": 1.0, "prescreen": method.prescreen,
                **({"prescreen_surrogate": f"GaussianProcess (n_restarts {N_RESTARTS}) on the complete trials of the "
                    f"earlier generations (the last {MAX_TRAIN}, at least {MIN_TRAIN})"} if method.prescreen != 1 else {})}
    if method.name == "random":
        return {"sampler": "optuna.RandomSampler"}
    if method.name == "surrogate":
        return {"sampler": "flipflow_opt.SurrogateSampler", "n_doe": method.n_doe, "tolerance": method.tolerance,
                "max_elasticity": dict(method.max_elasticity)}
    return {"sampler": "optuna.GridSampler", "grid_points": method.grid_points}


class _GridSampler(optuna.samplers.GridSampler):
    """Optuna's grid sampler without its ``study.stop()`` when the grid is exhausted (that call is for
    ``Study.optimize`` only; the workers' budget, capped at the grid size, ends the study here)."""

    def after_trial(self, study, trial, state, values) -> None:
        return None

    def _get_unvisited_grid_ids(self, study) -> list[int]:
        """Optuna's rule, except that a trial failed as stale (its worker was killed) leaves its grid point
        unvisited, so the slot that refills it evaluates that point rather than a duplicate."""
        visited, running = set(), set()
        for t in study._storage.get_all_trials(study._study_id, deepcopy=False):
            if "grid_id" not in t.system_attrs or not self._same_search_space(t.system_attrs["search_space"]):
                continue
            if t.state == TrialState.RUNNING:
                running.add(t.system_attrs["grid_id"])
            elif t.state.is_finished() and not t.user_attrs.get("stale"):
                visited.add(t.system_attrs["grid_id"])
        every = set(range(self._n_min_trials))
        return sorted(every - visited - running) or sorted(every - visited)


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


DEFAULT_HEARTBEAT_S = 10


def open_storage(url: str, *, heartbeat_s: int = DEFAULT_HEARTBEAT_S):
    """Optuna storage from a URL: ``journal:PATH`` (default kind, safe for local processes; checked for a torn
    or damaged record first, see :mod:`flipflow_opt.optimise.storage_check`) or any RDB URL (``sqlite:///…``,
    checked with ``PRAGMA quick_check``; ``postgresql://user:password@host/db``; heartbeat every
    ``heartbeat_s`` seconds, grace period three beats). Raises :class:`StorageDamaged` for a damaged file and
    ParameterError naming the storage (password hidden) when it cannot be opened."""
    try:
        if url.startswith("journal:"):
            from optuna.storages import JournalStorage

            path = Path(url.removeprefix("journal:"))
            path.parent.mkdir(parents=True, exist_ok=True)
            return JournalStorage(CheckedJournalFileBackend(str(path)))
        check_sqlite(url)
        # processes opening a new database create its tables once: under the study-independent schema lock
        lock = ask_lock(url, "__schema__", lock_file(url, "__schema__", None))
        engine = {"engine_kwargs": {"connect_args": {"connect_timeout": 10}, "pool_pre_ping": True}} if is_postgres(url) else {}
        try:
            with lock, warnings.catch_warnings():
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)  # the heartbeat arguments
                return optuna.storages.RDBStorage(url, heartbeat_interval=int(heartbeat_s),
                                                  grace_period=3 * int(heartbeat_s), **engine)
        finally:
            lock.close()
    except StorageDamaged:
        raise
    except Exception as err:  # noqa: BLE001 - any failure to open is a bad storage
        reason = redact_url(str(err).strip().splitlines()[0] if str(err).strip() else "")
        raise ParameterError("storage", redact_url(url),
                             f"a storage that can be opened ({type(err).__name__}: {reason})") from None


def uses_heartbeat(url: str) -> bool:
    """Whether the storage of ``url`` is an RDB with Optuna's heartbeat table (a journal file beats through
    a trial attribute instead: :mod:`flipflow_opt.optimise.liveness`)."""
    return not url.startswith("journal:")


def counted(trials) -> int:
    """Finished trials towards the budget: complete, or failed with an evaluation failure reason."""
    return sum(1 for t in trials if t.state == TrialState.COMPLETE
               or (t.state == TrialState.FAIL and "fail_reason" in t.user_attrs and not t.user_attrs.get("stale")))


def fail_stale(study, *, heartbeat_s: int = DEFAULT_HEARTBEAT_S, rdb: bool | None = None) -> int:
    """Fail the running trials that are stale by :mod:`flipflow_opt.optimise.liveness`'s rules (their process
    is gone, their heartbeat is stale, or they have no owner); returns how many. Call with the ask lock held."""
    if rdb is None:
        rdb = isinstance(study._storage, optuna.storages.RDBStorage)
    return len(fail_stale_trials(study, heartbeat_s=heartbeat_s, rdb=rdb))


class _FileLock:
    """An exclusive ``flock`` on a local file (context manager, reusable); a no-op for ``path = None``."""

    def __init__(self, path: Path | None):
        self._path = path
        self._fh = None

    def __enter__(self):
        if self._path is not None:
            self._fh = open(self._path, "a+")
            fcntl.flock(self._fh, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if self._fh is not None:
            fh, self._fh = self._fh, None
            fcntl.flock(fh, fcntl.LOCK_UN)
            fh.close()
        return False

    def close(self) -> None:
        pass


def run_trial(study, problem: Problem, trial, *, quiet: bool, budget: int) -> bool:
    """Evaluate one asked trial and tell the result (a failed evaluation is a failed trial with its reason).
    Returns False when the result was dropped because another worker had failed the trial as stale."""
    t0 = time.perf_counter()
    try:
        design = problem.design(trial.params)
        rec = problem.evaluate(design)
    except ParameterError as err:
        rec = {"status": f"failed: {err}"}
    corners = rec.pop("robust_corners", None)
    objs, cons = problem.assess(rec)
    try:
        if corners is not None:
            trial.set_user_attr("robust_corners", corners)
        _tell(study, problem, trial, rec, objs, cons, time.perf_counter() - t0, quiet)
    except optuna.exceptions.UpdateFinishedTrialError:  # failed as stale by another worker meanwhile
        if not quiet:
            print(f"  trial {trial.number}: failed as stale by another worker; its result is dropped",
                  file=sys.stderr, flush=True)
        return False
    return True


def _tell(study, problem: Problem, trial, rec: dict, objs, cons, duration_s: float, quiet: bool) -> None:
    trial.set_user_attr("metrics", rec)
    trial.set_user_attr("code_version", code_version())
    trial.set_user_attr("duration_s", duration_s)
    if objs is None:
        trial.set_user_attr("fail_reason", rec["status"].removeprefix("failed: "))
        told = study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
        text = rec["status"]
    else:
        trial.set_user_attr("constraints", cons)
        for i, c in enumerate(cons):  # read by the TPE and NSGA-II samplers (Optuna >= 5)
            trial.set_constraint(f"c{i:02d}", c)
        told = study.tell(trial, objs, skip_if_finished=True)
        feas = all(c <= 0 for c in cons)
        text = ", ".join(f"{o.metric} = {v:.4g}" for o, v in zip(problem.objectives, objs)) + \
            ("" if feas else " (infeasible)")
    if told.user_attrs.get("stale"):  # failed as stale by another worker just before the tell
        raise optuna.exceptions.UpdateFinishedTrialError(f"trial {trial.number} was failed as stale")
    if not quiet:
        print(f"  trial {trial.number}: {text}", file=sys.stderr, flush=True)


def lock_file(storage_url: str, study_name: str, default: str | Path | None = None) -> str | None:
    """The local lock file of a study, shared by every process on the machine whatever its working directory:
    beside the database of a ``sqlite:///`` URL, beside the journal file of a ``journal:`` URL; None for
    PostgreSQL (an advisory lock), else ``default``."""
    if is_postgres(storage_url):
        return None
    if storage_url.startswith("sqlite:///") and storage_url != "sqlite:///:memory:":
        return f"{storage_url.removeprefix('sqlite:///').split('?', 1)[0]}.{study_name}.lock"
    if storage_url.startswith("journal:"):
        return f"{storage_url.removeprefix('journal:')}.ask.lock"
    return str(default) if default is not None else None


def ask_lock(storage_url: str, study_name: str, lock_path: str | None):
    """The lock around "count, ask" (and study creation): a PostgreSQL advisory lock, else a local file lock."""
    if is_postgres(storage_url):
        return AdvisoryLock(storage_url, study_name)
    return _FileLock(Path(lock_path) if lock_path else None)


def _running(trials) -> int:
    """Trials still running (in this process, another, or left by a killed one until failed as stale)."""
    return sum(1 for t in trials if t.state == TrialState.RUNNING)


def _worker(storage_url: str, study_name: str, problem: Problem, method: MethodSpec, budget: int, study_seed: int,
            lock_path: str | None, quiet: bool, heartbeat_s: int = DEFAULT_HEARTBEAT_S, role: str = "run") -> int:
    """Join the study (a join number and a seed of its own), then ask, evaluate and tell until the study holds
    ``budget`` finished trials; returns the trials run here.

    Under the lock, stale trials (:mod:`flipflow_opt.optimise.liveness`) are looked for once per heartbeat and
    whenever running trials hold the rest of the budget; the worker waits while they do, so the slot of a
    killed process's trial is refilled and a live one is waited for."""
    k, seed = join_study(storage_url, study_name, study_seed, lock_path, role=role)
    if not quiet and role == "worker":
        print(f"worker {worker_id()} joined study {study_name!r} as #{k} (seed {seed})", file=sys.stderr, flush=True)
    storage = open_storage(storage_url, heartbeat_s=heartbeat_s)
    sampler = make_sampler(problem, method, seed)
    study = optuna.load_study(study_name=study_name, storage=storage, sampler=sampler)
    should_stop = getattr(sampler, "should_stop", None)  # a sampler may end the study early (converged)
    dists = distributions(problem)
    rdb = uses_heartbeat(storage_url)
    me = worker_id()
    lock = ask_lock(storage_url, study_name, lock_path)
    done, last_check = 0, -float("inf")
    try:
        while True:
            trial = None
            with lock:
                trials = study.get_trials(deepcopy=False)
                running = _running(trials)
                if running and (time.monotonic() - last_check > heartbeat_s or counted(trials) + running >= budget):
                    last_check = time.monotonic()
                    failed = fail_stale_trials(study, heartbeat_s=heartbeat_s, rdb=rdb)
                    for number, reason in failed:
                        if not quiet:
                            print(f"  trial {number}: failed as stale ({reason})", file=sys.stderr, flush=True)
                    if failed:
                        trials = study.get_trials(deepcopy=False)
                        running = _running(trials)
                n_done = counted(trials)
                if n_done >= budget or (should_stop is not None and should_stop(study)):
                    break
                if n_done + running < budget:
                    with warnings.catch_warnings():  # we beat ourselves, in ask-and-tell (not Study.optimize)
                        warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed")
                        trial = study.ask(dists)
                    if rdb:
                        storage.record_heartbeat(trial._trial_id)
                    claim(storage, trial._trial_id, me, seed)
            if trial is None:  # the rest of the budget is running elsewhere: wait for it (or for it to go stale)
                time.sleep(min(1.0, heartbeat_s / 2))
                continue
            with heartbeat(storage, trial._trial_id, heartbeat_s, rdb=rdb):
                done += run_trial(study, problem, trial, quiet=quiet, budget=budget)
    finally:
        lock.close()
    return done


def _worker_entry(args) -> int:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return _worker(*args)


def run_study(problem: Problem, method: MethodSpec, *, storage_url: str, study_name: str, budget: int, seed: int,
              jobs: int = 1, lock_path: str | None = None, quiet: bool = False,
              heartbeat_s: int = DEFAULT_HEARTBEAT_S) -> optuna.Study:
    """Run (or resume) a study to exactly ``budget`` finished trials with ``jobs`` local processes; each joins
    the study and takes its own seed (:func:`join_study`)."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    lock_path = lock_path or lock_file(storage_url, study_name)
    args = [(storage_url, study_name, problem, method, budget, seed, lock_path, quiet, heartbeat_s)
            for _ in range(jobs)]
    if jobs == 1:
        _worker(*args[0])
    else:
        ctx = mp.get_context("fork")
        with ctx.Pool(jobs) as pool:
            pool.map(_worker_entry, args)
    return optuna.load_study(study_name=study_name, storage=open_storage(storage_url, heartbeat_s=heartbeat_s))


JOIN_ATTR = "join:"  # study user attribute ``join:0003`` records the process that joined fourth


def join_study(storage_url: str, study_name: str, study_seed: int, lock_path: str | None = None, *,
               role: str = "run") -> tuple[int, int]:
    """Join a study: take the next join number ``k`` (0, 1, 2, … over every process that ever joined it: runs,
    ``--jobs`` workers, resumes, ``flipflow worker``) under the ask lock, derive this process's seed
    ``derived_seed(study_seed, k)`` and record both (study attribute ``join:000k``). The first process of a
    study uses the study seed itself, so a single uninterrupted run is reproducible; a resume does not repeat
    the designs of the first run. Returns ``(k, seed)``."""
    storage = open_storage(storage_url)
    study = optuna.load_study(study_name=study_name, storage=storage)
    lock = ask_lock(storage_url, study_name, lock_path or lock_file(storage_url, study_name))
    try:
        with lock:
            k = int(study.user_attrs.get("workers_joined", 0))
            study.set_user_attr("workers_joined", k + 1)
            seed = derived_seed(study_seed, k)
            study.set_user_attr(f"{JOIN_ATTR}{k:04d}", {
                "seed": seed, "worker": worker_id(), "role": role,
                "utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")})
    finally:
        lock.close()
    return k, seed


def joins(study) -> list[dict]:
    """Every process that joined the study, in join order: ``{"k", "seed", "worker", "role", "utc"}``."""
    attrs = study.user_attrs
    return [{"k": int(key.removeprefix(JOIN_ATTR)), **attrs[key]}
            for key in sorted(a for a in attrs if a.startswith(JOIN_ATTR))]


def run_worker(problem: Problem, method: MethodSpec, *, storage_url: str, study_name: str, budget: int, seed: int,
               lock_path: str | None = None, quiet: bool = False, heartbeat_s: int = DEFAULT_HEARTBEAT_S) -> int:
    """One worker of a shared study (``flipflow worker``): joins, takes its own derived seed, and runs until
    the study holds exactly ``budget`` finished trials. Returns the trials this worker evaluated."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return _worker(storage_url, study_name, problem, method, budget, seed, lock_path, quiet, heartbeat_s, "worker")


__all__ = ["METHODS", "MethodSpec", "StorageDamaged", "ask_lock", "counted", "derived_seed", "fail_stale",
           "grid_space", "join_study", "joins", "lock_file", "make_sampler", "open_storage", "run_study", "run_trial",
           "run_worker", "uses_heartbeat"]
