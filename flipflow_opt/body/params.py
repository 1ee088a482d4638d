"""Parameters of the screen body and its exciter (Tang 2020, sect. II.A, Table 2, eqs 1, 21).

Symbols follow the paper: ``m1`` fixed frame, ``m2`` floating frame, ``k1*`` isolation springs (fixed
frame to ground), ``k2*`` shear springs (fixed to floating frame), ``x`` the main vibration direction.
Damping is given by the paper's groups per direction:

- ``P1 = sqrt(k1/m1)`` [rad/s], critical damping ``r_c = 2·m2·P1`` [N·s/m];
- damping ratio ``xi = r2/r_c`` and relative damping ``z = r1/r2``,

so ``r2 = xi·2·m2·P1`` and ``r1 = z·r2``. With a fractional x shear spring its damping follows from the
spring (``Im G(iω)/ω`` at the spring's reference frequency), so ``xi_x`` is not an input then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flipflow_opt._validation import (
    ParameterError,
    check_int_range,
    check_positive,
    check_range,
)
from flipflow_opt.body.springs import KelvinVoigtSpring

#: Table 2 of Tang 2020 (totals over all springs of a kind).
PAPER_TABLE2 = {
    "m1": 69.257,  # [kg] fixed screen frame
    "m2": 9.686,  # [kg] floating screen frame
    "k1": 140_000.0,  # [N/m] total static stiffness of the isolation springs
    "k2": 60_000.0,  # [N/m] total static stiffness of the shear springs
    "xi": 0.03,  # damping ratio
    "z": 12.0,  # relative damping
}

XI_RANGE = (0.0, 10.0)
Z_RANGE = (0.0, 1000.0)


@dataclass(frozen=True)
class FractionalShearParams:
    """Shape of a fractional x shear spring ``G(s) = K0 + C·s^β`` (Tang 2020, eq 3).

    The static stiffness comes from the body's ``k2x``, so ``K0 = k2x − C·ωb^β`` follows from ``k2x``,
    ``C``, ``beta`` and the band (see :meth:`FractionalSpring.from_static_stiffness`).

    Parameters
    ----------
    C : float
        Fractional damping coefficient [N·m⁻¹·s^β].
    beta : float
        Fractional order, 0 < β < 1.
    band_hz : (float, float)
        Oustaloup approximation band ``[fb, fh]`` [Hz].
    order : int
        Oustaloup order N (2N+1 zero/pole pairs, i.e. 2N+1 Maxwell cells).
    reference_hz : float
        Frequency [Hz] at which the equivalent viscous damping ``Im G(iω)/ω`` is reported as ``r2x``
        and at which ``r1x = z_x·r2x`` is fixed (default 13 Hz, the paper's working frequency).
    """

    C: float
    beta: float
    band_hz: tuple = (0.01, 1000.0)
    order: int = 5
    reference_hz: float = 13.0

    def __post_init__(self):
        check_positive("C", self.C)
        check_range("beta", self.beta, 0.0, 1.0, low_open=True, high_open=True)
        allowed = "two finite frequencies 0 < low < high [Hz]"
        try:
            band = tuple(self.band_hz)
        except TypeError:
            raise ParameterError("band_hz", self.band_hz, allowed) from None
        if len(band) != 2:
            raise ParameterError("band_hz", self.band_hz, allowed)
        try:
            band = tuple(check_positive("band_hz", v) for v in band)
        except ParameterError:
            raise ParameterError("band_hz", self.band_hz, allowed) from None
        if not band[0] < band[1]:
            raise ParameterError("band_hz", self.band_hz, allowed)
        object.__setattr__(self, "band_hz", band)
        check_int_range("order", self.order, 1, 20)
        check_positive("reference_hz", self.reference_hz)


@dataclass(frozen=True)
class ScreenBody:
    """Two-frame screen body on rubber springs (Tang 2020, Fig 2, eq 21).

    Parameters
    ----------
    m1, m2 : float
        Masses of the fixed and the floating screen frame [kg].
    k1x, k1y : float
        Total stiffness of the isolation springs in x and y [N/m].
    k2x, k2y : float
        Total (static) stiffness of the shear springs in x and y [N/m].
    xi_x, xi_y : float or None
        Damping ratios ``r2/(2·m2·P1)`` [-] in x and y. ``xi_x`` must be None with a fractional x
        shear spring (its damping then follows from the spring).
    z_x, z_y : float
        Relative damping ``r1/r2`` [-] in x and y.
    shear_x : FractionalShearParams or None
        None: Kelvin–Voigt x shear spring ``(k2x, r2x)``; otherwise a fractional spring with static
        stiffness ``k2x``.
    """

    m1: float
    m2: float
    k1x: float
    k1y: float
    k2x: float
    k2y: float
    xi_x: float | None
    z_x: float
    xi_y: float
    z_y: float
    shear_x: FractionalShearParams | None = None
    _fractional: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("m1", "m2", "k1x", "k2x", "k1y", "k2y"):
            check_positive(name, getattr(self, name))
        check_range("z_x", self.z_x, *Z_RANGE)
        if self.shear_x is None:
            if self.xi_x is None:
                raise ParameterError("xi_x", None, f"a number in {list(XI_RANGE)} with a Kelvin–Voigt x shear spring")
            check_range("xi_x", self.xi_x, *XI_RANGE)
        else:
            if not isinstance(self.shear_x, FractionalShearParams):
                raise ParameterError("shear_x", self.shear_x, "None or a FractionalShearParams")
            if self.xi_x is not None:
                raise ParameterError(
                    "xi_x", self.xi_x,
                    "None with a fractional x shear spring (its damping follows from shear_x.C and shear_x.beta)",
                )
            from flipflow_opt.body.fractional import FractionalSpring

            s = self.shear_x
            try:
                spring = FractionalSpring.from_static_stiffness(self.k2x, s.C, s.beta, s.band_hz, s.order)
            except ParameterError as err:
                raise err.prefixed("shear_x") from None
            object.__setattr__(self, "_fractional", spring)
        # y after x: from_paper copies x values into y, so a bad x value is reported under its own name
        check_range("xi_y", self.xi_y, *XI_RANGE)
        check_range("z_y", self.z_y, *Z_RANGE)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_paper(cls, **overrides) -> ScreenBody:
        """Table 2 of Tang 2020 (m1 = 69.257 kg, m2 = 9.686 kg, k1 = 140 000 N/m, k2 = 60 000 N/m,
        ξ = 0.03, z = 12), with the paper's x values used in y: ``k1y = k1x``, ``k2y = 2·k2x`` (sect.
        IV.A), ``xi_y = xi_x``, ``z_y = z_x`` unless given. Any field may be overridden by keyword; the
        ties follow the overridden x values. With ``shear_x`` given, ``xi_x`` defaults to None and
        ``xi_y`` to Table 2's 0.03.
        """
        allowed = {f for f in cls.__dataclass_fields__ if not f.startswith("_")}
        unknown = set(overrides) - allowed
        if unknown:
            raise ParameterError(sorted(unknown)[0], overrides[sorted(unknown)[0]],
                                 f"one of the ScreenBody fields {sorted(allowed)}")
        t = PAPER_TABLE2
        kw = dict(overrides)
        kw.setdefault("m1", t["m1"])
        kw.setdefault("m2", t["m2"])
        kw.setdefault("k1x", t["k1"])
        kw.setdefault("k2x", t["k2"])
        kw.setdefault("k1y", kw["k1x"])
        # the tie is computed only from a number; a bad k2x is then reported by the constructor
        kw.setdefault("k2y", 2.0 * kw["k2x"] if isinstance(kw["k2x"], (int, float)) and not isinstance(kw["k2x"], bool)
                      else kw["k2x"])
        kw.setdefault("shear_x", None)
        kw.setdefault("xi_x", t["xi"] if kw["shear_x"] is None else None)
        kw.setdefault("z_x", t["z"])
        kw.setdefault("xi_y", kw["xi_x"] if kw["xi_x"] is not None else t["xi"])
        kw.setdefault("z_y", kw["z_x"])
        return cls(**kw)

    # ------------------------------------------------------------------ derived groups
    @property
    def mu(self) -> float:
        """Mass ratio ``m2/m1`` [-]."""
        return self.m2 / self.m1

    def p1_rad_s(self, direction: str) -> float:
        """``P1 = sqrt(k1/m1)`` [rad/s] of a direction ('x' or 'y')."""
        return math.sqrt(self._k1(direction) / self.m1)

    def p2_rad_s(self, direction: str) -> float:
        """``P2 = sqrt(k2/m2)`` [rad/s] of a direction (static k2)."""
        return math.sqrt(self._k2(direction) / self.m2)

    def critical_damping(self, direction: str) -> float:
        """``r_c = 2·m2·P1`` [N·s/m] of a direction."""
        return 2.0 * self.m2 * self.p1_rad_s(direction)

    def _k1(self, d):
        return {"x": self.k1x, "y": self.k1y}[_check_direction(d)]

    def _k2(self, d):
        return {"x": self.k2x, "y": self.k2y}[_check_direction(d)]

    @property
    def r2x(self) -> float:
        """x shear spring damping [N·s/m]: ``xi_x·r_c``, or ``Im G(iω)/ω`` at ``shear_x.reference_hz``
        for a fractional spring."""
        if self.shear_x is None:
            return self.xi_x * self.critical_damping("x")
        return float(self._fractional.equivalent_damping(self.shear_x.reference_hz))

    @property
    def r1x(self) -> float:
        """x isolation spring damping ``z_x·r2x`` [N·s/m]."""
        return self.z_x * self.r2x

    @property
    def r2y(self) -> float:
        """y shear spring damping ``xi_y·r_c`` [N·s/m]."""
        return self.xi_y * self.critical_damping("y")

    @property
    def r1y(self) -> float:
        """y isolation spring damping ``z_y·r2y`` [N·s/m]."""
        return self.z_y * self.r2y

    @property
    def xi_x_effective(self) -> float:
        """x damping ratio actually in force: ``xi_x``, or ``r2x/r_c`` for a fractional spring [-]."""
        return self.r2x / self.critical_damping("x")

    def dampers(self) -> dict:
        """Physical dampers ``r1x, r2x, r1y, r2y`` [N·s/m] (what a designer orders from a supplier)."""
        return {"r1x": self.r1x, "r2x": self.r2x, "r1y": self.r1y, "r2y": self.r2y}

    # ------------------------------------------------------------------ spring models
    def isolation_spring(self, direction: str) -> KelvinVoigtSpring:
        """Isolation spring of a direction (Kelvin–Voigt)."""
        d = _check_direction(direction)
        return KelvinVoigtSpring(self._k1(d), self.r1x if d == "x" else self.r1y)

    def shear_spring(self, direction: str):
        """Shear spring of a direction: Kelvin–Voigt, or the fractional spring in x."""
        d = _check_direction(direction)
        if d == "x" and self.shear_x is not None:
            return self._fractional
        return KelvinVoigtSpring(self._k2(d), self.r2x if d == "x" else self.r2y)

    @property
    def shear_x_loss_factor(self) -> float:
        """Loss factor of the x shear spring at its reference frequency (13 Hz for Kelvin–Voigt) [-]."""
        f = self.shear_x.reference_hz if self.shear_x is not None else 13.0
        return float(self.shear_spring("x").loss_factor(f))

    def undamped_modes_hz(self, direction: str = "x") -> tuple[float, float]:
        """Undamped natural frequencies [Hz] of a direction with static stiffnesses (closed form)."""
        from flipflow_opt.body.modes import undamped_modes_hz

        d = _check_direction(direction)
        return undamped_modes_hz(self.m1, self.m2, self._k1(d), self._k2(d))


def _check_direction(direction: str) -> str:
    if direction not in ("x", "y"):
        raise ParameterError("direction", direction, "'x' or 'y'")
    return direction


@dataclass(frozen=True)
class Exciter:
    """Rotating eccentric exciter on the fixed frame (Tang 2020, eq 1), or a constant force amplitude.

    Exactly one of ``m0e`` and ``force_n`` is given.

    - eccentric: ``F = m0e·ω²`` with eccentric moment ``m0e`` [kg·m]; in a sweep the force is
      ``Fx = m0e(ω² cos θ + ω̇ sin θ)``, ``Fy = m0e(ω² sin θ − ω̇ cos θ)`` (the tangential ``m0e·ω̇`` term);
    - constant: ``Fx = F cos θ``, ``Fy = F sin θ`` with ``F = force_n`` [N] (the paper's printed form).
    """

    m0e: float | None = None
    force_n: float | None = None

    def __post_init__(self):
        if (self.m0e is None) == (self.force_n is None):
            raise ParameterError("m0e", self.m0e, "given exactly when force_n is not (one of m0e [kg·m], force_n [N])")
        if self.m0e is not None:
            check_positive("m0e", self.m0e)
        else:
            check_positive("force_n", self.force_n)

    @classmethod
    def eccentric(cls, m0e: float) -> Exciter:
        """Eccentric exciter with moment ``m0e`` [kg·m]."""
        return cls(m0e=m0e)

    @classmethod
    def constant_force(cls, force_n: float) -> Exciter:
        """Exciter with a frequency-independent force amplitude ``force_n`` [N]."""
        return cls(force_n=force_n)

    @property
    def is_eccentric(self) -> bool:
        """True for a rotating eccentric (``F = m0e·ω²``)."""
        return self.m0e is not None

    def force_amplitude(self, freq_hz):
        """Force amplitude [N] at steady rotation ``freq_hz`` [Hz], shaped like ``freq_hz``."""
        f = np.asarray(freq_hz, dtype=float)
        if self.is_eccentric:
            return self.m0e * (2.0 * np.pi * f) ** 2
        return np.full(f.shape, float(self.force_n))
