"""The frames' modes with the deck's panels (flipflow_opt/deck/modes.py): a taut straight panel
against the closed form, the deck's orientations, and the taut phase of a real cycle."""

import dataclasses

import numpy as np
import pytest
from _discretisation import coarse_explicit, slack_machine

from flipflow_opt.body.modes import undamped_modes_hz
from flipflow_opt.deck import Deck, coupled_modes, deck_chord, strip_mass_coupling
from flipflow_opt.panel.load import Load
from flipflow_opt.pipeline import Design
from flipflow_opt.pipeline.evaluation import evaluate_with_panel


def test_taut_straight_panels_add_their_axial_and_geometric_springs():
    """No bending, no load: each panel is the straight string ``t·P'(λ)/L₀`` in x and ``N/L`` in y; with the
    deck's count and width and its mass on the frames the modes are the closed form of each direction."""
    base = Design.from_paper()
    panel = dataclasses.replace(base.panel, n_elements=40, slack_m=-0.003, bending=False, gravity_m_s2=0.0,
                                thickness_m=0.006)
    deck = Deck(n_panels=3, width_m=0.5, lump_mass=True)
    d = dataclasses.replace(base, panel=panel, deck=deck, load=Load(model="none"))
    m = coupled_modes(d.body, d.panel, d.deck, d.solver)
    lam = panel.span_m / panel.reference_length_m
    kx = 3 * 0.5 * panel.thickness_m * float(panel.material.tangent(lam)) / panel.reference_length_m
    ky = 3 * 0.5 * panel.thickness_m * float(panel.material.nominal_stress(lam)) / panel.span_m
    mass = 3 * 0.5 * panel.material.rho * panel.thickness_m * panel.reference_length_m
    assert m.panel_mass_kg == pytest.approx(mass, rel=1e-12)
    b = d.body
    expected = np.sort([*undamped_modes_hz(b.m1 + mass / 2, b.m2 + mass / 2, b.k1x, b.k2x + kx),
                        *undamped_modes_hz(b.m1 + mass / 2, b.m2 + mass / 2, b.k1y, b.k2y + ky)])
    assert np.allclose(m.static_hz, expected, rtol=1e-6)
    assert kx > 0.5 * b.k2x  # a taut 6 mm deck is as stiff as the shear springs: the modes move a lot
    assert m.static_hz[2] > 1.15 * m.body_hz[2]
    unlumped = coupled_modes(d.body, d.panel, Deck(n_panels=3, width_m=0.5), d.solver)
    assert unlumped.panel_mass_kg == 0.0  # Table 2's masses carry the panels already: nothing added twice
    assert np.all(np.asarray(unlumped.static_hz) > np.asarray(m.static_hz))


def test_an_alternating_deck_cancels_the_cross_terms_and_one_orientation_keeps_them():
    k = np.array([[1777.0, -212.9], [212.9, 215.7]])
    alt = deck_chord(Deck(n_panels=4), k)
    assert alt[0, 1] == 0.0 and alt[1, 0] == 0.0 and alt[0, 0] == pytest.approx(4 * 0.84 * 1777.0)
    one = deck_chord(Deck(n_panels=4, pattern="floating_to_fixed"), k)
    assert one[0, 1] == pytest.approx(4 * 0.84 * 212.9) and one[1, 0] == pytest.approx(-4 * 0.84 * 212.9)


def test_the_taut_phase_of_a_cycle_stiffens_the_chord():
    """On the coarse explicit mesh, the slack one-way machine's steady cycle: at its taut phase
    the panels pull harder than at rest, so the chord is stiffer and the x mode 2 higher than with the static
    chord."""
    d = coarse_explicit(slack_machine())
    m = coupled_modes(d.body, d.panel, d.deck, d.solver, taut_cycle=evaluate_with_panel(d)[1])
    assert m.taut_chord_n_m[0, 0] > m.static_chord_n_m[0, 0]
    assert m.taut_hz[2] > m.static_hz[2] > m.body_hz[2]
    t = m.table()
    assert list(t["mode"]) == [1, 2, 3, 4] and (t["static_shift_hz"] >= -1e-9).all()


def test_consistent_strip_inertia_keeps_the_mass_and_moves_it_between_the_frames():
    """The strips carried as their ends' interpolation: the total mass is unchanged (δM sums to zero), the
    diagonal loses about a sixth of the strips' mass (M/3 instead of M/2 on each frame) to the coupling; a
    diagonal coupling is the same as added masses."""
    from flipflow_opt.body.modes import frames_with_chord_modes_hz

    d = Design.from_paper()
    dm = strip_mass_coupling(d.panel, d.deck)
    total = d.deck.width_m * d.deck.n_panels * d.panel.mass_per_area * d.panel.reference_length_m
    assert dm.sum() == pytest.approx(0.0, abs=1e-12 * total)
    assert dm[0, 1] == pytest.approx(total / 6, rel=0.01) and dm[0, 0] == pytest.approx(-total / 6, rel=0.01)
    b = d.body
    a = frames_with_chord_modes_hz(b.m1, b.m2, (b.k1x, b.k1y), (b.k2x, b.k2y), added_mass=(1.5, 0.7))
    c = frames_with_chord_modes_hz(b.m1, b.m2, (b.k1x, b.k1y), (b.k2x, b.k2y), mass_coupling=[[1.5, 0], [0, 0.7]])
    assert np.allclose(a, c, rtol=1e-12)
    with pytest.raises(ValueError, match="mass_coupling"):
        frames_with_chord_modes_hz(b.m1, b.m2, (b.k1x, b.k1y), (b.k2x, b.k2y), mass_coupling=[[0, 1], [2, 0]])
