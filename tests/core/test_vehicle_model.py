"""The 6-DOF matrix model of RRC ROV II: numbers, invariants and physics."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import rda_core as rda
from rda_core.vehicles.schema import parse

vec6 = st.lists(st.floats(-3, 3, allow_nan=False), min_size=6, max_size=6).map(np.array)


def test_rrc_numbers_from_the_paper(rov):
    # eq. (6): M = M_RB + M_A with the paper's inertia (products with their sign flip)
    M = rov.M
    assert M[0, 0] == pytest.approx(113.2 + 0.6)
    assert M[1, 1] == pytest.approx(113.2 + 107)
    assert M[2, 2] == pytest.approx(113.2 + 107)
    assert M[3, 3] == pytest.approx(6.100 + 0.0023)
    assert M[4, 4] == pytest.approx(5.980 + 6.23)
    assert M[5, 5] == pytest.approx(9.590 + 6.23)
    assert M[3, 5] == pytest.approx(0.185) and M[3, 4] == pytest.approx(0.00016)
    assert M[4, 5] == pytest.approx(-0.0006)
    np.testing.assert_array_equal(M[:3, 3:], 0)  # origin at CG: block diagonal
    assert rov.W == rov.B == 1110.5
    np.testing.assert_array_equal(rov.r_B, [0, 0, -0.048])
    # eq. (2) from its parameters
    a, b, g, d, e = 0.017, math.radians(45), 0.31, 0.293, 0.016
    T = np.array([[1, 1, 0, 0], [0, 0, math.sin(b), -math.sin(b)], [0, 0, math.cos(b), math.cos(b)],
                  [0, 0, -d, d], [-e, -e, -a * math.cos(b), -a * math.cos(b)],
                  [g, -g, a * math.sin(b), -a * math.sin(b)]])
    np.testing.assert_allclose(rov.T, T, rtol=0, atol=1e-15)
    assert rov.actuated_dofs == ("u", "v", "w", "r")
    assert np.linalg.matrix_rank(rov.T) == 4


def test_mass_matrix_symmetric_positive_definite(rov):
    for M in (rov.M, rov.M_RB):
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


@given(vec6)
def test_coriolis_skew_symmetric_and_workless(nu):
    rov = rda.vehicles.load("rrc_rov2")
    for C in (rov.C(nu), rov.C_RB(nu), rov.C_A(nu)):
        np.testing.assert_allclose(C, -C.T, atol=1e-12)
        assert abs(nu @ C @ nu) <= 1e-9 * (1 + nu @ nu) * np.abs(C).max()


def test_coriolis_rigid_body_against_fossen_closed_form():
    """C_RB for r_G != 0 against Fossen (2021) eq. 3.55 written out by hand."""
    data = {"schema_version": 1, "name": "box",
            "rigid_body": {"mass": 10.0, "r_G": [0.1, -0.05, 0.2], "Ixx": 2.0, "Iyy": 3.0, "Izz": 4.0},
            "hydrostatics": {"B": 98.1}, "thrusters": {"T": np.eye(6).tolist(), "max_force": 1.0}}
    veh = rda.vehicles.MatrixVehicle(parse(data))
    m, rg = 10.0, np.array([0.1, -0.05, 0.2])
    nu = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.25])
    _v1, v2 = nu[:3], nu[3:]
    S = rda.kinematics.S
    Io = veh.M_RB[3:, 3:]
    C = np.zeros((6, 6))
    C[:3, :3] = m * S(v2)
    C[:3, 3:] = -m * S(v2) @ S(rg)
    C[3:, :3] = m * S(rg) @ S(v2)
    C[3:, 3:] = -S(Io @ v2)
    # Fossen's velocity-independent-of-v1 form and the momentum form give the same C nu
    np.testing.assert_allclose(veh.C_RB(nu) @ nu, C @ nu, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(vec6, vec6, vec6)
def test_fast_kernel_matches_matrix_form(eta, nu, tau):
    rov = rda.vehicles.load("rrc_rov2")
    eta = eta * np.array([10, 10, 10, 0.4, 0.4, 1.0])
    ref = np.linalg.solve(rov.M, 100 * tau - rov.C(nu) @ nu - rov.D(nu) @ nu - rov.g(eta))
    np.testing.assert_allclose(rov.nu_dot(eta, nu, 100 * tau), ref, rtol=1e-10, atol=1e-10)


def test_fast_kernel_with_current_matches_matrix_form(rov):
    rng = np.random.default_rng(3)
    cur = rda.Current.from_degrees(0.7, 40.0, w=0.05)
    for _ in range(5):
        eta, nu, tau = rng.normal(size=6) * 0.5, rng.normal(size=6), rng.normal(size=6) * 50
        nu_c = rov.nu_c(eta, cur)
        nu_r = nu - nu_c
        nu_c_dot = np.concatenate([-np.cross(nu[3:], nu_c[:3]), np.zeros(3)])
        rhs = tau - rov.C_RB(nu) @ nu - rov.C_A(nu_r) @ nu_r - rov.D(nu_r) @ nu_r - rov.g(eta) + rov.M_A @ nu_c_dot
        np.testing.assert_allclose(rov.nu_dot(eta, nu, tau, current=cur), np.linalg.solve(rov.M, rhs),
                                   rtol=1e-10, atol=1e-12)


def test_drifts_with_the_current(rov):
    """Released at rest in a 0.5 m/s current, the ROV accelerates to the water's speed."""
    cur = rda.Current.from_degrees(0.5, 90.0)  # flowing east
    res = rda.simulate(rov, 60.0, current=cur, actuators=None)
    assert res["y"][-1] > 10.0
    # NED velocity of the vehicle approaches (0, 0.5, 0)
    nu_end = res.nu[-1]
    v_ned = rda.kinematics.Rzyx(*res.eta[-1, 3:]) @ nu_end[:3]
    np.testing.assert_allclose(v_ned, [0, 0.5, 0], atol=5e-3)


