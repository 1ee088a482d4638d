"""The regressions study end to end on small settings (full size: `flipflow run studies/tang2020_regressions.toml`)."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from flipflow_opt.study.config import ConfigError, load_config, parse_config

ROOT = Path(__file__).resolve().parents[1]

SMALL = """
[study]
kind = "regressions"
name = "small_regressions"
seed = 3

[machine.body]
xi_x = 0.1
z_x = 10.0
[machine.panel]
n_elements = 16
slack_m = 0.005
thickness_m = 0.006
[machine.exciter]
m0e = 0.03

[sweeps]
xi_values = [0.03, 0.06, 0.09, 0.12, 0.15, 0.2]
z_values = [10.0, 13.0, 16.0, 19.0, 22.0, 25.0]
reuse = ""

[doe]
n_samples = 12
sobol_n = 64
n_bootstrap = 20
[doe.variables]
"body.k2x" = [55000.0, 65000.0]
"body.xi_x" = [0.05, 0.2]
"body.z_x" = [10.0, 25.0]
"""


def test_shipped_regressions_config_validates():
    cfg = load_config(ROOT / "studies" / "tang2020_regressions.toml")
    assert cfg.study.kind == "regressions" and len(cfg.doe.variables) >= 3


@pytest.mark.parametrize("table, expected", [
    ({"doe": {"metric": "panel_speed"}}, "doe.metric"),
    ({"doe": {"variables": {"body.k2x": [70000.0, 50000.0], "body.xi_x": [0.05, 0.2]}}}, "doe.variables.body.k2x"),
    ({"doe": {"variables": {"body.k2x": [50000.0, 70000.0]}}}, "doe.variables"),
    ({"sweeps": {"xi_values": [0.03, 0.05]}}, "sweeps.xi_values"),
])
def test_bad_regressions_config(table, expected):
    with pytest.raises(ConfigError) as info:
        parse_config({"study": {"kind": "regressions"}, **table}, "t.toml")
    assert expected in str(info.value)


def test_small_regressions_study_runs(tmp_path):
    cfg = tmp_path / "small_regressions.toml"
    cfg.write_text(SMALL)
    proc = subprocess.run([sys.executable, "-m", "flipflow_opt.study.cli", "run", str(cfg), "--results-dir",
                           str(tmp_path / "results"), "--quiet"], capture_output=True, text=True, timeout=600,
                          cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "results" / "small_regressions"
    for name in ("report.md", "regressions.csv", "sensitivity.csv", "fits_xi.json", "fits_z.json", "doe.csv",
                 "sobol.csv", "surrogate_gp.json", "regression_xi.png", "sensitivity_z.svg", "provenance.json"):
        assert (out / name).is_file(), name
    reg = pd.read_csv(out / "regressions.csv")
    assert set(reg["form"]) <= {"ExponentialDecay", "ExponentialLinear", "Linear"}
    assert len(reg) == 8 and reg["r2"].between(-1, 1).all()
    sob = pd.read_csv(out / "sobol.csv")
    assert list(sob["variable"]) == ["body.k2x", "body.xi_x", "body.z_x"]
    report = (out / "report.md").read_text()
    assert "11.8" in report and "39 g" in report
