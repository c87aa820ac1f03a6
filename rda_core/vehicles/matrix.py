"""The 6-DOF matrix vehicle: M nu' + C(nu) nu + D(nu) nu + g(eta) = tau (eq. 1).

:class:`MatrixVehicle` is immutable.  Its matrices are built once from
validated :class:`~rda_core.vehicles.schema.VehicleParameters`; its
dynamics are the law :func:`rda_core.laws.vehicle.matrix_vehicle` (the one
definition of eq. (1), currents included), which every method here
evaluates.

Conventions: ``nu = [u v w p q r]`` (m/s, rad/s) in the body frame,
``eta = [x y z phi theta psi]`` (m, rad) in NED, origin of the body frame at
the point the file's r_G and r_B refer to (for RRC ROV II, the CG).
"""

import numpy as np

from rda_core.environment import Current
from rda_core.errors import ConfigurationError
from rda_core.kinematics import COS_THETA_MIN
from rda_core.names import DOF_NAMES, STATE_NAMES, STATE_UNITS, TAU_NAMES, TAU_UNITS
from rda_core.vehicles._immutable import Immutable
from rda_core.vehicles.schema import rigid_body_mass_matrix


def _law(name, arguments):
    """A disk-cached entry point of :mod:`rda_core.laws.vehicle` (numba is imported on first use)."""
    from rda_core.jit import cached_function
    return cached_function(f"rda_core.laws.vehicle:{name}", arguments)


def coriolis_matrix(M, nu):
    """Skew-symmetric C(nu) of a symmetric 6x6 mass matrix (Fossen 2021, eq. 3.46).

    Column j is C(nu) e_j from the law :func:`rda_core.laws.vehicle.coriolis_times`.

    Parameters
    ----------
    M : ndarray (6, 6)
    nu : array_like (6,)  [m/s, rad/s]

    Returns
    -------
    ndarray (6, 6)  [N s/m, ...]
    """
    M = np.ascontiguousarray(M, dtype=float)
    nu = np.ascontiguousarray(nu, dtype=float)
    times = _law("coriolis_times", "M, nu, x")
    return np.column_stack([times(M, nu, e) for e in np.eye(6)])


