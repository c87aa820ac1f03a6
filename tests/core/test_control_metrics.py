"""Metrics against analytic first- and second-order responses; references."""

import math

import numpy as np
import pytest
from scipy import signal

import rda_core as rda
from rda_core.control import metrics, references

T = np.linspace(0.0, 60.0, 120001)


def test_first_order_response():
    tau = 2.0
    y = 1.0 - np.exp(-T / tau)
    m = metrics.step_metrics(T, y, 1.0)
    assert m["rise_time"] == pytest.approx(tau * math.log(9.0), abs=1e-3)
    assert m["settling_time"] == pytest.approx(tau * math.log(50.0), abs=1e-3)
    assert m["overshoot"] == 0.0
    assert m["IAE"] == pytest.approx(tau, rel=1e-5)
    assert m["ISE"] == pytest.approx(tau / 2, rel=1e-5)
    assert m["ITAE"] == pytest.approx(tau ** 2, rel=1e-5)
    assert m["steady_state_error"] == pytest.approx(math.exp(-60 / tau), abs=1e-12)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_second_order_response(zeta):
    wn = 1.5
    _, y = signal.step(([wn ** 2], [1, 2 * zeta * wn, wn ** 2]), T=T)
    m = metrics.step_metrics(T, 2.0 * y, 2.0)  # a 2 m step
    assert m["overshoot"] == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)), rel=1e-4)
    # 2 % settling lies between the envelope bound's estimate at its crossing and the last peak's
    wd = wn * math.sqrt(1 - zeta ** 2)
    env = math.log(0.02 * math.sqrt(1 - zeta ** 2)) / (-zeta * wn)
    assert env - math.pi / wd <= m["settling_time"] <= env + 1e-3
    # IAE of the error: integrate |e| analytically via the closed form
    e = np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * T))
    assert m["IAE"] == pytest.approx(2.0 * np.trapezoid(np.abs(e), T), rel=1e-6)


def test_zero_step_band_scale():
    y = 0.05 * np.sin(T) * np.exp(-T / 10)
    m = metrics.step_metrics(T, y, 0.0, scale=1.0)
    assert math.isnan(m["rise_time"])
    assert m["overshoot"] == pytest.approx(100 * np.abs(y).max(), rel=1e-9)
    assert 0.02 < np.abs(y[T >= m["settling_time"] - 0.01]).max() * 1.01 or m["settling_time"] > 0
    assert np.abs(y[T > m["settling_time"]]).max() <= 0.02


def test_actuator_saturation_time():
    t = np.linspace(0, 10, 10001)
    c = np.column_stack([np.where((t > 2) & (t < 5), 100.0, 10.0), np.zeros_like(t)])
    a = metrics.actuator_metrics(t, c, [[-80, 80], [-80, 80]])
    assert a["saturation_time"] == pytest.approx(3.0, abs=2e-3)
    assert a["saturation_fraction"] == pytest.approx(0.3, abs=2e-4)
    assert a["saturation_time_per_input"][1] == 0.0
    assert a["effort"] == pytest.approx(3 * 100 + 7 * 10, rel=1e-3)


def test_paper_pid_metrics(rov):
    res = rda.simulate(rov, 100, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0])
    m = metrics.response_metrics(res)
    assert 60 < m["z"]["overshoot"] < 75          # "about two thirds" (issue 7)
    assert m["x"]["overshoot"] > 10
    assert m["y"]["overshoot"] < 1e-3 and m["psi"]["overshoot"] < 1e-3
    assert m["actuators"]["saturation_time"] == 0.0


def test_smooth_reference_is_the_third_order_model():
    w = 0.4
    ref = references.smooth(2.0, w, t0=1.0, initial=0.5)
    t = np.linspace(0, 40, 4001)
    _, y = signal.step(([w ** 3], [1, 3 * w, 3 * w ** 2, w ** 3]), T=t)
    got = np.array([ref(ti + 1.0) for ti in t])
    assert np.allclose(got, 0.5 + 2.0 * y, atol=1e-9)
    assert ref(0.5) == 0.5


def test_step_ramp_waypoints_combine(rov):
    assert references.step(1.0, 2.0)(1.99) == 0.0 and references.step(1.0, 2.0)(2.0) == 1.0
    r = references.ramp(0.1, t0=1.0, duration=5.0)
    assert r(0.5) == 0.0 and r(3.0) == pytest.approx(0.2) and r(100) == pytest.approx(0.5)
    wp = references.waypoints([(0, 1.0), (10, 3.0)])
    assert wp(5) == 1.0 and wp(10) == 3.0
    wps = references.waypoints([(0, 1.0), (10, 3.0)], omega=1.0)
    assert wps(9.99) == pytest.approx(1.0, abs=5e-3) and wps(60) == pytest.approx(3.0, abs=1e-9)
    sp = references.combine(z=references.smooth(1.0, 0.3), psi=0.2)
    assert np.allclose(sp(100), [0, 0, 1, 0, 0, 0.2], atol=1e-9)
    res = rda.simulate(rov, 20, controller=rda.control.PID.paper(), setpoint=sp)
    assert np.allclose(res["z_d"], [sp(t)[2] for t in res.t])
    with pytest.raises(rda.ConfigurationError):
        references.combine(q=1.0)


def test_batched_metrics_equal_the_single_response_metrics():
    """step_metrics_batch is the same definitions on many rows: each row equals step_metrics of it."""
    import math

    import numpy as np

    from rda_core.control.metrics import step_metrics, step_metrics_batch
    rng = np.random.default_rng(7)
    t = np.linspace(0, 50, 301)
    Y = 1 - np.exp(-t[None, :] / rng.uniform(1, 20, (40, 1))) * np.cos(rng.uniform(0, 2, (40, 1)) * t[None, :])
    Y[::7] = 0.0                                    # rows that never move (no step) and never settle
    Y[3] = 1.0                                      # a row already at the reference
    for r, scale in ((1.0, None), (0.0, 0.5)):
        batch = step_metrics_batch(t, Y, r, scale)
        for k in range(len(Y)):
            one = step_metrics(t, Y[k], r, scale)
            for key, value in one.items():
                got = batch[key][k]
                assert (math.isnan(value) and math.isnan(got)) or got == value, (k, key, got, value)
