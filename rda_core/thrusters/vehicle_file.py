"""Thruster models chosen in a vehicle file: the ``[thrusters]`` keys ``model``, ``controller`` and their tables.

Schema (all optional; without ``model`` the file's thrusters are the first-order lag of
``time_constant``/``gain``, or the polynomial block of ``thrust_curve``)::

    [thrusters]
    model = "ambient_flow"            # every thruster's model: rda.thrusters.available()
    parameter_set = "rrc_rov2"        # defaults the parameters start from: "rrc_rov2" or "bluerov2_heavy"
    form = "two_state"                # model "shaft" only: "one_state" (default) or "two_state"
    controller = "combined"           # thruster controller on every thruster: rda.thrusters.CONTROLLERS

    [thrusters.parameters]            # the model's constants (names and units: the model's PARAMS)
    J = 8.0e-4

    [thrusters.controller_parameters] # the controller's options (ThrusterController)
    Kp = 0.25

    [thrusters.override.T3]           # one thruster (by name) differs: model, form, parameters,
    model = "shaft"                   # controller, controller_parameters (the others inherit)
    parameters = { C_t = 4.0 }

A thruster's parameters are the parameter set's values for its model, updated by
``[thrusters.parameters]`` (when its model is the table's) and then by its override's
``parameters``.  With ``thrust_curve`` the propeller models take the normalised command
through that published curve (the T200's in ``examples/bluerov2_standard.toml``);
a thruster controller drives physical commands, so it excludes ``thrust_curve``.
``first_order`` takes ``time_constant`` and ``gain`` (from ``[thrusters]`` or its
parameters) and the force limits ``max_force``/``min_force``.

:func:`validate` checks these keys (every error a
:class:`~rda_core.errors.VehicleFileError` naming the dotted key); :func:`build` makes
the thruster block (and the thruster controller) a loaded vehicle simulates with.
"""

import copy
import math

import numpy as np

from rda_core.arguments import is_real
from rda_core.errors import ConfigurationError, VehicleFileError

#: the parameter sets of :meth:`PropellerThrusters.default_for`
PARAMETER_SETS = ("rrc_rov2", "bluerov2_heavy")
#: keys of [thrusters] read here -> (unit, meaning) (for the README's schema table)
KEYS = {
    "model": ("-", "thruster model of every thruster: axial_flow, ambient_flow, shaft, advance_ratio, "
                   "first_order, motor_lag (default: the first-order lag, or the polynomial thrust_curve)"),
    "parameter_set": ("-", "default parameters of the model: \"rrc_rov2\" (default) or \"bluerov2_heavy\""),
    "form": ("-", "model \"shaft\": \"one_state\" (default, torque in) or \"two_state\" (voltage in)"),
    "controller": ("-", "thruster controller on every thruster: shaft_speed, torque, power, combined "
                        "(default none: the commands go to the model)"),
    "parameters": ("SI", "table of the model's constants overriding the parameter set (units: the model's)"),
    "controller_parameters": ("SI", "table of the controller's options (Kp, Ki, Q_max, P_max, n_min, k, p, "
                                    "eps, r, K_ci, T_lin; friction = true/false)"),
    "override": ("-", "table of one table per thruster name: model, form, parameters, controller, "
                      "controller_parameters of that thruster"),
}
_OVERRIDE_KEYS = ("model", "form", "parameters", "controller", "controller_parameters")
#: magnitude bound of every model constant and controller option [SI]
MAX_CONSTANT = 1e9
_BOOL_OPTIONS = ("friction",)
_FIRST_ORDER = ("time_constant", "gain")


def _thrusters():
    import rda_core.thrusters as thrusters
    return thrusters


