"""Controllers of issue 7: set-point regulation with default_for, errors, batched laws, bounds."""

import numpy as np
import pytest

import rda_core as rda
from rda_core import jit
from rda_core import names as rda_names
from rda_core import robustness as rb
from rda_core.control import _base

SETPOINT = [1.0, -1.0, 2.0, 0.0, 0.0, 0.5]
ACTUATED = [0, 1, 2, 5]  # x, y, z, psi
#: stated time within which default_for brings RRC ROV II to the set point [s]
T_SETTLE = 200.0


@pytest.fixture(scope="module")
def blue():
    return rda.vehicles.load("bluerov2_heavy")


@pytest.mark.parametrize("name", ["PID", "NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading", "LQR"])
def test_default_for_reaches_setpoint_rrc(rov, name):
    ctl = rda.control.CONTROLLERS[name].default_for(rov)
    res = rda.simulate(rov, T_SETTLE, controller=ctl, setpoint=SETPOINT)
    err = res.eta[:, ACTUATED] - np.array(SETPOINT)[ACTUATED]
    # within 2 cm / 0.02 rad of the set point over the last 20 s, all four actuated DOFs
    assert np.abs(err[res.t >= T_SETTLE - 20]).max() < 0.02, (name, np.abs(err[-1]))
    # roll and pitch stay bounded (self-stabilised, unactuated)
    assert np.abs(res["phi"]).max() < 0.7 and np.abs(res["theta"]).max() < 0.2
    assert abs(res["phi"][-1]) < 1e-3 and abs(res["theta"][-1]) < 1e-3


def test_sliding_mode_one_liner_bluerov2(blue):
    res = rda.simulate(blue, 200, controller=rda.control.SlidingMode.default_for(blue), setpoint=SETPOINT)
    assert np.abs(res.eta[-1] - np.array(SETPOINT)).max() < 0.01
    # the commands are normalised and reach at most slightly past the limits (mapped through the curve)
    assert np.abs(res.commands).max() < 1.5


def test_commands_go_through_the_thruster_curve(blue):
    acts = blue.default_actuators()
    cmap = _base.CommandMap(blue, acts)
    V = np.linspace(-0.6, 0.6, 9)
    F = acts.static_force(np.tile(V[:, None], (1, 8)))
    assert np.allclose(cmap(F), V[:, None], atol=2e-3)
    assert np.allclose(cmap.f_max, acts.curve(acts.monotone_range(0)[1]))


@pytest.mark.parametrize("name", ["NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading", "LQR", "PID"])
def test_batched_law_matches_scalar_kernel(rov, name):
    """The batched evaluator of a law (rda_core.jit.block_batch) is the single-state law, row by row."""
    ctl = rda.control.CONTROLLERS[name].default_for(rov)
    bound = ctl.bind(rov, rov.default_actuators())
    law, batch = jit.law_function(bound.law), jit.block_batch(bound.law)
    rng = np.random.default_rng(3)
    xv = rng.normal(size=(4, 12)) * 0.3
    nc, ny = len(bound.state_names), len(bound.output_names)
    xc = rng.normal(size=(4, nc))
    sp = np.array([SETPOINT], dtype=float)
    DX, Y = np.empty((4, nc)), np.empty((4, ny))
    batch(0.0, xc, sp, xv, bound.parameters()[None], DX, Y)
    for k in range(4):
        d, c = np.empty(nc), np.empty(ny)
        law(0.0, xc[k], sp[0], xv[k], bound.parameters(), d, c)
        assert np.allclose(d, DX[k], rtol=1e-12, atol=1e-12)
        assert np.allclose(c, Y[k], rtol=1e-12, atol=1e-9)


def test_inapplicable_controllers_raise():
    dsrv = rda.vehicles.load("dsrv")
    nps = rda.vehicles.load("nps_auv")
    for cls in (rda.control.NonlinearPID, rda.control.SlidingMode, rda.control.PIDSlidingMode,
                rda.control.CascadeHeading, rda.control.PID):
        for veh in (dsrv, nps):
            with pytest.raises(rda.ConfigurationError, match="LQR|thruster matrix"):
                cls.default_for(veh)
    rov = rda.vehicles.load("rrc_rov2")
    with pytest.raises(rda.ConfigurationError, match="cannot actuate"):
        rda.simulate(rov, 1, controller=rda.control.SlidingMode([1], [1], [1], [0.1], dofs=("phi",)),
                     setpoint=SETPOINT)


