"""A classroom's load on one ``panel serve``: 30 sessions, each running the Simulate page's paper
example and moving a tuner gain.

Run it alone: ``.venv/bin/python -m pytest tests/ui/test_load.py -m load -q -s`` (it is marked
``load`` and left out of the default run by ``addopts``).  ``RDA_LOAD_SESSIONS`` and ``RDA_LOAD_WAVE``
change the number of sessions and how many act at the same moment.

The class's sessions are scripted websocket clients (:mod:`ws_session`): each loads the page over HTTP,
opens its session's websocket and sends what a page sends (clicks, a typed value), without drawing.
In a classroom each browser draws on its student's machine; 30 Chromium pages on the server's own two
cores measured Chromium instead (ten Simulate runs at once: 34.7 s of CPU in the pages, 1.4 s in the
server, 0.9 s in its workers; p95 of Run-to-plots 23 s for 30 pages, almost all of it the pages').  One
real page goes first and does every step in Chromium: nothing on it may log an error or a warning or
request anything outside localhost.  The sessions act in waves (a class does not click in the same
millisecond): a wave presses Paper example, then all of it presses Run at once; later the wave opens
the tuner, loads its paper preset and types its own gains at once.  A latency runs from the moment
the click (or the value) left the client to the arrival of the patch that gives the session its own
correct result.

Checked: every session gets its own correct result (Simulate: the paper example's ``z`` equal to
``rda.simulate``'s, bit for bit; tuner: its own gain's response equal to ``rda.simulate`` of that gain;
no cross-session leakage); the server sends no ERROR message and logs no traceback; p95 of
Run-to-plots <= 5 s; the overflow waits in the queue with its position shown (``RDA_MAX_WORKERS=2``);
once the sessions closed (the server's own count of sessions is 0) no worker process is left, and
the server's memory is released: Python's allocator keeps the pages the closed sessions used
(measured: 5 sessions took 65 MiB, 52 MiB stayed; a second class of 5 then needed 2 MiB more), so the
test runs one more wave after the class and requires that it leaves the server's resident memory no
more than one session's share of the class's growth above where the class left it (a kept session
would add its whole share per session).  The baseline (the real page's session, closed: imports,
compiled plants, Panel's caches) and the peak are reported.  Percentiles and memory are written to
test-artifacts/load-latency.txt.

The server runs with Bokeh's default session lifetimes, as users run it: a shorter
``--unused-session-lifetime`` discards sessions whose websocket is slow to arrive on a loaded
server, and Bokeh then builds each of them a second time.
"""

import asyncio
import itertools
import os
import re
import statistics
import time

import numpy as np
import pytest
from conftest import CHROMIUM_ARGS, TEST_CHROMIUM, Checked
from serving import ARTIFACTS, Server, free_port, job_workers, quick_start_argv, server_tracebacks
from waiting import settle
from ws_session import open_session, run

import rda_core as rda

pytestmark = pytest.mark.load

SESSIONS = int(os.environ.get("RDA_LOAD_SESSIONS", "30"))
WAVE = int(os.environ.get("RDA_LOAD_WAVE", "10"))
MAX_WORKERS = 2
P95_LIMIT_S = 5.0
PAPER = [0.5, 0, 1, 0, 0, 0]
PAPER_KP_Z = rda.control.PAPER_GAINS["Kp"][2]
#: how often [ms] the server logs its count of sessions (Bokeh's stats line, at log level debug)
STATS_MS = 1000
#: bound of every wait [ms] (30 pages on a shared 2-core machine)
TIMEOUT_MS = 300_000
TIMEOUT_S = TIMEOUT_MS / 1000
#: Chromium switches: timers of a page not in front run at their own rate
UNTHROTTLED = ["--disable-background-timer-throttling", "--disable-renderer-backgrounding",
               "--disable-backgrounding-occluded-windows"]

#: note, on the page's clock, now (t0) and when the ColumnDataSource ``source`` next changes (t1); also
#: the largest queue position (``data-position``) the page's status lines show meanwhile
HOOK_JS = """(source) => {
  const doc = Bokeh.documents[0];
  const first = doc.get_model_by_name(source);
  const before = first ? first.data : null;
  const t = window.__rda = {t0: performance.now(), t1: null, position: 0};
  // new data: the named source's data changed (its signal), or a new source of that name replaced it
  // (a timer: animation frames pause in pages that are not in front)
  const seen = () => { if (t.t1 === null) t.t1 = performance.now(); };
  if (first) first.properties.data.change.connect(seen);
  const timer = setInterval(() => {
    const s = doc.get_model_by_name(source);
    if (s && s.data !== before) seen();
    if (t.t1 !== null) clearInterval(timer);
  }, 50);
  for (const m of doc._all_models.values()) {
    if (typeof m.text !== "string" || !m.properties.text) continue;
    m.properties.text.change.connect(() => {
      const found = /data-position=(?:"|&quot;)(\\d+)/.exec(m.text);
      if (found && t.t1 === null) t.position = Math.max(t.position, +found[1]);
    });
  }
}"""


