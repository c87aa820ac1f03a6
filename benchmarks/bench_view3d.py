"""3-D view benchmark (issue 16: a 1,000 s run's 3-D view opens in <= 1 s): ``python benchmarks/bench_view3d.py``.

Runs RRC ROV II for 1,000 s on a curved pipe (NonlinearPID behind ILOS, a 0.2 m/s
cross current; 10,001 samples), builds the view's data (decimated for display to
at most ``MAX_POINTS`` samples, at their exact values), serves a one-view Panel
app with the README's ``--static-dirs`` and measures in headless Chromium:

1. page load -> first 3-D frame (includes fetching three.js from ``static/vendor/``);
2. press "Show run" -> the run's view drawn (server callback, websocket transfer,
   building the scene, first frame): the "opens" figure, best and median of 5;
3. the module's own build time (``data-build-ms``: geometry + first SVG frame);
4. moving the time slider -> the vehicle re-posed (median of 20 moves).

Timings are measurements, never assertions.
"""

import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import rda_core as rda

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "ui"))
from serving import Server, free_port  # noqa: E402

from rda_app.components.view3d_data import MAX_POINTS, view_data  # noqa: E402

APP = '''
import json, pathlib
import panel as pn
from rda_app.components.view3d import View3D
pn.extension()
data = json.loads(pathlib.Path({path!r}).read_text())
view = View3D(sizing_mode="stretch_width")
button = pn.widgets.Button(label="Show run", css_classes=["bench-show"])
button.on_click(lambda e: view.show(data))
view.show(data)
pn.Column(button, view, sizing_mode="stretch_width").servable()
'''
ARGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking", "--disable-sync"]


def run_1000s():
    rov = rda.vehicles.load("rrc_rov2")
    pipe = rda.guidance.Pipeline.from_waypoints([(0, 0, 10), (150, 0, 10), (250, 120, 14)], radius=10.0)
    los = rda.guidance.LineOfSight(pipe, lookahead=3.0, speed=0.3, integral=0.5)
    t0 = time.perf_counter()
    res = rda.simulate(rov, 1000.0, controller=rda.control.NonlinearPID.default_for(rov), guidance=los,
                       current=rda.Current(0.2, 1.57))
    t_sim = time.perf_counter() - t0
    _, P = pipe.sample(2000)
    t0 = time.perf_counter()
    data = view_data(res.t, res.eta, P, mass=rov.mass)
    return res, data, t_sim, time.perf_counter() - t0


def main():
    from playwright.sync_api import sync_playwright
    res, data, t_sim, t_data = run_1000s()
    print(f"1,000 s run: {len(res.t)} samples, simulated in {t_sim:.2f} s; view data built in {t_data * 1e3:.1f} ms "
          f"({len(data['t'])} of {len(res.t)} samples drawn, MAX_POINTS = {MAX_POINTS})")
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "view.json"
        import json
        path.write_text(json.dumps(data))
        print(f"view data sent: {path.stat().st_size / 1024:.0f} KiB of JSON")
        app = pathlib.Path(tmp) / "bench_view3d_app.py"
        app.write_text(APP.format(path=str(path)))
        port = free_port()
        server = Server(["panel", "serve", str(app), "--static-dirs", "rda-static=static", "--port", str(port)],
                        port, log_name="bench-view3d-serve.log")
        try:
            server.wait_http("rda-static/css/rda.css", timeout=120)
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
                page = browser.new_page(viewport={"width": 1440, "height": 1000})
                t0 = time.perf_counter()
                page.goto(server.url + app.stem)
                view = page.locator(".rda-view3d[data-serial='1']")
                view.wait_for(timeout=120_000)
                print(f"page load -> first 3-D frame (three.js fetched): {time.perf_counter() - t0:.2f} s")
                opens, builds = [], []
                for serial in range(2, 7):
                    t0 = time.perf_counter()
                    page.locator(".bench-show button").click()
                    page.locator(f".rda-view3d[data-serial='{serial}']").wait_for(timeout=60_000)
                    opens.append(time.perf_counter() - t0)
                    builds.append(float(page.locator(".rda-view3d").get_attribute("data-build-ms")))
                print(f"Show run -> 1,000 s run drawn: best {min(opens):.3f} s, median {statistics.median(opens):.3f} s"
                      f" (module build + first frame: median {statistics.median(builds):.0f} ms)")
                moves = []
                n = len(data["t"])
                for i in np.linspace(1, n - 1, 20).astype(int):
                    t0 = time.perf_counter()
                    page.locator(".rda-view3d-time").fill(str(i))
                    page.locator(f".rda-view3d[data-index='{i}']").wait_for(timeout=10_000)
                    moves.append(time.perf_counter() - t0)
                print(f"time slider -> vehicle re-posed: median {statistics.median(moves) * 1e3:.0f} ms")
                browser.close()
        finally:
            server.stop()
    print(f"machine: {subprocess.run(['nproc'], capture_output=True, text=True).stdout.strip()} cores")


if __name__ == "__main__":
    main()
