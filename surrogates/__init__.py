"""Generic, physics-free surrogate models, design of experiments and sensitivity indices.

This package never imports :mod:`flipflow_opt`.

- the paper's regression forms (Tang 2020, eqs 30–34): :class:`ExponentialDecay`,
  :class:`ExponentialLinear`, :class:`Linear`, model choice by AICc (:func:`select_model`);
- multivariate surrogates for 2–6 variables: :class:`GaussianProcess`, :class:`RBFSurrogate`;
- design of experiments: :func:`latin_hypercube`, :func:`sobol_sample` (``scipy.stats.qmc``);
- sensitivity: :func:`percentage_reduction` (Fig 15), :func:`elasticity`, :func:`sobol_indices`.
"""

from surrogates.doe import latin_hypercube, sobol_sample
from surrogates.errors import SurrogateDomainError, SurrogateDomainWarning, SurrogateError
from surrogates.multivariate import GaussianProcess, RBFSurrogate, surrogate_from_json
from surrogates.regression import (
    MODELS,
    ExponentialDecay,
    ExponentialLinear,
    Linear,
    ModelSelection,
    RegressionModel,
    aicc,
    model_from_json,
    select_model,
)
from surrogates.sensitivity import SobolResult, elasticity, model_elasticity, percentage_reduction, sobol_indices

__version__ = "0.1.0"

__all__ = [
    "MODELS", "ExponentialDecay", "ExponentialLinear", "GaussianProcess", "Linear", "ModelSelection", "RBFSurrogate",
    "RegressionModel", "SobolResult", "SurrogateDomainError", "SurrogateDomainWarning", "SurrogateError", "aicc",
    "elasticity", "latin_hypercube", "model_elasticity", "model_from_json", "percentage_reduction", "select_model",
    "sobol_indices", "sobol_sample", "surrogate_from_json",
]
