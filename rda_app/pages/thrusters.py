"""The Thrusters page: propeller models of ``rda.thrusters`` side by side.

Choose a parameter set (RRC ROV II or the T200), the models to overlay and
one model's constants to edit (with their units and sources).  The page shows
the response (``th.response``: thrust, shaft speed, torque, current,
electrical and shaft power, the axial flow u_p of axial_flow) to a step, ramp
or sine, open loop or through a thruster controller
(``rda.thrusters.controller(mode, thrusters=th)``, the command then being the
thrust demand [N]) at a fixed advance speed; the steady thrust
(``th.steady_thrust``) against the command and against the advance speed in
four quadrants; and a thrust-tracking comparison of the controller modes (a
thrust-demand step at a low and a high advance speed: mean electrical power
and RMS thrust error of the returned arrays).  Every number comes from ``rda_core`` through
:mod:`rda_app.components.thrusters_model`; a rejected constant is shown with
the core's reason (its limit) and nothing is run until it is fixed.

Only the tab on screen is computed and drawn (dynamic tabs): the response for
every change, the steady-thrust curves and the tracking table when their tab is
shown and their settings differ from the ones they were drawn for.  So opening
the page and each edit wait for the response alone.  Measured 2026-12-24 on this
project's 2-core machine: building the page took 0.41 - 0.54 s of CPU, against
0.86 - 1.0 s when every tab was computed; after an edit (``python
benchmarks/bench_propellers.py --page``) the response takes 32 ms of CPU, the
steady curves 95 ms more and the tracking table 290 ms more.

In a server the work runs in a thread, the latest settings win.
"""

import asyncio
import io
import math
from functools import partial

import panel as pn
import param
import tomli_w

from rda_app.components import panes
from rda_app.components import thrusters_model as tm
from rda_app.components.errors import USER_ERRORS, InputError, describe
from rda_app.components.shown import show_only
from rda_app.components.text import Message, esc
from rda_app.components.thrusters_plots import ThrusterPlots
from rda_app.document import run_locked, with_document_lock

INVALID_CSS = (":host(.rda-invalid) input { border-color: #dc3545 !important; background: #fff5f5; } "
               ":host(.rda-invalid) label { color: #b02a37; }")
NOTE_CSS = ".rda-thr-note { font-size: 0.78rem; color: #555; line-height: 1.2; margin: 0; }"
#: the tracking table (an HTML pane: its shadow root does not see static/css/rda.css)
TABLE_CSS = (".rda-table { border-collapse: collapse; font-size: 0.8rem; margin-top: 4px; } "
             ".rda-table th, .rda-table td { padding: 2px 8px; border-bottom: 1px solid #e3e8ee; text-align: right; } "
             ".rda-table th:first-child, .rda-table td:first-child { text-align: left; }")
DEFAULT_MODELS = ("axial_flow", "ambient_flow", "shaft", "advance_ratio", "motor_lag")
#: the tabs, in their order (``ThrustersPage.tabs.active``)
RESPONSE_TAB, STEADY_TAB, TRACKING_TAB = 0, 1, 2


def _in_server():
    doc = pn.state.curdoc
    return doc is not None and doc.session_context is not None


