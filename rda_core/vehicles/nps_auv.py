"""NPS AUV II: the 17-state coefficient model of Healey & Lienard (1993).

Source: A. J. Healey and D. Lienard, "Multivariable sliding mode control for
autonomous diving and steering of unmanned underwater vehicles", IEEE Journal
of Oceanic Engineering 18(3), 1993, Table I (coefficients) and eqs. (1)-(6)
(the six equations of motion), as restated in Fossen's MSS ``npsauv.m``
(2024), which the law
:func:`rda_core.laws.nps_auv.nps_auv` implements term by term (its parameter
vector, packed by :meth:`NPSAUV.parameters`, holds the coefficients, mass
properties, actuator time constant and limits, and the current).

States (17)
    ``u v w p q r`` body velocities [m/s, rad/s], ``x y z phi theta psi``
    NED position and zyx Euler angles [m, rad], then the actuator states
    ``delta_r delta_s delta_bp delta_bs`` (rudder, stern plane, port and
    starboard bow planes) [rad] and ``n`` the propeller speed [rpm].
Inputs (5)
    The commands of the actuator states: ``[delta_r_c, delta_s_c,
    delta_bp_c, delta_bs_c]`` [rad], limits +-20 deg, and ``n_c`` [rpm],
    limits +-1500 rpm.

Modelling choices (every one the equations leave open)
------------------------------------------------------
* Actuators: first-order lags ``delta' = (sat(delta_c) - delta) / T_a``
  with T_a = 0.1 s for the four fins and for the propeller.  The command is
  saturated (a drive cannot be asked for more than its rating), and the
  actuator *states* are saturated again before they enter the forces (as in
  MSS), so an initial state outside the limits is used at the limit.
* The propeller speed state ``n`` is in rpm (what the command and the limit
  are given in) and converted to rad/s, ``n * 2 pi / 60``, inside the
  propulsion terms.
* Propulsion (Healey & Lienard): ``prop = 0.012 n / u``,
  ``X_prop = C_d0 (|prop| prop - 1)``, ``C_t = 0.008 L^2 |prop| prop / 2``,
  ``eps = -1 + sign(n)/sign(u) (sqrt(C_t + 1) - 1) / (sqrt(C_t1 + 1) - 1)``.
  Every term in which ``prop`` or ``eps`` appears is multiplied by ``u`` or
  ``u^2``, so they are evaluated in the algebraically identical forms
  ``u^2 |prop| prop = sign(u) (0.012 n)|0.012 n|`` and
  ``u (sqrt(C_t + 1) - 1) / sign(u) = sqrt(u^2 + sign(u) C_t1 (0.012 n)|0.012 n|) - |u|``.
  For ``u > 0`` they equal the published expressions (with MSS's guards
  ``u + 1e-10`` they agree to ~1e-10 relative) but, unlike them, they stay
  finite and continuous as ``u -> 0+``: the vehicle can start from rest on
  its propeller.  ``sign(0)`` is taken as +1 and the square-root argument is
  clipped at 0 (reachable only for a reversed propeller, outside the
  model's validity).  The 1e-10 MSS adds to the denominator of ``eps`` is
  kept.  The model (as published) is meant for forward motion, ``u > 0``.
* Cross-flow drag: strip sum over 11 stations ``x = -L/2 ... L/2`` each of
  width ``dx = L/10`` (as MSS), block section H = B = 0.53 m,
  ``C_dy = 0.5``, ``C_dz = 0.6``; local velocities ``a = v_r + x r``,
  ``b = w_r - x q``; ``U_cf = sqrt(a^2 + b^2)``; strip forces
  ``F_y = -(rho/2) dx (C_dy H a^2 + C_dz B b^2) a / (U_cf + 1e-6)`` and
  likewise ``F_z`` with ``b``; moments ``N = x F_y`` and ``M = -x F_z``
  (derived from the strip force; one public implementation flips its sign).
* Inertia: ``M = M_RB + M_A``; M_RB about the body origin (the centre of
  buoyancy) with the given I_x ... I_xz used directly (the tensor holds
  ``-I_xy`` off the diagonal), M_A from the primed acceleration derivatives
  ``M_A = -r_3 T A' T`` with ``T = diag(1, 1, 1, L, L, L)``.  The Coriolis
  terms are the rigid-body terms written in the force expressions (Healey & Lienard 1993,
  eqs. 1-6); the model has no separate C_A (its velocity-product
  derivatives carry it).
* Restoring forces: Fossen's g(eta) for W, B, r_G = (0, 0, 0.061) m,
  r_B = 0; W = B = 53.4 kN, so only the 61 mm metacentric height acts.
* Ocean current (Fossen 2021, section 10.3): constant in NED; in the body frame
  ``nu_c = [R^T v_c, 0, 0, 0]``.  Every hydrodynamic and rigid-body term is
  evaluated at the relative velocity ``nu_r = nu - nu_c``, the equations give
  ``nu_r'``, and ``nu' = nu_r' + nu_c'`` with ``nu_c' = -omega x nu_c`` (for a
  horizontal current seen level this is ``[v_c r, -u_c r, 0, ...]``).
  For a constant irrotational current this is exact (Fossen 2021, property
  10.1: the rigid-body terms are the same in nu and nu_r).  The kinematics use
  the absolute velocity nu.
* Sign convention of the rudder: a positive ``delta_r`` gives a positive
  sway force (Y_dr > 0) and a negative yaw moment (N_dr < 0): the vehicle
  turns to port, ``r < 0``, psi decreasing.  Positive stern plane
  ``delta_s`` gives a negative (upward) Z force at the stern and a nose-down
  pitch moment (M_ds < 0).
"""

