"""The steady-state driver: one settle → (orbit | statistical window) → record loop, for the one-way strip
(:func:`flipflow_opt.panel.simulate_panel`) and the coupled deck (:func:`flipflow_opt.deck.simulate_coupled`).

A run advances period by period, with the periodicity check (:mod:`flipflow_opt.panel.periodicity`) at every
period boundary from ``first_check`` on; a confirmed orbit of k periods ends the run, its k periods are
recorded, and its figures are exact (``orbit = "period-k"``, a zero-width interval). The budget is
``max_cycles`` periods of simulation in all, the twin's included:

1. **Orbit search.** The first ``search_cycles(settings, first_check)`` periods (an eighth of the budget, at
   least to ``first_check``) run unrecorded.
2. **Window.** Then every period is recorded and its per-period peaks taken (:func:`flipflow_opt.panel.orbits.
   period_peaks`; the periodicity check goes on, and an orbit found here ends the run as in 1). From
   :data:`MIN_WINDOW` periods on, at checks spaced by a quarter of the window, the run-in is cut by MSER-5 on
   every per-period series and the window after the cut gives each figure's ``window_percentile``-th
   percentile (the headline), mean, maximum and moving-block bootstrap interval
   (:mod:`flipflow_opt.panel.statistics`). At the first check that finds the series stationary a perturbed
   twin starts beside the run for up to ``twin_periods`` periods (it stops once it has diverged). The window
   ends when it is stationary, the twin is done and every figure's relative half-width is within
   ``ci_half_width``, or when the budget leaves only the two periods recorded at the end (for the
   distributions).
3. **Label.** ``"chaotic"`` (stationary, the twin's separation reached ``twin_growth`` × its lift),
   ``"quasi-periodic"`` (stationary, the twin's separation stayed below that, no orbit up to ``max_period``)
   or ``"unsettled"`` (not stationary, or a half-width above ``unsettled_half_width``, at the budget's end).

With ``n_cycles`` set, the run takes exactly that many periods and records the last one (``"unchecked"``). The
budget and ``n_cycles`` count the periods run before the driver (``k_start``: the coupled deck's one-way run-in).

The driver sees the simulation through a :class:`Stepper`; the state itself is the stepper's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from flipflow_opt.panel import kernel, orbits, statistics
from flipflow_opt.panel.bed import BED_KEYS
from flipflow_opt.panel.fatigue import ReversalStream
from flipflow_opt.panel.periodicity import PeriodicityCheck
from flipflow_opt.panel.result import fatigue_figures

#: the shortest window the statistics are tested on [periods with a filtered acceleration]: ten MSER-5 batches
MIN_WINDOW = 10 * statistics.MSER_BATCH
#: the labels of a run that did not settle on an orbit and is stationary (feasible on its statistics)
STATIONARY = ("chaotic", "quasi-periodic")


def settled(orbit: str | None) -> bool:
    """Whether a run's ``orbit`` label is an answer: an orbit, or a stationary chaotic or quasi-periodic motion
    (not ``"unsettled"``, ``"unchecked"`` or a failure)."""
    return orbit is not None and (orbit.startswith("period-") or orbit in STATIONARY)


def search_cycles(settings, first_check: int) -> int:
    """The periods of the unrecorded orbit search: ``max_cycles // 8``, at least ``first_check``."""
    return max(first_check, settings.max_cycles // 8)


class Stepper(Protocol):
    """What the driver needs of a simulation. Status codes are :mod:`flipflow_opt.panel.kernel`'s.

    ``period`` [s]; ``panel``: the strips' :class:`~flipflow_opt.panel.spec.PanelSpec`; ``reference``: the
    positions the periodicity check measures deviations from (the first
    ``reference.size`` entries of a :meth:`snapshot`); ``t`` [s] the current time; ``factorisations`` the IMEX
    factorisations so far."""

    period: float
    reference: np.ndarray
    panel: Any  # the strips' PanelSpec (its fatigue curve)

    @property
    def t(self) -> float: ...

    @property
    def factorisations(self) -> int: ...

    def settle_to(self, k: int) -> tuple[int, int]:
        """Advance to the period boundary ``k·period`` and adopt any halving of the step for what follows;
        ``(status, steps)``."""

    def adopt_step(self) -> None:
        """Adopt any halving of the step in the last period for what follows (as :meth:`settle_to` does)."""

    def advance(self, n: int) -> tuple[int, int]:
        """Advance ``n`` periods at the current step, recording nothing; ``(status, steps)``."""

    def record(self, n: int) -> tuple[int, int, Any]:
        """Advance ``n`` periods at the current step, recording them; ``(status, steps, record)``."""

    def snapshot(self) -> np.ndarray:
        """The periodicity check's state vector: positions, then velocities × period."""

    def save(self) -> Any:
        """An opaque copy of the state, for :meth:`restore`."""

    def restore(self, saved) -> None:
        """Return to a state :meth:`save` gave."""

    def perturbed(self, amplitude_m: float) -> Stepper:
        """An independent stepper from the current state with the strips' interior nodes lifted by
        ``amplitude_m · sin(π s/L)`` (:func:`flipflow_opt.panel.orbits.twin_perturbation`)."""

    def separation(self, other: Stepper) -> float:
        """The largest difference of the strips' node positions from ``other``'s [m]."""

    def period_peaks(self, record, part: tuple[int, int] | None = None) -> dict:
        """Per strip (a name), :func:`flipflow_opt.panel.orbits.period_peaks` of a one-period record (the raw
        peaks over every step), or of period ``j`` of a ``k``-period record for ``part = (j, k)`` (the raw
        peaks over its samples): ``{strip: (peaks, ax, ay)}``."""

    def period_extras(self, record) -> dict:
        """Figures of a one-period record beside the strips' (e.g. the frames'), ``{name: value}``; the window
        keeps their per-period values."""


@dataclass(frozen=True)
class Outcome:
    """What the driver found: ``code`` (:data:`kernel.OK` or the failure's status), ``cycles`` (periods run, the
    driver's start included), ``cycles_to_settle`` (where the settling ended: the orbit's confirmation, or the
    window's end), ``steps`` (the steps of every stepper, the twin's included, plus the caller's ``steps``),
    ``converged`` (an orbit was confirmed), ``multiple`` (the orbit's period), ``orbit`` (``"period-k"``,
    ``"chaotic"``, ``"quasi-periodic"``, ``"unsettled"`` or ``"unchecked"``; None if failed), ``window`` (the
    window's figures: :func:`window`; None for an orbit or a fixed run), ``orbit_stats`` (an orbit's per-strip
    per-period means, :func:`orbit_means`), ``record`` (the stepper's record of the last ``n_record`` periods) and
    ``n_record``."""

    code: int
    cycles: int
    cycles_to_settle: int
    steps: int
    converged: bool = False
    multiple: int | None = None
    orbit: str | None = None
    window: dict | None = None
    record: Any = None
    n_record: int = 0
    orbit_stats: dict | None = None

    @property
    def ok(self) -> bool:
        return self.code == kernel.OK

    @property
    def settled(self) -> bool:
        """:func:`settled` of the label."""
        return settled(self.orbit)


def run_to_steady_state(stepper: Stepper, settings, *, first_check: int, k_start: int = 0, steps: int = 0) -> Outcome:
    """Drive ``stepper`` by the rules of the module docstring with the orbit settings of ``settings`` (a
    :class:`~flipflow_opt.panel.solver.SolverSettings`): ``first_check`` is the first period boundary at which the
    periodicity check may pass, ``k_start`` the periods already run, ``steps`` their steps."""
    if settings.n_cycles is not None:
        return _fixed(stepper, settings, k_start, steps)
    check = PeriodicityCheck(settings.max_period, settings.steady_tol, settings.confirm, stepper.reference)
    k, converged = k_start, False
    search = min(search_cycles(settings, first_check), settings.max_cycles - 2)
    while k < search:
        k += 1
        code, n = stepper.settle_to(k)
        steps += n
        if code != kernel.OK:
            return Outcome(code, k, k, steps)
        check.add(stepper.snapshot())
        if k >= first_check and check.check():
            converged = True
            break
    win = None
    if not converged:
        win = window(stepper, settings, check, k, first_check)
        steps += win["steps"]
        k = win["cycles"]
        if win["code"] != kernel.OK:
            return Outcome(win["code"], k, k, steps)
        converged = win["orbit"] is None
        if converged:
            win = None
    k_settle = k
    multiple = check.multiple if converged else None
    n_record = multiple if converged else 2
    code, n, record = stepper.record(n_record)
    steps += n
    k += n_record
    if code != kernel.OK:
        return Outcome(code, k, k_settle, steps)
    if converged:
        return Outcome(kernel.OK, k, k_settle, steps, True, multiple, f"period-{multiple}", None, record, n_record,
                       orbit_means(stepper, record, multiple, settings))
    return Outcome(kernel.OK, k, k_settle, steps, False, None, win["orbit"], win, record, n_record)


def _fixed(stepper: Stepper, settings, k: int, steps: int) -> Outcome:
    """``n_cycles`` periods, the last one recorded (``"unchecked"``)."""
    while k < settings.n_cycles - 1:
        k += 1
        code, n = stepper.settle_to(k)
        steps += n
        if code != kernel.OK:
            return Outcome(code, k, k, steps)
    k_settle = k
    code, n, record = stepper.record(1)
    steps += n
    if code != kernel.OK:
        return Outcome(code, k + 1, k_settle, steps)
    return Outcome(kernel.OK, k + 1, k_settle, steps, False, None, "unchecked", None, record, 1)


def orbit_means(stepper: Stepper, record, k: int, settings) -> dict:
    """Per strip, the mean over an orbit's ``k`` periods of each per-period peak (:data:`orbits.STAT_KEYS`; the
    filtered acceleration of a period with its orbit neighbours). A period-1 orbit's mean is its figure itself,
    and None is returned for it."""
    if k == 1:
        return None
    parts = [stepper.period_peaks(record, (j, k)) for j in range(k)]
    out = {}
    for strip in parts[0]:
        peaks = [p[strip][0] for p in parts]
        acc = [(p[strip][1], p[strip][2], p[strip][0].pop(orbits.NODE_PEAKS)) for p in parts]
        filt = [orbits.filtered_peak_g(acc[j - 1], acc[j], acc[(j + 1) % k], settings, stepper.period)
                for j in range(k)]
        extra = [orbits.filtered_extras(acc[j - 1], acc[j], acc[(j + 1) % k], settings, stepper.period,
                                        stepper.panel) for j in range(k)]
        out[strip] = {**{key: float(np.mean([p[key] for p in peaks])) for key in figure_keys(peaks[0])},
                      "max_acceleration_g": float(np.mean(filt)),
                      **{key: float(np.mean([e[key] for e in extra])) for key in orbits.FILTERED_EXTRAS}}
    return out


def window(stepper: Stepper, settings, check: PeriodicityCheck, k: int, first_check: int) -> dict:
    """Step 2 of the module docstring from period ``k``. Returns ``code``, ``steps``, ``cycles`` (the period
    count at its end) and, when it ran through, ``orbit`` (None when an orbit was confirmed, else the label)
    and the window's figures (:meth:`WindowSeries.figures`)."""
    delta = settings.twin_perturbation_m
    series = WindowSeries(stepper, settings)
    twin, twin_run, twin_fac, growth, twin_start = None, 0, 0, 0.0, None
    steps, stats, next_test = 0, None, MIN_WINDOW
    while k + twin_run + 2 < settings.max_cycles:
        code, n, rec = stepper.record(1)
        steps += n
        k += 1
        if code != kernel.OK:
            return {"code": code, "steps": steps, "cycles": k}
        stepper.adopt_step()
        check.add(stepper.snapshot())
        if k >= first_check and check.check():
            return {"code": kernel.OK, "steps": steps, "cycles": k, "orbit": None}
        series.add(rec)
        if twin is not None and twin_run < settings.twin_periods and growth < settings.twin_growth:
            code_t, n_t = twin.advance(1)
            steps += n_t
            twin_run += 1
            # a twin that blows up where the run does not counts as growth
            growth = max(growth, stepper.separation(twin) / delta) if code_t == kernel.OK else math.inf
        if series.length >= next_test:
            stats = series.statistics()
            next_test = series.length + max(10, series.length // 4)
            if stats["stationary"] and twin is None:
                twin, twin_start = stepper.perturbed(delta), k
                twin_fac = twin.factorisations
            twin_done = twin is not None and (twin_run >= settings.twin_periods or growth >= settings.twin_growth)
            if stats["stationary"] and twin_done and stats["half_width"] <= settings.ci_half_width:
                break
    if stats is None or series.length > stats["recorded"]:
        stats = series.statistics() if series.length >= 2 else None
    if stats is None or not stats["stationary"] or stats["half_width"] > settings.unsettled_half_width:
        orbit = "unsettled"
    else:
        orbit = "chaotic" if growth >= settings.twin_growth else "quasi-periodic"
    twin_factorisations = int(twin.factorisations - twin_fac) if twin is not None else 0
    return {"code": kernel.OK, "steps": steps, "cycles": k, "orbit": orbit, "twin_growth": growth,
            "twin_periods": twin_run, "twin_start_cycle": twin_start, "twin_perturbation_m": delta,
            "twin_factorisations": twin_factorisations, "percentile": settings.window_percentile,
            **series.figures(stats)}


def figure_keys(peaks: dict) -> list:
    """The per-period figures of a period's ``peaks`` (:func:`orbits.period_peaks`): :data:`orbits.PEAK_KEYS` and
    a bed's (:data:`flipflow_opt.panel.bed.BED_KEYS`) where it has them."""
    return list(orbits.PEAK_KEYS) + [k for k in BED_KEYS if k in peaks]


def figure_statistics(out: Outcome, strip: str, summary: dict, ci_figures) -> dict:
    """The statistics entries of a strip's summary: per figure of :data:`orbits.STAT_KEYS` (and a bed's),
    ``{key}_mean``, ``{key}_window_max``, ``{key}_ci_low`` and ``{key}_ci_high``, and ``ci_half_width`` (the
    largest relative half-width over ``ci_figures``). An orbit's interval has zero width at its figure
    ``summary[key]``, and its maximum is that figure; a window's are its statistics; a fixed run has none (None)."""
    out_ = {}
    keys = list(orbits.STAT_KEYS) + [k for k in BED_KEYS if k in summary]
    if out.converged:
        means = (out.orbit_stats or {}).get(strip, {})
        for key in keys:
            v = summary[key]
            out_.update({f"{key}_mean": means.get(key, v), f"{key}_window_max": v, f"{key}_ci_low": v,
                         f"{key}_ci_high": v})
        out_["ci_half_width"] = 0.0
        return out_
    stats = (out.window or {}).get("statistics", {}).get(strip)
    for key in keys:
        st = stats.get(key) if stats else None
        for f in ("mean", "window_max", "ci_low", "ci_high"):
            out_[f"{key}_{f}"] = st[f] if st else None
    out_["ci_half_width"] = max(stats[k]["half_width"] for k in ci_figures) if stats else None
    return out_


def strip_summary(out: Outcome, strip: str, summary: dict, ci_figures) -> dict:
    """A strip's summary from its recorded periods' ``summary``: a window's figures replace those of the periods
    recorded at the end (whose distributions the result keeps), and :func:`figure_statistics` is added."""
    window = out.window
    merged = {**summary, **(window["summary"].get(strip, {}) if window is not None else {})}
    merged.update(figure_statistics(out, strip, merged, ci_figures))
    return merged


def window_info(window: dict, strip: str | None = None) -> dict:
    """The ``info["window"]`` entry of a result: the window of :func:`window` without its summary, code and
    extras; with ``strip``, its per-strip entries for that strip only."""
    per_strip = ("per_period", "per_period_acceleration_g", "statistics")
    return {k: (v.get(strip) if strip is not None and k in per_strip else v)
            for k, v in window.items() if k not in ("summary", "code", "extras")}


class WindowSeries:
    """The per-period peaks of a window as it grows: per strip the peaks of :data:`orbits.PEAK_KEYS` and the
    filtered acceleration (a period's with its two neighbours, so the first and the latest recorded period have
    none: the series are aligned on the periods that have all), and the stepper's extras."""

    def __init__(self, stepper: Stepper, settings):
        self.stepper, self.settings = stepper, settings
        self.per, self.accs, self.filtered, self.extras, self.reversals = {}, {}, {}, [], {}
        self.extra = {}  # per strip, the filtered extras of each period that has its neighbours
        self.recorded = 0

    def add(self, rec) -> None:
        self.recorded += 1
        for strip, (peaks, ax, ay) in self.stepper.period_peaks(rec).items():
            s1 = peaks.pop(orbits.AXIAL)
            if strip not in self.reversals:
                self.reversals[strip] = ReversalStream(s1.shape[1])
            self.reversals[strip].add(s1, self.recorded - 1)
            bound = peaks.pop(orbits.NODE_PEAKS)
            self.per.setdefault(strip, []).append(peaks)
            acc = self.accs.setdefault(strip, [])
            acc.append((ax, ay, bound))
            if len(acc) == 3:
                self.filtered.setdefault(strip, []).append(
                    orbits.filtered_peak_g(*acc, self.settings, self.stepper.period))
                self.extra.setdefault(strip, []).append(
                    orbits.filtered_extras(*acc, self.settings, self.stepper.period, self.stepper.panel))
                acc.pop(0)
        self.extras.append(self.stepper.period_extras(rec))

    @property
    def length(self) -> int:
        """Periods with every per-period figure."""
        return max(self.recorded - 2, 0)

    def matrix(self) -> tuple[list, np.ndarray]:
        """``(rows, values)``: ``rows`` the ``(strip, key)`` of each series, ``values`` their ``(series, length)``
        array over the aligned periods (the second recorded to the last but one)."""
        n = self.length
        rows, vals = [], []
        for strip in self.per:
            for key in figure_keys(self.per[strip][0]):
                rows.append((strip, key))
                vals.append([p[key] for p in self.per[strip][1:1 + n]])
            rows.append((strip, "max_acceleration_g"))
            vals.append(self.filtered[strip][:n])
        for strip in self.per:  # after every core series: the extras (orbits.FILTERED_EXTRAS)
            for key in orbits.FILTERED_EXTRAS:
                rows.append((strip, key))
                vals.append([e[key] for e in self.extra[strip][:n]])
        return rows, np.asarray(vals, float)

    def statistics(self) -> dict:
        """The run-in cut (the largest MSER-5 cut over the series), the window's statistics after it and
        whether it is stationary (every series' halves agree; :mod:`flipflow_opt.panel.statistics`). The cut and
        the test take the core series; the extras (:data:`flipflow_opt.panel.orbits.FILTERED_EXTRAS`) get their
        statistics after the same cut."""
        rows, vals = self.matrix()
        core = np.array([key not in orbits.FILTERED_EXTRAS for _, key in rows])
        cut = max(statistics.mser_truncation(v) for v in vals[core])
        post = vals[:, cut:]
        seed = self.settings.bootstrap_seed
        q = statistics.quantile_intervals(post[core], self.settings.window_percentile, seed=seed)
        qx = statistics.quantile_intervals(post[~core], self.settings.window_percentile, seed=seed)
        stationary = post.shape[1] >= MIN_WINDOW // 2 and bool(
            np.all(statistics.halves_agree(post[core], self.settings.window_percentile, seed=seed,
                                           rel_floor=0.25 * self.settings.ci_half_width)))
        fields = ("value", "mean", "window_max", "ci_low", "ci_high", "half_width")
        per_row = {r: {f: float(q[f][i]) for f in fields} for i, r in enumerate(r for r, c in zip(rows, core) if c)}
        per_row.update({r: {f: float(qx[f][i]) for f in fields}
                        for i, r in enumerate(r for r, c in zip(rows, core) if not c)})
        ruled = [v["half_width"] for (_, key), v in per_row.items() if key in self.settings.ci_figures]
        return {"stationary": stationary, "cut": cut, "recorded": self.length, "block": int(q["block"].max()),
                "half_width": float(np.max(ruled)), "rows": per_row}

    def figures(self, stats) -> dict:
        """The window's entries of :func:`window`: ``stationary``, ``half_width`` (the largest relative
        half-width over the figures), ``run_in_periods`` (MSER's cut, in periods of the window), ``periods``
        (the periods the statistics are over), ``block``, and per strip ``statistics`` (``{key: {value, mean,
        window_max, ci_low, ci_high, half_width}}``), ``summary`` (the headline values), ``per_period``,
        ``per_period_acceleration_g``; ``extras`` (the stepper's per-period extras over the same periods)."""
        n = self.length
        out = {"recorded_periods": self.recorded, "per_period": self.per, "per_period_acceleration_g": self.filtered}
        if stats is None:
            return {**out, "stationary": False, "half_width": math.inf, "run_in_periods": 0, "periods": 0,
                    "block": None, "statistics": {}, "summary": {}, "extras": []}
        by_strip = {}
        for (strip, key), v in stats["rows"].items():
            by_strip.setdefault(strip, {})[key] = v
        summary = {s: {k: v["value"] for k, v in d.items()} for s, d in by_strip.items()}
        # the fatigue count over the recorded periods after the cut (open: the residue as half cycles)
        first = 1 + stats["cut"]
        duration = (self.recorded - first) * self.stepper.period
        for strip, stream in self.reversals.items():
            summary[strip].update(fatigue_figures(self.stepper.panel, stream.columns(first), duration, closed=False))
        return {**out, "stationary": stats["stationary"], "half_width": stats["half_width"],
                "run_in_periods": stats["cut"], "periods": n - stats["cut"], "block": stats["block"],
                "statistics": by_strip, "summary": summary, "extras": self.extras[1 + stats["cut"]:1 + n]}


__all__ = ["MIN_WINDOW", "STATIONARY", "Outcome", "Stepper", "WindowSeries", "figure_statistics", "orbit_means",
           "run_to_steady_state", "search_cycles", "settled", "strip_summary", "window", "window_info"]
