"""Multivariate surrogates for 2–6 design variables: a Gaussian process and a cubic RBF.

Both work on scaled inputs — the domain box (by default the training box) is mapped to ``[0, 1]^d``
— and on standardised outputs ``(y − mean y)/std y``, and follow one small contract:

* ``Model.fit(X, y, seed=0, domain=None, **options)`` → fitted instance (X (n, d), y (n,));
* ``predict(X, strict=False)`` → shape (m,) for (m, d) input, a float for a single point of
  shape (d,); outside the domain a :class:`SurrogateDomainWarning`, or a
  :class:`SurrogateDomainError` (a :class:`SurrogateError`) with ``strict=True``;
* ``domain`` (list of (low, high)), ``in_domain(X)``, ``n_train``, ``dim``;
* ``cross_validate(k=None, seed=0)`` → ``{"q2", "rmse", "press", "k", "predictions"}``;
* ``to_json()`` / ``from_json(text)`` (exact round trip), :func:`surrogate_from_json` dispatches;
* ``casadi(x)`` → CasADi expression of the predicted mean for a length-``d`` SX/MX/DM vector.

Enforced: ``2 <= d <= 6`` and ``n >= d + 2`` finite training points; the RBF additionally needs
distinct points when it interpolates (``smoothing = 0``).

Modules: :mod:`~surrogates.multivariate.base` (the shared machinery, ``MIN_DIM``/``MAX_DIM``),
:mod:`~surrogates.multivariate.gp` (:class:`GaussianProcess`), :mod:`~surrogates.multivariate.rbf`
(:class:`RBFSurrogate`); this package re-exports them and dispatches JSON (:func:`surrogate_from_json`).
"""

import json

from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning, SurrogateError
from surrogates.multivariate.base import MAX_DIM, MIN_DIM  # noqa: F401 - public, outside __all__ as before
from surrogates.multivariate.gp import GaussianProcess
from surrogates.multivariate.rbf import RBFSurrogate

__all__ = ["GaussianProcess", "RBFSurrogate", "SurrogateDomainError", "SurrogateDomainWarning", "surrogate_from_json"]


_TYPES = {cls.__name__: cls for cls in (GaussianProcess, RBFSurrogate)}


def surrogate_from_json(text: str):
    """Rebuild any surrogate of this module from :meth:`to_json` text (dispatch on its ``type``)."""
    try:
        kind = json.loads(text).get("type")
    except (TypeError, ValueError, AttributeError):
        raise SurrogateError("text is not a JSON object written by a surrogate's to_json()") from None
    if kind not in _TYPES:
        raise SurrogateError(f"JSON type = {kind!r} is invalid: expected one of {sorted(_TYPES)}")
    return _TYPES[kind].from_json(text)
