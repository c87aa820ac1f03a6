"""The Scope page: the six-DOF comparison of several runs and a run's body <-> earth transformation.

Runs come from this page's session (a step to a set point, simulated in a worker
process) or from uploaded CSVs written by ``SimulationResult.to_csv`` (the
Simulate and Pipeline pages' downloads).  An upload is refused in the browser
above the upload limit, parsed in a worker process, and a hostile file gives a
message naming it; the runs already added are kept.  Compare overlays the chosen
DOFs (resampled on one time grid of the runs' overlap, :func:`rda.scope.compare`),
draws each run's difference from the reference run and tabulates the metrics
per DOF; the body/earth section shows one run's velocities and forces in body
axes and as NED vectors (:mod:`rda_core.scope`) and the round trip's error.
Every number comes from ``rda_core`` (:mod:`rda_app.components.pipeline_scope`).
"""

import io
import math
from functools import partial

import panel as pn
import param
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

from rda_app import jobs
from rda_app.components import panes
from rda_app.components import pipeline_model as pm
from rda_app.components import pipeline_scope as ps
from rda_app.components.errors import InputError, describe
from rda_app.components.job_panel import JobPanel
from rda_app.components.text import Message, esc
from rda_app.components.upload import MAX_UPLOAD_BYTES, TextFileInput, human_size
from rda_app.document import locked, run_locked, with_document_lock

JOB_KIND = "scope"
CHECK_TIMEOUT = 20.0
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf")
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"
NOTE_CSS = ".rda-scope-note { font-size: 0.8rem; color: #555; line-height: 1.25; margin: 0; }"
TABLE_CSS = """
table.rda-scope-metrics { border-collapse: collapse; font-size: 0.8rem; width: 100%; }
table.rda-scope-metrics td, table.rda-scope-metrics th { padding: 2px 6px; border-bottom: 1px solid #dee2e6;
  text-align: left; }
table.rda-scope-metrics td.v { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
"""
#: (key, title, low, high, default) of the simulated run's fields
FIELDS = (("x", "Set point x north [m]", -100.0, 100.0, 1.0), ("y", "Set point y east [m]", -100.0, 100.0, 0.0),
          ("z", "Set point z depth [m]", -10.0, 500.0, 1.0), ("psi_deg", "Set point psi [deg]", -180.0, 180.0, 30.0),
          ("t_final", "Duration [s]", 1.0, 600.0, 60.0))


def _note(text):
    return panes.HTML(f'<p class="rda-scope-note">{text}</p>', sizing_mode="stretch_width", stylesheets=[NOTE_CSS])


