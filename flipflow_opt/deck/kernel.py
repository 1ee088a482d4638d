"""The compiled loop of the two-way coupled deck: the two frames and one strip per panel orientation, stepped
together (:mod:`flipflow_opt.deck.model` sets it up).

Each strip is the IMEX strip of :mod:`flipflow_opt.panel.implicit` with its end nodes no longer prescribed:
they ride on the beams. Written over all the strip's nodes, the step is

    ``A·Δv = dt·f + dt·r``

with ``A`` the IMEX matrix (its rows of the end nodes included, and the carrier damping written as the
symmetric matrix ``c_m·Σ (e_i − w_i)(e_i − w_i)ᵀ``, ``w_i`` the interpolation of the ends at node i — the
interior rows are the prescribed-end solver's), ``f`` the explicit forces of every node (the end nodes'
membrane and bending shear, their share of the follower pressure and their weight, and the carrier damping's
reaction ``c_m·Σ w_i·(v_i − v_carrier,i)``) and ``r`` the forces of the beams on the end nodes. Eliminating the
interior nodes, ``Δv_i = z₀ − G·Δv_e`` with ``z₀ = A_ii⁻¹·dt·f_i`` and ``G = A_ii⁻¹·A_ie`` (four columns,
computed once per factorisation), the beams' impulse on the strip is affine in the ends' velocity change:

    ``dt·r = S·Δv_e + b``,  ``S = A_ee − A_ei·G``,  ``b = A_ei·z₀ − dt·f_e``.

The frames' step (:mod:`flipflow_opt.body.stepping`: centred dampers, the exact Maxwell-cell update) takes the
strips' impulses ``−c_s·P_sᵀ·(S_s·P_s·Δv_f + b_s)`` (``c_s`` = width × count × the coupling factor, ``P_s`` the
map of the strip's ends onto the frames), so the frames' and the end nodes' velocity changes come out of one
4 × 4 solve per step; the strips' interior follows. Every internal force of a strip thus has its reaction on
the beams, momentum is conserved to rounding, and the frames see the panels' static forces only as the
springs' preload (the frames' coordinates are measured from the installed static state; the static end
forces are subtracted).
"""

from __future__ import annotations

import numpy as np

from flipflow_opt._jit import njit
from flipflow_opt.body.stepping import (
    M1,
    M2,
    R1X,
    R1Y,
    R2X,
    R2Y,
    VX1,
    X1,
    X2,
    exciter_force,
    spring_forces,
    update_cells,
)
from flipflow_opt.panel import contact, kernel
from flipflow_opt.panel.implicit import (
    FACTOR_INFO,
    FACTORISATIONS,
    NBLK,
    NEND,
    assemble,
    block_cholesky_factor,
    block_cholesky_substitute,
    factor_is_current,
    factor_tolerance,
    remember_factor,
    save_end_couplings,
)
from flipflow_opt.panel.kernel import DT_PREV, FACTORISED, MIN_STABLE_DT, TIME
from flipflow_opt.panel.parameters import CARRIER, GX, GY, L0, LAG_TOL, NODE_MASS

#: the end dofs' order: left x, left y, right x, right y; the frames' velocity order: vx1, vx2, vy1, vy2
END_MAP = {"fixed_to_floating": (0, 2, 1, 3), "floating_to_fixed": (1, 3, 0, 2)}
#: energy accumulators (:func:`run_coupled`'s ``energy``): exciter work, rubber dissipation (dampers and
#: Maxwell cells), the beams' work on the strips (per strip weight included), all [J]
ENERGY = ("exciter_work_j", "rubber_dissipation_j", "beam_work_on_panels_j")


