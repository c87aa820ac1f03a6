"""Diagonal dominance: Gershgorin bands on the Nyquist array, and the toolbox's
nonlinear coupling discs of -M^-1 (C(nu) + D(nu)).

Gershgorin (Rosenbrock) bands: at each omega a disc centred at g_ii(j omega)
with radius the sum of |g_ij(j omega)| over j != i (row discs) or over the
column (column discs); the band is the union along the Nyquist locus.  For a
loop transfer Q = G K, bands that all exclude -1 make I + Q diagonally dominant
and closed-loop stability follows from the bands' encirclements of -1.
Dominance of a plant G itself is judged by radius / |g_ii| < 1 (bands that
exclude the origin).

Verdicts use the ratio with a stated tolerance, :data:`DOMINANCE_TOL`: a loop is
*dominant* when its worst ratio is below ``1 - DOMINANCE_TOL``, *not dominant*
above ``1 + DOMINANCE_TOL`` and *on the boundary* in between (a disc that
passes through the origin, e.g. when an inclined thruster moves two DOFs
equally and the ratio is 1 up to round-off), so round-off never decides.
"""

from dataclasses import dataclass

import numpy as np

from rda_core import arguments as Arg
from rda_core.analysis._common import as_statespace, frequency_response, grid
from rda_core.errors import ConfigurationError

#: Most speeds of a coupling-disc sweep (each evaluates C(nu) and D(nu) once).
MAX_SPEEDS = 10_000
#: Largest |speed| of a coupling-disc sweep [m/s, rad/s]: no vehicle moves this fast.
MAX_SPEED = 100.0

#: Relative tolerance on the dominance ratio radius / |g_ii| (and on |g_ii + 1| vs the radius).
DOMINANCE_TOL = 1e-9
VERDICTS = ("dominant", "on the boundary", "not dominant")


def verdict(ratio, tol=DOMINANCE_TOL):
    """"dominant", "on the boundary" or "not dominant" for a worst ratio radius / |g_ii|."""
    if ratio < 1 - tol:
        return "dominant"
    if ratio <= 1 + tol:
        return "on the boundary"
    return "not dominant"


@dataclass(frozen=True)
class GershgorinBand:
    """One diagonal loop's band.

    Attributes
    ----------
    loop : str  "output <- input"
    centres : ndarray (n,) complex  g_ii(j omega)
    row_radius, column_radius : ndarray (n,)
    row_dominant, column_dominant : bool  radius / |g_ii| < 1 - DOMINANCE_TOL at every omega
    excludes_minus_one : bool  |g_ii + 1| > (1 + DOMINANCE_TOL) min(row, column radius) at every omega
    worst_ratio : float  max over omega of min(row, col radius) / |g_ii|
    worst_row_ratio, worst_column_ratio : float
    row_verdict, column_verdict, verdict : str  "dominant", "on the boundary" or "not dominant"
        (``verdict`` for the smaller of the two discs, as ``worst_ratio``)
    tol : float  DOMINANCE_TOL used
    """

    loop: str
    centres: np.ndarray
    row_radius: np.ndarray
    column_radius: np.ndarray
    row_dominant: bool
    column_dominant: bool
    excludes_minus_one: bool
    worst_ratio: float
    worst_row_ratio: float = float("nan")
    worst_column_ratio: float = float("nan")
    row_verdict: str = ""
    column_verdict: str = ""
    verdict: str = ""
    tol: float = DOMINANCE_TOL