def _choice(full, value, allowed):
    if not isinstance(value, str) or value not in allowed:
        raise VehicleFileError(full, f"must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _table(full, value):
    if not isinstance(value, dict):
        raise VehicleFileError(full, f"must be a table (e.g. {full.rsplit('.', 1)[-1]} = {{ key = 1.0 }}), "
                                     f"got {type(value).__name__}")
    return value


def _real(full, value, allow_inf=False):
    if not is_real(value):
        raise VehicleFileError(full, f"must be a number, got {type(value).__name__} {value!r} (write it without "
                                     "quotes; true/false are not numbers)")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise VehicleFileError(full, f"must be finite, got {v}")
    if math.isfinite(v) and abs(v) > MAX_CONSTANT:
        raise VehicleFileError(full, f"{v:g} is beyond {MAX_CONSTANT:g}: no thruster constant reaches that in SI "
                                     "units (check the unit)")
    return v


def _model_class(full, model, form):
    th = _thrusters()
    _choice(f"{full}.model" if full else "thrusters.model", model, th.available())
    if form is not None and model != "shaft":
        raise VehicleFileError(f"{full}.form", "only for model \"shaft\"")
    return th.model_class(model, form or "one_state")


def _params(full, cls, values):
    """Validated constants of ``cls`` (a table of numbers): dict of floats."""
    out = {}
    allowed = tuple(cls.PARAMS) if cls.NAME != "first_order" else _FIRST_ORDER
    for key, value in _table(full, values).items():
        if key not in allowed:
            raise VehicleFileError(f"{full}.{key}", f"model {cls.NAME!r} has no parameter {key!r} (its "
                                                    f"parameters: {', '.join(allowed)})")
        out[key] = _real(f"{full}.{key}", value, allow_inf=key == "P_max")
        if cls.NAME == "first_order":
            if not out[key] > 0:
                raise VehicleFileError(f"{full}.{key}", f"must be > 0, got {out[key]:g}")
            continue
        try:
            cls(**{key: out[key]})
        except ConfigurationError as exc:
            raise VehicleFileError(f"{full}.{key}", str(exc)) from None
    return out


def _options(full, values):
    import inspect

    from rda_core.thrusters.control import ThrusterController, check_option
    allowed = [k for k in inspect.signature(ThrusterController).parameters if k not in ("mode", "thrusters")]
    out = {}
    for key, value in _table(full, values).items():
        if key not in allowed:
            raise VehicleFileError(f"{full}.{key}", f"unknown option (allowed: {', '.join(allowed)})")
        if key in _BOOL_OPTIONS:
            if not isinstance(value, bool):
                raise VehicleFileError(f"{full}.{key}", f"must be true or false, got {value!r}")
            out[key] = value
        else:
            out[key] = _real(f"{full}.{key}", value, allow_inf=key in ("P_max", "Q_max"))
            try:
                check_option(key, out[key])
            except ConfigurationError as exc:
                raise VehicleFileError(f"{full}.{key}", str(exc)) from None
    return out


def validate(t, names, has_curve):
    """Check the thruster-model keys of a ``[thrusters]`` table.

    Parameters
    ----------
    t : dict
        The table as read from TOML.
    names : sequence of str
        The thruster names (validated).
    has_curve : bool
        The table gives ``thrust_curve``.

    Returns
    -------
    dict or None
        ``{"parts": [(model, form, params, controller, options) per thruster],
        "parameter_set": str}``, or None when ``model`` is absent.

    Raises
    ------
    VehicleFileError
        Naming the key.
    """
    present = [k for k in KEYS if k in t]
    if "model" not in t:
        if present:
            raise VehicleFileError(f"thrusters.{present[0]}", "needs thrusters.model (the thruster model it "
                                                              "belongs to)")
        return None
    pset = _choice("thrusters.parameter_set", t.get("parameter_set", "rrc_rov2"), PARAMETER_SETS)
    th = _thrusters()
    model, form = t["model"], t.get("form")
    cls = _model_class("thrusters", model, form)
    base = _params("thrusters.parameters", cls, t.get("parameters", {}))
    ctrl = t.get("controller")
    if ctrl is not None:
        _choice("thrusters.controller", ctrl, th.CONTROLLERS)
    elif "controller_parameters" in t:
        raise VehicleFileError("thrusters.controller_parameters", "needs thrusters.controller")
    options = _options("thrusters.controller_parameters", t.get("controller_parameters", {}))
    overrides = _table("thrusters.override", t.get("override", {}))
    for name in overrides:
        if name not in names:
            raise VehicleFileError(f"thrusters.override.{name}", f"no thruster is named {name!r} (names: "
                                                                 f"{', '.join(names)})")
    parts = []
    for name in names:
        full = f"thrusters.override.{name}"
        o = _table(full, overrides.get(name, {}))
        for key in o:
            if key not in _OVERRIDE_KEYS:
                raise VehicleFileError(f"{full}.{key}", f"unknown key (allowed: {', '.join(_OVERRIDE_KEYS)})")
        m = o.get("model", model)
        f = o.get("form", form if m == model else None)
        c = _model_class(full, m, f) if ("model" in o or "form" in o) else cls
        params = dict(base) if m == model and f == form else {}
        params.update(_params(f"{full}.parameters", c, o.get("parameters", {})))
        mode = o.get("controller", ctrl)
        if "controller" in o:
            if ctrl is None:
                raise VehicleFileError(f"{full}.controller", "a controller on one thruster needs one on all: "
                                                             "set thrusters.controller")
            _choice(f"{full}.controller", mode, th.CONTROLLERS)
        opts = dict(options)
        opts.update(_options(f"{full}.controller_parameters", o.get("controller_parameters", {})))
        parts.append((m, f, params, mode, opts))
    models = {p[0] for p in parts}
    for key in _FIRST_ORDER:
        if key in t and "first_order" not in models:
            raise VehicleFileError(f"thrusters.{key}", "belongs to the first-order lag; no thruster has model "
                                                       "'first_order' (give the model's own parameters)")
    for key in ("dynamics_num", "dynamics_den"):
        if key in t:
            raise VehicleFileError(f"thrusters.{key}", "belongs to the polynomial thruster block; with "
                                                       "thrusters.model the model sets the dynamics")
    if has_curve and ctrl is not None:
        raise VehicleFileError("thrusters.controller", "a thruster controller drives physical commands (volts, "
                                                       "torque, shaft speed): remove thrust_curve or the controller")
    if has_curve and "first_order" in models:
        raise VehicleFileError("thrusters.model", "first_order takes thrust commands [N], not thrust_curve")
    return {"parts": parts, "parameter_set": pset}


def _block(spec_part, pset, names, T, lim, curve, lag):
    """The block of thrusters ``names`` (their T columns and limits) sharing one model and parameters."""
    from rda_core.thrusters.propellers import default_parameters
    model, form, params, _, _ = spec_part
    cls = _thrusters().model_class(model, form or "one_state")
    if model == "first_order":
        return cls(names=names, T=T, command_limits=lim, **{**lag, **params})
    args = default_parameters(cls, pset)
    args.update(params)
    if curve is not None:
        args.update(thrust_curve=curve["thrust_curve"], command_limits=curve["command_limits"])
    return cls(names=names, T=T, **args)


def build(vehicle):
    """The thruster block and thruster controller a vehicle's file declares: ``(actuators, drive or None)``.

    One block of the model for all thrusters when they share model and parameters,
    else a :class:`~rda_core.thrusters.mixed.MixedThrusters` (and
    :class:`~rda_core.thrusters.mixed.MixedDrive`).

    Raises
    ------
    VehicleFileError
        A combination the models refuse (named ``thrusters.model``), e.g. a
        controller mode the model cannot take.
    """
    from rda_core.thrusters.mixed import MixedDrive, MixedThrusters
    p = vehicle.params
    spec, curve = p.thruster_spec, p.thruster_model
    T = np.asarray(vehicle.T, dtype=float)
    lag = {"time_constant": p.time_constant, "gain": p.gain}
    lim = np.asarray(vehicle.input_limits, dtype=float)
    names, parts_spec, pset = p.thruster_names, spec["parts"], spec["parameter_set"]
    try:
        if all(s == parts_spec[0] for s in parts_spec):
            one = _block(parts_spec[0], pset, names, T, lim, curve, lag)
            return one, _controller(parts_spec[0], one)
        parts = [_block(s, pset, (name,), T[:, i:i + 1], lim[i:i + 1],
                        None if curve is None else {"thrust_curve": curve["thrust_curve"],
                                                    "command_limits": curve["command_limits"][i:i + 1]}, lag)
                 for i, (s, name) in enumerate(zip(parts_spec, names))]
        mixed = MixedThrusters(parts)
        if parts_spec[0][3] is None:
            return mixed, None
        return mixed, MixedDrive(mixed, [_controller(s, b) for s, b in zip(parts_spec, parts)])
    except ConfigurationError as exc:
        raise VehicleFileError("thrusters.model", str(exc)) from None


def _controller(spec_part, thrusters):
    mode, options = spec_part[3], spec_part[4]
    if mode is None:
        return None
    return _thrusters().controller(mode, thrusters=thrusters, **options)


def with_model(vehicle, model, *, parameters=None, parameter_set="rrc_rov2", form=None, controller=None,
               controller_parameters=None):
    """A vehicle file's contents with every thruster on ``model`` (what the writer then saves).

    Keys of the previous thruster model are dropped: ``override``; ``time_constant``
    and ``gain`` unless the model is ``first_order``; ``dynamics_num``/``dynamics_den``;
    ``thrust_curve``/``command_limits`` under a thruster controller or with
    ``first_order`` (the force limits ``max_force``/``min_force`` are then the ones
    the curve reached, from the vehicle's ``input_limits``).

    Parameters
    ----------
    vehicle : MatrixVehicle
    model : str
        One of :func:`rda_core.thrusters.available`.
    parameters, controller_parameters : dict, optional
        The model's constants and the controller's options.
    parameter_set, form, controller : str, optional

    Returns
    -------
    dict
        Unvalidated: :func:`rda_core.vehicles.schema.parse` checks it.
    """
    out = copy.deepcopy(vehicle.params.data)
    t = out.setdefault("thrusters", {})
    for key in list(KEYS) + ["dynamics_num", "dynamics_den"]:
        t.pop(key, None)
    if model != "first_order":
        for key in _FIRST_ORDER:
            t.pop(key, None)
    if (controller is not None or model == "first_order") and "thrust_curve" in t:
        for key in ("thrust_curve", "command_limits"):
            t.pop(key, None)
        lim = np.asarray(vehicle.input_limits, dtype=float)
        t["max_force"], t["min_force"] = lim[:, 1].tolist(), lim[:, 0].tolist()
    t["model"] = model
    t["parameter_set"] = parameter_set
    if form is not None:
        t["form"] = form
    parameters = dict(parameters or {})
    if model == "first_order" and "max_force" in parameters:      # the lag's limit is the table's max_force
        t["max_force"] = float(parameters.pop("max_force"))
        t.pop("min_force", None)
    if parameters:
        t["parameters"] = {k: float(v) for k, v in parameters.items()}
    if controller is not None:
        t["controller"] = controller
        if controller_parameters:
            t["controller_parameters"] = {k: (v if isinstance(v, bool) else float(v))
                                          for k, v in controller_parameters.items() if v is not None}
    return out


__all__ = ["validate", "build", "with_model", "KEYS", "PARAMETER_SETS", "MAX_CONSTANT"]
