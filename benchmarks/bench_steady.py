"""Benchmark of the vectorised steady response (Tang 2020, eq 21) against numpy.linalg.solve.

Three ways of getting the complex amplitudes X1, X2 in x and y of the Table 2 body driven by an
eccentric exciter (m0e = 0.02 kg·m) over ``--n`` frequencies:

(a) ``steady_response(body, f, exciter)``: closed-form Cramer's rule, vectorised (the product path);
(b) baseline: the stacked complex (n, 2, 2) systems and right-hand sides, one batched
    ``numpy.linalg.solve`` call per direction (building the matrices is part of the timing);
(c) a Python loop calling ``numpy.linalg.solve`` on each 2×2 system (``--n-loop`` frequencies, the
    time per frequency scaled to ``--n``).

The three must agree to 1e-9 (largest per-frequency relative difference ‖X − X_ref‖/‖X_ref‖ over the
vector (X1, X2), both directions); the script exits with 1 otherwise.

    python benchmarks/bench_steady.py [--n 100000] [--n-loop 5000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from _common import best_of, machine_info

from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.steady import steady_response

TOL = 1e-9
TARGET_BATCHED = 3.0  # batched solve / vectorised


def _systems(body, f, exciter, d):
    """Complex matrices (n, 2, 2) and right-hand sides (n, 2) of eq (21) in direction ``d``."""
    w2 = (2.0 * np.pi * f) ** 2
    k1 = body.isolation_spring(d).complex_stiffness(f)
    k2 = body.shear_spring(d).complex_stiffness(f)
    force = exciter.force_amplitude(f) * (1.0 if d == "x" else -1j)
    a = np.empty(f.shape + (2, 2), dtype=complex)
    a[:, 0, 0] = k1 + k2 - body.m1 * w2
    a[:, 0, 1] = a[:, 1, 0] = -k2
    a[:, 1, 1] = k2 - body.m2 * w2
    rhs = np.zeros(f.shape + (2,), dtype=complex)
    rhs[:, 0] = force
    return a, rhs


def as_arrays(r) -> dict:
    """``{"x": (n, 2), "y": (n, 2)}`` complex amplitudes of a :class:`SteadyResponse`."""
    return {"x": np.stack([r.x1, r.x2], axis=-1), "y": np.stack([r.y1, r.y2], axis=-1)}


def batched_solve(body, f, exciter):
    out = {}
    for d in ("x", "y"):
        a, rhs = _systems(body, f, exciter, d)
        out[d] = np.linalg.solve(a, rhs[..., None])[..., 0]
    return out


def loop_solve(body, f, exciter):
    out = {}
    for d in ("x", "y"):
        w2 = (2.0 * np.pi * f) ** 2
        k1 = body.isolation_spring(d).complex_stiffness(f)
        k2 = body.shear_spring(d).complex_stiffness(f)
        force = exciter.force_amplitude(f) * (1.0 if d == "x" else -1j)
        res = np.empty(f.shape + (2,), dtype=complex)
        for i in range(f.size):
            a = np.array([[k1[i] + k2[i] - body.m1 * w2[i], -k2[i]], [-k2[i], k2[i] - body.m2 * w2[i]]])
            res[i] = np.linalg.solve(a, np.array([force[i], 0.0]))
        out[d] = res
    return out


def max_rel_diff(a: dict, ref: dict) -> float:
    """Largest per-frequency ‖X − X_ref‖/‖X_ref‖ over both directions."""
    return max(float(np.max(np.linalg.norm(a[d] - ref[d], axis=-1) / np.linalg.norm(ref[d], axis=-1)))
               for d in ("x", "y"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100_000, help="frequencies for (a) and (b)")
    ap.add_argument("--n-loop", type=int, default=5_000, help="frequencies for the Python loop (c)")
    ap.add_argument("--repeats", type=int, default=7, help="best of N for (a) and (b)")
    ap.add_argument("--loop-repeats", type=int, default=3, help="best of N for (c)")
    ap.add_argument("--f-min", type=float, default=0.1, help="lowest frequency [Hz]")
    ap.add_argument("--f-max", type=float, default=30.0, help="highest frequency [Hz]")
    args = ap.parse_args(argv)

    print(machine_info())
    body, exciter = ScreenBody.from_paper(), Exciter.eccentric(0.02)
    f = np.linspace(args.f_min, args.f_max, args.n)
    f_loop = np.linspace(args.f_min, args.f_max, args.n_loop)
    print(f"\nsteady response, Table 2 body, m0e = 0.02 kg·m, x and y, "
          f"{args.n} frequencies in [{args.f_min}, {args.f_max}] Hz (loop: {args.n_loop})")

    steady_response(body, f, exciter), batched_solve(body, f, exciter)  # warm-up
    t_vec, r_vec = best_of(lambda: steady_response(body, f, exciter), args.repeats)
    r_vec = as_arrays(r_vec)
    t_bat, r_bat = best_of(lambda: batched_solve(body, f, exciter), args.repeats)
    t_loop_raw, r_loop = best_of(lambda: loop_solve(body, f_loop, exciter), args.loop_repeats)
    t_loop = t_loop_raw / args.n_loop * args.n

    d_bat = max_rel_diff(r_bat, r_vec)
    d_loop = max_rel_diff(r_loop, as_arrays(steady_response(body, f_loop, exciter)))
    rows = [("(a) steady_response (vectorised)", t_vec, f"best of {args.repeats}"),
            ("(b) batched numpy.linalg.solve", t_bat, f"best of {args.repeats}"),
            ("(c) per-frequency loop of solve", t_loop,
             f"best of {args.loop_repeats}, {t_loop_raw * 1e3:.1f} ms for {args.n_loop} scaled")]
    print(f"\n{'method':36s} {'time/call [ms]':>15s}  {'per freq [µs]':>13s}")
    for name, t, note in rows:
        print(f"{name:36s} {t * 1e3:15.3f}  {t / args.n * 1e6:13.4f}  ({note})")
    ratio_bat, ratio_loop = t_bat / t_vec, t_loop / t_vec
    ok_target = ratio_bat >= TARGET_BATCHED
    print(f"\nspeed-up batched solve / vectorised : {ratio_bat:8.2f}x  "
          f"(target >= {TARGET_BATCHED:g}x: {'met' if ok_target else 'NOT met'})")
    print(f"speed-up loop / vectorised          : {ratio_loop:8.1f}x")
    print(f"max relative difference (b) vs (a)  : {d_bat:.2e}")
    print(f"max relative difference (c) vs (a)  : {d_loop:.2e}  (tolerance {TOL:g})")
    if max(d_bat, d_loop) > TOL:
        print("FAIL: the methods disagree", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
