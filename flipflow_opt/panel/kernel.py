"""Compiled inner loops of the panel strip (numba): internal forces, stable step, explicit stepping.

Per unit width, nodes ``0..N`` with positions ``(x, y)``; element ``e`` joins nodes ``e`` and ``e + 1``
(reference length ``l0``). Forces on the nodes:

- membrane: ``N_e = t·(P(λ_e) + E0·τ·λ̇_e)`` along the element, ``λ = l/l0`` (Kelvin–Voigt viscosity
  ``τ = η/ω_ref``);
- bending (discrete elastica): turning angle ``θ_j`` at node j between neighbouring element directions
  (at the clamps between the clamp direction ``phiL``/``phiR`` and the end element); energy
  ``Σ ½·k_j·θ_j²`` with ``k_j = D/l0`` inside and the clamp's end stiffness ``kL``/``kR`` at the ends
  (``2D/l0`` for a rigid clamp, less for a finite rotational stiffness in series, 0 for a pin); moments
  ``M_j = k_j·(θ_j + τ·θ̇_j)``;
- follower pressure ``p`` on the upper face: ``p·(dy, −dx)/2`` on each node of an element;
- self-weight ``m·g`` and a mass-proportional damping ``−c·m·(v − v_carrier)`` of the motion relative to
  the straight line between the ends.

Stable step: Gershgorin's theorem on ``M⁻¹K`` of the current tangent stiffness (membrane tangent,
geometric ``|N|/l`` and bending blocks) bounds ``ω_max``; with Kelvin–Voigt damping
``ζ = ω_max·τ/2`` the central-difference limit is ``dt = (2/ω_max)(√(1 + ζ²) − ζ)``.
"""

from __future__ import annotations

import math

import numpy as np

from flipflow_opt._jit import njit
from flipflow_opt.panel.contact import (  # noqa: F401 - the bed's rows and entries, re-exported for the callers
    BED_ACC_SIZE,
    BED_AIRBORNE,
    BED_CONTACT,
    BED_EJECT,
    BED_FN,
    BED_FT,
    BED_LAND,
    BED_LANDINGS,
    BED_LOSS,
    BED_MASS,
    BED_RESTITUTION,
    BED_ROWS,
    BED_THROW,
    BED_TIME,
    BED_VX,
    BED_VY,
    BED_Y,
    WORK_ROWS,
    bed_state,
    bed_velocity_change,
    contact_work,
)
from flipflow_opt.panel.implicit import (
    FACTOR_INFO,
    FACTORISATIONS,
    NBLK,
    NEND,
    lagged_velocity_change,
)
from flipflow_opt.panel.parameters import (
    BENDING,
    C01,
    C10,
    CARRIER,
    E_INITIAL,
    FORMULATION,
    GX,
    GY,
    IMEX,
    K_L,
    K_R,
    L0,
    LAG_TOL,
    MATERIAL_STATE,
    NODE_MASS,
    PHI_L,
    PHI_R,
    PRESSURE,
    TAU,
    THICKNESS,
)

# status codes of run_segment
OK, NONFINITE, DIVERGED, COLLAPSED, UNSTABLE_FORCED, TOO_MANY_STEPS = 0, 1, 2, 3, 4, 5
STATUS_TEXT = {
    OK: "ok",
    NONFINITE: "non-finite state",
    DIVERGED: "diverged (displacement beyond the divergence limit)",
    COLLAPSED: "element collapsed (stretch below 0.05)",
    UNSTABLE_FORCED: "forced time step above the stable limit",
    TOO_MANY_STEPS: "time step fell below 1/1024 of the base step, or the record capacity was exceeded",
}
#: entries of a run's state vector (:func:`run_segment`; :func:`flipflow_opt.deck.kernel.run_coupled`): the time
#: [s], the previous step [s] (the velocities are the half-step ones), the step's halvings, the smallest stable
#: step met [s] and the IMEX factorisations
TIME, DT_PREV, HALVINGS, MIN_STABLE_DT, FACTORISED = 0, 1, 2, 3, 4
RUN_STATE_SIZE = 5


