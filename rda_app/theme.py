"""Look and feel: our static assets and the page template.

The assets live in the repository's ``static/`` folder, served by
``panel serve --static-dirs rda-static=static`` under ``rda-static/``.
URLs are relative so the app also works behind a path prefix.  Nothing is
loaded from the internet (the Bootstrap template ships its CSS with Panel;
fonts are the viewer's own, see ``static/css/rda.css``).
"""

import panel as pn
from panel.io.resources import LOCAL_DIST

#: URL prefix of the static folder (the name given to ``--static-dirs``).
STATIC_URL = "rda-static"
LOGO = f"{STATIC_URL}/img/rda-logo.svg"
FAVICON = f"{STATIC_URL}/img/favicon.svg"
CSS = f"{STATIC_URL}/css/rda.css"
HEADER_COLOR = "#0b3d5c"
ACCENT_COLOR = "#1b7fa6"
TITLE = "RDA: ROV Design and Analysis"


def serve_panel_assets_locally():
    """Make every Panel stylesheet of this session's document point at this server, never at Panel's CDN.

    Panel gives a component's stylesheets the CDN address (``cdn.holoviz.org``) unless the session's
    document has a ``dist_url`` template variable, and sets that variable only when it renders the
    session's HTML page.  Bokeh can also create a session when its websocket connects: a browser whose
    session was discarded as unused (``--unused-session-lifetime``) before its websocket arrived, as
    on a loaded server with many pages opening at once, gets a session built from its token, without
    that page render, and would load every stylesheet from the internet.  Setting the variable here,
    before any model exists, makes both paths serve Panel's own copies (``static/extensions/panel/``,
    relative to the app like Panel's own value).  Outside a server this does nothing.
    """
    doc = pn.state.curdoc
    if doc is None or doc.session_context is None:
        return
    rel_path = pn.state.rel_path
    doc.template_variables.setdefault("dist_url", f"{rel_path}/{LOCAL_DIST}" if rel_path else LOCAL_DIST)


def make_template(sidebar, main):
    """A new template for one session.

    Parameters
    ----------
    sidebar, main : list of panel objects

    Returns
    -------
    panel.template.BootstrapTemplate
    """
    template = pn.template.BootstrapTemplate(
        title=TITLE, logo=LOGO, favicon=FAVICON, header_background=HEADER_COLOR,
        sidebar=sidebar, main=main, sidebar_width=330)
    template.config.css_files.append(CSS)
    return template
