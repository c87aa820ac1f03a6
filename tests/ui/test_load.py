"""A classroom's load on one ``panel serve``: 30 browser sessions, each running the Simulate page's
paper example and moving a tuner gain.

Run it alone: ``.venv/bin/python -m pytest tests/ui/test_load.py -m load -q -s`` (it is marked
``load`` and left out of the default run by ``addopts``: 30 Chromium sessions take minutes on a shared
2-core machine).  ``RDA_LOAD_SESSIONS`` and ``RDA_LOAD_WAVE`` change the number of sessions and how
many press Run at the same moment.

Why Playwright and not scripted websocket clients: Bokeh's Python client (``pull_session``) cannot
apply this app's patches (a patch refers to a model the client document never received, a
``can't resolve reference`` error), and a hand-written client of Bokeh's protocol would test that
client rather than the app.  The sessions are real pages in one Chromium, one context each, all
open together; they act in waves (a class does not click in the same millisecond), and every
latency is measured by the page's own clock (``performance.now()`` from the click to the plot's
new data), so the order in which this test visits the pages does not inflate it.  The pages' timers
are not throttled (a page that is not in front would otherwise check for new data once a second).

Checked: every session gets its own correct result (its gain's response equals ``rda.simulate`` of
that gain, bit for bit: no cross-session leakage); no page requests anything outside localhost, nor
logs an error or a warning; p95 of Run-to-plots <= 5 s; the overflow waits in the queue with its
position shown (``RDA_MAX_WORKERS=2``); once the sessions closed (the server's own count of sessions
is 0) no worker process is left, and the server's memory is released: Python's allocator keeps
the pages the closed sessions used (measured: 5 sessions took 65 MiB, 52 MiB stayed; a second class
of 5 then needed 2 MiB more), so the test runs one more wave after the class and requires that it
leaves the server's resident memory no more than one session's share of the class's growth above
where the class left it (a kept session would add its whole share per session).  The baseline (one
session that did the same steps and closed: imports, compiled plants, Panel's caches) and the peak
are reported.  Percentiles and memory are written to test-artifacts/load-latency.txt.

The server runs with Bokeh's default session lifetimes, as users run it: a shorter
``--unused-session-lifetime`` discards sessions whose websocket is slow to arrive on a loaded
server, and Bokeh then builds each of them a second time.
"""

import itertools
import os
import re
import statistics
import time

import numpy as np
import pytest
from conftest import CHROMIUM, CHROMIUM_ARGS, Checked
from serving import ARTIFACTS, Server, free_port, job_workers, quick_start_argv, server_tracebacks
from waiting import settle

import rda_core as rda

pytestmark = pytest.mark.load

SESSIONS = int(os.environ.get("RDA_LOAD_SESSIONS", "30"))
WAVE = int(os.environ.get("RDA_LOAD_WAVE", "10"))
MAX_WORKERS = 2
P95_LIMIT_S = 5.0
PAPER = [0.5, 0, 1, 0, 0, 0]
#: how often [ms] the server logs its count of sessions (Bokeh's stats line, at log level debug)
STATS_MS = 1000
#: bound of every wait [ms] (30 pages on a shared 2-core machine)
TIMEOUT_MS = 300_000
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
    browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS + UNTHROTTLED)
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
    preset = rda.control.PAPER_GAINS["Kp"][2]
    return list(itertools.islice((g for g in (5.0 + 0.5 * i for i in itertools.count()) if g != preset), n))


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


