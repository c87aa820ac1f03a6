"""Many sessions against one ``panel serve``: memory comes back, jobs end with their sessions,
the pool stays bounded and other sessions stay responsive while long jobs run.

The server is the classroom image's command (Dockerfile ENTRYPOINT) on a free port, with
short session lifetimes so that closed sessions are discarded within seconds.  Sessions are
opened by the page's HTTP request (the server builds the whole page and its document for each,
as for a browser tab) and, for the jobs, with Playwright.
"""

import asyncio
import gc
import os
import statistics
import time
import urllib.request
import weakref

import dockerfile
import pytest
from serving import ARTIFACTS, REPO, Server, free_port, job_workers
from ws_session import open_session, run

#: the pages whose module exists (others may be in progress)
PAGES = [p.slug for p in __import__("rda_app.pages", fromlist=["PAGES"]).PAGES
         if (REPO / (p.target.split(":")[0].replace(".", "/") + ".py")).exists()]
#: rounds of every page (the issue asks for 30: RDA_TEST_ROUNDS=30; CI runs 4 to keep its time).  With 11
#: pages, 4 rounds are 44 sessions: a general leak of more than 0.45 MB per session exceeds the slack below.
#: One kept page is below it (measured: every Tuner page kept, +7.1 MB against +3.5 MB without the leak);
#: test_closed_sessions_free_their_pages_and_shell catches that by weak references.
ROUNDS = int(os.environ.get("RDA_TEST_ROUNDS", "4"))
#: closed sessions are discarded this long [ms] after their websocket closed (checked every 500 ms)
LIFETIME_MS = 1500
#: the bound of issue 13 ("within 20 MB of its baseline").  RSS is a coarse measure: over 15 runs of this
#: test (2026-12-23/24) the growth after 44 sessions ranged from +0.5 to +16.4 MB, while in a run under
#: tracemalloc the server's Python heap grew by 0.4 MB over the same sessions: the rest is memory the
#: allocator keeps for reuse (glibc's malloc_trim returned none of it).  A 15 MB bound failed a CI run so.
MEMORY_SLACK_MB = 20.0
#: the server's job pool (RDA_MAX_WORKERS; the image's default is the CPU count): one, so that the long jobs
#: below hold one core, not every core of the machine the other tests share
SERVER_MAX_WORKERS = 1


def _entrypoint():
    entry = next(c for c in dockerfile.parse_file(str(REPO / "Dockerfile")) if c.cmd.upper() == "ENTRYPOINT")
    return list(entry.value)


def _rss_mb(pid):
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def _poll(predicate, timeout, step=0.1):
    """Bounded poll: the first truthy value of ``predicate()`` within ``timeout`` s, else the last one."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(step)


@pytest.fixture(scope="module")
def server():
    port = free_port()
    argv = _entrypoint()
    argv[argv.index("--port") + 1] = str(port)
    # the image's options, with sessions discarded quickly (argparse takes the last value)
    argv += ["--unused-session-lifetime", str(LIFETIME_MS), "--check-unused-sessions", "500"]
    srv = Server(argv, port, env={"BOKEH_ALLOW_WS_ORIGIN": f"localhost:{port},127.0.0.1:{port}",
                                  "RDA_MAX_WORKERS": str(SERVER_MAX_WORKERS)},
                 log_name="panel-sessions.log")
    try:
        srv.wait_http("liveness", timeout=90)
        yield srv
    finally:
        srv.stop()


def _open_and_close(server, slug):
    """One session of page ``slug``: the server builds the page and sends it (the HTTP request of a
    browser tab); no websocket follows, as for a tab closed at once, so the server discards it
    after the unused-session lifetime.  Returns the page's size [bytes]."""
    with urllib.request.urlopen(f"{server.url}app?page={slug}", timeout=60) as resp:
        body = resp.read()
    assert resp.status == 200
    return len(body)


def _idle_rss(server, timeout=30.0):
    """The server's RSS once no session is left: bounded poll until it stops falling."""
    time.sleep(LIFETIME_MS / 1000 + 1.0)
    last, samples = None, []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        samples.append(_rss_mb(server.proc.pid))
        if len(samples) >= 4 and max(samples[-4:]) - min(samples[-4:]) < 1.0:
            break
        time.sleep(0.5)
        last = samples[-1]
    return samples[-1] if samples else last


