"""The two-way coupled deck (flipflow_opt.deck): frames and panel strips integrated together.

Cheap settings: 40-element strips (the coupled run is the same code at any mesh)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flipflow_opt.body.params import FractionalShearParams, ScreenBody
from flipflow_opt.body.steady import steady_response
from flipflow_opt.deck import (
    Deck,
    beam_forces,
    beam_metrics,
    coupled_modes,
    force_range,
    simulate_coupled,
    simulate_coupled_runup,
    static_preload,
)
from flipflow_opt.panel.chord import end_forces
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.solver import SolverSettings
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import METRICS, evaluate

N = 40


def cheap(**kw) -> Design:
    base = Design.from_paper()
    panel = dataclasses.replace(base.panel, n_elements=N, **kw.pop("panel", {}))
    return dataclasses.replace(base, panel=panel, **kw)


@pytest.fixture(scope="module")
def coupled():
    return simulate_coupled(**cheap().parts(), record_hz=1e7)  # every step recorded: the energy sums are exact


def _fractional_body():
    return ScreenBody.from_paper(shear_x=FractionalShearParams(C=300.0, beta=0.5))


@pytest.mark.parametrize("body", ["kelvin_voigt", "fractional"])
def test_coupling_factor_zero_reproduces_the_one_way_body_response(body):
    """κ = 0: the frames do not see the panels; their fundamental equals the body's harmonic steady response
    (eq 21) to 1e-6 relative at a step 9× below the default (the frames' central difference is second order:
    at the default step of this coarse mesh the difference is (ω·dt)² ≈ 3e-5). With Maxwell cells (a
    fractional x shear spring) it checks the coupled loop's exact cell update against the spring's complex
    stiffness, to 1e-4 (2e-6 measured)."""
    d = cheap(solver=SolverSettings(safety=0.1))
    if body == "fractional":
        d = dataclasses.replace(d, body=_fractional_body())
    res = simulate_coupled(**d.parts(), coupling_factor=0.0)
    assert res.ok, res.status
    one = steady_response(d.body, np.array([d.operating_hz]), d.exciter)
    for name in ("x1", "x2", "y1", "y2"):
        a, b = getattr(res.harmonics, name)[0], getattr(one, name)[0]
        assert abs(a - b) / abs(b) < (1e-6 if body == "kelvin_voigt" else 1e-4), (name, a, b)
    assert res.energy["beam_work_on_panels_j"] == 0.0


def test_the_panels_change_the_frames_motion(coupled):
    """κ = 1 on the calibrated machine: the deck is not a passenger (the one-way amplitudes are off by more than
    10 % in x)."""
    d = cheap()
    one = steady_response(d.body, np.array([d.operating_hz]), d.exciter)
    rel = abs(coupled.harmonics.x2[0] - one.x2[0]) / abs(one.x2[0])
    assert rel > 0.1


def test_energy_balance_over_a_steady_cycle(coupled):
    """Exciter work = rubber dissipation + the panels' dissipation − the follower pressure's (and the weight's)
    net work, within 1 %; the panels' side computed from the strips' velocities (panel_power), independent of
    the reactions that carry the energy into them."""
    e = coupled.energy
    assert coupled.converged
    lhs = e["exciter_work_j"]
    rhs = e["rubber_dissipation_j"] + e["panel_net_j"]
    assert abs(lhs - rhs) / lhs < 0.01
    # and the work the beams do on the strips is what the strips dissipate net
    assert abs(e["beam_work_on_panels_j"] - e["panel_net_j"]) / e["panel_net_j"] < 0.01
    assert e["panel_net_j"] > 0.05 * lhs  # the panels take a real share: the test can fail


def test_momentum_the_beams_carry_the_strips_static_load(coupled):
    """Static preload: the beams carry each strip's weight and pressure load; with two panels of each
    orientation the pre-tension cancels on the floating frame in x and loads the shear springs in y."""
    d = cheap()
    fe = end_forces(d.panel)
    load = static_preload(d.body, d.deck, fe)
    width = d.deck.width_m
    strip_load = (d.panel.pressure_pa * d.panel.span_m + d.panel.mass_per_area * d.panel.reference_length_m
                  * d.panel.gravity_m_s2)
    assert abs(-(fe[1] + fe[3]) - strip_load) / strip_load < 0.02
    assert abs(load["load_n"][1]) < 1e-6 * abs(fe[0]) * width  # x: cancels
    assert load["load_n"][3] == pytest.approx(4 * width * fe[3] if fe[3] == fe[1] else 2 * width * (fe[1] + fe[3]))
    assert load["shear_y_m"] > 0  # the floating frame sits lower than the fixed one
    assert coupled.info["static_preload"]["shear_y_m"] == pytest.approx(load["shear_y_m"])


def test_orientations_equal_without_y_motion_and_gravity():
    """Mirror symmetry: with the frames held in y, no incline and no gravity, the fixed→floating strip and its
    mirror image see the same x motion half a period apart, so their peaks agree; with y motion they differ."""
    d = cheap(panel={"gravity_m_s2": 0.0})
    held = simulate_coupled(**d.parts(), hold_y=True)
    assert held.ok and held.converged, held.status
    a, b = held.panels["fixed_to_floating"].summary, held.panels["floating_to_fixed"].summary
    for k in ("max_acceleration_g", "max_stress_pa", "max_displacement_m"):
        assert a[k] == pytest.approx(b[k], rel=2e-3), k
    free = simulate_coupled(**d.parts())
    a, b = free.panels["fixed_to_floating"].summary, free.panels["floating_to_fixed"].summary
    assert abs(a["max_acceleration_g"] / b["max_acceleration_g"] - 1) > 0.05


def test_beams_of_the_alternating_deck():
    """Four alternating panels: five beams, fixed–floating–fixed–floating–fixed; the inner beams carry two
    panel ends, the end beams one."""
    deck = Deck()
    t = np.linspace(0.0, 1.0, 5)
    r = {"fixed_to_floating": np.tile([1.0, -2.0, -1.0, -2.0], (5, 1)),
         "floating_to_fixed": np.tile([1.0, -2.0, -1.0, -2.0], (5, 1))}
    beams = beam_forces(deck, t, r)
    assert [b["frame"] for b in beams] == ["fixed", "floating", "fixed", "floating", "fixed"]
    assert [b["panels"] for b in beams] == [[0], [0, 1], [1, 2], [2, 3], [3]]
    w = deck.width_m
    assert beams[1]["fx"][0] == pytest.approx(0.0) and beams[1]["fy"][0] == pytest.approx(-4 * w)
    assert beams[0]["fx"][0] == pytest.approx(w)
    m = beam_metrics(beams)
    assert m["floating_beam_reaction_peak_n"] == pytest.approx(4 * w)
    assert m["fixed_beam_reaction_range_n"] == pytest.approx(0.0)
    # a non-alternating deck: every panel on beams of its own
    same = beam_forces(Deck(pattern="fixed_to_floating"), t, r)
    assert len(same) == 8


def test_force_range_is_the_trajectory_diameter():
    th = np.linspace(0, 2 * math.pi, 721)
    assert force_range(3 * np.cos(th) + 5, 1 * np.sin(th)) == pytest.approx(6.0, rel=1e-3)


def test_two_way_evaluate_record():
    """evaluate with coupling = "two-way": every metric of the contract, the headline the worse orientation."""
    rec = evaluate(cheap(coupling="two-way"))
    assert list(rec) == list(METRICS)
    assert rec["status"] == "ok" and rec["coupling"] == "two-way"
    for k in ("max_acceleration_g", "max_stress_pa", "edge_stress_pa"):
        per = [rec[f"panel_{o}_{k}"] for o in ("fixed_to_floating", "floating_to_fixed")]
        assert rec[f"panel_{k}"] == max(per)
    assert rec["floating_beam_reaction_peak_n"] > 0 and rec["fixed_beam_reaction_range_n"] > 0
    one = evaluate(cheap(coupling="one-way"))
    assert one["coupling"] == "one-way" and one["floating_beam_reaction_peak_n"] is None
    assert one["panel_fixed_to_floating_max_acceleration_g"] == one["panel_max_acceleration_g"]


def test_bad_coupling_input_is_named():
    from flipflow_opt._validation import ParameterError

    with pytest.raises(ParameterError, match="coupling"):
        cheap(coupling="both")
    with pytest.raises(ParameterError, match="coupling_factor"):
        simulate_coupled(**cheap().parts(), coupling_factor=2.0)
    with pytest.raises(ParameterError, match="formulation"):
        simulate_coupled(**cheap(solver=SolverSettings(formulation="explicit")).parts())


def test_a_taut_panel_is_a_chord_spring_the_coupled_resonance_matches_coupled_modes():
    """A straight, pre-stretched strip (no pressure, no gravity, the frames held in y so that only its axial
    stiffness acts, its axial resonance near 200 Hz) under a small excitation (m0e / 1000, tens of µm) is a
    spring between the beams: the coupled run's x mode-2 resonance (the peak of |x1 − x2| over a frequency
    sweep, a parabola through the three highest points) is ``coupled_modes``' with the strips' consistent
    inertia within 1 % — 36 % above the body's own 13.68 Hz. With the strips' mass lumped half on each frame
    the prediction is 1.2 % lower: the coupled deck carries the strips as their ends' interpolation."""
    from flipflow_opt.body.params import Exciter
    base = Design.from_paper()
    panel = dataclasses.replace(base.panel, n_elements=N, thickness_m=0.001, slack_m=-0.003, gravity_m_s2=0.0)
    d = dataclasses.replace(base, panel=panel, load=Load(model="none"), body=ScreenBody.from_paper(xi_x=0.02, z_x=10.0),
                            exciter=Exciter.eccentric(base.exciter.m0e / 1000))
    f_pred = sorted(coupled_modes(d.body, d.panel, d.deck, d.solver, inertia="consistent").static_hz)[2]
    f_body = sorted(coupled_modes(d.body, d.panel, d.deck, d.solver).body_hz)[2]
    freqs = f_pred * np.linspace(0.985, 1.015, 7)
    amp = []
    for f in freqs:
        res = simulate_coupled(**dataclasses.replace(d, operating_hz=float(f)).parts(), hold_y=True)
        assert res.ok, res.status
        amp.append(abs(res.harmonics.x1[0] - res.harmonics.x2[0]))
    i = int(np.argmax(amp))
    assert 0 < i < len(freqs) - 1  # the peak is inside the sweep
    c = np.polyfit(freqs[i - 1:i + 2], amp[i - 1:i + 2], 2)
    f_peak = -c[1] / (2 * c[0])
    assert abs(f_peak / f_pred - 1) < 0.01
    assert f_pred > 1.3 * f_body


