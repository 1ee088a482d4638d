"""Mooney–Rivlin polyurethane of the panel against independent references: finite differences of the
strain energy, the 3-D incompressible Mooney–Rivlin Cauchy stress written out here, Table 1 and the
validation contract (ParameterError naming field and value)."""

import math

import numpy as np
import pytest

from flipflow_opt._validation import ParameterError
from flipflow_opt.panel import MooneyRivlin

C10, C01 = 460e3, 120e3  # Table 1 [Pa]
STATES = ("plane_strain", "uniaxial")
LAMBDAS = np.linspace(0.6, 1.6, 41)


def _principal_stretches(lam, state):
    """(λ1, λ2, λ3) of the strip's deformation state, incompressible (λ1·λ2·λ3 = 1)."""
    lam = np.asarray(lam, float)
    if state == "plane_strain":
        return lam, np.ones_like(lam), 1.0 / lam
    return lam, lam**-0.5, lam**-0.5


def _invariant_energy(lam, state, c10=C10, c01=C01):
    """W = C10(I1 − 3) + C01(I2 − 3) from the invariants of the principal stretches."""
    l1, l2, l3 = _principal_stretches(lam, state)
    i1 = l1**2 + l2**2 + l3**2
    i2 = (l1 * l2) ** 2 + (l2 * l3) ** 2 + (l3 * l1) ** 2
    return c10 * (i1 - 3.0) + c01 * (i2 - 3.0)


def _cauchy_3d(lam, state, c10=C10, c01=C01):
    """Principal Cauchy stresses of incompressible Mooney–Rivlin, σ = −p·I + 2C10·B − 2C01·B⁻¹, with the
    pressure p fixed by the traction-free faces σ3 = 0. Returns (σ1, σ2, σ3)."""
    l1, l2, l3 = _principal_stretches(lam, state)
    raw = [2 * c10 * li**2 - 2 * c01 * li**-2 for li in (l1, l2, l3)]
    p = raw[2]
    return raw[0] - p, raw[1] - p, raw[2] - p


@pytest.mark.parametrize("state", STATES)
def test_stress_is_energy_derivative_and_tangent_is_stress_derivative(state):
    mat = MooneyRivlin(state=state)
    h = 1e-5
    for lam in LAMBDAS:
        dW = (mat.strain_energy(lam + h) - mat.strain_energy(lam - h)) / (2 * h)
        dP = (mat.nominal_stress(lam + h) - mat.nominal_stress(lam - h)) / (2 * h)
        P = float(mat.nominal_stress(lam))
        T = float(mat.tangent(lam))
        scale_p = max(abs(P), mat.shear_modulus * 1e-3)  # P passes through 0 at λ = 1
        assert abs(dW - P) / scale_p < 1e-6, (state, lam, dW, P)
        assert abs(dP - T) / abs(T) < 1e-6, (state, lam, dP, T)


@pytest.mark.parametrize("state", STATES)
def test_strain_energy_matches_invariants(state):
    mat = MooneyRivlin(state=state)
    np.testing.assert_allclose(mat.strain_energy(LAMBDAS), _invariant_energy(LAMBDAS, state), rtol=1e-12,
                               atol=1e-9)
    assert float(mat.strain_energy(1.0)) == pytest.approx(0.0, abs=1e-9)


def test_initial_modulus_plane_strain_and_uniaxial():
    ps = MooneyRivlin(state="plane_strain")
    ua = MooneyRivlin(state="uniaxial")
    # plane strain: 4μ = 8(C10 + C01) = 4.64 MPa; uniaxial: 3μ = 6(C10 + C01)
    assert ps.initial_modulus == pytest.approx(8 * (C10 + C01), rel=1e-12)
    assert ps.initial_modulus == pytest.approx(4.64e6, rel=1e-12)
    assert ua.initial_modulus == pytest.approx(6 * (C10 + C01), rel=1e-12)
    assert ua.initial_modulus == pytest.approx(3 * ua.shear_modulus, rel=1e-12)
    assert ps.shear_modulus == pytest.approx(2 * (C10 + C01), rel=1e-12)
    # small-strain secant equals the initial modulus
    eps = 1e-7
    for mat in (ps, ua):
        assert float(mat.nominal_stress(1 + eps)) / eps == pytest.approx(mat.initial_modulus, rel=1e-5)


