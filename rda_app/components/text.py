"""User text on the page: always data, never markup.

Anything a user supplied (a vehicle file's name, description, provenance,
thruster names, a file name, the text of a rejected value quoted in an error
message, a component name typed in the designer) reaches the page only
through these helpers:

* :func:`esc` for text placed inside HTML we build (HTML panes, Bokeh Div);
* :class:`Message` for messages (errors, progress, notes): escaped text in an
  HTML pane with an alert look; no Markdown, no LaTeX, no math is rendered
  from it;
* :func:`tooltip_text` for the literal parts of Bokeh tooltip templates
  (they are HTML with ``@field`` / ``$var`` / ``{format}`` placeholders).

Plain widgets (Select options, TextInput values, widget labels) and Bokeh
titles and legends render text as text and need nothing.
"""

import html

import panel as pn
import param

from rda_app.components import panes

#: CSS of :class:`Message` (Bootstrap's alert colours, inside the pane's shadow root).
_MESSAGE_CSS = """
:host { width: 100%; }
.rda-message { border: 1px solid transparent; border-radius: 0.375rem; padding: 0.6rem 0.9rem;
               margin: 0; white-space: pre-wrap; overflow-wrap: anywhere; font-size: 0.92rem; }
.rda-message-danger { color: #842029; background: #f8d7da; border-color: #f5c2c7; }
.rda-message-warning { color: #664d03; background: #fff3cd; border-color: #ffecb5; }
.rda-message-info { color: #055160; background: #cff4fc; border-color: #b6effb; }
.rda-message-success { color: #0f5132; background: #d1e7dd; border-color: #badbcc; }
.rda-message-plain { padding: 0.2rem 0; }
"""

KINDS = ("danger", "warning", "info", "success", "plain")


def esc(value):
    """``value`` as HTML text: ``<``, ``>``, ``&`` and quotes escaped (None -> "")."""
    return "" if value is None else html.escape(str(value), quote=True)


def tooltip_text(value):
    """``value`` for the literal part of a Bokeh tooltip template (HTML, no placeholders)."""
    text = esc(value)
    for ch, entity in (("@", "&#64;"), ("$", "&#36;"), ("{", "&#123;"), ("}", "&#125;")):
        text = text.replace(ch, entity)
    return text


class Message(pn.viewable.Viewer):
    """A message shown as text, with an alert look.

    Attributes
    ----------
    text : str
        The message, exactly as given (shown escaped).
    kind : str
        ``"danger"``, ``"warning"``, ``"info"``, ``"success"`` or ``"plain"``.
    visible : bool
    """

    text = param.String(default="")
    kind = param.Selector(default="danger", objects=list(KINDS))
    visible = param.Boolean(default=False)
    shown = param.Integer(default=0, doc="Messages shown so far (``data-shown`` on the page, for tests).")

    def __init__(self, text="", kind="danger", css_classes=(), visible=None, **params):
        super().__init__(text=text or "", kind=kind,
                         visible=bool(text) if visible is None else visible, **params)
        self.pane = panes.HTML(self._html(), sizing_mode="stretch_width", visible=self.visible,
                                 css_classes=list(css_classes), stylesheets=[_MESSAGE_CSS], margin=(5, 5))

    def _html(self):
        role = ' role="alert"' if self.kind in ("danger", "warning") else ""
        return (f'<div class="rda-message rda-message-{self.kind}" data-shown="{self.shown}"{role}>'
                f'{esc(self.text)}</div>')

    @param.depends("text", "kind", "visible", "shown", watch=True)
    def _render(self):
        self.pane.object = self._html()
        self.pane.visible = self.visible

    def show(self, text, kind=None):
        """Show ``text`` (as text)."""
        self.param.update(text=str(text), kind=kind or self.kind, visible=True, shown=self.shown + 1)

    def clear(self):
        """Hide the message."""
        self.param.update(text="", visible=False)

    @property
    def object(self):
        """The message text (what a ``pn.pane.Alert`` would call its object)."""
        return self.text

    @property
    def alert_type(self):
        """The kind (what a ``pn.pane.Alert`` would call its alert_type)."""
        return self.kind

    def __panel__(self):
        return self.pane