def test_runup_without_the_panels_is_the_body_sweep_and_with_them_is_a_metric():
    """The coupled run-up at κ = 0 passes the first resonance with the body's own start-up sweep's amplitude
    (the CasADi sweep of flipflow_opt.body.sweep, sampled at 1 kHz: within 1e-3; 3e-5 measured); through
    ``evaluate`` with ``startup.with_panels`` the coupled figures are metrics, None without it."""
    from flipflow_opt.pipeline.design import StartupSettings
    from flipflow_opt.pipeline.evaluation import startup_max_displacement

    d = cheap()
    alone = simulate_coupled_runup(**d.parts(), coupling_factor=0.0)
    assert alone["status"] == "ok"
    ref = startup_max_displacement(d, d.effective_body())
    assert alone["startup_coupled_max_displacement_m"] == pytest.approx(ref, rel=1e-3)
    rec = evaluate(dataclasses.replace(d, coupling="two-way", startup=StartupSettings(with_panels=True)))
    assert rec["status"] == "ok"
    assert rec["startup_panel_max_stress_pa"] > 0.5 * rec["panel_max_stress_pa"]
    assert rec["startup_coupled_max_displacement_m"] > 0
    assert evaluate(cheap())["startup_panel_max_stress_pa"] is None


def test_config_keys_coupling_and_startup():
    """``[machine] coupling`` and ``[machine.startup]`` build the design; a bad value names its key; setting them
    is a new problem, leaving them unset keeps the hash (tests/test_deck.py pins the unset ones)."""
    import copy
    from pathlib import Path

    from flipflow_opt.study.config import ConfigError, load_config, parse_config

    base = load_config(Path(__file__).resolve().parent / "data" / "two_variable.toml").model_dump(mode="json")
    two = copy.deepcopy(base)
    two["machine"]["coupling"] = "one-way"
    two["machine"]["startup"] = {"with_panels": True}
    d = parse_config(two, "t").machine.build_design()
    assert d.coupling == "one-way" and d.startup.with_panels and d.startup.ramp_rate_hz_s == 25.0 / 6.0
    assert parse_config(two, "t").problem_hash(2) != parse_config(base, "t").problem_hash(2)
    assert parse_config(base, "t").machine.build_design().coupling == "two-way"  # the default since version 4
    bad = copy.deepcopy(base)
    bad["machine"]["coupling"] = "both"
    with pytest.raises(ConfigError, match="machine.coupling"):
        parse_config(bad, "t")
    bad = copy.deepcopy(base)
    bad["machine"]["startup"] = {"rel_band": -1.0}
    with pytest.raises(ConfigError, match="machine.startup.rel_band"):
        parse_config(bad, "t")


