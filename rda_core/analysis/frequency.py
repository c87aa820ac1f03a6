"""Frequency-domain MIMO measures: singular values, condition number, bandwidth, RGA.

All are evaluated on G(j omega) (not at real s = omega, the original toolbox's
mistake) and singular values are reported as 20 log10(sigma) dB (the toolbox
plotted svd(G G^H), i.e. 40 log10 sigma).  The condition number is that of
G(j omega), not of the state matrix A.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from rda_core.analysis._common import as_statespace, frequency_response, grid
from rda_core.analysis.rank import NormalRank, normal_rank
from rda_core.errors import ConfigurationError

#: Relative tolerance of the bandwidth crossing found by root finding (on log omega).
BANDWIDTH_RTOL = 1e-12


@dataclass(frozen=True)
class SingularValues:
    """sigma_i(G(j omega)) over frequency.

    Attributes
    ----------
    omega : ndarray (n,)  [rad/s]
    sigma : ndarray (n, min(ny, nu))  descending
    """

    omega: np.ndarray
    sigma: np.ndarray

    @property
    def db(self):
        """20 log10 sigma [dB]."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(self.sigma)


def singular_values(system, omega=None):
    """Singular values of G(j omega) on a frequency grid [rad/s].

    ``omega``: finite, non-negative, strictly increasing, at most
    :data:`rda_core.arguments.MAX_FREQUENCIES` points; default around the modes.
    """
    sys = as_statespace(system)
    omega = grid(sys, omega)
    G = frequency_response(sys, omega)
    return SingularValues(omega=omega, sigma=np.linalg.svd(G, compute_uv=False))


def dc_gain(system):
    """G(0) = D - C A^-1 B, or None when A is singular (integrators: infinite DC gain)."""
    sys = as_statespace(system)
    A = np.asarray(sys.A)
    if A.size and np.linalg.matrix_rank(A) < A.shape[0]:
        return None
    return np.asarray(sys.D) - np.asarray(sys.C) @ np.linalg.solve(A, np.asarray(sys.B)) if A.size \
        else np.asarray(sys.D)


@dataclass(frozen=True)
class ConditionNumber:
    """gamma(omega) = sigma_max / sigma_min of G(j omega), and at DC.

    ``dc`` is None when the DC gain is infinite (integrators); then
    ``low_frequency`` (the value at the lowest grid frequency) stands in.
    When G(s) is rank deficient (normal rank below min(ny, nu)) ``gamma`` is
    infinite at every frequency; ``reduced`` then holds sigma_max / sigma_r
    (r = normal rank), the condition number on the reduced input space (the
    orthogonal complement of the input combinations without effect), and
    ``explanation`` says which inputs/outputs are dependent.
    """

    omega: np.ndarray
    gamma: np.ndarray
    dc: float | None
    low_frequency: float
    rank_deficient: bool = False
    reduced: np.ndarray | None = None
    explanation: str = ""


