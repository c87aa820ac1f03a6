"""Duration, solver and tolerance."""

import math

import panel as pn

import rda_core as rda
from rda_app.components.errors import InputError


class SolverSettings(pn.viewable.Viewer):
    """The integration settings passed to ``rda.simulate``."""

    def __init__(self, **params):
        super().__init__(**params)
        self.duration = pn.widgets.FloatInput(label="Duration [s]", value=60.0, start=0.0, width=100)
        self.method = pn.widgets.Select(label="Solver", options=list(rda.METHODS), value=rda.DEFAULT_METHOD,
                                        width=100)
        self.rtol = pn.widgets.FloatInput(label="rtol", value=1e-3, start=0.0, width=100)

    def kwargs(self):
        """``t_final``, ``method`` and ``rtol`` for ``rda.simulate`` (InputError names the field)."""
        out = {}
        for label, key, widget in (("Duration", "t_final", self.duration), ("rtol", "rtol", self.rtol)):
            v = widget.value
            if v is None or not math.isfinite(v) or v <= 0:
                raise InputError(f"{label}: must be a positive number, got {v}")
            out[key] = float(v)
        out["method"] = self.method.value
        return out

    def set(self, t_final, method, rtol):
        """Show these settings."""
        self.duration.value, self.method.value, self.rtol.value = float(t_final), method, float(rtol)

    def __panel__(self):
        return pn.Row(self.duration, self.method, self.rtol)
