"""A simulation result as plot columns and plot groups (no UI imports).

numpy is used here only to convert radians to degrees for display.
"""

from typing import NamedTuple

import numpy as np

#: display unit for core units that are shown converted
DISPLAY_UNITS = {"rad": "deg", "rad/s": "deg/s"}


class Signal(NamedTuple):
    """One plotted column: ``key`` in the source, its display unit, dashed or not."""

    key: str
    unit: str
    dashed: bool = False


class Group(NamedTuple):
    """One figure: a title, and its signals (``kind`` "time" or "xy")."""

    title: str
    signals: tuple
    kind: str = "time"


def _display(unit, values):
    if unit in DISPLAY_UNITS:
        return DISPLAY_UNITS[unit], np.degrees(values)
    return unit, np.asarray(values, dtype=float)


def plot_data(result):
    """Columns and plot groups of a result.

    Parameters
    ----------
    result : rda_core.SimulationResult

    Returns
    -------
    data : dict of str -> ndarray
        ``"t"`` and every signal of ``result.columns()``, angles in degrees.
    units : dict of str -> str
        Display unit of every column.
    groups : tuple of Group
    """
    data, units = {}, {}
    for name, unit, values in result.columns():
        units[name], data[name] = _display(unit, values)
    return data, units, plot_groups(result.plant, units)


def plant_units(plant):
    """Display units of the signals a run of ``plant`` will have (before running it).

    Parameters
    ----------
    plant : rda_core.Plant

    Returns
    -------
    dict of str -> str
    """
    pairs = list(zip(plant.state_names, plant.state_units))
    if plant.controller is not None:
        pairs += list(zip(plant.input_names, plant.input_units))
    src = plant.command_source
    pairs += list(zip(src.input_names, src.input_units))
    if plant.actuators is not None:
        pairs += list(zip(plant.actuators.output_names, plant.vehicle.input_units))
    return {n: DISPLAY_UNITS.get(u, u) for n, u in pairs}


_RIGID_BODY = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")


def _by_unit(title, sigs):
    """One group per unit (fin angles in deg and propeller speed in rpm get their own axes)."""
    units = list(dict.fromkeys(s.unit for s in sigs))
    if len(units) <= 1:
        return [Group(title, sigs)] if sigs else []
    return [Group(f"{title} [{u}]", tuple(s for s in sigs if s.unit == u)) for u in units]


def plot_groups(plant, units):
    """The figures for a plant's signals.

    Parameters
    ----------
    plant : rda_core.Plant
    units : dict of str -> str
        Display unit of every available signal (:func:`plant_units`, or the
        result's columns).

    Returns
    -------
    tuple of Group
        Only groups with at least one available signal.
    """
    def signals(names, dashed=False):
        return tuple(Signal(n, units[n], dashed) for n in names if n in units)

    groups = [
        Group("Position", signals(("x", "y", "z")) + signals(("x_d", "y_d", "z_d"), dashed=True)),
        Group("Attitude", signals(("phi", "theta", "psi")) + signals(("phi_d", "theta_d", "psi_d"), dashed=True)),
        Group("Linear velocity", signals(("u", "v", "w"))),
        Group("Angular velocity", signals(("p", "q", "r"))),
    ]
    groups += _by_unit("Commands", signals(tuple(plant.command_source.input_names)))
    extra = tuple(n for n in plant.vehicle.state_names if n not in _RIGID_BODY)
    groups += _by_unit("Actuator states", signals(extra))
    if plant.actuators is not None:
        groups += _by_unit("Actuator outputs (thruster forces)", signals(tuple(plant.actuators.output_names)))
    if "x" in units and "y" in units:
        groups.append(Group("Trajectory x-y (top view)", signals(("x", "y")), "xy"))
    if "x" in units and "z" in units:
        groups.append(Group("Trajectory x-z (side view, depth down)", signals(("x", "z")), "xy"))
    return tuple(g for g in groups if g.signals)