def test_damping_positive_and_restoring_spot_values(rov):
    nu = np.array([0.5, -0.3, 0.2, 0.1, -0.1, 0.05])
    D = rov.D(nu)
    assert np.all(np.linalg.eigvalsh(0.5 * (D + D.T)) > 0)
    assert D[0, 0] == pytest.approx(252.98 + 423 * 0.5)
    g = rov.g([0, 0, 0, math.radians(10), 0, 0])
    # roll moment = BG W sin(phi) with B above G (self-righting)
    assert g[3] == pytest.approx(0.048 * 1110.5 * math.sin(math.radians(10)))
    np.testing.assert_allclose(g[[0, 1, 2, 4, 5]], 0, atol=1e-12)


def test_vehicle_is_immutable(rov):
    with pytest.raises(AttributeError):
        rov.mass = 1.0
    with pytest.raises(ValueError):
        rov.M[0, 0] = 1.0


def _conservative(data):
    """RRC ROV II with D = 0 and g = 0 (B at G, W = B)."""
    data["damping"] = {}
    data["hydrostatics"]["r_B"] = [0.0, 0.0, 0.0]
    return rda.vehicles.MatrixVehicle(parse(data))


def test_kinetic_energy_conserved_without_damping_and_restoring(rov_data):
    veh = _conservative(rov_data)
    nu0 = np.random.default_rng(7).normal(size=6) * np.array([0.5, 0.5, 0.5, 0.3, 0.3, 0.3])
    x0 = np.concatenate([nu0, np.zeros(6)])
    res = rda.simulate(veh, 60.0, x0, actuators=None, method="DOP853", rtol=1e-11, atol=1e-12)
    E = np.array([veh.energy(nu) for nu in res.nu])
    assert np.abs(E / E[0] - 1).max() < 1e-6
    # and the motion is not trivial: the velocities do change (Coriolis exchanges energy)
    assert np.abs(res.nu[-1] - nu0).max() > 0.05


def test_neutral_vehicle_at_rest_stays_at_rest(rov):
    res = rda.simulate(rov, 30.0, method="DOP853", rtol=1e-10)
    assert np.abs(res.x).max() == 0.0


def _restoring_poles(rov, dof):
    """Linear roll/pitch model (I - K_pdot) phi'' + d phi' + W BG phi = 0 from the file's numbers."""
    i = {"phi": 3, "theta": 4}[dof]
    inertia = rov.M[i, i]
    stiffness = rov.B * 0.048  # W BG with BG = 0.048 m
    return inertia, stiffness, np.roots([inertia, rov.D_lin[i, i], stiffness])


@pytest.mark.parametrize("dof", ["phi", "theta"])
def test_self_righting_undamped_frequency(rov_data, dof):
    """Without damping a 10 deg roll/pitch oscillates at sqrt(W BG / (I - K_pdot))."""
    rov_data["damping"] = {}
    veh = rda.vehicles.MatrixVehicle(parse(rov_data))
    x0 = np.zeros(12)
    x0[{"phi": 9, "theta": 10}[dof]] = math.radians(2.0)
    res = rda.simulate(veh, 20.0, x0, actuators=None, method="DOP853", rtol=1e-10, atol=1e-12,
                       n_points=20001)
    i = {"phi": 3, "theta": 4}[dof]
    omega_n = math.sqrt(veh.B * 0.048 / veh.M[i, i])
    a = res[dof]
    crossings = res.t[1:][np.diff(np.sign(a)) != 0]
    period = 2 * np.mean(np.diff(crossings))
    # 2 deg keeps sin(phi) ~ phi; the small products of inertia couple roll and yaw slightly
    assert 2 * math.pi / period == pytest.approx(omega_n, rel=2e-3)


