"""Which trials count: the one rule shared by the budget, the surrogate method and the reports."""

from __future__ import annotations

from optuna.trial import TrialState


def counts_towards_budget(t) -> bool:
    """Whether the full model ran on a trial: complete, or failed with an evaluation failure reason (a
    trial failed as stale, whose process died, does not count)."""
    return t.state == TrialState.COMPLETE or (
        t.state == TrialState.FAIL and "fail_reason" in t.user_attrs and not t.user_attrs.get("stale"))


def counted(trials) -> int:
    """Finished trials towards the budget (:func:`counts_towards_budget`)."""
    return sum(1 for t in trials if counts_towards_budget(t))


def running(trials) -> int:
    """Trials still running (in this process, another, or left by a killed one until failed as stale)."""
    return sum(1 for t in trials if t.state == TrialState.RUNNING)


__all__ = ["counted", "counts_towards_budget", "running"]
