"""The bed's contact with the strip: a lumped bed mass per interior node that rides on its node, is thrown and
lands (:mod:`flipflow_opt.panel.load`, model ``"bed"``).

The contact is Moreau's velocity-level step (Moreau, 1988; Jean, *Comput. Methods Appl. Mech. Engrg.* 177 (1999)
235) written with the strip's own step operator, first order in the step:

- A bed in contact moves with its node in both directions (no sliding): its mass ``m_b`` joins the node's in the
  step's matrix — the IMEX matrix ``A`` (:mod:`flipflow_opt.panel.implicit`) or the explicit step's mass — and
  its weight ``m_b·g`` joins the node's force. The contact's impulse on the bed over the step is then
  ``J = m_b·(v⁺ − v_b − g·dt)``.
- If ``J`` along the deck's normal would pull (``J_n < 0``), the bed takes off: its node is solved again without
  it, and it flies from ``v_b + g·dt``.
- A bed in flight that its node meets by the end of the step, approaching, lands: it joins the node as above with
  its momentum, ``m_b·(v_b − v)`` added to the node's impulse. With a restitution ``e > 0`` the landing impulse
  ``J`` of that plastic solve is raised to ``(1 + e)·J`` along the normal (Poisson's hypothesis) and the bed
  leaves again; a landing whose bounces would end within the step (``2eu/(a(1 − e)) ≤ dt``, ``u`` the approach
  speed, ``a`` the bed's acceleration relative to its node) stays. The energy a landing loses is
  ``−J·(u⁻ + u⁺)/2``, ``u⁻`` the bed's velocity relative to its node's when the node is solved without it and
  ``u⁺`` after the step (0 for a landing that stays).

Each step is solved, checked (take-offs and landings) and solved again with the new contact set, up to
:data:`MAX_PASSES` times; a node changes its contact at most once per step. Every impulse acts on node and bed
equal and opposite, and because it goes through the step's own operator (the implicit viscosity and bending
included) the step scales with h as the strip's does: the lumped alternative, an impulse on the node's mass alone,
misses the implicit coupling to the node's neighbours by ``O(dt·C/m) ∝ dt/h²``.

Neglected, stated: the bed's shear and its sliding along the panel (each node's bed moves with its node along the
deck), the particles' size, the sieving loss of mass.
"""

from __future__ import annotations

import math

import numpy as np

from flipflow_opt._jit import njit
from flipflow_opt.panel.implicit import (
    assemble,
    block_cholesky_factor,
    block_cholesky_substitute,
    factor_is_current,
    factor_tolerance,
    remember_factor,
    right_hand_side,
    save_end_couplings,
)

#: rows of a strip's bed state ``(BED_ROWS, n+1)``: the bed's height along the deck's normal [m], its velocity
#: along the deck and the normal [m/s] (half-step, as the nodes'), whether it is in contact, and the contact's
#: force on the bed along the normal and the deck [N per m of width] of the last step
BED_Y, BED_VX, BED_VY, BED_CONTACT, BED_FN, BED_FT = 0, 1, 2, 3, 4, 5
BED_ROWS = 6
#: entries of a bed's parameters: the bed mass per interior node [kg per m of width] and the restitution
BED_MASS, BED_RESTITUTION = 0, 1
#: entries of a bed's accumulators (summed or maximised over a segment's steps): the airborne mass-time [kg·s/m],
#: the energy lost in landings [J/m], the largest flight height [m], take-off (normal) and landing (relative
#: normal) speeds [m/s], the landings counted and the time [s]
BED_AIRBORNE, BED_LOSS, BED_THROW, BED_EJECT, BED_LAND, BED_LANDINGS, BED_TIME = range(7)
BED_ACC_SIZE = 7
#: solves per step at most (the first, and one per change of the contact set; a bounce adds one)
MAX_PASSES = 4
#: rows of a strip's contact work array (:func:`contact_work`)
_CONTACT, _FROZEN, _MADD, _MFAC, _RELX, _RELY, _FX0, _FY0, _PUSHX, _PUSHY, _BVX, _BVY, _JX, _JY = range(14)
WORK_ROWS = 14