def _not_their_own(sessions, gains):
    """The gains whose session does not show exactly ``rda.simulate`` of that gain (cross-session leakage)."""
    rov = rda.vehicles.load("rrc_rov2")
    wrong = []
    for (_, c), g in zip(sessions, gains):
        pid = rda.control.PID(Kp=[11, 11, g, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
        expected = rda.simulate(rov, 100.0, controller=pid, setpoint=PAPER)["z"].tolist()
        try:                              # the last response shown (a superseded one may come first)
            c.page.wait_for_function(
                "(last) => { const z = Bokeh.documents[0].get_model_by_name('rda-tuner-response').data.z;"
                " return z.length > 0 && z[z.length - 1] === last }", arg=expected[-1], timeout=60_000)
        except Exception:  # noqa: BLE001 - reported below with the others
            pass
        z = c.page.evaluate("() => Array.from(Bokeh.documents[0].get_model_by_name('rda-tuner-response')"
                            ".data.z)")
        if z != expected:
            wrong.append(g)
    return wrong


def _close(server, sessions):
    """Close every session's context; wait until the server has discarded them and their workers are gone."""
    since = len(server.log())
    for context, _ in sessions:
        context.close()
    _wait_sessions_gone(server, since)


def test_a_classroom_on_one_server(server, unthrottled):
    url = server.url + "app?page=simulate"
    pid = server.proc.pid
    gains = _own_gains(SESSIONS + 1 + min(WAVE, SESSIONS))     # every session its own heave gain
    warm_gain, again_gains, gains = gains[SESSIONS], gains[SESSIONS + 1:], gains[:SESSIONS]
    # one session first, the same steps, closed: what stays after it (imports, compiled plants, caches) is the baseline
    warm = _open_wave(unthrottled, url, 1)
    _simulate(warm, [], [])
    _tune(warm, [warm_gain], [])
    warm_problems = list(warm[0][1].errors)
    _close(server, warm)
    baseline = _rss_mib(pid)

    sessions = []
    run_s, gain_s, positions, samples = [], [], [], []
    t_start = time.monotonic()
    try:
        for wave in _waves(range(SESSIONS)):                     # 30 sessions open together, a wave at a time
            sessions.extend(_open_wave(unthrottled, url, len(wave)))
        t_open = time.monotonic() - t_start
        samples.append(_rss_mib(pid))
        phases = {"open": sum(len(c.errors) for _, c in sessions)}
        _simulate(sessions, run_s, positions)
        samples.append(_rss_mib(pid))
        phases["simulate"] = sum(len(c.errors) for _, c in sessions)
        _tune(sessions, gains, gain_s)
        samples.append(_rss_mib(pid))
        phases["tuner"] = sum(len(c.errors) for _, c in sessions)
        wrong = _not_their_own(sessions, gains)
        problems = warm_problems + [e for _, c in sessions for e in c.errors]
    finally:
        _close(server, sessions)
    elapsed = time.monotonic() - t_start
    left = job_workers(pid)
    peak = max(samples + [_rss_mib(pid, "VmHWM")])
    after = _rss_mib(pid)
    # one more wave, the same steps: the memory the class left must be reused, not added to
    again = _open_wave(unthrottled, url, len(again_gains))
    try:
        _simulate(again, [], [])
        _tune(again, again_gains, [])
        problems += [e for _, c in again for e in c.errors]
    finally:
        _close(server, again)
    after_again = _rss_mib(pid)
    share = (peak - baseline) / SESSIONS
    load = os.getloadavg()
    lines = [f"{SESSIONS} sessions (waves of {WAVE}) on one panel serve, RDA_MAX_WORKERS={MAX_WORKERS}, "
             f"{os.cpu_count()} CPUs; load average at the end {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} (uptime)",
             f"opening the {SESSIONS} sessions: {t_open:.1f} s; whole test {elapsed:.0f} s"]
    for name, values in (("Simulate: Run -> plots", run_s), ("Tuner: gain typed -> plot data", gain_s)):
        lines.append(f"{name}: p50 {_pct(values, 50):.2f} s, p95 {_pct(values, 95):.2f} s, max {max(values):.2f} s "
                     f"(mean {statistics.mean(values):.2f} s, n = {len(values)})")
    lines.append(f"server memory (RSS): baseline {baseline:.0f} MiB (one session served and closed), peak {peak:.0f} "
                 f"MiB, after the {SESSIONS} sessions closed {after:.0f} MiB, after {len(again)} more sessions "
                 f"served and closed {after_again:.0f} MiB (allowed {after + share:.0f} MiB: one session's share "
                 f"{share:.1f} MiB)")
    lines.append(f"browser problems after each phase (cumulative): {phases}; job workers left: {len(left)}")
    lines.append(f"largest queue position shown: {max(positions)}; sessions that saw the queue: "
                 f"{sum(p > 0 for p in positions)}")
    ARTIFACTS.mkdir(exist_ok=True)
    (ARTIFACTS / "load-latency.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n" + "\n".join(lines))
    assert not problems, "\n".join(problems[:20])
    assert not wrong, f"sessions whose plot is not their own gain's response: Kp_z = {wrong}"
    assert len(run_s) == SESSIONS and len(gain_s) == SESSIONS
    assert max(positions) >= 1, "with a wave larger than the pool, some Run must have waited in the queue"
    assert not left, f"worker processes left after the sessions closed: {left}"
    assert after_again <= after + share, lines[4]
    # the target, asserted whatever the load: the class's own 30 pages load the machine too
    assert _pct(run_s, 95) <= P95_LIMIT_S, lines[2]
