"""Thruster controllers (drive blocks): from the thrust demand T_r [N] to a thruster model's commands.

Sorensen, Smogeli & Ruth (fixed-pitch propellers; Smogeli's combined
power/torque control).  References from the thrust demand::

    n_r = sign(T_r) sqrt(|T_r| / (rho D^4 K_T0))      (linear below |T_r| < T_lin)
    Q_r = (K_Q0 D / K_T0) T_r
    P_r = 2 pi K_Q0 |T_r|^(3/2) / (sqrt(rho) D K_T0^(3/2))

Controllers (``rda.thrusters.controller(name, thrusters=th, **params)``):

``shaft_speed``  PI on the shaft speed with the torque feed-forward Q_r:
                 ``Q_c = Q_r + Kp (n_r - n) + Ki int(n_r - n)`` (conditional
                 integration while the torque or power limit holds it);
``torque``       ``Q_c = Q_r``;
``power``        ``Q_c = P_r / (2 pi |n|)``, guarded below ``n_min``
                 (``max(|n|, n_min)``: it never divides by zero);
``combined``     ``Q_c = alpha(n) Q_r + (1 - alpha(n)) Q_cp``,
                 ``alpha(n) = exp(-k |p n / eps|^r)`` (torque control at low
                 speed, power control at high speed).

Friction compensation ``K_f omega`` is added (``friction=True``), then the
torque is saturated at ``Q_max`` and at the power ``P_max``
(``|Q_c| <= P_max / (2 pi |n|)``).  The torque becomes the thruster model's
command: a voltage through a current loop
``V = R i_c + K_b omega + K_ci (i_c - i)``, ``i_c = Q_c / K_t`` (models with
a current state), the torque itself (one-state shaft), the shaft-speed
reference n_r (``advance_ratio``), ``V = n_r / K_m`` plus the PI in volts
(``motor_lag``: shaft-speed control only), or the thrust demand
(``first_order``).  K_T0 and K_Q0 are the thruster model's bollard
coefficients (:meth:`PropellerThrusters.nominal`).

The block declares ``input_limits`` (the thrust demand range: the model's
steady bollard thrust at its command limits) and ``gain = 1.0``, so the
vehicle controllers' allocation sends force demands to it 1:1
(:class:`rda_core.control._base.CommandMap`); ``output_names`` are the
thruster model's input names.
"""

import math

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.names import short_names

MODES = ("shaft_speed", "torque", "power", "combined")


#: options that must be finite and >= 0, and those that must be > 0 (P_max and Q_max may be inf)
NONNEGATIVE = ("Kp", "Ki", "k", "r", "K_ci", "T_lin")
POSITIVE = ("Q_max", "P_max", "n_min", "eps", "p")


def check_option(name, value):
    """Refuse an out-of-range numeric option of :class:`ThrusterController` (ConfigurationError naming it)."""
    v = float(value)
    if name in NONNEGATIVE and not (math.isfinite(v) and v >= 0):
        raise ConfigurationError(f"{name} must be finite and >= 0, got {value}")
    if name in POSITIVE and (not v > 0 or math.isnan(v)):
        raise ConfigurationError(f"{name} must be > 0, got {value}")


