"""From a design to a vehicle file (schema of :mod:`rda_core.vehicles.schema`) and back.

:func:`build_vehicle` returns the TOML dict: ``rda_core.vehicles.loads(
tomli_w.dumps(build_vehicle(design)))`` gives a :class:`MatrixVehicle`.  The
design's inputs are kept in the free-form ``[design]`` table, so
:func:`design_from_dict` rebuilds the design from a saved file.
"""

import numpy as np
import tomli_w

from rda_core.design.calculator import Design, calculate
from rda_core.design.components import Component
from rda_core.errors import DesignError
from rda_core.vehicles.schema import ADDED_MASS_KEYS, LINEAR_DAMPING_KEYS, QUADRATIC_DAMPING_KEYS, SCHEMA_VERSION

_OPTION_KEYS = ("added_mass_rule", "added_mass_full", "axial", "toolbox_surge", "damping_method",
                "linear_speeds", "scale_lengths", "g")
_COMPONENT_KEYS = ("name", "shape", "size", "mass", "position", "axis", "density", "flooded", "hydrodynamic",
                   "Cd", "Cd_axial", "inertia", "volume", "cb")
_AXIS_NAMES = {(1.0, 0.0, 0.0): "x", (0.0, 1.0, 0.0): "y", (0.0, 0.0, 1.0): "z"}


def component_to_dict(c):
    """TOML-ready dict of a component (None fields left out)."""
    d = {"name": c.name, "shape": c.shape, "size": list(c.size), "position": list(c.position)}
    if c.shape == "cylinder":
        d["axis"] = _AXIS_NAMES.get(tuple(c.axis), list(c.axis))
    for key in ("mass", "density", "Cd", "Cd_axial"):
        if getattr(c, key) is not None:
            d[key] = getattr(c, key)
    if c.flooded:
        d["flooded"] = True
    if not c.hydrodynamic:
        d["hydrodynamic"] = False
    if c.shape == "cad":
        d.update(inertia=list(c.inertia), volume=c.volume, cb=list(c.cb))
    return d


def component_from_dict(d):
    """Component from :func:`component_to_dict` output (validated)."""
    if not isinstance(d, dict):
        raise DesignError("components", f"each component must be a table, got {type(d).__name__}")
    values = dict(d)
    unknown = sorted(str(k) for k in values if k not in _COMPONENT_KEYS)
    if unknown:
        raise DesignError("components", f"component {str(d.get('name', '?'))[:40]!r}: unknown key(s) "
                                        f"{', '.join(unknown)} (allowed: {', '.join(_COMPONENT_KEYS)})")
    for key in ("name", "shape"):
        if key not in values:
            raise DesignError("components", f"component {str(d.get('name', '?'))[:40]!r}: required key {key!r} "
                                            "is missing")
    for key in ("size", "position", "inertia", "cb"):
        if isinstance(values.get(key), list):
            values[key] = tuple(values[key])
    return Component(**values)


def design_to_dict(design):
    """The ``[design]`` table: components and options."""
    out = {"components": [component_to_dict(c) for c in design.components],
           "water": design.water if isinstance(design.water, str) else float(design.water)}
    for key in _OPTION_KEYS:
        value = getattr(design, key)
        if value is not None:
            out[key] = list(value) if isinstance(value, tuple) else value
    out["reference"] = {k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in design.reference.items()}
    return out


def design_from_dict(table, name="design", thrusters=None, description=""):
    """Rebuild a :class:`Design` from a ``[design]`` table.

    Raises
    ------
    DesignError
        Naming the option or the component and field that is invalid.
    """
    if not isinstance(table, dict):
        raise DesignError("design", f"must be a table, got {type(table).__name__}")
    opts = {k: table[k] for k in _OPTION_KEYS if k in table}
    for key in ("linear_speeds", "scale_lengths"):
        if isinstance(opts.get(key), list):
            opts[key] = tuple(opts[key])
    if "reference" in table:
        if not isinstance(table["reference"], dict):
            raise DesignError("reference", f"must be a table, got {type(table['reference']).__name__}")
        opts["reference"] = dict(table["reference"])
    comps = table.get("components", [])
    if not isinstance(comps, (list, tuple)):
        raise DesignError("components", f"must be a list of component tables, got {type(comps).__name__}")
    comps = tuple(component_from_dict(d) for d in comps)
    return Design(name=name, components=comps, water=table.get("water", "sea"), thrusters=thrusters,
                  description=description, **opts)


