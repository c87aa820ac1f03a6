"""The 6-DOF matrix vehicle law: M nu' + C(nu) nu + D(nu) nu + g(eta) = tau (RDA paper eq. (1)).

With a constant irrotational ocean current (Fossen 2021, section 10.3) the
hydrodynamic terms act on the relative velocity ``nu_r = nu - nu_c``,
``nu_c = [R(Theta)^T v_c, 0, 0, 0]``::

    M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau

with ``nu_r' = nu' - nu_c'`` and ``nu_c' = -omega x nu_c`` in the body frame.
Without a current (v_c = 0) this is eq. (1) with ``C = C_RB + C_A``.

Parameter vector (built by :meth:`rda_core.vehicles.MatrixVehicle.parameters`)::

    [M_RB (36), M_A (36), M^-1 (36), D_lin (36), D_quad (6), W, B, r_G (3), r_B (3),
     v_c (3), n, T (6 n, row-major)]

Units: kg, kg m, kg m^2; N s/m, N m s/rad; N s^2/m^2, N m s^2/rad^2; N; m; m/s.
"""

import math

import numpy as np
from numba import njit

from rda_core.laws.kinematics import eta_dot_into, eta_dot_of, rotate_back, rotation_of, ssa, trig

M_RB, M_A, MINV, D_LIN, D_QUAD = 0, 36, 72, 108, 144
W_, B_, R_G, R_B, V_C, N_T, T_ = 150, 151, 152, 155, 158, 161, 162


@njit
def coriolis_times(M, nu, x):
    """C(nu) x as a 6-tuple, for the skew-symmetric C(nu) of a symmetric 6x6 M (Fossen 2021, eq. 3.46).

    ``C(nu) = [[0, -S(a)], [-S(a), -S(b)]]`` with ``[a; b] = M nu``, so
    ``C(nu) x = [x2 x a; x1 x a + x2 x b]`` (x1, x2 the linear and angular parts).
    """
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += M[0, j] * nu[j]
        a1 += M[1, j] * nu[j]
        a2 += M[2, j] * nu[j]
        b0 += M[3, j] * nu[j]
        b1 += M[4, j] * nu[j]
        b2 += M[5, j] * nu[j]
    return _coriolis_from_momentum(a0, a1, a2, b0, b1, b2, x)


@njit
def coriolis_times_at(m, o, nu, x):
    """:func:`coriolis_times` with M stored row-major in the flat vector m from offset o."""
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += m[o + j] * nu[j]
        a1 += m[o + 6 + j] * nu[j]
        a2 += m[o + 12 + j] * nu[j]
        b0 += m[o + 18 + j] * nu[j]
        b1 += m[o + 24 + j] * nu[j]
        b2 += m[o + 30 + j] * nu[j]
    return _coriolis_from_momentum(a0, a1, a2, b0, b1, b2, x)


@njit
def _coriolis_from_momentum(a0, a1, a2, b0, b1, b2, x):
    """C(nu) x from the momentum [a; b] = M nu."""
    u, v, w, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    return (q * a2 - r * a1, r * a0 - p * a2, p * a1 - q * a0,
            v * a2 - w * a1 + q * b2 - r * b1,
            w * a0 - u * a2 + r * b0 - p * b2,
            u * a1 - v * a0 + p * b1 - q * b0)


@njit
def restoring(W, B, r_G, r_B, phi, theta):
    """g(eta) (Fossen 2021, eq. 4.6; the paper's eq. (11)) [N, N m] as a 6-tuple."""
    return restoring_of(W, B, r_G, r_B, trig(phi, theta, 0.0))


@njit
def restoring_of(W, B, r_G, r_B, tr):
    """g(eta) as a 6-tuple, from ``trig`` of eta's angles."""
    return _restoring(W, B, r_G[0], r_G[1], r_G[2], r_B[0], r_B[1], r_B[2], tr)


@njit
def restoring_at(p, o, tr):
    """g(eta) from ``[W, B, r_G (3), r_B (3)]`` stored in p from offset o."""
    return _restoring(p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], p[o + 5], p[o + 6], p[o + 7], tr)


@njit
def _restoring(W, B, xg, yg, zg, xb, yb, zb, tr):
    sf, cf, st, ct = tr[0], tr[1], tr[2], tr[3]
    gx = xg * W - xb * B
    gy = yg * W - yb * B
    gz = zg * W - zb * B
    return ((W - B) * st, -(W - B) * ct * sf, -(W - B) * ct * cf,
            -gy * ct * cf + gz * ct * sf, gz * st + gx * ct * cf, -gx * ct * sf - gy * st)


