"""Hybrid passivity-based / sliding-mode law (Slotine & Li), plain or on the integral surface.

eta~ = eta - eta_d (angles wrapped), zero on the uncontrolled DOFs::

    plain:     eta_r' = -v_max tanh(Lambda eta~ / v_max)     (-Lambda eta~ where v_max is unlimited)
               eta_r'' = -Lambda (1 - tanh^2) eta'
    integral:  eta_r' = -2 Lambda eta~ - Lambda^2 z,  eta_r'' = -2 Lambda eta' - Lambda^2 eta~
               z' = eta~ - delta / (k_z T_aw)
    s      = eta' - eta_r'
    nu_r   = [R^T eta_r'_xyz, T^-1 eta_r'_ang]
    nu_r'  = [R^T eta_r''_xyz - omega x nu_r_xyz, T^-1 eta_r''_ang]   (d T^-1/dt neglected)
    tau    = M nu_r' + C(nu) nu_r + D(nu) nu_r + g(eta) - J^T (K_d s + K_s sat(s / phi))

with M, C (skew-symmetric parametrisation of M), D = D_lin + diag(D_quad |nu|)
and g of the design model.

Parameter vector (built by :class:`rda_core.control.SlidingMode` /
:class:`~rda_core.control.PIDSlidingMode`)::

    [k, integral, idx (k), Lambda (k), K_d (k), K_s (k), phi (k), v_max (k), aw (k),
     design model (86), allocation parameters...]

``v_max_j <= 0`` means unlimited; ``aw_j = 1 / (k_z T_aw)`` (0 without anti-windup).
"""

import math

import numpy as np
from numba import njit

from rda_core.laws import design_model as dm
from rda_core.laws.allocation import allocate
from rda_core.laws.kinematics import eta_dot_of, rotate_back, rotation_of, ssa, trig
from rda_core.laws.vehicle import coriolis_times


@njit
def sliding_mode(t, x, u, xv, p, dx, y):
    """Block law: x = z (k,) on the integral surface, else none; u = eta_d (6,); y = commands."""
    k = int(p[0])
    integral = p[1] > 0.0
    o = 2
    nu = xv[0:6]
    eta = xv[6:12]
    tr = trig(eta[3], eta[4], eta[5])
    R = rotation_of(tr)
    w = np.zeros((9, 6))          # one work buffer: eta', eta_r', eta_r'', feedback, eta~, nu_r, nu_r', tau, delta
    etad, er_d, er_dd, fb, e6, nu_r, nrd, tau, delta = w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8]
    eta_dot_of(tr, nu, etad)
    for j in range(k):
        i = int(p[o + j])
        lam = p[o + k + j]
        e = eta[i] - u[i]
        if i >= 3:
            e = ssa(e)
        e6[i] = e
        if integral:
            er_d[i] = -2.0 * lam * e - lam * lam * x[j]
            er_dd[i] = -2.0 * lam * etad[i] - lam * lam * e
        else:
            vm = p[o + 5 * k + j]
            if vm > 0.0:
                th = math.tanh(lam * e / vm)
                er_d[i] = -vm * th
                er_dd[i] = -lam * (1.0 - th * th) * etad[i]
            else:
                er_d[i] = -lam * e
                er_dd[i] = -lam * etad[i]
        s = etad[i] - er_d[i]
        sat = s / p[o + 4 * k + j]
        sat = -1.0 if sat < -1.0 else 1.0 if sat > 1.0 else sat
        fb[i] = p[o + 2 * k + j] * s + p[o + 3 * k + j] * sat
    Ti = dm.inverse_attitude_transform(tr)
    nu_r[0], nu_r[1], nu_r[2] = rotate_back(R, er_d[0], er_d[1], er_d[2])
    nu_r[3] = Ti[0] * er_d[3] + Ti[1] * er_d[4] + Ti[2] * er_d[5]
    nu_r[4] = Ti[3] * er_d[3] + Ti[4] * er_d[4] + Ti[5] * er_d[5]
    nu_r[5] = Ti[6] * er_d[3] + Ti[7] * er_d[4] + Ti[8] * er_d[5]
    a0, a1, a2 = rotate_back(R, er_dd[0], er_dd[1], er_dd[2])
    pw, qw, rw = nu[3], nu[4], nu[5]
    # d/dt (R^T v) = R^T v' - omega x (R^T v)
    nrd[0] = a0 - (qw * nu_r[2] - rw * nu_r[1])
    nrd[1] = a1 - (rw * nu_r[0] - pw * nu_r[2])
    nrd[2] = a2 - (pw * nu_r[1] - qw * nu_r[0])
    nrd[3] = Ti[0] * er_dd[3] + Ti[1] * er_dd[4] + Ti[2] * er_dd[5]
    nrd[4] = Ti[3] * er_dd[3] + Ti[4] * er_dd[4] + Ti[5] * er_dd[5]
    nrd[5] = Ti[6] * er_dd[3] + Ti[7] * er_dd[4] + Ti[8] * er_dd[5]
    q0 = o + 7 * k
    q = p[q0:q0 + dm.SIZE]
    M = q[dm.M_:dm.M_ + 36].reshape((6, 6))
    Dl = q[dm.D_LIN:dm.D_LIN + 36].reshape((6, 6))
    c = coriolis_times(M, nu, nu_r)
    g = dm.restoring_of(q, tr)
    for i in range(6):
        acc = c[i] + g[i] + q[dm.D_QUAD + i] * abs(nu[i]) * nu_r[i]
        for jj in range(6):
            acc += M[i, jj] * nrd[jj] + Dl[i, jj] * nu_r[jj]
        tau[i] = acc
    dm.subtract_jt(R, tr, fb, tau)
    allocate(p[q0 + dm.SIZE:], tau, y, delta)
    if integral:
        d = dm.ned_delta(R, delta)
        for j in range(k):
            i = int(p[o + j])
            dx[j] = e6[i] - d[i] * p[o + 6 * k + j]
