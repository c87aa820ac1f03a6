"""Bokeh plots of the Thrusters page: step responses and steady thrust, several models overlaid.

Three ColumnDataSources, found in the browser by name: ``rda-thrusters-response``
(``t`` and ``<model>__<signal>``, with ``<model>__command`` the command or thrust demand and
``<model>__u_p`` the axial flow of axial_flow), ``rda-thrusters-steady-command`` (``frac`` and
``<model>__T``, ``<model>__c``) and ``rda-thrusters-steady-speed`` (``u_a`` and
``<model>__fwd``, ``<model>__rev``).  Model names are the core's fixed
identifiers; the figures are rebuilt only when the set of models changes,
otherwise the sources' data are replaced.  Changes go through
:func:`rda_app.document.with_document_lock`.
"""

import panel as pn
from bokeh.models import ColumnDataSource, HoverTool, Legend
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

from rda_app.components import thrusters_model as tm
from rda_app.components.plots import anchor_ranges, renamed_source
from rda_app.document import with_document_lock

RESPONSE = "rda-thrusters-response"
STEADY_COMMAND = "rda-thrusters-steady-command"
STEADY_SPEED = "rda-thrusters-steady-speed"
#: response figures: (title, unit, signals: the first solid, the second dashed)
RESPONSE_FIGURES = (("Thrust", "N", ("T",)), ("Shaft speed", "rev/s", ("n",)), ("Shaft torque", "N m", ("Q",)),
                    ("Motor current", "A", ("i",)),
                    ("Power (electrical solid, shaft dashed)", "W", ("P_el", "P_shaft")))
COLORS = {name: Category10_10[i % 10] for i, name in enumerate(tm.models())}
MIN_SPAN = {"N": 0.1, "rev/s": 0.1, "N m": 0.01, "A": 0.1, "W": 1.0, "m/s": 0.01}


def _legend_above(fig, items):
    legend = Legend(items=items, orientation="horizontal", click_policy="hide", label_text_font_size="8pt",
                    spacing=4, padding=2, margin=0)
    fig.add_layout(legend, "above")


def _tool():
    return "pan,wheel_zoom,box_zoom,reset,save"