def strip_buffers(n_strips: int, n_nodes: int) -> dict:
    """The per-strip work arrays of :func:`run_coupled` (``cwk``: the beds' contact work arrays,
    :func:`flipflow_opt.panel.contact.contact_work`; zero bed masses without a bed)."""
    n = n_nodes - 1
    return {"blk": np.zeros((n_strips, n_nodes, NBLK)), "qx": np.zeros((n_strips, n)),
            "qy": np.zeros((n_strips, n)), "geo": np.zeros((n_strips, kernel.GEO_ROWS, n_nodes)),
            "ref": np.zeros((n_strips, 4, n)), "endc": np.zeros((n_strips, NEND)),
            "colx": np.zeros((n_strips, 4, n_nodes)), "coly": np.zeros((n_strips, 4, n_nodes)),
            "gx": np.zeros((n_strips, 4, n_nodes)), "gy": np.zeros((n_strips, 4, n_nodes)),
            "smat": np.zeros((n_strips, 4, 4)), "cwk": np.zeros((n_strips, contact.WORK_ROWS, n_nodes))}


@njit
def _end_columns(prm, dt, endc, colx, coly):
    """The four columns of ``A_ie`` (interior rows) of the end dofs: the saved element couplings and the
    carrier damping's ``−dt/2·c_m·w_i``."""
    n = colx.shape[1] - 1
    chalf = 0.5 * dt * prm[CARRIER] * prm[NODE_MASS]
    colx[:, :] = 0.0
    coly[:, :] = 0.0
    for i in range(1, n):
        s = i / n
        colx[0, i] = -chalf * (1.0 - s)
        coly[1, i] = -chalf * (1.0 - s)
        colx[2, i] = -chalf * s
        coly[3, i] = -chalf * s
    for k in range(2 if n > 2 else 1):  # the end nodes' neighbours (k = 0), then theirs (k = 1)
        a = 4 * k
        colx[0, 1 + k] += endc[a]
        coly[0, 1 + k] += endc[a + 2]
        colx[1, 1 + k] += endc[a + 1]
        coly[1, 1 + k] += endc[a + 3]
        colx[2, n - 1 - k] += endc[8 + a]
        coly[2, n - 1 - k] += endc[9 + a]
        colx[3, n - 1 - k] += endc[10 + a]
        coly[3, n - 1 - k] += endc[11 + a]


@njit
def refactor(x, y, prm, dt, blk, qx, qy, geo, ref, endc, tol, colx, coly, gx, gy, smat, cwk):
    """Keep or renew a strip's factor as :func:`flipflow_opt.panel.implicit.lagged_velocity_change` does (renewed
    too when the beds' masses on its diagonal changed: :func:`flipflow_opt.panel.contact.factor_with_beds`), and
    with a new one its end columns, ``G`` and ``S`` (module docstring). Returns False if the matrix is not
    positive definite."""
    n = x.size - 1
    if contact.factor_masses_current(cwk) and factor_is_current(geo, ref, dt, tol):
        return True
    eps = factor_tolerance(prm, dt, geo, tol)
    assemble(x, y, prm, dt, blk, qx, qy, 1.0 + 3.0 * eps)
    contact.add_factor_masses(blk, cwk)
    save_end_couplings(blk, endc)
    # the end rows' own blocks (the factor below touches nodes 1 … n − 1 only) and the carrier's end-end part
    for a in range(4):
        for b in range(4):
            smat[a, b] = 0.0
    smat[0, 0], smat[0, 1], smat[1, 1] = blk[0, 0], blk[0, 1], blk[0, 2]
    smat[2, 2], smat[2, 3], smat[3, 3] = blk[n, 0], blk[n, 1], blk[n, 2]
    chalf = 0.5 * dt * prm[CARRIER] * prm[NODE_MASS]
    sll = slr = srr = 0.0
    for i in range(1, n):
        s = i / n
        sll += (1.0 - s) * (1.0 - s)
        slr += s * (1.0 - s)
        srr += s * s
    for d in range(2):
        smat[d, d] += chalf * sll
        smat[2 + d, 2 + d] += chalf * srr
        smat[d, 2 + d] += chalf * slr
    for a in range(4):
        for b in range(a):
            smat[a, b] = smat[b, a]
    if not block_cholesky_factor(blk, 1, n):
        return False
    _end_columns(prm, dt, endc, colx, coly)
    for c in range(4):
        for i in range(n + 1):
            gx[c, i] = colx[c, i]
            gy[c, i] = coly[c, i]
        block_cholesky_substitute(blk, 1, n, gx[c], gy[c])
    for a in range(4):
        for b in range(4):
            acc = 0.0
            for i in range(1, n):
                acc += colx[a, i] * gx[b, i] + coly[a, i] * gy[b, i]
            smat[a, b] -= acc
    remember_factor(geo, ref, dt, eps)
    return True


