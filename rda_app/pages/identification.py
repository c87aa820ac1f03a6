"""The Identification page: a sine-correlation frequency sweep of a plant against its linear model,
a transfer-function fit, and the damping fit of :mod:`rda_app.components.identification_damping`.

All numbers come from :mod:`rda_core.identification` (``frequency_response``
in a worker process with progress and Cancel, then ``compare_with_linear``
and ``fit_transfer_function``); the page collects the choices, draws the Bode
plot of the measured points against the model, the error table and one
point's correlator traces.  Names from a vehicle file are shown as text
(escaped).  The settings are checked on the page first (a bad field is named
with its limit, no worker is started).

The Bode plot's data are one ColumnDataSource named ``rda-ident-bode`` (found
in the browser by name): ``w`` [rad/s], the measured response ``re_m``/``im_m``
(``FrequencyAnalysis.response``), its gain ``gm`` [dB] and unwrapped phase
``pm`` [deg], the 95 % intervals of the gain ``glo``/``ghi`` [dB] and of the
phase ``plo``/``phi`` [deg] (repeats > 1, else equal to ``gm``, ``pm``), the
linear model's ``gl``, ``pl``, the model times the describing function of the
input distortion ``gp``, ``pp`` (equal to the model without distortion) and the
fitted transfer function's ``gf``, ``pf`` (NaN without a fit).  The correlator
traces are ``rda-ident-trace`` (``t``, ``R``, ``I``).
"""

import io
from typing import NamedTuple

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, HoverTool, Whisker
from bokeh.plotting import figure

import rda_core as rda
from rda_app import jobs
from rda_app.components import panes
from rda_app.components.errors import InputError, describe
from rda_app.components.identification_damping import DampingPanel
from rda_app.components.job_panel import progress_updater, set_job_controls
from rda_app.components.text import Message, esc
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import run_locked, with_document_lock
from rda_app.runner import VehicleSource


class SweepSpec(NamedTuple):
    """Picklable arguments of one sweep (0 for saturation: none; 0 poles: no fit)."""

    vehicle: VehicleSource
    input: str
    output: str
    omega_min: float
    omega_max: float
    n_omega: int
    amplitude: float
    settle_cycles: int
    cycles: int
    noise: float
    seed: int
    offset: float = 0.0
    measured_input: bool = False
    quantization: float = 0.0
    saturation: float = 0.0
    deadband: float = 0.0
    repeats: int = 1
    trace_point: int = 0
    n_poles: int = 0
    n_zeros: int = 0
    plant: str = "thrusters"


#: what the sweep is run on: label -> key of :func:`plant_arguments`
PLANTS = {"Vehicle with its thrusters": "thrusters", "Vehicle alone (thrust inputs, no thruster lag)": "vehicle",
          "Closed loop (PID, the vehicle's default gains)": "pid"}


def plant_arguments(kind, vehicle):
    """``controller=`` and ``actuators=`` of :func:`rda_core.build_plant` for a plant kind of :data:`PLANTS`."""
    if kind == "vehicle":
        return {"controller": None, "actuators": None}
    if kind == "pid":
        return {"controller": rda.control.PID.default_for(vehicle), "actuators": "default"}
    return {"controller": None, "actuators": "default"}


def _operating_inputs(spec, vehicle):
    """``u0`` as ``{input: offset}`` when an offset is set (the other inputs at their defaults)."""
    return {spec.input: spec.offset} if spec.offset != 0 else None


