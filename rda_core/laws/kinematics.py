"""Attitude kinematics laws: R(Theta), T(Theta), eta' = J(eta) nu, quaternions.

zyx Euler angles (Fossen 2021, eqs. 2.18 and 2.41; the RDA paper's eq. (4)
with its J1[1, 2] misprint corrected to ``-c(psi) s(phi) + s(theta) s(psi) c(phi)``,
which makes R orthonormal).  At ``|cos theta| < COS_THETA_MIN`` the Euler-angle
rates are undefined: the laws then give NaN, which the simulation reports as
a singular attitude.  Small fixed-size results are returned as tuples (no
heap allocation inside a right-hand side).
"""

import math

from numba import njit

#: |cos(theta)| below this is the Euler singularity (theta within ~0.057 deg of +-90 deg)
COS_THETA_MIN = 1e-3


@njit
def trig(phi, theta, psi):
    """(sin phi, cos phi, sin theta, cos theta, sin psi, cos psi): computed once per evaluation."""
    return math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)


@njit
def rotation_of(tr):
    """R(Theta), body to NED, as the row-major 9-tuple (r00, r01, ..., r22), from ``trig``."""
    sf, cf, st, ct, sp, cp = tr
    return (cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
            sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,
            -st, ct * sf, ct * cf)


@njit
def rotation(phi, theta, psi):
    """R(Theta), body to NED, as the row-major 9-tuple (r00, r01, ..., r22)."""
    return rotation_of(trig(phi, theta, psi))


@njit
def rotate(R, a0, a1, a2):
    """R a (3-tuple) for R a rotation 9-tuple."""
    return (R[0] * a0 + R[1] * a1 + R[2] * a2,
            R[3] * a0 + R[4] * a1 + R[5] * a2,
            R[6] * a0 + R[7] * a1 + R[8] * a2)


@njit
def rotate_back(R, a0, a1, a2):
    """R^T a (3-tuple): an NED vector in body axes."""
    return (R[0] * a0 + R[3] * a1 + R[6] * a2,
            R[1] * a0 + R[4] * a1 + R[7] * a2,
            R[2] * a0 + R[5] * a1 + R[8] * a2)


@njit
def attitude_transform_of(tr):
    """T(Theta) (Euler-angle rates = T omega) as a row-major 9-tuple, from ``trig``; NaN at the singularity."""
    sf, cf, st, ct = tr[0], tr[1], tr[2], tr[3]
    if abs(ct) < COS_THETA_MIN:
        ct = math.nan
    return (1.0, sf * st / ct, cf * st / ct,
            0.0, cf, -sf,
            0.0, sf / ct, cf / ct)


@njit
def attitude_transform(phi, theta):
    """T(Theta) as a row-major 9-tuple; NaN at the singularity."""
    return attitude_transform_of(trig(phi, theta, 0.0))


@njit
def eta_dot_of(tr, nu, out):
    """Write eta' = J(eta) nu (6,) into out [m/s, rad/s], from ``trig`` of eta's angles."""
    eta_dot_into(tr, nu, out, 0)


@njit
def eta_dot_into(tr, nu, out, o):
    """Write eta' = J(eta) nu into out[o:o + 6] (nu read from nu[0:6])."""
    R = rotation_of(tr)
    Tt = attitude_transform_of(tr)
    out[o], out[o + 1], out[o + 2] = rotate(R, nu[0], nu[1], nu[2])
    out[o + 3], out[o + 4], out[o + 5] = rotate(Tt, nu[3], nu[4], nu[5])


@njit
def eta_dot(eta, nu, out):
    """Write eta' = J(eta) nu (6,) into out [m/s, rad/s]."""
    eta_dot_of(trig(eta[3], eta[4], eta[5]), nu, out)


@njit
def ssa(angle):
    """Smallest signed angle in [-pi, pi) [rad]."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit
def quaternion_rotation(q):
    """R(q) (body to NED) of a unit quaternion q = [eta, eps1, eps2, eps3] as a row-major 9-tuple."""
    e0, e1, e2, e3 = q[0], q[1], q[2], q[3]
    return (1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e3 * e0), 2 * (e1 * e3 + e2 * e0),
            2 * (e1 * e2 + e3 * e0), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e1 * e0),
            2 * (e1 * e3 - e2 * e0), 2 * (e2 * e3 + e1 * e0), 1 - 2 * (e1 * e1 + e2 * e2))


@njit
def quaternion_dot(q, p, qq, r, gain, out):
    """Write q' = 1/2 T(q) omega + gain (1 - q'q) q into out (4,) (Fossen 2021, eqs. 2.69 and 2.88)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    k = gain * (1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3))
    out[0] = 0.5 * (-q1 * p - q2 * qq - q3 * r) + k * q0
    out[1] = 0.5 * (q0 * p - q3 * qq + q2 * r) + k * q1
    out[2] = 0.5 * (q3 * p + q0 * qq - q1 * r) + k * q2
    out[3] = 0.5 * (-q2 * p + q1 * qq + q0 * r) + k * q3


@njit
def quaternion_to_euler(q):
    """zyx angles (phi, theta, psi) [rad] of a quaternion (normalised here)."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    e = (q[0] / n, q[1] / n, q[2] / n, q[3] / n)
    R = quaternion_rotation(e)
    theta = -math.asin(max(-1.0, min(1.0, R[6])))
    return math.atan2(R[7], R[8]), theta, math.atan2(R[3], R[0])