def run_state(t0: float = 0.0, dt_prev: float = 0.0) -> np.ndarray:
    """A run's state vector at time ``t0`` [s] with the previous step ``dt_prev`` [s] (0: the first step is a half
    step), no halvings, no stable step met yet and no factorisations."""
    state = np.zeros(RUN_STATE_SIZE)
    state[TIME] = t0
    state[DT_PREV] = dt_prev
    state[MIN_STABLE_DT] = np.inf
    return state


@njit
def _wrap(a):
    while a > math.pi:
        a -= 2.0 * math.pi
    while a < -math.pi:
        a += 2.0 * math.pi
    return a


@njit
def _stress(lam, c10, c01, state):
    """Nominal stress P(λ) and tangent dP/dλ [Pa]."""
    if state == 0:
        k = 2.0 * (c10 + c01)
        il2 = 1.0 / (lam * lam)
        return k * (lam - il2 / lam), k * (1.0 + 3.0 * il2 * il2)
    il = 1.0 / lam
    return (2.0 * c10 * (lam - il * il) + 2.0 * c01 * (1.0 - il * il * il),
            2.0 * c10 * (1.0 + 2.0 * il * il * il) + 6.0 * c01 * il * il * il * il)




def work_buffers(n_nodes):
    """Scratch arrays of :func:`forces` (allocated once per run, not per step)."""
    return np.zeros((7, n_nodes))