def _clean(values, scale=1.0):
    """Floats with round-off (|v| < 1e-12 scale) set to 0 and -0.0 to 0.0, as nested lists."""
    arr = np.asarray(values, dtype=float)
    arr = np.where(np.abs(arr) < 1e-12 * scale, 0.0, arr) + 0.0
    return arr.tolist()


def _diag_keys(keys, values):
    return {k: v for k, v in zip(keys, _clean(-np.asarray(values, dtype=float)))}


def build_vehicle(design, result=None):
    """Vehicle-file dict of a design (schema version 1).

    Parameters
    ----------
    design : Design
        Needs ``thrusters`` (the ``[thrusters]`` table).
    result : DesignResult or None
        From :func:`calculate` (computed when None).

    Returns
    -------
    dict
        TOML-ready: ``tomli_w.dumps`` writes it, ``rda_core.vehicles.loads``
        reads it back.
    """
    if not design.thrusters:
        raise DesignError("thrusters", "a vehicle file needs a [thrusters] table (T or position + direction)")
    res = calculate(design) if result is None else result
    if res.hydro.B <= 0:
        raise DesignError("volume", "the design displaces no volume (all components flooded or points): "
                                    "a vehicle file needs B > 0")
    mp, hy = res.mass, res.hydro
    I = np.array(_clean(mp.inertia, np.abs(mp.inertia).max()))
    size = max(1.0, float(np.abs(res.extent).max()))
    coupled = np.count_nonzero(res.M_A - np.diag(np.diag(res.M_A)))
    added = ({"matrix": _clean(-res.M_A, np.abs(res.M_A).max())} if coupled
             else _diag_keys(ADDED_MASS_KEYS, np.diag(res.M_A)))
    rule = "the original toolbox's rule (compatibility)" if design.added_mass_rule == "toolbox" else \
        "strip theory with DNV-RP-H103 coefficients"
    return {
        "schema_version": SCHEMA_VERSION,
        "name": design.name,
        "description": design.description
        or f"Generated by the RDA vehicle designer from {len(design.components)} components.",
        "provenance": {"source": "rda_core.design (parameter calculator)", "added_mass": rule,
                       "damping": f"quadratic: {design.damping_method}; linear: describing-function equivalent "
                                  f"at amplitudes {list(design.linear_speeds)}"},
        "design": design_to_dict(design),
        "environment": {"rho": float(design.rho), "g": float(design.g)},
        "rigid_body": {"mass": float(mp.mass), "r_G": _clean(mp.cg, size),
                       "Ixx": float(I[0, 0]), "Iyy": float(I[1, 1]), "Izz": float(I[2, 2]),
                       "Ixy": float(-I[0, 1]) + 0.0, "Ixz": float(-I[0, 2]) + 0.0, "Iyz": float(-I[1, 2]) + 0.0,
                       "inertia_about": "CG"},
        "hydrostatics": {"W": float(hy.W), "B": float(hy.B), "r_B": _clean(hy.cb, size)},
        "added_mass": added,
        "damping": {**_diag_keys(LINEAR_DAMPING_KEYS, res.D_lin), **_diag_keys(QUADRATIC_DAMPING_KEYS, res.D_quad)},
        "thrusters": dict(design.thrusters),
    }


def vehicle_toml(design, result=None):
    """TOML text of :func:`build_vehicle`."""
    return tomli_w.dumps(build_vehicle(design, result))
