"""The derivation of each quantity, rendered as LaTeX with this design's numbers.

The steps (formula, numbers, result, unit, note) come from
:func:`rda_core.design.report.derivation`; this module only lays them out.
"""

import panel as pn

from rda_app.components import panes
from rda_app.components.text import esc
from rda_core.design.report import derivation

_UNITS = {"kg m^2": r"\mathrm{kg\,m^2}", "m^3": r"\mathrm{m^3}", "N m/rad": r"\mathrm{N\,m/rad}",
          "N s^2/m^2": r"\mathrm{N\,s^2/m^2}", "N s/m": r"\mathrm{N\,s/m}"}


def step_latex(step):
    """Display LaTeX of one step, with its unit."""
    unit = _UNITS.get(step.unit, rf"\mathrm{{{step.unit}}}")
    return f"$${step.latex}\\;\\;{unit}$$"


class Formulas(pn.viewable.Viewer):
    """One LaTeX pane per derivation step, refreshed by :meth:`show`."""

    def __init__(self, **params):
        super().__init__(**params)
        self.column = pn.Column(sizing_mode="stretch_width", css_classes=["rda-designer-formulas"])
        self.steps = ()

    def show(self, design, result):
        """Render the steps of a calculated design."""
        steps = derivation(design, result)
        if [s.key for s in steps] == [s.key for s in self.steps]:
            for k, s in enumerate(steps):
                self.column.objects[2 * k].object = self._title(s)
                self.column.objects[2 * k + 1].object = step_latex(s)
            self.steps = steps
            return
        self.steps = steps
        items = []
        for s in self.steps:
            items.append(panes.HTML(self._title(s), sizing_mode="stretch_width", margin=(8, 5, 0, 5)))
            items.append(panes.LaTeX(step_latex(s), sizing_mode="stretch_width", renderer="katex",
                                       css_classes=[f"rda-formula-{s.key}"]))
        self.column.objects = items

    @staticmethod
    def _title(step):
        return f"<b>{esc(step.title)}</b>" + (f" <small>({esc(step.note)})</small>" if step.note else "")

    def __panel__(self):
        return self.column
