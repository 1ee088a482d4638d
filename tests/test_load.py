"""The load on the Design and in the config: ``Design.load``, ``[machine.load]``, the moved pressure key, the
hashes it keeps and the bed's metrics in a record."""

import copy
import dataclasses
import math
from pathlib import Path

import pytest
from _configs import TWO, two_variable_as_pinned

from flipflow_opt._validation import ParameterError
from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import BED_METRICS, BED_STATISTIC_METRICS, evaluate
from flipflow_opt.study.config import ConfigError, load_config, parse_config


def test_the_panels_pressure_is_the_loads():
    d = Design.from_paper()
    assert d.load == Load() and d.panel.pressure_pa == 425.78
    bare = dataclasses.replace(d, load=Load(model="none"))
    assert bare.panel.pressure_pa == 0.0
    assert dataclasses.replace(bare, load=Load(pressure_pa=300.0)).panel.pressure_pa == 300.0
    bed = dataclasses.replace(d, load=Load(model="bed"), coupling="one-way")
    assert bed.panel.pressure_pa == 0.0 and bed.material_kg_m2 == pytest.approx(425.78 / 9.80665)
    assert bare.material_kg_m2 == 0.0
    assert dataclasses.replace(d, load=Load(model="bed")).coupling == "two-way"  # the deck carries a bed
    with pytest.raises(ParameterError, match="load"):
        dataclasses.replace(d, load="bed")
    with pytest.raises(ParameterError, match="load.pressure_pa"):
        d.replace_path("panel.pressure_pa", 100.0)
    assert d.replace_path("load.pressure_pa", 100.0).panel.pressure_pa == 100.0
    # the pressure's material mass is its p/g, whatever mass the spec carries for a bed
    assert dataclasses.replace(d, load=Load(mass_kg_m2=10.0)).material_kg_m2 == pytest.approx(425.78 / 9.80665)
    assert dataclasses.replace(bed, startup=dataclasses.replace(bed.startup, with_panels=True)).startup.with_panels
    with pytest.raises(ParameterError, match="mass_kg_m2"):
        Load(model="bed", mass_kg_m2=0.0)


def _config(**machine):
    data = load_config(TWO).model_dump(mode="json")
    for k, v in machine.items():
        data["machine"][k] = v
    return data


@pytest.mark.parametrize("machine, key, message", [
    ({"panel": {"pressure_pa": 300.0}}, "machine.panel", "pressure_pa moved to [machine.load] pressure_pa"),
    ({"load": {"model": "sand"}}, "machine.load.model", ""),
    ({"load": {"model": "bed", "restitution": 1.5}, "coupling": "one-way"}, "machine.load.restitution", ""),
    ({"load": {"model": "bed", "mass_kg_m2": -1.0}, "coupling": "one-way"}, "machine.load.mass_kg_m2", ""),
    ({"load": {"model": "bed", "restitution": -0.1}, "coupling": "two-way"}, "machine.load.restitution", ""),
])
def test_bad_or_moved_load_keys_are_named(machine, key, message):
    with pytest.raises(ConfigError) as info:
        parse_config(_config(**machine), "t.toml").machine.build_design()
    assert key in str(info.value) and message in str(info.value)


def test_the_config_builds_the_load():
    d = parse_config(_config(load={"model": "bed", "mass_kg_m2": 20.0, "restitution": 0.2}, coupling="one-way"),
                     "t").machine.build_design()
    assert d.load == Load(model="bed", mass_kg_m2=20.0, restitution=0.2)
    assert parse_config(_config(), "t").machine.build_design().load == Load()


def test_the_load_pressure_keeps_the_hashes_of_the_panel_key_it_replaced():
    """``[machine.load] pressure_pa`` hashes as ``[machine.panel] pressure_pa`` did (the hashes below are what the
    code before the load table, commit ff7a7a4, gave for the config with the panel key), so a study stored with
    the old key resumes with the new one; a bed is a new problem."""
    base = two_variable_as_pinned()
    loaded = copy.deepcopy(base)
    loaded["machine"]["load"] = {"pressure_pa": 300.0}
    cfg = parse_config(loaded, "t")
    for version, pinned in ((1, "ac5827e650989e085e3fa880"), (2, "6559dc57a03ccd160169e0d2"),
                            (3, "8d158513502d1763177b8615")):
        assert cfg.problem_hash(version).startswith(pinned)
    plain = parse_config(base, "t")
    assert plain.problem_hash(3).startswith("afd1b6af789905f799ff4bb4")
    # "none" is the old pressure of 0, "pressure" the old default
    zero, bare, explicit = copy.deepcopy(base), copy.deepcopy(base), copy.deepcopy(base)
    zero["machine"]["load"] = {"pressure_pa": 0.0}
    bare["machine"]["load"] = {"model": "none"}
    explicit["machine"]["load"] = {"model": "pressure"}
    for version in (1, 2, 3):
        assert parse_config(bare, "t").problem_hash(version) == parse_config(zero, "t").problem_hash(version)
        assert parse_config(explicit, "t").problem_hash(version) == plain.problem_hash(version)
    bed = copy.deepcopy(base)
    bed["machine"]["load"] = {"model": "bed"}
    bed["machine"]["coupling"] = "one-way"
    assert parse_config(bed, "t").problem_hash(3) != parse_config({**copy.deepcopy(base), "machine": {
        **base["machine"], "coupling": "one-way"}}, "t").problem_hash(3)


