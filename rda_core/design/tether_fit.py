"""Tether offset sweeps, polynomial fits of force vs offset, and the fitted disturbance.

The original toolbox swept the vehicle's horizontal offset from the top end,
solved the catenary at each offset and fitted a polynomial to the force
("basic fitting").  :func:`tether_sweep` does the sweep (slack or failed
points are flagged, not solved into nonsense), :func:`fit_polynomial` the
least-squares fit with :class:`numpy.polynomial.Polynomial`, and
:class:`FittedTetherForce` turns two fits (horizontal and vertical force) into
a disturbance ``tau = force(eta)`` for simulation.

Simulation hook (to come): a plant will accept a callable ``tau_d(eta)``
returning the 6-vector body-frame disturbance; :class:`FittedTetherForce` has
exactly that signature, so ``FittedTetherForce(...)(eta)`` can be added to
the thruster force at each right-hand-side evaluation.
"""

from dataclasses import dataclass

import numpy as np

from rda_core.design import _checks
from rda_core.design.tether import TetherSlackError, TetherSolveError, tether_force
from rda_core.errors import DesignError, SimulationCancelled
from rda_core.kinematics import Rzyx

#: Most offsets in one sweep (each is a boundary-value solve).
MAX_SWEEP_POINTS = 500


@dataclass(frozen=True)
class TetherSweep:
    """Result of :func:`tether_sweep` (NED forces on the vehicle, offset along the bearing).

    Attributes
    ----------
    offsets : ndarray (n,)  [m]
    horizontal : ndarray (n,)  force component along the offset direction [N]
        (negative: pulls the vehicle back towards the top); NaN where not solved
    cross : ndarray (n,)  horizontal component across the offset direction [N]
    vertical : ndarray (n,)  NED z force [N] (negative: pulls up)
    status : tuple of str  "ok", "slack" or "failed" per offset
    messages : tuple of str
    """

    offsets: np.ndarray
    horizontal: np.ndarray
    cross: np.ndarray
    vertical: np.ndarray
    status: tuple
    messages: tuple

    @property
    def ok(self):
        """Boolean mask of solved offsets."""
        return np.array([s == "ok" for s in self.status], dtype=bool)


def tether_sweep(tether, offsets, depth, bearing=0.0, current=(0.0, 0.0), progress=None, cancel=None,
                 **options):
    """Solve the tether at each horizontal offset.

    Parameters
    ----------
    tether : Tether
    offsets : array_like (n,)  horizontal offsets [m]
    depth : float  depth of the vehicle end below the top [m]
    bearing : float  direction of the offsets from north [rad]
    current : (float, float)  (speed [m/s], direction [rad])
    progress : callable or None  called with the fraction done after each offset
    cancel : object with ``is_set()`` or None  stops the sweep (SimulationCancelled)
    **options
        Passed to :func:`rda_core.design.tether.solve_tether`.

    Returns
    -------
    TetherSweep
    """
    if isinstance(offsets, np.ndarray):
        offsets = offsets.tolist()
    if not isinstance(offsets, (list, tuple)) or not offsets or len(offsets) > MAX_SWEEP_POINTS:
        raise DesignError("tether.offsets", f"must be a non-empty list of at most {MAX_SWEEP_POINTS} finite "
                                            "offsets >= 0 [m]")
    offsets = np.array(_checks.numbers("tether.offsets", offsets, len(offsets), what="offsets [m]",
                                       nonnegative=True, high=1e5, unit="m"))
    bearing = _checks.number("tether.bearing", bearing, high=1e3, unit="rad")
    u = np.array([np.cos(bearing), np.sin(bearing), 0.0])
    c = np.array([-np.sin(bearing), np.cos(bearing), 0.0])
    out = np.full((3, offsets.size), np.nan)
    status, messages = [], []
    for i, x in enumerate(offsets):
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"tether sweep cancelled after {i} of {offsets.size} offsets")
        if progress is not None:
            progress(i / offsets.size)
        try:
            _, sol = tether_force(tether, x, depth, bearing, current, **options)
        except TetherSlackError as exc:
            status.append("slack")
            messages.append(str(exc))
            continue
        except TetherSolveError as exc:
            status.append("failed")
            messages.append(str(exc))
            continue
        out[:, i] = sol.force @ u, sol.force @ c, sol.force[2]
        status.append("ok")
        messages.append("")
    return TetherSweep(offsets=offsets, horizontal=out[0], cross=out[1], vertical=out[2],
                       status=tuple(status), messages=tuple(messages))


