"""Line-of-sight guidance (automatic pipeline tracking) for any controller of :mod:`rda_core.control`.

The guidance law (its one definition is :func:`rda_core.laws.guidance.los`,
where the equations and the parameter layout are) reads the vehicle's states
and gives the set point eta_d (6) of a position controller:

* the horizontal and vertical position set point is the path point at the
  along-track progress ``s``, a state that advances at the desired speed and
  waits when it leads the vehicle's projection by more than ``lead / 2``;
* the heading set point is the LOS angle ``chi_p - atan(e / Delta)`` with the
  look-ahead distance Delta (Fossen 2021, section 12.4), and with ILOS
  (``integral > 0``) ``chi_p - atan((e + kappa y_int) / Delta)``, whose
  integral turns the vehicle into a cross current (the crab angle) until the
  cross-track error is zero (Borhaug et al. 2008; Fossen 2021, section 12.4.2);
* optionally (``offset > 0``) the same integral shifts the position set point
  across the path: integral action for a controller that has none.

The guidance is chained before the controller with
:func:`rda_core.jit.chained_law` (:meth:`LineOfSight.guide`), so any
controller follows a path without new wiring.
"""

import math

import numpy as np

from rda_core import arguments as A
from rda_core.control import _base as B
from rda_core.errors import ConfigurationError
from rda_core.guidance.path import Pipeline
from rda_core.laws.guidance import HEADER

LAW = "rda_core.laws.guidance:los"
STATE_NAMES = ("s_los", "yint_los", "zint_los")
STATE_UNITS = ("m", "s", "s")


class LineOfSight:
    """LOS / ILOS path-following guidance on a :class:`~rda_core.guidance.Pipeline`.

    Parameters
    ----------
    pipe : Pipeline
    lookahead : float
        Look-ahead distance Delta [m], > 0.
    speed : float
        Desired speed along the path U [m/s], > 0.
    integral : float
        ILOS gain kappa [m/s] (0: plain LOS).  The integral's time constant is
        about Delta / kappa.
    vertical_integral : float, optional
        Vertical integral gain [m/s] on the depth set point (default: ``integral``).
    offset : float
        Gain [m/s] of the ILOS integral on the position set point across the
        path (0: none).  Give it with a controller without integral action
        (SlidingMode, LQR); a controller with integrators removes the error itself.
    lead : float, optional
        Largest lead of the along-track set point over the vehicle's projection
        [m] (default ``lookahead``).
    window : float, optional
        Half-width [m] of the arc-length window, about the set point, in which
        the law looks for the vehicle's closest point (default
        ``2 (lead + lookahead) + 5``): the projection never jumps to another
        part of a path that comes close to itself.
    band : float, optional
        Integration band b [m] (default ``lookahead / 2``): the integrals run
        fully while the error is within b and stop beyond 2 b (conditional
        integration: no windup while the vehicle is still diving to the pipe).
    approach : float, optional
        Approach distance a [m] (default ``lookahead``): the set point advances
        fully while the vehicle is within a of the path and waits beyond 2 a.
    depth : float, optional
        Keep this constant depth [m] instead of the path's.
    start : float
        Initial along-track progress [m].

    Notes
    -----
    Plain LOS (``integral=0``) in a cross current: on the path it points the
    bow along it, so the current must be held by sway thrust alone.  When
    that is too weak (RRC ROV II in 0.2 m/s: 236 N of sway drag, 109.7 N of
    sway thrust) the bow must turn at least ``beta_min = atan2(V_c, U) -
    asin(v_lim / |(U, V_c)|)`` into the flow (``v_lim`` the sway speed whose
    drag the sway thrust balances), and plain LOS turns it only through
    ``atan(e / Delta)``: the vehicle stays at least ``Delta tan(beta_min)``
    off the path whatever the controller (0.98 m for the README's example).
    ILOS's integral gives the crab angle at ``e = 0``: use ``integral > 0``
    in currents.
    """

    def __init__(self, pipe, lookahead=3.0, speed=0.3, integral=0.0, vertical_integral=None, offset=0.0,
                 lead=None, window=None, band=None, approach=None, depth=None, start=0.0):
        if not isinstance(pipe, Pipeline):
            raise ConfigurationError(f"LineOfSight needs a rda.guidance.Pipeline, got {type(pipe).__name__}")
        self.pipe = pipe
        self.lookahead = A.real("lookahead", lookahead, low=0.0, low_open=True, high=1e4, unit="m")
        self.speed = A.real("speed", speed, low=0.0, low_open=True, high=20.0, unit="m/s")
        self.integral = A.real("integral", integral, low=0.0, high=1e3, unit="m/s")
        self.vertical_integral = self.integral if vertical_integral is None else \
            A.real("vertical_integral", vertical_integral, low=0.0, high=1e3, unit="m/s")
        self.offset = A.real("offset", offset, low=0.0, high=1e3, unit="m/s")
        self.lead = self.lookahead if lead is None else A.real("lead", lead, low=0.0, low_open=True, high=1e4,
                                                                unit="m")
        self.window = 2 * (self.lead + self.lookahead) + 5.0 if window is None else \
            A.real("window", window, low=0.0, low_open=True, high=1e7, unit="m")
        self.band = self.lookahead / 2 if band is None else A.real("band", band, low=0.0, low_open=True, high=1e4,
                                                                   unit="m")
        self.approach = self.lookahead if approach is None else \
            A.real("approach", approach, low=0.0, low_open=True, high=1e7, unit="m")
        self.depth = None if depth is None else A.real("depth", depth, low=-1e4, high=1e5, unit="m")
        self.start = A.real("start", start, low=0.0, high=pipe.length, unit="m")

    def __repr__(self):
        kind = "ILOS" if self.integral > 0 else "LOS"
        return (f"<LineOfSight {kind} on {self.pipe!r}: Delta = {self.lookahead:g} m, U = {self.speed:g} m/s, "
                f"kappa = {self.integral:g} m/s>")

    # ------------------------------------------------------------------ the law's parameters
    def parameters(self):
        """The law's parameter vector (layout in :mod:`rda_core.laws.guidance`)."""
        ds, xyz, chi, tz = self.pipe.table()
        n = len(chi)
        head = np.zeros(HEADER)
        head[:14] = [n, ds, self.pipe.length, self.speed, self.lookahead, self.integral, self.vertical_integral,
                     self.lead, self.window, 0.0 if self.depth is None else 1.0,
                     0.0 if self.depth is None else self.depth, self.offset, self.band, self.approach]
        return np.concatenate([head, xyz[:, 0], xyz[:, 1], xyz[:, 2], chi, tz])

    def initial_state(self):
        return np.array([self.start, 0.0, 0.0])

    # ------------------------------------------------------------------ composition
    def guide(self, controller):
        """The controller fed by this guidance: a controller-like object for ``rda.simulate(controller=...)``."""
        if not hasattr(controller, "bind"):
            raise ConfigurationError(f"guide() needs a controller of rda.control, got {type(controller).__name__}")
        return GuidedController(self, controller)

    def setpoints(self, res):
        """The set points eta_d (n, 6) [m, rad] the guidance gave along a result (from its states)."""
        from rda_core import jit
        names = list(res.state_names)
        if STATE_NAMES[0] not in names:
            raise ConfigurationError("the result has no guidance states (s_los, ...): was it run with guide()?")
        i = names.index(STATE_NAMES[0])
        law = jit.law_function(LAW)
        p = self.parameters()
        X = np.ascontiguousarray(res.x, dtype=float)
        U = np.ascontiguousarray(res.inputs, dtype=float)
        out = np.empty((len(res.t), 6))
        dx = np.empty(3)
        for k in range(len(res.t)):
            law(float(res.t[k]), X[k, i:i + 3].copy(), U[k, :6].copy(), X[k, :12].copy(), p, dx, out[k])
        return out


