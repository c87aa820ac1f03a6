"""Manual mode (rda_core.piloting): scripted demands -> the vehicle moves the right way, assists hold."""

import math

import numpy as np
import pytest

import rda_core as rda
from rda_core.piloting import AXES, Assists, PilotSimulator, RealTimeClock


@pytest.fixture(scope="module")
def rov():
    return rda.vehicles.load("rrc_rov2")


def sim_for(rov, **kw):
    kw.setdefault("real_time", 5.0)       # 0.25 s of simulated time per tick, the same 0.01 s RK4 step
    return PilotSimulator(rov, **kw)


def run_for(sim, seconds):
    sim.step(round(seconds / sim.tick_sim))


def test_terminal_surge_speed_is_the_damping_balance(rov):
    """Full surge: X_max = Xu u + Xuu |u| u (quadratic formula, from the vehicle's own D)."""
    sim = sim_for(rov)
    sim.set_demand(surge=1.0)
    run_for(sim, 60.0)
    X = sim.capacity[0]
    a, b = rov.D_quad[0], rov.D_lin[0, 0]
    u_inf = (-b + math.sqrt(b * b + 4 * a * X)) / (2 * a)
    assert sim.nu[0] == pytest.approx(u_inf, rel=2e-3)
    assert sim.eta[0] > 15.0 and abs(sim.eta[1]) < 1e-5 and abs(sim.eta[5]) < 1e-6   # straight north


def test_capacity_is_what_no_thruster_exceeds_its_range_for(rov):
    sim = sim_for(rov)
    thrusters = rov.default_actuators()
    f_max = np.abs(thrusters.input_limits).min(axis=1) * thrusters.gain     # commands [-] -> force [N]
    for i, dof in enumerate((0, 1, 2, 5)):
        tau = np.zeros(6)
        tau[dof] = sim.capacity[i]
        f = sim._A @ tau
        assert np.max(np.abs(f) / f_max) == pytest.approx(1.0)       # one thruster exactly at its limit


@pytest.mark.parametrize("axis, psi0, check", [
    ("surge", math.pi / 2, lambda e0, e1: e1[1] - e0[1] > 0.5 and abs(e1[0] - e0[0]) < 0.05),   # bow east
    ("sway", 0.0, lambda e0, e1: e1[1] - e0[1] > 0.3),                                          # starboard = east
    ("heave", 0.0, lambda e0, e1: e1[2] - e0[2] > 0.3),                                         # down: z grows
    ("yaw", 0.0, lambda e0, e1: e1[5] - e0[5] > 0.3),                                           # clockwise
])
def test_each_axis_moves_the_right_way(rov, axis, psi0, check):
    eta0 = [0.0, 0.0, 5.0, 0.0, 0.0, psi0]
    sim = sim_for(rov, eta0=eta0)
    sim.set_demand(**{axis: 1.0})
    run_for(sim, 4.0)
    assert check(np.array(eta0), sim.eta), sim.eta
    sim.reset()
    sim.set_demand(**{axis: -1.0})
    run_for(sim, 4.0)
    assert not check(np.array(eta0), sim.eta)


def test_station_keeping_stops_and_holds_where_released(rov):
    sim = sim_for(rov, assists=Assists(station_keeping=True))
    sim.set_demand(surge=1.0, yaw=0.3)
    run_for(sim, 5.0)
    assert sim.nu[0] > 0.2 and sim.held == {}
    sim.set_demand(surge=0.0, yaw=0.0)
    sim.step(1)
    target = dict(sim.held)
    assert set(target) == {"x", "y", "z", "psi"}
    run_for(sim, 40.0)
    eta = sim.eta
    assert np.linalg.norm(sim.nu[:3]) < 5e-3 and abs(sim.nu[5]) < 1e-3
    for dof, i in (("x", 0), ("y", 1), ("z", 2), ("psi", 5)):
        assert eta[i] == pytest.approx(target[dof], abs=0.02), dof
    assert sim.held == target                                   # the set point stays where it was taken


