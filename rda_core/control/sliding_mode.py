"""Hybrid passivity-based / sliding-mode controller (Slotine & Li 1991; Fossen 2021, section 12.3).

Control law (its one definition is :func:`rda_core.laws.sliding_mode.sliding_mode`), for a
constant (or slowly varying) set point eta_d, eta~ = eta - eta_d (angles wrapped)::

    eta_r' = -v_max tanh(Lambda eta~ / v_max)        reference velocity [m/s, rad/s]
    s      = eta' - eta_r'                           sliding variable (NED)
    nu_r   = J(eta)^-1 eta_r',   nu_r' = J^-1 (eta_r'' - J' nu_r)
    tau    = M nu_r' + C(nu) nu_r + D(nu) nu_r + g(eta) - J^T (K_d s + K_s sat(s / phi))

``v_max`` limits the reference velocity so that a large step asks for a speed
the thrusters can hold (``v_max -> inf`` is the textbook ``eta_r' = -Lambda eta~``);
``J' nu_r`` keeps its translational part ``S(omega) R^T``-term exactly and
neglects d(T(Theta)^-1)/dt (zero at level attitude).  M, C, D, g are those of
the *design model* (:meth:`SlidingMode.default_for` stores the nominal vehicle),
so a perturbed plant meets the nominal law.

Gains (per controlled DOF)
--------------------------
Lambda [1/s]
    Bandwidth of the error dynamics on the surface: s = 0 gives
    eta~' = -v_max tanh(Lambda eta~ / v_max), i.e. eta~' ~ -Lambda eta~ near the set point.
K_d [N s/m, N m s/rad]
    Linear damping of s.
K_s [N, N m]
    Switching (robustness) gain, inside the boundary layer ``K_s s / phi``.
phi [m/s, rad/s]
    Boundary-layer thickness.

Tracking-error bound
--------------------
With the Lyapunov function ``V = 1/2 s' M* s`` (M* = J^-T M J^-1) the surface
dynamics are ``M* s' + (C* + D* + K_d) s + K_s sat(s/phi) = Delta``, Delta the
model error.  Outside the layer V' < 0 whenever ``K_s_i > |Delta_i|``, so s
enters the layer and stays there: ``|s_i| <= phi_i``.  On the layer the error
obeys ``eta~' = -v_max tanh(Lambda eta~/v_max) + s``, hence, once the layer is
reached, ``|eta~_i| <= (v_max_i / Lambda_i) artanh(phi_i / v_max_i)`` (about
``phi_i / Lambda_i`` for phi << v_max) after the transient has decayed.
:meth:`SlidingMode.error_bound` returns this bound; the tests assert it
under +-30 % mass and damping errors (while the thrusters are not saturated:
saturation makes Delta as large as the unmet demand).

Saturation: there is no integrator, so no windup; the commands beyond the
limits are clipped by the actuator block and reported.  Underactuated
vehicles: tau is computed on all six DOFs (zero gains and eta~ = 0 on the
uncontrolled DOFs) and the allocation is exact on the actuated rows (RRC ROV
II: u, v, w, r), dropping roll and pitch moments.
"""

import numpy as np

from rda_core.control import _base as B

_UNITS = {"Lambda": ("1/s", "1/s"), "K_d": ("N s/m", "N m s/rad"), "K_s": ("N", "N m"),
          "phi": ("m/s", "rad/s"), "v_max": ("m/s", "rad/s")}
_GAINS = (B.Gain("Lambda", _UNITS["Lambda"], 1e-3, 1e2, positive=True, description="surface bandwidth"),
          B.Gain("K_d", _UNITS["K_d"], 0.0, 1e5, description="linear damping of s"),
          B.Gain("K_s", _UNITS["K_s"], 0.0, 1e5, description="switching (robustness) gain"),
          B.Gain("phi", _UNITS["phi"], 1e-4, 1e2, positive=True, tunable=False,
                 description="boundary-layer thickness"))


