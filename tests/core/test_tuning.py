"""rda.tuning.tune: acceptance from the paper's gains, improvement, reproducibility, cancel, robust."""

import threading

import numpy as np
import pytest

import rda_core as rda
from rda_core import robustness as rb
from rda_core import tuning
from rda_core.control.metrics import response_metrics

PAPER = [0.5, 0, 1, 0, 0, 0]


def test_acceptance_tuned_paper_pid(rov):
    """Issue 7 acceptance, run in full: from the paper's gains on the paper's scenario the tuned
    PID meets overshoot <= 10 % and 2 % settling <= 60 s in x, y, z, psi, commands within the
    thrust limits (no saturation at all); y and psi (zero set point) are judged against the band
    of the largest translational step (1 m) and 1 rad (rda_core.control.metrics)."""
    res0 = rda.simulate(rov, 100, controller=rda.control.PID.paper(), setpoint=PAPER)
    assert response_metrics(res0)["z"]["overshoot"] > 60          # the paper's gains do not
    out = tuning.tune(rov, rda.control.PID.paper(), 100.0, PAPER, max_evaluations=350, seed=0)
    assert out.constraints_met, out.final
    assert out.final["objective"] < 0.1 * out.initial["objective"]
    assert "z" in out.report() and "->" in out.report()
    # check independently, with the default solver settings
    res = rda.simulate(rov, 100, controller=out.controller, setpoint=PAPER)
    m = response_metrics(res)
    for d in ("x", "y", "z", "psi"):
        assert m[d]["overshoot"] <= 10.0, (d, m[d])
        assert m[d]["settling_time"] <= 60.0, (d, m[d])
    assert m["actuators"]["saturation_time"] == 0.0
    assert np.abs(res.commands).max() <= 80.0


def test_gradient_based_improves_and_respects_bounds(rov):
    out = tuning.tune(rov, rda.control.PID.paper(), 60.0, PAPER, method="L-BFGS-B", max_evaluations=26)
    assert out.final["objective"] < out.initial["objective"]
    assert out.n_evaluations <= 26
    c = out.controller
    assert np.all(np.concatenate([c.Kp, c.Ki, c.Kd]) >= 1e-3)
    assert np.all(c.Kp <= 1e4)                      # PID.GAINS: Kp in [1e-3, 1e4]


def test_seeded_reproducible(rov):
    a = tuning.tune(rov, rda.control.PID.paper(), 60.0, PAPER, max_evaluations=25, seed=4)
    b = tuning.tune(rov, rda.control.PID.paper(), 60.0, PAPER, max_evaluations=25, seed=4)
    assert np.array_equal(a.controller.Kp, b.controller.Kp) and a.history == b.history


def test_progress_and_cancel(rov):
    cancel = threading.Event()
    seen = []

    def progress(n, best):
        seen.append((n, best))
        if n == 5:
            cancel.set()
    out = tuning.tune(rov, rda.control.PID.paper(), 60.0, PAPER, progress=progress, cancel=cancel)
    assert out.cancelled and out.n_evaluations == 5 and [s[0] for s in seen] == [1, 2, 3, 4, 5]
    assert all(b2 <= b1 for (_, b1), (_, b2) in zip(seen, seen[1:]))   # best so far never worsens


def test_robust_tuning_over_perturbed_models(rov):
    samples = rb.sample(rov, 2, {"M": 0.3, "D": 0.3}, corners=np.array([[1, 1, 0, 0, 0], [-1, -1, 0, 0, 0]]))
    models = [rb.sample_vehicle(samples, k, PAPER) for k in range(2)]
    out = tuning.tune(rov, rda.control.PID.paper(), 60.0, PAPER, models=models, robust="max",
                      max_evaluations=20)
    assert len(out.final["metrics"]) == 2
    assert out.final["objective"] < out.initial["objective"]


def test_tune_sliding_mode_parameters(rov):
    start = rda.control.SlidingMode.default_for(rov)
    out = tuning.tune(rov, start, 40.0, PAPER, max_evaluations=5, max_saturation=None)
    assert out.final["objective"] <= out.initial["objective"]
    assert isinstance(out.controller, rda.control.SlidingMode) and out.controller.model is rov


