"""Built-in study kinds (importing this module registers them)."""

from flipflow_opt.study import body_study, optimise_study, panel_study, regression_study  # noqa: F401
