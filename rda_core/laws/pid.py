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

from rda_core.laws.allocation import allocate_at
from rda_core.laws.kinematics import eta_dot_of, rotate_back, rotation_of, ssa, trig


@njit
def pid(t, x, u, xv, p, dx, y):
    """Block law of the paper's PID: x = xi (k,), u = eta_d (6,), xv the vehicle's 12 states, y = commands."""
    k = int(p[0])
    tr = trig(xv[9], xv[10], xv[11])
    # work: eta' (0:6) | f, then tau (6:12) | delta (12:18)
    w = np.zeros(18)
    eta_dot_of(tr, xv, w)
    for j in range(k):
        i = int(p[1 + j])
        e = u[i] - xv[6 + i]
        if i >= 3:
            e = ssa(e)
        dx[j] = e
        w[6 + i] = p[1 + k + j] * e + p[1 + 2 * k + j] * x[j] - p[1 + 3 * k + j] * w[i]
    w[6], w[7], w[8] = rotate_back(rotation_of(tr), w[6], w[7], w[8])
    allocate_at(p, 1 + 4 * k, w[6:12], y, w[12:18])
