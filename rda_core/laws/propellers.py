"""Propeller thruster laws (actuator blocks) and the thruster-controller law (drive block).

Units: shaft speed ``n`` in rev/s (the propeller convention of K_T, K_Q and
of the references of Sorensen, Smogeli & Ruth), ``omega = 2 pi n`` [rad/s]
in the mechanical and electrical equations; motor constants in SI
(K_t [N m/A], K_b [V s/rad]; K_t = K_b for an ideal motor); currents [A],
voltages [V], torques [N m], thrust [N].

Each thruster block has ``n`` identical thrusters; per thruster it has its
own command limits and its *axis* ``a_i = T[:, i] / |T[0:3, i]|`` (the
vehicle's thruster-matrix column): the flow speed along the thruster's axis
at the propeller is ``a_i . nu`` (the translation ``d . v`` plus the
rotation ``d . (omega x r) = omega . (r x d)``, which the K, M, N rows of T
hold).  The ambient (advance) flow is ``u_a = (1 - w) a_i . nu`` with the
wake fraction ``w``: a coupling to the vehicle's states ``xv``.

Common parameter header (every law of this module, packed by
:mod:`rda_core.thrusters.propellers`)::

    [n, mode, m, K, s_lo, s_hi, c (m), table (K), lo (n), hi (n), c_lo, c_hi, axes (6 n), constants...]

``mode`` 0: the input is the physical command (voltage [V], torque [N m]
or shaft speed [rev/s]), clipped to ``[lo_i, hi_i]``.  ``mode`` 1: the
input is a normalised command ``V`` (an ESC's, e.g. the T200's), clipped to
``[lo_i, hi_i]``; the thruster's published static curve
``F(V) = sum c_j V^j`` (m coefficients) is turned into the physical command
by ``sigma = sign(F) sqrt(|F|)`` (proportional to the steady shaft speed)
and a uniform table ``c(sigma)`` of K points on ``[s_lo, s_hi]``, built by
the class from this same law's steady state: the steady thrust then is
``F(V)``.  ``[c_lo, c_hi]`` are the physical command limits (the supply
voltage, the torque rating, the speed rating), applied in both modes.

Constants after the header, per law:

``ambient_flow`` ``[R, L, K_t, K_b, J, K_f, i_max, P_max, w, T_nn, T_nu, Q_nn, Q_nu]``
``axial_flow``   ``[R, L, K_t, K_b, J, K_f, i_max, P_max, w, rho, A_b, r, theta_p, C_L, C_D, m_f, d_f0, d_f]``
``shaft_one``    ``[alpha, beta, C_t, C_q, P_max]`` (input: motor torque)
``advance_ratio`` ``[w, rho, D, h, A_T (h), B_T (h), A_Q (h), B_Q (h)]`` (input: shaft speed)
``motor_lag``    ``[tau_m, K_m, K_T, K_Q]`` (input: voltage)

States per thruster (contiguous): ``ambient_flow`` (i, n); ``axial_flow``
(i, n, u_p); ``shaft_one`` (n); ``advance_ratio`` none; ``motor_lag`` (n).
Outputs: the thrust per thruster [N].  Each law has a ``*_signals`` twin
with the same arguments whose ``y`` holds, per thruster, the row
:data:`SIGNALS` (it calls the same per-thruster function: one equation).

Drive law ``thruster_control`` (layout documented there).
"""

import math

from numba import njit

TWO_PI = 2.0 * math.pi
#: the per-thruster signals of the ``*_signals`` laws, in order
SIGNALS = ("T", "Q", "n", "i", "V", "P_el", "P_shaft", "sat")
NSIG = 8


@njit
def sat(value, lo, hi):
    """value clipped to [lo, hi]."""
    return lo if value < lo else hi if value > hi else value


@njit
def layout(p):
    """Offsets of the common header: (n, o_curve, o_table, o_lo, o_hi, o_phys, o_axis, o_const)."""
    n, m, k = int(p[0]), int(p[2]), int(p[3])
    o_curve = 6
    o_tab = o_curve + m
    o_lo = o_tab + k
    o_hi = o_lo + n
    o_phys = o_hi + n
    o_axis = o_phys + 2
    return n, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, o_axis + 6 * n


