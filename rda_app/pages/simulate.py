"""The Simulate page: vehicle, open-loop commands or a closed-loop controller, solver, Run, linked plots, CSV.

Closed loop offers every controller of ``rda.control`` that applies to the
chosen vehicle (``applies_to``), with its ``default_for`` gains and set-point
fields only on the DOFs it controls.

All numbers come from ``rda_core``: the page collects the user's choices,
calls :func:`rda_core.simulate` in the session's warm worker process
(:class:`rda_app.jobs.WarmWorker`) and displays the result.
Every callback changes the page under the document lock
(:mod:`rda_app.document`); text from a vehicle file is shown as text.
"""

import io

import panel as pn
import param

import rda_core as rda
from rda_app import jobs
from rda_app.components import panes
from rda_app.components.commands import OpenLoopEditor
from rda_app.components.controller_editor import ControllerEditor
from rda_app.components.controllers import for_worker
from rda_app.components.errors import InputError, describe
from rda_app.components.job_panel import progress_updater, set_job_controls
from rda_app.components.plots import ResultPlots
from rda_app.components.shown import show_only
from rda_app.components.solver import SolverSettings
from rda_app.components.text import Message, esc
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.document import batched, locked, run_locked, with_document_lock
from rda_app.results import plant_units, plot_groups
from rda_app.runner import SimulationSpec, run_simulation
from rda_app.signals import CommandSpec

OPEN_LOOP, CLOSED_LOOP = "Open loop", "Closed loop"

PAPER_NOTE = (
    "**Paper example** (RRC ROV II, PID Kp = [11, 11, 9, 1], Ki = [2, 4, 1, 2], Kd = [1, 1, 2, 1], "
    "set point [0.5, 0, 1, 0, 0, 0], 100 s): the heave loop is lightly damped, so z overshoots to "
    "about 1.68 m (68 %) and has not settled at 100 s; x peaks at about 0.79 m.")


