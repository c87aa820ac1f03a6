"""Pieces shared by the model-based control laws: the design model's block of p, J^T, delta in NED.

Design-model block (packed by :func:`rda_core.control._base.model_parameters`,
:data:`SIZE` numbers)::

    [M (36, row-major), D_lin (36), D_quad (6), W, B, r_G (3), r_B (3)]

Units: kg, kg m, kg m^2; N s/m, N m s/rad; N s^2/m^2, N m s^2/rad^2; N; m.
The controllers write their laws on this model (their *design model*, by
default the nominal vehicle), never on the plant they are bound to, so a
perturbed plant meets the nominal law.
"""

from numba import njit

from rda_core.laws import vehicle
from rda_core.laws.kinematics import attitude_transform_of, rotate, rotate_back

M_, D_LIN, D_QUAD, W_, B_, R_G, R_B = 0, 36, 72, 78, 79, 80, 83
#: length of the design-model block
SIZE = 86


@njit
def restoring_of(q, tr):
    """g(eta) (6-tuple) [N, N m] of the design-model block q, from ``kinematics.trig`` of eta's angles."""
    return vehicle.restoring_of(q[W_], q[B_], q[R_G:R_G + 3], q[R_B:R_B + 3], tr)


@njit
def subtract_jt(R, tr, fb, tau):
    """tau -= J(eta)^T fb: R^T on the NED force, T(Theta)^T on the Euler-angle moments."""
    a0, a1, a2 = rotate_back(R, fb[0], fb[1], fb[2])
    Tt = attitude_transform_of(tr)
    b0, b1, b2 = rotate_back(Tt, fb[3], fb[4], fb[5])
    tau[0] -= a0
    tau[1] -= a1
    tau[2] -= a2
    tau[3] -= b0
    tau[4] -= b1
    tau[5] -= b2


@njit
def ned_delta(R, delta):
    """The unachieved body force delta (6,) in the controllers' NED coordinates, as a 6-tuple."""
    d0, d1, d2 = rotate(R, delta[0], delta[1], delta[2])
    return d0, d1, d2, delta[3], delta[4], delta[5]


@njit
def inverse_attitude_transform(tr):
    """T(Theta)^-1 (omega = T^-1 Euler-angle rates) as a row-major 9-tuple, from ``kinematics.trig``."""
    sf, cf, st, ct = tr[0], tr[1], tr[2], tr[3]
    return (1.0, 0.0, -st,
            0.0, cf, ct * sf,
            0.0, -sf, ct * cf)
