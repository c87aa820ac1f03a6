"""Screenshots of the pages for people to look at (``test-artifacts/``), taken when ``RDA_SCREENSHOTS=1``.

A picture asserts nothing, and it is not free: the app's template scrolls inside its main
area, so a whole-page picture needs the window made as tall as the content and then put back,
and BokehJS lays the page out again at each size.  Measured on this project's 2-core machine
(2026-12-24, ``pytest tests/ui/test_layout.py``): 81.5 s with its 51 pictures, 60.6 s without.
So a plain test run takes none; ``RDA_SCREENSHOTS=1 .venv/bin/python -m pytest -m browser``
takes all of them (look at them before calling a page done), and the layout test takes the
pictures of a view that fails its measurement in any run (:func:`full_page` with ``force``).

When pictures are off, every helper here still waits for the page to settle
(:func:`waiting.settle`), so a test behaves the same either way.
"""

import os

from serving import ARTIFACTS
from waiting import settle

#: take the pictures (``RDA_SCREENSHOTS=1``)
ENABLED = os.environ.get("RDA_SCREENSHOTS", "") == "1"
#: the widths the pages are looked at [px]
WIDTHS = (1280, 1440, 1920)


def full_page(page, path, force=False):
    """The whole page to ``path`` (a tall window for the picture, then the window as it was)."""
    settle(page)
    if not (ENABLED or force):
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    size = page.viewport_size
    height = page.evaluate("() => Math.max(...[...document.querySelectorAll('*')].map(e => e.scrollHeight), 0)")
    page.set_viewport_size({"width": size["width"], "height": max(size["height"], height + 80)})
    settle(page)
    page.screenshot(path=str(path))
    page.set_viewport_size(size)


def shot(page, name):
    """The whole page to ``test-artifacts/<name>.png``."""
    full_page(page, ARTIFACTS / f"{name}.png")


def at_widths(page, name, height=1200):
    """The whole page at each of :data:`WIDTHS` to ``test-artifacts/<name>-<width>.png`` (the window
    is resized, not reloaded), then the window as it was."""
    if not ENABLED:
        settle(page)
        return
    size = page.viewport_size
    for width in WIDTHS:
        page.set_viewport_size({"width": width, "height": height})
        shot(page, f"{name}-{width}")
    page.set_viewport_size(size)
    settle(page)
