"""Manual mode: a vehicle piloted in real time, with assists.

A pilot gives four demands in [-1, 1] (surge, sway, heave, yaw), a
joystick's or keyboard's.  Each is scaled by the vehicle's thrust capacity in
that body DOF (the largest force or moment no thruster exceeds its range for,
:meth:`rda_core.control._base.SaturatingAllocation.dof_authority`), so a
full deflection asks for all the vehicle can give there::

    tau_p = [d_surge X_max, d_sway Y_max, d_heave Z_max, 0, 0, d_yaw N_max]
    f_p   = A tau_p                 (allocation to the thrusters, A from the vehicle's T)

Assists the pilot switches on hold a DOF while its stick is released, at the
value it had when the stick was released:

* depth hold: z, while the heave demand is zero;
* heading hold: psi, while the yaw demand is zero;
* station keeping on release: x, y, z and psi, while all four demands are zero.

The held DOFs are controlled by a controller of :mod:`rda_core.control`
(default ``PID.default_for(vehicle)``, the paper's PID law with gains from the
vehicle's M, D and thrust) restricted to those DOFs, so it gives no force in
the pilot's DOFs; its thruster forces ``f_a`` add to the pilot's, and the sum
goes through the thrusters' force-to-command map to the actuators (their lag
and saturation are the plant's)::

    c = map(f_p + f_a),     x' = plant kernel(t, x, c)

Integration
-----------
The simulation advances in ticks of ``tick`` seconds of wall-clock time,
``tick * real_time`` seconds of simulated time each, by a fixed-step
classical Runge-Kutta 4 over the plant's compiled single-state kernel
(:meth:`rda_core.model.Plant.kernel`) with the assist's law evaluated in the
same right-hand side.  We chose a fixed step over ``solve_ivp``: a tick then
costs a bounded, known number of evaluations (what real time needs), and the
step ``h <= min(0.01 s, 1 / max|lambda|)`` over the actuators' stiff rates
(``|lambda h| <= 1``, inside RK4's stability interval of 2.78 on the real
axis; the RRC ROV II's 0.02 s thruster lag gives 0.01 s) is small against the
vehicle's time constants.  The demands and the held set points are constant
over a tick.

:class:`RealTimeClock` turns wall-clock time into ticks due (catching up a
few late ticks, never more than ``max_catch_up`` at once) and measures the
achieved real-time factor.

Example
-------
>>> import rda_core as rda
>>> from rda_core.piloting import Assists, PilotSimulator
>>> sim = PilotSimulator(rda.vehicles.load("rrc_rov2"), assists=Assists(depth_hold=True))
>>> sim.set_demand(surge=1.0)
>>> sim.step(40)          # 2 s of simulated time at real_time=1
>>> sim.eta[0] > 0        # moved north (bow north at the start)
True
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from rda_core import jit
from rda_core.control import _base as B
from rda_core.control.pid import PID
from rda_core.errors import ConfigurationError, SimulationError
from rda_core.guidance.path import frame
from rda_core.names import ETA_NAMES, STATE_NAMES, TAU_NAMES, TAU_UNITS
from rda_core.simulation import build_plant

#: the pilot's axes, in the order of :attr:`PilotSimulator.demand`
AXES = ("surge", "sway", "heave", "yaw")
#: the body DOF (index in tau) each axis drives
AXIS_DOFS = (0, 1, 2, 5)
#: the DOF (in eta) held by each assist
DEPTH, HEADING = "z", "psi"
STATION = ("x", "y", "z", "psi")
#: the longest RK4 step [s]
MAX_STEP = 0.01
#: longest chord of the pipe's trace for the per-tick errors [m]
TRACE_CHORD = 0.1
#: wall-clock tick [s] and the real-time multiples' range
DEFAULT_TICK = 0.05
REAL_TIME_RANGE = (0.05, 20.0)


@dataclass(frozen=True)
class Assists:
    """The pilot's assists (each on or off).

    Attributes
    ----------
    depth_hold : bool
        Hold the depth z [m] while the heave demand is zero.
    heading_hold : bool
        Hold the heading psi [rad] while the yaw demand is zero.
    station_keeping : bool
        Hold x, y, z and psi while every demand is zero (on release).
    """

    depth_hold: bool = False
    heading_hold: bool = False
    station_keeping: bool = False

    def held(self, demand):
        """The eta DOFs held for a demand (4,), in eta order."""
        released = [d == 0.0 for d in demand]
        want = set()
        if self.station_keeping and all(released):
            want.update(STATION)
        if self.depth_hold and released[2]:
            want.add(DEPTH)
        if self.heading_hold and released[3]:
            want.add(HEADING)
        return tuple(d for d in ETA_NAMES if d in want)


def _number(name, value, lo, hi, unit):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"{name} must be a number [{unit}], got {value!r}") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ConfigurationError(f"{name} must be within [{lo:g}, {hi:g}] {unit}, got {v!r}")
    return v


def _assist_base(controller, vehicle):
    """The assist controller on all the DOFs it may hold (a class or an instance of rda.control)."""
    if controller is None:
        controller = PID
    if isinstance(controller, type):
        make = getattr(controller, "default_for", None)
        if make is None:
            raise ConfigurationError(f"controller {controller.__name__} has no default_for(vehicle)")
        controller = make(vehicle)
    if not hasattr(controller, "bind") or "dofs" not in getattr(controller, "arguments", {}):
        raise ConfigurationError(f"the assist needs a position controller of rda.control with per-DOF gains "
                                 f"(PID, NonlinearPID), got {type(controller).__name__}")
    missing = [d for d in STATION if d not in controller.dofs]
    if missing:
        raise ConfigurationError(f"the assist controller must control {STATION}; {controller!r} lacks {missing}")
    return controller


def _restricted(controller, dofs):
    """``controller`` on a subset ``dofs`` of its DOFs (its per-DOF arguments restricted to them)."""
    idx = [controller.dofs.index(d) for d in dofs]
    n = len(controller.dofs)
    per_dof = {k: np.asarray(v)[idx] for k, v in controller.arguments.items()
               if isinstance(v, np.ndarray) and v.shape == (n,)}
    return controller.with_gains(dofs=tuple(dofs), **per_dof)


class PilotSimulator:
    """A vehicle driven by a pilot's demands, stepped in real-time ticks.

    Parameters
    ----------
    vehicle : MatrixVehicle
        A 6-DOF vehicle with a thruster matrix (``T``), e.g. ``rda.vehicles.load("rrc_rov2")``.
    controller : Controller class or instance, optional
        The assists' controller (default :class:`rda_core.control.PID`,
        ``default_for(vehicle)`` gains); it must control x, y, z and psi.
    current : Current, optional
        Constant ocean current.
    pipeline : rda_core.guidance.Pipeline, optional
        A pipe whose cross-track and vertical errors are reported (``signals()``).
    assists : Assists, optional
    real_time : float
        Simulated seconds per wall-clock second, in [0.05, 20].
    tick : float
        Wall-clock tick [s], in (0, 1].
    eta0 : array_like (6,), optional
        Initial pose [m, rad] (default the vehicle's default state).

    Attributes
    ----------
    t : float  simulated time [s]
    x : ndarray  the plant's states (``state_names``), then the assist's integrators
    demand : ndarray (4,)  surge, sway, heave, yaw demands in [-1, 1]
    capacity : ndarray (4,)  the force/moment of a full demand per axis [N, N, N, N m]
    held : dict  ``{eta DOF: set point}`` of the DOFs an assist holds now [m, rad]
    ticks : int  ticks advanced since the start or the last reset
    """

    def __init__(self, vehicle, *, controller=None, current=None, pipeline=None, assists=None,
                 real_time=1.0, tick=DEFAULT_TICK, eta0=None):
        if getattr(vehicle, "T", None) is None or tuple(getattr(vehicle, "state_names", ())[:12]) != STATE_NAMES:
            raise ConfigurationError(f"piloting needs a 6-DOF vehicle with a thruster matrix T; "
                                     f"{B.vehicle_name(vehicle)!r} has none")
        self.vehicle = vehicle
        self.plant = build_plant(vehicle, current=current)
        self.pipeline = pipeline
        self._trace = None
        self._kernel = self.plant.kernel()
        self._n_p = len(self.plant.state_names)
        alloc = B.SaturatingAllocation(vehicle, self.plant.actuators)
        self._A = alloc.A
        self._cmap = alloc.cmap
        self.capacity = alloc.dof_authority()[list(AXIS_DOFS)]
        self._base = _assist_base(controller, vehicle)
        rates = np.abs(self.plant.stiff_rates)
        self._h_max = min(MAX_STEP, 1.0 / rates.max()) if rates.size and rates.max() > 0 else MAX_STEP
        self.tick = _number("tick", tick, 1e-3, 1.0, "s")
        self.set_real_time(real_time)
        self.assists = assists if assists is not None else Assists()
        if not isinstance(self.assists, Assists):
            raise ConfigurationError(f"assists must be an rda_core.piloting.Assists, got {type(assists).__name__}")
        self._eta0 = None if eta0 is None else np.asarray(eta0, dtype=float)
        if self._eta0 is not None and (self._eta0.shape != (6,) or not np.all(np.isfinite(self._eta0))):
            raise ConfigurationError(f"eta0 must be 6 finite numbers [m, rad], got {eta0!r}")
        self._law = None
        self.reset()

    # ------------------------------------------------------------------ settings
    def set_real_time(self, real_time):
        """Set the real-time multiple (simulated seconds per wall-clock second, [0.05, 20])."""
        self.real_time = _number("real_time", real_time, *REAL_TIME_RANGE, "x real time")
        n = max(1, math.ceil(self.tick_sim / self._h_max - 1e-9))
        self._h, self._n_sub = self.tick_sim / n, n

    @property
    def tick_sim(self):
        """Simulated time per tick [s]."""
        return self.tick * self.real_time

    @property
    def step_size(self):
        """The RK4 step [s]."""
        return self._h

    def set_assists(self, assists=None, **flags):
        """Switch assists: an :class:`Assists` or its flags (``depth_hold=True``, ...)."""
        if assists is None:
            unknown = [k for k in flags if k not in Assists.__dataclass_fields__]
            if unknown:
                raise ConfigurationError(f"no assist {unknown[0]!r}; the assists are "
                                         f"{tuple(Assists.__dataclass_fields__)}")
            assists = Assists(**{**self.assists.__dict__, **{k: bool(v) for k, v in flags.items()}})
        if not isinstance(assists, Assists):
            raise ConfigurationError(f"assists must be an rda_core.piloting.Assists, got {type(assists).__name__}")
        self.assists = assists

    def set_demand(self, demand=None, **axes):
        """Set the pilot's demands, each in [-1, 1]: an array (surge, sway, heave, yaw) or by name.

        Axes not named keep their value.  A demand outside [-1, 1] or on an axis
        the vehicle has no thrust in raises :class:`ConfigurationError`.
        """
        new = self.demand.copy()
        if demand is not None:
            arr = np.asarray(demand, dtype=float).reshape(-1)
            if arr.shape != (4,):
                raise ConfigurationError(f"demand needs 4 values {AXES}, got {arr.size}")
            for name, v in zip(AXES, arr):
                axes.setdefault(name, v)
        for name, value in axes.items():
            if name not in AXES:
                raise ConfigurationError(f"no pilot axis {name!r}; the axes are {AXES}")
            i = AXES.index(name)
            v = _number(f"demand {name}", value, -1.0, 1.0, "(fraction of the thrust capacity)")
            if v != 0.0 and self.capacity[i] <= 0.0:
                raise ConfigurationError(f"{B.vehicle_name(self.vehicle)!r} has no thrust in {name}: "
                                         "its demand must be 0")
            new[i] = v
        self.demand = new

    def reset(self):
        """Back to the initial state at t = 0, demands zero, nothing held (the assists stay as set)."""
        x = self.plant.default_state()
        if self._eta0 is not None:
            x[6:12] = self._eta0
        self.t = 0.0
        self.ticks = 0
        self.demand = np.zeros(4)
        self.held = {}
        self._assist = None
        self.x = x

    # ------------------------------------------------------------------ state
    @property
    def eta(self):
        """Pose [x y z phi theta psi] [m, rad]."""
        return self.x[6:12].copy()

    @property
    def nu(self):
        """Body velocities [u v w p q r] [m/s, rad/s]."""
        return self.x[0:6].copy()

    @property
    def tau_pilot(self):
        """The pilot's generalised force demand (6,) [N, N m]."""
        tau = np.zeros(6)
        tau[list(AXIS_DOFS)] = self.demand * self.capacity
        return tau

    # ------------------------------------------------------------------ stepping
    def _update_holds(self):
        """Engage (at the current value) or release the held DOFs for this tick's demand."""
        want = self.assists.held(self.demand)
        if want == tuple(self.held):
            return
        eta = self.x[6:12]
        old_names = self._assist.state_names if self._assist is not None else ()
        old_xi = dict(zip(old_names, self.x[self._n_p:]))
        self.held = {d: float(self.held.get(d, eta[ETA_NAMES.index(d)])) for d in want}
        if want:
            self._assist = _restricted(self._base, want).bind(self.vehicle, None)
            self._law = jit.law_function(self._assist.law)
            xi = np.array([old_xi.get(n, 0.0) for n in self._assist.state_names])
        else:
            self._assist, self._law, xi = None, None, np.zeros(0)
        self.x = np.concatenate([self.x[:self._n_p], xi])

    def _rhs_function(self):
        n_p, kernel, cmap = self._n_p, self._kernel, self._cmap
        f_p = self._A @ self.tau_pilot
        if self._assist is None:
            c = cmap(f_p[None])[0]
            return lambda t, x: kernel(t, x, c)
        law, p = self._law, self._assist.parameters()
        eta_d = np.zeros(6)
        for d, v in self.held.items():
            eta_d[ETA_NAMES.index(d)] = v
        f_a = np.empty(len(f_p))

        def rhs(t, x):
            dx = np.empty(len(x))
            law(t, x[n_p:], eta_d, x, p, dx[n_p:], f_a)
            dx[:n_p] = kernel(t, x[:n_p], cmap((f_p + f_a)[None])[0])
            return dx
        return rhs

    def step(self, n=1):
        """Advance ``n`` ticks (``n * tick_sim`` simulated seconds).

        Raises
        ------
        SimulationError
            When the state stops being finite (the simulation stays at the last good state).
        """
        for _ in range(int(n)):
            self._update_holds()
            f = self._rhs_function()
            x, t, h = self.x, self.t, self._h
            for _ in range(self._n_sub):
                k1 = f(t, x)
                k2 = f(t + h / 2, x + h / 2 * k1)
                k3 = f(t + h / 2, x + h / 2 * k2)
                k4 = f(t + h, x + h * k3)
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                t += h
            if not np.all(np.isfinite(x)):
                raise SimulationError(f"the piloted simulation diverged at t = {t:.3f} s")
            self.x, self.t = x, t
            self.ticks += 1

    # ------------------------------------------------------------------ signals
    def signal_names(self):
        """``{name: unit}`` of :meth:`signals`, in order."""
        out = dict(zip(self.plant.state_names, self.plant.state_units))
        out.update(zip(self.plant.input_names, self.plant.input_units))
        out.update(zip(TAU_NAMES, TAU_UNITS))
        out.update({f"d_{a}": "-" for a in AXES})
        if self.pipeline is not None:
            out.update({"cross_track": "m", "vertical_error": "m"})
        return out

    def commands(self):
        """The actuator commands at the current state (the pilot's and the assist's forces, mapped)."""
        f = self._A @ self.tau_pilot
        if self._assist is not None:
            eta_d = np.zeros(6)
            for d, v in self.held.items():
                eta_d[ETA_NAMES.index(d)] = v
            f_a = np.empty(len(f))
            self._law(self.t, self.x[self._n_p:], eta_d, self.x, self._assist.parameters(),
                      np.empty(len(self._assist.state_names)), f_a)
            f = f + f_a
        return self._cmap(f[None])[0]

    def signals(self, pipe_errors=True):
        """The current values ``{name: value}`` of :meth:`signal_names` (SI units, radians).

        ``pipe_errors=False`` leaves out ``cross_track`` and ``vertical_error``
        (:meth:`pipe_errors` computes them for many samples at once).
        """
        xp = self.x[:self._n_p]
        out = self.plant.outputs(np.array([self.t]), xp[None], self.commands()[None])
        values = dict(zip(self.plant.state_names, xp))
        values.update(zip(self.plant.input_names, out["commands"][0]))
        tau = out.get("tau")
        values.update(zip(TAU_NAMES, tau[0] if tau is not None else np.full(6, np.nan)))
        values.update({f"d_{a}": d for a, d in zip(AXES, self.demand)})
        values = {k: float(v) for k, v in values.items()}
        if self.pipeline is not None and pipe_errors:
            cross, vertical = self.pipe_errors(xp[None, 6:9])
            values.update({"cross_track": float(cross[0]), "vertical_error": float(vertical[0])})
        return values

    def pipe_errors(self, positions):
        """Cross-track and vertical errors [m] of NED positions (m, 3) [m] from the pipe.

        Measured from the closest point of the pipe drawn as chords of at most
        :data:`TRACE_CHORD` (``pipeline.sample``), in the path frame of
        :func:`rda_core.guidance.path.frame`, so the signs are those of
        :meth:`rda_core.guidance.Pipeline.project` (> 0 right of the pipe, below
        it) and the values within the chords' sagitta ``c^2 / (8 R)`` of it
        (0.25 mm on a 5 m radius); a small fraction of the cost of the exact
        projection, which a tick cannot afford.

        Returns
        -------
        cross, vertical : ndarray (m,)
        """
        if self.pipeline is None:
            raise ConfigurationError("this piloted simulation has no pipeline")
        if self._trace is None:
            _, pts = self.pipeline.sample(max(2, math.ceil(self.pipeline.length / TRACE_CHORD) + 1))
            self._trace = pts[:-1], np.diff(pts, axis=0)
        P0, D = self._trace
        p = np.asarray(positions, dtype=float).reshape(-1, 3)
        w = p[:, None, :] - P0[None]
        u = np.clip(np.einsum("mkj,kj->mk", w, D) / np.einsum("kj,kj->k", D, D), 0.0, 1.0)
        q = P0[None] + u[..., None] * D[None]
        k = np.argmin(np.einsum("mkj,mkj->mk", p[:, None, :] - q, p[:, None, :] - q), axis=1)
        rows = np.arange(len(p))
        r = p - q[rows, k]
        _, n_h, n_v = frame(D[k])
        return np.einsum("mj,mj->m", r, n_h), np.einsum("mj,mj->m", r, n_v)


class RealTimeClock:
    """Ticks due by wall-clock time, and the achieved real-time factor.

    Parameters
    ----------
    tick : float  wall-clock tick [s]
    max_catch_up : int
        Most ticks run at once when late; beyond, the lost time is dropped
        (and shows in :meth:`factor`).
    window : float  wall-clock window of :meth:`factor` [s]
    """

    def __init__(self, tick=DEFAULT_TICK, max_catch_up=4, window=2.0):
        self.tick = _number("tick", tick, 1e-3, 1.0, "s")
        self.max_catch_up = int(max_catch_up)
        self.window = float(window)
        self.restart(None)

    def restart(self, now):
        """Start counting at wall-clock time ``now`` [s] (None: at the next :meth:`due`)."""
        self._start, self._done = now, 0
        self._history = deque()

    def due(self, now, early=False):
        """Ticks to run at wall-clock time ``now`` [s] (0 .. max_catch_up); counts them as run.

        ``early=True`` (a new demand, to be answered at once rather than at the
        next tick): when no tick is due, the next one is run now, ahead of the
        wall clock by less than a tick; it is then not run again when its time
        comes, and at most one tick is ever run ahead.
        """
        if self._start is None:
            self._start = now
        n = int((now - self._start) / self.tick + 1e-6) + 1 - self._done   # 1e-6: not lost to rounding
        if n > self.max_catch_up:          # too late: drop what cannot be caught up
            self._done += n - self.max_catch_up
            n = self.max_catch_up
        n = max(n, 1 if early and n == 0 else 0)
        self._done += n
        return n

    def next_due(self):
        """Wall-clock time [s] at which the next tick falls due (None before the first :meth:`due`)."""
        return None if self._start is None else self._start + self._done * self.tick

    def record(self, now, sim_time):
        """Note the simulated time [s] reached at wall-clock time ``now`` [s]."""
        self._history.append((now, sim_time))
        while len(self._history) > 2 and now - self._history[0][0] > self.window:
            self._history.popleft()

    def factor(self):
        """Simulated seconds per wall-clock second over the window (NaN before two records)."""
        if len(self._history) < 2:
            return math.nan
        (w0, s0), (w1, s1) = self._history[0], self._history[-1]
        return (s1 - s0) / (w1 - w0) if w1 > w0 else math.nan


__all__ = ["AXES", "Assists", "PilotSimulator", "RealTimeClock"]
