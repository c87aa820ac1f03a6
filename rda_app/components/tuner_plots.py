"""Bokeh figures of the Controller tuner: responses with set point and pinned run; envelopes.

Sources (found by name in the browser tests): ``"rda-tuner-response"``
(columns of :func:`rda_app.components.tuner_model.plot_columns`),
``"rda-tuner-pinned"`` (the same columns of the pinned run),
``"rda-tuner-envelope"`` and ``"rda-tuner-worst"``.
"""

import math

import panel as pn
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.plotting import figure

from rda_app.components.plots import anchor_ranges
from rda_app.components.tuner_model import DOFS

RESPONSE, PINNED, ENVELOPE, WORST = "rda-tuner-response", "rda-tuner-pinned", "rda-tuner-envelope", "rda-tuner-worst"
LABELS = {"x": "x [m]", "y": "y [m]", "z": "z [m] (down)", "psi": "psi [deg]"}
#: smallest y span per DOF (a DOF at rest is drawn flat, not blown up to 1e-12 of noise)
MIN_SPAN = {"x": 0.02, "y": 0.02, "z": 0.02, "psi": 0.2}


def _empty(keys):
    return {k: [] for k in keys}


def _fig(dof, x_range=None):
    kw = {"x_range": x_range} if x_range is not None else {}
    fig = figure(title=LABELS[dof], height=230, sizing_mode="stretch_width", x_axis_label="t [s]",
                 y_axis_label=LABELS[dof], tools="pan,wheel_zoom,box_zoom,reset,save", **kw)
    fig.y_range.min_interval = MIN_SPAN[dof]
    anchor_ranges(fig)
    for axis in fig.axis:
        axis.major_label_text_font_size = "9pt"
        axis.axis_label_text_font_size = "9pt"
    return fig


def _legend(fig):
    """Legend above the plot, in one row (inside it would hide the curves, beside it would narrow
    the plot until its ticks are unreadable); click an entry to hide a curve."""
    if fig.legend:
        legend = fig.legend[0]
        legend.click_policy = "hide"
        legend.label_text_font_size = "8pt"
        legend.orientation = "horizontal"
        legend.spacing = 4
        legend.padding = 2
        legend.margin = 0
        fig.add_layout(legend, "above")


def _grid(figures):
    """Two columns of figures (the four DOF plots); ``panes`` in DOF order."""
    panes = [pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in figures]
    return pn.GridBox(*panes, ncols=2, sizing_mode="stretch_width"), panes


def _has_data(values):
    return any(not math.isnan(float(v)) for v in values)


def _show_dofs(layout, panes, data, key):
    """Only the figures of DOFs the run has (the DSRV has no x, y, psi to track).

    The grid's objects are replaced (toggling a Bokeh pane's ``visible`` trips Panel 1.9 over
    the pane's stylesheets)."""
    shown = [pane for d, pane in zip(DOFS, panes)
             if len(data.get(key.format(d=d), ())) == 0 or _has_data(data[key.format(d=d)])]
    if shown != list(layout.objects):
        layout.objects = shown


class ResponsePlots(pn.viewable.Viewer):
    """x, y, z, psi against time: the response, its set point and the pinned run (dashed)."""

    def __init__(self, **params):
        super().__init__(**params)
        keys = ["t"] + [k for d in DOFS for k in (d, f"{d}_d")]
        self.source = ColumnDataSource(_empty(keys), name=RESPONSE)
        self.pinned = ColumnDataSource(_empty(keys), name=PINNED)
        self.figures = []
        x_range = None
        for d in DOFS:
            fig = _fig(d, x_range)
            x_range = fig.x_range
            fig.line("t", f"{d}_d", source=self.source, color="#888888", line_dash="dotted", line_width=1.5,
                     legend_label="set point")
            fig.line("t", d, source=self.pinned, color="#d62728", line_dash="dashed", line_width=1.5,
                     legend_label="pinned")
            r = fig.line("t", d, source=self.source, color="#1f77b4", line_width=2, legend_label="response")
            fig.add_tools(HoverTool(renderers=[r], mode="vline", tooltips=[("t", "@t{0.00} s"),
                                                                           (d, f"@{{{d}}}{{0.0000}}")]))
            _legend(fig)
            self.figures.append(fig)
        self.layout, self.panes = _grid(self.figures)

    def show(self, data):
        self.source.data = dict(data)
        _show_dofs(self.layout, self.panes, data, "{d}")

    def pin(self):
        """Keep a copy of the shown response (dashed)."""
        self.pinned.data = dict(self.source.data)

    def unpin(self):
        self.pinned.data = _empty(self.pinned.data.keys())

    def __panel__(self):
        return self.layout


class EnvelopePlots(pn.viewable.Viewer):
    """Monte Carlo envelope (min-max band), the nominal run and the worst-case run."""

    def __init__(self, **params):
        super().__init__(**params)
        keys = ["t"] + [f"{d}_{s}" for d in DOFS for s in ("min", "max", "nom")]
        self.source = ColumnDataSource(_empty(keys), name=ENVELOPE)
        self.worst = ColumnDataSource(_empty(["t"] + [f"{d}_worst" for d in DOFS]), name=WORST)
        self.figures = []
        x_range = None
        for d in DOFS:
            fig = _fig(d, x_range)
            x_range = fig.x_range
            fig.varea("t", f"{d}_min", f"{d}_max", source=self.source, fill_color="#1f77b4", fill_alpha=0.25,
                      legend_label="min-max")
            fig.line("t", f"{d}_nom", source=self.source, color="#1f77b4", line_width=2, legend_label="nominal")
            fig.line("t", f"{d}_worst", source=self.worst, color="#d62728", line_dash="dashed", line_width=1.5,
                     legend_label="worst")
            _legend(fig)
            self.figures.append(fig)
        self.layout, self.panes = _grid(self.figures)

    def show(self, data):
        self.source.data = dict(data)
        _show_dofs(self.layout, self.panes, data, "{d}_nom")

    def show_worst(self, data):
        self.worst.data = dict(data)

    def __panel__(self):
        return self.layout