@njit
def command(p, i, u_i):
    """Physical command of thruster ``i`` and whether its input was clipped: (c, clipped)."""
    n, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, o_const = layout(p)
    lo, hi = p[o_lo + i], p[o_hi + i]
    v = sat(u_i, lo, hi)
    clipped = v != u_i
    if int(p[1]) == 0:
        return v, clipped
    m, k = int(p[2]), int(p[3])
    f = 0.0
    for j in range(m - 1, -1, -1):
        f = f * v + p[o_curve + j]
    s = math.sqrt(abs(f))
    if f < 0.0:
        s = -s
    s_lo, s_hi = p[4], p[5]
    z = (sat(s, s_lo, s_hi) - s_lo) / (s_hi - s_lo) * (k - 1)
    j = int(z)
    if j >= k - 1:
        j = k - 2
    frac = z - j
    return p[o_tab + j] * (1.0 - frac) + p[o_tab + j + 1] * frac, clipped


@njit
def axis_speed(p, i, xv):
    """Flow speed along thruster i's axis at the propeller, ``a_i . nu`` [m/s]."""
    n, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, o_const = layout(p)
    acc = 0.0
    for j in range(6):
        acc += p[o_axis + 6 * i + j] * xv[j]
    return acc


@njit
def motor(v_cmd, cur, n, c_lo, c_hi, R, L, kt, kb, i_max, p_max):
    """Armature circuit with the drive's limits: (di/dt, applied voltage, limited).

    ``L di/dt = V - R i - K_b omega``.  Limits: the supply ``[c_lo, c_hi]``;
    the current ``i_max`` and the shaft power ``P_max`` by a current-limiting
    drive, modelled as the voltage band ``K_b omega -+ R i_lim`` that keeps
    the quasi-steady current within ``i_lim = min(i_max, P_max/(K_t |omega|))``
    (so the motor torque ``K_t i`` stays within ``K_t i_max`` and the shaft
    power within ``P_max``).
    """
    omega = TWO_PI * n
    i_lim = i_max
    aw = abs(omega)
    if kt * aw * i_lim > p_max:
        i_lim = p_max / (kt * aw)
    v = sat(v_cmd, c_lo, c_hi)
    v = sat(v, kb * omega - R * i_lim, kb * omega + R * i_lim)
    v = sat(v, c_lo, c_hi)
    return (v - R * cur - kb * omega) / L, v, v != v_cmd


# ---------------------------------------------------------------------- ambient flow (Fossen & Blanke 2000)
@njit
def ambient_one(i, x, u, xv, p):
    """Thruster i of ``ambient_flow``: (di, dn, T, Q, n, cur, V, P_el, P_shaft, sat)."""
    n_, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, c = layout(p)
    R, L, kt, kb, J, kf, i_max, p_max = p[c], p[c + 1], p[c + 2], p[c + 3], p[c + 4], p[c + 5], p[c + 6], p[c + 7]
    w, t_nn, t_nu, q_nn, q_nu = p[c + 8], p[c + 9], p[c + 10], p[c + 11], p[c + 12]
    cur, n = x[2 * i], x[2 * i + 1]
    vc, clipped = command(p, i, u[i])
    di, v, limited = motor(vc, cur, n, p[o_phys], p[o_phys + 1], R, L, kt, kb, i_max, p_max)
    ua = (1.0 - w) * axis_speed(p, i, xv)
    an = abs(n)
    thrust = t_nn * an * n - t_nu * an * ua
    torque = q_nn * an * n - q_nu * an * ua
    omega = TWO_PI * n
    dn = (kt * cur - kf * omega - torque) / (TWO_PI * J)
    return di, dn, thrust, torque, n, cur, v, v * cur, torque * omega, 1.0 if (clipped or limited) else 0.0


