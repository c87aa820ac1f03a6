"""Jobs run in worker processes, report progress and can be cancelled."""

import asyncio
import time

import pytest

import rda_core as rda
from rda_app import jobs


def _count(n, report, cancel):
    for i in range(n):
        if cancel.is_set():
            raise rda.SimulationCancelled(f"stopped at {i}")
        report(i / n)
        time.sleep(0.01)
        if i == n // 2:
            yield f"half {i}"
    yield "done"


def _fails(report, cancel):
    raise rda.VehicleFileError("rigid_body.mass", "must be > 0, got -1")
    yield  # pragma: no cover


def _ignores_cancel(report, cancel):
    time.sleep(60)
    yield "never"


def test_parts_and_progress():
    job = jobs.Job()
    parts, progress = [], []
    out = asyncio.run(job.run(_count, (50,), on_part=parts.append, on_progress=progress.append))
    assert out == parts == ["half 25", "done"]
    assert progress[-1] == 1.0 and any(0 < p < 1 for p in progress)


def test_errors_keep_their_message():
    with pytest.raises(jobs.JobFailed, match=r"rigid_body.mass: must be > 0, got -1"):
        asyncio.run(jobs.Job().run(_fails))


def test_cancel():
    job = jobs.Job()

    async def go():
        task = asyncio.ensure_future(job.run(_count, (10_000,)))
        await asyncio.sleep(0.5)
        job.cancel.set()
        return await task
    with pytest.raises(rda.SimulationCancelled, match="stopped at"):
        asyncio.run(go())


def test_unresponsive_worker_is_terminated(monkeypatch):
    monkeypatch.setattr(jobs, "CANCEL_GRACE", 0.3)
    job = jobs.Job()

    async def go():
        task = asyncio.ensure_future(job.run(_ignores_cancel))
        await asyncio.sleep(0.3)
        job.cancel.set()
        return await task
    t0 = time.monotonic()
    with pytest.raises(rda.SimulationCancelled, match="terminated"):
        asyncio.run(go())
    assert time.monotonic() - t0 < 5


def test_event_loop_stays_free():
    """While a job runs, the loop keeps serving other coroutines (other sessions)."""
    ticks = []

    async def ticker():
        for _ in range(20):
            ticks.append(time.monotonic())
            await asyncio.sleep(0.02)

    async def go():
        await asyncio.gather(jobs.Job().run(_count, (60,)), ticker())
    asyncio.run(go())
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert max(gaps) < 0.5


# ---------------------------------------------------------------------- the bounded pool
def _span(seconds, report, cancel):
    """Worker: its own start and end time (wall clock, comparable across processes)."""
    import os
    start = time.time()
    time.sleep(seconds)
    yield (start, time.time(), os.getpid())


@pytest.fixture
def small_pool(monkeypatch):
    """A fresh pool of 2 workers (and 3 queue places) for this test."""
    p = jobs.Pool(max_workers=2, max_queue=3)
    monkeypatch.setattr(jobs, "_POOL", p)
    monkeypatch.setattr(jobs, "_POOL_PID", __import__("os").getpid())
    return p


def test_pool_never_runs_more_than_its_maximum(small_pool):
    positions = {}

    async def go():
        runs = []
        for k in range(5):
            job = jobs.Job("test")
            positions[k] = []
            runs.append(job.run(_span, (0.4,), on_queue=positions[k].append))
        return await asyncio.gather(*runs)
    out = [parts[0] for parts in asyncio.run(go())]
    events = sorted([(s, 1) for s, _, _ in out] + [(e, -1) for _, e, _ in out])
    running = peak = 0
    for _, step in events:
        running += step
        peak = max(peak, running)
    assert peak <= 2 and small_pool.peak == 2
    assert len({pid for _, _, pid in out}) == 5  # a fresh process per job
    # the overflow waited in the queue and was told its place (1 = next), then 0 when it started
    assert max(max(p) for p in positions.values()) == 3
    assert all(p[-1] == 0 for p in positions.values())
    assert not small_pool.running and not small_pool.waiting


def test_full_queue_refuses_with_a_message(small_pool):
    async def go():
        first = [asyncio.ensure_future(jobs.Job("test").run(_span, (0.5,))) for _ in range(5)]
        await asyncio.sleep(0.1)
        try:
            with pytest.raises(jobs.JobRefused, match=r"server is busy: 2 jobs running and 3 waiting"):
                await jobs.Job("test").run(_span, (0.1,))
        finally:
            await asyncio.gather(*first)
    asyncio.run(go())


