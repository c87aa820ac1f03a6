"""The designer's tether section: inputs, offset sweep, force curve, polynomial fit, residuals.

The sweep runs in a worker process (:mod:`rda_app.jobs`) through
:func:`sweep_job`, which only calls ``rda_core.design``.
"""

import math

import numpy as np
import panel as pn
import param
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

from rda_app import jobs
from rda_app.components import panes
from rda_app.components.errors import InputError, describe
from rda_app.components.plots import anchor_ranges
from rda_app.components.text import Message, esc
from rda_app.document import locked, run_locked, with_document_lock
from rda_core.design import Tether, fit_polynomial, tether_sweep


def sweep_job(tether, offsets, depth, current, degree, report, cancel):
    """Worker: sweep the offsets, fit both force components; yields one dict."""
    sweep = tether_sweep(tether, offsets, depth, current=current, progress=report, cancel=cancel)
    fits = {}
    for key in ("horizontal", "vertical"):
        try:
            fits[key] = fit_polynomial(sweep.offsets, getattr(sweep, key), degree)
        except ValueError as exc:
            fits[key] = str(exc)
    yield {"sweep": sweep, "fits": fits}


def _number(label, value, step, start=None, css=None):
    return pn.widgets.FloatInput(label=label, value=value, step=step, start=start, width=130,
                                 css_classes=[css] if css else [])


