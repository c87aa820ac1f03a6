"""The Controller tuner page: gains as sliders, live response and metrics, auto-tune, robustness.

Everything numeric comes from ``rda_core`` through
:mod:`rda_app.components.tuner_model`: ``rda.simulate`` and
``rda.control.metrics.response_metrics`` for the live response (about 25 ms
for the paper's 100 s scenario, as a "response" job in the session's warm
worker, :class:`rda_app.jobs.WarmWorker`; a newer slider position supersedes
a running one and its results are dropped; the run's CSV is made only when
its download is clicked), ``rda.tuning.tune``,
``rda.robustness.monte_carlo`` and ``rda.robustness.worst_case``, all in worker
processes (:class:`rda_app.jobs.Job`, progress and Cancel).  Outside a server (tests, notebooks) the live response
is computed at once, in this process.
"""

import io
import json
import math
from functools import partial

import panel as pn
import param
import tomli_w

import rda_core as rda
from rda_app import jobs
from rda_app.components import controllers, panes
from rda_app.components import tuner_model as tm
from rda_app.components.controllers import for_worker
from rda_app.components.errors import USER_ERRORS, InputError, describe
from rda_app.components.shown import show_only
from rda_app.components.text import Message, esc
from rda_app.components.tuner_gains import GainEditor
from rda_app.components.tuner_plots import EnvelopePlots, ResponsePlots
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import with_document_lock

#: reason given to a response job that newer settings replaced
SUPERSEDED = "superseded by newer settings"
#: how often a response job's worker is polled [s] (a live response takes tens of ms)
RESPONSE_POLL = 0.005
SETPOINT_FIELDS = (("x_d", "m"), ("y_d", "m"), ("z_d", "m"), ("phi_d", "deg"), ("theta_d", "deg"), ("psi_d", "deg"))
#: table style inside the HTML panes (their shadow DOM does not see the page's CSS)
TABLE_CSS = (":host { width: 100%; } "
             "table { border-collapse: collapse; font-size: 0.78rem; width: 100%; table-layout: auto; } "
             "th, td { padding: 2px 3px; border-bottom: 1px solid #e3e8ee; text-align: right; "
             "font-variant-numeric: tabular-nums; } "
             "td { white-space: nowrap; } th { font-weight: 600; vertical-align: bottom; } "
             "td:first-child, th:first-child { text-align: left; }")
PAPER_NOTE = ("**Paper preset**: RRC ROV II, the paper's PID (Kp = [11, 11, 9, 1], Ki = [2, 4, 1, 2], "
              "Kd = [1, 1, 2, 1]), set point [0.5, 0, 1, 0, 0, 0], 100 s. Heave overshoots by about 68 %; "
              "press **Auto-tune** to meet overshoot <= 10 % and 2 % settling <= 60 s.")


def _in_server():
    doc = pn.state.curdoc
    return doc is not None and doc.session_context is not None


def _message(exc):
    """The message of a settings error that already names its field (else ``describe``)."""
    return str(exc) if isinstance(exc, USER_ERRORS) else describe("Settings", exc)