@njit
def ambient_flow(t, x, u, xv, p, dx, y):
    """Block law ``ambient_flow``: x = (i, n) per thruster, u = commands, y = thrust [N]."""
    for i in range(int(p[0])):
        r = ambient_one(i, x, u, xv, p)
        dx[2 * i], dx[2 * i + 1] = r[0], r[1]
        y[i] = r[2]


@njit
def ambient_flow_signals(t, x, u, xv, p, dx, y):
    """``ambient_flow`` with y = :data:`SIGNALS` per thruster."""
    for i in range(int(p[0])):
        r = ambient_one(i, x, u, xv, p)
        dx[2 * i], dx[2 * i + 1] = r[0], r[1]
        for j in range(NSIG):
            y[NSIG * i + j] = r[2 + j]


# ---------------------------------------------------------------------- axial flow (Healey et al. 1995)
@njit
def blade(rho, area, r07, theta_p, c_l, c_d, n, up):
    """Thrust and shaft torque of one blade element at 0.7 R: (T, Q).

    Inflow angle ``beta = atan2(u_p, 0.7 R omega)``, relative speed
    ``V_r^2 = u_p^2 + (0.7 R omega)^2``, angle of attack ``alpha = theta_p - beta``;
    ``L = rho/2 A V_r^2 C_L sin(2 alpha)``, ``D = rho/2 A V_r^2 C_D (1 - cos(2 alpha))``;
    ``T = L cos beta - D sin beta``, ``Q = 0.7 R (L sin beta + D cos beta)``.
    Valid in all four quadrants (a symmetric blade section) and continuous
    through n = 0 and u_p = 0 (V_r = 0 gives zero forces).
    """
    vt = r07 * TWO_PI * n
    beta = math.atan2(up, vt)
    q = 0.5 * rho * area * (up * up + vt * vt)
    alpha = theta_p - beta
    lift = q * c_l * math.sin(2.0 * alpha)
    drag = q * c_d * (1.0 - math.cos(2.0 * alpha))
    cb, sb = math.cos(beta), math.sin(beta)
    return lift * cb - drag * sb, r07 * (lift * sb + drag * cb)


@njit
def axial_one(i, x, u, xv, p):
    """Thruster i of ``axial_flow``: (di, dn, dup, T, Q, n, cur, V, P_el, P_shaft, sat)."""
    n_, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, c = layout(p)
    R, L, kt, kb, J, kf, i_max, p_max = p[c], p[c + 1], p[c + 2], p[c + 3], p[c + 4], p[c + 5], p[c + 6], p[c + 7]
    w, rho, area, r07, theta_p = p[c + 8], p[c + 9], p[c + 10], p[c + 11], p[c + 12]
    c_l, c_d, m_f, d_f0, d_f = p[c + 13], p[c + 14], p[c + 15], p[c + 16], p[c + 17]
    cur, n, up = x[3 * i], x[3 * i + 1], x[3 * i + 2]
    vc, clipped = command(p, i, u[i])
    di, v, limited = motor(vc, cur, n, p[o_phys], p[o_phys + 1], R, L, kt, kb, i_max, p_max)
    ua = (1.0 - w) * axis_speed(p, i, xv)
    thrust, torque = blade(rho, area, r07, theta_p, c_l, c_d, n, up)
    omega = TWO_PI * n
    dn = (kt * cur - kf * omega - torque) / (TWO_PI * J)
    dup = (thrust - d_f0 * up - d_f * abs(up) * (up - ua)) / m_f
    return (di, dn, dup, thrust, torque, n, cur, v, v * cur, torque * omega,
            1.0 if (clipped or limited) else 0.0)


@njit
def axial_flow(t, x, u, xv, p, dx, y):
    """Block law ``axial_flow``: x = (i, n, u_p) per thruster, u = commands, y = thrust [N]."""
    for i in range(int(p[0])):
        r = axial_one(i, x, u, xv, p)
        dx[3 * i], dx[3 * i + 1], dx[3 * i + 2] = r[0], r[1], r[2]
        y[i] = r[3]


