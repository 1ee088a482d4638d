"""Built-in study kinds (importing this module registers them)."""

from flipflow_opt.study import (  # noqa: F401
    body_study,
    ledger_study,
    optimise_study,
    panel_study,
    regression_study,
)
