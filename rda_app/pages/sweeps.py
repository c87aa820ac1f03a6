"""The Sweeps page: Monte Carlo, worst case and parameter grids of a vehicle and controller, at scale.

The page collects the sweep (:mod:`rda_app.components.sweeps_model`), refuses sizes beyond
this server's limits up front, and runs it as a ``"sweep"`` job (:class:`JobPanel`): in the
server's bounded worker pool, or on the Dask cluster named by ``RDA_DASK_SCHEDULER``.  The
job sends each chunk's results as the chunk finishes; the histogram of the chosen metric and
the failure rate with its confidence band (:mod:`rda_app.components.sweeps_plots`) grow as
they arrive.  Cancel (or closing the tab) stops the sweep, on the cluster too; the results
received so far stay on the page.
"""

import panel as pn
import param

from rda_app.components import controllers, panes
from rda_app.components import sweeps_model as sm
from rda_app.components.errors import describe
from rda_app.components.job_panel import JobPanel
from rda_app.components.sweeps_plots import SweepPlots
from rda_app.components.text import esc
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import run_locked, with_document_lock

BOUND_DEFAULTS = {"M": 20.0, "D": 30.0, "g": 10.0}
GRID_DEFAULTS = {"mass": "0.8, 1, 1.2", "damping": "0.7, 1, 1.3"}


