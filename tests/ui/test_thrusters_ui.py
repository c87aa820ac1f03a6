"""Thrusters page in a real browser: a step response redrawn after a change, a bad constant refused, the model
used on a vehicle in Simulate.  Each tab is measured at three window sizes in test_layout.py.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py: the README's ``panel serve`` on a free port,
Debian's chromium, fails on console errors).  Waits for events (data in the browser's Bokeh source, the
status line's ``data-runs``), never fixed sleeps.
"""

import numpy as np
import pytest
from screenshots import shot
from waiting import EVENT_TIMEOUT_MS

import rda_core as rda

pytestmark = pytest.mark.browser

def column(page, col, name="rda-thrusters-response"):
    return page.evaluate("([name, col]) => { const s = Bokeh.documents[0].get_model_by_name(name);"
                         " return s && s.data[col] ? Array.from(s.data[col]) : null }", [name, col])


def wait_runs(page, n, timeout=EVENT_TIMEOUT_MS):
    page.locator(f".rda-thr-status[data-runs='{n}']").wait_for(timeout=timeout)


def wait_changed(page, col, before, timeout=EVENT_TIMEOUT_MS):
    page.wait_for_function(
        "([col, before]) => { const s = Bokeh.documents[0].get_model_by_name('rda-thrusters-response');"
        " const v = s && s.data[col]; if (!v || v.length === 0) return false;"
        " if (v.length !== before.length) return true;"
        " for (let i = 0; i < v.length; i += 5) { if (v[i] !== before[i]) return true } return false }",
        arg=[col, before], timeout=timeout)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def enter(page, css, value):
    box = page.locator(f"{css} input").first
    box.fill(str(value))
    box.press("Enter")


@pytest.fixture
def thrusters(open_app):
    page = open_app("?page=thrusters")
    page.set_viewport_size({"width": 1440, "height": 1200})
    wait_runs(page, 1, timeout=EVENT_TIMEOUT_MS)
    page.wait_for_function("() => { const s = Bokeh.documents[0].get_model_by_name('rda-thrusters-response');"
                           " return s && s.data.t && s.data.t.length > 0 }", timeout=EVENT_TIMEOUT_MS)
    return page


