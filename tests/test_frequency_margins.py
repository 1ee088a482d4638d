"""Operating-frequency robustness: the resonance and anti-resonance margins against the steady response they
describe, and ``Robustness.frequency_hz`` evaluating every drift corner at the operating frequency ± Δ as well."""

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.body.modes import undamped_modes_hz
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.steady import steady_response
from flipflow_opt.optimise.robustness import Robustness, robustness_metrics
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import frequency_margins


def test_margins_vanish_at_the_modes_and_at_the_anti_resonance():
    body = ScreenBody.from_paper(xi_x=1e-4, z_x=10.0)  # nearly undamped: the features are sharp
    f1, f2 = undamped_modes_hz(body.m1, body.m2, body.k1x, body.k2x)
    assert frequency_margins(body, f1)["resonance_margin_hz"] == pytest.approx(0.0, abs=1e-9)
    assert frequency_margins(body, f2 + 0.3)["resonance_margin_hz"] == pytest.approx(0.3, rel=1e-9)
    # the anti-resonance margin is measured from the minimum of the fixed frame's steady amplitude
    f = np.linspace(f1 + 0.5, f2 - 0.2, 4001)
    x1 = np.abs(steady_response(body, f, Exciter.constant_force(100.0)).x1)
    f_min = f[int(np.argmin(x1))]
    assert frequency_margins(body, f_min)["antiresonance_margin_hz"] < 2 * (f[1] - f[0])


def test_the_paper_design_sits_between_its_anti_resonance_and_second_mode():
    rec_f = frequency_margins(Design.from_paper().body, 13.0)
    assert 0.3 < rec_f["antiresonance_margin_hz"] < 0.7 and 0.4 < rec_f["resonance_margin_hz"] < 1.0


def test_frequency_offset_adds_both_offsets_to_every_corner():
    d = Design.from_paper()
    seen = []

    def fake(design):
        seen.append((design.body.xi_x, design.body.z_x, design.operating_hz))
        return {"status": "ok", "panel_max_acceleration_g": 40.0 + design.operating_hz - 13.0,
                "panel_max_stress_pa": 7e5}

    nominal = {"panel_max_acceleration_g": 40.0, "panel_max_stress_pa": 7e5}
    out = robustness_metrics(d, nominal, Robustness(frequency_hz=0.5), fake)
    assert len(seen) == 12 and sorted({f for _, _, f in seen}) == [12.5, 13.0, 13.5]  # f itself kept
    assert out["robust_min_acceleration_g"] == pytest.approx(39.5) and len(out["robust_corners"]) == 12
    seen.clear()
    robustness_metrics(d, nominal, Robustness(), fake)
    assert len(seen) == 4 and {f for _, _, f in seen} == {13.0}


@pytest.mark.parametrize("value", [0.0, -0.5, 5.0, True])
def test_bad_frequency_offset_names_the_field(value):
    with pytest.raises(ParameterError, match="frequency_hz"):
        Robustness(frequency_hz=value)
