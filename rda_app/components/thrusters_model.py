"""The Thrusters page's numbers, all from ``rda_core.thrusters`` (no Panel here; usable in a thread).

* :func:`build` - a thruster model with a parameter set and the user's edits
  (``rda.thrusters.model(name).default_for(set, command="physical")`` then
  ``with_params``); a bad value raises the core's ``ConfigurationError``,
  which names the parameter and its limit;
* :func:`check` - every edited value checked on its own, so each field's
  problem is reported by its name;
* :func:`step_response` - ``th.response(command, t_final, u_a, n_points, controller)``: a step,
  ramp or sine (:class:`Shape`), open loop or through a thruster controller
  (``rda.thrusters.controller(mode, thrusters=th)``; the command is then the thrust demand [N]);
* :func:`tracking` - each controller mode's thrust-demand step at a low and a high advance speed:
  mean ``P_el`` and RMS of ``T - command`` of the returned arrays;
* :func:`steady_curves` - ``th.steady_thrust`` against the command and, in
  four quadrants, against the advance speed.

The command of a model is given as a fraction of its command range (the
models take volts, N m or rev/s); the physical value is what reaches the core.
"""

import math
from typing import NamedTuple

import numpy as np

import rda_core as rda

#: parameter sets (the core's ``default_for`` keys) and their titles
PARAMETER_SETS = {"rrc_rov2": "RRC ROV II", "bluerov2_heavy": "BlueROV2 Heavy (T200)"}
#: where each parameter set comes from (rda_core.thrusters.propellers)
SET_SOURCES = {
    "rrc_rov2": ("RDA's assumption (the paper gives no thruster data for RRC ROV II): 0.1 m ducted propeller, "
                 "K_T0 = 0.45, K_Q0 = 0.07, wake fraction 0.1, 0.12 N m/A motor; supply voltage (torque, speed "
                 "rating) calibrated so that the steady bollard thrust at full command is 0.97 x 80 N = 77.6 N."),
    "bluerov2_heavy": ("T200 (BlueROV2; von Benzon et al. 2022, JMSE 10(12):1898): 76 mm propeller, 16 V supply; "
                       "propeller and motor constants are RDA's assumptions of that size. The page drives the "
                       "physical command (volts, N m or rev/s), not the normalised curve command."),
}
#: where each model comes from (the RDA paper, Section 3.3; rda_core.thrusters.propellers)
MODEL_SOURCES = {
    "axial_flow": "Healey, Rock, Cody, Miles & Brown (1995), IEEE JOE 20(4): motor, shaft and axial flow",
    "ambient_flow": "Fossen & Blanke (2000), IEEE JOE 25(2): K_T(J), K_Q(J) linear in J, motor and shaft",
    "shaft": "Yoerger, Cooke & Slotine (1990), IEEE JOE 15(3): one-state shaft, torque in",
    "advance_ratio": "Four-quadrant C_T*(beta), C_Q*(beta) (Wageningen form), shaft speed in",
    "first_order": "The toolbox's 0.97 / (0.02 s + 1) thrust lag",
    "motor_lag": "tau_m n' + n = K_m V, T = K_T n|n|",
}
MODEL_TITLES = {"axial_flow": "Axial flow (Healey)", "ambient_flow": "Ambient flow (Fossen-Blanke)",
                "shaft": "Shaft (Yoerger)", "advance_ratio": "Advance ratio (4-quadrant)",
                "first_order": "First-order lag", "motor_lag": "Motor lag"}
#: response signals plotted: key -> (title, unit)
SIGNALS = {"T": ("Thrust", "N"), "n": ("Shaft speed", "rev/s"), "Q": ("Shaft torque", "N m"),
           "i": ("Motor current", "A"), "P_el": ("Electrical power", "W"), "P_shaft": ("Shaft power", "W"),
           "V": ("Applied command", "model's unit")}


def models():
    """The core's thruster models (``rda.thrusters.available()``)."""
    return list(rda.thrusters.available())


def has_response(th):
    """True when the model has a step response in the core (``first_order`` has steady thrust only)."""
    return callable(getattr(th, "response", None))


def base(name, parameter_set):
    """The default model ``name`` of ``parameter_set`` (physical command)."""
    if parameter_set not in PARAMETER_SETS:
        raise rda.ConfigurationError(f"unknown parameter set {parameter_set!r}; choose from "
                                     f"{', '.join(PARAMETER_SETS)}")
    kw = {} if name == "first_order" else {"command": "physical"}
    return rda.thrusters.model(name).default_for(parameter_set, **kw)


