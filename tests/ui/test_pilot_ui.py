"""Pilot page in a real browser: scripted key presses fly the vehicle; releasing them, station keeping
holds it where it was; closing the tab stops the session's simulation (the server says so in its log)."""

import math
import time

import pytest
from conftest import Checked
from playwright.sync_api import expect

pytestmark = pytest.mark.browser

LAST_JS = """([name, col]) => { const s = Bokeh.documents[0].get_model_by_name(name);
  const c = s && s.data[col]; return c && c.length ? c[c.length - 1] : null }"""
ROWS_JS = """([n]) => { const s = Bokeh.documents[0].get_model_by_name("rda-pilot-track");
  return s && s.data.t.length >= n }"""


def last(page, col, source="rda-pilot-track"):
    return page.evaluate(LAST_JS, [source, col])


def wait_last(page, condition, timeout=60_000):
    """Wait until ``condition`` (JS of ``d``, the track's and scope's last values) holds."""
    page.wait_for_function(
        "([cond]) => { const doc = Bokeh.documents[0];"
        " const get = (n) => doc.get_model_by_name(n).data;"
        " const tr = get('rda-pilot-track'), sc = get('rda-pilot-scope'); if (!tr.t.length) return false;"
        " const d = {}; for (const [k, v] of Object.entries(tr)) d[k] = v[v.length - 1];"
        " for (const [k, v] of Object.entries(sc)) d['scope_' + k] = v[v.length - 1];"
        " return Function('d', 'return ' + cond)(d) }", arg=[condition], timeout=timeout)


def start(page, real_time=None):
    page.locator(".rda-pilot-gamepad").wait_for(timeout=60_000)      # the key listener is installed
    if real_time:
        page.locator(".rda-pilot-real-time select").select_option(label=real_time)
    page.locator(".rda-pilot-scope-choice select").select_option(["u", "v", "d_surge", "d_sway"])
    page.locator(".rda-pilot-start button").click()
    page.wait_for_function(ROWS_JS, arg=[3], timeout=60_000)
    page.locator(".rda-pilot-readout").click()          # keys go to the page, not to a field


def wait_held(page, dof, beyond):
    """Wait until an assist holds ``dof`` at a set point beyond ``beyond`` [m]; all the held set points."""
    readout = page.locator(".rda-pilot-readout")
    deadline = time.monotonic() + 60
    while True:                                                # polling the page for the event, bounded
        text = readout.get_attribute("data-held") or ""
        hold = {k: float(v) for k, v in (item.split("=") for item in text.split())}
        if hold.get(dof, -math.inf) > beyond:
            return hold
        assert time.monotonic() < deadline, f"no hold of {dof} beyond {beyond}: {text!r}"
        page.wait_for_timeout(50)


def test_keys_fly_the_vehicle_station_keeping_holds_it_and_the_simulation_stops_with_the_tab(browser, app_server):
    context = browser.new_context(viewport={"width": 1500, "height": 1000})
    checked = Checked(context.new_page())
    try:
        page = checked.open(app_server.url + "app?page=pilot")
        start(page, "5 x")                                          # 5 s of simulation per second: a shorter test
        assert abs(last(page, "north")) < 1e-3 and abs(last(page, "east")) < 1e-3
        page.keyboard.down("KeyW")                                 # surge: bow north, so north grows
        wait_last(page, "d.north > 0.3 && d.scope_d_surge === 1")
        assert abs(last(page, "east")) < 0.01
        page.keyboard.up("KeyW")
        hold = wait_held(page, "x", 0.3)
        assert set(hold) == {"x", "y", "z", "psi"}
        # it comes back to where the key was released (it overshoots: the set point is taken while moving), and stops
        wait_last(page, f"Math.abs(d.north - {hold['x']!r}) < 0.02 && Math.abs(d.scope_u) < 0.002")
        assert abs(last(page, "east") - hold["y"]) < 0.02
        page.keyboard.down("KeyD")                                 # sway to starboard: east grows
        wait_last(page, "d.east > 0.2 && d.scope_d_sway === 1")
        page.keyboard.up("KeyD")
        hold = wait_held(page, "y", 0.2)
        wait_last(page, f"Math.abs(d.east - {hold['y']!r}) < 0.02 && Math.abs(d.scope_v) < 0.002")
        # the tab closes: the server pauses the session's simulation
        before = app_server.log().count("pilot simulation paused: no browser connected")
    finally:
        context.close()
    assert not checked.errors, "\n".join(checked.errors)
    deadline = time.monotonic() + 60
    while app_server.log().count("pilot simulation paused: no browser connected") == before:
        assert time.monotonic() < deadline, "the pilot simulation did not stop after the tab closed"
        time.sleep(0.1)                                         # polling the log for the event


PIPE_JS = "() => Array.from(Bokeh.documents[0].get_model_by_name('rda-pilot-pipe').data.north)"


def test_a_huge_turning_radius_is_named_in_view_and_the_run_kept(open_app):
    """A turning radius of 1e300 m reaches the server unclipped and is refused with a message naming the field,
    in the window (at 1280x800 it was below the table and the key map, out of view); the pipe drawn is kept,
    and a good radius is taken again."""
    page = open_app("?page=pilot")
    page.set_viewport_size({"width": 1280, "height": 800})
    page.locator(".rda-pilot-gamepad").wait_for(timeout=60_000)
    page.locator("select").filter(has_text="Waypoints").select_option(label="Waypoints (table below)")
    page.locator(".rda-pilot-waypoints:visible").wait_for(timeout=60_000)
    # the waypoint pipe is drawn to the table's last waypoint (80 m north, 20 m east; no console warning: the
    # scope's lines go before their columns when the run is rebuilt)
    page.wait_for_function("() => { const d = Bokeh.documents[0].get_model_by_name('rda-pilot-pipe').data;"
                           " const n = d.north.length; return n > 2 && Math.abs(d.north[n - 1] - 80) < 1e-6"
                           " && Math.abs(d.east[n - 1] - 20) < 1e-6 }", timeout=60_000)
    pipe = page.evaluate(PIPE_JS)
    box = page.locator(".rda-pilot-wp-radius input")
    box.fill("1e300")
    box.press("Enter")
    message = page.locator(".rda-pilot-message .rda-message[role='alert']")
    message.get_by_text("Turning radius [m]: must be between 0 and 500 m, got 1e+300", exact=False).wait_for(
        timeout=60_000)
    expect(message).to_be_in_viewport()
    assert box.input_value() == "1e+300"                        # shown as typed, not clipped to a bound
    assert page.evaluate(PIPE_JS) == pipe                       # the run and its pipe are kept
    box.fill("7.5")
    box.press("Enter")
    message.wait_for(state="hidden", timeout=60_000)
    page.wait_for_function(f"([old]) => {{ const n = ({PIPE_JS})(); return n.length !== old.length"
                           " || n.some((v, i) => v !== old[i]) }", arg=[pipe], timeout=60_000)
