"""Shared fixtures: the dense-grid optimum of the two-variable optimisation problem (computed once per session)."""

from pathlib import Path

import numpy as np
import pytest

TWO = Path(__file__).resolve().parent / "data" / "two_variable.toml"


@pytest.fixture(scope="session")
def grid_optimum():
    """Best feasible objective of a dense 25 × 25 grid on the model of ``tests/data/two_variable.toml``
    (k2x × operating frequency, panel stress ≤ its limit): ``{"acc", "stress", "params"}``."""
    from flipflow_opt.pipeline import evaluate_many
    from flipflow_opt.study.config import load_config

    cfg = load_config(TWO)
    pb = cfg.build_problem()
    limit = cfg.constraints[0].upper
    K, F = np.linspace(50_000, 62_000, 25), np.linspace(13.0, 13.5, 25)
    pts = [(k, f) for k in K for f in F]
    recs = evaluate_many([pb.design({"k2x": k, "operating_hz": f}) for k, f in pts], processes=2, quiet=True, cache=None)
    acc = np.array([r["panel_max_acceleration_g"] for r in recs])
    stress = np.array([r["panel_max_stress_pa"] for r in recs])
    feas = stress <= limit
    i = int(np.argmax(np.where(feas, acc, -np.inf)))
    # the unconstrained optimum violates the limit: the constraint is what stops the search
    assert stress[int(np.argmax(acc))] > limit
    return {"acc": acc[i], "stress": stress[i], "params": pts[i]}
