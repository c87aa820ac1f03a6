"""Waiting for the page, never for a fixed time.

:func:`settle` waits until the server is not busy (the template's busy
indicator, ``pn.state.busy``, stops spinning), BokehJS reports its document
idle and the boxes of the page's widgets, tables and plots have not moved for
a number of consecutive animation frames (the layout is done); :func:`wait_source_rows`
waits for a ColumnDataSource to hold a given number of rows.

Every wait here is for an event; its timeout (:data:`EVENT_TIMEOUT_MS`) only
turns a hang into a failure, so it is generous: the machine running the tests
may be shared and slow, and a passing wait never lasts longer for it.
"""

#: the bound of every wait for an event [ms] (also Playwright's default for the browser tests, tests/ui/conftest.py)
EVENT_TIMEOUT_MS = 120_000

SETTLE_JS = """
([frames]) => {
  const doc = window.Bokeh && Bokeh.documents && Bokeh.documents[0];
  if (!doc || !doc.is_idle) return false;
  const busy = doc.get_model_by_name("busy_indicator");
  if (busy && busy.css_classes.includes("spin")) { window.__rdaSettle = null; return false; }
  const boxes = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll("*")) {
      if (el.matches("input, select, textarea, button, table, canvas, h3, .bk-Figure, .rda-message")) {
        const r = el.getBoundingClientRect();
        boxes.push(`${r.left|0},${r.top|0},${r.width|0},${r.height|0}`);
      }
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  const sig = boxes.join(";");
  const st = window.__rdaSettle || (window.__rdaSettle = {sig: null, n: 0});
  if (sig === st.sig) { st.n += 1; } else { st.sig = sig; st.n = 0; }
  return st.n >= frames;
}
"""


def settle(page, frames=10, timeout=EVENT_TIMEOUT_MS):
    """Wait until the document is idle and the layout has not changed for ``frames`` frames."""
    page.evaluate("() => { window.__rdaSettle = null; }")
    page.wait_for_function(SETTLE_JS, arg=[frames], polling="raf", timeout=timeout)


def wait_source_rows(page, name, n=None, timeout=EVENT_TIMEOUT_MS):
    """Wait for the ColumnDataSource ``name`` to exist (and to hold ``n`` rows, when given)."""
    page.wait_for_function(
        "([name, n]) => { const d = window.Bokeh && Bokeh.documents[0]; const s = d && d.get_model_by_name(name);"
        " if (!s) return false; const t = Object.values(s.data)[0];"
        " return n === null || (t !== undefined && t.length === n) }", arg=[name, n], timeout=timeout)


SHOWN_JS = """
() => {
  const boxes = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll("*")) {
      if (el.matches(".bk-Figure, table")) {
        const r = el.getBoundingClientRect();
        if (r.width > 0 && getComputedStyle(el).visibility === "visible")
          boxes.push(`${r.left|0},${r.top|0},${r.width|0},${r.height|0}`);
      }
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  return boxes.join(";");
}
"""


def shown_items(page):
    """The boxes of the plots and tables shown, as one string."""
    return page.evaluate(SHOWN_JS)


def open_tab(page, title, timeout=EVENT_TIMEOUT_MS):
    """Click the tab ``title``, wait until the plots and tables shown have changed, then :func:`settle`."""
    before = shown_items(page)
    page.locator(".bk-tab", has_text=title).first.click()
    page.wait_for_function(f"([before]) => ({SHOWN_JS.strip()})() !== before", arg=[before], timeout=timeout)
    settle(page)
