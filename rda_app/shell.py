"""The app shell: template, sidebar navigation, one page object per session.

The current page is the ``page`` query parameter (``?page=simulate``), kept in
sync with the browser's address bar, so a link opens a page directly.
"""

import panel as pn
import param

from rda_app import theme
from rda_app.components import panes
from rda_app.pages import PAGES, find


class AppShell(pn.viewable.Viewer):
    """Navigation state of one browser session."""

    page = param.String(default=PAGES[0].slug, doc="Slug of the page shown.")

    def __init__(self, **params):
        super().__init__(**params)
        self._pages = {}
        self.current = None
        self.nav = pn.widgets.RadioButtonGroup(
            label="Pages", options={p.title: p.slug for p in PAGES}, value=find(self.page).slug,
            orientation="vertical", color="primary", variant="outline",
            sizing_mode="stretch_width", css_classes=["rda-nav"])
        self.content = pn.Column(sizing_mode="stretch_width")
        self.nav.param.watch(lambda e: setattr(self, "page", e.new), "value")
        self.param.watch(self._show, "page")
        self._show()

    def page_object(self, slug):
        """The session's instance of a page (created on first visit)."""
        spec = find(slug)
        if spec.slug not in self._pages:
            page = spec.create()
            if "handoff" in page.param:
                page.param.watch(self._on_handoff, "handoff")
            self._pages[spec.slug] = page
        return self._pages[spec.slug]

    def _on_handoff(self, event):
        """A page asked to open a vehicle file ``(filename, text)`` on the Simulate page."""
        if event.new is None:
            return
        filename, text = event.new
        simulate = self.page_object("simulate")
        if simulate.picker.load_text(text, filename):
            self.page = "simulate"

    def _show(self, *_):
        spec = find(self.page)
        if spec.slug != self.page:  # unknown slug from a hand-typed URL
            self.page = spec.slug
            return
        self.nav.value = spec.slug
        self.current = self.page_object(spec.slug)
        self.content.objects = [self.current]

    def __panel__(self):
        return self.content


def requested_page():
    """The slug of the ``page`` query parameter of this session's URL ("" when none or no server)."""
    values = pn.state.session_args.get("page") or [b""]
    value = values[0]
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)


def build_app():
    """Build the whole app for one browser session.

    Only the page the address asks for is built (``?page=tuner`` never builds Simulate).

    Returns
    -------
    panel.template.BaseTemplate
    """
    theme.serve_panel_assets_locally()
    shell = AppShell(page=find(requested_page()).slug)
    if pn.state.location is not None:
        pn.state.location.sync(shell, {"page": "page"})
    footer = panes.HTML(
        '<p class="rda-footer">RDA re-creates the RDA toolbox of Chin, Lau, Low and Seet. '
        'See <i>About</i> for how to cite.</p>', sizing_mode="stretch_width")
    return theme.make_template(sidebar=[shell.nav, footer], main=[shell])
