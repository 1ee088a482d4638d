"""grid_scan: the full-factorial reference grid (order, spacing, records) and its bad input."""

from pathlib import Path

import numpy as np
import pytest

from flipflow_opt.optimise.scan import grid_scan
from flipflow_opt.pipeline import evaluate
from flipflow_opt.study.config import load_config, parse_config

TWO = Path(__file__).resolve().parent / "data" / "two_variable.toml"


def _problem(log_k2x: bool):
    data = load_config(TWO).model_dump(mode="json")
    data["design"]["variables"]["k2x"]["log"] = log_k2x
    return parse_config(data, "two").build_problem()


def test_grid_scan_order_spacing_and_records():
    pb = _problem(log_k2x=True)
    scan = grid_scan(pb, 3, processes=1)
    k = [p["k2x"] for p, _ in scan]
    f = [p["operating_hz"] for p, _ in scan]
    np.testing.assert_allclose(sorted(set(k)), [50_000.0, np.sqrt(50_000.0 * 62_000.0), 62_000.0])  # log-spaced
    np.testing.assert_allclose(sorted(set(f)), [13.0, 13.25, 13.5])
    assert k == sorted(k) and f[:3] == [13.0, 13.25, 13.5]  # the first variable varies slowest
    # each record is the model's at its point, ties applied (k2y = 2·k2x)
    p, rec = scan[4]
    direct = evaluate(pb.design(p))
    assert rec["panel_max_acceleration_g"] == pytest.approx(direct["panel_max_acceleration_g"], rel=1e-12)
    assert pb.design(p).body.k2y == pytest.approx(2 * p["k2x"])


@pytest.mark.parametrize("n", [1, 2.5, "3", True])
def test_grid_scan_rejects_a_bad_point_count(n):
    with pytest.raises(ValueError, match="grid points per variable"):
        grid_scan(_problem(False), n)


def test_grid_scan_refuses_a_huge_grid_and_takes_numpy_integers():
    with pytest.raises(ValueError, match="at most 100000 points"):
        grid_scan(_problem(False), 1000)
    assert len(grid_scan(_problem(False), np.int64(2), processes=1)) == 4


def test_grid_scan_of_a_robust_problem_carries_the_robustness_metrics():
    data = load_config(TWO).model_dump(mode="json")
    data["robustness"] = {"drift": 0.2, "max_acceleration_drop": 0.5}
    scan = grid_scan(parse_config(data, "two").build_problem(), 2, processes=1)
    assert all("robust_acceleration_drop" in rec for _, rec in scan)
