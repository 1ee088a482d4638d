"""The material as a bed (flipflow_opt/panel/load.py, the bed's step in flipflow_opt/panel/kernel.py): the spec, the
Mehta–Luck reference of a plastic bed on a rigid plate, and the strip with a bed against it."""

import math

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.panel import kernel
from flipflow_opt.panel.load import Load, flight_gap, landing_phase, takeoff_phase
from flipflow_opt.panel.material import MooneyRivlin
from flipflow_opt.panel.motion import HarmonicEndMotion
from flipflow_opt.panel.solver import (
    SolverSettings,
    _stepper,
    bed_static_spec,
    simulate_panel,
    stable_step,
    static_equilibrium,
)
from flipflow_opt.panel.spec import G0, PanelSpec

FREQ = 13.0
OMEGA = 2 * math.pi * FREQ


@pytest.mark.parametrize("field, value", [("model", "sand"), ("mass_kg_m2", -1.0), ("restitution", 1.5),
                                          ("restitution", -0.1), ("pressure_pa", -1.0),
                                          ("bulk_density_kg_m3", 0.0)])
def test_a_bad_load_is_refused_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        Load(**{field: value})


def test_the_default_bed_is_the_eq_27_pressures_weight():
    load = Load(model="bed")
    assert load.areal_mass_kg_m2 == pytest.approx(425.78 / G0)
    assert load.depth_m == pytest.approx(425.78 / G0 / 850.0)
    assert 0.04 < load.depth_m < 0.06  # "about 5 cm of fine coal"
    assert load.follower_pressure_pa == 0.0 and load.bed_mass_kg_m2 == load.areal_mass_kg_m2
    assert Load().follower_pressure_pa == 425.78 and Load().bed_mass_kg_m2 == 0.0
    assert Load(model="none").follower_pressure_pa == 0.0 and Load(model="none").bed_mass_kg_m2 == 0.0
    assert Load(model="bed", mass_kg_m2=10.0).areal_mass_kg_m2 == 10.0


def test_the_flight_reference_leaves_at_one_g_and_flies_above_the_plate():
    assert takeoff_phase(1.0) == pytest.approx(math.pi / 2)
    with pytest.raises(ParameterError, match="gamma"):
        takeoff_phase(0.99)
    for gamma in (1.2, 2.0, 3.0):
        p0, p1 = takeoff_phase(gamma), landing_phase(gamma)
        assert abs(flight_gap(p1, gamma)) < 1e-10
        inside = np.linspace(p0, p1, 50)[1:-1]
        assert all(flight_gap(p, gamma) < 0.0 for p in inside)  # the bed is above the plate in flight


def _plate_events(gamma, periods=2, bed_kg_m2=1e-6, restitution=0.0):
    """The phases ``ωt`` [rad] at which the middle node's bed of a very stiff, taut strip driven at A sin ωt
    (both ends, A ω² = Γ g) leaves and lands, stepped one base step at a time after 6 periods."""
    amp = gamma * G0 / OMEGA**2
    spec = PanelSpec(thickness_m=0.006, slack_m=-0.003, n_elements=8, material=MooneyRivlin(C10=4.6e9, C01=1.2e9),
                     carrier_damping_ratio=0.0)
    motion = HarmonicEndMotion(FREQ, 0j, -1j * amp, 0j, -1j * amp)
    stepper, _ = _stepper(spec, motion, SolverSettings(ramp_cycles=2.0), 1 / FREQ, bed_kg_m2, restitution)
    stepper.advance(6)
    bed = stepper.bed[0]
    mid = 4
    prev, events = bed[kernel.BED_CONTACT, mid], []
    for _ in range(int(round(periods / FREQ / stepper.dt))):
        stepper._run(stepper.t + stepper.dt)
        c = bed[kernel.BED_CONTACT, mid]
        if c != prev:
            events.append(("land" if c > 0.5 else "off", stepper.t * OMEGA))
        prev = c
    return events, stepper


@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.0])
def test_a_plastic_bed_on_a_rigid_plate_leaves_and_lands_at_the_mehta_luck_phases(gamma):
    events, _ = _plate_events(gamma)
    kinds = [kind for kind, _ in events]
    assert kinds.count("off") == 2 and kinds.count("land") == 2  # one flight per period: periodic
    k = kinds.index("off")
    off, land = events[k][1], next(p for kind, p in events[k:] if kind == "land")
    cycle = 2 * math.pi * math.floor(off / (2 * math.pi))
    assert off - cycle == pytest.approx(takeoff_phase(gamma), rel=0.01)
    assert land - cycle == pytest.approx(landing_phase(gamma), rel=0.01)


