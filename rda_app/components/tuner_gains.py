"""Gain sliders with numeric entry (``pn.widgets.EditableFloatSlider``) for any controller.

The sliders are built from a start controller (``default_for(vehicle)`` or
the paper's PID): one per gain the class declares (``GAINS``: name, unit
per DOF, bounds) and DOF.  :meth:`GainEditor.controller` builds a controller
with ``with_gains`` from the sliders; a value outside the gain's bounds (a
negative gain typed in the entry) is an InputError naming the field.
"""

import math

import panel as pn
import param
from panel.links import Callback

from rda_app.components import panes
from rda_app.components.controllers import build, field_label, gain_dofs, gains_of, shown_gains
from rda_app.components.errors import InputError
from rda_app.components.text import esc

#: the slider's number box with a visible border (Panel draws it borderless, as plain text)
ENTRY_CSS = (":host(.slider-edit) .bk-input-group .bk-input { border: 1px solid #8c99a3; border-radius: 4px; "
             "padding: 1px 24px 1px 6px; min-height: 26px; font-weight: 600; background: #fff; }")


def _bordered(slider):
    """Give an EditableFloatSlider's number box a border (its input widget is Panel's ``_value_edit``),
    and let a typed value through at once: Panel holds every browser change of a widget for its
    ``_debounce`` (50 ms) to merge it with the next ones, a sixth of the tuner's 300 ms budget for a
    gain change; a typed value comes alone (the slider's drag keeps its debounce)."""
    entry = getattr(slider, "_value_edit", None)
    if entry is not None:
        entry.stylesheets = [*entry.stylesheets, ENTRY_CSS]
        entry._debounce = 0
    return slider


def _release(slider):
    """Let a discarded slider be freed (it and, through its watchers, the whole page).

    Panel 1.9's EditableFloatSlider puts a JS callback on its number box into the class-level
    ``panel.links.Callback.registry``, weakly keyed by the box; the callback's ``args`` hold the
    slider, which holds the box, so the entry keeps its own key alive and is never dropped.
    """
    entry = getattr(slider, "_value_edit", None)
    if entry is not None and entry in Callback.registry:
        del Callback.registry[entry]


def _range(value, gain=None):
    """Slider range for a start value, within the gain's bounds (the entry accepts values beyond it)."""
    lower = max(gain.lower, 0.0) if gain is not None else 0.0
    end = max(1.0, 3.0 * abs(value))
    if gain is not None and math.isfinite(gain.upper):
        end = min(end, gain.upper)
    end = max(end, lower + 1e-3)
    return lower, end, (end - lower) / 300.0


class GainEditor(pn.viewable.Viewer):
    """Sliders for the gains of one controller.

    Attributes
    ----------
    base : controller
        The start controller (class and non-slider options).
    sliders : dict
        ``{attr: [EditableFloatSlider per DOF]}``.
    changed : int
        Incremented by every slider change (``value``) the user makes.
    """

    changed = param.Integer(default=0)

    def __init__(self, **params):
        super().__init__(**params)
        self.base = None
        self.sliders = {}
        self._gains = {}
        self.layout = pn.Column(sizing_mode="stretch_width", css_classes=["rda-tuner-gains"])
        self._quiet = False
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            pn.state.on_session_destroyed(self._session_destroyed)

    def _session_destroyed(self, session_context):
        self._release_sliders()

    def _release_sliders(self):
        """Drop the sliders' Panel registry entries (on replacing them and when the session closes)."""
        for row in self.sliders.values():
            for w in row:
                _release(w)

    def set_controller(self, controller):
        """New sliders for ``controller``'s class and gains."""
        self.base = controller
        self._release_sliders()
        self.sliders = {}
        items = []
        self._gains = {g.name: g for g in shown_gains(controller)}
        values = gains_of(controller)
        for attr, gain in self._gains.items():
            row = []
            for dof, v in zip(gain_dofs(controller, attr), values[attr]):
                start, end, step = _range(v, gain)
                w = _bordered(pn.widgets.EditableFloatSlider(
                    label=field_label(gain, dof), value=v, start=min(start, v), end=max(end, v), step=step,
                    format="0[.]000", width=350, css_classes=["rda-gain", f"rda-gain-{attr}-{dof}"]))
                w.param.watch(self._on_value, "value")
                row.append(w)
            self.sliders[attr] = row
            note = "" if gain.tunable else " (a design limit, not auto-tuned)"
            items.append(panes.HTML(f"<b>{esc(attr)}</b> <small>{esc(gain.description + note)}</small>",
                                      margin=(6, 5, 0, 5)))
            items.extend(row)
        if not items:
            items = [panes.HTML(f"<small>{type(controller).__name__} has no slider gains: it is designed from "
                                  "the linearised model (rda.control.LQR.default_for).</small>")]
        self.layout.objects = items

    def clear(self):
        self.base = None
        self._release_sliders()
        self.sliders = {}
        self._gains = {}
        self.layout.objects = []

    def gains(self):
        """``{attr: [values]}`` from the sliders (a missing entry raises, naming the gain)."""
        out = {}
        for attr, ws in self.sliders.items():
            vals = []
            for w in ws:
                v = w.value
                if v is None or not math.isfinite(v):
                    raise InputError(f"{w.label}: a finite number is required, got {v}")
                vals.append(float(v))
            out[attr] = vals
        return out

    def set_gains(self, gains, notify=True):
        """Load gains into the sliders (one change notification at the end, if ``notify``)."""
        self._quiet = True
        try:
            for attr, values in gains.items():
                for w, v in zip(self.sliders.get(attr, ()), values):
                    start, end, step = _range(v, self._gains.get(attr))
                    w.param.update(start=min(start, w.start, v), end=max(end, w.end), step=step)
                    w.value = float(v)
        finally:
            self._quiet = False
        if notify:
            self.changed += 1

    def controller(self):
        """A controller of the start controller's class with the sliders' gains."""
        if self.base is None:
            raise InputError("Controller: none chosen for this vehicle")
        return build(self.base, self.gains())

    def slider(self, attr, dof):
        """The slider of one gain (``slider("Kp", "z")``)."""
        dofs = gain_dofs(self.base, attr)
        return self.sliders[attr][dofs.index(dof)]

    def _on_value(self, event):
        if not self._quiet:
            self.changed += 1

    def __panel__(self):
        return self.layout
