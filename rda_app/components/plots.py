"""Linked Bokeh plots of a simulation result.

:func:`rda_app.results.plot_data` turns a :class:`rda_core.SimulationResult`
into plain columns (angles converted to degrees for display) and plot groups;
:class:`ResultPlots` draws them from one ColumnDataSource named
``"rda-results"``, every time plot sharing the same time axis.

Signal names can come from a vehicle file (thruster names), so they appear
only where Bokeh shows text as text (legends, tooltip labels); tooltip values
look their column up through the renderer's name (``@$name``) instead of
writing the name into the HTML template.  Every change to a Bokeh model
that is already on the page goes through
:func:`rda_app.document.with_document_lock`.
"""

import panel as pn
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

from rda_app.components import panes
from rda_app.components.text import tooltip_text
from rda_app.document import with_document_lock
from rda_app.results import plot_data  # noqa: F401 - re-exported for callers

SOURCE_NAME = "rda-results"
#: smallest y span a plot autoscales to, per display unit: a near-constant signal
#: (a DOF at rest, 1e-12 of numerical noise) is drawn flat, not blown up to its noise
MIN_SPAN = {"m": 0.02, "m/s": 0.01, "deg": 0.2, "deg/s": 0.2, "N": 0.1, "N m": 0.1, "rpm": 10.0, "-": 0.01}
DEFAULT_MIN_SPAN = 0.01


def min_span(units):
    """The minimum y span of a figure whose signals have ``units``."""
    return max(MIN_SPAN.get(u, DEFAULT_MIN_SPAN) for u in units) if units else DEFAULT_MIN_SPAN


def renamed_source(old, data):
    """A new ColumnDataSource holding ``data`` under ``old``'s name, which ``old`` gives up.

    For new figures: the figures still on the page keep ``old`` (they never look up a column
    their source lacks), and exactly one model keeps the name the browser finds it by.
    """
    name, old.name = old.name, None
    return ColumnDataSource(data=data, name=name)


def anchor_ranges(fig, x=0.0, y=0.0):
    """Give ``fig``'s data ranges a point to start from while its sources are still empty.

    A hidden renderer at ``(x, y)`` (hidden renderers count for a DataRange1d,
    ``only_visible`` is False): BokehJS then never meets an empty range ("could not
    set initial ranges") before the first results arrive; nothing is drawn.
    """
    fig.scatter([x], [y], size=0, alpha=0.0, visible=False, name="rda-range-anchor")
    return fig


def _time_figure(group, source, x_range):
    kwargs = {"x_range": x_range} if x_range is not None else {}
    fig = figure(title=group.title, height=220, sizing_mode="stretch_width", x_axis_label="t [s]",
                 y_axis_label=", ".join(sorted({f"[{s.unit}]" for s in group.signals})),
                 tools="pan,wheel_zoom,box_zoom,reset,save", **kwargs)
    fig.y_range.min_interval = min_span({s.unit for s in group.signals})
    for i, sig in enumerate(group.signals):
        r = fig.line("t", sig.key, source=source, color=Category10_10[i % 10], line_width=2,
                     line_dash="dashed" if sig.dashed else "solid", legend_label=sig.key, name=sig.key)
        fig.add_tools(HoverTool(renderers=[r], mode="vline",
                                tooltips=[("t", "@t{0.00} s"),
                                          (sig.key, f"@$name{{0.0000}} {tooltip_text(sig.unit)}")]))
    legend = fig.legend[0]
    legend.click_policy = "hide"
    legend.label_text_font_size = "9pt"
    legend.spacing = 0
    fig.add_layout(legend, "right")
    return fig


def _field(key):
    """``{key}`` for a tooltip field reference; only the fixed state names (x, y, z) come here."""
    if not key.isidentifier():
        raise ValueError(f"not a plain column name: {key!r}")
    return f"{{{key}}}"


def _xy_figure(group, source):
    (sx, sy) = group.signals[:2]
    fig = figure(title=group.title, height=300, sizing_mode="stretch_width", match_aspect=True,
                 x_axis_label=f"{sx.key} [{sx.unit}]", y_axis_label=f"{sy.key} [{sy.unit}]",
                 tools="pan,wheel_zoom,box_zoom,reset,save")
    r = fig.line(sx.key, sy.key, source=source, color="#1b7fa6", line_width=2)
    fig.add_tools(HoverTool(renderers=[r], tooltips=[
        ("t", "@t{0.00} s"), (sx.key, f"@{_field(sx.key)}{{0.000}} {tooltip_text(sx.unit)}"),
        (sy.key, f"@{_field(sy.key)}{{0.000}} {tooltip_text(sy.unit)}")]))
    if sy.key == "z":
        fig.y_range.flipped = True
    return fig


