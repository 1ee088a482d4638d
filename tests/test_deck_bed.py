"""The bed on the two-way coupled deck (flipflow_opt.deck with a Load of model "bed"): its weight and impacts act on
the strips and through them on the beams.

Cheap settings: 20- and 40-element strips."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from flipflow_opt.body.profiles import LinearRamp
from flipflow_opt.body.steady import steady_response
from flipflow_opt.deck import simulate_coupled, simulate_coupled_runup
from flipflow_opt.deck.forces import integral, panel_power
from flipflow_opt.deck.model import CoupledDeck
from flipflow_opt.deck.steady_state import DeckStepper
from flipflow_opt.panel import kernel
from flipflow_opt.panel.bed import BED_KEYS
from flipflow_opt.panel.load import Load
from flipflow_opt.panel.solver import SolverSettings, bed_static_spec
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import BED_ORIENTATION_METRICS, evaluate

BED = Load(model="bed")


def machine(n_elements=20, m0e=None, **kw) -> Design:
    base = Design.from_paper()
    exciter = base.exciter if m0e is None else dataclasses.replace(base.exciter, m0e=m0e)
    return dataclasses.replace(base, coupling="two-way", exciter=exciter,
                               panel=dataclasses.replace(base.panel, n_elements=n_elements, **kw.pop("panel", {})),
                               **kw)


def _gentle_pair(safety: float):
    """The gentle deck of the next test with a bed, and the dead-weight deck, both from rest for 8 periods."""
    d = machine(m0e=0.2 * Design.from_paper().exciter.m0e, panel={"carrier_damping_ratio": 0.0},
                solver=SolverSettings(n_cycles=8, safety=safety))
    bed = simulate_coupled(**{**d.parts(), "load": BED}, start="rest")
    dead_panel = bed_static_spec(dataclasses.replace(d.panel, pressure_pa=0.0), BED.bed_mass_kg_m2)
    n1 = d.panel.n_elements + 1
    mb = BED.bed_mass_kg_m2 * d.panel.reference_length_m / d.panel.n_elements  # per node, per m of width
    add = d.deck.width_m * d.deck.n_panels * mb * (0.5 * n1 - 1.0)  # every panel touches both frames
    heavier = dataclasses.replace(d.body, m1=d.body.m1 + add, m2=d.body.m2 + add)
    body = dataclasses.replace(heavier, **{f"xi_{c}": getattr(d.body, f"xi_{c}") * d.body.critical_damping(c)
                                           / heavier.critical_damping(c) for c in "xy"})  # the same dampers
    assert body.dampers() == pytest.approx(d.body.dampers(), rel=1e-12)
    dead = simulate_coupled(**{**d.parts(), "panel": dead_panel, "body": body, "load": Load(model="none")},
                            start="rest")
    assert bed.ok and dead.ok, (bed.status, dead.status)
    return bed, dead


def test_below_take_off_the_deck_carries_the_bed_as_a_dead_weight():
    """Driven gently (a fifth of the eccentric moment) the bed never leaves, and the coupled deck moves as the deck
    whose strips carry the bed's mass on their nodes (density raised, no pressure, no carrier damping: it acts on the
    panel's own mass only). The frames are given the bed's mass that the dead-weight deck's strips take off them
    (the bed's is not taken off Table 2's masses) less what its end nodes, riding on the beams, carry, and keep
    their dampers. The strips agree within 1e-3; the frames' difference is the contact step's splitting, first
    order in the step (x1: 2.7e-3 at the default step, 1.4e-3 at half of it)."""
    errors = []
    for safety in (0.9, 0.45):
        bed, dead = _gentle_pair(safety)
        for o in bed.panels:
            sb, sd = bed.panels[o].summary, dead.panels[o].summary
            assert sb["bed_airborne_fraction"] == 0.0
            for key in ("max_displacement_m", "max_velocity_m_s", "max_stress_pa", "stress_range_pa"):
                assert sb[key] == pytest.approx(sd[key], rel=1e-3), (o, key)
        errors.append(max(abs(getattr(bed.harmonics, c)[0] - getattr(dead.harmonics, c)[0])
                          / abs(getattr(dead.harmonics, c)[0]) for c in ("x1", "x2", "y1", "y2")))
    assert errors[0] < 5e-3
    assert 1.6 < errors[0] / errors[1] < 2.5


def _balance(n_elements: int, safety: float = 0.9, periods: int = 20):
    """The deck at 1.5× the eccentric moment with a plastic bed (thrown about an eighth of the time, landing again
    and again): ``periods`` recorded at every step after 45. Returns the machine's imbalance (exciter work less
    the rubber's, the strips' and the landings' losses, over the exciter work), the strips' (the beams' work on
    the strips less the strips' dissipation and the landings' losses, over the beams' work), the landings and
    the beams' work [J]."""
    d = machine(n_elements, m0e=1.5 * Design.from_paper().exciter.m0e, solver=SolverSettings(safety=safety))
    parts = d.parts()
    hz = parts.pop("operating_hz")
    m = CoupledDeck(**{**parts, "load": BED}, operating_hz=hz)
    code, st, _ = m.run_in(steady_response(m.body, np.array([hz]), m.exciter), 5)
    assert code == kernel.OK
    stepper = DeckStepper(m, st, 1e7)
    assert stepper.settle_to(45)[0] == kernel.OK
    code, _, rec = stepper.record(periods)
    assert code == kernel.OK
    a, n = rec.arrays, rec.nrec
    strips = 0.0
    for s in range(m.ns):
        pw = panel_power(m.spec, a["x"][s, :n], a["y"][s, :n], a["vx"][s, :n], a["vy"][s, :n])
        strips += m.cw[s] * integral(a["t"][:n], pw["dissipation_w"] - pw["pressure_w"] - pw["weight_w"],
                                     rec.duration)
    losses = float(np.dot(m.cw, rec.bed_acc[:, kernel.BED_LOSS]))
    exciter, rubber, beams = m.energy
    return ((exciter - rubber - strips - losses) / exciter, (beams - strips - losses) / beams,
            float(rec.bed_acc[:, kernel.BED_LANDINGS].sum()), float(beams))


@pytest.mark.parametrize("n_elements", [20, 40, 80])
def test_the_coupled_energy_balance_closes_with_the_landings_losses(n_elements):
    """Over 20 steady periods of a deck whose bed is thrown and lands, at the default step: the exciter's work is
    the rubber's, the strips' and the landings' losses within 1 %, and the beams' work on the strips is the
    strips' dissipation and the landings' losses within 1 % (measured 0.6 / 0.2 / 0.2 %: the contact's impulses
    go through the step's own operator, :mod:`flipflow_opt.panel.contact`); the landings take a real share."""
    machine_error, strips_error, landings, beams = _balance(n_elements)
    assert landings > 100
    assert abs(machine_error) < 0.01
    assert abs(strips_error) < 0.01


def test_a_bed_on_the_deck_is_reported_per_orientation_and_as_the_worse():
    """A two-way evaluation with a bed: the bed figures of each orientation, the headline the larger."""
    d = machine(m0e=1.5 * Design.from_paper().exciter.m0e, load=BED, solver=SolverSettings(n_cycles=8))
    rec = evaluate(d)
    assert rec["status"] == "ok", rec["status"]
    for key in BED_KEYS:
        per = [rec[f"bed_{o}_{key.removeprefix('bed_')}"] for o in ("fixed_to_floating", "floating_to_fixed")]
        assert None not in per and rec[key] == max(per), key
    assert rec["bed_airborne_fraction"] > 0.0  # thrown
    assert rec["bed_depth_m"] == pytest.approx(BED.depth_m)
    assert set(BED_ORIENTATION_METRICS) <= set(rec)


def test_the_coupled_run_up_carries_the_bed():
    """The run-up from rest with a bed: it runs, and the bed's figures come with each orientation."""
    d = machine(m0e=1.5 * Design.from_paper().exciter.m0e)
    out = simulate_coupled_runup(**{**d.parts(), "load": BED}, profile=LinearRamp(0.0, 13.0, 0.4), duration_s=0.6)
    assert out["status"] == "ok", out["status"]
    for per in out["per_orientation"].values():
        assert set(BED_KEYS) <= set(per)
        assert 0.0 <= per["bed_airborne_fraction"] <= 1.0
