"""Which plants and operating points an analysis can use for a given vehicle.

A fin-driven vehicle (DSRV, NPS AUV II) has no thruster block, no thruster
matrix to allocate with, no hover (its fins make no force at rest) and no
closed loop with the paper's PID (which needs a thruster matrix); offering
them would only produce errors or duplicates.  These functions list what
exists, decided from the vehicle itself:

* ``"thrusters"``: vehicle + its thruster dynamics, inputs the thruster
  commands (only if the vehicle declares thrusters, ``default_actuators()``).
* ``"allocation"``: vehicle + thrusters + the allocation (force demand),
  needs a thruster matrix ``T``.
* ``"vehicle"``: the vehicle alone; its inputs are the thruster forces (ROVs)
  or its own actuator commands (fin angles, propeller speed).
* ``"pid"``: closed loop with the paper's PID (set point), where
  :class:`rda_core.control.PID` binds to the vehicle.

Operating points: ``"default"`` (the vehicle's default scenario) always;
``"hover"`` (all velocities 0, thrust solved for) for vehicles with a thruster
matrix; ``"surge"`` (steady surge speed) for vehicles with a surge velocity
state ``u`` and open-loop inputs.  A closed loop is analysed at its set-point
equilibrium (``"default"``) only.
"""

from rda_core.errors import ConfigurationError

PLANT_LABELS = {
    "thrusters": "Vehicle + thrusters (commands)",
    "allocation": "Vehicle + thrusters + allocation (force demand)",
    "vehicle": "Vehicle alone (thruster forces)",
    "pid": "Closed loop with the paper's PID (set point)",
}
#: label of ``"vehicle"`` for a vehicle without thrusters
FIN_VEHICLE_LABEL = "Vehicle (its fin and propeller commands)"
POINT_LABELS = {"default": "Default scenario", "hover": "Hover trim", "surge": "Steady surge speed"}


def _has_thrusters(vehicle):
    make = getattr(vehicle, "default_actuators", None)
    return make is not None and make() is not None


def build_analysis_plant(vehicle, kind):
    """The plant of one of :func:`plant_kinds` (composition through rda_core's public API).

    Raises
    ------
    ConfigurationError
        ``kind`` does not exist for this vehicle.
    """
    from rda_core import control
    from rda_core.simulation import build_plant
    if kind == "vehicle":
        return build_plant(vehicle, actuators=None)
    if kind == "thrusters":
        if not _has_thrusters(vehicle):
            raise ConfigurationError(f"{getattr(vehicle, 'name', 'the vehicle')} has no thrusters")
        return build_plant(vehicle)
    if kind == "allocation":
        if not (_has_thrusters(vehicle) and hasattr(vehicle, "T")):
            raise ConfigurationError(f"{getattr(vehicle, 'name', 'the vehicle')} has no thruster matrix to "
                                     "allocate with")
        return build_plant(vehicle, controller=control.Allocation())
    if kind == "pid":
        return build_plant(vehicle, controller=control.PID.paper())
    raise ConfigurationError(f"plant kind must be one of {list(PLANT_LABELS)}, got {kind!r}")


def plant_kinds(vehicle):
    """The plants that exist for ``vehicle``: dict kind -> label, in display order."""
    out = {}
    thrusters = _has_thrusters(vehicle)
    for kind, label in PLANT_LABELS.items():
        if kind == "vehicle":
            out[kind] = label if thrusters else FIN_VEHICLE_LABEL
            continue
        try:
            build_analysis_plant(vehicle, kind)
        except (ConfigurationError, ValueError, TypeError, AttributeError):
            continue
        out[kind] = label
    return out


def operating_points(vehicle, kind):
    """The operating points that exist for ``vehicle`` and plant ``kind``: dict key -> label."""
    if not isinstance(kind, str) or kind not in PLANT_LABELS:
        raise ConfigurationError(f"plant kind must be one of {list(PLANT_LABELS)}, got {kind!r}")
    out = {"default": POINT_LABELS["default"]}
    if kind == "pid":
        return out
    if _has_thrusters(vehicle) and hasattr(vehicle, "T"):
        out["hover"] = POINT_LABELS["hover"]
    if "u" in tuple(vehicle.state_names):
        out["surge"] = POINT_LABELS["surge"]
    return out
