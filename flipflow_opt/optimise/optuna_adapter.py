"""The one seam to Optuna's private names.

Everything this package needs from Optuna that is not public API goes through a function here, each with
a test of its own in ``tests/test_optuna_adapter.py``: an Optuna release that changes one of them fails
that test, named after the access, instead of a study somewhere downstream.
"""

from __future__ import annotations


def stale_trial_ids(storage, study_id: int) -> list[int]:
    """Running trials whose RDB heartbeat is older than the storage's grace period (the database's clock):
    ``RDBStorage._get_stale_trial_ids``."""
    return list(storage._get_stale_trial_ids(study_id))


__all__ = ["stale_trial_ids"]
