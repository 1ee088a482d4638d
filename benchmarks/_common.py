"""Shared helpers of the benchmark scripts (run them as ``python benchmarks/NAME.py``)."""

import os
import platform
import time

import numpy as np


def machine_info() -> str:
    """Platform, CPU model, core count and library versions, one line each."""
    import casadi
    import scipy

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    return "\n".join([
        f"platform : {platform.platform()}",
        f"cpu      : {cpu}",
        f"nproc    : {os.cpu_count()}",
        f"python   : {platform.python_version()}",
        f"numpy {np.__version__}, scipy {scipy.__version__}, casadi {casadi.__version__}",
    ])


def best_of(fn, repeats: int):
    """``(best time [s], last result)`` of ``repeats`` calls of ``fn()``."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def hypervolume(points, ref) -> float:
    """Volume dominated by ``points`` (m, k; every objective minimised) and bounded by ``ref`` (k,): exact, by
    slicing along the last objective (While et al. 2006, HSO); points not strictly below ``ref`` in every
    objective add nothing. Fine for the few objectives and ~100 points of these benchmarks."""
    ref = np.asarray(ref, float)
    p = np.asarray(points, float)
    if p.size == 0:
        return 0.0
    p = np.atleast_2d(p)
    if p.shape[1] != len(ref):
        raise ValueError(f"points have {p.shape[1]} objectives, the reference point {len(ref)}")
    p = p[np.all(p < ref, axis=1)]
    if not len(p):
        return 0.0
    if p.shape[1] == 1:
        return float(ref[0] - p[:, 0].min())
    p = p[np.argsort(p[:, -1], kind="stable")]
    total = 0.0
    for i in range(len(p)):  # the slab between the i-th and the next point's last objective
        top = p[i + 1, -1] if i + 1 < len(p) else ref[-1]
        if top > p[i, -1]:
            total += (top - p[i, -1]) * hypervolume(p[: i + 1, :-1], ref[:-1])
    return float(total)
