"""The vehicle library: every built-in vehicle through the same model protocol.

Spot values of the published models (MSS DSRV.m, npsauv.m) and issue 4; default scenarios; provenance;
load -> save -> load round trips of the matrix vehicles.
"""

import math

import numpy as np
import pytest

import rda_core as rda
from rda_core.vehicles.dsrv import DSRV
from rda_core.vehicles.nps_auv import NPSAUV

BUILTINS = ("rrc_rov2", "nps_auv", "dsrv", "bluerov2_heavy")
MATRIX = ("rrc_rov2", "bluerov2_heavy")
deg = math.radians


def test_available_lists_all_four():
    assert set(BUILTINS) <= set(rda.vehicles.available())


# ----------------------------------------------------------------------------- protocol

@pytest.mark.parametrize("name", BUILTINS)
def test_protocol(name):
    v = rda.vehicles.load(name)
    n = len(v.state_names)
    assert len(v.state_units) == n
    assert np.asarray(v.default_state()).shape == (n,)
    plant = rda.build_plant(v)
    m = len(plant.input_names)
    assert len(plant.input_units) == m
    limits = np.asarray(plant.input_limits)
    assert limits.shape == (m, 2) and np.all(limits[:, 0] < limits[:, 1])
    u = np.zeros(len(v.input_names))
    assert v.derivative(0.0, v.default_state(), u).shape == (n,)
    assert isinstance(v.name, str) and v.name
    assert isinstance(v.description, str) and v.description


@pytest.mark.parametrize("name", BUILTINS)
def test_provenance(name):
    v = rda.vehicles.load(name)
    prov = v.provenance if hasattr(v, "provenance") else v.params.data["provenance"]
    assert "source" in prov and len(prov["source"]) > 20
    text = " ".join(prov.values()).lower()
    assert "table" in text or "eq" in text


def test_plant_inputs_units_and_limits():
    """What the Simulate page shows: fin angles and rpm, normalised commands, newtons."""
    nps = rda.build_plant(rda.vehicles.load("nps_auv"))
    assert nps.input_units == ("rad", "rad", "rad", "rad", "rpm")
    np.testing.assert_allclose(nps.input_limits, [[-deg(20), deg(20)]] * 4 + [[-1500, 1500]])
    dsrv = rda.build_plant(rda.vehicles.load("dsrv"))
    assert dsrv.input_names == ("delta_s_c",) and dsrv.input_units == ("rad",)
    np.testing.assert_allclose(dsrv.input_limits, [[-deg(30), deg(30)]])
    blue = rda.build_plant(rda.vehicles.load("bluerov2_heavy"))
    assert len(blue.input_names) == 8 and set(blue.input_units) == {"-"}
    np.testing.assert_allclose(blue.input_limits, [[-1, 1]] * 8)
    assert len(blue.state_names) == 12 + 8 * 3
    rrc = rda.build_plant(rda.vehicles.load("rrc_rov2"))
    assert set(rrc.input_units) == {"N"}


# ----------------------------------------------------------------------------- scenarios

@pytest.mark.parametrize("name", BUILTINS)
def test_default_scenario_runs_60_s(name):
    v = rda.vehicles.load(name)
    s = rda.vehicles.default_scenario(v)
    assert s["t_final"] == 60.0 and s["description"]
    assert s["inputs"].shape == (len(rda.build_plant(v).input_names),)
    res = rda.simulate(v, s["t_final"], x0=s["x0"], inputs=s["inputs"])
    assert res.t[-1] == pytest.approx(60.0)
    assert np.all(np.isfinite(res.x))


def test_scenarios_are_steady():
    """Each default scenario is an equilibrium (up to the thrusters' start-up)."""
    nps = rda.vehicles.load("nps_auv")
    s = rda.vehicles.default_scenario(nps)
    res = rda.simulate(nps, 60.0, x0=s["x0"], inputs=s["inputs"])
    assert res["u"][-1] == pytest.approx(1.5, rel=1e-6)
    assert np.abs(res["z"]).max() < 1e-6 and np.abs(res["psi"]).max() < 1e-9
    dsrv = rda.vehicles.load("dsrv")
    res = rda.simulate(dsrv, 60.0, inputs=rda.vehicles.default_scenario(dsrv)["inputs"])
    assert res["x"][-1] == pytest.approx(4.11 * 60.0) and np.abs(res["z"]).max() < 1e-12
    blue = rda.vehicles.load("bluerov2_heavy")
    s = rda.vehicles.default_scenario(blue)
    res = rda.simulate(blue, 60.0, x0=s["x0"], inputs=s["inputs"])
    # without the hover thrust it would sink at ~0.03 m/s (~1.7 m in 60 s); the
    # start-up of the thruster dynamics (~0.1 s) costs it under a millimetre
    assert abs(res["z"][-1]) < 2e-3
    assert abs(res["w"][-1]) < 1e-6