@njit
def forces(x, y, vx, vy, fx, fy, prm, want_dt, work):
    """Nodal forces (all nodes) into ``fx, fy``; returns ``(stable step or 0, min element length)``.

    ``prm`` = (l0, mass, D, tau, c_carrier, c10, c01, state, t, E0, p, gx, gy, phiL, phiR, kL, kR[,
    formulation]); ``work`` = :func:`work_buffers`. The carrier velocity is the straight-line interpolation
    of the end velocities ``v[0], v[n]``. The stable step of the IMEX formulation is the membrane's
    ``2/ω_max`` alone (bending and viscosity are implicit there).
    """
    n = x.size - 1
    l0, mass, D, tau, ccar = prm[L0], prm[NODE_MASS], prm[BENDING], prm[TAU], prm[CARRIER]
    c10, c01, state, t, E0 = prm[C10], prm[C01], int(prm[MATERIAL_STATE]), prm[THICKNESS], prm[E_INITIAL]
    p, gx, gy, phiL, phiR = prm[PRESSURE], prm[GX], prm[GY], prm[PHI_L], prm[PHI_R]
    cm = ccar * mass
    for i in range(n + 1):
        sfr = i / n
        vcx = vx[0] + (vx[n] - vx[0]) * sfr
        vcy = vy[0] + (vy[n] - vy[0]) * sfr
        fx[i] = mass * gx - cm * (vx[i] - vcx)
        fy[i] = mass * gy - cm * (vy[i] - vcy)
    # per-element quantities kept for bending and the step bound
    phi = work[0]
    phid = work[1]
    ll = work[2]
    bnd = work[3]
    mom = work[4]
    bndc = work[5]
    bndm = work[6]
    imex = prm.size > FORMULATION and prm[FORMULATION] == IMEX
    lmin = 1e300
    if want_dt:
        for i in range(n + 1):
            bnd[i] = 0.0
            bndc[i] = 0.0
            bndm[i] = 0.0
    for e in range(n):
        dx = x[e + 1] - x[e]
        dy = y[e + 1] - y[e]
        le = math.sqrt(dx * dx + dy * dy)
        ll[e] = le
        if le < lmin:
            lmin = le
        ex = dx / le
        ey = dy / le
        dvx = vx[e + 1] - vx[e]
        dvy = vy[e + 1] - vy[e]
        lam = le / l0
        ps, tang = _stress(lam, c10, c01, state)
        lamd = (dvx * ex + dvy * ey) / l0
        nf = t * (ps + E0 * tau * lamd)
        fx[e] += nf * ex
        fy[e] += nf * ey
        fx[e + 1] -= nf * ex
        fy[e + 1] -= nf * ey
        # pressure on the upper face, normal (dy, -dx)
        hx = 0.5 * p * dy
        hy = -0.5 * p * dx
        fx[e] += hx
        fy[e] += hy
        fx[e + 1] += hx
        fy[e + 1] += hy
        phi[e] = math.atan2(dy, dx)
        phid[e] = (ex * dvy - ey * dvx) / le
        if want_dt:
            kax = tang * t / l0
            kgeo = abs(t * ps) / le
            b = kax if kax > kgeo else kgeo
            bnd[e] += 2.0 * b
            bnd[e + 1] += 2.0 * b
            bndm[e] += 2.0 * b
            bndm[e + 1] += 2.0 * b
            kvis = E0 * t / l0
            bndc[e] += 2.0 * kvis
            bndc[e + 1] += 2.0 * kvis
    if D > 0.0:
        # moments at nodes 0..n
        for j in range(n + 1):
            if j == 0:
                th = _wrap(phi[0] - phiL)
                thd = phid[0]
                kj = prm[K_L]
            elif j == n:
                th = _wrap(phiR - phi[n - 1])
                thd = -phid[n - 1]
                kj = prm[K_R]
            else:
                th = _wrap(phi[j] - phi[j - 1])
                thd = phid[j] - phid[j - 1]
                kj = D / l0
            mom[j] = kj * (th + tau * thd)
            if want_dt:
                if j == 0:
                    lm = ll[0]
                    bnd[1] += 2.0 * kj / (lm * lm)
                    bndc[1] += 2.0 * kj / (lm * lm)
                elif j == n:
                    lm = ll[n - 1]
                    bnd[n - 1] += 2.0 * kj / (lm * lm)
                    bndc[n - 1] += 2.0 * kj / (lm * lm)
                else:
                    lm = ll[j - 1] if ll[j - 1] < ll[j] else ll[j]
                    s = kj / (lm * lm)
                    bnd[j] += 8.0 * s
                    bnd[j - 1] += 4.0 * s
                    bnd[j + 1] += 4.0 * s
                    bndc[j] += 8.0 * s
                    bndc[j - 1] += 4.0 * s
                    bndc[j + 1] += 4.0 * s
        for e in range(n):
            g = mom[e] - mom[e + 1]
            le = ll[e]
            ex = (x[e + 1] - x[e]) / le
            ey = (y[e + 1] - y[e]) / le
            # F = -g * dphi/dx ; dphi/dx_{e+1} = (-ey, ex)/le, dphi/dx_e = (ey, -ex)/le
            fx[e + 1] += g * ey / le
            fy[e + 1] -= g * ex / le
            fx[e] -= g * ey / le
            fy[e] += g * ex / le
    if not want_dt:
        return 0.0, lmin
    wmax2 = 0.0
    cmax = 0.0
    if imex:
        for i in range(1, n):
            if bndm[i] > wmax2 or bndm[i] != bndm[i]:
                wmax2 = bndm[i]
        if not (wmax2 > 0.0):
            return 0.0, lmin
        return 2.0 / math.sqrt(wmax2 / mass), lmin
    for i in range(1, n):
        if bnd[i] > wmax2 or bnd[i] != bnd[i]:
            wmax2 = bnd[i]
        if bndc[i] > cmax:
            cmax = bndc[i]
    if not (wmax2 > 0.0):
        return 0.0, lmin
    w = math.sqrt(wmax2 / mass)
    zeta = 0.5 * tau * cmax / mass / w
    return (2.0 / w) * (math.sqrt(1.0 + zeta * zeta) - zeta), lmin


#: Taylor coefficients ``(−1)^k/(2k + 1)`` of ``atan(z)/z`` in ``z²``, k = 0..11
_T0, _T1, _T2, _T3, _T4, _T5, _T6, _T7, _T8, _T9, _T10, _T11 = [(-1.0) ** k / (2 * k + 1) for k in range(12)]


@njit
def _atan_series(z):
    """``atan(z)`` by its Taylor series to z²³ (truncation below 7e-19 relative for ``|z| ≤ 0.2``), unrolled
    so that a loop calling it vectorises."""
    w = z * z
    q = _T10 + w * _T11
    q = _T9 + w * q
    q = _T8 + w * q
    q = _T7 + w * q
    q = _T6 + w * q
    q = _T5 + w * q
    q = _T4 + w * q
    q = _T3 + w * q
    q = _T2 + w * q
    q = _T1 + w * q
    return z * (_T0 + w * q)


