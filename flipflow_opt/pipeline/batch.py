"""Batched evaluation over processes, order-preserving, cached, with progress."""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from flipflow_opt._validation import ParameterError
from flipflow_opt.pipeline.cache import DEFAULT_CACHE, EvaluationCache, design_key
from flipflow_opt.pipeline.design import Design
from flipflow_opt.pipeline.evaluation import _failed, evaluate

log = logging.getLogger(__name__)


class _Progress:
    """Progress of a batch as log lines (INFO): one every :data:`PROGRESS_EVERY_S` seconds and the last one,
    plain lines that read well in a log file."""

    def __init__(self, total, quiet):
        self.total, self.quiet = total, quiet
        self.done = self.failed = 0
        self.t0 = self.last = time.perf_counter()

    def update(self, rec):
        self.done += 1
        self.failed += rec["status"] != "ok"
        now = time.perf_counter()
        if not self.quiet and (self.done == self.total or now - self.last >= PROGRESS_EVERY_S):
            self.last = now
            log.info("  evaluated %d/%d (%d failed, %.1f s)", self.done, self.total, self.failed, now - self.t0)


PROGRESS_EVERY_S = 5.0


def evaluate_many(designs, *, processes: int | None = None, cache: EvaluationCache | None = DEFAULT_CACHE,
                  quiet: bool = False) -> list[dict]:
    """Evaluate designs in parallel processes; returns their records in the input order.

    A failed design is a record with ``status = "failed: …"`` and does not stop the batch (a crashed
    worker process fails the designs it held). With a ``cache`` (default: a process-wide in-memory one;
    ``None`` disables it) a design whose content, code version and solver settings were seen before
    is not recomputed, and duplicates within the batch are computed once. ``processes`` defaults to
    the number of CPUs; 1 evaluates in this process.
    """
    designs = list(designs)
    for i, d in enumerate(designs):
        if not isinstance(d, Design):
            raise ParameterError(f"designs[{i}]", type(d).__name__, "a Design")
    n_proc = os.cpu_count() or 1 if processes is None else processes
    if not isinstance(n_proc, int) or n_proc < 1:
        raise ParameterError("processes", processes, "an integer >= 1")
    keys = [design_key(d) for d in designs]
    out: list[dict | None] = [None] * len(designs)
    todo: dict[str, list[int]] = {}
    for i, k in enumerate(keys):
        rec = cache.get(k) if cache is not None else None
        if rec is not None:
            out[i] = rec
        else:
            todo.setdefault(k, []).append(i)
    prog = _Progress(len(designs), quiet)
    for rec in out:
        if rec is not None:
            prog.update(rec)

    def finish(k, rec, cacheable=True):
        if cache is not None and cacheable:
            cache.put(k, rec)
        for i in todo[k]:
            out[i] = dict(rec)
            prog.update(rec)

    if n_proc == 1 or len(todo) <= 1:
        for k, idx in todo.items():
            finish(k, evaluate(designs[idx[0]]))
    else:
        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
        unfinished = []
        with ProcessPoolExecutor(max_workers=min(n_proc, len(todo)), mp_context=ctx) as pool:
            futs = {pool.submit(evaluate, designs[idx[0]]): k for k, idx in todo.items()}
            for fut in as_completed(futs):
                k = futs[fut]
                try:
                    finish(k, fut.result())
                except BrokenProcessPool:
                    unfinished.append(k)
        # a worker died: every pending design saw the broken pool, so re-run each in a process of its
        # own; only a design that kills its own process again is failed (and not cached)
        for k in unfinished:
            with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as solo:
                try:
                    finish(k, solo.submit(evaluate, designs[todo[k][0]]).result())
                except BrokenProcessPool as err:
                    finish(k, _failed(f"worker process died: {err}"), cacheable=False)
    return out
