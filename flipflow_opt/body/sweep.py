"""Start-up and shut-down sweeps of the screen body, integrated by CasADi (Tang 2020, sect. II.A, III).

States: ``x1, x2, y1, y2`` [m], their velocities [m/s], the damper elongations ``q_i`` [m] of the
Maxwell cells of the x shear spring (Generalized Maxwell form of a fractional spring; none for
Kelvin–Voigt) and the exciter phase ``θ = ∫ω dt`` [rad]. Equations: eq (2) in x with the shear force

    f = K_static·u + r2x·u̇ + Σ k_i·(u − q_i),   r_i·q̇_i = k_i·(u − q_i),   u = x1 − x2,

(``r2x = 0`` with cells, ``k_i = ∅`` for Kelvin–Voigt) and eq (21) in y. Exciter forces:
``Fx = m0e(ω² cos θ + ω̇ sin θ) + F cos θ``, ``Fy = m0e(ω² sin θ − ω̇ cos θ) + F sin θ`` (one of
``m0e``, ``F`` is zero).

The integrator is built once per model structure (number of cells, profile kind, number of output
samples, tolerances) with time normalised to ``[0, 1]``, so all numeric parameters — masses, springs,
exciter, profile and duration — are inputs of the same CasADi graph and a new design reuses it. (A new
duration at the same sample rate changes the number of output samples and so builds, and caches, one
more integrator.)
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from flipflow_opt._validation import ParameterError, check_positive
from flipflow_opt.body.params import Exciter, ScreenBody
from flipflow_opt.body.profiles import PROFILES
from flipflow_opt.body.springs import GeneralizedMaxwellSpring
from flipflow_opt.body.steady import G0, steady_response

_N_BASE = 9  # x1 x2 vx1 vx2 y1 y2 vy1 vy2 theta
_P_NAMES = ("m1", "m2", "k1x", "r1x", "k2x", "r2x", "k1y", "r1y", "k2y", "r2y", "m0e", "F",
            "prof0", "prof1", "prof2", "T")


def _build_rhs(n_cells: int, profile_kind: str):
    """CasADi function ``rhs(t [s], x, p) -> ẋ`` of the sweep model."""
    import casadi as cs

    t = cs.SX.sym("t")
    x = cs.SX.sym("x", _N_BASE + n_cells)
    p = cs.SX.sym("p", len(_P_NAMES) + 2 * n_cells)
    P = {n: p[i] for i, n in enumerate(_P_NAMES)}
    k_i = p[len(_P_NAMES): len(_P_NAMES) + n_cells]
    tau_i = p[len(_P_NAMES) + n_cells:]
    x1, x2, vx1, vx2, y1, y2, vy1, vy2, th = (x[i] for i in range(_N_BASE))
    q = x[_N_BASE:]
    w, wdot = PROFILES[profile_kind].expression(t, (P["prof0"], P["prof1"], P["prof2"]))
    c, s = cs.cos(th), cs.sin(th)
    fx = P["m0e"] * (w**2 * c + wdot * s) + P["F"] * c
    fy = P["m0e"] * (w**2 * s - wdot * c) + P["F"] * s
    u, ud = x1 - x2, vx1 - vx2
    fs = P["k2x"] * u + P["r2x"] * ud
    qdot = cs.SX(0, 1)
    if n_cells:
        fs = fs + cs.sum1(k_i * (u - q))
        qdot = (u - q) / tau_i
    fsy = P["k2y"] * (y1 - y2) + P["r2y"] * (vy1 - vy2)
    ax1 = (fx - P["k1x"] * x1 - P["r1x"] * vx1 - fs) / P["m1"]
    ax2 = fs / P["m2"]
    ay1 = (fy - P["k1y"] * y1 - P["r1y"] * vy1 - fsy) / P["m1"]
    ay2 = fsy / P["m2"]
    xdot = cs.vertcat(vx1, vx2, ax1, ax2, vy1, vy2, ay1, ay2, w, qdot)
    return cs.Function("sweep_rhs", [t, x, p], [xdot, w], ["t", "x", "p"], ["xdot", "omega"])


@functools.lru_cache(maxsize=32)
def sweep_model(n_cells: int, profile_kind: str, n_out: int, rtol: float = 1e-8, atol: float = 1e-10):
    """Build (once, cached) the CasADi integrator and helper functions of one model structure.

    Returns ``(integrator, rhs, rhs_map)``: the CVODES integrator over normalised time with ``n_out``
    outputs, the right-hand side ``rhs(t, x, p)`` and its map over ``n_out`` samples.
    """
    import casadi as cs

    if profile_kind not in PROFILES:
        raise ParameterError("profile", profile_kind, f"one of {sorted(PROFILES)}")
    rhs = _build_rhs(n_cells, profile_kind)
    tau = cs.SX.sym("tau")
    x = cs.SX.sym("x", rhs.size1_in(1))
    p = cs.SX.sym("p", rhs.size1_in(2))
    T = p[_P_NAMES.index("T")]
    xdot = rhs(T * tau, x, p)[0]
    dae = {"t": tau, "x": x, "p": p, "ode": T * xdot}
    grid = np.linspace(0.0, 1.0, n_out)
    opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 1_000_000}
    integ = cs.integrator("sweep", "cvodes", dae, 0.0, grid[1:], opts)
    return integ, rhs, rhs.map(n_out)


def frame_values(body: ScreenBody, exciter: Exciter) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(values, k_i, tau_i)``: the frames' twelve numbers ``m1, m2, k1x, r1x, k2x, r2x, k1y, r1y, k2y, r2y, m0e,
    F`` and the x shear spring's Maxwell cells (stiffness [N/m], relaxation time [s]; empty for a Kelvin–Voigt
    spring). With cells, ``k2x`` is the static stiffness and there is no viscous ``r2x``. Shared by the CasADi
    sweep and the explicit frame stepping (:mod:`flipflow_opt.body.stepping`)."""
    if body.shear_x is not None:
        cells: GeneralizedMaxwellSpring = body.shear_spring("x").maxwell_cells()
        k2s, r2 = cells.static_stiffness, 0.0
        k_i, tau_i = np.asarray(cells.k_i, float), np.asarray(cells.tau_i, float)
    else:
        k2s, r2, k_i, tau_i = body.k2x, body.r2x, np.zeros(0), np.zeros(0)
    values = np.array([body.m1, body.m2, body.k1x, body.r1x, k2s, r2, body.k1y, body.r1y, body.k2y, body.r2y,
                       exciter.m0e or 0.0, exciter.force_n or 0.0], dtype=float)
    return values, k_i, tau_i