def bed_state(y, bed_mass: float = 0.0, gx: float = 0.0, gy: float = 0.0) -> np.ndarray:
    """A bed at rest on the nodes' heights ``y``: every node in contact, carrying the weight ``bed_mass·g`` of its
    bed [N per m of width] (gravity ``gx, gy`` [m/s²])."""
    bed = np.zeros((BED_ROWS, np.asarray(y).size))
    bed[BED_Y] = y
    bed[BED_CONTACT] = 1.0
    bed[BED_FN, 1:-1] = -bed_mass * gy
    bed[BED_FT, 1:-1] = -bed_mass * gx
    return bed


@njit
def contact_work(n_nodes):
    """The work array of :func:`bed_velocity_change` for a strip of ``n_nodes`` (its factor's bed masses start
    unknown, so the first step factors)."""
    wk = np.zeros((WORK_ROWS, n_nodes))
    wk[_MFAC, :] = -1.0
    return wk


@njit
def begin_step(fx, fy, bed, wk):
    """Start a step: the contact set of the step's start, nothing frozen or pushed, the nodes' forces kept."""
    n = fx.size - 1
    for i in range(n + 1):
        wk[_CONTACT, i] = bed[BED_CONTACT, i] if 0 < i < n else 0.0
        wk[_FROZEN, i] = 0.0
        wk[_PUSHX, i] = 0.0
        wk[_PUSHY, i] = 0.0
        wk[_FX0, i] = fx[i]
        wk[_FY0, i] = fy[i]


@njit
def pass_forces(fx, fy, vx, vy, bed, wk, mb, gx, gy, dth):
    """The nodes' forces of a pass: their own, the weight of the beds in contact, a landing bed's momentum
    ``m_b·(v_b − v)/dth`` and a bounce's push; the beds' masses of the pass into the work array."""
    n = fx.size - 1
    for i in range(1, n):
        fx[i] = wk[_FX0, i] + wk[_PUSHX, i]
        fy[i] = wk[_FY0, i] + wk[_PUSHY, i]
        if wk[_CONTACT, i] > 0.5:
            wk[_MADD, i] = mb
            fx[i] += mb * gx + mb * (bed[BED_VX, i] - vx[i]) / dth
            fy[i] += mb * gy + mb * (bed[BED_VY, i] - vy[i]) / dth
        else:
            wk[_MADD, i] = 0.0


@njit
def factor_masses_current(wk):
    """Whether the factor holds the pass's bed masses (the work array's; a strip without a bed: zeros, always)."""
    same = True
    for i in range(1, wk.shape[1] - 1):
        if wk[_MADD, i] != wk[_MFAC, i]:
            same = False
    return same


@njit
def add_factor_masses(blk, wk):
    """Add the pass's bed masses to the interior diagonal of a freshly assembled matrix, and remember them."""
    for i in range(1, wk.shape[1] - 1):
        blk[i, 0] += wk[_MADD, i]
        blk[i, 2] += wk[_MADD, i]
        wk[_MFAC, i] = wk[_MADD, i]


@njit
def factor_with_beds(x, y, prm, dth, blk, qx, qy, geo, ref, endc, tol, wk):
    """Keep or renew the IMEX factor (:func:`flipflow_opt.panel.implicit.lagged_velocity_change`'s rule) with the
    pass's bed masses on the diagonal: renewed too when they differ from the factor's. Returns False if the
    matrix is not positive definite."""
    n = x.size - 1
    if factor_masses_current(wk) and factor_is_current(geo, ref, dth, tol):
        return True
    eps = factor_tolerance(prm, dth, geo, tol)
    assemble(x, y, prm, dth, blk, qx, qy, 1.0 + 3.0 * eps)
    add_factor_masses(blk, wk)
    save_end_couplings(blk, endc)
    if not block_cholesky_factor(blk, 1, n):
        return False
    remember_factor(geo, ref, dth, eps)
    return True


