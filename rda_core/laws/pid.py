"""The RDA paper's PID position/heading law.

For the controlled DOFs (default x, y, z, psi)::

    e    = eta_d - eta              (angles wrapped with ssa)
    xi'  = e                        (integrator states)
    e'   = -(J(eta) nu)             (derivative on the measurement: no kick on set-point steps)
    f    = Kp e + Ki xi + Kd e'     (NED forces and Euler-angle moments)
    tau_d = [R(Theta)^T f_xyz, f_phi, f_theta, f_psi]
    c    = T^+ tau_d                (allocation, see rda_core.laws.allocation)

Parameter vector (built by :class:`rda_core.control.PID`)::

    [k, idx (k), Kp (k), Ki (k), Kd (k), allocation parameters...]
"""

import numpy as np
from numba import njit

from rda_core.laws.allocation import allocate
from rda_core.laws.kinematics import eta_dot_of, rotate_back, rotation_of, ssa, trig


@njit
def pid(t, x, u, xv, p, dx, y):
    """Block law of the paper's PID: x = xi (k,), u = eta_d (6,), xv the vehicle's 12 states, y = commands."""
    k = int(p[0])
    eta = xv[6:12]
    tr = trig(eta[3], eta[4], eta[5])
    ed = np.empty(6)
    eta_dot_of(tr, xv[0:6], ed)
    f = np.zeros(6)
    for j in range(k):
        i = int(p[1 + j])
        e = u[i] - eta[i]
        if i >= 3:
            e = ssa(e)
        dx[j] = e
        f[i] = p[1 + k + j] * e + p[1 + 2 * k + j] * x[j] - p[1 + 3 * k + j] * ed[i]
    R = rotation_of(tr)
    tau = np.empty(6)
    tau[0], tau[1], tau[2] = rotate_back(R, f[0], f[1], f[2])
    tau[3:] = f[3:]
    delta = np.empty(6)
    allocate(p[1 + 4 * k:], tau, y, delta)
