"""A closed-loop controller for the chosen vehicle: its class, gains and set point.

Only the controllers of ``rda.control`` that apply to the vehicle
(``Cls.applies_to``) are offered; each starts from ``Cls.default_for(vehicle)``.
The gain fields are read from the class's ``GAINS`` (name, unit per DOF,
bounds), one number box per DOF; the set point has fields only on the DOFs
the controller tracks.  *Paper gains* (the PID only) loads
``rda.control.PID.paper()``.
"""

import math

import panel as pn
import param

import rda_core as rda
from rda_app.components import controllers, panes
from rda_app.components.errors import InputError
from rda_app.components.shown import show_only
from rda_app.components.text import esc

#: Set point fields: (DOF, name, unit shown); angles are entered in degrees.
SETPOINT_FIELDS = (("x", "x_d", "m"), ("y", "y_d", "m"), ("z", "z_d", "m"),
                   ("phi", "phi_d", "deg"), ("theta", "theta_d", "deg"), ("psi", "psi_d", "deg"))
DEFAULT_SETPOINT = (0.5, 0.0, 1.0, 0.0, 0.0, 0.0)


def _number(widget, field):
    v = widget.value
    if v is None or not math.isfinite(v):
        raise InputError(f"{field}: a finite number is required, got {v}")
    return float(v)


