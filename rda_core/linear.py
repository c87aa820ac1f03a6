"""Trim and linearisation of any model of the protocol -> python-control StateSpace.

``rda.linearize(model, x0=None, u0=None, outputs=None, trim=None)``

* ``model``: a vehicle, a :class:`~rda_core.model.Plant` (vehicle + thruster
  dynamics + allocation, or a closed loop with a controller, whose input is then
  the set point).
* Operating point: ``x0``/``u0`` as given, the vehicle's default scenario
  (its commands converted to the model's own input units: forces [N] for a
  vehicle without its thrusters), or a trim found by :func:`find_trim`
  (:func:`scipy.optimize.least_squares`): hover (``trim={}``, all body
  velocities held at 0, the thrust solved for) or a steady motion
  (``trim={"u": 1.5}``: that speed held, the other velocities 0).  Where no
  exact trim exists the error names the DOF that cannot be balanced and the
  unbalanced force.
* Jacobians: the model's own ``jacobian(x, u)`` where it has one, otherwise
  central differences with steps scaled to each variable,
  ``h_i = 6e-6 * max(1, |x_i|)`` (the cube root of machine epsilon, which
  balances truncation and round-off error for central differences), combined
  as ``2 D(h/2) - D(h)``: for the quadratic damping ``u|u|``, whose central
  difference at u = 0 is off by ``h`` (the kink of |u|), that combination is
  exact, and for smooth terms it keeps second-order accuracy.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import least_squares

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError, SingularityError
from rda_core.model import Plant
from rda_core.names import NU_NAMES

#: Body DOF -> the NED position/attitude it moves (default outputs of a vehicle).
DOF_TO_ETA = {"u": "x", "v": "y", "w": "z", "p": "phi", "q": "theta", "r": "psi"}
#: States that integrate a velocity; they never need trimming.
POSITION_STATES = ("x", "y", "z", "psi")
STEP = 6.0555e-6  # ~ eps ** (1/3)
#: Largest |x0|, |u0| accepted (as rda.simulate: no vehicle state or command is this large).
MAX_MAGNITUDE = 1e9
#: Largest held body velocity of a trim [m/s, rad/s].
MAX_TRIM_SPEED = 100.0


@dataclass(frozen=True)
class Linearization:
    """A linear model and the operating point it was taken at.

    Attributes
    ----------
    sys : control.StateSpace
        Named states, inputs and outputs.
    x0, u0 : ndarray
        The operating point (trim) used.
    residual : float
        max |f(x0, u0)| of the states that should be steady at the trim
        (velocities, attitudes other than yaw, actuator and controller states).
    input_units : tuple of str
        Units of ``u0`` and of the inputs of ``sys`` (the model's own).
    """

    sys: ct.StateSpace
    x0: np.ndarray
    u0: np.ndarray
    residual: float
    input_units: tuple = ()


def _fun(model):
    kernel = model.kernel() if isinstance(model, Plant) else None
    if kernel is not None:
        # float64 arrays, never lists: the compiled laws take arrays (lists are numba's deprecated
        # "reflected list" type and a compilation per call signature)
        return lambda x, u: np.array(kernel(0.0, np.ascontiguousarray(x, dtype=float),
                                            np.ascontiguousarray(u, dtype=float)))
    return lambda x, u: np.asarray(model.derivative(0.0, x, u), dtype=float)


def jacobians(model, x0, u0):
    """A = df/dx, B = df/du at (x0, u0) (analytic when the model has ``jacobian``)."""
    if hasattr(model, "jacobian"):
        return model.jacobian(x0, u0)
    f = _fun(model)
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)

    def central(vec, apply):
        cols = []
        for i in range(vec.size):
            h = STEP * max(1.0, abs(vec[i]))
            e = np.zeros_like(vec)
            e[i] = h
            d_h = (apply(vec + e) - apply(vec - e)) / (2 * h)
            d_h2 = (apply(vec + e / 2) - apply(vec - e / 2)) / h
            cols.append(2 * d_h2 - d_h)
        return np.column_stack(cols) if cols else np.zeros((x0.size, 0))

    A = central(x0, lambda x: f(x, u0))
    B = central(u0, lambda u: f(x0, u))
    return A, B


def _steady_mask(names):
    """States whose derivative must vanish at a trim (not the integrating positions)."""
    return np.array([n not in POSITION_STATES for n in names])


#: Body velocities (states a trim holds fixed).
VELOCITIES = NU_NAMES
#: A trim is exact when max |f| over the steady states is below this (state-derivative units,
#: or N / N m for the velocity equations of a matrix vehicle).
TRIM_TOL = 1e-9
#: SI unit of a state's rate, for messages.
_RATE_UNIT = {"m/s": "m/s^2", "rad/s": "rad/s^2", "m": "m/s", "rad": "rad/s", "N": "N/s"}


def _force_weight(model, names):
    """M for the velocity equations of a 6-DOF matrix vehicle (residual in N, N m), else None."""
    vehicle = model.vehicle if isinstance(model, Plant) else model
    M = getattr(vehicle, "M", None)
    if M is None or tuple(names[:6]) != VELOCITIES:
        return None
    M = np.asarray(M, dtype=float)
    return M if M.shape == (6, 6) else None


def _check_model(model):
    """Refuse anything that is not a model of the protocol (a vehicle or a Plant), by name."""
    missing = [a for a in ("state_names", "input_names", "default_state") if not hasattr(model, a)]
    if missing or not (isinstance(model, Plant) or hasattr(model, "derivative") or hasattr(model, "jacobian")):
        raise ConfigurationError(f"model must be a vehicle (rda.vehicles.load) or a Plant (rda.build_plant), got "
                                 f"{type(model).__name__}{f' (it has no {missing[0]})' if missing else ''}")


def _check_velocity(name, velocity, names):
    """A trim's held velocities: None or a dict state name -> finite number (not a string or bool)."""
    if velocity is None:
        return {}
    if not isinstance(velocity, dict):
        raise ConfigurationError(f"{name} must be a dict of held body velocities, e.g. {{'u': 1.5}} "
                                 f"({{}} = hover), got {type(velocity).__name__} {velocity!r:.40}")
    out = {}
    for key, value in velocity.items():
        if not isinstance(key, str) or key not in names:
            raise ConfigurationError(f"{name} key {key!r} is not a state of the model ({', '.join(names)})")
        bound = MAX_TRIM_SPEED if key in VELOCITIES else MAX_MAGNITUDE
        unit = "m/s" if key in VELOCITIES[:3] else "rad/s" if key in VELOCITIES else ""
        out[key] = Arg.real(f"{name}[{key!r}]", value, low=-bound, high=bound, unit=unit)
    return out


def _check_inputs_vector(name, u, model):
    """u0 / u_guess: None or one finite number per model input."""
    if u is None:
        return None
    in_names = tuple(model.input_names)
    arr = Arg.array(name, u, bound=MAX_MAGNITUDE).reshape(-1)
    if arr.size != len(in_names):
        raise ConfigurationError(f"{name} needs {len(in_names)} values, one per model input "
                                 f"({', '.join(in_names)}), got {arr.size}")
    return arr


def _check_state_vector(name, x):
    """x0 / x_guess: None or finite numbers (the length is checked by _full_state)."""
    return None if x is None else Arg.array(name, x, bound=MAX_MAGNITUDE).reshape(-1)


def find_trim(model, velocity: dict | None = None, x_guess=None, u_guess=None, free_states=None):
    """Find a steady operating point (trim) with the body velocities held.

    For an open-loop plant (vehicle + thrusters) the balance is solved in
    force space on the vehicle alone and the forces are turned into commands
    through the thrusters' inverse static map (``command_for_force``), the
    thruster states being their steady state: the commands of a polynomial
    thrust curve (BlueROV2's T200, flat near 0) then need no search.

    Parameters
    ----------
    model : model or Plant
    velocity : dict, optional
        Body velocities to hold at the given values, e.g. ``{"u": 1.5}``
        [m/s, rad/s]; every other body velocity of the model is held at 0
        (a straight steady motion).  Empty or None: **hover**, all velocities
        zero (the vehicle holds its position) and the inputs supply the thrust
        that balances the restoring forces (BlueROV2 Heavy: W - B).
    x_guess, u_guess : array_like, optional
        Starting point (the model's default state and zero inputs).
    free_states : sequence of str, optional
        States the solver may move besides the inputs.  Default: every state
        that is neither a body velocity nor an integrating position (roll and
        pitch, actuator and controller states).  Listing a velocity here lets
        it float (e.g. ``["w"]`` for a steady descent).

    Returns
    -------
    x0 : ndarray
        Trim state.
    u0 : ndarray
        Trim inputs, in the model's own input units (``model.input_units``).
    residual : float
        max |f(x0, u0)| over the steady states (<= :data:`TRIM_TOL`).

    Raises
    ------
    ConfigurationError
        A held velocity is not a state of the model.
    TrimError
        No exact trim exists: the message names each DOF that cannot be
        balanced and by how much (the unbalanced force in N / N m for a matrix
        vehicle, else the remaining derivative), e.g. an unactuated DOF, or a
        speed beyond the thrusters' reach (the inputs needed are named with
        their limits).  ``exc.unbalanced`` and ``exc.forces`` hold the values.
    """
    from rda_core.errors import TrimError
    _check_model(model)
    names = tuple(model.state_names)
    velocity = _check_velocity("velocity", velocity, names)
    x_guess = _check_state_vector("x_guess", x_guess)
    if x_guess is not None:
        x_guess = _full_state(model, x_guess, "x_guess")
    u_guess = _check_inputs_vector("u_guess", u_guess, model)
    if free_states is not None:
        free_states = Arg.names("free_states", free_states, names, "states", allow_empty=True)
    acts = model.actuators if isinstance(model, Plant) else None
    if acts is not None and model.controller is None and free_states is None and u_guess is None \
            and all(hasattr(acts, a) for a in ("command_for_force", "steady_state")):
        nv = len(model.vehicle.state_names)
        guess = None if x_guess is None else _full_state(model, x_guess)[:nv]
        extra = {"disturbance": model.disturbance} if getattr(model, "disturbance", None) is not None else {}
        xv, forces, _ = _trim(Plant(model.vehicle, current=model.current, **extra), velocity, guess, None, None,
                              check_limits=False)
        try:
            cmd = np.asarray(acts.command_for_force(forces), dtype=float)
        except ValueError as exc:
            raise TrimError(f"no trim found for {velocity or 'hover'}: the thrusters cannot give the forces "
                            f"{np.round(forces, 4).tolist()} N ({exc})", x=None, u=None) from None
        x = np.concatenate([xv, np.asarray(acts.steady_state(cmd), dtype=float),
                            np.asarray(model.default_state(), dtype=float)[nv + len(acts.state_names):]])
        _check_limits(model, cmd, velocity)
        res = float(np.abs(_fun(model)(x, cmd)[_steady_mask(model.state_names)]).max())
        if res > TRIM_TOL * 1e3:
            raise TrimError(f"no trim found for {velocity or 'hover'}: the thruster commands reproduce the forces "
                            f"only to {res:.3g}", x=x, u=cmd)
        return x, cmd, res
    return _trim(model, velocity, x_guess, u_guess, free_states)


def _check_limits(model, uu, velocity, x=None):
    from rda_core.errors import TrimError
    lim = np.asarray(model.input_limits, dtype=float)
    over = [(n, v, lo, hi) for n, v, (lo, hi) in zip(model.input_names, uu, lim) if not lo <= v <= hi]
    if over:
        label = f"steady motion {velocity}" if velocity else "hover"
        detail = ", ".join(f"{n} = {v:.4g} (limits {lo:g} .. {hi:g})" for n, v, lo, hi in over)
        raise TrimError(f"no trim found for {label} within the input limits: it needs {detail}", x=x, u=uu)


def _trim(model, velocity, x_guess, u_guess, free_states, check_limits=True):
    """find_trim on the model as it is (see there)."""
    from rda_core.errors import TrimError
    names = tuple(model.state_names)
    velocity = dict(velocity or {})
    unknown = [k for k in velocity if k not in names]
    if unknown:
        raise ConfigurationError(f"trim velocity names {unknown} are not states of the model ({names})")
    x = np.array(model.default_state() if x_guess is None else _full_state(model, x_guess), dtype=float)
    held = {n: 0.0 for n in VELOCITIES if n in names}
    held.update({k: float(v) for k, v in velocity.items()})
    if free_states is not None:
        bad = [n for n in free_states if n not in names]
        if bad:
            raise ConfigurationError(f"free_states {bad} are not states of the model ({names})")
        for n in free_states:
            held.pop(n, None)
    for k, v in held.items():
        x[names.index(k)] = v
    n_in = len(model.input_names)
    u = np.zeros(n_in) if u_guess is None else np.asarray(u_guess, dtype=float)
    f = _fun(model)
    mask = _steady_mask(names)
    steady = [n for n, m in zip(names, mask) if m]
    Mw = _force_weight(model, names)
    label = f"steady motion {velocity}" if velocity else "hover"

    def weighted(r):
        # velocity equations as generalised forces M nu_dot [N, N m]: well scaled, and an
        # unbalanced force stays on its own DOF instead of spreading through M^-1
        if Mw is not None:
            r = r.copy()
            r[:6] = Mw @ r[:6]
        return r

    def solve(free):
        free_idx = [names.index(n) for n in free]

        def unpack(z):
            xx = x.copy()
            xx[free_idx] = z[:len(free_idx)]
            return xx, z[len(free_idx):]

        def residual(z):
            xx, uu = unpack(z)
            with np.errstate(all="ignore"):
                r = weighted(f(xx, uu))[mask]
            # a step into overflow (a huge tilt or speed) is a bad point, not a crash
            return np.where(np.isfinite(r), r, 1e150)

        z0 = np.concatenate([x[free_idx], u])
        # solved without bounds (bounded trust-region steps stall on these badly scaled
        # problems); the input limits are checked afterwards and reported by name
        try:
            sol = least_squares(residual, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
        except SingularityError as exc:
            raise TrimError(f"no trim found for {label}: the search reached the Euler singularity ({exc})") \
                from exc
        except ValueError as exc:
            raise TrimError(f"no trim found for {label}: the search failed ({exc})") from exc
        xx, uu = unpack(sol.x)
        r = residual(sol.x)
        return xx, uu, r, (float(np.abs(r).max()) if mask.any() else 0.0)

    if free_states is None:
        free_states = [n for n in names if n not in POSITION_STATES and n not in held]
        attitude = [n for n in ("phi", "theta") if n in free_states]
        # first at the given (level) attitude: a fully actuated vehicle hovers level; then with
        # roll and pitch free (a vehicle with unactuated roll/pitch trims by tilting)
        attempts = [[n for n in free_states if n not in attitude], free_states] if attitude else [free_states]
    else:
        attempts = [list(free_states)]
    results = []
    for free in attempts:
        results.append(solve(free))
        if results[-1][3] <= TRIM_TOL:
            break
    xx, uu, r, res = results[-1]
    if res > TRIM_TOL:
        xx, uu, r, res = results[0]  # report the imbalance at the given attitude: one clean DOF each
        units = tuple(getattr(model, "state_units", ("",) * len(names)))
        raw = f(xx, uu)
        unbalanced, forces, parts = {}, {}, []
        for k, n in enumerate(steady):
            if abs(r[k]) <= max(TRIM_TOL, 1e-6 * res):
                continue
            i = names.index(n)
            unbalanced[n] = float(raw[i])
            if Mw is not None and i < 6:
                forces[n] = float(r[k])
                unit = "N" if i < 3 else "N m"
                parts.append(f"{n} ({'surge sway heave roll pitch yaw'.split()[i]}): {r[k]:+.4g} {unit} "
                             f"unbalanced")
            else:
                unit = _RATE_UNIT.get(units[i], f"{units[i]}/s" if units[i] else "")
                parts.append(f"{n}' = {raw[i]:+.4g} {unit} remains")
        also = (f"; with roll and pitch free the best residual is {results[-1][3]:.3g}"
                if len(results) > 1 else "")
        raise TrimError(f"no trim found for {label}: {'; '.join(parts)} (no input or free state can balance "
                        f"it; inputs {np.round(uu, 4).tolist()}{also})", unbalanced=unbalanced, forces=forces,
                        x=xx, u=uu)
    if check_limits:
        _check_limits(model, uu, velocity, xx)
    res_raw = float(np.abs(f(xx, uu)[mask]).max()) if mask.any() else 0.0
    return xx, uu, res_raw


def _scenario_inputs(model, vehicle, commands):
    """The default scenario's plant commands expressed as ``model``'s own inputs (units)."""
    from rda_core.simulation import build_plant
    scenario_plant = build_plant(vehicle)
    commands = np.asarray(commands, dtype=float)
    if tuple(model.input_names) == tuple(scenario_plant.input_names):
        return commands
    default_acts = scenario_plant.actuators
    if default_acts is None or len(commands) != len(default_acts.input_names):
        return None
    # commands -> steady thruster forces [N] through the default actuators' static map
    if hasattr(default_acts, "static_force"):
        forces = np.asarray(default_acts.static_force(commands), dtype=float)
    else:  # first-order lags: the block's states are its forces
        forces = np.asarray(default_acts.steady_state(commands), dtype=float)
    acts = model.actuators if isinstance(model, Plant) else None
    if acts is None:
        return forces if len(forces) == len(model.input_names) else None
    if hasattr(acts, "command_for_force"):
        return np.asarray(acts.command_for_force(forces), dtype=float)
    return None


def _operating_point(model, x0, u0):
    """x0/u0 as given; missing parts from the vehicle's default scenario (open loop) or rest.

    The scenario's inputs are commands of ``rda.build_plant(vehicle)``; for a model
    with other inputs (the vehicle alone takes forces [N]) they are converted
    through the default thrusters' static map, so ``u0`` is always in the
    model's own units.
    """
    x = np.array(model.default_state(), dtype=float)
    u = np.zeros(len(model.input_names))
    controlled = isinstance(model, Plant) and model.controller is not None
    if (x0 is None or u0 is None) and not controlled:
        from rda_core.vehicles.scenarios import default_scenario
        vehicle = model.vehicle if isinstance(model, Plant) else model
        try:
            scenario = default_scenario(vehicle)
        except Exception:  # noqa: BLE001 - a model without a scenario linearises at rest
            scenario = None
        if scenario is not None and not callable(scenario.get("inputs")):
            nv = len(vehicle.state_names)
            converted = _scenario_inputs(model, vehicle, scenario["inputs"])
            if converted is not None and len(converted) == u.size:
                u = converted
            x[:nv] = np.asarray(scenario.get("x0", x[:nv]), dtype=float)
            actuators = model.actuators if isinstance(model, Plant) else None
            if actuators is not None and hasattr(actuators, "steady_state"):
                x[nv:nv + len(actuators.state_names)] = actuators.steady_state(u)
    x = x if x0 is None else _full_state(model, x0)
    u = u if u0 is None else np.asarray(u0, dtype=float)
    return x, u


def _full_state(model, x0, name="x0"):
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    full = np.array(model.default_state(), dtype=float)
    if x0.size == full.size:
        return x0.copy()
    vehicle = model.vehicle if isinstance(model, Plant) else model
    if x0.size == len(vehicle.state_names):
        full[:x0.size] = x0
        return full
    raise ConfigurationError(f"{name} needs {len(vehicle.state_names)} vehicle or {full.size} plant states "
                             f"({', '.join(model.state_names)}), got {x0.size}")


def _controlled_dofs(model):
    """The DOFs a closed loop's controller tracks, or ().

    A bound controller (:class:`rda_core.control._base.BoundController`) holds its
    :class:`~rda_core.control._base.Controller` as ``.controller``, whose ``dofs`` are the
    NED DOFs it tracks (``None`` for controllers that track none, e.g. the allocation);
    only those with a set point among the bound controller's ``setpoint_names`` count.
    """
    if not isinstance(model, Plant) or model.controller is None:
        return ()
    bound = model.controller
    dofs = getattr(getattr(bound, "controller", None), "dofs", None)
    if not dofs:
        return ()
    setpoints = tuple(getattr(bound, "setpoint_names", ()) or ())
    return tuple(d for d in dofs if not setpoints or f"{d}_d" in setpoints)


def default_outputs(model):
    """Default outputs: positions/attitudes of the actuated DOFs (RRC ROV II: x, y, z, psi)."""
    vehicle = model.vehicle if isinstance(model, Plant) else model
    declared = getattr(vehicle, "linear_outputs", None)
    if declared:
        return tuple(declared)
    dofs_c = _controlled_dofs(model)
    if dofs_c:
        return dofs_c
    dofs = getattr(vehicle, "actuated_dofs", None)
    names = model.state_names
    if dofs:
        outs = tuple(DOF_TO_ETA[d] for d in dofs if DOF_TO_ETA.get(d) in names)
        if outs:
            return outs
    return tuple(names)


def linearize(model, x0=None, u0=None, outputs: list | None = None, trim: dict | None = None,
              inputs: list | None = None) -> Linearization:
    """Linearise a model about an operating point.

    Parameters
    ----------
    model : model or Plant
    x0, u0 : array_like, optional
        Operating point; default the vehicle's default scenario (its initial
        state and constant inputs; e.g. the NPS AUV cruising at 1.5 m/s), a
        closed loop at rest, or the trim when ``trim`` is given.  ``x0`` may
        hold the vehicle's states only.
    outputs : sequence of str, optional
        State names to output (y = C x); default :func:`default_outputs`.
    trim : dict, optional
        Find the operating point with :func:`find_trim` for these held body
        velocities (``{}`` = hover: all velocities 0, thrust solved for).
    inputs : sequence of str, optional
        Keep only these inputs (e.g. the controlled set points of a closed
        loop).  Default: all, except that a closed loop whose controller
        tracks DOFs (its ``dofs``: PID, LQR, ...) keeps the set points of
        those DOFs.

    Returns
    -------
    Linearization

    Raises
    ------
    ConfigurationError
        An argument is not valid; the message names it (``x0``, ``u0``,
        ``outputs``, ``inputs``, ``trim['u']``) and the reason: vectors of the
        wrong length or holding NaN, strings or booleans, unknown names, held
        speeds that are not finite numbers within +-100 m/s (rad/s).
    TrimError
        ``trim`` given and no exact trim exists (see :func:`find_trim`).
    """
    _check_model(model)
    names = tuple(model.state_names)
    in_names = tuple(model.input_names)
    x0 = _check_state_vector("x0", x0)
    if x0 is not None:
        x0 = _full_state(model, x0, "x0")
    u0 = _check_inputs_vector("u0", u0, model)
    if outputs is not None:
        outputs = Arg.names("outputs", outputs, names, "states", allow_empty=True)
    if inputs is not None:
        inputs = Arg.names("inputs", inputs, in_names, "inputs")
    if trim is not None:
        trim = _check_velocity("trim", trim, names)
        x0, u0, res = find_trim(model, trim, x_guess=x0, u_guess=u0)
    else:
        x0, u0 = _operating_point(model, x0, u0)
        mask = _steady_mask(names)
        res = float(np.abs(_fun(model)(x0, u0)[mask]).max())
    A, B = jacobians(model, x0, u0)
    outputs = tuple(outputs or default_outputs(model))
    missing = [o for o in outputs if o not in names]
    if missing:
        raise ConfigurationError(f"outputs {missing} are not states of the model ({', '.join(names)})")
    if inputs is None and _controlled_dofs(model):
        inputs = tuple(f"{d}_d" for d in _controlled_dofs(model) if f"{d}_d" in in_names) or None
    if inputs is not None:
        idx = [in_names.index(i) for i in inputs]
        B, in_names = B[:, idx], tuple(inputs)
    C = np.zeros((len(outputs), len(names)))
    for k, o in enumerate(outputs):
        C[k, names.index(o)] = 1.0
    D = np.zeros((len(outputs), len(in_names)))
    sys = ct.ss(A, B, C, D, states=list(names), inputs=list(in_names), outputs=list(outputs),
                name=getattr(getattr(model, "vehicle", model), "name", "model").replace(" ", "_"))
    units = tuple(getattr(model, "input_units", ("",) * len(model.input_names)))
    if inputs is not None:
        units = tuple(units[i] for i in idx)
    return Linearization(sys=sys, x0=x0, u0=u0, residual=res, input_units=units)
