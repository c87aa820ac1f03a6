"""The matrix vehicle with a unit-quaternion attitude: 13 states, no Euler singularity.

States ``x = [nu (6), x y z (3), q0 q1 q2 q3 (4)]`` (scalar-first quaternion,
body to NED); input ``u = [f (n) [N], tau_ext (6) [N, N m]]`` as the matrix
vehicle's; output ``y = tau = T f + tau_ext`` (6,).

The kinetics are eq. (1) of :func:`rda_core.laws.vehicle.nu_dot` at the zyx
angles recovered from the normalised quaternion: its restoring forces
depend on the attitude only through the third row of R, which those angles
reproduce at every attitude, theta = +-90 deg included.  Position rates
``R(q) v`` (q normalised), quaternion rates
:func:`rda_core.laws.kinematics.quaternion_dot` with the normalisation
feedback ``gain (1 - q'q) q`` (vanishes on the unit sphere).  A zero (or
non-finite) quaternion gives NaN derivatives.

Parameter vector (built by
:meth:`rda_core.vehicles.quaternion.QuaternionVehicle.parameters`)::

    [the matrix vehicle's parameter vector (rda_core.laws.vehicle), gain [1/s]]

the gain last, ``p[len(p) - 1]``.
"""

import math

from numba import njit

from rda_core.laws.kinematics import quaternion_dot, quaternion_rotation, quaternion_to_euler, rotate
from rda_core.laws.vehicle import generalised_force, nu_dot


@njit
def quaternion_vehicle(t, x, u, xv, p, dx, y):
    """Block law: x (13,), u = [f (n), tau_ext (6)], y = tau (6,) [N, N m]; dx (13,)."""
    generalised_force(p, u, y)
    gain = p[p.shape[0] - 1]
    q0, q1, q2, q3 = x[9], x[10], x[11], x[12]
    n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    if not (n2 > 0.0 and n2 < math.inf):
        for i in range(13):
            dx[i] = math.nan
        return
    phi, theta, psi = quaternion_to_euler(x[9:13])
    nu_dot(p, (x[6], x[7], x[8], phi, theta, psi), x[0:6], y, dx[0:6])
    s = 1.0 / math.sqrt(n2)
    R = quaternion_rotation((q0 * s, q1 * s, q2 * s, q3 * s))
    dx[6], dx[7], dx[8] = rotate(R, x[0], x[1], x[2])
    quaternion_dot(x[9:13], x[3], x[4], x[5], gain, dx[9:13])
