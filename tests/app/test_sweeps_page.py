"""The Sweeps page without a browser: its job, partial results, limits, refusals, cancel and Dask."""

import asyncio
import threading

import numpy as np
import pytest

import rda_core as rda
from rda_app import jobs
from rda_app.components import sweeps_model as sm
from rda_app.pages.sweeps import SweepsPage
from rda_app.runner import VehicleSource

PAPER = [0.5, 0, 1, 0, 0, 0]


@pytest.fixture
def page():
    return SweepsPage()


def _spec(**kw):
    base = dict(vehicle=VehicleSource("rrc_rov2"), controller="PID", kind="monte_carlo", t_final=20.0,
                n_samples=60, seed=3, bounds={"M": 0.2, "D": 0.3}, scales={}, dof="z", metric="overshoot")
    return sm.SweepSpec(**{**base, **kw})


def test_job_yields_each_chunk_then_the_summary_equal_to_the_core():
    """The worker's parts are the chunks of rda.robustness.monte_carlo, each sample once; the summary counts them."""
    parts = list(sm.sweep_job(_spec(n_samples=600)))
    chunks, done = parts[:-1], parts[-1]
    assert [p["type"] for p in chunks] == ["chunk"] * 3 and done["type"] == "done"
    assert sorted((p["start"], p["stop"]) for p in chunks) == [(0, 250), (250, 500), (500, 600)]
    rov = rda.vehicles.load("rrc_rov2")
    mc = rda.robustness.monte_carlo(rov, rda.control.PID.default_for(rov), 20.0, 600, {"M": 0.2, "D": 0.3}, 3,
                                    setpoint=PAPER, nominal=False, n_points=101,
                                    specs={"max_overshoot": 10.0, "max_settling": 60.0})
    values = np.concatenate([p["values"] for p in sorted(chunks, key=lambda p: p["start"])])
    np.testing.assert_array_equal(values, mc.metrics["z"]["overshoot"])
    assert done["n"] == 600 and done["failed"] == int(np.sum(~mc.passed))
    assert "worker pool" in done["where"]


def test_page_run_plots_partial_results_and_the_failure_band(page, monkeypatch):
    """Run sweep: every chunk reaches the plots as it arrives; the histogram holds every finite value and
    the failure rate's band contains the rate."""
    page.samples.value = 300
    page.t_final.value = 20.0
    page.max_overshoot.value = 100.0          # the default PID overshoots z by tens of %: some samples fail
    seen = []
    original = page.plots.add
    monkeypatch.setattr(page.plots, "add", lambda part: (seen.append(page.plots.n), original(part)))
    asyncio.run(page.run())
    assert page.job.state == "done", page.job.message.object
    assert seen == [0, 250]                   # two chunks, the second added after the first was plotted
    assert page.plots.n == 300 and sum(page.plots.hist.data["count"]) + page.plots.non_finite == 300
    rate = page.plots.rate.data
    assert rate["n"] == [250, 300]
    assert all(lo <= r <= hi for lo, r, hi in zip(rate["low"], rate["rate"], rate["high"]))
    assert 'data-n="300"' in page.summary.object and "Ran on this server" in page.summary.object


def test_worst_case_and_grid(page):
    page.kind.value = "worst_case"
    page.bounds["g"].value = 0.0
    asyncio.run(page.run())
    assert page.job.state == "done" and page.plots.n == 4                 # 2 groups: 4 corners
    page.kind.value = "grid"
    page.grid["mass"].value = "0.8, 1.2"
    page.grid["damping"].value = "0.5, 1, 2"
    page.t_final.value = 20.0
    asyncio.run(page.run())
    assert page.job.state == "done" and page.plots.n == 6 and 'data-runs="2"' in page.summary.object