def test_below_one_g_the_bed_never_leaves():
    events, stepper = _plate_events(0.9)
    assert events == []
    assert np.all(stepper.bed[0][kernel.BED_CONTACT, 1:-1] == 1.0)
    assert stepper.bed[2][kernel.BED_AIRBORNE] == 0.0


def test_a_bed_at_rest_stays_on_the_dead_weight_static_shape():
    spec = PanelSpec(n_elements=40, pressure_pa=0.0)
    load = Load(model="bed")
    xs, ys, _, _ = static_equilibrium(bed_static_spec(spec, load.bed_mass_kg_m2))
    stepper, (x0, y0, *_) = _stepper(spec, HarmonicEndMotion(FREQ), SolverSettings(), 1 / FREQ,
                                     load.bed_mass_kg_m2, 0.0)
    assert np.array_equal(x0, xs) and np.array_equal(y0, ys)
    stepper.advance(3)
    sag = ys.min()
    assert np.max(np.abs(stepper.y - ys)) < 1e-6 * abs(sag)
    assert np.all(stepper.bed[0][kernel.BED_CONTACT, 1:-1] == 1.0)
    # the bed's weight is carried: the dead weight's sag is deeper than the bare panel's
    assert sag < static_equilibrium(spec)[1].min()


def test_the_pressure_load_is_todays_panel_to_the_bit():
    """The values below are what the code before the load (commit ff7a7a4) gave for this panel."""
    spec = PanelSpec(n_elements=24, pressure_pa=300.0)
    motion = HarmonicEndMotion(FREQ, 0j, 1e-3j, 2e-4, 0.8e-3 + 0.3e-3j)
    settings = SolverSettings(n_cycles=4)
    a = simulate_panel(spec, motion, settings)
    b = simulate_panel(spec, motion, settings, load=Load(pressure_pa=300.0))
    pinned = {"max_acceleration_g": 1.536186512714391, "max_stress_pa": 219322.57241888027,
              "stress_range_pa": 49809.484213502525, "max_displacement_m": 0.0019126631629428144}
    for key, value in pinned.items():
        assert a.summary[key] == value and b.summary[key] == value, key
    for key, value in a.summary.items():
        if isinstance(value, float) and key != "wall_time_s":
            assert b.summary[key] == value, key
    none = simulate_panel(spec, motion, settings, load=Load(model="none"))
    assert none.summary["max_acceleration_g"] == 5.723331990338049  # the bare panel's at ff7a7a4


def test_a_load_that_is_not_a_load_is_refused():
    with pytest.raises(ParameterError, match="load"):
        simulate_panel(PanelSpec(n_elements=8), HarmonicEndMotion(FREQ), SolverSettings(n_cycles=2), load="bed")


def test_the_bed_figures_of_a_rigid_plate_are_the_flights():
    gamma = 2.0
    _, stepper = _plate_events(gamma, periods=1)
    code, _, rec = stepper.record(1)
    assert code == kernel.OK
    fig = stepper.bed_figures(rec)
    p0, p1 = takeoff_phase(gamma), landing_phase(gamma)
    amp = gamma * G0 / OMEGA**2
    # the airborne share of the period, the launch speed (the plate's at take-off), the speed relative to the plate
    # at landing, and the highest point of the flight above the plate
    assert fig["bed_airborne_fraction"] == pytest.approx((p1 - p0) / (2 * math.pi), rel=0.01)
    assert fig["bed_ejection_speed_m_s"] == pytest.approx(amp * OMEGA * math.cos(p0), rel=0.01)
    bed_v = amp * OMEGA * math.cos(p0) - G0 / OMEGA * (p1 - p0)
    assert fig["bed_landing_speed_m_s"] == pytest.approx(amp * OMEGA * math.cos(p1) - bed_v, rel=0.01)
    phases = np.linspace(p0, p1, 2001)
    height = max(-G0 / OMEGA**2 * flight_gap(p, gamma) for p in phases)
    assert fig["bed_throw_height_m"] == pytest.approx(height, rel=0.01)
    # a plastic landing loses the approach energy of the reduced mass (the light bed's own, nearly)
    assert fig["bed_impact_power_w_m2"] > 0.0


def test_a_bouncing_bed_comes_to_rest_between_flights():
    """With 0 < e < 1 a landing bounces; a sequence of bounces that ends within a step is a landing to stay, so
    the bed rests on the plate between its flights (below one g it never leaves again)."""
    events, stepper = _plate_events(1.5, periods=2, bed_kg_m2=1e-6, restitution=0.5)
    kinds = [kind for kind, _ in events]
    assert "land" in kinds  # it comes to rest
    code, _, rec = stepper.record(1)
    fig = stepper.bed_figures(rec)
    assert 0.0 < fig["bed_airborne_fraction"] < 1.0