def _report(name, lines):
    ARTIFACTS.mkdir(exist_ok=True)
    (ARTIFACTS / name).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n" + "\n".join(lines))


def test_memory_returns_after_30_sessions_of_every_page(server):
    """Every page opened and closed ROUNDS times: the server's RSS comes back within MEMORY_SLACK_MB.

    Without the release of the tuner's gain sliders (``tuner_gains._release``) every Tuner session
    stayed alive (objects +2,300 and RSS +0.56 MB per session of the rounds); see
    test_replaced_gain_sliders_are_freed for the cause."""
    # warm-up: every page once (imports, compiled kernels, caches), then the baseline
    for _ in range(2):
        for slug in PAGES:
            assert _open_and_close(server, slug) >= 1
    baseline = _idle_rss(server)
    t0 = time.monotonic()
    peak = baseline
    for _ in range(ROUNDS):
        for slug in PAGES:
            _open_and_close(server, slug)
        peak = max(peak, _rss_mb(server.proc.pid))
    elapsed = time.monotonic() - t0
    after = _poll(lambda: (r := _idle_rss(server, timeout=10)) <= baseline + MEMORY_SLACK_MB and r, 60) \
        or _rss_mb(server.proc.pid)
    _report("sessions-memory.txt", [
        f"pages: {', '.join(PAGES)}; {ROUNDS} rounds = {ROUNDS * len(PAGES)} sessions in {elapsed:.0f} s",
        f"server RSS baseline {baseline:.1f} MB, peak {peak:.1f} MB, after the sessions closed {after:.1f} MB "
        f"({after - baseline:+.1f} MB)"])
    assert after <= baseline + MEMORY_SLACK_MB, (baseline, peak, after)


def test_closed_sessions_free_their_pages_and_shell(monkeypatch):
    """A session of every page, served in this process (``pn.serve`` of the app script, as ``panel serve``
    does), closed: once the server has discarded them, not one page object nor app shell is left alive.

    Each object is followed by a weak reference, so one leaked page is a failure: the Tuner page that every
    closed session kept (test_replaced_gain_sliders_are_freed) was 0.9 MB of RSS, within the noise of the
    memory test above."""
    import panel as pn

    from rda_app.pages import PAGES as SPECS
    from rda_app.pages import PageSpec
    from rda_app.shell import AppShell
    made = []
    create, init = PageSpec.create, AppShell.__init__

    def created(spec):
        page = create(spec)
        made.append((spec.slug, weakref.ref(page)))
        return page

    def shell_init(self, **params):
        init(self, **params)
        made.append(("shell", weakref.ref(self)))
    monkeypatch.setattr(PageSpec, "create", created)
    monkeypatch.setattr(AppShell, "__init__", shell_init)
    port = free_port()
    thread = pn.serve({"app": str(REPO / "rda_app" / "app.py")}, port=port, show=False, threaded=True,
                      verbose=False, websocket_origin=[f"localhost:{port}"],
                      static_dirs={"rda-static": str(REPO / "static")},
                      unused_session_lifetime_milliseconds=LIFETIME_MS, check_unused_sessions_milliseconds=500)
    try:
        url = f"http://localhost:{port}/app"
        assert _poll(lambda: _answers(url + "?page=about"), 60)
        for spec in SPECS:
            with urllib.request.urlopen(f"{url}?page={spec.slug}", timeout=60) as resp:
                assert resp.status == 200
        assert {slug for slug, _ in made} == {spec.slug for spec in SPECS} | {"shell"}

        def alive():
            gc.collect()
            return sorted(slug for slug, ref in made if ref() is not None)
        left = [] if _poll(lambda: not alive(), 30) else alive()
    finally:
        thread.stop()
    assert left == [], f"alive after their sessions were discarded: {left}"


def _answers(url):
    try:
        with urllib.request.urlopen(url, timeout=30) as resp:
            return resp.status == 200
    except OSError:
        return False


