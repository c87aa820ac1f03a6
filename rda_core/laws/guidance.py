"""Path-following guidance law: line of sight (LOS) and integral LOS (ILOS) over a tabulated path.

A guidance block turns the vehicle's states into a set point ``eta_d`` (6) for
any position controller of :mod:`rda_core.control`; it is chained before the
controller with :func:`rda_core.jit.chained_law` (see
:class:`rda_core.guidance.LineOfSight`).  Notation of Fossen (2021), *Handbook
of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., ch. 12 (LOS with a
look-ahead distance Delta, section 12.4; ILOS with the integral anti-windup
form of Borhaug, Pavlov and Pettersen 2008, "Integral LOS control for path
following of underactuated marine surface vessels in the presence of constant
ocean currents", IEEE CDC).

States ``x``: ``[s, y_int, z_int]``

* ``s`` [m]: along-track progress of the set point (arc length);
* ``y_int`` [s]: horizontal ILOS integral, ``z_int`` [s]: vertical one.

Per evaluation (p = vehicle position, s_p its projection on the path)::

    s_p      = arg min |p - P(sigma)|  over the table's segments with |sigma - s| <= window
    chi_p    = path azimuth at s_p,  t_z = dP_z/ds at s_p
    e        = (p - P(s_p)) . n_h,   n_h = (-sin chi_p, cos chi_p, 0)      cross-track (> 0: right of the path)
    e_v      = (p - P(s_p)) . n_v,   n_v = (cos chi_p sg, sin chi_p sg, cg) vertical (> 0: below the path),
               sg = -t_z, cg = sqrt(1 - t_z^2)
    y_int'   = c(e) Delta e / (Delta^2 + (e + kappa y_int)^2)               (0 when kappa = 0: plain LOS)
    z_int'   = c(e_v) Delta e_v / (Delta^2 + (e_v + kappa_z z_int)^2)       (0 when kappa_z = 0)
               c(e) = clip(2 - |e| / b, 0, 1): conditional integration with the band b, the integrals wait
               while the vehicle is more than 2 b away (diving to the pipe, thrusters saturated) and do
               not wind up
    s'       = U clip(2 (lead - (s - s_p)) / lead, 0, 1) clip(2 - d / a, 0, 1)   while s < L, else 0
               (the set point advances at the speed U, waits when it leads the vehicle by more than
               lead/2, and while the vehicle is farther than a from the path, d = |p - P(s_p)|: the
               vehicle first goes to the path)
    psi_d    = chi_p - atan((e + kappa y_int) / Delta)                        (LOS / ILOS heading)
    [x_d, y_d] = P_xy(s) - kappa_o y_int n_h(s)                              (ILOS shift of the set point)
    z_d      = P_z(s) - kappa_z z_int        (path depth)   or   depth - kappa_z z_int   (depth keeping)
    eta_d    = [x_d, y_d, z_d, 0, 0, psi_d] + u                              (u: the plant's set point, an offset)

The path is a table of ``n`` nodes equally spaced in arc length
(``s_k = k ds``, ``ds = L / (n - 1)``) with the exact positions, the unwrapped
azimuth ``chi`` and the vertical slope ``t_z`` of the path at the nodes; values
between nodes are interpolated linearly (the positions make a polyline whose
chords lie within ``ds^2 kappa / 8`` of the path).

Parameter vector (built by :class:`rda_core.guidance.LineOfSight`)::

    [n, ds, L, U, Delta, kappa, kappa_z, lead, window, depth_mode, depth, kappa_o, b, a, 0, 0,
     x (n), y (n), z (n), chi (n), t_z (n)]

``depth_mode`` 0: follow the path's depth (a seabed profile is a path at the
altitude over the bed); 1: keep the constant ``depth`` [m].
"""

import math

from numba import njit

#: length of the parameter header before the node table
HEADER = 16


@njit
def _node(p, n, f, col):
    """Linear interpolation of table column ``col`` at the fractional node index f in [0, n - 1]."""
    k = int(f)
    if k >= n - 1:
        k = n - 2
    if k < 0:
        k = 0
    lam = f - k
    base = HEADER + col * n
    return p[base + k] + lam * (p[base + k + 1] - p[base + k])