def run_sweep(spec, report=None, cancel=None):
    """Worker: the sweep, its comparison and fit; yields a dict of plain arrays and table rows."""
    if not spec.omega_min < spec.omega_max:
        raise rda.ConfigurationError(f"omega: the lowest frequency ({spec.omega_min:g} rad/s) must be below the "
                                     f"highest ({spec.omega_max:g} rad/s)")
    from rda_core import identification as ident
    vehicle = spec.vehicle.load()
    omega = np.logspace(np.log10(spec.omega_min), np.log10(spec.omega_max), spec.n_omega) \
        if spec.omega_min > 0 and spec.omega_max > 0 else np.array([spec.omega_min, spec.omega_max])
    fra = ident.frequency_response(vehicle, input=spec.input, output=spec.output, omega=omega,
                                   amplitude=spec.amplitude, settle_cycles=spec.settle_cycles, cycles=spec.cycles,
                                   noise=spec.noise, seed=spec.seed, u0=_operating_inputs(spec, vehicle),
                                   measured_input=spec.measured_input, quantization=spec.quantization,
                                   saturation=spec.saturation or None, deadband=spec.deadband,
                                   repeats=spec.repeats, trace_point=min(spec.trace_point, len(omega) - 1),
                                   progress=report, cancel=cancel, **plant_arguments(spec.plant, vehicle))
    cmp = ident.compare_with_linear(fra)
    tr = fra.trace()
    table = fra.to_dataframe()
    table["model gain [dB]"] = 20 * np.log10(np.abs(cmp.model))
    table["model phase [deg]"] = np.degrees(np.unwrap(np.angle(cmp.model)))
    table["gain error [dB]"] = cmp.gain_error_db
    table["phase error [deg]"] = cmp.phase_error_deg
    part = {"omega": fra.omega, "measured": fra.response, "model": cmp.model, "predicted": cmp.predicted,
            "describing_function": complex(cmp.describing_function), "rows": cmp.rows(),
            "gain_ci95": fra.gain_ci95, "phase_ci95": fra.phase_ci95, "repeats": spec.repeats,
            "trace": {"t": tr.t, "R": tr.R, "I": tr.I, "omega": tr.omega, "point": fra.trace_point},
            "wall_time": fra.wall_time, "engine": fra.engine, "input": fra.input, "output": fra.output,
            "distortion": _distortion_text(spec), "measured_input": spec.measured_input, "fit": None,
            "plant": spec.plant}
    if spec.n_poles > 0:
        fit = ident.fit_transfer_function(fra, n_poles=spec.n_poles, n_zeros=spec.n_zeros)
        part["fit"] = {"fitted": fit.fitted, "num": fit.num, "den": fit.den, "poles": fit.poles, "rms": fit.rms,
                       "stable": fit.stable}
        table["fit gain [dB]"] = 20 * np.log10(np.abs(fit.fitted))
        table["fit phase [deg]"] = np.degrees(np.unwrap(np.angle(fit.fitted)))
    part["csv"] = table.to_csv(index=False)
    yield part


def _distortion_text(spec):
    parts = []
    if spec.saturation:
        parts.append(f"saturation +-{spec.saturation:g}")
    if spec.deadband:
        parts.append(f"dead band +-{spec.deadband:g}")
    return " and ".join(parts)


BODE = "rda-ident-bode"
TRACE = "rda-ident-trace"
BODE_COLUMNS = ("w", "re_m", "im_m", "gm", "glo", "ghi", "gl", "pm", "plo", "phi", "pl", "gp", "pp", "gf", "pf")


def _db(g):
    return 20 * np.log10(np.abs(g))


def bode_data(part):
    """The Bode plot's columns from a sweep result (the core's complex responses)."""
    w = np.asarray(part["omega"], dtype=float)
    meas, model = np.asarray(part["measured"]), np.asarray(part["model"])
    predicted = np.asarray(part.get("predicted", model))
    ci = np.asarray(part.get("gain_ci95", np.full(w.size, np.nan)), dtype=float)
    ci = np.where(np.isfinite(ci), ci, 0.0)
    pci = np.asarray(part.get("phase_ci95", np.full(w.size, np.nan)), dtype=float)
    pci = np.where(np.isfinite(pci), pci, 0.0)
    phase = np.degrees(np.unwrap(np.angle(meas)))
    gain = np.abs(meas)
    fit = part.get("fit")
    fitted = np.asarray(fit["fitted"]) if fit else np.full(w.size, np.nan + 0j)
    return {"w": w, "re_m": meas.real.astype(float), "im_m": meas.imag.astype(float),
            "gm": _db(meas), "glo": 20 * np.log10(np.maximum(gain - ci, 1e-300)), "ghi": 20 * np.log10(gain + ci),
            "gl": _db(model), "pm": phase, "plo": phase - pci, "phi": phase + pci,
            "pl": np.degrees(np.unwrap(np.angle(model))), "gp": _db(predicted),
            "pp": np.degrees(np.unwrap(np.angle(predicted))),
            "gf": _db(fitted) if fit else fitted.real, "pf": np.degrees(np.unwrap(np.angle(fitted))) if fit
            else fitted.real}