@pytest.mark.parametrize("dof", ["phi", "theta"])
def test_self_righting_returns_with_predicted_decay(rov, dof):
    """Released from 10 deg the real (overdamped) vehicle returns at the slow pole's rate."""
    x0 = np.zeros(12)
    x0[{"phi": 9, "theta": 10}[dof]] = math.radians(10.0)
    res = rda.simulate(rov, 40.0, x0, actuators=None, method="DOP853", rtol=1e-10, atol=1e-14)
    _, _, poles = _restoring_poles(rov, dof)
    slow = max(poles.real)
    a = np.abs(res[dof])
    assert a[-1] < math.radians(0.01)
    assert np.all(np.diff(a) <= 1e-15)  # returns monotonically: overdamped
    k = (res.t > 10) & (res.t < 30)
    rate = np.polyfit(res.t[k], np.log(a[k]), 1)[0]
    assert rate == pytest.approx(slow, rel=0.01)


def test_constant_surge_force_gives_steady_speed(rov):
    F = 100.0
    res = rda.simulate(rov, 30.0, inputs=[F / 2, F / 2, 0, 0], actuators=None, method="DOP853", rtol=1e-10)
    u_pred = brentq(lambda u: 252.98 * u + 423.0 * u * abs(u) - F, 0, 10)
    assert res["u"][-1] == pytest.approx(u_pred, rel=1e-6)
    # the thrusters' -epsilon F pitch moment tilts it by the balance with W BG sin(theta)
    assert res["theta"][-1] == pytest.approx(math.asin(-0.016 * F / (1110.5 * 0.048)), rel=1e-4)


def test_quaternion_and_euler_integrations_agree(rov):
    rng = np.random.default_rng(11)
    x0 = np.concatenate([rng.normal(size=6) * 0.3, [0, 0, 0, 0.2, -0.3, 0.5]])
    f = [20.0, -10.0, 15.0, 5.0]
    eul = rda.simulate(rov, 20.0, x0, inputs=f, actuators=None, method="DOP853", rtol=1e-10, atol=1e-12)
    qv = rda.vehicles.QuaternionVehicle(rov)
    quat = rda.simulate(qv, 20.0, qv.state_from_euler(x0), inputs=f, actuators=None,
                        method="DOP853", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(quat.x[:, :9], eul.x[:, :9], atol=1e-7)
    for k in (0, 100, -1):
        np.testing.assert_allclose(rda.kinematics.Rquat(quat.x[k, 9:]),
                                   rda.kinematics.Rzyx(*eul.eta[k, 3:]), atol=1e-7)


def test_quaternion_vehicle_passes_through_pitch_90(rov_data):
    """A conservative vehicle spun about y goes through theta = 90 deg; Euler angles cannot."""
    veh = _conservative(rov_data)
    x0 = np.zeros(12)
    x0[4] = 1.0  # q = 1 rad/s pitch rate, nothing to stop it
    with pytest.raises(rda.SimulationError, match="singular"):
        rda.simulate(veh, 3.0, x0, actuators=None)
    qv = rda.vehicles.QuaternionVehicle(veh)
    res = rda.simulate(qv, 3.0, qv.state_from_euler(x0), actuators=None, method="DOP853", rtol=1e-10,
                       atol=1e-12, n_points=301)
    theta = np.array([qv.euler(x)[1] for x in res.x])
    assert theta.max() == pytest.approx(math.pi / 2, abs=1e-3)
    np.testing.assert_allclose(np.linalg.norm(res.x[:, 9:], axis=1), 1.0, atol=1e-9)


def test_batch_matches_single_vehicle_and_perturbs(rov):
    rng = np.random.default_rng(5)
    eta, nu, tau = rng.normal(size=(4, 6)), rng.normal(size=(4, 6)), rng.normal(size=(4, 6)) * 30
    same = rda.vehicles.VehicleBatch.from_vehicles([rov] * 4)
    single = np.array([rov.nu_dot(eta[i], nu[i], tau[i]) for i in range(4)])
    np.testing.assert_allclose(same.nu_dot(eta, nu, tau), single, rtol=1e-12, atol=1e-14)
    batch = rda.vehicles.VehicleBatch.perturbed(rov, 200, rel={"damping": 0.3}, seed=1)
    again = rda.vehicles.VehicleBatch.perturbed(rov, 200, rel={"damping": 0.3}, seed=1)
    np.testing.assert_array_equal(batch.D_quad, again.D_quad)
    ratio = batch.D_quad[:, 0] / rov.D_quad[0]
    assert 0.7 <= ratio.min() < 0.8 and 1.2 < ratio.max() <= 1.3
    assert np.all(np.linalg.eigvalsh(batch.M).min(axis=1) > 0)
