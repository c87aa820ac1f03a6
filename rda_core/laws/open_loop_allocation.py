"""Open-loop allocation: a demanded generalised force on selected body DOFs -> thruster commands.

``tau = [tau_d on the DOFs idx, 0 elsewhere]``, ``f = A tau``, commands from f
through the allocation's force-to-command map (:mod:`rda_core.laws.allocation`).

Parameter vector (built by :class:`rda_core.control.Allocation`)::

    [k, idx (k), allocation parameters...]
"""

import numpy as np
from numba import njit

from rda_core.laws.allocation import allocate


@njit
def open_loop_allocation(t, x, u, xv, p, dx, y):
    """Block law (no states): u = tau_d (k,) [N, N m] on the DOFs idx, y = commands."""
    k = int(p[0])
    tau = np.zeros(6)
    for j in range(k):
        tau[int(p[1 + j])] = u[j]
    delta = np.empty(6)
    allocate(p[1 + k:], tau, y, delta)
