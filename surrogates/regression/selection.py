"""Model choice among the regression forms: AICc ranking with a cross-validation RMSE.

:func:`select_model` fits candidates with at least ``p + 3`` points (the smallest n for which the AICc
correction ``2k(k+1)/(n − k − 1)``, ``k = p + 1``, is finite), ranks them by AICc and adds a
cross-validation RMSE (leave-one-out when ``n ≥`` :data:`CV_MIN_N`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from surrogates._checks import _as_1d, _short
from surrogates.errors import SurrogateDomainWarning, SurrogateError
from surrogates.regression.base import RegressionModel
from surrogates.regression.forms import MODELS, _model_class

__all__ = ["CV_MIN_N", "CandidateResult", "ModelSelection", "aicc", "select_model"]

CV_MIN_N = 10
""":func:`select_model` adds a leave-one-out RMSE by default from this many points on."""


def aicc(rss: float, n: int, p: int) -> float:
    """Corrected Akaike criterion of a least-squares fit with p coefficients.

    ``AICc = n·ln(RSS/n) + 2k + 2k(k+1)/(n − k − 1)`` with ``k = p + 1`` (the coefficients and the noise
    variance); needs ``n > k + 1 = p + 2``. Lower is better; only differences between models fitted to the
    same data matter.
    """
    k = p + 1
    if n - k - 1 <= 0:
        raise SurrogateError(f"n = {n} is invalid for AICc with p = {p}: needs n > p + 2")
    if not rss > 0.0:
        raise SurrogateError(f"rss = {rss!r} is invalid for AICc: must be > 0")
    return n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)


@dataclass(frozen=True)
class CandidateResult:
    """One row of a :class:`ModelSelection`.

    Attributes
    ----------
    name : str
        Model name (key of :data:`MODELS`).
    status : str
        ``"fitted"``, ``"skipped"`` (fewer than :meth:`~RegressionModel.min_points` points) or ``"failed"``.
    model : RegressionModel or None
        The fit on all data (None unless fitted).
    aicc, delta_aicc : float
        AICc and its excess over the winner's (nan unless fitted).
    cv_rmse : float or None
        Cross-validation RMSE [unit of y] (None without cross-validation; nan when a fold failed).
    note : str
        Why a candidate was skipped or failed, or its identifiability flags.
    """

    name: str
    status: str
    model: RegressionModel | None = None
    aicc: float = math.nan
    delta_aicc: float = math.nan
    cv_rmse: float | None = None
    note: str = ""


@dataclass(frozen=True)
class ModelSelection:
    """Result of :func:`select_model`.

    Attributes
    ----------
    candidates : tuple of CandidateResult
        Ranked: fitted identifiable models by AICc, then fitted non-identifiable ones by AICc, then
        failed and skipped ones.
    winner : RegressionModel
        The chosen fit (``candidates[0].model``).
    reason : str
        One line stating why it won.
    cv : str or None
        ``"LOO"``, ``"k-fold"`` (e.g. ``"5-fold"``) or None.
    """

    candidates: tuple[CandidateResult, ...]
    winner: RegressionModel
    reason: str
    cv: str | None = None

    @property
    def winner_name(self) -> str:
        return self.winner.name

    @property
    def table(self) -> list[dict]:
        """Ranking table, one dict per candidate (``pandas.DataFrame(selection.table)`` for a report)."""
        rows = []
        for rank, c in enumerate(self.candidates, start=1):
            m = c.model
            rows.append({
                "rank": rank if c.status == "fitted" else None,
                "model": c.name,
                "status": c.status,
                "p": len(MODELS[c.name].param_names),
                "min_n": MODELS[c.name].min_points(),
                "identifiable": m.identifiable if m is not None else None,
                "r2": m.r2 if m is not None else None,
                "rss": m.rss if m is not None else None,
                "msr": m.msr if m is not None else None,
                "aicc": c.aicc,
                "delta_aicc": c.delta_aicc,
                "cv_rmse": c.cv_rmse,
                "note": c.note,
            })
        return rows


def _folds(n: int, x: np.ndarray, cv: object) -> tuple[list[np.ndarray], str] | tuple[None, None]:
    if cv is None:
        cv = "loo" if n >= CV_MIN_N else False
    if cv is False:
        return None, None
    if cv == "loo":
        return [np.array([i]) for i in range(n)], "LOO"
    if isinstance(cv, (int, np.integer)) and not isinstance(cv, bool) and 2 <= cv <= n:
        order = np.argsort(x, kind="stable")
        return [order[i::cv] for i in range(int(cv))], f"{int(cv)}-fold"  # interleaved in x
    raise SurrogateError(f"cv = {cv!r} is invalid: must be None (auto), False, 'loo' or an integer in [2, n = {n}]")


def _cv_rmse(cls: type[RegressionModel], x: np.ndarray, y: np.ndarray, folds: list[np.ndarray]) -> float:
    pred = np.empty_like(y)
    for test in folds:
        train = np.ones(y.size, dtype=bool)
        train[test] = False
        try:
            m = cls.fit(x[train], y[train])
        except SurrogateError:
            return math.nan
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SurrogateDomainWarning)  # held-out end points extrapolate
            pred[test] = m.predict(x[test])
    return float(np.sqrt(np.mean((pred - y) ** 2)))


def select_model(x, y, candidates=("ExponentialDecay", "ExponentialLinear", "Linear"), cv=None) -> ModelSelection:
    """Fit candidate forms and choose one by AICc.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Data as for :meth:`RegressionModel.fit`.
    candidates : sequence of str or model classes
        Names from :data:`MODELS` (unknown names raise :class:`SurrogateError`). A form is fitted only
        with ``n ≥ p + 3`` points (:meth:`~RegressionModel.min_points`), the fewest with a finite AICc.
    cv : None, False, "loo" or int
        Cross-validation: None = leave-one-out when ``n ≥`` :data:`CV_MIN_N`, else none; ``"loo"``;
        an integer k for k-fold with folds interleaved in sorted x; False for none. The CV RMSE is
        reported (table and reason), it does not decide.

    Returns
    -------
    ModelSelection
        Winner = lowest AICc among the identifiable fits (among all fits if none is identifiable);
        ``AICc`` uses ``RSS`` floored at ``n·(8·eps·max|y|)²`` so that exact fits stay comparable.
    """
    if isinstance(candidates, (str, type)):
        candidates = (candidates,)
    classes = [_model_class(c, "candidates") for c in candidates]
    if not classes:
        raise SurrogateError("candidates = () is invalid: needs at least one model name")
    x = _as_1d("x", x)
    y = _as_1d("y", y)
    if x.size != y.size:
        raise SurrogateError(f"len(x) = {x.size}, len(y) = {y.size} is invalid: x and y must have the same length")
    n = x.size
    if np.ptp(x) <= 0.0:
        raise SurrogateError(f"x = {_short(x)} is invalid: needs at least 2 distinct values")
    if all(n < c.min_points() for c in classes):
        need = ", ".join(f"{c.name} {c.min_points()}" for c in classes)
        raise SurrogateError(f"n = {n} is invalid: too few points for every candidate (minimum n = p + 3: {need})")
    folds, cv_label = _folds(n, x, cv)
    floor = n * (8.0 * np.finfo(float).eps * max(float(np.max(np.abs(y))), np.finfo(float).tiny)) ** 2

    fitted, others = [], []
    for cls in dict.fromkeys(classes):  # unique, in order
        if n < cls.min_points():
            others.append(CandidateResult(cls.name, "skipped",
                                          note=f"n = {n} < {cls.min_points()} (p + 3) points needed"))
            continue
        try:
            m = cls.fit(x, y)
        except SurrogateError as exc:  # data are valid (checked above): a form-specific failure
            others.append(CandidateResult(cls.name, "failed", note=str(exc)))
            continue
        score = aicc(max(m.rss, floor), n, m.p)
        rmse = _cv_rmse(cls, x, y, folds) if folds is not None else None
        fitted.append(CandidateResult(cls.name, "fitted", m, score, math.nan, rmse, "; ".join(m.flags)))
    if not fitted:
        raise SurrogateError(f"y is invalid: no candidate could be fitted ({'; '.join(c.note for c in others)})")

    fitted.sort(key=lambda c: (not c.model.identifiable, c.aicc))
    best = fitted[0]
    ranked = [CandidateResult(c.name, c.status, c.model, c.aicc, c.aicc - best.aicc, c.cv_rmse, c.note)
              for c in fitted] + others
    return ModelSelection(tuple(ranked), best.model, _reason(fitted, others, cv_label), cv_label)


def _reason(fitted: list[CandidateResult], others: list[CandidateResult], cv_label: str | None) -> str:
    best = fitted[0]
    rivals = sorted(fitted[1:], key=lambda c: c.aicc)
    if not rivals:
        left = ", ".join(f"{c.name} {c.status}" for c in others)
        text = f"{best.name}: only candidate fitted (AICc {best.aicc:.1f}{'; ' + left if left else ''})"
    elif best.aicc <= rivals[0].aicc:
        text = f"{best.name}: lowest AICc ({best.aicc:.1f} vs {rivals[0].aicc:.1f} for {rivals[0].name})"
    else:
        text = (f"{best.name}: lowest AICc among identifiable fits ({best.aicc:.1f}; {rivals[0].name} has "
                f"{rivals[0].aicc:.1f} but is not identifiable)")
    if best.cv_rmse is not None:
        text += f", {cv_label}-RMSE {best.cv_rmse:.3g}"
    if not best.model.identifiable:
        text += "; no candidate is identifiable"
    return text