def test_tuning_reads_gains_and_builds_with_with_gains(rov):
    """The tuned gains are the class's GAINS marked tunable; the result is a new, validated controller."""
    start = rda.control.PID.paper()
    assert tuning.tunable_gains(start) == ("Kp", "Ki", "Kd")
    assert tuning.tunable_gains(rda.control.SlidingMode.default_for(rov)) == ("Lambda", "K_d", "K_s")
    out = tuning.tune(rov, start, 20.0, PAPER, max_evaluations=3, max_saturation=None)
    assert out.controller is not start and type(out.controller) is rda.control.PID
    assert np.array_equal(start.Kp, rda.control.PAPER_GAINS["Kp"])       # the start is untouched
    with pytest.raises(AttributeError):
        out.controller.Kp = [1, 1, 1, 1]
    with pytest.raises(rda.ConfigurationError, match="no gain 'bogus'"):
        tuning.tune(rov, start, 20.0, PAPER, parameters=("bogus",))
    with pytest.raises(rda.ConfigurationError, match="no tunable gains"):
        tuning.tune(rov, rda.control.LQR.default_for(rov), 20.0, PAPER)


def test_bad_method():
    with pytest.raises(rda.ConfigurationError):
        tuning.tune(None, rda.control.PID.paper(), method="bogus")


def test_robust_tuning_is_the_same_on_every_executor(rov):
    """Robust tuning over a grid of models (rda.sweep.scaled_vehicles): each candidate's models run in
    chunks on the executor; serial, a thread pool and a Dask LocalCluster give the same search, bit for bit."""
    from concurrent.futures import ThreadPoolExecutor
    models = rda.sweep.scaled_vehicles(rov, {"mass": [0.8, 1.2], "damping": [0.7, 1.3]})
    assert len(models) == 4 and len({m.name for m in models}) == 4
    kw = dict(models=models, robust="max", max_evaluations=6, max_saturation=None)
    serial = tuning.tune(rov, rda.control.PID.paper(), 20.0, PAPER, **kw)
    assert len(serial.final["metrics"]) == 4
    # the worst model really is worse than the mean: the models differ
    mean = tuning.tune(rov, rda.control.PID.paper(), 20.0, PAPER, **{**kw, "robust": "mean", "max_evaluations": 1})
    assert mean.initial["cost"] < serial.initial["cost"]
    with ThreadPoolExecutor(2) as ex:
        threaded = tuning.tune(rov, rda.control.PID.paper(), 20.0, PAPER, executor=ex, chunk_size=1, **kw)
    assert threaded.history == serial.history
    np.testing.assert_array_equal(threaded.controller.Kp, serial.controller.Kp)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        dask = tuning.tune(rov, rda.control.PID.paper(), 20.0, PAPER, executor=client, **kw)
    assert dask.history == serial.history
    assert [dask.final[k] for k in ("objective", "cost", "violation")] == \
        [serial.final[k] for k in ("objective", "cost", "violation")]
    np.testing.assert_array_equal(dask.controller.Kd, serial.controller.Kd)


def test_robust_tuning_over_a_monte_carlo_draw(rov):
    """models= a draw of rda.robustness.sample: every sample is a model (sample_vehicle at the set point)."""
    draw = rb.sample(rov, 3, {"M": 0.2, "D": 0.3}, seed=7)
    ms = tuning.model_set(rov, draw, PAPER)
    assert len(ms) == 3
    np.testing.assert_array_equal(ms[1].M, draw.batch.M[1])
    with pytest.raises(rda.ConfigurationError, match="constant setpoint"):
        tuning.model_set(rov, draw, [PAPER, [0, 0, 2, 0, 0, 0]])
    with pytest.raises(rda.ConfigurationError, match="at least one model"):
        tuning.model_set(rov, [], PAPER)


def test_cancel_during_a_chunked_evaluation(rov):
    """Cancel set while a candidate's chunks run: the search stops with the best gains so far."""
    from concurrent.futures import ThreadPoolExecutor
    cancel = threading.Event()
    models = rda.sweep.scaled_vehicles(rov, {"damping": [0.8, 1.0, 1.2]})

    def progress(n, best):
        if n == 2:
            cancel.set()
    with ThreadPoolExecutor(2) as ex:
        out = tuning.tune(rov, rda.control.PID.paper(), 10.0, PAPER, models=models, executor=ex, chunk_size=1,
                          progress=progress, cancel=cancel, max_saturation=None)
    assert out.cancelled and out.n_evaluations == 2
