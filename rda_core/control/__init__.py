"""Controllers (one per module), references and response metrics.

Controllers (blocks for :class:`rda_core.Plant`; each has ``default_for(vehicle)``):
:class:`PID` (the paper's), :class:`NonlinearPID`, :class:`SlidingMode`,
:class:`PIDSlidingMode`, :class:`CascadeHeading`, :class:`LQR`; and
:class:`Allocation`, the open-loop force demand through thrust allocation.
"""

from rda_core.control import metrics, references
from rda_core.control.allocation import Allocation
from rda_core.control.cascade import CascadeHeading
from rda_core.control.lqr import LQR
from rda_core.control.nonlinear_pid import NonlinearPID
from rda_core.control.pid import PAPER_GAINS, PID
from rda_core.control.pid_sliding_mode import PIDSlidingMode
from rda_core.control.sliding_mode import SlidingMode
from rda_core.names import SETPOINT_NAMES

#: every controller class, by name
CONTROLLERS = {"PID": PID, "NonlinearPID": NonlinearPID, "SlidingMode": SlidingMode,
               "PIDSlidingMode": PIDSlidingMode, "CascadeHeading": CascadeHeading, "LQR": LQR}

__all__ = ["Allocation", "PID", "NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading", "LQR", "CONTROLLERS",
           "SETPOINT_NAMES", "PAPER_GAINS", "metrics", "references"]
