"""A session Bokeh re-creates when its websocket connects loads nothing from the internet.

Bokeh discards a session that no browser has connected to for ``--unused-session-lifetime``; a page
whose websocket arrives later (a loaded server with a classroom's pages opening at once) gets a new
session built from its token, without the HTML render where Panel points its stylesheets at this
server.  Before :func:`rda_app.theme.serve_panel_assets_locally` every Panel stylesheet of such a
session came from ``cdn.holoviz.org``.

The path is forced, not raced: the browser's request for BokehJS (which opens the websocket) is held
until the server's log says the page's session was discarded (a lifetime of 1 ms), so its websocket
always re-creates the session.
"""

import os
import re
import time

import pytest
from conftest import Checked
from serving import Server, free_port, quick_start_argv, server_tracebacks
from waiting import EVENT_TIMEOUT_MS, settle

pytestmark = pytest.mark.browser

DISCARDED = "Discarding session"
#: every stylesheet URL of the page's document (Bokeh ImportedStyleSheet models), resolved against the page
STYLESHEETS_JS = """() => [...Bokeh.documents[0]._all_models.values()]
  .filter((m) => m.constructor.__name__ === "ImportedStyleSheet")
  .map((m) => new URL(m.url, document.baseURI).href)"""


@pytest.fixture(scope="module")
def hasty_server():
    """The quick-start server, discarding a session 1 ms after nobody is connected to it."""
    port = free_port()
    argv = quick_start_argv() + ["--port", str(port), "--unused-session-lifetime", "1",
                                 "--check-unused-sessions", "50", "--log-level", "debug"]
    srv = Server(argv, port, log_name=f"panel-hasty-{os.getpid()}.log")
    try:
        srv.wait_http("rda-static/css/rda.css", timeout=EVENT_TIMEOUT_MS / 1000)
        yield srv
    finally:
        srv.stop()
    problems = server_tracebacks(srv.log_path.read_text(encoding="utf-8", errors="replace"))
    assert not problems, problems[0][:3000]
    srv.log_path.unlink()


def _wait_for_log(server, text, timeout_s=EVENT_TIMEOUT_MS / 1000):
    deadline = time.monotonic() + timeout_s     # a bound against a hang; the wait is for the log line
    while text not in server.log():
        assert time.monotonic() < deadline, f"no {text!r} in the server log in {timeout_s} s"
        time.sleep(0.05)


def test_a_session_recreated_by_its_websocket_loads_only_from_this_server(hasty_server, browser):
    def hold_until_discarded(route):
        _wait_for_log(hasty_server, DISCARDED)
        route.continue_()

    context = browser.new_context()
    context.set_default_timeout(EVENT_TIMEOUT_MS)
    try:
        context.route(re.compile(r"/static/js/bokeh\.min\.js"), hold_until_discarded)
        checked = Checked(context.new_page())
        page = checked.open(hasty_server.url + "app?page=simulate")   # its websocket re-creates the session
        page.get_by_role("button", name="Run", exact=True).wait_for()
        settle(page)
        sheets = page.evaluate(STYLESHEETS_JS)
    finally:
        context.close()
    assert hasty_server.log().count("ServerConnection created") == 1
    assert sheets, "the page has no Panel stylesheets: the check below would prove nothing"
    outside = [s for s in sheets if not s.startswith(hasty_server.url)]
    assert not outside, f"stylesheets not from this server: {outside[:5]}"
    assert not checked.errors, "\n".join(checked.errors)
