"""Linearly implicit correction of the explicit step (``SolverSettings.formulation = "imex"``).

The explicit central-difference step ``M·Δv = dt·f(x_n, v_{n-½})`` is limited by the stiffest force.
Two parts of the strip's force are stiffer than its membrane: the Kelvin–Voigt viscosity (its explicit
limit ``2/(ω²·τ)`` falls as h² once ``ω·τ ≫ 1``) and the discrete-elastica bending (a fourth-order
operator, ``ω ∝ h⁻²``). The IMEX step keeps the whole force explicit and solves instead

    ``(M + dt/2·C(x_n) + dt²/4·K_b(x_n))·Δv = dt·f(x_n, v_{n-½})``

with ``C`` the viscous matrix (membrane and bending Kelvin–Voigt parts, exact: the viscous forces are
linear in the velocities) plus the carrier damping, and ``K_b = Σ k_j·∇θ_j·∇θ_jᵀ`` the Gauss–Newton
tangent of the bending energy ``Σ ½·k_j·θ_j²``. For a linear system this is the central difference for
the membrane stiffness with the damping centred (``C·(v_{n+½} + v_{n-½})/2``) and the average-acceleration
(Newmark β = ¼) rule for bending, both unconditionally stable; what is left explicit is the membrane,
whose limit ``2/ω_max`` scales with h. The corrections are O(dt²) in the force, so the scheme stays
second-order accurate. The end nodes move as prescribed; their velocity change enters the right-hand side.

The matrix is symmetric positive definite and banded (node i couples to i ± 2: half-bandwidth 5 in the
dofs ``x_0, y_0, x_1, …``); it is stored by rows, ``L[r, BAND + c − r] = A[r, c]`` for ``c ≤ r`` (each
row's band contiguous), and :func:`band_cholesky_solve` factors and solves it in place, O(n) per step.
"""

from __future__ import annotations

import math

from flipflow_opt.panel._jit import njit

#: half-bandwidth of the implicit matrix in dofs (x_i, y_i interleaved; node i couples to i ± 2)
BAND = 5


@njit
def _diag_block(lb, node, gx, gy, w):
    """``A[node, node] += w·G·Gᵀ`` (2 × 2, lower triangle) for the node's gradient ``G = (gx, gy)``."""
    r = 2 * node
    lb[r, BAND] += w * gx * gx
    lb[r + 1, BAND - 1] += w * gy * gx
    lb[r + 1, BAND] += w * gy * gy


@njit
def _off_block(lb, na, ax, ay, nb, bx, by, w):
    """``A[na, nb] += w·G_a·G_bᵀ`` (2 × 2) for nodes ``na > nb``."""
    r = 2 * na
    c = BAND + 2 * nb - r
    lb[r, c] += w * ax * bx
    lb[r, c + 1] += w * ax * by
    lb[r + 1, c - 1] += w * ay * bx
    lb[r + 1, c] += w * ay * by


@njit
def assemble(x, y, prm, dt, lb, qx, qy):
    """``M + dt/2·C + dt²/4·K_b`` of all nodes into ``lb`` (shape ``(2·(n + 1), BAND + 1)``, row storage,
    overwritten). ``prm`` as in :func:`flipflow_opt.panel.kernel.forces`; ``qx, qy`` (length n) receive
    ``∂φ_e/∂x_{e+1} = (−e_y, e_x)/l_e`` of every element (``∂φ_e/∂x_e`` is its negative)."""
    n = x.size - 1
    l0, mass, D, tau, ccar = prm[0], prm[1], prm[2], prm[3], prm[4]
    t, E0 = prm[8], prm[9]
    lb[:, :] = 0.0
    cm = 0.5 * dt * ccar * mass
    for i in range(n + 1):
        d = mass + (cm if 0 < i < n else 0.0)
        lb[2 * i, BAND] = d
        lb[2 * i + 1, BAND] = d
    cvis = 0.5 * dt * t * E0 * tau / l0  # membrane viscosity: N = t·E0·τ·(Δv·e)/l0 along e
    for e in range(n):
        dx = x[e + 1] - x[e]
        dy = y[e + 1] - y[e]
        l2 = dx * dx + dy * dy
        qx[e] = -dy / l2
        qy[e] = dx / l2
        if cvis > 0.0:
            le = math.sqrt(l2)
            ex = dx / le
            ey = dy / le
            _diag_block(lb, e, ex, ey, cvis)
            _diag_block(lb, e + 1, ex, ey, cvis)
            _off_block(lb, e + 1, ex, ey, e, ex, ey, -cvis)
    if D <= 0.0:
        return
    wb = tau * 0.5 * dt + 0.25 * dt * dt  # bending: viscous k·τ and stiffness k, both on ∇θ·∇θᵀ
    # ∇θ_j = ∇φ_j − ∇φ_{j−1}: node j−1: q_{j−1}; node j: −q_j − q_{j−1}; node j+1: q_j (clamp directions fixed)
    w0 = prm[15] * wb
    if w0 > 0.0:
        _diag_block(lb, 0, -qx[0], -qy[0], w0)
        _diag_block(lb, 1, qx[0], qy[0], w0)
        _off_block(lb, 1, qx[0], qy[0], 0, -qx[0], -qy[0], w0)
    wn = prm[16] * wb
    if wn > 0.0:
        _diag_block(lb, n - 1, qx[n - 1], qy[n - 1], wn)
        _diag_block(lb, n, -qx[n - 1], -qy[n - 1], wn)
        _off_block(lb, n, -qx[n - 1], -qy[n - 1], n - 1, qx[n - 1], qy[n - 1], wn)
    w = D / l0 * wb
    for j in range(1, n):
        ax, ay = qx[j - 1], qy[j - 1]
        bx, by = -qx[j] - qx[j - 1], -qy[j] - qy[j - 1]
        cx, cy = qx[j], qy[j]
        _diag_block(lb, j - 1, ax, ay, w)
        _diag_block(lb, j, bx, by, w)
        _diag_block(lb, j + 1, cx, cy, w)
        _off_block(lb, j, bx, by, j - 1, ax, ay, w)
        _off_block(lb, j + 1, cx, cy, j - 1, ax, ay, w)
        _off_block(lb, j + 1, cx, cy, j, bx, by, w)