import math
from types import MappingProxyType

import numpy as np

from rda_core.environment import Current
from rda_core.errors import ConfigurationError
from rda_core.names import STATE_NAMES as _NU_ETA_NAMES
from rda_core.names import STATE_UNITS as _NU_ETA_UNITS
from rda_core.names import TAU_NAMES, TAU_UNITS
from rda_core.vehicles._immutable import Immutable
from rda_core.vehicles.schema import rigid_body_mass_matrix

STATE_NAMES = _NU_ETA_NAMES + ("delta_r", "delta_s", "delta_bp", "delta_bs", "n")
STATE_UNITS = _NU_ETA_UNITS + ("rad",) * 4 + ("rpm",)
INPUT_NAMES = ("delta_r_c", "delta_s_c", "delta_bp_c", "delta_bs_c", "n_c")
INPUT_UNITS = ("rad",) * 4 + ("rpm",)
#: the law's output: the right-hand side tau of M nu_r' = tau (see :meth:`NPSAUV.forces`)
OUTPUT_NAMES = tuple(f"{n}_net" for n in TAU_NAMES)
OUTPUT_UNITS = TAU_UNITS

RPM_TO_RAD_S = 2.0 * math.pi / 60.0

#: Healey & Lienard (1993) Table I, nondimensional (primed), SNAME signs.
COEFFICIENTS = MappingProxyType({k: v * 1e-3 for k, v in {
    # surge
    "X_pp": 7.0, "X_qq": -15.0, "X_rr": 4.0, "X_pr": 0.75, "X_udot": -7.6, "X_wq": -200.0,
    "X_vp": -3.0, "X_vr": 20.0, "X_qds": 25.0, "X_qdb2": -1.3, "X_rdr": -1.0, "X_vv": 53.0,
    "X_ww": 170.0, "X_vdr": 1.7, "X_wds": 46.0, "X_wdb2": 5.0, "X_dsds": -10.0, "X_drdr": -10.0,
    "X_qdsn": 2.0, "X_wdsn": 3.5, "X_dsdsn": -1.6,
    # sway
    "Y_pdot": 0.12, "Y_rdot": 1.2, "Y_pq": 4.0, "Y_qr": -6.5, "Y_vdot": -55.0, "Y_p": 3.0,
    "Y_r": 30.0, "Y_vq": 24.0, "Y_wp": 230.0, "Y_wr": -19.0, "Y_v": -100.0, "Y_vw": 68.0,
    "Y_dr": 27.0,
    # heave
    "Z_qdot": -6.8, "Z_pp": 0.13, "Z_pr": 6.7, "Z_rr": -7.4, "Z_wdot": -240.0, "Z_q": -140.0,
    "Z_vp": -48.0, "Z_vr": 45.0, "Z_w": -300.0, "Z_vv": -68.0, "Z_ds": -73.0, "Z_db2": -13.0,
    "Z_qn": -2.9, "Z_wn": -5.1, "Z_dsn": -10.0,
    # roll
    "K_pdot": -1.0, "K_rdot": -0.034, "K_pq": -0.069, "K_qr": 17.0, "K_vdot": 0.12, "K_p": -11.0,
    "K_r": -0.84, "K_vq": -5.1, "K_wp": -0.13, "K_wr": 14.0, "K_v": 3.1, "K_vw": -190.0,
    "K_db2": 0.0, "K_pn": -0.57, "K_prop": 0.0,
    # pitch
    "M_qdot": -17.0, "M_pp": 0.053, "M_pr": 5.0, "M_rr": 2.9, "M_wdot": -6.8, "M_uq": -68.0,
    "M_vp": 1.2, "M_vr": 17.0, "M_uw": 100.0, "M_vv": -26.0, "M_ds": -41.0, "M_db2": 3.5,
    "M_qn": -1.6, "M_wn": -2.9, "M_dsn": -5.2,
    # yaw
    "N_pdot": -0.034, "N_rdot": -3.4, "N_pq": -21.0, "N_qr": 2.7, "N_vdot": 1.2, "N_p": -0.84,
    "N_r": -16.0, "N_vq": -10.0, "N_wp": -17.0, "N_wr": 7.4, "N_v": -7.4, "N_vw": -27.0,
    "N_dr": -13.0, "N_prop": 0.0,
}.items()})