class IntegralLineOfSight(LineOfSight):
    """ILOS: :class:`LineOfSight` with the integral on by default (``integral = 0.5 m/s``)."""

    def __init__(self, pipe, lookahead=3.0, speed=0.3, integral=0.5, **options):
        super().__init__(pipe, lookahead=lookahead, speed=speed, integral=integral, **options)


class GuidedBound(B.BoundController):
    """The bound guidance + controller pair (a block of the plant); its states start at the guidance's."""

    def __init__(self, guided, law, parameters, names, units, n_commands, atol, x0):
        super().__init__(guided, law, parameters, names, units, n_commands)
        self.default_atol = tuple(atol)
        self._x0 = np.asarray(x0, dtype=float)

    def initial_state(self):
        return self._x0.copy()


class GuidedController:
    """A controller fed by guidance: ``bind`` chains the guidance law before the controller's law.

    Made by :meth:`LineOfSight.guide`.  The plant's set point becomes an offset
    added to the guidance's eta_d (zero by default).
    """

    def __init__(self, guidance, controller):
        self.guidance = guidance
        self.controller = controller
        self.GAINS = getattr(controller, "GAINS", ())

    def __repr__(self):
        return f"<GuidedController {self.guidance!r} -> {self.controller!r}>"

    def applies_to(self, vehicle):
        return self.controller.applies_to(vehicle)

    def bind(self, vehicle, actuators=None):
        from rda_core import jit
        B.require_matrix_vehicle(vehicle, "guidance")
        inner = self.controller.bind(vehicle, actuators)
        pg = self.guidance.parameters()
        law = jit.chained_law(LAW, len(STATE_NAMES), 6, inner.law)
        atol = (1e-6,) * len(STATE_NAMES) + tuple(getattr(inner, "default_atol", (1e-6,) * len(inner.state_names)))
        x0 = np.concatenate([self.guidance.initial_state(), inner.initial_state()])
        return GuidedBound(self, law, jit.chained_parameters(pg, inner.parameters()),
                           STATE_NAMES + tuple(inner.state_names), STATE_UNITS + tuple(inner.state_units),
                           len(inner.output_names), atol, x0)


def default_speed_limit(vehicle):
    """Largest steady surge speed [m/s] of a matrix vehicle at half its surge thrust authority."""
    auth = B.SaturatingAllocation(vehicle, vehicle.default_actuators()).dof_authority()[0]
    dl, dq = float(vehicle.D_lin[0, 0]), float(vehicle.D_quad[0])
    half = 0.5 * auth
    return (-dl + math.sqrt(dl * dl + 4 * dq * half)) / (2 * dq) if dq > 0 else half / dl


__all__ = ["LineOfSight", "IntegralLineOfSight", "GuidedController", "STATE_NAMES"]
