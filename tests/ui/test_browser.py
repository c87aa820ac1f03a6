"""The app in a real browser: pages, the paper example, CSV, bad input, sessions, cancel."""

import csv
import io
import time

import pytest
from screenshots import shot
from waiting import EVENT_TIMEOUT_MS, settle

import rda_core as rda

pytestmark = pytest.mark.browser

SOURCE_JS = "() => { const d = Bokeh.documents[0]; return d ? d.get_model_by_name('rda-results') : null }"


def source_data(page, columns=("t", "x", "z")):
    """Columns of the results' ColumnDataSource, read from BokehJS."""
    return page.evaluate(
        "([cols]) => { const s = Bokeh.documents[0].get_model_by_name('rda-results');"
        " if (s === null) return null; const out = {};"
        " for (const c of cols) { const v = s.data[c]; out[c] = v === undefined ? null : Array.from(v) }"
        " return out }", [list(columns)])


def wait_rows(page, n, timeout=EVENT_TIMEOUT_MS):
    page.wait_for_function(
        "(n) => { const d = Bokeh.documents[0]; const s = d && d.get_model_by_name('rda-results');"
        " return s !== null && s.data.t !== undefined && s.data.t.length === n }", arg=n, timeout=timeout)


def wait_run(page, runs, timeout=EVENT_TIMEOUT_MS):
    page.locator(f".rda-run-summary[data-runs='{runs}']").wait_for(timeout=timeout)


def click(page, name):
    page.get_by_role("button", name=name, exact=True).click()


def fill(page, label, value):
    box = page.get_by_label(label, exact=True)
    box.fill(str(value))
    box.press("Enter")


def paper_result():
    return rda.simulate(rda.vehicles.load("rrc_rov2"), 100.0, controller=rda.control.PID.paper(),
                        setpoint=[0.5, 0, 1, 0, 0, 0], method=rda.DEFAULT_METHOD, rtol=1e-3)


def test_pages_navigation_and_screenshots(open_app, app_server):
    """The navigation lists every page, Simulate first; a button and a link open a page; assets are local.

    Every navigation button opens its page in tests/app/test_shell.py; every page is opened and
    measured at three sizes in test_layout.py.
    """
    page = open_app()
    page.get_by_role("button", name="Run", exact=True).wait_for()
    page.wait_for_function(SOURCE_JS)  # the empty figures are drawn after load
    settle(page)
    shot(page, "page-simulate")
    nav = page.locator(".rda-nav")
    from rda_app.pages import PAGES
    titles = [t for t in nav.get_by_role("button").all_inner_texts()]
    assert titles == [spec.title for spec in PAGES] and titles[0] == "Simulate"
    nav.get_by_role("button", name="About", exact=True).click()
    page.wait_for_url("**/app?page=about", timeout=EVENT_TIMEOUT_MS)
    page.get_by_text("Software for modelling and simulation of a remotely-operated vehicle (ROV)").wait_for()
    # a link opens a page directly
    direct = open_app("?page=about")
    direct.get_by_text("How to cite", exact=True).wait_for()
    assert "page=about" in direct.url
    # the app's own assets, served locally
    assert page.evaluate("() => [...document.querySelectorAll('link[rel=stylesheet]')]"
                         ".some(l => l.href.includes('rda-static/css/rda.css'))")


