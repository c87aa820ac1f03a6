"""The Pipeline page's figures: plan view, cross-track error, depth and altitude; the metrics table.

The plan view is drawn as a chart is: east (NED y) on the horizontal axis,
north (NED x) on the vertical, both in metres with equal scales.  Heading
arrows point along the bow: (east, north) = (sin psi, cos psi).

Sources (named, for tests): ``rda-pipeline-pipe`` (the path), ``rda-pipeline-track``
(the run, one row per sample: the columns of
:func:`rda_app.components.pipeline_model.output`), ``rda-pipeline-heading`` (arrow
start and end points).  Every change to a model on the page goes through
:func:`rda_app.document.with_document_lock` (the page calls these methods under it).
"""

import math

import numpy as np
import panel as pn
from bokeh.models import Arrow, ColumnDataSource, HoverTool, NormalHead
from bokeh.plotting import figure

from rda_app.components.pipeline_model import METRICS
from rda_app.components.plots import anchor_ranges
from rda_app.components.text import esc

TOOLS = "pan,wheel_zoom,box_zoom,reset,save"
TRACK_COLUMNS = ("t", "north", "east", "depth", "psi_deg", "cross", "vertical", "pipe_depth", "sp_north",
                 "sp_east", "sp_depth", "seabed", "altitude")
TABLE_CSS = """
table.rda-pipeline-metrics { border-collapse: collapse; font-size: 0.9rem; width: 100%; }
table.rda-pipeline-metrics td, table.rda-pipeline-metrics th { padding: 3px 8px; border-bottom: 1px solid #dee2e6;
  text-align: left; }
table.rda-pipeline-metrics td.v { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
"""