def sweep_parameters(body: ScreenBody, exciter: Exciter, profile, duration_s: float):
    """Numeric ``(p, n_cells)`` of the sweep graph for a body, exciter, profile and duration [s]."""
    values, k_i, tau_i = frame_values(body, exciter)
    base = np.concatenate([values, np.asarray([*profile.params, duration_s], dtype=float)])
    return np.concatenate([base, k_i, tau_i]), len(k_i)


def _steady_initial_state(body, exciter, profile, n_cells, p):
    f0 = profile.f_initial_hz
    x0 = np.zeros(_N_BASE + n_cells)
    if f0 <= 0:
        return x0
    r = steady_response(body, np.array([f0]), exciter)
    w = 2 * np.pi * f0
    X = {k: getattr(r, k)[0] for k in ("x1", "x2", "y1", "y2")}
    x0[[0, 1, 4, 5]] = [X["x1"].real, X["x2"].real, X["y1"].real, X["y2"].real]
    x0[[2, 3, 6, 7]] = [(1j * w * X[k]).real for k in ("x1", "x2", "y1", "y2")]
    if n_cells:
        tau_i = p[len(_P_NAMES) + n_cells:]
        U = X["x1"] - X["x2"]
        x0[_N_BASE:] = (U / (1 + 1j * w * tau_i)).real  # Q = k U/(k + iωr)
    return x0


