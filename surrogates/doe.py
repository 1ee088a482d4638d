"""Design of experiments: Latin-hypercube and scrambled Sobol' samples of a box.

Both samplers draw through :mod:`scipy.stats.qmc` on the unit cube and map each column to its
``(low, high)`` interval, linearly or — per variable, on request — logarithmically
(``x = low·(high/low)**u``, which makes the strata equal in ``log x``).

``bounds`` is either a sequence of ``(low, high)`` pairs, and the sampler returns the ``(n, d)``
array, or a dict ``name → (low, high)``, and the sampler returns ``(samples, names)`` with the
column names in the dict's order. Every draw takes an integer ``seed``.
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.stats import qmc

from surrogates.errors import SurrogateError

__all__ = ["latin_hypercube", "sobol_sample"]


def check_seed(seed: object, name: str = "seed") -> int:
    """``seed`` as an int if it is a non-negative integer (not a bool)."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SurrogateError(f"{name} = {seed!r} is invalid: must be a non-negative integer")
    return int(seed)


def check_count(n: object, name: str = "n", minimum: int = 1) -> int:
    """``n`` as an int if it is an integer ``>= minimum`` (not a bool)."""
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < minimum:
        raise SurrogateError(f"{name} = {n!r} is invalid: must be an integer >= {minimum}")
    return int(n)


