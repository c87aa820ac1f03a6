"""The simulation engine: ``rda.simulate``.

Integrates any model of the protocol (see :mod:`rda_core.model`) with
:func:`scipy.integrate.solve_ivp` (RK45, RK23, DOP853, Radau, BDF, LSODA) or
a fixed-step classical Runge-Kutta 4 (``method="RK4"``).

The default method is LSODA: the thruster lag (0.02 s) makes the closed loop
stiff next to its slow position dynamics (heave period ~200 s), which pins an
explicit method such as RK45 to steps of a few hundredths of a second
(~10,000 evaluations per 100 s), while LSODA switches to BDF and takes a few
hundred (see ``benchmarks/bench_core.py``).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from rda_core import arguments as A
from rda_core.environment import Current
from rda_core.errors import (
    ConfigurationError,
    SimulationCancelled,
    SimulationError,
    SingularityError,
    UnknownSignalError,
)
from rda_core.kinematics import COS_THETA_MIN
from rda_core.model import Plant
from rda_core.names import ETA_NAMES, NU_NAMES, TAU_NAMES, TAU_UNITS

DEFAULT_METHOD = "LSODA"
SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
METHODS = SOLVE_IVP_METHODS + ("RK4",)
#: |state| above this is reported as divergence
DIVERGENCE_LIMIT = 1e8
#: longest simulation accepted [s] (about 115 days; longer runs are almost surely a typo)
MAX_T_FINAL = 1e7
#: shortest simulation accepted [s] (shorter runs are below any solver's useful step)
MIN_T_FINAL = 1e-6
#: smallest rtol accepted: scipy silently raises smaller values to 100 * machine epsilon
MIN_RTOL = 100 * np.finfo(float).eps
#: largest rtol accepted (a relative tolerance above 10 % gives no accuracy at all)
MAX_RTOL = 0.1
#: most output points and most fixed RK4 steps of one run
MAX_POINTS = 1_000_001
MAX_STEPS = 1e8
#: largest magnitude of an input or initial state (no vehicle commands or reaches 1e9 of anything)
MAX_MAGNITUDE = 1e9


def build_plant(model, controller=None, actuators="default", current: Current | None = None,
                disturbance: Callable | None = None, *, thrusters=None, thruster_controller=None,
                guidance=None) -> Plant:
    """Compose the plant :func:`simulate` integrates.

    Parameters
    ----------
    model : model or Plant
    controller : controller, optional
    actuators : "default", None or actuator block
        ``"default"`` takes the vehicle's own thruster dynamics
        (``model.default_actuators()``, if it declares one); ``None`` makes
        the commands the vehicle's inputs (ideal actuators).
    current : Current, optional
    disturbance : callable, optional
        ``disturbance(t, eta, nu) -> (6,)`` external body force [N, N m]: the
        plant then takes 6 external forces after its input.
    thrusters : actuator block, optional
        Another name for ``actuators`` (a thruster model).
    thruster_controller : drive block, optional
        A thruster controller between the controller's thrust demands and the
        thrusters (shaft-speed, torque or power control).
    guidance : guidance, optional
        Path-following guidance (``rda.guidance.LineOfSight``) whose set points
        feed ``controller`` (``guidance.guide(controller)``).
    """
    if thrusters is not None:
        if not (isinstance(actuators, str) and actuators == "default"):
            raise ConfigurationError("give the thruster model as thrusters= or actuators=, not both")
        actuators = thrusters
    if isinstance(model, Plant):
        if controller is not None or current is not None or disturbance is not None or thruster_controller \
                or guidance is not None:
            raise ConfigurationError("pass controller and current when building the Plant, not to simulate")
        return model
    if guidance is not None:
        if controller is None:
            raise ConfigurationError("guidance needs a controller to feed its set points to")
        if not callable(getattr(guidance, "guide", None)):
            raise ConfigurationError(f"guidance must be path-following guidance (rda.guidance.LineOfSight), "
                                     f"got {type(guidance).__name__}")
        controller = guidance.guide(controller)
    if disturbance is not None and not callable(disturbance):
        raise ConfigurationError("disturbance must be a callable (t, eta, nu) -> 6 forces/moments")
    if isinstance(actuators, str):
        if actuators != "default":
            raise ConfigurationError(f"actuators must be 'default', None or a block, got {actuators!r}")
        make = getattr(model, "default_actuators", None)
        actuators = make() if make is not None else None
        make_drive = getattr(model, "default_thruster_controller", None)
        if thruster_controller is None and make_drive is not None:
            thruster_controller = make_drive()          # the file's [thrusters] controller, with its model
    return Plant(model, actuators=actuators, controller=controller, current=current,
                 external_force=disturbance is not None, drive=thruster_controller)


def _input_function(plant, inputs, setpoint, t_final, disturbance=None):
    """A function ``(t, x) -> ndarray`` of plant inputs, and whether it is constant."""
    n = len(plant.input_names) - (6 if disturbance is not None else 0)
    value = setpoint if plant.controller is not None else inputs
    if plant.controller is None and setpoint is not None:
        raise ConfigurationError("a setpoint needs a controller")
    if plant.controller is not None and inputs is not None:
        raise ConfigurationError("with a controller give the setpoint, not open-loop inputs")
    name = "setpoint" if plant.controller is not None else "inputs"
    if value is None:
        const = np.zeros(n)
        base, constant = (lambda t: const), True
    elif callable(value):
        def base(t):
            out = A.array(f"the {name} function's value", value(t), bound=MAX_MAGNITUDE).reshape(-1)
            if out.shape != (n,):
                raise ConfigurationError(f"the {name} function must return {n} values, got {out.shape[0]}")
            return out
        base(0.0)
        constant = False
    else:
        arr = A.array(name, value, bound=MAX_MAGNITUDE).reshape(-1)
        if arr.shape != (n,):
            raise ConfigurationError(f"{name} needs {n} values ({', '.join(plant.input_names[:n])}), "
                                     f"got {arr.shape[0]}")
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError(f"{name} must be finite, got {arr.tolist()}")
        base, constant = (lambda t: arr), True
    if disturbance is None:
        return (lambda t, x: base(t)), constant

    def with_force(t, x):
        d = np.asarray(disturbance(t, x[6:12], x[0:6]), dtype=float).reshape(-1)
        if d.shape != (6,) or not np.all(np.isfinite(d)):
            raise SimulationError(f"the disturbance must return 6 finite forces/moments at t = {t:.6g} s, got {d}",
                                  t=t)
        return np.concatenate([base(t), d])
    return with_force, False


def simulate(model, t_final: float, x0: ArrayLike | None = None, *, inputs: ArrayLike | Callable | None = None,
             controller=None, setpoint: ArrayLike | Callable | None = None, actuators="default",
             current: Current | None = None, disturbance: Callable | None = None, thrusters=None,
             thruster_controller=None, guidance=None, method: str = DEFAULT_METHOD, rtol: float = 1e-3,
             atol: float | ArrayLike | None = None, max_step: float = math.inf, t_eval: ArrayLike | None = None,
             n_points: int | None = None, dt: float = 0.005, progress: Callable[[float], None] | None = None,
             cancel=None) -> SimulationResult:
    """Simulate a model, open loop or closed loop.

    Parameters
    ----------
    model : model or Plant
        A vehicle (``rda.vehicles.load(...)``), or a :class:`~rda_core.model.Plant`.
    t_final : float
        Duration [s], > 0.
    x0 : array_like, optional
        Initial state of the vehicle alone (its ``state_names``) or of the
        whole plant; default ``default_state()``.
    inputs : array_like or callable, optional
        Open loop: the commands (thruster commands [N] for matrix vehicles), a
        constant vector or a function of time ``t -> vector``.  Default zeros.
    controller : controller block, optional
        E.g. :class:`rda_core.control.PID`.
    setpoint : array_like or callable, optional
        Closed loop: eta_d ``[x, y, z, phi, theta, psi]`` [m, rad], constant
        or a function of time.
    actuators : "default", None or actuator block
        See :func:`build_plant`.
    current : Current, optional
    disturbance : callable, optional
        External body-frame force ``disturbance(t, eta, nu) -> (6,)`` [N, N m]
        added to the thrusters' tau, e.g. a fitted tether force
        (``rda.design.FittedTetherForce(...).disturbance``).  Matrix vehicles.
    thrusters, thruster_controller : blocks, optional
        A thruster model (another name for ``actuators``) and a thruster
        controller between the controller and it; see :func:`build_plant`.
    guidance : guidance, optional
        Path following (``rda.guidance.LineOfSight``) in front of ``controller``;
        the set point (default zeros) is then an offset on the guidance's.
    method : str
        One of :data:`METHODS`; default :data:`DEFAULT_METHOD`.
    rtol : float
    atol : float or array_like, optional
        Default: the per-state tolerances the blocks declare
        (1e-6 for velocities, positions and angles, 1e-4 N for thruster forces).
    max_step : float
        Largest step [s].
    t_eval : array_like, optional
        Output times; default ``n_points`` evenly spaced (0.1 s apart, at
        most 5001 and at least 101 points).
    dt : float
        Step of ``method="RK4"`` [s] (output times are hit exactly).
    progress : callable, optional
        ``progress(fraction)`` called as time advances (every 1 % or so).
    cancel : threading.Event, optional
        Set it to stop the run: :class:`SimulationCancelled` is raised.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        Divergence (NaN, inf, or a state beyond 1e8), a singular attitude, or
        an integrator failure, with the time and the offending state.
    SimulationCancelled
    ConfigurationError
        Inconsistent arguments.
    """
    t_final = A.real("t_final", t_final, low=MIN_T_FINAL, high=MAX_T_FINAL, unit="s")
    if not isinstance(method, str) or method not in METHODS:
        raise ConfigurationError(f"unknown method {method!r}; choose from {', '.join(METHODS)}")
    rtol = A.real("rtol", rtol, low=MIN_RTOL, high=MAX_RTOL)
    max_step = A.real("max_step", max_step, low=0.0, low_open=True, allow_inf=True, unit="s")
    if t_final / max_step > MAX_STEPS:
        raise ConfigurationError(f"max_step = {max_step:g} s needs more than {MAX_STEPS:g} steps over {t_final:g} s: "
                                 f"choose max_step >= {t_final / MAX_STEPS:.3g} s")
    progress = A.callback("progress", progress)
    cancel = A.callback("cancel", cancel, "is_set")
    if method == "RK4":
        dt = A.real("dt", dt, low=0.0, low_open=True, unit="s")
        if t_final / dt > MAX_STEPS:
            raise ConfigurationError(f"dt = {dt:g} s needs {t_final / dt:.3g} RK4 steps over {t_final:g} s; "
                                     f"RDA takes at most {MAX_STEPS:g}: choose dt >= {t_final / MAX_STEPS:.3g} s")
    plant = build_plant(model, controller, actuators, current, disturbance, thrusters=thrusters,
                        thruster_controller=thruster_controller, guidance=guidance)
    names = plant.state_names
    y0 = _initial_state(plant, x0)
    u_of, _ = _input_function(plant, inputs, setpoint, t_final, disturbance)
    t_eval = _output_times(t_final, t_eval, n_points)
    if atol is None:
        atol = np.asarray(plant.default_atol, dtype=float)
    else:
        atol = A.array("atol", atol)
        if atol.ndim and atol.shape != (len(names),):
            raise ConfigurationError(f"atol needs one value per state ({len(names)}), got {atol.shape[0]}")
        if np.any(atol <= 0):
            raise ConfigurationError(f"atol must be > 0, got {atol.tolist()}")

    kernel = plant.kernel()
    state = {"next": 0.0, "nfev": 0}
    step_report = 0.01 * t_final

    def fun(t, y):
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"simulation cancelled at t = {t:.3f} s")
        if progress is not None and t >= state["next"]:
            state["next"] = t + step_report
            progress(min(t / t_final, 1.0))
        state["nfev"] += 1
        d = kernel(t, y, u_of(t, y))
        if not np.isfinite(d.sum()) or (not state["nfev"] % 16 and np.abs(y).max() > DIVERGENCE_LIMIT):
            _report_failure(t, y, d, names)
        return d

    start = time.perf_counter()
    try:
        if method == "RK4":
            t_out, X, nfev, message = _rk4(fun, y0, t_eval, dt)
        else:
            from scipy.integrate import solve_ivp  # deferred: scipy.integrate costs ~0.2 s to import
            sol = solve_ivp(fun, (0.0, float(t_final)), y0, method=method, t_eval=t_eval,
                            rtol=rtol, atol=atol, max_step=max_step,
                            **_jacobian_option(plant, method, u_of, disturbance))
            if sol.status < 0:
                raise SimulationError(f"integrator {method} failed at t = {sol.t[-1]:.6g} s: {sol.message}",
                                      t=float(sol.t[-1]) if sol.t.size else 0.0)
            t_out, X, nfev, message = sol.t, sol.y.T, sol.nfev, sol.message
    except SingularityError as exc:
        raise SimulationError(f"{exc}", t=None, state="theta") from exc
    wall = time.perf_counter() - start
    _check_divergence(t_out, X, names)
    if progress is not None:
        progress(1.0)
    return SimulationResult(plant, t_out, X, u_of, method=method, nfev=nfev, wall_time=wall,
                            message=message, rtol=rtol)


def _jacobian_option(plant, method, u_of, disturbance):
    """``{"jac": J}`` for the implicit methods: the plant's compiled Jacobian (:meth:`Plant.jacobian_kernel`).

    LSODA, BDF and Radau otherwise difference the right-hand side themselves, one call
    into Python per state and Jacobian; with propeller thrusters, whose ``n|n|`` laws make
    the solver refresh its Jacobian at every shaft reversal, those calls are most of the
    run.  Not with a disturbance (it depends on the state outside the compiled plant)
    or a Python model.
    """
    jac = plant.jacobian_kernel() if method in ("LSODA", "BDF", "Radau") and disturbance is None else None
    if jac is None:
        return {}
    return {"jac": lambda t, y: jac(t, y, u_of(t, y))}


def _initial_state(plant, x0):
    full = plant.default_state()
    if x0 is None:
        return full
    x0 = A.array("x0", x0, bound=MAX_MAGNITUDE).reshape(-1)
    nv = len(plant.vehicle.state_names)
    if x0.shape[0] == nv:
        full[:nv] = x0
    elif x0.shape[0] == full.shape[0]:
        full = x0.copy()
    else:
        raise ConfigurationError(
            f"x0 needs {nv} vehicle states or {full.shape[0]} plant states, got {x0.shape[0]}")
    if not np.all(np.isfinite(full)):
        raise ConfigurationError("x0 must be finite")
    return full


def _output_times(t_final, t_eval, n_points):
    if t_eval is not None:
        t_eval = A.array("t_eval", t_eval)
        if t_eval.ndim != 1 or t_eval.size < 2 or np.any(np.diff(t_eval) <= 0) \
                or t_eval[0] < 0 or t_eval[-1] > t_final:
            raise ConfigurationError("t_eval must be increasing times within [0, t_final]")
        return t_eval
    if n_points is None:
        n_points = int(min(max(101, round(t_final / 0.1) + 1), 5001))
    n_points = A.count("n_points", n_points, 2, MAX_POINTS)
    return np.linspace(0.0, float(t_final), n_points)


def _rk4(fun, y0, t_eval, dt):
    """Classical RK4 with steps <= dt that land on every output time."""
    y = np.array(y0, dtype=float)
    t = float(t_eval[0])
    out = [y.copy()]
    nfev = 0
    for t_next in t_eval[1:]:
        n_sub = max(1, math.ceil((t_next - t) / dt - 1e-9))
        h = (t_next - t) / n_sub
        for _ in range(n_sub):
            k1 = np.asarray(fun(t, y))
            k2 = np.asarray(fun(t + h / 2, y + h / 2 * k1))
            k3 = np.asarray(fun(t + h / 2, y + h / 2 * k2))
            k4 = np.asarray(fun(t + h, y + h * k3))
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
            nfev += 4
        t = float(t_next)
        out.append(y.copy())
    return np.asarray(t_eval, dtype=float), np.array(out), nfev, "fixed-step RK4 finished"


def _report_failure(t, y, d, names):
    """Raise the SimulationError that explains a non-finite derivative or a diverged state."""
    if "theta" in names and not np.all(np.isfinite(d)):
        theta = float(y[names.index("theta")])
        if abs(math.cos(theta)) < COS_THETA_MIN:
            raise SimulationError(
                f"singular attitude at t = {t:.6g} s: theta = {math.degrees(theta):.4f} deg, where the "
                "Euler-angle kinematics are singular (+-90 deg); use the quaternion attitude state instead",
                t=t, state="theta")
    _check_divergence(np.array([t]), y[None, :], names)
    bad = next(i for i, v in enumerate(d) if not math.isfinite(v))
    raise SimulationError(f"simulation diverged: derivative of state {names[bad]!r} is {d[bad]} "
                          f"at t = {t:.6g} s", t=t, state=names[bad])


def _check_divergence(t, X, names):
    bad = ~np.isfinite(X) | (np.abs(X) > DIVERGENCE_LIMIT)
    if bad.any():
        k, i = np.argwhere(bad)[0]
        raise SimulationError(
            f"simulation diverged: state {names[i]!r} = {X[k, i]:.3g} at t = {t[k]:.6g} s",
            t=float(t[k]), state=names[i])


def text_or_file(text: str, path=None):
    """Return ``text`` when ``path`` is None, else write it there (UTF-8) and return None."""
    if path is None:
        return text
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return None


class SimulationResult:
    """What :func:`simulate` returns.

    Attributes
    ----------
    t : ndarray (n,)  [s]
    x : ndarray (n, n_states)
    state_names, state_units : tuple of str
    method : str
    nfev : int  right-hand-side evaluations
    wall_time : float  integration time [s]
    plant : Plant

    Signals are looked up by name: ``res["z"]`` (a state), ``res["c_T1"]``
    (a command), ``res["F_T1"]`` (a thruster force), ``res["X"]`` (tau),
    ``res["x_d"]`` (a set point).
    """

    def __init__(self, plant, t, x, input_function, *, method, nfev, wall_time, message, rtol):
        self.plant = plant
        self.t = np.asarray(t)
        self.x = np.asarray(x)
        self.state_names = plant.state_names
        self.state_units = plant.state_units
        self.method = method
        self.nfev = int(nfev)
        self.wall_time = wall_time
        self.message = message
        self.rtol = rtol
        self._input_function = input_function
        self._index = {n: i for i, n in enumerate(self.state_names)}

    def __repr__(self):
        return (f"<SimulationResult {len(self.t)} samples to t = {self.t[-1]:g} s, {self.method}, "
                f"{self.nfev} evaluations, {self.wall_time * 1e3:.1f} ms>")

    # ------------------------------------------------------------------ signals
    @cached_property
    def inputs(self):
        """The plant input (set point or open-loop commands) at each output time (n, m)."""
        return np.array([self._input_function(float(t), x) for t, x in zip(self.t, self.x)]).reshape(len(self.t), -1)

    @cached_property
    def _outputs(self):
        return self.plant.outputs(self.t, self.x, self.inputs)

    @property
    def commands(self):
        """Commands entering the actuators (n, n_cmd), before saturation."""
        return self._outputs["commands"]

    @property
    def forces(self):
        """The vehicle's inputs (thruster forces [N] for matrix vehicles), (n, n_in)."""
        return self._outputs["inputs"]

    @property
    def tau(self):
        """Generalised force ``T f`` (n, 6) [N, N m], or None."""
        return self._outputs.get("tau")

    @property
    def eta(self):
        """Positions and Euler angles (n, 6) [m, rad] of a 6-DOF vehicle."""
        return self.x[:, [self._index[n] for n in ETA_NAMES]]

    @property
    def nu(self):
        """Body velocities (n, 6) [m/s, rad/s] of a 6-DOF vehicle."""
        return self.x[:, [self._index[n] for n in NU_NAMES]]

    def columns(self):
        """All signals as ``[(name, unit, array), ...]`` in export order."""
        cols = [("t", "s", self.t)]
        cols += [(n, u, self.x[:, i]) for i, (n, u) in enumerate(zip(self.state_names, self.state_units))]
        src = self.plant.command_source
        if self.plant.controller is not None:
            cols += [(n, u, self.inputs[:, i]) for i, (n, u) in
                     enumerate(zip(self.plant.input_names, self.plant.input_units))]
            cols += [(n, u, self.commands[:, i]) for i, (n, u) in
                     enumerate(zip(src.input_names, src.input_units))]
        else:
            cols += [(n, u, self.commands[:, i]) for i, (n, u) in
                     enumerate(zip(src.input_names, src.input_units))]
        drive = self.plant.drive
        if drive is not None:
            out = self._outputs["drive"]
            cols += [(n, u, out[:, i]) for i, (n, u) in enumerate(zip(drive.output_names, drive.output_units))]
        if self.plant.actuators is not None:
            veh = self.plant.vehicle
            cols += [(f"in_{n}" if n in self._index else n, u, self.forces[:, i])
                     for i, (n, u) in enumerate(zip(self.plant.actuators.output_names, veh.input_units))
                     if n not in self._index]
        if self.tau is not None:
            for i, (n, u) in enumerate(zip(TAU_NAMES, TAU_UNITS)):
                cols.append((n, u, self.tau[:, i]))
        return cols

    def __getitem__(self, name):
        if name in self._index:
            return self.x[:, self._index[name]]
        for n, _, arr in self.columns():
            if n == name:
                return arr
        raise UnknownSignalError(f"no signal {name!r}; available: {', '.join(n for n, _, _ in self.columns())}")

    def units(self, name):
        """Unit of a signal."""
        for n, u, _ in self.columns():
            if n == name:
                return u
        raise UnknownSignalError(f"no signal {name!r}")

    # ------------------------------------------------------------------ export
    def to_csv(self, path=None):
        """Write (or return, when ``path`` is None) a CSV with a ``name [unit]`` header row."""
        cols = self.columns()
        header = ",".join(f"{n} [{u}]" for n, u, _ in cols)
        data = np.column_stack([a for _, _, a in cols])
        lines = [header] + [",".join(repr(float(v)) for v in row) for row in data]
        text = "\n".join(lines) + "\n"
        return text_or_file(text, path)

    def to_json(self, path=None):
        """Write (or return) JSON: ``{"meta": {...}, "signals": {name: {"unit", "values"}}}``."""
        doc = {
            "meta": {"method": self.method, "rtol": self.rtol, "nfev": self.nfev,
                     "vehicle": getattr(self.plant.vehicle, "name", "")},
            "signals": {n: {"unit": u, "values": a.tolist()} for n, u, a in self.columns()},
        }
        text = json.dumps(doc)
        return text_or_file(text, path)
