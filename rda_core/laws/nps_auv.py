"""The NPS AUV II law (Healey & Lienard 1993): 17 states, 5 actuator commands.

Every equation and modelling choice is documented in
:mod:`rda_core.vehicles.nps_auv` (the module docstring); this is its one
implementation.  States ``x = [nu (6), eta (6), delta_r, delta_s, delta_bp,
delta_bs (4) [rad], n [rpm]]``, input ``u = [delta_r_c, delta_s_c, delta_bp_c,
delta_bs_c [rad], n_c [rpm]]``, output ``y = tau`` (6,) [N, N m], the
right-hand side of ``M nu_r' = tau`` (control + hydrodynamic + cross-flow
forces minus g(eta), evaluated at the relative velocity).

Parameter vector (built by :meth:`rda_core.vehicles.nps_auv.NPSAUV.parameters`)::

    [coefficients (93, primed, in the order of COEFFICIENT_NAMES),
     L, rho, m, W, B, r_G (3), r_B (3), I_x, I_y, I_z, I_xy, I_yz, I_xz,
     C_dy, C_dz, H, B_section, C_d0, T_a, fin limit, rpm limit, v_c (3),
     M^-1 (36, row-major)]

Units: m, kg/m^3, kg, N, m, kg m^2, -, m, -, s, rad, rpm, m/s (NED), and
M^-1 in 1/kg, 1/(kg m), 1/(kg m^2).  ``M^-1`` is the inverse of
``M_RB + M_A``, formed by the packer from the same mass properties and
acceleration derivatives (the law does not invert a matrix); a parameter set
that changes the mass properties or the ``*_dot`` coefficients must repack it.
"""

import math

from numba import njit

from rda_core.laws.kinematics import eta_dot, rotate_back, rotation
from rda_core.laws.thrusters import saturate
from rda_core.laws.vehicle import restoring

#: the primed coefficients in p[0:93], Healey & Lienard (1993) Table I
COEFFICIENT_NAMES = (
    "X_pp", "X_qq", "X_rr", "X_pr", "X_udot", "X_wq", "X_vp", "X_vr", "X_qds", "X_qdb2", "X_rdr", "X_vv",
    "X_ww", "X_vdr", "X_wds", "X_wdb2", "X_dsds", "X_drdr", "X_qdsn", "X_wdsn", "X_dsdsn",
    "Y_pdot", "Y_rdot", "Y_pq", "Y_qr", "Y_vdot", "Y_p", "Y_r", "Y_vq", "Y_wp", "Y_wr", "Y_v", "Y_vw", "Y_dr",
    "Z_qdot", "Z_pp", "Z_pr", "Z_rr", "Z_wdot", "Z_q", "Z_vp", "Z_vr", "Z_w", "Z_vv", "Z_ds", "Z_db2",
    "Z_qn", "Z_wn", "Z_dsn",
    "K_pdot", "K_rdot", "K_pq", "K_qr", "K_vdot", "K_p", "K_r", "K_vq", "K_wp", "K_wr", "K_v", "K_vw",
    "K_db2", "K_pn", "K_prop",
    "M_qdot", "M_pp", "M_pr", "M_rr", "M_wdot", "M_uq", "M_vp", "M_vr", "M_uw", "M_vv", "M_ds", "M_db2",
    "M_qn", "M_wn", "M_dsn",
    "N_pdot", "N_rdot", "N_pq", "N_qr", "N_vdot", "N_p", "N_r", "N_vq", "N_wp", "N_wr", "N_v", "N_vw",
    "N_dr", "N_prop",
)
(X_PP, X_QQ, X_RR, X_PR, X_UDOT, X_WQ, X_VP, X_VR, X_QDS, X_QDB2, X_RDR, X_VV, X_WW, X_VDR, X_WDS, X_WDB2,
 X_DSDS, X_DRDR, X_QDSN, X_WDSN, X_DSDSN) = range(0, 21)
(Y_PDOT, Y_RDOT, Y_PQ, Y_QR, Y_VDOT, Y_P, Y_R, Y_VQ, Y_WP, Y_WR, Y_V, Y_VW, Y_DR) = range(21, 34)
(Z_QDOT, Z_PP, Z_PR, Z_RR, Z_WDOT, Z_Q, Z_VP, Z_VR, Z_W, Z_VV, Z_DS, Z_DB2, Z_QN, Z_WN, Z_DSN) = range(34, 49)
(K_PDOT, K_RDOT, K_PQ, K_QR, K_VDOT, K_P, K_R, K_VQ, K_WP, K_WR, K_V, K_VW, K_DB2, K_PN, K_PROP) = range(49, 64)
(M_QDOT, M_PP, M_PR, M_RR, M_WDOT, M_UQ, M_VP, M_VR, M_UW, M_VV, M_DS, M_DB2, M_QN, M_WN, M_DSN) = range(64, 79)
(N_PDOT, N_RDOT, N_PQ, N_QR, N_VDOT, N_P, N_R, N_VQ, N_WP, N_WR, N_V, N_VW, N_DR, N_PROP) = range(79, 93)
COEFFICIENT_COUNT = 93
# geometry, mass properties, actuators, current, M^-1
(L_, RHO, MASS, W_, B_) = range(93, 98)
R_G, R_B, INERTIA = 98, 101, 104          # r_G (3), r_B (3), I_x I_y I_z I_xy I_yz I_xz (6)
(CDY, CDZ, H_SEC, B_SEC, CD0, T_A, FIN_LIM, RPM_LIM) = range(110, 118)
V_C, MINV = 118, 121
PARAMETER_COUNT = 157