def test_scenario_is_a_fresh_copy():
    v = rda.vehicles.load("nps_auv")
    a = rda.vehicles.default_scenario(v)
    a["inputs"][4] = 0.0
    assert rda.vehicles.default_scenario(v)["inputs"][4] == pytest.approx(v.trim_rpm)


def test_bluerov2_hover_scenario_cancels_net_weight():
    v = rda.vehicles.load("bluerov2_heavy")
    assert v.W - v.B == pytest.approx(13.5 * 9.82 - 1000 * 9.82 * 0.0134)
    assert v.W - v.B == pytest.approx(0.982)
    s = rda.vehicles.default_scenario(v)
    act = v.default_actuators()
    tau = v.T @ act.static_force(s["inputs"])
    np.testing.assert_allclose(tau, [0, 0, -0.982, 0, 0, 0], atol=1e-9)
    assert np.all(s["inputs"][:4] == 0.0) and np.all(s["inputs"][4:] > 0)


def test_rrc_rov2_scenario_at_rest():
    s = rda.vehicles.default_scenario(rda.vehicles.load("rrc_rov2"))
    assert np.all(s["inputs"] == 0.0) and np.all(s["x0"] == 0.0)


# ----------------------------------------------------------------------------- round trip

@pytest.mark.parametrize("name", MATRIX)
def test_load_save_load_round_trip(name, tmp_path):
    a = rda.vehicles.load(name)
    path = tmp_path / f"{name}.toml"
    rda.vehicles.save(a, path)
    b = rda.vehicles.load(path)
    assert b.params.data == a.params.data
    for attr in ("M", "M_A", "D_lin", "D_quad", "T", "r_G", "r_B", "input_limits"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr))
    assert (a.W, a.B, a.name, a.actuated_dofs) == (b.W, b.B, b.name, b.actuated_dofs)
    x = np.linspace(-0.3, 0.4, 12)
    u = np.linspace(-5, 7, a.n_thrusters)
    np.testing.assert_array_equal(a.derivative(0, x, u), b.derivative(0, x, u))
    pa, pb = rda.build_plant(a), rda.build_plant(b)
    assert pa.state_names == pb.state_names and pa.input_names == pb.input_names


def test_load_passes_options_to_python_vehicles():
    v = rda.vehicles.load("dsrv", stern_plane_time_constant=0.4)
    assert v.time_constant == 0.4 and v.state_names[-1] == "delta_s"
    v = rda.vehicles.load("nps_auv", cruise_speed=1.8)
    assert v.default_state()[0] == 1.8
    assert v.trim_rpm == pytest.approx(1.8 / 0.012 * 60 / (2 * math.pi))
    with pytest.raises(ValueError, match="1.885 m/s"):
        rda.vehicles.load("nps_auv", cruise_speed=2.0)


# ----------------------------------------------------------------------------- DSRV

def test_dsrv_spot_value():
    """DSRV spot value (Fossen, MSS DSRV.m): x = 0, delta = 5 deg."""
    d = DSRV().derivative(0.0, np.zeros(5), [deg(5)])
    np.testing.assert_allclose(d, [0.0361891, -0.320764, 4.11, 0, 0], rtol=1e-6, atol=1e-12)


def test_dsrv_stern_plane_limit():
    v = DSRV()
    np.testing.assert_array_equal(v.derivative(0, np.zeros(5), [deg(50)]),
                                  v.derivative(0, np.zeros(5), [deg(30)]))