@pytest.mark.parametrize("body", ["kelvin_voigt", "fractional"])
def test_the_coupled_loops_frames_against_the_casadi_sweep(body):
    """The coupled loop's frames (its own 4 × 4 centred step, the exact Maxwell-cell update) at κ = 0 through
    the whole start-up sweep against the body's CasADi/CVODES sweep of the same frames: the x1 history within
    1e-4 of its peak. At a step 1/0.25 of the panel's default limit (the error is the central difference's
    phase drift over 53 periods, (ω·dt)²: 1.0e-4 and 2.2e-4 at the default step)."""
    from flipflow_opt.body.profiles import LinearRamp
    from flipflow_opt.body.sweep import simulate_sweep
    d = cheap(solver=SolverSettings(safety=0.25))
    if body == "fractional":
        d = dataclasses.replace(d, body=_fractional_body())
    out = simulate_coupled_runup(**d.parts(), coupling_factor=0.0)
    assert out["status"] == "ok"
    ramp = d.operating_hz / d.startup.ramp_rate_hz_s
    df = simulate_sweep(d.body, d.exciter, LinearRamp(0.0, d.operating_hz, ramp), duration_s=ramp + 1.0)
    both = df["t_s"].to_numpy() <= out["t_s"][-1]  # where both histories exist (np.interp holds the last value)
    ref = df["x1_m"].to_numpy()
    ours = np.interp(df["t_s"].to_numpy()[both], out["t_s"], out["x1_m"])
    assert np.max(np.abs(ours - ref[both])) / np.max(np.abs(ref)) < 1e-4


def test_a_fixed_number_of_cycles_runs_exactly_that_and_is_unchecked():
    """``solver.n_cycles`` on the coupled deck (cheap test settings): that many periods, the run-in included, the
    last one recorded, no periodicity check; a fixed step is still refused, naming its field."""
    from flipflow_opt._validation import ParameterError

    res = simulate_coupled(**cheap(solver=SolverSettings(n_cycles=8)).parts())
    assert res.ok and res.orbit == "unchecked" and not res.converged
    assert res.info["cycles"] == 8 and res.info["coupled_cycles"] == 8 - res.info["run_in_cycles"]
    with pytest.raises(ParameterError, match="solver.dt_s"):
        simulate_coupled(**cheap(solver=SolverSettings(dt_s=1e-5)).parts())