def test_without_assists_the_vehicle_coasts_on(rov):
    sim = sim_for(rov)
    sim.set_demand(surge=1.0)
    run_for(sim, 5.0)
    sim.set_demand(surge=0.0)
    x_release = sim.eta[0]
    run_for(sim, 10.0)
    assert sim.held == {} and sim.eta[0] - x_release > 0.1     # it coasts on: nothing brings it back


def test_depth_hold_keeps_depth_while_surging(rov):
    def surge(hold):
        sim = sim_for(rov, eta0=[0, 0, 5.0, 0, 0, 0], assists=Assists(depth_hold=hold))
        sim.set_demand(surge=1.0)
        run_for(sim, 20.0)
        assert sim.eta[0] > 5.0
        return sim
    held, free = surge(True), surge(False)
    assert held.held == {"z": 5.0}
    assert abs(held.eta[2] - 5.0) < 0.05
    assert abs(free.eta[2] - 5.0) > 4 * abs(held.eta[2] - 5.0)   # the pitch of surging drives it away


def test_heading_hold_while_swaying(rov):
    sim = sim_for(rov, assists=Assists(heading_hold=True))
    sim.set_demand(sway=1.0)
    run_for(sim, 10.0)
    assert sim.eta[1] > 0.5 and abs(sim.eta[5]) < 0.02 and set(sim.held) == {"psi"}


def test_ticks_at_any_real_time_multiple_give_the_same_run(rov):
    """The same RK4 step: 20 ticks at 1 x, 10 at 2 x and 4 at 5 x reach the same state."""
    states = []
    for rt, n in ((1.0, 40), (2.0, 20), (5.0, 8)):
        sim = PilotSimulator(rov, real_time=rt, assists=Assists(depth_hold=True, heading_hold=True))
        sim.set_demand(surge=0.5, sway=-0.2)
        sim.step(n)
        assert sim.t == pytest.approx(2.0) and sim.step_size == pytest.approx(0.01)
        states.append(sim.x)
    assert np.allclose(states[0], states[1], atol=1e-10) and np.allclose(states[0], states[2], atol=1e-10)


def test_rk4_agrees_with_an_adaptive_run_of_the_same_plant(rov):
    """Constant demands, no assist: the stepper against rda.simulate (LSODA, tight tolerance)."""
    sim = sim_for(rov, current=rda.Current(0.2, 1.0))
    sim.set_demand(surge=0.7, heave=0.3, yaw=0.2)
    c = sim.commands()
    run_for(sim, 10.0)
    res = rda.simulate(rda.build_plant(rov, current=rda.Current(0.2, 1.0)), 10.0, inputs=c, rtol=1e-9,
                       atol=1e-10, t_eval=[0.0, 10.0])
    assert np.allclose(sim.x, res.x[-1], atol=1e-6)


def test_signals_and_pipe_errors(rov):
    pipe = rda.guidance.Pipeline.straight(60.0, depth=2.0)
    sim = sim_for(rov, pipeline=pipe, eta0=[10.0, 1.5, 3.0, 0, 0, 0])
    names = sim.signal_names()
    values = sim.signals()
    assert list(values) == list(names)
    assert names["psi"] == "rad" and names["X"] == "N" and names["cross_track"] == "m"
    pr = pipe.project([[10.0, 1.5, 3.0]])
    assert values["cross_track"] == pytest.approx(pr.cross[0]) and abs(values["cross_track"]) == pytest.approx(1.5)
    assert values["vertical_error"] == pytest.approx(1.0)
    sim.set_demand(surge=1.0)
    sim.step(4)
    values = sim.signals()
    assert values["X"] > 0.9 * sim.capacity[0] and values["d_surge"] == 1.0


@pytest.mark.parametrize("kwargs, words", [
    ({"surge": 1.5}, "demand surge must be within [-1, 1]"),
    ({"yaw": float("nan")}, "demand yaw"),
    ({"roll": 0.5}, "no pilot axis 'roll'"),
    ({"heave": "up"}, "demand heave must be a number"),
])
def test_bad_demands_are_refused_and_nothing_changes(rov, kwargs, words):
    sim = sim_for(rov)
    sim.set_demand(sway=0.5)
    with pytest.raises(rda.ConfigurationError, match=words.replace("[", r"\[").replace("]", r"\]")):
        sim.set_demand(**kwargs)
    assert sim.demand.tolist() == [0.0, 0.5, 0.0, 0.0]


