"""The Pipeline page: automatic pipeline tracking (LOS/ILOS guidance in front of a controller).

Generate a pipe (straight, S-bend, waypoints with a turning radius, a seabed
profile at an altitude), choose a vehicle with a thruster matrix, a
controller that applies to it (its ``default_for`` gains), the current and
the guidance (look-ahead, speed, ILOS gain), and run the tracking as a job in
a worker process (progress, Cancel).  The plan view (east across, north up),
the cross-track error, the depth (and altitude) against time, a 3-D view of the run
(trajectory, attitude, pipe; rotatable, with a time slider), the metrics of
``rda.guidance.tracking_summary`` and the CSV of the run are shown.

Every number comes from ``rda_core`` (:mod:`rda_app.components.pipeline_model`);
every field is checked against the page's limits and a bad one is marked and
named, and nothing is run until it is fixed.  Manual piloting is not offered.
"""

import inspect
import io
from functools import partial

import pandas as pd
import panel as pn
import param

import rda_core as rda
from rda_app import jobs
from rda_app.components import panes
from rda_app.components import pipeline_model as pm
from rda_app.components.errors import InputError, describe
from rda_app.components.job_panel import JobPanel
from rda_app.components.pipeline_plots import TABLE_CSS, PipelinePlots, metrics_html
from rda_app.components.text import Message, esc
from rda_app.components.view3d import View3D
from rda_app.document import locked, run_locked, with_document_lock

INVALID_CSS = (":host(.rda-invalid) input { border-color: #dc3545 !important; background: #fff5f5; } "
               ":host(.rda-invalid) label { color: #b02a37; }")
NOTE_CSS = ".rda-pipeline-note { font-size: 0.8rem; color: #555; line-height: 1.25; margin: 0; }"
DEFAULT_CONTROLLER = "NonlinearPID"
#: job kind (its wall-clock limit is rda_app.jobs' default unless RDA_JOB_LIMITS names it)
JOB_KIND = "pipeline"
#: the tables' column headers (narrow column; the note above the table says what they are)
SHORT_TITLES = {"x north [m]": "x (N) [m]", "y east [m]": "y (E) [m]", "z depth [m]": "z (D) [m]",
                "seabed depth [m]": "bed depth [m]"}


def _note(html, **kw):
    return panes.HTML(f'<p class="rda-pipeline-note">{html}</p>', sizing_mode="stretch_width",
                        stylesheets=[NOTE_CSS], **kw)


class PointsTable(pn.viewable.Viewer):
    """A small editable table of points (waypoints or a seabed profile), with Add / Remove selected."""

    def __init__(self, name, columns, rows, css):
        super().__init__()
        self.title = name
        self.columns = columns
        titles = [c[0] for c in columns]
        # container_popup=False: no popup editors here (numbers only), and with it Panel adds an empty last
        # column whose padded cells made the rows ~10 px wider than the table (a clipped last column)
        self.table = pn.widgets.Tabulator(pd.DataFrame(list(rows), columns=titles, dtype=float), show_index=False,
                                          selectable="checkbox", layout="fit_columns", height=190, sortable=False,
                                          container_popup=False,
                                          sizing_mode="stretch_width", css_classes=[css],
                                          titles={t: SHORT_TITLES.get(t, t) for t in titles},
                                          editors={t: {"type": "number"} for t in titles})
        self.add = pn.widgets.Button(label="Add point", css_classes=[f"{css}-add"])
        self.remove = pn.widgets.Button(label="Remove selected", css_classes=[f"{css}-remove"])
        self.add.on_click(lambda _: self.add_point())
        self.remove.on_click(lambda _: self.remove_selected())

    def rows(self):
        return [tuple(r) for r in self.table.value.itertuples(index=False)]

    def set_rows(self, rows):
        self.table.value = pd.DataFrame(list(rows), columns=[c[0] for c in self.columns], dtype=float)

    def edit(self, row, col, value):
        """Change one cell (as the user would)."""
        frame = self.table.value.copy()
        frame.iat[row, col] = value
        self.table.value = frame

    def add_point(self):
        rows = self.rows()
        last = list(rows[-1]) if rows else [0.0] * len(self.columns)
        last[0] = last[0] + 10.0
        self.set_rows(rows + [tuple(last)])

    def remove_selected(self):
        drop = set(self.table.selection)
        self.set_rows([r for i, r in enumerate(self.rows()) if i not in drop])
        self.table.selection = []

    def points(self):
        return pm.check_points(self.title, self.rows(), self.columns)

    def __panel__(self):
        return pn.Column(self.table, pn.Row(self.add, self.remove), sizing_mode="stretch_width")