def test_replaced_gain_sliders_are_freed():
    """The tuner's gain sliders are freed once replaced (and, in a server, when their session closes).

    Panel 1.9's EditableFloatSlider registers a JS callback in the class-level
    ``panel.links.Callback.registry`` whose value holds the slider that holds its weak key: without
    ``tuner_gains._release`` each slider, its watchers and through them the whole Tuner page of a
    closed session stayed in memory."""
    from rda_app.components import tuner_model
    from rda_app.components.tuner_gains import GainEditor
    editor = GainEditor()
    editor.set_controller(tuner_model.paper_pid())
    old = [weakref.ref(w) for row in editor.sliders.values() for w in row]
    assert old
    editor.set_controller(tuner_model.paper_pid())
    gc.collect()
    assert [r for r in old if r() is not None] == []
    kept = [weakref.ref(w) for row in editor.sliders.values() for w in row]
    editor.clear()
    gc.collect()
    assert [r for r in kept if r() is not None] == []


def _liveness_ms(server, n=20):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        with urllib.request.urlopen(server.url + "liveness", timeout=10) as resp:
            resp.read()
        out.append((time.perf_counter() - t0) * 1e3)
        time.sleep(0.05)
    return out


def _session_ms(server, n=3, slug="about"):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        _open_and_close(server, slug)
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def test_long_jobs_bounded_responsive_and_cancelled_with_their_sessions(server):
    """Three long simulations from three sessions: at most RDA_MAX_WORKERS workers (the others queue),
    other sessions stay responsive, and closing the sessions ends every worker.

    The sessions are scripted websocket clients (``ws_session.py``): each loads the Simulate page, sends
    what a page sends when its user types a duration, picks RK4 and presses Run, and closes its websocket
    as a closed tab does.  What is tested is the server's side; a browser would only draw the pages."""
    from rda_app import jobs

    async def scenario():
        idle = await asyncio.to_thread(lambda: (_liveness_ms(server), _session_ms(server)))
        sessions = []
        try:
            for _ in range(3):
                s = await open_session(server.url + "app?page=simulate")
                await s.set(s.one(type="Spinner", title="Duration [s]"), "value", 100000.0)
                await s.set(s.one(type="CustomSelect", title="Solver"), "value", "RK4")
                await s.click(s.one(type="Button", label="Run"))
                sessions.append(s)
                if len(sessions) == 1:   # the first one runs (100000 s of RK4: it runs until its session ends)
                    await s.until(lambda s=s: any("Running" in t for t in s.texts()), "the first run's status", 60)
            expected = min(3, SERVER_MAX_WORKERS)
            running = await asyncio.to_thread(
                _poll, lambda: len(job_workers(server.proc.pid)) >= expected and job_workers(server.proc.pid), 60)
            assert running and len(running) == expected, running
            busy = await asyncio.to_thread(lambda: (_liveness_ms(server), _session_ms(server)))
            assert len(job_workers(server.proc.pid)) <= SERVER_MAX_WORKERS
        finally:
            for s in sessions:
                s.close()
        return idle, busy, running

    (idle_live, idle_session), (busy_live, busy_session), running = run(scenario())
    # the tabs are closed: the server drops the sessions, which cancels their jobs (queued ones never start)
    gone = _poll(lambda: not job_workers(server.proc.pid), LIFETIME_MS / 1000 + jobs.CANCEL_GRACE + 30)
    med = statistics.median
    _report("sessions-latency.txt", [
        f"RDA_MAX_WORKERS = {SERVER_MAX_WORKERS} on {os.cpu_count()} CPUs; 3 long RK4 simulations requested, "
        f"{len(running)} running, {3 - len(running)} queued",
        f"GET /liveness: idle median {med(idle_live):.1f} ms (max {max(idle_live):.1f}), "
        f"with the jobs median {med(busy_live):.1f} ms (max {max(busy_live):.1f})",
        f"new session (About page built and sent): idle median {med(idle_session):.0f} ms, "
        f"with the jobs median {med(busy_session):.0f} ms"])
    assert gone, f"workers still running after their sessions closed: {job_workers(server.proc.pid)}"
    assert med(busy_live) < 250 and med(busy_session) < 3 * med(idle_session) + 1000