class ThrusterPlots(pn.viewable.Viewer):
    """Response and steady-thrust figures for a set of models."""

    def __init__(self, **params):
        super().__init__(**params)
        self.source = ColumnDataSource(data={"t": []}, name=RESPONSE)
        self.steady_command = ColumnDataSource(data={"frac": []}, name=STEADY_COMMAND)
        self.steady_speed = ColumnDataSource(data={"u_a": []}, name=STEADY_SPEED)
        self.models = ()
        self.key = None
        self.response_pane = pn.Column(sizing_mode="stretch_width")
        self.steady_pane = pn.Column(sizing_mode="stretch_width")

    # ------------------------------------------------------------------ figures
    def _response_figures(self, models, controlled=False, u_p=(), x_range=None):
        """The response figures; with a controller the thrust figure has the demand (dashed), and the
        axial-flow figure is added for the models in ``u_p``."""
        figs = []
        specs = list(RESPONSE_FIGURES)
        if controlled:
            specs[0] = ("Thrust (demand dashed)", "N", ("T", "command"))
        if u_p:
            specs.append(("Axial flow at the propeller u_p", "m/s", ("u_p",)))
        for title, unit, keys in specs:
            kw = {"x_range": x_range} if x_range is not None else {}
            fig = figure(title=title, height=230, sizing_mode="stretch_width", x_axis_label="t [s]",
                         y_axis_label=f"{title.split(' (')[0]} [{unit}]", tools=_tool(), **kw)
            fig.y_range.min_interval = MIN_SPAN.get(unit, 0.01)
            x_range = fig.x_range
            items = []
            for name in (u_p if keys == ("u_p",) else models):
                for j, key in enumerate(keys):
                    col = f"{name}__{key}"
                    r = fig.line("t", col, source=self.source, color=COLORS[name], line_width=2,
                                 line_dash="dashed" if j else "solid", name=col)
                    fig.add_tools(HoverTool(renderers=[r], mode="vline", tooltips=[
                        ("model", name), ("t", "@t{0.0000} s"), (key, f"@{{{col}}}{{0.0000}} {unit}")]))
                    if j == 0:
                        items.append((name, [r]))
            _legend_above(fig, items)
            figs.append(fig)
        return figs

    def _steady_figures(self, models):
        fc = figure(title="Steady thrust against command (at the chosen advance speed)", height=300,
                    sizing_mode="stretch_width", x_axis_label="command [% of the model's range]",
                    y_axis_label="steady thrust T [N]", tools=_tool())
        fs = figure(title="Steady thrust against advance speed (four quadrants: +-command)", height=300,
                    sizing_mode="stretch_width", x_axis_label="advance speed u_a [m/s]",
                    y_axis_label="steady thrust T [N]", tools=_tool())
        ic, is_ = [], []
        for name in models:
            r = fc.line("frac", f"{name}__T", source=self.steady_command, color=COLORS[name], line_width=2)
            fc.add_tools(HoverTool(renderers=[r], mode="mouse", tooltips=[
                ("model", name), ("command", f"@frac{{0.0}} % (@{{{name}__c}}{{0.000}} in the model's unit)"),
                ("T", f"@{{{name}__T}}{{0.00}} N")]))
            ic.append((name, [r]))
            rf = fs.line("u_a", f"{name}__fwd", source=self.steady_speed, color=COLORS[name], line_width=2)
            rr = fs.line("u_a", f"{name}__rev", source=self.steady_speed, color=COLORS[name], line_width=2,
                         line_dash="dashed")
            for r, label in ((rf, "+command"), (rr, "-command")):
                fs.add_tools(HoverTool(renderers=[r], mode="mouse", tooltips=[
                    ("model", f"{name} {label}"), ("u_a", "@u_a{0.00} m/s"),
                    ("T", f"@{{{name}__{'fwd' if r is rf else 'rev'}}}{{0.00}} N")]))
            is_.append((name, [rf, rr]))
        _legend_above(fc, ic)
        _legend_above(fs, is_)
        # their sources are empty until the tab is shown (the page computes them then)
        return [anchor_ranges(fc), anchor_ranges(fs)]

    # ------------------------------------------------------------------ data
    def show_response(self, data, models, response_models, controlled=False):
        """Replace the response data (``tm.response_data``); rebuild the figures for a new set of models
        (or a change between open loop and a controller, or of the models with an axial flow)."""
        with_document_lock(self._show_response, data, tuple(models), tuple(response_models), controlled)

    def _show_response(self, data, models, response_models, controlled=False):
        u_p = tuple(m for m in response_models if f"{m}__u_p" in data)
        key = (tuple(models), tuple(response_models), bool(controlled), u_p)
        if key == self.key:
            self.source.data = data
            return
        models_changed = tuple(models) != self.models
        self.key, self.models = key, tuple(models)
        # new figures get new sources (renamed_source), in one batch with the layout change
        with pn.io.hold():
            self.source = renamed_source(self.source, data)
            self.response_pane.objects = [pn.pane.Bokeh(f, sizing_mode="stretch_width")
                                          for f in self._response_figures(response_models, controlled, u_p)]
            if models_changed:
                self.steady_command = renamed_source(self.steady_command, {
                    "frac": [], **{f"{m}__{k}": [] for m in models for k in ("T", "c")}})
                self.steady_speed = renamed_source(self.steady_speed, {
                    "u_a": [], **{f"{m}__{k}": [] for m in models for k in ("fwd", "rev")}})
                self.steady_pane.objects = [pn.pane.Bokeh(f, sizing_mode="stretch_width")
                                            for f in self._steady_figures(models)]

    def show_steady(self, by_command, by_speed):
        with_document_lock(self._show_steady, by_command, by_speed)

    def _show_steady(self, by_command, by_speed):
        self.steady_command.data = by_command
        self.steady_speed.data = by_speed
