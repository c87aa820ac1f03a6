"""Mass properties of a component list: mass, centre of gravity, inertia about CG.

The inertia of each component about its own CG is shifted to the vehicle's CG
with the parallel-axis theorem (Steiner)::

    I_G = sum_k [ I_k + m_k (|d_k|^2 E - d_k d_k^T) ],   d_k = r_k - r_G

and the result is checked with :func:`rda_core.vehicles.schema.check_inertia`
(symmetric, positive-definite, principal moments obeying the triangle
inequalities).  Products of inertia are reported as the integrals
``I_xy = int(x y dm)`` (the tensor holds ``-I_xy``, as the RDA paper prints them).
"""

from dataclasses import dataclass

import numpy as np

from rda_core.design.components import check_components
from rda_core.errors import DesignError, VehicleFileError
from rda_core.vehicles.schema import check_inertia


def parallel_axis(I_c, mass, d):
    """Shift an inertia tensor from a body's CG by the offset ``d``.

    Parameters
    ----------
    I_c : array_like (3, 3)
        Inertia tensor about the body's own CG [kg m^2].
    mass : float
        [kg]
    d : array_like (3,)
        Vector from the new reference point to the body's CG [m].

    Returns
    -------
    ndarray (3, 3)
        ``I_c + m (|d|^2 E - d d^T)`` [kg m^2].
    """
    d = np.asarray(d, dtype=float)
    return np.asarray(I_c, dtype=float) + mass * (d @ d * np.eye(3) - np.outer(d, d))


@dataclass(frozen=True)
class MassProperties:
    """Result of :func:`mass_properties`.

    Attributes
    ----------
    mass : float
        Total mass [kg].
    cg : ndarray (3,)
        Centre of gravity in the body frame [m].
    inertia : ndarray (3, 3)
        Inertia tensor about the CG, body axes [kg m^2].
    inertia_origin : ndarray (3, 3)
        Inertia tensor about the body origin [kg m^2].
    """

    mass: float
    cg: np.ndarray
    inertia: np.ndarray
    inertia_origin: np.ndarray

    @property
    def moments(self):
        """(Ixx, Iyy, Izz) about CG [kg m^2]."""
        return tuple(float(v) for v in np.diag(self.inertia))

    @property
    def products(self):
        """(Ixy, Ixz, Iyz) = (int xy dm, int xz dm, int yz dm) about CG [kg m^2]."""
        I = self.inertia
        return (float(-I[0, 1]), float(-I[0, 2]), float(-I[1, 2]))

    @property
    def principal_moments(self):
        """Principal moments about CG, ascending [kg m^2]."""
        return np.linalg.eigvalsh(self.inertia)


def mass_properties(components, check=True):
    """Total mass, CG and inertia tensor about the CG of a component list.

    Parameters
    ----------
    components : sequence of Component
    check : bool
        Run the physical-plausibility check (triangle inequalities).

    Returns
    -------
    MassProperties

    Raises
    ------
    DesignError
        Empty list, duplicate names, zero total mass, or an inertia tensor no
        rigid body can have (e.g. all mass on a line).
    """
    comps = check_components(components)
    masses = np.array([c.total_mass for c in comps])
    pos = np.array([c.position for c in comps])
    m = float(masses.sum())
    cg = masses @ pos / m
    d = pos - cg
    d2 = np.einsum("ij,ij->i", d, d)
    shift = masses[:, None, None] * (d2[:, None, None] * np.eye(3) - d[:, :, None] * d[:, None, :])
    own = np.array([c.inertia_own for c in comps])
    I_g = (own + shift).sum(axis=0)
    I_g = 0.5 * (I_g + I_g.T)
    if check:
        try:
            check_inertia(I_g, "inertia")
        except VehicleFileError as exc:
            raise DesignError("inertia", exc.reason) from None
    return MassProperties(mass=m, cg=cg, inertia=I_g, inertia_origin=parallel_axis(I_g, m, cg))
