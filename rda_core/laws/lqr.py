"""LQR with integral action and an actuator-model copy (design: rda_core.control.LQR).

Deviation from the operating point ``(x0, u0)`` (vehicle states xv, any vehicle)::

    e      = xv - x0v, tracked outputs replaced by y - y_d (psi wrapped; with
             x and y tracked on a 6-DOF vehicle, [e_x, e_y] = R_z(psi)^T (p - p_d))
    u      = u0 - K_fb e[fb] - K_a (xa_hat - xa0) - K_z z
    sat(u) = clip(u, lo, hi)
    xa_hat' = A_a (xa_hat - xa0) + B_a (sat(u) - u0)       (copy of the linear actuator model)
    z'     = (y - y_d) - K_z^+ (sat(u) - u) / T_aw          (back-calculation; K_z^+ = 0 without it)
    c      = u (fin vehicles), or u [N] through the allocation's force-to-command map

Parameter vector (built by :class:`rda_core.control.LQR`)::

    [nv, na, ni, m, nfb, nout, mapped, psi_k, rot, ix, iy,
     fb (nfb), out_state (nout), out_eta (nout), x0v (nv), xa0 (na), u0 (m), lo (m), hi (m),
     K_fb (m x nfb), K_a (m x na), K_z (m x ni), K_z^+ / T_aw (ni x m), A_a (na x na), B_a (na x m),
     allocation parameters (when mapped)...]

``psi_k``, ``ix``, ``iy``: positions of psi, x, y among the outputs (-1 if absent).
"""

import math

import numpy as np
from numba import njit

from rda_core.laws.allocation import forces_to_commands
from rda_core.laws.kinematics import ssa


@njit
def lqr(t, x, u, xv, p, dx, y):
    """Block law: x = [xa_hat (na), z (ni)], u = eta_d (6,), xv the vehicle's states, y = commands (m,)."""
    nv, na, ni, m, nfb, nout = int(p[0]), int(p[1]), int(p[2]), int(p[3]), int(p[4]), int(p[5])
    mapped, psi_k, rot, ix, iy = p[6] > 0.0, int(p[7]), p[8] > 0.0, int(p[9]), int(p[10])
    fb0 = 11
    os0 = fb0 + nfb
    oe0 = os0 + nout
    x00 = oe0 + nout
    xa00 = x00 + nv
    u00 = xa00 + na
    lo0 = u00 + m
    hi0 = lo0 + m
    kf0 = hi0 + m
    ka0 = kf0 + m * nfb
    kz0 = ka0 + m * na
    kp0 = kz0 + m * ni
    aa0 = kp0 + ni * m
    ba0 = aa0 + na * na
    end = ba0 + na * m
    e = np.empty(nv)
    for i in range(nv):
        e[i] = xv[i] - p[x00 + i]
    yerr = np.empty(nout)
    for kk in range(nout):
        yerr[kk] = xv[int(p[os0 + kk])] - u[int(p[oe0 + kk])]
    if psi_k >= 0:
        yerr[psi_k] = ssa(yerr[psi_k])
    for kk in range(nout):
        e[int(p[os0 + kk])] = yerr[kk]
    if rot:
        c, s = math.cos(xv[11]), math.sin(xv[11])
        ex, ey = e[6], e[7]
        e[6] = c * ex + s * ey
        e[7] = -s * ex + c * ey
        yerr[ix] = e[6]
        yerr[iy] = e[7]
    uu = np.empty(m)
    us = np.empty(m)
    for j in range(m):
        acc = p[u00 + j]
        for a in range(nfb):
            acc -= p[kf0 + j * nfb + a] * e[int(p[fb0 + a])]
        for b in range(na):
            acc -= p[ka0 + j * na + b] * (x[b] - p[xa00 + b])
        for c_ in range(ni):
            acc -= p[kz0 + j * ni + c_] * x[na + c_]
        uu[j] = acc
        lo, hi = p[lo0 + j], p[hi0 + j]
        us[j] = lo if acc < lo else hi if acc > hi else acc
    for b in range(na):
        acc = 0.0
        for b2 in range(na):
            acc += p[aa0 + b * na + b2] * (x[b2] - p[xa00 + b2])
        for j in range(m):
            acc += p[ba0 + b * m + j] * (us[j] - p[u00 + j])
        dx[b] = acc
    for c_ in range(ni):
        acc = yerr[c_]
        for j in range(m):
            acc -= p[kp0 + c_ * m + j] * (us[j] - uu[j])
        dx[na + c_] = acc
    if mapped:
        forces_to_commands(p[end:], uu, y)
    else:
        for j in range(m):
            y[j] = uu[j]