class SimulatePage(pn.viewable.Viewer):
    """UI state of the Simulate page for one session.

    Attributes
    ----------
    result : rda_app.runner.RunOutput or None
        The last successful run (kept when a later run fails): plot columns
        and a summary.
    csv : str or None
        Its CSV text (``SimulationResult.to_csv()``), for the download.
    running : bool
    runs : int
        Number of successful runs (shown on the page, handy for tests).
    """

    result = param.Parameter(default=None)
    csv = param.String(default=None, allow_None=True, doc="CSV text of the last run (rda's to_csv).")
    running = param.Boolean(default=False)
    runs = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self.picker = VehiclePicker()
        self.open_loop = OpenLoopEditor(vehicle=self.picker.vehicle)
        self.scenario_note = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-scenario"])
        self._x0 = None
        self.pid = ControllerEditor(self.picker.vehicle)
        self.solver = SolverSettings()
        self.mode = pn.widgets.RadioButtonGroup(label="Mode", options=[OPEN_LOOP, CLOSED_LOOP], value=OPEN_LOOP,
                                                color="primary", variant="outline")
        self.preset = pn.widgets.Button(label="Paper example", color="success",
                                        css_classes=["rda-paper-preset"])
        self.run_button = pn.widgets.Button(label="Run", color="primary", css_classes=["rda-run"])
        self.cancel_button = pn.widgets.Button(label="Cancel", color="warning", disabled=True,
                                               css_classes=["rda-cancel"])
        self.progress = pn.indicators.Progress(value=0, max=100, sizing_mode="stretch_width", height=18,
                                               bar_color="primary")
        self.status = panes.HTML('<span class="rda-status">No run yet.</span>', sizing_mode="stretch_width")
        self.alert = Message(kind="danger", css_classes=["rda-run-error"])
        self.note = panes.Alert(PAPER_NOTE, alert_type="info", visible=False, sizing_mode="stretch_width",
                                  css_classes=["rda-paper-note"])
        self.download = pn.widgets.FileDownload(callback=self._csv, filename="rda_simulation.csv",
                                                label="Download CSV", disabled=True, color="light",
                                                css_classes=["rda-download"])
        self.plots = ResultPlots()
        self.open_loop_card = pn.Column(
            self.scenario_note,
            panes.HTML("<small>One signal per plant input: constant, step (0 before the step time) "
                         "or sine (value = amplitude).</small>"), self.open_loop, sizing_mode="stretch_width")
        self.pid_card = pn.Column(self.pid, sizing_mode="stretch_width")
        self._input_cards = (self.open_loop_card, self.pid_card)
        self.inputs_box = pn.Column(*self._input_cards, sizing_mode="stretch_width")
        self._job = None
        self.preset.on_click(self._on_preset)
        self.run_button.on_click(self.run)
        self.cancel_button.on_click(lambda _: self.cancel())
        self.mode.param.watch(self._on_mode, "value")
        self.pid.param.watch(self._on_controller, "changed")
        self.picker.param.watch(self._on_vehicle, "vehicle")
        self._sync_mode()
        if pn.state.curdoc is not None and pn.state.curdoc.session_context is not None:
            # the default scenario (its hover thrust is the first numba call of the server) and the
            # figures are made once the page is shown
            self.scenario_note.object = "<small>Loading the vehicle's default scenario...</small>"
            pn.state.onload(self._on_load)
        else:
            self._on_load()

    # ------------------------------------------------------------------ presets
    def apply_default_scenario(self):
        """The vehicle's default scenario (``rda.vehicles.default_scenario``) as open-loop commands.

        E.g. hover for the ROVs, cruise at 1.5 m/s for the NPS AUV; its
        duration, constant commands and initial state.
        """
        try:
            sc = rda.vehicles.default_scenario(self.picker.vehicle)
        except Exception as exc:  # noqa: BLE001 - no scenario: zero commands, default state
            self._x0 = None
            self.scenario_note.object = f"<small>No default scenario ({esc(exc)}).</small>"
            return
        self.open_loop.set_specs([CommandSpec("constant", float(v)) for v in sc["inputs"]])
        self.solver.duration.value = float(sc["t_final"])
        self._x0 = tuple(float(v) for v in sc["x0"])
        self.scenario_note.object = f"<small><b>Default scenario</b>: {esc(sc.get('description', ''))}</small>"

    def apply_paper_preset(self):
        """The paper's example: RRC ROV II, paper PID gains, eta_d = [0.5 0 1 0 0 0], 100 s."""
        self.picker.choose("rrc_rov2")
        self.mode.value = CLOSED_LOOP
        self.pid.set_paper_gains()
        self.pid.set_setpoint([0.5, 0.0, 1.0, 0.0, 0.0, 0.0])
        self.solver.set(100.0, rda.DEFAULT_METHOD, 1e-3)
        self.note.visible = True

    # ------------------------------------------------------------------ running
    def spec(self):
        """The run the page describes, as a :class:`~rda_app.runner.SimulationSpec`.

        Raises
        ------
        rda_core.RDAError
            With the field named.
        """
        if self.picker.vehicle is None:
            raise InputError("Vehicle: no vehicle loaded")
        if self.picker.checking:
            raise InputError("Vehicle: an uploaded file is still being checked")
        solver = self.solver.kwargs()
        if self.mode.value == CLOSED_LOOP:
            return SimulationSpec(self.picker.source, controller=for_worker(self.pid.controller()),
                                  setpoint=tuple(self.pid.setpoint()), **solver)
        return SimulationSpec(self.picker.source, commands=self.open_loop.specs(), x0=self._x0, **solver)

    async def run(self, event=None):
        """Run the simulation off the event loop and show the result.

        Errors become a message naming the field; the previous results stay.
        """
        if self.running:
            return
        try:  # one trip through the document lock: read the settings, show "Running..."
            spec = await run_locked(self._start)
        except Exception as exc:  # noqa: BLE001
            await run_locked(self._fail, describe("Settings", exc))
            return
        try:
            self._job = job = jobs.Job("simulation", reuse=True)  # the session's warm worker: no start-up per Run
            await job.run(run_simulation, (spec,), on_part=self._on_part,
                          on_progress=progress_updater(self.progress, on_error=self.internal_error),
                          on_queue=self._on_queue)
        except rda.SimulationCancelled as exc:
            await run_locked(self._fail, f"Cancelled: {exc}. The previous results are kept.", "warning")
        except Exception as exc:  # noqa: BLE001
            await run_locked(self._fail, describe("Simulation", exc))
        finally:
            await run_locked(self._set_running, False)

    def _start(self):
        """The run's spec (errors name the field), then the page in its running state."""
        spec = self.spec()
        self._set_running(True)
        return spec

    def cancel(self):
        """Ask the running simulation to stop."""
        if self._job is not None:
            self._job.cancel.set()

    # ------------------------------------------------------------------ helpers
    def _on_part(self, part):
        if isinstance(part, str):
            with_document_lock(self._set_csv, part, on_error=self.internal_error)
        else:
            with_document_lock(self._show_result, part, on_error=self.internal_error)

    def _on_queue(self, position):
        """The job's place in the server's queue (1 = next), 0 once it runs (rda_app.jobs)."""
        text = ("Running..." if position == 0 else "Waiting for a worker ("
                + ("next in line" if position == 1 else f"{position - 1} ahead") + ")...")
        with_document_lock(setattr, self.status, "object",
                           f'<span class="rda-status" data-position="{position}">{text}</span>')

    def _set_csv(self, text):
        self.csv = text
        self.download.disabled = False

    def _show_result(self, result):
        """The figures' data, the summary and the download's state: one message to the browser (batched)."""
        with batched():
            self.alert.clear()
            self.result = result
            self.plots.show(result.data, result.units, result.groups)
            self.runs += 1
            s = result.summary
            self.status.object = (f'<span class="rda-run-summary" data-runs="{self.runs}">Run {self.runs}: '
                                  f'{esc(s["vehicle"])}, {s["samples"]} samples to t = {s["t_end"]:g} s, '
                                  f'{s["method"]}, {s["nfev"]} evaluations, {s["wall_time"] * 1e3:.0f} ms.</span>')
            self.csv = None
            self.download.disabled = True  # until the CSV of this run arrives

    @locked
    def _on_vehicle(self, event):
        # what belonged to the previous vehicle goes: its paper note, its error messages
        self.note.visible = False
        self.alert.clear()
        self.open_loop.vehicle = event.new
        self.pid.set_vehicle(event.new)
        self.apply_default_scenario()
        self.prepare_plots()

    @locked
    def _on_controller(self, event=None):
        if self.mode.value == CLOSED_LOOP and self.plots.figures:
            self.prepare_plots()

    @locked
    def _on_preset(self, event=None):
        self.apply_paper_preset()

    @locked
    def _on_mode(self, event=None):
        self._sync_mode()

    def internal_error(self, exc):
        """A callback failed unexpectedly: say so (reference id, traceback in the log); the page stays usable."""
        self._fail(describe("Simulate page", exc))

    @locked
    def _on_load(self):
        # start the workers' forkserver once the page is shown (no-op when running); it
        # preloads the core and the library's plants (rda_app.preload) while the user reads the page
        jobs.warm_up()
        self.apply_default_scenario()
        self.prepare_plots()

    def prepare_plots(self):
        """Draw the (empty) figures the current vehicle and mode will fill."""
        try:
            controller = self.pid.controller() if self.mode.value == CLOSED_LOOP else None
            plant = rda.build_plant(self.picker.vehicle, controller)
        except Exception:  # noqa: BLE001 - Run reports the problem with its field
            return
        self.plots.prepare(plot_groups(plant, plant_units(plant)), on_error=self.internal_error)

    def _set_running(self, running):
        with batched():
            self.running = running
            set_job_controls(running, self.run_button, self.cancel_button, self.progress)
            if running:
                self.status.object = '<span class="rda-status">Running...</span>'

    def _fail(self, message, alert_type="danger"):
        self.alert.show(message, alert_type)
        if self.result is not None:
            self.status.object = (f'<span class="rda-run-summary" data-runs="{self.runs}">'
                                  f'Showing run {self.runs}.</span>')
        elif self.running or "Running" in self.status.object:
            self.status.object = '<span class="rda-status">No run yet.</span>'

    def _sync_mode(self):
        pid = self.mode.value == CLOSED_LOOP
        show_only(self.inputs_box, self._input_cards, [not pid, pid])
        if self.plots.figures:
            self.prepare_plots()

    def _csv(self):
        if self.csv is None:
            return None
        return io.StringIO(self.csv)

    def __panel__(self):
        return pn.Row(
            pn.Column(
                panes.HTML('<h3 class="rda-section-title">Vehicle</h3>'), self.picker,
                panes.HTML('<h3 class="rda-section-title">Inputs</h3>'), self.mode,
                self.inputs_box,
                panes.HTML('<h3 class="rda-section-title">Solver</h3>'), self.solver,
                pn.Row(self.preset, self.run_button, self.cancel_button),
                self.progress, self.download,
                width=450),
            pn.Column(self.alert, self.note, self.status, self.plots, sizing_mode="stretch_width"),
            sizing_mode="stretch_width")

