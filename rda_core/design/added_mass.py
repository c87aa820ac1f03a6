"""Added mass by strip theory and published 3-D coefficients.

Strip theory (slender components)
---------------------------------
A slender component of length L along the unit axis e, centred at p, carries
per unit length a 2-D sectional added-mass tensor ``a = a1 t1 t1^T + a2 t2 t2^T``
(t1, t2 across the axis).  Integrating the rigid-body map of a strip at
``r(s) = p + s e`` over ``s in [-L/2, L/2]`` gives the 6x6 contribution about
the vehicle origin::

    [[ L a,          -L a S(p)                                  ],
     [ L S(p) a,     -L S(p) a S(p) - (L^3/12) S(e) a S(e)       ]]

so that, e.g., for cylinders along x at the origin ``-Z_wdot = sum a L`` and
``-M_qdot = sum a L^3/12`` (the second moment of the strips along the length).

2-D sectional coefficients (DNV-RP-H103, April 2011, Appendix A, Table A-1):

* circle of diameter D: ``a = rho pi (D/2)^2`` (C_A = 1, A_R = pi (D/2)^2);
* rectangle, half-width ``a`` across the motion and half-depth ``b`` along it:
  ``a = C_A rho pi a^2`` with C_A(a/b) from :data:`RECTANGLE_CA`.

3-D bodies (DNV-RP-H103, Table A-2): sphere C_A = 0.5 on V_R = (4/3) pi R^3
(no rotational added mass); a square prism a x a x b moving along b:
C_A(b/a) from :data:`SQUARE_PRISM_CA` on V_R = a^2 b.  A box that is not
slender uses the prism table per axis with the equivalent square face
``a = sqrt(face area)`` (b/a clipped to the table; a crude estimate for flat
boxes) and no rotational terms; the same table estimates the axial
(end-on) added mass of slender components with ``axial="dnv"``.

Compatibility with the original toolbox (``rule="toolbox"``)
-------------------------------------------------------------
The RRC ROV II toolbox omitted the length factor in sway and heave
(``sum rho pi R^2``: 107.5 kg for the five cylinders, where the strip
integral gives 92.68 kg), used ``sum rho pi R^2 L^3/12`` for pitch and yaw
(6.237 kg m^2), ``sum pi rho R^5 / 48`` for roll (an approximation of its
own: a circle has no roll added mass about its axis) and a fixed surge value
(0.6 kg).  It is kept only to reproduce the paper (Chin et al. 2006).
"""

import numpy as np

from rda_core.design.components import check_components
from rda_core.errors import DesignError

#: DNV-RP-H103 (2011) Table A-1, rectangle: (a/b, C_A), A_R = pi a^2,
#: a = half-width across the motion, b = half-depth along it.
RECTANGLE_CA = ((0.1, 2.23), (0.2, 1.98), (0.5, 1.70), (1.0, 1.51), (2.0, 1.36), (5.0, 1.21),
                (10.0, 1.14), (np.inf, 1.00))
#: DNV-RP-H103 (2011) Table A-2, square prism a x a x b moving along b: (b/a, C_A), V_R = a^2 b.
SQUARE_PRISM_CA = ((1.0, 0.68), (2.0, 0.36), (3.0, 0.24), (4.0, 0.19), (5.0, 0.15), (6.0, 0.13),
                   (7.0, 0.11), (10.0, 0.08))
#: DNV-RP-H103 (2011) Table A-2, sphere.
SPHERE_CA = 0.5
#: a box is treated by strip theory when its longest edge is at least this many times each other edge
SLENDER_RATIO = 2.0


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _interp_log(table, x):
    xs = np.array([t[0] for t in table], dtype=float)
    ys = np.array([t[1] for t in table], dtype=float)
    if np.isinf(xs[-1]):
        if x >= 1e3:
            return float(ys[-1])
        xs = xs.copy()
        xs[-1] = 1e3
    x = min(max(x, xs[0]), xs[-1])
    return float(np.interp(np.log(x), np.log(xs), ys))


def circle_section(diameter, rho):
    """2-D added mass of a circular section [kg/m]: ``rho pi (D/2)^2``."""
    return rho * np.pi * (diameter / 2) ** 2


def rectangle_section(width_across, depth_along, rho):
    """2-D added mass of a rectangular section moving across ``width_across`` [kg/m].

    Parameters
    ----------
    width_across : float
        Side perpendicular to the motion, 2a [m].
    depth_along : float
        Side along the motion, 2b [m].
    rho : float
        [kg/m^3]

    Returns
    -------
    float
        ``C_A(a/b) rho pi a^2`` (DNV-RP-H103 Table A-1) [kg/m].
    """
    a, b = width_across / 2, depth_along / 2
    return _interp_log(RECTANGLE_CA, a / b) * rho * np.pi * a * a


def prism_added_mass(face_a, face_b, length_along, rho):
    """3-D added mass of a block moving along one edge [kg] (DNV-RP-H103 Table A-2).

    The face perpendicular to the motion (face_a x face_b) is replaced by the
    square of equal area; C_A is read at b/a (clipped to the table).
    """
    a = np.sqrt(face_a * face_b)
    b = max(length_along, a)
    return _interp_log(SQUARE_PRISM_CA, length_along / a) * rho * a * a * b


def point_tensor_6x6(A, p):
    """6x6 added mass about the origin of a translational tensor ``A`` acting at ``p``."""
    S = _skew(p)
    M = np.zeros((6, 6))
    M[:3, :3] = A
    M[:3, 3:] = -A @ S
    M[3:, :3] = S @ A
    M[3:, 3:] = -S @ A @ S
    return M


