"""The app's pages, in navigation order.

Adding a page is one line here: a :class:`PageSpec` with the URL slug, the
navigation title and ``"module:Class"`` of a :class:`pn.viewable.Viewer`
whose constructor takes no arguments.  Modules are imported on first visit.
"""

import importlib
from typing import NamedTuple


class PageSpec(NamedTuple):
    """Registration of one page."""

    slug: str
    title: str
    target: str

    def create(self):
        """A new instance of the page (one per session and visit)."""
        module, cls = self.target.split(":")
        return getattr(importlib.import_module(module), cls)()


PAGES = (
    PageSpec("simulate", "Simulate", "rda_app.pages.simulate:SimulatePage"),
    PageSpec("analysis", "Analysis", "rda_app.pages.analysis:AnalysisPage"),
    PageSpec("designer", "Vehicle designer", "rda_app.pages.designer:DesignerPage"),
    PageSpec("tuner", "Controller tuner", "rda_app.pages.tuner:TunerPage"),
    PageSpec("identification", "Identification", "rda_app.pages.identification:IdentificationPage"),
    PageSpec("thrusters", "Thrusters", "rda_app.pages.thrusters:ThrustersPage"),
    PageSpec("pipeline", "Pipeline", "rda_app.pages.pipeline:PipelinePage"),
    PageSpec("pilot", "Pilot", "rda_app.pages.pilot:PilotPage"),
    PageSpec("sweeps", "Sweeps", "rda_app.pages.sweeps:SweepsPage"),
    PageSpec("scope", "Scope", "rda_app.pages.scope:ScopePage"),
    PageSpec("about", "About", "rda_app.pages.about:AboutPage"),
)


def find(slug):
    """The :class:`PageSpec` of ``slug``, or the first page when unknown."""
    return next((p for p in PAGES if p.slug == slug), PAGES[0])
