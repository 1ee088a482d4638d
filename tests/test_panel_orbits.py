"""Orbits of any period (flipflow_opt/panel/solver.py): a snapping panel that settles on a period-4 orbit
is reported as ``period-4`` with peaks over the whole orbit that do not depend on the cycle cap; a
period-1 case stays ``period-1``; a fixed number of cycles is ``unchecked``; bad settings name the field.
The period-4 point is the calibrated machine at ξ = 0.03 (z = 10), where the first round reported
111.7 / 127.4 / 137.7 / 137.8 g for caps of 200–203 cycles (it checked one and two periods only)."""

import dataclasses

import pytest

import flipflow_opt as ff
from flipflow_opt._validation import ParameterError
from flipflow_opt.panel import SolverSettings

KEYS = ("panel_max_acceleration_g", "panel_max_stress_pa", "panel_max_displacement_m", "panel_max_velocity_m_s")


def _with(design, **solver):
    return dataclasses.replace(design, solver=dataclasses.replace(design.solver, **solver))


def test_a_period_4_orbit_is_found_and_its_peaks_do_not_depend_on_the_cap():
    d = ff.Design.from_paper().replace_path("body.xi_x", 0.03)
    recs = [ff.evaluate(_with(d, max_cycles=cap)) for cap in (200, 237, 301)]
    assert all(r["panel_orbit"] == "period-4" and r["panel_period_multiple"] == 4 for r in recs), \
        [r["panel_orbit"] for r in recs]
    assert all(r["panel_converged"] for r in recs)
    for key in KEYS:
        assert max(r[key] for r in recs) <= 1.005 * min(r[key] for r in recs), key
    # looking for period 2 at most (the first round's check) cannot settle it
    two = ff.evaluate(_with(d, max_cycles=200, max_period=2))
    assert two["panel_orbit"] == "unsettled" and not two["panel_converged"]


def test_a_period_1_case_stays_period_1():
    rec = ff.evaluate(ff.Design.from_paper())
    assert rec["panel_orbit"] == "period-1" and rec["panel_period_multiple"] == 1 and rec["panel_converged"]


def test_a_fixed_number_of_cycles_is_unchecked():
    rec = ff.evaluate(_with(ff.Design.from_paper(), n_cycles=8))
    assert rec["panel_orbit"] == "unchecked" and not rec["panel_converged"]


@pytest.mark.parametrize("value", [0, -1, 65])
def test_bad_max_period_names_the_field(value):
    with pytest.raises(ParameterError, match="max_period"):
        SolverSettings(max_period=value)