@pytest.mark.parametrize("field, value, match", [
    ("samples", 10**12, "more than the 20,000"),
    ("t_final", 1e9, "sample-seconds"),
    ("samples", 0, "Samples"),
    ("t_final", float("nan"), "Duration"),
])
def test_sizes_and_bad_fields_are_refused_up_front(page, field, value, match):
    getattr(page, field).value = value
    asyncio.run(page.run())
    assert page.job.job is None, "a refused sweep must not start a job"
    assert match in page.job.message.object and page.job.message.visible
    assert "Traceback" not in page.job.message.object


def test_hostile_grid_text_is_named_and_escaped(page):
    page.kind.value = "grid"
    page.grid["mass"].value = "<script>alert(1)</script>"
    asyncio.run(page.run())
    assert "Grid: mass factors" in page.job.message.object                 # the field is named
    html = page.job.message.pane.object                                     # and the text is shown as text
    assert "<script>" not in html and "&lt;script&gt;" in html


def test_cancel_stops_the_sweep_and_keeps_what_arrived(page):
    page.samples.value = 5000
    page.t_final.value = 100.0

    async def go():
        task = asyncio.ensure_future(page.run())
        while page.plots.n == 0:              # the first chunk arrived
            await asyncio.sleep(0.05)
            assert not task.done(), page.job.message.object
        page.job.cancel()
        await task
    asyncio.run(go())
    assert page.job.state == "cancelled"
    assert 0 < page.plots.n < 5000 and 'data-n="' in page.summary.object
    assert not jobs.pool().running


def test_a_closed_session_cancels_its_sweep():
    """The session's end cancels its job (jobs.Pool.cancel_session), as when the tab closes."""
    job = jobs.Job("sweep", session="tab-1")
    started = threading.Event()

    async def go():
        task = asyncio.ensure_future(job.run(sm.sweep_job, (_spec(n_samples=5000, t_final=100.0),),
                                             on_part=lambda part: started.set()))
        while not started.is_set():
            await asyncio.sleep(0.05)
        assert jobs.pool().cancel_session("tab-1") == 1
        with pytest.raises(rda.SimulationCancelled, match="session was closed"):
            await task
    asyncio.run(go())
    assert job.state == "cancelled" and not jobs.pool().session_jobs("tab-1")


def test_runs_on_the_configured_dask_scheduler(monkeypatch):
    """RDA_DASK_SCHEDULER: the job is the cluster's client; the same samples as the server's pool give."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster:
        monkeypatch.setenv(sm.SCHEDULER_ENV, cluster.scheduler_address)
        assert sm.scheduler_address() == cluster.scheduler_address
        assert "Dask cluster" in SweepsPage._where_html()
        parts = list(sm.sweep_job(_spec(scheduler=cluster.scheduler_address)))
    local = list(sm.sweep_job(_spec()))
    assert parts[-1]["where"].startswith("the Dask cluster") and parts[-1]["n"] == 60
    by_start = {p["start"]: p["values"] for p in parts[:-1]}
    values = np.concatenate([by_start[k] for k in sorted(by_start)])
    np.testing.assert_array_equal(values, np.concatenate([p["values"] for p in local[:-1]]))


def test_an_unreachable_scheduler_is_a_message(monkeypatch):
    monkeypatch.setattr(sm, "CONNECT_TIMEOUT", "1s")  # the message is the same after 10 s
    spec = _spec(scheduler="tcp://127.0.0.1:9")
    with pytest.raises(rda.RDAError, match="did not answer"):
        list(sm.sweep_job(spec))


def test_limits_follow_where_the_sweep_runs():
    assert sm.check_size(_spec(n_samples=20_000, t_final=100.0)) == 20_000
    with pytest.raises(rda.RDAError, match="RDA_DASK_SCHEDULER"):
        sm.check_size(_spec(n_samples=20_001, t_final=1.0))
    assert sm.check_size(_spec(n_samples=200_000, t_final=100.0, scheduler="tcp://x:8786")) == 200_000
    assert jobs.limit("sweep") == jobs.LIMITS["sweep"]
