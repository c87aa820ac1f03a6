"""Propeller thruster models: from the command (motor voltage, torque or shaft-speed reference) to thrust.

Six models (the RDA paper, Section 3.3), each an actuator block of
:mod:`rda_core.model` whose law is in :mod:`rda_core.laws.propellers` (or,
for ``first_order``, :mod:`rda_core.laws.thrusters`):

``axial_flow``
    Healey, Rock, Cody, Miles & Brown (1995), *Toward an improved
    understanding of thruster dynamics for underwater vehicles*, IEEE JOE
    20(4): motor ``L di/dt = V - R i - K_b omega``; shaft
    ``J omega' + K_f omega = K_t i - Q``; axial flow at the disc
    ``m_f u_p' + d_f0 u_p + d_f |u_p| (u_p - u_a) = T``; thrust and torque from
    the lift and drag of one blade element at 0.7 R with the inflow angle
    ``beta = atan2(u_p, 0.7 R omega)`` (see :func:`rda_core.laws.propellers.blade`).
    Choices (RDA's): a symmetric section (``C_L = C_Lmax sin 2 alpha``,
    ``C_D = C_Dmax (1 - cos 2 alpha)``, Healey's forms) so the model holds in
    all four quadrants; the ambient flow ``u_a = (1 - w) a . nu`` enters the
    flow equation through its quadratic term; the effective blade area
    ``A_b`` is calibrated so that the bollard thrust at the ambient-flow
    model's design shaft speed is the rated thrust.
``ambient_flow``
    Fossen & Blanke (2000), *Nonlinear output feedback control of underwater
    vehicle propellers using feedback form estimated axial flow velocity*,
    IEEE JOE 25(2): ``T = T_nn |n| n - T_nu |n| u_a``,
    ``Q = Q_nn |n| n - Q_nu |n| u_a`` (a linear K_T(J) = K_T0 - a_T J, K_Q(J)
    = K_Q0 - a_Q J: ``T_nn = rho D^4 K_T0``, ``T_nu = rho D^3 a_T``, ...) with
    the motor and shaft above; ``u_a = (1 - w) a . nu`` from the vehicle's
    velocity along the thruster's axis (its states, not a parameter).
``shaft``
    No axial flow.  ``form="one_state"`` (Yoerger, Cooke & Slotine 1990, IEEE
    JOE 15(3)): ``n' = beta Q_m - alpha n|n|``, ``T = C_t n|n|``, input the
    motor torque Q_m; ``form="two_state"``: states (i, n), voltage input, the
    motor and shaft above with ``T = T_nn n|n|``, ``Q = Q_nn n|n|`` (the
    ambient-flow law with T_nu = Q_nu = 0).
``advance_ratio``
    Four-quadrant K_T(J), K_Q(J) through ``C_T*(beta)``, ``C_Q*(beta)``
    (Fourier series in the hydrodynamic angle ``beta = atan2(u_a, 0.7 pi n D)``,
    the form of the Wageningen four-quadrant data), no motor or shaft
    dynamics: the input is the shaft speed.  ``T = rho D^4 K_T(J) n|n|``
    written as ``rho/2 V_r^2 (pi/4) D^2 C_T*(beta)``, never dividing by n.
    Default coefficients: odd harmonics 1, 3, 5 fitted (least squares) to the
    antisymmetric extension of the linear K_T(J), K_Q(J) of the ambient-flow
    model (an RDA assumption: enter measured C_T*, C_Q* when available).
``first_order``
    The toolbox's ``0.97 / (0.02 s + 1)``: the existing
    :class:`~rda_core.thrusters.lag.FirstOrderThrusters` (same law, identical results).
``motor_lag``
    ``tau_m n' + n = K_m V``, ``T = K_T n|n|``, ``Q = K_Q n|n|``.

Limits (never silent: the ``sat`` signal of :meth:`PropellerThrusters.signals`
is 1 while one is active): the command range; the supply voltage; the
current ``i_max`` (hence the motor torque ``K_t i_max``) and the shaft power
``P_max`` by a current-limiting drive (:func:`rda_core.laws.propellers.motor`);
the torque rating and power of the one-state shaft; the speed rating of
``advance_ratio``.

Default parameters (:meth:`default_for`): ``"rrc_rov2"`` and
``"bluerov2_heavy"`` (the T200).  The paper gives no thruster data for RRC
ROV II; RDA assumes a 0.1 m ducted propeller (K_T0 = 0.45, K_Q0 = 0.07, a_T
= 0.5, a_Q = 0.055), wake fraction 0.1 and a 0.12 N m/A motor, and
calibrates the supply voltage (torque, speed rating) so that the steady
bollard thrust at full command is the first-order model's 0.97 x 80 N =
77.6 N (80 N is RDA's assumption, see the vehicle file).  The T200
(BlueROV2, von Benzon et al. 2022, JMSE 10(12):1898): 76 mm propeller,
16 V supply, normalised command V in [-1, 1] through its published curve
``F = -140.3 V^9 + 389.9 V^7 - 404.1 V^5 + 176.0 V^3 + 8.9 V`` [N], matched at
steady state (the command map of :mod:`rda_core.laws.propellers`); propeller
and motor constants are RDA's assumptions of that size.
"""

import math
from functools import lru_cache

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.names import short_names
from rda_core.thrusters.lag import FirstOrderThrusters

T200_CURVE = (0.0, 8.9, 0.0, 176.0, 0.0, -404.1, 0.0, 389.9, 0.0, -140.3)
SIGNAL_UNITS = {"T": "N", "Q": "N m", "n": "rev/s", "i": "A", "V": "V", "P_el": "W", "P_shaft": "W", "sat": "-"}
_TABLE = 257


def _laws():
    from rda_core.laws import propellers
    return propellers