def test_duration_1e_300_is_refused_before_any_worker_starts(small_pool):
    from rda_app.runner import SimulationSpec, VehicleSource
    spec = SimulationSpec(VehicleSource("rrc_rov2"), t_final=1e-300, method="RK45", rtol=1e-3,
                          commands=(("constant", 0.0),) * 4)
    job = jobs.Job("simulation")
    t0 = time.monotonic()
    with pytest.raises(jobs.JobRefused, match=r"t_final must be >= 1e-06 s, got 1e-300 s"):
        asyncio.run(job.run(__import__("rda_app.runner", fromlist=["run_simulation"]).run_simulation, (spec,)))
    assert time.monotonic() - t0 < 0.5
    assert job.state == "failed" and job.pid is None and small_pool.peak == 0
    for t_final in (float("nan"), 1e300):
        with pytest.raises(jobs.JobRefused, match="t_final"):
            asyncio.run(jobs.Job("simulation").run(_span, (spec._replace(t_final=t_final),)))


def test_wall_clock_limit_per_kind_stops_the_job_with_a_message(monkeypatch):
    monkeypatch.setitem(jobs.LIMITS, "test-short", 0.5)
    job = jobs.Job("test-short")
    assert job.limit == 0.5 and jobs.limit("no-such-kind") == jobs.DEFAULT_LIMIT
    t0 = time.monotonic()
    with pytest.raises(jobs.JobTimeout, match=r"took longer than 0.5 s, the limit for a test-short job"):
        asyncio.run(job.run(_ignores_cancel))
    assert time.monotonic() - t0 < 5 and job.state == "failed"


def test_limits_from_the_environment(monkeypatch):
    monkeypatch.setenv("RDA_JOB_LIMITS", "simulation=30, tune=1800,bad")
    monkeypatch.setattr(jobs, "LIMITS", dict(jobs.LIMITS))
    jobs._limits_from_env()
    assert jobs.limit("simulation") == 30 and jobs.limit("tune") == 1800


def _pid_gone(pid, timeout=10.0):
    """Bounded poll: True once ``pid`` has exited (gone, or a zombie nobody reaped)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not jobs._alive(pid):
            return True
        time.sleep(0.05)
    return False


def test_job_is_cancelled_when_its_session_is_destroyed(small_pool):
    from types import SimpleNamespace
    pids = []

    async def go():
        job = jobs.Job("test", session="session-A")
        other = jobs.Job("test", session="session-B")
        a = asyncio.ensure_future(job.run(_count, (100_000,)))
        b = asyncio.ensure_future(other.run(_span, (1.0,)))
        while job.pid is None or job.fraction == 0:
            await asyncio.sleep(0.02)
        pids.append(job.pid)
        assert small_pool.session_jobs("session-A") == {job}
        jobs._session_destroyed(SimpleNamespace(id="session-A"))   # what Bokeh calls
        with pytest.raises(rda.SimulationCancelled, match="the browser session was closed"):
            await a
        assert job.state == "cancelled" and job.reason
        await b   # another session's job is not touched
        assert other.state == "done"
    asyncio.run(go())
    assert _pid_gone(pids[0])
    assert small_pool.session_jobs("session-A") == set() and not small_pool._sessions


def test_queued_job_of_a_closed_session_never_starts(small_pool):

    async def go():
        busy = [asyncio.ensure_future(jobs.Job("test").run(_span, (0.6,))) for _ in range(2)]
        await asyncio.sleep(0.1)
        job = jobs.Job("test", session="closed")
        queued = asyncio.ensure_future(job.run(_span, (0.1,)))
        await asyncio.sleep(0.1)
        assert job.state == "queued" and job.position == 1
        small_pool.cancel_session("closed")
        with pytest.raises(rda.SimulationCancelled, match="while waiting"):
            await queued
        assert job.pid is None
        await asyncio.gather(*busy)
    asyncio.run(go())


def test_the_session_hook_is_registered_with_panel(monkeypatch):
    """In a server, a job belongs to the current session and pn.state.on_session_destroyed is hooked once."""
    from types import SimpleNamespace

    import panel as pn
    registered = []
    doc = SimpleNamespace(session_context=SimpleNamespace(id="sess-1"))
    monkeypatch.setattr(pn.state, "on_session_destroyed", registered.append)
    monkeypatch.setattr(type(pn.state), "curdoc", property(lambda self: doc))
    monkeypatch.setattr(jobs, "_WATCHED", set())
    assert jobs.Job("test").session == "sess-1" and jobs.Job("test").session == "sess-1"
    assert registered == [jobs._session_destroyed]


KILL_SCRIPT = r"""
import asyncio, os, sys, time
from multiprocessing import forkserver
from rda_app import jobs

def forever(report, cancel):
    yield os.getpid()
    while True:          # ignores cancel: only the parent-death check can end it
        time.sleep(0.05)

async def main():
    jobs.set_max_workers(3)
    seen = []
    for k in range(3):   # the third in a session's warm worker
        job = jobs.Job("test", session="s", reuse=True) if k == 2 else jobs.Job("test")
        asyncio.ensure_future(job.run(forever, on_part=seen.append))
    deadline = time.monotonic() + 60
    while len(seen) < 3 and time.monotonic() < deadline:
        await asyncio.sleep(0.02)
    print(" ".join(map(str, seen)), forkserver._forkserver._forkserver_pid, flush=True)
    await asyncio.sleep(120)

