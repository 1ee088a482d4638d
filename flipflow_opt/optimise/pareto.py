"""Pareto dominance of objective rows (every column minimised): the report's Pareto set and the NSGA-II
pre-screening's evaluated front."""

from __future__ import annotations

import numpy as np


def nondominated_mask(a: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows of ``a`` (n, n_obj) that no other row dominates (no worse in every column,
    better in one). Equal rows do not dominate each other: all of them are kept."""
    a = np.asarray(a, float).reshape(len(a), -1)
    keep = np.ones(len(a), dtype=bool)
    for i in range(len(a)):
        if keep[i]:
            dominated = np.all(a <= a[i], axis=1) & np.any(a < a[i], axis=1)
            if dominated.any():
                keep[i] = False
    return keep


__all__ = ["nondominated_mask"]
