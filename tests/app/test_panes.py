"""rda_app.components.panes: a text pane's update changes its content, never its stylesheets.

The panes are drawn in the app's own template (the Bootstrap design), as in a session.
Panel's own HTML pane is drawn beside them: its first update adds the design's stylesheets (the
reason for these panes); if a Panel release stops doing so, that assertion fails and the panes can go.
"""

import panel as pn
import pytest
from bokeh.document import Document

from rda_app import theme
from rda_app.components import panes


def _model(pane):
    """The pane's one Bokeh model (the template files it under more than one root)."""
    model, = {id(m): m for m, _parent in pane._models.values()}.values()
    return model


def _sheets(pane):
    return [getattr(s, "url", s) for s in _model(pane).stylesheets]


@pytest.fixture
def drawn():
    """``drawn(*panes)``: the panes laid out in the app's template, in a new document."""
    def _draw(*objects):
        theme.make_template(sidebar=[], main=[pn.Column(*objects)]).server_doc(Document())
        return objects
    return _draw


@pytest.mark.parametrize("make, new", [
    (lambda: panes.HTML("<p>old</p>", stylesheets=[":host { color: red; }"]), "<p>new & <b>bold</b></p>"),
    (lambda: panes.Markdown("old"), "*new*"),
    (lambda: panes.Alert("old", alert_type="info"), "new"),
    (lambda: panes.LaTeX(r"$x$"), r"$y^2$"),
])
def test_an_update_changes_the_content_and_keeps_the_stylesheets(drawn, make, new):
    pane, = drawn(make())
    before = _sheets(pane)
    text = _model(pane).text
    pane.object = new
    assert _model(pane).text != text
    assert _sheets(pane) == before


def test_panels_own_html_pane_takes_the_designs_stylesheets_on_its_first_update(drawn):
    ours, plain = drawn(panes.HTML("<p>old</p>"), pn.pane.HTML("<p>old</p>"))
    before = _sheets(plain)
    assert _sheets(ours) == before
    ours.object = plain.object = "<p>new</p>"
    added = [s for s in _sheets(plain) if s not in before]
    assert any("bootstrap.min.css" in str(s) for s in added), added
    assert _sheets(ours) == before


def test_a_stylesheets_change_is_still_sent():
    """A change of the ``stylesheets`` parameter takes Panel's path for parameter changes (not an update
    of the content), which still sends it."""
    css = ".x { color: blue; }"
    for pane in (panes.HTML("<p>text</p>"), pn.pane.HTML("<p>text</p>")):
        assert css in pane._process_param_change({"stylesheets": [css]})["stylesheets"]


def test_bare_objects_are_still_wrapped_by_panels_own_panes():
    assert type(pn.panel("some *text*")) is pn.pane.Markdown
    assert type(pn.panel("<p>x</p>")) in (pn.pane.Markdown, pn.pane.HTML)


def test_streaming_is_refused_by_name():
    with pytest.raises(ValueError, match="enable_streaming"):
        panes.HTML("x", enable_streaming=True)
