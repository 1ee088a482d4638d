"""How the panel's acceleration is read (flipflow_opt/panel/result.py, orbits.py): the accelerometer's bandwidth
(``PanelSpec.accelerometer_hz``), the gross motion beside it and the throw number of the mid-span."""

from __future__ import annotations

import dataclasses
import math

import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.material import MooneyRivlin
from flipflow_opt.panel.motion import HarmonicEndMotion
from flipflow_opt.panel.solver import SolverSettings, simulate_panel
from flipflow_opt.panel.spec import G0, PanelSpec
from flipflow_opt.pipeline.design import Design
from flipflow_opt.study.config import ConfigError, load_config, parse_config

FREQ = 13.0
OMEGA = 2 * math.pi * FREQ


def _rigid(gamma: float, incline_deg: float = 0.0, **kw):
    """A very stiff, taut strip whose ends move together along the deck's normal at ``A·ω² = Γ·g``."""
    amp = gamma * G0 / OMEGA**2
    spec = PanelSpec(thickness_m=0.006, slack_m=-0.003, n_elements=8, material=MooneyRivlin(C10=4.6e9, C01=1.2e9),
                     carrier_damping_ratio=0.0, incline_deg=incline_deg, **kw)
    return spec, HarmonicEndMotion(FREQ, 0j, -1j * amp, 0j, -1j * amp)


@pytest.mark.parametrize("incline_deg", [0.0, 20.0])
def test_the_throw_number_of_a_rigid_panel_is_its_drive(incline_deg):
    """The classical throw number: a panel moving rigidly at ``A·ω²`` along the deck's normal has
    ``Γ = A·ω²/(g·cos incline)`` at its mid-span (1 %), and its gross motion is its motion (1 %)."""
    spec, motion = _rigid(3.0, incline_deg)
    res = simulate_panel(spec, motion, SolverSettings())
    assert res.ok and res.orbit.startswith("period-"), (res.status, res.orbit)
    expect = 3.0 / math.cos(math.radians(incline_deg))
    assert res.summary["throw_number"] == pytest.approx(expect, rel=0.01)
    assert res.summary["max_acceleration_gross_g"] == pytest.approx(3.0, rel=0.01)
    assert res.summary["max_acceleration_g"] == pytest.approx(3.0, rel=0.01)


def test_the_panels_accelerometer_sets_the_headlines_bandwidth():
    """``accelerometer_hz`` on the panel reads the headline as the solver's ``filter_hz`` would, to the bit; the
    default (None) leaves the solver's."""
    d = Design.from_paper(coupling="one-way")
    from flipflow_opt.pipeline.evaluation import end_motion

    _, _, motion = end_motion(d)
    panel = dataclasses.replace(d.panel, n_elements=40, pressure_pa=0.0)
    settings = SolverSettings(n_cycles=6)
    by_panel = simulate_panel(dataclasses.replace(panel, accelerometer_hz=150.0), motion, settings)
    by_solver = simulate_panel(panel, motion, dataclasses.replace(settings, filter_hz=150.0))
    default = simulate_panel(panel, motion, settings)
    assert by_panel.summary["max_acceleration_g"] == by_solver.summary["max_acceleration_g"]
    assert by_panel.summary["max_acceleration_g"] != default.summary["max_acceleration_g"]


def test_landings_put_impulses_the_gross_motion_filters_out():
    """With a thrown bed the acceleration at the accelerometer's 400 Hz lies well above the gross motion's 100 Hz
    (the landings' impulses), and the raw peak above both; without one the three agree within 1 % on this smooth
    panel."""
    spec, motion = _rigid(2.5)
    soft = dataclasses.replace(spec, material=MooneyRivlin(C10=4.6e7, C01=1.2e7), n_elements=20, loss_factor=0.1)
    bare = simulate_panel(soft, motion, SolverSettings(max_cycles=60))
    s = bare.summary
    assert s["max_acceleration_gross_g"] == pytest.approx(s["max_acceleration_g"], rel=0.01)
    bed = simulate_panel(soft, motion, SolverSettings(max_cycles=60), load=Load(model="bed", mass_kg_m2=2.0))
    b = bed.summary
    assert b["bed_airborne_fraction"] > 0.3
    assert b["max_acceleration_raw_g"] > b["max_acceleration_g"] > 1.5 * b["max_acceleration_gross_g"]


def _config(**panel):
    data = load_config("studies/quickstart.toml").model_dump(mode="json")
    data["machine"].setdefault("panel", {}).update(panel)
    return data


def test_the_config_names_a_bad_bandwidth():
    d = parse_config(_config(accelerometer_hz=250.0, gross_motion_hz=80.0), "t").machine.build_design()
    assert d.panel.accelerometer_hz == 250.0 and d.panel.gross_motion_hz == 80.0
    with pytest.raises(ConfigError) as info:
        parse_config(_config(accelerometer_hz=-1.0), "t").machine.build_design()
    assert "accelerometer_hz" in str(info.value)
    with pytest.raises(ParameterError, match="gross_motion_hz"):
        PanelSpec(gross_motion_hz=0.0)