@pytest.mark.parametrize("state", STATES)
def test_cauchy_and_von_mises_from_3d_mooney_rivlin(state):
    mat = MooneyRivlin(state=state)
    s1_ref, s2_ref, s3_ref = _cauchy_3d(LAMBDAS, state)
    np.testing.assert_allclose(s3_ref, 0.0, atol=1e-9)
    s1, s2 = mat.cauchy_stress(LAMBDAS)
    scale = mat.shear_modulus
    np.testing.assert_allclose(s1, s1_ref, rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(s2, s2_ref, rtol=1e-12, atol=1e-12 * scale)
    # nominal stress is the force per reference area: P = σ1·λ2·λ3 = σ1/λ
    np.testing.assert_allclose(mat.nominal_stress(LAMBDAS), s1_ref / LAMBDAS, rtol=1e-12, atol=1e-12 * scale)
    vm_ref = np.sqrt(s1_ref**2 - s1_ref * s2_ref + s2_ref**2)
    np.testing.assert_allclose(mat.von_mises(LAMBDAS), vm_ref, rtol=1e-12, atol=1e-12 * scale)


def test_plane_strain_law_closed_form():
    """σ_i − σ_3 = 2(λ_i² − λ_3²)(C10 + C01·λ_j²), λ = (λ, 1, 1/λ), σ3 = 0, written out."""
    mat = MooneyRivlin()
    lam = LAMBDAS
    stretches = (lam, np.ones_like(lam), 1 / lam)
    s1 = 2 * (stretches[0] ** 2 - stretches[2] ** 2) * (C10 + C01 * stretches[1] ** 2)
    s2 = 2 * (stretches[1] ** 2 - stretches[2] ** 2) * (C10 + C01 * stretches[0] ** 2)
    c1, c2 = mat.cauchy_stress(lam)
    np.testing.assert_allclose(c1, s1, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(c2, s2, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(mat.von_mises(lam), np.sqrt(s1**2 - s1 * s2 + s2**2), rtol=1e-12, atol=1e-6)
    # unstressed at λ = 1
    assert float(mat.von_mises(1.0)) == pytest.approx(0.0, abs=1e-9)


def test_table1_defaults():
    mat = MooneyRivlin()
    assert mat.rho == 1200.0
    assert mat.C10 == 460e3
    assert mat.C01 == 120e3
    assert mat.D1 == 1e-6
    assert mat.state == "plane_strain"


@pytest.mark.parametrize("kwargs, field, value", [
    (dict(C10=-200e3, C01=100e3), "C10 + C01", -100e3),
    (dict(C10=0.0, C01=0.0), "C10 + C01", 0.0),
    (dict(C10=-100e3, C01=50e3, state="uniaxial"), "C10 + C01", -50e3),
    (dict(rho=0.0), "rho", 0.0),
    (dict(rho=-1200.0), "rho", -1200.0),
    (dict(D1=-1e-6), "D1", -1e-6),
    (dict(state="biaxial"), "state", "biaxial"),
    (dict(C10=float("nan")), "C10", float("nan")),
    (dict(C01="120e3"), "C01", "120e3"),
    (dict(rho=float("nan")), "rho", float("nan")),
    (dict(rho="dense"), "rho", "dense"),
    (dict(D1=float("inf")), "D1", float("inf")),
])
def test_bad_material_inputs_raise_parameter_error(kwargs, field, value):
    with pytest.raises(ParameterError) as exc:
        MooneyRivlin(**kwargs)
    err = exc.value
    assert err.field == field
    msg = str(err)
    assert field in msg
    assert repr(value) in msg or (isinstance(value, float) and math.isnan(value) and "nan" in msg)
    assert isinstance(err, ValueError)
