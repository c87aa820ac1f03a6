"""Thrust allocation with saturation: tau_d -> thruster commands (used inside controllers).

Parameter vector (built by :class:`rda_core.control.allocation.AllocationLaw`)::

    [n, kind, m, A (n x 6), T (6 x n), f_min (n), f_max (n), gain,
     F tables (n x m), V tables (n x m), slope (n)]

``f = A tau_d`` are the thruster forces [N] the law asks for; ``kind`` maps
forces to commands: 0 identity (commands are forces), 1 a linear gain
(``c = f / gain``), 2 the inverse of a monotone static thrust curve,
tabulated on m points per thruster (``F`` increasing, ``V`` the commands) and
extended beyond the table with the mean slope ``slope`` so demands beyond
the thrusters' range give commands beyond their limits (the actuator clips
them, so time in saturation stays visible).  The unachieved generalised force
``delta = T (sat(f) - f)`` feeds the controllers' anti-windup.
"""

import numpy as np
from numba import njit

IDENTITY, GAIN, TABLE = 0, 1, 2


@njit
def forces_to_commands(p, f, cmd):
    """Write the commands for thruster forces f (n,) [N] into cmd (n,) (cmd may be f itself)."""
    forces_to_commands_at(p, 0, f, cmd)


@njit
def forces_to_commands_at(p, o, f, cmd):
    """:func:`forces_to_commands` with the allocation parameters stored in p from offset o."""
    n, kind, m = int(p[o]), int(p[o + 1]), int(p[o + 2])
    if kind == IDENTITY:
        for i in range(n):
            cmd[i] = f[i]
        return
    base = o + 3 + 12 * n + 2 * n
    if kind == GAIN:
        for i in range(n):
            cmd[i] = f[i] / p[base]
        return
    F0 = base + 1
    V0 = F0 + n * m
    S0 = V0 + n * m
    for i in range(n):
        F = p[F0 + i * m:F0 + (i + 1) * m]
        V = p[V0 + i * m:V0 + (i + 1) * m]
        x = f[i]
        if x < F[0]:
            cmd[i] = V[0] + (x - F[0]) * p[S0 + i]
        elif x > F[m - 1]:
            cmd[i] = V[m - 1] + (x - F[m - 1]) * p[S0 + i]
        else:
            cmd[i] = np.interp(x, F, V)


@njit
def allocate(p, tau, cmd, delta):
    """Commands (n,) for the body force tau (6,) and the unachieved force delta (6,) [N, N m]."""
    allocate_at(p, 0, tau, cmd, delta)


@njit
def allocate_at(p, o, tau, cmd, delta):
    """:func:`allocate` with the allocation parameters stored in p from offset o."""
    n = int(p[o])
    a0 = o + 3                 # A (n x 6)
    t0 = a0 + 6 * n            # T (6 x n)
    lo0 = t0 + 6 * n           # f_min (n)
    hi0 = lo0 + n              # f_max (n)
    for i in range(6):
        delta[i] = 0.0
    # the forces f = A tau are written into cmd, then mapped to commands in place
    for i in range(n):
        f = 0.0
        for j in range(6):
            f += p[a0 + 6 * i + j] * tau[j]
        lo, hi = p[lo0 + i], p[hi0 + i]
        short = (lo if f < lo else hi if f > hi else f) - f
        if short != 0.0:
            for r in range(6):
                delta[r] += p[t0 + r * n + i] * short
        cmd[i] = f
    forces_to_commands_at(p, o, cmd, cmd)