@njit
def damping(D_lin, D_quad, nu_r, i):
    """Row i of D(nu_r) nu_r = D_lin nu_r + D_quad |nu_r| nu_r (the paper's eq. (10))."""
    s = D_quad[i] * abs(nu_r[i]) * nu_r[i]
    for j in range(6):
        s += D_lin[i, j] * nu_r[j]
    return s


@njit
def damping_at(p, o_lin, o_quad, nu_r, i):
    """:func:`damping` with D_lin (row-major) and D_quad stored in p from offsets o_lin, o_quad."""
    s = p[o_quad + i] * abs(nu_r[i]) * nu_r[i]
    for j in range(6):
        s += p[o_lin + 6 * i + j] * nu_r[j]
    return s


@njit
def nu_dot(p, eta, nu, tau, out):
    """Write nu' [m/s^2, rad/s^2] of eq. (1), with the current of ``p``, into out (6,)."""
    nu_dot_of(p, trig(eta[3], eta[4], eta[5]), nu, tau, out)


@njit
def nu_dot_of(p, tr, nu, tau, out):
    """:func:`nu_dot` from ``trig`` of eta's angles (reads nu[0:6], tau[0:6]; writes out[0:6])."""
    R = rotation_of(tr)
    uc, vc, wc = rotate_back(R, p[V_C], p[V_C + 1], p[V_C + 2])
    nu_r = np.empty(6)
    nu_r[0], nu_r[1], nu_r[2] = nu[0] - uc, nu[1] - vc, nu[2] - wc
    nu_r[3], nu_r[4], nu_r[5] = nu[3], nu[4], nu[5]
    # nu_c' = -omega x nu_c: a constant NED current seen from the rotating body
    pr, qr, rr = nu[3], nu[4], nu[5]
    ncd0, ncd1, ncd2 = rr * vc - qr * wc, pr * wc - rr * uc, qr * uc - pr * vc
    f = np.empty(6)
    for i in range(6):
        a = M_A + 6 * i
        f[i] = tau[i] - damping_at(p, D_LIN, D_QUAD, nu_r, i) + p[a] * ncd0 + p[a + 1] * ncd1 + p[a + 2] * ncd2
    _subtract(f, coriolis_times_at(p, M_RB, nu, nu))
    _subtract(f, coriolis_times_at(p, M_A, nu_r, nu_r))
    _subtract(f, restoring_at(p, W_, tr))
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += p[MINV + 6 * i + j] * f[j]
        out[i] = s


@njit
def _subtract(f, c):
    """f -= c for a 6-tuple c (constant indices: a tuple is not indexed at run time)."""
    f[0] -= c[0]
    f[1] -= c[1]
    f[2] -= c[2]
    f[3] -= c[3]
    f[4] -= c[4]
    f[5] -= c[5]


@njit
def generalised_force(p, u, tau):
    """Write tau = T f + tau_ext [N, N m] into tau (6,); u = [f (n), tau_ext (6)]."""
    n = int(p[N_T])
    for i in range(6):
        s = u[n + i]
        row = T_ + i * n
        for j in range(n):
            s += p[row + j] * u[j]
        tau[i] = s


@njit
def matrix_vehicle(t, x, u, xv, p, dx, y):
    """Block law of the matrix vehicle: x = [nu, eta] (12,), u = [f (n) [N], tau_ext (6)], y = tau (6,)."""
    tr = trig(x[9], x[10], x[11])
    generalised_force(p, u, y)
    nu_dot_of(p, tr, x, y, dx)
    eta_dot_into(tr, x, dx, 6)


@njit
def uncertain_matrix_vehicle(t, x, u, xv, p, dx, y):
    """The matrix vehicle with the paper's unmodelled Coriolis/damping force (robustness analysis).

    ``M nu' = tau - C nu - D nu - g - Delta`` with ``Delta = s (a ||L|| + b)``,
    ``L = [eta - eta_d, eta']`` (angles of eta - eta_d wrapped), per DOF
    [N, N m].  Parameters: the matrix vehicle's, then ``[a, b, s (6), eta_d (6)]``.
    """
    n = int(p[N_T])
    e0 = T_ + 6 * n
    a, b = p[e0], p[e0 + 1]
    tr = trig(x[9], x[10], x[11])
    generalised_force(p, u, y)
    eta_dot_of(tr, x[0:6], dx[6:12])
    s2 = 0.0
    for i in range(6):
        e = x[6 + i] - p[e0 + 8 + i]
        if i >= 3:
            e = ssa(e)
        s2 += e * e + dx[6 + i] * dx[6 + i]
    bound = a * math.sqrt(s2) + b
    tau = np.empty(6)
    for i in range(6):
        tau[i] = y[i] - p[e0 + 2 + i] * bound
    nu_dot_of(p, tr, x[0:6], tau, dx[0:6])
