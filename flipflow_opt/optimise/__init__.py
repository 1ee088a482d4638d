"""Optimisation of designs: the problem contract and Optuna studies (TPE, NSGA-II, random, grid,
surrogate-assisted), damping-drift robustness and distributed workers (PostgreSQL)."""

from flipflow_opt.optimise.problem import ALIASES, Constraint, Objective, Problem, Variable
from flipflow_opt.optimise.runner import run_study
from flipflow_opt.optimise.samplers import METHODS, MethodSpec
from flipflow_opt.optimise.trials import counted

__all__ = ["ALIASES", "METHODS", "Constraint", "MethodSpec", "Objective", "Problem", "Variable", "counted", "run_study"]
