"""Open-loop force demand through thrust allocation (the toolbox's "thrusters +
allocation" plant): the plant's input is a desired generalised force on the
actuated DOFs, mapped to thruster commands by an allocation matrix.  No states.

The law is :func:`rda_core.laws.open_loop_allocation.open_loop_allocation`:
``f = A tau_d`` [N], then commands through the actuators' static map (forces
for no actuator block, ``f / gain`` for linear thrusters, the inverse of the
thrust curve for thrust-curve thrusters, extended beyond the curve's range
with its mean slope so that demands beyond the limits give commands beyond
the command limits, which the actuator block clips).
"""

import numpy as np

from rda_core.control import _base as B
from rda_core.errors import ConfigurationError
from rda_core.names import DOF_NAMES, TAU_NAMES, TAU_UNITS
from rda_core.thrusters.allocation import Allocator


class Allocation(B.Controller):
    """A controller block whose "set point" is tau_d on the actuated DOFs.

    Parameters
    ----------
    method : str
        Allocation method (see :class:`rda_core.thrusters.Allocator`); linear
        methods only (pinv, weighted, actuated).
    dofs : sequence of str, optional
        Body DOFs of the demand; default the vehicle's ``actuated_dofs``.
    """

    GAINS = ()

    def __init__(self, method="pinv", dofs=None):
        if dofs is not None:
            dofs = tuple(dofs)
            if not dofs or len(set(dofs)) != len(dofs) or any(d not in DOF_NAMES for d in dofs):
                raise ConfigurationError(f"Allocation.dofs must be distinct names from {DOF_NAMES}, got {dofs}")
        self._freeze(method=str(method), dofs=dofs)

    @classmethod
    def applies_to(cls, vehicle):
        """Any vehicle with a thruster matrix T."""
        if getattr(vehicle, "T", None) is None:
            return False, f"allocation needs a vehicle with a thruster matrix T ({B.vehicle_name(vehicle)!r})"
        return True, ""

    @classmethod
    def default_for(cls, vehicle):
        """The pseudo-inverse allocation on the vehicle's actuated DOFs."""
        ok, why = cls.applies_to(vehicle)
        if not ok:
            raise ConfigurationError(why)
        return cls()

    def bind(self, vehicle, actuators=None):
        """The open-loop allocation as a block of the plant (no states; input tau_d on ``dofs``)."""
        T = getattr(vehicle, "T", None)
        if T is None:
            raise ConfigurationError(f"allocation needs a vehicle with a thruster matrix T ({vehicle!r})")
        T = np.asarray(T, dtype=float)
        dofs = self.dofs or tuple(getattr(vehicle, "actuated_dofs", None) or DOF_NAMES)
        alloc = Allocator(T, self.method, dofs=dofs, limits=vehicle.input_limits)
        if alloc.matrix is None:
            raise ConfigurationError("Allocation needs a linear method (pinv, weighted, actuated)")
        idx = [DOF_NAMES.index(d) for d in dofs]
        A = np.zeros_like(alloc.matrix)
        A[:, idx] = alloc.matrix[:, idx]
        cmap = B.CommandMap(vehicle, actuators)
        p = np.concatenate([[len(idx)], idx, B.allocation_parameters(A, T, cmap)])
        bound = B.BoundController(self, "rda_core.laws.open_loop_allocation:open_loop_allocation", p, (), (),
                                  A.shape[0])
        bound.dofs = dofs
        bound.matrix = A[:, idx]
        bound.setpoint_names = bound.input_names = tuple(f"{TAU_NAMES[i]}_d" for i in idx)
        bound.setpoint_units = bound.input_units = tuple(TAU_UNITS[i] for i in idx)
        return bound


__all__ = ["Allocation", "TAU_NAMES", "TAU_UNITS"]
