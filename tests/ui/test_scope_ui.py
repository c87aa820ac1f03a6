"""Scope page in a real browser: two session runs and an uploaded CSV compared as the core compares them, a hostile
and an oversized CSV refused with a message (runs kept), screenshots at 1280, 1440 and 1920 px.

Uses the shared ``open_app`` fixture; waits for events (``data-count``, ``data-comparisons``), never fixed sleeps.
"""

import math

import numpy as np
import pytest
from screenshots import at_widths
from test_pipeline_ui import column, wait_frames
from waiting import EVENT_TIMEOUT_MS

import rda_core as rda

pytestmark = pytest.mark.browser


def add_run(page, controller, n):
    page.locator(".rda-scope-controller select").select_option(controller)
    box = page.locator(".rda-scope-t_final input").first
    box.fill("20")
    box.press("Enter")
    page.locator(".rda-scope-add-run button").first.click()
    page.locator(f".rda-scope-runlist[data-count='{n}']").wait_for(timeout=120_000)


def test_scope_compares_runs_and_refuses_hostile_files(open_app, tmp_path):
    page = open_app("?page=scope")
    page.set_viewport_size({"width": 1440, "height": 1200})
    page.locator(".rda-scope-add-run").first.wait_for(timeout=EVENT_TIMEOUT_MS)
    add_run(page, "NonlinearPID", 1)
    add_run(page, "PIDSlidingMode", 2)
    hostile = tmp_path / "hostile.csv"
    hostile.write_text("t [s],<img src=x onerror=alert(1)> [m]\n0,0\n1,1\n", encoding="utf-8")
    page.locator(".rda-scope-upload input[type=file]").first.set_input_files(str(hostile))
    page.locator(".rda-scope-upload-error").get_by_text("no eta columns", exact=False).wait_for()
    big = tmp_path / "big.csv"
    big.write_text("t [s],x [m]\n" + "0,0\n" * 100_000, encoding="utf-8")
    page.locator(".rda-scope-upload input[type=file]").first.set_input_files(str(big))
    page.locator(".rda-scope-upload-error").get_by_text("too large", exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    page.locator(".rda-scope-runlist[data-count='2']").wait_for()
    page.locator(".rda-scope-compare-run button").first.click()
    page.locator(".rda-scope-summary[data-comparisons='1']").wait_for(timeout=120_000)
    wait_frames(page)
    rov = rda.vehicles.load("rrc_rov2")
    sp = [1.0, 0.0, 1.0, 0.0, 0.0, math.radians(30.0)]
    runs = [rda.simulate(rov, 20.0, controller=rda.control.CONTROLLERS[c].default_for(rov), setpoint=sp)
            for c in ("NonlinearPID", "PIDSlidingMode")]
    t = np.asarray(column(page, "t", "rda-scope-values-z"))
    cmp = rda.scope.compare(runs, dofs=("x", "z", "psi"), t=t)
    np.testing.assert_allclose(column(page, "r1", "rda-scope-values-z"), cmp.values["z"][1], atol=1e-9)
    np.testing.assert_allclose(column(page, "r1", "rda-scope-diff-psi"), np.degrees(cmp.differences["psi"][1]),
                               atol=1e-7)
    assert len(column(page, "e0", "rda-scope-frames-velocity")) > 10
    page.locator(".rda-scope-metrics tr[data-dof='psi']").first.wait_for()
    at_widths(page, "scope")