def offered(parameter_set):
    """``(names, why)``: the models with this parameter set, and why the others are not."""
    names, why = [], {}
    for name in models():
        try:
            base(name, parameter_set)
        except rda.RDAError as exc:
            why[name] = str(exc)
        else:
            names.append(name)
    return names, why


def params_of(th):
    """The model's constants, name -> value (``th.params``; first_order: its three constants)."""
    if hasattr(th, "params"):
        return dict(th.params)
    return {"time_constant": float(th.time_constant[0] if np.ndim(th.time_constant) else th.time_constant),
            "gain": float(th.gain), "max_force": float(th.input_limits[0, 1])}


def _first_order(th, values):
    args = {**params_of(th), **values}
    return rda.thrusters.model("first_order", names=th.names, T=th.T, **args)


def build(th0, values):
    """``th0`` with the constants ``values`` (name -> float); the core checks them."""
    if not values:
        return th0
    if not hasattr(th0, "with_params"):
        return _first_order(th0, values)
    return th0.with_params(**values)


def check(th0, values):
    """``(th, problems)``: the model with ``values``, or None and ``{name: message}`` per bad value."""
    problems = {}
    for name, value in values.items():
        if value is None or (isinstance(value, float) and math.isnan(value)):
            problems[name] = f"{name} is empty: enter a number"
            continue
        try:
            build(th0, {name: value})
        except rda.RDAError as exc:
            problems[name] = str(exc)
    if problems:
        return None, problems
    try:
        return build(th0, values), {}
    except rda.RDAError as exc:      # a combination the core refuses
        return None, {"": str(exc)}


class Row(NamedTuple):
    """One parameter of the editor."""

    name: str
    default: float
    unit: str
    description: str
    source: str


def parameter_rows(th0, parameter_set):
    """The editable constants of ``th0`` with their units, descriptions and sources."""
    spec = getattr(type(th0), "PARAMS", {})
    current = params_of(th0)
    set_title = PARAMETER_SETS[parameter_set]
    rows = []
    for name, (cls_default, unit, description) in spec.items():
        value = current.get(name, cls_default)
        if "calibrated" in description:
            src = f"{set_title} set, calibrated by rda_core"
        elif parameter_set == "rrc_rov2":
            src = f"{set_title} set (RDA's assumption)"
        elif not math.isclose(value, cls_default, rel_tol=1e-12, abs_tol=0.0):
            src = f"{set_title} set"
        else:
            src = "model default (RDA's assumption)"
        rows.append(Row(name, float(value), unit, description, src))
    return rows


def command_for(th, fraction):
    """The physical command at ``fraction`` (-1..1) of the model's command range (its own unit)."""
    lo, hi = (float(v) for v in th.input_limits[0])
    return fraction * hi if fraction >= 0 else -fraction * lo


#: the drive between the page's command and the thruster: open loop or a thruster controller of the core
DRIVES = ("open_loop",) + tuple(rda.thrusters.CONTROLLERS)
DRIVE_TITLES = {"open_loop": "Open loop (physical command)", "shaft_speed": "Shaft-speed control",
                "torque": "Torque control", "power": "Power control", "combined": "Combined torque/power control"}
#: input shapes of the response
SHAPES = {"step": "Step", "ramp": "Ramp", "sine": "Sine"}
#: extra columns of the response: key -> (title, unit) (u_p only for axial_flow; command as returned)
EXTRA_SIGNALS = {"u_p": ("Axial flow", "m/s"), "command": ("Command (thrust demand with a controller)", "")}


class StepSpec(NamedTuple):
    """The input of the response plots.

    ``fraction`` is the level as a fraction of each model's command range (open loop);
    ``demand`` the thrust demand [N] (with a controller).  The ramp rises from 0 at ``rate``
    (level units per second: fraction/s open loop, N/s with a controller) and holds the level;
    the sine is ``level + amplitude sin(2 pi frequency t)``.
    """

    fraction: float = 0.8      # of the command range
    u_a: float = 0.0           # m/s
    t_final: float = 0.5       # s
    n_points: int = 201
    shape: str = "step"
    rate: float = 4.0          # fraction/s or N/s
    amplitude: float = 0.2     # fraction or N
    frequency: float = 4.0     # Hz
    drive: str = "open_loop"
    demand: float = 40.0       # N

    @property
    def controlled(self):
        return self.drive != "open_loop"

    @property
    def level(self):
        return self.demand if self.controlled else self.fraction


