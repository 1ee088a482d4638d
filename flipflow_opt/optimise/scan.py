"""Full-factorial scan of a problem's variable box: the reference a search method is measured against.

``grid_scan(problem, n)`` evaluates the ``n``-point grid of every variable (linear, or log-spaced for a
``log`` variable; the values of :func:`flipflow_opt.optimise.samplers.grid_space`), all combinations, the first
variable varying slowest, with the full model in parallel processes (a problem with a robustness spec: one
point after another through ``Problem.evaluate``, which adds the drift corners' metrics). It is what the
tests' dense-grid optimum and ``benchmarks/bench_optimise.py`` use; ``method = "grid"`` runs the same points
as a resumable study.
"""

from __future__ import annotations

import itertools
import numbers

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.problem import Problem
from flipflow_opt.optimise.samplers import MethodSpec, grid_space
from flipflow_opt.pipeline import evaluate_many

MAX_POINTS = 100_000  # a scan is a reference for small problems (the model runs ~0.1-1 s a point)


def grid_scan(problem: Problem, n: int, *, processes: int | None = 2, quiet: bool = True) -> list[tuple[dict, dict]]:
    """``(parameters, record)`` at every point of the ``n`` × … × ``n`` grid of the variable box, in
    ``itertools.product`` order of the variables (the first varies slowest). A failed evaluation is a record
    whose ``status`` says so, as in :func:`flipflow_opt.pipeline.evaluate_many`. No cache: every point is
    computed."""
    if not isinstance(n, numbers.Integral) or isinstance(n, bool) or n < 2:
        raise ParameterError("n", n, "an integer >= 2 (grid points per variable)")
    if int(n) ** len(problem.variables) > MAX_POINTS:
        raise ParameterError("n", n, f"at most {MAX_POINTS} points in all: {n}^{len(problem.variables)} is more")
    space = grid_space(problem, MethodSpec("grid", grid_points=int(n)))
    names = list(space)
    params = [dict(zip(names, values)) for values in itertools.product(*space.values())]
    designs = [problem.design(p) for p in params]
    if problem.robustness is not None:
        return [(p, problem.evaluate(d)) for p, d in zip(params, designs)]
    return list(zip(params, evaluate_many(designs, processes=processes, cache=None, quiet=quiet)))
