"""Sensitivity measures: percentage reduction curve, elasticity and variance-based Sobol' indices.

* :func:`percentage_reduction` — ``100·(y(x_low) − y(x))/y(x_low)`` against the smallest ``x``
  (the form of Tang 2020, Fig 15).
* :func:`elasticity` / :func:`model_elasticity` — ``(x/y)·dy/dx``, the relative change of ``y`` per
  relative change of ``x``.
* :func:`sobol_indices` — first-order and total Sobol' indices by the Saltelli (2010) sampling scheme
  with bootstrap confidence half-widths.

How :func:`sobol_indices` uses :func:`scipy.stats.sobol_indices`: this module draws the sample (a
scrambled Sobol' net seeded by ``seed``) and calls ``func`` once on all its rows; scipy estimates the
indices from those outputs (its ``func`` dict form, ``method="saltelli_2010"``). scipy's own sampling is
not used because it calls ``func`` three times and draws a sample of its own, and scipy's
``SobolResult.bootstrap()`` is not used because it takes no seed (it draws from NumPy's global random
state, so ``seed`` could not make the intervals reproducible) and its BCa interval needs a jackknife of
``n`` extra estimates. The bootstrap therefore stays here: seeded row resamples whose indices scipy
estimates, a batch of them in one call (each resample is one "output" to scipy), and a normal
half-width from their standard deviation, as :class:`SobolResult` promises. scipy accepts only a
power-of-two ``n``; for any other ``n`` the same arithmetic is done here (:func:`_indices_any_n`).

References
----------
Saltelli, A., Annoni, P., Azzini, I., Campolongo, F., Ratto, M., Tarantola, S. (2010). Variance based
sensitivity analysis of model output. Design and estimator for the total sensitivity index.
Computer Physics Communications 181, 259–270.
Jansen, M. J. W. (1999). Analysis of variance designs for model output. Computer Physics
Communications 117, 35–43.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import stats
from scipy.stats import norm

from surrogates._checks import _as_1d
from surrogates.doe import check_count, check_seed, parse_bounds, scale_unit, sobol_unit
from surrogates.errors import SurrogateError

__all__ = ["SobolResult", "elasticity", "model_elasticity", "percentage_reduction", "sobol_indices"]


def percentage_reduction(x, y):
    """Percentage reduction of ``y`` relative to its value at the smallest ``x``.

    ``r(x) = 100·(y(x_low) − y(x))/y(x_low)`` with ``x_low = min x`` (Tang 2020, Fig 15). The points
    are sorted by ``x`` (stable, so tied ``x`` keep their input order and the first point at the
    smallest ``x`` is the reference); the curve starts at 0.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Finite abscissae and values, ``n >= 1``; ``y(x_low) != 0``.

    Returns
    -------
    x_sorted : ndarray, shape (n,)
    reduction : ndarray, shape (n,)
        In percent; positive where ``y`` fell below ``y(x_low)`` (for ``y(x_low) > 0``).

    Raises
    ------
    SurrogateError
        Non-1-D, non-finite or empty input, mismatched lengths, ``y(x_low) == 0``.
    """
    x, y = _as_1d("x", x), _as_1d("y", y)
    if x.size != y.size:
        raise SurrogateError(f"x and y have lengths {x.size} and {y.size}: must match")
    if x.size == 0:
        raise SurrogateError("x is empty: needs at least one point")
    order = np.argsort(x, kind="stable")
    xs, ys = x[order], y[order]
    if ys[0] == 0.0:
        raise SurrogateError(f"y(x_low) = 0 at x_low = {xs[0]!r}: the percentage reduction is undefined")
    return xs, 100.0 * (ys[0] - ys) / ys[0]


def elasticity(x, y, dydx):
    """Point elasticity ``(x/y)·dy/dx``.

    Parameters
    ----------
    x, y, dydx : array_like
        Broadcastable, finite; ``y != 0``.

    Returns
    -------
    ndarray or float
        Elasticity, a float for scalar input.

    Raises
    ------
    SurrogateError
        Non-finite input, shapes that do not broadcast, ``y == 0``.
    """
    try:
        xa, ya, ga = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, dydx)))
    except (TypeError, ValueError) as exc:
        raise SurrogateError(f"x, y and dydx must be broadcastable arrays of numbers ({exc})") from None
    for name, a in (("x", xa), ("y", ya), ("dydx", ga)):
        if not np.all(np.isfinite(a)):
            raise SurrogateError(f"{name} = {a!r} is invalid: must be finite")
    if np.any(ya == 0.0):
        raise SurrogateError(f"y = {ya!r} is invalid: the elasticity needs y != 0")
    e = xa / ya * ga
    return float(e) if e.ndim == 0 else e


def model_elasticity(model, x):
    """Elasticity ``(x/y)·dy/dx`` of a fitted one-variable model.

    Duck-typed: ``model`` needs ``predict(x)`` and ``derivative(x)`` methods returning ``y`` and
    ``dy/dx`` at ``x`` (e.g. the regression forms of :mod:`surrogates.regression`).

    Parameters
    ----------
    model : object
        With callable ``predict`` and ``derivative``.
    x : array_like
        Evaluation points.

    Returns
    -------
    ndarray or float
        As :func:`elasticity`.

    Raises
    ------
    SurrogateError
        ``model`` lacks one of the methods, or as :func:`elasticity`.
    """
    for method in ("predict", "derivative"):
        if not callable(getattr(model, method, None)):
            raise SurrogateError(f"model = {model!r} is invalid: needs a callable {method}() method")
    return elasticity(x, model.predict(x), model.derivative(x))


@dataclasses.dataclass(frozen=True)
class SobolResult:
    """First-order and total Sobol' indices with bootstrap confidence half-widths.

    Attributes
    ----------
    names : tuple of str
        Variable names (dict keys, or ``x1 … xd``).
    S1, ST : ndarray, shape (d,)
        First-order and total indices (estimates, not clipped to [0, 1]).
    S1_conf, ST_conf : ndarray, shape (d,)
        Half-widths of the ``conf`` bootstrap intervals: ``S ± S_conf``.
    n_evaluations : int
        Calls-worth of points passed to ``func``: ``n·(d + 2)``.
    conf : float
        Confidence level of the half-widths.
    """

    names: tuple[str, ...]
    S1: np.ndarray
    ST: np.ndarray
    S1_conf: np.ndarray
    ST_conf: np.ndarray
    n_evaluations: int
    conf: float

    def as_dict(self) -> dict[str, dict[str, float]]:
        """``{name: {"S1", "ST", "S1_conf", "ST_conf"}}`` as plain floats."""
        return {
            name: {k: float(getattr(self, k)[i]) for k in ("S1", "ST", "S1_conf", "ST_conf")}
            for i, name in enumerate(self.names)
        }


def _indices(fa: np.ndarray, fb: np.ndarray, fab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First-order and total indices of each of ``s`` output rows, by :func:`scipy.stats.sobol_indices`.

    ``fa``, ``fb`` have shape (s, n), ``fab`` shape (s, n, d) (``fab[..., i] = f(A_B^(i))``); the rows
    are independent outputs to scipy, so one call estimates the sample (s = 1) or a batch of bootstrap
    resamples. Returns S1 and ST of shape (s, d).

    scipy requires a power-of-two ``n``. Any other ``n`` (accepted here, though it unbalances the net)
    takes :func:`_indices_any_n`, which repeats scipy's arithmetic.
    """
    s, n = fa.shape
    d = fab.shape[-1]
    if n & (n - 1):
        return _indices_any_n(fa, fb, fab)
    if s == 1 and d == 1:  # scipy squeezes a single index to a scalar and fails; estimate a copy alongside
        s1, st = _indices(*(np.repeat(v, 2, axis=0) for v in (fa, fb, fab)))
        return s1[:1], st[:1]
    res = stats.sobol_indices(func={"f_A": fa, "f_B": fb, "f_AB": np.moveaxis(fab, -1, 0)}, n=n,
                              method="saltelli_2010")
    return np.reshape(res.first_order, (s, d)), np.reshape(res.total_order, (s, d))


