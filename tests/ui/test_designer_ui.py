"""Vehicle designer in a real browser: edit a mass -> CG and inertia change; run the tether fit.

Uses the shared ``open_app`` fixture (tests/ui/conftest.py): the README's
``panel serve`` command on a free port, Debian's chromium, no console errors.
"""

import re

import pytest
from waiting import EVENT_TIMEOUT_MS

import rda_core.design as rd

pytestmark = pytest.mark.browser


@pytest.fixture
def designer(open_app):
    page = open_app("?page=designer")
    page.set_viewport_size({"width": 1600, "height": 1400})
    page.wait_for_selector(".rda-design-mass", timeout=EVENT_TIMEOUT_MS)
    return page


def _edit_cell(page, row, field, value):
    cell = page.locator(".tabulator-row").nth(row).locator(f'.tabulator-cell[tabulator-field="{field}"]')
    cell.click()
    editor = cell.locator("input")
    editor.fill(str(value))
    editor.press("Enter")


def test_edit_mass_changes_cg_and_inertia_and_an_invalid_edit_is_named(designer):
    cg0 = designer.inner_text(".rda-design-cg")
    inertia0 = designer.inner_text(".rda-design-inertia")
    _edit_cell(designer, 1, "mass", 40)                      # barrel port
    comps = list(rd.rrc_rov2_design().components)
    comps[1] = comps[1].replace(mass=40.0)
    expected = rd.calculate(rd.rrc_rov2_design().replace(components=tuple(comps)))
    expect = pytest.importorskip("playwright.sync_api").expect
    expect(designer.locator(".rda-design-mass")).to_have_text(f"{expected.mass.mass:.5g} kg", timeout=EVENT_TIMEOUT_MS)
    assert designer.inner_text(".rda-design-cg") != cg0
    assert designer.inner_text(".rda-design-inertia") != inertia0
    assert f"{expected.mass.inertia[0, 0]:.5g}" in designer.inner_text(".rda-design-inertia")
    # an invalid edit names the component and the field, and the last valid results stay
    _edit_cell(designer, 3, "length", 0)                     # float port
    expect(designer.locator(".rda-designer-error").last).to_contain_text(
        "component 'float port'.length: must be > 0", timeout=EVENT_TIMEOUT_MS)
    expect(designer.locator(".rda-design-mass")).to_have_text(f"{expected.mass.mass:.5g} kg")


def test_tether_fit(designer):
    designer.locator(".rda-tether-run button").click()
    result = designer.locator(".rda-tether-result")
    result.wait_for(timeout=EVENT_TIMEOUT_MS)
    solved = int(result.get_attribute("data-solved"))
    assert solved > 10
    assert re.search(r"R² \(horizontal\) = 0\.99\d+", result.inner_text())
    assert designer.locator(".rda-tether-equation .katex").count() > 0