class ThrustersPage(pn.viewable.Viewer):
    """UI state of the Thrusters page for one session.

    Attributes
    ----------
    data : dict or None
        The response columns shown (``tm.response_data``), kept when a later change is refused.
    problems : dict
        ``{parameter: message}`` of the rejected constants (empty when all are valid).
    runs : int
        Responses shown so far (``data-runs`` of the status line).
    """

    data = param.Parameter(default=None)
    tracking = param.Parameter(default=None)
    handoff = param.Parameter(default=None, doc=(
        "(filename, TOML text) the user asked to open on the Simulate page; the app shell watches it."))
    problems = param.Dict(default={})
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self._hold = True
        self._pending = False
        self._loop_running = False
        self._bases = {}
        self.edits = {}              # model -> {parameter: value} of the current parameter set
        self.steady = None
        self._steady_key = None      # the settings of the steady curves shown (None: none yet, or new figures)
        self._tab_only = False       # the pending update is for a newly shown tab: the response is current
        self.parameter_set = pn.widgets.Select(label="Parameter set",
            options={v: k for k, v in tm.PARAMETER_SETS.items()}, value="rrc_rov2",
            sizing_mode="stretch_width", css_classes=["rda-thr-set"])
        self.model_choice = pn.widgets.CheckBoxGroup(label="Models", options=[], value=[], inline=False,
                                                     css_classes=["rda-thr-models"])
        self.edit_model = pn.widgets.Select(label="Edit the parameters of", options=[], sizing_mode="stretch_width",
                                            css_classes=["rda-thr-edit-model"])
        self.fraction = pn.widgets.FloatInput(label="Command [% of range]", value=80.0, step=5.0, width=150,
                                              css_classes=["rda-thr-fraction"])
        self.u_a = pn.widgets.FloatInput(label="u_a [m/s]", value=0.0, step=0.1, width=110,
                                         css_classes=["rda-thr-ua"])
        self.t_final = pn.widgets.FloatInput(label="Duration [s]", value=0.5, step=0.1, width=110,
                                             css_classes=["rda-thr-tfinal"])
        self.drive = pn.widgets.Select(label="Drive", options={v: k for k, v in tm.DRIVE_TITLES.items()},
                                       value="open_loop", sizing_mode="stretch_width", css_classes=["rda-thr-drive"])
        self.shape = pn.widgets.Select(label="Input shape", options={v: k for k, v in tm.SHAPES.items()},
                                       value="step", width=130, css_classes=["rda-thr-shape"])
        self.demand = pn.widgets.FloatInput(label="Thrust demand [N]", value=40.0, step=5.0, width=150,
                                            css_classes=["rda-thr-demand"], visible=False)
        self.rate = pn.widgets.FloatInput(label="Ramp rate [%/s]", value=400.0, step=50.0, width=150,
                                          css_classes=["rda-thr-rate"], visible=False)
        self.amplitude = pn.widgets.FloatInput(label="Sine amplitude [%]", value=20.0, step=5.0, width=150,
                                               css_classes=["rda-thr-amp"], visible=False)
        self.frequency = pn.widgets.FloatInput(label="Sine frequency [Hz]", value=4.0, step=0.5, width=130,
                                               css_classes=["rda-thr-freq"], visible=False)
        for w in (self.fraction, self.u_a, self.t_final, self.demand, self.rate, self.amplitude, self.frequency):
            w.stylesheets = [INVALID_CSS]
        self._command_fields = (self.shape, self.fraction, self.demand)
        self._shape_fields = (self.rate, self.amplitude, self.frequency)
        self.command_row, self.shape_row = pn.Row(*self._command_fields), pn.Row(*self._shape_fields)
        self._show_drive_fields()
        self.drive_note = Message(kind="info", css_classes=["rda-thr-drive-note"])
        # thrust tracking: each controller mode's thrust-demand step at a low and a high advance speed
        self.track_model = pn.widgets.Select(label="Model", options=[], width=200, css_classes=["rda-thr-track-model"])
        self.track_demand = pn.widgets.FloatInput(label="Thrust demand [N]", value=40.0, step=5.0, width=140,
                                                  css_classes=["rda-thr-track-demand"], stylesheets=[INVALID_CSS])
        self.track_low = pn.widgets.FloatInput(label="Low u_a [m/s]", value=0.0, step=0.1, width=120,
                                               css_classes=["rda-thr-track-low"], stylesheets=[INVALID_CSS])
        self.track_high = pn.widgets.FloatInput(label="High u_a [m/s]", value=1.0, step=0.1, width=120,
                                                css_classes=["rda-thr-track-high"], stylesheets=[INVALID_CSS])
        self.track_alert = Message(kind="danger", css_classes=["rda-thr-track-error"])
        self.track_table = panes.HTML('<p class="rda-thr-tracking" data-runs="0">Not run yet.</p>',
                                        sizing_mode="stretch_width", stylesheets=[NOTE_CSS, TABLE_CSS])
        self.track_runs = 0
        self._track_key = None
        self.reset = pn.widgets.Button(label="Reset parameters", color="light", css_classes=["rda-thr-reset"])
        self.param_box = pn.Column(sizing_mode="stretch_width", css_classes=["rda-thr-params"])
        self.sources = panes.HTML("", sizing_mode="stretch_width", stylesheets=[NOTE_CSS])
        self.alert = Message(kind="danger", css_classes=["rda-thr-error"])
        self.note = Message(kind="info", css_classes=["rda-thr-note-msg"])
        self.status = panes.HTML('<span class="rda-status rda-thr-status" data-runs="0">No run yet.</span>',
                                   sizing_mode="stretch_width", height=30)
        self.plots = ThrusterPlots()
        self.dl_csv = pn.widgets.FileDownload(callback=self._csv, filename="rda_thrusters_response.csv",
                                              label="Response (CSV)", color="light",
                                              css_classes=["rda-thr-csv"])
        self.dl_toml = pn.widgets.FileDownload(callback=self._toml, filename="rda_thruster.toml",
                                               label="Parameters (TOML)", color="light",
                                               css_classes=["rda-thr-toml"])
        self.vehicle = pn.widgets.Select(label="Vehicle", options=tm.vehicle_options(), value="rrc_rov2", width=200,
                                         css_classes=["rda-thr-vehicle"])
        self.use_button = pn.widgets.Button(label="Use on vehicle in Simulate", color="primary", align="end",
                                            css_classes=["rda-thr-use"])
        self.use_note = Message(kind="info", css_classes=["rda-thr-use-note"])
        self.use_button.on_click(lambda _: self.use_on_vehicle())
        self.inputs = {}
        self.parameter_set.param.watch(lambda e: self.set_parameter_set(e.new), "value")
        self.model_choice.param.watch(lambda e: self._on_models(), "value")
        self.edit_model.param.watch(lambda e: self._build_editor(), "value")
        self.reset.on_click(lambda _: self.reset_parameters())
        for w in (self.fraction, self.u_a, self.t_final, self.demand, self.rate, self.amplitude, self.frequency,
                  self.track_model, self.track_demand, self.track_low, self.track_high):
            w.param.watch(lambda e: self.request_update(), "value")
        self.drive.param.watch(lambda e: self._on_drive(), "value")
        self.shape.param.watch(lambda e: self._on_drive(), "value")
        tracking = pn.Column(
            panes.HTML("<small>From rest, a thrust-demand step through each thruster controller "
                         "(rda.thrusters.controller) at a low and a high advance speed, over the page's duration. "
                         "Mean P_el is the mean of the returned electrical power; the thrust error is the RMS of "
                         "the returned T - demand after the step (t &gt; 0).</small>", sizing_mode="stretch_width"),
            pn.FlexBox(self.track_model, self.track_demand, self.track_low, self.track_high,
                       sizing_mode="stretch_width"),
            self.track_alert, self.track_table, sizing_mode="stretch_width")
        self.tabs = pn.Tabs(("Response", self.plots.response_pane), ("Steady thrust", self.plots.steady_pane),
                            ("Thrust tracking", tracking), dynamic=True, sizing_mode="stretch_width")
        self.tabs.param.watch(lambda e: self.request_update(tab_only=True), "active")
        self.set_parameter_set("rrc_rov2", run=False)
        self._hold = False
        self.update()            # the response figures get their data before the page is shown

    # ------------------------------------------------------------------ models and parameters
    def base(self, name):
        """The default model ``name`` of the current parameter set (cached)."""
        key = (name, self.parameter_set.value)
        if key not in self._bases:
            self._bases[key] = tm.base(*key)
        return self._bases[key]

    def set_parameter_set(self, key, run=True):
        """Load a parameter set: its models are offered, edits are dropped."""
        hold, self._hold = self._hold, True
        try:
            if self.parameter_set.value != key:
                self.parameter_set.value = key
            if key in self.vehicle.options.values():
                self.vehicle.value = key            # the set's own vehicle (another may be chosen)
            names, why = tm.offered(key)
            self.edits = {}
            chosen = [m for m in (self.model_choice.value or DEFAULT_MODELS) if m in names] or \
                [m for m in DEFAULT_MODELS if m in names]
            self.model_choice.param.update(options={tm.MODEL_TITLES[n]: n for n in names}, value=chosen)
            edit = self.edit_model.value if self.edit_model.value in names else chosen[0]
            tracked = [n for n in names if n != "first_order"]
            self.track_model.param.update(options={tm.MODEL_TITLES[n]: n for n in tracked},
                                          value=self.track_model.value if self.track_model.value in tracked
                                          else tracked[0])
            self.edit_model.param.update(options={tm.MODEL_TITLES[n]: n for n in names}, value=edit)
            if why:
                self.note.show("Not with this parameter set: " + "; ".join(f"{k}: {v}" for k, v in why.items()))
            else:
                self.note.clear()
            self._build_editor()
        finally:
            self._hold = hold
        if run:
            self.request_update()

    def _on_drive(self):
        self._show_drive_fields()
        self.request_update()

    def _show_drive_fields(self):
        """Show the fields of the chosen drive and input shape (the units follow the drive), each row by one
        change of its children (:func:`show_only`)."""
        controlled = self.drive.value != "open_loop"
        shape = self.shape.value
        unit = "N" if controlled else "%"
        self.rate.label = f"Ramp rate [{unit}/s]"
        self.amplitude.label = f"Sine amplitude [{unit}]"
        show_only(self.command_row, self._command_fields, [True, not controlled, controlled])
        show_only(self.shape_row, self._shape_fields, [shape == "ramp", shape == "sine", shape == "sine"])

    def _on_models(self):
        if "first_order" in (self.model_choice.value or []):
            self.note.show("first_order has no step response in rda_core (th.response): it is drawn in the "
                           "steady-thrust plots only.")
        self.request_update()

    def _build_editor(self):
        """One number box per constant of the edited model, with its unit, meaning and source."""
        name = self.edit_model.value
        if not name:
            return
        th0 = self.base(name)
        edits = self.edits.get(name, {})
        rows, self.inputs = [], {}
        for r in tm.parameter_rows(th0, self.parameter_set.value):
            box = pn.widgets.FloatInput(label=f"{r.name} [{r.unit}]", value=edits.get(r.name, r.default), width=170,
                                        css_classes=["rda-thr-param", f"rda-thr-param-{r.name}"],
                                        stylesheets=[INVALID_CSS])
            box.param.watch(partial(self._on_param, r.name), "value")
            self.inputs[r.name] = box
            note = panes.HTML(f'<p class="rda-thr-note">{esc(r.description)}<br><i>{esc(r.source)}</i></p>',
                                sizing_mode="stretch_width", stylesheets=[NOTE_CSS], margin=(18, 5, 0, 5))
            rows.append(pn.Row(box, note, sizing_mode="stretch_width"))
        self.param_box.objects = rows
        self.sources.object = (f'<p class="rda-thr-note"><b>Model</b>: {esc(tm.MODEL_SOURCES.get(name, ""))}.<br>'
                               f'<b>Parameter set</b>: {esc(tm.SET_SOURCES[self.parameter_set.value])}</p>')
        self._mark_invalid()

    def _on_param(self, name, event):
        self.set_param(self.edit_model.value, name, event.new)

    def set_param(self, model, name, value):
        """Edit one constant of ``model`` (the value as typed; checked by the core on the next run)."""
        self.edits.setdefault(model, {})[name] = None if value is None else float(value)
        box = self.inputs.get(name)
        if model == self.edit_model.value and box is not None and box.value != value:
            box.value = value        # its watcher comes back here with the same value and runs
            return
        self.request_update()

    def reset_parameters(self):
        """Drop the edits of the edited model."""
        self.edits.pop(self.edit_model.value, None)
        self._build_editor()
        self.request_update()

    @staticmethod
    def _mark(box, bad):
        classes = [c for c in box.css_classes if c != "rda-invalid"]
        if bad:
            classes.append("rda-invalid")
        if classes != box.css_classes:
            box.css_classes = classes

    def _mark_fields(self, bad):
        """Mark the input fields named in ``bad`` (widgets) invalid, clear the others."""
        for w in (self.fraction, self.u_a, self.t_final, self.demand, self.rate, self.amplitude, self.frequency):
            self._mark(w, w in bad)

    def _mark_invalid(self):
        bad = self.problems.get(self.edit_model.value, {}) if self.problems else {}
        for name, box in self.inputs.items():
            classes = [c for c in box.css_classes if c != "rda-invalid"]
            if name in bad:
                classes.append("rda-invalid")
            if classes != box.css_classes:
                box.css_classes = classes

    # ------------------------------------------------------------------ runs
    def _field(self, widget, title, lo, hi, unit, lo_open=False):
        """The widget's value, or an ``InputError`` naming ``title`` and its limits (the widget is marked)."""
        v = widget.value
        ok = v is not None and math.isfinite(v) and (lo < v if lo_open else lo <= v) and v <= hi
        if not ok:
            self._bad_field = widget
            low = f"above {lo:g}" if lo_open else f"between {lo:g}"
            limit = f"{low} and at most {hi:g}" if lo_open else f"{low} and {hi:g}"
            raise InputError(f"{title}: must be {limit} {unit}, got {v}")
        return float(v)

    def spec(self, thrust_range=None):
        """The input settings (an ``InputError`` names a bad field and its limit).

        ``thrust_range`` ``(lo, hi)`` [N]: the thrust demands every driven model's controller accepts
        (the core's ``controller.thrust_range``).
        """
        self._bad_field = None
        drive, shape = self.drive.value, self.shape.value
        controlled = drive != "open_loop"
        ua = self._field(self.u_a, "Advance speed u_a", -5.0, 5.0, "m/s")
        tf = self._field(self.t_final, "Duration", 0.01, 60.0, "s")
        kw = {}
        if controlled:
            lo, hi = thrust_range if thrust_range is not None else (-1e6, 1e6)
            level = self._field(self.demand, "Thrust demand", lo, hi, "N (the controllers' thrust range)")
            kw["demand"] = level
            unit, scale, rate_max = "N", 1.0, 1e5
        else:
            level = self._field(self.fraction, "Step command", -100.0, 100.0, "% of the range")
            kw["fraction"] = level / 100.0
            lo, hi = -100.0, 100.0
            unit, scale, rate_max = "%", 0.01, 1e5
        if shape == "ramp":
            kw["rate"] = scale * self._field(self.rate, "Ramp rate", 0.0, rate_max, f"{unit}/s", lo_open=True)
        elif shape == "sine":
            room = min(hi - level, level - lo)
            amp = self._field(self.amplitude, "Sine amplitude", 0.0, max(room, 0.0),
                              f"{unit} (the level +- the amplitude must stay within {lo:g} .. {hi:g} {unit})")
            f_max = min(20.0, 20.0 / tf)
            freq = self._field(self.frequency, "Sine frequency", 0.0, f_max,
                               "Hz (at most 20 Hz and 20 cycles in the duration)", lo_open=True)
            kw.update(amplitude=scale * amp, frequency=freq)
        return tm.StepSpec(u_a=ua, t_final=tf, shape=shape, drive=drive, **kw)

    def tracking_spec(self):
        """The tracking settings (an ``InputError`` names a bad field)."""
        self._bad_track = None
        name = self.track_model.value
        th, bad = tm.check(self.base(name), self.edits.get(name, {}))
        if bad:
            raise InputError(f"Thrust tracking: {name} has invalid parameters (see Parameters)")
        lo, hi = th.thrust_range()
        speeds = []
        for w, title in ((self.track_low, "Tracking low u_a"), (self.track_high, "Tracking high u_a")):
            try:
                speeds.append(self._field(w, title, -5.0, 5.0, "m/s"))
            except InputError:
                self._bad_track = w
                raise
        try:
            demand = self._field(self.track_demand, "Tracking thrust demand", float(lo), float(hi),
                                 f"N (the thrust range of {name})")
        except InputError:
            self._bad_track = self.track_demand
            raise
        tf = self.t_final.value if self.t_final.value is not None and 0.01 <= self.t_final.value <= 60 else 0.5
        return th, tm.TrackingSpec(model=name, demand=demand, speeds=tuple(speeds), t_final=float(tf))

    def thrusters(self):
        """``(models, problems)``: name -> model with the edits, or ``{model: {parameter: message}}``."""
        out, problems = {}, {}
        for name in self.model_choice.value:
            th, bad = tm.check(self.base(name), self.edits.get(name, {}))
            if bad:
                problems[name] = bad
            else:
                out[name] = th
        for name, values in self.edits.items():     # the edited model is checked even when not drawn
            if name not in out and name not in problems:
                _, bad = tm.check(self.base(name), values)
                if bad:
                    problems[name] = bad
        return out, problems

    def _controllers(self, ths, mode):
        """``tm.controllers`` cached per model, parameter set, edits and mode (building one costs ~10 ms)."""
        cache = self.__dict__.setdefault("_ctrl_cache", {})
        ok, refused = {}, {}
        for name, th in ths.items():
            key = (name, self.parameter_set.value, mode, tuple(sorted(self.edits.get(name, {}).items())))
            if key not in cache:
                if len(cache) > 64:
                    cache.clear()
                cache[key] = tm.controllers({name: th}, mode)
            got, why = cache[key]
            ok.update(got)
            refused.update(why)
        return ok, refused

    def _args(self):
        """``(spec, thrusters, drives, problems)``; drives: name -> controller (None open loop)."""
        ths, problems = self.thrusters()
        drives, thrust_range = None, None
        if self.drive.value != "open_loop":
            drives, refused = self._controllers(ths, self.drive.value)
            self.refused = refused
            if not drives:
                reasons = "; ".join(f"{k}: {v}" for k, v in refused.items()) or "no model with a response chosen"
                raise InputError(f"Drive: {tm.DRIVE_TITLES[self.drive.value]} is not available for the chosen "
                                 f"models - {reasons}")
            ranges = [c.thrust_range for c in drives.values()]
            thrust_range = (max(float(r[0]) for r in ranges), min(float(r[1]) for r in ranges))
        else:
            self.refused = {}
        spec = self.spec(thrust_range)
        return spec, ths, drives, problems

    def update(self, tab_only=False):
        """Recompute now (outside a server): the response (unless ``tab_only``: the tab shown changed), then
        what the tab shown needs."""
        try:
            spec, ths, drives, problems = self._args()
        except Exception as exc:  # noqa: BLE001
            self._settings_failed(exc)
            return
        if problems:
            self._refuse(problems)
            return
        if not tab_only:
            try:
                data = tm.response_data(ths, spec, drives)
            except Exception as exc:  # noqa: BLE001
                self._fail(describe("Response", exc))
                return
            self._show(data, list(ths), spec)
        key = self._steady_job(ths, spec)
        if key is not None:
            try:
                steady = tm.steady_curves(ths, self._steady_fraction(spec), spec.u_a)
            except Exception as exc:  # noqa: BLE001
                self._fail(describe("Steady thrust", exc))
                return
            self._show_steady(key, steady)
        job = self._tracking_job()
        if job is not None:
            key, th, tspec = job
            try:
                rows = tm.tracking(th, tspec)
            except Exception as exc:  # noqa: BLE001
                self.track_alert.show(describe("Thrust tracking", exc))
                return
            self._show_tracking(key, tspec, rows)

    def request_update(self, tab_only=False):
        """Recompute after a change (``tab_only``: another tab was shown): in a server in a thread, the
        latest settings win."""
        if self._hold:
            return
        if not _in_server():
            self.update(tab_only)
            return
        # a tab shown while a change waits keeps the change's full update
        self._tab_only = tab_only and (self._tab_only if self._pending else True)
        self._pending = True
        if not self._loop_running:
            self._loop_running = True
            pn.state.execute(self._update_loop)

    async def _update_loop(self):
        try:
            while self._pending:
                self._pending = False
                tab_only, self._tab_only = self._tab_only, False
                try:
                    spec, ths, drives, problems = self._args()
                except Exception as exc:  # noqa: BLE001
                    with_document_lock(self._settings_failed, exc)
                    continue
                if problems:
                    with_document_lock(self._refuse, problems)
                    continue
                if not tab_only:
                    try:
                        data = await asyncio.to_thread(tm.response_data, ths, spec, drives)
                    except Exception as exc:  # noqa: BLE001
                        with_document_lock(self._fail, describe("Response", exc))
                        continue
                    await run_locked(self._show, data, list(ths), spec)
                    if self._pending:
                        continue
                key = self._steady_job(ths, spec)
                if key is not None:
                    try:
                        steady = await asyncio.to_thread(tm.steady_curves, ths, self._steady_fraction(spec),
                                                         spec.u_a)
                    except Exception as exc:  # noqa: BLE001
                        with_document_lock(self._fail, describe("Steady thrust", exc))
                        continue
                    if self._pending:
                        continue
                    with_document_lock(self._show_steady, key, steady)
                await self._update_tracking()
        finally:
            self._loop_running = False

    async def _update_tracking(self):
        """The tracking table of the current settings, in a thread (when its tab is shown)."""
        job = self._tracking_job()
        if job is None:
            return
        key, th, tspec = job
        try:
            rows = await asyncio.to_thread(tm.tracking, th, tspec)
        except Exception as exc:  # noqa: BLE001
            with_document_lock(self.track_alert.show, describe("Thrust tracking", exc))
            return
        with_document_lock(self._show_tracking, key, tspec, rows)

    def _fail(self, text):
        self.alert.show(text)

    def _settings_failed(self, exc):
        """A bad input field: named with its limit and marked; nothing runs, the plots keep the last run."""
        self.alert.show(str(exc) if isinstance(exc, USER_ERRORS) else describe("Settings", exc))
        self._mark_fields({getattr(self, "_bad_field", None)} - {None})
        self.status.object = (f'<span class="rda-status rda-thr-status" data-runs="{self.runs}" '
                              f'data-refused="1">Refused: fix the input settings; the plots show the last valid '
                              f'run.</span>')

    @staticmethod
    def _steady_fraction(spec):
        """The command fraction of the steady curves (open loop: the level; with a controller: 80 %)."""
        return spec.fraction

    def _steady_job(self, ths, spec):
        """The key of the steady curves to compute: when their tab is shown and the curves shown are not of
        these models, constants, command fraction and advance speed; else None."""
        if self.tabs.active != STEADY_TAB:
            return None
        key = (self.parameter_set.value, tuple((name, tuple(sorted(self.edits.get(name, {}).items())))
                                               for name in ths), self._steady_fraction(spec), spec.u_a)
        return None if key == self._steady_key else key

    # ------------------------------------------------------------------ thrust tracking
    def _tracking_job(self):
        """``(key, th, spec)`` when the tracking tab is shown and its settings or model changed since the last
        table, else None."""
        if self.tabs.active != TRACKING_TAB:
            return None
        try:
            th, tspec = self.tracking_spec()
        except Exception as exc:  # noqa: BLE001
            with_document_lock(self._tracking_refused, exc)
            return None
        key = (self.parameter_set.value, tspec, tuple(sorted(self.edits.get(tspec.model, {}).items())))
        if key == self._track_key:
            return None
        return key, th, tspec

    def _tracking_refused(self, exc):
        self.track_alert.show(str(exc) if isinstance(exc, USER_ERRORS) else describe("Thrust tracking", exc))
        for w in (self.track_demand, self.track_low, self.track_high):
            self._mark(w, w is self._bad_track)
        self._track_key = None

    def _show_tracking(self, key, tspec, rows):
        """The tracking table (numbers from ``tm.tracking``: the core's arrays, means only)."""
        self._track_key = key
        self.tracking = {"spec": tspec, "rows": rows}
        self.track_runs += 1
        self.track_alert.clear()
        for w in (self.track_demand, self.track_low, self.track_high):
            self._mark(w, False)

        def num(v, fmt):
            return "" if v is None else esc(format(v, fmt))
        body = []
        for r in rows:
            if r["note"]:
                body.append(f'<tr data-mode="{esc(r["mode"])}"><td>{esc(r["mode"])}</td>'
                            f'<td colspan="4" class="rda-thr-track-note">{esc(r["note"])}</td></tr>')
                continue
            body.append(f'<tr data-mode="{esc(r["mode"])}" data-ua="{esc(r["u_a"])}"><td>{esc(r["mode"])}</td>'
                        f'<td>{num(r["u_a"], "g")}</td><td data-col="P_el_mean">{num(r["P_el_mean"], ".2f")}</td>'
                        f'<td data-col="T_rms_error">{num(r["T_rms_error"], ".3f")}</td>'
                        f'<td data-col="T_final">{num(r["T_final"], ".3f")}</td></tr>')
        self.track_table.object = (
            f'<p class="rda-thr-note">{esc(tm.MODEL_TITLES.get(tspec.model, tspec.model))}: demand '
            f'{esc(format(tspec.demand, "g"))} N from rest, {esc(format(tspec.t_final, "g"))} s.</p>'
            f'<table class="rda-table rda-thr-tracking" data-runs="{self.track_runs}">'
            '<thead><tr><th>controller</th><th>u_a [m/s]</th><th>mean P_el [W]</th>'
            '<th>RMS thrust error [N]</th><th>T at the end [N]</th></tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table>')

    def _refuse(self, problems):
        """A rejected constant: named with the core's reason; nothing runs, the plots keep the last good run."""
        self.problems = problems
        lines = []
        for model, bad in problems.items():
            for name, msg in bad.items():
                lines.append(f"{model}: {msg}" if name else f"{model}: {msg}")
        self.alert.show("Not run - fix the parameters first:\n" + "\n".join(lines))
        self._mark_invalid()
        self.status.object = (f'<span class="rda-status rda-thr-status" data-runs="{self.runs}" '
                              f'data-refused="1">Refused: {esc(len(lines))} invalid value(s); the plots show the '
                              f'last valid parameters.</span>')

    def _show(self, data, names, spec=None):
        spec = spec or self.spec()
        if list(names) != list(getattr(self, "shown_models", ())):
            self._steady_key = None      # other models: new, empty steady figures (ThrusterPlots)
        self.data = data
        self.shown_spec = spec
        self.shown_models = names
        self.runs += 1
        if self.problems:
            self.problems = {}
            self._mark_invalid()
        if self.alert.visible:
            self.alert.clear()
        self._mark_fields(set())
        response_models = [n for n in names if f"{n}__T" in data]
        self.plots.show_response(data, names, response_models, spec.controlled)
        shape = tm.SHAPES[spec.shape].lower()
        if spec.controlled:
            what = (f"{tm.DRIVE_TITLES[spec.drive]}: a {shape} thrust demand of {spec.demand:g} N")
        else:
            what = f"Open loop: a {shape} to {100 * spec.fraction:g} % of each model's command range"
        self.status.object = (f'<span class="rda-status rda-thr-status" data-runs="{self.runs}">{esc(what)} at '
                              f'u_a = {esc(f"{spec.u_a:g}")} m/s; {esc(len(response_models))} model(s).</span>')
        refused = getattr(self, "refused", {})
        if refused:
            self.drive_note.show(f"Not run with {tm.DRIVE_TITLES[spec.drive].lower()}: "
                                 + "; ".join(f"{k}: {v}" for k, v in refused.items()))
        else:
            self.drive_note.clear()

    def _show_steady(self, key, steady):
        self._steady_key = key
        self.steady = steady
        self.plots.show_steady(*steady)

    # ------------------------------------------------------------------ export
    def csv_text(self):
        if self.data is None:
            return ""
        unit = "N" if getattr(self, "shown_spec", None) is not None and self.shown_spec.controlled \
            else "model's unit"
        return tm.csv_text(self.data, self.shown_models, unit)

    def _csv(self):
        return io.BytesIO(self.csv_text().encode("utf-8"))

    def toml_text(self):
        name = self.edit_model.value
        values = {k: v for k, v in self.edits.get(name, {}).items() if v is not None}
        return tomli_w.dumps(tm.toml_doc(name, self.parameter_set.value, self.base(name), values))

    def _toml(self):
        self.dl_toml.filename = f"rda_thruster_{self.edit_model.value}.toml"
        return io.BytesIO(self.toml_text().encode("utf-8"))

    def use_on_vehicle(self):
        """Hand the chosen vehicle, every thruster on the edited model (its constants as shown) and the
        chosen drive as its thruster controller, to the Simulate page (via the shell's ``handoff``)."""
        name, mode, veh = self.edit_model.value, self.drive.value, self.vehicle.value
        th, bad = tm.check(self.base(name), self.edits.get(name, {}))
        if bad:
            self.use_note.clear()
            self.alert.show("Use on vehicle: fix the parameters first:\n"
                            + "\n".join(f"{name}: {m}" for m in bad.values()))
            return
        try:
            if mode != "open_loop":
                tm.controller_for(th, mode)            # the core's reason if this model has no such drive
            filename, text = tm.vehicle_file(veh, th, self.parameter_set.value, mode)
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message
            self.use_note.clear()
            self.alert.show(describe("Use on vehicle", exc))
            return
        if mode == "open_loop" and tm.needs_drive(veh, th):
            self.use_note.show(f"{tm.MODEL_TITLES.get(name, name)} takes {th.input_units[0]} open loop: on Simulate "
                               "its commands are the model's; the vehicle controllers' thrust demands need a "
                               "thruster controller (choose a Drive).")
        else:
            self.use_note.clear()
        self.handoff = (filename, text)

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        def title(text):
            return panes.HTML(f'<h3 class="rda-section-title">{text}</h3>', margin=(5, 5, 0, 5))
        controls = pn.Column(
            title("Thrusters"), self.parameter_set,
            panes.HTML("<small>Models (overlaid)</small>", margin=(0, 5)), self.model_choice, self.note,
            title("Input"), self.drive, self.drive_note,
            self.command_row,
            self.shape_row,
            pn.Row(self.u_a, self.t_final),
            panes.HTML("<small>From rest at a fixed advance speed u_a. Open loop: the command is a fraction of "
                         "each model's range (volts, N m or rev/s); with a thruster controller it is the thrust "
                         "demand [N]. The ramp rises at its rate and holds the level; the sine is level + "
                         "amplitude sin(2 pi f t).</small>", margin=(0, 5)),
            title("Parameters"), self.edit_model, self.sources, self.param_box, self.reset,
            title("Export"), pn.Row(self.dl_csv, self.dl_toml),
            panes.HTML("<small>Use on vehicle: the vehicle with every thruster on the edited model (the "
                         "parameters above) and the chosen Drive as its thruster controller, opened on "
                         "Simulate.</small>", margin=(0, 5)),
            pn.Row(self.vehicle, self.use_button), self.use_note, width=440)
        main = pn.Column(self.alert, self.status, self.tabs, sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")