@dataclass(frozen=True)
class PolynomialFit:
    """A least-squares polynomial y(x) (ascending coefficients in x itself).

    Attributes
    ----------
    coefficients : ndarray (degree + 1,)  c0, c1, ... [units of y / x^k]
    r2 : float  coefficient of determination
    residuals : ndarray (n,)  y - fit at the data points
    x, y : ndarray (n,)  the data fitted
    """

    coefficients: np.ndarray
    r2: float
    residuals: np.ndarray
    x: np.ndarray
    y: np.ndarray

    @property
    def degree(self):
        """Polynomial degree."""
        return len(self.coefficients) - 1

    def __call__(self, x):
        """Evaluate the fit at x."""
        return np.polynomial.polynomial.polyval(x, self.coefficients)

    def equation(self, y="F", x="x", digits=4, latex=False):
        """The fitted equation as text, e.g. ``F = 1.2 + 3.4 x - 0.5 x^2``.

        Parameters
        ----------
        y, x : str  symbols
        digits : int  significant digits
        latex : bool  LaTeX (``\\times 10^{k}`` exponents, ``x^{2}``)
        """
        terms = []
        for k, c in enumerate(self.coefficients):
            mag = f"{abs(c):.{digits}g}"
            if latex and "e" in mag:
                mant, exp = mag.split("e")
                mag = f"{mant} \\times 10^{{{int(exp)}}}"
            power = "" if k == 0 else (f" {x}" if k == 1 else (f" {x}^{{{k}}}" if latex else f" {x}^{k}"))
            sign = "-" if c < 0 else "+"
            terms.append((sign, mag + power))
        text = ("-" if terms[0][0] == "-" else "") + terms[0][1]
        for sign, term in terms[1:]:
            text += f" {sign} {term}"
        return f"{y} = {text}"


def _points(field, values):
    """1-D float array of real numbers (NaN allowed: a missing point); strings and booleans refused."""
    if isinstance(values, np.ndarray) and values.dtype.kind in "iuf":
        return values.astype(float)
    if isinstance(values, np.ndarray):
        values = values.tolist()
    if not isinstance(values, (list, tuple)) or any(not _checks.is_real(v) for v in values):
        raise DesignError(field, "must be a list of numbers (NaN marks a missing point; strings and true/false "
                                 "are not numbers)")
    return np.array(values, dtype=float)


def fit_polynomial(x, y, degree):
    """Least-squares polynomial fit (numpy.polynomial) ignoring NaN points.

    Parameters
    ----------
    x, y : array_like (n,)
    degree : int  0 <= degree < number of valid points

    Returns
    -------
    PolynomialFit
    """
    x, y = _points("fit.x", x), _points("fit.y", y)
    if x.shape != y.shape or x.ndim != 1:
        raise DesignError("fit.y", f"x and y must be 1-D and of the same length, got {x.shape} and {y.shape}")
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if isinstance(degree, (bool, np.bool_)) or not isinstance(degree, (int, np.integer)) or not 0 <= degree <= 20:
        raise DesignError("fit.degree", f"must be an integer 0 .. 20, got {degree!r}")
    if x.size <= degree:
        raise DesignError("fit.degree", f"degree {degree} needs more than {degree} valid points, got {x.size}")
    poly = np.polynomial.Polynomial.fit(x, y, degree).convert()
    coef = np.zeros(degree + 1)
    coef[:poly.coef.size] = poly.coef
    res = y - np.polynomial.polynomial.polyval(x, coef)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(res @ res) / ss_tot if ss_tot > 0 else 1.0
    return PolynomialFit(coefficients=coef, r2=r2, residuals=res, x=x, y=y)


@dataclass(frozen=True)
class FittedTetherForce:
    """Tether disturbance from fitted force-vs-offset polynomials: ``tau = self(eta)``.

    The horizontal force magnitude ``horizontal(d)`` acts along the
    horizontal line from the top end to the vehicle (negative values pull back
    towards the top), the vertical NED force is ``vertical(d)``, with ``d`` the
    vehicle's horizontal distance from the top.  The depth dependence is not
    modelled: the fits hold near the sweep's depth.  Offsets outside the
    fitted range are clipped to it (polynomials extrapolate badly).

    Parameters
    ----------
    horizontal, vertical : PolynomialFit
    top : array_like (3,)  NED position of the top end [m]
    attachment : array_like (3,)  attachment point in the body frame [m]
    """

    horizontal: PolynomialFit
    vertical: PolynomialFit
    top: tuple = (0.0, 0.0, 0.0)
    attachment: tuple = (0.0, 0.0, 0.0)

    def disturbance(self, t, eta, nu):
        """The same force in the signature of ``rda.simulate(..., disturbance=...)``."""
        return self(eta)

    def __call__(self, eta):
        """Body-frame tether load.

        Parameters
        ----------
        eta : array_like (6,)  [x, y, z, phi, theta, psi] (NED, rad)

        Returns
        -------
        ndarray (6,)  [X, Y, Z, K, M, N] in N, N m about the body origin
        """
        eta = np.asarray(eta, dtype=float)
        R = Rzyx(*eta[3:6])
        a = np.asarray(self.attachment, dtype=float)
        rel = eta[:3] + R @ a - np.asarray(self.top, dtype=float)
        d = float(np.hypot(rel[0], rel[1]))
        lo, hi = self.horizontal.x.min(), self.horizontal.x.max()
        dc = min(max(d, lo), hi)
        u = rel[:2] / d if d > 1e-12 else np.zeros(2)
        fh, fz = float(self.horizontal(dc)), float(self.vertical(dc))
        f_b = R.T @ np.array([fh * u[0], fh * u[1], fz])
        return np.concatenate([f_b, np.cross(a, f_b)])
