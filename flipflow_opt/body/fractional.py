"""Fractional-derivative (shear) spring and its Oustaloup / Generalized Maxwell realisation.

Tang 2020 models the x shear springs by a fractional transfer function (Tang 2020, eq 3)

    ``G(s) = K0 + C·s^β``,  ``0 < β < 1``,

which is irrational and has no finite state-space realisation. Over a band ``[ωb, ωh]`` [rad/s] it is
replaced by the Oustaloup rational approximation ``s^β ≈ H(s)`` with ``2N+1`` real zero/pole pairs
(Tang 2020, eqs 7–9), and ``K0 + C·H(s)`` is expanded in partial fractions into a static spring plus
``2N+1`` Maxwell cells (Tang 2020, eqs 5–6 and 17–20), i.e. a
:class:`~flipflow_opt.body.springs.GeneralizedMaxwellSpring` that the time-domain models can integrate.

Conventions and deviations from the printed paper
-------------------------------------------------
- Corner frequencies: zeros ``ω'_i = ωb·(ωh/ωb)^((i+N+0.5(1−β))/(2N+1))`` (eq 8) and poles
  ``ω_i = ωb·(ωh/ωb)^((i+N+0.5(1+β))/(2N+1))`` (eq 9), ``i = −N…N``; in the s-plane the zeros and poles
  sit at ``s = −ω'_i`` and ``s = −ω_i``.
- Gain: the standard Oustaloup gain ``ωh^β``, so that ``H(0) = ωb^β``, ``H(∞) = ωh^β`` and
  ``|H(i·sqrt(ωb·ωh))| = (ωb·ωh)^(β/2)`` exactly. The paper prints other gains (eq 12:
  ``K01 = (ωb/ωu)^β``; eq 19: ``K01 = (ωb/ωh)^β·Π ω_i/ω'_i``), and its partial-fraction sums (eqs 17–20)
  run over ``i = 1…N`` although eqs 8–9 define ``2N+1`` cells; here all ``2N+1`` cells are kept.
- The static stiffness (``s → 0``) of the rational form is ``K0 + C·ωb^β``, not ``K0``: this is the value
  to compare with the shear springs' static stiffness in Tang 2020, Table 2
  (see :meth:`FractionalSpring.from_static_stiffness`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from flipflow_opt._validation import (
    ParameterError,
    check_int_range,
    check_nonnegative,
    check_positive,
    check_range,
)
from flipflow_opt.body.springs import GeneralizedMaxwellSpring, _ComplexStiffnessMixin, _omega

__all__ = [
    "OustaloupApproximation",
    "FractionalSpring",
    "FractionalFit",
    "fit_fractional_spring",
]


def _check_band(field: str, band) -> tuple[float, float]:
    """Validate a frequency band ``(low, high)`` [Hz] with ``0 < low < high``."""
    try:
        items = tuple(band)
    except TypeError:
        raise ParameterError(field, band, "a pair (low, high) of frequencies [Hz] with 0 < low < high") from None
    if len(items) != 2:
        raise ParameterError(field, band, "a pair (low, high) of frequencies [Hz] with 0 < low < high")
    low = check_positive(f"{field}[0]", items[0])
    high = check_positive(f"{field}[1]", items[1])
    if not high > low:
        raise ParameterError(field, band, "a pair (low, high) of frequencies [Hz] with 0 < low < high")
    return (low, high)


# --------------------------------------------------------------------------------------------------
# Oustaloup rational approximation
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OustaloupApproximation:
    """Rational approximation ``H(s) = gain·Π_i (s + ω'_i)/(s + ω_i)`` of ``s^β`` (Tang 2020, eqs 7–9).

    Attributes
    ----------
    zeros_rad_s : numpy.ndarray
        Zero corner frequencies ``ω'_i`` [rad/s], positive and ascending; the zeros in the s-plane are
        at ``s = −zeros_rad_s``.
    poles_rad_s : numpy.ndarray
        Pole corner frequencies ``ω_i`` [rad/s], positive and ascending; the poles in the s-plane are at
        ``s = −poles_rad_s``.
    gain : float
        High-frequency gain ``H(∞)`` [rad^β/s^β]; ``ωh^β`` for the Oustaloup construction.

    The arrays are stored read-only.
    """

    zeros_rad_s: np.ndarray
    poles_rad_s: np.ndarray
    gain: float

    def __post_init__(self):
        z = np.array(self.zeros_rad_s, dtype=float).ravel()
        p = np.array(self.poles_rad_s, dtype=float).ravel()
        if z.size == 0:
            raise ParameterError("zeros_rad_s", self.zeros_rad_s, "a non-empty array of corner frequencies")
        if p.size != z.size:
            raise ParameterError("poles_rad_s", self.poles_rad_s, f"the same length as zeros_rad_s ({z.size})")
        for name, arr in (("zeros_rad_s", z), ("poles_rad_s", p)):
            if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
                raise ParameterError(name, arr, "finite corner frequencies [rad/s] > 0")
            if np.any(np.diff(arr) <= 0):
                raise ParameterError(name, arr, "strictly ascending corner frequencies")
        gain = check_positive("gain", self.gain)
        z.setflags(write=False)
        p.setflags(write=False)
        object.__setattr__(self, "zeros_rad_s", z)
        object.__setattr__(self, "poles_rad_s", p)
        object.__setattr__(self, "gain", gain)

    @property
    def n_pairs(self) -> int:
        """Number of zero/pole pairs (``2N+1`` for the Oustaloup construction)."""
        return int(self.zeros_rad_s.size)

    def evaluate(self, s):
        """``H(s)`` for complex ``s`` [rad/s] (array-like), shaped like ``s``; ``H(∞) = gain``."""
        s = np.asarray(s, dtype=complex)
        inf = np.isinf(s)
        s_safe = np.where(inf, 0.0, s)[..., None]
        h = self.gain * np.prod((s_safe + self.zeros_rad_s) / (s_safe + self.poles_rad_s), axis=-1)
        return np.where(inf, self.gain + 0j, h)

    def partial_fractions(self) -> tuple[float, np.ndarray]:
        """Direct term and residues of ``H(s) = gain + Σ_i c_i/(s + ω_i)``.

        Returns
        -------
        direct : float
            ``gain`` (= ``H(∞)``).
        residues : numpy.ndarray
            ``c_i = gain·Π_j(ω'_j − ω_i)/Π_{j≠i}(ω_j − ω_i)`` [rad^(β+1)/s^(β+1)], in pole order.

        The residues are computed as ``gain·(ω'_i − ω_i)·Π_{j≠i}(ω'_j − ω_i)/(ω_j − ω_i)``, a product of
        ratios each of order one, so it neither overflows nor loses accuracy for many cells. When zeros
        and poles interlace (``ω'_1 < ω_1 < ω'_2 < …``), every ``c_i`` is negative.
        """
        z = self.zeros_rad_s
        p = self.poles_rad_s
        n = p.size
        res = np.empty(n)
        for i in range(n):
            others = np.arange(n) != i
            ratios = (z[others] - p[i]) / (p[others] - p[i])
            res[i] = self.gain * (z[i] - p[i]) * np.prod(ratios)
        return self.gain, res


def _oustaloup(beta: float, band_rad_s: tuple[float, float], order: int) -> OustaloupApproximation:
    """Oustaloup zeros/poles (Tang 2020, eqs 8–9) and gain ``ωh^β`` for ``s^β`` on ``[ωb, ωh]``."""
    wb, wh = band_rad_s
    n_cells = 2 * order + 1
    i = np.arange(-order, order + 1, dtype=float)
    log_ratio = np.log(wh / wb)
    zeros = wb * np.exp(log_ratio * (i + order + 0.5 * (1.0 - beta)) / n_cells)  # eq 8
    poles = wb * np.exp(log_ratio * (i + order + 0.5 * (1.0 + beta)) / n_cells)  # eq 9
    return OustaloupApproximation(zeros, poles, wh**beta)


# --------------------------------------------------------------------------------------------------
# Fractional spring
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FractionalSpring(_ComplexStiffnessMixin):
    """Fractional-derivative spring ``G(s) = K0 + C·s^β`` (Tang 2020, eq 3), realised by Oustaloup.

    Attributes
    ----------
    K0 : float
        Frequency-independent stiffness [N/m], ``>= 0``. Note that the static stiffness of the realised
        (rational) spring is ``K0 + C·ωb^β`` (:attr:`static_stiffness`), which is > 0 since ``C > 0``.
    C : float
        Fractional damping coefficient [N·m⁻¹·s^β], ``> 0``.
    beta : float
        Fractional order [-], ``0 < β < 1``.
    band_hz : tuple[float, float]
        Approximation band ``(fb, fh)`` [Hz], ``0 < fb < fh``; ``ωb, ωh = 2π·band_hz``.
    order : int
        Oustaloup order ``N`` in ``1…20``, giving ``2N+1`` zero/pole pairs (and Maxwell cells).

    ``complex_stiffness`` uses the rational form ``K0 + C·H(iω)`` (what the time-domain models integrate);
    ``exact_stiffness`` gives ``K0 + C·(iω)^β``. ``equivalent_damping`` [N·s/m] and ``loss_factor`` [-]
    come from the rational form.
    """

    K0: float
    C: float
    beta: float
    band_hz: tuple[float, float] = (0.01, 1000.0)
    order: int = 5

    def __post_init__(self):
        object.__setattr__(self, "K0", check_nonnegative("K0", self.K0))
        object.__setattr__(self, "C", check_positive("C", self.C))
        object.__setattr__(self, "beta", check_range("beta", self.beta, 0.0, 1.0, low_open=True, high_open=True))
        object.__setattr__(self, "band_hz", _check_band("band_hz", self.band_hz))
        object.__setattr__(self, "order", check_int_range("order", self.order, 1, 20))
        if not self.static_stiffness > 0.0:  # only if C·ωb^β underflows
            raise ParameterError("C", self.C, "large enough that the static stiffness K0 + C·ωb^β is > 0")

    # ---- construction -----------------------------------------------------------------------------

    @classmethod
    def from_static_stiffness(cls, k_static: float, C: float, beta: float,
                              band_hz: tuple[float, float] = (0.01, 1000.0), order: int = 5) -> FractionalSpring:
        """Spring whose rational form has static stiffness ``k_static`` [N/m] (e.g. Tang 2020, Table 2).

        ``K0 = k_static − C·ωb^β``; raises :class:`ParameterError` on ``C`` if that would be negative.
        """
        k_static = check_positive("k_static", k_static)
        C = check_positive("C", C)
        beta = check_range("beta", beta, 0.0, 1.0, low_open=True, high_open=True)
        band = _check_band("band_hz", band_hz)
        wb_beta = (2.0 * np.pi * band[0]) ** beta
        K0 = k_static - C * wb_beta
        if K0 < 0.0:
            if K0 >= -1e-12 * k_static:  # rounding when k_static == C·ωb^β exactly
                K0 = 0.0
            else:
                c_max = k_static / wb_beta
                raise ParameterError(
                    "C", C,
                    f"<= {c_max:.6g} N·m⁻¹·s^β: the static stiffness k_static = {k_static:.6g} N/m is too small "
                    f"for this C and band, since C·ωb^β = {C * wb_beta:.6g} N/m > k_static would need K0 < 0 "
                    f"(ωb = 2π·{band[0]:.6g} Hz, β = {beta:.6g})",
                )
        return cls(K0=K0, C=C, beta=beta, band_hz=band, order=order)

    # ---- band -------------------------------------------------------------------------------------

    @property
    def band_rad_s(self) -> tuple[float, float]:
        """``(ωb, ωh) = 2π·band_hz`` [rad/s]."""
        return (2.0 * np.pi * self.band_hz[0], 2.0 * np.pi * self.band_hz[1])

    def oustaloup(self) -> OustaloupApproximation:
        """Oustaloup approximation of ``s^β`` on the band (Tang 2020, eqs 8–9; gain ``ωh^β``)."""
        return _oustaloup(self.beta, self.band_rad_s, self.order)

    # ---- stiffnesses ------------------------------------------------------------------------------

    @property
    def static_stiffness(self) -> float:
        """Static stiffness of the rational form, ``K0 + C·ωb^β`` [N/m] (``G`` at ``s → 0``)."""
        return float(self.K0 + self.C * self.band_rad_s[0] ** self.beta)

    @property
    def high_frequency_stiffness(self) -> float:
        """Stiffness of the rational form as ω → ∞, ``K0 + C·ωh^β`` [N/m]."""
        return float(self.K0 + self.C * self.band_rad_s[1] ** self.beta)

    def complex_stiffness(self, freq_hz):
        """Rational-form complex stiffness ``K0 + C·H(iω)`` [N/m] at ``freq_hz`` [Hz], shaped like ``freq_hz``."""
        w = _omega(freq_hz)
        return self.K0 + self.C * self.oustaloup().evaluate(1j * w)

    def exact_stiffness(self, freq_hz):
        """Exact fractional stiffness ``K0 + C·(iω)^β = K0 + C·|ω|^β·e^{±iβπ/2}`` [N/m] (Tang 2020, eq 3)."""
        w = _omega(freq_hz)
        return self.K0 + self.C * np.abs(w) ** self.beta * np.exp(1j * np.sign(w) * self.beta * np.pi / 2.0)

    # ---- Generalized Maxwell realisation ----------------------------------------------------------

    def maxwell_cells(self) -> GeneralizedMaxwellSpring:
        """``K0 + C·H(s)`` as a static spring plus ``2N+1`` Maxwell cells (Tang 2020, eqs 6 and 17–20).

        With ``H(s) = gain + Σ c_i/(s + ω_i)`` and a Maxwell cell ``k s/(s + ω) = k − k ω/(s + ω)``:
        ``k_i = −C·c_i/ω_i`` [N/m], ``r_i = k_i/ω_i`` [N·s/m] (``τ_i = 1/ω_i``), and the static spring is
        ``K0 + C·ωb^β`` [N/m]. All ``k_i > 0`` because the zeros and poles interlace.
        """
        approx = self.oustaloup()
        _, residues = approx.partial_fractions()
        poles = approx.poles_rad_s
        k_i = -self.C * residues / poles
        if not np.all(np.isfinite(k_i)) or np.any(k_i <= 0.0):
            raise ArithmeticError(
                f"Oustaloup partial fractions gave non-positive Maxwell stiffnesses k_i = {k_i!r} for "
                f"beta = {self.beta}, band_hz = {self.band_hz}, order = {self.order}; "
                "the rational form cannot be realised by Maxwell cells"
            )
        r_i = k_i / poles
        return GeneralizedMaxwellSpring(self.static_stiffness, tuple(k_i), tuple(r_i))


# --------------------------------------------------------------------------------------------------
# Fitting (K0, C, β) to measured dynamic stiffness and loss angle
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FractionalFit:
    """Result of :func:`fit_fractional_spring`.

    Attributes
    ----------
    K0 : float
        Fitted frequency-independent stiffness [N/m].
    C : float
        Fitted fractional coefficient [N·m⁻¹·s^β].
    beta : float
        Fitted fractional order [-].
    residual_rms : float
        Root-mean-square (over the points, unweighted) of the relative complex error
        ``|G_model − G_meas|/|G_meas|`` [-] of the exact form ``K0 + C·(iω)^β``.
    n_points : int
        Number of measurement points used.
    spring : FractionalSpring
        Spring built from the fit with the requested ``band_hz`` and ``order``.
    """

    K0: float
    C: float
    beta: float
    residual_rms: float
    n_points: int
    spring: FractionalSpring


def _as_1d(field: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field, value, "a 1-D array of finite real numbers") from None
    if arr.ndim != 1:
        raise ParameterError(field, value, "a 1-D array of finite real numbers")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(field, value, "a 1-D array of finite real numbers")
    return arr


_BETA_MIN = 1e-6
_C_SCALED_MIN = 1e-12


def fit_fractional_spring(freq_hz, dynamic_stiffness, loss_angle_deg, *, band_hz=(0.01, 1000.0), order=5,
                          weights=None) -> FractionalFit:
    """Fit ``(K0, C, β)`` of the exact form ``K0 + C·(iω)^β`` (Tang 2020, eq 3) to measured data.

    Parameters
    ----------
    freq_hz : array-like
        Measurement frequencies [Hz], > 0 (at least 3 points).
    dynamic_stiffness : array-like
        Dynamic stiffness magnitude ``|G|`` [N/m], > 0. Tang 2020, eq 4 writes it from the storage
        stiffness ``K_i`` and the loss angle as ``|G| = sqrt(K_i² + (K_i·tan φ_i)²)``.
    loss_angle_deg : array-like
        Loss angle ``φ`` [deg] in ``(0, 90)``; the measured stiffness is ``G_meas = |G|·e^{iφ}``.
    band_hz, order :
        Oustaloup band [Hz] and order of the :class:`FractionalSpring` returned in ``spring``
        (they do not affect the fit, which uses the exact form).
    weights : array-like, optional
        Non-negative weights ``w_i`` multiplying the squared residual of each point (at least 3 > 0).

    Returns
    -------
    FractionalFit

    Notes
    -----
    The residuals are the relative complex errors ``(G_model − G_meas)/|G_meas|`` split into real and
    imaginary parts, minimised by :func:`scipy.optimize.least_squares` with bounds ``K0 ≥ 0``, ``C > 0``,
    ``0 < β < 1``. Internally ``C`` is scaled as ``C·ω_ref^β/K_ref`` (``ω_ref`` the geometric-mean
    measurement frequency, ``K_ref`` the median ``|G|``), which decouples ``C`` from ``β``. Starting values:
    for each ``β`` on a grid in ``(0, 1)`` the model is linear in ``(K0, C)``, solved by (non-negative)
    linear least squares; the best grid point starts the nonlinear refinement.
    """
    f = _as_1d("freq_hz", freq_hz)
    g_abs = _as_1d("dynamic_stiffness", dynamic_stiffness)
    phi = _as_1d("loss_angle_deg", loss_angle_deg)
    n = f.size
    if n < 3:
        raise ParameterError("freq_hz", freq_hz, "at least 3 measurement points")
    if g_abs.size != n:
        raise ParameterError("dynamic_stiffness", dynamic_stiffness, f"the same length as freq_hz ({n})")
    if phi.size != n:
        raise ParameterError("loss_angle_deg", loss_angle_deg, f"the same length as freq_hz ({n})")
    if np.any(f <= 0):
        raise ParameterError("freq_hz", freq_hz, "frequencies [Hz] > 0")
    if np.any(g_abs <= 0):
        raise ParameterError("dynamic_stiffness", dynamic_stiffness, "stiffness magnitudes [N/m] > 0")
    if np.any(phi <= 0) or np.any(phi >= 90):
        raise ParameterError("loss_angle_deg", loss_angle_deg, "loss angles [deg] in (0, 90)")
    if weights is None:
        w = np.ones(n)
    else:
        w = _as_1d("weights", weights)
        if w.size != n:
            raise ParameterError("weights", weights, f"the same length as freq_hz ({n})")
        if np.any(w < 0) or np.count_nonzero(w) < 3:
            raise ParameterError("weights", weights, "non-negative weights with at least 3 > 0")
    # validate the spring settings before the work
    band = _check_band("band_hz", band_hz)
    order = check_int_range("order", order, 1, 20)

    omega = 2.0 * np.pi * f
    g_meas = g_abs * np.exp(1j * np.deg2rad(phi))
    k_ref = float(np.median(g_abs))
    w_ref = float(np.exp(np.mean(np.log(omega))))
    x_rel = omega / w_ref
    # residual of point j: sqrt(w_j)·(G_model − G_meas)/|G_meas| = rel_j·(G_model − G_meas)/k_ref
    rel = np.sqrt(w) * k_ref / g_abs
    target = g_meas / k_ref

    def model_scaled(k0s, cs, beta):
        # G_model / k_ref with K0 = k0s·k_ref and C = cs·k_ref/ω_ref^β
        return k0s + cs * x_rel**beta * np.exp(1j * beta * np.pi / 2.0)

    def residuals(p):
        r = (model_scaled(*p) - target) * rel
        return np.concatenate([r.real, r.imag])

    # --- starting values: linear least squares in (K0, C) on a grid of beta ----------------------------
    b = np.concatenate([(target * rel).real, (target * rel).imag])
    best = None
    for beta in np.linspace(0.02, 0.98, 49):
        basis = x_rel**beta * np.exp(1j * beta * np.pi / 2.0) * rel
        a = np.column_stack([np.concatenate([rel, np.zeros(n)]), np.concatenate([basis.real, basis.imag])])
        sol, *_ = np.linalg.lstsq(a, b, rcond=None)
        k0s, cs = sol
        if k0s < 0.0 or cs <= 0.0:  # constrained: try each bound
            candidates = []
            cs_only = max(float(np.dot(a[:, 1], b) / np.dot(a[:, 1], a[:, 1])), _C_SCALED_MIN)
            candidates.append((0.0, cs_only))
            k0_only = max(float(np.dot(a[:, 0], b) / np.dot(a[:, 0], a[:, 0])), 0.0)
            candidates.append((k0_only, _C_SCALED_MIN))
            k0s, cs = min(candidates, key=lambda c: float(np.sum((a @ np.array(c) - b) ** 2)))
        cost = float(np.sum(residuals((k0s, cs, beta)) ** 2))
        if best is None or cost < best[0]:
            best = (cost, (float(k0s), float(cs), float(beta)))
    x0 = np.array(best[1])
    lb = np.array([0.0, _C_SCALED_MIN, _BETA_MIN])
    ub = np.array([np.inf, np.inf, 1.0 - _BETA_MIN])
    x0 = np.clip(x0, lb, ub)
    sol = least_squares(residuals, x0, bounds=(lb, ub), method="trf", x_scale="jac",
                        ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=2000)
    k0s, cs, beta = (float(v) for v in sol.x)
    K0 = k0s * k_ref
    C = cs * k_ref / w_ref**beta
    g_fit = K0 + C * omega**beta * np.exp(1j * beta * np.pi / 2.0)
    rms = float(np.sqrt(np.mean(np.abs((g_fit - g_meas) / g_abs) ** 2)))
    spring = FractionalSpring(K0=K0, C=C, beta=beta, band_hz=band, order=order)
    return FractionalFit(K0=K0, C=C, beta=beta, residual_rms=rms, n_points=int(n), spring=spring)