class ControllerEditor(pn.viewable.Viewer):
    """Controller class, gains per DOF and the set point eta_d for one vehicle.

    Attributes
    ----------
    kind : pn.widgets.Select
        The controllers that apply to the vehicle.
    base : Controller or None
        The start controller (class, DOFs and options); the fields hold its gains.
    gains : dict
        ``{gain: [FloatInput per DOF]}``.
    setpoint_widgets : list of FloatInput
        x, y, z [m], phi, theta, psi [deg]; hidden on DOFs the controller does not track.
    changed : int
        Incremented whenever the controller (class or DOFs) is replaced.
    """

    changed = param.Integer(default=0)

    def __init__(self, vehicle=None, **params):
        super().__init__(**params)
        self.vehicle = None
        self.base = None
        self.gains = {}
        self._gains = {}
        self.reasons = {}
        self.kind = pn.widgets.Select(label="Controller", options=[], sizing_mode="stretch_width",
                                      css_classes=["rda-controller-kind"])
        self.paper_button = pn.widgets.Button(label="Paper gains", color="light", width=110,
                                              css_classes=["rda-paper-gains"])
        self.default_button = pn.widgets.Button(label="Default gains", color="light", width=120,
                                                css_classes=["rda-default-gains"])
        self.setpoint_widgets = [pn.widgets.FloatInput(label=f"{n} [{u}]", value=v, width=90,
                                                       css_classes=["rda-setpoint", f"rda-setpoint-{d}"])
                                 for (d, n, u), v in zip(SETPOINT_FIELDS, DEFAULT_SETPOINT)]
        self.info = panes.HTML("", sizing_mode="stretch_width", css_classes=["rda-controller-info"])
        self.gain_box = pn.Column(sizing_mode="stretch_width", css_classes=["rda-controller-gains"])
        self.gains_label = panes.HTML("<b>Gains</b>", width=60)
        self._gain_row = (self.gains_label, self.paper_button, self.default_button)
        self.gain_buttons = pn.Row(*self._gain_row)
        self.setpoint_box = pn.FlexBox(*self.setpoint_widgets, sizing_mode="stretch_width")
        self.paper_button.on_click(lambda _: self.set_paper_gains())
        self.default_button.on_click(lambda _: self.set_kind(self.kind.value))
        self._switching = False
        self.kind.param.watch(self._on_kind, "value")
        if vehicle is not None:
            self.set_vehicle(vehicle)

    # ------------------------------------------------------------------ choices
    def set_vehicle(self, vehicle):
        """Offer the controllers that apply to ``vehicle``; keep the class if it still applies."""
        self.vehicle = vehicle
        offered, self.reasons = controllers.offered(vehicle)
        names = list(offered)
        previous = self.kind.value
        name = previous if previous in names else ("PID" if "PID" in names else (names[0] if names else None))
        self._switching = True
        try:
            self.kind.param.update(options=names, value=name)
        finally:
            self._switching = False
        if name is None:
            self._set_base(None)
            vname = getattr(vehicle, "name", "this vehicle")
            self.info.object = (f"<small>No controller of rda.control applies to {esc(vname)}: "
                                f"{esc('; '.join(self.reasons.values()))}</small>")
            return
        self.set_kind(name)

    def set_kind(self, name):
        """``CONTROLLERS[name].default_for(vehicle)`` into the fields."""
        self._set_base(controllers.start(self.vehicle, name))

    def set_paper_gains(self):
        """The paper's PID, Kp = [11, 11, 9, 1], Ki = [2, 4, 1, 2], Kd = [1, 1, 2, 1] on x, y, z, psi."""
        if "PID" not in self.kind.options:
            raise InputError(f"Paper gains: the PID does not apply to "
                             f"{getattr(self.vehicle, 'name', 'this vehicle')} ({self.reasons.get('PID', '')})")
        self._switching = True
        try:
            self.kind.value = "PID"
        finally:
            self._switching = False
        self._set_base(rda.control.PID.paper())

    def set_setpoint(self, values):
        """Show a set point ``[x, y, z] m, [phi, theta, psi] deg`` (fields of untracked DOFs stay 0)."""
        for w, v in zip(self.setpoint_widgets, values):
            w.value = float(v) if w.visible else 0.0

    def _on_kind(self, event):
        if not self._switching and event.new is not None:
            self.set_kind(event.new)

    def _set_base(self, controller):
        self.base = controller
        self.gains = {}
        self._gains = {}
        rows = []
        if controller is not None:
            values = controllers.gains_of(controller)
            for gain in controllers.shown_gains(controller):
                self._gains[gain.name] = gain
                dofs = controllers.gain_dofs(controller, gain.name)
                ws = [pn.widgets.FloatInput(label=f"{gain.name} {d}", value=v, width=82,
                                            css_classes=["rda-gain-box", f"rda-gain-{gain.name}-{d}"])
                      for d, v in zip(dofs, values[gain.name])]
                self.gains[gain.name] = ws
                units = sorted({gain.unit_for(d) for d in dofs}, key=list(gain.unit).index)
                rows.append(pn.Column(
                    panes.HTML(f"<b>{esc(gain.name)}</b> <small>[{esc(', '.join(units))}] "
                                 f"{esc(gain.description)}</small>", margin=(4, 5, 0, 5)),
                    pn.FlexBox(*ws, sizing_mode="stretch_width"), sizing_mode="stretch_width"))
            name = type(controller).__name__
            dofs = ", ".join(controllers.setpoint_dofs(controller))
            if not rows:
                rows = [panes.HTML(f"<small>{esc(name)} has no gain fields: it is designed from the "
                                     "linearised model (rda.control.LQR.default_for).</small>")]
            self.info.object = f"<small>{esc(name)} on {esc(dofs)}, gains from <code>default_for</code>.</small>"
        tracked = controllers.setpoint_dofs(controller) if controller is not None else ()
        for w, (d, _, _), v in zip(self.setpoint_widgets, SETPOINT_FIELDS, DEFAULT_SETPOINT):
            if d not in tracked:
                w.value = 0.0
            elif not w.visible:
                w.value = v
        show_only(self.setpoint_box, self.setpoint_widgets, [d in tracked for d, _, _ in SETPOINT_FIELDS])
        pid = controller is not None and type(controller).__name__ == "PID"
        show_only(self.gain_buttons, self._gain_row, [True, pid, True])
        self.gain_box.objects = rows
        self.changed += 1

    # ------------------------------------------------------------------ values
    def controller(self):
        """The controller the fields describe (``base.with_gains``; errors name the field)."""
        if self.base is None:
            raise InputError(f"Controller: none applies to {getattr(self.vehicle, 'name', 'this vehicle')}")
        gains = {g: [_number(w, f"{g} {controllers.gain_dofs(self.base, g)[i]}") for i, w in enumerate(ws)]
                 for g, ws in self.gains.items()}
        return controllers.build(self.base, gains)

    def setpoint(self):
        """eta_d ``[x, y, z, phi, theta, psi]`` in m and rad (0 on DOFs the controller does not track)."""
        vals = [_number(w, f"set point {n}") if w.visible else 0.0
                for w, (_, n, _) in zip(self.setpoint_widgets, SETPOINT_FIELDS)]
        return vals[:3] + [math.radians(v) for v in vals[3:]]

    def __panel__(self):
        return pn.Column(
            self.kind, self.info,
            self.gain_buttons,
            self.gain_box,
            panes.HTML("<b>Set point</b> &eta;<sub>d</sub> <small>(on the controlled DOFs)</small>"),
            self.setpoint_box,
            sizing_mode="stretch_width")
