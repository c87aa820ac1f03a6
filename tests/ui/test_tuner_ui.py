"""Controller tuner in a real browser: gain entry and slider -> plot data; auto-tune run and cancel;
the Robustness tab's Monte Carlo.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py: the README's ``panel serve`` on a free
port, Debian's chromium, fails on console errors).  Timings are printed and recorded in
test-artifacts/perf.txt, never asserted.
"""

import time

import pytest
from playwright.sync_api import expect
from screenshots import shot
from test_browser import click, fill
from waiting import settle

import rda_core as rda

pytestmark = pytest.mark.browser

PAPER = [0.5, 0, 1, 0, 0, 0]


def data(page, name="rda-tuner-response", columns=("t", "z")):
    return page.evaluate(
        "([name, cols]) => { const s = Bokeh.documents[0].get_model_by_name(name);"
        " if (s === null) return null; const out = {};"
        " for (const c of cols) { const v = s.data[c]; out[c] = v === undefined ? null : Array.from(v) }"
        " return out }", [name, list(columns)])


def wait_z_changed(page, before, timeout=30_000):
    """Wait until the response source's z column differs from ``before`` (a list), then two frames."""
    page.wait_for_function(
        "(before) => { const d = Bokeh.documents[0]; const s = d && d.get_model_by_name('rda-tuner-response');"
        " if (!s || !s.data.z || s.data.z.length === 0) return false; const z = s.data.z;"
        " if (z.length !== before.length) return true;"
        " for (let i = 0; i < z.length; i += 10) { if (z[i] !== before[i]) return true } return false }",
        arg=before, timeout=timeout)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def runs(page):
    return int(page.locator(".rda-tuner-summary").get_attribute("data-runs"))


def wait_runs(page, n, timeout=30_000):
    page.locator(f".rda-tuner-summary[data-runs='{n}']").wait_for(timeout=timeout)


@pytest.fixture
def tuner(open_app):
    page = open_app("?page=tuner")
    page.set_viewport_size({"width": 1600, "height": 1400})
    page.locator(".rda-tuner-summary").wait_for(timeout=90_000)
    page.wait_for_function("() => { const d = Bokeh.documents[0];"
                           " const s = d && d.get_model_by_name('rda-tuner-response');"
                           " return s && s.data.t.length > 0 }", timeout=60_000)
    click(page, "Paper preset")
    page.get_by_text("Heave overshoots by about 68 %").wait_for(timeout=30_000)
    page.wait_for_function("() => { const s = Bokeh.documents[0].get_model_by_name('rda-tuner-response');"
                           " return Math.max(...s.data.z) > 1.6 }", timeout=30_000)
    return page


NEXT_FRAMES = ("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => "
               "requestAnimationFrame(r))))")
LISTEN_JS = """() => { const s = Bokeh.documents[0].get_model_by_name('rda-tuner-response');
  if (window.__listening) return; window.__listening = true;
  s.properties.data.change.connect(() => { if (window.__data !== null) return; window.__data = performance.now();
    requestAnimationFrame(() => requestAnimationFrame(() => { window.__drawn = performance.now() })) }) }"""


def timed_entry(page, selector, value):
    """Type ``value`` + Enter; return (ms to new data in the browser, ms to the plots drawn) from JS clocks."""
    entry = page.locator(selector).first
    entry.fill(str(value))
    page.evaluate("() => { window.__data = null; window.__drawn = null; window.__t0 = performance.now() }")
    entry.press("Enter")
    page.wait_for_function("() => window.__drawn !== null", timeout=30_000)
    return page.evaluate("() => [window.__data - window.__t0, window.__drawn - window.__t0]")


