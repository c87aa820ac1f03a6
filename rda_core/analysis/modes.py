"""Open-loop stability: poles, damping, natural frequency and mode shapes."""

from dataclasses import dataclass

import numpy as np

from rda_core import arguments as Arg
from rda_core.analysis._common import as_statespace, dominant_states

#: |Re(lambda)| below this (1/s) counts as marginal (integrators, undamped oscillators)
MARGINAL_TOL = 1e-8


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of A.

    Attributes
    ----------
    pole : complex  [1/s]
    wn : float  natural frequency |pole| [rad/s]
    zeta : float  damping ratio -Re(pole)/|pole| (1 for a pole at 0 by convention... see note)
    states : tuple of str  states the eigenvector moves (>= 10 % of its largest entry)
    marginal : bool  |Re(pole)| < MARGINAL_TOL (integrator or undamped)
    stable : bool  Re(pole) < -MARGINAL_TOL
    """

    pole: complex
    wn: float
    zeta: float
    states: tuple
    marginal: bool
    stable: bool


def modes(system, tol=MARGINAL_TOL):
    """Poles with damping ratio, natural frequency and the states each mode moves.

    Parameters
    ----------
    system : StateSpace or Linearization
    tol : float
        Marginal-stability tolerance on Re(pole) [1/s], a finite number >= 0.

    Returns
    -------
    list of Mode
        Sorted by natural frequency; of a complex pair only the member with
        Im >= 0 is listed.  A pole at the origin has zeta = nan.
    """
    sys = as_statespace(system)
    tol = Arg.tolerance("tol", tol, relative=False, unit="1/s")
    names = sys.state_labels
    vals, vecs = np.linalg.eig(sys.A)
    out = []
    for lam, vec in zip(vals, vecs.T):
        if lam.imag < -1e-12:
            continue
        wn = abs(lam)
        zeta = -lam.real / wn if wn > 0 else float("nan")
        if abs(lam.imag) <= 1e-12:
            lam = complex(lam.real, 0.0)
        out.append(Mode(pole=complex(lam), wn=float(wn), zeta=float(zeta),
                        states=dominant_states(vec, names), marginal=abs(lam.real) < tol,
                        stable=lam.real < -tol))
    return sorted(out, key=lambda m: (m.wn, m.pole.real))