def test_step_response_follows_the_command_and_a_bad_value_is_refused(thrusters):
    page = thrusters
    before = column(page, "ambient_flow__T")
    assert before[-1] > 40.0
    enter(page, ".rda-thr-fraction", 40)
    wait_changed(page, "ambient_flow__T", before)
    wait_runs(page, 2)
    th = rda.thrusters.model("ambient_flow").default_for("rrc_rov2", command="physical")
    r = th.response(0.4 * th.input_limits[0, 1], t_final=0.5, u_a=0.0, n_points=201)
    np.testing.assert_allclose(column(page, "ambient_flow__T"), r["T"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(column(page, "t"), r["t"], rtol=1e-12)
    # the plot's canvas is on the page
    assert page.locator(".bk-Canvas, canvas").count() > 0
    # a bad constant of the edited model (axial_flow): named, marked, nothing run
    shown = column(page, "axial_flow__T")
    enter(page, ".rda-thr-param-R", -1)
    alert = page.locator(".rda-thr-error .rda-message")
    alert.get_by_text("R must be > 0", exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    assert "axial_flow" in alert.inner_text()
    page.locator(".rda-thr-param-R.rda-invalid").wait_for(timeout=EVENT_TIMEOUT_MS)
    page.locator(".rda-thr-status[data-refused='1']").wait_for(timeout=EVENT_TIMEOUT_MS)
    assert column(page, "axial_flow__T") == shown
    enter(page, ".rda-thr-param-R", 0.5)
    wait_runs(page, 3)
    page.locator(".rda-thr-param-R.rda-invalid").wait_for(state="detached", timeout=EVENT_TIMEOUT_MS)


def runs_now(page):
    return int(page.locator(".rda-thr-status").first.get_attribute("data-runs"))


def test_controller_run_is_the_cores_and_a_bad_ramp_rate_is_refused(thrusters):
    page = thrusters
    n = runs_now(page)
    before = column(page, "axial_flow__T")
    page.locator(".rda-thr-drive select").select_option(label="Shaft-speed control")
    wait_runs(page, n + 1)
    wait_changed(page, "axial_flow__T", before)
    th = rda.thrusters.model("axial_flow").default_for("rrc_rov2", command="physical")
    ctrl = rda.thrusters.controller("shaft_speed", thrusters=th)
    r = th.response(40.0, t_final=0.5, u_a=0.0, n_points=201, controller=ctrl)
    for key in ("T", "n", "P_el", "u_p", "command"):
        np.testing.assert_allclose(column(page, f"axial_flow__{key}"), r[key], rtol=1e-12, atol=1e-12,
                                   err_msg=key)
    # the axial-flow figure and the demand line are drawn (renderers by name in the document)
    assert page.evaluate("() => ['axial_flow__u_p', 'axial_flow__command'].every(n => {"
                         " try { return Bokeh.documents[0].get_model_by_name(n) !== null }"
                         " catch (e) { return /Multiple models/.test(String(e)) } })")
    # a ramp with a bad rate: refused by name, marked, the plot kept
    page.locator(".rda-thr-shape select").select_option(label="Ramp")
    wait_runs(page, n + 2)
    shown = column(page, "axial_flow__T")
    enter(page, ".rda-thr-rate", -5)
    alert = page.locator(".rda-thr-error .rda-message")
    alert.get_by_text("Ramp rate", exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    assert "above 0" in alert.inner_text()
    page.locator(".rda-thr-rate.rda-invalid").wait_for(timeout=EVENT_TIMEOUT_MS)
    page.locator(".rda-thr-status[data-refused='1']").wait_for(timeout=EVENT_TIMEOUT_MS)
    assert column(page, "axial_flow__T") == shown
    enter(page, ".rda-thr-rate", 100)
    wait_runs(page, n + 3)
    page.locator(".rda-thr-rate.rda-invalid").wait_for(state="detached", timeout=EVENT_TIMEOUT_MS)
    # the tracking table is on its tab
    page.locator(".bk-tab", has_text="Thrust tracking").first.click()
    page.locator("table.rda-thr-tracking tr[data-mode='power']").first.wait_for(timeout=EVENT_TIMEOUT_MS)


def test_use_on_vehicle_opens_simulate_which_runs_the_model(thrusters):
    page = thrusters
    n = runs_now(page)
    page.locator(".rda-thr-edit-model select").select_option(label="Ambient flow (Fossen-Blanke)")
    page.locator(".rda-thr-drive select").select_option(label="Combined torque/power control")
    wait_runs(page, n + 1)
    button = page.get_by_role("button", name="Use on vehicle in Simulate", exact=True)
    button.scroll_into_view_if_needed()
    shot(page, "thrusters-use-on-vehicle")
    button.click()
    page.wait_for_url("**/app?page=simulate", timeout=EVENT_TIMEOUT_MS)
    title = "RRC ROV II (Ambient flow (Fossen-Blanke))"
    page.locator(".rda-vehicle-info").get_by_text(title, exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    page.get_by_role("button", name="Closed loop", exact=True).click()
    summary = page.locator(".rda-run-summary")
    before = int(summary.first.get_attribute("data-runs")) if summary.count() else 0
    page.get_by_role("button", name="Run", exact=True).click()
    page.locator(f".rda-run-summary[data-runs='{before + 1}']").wait_for(timeout=120_000)
    assert title in page.locator(".rda-run-summary").inner_text()
    x = page.evaluate("() => Array.from(Bokeh.documents[0].get_model_by_name('rda-results').data.x)")
    assert np.all(np.isfinite(x)) and max(x) > 0.1        # the closed loop moved the vehicle
    assert page.locator(".rda-run-error .rda-message").count() == 0 or \
        not page.locator(".rda-run-error").first.is_visible()