class MatrixVehicle(Immutable):
    """A 6-DOF vehicle described by constant matrices (Fossen's model).

    Build one with :func:`rda_core.vehicles.load`.  Instances are immutable:
    all arrays are read-only, and attributes cannot be reassigned.

    Model protocol
    --------------
    ``state_names`` ``u v w p q r x y z phi theta psi``; ``input_names`` the
    thruster names, inputs are thruster forces f [N] with ``tau = T f``;
    ``derivative(t, x, u)`` returns ``[nu', eta']``.

    Attributes
    ----------
    M_RB, M_A, M, Minv : ndarray (6, 6)
    D_lin : ndarray (6, 6)   linear damping matrix (positive)
    D_quad : ndarray (6,)    quadratic damping magnitudes (positive)
    T : ndarray (6, n)       thruster configuration
    W, B : float             weight and buoyancy [N]
    r_G, r_B : ndarray (3,)  [m]
    params : VehicleParameters
    """

    def __init__(self, params):
        p = params
        set_ = object.__setattr__
        set_(self, "params", p)
        set_(self, "name", p.name)
        set_(self, "description", p.description)
        M_RB = rigid_body_mass_matrix(p.mass, p.r_G, p.I_g)
        M = M_RB + p.M_A
        arrays = {
            "M_RB": M_RB, "M_A": p.M_A.copy(), "M": M, "Minv": np.linalg.inv(M),
            "D_lin": p.D_lin.copy(), "D_quad": p.D_quad.copy(), "T": p.T.copy(),
            "r_G": p.r_G.copy(), "r_B": p.r_B.copy(), "I_g": p.I_g.copy(),
        }
        for key, arr in arrays.items():
            arr.setflags(write=False)
            set_(self, key, arr)
        set_(self, "mass", p.mass)
        set_(self, "W", p.W)
        set_(self, "B", p.B)
        n = p.T.shape[1]
        limits = np.column_stack([p.f_min, p.f_max])
        limits.setflags(write=False)
        set_(self, "input_limits", limits)
        set_(self, "input_names", tuple(p.thruster_names))
        set_(self, "input_units", ("N",) * n)
        set_(self, "actuated_dofs", p.actuated_dofs)
        set_(self, "_parameters", {})
        set_(self, "_blocks", {})
        set_(self, "_frozen", True)

    def __repr__(self):
        return f"<MatrixVehicle {self.name!r}: {self.n_thrusters} thrusters, actuated {'/'.join(self.actuated_dofs)}>"

    # ------------------------------------------------------------------ protocol
    state_names = STATE_NAMES
    state_units = STATE_UNITS
    #: default absolute tolerances per state (m/s, rad/s, m, rad)
    default_atol = (1e-6,) * 12
    #: the law of eq. (1) (block protocol, :mod:`rda_core.model`)
    law = "rda_core.laws.vehicle:matrix_vehicle"
    #: 6 external body forces [N, N m] follow the thruster forces in the law's input
    disturbance_port = True
    #: the law's output: the generalised force tau = T f + tau_ext
    output_names = TAU_NAMES
    output_units = TAU_UNITS

    @property
    def stiff_rates(self):
        """Diagonal linear rates [1/s] of the states: -D_ii/M_ii-like terms ``-diag(M^-1 D_lin)`` on the
        velocities, 0 on the positions (integrated exactly by the batched integrator)."""
        return np.concatenate([-np.diag(self.Minv @ self.D_lin), np.zeros(6)])

    def parameters(self, current=None):
        """The law's parameter vector (layout in :mod:`rda_core.laws.vehicle`), read-only.

        Parameters
        ----------
        current : Current, optional
            Constant NED ocean current.
        """
        v_c = _current_velocity(current)
        if v_c not in self._parameters:
            p = np.concatenate([self.M_RB.ravel(), self.M_A.ravel(), self.Minv.ravel(), self.D_lin.ravel(),
                                self.D_quad, [self.W, self.B], self.r_G, self.r_B, v_c, [self.n_thrusters],
                                self.T.ravel()])
            p.setflags(write=False)
            self._parameters[v_c] = p
        return self._parameters[v_c]

    @property
    def n_thrusters(self):
        return self.T.shape[1]

    def default_state(self):
        """At rest at the NED origin, level: zeros (12,)."""
        return np.zeros(12)

    def derivative(self, t, x, u, current=None):
        """State derivative ``[nu', eta']`` for thruster forces ``u`` [N].

        Parameters
        ----------
        t : float  [s] (unused: the vehicle is time-invariant)
        x : array_like (12,)
        u : array_like (n_thrusters,)  thruster forces [N]
        current : Current, optional
        """
        x = np.ascontiguousarray(x, dtype=float)
        uu = np.zeros(self.n_thrusters + 6)
        uu[:self.n_thrusters] = u
        dx, y = np.empty(12), np.empty(6)
        from rda_core.jit import law_function
        law_function(self.law)(float(t), x, uu, x, self.parameters(current), dx, y)
        return dx

    def default_actuators(self):
        """The thruster dynamics declared in the file.

        The thruster model of ``[thrusters] model`` (:mod:`rda_core.thrusters.vehicle_file`;
        one block per thruster when they differ); else
        :class:`~rda_core.thrusters.polynomial.PolynomialThrusters` when the
        ``[thrusters]`` table gives a ``thrust_curve`` (commands are then
        normalised, e.g. [-1, 1]), otherwise
        :class:`~rda_core.thrusters.lag.FirstOrderThrusters` (commands in N).
        """
        if self.params.thruster_spec is not None:
            return self._thruster_blocks()[0]
        if self.params.thruster_model is not None:
            from rda_core.thrusters.polynomial import PolynomialThrusters
            return PolynomialThrusters.for_vehicle(self)
        from rda_core.thrusters.lag import FirstOrderThrusters
        return FirstOrderThrusters.for_vehicle(self)

    def default_thruster_controller(self):
        """The thruster controller of ``[thrusters] controller`` (driving :meth:`default_actuators`), or None."""
        if self.params.thruster_spec is None:
            return None
        return self._thruster_blocks()[1]

    def _thruster_blocks(self):
        if "thrusters" not in self._blocks:
            from rda_core.thrusters.vehicle_file import build
            self._blocks["thrusters"] = build(self)
        return self._blocks["thrusters"]

    # ------------------------------------------------------------------ matrices
    def C_RB(self, nu):
        """Rigid-body Coriolis-centripetal matrix C_RB(nu) (6, 6)."""
        return coriolis_matrix(self.M_RB, nu)

    def C_A(self, nu_r):
        """Added-mass Coriolis-centripetal matrix C_A(nu_r) (6, 6)."""
        return coriolis_matrix(self.M_A, nu_r)

    def C(self, nu):
        """C(nu) = C_RB(nu) + C_A(nu) (no current), skew-symmetric (6, 6)."""
        return coriolis_matrix(self.M, nu)

    def D(self, nu_r):
        """Damping matrix D(nu_r) = D_L + diag(D_quad |nu_r|) (eq. 10), (6, 6)."""
        return self.D_lin + np.diag(self.D_quad * np.abs(np.asarray(nu_r, dtype=float)))

    def g(self, eta):
        """Restoring forces and moments g(eta) (eq. 11) [N, N m], (6,)."""
        restoring = _law("restoring", "W, B, r_G, r_B, phi, theta")
        return np.array(restoring(self.W, self.B, self.r_G, self.r_B, float(eta[3]), float(eta[4])))

    def tau(self, f):
        """Generalised force ``tau = T f`` [N, N m] for thruster forces f [N]."""
        return self.T @ np.asarray(f, dtype=float)

    def nu_c(self, eta, current):
        """Current velocity in the body frame ``[R^T v_c, 0, 0, 0]`` [m/s]."""
        from rda_core.kinematics import Rzyx
        R = Rzyx(float(eta[3]), float(eta[4]), float(eta[5]))
        return np.concatenate([R.T @ np.array(current.v_ned, dtype=float), np.zeros(3)])

    def nu_dot(self, eta, nu, tau, current=None):
        """Eq. (1) solved for nu' [m/s^2, rad/s^2].

        Parameters
        ----------
        eta : array_like (6,)   [m, rad]
        nu : array_like (6,)    [m/s, rad/s]
        tau : array_like (6,)   [N, N m]
        current : Current, optional
            Constant NED current; hydrodynamic terms then act on nu_r = nu - nu_c.
        """
        out = np.empty(6)
        _law("nu_dot", "p, eta, nu, tau, out")(self.parameters(current), np.ascontiguousarray(eta, dtype=float),
                       np.ascontiguousarray(nu, dtype=float), np.ascontiguousarray(tau, dtype=float), out)
        return out

    def energy(self, nu):
        """Kinetic energy 0.5 nu' M nu [J]."""
        nu = np.asarray(nu, dtype=float)
        return 0.5 * nu @ self.M @ nu



def _current_velocity(current):
    if current is None:
        return (0.0, 0.0, 0.0)
    if not isinstance(current, Current):
        raise ConfigurationError(f"current must be an rda_core.Current, got {type(current).__name__}")
    return tuple(float(c) for c in current.v_ned)


__all__ = ["MatrixVehicle", "coriolis_matrix", "STATE_NAMES", "STATE_UNITS", "DOF_NAMES", "COS_THETA_MIN"]
