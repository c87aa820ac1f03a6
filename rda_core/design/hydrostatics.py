"""Hydrostatics of a design: volume, centre of buoyancy, W, B, BG, restoring, trim.

Flooded components give no buoyancy.  Restoring stiffness follows from the
linearised restoring vector g(eta) (Fossen 2021, eq. 4.6) in NED body axes::

    C_44 = C_55 = z_G W - z_B B      [N m/rad]

which for W = B is ``W * BG_z`` with ``BG_z = z_G - z_B`` (> 0: B above G,
self-righting).
"""

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from rda_core.design._checks import number
from rda_core.design.components import check_components
from rda_core.errors import DesignError

#: water densities [kg/m^3]
WATER_DENSITY = MappingProxyType({"sea": 1025.0, "fresh": 1000.0})
G = 9.81


def water_density(water):
    """Density [kg/m^3] for ``"sea"``, ``"fresh"`` or a number."""
    if isinstance(water, str):
        if water not in WATER_DENSITY:
            raise DesignError("water", f'must be "sea", "fresh" or a density [kg/m^3], got {water!r}')
        return WATER_DENSITY[water]
    return number("water", water, positive=True, low=500.0, high=2000.0, unit="kg/m^3",
                  reason="water is 998-1,030 kg/m^3, dense brines 1,300; or write \"sea\" or \"fresh\"")


@dataclass(frozen=True)
class Hydrostatics:
    """Result of :func:`hydrostatics` (SI units).

    Attributes
    ----------
    volume : float  displaced volume [m^3]
    cb : ndarray (3,)  centre of buoyancy [m]; the CG when the volume is 0
    W, B : float  weight and buoyancy [N]
    BG : ndarray (3,)  r_G - r_B [m] (z > 0: B above G)
    C44, C55 : float  roll and pitch restoring stiffness [N m/rad]
    rho, g : float
    """

    volume: float
    cb: np.ndarray
    W: float
    B: float
    BG: np.ndarray
    C44: float
    C55: float
    rho: float
    g: float

    @property
    def net_buoyancy(self):
        """B - W [N] (> 0: the vehicle floats up)."""
        return self.B - self.W


def hydrostatics(components, cg, mass, rho=1025.0, g=G):
    """Displaced volume, CB, W, B, BG and restoring stiffness.

    Parameters
    ----------
    components : sequence of Component
    cg : array_like (3,)  centre of gravity [m]
    mass : float  [kg]
    rho : float  water density [kg/m^3]
    g : float  [m/s^2]

    Returns
    -------
    Hydrostatics
    """
    comps = check_components(components)
    vols = np.array([c.displaced_volume for c in comps])
    cg = np.asarray(cg, dtype=float)
    V = float(vols.sum())
    cb = vols @ np.array([c.buoyancy_centre for c in comps]) / V if V > 0 else cg.copy()
    W, B = mass * g, rho * g * V
    stiff = cg[2] * W - cb[2] * B
    return Hydrostatics(volume=V, cb=cb, W=W, B=B, BG=cg - cb, C44=stiff, C55=stiff, rho=rho, g=g)


@dataclass(frozen=True)
class TrimSolution:
    """Float and ballast that make a design neutral with a chosen BG.

    Attributes
    ----------
    float_volume, ballast_volume : float  [m^3]
    float_mass, ballast_mass : float  [kg]
    float_position, ballast_position : ndarray (3,)  [m]
    cg, cb : ndarray (3,)  of the trimmed vehicle [m]
    """

    float_volume: float
    ballast_volume: float
    float_mass: float
    ballast_mass: float
    float_position: np.ndarray
    ballast_position: np.ndarray
    cg: np.ndarray
    cb: np.ndarray


def neutral_trim(mass, cg, volume, cb, bg, float_position, ballast_position,
                 float_density=400.0, ballast_density=11340.0, rho=1025.0):
    """Float and ballast volumes for neutral buoyancy and a chosen vertical BG.

    Solves the two linear conditions (neutral buoyancy, then ``z_G - z_B = bg``
    for the trimmed vehicle, using that mass = rho * volume once neutral)::

        Vf (rho - rho_f) + Vb (rho - rho_b) = m - rho V
        Vf (rho_f z_f - rho z_f - rho bg) + Vb (rho_b z_b - rho z_b - rho bg)
            = rho bg V - m z_G + rho V z_B

for the float volume Vf and the ballast volume Vb (horizontal positions are
the caller's choice; the trimmed CG and CB are returned to check them).

    Parameters
    ----------
    mass, volume : float  of the untrimmed vehicle [kg, m^3]
    cg, cb : array_like (3,)  [m]
    bg : float  wanted z_G - z_B [m] (> 0: B above G)
    float_position, ballast_position : array_like (3,)  [m]
    float_density, ballast_density : float  [kg/m^3] (syntactic foam, lead)
    rho : float  water density [kg/m^3]

    Returns
    -------
    TrimSolution

    Raises
    ------
    DesignError
        When the positions cannot reach the goal with non-negative volumes
        (move the float up or the ballast down), or they are degenerate.
    """
    zf, zb = float(float_position[2]), float(ballast_position[2])
    cg, cb = np.asarray(cg, dtype=float), np.asarray(cb, dtype=float)
    A = np.array([[rho - float_density, rho - ballast_density],
                  [float_density * zf - rho * zf - rho * bg, ballast_density * zb - rho * zb - rho * bg]])
    rhs = np.array([mass - rho * volume, rho * bg * volume - mass * cg[2] + rho * volume * cb[2]])
    if abs(np.linalg.det(A)) < 1e-12 * np.abs(A).max() ** 2:
        raise DesignError("trim", "float and ballast positions/densities are degenerate (no unique solution)")
    vf, vb = np.linalg.solve(A, rhs)
    tol = 1e-12
    if vf < -tol or vb < -tol:
        hint = ("without any ballast BG already exceeds the target: lower the float or choose a larger BG"
                if vb < -tol else "the float cannot reach the target here: move it higher or the ballast lower, "
                                  "or choose a smaller BG")
        raise DesignError("trim", f"needs a negative volume (float {vf:.4g} m^3, ballast {vb:.4g} m^3): {hint}")
    vf, vb = max(vf, 0.0), max(vb, 0.0)
    pf, pb = np.asarray(float_position, dtype=float), np.asarray(ballast_position, dtype=float)
    mf, mb = float_density * vf, ballast_density * vb
    m_new, v_new = mass + mf + mb, volume + vf + vb
    return TrimSolution(float_volume=vf, ballast_volume=vb, float_mass=mf, ballast_mass=mb,
                        float_position=pf, ballast_position=pb,
                        cg=(mass * cg + mf * pf + mb * pb) / m_new,
                        cb=(volume * cb + vf * pf + vb * pb) / v_new)
