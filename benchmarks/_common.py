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
