"""The simulation engine: methods, options, outputs, exports and failures."""

import json
import math
import threading

import numpy as np
import pytest

import rda_core as rda


@pytest.fixture(scope="module")
def paper():
    rov = rda.vehicles.load("rrc_rov2")
    return rov, rda.control.PID.paper()


@pytest.mark.parametrize("method", ["LSODA", "Radau", "BDF", "RK23", "RK4"])
def test_methods_agree_on_paper_example(paper, method):
    rov, pid = paper
    ref = rda.simulate(rov, 30.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], method="DOP853", rtol=1e-9)
    res = rda.simulate(rov, 30.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], method=method, rtol=1e-4)
    np.testing.assert_allclose(res["z"], ref["z"], atol=2e-3)
    assert res.method == method and res.nfev > 0


def test_open_loop_inputs_function_of_time(paper):
    rov, _ = paper
    res = rda.simulate(rov, 20.0, inputs=lambda t: [20.0 * (t > 5), 20.0 * (t > 5), 0, 0])
    assert np.abs(res["u"][res.t < 5]).max() == 0.0
    assert res["u"][-1] > 0.1
    # commands recorded as given, forces lag behind by the thruster dynamics
    k = np.searchsorted(res.t, 5.02)
    assert res["c_T1"][k] == 20.0
    assert 0.0 < res["F_T1"][k] < 0.97 * 20.0
    assert res["F_T1"][-1] == pytest.approx(0.97 * 20.0, rel=1e-4)
    assert res["X"][-1] == pytest.approx(2 * 0.97 * 20.0, rel=1e-4)


def test_thruster_saturation_limits_force_not_command(paper):
    rov, _ = paper
    res = rda.simulate(rov, 5.0, inputs=[500.0, 0, 0, 0])
    assert res["c_T1"][-1] == 500.0
    assert res["F_T1"][-1] == pytest.approx(0.97 * 80.0, rel=1e-4)


def test_csv_and_json_exports(paper, tmp_path):
    rov, pid = paper
    res = rda.simulate(rov, 10.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0])
    path = tmp_path / "run.csv"
    res.to_csv(path)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:4] == ["t [s]", "u [m/s]", "v [m/s]", "w [m/s]"]
    assert "z [m]" in header and "psi [rad]" in header and "c_T1 [N]" in header and "Z [N]" in header
    last = np.array([float(v) for v in lines[-1].split(",")])
    assert last[header.index("z [m]")] == res["z"][-1]
    assert len(lines) == len(res.t) + 1
    doc = json.loads(res.to_json())
    assert doc["signals"]["z"]["unit"] == "m"
    assert doc["signals"]["z"]["values"][-1] == res["z"][-1]
    with pytest.raises(KeyError, match="no signal"):
        res["nope"]


def test_progress_and_cancel(paper):
    rov, pid = paper
    seen = []
    rda.simulate(rov, 50.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], progress=seen.append)
    assert seen[-1] == 1.0 and all(b >= a for a, b in zip(seen, seen[1:])) and len(seen) > 10
    cancel = threading.Event()

    def stop_half_way(frac):
        if frac > 0.5:
            cancel.set()
    with pytest.raises(rda.SimulationCancelled):
        rda.simulate(rov, 50.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], progress=stop_half_way,
                     cancel=cancel)


class _Scalar:
    """A one-state model of the protocol, x' = a x (+ NaN after t_nan)."""

    state_names, state_units = ("s",), ("-",)
    input_names, input_units = ("in",), ("-",)
    input_limits = np.array([[-1.0, 1.0]])

    def __init__(self, a, t_nan=math.inf):
        self.a, self.t_nan = a, t_nan

    def default_state(self):
        return np.array([1.0])

    def derivative(self, t, x, u):
        return np.array([math.nan if t > self.t_nan else self.a * x[0]])


@pytest.mark.parametrize("method", ["LSODA", "RK45", "RK4"])
def test_divergence_raises_with_time_and_state(method):
    with pytest.raises(rda.SimulationError, match="diverged") as err:
        rda.simulate(_Scalar(1.0), 40.0, method=method)
    # e^t passes 1e8 at t = 18.42 s; the error names the state and a time near it (checked every 16 evaluations)
    assert err.value.state == "s"
    assert 17.0 < err.value.t < 23.0


def test_nan_derivative_raises():
    with pytest.raises(rda.SimulationError, match="derivative of state 's' is nan"):
        rda.simulate(_Scalar(-1.0, t_nan=2.0), 5.0, method="RK45")


def test_singular_attitude_is_reported(paper):
    rov, _ = paper
    x0 = np.zeros(12)
    x0[10] = math.pi / 2
    with pytest.raises(rda.SimulationError, match="singular"):
        rda.simulate(rov, 1.0, x0)


