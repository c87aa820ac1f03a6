"""Which controllers a page offers for a vehicle, and their gains as fields.

Everything is read from the controller classes themselves (no list of
class names in the app):

* :func:`offered`: the classes of ``rda.control.CONTROLLERS`` whose
  ``applies_to(vehicle)`` is true (and why the others do not apply);
* :func:`start`: ``Cls.default_for(vehicle)``, the gains a page starts from;
* :func:`shown_gains`, :func:`gain_dofs`, :func:`gains_of`: the fields of a
  controller, one per declared :class:`~rda_core.control._base.Gain` and DOF
  (name, unit per DOF via ``Gain.unit_for``, bounds ``lower .. upper``);
* :func:`build`: ``controller.with_gains(...)`` after checking each value
  against its gain's bounds (an :class:`~rda_app.components.errors.InputError`
  names the field);
* :func:`setpoint_dofs`: the DOFs a set point can be given on (those the
  controller controls).
"""

import math

import numpy as np

import rda_core as rda
from rda_app.components.errors import InputError

ETA = ("x", "y", "z", "phi", "theta", "psi")
ANGLES = ("phi", "theta", "psi")


def offered(vehicle):
    """``({name: class}, {name: reason})``: the controllers that apply to ``vehicle``, and why the rest do not."""
    ok, why = {}, {}
    for name, cls in rda.control.CONTROLLERS.items():
        applies, reason = cls.applies_to(vehicle) if vehicle is not None else (False, "no vehicle")
        if applies:
            ok[name] = cls
        else:
            why[name] = reason
    return ok, why


def start(vehicle, name):
    """``CONTROLLERS[name].default_for(vehicle)``; an RDAError says why when it does not apply."""
    cls = rda.control.CONTROLLERS.get(name)
    if cls is None:
        raise InputError(f"Controller: unknown {name!r}; choose one of {', '.join(rda.control.CONTROLLERS)}")
    applies, reason = cls.applies_to(vehicle)
    if not applies:
        usable = ", ".join(offered(vehicle)[0]) or "none"
        raise InputError(f"{reason} (controllers for this vehicle: {usable})")
    return cls.default_for(vehicle)


def _values(controller, name):
    return np.atleast_1d(np.asarray(getattr(controller, name), dtype=float))


def shown_gains(controller):
    """The declared gains (``type(controller).GAINS``) with finite values: one field per DOF each."""
    return tuple(g for g in type(controller).GAINS if np.all(np.isfinite(_values(controller, g.name))))


def gain_dofs(controller, name):
    """The DOF labels of one gain: a scalar gain named ``*_psi`` is on psi, else the matching DOF tuple."""
    n = _values(controller, name).size
    suffix = name.rsplit("_", 1)[-1]
    if n == 1 and "_" in name and suffix in ETA:
        return (suffix,)
    for cand in (getattr(controller, "dofs", ()), getattr(controller, "position_dofs", ())):
        if len(cand) == n:
            return tuple(cand)
    return tuple(str(i + 1) for i in range(n))


def gains_of(controller):
    """``{gain: [value per DOF]}`` of the shown gains."""
    return {g.name: [float(v) for v in _values(controller, g.name)] for g in shown_gains(controller)}


def field_label(gain, dof):
    """``"Kp z [N/m]"``."""
    return f"{gain.name} {dof} [{gain.unit_for(dof)}]"


def check_gain(gain, dof, value):
    """``value`` as a float within the gain's bounds (else InputError naming the field)."""
    label = field_label(gain, dof)
    if value is None or isinstance(value, bool):
        raise InputError(f"{label}: a number is required, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{label}: a finite number is required, got {v}")
    lower = gain.lower if not gain.positive else max(gain.lower, 0.0)
    if v < lower or (gain.positive and v <= 0):
        rule = f"> 0 and >= {lower:g}" if gain.positive else f">= {lower:g}"
        raise InputError(f"{label}: must be {rule} (range {gain.lower:g} .. {gain.upper:g}), got {v:g}")
    if v > gain.upper:
        raise InputError(f"{label}: must be <= {gain.upper:g} (range {gain.lower:g} .. {gain.upper:g}), got {v:g}")
    return v


def build(base, gains):
    """``base.with_gains(**gains)`` with every value checked against its gain's bounds.

    Parameters
    ----------
    base : rda_core.control._base.Controller
    gains : dict
        ``{gain: [value per DOF]}`` (the keys of :func:`gains_of`).
    """
    declared = {g.name: g for g in type(base).GAINS}
    checked = {}
    for name, values in gains.items():
        gain = declared.get(name)
        if gain is None:
            raise InputError(f"{type(base).__name__} has no gain {name!r}")
        dofs = gain_dofs(base, name)
        checked[name] = [check_gain(gain, d, v) for d, v in zip(dofs, values)]
    return base.with_gains(**checked) if checked else base


def setpoint_dofs(controller):
    """The NED DOFs the controller tracks (a set point on any other DOF would be ignored)."""
    return tuple(d for d in ETA if d in tuple(getattr(controller, "dofs", ()) or ()))


def for_worker(controller):
    """``controller`` in a form a worker process can receive (pickle).

    An LQR keeps its design's python-control linearisation (not picklable);
    the law does not need it, so the copy sent to the worker drops it.
    """
    design = controller.arguments.get("design") if hasattr(controller, "arguments") else None
    if isinstance(design, dict) and design.get("linearization") is not None:
        return controller.with_gains(design={**design, "linearization": None})
    return controller
