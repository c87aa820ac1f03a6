"""Thrusters with a polynomial thrust curve followed by linear force dynamics.

Model, per thruster (e.g. the BlueROV2's T200, von Benzon et al. 2022)::

    F_s = P(sat(V))                  static curve, P a polynomial in the command V
    F   = G(s) F_s                   G(s) = num(s) / den(s), unity DC gain

``V`` is the normalised command (BlueROV2: [-1, 1]), saturated at the
command limits; ``F`` [N] is the thrust the vehicle receives.  The transfer
function is realised in observer canonical form, so the first state of each
thruster *is* its thrust ``F`` [N] (for strictly proper G) and the others
are internal states (units N/s, N/s^2, ...)::

    x1' = -a_{n-1} x1 + x2 + b_{n-1} F_s
    x2' = -a_{n-2} x1 + x3 + b_{n-2} F_s
    ...
    xn' = -a_0 x1 + b_0 F_s,          F = x1 + d F_s

with ``den = s^n + a_{n-1} s^{n-1} + ... + a_0`` (normalised) and ``d`` the
direct feedthrough of a biproper G.  Without dynamics (``num = den = [1]``)
the block is static and has no states.

The block follows the actuator protocol of :mod:`rda_core.model` (like
:class:`~rda_core.thrusters.lag.FirstOrderThrusters`).
"""

import numpy as np
from numpy.polynomial import Polynomial

from rda_core.errors import ConfigurationError
from rda_core.names import short_names


