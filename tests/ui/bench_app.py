"""Browser benchmark of the app (not a test): start to first page, Run to plots, tuner gain to plots.

Run from the repository root::

    .venv/bin/python tests/ui/bench_app.py [--repeat 5] [--rounds 3]

Each round serves the README's ``panel serve`` command on a free port (a fresh server), drives
Debian's Chromium with Playwright and measures, for this machine: server start -> first page
rendered (Simulate's Run button shown); Simulate: click Run (paper example) -> the plots' data in
the browser and drawn, median of ``repeat`` runs; Controller tuner: a gain typed -> new data in the
browser and plots drawn, median of ``repeat`` entries, for every controller that has gains on
RRC ROV II.  Timings of the page come from the browser's own clock (performance.now()).  It prints
every round with the machine's load average (1, 5, 15 min) before and after, then the median of
the rounds.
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
from waiting import settle  # noqa: E402

import rda_core as rda  # noqa: E402

WATCH_JS = """([name]) => { const s = Bokeh.documents[0].get_model_by_name(name);
  window.__data = null; window.__drawn = null;
  if (window.__watched !== s) { window.__watched = s;
    s.properties.data.change.connect(() => { if (window.__data !== null) return; window.__data = performance.now();
      requestAnimationFrame(() => requestAnimationFrame(() => { window.__drawn = performance.now() })) }) }
  window.__t0 = performance.now() }"""
RESULT_JS = "() => [window.__data - window.__t0, window.__drawn - window.__t0]"
#: longest wait for the page to settle [ms] (a loaded machine is slow, never wrong)
SETTLE_MS = 180_000


def timed(page, source, action):
    # the figures (and their source) may still be on their way from the server on a loaded machine
    page.wait_for_function("([name]) => Bokeh.documents[0].get_model_by_name(name) !== null", arg=[source],
                           timeout=SETTLE_MS)
    page.evaluate(WATCH_JS, [source])
    action()
    page.wait_for_function("() => window.__drawn !== null", timeout=120_000)
    return page.evaluate(RESULT_JS)


def _load():
    return "/".join(f"{x:.2f}" for x in os.getloadavg())


def first_page(page, server):
    """Server start -> the Simulate page's Run button shown [s]."""
    server.wait_http("rda-static/css/rda.css", timeout=120)  # polls; no busy loop against a starting server
    with page.expect_console_message(lambda m: WS_OPEN in m.text, timeout=120_000):
        page.goto(server.url + "app")
    page.get_by_role("button", name="Run", exact=True).wait_for(timeout=120_000)
    return time.perf_counter() - server.started


def simulate_runs(page, repeat):
    """Run (paper example) -> plots drawn [s], one per run."""
    settle(page, timeout=SETTLE_MS)
    page.get_by_role("button", name="Paper example", exact=True).click()
    page.locator(".rda-paper-note").wait_for(timeout=SETTLE_MS)
    settle(page, timeout=SETTLE_MS)
    runs = []
    for k in range(repeat):
        _, drawn = timed(page, "rda-results", lambda: page.get_by_role("button", name="Run", exact=True).click())
        page.locator(f".rda-run-summary[data-runs='{k + 1}']").wait_for(state="attached", timeout=120_000)
        settle(page, timeout=SETTLE_MS)
        runs.append(drawn / 1e3)
    return runs


def tuner_entries(page, server, repeat):
    """{controller: [gain typed -> plots drawn [s], ...]} for every controller with gains on RRC ROV II."""
    page.goto(server.url + "app?page=tuner")
    page.locator(".rda-tuner-summary").wait_for(state="attached", timeout=120_000)
    settle(page, timeout=SETTLE_MS)
    rov = rda.vehicles.load("rrc_rov2")
    out = {}
    for name, cls in rda.control.CONTROLLERS.items():
        if not cls.applies_to(rov)[0] or not cls.GAINS:
            continue
        page.get_by_label("Controller", exact=True).select_option(name)
        settle(page, timeout=SETTLE_MS)
        box = page.locator(f"[class*='rda-gain-{cls.GAINS[0].name}-'] input").first
        start = float(box.input_value())
        drawn = []
        for i in range(repeat):
            box.fill(f"{start * (1.1 + 0.05 * i):.4g}")
            _, r = timed(page, "rda-tuner-response", lambda b=box: b.press("Enter"))
            settle(page, timeout=SETTLE_MS)
            drawn.append(r / 1e3)
        out[name] = drawn
    return out


def one_round(browser, repeat):
    """A fresh server and browser page: [(label, seconds, target), ...]."""
    port = free_port()
    server = Server(quick_start_argv() + ["--port", str(port)], port, log_name="bench-serve.log")
    page = browser.new_page(viewport={"width": 1440, "height": 900})
    try:
        rows = [("server start -> first page rendered", first_page(page, server), "4 s")]
        rows.append(("Simulate: Run (paper example) -> plots drawn, median",
                     statistics.median(simulate_runs(page, repeat)), "0.7 s"))
        for name, drawn in tuner_entries(page, server, repeat).items():
            rows.append((f"tuner {name}: gain typed -> plots drawn, median", statistics.median(drawn), "0.3 s"))
    finally:
        page.close()
        server.stop()
    return rows


def report(rows, title):
    width = max(len(r[0]) for r in rows)
    print(title)
    for label, seconds, target in rows:
        print(f"  {label:<{width}}  {seconds:7.3f} s   (target {target})")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs / gain entries per figure (median)")
    ap.add_argument("--rounds", type=int, default=1, help="fresh servers (the median of the rounds is printed)")
    args = ap.parse_args()
    rounds = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        for k in range(args.rounds):
            before = _load()
            rows = one_round(browser, args.repeat)
            report(rows, f"round {k + 1}: load average {before} before, {_load()} after")
            rounds.append(rows)
        browser.close()
    if len(rounds) > 1:
        report([(label, statistics.median(r[i][1] for r in rounds), target)
                for i, (label, _, target) in enumerate(rounds[0])], f"median of {len(rounds)} rounds")


if __name__ == "__main__":
    main()
