"""The paper's PID position/heading controller.

Control law (its one definition is :func:`rda_core.laws.pid.pid`), for the
controlled DOFs (default x, y, z, psi)::

    e    = eta_d - eta            (angles wrapped with ssa)
    xi'  = e                      (integrator states, ODE states of the plant)
    e'   = -(J(eta) nu)           (derivative on the measurement: no kick on set-point steps)
    f    = Kp e + Ki xi + Kd e'
    tau_d = [R(Theta)^T f_xyz, f_phi, f_theta, f_psi]   (NED force rotated to the body)
    c    = T^+ tau_d              (thruster commands [N], allocation as chosen)

Gains are per DOF, in N/m, N/(m s), N s/m for positions and N m/rad,
N m/(rad s), N m s/rad for angles.  The paper's tuned gains
(Section 3.5) are :data:`PAPER_GAINS`.

The toolbox sent the allocated forces to its linear thrusters as commands
(no division by the thruster gain 0.97): so does this PID.  On thrust-curve
thrusters (BlueROV2's T200) the forces are turned into commands through the
inverse of the curve, as real ROV autopilots do (our extension; the paper's
vehicle has linear thrusters).
"""

import numpy as np

from rda_core.control import _base as B
from rda_core.names import ETA_NAMES

#: the paper's tuned gains on (x, y, z, psi), Section 3.5
PAPER_GAINS = {"Kp": (11.0, 11.0, 9.0, 1.0), "Ki": (2.0, 4.0, 1.0, 2.0), "Kd": (1.0, 1.0, 2.0, 1.0)}
_UNITS = {"Kp": ("N/m", "N m/rad"), "Ki": ("N/(m s)", "N m/(rad s)"), "Kd": ("N s/m", "N m s/rad")}


class PID(B.Controller):
    """The paper's PID on selected NED DOFs.

    Parameters
    ----------
    Kp, Ki, Kd : sequence of float
        One gain per DOF in ``dofs`` (>= 0, finite).
    dofs : sequence of str
        Controlled DOFs, from ``x y z phi theta psi`` (default x, y, z, psi).
    allocation : str
        Allocation method, see :class:`rda_core.thrusters.Allocator`
        (default ``"pinv"``, as the toolbox did).
    """

    GAINS = (B.Gain("Kp", _UNITS["Kp"], 1e-3, 1e4, description="proportional gain"),
             B.Gain("Ki", _UNITS["Ki"], 0.0, 1e4, description="integral gain"),
             B.Gain("Kd", _UNITS["Kd"], 0.0, 1e4, description="derivative gain (on the measurement)"))

    def __init__(self, Kp, Ki, Kd, dofs=("x", "y", "z", "psi"), allocation="pinv"):
        dofs = B.check_dofs(dofs, "PID")
        n = len(dofs)
        self._freeze(Kp=B.gain_vector("Kp", Kp, n, "PID"), Ki=B.gain_vector("Ki", Ki, n, "PID"),
                     Kd=B.gain_vector("Kd", Kd, n, "PID"), dofs=dofs, allocation=str(allocation))

    @classmethod
    def paper(cls):
        """The paper's tuned gains on (x, y, z, psi)."""
        return cls(**PAPER_GAINS)

    @classmethod
    def default_for(cls, vehicle, bandwidth=None, damping=1.0):
        """PID gains from the vehicle's M and D by pole placement (as :meth:`NonlinearPID.default_for`).

        Per actuated DOF: bandwidth from the thrust authority
        (:func:`rda_core.control._base.bandwidths`), Kp, Kd from
        :func:`rda_core.control._base.pd_pole_placement`, Ki = Kp omega / 10.
        The paper's PID has no anti-windup and uses the pseudo-inverse allocation.
        """
        B.require_matrix_vehicle(vehicle, "PID")
        dofs = B.default_dofs(vehicle)
        idx = [ETA_NAMES.index(d) for d in dofs]
        w = B.bandwidths(vehicle, vehicle.default_actuators(), dofs) if bandwidth is None else \
            np.broadcast_to(np.asarray(bandwidth, dtype=float), (len(dofs),))
        Kp, Kd = B.pd_pole_placement(np.diag(vehicle.M)[idx], np.diag(vehicle.D_lin)[idx], w, damping)
        return cls(Kp=Kp, Ki=Kp * w / 10.0, Kd=Kd, dofs=dofs)

    def bind(self, vehicle, actuators=None):
        """The PID as a block of the plant (allocation from the vehicle's T)."""
        B.require_matrix_vehicle(vehicle, "PID")
        alloc = B.SaturatingAllocation(vehicle, actuators, self.allocation)
        idx = [ETA_NAMES.index(d) for d in self.dofs]
        p = np.concatenate([[len(idx)], idx, self.Kp, self.Ki, self.Kd, alloc.parameters(identity=True)])
        names, units = B.integral_state_names("xi", self.dofs)
        return B.BoundController(self, "rda_core.laws.pid:pid", p, names, units, alloc.A.shape[0])


__all__ = ["PID", "PAPER_GAINS"]