@njit
def _in_series_range(c, d):
    """Whether :func:`_turn` of ``(c, d)`` uses the series (``|atan2(c, d)| ≤ 0.39`` rad)."""
    return d > 0.0 and abs(c) <= 0.2 * (1.0 + d)


@njit
def _turn(c, d):
    """``atan2(c, d)`` for ``c, d`` the sine and cosine of an angle (the cross and dot products of two unit
    vectors): ``2·atan(c/(1 + d))`` by :func:`_atan_series` where ``|c/(1 + d)| ≤ 0.2`` (|angle| ≤ 0.39 rad),
    else ``math.atan2``."""
    if _in_series_range(c, d):
        return 2.0 * _atan_series(c / (1.0 + d))
    return math.atan2(c, d)


#: rows of :func:`imex_forces`'s geometry buffer: element direction (ex, ey), length (rows 0–2), turning
#: rate, moment, membrane bound, element force (x, y), inverse length
GEO_ROWS = 9


@njit
def _membrane(x, y, vx, vy, prm, geo, mooney_rivlin):
    """Per element of :func:`imex_forces`: direction, length, inverse length, turning rate, membrane bound and
    the membrane force ``N·e`` (rows 6–7 of ``geo``). One loop per material law, free of calls and branches
    on the law, so that it vectorises."""
    n = x.size - 1
    l0, tau, c10, c01, t, E0 = prm[L0], prm[TAU], prm[C10], prm[C01], prm[THICKNESS], prm[E_INITIAL]
    kvis = t * E0 * tau / l0
    il0 = 1.0 / l0
    k = 2.0 * (c10 + c01)
    for e in range(n):
        dx = x[e + 1] - x[e]
        dy = y[e + 1] - y[e]
        le = math.sqrt(dx * dx + dy * dy)
        il = 1.0 / le
        ex = dx * il
        ey = dy * il
        geo[0, e] = ex
        geo[1, e] = ey
        geo[2, e] = le
        geo[8, e] = il
        dvx = vx[e + 1] - vx[e]
        dvy = vy[e + 1] - vy[e]
        lam = le * il0
        if mooney_rivlin:  # loop-invariant: hoisted out of the loop by the compiler
            i1 = 1.0 / lam
            i3 = i1 * i1 * i1
            ps = 2.0 * c10 * (lam - i1 * i1) + 2.0 * c01 * (1.0 - i3)
            tang = 2.0 * c10 * (1.0 + 2.0 * i3) + 6.0 * c01 * i3 * i1
        else:  # neo-Hookean, as :func:`_stress`
            i2 = 1.0 / (lam * lam)
            ps = k * (lam - i2 / lam)
            tang = k * (1.0 + 3.0 * i2 * i2)
        nf = t * ps + kvis * (dvx * ex + dvy * ey)
        geo[6, e] = nf * ex
        geo[7, e] = nf * ey
        geo[3, e] = (ex * dvy - ey * dvx) * il
        kax = tang * t * il0
        kgeo = abs(t * ps) * il
        geo[5, e] = kax if kax > kgeo else kgeo