class Shape:
    """The input as a function of time ``t -> value`` (in the level's unit): ramp or sine."""

    def __init__(self, shape, level, rate=0.0, amplitude=0.0, frequency=1.0):
        self.shape, self.level = shape, float(level)
        self.rate, self.amplitude, self.frequency = float(rate), float(amplitude), float(frequency)

    def __call__(self, t):
        if self.shape == "ramp":
            return math.copysign(min(self.rate * t, abs(self.level)), self.level)
        if self.shape == "sine":
            return self.level + self.amplitude * math.sin(2.0 * math.pi * self.frequency * t)
        return self.level


class OpenLoopCommand:
    """The physical command of ``th`` following a shape given as a fraction of its command range."""

    def __init__(self, th, shape):
        self.lo, self.hi = (float(v) for v in th.input_limits[0])
        self.shape = shape

    def __call__(self, t):
        f = self.shape(t)
        return f * self.hi if f >= 0 else -f * self.lo


def command_of(th, spec):
    """What ``th.response`` gets as ``command``: a constant for a step, else a function of time."""
    if spec.shape == "step":
        return float(spec.demand) if spec.controlled else command_for(th, spec.fraction)
    shape = Shape(spec.shape, spec.level, spec.rate, spec.amplitude, spec.frequency)
    return shape if spec.controlled else OpenLoopCommand(th, shape)


def controller_for(th, mode):
    """``rda.thrusters.controller(mode, thrusters=th)`` (an RDAError says why a model has none)."""
    return rda.thrusters.controller(mode, thrusters=th)


def controllers(thrusters, mode):
    """``(ok, refused)``: name -> controller of ``mode``, and name -> the core's reason for the others."""
    ok, refused = {}, {}
    for name, th in thrusters.items():
        if not has_response(th):
            continue
        try:
            ok[name] = controller_for(th, mode)
        except rda.RDAError as exc:
            refused[name] = str(exc)
    return ok, refused


def step_response(th, spec, controller=None):
    """``th.response(command, t_final, u_a, n_points, controller)`` for the spec's input and drive."""
    return th.response(command_of(th, spec), t_final=spec.t_final, u_a=spec.u_a, n_points=spec.n_points,
                       controller=controller)


def response_data(thrusters, spec, drives=None):
    """Columns ``t`` and ``<model>__<signal>`` of the responses of ``thrusters`` (name -> model).

    ``drives`` (name -> controller) when ``spec.drive`` is a controller; the models without one are skipped.
    """
    data, t = {}, None
    for name, th in thrusters.items():
        if not has_response(th):
            continue
        ctrl = None
        if spec.controlled:
            ctrl = (drives or {}).get(name)
            if ctrl is None:
                continue
        r = step_response(th, spec, ctrl)
        t = r["t"]
        for key in (*SIGNALS, *EXTRA_SIGNALS):
            if key in r:
                data[f"{name}__{key}"] = np.asarray(r[key], dtype=float)
    if t is None:
        t = np.linspace(0.0, spec.t_final, spec.n_points)
    data["t"] = np.asarray(t, dtype=float)
    return data


class TrackingSpec(NamedTuple):
    """The thrust-tracking comparison: a thrust-demand step from rest at two advance speeds."""

    model: str = "axial_flow"
    demand: float = 40.0                 # N
    speeds: tuple = (0.0, 1.0)           # m/s (low, high)
    t_final: float = 0.5
    n_points: int = 201


def tracking(th, spec):
    """For each controller mode and advance speed: ``th.response(demand, ..., controller=...)`` summarised.

    Rows ``{"mode", "u_a", "P_el_mean", "T_rms_error", "T_final", "note"}``: the mean of the returned
    ``P_el``, the RMS of the returned ``T - command`` after the step (t > 0) and the last ``T``; a mode
    the core refuses for this model has the core's reason in ``note`` and no numbers.
    """
    rows = []
    for mode in rda.thrusters.CONTROLLERS:
        try:
            ctrl = controller_for(th, mode)
        except rda.RDAError as exc:
            rows.append({"mode": mode, "u_a": None, "P_el_mean": None, "T_rms_error": None, "T_final": None,
                         "note": str(exc)})
            continue
        for u_a in spec.speeds:
            r = th.response(float(spec.demand), t_final=spec.t_final, u_a=float(u_a), n_points=spec.n_points,
                            controller=ctrl)
            after = r["t"] > 0.0
            err = r["T"][after] - r["command"][after]
            rows.append({"mode": mode, "u_a": float(u_a), "P_el_mean": float(np.mean(r["P_el"])),
                         "T_rms_error": float(np.sqrt(np.mean(err ** 2))), "T_final": float(r["T"][-1]),
                         "note": ""})
    return rows


#: fractions of the command range of the thrust-command curve, advance speeds [m/s] of the four quadrants
COMMAND_FRACTIONS = np.linspace(-1.0, 1.0, 41)
ADVANCE_SPEEDS = np.linspace(-2.0, 2.0, 21)


