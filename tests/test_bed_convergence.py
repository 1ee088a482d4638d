"""Convergence of a periodic bed design with the mesh and the step (flipflow_opt/panel/contact.py).

The design: a stiff, taut, well-damped strip (the machine's polyurethane ×100, 2 mm pre-stretch, loss factor 0.2,
carrier damping 0.3) whose ends move together along the deck's normal at Γ = 1.5, carrying a 2 kg/m² plastic
bed. It settles on a period-1 orbit at every mesh and step here; its bed flies 65 % of the time and lands at
0.25 m/s. Measured figures and rates are in ``docs/panel.md`` ("Convergence with a bed")."""

from __future__ import annotations

import math

import pytest

from flipflow_opt.panel.load import Load
from flipflow_opt.panel.material import MooneyRivlin
from flipflow_opt.panel.motion import HarmonicEndMotion
from flipflow_opt.panel.solver import SolverSettings, simulate_panel
from flipflow_opt.panel.spec import G0, PanelSpec

FREQ = 13.0
AMP = 1.5 * G0 / (2 * math.pi * FREQ) ** 2
#: the figures that converge at second order in the element size (the ratio of successive differences ≥ 2.5)
SECOND_ORDER = ("max_deflection_m", "max_stress_pa", "stress_range_pa", "bed_throw_height_m")


def _run(n_elements: int, safety: float = 0.9):
    base = PanelSpec().material
    spec = PanelSpec(n_elements=n_elements, slack_m=-0.002, thickness_m=0.0044, loss_factor=0.2,
                     carrier_damping_ratio=0.3, material=MooneyRivlin(C10=100 * base.C10, C01=100 * base.C01))
    res = simulate_panel(spec, HarmonicEndMotion(FREQ, 0j, -1j * AMP, 0j, -1j * AMP), SolverSettings(safety=safety),
                         load=Load(model="bed", mass_kg_m2=2.0))
    assert res.ok and res.orbit == "period-1", (res.status, res.orbit)
    return res.summary


@pytest.fixture(scope="module")
def meshes():
    return [_run(n) for n in (20, 40, 80)]


def test_a_periodic_bed_design_converges_with_the_mesh(meshes):
    """20 / 40 / 80 elements: the deflection, the stresses and the bed's flight height at second order (measured
    ratios of successive differences 3.3–4.0), the velocity and the airborne fraction within 0.1 % and 1 %."""
    for key in SECOND_ORDER:
        a, b, c = (m[key] for m in meshes)
        assert abs(a - b) >= 2.5 * abs(b - c) > 0.0, (key, a, b, c)
    v = [m["max_velocity_m_s"] for m in meshes]
    assert max(v) - min(v) <= 1e-3 * v[-1]
    f = [m["bed_airborne_fraction"] for m in meshes]
    assert 0.5 < f[-1] < 0.8 and max(f) - min(f) <= 0.01 * f[-1]


def test_a_periodic_bed_design_converges_with_the_step(meshes):
    """Half the step at 40 elements moves the deflection, the stresses, the velocity and the flight height by
    less than 0.1 % and the airborne fraction by less than 0.5 % (first order: the take-off is found at the step
    after it)."""
    coarse, fine = meshes[1], _run(40, safety=0.45)
    for key in SECOND_ORDER + ("max_velocity_m_s",):
        assert fine[key] == pytest.approx(coarse[key], rel=1e-3), key
    assert fine["bed_airborne_fraction"] == pytest.approx(coarse["bed_airborne_fraction"], rel=5e-3)
