"""Input checks shared by the surrogate modules (errors name the argument and the value)."""

from __future__ import annotations

import numpy as np

from surrogates.errors import SurrogateError


def _short(value: object, limit: int = 80) -> str:
    text = repr(value.tolist() if isinstance(value, np.ndarray) else value)
    return text if len(text) <= limit else text[: limit - 5] + " ...]"


def _as_1d(name: str, values: object) -> np.ndarray:
    """``values`` as a finite 1-D float array, else :class:`SurrogateError` naming ``name``."""
    if isinstance(values, (str, bytes)):
        raise SurrogateError(f"{name} = {values!r} is invalid: must be a 1-D array of real numbers")
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise SurrogateError(f"{name} = {_short(values)} is invalid: must be a 1-D array of real numbers") from None
    if a.ndim != 1:
        raise SurrogateError(f"{name} = {_short(values)} is invalid: must be 1-D (got shape {a.shape})")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise SurrogateError(
            f"{name}[{bad[0]}] = {a[bad[0]]!r} is invalid: all values must be finite ({bad.size} NaN/inf in {name})"
        )
    return a
