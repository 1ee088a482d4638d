"""The optimisation problem contract: variables, objectives, constraints (pymoo/Optuna style).

A variable is a bounded real number written into the design by a dotted path (short names of the
paper's symbols are accepted: ``k2x`` means ``body.k2x``, ``slack_m`` means ``panel.slack_m``). Ties
(``k1y = k1x``, ``k2y = 2·k2x``, ``xi_y = xi_x``, ``z_y = z_x``, on by default) set a y value from its x
value whenever the x value is a variable and the y value is not. Constraints follow Optuna's
convention: a value ``≤ 0`` is satisfied.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.robustness import ROBUST_METRICS, Robustness, robustness_metrics
from flipflow_opt.pipeline.design import Design, get_path, replace_path
from flipflow_opt.pipeline.evaluation import NUMERIC_METRICS, evaluate

#: Metrics an objective or constraint may name: the record's, plus the robustness metrics (with a
#: :class:`Robustness` spec on the problem).
PROBLEM_METRICS = NUMERIC_METRICS + ROBUST_METRICS

#: Short names of design variables (the paper's symbols) → dotted design paths.
ALIASES = {
    **{n: f"body.{n}" for n in ("m1", "m2", "k1x", "k1y", "k2x", "k2y", "xi_x", "z_x", "xi_y", "z_y")},
    "C": "body.shear_x.C", "beta": "body.shear_x.beta", "m0e": "exciter.m0e",
    "slack_m": "panel.slack_m", "thickness_m": "panel.thickness_m", "operating_hz": "operating_hz",
}
#: Default ties: y path ← (x path, factor).
DEFAULT_TIES = {"body.k1y": ("body.k1x", 1.0), "body.k2y": ("body.k2x", 2.0), "body.xi_y": ("body.xi_x", 1.0),
                "body.z_y": ("body.z_x", 1.0)}


def unknown_variable_hint(name: str) -> str:
    """What a design variable may be, with the closest known names (difflib) as "did you mean"."""
    import difflib

    close = difflib.get_close_matches(name, list(ALIASES), n=2, cutoff=0.6)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    return f"a paper symbol ({', '.join(ALIASES)}) or a dotted path of Design fields{hint}"


def resolve(name: str) -> str:
    """Dotted design path of a variable name (alias or path)."""
    return ALIASES.get(name, name)


@dataclass(frozen=True)
class Variable:
    """A bounded design variable ``low ≤ value ≤ high`` (``log``: sampled on a log scale)."""

    name: str
    low: float
    high: float
    log: bool = False

    def __post_init__(self):
        for bound in ("low", "high"):
            if not math.isfinite(getattr(self, bound)):
                raise ParameterError(f"{self.name}.{bound}", getattr(self, bound), "a finite number")
        if self.low >= self.high:
            raise ParameterError(f"{self.name}.low", self.low, f"< high = {self.high}")
        if self.log and self.low <= 0:
            raise ParameterError(f"{self.name}.low", self.low, "> 0 for a log-scaled variable")

    @property
    def path(self) -> str:
        """Dotted design path."""
        return resolve(self.name)


@dataclass(frozen=True)
class Objective:
    """Maximise or minimise a metric of the record."""

    metric: str
    direction: str = "maximize"

    def __post_init__(self):
        if self.metric not in PROBLEM_METRICS:
            raise ParameterError("metric", self.metric, f"a numeric metric ({', '.join(PROBLEM_METRICS)})")
        if self.direction not in ("maximize", "minimize"):
            raise ParameterError("direction", self.direction, "'maximize' or 'minimize'")


@dataclass(frozen=True)
class Constraint:
    """``lower ≤ metric ≤ upper`` (either bound may be None); values ``≤ 0`` are satisfied, scaled by
    the bound so that constraints of different units compare."""

    metric: str
    upper: float | None = None
    lower: float | None = None

    def __post_init__(self):
        if self.metric not in PROBLEM_METRICS:
            raise ParameterError("metric", self.metric, f"a numeric metric ({', '.join(PROBLEM_METRICS)})")
        if self.upper is None and self.lower is None:
            raise ParameterError(f"{self.metric}", None, "an upper or a lower bound")
        if self.upper is not None and self.lower is not None and self.lower >= self.upper:
            raise ParameterError(f"{self.metric}.lower", self.lower, f"< upper = {self.upper}")

    def values(self, record: dict) -> list[float]:
        """Constraint values (≤ 0 satisfied) of a record."""
        v = float(record[self.metric])
        out = []
        if self.upper is not None:
            out.append((v - self.upper) / max(abs(self.upper), 1e-300))
        if self.lower is not None:
            out.append((self.lower - v) / max(abs(self.lower), 1e-300))
        return out

    def labels(self) -> list[str]:
        """Names of the constraint values."""
        return ([f"{self.metric} <= {self.upper:g}"] if self.upper is not None else []) + \
               ([f"{self.metric} >= {self.lower:g}"] if self.lower is not None else [])


@dataclass(frozen=True)
class Problem:
    """Variables, objectives and constraints on a base design."""

    base: Design
    variables: tuple
    objectives: tuple
    constraints: tuple = ()
    ties: dict = field(default_factory=lambda: dict(DEFAULT_TIES))
    unconverged_infeasible: bool = True
    robustness: Robustness | None = None

    def __post_init__(self):
        if not self.variables:
            raise ParameterError("variables", self.variables, "at least one design variable")
        if not self.objectives:
            raise ParameterError("objectives", self.objectives, "at least one objective")
        if self.robustness is None:
            for m in [o.metric for o in self.objectives] + [c.metric for c in self.constraints]:
                if m in ROBUST_METRICS:
                    raise ParameterError("robustness", None, f"a Robustness spec for the metric {m!r}")
        elif not isinstance(self.robustness, Robustness):
            raise ParameterError("robustness", self.robustness, "None or a Robustness")
        names = [v.name for v in self.variables]
        if len(set(names)) != len(names):
            raise ParameterError("variables", names, "unique names")
        for v in self.variables:
            try:
                value = get_path(self.base, v.path)
            except ParameterError:
                raise ParameterError(v.name, v.name, unknown_variable_hint(v.name)) from None
            if not isinstance(value, float):
                raise ParameterError(v.name, value, "a real-valued design field (see ALIASES or a dotted path)")
            replace_path(self.base, v.path, v.low)  # an init field that accepts its bound

    @property
    def directions(self) -> list[str]:
        """Optuna directions of the objectives."""
        return [o.direction for o in self.objectives]

    def active_ties(self) -> dict:
        """The ties in force: y path ← (x path, factor) where x is a variable and y is not."""
        paths = {v.path for v in self.variables}
        return {y: (x, f) for y, (x, f) in self.ties.items() if x in paths and y not in paths}

    def drift_followers(self) -> frozenset:
        """The y damping fields (``xi_y``, ``z_y``) that drift with their x value in the robustness check and
        the report's drift table: those tied to an x variable, and, where neither is a variable, those equal
        to x in the base machine (its own tie). A y field that is itself a variable, or untied, stays."""
        paths = {v.path for v in self.variables}
        ties = self.active_ties()
        out = set()
        for x, y in (("body.xi_x", "body.xi_y"), ("body.z_x", "body.z_y")):
            if y in paths:
                continue
            if x in paths:
                if y in ties and ties[y][0] == x:
                    out.add(y.removeprefix("body."))
            elif get_path(self.base, y) is not None and get_path(self.base, y) == get_path(self.base, x):
                out.add(y.removeprefix("body."))
        return frozenset(out)

    def design(self, params: dict) -> Design:
        """The design of a parameter set ``{variable name: value}`` with the ties applied."""
        d = self.base
        by_path = {}
        for v in self.variables:
            by_path[v.path] = float(params[v.name])
            d = replace_path(d, v.path, by_path[v.path])
        for y, (x, f) in self.active_ties().items():
            d = replace_path(d, y, f * by_path[x])
        return d

    def evaluate(self, design: Design) -> dict:
        """The full-model record of a design, with the robustness metrics when the problem has a spec
        (the drift corners' own results under the key ``robust_corners``)."""
        rec = evaluate(design)
        if self.robustness is not None and rec["status"] == "ok":
            rec = {**rec, **robustness_metrics(design, rec, self.robustness, evaluate, self.drift_followers())}
        return rec

    def constraint_labels(self) -> list[str]:
        """Names of the constraint values (plus the settling constraint)."""
        out = [lab for c in self.constraints for lab in c.labels()]
        return out + (["panel settled"] if self.unconverged_infeasible else [])

    def assess(self, record: dict) -> tuple[list[float] | None, list[float] | None]:
        """Objective and constraint values of a record (None, None for a failed evaluation)."""
        if record["status"] != "ok":
            return None, None
        objs = [float(record[o.metric]) for o in self.objectives]
        cons = [v for c in self.constraints for v in c.values(record)]
        if self.unconverged_infeasible:
            cons.append(0.0 if record["panel_converged"] else 1.0)
        return objs, cons
