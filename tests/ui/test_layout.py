"""Every page fits at 1280x800, 1440x900 and 1920x1080: no overlap, no horizontal overflow, nothing clipped.

Each page is opened once and its window resized to the three sizes.

On every page of ``rda_app.pages.PAGES`` and each window size, the boxes of the
visible widgets (inputs, selects, buttons, sliders, labels), tables, plots,
headings and messages are measured in the browser (``page.evaluate`` over the
document, through the widgets' shadow roots, ``layout_probe.js``) and the test
fails on

* two of them overlapping (neither inside the other),
* one reaching beyond the window or clipped by an ancestor that hides overflow
  (horizontally; vertically up to the page's own scroll container),
* an element that scrolls horizontally (content wider than its box), except the
  designer's component grid, an interactive table whose columns scroll by design.

A view that fails is photographed at every size in test-artifacts/layout/ (every view, with
``RDA_SCREENSHOTS=1``: see screenshots.py).
"""

import pathlib

import pytest
from screenshots import ENABLED as PICTURES
from screenshots import full_page
from serving import ARTIFACTS
from waiting import EVENT_TIMEOUT_MS, open_tab, settle

from rda_app.pages import PAGES

pytestmark = pytest.mark.browser

SIZES = ((1280, 800), (1440, 900), (1920, 1080))
PROBE = (pathlib.Path(__file__).with_name("layout_probe.js")).read_text(encoding="utf-8")
#: what to press so that the page shows results, and what shows that it has
ACTIONS = {"simulate": ("Paper example", "Run"), "analysis": ("Analyse",), "sweeps": ("Run sweep",),
           "pipeline": ("Run tracking",)}
#: options to choose (in the select offering them) so that the page shows what is hidden by default
CHOICES = {"pilot": ("Waypoints (table below)",)}
READY = {"simulate": ".rda-run-summary[data-runs='1']", "analysis": ".rda-analysis-summary[data-runs='1']",
         "designer": ".rda-design-results", "tuner": ".rda-tuner-summary", "about": "h1, h2, h3",
         "sweeps": ".rda-sweeps-summary[data-runs='1']", "pilot": ".rda-pilot-waypoints:visible",
         "thrusters": ".rda-thr-status[data-runs='1']", "pipeline": ".rda-pipeline-summary[data-runs='1']"}


def _tab(title, shown=None):
    """A view: the tab ``title`` opened (and ``shown`` attached, when given)."""
    def open_view(page):
        open_tab(page, title)
        if shown:
            page.locator(shown).first.wait_for(state="attached", timeout=EVENT_TIMEOUT_MS)
            settle(page)
    return title, open_view


def _option(title, css, shown):
    """A view: the button ``title`` of the button group ``css`` pressed, until ``shown`` is visible."""
    def open_view(page):
        page.locator(css).get_by_text(title, exact=True).click()
        page.locator(shown).first.wait_for(timeout=EVENT_TIMEOUT_MS)
        settle(page)
    return title, open_view


#: further views of a page to measure too: tabs (a dynamic tab is rendered only when shown), options
VIEWS = {"analysis": (_tab("Frequency response"), _tab("Coupling")), "tuner": (_tab("Robustness"),),
         "thrusters": (_tab("Steady thrust"),
                       _tab("Thrust tracking", "table.rda-thr-tracking tr[data-mode='combined']")),
         "pipeline": (_option("Waypoints", ".rda-pipeline-kind", ".rda-pipeline-waypoints"),)}
#: elements allowed to scroll horizontally (the designer's component grid: its columns scroll by design)
SCROLLS = ("tabulator-tableholder in .rda-designer-table",)


#: known problems on pages owned elsewhere, slug -> reason (reported, not hidden: the test still runs)
KNOWN = {}


def _cases():
    for slug in (p.slug for p in PAGES):
        marks = [pytest.mark.xfail(reason=KNOWN[slug], strict=False)] if slug in KNOWN else []
        yield pytest.param(slug, marks=marks, id=slug)


@pytest.mark.parametrize("slug", list(_cases()))
def test_page_fits(open_app, slug):
    """The page is opened at the smallest size, shows its results, then each tab is measured at every size.

    The window is resized rather than the page reloaded for each size: the layout is responsive (it is
    laid out again on every resize, which is what a user who widens the window sees), and the page's
    work (a run, an analysis) is done once instead of three times.
    """
    width, height = SIZES[0]
    page = open_app(f"?page={slug}")
    page.set_viewport_size({"width": width, "height": height})
    for button in ACTIONS.get(slug, ()):
        settle(page)
        page.get_by_role("button", name=button, exact=True).click()
    for option in CHOICES.get(slug, ()):
        settle(page)
        page.locator("select").filter(has_text=option).select_option(label=option)
    if slug in READY:
        page.locator(READY[slug]).first.wait_for(state="attached", timeout=EVENT_TIMEOUT_MS)
    problems = []
    for k, (view, open_view) in enumerate(((None, None),) + VIEWS.get(slug, ())):
        if open_view is not None:
            open_view(page)
        # every other view measures from the largest size down: the window is already at its first size
        for width, height in (SIZES if k % 2 == 0 else SIZES[::-1]):
            page.set_viewport_size({"width": width, "height": height})
            settle(page)
            out = page.evaluate(PROBE)
            where = f"{slug}{'' if view is None else ' / ' + view} at {width}x{height}"
            assert out["count"] > 0, f"{where}: nothing measured"
            found = [f"{where}: {p}" for p in out["problems"] if not any(s in p for s in SCROLLS)]
            name = slug if view is None else f"{slug}-{view.split()[0].lower()}"
            if PICTURES or found:   # the page has just settled for the measurement: no second wait without a picture
                full_page(page, ARTIFACTS / "layout" / f"{name}-{width}x{height}.png", force=True)
            problems += found
    assert not problems, "\n".join(problems)