@njit
def _bending(prm, geo):
    """Moments ``M_j = k_j·(θ_j + τ·θ̇_j)`` at every node (row 4 of ``geo``) and their shear forces added to the
    element forces (rows 6–7). The interior turning angles come from the series in a loop that vectorises;
    the rare angles beyond its range are recomputed with ``math.atan2`` after it."""
    n = geo.shape[1] - 1
    l0, D, tau, phiL, phiR = prm[L0], prm[BENDING], prm[TAU], prm[PHI_L], prm[PHI_R]
    kin = D / l0
    beyond = 0
    for j in range(1, n):
        ax, ay, bx, by = geo[0, j - 1], geo[1, j - 1], geo[0, j], geo[1, j]
        c = ax * by - ay * bx
        d = ax * bx + ay * by
        beyond |= not _in_series_range(c, d)
        geo[4, j] = kin * (2.0 * _atan_series(c / (1.0 + d)) + tau * (geo[3, j] - geo[3, j - 1]))
    if beyond:
        for j in range(1, n):
            ax, ay, bx, by = geo[0, j - 1], geo[1, j - 1], geo[0, j], geo[1, j]
            c = ax * by - ay * bx
            d = ax * bx + ay * by
            if not _in_series_range(c, d):
                geo[4, j] = kin * (math.atan2(c, d) + tau * (geo[3, j] - geo[3, j - 1]))
    cl, sl = math.cos(phiL), math.sin(phiL)
    ex, ey = geo[0, 0], geo[1, 0]
    geo[4, 0] = prm[K_L] * (_turn(cl * ey - sl * ex, cl * ex + sl * ey) + tau * geo[3, 0])
    cr, sr = math.cos(phiR), math.sin(phiR)
    ex, ey = geo[0, n - 1], geo[1, n - 1]
    geo[4, n] = prm[K_R] * (_turn(ex * sr - ey * cr, ex * cr + ey * sr) - tau * geo[3, n - 1])
    for e in range(n):
        g = (geo[4, e] - geo[4, e + 1]) * geo[8, e]
        geo[6, e] -= g * geo[1, e]
        geo[7, e] += g * geo[0, e]


@njit
def imex_forces(x, y, vx, vy, fx, fy, prm, geo):
    """The forces of :func:`forces` (the same model, all nodes, into ``fx, fy``) for the IMEX step; returns
    ``(membrane stable step 2/ω_max, min element length)``.

    ``geo`` (shape ``(GEO_ROWS, n + 1)``) receives per element the direction ``ex, ey`` and length (rows 0–2,
    for :func:`flipflow_opt.panel.implicit.lagged_velocity_change`). The turning angles are
    ``atan2(e_{j−1} × e_j, e_{j−1}·e_j)`` (:func:`_turn`), equal to :func:`forces`' wrapped difference of
    element angles. Written as gathers (per element, then per node: no scatter-adds), so that the loops
    vectorise; the sums run in another order than :func:`forces`', equal to rounding."""
    n = x.size - 1
    mass, D, ccar, state = prm[NODE_MASS], prm[BENDING], prm[CARRIER], int(prm[MATERIAL_STATE])
    p, gx, gy = prm[PRESSURE], prm[GX], prm[GY]
    _membrane(x, y, vx, vy, prm, geo, state != 0)
    lmin = 1e300
    for e in range(n):
        if geo[2, e] < lmin:
            lmin = geo[2, e]
    if D > 0.0:
        _bending(prm, geo)
    else:
        geo[4, :] = 0.0
    # per node: weight, carrier damping (of the motion relative to the straight line between the ends), the
    # two elements' forces and half of each one's follower pressure p·(dy, −dx)/2
    cm = ccar * mass
    hp = 0.5 * p
    inv_n = 1.0 / n
    vx0 = vx[0]
    vy0 = vy[0]
    dvxn = vx[n] - vx0
    dvyn = vy[n] - vy0
    for i in range(1, n):
        s = i * inv_n
        fx[i] = (mass * gx - cm * (vx[i] - (vx0 + dvxn * s)) + (geo[6, i] - geo[6, i - 1])
                 + hp * (y[i + 1] - y[i - 1]))
        fy[i] = (mass * gy - cm * (vy[i] - (vy0 + dvyn * s)) + (geo[7, i] - geo[7, i - 1])
                 - hp * (x[i + 1] - x[i - 1]))
    fx[0] = mass * gx + geo[6, 0] + hp * (y[1] - y[0])
    fy[0] = mass * gy + geo[7, 0] - hp * (x[1] - x[0])
    fx[n] = mass * gx - geo[6, n - 1] + hp * (y[n] - y[n - 1])
    fy[n] = mass * gy - geo[7, n - 1] - hp * (x[n] - x[n - 1])
    wmax2 = 0.0
    for i in range(1, n):
        b = 2.0 * (geo[5, i - 1] + geo[5, i])
        if b > wmax2 or b != b:
            wmax2 = b
    if not (wmax2 > 0.0):
        return 0.0, lmin
    return 2.0 / math.sqrt(wmax2 / mass), lmin