def test_below_take_off_the_bed_is_the_panel_carrying_its_mass():
    """Driven below one g the bed never leaves, and the panel moves as the panel whose nodes carry the bed's mass
    (its density raised by it, no pressure; no carrier damping, which acts on the panel's own mass only). The
    difference is the contact step's splitting, first order in the step: 2e-5 here."""
    spec = PanelSpec(n_elements=40, slack_m=-0.001, pressure_pa=0.0, carrier_damping_ratio=0.0)
    amp = 4e-4  # A ω² = 0.27 g
    motion = HarmonicEndMotion(FREQ, 0.3 * amp, -1j * amp, 0.3 * amp * np.exp(0.5j), -1j * amp * np.exp(0.3j))
    settings = SolverSettings(n_cycles=20)
    bed = simulate_panel(spec, motion, settings, load=Load(model="bed", mass_kg_m2=5.0))
    dead = simulate_panel(bed_static_spec(spec, 5.0), motion, settings)
    assert bed.summary["bed_airborne_fraction"] == 0.0
    for key in ("max_displacement_m", "max_velocity_m_s", "max_acceleration_g", "max_stress_pa", "stress_range_pa"):
        assert bed.summary[key] == pytest.approx(dead.summary[key], rel=1e-4), key


def test_the_take_off_converges_at_first_order_in_the_step():
    gamma = 2.0
    amp = gamma * G0 / OMEGA**2
    spec = PanelSpec(thickness_m=0.006, slack_m=-0.003, n_elements=8, material=MooneyRivlin(C10=4.6e9, C01=1.2e9),
                     carrier_damping_ratio=0.0, pressure_pa=0.0)
    motion = HarmonicEndMotion(FREQ, 0j, -1j * amp, 0j, -1j * amp)
    xs, ys, _, _ = static_equilibrium(spec)
    dt0 = 0.72 * stable_step(spec, xs, ys, formulation="imex")
    errors = []
    for k in (1, 2, 4):
        stepper, _ = _stepper(spec, motion, SolverSettings(ramp_cycles=2.0, dt_s=dt0 / k), 1 / FREQ, 1e-6, 0.0)
        stepper.advance(6)
        bed = stepper.bed[0]
        while bed[kernel.BED_CONTACT, 4] > 0.5:
            stepper._run(stepper.t + stepper.dt)
        errors.append(stepper.t * OMEGA % (2 * math.pi) - takeoff_phase(gamma))
        assert 0.0 <= errors[-1] <= 1.5 * stepper.dt * OMEGA  # late by at most a step and a half
    assert 1.5 < errors[0] / errors[1] < 3.0 and 1.5 < errors[1] / errors[2] < 3.0


def _released_bed(restitution, safety, periods=3):
    """A slack strip with fixed ends and no damping, lifted 3 cm and released with a bed of 10 kg/m² on it
    (explicit steps: the formulation that conserves the strip's energy): ``(energy change, landing losses)`` over
    ``periods`` [J/m], the energy the strip's and the beds' (kinetic, elastic, gravity)."""
    from flipflow_opt.panel.energy import strip_energy

    spec = PanelSpec(n_elements=30, slack_m=0.004, thickness_m=0.004, pressure_pa=0.0, loss_factor=0.0,
                     carrier_damping_ratio=0.0)
    settings = SolverSettings(formulation="explicit", start_perturbation_m=0.03, ramp_cycles=0.0, safety=safety)
    stepper, _ = _stepper(spec, HarmonicEndMotion(FREQ), settings, 1 / FREQ, 10.0, restitution)
    bed, mb = stepper.bed[0], stepper.bed[1][kernel.BED_MASS]

    def energy():
        beds = 0.5 * mb * np.sum(bed[kernel.BED_VX, 1:-1] ** 2 + bed[kernel.BED_VY, 1:-1] ** 2)
        return (strip_energy(spec, stepper.x, stepper.y, stepper.vx, stepper.vy)["total"] + beds
                + mb * G0 * np.sum(bed[kernel.BED_Y, 1:-1]))

    e0 = energy()
    stepper.bed[2][:] = 0.0
    stepper.advance(periods)
    assert stepper.bed[2][kernel.BED_LANDINGS] > 100  # the bed flies and lands, again and again
    return energy() - e0, stepper.bed[2][kernel.BED_LOSS]


def test_the_energy_lost_is_the_landings():
    """Without damping the strip and its bed lose exactly what the landings lose: a plastic bed within 1 % at a
    step of 29 µs (the machine's runs take 21–27 µs); a bouncing one's bookkeeping error is first order in the
    step (the Moreau step's landings are judged at the step's end)."""
    change, loss = _released_bed(0.0, 0.225)
    assert loss > 0.5  # J/m: most of the 1.6 J/m the release gave
    assert abs(change + loss) <= 0.01 * loss
    errors = []
    for safety in (0.225, 0.1125):
        change, loss = _released_bed(0.5, safety)
        errors.append(abs(change + loss) / loss)
    assert errors[1] < 0.05 and 1.5 < errors[0] / errors[1] < 3.5


