"""Components of a vehicle design: primitive solids, point masses and CAD values.

A design is a list of :class:`Component` objects, each immutable and validated
on construction.  Sizes are in metres, masses in kg, densities in kg/m^3,
positions in the body frame (x forward, y starboard, z down, SNAME 1950).

Shapes and their ``size``:

=========== ======================== =============================================
shape       size                     orientation
=========== ======================== =============================================
``box``     (length, width, height)  edges along body x, y, z
``cylinder`` (length, diameter)      ``axis``: ``"x"``, ``"y"``, ``"z"`` or a vector
``sphere``  (diameter,)              -
``point``   ()                       a point mass (no volume, no inertia of its own)
``cad``     ()                       whole-vehicle or sub-assembly values from CAD:
                                     ``mass``, ``inertia`` about its own CG,
                                     ``volume`` and ``cb``
=========== ======================== =============================================

>>> from rda_core.design import Component
>>> Component("float 1", "cylinder", (0.92, 0.12), mass=4.5, position=(0, 0.15, -0.15))
... # doctest: +ELLIPSIS
Component(name='float 1', shape='cylinder', ...)
"""

import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from rda_core.design import _checks
from rda_core.design._checks import LENGTH, MAX_DENSITY, MAX_DRAG_COEFFICIENT, MAX_INERTIA, MAX_MASS, MAX_VOLUME
from rda_core.errors import DesignError

SHAPES = ("box", "cylinder", "sphere", "point", "cad")

#: size field names per shape (used in error messages and the app's table)
SIZE_FIELDS = MappingProxyType({"box": ("length", "width", "height"), "cylinder": ("length", "diameter"),
                               "sphere": ("diameter",), "point": (), "cad": ()})

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _finite(name, fld, value, **bounds):
    return _checks.number(fld, value, name, **bounds)


def _positive(name, fld, value, **bounds):
    return _checks.number(fld, value, name, positive=True, **bounds)


def _vector(name, fld, value, **bounds):
    return _checks.numbers(fld, value, 3, name, what="numbers [m]", **(bounds or LENGTH))


def axis_vector(axis, name="?"):
    """Unit vector of a component axis.

    Parameters
    ----------
    axis : {"x", "y", "z"} or array_like (3,)
        A body axis name or a direction (normalised here).
    name : str
        Component name for the error message.

    Returns
    -------
    ndarray (3,)
    """
    if isinstance(axis, str):
        if axis.lower() not in _AXES:
            raise DesignError("axis", f'must be "x", "y", "z" or a vector, got {axis!r}', name)
        return np.array(_AXES[axis.lower()])
    vec = np.array(_vector(name, "axis", axis, high=1e6, unit="-", reason="write a direction with components near 1"))
    norm = np.linalg.norm(vec)
    if norm < 1e-9:
        raise DesignError("axis", "must not be the zero vector (length below 1e-9)", name)
    return vec / norm


