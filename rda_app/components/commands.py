"""Open-loop commands: constant, step or sine per plant input.

Angles are entered in degrees (fin angles of the NPS AUV and the DSRV) and
converted to radians for the core (``math.radians``; a value loaded from
the core, e.g. a default scenario, goes back unchanged).

The rows follow the plant's own inputs (``rda.build_plant(vehicle).input_names``,
``input_units``, ``input_limits``), so the editor adapts to any vehicle:
thruster commands, fin angles, propeller speed, ...
"""

import math

import panel as pn
import param

import rda_core as rda
from rda_app.components import panes
from rda_app.components.errors import InputError, describe
from rda_app.components.text import Message, esc
from rda_app.signals import KINDS, CommandSpec

#: core units entered in another unit on the page: core unit -> (shown unit, core -> shown, shown -> core)
ENTRY_UNITS = {"rad": ("deg", math.degrees, math.radians), "rad/s": ("deg/s", math.degrees, math.radians)}


def _bound(x):
    return float(x) if x is not None and math.isfinite(x) else None


class CommandRow(pn.viewable.Viewer):
    """Widgets for one input."""

    def __init__(self, name, unit, limits, **params):
        super().__init__(**params)
        self.input_name, self.core_unit = name, unit
        unit, self._to_shown, self._to_core = ENTRY_UNITS.get(unit, (unit, None, None))
        self.unit = unit
        lo, hi = (self._shown(_bound(v)) for v in limits)
        span = f" ({lo:g} to {hi:g})" if None not in (lo, hi) else ""
        # input names come from the vehicle file (thruster names): text, never markup
        self.label = panes.HTML(f'<b>{esc(name)}</b> [{esc(unit)}]{esc(span)}', width=210, margin=(12, 5, 0, 5),
                                  css_classes=["rda-command-label"])
        self.kind = pn.widgets.Select(label="Signal", options=list(KINDS), value="constant", width=95)
        self.value = pn.widgets.FloatInput(label=f"Value [{unit}]", value=0.0, start=lo, end=hi, width=95)
        self.time = pn.widgets.FloatInput(label="Step at [s]", value=1.0, start=0.0, width=90, visible=False)
        self.frequency = pn.widgets.FloatInput(label="Frequency [Hz]", value=0.1, start=0.0, width=90,
                                               visible=False)
        self.kind.param.watch(self._toggle, "value")
        self._exact = None  # (shown value, core value) last set from the core: kept exactly

    def _shown(self, v):
        return v if v is None or self._to_shown is None else self._to_shown(v)

    def _core(self, v):
        """A shown value in the core's unit (degrees to radians); a value set from the core comes back exactly."""
        if self._to_core is None:
            return v
        if self._exact is not None and v == self._exact[0]:
            return self._exact[1]
        return self._to_core(v)

    def _toggle(self, event):
        self.time.visible = event.new == "step"
        self.frequency.visible = event.new == "sine"

    def spec(self):
        """The row as a :class:`CommandSpec`; :class:`InputError` names the field."""
        values = {}
        for field in ("value", "time", "frequency"):
            v = getattr(self, field).value
            if v is None or not math.isfinite(v):
                raise InputError(f"{self.input_name} {field}: a finite number is required, got {v}")
            values[field] = float(v)
        values["value"] = self._core(values["value"])
        return CommandSpec(self.kind.value, **values)

    def set(self, spec):
        """Show a :class:`CommandSpec`."""
        self.kind.value = spec.kind
        shown = self._shown(float(spec.value))
        self._exact = (shown, float(spec.value)) if self._to_core is not None else None
        self.value.value, self.time.value, self.frequency.value = shown, spec.time, spec.frequency

    def __panel__(self):
        return pn.Column(self.label, pn.Row(self.kind, self.value, self.time, self.frequency),
                         margin=(0, 0, 4, 0))


class OpenLoopEditor(pn.viewable.Viewer):
    """One :class:`CommandRow` per plant input of the current vehicle."""

    vehicle = param.Parameter(doc="The vehicle whose plant inputs are edited.")

    def __init__(self, **params):
        super().__init__(**params)
        self.rows = []
        self.layout = pn.Column(sizing_mode="stretch_width")
        self.message = Message(kind="warning")
        self._rebuild()

    @param.depends("vehicle", watch=True)
    def _rebuild(self):
        self.rows = []
        self.message.clear()
        if self.vehicle is not None:
            try:
                plant = rda.build_plant(self.vehicle)
            except Exception as exc:  # noqa: BLE001
                self.message.show(describe("Open-loop inputs", exc), "warning")
            else:
                self.rows = [CommandRow(n, u, lim) for n, u, lim in
                             zip(plant.input_names, plant.input_units, plant.input_limits)]
        self.layout.objects = list(self.rows)

    @property
    def input_names(self):
        return tuple(r.input_name for r in self.rows)

    def specs(self):
        """Every row's :class:`CommandSpec` (:class:`InputError` naming the field)."""
        return tuple(r.spec() for r in self.rows)

    def set_specs(self, specs):
        """Show ``specs`` (one per input)."""
        for row, spec in zip(self.rows, specs):
            row.set(spec)

    def __panel__(self):
        return pn.Column(self.message, self.layout, sizing_mode="stretch_width")
