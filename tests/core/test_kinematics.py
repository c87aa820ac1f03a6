"""Kinematics: rotation matrices, Euler rates, quaternions, ssa."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rda_core import SingularityError
from rda_core import kinematics as kin

angles = st.floats(-math.pi, math.pi, allow_nan=False)
pitch = st.floats(-1.5, 1.5, allow_nan=False)


@given(angles, angles, angles)
def test_rzyx_orthonormal_det_one(phi, theta, psi):
    R = kin.Rzyx(phi, theta, psi)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)


def test_rzyx_erratum_entry():
    # the paper prints c(theta) as the last factor of J1[1, 2]; the correct entry has c(phi)
    phi, theta, psi = 0.3, -0.4, 1.1
    R = kin.Rzyx(phi, theta, psi)
    expected = -math.cos(psi) * math.sin(phi) + math.sin(theta) * math.sin(psi) * math.cos(phi)
    assert R[1, 2] == pytest.approx(expected, abs=1e-15)
    # composition of elementary rotations Rz(psi) Ry(theta) Rx(phi)
    c, s = math.cos, math.sin
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    np.testing.assert_allclose(R, Rz @ Ry @ Rx, atol=1e-15)


@settings(max_examples=50)
@given(angles, pitch, angles, st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_tzyx_matches_finite_difference_of_rotation(phi, theta, psi, omega):
    """Theta' = T(Theta) omega must satisfy R' = R S(omega) (central difference)."""
    omega = np.array(omega)
    rates = kin.Tzyx(phi, theta) @ omega
    h = 1e-6
    Rp = kin.Rzyx(*(np.array([phi, theta, psi]) + h * rates))
    Rm = kin.Rzyx(*(np.array([phi, theta, psi]) - h * rates))
    dR = (Rp - Rm) / (2 * h)
    np.testing.assert_allclose(dR, kin.Rzyx(phi, theta, psi) @ kin.S(omega), atol=1e-6 * (1 + abs(rates).max()))


@pytest.mark.parametrize("theta_deg", [90.0, -90.0, 89.99, -89.99])
def test_singularity_error_at_pitch_90(theta_deg):
    theta = math.radians(theta_deg)
    with pytest.raises(SingularityError, match="theta"):
        kin.Tzyx(0.1, theta)
    with pytest.raises(SingularityError):
        kin.J([0, 0, 0, 0.1, theta, 0.2])
    # inside compiled right-hand sides the law gives NaN rates, which simulate reports as singular
    from rda_core.laws.kinematics import eta_dot
    out = np.empty(6)
    eta_dot(np.array([0, 0, 0, 0.1, theta, 0.2]), np.array([1.0, 0, 0, 0, 0.1, 0]), out)
    assert np.all(np.isfinite(out[:3])) and np.all(np.isnan(out[3:4]))


def test_j_block_structure_and_eta_dot_law():
    eta = [1.0, 2.0, 3.0, 0.2, -0.3, 0.9]
    nu = [0.5, -0.2, 0.1, 0.05, -0.02, 0.03]
    J = kin.J(eta)
    np.testing.assert_array_equal(J[:3, 3:], 0)
    np.testing.assert_array_equal(J[3:, :3], 0)
    from rda_core.laws.kinematics import eta_dot
    out = np.empty(6)
    eta_dot(np.array(eta), np.array(nu), out)
    np.testing.assert_allclose(out, J @ nu, atol=1e-15)


@given(st.floats(-50, 50))
def test_ssa_wraps_into_range(a):
    w = kin.ssa(a)
    assert -math.pi <= w < math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)


def test_ssa_array_and_S():
    np.testing.assert_allclose(kin.ssa(np.array([3 * math.pi / 2, -3 * math.pi / 2])),
                               [-math.pi / 2, math.pi / 2])
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(kin.S(a) @ b, np.cross(a, b))
    np.testing.assert_allclose(kin.S(a), -kin.S(a).T)


@given(angles, st.floats(-1.55, 1.55), angles)
def test_quaternion_round_trip(phi, theta, psi):
    q = kin.euler_to_quat(phi, theta, psi)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(kin.Rquat(q), kin.Rzyx(phi, theta, psi), atol=1e-12)
    back = kin.quat_to_euler(q)
    np.testing.assert_allclose(kin.Rzyx(*back), kin.Rzyx(phi, theta, psi), atol=1e-9)


def test_quaternion_normalisation():
    q = kin.quat_normalize([2.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(q, [1, 0, 0, 0])
    with pytest.raises(ValueError):
        kin.quat_normalize([0, 0, 0, 0])
    # the normalisation feedback pulls |q| back towards 1 and vanishes on the sphere
    qd = kin.quat_dot([1.1, 0, 0, 0], [0, 0, 0], gain=1.0)
    assert qd[0] < 0
    np.testing.assert_allclose(kin.quat_dot([1, 0, 0, 0], [0, 0, 0], gain=5.0), 0)


def test_quaternion_kinematics_through_pitch_90():
    """A constant pitch rate carries the quaternion through theta = 90 deg exactly."""
    from scipy.integrate import solve_ivp
    rate = 0.5  # rad/s
    t_end = math.pi / rate  # pitch 0 -> 180 deg, through 90 deg at t = pi / (2 rate)
    sol = solve_ivp(lambda t, q: kin.quat_dot(q, [0, rate, 0]), (0, t_end), [1, 0, 0, 0],
                    rtol=1e-10, atol=1e-12, dense_output=True)
    t90 = math.pi / (2 * rate)
    q90 = sol.sol(t90)
    np.testing.assert_allclose(q90, [math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0], atol=1e-8)
    assert kin.quat_to_euler(q90)[1] == pytest.approx(math.pi / 2, abs=1e-4)
    np.testing.assert_allclose(sol.y[:, -1], [0, 0, 1, 0], atol=1e-8)
