"""The one seam to Optuna's private names.

Everything this package needs from Optuna that is not public API goes through a name here, each with a test
of its own in ``tests/test_optuna_adapter.py`` (``test_<name>``): an Optuna release that changes one of them
fails that test instead of a study somewhere downstream. Optuna is pinned below its next major version in
``pyproject.toml``. Where a public replacement exists it is used instead (``optuna.get_all_study_names``,
``len(study.directions)``).
"""

from __future__ import annotations

from collections.abc import Callable

import optuna
from optuna.trial import TrialState


def storage_of(study):
    """The storage object of a study (``Study._storage``): trial attributes are set and read through it."""
    return study._storage


def study_id(study) -> int:
    """The storage's id of a study (``Study._study_id``)."""
    return study._study_id


def trial_id(trial) -> int:
    """The storage's id of a trial, asked or frozen (``Trial._trial_id``, ``FrozenTrial._trial_id``)."""
    return trial._trial_id


def stale_trial_ids(storage, study_id: int) -> list[int]:
    """Running trials whose RDB heartbeat is older than the storage's grace period, by the database's clock
    (``RDBStorage._get_stale_trial_ids``)."""
    return list(storage._get_stale_trial_ids(study_id))


def nsga2_generation(trial) -> int:
    """The NSGA-II generation a trial belongs to (its system attribute under
    ``NSGAIISampler._get_generation_key()``; 0 when it has none)."""
    return int(trial.system_attrs.get(optuna.samplers.NSGAIISampler._get_generation_key(), 0))


def child_generation(sampler: optuna.samplers.NSGAIISampler) -> Callable:
    """An NSGA-II sampler's child generation (``NSGAIISampler._child_generation_strategy``)."""
    return sampler._child_generation_strategy


def wrap_child_generation(sampler: optuna.samplers.NSGAIISampler, wrap: Callable) -> None:
    """Replace an NSGA-II sampler's child generation by ``wrap(generate)``, where ``generate(study,
    search_space, parent_population) -> params`` is the sampler's own (its operators and random state, which
    ``reseed_rng`` reseeds). The constructor's ``child_generation_strategy`` argument would need Optuna's
    private strategy class instead (``NSGAIISampler._child_generation_strategy``)."""
    sampler._child_generation_strategy = wrap(child_generation(sampler))


class GridSampler(optuna.samplers.GridSampler):
    """Optuna's grid sampler for ask-and-tell workers with an exact budget:

    * no ``study.stop()`` when the grid is exhausted (that call is for ``Study.optimize``; the workers'
      budget, capped at the grid size, ends the study here);
    * a trial failed as stale (its worker was killed) leaves its grid point unvisited, so the slot that
      refills it evaluates that point rather than a duplicate.

    Overrides ``GridSampler._get_unvisited_grid_ids`` and reads ``_same_search_space`` and ``_n_min_trials``.
    """

    def after_trial(self, study, trial, state, values) -> None:
        return None

    def _get_unvisited_grid_ids(self, study) -> list[int]:
        visited, running = set(), set()
        for t in storage_of(study).get_all_trials(study_id(study), deepcopy=False):
            if "grid_id" not in t.system_attrs or not self._same_search_space(t.system_attrs["search_space"]):
                continue
            if t.state == TrialState.RUNNING:
                running.add(t.system_attrs["grid_id"])
            elif t.state.is_finished() and not t.user_attrs.get("stale"):
                visited.add(t.system_attrs["grid_id"])
        every = set(range(self._n_min_trials))
        return sorted(every - visited - running) or sorted(every - visited)


__all__ = ["GridSampler", "child_generation", "nsga2_generation", "stale_trial_ids", "storage_of", "study_id",
           "trial_id", "wrap_child_generation"]