def condition_number(system, omega=None, nrank=None):
    """Condition number of G(j omega) over frequency and at DC.

    Parameters
    ----------
    system : StateSpace or Linearization
    omega : array_like, optional  [rad/s]
    nrank : NormalRank, optional
        From :func:`rda_core.analysis.rank.normal_rank` (computed if omitted).
    """
    sys = as_statespace(system)
    omega = grid(sys, omega)
    nrank = _check_nrank(sys, nrank)
    sv = singular_values(sys, omega)
    G0 = dc_gain(sys)
    if not nrank.full:
        r = max(nrank.rank, 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            reduced = sv.sigma[:, 0] / sv.sigma[:, r - 1] if nrank.rank else np.full(sv.omega.size, np.nan)
        inf = np.full(sv.omega.size, np.inf)
        return ConditionNumber(omega=sv.omega, gamma=inf, dc=None if G0 is None else float("inf"),
                               low_frequency=float("inf"), rank_deficient=True, reduced=reduced,
                               explanation=nrank.explanation)
    with np.errstate(divide="ignore"):
        gamma = sv.sigma[:, 0] / sv.sigma[:, -1]
    dc = None
    if G0 is not None:
        s0 = np.linalg.svd(G0, compute_uv=False)
        dc = float(s0[0] / s0[-1]) if s0[-1] > 0 else float("inf")
    return ConditionNumber(omega=sv.omega, gamma=gamma, dc=dc, low_frequency=float(gamma[0]))


def _check_nrank(sys, nrank):
    """nrank as given (a NormalRank of a system of the same size) or computed."""
    if nrank is None:
        return normal_rank(sys)
    if not isinstance(nrank, NormalRank) or (nrank.n_inputs, nrank.n_outputs) != (sys.ninputs, sys.noutputs):
        raise ConfigurationError(f"nrank must be the NormalRank of this system (rda.analysis.normal_rank(system)), "
                                 f"got {type(nrank).__name__}")
    return nrank


BANDWIDTH_DEFINITIONS = {
    "sigma_min_3db": "lowest frequency at which sigma_min(G(j omega)) falls 3 dB below its "
                     "low-frequency value (for closed loops, whose DC gain is I, below -3 dB)",
    "crossover": "lowest frequency at which sigma_min(G(j omega)) falls below 1 (0 dB): up to "
                 "there every input direction is amplified (for plants with integrators)",
}


@dataclass(frozen=True)
class Bandwidth:
    """A MIMO bandwidth [rad/s] and the definition it follows (None: not reached on the grid).

    ``omega_b`` is the exact crossing (root of sigma(G(j omega)) = level found
    by :func:`scipy.optimize.brentq` between the grid points that bracket it),
    not a grid interpolation.  ``sigma_index`` is the singular value used
    (the last one, sigma_min, unless G(s) is rank deficient: then sigma_r,
    r = normal rank, since sigma_min is 0 at every frequency).
    """

    omega_b: float | None
    definition: str
    kind: str
    level: float | None = None
    sigma_index: int = -1


def _sigma(sys, w, idx):
    return np.linalg.svd(frequency_response(sys, [w])[0], compute_uv=False)[idx]


def bandwidth(system, omega=None, kind=None, nrank=None):
    """MIMO bandwidth from the singular values, the crossing found by root finding.

    Parameters
    ----------
    system : StateSpace or Linearization
    omega : array_like, optional
        Grid used to bracket the first crossing [rad/s].
    kind : {"sigma_min_3db", "crossover"}, optional
        Default: ``"crossover"`` when the DC gain is infinite (integrators),
        else ``"sigma_min_3db"``.  See :data:`BANDWIDTH_DEFINITIONS`.
    nrank : NormalRank, optional

    Returns
    -------
    Bandwidth
    """
    sys = as_statespace(system)
    omega = grid(sys, omega)
    if kind is None:
        kind = "crossover" if dc_gain(sys) is None else "sigma_min_3db"
    if not isinstance(kind, str) or kind not in BANDWIDTH_DEFINITIONS:
        raise ConfigurationError(f"bandwidth kind must be one of {list(BANDWIDTH_DEFINITIONS)}, got {kind!r}")
    nrank = _check_nrank(sys, nrank)
    idx = -1 if nrank.full else max(nrank.rank, 1) - 1
    definition = BANDWIDTH_DEFINITIONS[kind]
    if not nrank.full:
        definition += (f" (G(s) has normal rank {nrank.rank}: sigma_{nrank.rank}, the smallest singular value "
                       "that is not identically 0, is used)")
    sv = singular_values(sys, omega)
    smin = sv.sigma[:, idx]
    if kind == "crossover":
        level = 1.0
        for _ in range(6):  # integrators: extend the grid downwards until sigma_min starts above 0 dB
            if smin[0] >= level:
                break
            if sv.omega[0] <= 0:
                break   # a grid from 0 cannot be extended downwards
            lower = np.logspace(np.log10(sv.omega[0]) - 1, np.log10(sv.omega[0]), 20, endpoint=False)
            ext = singular_values(sys, lower)
            sv = SingularValues(np.concatenate([lower, sv.omega]), np.vstack([ext.sigma, sv.sigma]))
            smin = sv.sigma[:, idx]
    else:
        G0 = dc_gain(sys)
        ref = np.linalg.svd(G0, compute_uv=False)[idx] if G0 is not None else smin[0]
        level = ref / np.sqrt(2.0)
    below = np.nonzero(smin < level)[0]
    if below.size == 0 or below[0] == 0 or not level > 0:
        return Bandwidth(None, definition, kind, level, idx)
    k = below[0]
    hi = np.log(sv.omega[k])
    g = lambda lw: np.log(_sigma(sys, np.exp(lw), idx)) - np.log(level)  # noqa: E731
    if sv.omega[k - 1] > 0:
        lo = np.log(sv.omega[k - 1])
    else:   # the grid starts at omega = 0: bracket from 1e-13 omega_k (the crossing is that low or 0)
        lo = hi - 30.0
        if g(lo) < 0:
            return Bandwidth(float(np.exp(lo)), definition, kind, float(level), idx)
    root = brentq(g, lo, hi, xtol=1e-14, rtol=BANDWIDTH_RTOL, maxiter=200)
    return Bandwidth(float(np.exp(root)), definition, kind, float(level), idx)


def rga(system, omega=None):
    """Relative gain array Lambda = G x (G^+)^T (elementwise) over frequency.

    Returns
    -------
    omega : ndarray (n,)
    Lambda : ndarray (n, ny, nu) complex
        For a square G the rows and columns each sum to 1.

    Raises
    ------
    SingularFrequencyError
        An omega at a pole on the imaginary axis (omega = 0 with integrators).
    """
    sys = as_statespace(system)
    omega = grid(sys, omega)
    G = frequency_response(sys, omega)
    return omega, G * np.transpose(np.linalg.pinv(G, rcond=1e-12), (0, 2, 1))
