"""The Identification page's damping fit: linear + quadratic damping of one DOF from logged runs.

The source is either runs the page makes (:func:`rda_core.identification.damping_runs`:
constant-force steps from rest and a free decay of the chosen vehicle and DOF) or a
CSV file the user uploads (the columns of :mod:`rda_core.identification.damping`:
``t [s]``, the DOF's velocity such as ``u [m/s]``, the force such as ``X [N]``, an
optional ``run``).  The upload is refused in the browser above
:data:`~rda_app.components.upload.MAX_UPLOAD_BYTES` or when it is not UTF-8; its text is
parsed and fitted in a worker process (job kind ``"damping_fit"``), never on the
event loop.  Every number shown is the core's :class:`~rda_core.identification.DampingFit`;
column and file names are shown as text (escaped).

Browser hooks: the residuals' ColumnDataSource is named ``rda-ident-residuals``
(``t``, ``residual``, ``run``); the table has the class ``rda-ident-damping-table``;
the summary ``rda-ident-damping-summary`` with ``data-fits``.
"""

import io
from typing import NamedTuple

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource, HoverTool
from bokeh.plotting import figure

import rda_core as rda
from rda_app.components import panes
from rda_app.components.errors import InputError, describe
from rda_app.components.job_panel import JobPanel
from rda_app.components.text import Message, esc
from rda_app.components.upload import MAX_UPLOAD_BYTES, TextFileInput, human_size
from rda_app.document import locked, run_locked, with_document_lock

DOFS = ("u", "v", "w", "p", "q", "r")
SOURCES = {"Simulated runs of the vehicle": "simulation", "Uploaded CSV log": "upload"}
MASS_MODES = {"Fitted with the damping": "fit", "The vehicle's M_ii": "vehicle", "This value:": "value"}
RESIDUALS = "rda-ident-residuals"
COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


class DampingSpec(NamedTuple):
    """Picklable arguments of one damping fit."""

    vehicle: object          # rda_app.runner.VehicleSource
    dof: str
    source: str              # "simulation" or "upload"
    forces: tuple = None     # None: the core's default steps
    decay: float = None
    duration: float = 5.0
    dt: float = 0.01
    noise: float = 0.0
    seed: int = 0
    text: str = ""
    filename: str = ""
    mass_mode: str = "fit"
    mass: float = None
    window: int = 10


def run_damping_fit(spec, report=None, cancel=None):
    """Worker: make or read the runs, fit them; yields plain data for the panel."""
    ident = rda.identification
    vehicle = spec.vehicle.load()
    try:
        true = ident.vehicle_damping(vehicle, spec.dof)
    except rda.RDAError:
        true = None
    if spec.source == "simulation":
        log = ident.damping_runs(vehicle, spec.dof, forces=spec.forces, decay=spec.decay, duration=spec.duration,
                                 dt=spec.dt, noise=spec.noise, seed=spec.seed, progress=report, cancel=cancel)
    else:
        log = ident.read_log(io.StringIO(spec.text))
    if spec.mass_mode == "vehicle":
        if true is None:
            raise InputError("Mass: this vehicle has no M_ii (choose 'Fitted' or give a value)")
        mass = true["mass"]
    else:
        mass = spec.mass if spec.mass_mode == "value" else None
    fit = ident.fit_damping(log, dof=spec.dof, mass=mass, window=spec.window)
    reference = None if true is None else {k: v for k, v in true.items() if k in fit.names}
    table = fit.to_dataframe(reference)
    yield {"rows": table.to_dict("records"), "columns": list(table.columns), "names": fit.names,
           "residuals": fit.residuals, "t": fit.window_time, "run": fit.window_run, "runs": fit.runs,
           "rms": fit.rms, "windows": fit.n_windows, "dof": spec.dof, "source": spec.source,
           "filename": spec.filename, "fit_csv": table.to_csv(index=False),
           "log_csv": log.to_csv(index=False) if spec.source == "simulation" else "",
           "mass_mode": spec.mass_mode}


