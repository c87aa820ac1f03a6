"""Monte Carlo and worst case: batched runs vs single adaptive runs, envelopes, bounds, seeds."""

import numpy as np
import pytest

import rda_core as rda
from rda_core import robustness as rb

PAPER = [0.5, 0, 1, 0, 0, 0]
#: stated agreement of a batched (RK4, dt = 0.04 s) sample with its own adaptive run [m, rad]
TOL = 1e-3


@pytest.fixture(scope="module")
def mc(rov):
    return rb.monte_carlo(rov, rda.control.PID.paper(), 100.0, 40, seed=11, setpoint=PAPER)


def test_samples_agree_with_their_own_adaptive_runs(rov, mc):
    pid = rda.control.PID.paper()
    for k in (0, 17, 39):
        single = rda.simulate(rb.sample_vehicle(mc.samples, k, PAPER), 100.0, controller=pid, setpoint=PAPER,
                              t_eval=mc.t, rtol=1e-7)
        err = np.abs(single.x - mc.x[k]).max(0)
        names = single.state_names
        assert err[[names.index(n) for n in ("x", "y", "z", "phi", "theta", "psi")]].max() < TOL, k
    # and the samples really differ from each other (the perturbation is not a no-op)
    assert np.ptp(mc["z"][:, -1]) > 1e-3 or np.ptp(mc["z"].max(1)) > 1e-2


def test_nominal_run_inside_envelope(mc):
    for name in ("x", "z"):
        env = mc.envelope(name)
        y = mc.nominal[name]
        assert np.all(y <= env["max"] + 1e-6) and np.all(y >= env["min"] - 1e-6), name
        assert np.all(env["p5"] <= env["p50"]) and np.all(env["p50"] <= env["p95"])


def test_pass_fail_against_specs(mc):
    # the paper's PID overshoots z by ~68 %: no sample meets a 10 % spec, all meet a 200 % one
    assert mc.pass_rate == 0.0
    assert np.all(mc.metrics["z"]["overshoot"] > 30)
    loose = rb._judge(mc.t, mc.x, mc.state_names, mc.setpoint, ("z",), mc.saturation_time,
                      {"max_overshoot": 200.0}, 100.0)[1]
    assert loose.all()


def test_same_seed_same_envelope(rov):
    pid = rda.control.PID.paper()
    a = rb.monte_carlo(rov, pid, 20.0, 6, seed=5, nominal=False)
    b = rb.monte_carlo(rov, pid, 20.0, 6, seed=5, nominal=False)
    c = rb.monte_carlo(rov, pid, 20.0, 6, seed=6, nominal=False)
    assert np.array_equal(a.envelope("z")["p95"], b.envelope("z")["p95"])
    assert not np.array_equal(a.envelope("z")["p95"], c.envelope("z")["p95"])


def test_sample_bounds(rov):
    s = rb.sample(rov, 500, {"M": 0.2, "D": 0.3, "g": 0.1, "C": (0.001, 0.001)}, seed=1)
    ratio_d = s.batch.D_quad / rov.D_quad
    assert ratio_d.min() >= 0.7 and ratio_d.max() <= 1.3 and ratio_d.max() > 1.25
    ratio_m = s.batch.M[:, 0, 0] / rov.M[0, 0]
    assert ratio_m.min() >= 0.8 and ratio_m.max() <= 1.2
    bg = (s.batch.r_B - s.batch.r_G)[:, 2] / (rov.r_B - rov.r_G)[2]
    assert bg.min() >= 0.9 and bg.max() <= 1.1
    assert np.abs(s.coriolis).max() <= 1.0
    assert np.all(np.linalg.eigvalsh(s.batch.M)[:, 0] > 0)
    ab = rb.sample(rov, 3, {"D": {"abs": 5.0}}, seed=1)
    assert np.abs(ab.batch.D_quad - rov.D_quad).max() <= 5.0
    with pytest.raises(rda.ConfigurationError):
        rb.sample(rov, 3, {"mass": 0.1})


