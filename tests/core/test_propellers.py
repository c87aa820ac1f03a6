"""Propeller thruster models and thruster controllers (issue 14)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import rda_core as rda
from rda_core.jit import block_batch, law_function
from rda_core.thrusters.propellers import T200_CURVE

PAPER_SP = [0.5, 0, 1, 0, 0, 0]


@pytest.fixture(scope="module")
def models(rov):
    return {name: rda.thrusters.model(name).default_for(rov) for name in rda.thrusters.available()}


def test_available_and_api(rov, models):
    assert rda.thrusters.available() == ["axial_flow", "ambient_flow", "shaft", "advance_ratio", "first_order",
                                         "motor_lag"]
    th = rda.thrusters.model("ambient_flow", K_T0=0.5)
    assert th.params["K_T0"] == 0.5 and th.names == ("T1",)
    with pytest.raises(rda.ConfigurationError, match="no parameter"):
        rda.thrusters.model("ambient_flow", K_T9=1)
    with pytest.raises(rda.ConfigurationError, match="unknown thruster model"):
        rda.thrusters.model("warp")
    for name, m in models.items():
        lo, hi = m.thrust_range()
        # every default set matches the first-order model's steady range 0.97 * [-80, 80] N
        assert lo == pytest.approx(-77.6, rel=1e-6) and hi == pytest.approx(77.6, rel=1e-6), name
        assert len(m.output_names) == 4


def test_ambient_flow_steady_state_closed_form(models):
    th = models["ambient_flow"]
    p = th.params
    rho, D = p["rho"], p["D"]
    t_nn, t_nu = rho * D ** 4 * p["K_T0"], rho * D ** 3 * p["a_T"]
    q_nn, q_nu = rho * D ** 5 * p["K_Q0"], rho * D ** 4 * p["a_Q"]
    c = 2 * math.pi * (p["K_t"] * p["K_b"] / p["R"] + p["K_f"])
    for V, ua in ((20.0, 0.0), (30.0, 0.5), (12.0, 1.0)):
        b = c - q_nu * ua     # n > 0: q_nn n^2 + (c - q_nu u_a) n = K_t V / R
        n = (-b + math.sqrt(b * b + 4 * q_nn * p["K_t"] * V / p["R"])) / (2 * q_nn)
        T, Q = th.steady_thrust(V, u_a=ua)
        assert T == pytest.approx(t_nn * n * n - t_nu * n * ua, rel=1e-9)
        assert Q == pytest.approx(q_nn * n * n - q_nu * n * ua, rel=1e-9)
    # thrust loss with advance speed at the same voltage
    assert th.steady_thrust(30.0, 1.0)[0] < th.steady_thrust(30.0, 0.0)[0] - 5.0


def test_shaft_steady_states(rov):
    one = rda.thrusters.model("shaft").default_for(rov)
    p = one.params
    for Qm in (0.3, 1.0, -0.7):
        n = math.copysign(math.sqrt(p["beta"] * abs(Qm) / p["alpha"]), Qm)
        T, Q = one.steady_thrust(Qm)
        assert T == pytest.approx(p["C_t"] * n * abs(n), rel=1e-9)
        assert Q == pytest.approx(Qm, rel=1e-9)       # Yoerger: C_q n|n| = beta/alpha... balances Q_m
    two = rda.thrusters.model("shaft", form="two_state").default_for(rov)
    p = two.params
    t_nn, q_nn = p["rho"] * p["D"] ** 4 * p["K_T0"], p["rho"] * p["D"] ** 5 * p["K_Q0"]
    c = 2 * math.pi * (p["K_t"] * p["K_b"] / p["R"] + p["K_f"])
    n = (-c + math.sqrt(c * c + 4 * q_nn * p["K_t"] * 25.0 / p["R"])) / (2 * q_nn)
    assert two.steady_thrust(25.0)[0] == pytest.approx(t_nn * n * n, rel=1e-9)
    assert two.steady_thrust(-25.0)[0] == pytest.approx(-t_nn * n * n, rel=1e-9)
    # the advance speed does not matter without axial flow
    assert two.steady_thrust(25.0, u_a=1.0)[0] == pytest.approx(t_nn * n * n, rel=1e-9)


def test_motor_lag_and_first_order_steady_states(models):
    ml = models["motor_lag"]
    p = ml.params
    n = p["K_m"] * 20.0
    assert ml.steady_thrust(20.0)[0] == pytest.approx(p["K_T"] * n * n, rel=1e-12)
    assert ml.steady_thrust(-20.0)[1] == pytest.approx(-p["K_Q"] * n * n, rel=1e-12)
    assert ml.steady_thrust(1e3)[0] == pytest.approx(77.6, rel=1e-9)     # supply limit, saturated
    fo = models["first_order"]
    assert fo.steady_thrust(50.0)[0] == pytest.approx(0.97 * 50.0)
    assert fo.steady_thrust(120.0)[0] == pytest.approx(0.97 * 80.0)


def test_advance_ratio_is_kt_of_j(models):
    th = models["advance_ratio"]
    p = th.params
    rho, D = p["rho"], p["D"]
    for n, ua in ((30.0, 0.0), (30.0, 0.8), (10.0, 1.5), (40.0, -0.5)):
        J = ua / (n * D)
        T, Q = th.steady_thrust(n, u_a=ua)
        assert T == pytest.approx(rho * D ** 4 * th.K_T(J) * n * abs(n), rel=1e-10)
    # the default fit matches the linear K_T(J) at the bollard exactly and closely at moderate J
    assert th.K_T(0.0) == pytest.approx(p["K_T0"], rel=1e-3)
    assert th.K_T(0.3) == pytest.approx(p["K_T0"] - p["a_T"] * 0.3, abs=0.03)


def test_four_quadrant_continuous_and_antisymmetric(models):
    th = models["advance_ratio"]
    # through n = 0 at a fixed advance speed and through u_a = 0 at a fixed speed
    ns = np.linspace(-1e-3, 1e-3, 41)
    T0 = np.array([th.steady_thrust(n, 0.7)[0] for n in ns])
    assert np.max(np.abs(np.diff(T0))) < 1e-4
    assert np.all(np.isfinite(T0))
    uas = np.linspace(-1e-3, 1e-3, 41)
    T1 = np.array([th.steady_thrust(20.0, ua)[0] for ua in uas])
    assert np.max(np.abs(np.diff(T1))) < 1e-3
    assert th.steady_thrust(0.0, 0.0) == (0.0, 0.0)
    # odd harmonics only: T(-n, -u_a) = -T(n, u_a)
    for n, ua in ((25.0, 0.6), (-10.0, 1.2), (5.0, -2.0), (0.0, 0.9)):
        T, Q = th.steady_thrust(n, ua)
        Tm, Qm = th.steady_thrust(-n, -ua)
        assert Tm == pytest.approx(-T, abs=1e-12) and Qm == pytest.approx(-Q, abs=1e-12)
    # ambient_flow's T_nn|n|n - T_nu|n|u_a is antisymmetric too
    amb = models["ambient_flow"]
    assert amb.steady_thrust(-20.0, -0.5)[0] == pytest.approx(-amb.steady_thrust(20.0, 0.5)[0], rel=1e-9)


def test_axial_flow_steady_state_balances(models):
    th = models["axial_flow"]
    p = th.params
    for V, ua in ((30.0, 0.0), (25.0, 0.8)):
        x = th.steady_state(V, u_a=ua)
        i, n, up = x
        # independent evaluation of Healey's blade element at 0.7 R
        r07 = 0.35 * p["D"]
        vt = r07 * 2 * math.pi * n
        beta = math.atan2(up, vt)
        q = 0.5 * p["rho"] * p["A_b"] * (up * up + vt * vt)
        a = p["theta_p"] - beta
        L, Dr = q * p["C_L"] * math.sin(2 * a), q * p["C_D"] * (1 - math.cos(2 * a))
        T = L * math.cos(beta) - Dr * math.sin(beta)
        Q = r07 * (L * math.sin(beta) + Dr * math.cos(beta))
        assert p["d_f0"] * up + p["d_f"] * abs(up) * (up - ua) == pytest.approx(T, rel=1e-9)
        assert p["K_t"] * i == pytest.approx(p["K_f"] * 2 * math.pi * n + Q, rel=1e-9)
        assert V == pytest.approx(p["R"] * i + p["K_b"] * 2 * math.pi * n, rel=1e-9)
        assert th.steady_thrust(V, ua)[0] == pytest.approx(T, rel=1e-9)


def test_t200_curve_matched_at_steady_state():
    for name in ("ambient_flow", "axial_flow", "shaft", "advance_ratio", "motor_lag"):
        th = rda.thrusters.model(name).default_for("bluerov2_heavy")
        assert th.input_units == ("-",) * 8
        V = np.linspace(-1, 1, 41)
        F = np.polyval(T200_CURVE[::-1], V)
        T, _ = th.steady_thrust(V)
        assert np.max(np.abs(T - F)) < 0.02, name            # N, of a +-30 N curve
        assert abs(th.steady_thrust(1.0)[0] - 30.4) < 0.02


def test_first_order_reproduces_the_lag_exactly(rov):
    pid = rda.control.PID.paper()
    ref = rda.simulate(rov, 30.0, controller=pid, setpoint=PAPER_SP)
    th = rda.thrusters.model("first_order").default_for(rov)
    res = rda.simulate(rov, 30.0, controller=pid, setpoint=PAPER_SP, actuators=th)
    np.testing.assert_array_equal(res.x, ref.x)
    assert res.nfev == ref.nfev


def test_energy_bookkeeping_ambient_flow():
    """Electrical power in = resistive + friction losses + propeller power + d/dt(magnetic + kinetic energy)."""
    th = rda.thrusters.model("ambient_flow", names=("A",))
    p = th.params
    law = law_function(th.signals_law)
    pv = th.parameters()
    xv = np.zeros(12)
    xv[0] = 0.4

    def f(t, z):
        dx, y = np.empty(2), np.empty(8)
        V = 30.0 * math.sin(2.0 * t) + 5.0
        law(t, np.ascontiguousarray(z[:2]), np.array([V]), xv, pv, dx, y)
        i, n = z[0], z[1]
        om = 2 * math.pi * n
        # y = T, Q, n, i, V, P_el, P_shaft, sat
        return [dx[0], dx[1], y[5], p["R"] * i * i + p["K_f"] * om * om, y[6]]
    sol = solve_ivp(f, (0.0, 3.0), [0.0, 0.0, 0.0, 0.0, 0.0], method="Radau", rtol=1e-11, atol=1e-12)
    i, n, E_in, E_loss, E_prop = sol.y[:, -1]
    E_stored = 0.5 * p["L"] * i * i + 0.5 * p["J"] * (2 * math.pi * n) ** 2
    assert E_in > 10.0
    assert abs(E_in - (E_loss + E_prop + E_stored)) < 1e-6 * E_in


def _drive(mode, th, **kw):
    return rda.thrusters.controller(mode, thrusters=th, **kw)


def _drive_out(ctrl, T_r, x_thr):
    law = law_function(ctrl.signals_law)
    n = len(ctrl.thrusters.names)
    dx, y = np.empty(len(ctrl.state_names)), np.empty(6 * n)
    law(0.0, np.zeros(len(ctrl.state_names)), np.full(n, float(T_r)), np.ascontiguousarray(x_thr, dtype=float),
        ctrl.parameters(), dx, y)
    return y   # command, Q_c, n_r, Q_r, P_r, alpha


def test_combined_controller_limits(rov):
    th = rda.thrusters.model("ambient_flow", names=("A",))
    comb, torq, powr = (_drive(m, th, friction=False) for m in ("combined", "torque", "power"))
    T_r = 40.0
    # n -> 0: alpha = 1, the combined torque is the torque controller's
    for n in (0.0, 1e-3, 0.05):
        yc, yt = _drive_out(comb, T_r, [0.0, n]), _drive_out(torq, T_r, [0.0, n])
        assert yc[5] == pytest.approx(1.0, abs=1e-6)
        assert yc[1] == pytest.approx(yt[1], rel=1e-5)
    # high n: alpha -> 0, the combined torque is the power controller's P_r / (2 pi n)
    for n in (30.0, 40.0):
        yc, yp = _drive_out(comb, T_r, [0.0, n]), _drive_out(powr, T_r, [0.0, n])
        assert yc[5] < 1e-12
        assert yc[1] == pytest.approx(yp[1], rel=1e-9)
        assert yp[1] == pytest.approx(yp[4] / (2 * math.pi * n), rel=1e-12)
    # the references
    n_r, Q_r, P_r = comb.references(T_r)
    assert n_r == pytest.approx(math.sqrt(T_r / (comb.rho * comb.D ** 4 * comb.K_T0)))
    assert Q_r == pytest.approx(comb.K_Q0 * comb.D / comb.K_T0 * T_r)
    assert P_r == pytest.approx(2 * math.pi * Q_r * n_r, rel=1e-12)      # P_r = 2 pi Q_r n_r


def test_power_controller_never_divides_by_zero():
    th = rda.thrusters.model("ambient_flow", names=("A",))
    powr = _drive("power", th)
    for n in (0.0, -0.0, 1e-300, -1e-12):
        y = _drive_out(powr, 50.0, [0.0, n])
        assert np.all(np.isfinite(y))
        assert abs(y[1]) <= powr.Q_max + 1e-12            # torque limited, not infinite
    y = _drive_out(powr, 0.0, [0.0, 0.0])
    assert y[1] == 0.0 and np.isfinite(y[0])


def test_pid_with_ambient_flow_loses_thrust_with_advance_speed(rov):
    pid = rda.control.PID.paper()
    lag = rda.simulate(rov, 60.0, controller=pid, setpoint=PAPER_SP)
    th = rda.thrusters.model("ambient_flow").default_for(rov)
    res = rda.simulate(rov, 60.0, controller=pid, setpoint=PAPER_SP, actuators=th,
                       thruster_controller=_drive("shaft_speed", th))
    # no advance-speed coupling: same model with a_T = a_Q = 0
    th0 = th.with_params(a_T=0.0, a_Q=0.0)
    res0 = rda.simulate(rov, 60.0, controller=pid, setpoint=PAPER_SP, actuators=th0,
                        thruster_controller=_drive("shaft_speed", th0))
    # moving forward, the propellers deliver less than the demand: a slower surge (lower peak speed, later rise)
    assert res["u"].max() < res0["u"].max() - 3e-4
    assert res["u"].max() < lag["u"].max() - 1e-4
    k = np.searchsorted(res.t, 10.0)
    assert res["x"][k] < res0["x"][k] - 3e-3
    sig = th.signals_of(res)
    demand = res.commands[:, :2]
    fwd = (res["u"][:, None] > 0.01) & (demand > 1.0)
    assert fwd.sum() > 50
    ratio = np.median(sig["T"][:, :2][fwd] / demand[fwd])
    sig0 = th0.signals_of(res0)
    fwd0 = (res0["u"][:, None] > 0.01) & (res0.commands[:, :2] > 1.0)
    ratio0 = np.median(sig0["T"][:, :2][fwd0] / res0.commands[:, :2][fwd0])
    # without the coupling the speed loop delivers the demand; with it, a few per cent less
    assert abs(ratio0 - 1.0) < 0.01
    assert ratio < ratio0 - 0.01
    assert res.x.shape[1] == 12 + 8 + 4 + 4


def test_linearize_shows_the_thruster_states(rov):
    th = rda.thrusters.model("axial_flow").default_for(rov)
    plant = rda.build_plant(rov, thrusters=th, thruster_controller=_drive("combined", th),
                            controller=rda.control.PID.paper())
    lin = rda.linearize(plant)
    states = list(lin.sys.state_labels)
    assert "u_p_T1" in states and "n_T3" in states and "i_T4" in states
    k = states.index("i_T1")
    assert lin.sys.A[k, k] < -100.0        # the electrical pole -(R + K_ci)/L


LAWS = {name: rda.thrusters.model(name, names=("A", "B")) for name in ("axial_flow", "ambient_flow", "shaft",
                                                                       "advance_ratio", "motor_lag")}


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(sorted(LAWS)), data=st.data())
def test_law_and_block_batch_agree(name, data):
    th = LAWS[name]
    ns, n = len(th.state_names), 2
    fl = st.floats(-50, 50, allow_nan=False)
    x = np.array(data.draw(st.lists(fl, min_size=ns, max_size=ns)), dtype=float)
    u = np.array(data.draw(st.lists(fl, min_size=n, max_size=n)), dtype=float)
    xv = np.array(data.draw(st.lists(st.floats(-2, 2), min_size=12, max_size=12)), dtype=float)
    p = th.parameters()
    dx, y = np.empty(ns), np.empty(n)
    law_function(th.law)(0.0, x, u, xv, p, dx, y)
    DX, Y = np.empty((3, ns)), np.empty((3, n))
    block_batch(th.law)(0.0, np.tile(x, (3, 1)), np.tile(u, (3, 1)), xv[None, :], p[None, :], DX, Y)
    np.testing.assert_allclose(DX, np.tile(dx, (3, 1)), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Y, np.tile(y, (3, 1)), rtol=1e-12, atol=1e-12)
    # the signals twin gives the same thrust and derivatives (one equation)
    dx2, y2 = np.empty(ns), np.empty(8 * n)
    law_function(th.signals_law)(0.0, x, u, xv, p, dx2, y2)
    np.testing.assert_array_equal(dx2, dx)
    np.testing.assert_array_equal(y2[0::8], y)
    # the drive too
    if name in ("ambient_flow", "axial_flow"):
        ctrl = rda.thrusters.controller(data.draw(st.sampled_from(rda.thrusters.CONTROLLERS)), thrusters=th)
        nd = len(ctrl.state_names)
        xd = np.array(data.draw(st.lists(fl, min_size=nd, max_size=nd)), dtype=float)
        dxd, yd = np.empty(nd), np.empty(n)
        law_function(ctrl.law)(0.0, xd, u, x, ctrl.parameters(), dxd, yd)
        DXd, Yd = np.empty((2, nd)), np.empty((2, n))
        block_batch(ctrl.law)(0.0, np.tile(xd, (2, 1)), u[None, :], x[None, :], ctrl.parameters()[None, :], DXd, Yd)
        np.testing.assert_allclose(Yd, np.tile(yd, (2, 1)), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(DXd, np.tile(dxd, (2, 1)), rtol=1e-12, atol=1e-12)


def test_bench_response_with_a_controller_and_a_time_varying_demand():
    """The test bench runs one thruster through the same plant as a vehicle: open loop it settles at
    steady_thrust; under shaft-speed control a constant demand is met; a sine command is recorded as given."""
    import math

    th = rda.thrusters.model("ambient_flow").default_for("rrc_rov2")
    open_loop = th.response(20.0, t_final=4.0, u_a=0.3)
    assert open_loop["T"][-1] == pytest.approx(th.steady_thrust(20.0, u_a=0.3)[0], rel=1e-5)
    ctrl = rda.thrusters.controller("shaft_speed", thrusters=th)
    held = th.response(30.0, t_final=3.0, controller=ctrl)
    assert held["T"][-1] == pytest.approx(30.0, rel=0.02)
    sine = th.response(lambda t: 5.0 * math.sin(3 * t), t_final=2.0, n_points=101)
    np.testing.assert_allclose(sine["command"], 5.0 * np.sin(3 * sine["t"]), atol=1e-12)
    axial = rda.thrusters.model("axial_flow").default_for("rrc_rov2").response(10.0, t_final=1.0)
    assert "u_p" in axial and axial["u_p"][-1] > 0          # the propeller's axial flow builds up


def test_bench_response_of_a_thrust_curve_set():
    """The T200 set (normalised command through its published curve) runs on the bench too."""
    th = rda.thrusters.model("ambient_flow").default_for("bluerov2_heavy")
    r = th.response(0.5, t_final=2.0)
    assert r["T"][-1] == pytest.approx(th.steady_thrust(0.5)[0], rel=1e-6)
    assert r["T"][-1] == pytest.approx(float(np.polynomial.Polynomial(T200_CURVE)(0.5)), abs=0.05)
