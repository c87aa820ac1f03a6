"""Every library vehicle in the browser: 60 s on the Simulate page, and its Analysis dashboard."""

import time

import pytest
from screenshots import shot
from test_browser import click, wait_run
from waiting import EVENT_TIMEOUT_MS, settle

import rda_core as rda
from rda_app.components.vehicle_picker import library_label

pytestmark = pytest.mark.browser

TITLES = rda.vehicles.titles()


def choose_vehicle(page, name):
    page.get_by_label("Vehicle", exact=True).select_option(label=library_label(name))


def test_every_vehicle_runs_60_s_on_simulate(open_app):
    page = open_app()
    page.get_by_role("button", name="Run", exact=True).wait_for()
    for k, name in enumerate(rda.vehicles.available(), start=1):
        choose_vehicle(page, name)
        settle(page)
        assert page.get_by_label("Duration [s]", exact=True).input_value() == "60"
        click(page, "Run")
        wait_run(page, k, timeout=120_000)
        summary = page.locator(f".rda-run-summary[data-runs='{k}']").inner_text()
        assert TITLES[name] in summary and "t = 60 s" in summary
        assert not page.locator(".rda-run-error").is_visible()


def test_analysis_dashboard_for_every_vehicle_and_report(open_app, perf, tmp_path):
    page = open_app("?page=analysis")
    page.get_by_role("button", name="Analyse", exact=True).wait_for()
    for k, name in enumerate(rda.vehicles.available(), start=1):
        choose_vehicle(page, name)
        settle(page)
        t0 = time.perf_counter()
        click(page, "Analyse")
        page.locator(f".rda-analysis-summary[data-runs='{k}']").wait_for(timeout=EVENT_TIMEOUT_MS)
        page.locator(".rda-explain").first.wait_for()
        if name == "rrc_rov2":
            perf["click Analyse (RRC ROV II + thrusters) -> dashboard shown"] = time.perf_counter() - t0
        assert not page.locator(".rda-analysis-error").is_visible()
        summary = page.locator(f".rda-analysis-summary[data-runs='{k}']").inner_text()
        n_states = rda.linearize(rda.build_plant(rda.vehicles.load(name))).sys.nstates
        assert summary.startswith(f"{n_states} states")
    shot(page, "analysis-dashboard")
    for tab, text in (("Frequency response", "Singular values of G(j omega)"), ("Coupling", "Gershgorin bands")):
        page.locator(".bk-tab", has_text=tab).click()
        page.get_by_text(text).first.wait_for(timeout=EVENT_TIMEOUT_MS)
        shot(page, "analysis-" + tab.split()[0].lower())
    button = page.get_by_role("button", name="Download HTML report")
    page.wait_for_function("() => true")
    page.locator(".rda-report").locator("button, a").first.wait_for()
    assert button.is_enabled()
    with page.expect_download(timeout=EVENT_TIMEOUT_MS) as info:
        button.click()
    path = tmp_path / "report.html"
    info.value.save_as(path)
    html = path.read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and "Singular values" in html
    assert "cdn.bokeh.org" not in html  # self-contained
