"""Real-browser tests: a real ``panel serve`` and Debian's Chromium through Playwright.

The tests drive Debian's ``chromium-headless-shell`` (the same Chromium release as Debian's
``chromium``, built for headless use, never downloaded) and fall back to ``chromium``; the
benchmarks time the full browser (:data:`CHROMIUM`).  Measured on this project's 2-core machine
(2026-12-23): loading the app, the paper example, a Run and a screenshot took 4.7 s of the headless
shell's CPU against 5.8 s of Chromium's, and the browser is most of the suite's CPU.  Every page
fails its test on a JavaScript console error or warning, an uncaught
exception, and any request that leaves localhost (the app must work offline).
"""

import os
import pathlib
import shutil

import pytest
from playwright.sync_api import expect
from serving import ARTIFACTS, Server, free_port, quick_start_argv, server_tracebacks
from waiting import EVENT_TIMEOUT_MS

#: the full browser (benchmarks)
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
#: the browser of the tests: the headless shell when installed (apt-get install chromium-headless-shell)
TEST_CHROMIUM = shutil.which("chromium-headless-shell") or CHROMIUM
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
WS_OPEN = "Websocket connection 0 is now open"
#: console message types that fail a test
CONSOLE_PROBLEMS = ("error", "warning", "assert")
PERF = {}

# Playwright waits for events (an element, a text, a console message); its own bounds (5 s for expect,
# 30 s for actions) are wall-clock guesses a loaded machine misses.  A wait that passes is not longer for this.
expect.set_options(timeout=EVENT_TIMEOUT_MS)


def pytest_collection_modifyitems(items):
    if not pathlib.Path(TEST_CHROMIUM).exists():
        skip = pytest.mark.skip(reason=f"no Chromium at {TEST_CHROMIUM} (apt-get install chromium-headless-shell)")
        for item in items:
            if "browser" in item.keywords:
                item.add_marker(skip)


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args):
    return {**browser_type_launch_args, "executable_path": TEST_CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args):
    return {**browser_context_args, "viewport": {"width": 1500, "height": 1000}, "accept_downloads": True}


@pytest.fixture(scope="session")
def perf():
    """Timings to report; written to test-artifacts/perf.txt at the end."""
    yield PERF
    if PERF:
        ARTIFACTS.mkdir(exist_ok=True)
        lines = [f"{k}: {v:.3f} s" for k, v in PERF.items()]
        (ARTIFACTS / "perf.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
        print("\nRDA app performance\n  " + "\n  ".join(lines))


@pytest.fixture(scope="session")
def app_server(browser, perf):
    """The app served with the README's command on a free port; stopped with its group.

    Also measures server start -> first page rendered (websocket open and the
    Simulate page's controls shown).  When it stops, any server-side traceback in its log
    fails the run; a clean log is deleted.
    """
    port = free_port()
    # a log of its own: other test runs on the machine (other developers) serve the app at the same time
    server = Server(quick_start_argv() + ["--port", str(port)], port, log_name=f"panel-serve-{os.getpid()}.log")
    try:
        context = browser.new_context()
        context.set_default_timeout(EVENT_TIMEOUT_MS)
        page = context.new_page()
        first = Checked(page)
        server.wait_http("rda-static/css/rda.css", timeout=EVENT_TIMEOUT_MS / 1000)
        perf["  server start -> server answering HTTP"] = _elapsed(server.started)
        with page.expect_console_message(lambda m: WS_OPEN in m.text, timeout=EVENT_TIMEOUT_MS):
            page.goto(server.url + "app")
        perf["  server start -> page loaded, websocket open"] = _elapsed(server.started)
        page.get_by_role("button", name="Run", exact=True).wait_for()
        perf["server start -> first page rendered"] = _elapsed(server.started)
        context.close()
        assert not first.errors, "\n".join(first.errors)
        yield server
    finally:
        server.stop()
    _fail_on_server_tracebacks(server.log_path)


def _fail_on_server_tracebacks(log):
    """No server-side traceback may hide behind a passing browser test.

    Checked when the session's server stops (an error of the last test using it), so it is
    reported by the worker that ran the browser tests also in a parallel run (``-n``).
    """
    problems = server_tracebacks(log.read_text(encoding="utf-8", errors="replace"))
    if problems:
        pytest.fail(f"server-side traceback in {log.relative_to(ARTIFACTS.parent)} (kept):\n" + problems[0][:3000],
                    pytrace=False)
    log.unlink()


def _elapsed(t0):
    import time
    return time.perf_counter() - t0


class Checked:
    """A page plus the problems seen on it (console errors, page errors, external requests)."""

    def __init__(self, page):
        self.page = page
        self.errors = []
        page.on("console", lambda m: self.errors.append(f"console {m.type}: {m.text}")
                if m.type in CONSOLE_PROBLEMS else None)
        page.on("pageerror", lambda exc: self.errors.append(f"page error: {exc}"))
        page.on("request", self._request)

    def _request(self, request):
        if not request.url.startswith(("http://localhost", "http://127.0.0.1", "ws://localhost",
                                       "ws://127.0.0.1", "data:", "blob:")):
            self.errors.append(f"external request: {request.url}")

    def open(self, url, timeout=EVENT_TIMEOUT_MS):
        with self.page.expect_console_message(lambda m: WS_OPEN in m.text, timeout=timeout):
            self.page.goto(url)
        return self.page


@pytest.fixture
def open_app(browser, app_server):
    """``open_app(query="")`` -> a new page in a new browser context (its own session)."""
    opened = []

    def _open(query=""):
        context = browser.new_context(viewport={"width": 1500, "height": 1000}, accept_downloads=True)
        context.set_default_timeout(EVENT_TIMEOUT_MS)
        checked = Checked(context.new_page())
        opened.append((context, checked))
        checked.open(app_server.url + "app" + query)
        return checked.page

    yield _open
    problems = [e for _, c in opened for e in c.errors]
    for context, _ in opened:
        context.close()
    assert not problems, "\n".join(problems)
