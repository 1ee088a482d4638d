"""Parameters of the screen body, its exciter and the speed profiles.

References: Tang 2020, Table 2 typed in here; the damping groups of sect. II.A (``r2 = ξ·2·m2·sqrt(k1/m1)``,
``r1 = z·r2``) evaluated by hand; the Oustaloup construction (eqs 8–9, gain ``ωh^β``) re-typed here for
the equivalent damping ``Im G(iω)/ω`` of a fractional shear spring.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.body.fractional import FractionalSpring
from flipflow_opt.body.params import Exciter, FractionalShearParams, ScreenBody
from flipflow_opt.body.profiles import CoastDown, LinearRamp, MotorRise
from flipflow_opt.body.springs import KelvinVoigtSpring

# Tang 2020, Table 2 (totals over the springs of a kind)
M1, M2 = 69.257, 9.686  # [kg]
K1, K2 = 140_000.0, 60_000.0  # [N/m]
XI, Z = 0.03, 12.0

PAPER_KW = dict(m1=M1, m2=M2, k1x=K1, k1y=K1, k2x=K2, k2y=2 * K2, xi_x=XI, z_x=Z, xi_y=XI, z_y=Z)


def _r2(xi, m1, m2, k1):
    """Shear damper [N·s/m] from the damping ratio: ``ξ·2·m2·P1``, ``P1 = sqrt(k1/m1)``."""
    return xi * 2.0 * m2 * math.sqrt(k1 / m1)


def _oustaloup_h(s, beta, band_hz, order):
    """``H(s) = ωh^β·Π (s + ω'_i)/(s + ω_i)``, ``i = −N…N`` (Tang 2020, eqs 8–9), re-typed here."""
    wb, wh = 2 * math.pi * band_hz[0], 2 * math.pi * band_hz[1]
    n = 2 * order + 1
    h = wh**beta
    for i in range(-order, order + 1):
        wz = wb * (wh / wb) ** ((i + order + 0.5 * (1 - beta)) / n)
        wp = wb * (wh / wb) ** ((i + order + 0.5 * (1 + beta)) / n)
        h = h * (s + wz) / (s + wp)
    return h


# ------------------------------------------------------------------------------------------ Table 2


def test_from_paper_equals_table2():
    b = ScreenBody.from_paper()
    assert (b.m1, b.m2, b.k1x, b.k2x, b.xi_x, b.z_x) == (M1, M2, K1, K2, XI, Z)
    # y direction: k1y = k1x, k2y = 2·k2x (sect. IV.A), same damping groups
    assert (b.k1y, b.k2y, b.xi_y, b.z_y) == (K1, 2 * K2, XI, Z)
    assert b.shear_x is None
    assert b == ScreenBody(**PAPER_KW)


def test_from_paper_ties_follow_overridden_x_values():
    b = ScreenBody.from_paper(k1x=100_000.0, k2x=50_000.0, xi_x=0.1, z_x=20.0)
    assert (b.k1y, b.k2y, b.xi_y, b.z_y) == (100_000.0, 100_000.0, 0.1, 20.0)
    # an explicitly given y value wins over the tie
    b = ScreenBody.from_paper(k1x=100_000.0, k1y=90_000.0, k2x=50_000.0, k2y=70_000.0, xi_x=0.1, xi_y=0.05,
                              z_x=20.0, z_y=8.0)
    assert (b.k1x, b.k1y, b.k2x, b.k2y, b.xi_x, b.xi_y, b.z_x, b.z_y) == (
        100_000.0, 90_000.0, 50_000.0, 70_000.0, 0.1, 0.05, 20.0, 8.0)
    # untouched fields stay at Table 2
    assert (b.m1, b.m2) == (M1, M2)


def test_from_paper_unknown_keyword_is_an_error():
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(k3x=1.0)
    assert exc.value.field == "k3x"
    assert "k3x" in str(exc.value)
    with pytest.raises(ParameterError, match="_fractional"):
        ScreenBody.from_paper(_fractional=None)  # private field is not an input


# ------------------------------------------------------------------------------------------ damping


@pytest.mark.parametrize("kw", [
    {},
    dict(xi_x=0.1, z_x=10.0),
    dict(m1=80.0, m2=12.0, k1x=90_000.0, k1y=110_000.0, k2x=85_000.0, k2y=40_000.0, xi_x=0.2, z_x=25.0,
         xi_y=0.07, z_y=3.0),
])
def test_damping_groups_by_hand(kw):
    b = ScreenBody.from_paper(**kw)
    m1, m2 = b.m1, b.m2
    r2x = b.xi_x * 2 * m2 * math.sqrt(b.k1x / m1)
    r2y = b.xi_y * 2 * m2 * math.sqrt(b.k1y / m1)
    tol = 1e-14
    assert b.r2x == pytest.approx(r2x, rel=tol)
    assert b.r1x == pytest.approx(b.z_x * r2x, rel=tol)
    assert b.r2y == pytest.approx(r2y, rel=tol)
    assert b.r1y == pytest.approx(b.z_y * r2y, rel=tol)
    assert b.dampers() == pytest.approx({"r1x": b.z_x * r2x, "r2x": r2x, "r1y": b.z_y * r2y, "r2y": r2y}, rel=tol)
    assert set(b.dampers()) == {"r1x", "r2x", "r1y", "r2y"}
    # the groups back from the dampers
    assert b.xi_x_effective == pytest.approx(b.xi_x, rel=tol)
    assert b.mu == pytest.approx(m2 / m1, rel=tol)
    assert b.p1_rad_s("y") == pytest.approx(math.sqrt(b.k1y / m1), rel=tol)
    assert b.p2_rad_s("x") == pytest.approx(math.sqrt(b.k2x / m2), rel=tol)
    # spring objects carry the same numbers
    iso = b.isolation_spring("x")
    assert isinstance(iso, KelvinVoigtSpring)
    assert iso.k == b.k1x and iso.r == pytest.approx(b.z_x * r2x, rel=tol)
    assert b.shear_spring("y").k == b.k2y
    assert b.shear_spring("y").r == pytest.approx(r2y, rel=tol)


def test_table2_dampers_numbers():
    """Table 2: P1 = sqrt(140000/69.257) = 44.961 rad/s, r2 = 0.03·2·9.686·44.961 = 26.13 N·s/m, r1 = 12·r2."""
    d = ScreenBody.from_paper().dampers()
    assert d["r2x"] == pytest.approx(26.129, abs=1e-3)
    assert d["r1x"] == pytest.approx(313.55, abs=1e-2)
    assert d["r2y"] == d["r2x"] and d["r1y"] == d["r1x"]  # k1y = k1x and the same groups


def test_frozen_and_replace_revalidates():
    b = ScreenBody.from_paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        b.m1 = 70.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        Exciter.eccentric(0.02).m0e = 0.03
    with pytest.raises(dataclasses.FrozenInstanceError):
        FractionalShearParams(C=300.0, beta=0.5).beta = 0.3
    with pytest.raises(dataclasses.FrozenInstanceError):
        LinearRamp().ramp_s = 2.0
    b2 = dataclasses.replace(b, m1=80.0, xi_x=0.1)
    assert (b2.m1, b2.xi_x, b2.k2y) == (80.0, 0.1, 2 * K2)
    assert b2.r2x == pytest.approx(_r2(0.1, 80.0, M2, K1), rel=1e-14)
    assert b.m1 == M1  # original untouched
    with pytest.raises(ParameterError, match="m1"):
        dataclasses.replace(b, m1=-1.0)
    with pytest.raises(ParameterError, match="z_y"):
        dataclasses.replace(b, z_y=2000.0)
    # bodies are hashable values
    assert hash(b) == hash(ScreenBody(**PAPER_KW))


# ------------------------------------------------------------------------------------------ fractional


FRACTIONAL_CASES = [
    # C [N·m⁻¹·s^β], beta, band [Hz], order, reference [Hz]
    (300.0, 0.5, (0.01, 1000.0), 5, 13.0),
    (1500.0, 0.3, (0.1, 500.0), 3, 6.5),
    (40.0, 0.8, (0.01, 1000.0), 8, 20.0),
]


@pytest.mark.parametrize("C, beta, band, order, ref", FRACTIONAL_CASES)
def test_fractional_shear_spring(C, beta, band, order, ref):
    sp = FractionalShearParams(C=C, beta=beta, band_hz=band, order=order, reference_hz=ref)
    b = ScreenBody.from_paper(shear_x=sp)
    assert b.xi_x is None
    assert b.xi_y == XI and b.z_y == Z  # Table 2 values in y
    spring = FractionalSpring.from_static_stiffness(K2, C, beta, band, order)
    w = 2 * math.pi * ref
    g_spring = complex(spring.complex_stiffness(ref))
    # the spring's rational form against eqs 8–9 re-typed here: K0 = k2x − C·ωb^β, G = K0 + C·H(iω)
    k0 = K2 - C * (2 * math.pi * band[0]) ** beta
    g_ref = k0 + C * _oustaloup_h(1j * w, beta, band, order)
    assert abs(g_spring - g_ref) / abs(g_ref) < 1e-12
    r2x = g_spring.imag / w
    assert b.r2x == pytest.approx(r2x, rel=1e-12)
    assert b.r2x == pytest.approx(g_ref.imag / w, rel=1e-10)
    assert b.r1x == pytest.approx(Z * r2x, rel=1e-12)
    assert b.dampers()["r2x"] == pytest.approx(r2x, rel=1e-12)
    # damping ratio actually in force
    assert b.xi_x_effective == pytest.approx(r2x / (2 * M2 * math.sqrt(K1 / M1)), rel=1e-12)
    # the body's x shear spring is that spring, with static stiffness k2x (Table 2's static stiffness)
    shear = b.shear_spring("x")
    assert isinstance(shear, FractionalSpring)
    assert shear.static_stiffness == pytest.approx(K2, rel=1e-13)
    assert abs(complex(shear.complex_stiffness(0.0)) - K2) / K2 < 1e-12
    assert shear.maxwell_cells().static_stiffness == pytest.approx(K2, rel=1e-13)
    # loss factor at the reference frequency
    assert b.shear_x_loss_factor == pytest.approx(g_ref.imag / g_ref.real, rel=1e-10)
    # the y shear spring stays Kelvin–Voigt with its own groups
    shear_y = b.shear_spring("y")
    assert isinstance(shear_y, KelvinVoigtSpring)
    assert shear_y.k == 2 * K2 and shear_y.r == pytest.approx(_r2(XI, M1, M2, K1), rel=1e-14)


def test_fractional_with_xi_x_is_an_error():
    sp = FractionalShearParams(C=300.0, beta=0.5)
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(shear_x=sp, xi_x=0.03)
    assert exc.value.field == "xi_x"
    assert "xi_x" in str(exc.value) and "0.03" in str(exc.value)


def test_fractional_C_too_large_for_k2x():
    # C·ωb^β = 1e5·sqrt(2π·0.01) = 25 066 N/m > k2x = 20 000 N/m would need K0 < 0
    sp = FractionalShearParams(C=1e5, beta=0.5, band_hz=(0.01, 1000.0))
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(shear_x=sp, k2x=20_000.0)
    assert exc.value.field == "shear_x.C"
    assert "shear_x.C" in str(exc.value) and "100000" in str(exc.value)
    # with the Table 2 k2x = 60 000 N/m the same C is fine
    assert ScreenBody.from_paper(shear_x=sp).shear_spring("x").K0 == pytest.approx(
        K2 - 1e5 * math.sqrt(2 * math.pi * 0.01), rel=1e-12)


def test_fractional_replace_recomputes_spring():
    sp = FractionalShearParams(C=300.0, beta=0.5)
    b = ScreenBody.from_paper(shear_x=sp)
    b2 = dataclasses.replace(b, k2x=50_000.0)
    assert b2.shear_spring("x").static_stiffness == pytest.approx(50_000.0, rel=1e-13)
    assert b.shear_spring("x").static_stiffness == pytest.approx(K2, rel=1e-13)
    with pytest.raises(ParameterError) as exc:  # back to Kelvin–Voigt needs an xi_x
        dataclasses.replace(b, shear_x=None)
    assert exc.value.field == "xi_x"
    b3 = dataclasses.replace(b, shear_x=None, xi_x=0.05)
    assert b3.r2x == pytest.approx(_r2(0.05, M1, M2, K1), rel=1e-14)


# ------------------------------------------------------------------------------------------ validation


def _check_error(exc_info, field, value):
    err = exc_info.value
    msg = str(err)
    assert err.field == field, msg
    assert field in msg, msg
    assert repr(value) in msg, msg


_POSITIVE_FIELDS = ("m1", "m2", "k1x", "k1y", "k2x", "k2y")
_BAD_POSITIVE = (-1.0, 0.0, float("nan"), float("inf"), -float("inf"), "heavy", None, [70.0])

BODY_CASES = [(f, v) for f in _POSITIVE_FIELDS for v in _BAD_POSITIVE]
BODY_CASES += [(f, v) for f in ("xi_x", "xi_y") for v in (-0.01, 10.5, float("nan"), float("inf"), "low")]
BODY_CASES += [(f, v) for f in ("z_x", "z_y") for v in (-1.0, 1000.5, float("nan"), -float("inf"), "high")]
BODY_CASES += [("xi_y", None), ("z_x", None), ("z_y", None)]
BODY_CASES += [("xi_x", None)]  # Kelvin–Voigt x shear spring needs a damping ratio
BODY_CASES += [("shear_x", "fractional"), ("shear_x", 0.5)]


@pytest.mark.parametrize("field, value", BODY_CASES)
def test_screen_body_validation(field, value):
    kw = dict(PAPER_KW, **{field: value})
    with pytest.raises(ParameterError) as exc:
        ScreenBody(**kw)
    _check_error(exc, field, value)


@pytest.mark.parametrize("field, value", [("xi_x", 0.0), ("xi_x", 10.0), ("z_x", 0.0), ("z_y", 1000.0)])
def test_screen_body_range_ends_are_allowed(field, value):
    b = ScreenBody(**dict(PAPER_KW, **{field: value}))
    assert getattr(b, field) == value


@pytest.mark.parametrize("field, value", [("m1", -1.0), ("k1x", 0.0), ("k2y", float("inf")), ("z_x", -2.0),
                                          ("z_y", "x"), ("xi_y", 11.0)])
def test_from_paper_validation(field, value):
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(**{field: value})
    _check_error(exc, field, value)


@pytest.mark.parametrize("value", [-1.0, float("nan"), "low"])
def test_from_paper_bad_xi_x_names_xi_x(value):
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(xi_x=value)
    _check_error(exc, "xi_x", value)


@pytest.mark.parametrize("value", ["stiff", None])
def test_from_paper_non_number_k2x_is_a_parameter_error(value):
    with pytest.raises(ParameterError) as exc:
        ScreenBody.from_paper(k2x=value)
    _check_error(exc, "k2x", value)


@pytest.mark.parametrize("make, field, value", [
    (lambda v: ScreenBody(**dict(PAPER_KW, m1=v)), "m1", "69.257"),
    (lambda v: Exciter(m0e=v), "m0e", "0.02"),
    (lambda v: FractionalShearParams(C=v, beta=0.5), "C", "300"),
    (lambda v: LinearRamp(ramp_s=v), "ramp_s", "6"),
    (lambda v: ScreenBody(**dict(PAPER_KW, k2x=v)), "k2x", True),  # a bool is not a number here
])
def test_numeric_strings_are_rejected(make, field, value):
    with pytest.raises(ParameterError) as exc:
        make(value)
    _check_error(exc, field, value)


FRACTIONAL_BAD = [
    ("beta", 0.0), ("beta", 1.0), ("beta", -0.2), ("beta", 1.5), ("beta", float("nan")),
    ("C", 0.0), ("C", -300.0), ("C", float("inf")), ("C", "soft"),
    ("band_hz", (1000.0, 0.01)), ("band_hz", (5.0, 5.0)), ("band_hz", (0.0, 10.0)), ("band_hz", (-1.0, 10.0)),
    ("band_hz", (0.01, float("inf"))), ("band_hz", (0.01, 10.0, 100.0)), ("band_hz", (1.0,)),
    ("order", 0), ("order", -1), ("order", 21), ("order", 2.5), ("order", "five"),
    ("reference_hz", 0.0), ("reference_hz", -13.0), ("reference_hz", float("nan")),
]


@pytest.mark.parametrize("field, value", FRACTIONAL_BAD)
def test_fractional_shear_params_validation(field, value):
    kw = dict(C=300.0, beta=0.5, band_hz=(0.01, 1000.0), order=5, reference_hz=13.0)
    kw[field] = value
    with pytest.raises(ParameterError) as exc:
        FractionalShearParams(**kw)
    _check_error(exc, field, value)


@pytest.mark.parametrize("value", [None, 5.0, ("low", 10.0)])
def test_fractional_band_not_a_pair_of_numbers(value):
    with pytest.raises(ParameterError) as exc:
        FractionalShearParams(C=300.0, beta=0.5, band_hz=value)
    _check_error(exc, "band_hz", value)


EXCITER_BAD = [
    (dict(m0e=0.02, force_n=100.0), "m0e", 0.02),  # both
    (dict(), "m0e", None),  # neither
    (dict(m0e=0.0), "m0e", 0.0),
    (dict(m0e=-0.02), "m0e", -0.02),
    (dict(m0e=float("nan")), "m0e", float("nan")),
    (dict(m0e="big"), "m0e", "big"),
    (dict(force_n=0.0), "force_n", 0.0),
    (dict(force_n=-100.0), "force_n", -100.0),
    (dict(force_n=float("inf")), "force_n", float("inf")),
]


@pytest.mark.parametrize("kw, field, value", EXCITER_BAD)
def test_exciter_validation(kw, field, value):
    with pytest.raises(ParameterError) as exc:
        Exciter(**kw)
    _check_error(exc, field, value)
    if len(kw) != 1:  # both or neither: the message names the alternative too
        assert "force_n" in str(exc.value)


PROFILE_BAD = [
    (LinearRamp, dict(f_start_hz=5.0, f_end_hz=5.0), "f_end_hz", 5.0),
    (LinearRamp, dict(f_start_hz=0.0, f_end_hz=0.0), "f_end_hz", 0.0),
    (LinearRamp, dict(ramp_s=-1.0), "ramp_s", -1.0),
    (LinearRamp, dict(ramp_s=0.0), "ramp_s", 0.0),
    (LinearRamp, dict(ramp_s=float("inf")), "ramp_s", float("inf")),
    (LinearRamp, dict(f_start_hz=-2.0), "f_start_hz", -2.0),
    (LinearRamp, dict(f_end_hz=float("nan")), "f_end_hz", float("nan")),
    (MotorRise, dict(time_constant_s=0.0), "time_constant_s", 0.0),
    (MotorRise, dict(time_constant_s=-1.5), "time_constant_s", -1.5),
    (MotorRise, dict(f_end_hz=0.0), "f_end_hz", 0.0),
    (CoastDown, dict(time_constant_s=0.0), "time_constant_s", 0.0),
    (CoastDown, dict(time_constant_s=-2.0), "time_constant_s", -2.0),
    (CoastDown, dict(f_start_hz=-25.0), "f_start_hz", -25.0),
    (CoastDown, dict(f_start_hz="fast"), "f_start_hz", "fast"),
]


@pytest.mark.parametrize("cls, kw, field, value", PROFILE_BAD)
def test_profile_validation(cls, kw, field, value):
    with pytest.raises(ParameterError) as exc:
        cls(**kw)
    _check_error(exc, field, value)


# ------------------------------------------------------------------------------------------ exciter


def test_exciter_force_amplitude():
    f = np.array([[0.0, 1.0, 6.5], [13.0, 20.0, 25.0]])
    e = Exciter.eccentric(0.02)
    assert e.is_eccentric and e.m0e == 0.02 and e.force_n is None
    fa = e.force_amplitude(f)
    assert fa.shape == f.shape
    np.testing.assert_allclose(fa, 0.02 * (2 * np.pi * f) ** 2, rtol=1e-15, atol=0)
    assert float(e.force_amplitude(13.0)) == pytest.approx(0.02 * (2 * math.pi * 13.0) ** 2, rel=1e-15)
    c = Exciter.constant_force(250.0)
    assert not c.is_eccentric and c.force_n == 250.0 and c.m0e is None
    fc = c.force_amplitude(f)
    assert fc.shape == f.shape
    assert np.all(fc == 250.0)
    assert np.shape(c.force_amplitude(7.0)) == () and float(c.force_amplitude(7.0)) == 250.0
    assert Exciter.eccentric(0.02) == Exciter(m0e=0.02)
