"""The PID sliding-mode law: :func:`rda_core.laws.sliding_mode.sliding_mode` on the integral surface.

``s = eta~' + 2 Lambda eta~ + Lambda^2 z``, ``z' = eta~ - delta / (k_z T_aw)``; the
parameter vector is that of :mod:`rda_core.laws.sliding_mode` with ``integral = 1``
(built by :class:`rda_core.control.PIDSlidingMode`).
"""

from numba import njit

from rda_core.laws.sliding_mode import sliding_mode


@njit
def pid_sliding_mode(t, x, u, xv, p, dx, y):
    """Block law: x = z (k,), u = eta_d (6,), xv the vehicle's 12 states, y = commands."""
    sliding_mode(t, x, u, xv, p, dx, y)