def _simulate_patches(server, act, done, what, timeout):
    """The PATCH-DOC messages (lists of events) a scripted Simulate session receives from ``act(session)`` (a
    coroutine) until ``done(session)``, and the ids of its "rda-results" sources."""
    async def scenario():
        s = await open_session(server.url + "app?page=simulate")
        try:
            await s.until(lambda: s.source("rda-results") is not None, "the empty figures", 60)
            start = len(s.patches)
            await act(s)
            await s.until(lambda: done(s), what, timeout)
            return s.patches[start:], s.find(type="ColumnDataSource", name="rda-results")
        finally:
            s.close()
    return run(scenario())


def test_a_vehicle_switch_reaches_the_page_in_one_message(server):
    """What a vehicle switch changes on the Simulate page (the vehicle's description, the default scenario's
    commands, the figures' data and layout) reaches the browser as one PATCH-DOC message.

    Each message makes BokehJS lay out and paint the page again: sent one by one (12 messages before the
    vehicle picker batched its switch, ``rda_app.document.batched``), a switch to BlueROV2 Heavy took the
    browser's main thread 5.8 s instead of 3.0 s on this project's 2-core machine (Chromium's profiler,
    2026-12-24)."""
    from rda_app.components.vehicle_picker import library_label
    label = library_label("bluerov2_heavy")

    patches, sources = _simulate_patches(
        server, lambda s: s.set(s.one(type="CustomSelect", title="Vehicle"), "value", label),
        lambda s: any("BlueROV2" in t for t in s.texts()), "the new vehicle's description", 60)
    described = [p for p in patches if any(e.get("attr") == "text" and "BlueROV2" in str(e.get("new")) for e in p)]
    assert len(described) == 1, patches
    changed = {(e["kind"], e.get("attr")) for e in described[0]}
    data_changed = any(e["kind"] == "ColumnDataChanged" and e["model"]["id"] in sources for e in described[0])
    assert data_changed and ("ModelChanged", "children") in changed and ("ModelChanged", "value") in changed, \
        sorted(changed)


def test_a_runs_result_reaches_the_page_in_one_message(server):
    """A Run's result on the Simulate page (the figures' data and the run summary) reaches the browser as one
    PATCH-DOC message, like a vehicle switch (above): each message is a layout and paint of the whole page in
    the browser.  Without ``batched`` in ``SimulatePage._show_result`` the summary came in a message of its own."""
    patches, sources = _simulate_patches(server, lambda s: s.click(s.one(type="Button", label="Run")),
                                         lambda s: any("Run 1:" in t for t in s.texts()), "the run summary", 120)
    summary = [p for p in patches if any(e.get("attr") == "text" and "Run 1:" in str(e.get("new")) for e in p)]
    assert len(summary) == 1, patches
    data_changed = any(e["model"]["id"] in sources and (e["kind"] == "ColumnDataChanged" or e.get("attr") == "data")
                       for e in summary[0] if "model" in e)
    assert data_changed, sorted({(e["kind"], e.get("attr")) for e in summary[0]})


def test_a_jobs_start_and_end_reach_the_page_in_one_message_each(server):
    """The job UI (``JobPanel``, here the Analysis page's): its button, Cancel and progress bar change state in one
    message when the job starts and in one when it ends (the status line with them), not one message each."""
    async def scenario():
        s = await open_session(server.url + "app?page=analysis")
        try:
            button = s.one(type="Button", label="Analyse")
            cancel = s.inside("rda-analysis-cancel", "Button")
            progress = s.inside("rda-analysis-progress", "Progress")
            start = len(s.patches)
            await s.click(button)
            await s.until(lambda: any('done' in t and "rda-analysis-status" in t for t in s.texts()), "the end", 120)
            return s.patches[start:], button, cancel, progress
        finally:
            s.close()

    patches, button, cancel, progress = run(scenario())

    states = {(button, "disabled"), *((c, "disabled") for c in cancel), *((p, "visible") for p in progress)}

    def state_changes(patch):
        return {(e["model"]["id"], e["attr"]) for e in patch if e["kind"] == "ModelChanged"} & states
    changed = [state_changes(p) for p in patches if state_changes(p)]
    assert len(states) == 3 and changed == [states, states], changed
