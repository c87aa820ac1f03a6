"""Damping estimates: quadratic drag from strips, scaling from a reference ROV, linear.

Quadratic drag from geometry
----------------------------
Translation along body axis i: ``D_i = 0.5 rho sum_k C_d,k A_k,i`` with A_k,i the
projected area of component k normal to i (no shielding between components:
an upper bound for a compact frame).  Rotation about body axis j: each slender
component is cut into strips; a strip at r moving with ``v = e_j x r`` per unit
rate is loaded with ``dF = 0.5 rho C_d w |v_n| v_n ds`` (v_n the velocity across
the strip, w its width seen by the flow), and
``D_(3+j) = sum (r x dF) . e_j`` [N m s^2/rad^2]; an offset cylinder moving
along its axis adds its end-area drag at its centre.  Spheres add no rotational drag.

Scaling from a reference vehicle (the original toolbox)
-------------------------------------------------------
``C_i = (m / m_ref) (l_ref,i / l_i)^2 C_ref,i`` with the lengths of the
vehicles along x, y, z for surge, sway and heave; roll uses the x ratio, pitch
the y ratio and yaw the z ratio (the toolbox's half lengths have the same
ratios).  With the Oxford ROV as reference this gives the RRC ROV II values
[-423.8, -747.8, -735.0, -99.7, -126.8, -62.3] (the RDA toolbox's scaling from the Oxford ROV;
the paper prints them truncated).

Linear damping
--------------
Assumption: the linear term is the describing-function (equal energy per
cycle) equivalent of the quadratic term for harmonic motion of amplitude U_i:
``D_lin,i = (8 / (3 pi)) D_quad,i U_i``.  It is an estimate for small-motion
(station-keeping) analysis, not a measurement of skin friction.
"""

from types import MappingProxyType

import numpy as np

from rda_core.design.components import check_components
from rda_core.errors import DesignError

#: default drag coefficients (cross-flow; a cylinder's axial value on its end area)
DEFAULT_CD = MappingProxyType({"cylinder": 1.2, "box": 1.05, "sphere": 0.5})
DEFAULT_CD_AXIAL = 0.9
#: the Oxford ROV reference of the original toolbox (Chin et al. 2006)
OXFORD_ROV = MappingProxyType({"mass": 102.0, "coefficients": (-340.0, -590.0, -590.0, -80.0, -100.0, -50.0),
                               "lengths": (0.975, 0.7, 0.57)})
N_STRIPS = 40


def _strip_geometry(c):
    """Axis, length and cross-flow widths of a component's strips, or None (sphere, point)."""
    if c.shape == "cylinder":
        return np.array(c.axis), c.size[0], None          # round: drag on |v_n| v_n with width D
    if c.shape == "box":
        dims = np.array(c.size)
        k = int(np.argmax(dims))
        widths = np.zeros(3)
        for n in range(3):
            if n != k:
                widths[n] = dims[3 - k - n]   # flow along n sees the other transverse edge
        return np.eye(3)[k], dims[k], widths
    return None


def projected_areas(c):
    """Projected areas of a component normal to body x, y, z [m^2], ndarray (3,)."""
    if c.shape == "box":
        lx, ly, lz = c.size
        return np.array([ly * lz, lx * lz, lx * ly])
    if c.shape == "sphere":
        return np.full(3, np.pi * c.size[0] ** 2 / 4)
    if c.shape == "cylinder":
        length, d = c.size
        e = np.abs(np.array(c.axis))
        end, side = np.pi * d * d / 4, length * d
        return end * e + side * np.sqrt(np.clip(1 - e * e, 0, None))
    return np.zeros(3)


def _translational(c, rho):
    cd = c.Cd if c.Cd is not None else DEFAULT_CD[c.shape]
    A = projected_areas(c)
    if c.shape == "cylinder":
        e = np.abs(np.array(c.axis))
        cd_ax = c.Cd_axial if c.Cd_axial is not None else DEFAULT_CD_AXIAL
        end, side = np.pi * c.size[1] ** 2 / 4, c.size[0] * c.size[1]
        return 0.5 * rho * (cd_ax * end * e + cd * side * np.sqrt(np.clip(1 - e * e, 0, None)))
    return 0.5 * rho * cd * A