@pytest.fixture(scope="module")
def server():
    port = free_port()
    argv = quick_start_argv() + ["--port", str(port), "--log-level", "debug",
                                 "--stats-log-frequency", str(STATS_MS)]
    srv = Server(argv, port, env={"RDA_MAX_WORKERS": str(MAX_WORKERS),
                                  "BOKEH_ALLOW_WS_ORIGIN": f"localhost:{port},127.0.0.1:{port}"},
                 log_name="panel-load.log")
    try:
        srv.wait_http("rda-static/css/rda.css", timeout=90)
        yield srv
    finally:
        srv.stop()
    problems = server_tracebacks(srv.log_path.read_text(encoding="utf-8", errors="replace"))
    assert not problems, problems[0][:3000]


@pytest.fixture(scope="module")
def unthrottled(playwright):
    """A Chromium of this test's own: the shared one's background pages check timers once a second."""
    browser = playwright.chromium.launch(executable_path=TEST_CHROMIUM, args=CHROMIUM_ARGS + UNTHROTTLED)
    yield browser
    browser.close()


def _open_wave(browser, url, n):
    """``n`` new contexts, a page each, all loading at once; returns them once every page has its document."""
    opened = []
    for _ in range(n):
        context = browser.new_context(viewport={"width": 1300, "height": 900})
        context.set_default_timeout(TIMEOUT_MS)      # a bound against a hang only; every wait is for an event
        checked = Checked(context.new_page())
        checked.page.goto(url, wait_until="commit")
        opened.append((context, checked))
    for _, c in opened:
        c.page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0", timeout=TIMEOUT_MS)
    return opened


def _result(page, timeout=TIMEOUT_MS):
    page.wait_for_function("() => window.__rda && window.__rda.t1 !== null", timeout=timeout)
    t = page.evaluate("() => window.__rda")
    return (t["t1"] - t["t0"]) / 1e3, int(t["position"])


def _own_gains(n):
    """``n`` heave gains Kp_z, one per session, none equal to the paper preset's (typing it changes nothing)."""
    return list(itertools.islice((g for g in (5.0 + 0.5 * i for i in itertools.count()) if g != PAPER_KP_Z), n))


def _waves(items):
    return [items[i:i + WAVE] for i in range(0, len(items), WAVE)]


def _pct(values, q):
    return float(np.percentile(values, q))


def _rss_mib(pid, field="VmRSS"):
    """A process's resident memory [MiB] (``VmHWM``: its peak since it started)."""
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    raise LookupError(f"no {field} for process {pid}")


def _wait_until(predicate, what, timeout_s=TIMEOUT_MS / 1000):
    """Poll ``predicate`` until true (a bound against a hang: the wait is for the event)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"{what}: not within {timeout_s:.0f} s"
        time.sleep(0.2)


def _wait_sessions_gone(server, since):
    """Wait for the server's own count of sessions, logged after log offset ``since``, to be 0."""
    line = re.compile(rf"\[pid {server.proc.pid}\]\s+/app has (\d+) sessions")   # this server's, none other's

    def none():
        counts = line.findall(server.log()[since:])
        return bool(counts) and counts[-1] == "0"
    _wait_until(none, "the server still counts sessions")
    _wait_until(lambda: not job_workers(server.proc.pid), "job workers still running")


def _simulate(sessions, run_s, positions):
    """The Simulate page's paper example, Run pressed by a wave of sessions at once."""
    for wave in _waves(sessions):
        for _, c in wave:
            c.page.get_by_role("button", name="Paper example", exact=True).click(no_wait_after=True)
            settle(c.page, timeout=TIMEOUT_MS)
        for _, c in wave:
            c.page.evaluate(HOOK_JS, "rda-results")
            c.page.get_by_role("button", name="Run", exact=True).click(no_wait_after=True)
        for _, c in wave:
            seconds, position = _result(c.page)
            run_s.append(seconds)
            positions.append(position)
            c.page.locator(".rda-run-summary[data-runs='1']").wait_for(timeout=TIMEOUT_MS)


def _tune(sessions, gains, gain_s):
    """The Controller tuner's paper preset, then each session types its own Kp (heave), a wave at once."""
    for _, c in sessions:
        c.page.get_by_role("button", name="Controller tuner", exact=True).click(no_wait_after=True)
    for wave in _waves(list(zip(sessions, gains))):
        for (_, c), _g in wave:
            c.page.locator(".rda-tuner-summary").wait_for(timeout=TIMEOUT_MS)
            c.page.get_by_role("button", name="Paper preset", exact=True).click(no_wait_after=True)
        for (_, c), _g in wave:
            c.page.get_by_text("Heave overshoots by about 68 %").wait_for(timeout=TIMEOUT_MS)
        for (_, c), g in wave:
            entry = c.page.locator(".rda-gain-Kp-z input").first
            entry.fill(f"{g:g}")
            c.page.evaluate(HOOK_JS, "rda-tuner-response")
            entry.press("Enter")
        for (_, c), _g in wave:
            gain_s.append(_result(c.page)[0])