def test_paper_preset_run_plots_csv_then_a_bad_file_and_a_bad_field(open_app, perf, tmp_path):
    page = open_app()
    page.wait_for_function(SOURCE_JS)
    before = source_data(page)
    click(page, "Paper example")
    page.get_by_text("z overshoots to about 1.68 m").wait_for()
    settle(page)  # the closed-loop figures are drawn
    t0 = time.perf_counter()
    click(page, "Run")
    wait_rows(page, 1001)
    perf["click Run (paper preset) -> plots updated"] = time.perf_counter() - t0
    wait_run(page, 1)
    shot(page, "simulate-paper-example")
    res = paper_result()
    after = source_data(page, ("t", "x", "z", "theta", "c_T3", "F_T3"))
    assert after != before
    assert after["z"] == res["z"].tolist() and after["x"] == res["x"].tolist()
    assert after["F_T3"] == res["F_T3"].tolist()
    assert max(after["z"]) == pytest.approx(1.68, abs=0.01)
    # a second run of the same settings: plots update with the same data
    t0 = time.perf_counter()
    click(page, "Run")
    wait_run(page, 2)
    perf["click Run again (paper preset) -> run summary shown"] = time.perf_counter() - t0
    # CSV: the same columns and bit-identical values as rda.simulate
    download_button = page.get_by_role("button", name="Download CSV")
    page.wait_for_function("() => true")
    page.locator(".rda-download").locator("button, a").first.wait_for()
    with page.expect_download(timeout=EVENT_TIMEOUT_MS) as info:
        download_button.click()
    path = tmp_path / "run.csv"
    info.value.save_as(path)
    text = path.read_text(encoding="utf-8")
    expected = res.to_csv()
    header = next(csv.reader(io.StringIO(text)))
    assert header == [f"{n} [{u}]" for n, u, _ in res.columns()]
    last = list(csv.reader(io.StringIO(text)))[-1]
    assert [float(v) for v in last] == [float(a[-1]) for _, _, a in res.columns()]
    assert text == expected
    # a bad vehicle file: the loader's key and reason, the vehicle and the results stay
    shown = source_data(page, ("t", "x", "z"))
    bad = rda.vehicles.builtin_path("rrc_rov2").read_text(encoding="utf-8").replace("mass = 113.2", "mass = -1")
    bad_path = tmp_path / "bad_rov.toml"
    bad_path.write_text(bad, encoding="utf-8")
    page.locator("input[type=file]").set_input_files(str(bad_path))
    alert = page.locator(".rda-upload-error")
    alert.get_by_text("rigid_body.mass").wait_for(timeout=EVENT_TIMEOUT_MS)
    alert.get_by_text("must be > 0").wait_for()
    shot(page, "simulate-bad-upload")
    # a bad field: named in the message, the results stay
    fill(page, "Duration [s]", "0")
    click(page, "Run")
    page.locator(".rda-run-error").get_by_text("Duration").wait_for(timeout=EVENT_TIMEOUT_MS)
    assert "Traceback" not in page.content()
    assert source_data(page, ("t", "x", "z")) == shown


def test_sessions_do_not_share_state_and_cancel_keeps_both_live(open_app, perf):
    a = open_app()
    b = open_app()
    click(a, "Paper example")
    a.get_by_text("z overshoots to about 1.68 m").wait_for()
    click(a, "Run")
    wait_run(a, 1)
    wait_rows(a, 1001)
    fill(a, "rtol", "0.0001")
    settle(a)
    settle(b)
    assert b.get_by_label("Duration [s]", exact=True).input_value() == "60"
    assert b.get_by_label("rtol", exact=True).input_value() in ("0.001", "1e-3")
    assert b.locator(".rda-run-summary").count() == 0
    assert b.get_by_text("z overshoots to about 1.68 m").is_hidden()
    b_rows = b.evaluate("() => Bokeh.documents[0].get_model_by_name('rda-results').data.t.length")
    assert b_rows == 1  # still the empty figures
    # a long run in A (cancelled below) while B runs: both pages stay live
    a.get_by_label("Solver", exact=True).select_option("RK4")
    fill(a, "Duration [s]", "3000")  # about 30 s of work
    settle(a)
    click(a, "Run")
    a.get_by_role("button", name="Cancel").wait_for()
    a.wait_for_function("() => !document.querySelector('body') || true")
    a.locator(".rda-status").get_by_text("Running").wait_for()
    # the other session runs while A computes
    t0 = time.perf_counter()
    click(b, "Run")
    wait_run(b, 1, timeout=EVENT_TIMEOUT_MS)
    perf["other session's run while a long run is in progress"] = time.perf_counter() - t0
    # A's page is live: cancel its run
    click(a, "Cancel")
    a.locator(".rda-run-error").get_by_text("Cancelled").wait_for(timeout=EVENT_TIMEOUT_MS)
    assert a.get_by_role("button", name="Run", exact=True).is_enabled()