def _number(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return "not settled" if math.isinf(value) else f"{value:.4g}"


def metrics_html(rows):
    """The comparison's metrics per DOF and run (labels escaped: a file name is user text)."""
    if not rows:
        return '<p class="rda-scope-nometrics"><i>No comparison yet.</i></p>'
    body = "".join(
        f'<tr data-dof="{esc(r["dof"])}" data-run="{r["index"]}"><td>{esc(r["dof"])} [{esc(r["unit"])}]</td>'
        f'<td title="{esc(r["run"])}">{r["index"] + 1}</td>'
        f'<td class="v">{_number(r["overshoot"])}</td><td class="v">{_number(r["settling_time"])}</td>'
        f'<td class="v">{_number(r["IAE"])}</td><td class="v" data-value="{r["max_diff"]!r}">'
        f'{_number(r["max_diff"])}</td><td class="v">{_number(r["rms_diff"])}</td></tr>'
        for r in rows)
    return ('<table class="rda-scope-metrics"><thead><tr><th>DOF [unit]</th><th>Run</th><th>Overshoot [%]</th>'
            '<th>Settling [s]</th><th>IAE [unit s]</th><th>max |diff|</th><th>RMS diff</th></tr>'
            f'</thead><tbody>{body}</tbody></table>')


def _figure(title, ylabel, height=190):
    fig = figure(title=title, height=height, sizing_mode="stretch_width", tools=TOOLS, x_axis_label="t [s]",
                 y_axis_label=ylabel)
    fig.toolbar.logo = None
    return fig


def _overlay(name, title, unit, t, rows, labels, skip=None):
    src = ColumnDataSource({"t": t, **{f"r{k}": v for k, v in enumerate(rows)}}, name=name)
    fig = _figure(title, f"[{unit}]")
    for k, label in enumerate(labels):
        if k != skip:
            fig.line("t", f"r{k}", source=src, color=COLORS[k % len(COLORS)], line_width=2,
                     legend_label=f"{k + 1}: {label.split(':')[0][:28]}")
    if fig.legend:
        fig.legend[0].click_policy = "hide"
        fig.legend[0].label_text_font_size = "8pt"
    return pn.pane.Bokeh(fig, sizing_mode="stretch_width")


def _frames_figure(kind, frames):
    f = frames[kind]
    body_names, ned_names, unit = (("u", "v", "w"), ("x'", "y'", "z'"), "m/s") if kind == "velocity" else \
        (("X", "Y", "Z"), ("F_N", "F_E", "F_D"), "N")
    data = {"t": frames["t"]}
    for i in range(3):
        data[f"b{i}"] = [row[i] for row in f["body"]]
        data[f"e{i}"] = [row[i] for row in f["earth"]]
    src = ColumnDataSource(data, name=f"rda-scope-frames-{kind}")
    fig = _figure(f"{kind.capitalize()}: body axes (solid) and NED (dashed)", f"[{unit}]", height=220)
    for i in range(3):
        fig.line("t", f"b{i}", source=src, color=COLORS[i], line_width=2, legend_label=f"{body_names[i]} (body)")
        fig.line("t", f"e{i}", source=src, color=COLORS[i], line_width=2, line_dash="dashed",
                 legend_label=f"{ned_names[i]} (NED)")
    fig.legend[0].click_policy = "hide"
    fig.legend[0].label_text_font_size = "8pt"
    return pn.pane.Bokeh(fig, sizing_mode="stretch_width")


class ScopePage(pn.viewable.Viewer):
    """UI state of the Scope page for one session.

    Attributes
    ----------
    runs : list of (label, csv text)
        The runs to compare (simulated here or uploaded), in order.
    result : dict or None
        The last comparison (:func:`rda_app.components.pipeline_scope.compare_job`).
    comparisons : int
        Comparisons shown so far (``data-comparisons`` of the summary line).
    """

    runs = param.List(default=[])
    result = param.Parameter(default=None)
    comparisons = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        ok, _ = pm.vehicles()
        self.vehicle = pn.widgets.Select(label="Vehicle", options=ok, value="rrc_rov2" if "rrc_rov2" in ok.values()
                                         else next(iter(ok.values())), sizing_mode="stretch_width",
                                         css_classes=["rda-scope-vehicle"])
        self.controller = pn.widgets.Select(label="Controller (default_for gains)", sizing_mode="stretch_width",
                                            css_classes=["rda-scope-controller"])
        self.inputs = {key: pn.widgets.FloatInput(label=title, value=default, width=190,
                                                  css_classes=["rda-scope-field", f"rda-scope-{key}"])
                       for key, title, _, _, default in FIELDS}
        self.add_job = JobPanel("Add simulated run", JOB_KIND, prefix="rda-scope-add", what="Run",
                                idle="Simulate a step to the set point and add it to the runs.")
        self.add_job.button.on_click(self.add_run)
        self.upload = TextFileInput(label=f"Or upload a run's CSV (rda to_csv, at most {human_size(MAX_UPLOAD_BYTES)})",
                                    accept=".csv,text/csv", css_classes=["rda-scope-upload"])
        self.upload.param.watch(self._on_upload, "upload")
        self.upload.param.watch(self._on_refused, "refused")
        self.upload_message = Message(kind="danger", css_classes=["rda-scope-upload-error"])
        self.runs_pane = panes.HTML(sizing_mode="stretch_width", css_classes=["rda-scope-runs"])
        self.remove = pn.widgets.Button(label="Remove last run", css_classes=["rda-scope-remove"])
        self.remove.on_click(lambda e: self._remove_last())
        self.dofs = pn.widgets.CheckButtonGroup(options=list(ps.DOFS), value=["x", "z", "psi"], color="primary",
                                                variant="outline", css_classes=["rda-scope-dofs"],
                                                sizing_mode="stretch_width")
        self.reference = pn.widgets.Select(label="Reference run (differences against it)", options={},
                                           sizing_mode="stretch_width", css_classes=["rda-scope-reference"])
        self.frame_run = pn.widgets.Select(label="Body <-> earth of run", options={}, sizing_mode="stretch_width",
                                           css_classes=["rda-scope-frame-run"])
        self.compare_job = JobPanel("Compare", JOB_KIND, prefix="rda-scope-compare", what="Comparison",
                                    idle="Add runs, choose DOFs and press Compare.")
        self.compare_job.button.on_click(self.compare)
        self.download = pn.widgets.FileDownload(callback=self._csv, filename="rda_comparison.csv",
                                                label="Download comparison CSV", disabled=True, color="light",
                                                css_classes=["rda-scope-download"])
        self.summary = panes.HTML('<span class="rda-scope-summary" data-comparisons="0">No comparison yet.</span>',
                                    sizing_mode="stretch_width")
        self.plots = pn.Column(sizing_mode="stretch_width")
        self.metrics = panes.HTML(metrics_html(None), sizing_mode="stretch_width", stylesheets=[TABLE_CSS])
        self.frames_note = panes.HTML(sizing_mode="stretch_width", css_classes=["rda-scope-frames-note"])
        self.frames = pn.Column(sizing_mode="stretch_width")
        self.vehicle.param.watch(lambda e: self._offer_controllers(), "value")
        self._checks = 0
        self._offer_controllers()
        self._show_runs()
        if pn.state.curdoc is not None and pn.state.curdoc.session_context is not None:
            pn.state.onload(self._on_load)

    # ------------------------------------------------------------------ runs
    def _offer_controllers(self):
        ok, _ = pm.controllers(self.vehicle.value)
        names = list(ok)
        keep = self.controller.value if self.controller.value in names else (
            "NonlinearPID" if "NonlinearPID" in names else names[0])
        self.controller.options = names
        self.controller.value = keep

    def spec(self):
        """The simulated run the fields describe, or an InputError naming each refused field."""
        bad, values = [], {}
        for key, title, low, high, _ in FIELDS:
            v = self.inputs[key].value
            if v is None or not isinstance(v, (int, float)) or not math.isfinite(v) or not low <= v <= high:
                bad.append(f"{title}: must be between {low:g} and {high:g}, got {v}")
            else:
                values[key] = float(v)
        if self.controller.value not in pm.controllers(self.vehicle.value)[0]:
            bad.append(f"Controller: {self.controller.value!r} does not apply to {self.vehicle.value}")
        if bad:
            raise InputError("; ".join(bad))
        return ps.RunSpec(self.vehicle.value, self.controller.value, **values)

    def _full(self):
        if len(self.runs) >= ps.MAX_RUNS:
            raise InputError(f"at most {ps.MAX_RUNS} runs are compared; remove one first")

    async def add_run(self, event=None):
        """Simulate the run of the fields in a worker process and add it."""
        if self.add_job.running:
            return
        try:
            spec = await run_locked(self.spec)
            self._full()
        except Exception as exc:  # noqa: BLE001 - a user error names the field
            await run_locked(self.add_job.fail, describe("Run", exc), "warning")
            return
        parts = await self.add_job.run(ps.run_job, (spec,), done=f"Added: {spec.label()}.")
        if parts:
            await run_locked(self._add, parts[0]["label"], parts[0]["csv"])

    def _add(self, label, text):
        labels = {lab for lab, _ in self.runs}
        base, n = label, 2
        while label in labels:
            label, n = f"{base} ({n})", n + 1
        self.runs = self.runs + [(label, text)]
        self._show_runs()

    @locked
    def _remove_last(self):
        self.runs = self.runs[:-1]
        self._show_runs()

    def _show_runs(self):
        items = "".join(f'<li data-run="{k}">{k + 1}: {esc(label)}</li>' for k, (label, _) in enumerate(self.runs))
        self.runs_pane.object = (f'<div class="rda-scope-runlist" data-count="{len(self.runs)}"><b>Runs</b> '
                                 f'({len(self.runs)} of at most {ps.MAX_RUNS})'
                                 + (f'<ol>{items}</ol>' if items else '<p><i>None yet.</i></p>') + '</div>')
        options = {f"{k + 1}: {label[:50]}": k for k, (label, _) in enumerate(self.runs)}
        for sel in (self.reference, self.frame_run):
            keep = sel.value if sel.value in options.values() else 0
            sel.options = options
            sel.value = keep if options else None
        self.remove.disabled = not self.runs

    async def check_upload(self, text, filename):
        """Parse an uploaded CSV in a worker process; add it, or say why not (the latest upload wins)."""
        self._checks += 1
        mine = self._checks
        try:
            self._full()
            await run_locked(self.upload_message.clear)
            parts = await jobs.Job(JOB_KIND).run(ps.check_job, (filename, text), timeout=CHECK_TIMEOUT)
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message
            if mine == self._checks:
                await run_locked(self.upload_message.show, describe("Upload", exc).rstrip(".") +
                                 ". The runs already added are kept.", "danger")
            return False
        if mine != self._checks:
            return False
        info = parts[0]
        await run_locked(self._add, filename, text)
        await run_locked(self.upload_message.show, f"CSV {filename}: {info['rows']} rows, {info['columns']} columns, "
                                                   f"to t = {info['t_end']:g} s: added.", "success")
        return True

    async def _on_upload(self, event):
        data = event.new
        if data:
            await self.check_upload(str(data.get("text", "")), str(data.get("filename") or "upload.csv"))

    @locked
    def _on_refused(self, event):
        data = event.new
        if data:
            self._checks += 1
            self.upload_message.show(f"CSV {data.get('filename') or 'upload'}: {data.get('reason', 'refused')}. "
                                     "The runs already added are kept.", "danger")

    # ------------------------------------------------------------------ comparison
    async def compare(self, event=None):
        """Compare the runs on the chosen DOFs in a worker process and show it (the previous one stays on failure)."""
        if self.compare_job.running:
            return
        runs, dofs = list(self.runs), tuple(d for d in ps.DOFS if d in self.dofs.value)
        reference, frame_run = self.reference.value or 0, self.frame_run.value or 0
        await self.compare_job.run(ps.compare_job, (runs, dofs, reference, frame_run), on_part=self._on_part,
                                   done=f"Compared {len(runs)} run(s) on {', '.join(dofs)}.")

    def _on_part(self, part):
        with_document_lock(self._show, part, on_error=self.internal_error)

    def _show(self, out):
        self.result = out
        self.comparisons += 1
        t, labels, ref = out["t"], out["labels"], out["reference"]
        items = []
        for d in out["dofs"]:
            unit = out["units"][d]
            items.append(_overlay(f"rda-scope-values-{d}", f"{d}: the runs", unit, t, out["values"][d], labels))
            if len(labels) > 1:
                items.append(_overlay(f"rda-scope-diff-{d}", f"{d}: run minus run {ref + 1} (reference)", unit, t,
                                      out["differences"][d], labels, skip=ref))
        self.plots.objects = items
        self.metrics.object = metrics_html(out["metrics"])
        f = out["frames"]
        trips = "; ".join(f"{kind}: {f[kind]['round_trip']:.1e}" for kind in ("velocity", "force") if kind in f)
        self.frames_note.object = (
            f'<p class="rda-scope-note" data-samples="{f["samples"]}">Run {esc(f["label"])}: '
            'velocities nu = (u, v, w) in body axes and eta\' = J(eta) nu in NED; forces tau = (X, Y, Z) in body axes '
            f'and R(Theta) tau in NED (Fossen 2021, ch. 2). Largest round-trip error body -> NED -> body: '
            f'{esc(trips) or "n/a (no velocity/force columns)"}. Plotted on {len(f["t"])} of {f["samples"]} '
            'samples.</p>')
        self.frames.objects = [_frames_figure(kind, f) for kind in ("velocity", "force") if kind in f]
        self.download.disabled = False
        self.summary.object = (f'<span class="rda-scope-summary" data-comparisons="{self.comparisons}">Comparison '
                               f'{self.comparisons}: {len(labels)} run(s) resampled on {len(t)} times from '
                               f'{t[0]:g} s to {t[-1]:g} s (the runs\' overlap).</span>')

    def internal_error(self, exc):
        """A callback failed unexpectedly: a message with a reference; the page stays usable."""
        self.compare_job.fail(describe("Scope page", exc))

    @locked
    def _on_load(self):
        jobs.warm_up()

    def _csv(self):
        return None if self.result is None else io.StringIO(self.result["csv"])

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        title = partial(panes.HTML, sizing_mode="stretch_width")
        left = pn.Column(
            title('<h3 class="rda-section-title">Runs</h3>'),
            self.vehicle, self.controller, pn.FlexBox(*self.inputs.values(), sizing_mode="stretch_width"),
            self.add_job, self.upload, self.upload_message, self.runs_pane, self.remove,
            title('<h3 class="rda-section-title">Compare</h3>'), self.dofs, self.reference, self.frame_run,
            _note("Angles are shown in degrees. CSVs are those of the Download CSV buttons (rda's to_csv); "
                  "runs are compared on their common time span."),
            self.compare_job, self.download, width=440)
        right = pn.Column(self.summary, self.plots,
                          title('<h3 class="rda-section-title">Metrics per DOF</h3>'), self.metrics,
                          title('<h3 class="rda-section-title">Body &lt;-&gt; earth (NED)</h3>'), self.frames_note,
                          self.frames, sizing_mode="stretch_width", min_width=420)
        return pn.Row(left, right, sizing_mode="stretch_width")