@njit
def axial_flow_signals(t, x, u, xv, p, dx, y):
    """``axial_flow`` with y = :data:`SIGNALS` per thruster."""
    for i in range(int(p[0])):
        r = axial_one(i, x, u, xv, p)
        dx[3 * i], dx[3 * i + 1], dx[3 * i + 2] = r[0], r[1], r[2]
        for j in range(NSIG):
            y[NSIG * i + j] = r[3 + j]


# ---------------------------------------------------------------------- shaft, one state (Yoerger et al. 1990)
@njit
def shaft_one_one(i, x, u, xv, p):
    """Thruster i of ``shaft_one``: (dn, T, Q, n, 0, Q_m, P_el, P_shaft, sat); V column holds Q_m."""
    n_, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, c = layout(p)
    alpha, beta, c_t, c_q, p_max = p[c], p[c + 1], p[c + 2], p[c + 3], p[c + 4]
    n = x[i]
    qc, clipped = command(p, i, u[i])
    qm = sat(qc, p[o_phys], p[o_phys + 1])
    omega = TWO_PI * n
    if abs(qm * omega) > p_max:
        qm = p_max / abs(omega) if qm > 0 else -p_max / abs(omega)
    an = abs(n)
    dn = beta * qm - alpha * n * an
    return (dn, c_t * n * an, c_q * n * an, n, 0.0, qm, qm * omega, c_q * n * an * omega,
            1.0 if (clipped or qm != qc) else 0.0)


@njit
def shaft_one(t, x, u, xv, p, dx, y):
    """Block law ``shaft`` (one state): x = n per thruster, u = motor torque [N m], y = thrust [N]."""
    for i in range(int(p[0])):
        r = shaft_one_one(i, x, u, xv, p)
        dx[i] = r[0]
        y[i] = r[1]


@njit
def shaft_one_signals(t, x, u, xv, p, dx, y):
    """``shaft_one`` with y = :data:`SIGNALS` per thruster (``V`` holds the applied torque)."""
    for i in range(int(p[0])):
        r = shaft_one_one(i, x, u, xv, p)
        dx[i] = r[0]
        for j in range(NSIG):
            y[NSIG * i + j] = r[1 + j]


# ---------------------------------------------------------------------- advance ratio, four quadrants
@njit
def four_quadrant(p, c0, h, beta):
    """C_T*(beta), C_Q*(beta) from their Fourier coefficients (h harmonics from k = 0)."""
    ct = 0.0
    cq = 0.0
    for k in range(h):
        ck, sk = math.cos(k * beta), math.sin(k * beta)
        ct += p[c0 + k] * ck + p[c0 + h + k] * sk
        cq += p[c0 + 2 * h + k] * ck + p[c0 + 3 * h + k] * sk
    return ct, cq


@njit
def advance_one(i, x, u, xv, p):
    """Thruster i of ``advance_ratio``: (T, Q, n, 0, n_c, 0, P_shaft, P_shaft, sat).

    ``beta = atan2(u_a, 0.7 pi n D)``, ``V_r^2 = u_a^2 + (0.7 pi n D)^2``,
    ``T = rho/2 V_r^2 (pi/4) D^2 C_T*(beta)``, ``Q = rho/2 V_r^2 (pi/4) D^3 C_Q*(beta)``:
    for n > 0 this is ``T = rho D^4 K_T(J) n|n|`` with
    ``K_T(J) = (pi/8) (J^2 + 0.49 pi^2) C_T*(beta)``, ``J = u_a/(n D)``, written without
    dividing by n (continuous through n = 0 and u_a = 0).
    """
    n_, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, c = layout(p)
    w, rho, d, h = p[c], p[c + 1], p[c + 2], int(p[c + 3])
    nc, clipped = command(p, i, u[i])
    n = sat(nc, p[o_phys], p[o_phys + 1])
    ua = (1.0 - w) * axis_speed(p, i, xv)
    vt = 0.7 * math.pi * n * d
    beta = math.atan2(ua, vt)
    ct, cq = four_quadrant(p, c + 4, h, beta)
    q = 0.5 * rho * (ua * ua + vt * vt) * 0.25 * math.pi * d * d
    thrust, torque = q * ct, q * d * cq
    ps = torque * TWO_PI * n
    return thrust, torque, n, 0.0, n, ps, ps, 1.0 if (clipped or n != nc) else 0.0


