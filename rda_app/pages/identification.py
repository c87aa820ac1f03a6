"""The Identification page: a sine-correlation frequency sweep of a plant against its linear model.

All numbers come from :mod:`rda_core.identification` (``frequency_response``
in a worker process with progress and Cancel, then ``compare_with_linear``);
the page collects the choices, draws the Bode plot of the measured points
against the model and the error table.  Names from a vehicle file are shown
as text (escaped).  The settings are checked on the page first (a bad field is
named with its limit, no worker is started).

The Bode plot's data are one ColumnDataSource named ``rda-ident-bode`` (found
in the browser by name): ``w`` [rad/s], the measured response ``re_m``/``im_m``
(``FrequencyAnalysis.response``), its gain ``gm`` [dB] and unwrapped phase
``pm`` [deg], and the linear model's ``gl``, ``pl``.
"""

from typing import NamedTuple

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.plotting import figure

import rda_core as rda
from rda_app import jobs
from rda_app.components.errors import InputError, describe
from rda_app.components.text import Message, esc
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import run_locked, with_document_lock
from rda_app.runner import VehicleSource


class SweepSpec(NamedTuple):
    """Picklable arguments of one sweep."""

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


def run_sweep(spec, report=None, cancel=None):
    """Worker: the sweep and its comparison; yields a dict of plain arrays and table rows."""
    if not spec.omega_min < spec.omega_max:
        raise rda.ConfigurationError(f"omega: the lowest frequency ({spec.omega_min:g} rad/s) must be below the "
                                     f"highest ({spec.omega_max:g} rad/s)")
    from rda_core import identification as ident
    vehicle = spec.vehicle.load()
    omega = np.logspace(np.log10(spec.omega_min), np.log10(spec.omega_max), spec.n_omega) \
        if spec.omega_min > 0 and spec.omega_max > 0 else np.array([spec.omega_min, spec.omega_max])
    fra = ident.frequency_response(vehicle, input=spec.input, output=spec.output, omega=omega,
                                   amplitude=spec.amplitude, settle_cycles=spec.settle_cycles, cycles=spec.cycles,
                                   noise=spec.noise, seed=spec.seed, progress=report, cancel=cancel)
    cmp = ident.compare_with_linear(fra)
    yield {"omega": fra.omega, "measured": fra.response, "model": cmp.model, "rows": cmp.rows(),
           "wall_time": fra.wall_time, "engine": fra.engine, "input": fra.input, "output": fra.output}


BODE = "rda-ident-bode"


def bode_data(part):
    """The Bode plot's columns from a sweep result (the core's complex responses)."""
    w = np.asarray(part["omega"], dtype=float)
    meas, model = np.asarray(part["measured"]), np.asarray(part["model"])
    return {"w": w, "re_m": meas.real.astype(float), "im_m": meas.imag.astype(float),
            "gm": 20 * np.log10(np.abs(meas)), "gl": 20 * np.log10(np.abs(model)),
            "pm": np.degrees(np.unwrap(np.angle(meas))), "pl": np.degrees(np.unwrap(np.angle(model)))}


def bode_figures(src):
    """Gain [dB] and phase [deg] figures of measured points against the model (``src``: :func:`bode_data`)."""
    gain = figure(x_axis_type="log", height=260, sizing_mode="stretch_width", title="Gain",
                  x_axis_label="omega [rad/s]", y_axis_label="gain [dB]")
    gain.line("w", "gl", source=src, legend_label="linear model", line_width=2, color="#1f77b4")
    gain.scatter("w", "gm", source=src, legend_label="measured", size=7, color="#d62728")
    phase = figure(x_axis_type="log", height=260, sizing_mode="stretch_width", title="Phase", x_range=gain.x_range,
                   x_axis_label="omega [rad/s]", y_axis_label="phase [deg]")
    phase.line("w", "pl", source=src, legend_label="linear model", line_width=2, color="#1f77b4")
    phase.scatter("w", "pm", source=src, legend_label="measured", size=7, color="#d62728")
    for f in (gain, phase):
        f.add_tools(HoverTool(tooltips=[("omega", "@w{0.000} rad/s"), ("measured", "@gm{0.00} dB, @pm{0.0} deg"),
                                        ("model", "@gl{0.00} dB, @pl{0.0} deg")]))
        f.legend.location = "bottom_left"
    return gain, phase


