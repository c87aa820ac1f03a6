"""The PID controller's gains and set point (the paper's gains as a preset)."""

import math

import panel as pn

import rda_core as rda
from rda_app.components.errors import InputError

DOFS = ("x", "y", "z", "psi")
PAPER_GAINS = {"Kp": (11.0, 11.0, 9.0, 1.0), "Ki": (2.0, 4.0, 1.0, 2.0), "Kd": (1.0, 1.0, 2.0, 1.0)}
GAIN_UNITS = {"Kp": "N/m, N m/rad", "Ki": "N/(m s), N m/(rad s)", "Kd": "N s/m, N m s/rad"}
#: Set point fields: (name, unit shown, default); angles are entered in degrees.
SETPOINT_FIELDS = (("x_d", "m", 0.5), ("y_d", "m", 0.0), ("z_d", "m", 1.0),
                   ("phi_d", "deg", 0.0), ("theta_d", "deg", 0.0), ("psi_d", "deg", 0.0))


def _number(widget, field):
    v = widget.value
    if v is None or not math.isfinite(v):
        raise InputError(f"{field}: a finite number is required, got {v}")
    return float(v)


class PIDEditor(pn.viewable.Viewer):
    """Gains per DOF (x, y, z, psi) and the set point eta_d."""

    def __init__(self, **params):
        super().__init__(**params)
        self.gains = {
            g: [pn.widgets.FloatInput(label=f"{g} {d}", value=PAPER_GAINS[g][i], width=64)
                for i, d in enumerate(DOFS)]
            for g in ("Kp", "Ki", "Kd")}
        self.setpoint_widgets = [pn.widgets.FloatInput(label=f"{n} [{u}]", value=v, width=70)
                                 for n, u, v in SETPOINT_FIELDS]
        self.paper_button = pn.widgets.Button(label="Paper gains", color="light", width=110)
        self.paper_button.on_click(lambda _: self.set_paper_gains())

    def set_paper_gains(self):
        """Kp = [11, 11, 9, 1], Ki = [2, 4, 1, 2], Kd = [1, 1, 2, 1]."""
        for g, widgets in self.gains.items():
            for w, v in zip(widgets, PAPER_GAINS[g]):
                w.value = v

    def set_setpoint(self, values):
        """Show a set point ``[x, y, z] m, [phi, theta, psi] deg``."""
        for w, v in zip(self.setpoint_widgets, values):
            w.value = float(v)

    def controller(self):
        """A new :class:`rda_core.control.PID` from the gains (errors name the gain)."""
        gains = {g: [_number(w, w.label) for w in ws] for g, ws in self.gains.items()}
        return rda.control.PID(dofs=DOFS, **gains)

    def setpoint(self):
        """eta_d ``[x, y, z, phi, theta, psi]`` in m and rad."""
        vals = [_number(w, f"set point {n}") for w, (n, _, _) in zip(self.setpoint_widgets, SETPOINT_FIELDS)]
        return vals[:3] + [math.radians(v) for v in vals[3:]]

    def __panel__(self):
        rows = [pn.Row(pn.pane.HTML(f"<b>{g}</b><br><small>{GAIN_UNITS[g]}</small>", width=78), *ws)
                for g, ws in self.gains.items()]
        return pn.Column(
            pn.Row(pn.pane.HTML("<b>Gains</b> on x, y, z, psi", width=200), self.paper_button),
            *rows,
            pn.pane.HTML("<b>Set point</b> &eta;<sub>d</sub>"),
            pn.Row(*self.setpoint_widgets[:3]), pn.Row(*self.setpoint_widgets[3:]),
            sizing_mode="stretch_width")
