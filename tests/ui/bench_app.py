"""Browser benchmark of the app (not a test): start to first page, Run to plots, tuner gain to plots.

Run from the repository root::

    .venv/bin/python tests/ui/bench_app.py [--repeat 5]

It serves the README's ``panel serve`` command on a free port, drives Debian's Chromium with
Playwright and prints, for this machine: server start -> first page rendered (Simulate's Run
button shown); Simulate: click Run (paper example) -> the plots' data in the browser and drawn;
Controller tuner: a gain typed -> new data in the browser and plots drawn, median of ``repeat``
entries, for every controller that has gains on RRC ROV II.  Timings of the page come from the
browser's own clock (performance.now()).
"""

import argparse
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


def timed(page, source, action):
    page.evaluate(WATCH_JS, [source])
    action()
    page.wait_for_function("() => window.__drawn !== null", timeout=120_000)
    return page.evaluate(RESULT_JS)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    port = free_port()
    server = Server(quick_start_argv() + ["--port", str(port)], port, log_name="bench-serve.log")
    rows = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1440, "height": 900})
            while True:  # the server is not listening yet: retry (bounded by the server's own start)
                try:
                    with page.expect_console_message(lambda m: WS_OPEN in m.text, timeout=60_000):
                        page.goto(server.url + "app")
                    break
                except Exception:  # noqa: BLE001
                    if time.perf_counter() - server.started > 120:
                        raise
            page.get_by_role("button", name="Run", exact=True).wait_for()
            rows.append(("server start -> first page rendered", time.perf_counter() - server.started, "4 s"))
            settle(page)
            page.get_by_role("button", name="Paper example", exact=True).click()
            settle(page)
            runs = []
            for k in range(args.repeat):
                d, r = timed(page, "rda-results", lambda: page.get_by_role("button", name="Run", exact=True).click())
                page.locator(f".rda-run-summary[data-runs='{k + 1}']").wait_for(state="attached", timeout=120_000)
                settle(page)
                runs.append(r / 1e3)
            rows.append(("Simulate: Run (paper example) -> plots drawn, median", statistics.median(runs), "0.7 s"))
            page.goto(server.url + "app?page=tuner")
            page.locator(".rda-tuner-summary").wait_for(state="attached", timeout=60_000)
            settle(page)
            rov = rda.vehicles.load("rrc_rov2")
            for name, cls in rda.control.CONTROLLERS.items():
                if not cls.applies_to(rov)[0] or not cls.GAINS:
                    continue
                page.get_by_label("Controller", exact=True).select_option(name)
                settle(page)
                first = cls.GAINS[0].name
                box = page.locator(f"[class*='rda-gain-{first}-'] input").first
                start = float(box.input_value())
                drawn = []
                for i in range(args.repeat):
                    value = start * (1.1 + 0.05 * i)
                    box.fill(f"{value:.4g}")
                    _, r = timed(page, "rda-tuner-response", lambda b=box: b.press("Enter"))
                    settle(page)
                    drawn.append(r / 1e3)
                rows.append((f"tuner {name}: gain typed -> plots drawn, median", statistics.median(drawn), "0.3 s"))
            browser.close()
    finally:
        server.stop()
    width = max(len(r[0]) for r in rows)
    for label, seconds, target in rows:
        print(f"{label:<{width}}  {seconds:7.3f} s   (target {target})")


if __name__ == "__main__":
    main()