def format_metric(key, value):
    """Text of one metric value: ``not reached`` for inf, ``not settled`` for NaN, else 4 significant digits."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a (not settled)"
    if math.isinf(value):
        return "not reached" if key in ("settling_time", "time_to_complete") else "inf"
    return f"{value:.4g}"


def metrics_html(metrics, runs=0):
    """The metrics table (``tracking_summary``) as HTML; labels are ours, values numbers."""
    if not metrics:
        text = "No run yet." if not runs else "No run on this pipe yet: press Run tracking."
        return f'<p class="rda-pipeline-nometrics"><i>{text}</i></p>'
    rows = "".join(f'<tr data-key="{key}"><td>{esc(label)}</td><td class="v" data-value="{metrics[key]!r}">'
                   f'{esc(format_metric(key, metrics[key]))}</td><td>{esc(unit)}</td></tr>'
                   for key, label, unit in METRICS if key in metrics)
    return (f'<table class="rda-pipeline-metrics" data-runs="{runs}"><thead><tr><th>Metric '
            f'(rda.guidance.tracking_summary)</th><th>Value</th><th>Unit</th></tr></thead><tbody>{rows}</tbody></table>')


def _legend(fig, outside=True):
    legend = fig.legend[0]
    legend.click_policy = "hide"
    legend.background_fill_alpha = 0.7
    legend.label_text_font_size = "9pt"
    if outside:      # a row above the plot: never over the curves (a legend at the right would narrow
        legend.orientation = "horizontal"   # the plan view: Bokeh aligns the frames of a column's plots)
        legend.margin = 0
        legend.padding = 2
        fig.add_layout(legend, "above")
    else:
        legend.location = "top_right"


class PipelinePlots:
    """The figures of the page and their sources (one instance per page)."""

    def __init__(self):
        self.pipe = ColumnDataSource({"north": [], "east": [], "depth": []}, name="rda-pipeline-pipe")
        self.track = ColumnDataSource({k: [] for k in TRACK_COLUMNS}, name="rda-pipeline-track")
        self.heading = ColumnDataSource({"x_start": [], "y_start": [], "x_end": [], "y_end": []},
                                        name="rda-pipeline-heading")
        self.plan = self._plan()
        self.cross = self._time_figure("Cross-track and vertical errors", "error [m]",
                                       (("cross", "cross-track e", "#1f77b4", "solid"),
                                        ("vertical", "vertical e_v (> 0 below)", "#d62728", "dashed")))
        self.depth = self._time_figure("Depth (down)", "depth z [m]",
                                       (("depth", "vehicle z", "#1f77b4", "solid"),
                                        ("pipe_depth", "pipe at closest point", "#2ca02c", "dashed"),
                                        ("seabed", "seabed (profiles only)", "#8c564b", "dotted")))
        self.depth.y_range.flipped = True
        self.altitude = self._time_figure("Altitude over the seabed", "altitude [m]",
                                          (("altitude", "altitude", "#9467bd", "solid"),))
        self.panes = [pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in
                      (self.plan, self.cross, self.depth, self.altitude)]
        # the altitude figure is on the page only after a seabed run (a hidden figure has no size, and
        # BokehJS warns that it "could not set initial ranges")
        self.altitude_box = pn.Column(sizing_mode="stretch_width")

    # ------------------------------------------------------------------ figures
    def _plan(self):
        fig = figure(title="Plan view (north up)", height=520, sizing_mode="stretch_width", match_aspect=True,
                     x_axis_label="east, y [m]", y_axis_label="north, x [m]", tools=TOOLS, name="rda-pipeline-plan")
        anchor_ranges(fig)
        fig.line("east", "north", source=self.pipe, color="#7f7f7f", line_width=6, alpha=0.45,
                 legend_label="pipe")
        sp = fig.line("sp_east", "sp_north", source=self.track, color="#ff7f0e", line_width=1.5,
                      line_dash="dashed", legend_label="guidance set point")
        sp.visible = False
        r = fig.line("east", "north", source=self.track, color="#1f77b4", line_width=2, legend_label="trajectory")
        fig.add_layout(Arrow(end=NormalHead(size=8, fill_color="#0b3d5c", line_color="#0b3d5c"),
                             source=self.heading, x_start="x_start", y_start="y_start", x_end="x_end",
                             y_end="y_end", line_color="#0b3d5c", line_width=1.5))
        fig.add_tools(HoverTool(renderers=[r], tooltips=[("t", "@t{0.0} s"), ("north x", "@north{0.000} m"),
                                                         ("east y", "@east{0.000} m"),
                                                         ("heading", "@psi_deg{0.0} deg"),
                                                         ("cross-track", "@cross{0.0000} m")]))
        _legend(fig, outside=False)
        return fig

    def _time_figure(self, title, ylabel, lines):
        fig = figure(title=title, height=230, sizing_mode="stretch_width", x_axis_label="t [s]",
                     y_axis_label=ylabel, tools=TOOLS)
        anchor_ranges(fig)
        fig.y_range.min_interval = 0.02
        for key, label, color, dash in lines:
            r = fig.line("t", key, source=self.track, color=color, line_width=2, line_dash=dash,
                         legend_label=label)
            fig.add_tools(HoverTool(renderers=[r], mode="vline",
                                    tooltips=[("t", "@t{0.0} s"), (label, f"@{key}{{0.0000}} m")]))
        _legend(fig)
        return fig

    # ------------------------------------------------------------------ data
    def show_pipe(self, north, east, depth):
        """Draw the (new) pipe; clear a run drawn on another pipe."""
        self.pipe.data = {"north": list(north), "east": list(east), "depth": list(depth)}

    def clear_run(self):
        self.track.data = {k: [] for k in TRACK_COLUMNS}
        self.heading.data = {"x_start": [], "y_start": [], "x_end": [], "y_end": []}

    def show_run(self, out):
        """Draw a run (:func:`rda_app.components.pipeline_model.output`)."""
        p = out["pipe"]
        self.show_pipe(p["north"], p["east"], p["depth"])
        tr = out["track"]
        # NaN (no seabed) as a float array: BokehJS leaves a gap (a null in a list would be drawn as 0)
        self.track.data = {k: np.asarray(tr[k], dtype=float) if k in ("seabed", "altitude") else list(tr[k])
                           for k in TRACK_COLUMNS}
        h = out["heading"]
        north, east, psi = (np.asarray(h[k], dtype=float) for k in ("north", "east", "psi"))
        span = max(np.ptp(np.r_[p["north"], tr["north"]]), np.ptp(np.r_[p["east"], tr["east"]]), 1.0)
        ln = 0.035 * span
        self.heading.data = {"x_start": east.tolist(), "y_start": north.tolist(),
                             "x_end": (east + ln * np.sin(psi)).tolist(), "y_end": (north + ln * np.cos(psi)).tolist()}
        self.altitude_box.objects = [self.panes[3]] if out["info"]["seabed"] else []

    @property
    def altitude_shown(self):
        return bool(self.altitude_box.objects)