@njit
def check_pass(y, vx, vy, dvx, dvy, bed, wk, mb, gx, gy, dth, dt):
    """Take-offs and landings after a pass's velocity changes ``dvx, dvy``: a bed in contact since the step's
    start whose impulse would pull takes off; a flying bed its node meets by the step's end, approaching, lands
    (its relative velocity kept for the loss). A node changes once per step. Returns whether the set changed."""
    n = y.size - 1
    changed = False
    for i in range(1, n):
        if wk[_FROZEN, i] > 0.5:
            continue
        if wk[_CONTACT, i] > 0.5:
            if mb * (vy[i] + dvy[i] - bed[BED_VY, i] - gy * dth) < 0.0:
                wk[_CONTACT, i] = 0.0
                wk[_FROZEN, i] = 1.0
                changed = True
        else:
            vby = bed[BED_VY, i] + gy * dth
            vny = vy[i] + dvy[i]
            rel = vby - vny
            if rel < 0.0 and (bed[BED_Y, i] + dt * vby) - (y[i] + dt * vny) <= 0.0:
                wk[_CONTACT, i] = 1.0
                wk[_FROZEN, i] = 1.0
                wk[_RELX, i] = bed[BED_VX, i] + gx * dth - (vx[i] + dvx[i])
                wk[_RELY, i] = rel
                changed = True
    return changed


@njit
def plan_bounces(vx, vy, dvx, dvy, bed, wk, bprm, acc, gx, gy, dth, dt):
    """After the plastic passes: count each landing (its speed; its impulse ``J`` kept for the loss) and turn those
    with ``e > 0`` whose bounces outlast the step into bounces — the bed leaves with ``v_b + g·dt + (1 + e)·J/m_b``
    (the tangential impulse stays the plastic one), the node is pushed by the same impulse's reaction in one more
    pass. The bounces' flight times ``2eu/a, 2e²u/a, …`` sum to ``2eu/(a(1 − e))`` with ``a`` the bed's normal
    acceleration relative to its node (gravity less the node's acceleration in the plastic pass, at least
    gravity); a landing whose bounces would end within the step stays. Returns whether any bounces."""
    n = vx.size - 1
    mb, e = bprm[BED_MASS], bprm[BED_RESTITUTION]
    g_n = math.sqrt(gx * gx + gy * gy)
    bounce = False
    for i in range(1, n):
        if not (wk[_FROZEN, i] > 0.5 and wk[_CONTACT, i] > 0.5 and bed[BED_CONTACT, i] < 0.5):
            continue
        jx = mb * (vx[i] + dvx[i] - bed[BED_VX, i] - gx * dth)
        jy = mb * (vy[i] + dvy[i] - bed[BED_VY, i] - gy * dth)
        u = wk[_RELY, i]
        acc[BED_LANDINGS] += 1.0
        if -u > acc[BED_LAND]:
            acc[BED_LAND] = -u
        wk[_JX, i] = jx  # the landing's impulse on the bed, for the loss (finish_step)
        wk[_JY, i] = jy
        a_rel = dvy[i] / dth - gy  # the node's normal acceleration less gravity's
        if a_rel < g_n:
            a_rel = g_n
        if e > 0.0 and 2.0 * e * (-u) > (1.0 - e) * a_rel * dt:
            bounce = True
            wk[_CONTACT, i] = 0.0
            wk[_BVX, i] = bed[BED_VX, i] + gx * dth + jx / mb
            wk[_BVY, i] = bed[BED_VY, i] + gy * dth + (1.0 + e) * jy / mb
            wk[_JY, i] = (1.0 + e) * jy
            wk[_PUSHX, i] = -jx / dth  # the reaction on the node in the bounces' pass, as a force
            wk[_PUSHY, i] = -(1.0 + e) * jy / dth
    return bounce