def test_robustness_tab_then_gain_entry_and_slider_change_the_plot(tuner, perf, tmp_path):
    """The Robustness tab's Monte Carlo and worst case for the paper's gains, then (back on the Response tab)
    typed gains and a slider drag redraw the response (one tuner page for both: its load is the costly part)."""
    page = tuner
    shot(page, "tuner-paper-preset")
    page.locator(".bk-tab", has_text="Robustness").first.click()
    fill(page, "Samples", 30)
    t0 = time.perf_counter()
    click(page, "Run Monte Carlo")
    page.locator(".rda-tuner-mc-done[data-n='30']").wait_for(timeout=120_000)
    perf["tuner: Monte Carlo 30 samples x 100 s (worker) -> envelope shown"] = time.perf_counter() - t0
    page.get_by_text("pass rate 0.0 %", exact=False).wait_for()
    env = data(page, "rda-tuner-envelope", ("t", "z_min", "z_max", "z_nom"))
    assert len(env["t"]) == 201
    assert all(lo <= hi for lo, hi in zip(env["z_min"], env["z_max"]))
    click(page, "Worst case")
    page.locator(".rda-tuner-wc-done").wait_for(timeout=120_000)
    assert len(data(page, "rda-tuner-worst", ("t", "z_worst"))["z_worst"]) == 201
    shot(page, "tuner-robustness")
    page.locator(".bk-tab", has_text="Response").first.click()
    page.wait_for_function("() => { const s = Bokeh.documents[0].get_model_by_name('rda-tuner-response');"
                           " return s && s.data.t.length > 0 }")
    settle(page)
    page.evaluate(LISTEN_JS)
    n0 = runs(page)
    data_ms, drawn_ms, server = [], [], []
    for i, v in enumerate((12, 15, 25, 30, 20)):        # the last one is checked below
        d, r = timed_entry(page, ".rda-gain-Kp-z input", v)
        wait_runs(page, n0 + i + 1)
        data_ms.append(d)
        drawn_ms.append(r)
        server.append(float(page.locator(".rda-tuner-summary").get_attribute("data-ms")))
        settle(page)
    med = sorted(drawn_ms)[len(drawn_ms) // 2]
    perf["tuner: gain typed -> response data server-side (simulate + metrics), median of 5"] = \
        sorted(server)[2] / 1e3
    perf["tuner: gain typed -> new data in the browser, median of 5"] = sorted(data_ms)[2] / 1e3
    perf["tuner: gain typed -> plots redrawn in the browser, median of 5"] = med / 1e3
    perf["tuner: gain typed -> plots redrawn in the browser, worst of 5"] = max(drawn_ms) / 1e3
    print(f"\ngain typed: server-side {server} ms; data in browser {[round(x) for x in data_ms]} ms; "
          f"plots redrawn {[round(x) for x in drawn_ms]} ms")
    after = data(page, columns=("t", "z", "x"))
    pid = rda.control.PID(Kp=[11, 11, 20, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
    res = rda.simulate(rda.vehicles.load("rrc_rov2"), 100.0, controller=pid, setpoint=PAPER)
    after = data(page, columns=("t", "z", "x"))
    assert after["z"] == res["z"].tolist() and after["x"] == res["x"].tolist()
    # the shown run's CSV, made only when the download is clicked (a job in the session's warm worker)
    with page.expect_download(timeout=60_000) as info:
        page.get_by_role("button", name="Response (CSV)").click()
    path = tmp_path / "tuner.csv"
    info.value.save_as(path)
    assert path.read_text(encoding="utf-8") == res.to_csv()
    # pin it, then drag a slider: the response changes, the pinned copy stays
    click(page, "Pin run")
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('rda-tuner-pinned').data.z.length > 0")
    before = after["z"]
    handle = page.locator(".rda-gain-Kp-z .noUi-handle").first
    box = handle.bounding_box()
    t0 = time.perf_counter()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    for dx in (10, 20, 30, 40):
        page.mouse.move(box["x"] + box["width"] / 2 + dx, box["y"] + box["height"] / 2)
        page.evaluate(NEXT_FRAMES)  # one move per few drawn frames, as a hand would
    page.mouse.up()
    wait_z_changed(page, before)
    perf["tuner: slider drag (4 moves, ~0.3 s) started -> last plot redrawn"] = time.perf_counter() - t0
    pinned = data(page, "rda-tuner-pinned")["z"]
    assert pinned == before
    shot(page, "tuner-pinned")


def test_auto_tune_cancel_then_run_and_a_bad_gain_keeps_the_tuned_run(tuner, perf):
    page = tuner
    fill(page, "Max. evaluations", 5000)
    click(page, "Auto-tune")
    page.locator(".rda-tuner-tuning").wait_for(timeout=20_000)
    expect(page.locator(".rda-tuner-tune-progress progress")).not_to_have_attribute("value", "0", timeout=30_000)
    click(page, "Cancel")
    page.locator(".rda-tuner-tune-done[data-cancelled='1']").wait_for(timeout=30_000)
    assert page.locator(".rda-gain-Kp-z input").first.input_value() in ("9", "9.0", "9.00")
    # a short run: the tuned gains are loaded into the sliders and compared with the paper's
    before = data(page)["z"]
    fill(page, "Max. evaluations", 30)
    t0 = time.perf_counter()
    click(page, "Auto-tune")
    page.locator(".rda-tuner-tune-done[data-cancelled='0']").wait_for(timeout=120_000)
    perf["tuner: auto-tune, 30 evaluations (worker process) -> gains loaded"] = time.perf_counter() - t0
    wait_z_changed(page, before)
    page.get_by_text("paper → tuned", exact=False).wait_for(timeout=20_000)
    assert page.locator(".rda-gain-Kp-z input").first.input_value() not in ("9", "9.0", "9.00")
    shot(page, "tuner-auto-tuned")
    # a bad gain: refused by name, the tuned run stays on screen (one page for both: a tuner page load is the
    # costly part of these tests)
    before = data(page)["z"]
    entry = page.locator(".rda-gain-Kd-x input").first
    entry.fill("-1")
    entry.press("Enter")
    page.locator(".rda-tuner-error").get_by_text("Kd x [N s/m]: must be >= 0", exact=False).wait_for(timeout=20_000)
    assert "Traceback" not in page.content()
    assert data(page)["z"] == before
