"""Helpers shared by the analysis modules."""

import control as ct
import numpy as np
from scipy.linalg import qr

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError, SingularFrequencyError

#: A pole within this distance of j omega (relative to max(1, |omega|)) makes G(j omega) singular.
POLE_TOL = 1e-10


def as_statespace(system):
    """A python-control StateSpace from a StateSpace, a Linearization or (A, B, C, D).

    Raises
    ------
    ConfigurationError
        ``system`` is none of these, or its matrices hold NaN, infinities, strings or
        booleans, or have inconsistent sizes.
    """
    sys = getattr(system, "sys", system)
    if isinstance(sys, ct.TransferFunction):
        try:
            sys = ct.ss(sys)
        except Exception as exc:  # noqa: BLE001 - python-control's own error, reported by name
            raise ConfigurationError(f"system: the transfer function has no state-space realisation ({exc})") \
                from None
    elif isinstance(sys, (tuple, list)) and len(sys) == 4:
        mats = [Arg.array(f"system ({name})", M) for name, M in zip("ABCD", sys)]
        try:
            sys = ct.ss(*mats)
        except Exception as exc:  # noqa: BLE001 - python-control's own error, reported by name
            raise ConfigurationError(f"system (A, B, C, D) is not a consistent state-space model: {exc}") from None
    if not isinstance(sys, ct.StateSpace):
        raise ConfigurationError(f"system must be a StateSpace, a Linearization (rda.linearize) or (A, B, C, D), "
                                 f"got {type(system).__name__}")
    for name in "ABCD":
        M = np.asarray(getattr(sys, name))
        if M.size and not np.all(np.isfinite(M)):
            raise ConfigurationError(f"system: its matrix {name} holds NaN or infinite entries; linearise at a "
                                     "finite operating point")
    return sys


def default_omega(sys, n=200):
    """Logarithmic frequency grid [rad/s] covering the system's modes (two decades beyond).

    ``n``: number of points, 1 .. :data:`rda_core.arguments.MAX_FREQUENCIES`.
    """
    sys = as_statespace(sys)
    n = Arg.count("n", n, 1, Arg.MAX_FREQUENCIES)
    poles = np.abs(np.linalg.eigvals(sys.A)) if sys.nstates else np.array([1.0])
    poles = poles[poles > 1e-9]
    lo = poles.min() / 100 if poles.size else 1e-3
    hi = poles.max() * 100 if poles.size else 1e3
    return np.logspace(np.log10(lo), np.log10(hi), n)


def check_frequencies(sys, omega):
    """Raise SingularFrequencyError if a pole of the model lies on s = j omega for some omega."""
    if not sys.nstates or np.size(omega) == 0:
        return
    poles = np.linalg.eigvals(np.asarray(sys.A))
    axis = poles[np.abs(poles.real) <= POLE_TOL * np.maximum(1.0, np.abs(poles))]
    for w in np.atleast_1d(omega):
        hit = axis[np.abs(axis.imag - w) <= POLE_TOL * max(1.0, abs(w))]
        if hit.size:
            what = "an integrator (a pole at s = 0)" if w == 0 else f"an undamped pole at s = {hit[0].imag:+.6g}j"
            raise SingularFrequencyError(
                f"G(j omega) is infinite at omega = {w:g} rad/s: the model has {what}; evaluate at a "
                "nearby frequency, or use dc_gain() (None for integrating plants)", omega=float(w))


def grid(sys, omega):
    """``omega`` checked (:func:`rda_core.arguments.frequencies`), or the default grid when None."""
    return default_omega(sys) if omega is None else Arg.frequencies("omega", omega)


def frequency_response(system, omega):
    """G(j omega) as an array (n_omega, n_outputs, n_inputs), evaluated at s = j omega.

    (The original toolbox evaluated at real s = omega; this is the corrected form.)

    ``omega``: 1 .. :data:`rda_core.arguments.MAX_FREQUENCIES` finite, non-negative,
    strictly increasing frequencies [rad/s].

    Raises
    ------
    ConfigurationError
        ``omega`` is not such a grid (the message says why).
    SingularFrequencyError
        A pole lies on the imaginary axis at one of the frequencies (e.g.
        omega = 0 with integrators).
    """
    sys = as_statespace(system)
    omega = Arg.frequencies("omega", omega)
    check_frequencies(sys, omega)
    A, B, C, D = (np.asarray(m, dtype=complex) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    eye = np.eye(n)
    out = np.empty((omega.size, C.shape[0], B.shape[1]), dtype=complex)
    for k, w in enumerate(omega):
        if not n:
            out[k] = D
            continue
        try:
            out[k] = C @ np.linalg.solve(1j * w * eye - A, B) + D
        except np.linalg.LinAlgError:
            raise SingularFrequencyError(f"G(j omega) is singular at omega = {w:g} rad/s (a pole on the "
                                         "imaginary axis)", omega=float(w)) from None
    return out


def evaluate(system, s):
    """G(s) at complex points s (array (n_s, ny, nu)); s must not be a pole."""
    sys = as_statespace(system)
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    A, B, C, D = (np.asarray(m, dtype=complex) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    out = np.empty((s.size, C.shape[0], B.shape[1]), dtype=complex)
    for k, z in enumerate(s):
        out[k] = C @ np.linalg.solve(z * np.eye(n) - A, B) + D if n else D
    return out


def dominant_states(vector, names, share=0.1):
    """State names whose |component| exceeds ``share`` of the largest (mode shapes)."""
    mag = np.abs(vector)
    if not mag.any():
        return ()
    return tuple(n for n, m in zip(names, mag / mag.max()) if m >= share)


def sparse_basis(Q):
    """A basis of span(Q) with one unit pivot per vector (reduced echelon form), for readable names.

    The pivots are the rows a column-pivoted QR of ``Q.T`` picks first, so each basis vector has a 1 on its own
    name and 0 on the other pivots' names.
    """
    if Q.shape[1] == 0:
        return Q
    _, _, piv = qr(Q.T, pivoting=True, mode="economic")
    P = piv[:Q.shape[1]]
    return np.linalg.solve(Q[P].T, Q.T).T