class IdentificationPage(pn.viewable.Viewer):
    """UI state of the Identification page for one session."""

    running = param.Boolean(default=False)
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self.picker = VehiclePicker()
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
        self.settle = pn.widgets.IntInput(label="Settling cycles", value=5, start=0, end=1000,
                                       css_classes=["rda-ident-settle"])
        self.cycles = pn.widgets.IntInput(label="Measured cycles", value=10, start=1, end=1000,
                                       css_classes=["rda-ident-cycles"])
        self.noise = pn.widgets.FloatInput(label="Output noise (std, output unit)", value=0.0, start=0.0, step=1e-3,
                                       css_classes=["rda-ident-noise"])
        self.seed = pn.widgets.IntInput(label="Seed", value=0, start=0,
                                       css_classes=["rda-ident-seed"])
        self.run_button = pn.widgets.Button(label="Run sweep", color="primary", css_classes=["rda-ident-run"])
        self.cancel_button = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                               css_classes=["rda-cancel"])
        self.progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width", height=18)
        self.alert = Message(css_classes=["rda-ident-error"])
        self.status = pn.pane.HTML('<span class="rda-status">Choose a plant and press Run sweep.</span>')
        self.body = pn.Column(sizing_mode="stretch_width")
        self.source = ColumnDataSource({k: [] for k in ("w", "re_m", "im_m", "gm", "gl", "pm", "pl")}, name=BODE)
        self._figures = None
        self.part = None
        self._job = None
        self._percent = -1
        self.run_button.on_click(self.run)
        self.cancel_button.on_click(lambda _: self.cancel())
        self.picker.param.watch(lambda e: self._offer(), "vehicle")
        self._offer()

    def _offer(self):
        """Inputs and outputs of the chosen vehicle's plant (with its default thrusters)."""
        vehicle = self.picker.vehicle
        if vehicle is None:
            return
        try:
            plant = rda.build_plant(vehicle)
        except Exception:  # noqa: BLE001 - Run reports the problem
            return
        from rda_core.identification.analyser import _signal_map
        self.input.options = list(plant.input_names)
        self.output.options = list(plant.state_names) + list(_signal_map(plant))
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
        need(self.settle, 0, 1000)
        need(self.cycles, 1, 1000)
        need(self.noise, 0.0, 1e6)
        need(self.seed, 0, 2 ** 32 - 1)
        return SweepSpec(self.picker.source, str(self.input.value), str(self.output.value), float(need(self.w_min)),
                         float(need(self.w_max)), int(need(self.n_w)), float(need(self.amplitude)),
                         int(need(self.settle)), int(need(self.cycles)), float(need(self.noise)),
                         int(need(self.seed)))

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
            await job.run(run_sweep, (spec,), on_part=self._on_part, on_progress=self._on_progress)
        except rda.SimulationCancelled as exc:
            await run_locked(self.alert.show, f"Cancelled: {exc}. The previous results are kept.", "warning")
        except Exception as exc:  # noqa: BLE001
            await run_locked(self.alert.show, describe("Sweep", exc))
        finally:
            await run_locked(self._set_running, False)

    def cancel(self):
        if self._job is not None:
            self._job.cancel.set()

    def _on_progress(self, fraction):
        percent = int(round(100 * fraction))
        if percent != self._percent:
            self._percent = percent
            with_document_lock(setattr, self.progress, "value", percent)

    def _set_running(self, running):
        self.running = running
        self.run_button.disabled = running
        self.cancel_button.disabled = not running
        if running:
            self._percent = 0
            self.progress.value = 0
            self.alert.clear()
            self.status.object = '<span class="rda-status">Running...</span>'

    def _on_part(self, part):
        with_document_lock(self.show, part)

    def show(self, part):
        """Bode plot and error table of one sweep result."""
        import pandas as pd
        self.runs += 1
        self.part = part
        self.source.data = bode_data(part)
        if self._figures is None:
            self._figures = [pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in bode_figures(self.source)]
        gain, phase = self._figures
        table = pd.DataFrame(part["rows"])
        self.status.object = (f'<span class="rda-ident-summary" data-runs="{self.runs}">Sweep {self.runs}: '
                              f'{esc(part["input"])} &rarr; {esc(part["output"])}, {len(part["omega"])} '
                              f'frequencies, {esc(part["engine"])} engine, {part["wall_time"]:.2f} s.</span>')
        self.body.objects = [gain, phase,
                             pn.pane.Markdown("**Measured against rda.linearize at the same operating point**"),
                             pn.pane.DataFrame(table, index=False, float_format="{:.5g}".format,
                                               css_classes=["rda-table", "rda-ident-table"],
                                               sizing_mode="stretch_width",
                                               stylesheets=[":host { overflow-x: auto; max-width: 100%; }"])]

    def __panel__(self):
        controls = pn.Column("## Identification", self.picker, self.input, self.output, self.w_min, self.w_max,
                             self.n_w, self.amplitude, self.settle, self.cycles, self.noise, self.seed,
                             pn.Row(self.run_button, self.cancel_button), self.progress, self.alert, width=360)
        return pn.Row(controls, pn.Column(self.status, self.body, sizing_mode="stretch_width"),
                      sizing_mode="stretch_width")