@njit
def finish_step(y, vx, vy, dvx, dvy, bed, wk, bprm, acc, gx, gy, dth, dt):
    """The beds after the step's last pass: in contact, at their node's new velocity and height (their force the
    impulse over the step); bounced, from the bounce's velocity; in flight, ballistic; the airborne mass-time,
    take-off speeds, flight heights and the time accumulated."""
    n = y.size - 1
    mb = bprm[BED_MASS]
    airborne = 0
    for i in range(1, n):
        was = bed[BED_CONTACT, i] > 0.5
        vnx = vx[i] + dvx[i]
        vny = vy[i] + dvy[i]
        landed = wk[_FROZEN, i] > 0.5 and not was
        if landed:  # the energy the landing lost: −J·(u⁻ + u⁺)/2 per direction, u⁺ after the step's last pass
            upx = upy = 0.0
            if wk[_CONTACT, i] < 0.5:
                upx, upy = wk[_BVX, i] - vnx, wk[_BVY, i] - vny
            acc[BED_LOSS] -= 0.5 * (wk[_JX, i] * (wk[_RELX, i] + upx) + wk[_JY, i] * (wk[_RELY, i] + upy))
        if wk[_CONTACT, i] > 0.5:
            bed[BED_FT, i] = mb * (vnx - bed[BED_VX, i] - gx * dth) / dth
            bed[BED_FN, i] = mb * (vny - bed[BED_VY, i] - gy * dth) / dth
            bed[BED_VX, i] = vnx
            bed[BED_VY, i] = vny
            bed[BED_Y, i] = y[i] + dt * vny
            bed[BED_CONTACT, i] = 1.0
            continue
        if landed:  # a bounce
            bed[BED_VX, i] = wk[_BVX, i]
            bed[BED_VY, i] = wk[_BVY, i]
        else:
            bed[BED_VX, i] += gx * dth
            bed[BED_VY, i] += gy * dth
            if was and abs(bed[BED_VY, i]) > acc[BED_EJECT]:  # a take-off
                acc[BED_EJECT] = abs(bed[BED_VY, i])
        bed[BED_CONTACT, i] = 0.0
        bed[BED_FN, i] = 0.0
        bed[BED_FT, i] = 0.0
        bed[BED_Y, i] += dt * bed[BED_VY, i]
        airborne += 1
        h = bed[BED_Y, i] - (y[i] + dt * vny)
        if h > acc[BED_THROW]:
            acc[BED_THROW] = h
    acc[BED_AIRBORNE] += mb * dt * airborne
    acc[BED_TIME] += dt


@njit
def bed_velocity_change(x, y, vx, vy, fx, fy, prm, dth, dt, dve_x, dve_y, blk, qx, qy, dvx, dvy, geo, ref, endc, tol,
                        imex, mass, gx, gy, bed, bprm, acc, wk):
    """The one-way strip's velocity change over a step with its bed (module docstring), into ``dvx, dvy``, the
    beds advanced: IMEX (the prescribed ends' velocity changes ``dve_x, dve_y``, the factor kept as
    :func:`factor_with_beds` allows) or explicit (``dvx = dth·f/(m + m_b)``). ``fx, fy`` (the nodes' own forces)
    are overwritten. Returns False if the IMEX matrix is not positive definite."""
    n = x.size - 1
    mb = bprm[BED_MASS]
    begin_step(fx, fy, bed, wk)
    bounced = False
    for p in range(MAX_PASSES + 1):
        pass_forces(fx, fy, vx, vy, bed, wk, mb, gx, gy, dth)
        if imex:
            if not factor_with_beds(x, y, prm, dth, blk, qx, qy, geo, ref, endc, tol, wk):
                return False
            right_hand_side(fx, fy, prm, dth, dve_x, dve_y, endc, dvx, dvy)
            block_cholesky_substitute(blk, 1, n, dvx, dvy)
        else:
            for i in range(1, n):
                dvx[i] = dth * fx[i] / (mass + wk[_MADD, i])
                dvy[i] = dth * fy[i] / (mass + wk[_MADD, i])
        if bounced:
            break
        if p < MAX_PASSES - 1 and check_pass(y, vx, vy, dvx, dvy, bed, wk, mb, gx, gy, dth, dt):
            continue
        bounced = plan_bounces(vx, vy, dvx, dvy, bed, wk, bprm, acc, gx, gy, dth, dt)
        if not bounced:
            break
    finish_step(y, vx, vy, dvx, dvy, bed, wk, bprm, acc, gx, gy, dth, dt)
    return True


__all__ = ["BED_ACC_SIZE", "BED_ROWS", "MAX_PASSES", "WORK_ROWS", "bed_state", "bed_velocity_change",
           "contact_work"]