class ThrusterController:
    """A thruster controller bound to a thruster model (a drive block of :mod:`rda_core.model`).

    Parameters
    ----------
    mode : {"shaft_speed", "torque", "power", "combined"}
    thrusters : PropellerThrusters
        The thruster model it drives (physical commands, not a thrust curve).
    Kp, Ki : float
        Shaft-speed PI gains [N m/(rev/s)], [N m/rev] (motor lag: V/(rev/s), V/rev).
        Default: from the shaft inertia (``Kp = 2 pi J / 0.02 s``, ``Ki = Kp / 0.1 s``).
    Q_max : float
        Torque limit [N m]; default the motor's ``K_t i_max``.
    P_max : float
        Power limit [W]; default the model's.
    n_min : float
        Guard of the power controller [rev/s]; default 2 % of the rated speed.
    k, p, eps, r : float
        The combined controller's ``alpha(n) = exp(-k |p n / eps|^r)``;
        default k = 1, p = 1, eps = 20 % of the rated speed, r = 4.
    K_ci : float
        Current-loop gain [V/A]; default ``5 R``.
    friction : bool
        Add the friction torque ``K_f omega``.
    T_lin : float
        Below this thrust demand [N] the speed reference is linear in T_r
        (the square root has an infinite slope at 0); default 1 % of the
        rated thrust; 0 for the pure square root.
    """

    law = "rda_core.laws.propellers:thruster_control"
    signals_law = "rda_core.laws.propellers:thruster_control_signals"
    #: Python-side CommandMap: thrust demands are the commands
    gain = 1.0

    def __init__(self, mode, thrusters, Kp=None, Ki=None, Q_max=None, P_max=None, n_min=None, k=1.0, p=1.0,
                 eps=None, r=4.0, K_ci=None, friction=True, T_lin=None):
        if mode not in MODES:
            raise ConfigurationError(f"unknown thruster controller {mode!r}; choose from {', '.join(MODES)}")
        if getattr(thrusters, "thrust_curve", None) is not None:
            raise ConfigurationError("a thruster controller drives physical commands: build the thrusters with "
                                     "command='physical' (default_for(..., command='physical'))")
        kind, stride, i_idx, n_idx, R, kt, kb, kf, km = thrusters.drive_interface()
        if mode != "shaft_speed" and kind == 3:
            raise ConfigurationError(f"{mode!r} control needs a motor torque: the motor_lag model has none; "
                                     "use 'shaft_speed'")
        if kind == 0 and i_idx < 0:
            raise ConfigurationError("voltage drive needs a current state")
        self.mode, self.thrusters = mode, thrusters
        #: the constructor's keyword arguments (to build the same controller for other thrusters)
        self.options = dict(Kp=Kp, Ki=Ki, Q_max=Q_max, P_max=P_max, n_min=n_min, k=k, p=p, eps=eps, r=r, K_ci=K_ci,
                            friction=friction, T_lin=T_lin)
        rho, D, kt0, kq0 = thrusters.nominal()
        if not (kt0 > 0 and kq0 > 0):
            raise ConfigurationError(f"the thrusters' bollard coefficients must be > 0 (K_T0 {kt0}, K_Q0 {kq0})")
        self.rho, self.D, self.K_T0, self.K_Q0 = rho, D, kt0, kq0
        lo, hi = thrusters.thrust_range()
        self.thrust_range = (lo, hi)
        n = len(thrusters.names)
        n_rated = math.sqrt(max(abs(lo), abs(hi)) / (rho * D ** 4 * kt0))
        tp = thrusters.params if hasattr(thrusters, "params") else {}
        J = tp.get("J", 1.0 / (2 * math.pi * tp["beta"]) if "beta" in tp else 8e-4)
        kp_d = 2 * math.pi * J / 0.02 if kind != 3 else 1.0 / max(km, 1e-12) * 0.5
        self.Kp = float(kp_d if Kp is None else Kp)
        self.Ki = float(self.Kp / 0.1 if Ki is None else Ki)
        q_default = kt * tp["i_max"] if "i_max" in tp else (tp.get("c_max", 1e9) if kind == 1 else 1e9)
        self.Q_max = float(q_default if Q_max is None else Q_max)
        self.P_max = float(tp.get("P_max", math.inf) if P_max is None else P_max)
        self.n_min = float(0.02 * n_rated if n_min is None else n_min)
        self.k, self.p, self.r = float(k), float(p), float(r)
        self.eps = float(0.2 * n_rated if eps is None else eps)
        self.K_ci = float(5.0 * R if K_ci is None else K_ci)
        self.friction = bool(friction)
        self.T_lin = float(0.01 * max(abs(lo), abs(hi)) if T_lin is None else T_lin)
        for name in NONNEGATIVE + POSITIVE:
            check_option(name, getattr(self, name))
        self._kind, self._stride, self._i, self._n = kind, stride, i_idx, n_idx
        self._motor = (R, kt, kb, kf, km)
        short = short_names(thrusters.names)
        has_states = mode == "shaft_speed" and kind in (0, 1, 3)
        self.state_names = tuple(f"xi_n_{s}" for s in short) if has_states else ()
        self.state_units = ("rev",) * n if has_states else ()
        self.default_atol = (1e-6,) * len(self.state_names)
        self.input_names = tuple(f"T_r_{s}" for s in short)
        self.input_units = ("N",) * n
        self.input_limits = np.tile([lo, hi], (n, 1)).astype(float)
        self.output_names = tuple(thrusters.input_names)
        self.output_units = tuple(thrusters.input_units)

    def __repr__(self):
        return f"<ThrusterController {self.mode!r} for {self.thrusters!r}>"

    def initial_state(self):
        return np.zeros(len(self.state_names))

    @property
    def actuator_stiff_rates(self):
        """The diagonal linear rates [1/s] this controller adds to its thrusters' states (their state order).

        Closing a loop around a thruster state changes that state's own linear rate, which the
        thruster block cannot declare: the current loop ``V = R i_c + K_b omega + K_ci (i_c - i)``
        makes ``L di/dt = (R + K_ci)(i_c - i)``, i.e. adds ``-K_ci / L`` to the current's ``-R / L``
        (about -3,000 1/s in all with the RRC ROV II set); the shaft-speed PI adds ``-beta Kp`` on
        the one-state shaft's n (``n' = beta Q_m``) and ``-K_m Kp / tau_m`` on the motor lag's n.
        Valid while no limit is active (a clipped command removes the loop's term: the batched
        integrator's exact part then overestimates the rate, which ETDRK4 tolerates, see
        :func:`rda_core.batch_simulation.exact_rates`).  Zero elsewhere.
        """
        th = self.thrusters
        rates = np.zeros(len(th.state_names))
        p = getattr(th, "params", {})
        if self._kind == 0:
            rates[self._i::self._stride] = -self.K_ci / p["L"]
        elif self.mode == "shaft_speed" and self._kind == 1:
            rates[self._n::self._stride] = -p["beta"] * self.Kp
        elif self.mode == "shaft_speed" and self._kind == 3:
            rates[self._n::self._stride] = -p["K_m"] * self.Kp / p["tau_m"]
        return rates

    def parameters(self):
        """Parameter vector of :func:`rda_core.laws.propellers.control_one` (layout documented there)."""
        R, kt, kb, kf, km = self._motor
        rho, D, kt0, kq0 = self.rho, self.D, self.K_T0, self.K_Q0
        return np.array([len(self.thrusters.names), MODES.index(self.mode), self._kind, self._stride, self._i,
                         self._n, rho * D ** 4 * kt0, kq0 * D / kt0,
                         2 * math.pi * kq0 / (math.sqrt(rho) * D * kt0 ** 1.5), self.Kp, self.Ki, self.Q_max,
                         self.P_max, self.n_min, self.k, self.p, self.eps, self.r, R, kt, kb, kf, self.K_ci, km,
                         1.0 if self.friction else 0.0, self.T_lin], dtype=float)

    def references(self, thrust):
        """``(n_r [rev/s], Q_r [N m], P_r [W])`` for thrust demands [N] (numpy, for plots and checks)."""
        T = np.asarray(thrust, dtype=float)
        rho, D, kt0, kq0 = self.rho, self.D, self.K_T0, self.K_Q0
        a_n = rho * D ** 4 * kt0
        n_r = np.where(np.abs(T) < self.T_lin, T / np.sqrt(a_n * max(self.T_lin, 1e-300)),
                       np.sign(T) * np.sqrt(np.abs(T) / a_n))
        return (n_r, kq0 * D / kt0 * T,
                2 * math.pi * kq0 * np.abs(T) ** 1.5 / (math.sqrt(rho) * D * kt0 ** 1.5))

    def signals(self, t, X, U, XA):
        """``{"command", "Q_c", "n_r", "Q_r", "P_r", "alpha"}`` -> (N, n) from the drive's own law.

        ``X`` its states, ``U`` the thrust demands, ``XA`` the thrusters' states, per time row.
        """
        from rda_core.jit import block_batch
        t = np.atleast_1d(np.asarray(t, dtype=float))
        N, n = len(t), len(self.thrusters.names)
        X = np.ascontiguousarray(np.asarray(X, dtype=float).reshape(N, -1))
        U = np.ascontiguousarray(np.asarray(U, dtype=float).reshape(N, n))
        XA = np.ascontiguousarray(np.asarray(XA, dtype=float).reshape(N, -1))
        DX, Y = np.empty((N, len(self.state_names))), np.empty((N, 6 * n))
        block_batch(self.signals_law)(0.0, X, U, XA, self.parameters()[None, :], DX, Y)
        return {name: Y[:, j::6] for j, name in enumerate(("command", "Q_c", "n_r", "Q_r", "P_r", "alpha"))}


def controller(mode, thrusters=None, **params):
    """A thruster controller ``mode`` (:data:`MODES`) for the thruster model ``thrusters``."""
    if thrusters is None:
        raise ConfigurationError("a thruster controller needs the thruster model it drives: "
                                 f"rda.thrusters.controller({mode!r}, thrusters=th, ...)")
    return ThrusterController(mode, thrusters, **params)


__all__ = ["ThrusterController", "controller", "check_option", "MODES"]