@dataclass(frozen=True)
class Component:
    """One part of a vehicle design (immutable; validated on construction).

    Parameters
    ----------
    name : str
        Unique, non-empty label (used in messages).
    shape : {"box", "cylinder", "sphere", "point", "cad"}
    size : tuple of float
        [m] (length, width, height) for a box, (length, diameter) for a
        cylinder, (diameter,) for a sphere, () for a point or CAD entry.
    mass : float or None
        [kg].  Give exactly one of ``mass`` and ``density`` for solids;
        points and CAD entries need ``mass``.
    position : array_like (3,)
        [m] centre of the solid (CG of a CAD entry) in the body frame.
    axis : {"x", "y", "z"} or array_like (3,)
        Cylinder axis (ignored by other shapes).
    density : float or None
        [kg/m^3] uniform density; mass = density * volume.
    flooded : bool
        Free-flooding (frame, fairing): its volume gives no buoyancy.
    hydrodynamic : bool
        Include in added mass and drag (default True; points and CAD entries
        never contribute).
    Cd : float or None
        Drag coefficient across the component (default 1.2 for a cylinder,
        1.05 for a box, 0.5 for a sphere).
    Cd_axial : float or None
        Drag coefficient along a cylinder's axis, on its end area (default 0.9).
    inertia : tuple of 6 float or None
        CAD only: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) [kg m^2] about the entry's own
        CG, products as the integrals ``int(x y dm)`` (as the RDA paper prints them).
    volume : float
        CAD only: displaced volume [m^3] (default 0).
    cb : array_like (3,) or None
        CAD only: centre of that volume [m] (default ``position``).
    """

    name: str
    shape: str
    size: tuple = ()
    mass: float = None
    position: tuple = (0.0, 0.0, 0.0)
    axis: object = "x"
    density: float = None
    flooded: bool = False
    hydrodynamic: bool = True
    Cd: float = None
    Cd_axial: float = None
    inertia: tuple = None
    volume: float = 0.0
    cb: tuple = None
    _dims: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self):
        name = self.name
        if not isinstance(name, str) or not name.strip():
            raise DesignError("name", "must be a non-empty string", str(name)[:40])
        _checks.name("name", name, name[:40])
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            raise DesignError("shape", f"must be one of {', '.join(SHAPES)}, got {self.shape!r}", name)
        object.__setattr__(self, "position", _vector(name, "position", self.position))
        object.__setattr__(self, "_dims", self._check_size())
        self._check_mass()
        if self.shape == "cylinder":
            object.__setattr__(self, "axis", tuple(float(v) for v in axis_vector(self.axis, name)))
        for key in ("Cd", "Cd_axial"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, _positive(name, key, getattr(self, key), high=MAX_DRAG_COEFFICIENT,
                                                        unit="", reason="drag coefficients of bluff bodies are "
                                                                        "0.1 to 2"))
        for key in ("flooded", "hydrodynamic"):
            object.__setattr__(self, key, _checks.flag(key, getattr(self, key), name))
        if self.shape == "cad":
            self._check_cad()

    def _check_size(self):
        fields = SIZE_FIELDS[self.shape]
        raw = self.size
        if isinstance(raw, np.ndarray):
            raw = raw.tolist()
        size = tuple(raw) if isinstance(raw, (list, tuple)) else (raw,)
        if len(size) != len(fields):
            raise DesignError("size", f"a {self.shape} needs {len(fields)} value(s) "
                                      f"({', '.join(fields) or 'none'}), got {len(size)}", self.name)
        dims = tuple(_positive(self.name, f, v, **LENGTH) for f, v in zip(fields, size))
        object.__setattr__(self, "size", dims)
        return dims

    def _check_mass(self):
        has_m, has_rho = self.mass is not None, self.density is not None
        if self.shape in ("point", "cad"):
            if not has_m:
                raise DesignError("mass", f"a {self.shape} entry needs a mass [kg]", self.name)
            if has_rho:
                raise DesignError("density", f"a {self.shape} entry has no density (give mass)", self.name)
        elif has_m == has_rho:
            raise DesignError("mass", "give exactly one of mass [kg] or density [kg/m^3]", self.name)
        if has_m:
            m = _finite(self.name, "mass", self.mass, high=MAX_MASS, unit="kg",
                        reason="twice the heaviest submarine ever built")
            if m < 0 or (m == 0 and self.shape in ("point", "cad")):
                raise DesignError("mass", f"must be {'> 0' if self.shape in ('point', 'cad') else '>= 0'}, "
                                          f"got {m:g}", self.name)
            object.__setattr__(self, "mass", m)
        else:
            object.__setattr__(self, "density", _positive(self.name, "density", self.density, high=MAX_DENSITY,
                                                          unit="kg/m^3", reason="osmium, the densest element, "
                                                                                "is 22,590 kg/m^3"))

    def _check_cad(self):
        inertia = self.inertia.tolist() if isinstance(self.inertia, np.ndarray) else self.inertia
        if not isinstance(inertia, (list, tuple)) or len(inertia) != 6:
            raise DesignError("inertia", "a CAD entry needs (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) [kg m^2]", self.name)
        vals = tuple(_finite(self.name, f"inertia.{k}", v, high=MAX_INERTIA, unit="kg m^2")
                     for k, v in zip(("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"), inertia))
        object.__setattr__(self, "inertia", vals)
        vol = _finite(self.name, "volume", self.volume, high=MAX_VOLUME, unit="m^3",
                      reason="1e8 kg of vehicle displaces 1e5 m^3")
        if vol < 0:
            raise DesignError("volume", f"must be >= 0, got {vol:g}", self.name)
        object.__setattr__(self, "volume", vol)
        cb = self.position if self.cb is None else _vector(self.name, "cb", self.cb)
        object.__setattr__(self, "cb", cb)

    # ------------------------------------------------------------------ derived values

    @property
    def solid_volume(self):
        """Geometric volume of the solid [m^3] (0 for points; CAD: its ``volume``)."""
        d = self._dims
        if self.shape == "box":
            return d[0] * d[1] * d[2]
        if self.shape == "cylinder":
            return math.pi * (d[1] / 2) ** 2 * d[0]
        if self.shape == "sphere":
            return math.pi * d[0] ** 3 / 6
        return float(self.volume) if self.shape == "cad" else 0.0

    @property
    def displaced_volume(self):
        """Volume that gives buoyancy [m^3]: 0 when flooded."""
        return 0.0 if self.flooded else self.solid_volume

    @property
    def buoyancy_centre(self):
        """Centre of the displaced volume in the body frame [m], ndarray (3,)."""
        return np.array(self.cb if self.shape == "cad" else self.position)

    @property
    def total_mass(self):
        """Mass [kg]: given, or density times volume."""
        return self.mass if self.mass is not None else self.density * self.solid_volume

    @property
    def inertia_own(self):
        """Inertia tensor about the component's own CG, body axes [kg m^2], ndarray (3, 3)."""
        m, d = self.total_mass, self._dims
        if self.shape == "box":
            lx, ly, lz = d
            return np.diag([ly * ly + lz * lz, lx * lx + lz * lz, lx * lx + ly * ly]) * (m / 12)
        if self.shape == "cylinder":
            length, r = d[0], d[1] / 2
            e = np.array(self.axis)
            i_axial, i_trans = m * r * r / 2, m * (3 * r * r + length * length) / 12
            return i_trans * (np.eye(3) - np.outer(e, e)) + i_axial * np.outer(e, e)
        if self.shape == "sphere":
            return np.eye(3) * (0.4 * m * (d[0] / 2) ** 2)
        if self.shape == "cad":
            ixx, iyy, izz, ixy, ixz, iyz = self.inertia
            return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
        return np.zeros((3, 3))

    @property
    def is_hydrodynamic(self):
        """True when the component takes part in added mass and drag."""
        return self.hydrodynamic and self.shape in ("box", "cylinder", "sphere")

    def replace(self, **changes):
        """A copy with some fields changed (validated again).

        Returns
        -------
        Component
        """
        values = {k: getattr(self, k) for k in ("name", "shape", "size", "mass", "density", "position",
                                                  "axis", "flooded", "hydrodynamic", "Cd", "Cd_axial",
                                                  "inertia", "volume", "cb")}
        values.update(changes)
        return Component(**values)


def check_components(components):
    """Validate a component list as a whole (non-empty, unique names, some mass).

    Parameters
    ----------
    components : sequence of Component

    Returns
    -------
    tuple of Component
    """
    if isinstance(components, (str, bytes, dict)) or not hasattr(components, "__iter__"):
        raise DesignError("components", f"must be a list of Component objects, got {type(components).__name__}")
    comps = tuple(components)
    if len(comps) > _checks.MAX_COMPONENTS:
        raise DesignError("components", f"at most {_checks.MAX_COMPONENTS} components, got {len(comps)}")
    if not comps:
        raise DesignError("components", "a design needs at least one component")
    seen = set()
    for c in comps:
        if not isinstance(c, Component):
            raise DesignError("components", f"expected Component objects, got {type(c).__name__}")
        if c.name in seen:
            raise DesignError("name", "names must be unique (used twice)", c.name)
        seen.add(c.name)
    if sum(c.total_mass for c in comps) <= 0:
        raise DesignError("mass", "the components' total mass must be > 0")
    return comps
