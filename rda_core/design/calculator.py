"""A whole design and one call that derives every parameter from it.

:class:`Design` holds the components and the calculator's options (all
immutable); :func:`calculate` returns a :class:`DesignResult` with the mass
properties, hydrostatics, added mass and damping.  It is pure: edit a design
with :meth:`Design.replace` / :meth:`Design.with_component` and calculate again.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from rda_core.design import _checks
from rda_core.design.added_mass import added_mass
from rda_core.design.components import Component, check_components
from rda_core.design.damping import OXFORD_ROV, linear_from_quadratic, quadratic_drag, scale_quadratic_damping
from rda_core.design.hydrostatics import G, Hydrostatics, hydrostatics, neutral_trim, water_density
from rda_core.design.mass_properties import MassProperties, mass_properties
from rda_core.errors import DesignError

DAMPING_METHODS = ("strips", "scaled")


@dataclass(frozen=True)
class Design:
    """A vehicle design: components plus the calculator's options.

    Parameters
    ----------
    name : str
    components : tuple of Component
    water : {"sea", "fresh"} or float
        Water, or its density [kg/m^3].
    g : float  [m/s^2]
    added_mass_rule : {"strip", "toolbox"}
        See :func:`rda_core.design.added_mass.added_mass`.
    added_mass_full : bool
        Keep the couplings (full 6x6) or the diagonal only.
    axial : {"dnv", "none"}
        End-on added mass of slender components.
    toolbox_surge : float
        -X_udot [kg] of the toolbox rule.
    damping_method : {"strips", "scaled"}
        Quadratic drag from the components' strips, or scaled from ``reference``.
    reference : dict
        Reference vehicle of the scaling rule (default the Oxford ROV).
    scale_lengths : tuple of 3 float or None
        Vehicle length, width, height [m] for the scaling rule (default: the
        components' bounding box).
    linear_speeds : tuple of 6 float
        Motion amplitudes [m/s, rad/s] of the linear-damping estimate.
    description : str
    thrusters : dict or None
        The vehicle file's ``[thrusters]`` table (needed by the vehicle file).
    """

    name: str
    components: tuple
    water: object = "sea"
    g: float = G
    added_mass_rule: str = "strip"
    added_mass_full: bool = True
    axial: str = "dnv"
    toolbox_surge: float = 0.6
    damping_method: str = "strips"
    reference: dict = field(default_factory=lambda: dict(OXFORD_ROV))
    scale_lengths: tuple = None
    linear_speeds: tuple = (0.5, 0.5, 0.5, 0.5, 0.5, 0.5)
    description: str = ""
    thrusters: dict = None

    def __post_init__(self):
        _checks.name("name", self.name)
        if "." in self.name:
            raise DesignError("name", f"must not contain '.' (python-control, used for linearisation, reserves it "
                                      f"in system names), got {self.name!r}; write e.g. '_' instead")
        object.__setattr__(self, "components", check_components(self.components))
        _checks.choice("damping_method", self.damping_method, DAMPING_METHODS)
        _checks.choice("added_mass_rule", self.added_mass_rule, ("strip", "toolbox"))
        _checks.choice("axial", self.axial, ("dnv", "none"))
        _checks.flag("added_mass_full", self.added_mass_full)
        water_density(self.water)
        object.__setattr__(self, "g", _checks.number("g", self.g, positive=True, high=30.0, low=0.1, unit="m/s^2",
                                                     reason="from Enceladus (0.11 m/s^2) to Jupiter (24.8 m/s^2)"))
        object.__setattr__(self, "toolbox_surge", _checks.number(
            "toolbox_surge", self.toolbox_surge, nonnegative=True, high=_checks.MAX_MASS, unit="kg"))
        if self.scale_lengths is not None:
            object.__setattr__(self, "scale_lengths", _checks.numbers(
                "scale_lengths", self.scale_lengths, 3, what="lengths [m]", positive=True, **_checks.LENGTH))
        object.__setattr__(self, "linear_speeds", _checks.numbers(
            "linear_speeds", self.linear_speeds, 6, what="amplitudes [m/s, rad/s]", nonnegative=True, high=100.0,
            unit="m/s or rad/s", reason="faster than any vehicle moves"))
        if not isinstance(self.description, str):
            raise DesignError("description", f"must be a string, got {type(self.description).__name__}")
        if self.thrusters is not None and not isinstance(self.thrusters, dict):
            raise DesignError("thrusters", f"must be the vehicle file's [thrusters] table (a dict) or None, "
                                           f"got {type(self.thrusters).__name__}")
        _check_reference(self.reference)

    @property
    def rho(self):
        """Water density [kg/m^3]."""
        return water_density(self.water)

    def replace(self, **changes):
        """A copy with some options changed (validated again)."""
        return replace(self, **changes)

    def with_component(self, index, component):
        """A copy with component ``index`` replaced."""
        comps = list(self.components)
        comps[index] = component
        return replace(self, components=tuple(comps))


def _check_reference(ref):
    """The scaling rule's reference vehicle: mass [kg], 3 lengths [m], 6 SNAME coefficients."""
    if not isinstance(ref, dict):
        raise DesignError("reference", f"must be a table with mass, lengths and coefficients, got {type(ref).__name__}")
    for key in ("mass", "lengths", "coefficients"):
        if key not in ref:
            raise DesignError(f"reference.{key}", "required key is missing")
    _checks.number("reference.mass", ref["mass"], positive=True, high=_checks.MAX_MASS, unit="kg")
    _checks.numbers("reference.lengths", ref["lengths"], 3, what="lengths [m]", positive=True, **_checks.LENGTH)
    _checks.numbers("reference.coefficients", ref["coefficients"], 6, what="SNAME derivatives", high=1e15,
                    unit="SI")


def bounding_box(components):
    """Extent (length x, width y, height z) [m] of the components' solids."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for c in components:
        half = _half_extent(c)
        p = np.array(c.position)
        lo, hi = np.minimum(lo, p - half), np.maximum(hi, p + half)
    return hi - lo


def _half_extent(c):
    if c.shape == "box":
        return np.array(c.size) / 2
    if c.shape == "sphere":
        return np.full(3, c.size[0] / 2)
    if c.shape == "cylinder":
        e = np.abs(np.array(c.axis))
        r = c.size[1] / 2
        return e * c.size[0] / 2 + r * np.sqrt(np.clip(1 - e * e, 0, None))
    return np.zeros(3)


@dataclass(frozen=True)
class DesignResult:
    """Everything :func:`calculate` derives (SI units; damping as positive magnitudes).

    Attributes
    ----------
    mass : MassProperties
    hydro : Hydrostatics
    M_A : ndarray (6, 6)  added mass with the design's rule [kg, kg m, kg m^2]
    M_A_strip, M_A_toolbox : ndarray (6, 6)  both rules, diagonal-or-full as chosen
        (the toolbox one is None when the design has non-x cylinders)
    D_quad : ndarray (6,)  quadratic damping magnitudes
    D_quad_strips, D_quad_scaled : ndarray (6,)  both methods
    D_lin : ndarray (6,)  linear damping estimate
    extent : ndarray (3,)  bounding box [m]
    """

    mass: MassProperties
    hydro: Hydrostatics
    M_A: np.ndarray
    M_A_strip: np.ndarray
    M_A_toolbox: np.ndarray
    D_quad: np.ndarray
    D_quad_strips: np.ndarray
    D_quad_scaled: np.ndarray
    D_lin: np.ndarray
    extent: np.ndarray


def calculate(design):
    """Derive mass properties, hydrostatics, added mass and damping of a design.

    Parameters
    ----------
    design : Design

    Returns
    -------
    DesignResult

    Raises
    ------
    DesignError
        Naming the component and field, or the option, that is invalid.
    """
    comps, rho = design.components, design.rho
    mp = mass_properties(comps)
    hy = hydrostatics(comps, mp.cg, mp.mass, rho, design.g)
    strip = added_mass(comps, rho, "strip", design.added_mass_full, design.axial)
    try:
        toolbox = added_mass(comps, rho, "toolbox", toolbox_surge=design.toolbox_surge)
    except DesignError:
        toolbox = None
    if design.added_mass_rule == "toolbox" and toolbox is None:
        added_mass(comps, rho, "toolbox")          # re-raise with the component named
    M_A = toolbox if design.added_mass_rule == "toolbox" else strip
    if design.added_mass_rule not in ("strip", "toolbox"):
        raise DesignError("added_mass_rule", f'must be "strip" or "toolbox", got {design.added_mass_rule!r}')
    extent = bounding_box(comps)
    lengths = extent if design.scale_lengths is None else design.scale_lengths
    d_strips = quadratic_drag(comps, rho)
    try:
        d_scaled = -scale_quadratic_damping(mp.mass, lengths, design.reference)
    except DesignError:
        if design.damping_method == "scaled":
            raise
        d_scaled = np.full(6, np.nan)
    D_quad = d_scaled if design.damping_method == "scaled" else d_strips
    return DesignResult(mass=mp, hydro=hy, M_A=M_A, M_A_strip=strip, M_A_toolbox=toolbox, D_quad=D_quad,
                        D_quad_strips=d_strips, D_quad_scaled=d_scaled,
                        D_lin=linear_from_quadratic(D_quad, design.linear_speeds), extent=extent)


def trim_design(design, bg, float_position, ballast_position, float_density=400.0, ballast_density=11340.0,
                float_footprint=(0.5, 0.3), ballast_footprint=(0.2, 0.1), names=("trim float", "trim ballast")):
    """Add the float and ballast that make a design neutral with the chosen BG.

    The volumes come from :func:`rda_core.design.hydrostatics.neutral_trim`;
    each part is a box of the given footprint (length x width [m]) whose height
    holds that volume, kept out of added mass and drag.  A zero volume adds no
    part.

    Parameters
    ----------
    design : Design
    bg : float  wanted z_G - z_B [m]
    float_position, ballast_position : array_like (3,)  [m]
    float_density, ballast_density : float  [kg/m^3]
    float_footprint, ballast_footprint : (float, float)  [m]
    names : (str, str)

    Returns
    -------
    Design, TrimSolution
    """
    res = calculate(design)
    sol = neutral_trim(res.mass.mass, res.mass.cg, res.hydro.volume, res.hydro.cb, bg, float_position,
                       ballast_position, float_density, ballast_density, design.rho)
    taken = {c.name for c in design.components}
    parts = []
    for name, vol, rho, foot, pos in ((names[0], sol.float_volume, float_density, float_footprint, float_position),
                                      (names[1], sol.ballast_volume, ballast_density, ballast_footprint,
                                       ballast_position)):
        if vol <= 0:
            continue
        if name in taken:
            raise DesignError("name", "already used: rename or remove it before trimming", name)
        parts.append(Component(name, "box", (foot[0], foot[1], vol / (foot[0] * foot[1])), density=rho,
                               position=tuple(pos), hydrodynamic=False))
    return design.replace(components=design.components + tuple(parts)), sol