def strip_6x6(a_t, axis, length, p):
    """6x6 added mass of a uniform strip distribution (see the module docstring).

    Parameters
    ----------
    a_t : array_like (3, 3)
        Sectional added-mass tensor per unit length [kg/m] (zero along the axis).
    axis : array_like (3,)  unit axis
    length : float  [m]
    p : array_like (3,)  centre [m]
    """
    e = np.asarray(axis, dtype=float)
    M = point_tensor_6x6(np.asarray(a_t) * length, np.asarray(p, dtype=float))
    Se = _skew(e)
    M[3:, 3:] -= length ** 3 / 12 * Se @ a_t @ Se
    return M


def _box_frame(c):
    dims = np.array(c.size)
    k = int(np.argmax(dims))
    others = [i for i in range(3) if i != k]
    slender = all(dims[k] >= SLENDER_RATIO * dims[i] for i in others)
    return dims, k, others, slender


def component_added_mass(c, rho, axial="dnv"):
    """6x6 added mass of one component about the vehicle origin (positive, SI).

    Parameters
    ----------
    c : Component
    rho : float  [kg/m^3]
    axial : {"dnv", "none"}
        Axial (end-on) added mass of slender components: DNV prism estimate,
        or none (pure strip theory).

    Returns
    -------
    ndarray (6, 6)
    """
    p = np.array(c.position)
    if not c.is_hydrodynamic:
        return np.zeros((6, 6))
    if c.shape == "sphere":
        return point_tensor_6x6(np.eye(3) * SPHERE_CA * rho * c.solid_volume, p)
    if c.shape == "cylinder":
        length, d = c.size
        e = np.array(c.axis)
        M = strip_6x6(circle_section(d, rho) * (np.eye(3) - np.outer(e, e)), e, length, p)
        if axial == "dnv":
            side = np.sqrt(np.pi) * d / 2
            M += point_tensor_6x6(prism_added_mass(side, side, length, rho) * np.outer(e, e), p)
        return M
    dims, k, (i, j), slender = _box_frame(c)
    E = np.eye(3)
    if slender:
        a_t = (rectangle_section(dims[j], dims[i], rho) * np.outer(E[i], E[i])
               + rectangle_section(dims[i], dims[j], rho) * np.outer(E[j], E[j]))
        M = strip_6x6(a_t, E[k], dims[k], p)
        if axial == "dnv":
            M += point_tensor_6x6(prism_added_mass(dims[i], dims[j], dims[k], rho) * np.outer(E[k], E[k]), p)
        return M
    A = np.zeros((3, 3))
    for n in range(3):
        face = [dims[m] for m in range(3) if m != n]
        A[n, n] = prism_added_mass(face[0], face[1], dims[n], rho)
    return point_tensor_6x6(A, p)


def toolbox_added_mass(components, rho, surge=0.6):
    """The original RRC toolbox's diagonal rule (compatibility only; see module docstring).

    Parameters
    ----------
    components : sequence of Component
        Its hydrodynamic cylinders must lie along x.
    rho : float  [kg/m^3]
    surge : float  fixed -X_udot [kg] (the toolbox's 0.6)

    Returns
    -------
    ndarray (6, 6)  diagonal, positive
    """
    cyl = [c for c in check_components(components) if c.is_hydrodynamic and c.shape == "cylinder"]
    for c in cyl:
        if abs(c.axis[0]) < 1 - 1e-9:
            raise DesignError("axis", "the toolbox rule assumes cylinders along x", c.name)
    L = np.array([c.size[0] for c in cyl])
    R = np.array([c.size[1] / 2 for c in cyl])
    sec = rho * np.pi * R ** 2
    yz, roll, pq = sec.sum(), (np.pi * rho * R ** 5 / 48).sum(), (sec * L ** 3 / 12).sum()
    return np.diag([surge, yz, yz, roll, pq, pq])


def added_mass(components, rho=1025.0, rule="strip", full=True, axial="dnv", toolbox_surge=0.6):
    """Added-mass matrix M_A of a design about the body origin (positive entries: -X_udot ...).

    Parameters
    ----------
    components : sequence of Component
    rho : float
        Water density [kg/m^3].
    rule : {"strip", "toolbox"}
        ``"strip"``: strip theory + DNV-RP-H103 coefficients (the corrected
        method); ``"toolbox"``: the original toolbox's rule, to reproduce the
        paper (diagonal, see :func:`toolbox_added_mass`).
    full : bool
        Return the full symmetric 6x6 (with couplings from component offsets);
        False keeps the diagonal only.
    axial : {"dnv", "none"}
        End-on added mass of slender components (see :func:`component_added_mass`).
    toolbox_surge : float
        -X_udot [kg] used by ``rule="toolbox"``.

    Returns
    -------
    ndarray (6, 6)
        [kg, kg m, kg m^2]; SNAME derivatives are the negated entries.
    """
    if rule == "toolbox":
        return toolbox_added_mass(components, rho, toolbox_surge)
    if rule != "strip":
        raise DesignError("added_mass.rule", f'must be "strip" or "toolbox", got {rule!r}')
    if axial not in ("dnv", "none"):
        raise DesignError("added_mass.axial", f'must be "dnv" or "none", got {axial!r}')
    M = sum((component_added_mass(c, rho, axial) for c in check_components(components)), np.zeros((6, 6)))
    M = 0.5 * (M + M.T)
    return M if full else np.diag(np.diag(M))