class TetherSection(pn.viewable.Viewer):
    """Tether inputs and results.

    Attributes
    ----------
    output : dict or None
        The last sweep (``sweep``: TetherSweep, ``fits``: PolynomialFit or message per component).
    """

    output = param.Parameter(default=None)
    running = param.Boolean(default=False)

    def __init__(self, rho=1025.0, **params):
        super().__init__(**params)
        self.rho = rho
        self.length = _number("length L [m]", 300.0, 1.0, 0.1)
        self.diameter = _number("diameter D [m]", 0.014, 0.001, 1e-4)
        self.E = _number("Young's modulus E [GPa]", 200.0, 1.0, 1e-3)
        self.weight = _number("wet weight w [N/m]", 1.0, 0.1, 1e-6)
        self.Cn = _number("C_n", 1.2, 0.1, 0.0)
        self.Ct = _number("C_t", 0.01, 0.01, 0.0)
        self.depth = _number("vehicle depth [m]", 299.0, 1.0, 0.0)
        self.offset_min = _number("offset from [m]", 2.0, 1.0, 0.0)
        self.offset_max = _number("offset to [m]", 22.0, 1.0, 0.0)
        self.count = pn.widgets.IntInput(label="offsets", value=21, start=2, end=200, width=130)
        self.current_speed = _number("current [m/s]", 0.0, 0.1, 0.0)
        self.current_dir = _number("current direction [deg]", 90.0, 15.0)
        self.degree = pn.widgets.IntInput(label="fit degree", value=3, start=0, end=9, width=130,
                                          css_classes=["rda-tether-degree"])
        self.run_button = pn.widgets.Button(label="Run tether sweep", color="primary", css_classes=["rda-tether-run"])
        self.alert = Message(kind="danger", css_classes=["rda-tether-error"])
        self.summary = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-tether-summary"])
        self.equations = panes.LaTeX("", sizing_mode="stretch_width", renderer="katex",
                                       css_classes=["rda-tether-equation"])
        self.points = ColumnDataSource({"x": [], "h": [], "v": []}, name="rda-tether-points")
        self.curve = ColumnDataSource({"x": [], "h": [], "v": []}, name="rda-tether-fit")
        self.resid = ColumnDataSource({"x": [], "h": [], "v": []}, name="rda-tether-residuals")
        self.force_fig, self.resid_fig = self._figures()
        self.run_button.on_click(self.run)
        self.degree.param.watch(self._on_degree, "value")

    def _figures(self):
        f = figure(title="Tether force on the vehicle vs horizontal offset", height=280, sizing_mode="stretch_width",
                   x_axis_label="offset [m]", y_axis_label="force [N] (NED)", tools="pan,wheel_zoom,reset,save")
        f.scatter("x", "h", source=self.points, size=7, color="#1b7fa6", legend_label="horizontal (BVP)")
        f.scatter("x", "v", source=self.points, size=7, color="#c0392b", marker="triangle",
                  legend_label="vertical (BVP)")
        f.line("x", "h", source=self.curve, color="#1b7fa6", legend_label="horizontal fit")
        f.line("x", "v", source=self.curve, color="#c0392b", line_dash="dashed", legend_label="vertical fit")
        f.legend.location = "bottom_left"
        anchor_ranges(f)
        r = figure(title="Fit residuals", height=200, sizing_mode="stretch_width", x_axis_label="offset [m]",
                   y_axis_label="residual [N]", tools="pan,wheel_zoom,reset,save")
        r.scatter("x", "h", source=self.resid, size=6, color="#1b7fa6", legend_label="horizontal")
        r.scatter("x", "v", source=self.resid, size=6, color="#c0392b", marker="triangle", legend_label="vertical")
        anchor_ranges(r)
        return f, r

    # ------------------------------------------------------------------ inputs
    def tether(self):
        """The :class:`Tether` described by the inputs (raises naming the field)."""
        return Tether.from_material(self.length.value, self.diameter.value, self.E.value * 1e9, self.weight.value,
                                    Cn=self.Cn.value, Ct=self.Ct.value, rho=self.rho)

    def offsets(self):
        """The swept offsets [m]."""
        lo, hi = self.offset_min.value, self.offset_max.value
        if not hi > lo:
            raise InputError(f"offset to ({hi}) must be greater than offset from ({lo})")
        return np.linspace(lo, hi, self.count.value)

    def current(self):
        """(speed [m/s], direction [rad])."""
        return (self.current_speed.value, math.radians(self.current_dir.value))

    # ------------------------------------------------------------------ running
    async def run(self, event=None):
        """Sweep the offsets in a worker process and show the result."""
        if self.running:
            return
        try:
            args = await run_locked(lambda: (self.tether(), self.offsets(), self.depth.value, self.current(),
                                             self.degree.value))
        except Exception as exc:  # noqa: BLE001
            await run_locked(self._fail, describe("Tether", exc))
            return
        await run_locked(self._set_running, True)
        try:
            parts = await jobs.Job("tether").run(sweep_job, args)
        except Exception as exc:  # noqa: BLE001
            await run_locked(self._fail, describe("Tether sweep", exc))
            return
        finally:
            await run_locked(self._set_running, False)
        self.output = parts[0]
        with_document_lock(self.show, on_error=self.internal_error)

    def _set_running(self, running):
        self.running = running
        self.run_button.disabled = running

    @locked
    def _on_degree(self, event=None):
        self.refit()

    def internal_error(self, exc):
        """A callback failed unexpectedly: say so (reference id); the page stays usable."""
        self._fail(describe("Tether", exc))

    def refit(self):
        """Refit the last sweep with the current degree (fast, in this process)."""
        if self.output is None:
            return
        fits = {}
        for key in ("horizontal", "vertical"):
            try:
                fits[key] = fit_polynomial(self.output["sweep"].offsets, getattr(self.output["sweep"], key),
                                           self.degree.value)
            except ValueError as exc:
                fits[key] = str(exc)
        self.output = {"sweep": self.output["sweep"], "fits": fits}
        self.show()

    def show(self):
        """Draw the last sweep and fits."""
        sweep, fits = self.output["sweep"], self.output["fits"]
        ok = sweep.ok
        self.points.data = {"x": sweep.offsets[ok], "h": sweep.horizontal[ok], "v": sweep.vertical[ok]}
        good = {k: f for k, f in fits.items() if not isinstance(f, str)}
        xs = np.linspace(sweep.offsets[ok].min(), sweep.offsets[ok].max(), 200) if ok.any() else np.zeros(0)
        self.curve.data = {"x": xs, **{k[0]: (good[k](xs) if k in good else np.full(xs.size, np.nan))
                                        for k in ("horizontal", "vertical")}}
        nres = int(ok.sum())
        self.resid.data = {"x": sweep.offsets[ok], **{k[0]: (good[k].residuals if k in good else np.full(nres, np.nan))
                                                       for k in ("horizontal", "vertical")}}
        eqs = [good[k].equation(y=f"F_{{{k[0]}}}", x="d", latex=True) for k in ("horizontal", "vertical") if k in good]
        # one display block with gathered rows (a bare \\ does nothing in display mode: KaTeX warns)
        self.equations.object = (r"$$\begin{gathered}" + r" \\ ".join(eqs) + r"\end{gathered}$$") if eqs else ""
        slack = sweep.status.count("slack")
        failed = sweep.status.count("failed")
        r2 = ", ".join(f"R² ({k}) = {good[k].r2:.6f}" for k in good)
        msgs = esc("; ".join(f for f in fits.values() if isinstance(f, str)))
        self.summary.object = (f'<span class="rda-tether-result" data-solved="{nres}">{nres} of {sweep.offsets.size} '
                               f'offsets solved, {slack} slack (not solved: the tether carries no tension there), '
                               f'{failed} failed. {r2}. {msgs}</span>')
        self.alert.clear()

    def _fail(self, message):
        self.alert.show(message)

    def __panel__(self):
        inputs = pn.GridBox(self.length, self.diameter, self.E, self.weight, self.Cn, self.Ct, self.depth,
                            self.offset_min, self.offset_max, self.count, self.current_speed, self.current_dir,
                            self.degree, ncols=4)
        return pn.Column(inputs, self.run_button, self.alert, self.summary, self.equations,
                         pn.pane.Bokeh(self.force_fig, sizing_mode="stretch_width"),
                         pn.pane.Bokeh(self.resid_fig, sizing_mode="stretch_width"), sizing_mode="stretch_width")
