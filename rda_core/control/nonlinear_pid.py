"""Nonlinear (Lyapunov-based) PID with restoring-force compensation (Fossen 2021, section 12.2).

Control law (Fossen 2021, section 12.2; eta~ = eta - eta_d, angles wrapped; its one
definition is :func:`rda_core.laws.nonlinear_pid.nonlinear_pid`)::

    tau = g(eta) - J(eta)^T (Kp eta~ + Ki z) - Kd nu
    z'  = eta~ - delta / (Ki T_aw)            (back-calculation anti-windup)

* ``g(eta)`` [N, N m] cancels the restoring forces of the (nominal) model, so
  the integral only has to remove what the model does not know.
* ``J^T`` maps the NED position/Euler-angle feedback to body forces
  (``R^T`` for the forces, ``T(Theta)^T`` for the moments).
* ``delta`` is the generalised force the thrusters could not deliver
  (:mod:`rda_core.control._base`); with ``anti_windup=False`` the integrator
  is the plain ``z' = eta~``.

With g compensated and a constant set point, ``V = 1/2 nu' M nu + 1/2 eta~' Kp eta~``
has ``V' = -nu' (D(nu) + Kd) nu <= 0`` for the PD part (Fossen, theorem 12.1);
the integral is added with ``Ki`` small against ``Kp`` (default: zero at
omega/10).

Underactuated vehicles: the law is computed on all six DOFs with zero gains
on the uncontrolled DOFs; the allocation is exact on the actuated rows (RRC ROV
II: u, v, w, r) and drops the roll and pitch moments the thrusters cannot
produce independently.

Gains (per controlled DOF): Kp [N/m, N m/rad], Ki [N/(m s), N m/(rad s)],
Kd [N s/m, N m s/rad] (on the body velocity of the same DOF).
"""

import numpy as np

from rda_core.control import _base as B

_UNITS = {"Kp": ("N/m", "N m/rad"), "Ki": ("N/(m s)", "N m/(rad s)"), "Kd": ("N s/m", "N m s/rad")}


class NonlinearPID(B.Controller):
    """Lyapunov-based PID with restoring compensation on selected NED DOFs.

    The law's one definition is :func:`rda_core.laws.nonlinear_pid.nonlinear_pid`.

    Parameters
    ----------
    Kp, Ki, Kd : sequence of float
        One gain per DOF in ``dofs`` (>= 0, finite); units in the module docstring.
    dofs : sequence of str
        Controlled DOFs from ``x y z phi theta psi`` (default x, y, z, psi;
        :meth:`default_for` takes the vehicle's actuated DOFs).
    anti_windup : bool
        Back-calculation on the integrators (default True).
    aw_time : float
        Tracking time constant T_aw of the back-calculation [s], > 0.
    allocation : str
        ``"auto"`` or a linear method of :class:`~rda_core.thrusters.Allocator`.
    model : MatrixVehicle, optional
        The model whose g(eta) is compensated (default: the vehicle bound to);
        :meth:`default_for` sets it, so a perturbed plant keeps the nominal law.
    """

    GAINS = (B.Gain("Kp", _UNITS["Kp"], 1e-3, 1e5, description="proportional gain (NED error)"),
             B.Gain("Ki", _UNITS["Ki"], 0.0, 1e5, description="integral gain"),
             B.Gain("Kd", _UNITS["Kd"], 0.0, 1e5, description="damping gain on the body velocity"))

    def __init__(self, Kp, Ki, Kd, dofs=("x", "y", "z", "psi"), anti_windup=True, aw_time=1.0,
                 allocation="auto", model=None):
        who = "NonlinearPID"
        dofs = B.check_dofs(dofs, who)
        n = len(dofs)
        self._freeze(Kp=B.gain_vector("Kp", Kp, n, who), Ki=B.gain_vector("Ki", Ki, n, who),
                     Kd=B.gain_vector("Kd", Kd, n, who), dofs=dofs, anti_windup=bool(anti_windup),
                     aw_time=B.aw_time_value(aw_time, who), allocation=str(allocation),
                     model=B.model_value(model, who))

    @classmethod
    def default_for(cls, vehicle, bandwidth=None, damping=1.0, **options):
        """Gains from the vehicle's M and D by pole placement.

        Per controlled DOF: bandwidth omega from :func:`~rda_core.control._base.bandwidths`
        (thrust authority over inertia) unless given; Kp, Kd from
        :func:`~rda_core.control._base.pd_pole_placement` with the diagonal
        of M and D_lin; ``Ki = Kp omega / 10``.

        Parameters
        ----------
        vehicle : MatrixVehicle
        bandwidth : float or sequence, optional  [rad/s]
        damping : float  relative damping of the PD poles
        **options : other constructor arguments (dofs, anti_windup, aw_time, allocation)
        """
        B.require_matrix_vehicle(vehicle, "NonlinearPID")
        dofs = options.pop("dofs", B.default_dofs(vehicle))
        acts = vehicle.default_actuators()
        idx = [B.ETA_NAMES.index(d) for d in dofs]
        w = B.bandwidths(vehicle, acts, dofs) if bandwidth is None else \
            np.broadcast_to(np.asarray(bandwidth, dtype=float), (len(dofs),))
        m, d = np.diag(vehicle.M)[idx], np.diag(vehicle.D_lin)[idx]
        Kp, Kd = B.pd_pole_placement(m, d, w, damping)
        return cls(Kp, Kp * w / 10.0, Kd, dofs=dofs, model=vehicle, **options)

    def bind(self, vehicle, actuators=None):
        """The law as a block of the plant (design model: :attr:`model`, else ``vehicle``)."""
        B.require_matrix_vehicle(vehicle, "NonlinearPID")
        B.check_actuated(vehicle, self.dofs, "NonlinearPID")
        alloc = B.SaturatingAllocation(vehicle, actuators, self.allocation)
        idx = [B.ETA_NAMES.index(d) for d in self.dofs]
        ki = self.Ki
        aw = np.where(ki > 0, 1.0 / (np.where(ki > 0, ki, 1.0) * self.aw_time), 0.0) if self.anti_windup \
            else np.zeros(len(ki))
        p = np.concatenate([[len(idx)], idx, self.Kp, self.Ki, self.Kd, aw,
                            B.model_parameters(B.design_model(self, vehicle)), alloc.parameters()])
        names, units = B.integral_state_names("z", self.dofs)
        return B.BoundController(self, "rda_core.laws.nonlinear_pid:nonlinear_pid", p, names, units,
                                 alloc.A.shape[0])


__all__ = ["NonlinearPID"]
