"""Fatigue by rainflow counting and Miner's rule (flipflow_opt/panel/fatigue.py): the library's count of the
ASTM E1049-85 example, Miner's sum by hand, a periodic orbit counted closed-loop giving the same damage per
hour from one period and from three, the streamed reversals of a window against the direct ones, the
Goodman correction, and the life in an evaluation record."""

import math

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.panel.fatigue import ASSUMED, Fatigue, ReversalStream, cycles, life_hours, reversals

#: ASTM E1049-85, §5.4.4 (Fig. 6): the loading and its rainflow count, range → cycles
ASTM_LOADING = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]
ASTM_COUNT = {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


def test_the_textbook_sequence_gives_its_count_and_the_damage_is_miners_sum():
    rng, mean, count = cycles(ASTM_LOADING, closed=False)
    got = {}
    for r, c in zip(rng, count):
        got[float(r)] = got.get(float(r), 0.0) + float(c)
    assert got == ASTM_COUNT
    f = Fatigue(strength_coefficient_pa=10.0, exponent=3.0)
    by_hand = sum(c * (0.5 * r / 10.0) ** 3 for r, c in ASTM_COUNT.items())
    assert f.damage(rng, mean, count) == pytest.approx(by_hand, rel=1e-12)


def test_a_periodic_orbit_gives_the_same_damage_per_hour_from_one_period_and_from_three():
    t = np.linspace(0.0, 1.0, 400, endpoint=False)
    one = 3e5 * np.sin(2 * np.pi * t) + 1e5 * np.sin(6 * np.pi * t + 0.4) + 2e4 * np.sin(14 * np.pi * t)
    three = np.tile(one, 3)
    f = Fatigue()
    life1, _ = life_hours([reversals(one)], 0.08, f, closed=True)
    life3, _ = life_hours([reversals(three)], 0.24, f, closed=True)
    assert life1 == pytest.approx(life3, rel=1e-12)
    # open, the residue's half cycles make one period's damage differ from a third of three periods'
    open1, _ = life_hours([reversals(one)], 0.08, f, closed=False)
    assert open1 != pytest.approx(life1, rel=1e-6)


def test_the_shortest_life_is_found_among_columns_and_skipped_columns_cannot_win():
    rng = np.random.default_rng(4)
    cols = [reversals(a * np.cumsum(rng.normal(size=500))) for a in (1e4, 3e4, 2e4, 5e3)]
    f = Fatigue()
    life, where = life_hours(cols, 10.0, f, closed=False)
    every = [10.0 / (3600.0 * f.damage(*cycles(c, False))) for c in cols]
    assert where == int(np.argmin(every)) and life == pytest.approx(min(every), rel=1e-12)


def test_the_streamed_reversals_of_a_window_are_the_direct_ones():
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(size=(1000, 3)), axis=0)
    stream = ReversalStream(3, capacity=4)  # grows as needed
    for j in range(10):
        stream.add(x[100 * j:100 * (j + 1)], j)
    for c, got in enumerate(stream.columns()):
        np.testing.assert_array_equal(got, reversals(x[:, c]))
    later = stream.columns(5)
    for c in range(3):
        assert set(later[c][:-1]) <= set(reversals(x[:, c])) and len(later[c]) < len(reversals(x[:, c]))


def test_a_chattering_stress_keeps_the_stream_bounded_and_the_damage():
    """A stress that reverses at every sample (a large swing with noise on it, as a chattering bed gives) keeps a
    column within its bound: the stream drops closed cycles below a gate (here a few % of the column's range,
    doubled from 10⁻³ until the column is half empty), and the damage of what is left is the uncompressed one's
    within 1e-9 (with m = 8 a cycle of 3 % of the range carries 10⁻¹² of the largest's damage)."""
    rng = np.random.default_rng(1)
    t = np.arange(20000)
    x = (3e5 * np.sin(2 * np.pi * t / 997.0) + 5e3 * rng.normal(size=t.size))[:, None]
    stream = ReversalStream(1, capacity=8, max_capacity=2048)
    for j in range(20):
        stream.add(x[1000 * j:1000 * (j + 1)], j)
    assert stream.buf.shape[1] <= 2048 and 0.0 < stream.gate_fraction <= 0.05
    full = reversals(x[:, 0])
    assert full.size > 5 * 2048  # the bound was needed
    f = Fatigue()
    exact = f.damage(*cycles(full, False))
    assert f.damage(*cycles(stream.columns()[0], False)) == pytest.approx(exact, rel=1e-9)


def test_goodman_raises_a_tensile_means_amplitude_and_leaves_a_compressive_one():
    f = Fatigue(mean_stress="goodman", ultimate_strength_pa=1e6)
    np.testing.assert_allclose(f.equivalent_amplitude([1e5, 1e5, 1e5], [5e5, -5e5, 1e6]), [2e5, 1e5, math.inf])
    assert Fatigue().equivalent_amplitude(1e5, 5e5) == 1e5


@pytest.mark.parametrize("kw, field", [({"exponent": 0.0}, "exponent"), ({"mean_stress": "gerber"}, "mean_stress"),
                                       ({"strength_coefficient_pa": -1.0}, "strength_coefficient_pa")])
def test_bad_fatigue_input_names_the_field(kw, field):
    with pytest.raises(ParameterError, match=field):
        Fatigue(**kw)


def test_the_record_has_the_life_and_where_it_is_and_flags_the_assumed_curve():
    import dataclasses

    from test_model_version import designs

    from flipflow_opt.pipeline import evaluate

    d = designs()["periodic_one_way"]
    rec = evaluate(d)
    assert rec["panel_fatigue_assumed"] is True and Fatigue().source == ASSUMED
    assert 0 < rec["panel_fatigue_life_h"] < math.inf
    assert 0 <= rec["panel_fatigue_element"] < d.panel.n_elements
    assert 0 < rec["panel_fatigue_position_m"] < d.panel.reference_length_m
    # a curve with half the strength coefficient: the life falls by 2^m
    weak = dataclasses.replace(d, panel=dataclasses.replace(d.panel, fatigue=Fatigue(strength_coefficient_pa=1e7,
                                                                                     source="a test")))
    wrec = evaluate(weak)
    assert wrec["panel_fatigue_assumed"] is False
    assert wrec["panel_fatigue_life_h"] == pytest.approx(rec["panel_fatigue_life_h"] / 2 ** 8, rel=1e-9)


def test_the_config_table_sets_the_curve_and_a_bad_key_names_it():
    from pathlib import Path

    from flipflow_opt.study.config import ConfigError, load_config, parse_config

    two = Path(__file__).resolve().parent / "data" / "two_variable.toml"
    data = load_config(two).model_dump(mode="json")
    data["machine"]["panel"]["fatigue"] = {"exponent": 6.0, "source": "the compound's own test"}
    base = parse_config(data, "f").build_problem().base
    assert base.panel.fatigue == Fatigue(exponent=6.0, source="the compound's own test")
    data["machine"]["panel"]["fatigue"] = {"slope": 6.0}
    with pytest.raises(ConfigError, match="slope"):
        parse_config(data, "f")
    data["machine"]["panel"]["fatigue"] = {"exponent": -1.0}
    with pytest.raises((ConfigError, ParameterError), match="exponent"):
        parse_config(data, "f").build_problem()
