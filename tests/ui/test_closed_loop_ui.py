"""Closed loop for every vehicle in a real browser: BlueROV2 Heavy under the paper's PID law reaches its set point."""

import time

import pytest
from test_browser import click, source_data, wait_run
from test_vehicles_analysis_ui import choose_vehicle
from waiting import EVENT_TIMEOUT_MS, settle

import rda_core as rda

pytestmark = pytest.mark.browser


def test_bluerov2_pid_reaches_set_point_on_simulate(open_app, perf):
    page = open_app()
    page.get_by_role("button", name="Run", exact=True).wait_for()
    choose_vehicle(page, "bluerov2_heavy")
    settle(page)
    click(page, "Closed loop")
    settle(page)
    assert page.get_by_label("Controller", exact=True).input_value() == "PID"
    options = page.get_by_label("Controller", exact=True).locator("option").all_inner_texts()
    vehicle = rda.vehicles.load("bluerov2_heavy")
    assert options == [n for n, c in rda.control.CONTROLLERS.items() if c.applies_to(vehicle)[0]]
    t0 = time.perf_counter()
    click(page, "Run")
    wait_run(page, 1, timeout=120_000)
    perf["Simulate: Run (BlueROV2 Heavy, PID, 60 s) -> run summary shown"] = time.perf_counter() - t0
    data = source_data(page, ("t", "x", "z"))
    res = rda.simulate(vehicle, 60.0, controller=rda.control.PID.default_for(vehicle),
                       setpoint=[0.5, 0, 1, 0, 0, 0], rtol=1e-3)
    assert data["z"] == res["z"].tolist() and data["x"] == res["x"].tolist()
    assert data["x"][-1] == pytest.approx(0.5, abs=0.02) and data["z"][-1] == pytest.approx(1.0, abs=0.02)
    assert not page.locator(".rda-run-error").is_visible()


def test_tuner_offers_lqr_for_the_dsrv(open_app):
    """The DSRV takes only LQR: it is chosen with a note, the plots show the depth response only."""
    page = open_app("?page=tuner")
    page.locator(".rda-tuner-summary").wait_for(state="attached", timeout=EVENT_TIMEOUT_MS)
    choose_vehicle(page, "dsrv")
    page.locator(".rda-tuner-summary").filter(has_text="DSRV, LQR").wait_for(state="attached", timeout=EVENT_TIMEOUT_MS)
    settle(page)
    assert page.get_by_label("Controller", exact=True).input_value() == "LQR"
    assert page.locator(".rda-tuner-choice").get_by_text("PID does not apply to DSRV", exact=False).is_visible()
    assert page.get_by_label("z_d [m]", exact=True).is_visible()
    assert page.get_by_label("x_d [m]", exact=True).count() == 0 or not page.get_by_label("x_d [m]").is_visible()
    shown = page.evaluate("() => Bokeh.documents[0].get_model_by_name('rda-tuner-response').data.z.length")
    assert shown > 1
