"""The Thrusters page: propeller models of ``rda.thrusters`` side by side.

Choose a parameter set (RRC ROV II or the T200), the models to overlay and
one model's constants to edit (with their units and sources).  The page shows
the open-loop step response (``th.response``: thrust, shaft speed, torque,
current, electrical and shaft power) at a fixed advance speed, and the steady
thrust (``th.steady_thrust``) against the command and against the advance
speed in four quadrants.  Every number comes from ``rda_core`` through
:mod:`rda_app.components.thrusters_model`; a rejected constant is shown with
the core's reason (its limit) and nothing is run until it is fixed.

In a server the work runs in a thread, the latest settings win: the step
response first (a few ms per model), then the steady-thrust curves (about
0.4 s for five models).
"""

import asyncio
import io
import math
from functools import partial

import panel as pn
import param
import tomli_w

from rda_app.components import thrusters_model as tm
from rda_app.components.errors import USER_ERRORS, InputError, describe
from rda_app.components.text import Message, esc
from rda_app.components.thrusters_plots import ThrusterPlots
from rda_app.document import with_document_lock

INVALID_CSS = (":host(.rda-invalid) input { border-color: #dc3545 !important; background: #fff5f5; } "
               ":host(.rda-invalid) label { color: #b02a37; }")
NOTE_CSS = ".rda-thr-note { font-size: 0.78rem; color: #555; line-height: 1.2; margin: 0; }"
DEFAULT_MODELS = ("axial_flow", "ambient_flow", "shaft", "advance_ratio", "motor_lag")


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
        self.reset = pn.widgets.Button(label="Reset parameters", color="light", css_classes=["rda-thr-reset"])
        self.param_box = pn.Column(sizing_mode="stretch_width", css_classes=["rda-thr-params"])
        self.sources = pn.pane.HTML("", sizing_mode="stretch_width", stylesheets=[NOTE_CSS])
        self.alert = Message(kind="danger", css_classes=["rda-thr-error"])
        self.note = Message(kind="info", css_classes=["rda-thr-note-msg"])
        self.status = pn.pane.HTML('<span class="rda-status rda-thr-status" data-runs="0">No run yet.</span>',
                                   sizing_mode="stretch_width", height=30)
        self.plots = ThrusterPlots()
        self.dl_csv = pn.widgets.FileDownload(callback=self._csv, filename="rda_thrusters_response.csv",
                                              label="Response (CSV)", color="light",
                                              css_classes=["rda-thr-csv"])
        self.dl_toml = pn.widgets.FileDownload(callback=self._toml, filename="rda_thruster.toml",
                                               label="Parameters (TOML)", color="light",
                                               css_classes=["rda-thr-toml"])
        self.inputs = {}
        self.parameter_set.param.watch(lambda e: self.set_parameter_set(e.new), "value")
        self.model_choice.param.watch(lambda e: self._on_models(), "value")
        self.edit_model.param.watch(lambda e: self._build_editor(), "value")
        self.reset.on_click(lambda _: self.reset_parameters())
        for w in (self.fraction, self.u_a, self.t_final):
            w.param.watch(lambda e: self.request_update(), "value")
        self.tabs = pn.Tabs(("Step response", self.plots.response_pane), ("Steady thrust", self.plots.steady_pane),
                            dynamic=False, sizing_mode="stretch_width")
        self.set_parameter_set("rrc_rov2", run=False)
        self._hold = False
        self.update()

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
            names, why = tm.offered(key)
            self.edits = {}
            chosen = [m for m in (self.model_choice.value or DEFAULT_MODELS) if m in names] or \
                [m for m in DEFAULT_MODELS if m in names]
            self.model_choice.param.update(options={tm.MODEL_TITLES[n]: n for n in names}, value=chosen)
            edit = self.edit_model.value if self.edit_model.value in names else chosen[0]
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
            note = pn.pane.HTML(f'<p class="rda-thr-note">{esc(r.description)}<br><i>{esc(r.source)}</i></p>',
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

    def _mark_invalid(self):
        bad = self.problems.get(self.edit_model.value, {}) if self.problems else {}
        for name, box in self.inputs.items():
            classes = [c for c in box.css_classes if c != "rda-invalid"]
            if name in bad:
                classes.append("rda-invalid")
            if classes != box.css_classes:
                box.css_classes = classes

    # ------------------------------------------------------------------ runs
    def spec(self):
        """The step settings (an ``InputError`` names a bad field)."""
        f, ua, tf = self.fraction.value, self.u_a.value, self.t_final.value
        if f is None or not math.isfinite(f) or not -100.0 <= f <= 100.0:
            raise InputError(f"Step command: must be between -100 and 100 % of the range, got {f}")
        if ua is None or not math.isfinite(ua) or not -5.0 <= ua <= 5.0:
            raise InputError(f"Advance speed u_a: must be between -5 and 5 m/s, got {ua}")
        if tf is None or not math.isfinite(tf) or not 0.01 <= tf <= 60.0:
            raise InputError(f"Duration: must be between 0.01 and 60 s, got {tf}")
        return tm.StepSpec(fraction=f / 100.0, u_a=float(ua), t_final=float(tf))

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

    def _args(self):
        spec = self.spec()
        ths, problems = self.thrusters()
        return spec, ths, problems

    def update(self):
        """Recompute now (outside a server, or called by the update loop's stages)."""
        try:
            spec, ths, problems = self._args()
        except Exception as exc:  # noqa: BLE001
            self._fail(str(exc) if isinstance(exc, USER_ERRORS) else describe("Settings", exc))
            return
        if problems:
            self._refuse(problems)
            return
        try:
            data = tm.response_data(ths, spec)
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Step response", exc))
            return
        self._show(data, list(ths))
        try:
            steady = tm.steady_curves(ths, spec.fraction, spec.u_a)
        except Exception as exc:  # noqa: BLE001
            self._fail(describe("Steady thrust", exc))
            return
        self._show_steady(steady)

    def request_update(self):
        """Recompute after a change: in a server in a thread, the latest settings win."""
        if self._hold:
            return
        if not _in_server():
            self.update()
            return
        self._pending = True
        if not self._loop_running:
            self._loop_running = True
            pn.state.execute(self._update_loop)

    async def _update_loop(self):
        try:
            while self._pending:
                self._pending = False
                try:
                    spec, ths, problems = self._args()
                except Exception as exc:  # noqa: BLE001
                    with_document_lock(self._fail, str(exc) if isinstance(exc, USER_ERRORS)
                                       else describe("Settings", exc))
                    continue
                if problems:
                    with_document_lock(self._refuse, problems)
                    continue
                try:
                    data = await asyncio.to_thread(tm.response_data, ths, spec)
                except Exception as exc:  # noqa: BLE001
                    with_document_lock(self._fail, describe("Step response", exc))
                    continue
                with_document_lock(self._show, data, list(ths))
                if self._pending:
                    continue
                try:
                    steady = await asyncio.to_thread(tm.steady_curves, ths, spec.fraction, spec.u_a)
                except Exception as exc:  # noqa: BLE001
                    with_document_lock(self._fail, describe("Steady thrust", exc))
                    continue
                if not self._pending:
                    with_document_lock(self._show_steady, steady)
        finally:
            self._loop_running = False

    def _fail(self, text):
        self.alert.show(text)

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

    def _show(self, data, names):
        self.data = data
        self.shown_models = names
        self.runs += 1
        if self.problems:
            self.problems = {}
            self._mark_invalid()
        if self.alert.visible:
            self.alert.clear()
        response_models = [n for n in names if f"{n}__T" in data]
        self.plots.show_response(data, names, response_models)
        spec = self.spec()
        self.status.object = (f'<span class="rda-status rda-thr-status" data-runs="{self.runs}">Step to '
                              f'{esc(f"{100 * spec.fraction:g}")} % of each model\'s command range at u_a = '
                              f'{esc(f"{spec.u_a:g}")} m/s; {esc(len(response_models))} model(s).</span>')

    def _show_steady(self, steady):
        self.steady = steady
        self.plots.show_steady(*steady)

    # ------------------------------------------------------------------ export
    def csv_text(self):
        if self.data is None:
            return ""
        return tm.csv_text(self.data, self.shown_models)

    def _csv(self):
        return io.BytesIO(self.csv_text().encode("utf-8"))

    def toml_text(self):
        name = self.edit_model.value
        values = {k: v for k, v in self.edits.get(name, {}).items() if v is not None}
        return tomli_w.dumps(tm.toml_doc(name, self.parameter_set.value, self.base(name), values))

    def _toml(self):
        self.dl_toml.filename = f"rda_thruster_{self.edit_model.value}.toml"
        return io.BytesIO(self.toml_text().encode("utf-8"))

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        def title(text):
            return pn.pane.HTML(f'<h3 class="rda-section-title">{text}</h3>', margin=(5, 5, 0, 5))
        controls = pn.Column(
            title("Thrusters"), self.parameter_set,
            pn.pane.HTML("<small>Models (overlaid)</small>", margin=(0, 5)), self.model_choice, self.note,
            title("Step"), pn.Row(self.fraction, self.u_a, self.t_final),
            pn.pane.HTML("<small>From rest, a constant command (a fraction of each model's range: volts, N m "
                         "or rev/s) at a fixed advance speed u_a.</small>", margin=(0, 5)),
            title("Parameters"), self.edit_model, self.sources, self.param_box, self.reset,
            title("Export"), pn.Row(self.dl_csv, self.dl_toml), width=440)
        main = pn.Column(self.alert, self.status, self.tabs, sizing_mode="stretch_width")
        return pn.Row(controls, main, sizing_mode="stretch_width")
