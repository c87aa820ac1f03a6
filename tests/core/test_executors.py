"""Scale-out: the same seed gives the same Monte Carlo on every executor; stores resume; lost chunks re-run."""

import multiprocessing
import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import rda_core as rda
from rda_core import executors, robustness

PAPER = [0.5, 0, 1, 0, 0, 0]
N = 1000
T_FINAL = 30.0


@pytest.fixture(scope="module")
def rov():
    return rda.vehicles.load("rrc_rov2")


@pytest.fixture(scope="module")
def serial(rov):
    return robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False, n_points=61)


def _same(a, b):
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.saturation_time, b.saturation_time)
    np.testing.assert_array_equal(a.passed, b.passed)
    for d in a.metrics:
        for k in a.metrics[d]:
            np.testing.assert_array_equal(a.metrics[d][k], b.metrics[d][k])


def test_samples_do_not_depend_on_how_many_are_drawn(rov):
    whole = robustness.sample(rov, 20, seed=3)
    part = robustness.sample(rov, 5, seed=3, first=10)
    np.testing.assert_array_equal(whole.batch.M[10:15], part.batch.M)
    np.testing.assert_array_equal(whole.batch.D_lin[10:15], part.batch.D_lin)
    np.testing.assert_array_equal(whole.coriolis[10:15], part.coriolis)
    other = robustness.sample(rov, 20, seed=4)
    assert not np.array_equal(whole.batch.M, other.batch.M)


def test_chunking_in_process_is_bit_for_bit(rov, serial):
    chunked = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False, n_points=61,
                                     chunk_size=137)
    _same(serial, chunked)


def test_thread_pool_is_bit_for_bit(rov, serial):
    with ThreadPoolExecutor(2) as ex:
        res = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False,
                                     n_points=61, executor=ex, chunk_size=300)
    _same(serial, res)


def test_process_pool_is_bit_for_bit(rov, serial):
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        res = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False,
                                     n_points=61, executor=ex, chunk_size=250)
    _same(serial, res)


def test_dask_local_cluster_is_bit_for_bit(rov, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        res = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False,
                                     n_points=61, executor=client, chunk_size=200)
    _same(serial, res)


def test_store_resumes_after_an_interruption(rov, serial, tmp_path):
    """A run cancelled after its first chunks resumes from the store and ends with the uninterrupted result."""
    store = tmp_path / "mc"
    cancel = threading.Event()
    seen = []

    def progress(fraction):
        seen.append(fraction)
        if len(seen) == 2:
            cancel.set()             # stop after two chunks were written
    with pytest.raises(rda.SimulationCancelled):
        robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False, n_points=61,
                               chunk_size=200, store=store, cancel=cancel, progress=progress)
    written = sorted(store.glob("chunk-*.parquet"))
    assert len(written) == 2
    stamps = {f: f.stat().st_mtime_ns for f in written}
    resumed = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False,
                                     n_points=61, chunk_size=200, store=store)
    assert all(f.stat().st_mtime_ns == stamps[f] for f in written)        # the finished chunks were not re-run
    assert len(sorted(store.glob("chunk-*.parquet"))) == 5
    idx = [serial.state_names.index(d) for d in resumed.dofs]
    np.testing.assert_array_equal(resumed.x, serial.x[:, :, idx])
    np.testing.assert_array_equal(resumed.passed, serial.passed)
    for d in serial.metrics:
        np.testing.assert_array_equal(resumed.metrics[d]["overshoot"], serial.metrics[d]["overshoot"])
    # a loaded store gives the same rows
    manifest, rows = executors.load_store(store)
    assert manifest["n_samples"] == N and rows["sample"].tolist() == list(range(N))
    np.testing.assert_array_equal(rows["z.overshoot"], serial.metrics["z"]["overshoot"])


def test_store_refuses_other_arguments(rov, tmp_path):
    store = tmp_path / "mc"
    robustness.monte_carlo(rov, rda.control.PID.paper(), 5.0, 20, seed=1, nominal=False, n_points=11, store=store)
    with pytest.raises(rda.ConfigurationError, match="other arguments"):
        robustness.monte_carlo(rov, rda.control.PID.paper(), 5.0, 20, seed=2, nominal=False, n_points=11,
                               store=store)