@njit
def project(p, px, py, pz, s_hint):
    """Closest point of the table's polyline to (px, py, pz) among segments within the window of s_hint.

    Returns ``(s_p, qx, qy, qz)``: the arc length and the point.
    """
    n = int(p[0])
    ds = p[1]
    w = p[8]
    k0 = int(math.floor((s_hint - w) / ds))
    k1 = int(math.ceil((s_hint + w) / ds))
    if k0 < 0:
        k0 = 0
    if k1 > n - 1:
        k1 = n - 1
    if k0 >= k1:
        k0 = max(0, min(k0, n - 2))
        k1 = k0 + 1
    X, Y, Z = HEADER, HEADER + n, HEADER + 2 * n
    best = math.inf
    bs, bx, by, bz = 0.0, p[X], p[Y], p[Z]
    for k in range(k0, k1):
        ax, ay, az = p[X + k], p[Y + k], p[Z + k]
        dx, dy, dz = p[X + k + 1] - ax, p[Y + k + 1] - ay, p[Z + k + 1] - az
        dd = dx * dx + dy * dy + dz * dz
        lam = ((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / dd if dd > 0.0 else 0.0
        if lam < 0.0:
            lam = 0.0
        elif lam > 1.0:
            lam = 1.0
        qx, qy, qz = ax + lam * dx, ay + lam * dy, az + lam * dz
        d2 = (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2
        if d2 < best:
            best = d2
            bs, bx, by, bz = (k + lam) * ds, qx, qy, qz
    return bs, bx, by, bz


@njit
def los(t, x, u, xv, p, dx, y):
    """Block law of LOS/ILOS guidance: x = [s, y_int, z_int], u = set-point offset (6,), y = eta_d (6,)."""
    n = int(p[0])
    ds, L, U, delta = p[1], p[2], p[3], p[4]
    kappa, kappa_z, lead = p[5], p[6], p[7]
    s = x[0]
    s_c = min(max(s, 0.0), L)
    px, py, pz = xv[6], xv[7], xv[8]
    s_p, qx, qy, qz = project(p, px, py, pz, s_c)
    f_p = s_p / ds
    chi_p = _node(p, n, f_p, 3)
    tz_p = _node(p, n, f_p, 4)
    sc, cc = math.sin(chi_p), math.cos(chi_p)
    sg = -tz_p
    cg = math.sqrt(max(0.0, 1.0 - tz_p * tz_p))
    rx, ry, rz = px - qx, py - qy, pz - qz
    e = -sc * rx + cc * ry
    e_v = cc * sg * rx + sc * sg * ry + cg * rz
    # ILOS integrals (anti-windup form of Borhaug et al. 2008)
    eh = e + kappa * x[1]
    ev = e_v + kappa_z * x[2]
    ch = min(1.0, max(0.0, 2.0 - abs(e) / p[12]))
    cv = min(1.0, max(0.0, 2.0 - abs(e_v) / p[12]))
    dx[1] = ch * delta * e / (delta * delta + eh * eh) if kappa > 0.0 else 0.0
    dx[2] = cv * delta * e_v / (delta * delta + ev * ev) if kappa_z > 0.0 else 0.0
    # along-track progress of the set point
    rate = 2.0 * (lead - (s - s_p)) / lead
    rate = 0.0 if rate < 0.0 else 1.0 if rate > 1.0 else rate
    rate *= min(1.0, max(0.0, 2.0 - math.sqrt(rx * rx + ry * ry + rz * rz) / p[13]))
    dx[0] = U * rate if s < L else 0.0
    # the set point at s
    f = s_c / ds
    chi_s = _node(p, n, f, 3)
    off = p[11] * x[1]
    y[0] = _node(p, n, f, 0) + off * math.sin(chi_s) + u[0]
    y[1] = _node(p, n, f, 1) - off * math.cos(chi_s) + u[1]
    z_ref = p[10] if p[9] > 0.5 else _node(p, n, f, 2)
    y[2] = z_ref - kappa_z * x[2] + u[2]
    y[3] = u[3]
    y[4] = u[4]
    y[5] = chi_p - math.atan(eh / delta) + u[5]
