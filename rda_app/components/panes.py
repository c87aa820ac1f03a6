"""Panel's text panes, with updates that change the content only.

In Panel 1.9 a text pane (``HTML``, ``Markdown``, ``Alert``, ``DataFrame``, ``LaTeX``) that gets
new content re-sends all of its properties, and its stylesheets are then asked of the template's
design as for a pane that stands alone: the first update adds the design's whole Bootstrap 5
stylesheet (``bootstrap.min.css``, 220 kB) and two theme sheets to the pane's shadow root.  In
the browser that is a stylesheet change, and BokehJS answers any layout-relevant change of a model
by laying out again the whole root it belongs to, every figure of the page included; the pane's
text also takes Bootstrap's look only from its first update on.

The panes here send their new content and keep the stylesheets they were drawn with.  A change
of the ``stylesheets`` parameter itself still reaches the page: it is not an update of the
content.  Measured on this project's 2-core machine (2026-12-24, headless Chromium against
``panel serve``, four sessions each): a Simulate Run (RRC ROV II, closed loop) cost 1.59 s of the
browser's CPU before and 1.19 s with these panes; a change of the Thrusters page's drive,
15 layouts of the page and 2.9 s before, 12 layouts and 2.4 s with them.

Streaming (``enable_streaming``) is not offered: the app never streams text into a pane.  The
panes are never chosen by ``pn.panel(obj)``: they are made by name where the app shows text.
"""

import panel as pn


class _ContentUpdates:
    """Mixin: an update of the content sends every property but the stylesheets."""

    #: never chosen by ``pn.panel(obj)``: Panel's own pane types keep wrapping bare objects
    priority = False

    def __init__(self, *args, **params):
        if params.get("enable_streaming"):
            raise ValueError("enable_streaming: not supported by rda_app's panes (their updates replace the text)")
        super().__init__(*args, **params)

    def _update(self, ref, model):
        properties = self._get_properties(model.document)
        properties.pop("stylesheets", None)
        model.update(**properties)


class HTML(_ContentUpdates, pn.pane.HTML):
    """:class:`panel.pane.HTML` whose updates keep its stylesheets."""


class Markdown(_ContentUpdates, pn.pane.Markdown):
    """:class:`panel.pane.Markdown` whose updates keep its stylesheets."""


class Alert(_ContentUpdates, pn.pane.Alert):
    """:class:`panel.pane.Alert` whose updates keep its stylesheets."""


class DataFrame(_ContentUpdates, pn.pane.DataFrame):
    """:class:`panel.pane.DataFrame` whose updates keep its stylesheets."""


class LaTeX(_ContentUpdates, pn.pane.LaTeX):
    """:class:`panel.pane.LaTeX` whose updates keep its stylesheets."""
