"""Benchmark of one start-up sweep: CasADi CVODES (``simulate_sweep``) against scipy LSODA.

The sweep is the paper's 0–25 Hz linear ramp over 6 s (Tang 2020, sect. III) of the Table 2 body with
an eccentric exciter (m0e = 0.02 kg·m), sampled at 1 kHz, from rest, rtol = 1e-8 and atol = 1e-10.

- CasADi: ``simulate_sweep`` (integration plus post-processing into a DataFrame); the first call,
  which builds and caches the CVODES integrator, is reported separately, then best of ``--repeats``;
- scipy: ``solve_ivp(method="LSODA")`` on the SAME right-hand side, the CasADi Function
  ``rhs(t, x, p)`` returned by ``sweep_model``, wrapped to return a flat numpy array, with the same
  tolerances and ``t_eval`` on the same 1 kHz grid (no Jacobian given: LSODA uses finite differences).

``--fractional`` repeats both with a fractional x shear spring (C = 334, β = 0.5, Oustaloup cells).

    python benchmarks/bench_sweep.py [--repeats 3] [--lsoda-repeats 3] [--fractional]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _common import best_of, machine_info

from flipflow_opt.body.params import Exciter, FractionalShearParams, ScreenBody
from flipflow_opt.body.profiles import LinearRamp
from flipflow_opt.body.sweep import simulate_sweep, sweep_model, sweep_parameters

RTOL, ATOL = 1e-8, 1e-10
TARGET = 10.0  # LSODA / CasADi
COLS = {"x1": 0, "x2": 1, "y1": 4, "y2": 5}  # state index of each displacement


def lsoda_sweep(body, exciter, profile, duration_s, sample_hz):
    """``(solution, number of rhs calls)`` of solve_ivp LSODA on the CasADi rhs of the sweep."""
    from scipy.integrate import solve_ivp

    n_out = int(round(duration_s * sample_hz)) + 1
    p, n_cells = sweep_parameters(body, exciter, profile, duration_s)
    _, rhs, _ = sweep_model(n_cells, profile.kind, n_out, RTOL, ATOL)

    def fun(t, x):
        return np.asarray(rhs(t, x, p)[0]).ravel()

    t_eval = np.linspace(0.0, duration_s, n_out)
    x0 = np.zeros(rhs.size1_in(1))
    sol = solve_ivp(fun, (0.0, duration_s), x0, method="LSODA", t_eval=t_eval, rtol=RTOL, atol=ATOL)
    if not sol.success:
        raise RuntimeError(f"LSODA failed: {sol.message}")
    return sol


def run_case(label, body, args) -> float:
    """Time both integrators on one body; print the figures; return the ratio LSODA / CasADi."""
    exciter, profile = Exciter.eccentric(0.02), LinearRamp(0.0, 25.0, 6.0)
    dur, hz = profile.ramp_s, args.sample_hz

    def casadi_run():
        return simulate_sweep(body, exciter, profile, duration_s=dur, sample_hz=hz, rtol=RTOL, atol=ATOL)

    t_first, _ = best_of(casadi_run, 1)  # builds and caches the integrator
    t_cas, df = best_of(casadi_run, args.repeats)
    t_lsoda, sol = best_of(lambda: lsoda_sweep(body, exciter, profile, dur, hz), args.lsoda_repeats)

    diffs = {k: float(np.max(np.abs(df[f"{k}_m"].to_numpy() - sol.y[i]))) for k, i in COLS.items()}
    amp = max(float(np.max(np.abs(df[f"{k}_m"]))) for k in COLS)
    ratio = t_lsoda / t_cas
    print(f"\n== {label}: {len(df)} samples, {len(df.columns)} columns, "
          f"{sol.y.shape[0]} states, LSODA rhs calls {sol.nfev}")
    print(f"CasADi CVODES first call (incl. build) : {t_first * 1e3:10.1f} ms")
    print(f"CasADi CVODES simulate_sweep           : {t_cas * 1e3:10.1f} ms  (best of {args.repeats})")
    print(f"scipy solve_ivp LSODA, same rhs        : {t_lsoda * 1e3:10.1f} ms  (best of {args.lsoda_repeats})")
    print(f"ratio LSODA / CasADi                   : {ratio:10.1f}x  "
          f"(target >= {TARGET:g}x: {'met' if ratio >= TARGET else 'NOT met'})")
    print(f"ratio first call / warm CasADi call    : {t_first / t_cas:10.1f}x")
    print("max |CasADi - LSODA| [m]               : "
          + ", ".join(f"{k} {v:.2e}" for k, v in diffs.items()))
    print(f"max amplitude [m] / largest rel. diff. : {amp:.3e} / {max(diffs.values()) / amp:.2e}")
    return ratio


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3, help="best of N for the warm CasADi call")
    ap.add_argument("--lsoda-repeats", type=int, default=3, help="best of N for LSODA")
    ap.add_argument("--sample-hz", type=float, default=1000.0, help="output sampling rate [Hz]")
    ap.add_argument("--fractional", action="store_true",
                    help="also run a fractional x shear spring (C = 334, beta = 0.5)")
    args = ap.parse_args(argv)

    print(machine_info())
    print(f"\nstart-up sweep LinearRamp(0, 25, 6), Table 2 body, m0e = 0.02 kg·m, "
          f"{args.sample_hz:g} Hz output, rtol {RTOL:g}, atol {ATOL:g}")
    run_case("Kelvin–Voigt body", ScreenBody.from_paper(), args)
    if args.fractional:
        body = ScreenBody.from_paper(shear_x=FractionalShearParams(C=334.0, beta=0.5))
        run_case("fractional x shear spring (C = 334, beta = 0.5)", body, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
