"""Cascade controller: nonlinear PD heading loop, velocity loops, bounded thrust allocation.

Outer loops (NED, eta~ = eta - eta_d, angles wrapped; regulation, eta_d' = 0; the law's one
definition is :func:`rda_core.laws.cascade.cascade`)::

    heading:   tau_N = -Kp_psi ssa(psi - psi_d) - Kd_psi r + D_quad,r |r| r
    position:  v_d   = -v_max tanh(K_o (p - p_d) / v_max)        NED velocity reference
               nu_d  = R(Theta)^T v_d                            body velocity reference
Inner velocity loop (body, per translational DOF)::

    tau_xyz = D(nu) nu_d + K_v (nu_d - nu) + g_xyz(eta)

Roll and pitch, where the thrusters act on them (BlueROV2 Heavy), are
levelled by a PD law to phi = theta = 0 (gains by pole placement as for the
heading); on RRC ROV II they are left to the restoring moment.

Allocation (inner-most loop): the thruster forces f solve the weighted bounded
least squares ``min ||W (T_a f - tau_a)||`` (W: each row divided by its DOF's
thrust authority, roll and pitch rows weighted 10 times so that attitude
wins when the demand is infeasible) subject to ``f_min <= f <= f_max``
on the rows T_a of the actuated DOFs (an exact active-set solve,
:func:`rda_core.laws.cascade.box_qp`, with a 1e-10 relative Tikhonov term
that picks one force vector where several give the same generalised force),
so the commands honour the thrust limits by construction (the allocation
redistributes thrust instead of clipping it); ``allocation="pinv"`` uses the
pseudo-inverse and lets the actuators clip.  The law is "nonlinear PD": the
heading error is the smallest signed angle, the quadratic yaw damping is
cancelled, and the position loop saturates smoothly at v_max.

There are no internal states (no integrators), hence no windup; a constant
disturbance leaves a steady error of disturbance / gain (``Kp_psi`` in yaw,
``K_v K_o`` in position).

Gains: Kp_psi [N m/rad], Kd_psi [N m s/rad]; K_o [1/s] and v_max [m/s] per
controlled position DOF; K_v [N s/m].
"""

import numpy as np

from rda_core.control import _base as B
from rda_core.errors import ConfigurationError

#: regularisation of the bounded least squares, relative to the mean diagonal of A'A
#: (makes the thruster forces unique when several give the same generalised force)
BVLS_REGULARISATION = 1e-10