def _speed_limits(v_max, n, who):
    """v_max per DOF: > 0, inf allowed (unlimited); None: unlimited everywhere."""
    if v_max is None:
        return np.full(n, np.inf)
    vm = np.atleast_1d(np.asarray(v_max, dtype=float))
    if vm.shape == (1,) and n > 1:
        vm = np.full(n, vm[0])
    if vm.shape != (n,):
        raise B.ConfigurationError(f"{who}.v_max needs {n} values (one per DOF), got {vm.shape[0]}")
    if np.any(np.isnan(vm)) or np.any(vm <= 0):
        raise B.ConfigurationError(f"{who}.v_max must be > 0 (inf: unlimited), got {vm.tolist()}")
    return vm.copy()


class SlidingMode(B.Controller):
    """Passivity + sliding-mode hybrid with a boundary layer (see module docstring).

    The law's one definition is :func:`rda_core.laws.sliding_mode.sliding_mode`.

    Parameters
    ----------
    Lambda, K_d, K_s, phi : sequence of float
        One value per DOF of ``dofs``; units in the module docstring
        (Lambda, phi > 0; K_d, K_s >= 0).
    v_max : sequence of float, optional
        Reference-velocity limit per DOF [m/s, rad/s] (> 0, ``inf`` allowed);
        default unlimited.
    dofs : sequence of str
    allocation : str
    model : MatrixVehicle, optional
        Design model (M, C, D, g); default the vehicle bound to.
    anti_windup, aw_time
        Accepted for a uniform interface; without an integrator they have no effect.
    """

    integral = False
    name = "SlidingMode"
    law = "rda_core.laws.sliding_mode:sliding_mode"
    GAINS = _GAINS + (B.Gain("v_max", _UNITS["v_max"], 1e-3, np.inf, positive=True, tunable=False,
                             description="reference-velocity limit"),)

    def __init__(self, Lambda, K_d, K_s, phi, v_max=None, dofs=("x", "y", "z", "psi"), allocation="auto",
                 model=None, anti_windup=True, aw_time=1.0):
        who = self.name
        dofs = B.check_dofs(dofs, who)
        n = len(dofs)
        vm = _speed_limits(v_max, n, who)
        self._freeze(Lambda=B.gain_vector("Lambda", Lambda, n, who, allow_zero=False),
                     K_d=B.gain_vector("K_d", K_d, n, who), K_s=B.gain_vector("K_s", K_s, n, who),
                     phi=B.gain_vector("phi", phi, n, who, allow_zero=False), v_max=vm, dofs=dofs,
                     allocation=str(allocation), model=B.model_value(model, who),
                     anti_windup=bool(anti_windup), aw_time=B.aw_time_value(aw_time, who))

    @classmethod
    def default_for(cls, vehicle, bandwidth=None, error_band=0.02, robustness=0.2, layer_bandwidth=3.0,
                    horizontal="axes", **options):
        """Gains from the vehicle's M, D and thrust authority.

        Per controlled DOF i with bandwidth omega_i
        (:func:`~rda_core.control._base.bandwidths`): ``Lambda = omega``,
        ``K_d = M_ii omega``, ``K_s = robustness * F_i`` (F_i the DOF's thrust
        authority), ``phi = max(Lambda * error_band, K_s / (M_ii layer_bandwidth))``
        (the bound of the module docstring is then about ``error_band`` [m, rad]
        unless the layer's own bandwidth ``K_s / (M_ii phi)`` would exceed
        ``layer_bandwidth``, kept well below the thrusters' bandwidth so that
        the layer does not chatter through the actuator lag), and
        ``v_max`` the speed at which the DOF's damping
        ``D_lin v + D_quad v^2`` takes half the authority.

        ``v_max`` is a body-axis speed (surge, sway, heave) applied to the
        NED channels x, y, z: right at psi = 0 (``horizontal="axes"``, for set
        points).  For path following choose ``horizontal="surge"``: the
        guidance turns the bow along the motion (and ILOS into a current), so
        the NED x and y channels both move along surge and share its speed.
        With the sway speed on y, the y channel's restoring force is capped at
        about ``K_d v_max + K_s`` (RRC ROV II: about 28 N), below the drag of
        a 0.2 m/s cross current on the crabbing vehicle (about 67 N): it drifts
        off the pipe.  Without integral action, add it in the guidance
        (:class:`~rda_core.guidance.LineOfSight` ``offset``).

        Parameters
        ----------
        vehicle : MatrixVehicle
        bandwidth : float or sequence, optional  [rad/s]
        error_band : float  target ultimate error [m, rad]
        robustness : float  switching gain as a fraction of thrust authority
        layer_bandwidth : float  upper limit of K_s / (M_ii phi) [rad/s]
        horizontal : {"axes", "surge"}  v_max of x and y: their body axes', or both the surge speed
        """
        if horizontal not in ("axes", "surge"):
            raise B.ConfigurationError(f"{cls.name}.default_for: horizontal must be 'axes' or 'surge', "
                                       f"got {horizontal!r}")
        B.require_matrix_vehicle(vehicle, cls.name)
        dofs = options.pop("dofs", B.default_dofs(vehicle))
        acts = vehicle.default_actuators()
        idx = [B.ETA_NAMES.index(d) for d in dofs]
        w = B.bandwidths(vehicle, acts, dofs) if bandwidth is None else \
            np.broadcast_to(np.asarray(bandwidth, dtype=float), (len(dofs),)).copy()
        auth = B.SaturatingAllocation(vehicle, acts).dof_authority()[idx]
        m = np.diag(vehicle.M)[idx]
        dl, dq = np.diag(vehicle.D_lin)[idx], np.asarray(vehicle.D_quad)[idx]
        half = 0.5 * auth
        v_max = np.where(dq > 0, (-dl + np.sqrt(dl * dl + 4 * dq * half)) / (2 * np.where(dq > 0, dq, 1)),
                         half / np.maximum(dl, 1e-9))
        if horizontal == "surge" and "x" in dofs and "y" in dofs:
            ix, iy = dofs.index("x"), dofs.index("y")
            v_max[ix] = v_max[iy] = max(v_max[ix], v_max[iy])
        K_s = robustness * auth
        phi = np.maximum(w * error_band, K_s / (m * layer_bandwidth))
        return cls(Lambda=w, K_d=m * w, K_s=K_s, phi=phi, v_max=v_max, dofs=dofs, model=vehicle, **options)

    def error_bound(self):
        """Ultimate |eta~_i| on the boundary layer, per controlled DOF [m, rad] (module docstring)."""
        lam, phi, vmax = self.Lambda, self.phi, self.v_max
        with np.errstate(invalid="ignore", divide="ignore"):
            limited = (vmax / lam) * np.arctanh(np.minimum(phi / vmax, 0.999999))
        return np.where(np.isfinite(vmax), limited, phi / lam)

    def _aw(self, model):
        return np.zeros(len(self.dofs))

    def bind(self, vehicle, actuators=None):
        """The law as a block of the plant (design model: :attr:`model`, else ``vehicle``)."""
        B.require_matrix_vehicle(vehicle, self.name)
        B.check_actuated(vehicle, self.dofs, self.name)
        model = B.design_model(self, vehicle)
        alloc = B.SaturatingAllocation(vehicle, actuators, self.allocation)
        idx = [B.ETA_NAMES.index(d) for d in self.dofs]
        vm = np.where(np.isfinite(self.v_max), self.v_max, 0.0)       # 0: unlimited
        p = np.concatenate([[len(idx), 1.0 if self.integral else 0.0], idx, self.Lambda, self.K_d, self.K_s,
                            self.phi, vm, self._aw(model), B.model_parameters(model), alloc.parameters()])
        if self.integral:
            names, units = B.integral_state_names("z", self.dofs)
        else:
            names, units = (), ()
        return B.BoundController(self, self.law, p, names, units, alloc.A.shape[0])


__all__ = ["SlidingMode"]