@njit
def band_cholesky_solve(lb, lo, hi, rhs):
    """Solve ``A[lo:hi, lo:hi]·z = rhs[lo:hi]`` in place of ``rhs`` by Cholesky on the row-stored band
    ``lb``, which is overwritten by the factor ``L`` (its diagonal stored as ``1/L_ii``: multiplications
    instead of divisions). Returns False if ``A`` is not positive definite."""
    p = BAND
    for i in range(lo, hi):
        k0 = i - p if i - p > lo else lo
        for j in range(k0, i):
            s = lb[i, p + j - i]
            for k in range(k0, j):
                s -= lb[i, p + k - i] * lb[j, p + k - j]
            lb[i, p + j - i] = s * lb[j, p]
        s = lb[i, p]
        for k in range(k0, i):
            lik = lb[i, p + k - i]
            s -= lik * lik
        if not (s > 0.0):
            return False
        lb[i, p] = 1.0 / math.sqrt(s)
    for i in range(lo, hi):  # L·w = rhs
        k0 = i - p if i - p > lo else lo
        s = rhs[i]
        for k in range(k0, i):
            s -= lb[i, p + k - i] * rhs[k]
        rhs[i] = s * lb[i, p]
    for i in range(hi - 1, lo - 1, -1):  # Lᵀ·z = w
        k1 = i + p + 1 if i + p + 1 < hi else hi
        s = rhs[i]
        for k in range(i + 1, k1):
            s -= lb[k, p + i - k] * rhs[k]
        rhs[i] = s * lb[i, p]
    return True


@njit
def implicit_velocity_change(x, y, fx, fy, prm, dt, dvx_end, dvy_end, lb, rhs, qx, qy, dvx, dvy):
    """Velocity change of the interior nodes over one step (into ``dvx, dvy``) given the explicit forces
    ``fx, fy`` at ``x_n``, the step ``dt`` and the prescribed velocity changes of the two end nodes
    (``dvx_end[0]``: left, ``[1]``: right). Returns False if the matrix is not positive definite."""
    n = x.size - 1
    assemble(x, y, prm, dt, lb, qx, qy)
    cm = prm[4] * prm[1]
    for i in range(n + 1):
        rhs[2 * i] = dt * fx[i]
        rhs[2 * i + 1] = dt * fy[i]
    # carrier damping: −cm·(Δv_i − Δv_carrier,i)/2 implicit, the carrier's part is known
    for i in range(1, n):
        s = i / n
        rhs[2 * i] += 0.5 * dt * cm * (dvx_end[0] + (dvx_end[1] - dvx_end[0]) * s)
        rhs[2 * i + 1] += 0.5 * dt * cm * (dvy_end[0] + (dvy_end[1] - dvy_end[0]) * s)
    # the prescribed end dofs' columns move to the right-hand side
    top = 2 * n  # first dof of the right end
    for r in range(2, min(2 + BAND, top)):  # rows coupled to the left end's dofs 0, 1
        for c in range(0, 2):
            if r - c <= BAND:
                rhs[r] -= lb[r, BAND + c - r] * (dvx_end[0] if c == 0 else dvy_end[0])
    for c in range(top, top + 2):  # rows coupled to the right end's dofs 2n, 2n+1: A[r, c] = A[c, r]
        for r in range(max(2, c - BAND), top):
            rhs[r] -= lb[c, BAND + r - c] * (dvx_end[1] if c == top else dvy_end[1])
    if not band_cholesky_solve(lb, 2, top, rhs):
        return False
    for i in range(1, n):
        dvx[i] = rhs[2 * i]
        dvy[i] = rhs[2 * i + 1]
    return True
