"""DSRV: the linear diving model of the Deep Submergence Rescue Vehicle.

Source: A. J. Healey, "Dynamics of marine vehicles", course notes ME-4823,
Naval Postgraduate School, 1992 (the DSRV diving model), as in Fossen's MSS
``DSRV.m``.

States ``[w, q, x, z, theta]`` (heave velocity [m/s], pitch rate [rad/s],
NED position [m], pitch angle [rad]); with the optional stern-plane lag a
sixth state ``delta_s`` [rad].  Input: the stern-plane command ``delta_s_c``
[rad], limit +-30 deg (MSS).

Equations (constant surge speed U0 = 4.11 m/s, L = 5 m)::

    [m - Z_wdot, -Z_qdot; -M_wdot, I_y - M_qdot] [w'; q'] =
        [Z_q q + Z_w w + Z_delta delta;  M_q q + M_w w + M_theta theta + M_delta delta]
    x' = U0 cos(theta) + w sin(theta)
    z' = -U0 sin(theta) + w cos(theta)
    theta' = q

with ``M_theta = -0.156276 / U^2``, ``U = sqrt(U0^2 + w^2)``.

The equations are implemented once, in the law :func:`rda_core.laws.dsrv.dsrv`
(parameters packed by :meth:`DSRV.parameters`).

Modelling choices
-----------------
* The coefficients look nondimensional but are used directly on the
  dimensional states (as MSS does).
* The stern-plane command is saturated at the limit.  Without the lag
  (default) the saturated command is the fin angle.  With
  ``stern_plane_time_constant = T`` the fin angle is a state,
  ``delta' = (sat(delta_c) - delta) / T``, and it is saturated again before
  use.
* Sign convention: positive ``delta_s`` gives a positive (downward) heave
  force (Z_delta > 0) and a nose-down pitch moment (M_delta < 0).
* Ocean currents are not modelled (the model has no relative-velocity
  form); passing a non-zero current raises ``ConfigurationError``.
"""

import math
from types import MappingProxyType

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.vehicles._immutable import Immutable

#: DSRV coefficients (Healey 1992; MSS DSRV.m)
COEFFICIENTS = MappingProxyType({
    "m": 0.036391, "I_y": 0.001925,
    "Z_wdot": -0.031545, "Z_qdot": -0.000130, "M_wdot": -0.000146, "M_qdot": -0.001573,
    "Z_w": -0.043938, "Z_q": -0.017455, "M_w": 0.011175, "M_q": -0.01131,
    "M_theta_U2": -0.156276, "Z_delta": 0.027695, "M_delta": -0.012797,
})
_NO_OUTPUT = np.zeros(0)