def bode_figures(src):
    """Gain [dB] and phase [deg] figures of measured points against the model (``src``: :func:`bode_data`)."""
    gain = figure(x_axis_type="log", height=260, sizing_mode="stretch_width", title="Gain",
                  x_axis_label="omega [rad/s]", y_axis_label="gain [dB]")
    phase = figure(x_axis_type="log", height=260, sizing_mode="stretch_width", title="Phase", x_range=gain.x_range,
                   x_axis_label="omega [rad/s]", y_axis_label="phase [deg]")
    renderers = {}
    for f, g in ((gain, "g"), (phase, "p")):
        f.line("w", f"{g}l", source=src, legend_label="linear model", line_width=2, color="#1f77b4")
        renderers[f"{g}p"] = f.line("w", f"{g}p", source=src, legend_label="N(A) x model", line_width=2,
                                    line_dash="dashed", color="#9467bd", visible=False)
        renderers[f"{g}f"] = f.line("w", f"{g}f", source=src, legend_label="fitted transfer function",
                                    line_width=2, line_dash="dotted", color="#2ca02c", visible=False)
        f.scatter("w", f"{g}m", source=src, legend_label="measured", size=7, color="#d62728")
    gain.add_layout(Whisker(source=src, base="w", lower="glo", upper="ghi", line_color="#d62728"))
    phase.add_layout(Whisker(source=src, base="w", lower="plo", upper="phi", line_color="#d62728"))
    for f in (gain, phase):
        f.add_tools(HoverTool(tooltips=[("omega", "@w{0.000} rad/s"), ("measured", "@gm{0.00} dB, @pm{0.0} deg"),
                                        ("model", "@gl{0.00} dB, @pl{0.0} deg")]))
        f.legend.click_policy = "hide"
        f.add_layout(f.legend[0], "right")
    return gain, phase, renderers


def trace_figure(src):
    """The correlator outputs R(t), I(t) of one point over its measured cycles."""
    fig = figure(height=220, sizing_mode="stretch_width", title="Correlator traces of one point",
                 x_axis_label="t [s]", y_axis_label="R, I [output unit / input unit]")
    fig.line("t", "R", source=src, legend_label="R(t) (real part)", line_width=2, color="#1f77b4")
    fig.line("t", "I", source=src, legend_label="I(t) (imaginary part)", line_width=2, color="#ff7f0e")
    fig.legend.location = "top_right"
    return fig


