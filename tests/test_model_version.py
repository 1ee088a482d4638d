"""The model-version rule (flipflow_opt/pipeline/version.py): a change that moves ``evaluate``'s numbers for
the same design must bump MODEL_VERSION, so that stored studies of the old model are not resumed with the
new one.

This is a change detector, not a check of the physics (the physics has its own tests against independent
references): the figures below are what ``evaluate`` returned for six cheap designs under
:data:`FINGERPRINT_VERSION`, one of each path a record can take through the steady-state driver, one-way and
two-way: a fixed number of periods (no settling check), a run that settles on a periodic orbit, and a run that
reaches its cycle cap and goes through the recorded window and the perturbed twin. When this test fails after
an intended change of the model, bump MODEL_VERSION, say in CHANGELOG.md what moved, and replace the figures
here with the new version's; when it fails without one, the change moved the numbers unintentionally."""

import dataclasses
from pathlib import Path

import pytest

from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline import evaluate
from flipflow_opt.pipeline.version import MODEL_VERSION
from flipflow_opt.study.config import load_config

TWO = Path(__file__).resolve().parent / "data" / "two_variable.toml"

#: the model version the fingerprints were taken under
FINGERPRINT_VERSION = 5


def designs() -> dict:
    """The detector's designs: the base design of ``tests/data/two_variable.toml`` (20 elements, 10 periods),
    the same settling on its orbit (40 elements, the periodicity check), and without the material's pressure on
    a 6 mm slack panel, which within a budget of 24 periods finds no orbit and records a window too short to be
    stationary (``"unsettled"``); each one-way and two-way."""
    base = load_config(TWO).build_problem().base
    out = {}
    for coupling in ("one-way", "two-way"):
        tag = coupling.replace("-", "_")
        fixed = dataclasses.replace(base, coupling=coupling)
        periodic = dataclasses.replace(fixed, panel=dataclasses.replace(base.panel, n_elements=40),
                                       solver=dataclasses.replace(base.solver, n_cycles=None, max_cycles=40))
        unsettled = dataclasses.replace(
            periodic, load=Load(model="none"), panel=dataclasses.replace(periodic.panel, slack_m=0.006),
            solver=dataclasses.replace(periodic.solver, max_cycles=24))
        out.update({f"fixed_cycles_{tag}": fixed, f"periodic_{tag}": periodic, f"unsettled_{tag}": unsettled})
    return out