def parse_bounds(bounds: object, log: object = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str] | None]:
    """Validate ``bounds`` and ``log``.

    Parameters
    ----------
    bounds : sequence of (low, high) or dict name -> (low, high)
        The box; every ``low < high``, both finite.
    log : None, bool or sequence of bool, optional
        Log-scale every variable (bool) or the flagged ones (one bool per variable); log needs ``low > 0``.

    Returns
    -------
    low, high : ndarray, shape (d,)
    log_mask : ndarray of bool, shape (d,)
    names : list of str or None
        The dict's keys, or None for a sequence.
    """
    names: list[str] | None = None
    if isinstance(bounds, Mapping):
        names = [str(k) for k in bounds.keys()]
        pairs = list(bounds.values())
    elif isinstance(bounds, (Sequence, np.ndarray)) and not isinstance(bounds, (str, bytes)):
        pairs = list(bounds)
    else:
        raise SurrogateError(f"bounds = {bounds!r} is invalid: must be a sequence of (low, high) pairs or a dict")
    if len(pairs) == 0:
        raise SurrogateError("bounds = [] is invalid: must hold at least one (low, high) pair")
    low = np.empty(len(pairs))
    high = np.empty(len(pairs))
    for i, pair in enumerate(pairs):
        label = f"bounds[{names[i]!r}]" if names else f"bounds[{i}]"
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise SurrogateError(f"{label} = {pair!r} is invalid: must be a (low, high) pair of numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise SurrogateError(f"{label} = {pair!r} is invalid: low and high must be finite")
        if not lo < hi:
            raise SurrogateError(f"{label} = {pair!r} is invalid: must have low < high")
        low[i], high[i] = lo, hi
    d = low.size
    if log is None or isinstance(log, (bool, np.bool_)):
        mask = np.full(d, bool(log))
    else:
        try:
            flags = list(log)
        except TypeError:
            raise SurrogateError(f"log = {log!r} is invalid: must be None, a bool or a sequence of {d} bools") from None
        if len(flags) != d or not all(isinstance(f, (bool, np.bool_)) for f in flags):
            raise SurrogateError(f"log = {log!r} is invalid: must be None, a bool or a sequence of {d} bools")
        mask = np.array(flags, dtype=bool)
    bad = np.flatnonzero(mask & (low <= 0.0))
    if bad.size:
        i = int(bad[0])
        label = f"bounds[{names[i]!r}]" if names else f"bounds[{i}]"
        raise SurrogateError(f"{label} = ({low[i]!r}, {high[i]!r}) is invalid with log=True: needs low > 0")
    return low, high, mask, names


def scale_unit(u: np.ndarray, low: np.ndarray, high: np.ndarray, log_mask: np.ndarray) -> np.ndarray:
    """Map unit-cube points ``u`` (n, d) to the box, log-scaled where ``log_mask``."""
    x = low + u * (high - low)
    if log_mask.any():
        ll, lh = np.log(low[log_mask]), np.log(high[log_mask])
        x[:, log_mask] = np.exp(ll + u[:, log_mask] * (lh - ll))
        # exp(log(.)) may land an ulp outside the box
        x[:, log_mask] = np.clip(x[:, log_mask], low[log_mask], high[log_mask])
    return x


def _engine(cls: type, d: int, seed: int) -> qmc.QMCEngine:
    """A qmc engine seeded with a fresh Generator (``rng=`` on scipy >= 1.15, ``seed=`` before)."""
    gen = np.random.default_rng(seed)
    key = "rng" if "rng" in inspect.signature(cls).parameters else "seed"
    return cls(d, scramble=True, **{key: gen})


def sobol_unit(d: int, n: int, seed: int) -> np.ndarray:
    """``n`` scrambled Sobol' points in ``[0, 1)^d``, without scipy's power-of-two warning.

    A power of two is drawn with ``random_base2``; any other ``n`` takes the first ``n`` points of the
    same scrambled sequence (``random(n)``) with scipy's balance warning silenced.
    """
    engine = _engine(qmc.Sobol, d, seed)
    if n & (n - 1) == 0:
        return engine.random_base2(n.bit_length() - 1)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The balance properties of Sobol", category=UserWarning)
        return engine.random(n)


def _finish(x: np.ndarray, names: list[str] | None):
    return x if names is None else (x, names)


def latin_hypercube(bounds, n, seed, log=None):
    """Latin-hypercube sample of a box.

    Each variable's range is cut into ``n`` strata of equal width (equal in ``log x`` when the
    variable is log-scaled) and every stratum holds exactly one point, placed uniformly at random in
    it (:class:`scipy.stats.qmc.LatinHypercube`, ``scramble=True``, no optimisation).

    Parameters
    ----------
    bounds : sequence of (low, high) or dict name -> (low, high)
        The box, ``low < high``, finite.
    n : int
        Number of points, >= 1.
    seed : int
        Non-negative seed of the draw.
    log : None, bool or sequence of bool, optional
        Log-scale all (True) or the flagged variables; requires ``low > 0`` there.

    Returns
    -------
    ndarray, shape (n, d)
        For a sequence ``bounds``.
    (ndarray, list of str)
        For a dict ``bounds``: the samples and the column names (dict order).

    Raises
    ------
    SurrogateError
        Bad bounds (low >= high, non-finite), ``n < 1``, a bad seed, log with ``low <= 0``.
    """
    low, high, mask, names = parse_bounds(bounds, log)
    n = check_count(n)
    seed = check_seed(seed)
    u = _engine(qmc.LatinHypercube, low.size, seed).random(n)
    return _finish(scale_unit(u, low, high, mask), names)


def sobol_sample(bounds, n, seed, log=None):
    """Scrambled Sobol' sample of a box.

    ``n`` need not be a power of two: a power of two is drawn with ``random_base2`` (the net's
    balance properties hold exactly); any other ``n`` gives the first ``n`` points of the same
    scrambled sequence, without scipy's balance warning — prefer powers of two for integration.

    Parameters
    ----------
    bounds : sequence of (low, high) or dict name -> (low, high)
        The box, ``low < high``, finite.
    n : int
        Number of points, >= 1.
    seed : int
        Non-negative seed of the scrambling.
    log : None, bool or sequence of bool, optional
        Log-scale all (True) or the flagged variables; requires ``low > 0`` there.

    Returns
    -------
    ndarray, shape (n, d)
        For a sequence ``bounds``.
    (ndarray, list of str)
        For a dict ``bounds``: the samples and the column names (dict order).

    Raises
    ------
    SurrogateError
        Bad bounds (low >= high, non-finite), ``n < 1``, a bad seed, log with ``low <= 0``.
    """
    low, high, mask, names = parse_bounds(bounds, log)
    n = check_count(n)
    seed = check_seed(seed)
    return _finish(scale_unit(sobol_unit(low.size, n, seed), low, high, mask), names)