def _close(server, sessions):
    """Close every session's context; wait until the server has discarded them and their workers are gone."""
    since = len(server.log())
    for context, _ in sessions:
        context.close()
    _wait_sessions_gone(server, since)


# ---------------------------------------------------------------------------- the class: scripted sessions
def _gain_z(g):
    """``z`` of the paper's PID with heave gain Kp_z = ``g`` (the paper's own: ``PAPER_KP_Z``), as ``rda.simulate``
    computes it."""
    rov = rda.vehicles.load("rrc_rov2")
    pid = rda.control.PID(Kp=[11, 11, g, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
    return rda.simulate(rov, 100.0, controller=pid, setpoint=PAPER)["z"].tolist()


def _shows(session, source, z):
    """Whether ``session``'s source ``source`` holds exactly ``z``."""
    if session.source(source) is None:
        return False
    try:
        return session.column(source, "z") == z
    except KeyError:
        return False


def _position(session, seen):
    """Note the largest queue position (``data-position``) ``session``'s texts show now, in ``seen[0]``."""
    for text in session.texts():
        for found in POSITION.findall(text):
            seen[0] = max(seen[0], int(found))


def _visible(session, css_class):
    """Whether a model of ``session`` with ``css_class`` is visible."""
    return any(css_class in (m["attributes"].get("css_classes") or []) and m["attributes"].get("visible") is True
               for m in session.models.values())


POSITION = re.compile(r'data-position=(?:"|&quot;)(\d+)')


async def _open_class(url, n):
    """``n`` scripted sessions, opened a wave at a time (each wave's pages load together)."""
    sessions = []
    for wave in _waves(range(n)):
        sessions += await asyncio.gather(*(open_session(url) for _ in wave))
    return sessions


async def _class_simulates(sessions, z, run_s, positions):
    """Paper example pressed by a wave of sessions, then Run by all of them at once; each waits for its own
    result."""
    async def preset(s):
        await s.click(s.one(type="Button", label="Paper example"))
        await s.until(lambda: _visible(s, "rda-paper-note"), "the paper example's note", TIMEOUT_S)

    async def one(s):
        seen = [0]
        t0 = await s.click(s.one(type="Button", label="Run"))
        t1 = await s.until(lambda: _position(s, seen) or _shows(s, "rda-results", z), "Run: the paper example's z",
                           TIMEOUT_S)
        await s.until(lambda: any("rda-run-summary" in t for t in s.texts()), "Run: the run's summary", TIMEOUT_S)
        return t1 - t0, seen[0]
    for wave in _waves(sessions):
        await asyncio.gather(*(preset(s) for s in wave))
        for seconds, position in await asyncio.gather(*(one(s) for s in wave)):
            run_s.append(seconds)
            positions.append(position)


async def _class_tunes(sessions, gains, expected, z, gain_s):
    """The Controller tuner's paper preset, then each session types its own Kp (heave), a wave at once."""
    def kp_z(s):
        entry = sorted(set(s.inside("rda-tuner-gains", "Spinner")) & set(s.inside("rda-gain-Kp-z", "Spinner")))
        return entry[0] if len(entry) == 1 else None

    async def preset(s):
        nav = next(i for i in s.find(type="RadioButtonGroup")
                   if "Controller tuner" in s.models[i]["attributes"]["labels"])
        await s.set(nav, "active", s.models[nav]["attributes"]["labels"].index("Controller tuner"))
        await s.until(lambda: s.find(type="Button", label="Paper preset"), "the tuner's paper preset button", TIMEOUT_S)
        await s.click(s.one(type="Button", label="Paper preset"))
        # the preset shown: its heave gain in the box, its response (the paper example's z) in the plot
        await s.until(lambda: kp_z(s) and s.models[kp_z(s)]["attributes"].get("value") == PAPER_KP_Z
                      and _shows(s, "rda-tuner-response", z), "the paper preset's response", TIMEOUT_S)

    async def typed(s, g):
        t0 = await s.set(kp_z(s), "value", g)
        t1 = await s.until(lambda: _shows(s, "rda-tuner-response", expected[g]), f"Kp_z = {g:g}: its own response",
                           TIMEOUT_S)
        return t1 - t0
    for wave in _waves(list(zip(sessions, gains))):
        await asyncio.gather(*(preset(s) for s, _ in wave))
        gain_s += await asyncio.gather(*(typed(s, g) for s, g in wave))


async def _close_class(server, sessions):
    since = len(server.log())
    for s in sessions:
        s.close()
    await asyncio.to_thread(_wait_sessions_gone, server, since)


async def _a_class(server, url, gains, expected, z):
    """Open ``len(gains)`` scripted sessions together, simulate, tune, close; returns the figures."""
    pid = server.proc.pid
    run_s, gain_s, positions, samples, errors = [], [], [], [], []
    t_start = time.monotonic()
    sessions = await _open_class(url, len(gains))
    try:
        t_open = time.monotonic() - t_start
        samples.append(_rss_mib(pid))
        await _class_simulates(sessions, z, run_s, positions)
        samples.append(_rss_mib(pid))
        await _class_tunes(sessions, gains, expected, z, gain_s)
        samples.append(_rss_mib(pid))
        errors = [e for s in sessions for e in s.errors]
    finally:
        await _close_class(server, sessions)
    return {"run_s": run_s, "gain_s": gain_s, "positions": positions, "samples": samples, "errors": errors,
            "t_open": t_open, "elapsed": time.monotonic() - t_start}


def test_a_classroom_on_one_server(server, unthrottled):
    url = server.url + "app?page=simulate"
    pid = server.proc.pid
    gains = _own_gains(SESSIONS + 1 + min(WAVE, SESSIONS))     # every session its own heave gain
    warm_gain, again_gains, gains = gains[SESSIONS], gains[SESSIONS + 1:], gains[:SESSIONS]
    expected = {g: _gain_z(g) for g in gains + again_gains}
    z = _gain_z(PAPER_KP_Z)                                     # the paper example's (Simulate) and preset's (tuner)
    # one real page first, the same steps, closed: what stays after it (imports, compiled plants, caches) is the
    # baseline; the page also checks that nothing on it logs a problem or leaves localhost
    warm = _open_wave(unthrottled, url, 1)
    _simulate(warm, [], [])
    _tune(warm, [warm_gain], [])
    problems = list(warm[0][1].errors)
    _close(server, warm)
    baseline = _rss_mib(pid)

    cls = run(_a_class(server, url, gains, expected, z))
    left = job_workers(pid)
    peak = max(cls["samples"] + [_rss_mib(pid, "VmHWM")])
    after = _rss_mib(pid)
    again = run(_a_class(server, url, again_gains, expected, z))  # the memory the class left must be reused
    after_again = _rss_mib(pid)
    share = (peak - baseline) / SESSIONS
    load = os.getloadavg()
    run_s, gain_s, positions = cls["run_s"], cls["gain_s"], cls["positions"]
    lines = [f"{SESSIONS} scripted sessions (waves of {WAVE}) on one panel serve, RDA_MAX_WORKERS={MAX_WORKERS}, "
             f"{os.cpu_count()} CPUs; load average at the end {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} (uptime)",
             f"opening the {SESSIONS} sessions: {cls['t_open']:.1f} s; the class {cls['elapsed']:.0f} s"]
    for name, values in (("Simulate: Run -> plot data", run_s), ("Tuner: gain typed -> plot data", gain_s)):
        lines.append(f"{name}: p50 {_pct(values, 50):.2f} s, p95 {_pct(values, 95):.2f} s, max {max(values):.2f} s "
                     f"(mean {statistics.mean(values):.2f} s, n = {len(values)})")
    lines.append(f"server memory (RSS): baseline {baseline:.0f} MiB (one page served and closed), peak {peak:.0f} "
                 f"MiB, after the {SESSIONS} sessions closed {after:.0f} MiB, after {len(again_gains)} more sessions "
                 f"served and closed {after_again:.0f} MiB (allowed {after + share:.0f} MiB: one session's share "
                 f"{share:.1f} MiB)")
    lines.append(f"server ERROR messages: {len(cls['errors']) + len(again['errors'])}; problems on the real page: "
                 f"{len(problems)}; job workers left: {len(left)}")
    lines.append(f"largest queue position shown: {max(positions)}; sessions that saw the queue: "
                 f"{sum(p > 0 for p in positions)}")
    ARTIFACTS.mkdir(exist_ok=True)
    (ARTIFACTS / "load-latency.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n" + "\n".join(lines))
    assert not problems, "\n".join(problems[:20])
    assert not cls["errors"] and not again["errors"], (cls["errors"] + again["errors"])[:5]
    assert len(run_s) == SESSIONS and len(gain_s) == SESSIONS
    assert max(positions) >= 1, "with a wave larger than the pool, some Run must have waited in the queue"
    assert not left, f"worker processes left after the sessions closed: {left}"
    assert after_again <= after + share, lines[4]
    assert _pct(run_s, 95) <= P95_LIMIT_S, lines[2]
