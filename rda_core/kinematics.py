"""Attitude kinematics: Euler angles (zyx convention) and unit quaternions.

Notation follows Fossen (2021) and the RDA paper, eq. (3)-(5):
``eta = [x, y, z, phi, theta, psi]`` in NED (m, rad) and
``nu = [u, v, w, p, q, r]`` in the body frame (m/s, rad/s).

The paper's eq. (4) misprints J1[1, 2]; here it is the orthonormal
``-c(psi) s(phi) + s(theta) s(psi) c(phi)`` (Fossen 2021, eq. 2.18).  The
matrices are evaluated from the laws of :mod:`rda_core.laws.kinematics`
(their one definition); these functions add the numpy interface and the
:class:`SingularityError` at the Euler singularity.
"""

import math

import numpy as np

from rda_core.errors import ConfigurationError, SingularityError

#: |cos(theta)| below this is treated as the Euler singularity
#: (theta within about 0.057 deg of +-90 deg): T(theta) would amplify
#: rates by more than 1000x.
COS_THETA_MIN = 1e-3


def _law(name, arguments):
    """A disk-cached entry point of :mod:`rda_core.laws.kinematics` (numba is imported on first use)."""
    from rda_core.jit import cached_function
    return cached_function(f"rda_core.laws.kinematics:{name}", arguments)


def ssa(angle):
    """Smallest signed angle: wrap to [-pi, pi).

    Parameters
    ----------
    angle : float or array_like
        Angle(s) [rad].

    Returns
    -------
    float or ndarray
        The equivalent angle(s) in [-pi, pi) [rad].
    """
    if np.ndim(angle) == 0:
        return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def S(a):
    """Skew-symmetric cross-product matrix: ``S(a) @ b == np.cross(a, b)``.

    Parameters
    ----------
    a : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (3, 3)
    """
    a1, a2, a3 = (float(v) for v in a)
    return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [-a2, a1, 0.0]])


def Rzyx(phi, theta, psi):
    """Rotation matrix from body to NED, zyx Euler angles (eq. 4, corrected).

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch, yaw [rad].

    Returns
    -------
    ndarray, shape (3, 3)
        Orthonormal, det = +1.  ``v_ned = Rzyx(...) @ v_body``.
    """
    rotation = _law("rotation", "phi, theta, psi")
    return np.array(rotation(float(phi), float(theta), float(psi))).reshape(3, 3)


def _check_theta(theta):
    c = math.cos(theta)
    if abs(c) < COS_THETA_MIN:
        raise SingularityError(
            f"theta = {math.degrees(theta):.4f} deg: Euler-angle kinematics are singular "
            f"at +-90 deg (|cos theta| = {abs(c):.2e} < {COS_THETA_MIN:g}); "
            "use the quaternion attitude state instead")
    return c


def Tzyx(phi, theta):
    """Euler-angle rate transformation (eq. 5): ``Theta_dot = Tzyx @ [p, q, r]``.

    Parameters
    ----------
    phi, theta : float
        Roll and pitch [rad].

    Returns
    -------
    ndarray, shape (3, 3)

    Raises
    ------
    SingularityError
        If ``|cos(theta)| < COS_THETA_MIN``.
    """
    attitude_transform = _law("attitude_transform", "phi, theta")
    _check_theta(theta)
    return np.array(attitude_transform(float(phi), float(theta))).reshape(3, 3)


def J(eta):
    """Kinematic transformation ``eta_dot = J(eta) @ nu`` (eq. 3).

    Parameters
    ----------
    eta : array_like, shape (6,)
        ``[x, y, z, phi, theta, psi]`` [m, rad]; only the angles are used.

    Returns
    -------
    ndarray, shape (6, 6)
        Block diagonal ``[[Rzyx, 0], [0, Tzyx]]``.

    Raises
    ------
    SingularityError
        At theta = +-90 deg.
    """
    phi, theta, psi = float(eta[3]), float(eta[4]), float(eta[5])
    out = np.zeros((6, 6))
    out[3:, 3:] = Tzyx(phi, theta)
    out[:3, :3] = Rzyx(phi, theta, psi)
    return out


# --------------------------------------------------------------------------- quaternions
# q = [eta, eps1, eps2, eps3] (scalar first), unit norm, body-to-NED rotation.

def euler_to_quat(phi, theta, psi):
    """Unit quaternion (scalar first) of the zyx Euler angles [rad]."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ])


def quat_to_euler(q):
    """zyx Euler angles ``(phi, theta, psi)`` [rad] of a quaternion (normalised first).

    At theta = +-90 deg roll and yaw are not separable; the returned pair then
    is one valid choice (theta exact), with no exception raised.
    """
    quaternion_to_euler = _law("quaternion_to_euler", "q")
    return quaternion_to_euler(quat_normalize(q))


def quat_normalize(q):
    """Return ``q / |q|``; raise :class:`ConfigurationError` for a zero quaternion."""
    q = np.asarray(q, dtype=float)
    n = math.sqrt(float(q @ q))
    if n == 0.0 or not math.isfinite(n):
        raise ConfigurationError(f"quaternion {q} cannot be normalised (norm {n})")
    return q / n


def Rquat(q):
    """Rotation matrix body->NED of a unit quaternion ``[eta, eps1, eps2, eps3]``."""
    quaternion_rotation = _law("quaternion_rotation", "q")
    return np.array(quaternion_rotation(np.ascontiguousarray(q, dtype=float))).reshape(3, 3)


def Tquat(q):
    """Quaternion rate matrix: ``q_dot = Tquat(q) @ [p, q, r]`` (4 x 3)."""
    e0, e1, e2, e3 = (float(v) for v in q)
    return 0.5 * np.array([
        [-e1, -e2, -e3],
        [e0, -e3, e2],
        [e3, e0, -e1],
        [-e2, e1, e0],
    ])


def quat_dot(q, omega, gain=0.0):
    """Quaternion derivative for body rates ``omega = [p, q, r]`` [rad/s].

    Parameters
    ----------
    q : array_like, shape (4,)
    omega : array_like, shape (3,)
    gain : float, optional
        Normalisation feedback ``gain * (1 - q'q) q`` [1/s] that pulls a
        numerically drifting quaternion back to unit norm (0 disables it).
    """
    quaternion_dot = _law("quaternion_dot", "q, p, qq, r, gain, out")
    out = np.empty(4)
    w = np.asarray(omega, dtype=float)
    quaternion_dot(np.ascontiguousarray(q, dtype=float), float(w[0]), float(w[1]), float(w[2]), float(gain), out)
    return out