def steady_curves(thrusters, fraction, u_a):
    """Steady thrust ``th.steady_thrust`` against the command (at ``u_a``) and against the advance speed.

    Returns ``(by_command, by_speed)``: columns ``frac`` [%] and ``<model>__T``, ``<model>__c`` (the
    physical command); ``u_a`` [m/s] and ``<model>__fwd``, ``<model>__rev`` (thrust at +-``fraction``
    of the range: the four quadrants).
    """
    by_command = {"frac": 100.0 * COMMAND_FRACTIONS}
    by_speed = {"u_a": ADVANCE_SPEEDS.copy()}
    a = abs(fraction) or 1.0
    for name, th in thrusters.items():
        c = np.array([command_for(th, f) for f in COMMAND_FRACTIONS])
        by_command[f"{name}__T"] = np.asarray(th.steady_thrust(c, u_a)[0], dtype=float)
        by_command[f"{name}__c"] = c
        fwd, rev = command_for(th, a), command_for(th, -a)
        by_speed[f"{name}__fwd"] = np.asarray(th.steady_thrust(np.full(ADVANCE_SPEEDS.shape, fwd),
                                                               ADVANCE_SPEEDS)[0], dtype=float)
        by_speed[f"{name}__rev"] = np.asarray(th.steady_thrust(np.full(ADVANCE_SPEEDS.shape, rev),
                                                               ADVANCE_SPEEDS)[0], dtype=float)
    return by_command, by_speed


def csv_text(data, names, command_unit="model's unit"):
    """The response columns as CSV with a ``name [unit]`` header (``command_unit``: N with a controller)."""
    import csv
    import io
    cols = [("t [s]", data["t"])]
    for name in names:
        for key, (_, unit) in {**SIGNALS, **EXTRA_SIGNALS}.items():
            col = data.get(f"{name}__{key}")
            if key == "command":
                unit = command_unit
            if col is not None:
                cols.append((f"{name} {key} [{unit}]", col))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([c[0] for c in cols])
    for row in zip(*(c[1] for c in cols)):
        w.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def toml_doc(name, parameter_set, th0, values):
    """The parameter set of model ``name`` (defaults and the user's edits) for ``tomli_w``."""
    rows = parameter_rows(th0, parameter_set)
    params = {r.name: float(values.get(r.name, r.default)) for r in rows}
    return {"thruster": {"model": name, "parameter_set": parameter_set,
                         "command": "N" if name == "first_order" else "physical",
                         "model_source": MODEL_SOURCES.get(name, ""),
                         "set_source": SET_SOURCES[parameter_set]},
            "parameters": params,
            "units": {r.name: r.unit for r in rows},
            "edited": {k: float(v) for k, v in values.items() if not math.isclose(v, params_of(th0)[k])}}


# ---------------------------------------------------------------------- use on a vehicle
def vehicle_options():
    """``{title: name}`` of the built-in matrix vehicles (whose ``[thrusters]`` table takes a model)."""
    out = {}
    for name, title in rda.vehicles.titles().items():
        try:
            rda.vehicles.builtin_path(name)
        except rda.RDAError:
            continue                      # a Python-coded vehicle: no thruster table to write into
        out[title] = name
    return out


def vehicle_file(vehicle_name, th, parameter_set, mode):
    """``(file name, TOML text)``: built-in ``vehicle_name`` with every thruster on ``th``'s model.

    ``th``'s constants (defaults and edits) are written out in full under
    ``[thrusters.parameters]``, ``mode`` (a controller mode, or ``"open_loop"``) as
    ``controller``: ``rda.vehicles.with_thruster_model`` then ``rda.vehicles.dumps``.
    """
    veh = rda.vehicles.load(vehicle_name)
    model = th.NAME
    form = "two_state" if isinstance(th, rda.thrusters.ShaftTwoStateThrusters) else None
    new = rda.vehicles.with_thruster_model(
        veh, model, name=f"{veh.name} ({MODEL_TITLES.get(model, model)})", parameters=params_of(th),
        parameter_set=parameter_set, form=form, controller=None if mode == "open_loop" else mode)
    return f"{vehicle_name}_{model}.toml", rda.vehicles.dumps(new)


def needs_drive(vehicle_name, th):
    """True when the vehicle controllers' thrust demands [N] cannot reach ``th`` without a thruster controller.

    A model on physical commands (volts, N m, rev/s) on a vehicle without a thrust curve.
    """
    if th.NAME == "first_order":
        return False
    return rda.vehicles.load(vehicle_name).params.thruster_model is None
