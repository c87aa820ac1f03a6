"""Identification page in a real browser: a short sweep, the Bode plot updated, its points the core's.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py: the README's ``panel serve``, Debian's
chromium, fails on console errors).  Waits for events (the summary's ``data-runs``, data in the
browser's Bokeh source ``rda-ident-bode``), never fixed sleeps.
"""

import numpy as np
import pytest
from screenshots import at_widths, shot
from waiting import EVENT_TIMEOUT_MS

import rda_core as rda

pytestmark = pytest.mark.browser

SHORT = {".rda-ident-wmin": 0.1, ".rda-ident-wmax": 1.0, ".rda-ident-nw": 3, ".rda-ident-settle": 1,
         ".rda-ident-cycles": 2}


def column(page, col):
    return page.evaluate("(col) => { const s = Bokeh.documents[0].get_model_by_name('rda-ident-bode');"
                         " return s && s.data[col] ? Array.from(s.data[col]) : null }", col)


def enter(page, css, value):
    box = page.locator(f"{css} input").first
    box.fill(str(value))
    box.press("Enter")


def short_sweep(page, runs):
    for css, value in SHORT.items():
        enter(page, css, value)
    page.locator(".rda-ident-run button").first.click()
    page.locator(f".rda-ident-summary[data-runs='{runs}']").wait_for(timeout=180_000)
    page.wait_for_function("(n) => { const s = Bokeh.documents[0].get_model_by_name('rda-ident-bode');"
                           " return s && s.data.w && s.data.w.length === n }", arg=SHORT[".rda-ident-nw"],
                           timeout=EVENT_TIMEOUT_MS)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


@pytest.fixture
def ident(open_app):
    page = open_app("?page=identification")
    page.set_viewport_size({"width": 1440, "height": 1200})
    page.locator(".rda-ident-run button").first.wait_for(timeout=EVENT_TIMEOUT_MS)
    return page


def test_short_sweep_plots_the_cores_points_then_a_saturation_its_describing_function(ident):
    page = ident
    short_sweep(page, 1)
    fra = rda.identification.frequency_response(
        rda.vehicles.load("rrc_rov2"), input="c_T1", output="u", omega=np.logspace(-1, 0, 3), amplitude=5.0,
        settle_cycles=1, cycles=2, noise=0.0, seed=0)
    np.testing.assert_allclose(column(page, "w"), fra.omega, rtol=1e-12)
    measured = np.array(column(page, "re_m")) + 1j * np.array(column(page, "im_m"))
    np.testing.assert_allclose(measured, fra.response, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(column(page, "gm"), 20 * np.log10(np.abs(fra.response)), rtol=1e-9)
    assert page.locator(".bk-Canvas, canvas").count() > 0
    assert page.locator(".rda-ident-table").count() > 0
    at_widths(page, "identification")
    # a bad setting is named on the page and nothing runs
    enter(page, ".rda-ident-amplitude", 0)
    page.locator(".rda-ident-run button").first.click()
    page.locator(".rda-ident-error").get_by_text("Amplitude (input unit): must be > 0", exact=False).wait_for(
        timeout=EVENT_TIMEOUT_MS)
    assert page.locator(".rda-ident-summary[data-runs='1']").count() == 1
    # the amplitude back (5) and a saturation of 2: its describing function N(A) on the plot
    enter(page, ".rda-ident-amplitude", 5)
    page.get_by_text("Measurement, distortion, fit", exact=True).first.click()
    for css, value in {".rda-ident-sat": 2.0, ".rda-ident-repeats": 3, ".rda-ident-noise": 1e-4,
                       ".rda-ident-npoles": 1}.items():
        page.locator(f"{css} input").first.wait_for(timeout=EVENT_TIMEOUT_MS)
        enter(page, css, value)
    short_sweep(page, 2)
    N = rda.identification.saturation_df(5.0, 2.0)
    page.locator(".rda-ident-notes").get_by_text(f"N(A) = {N:.4g}", exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    # the second sweep's points in the browser (its notes can be drawn before its data, as in one fresh-clone run)
    page.wait_for_function("([db]) => { const s = Bokeh.documents[0].get_model_by_name('rda-ident-bode');"
                           " return s && s.data.gp && Math.abs(s.data.gp[0] - s.data.gl[0] - db) < 1e-6 }",
                           arg=[20 * float(np.log10(N))], timeout=EVENT_TIMEOUT_MS)
    np.testing.assert_allclose(column(page, "gp"), np.array(column(page, "gl")) + 20 * np.log10(N), atol=1e-9)
    assert np.all(np.array(column(page, "ghi")) > np.array(column(page, "gm")))
    assert np.all(np.isfinite(column(page, "gf")))
    shot(page, "identification-saturation-1440")


def residuals(page):
    return page.evaluate("() => { const s = Bokeh.documents[0].get_model_by_name('rda-ident-residuals');"
                         " return s && s.data.residual ? Array.from(s.data.residual) : null }")


def damping_fit(page, fits):
    page.locator(".rda-ident-damping-run button").first.click()
    page.locator(f".rda-ident-damping-summary[data-fits='{fits}']").wait_for(timeout=180_000)


def test_damping_fit_plots_the_cores_residuals_and_refuses_hostile_files(ident, tmp_path):
    page = ident
    page.locator(".bk-tab", has_text="Damping fit").first.click()
    damping_fit(page, 1)
    rov = rda.vehicles.load("rrc_rov2")
    fit = rda.identification.fit_damping(rda.identification.damping_runs(rov, "u"), dof="u")
    page.wait_for_function("(n) => { const s = Bokeh.documents[0].get_model_by_name('rda-ident-residuals');"
                           " return s && s.data.residual && s.data.residual.length === n }", arg=fit.n_windows,
                           timeout=EVENT_TIMEOUT_MS)
    np.testing.assert_allclose(residuals(page), fit.residuals, rtol=1e-9, atol=1e-12)
    at_widths(page, "identification-damping")
    for text in ("X_uu", "true value", "ci95 low"):
        page.locator(".rda-ident-damping-table").get_by_text(text, exact=True).first.wait_for(timeout=EVENT_TIMEOUT_MS)
    # a CSV with a script for a column name: a message naming the missing column, the script shown as text
    path = tmp_path / "hostile.csv"
    path.write_text("t [s],<img src=x onerror=alert(1)>,X [N]\n0,0,1\n0.1,0,1\n", encoding="utf-8")
    page.locator(".rda-ident-dsource select").first.select_option(label="Uploaded CSV log")
    page.locator(".rda-ident-upload input[type=file]").first.set_input_files(str(path))
    page.locator(".rda-ident-upload-status").get_by_text("hostile.csv", exact=False).wait_for(timeout=EVENT_TIMEOUT_MS)
    page.locator(".rda-ident-damping-run button").first.click()
    page.locator(".rda-ident-damping-error").get_by_text("no column 'u'", exact=False).wait_for(timeout=120_000)
    assert page.locator("img[src=x]").count() == 0
    assert page.locator(".rda-ident-damping-summary[data-fits='1']").count() == 1
    # a file above the limit is refused in the browser, nothing is sent
    big = tmp_path / "big.csv"
    big.write_text("t,u,X\n" + "0,0,0\n" * 60_000, encoding="utf-8")
    page.locator(".rda-ident-upload input[type=file]").first.set_input_files(str(big))
    page.locator(".rda-ident-upload-status").get_by_text("logged runs are limited to", exact=False).wait_for(
        timeout=EVENT_TIMEOUT_MS)
