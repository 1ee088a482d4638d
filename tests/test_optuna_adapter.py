"""One test per private Optuna access (flipflow_opt/optimise/optuna_adapter.py), named after it, each against
what Optuna's public API says about the same object: an Optuna release that moves one of them fails here."""

import time

import optuna
from optuna.distributions import FloatDistribution
from optuna.trial import TrialState

from flipflow_opt.optimise import optuna_adapter as oa

DISTS = {"x": FloatDistribution(0.0, 1.0)}


def _study(storage=None, **kw):
    return optuna.create_study(storage=storage or optuna.storages.InMemoryStorage(), **kw)


def test_storage_of():
    storage = optuna.storages.InMemoryStorage()
    study = _study(storage)
    assert oa.storage_of(study) is storage


def test_study_id():
    storage = optuna.storages.InMemoryStorage()
    study = _study(storage, study_name="s")
    assert oa.study_id(study) == storage.get_study_id_from_name("s")


def test_trial_id():
    study = _study()
    asked = study.ask(DISTS)
    study.tell(asked, 1.0)
    frozen = study.get_trials()[0]
    storage = oa.storage_of(study)
    assert oa.trial_id(asked) == oa.trial_id(frozen)
    assert storage.get_trial(oa.trial_id(asked)).number == asked.number
    assert storage.get_trial_id_from_study_id_trial_number(oa.study_id(study), asked.number) == oa.trial_id(asked)


def test_stale_trial_ids(tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        storage = optuna.storages.RDBStorage(f"sqlite:///{tmp_path / 'h.db'}", heartbeat_interval=1, grace_period=1)
    study = _study(storage)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # heartbeats outside Study.optimize
        old, fresh = study.ask(DISTS), study.ask(DISTS)
    storage.record_heartbeat(oa.trial_id(old))
    time.sleep(2.2)
    storage.record_heartbeat(oa.trial_id(fresh))
    assert oa.stale_trial_ids(storage, oa.study_id(study)) == [oa.trial_id(old)]


def test_nsga2_generation():
    study = _study(sampler=optuna.samplers.NSGAIISampler(population_size=2, seed=0))
    study.optimize(lambda t: t.suggest_float("x", 0.0, 1.0), n_trials=6)
    assert [oa.nsga2_generation(t) for t in study.get_trials()] == [0, 0, 1, 1, 2, 2]
    assert oa.nsga2_generation(optuna.trial.create_trial(value=1.0)) == 0


def test_child_generation_and_wrap_child_generation():
    sampler = optuna.samplers.NSGAIISampler(population_size=2, seed=0)
    own, calls = oa.child_generation(sampler), []
    assert callable(own)

    def wrap(generate):
        def child(study, search_space, parent_population):
            calls.append(len(parent_population))
            return generate(study, search_space, parent_population)
        return child

    oa.wrap_child_generation(sampler, wrap)
    study = _study(sampler=sampler)
    study.optimize(lambda t: t.suggest_float("x", 0.0, 1.0), n_trials=4)
    assert calls == [2, 2]  # the two children of generation 1, made from the two parents
    assert all(0.0 <= t.params["x"] <= 1.0 for t in study.get_trials())


def test_grid_sampler():
    """The grid sampler subclass overrides ``_get_unvisited_grid_ids`` and reads ``_same_search_space`` and
    ``_n_min_trials``: exhausting the grid does not stop the study, and a stale trial's point is refilled."""
    grid = {"x": [0.0, 0.5, 1.0]}
    study = _study(sampler=oa.GridSampler(grid, seed=0))
    first = study.ask(DISTS)
    storage = oa.storage_of(study)
    storage.set_trial_user_attr(oa.trial_id(first), "stale", True)
    storage.set_trial_state_values(oa.trial_id(first), state=TrialState.FAIL)
    for _ in range(3):  # Optuna's own after_trial would call study.stop() at the last point: an error here
        t = study.ask(DISTS)
        study.tell(t, t.params["x"])
    done = sorted(t.params["x"] for t in study.get_trials() if t.state == TrialState.COMPLETE)
    assert done == [0.0, 0.5, 1.0]
    t = study.ask(DISTS)  # beyond the grid: a revisit, no error and no stop
    assert t.params["x"] in grid["x"]


def test_public_replacements():
    storage = optuna.storages.InMemoryStorage()
    _study(storage, study_name="a")
    _study(storage, study_name="b", directions=["maximize", "minimize"])
    assert sorted(optuna.get_all_study_names(storage)) == ["a", "b"]
    assert len(optuna.load_study(study_name="b", storage=storage).directions) == 2
