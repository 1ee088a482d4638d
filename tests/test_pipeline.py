"""Design evaluation pipeline: record, end motions, cache, batch failures, calibration, energy balance."""

import dataclasses
import math

import numpy as np
import pytest
from _discretisation import with_discretisation

import flipflow_opt.pipeline.evaluation as ev
from flipflow_opt._validation import ParameterError
from flipflow_opt.body import Exciter, steady_response
from flipflow_opt.deck import Deck
from flipflow_opt.panel import SolverSettings
from flipflow_opt.pipeline import METRICS, Design, EvaluationCache, evaluate, evaluate_many
from flipflow_opt.pipeline.calibrate import calibrate

#: a cheap design for tests: coarse mesh, smooth (non-snapping) regime
CHEAP = dataclasses.replace(Design.from_paper(exciter=Exciter.eccentric(0.03)),
                            panel=dataclasses.replace(Design.from_paper().panel, n_elements=16, slack_m=0.005,
                                                      thickness_m=0.006),
                            solver=SolverSettings(min_cycles=4, max_cycles=60, steady_tol=1e-5), coupling="one-way")


@pytest.fixture(scope="module")
def paper_record():
    """``evaluate(Design.from_paper())`` (the default two-way, 320-element design: the costliest evaluation here),
    once for the tests of this module that read it; each test gets its own copy."""
    return evaluate(Design.from_paper())


def test_paper_design_evaluates_to_finite_metrics(paper_record):
    rec = dict(paper_record)
    assert rec["status"] == "ok"
    assert list(rec) == list(METRICS)
    # two-way (the default): both orientations and the beams' forces; the coupled run-up only when asked for
    for k, v in rec.items():
        if k in ("status", "panel_converged", "panel_period_multiple", "panel_orbit", "coupling"):
            continue
        if k in ev.RUNUP_METRICS or k in ev.BED_METRICS + ev.BED_STATISTIC_METRICS + ev.BED_ORIENTATION_METRICS:
            assert v is None, k
            continue
        assert v is not None and math.isfinite(v), k
    assert rec["coupling"] == "two-way"
    assert rec["panel_edge_stress_pa"] >= rec["panel_mid_stress_pa"] > 0
    assert rec["panel_orbit"] == f"period-{rec['panel_period_multiple']}"
    assert rec["r1x_n_s_m"] == pytest.approx(10.0 * rec["r2x_n_s_m"])


def test_a_one_way_design_leaves_the_two_way_figures_empty():
    rec = evaluate(CHEAP)
    one_way_none = {k for k in METRICS if k.startswith("panel_floating_to_fixed_")} | set(ev.BEAM_METRICS) | set(
        ev.RUNUP_METRICS)
    assert rec["coupling"] == "one-way"
    assert all(rec[k] is None for k in one_way_none)
    assert all(rec[k] is not None for k in METRICS if k.startswith("panel_fixed_to_floating_"))


def test_end_motions_equal_the_body_model(monkeypatch):
    seen = {}
    real = ev.simulate_panel

    def spy(spec, motion, settings, **kw):
        seen["motion"] = motion
        return real(spec, motion, settings, **kw)

    monkeypatch.setattr(ev, "simulate_panel", spy)
    d = CHEAP
    evaluate(d)
    r = steady_response(d.body, np.array([d.operating_hz]), d.exciter)
    m = seen["motion"]
    assert m.freq_hz == d.operating_hz
    for got, want in ((m.left_x, r.x1[0]), (m.left_y, r.y1[0]), (m.right_x, r.x2[0]), (m.right_y, r.y2[0])):
        assert abs(got - want) <= 1e-12 * abs(want)  # amplitude and phase per end


def test_body_energy_balance():
    """Mean power of the exciter = mean power dissipated in the springs (x and y)."""
    for d in (Design.from_paper(), dataclasses.replace(Design.from_paper(), operating_hz=7.0)):
        body, r, _ = ev.end_motion(d)
        rec = ev.body_metrics(d, body, r)
        w = 2 * math.pi * d.operating_hz
        F = float(d.exciter.force_amplitude(d.operating_hz))
        # force phasors: F cos ωt -> F, F sin ωt -> -iF; power = ½ Re(conj(F̂)·iωX)
        p_in = 0.5 * np.real(np.conj(F) * 1j * w * r.x1[0]) + 0.5 * np.real(np.conj(-1j * F) * 1j * w * r.y1[0])
        p_out = rec["shear_spring_power_w"] + rec["isolation_spring_power_w"]
        assert abs(p_in - p_out) <= 1e-9 * p_in