def test_bad_settings_are_refused(rov):
    with pytest.raises(rda.ConfigurationError, match="thruster matrix"):
        PilotSimulator(rda.vehicles.load("dsrv"))
    with pytest.raises(rda.ConfigurationError, match="real_time must be within"):
        PilotSimulator(rov, real_time=100)
    with pytest.raises(rda.ConfigurationError, match="demand needs 4 values"):
        sim_for(rov).set_demand([1, 0])
    with pytest.raises(rda.ConfigurationError, match="no assist 'autopilot'"):
        sim_for(rov).set_assists(autopilot=True)
    with pytest.raises(rda.ConfigurationError, match="must control"):
        PilotSimulator(rov, controller=rda.control.PID.default_for(rov).with_gains(
            dofs=("x", "y"), Kp=[1, 1], Ki=[0, 0], Kd=[0, 0]))


def test_nonlinear_pid_assist_holds_too(rov):
    sim = sim_for(rov, controller=rda.control.NonlinearPID, assists=Assists(station_keeping=True))
    sim.set_demand(sway=1.0)
    run_for(sim, 3.0)
    sim.set_demand(sway=0.0)
    sim.step(1)
    y_hold = sim.held["y"]
    run_for(sim, 40.0)
    assert sim.eta[1] == pytest.approx(y_hold, abs=0.02) and abs(sim.nu[1]) < 5e-3


def test_clock_counts_ticks_catches_up_a_little_and_measures_the_factor():
    clock = RealTimeClock(tick=0.05, max_catch_up=3, window=1.0)
    assert clock.due(10.0) == 1                 # the first tick at once
    assert clock.due(10.02) == 0
    assert clock.due(10.051) == 1
    assert clock.due(10.26) == 3                # 4 due, 3 at most; the rest is dropped
    assert clock.due(10.30) == 1
    sim_t = 0.0
    for k in range(40):                         # half speed: 0.05 s of simulation per 0.1 s of wall time
        sim_t += 0.05
        clock.record(20.0 + 0.1 * k, sim_t)
    assert clock.factor() == pytest.approx(0.5)
    assert AXES == ("surge", "sway", "heave", "yaw")


def test_clock_runs_a_new_demand_early_and_never_more_than_one_tick_ahead():
    clock = RealTimeClock(tick=0.05)
    assert clock.due(10.0) == 1 and clock.next_due() == pytest.approx(10.05)
    assert clock.due(10.01, early=True) == 1     # nothing due: the next tick now, ahead by < 1 tick
    assert clock.due(10.02, early=True) == 0     # already one ahead: no more
    assert clock.due(10.06) == 0                 # its time came: it is not run twice
    assert clock.next_due() == pytest.approx(10.10)
    assert clock.due(10.11) == 1
    assert clock.due(10.27, early=True) == 3     # late: early changes nothing, the due ticks run
    total = 1 + 1 + 1 + 3
    assert total == int((10.27 - 10.0) / 0.05) + 1     # on the whole, exactly the ticks of the wall clock


def test_pipe_errors_agree_with_the_exact_projection(rov):
    pipe = rda.guidance.Pipeline.s_bend(60.0, 10.0, depth=2.0, radius=5.0)
    sim = sim_for(rov, pipeline=pipe)
    rng = np.random.default_rng(3)
    s = rng.uniform(0, pipe.length, 200)
    pts = pipe.position(s) + rng.normal(0, 1.0, (200, 3))
    cross, vertical = sim.pipe_errors(pts)
    exact = pipe.project(pts)
    assert np.max(np.abs(cross - exact.cross)) < 2e-3 and np.max(np.abs(vertical - exact.vertical)) < 2e-3
    assert np.any(cross > 0.5) and np.any(cross < -0.5)