def test_a_killed_dask_worker_loses_nothing(rov, serial):
    """A worker killed while its chunks run: Dask re-runs them; every sample is counted once."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster, distributed.Client(cluster) as client:
        killed = []

        def progress(fraction):
            if not killed:
                worker = next(iter(cluster.workers.values()))
                # SIGKILL from outside, as the OOM killer sends it (AsyncProcess.kill needs an event loop
                # in this thread, which an earlier asyncio.run in the same worker process leaves unset)
                os.kill(worker.process.process.pid, signal.SIGKILL)
                killed.append(fraction)
        res = robustness.monte_carlo(rov, rda.control.PID.paper(), T_FINAL, N, seed=5, nominal=False,
                                     n_points=61, executor=client, chunk_size=100, progress=progress)
    assert killed
    _same(serial, res)


def test_bad_executor_and_chunk_size_are_named(rov):
    with pytest.raises(rda.ConfigurationError, match="executor"):
        robustness.monte_carlo(rov, rda.control.PID.paper(), 5.0, 10, nominal=False, executor=object())
    with pytest.raises(rda.ConfigurationError, match="chunk_size"):
        robustness.monte_carlo(rov, rda.control.PID.paper(), 5.0, 10, nominal=False, chunk_size=0)


# ---------------------------------------------------------------------- parameter grids
def test_grid_rows_are_the_runs_they_describe(rov):
    """Each grid row (damping scale x controller gains x current) equals its own adaptive run."""
    from rda_core.batch_simulation import UncertainVehicle
    from rda_core.sweep import _vehicle_row
    pid = rda.control.PID.paper()
    ctrls = [pid.with_gains(Kp=np.array(pid.Kp) * f) for f in (0.5, 2.0)]
    cur = rda.Current(0.2, 1.57)
    g = rda.sweep.grid(rov, pid, 40.0, scales={"damping": [0.7, 1.3]}, controllers=ctrls, currents=[None, cur],
                       n_points=41)
    assert len(g) == 8 and {p["controller"] for p in g.points} == {0, 1}
    for k in (0, 3, 6):
        p = g.points[k]
        veh = UncertainVehicle(rov, _vehicle_row(rov, p["scale"], p["current"]))
        res = rda.simulate(veh, 40.0, controller=ctrls[p["controller"]], setpoint=p["setpoint"], t_eval=g.t,
                           rtol=1e-8, atol=1e-10)
        for j, d in enumerate(g.dofs):
            assert np.abs(res[d] - g.x[k, :, j]).max() < 1e-3, (k, d)
    # the current row equals rda.simulate with that current on the unscaled vehicle
    plain = rda.sweep.grid(rov, pid, 40.0, currents=[cur], n_points=41)
    res = rda.simulate(rov, 40.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], current=cur, t_eval=plain.t,
                       rtol=1e-8, atol=1e-10)
    assert np.abs(res["y"] - plain.x[0, :, 1]).max() < 1e-3
    assert np.abs(res["y"]).max() > 0.05          # the current really pushes the vehicle


def test_grid_is_the_same_on_a_pool(rov):
    pid = rda.control.PID.paper()
    kw = dict(scales={"mass": [0.8, 1.0, 1.2], "damping": [0.7, 1.3]},
              setpoints=[[0.5, 0, 1, 0, 0, 0], [0, 0, 2, 0, 0, 1]], n_points=31)
    one = rda.sweep.grid(rov, pid, 20.0, **kw)
    with ThreadPoolExecutor(2) as ex:
        pooled = rda.sweep.grid(rov, pid, 20.0, executor=ex, chunk_size=5, **kw)
    np.testing.assert_array_equal(one.x, pooled.x)
    np.testing.assert_array_equal(one.metrics["z"]["IAE"], pooled.metrics["z"]["IAE"])


def test_grid_arguments_are_named(rov):
    pid = rda.control.PID.paper()
    with pytest.raises(rda.ConfigurationError, match="scales"):
        rda.sweep.grid(rov, pid, 10.0, scales={"weight": [1.0]})
    with pytest.raises(rda.ConfigurationError, match="scales"):
        rda.sweep.grid(rov, pid, 10.0, scales={"mass": [-1.0]})
    with pytest.raises(rda.ConfigurationError, match="one law"):
        rda.sweep.grid(rov, pid, 10.0, controllers=[pid, rda.control.NonlinearPID.default_for(rov)])


def test_a_scaled_vehicle_is_its_grid_row(rov):
    """rda.sweep.scaled_vehicle: the nominal scaling runs as the vehicle itself; a scaling as its grid row."""
    pid = rda.control.PID.paper()
    t = np.linspace(0, 30.0, 31)
    nominal = rda.sweep.scaled_vehicle(rov, {})
    a = rda.simulate(nominal, 30.0, controller=pid, setpoint=PAPER, t_eval=t, rtol=1e-8, atol=1e-10)
    b = rda.simulate(rov, 30.0, controller=pid, setpoint=PAPER, t_eval=t, rtol=1e-8, atol=1e-10)
    assert np.abs(a["z"] - b["z"]).max() < 1e-6
    g = rda.sweep.grid(rov, pid, 30.0, scales={"mass": [1.3], "damping": [0.6]}, n_points=31)
    heavy = rda.sweep.scaled_vehicle(rov, {"mass": 1.3, "damping": 0.6})
    np.testing.assert_allclose(heavy.M, rov.M * 1.3)
    c = rda.simulate(heavy, 30.0, controller=pid, setpoint=PAPER, t_eval=t, rtol=1e-8, atol=1e-10)
    assert np.abs(c["z"] - g.x[0, :, 2]).max() < 1e-3
    assert np.abs(c["z"] - b["z"]).max() > 1e-2                 # the scaling matters
    with pytest.raises(rda.ConfigurationError, match="combinations"):
        rda.sweep.scaled_vehicles(rov, {"mass": [1.0] * 1001, "damping": [1.0] * 1001})


def test_partial_results_arrive_per_chunk(rov):
    """on_chunk: every chunk once, with its own samples' metrics; together they are the final result."""
    pid = rda.control.PID.paper()
    seen = []
    with ThreadPoolExecutor(2) as ex:
        mc = robustness.monte_carlo(rov, pid, 10.0, 60, seed=2, nominal=False, n_points=21, executor=ex,
                                    chunk_size=25, on_chunk=seen.append)
    assert sorted((p["start"], p["stop"]) for p in seen) == [(0, 25), (25, 50), (50, 60)]
    for p in seen:
        own = slice(p["start"], p["stop"])
        np.testing.assert_array_equal(p["metrics"]["z"]["overshoot"], mc.metrics["z"]["overshoot"][own])
        np.testing.assert_array_equal(p["passed"], mc.passed[p["start"]:p["stop"]])
    rows = []
    g = rda.sweep.grid(rov, pid, 10.0, scales={"damping": [0.5, 1.0, 2.0]}, n_points=21, chunk_size=2,
                       specs={"max_overshoot": 1e6}, on_chunk=rows.append)
    assert [(p["start"], p["stop"]) for p in rows] == [(0, 2), (2, 3)] and g.passed.all()
    strict = rda.sweep.grid(rov, pid, 10.0, scales={"damping": [0.5, 1.0, 2.0]}, n_points=21,
                            specs={"max_settling": 1.0})
    assert not strict.passed.any()                     # nothing settles (2 %) within 1 s of a 10 s run


def test_failure_rate_interval():
    """Clopper-Pearson: 0 failures of 3,000 -> [0, 1 - 0.025^(1/3000)] (the exact bound, closed form)."""
    rate, low, high = robustness.failure_rate(0, 3000)
    assert rate == 0.0 and low == 0.0
    assert high == pytest.approx(1 - 0.025 ** (1 / 3000), rel=1e-9)
    rate, low, high = robustness.failure_rate(5, 100)
    assert low < rate == 0.05 < high
    with pytest.raises(rda.ConfigurationError, match="n_failed"):
        robustness.failure_rate(7, 5)
    with pytest.raises(rda.ConfigurationError, match="confidence"):
        robustness.failure_rate(1, 5, confidence=1.0)