if __name__ == "__main__":
    asyncio.run(main())
"""


def test_sigkill_of_the_server_leaves_no_worker_behind(tmp_path):
    """The pool in a subprocess (as in panel serve), three running workers (one of them a warm
    worker), kill -9: all of them go."""
    import os
    import signal
    import subprocess
    import sys
    script = tmp_path / "server.py"
    script.write_text(KILL_SCRIPT)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        line = proc.stdout.readline()
        pids = [int(p) for p in line.split()]
        assert len(pids) == 4, line  # three workers and the forkserver
        assert all(jobs._alive(p) for p in pids)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        t0 = time.monotonic()
        assert all(_pid_gone(p) for p in pids), [p for p in pids if jobs._alive(p)]
        assert time.monotonic() - t0 < 10
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(10)


# ---------------------------------------------------------------------- warm workers (Job(reuse=True))
def _pid_then_count(n, report, cancel):
    """Worker: its process id, then counts to ``n`` (watching cancel)."""
    import os
    yield os.getpid()
    yield from _count(n, report, cancel)


def _ended(warm, timeout=30.0):
    """Wait for the warm worker's process to end: its sentinel becomes ready (an event, bounded)."""
    from multiprocessing.connection import wait
    return bool(wait([warm.proc.sentinel], timeout)) and not warm.proc.is_alive()


def test_warm_worker_serves_its_sessions_jobs_survives_a_cancel_and_ends_with_the_session(small_pool):
    from types import SimpleNamespace

    async def go():
        first = await jobs.Job("test", session="S", reuse=True).run(_pid_then_count, (2,))
        second = await jobs.Job("test", session="S", reuse=True).run(_pid_then_count, (2,))
        other = await jobs.Job("test", session="T", reuse=True).run(_pid_then_count, (2,))
        fresh = await jobs.Job("test", session="S").run(_pid_then_count, (2,))
        # a newer job supersedes a running one: the older is cancelled, the worker stays and runs the newer
        old = jobs.Job("test", session="S", reuse=True)
        task = asyncio.ensure_future(old.run(_pid_then_count, (100_000,)))
        while old.fraction == 0:
            await asyncio.sleep(0.01)
        old.stop("superseded")
        newer = jobs.Job("test", session="S", reuse=True)
        third = await newer.run(_pid_then_count, (2,))
        with pytest.raises(rda.SimulationCancelled, match="stopped at"):
            await task
        return first, second, other, fresh, third, old
    first, second, other, fresh, third, old = asyncio.run(go())
    assert first[0] == second[0] == third[0]                  # one process for every job of the session
    assert first[1:] == ["half 1", "done"] and third[1:] == first[1:]
    assert other[0] != first[0] and fresh[0] != first[0]     # another session; a job without reuse
    assert old.state == "cancelled"
    warm = {w.session: w for w in small_pool.warm_workers()}
    assert set(warm) == {"S", "T"} and warm["S"].jobs == 4 and warm["S"].proc.pid == first[0]
    assert not small_pool.running and small_pool.peak <= 2   # every job took a slot of the pool
    jobs._session_destroyed(SimpleNamespace(id="S"))        # what Bokeh calls when the tab is closed
    assert _ended(warm["S"]) and small_pool.warm_workers("S") == []
    assert warm["T"].proc.is_alive()                         # another session's worker is not touched
    small_pool.cancel_session("T")
    assert _ended(warm["T"])


def test_warm_workers_beyond_the_maximum_end_least_recently_used_first(small_pool):
    small_pool.max_warm = 1

    async def go():
        await jobs.Job("test", session="A", reuse=True).run(_pid_then_count, (1,))
        a = small_pool.warm_workers("A")[0]
        await jobs.Job("test", session="B", reuse=True).run(_pid_then_count, (1,))
        return a
    a = asyncio.run(go())
    assert _ended(a) and [w.session for w in small_pool.warm_workers()] == ["B"]
    small_pool.cancel_session("B")


def test_a_warm_worker_that_will_not_stop_is_replaced(small_pool, monkeypatch):
    monkeypatch.setattr(jobs, "CANCEL_GRACE", 0.3)

    async def go():
        job = jobs.Job("test", session="S", reuse=True)
        task = asyncio.ensure_future(job.run(_ignores_cancel))
        while job.pid is None:
            await asyncio.sleep(0.01)
        stuck = small_pool.warm_workers("S")[0]
        job.cancel.set()
        with pytest.raises(rda.SimulationCancelled, match="terminated"):
            await task
        after = await jobs.Job("test", session="S", reuse=True).run(_pid_then_count, (1,))
        return stuck, after
    stuck, after = asyncio.run(go())
    assert _ended(stuck) and after[0] != stuck.proc.pid and after[1:] == ["half 0", "done"]
    small_pool.cancel_session("S")