@njit
def end_forces_explicit(x, vx, vy, fx, fy, prm, fe):
    """The explicit forces of the end nodes ``(F_x,L, F_y,L, F_x,R, F_y,R)`` into ``fe``: the kernel's end-node
    forces plus the carrier damping's reaction."""
    n = x.size - 1
    cm = prm[CARRIER] * prm[NODE_MASS]
    fe[0] = fx[0]
    fe[1] = fy[0]
    fe[2] = fx[n]
    fe[3] = fy[n]
    if cm > 0.0:
        dvx = vx[n] - vx[0]
        dvy = vy[n] - vy[0]
        for i in range(1, n):
            s = i / n
            rx = cm * (vx[i] - (vx[0] + dvx * s))
            ry = cm * (vy[i] - (vy[0] + dvy * s))
            fe[0] += (1.0 - s) * rx
            fe[1] += (1.0 - s) * ry
            fe[2] += s * rx
            fe[3] += s * ry


@njit
def _solve4(a, b):
    """``a·x = b`` (4 × 4, Gaussian elimination with partial pivoting) in place of ``b``; ``a`` is overwritten."""
    m = 4
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        if p != k:
            for j in range(m):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, m):
            f = a[i, k] / a[k, k]
            for j in range(k, m):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    for k in range(m - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, m):
            acc -= a[k, j] * b[j]
        b[k] = acc / a[k, k]