def _rotational(c, rho, n_strips=N_STRIPS):
    geo = _strip_geometry(c)
    if geo is None:
        return np.zeros(3)
    e, length, widths = geo
    cd = c.Cd if c.Cd is not None else DEFAULT_CD[c.shape]
    s = (np.arange(n_strips) + 0.5) / n_strips * length - length / 2
    r = np.array(c.position)[None, :] + s[:, None] * e[None, :]
    ds = length / n_strips
    out = np.zeros(3)
    for j in range(3):
        v = np.cross(np.eye(3)[j], r)
        v_n = v - (v @ e)[:, None] * e[None, :]
        if widths is None:
            dF = 0.5 * rho * cd * ds * c.size[1] * np.linalg.norm(v_n, axis=1)[:, None] * v_n
        else:
            dF = 0.5 * rho * cd * ds * widths[None, :] * np.abs(v_n) * v_n
        out[j] = np.cross(r, dF)[:, j].sum()
    if c.shape == "cylinder":
        out += _axial_end_drag(c, rho, e)
    return out


def _axial_end_drag(c, rho, e):
    """Rotational drag from a cylinder's end area moving along its axis (offset cylinders)."""
    cd_ax = c.Cd_axial if c.Cd_axial is not None else DEFAULT_CD_AXIAL
    p = np.array(c.position)
    k = 0.5 * rho * cd_ax * np.pi * c.size[1] ** 2 / 4
    out = np.zeros(3)
    for j in range(3):
        v_a = np.cross(np.eye(3)[j], p) @ e
        out[j] = np.cross(p, k * abs(v_a) * v_a * e)[j]
    return out


def quadratic_drag(components, rho=1025.0, n_strips=N_STRIPS):
    """Quadratic damping magnitudes from drag coefficients and geometry.

    Parameters
    ----------
    components : sequence of Component
    rho : float  [kg/m^3]
    n_strips : int  strips per slender component for the rotational terms

    Returns
    -------
    ndarray (6,)
        Positive magnitudes -X_u|u|, ..., -N_r|r| [N s^2/m^2, N m s^2/rad^2].
    """
    D = np.zeros(6)
    for c in check_components(components):
        if c.is_hydrodynamic:
            D[:3] += _translational(c, rho)
            D[3:] += _rotational(c, rho, n_strips)
    return D


def _three(name, value):
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise DesignError(name, f"must be 3 positive lengths [m], got {value!r}")
    return arr


def scale_quadratic_damping(mass, lengths, reference=None):
    """Quadratic damping derivatives scaled from a reference vehicle (toolbox rule).

    Parameters
    ----------
    mass : float
        Mass of the new vehicle [kg].
    lengths : array_like (3,)
        Its overall length, width and height [m].
    reference : dict or None
        ``mass`` [kg], ``coefficients`` (6 SNAME derivatives X_u|u| ... N_r|r|)
        and ``lengths`` (3) of the reference; default :data:`OXFORD_ROV`.

    Returns
    -------
    ndarray (6,)
        SNAME derivatives (negative) [N s^2/m^2, N m s^2/rad^2].
    """
    ref = OXFORD_ROV if reference is None else reference
    if not np.isfinite(mass) or mass <= 0:
        raise DesignError("damping.mass", f"must be > 0, got {mass!r}")
    l_r = _three("damping.lengths", lengths)
    l_o = _three("damping.reference.lengths", ref["lengths"])
    C_o = np.array(ref["coefficients"], dtype=float)
    ratio = (l_o / l_r) ** 2
    return mass / float(ref["mass"]) * np.concatenate([ratio, ratio]) * C_o


def linear_from_quadratic(D_quad, speeds):
    """Linear damping magnitudes equivalent to quadratic drag at amplitude ``speeds``.

    Parameters
    ----------
    D_quad : array_like (6,)  positive quadratic magnitudes
    speeds : float or array_like (6,)  motion amplitudes U_i [m/s, rad/s]

    Returns
    -------
    ndarray (6,)
        ``8 / (3 pi) * D_quad * U`` [N s/m, N m s/rad] (positive magnitudes).
    """
    U = np.broadcast_to(np.asarray(speeds, dtype=float), (6,))
    if np.any(~np.isfinite(U)) or np.any(U < 0):
        raise DesignError("damping.speeds", f"must be >= 0, got {np.asarray(speeds).tolist()}")
    return 8.0 / (3.0 * np.pi) * np.asarray(D_quad, dtype=float) * U