def simulate_sweep(body: ScreenBody, exciter: Exciter, profile, *, duration_s: float | None = None,
                   sample_hz: float = 1000.0, initial: str = "rest", rtol: float = 1e-8,
                   atol: float = 1e-10) -> pd.DataFrame:
    """Integrate a start-up or shut-down sweep and sample it like the rig (default 1 kHz).

    Parameters
    ----------
    body, exciter : ScreenBody, Exciter
    profile : LinearRamp, MotorRise or CoastDown
        Exciter speed profile ``ω(t)``.
    duration_s : float, optional
        Simulated time [s]; default the ramp time (linear ramp) or five time constants.
    sample_hz : float
        Output sampling rate [Hz].
    initial : {"rest", "steady"}
        Start at rest, or on the steady response at the profile's initial frequency (coast-down).
    rtol, atol : float
        CVODES tolerances.

    Returns
    -------
    pandas.DataFrame
        Columns ``t_s, freq_hz, theta_rad``, displacements ``x1_m, x2_m, y1_m, y2_m``, velocities
        ``vx1_m_s …``, accelerations ``ax1_m_s2 …`` and ``ax1_g …`` of both frames. ``df.attrs`` holds
        the inputs (``m0e``, ``force_n``, profile, duration, sample rate).
    """
    if getattr(profile, "kind", None) not in PROFILES or not isinstance(profile, PROFILES[profile.kind]):
        raise ParameterError("profile", profile,
                             f"a speed profile ({', '.join(c.__name__ for c in PROFILES.values())})")
    if duration_s is None:
        duration_s = getattr(profile, "ramp_s", None) or 5.0 * profile.time_constant_s
    check_positive("duration_s", duration_s)
    check_positive("sample_hz", sample_hz)
    if initial not in ("rest", "steady"):
        raise ParameterError("initial", initial, "'rest' or 'steady'")
    n_out = int(round(duration_s * sample_hz)) + 1
    if n_out < 3:
        raise ParameterError("duration_s", duration_s, f">= {2 / sample_hz} s at sample_hz = {sample_hz}")
    duration_s = (n_out - 1) / sample_hz
    p, n_cells = sweep_parameters(body, exciter, profile, duration_s)
    integ, _, rhs_map = sweep_model(n_cells, profile.kind, n_out, rtol, atol)
    x0 = (_steady_initial_state(body, exciter, profile, n_cells, p) if initial == "steady"
          else np.zeros(_N_BASE + n_cells))
    sol = integ(x0=x0, p=p)
    xs = np.hstack([x0[:, None], np.asarray(sol["xf"])])
    t = np.linspace(0.0, duration_s, n_out)
    xdot, w = (np.asarray(v) for v in rhs_map(t[None, :], xs, p[:, None]))  # one p column is broadcast
    if not np.all(np.isfinite(xs)):
        raise FloatingPointError("sweep integration produced non-finite states")
    df = pd.DataFrame({
        "t_s": t, "freq_hz": w.ravel() / (2 * np.pi), "theta_rad": xs[8],
        "x1_m": xs[0], "x2_m": xs[1], "y1_m": xs[4], "y2_m": xs[5],
        "vx1_m_s": xs[2], "vx2_m_s": xs[3], "vy1_m_s": xs[6], "vy2_m_s": xs[7],
        "ax1_m_s2": xdot[2], "ax2_m_s2": xdot[3], "ay1_m_s2": xdot[6], "ay2_m_s2": xdot[7],
    })
    for c in ("ax1", "ax2", "ay1", "ay2"):
        df[f"{c}_g"] = df[f"{c}_m_s2"] / G0
    df.attrs.update({"m0e": exciter.m0e, "force_n": exciter.force_n, "profile": repr(profile),
                     "duration_s": duration_s, "sample_hz": sample_hz, "n_cells": n_cells})
    return df