def residual_figure(src):
    """Residual of each integration window [N s or N m s] against its mid-time, coloured by run."""
    fig = figure(height=240, sizing_mode="stretch_width", title="Residuals of the fit (per window)",
                 x_axis_label="time in the run [s]", y_axis_label="residual [N s or N m s]")
    fig.scatter("t", "residual", source=src, color="color", size=5, legend_field="label")
    fig.add_tools(HoverTool(tooltips=[("run", "@label"), ("t", "@t{0.00} s"), ("residual", "@residual{0.000e}")]))
    fig.legend.location = "top_right"
    return fig


class DampingPanel(pn.viewable.Viewer):
    """The damping-fit panel of one session's Identification page.

    Parameters
    ----------
    picker : rda_app.components.vehicle_picker.VehiclePicker
        The page's vehicle choice (the vehicle simulated, and whose values are shown beside the fit).
    """

    fits = param.Integer(default=0)

    def __init__(self, picker, **params):
        super().__init__(**params)
        self.picker = picker
        self.source_select = pn.widgets.Select(label="Runs", options=SOURCES, value="simulation",
                                               css_classes=["rda-ident-dsource"])
        self.dof = pn.widgets.Select(label="DOF", options=list(DOFS), value="u", css_classes=["rda-ident-ddof"])
        self.forces = pn.widgets.TextInput(label="Step forces [N or N m] (blank: 3 defaults)",
                                           value="", placeholder="e.g. 20, 60, -40",
                                           css_classes=["rda-ident-forces"])
        self.decay = pn.widgets.FloatInput(label="Free-decay start speed [m/s or rad/s] (0: none)", value=0.5,
                                           css_classes=["rda-ident-decay"])
        self.duration = pn.widgets.FloatInput(label="Run length [s]", value=5.0, start=0.1, end=600.0,
                                              css_classes=["rda-ident-duration"])
        self.dt = pn.widgets.FloatInput(label="Sampling interval [s]", value=0.01, start=0.005, end=1.0,
                                        step=0.005, css_classes=["rda-ident-dt"])
        self.noise = pn.widgets.FloatInput(label="Velocity noise (std) [m/s or rad/s]", value=0.0, start=0.0,
                                           step=1e-3, css_classes=["rda-ident-dnoise"])
        self.seed = pn.widgets.IntInput(label="Seed", value=0, start=0, css_classes=["rda-ident-dseed"])
        self.upload = TextFileInput(label=f"Upload a logged run (CSV, at most {human_size(MAX_UPLOAD_BYTES)})",
                                    accept=".csv,.txt", max_bytes=MAX_UPLOAD_BYTES, what="logged runs",
                                    sizing_mode="stretch_width", css_classes=["rda-ident-upload"])
        self.upload_status = Message(kind="info", css_classes=["rda-ident-upload-status"])
        self.columns_help = panes.Markdown(
            "Columns: `t [s]` (or `time`), the DOF's velocity (`u [m/s]` ... `r [rad/s]`), the force on it "
            "(`X [N]` ... `N [N m]`), optional `run` (several runs in one file). Units in `[...]` are checked.",
            sizing_mode="stretch_width", css_classes=["rda-ident-columns"])
        self.mass_mode = pn.widgets.Select(label="Mass M_ii", options=MASS_MODES, value="fit",
                                           css_classes=["rda-ident-massmode"])
        self.mass = pn.widgets.FloatInput(label="M_ii [kg or kg m^2]", value=None, start=0.0,
                                          css_classes=["rda-ident-mass"])
        self.window = pn.widgets.IntInput(label="Samples per window", value=10, start=1, end=100_000,
                                          css_classes=["rda-ident-window"])
        self.job = JobPanel("Fit damping", "damping_fit", prefix="rda-ident-damping", what="Damping fit",
                            idle="Choose the runs and press Fit damping.")
        self.job.button.on_click(self.fit)
        self.summary = panes.HTML("", sizing_mode="stretch_width")
        self.residual_source = ColumnDataSource({"t": [], "residual": [], "run": [], "color": [], "label": []},
                                                name=RESIDUALS)
        self.results = pn.Column(sizing_mode="stretch_width")
        self.download_fit = pn.widgets.FileDownload(callback=self._fit_csv, filename="rda_damping_fit.csv",
                                                    label="Download the fit (CSV)", disabled=True,
                                                    css_classes=["rda-ident-dl-fit"])
        self.download_log = pn.widgets.FileDownload(callback=self._log_csv, filename="rda_damping_runs.csv",
                                                    label="Download the runs (CSV)", disabled=True,
                                                    css_classes=["rda-ident-dl-log"])
        self._figure = None
        self._text = ""
        self._filename = ""
        self.part = None
        self.upload.param.watch(self._on_upload, "upload")
        self.upload.param.watch(self._on_refused, "refused")
        self.source_select.param.watch(self._show_source, "value")
        self.mass_mode.param.watch(self._show_source, "value")
        self._show_source()

    # ------------------------------------------------------------------ choices
    def _show_source(self, *events):
        sim = self.source_select.value == "simulation"
        for w in (self.forces, self.decay, self.duration, self.dt, self.noise, self.seed):
            w.visible = sim
        for w in (self.upload, self.columns_help):
            w.visible = not sim
        self.upload_status.visible = not sim and bool(self.upload_status.text)
        self.mass.visible = self.mass_mode.value == "value"

    def _forces(self):
        text = (self.forces.value or "").strip()
        if not text:
            return None
        out = []
        for k, item in enumerate(text.replace(";", ",").split(",")):
            item = item.strip()
            if not item:
                continue
            try:
                value = float(item)
            except ValueError:
                raise InputError(f"{self.forces.label}: item {k + 1} ({item[:30]!r}) is not a number") from None
            if not np.isfinite(value) or abs(value) > 1e7:
                raise InputError(f"{self.forces.label}: item {k + 1} must be a finite force within +-1e7, "
                                 f"got {item[:30]!r}")
            out.append(value)
        if len(out) > 20:
            raise InputError(f"{self.forces.label}: at most 20 steps, got {len(out)}")
        return tuple(out)

    def spec(self):
        """The fit's settings; an ``InputError`` names a bad field and its limit."""
        def need(widget, lo, hi):
            v = widget.value
            if v is None or (isinstance(v, float) and not np.isfinite(v)):
                raise InputError(f"{widget.label}: give a value")
            if v < lo or v > hi:
                raise InputError(f"{widget.label}: must be between {lo:g} and {hi:g}, got {v:g}")
            return v
        source = self.source_select.value
        window = int(need(self.window, 1, 100_000))
        mass = None
        if self.mass_mode.value == "value":
            mass = float(need(self.mass, 0.0, 1e9))
            if not mass > 0:
                raise InputError(f"{self.mass.label}: must be > 0, got {mass:g}")
        if source == "upload":
            if not self._filename:
                raise InputError("Uploaded CSV log: upload a file first")
            return DampingSpec(self.picker.source, str(self.dof.value), "upload", text=self._text,
                               filename=self._filename, mass_mode=self.mass_mode.value, mass=mass, window=window)
        duration = float(need(self.duration, 0.1, 600.0))
        dt = float(need(self.dt, 0.005, 1.0))
        if dt > duration / 10:
            raise InputError(f"{self.dt.label}: must be at most a tenth of the run length ({duration / 10:g} s), "
                             f"got {dt:g}")
        return DampingSpec(self.picker.source, str(self.dof.value), "simulation", forces=self._forces(),
                           decay=float(need(self.decay, -100.0, 100.0)), duration=duration, dt=dt,
                           noise=float(need(self.noise, 0.0, 1e3)), seed=int(need(self.seed, 0, 2 ** 32 - 1)),
                           mass_mode=self.mass_mode.value, mass=mass, window=window)

    # ------------------------------------------------------------------ upload
    @locked
    def _on_upload(self, event):
        data = event.new
        if not data:
            return
        text = str(data.get("text", ""))
        filename = str(data.get("filename") or "upload.csv")
        size = len(text.encode("utf-8", "surrogatepass"))
        if size > MAX_UPLOAD_BYTES:   # the browser checks first; a forged message is refused here too
            self.upload_status.show(f"{filename}: too large ({human_size(size)}; logged runs are limited to "
                                    f"{human_size(MAX_UPLOAD_BYTES)}).", "danger")
            return
        self._text, self._filename = text, filename
        self.upload.note("")
        self.upload_status.show(f"{filename} ({human_size(size)}) is ready: press Fit damping (it is read "
                                "and checked then).", "info")
        self.upload_status.visible = True

    @locked
    def _on_refused(self, event):
        data = event.new
        if not data:
            return
        self.upload_status.show(f"{data.get('filename') or 'upload'}: {data.get('reason', 'refused')}. "
                                + ("The previous file is kept." if self._filename else ""), "danger")
        self.upload_status.visible = True

    def internal_error(self, exc):
        """A callback failed unexpectedly: say so, keep the panel usable."""
        self.job.fail(describe("Damping fit", exc))

    # ------------------------------------------------------------------ fit
    async def fit(self, event=None):
        """The fit in a worker process; a bad setting is named and nothing is started."""
        if self.job.running:
            return
        try:
            spec = await run_locked(self.spec)
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message
            await run_locked(self.job.fail, describe("Settings", exc))
            return
        await self.job.run(run_damping_fit, (spec,), on_part=lambda part: with_document_lock(self.show, part))

    def show(self, part):
        """The fitted values, the residuals plot and the exports of one fit."""
        import pandas as pd
        self.fits += 1
        self.part = part
        runs = np.asarray(part["run"], dtype=int)
        self.residual_source.data = {"t": np.asarray(part["t"], dtype=float),
                                     "residual": np.asarray(part["residuals"], dtype=float), "run": runs,
                                     "color": [COLORS[k % len(COLORS)] for k in runs],
                                     "label": [f"run {k + 1}" for k in runs]}
        if self._figure is None:
            self._figure = pn.pane.Bokeh(residual_figure(self.residual_source), sizing_mode="stretch_width")
        table = pd.DataFrame(part["rows"], columns=part["columns"])
        if "true" in table:
            table = table.rename(columns={"true": "vehicle value" if part["source"] == "upload" else "true value"})
        origin = (f"uploaded {esc(part['filename'])}" if part["source"] == "upload"
                  else "runs simulated on the vehicle")
        self.summary.object = (f'<span class="rda-ident-damping-summary" data-fits="{self.fits}">Fit {self.fits}: '
                               f'{esc(part["dof"])} from {origin}: {part["runs"]} runs, {part["windows"]} windows, '
                               f'residual RMS {part["rms"]:.3g}.</span>')
        self.download_fit.disabled = False
        self.download_log.disabled = not part["log_csv"]
        self.download_fit.filename = f"rda_damping_fit_{part['dof']}.csv"
        note = ("The vehicle value is the chosen vehicle file's (a reference, not the truth of an uploaded log)."
                if part["source"] == "upload" else "True values: the simulated vehicle's own coefficients.")
        self.results.objects = [
            panes.DataFrame(table, index=False, float_format="{:.6g}".format, sizing_mode="stretch_width",
                              css_classes=["rda-table", "rda-ident-damping-table"],
                              stylesheets=[":host { overflow-x: auto; max-width: 100%; }"]),
            panes.Markdown(f"95 % intervals from the least-squares covariance (t distribution). {note}",
                             sizing_mode="stretch_width"),
            self._figure]

    def _fit_csv(self):
        return io.StringIO(self.part["fit_csv"] if self.part else "")

    def _log_csv(self):
        return io.StringIO(self.part["log_csv"] if self.part else "")

    def __panel__(self):
        controls = pn.Column(self.source_select, self.dof, self.forces, self.decay, self.duration, self.dt,
                             self.noise, self.seed, self.upload, self.upload_status, self.columns_help,
                             self.mass_mode, self.mass, self.window, self.job, width=360)
        outputs = pn.Column(self.summary, self.results, pn.Row(self.download_fit, self.download_log),
                            sizing_mode="stretch_width")
        return pn.Row(controls, outputs, sizing_mode="stretch_width")