class SweepsPage(pn.viewable.Viewer):
    """UI state of the Sweeps page for one session."""

    runs = param.Integer(default=0, doc="Sweeps that ended (done, failed or cancelled).")

    def __init__(self, **params):
        super().__init__(**params)
        self.picker = VehiclePicker()
        self.controller = pn.widgets.Select(label="Controller (its default gains)", sizing_mode="stretch_width")
        self.kind = pn.widgets.Select(label="Sweep", options=sm.KINDS, value="monte_carlo",
                                      sizing_mode="stretch_width")
        self.t_final = pn.widgets.FloatInput(label="Duration [s]", value=100.0, step=10.0, start=0.0,
                                             sizing_mode="stretch_width")
        self.samples = pn.widgets.IntInput(label="Samples", value=500, step=100, start=1, sizing_mode="stretch_width")
        self.seed = pn.widgets.IntInput(label="Seed", value=0, step=1, start=0, sizing_mode="stretch_width")
        self.bounds = {g: pn.widgets.FloatInput(label=f"Uncertainty of the {label} [+-%]", value=BOUND_DEFAULTS[g],
                                                step=5.0, start=0.0, sizing_mode="stretch_width")
                       for g, label in sm.BOUND_GROUPS.items()}
        self.grid = {g: pn.widgets.TextInput(label=f"Grid: {g} factors", value=GRID_DEFAULTS[g],
                                             sizing_mode="stretch_width") for g in sm.GRID_GROUPS}
        self.dof = pn.widgets.Select(label="DOF", options=list(sm.DOFS), value="z", width=90)
        self.metric = pn.widgets.Select(label="Metric", options=sm.METRICS, value="overshoot",
                                        sizing_mode="stretch_width")
        self.max_overshoot = pn.widgets.FloatInput(label="Pass: overshoot <= [%]", value=10.0, step=5.0, start=0.0,
                                                   sizing_mode="stretch_width")
        self.max_settling = pn.widgets.FloatInput(label="and settling <= [s]", value=60.0, step=10.0, start=0.0,
                                                  sizing_mode="stretch_width")
        self.job = JobPanel("Run sweep", "sweep", prefix="rda-sweeps", what="Sweep",
                            idle="Choose a sweep and press Run sweep.")
        self.where = panes.HTML(self._where_html(), sizing_mode="stretch_width")
        self.plots = SweepPlots()
        self.size = 0
        self.summary = panes.HTML(self._summary_html(), sizing_mode="stretch_width")
        self.results = pn.Column(self.summary, sizing_mode="stretch_width")
        self.job.button.on_click(self.run)
        self.kind.param.watch(lambda e: self._show_fields(), "value")
        self.picker.param.watch(lambda e: self._offer(), "vehicle")
        self._offer()
        self._show_fields()

    # ------------------------------------------------------------------ fields
    def _offer(self):
        """The controllers that apply to the chosen vehicle (PID first when it applies)."""
        vehicle = self.picker.vehicle
        names = list(controllers.offered(vehicle)[0]) if vehicle is not None else []
        keep = self.controller.value if self.controller.value in names else ("PID" if "PID" in names else None)
        self.controller.options = names
        self.controller.value = keep if keep is not None else (names[0] if names else None)

    def _show_fields(self):
        kind = self.kind.value
        self.samples.visible = self.seed.visible = kind == "monte_carlo"
        for w in self.bounds.values():
            w.visible = kind != "grid"
        for w in self.grid.values():
            w.visible = kind == "grid"

    @staticmethod
    def _where_html():
        address = sm.scheduler_address()
        lim = sm.LIMITS["dask" if address else "local"]
        where = (f"the Dask cluster at <code>{esc(address)}</code>" if address else
                 f"this server's worker pool (chunks of {sm.LOCAL_CHUNK}; set {sm.SCHEDULER_ENV} for a cluster)")
        return (f'<p class="rda-sweeps-where"><small>Runs on {where}. At most {lim["samples"]:,} samples and '
                f'{lim["sample_seconds"]:.3g} sample-seconds per sweep.</small></p>')

    def spec(self):
        """The job's :class:`~rda_app.components.sweeps_model.SweepSpec`, checked (InputError names the field)."""
        return sm.build_spec(self.picker.source, self.picker.vehicle, self.controller.value, self.kind.value,
                             self.t_final.value, self.samples.value, self.seed.value,
                             {g: w.value for g, w in self.bounds.items()},
                             {g: w.value for g, w in self.grid.items()}, self.dof.value, self.metric.value,
                             self.max_overshoot.value, self.max_settling.value)

    # ------------------------------------------------------------------ running
    async def run(self, event=None):
        """Check the fields, then run the sweep as a job; chunks are plotted as they arrive."""
        if self.job.running:
            return
        try:
            spec = await run_locked(self.spec)
        except Exception as exc:  # noqa: BLE001 - shown to the user, field named
            await run_locked(self.job.fail, describe("Sweep", exc))
            return
        await run_locked(self._begin, spec)
        parts = await self.job.run(sm.sweep_job, (spec,), on_part=self._on_part)
        done = [p for p in parts or () if p["type"] == "done"]
        await run_locked(self._end, done[0] if done else None)

    def _begin(self, spec):
        self.size = spec.size
        label = next(k for k, v in sm.METRICS.items() if v == spec.metric)
        self.plots.reset(f"{spec.dof} {label}")
        self.summary.object = self._summary_html()

    def _on_part(self, part):
        if part["type"] == "chunk":
            with_document_lock(self._add, part)

    def _add(self, part):
        self.plots.add(part)
        self.summary.object = self._summary_html()
        if len(self.results) == 1:              # the figures appear with the first data
            self.results.extend([pn.pane.Bokeh(self.plots.histogram, sizing_mode="stretch_width"),
                                 pn.pane.Bokeh(self.plots.failure, sizing_mode="stretch_width")])

    def _end(self, done):
        self.runs += 1
        self.summary.object = self._summary_html(done)

    def _summary_html(self, done=None):
        p = self.plots
        n, failed, total = p.n, p.failed, self.size
        attrs = f'data-n="{n}" data-failed="{failed}" data-chunks="{p.chunks}" data-runs="{self.runs}"'
        if n == 0:
            return f'<p class="rda-sweeps-summary" {attrs}>No sweep results yet.</p>'
        rate, low, high = sm.failure_summary(failed, n)
        text = (f"{n:,} of {total:,} judged; {failed:,} failed: failure rate {100 * rate:.3g} % "
                f"(95 % interval {100 * low:.3g} to {100 * high:.3g} %).")
        if p.non_finite:
            text += f" {p.non_finite:,} values are not finite (never settled) and are not in the histogram."
        if done is not None:
            text += f" Ran on {done['where']} in {done['seconds']:.1f} s."
        return f'<p class="rda-sweeps-summary" {attrs}>{esc(text)}</p>'

    def __panel__(self):
        specs = pn.Row(self.max_overshoot, self.max_settling, sizing_mode="stretch_width")
        controls = pn.Column("## Sweeps", self.picker, self.controller, self.kind, self.t_final, self.samples,
                             self.seed, *self.bounds.values(), *self.grid.values(),
                             pn.Row(self.dof, self.metric, sizing_mode="stretch_width"), specs, self.job,
                             self.where, width=340)
        return pn.Row(controls, self.results, sizing_mode="stretch_width")