def _fmt(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "&ndash;"
    if isinstance(v, float) and math.isinf(v):
        return "not settled" if v > 0 else "-inf"
    return f"{v:.3g}".replace("e-0", "e-").replace("e+0", "e+")


def metrics_html(metrics, css="rda-tuner-metrics"):
    """The metrics table (one row per DOF) and the actuator line, as HTML."""
    rows, act = tm.metrics_rows(metrics)
    head = "".join(f'<th title="{label}">{tm.METRIC_HEADERS.get(label, label)}</th>' for _, label in tm.METRIC_COLUMNS)
    body = "".join("<tr><td><b>" + r[0] + "</b></td>" + "".join(f"<td>{_fmt(v)}</td>" for v in r[1:]) + "</tr>"
                   for r in rows)
    extra = ", ".join(f"{label}: {_fmt(act[k])}" for k, label in tm.ACTUATOR_COLUMNS if k in act)
    return (f'<table class="rda-table {css}"><thead><tr><th>DOF</th>{head}</tr></thead><tbody>{body}</tbody>'
            f'</table><p class="rda-tuner-actuators">{extra}</p>')


class TunerPage(pn.viewable.Viewer):
    """UI state of the Controller tuner for one session.

    Attributes
    ----------
    response : rda_app.components.tuner_model.Response or None
        The last successful run (kept when a later change fails).
    runs : int
        Successful runs shown (also ``data-runs`` of the status line).
    """

    response = param.Parameter(default=None)
    runs = param.Integer(default=0)
    tuning = param.Boolean(default=False)
    robust_running = param.Boolean(default=False)

    def __init__(self, **params):
        super().__init__(**params)
        self._hold = True
        self._response_job = None
        self._response_seq = 0   # the latest response request; parts of older ones are dropped
        self._shown = None       # (ResponseSpec, SimulationResult or None) of the shown run, for its CSV
        self._tune_job = None
        self._robust_job = None
        self.tune_result = None
        self.monte_carlo_result = None
        self.worst_case_result = None
        self.picker = VehiclePicker()
        self.kind = pn.widgets.Select(label="Controller", options=self._offered(), value="PID",
                                      sizing_mode="stretch_width", css_classes=["rda-tuner-kind"])
        self.choice_note = Message(kind="info", css_classes=["rda-tuner-choice"])
        self.preset = pn.widgets.Button(label="Paper preset", color="success", css_classes=["rda-tuner-preset"])
        self.setpoint_widgets = [pn.widgets.FloatInput(label=f"{n} [{u}]", value=v, width=78)
                                 for (n, u), v in zip(SETPOINT_FIELDS, tm.PAPER_SETPOINT)]
        self.setpoint_rows = (pn.Row(*self.setpoint_widgets[:3]), pn.Row(*self.setpoint_widgets[3:]))
        self.duration = pn.widgets.FloatInput(label="Duration [s]", value=tm.PAPER_T_FINAL, start=0.0, width=90)
        self.reference = pn.widgets.Select(label="Reference shape", options=tm.REFERENCES, value="step", width=160)
        self.ref_omega = pn.widgets.FloatInput(label="omega [rad/s]", value=0.2, step=0.05, width=95)
        self.gains = GainEditor()
        self.pin_button = pn.widgets.Button(label="Pin run", color="light", css_classes=["rda-tuner-pin"])
        self.unpin_button = pn.widgets.Button(label="Clear pin", color="light", disabled=True)
        self.alert = Message(kind="danger", css_classes=["rda-tuner-error"])
        self.note = panes.Alert(PAPER_NOTE, alert_type="info", visible=False, sizing_mode="stretch_width")
        self.status = panes.HTML('<span class="rda-status">No run yet.</span>', sizing_mode="stretch_width",
                                   height=30)
        self.plots = ResponsePlots()
        self.metrics_pane = panes.HTML("", sizing_mode="stretch_width", min_height=120, stylesheets=[TABLE_CSS],
                                         css_classes=["rda-tuner-metrics-pane"])
        # auto-tune
        self.method = pn.widgets.Select(label="Method", options=list(rda.tuning.METHODS), value="Nelder-Mead",
                                        width=170)
        self.max_evaluations = pn.widgets.IntInput(label="Max. evaluations", value=350, start=1, width=120)
        self.tune_seed = pn.widgets.IntInput(label="Seed", value=0, width=80)
        self.tune_button = pn.widgets.Button(label="Auto-tune", color="primary", css_classes=["rda-tuner-tune"])
        self.tune_cancel = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                             css_classes=["rda-tuner-tune-cancel"])
        self.tune_progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width", height=16,
                                                    bar_color="primary", css_classes=["rda-tuner-tune-progress"])
        self.tune_status = panes.HTML("", sizing_mode="stretch_width")
        self.compare_pane = panes.HTML("", sizing_mode="stretch_width", stylesheets=[TABLE_CSS])
        # robustness
        self.n_samples = pn.widgets.IntInput(label="Samples", value=200, start=1, width=90)
        self.mc_seed = pn.widgets.IntInput(label="Seed", value=0, width=80)
        self.bound_widgets = {g: pn.widgets.FloatInput(label=f"{g} +- (relative)", value=v, start=0.0, width=120)
                              for g, v in (("M", 0.2), ("D", 0.3), ("g", 0.1))}
        self.mc_button = pn.widgets.Button(label="Run Monte Carlo", color="primary", css_classes=["rda-tuner-mc"])
        self.wc_button = pn.widgets.Button(label="Worst case", color="primary", css_classes=["rda-tuner-wc"])
        self.mc_cancel = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                           css_classes=["rda-tuner-mc-cancel"])
        self.mc_progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width", height=16,
                                                  bar_color="primary")
        self.mc_status = panes.HTML('<span class="rda-status">Press Run Monte Carlo.</span>',
                                      sizing_mode="stretch_width")
        self.mc_alert = Message(kind="danger", css_classes=["rda-tuner-mc-error"])
        self.envelope = EnvelopePlots()
        # exports
        self.dl_toml = pn.widgets.FileDownload(callback=lambda: self._export("toml"), filename="rda_gains.toml",
                                               label="Gains (TOML)", color="light", css_classes=["rda-tuner-toml"])
        self.dl_json = pn.widgets.FileDownload(callback=lambda: self._export("json"), filename="rda_gains.json",
                                               label="Gains (JSON)", color="light", css_classes=["rda-tuner-json"])
        self.dl_csv = pn.widgets.FileDownload(callback=self._download_csv, filename="rda_tuner_response.csv",
                                              label="Response (CSV)", color="light", disabled=True,
                                              css_classes=["rda-tuner-csv"])
        # wiring
        self.preset.on_click(lambda _: self.apply_paper_preset())
        self.pin_button.on_click(lambda _: self.pin())
        self.unpin_button.on_click(lambda _: self.unpin())
        self.tune_button.on_click(self.auto_tune)
        self.tune_cancel.on_click(lambda _: self.cancel_tune())
        self.mc_button.on_click(self.run_monte_carlo)
        self.wc_button.on_click(self.run_worst_case)
        self.mc_cancel.on_click(lambda _: self.cancel_robust())
        self._switching = False
        self.kind.param.watch(lambda e: None if self._switching else self.set_controller(e.new), "value")
        self.picker.param.watch(self._on_vehicle, "vehicle")
        self.gains.param.watch(self._on_gain_change, "changed")
        for w in self.setpoint_widgets + [self.duration, self.reference, self.ref_omega]:
            w.param.watch(lambda e: self.request_update(), "value")
        self.tabs = pn.Tabs(("Response", self._response_tab()), ("Robustness", self._robust_tab()),
                            dynamic=True, sizing_mode="stretch_width")
        self._hold = False
        self.set_controller(self.kind.value, run=False)
        if _in_server():
            pn.state.onload(self._on_load)
        else:
            self.update()

    def _on_load(self):
        jobs.warm_up()
        self.request_update()

    # ------------------------------------------------------------------ choices
    def _offered(self):
        """Names of the controllers that apply to the current vehicle (``Cls.applies_to``)."""
        return list(controllers.offered(self.picker.vehicle)[0])

    def _on_vehicle(self, event):
        """A new vehicle: only its controllers are offered; old messages and the paper note go."""
        self.note.visible = False
        self.alert.clear()
        self.mc_alert.clear()
        self.choice_note.clear()
        offered, why = controllers.offered(self.picker.vehicle)
        names = list(offered)
        previous = self.kind.value
        name = previous
        if previous not in names and names:
            name = "PID" if "PID" in names else names[0]
            vname = getattr(self.picker.vehicle, "name", "this vehicle")
            self.choice_note.show(f"{previous} does not apply to {vname} ({why.get(previous, '')}); "
                                  f"{name} is chosen. Controllers for this vehicle: {', '.join(names)}.")
        self._switching = True
        try:
            if previous not in names and names:
                self.kind.param.update(options=names, value=name)
            else:
                self.kind.options = names
        finally:
            self._switching = False
        if not names:
            self.gains.clear()
            self._fail(f"Controller: no controller of rda.control applies to "
                       f"{getattr(self.picker.vehicle, 'name', 'this vehicle')}")
            self._sync_buttons()
            return
        self.set_controller(self.kind.value)

    def set_controller(self, name, run=True):
        """Sliders for ``CONTROLLERS[name].default_for(vehicle)``; a clear message when it does not apply."""
        vehicle = self.picker.vehicle
        try:
            ctl = tm.start_controller(vehicle, name)
        except Exception as exc:  # noqa: BLE001 - shown, field named
            self.gains.clear()
            self._fail(describe(f"Controller {name} for {getattr(vehicle, 'name', 'this vehicle')}", exc))
            self._sync_buttons()
            return False
        self.gains.set_controller(ctl)
        self._sync_setpoint_fields()
        self._sync_buttons()
        if run:
            self.request_update()
        return True

    def _sync_setpoint_fields(self):
        """Set-point fields only on the DOFs the controller tracks (the others are 0 and hidden)."""
        dofs = controllers.setpoint_dofs(self.gains.base) if self.gains.base is not None else ()
        hold, self._hold = self._hold, True
        try:
            for w, d in zip(self.setpoint_widgets, tm.ETA):
                if d not in dofs and w.value != 0.0:
                    w.value = 0.0
            for row, k in zip(self.setpoint_rows, (0, 3)):   # x y z, then phi theta psi
                show_only(row, self.setpoint_widgets[k:k + 3], [d in dofs for d in tm.ETA[k:k + 3]])
        finally:
            self._hold = hold

    def apply_paper_preset(self):
        """RRC ROV II, the paper's PID gains, set point [0.5, 0, 1, 0, 0, 0], 100 s."""
        self._hold = True
        try:
            self.picker.choose("rrc_rov2")
            self.kind.value = "PID"
            self.gains.set_controller(tm.paper_pid())
            self._sync_setpoint_fields()
            self.set_setpoint(tm.PAPER_SETPOINT)
            self.duration.value = tm.PAPER_T_FINAL
        finally:
            self._hold = False
        self.alert.clear()
        self.choice_note.clear()
        self.note.visible = True
        self._sync_buttons()
        self.request_update()

    def set_setpoint(self, values):
        """Set point ``[x, y, z] m, [phi, theta, psi] rad`` into the fields (angles shown in degrees)."""
        for i, (w, v) in enumerate(zip(self.setpoint_widgets, values)):
            w.value = float(math.degrees(v)) if i >= 3 else float(v)

    def setpoint(self):
        """eta_d [m, rad] from the fields (errors name the field)."""
        out = []
        for i, (w, (n, _)) in enumerate(zip(self.setpoint_widgets, SETPOINT_FIELDS)):
            v = w.value if w.visible else 0.0
            if v is None or not math.isfinite(v):
                raise InputError(f"set point {n}: a finite number is required, got {v}")
            out.append(math.radians(v) if i >= 3 else float(v))
        return out

    def t_final(self):
        v = self.duration.value
        if v is None or not math.isfinite(v) or v <= 0:
            raise InputError(f"Duration: must be a number > 0 s, got {v}")
        return float(v)

    def controller(self):
        """The controller the sliders describe."""
        return self.gains.controller()

    # ------------------------------------------------------------------ live response
    def _reference(self):
        return tm.reference(self.setpoint(), self.reference.value, self.ref_omega.value)

    def _spec(self):
        """The live response the settings describe (errors name the field)."""
        if self.picker.vehicle is None:
            raise InputError("Vehicle: no vehicle loaded")
        if self.picker.checking:
            raise InputError("Vehicle: an uploaded file is still being checked")
        try:
            ctl = self.controller()
        except rda.RDAError as exc:
            raise InputError(f"Gains: {exc}") from exc
        self._reference()  # a bad omega is reported here, with its field
        return tm.ResponseSpec(self.picker.source, for_worker(ctl), self.t_final(), tuple(self.setpoint()),
                               self.reference.value, float(self.ref_omega.value or 0.0))

    def update(self):
        """Outside a server: simulate the current settings now and show the result (None on error)."""
        try:
            spec = self._spec()
        except Exception as exc:  # noqa: BLE001
            self._fail(_message(exc))
            return None
        try:
            resp, res = tm.simulate(self.picker.vehicle, spec.controller, spec.t_final, self._reference())
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Response", exc))
            return None
        self._response_seq += 1
        self._show_response(resp)
        self._shown = (spec, res)
        return resp

    def request_update(self):
        """Recompute after a change: in a server as a job of the runner (the latest settings win)."""
        if self._hold or self.gains.base is None:
            return
        if not _in_server():
            self.update()
            return
        try:
            spec = self._spec()
        except Exception as exc:  # noqa: BLE001
            self._fail(_message(exc))
            return
        job, seq = self._supersede()
        pn.state.execute(partial(self._await_response, job, seq, spec))

    def _supersede(self):
        """A new response job and its number; the running one is cancelled and its parts will be dropped."""
        if self._response_job is not None:
            self._response_job.stop(SUPERSEDED)
        self._response_seq += 1
        self._response_job = jobs.Job("response", reuse=True)
        return self._response_job, self._response_seq

    async def _run_response(self, spec, then=None):
        """``tm.response_job`` of ``spec`` in a worker, superseding the running one.
        ``then(response)`` follows the shown response."""
        job, seq = self._supersede()
        await self._await_response(job, seq, spec, then)

    async def _await_response(self, job, seq, spec, then=None):
        """Run response job ``seq``; its parts are shown while it is the latest; a failure of the
        latest is a message (the plots keep the last run)."""
        try:
            await job.run(tm.response_job, (spec,), poll=RESPONSE_POLL,
                          on_part=lambda part: with_document_lock(self._show_part, seq, part, then, spec,
                                                                  on_error=self.internal_error))
        except rda.SimulationCancelled as exc:
            if seq == self._response_seq and job.reason != SUPERSEDED:
                with_document_lock(self._fail, f"Response cancelled: {exc}. The plots keep the last run.",
                                   "warning")
            return
        except Exception as exc:  # noqa: BLE001
            if seq == self._response_seq:
                with_document_lock(self._fail, describe("Response", exc))
            return

    def _show_part(self, seq, part, then=None, spec=None):
        """The response of job ``seq`` (of ``spec``): dropped unless it is the latest job's."""
        if seq != self._response_seq:
            return
        self._show_response(part)
        self._shown = (spec, None) if spec is not None else None
        if then is not None:
            then(part)

    def _on_gain_change(self, event):
        # every slider move or typed value; a run in progress is superseded by the latest settings
        self.request_update()

    def internal_error(self, exc):
        """A queued callback failed unexpectedly: a message (reference id in the log); the page stays usable."""
        self._fail(describe("Controller tuner", exc))

    def _show_response(self, resp):
        """Plots first; the table and the status line follow in their own message (in a server),
        so the browser redraws the plots without waiting for the page's re-layout."""
        self.response = resp
        self._shown = None
        self.dl_csv.disabled = False
        self.runs += 1
        if self.alert.visible:
            self.alert.clear()
        self.plots.show(resp.data)
        with_document_lock(partial(self._show_metrics, resp, self.runs))

    def _show_metrics(self, resp, runs):
        if runs != self.runs:  # a newer run is already shown
            return
        self.metrics_pane.object = metrics_html(resp.metrics)
        vehicle = esc(getattr(self.picker.vehicle, "name", ""))
        self.status.object = (f'<span class="rda-tuner-summary" data-runs="{self.runs}" '
                              f'data-ms="{resp.seconds * 1e3:.1f}">Run {self.runs}: {vehicle}, '
                              f'{type(self.gains.base).__name__}, {resp.samples} samples to {resp.t_end:g} s, '
                              f'simulated with metrics in {resp.seconds * 1e3:.0f} ms.</span>')

    # ------------------------------------------------------------------ pin
    def pin(self):
        """Keep the shown response as a dashed copy to compare against."""
        self.plots.pin()
        self.unpin_button.disabled = False

    def unpin(self):
        self.plots.unpin()
        self.unpin_button.disabled = True

    # ------------------------------------------------------------------ auto-tune
    def tune_spec(self):
        name = type(self.gains.base).__name__ if self.gains.base is not None else self.kind.value
        if self.gains.base is None or not rda.tuning.tunable_gains(self.gains.base):
            raise InputError(f"{name} cannot be auto-tuned: it declares no tunable gains "
                             "(LQR is designed from the linearised model)")
        n = self.max_evaluations.value
        if n is None or n < 1:
            raise InputError(f"Max. evaluations: must be >= 1, got {n}")
        self.controller()  # validates the start gains
        return tm.TuneSpec(self.picker.source, name, self.gains.gains(), self.t_final(), tuple(self.setpoint()),
                           self.method.value, int(n), int(self.tune_seed.value or 0))

    async def auto_tune(self, event=None):
        """``rda.tuning.tune`` in a worker process; when done, load the tuned gains and compare."""
        if self.tuning:
            return
        try:
            spec = self.tune_spec()
            start = self.response if self.response is not None or _in_server() else self.update()
            if start is None:
                raise InputError("the response of the start gains is not shown yet; try again in a moment")
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Auto-tune", exc))
            return
        paper = tm.is_paper_pid(spec.controller, spec.gains)
        self._tune_job = job = jobs.Job("tune")
        self._set_tuning(True)
        try:
            parts = await job.run(tm.tune_job, (spec,), on_progress=self._on_tune_progress)
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Auto-tune", exc))
            return
        finally:
            self._set_tuning(False)
        out = parts[0]
        self.tune_result = out
        if out["cancelled"]:
            self.tune_status.object = (f'<span class="rda-tuner-tune-done" data-cancelled="1">Auto-tune cancelled '
                                       f'after {out["n_evaluations"]} evaluations; the gains are unchanged.</span>')
            return
        self.gains.set_gains(out["gains"], notify=False)
        then = partial(self._show_tuned, start, out=out, label="paper" if paper else "start")
        if not _in_server():
            tuned = self.update()
            if tuned is not None:
                then(tuned)
            return
        try:
            response = self._spec()
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Tuned gains", exc))
            return
        await self._run_response(response, then=then)

    def _show_tuned(self, start, tuned, out, label):
        """The tuned run is shown (:meth:`_show_response`): the summary and the start -> tuned table."""
        self.tune_status.object = (
            f'<span class="rda-tuner-tune-done" data-cancelled="0">Auto-tune ({self.method.value}): objective '
            f'{out["initial"]:.4g} &rarr; {out["final"]:.4g} in {out["n_evaluations"]} evaluations; '
            f'constraints (overshoot <= 10 %, 2 % settling <= 60 s, no saturation) met: '
            f'{"yes" if out["constraints_met"] else "no"}. The tuned gains are in the sliders.</span>')
        rows = []
        for d in tuned.dofs:
            a, b = start.metrics[d], tuned.metrics[d]
            rows.append(f"<tr><td><b>{d}</b></td>" + "".join(
                f"<td>{_fmt(a[k])} &rarr; {_fmt(b[k])}</td>" for k in ("overshoot", "settling_time", "IAE")) + "</tr>")
        sa, sb = start.metrics["actuators"], tuned.metrics["actuators"]
        self.compare_pane.object = (
            f'<table class="rda-table rda-tuner-compare"><thead><tr><th>DOF ({label} &rarr; tuned)</th>'
            '<th>overshoot [%]</th><th>2 % settling [s]</th><th>IAE</th></tr></thead><tbody>' + "".join(rows)
            + f'</tbody></table><p>time in saturation {_fmt(sa["saturation_time"])} &rarr; '
            f'{_fmt(sb["saturation_time"])} s</p>')
        self.compare = {"start": start.metrics, "tuned": tuned.metrics, "label": label}

    def cancel_tune(self):
        if self._tune_job is not None:
            self._tune_job.cancel.set()

    def _on_tune_progress(self, fraction):
        self.tune_progress.value = int(round(100 * fraction))

    def _set_tuning(self, running):
        self.tuning = running
        self.tune_cancel.disabled = not running
        self._sync_buttons()
        if running:
            self.tune_progress.value = 0
            self.tune_status.object = '<span class="rda-status rda-tuner-tuning">Tuning...</span>'

    # ------------------------------------------------------------------ robustness
    def robust_spec(self):
        name = type(self.gains.base).__name__ if self.gains.base is not None else self.kind.value
        bounds = {}
        for g, w in self.bound_widgets.items():
            v = w.value
            if v is None or not math.isfinite(v) or v < 0:
                raise InputError(f"bound {g}: a relative half-width >= 0 is required, got {v}")
            if v > 0:
                bounds[g] = float(v)
        bounds["C"] = rda.robustness.DEFAULT_BOUNDS["C"]
        n = self.n_samples.value
        if n is None or n < 1:
            raise InputError(f"Samples: must be >= 1, got {n}")
        self.controller()
        return tm.RobustSpec(self.picker.source, name, self.gains.gains(), self.t_final(), tuple(self.setpoint()),
                             bounds, int(n), int(self.mc_seed.value or 0))

    async def run_monte_carlo(self, event=None):
        """``rda.robustness.monte_carlo`` in a worker: envelope, nominal run and pass rate."""
        out = await self._robust(tm.monte_carlo_job, "Monte Carlo")
        if out is None:
            return
        self.monte_carlo_result = out
        s = out["specs"]
        with_document_lock(partial(self.envelope.show, out["data"]))
        self.mc_status.object = (
            f'<span class="rda-tuner-mc-done" data-n="{out["n"]}">Monte Carlo: {out["passed"]} of {out["n"]} '
            f'perturbed models pass (pass rate {100 * out["pass_rate"]:.1f} %; overshoot <= {s["max_overshoot"]:g} %, '
            f'2 % settling <= {s["max_settling"]:g} s); batched run {out["wall_time"]:.2f} s.</span>')

    async def run_worst_case(self, event=None):
        """``rda.robustness.worst_case``: the worst corner's run, dashed on the envelope plots."""
        out = await self._robust(tm.worst_case_job, "Worst case")
        if out is None:
            return
        self.worst_case_result = out
        with_document_lock(partial(self.envelope.show_worst, out["data"]))
        corner = ", ".join(f"{g} {'+' if v > 0 else '-'}" for g, v in out["corner"].items())
        self.mc_status.object = (
            f'<span class="rda-tuner-wc-done">Worst case of {out["n_corners"]} corners: {corner} '
            f'(largest overshoot {out["score"]:.3g} %); it {"passes" if out["passed"] else "fails"} '
            'the specifications.</span>')

    async def _robust(self, target, what):
        if self.robust_running:
            return None
        try:
            spec = self.robust_spec()
        except Exception as exc:  # noqa: BLE001
            self._robust_fail(describe(what, exc))
            return None
        self._robust_job = job = jobs.Job("robustness")
        self._set_robust(True, what)
        try:
            parts = await job.run(target, (spec,), on_progress=self._on_mc_progress)
        except rda.SimulationCancelled as exc:
            self._robust_fail(f"{what} cancelled: {exc}. The previous results are kept.", "warning")
            return None
        except Exception as exc:  # noqa: BLE001
            self._robust_fail(describe(what, exc))
            return None
        finally:
            self._set_robust(False, what)
        self.mc_alert.clear()
        return parts[0]

    def cancel_robust(self):
        if self._robust_job is not None:
            self._robust_job.cancel.set()

    def _on_mc_progress(self, fraction):
        self.mc_progress.value = int(round(100 * fraction))

    def _set_robust(self, running, what=""):
        self.robust_running = running
        self.mc_cancel.disabled = not running
        self.mc_button.disabled = self.wc_button.disabled = running
        if running:
            self.mc_progress.value = 0
            self.mc_status.object = f'<span class="rda-status">{what} running...</span>'

    def _robust_fail(self, message, alert_type="danger"):
        self.mc_alert.show(message, alert_type)
        if "running" in self.mc_status.object:
            self.mc_status.object = '<span class="rda-status">Previous results kept.</span>'

    # ------------------------------------------------------------------ export
    def gains_document(self):
        """Gains and scenario as a plain dict (what the TOML and JSON files hold)."""
        ctl = self.gains.base
        gains = self.gains.gains()
        return {"controller": type(ctl).__name__, "vehicle": self.picker.key,
                "t_final": self.t_final(), "setpoint": self.setpoint(),
                "setpoint_units": ["m", "m", "m", "rad", "rad", "rad"],
                "gains": {attr: dict(zip(tm.gain_dofs(ctl, attr), vals)) for attr, vals in gains.items()}}

    def _export(self, kind):
        try:
            doc = self.gains_document()
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Export", exc))
            return None
        text = tomli_w.dumps(doc) if kind == "toml" else json.dumps(doc, indent=2)
        return io.StringIO(text)

    def _csv(self):
        """The shown run's CSV (``SimulationResult.to_csv()``), made here (None before the first run)."""
        if self._shown is None:
            return None
        spec, res = self._shown
        return io.StringIO(res.to_csv() if res is not None else tm.response_csv(spec))

    async def _download_csv(self):
        """The download's callback: in a server the shown run's CSV is made by a job in the session's
        warm worker (``tm.csv_job``, the run repeated) only now, not after every change."""
        if not _in_server() or self._shown is None or self._shown[1] is not None:
            return self._csv()
        try:
            parts = await jobs.Job("response", reuse=True).run(tm.csv_job, (self._shown[0],))
        except Exception as exc:  # noqa: BLE001
            with_document_lock(self._fail, describe("Response (CSV)", exc))
            return None
        return io.StringIO(parts[0])

    # ------------------------------------------------------------------ helpers
    def _fail(self, message, alert_type="danger"):
        self.alert.show(message, alert_type)

    def _sync_buttons(self):
        name = type(self.gains.base).__name__ if self.gains.base is not None else None
        can_tune = name is not None and bool(rda.tuning.tunable_gains(self.gains.base))
        self.tune_button.disabled = self.tuning or not can_tune
        self.pin_button.disabled = self.gains.base is None

    def _response_tab(self):
        tune = pn.Column(
            panes.HTML('<h3 class="rda-section-title">Auto-tune</h3>'
                         '<small>rda.tuning.tune from the sliders\' gains: minimise ITAE with overshoot <= 10 %, '
                         '2 % settling <= 60 s and no saturation (runs in a worker process).</small>'),
            pn.FlexBox(self.method, self.max_evaluations, self.tune_seed, sizing_mode="stretch_width"),
            pn.Row(self.tune_button, self.tune_cancel), self.tune_progress, self.tune_status, self.compare_pane,
            sizing_mode="stretch_width")
        return pn.Column(self.alert, self.note, self.status, self.plots,
                         panes.HTML('<h3 class="rda-section-title">Metrics</h3>'), self.metrics_pane, tune,
                         sizing_mode="stretch_width")

    def _robust_tab(self):
        return pn.Column(
            panes.HTML("<small>Perturb M, D and g within the bounds (uniform, per entry) plus the paper's "
                         "state-dependent term |&Delta;| &lt;= 0.001 ||L|| + 0.001; every sample runs in one "
                         "batched integration (rda.robustness). Specifications: overshoot <= 10 %, "
                         "2 % settling <= 60 s.</small>"),
            pn.FlexBox(self.n_samples, self.mc_seed, *self.bound_widgets.values(), sizing_mode="stretch_width"),
            pn.FlexBox(self.mc_button, self.wc_button, self.mc_cancel, sizing_mode="stretch_width"),
            self.mc_progress, self.mc_alert,
            self.mc_status, self.envelope, sizing_mode="stretch_width")

    def __panel__(self):
        controls = pn.Column(
            panes.HTML('<h3 class="rda-section-title">Vehicle</h3>'), self.picker,
            panes.HTML('<h3 class="rda-section-title">Controller</h3>'), pn.Row(self.kind, self.preset),
            self.choice_note,
            panes.HTML('<h3 class="rda-section-title">Reference (set point)</h3>'),
            *self.setpoint_rows,
            pn.Row(self.duration, self.reference, self.ref_omega),
            panes.HTML('<small>The live response follows the chosen shape; auto-tune and robustness '
                         'use the step set point (the paper\'s scenario).</small>'),
            panes.HTML('<h3 class="rda-section-title">Gains</h3>'), self.gains,
            pn.Row(self.pin_button, self.unpin_button),
            panes.HTML('<h3 class="rda-section-title">Export</h3>'), pn.Row(self.dl_toml, self.dl_json),
            self.dl_csv, width=400)
        return pn.Row(controls, self.tabs, sizing_mode="stretch_width")