class PipelinePage(pn.viewable.Viewer):
    """UI state of the Pipeline page for one session.

    Attributes
    ----------
    result : dict or None
        The last run shown (:func:`rda_app.components.pipeline_model.output`).
    csv : str or None
        Its CSV text.
    problems : dict
        ``{field key: message}`` of the fields that are refused now.
    runs : int
        Runs shown so far (``data-runs`` of the summary line and the metrics table).
    """

    result = param.Parameter(default=None)
    csv = param.String(default=None, allow_None=True)
    problems = param.Dict(default={})
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        ok, why = pm.vehicles()
        self.vehicle = pn.widgets.Select(label="Vehicle (thruster-matrix vehicles)", options=ok,
                                         value="rrc_rov2" if "rrc_rov2" in ok.values() else next(iter(ok.values())),
                                         sizing_mode="stretch_width", css_classes=["rda-pipeline-vehicle"])
        self.vehicle_note = _note("Not offered: " + "; ".join(f"{esc(t)}" for t in why) +
                                  " (guidance needs a 6-DOF vehicle with a thruster matrix)." if why else "")
        self.controller = pn.widgets.Select(label="Controller (default_for gains)", sizing_mode="stretch_width",
                                            css_classes=["rda-pipeline-controller"])
        self.controller_note = _note("")
        self.kind = pn.widgets.RadioButtonGroup(options=list(pm.KINDS), value="Straight", color="primary",
                                                variant="outline", css_classes=["rda-pipeline-kind"],
                                                sizing_mode="stretch_width")
        self.inputs = {}
        for key, f in pm.FIELDS.items():
            box = pn.widgets.FloatInput(label=f.title, value=f.default, width=190,
                                        css_classes=["rda-pipeline-field", f"rda-pipeline-{key}"],
                                        stylesheets=[INVALID_CSS])
            box.param.watch(lambda e: self._on_change(), "value")
            self.inputs[key] = box
        self.waypoints = PointsTable("Waypoints", pm.WAYPOINT_COLUMNS, pm.DEFAULT_WAYPOINTS, "rda-pipeline-waypoints")
        self.seabed = PointsTable("Seabed profile", pm.SEABED_COLUMNS, pm.DEFAULT_SEABED, "rda-pipeline-seabed")
        for t in (self.waypoints, self.seabed):
            t.table.param.watch(lambda e: self._on_change(), "value")
        self.pipe_box = pn.Column(sizing_mode="stretch_width")
        self.pipe_note = _note("", css_classes=["rda-pipeline-pipe-note"])
        self.check = Message(kind="warning", css_classes=["rda-pipeline-check"])
        self.job = JobPanel("Run tracking", JOB_KIND, prefix="rda-pipeline", what="Tracking",
                            idle="Set up a pipe and press Run tracking.")
        self.job.button.on_click(self.run)
        self.download = pn.widgets.FileDownload(callback=self._csv, filename="rda_pipeline.csv",
                                                label="Download CSV", disabled=True, color="light",
                                                css_classes=["rda-pipeline-download"])
        self.summary = panes.HTML('<span class="rda-pipeline-summary" data-runs="0">No run yet.</span>',
                                    sizing_mode="stretch_width")
        self.plots = PipelinePlots()
        self.view3d = View3D(sizing_mode="stretch_width", css_classes=["rda-pipeline-view3d"], height_px=380,
                             empty_text="No run yet: the 3-D view shows the run here.")
        self.metrics = panes.HTML(metrics_html(None), sizing_mode="stretch_width", stylesheets=[TABLE_CSS],
                                    css_classes=["rda-pipeline-metrics-pane"])
        self.vehicle.param.watch(lambda e: self._on_vehicle(), "value")
        self.controller.param.watch(lambda e: self._on_controller(), "value")
        self.kind.param.watch(lambda e: self._on_kind(), "value")
        self._shown_pipe = None
        self._offer_controllers()
        self._layout_pipe()
        self.validate()
        if pn.state.curdoc is not None and pn.state.curdoc.session_context is not None:
            pn.state.onload(self._on_load)

    # ------------------------------------------------------------------ choices
    def _offer_controllers(self):
        ok, why = pm.controllers(self.vehicle.value)
        names = list(ok)
        keep = self.controller.value if self.controller.value in names else (
            DEFAULT_CONTROLLER if DEFAULT_CONTROLLER in names else names[0])
        self.controller.options = names
        self.controller.value = keep
        self._why = why
        self._on_controller()

    def _on_controller(self):
        name = self.controller.value
        cls = rda.control.CONTROLLERS.get(name)
        doc = (cls.__doc__ or "").strip().split("\n")[0] if cls is not None else ""
        extra = ""
        if self._why_not():
            extra = "<br>Not offered for this vehicle: " + "; ".join(
                f"{esc(n)} ({esc(r)})" for n, r in self._why_not().items())
        call = "default_for(vehicle, horizontal=\"surge\")" if cls is not None and "horizontal" in \
            inspect.signature(cls.default_for).parameters else "default_for(vehicle)"
        self.controller_note.object = (f'<p class="rda-pipeline-note"><b>{esc(name)}</b>: {esc(doc)} Gains: '
                                       f'<code>{esc(name)}.{esc(call)}</code>.{extra}</p>')

    def _why_not(self):
        return getattr(self, "_why", {})

    @locked
    def _on_vehicle(self):
        self._offer_controllers()

    @locked
    def _on_kind(self):
        self._layout_pipe()
        self.validate()

    def _layout_pipe(self):
        key = pm.KINDS[self.kind.value]
        boxes = [self.inputs[k] for k in pm.KIND_FIELDS[key]]
        items = [pn.FlexBox(*boxes, sizing_mode="stretch_width")]
        if key == "waypoints":
            items += [_note("Points in NED: x north, y east, z depth (down), metres. Each corner is cut by an arc "
                            "of the turning radius (the waypoint itself is not on the path)."), self.waypoints]
        elif key == "seabed":
            items += [_note("Seabed depth at increasing northings x (natural cubic spline); the pipe runs along "
                            "north at the altitude above it."), self.seabed]
        self.pipe_box.objects = items

    @locked
    def _on_change(self):
        self.validate()

    # ------------------------------------------------------------------ validation
    def _values(self, keys, problems):
        out = {}
        for key in keys:
            try:
                out[key] = pm.FIELDS[key].check(self.inputs[key].value)
            except InputError as exc:
                problems[key] = str(exc)
        return out

    def pipe_spec(self, problems):
        """The :class:`PipeSpec` of the fields (None when one is refused; ``problems`` gets the messages)."""
        key = pm.KINDS[self.kind.value]
        n = len(problems)
        values = self._values(pm.KIND_FIELDS[key], problems)
        points = ()
        table = {"waypoints": self.waypoints, "seabed": self.seabed}.get(key)
        if table is not None:
            try:
                points = table.points()
            except InputError as exc:
                problems[f"{key}_table"] = str(exc)
        if len(problems) > n:
            return None
        return pm.PipeSpec(key, tuple(sorted(values.items())), points)

    def validate(self):
        """Check every field, mark the refused ones, say why, and redraw the pipe when it is valid.

        Returns
        -------
        (TrackingSpec or None, problems dict)
        """
        problems = {}
        pipe_spec = self.pipe_spec(problems)
        pipe = None
        if pipe_spec is not None:
            try:
                pipe = pm.build_pipe(pipe_spec)
            except rda.RDAError as exc:     # e.g. a radius that does not fit between waypoints
                target = {"s_bend": "radius", "waypoints": "wp_radius", "seabed": "seabed_table"}.get(
                    pipe_spec.kind, "length")
                problems[target] = f"Pipe: {exc}"
        values = self._values(pm.TRACKING_FIELDS, problems)
        spec = None
        if pipe is not None:
            try:
                spec = pm.TrackingSpec(self.vehicle.value, self.controller.value, pipe_spec, values["lookahead"],
                                       values["speed"], values["integral"], values["current_speed"],
                                       values["current_direction"], values["duration"],
                                       values["shift"]) if len(values) == len(pm.TRACKING_FIELDS) else None
                if spec is not None:
                    spec.guidance(pipe)      # the core's own checks of the guidance
            except rda.RDAError as exc:
                problems["guidance"] = f"Guidance: {exc}"
                spec = None
        self.problems = problems
        self._mark(problems)
        if problems:
            self.check.show("Fix before running (nothing is run until then):\n" + "\n".join(problems.values()),
                            "warning")
        else:
            self.check.clear()
        if pipe is not None:
            self._show_pipe(pipe, pipe_spec, values)
        return (None if problems else spec), problems

    def _mark(self, problems):
        for key, box in self.inputs.items():
            self._mark_one(box, key in problems)
        for key, table in (("waypoints_table", self.waypoints), ("seabed_table", self.seabed)):
            self._mark_one(table.table, key in problems)

    @staticmethod
    def _mark_one(widget, bad):
        classes = [c for c in widget.css_classes if c != "rda-invalid"]
        if bad:
            classes.append("rda-invalid")
        if classes != list(widget.css_classes):
            widget.css_classes = classes

    def _show_pipe(self, pipe, pipe_spec, values):
        speed = values.get("speed")
        eta = f"; at {speed:g} m/s about {pipe.length / speed:.0f} s along it" if speed else ""
        self.pipe_note.object = (f'<p class="rda-pipeline-note" data-length="{pipe.length!r}"><b>Pipe</b>: '
                                 f'{esc(pipe.description)}, {pipe.length:.4g} m long{esc(eta)}. The vehicle starts '
                                 f'at rest at the origin, at the surface, heading north.</p>')
        if pipe_spec == self._shown_pipe:
            return
        self._shown_pipe = pipe_spec
        _, P = pipe.sample(max(200, min(2000, int(pipe.length * 4))))
        self.plots.show_pipe(P[:, 0].tolist(), P[:, 1].tolist(), P[:, 2].tolist())
        if self.result is not None:      # the run shown was on another pipe
            self.plots.clear_run()
            self.view3d.show(None)
            self.metrics.object = metrics_html(None, self.runs)
            self.summary.object = (f'<span class="rda-pipeline-summary" data-runs="{self.runs}">The pipe changed: '
                                   f'press Run tracking (run {self.runs} is in the CSV until then).</span>')

    def spec(self):
        """The run the page describes (:class:`TrackingSpec`), or an InputError naming every refused field."""
        spec, problems = self.validate()
        if problems:
            raise InputError("; ".join(problems.values()))
        return spec

    # ------------------------------------------------------------------ running
    async def run(self, event=None):
        """Run the tracking in a worker process and show it (the previous run stays on failure)."""
        if self.job.running:
            return
        try:
            spec = await run_locked(self.spec)
        except Exception as exc:  # noqa: BLE001 - a user error names the field; anything else is a bug
            await run_locked(self.job.fail, describe("Settings", exc), "danger")
            return
        await self.job.run(pm.tracking_job, (spec,), on_part=self._on_part,
                           done=f"Done: {spec.t_final:g} s of {spec.controller} on {spec.vehicle}.")

    def cancel(self):
        self.job.cancel()

    def _on_part(self, part):
        if isinstance(part, str):
            with_document_lock(self._set_csv, part, on_error=self.internal_error)
        else:
            with_document_lock(self._show_result, part, on_error=self.internal_error)

    def _set_csv(self, text):
        self.csv = text
        self.download.disabled = False

    def _show_result(self, out):
        self.result = out
        self.csv = None
        self.download.disabled = True
        self.plots.show_run(out)
        self.view3d.show(out["view"])
        self.runs += 1
        self.metrics.object = metrics_html(out["metrics"], self.runs)
        i = out["info"]
        self.summary.object = (f'<span class="rda-pipeline-summary" data-runs="{self.runs}">Run {self.runs}: '
                               f'{esc(i["vehicle"])}, {esc(i["pipe"])}; {i["samples"]} samples to t = '
                               f'{i["t_end"]:g} s, {i["nfev"]} evaluations, {i["wall_time"]:.2f} s.</span>')

    def internal_error(self, exc):
        """A callback failed unexpectedly: a message with a reference; the page stays usable."""
        self.job.fail(describe("Pipeline page", exc))

    @locked
    def _on_load(self):
        jobs.warm_up()

    def _csv(self):
        return None if self.csv is None else io.StringIO(self.csv)

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        f = self.inputs
        title = partial(panes.HTML, sizing_mode="stretch_width")
        left = pn.Column(
            title('<h3 class="rda-section-title">Pipe</h3>'), self.kind, self.pipe_box, self.pipe_note,
            title('<h3 class="rda-section-title">Vehicle and controller</h3>'), self.vehicle, self.vehicle_note,
            self.controller, self.controller_note,
            title('<h3 class="rda-section-title">Guidance (LOS / ILOS) and current</h3>'),
            pn.FlexBox(f["lookahead"], f["speed"], f["integral"], f["shift"], f["current_speed"],
                       f["current_direction"], f["duration"], sizing_mode="stretch_width"),
            _note("ILOS gain 0: plain LOS. Set-point shift: the ILOS integral also moves the position set point "
                  "across the pipe, integral action for a controller without it (SlidingMode: 0.5 holds a "
                  "0.2 m/s cross current). Current direction: where the water flows towards, clockwise from "
                  "north (90 deg: towards the east, a cross current on a pipe along north)."),
            self.check, self.job, self.download, width=440)
        right = pn.Column(self.summary, self.plots.panes[0],
                          self.plots.panes[1], self.plots.panes[2],
                          self.plots.altitude_box,
                          title('<h3 class="rda-section-title">3-D view</h3>'), self.view3d,
                          title('<h3 class="rda-section-title">Metrics</h3>'), self.metrics,
                          sizing_mode="stretch_width", min_width=420)
        return pn.Row(left, right, sizing_mode="stretch_width")