def gershgorin_bands(system, omega=None, tol=DOMINANCE_TOL):
    """Row and column Gershgorin bands of a square system's Nyquist array.

    Parameters
    ----------
    system : StateSpace or Linearization (square)
    omega : array_like, optional  [rad/s]
    tol : float
        Relative tolerance of the dominance verdicts (:data:`DOMINANCE_TOL`),
        0 <= tol < 1.

    Returns
    -------
    omega : ndarray
    bands : list of GershgorinBand
    """
    sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol)
    if sys.ninputs != sys.noutputs:
        raise ConfigurationError(f"Gershgorin bands need a square system, got {sys.noutputs} x {sys.ninputs}")
    omega = grid(sys, omega)
    G = frequency_response(sys, omega)
    mag = np.abs(G)
    diag = np.einsum("kii->ki", G)
    dmag = np.abs(diag)
    row = mag.sum(axis=2) - dmag
    col = mag.sum(axis=1) - dmag
    bands = []
    for i in range(G.shape[1]):
        radius = np.minimum(row[:, i], col[:, i])
        with np.errstate(divide="ignore", invalid="ignore"):
            zero = dmag[:, i] == 0
            rr = np.where(zero, np.where(row[:, i] > 0, np.inf, 1.0), row[:, i] / dmag[:, i])
            cr = np.where(zero, np.where(col[:, i] > 0, np.inf, 1.0), col[:, i] / dmag[:, i])
        ratio = np.minimum(rr, cr)
        wr, wc, w = float(np.max(rr)), float(np.max(cr)), float(np.max(ratio))
        bands.append(GershgorinBand(
            loop=f"{sys.output_labels[i]} <- {sys.input_labels[i]}", centres=diag[:, i],
            row_radius=row[:, i], column_radius=col[:, i],
            row_dominant=verdict(wr, tol) == "dominant", column_dominant=verdict(wc, tol) == "dominant",
            excludes_minus_one=bool(np.all(np.abs(diag[:, i] + 1) > (1 + tol) * radius)),
            worst_ratio=w, worst_row_ratio=wr, worst_column_ratio=wc, row_verdict=verdict(wr, tol),
            column_verdict=verdict(wc, tol), verdict=verdict(w, tol), tol=tol))
    return omega, bands


@dataclass(frozen=True)
class CouplingDiscs:
    """The toolbox's nonlinear coupling measure over a velocity range.

    Attributes
    ----------
    speeds : ndarray (n,)  scale s of nu = s * direction
    centres : ndarray (n, 6)  diagonal of A(nu) = -M^-1 (C(nu) + D(nu)) [1/s]
    radii : ndarray (n, 6)  row sums of |off-diagonal| entries [1/s]
    direction : ndarray (6,)
    """

    speeds: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    direction: np.ndarray

    @property
    def dominant(self):
        """(6,) bool: radius < |centre| at every speed, per DOF row."""
        return np.all(self.radii < np.abs(self.centres), axis=0)


def coupling_discs(vehicle, speeds=None, direction=None):
    """Discs of -M^-1 (C(nu) + D(nu)) along nu = s * direction.

    Parameters
    ----------
    vehicle : MatrixVehicle (needs ``M``, ``C(nu)``, ``D(nu)``)
    speeds : array_like, optional
        Default 0.01 to 0.2 in 20 steps (the toolbox's range) [m/s, rad/s];
        1 .. :data:`MAX_SPEEDS` finite numbers within +-:data:`MAX_SPEED`.
    direction : array_like (6,), optional
        Default (1, 1, 1, 1, 1, 1); finite, not all zero, |entries| <= 1e3.
    """
    if not all(hasattr(vehicle, a) for a in ("M", "C", "D")):
        raise ConfigurationError(f"coupling discs need a matrix vehicle (M, C, D); got {type(vehicle).__name__}")
    if speeds is None:
        speeds = np.linspace(0.01, 0.2, 20)
    else:
        speeds = Arg.vector("speeds", speeds, MAX_SPEEDS, bound=MAX_SPEED, unit="m/s or rad/s", what="speeds")
    if direction is None:
        direction = np.ones(6)
    else:
        direction = Arg.array("direction", direction, shape=(6,), bound=1e3)
        if not direction.any():
            raise ConfigurationError("direction must not be all zero: it is the body velocity direction "
                                     "(u, v, w, p, q, r) the speeds scale")
    Minv = np.linalg.inv(vehicle.M)
    centres, radii = [], []
    for s in speeds:
        nu = s * direction
        A = -Minv @ (vehicle.C(nu) + vehicle.D(nu))
        d = np.diag(A)
        centres.append(d)
        radii.append(np.abs(A).sum(axis=1) - np.abs(d))
    return CouplingDiscs(speeds=speeds, centres=np.array(centres), radii=np.array(radii), direction=direction)
