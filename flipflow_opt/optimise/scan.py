"""Full-factorial scan of a problem's variable box: the reference a search method is measured against.

``grid_scan(problem, n)`` evaluates the ``n``-point grid of every variable (linear, or log-spaced for a
``log`` variable; the values of :func:`flipflow_opt.optimise.runner.grid_space`), all combinations, the first
variable varying slowest, with the full model in parallel processes. It is what the tests' dense-grid optimum
and ``benchmarks/bench_optimise.py`` use; ``method = "grid"`` runs the same grid as a resumable study.
"""

from __future__ import annotations

import itertools

from flipflow_opt._validation import ParameterError
from flipflow_opt.optimise.problem import Problem
from flipflow_opt.optimise.runner import MethodSpec, grid_space
from flipflow_opt.pipeline import evaluate_many


def grid_scan(problem: Problem, n: int, *, processes: int | None = 2, quiet: bool = True) -> list[tuple[dict, dict]]:
    """``(parameters, record)`` at every point of the ``n`` × … × ``n`` grid of the variable box, in
    ``itertools.product`` order of the variables (the first varies slowest). A failed evaluation is a record
    whose ``status`` says so, as in :func:`flipflow_opt.pipeline.evaluate_many`. No cache: every point is
    computed."""
    if not isinstance(n, int) or n < 2:
        raise ParameterError("n", n, "an integer >= 2 (grid points per variable)")
    space = grid_space(problem, MethodSpec("grid", grid_points=n))
    names = list(space)
    params = [dict(zip(names, values)) for values in itertools.product(*space.values())]
    records = evaluate_many([problem.design(p) for p in params], processes=processes, cache=None, quiet=quiet)
    return list(zip(params, records))
