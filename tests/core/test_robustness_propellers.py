"""Monte Carlo, worst case, grids and the tuner on propeller thrusters (volts, torque, shaft speed in).

The batched ETDRK4 run integrates the motor current loop exactly (the thruster's -R/L plus the
thruster controller's -K_ci/L) and takes its step from the plant's linearisation
(:func:`rda_core.batch_simulation.stable_step`); every sample must still agree with its own
adaptive ``rda.simulate`` run.
"""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import tomli_w

import rda_core as rda
from rda_core import batch_simulation as bs
from rda_core import robustness as rb
from rda_core import tuning
from rda_core.thrusters.vehicle_file import with_model

PAPER = [0.5, 0, 1, 0, 0, 0]
#: stated agreement of a batched sample with its own adaptive run [m, rad] (as tests/core/test_robustness.py)
TOL = 1e-3
POSES = ("x", "y", "z", "phi", "theta", "psi")
T_FINAL = 20.0


def _vehicle(rov, model, controller, **kw):
    return rda.vehicles.loads(tomli_w.dumps(with_model(rov, model, controller=controller, **kw)))


@pytest.fixture(scope="module")
def axial(rov):
    """RRC ROV II on the axial-flow model (Healey et al.) under the combined power/torque controller."""
    return _vehicle(rov, "axial_flow", "combined")


@pytest.fixture(scope="module")
def shaft(rov):
    """RRC ROV II on the one-state shaft (torque in) under shaft-speed control."""
    return _vehicle(rov, "shaft", "shaft_speed")


@pytest.fixture(scope="module")
def mc_axial(axial):
    return rb.monte_carlo(axial, rda.control.PID.paper(), T_FINAL, 3, seed=11, setpoint=PAPER, nominal=False,
                          n_points=41)


def _pose_error(run, x):
    idx = [run.state_names.index(n) for n in POSES]
    return float(np.abs(run.x[:, idx] - x[:, idx]).max())


def test_axial_flow_monte_carlo_samples_agree_with_their_own_adaptive_runs(axial, mc_axial):
    pid = rda.control.PID.paper()
    names = mc_axial.state_names
    n_idx = [j for j, s in enumerate(names) if s.startswith("n_")]
    for k in range(mc_axial.x.shape[0]):
        single = rda.simulate(rb.sample_vehicle(mc_axial.samples, k, PAPER), T_FINAL, controller=pid,
                              setpoint=PAPER, t_eval=mc_axial.t, rtol=1e-7)
        assert single.state_names == names and single.plant.drive is not None
        assert _pose_error(single, mc_axial.x[k]) < TOL, k
        # the shafts really turn, and their speeds agree too [rev/s]
        assert np.abs(single.x[:, n_idx]).max() > 5.0
        assert np.abs(single.x[:, n_idx] - mc_axial.x[k][:, n_idx]).max() < 1e-2 * np.abs(single.x[:, n_idx]).max()
    assert np.ptp(mc_axial["z"].max(1)) > 1e-3             # the perturbation is not a no-op


def test_the_current_loop_is_integrated_exactly(axial):
    """The exact part on each current is the closed current loop's -(R + K_ci)/L: the law's own
    Jacobian diagonal there (no limit is active at rest), not the open motor's -R/L alone."""
    plant = bs.batch_plant(axial, rda.control.PID.paper())
    lam = bs.exact_rates(plant)
    J = plant.jacobian_kernel()(0.0, plant.default_state(), np.array(PAPER, dtype=float))
    cur = [j for j, s in enumerate(plant.state_names) if s.startswith("i_")]
    th, drive = plant.actuators, plant.drive
    assert len(cur) == 4
    np.testing.assert_allclose(lam[cur], -(th.params["R"] + drive.K_ci) / th.params["L"], rtol=1e-12)
    np.testing.assert_allclose(np.diag(J)[cur], lam[cur], rtol=1e-6)
    np.testing.assert_array_equal(lam[:12], plant.stiff_rates[:12])       # the vehicle's part unchanged


def test_step_rule_is_the_stability_limit_it_states(axial):
    """The rule's step is stable on the linearisations; at 0.1 s (the first-order lag's step) one ETDRK4
    step grows a mode at full command, and the batched run indeed diverges."""
    pid = rda.control.PID.paper()
    plant = bs.batch_plant(axial, pid)
    dt = rb.default_step(axial, None, controller=pid, setpoint=PAPER)
    assert dt < bs.PROPELLER_CAP
    lam, jac = bs.exact_rates(plant), plant.jacobian_kernel()
    r = np.array(PAPER, dtype=float)
    Js = [jac(0.0, x, r) for x in bs.probe_states(plant)]
    assert len(Js) == 3 and all(bs.is_stable(J, lam, dt / bs.STEP_MARGIN) for J in Js)
    assert not all(bs.is_stable(J, lam, 0.1) for J in Js)
    worst = max(np.abs(np.linalg.eigvals(bs.step_matrix(J, lam, 0.1))).max() for J in Js)
    assert worst > 1.5                       # not a marginal call: a mode grows by half per step
    samples = rb.sample(axial, 2, None, seed=1)
    with pytest.raises(rda.SimulationError, match="diverged"):
        bs.simulate_batch(samples, pid, 10.0, PAPER, dt=0.1, n_points=11)


