"""Surrogate pre-screening of NSGA-II's offspring (``method = "nsga2"``, ``prescreen = K``).

NSGA-II (Deb et al. 2002) spends one full-model evaluation on every child its variation operators make. With
pre-screening, each child is the best of ``K`` candidates made by the same operators (parent selection,
crossover, mutation), judged by Gaussian-process surrogates of every objective and constraint fitted on the
trials of the earlier generations; selection, ranking and the population stay NSGA-II's. This is the pre-selection
scheme of surrogate-assisted evolutionary algorithms (Jin 2011, *Swarm Evol. Comput.* 1, 61–70; Emmerich,
Giannakoglou and Naujoks 2006, *IEEE TEVC* 10, 421–439). ``K = 1`` is plain NSGA-II.

Judging candidates: NSGA-II's own constrained domination (Deb 2000), on the surrogates' predicted means:

1. predicted feasible (every predicted constraint value ``≤ 0``) before predicted infeasible;
2. among the predicted infeasible, the lower sum of predicted violations first;
3. among the predicted feasible, the lower additive-ε distance to the evaluated feasible front (Zitzler et
   al. 2003): ``min_p max_i (f̂_i − p_i) / r_i`` with every objective turned into a minimisation and ``r_i``
   the objective's range over the evaluated trials; negative means the candidate is predicted to dominate a
   point of the front. For one objective this is the predicted objective itself. With no feasible trial yet,
   all predicted-feasible candidates tie and the first wins.

Ties keep the operators' order, so the first candidate (the one plain NSGA-II would have evaluated) wins.
The surrogates are fitted once per generation, on the complete trials of the generations before it (the most
recent ``max_train``), not on siblings of the children being made. When they cannot be built (fewer trials
than ``min_train``, fewer than two or more than six variables, a variable that is not continuous, a fit that
fails) the first candidate is taken, i.e. plain NSGA-II.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from optuna.distributions import BaseDistribution, FloatDistribution
from optuna.study import StudyDirection
from optuna.trial import FrozenTrial, TrialState

from flipflow_opt.optimise.optuna_adapter import nsga2_generation
from flipflow_opt.optimise.pareto import nondominated_mask
from flipflow_opt.optimise.surrogate_sampler import _Box, _constraints
from surrogates.errors import SurrogateError
from surrogates.multivariate import MAX_DIM, MIN_DIM, GaussianProcess

#: Default number of candidates per evaluated child (one objective), and the training-set bounds of the surrogates.
DEFAULT_PRESCREEN = 8
MIN_TRAIN = 6
MAX_TRAIN = 120
#: Random starts of each Gaussian-process fit besides the default start (the GP's own default is 5: a ranking
#: of candidates needs less than an optimiser's model, and the fits are the cost of pre-screening)
N_RESTARTS = 1


def automatic_prescreen(n_objectives: int) -> int:
    """``prescreen = 0`` (automatic): :data:`DEFAULT_PRESCREEN` for one objective, 1 (plain NSGA-II) for several.

    On the three-objective ``studies/pareto.toml`` the ε rule concentrated the children and lost hypervolume
    in two of three seeds (docs/benchmarks.md §5), while it cut the single-objective benchmark's evaluations by
    60 %; so several objectives pre-screen only when asked."""
    return DEFAULT_PRESCREEN if int(n_objectives) == 1 else 1


def nondominated(points: np.ndarray) -> np.ndarray:
    """The points (p, n_obj) that no other point dominates (all objectives minimised; duplicates kept once)."""
    P = np.unique(np.asarray(points, float).reshape(len(points), -1), axis=0)
    return P[nondominated_mask(P)]


def additive_epsilon(F: np.ndarray, points: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Additive-ε distance of points ``F`` (m, n_obj) to the non-dominated front of ``points`` (p, n_obj), all
    objectives minimised: ``ε_k = min_p max_i (F_ki − front_pi) / scale_i`` (Zitzler et al. 2003, *IEEE TEVC*
    7, 117–132). ``ε < 0``: the point dominates a front point by ``|ε|`` (in units of ``scale``) in every
    objective; ``ε > 0``: it must improve by ``ε`` in every objective to reach the front. No points: zeros."""
    F = np.atleast_2d(np.asarray(F, float))
    points = np.asarray(points, float)
    if points.size == 0:
        return np.zeros(len(F))
    front = nondominated(points.reshape(-1, F.shape[1]))
    return np.min(np.max((F[:, None, :] - front[None, :, :]) / np.asarray(scale, float), axis=2), axis=1)