@njit
def end_positions(t, mode, omega, fcoef, pc_t, pc_c, ramp_T, span, out):
    """Positions of the two ends at time t into out = (xL, yL, xR, yR)."""
    for j in range(4):
        out[j] = 0.0
    if mode == 0:
        for k in range(fcoef.shape[0]):
            ang = (k + 1) * omega * t
            c = math.cos(ang)
            s = math.sin(ang)
            for j in range(4):
                out[j] += fcoef[k, j, 0] * c - fcoef[k, j, 1] * s
    else:
        tt = t
        if tt < pc_t[0]:
            tt = pc_t[0]
        last = pc_t.size - 1
        if tt >= pc_t[last]:
            i = last - 1
            tt = pc_t[last]
        else:
            i = np.searchsorted(pc_t, tt, side="right") - 1
        h = tt - pc_t[i]
        for j in range(4):
            out[j] = ((pc_c[0, i, j] * h + pc_c[1, i, j]) * h + pc_c[2, i, j]) * h + pc_c[3, i, j]
    if ramp_T > 0.0 and t < ramp_T:
        r = 0.5 * (1.0 - math.cos(math.pi * t / ramp_T))
        for j in range(4):
            out[j] *= r
    out[2] += span


@njit
def halve_to_limit(dt, remaining, limit, state):
    """Halve the step ``dt`` (doubling the ``remaining`` steps, so the segment's end is still hit exactly) until it
    is within ``limit``; ``state[HALVINGS]`` counts the halvings. Returns ``(dt, remaining)``; the caller refuses a step
    below its floor."""
    while dt > limit:
        dt *= 0.5
        remaining *= 2
        state[HALVINGS] += 1
    return dt, remaining


@njit
def segment_start(state, t_end, dt_base):
    """``(t, dt_prev, steps)`` at the start of a segment to ``t_end`` [s] at the step ``dt_base`` [s], from the run
    state (:func:`run_state`)."""
    t = state[TIME]
    return t, state[DT_PREV], int(round((t_end - t) / dt_base))


@njit
def track_peaks(vx, vy, ax, ay, dt_prev, peak_a, peak_v):
    """The running per-node peaks of a strip's interior nodes over the steps: ``|a|²`` into ``peak_a`` and the
    squared speed at the step's time ``|v + a·dt_prev/2|²`` (``v`` the half-step velocity) into ``peak_v``."""
    n = vx.size - 1
    for i in range(1, n):
        a2 = ax[i] * ax[i] + ay[i] * ay[i]
        if a2 > peak_a[i]:
            peak_a[i] = a2
        svx = vx[i] + 0.5 * dt_prev * ax[i]
        svy = vy[i] + 0.5 * dt_prev * ay[i]
        v2 = svx * svx + svy * svy
        if v2 > peak_v[i]:
            peak_v[i] = v2


@njit
def sample_due(t, t_next, rec_dt):
    """Whether the step at ``t`` is the first at or after the next sample time ``t_next`` of a record every
    ``rec_dt``."""
    return t >= t_next - 1e-12 * rec_dt


@njit
def sample_strip(row, x, y, vx, vy, ax, ay, dt_prev, rec_x, rec_y, rec_vx, rec_vy, rec_ax, rec_ay):
    """Row ``row`` of a strip's record: every node's position, the interior nodes' accelerations and their
    velocities at the step's time (the end nodes' are the caller's: the prescribed or the beams' motion)."""
    n = x.size - 1
    for i in range(1, n):
        rec_x[row, i] = x[i]
        rec_y[row, i] = y[i]
        rec_ax[row, i] = ax[i]
        rec_ay[row, i] = ay[i]
        rec_vx[row, i] = vx[i] + 0.5 * dt_prev * ax[i]
        rec_vy[row, i] = vy[i] + 0.5 * dt_prev * ay[i]
    rec_x[row, 0] = x[0]
    rec_y[row, 0] = y[0]
    rec_x[row, n] = x[n]
    rec_y[row, n] = y[n]