#: evaluate(designs()[name]) under FINGERPRINT_VERSION
FINGERPRINTS = {
    "fixed_cycles_one_way": {
        "panel_orbit": "unchecked",
        "panel_max_acceleration_g": 7.711671503492866,
        "panel_max_stress_pa": 294278.8017164837,
        "panel_max_displacement_m": 0.007404733905705048,
        "panel_max_velocity_m_s": 0.6133448211325032,
        "panel_stress_range_pa": 126262.93309007483,
        "panel_mid_stress_pa": 80616.65738633668,
        "panel_edge_stress_pa": 294278.8017164837,
        "relative_displacement_x_m": 0.0020751934229038863,
        "floating_frame_acceleration_x_g": 1.3200072716940476,
        "phase_difference_x_deg": 116.25782004592331,
        "transmitted_force_n": 61.17144098921339,
        "panel_max_acceleration_g_ci_high": None,
        "panel_ci_half_width": None,
        "panel_fatigue_life_h": 4286500658667142.5,
        "panel_tension_free_fraction": 0.0,
    },
    "periodic_one_way": {
        "panel_orbit": "period-1",
        "panel_max_acceleration_g": 7.601845400830862,
        "panel_max_stress_pa": 328381.64131198195,
        "panel_max_displacement_m": 0.00734854566609539,
        "panel_max_velocity_m_s": 0.6085727962702434,
        "panel_stress_range_pa": 145055.46596166893,
        "panel_mid_stress_pa": 80207.3642175637,
        "panel_edge_stress_pa": 328381.64131198195,
        "relative_displacement_x_m": 0.0020751934229038863,
        "floating_frame_acceleration_x_g": 1.3200072716940476,
        "phase_difference_x_deg": 116.25782004592331,
        "transmitted_force_n": 61.17144098921339,
        "panel_max_acceleration_g_ci_high": 7.601845400830162,
        "panel_ci_half_width": 0.0,
        "panel_fatigue_life_h": 714432643229944.0,
        "panel_tension_free_fraction": 0.0,
    },
    "unsettled_one_way": {
        "panel_orbit": "unsettled",
        "panel_max_acceleration_g": 38.178840327745775,
        "panel_max_stress_pa": 334785.12742966413,
        "panel_max_displacement_m": 0.045064259902181554,
        "panel_max_velocity_m_s": 1.5264578103155855,
        "panel_stress_range_pa": 589993.0956017844,
        "panel_mid_stress_pa": 132065.42572261073,
        "panel_edge_stress_pa": 334785.12742966413,
        "relative_displacement_x_m": 0.0020751934229038863,
        "floating_frame_acceleration_x_g": 1.3200072716940476,
        "phase_difference_x_deg": 116.25782004592331,
        "transmitted_force_n": 61.17144098921339,
        "panel_max_acceleration_g_ci_high": 41.56631527218948,
        "panel_ci_half_width": 0.17609959771097722,
        "panel_fatigue_life_h": 17813859179.17439,
        "panel_tension_free_fraction": 0.7822784810126582,
    },
    "fixed_cycles_two_way": {
        "panel_orbit": "unchecked",
        "panel_max_acceleration_g": 3.721599166482393,
        "panel_max_stress_pa": 261300.72859993787,
        "panel_max_displacement_m": 0.00384443525127013,
        "panel_max_velocity_m_s": 0.38950815850822346,
        "panel_stress_range_pa": 72907.98138555724,
        "panel_mid_stress_pa": 70497.24568816742,
        "panel_edge_stress_pa": 261300.72859993787,
        "relative_displacement_x_m": 0.0009763893548672127,
        "floating_frame_acceleration_x_g": 0.5044710644744892,
        "phase_difference_x_deg": 112.74164187769026,
        "transmitted_force_n": 67.91574289678039,
        "panel_max_acceleration_g_ci_high": None,
        "panel_ci_half_width": None,
        "panel_fatigue_life_h": 3.203768097953988e+17,
        "panel_tension_free_fraction": 0.0,
    },
    "periodic_two_way": {
        "panel_orbit": "period-1",
        "panel_max_acceleration_g": 2.830755151640626,
        "panel_max_stress_pa": 282344.5939042498,
        "panel_max_displacement_m": 0.003214254598473922,
        "panel_max_velocity_m_s": 0.2834717647221429,
        "panel_stress_range_pa": 66798.12299500851,
        "panel_mid_stress_pa": 68450.85163334623,
        "panel_edge_stress_pa": 282344.5939042498,
        "relative_displacement_x_m": 0.0007806868577975566,
        "floating_frame_acceleration_x_g": 0.39368842283335853,
        "phase_difference_x_deg": 104.52013548168821,
        "transmitted_force_n": 64.91054376650246,
        "panel_max_acceleration_g_ci_high": 2.8307551516406635,
        "panel_ci_half_width": 0.0,
        "panel_fatigue_life_h": 3.5328077514720896e+17,
        "panel_tension_free_fraction": 0.0,
    },
    "unsettled_two_way": {
        "panel_orbit": "unsettled",
        "panel_max_acceleration_g": 7.047286163022484,
        "panel_max_stress_pa": 183603.48917461542,
        "panel_max_displacement_m": 0.0055265863259962526,
        "panel_max_velocity_m_s": 0.4454630919609415,
        "panel_stress_range_pa": 202700.64712116506,
        "panel_mid_stress_pa": 76495.7532360894,
        "panel_edge_stress_pa": 183603.48917461542,
        "relative_displacement_x_m": 0.00013616221072041868,
        "floating_frame_acceleration_x_g": 0.27713391462551135,
        "phase_difference_x_deg": 17.765287998334816,
        "transmitted_force_n": 66.2788615498603,
        "panel_max_acceleration_g_ci_high": 7.078095693922825,
        "panel_ci_half_width": 0.054183096824269764,
        "panel_fatigue_life_h": 56955871267100.76,
        "panel_tension_free_fraction": 0.5281933256616801,
    },
}


def test_the_fingerprints_are_of_the_installed_model_version():
    assert MODEL_VERSION == FINGERPRINT_VERSION, (
        f"model version {MODEL_VERSION}: replace the fingerprints of version {FINGERPRINT_VERSION} with its own")


@pytest.mark.parametrize("name", list(FINGERPRINTS))
def test_evaluate_matches_the_fingerprint(name):
    rec = evaluate(designs()[name])
    assert rec["status"] == "ok"
    want = FINGERPRINTS[name]
    assert rec["panel_orbit"] == want["panel_orbit"]
    for key, value in want.items():
        if key == "panel_orbit":
            continue
        if value is None:  # a figure the path does not give
            assert rec[key] is None, key
            continue
        assert float(rec[key]) == pytest.approx(value, rel=1e-9), (
            f"{key} of {name} moved under model version {MODEL_VERSION}: bump MODEL_VERSION "
            "(flipflow_opt/pipeline/version.py) and say why in CHANGELOG.md")