@njit
def advance_ratio(t, x, u, xv, p, dx, y):
    """Block law ``advance_ratio`` (no states): u = shaft speed [rev/s], y = thrust [N]."""
    for i in range(int(p[0])):
        y[i] = advance_one(i, x, u, xv, p)[0]


@njit
def advance_ratio_signals(t, x, u, xv, p, dx, y):
    """``advance_ratio`` with y = :data:`SIGNALS` per thruster."""
    for i in range(int(p[0])):
        r = advance_one(i, x, u, xv, p)
        for j in range(NSIG):
            y[NSIG * i + j] = r[j]


# ---------------------------------------------------------------------- motor lag
@njit
def motor_lag_one(i, x, u, xv, p):
    """Thruster i of ``motor_lag``: (dn, T, Q, n, 0, V, 0, P_shaft, sat)."""
    n_, o_curve, o_tab, o_lo, o_hi, o_phys, o_axis, c = layout(p)
    tau_m, k_m, k_t, k_q = p[c], p[c + 1], p[c + 2], p[c + 3]
    n = x[i]
    vc, clipped = command(p, i, u[i])
    v = sat(vc, p[o_phys], p[o_phys + 1])
    an = abs(n)
    q = k_q * n * an
    return ((k_m * v - n) / tau_m, k_t * n * an, q, n, 0.0, v, 0.0, q * TWO_PI * n,
            1.0 if (clipped or v != vc) else 0.0)


@njit
def motor_lag(t, x, u, xv, p, dx, y):
    """Block law ``motor_lag``: x = n per thruster, u = voltage [V], y = thrust [N]."""
    for i in range(int(p[0])):
        r = motor_lag_one(i, x, u, xv, p)
        dx[i] = r[0]
        y[i] = r[1]


@njit
def motor_lag_signals(t, x, u, xv, p, dx, y):
    """``motor_lag`` with y = :data:`SIGNALS` per thruster."""
    for i in range(int(p[0])):
        r = motor_lag_one(i, x, u, xv, p)
        dx[i] = r[0]
        for j in range(NSIG):
            y[NSIG * i + j] = r[1 + j]