class PolynomialThrusters:
    """n identical thrusters: polynomial thrust curve, then unity-gain LTI dynamics.

    Parameters
    ----------
    names : sequence of str
        One name per thruster.
    thrust_curve : sequence of float
        Polynomial coefficients of F_s(V), ascending powers ``[c0, c1, ...]``
        [N per unit command^k].
    num, den : sequence of float, optional
        Numerator and denominator of G(s), descending powers of s (as
        :mod:`scipy.signal`); ``deg num <= deg den``; G(0) must be 1 and
        den stable.  Default ``[1], [1]``: no dynamics.
    command_limits : array_like (n, 2) or (2,), optional
        [lower, upper] command per thruster, default [-1, 1].

    Attributes
    ----------
    order : int
        States per thruster (degree of den).
    """

    def __init__(self, names, thrust_curve, num=(1.0,), den=(1.0,), command_limits=(-1.0, 1.0)):
        self.names = tuple(names)
        n = len(self.names)
        if n == 0:
            raise ConfigurationError("at least one thruster is needed")
        coef = np.asarray(thrust_curve, dtype=float)
        if coef.ndim != 1 or coef.size == 0 or not np.all(np.isfinite(coef)):
            raise ConfigurationError("thrust_curve must be a non-empty list of finite coefficients")
        self.curve = Polynomial(coef)
        self.coefficients = tuple(coef.tolist())
        limits = np.array(command_limits, dtype=float)
        if limits.shape == (2,):
            limits = np.tile(limits, (n, 1))
        if limits.shape != (n, 2) or np.any(limits[:, 0] >= limits[:, 1]):
            raise ConfigurationError(f"command_limits must be (2,) or ({n}, 2) with lower < upper")
        self.input_limits = limits
        self._A, self._b, self._d = _observer_form(num, den)
        self.num = tuple(float(v) for v in num)
        self.den = tuple(float(v) for v in den)
        self.order = k = self._A.shape[0]
        short = short_names(self.names)
        self.input_names = tuple(f"V_{s}" for s in short)
        self.input_units = ("-",) * n
        self.output_names = tuple(f"F_{s}" for s in short)
        state_names, state_units, atol = [], [], []
        # steady-state size of each internal state per newton of thrust, for tolerances
        x_ss = np.linalg.solve(self._A, -self._b) if k else np.zeros(0)
        for s in short:
            for j in range(k):
                state_names.append(f"F_{s}" if j == 0 else f"F_{s}_x{j + 1}")
                state_units.append("N" if j == 0 else f"N/s^{j}" if j > 1 else "N/s")
                atol.append(1e-4 * max(1.0, abs(float(x_ss[j]))))
        self.state_names = tuple(state_names)
        self.state_units = tuple(state_units)
        self.default_atol = tuple(atol)

    @classmethod
    def for_vehicle(cls, vehicle):
        """The polynomial thrusters declared in a matrix vehicle's file."""
        p = vehicle.params
        spec = p.thruster_model
        return cls(p.thruster_names, spec["thrust_curve"], spec["dynamics_num"], spec["dynamics_den"],
                   spec["command_limits"])

    def force_space(self, limits):
        """The same dynamics behind a unit thrust curve and force limits [N]: commands are thrust demands."""
        return PolynomialThrusters(self.names, [0.0, 1.0], self.num, self.den, limits)

    def __repr__(self):
        return f"<PolynomialThrusters: {len(self.names)} thrusters, {self.order} states each>"

    # ------------------------------------------------------------------ static map
    def static_force(self, cmd):
        """Steady thrust F_s(sat(V)) [N] for commands ``cmd`` (array in, array out)."""
        return self.curve(self.saturate(np.asarray(cmd, dtype=float)))

    def saturate(self, cmd):
        """Commands clipped to the limits."""
        return np.clip(cmd, self.input_limits[:, 0], self.input_limits[:, 1])

    def monotone_range(self, i=0):
        """Command interval [V_lo, V_hi] around 0 on which thruster i's curve is monotone."""
        lo, hi = self.input_limits[i]
        roots = self.curve.deriv().roots()
        real = np.sort(roots[np.abs(roots.imag) < 1e-12].real)
        below = real[real < 0.0]
        above = real[real > 0.0]
        return (max(lo, below[-1]) if below.size else lo, min(hi, above[0]) if above.size else hi)

    def command_for_force(self, force):
        """Commands giving the steady thrusts ``force`` [N] (inverse of the curve).

        The inverse is taken on the monotone branch through V = 0
        (:meth:`monotone_range`), found with :func:`scipy.optimize.brentq`.

        Parameters
        ----------
        force : float or array_like (n,)
            Thrust per thruster [N]; a scalar (or any other length) is
            inverted on thruster 1's curve and limits.

        Returns
        -------
        ndarray
            Commands [-], same length as ``force``.

        Raises
        ------
        ValueError
            A force outside the range the branch reaches.
        """
        force = np.atleast_1d(np.asarray(force, dtype=float))
        out = np.empty_like(force)
        for i, f in enumerate(force):
            lo, hi = self.monotone_range(i if len(force) == len(self.names) else 0)
            f_lo, f_hi = sorted((float(self.curve(lo)), float(self.curve(hi))))
            if not (f_lo - 1e-12 <= f <= f_hi + 1e-12):
                raise ConfigurationError(f"thrust {f:g} N is outside the curve's range [{f_lo:.4g}, {f_hi:.4g}] N")
            f = min(max(f, f_lo), f_hi)
            g = lambda v, f=f: float(self.curve(v)) - f  # noqa: E731
            exact = [v for v in (0.0, lo, hi) if lo <= v <= hi and g(v) == 0.0]
            from scipy.optimize import brentq  # deferred: scipy.optimize costs ~0.3 s to import
            out[i] = exact[0] if exact else brentq(g, lo, hi, xtol=1e-14)
        return out

    # ------------------------------------------------------------------ protocol
    def initial_state(self):
        """At rest: zeros (n * order,)."""
        return np.zeros(len(self.state_names))

    def steady_state(self, cmd):
        """Block state at equilibrium for constant commands ``cmd`` (n * order,)."""
        fs = self.static_force(cmd)
        if not self.order:
            return np.zeros(0)
        x_ss = np.linalg.solve(self._A, -self._b)
        return np.concatenate([x_ss * f for f in fs])

    #: the law of :mod:`rda_core.laws.thrusters`
    law = "rda_core.laws.thrusters:polynomial"

    @property
    def output_units(self):
        return ("N",) * len(self.names)

    def parameters(self):
        """``[n, k, m, c (m), lo (n), hi (n), A (k x k), b (k), d]``.

        See :func:`rda_core.laws.thrusters.polynomial`.
        """
        n, k = len(self.names), self.order
        return np.concatenate([[n, k, len(self.coefficients)], self.coefficients, self.input_limits[:, 0],
                               self.input_limits[:, 1], self._A.ravel(), self._b, [self._d]])


def _observer_form(num, den):
    """Observer canonical (A, b, d) of G = num/den; y = x1 + d u."""
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    if den.size == 0 or num.size == 0:
        raise ConfigurationError("transfer-function numerator and denominator must be non-zero")
    if num.size > den.size:
        raise ConfigurationError("the thruster transfer function must be proper (deg num <= deg den)")
    num, den = num / den[0], den / den[0]
    if den[-1] == 0 or abs(num[-1] / den[-1] - 1.0) > 1e-9:
        raise ConfigurationError(f"the thruster dynamics must have unity DC gain, G(0) = "
                         f"{num[-1] / den[-1] if den[-1] else float('inf'):.6g}")
    k = den.size - 1
    if k and np.any(np.roots(den).real >= 0):
        raise ConfigurationError("the thruster dynamics must be stable (den roots in the left half-plane)")
    num = np.concatenate([np.zeros(den.size - num.size), num])
    d = num[0]
    bb = num[1:] - d * den[1:]          # strictly proper remainder
    A = np.zeros((k, k))
    if k:
        A[:, 0] = -den[1:]
        A[:-1, 1:] = np.eye(k - 1)
    return A, bb, d


__all__ = ["PolynomialThrusters"]