def test_lqr_dsrv_depth():
    dsrv = rda.vehicles.load("dsrv")
    ctl = rda.control.LQR.default_for(dsrv)
    assert ctl.outputs == ("z",)
    res = rda.simulate(dsrv, 200, controller=ctl, setpoint=[0, 0, 5, 0, 0, 0])
    assert abs(res["z"][-1] - 5) < 0.02 and abs(res["theta"][-1]) < 0.01
    assert np.abs(res.commands).max() <= np.radians(30) * 5  # demand, clipped by the fin limit
    assert res["z"].max() < 5 * 1.2  # overshoot below 20 %


def test_lqr_nps_auv_depth_and_heading():
    nps = rda.vehicles.load("nps_auv")
    ctl = rda.control.LQR.default_for(nps)
    assert ctl.outputs == ("z", "psi")
    res = rda.simulate(nps, 200, controller=ctl, setpoint=[0, 0, 5, 0, 0, 0.3])
    assert abs(res["z"][-1] - 5) < 0.05 and abs(res["psi"][-1] - 0.3) < 0.01
    assert res["u"].min() > 1.0  # still at speed


def _eta_dot(eta, nu):
    """J(eta) nu row by row (the kinematics law, rda_core.laws.kinematics.eta_dot)."""
    from rda_core.laws.kinematics import eta_dot
    out = np.empty_like(nu)
    for k in range(len(eta)):
        eta_dot(np.ascontiguousarray(eta[k]), np.ascontiguousarray(nu[k]), out[k])
    return out


def _sliding_variable(res, ctl, setpoint):
    """s = eta~' - eta_r' recomputed from the result (as in the law)."""
    eta, nu = res.eta, res.nu
    ed = _eta_dot(eta, nu)
    e = eta - np.asarray(setpoint, float)
    e[:, 3:] = (e[:, 3:] + np.pi) % (2 * np.pi) - np.pi
    idx = ACTUATED
    lam = ctl.Lambda
    if ctl.integral:
        z = np.column_stack([res[f"z_{d}"] for d in ctl.dofs])
        return ed[:, idx] + 2 * lam * e[:, idx] + lam ** 2 * z, e[:, idx]
    return ed[:, idx] + ctl.v_max * np.tanh(lam * e[:, idx] / ctl.v_max), e[:, idx]


@pytest.mark.parametrize("name", ["SlidingMode", "PIDSlidingMode"])
def test_sliding_modes_keep_their_error_bound_under_30_percent_errors(rov, name):
    """+-30 % mass and damping (both corners): the boundary layer is reached and kept,
    and the tracking error ends inside the documented bound (module docstrings)."""
    ctl = rda.control.CONTROLLERS[name].default_for(rov)
    bound = ctl.error_bound()
    samples = rb.sample(rov, 2, {"M": 0.3, "D": 0.3}, corners=np.array([[1, 1, 0, 0, 0], [-1, -1, 0, 0, 0]]))
    for k in range(2):
        res = rda.simulate(rb.sample_vehicle(samples, k, SETPOINT), 200, controller=ctl, setpoint=SETPOINT)
        s, e = _sliding_variable(res, ctl, SETPOINT)
        late = res.t >= 100
        assert np.all(np.abs(s[late]) <= ctl.phi * 1.001), (name, k, np.abs(s[late]).max(0), ctl.phi)
        assert np.all(np.abs(e[res.t >= 150]) <= bound), (name, k)


def test_pid_maps_forces_through_the_inverse_thrust_curve(blue):
    """The paper's PID on thrust-curve thrusters (BlueROV2's T200): its forces go through the inverse
    curve (its commands are normalised, not newtons) and it reaches its set point."""
    ctl = rda.control.PID.default_for(blue)
    assert rda.control.PID.applies_to(blue) == (True, "")
    res = rda.simulate(blue, 200, controller=ctl, setpoint=SETPOINT)
    idx = [rda_names.ETA_NAMES.index(d) for d in ctl.dofs]
    assert np.abs(res.eta[-1, idx] - np.array(SETPOINT)[idx]).max() < 0.02
    assert np.abs(res.commands).max() < 1.5


def test_anti_windup_limits_overshoot_under_saturation(rov):
    """Large steps saturate the thrusters; back-calculation keeps the integrators from winding up."""
    out = {}
    for aw in (True, False):
        ctl = rda.control.NonlinearPID.default_for(rov, anti_windup=aw)
        res = rda.simulate(rov, 200, controller=ctl, setpoint=SETPOINT)
        out[aw] = rda.control.metrics.response_metrics(res)
    for d in ("x", "y"):
        assert out[True][d]["overshoot"] < 0.2 * out[False][d]["overshoot"], d
    assert out[True]["actuators"]["saturation_time"] < 0.5 * out[False]["actuators"]["saturation_time"]
    assert out[False]["actuators"]["saturation_time"] > 10.0   # the scenario does saturate