class NPSAUV(Immutable):
    """The NPS AUV II (Healey & Lienard 1993), 17 states, 5 commands.

    Parameters
    ----------
    actuator_time_constant : float, optional
        First-order time constant of fins and propeller [s], default 0.1.
    fin_limit_deg : float, optional
        Fin angle limit [deg], default 20.
    rpm_limit : float, optional
        Propeller speed limit [rpm], default 1500.
    cruise_speed : float, optional
        Surge speed of :meth:`default_state` and :attr:`default_scenario`
        [m/s], default 1.5.

    Attributes
    ----------
    M : ndarray (6, 6)
        ``M_RB + M_A`` [kg, kg m, kg m^2], symmetric positive-definite.
    M_RB, M_A : ndarray (6, 6)
    trim_rpm : float
        Propeller speed that holds ``cruise_speed`` in straight, level
        flight with the fins at zero [rpm] (found with
        :func:`scipy.optimize.brentq`; 1193.66 rpm at 1.5 m/s).

    Notes
    -----
    The module docstring lists every modelling choice; the equations are
    implemented once, in the law :func:`rda_core.laws.nps_auv.nps_auv`, whose
    output is the generalised force of :meth:`forces`.  Instances are
    immutable in use: :meth:`derivative` is a pure function of its arguments.
    """

    name = "NPS AUV II"
    description = ("Naval Postgraduate School AUV II, a 5.3 m, 5.4 t torpedo-shaped AUV with rudder, "
                   "stern plane, two bow planes and one propeller (Healey & Lienard 1993). "
                   "17 states including first-order fin and propeller actuators; currents act "
                   "through relative velocities.")
    provenance = {
        "source": ("A. J. Healey, D. Lienard, 'Multivariable sliding mode control for autonomous "
                   "diving and steering of unmanned underwater vehicles', IEEE J. Oceanic Eng. "
                   "18(3):327-339, 1993"),
        "table": "Table I (hydrodynamic coefficients, geometry and mass properties)",
        "equations": ("eqs. (1)-(6): surge, sway, heave, roll, pitch, yaw equations of motion; "
                      "propulsion terms X_prop and eps; cross-flow drag integrals"),
        "implementation": ("as restated in T. I. Fossen, MSS toolbox npsauv.m (2024 version) and "
                           "Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control (2021); "
                           "cross-flow pitch moment derived from the strip force"),
    }
    #: the block law (one definition of the dynamics; parameters: :meth:`parameters`)
    law = "rda_core.laws.nps_auv:nps_auv"
    state_names = STATE_NAMES
    state_units = STATE_UNITS
    input_names = INPUT_NAMES
    input_units = INPUT_UNITS
    output_names = OUTPUT_NAMES
    output_units = OUTPUT_UNITS
    #: the inputs are commands, not forces: no external-force port
    disturbance_port = False
    #: body DOFs the actuators act on: propeller -> u, rudder -> v, r; stern and bow planes -> w, q
    actuated_dofs = ("u", "v", "w", "q", "r")
    default_atol = (1e-6,) * 16 + (1e-3,)

    # geometry and mass properties (Healey & Lienard 1993, Table I)
    L = 5.3            #: length [m]
    g = 9.81           #: [m/s^2]
    rho = 1025.0       #: [kg/m^3]
    W = 53400.0        #: weight [N]
    B = 53400.0        #: buoyancy [N]
    r_G = (0.0, 0.0, 0.061)  #: centre of gravity [m]
    r_B = (0.0, 0.0, 0.0)    #: centre of buoyancy (body origin) [m]
    Ix, Iy, Iz = 2038.0, 13587.0, 13587.0      #: [kg m^2]
    Ixy = Iyz = Ixz = -13.58                    #: products of inertia [kg m^2]
    C_dy, C_dz = 0.5, 0.6                       #: cross-flow drag coefficients [-]
    H_section = B_section = 0.53                #: block section height and breadth [m]
    C_d0 = 0.00385                              #: propeller drag coefficient [-]

    def __init__(self, actuator_time_constant=0.1, fin_limit_deg=20.0, rpm_limit=1500.0,
                 cruise_speed=1.5):
        for label, value in (("actuator_time_constant", actuator_time_constant),
                             ("fin_limit_deg", fin_limit_deg), ("rpm_limit", rpm_limit),
                             ("cruise_speed", cruise_speed)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigurationError(f"{label} must be a positive number, got {value!r}")
        self.actuator_time_constant = float(actuator_time_constant)
        self.fin_limit = math.radians(fin_limit_deg)
        self.rpm_limit = float(rpm_limit)
        self.cruise_speed = float(cruise_speed)
        self.mass = self.W / self.g
        L, rho = self.L, self.rho
        self._r = tuple(rho * L ** k / 2.0 for k in range(6))  # r_k = rho L^k / 2
        I_o = np.array([[self.Ix, -self.Ixy, -self.Ixz],
                        [-self.Ixy, self.Iy, -self.Iyz],
                        [-self.Ixz, -self.Iyz, self.Iz]])
        # M_RB with I_o used directly about the origin (not shifted from CG)
        M_RB = rigid_body_mass_matrix(self.mass, self.r_G, np.zeros((3, 3)))
        M_RB[3:, 3:] = I_o
        c = COEFFICIENTS
        A = np.zeros((6, 6))
        A[0, 0] = c["X_udot"]
        A[1, [1, 3, 5]] = c["Y_vdot"], c["Y_pdot"], c["Y_rdot"]
        A[2, [2, 4]] = c["Z_wdot"], c["Z_qdot"]
        A[3, [1, 3, 5]] = c["K_vdot"], c["K_pdot"], c["K_rdot"]
        A[4, [2, 4]] = c["M_wdot"], c["M_qdot"]
        A[5, [1, 3, 5]] = c["N_vdot"], c["N_pdot"], c["N_rdot"]
        Tl = np.diag([1.0, 1.0, 1.0, L, L, L])
        M_A = -self._r[3] * Tl @ A @ Tl
        M = M_RB + M_A
        self.M_RB, self.M_A, self.M = M_RB, M_A, M
        self.Minv = np.linalg.inv(M)
        for arr in (self.M_RB, self.M_A, self.M, self.Minv):
            arr.setflags(write=False)
        self.input_limits = np.array([[-self.fin_limit, self.fin_limit]] * 4
                                     + [[-self.rpm_limit, self.rpm_limit]])
        self.input_limits.setflags(write=False)
        self._params = {}
        self.trim_rpm = self.trim_propeller_rpm(self.cruise_speed)
        self._frozen = True

    def __repr__(self):
        return f"<NPSAUV: 17 states, cruise {self.cruise_speed:g} m/s at {self.trim_rpm:.1f} rpm>"

    # ------------------------------------------------------------------ protocol
    def default_state(self):
        """Straight, level cruise at ``cruise_speed`` with the trim propeller speed (17,)."""
        x = np.zeros(17)
        x[0] = self.cruise_speed
        x[16] = self.trim_rpm
        return x

    @property
    def default_scenario(self):
        """Cruise for 60 s at ``cruise_speed``: fins at zero, propeller at the trim rpm.

        Returns
        -------
        dict
            ``t_final`` [s], ``inputs`` (5,) commands, ``x0`` (17,) initial
            state, ``description``.
        """
        return {"t_final": 60.0,
                "inputs": np.array([0.0, 0.0, 0.0, 0.0, self.trim_rpm]),
                "x0": self.default_state(),
                "description": (f"straight and level cruise at {self.cruise_speed:g} m/s: fins at 0, "
                                f"propeller at the trim speed {self.trim_rpm:.1f} rpm")}

    def default_actuators(self):
        """None: fin and propeller dynamics are states of the model itself."""
        return None

    def derivative(self, t, x, u, current=None):
        """State derivative (17,) for commands ``u`` (5,) [rad, rad, rad, rad, rpm].

        The reference evaluation of the law :func:`rda_core.laws.nps_auv.nps_auv`
        (compiled; one call from Python costs a few microseconds).

        Parameters
        ----------
        t : float
            Time [s] (unused: the model is time-invariant).
        x : array_like (17,)
        u : array_like (5,)
        current : Current, optional
            Constant NED ocean current.

        Returns
        -------
        ndarray (17,)
            NaN in the Euler-angle rates at theta = +-90 deg (singular attitude).
        """
        return self._evaluate(t, x, u, current)[0]

    # ------------------------------------------------------------------ block protocol
    def parameters(self, current=None):
        """The law's parameter vector (157,) (layout: :mod:`rda_core.laws.nps_auv`).

        Parameters
        ----------
        current : Current, optional
            Constant NED ocean current (its ``v_ned`` [m/s] is packed).

        Returns
        -------
        ndarray (157,) float64
            Read-only (the instance keeps one per current).
        """
        return self._parameters(current)

    def _parameters(self, current):
        if current is not None and not isinstance(current, Current):
            raise ConfigurationError(f"current must be an rda_core.Current, got {type(current).__name__}")
        key = (0.0, 0.0, 0.0) if current is None or current.is_zero else tuple(map(float, current.v_ned))
        p = self._params.get(key)
        if p is None:
            from rda_core.laws import nps_auv as law
            p = np.concatenate([
                [COEFFICIENTS[k] for k in law.COEFFICIENT_NAMES],
                [self.L, self.rho, self.mass, self.W, self.B], self.r_G, self.r_B,
                [self.Ix, self.Iy, self.Iz, self.Ixy, self.Iyz, self.Ixz,
                 self.C_dy, self.C_dz, self.H_section, self.B_section, self.C_d0,
                 self.actuator_time_constant, self.fin_limit, self.rpm_limit], key,
                self.Minv.ravel()]).astype(float)
            assert p.shape == (law.PARAMETER_COUNT,)
            p.setflags(write=False)
            self._params[key] = p
        return p

    def _evaluate(self, t, x, u, current=None, cached=False):
        """(dx (17,), tau (6,)) from one evaluation of the compiled law.

        ``cached``: through the batched evaluator :func:`rda_core.jit.block_batch`
        with one row, whose compiled code numba caches on disk (about 0.2 s to
        load in a new process, against seconds to compile the law itself; each
        call costs more).  Used by the constructor's trim.
        """
        from rda_core import jit
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float).ravel()
        if x.shape != (17,) or u.shape != (5,):
            raise ConfigurationError(f"NPS AUV II takes 17 states and 5 commands, got shapes {x.shape} and {u.shape}")
        p = self._parameters(current)
        if cached:
            dx, y = np.empty((1, 17)), np.empty((1, 6))
            jit.block_batch(self.law)(float(t), x[None], u[None], x[None], p[None], dx, y)
            return dx[0], y[0]
        dx, y = np.empty(17), np.empty(6)
        jit.law_function(self.law)(float(t), x, u, x, p, dx, y)
        return dx, y

    def forces(self, x, current=None):
        """Right-hand side ``tau = tau_c + tau_h + tau_cf - g(eta)`` of ``M nu_r' = tau`` (6,).

        The law's output signal (the commands do not enter tau: the fins and
        the propeller act through their states).

        Parameters
        ----------
        x : array_like (17,)
        current : Current, optional

        Returns
        -------
        ndarray (6,)  [N, N, N, N m, N m, N m]
        """
        return self._evaluate(0.0, x, np.zeros(5), current)[1]

    def trim_propeller_rpm(self, speed):
        """Propeller speed [rpm] that holds surge ``speed`` [m/s] straight and level, fins at 0.

        Solves ``u' = 0`` (u' from the law) with :func:`scipy.optimize.brentq`
        on [0, rpm_limit].  (Analytically ``prop = 1``, i.e.
        ``n = speed / 0.012`` rad/s: 1193.66 rpm at 1.5 m/s.)

        Raises
        ------
        ValueError
            If ``speed`` is not reachable within the rpm limit (1.885 m/s at
            1500 rpm).
        """
        x = np.zeros(17)
        x[0] = speed
        zero_cmd = np.zeros(5)

        def udot(n_rpm):
            x[16] = n_rpm
            return float(self._evaluate(0.0, x, zero_cmd, cached=True)[0][0])

        if not udot(0.0) < 0.0 < udot(self.rpm_limit):
            raise ConfigurationError(f"no propeller speed within +-{self.rpm_limit:g} rpm holds {speed:g} m/s "
                             f"(the limit gives {self.rpm_limit * RPM_TO_RAD_S * 0.012:.4g} m/s)")
        from scipy.optimize import brentq  # deferred: scipy.optimize costs ~0.3 s to import
        return brentq(udot, 0.0, self.rpm_limit, xtol=1e-10, rtol=1e-14)


__all__ = ["NPSAUV", "COEFFICIENTS", "STATE_NAMES", "STATE_UNITS", "INPUT_NAMES", "INPUT_UNITS", "OUTPUT_NAMES",
           "OUTPUT_UNITS"]