def test_a_bed_design_records_its_figures_and_a_pressure_design_none():
    d = Design.from_paper(coupling="one-way", load=Load(model="bed"))
    d = dataclasses.replace(d, panel=dataclasses.replace(d.panel, n_elements=30),
                            solver=dataclasses.replace(d.solver, n_cycles=6))
    rec = evaluate(d)
    assert rec["status"] == "ok"
    assert rec["bed_depth_m"] == pytest.approx(Load(model="bed").depth_m)
    for key in ("bed_airborne_fraction", "bed_throw_height_m", "bed_ejection_speed_m_s", "bed_landing_speed_m_s",
                "bed_impact_power_w_m2"):
        assert rec[key] is not None and math.isfinite(rec[key]) and rec[key] >= 0.0, key
    assert 0.0 <= rec["bed_airborne_fraction"] <= 1.0
    # the frames at the paper's machine throw the bed off the mat
    assert rec["bed_airborne_fraction"] > 0.0 and rec["bed_throw_height_m"] > 0.0
    plain = evaluate(dataclasses.replace(d, load=Load()))
    assert all(plain[k] is None for k in BED_METRICS + BED_STATISTIC_METRICS)


def test_the_frames_throw_numbers_are_their_normal_acceleration_over_the_normal_gravity():
    d = Design.from_paper(coupling="one-way")
    d = dataclasses.replace(d, panel=dataclasses.replace(d.panel, n_elements=20),
                            solver=dataclasses.replace(d.solver, n_cycles=3))
    flat = evaluate(d)
    tilted = evaluate(dataclasses.replace(d, panel=dataclasses.replace(d.panel, incline_deg=20.0)))
    for frame in ("fixed", "floating"):
        a = flat[f"{frame}_frame_acceleration_y_g"]
        assert tilted[f"{frame}_frame_acceleration_y_g"] == a  # the incline rotates gravity in the panel only
        assert flat[f"{frame}_frame_throw_number"] == pytest.approx(a, rel=1e-12)
        assert tilted[f"{frame}_frame_throw_number"] == pytest.approx(a / math.cos(math.radians(20.0)), rel=1e-12)


def test_an_optimisation_study_ranks_bed_designs_on_a_bed_constraint(tmp_path):
    """The bed in a study: ``[machine.load]`` from the config, a ``[[constraints]]`` on a bed figure's interval, the
    trials' table and the report (``tests/data/bed_study.toml``: one-way, 20 elements, 40 periods, 3 trials)."""

    import pandas as pd

    from flipflow_opt.study.optimise_study import run_optimise_study

    cfg = load_config(Path(__file__).resolve().parent / "data" / "bed_study.toml")
    run_optimise_study(cfg, tmp_path, quiet=True)
    df = pd.read_csv(tmp_path / "trials.csv")
    done = df[df["state"] == "COMPLETE"]
    assert len(done) == 3
    assert done["bed_depth_m"].notna().all() and (done["bed_airborne_fraction"] >= 0).all()
    for _, r in done.iterrows():
        assert bool(r["feasible"]) == (r["bed_throw_height_m_ci_high"] <= 0.05), r.to_dict()
    assert "bed_throw_height_m_ci_high" in (tmp_path / "report.md").read_text()


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parents[1] / "studies").glob("*.toml")),
                         ids=lambda p: p.stem)
def test_every_study_kind_takes_a_bed(path):
    """Each shipped study, whatever its kind, validates with ``[machine.load] model = "bed"`` and builds the
    bed into its design, one-way and two-way (``tests/data/bed_study.toml`` runs one; the deck carries it:
    ``tests/test_deck_bed.py``)."""
    import tomllib

    data = tomllib.loads(path.read_text())
    for coupling in ("one-way", "two-way"):
        data.setdefault("machine", {})["load"] = {"model": "bed", "restitution": 0.0}
        data["machine"]["coupling"] = coupling
        cfg = parse_config(data, path.name)
        design = cfg.machine.build_design()
        assert design.load.model == "bed" and design.coupling == coupling
        assert design.panel.pressure_pa == 0.0


def test_a_feed_rate_gives_the_beds_mass_and_its_pressure():
    """``Load.from_capacity``: 18 t/h for 10 s on the 1.2 × 0.84 m screen is 50 kg, 49.6 kg/m², and its eq 27
    pressure (with α = 0) is that times g; the config's feed keys build it, and a partial feed is refused."""
    load = Load.from_capacity(18.0, 1.2 * 0.84, 10.0)
    assert load.model == "bed" and load.mass_kg_m2 == pytest.approx(50.0 / (1.2 * 0.84), rel=1e-12)
    assert load.pressure_pa == pytest.approx(load.mass_kg_m2 * 9.80665, rel=1e-12)
    assert Load.from_capacity(18.0, 1.0, 10.0, collision_acceleration_m_s2=9.80665).pressure_pa == \
        pytest.approx(2 * 50.0 * 9.80665, rel=1e-12)
    feed = {"capacity_t_h": 18.0, "screen_area_m2": 1.008, "residence_s": 10.0}
    d = parse_config(_config(load=feed), "t").machine.build_design()
    assert d.load == load
    with pytest.raises(ConfigError) as info:
        parse_config(_config(load={"capacity_t_h": 18.0}), "t")
    assert "screen_area_m2" in str(info.value) and "residence_s" in str(info.value)
    with pytest.raises(ConfigError) as info:
        parse_config(_config(load={**feed, "mass_kg_m2": 3.0}), "t")
    assert "mass_kg_m2" in str(info.value)
    with pytest.raises(ConfigError) as info:
        parse_config(_config(load={**feed, "residence_s": -1.0}), "t").machine.build_design()
    assert "machine.load.residence_s" in str(info.value)
