"""Browser benchmark of the Pilot page (not a test): key press -> the vehicle's response on screen, and real time.

Run from the repository root::

    .venv/bin/python tests/ui/bench_pilot.py [--presses 20] [--sessions 1] [--seconds 20]

It serves the README's ``panel serve`` command on a free port, opens the Pilot page in Debian's
Chromium (Playwright), presses Start at 1 x real time and then, ``presses`` times, holds W (or S) and
releases it.  For each press and each release it measures, on the browser's own clock
(performance.now()), the time from the key event to the first animation frame in which the plan
view's data holds a sample computed with the new demand (the track source's ``seq`` column: the
demand the server stepped with); in that sample the surge force X of the thrusters answers (it is
checked to have moved the key's way on a press, and to have fallen on a release).  ``sessions - 1``
further pilot tabs run at the same time (load).  Then it lets the simulation run for ``seconds``
and reports the real-time factor each session measured (simulated seconds per wall-clock second over the last 2 s,
:class:`rda_core.piloting.RealTimeClock`), the CPU time the server process used per wall-clock second meanwhile
(user + system, from /proc: what the pilots cost the server, less sensitive to the machine's load than a latency),
with the machine's load average (as ``uptime``).
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from conftest import CHROMIUM, CHROMIUM_ARGS, WS_OPEN  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402
from serving import Server, free_port, quick_start_argv  # noqa: E402

ARM_JS = """() => { const sent = window.__rdaPilotSent || {};
  const seqs = Object.keys(sent).map(Number); window.__target = (seqs.length ? Math.max(...seqs) : 0) + 1;
  window.__shown = null; window.__u = null;
  const s = Bokeh.documents[0].get_model_by_name("rda-pilot-track");
  const sc = Bokeh.documents[0].get_model_by_name("rda-pilot-scope");
  const frame = () => { const q = s.data.seq, t = s.data.t, ts = sc.data.t;
    // the plan view and the scope (two updates of one server tick) both hold a sample of the new demand
    const k = q.findIndex((v) => v >= window.__target);
    const j = k >= 0 ? ts.indexOf(t[k]) : -1;
    if (j > 0) { window.__shown = performance.now(); window.__u = [sc.data.X[j - 1], sc.data.X[j]]; return }
    requestAnimationFrame(frame) };
  requestAnimationFrame(frame) }"""
RESULT_JS = "() => [window.__shown - window.__rdaPilotSent[window.__target], window.__u]"


def open_pilot(browser, url):
    page = browser.new_page(viewport={"width": 1440, "height": 900})
    while True:  # the server may not listen yet: retry (bounded by the server's own start)
        try:
            with page.expect_console_message(lambda m: WS_OPEN in m.text, timeout=60_000):
                page.goto(url + "app?page=pilot")
            break
        except Exception:  # noqa: BLE001
            time.sleep(0.5)
    page.locator(".rda-pilot-gamepad").wait_for(timeout=120_000)
    page.locator(".rda-pilot-station input").uncheck()       # the bare response: no assist braking it
    page.locator(".rda-pilot-scope-choice select").select_option(["u", "X"])
    page.locator(".rda-pilot-start button").click()
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('rda-pilot-track').data.t.length > 3",
                           timeout=120_000)
    page.locator(".rda-pilot-readout").click()
    return page


def press(page, key, down):
    page.evaluate(ARM_JS)
    (page.keyboard.down if down else page.keyboard.up)(key)
    page.wait_for_function("() => window.__shown !== null", timeout=60_000)
    return page.evaluate(RESULT_JS)


def cpu_seconds(pid):
    """User + system CPU time [s] of process ``pid`` (its threads included), from /proc."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presses", type=int, default=20)
    ap.add_argument("--sessions", type=int, default=1, help="pilot tabs running at once (1 = only the measured one)")
    ap.add_argument("--seconds", type=float, default=20.0, help="run time before the real-time factor is read")
    args = ap.parse_args()
    port = free_port()
    server = Server(quick_start_argv() + ["--port", str(port)], port, log_name="bench-pilot-serve.log")
    try:
        server.wait_http("rda-static/css/rda.css", timeout=120)
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            pages = [open_pilot(browser, server.url) for _ in range(args.sessions)]
            page = pages[0]
            latencies, wrong = [], 0
            for k in range(args.presses):
                key, sign = ("KeyW", 1) if k % 2 == 0 else ("KeyS", -1)
                for down in (True, False):
                    ms, (x0, x1) = press(page, key, down)
                    latencies.append(ms)
                    # the thrusters answer: pressed, the surge force X moves that way; released, it falls
                    wrong += not ((x1 - x0) * sign > 0 if down else abs(x1) < abs(x0))
                    page.wait_for_timeout(150)
            load_before = os.getloadavg()
            cpu0, wall0 = cpu_seconds(server.proc.pid), time.perf_counter()
            page.wait_for_timeout(args.seconds * 1000)
            server_cpu = (cpu_seconds(server.proc.pid) - cpu0) / (time.perf_counter() - wall0)
            factors = [float(pg.locator(".rda-pilot-readout").get_attribute("data-rt")) for pg in pages]
            load = os.getloadavg()
            browser.close()
    finally:
        server.stop()
    latencies.sort()
    print(f"key event -> vehicle's response on screen, {len(latencies)} presses/releases at 1 x real time, "
          f"{args.sessions} pilot session(s):")
    print(f"  median {statistics.median(latencies):.0f} ms, 90th percentile "
          f"{latencies[int(0.9 * (len(latencies) - 1))]:.0f} ms, max {latencies[-1]:.0f} ms (target <= 100 ms); "
          f"responses the wrong way: {wrong}")
    print(f"real-time factor (asked 1 x) after {args.seconds:g} s: " + ", ".join(f"{f:.3f}" for f in factors))
    print(f"server CPU meanwhile: {server_cpu:.3f} s per wall-clock second ({args.sessions} session(s) running)")
    print(f"load average (uptime) before/after: {' '.join(f'{x:.2f}' for x in load_before)} / "
          f"{' '.join(f'{x:.2f}' for x in load)} on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