@pytest.mark.parametrize("kwargs, message", [
    ({"t_final": -1.0}, "t_final"),
    ({"t_final": float("nan")}, "t_final"),
    ({"method": "Euler"}, "unknown method"),
    ({"setpoint": [0.5, 0, 1]}, "setpoint needs 6 values"),
    ({"setpoint": [float("inf"), 0, 1, 0, 0, 0]}, "setpoint must be finite"),
    ({"x0": [1, 2, 3]}, "x0 needs 12 vehicle states"),
    ({"rtol": 0.0}, "rtol"),
    ({"rtol": 1e-20}, "rtol must be >= 2.22"),
    ({"t_final": 1e308}, "t_final must be <= 1e"),
])
def test_bad_arguments_raise_configuration_errors(paper, kwargs, message):
    rov, pid = paper
    args = {"t_final": 10.0, "controller": pid, "setpoint": [0.5, 0, 1, 0, 0, 0], **kwargs}
    with pytest.raises(rda.ConfigurationError, match=message):
        rda.simulate(rov, **args)


@pytest.mark.parametrize("gains, message", [
    ({"Kp": [1, 2, 3]}, "Kp needs 4 values"),
    ({"Ki": [-1, 0, 0, 0]}, "Ki must be finite and >= 0"),
    ({"Kd": [float("nan"), 0, 0, 0]}, "Kd must be finite"),
])
def test_bad_pid_gains(gains, message):
    base = {"Kp": [11, 11, 9, 1], "Ki": [2, 4, 1, 2], "Kd": [1, 1, 2, 1], **gains}
    with pytest.raises(rda.ConfigurationError, match=message):
        rda.control.PID(**base)


def test_result_eta_nu_and_plant_protocol(paper):
    rov, pid = paper
    plant = rda.build_plant(rov, controller=pid)
    assert plant.input_names == ("x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d")
    assert len(plant.state_names) == 20 and len(plant.default_atol) == 20
    x = np.random.default_rng(0).normal(size=20) * 0.1
    d = plant.derivative(0.0, x, [0.5, 0, 1, 0, 0, 0])
    assert d.shape == (20,)
    np.testing.assert_allclose(d[:12], rov.derivative(0.0, x[:12], x[12:16]))
    res = rda.simulate(plant, 5.0, setpoint=[0.5, 0, 1, 0, 0, 0])
    assert res.eta.shape == (len(res.t), 6) and res.nu.shape == (len(res.t), 6)
    np.testing.assert_array_equal(res.eta[:, 2], res["z"])


def test_paper_pid_runs_thrust_curve_vehicles_through_the_inverse_curve():
    """BlueROV2's T200 commands are normalised: the PID's forces go through the inverse thrust curve."""
    blue = rda.vehicles.load("bluerov2_heavy")
    res = rda.simulate(blue, 120.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0])
    assert res["x"][-1] == pytest.approx(0.5, abs=0.01)
    assert res["z"][-1] == pytest.approx(1.0, abs=0.01)
    assert abs(res["psi"][-1]) < 0.01
    # hovering: the vertical thrusters' commands hold the 0.98 N net weight, well inside [-1, 1]
    assert np.all(np.abs(res.commands[-1]) < 0.1)


def test_disturbance_force_enters_the_dynamics():
    rov = rda.vehicles.load("rrc_rov2")
    # a constant 100 N surge push from outside (a tether, say): same steady speed as 100 N of thrust
    push = rda.simulate(rov, 30.0, actuators=None, disturbance=lambda t, eta, nu: [100.0, 0, 0, 0, 0, 0],
                        method="DOP853", rtol=1e-10, atol=1e-12)
    from scipy.optimize import brentq
    u_pred = brentq(lambda u: 252.98 * u + 423.0 * u * abs(u) - 100.0, 0, 10)
    assert push["u"][-1] == pytest.approx(u_pred, rel=1e-6)
    assert abs(push["theta"][-1]) < 1e-9  # no thruster lever arm: no pitch moment
    with pytest.raises(rda.ConfigurationError, match="matrix vehicle"):
        rda.simulate(rda.vehicles.load("dsrv"), 1.0, disturbance=lambda t, eta, nu: [0] * 6)


def test_fitted_tether_force_as_disturbance():
    import rda_core.design as rd
    rov = rda.vehicles.load("rrc_rov2")
    tether = rd.Tether.from_material(300.0, 0.014, 200e9, 1.0)
    sweep = rd.tether_sweep(tether, [2.0, 6.0, 10.0, 14.0, 18.0, 22.0], 299.0)
    fit = rd.fit_polynomial(sweep.offsets, sweep.horizontal, 3)
    vfit = rd.fit_polynomial(sweep.offsets, sweep.vertical, 3)
    assert fit.r2 > 0.99
    force = rd.FittedTetherForce(horizontal=fit, vertical=vfit, top=(0.0, 0.0, 0.0))
    x0 = np.zeros(12)
    x0[6], x0[8] = 10.0, 299.0  # 10 m from the top end, at the sweep's depth
    res = rda.simulate(rov, 20.0, x0, disturbance=force.disturbance)
    free = rda.simulate(rov, 20.0, x0)
    # the tether pulls the vehicle: it moves, the free vehicle does not
    assert np.abs(res["x"] - 10.0).max() > 1e-3 and np.abs(free["x"] - 10.0).max() == 0.0
