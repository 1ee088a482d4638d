"""One-variable regression surrogates: the paper's damping-effect forms (Tang 2020, sect. IV.C).

Models (``x`` the input, e.g. a damping ratio ξ [-] or a relative damping z [-]; ``y`` a response in its
own unit; every coefficient carries the unit that makes its term a ``y``):

- :class:`ExponentialDecay`: ``y = y0 + A1·exp(−x/tau1)`` (Tang 2020, eq 30), ``tau1 > 0`` [unit of x];
- :class:`ExponentialLinear`: ``y = p1·exp(−x/p2) + p3 + p4·x`` (Tang 2020, eq 31), ``p2 > 0`` [unit of x];
- :class:`Linear`: ``y = a + b·x`` (the paper's linear regressions, sect. IV.C).

Goodness of fit (Tang 2020, eqs 32–34): ``R² = 1 − RSS/TSS``, ``RSS = Σ (ŷ_i − y_i)²``,
``MSR = RSS/dof`` with ``dof = n − p`` (``p`` coefficients, ``n`` points).

Modules (everything public is importable from this package):

- :mod:`~surrogates.regression.base` — :class:`RegressionModel`: fields, statistics, prediction with
  validity-domain checks, report;
- :mod:`~surrogates.regression.fitting` — scaling, starting values, Levenberg–Marquardt, covariance and
  the identifiability checks (:data:`CONDITION_LIMIT`, :data:`CORRELATION_LIMIT`,
  :data:`RELATIVE_STDERR_LIMIT`, :data:`TAU_SPAN_LIMIT`);
- :mod:`~surrogates.regression.forms` — the three forms and their registry :data:`MODELS`;
- :mod:`~surrogates.regression.selection` — :func:`select_model` (AICc, cross-validation), :func:`aicc`;
- :mod:`~surrogates.regression.serialisation` — the JSON round trip, :func:`model_from_json`.
"""

from surrogates.regression.base import DOMAIN_RTOL, MIN_POINTS_MARGIN, RegressionModel
from surrogates.regression.fitting import CONDITION_LIMIT, CORRELATION_LIMIT, RELATIVE_STDERR_LIMIT, TAU_SPAN_LIMIT
from surrogates.regression.forms import MODELS, ExponentialDecay, ExponentialLinear, Linear
from surrogates.regression.selection import CV_MIN_N, CandidateResult, ModelSelection, aicc, select_model
from surrogates.regression.serialisation import JSON_FORMAT, JSON_VERSION, model_from_json  # noqa: F401

__all__ = [
    "CONDITION_LIMIT",
    "CORRELATION_LIMIT",
    "CV_MIN_N",
    "DOMAIN_RTOL",
    "MIN_POINTS_MARGIN",
    "MODELS",
    "RELATIVE_STDERR_LIMIT",
    "TAU_SPAN_LIMIT",
    "CandidateResult",
    "ExponentialDecay",
    "ExponentialLinear",
    "Linear",
    "ModelSelection",
    "RegressionModel",
    "aicc",
    "model_from_json",
    "select_model",
]