def _axes(vehicle_T, n):
    if vehicle_T is None:
        axes = np.zeros((n, 6))
        axes[:, 0] = 1.0
        return axes
    T = np.asarray(vehicle_T, dtype=float)
    if T.shape != (6, n):
        raise ConfigurationError(f"the thruster matrix must be 6 x {n}, got {T.shape}")
    norm = np.linalg.norm(T[:3], axis=0)
    if np.any(norm == 0):
        raise ConfigurationError("a thruster's direction (rows X, Y, Z of T) is zero")
    return (T / norm).T


def _positive(name, value, allow_zero=False, allow_inf=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{name} must be a number, got {value!r}") from None
    ok = (v >= 0 if allow_zero else v > 0) and (allow_inf or math.isfinite(v)) and not math.isnan(v)
    if not ok:
        raise ConfigurationError(f"{name} must be {'>= 0' if allow_zero else '> 0'}"
                                 f"{'' if allow_inf else ' and finite'}, got {value!r}")
    return v


class PropellerThrusters:
    """Base of the propeller models: n identical thrusters (parameters in :attr:`PARAMS`).

    Parameters
    ----------
    names : sequence of str, optional
        One per thruster (default ``("T1",)``).
    T : array_like (6, n), optional
        The vehicle's thruster matrix: each column's direction is the
        thruster's axis (default: surge).
    command_limits : (2,) or (n, 2), optional
        Input range (physical units, or [-1, 1] with a ``thrust_curve``);
        default the physical limits.
    thrust_curve : sequence of float, optional
        A published static curve F(V) (ascending powers) for a normalised
        command: the input is then V and the steady thrust is F(V).
    **params
        The model's constants (:attr:`PARAMS`: name -> (default, unit, description)).
    """

    #: model name in :func:`rda_core.thrusters.available`
    NAME = ""
    #: law "module:function" and its signals twin
    law = ""
    signals_law = ""
    #: states per thruster: ((prefix, unit, atol), ...)
    STATES = ()
    #: the physical input (prefix, unit)
    INPUT = ("V", "V")
    #: name -> (default (RRC ROV II), unit, description)
    PARAMS = {}
    #: the drive's "kind" of this model's input (see rda_core.laws.propellers.control_one)
    DRIVE_KIND = 0

    def __init__(self, names=("T1",), T=None, command_limits=None, thrust_curve=None, **params):
        self.names = tuple(names)
        n = len(self.names)
        if n == 0:
            raise ConfigurationError("at least one thruster is needed")
        unknown = sorted(set(params) - set(self.PARAMS))
        if unknown:
            raise ConfigurationError(f"{self.NAME} has no parameter {unknown[0]!r}; its parameters are "
                                     f"{', '.join(self.PARAMS)}")
        self.params = {k: float(params.get(k, v[0])) for k, v in self.PARAMS.items()}
        self._validate()
        self.T = None if T is None else np.asarray(T, dtype=float)
        self.axes = _axes(T, n)
        self.physical_limits = self._physical_limits()
        short = short_names(self.names)
        self.thrust_curve = None if thrust_curve is None else tuple(float(c) for c in thrust_curve)
        if self.thrust_curve is not None:
            from rda_core.thrusters.polynomial import PolynomialThrusters
            lim = (-1.0, 1.0) if command_limits is None else command_limits
            self._poly = PolynomialThrusters(self.names, self.thrust_curve, command_limits=lim)
            self.curve = self._poly.curve            # read by the controllers' CommandMap
            self.monotone_range = self._poly.monotone_range
            self.input_limits = self._poly.input_limits
            self.input_names = tuple(f"V_{s}" for s in short)
            self.input_units = ("-",) * n
        else:
            lim = self.physical_limits if command_limits is None else command_limits
            lim = np.array(lim, dtype=float)
            if lim.shape == (2,):
                lim = np.tile(lim, (n, 1))
            if lim.shape != (n, 2) or np.any(lim[:, 0] >= lim[:, 1]):
                raise ConfigurationError(f"command_limits must be (2,) or ({n}, 2) with lower < upper")
            self.input_limits = lim
            self.input_names = tuple(f"{self.INPUT[0]}_{s}" for s in short)
            self.input_units = (self.INPUT[1],) * n
        self.state_names = tuple(f"{p}_{s}" for s in short for p, _, _ in self.STATES)
        self.state_units = tuple(u for _ in short for _, u, _ in self.STATES)
        self.default_atol = tuple(a for _ in short for _, _, a in self.STATES)
        self.output_names = tuple(f"F_{s}" for s in short)
        self.output_units = ("N",) * n
        self._table = self._command_table() if self.thrust_curve is not None else None

    # ------------------------------------------------------------------ model specifics
    def _validate(self):
        for k, v in self.params.items():
            if k in ("P_max",):
                _positive(k, v, allow_inf=True)
            elif k in ("w", "K_f", "d_f0", "T_nu", "Q_nu", "a_T", "a_Q"):
                _positive(k, v, allow_zero=True)
                if k == "w" and v >= 1:
                    raise ConfigurationError(f"the wake fraction w must be < 1, got {v}")
            elif k != "theta_p":
                _positive(k, v)

    def _physical_limits(self):
        c = self.params["c_max"]
        return (-c, c)

    def constants(self):
        """The law's constants after the header (see :mod:`rda_core.laws.propellers`)."""
        raise NotImplementedError

    @property
    def stiff_rates(self):
        """Diagonal linear rates [1/s] per state (integrated exactly by the batched integrator)."""
        return np.tile(self._rates(), len(self.names))

    def _rates(self):
        return np.zeros(len(self.STATES))

    def nominal(self):
        """``(rho, D, K_T0, K_Q0)`` of the references of a thruster controller (bollard, at u_a = 0)."""
        rho, D = self.params["rho"], self.params["D"]
        c = 0.8 * self.physical_limits[1]
        x, s = self._steady_physical(c, 0.0)
        n = s[2]
        return rho, D, s[0] / (rho * D ** 4 * n * n), s[1] / (rho * D ** 5 * n * n)

    def drive_interface(self):
        """``(kind, stride, i_idx, n_idx, R, K_t, K_b, K_f, K_m)`` for :mod:`rda_core.thrusters.control`."""
        p = self.params
        names = [s[0] for s in self.STATES]
        return (self.DRIVE_KIND, len(self.STATES), names.index("i") if "i" in names else -1,
                names.index("n") if "n" in names else -1, p.get("R", 0.0), p.get("K_t", 1.0), p.get("K_b", 0.0),
                p.get("K_f", 0.0), p.get("K_m", 1.0))

    # ------------------------------------------------------------------ protocol
    def __repr__(self):
        return f"<{type(self).__name__} {self.NAME!r}: {len(self.names)} thrusters, {len(self.state_names)} states>"

    def initial_state(self):
        return np.zeros(len(self.state_names))

    def _header(self, table, phys, axes, lim):
        n = len(axes)
        if table is None:
            head = [n, 0, 0, 0, 0.0, 1.0]
            curve, tab = [], []
        else:
            s_lo, s_hi, tab = table
            curve = list(self.thrust_curve)
            head = [n, 1, len(curve), len(tab), s_lo, s_hi]
        return np.concatenate([head, curve, tab, lim[:, 0], lim[:, 1], phys, np.ravel(axes), self.constants()])

    def parameters(self):
        """The law's parameter vector (header and constants, :mod:`rda_core.laws.propellers`)."""
        return self._header(self._table, self.physical_limits, self.axes, self.input_limits).astype(float)

    # ------------------------------------------------------------------ one thruster, fixed flow
    def _single(self, u_a, physical=True, limits=None):
        """Parameter vector and xv of thruster 1 alone on a surge axis with ambient flow ``u_a``."""
        if limits is not None:
            lim = np.array([limits], dtype=float)
        elif physical:
            lim = np.array([self.physical_limits], dtype=float)
        else:
            lim = np.array([self.input_limits[0]], dtype=float)
        table = None if physical else self._table
        axes = np.array([[1.0, 0, 0, 0, 0, 0]])
        p = self._header(table, self.physical_limits if limits is None else limits, axes, lim).astype(float)
        xv = np.zeros(12)
        xv[0] = u_a / (1.0 - self.params.get("w", 0.0))
        return p, xv

    def _evaluate(self, p, xv, x, c):
        from rda_core.jit import law_function
        k = len(self.STATES)
        dx, y = np.empty(k), np.empty(8)
        law_function(self.signals_law)(0.0, np.ascontiguousarray(x, dtype=float), np.array([float(c)]), xv, p,
                                       dx, y)
        return dx, y

    def _steady_physical(self, c, u_a, limits=None, guess=None):
        """Steady state (x, signals row) for a physical command c."""
        p, xv = self._single(u_a, True, limits)
        return self._steady(p, xv, c, guess)

    def _steady(self, p, xv, c, guess=None):
        from scipy.integrate import solve_ivp
        from scipy.optimize import root
        k = len(self.STATES)
        if k == 0:
            return np.zeros(0), self._evaluate(p, xv, np.zeros(0), c)[1]
        scale = np.asarray(self.default_atol[:k]) * 1e4

        def f(x):
            return self._evaluate(p, xv, x, c)[0]
        x = None
        if guess is not None:
            sol = root(f, guess, method="hybr", options={"xtol": 1e-13})
            # accepted on its residual: hybr reports "no progress" once it is at rounding level (1e-12),
            # below an xtol of 1e-13 it cannot reach, though the root is found
            if np.all(np.isfinite(sol.x)) and np.all(np.abs(sol.fun) <= 1e-6 * scale):
                x = sol.x
        if x is None:
            tau = self.settling_time()
            ivp = solve_ivp(lambda t, z: f(z), (0.0, tau), np.zeros(k), method="LSODA", rtol=1e-8,
                            atol=np.asarray(self.default_atol[:k]) * 1e-3)
            x = ivp.y[:, -1]
            sol = root(f, x, method="hybr", options={"xtol": 1e-13})
            if sol.success:
                x = sol.x
        return x, self._evaluate(p, xv, x, c)[1]

    def settling_time(self):
        """A time [s] after which a step response has settled (for steady-state searches)."""
        return 20.0

    def _command_table(self):
        """Uniform table c(sigma) such that the steady thrust at u_a = 0 is sigma |sigma|."""
        V = np.linspace(self._poly.input_limits[0, 0], self._poly.input_limits[0, 1], 2001)
        F = self._poly.curve(V)
        s_lo, s_hi = -math.sqrt(max(-F.min(), 0.0)), math.sqrt(max(F.max(), 0.0))
        if s_hi <= s_lo:
            raise ConfigurationError("the thrust curve is zero on the command range")
        sig = np.linspace(s_lo, s_hi, _TABLE)
        out = np.empty(_TABLE)
        j0 = int(np.argmin(np.abs(sig)))
        # continuation from the largest thrusts towards zero (the solution at zero thrust is degenerate)
        for order in (range(_TABLE - 1, j0 - 1, -1), range(0, j0 + 1)):
            z = None
            for j in order:
                if sig[j] == 0.0:
                    out[j] = 0.0
                    continue
                z = self._command_for(sig[j] * abs(sig[j]), 0.0, z)
                out[j] = z[-1]
        return s_lo, s_hi, out

    def _command_for(self, target, u_a, z=None):
        """(x..., c) with the steady thrust ``target`` [N] at ambient flow u_a (physical command c)."""
        from scipy.optimize import least_squares
        wide = (-1e9, 1e9)
        p, xv = self._single(u_a, True, limits=wide)
        k = len(self.STATES)
        c_ref = self.physical_limits[1]
        if z is None:
            x, s = self._steady(p, xv, 0.5 * c_ref * (1 if target >= 0 else -1))
            z = np.concatenate([x, [0.5 * c_ref * (1 if target >= 0 else -1)]])
        # residual in sigma = sign(T) sqrt|T| (proportional to n): regular through T = 0, where T(n) is flat
        s_target = math.copysign(math.sqrt(abs(target)), target)

        def f(z):
            dx, y = self._evaluate(p, xv, z[:k], z[k])
            return np.concatenate([dx, [math.copysign(math.sqrt(abs(y[0])), y[0]) - s_target]])
        sol = least_squares(f, z, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm")
        if np.max(np.abs(sol.fun)) > 1e-8:
            raise ConfigurationError(f"{self.NAME}: no steady state with thrust {target:.6g} N")
        return sol.x

    # ------------------------------------------------------------------ public
    def steady_state(self, command, u_a=0.0):
        """Steady states of thruster 1 for a constant command (its own units) and ambient flow u_a [m/s]."""
        p, xv = self._single(u_a, physical=False)
        return self._steady(p, xv, float(command))[0]

    def steady_thrust(self, command, u_a=0.0):
        """Steady thrust [N] and shaft torque [N m] of one thruster for a constant command.

        Parameters
        ----------
        command : float or array_like
            The command in the block's input units (V, N m, rev/s, or the
            normalised command of a thrust curve).
        u_a : float or array_like
            Ambient (advance) flow along the thruster's axis [m/s]; broadcast
            against ``command``.

        Returns
        -------
        (thrust, torque) : floats or arrays of the broadcast shape

        Notes
        -----
        The points are solved in order of command, then of flow, each Newton
        solve starting from its neighbour's steady state (continuation); a
        point where that fails to converge is settled by integrating from rest.
        """
        c, ua = np.broadcast_arrays(np.asarray(command, dtype=float), np.asarray(u_a, dtype=float))
        cf, uf = c.ravel(), ua.ravel()
        T, Q = np.empty(c.size), np.empty(c.size)
        x, last = None, None
        for j in np.lexsort((uf, cf)):
            if uf[j] != last:
                p, xv = self._single(float(uf[j]), physical=False)
                last = uf[j]
            x, s = self._steady(p, xv, cf[j], guess=x)
            T[j], Q[j] = s[0], s[1]
        if c.ndim == 0:
            return float(T[0]), float(Q[0])
        return T.reshape(c.shape), Q.reshape(c.shape)

    def thrust_range(self):
        """Steady bollard thrust [N] at the lowest and highest command of thruster 1."""
        lo, hi = self.input_limits[0]
        if self.thrust_curve is not None:
            lo, hi = self.monotone_range(0)
        return self.steady_thrust(lo)[0], self.steady_thrust(hi)[0]

    def signals(self, t, X, U, XV):
        """Per-thruster signals over time rows, from this block's own law.

        Parameters
        ----------
        t : ndarray (N,)
        X : ndarray (N, n_states)  the block's states
        U : ndarray (N, n)         its commands
        XV : ndarray (N, n_xv)     the vehicle's states

        Returns
        -------
        dict
            ``{"T", "Q", "n", "i", "V", "P_el", "P_shaft", "sat"}`` -> (N, n) arrays
            (units :data:`SIGNAL_UNITS`; ``V`` holds the applied command after
            its limits: volts, or N m for the one-state shaft, rev/s for
            ``advance_ratio``).
        """
        from rda_core.jit import block_batch
        t = np.atleast_1d(np.asarray(t, dtype=float))
        N, n = len(t), len(self.names)
        X = np.ascontiguousarray(np.asarray(X, dtype=float).reshape(N, -1))
        U = np.ascontiguousarray(np.asarray(U, dtype=float).reshape(N, n))
        XV = np.ascontiguousarray(np.asarray(XV, dtype=float).reshape(N, -1))
        DX, Y = np.empty((N, len(self.state_names))), np.empty((N, 8 * n))
        block_batch(self.signals_law)(0.0, X, U, XV, self.parameters()[None, :], DX, Y)
        names = _laws().SIGNALS
        return {name: Y[:, j::8] for j, name in enumerate(names)}

    def signals_of(self, result):
        """:meth:`signals` of a :class:`~rda_core.simulation.SimulationResult` whose plant has these thrusters."""
        plant = result.plant
        if plant.actuators is not self:
            raise ConfigurationError("this result's plant has other thrusters")
        sl_v, sl_a = plant.slices[0], plant.slices[1]
        out = plant.outputs(result.t, result.x, result.inputs)
        U = out["drive"] if plant.drive is not None else out["commands"]
        return self.signals(result.t, result.x[:, sl_a], U, result.x[:, sl_v])

    def response(self, command, t_final=1.0, u_a=0.0, n_points=201, controller=None):
        """Response of thruster 1 on a test bench in a steady ambient flow, from rest.

        Parameters
        ----------
        command : float or callable
            The thruster's command (V, N m or rev/s; the normalised command for a
            thrust-curve set), or with ``controller`` the thrust demand [N]; a
            function of time ``t -> value`` for ramps and sines.
        t_final : float  [s]
        u_a : float
            Ambient (advance) flow along the thruster's axis [m/s].
        n_points : int
        controller : ThrusterController, optional
            A thruster controller (``rda.thrusters.controller(mode, thrusters=self)``)
            between the thrust demand and the thruster.

        Returns
        -------
        dict
            ``"t"``, the signals of :meth:`signals` (``T, Q, n, i, V, P_el,
            P_shaft, sat``), the model's other states by name (``u_p``), and
            ``"command"``.
        """
        from rda_core.simulation import simulate
        from rda_core.thrusters.bench import TestBench
        single = {"names": (self.names[0],), "T": np.array([[1.0], [0], [0], [0], [0], [0]])}
        if getattr(self, "thrust_curve", None) is not None:
            single["command_limits"] = self.input_limits[:1]
        one = self.with_params(**single)
        drive = None
        if controller is not None:
            drive = type(controller)(controller.mode, one, **controller.options)
        u = float(u_a) / (1.0 - self.params.get("w", 0.0)) if hasattr(self, "params") else float(u_a)
        bench = TestBench(one, [u, 0, 0, 0, 0, 0])
        inputs = (lambda t: [float(command(t))]) if callable(command) else [float(command)]
        res = simulate(bench, float(t_final), inputs=inputs, thrusters=one, thruster_controller=drive,
                       method="LSODA", rtol=1e-8, n_points=int(n_points))
        out = {"t": res.t, "command": res.inputs[:, 0]}
        out.update({name: v[:, 0] for name, v in one.signals_of(res).items()})
        sl = res.plant.slices[1]
        for j, name in enumerate(one.state_names):        # states not already a signal (e.g. u_p)
            out.setdefault(name.rsplit("_", 1)[0], res.x[:, sl][:, j])
        return out

    # ------------------------------------------------------------------ construction
    def with_params(self, **changes):
        """A copy with some constants (or names, T, command_limits, thrust_curve) replaced."""
        args = {"names": self.names, "T": self.T, "thrust_curve": self.thrust_curve, **self.params}
        if self.thrust_curve is not None:
            args["command_limits"] = self.input_limits
        args.update(changes)
        return type(self)(**args)

    def for_vehicle(self, vehicle):
        """The same thrusters on a vehicle: its thruster names and axes (columns of T)."""
        return self.with_params(names=vehicle.params.thruster_names, T=vehicle.T)

    @classmethod
    def default_for(cls, vehicle="rrc_rov2", **overrides):
        """Default parameters for ``"rrc_rov2"`` or ``"bluerov2_heavy"`` (name or loaded vehicle).

        The thrusters take the vehicle's names and axes; RRC ROV II's command
        is physical (V, N m or rev/s), the T200's the normalised command
        through its published curve (``command="physical"`` for the physical one).
        """
        from rda_core import vehicles
        veh = vehicles.load(vehicle) if isinstance(vehicle, str) else vehicle
        key = _vehicle_key(veh)
        physical = overrides.pop("command", "curve") == "physical"
        params = dict(_defaults(getattr(cls, "_KEY", cls.NAME), key))
        params.update(overrides)
        if key == "bluerov2_heavy" and not physical:
            params.setdefault("thrust_curve", T200_CURVE)
        return cls(names=veh.params.thruster_names, T=veh.T, **params)


def _vehicle_key(veh):
    name = getattr(veh, "name", "")
    if "RRC" in name:
        return "rrc_rov2"
    if "BlueROV2" in name:
        return "bluerov2_heavy"
    raise ConfigurationError(f"no default thruster parameters for {name!r}; give them explicitly "
                             "(rda.thrusters.model(name, **params).for_vehicle(vehicle))")


# ---------------------------------------------------------------------- the models
_MOTOR = {
    "R": (0.5, "ohm", "armature resistance"),
    "L": (1.0e-3, "H", "armature inductance"),
    "K_t": (0.12, "N m/A", "torque constant"),
    "K_b": (0.12, "V s/rad", "back-EMF constant (= K_t for an ideal motor)"),
    "J": (8.0e-4, "kg m^2", "shaft inertia (motor and propeller)"),
    "K_f": (1.0e-4, "N m s/rad", "viscous shaft friction"),
    "i_max": (20.0, "A", "current limit (torque limit K_t i_max)"),
    "P_max": (500.0, "W", "shaft power limit"),
    "c_max": (36.0, "V", "supply voltage (calibrated by default_for)"),
}
_PROP = {
    "rho": (1024.0, "kg/m^3", "water density"),
    "D": (0.1, "m", "propeller diameter"),
    "w": (0.1, "-", "wake fraction: u_a = (1 - w) a . nu"),
}


class _MotorModel(PropellerThrusters):
    def _rates(self):
        rates = np.zeros(len(self.STATES))
        rates[0] = -self.params["R"] / self.params["L"]
        return rates

    def motor_constants(self):
        p = self.params
        return [p["R"], p["L"], p["K_t"], p["K_b"], p["J"], p["K_f"], p["i_max"], p["P_max"]]

    def settling_time(self):
        return 2.0


class AmbientFlowThrusters(_MotorModel):
    """``ambient_flow`` (Fossen & Blanke 2000): states (i [A], n [rev/s]) per thruster, voltage in."""

    NAME = "ambient_flow"
    law = "rda_core.laws.propellers:ambient_flow"
    signals_law = "rda_core.laws.propellers:ambient_flow_signals"
    STATES = (("i", "A", 1e-4), ("n", "rev/s", 1e-4))
    PARAMS = {**_MOTOR, **_PROP,
              "K_T0": (0.45, "-", "thrust coefficient at J = 0"),
              "K_Q0": (0.07, "-", "torque coefficient at J = 0"),
              "a_T": (0.5, "-", "K_T(J) = K_T0 - a_T J"),
              "a_Q": (0.055, "-", "K_Q(J) = K_Q0 - a_Q J")}

    def constants(self):
        p = self.params
        rho, D = p["rho"], p["D"]
        return self.motor_constants() + [p["w"], rho * D ** 4 * p["K_T0"], rho * D ** 3 * p["a_T"],
                                         rho * D ** 5 * p["K_Q0"], rho * D ** 4 * p["a_Q"]]


class ShaftTwoStateThrusters(_MotorModel):
    """``shaft`` two-state form: (i, n), voltage in, no axial flow (the ambient-flow law with T_nu = Q_nu = 0)."""

    NAME = "shaft"
    _KEY = "shaft_two"
    law = "rda_core.laws.propellers:ambient_flow"
    signals_law = "rda_core.laws.propellers:ambient_flow_signals"
    STATES = (("i", "A", 1e-4), ("n", "rev/s", 1e-4))
    PARAMS = {**_MOTOR, "rho": _PROP["rho"], "D": _PROP["D"],
              "K_T0": (0.45, "-", "thrust coefficient: T = rho D^4 K_T0 n|n|"),
              "K_Q0": (0.07, "-", "torque coefficient: Q = rho D^5 K_Q0 n|n|")}

    def __init__(self, names=("T1",), T=None, command_limits=None, thrust_curve=None, form="two_state", **params):
        if form != "two_state":
            raise ConfigurationError("ShaftTwoStateThrusters is form='two_state'")
        super().__init__(names, T, command_limits, thrust_curve, **params)

    def constants(self):
        p = self.params
        rho, D = p["rho"], p["D"]
        return self.motor_constants() + [0.0, rho * D ** 4 * p["K_T0"], 0.0, rho * D ** 5 * p["K_Q0"], 0.0]


class ShaftOneStateThrusters(PropellerThrusters):
    """``shaft`` one-state form (Yoerger et al. 1990): n' = beta Q_m - alpha n|n|, T = C_t n|n|; torque in.

    Defaults from the propeller: ``beta = 1/(2 pi J)``, ``alpha = rho D^5 K_Q0/(2 pi J)``,
    ``C_t = rho D^4 K_T0``, ``C_q = rho D^5 K_Q0`` (n in rev/s).
    """

    NAME = "shaft"
    law = "rda_core.laws.propellers:shaft_one"
    signals_law = "rda_core.laws.propellers:shaft_one_signals"
    STATES = (("n", "rev/s", 1e-4),)
    INPUT = ("Q", "N m")
    DRIVE_KIND = 1
    _J, _rho, _D, _KT, _KQ = 8.0e-4, 1024.0, 0.1, 0.45, 0.07
    PARAMS = {"alpha": (_rho * _D ** 5 * _KQ / (2 * math.pi * _J), "1/rev", "propeller load: Q/(2 pi J n|n|)"),
              "beta": (1.0 / (2 * math.pi * _J), "rev/(s^2 N m)", "1/(2 pi J)"),
              "C_t": (_rho * _D ** 4 * _KT, "N s^2", "T = C_t n|n|"),
              "C_q": (_rho * _D ** 5 * _KQ, "N m s^2", "Q = C_q n|n| (for torque and power plots)"),
              "P_max": (500.0, "W", "shaft power limit"),
              "c_max": (2.4, "N m", "motor torque rating (calibrated by default_for)"),
              "rho": _PROP["rho"], "D": _PROP["D"]}

    def __init__(self, names=("T1",), T=None, command_limits=None, thrust_curve=None, form="one_state", **params):
        if form != "one_state":
            raise ConfigurationError("ShaftOneStateThrusters is form='one_state'")
        super().__init__(names, T, command_limits, thrust_curve, **params)

    def constants(self):
        p = self.params
        return [p["alpha"], p["beta"], p["C_t"], p["C_q"], p["P_max"]]

    def drive_interface(self):
        return (1, 1, -1, 0, 0.0, 1.0, 0.0, 0.0, 1.0)


class AxialFlowThrusters(_MotorModel):
    """``axial_flow`` (Healey et al. 1995): states (i, n, u_p) per thruster, voltage in."""

    NAME = "axial_flow"
    law = "rda_core.laws.propellers:axial_flow"
    signals_law = "rda_core.laws.propellers:axial_flow_signals"
    STATES = (("i", "A", 1e-4), ("n", "rev/s", 1e-4), ("u_p", "m/s", 1e-5))
    _A_p = math.pi * 0.05 ** 2
    PARAMS = {**_MOTOR, **_PROP,
              "A_b": (4.3e-3, "m^2", "effective blade area (calibrated by default_for)"),
              "theta_p": (math.atan(0.1 / (2 * math.pi * 0.035)), "rad", "blade pitch angle at 0.7 R (P/D = 1)"),
              "C_L": (1.2, "-", "C_L = C_L sin(2 alpha)"),
              "C_D": (0.8, "-", "C_D = C_D (1 - cos(2 alpha))"),
              "m_f": (1024.0 * _A_p * 0.1, "kg", "mass of water in the control volume, rho A_p L (L = D)"),
              "d_f0": (0.5, "N s/m", "linear flow damping"),
              "d_f": (2.0 * 1024.0 * _A_p, "kg/m", "quadratic flow damping rho A_p Delta_beta (Delta_beta = 2)")}

    def constants(self):
        p = self.params
        return self.motor_constants() + [p["w"], p["rho"], p["A_b"], 0.35 * p["D"], p["theta_p"], p["C_L"],
                                         p["C_D"], p["m_f"], p["d_f0"], p["d_f"]]

    def _rates(self):
        rates = super()._rates()
        rates[2] = -self.params["d_f0"] / self.params["m_f"]
        return rates

    def settling_time(self):
        return 20.0


class AdvanceRatioThrusters(PropellerThrusters):
    """``advance_ratio``: four-quadrant C_T*(beta), C_Q*(beta), no states, shaft speed [rev/s] in.

    ``A_T``, ``B_T``, ``A_Q``, ``B_Q``: Fourier coefficients (k = 0..h-1) of
    ``C_T*(beta) = sum A_T[k] cos(k beta) + B_T[k] sin(k beta)`` (and C_Q*); default
    the odd-harmonic fit described in the module text.
    """

    NAME = "advance_ratio"
    law = "rda_core.laws.propellers:advance_ratio"
    signals_law = "rda_core.laws.propellers:advance_ratio_signals"
    STATES = ()
    INPUT = ("n", "rev/s")
    DRIVE_KIND = 2
    PARAMS = {**_PROP,
              "K_T0": (0.45, "-", "for the default fit: K_T(J) = K_T0 - a_T J (n > 0, u_a >= 0)"),
              "K_Q0": (0.07, "-", "for the default fit"),
              "a_T": (0.5, "-", "for the default fit"),
              "a_Q": (0.055, "-", "for the default fit"),
              "c_max": (41.0, "rev/s", "shaft speed rating (calibrated by default_for)")}

    def __init__(self, names=("T1",), T=None, command_limits=None, thrust_curve=None, coefficients=None,
                 **params):
        self._coef = None if coefficients is None else np.asarray(coefficients, dtype=float)
        self._init_args = coefficients
        p = {k: float(params.get(k, v[0])) for k, v in self.PARAMS.items()}
        if self._coef is None:
            self._coef = fit_four_quadrant(p["K_T0"], p["a_T"], p["K_Q0"], p["a_Q"])
        if self._coef.ndim != 2 or self._coef.shape[0] != 4:
            raise ConfigurationError("coefficients must be 4 rows (A_T, B_T, A_Q, B_Q) of h harmonics")
        super().__init__(names, T, command_limits, thrust_curve, **params)

    def with_params(self, **changes):
        changes.setdefault("coefficients", self._init_args)
        return super().with_params(**changes)

    def constants(self):
        p = self.params
        return np.concatenate([[p["w"], p["rho"], p["D"], self._coef.shape[1]], self._coef.ravel()])

    def nominal(self):
        p = self.params
        return p["rho"], p["D"], *k_coefficients(self._coef, 0.0)

    def K_T(self, J):
        """K_T(J) for n > 0 (the first and fourth quadrants)."""
        return k_coefficients(self._coef, J)[0]


def four_quadrant_values(coef, beta):
    beta = np.asarray(beta, dtype=float)
    k = np.arange(coef.shape[1])
    c, s = np.cos(np.multiply.outer(beta, k)), np.sin(np.multiply.outer(beta, k))
    return c @ coef[0] + s @ coef[1], c @ coef[2] + s @ coef[3]


def k_coefficients(coef, J):
    """(K_T, K_Q) at advance ratio J for n > 0: K = (pi/8)(J^2 + 0.49 pi^2) C*(atan(J / 0.7 pi))."""
    J = np.asarray(J, dtype=float)
    ct, cq = four_quadrant_values(coef, np.arctan2(J, 0.7 * np.pi))
    f = np.pi / 8 * (J * J + 0.49 * np.pi ** 2)
    return f * ct, f * cq


@lru_cache(maxsize=16)
def _fit_cached(kt0, a_t, kq0, a_q, h):
    beta = np.linspace(-np.pi, np.pi, 721)
    c, s = np.cos(beta), np.sin(beta)
    g = 8.0 / (0.49 * np.pi ** 3)
    target_t = g * (kt0 * np.abs(c) * c - 0.7 * np.pi * a_t * np.abs(c) * s)
    target_q = g * (kq0 * np.abs(c) * c - 0.7 * np.pi * a_q * np.abs(c) * s)
    ks = np.arange(1, h, 2)
    basis = np.hstack([np.cos(np.multiply.outer(beta, ks)), np.sin(np.multiply.outer(beta, ks))])
    # bollard (beta = 0, pi) matched exactly: a heavy weight there
    wts = np.ones_like(beta)
    wts[np.isclose(np.abs(beta), 0.0) | np.isclose(np.abs(beta), np.pi)] = 1e3
    out = np.zeros((4, h))
    for row, target in ((0, target_t), (2, target_q)):
        sol = np.linalg.lstsq(basis * wts[:, None], target * wts, rcond=None)[0]
        out[row, ks] = sol[:len(ks)]
        out[row + 1, ks] = sol[len(ks):]
    return out


def fit_four_quadrant(kt0, a_t, kq0, a_q, h=6):
    """Odd-harmonic (1, 3, 5) Fourier fit (4, h) of the antisymmetric extension of linear K_T(J), K_Q(J)."""
    return _fit_cached(float(kt0), float(a_t), float(kq0), float(a_q), int(h)).copy()


class MotorLagThrusters(PropellerThrusters):
    """``motor_lag``: tau_m n' + n = K_m V, T = K_T n|n|; state n, voltage in."""

    NAME = "motor_lag"
    law = "rda_core.laws.propellers:motor_lag"
    signals_law = "rda_core.laws.propellers:motor_lag_signals"
    STATES = (("n", "rev/s", 1e-4),)
    DRIVE_KIND = 3
    PARAMS = {"tau_m": (0.05, "s", "electromechanical time constant"),
              "K_m": (41.0 / 36.0, "rev/(s V)", "steady speed per volt (calibrated by default_for)"),
              "K_T": (1024.0 * 0.1 ** 4 * 0.45, "N s^2", "T = K_T n|n| (rho D^4 K_T0)"),
              "K_Q": (1024.0 * 0.1 ** 5 * 0.07, "N m s^2", "Q = K_Q n|n| (rho D^5 K_Q0)"),
              "c_max": (36.0, "V", "supply voltage"),
              "rho": _PROP["rho"], "D": _PROP["D"]}

    def constants(self):
        p = self.params
        return [p["tau_m"], p["K_m"], p["K_T"], p["K_Q"]]

    def _rates(self):
        return np.array([-1.0 / self.params["tau_m"]])

    def settling_time(self):
        return 40 * self.params["tau_m"]


class FirstOrderPropeller(FirstOrderThrusters):
    """``first_order``: the toolbox's K / (T_c s + 1) (:class:`FirstOrderThrusters`, same law)."""

    NAME = "first_order"
    DRIVE_KIND = 4
    PARAMS = {"time_constant": (0.02, "s", "lag T_c"), "gain": (0.97, "-", "static gain K"),
              "max_force": (80.0, "N", "command limit (RDA's assumption for RRC ROV II)")}

    def __init__(self, names=("T1",), T=None, command_limits=None, time_constant=0.02, gain=0.97,
                 max_force=80.0):
        n = len(tuple(names))
        lim = np.tile([-max_force, max_force], (n, 1)) if command_limits is None else command_limits
        super().__init__(names, time_constant, gain, lim)
        self.T = T

    @classmethod
    def default_for(cls, vehicle="rrc_rov2", **overrides):
        from rda_core import vehicles
        veh = vehicles.load(vehicle) if isinstance(vehicle, str) else vehicle
        if getattr(veh.params, "thruster_model", None) is not None:
            raise ConfigurationError(f"{veh.name!r} has thrust-curve thrusters, not a first-order lag")
        p = veh.params
        args = dict(time_constant=p.time_constant, gain=p.gain, command_limits=veh.input_limits)
        args.update(overrides)
        return cls(names=p.thruster_names, T=veh.T, **args)

    def steady_thrust(self, command, u_a=0.0):
        """Steady thrust ``gain sat(c)`` [N] (no torque in this model: 0; the flow ``u_a`` plays no part)."""
        c, _ = np.broadcast_arrays(np.asarray(command, dtype=float), np.asarray(u_a, dtype=float))
        T = self.gain * np.clip(c, self.input_limits[0, 0], self.input_limits[0, 1])
        return (float(T), 0.0) if c.ndim == 0 else (T, np.zeros_like(T))

    def thrust_range(self):
        return tuple(self.gain * self.input_limits[0])

    def signals(self, t, X, U, XV):
        """Thrust only (``{"T": X}``): this model has no shaft."""
        return {"T": np.asarray(X, dtype=float).reshape(len(np.atleast_1d(t)), -1)}

    def drive_interface(self):
        return (4, 1, -1, -1, 0.0, 1.0, 0.0, 0.0, 1.0)

    def nominal(self):
        return 1024.0, 0.1, 0.45, 0.07


# ---------------------------------------------------------------------- default parameter sets
_T200 = {"rho": 1000.0, "D": 0.076, "K_T0": 0.35, "K_Q0": 0.05, "a_T": 0.4, "a_Q": 0.04, "w": 0.05,
         "R": 0.1, "L": 1.0e-4, "K_t": 0.024, "K_b": 0.024, "J": 5.0e-5, "K_f": 2.0e-5, "i_max": 30.0,
         "P_max": 500.0, "c_max": 16.0}
_RRC_TARGET = 0.97 * 80.0


@lru_cache(maxsize=32)
def _defaults_cached(name, key):
    if key == "bluerov2_heavy":
        base = dict(_T200)
        target = None            # the curve sets the steady thrust; physical limits are the T200's
    else:
        base = {}
        target = _RRC_TARGET
    cls = {"ambient_flow": AmbientFlowThrusters, "axial_flow": AxialFlowThrusters,
           "shaft": ShaftOneStateThrusters, "advance_ratio": AdvanceRatioThrusters,
           "motor_lag": MotorLagThrusters, "shaft_two": ShaftTwoStateThrusters}[name]
    keep = {k: v for k, v in base.items() if k in cls.PARAMS}
    if name == "shaft":
        rho, D = base.get("rho", 1024.0), base.get("D", 0.1)
        J = base.get("J", 8.0e-4)
        kt0, kq0 = base.get("K_T0", 0.45), base.get("K_Q0", 0.07)
        keep = {"alpha": rho * D ** 5 * kq0 / (2 * math.pi * J), "beta": 1.0 / (2 * math.pi * J),
                "C_t": rho * D ** 4 * kt0, "C_q": rho * D ** 5 * kq0, "rho": rho, "D": D,
                "P_max": base.get("P_max", 500.0), "c_max": 0.6 if key == "bluerov2_heavy" else 2.4}
    if name == "motor_lag":
        rho, D = base.get("rho", 1024.0), base.get("D", 0.1)
        keep = {"K_T": rho * D ** 4 * base.get("K_T0", 0.45), "K_Q": rho * D ** 5 * base.get("K_Q0", 0.07),
                "rho": rho, "D": D, "c_max": base.get("c_max", 36.0)}
    if name == "axial_flow":
        keep.update(_axial_geometry(keep))
    model = cls(**keep)
    if name == "axial_flow":
        # effective blade area: the bollard thrust at the ambient-flow design speed is the rating
        t_rated = target if target is not None else 30.0
        rho, D = keep.get("rho", 1024.0), keep.get("D", 0.1)
        n_d = math.sqrt(t_rated / (rho * D ** 4 * keep.get("K_T0", 0.45 if key != "bluerov2_heavy" else 0.35)))
        a_p = math.pi * D * D / 4
        up = _flow_speed(t_rated, model.params["d_f0"], model.params["d_f"])
        p1 = model.with_params(A_b=1.0)
        pv, xv = p1._single(0.0, True)
        t1 = p1._evaluate(pv, xv, np.array([0.0, n_d, up]), 0.0)[1][0]
        keep["A_b"] = t_rated / t1
        del a_p
        model = cls(**keep)
    if target is not None:
        z = model._command_for(target, 0.0)
        c = abs(float(z[-1]))
        if name == "motor_lag":
            n_max = abs(float(z[0]))
            keep["K_m"] = n_max / keep["c_max"]
        else:
            keep["c_max"] = c
    elif name == "motor_lag":
        keep["K_m"] = math.sqrt(60.0 / keep["K_T"]) / keep["c_max"]
    elif name == "advance_ratio":
        keep["c_max"] = 60.0
    return tuple(sorted(keep.items()))


def _axial_geometry(keep):
    D, rho = keep.get("D", 0.1), keep.get("rho", 1024.0)
    a_p = math.pi * D * D / 4
    return {"theta_p": math.atan(D / (2 * math.pi * 0.35 * D)), "m_f": rho * a_p * D, "d_f": 2.0 * rho * a_p,
            "d_f0": 0.5}


def _flow_speed(thrust, d0, d):
    # steady bollard flow: d0 u + d u^2 = T
    return (-d0 + math.sqrt(d0 * d0 + 4 * d * thrust)) / (2 * d)


def _defaults(name, key):
    return dict(_defaults_cached(name, key))


def default_parameters(cls, parameter_set="rrc_rov2"):
    """The constants of model class ``cls`` in a parameter set (``"rrc_rov2"`` or ``"bluerov2_heavy"``).

    Those :meth:`PropellerThrusters.default_for` uses (calibrated as the module text says),
    without names, axes or thrust curve.

    Returns
    -------
    dict
        name -> value, units of ``cls.PARAMS``.
    """
    if parameter_set not in ("rrc_rov2", "bluerov2_heavy"):
        raise ConfigurationError(f"unknown parameter set {parameter_set!r}; choose 'rrc_rov2' or 'bluerov2_heavy'")
    return _defaults(getattr(cls, "_KEY", cls.NAME), parameter_set)


__all__ = ["PropellerThrusters", "AmbientFlowThrusters", "AxialFlowThrusters", "ShaftOneStateThrusters",
           "ShaftTwoStateThrusters", "AdvanceRatioThrusters", "MotorLagThrusters", "FirstOrderPropeller",
           "T200_CURVE", "SIGNAL_UNITS", "fit_four_quadrant", "k_coefficients", "default_parameters"]