@njit
def run_segment(x, y, vx, vy, state, t_end, dt_base, prm, mode, omega, fcoef, pc_t, pc_c, ramp_T, span,
                safety, forced, allow_unstable, xs, ys, div_limit, record, rec_dt, rec_t, rec_x, rec_y, rec_vx,
                rec_vy, rec_ax, rec_ay, peak_a, peak_v, bed, bed_prm, bed_acc):
    """Advance from ``state[TIME]`` to ``t_end`` with step ``dt_base``, halved whenever it exceeds
    ``safety × stable limit`` (so that ``t_end`` is hit exactly). ``state``: :func:`run_state` (the IMEX
    factorisations of the segment are added to its count); velocities are the half-step ones.

    With ``record``, the state is sampled at the first step at or after every multiple of ``rec_dt``
    from the segment start, and the per-node peaks of the raw acceleration and velocity magnitudes
    over every step are accumulated into ``peak_a, peak_v``.

    With a bed (``bed_prm[BED_MASS] > 0``): its state ``bed`` (:data:`BED_ROWS`) is advanced with the strip's step
    by :func:`flipflow_opt.panel.contact.bed_velocity_change`, and ``bed_acc`` (:data:`BED_ACC_SIZE`) accumulates.

    Returns ``(status, n_steps, n_recorded)``.
    """
    n = x.size - 1
    mass = prm[NODE_MASS]
    fx = np.empty(n + 1)
    fy = np.empty(n + 1)
    work = np.zeros((7, n + 1))
    endp = np.empty(4)
    lcollapse = 0.05 * prm[L0]
    imex = prm.size > FORMULATION and prm[FORMULATION] == IMEX
    acx = np.zeros(n + 1)  # the step's acceleration of the interior nodes
    acy = np.zeros(n + 1)
    blk = np.zeros((n + 1, NBLK))
    qx = np.zeros(n)
    qy = np.zeros(n)
    geo = np.zeros((GEO_ROWS, n + 1))
    ref = np.zeros((4, n))
    endc = np.zeros(NEND)
    lag_tol = prm[LAG_TOL] if imex and prm.size > LAG_TOL else 0.0
    dve_x = np.zeros(2)
    dve_y = np.zeros(2)
    t, dt_prev, remaining = segment_start(state, t_end, dt_base)
    dt = dt_base
    steps = nrec = 0
    cap = rec_t.size
    t_next_rec = t
    dev_limit = div_limit if div_limit < 1e300 else 1e300
    has_bed = bed_prm[BED_MASS] > 0.0
    cwk = contact_work(n + 1) if has_bed else np.zeros((WORK_ROWS, 1))
    while remaining > 0:
        if imex:
            dtc, lmin = imex_forces(x, y, vx, vy, fx, fy, prm, geo)
        else:
            dtc, lmin = forces(x, y, vx, vy, fx, fy, prm, True, work)
        if lmin < lcollapse:
            state[TIME] = t
            return COLLAPSED, steps, nrec
        if not (dtc > 0.0):
            state[TIME] = t
            return NONFINITE, steps, nrec
        if dtc < state[MIN_STABLE_DT]:
            state[MIN_STABLE_DT] = dtc
        if forced:
            if dt > dtc and not allow_unstable:
                state[TIME] = t
                state[DT_PREV] = dt_prev
                return UNSTABLE_FORCED, steps, nrec
        else:
            dt, remaining = halve_to_limit(dt, remaining, safety * dtc, state)
            if dt < dt_base / 1024.0:
                state[TIME] = t
                return TOO_MANY_STEPS, steps, nrec
        # synchronised velocity and acceleration at t for the record
        dth = 0.5 * (dt_prev + dt)
        t_new = t + dt
        end_positions(t_new, mode, omega, fcoef, pc_t, pc_c, ramp_T, span, endp)
        if imex:
            dve_x[0] = (endp[0] - x[0]) / dt - vx[0]
            dve_y[0] = (endp[1] - y[0]) / dt - vy[0]
            dve_x[1] = (endp[2] - x[n]) / dt - vx[n]
            dve_y[1] = (endp[3] - y[n]) / dt - vy[n]
        if has_bed:
            if not bed_velocity_change(x, y, vx, vy, fx, fy, prm, dth, dt, dve_x, dve_y, blk, qx, qy, acx, acy, geo,
                                       ref, endc, lag_tol, imex, mass, prm[GX], prm[GY], bed, bed_prm, bed_acc, cwk):
                state[TIME] = t
                return NONFINITE, steps, nrec
            for i in range(1, n):
                acx[i] /= dth
                acy[i] /= dth
        elif imex:
            if not lagged_velocity_change(x, y, fx, fy, prm, dth, dve_x, dve_y, blk, qx, qy, acx, acy, geo, ref, endc,
                                          lag_tol):
                state[TIME] = t
                return NONFINITE, steps, nrec
            for i in range(1, n):
                acx[i] /= dth
                acy[i] /= dth
        else:
            for i in range(1, n):
                acx[i] = fx[i] / mass
                acy[i] = fy[i] / mass
        if record:
            track_peaks(vx, vy, acx, acy, dt_prev, peak_a, peak_v)
            if sample_due(t, t_next_rec, rec_dt):
                if nrec >= cap:
                    state[TIME] = t
                    return TOO_MANY_STEPS, steps, nrec
                t_next_rec += rec_dt
                rec_t[nrec] = t
                sample_strip(nrec, x, y, vx, vy, acx, acy, dt_prev, rec_x, rec_y, rec_vx, rec_vy, rec_ax, rec_ay)
                nrec += 1
        beyond = 0  # a flag, not a running maximum: the loop vectorises
        for i in range(1, n):
            vx[i] += acx[i] * dth
            vy[i] += acy[i] * dth
            x[i] += dt * vx[i]
            y[i] += dt * vy[i]
            beyond |= not (abs(x[i] - xs[i]) + abs(y[i] - ys[i]) <= dev_limit)  # a NaN counts
        dev = 0.0
        if beyond:
            for i in range(1, n):
                d = abs(x[i] - xs[i]) + abs(y[i] - ys[i])
                if d > dev or d != d:  # a NaN sticks
                    dev = d
        vx[0] = (endp[0] - x[0]) / dt
        vy[0] = (endp[1] - y[0]) / dt
        vx[n] = (endp[2] - x[n]) / dt
        vy[n] = (endp[3] - y[n]) / dt
        x[0] = endp[0]
        y[0] = endp[1]
        x[n] = endp[2]
        y[n] = endp[3]
        steps += 1
        remaining -= 1
        dt_prev = dt
        t = t_new
        if not (dev == dev) or dev > 1e300:
            state[TIME] = t
            return NONFINITE, steps, nrec
        if dev > div_limit:
            state[TIME] = t
            return DIVERGED, steps, nrec
    state[TIME] = t_end
    state[DT_PREV] = dt_prev
    state[FACTORISED] += ref[FACTOR_INFO, FACTORISATIONS]
    return OK, steps, nrec


