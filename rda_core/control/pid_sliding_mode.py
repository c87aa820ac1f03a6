"""Nonlinear PID sliding-mode controller: the sliding law with an integral surface.

Sliding variable (Fossen 2021, section 12.3; eta~ = eta - eta_d, angles wrapped)::

    s  = eta~' + 2 Lambda eta~ + Lambda^2 z,      z' = eta~ - delta / (k_z T_aw)

i.e. the reference velocity ``eta_r' = -2 Lambda eta~ - Lambda^2 z`` in the law of
:mod:`rda_core.control.sliding_mode`::

    tau = M nu_r' + C(nu) nu_r + D(nu) nu_r + g(eta) - J^T (K_d s + K_s sat(s / phi))

On s = 0 the error obeys ``(p + Lambda)^2 eta~ = 0`` (critically damped, no
steady-state error for constant disturbances: the integral state takes
them up).  Anti-windup: back-calculation with ``delta`` the unachieved force
(:mod:`rda_core.control._base`) and ``k_z = (K_d + D_lin,ii) Lambda^2`` the
integral's effective gain [N/(m s)].

Tracking-error bound: on the boundary layer |s_i| <= phi_i, and
``eta~ = p/(p + Lambda)^2 s`` has an impulse response of L1 norm
``2/(e Lambda)``, so ``|eta~_i| <= 2 phi_i / (e Lambda_i)`` once the layer is
reached and the transient has decayed (:meth:`PIDSlidingMode.error_bound`).

The reference velocity is not limited here (the integral surface needs the
linear form); large steps therefore saturate the thrusters for longer than
:class:`SlidingMode` does, and the anti-windup keeps z from winding up.
"""

import numpy as np

from rda_core.control import _base as B
from rda_core.control.sliding_mode import _GAINS, SlidingMode


class PIDSlidingMode(SlidingMode):
    """Sliding mode on the integral surface (parameters as :class:`SlidingMode`, no ``v_max``).

    The law is :func:`rda_core.laws.pid_sliding_mode.pid_sliding_mode`.

    Parameters
    ----------
    Lambda, K_d, K_s, phi : sequence of float
        Per DOF: [1/s], [N s/m], [N], [m/s] (rotations: rad).
    dofs, allocation, model
        As :class:`SlidingMode`.
    anti_windup : bool
        Back-calculation on z (default True).
    aw_time : float
        Tracking time constant [s], > 0.
    """

    integral = True
    name = "PIDSlidingMode"
    law = "rda_core.laws.pid_sliding_mode:pid_sliding_mode"
    GAINS = _GAINS

    def __init__(self, Lambda, K_d, K_s, phi, dofs=("x", "y", "z", "psi"), allocation="auto", model=None,
                 anti_windup=True, aw_time=1.0, v_max=None):
        if v_max is not None:
            raise B.ConfigurationError("PIDSlidingMode has no v_max (the integral surface is linear)")
        who = self.name
        dofs = B.check_dofs(dofs, who)
        n = len(dofs)
        self._freeze(Lambda=B.gain_vector("Lambda", Lambda, n, who, allow_zero=False),
                     K_d=B.gain_vector("K_d", K_d, n, who), K_s=B.gain_vector("K_s", K_s, n, who),
                     phi=B.gain_vector("phi", phi, n, who, allow_zero=False), dofs=dofs,
                     allocation=str(allocation), model=B.model_value(model, who),
                     anti_windup=bool(anti_windup), aw_time=B.aw_time_value(aw_time, who))

    @property
    def v_max(self):
        """No reference-velocity limit: inf per DOF."""
        return np.full(len(self.dofs), np.inf)

    @classmethod
    def default_for(cls, vehicle, bandwidth=None, error_band=0.02, robustness=0.2, layer_bandwidth=3.0,
                    **options):
        """As :meth:`SlidingMode.default_for` with Lambda = omega / 2 (the surface has a double pole).

        ``options``: dofs, allocation, anti_windup, aw_time.
        """
        B.require_matrix_vehicle(vehicle, cls.name)
        own = {k: options.pop(k) for k in ("anti_windup", "aw_time") if k in options}
        base = SlidingMode.default_for(vehicle, bandwidth, error_band, robustness, layer_bandwidth, **options)
        lam = base.Lambda / 2.0
        idx = [B.ETA_NAMES.index(d) for d in base.dofs]
        phi = np.maximum(lam * error_band, base.K_s / (np.diag(vehicle.M)[idx] * layer_bandwidth))
        return cls(Lambda=lam, K_d=base.K_d, K_s=base.K_s, phi=phi, dofs=base.dofs,
                   allocation=base.allocation, model=vehicle, **own)

    def error_bound(self):
        """Ultimate |eta~_i| on the boundary layer: ``2 phi / (e Lambda)`` [m, rad] (module docstring)."""
        return 2.0 * self.phi / (np.e * self.Lambda)

    def _aw(self, model):
        if not self.anti_windup:
            return np.zeros(len(self.dofs))
        idx = [B.ETA_NAMES.index(d) for d in self.dofs]
        # effective integral gain of s on the force [N/(m s)]: (K_d + D_lin) Lambda^2
        ki = (self.K_d + np.diag(np.asarray(model.D_lin, dtype=float))[idx]) * self.Lambda ** 2
        return np.where(ki > 0, 1.0 / (np.where(ki > 0, ki, 1.0) * self.aw_time), 0.0)


__all__ = ["PIDSlidingMode"]