class DSRV(Immutable):
    """The DSRV diving model: 5 states (6 with the stern-plane lag), 1 input.

    Parameters
    ----------
    stern_plane_time_constant : float or None, optional
        Time constant of a first-order stern-plane actuator [s]; ``None``
        (default) for an ideal actuator.
    delta_max_deg : float, optional
        Stern-plane limit [deg], default 30.
    U0 : float, optional
        Constant surge speed [m/s], default 4.11.

    Attributes
    ----------
    M : ndarray (2, 2)
        Mass matrix of the (w, q) equations (symmetric part positive-definite).
    """

    name = "DSRV"
    description = ("Deep Submergence Rescue Vehicle, diving model: heave and pitch at a constant "
                   "surge speed of 4.11 m/s, stern-plane input (Healey 1992).")
    provenance = {
        "source": ("A. J. Healey, Dynamics of Marine Vehicles (ME-4823), Naval Postgraduate School, "
                   "1992: DSRV diving model"),
        "table": "coefficients as listed in T. I. Fossen's MSS toolbox DSRV.m",
        "equations": "linear heave-pitch equations with M_theta = -0.156276/U^2; kinematics x', z', theta'",
        "implementation": "T. I. Fossen, MSS toolbox DSRV.m",
    }
    #: the block law (one definition of the dynamics; parameters: :meth:`parameters`)
    law = "rda_core.laws.dsrv:dsrv"
    input_names = ("delta_s_c",)
    input_units = ("rad",)
    output_names = ()
    output_units = ()
    #: the input is a fin command, not a force: no external-force port
    disturbance_port = False
    L = 5.0

    def __init__(self, stern_plane_time_constant=None, delta_max_deg=30.0, U0=4.11):
        if stern_plane_time_constant is not None and not (
                isinstance(stern_plane_time_constant, (int, float))
                and math.isfinite(stern_plane_time_constant) and stern_plane_time_constant > 0):
            raise ConfigurationError("stern_plane_time_constant must be None or > 0 s, "
                                     f"got {stern_plane_time_constant!r}")
        if not (math.isfinite(delta_max_deg) and delta_max_deg > 0):
            raise ConfigurationError(f"delta_max_deg must be > 0, got {delta_max_deg!r}")
        if not (math.isfinite(U0) and U0 > 0):
            raise ConfigurationError(f"U0 must be > 0 m/s, got {U0!r}")
        self.time_constant = None if stern_plane_time_constant is None else float(stern_plane_time_constant)
        self.delta_max = math.radians(delta_max_deg)
        self.U0 = float(U0)
        c = COEFFICIENTS
        self.M = np.array([[c["m"] - c["Z_wdot"], -c["Z_qdot"]],
                           [-c["M_wdot"], c["I_y"] - c["M_qdot"]]])
        self.M.setflags(write=False)
        self.input_limits = np.array([[-self.delta_max, self.delta_max]])
        self.input_limits.setflags(write=False)
        lag = self.time_constant is not None
        self.state_names = ("w", "q", "x", "z", "theta") + (("delta_s",) if lag else ())
        self.state_units = ("m/s", "rad/s", "m", "m", "rad") + (("rad",) if lag else ())
        self.default_atol = (1e-6,) * len(self.state_names)
        self._p = {}
        self._frozen = True

    def __repr__(self):
        lag = "ideal stern plane" if self.time_constant is None else f"stern-plane lag {self.time_constant:g} s"
        return f"<DSRV diving model, U0 = {self.U0:g} m/s, {lag}>"

    def default_state(self):
        """Level flight at the origin: zeros."""
        return np.zeros(len(self.state_names))

    @property
    def default_scenario(self):
        """60 s of level flight at U0 with the stern plane at zero."""
        return {"t_final": 60.0, "inputs": np.zeros(1), "x0": self.default_state(),
                "description": f"level flight at U0 = {self.U0:g} m/s, stern plane at 0"}

    def default_actuators(self):
        """None: the optional stern-plane lag is a state of the model itself."""
        return None

    def derivative(self, t, x, u, current=None):
        """State derivative for the stern-plane command ``u`` (1,) [rad].

        The reference evaluation of the law :func:`rda_core.laws.dsrv.dsrv`.

        Parameters
        ----------
        t : float
            Time [s] (unused).
        x : array_like (5,) or (6,)
        u : array_like (1,)
        current : Current, optional
            Must be None or zero (see the module notes).
        """
        from rda_core.jit import law_function
        p = self._parameters(current)
        n = len(self.state_names)
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float).ravel()
        if x.shape != (n,) or u.shape != (1,):
            raise ConfigurationError(f"{self!r} takes {n} states and 1 command, got shapes {x.shape} and {u.shape}")
        dx = np.empty(n)
        law_function(self.law)(float(t), x, u, x, p, dx, _NO_OUTPUT)
        return dx

    # ------------------------------------------------------------------ block protocol
    def parameters(self, current=None):
        """The law's parameter vector (16,) (layout: :mod:`rda_core.laws.dsrv`), read-only.

        Raises
        ------
        ConfigurationError
            For a non-zero ``current``: the model has no relative-velocity form.
        """
        return self._parameters(current)

    def _parameters(self, current):
        if current is not None and not current.is_zero:
            raise ConfigurationError("the DSRV diving model has no ocean-current input")
        if not self._p:
            from rda_core.laws import dsrv as law
            lag = 0.0 if self.time_constant is None else self.time_constant
            self._p[None] = np.array([COEFFICIENTS[k] for k in law.COEFFICIENT_NAMES]
                                     + [self.U0, self.delta_max, lag], dtype=float)
            self._p[None].setflags(write=False)
        return self._p[None]

__all__ = ["DSRV", "COEFFICIENTS"]
