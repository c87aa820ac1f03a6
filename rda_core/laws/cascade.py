"""Cascade law: nonlinear PD heading, position -> velocity loops, bounded thrust allocation.

eta~ = eta - eta_d (angles wrapped)::

    v_d     = -v_max tanh(K_o eta~_p / v_max)                 NED velocity reference (position DOFs)
    nu_d    = R(Theta)^T v_d
    tau_xyz = D_lin,xyz nu_d + D_quad |nu_xyz| nu_d + K_v (nu_d - nu_xyz) + g_xyz(eta)
    tau_KM  = -kp eta~_{phi,theta} - kd (p, q)                 (levelling, where actuated)
    tau_N   = -Kp_psi eta~_psi - Kd_psi r + D_quad,r |r| r
    tau     = clip(tau, -authority, authority)

then either the linear allocation (``bounded = 0``) or the weighted bounded
least squares ``min ||A f - W tau_a||^2 + eps ||f||^2``, ``f_min <= f <= f_max``
(``A = W T_a`` on the actuated rows; ``H = A'A + eps I`` packed), solved
exactly by a primal active-set method (:func:`box_qp`); the forces are
mapped to commands through the allocation's force-to-command map.

Parameter vector (built by :class:`rda_core.control.CascadeHeading`)::

    [np, pos (np), K_o (np), v_max (np), K_v (np), Kp_psi, Kd_psi,
     level, kp_phi, kp_theta, kd_phi, kd_theta, authority (6; 0 = unlimited),
     bounded, nr, n, rows (nr), A (nr x n), W (nr), H (n x n),
     design model (86), allocation parameters...]
"""

import math

import numpy as np
from numba import njit

from rda_core.laws import design_model as dm
from rda_core.laws.allocation import allocate, forces_to_commands
from rda_core.laws.kinematics import rotate_back, rotation_of, ssa, trig


@njit
def _cholesky_solve(A, b, n):
    """Solve A[:n, :n] x = b[:n] in place (A symmetric positive definite, overwritten; x in b)."""
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= A[i, k] * b[k]
        b[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= A[k, i] * b[k]
        b[i] = s / A[i, i]


@njit
def box_qp(H, c, lo, hi, f):
    """Write into f the minimiser of 1/2 f'Hf - c'f with lo <= f <= hi (H positive definite).

    Primal active-set method (Nocedal & Wright, section 16.5): from a feasible
    point, solve on the free variables, step to the first bound met (which
    becomes active), or, at a free minimiser, release the bound with the most
    negative multiplier; finite for positive definite H.
    """
    n = c.shape[0]
    state = np.zeros(n, np.int64)          # 0 free, -1 at lo, +1 at hi
    for i in range(n):
        f[i] = 0.0
        if lo[i] >= 0.0:
            f[i], state[i] = lo[i], -1
        elif hi[i] <= 0.0:
            f[i], state[i] = hi[i], 1
    free = np.empty(n, np.int64)
    S = np.empty((n, n))
    r = np.empty(n)
    scale = 1e-300
    for i in range(n):
        scale = max(scale, abs(c[i]))
    tol = 1e-13 * scale
    for _ in range(20 * n + 20):
        nf = 0
        for i in range(n):
            if state[i] == 0:
                free[nf] = i
                nf += 1
        for a in range(nf):
            i = free[a]
            s = c[i]
            for j in range(n):
                if state[j] != 0:
                    s -= H[i, j] * f[j]
            r[a] = s
            for b in range(nf):
                S[a, b] = H[i, free[b]]
        _cholesky_solve(S, r, nf)
        alpha, block, side = 1.0, -1, 0
        for a in range(nf):
            i = free[a]
            d = r[a] - f[i]
            if r[a] < lo[i] and d < 0.0:
                al = (lo[i] - f[i]) / d
                if al < alpha:
                    alpha, block, side = al, i, -1
            elif r[a] > hi[i] and d > 0.0:
                al = (hi[i] - f[i]) / d
                if al < alpha:
                    alpha, block, side = al, i, 1
        for a in range(nf):
            i = free[a]
            f[i] += alpha * (r[a] - f[i])
        if block >= 0:
            f[block] = lo[block] if side < 0 else hi[block]
            state[block] = side
            continue
        worst, wv = -1, -tol
        for i in range(n):
            if state[i] != 0:
                g = -c[i]
                for j in range(n):
                    g += H[i, j] * f[j]
                mult = g if state[i] < 0 else -g
                if mult < wv:
                    worst, wv = i, mult
        if worst < 0:
            return
        state[worst] = 0


@njit
def cascade(t, x, u, xv, p, dx, y):
    """Block law (no states): u = eta_d (6,), xv the vehicle's 12 states, y = commands."""
    npos = int(p[0])
    nu = xv[0:6]
    eta = xv[6:12]
    tr = trig(eta[3], eta[4], eta[5])
    R = rotation_of(tr)
    w = np.zeros((5, 6))          # one work buffer: eta~, tau, v_d, K_v, delta
    e, tau, v_ned, kv, delta = w[0], w[1], w[2], w[3], w[4]
    for i in range(6):
        e[i] = eta[i] - u[i] if i < 3 else ssa(eta[i] - u[i])
    o = 1 + 4 * npos
    for j in range(npos):
        i = int(p[1 + j])
        vm = p[1 + 2 * npos + j]
        v_ned[i] = -vm * math.tanh(p[1 + npos + j] * e[i] / vm)
        kv[i] = p[1 + 3 * npos + j]
    nd0, nd1, nd2 = rotate_back(R, v_ned[0], v_ned[1], v_ned[2])
    nu_d = (nd0, nd1, nd2)
    b0 = o + 13
    nr, n = int(p[b0 + 1]), int(p[b0 + 2])
    rows0 = b0 + 3
    A0 = rows0 + nr
    W0 = A0 + nr * n
    H0 = W0 + nr
    q0 = H0 + n * n
    q = p[q0:q0 + dm.SIZE]
    Dl = q[dm.D_LIN:dm.D_LIN + 36].reshape((6, 6))
    g = dm.restoring_of(q, tr)
    for i in range(3):
        s = q[dm.D_QUAD + i] * abs(nu[i]) * nu_d[i] + kv[i] * (nu_d[i] - nu[i]) + g[i]
        for j in range(3):
            s += Dl[i, j] * nu_d[j]
        tau[i] = s
    if p[o + 2] > 0.0:
        tau[3] = -p[o + 3] * e[3] - p[o + 5] * nu[3]
        tau[4] = -p[o + 4] * e[4] - p[o + 6] * nu[4]
    r = nu[5]
    tau[5] = -p[o] * e[5] - p[o + 1] * r + q[dm.D_QUAD + 5] * abs(r) * r
    for i in range(6):
        a = p[o + 7 + i]
        if a > 0.0:
            tau[i] = -a if tau[i] < -a else a if tau[i] > a else tau[i]
    pa = p[q0 + dm.SIZE:]
    if p[b0] <= 0.0:
        allocate(pa, tau, y, delta)
        return
    A = p[A0:A0 + nr * n].reshape((nr, n))
    H = p[H0:H0 + n * n].reshape((n, n))
    cf = np.zeros((2, n))
    c, f = cf[0], cf[1]
    for a in range(nr):
        b = p[W0 + a] * tau[int(p[rows0 + a])]
        for j in range(n):
            c[j] += A[a, j] * b
    lo = pa[3 + 12 * n:3 + 13 * n]
    hi = pa[3 + 13 * n:3 + 14 * n]
    box_qp(H, c, lo, hi, f)
    forces_to_commands(pa, f, y)