@pytest.mark.parametrize("formulation", ["imex", "explicit"])
def test_a_take_off_step_is_the_step_of_a_bed_already_in_flight(formulation):
    """A bed in contact carries its mass and weight into the step; when it takes off, its node's step must be
    the one of a bed already in flight. Both runs start from one state (a strip lifted 3 cm and released, with
    the default bed): one with every bed in contact, one with the beds that take off in the first already in
    flight. The take-off nodes' velocities after the step agree to rounding, under the IMEX solve too."""
    spec = PanelSpec(n_elements=30, slack_m=0.004, thickness_m=0.004, pressure_pa=0.0)
    settings = SolverSettings(formulation=formulation, start_perturbation_m=0.03, ramp_cycles=0.0)
    contact, _ = _stepper(spec, HarmonicEndMotion(FREQ), settings, 1 / FREQ, 43.4, 0.0)
    flying, _ = _stepper(spec, HarmonicEndMotion(FREQ), settings, 1 / FREQ, 43.4, 0.0)
    contact._run(contact.t + contact.dt)
    off = np.flatnonzero(contact.bed[0][kernel.BED_CONTACT] == 0.0)
    off = off[(off > 0) & (off < spec.n_elements)]
    assert off.size >= 5  # most of the beds leave at once
    fb = flying.bed[0]
    fb[kernel.BED_CONTACT, off], fb[kernel.BED_FN, off], fb[kernel.BED_FT, off] = 0.0, 0.0, 0.0
    flying._run(flying.t + flying.dt)
    assert np.all(flying.bed[0][kernel.BED_CONTACT, off] == 0.0)
    scale = np.max(np.abs(contact.vy))
    for a, b in ((contact.vy, flying.vy), (contact.vx, flying.vx), (contact.bed[0][kernel.BED_VY], fb[kernel.BED_VY])):
        assert np.max(np.abs(a[off] - b[off])) <= 1e-12 * scale


def test_the_contact_impulses_on_node_and_bed_are_equal_and_opposite_at_every_step():
    """Explicit steps (a node's velocity change is its own force's and its contact's): over every step of a
    released strip whose beds leave and land, each node's contact impulse ``m·Δv − dt·f`` is minus its bed's,
    ``m_b·(Δv_b − g·dt)``, to rounding (ends fixed, no damping)."""
    spec = PanelSpec(n_elements=30, slack_m=0.004, thickness_m=0.004, pressure_pa=0.0, loss_factor=0.0,
                     carrier_damping_ratio=0.0)
    settings = SolverSettings(formulation="explicit", start_perturbation_m=0.03, ramp_cycles=0.0)
    stepper, _ = _stepper(spec, HarmonicEndMotion(FREQ), settings, 1 / FREQ, 10.0, 0.0)
    prm, mb = stepper.common[0], stepper.bed[1][kernel.BED_MASS]
    m = spec.mass_per_area * spec.reference_length_m / spec.n_elements
    bed = stepper.bed[0]
    n1 = spec.n_elements + 1
    fx, fy, work = np.zeros(n1), np.zeros(n1), kernel.work_buffers(n1)
    worst, scale, changes = 0.0, 0.0, 0
    for _ in range(3000):
        x, y, vx, vy = stepper.x.copy(), stepper.y.copy(), stepper.vx.copy(), stepper.vy.copy()
        vbx, vby, was = bed[kernel.BED_VX].copy(), bed[kernel.BED_VY].copy(), bed[kernel.BED_CONTACT].copy()
        kernel.forces(x, y, vx, vy, fx, fy, prm, True, work)
        t0, dt_prev = stepper.t, stepper.state[kernel.DT_PREV]
        stepper._run(t0 + stepper.dt)
        dth = 0.5 * (dt_prev + (stepper.t - t0))
        inner = slice(1, -1)
        for node_dv, bed_dv, f, g in ((stepper.vx - vx, bed[kernel.BED_VX] - vbx, fx, prm[kernel.GX]),
                                      (stepper.vy - vy, bed[kernel.BED_VY] - vby, fy, prm[kernel.GY])):
            on_node = m * node_dv[inner] - dth * f[inner]
            on_bed = mb * (bed_dv[inner] - g * dth)
            worst = max(worst, float(np.max(np.abs(on_node + on_bed))))
            scale = max(scale, float(np.max(np.abs(on_bed))))
        changes += int(np.sum(was[inner] != bed[kernel.BED_CONTACT, inner]))
    assert changes > 50  # beds leave and land during the run
    assert worst <= 1e-12 * scale
