"""Model-order reduction by balanced truncation (python-control ``balred``, SLICOT)."""

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from rda_core.analysis._common import as_statespace
from rda_core.analysis.structure import stable_part
from rda_core.errors import ConfigurationError


@dataclass(frozen=True)
class Reduction:
    """A balanced truncation.

    Attributes
    ----------
    sys : control.StateSpace  the reduced model
    hankel_singular_values : ndarray  of the stable part, descending
    n_unstable : int  marginal/unstable modes kept unchanged
    error_bound : float  2 * sum of the discarded Hankel singular values
        (H-infinity bound on the error of the stable part)
    """

    sys: ct.StateSpace
    hankel_singular_values: np.ndarray
    n_unstable: int
    error_bound: float


def hankel_singular_values(system):
    """Hankel singular values of the asymptotically stable part (descending)."""
    sys = as_statespace(system)
    part = stable_part(np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C))
    if part is None:
        return np.array([])
    As, Bs, Cs = part
    Wc = solve_continuous_lyapunov(As, -Bs @ Bs.T)
    Wo = solve_continuous_lyapunov(As.T, -Cs.T @ Cs)
    return np.sort(np.sqrt(np.abs(np.linalg.eigvals(Wc @ Wo))))[::-1]


def balanced_reduction(system, order):
    """Balanced truncation to ``order`` states (unstable/marginal modes are kept).

    Parameters
    ----------
    system : StateSpace or Linearization
    order : int
        Total order of the reduced model, at least the number of
        unstable/marginal modes.
    """
    sys = as_statespace(system)
    if not isinstance(order, (int, np.integer)) or isinstance(order, (bool, np.bool_)):
        raise ConfigurationError(f"order must be an integer number of states, got {type(order).__name__} "
                                 f"{order!r:.40}")
    order = int(order)
    hsv = hankel_singular_values(sys)
    n_unstable = sys.nstates - hsv.size
    if not n_unstable <= order <= sys.nstates:
        raise ConfigurationError(
            f"order must be between {n_unstable} (unstable/marginal modes kept) and {sys.nstates}, got {order}")
    reduced = ct.balred(sys, order, method="truncate") if order < sys.nstates else sys
    discarded = hsv[order - n_unstable:]
    return Reduction(sys=reduced, hankel_singular_values=hsv, n_unstable=n_unstable,
                     error_bound=float(2 * discarded.sum()))