class _Surrogates:
    """Predicted means of every objective (as minimisations) and constraint at unit-box points.

    A column (objective or constraint) that is constant over the training trials is predicted as that constant;
    trials with a non-finite objective or constraint value are left out."""

    def __init__(self, box: _Box, trials: Sequence[FrozenTrial], signs: np.ndarray, seed: int):
        C = [_constraints(t) for t in trials]
        m = len(C[-1]) if C else 0  # the newest trial's constraints (a trial without them is left out)
        keep = [i for i, c in enumerate(C) if len(c) == m]
        F = np.array([trials[i].values for i in keep], float).reshape(len(keep), len(signs)) * signs
        C = np.array([C[i] for i in keep], float).reshape(len(keep), m)
        U = np.array([box.u_of_z(box.z_of(trials[i].params)) for i in keep]).reshape(len(keep), box.dim)
        finite = np.all(np.isfinite(F), axis=1) & np.all(np.isfinite(C), axis=1)
        F, C, U = F[finite], C[finite], U[finite]
        if len(U) < box.dim + 2:
            raise SurrogateError(f"{len(U)} usable trials for {box.dim} variables")
        self.box = box
        self.n_train = len(U)
        unit = [(0.0, 1.0)] * box.dim

        def fit(y, s):
            if np.ptp(y) == 0.0:
                return float(y[0])
            return GaussianProcess.fit(U, y, seed=s, domain=unit, n_restarts=N_RESTARTS)

        self.objectives = [fit(F[:, i], seed + i) for i in range(F.shape[1])]
        self.constraints = [fit(C[:, j], seed + 100 + j) for j in range(m)]
        self.front = F[np.all(C <= 0.0, axis=1)]
        span = np.ptp(F, axis=0)
        self.range = np.where(span > 0, span, 1.0)

    @staticmethod
    def _column(g, U: np.ndarray) -> np.ndarray:
        return g.predict(U) if isinstance(g, GaussianProcess) else np.full(len(U), g)

    def predict(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = np.column_stack([self._column(g, U) for g in self.objectives])
        c = (np.column_stack([self._column(g, U) for g in self.constraints]) if self.constraints
             else np.zeros((len(U), 0)))
        return f, c

    def keys(self, U: np.ndarray) -> list[tuple[int, float]]:
        """Sort keys of candidates (lower is better): ``(0, ε)`` predicted feasible, ``(1, violation)`` not."""
        f, c = self.predict(U)
        violation = np.clip(c, 0.0, None).sum(axis=1)
        eps = additive_epsilon(f, self.front, self.range)
        return [(0, float(e)) if v <= 0.0 else (1, float(v)) for e, v in zip(eps, violation)]


def _generation(t: FrozenTrial) -> int:
    return nsga2_generation(t)


class PrescreenedChildGeneration:
    """An NSGA-II child-generation strategy: the best of ``n_candidates`` children of ``generate``.

    ``generate(study, search_space, parent_population) -> params`` is Optuna's NSGA-II child generation
    (operators and their random state); this callable has the same signature and replaces it in an
    ``optuna.samplers.NSGAIISampler`` (:func:`flipflow_opt.optimise.samplers.nsga2_sampler`). A failure of the
    surrogates never reaches the study: the generation falls back to the first candidate, with one warning.
    """

    def __init__(self, generate: Callable[..., dict[str, Any]], n_candidates: int = DEFAULT_PRESCREEN, *,
                 seed: int | None = 0, min_train: int = MIN_TRAIN, max_train: int = MAX_TRAIN):
        if int(n_candidates) < 1:
            raise ValueError(f"n_candidates must be >= 1, got {n_candidates!r}")
        self.generate = generate
        self.n_candidates = int(n_candidates)
        self.seed = 0 if seed is None else int(seed)
        self.min_train = int(min_train)
        self.max_train = int(max_train)
        self._cache: tuple[tuple, _Surrogates | None] | None = None
        self._warned = False

    def __call__(self, study, search_space: Mapping[str, BaseDistribution], parent_population) -> dict[str, Any]:
        candidates = [self.generate(study, search_space, parent_population) for _ in range(self.n_candidates)]
        if self.n_candidates == 1:
            return candidates[0]
        try:
            return candidates[self.choose(study, search_space, candidates)]
        except (SurrogateError, np.linalg.LinAlgError, ValueError, RuntimeError, FloatingPointError) as exc:
            # the surrogates are an aid: NSGA-II goes on without them (another error is a bug and is raised)
            if not self._warned:
                warnings.warn(f"NSGA-II pre-screening off for this generation ({type(exc).__name__}: {exc}); "
                              "the operators' first candidate is evaluated", RuntimeWarning, stacklevel=2)
                self._warned = True
            return candidates[0]

    def choose(self, study, search_space: Mapping[str, BaseDistribution], candidates: Sequence[dict]) -> int:
        """Index of the candidate to evaluate: the best by the surrogates' keys, 0 without surrogates (ties keep
        the first)."""
        model = self.surrogates(study, search_space)
        complete = [i for i, p in enumerate(candidates) if set(p) == set(search_space)]
        if model is None or not complete:
            return 0
        U = np.array([model.box.u_of_z(model.box.z_of(candidates[i])) for i in complete])
        keys = model.keys(U)
        return complete[min(range(len(complete)), key=lambda j: keys[j])]  # min keeps the first of equal keys

    def surrogates(self, study, search_space: Mapping[str, BaseDistribution]) -> _Surrogates | None:
        """The surrogates of the generation being made, or None when they cannot be built.

        The generation is the newest of the study's trials (Optuna numbers the asking trial before it makes the
        child); the training set is the complete trials of the generations before it, at most the latest
        ``max_train``: siblings of the children being made are not used, whether finished or running. Fitted
        once per generation (in each process)."""
        if not MIN_DIM <= len(search_space) <= MAX_DIM or not all(
                isinstance(d, FloatDistribution) and d.step is None for d in search_space.values()):
            return None
        trials = study.get_trials(deepcopy=False)
        generation = max((_generation(t) for t in trials), default=0)
        key = (study.study_name, tuple(search_space), generation)
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        train = [t for t in trials if t.state == TrialState.COMPLETE and _generation(t) < generation
                 and t.values is not None and all(n in t.params for n in search_space)][-self.max_train:]
        model = None
        if len(train) >= self.min_train:
            signs = np.array([1.0 if d == StudyDirection.MINIMIZE else -1.0 for d in study.directions])
            try:
                model = _Surrogates(_Box(dict(search_space)), train, signs, self.seed)
            except (SurrogateError, np.linalg.LinAlgError):
                model = None
        self._cache = (key, model)
        return model