class CascadeHeading(B.Controller):
    """Heading autopilot + position/velocity cascade with bounded allocation.

    The law's one definition is :func:`rda_core.laws.cascade.cascade`.

    Parameters
    ----------
    Kp_psi, Kd_psi : float
        Heading PD gains [N m/rad], [N m s/rad] (>= 0).
    K_o, v_max, K_v : sequence of float, optional
        One per DOF of ``position_dofs`` ([1/s] >= 0, [m/s] > 0, [N s/m] >= 0).
    position_dofs : sequence of str
        Subset of ``x y z`` also controlled (default all three).
    allocation : {"bounded", "pinv"}
    model : MatrixVehicle, optional
        Design model for D and g (default the vehicle bound to).
    """

    GAINS = (B.Gain("Kp_psi", ("N m/rad", "N m/rad"), 1e-3, 1e5, description="heading stiffness"),
             B.Gain("Kd_psi", ("N m s/rad", "N m s/rad"), 0.0, 1e5, description="heading damping"),
             B.Gain("K_o", ("1/s", "1/s"), 1e-3, 1e2, description="position-loop bandwidth"),
             B.Gain("v_max", ("m/s", "m/s"), 1e-3, 1e2, positive=True, tunable=False,
                    description="speed limit of the position loop"),
             B.Gain("K_v", ("N s/m", "N s/m"), 0.0, 1e5, description="velocity-loop gain"))

    def __init__(self, Kp_psi, Kd_psi, K_o=(), v_max=(), K_v=(), position_dofs=("x", "y", "z"),
                 allocation="bounded", model=None):
        who = "CascadeHeading"
        position_dofs = tuple(position_dofs)
        if any(d not in ("x", "y", "z") for d in position_dofs) or len(set(position_dofs)) != len(position_dofs):
            raise ConfigurationError(f"CascadeHeading.position_dofs must be distinct names from x, y, z, "
                                     f"got {position_dofs}")
        n = len(position_dofs)
        if allocation not in ("bounded", "pinv"):
            raise ConfigurationError(f"CascadeHeading.allocation must be 'bounded' or 'pinv', got {allocation!r}")
        self._freeze(Kp_psi=float(B.gain_vector("Kp_psi", Kp_psi, 1, who)[0]),
                     Kd_psi=float(B.gain_vector("Kd_psi", Kd_psi, 1, who)[0]),
                     K_o=B.gain_vector("K_o", K_o, n, who),
                     v_max=B.gain_vector("v_max", v_max, n, who, allow_zero=False),
                     K_v=B.gain_vector("K_v", K_v, n, who), position_dofs=position_dofs,
                     allocation=allocation, model=B.model_value(model, who))
        object.__setattr__(self, "dofs", position_dofs + ("psi",))

    @classmethod
    def applies_to(cls, vehicle):
        """A 6-DOF matrix vehicle whose thrusters act on yaw."""
        ok, why = super().applies_to(vehicle)
        if ok and "r" not in (getattr(vehicle, "actuated_dofs", None) or B.BODY_DOFS):
            return False, f"CascadeHeading: {B.vehicle_name(vehicle)!r} cannot actuate yaw"
        return ok, why

    @classmethod
    def default_for(cls, vehicle, bandwidth=None, **options):
        """Gains from M, D and thrust authority.

        Heading: omega_psi from :func:`~rda_core.control._base.bandwidths`,
        Kp_psi, Kd_psi by :func:`~rda_core.control._base.pd_pole_placement`.
        Position DOFs: ``K_o = omega``, inner loop four times faster,
        ``K_v = 4 omega M_ii``, and v_max the speed at which damping takes
        half the DOF's thrust authority.
        """
        B.require_matrix_vehicle(vehicle, "CascadeHeading")
        act = getattr(vehicle, "actuated_dofs", None) or B.BODY_DOFS
        pos = tuple(d for d in options.pop("position_dofs", ("x", "y", "z")) if B.ETA_TO_DOF[d] in act)
        if "r" not in act:
            raise ConfigurationError(f"CascadeHeading: {B.vehicle_name(vehicle)!r} cannot actuate yaw")
        dofs = pos + ("psi",)
        acts = vehicle.default_actuators()
        w = B.bandwidths(vehicle, acts, dofs) if bandwidth is None else \
            np.broadcast_to(np.asarray(bandwidth, dtype=float), (len(dofs),)).copy()
        idx = [B.ETA_NAMES.index(d) for d in dofs]
        m, dl = np.diag(vehicle.M)[idx], np.diag(vehicle.D_lin)[idx]
        dq = np.asarray(vehicle.D_quad)[idx]
        auth = B.SaturatingAllocation(vehicle, acts).dof_authority()[idx]
        half = 0.5 * auth
        v_max = np.where(dq > 0, (-dl + np.sqrt(dl * dl + 4 * dq * half)) / (2 * np.where(dq > 0, dq, 1)),
                         half / np.maximum(dl, 1e-9))
        kp, kd = B.pd_pole_placement(m[-1:], dl[-1:], w[-1:])
        return cls(kp[0], kd[0], K_o=w[:-1], v_max=v_max[:-1], K_v=4 * w[:-1] * m[:-1], position_dofs=pos,
                   model=vehicle, **options)

    def bind(self, vehicle, actuators=None):
        """The law as a block of the plant (no states)."""
        B.require_matrix_vehicle(vehicle, "CascadeHeading")
        B.check_actuated(vehicle, self.dofs, "CascadeHeading")
        model = B.design_model(self, vehicle)
        alloc = B.SaturatingAllocation(vehicle, actuators, "auto")
        act = getattr(vehicle, "actuated_dofs", None) or B.BODY_DOFS
        rows = [B.BODY_DOFS.index(d) for d in act]
        Ta = np.asarray(vehicle.T, dtype=float)[rows]
        authority = alloc.dof_authority()
        auth = np.where(authority > 0, authority, np.inf)
        # rows normalised by each DOF's authority; roll and pitch weighted 10x (attitude first)
        auth_rows = auth[rows]
        weights = np.array([(10.0 if d in ("p", "q") else 1.0) for d in act]) / \
            np.where(np.isfinite(auth_rows), auth_rows, 1.0)
        A = Ta * weights[:, None]
        H = A.T @ A
        H = H + BVLS_REGULARISATION * max(np.trace(H) / H.shape[0], 1e-300) * np.eye(H.shape[0])
        level, kp, kd = 0.0, np.zeros(2), np.zeros(2)
        if "p" in act and "q" in act:
            # roll and pitch levelling (phi_d = theta_d = 0) where the thrusters can act on them
            w = B.bandwidths(vehicle, actuators, ("phi", "theta"))
            m, d = np.diag(model.M)[3:5], np.diag(model.D_lin)[3:5]
            kp, kd = B.pd_pole_placement(m, d, w)
            level = 1.0
        pos = [B.ETA_NAMES.index(d) for d in self.position_dofs]
        p = np.concatenate([[len(pos)], pos, self.K_o, self.v_max, self.K_v, [self.Kp_psi, self.Kd_psi, level],
                            kp, kd, np.where(np.isfinite(auth), auth, 0.0),
                            [1.0 if self.allocation == "bounded" else 0.0, len(rows), A.shape[1]], rows,
                            A.ravel(), weights, H.ravel(), B.model_parameters(model), alloc.parameters()])
        return B.BoundController(self, "rda_core.laws.cascade:cascade", p, (), (), alloc.A.shape[0])


__all__ = ["CascadeHeading"]