class ResultPlots(pn.viewable.Viewer):
    """The result figures; a figure is rebuilt only when its signals change.

    One ColumnDataSource (``name="rda-results"``) feeds every figure; a new
    run with the same figures only replaces its data.  :meth:`prepare` and
    :meth:`show` record what to draw at once (``groups``, ``source``) and
    change the page under the document lock; when the lock is not held the
    change is queued, and of several queued changes only the latest is drawn
    (a vehicle switched 20 times draws its figures once or twice).
    """

    def __init__(self, **params):
        super().__init__(**params)
        self.source = ColumnDataSource(data={"t": []}, name=SOURCE_NAME)
        self.panes = []
        self.groups = ()
        self.units = {}
        # one plot per row: beside the controls two columns would leave each plot ~240 px at
        # 1280 px, too narrow for readable time ticks and legends
        self.layout = pn.Column(sizing_mode="stretch_width", css_classes=["rda-result-grid"])
        # no margin of its own: emptied after the first run, it then takes no room
        self.placeholder = panes.Markdown("*Run a simulation to see the results here.*", margin=(0, 10))
        self._wanted = None      # (data, groups, placeholder text or None) still to draw
        self._drawn_groups = ()  # groups of the figures on the page

    def prepare(self, groups, on_error=None):
        """Draw empty figures for ``groups`` (before a run), unless already drawn."""
        if self.panes and groups == self.groups:
            return
        keys = {"t"} | {s.key for g in groups for s in g.signals}
        # one row of zeros: nothing is drawn, but the axes get an initial range
        self._request({k: [0.0] for k in sorted(keys)}, groups, "*Press Run to fill the plots.*", on_error)

    def show(self, data, units, groups, on_error=None):
        """Display columns from :func:`rda_app.results.plot_data`."""
        self.units = units
        self._request(data, groups, None, on_error)

    def _request(self, data, groups, placeholder, on_error):
        self.groups = groups
        self._wanted = (data, groups, placeholder)
        with_document_lock(self._draw, on_error=on_error)

    def _draw(self):
        if self._wanted is None:  # a later request already drew the latest state
            return
        data, groups, placeholder = self._wanted
        self._wanted = None
        # one batch: the raw Bokeh changes (old source renamed, new data) and Panel's layout
        # change reach the browser together and in order (never two "rda-results" sources)
        with pn.io.hold():
            if self.panes and groups == self._drawn_groups:
                self.source.data = data
            else:
                self._build(data, groups)
            # the hint goes by its text: a change of ``visible`` would make BokehJS lay out the
            # whole page, figures included, a second time in the same message (a text does not)
            self.placeholder.object = "" if placeholder is None else placeholder

    def _build(self, data, groups):
        """New figures for the groups not on the page; a figure whose group is still wanted stays.

        A figure is the costliest model the browser builds (canvas, axes, toolbar, layout), and
        another vehicle mostly changes its command and actuator figures only.  The figures that
        stay read the current source, so it stays too; it is given the new data first, with zero
        columns for whatever the leaving figures read that the new data lacks (in the browser they
        are still drawn until the layout change that follows in the same message removes them).
        When no figure stays, the new ones get a new source (:func:`renamed_source`).
        """
        drawn = dict(zip(self._drawn_groups, self.panes))
        panes = {g: drawn[g] for g in groups if g in drawn}
        if panes:
            leaving = {s.key for g in self._drawn_groups if g not in panes for s in g.signals} - data.keys()
            zeros = [0.0] * len(data["t"])
            self.source.data = {**{k: zeros for k in sorted(leaving)}, **data}
        else:
            self.source = renamed_source(self.source, data)
        x_range = next((p.object.x_range for g, p in panes.items() if g.kind == "time"), None)
        for g in groups:
            if g in panes:
                continue
            if g.kind == "time":
                fig = _time_figure(g, self.source, x_range)
                x_range = fig.x_range
            else:
                fig = _xy_figure(g, self.source)
            panes[g] = pn.pane.Bokeh(fig, sizing_mode="stretch_width")
        self._drawn_groups, self.panes = groups, [panes[g] for g in groups]
        self.layout.objects = self.panes

    @property
    def figures(self):
        """The Bokeh figures on the page, in the order of their groups."""
        return [p.object for p in self.panes]

    def __panel__(self):
        return pn.Column(self.placeholder, self.layout, sizing_mode="stretch_width")
