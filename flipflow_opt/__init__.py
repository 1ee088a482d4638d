"""flipflow-opt: models and design optimisation of flip-flow vibrating screens.

Source model: J. Tang, L. Niu, X. Xiong, S. Jie, "Viscoelasticity of rubber springs affects vibration
characteristics of a flip-flow screen with the high G value", IEEE Access 8 (2020),
doi:10.1109/ACCESS.2020.2971317 (cited in docstrings as "Tang 2020, eq N").
"""

__version__ = "0.1.0"

_LAZY = {
    "Design": "flipflow_opt.pipeline.design",
    "evaluate": "flipflow_opt.pipeline.evaluation",
    "evaluate_many": "flipflow_opt.pipeline.batch",
    "calibrate": "flipflow_opt.pipeline.calibrate",
}

__all__ = ["Design", "__version__", "calibrate", "evaluate", "evaluate_many"]


def __getattr__(name):
    """The pipeline's public names, imported on first use (keeps ``import flipflow_opt`` light)."""
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'flipflow_opt' has no attribute {name!r}")