def test_transmitted_force_is_the_peak_over_a_cycle():
    d = Design.from_paper()
    body, r, _ = ev.end_motion(d)
    rec = ev.body_metrics(d, body, r)
    f = d.operating_hz
    a = complex(body.isolation_spring("x").complex_stiffness(f) * r.x1[0])
    b = complex(body.isolation_spring("y").complex_stiffness(f) * r.y1[0])
    wt = np.linspace(0, 2 * np.pi, 200001)
    mag = np.hypot(np.real(a * np.exp(1j * wt)), np.real(b * np.exp(1j * wt)))
    assert rec["transmitted_force_n"] == pytest.approx(mag.max(), rel=1e-8)


def test_cache_hits_without_recomputation_and_misses_on_solver_change(monkeypatch):
    calls = []
    real = ev.evaluate

    def counting(design):
        calls.append(design)
        return real(design)

    import flipflow_opt.pipeline.batch as batch

    monkeypatch.setattr(batch, "evaluate", counting)
    cache = EvaluationCache()
    first = evaluate_many([CHEAP], processes=1, cache=cache, quiet=True)
    again = evaluate_many([CHEAP, CHEAP], processes=1, cache=cache, quiet=True)
    assert len(calls) == 1 and again == [first[0], first[0]]
    changed = dataclasses.replace(CHEAP, solver=dataclasses.replace(CHEAP.solver, steady_tol=2e-5))
    evaluate_many([changed], processes=1, cache=cache, quiet=True)
    assert len(calls) == 2


def test_disk_cache_shared_between_instances(tmp_path):
    c1 = EvaluationCache(tmp_path)
    rec = evaluate_many([CHEAP], processes=1, cache=c1, quiet=True)[0]
    c2 = EvaluationCache(tmp_path)
    assert evaluate_many([CHEAP], processes=1, cache=c2, quiet=True)[0] == rec and c2.hits == 1


def test_batch_with_a_diverging_design_keeps_order_and_the_rest():
    bad = dataclasses.replace(CHEAP, solver=SolverSettings(dt_s=2e-3, allow_unstable=True, max_cycles=10))
    others = [dataclasses.replace(CHEAP, exciter=Exciter.eccentric(m)) for m in (0.02, 0.025)]
    recs = evaluate_many([others[0], bad, others[1]], processes=2, cache=None, quiet=True)
    assert recs[1]["status"].startswith("failed: ")
    assert all(v is None for k, v in recs[1].items() if k != "status")
    assert [r["status"] for r in (recs[0], recs[2])] == ["ok", "ok"]
    # order preserved: the records equal the sequential ones
    assert recs[0] == evaluate(others[0]) and recs[2] == evaluate(others[1])


def test_evaluate_is_deterministic():
    assert evaluate(CHEAP) == evaluate(CHEAP)


def test_calibration_recovers_known_unknowns():
    # a region where the figures depend monotonically on the unknowns (below ~4 mm slack this panel
    # turns to a period-2 response and the map is no longer one-to-one)
    truth = {"panel.slack_m": 0.0065, "exciter.m0e": 0.03}
    known = (CHEAP.replace_path("panel.slack_m", truth["panel.slack_m"])
             .replace_path("exciter.m0e", truth["exciter.m0e"]))
    rec = evaluate(known)
    targets = {k: rec[k] for k in ("panel_max_displacement_m", "panel_max_acceleration_g", "panel_mid_stress_pa")}
    start = CHEAP.replace_path("panel.slack_m", 0.0055).replace_path("exciter.m0e", 0.027)
    res = calibrate(start, {"panel.slack_m": (0.005, 0.009), "exciter.m0e": (0.025, 0.035)}, targets,
                    {"panel_max_velocity_m_s": rec["panel_max_velocity_m_s"]}, n_starts=4, max_iterations=20,
                    fd_step=0.005, processes=2, quiet=True)
    for name, value in truth.items():
        assert res.fitted[name][0] == pytest.approx(value, rel=0.01), name
    assert all(abs(r["rel_error"]) < 0.01 for r in res.held_out)
    assert "panel.span_m" in res.frozen and "panel.slack_m" not in res.frozen


@pytest.mark.parametrize("kwargs, field", [
    (dict(unknowns={"panel.slack_m": (0.001, 0.01), "panel.thickness_m": (0.002, 0.01), "exciter.m0e": (0.01, 0.1)},
          targets={"panel_max_acceleration_g": 48.4, "panel_mid_stress_pa": 1e5}), "unknowns"),
    (dict(unknowns={"panel.slack_m": None}, targets={"panel_max_acceleration_g": 48.4}), "unknowns.panel.slack_m"),
    (dict(unknowns={"panel.slack_m": (0.01, 0.001)}, targets={"panel_max_acceleration_g": 48.4}),
     "unknowns.panel.slack_m"),
    (dict(unknowns={"panel.slack_m": (0.001, 0.01)}, targets={"panel_max_speed": 2.0}), "targets.panel_max_speed"),
    (dict(unknowns={"panel.colour": (0, 1)}, targets={"panel_max_acceleration_g": 48.4}), "panel.colour"),
])
def test_calibration_bad_input(kwargs, field):
    with pytest.raises(ParameterError) as info:
        calibrate(CHEAP, held_out={}, quiet=True, **kwargs)
    assert field in str(info.value)