def test_first_order_step_is_unchanged(rov):
    pid = rda.control.PID.paper()
    assert rb.default_step(rov, None, controller=pid, setpoint=PAPER) == rb.default_step(rov, None)


def test_shaft_monte_carlo_same_on_a_thread_pool_and_agrees_per_sample(shaft):
    pid = rda.control.PID.paper()
    kw = dict(seed=5, setpoint=PAPER, nominal=False, n_points=21)
    serial = rb.monte_carlo(shaft, pid, 10.0, 4, **kw)
    with ThreadPoolExecutor(2) as ex:
        pooled = rb.monte_carlo(shaft, pid, 10.0, 4, executor=ex, chunk_size=2, **kw)
    np.testing.assert_array_equal(serial.x, pooled.x)
    np.testing.assert_array_equal(serial.saturation_time, pooled.saturation_time)
    for d in serial.metrics:
        for key in serial.metrics[d]:
            np.testing.assert_array_equal(serial.metrics[d][key], pooled.metrics[d][key])
    single = rda.simulate(rb.sample_vehicle(serial.samples, 3, PAPER), 10.0, controller=pid, setpoint=PAPER,
                          t_eval=serial.t, rtol=1e-7)
    assert _pose_error(single, serial.x[3]) < TOL


def test_motor_lag_worst_case_agrees_with_its_adaptive_rerun(rov):
    """worst_case re-runs its worst corner with rda.simulate: that run and the batched corner agree."""
    veh = _vehicle(rov, "motor_lag", "shaft_speed")
    wc = rb.worst_case(veh, rda.control.PID.paper(), T_FINAL, {"M": 0.2, "D": 0.3}, setpoint=PAPER, n_points=41)
    assert len(wc.scores) == 4 and wc.run.plant.drive is not None
    assert _pose_error(wc.run, wc.monte_carlo.x[wc.worst]) < TOL
    assert np.ptp(wc.scores) > 0


def test_grid_and_tuner_take_propeller_thrusters(axial):
    pid = rda.control.PID.paper()
    g = rda.sweep.grid(axial, pid, 10.0, scales={"mass": [1.0, 1.2]}, n_points=21)
    nominal = rda.simulate(axial, 10.0, controller=pid, setpoint=PAPER, t_eval=g.t, rtol=1e-7)
    assert np.abs(g.x[0] - nominal.x[:, [nominal.state_names.index(d) for d in g.dofs]]).max() < TOL
    draw = rb.sample(axial, 2, {"M": 0.2, "D": 0.3}, seed=7)
    assert all(rda.build_plant(m, pid).drive is not None for m in tuning.model_set(axial, draw, PAPER))
    out = tuning.tune(axial, pid, 10.0, PAPER, models=draw, max_evaluations=3, max_saturation=None)
    assert out.n_evaluations == 3 and len(out.final["metrics"]) == 2
    assert all(m is not None for m in out.final["metrics"]) and np.isfinite(out.final["objective"])


def test_step_rule_catches_an_unstable_damping_step():
    """BlueROV2 Heavy under its default PID: the damping rule's 0.04 s makes one step grow a mode at rest
    (the batched run diverged); the stable step runs, and a sample agrees with its adaptive run."""
    blue = rda.vehicles.load("bluerov2_heavy")
    pid = rda.control.PID.default_for(blue)
    assert rb.default_step(blue, None) == 0.04
    plant = bs.batch_plant(blue, pid)
    J = plant.jacobian_kernel()(0.0, plant.default_state(), np.array(PAPER, dtype=float))
    assert not bs.is_stable(J, bs.exact_rates(plant), 0.04)
    dt = rb.default_step(blue, None, controller=pid, setpoint=PAPER)
    assert dt < 0.04
    mc = rb.monte_carlo(blue, pid, T_FINAL, 2, seed=3, setpoint=PAPER, nominal=False, n_points=41)
    single = rda.simulate(rb.sample_vehicle(mc.samples, 1, PAPER), T_FINAL, controller=pid, setpoint=PAPER,
                          t_eval=mc.t, rtol=1e-7)
    assert _pose_error(single, mc.x[1]) < TOL
    with pytest.raises(rda.SimulationError, match="diverged"):
        rb.monte_carlo(blue, pid, T_FINAL, 2, seed=3, setpoint=PAPER, nominal=False, n_points=41, dt=0.04)