class IdentificationPage(pn.viewable.Viewer):
    """UI state of the Identification page for one session."""

    running = param.Boolean(default=False)
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self.picker = VehiclePicker()
        self.plant = pn.widgets.Select(label="Plant", options=PLANTS, value="thrusters",
                                       css_classes=["rda-ident-plant"])
        self.input = pn.widgets.Select(label="Input")
        self.output = pn.widgets.Select(label="Output")
        self.w_min = pn.widgets.FloatInput(label="Lowest frequency [rad/s]", value=0.01, start=1e-4, step=0.01,
                                           css_classes=["rda-ident-wmin"])
        self.w_max = pn.widgets.FloatInput(label="Highest frequency [rad/s]", value=10.0, start=1e-4, step=1.0,
                                           css_classes=["rda-ident-wmax"])
        self.n_w = pn.widgets.IntInput(label="Frequencies", value=20, start=1, end=200,
                                       css_classes=["rda-ident-nw"])
        self.amplitude = pn.widgets.FloatInput(label="Amplitude (input unit)", value=5.0, start=0.0, step=1.0,
                                               css_classes=["rda-ident-amplitude"])
        self.offset = pn.widgets.FloatInput(label="Offset u0 (input unit)", value=0.0, step=1.0,
                                            css_classes=["rda-ident-offset"])
        self.settle = pn.widgets.IntInput(label="Settling cycles", value=5, start=0, end=1000,
                                          css_classes=["rda-ident-settle"])
        self.cycles = pn.widgets.IntInput(label="Measured cycles", value=10, start=1, end=1000,
                                          css_classes=["rda-ident-cycles"])
        self.noise = pn.widgets.FloatInput(label="Output noise (std, output unit)", value=0.0, start=0.0, step=1e-3,
                                           css_classes=["rda-ident-noise"])
        self.seed = pn.widgets.IntInput(label="Seed", value=0, start=0, css_classes=["rda-ident-seed"])
        self.repeats = pn.widgets.IntInput(label="Repeats (seeds, for the 95 % intervals)", value=1, start=1,
                                           end=1000, css_classes=["rda-ident-repeats"])
        self.quantization = pn.widgets.FloatInput(label="Output quantisation step (0: none)", value=0.0, start=0.0,
                                                  css_classes=["rda-ident-quant"])
        self.saturation = pn.widgets.FloatInput(label="Input saturation +-L (0: none)", value=0.0, start=0.0,
                                                css_classes=["rda-ident-sat"])
        self.deadband = pn.widgets.FloatInput(label="Input dead band half-width (0: none)", value=0.0, start=0.0,
                                              css_classes=["rda-ident-dead"])
        self.measured_input = pn.widgets.Checkbox(label="Measured input (correlate it too and divide)",
                                                  value=False, css_classes=["rda-ident-measured"])
        self.trace_point = pn.widgets.IntInput(label="Correlator traces of point (1 = lowest frequency)", value=1,
                                               start=1, end=200, css_classes=["rda-ident-tracepoint"])
        self.n_poles = pn.widgets.IntInput(label="Fit: poles (0: no fit)", value=0, start=0, end=12,
                                           css_classes=["rda-ident-npoles"])
        self.n_zeros = pn.widgets.IntInput(label="Fit: zeros", value=0, start=0, end=12,
                                           css_classes=["rda-ident-nzeros"])
        self.run_button = pn.widgets.Button(label="Run sweep", color="primary", css_classes=["rda-ident-run"])
        self.cancel_button = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                               css_classes=["rda-cancel"])
        self.progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width", height=18)
        self.alert = Message(css_classes=["rda-ident-error"])
        self.status = panes.HTML('<span class="rda-status">Choose a plant and press Run sweep.</span>')
        self.notes = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-ident-notes"])
        self.body = pn.Column(sizing_mode="stretch_width")
        self.source = ColumnDataSource({k: [] for k in BODE_COLUMNS}, name=BODE)
        self.trace_source = ColumnDataSource({"t": [], "R": [], "I": []}, name=TRACE)
        self.download = pn.widgets.FileDownload(callback=self._csv, filename="rda_frequency_response.csv",
                                                label="Download the sweep (CSV)", disabled=True,
                                                css_classes=["rda-ident-dl-sweep"])
        self.damping = DampingPanel(self.picker)
        self._figures = None
        self.part = None
        self._job = None
        self.run_button.on_click(self.run)
        self.cancel_button.on_click(lambda _: self.cancel())
        self.picker.param.watch(lambda e: self._offer(), "vehicle")
        self.plant.param.watch(lambda e: self._offer(), "value")
        self._offer()

    def _offer(self):
        """Inputs and outputs of the chosen vehicle's plant (thrusters, alone or in a closed loop)."""
        vehicle = self.picker.vehicle
        if vehicle is None:
            return
        try:
            plant = rda.build_plant(vehicle, **plant_arguments(self.plant.value, vehicle))
        except Exception as exc:  # noqa: BLE001 - shown; Run reports it again
            self.alert.show(describe(f"Plant ({self.plant.value})", exc))
            return
        self.alert.clear()
        self.input.options = list(plant.input_names)
        self.output.options = rda.identification.measurable_outputs(plant)
        self.input.value = plant.input_names[0]
        self.output.value = "u" if "u" in plant.state_names else plant.state_names[0]

    def spec(self):
        """The sweep's settings; an ``InputError`` names a bad field and its limit."""
        def need(widget, lo=None, hi=None, above=None):
            v = widget.value
            if v is None or (isinstance(v, float) and not np.isfinite(v)):
                raise InputError(f"{widget.label}: give a value")
            if above is not None and not v > above:
                raise InputError(f"{widget.label}: must be > {above:g}, got {v:g}")
            if lo is not None and v < lo or hi is not None and v > hi:
                raise InputError(f"{widget.label}: must be between {lo:g} and {hi:g}, got {v:g}")
            return v
        need(self.w_min, above=0.0)
        need(self.w_max, above=0.0)
        if not self.w_min.value < self.w_max.value:
            raise InputError(f"{self.w_min.label}: must be below the highest frequency ({self.w_max.value:g} "
                             f"rad/s), got {self.w_min.value:g}")
        need(self.n_w, 1, 200)
        need(self.amplitude, above=0.0)
        need(self.amplitude, 0.0, 1e7)
        need(self.settle, 0, 1000)
        need(self.cycles, 1, 1000)
        need(self.noise, 0.0, 1e6)
        need(self.seed, 0, 2 ** 32 - 1)
        need(self.repeats, 1, 1000)
        if self.repeats.value * self.n_w.value * self.cycles.value > 2_000_000:
            raise InputError(f"{self.repeats.label}: repeats x frequencies x cycles must be at most 2,000,000, "
                             f"got {self.repeats.value * self.n_w.value * self.cycles.value:,}")
        need(self.trace_point, 1, self.n_w.value)
        need(self.n_poles, 0, 12)
        need(self.n_zeros, 0, self.n_poles.value)
        return SweepSpec(self.picker.source, str(self.input.value), str(self.output.value), float(need(self.w_min)),
                         float(need(self.w_max)), int(need(self.n_w)), float(need(self.amplitude)),
                         int(need(self.settle)), int(need(self.cycles)), float(need(self.noise)),
                         int(need(self.seed)), offset=float(need(self.offset, -1e7, 1e7)),
                         measured_input=bool(self.measured_input.value),
                         quantization=float(need(self.quantization, 0.0, 1e6)),
                         saturation=float(need(self.saturation, 0.0, 1e7)),
                         deadband=float(need(self.deadband, 0.0, 1e7)), repeats=int(self.repeats.value),
                         trace_point=int(self.trace_point.value) - 1, n_poles=int(self.n_poles.value),
                         n_zeros=int(self.n_zeros.value), plant=str(self.plant.value))

    async def run(self, event=None):
        """The sweep in a worker process; errors name the field and keep the previous results."""
        if self.running:
            return
        try:
            spec = await run_locked(self.spec)
        except Exception as exc:  # noqa: BLE001
            await run_locked(self.alert.show, describe("Settings", exc))
            return
        self._job = job = jobs.Job("identification")
        await run_locked(self._set_running, True)
        try:
            await job.run(run_sweep, (spec,), on_part=self._on_part,
                          on_progress=progress_updater(self.progress))
        except rda.SimulationCancelled as exc:
            await run_locked(self.alert.show, f"Cancelled: {exc}. The previous results are kept.", "warning")
        except Exception as exc:  # noqa: BLE001
            await run_locked(self.alert.show, describe("Sweep", exc))
        finally:
            await run_locked(self._set_running, False)

    def cancel(self):
        if self._job is not None:
            self._job.cancel.set()

    def _set_running(self, running):
        self.running = running
        set_job_controls(running, self.run_button, self.cancel_button, self.progress)
        if running:
            self.alert.clear()
            self.status.object = '<span class="rda-status">Running...</span>'

    def _on_part(self, part):
        with_document_lock(self.show, part)

    def _notes(self, part):
        """What the distortion, the repeats and the fit mean for this sweep (HTML, escaped)."""
        lines = []
        N = complex(part.get("describing_function", 1.0))
        if part.get("distortion"):
            if part.get("measured_input"):
                lines.append(f"Input {esc(part['distortion'])}: the measured input divides its describing "
                             "function out, so the points follow the linear model.")
            else:
                lines.append(f"Input {esc(part['distortion'])}: describing function N(A) = {abs(N):.4g} "
                             f"({20 * np.log10(max(abs(N), 1e-300)):.2f} dB); the dashed line is N(A) times the "
                             "linear model, which the points follow.")
        if part.get("repeats", 1) > 1:
            lines.append(f"Bars: 95 % intervals of the gain and the phase over {int(part['repeats'])} noise "
                         "seeds (the table gives them too).")
        fit = part.get("fit")
        if fit:
            poles = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" if abs(p.imag) > 0 else f"{p.real:.4g}"
                              for p in np.asarray(fit["poles"]))
            lines.append(f"Fitted transfer function (dotted): poles {esc(poles)} rad/s, relative RMS error "
                         f"{fit['rms']:.3g}, {'stable' if fit['stable'] else 'NOT stable'}.")
        tr = part.get("trace")
        if tr:
            ending = ("R and I end at the measured response." if part.get("repeats", 1) == 1 else
                      "R and I are the first seed's; they end at its measurement.")
            lines.append(f"Correlator traces: point {int(tr['point']) + 1}, omega = {tr['omega']:.4g} rad/s; "
                         f"{ending}")
        return "".join(f"<div>{line}</div>" for line in lines)

    def show(self, part):
        """Bode plot, error table, correlator traces and notes of one sweep result."""
        import pandas as pd
        self.runs += 1
        self.part = part
        self.source.data = bode_data(part)
        tr = part.get("trace")
        if tr:
            self.trace_source.data = {"t": np.asarray(tr["t"]), "R": np.asarray(tr["R"]), "I": np.asarray(tr["I"])}
        if self._figures is None:
            gain, phase, self._renderers = bode_figures(self.source)
            self._figures = [pn.pane.Bokeh(f, sizing_mode="stretch_width")
                             for f in (gain, phase, trace_figure(self.trace_source))]
        distorted = bool(part.get("distortion")) and not part.get("measured_input")
        for key, visible in (("gp", distorted), ("pp", distorted), ("gf", bool(part.get("fit"))),
                             ("pf", bool(part.get("fit")))):
            self._renderers[key].visible = visible
        gain, phase, traces = self._figures
        table = pd.DataFrame(part["rows"])
        if part.get("repeats", 1) > 1:
            table.insert(2, "gain ci95 (abs)", np.asarray(part["gain_ci95"], dtype=float))
            table.insert(len(table.columns) - 2, "phase ci95 [deg]", np.asarray(part["phase_ci95"], dtype=float))
        plant = {v: k for k, v in PLANTS.items()}.get(part.get("plant"), "")
        self.status.object = (f'<span class="rda-ident-summary" data-runs="{self.runs}">Sweep {self.runs}: '
                              f'{esc(plant)}, {esc(part["input"])} &rarr; {esc(part["output"])}, {len(part["omega"])} '
                              f'frequencies, {esc(part["engine"])} engine, {part["wall_time"]:.2f} s.</span>')
        self.notes.object = self._notes(part)
        self.download.disabled = not part.get("csv")
        self.body.objects = [gain, phase, self.notes,
                             panes.Markdown("**Measured against rda.linearize at the same operating point**"),
                             panes.DataFrame(table, index=False, float_format="{:.5g}".format,
                                               css_classes=["rda-table", "rda-ident-table"],
                                               sizing_mode="stretch_width",
                                               stylesheets=[":host { overflow-x: auto; max-width: 100%; }"]),
                             traces, self.download]

    def _csv(self):
        return io.StringIO(self.part["csv"] if self.part and self.part.get("csv") else "")

    def __panel__(self):
        options = pn.Card(self.offset, self.repeats, self.quantization, self.saturation, self.deadband,
                          self.measured_input, self.trace_point, self.n_poles, self.n_zeros,
                          title="Measurement, distortion, fit", collapsed=True, sizing_mode="stretch_width",
                          css_classes=["rda-ident-options"])
        controls = pn.Column(self.plant, self.input, self.output, self.w_min, self.w_max, self.n_w, self.amplitude,
                             self.settle, self.cycles, self.noise, self.seed, options,
                             pn.Row(self.run_button, self.cancel_button), self.progress, self.alert, width=360)
        sweep = pn.Row(controls, pn.Column(self.status, self.body, sizing_mode="stretch_width"),
                       sizing_mode="stretch_width")
        tabs = pn.Tabs(("Frequency sweep", sweep), ("Damping fit", self.damping), dynamic=False,
                       sizing_mode="stretch_width", css_classes=["rda-ident-tabs"])
        return pn.Column("## Identification", pn.Row(self.picker, width=360), tabs, sizing_mode="stretch_width")