def test_dsrv_lag():
    v = DSRV(stern_plane_time_constant=0.5)
    assert len(v.state_names) == 6
    d = v.derivative(0.0, np.zeros(6), [deg(5)])
    assert d[5] == pytest.approx(deg(5) / 0.5)      # fin moves at (cmd - delta) / T
    assert d[0] == 0.0 and d[1] == 0.0              # force follows the fin, not the command
    # with the fin at 5 deg the lagged model gives the ideal one's derivative
    d_fin = v.derivative(0.0, [0, 0, 0, 0, 0, deg(5)], [deg(5)])
    np.testing.assert_allclose(d_fin[:5], DSRV().derivative(0, np.zeros(5), [deg(5)]), rtol=1e-15)
    # the fin follows the first-order step response; the pitch response starts later
    lagged = rda.simulate(v, 5.0, inputs=[deg(5)], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(lagged["delta_s"], deg(5) * (1 - np.exp(-lagged.t / 0.5)),
                               rtol=1e-5, atol=1e-9)
    ideal = rda.simulate(DSRV(), 5.0, inputs=[deg(5)], rtol=1e-8, atol=1e-12)
    k = lagged.t.searchsorted(0.5)
    assert ideal["theta"][k] < lagged["theta"][k] < 0    # positive delta_s: nose down


def test_dsrv_rejects_current():
    with pytest.raises(rda.ConfigurationError):
        DSRV().derivative(0, np.zeros(5), [0], current=rda.Current(0.5, 0.0))


# ----------------------------------------------------------------------------- NPS AUV

@pytest.fixture(scope="module")
def nps():
    return NPSAUV()


def test_nps_spot_value(nps):
    """NPS AUV II spot value (Fossen, MSS npsauv.m): u = 2 m/s, n = 1000 rpm, all else 0.

    The published spot values have 6 significant figures (udot = -0.02228445 -> -0.0222845,
    qdot = 1.4887215e-4 -> 1.48872e-4), so 1e-6 relative is below the printed
    precision: each is checked to half a unit of its last printed digit
    (2.2e-6 and 3.4e-6 relative).  The full-state test below has 10-digit
    references and meets 1e-6 relative (in fact ~1e-10).
    """
    x = np.zeros(17)
    x[0], x[16] = 2.0, 1000.0
    d = nps.derivative(0.0, x, np.zeros(5))
    assert d[0] == pytest.approx(-0.0222845, abs=0.5e-7)
    assert d[4] == pytest.approx(1.48872e-4, abs=0.5e-9)
    np.testing.assert_allclose(d[[1, 3, 5]], 0.0, atol=1e-6)


def test_nps_full_state(nps):
    """Issue 4: every term active."""
    x = [2, 0.1, 0.05, 0.01, 0.02, 0.03, 10, 5, 20, deg(5), deg(-3), deg(30),
         deg(5), deg(-5), deg(2), deg(2), 1200]
    u = [deg(10), deg(-10), 0, 0, 1500]
    d = nps.derivative(0.0, x, u)
    expected = [-0.01825855302, -0.04018597626, -0.03536074421, -0.0913562578, 0.02136908218,
                -0.04326833683]
    np.testing.assert_allclose(d[:6], expected, rtol=1e-6, atol=0)
    # kinematics and actuators
    np.testing.assert_allclose(d[6:12], rda.kinematics.J(x[6:12]) @ np.array(x[:6]), rtol=1e-12)
    np.testing.assert_allclose(d[12:], [(deg(10) - deg(5)) / 0.1, (deg(-10) + deg(5)) / 0.1,
                                        -deg(2) / 0.1, -deg(2) / 0.1, (1500 - 1200) / 0.1], rtol=1e-12)


def test_nps_mass_matrix_spd(nps):
    assert nps.M.shape == (6, 6)
    np.testing.assert_allclose(nps.M, nps.M.T, rtol=0, atol=1e-9)
    assert np.linalg.eigvalsh(nps.M)[0] > 0
    assert nps.M[0, 0] == pytest.approx(53400 / 9.81 + 1025 * 5.3 ** 3 / 2 * 7.6e-3)


def test_nps_trim_rpm(nps):
    """brentq trim agrees with the closed form prop = 1, n = u / 0.012 rad/s."""
    assert nps.trim_rpm == pytest.approx(1.5 / 0.012 * 60 / (2 * math.pi), rel=1e-9)
    assert nps.trim_rpm == pytest.approx(1193.662, abs=1e-3)
    d = nps.derivative(0, nps.default_state(), rda.vehicles.default_scenario(nps)["inputs"])
    np.testing.assert_allclose(d[[0, 1, 2, 3, 4, 5, 7, 8, 12, 16]], 0.0, atol=1e-12)
    assert d[6] == pytest.approx(1.5)


def test_nps_decelerates_without_propeller(nps):
    x0 = nps.default_state()
    x0[16] = 0.0
    res = rda.simulate(nps, 60.0, x0=x0, inputs=np.zeros(5))
    u = res["u"]
    assert np.all(np.diff(u) < 0) and 0 < u[-1] < 0.8 * u[0]


def test_nps_starts_from_rest_on_its_propeller(nps):
    x0 = np.zeros(17)
    x0[16] = 1000.0
    d = nps.derivative(0.0, x0, [0, 0, 0, 0, 1000.0])
    assert d[0] > 0 and math.isfinite(d[0])
    res = rda.simulate(nps, 60.0, x0=x0, inputs=[0, 0, 0, 0, 1000.0])
    assert 0.5 < res["u"][-1] < 1000 / nps.trim_rpm * 1.5 * 1.01


def test_nps_rudder_turns_to_port(nps):
    """Documented convention: positive delta_r -> N < 0 -> r < 0, heading decreases."""
    s = rda.vehicles.default_scenario(nps)
    cmd = s["inputs"].copy()
    cmd[0] = deg(10)
    res = rda.simulate(nps, 30.0, x0=s["x0"], inputs=cmd)
    assert res["r"][-1] < -1e-3 and res["psi"][-1] < -0.1
    cmd[0] = -deg(10)
    res2 = rda.simulate(nps, 30.0, x0=s["x0"], inputs=cmd)
    assert res2["psi"][-1] == pytest.approx(-res["psi"][-1], rel=1e-3)


def test_nps_actuator_saturation(nps):
    x = nps.default_state()
    d_big = nps.derivative(0, x, [deg(45), 0, 0, 0, 5000])
    assert d_big[12] == pytest.approx(deg(20) / 0.1)
    assert d_big[16] == pytest.approx((1500 - nps.trim_rpm) / 0.1)
    x_out = x.copy()
    x_out[12] = deg(35)              # a state beyond the limit is used at the limit
    x_lim = x.copy()
    x_lim[12] = deg(20)
    np.testing.assert_array_equal(nps.derivative(0, x_out, np.zeros(5))[:6],
                                  nps.derivative(0, x_lim, np.zeros(5))[:6])


def test_nps_current_is_relative_velocity(nps):
    """A vehicle drifting with the current feels no hydrodynamic force."""
    cur = rda.Current(0.8, deg(40))
    x = np.zeros(17)
    x[11] = deg(25)
    R = rda.kinematics.Rzyx(0, 0, deg(25))
    x[0:3] = R.T @ np.array(cur.v_ned)
    d = nps.derivative(0, x, np.zeros(5), current=cur)
    np.testing.assert_allclose(d[:6], 0.0, atol=1e-12)
    np.testing.assert_allclose(d[6:9], cur.v_ned, atol=1e-12)
    # and cruising through water that moves gives the still-water forces at the relative speed
    x = nps.default_state()
    x[0] = 1.5 + 0.5
    d = nps.derivative(0, x, s_inputs(nps), current=rda.Current(0.5, 0.0))
    np.testing.assert_allclose(d[:6], nps.derivative(0, nps.default_state(), s_inputs(nps))[:6], atol=1e-12)


def test_nps_current_body_rate_term(nps):
    """nu' = nu_r' + nu_c' with nu_c' = -omega x nu_c (horizontal: [v_c r, -u_c r, 0])."""
    cur = rda.Current(0.6, deg(90))
    x = nps.default_state()
    x[5] = 0.05                     # yaw rate
    d_cur = nps.derivative(0, x, s_inputs(nps), current=cur)
    x_rel = x.copy()
    x_rel[1] -= 0.6                  # v_r = v - v_c (psi = 0: the current is along body y)
    d_rel = nps.derivative(0, x_rel, s_inputs(nps))
    np.testing.assert_allclose(d_cur[:6] - d_rel[:6], [0.6 * 0.05, 0, 0, 0, 0, 0], atol=1e-12)


def s_inputs(v):
    return rda.vehicles.default_scenario(v)["inputs"]


def test_nps_plant_kernel_matches_derivative(nps):
    """The composed plant kernel (what simulate integrates) evaluates the same law as derivative()."""
    rng = np.random.default_rng(3)
    f = rda.build_plant(nps).kernel()
    for _ in range(5):
        x = rng.normal(size=17) * 0.2
        x[0] += 1.5
        x[16] = 900
        u = rng.normal(size=5) * 0.1
        np.testing.assert_array_equal(f(0.0, x, u), nps.derivative(0, x, u))


def test_nps_default_actuators_none(nps):
    assert nps.default_actuators() is None
    assert DSRV().default_actuators() is None


@pytest.mark.parametrize("name", ("nps_auv", "dsrv"))
def test_python_vehicles_are_immutable(name):
    import importlib
    v = rda.vehicles.load(name)
    with pytest.raises(AttributeError, match="immutable"):
        v.U0 = 1.0
    with pytest.raises(TypeError):
        importlib.import_module(type(v).__module__).COEFFICIENTS["Z_w"] = 1.0
    with pytest.raises(ValueError):
        v.M[0, 0] = 1.0
