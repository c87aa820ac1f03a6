"""The DSRV diving law (Healey 1992): states [w, q, x, z, theta] (+ delta_s with the stern-plane lag).

Equations and modelling choices: :mod:`rda_core.vehicles.dsrv` (module
docstring); this is their one implementation.  Input ``u = [delta_s_c]``
[rad]; no output signal.

Parameter vector (built by :meth:`rda_core.vehicles.dsrv.DSRV.parameters`)::

    [m, I_y, Z_wdot, Z_qdot, M_wdot, M_qdot, Z_w, Z_q, M_w, M_q, M_theta_U2, Z_delta, M_delta,
     U0, delta_max, T]

the coefficients as in MSS ``DSRV.m`` (used directly on the dimensional
states), ``U0`` the constant surge speed [m/s], ``delta_max`` the stern-plane
limit [rad] and ``T`` the stern-plane time constant [s]: ``T > 0`` gives the
6-state model with the fin angle ``x[5]`` as a state, ``T = 0`` the ideal
5-state model (the saturated command is the fin angle).
"""

import math

from numba import njit

from rda_core.laws.thrusters import saturate

(MASS, I_Y, Z_WDOT, Z_QDOT, M_WDOT, M_QDOT, Z_W, Z_Q, M_W, M_Q, M_THETA_U2, Z_DELTA, M_DELTA,
 U0, DELTA_MAX, T_LAG) = range(16)
PARAMETER_COUNT = 16
#: the coefficient names of p[0:13] (keys of rda_core.vehicles.dsrv.COEFFICIENTS)
COEFFICIENT_NAMES = ("m", "I_y", "Z_wdot", "Z_qdot", "M_wdot", "M_qdot", "Z_w", "Z_q", "M_w", "M_q",
                     "M_theta_U2", "Z_delta", "M_delta")


@njit
def dsrv(t, x, u, xv, p, dx, y):
    """Block law of the DSRV: x (5,) or (6,) with the lag, u = [delta_s_c] [rad]; dx like x; y unused."""
    m11 = p[MASS] - p[Z_WDOT]
    m12 = -p[Z_QDOT]
    m21 = -p[M_WDOT]
    m22 = p[I_Y] - p[M_QDOT]
    det = m11 * m22 - m12 * m21
    U, dmax, tc = p[U0], p[DELTA_MAX], p[T_LAG]
    w, q, theta = x[0], x[1], x[4]
    cmd = saturate(u[0], -dmax, dmax)
    delta = saturate(x[5], -dmax, dmax) if tc > 0.0 else cmd
    M_theta = p[M_THETA_U2] / (U * U + w * w)
    f1 = p[Z_Q] * q + p[Z_W] * w + p[Z_DELTA] * delta
    f2 = p[M_Q] * q + p[M_W] * w + M_theta * theta + p[M_DELTA] * delta
    sth, cth = math.sin(theta), math.cos(theta)
    dx[0] = (m22 * f1 - m12 * f2) / det
    dx[1] = (m11 * f2 - m21 * f1) / det
    dx[2] = U * cth + w * sth
    dx[3] = -U * sth + w * cth
    dx[4] = q
    if tc > 0.0:
        dx[5] = (cmd - x[5]) / tc
