"""Nonlinear (Lyapunov-based) PID with restoring-force compensation (Fossen 2021, section 12.2).

For the controlled DOFs (eta~ = eta - eta_d, angles wrapped with ssa)::

    tau = g(eta) - J(eta)^T (Kp eta~ + Ki z) - Kd nu
    z'  = eta~ - delta / (Ki T_aw)        (back-calculation; z' = 0 where Ki = 0)
    c   = allocation of tau (rda_core.laws.allocation)

g is that of the design model; delta the unachieved force in NED coordinates.

Parameter vector (built by :class:`rda_core.control.NonlinearPID`)::

    [k, idx (k), Kp (k), Ki (k), Kd (k), aw (k), design model (86), allocation parameters...]

``aw_j = 1 / (Ki_j T_aw)`` (0 without anti-windup or where Ki_j = 0).
"""

import numpy as np
from numba import njit

from rda_core.laws import design_model as dm
from rda_core.laws.allocation import allocate
from rda_core.laws.kinematics import rotation_of, ssa, trig


@njit
def nonlinear_pid(t, x, u, xv, p, dx, y):
    """Block law: x = z (k,), u = eta_d (6,), xv the vehicle's 12 states, y = commands."""
    k = int(p[0])
    nu = xv[0:6]
    eta = xv[6:12]
    w = np.zeros((3, 6))          # one work buffer: feedback, tau, delta
    fb, tau, delta = w[0], w[1], w[2]
    tr = trig(eta[3], eta[4], eta[5])
    R = rotation_of(tr)
    q = p[1 + 5 * k:1 + 5 * k + dm.SIZE]
    g = dm.restoring_of(q, tr)
    for i in range(6):
        tau[i] = g[i]
    for j in range(k):
        i = int(p[1 + j])
        e = eta[i] - u[i]
        if i >= 3:
            e = ssa(e)
        dx[j] = e
        fb[i] = p[1 + k + j] * e + p[1 + 2 * k + j] * x[j]
        tau[i] -= p[1 + 3 * k + j] * nu[i]
    dm.subtract_jt(R, tr, fb, tau)
    allocate(p[1 + 5 * k + dm.SIZE:], tau, y, delta)
    d = dm.ned_delta(R, delta)
    for j in range(k):
        i = int(p[1 + j])
        if p[1 + 2 * k + j] > 0.0:
            dx[j] -= d[i] * p[1 + 4 * k + j]
        else:
            dx[j] = 0.0