def test_state_dependent_coriolis_bound(rov):
    """The extra force is s (a ||L|| + b) with L = [eta - eta_d, eta']: check its size."""
    a, b = 0.01, 0.5
    from rda_core.batch_simulation import UncertainVehicle
    from rda_core.jit import block_batch
    law = block_batch(UncertainVehicle.law)
    s = rb.sample(rov, 2, {"C": (a, b)}, corners=np.array([[0, 0, 0, 1, 0], [0, 0, 0, -1, 0]]))
    x = np.zeros((2, 12))
    x[:, 0], x[:, 8] = 0.3, 0.2          # u = 0.3 m/s, z = 0.2 m
    eta_d = np.array(PAPER)
    forces = np.zeros((2, 4 + 6))

    def nu_dot_of(samples, n):
        dx, y = np.empty((n, 12)), np.empty((n, 6))
        law(0.0, x[:n], forces[:n], x[:n], samples.parameters(eta_d), dx, y)
        return dx[:, :6]
    nu_dot = nu_dot_of(s, 2)
    base = nu_dot_of(rb.sample(rov, 1, {}), 1)[0]
    L = np.concatenate([x[0, 6:12] - eta_d, [0.3, 0, 0, 0, 0, 0]])
    delta = (a * np.linalg.norm(L) + b) * np.ones(6)
    assert np.allclose(rov.M @ (base - nu_dot[0]), delta, rtol=1e-9)
    assert np.allclose(rov.M @ (base - nu_dot[1]), -delta, rtol=1e-9)


def test_worst_case_corners(rov):
    pid = rda.control.PID.paper()
    wc = rb.worst_case(rov, pid, 60.0, {"M": 0.2, "D": 0.3}, setpoint=PAPER)
    assert wc.corners.shape == (4, 5) and set(np.unique(wc.corners[:, :2])) == {-1.0, 1.0}
    assert wc.scores[wc.worst] == wc.scores.max()
    k = wc.worst
    names = wc.run.state_names
    for n in ("x", "z"):
        assert np.abs(wc.run[n] - wc.monte_carlo[n][k]).max() < TOL
    # the worst corner is at least as bad as the nominal plant, by the same criterion
    nominal = rda.simulate(rov, 60.0, controller=pid, setpoint=PAPER, t_eval=wc.monte_carlo.t)
    m = rda.control.metrics.response_metrics(nominal)
    nominal_score = max(m[d]["overshoot"] for d in ("x", "y", "z", "psi"))
    assert wc.scores[k] >= nominal_score - 1e-3
    assert wc.scores.min() < wc.scores.max()  # the corners differ
    assert "z" in names


def test_batched_model_based_controller_agrees(rov):
    ctl = rda.control.SlidingMode.default_for(rov)
    mc = rb.monte_carlo(rov, ctl, 30.0, 3, {"M": 0.3, "D": 0.3}, seed=2, setpoint=[1, -1, 2, 0, 0, 0.5],
                        nominal=False)
    single = rda.simulate(rb.sample_vehicle(mc.samples, 1, [1, -1, 2, 0, 0, 0.5]), 30.0, controller=ctl,
                          setpoint=[1, -1, 2, 0, 0, 0.5], t_eval=mc.t, rtol=1e-7)
    for n in ("x", "y", "z", "psi"):
        assert np.abs(single[n] - mc[n][1]).max() < TOL, n


def test_worst_case_in_chunks_on_a_pool_is_the_same(rov):
    """worst_case(executor=, chunk_size=): the corners travel with their chunks; the same scores and worst."""
    from concurrent.futures import ThreadPoolExecutor
    pid = rda.control.PID.paper()
    bounds = {"M": 0.2, "D": 0.3, "g": 0.1}
    one = rb.worst_case(rov, pid, 20.0, bounds, n_points=41)
    seen = []
    with ThreadPoolExecutor(2) as ex:
        pooled = rb.worst_case(rov, pid, 20.0, bounds, n_points=41, executor=ex, chunk_size=3, on_chunk=seen.append)
    assert sorted(p["start"] for p in seen) == [0, 3, 6]
    np.testing.assert_array_equal(one.scores, pooled.scores)
    assert one.worst == pooled.worst
    np.testing.assert_array_equal(one.monte_carlo.x, pooled.monte_carlo.x)
    with pytest.raises(rda.ConfigurationError, match="criterion"):
        rb.worst_case(rov, pid, 20.0, bounds, criterion="bogus")
