"""The Analysis page: linearise a plant and show the linear MIMO dashboard.

Everything numeric comes from ``rda_core`` (``rda.linearize`` and
``rda.analysis.analyse``); this page collects the choices, runs the work as
an ``"analysis"`` job in a worker process (:mod:`rda_app.jobs`, through
:class:`rda_app.components.job_panel.JobPanel`) and lays out the figures of
:mod:`rda_app.components.analysis_plots`.
"""

import dataclasses
import html
import io
import time

import panel as pn
import param
from bokeh.document import Document
from bokeh.embed import file_html
from bokeh.layouts import column, gridplot
from bokeh.models import Div
from bokeh.resources import INLINE

import rda_core as rda
from rda_app.components import analysis_plots as ap
from rda_app.components import panes
from rda_app.components.errors import describe
from rda_app.components.job_panel import JobPanel
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import run_locked

#: every plant kind and its label (the page offers only those of rda.analysis.plant_kinds(vehicle))
PLANTS = {label: kind for kind, label in rda.analysis.plants.PLANT_LABELS.items()}
POINTS = {label: key for key, label in rda.analysis.plants.POINT_LABELS.items()}


def build_plant(vehicle, kind):
    """The plant of a page choice (rda.analysis.build_analysis_plant)."""
    return rda.analysis.build_analysis_plant(vehicle, kind)


def compute(vehicle, kind, point, surge_speed):
    """Linearise and analyse: returns (Dashboard, seconds)."""
    start = time.perf_counter()
    plant = build_plant(vehicle, kind)
    trim = {"hover": {}, "surge": {"u": float(surge_speed)}}.get(point)
    lin = rda.linearize(plant, trim=trim)
    dash = rda.analysis.analyse(lin, vehicle)
    return dash, time.perf_counter() - start


def _pack(dash):
    """The dashboard in picklable form (python-control's StateSpace holds lambdas): its system as arrays."""
    sys = dash.sys
    system = {"A": sys.A, "B": sys.B, "C": sys.C, "D": sys.D, "inputs": list(sys.input_labels),
              "outputs": list(sys.output_labels), "states": list(sys.state_labels), "name": sys.name}
    return dataclasses.replace(dash, sys=None), system


def _unpack(packed):
    """The dashboard of :func:`_pack`, its StateSpace rebuilt (``control.ss``)."""
    import control as ct
    dash, s = packed
    sys = ct.ss(s["A"], s["B"], s["C"], s["D"], inputs=s["inputs"], outputs=s["outputs"], states=s["states"],
                name=s["name"])
    return dataclasses.replace(dash, sys=sys)


def analysis_job(source, kind, point, surge_speed, report=None, cancel=None):
    """Worker: load the vehicle (a :class:`rda_app.runner.VehicleSource`), linearise and analyse;
    yields (packed dashboard, seconds)."""
    dash, seconds = compute(source.load(), kind, point, surge_speed)
    yield _pack(dash), seconds


def _grid(figs):
    return None if figs is None else gridplot(figs, ncols=4)


def explained(fig, key):
    return pn.Column(pn.pane.Bokeh(fig, sizing_mode="stretch_width"),
                     panes.HTML(f'<p class="rda-explain">{ap.EXPLAIN[key]}</p>'), sizing_mode="stretch_width")