assert all(globals()[name.upper()] == i for i, name in enumerate(COEFFICIENT_NAMES))
assert len(COEFFICIENT_NAMES) == COEFFICIENT_COUNT

RPM_TO_RAD_S = 2.0 * math.pi / 60.0


@njit
def generalised_force(p, x, tau):
    """Write tau (6,) [N, N m] of ``M nu_r' = tau`` into tau; return the current's body rate nu_c' (3-tuple).

    tau is evaluated at the relative velocity ``nu_r = nu - [R^T v_c, 0, 0, 0]``
    with the saturated actuator states; ``nu_c' = -omega x nu_c``.
    """
    L, rho, mass = p[L_], p[RHO], p[MASS]
    r2 = rho * L * L / 2.0
    r3 = rho * L * L * L / 2.0
    r4 = r3 * L
    r5 = r4 * L
    m_ = mass / r3
    xG, yG, zG = p[R_G], p[R_G + 1], p[R_G + 2]
    Ix, Iy, Iz = p[INERTIA], p[INERTIA + 1], p[INERTIA + 2]
    Ixy, Iyz, Ixz = p[INERTIA + 3], p[INERTIA + 4], p[INERTIA + 5]
    u, v, w, pp, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    phi, theta, psi = x[9], x[10], x[11]
    dlim, nlim = p[FIN_LIM], p[RPM_LIM]
    dr = saturate(x[12], -dlim, dlim)
    ds = saturate(x[13], -dlim, dlim)
    db2 = saturate(x[14], -dlim, dlim) + saturate(x[15], -dlim, dlim)
    n = saturate(x[16], -nlim, nlim) * RPM_TO_RAD_S

    vn, ve, vd = p[V_C], p[V_C + 1], p[V_C + 2]
    if vn == 0.0 and ve == 0.0 and vd == 0.0:
        ucd = vcd = wcd = 0.0
    else:
        uc, vc, wc = rotate_back(rotation(phi, theta, psi), vn, ve, vd)
        # nu_c' = -omega x nu_c: a constant NED current seen from the rotating body
        ucd, vcd, wcd = r * vc - q * wc, pp * wc - r * uc, q * uc - pp * vc
        u, v, w = u - uc, v - vc, w - wc

    # propulsion, in the u-multiplied forms (module docstring of rda_core.vehicles.nps_auv)
    sgn_u = 1.0 if u >= 0.0 else -1.0
    sgn_n = 1.0 if n > 0.0 else -1.0 if n < 0.0 else 0.0
    pn = 0.012 * n
    Ct1 = 0.008 * L * L / 2.0
    u2_xprop = p[CD0] * (sgn_u * abs(pn) * pn - u * u)                       # u^2 X_prop
    root = math.sqrt(max(u * u + sgn_u * Ct1 * abs(pn) * pn, 0.0))
    u_eps = -u + sgn_n * (root - abs(u)) / (math.sqrt(Ct1 + 1.0) - 1.0 + 1e-10)  # u * eps
    u2_eps = u * u_eps                                                         # u^2 * eps

    X_c = (r3 * (p[X_RDR] * u * r * dr + (p[X_QDS] * ds + p[X_QDB2] * db2) * u * q)
           + r2 * (p[X_VDR] * u * v * dr + (p[X_WDS] * ds + p[X_WDB2] * db2) * u * w
                   + (p[X_DSDS] * ds * ds + p[X_DRDR] * dr * dr) * u * u)
           + r3 * p[X_QDSN] * q * ds * u_eps
           + r2 * (p[X_WDSN] * w * ds * u_eps + p[X_DSDSN] * ds * ds * u2_eps)
           + r2 * u2_xprop)
    Y_c = r2 * p[Y_DR] * u * u * dr
    Z_c = (r2 * u * u * (p[Z_DS] * ds + p[Z_DB2] * db2) + r3 * p[Z_QN] * q * u_eps
           + r2 * (p[Z_WN] * w * u_eps + p[Z_DSN] * ds * u2_eps))
    K_c = r4 * p[K_PN] * pp * u_eps + r3 * u * u * u * p[K_PROP] + r3 * u * u * p[K_DB2] * db2
    M_c = (r4 * p[M_QN] * q * u_eps + r3 * (p[M_WN] * w * u_eps + p[M_DSN] * ds * u2_eps)
           + r3 * u * u * (p[M_DS] * ds + p[M_DB2] * db2))
    N_c = r3 * u * u * p[N_PROP] + r3 * u * u * p[N_DR] * dr

    X_h = (r2 * (p[X_VV] * v * v + p[X_WW] * w * w)
           + r3 * ((m_ + p[X_VR]) * v * r + (p[X_WQ] - m_) * w * q + p[X_VP] * v * pp)
           + r4 * ((m_ * xG / L + p[X_QQ]) * q * q + (m_ * xG / L + p[X_RR]) * r * r
                   - m_ * yG / L * pp * q + (p[X_PR] - m_ * zG / L) * pp * r + p[X_PP] * pp * pp))
    Y_h = (r2 * (p[Y_V] * u * v + p[Y_VW] * v * w)
           + r3 * (p[Y_P] * u * pp + p[Y_R] * u * r + p[Y_VQ] * v * q + p[Y_WP] * w * pp
                   + p[Y_WR] * w * r)
           + r4 * (p[Y_PQ] * pp * q + p[Y_QR] * q * r)
           - mass * (u * r - w * pp + xG * pp * q - yG * (pp * pp + r * r) + zG * q * r))
    Z_h = (r2 * (p[Z_W] * w * u + p[Z_VV] * v * v)
           + r3 * (p[Z_Q] * u * q + p[Z_VP] * v * pp + p[Z_VR] * v * r)
           + r4 * (p[Z_PP] * pp * pp + p[Z_PR] * pp * r + p[Z_RR] * r * r)
           + mass * (v * pp - u * q + xG * pp * r + yG * q * r - zG * (pp * pp + q * q)))
    K_h = (r3 * (p[K_V] * u * v + p[K_VW] * v * w)
           + r4 * (p[K_P] * u * pp + p[K_R] * u * r + p[K_VQ] * v * q + p[K_WP] * w * pp
                   + p[K_WR] * w * r)
           + r5 * (p[K_PQ] * pp * q + p[K_QR] * q * r)
           + (Iy - Iz) * q * r - Ixy * pp * r - (r * r - q * q) * Iyz + Ixz * pp * q
           - mass * (yG * (v * pp - u * q) - zG * (u * r - w * pp)))
    M_h = (r3 * (p[M_UW] * u * w + p[M_VV] * v * v)
           + r4 * (p[M_UQ] * u * q + p[M_VP] * v * pp + p[M_VR] * v * r)
           + r5 * (p[M_PP] * pp * pp + p[M_PR] * pp * r + p[M_RR] * r * r)
           - (Iz - Ix) * pp * r + Ixy * q * r - Iyz * pp * q - (pp * pp - r * r) * Ixz
           + mass * (xG * (v * pp - u * q) - zG * (w * q - v * r)))
    N_h = (r3 * (p[N_V] * u * v + p[N_VW] * v * w)
           + r4 * (p[N_P] * u * pp + p[N_R] * u * r + p[N_VQ] * v * q + p[N_WP] * w * pp
                   + p[N_WR] * w * r)
           + r5 * (p[N_PQ] * pp * q + p[N_QR] * q * r)
           + (Ix - Iy) * pp * q + (pp * pp - q * q) * Ixy + Iyz * pp * r - Ixz * q * r
           - mass * (xG * (u * r - w * pp) - yG * (w * q - v * r)))

    # cross-flow drag, strip sum over 11 stations
    dxs = L / 10.0
    half_rho_dx = 0.5 * rho * dxs
    cy, cz = p[CDY] * p[H_SEC], p[CDZ] * p[B_SEC]
    Y_cf = Z_cf = M_cf = N_cf = 0.0
    for k in range(11):
        xs = -L / 2.0 + k * dxs
        a = v + xs * r
        b = w - xs * q
        Ucf = math.sqrt(a * a + b * b) + 1e-6
        drag = (cy * a * a + cz * b * b) / Ucf
        Fy = -half_rho_dx * drag * a
        Fz = -half_rho_dx * drag * b
        Y_cf += Fy
        Z_cf += Fz
        N_cf += xs * Fy
        M_cf -= xs * Fz

    g = restoring(p[W_], p[B_], p[R_G:R_G + 3], p[R_B:R_B + 3], phi, theta)
    tau[0] = X_c + X_h - g[0]
    tau[1] = Y_c + Y_h + Y_cf - g[1]
    tau[2] = Z_c + Z_h + Z_cf - g[2]
    tau[3] = K_c + K_h - g[3]
    tau[4] = M_c + M_h + M_cf - g[4]
    tau[5] = N_c + N_h + N_cf - g[5]
    return ucd, vcd, wcd


@njit
def nps_auv(t, x, u, xv, p, dx, y):
    """Block law of the NPS AUV II: x (17,), u (5,) commands, y = tau (6,) [N, N m]; dx (17,)."""
    ucd, vcd, wcd = generalised_force(p, x, y)
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += p[MINV + 6 * i + j] * y[j]
        dx[i] = s
    dx[0] += ucd
    dx[1] += vcd
    dx[2] += wcd
    eta_dot(x[6:12], x[0:6], dx[6:12])
    inv_ta = 1.0 / p[T_A]
    dlim, nlim = p[FIN_LIM], p[RPM_LIM]
    for i in range(4):
        dx[12 + i] = (saturate(u[i], -dlim, dlim) - x[12 + i]) * inv_ta
    dx[16] = (saturate(u[4], -nlim, nlim) - x[16]) * inv_ta