def _indices_any_n(fa: np.ndarray, fb: np.ndarray, fab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_indices` for an ``n`` that is not a power of two, which ``scipy.stats.sobol_indices`` refuses.

    The same steps as scipy's ``method="saltelli_2010"``: centre by the mean of the pooled A and B
    outputs, S1 by Saltelli 2010 Table 2 (b), ST by Table 2 (f) (Jansen 1999), both over the variance
    of the pooled outputs; a zero variance gives indices of 0.
    """
    mean = np.mean(np.concatenate([fa, fb], axis=-1), axis=-1, keepdims=True)
    fa, fb, fab = fa - mean, fb - mean, fab - mean[..., None]
    var = np.var(np.concatenate([fa, fb], axis=-1), axis=-1)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = np.mean(fb[..., None] * (fab - fa[..., None]), axis=-2) / var
        st = 0.5 * np.mean((fa[..., None] - fab) ** 2, axis=-2) / var
    s1[~np.isfinite(s1)] = 0.0
    st[~np.isfinite(st)] = 0.0
    return s1, st


def _evaluate(func, x: np.ndarray, what: str) -> np.ndarray:
    out = np.asarray(func(x), dtype=float)
    m = x.shape[0]
    if out.shape not in ((m,), (m, 1)):
        raise SurrogateError(
            f"func({what}) returned shape {out.shape}: must return ({m},) for a ({m}, {x.shape[1]}) input"
        )
    out = out.reshape(m)
    if not np.all(np.isfinite(out)):
        raise SurrogateError(f"func({what}) returned non-finite values")
    return out


def sobol_indices(func, bounds, n, seed, n_bootstrap=200, conf=0.95) -> SobolResult:
    """First-order and total Sobol' indices of ``func`` over a box (uniform inputs).

    Sampling (Saltelli 2010): a scrambled Sobol' sample of ``n`` points in dimension ``2d`` gives
    the base matrices ``A`` (first ``d`` columns) and ``B`` (last ``d``); ``A_B^(i)`` is ``A`` with
    column ``i`` from ``B``. ``func`` is called once on the stacked ``n·(d + 2)`` rows.

    Estimators (:func:`scipy.stats.sobol_indices`, ``method="saltelli_2010"``), with the outputs
    centred by the mean of the pooled ``f(A)``, ``f(B)`` and ``V`` their variance:

    * ``S1_i = mean(f(B)·(f(A_B^(i)) − f(A)))/V`` — Saltelli 2010, Table 2 (b);
    * ``ST_i = mean((f(A) − f(A_B^(i)))²)/(2V)`` — Jansen 1999 (Saltelli 2010, Table 2 (f)).

    Confidence: the ``n`` rows (of ``A``, ``B`` and every ``A_B^(i)`` together) are resampled with
    replacement ``n_bootstrap`` times and the indices re-estimated on each resample; the half-width
    is ``z_{(1+conf)/2}`` times the bootstrap standard deviation (normal interval).

    Parameters
    ----------
    func : callable
        Maps an (m, d) array of points to m finite values (shape (m,) or (m, 1)).
    bounds : sequence of (low, high) or dict name -> (low, high)
        The input box (uniform distribution on it); dict keys name the variables.
    n : int
        Base sample size, >= 2; powers of two keep the Sobol' net balanced (and are what
        :func:`scipy.stats.sobol_indices` accepts; other ``n`` use the same estimator re-typed).
    seed : int
        Seeds the scrambling and (through an independent spawned stream) the bootstrap.
    n_bootstrap : int, optional
        Bootstrap resamples, >= 2 (default 200).
    conf : float, optional
        Confidence level in (0, 1) (default 0.95).

    Returns
    -------
    SobolResult

    Raises
    ------
    SurrogateError
        Bad bounds, ``n``, seed, ``n_bootstrap`` or ``conf``; ``func`` returning a wrong shape or
        non-finite values; a constant output (zero variance).
    """
    low, high, mask, names = parse_bounds(bounds)
    n = check_count(n, "n", 2)
    seed = check_seed(seed)
    n_bootstrap = check_count(n_bootstrap, "n_bootstrap", 2)
    if isinstance(conf, bool) or not isinstance(conf, (int, float, np.floating)) or not 0.0 < conf < 1.0:
        raise SurrogateError(f"conf = {conf!r} is invalid: must be a number in (0, 1)")
    d = low.size
    names = tuple(names) if names is not None else tuple(f"x{i + 1}" for i in range(d))
    scramble_seed, boot_seed = np.random.SeedSequence(seed).spawn(2)

    base = sobol_unit(2 * d, n, int(scramble_seed.generate_state(1)[0]))
    a, b = base[:, :d], base[:, d:]
    ab = np.repeat(a[None, :, :], d, axis=0)  # (d, n, d)
    for i in range(d):
        ab[i, :, i] = b[:, i]
    points = np.concatenate([a, b, ab.reshape(d * n, d)], axis=0)
    y = _evaluate(func, scale_unit(points, low, high, mask), f"{points.shape[0]} points")
    fa, fb = y[:n], y[n : 2 * n]
    fab = y[2 * n :].reshape(d, n).T  # (n, d)
    if np.var(np.concatenate([fa, fb])) == 0.0:
        raise SurrogateError("func is constant on the sample: the Sobol' indices are undefined")

    (s1,), (st,) = _indices(fa[None], fb[None], fab[None])
    rng = np.random.default_rng(boot_seed)
    chunk = max(1, int(4_000_000 // (n * (d + 2))))
    s1_boot, st_boot = [], []
    for start in range(0, n_bootstrap, chunk):
        idx = rng.integers(0, n, size=(min(chunk, n_bootstrap - start), n))
        s1_b, st_b = _indices(fa[idx], fb[idx], fab[idx])
        s1_boot.append(s1_b)
        st_boot.append(st_b)
    z = norm.ppf(0.5 + conf / 2.0)
    s1_conf = z * np.std(np.concatenate(s1_boot), axis=0, ddof=1)
    st_conf = z * np.std(np.concatenate(st_boot), axis=0, ddof=1)

    def frozen(v: np.ndarray) -> np.ndarray:
        v = np.array(v, dtype=float)
        v.setflags(write=False)
        return v

    return SobolResult(names, frozen(s1), frozen(st), frozen(s1_conf), frozen(st_conf), n * (d + 2),
                       float(conf))