@njit
def run_coupled(fs, q, fprm, k_i, tau_i, w0, w1, ramp, x, y, vx, vy, prm, emap, cw, fest, offs, state, t_end, dt_base,
                safety, xs, ys, div_limit, hold_y, blk, qx, qy, geo, ref, endc, colx, coly, gx, gy, smat, energy,
                bed, bed_prm, bed_acc, cwk, record, rec_dt, rec_t, rec_f, rec_q, rec_x, rec_y, rec_vx, rec_vy, rec_ax,
                rec_ay, rec_r, peak_a, peak_v):
    """Advance frames and strips from ``state[TIME]`` to ``t_end`` (module docstring).

    ``fs``: the frames' state (:data:`flipflow_opt.body.stepping.STATE`: positions at t, velocities at t − ½);
    ``q``: the Maxwell cells'; ``fprm``: :func:`~flipflow_opt.body.stepping.frame_parameters` (masses already less
    the strips' share); ``w0, w1, ramp``: the exciter's speed [rad/s], rising linearly from ``w0`` to ``w1`` over
    ``ramp`` [s] (0: constant ``w1``; :func:`flipflow_opt.body.stepping.exciter_phase`). Per strip (first axis):
    node positions and half-step velocities, ``emap`` (:data:`END_MAP`), ``cw`` (width × count × coupling factor
    [m]), ``fest`` the static end forces (subtracted from the frames' load), ``offs`` the ends' rest positions
    ``(x_L, y_L, x_R, y_R)``. ``state`` = [t, dt_prev, n_halvings, min stable step, factorisations]. With
    ``record``: samples every ``rec_dt`` (frames: positions, centred velocities and accelerations; strips as
    :func:`kernel.run_segment`, the end nodes' velocity and acceleration included; ``rec_r``: the force of each
    strip on its beams per m of width, static part included), per-node peaks, and the :data:`ENERGY` sums.
    ``hold_y`` holds the frames in y (their y velocity stays 0; for verification). With a bed
    (``bed_prm[BED_MASS] > 0``): per strip its state ``bed`` (:data:`flipflow_opt.panel.kernel.BED_ROWS`) and
    accumulators ``bed_acc``, in contact with the strip through the step's own operator
    (:mod:`flipflow_opt.panel.contact`): each pass of the step solves strips and frames together, and a change of
    the contact set solves them again. ``cwk``: per strip the contact's work array
    (:func:`~flipflow_opt.panel.contact.contact_work`, its factor's bed masses kept between calls). Returns
    ``(status, steps, n_recorded)``.
    """
    ns = x.shape[0]
    n = x.shape[1] - 1
    lag_tol = prm[LAG_TOL]
    lcollapse = 0.05 * prm[L0]
    m1, m2, r1x, r2x, r1y, r2y = fprm[M1], fprm[M2], fprm[R1X], fprm[R2X], fprm[R1Y], fprm[R2Y]
    fx = np.empty((ns, n + 1))
    fy = np.empty((ns, n + 1))
    zx = np.zeros((ns, n + 1))
    zy = np.zeros((ns, n + 1))
    acx = np.zeros((ns, n + 1))  # the interior nodes' accelerations of the step, for the record
    acy = np.zeros((ns, n + 1))
    fe = np.zeros((ns, 4))
    bvec = np.zeros((ns, 4))
    dve = np.zeros((ns, 4))
    amat = np.zeros((4, 4))
    rhs = np.zeros(4)
    vold = np.zeros(4)
    fexc = np.zeros(4)
    mvec = np.array([m1, m2, m1, m2])
    cmat = np.zeros((4, 4))
    cmat[0, 0], cmat[0, 1], cmat[1, 0], cmat[1, 1] = r1x + r2x, -r2x, -r2x, r2x
    cmat[2, 2], cmat[2, 3], cmat[3, 2], cmat[3, 3] = r1y + r2y, -r2y, -r2y, r2y
    has_bed = bed_prm[kernel.BED_MASS] > 0.0
    mb = bed_prm[kernel.BED_MASS]
    amat0 = np.zeros((4, 4))
    rhs0 = np.zeros(4)
    t, dt_prev, remaining = kernel.segment_start(state, t_end, dt_base)
    dt = dt_base
    steps = nrec = 0
    cap = rec_t.size
    t_next_rec = t
    while remaining > 0:
        dtc = 1e300
        for s in range(ns):
            d, lmin = kernel.imex_forces(x[s], y[s], vx[s], vy[s], fx[s], fy[s], prm, geo[s])
            if lmin < lcollapse:
                state[TIME] = t
                return kernel.COLLAPSED, steps, nrec
            if not (d > 0.0):
                state[TIME] = t
                return kernel.NONFINITE, steps, nrec
            if d < dtc:
                dtc = d
        if dtc < state[MIN_STABLE_DT]:
            state[MIN_STABLE_DT] = dtc
        dt, remaining = kernel.halve_to_limit(dt, remaining, safety * dtc, state)
        if dt < dt_base / 1024.0:
            state[TIME] = t
            return kernel.TOO_MANY_STEPS, steps, nrec
        dth = 0.5 * (dt_prev + dt)
        # the frames' explicit spring and exciter forces at t and their own part of the 4 × 4 system
        exciter_force(fprm, t, w0, w1, ramp, fexc, dth)
        u = fs[X1] - fs[X2]
        g0, g1, g2, g3 = spring_forces(fs, q, fprm, k_i)
        g0 += fexc[0]
        g2 += fexc[1]
        for a in range(4):
            vold[a] = fs[VX1 + a]
        for a in range(4):
            rhs0[a] = mvec[a] * vold[a]
            for b in range(4):
                amat0[a, b] = 0.5 * dth * cmat[a, b]
                rhs0[a] -= 0.5 * dth * cmat[a, b] * vold[b]
            amat0[a, a] += mvec[a]
        rhs0[0] += dth * g0
        rhs0[1] += dth * g1
        rhs0[2] += dth * g2
        rhs0[3] += dth * g3
        if has_bed:
            for s in range(ns):
                contact.begin_step(fx[s], fy[s], bed[s], cwk[s])
        bounced = False
        for p in range(contact.MAX_PASSES + 1):
            # the strips: factor, z0 (ends held), the affine impulse of the beams S·Δv_e + b
            for s in range(ns):
                if has_bed:
                    contact.pass_forces(fx[s], fy[s], vx[s], vy[s], bed[s], cwk[s], mb, prm[GX], prm[GY], dth)
                if not refactor(x[s], y[s], prm, dth, blk[s], qx[s], qy[s], geo[s], ref[s], endc[s], lag_tol,
                                colx[s], coly[s], gx[s], gy[s], smat[s], cwk[s]):
                    state[TIME] = t
                    return kernel.NONFINITE, steps, nrec
                end_forces_explicit(x[s], vx[s], vy[s], fx[s], fy[s], prm, fe[s])
                for i in range(1, n):
                    zx[s, i] = dth * fx[s, i]
                    zy[s, i] = dth * fy[s, i]
                block_cholesky_substitute(blk[s], 1, n, zx[s], zy[s])
                for a in range(4):
                    acc = 0.0
                    for i in range(1, n):
                        acc += colx[s, a, i] * zx[s, i] + coly[s, a, i] * zy[s, i]
                    bvec[s, a] = acc - dth * fe[s, a]
            # the frames: one 4 × 4 solve with the strips' impulses
            for a in range(4):
                rhs[a] = rhs0[a]
                for b in range(4):
                    amat[a, b] = amat0[a, b]
            for s in range(ns):
                c = cw[s]
                if c == 0.0:
                    continue
                for a in range(4):
                    ia = emap[s, a]
                    acc = bvec[s, a] + dth * fest[s, a]
                    for b in range(4):
                        ib = emap[s, b]
                        amat[ia, ib] += c * smat[s, a, b]
                        acc -= smat[s, a, b] * vold[ib]
                    rhs[ia] -= c * acc
            if hold_y:  # the frames held in y (a verification switch): v_y⁺ = 0
                for a in (2, 3):
                    for b in range(4):
                        amat[a, b] = 0.0
                    amat[a, a] = 1.0
                    rhs[a] = 0.0
            _solve4(amat, rhs)  # rhs ← v⁺ of the frames
            # the strips' ends follow the beams; their interior Δv = z0 − G·Δv_e
            for s in range(ns):
                for a in range(4):
                    dve[s, a] = rhs[emap[s, a]] - vold[emap[s, a]]
                for i in range(1, n):
                    zx[s, i] -= gx[s, 0, i] * dve[s, 0] + gx[s, 1, i] * dve[s, 1] + gx[s, 2, i] * dve[s, 2] + \
                        gx[s, 3, i] * dve[s, 3]
                    zy[s, i] -= gy[s, 0, i] * dve[s, 0] + gy[s, 1, i] * dve[s, 1] + gy[s, 2, i] * dve[s, 2] + \
                        gy[s, 3, i] * dve[s, 3]
            if not has_bed or bounced:
                break
            # the beds: the contact set checked against the pass, solved again if it changed (module docstring of
            # flipflow_opt.panel.contact), the landings' bounces last
            changed = False
            if p < contact.MAX_PASSES - 1:
                for s in range(ns):
                    if contact.check_pass(y[s], vx[s], vy[s], zx[s], zy[s], bed[s], cwk[s], mb, prm[GX], prm[GY],
                                          dth, dt):
                        changed = True
            if changed:
                continue
            for s in range(ns):
                if contact.plan_bounces(vx[s], vy[s], zx[s], zy[s], bed[s], cwk[s], bed_prm, bed_acc[s], prm[GX],
                                        prm[GY], dth, dt):
                    bounced = True
            if not bounced:
                break
        if has_bed:
            for s in range(ns):
                contact.finish_step(y[s], vx[s], vy[s], zx[s], zy[s], bed[s], cwk[s], bed_prm, bed_acc[s], prm[GX],
                                    prm[GY], dth, dt)
        if record:
            for a in range(4):
                vbar = 0.5 * (vold[a] + rhs[a])
                acc = 0.0
                for b in range(4):
                    acc += cmat[a, b] * 0.5 * (vold[b] + rhs[b])
                energy[1] += dth * vbar * acc
            energy[0] += dth * (fexc[0] * 0.5 * (vold[0] + rhs[0]) + fexc[1] * 0.5 * (vold[2] + rhs[2]))
            for s in range(ns):
                for a in range(4):
                    ja = 0.0
                    for b in range(4):
                        ja += smat[s, a, b] * dve[s, b]
                    ja += bvec[s, a]
                    energy[2] += cw[s] * ja * 0.5 * (vold[emap[s, a]] + rhs[emap[s, a]])
            for s in range(ns):
                for i in range(1, n):
                    acx[s, i] = zx[s, i] / dth
                    acy[s, i] = zy[s, i] / dth
                kernel.track_peaks(vx[s], vy[s], acx[s], acy[s], dt_prev, peak_a[s], peak_v[s])
            if kernel.sample_due(t, t_next_rec, rec_dt):
                if nrec >= cap:
                    state[TIME] = t
                    return kernel.TOO_MANY_STEPS, steps, nrec
                t_next_rec += rec_dt
                rec_t[nrec] = t
                for a in range(4):
                    rec_f[nrec, a] = fs[a]
                    rec_f[nrec, 4 + a] = 0.5 * (vold[a] + rhs[a])
                    rec_f[nrec, 8 + a] = (rhs[a] - vold[a]) / dth
                for i in range(k_i.size):
                    rec_q[nrec, i] = q[i]
                for s in range(ns):
                    kernel.sample_strip(nrec, x[s], y[s], vx[s], vy[s], acx[s], acy[s], dt_prev, rec_x[s], rec_y[s],
                                        rec_vx[s], rec_vy[s], rec_ax[s], rec_ay[s])
                    for a, node in ((0, 0), (2, n)):  # the end nodes ride on the beams
                        ia = emap[s, a]
                        ib = emap[s, a + 1]
                        rec_vx[s, nrec, node] = 0.5 * (vold[ia] + rhs[ia])
                        rec_vy[s, nrec, node] = 0.5 * (vold[ib] + rhs[ib])
                        rec_ax[s, nrec, node] = (rhs[ia] - vold[ia]) / dth
                        rec_ay[s, nrec, node] = (rhs[ib] - vold[ib]) / dth
                    for a in range(4):
                        ja = bvec[s, a]
                        for b in range(4):
                            ja += smat[s, a, b] * dve[s, b]
                        rec_r[s, nrec, a] = -ja / dth
                nrec += 1
        # update: strips' interior, ends on the beams, frames, cells
        beyond = 0
        for s in range(ns):
            for i in range(1, n):
                vx[s, i] += zx[s, i]
                vy[s, i] += zy[s, i]
                x[s, i] += dt * vx[s, i]
                y[s, i] += dt * vy[s, i]
                beyond |= not (abs(x[s, i] - xs[i]) + abs(y[s, i] - ys[i]) <= div_limit)
        for a in range(4):
            fs[VX1 + a] = rhs[a]
            fs[a] += dt * rhs[a]
        dcell = update_cells(q, k_i, tau_i, u, fs[X1] - fs[X2], dt)
        if record:
            energy[1] += dcell
        for s in range(ns):
            vx[s, 0] = fs[VX1 + emap[s, 0]]
            vy[s, 0] = fs[VX1 + emap[s, 1]]
            vx[s, n] = fs[VX1 + emap[s, 2]]
            vy[s, n] = fs[VX1 + emap[s, 3]]
            x[s, 0] = offs[s, 0] + fs[emap[s, 0]]
            y[s, 0] = offs[s, 1] + fs[emap[s, 1]]
            x[s, n] = offs[s, 2] + fs[emap[s, 2]]
            y[s, n] = offs[s, 3] + fs[emap[s, 3]]
        steps += 1
        remaining -= 1
        dt_prev = dt
        t += dt
        if beyond:
            state[TIME] = t
            for s in range(ns):
                for i in range(1, n):
                    d = abs(x[s, i] - xs[i]) + abs(y[s, i] - ys[i])
                    if d != d:
                        return kernel.NONFINITE, steps, nrec
            return kernel.DIVERGED, steps, nrec
    state[TIME] = t_end
    state[DT_PREV] = dt_prev
    fac = 0.0
    for s in range(ns):
        fac += ref[s, FACTOR_INFO, FACTORISATIONS]
    state[FACTORISED] = fac
    return kernel.OK, steps, nrec