class AnalysisPage(pn.viewable.Viewer):
    """UI state of the Analysis page for one session."""

    dashboard = param.Parameter(default=None, doc="The last successful rda.analysis.Dashboard.")
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self.picker = VehiclePicker()
        self.plant = pn.widgets.Select(label="Plant", options=PLANTS, value="thrusters")
        self.point = pn.widgets.Select(label="Operating point", options=POINTS, value="default")
        self.speed = pn.widgets.FloatInput(label="Surge speed u [m/s]", value=0.3, step=0.1, start=-5, end=5)
        self.job = JobPanel("Analyse", "analysis", prefix="rda-analysis", what="Analysis",
                            idle="Choose a plant and press Analyse.", button_css=["rda-analyse"])
        self.button = self.job.button
        self.alert = self.job.message
        self.status = panes.HTML('<span class="rda-status"></span>')
        self.report = pn.widgets.FileDownload(callback=self._report, filename="rda_analysis.html",
                                              label="Download HTML report", disabled=True,
                                              css_classes=["rda-report"])
        self.csv = pn.widgets.FileDownload(callback=lambda: io.StringIO(self.dashboard.to_csv()),
                                           filename="rda_matrices.csv", label="Matrices (CSV)", disabled=True)
        self.json = pn.widgets.FileDownload(callback=lambda: io.StringIO(self.dashboard.to_json()),
                                            filename="rda_analysis.json", label="Analysis (JSON)", disabled=True)
        self.body = pn.Column(sizing_mode="stretch_width")
        self.tabs = None
        self.button.on_click(self.run)
        self.point.param.watch(lambda e: setattr(self.speed, "visible", e.new == "surge"), "value")
        self.picker.param.watch(lambda e: self._offer(), "vehicle")
        self.plant.param.watch(lambda e: self._offer_points(), "value")
        self.speed.visible = False
        self._offer()

    def _offer(self):
        """Only the plants that exist for the chosen vehicle (rda.analysis.plant_kinds); a new
        vehicle starts from its first (default) plant: with thrusters where it has them."""
        vehicle = self.picker.vehicle
        kinds = rda.analysis.plant_kinds(vehicle) if vehicle is not None else rda.analysis.plants.PLANT_LABELS
        options = {label: kind for kind, label in kinds.items()}
        keep = next(iter(kinds))
        self.plant.options = options
        self.plant.value = keep
        self._offer_points()

    def _offer_points(self):
        """Only the operating points that exist for the vehicle and plant."""
        vehicle = self.picker.vehicle
        if vehicle is None:
            return
        points = rda.analysis.operating_points(vehicle, self.plant.value)
        keep = self.point.value if self.point.value in points else "default"
        self.point.options = {label: key for key, label in points.items()}
        self.point.value = keep
        self.speed.visible = keep == "surge"

    def spec(self):
        """The job's arguments: (vehicle source, plant kind, operating point, surge speed)."""
        return (self.picker.source, self.plant.value, self.point.value, self.speed.value)

    async def run(self, event=None):
        """Linearise and analyse in a worker process; errors leave the last dashboard in place."""
        if self.job.running:
            return
        try:
            args = await run_locked(self.spec)
        except Exception as exc:  # noqa: BLE001 - shown to the user, field named
            await run_locked(self.job.fail, describe("Analysis", exc))
            return
        parts = await self.job.run(analysis_job, args)
        if parts:
            packed, seconds = parts[0]
            await run_locked(self.show, _unpack(packed), seconds)

    def show(self, dash, seconds=0.0):
        """Lay out the dashboard's figures and tables, and its summary line with them.

        One batch (``pn.io.hold``): the summary never reaches the page before its dashboard, so what
        it describes is what the tabs show (a tab clicked in between would act on the old tabs).
        """
        with pn.io.hold():
            self._show(dash, seconds)

    def _show(self, dash, seconds):
        self.dashboard = dash
        self.runs += 1
        sys = dash.sys
        units = dash.input_units or ("",) * sys.ninputs
        inputs = html.escape(", ".join(f"{n} [{u}]" if u else n for n, u in zip(sys.input_labels, units)))
        notes = ap.notes_html(dash)
        modes = pn.Column(
            panes.HTML(notes, css_classes=["rda-analysis-notes"], sizing_mode="stretch_width"),
            explained(ap.pole_zero_figure(dash), "pzmap"),
            pn.FlexBox(self._table(ap.modes_table(dash), "Modes"),
                       pn.Column(self._table(ap.ranks_table(dash), "Ranks and bandwidth"),
                                 self._table(ap.zeros_table(dash), "Zeros")),
                       sizing_mode="stretch_width"),
            sizing_mode="stretch_width")
        frequency = pn.Column(
            explained(ap.singular_value_figure(dash), "sv"),
            panes.HTML(f"<p><b>Bandwidth</b> ({dash.bandwidth.kind}): "
                         f"{'not reached' if dash.bandwidth.omega_b is None else f'{dash.bandwidth.omega_b:.6g} rad/s'}"
                         f" &mdash; {dash.bandwidth.definition}.</p>"),
            panes.HTML(ap.condition_html(dash), css_classes=["rda-condition"]),
            explained(ap.condition_figure(dash), "cond"), sizing_mode="stretch_width")
        coupling = pn.Column(sizing_mode="stretch_width")
        g = ap.gershgorin_figures(dash)
        if g is not None:
            coupling.append(self._table(ap.gershgorin_table(dash), "Diagonal dominance"))
            coupling.append(pn.Column(pn.FlexBox(*[pn.pane.Bokeh(f) for f in g], sizing_mode="stretch_width"),
                                      panes.HTML(f'<p class="rda-explain">{ap.EXPLAIN["gershgorin"]}</p>'),
                                      sizing_mode="stretch_width"))
        for fig, key in ((ap.rga_figure(dash), "rga"), (ap.coupling_figure(dash), "coupling")):
            if fig is not None:
                coupling.append(explained(fig, key))
        if not coupling.objects:
            coupling.append(panes.HTML("<p>Gershgorin bands and the RGA need a square system; the coupling "
                                         "discs a matrix vehicle.</p>"))
        # dynamic tabs: only the tab on screen is rendered, so a new analysis shows at once
        active = self.tabs.active if self.tabs is not None else 0
        self.tabs = pn.Tabs(("Modes and zeros", modes), ("Frequency response", frequency),
                            ("Coupling", coupling), dynamic=True, active=active, sizing_mode="stretch_width")
        self.body.objects = [self.tabs]
        self.status.object = (f'<span class="rda-analysis-summary" data-runs="{self.runs}">{sys.nstates} states, '
                              f'inputs {inputs}; outputs {html.escape(", ".join(sys.output_labels))}; '
                              f'computed in {seconds * 1e3:.0f} ms.</span>')
        for w in (self.report, self.csv, self.json):
            w.disabled = False

    @staticmethod
    def _table(frame, title):
        return pn.Column(f"**{title}**", panes.DataFrame(frame, index=False, float_format="{:.5g}".format,
                                                           css_classes=["rda-table"]))

    def report_html(self):
        """A self-contained HTML report (Bokeh and its JavaScript inlined)."""
        d = self.dashboard
        title = html.escape(str(getattr(self.picker.vehicle, "name", "")))     # user text is data, never markup
        parts = [Div(text=f"<h1>RDA analysis: {title}</h1>"
                          f"<p>{self.status.object}</p>{ap.notes_html(d)}<p>{ap.condition_html(d)}</p>")]
        for key, fig in (("pzmap", ap.pole_zero_figure(d)), ("sv", ap.singular_value_figure(d)),
                         ("cond", ap.condition_figure(d)), ("gershgorin", _grid(ap.gershgorin_figures(d))),
                         ("rga", ap.rga_figure(d)), ("coupling", ap.coupling_figure(d))):
            if fig is not None:
                parts += [fig, Div(text=f"<p>{ap.EXPLAIN[key]}</p>")]
        tables = "".join(t.to_html(index=False) for t in (ap.modes_table(d), ap.ranks_table(d), ap.zeros_table(d),
                                                         ap.gershgorin_table(d)) if t is not None)
        parts.append(Div(text=tables))
        # a Document of its own: file_html would otherwise consult the session's curdoc
        doc = Document()
        doc.add_root(column(parts, sizing_mode="stretch_width"))
        return file_html(doc, INLINE, "RDA analysis report")

    def _report(self):
        return io.StringIO(self.report_html()) if self.dashboard is not None else None

    def __panel__(self):
        controls = pn.Column("## Analysis", self.picker, self.plant, self.point, self.speed, self.job,
                             self.report, self.csv, self.json, width=340)
        return pn.Row(controls, pn.Column(self.status, self.body, sizing_mode="stretch_width"),
                      sizing_mode="stretch_width")