# ---------------------------------------------------------------------- thruster control (drive block)
#: drive parameter vector ``[n, mode, kind, stride, i_idx, n_idx, a_n, c_q, c_p, Kp, Ki, Q_max, P_max,
#: n_min, k, pitch, eps, r, R, K_t, K_b, K_f, K_ci, K_m, friction, T_lin]``
@njit
def control_one(i, x, u, xv, p):
    """Thruster i of ``thruster_control``: (dxi, command, Q_c, n_r, Q_r, P_r, alpha).

    References from the thrust demand T_r (Sorensen, Smogeli & Ruth):
    ``n_r = sign(T_r) sqrt(|T_r| / (rho D^4 K_T0))`` (``a_n = rho D^4 K_T0``),
    ``Q_r = (K_Q0 D / K_T0) T_r`` (``c_q``), ``P_r = c_p |T_r|^(3/2)`` with
    ``c_p = 2 pi K_Q0 / (sqrt(rho) D K_T0^(3/2))``.  Below ``|T_r| < T_lin`` the speed
    reference is linear, ``n_r = T_r / sqrt(a_n T_lin)`` (same value at T_lin): the square
    root's infinite slope at T_r = 0 would make the loop infinitely stiff around zero demand.

    ``mode`` 0 shaft speed: ``Q_c = Q_r + Kp (n_r - n) + Ki xi``, ``xi' = n_r - n``
    (integration stops while Q_c is clipped and the error drives it further;
    ``Q_r`` is the feed-forward); 1 torque: ``Q_c = Q_r``; 2 power:
    ``Q_c = sign(T_r) P_r / (2 pi max(|n|, n_min))`` (guard: never divides by
    zero); 3 combined: ``Q_c = alpha Q_r + (1 - alpha) Q_cp``,
    ``alpha = exp(-k |pitch n / eps|^r)``.  ``friction`` 1 adds ``K_f omega``.
    Saturation: ``|Q_c| <= Q_max`` and ``|Q_c 2 pi n| <= P_max``.

    ``kind`` (the thruster model's input): 0 voltage through a current loop,
    ``V = R i_c + K_b omega + K_ci (i_c - i)``, ``i_c = Q_c / K_t``; 1 torque
    ``Q_c``; 2 shaft speed ``n_r`` (no shaft dynamics: the speed is the command);
    3 voltage of a motor lag, ``V = n_r / K_m + Kp e + Ki xi`` (its PI in volts);
    4 thrust (a first-order thruster): ``T_r``.
    """
    mode, kind, stride, i_idx, n_idx = int(p[1]), int(p[2]), int(p[3]), int(p[4]), int(p[5])
    a_n, c_q, c_p, kp, ki, q_max, p_max, n_min = p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13]
    k, pitch, eps, r = p[14], p[15], p[16], p[17]
    R, kt, kb, kf, kci, km, fric = p[18], p[19], p[20], p[21], p[22], p[23], p[24]
    tr = u[i]
    n = xv[stride * i + n_idx] if n_idx >= 0 else 0.0
    cur = xv[stride * i + i_idx] if i_idx >= 0 else 0.0
    t_lin = p[25]
    if abs(tr) < t_lin:
        nr = tr / math.sqrt(a_n * t_lin)
    else:
        nr = math.sqrt(abs(tr) / a_n)
        if tr < 0.0:
            nr = -nr
    qr = c_q * tr
    pr = c_p * abs(tr) ** 1.5
    an = abs(n)
    alpha = math.exp(-k * (abs(pitch * n / eps)) ** r)
    omega = TWO_PI * n
    e = nr - n
    dxi = 0.0
    if kind == 4:
        return 0.0, tr, 0.0, nr, qr, pr, alpha
    if kind == 2:
        return 0.0, nr, 0.0, nr, qr, pr, alpha
    xi = x[i] if mode == 0 else 0.0
    if kind == 3:
        v = nr / km + kp * e + ki * xi
        return e, v, 0.0, nr, qr, pr, alpha
    qcp = pr / (TWO_PI * max(an, n_min))
    if tr < 0.0:
        qcp = -qcp
    if mode == 0:
        qc = qr + kp * e + ki * xi
    elif mode == 1:
        qc = qr
    elif mode == 2:
        qc = qcp
    else:
        qc = alpha * qr + (1.0 - alpha) * qcp
    if fric > 0.0:
        qc += kf * omega
    q_lim = q_max
    if q_lim * TWO_PI * an > p_max:
        q_lim = p_max / (TWO_PI * an)
    qs = sat(qc, -q_lim, q_lim)
    if mode == 0:
        dxi = 0.0 if (qs != qc and e * (qc - qs) > 0.0) else e
    if kind == 1:
        return dxi, qs, qs, nr, qr, pr, alpha
    ic = qs / kt
    return dxi, R * ic + kb * omega + kci * (ic - cur), qs, nr, qr, pr, alpha


@njit
def thruster_control(t, x, u, xv, p, dx, y):
    """Drive law: u = thrust demands T_r [N], xv = the thrusters' states, y = the thrusters' commands."""
    mode = int(p[1])
    for i in range(int(p[0])):
        res = control_one(i, x, u, xv, p)
        if mode == 0 and int(p[2]) != 2 and int(p[2]) != 4:
            dx[i] = res[0]
        y[i] = res[1]


@njit
def thruster_control_signals(t, x, u, xv, p, dx, y):
    """``thruster_control`` with y = (command, Q_c, n_r, Q_r, P_r, alpha) per thruster."""
    mode = int(p[1])
    for i in range(int(p[0])):
        res = control_one(i, x, u, xv, p)
        if mode == 0 and int(p[2]) != 2 and int(p[2]) != 4:
            dx[i] = res[0]
        for j in range(6):
            y[6 * i + j] = res[1 + j]
