"""BlueROV2 Heavy (von Benzon et al. 2022): geometry, thrusters, full-forward speed.

Measured numbers (asserted below):

* full forward: pure surge demand of 85.978 N (largest thruster command 1,
  i.e. 30.4 N on T1), steady surge speed from ``13.7 u + 141 u^2 = X``:
  0.73381 m/s, reached in about a second.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import rda_core as rda
from rda_core.model import evaluate
from rda_core.thrusters.polynomial import PolynomialThrusters

X_U, X_UU = 13.7, 141.0          # Table A1 magnitudes [N s/m, N s^2/m^2]


@pytest.fixture(scope="module")
def blue():
    return rda.vehicles.load("bluerov2_heavy")


def test_parameters(blue):
    assert blue.mass == 13.5
    assert blue.B == pytest.approx(1000 * 9.82 * 0.0134)
    np.testing.assert_allclose(np.diag(blue.M_A), [6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
    np.testing.assert_allclose(np.diag(blue.D_lin), [13.7, 0, 33.0, 0, 0.8, 0])
    np.testing.assert_allclose(blue.D_quad, [141, 217, 190, 1.19, 0.47, 1.5])
    np.testing.assert_allclose(blue.r_B, [0, 0, -0.01])


def test_T_rank_6_and_geometry(blue):
    T = blue.T
    assert T.shape == (6, 8)
    assert np.linalg.matrix_rank(T) == 6
    # horizontal thrusters: 45 deg vectored, surge and sway only; verticals push up
    np.testing.assert_allclose(np.abs(T[:2, :4]), 1 / math.sqrt(2), rtol=1e-12)
    np.testing.assert_array_equal(T[2, :4], 0.0)
    np.testing.assert_array_equal(T[:2, 4:], 0.0)
    np.testing.assert_array_equal(T[2, 4:], -1.0)
    # one thruster's moment arm by hand: T1 at (0.156, 0.111, 0.085), along (1, -1, 0)/sqrt2
    r1 = np.array([0.156, 0.111, 0.085])
    d1 = np.array([1, -1, 0]) / math.sqrt(2)
    np.testing.assert_allclose(T[3:, 0], np.cross(r1, d1), rtol=1e-12)
    # all four horizontals together give pure surge (and pitch from their 85 mm depth)
    tau = T[:, :4] @ np.array([1, 1, -1, -1])
    assert tau[0] == pytest.approx(4 / math.sqrt(2))
    np.testing.assert_allclose(tau[[1, 2]], 0, atol=1e-12)
    assert tau[4] == pytest.approx(0.085 * tau[0], rel=1e-12)


def test_thrust_curve_at_full_command(blue):
    act = blue.default_actuators()
    assert isinstance(act, PolynomialThrusters)
    np.testing.assert_allclose(act.static_force([1, -1, 0, 0.5, 2, -3, 1, 1]),
                               [30.4, -30.4, 0, float(act.curve(0.5)), 30.4, -30.4, 30.4, 30.4],
                               rtol=1e-12)
    assert sum(act.coefficients) == pytest.approx(30.4, rel=1e-14)
    # the fitted curve peaks slightly inside the range: 30.62 N at V = 0.972
    lo, hi = act.monotone_range()
    assert hi == pytest.approx(0.97166, abs=1e-5) and lo == pytest.approx(-hi)
    assert float(act.curve(hi)) == pytest.approx(30.6218, abs=1e-4)
    np.testing.assert_allclose(blue.input_limits[:, 1], float(act.curve(hi)))


def test_thruster_dynamics_unity_gain_and_response(blue):
    act = blue.default_actuators()
    assert act.order == 3
    cmd = np.linspace(-1, 1, 8)
    xs = act.steady_state(cmd)
    xdot, forces = evaluate(act, 0.0, xs, cmd)
    np.testing.assert_allclose(xdot, 0.0, atol=1e-8)
    np.testing.assert_allclose(forces, act.static_force(cmd), rtol=1e-12)
    # step response of one thruster against scipy's
    from scipy import signal
    single = PolynomialThrusters(["a"], act.coefficients, act.num, act.den)

    def step(x, c):
        dx, y = evaluate(single, 0.0, x, c)
        return dx.tolist(), y.tolist()
    t = np.linspace(0, 0.3, 301)
    x = np.zeros(3)
    out = []
    dt = t[1] - t[0]
    for _ in t:                       # RK4 on the block kernel
        out.append(step(x.tolist(), [1.0])[1][0])
        k1 = np.array(step(x.tolist(), [1.0])[0])
        k2 = np.array(step((x + dt / 2 * k1).tolist(), [1.0])[0])
        k3 = np.array(step((x + dt / 2 * k2).tolist(), [1.0])[0])
        k4 = np.array(step((x + dt * k3).tolist(), [1.0])[0])
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    _, y = signal.step(signal.TransferFunction(act.num, act.den), T=t)
    np.testing.assert_allclose(out, 30.4 * y, atol=1e-4)


def test_polynomial_thrusters_validation():
    with pytest.raises(ValueError, match="unity DC gain"):
        PolynomialThrusters(["a"], [0, 1], [2.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="stable"):
        PolynomialThrusters(["a"], [0, 1], [-1.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="proper"):
        PolynomialThrusters(["a"], [0, 1], [1.0, 0.0, 1.0], [1.0, 1.0])
    static = PolynomialThrusters(["a", "b"], [0.0, 2.0])
    assert static.state_names == ()
    dx, y = evaluate(static, 0.0, [], [0.25, 3.0])
    assert dx.size == 0 and y.tolist() == [0.5, 2.0]
    np.testing.assert_allclose(static.command_for_force([1.0, -2.0]), [0.5, -1.0])
    with pytest.raises(ValueError, match="outside"):
        static.command_for_force([2.5, 0.0])


def full_forward(blue):
    """Pure surge demand (plus the 0.98 N hover thrust), scaled until the largest command is 1.

    The command -> force map is the nonlinear curve, so the scaling is found on
    the forces: the surge demand X for which the largest allocated thruster
    force equals F(1) = 30.4 N (brentq).  That thruster gets V = 1; the others
    are inverted on the curve's monotone branch.
    """
    act = blue.default_actuators()
    alloc = rda.thrusters.Allocator(blue.T, "weighted")
    hover = alloc(blue.g(np.zeros(6)))           # holds depth: without it the vehicle sinks
    per_newton = alloc([1.0, 0, 0, 0, 0, 0])
    f_full = float(act.curve(1.0))
    X = brentq(lambda X: np.abs(X * per_newton + hover).max() - f_full, 1.0, 500.0, xtol=1e-13)
    forces = X * per_newton + hover
    cmd = act.command_for_force(forces)
    k = int(np.argmax(np.abs(forces)))
    cmd[k] = math.copysign(1.0, forces[k])
    return X, cmd, act.steady_state(act.command_for_force(hover))


def test_full_forward_surge_speed(blue):
    X, cmd, x_act = full_forward(blue)
    assert np.abs(cmd).max() == 1.0
    act = blue.default_actuators()
    tau = blue.T @ act.static_force(cmd)
    np.testing.assert_allclose(tau, [X, 0, -0.982, 0, 0, 0], atol=1e-9)
    assert X == pytest.approx(85.978, abs=1e-3)                 # N, surge force
    u_pred = (-X_U + math.sqrt(X_U ** 2 + 4 * X_UU * X)) / (2 * X_UU)
    assert u_pred == pytest.approx(0.73381, abs=1e-5)           # m/s
    # the thrusters start at their hover state, so depth is held throughout.
    # 10 s: surge settles within ~1 s (time constant (m - X_udot)/(X_u + 2 X_uu u) = 0.09 s);
    # at this speed the model is open-loop unstable in sway-yaw and heave-pitch (Munk
    # moments, see test_full_forward_is_open_loop_unstable), seeded only by round-off here.
    x0 = np.concatenate([np.zeros(12), x_act])
    res = rda.simulate(blue, 10.0, x0=x0, inputs=cmd, rtol=1e-9, atol=1e-12)
    assert res["u"][-1] == pytest.approx(u_pred, rel=1e-6)
    assert abs(res["u"][res.t.searchsorted(2.0)] - u_pred) < 1e-3 * u_pred
    assert np.abs(res.x[:, [1, 2, 3, 4, 5, 9, 10, 11]]).max() < 1e-6
    assert res["x"][-1] == pytest.approx(u_pred * 10.0, rel=0.03)


def test_full_forward_is_open_loop_unstable(blue):
    """At 0.73 m/s the added-mass Munk moments beat the 10 mm metacentric height."""
    X, cmd, _ = full_forward(blue)
    u0 = (-X_U + math.sqrt(X_U ** 2 + 4 * X_UU * X)) / (2 * X_UU)
    f = blue.default_actuators().static_force(cmd)
    x0 = np.zeros(12)
    x0[0] = u0
    np.testing.assert_allclose(blue.derivative(0, x0, f)[:6], 0, atol=1e-9)
    idx = [0, 1, 2, 3, 4, 5, 9, 10]
    A = np.zeros((8, 8))
    for j, i in enumerate(idx):
        e = np.zeros(12)
        e[i] = 1e-7
        A[:, j] = ((blue.derivative(0, x0 + e, f) - blue.derivative(0, x0 - e, f)) / 2e-7)[idx]
    assert np.linalg.eigvals(A).real.max() > 0.5


def test_schema_rejects_bad_polynomial_keys():
    import tomllib
    data = tomllib.loads(rda.vehicles.builtin_path("bluerov2_heavy").read_text())

    def check(key, value, message):
        d = {**data, "thrusters": {**data["thrusters"], key: value}}
        if value is None:
            del d["thrusters"][key]
        with pytest.raises(rda.VehicleFileError, match=message):
            rda.vehicles.MatrixVehicle(rda.vehicles.schema.parse(d))

    check("dynamics_num", [2.0, 108700.0 * 2], "unity DC gain")
    check("dynamics_den", [1.0, -89.0, 9258.0, 108700.0], "stable")
    check("dynamics_num", None, "give both")
    check("command_limits", [1.0, -1.0], "below the upper")
    check("time_constant", 0.02, "either time_constant")
    check("thrust_curve", "strong", "thrusters.thrust_curve")
    rrc = tomllib.loads(rda.vehicles.builtin_path("rrc_rov2").read_text())
    rrc["thrusters"]["command_limits"] = [-1.0, 1.0]
    with pytest.raises(rda.VehicleFileError, match="only allowed together with"):
        rda.vehicles.schema.parse(rrc)
