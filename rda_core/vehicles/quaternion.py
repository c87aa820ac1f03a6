"""Singularity-free attitude: a 6-DOF vehicle with a unit-quaternion state.

States ``u v w p q r x y z q0 q1 q2 q3`` (scalar-first quaternion, body to
NED).  The kinetics are the wrapped matrix vehicle's own eq. (1)
(:func:`rda_core.laws.vehicle.nu_dot`): its restoring forces depend on the
attitude only through the third row of R, and the zyx angles recovered from
the quaternion reproduce that row at every attitude, including
theta = +-90 deg, so no Euler singularity is met.  The quaternion rate
carries a normalisation feedback ``gain (1 - q'q) q`` (default 10 1/s) that
keeps |q| = 1 under integration error; it vanishes on the unit sphere.  The
law is :func:`rda_core.laws.quaternion_vehicle.quaternion_vehicle`.
"""

import math

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.kinematics import euler_to_quat, quat_to_euler
from rda_core.names import QUATERNION_STATE_NAMES, QUATERNION_STATE_UNITS, TAU_NAMES, TAU_UNITS

_MATRIX_LAW = "rda_core.laws.vehicle:matrix_vehicle"


class QuaternionVehicle:
    """A vehicle of the protocol with quaternion attitude (13 states).

    Parameters
    ----------
    vehicle : MatrixVehicle
        A vehicle of the matrix law (``law`` ``rda_core.laws.vehicle:matrix_vehicle``,
        with ``parameters(current)`` and ``T``).
    gain : float
        Quaternion normalisation feedback [1/s], >= 0.

    Notes
    -----
    Like the matrix vehicle, the law's input is ``[thruster forces (n) [N],
    6 external body forces [N, N m]]`` (``disturbance_port``) and its output
    the generalised force ``tau = T f + tau_ext``.
    """

    #: the block law (one definition of the dynamics; parameters: :meth:`parameters`)
    law = "rda_core.laws.quaternion_vehicle:quaternion_vehicle"
    state_names = QUATERNION_STATE_NAMES
    state_units = QUATERNION_STATE_UNITS
    #: 6 external body forces [N, N m] follow the thruster forces in the law's input
    disturbance_port = True
    #: the law's output: the generalised force tau = T f + tau_ext
    output_names = TAU_NAMES
    output_units = TAU_UNITS

    def __init__(self, vehicle, gain=10.0):
        if not (isinstance(gain, (int, float)) and gain >= 0 and gain < float("inf")):
            raise ConfigurationError(f"gain must be a finite number >= 0, got {gain!r}")
        if getattr(vehicle, "law", None) != _MATRIX_LAW or not hasattr(vehicle, "parameters"):
            raise ConfigurationError(f"a quaternion attitude needs a 6-DOF matrix vehicle; "
                                     f"{getattr(vehicle, 'name', vehicle)!r} is not one")
        self.vehicle = vehicle
        self.gain = float(gain)
        self.name = f"{vehicle.name} (quaternion attitude)"
        self.description = getattr(vehicle, "description", self.name)
        self.T = vehicle.T
        self.input_names = vehicle.input_names
        self.input_units = vehicle.input_units
        self.input_limits = vehicle.input_limits
        self.actuated_dofs = vehicle.actuated_dofs
        self.default_atol = (1e-6,) * 9 + (1e-9,) * 4
        self._params = {}

    def __repr__(self):
        return f"<QuaternionVehicle of {self.vehicle.name!r}, gain {self.gain:g} 1/s>"

    @property
    def n_thrusters(self):
        return self.T.shape[1]

    def default_actuators(self):
        return self.vehicle.default_actuators()

    def default_state(self):
        """At rest at the NED origin, level (q = [1, 0, 0, 0]) (13,)."""
        x = np.zeros(13)
        x[9] = 1.0
        return x

    @staticmethod
    def state_from_euler(x12):
        """Convert a 12-state Euler vector ``[nu, eta]`` to the 13-state form."""
        x12 = np.asarray(x12, dtype=float)
        return np.concatenate([x12[:9], euler_to_quat(*x12[9:12])])

    @staticmethod
    def euler(x13):
        """zyx angles ``(phi, theta, psi)`` [rad] of a 13-state vector."""
        return quat_to_euler(np.asarray(x13, dtype=float)[9:13])

    # ------------------------------------------------------------------ block protocol
    def parameters(self, current=None):
        """The law's parameter vector: the wrapped vehicle's, then ``gain`` [1/s] (read-only).

        Parameters
        ----------
        current : Current, optional
            Constant NED ocean current (packed by the wrapped vehicle).
        """
        base = self.vehicle.parameters(current) if current is not None else self.vehicle.parameters()
        key = id(base)
        cached = self._params.get(key)
        if cached is None or cached[0] is not base:
            if len(self._params) > 16:
                self._params.clear()
            p = np.concatenate([base, [self.gain]]).astype(float)
            p.setflags(write=False)
            cached = self._params[key] = (base, p)
        return cached[1]

    def derivative(self, t, x, u, current=None):
        """State derivative (13,) for thruster forces ``u`` (n,) [N].

        The reference evaluation of the law.

        Raises
        ------
        ValueError
            For a zero quaternion.
        """
        from rda_core.jit import law_function
        x = np.ascontiguousarray(x, dtype=float)
        if x.shape != (13,):
            raise ConfigurationError(f"a quaternion vehicle has 13 states, got shape {x.shape}")
        n2 = float(x[9:13] @ x[9:13])
        if not 0.0 < n2 < math.inf:
            raise ConfigurationError(f"quaternion {x[9:13]} cannot be normalised (norm {math.sqrt(n2)})")
        n = self.n_thrusters
        uu = np.zeros(n + 6)
        uu[:n] = np.asarray(u, dtype=float).ravel()
        dx, y = np.empty(13), np.empty(6)
        law_function(self.law)(float(t), x, uu, x, self.parameters(current), dx, y)
        return dx


__all__ = ["QuaternionVehicle"]
