"""Pipeline tracking (the paper's Section 3.6, automatic mode): paths, LOS/ILOS guidance, metrics.

::

    pipe = rda.guidance.Pipeline.from_waypoints([(0, 0, 10), (50, 0, 10), (80, 30, 12)], radius=5.0)
    los = rda.guidance.LineOfSight(pipe, lookahead=3.0, speed=0.3, integral=0.5)
    res = rda.simulate(rov, 400, controller=los.guide(rda.control.NonlinearPID.default_for(rov)),
                       current=rda.Current(0.2, 1.57))
    rda.guidance.tracking_summary(pipe, res)

Paths: :mod:`rda_core.guidance.path`; guidance: :mod:`rda_core.guidance.los`
(law: :mod:`rda_core.laws.guidance`); metrics: :mod:`rda_core.guidance.metrics`.
"""

from rda_core.guidance.los import GuidedController, IntegralLineOfSight, LineOfSight
from rda_core.guidance.metrics import (
                                       TrackingErrors,
                                       altitude,
                                       cross_track_error,
                                       energy,
                                       time_to_complete,
                                       tracking_summary,
)
from rda_core.guidance.path import Pipeline, Projection

__all__ = ["Pipeline", "Projection", "LineOfSight", "IntegralLineOfSight", "GuidedController", "TrackingErrors",
           "cross_track_error", "tracking_summary", "time_to_complete", "energy", "altitude"]
