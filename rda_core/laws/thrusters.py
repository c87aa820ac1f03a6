"""Thruster dynamics laws (actuator blocks: commands in, forces [N] out).

Parameter vectors (built by the classes of :mod:`rda_core.thrusters`):

``first_order``  ``[n, K, 1/T_c, lo (n), hi (n)]``
    The RDA toolbox's G_T(s) = K / (T_c s + 1) per thruster on the saturated
    command: ``F' = (K sat(c) - F) / T_c``; states and outputs F [N].
``polynomial``   ``[n, k, m, c_0..c_{m-1}, lo (n), hi (n), A (k x k), b (k), d]``
    A static thrust curve ``F_s = sum c_j sat(V)^j`` (m coefficients)
    followed by unity-gain LTI dynamics in observer canonical form
    ``x' = A x + b F_s``, ``F = x_1 + d F_s`` (k states per thruster).
"""

from numba import njit


@njit
def saturate(value, lo, hi):
    """value clipped to [lo, hi]."""
    return lo if value < lo else hi if value > hi else value


@njit
def first_order(t, x, u, xv, p, dx, y):
    """Block law of first-order thrusters: x = F (n,) [N], u = commands (n,) [N], y = F."""
    n = int(p[0])
    k, inv_tc = p[1], p[2]
    for i in range(n):
        c = saturate(u[i], p[3 + i], p[3 + n + i])
        dx[i] = k * inv_tc * c - inv_tc * x[i]
        y[i] = x[i]


@njit
def polynomial_curve(p, v):
    """Static thrust F_s(v) [N] of the ``polynomial`` parameter vector (Horner)."""
    m = int(p[2])
    acc = 0.0
    for j in range(m - 1, -1, -1):
        acc = acc * v + p[3 + j]
    return acc


@njit
def polynomial(t, x, u, xv, p, dx, y):
    """Block law of thrust-curve thrusters: x (n k,), u = normalised commands (n,), y = F (n,) [N]."""
    n, k, m = int(p[0]), int(p[1]), int(p[2])
    lo0 = 3 + m
    hi0 = lo0 + n
    a0 = hi0 + n
    b0 = a0 + k * k
    d = p[b0 + k]
    for i in range(n):
        fs = polynomial_curve(p, saturate(u[i], p[lo0 + i], p[hi0 + i]))
        base = i * k
        for r in range(k):
            s = p[b0 + r] * fs
            for c in range(k):
                s += p[a0 + r * k + c] * x[base + c]
            dx[base + r] = s
        y[i] = (x[base] if k > 0 else 0.0) + d * fs
