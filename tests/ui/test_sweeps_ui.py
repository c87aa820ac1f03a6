"""The Sweeps page in a real browser: a Monte Carlo whose chunks reach the plots as they arrive, a
size refused with its reason, Cancel, and two tabs with their own sweeps.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py: fails on console errors).
"""

import pytest
from playwright.sync_api import expect
from screenshots import shot
from test_browser import click, fill
from waiting import EVENT_TIMEOUT_MS, settle

pytestmark = pytest.mark.browser


def summary(page):
    el = page.locator(".rda-sweeps-summary")
    return {k: int(el.get_attribute(f"data-{k}")) for k in ("n", "failed", "chunks", "runs")}


def source_len(page, name, column):
    return page.evaluate("([name, col]) => { const s = Bokeh.documents[0].get_model_by_name(name);"
                         " return s ? s.data[col].length : -1 }", [name, column])


@pytest.fixture
def sweeps(open_app):
    def _open():
        page = open_app("?page=sweeps")
        page.set_viewport_size({"width": 1440, "height": 1200})
        page.locator(".rda-sweeps-summary").wait_for(timeout=EVENT_TIMEOUT_MS)
        settle(page)
        return page
    return _open


#: records every state of the summary pane (its Bokeh model's ``text``) as it changes, in the browser:
#: on a loaded machine two chunks' patches can reach the page in one task, so a transient state
#: (one chunk shown) is seen here, not by polling the DOM
RECORD_SUMMARY_JS = r"""() => {
  const doc = Bokeh.documents[0];
  for (const m of doc._all_models.values()) {
    if (typeof m.text === "string" && m.text.includes("rda-sweeps-summary")) {
      const read = (k) => {
        const r = new RegExp("data-" + k + "=(?:\"|&quot;)(\\d+)").exec(m.text);
        return r ? Number(r[1]) : -1;
      };
      window.__rdaSummaries = [];
      m.properties.text.change.connect(() => window.__rdaSummaries.push([read("chunks"), read("runs")]));
      return true;
    }
  }
  return false;
}"""


def test_monte_carlo_plots_chunks_as_they_arrive(sweeps):
    page = sweeps()
    fill(page, "Samples", 600)
    fill(page, "Duration [s]", 30)
    fill(page, "Pass: overshoot <= [%]", 100)
    settle(page)
    assert page.evaluate(RECORD_SUMMARY_JS), "no summary pane model"
    click(page, "Run sweep")
    page.locator(".rda-sweeps-summary[data-runs='1']").wait_for(timeout=EVENT_TIMEOUT_MS)
    # partial results: the page showed chunks (fewer than all 3) while the sweep still ran, in order
    states = page.evaluate("() => window.__rdaSummaries")
    partial = [chunks for chunks, runs in states if runs == 0 and chunks > 0]
    assert partial and min(partial) < 3 and partial == sorted(partial), states
    s = summary(page)
    assert s["n"] == 600 and s["chunks"] == 3
    assert source_len(page, "rda-sweeps-failure", "n") == 3
    assert source_len(page, "rda-sweeps-histogram", "count") > 1
    expect(page.locator(".rda-sweeps-status")).to_have_attribute("data-state", "done")
    expect(page.locator(".rda-sweeps-summary")).to_contain_text("failure rate")
    shot(page, "sweeps-monte-carlo")


def test_a_huge_sweep_is_refused_two_tabs_keep_their_own_and_cancel_keeps_the_chunks(sweeps):
    one, two = sweeps(), sweeps()
    fill(one, "Samples", "1000000000000")
    settle(one)
    click(one, "Run sweep")
    expect(one.locator(".rda-sweeps-error")).to_contain_text("more than the 20,000")
    expect(one.locator(".rda-sweeps-status")).to_have_attribute("data-state", "idle")
    # the other tab runs a worst case meanwhile; the first tab's page is unchanged
    two.get_by_label("Sweep", exact=True).select_option(label="Worst case (corners)")
    settle(two)
    click(two, "Run sweep")
    two.locator(".rda-sweeps-summary[data-runs='1']").wait_for(timeout=EVENT_TIMEOUT_MS)
    assert summary(two)["n"] == 8 and summary(one)["n"] == 0
    shot(one, "sweeps-refused")
    # the first tab runs a long sweep and cancels it: the chunks that arrived stay
    fill(one, "Samples", 10000)
    fill(one, "Duration [s]", 100)
    settle(one)
    click(one, "Run sweep")
    one.locator(".rda-sweeps-summary:not([data-chunks='0'])").wait_for(timeout=EVENT_TIMEOUT_MS)
    click(one, "Cancel")
    expect(one.locator(".rda-sweeps-status")).to_have_attribute("data-state", "cancelled", timeout=EVENT_TIMEOUT_MS)
    n = summary(one)["n"]
    assert 0 < n < 10000
    expect(one.locator(".rda-sweeps-error")).to_contain_text("cancelled")
