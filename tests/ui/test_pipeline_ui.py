"""Pipeline page in a real browser: a short straight-pipe tracking drawn exactly as the core runs it,
a bad field marked and named, Cancel.  The page after a run, straight and with waypoints, is measured at
three window sizes in test_layout.py.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py: the README's ``panel serve`` on a free port,
Debian's chromium, fails on console errors and external requests).  Waits for events (the status line's
``data-state``, the summary's ``data-runs``, data in the browser's Bokeh sources), never fixed sleeps.
"""

import math
import time

import numpy as np
import pytest

import rda_core as rda

pytestmark = pytest.mark.browser
G = rda.guidance


def column(page, col, name="rda-pipeline-track"):
    return page.evaluate("([name, col]) => { const s = Bokeh.documents[0].get_model_by_name(name);"
                         " return s && s.data[col] ? Array.from(s.data[col]) : null }", [name, col])


def enter(page, key, value):
    box = page.locator(f".rda-pipeline-{key} input").first
    box.fill(str(value))
    box.press("Enter")


def wait_runs(page, n, timeout=120_000):
    page.locator(f".rda-pipeline-summary[data-runs='{n}']").wait_for(timeout=timeout)


def wait_pipe_length(page, length, timeout=30_000):
    """The pipe preview (note and the browser's pipe source) shows a pipe of ``length`` m."""
    page.locator(f".rda-pipeline-pipe-note [data-length='{float(length)!r}']").wait_for(timeout=timeout)
    page.wait_for_function(
        "([L]) => { const s = Bokeh.documents[0].get_model_by_name('rda-pipeline-pipe');"
        " return s && s.data.north && s.data.north.length > 0 && Math.abs(s.data.north[s.data.north.length - 1] - L)"
        " < 1e-9 }", arg=[float(length)], timeout=timeout)


def wait_frames(page):
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


@pytest.fixture
def pipeline(open_app):
    page = open_app("?page=pipeline")
    page.set_viewport_size({"width": 1440, "height": 1200})
    page.locator(".rda-pipeline-run").first.wait_for(timeout=60_000)
    wait_pipe_length(page, 60.0)
    return page


def test_straight_tracking_plotted_as_the_core_runs_it(pipeline, perf):
    page = pipeline
    enter(page, "length", 20)
    wait_pipe_length(page, 20.0)
    enter(page, "duration", 100)
    # a bad field: marked, named with its limit, the run refused
    enter(page, "speed", 0)
    page.locator(".rda-pipeline-speed.rda-invalid").wait_for(timeout=10_000)
    page.locator(".rda-pipeline-check .rda-message").get_by_text(
        "Speed along the pipe [m/s]: must be > 0 and <= 2 m/s, got 0", exact=False).wait_for(timeout=10_000)
    page.locator(".rda-pipeline-run button").first.click()
    page.locator(".rda-pipeline-error .rda-message").get_by_text("Speed along the pipe", exact=False).wait_for(
        timeout=10_000)
    assert column(page, "north") == []
    enter(page, "speed", 0.3)
    page.locator(".rda-pipeline-speed.rda-invalid").wait_for(state="detached", timeout=10_000)
    # run
    t0 = time.perf_counter()
    page.locator(".rda-pipeline-run button").first.click()
    wait_runs(page, 1)
    page.wait_for_function("() => { const s = Bokeh.documents[0].get_model_by_name('rda-pipeline-track');"
                           " return s && s.data.north && s.data.north.length > 0 }", timeout=30_000)
    page.locator(".rda-pipeline-status[data-state='done']").wait_for(timeout=30_000)
    perf["pipeline: click Run tracking (straight 20 m, 100 s) -> plan plot updated"] = time.perf_counter() - t0
    wait_frames(page)
    rov = rda.vehicles.load("rrc_rov2")
    pipe = G.Pipeline.straight(20.0, depth=5.0)
    los = G.LineOfSight(pipe, lookahead=3.0, speed=0.3, integral=0.5)
    res = rda.simulate(rov, 100.0, controller=rda.control.NonlinearPID.default_for(rov), guidance=los,
                       current=rda.Current(0.2, math.radians(90.0)))
    np.testing.assert_allclose(column(page, "t"), res.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(column(page, "north"), res["x"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(column(page, "east"), res["y"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(column(page, "cross"), G.cross_track_error(pipe, res).cross, rtol=1e-7, atol=1e-9)
    assert len(column(page, "x_start", "rda-pipeline-heading")) > 10
    # the metrics table: tracking_summary's values
    summary = G.tracking_summary(pipe, res)
    cell = page.locator(".rda-pipeline-metrics tr[data-key='energy'] td.v")
    assert float(cell.get_attribute("data-value")) == pytest.approx(summary["energy"], rel=1e-7)
    assert page.locator(".bk-Canvas, canvas").count() > 0
    # the CSV can be downloaded
    page.locator(".rda-pipeline-download").locator("button, a").first.wait_for()
    # Cancel during a run. A 3600 s LQR run now takes only seconds, so the run may end before the click reaches
    # the server: either way the page must end consistent (cancelled: the run shown stays; done: the new run is
    # shown). The job runner's own tests cover cancelling itself (tests/app/test_jobs.py).
    enter(page, "duration", 3600)
    page.locator(".rda-pipeline-controller select").select_option("LQR")
    page.locator(".rda-pipeline-run button").first.click()
    page.locator(".rda-pipeline-status[data-state='running']").wait_for()
    page.locator(".rda-pipeline-cancel button").first.click()
    ended = page.locator(".rda-pipeline-status[data-state='cancelled'], .rda-pipeline-status[data-state='done']")
    ended.wait_for()
    if ended.get_attribute("data-state") == "cancelled":
        np.testing.assert_allclose(column(page, "north"), res["x"], rtol=1e-9, atol=1e-9)
        page.locator(".rda-pipeline-summary[data-runs='1']").wait_for()
    else:
        page.locator(".rda-pipeline-summary[data-runs='2']").wait_for()
        assert column(page, "t")[-1] == pytest.approx(3600.0)