def test_design_bad_input():
    with pytest.raises(ParameterError, match="operating_hz"):
        Design.from_paper(operating_hz=0.0)
    with pytest.raises(ParameterError, match="pressure_pa"):
        dataclasses.replace(Design.from_paper().panel, pressure_pa=-1.0)
    with pytest.raises(ParameterError, match="panel"):
        Design.from_paper(panel="thin")


def test_lumped_panel_mass_adds_half_to_each_frame():
    d = Design.from_paper(deck=Deck(n_panels=2, lump_mass=True))
    p = d.panel
    add = 0.5 * 2 * (p.mass_per_area * p.reference_length_m + p.pressure_pa / 9.80665 * p.span_m) * d.deck.width_m
    b = d.effective_body()
    assert b.m1 == pytest.approx(d.body.m1 + add) and b.m2 == pytest.approx(d.body.m2 + add)
    plain = Design.from_paper()
    assert plain.effective_body() is plain.body


def test_top_level_names():
    import flipflow_opt

    assert flipflow_opt.Design is Design and flipflow_opt.evaluate is evaluate
    assert flipflow_opt.evaluate_many is evaluate_many and flipflow_opt.calibrate is calibrate


@pytest.mark.slow
def test_from_paper_reproduces_the_fitted_panel_figures(paper_record):
    """Design.from_paper() carries the recalibration on the coupled deck (pipeline/calibrated.py): at its own
    discretisation (two-way, the resolved mesh) its fitted figures are where the fit left them — the deflection
    with the sag within 5 % of the paper's 26.32 mm, the edge stress and the frames' phase within 15 % of
    263.2 kPa and 114.55°, the mid-span stress 33 % below 102.5 kPa (the fit's stated residual) — on an orbit
    (period-1 at 320 elements, period-2 at the resolved 138: the label of this nearly periodic deck is not
    converged with the mesh while its figures are, docs/panel.md), with the body study's eccentric moment (one
    machine)."""
    from flipflow_opt.body.params import ScreenBody
    from flipflow_opt.paper import table3_body, table3_eccentric_moment

    d = Design.from_paper()
    assert d.coupling == "two-way"
    assert d.exciter.m0e == pytest.approx(table3_eccentric_moment(table3_body(ScreenBody.from_paper())), rel=1e-6)
    rec = dict(paper_record)  # evaluate(d): the fixture's record of this design
    assert rec["panel_converged"] and rec["panel_orbit"].startswith("period-")
    assert rec["panel_max_deflection_m"] == pytest.approx(26.32e-3, rel=0.05)
    assert rec["panel_edge_stress_pa"] == pytest.approx(263.2e3, rel=0.15)
    assert rec["phase_difference_x_deg"] == pytest.approx(114.55, rel=0.15)
    assert rec["panel_mid_stress_pa"] == pytest.approx(102.5e3 * (1 - 0.331), rel=0.02)


def _crash_on_one(design):
    import os

    if design.exciter.m0e == 0.0222:
        os._exit(3)  # kills the worker process
    return evaluate(design)


def test_a_crashing_worker_fails_only_its_own_design(monkeypatch):
    import flipflow_opt.pipeline.batch as batch

    monkeypatch.setattr(batch, "evaluate", _crash_on_one)  # inherited by the forked workers
    ms = [0.02, 0.0222, 0.024, 0.026]
    recs = evaluate_many([CHEAP.replace_path("exciter.m0e", m) for m in ms], processes=2, cache=None, quiet=True)
    assert recs[1]["status"].startswith("failed: worker process died")
    assert [r["status"] for i, r in enumerate(recs) if i != 1] == ["ok", "ok", "ok"]


def test_startup_displacement_covers_the_passage_up_to_the_anti_resonance():
    from flipflow_opt.body import LinearRamp, simulate_sweep

    d = Design.from_paper()
    rec = evaluate(with_discretisation(d, 20))  # the start-up metric is the body's: a cheap panel
    ramp = d.operating_hz / d.startup.ramp_rate_hz_s
    df = simulate_sweep(d.body, d.exciter, LinearRamp(0.0, d.operating_hz, ramp), duration_s=ramp + 1.0)
    f_anti = math.sqrt(d.body.k2x / d.body.m2) / (2 * math.pi)
    f1 = d.body.undamped_modes_hz("x")[0]
    sel = (df["freq_hz"] >= 0.75 * f1) & (df["freq_hz"] <= f_anti)
    assert rec["startup_max_displacement_m"] == pytest.approx(df.loc[sel, "x1_m"].abs().max(), rel=1e-12)
    # the lagging peak after the resonance is inside the window: the maximum is not at the window's edge
    assert df.loc[sel, "x1_m"].abs().idxmax() < sel[sel].index.max()
