"""Transmission and decoupling zeros (SLICOT via slycot for MIMO systems)."""

from dataclasses import dataclass

import control as ct
import numpy as np

from rda_core import arguments as Arg
from rda_core.analysis._common import as_statespace
from rda_core.analysis.rank import NormalRank, normal_rank, reduced_system
from rda_core.analysis.structure import STAIRCASE_TOL
from rda_core.errors import ConfigurationError


@dataclass(frozen=True)
class Zeros:
    """Zeros of a linear model.

    Attributes
    ----------
    transmission : ndarray
        Finite zeros of the minimal realisation (python-control's ``zeros``,
        which uses SLICOT AB08ND through slycot: square and non-square).
    invariant : ndarray
        Invariant zeros of the model as given.
    decoupling : ndarray
        Invariant zeros that are not transmission zeros: the
        uncontrollable/unobservable modes a non-minimal model hides.
    minimal_order : int
        Order of the minimal realisation.
    rank_deficient : bool
        G(s) has normal rank below min(ny, nu): the system matrix of the full
        model loses rank at every s, so it has no well-defined zeros; the
        zeros above are then those of the reduced model (the inputs that act,
        the independent outputs; :func:`rda_core.analysis.rank.reduced_system`).
    note : str
        What the zeros are (empty for a full-rank model).
    """

    transmission: np.ndarray
    invariant: np.ndarray
    decoupling: np.ndarray
    minimal_order: int
    rank_deficient: bool = False
    note: str = ""


def _remove_matches(values, remove, tol):
    left = list(values)
    for r in remove:
        if not left:
            break
        k = int(np.argmin([abs(v - r) for v in left]))
        if abs(left[k] - r) <= tol * max(1.0, abs(r)):
            left.pop(k)
    return np.array(left, dtype=complex)


def transmission_zeros(system, tol=STAIRCASE_TOL, nrank=None):
    """Transmission zeros (minimal realisation) and decoupling zeros.

    Parameters
    ----------
    system : StateSpace or Linearization
    tol : float
        Relative rank tolerance of the minimal realisation (the staircase
        tolerance of :mod:`rda_core.analysis.structure`, so the minimal order
        agrees with the controllable/observable ranks); 0 <= tol < 1.
    nrank : NormalRank, optional
        Normal rank of G(s) (computed if omitted).

    Returns
    -------
    Zeros
    """
    full_sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol)
    if nrank is None:
        nrank = normal_rank(full_sys)
    elif not isinstance(nrank, NormalRank) or (nrank.n_inputs, nrank.n_outputs) != (full_sys.ninputs,
                                                                                    full_sys.noutputs):
        raise ConfigurationError(f"nrank must be the NormalRank of this system (rda.analysis.normal_rank(system)), "
                                 f"got {type(nrank).__name__}")
    minimal_order = int(ct.minreal(full_sys, tol=tol, verbose=False).nstates) if full_sys.nstates else 0
    sys, note = full_sys, ""
    if not nrank.full:
        sys = reduced_system(full_sys, nrank)
        note = (f"G(s) is rank deficient (normal rank {nrank.rank} < {min(full_sys.noutputs, full_sys.ninputs)}): "
                f"{'; '.join(d.text for d in nrank.input_dependencies + nrank.output_dependencies) or 'dependent'}"
                f". The full model has no well-defined zeros; these are the zeros of the reduced model with "
                f"{sys.ninputs} input and {sys.noutputs} output combinations.")
    invariant = np.sort_complex(np.asarray(sys.zeros(), dtype=complex))
    minimal = ct.minreal(sys, tol=tol, verbose=False) if sys.nstates else sys
    if minimal.nstates == sys.nstates:
        # already minimal: its invariant zeros are its transmission zeros.  The zeros of minreal's
        # transformed copy are not used: its rounding can turn an infinite zero into a huge finite one
        # (measured: -4.6e12 for the RRC ROV II with thrusters, on one CPU and not another)
        transmission = invariant
    elif minimal.nstates:
        transmission = np.sort_complex(np.asarray(minimal.zeros(), dtype=complex))
    else:
        transmission = np.array([], dtype=complex)
    decoupling = np.sort_complex(_remove_matches(invariant, transmission, 1e-4))
    return Zeros(transmission=transmission, invariant=invariant, decoupling=decoupling,
                 minimal_order=minimal_order, rank_deficient=not nrank.full, note=note)