@njit
def relax(x, y, prm, max_steps, tol_force, safety):
    """Static equilibrium with fixed ends by dynamic relaxation with kinetic damping.

    Returns ``(steps, max_residual_force)``; ``x, y`` are updated in place.
    """
    n = x.size - 1
    mass = prm[NODE_MASS]
    prm = prm[:FORMULATION]  # explicit steps: dynamic relaxation needs the whole force's stable step
    vx = np.zeros(n + 1)
    vy = np.zeros(n + 1)
    zx = np.zeros(n + 1)
    fx = np.empty(n + 1)
    fy = np.empty(n + 1)
    work = np.zeros((7, n + 1))
    ke_prev = 0.0
    res = 0.0
    for step in range(max_steps):
        dtc, _ = forces(x, y, zx, zx, fx, fy, prm, True, work)
        dt = safety * dtc
        res = 0.0
        ke = 0.0
        for i in range(1, n):
            r = abs(fx[i]) + abs(fy[i])
            if r > res:
                res = r
            vx[i] += dt * fx[i] / mass
            vy[i] += dt * fy[i] / mass
            ke += vx[i] * vx[i] + vy[i] * vy[i]
        if res < tol_force:
            return step, res
        if ke < ke_prev:
            for i in range(1, n):
                vx[i] = 0.0
                vy[i] = 0.0
            ke = 0.0
        else:
            for i in range(1, n):
                x[i] += dt * vx[i]
                y[i] += dt * vy[i]
        ke_prev = ke
    return max_steps, res
