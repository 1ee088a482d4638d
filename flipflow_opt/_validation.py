"""Validation helpers for parameter dataclasses.

Every check raises :class:`ParameterError`, a :class:`ValueError` that names the field, the value and
the allowed range, so that a config layer can prefix the key path (``machine.body.m1``).
"""

from __future__ import annotations

import math


class ParameterError(ValueError):
    """A parameter outside its allowed range.

    Attributes
    ----------
    field : str
        Name of the offending field (dotted for nested objects, e.g. ``"shear_x.beta"``).
    value : object
        The rejected value.
    allowed : str
        Human-readable description of the allowed range.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is invalid: must be {allowed}")

    def prefixed(self, prefix: str) -> ParameterError:
        """Return the same error with ``prefix.`` in front of the field name."""
        return ParameterError(f"{prefix}.{self.field}" if prefix else self.field, self.value, self.allowed)


def _finite_number(field: str, value: object) -> float:
    """``value`` as a float if it is a finite real number (int, float or numpy scalar; not bool/str)."""
    import numpy as np

    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(field, value, "a finite real number")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(field, value, "a finite real number")
    return v


def check_positive(field: str, value: object) -> float:
    """Require a finite number > 0."""
    v = _finite_number(field, value)
    if v <= 0.0:
        raise ParameterError(field, value, "> 0")
    return v


def check_nonnegative(field: str, value: object) -> float:
    """Require a finite number >= 0."""
    v = _finite_number(field, value)
    if v < 0.0:
        raise ParameterError(field, value, ">= 0")
    return v


def check_range(field: str, value: object, low: float, high: float, *, low_open: bool = False,
                high_open: bool = False) -> float:
    """Require ``low <= value <= high`` (bounds optionally open)."""
    v = _finite_number(field, value)
    bad_low = v <= low if low_open else v < low
    bad_high = v >= high if high_open else v > high
    if bad_low or bad_high:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ParameterError(field, value, f"in {lb}{low}, {high}{hb}")
    return v


def check_int_range(field: str, value: object, low: int, high: int) -> int:
    """Require an integer ``low <= value <= high``."""
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            import numpy as np

            if isinstance(value, np.integer):
                value = int(value)
            else:
                raise TypeError
        except TypeError:
            raise ParameterError(field, value, f"an integer in [{low}, {high}]") from None
    if not low <= value <= high:
        raise ParameterError(field, value, f"an integer in [{low}, {high}]")
    return int(value)
