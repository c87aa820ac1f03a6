"""LQR gains through an accurate continuous-time algebraic Riccati solve, with its residual.

``K, X, residual = lqr_gain(A, B, Q, R, N=None)`` minimises
``J = int (x' Q x + u' R u + 2 x' N u) dt`` for ``x' = A x + B u`` with
``u = -K x``.  X solves the CARE

    A' X + X A - (X B + N) R^-1 (B' X + N') + Q = 0,     K = R^-1 (B' X + N')

Solver
------
:func:`scipy.linalg.solve_continuous_are` (the ordered Schur method of the
extended pencil, Arnold & Laub 1984) with its own balancing
(``balanced=True``), followed by up to :data:`NEWTON_STEPS` Newton-Kleinman
refinement steps (Kleinman 1968: each step solves one Lyapunov equation with
:func:`scipy.linalg.solve_continuous_lyapunov` for the closed loop
``A - B K``) while they reduce the residual.  ROV models mix thruster lags of
-50 1/s with integrators and forces in the hundreds of newtons, so an
unbalanced Riccati solve (python-control's ``lqr`` through SLICOT SB02MD
without scaling) can leave relative residuals of 1e-3..1e-1; the balanced
solve reaches ~1e-12 on the library vehicles.

Residual
--------
The relative residual is

    ||A' X + X A - (X B + N) R^-1 (B' X + N') + Q||_F
    / (||A' X||_F + ||X A||_F + ||(X B + N) R^-1 (B' X + N')||_F + ||Q||_F)

i.e. the residual compared with the size of the terms that cancel in it, so
it is independent of the units of x and u.  It must not exceed
:data:`RESIDUAL_BOUND` (1e-9); otherwise :class:`~rda_core.errors.RiccatiError`
is raised with the value reached.
"""

import numpy as np
from scipy.linalg import LinAlgError, solve_continuous_are, solve_continuous_lyapunov

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError, RiccatiError

#: Largest relative CARE residual accepted (see the module docstring).
RESIDUAL_BOUND = 1e-9
#: Newton-Kleinman refinement steps tried after the Schur solve (each stops early if no gain).
NEWTON_STEPS = 3


def care_residual(A, B, Q, R, X, N=None):
    """Relative residual of the CARE at X (see the module docstring)."""
    A, B, Q, R, X = (np.asarray(M, dtype=float) for M in (A, B, Q, R, X))
    N = np.zeros_like(B) if N is None else np.asarray(N, dtype=float)
    XBN = X @ B + N
    quad = XBN @ np.linalg.solve(R, XBN.T)
    res = A.T @ X + X @ A - quad + Q
    scale = (np.linalg.norm(A.T @ X) + np.linalg.norm(X @ A) + np.linalg.norm(quad) + np.linalg.norm(Q))
    return float(np.linalg.norm(res) / scale) if scale > 0 else float(np.linalg.norm(res))


def _check(A, B, Q, R, N):
    A, B, Q, R = (np.atleast_2d(Arg.array(f"lqr_gain: {name}", M)) for name, M in zip("ABQR", (A, B, Q, R)))
    if B.ndim != 2:
        raise ConfigurationError(f"lqr_gain: B must be a matrix (n x m), got shape {B.shape}")
    n, m = B.shape
    if A.shape != (n, n):
        raise ConfigurationError(f"lqr_gain: A must be {n} x {n} (B has {n} rows), got {A.shape}")
    if Q.shape != (n, n) or R.shape != (m, m):
        raise ConfigurationError(f"lqr_gain: Q must be {n} x {n} and R {m} x {m}, got {Q.shape} and {R.shape}")
    if N is None:
        N = np.zeros((n, m))
    else:
        N = Arg.array("lqr_gain: N", N)
        if N.size != n * m:
            raise ConfigurationError(f"lqr_gain: N must be {n} x {m}, got shape {N.shape}")
        N = N.reshape(n, m)
    if np.abs(Q - Q.T).max() > 1e-12 * max(1.0, np.abs(Q).max()) or \
            np.abs(R - R.T).max() > 1e-12 * max(1.0, np.abs(R).max()):
        raise ConfigurationError("lqr_gain: Q and R must be symmetric")
    if np.linalg.eigvalsh(R).min() <= 0:
        raise ConfigurationError("lqr_gain: R must be positive definite")
    return A, B, (Q + Q.T) / 2, (R + R.T) / 2, N


def lqr_gain(A, B, Q, R, N=None, bound=RESIDUAL_BOUND):
    """LQR gain from an accurate Riccati solution, with its relative residual.

    Parameters
    ----------
    A : array_like (n, n)
        State matrix [1/s].
    B : array_like (n, m)
        Input matrix [state unit / (input unit s)].
    Q : array_like (n, n)
        State weight, symmetric positive semi-definite [1 / state unit^2].
    R : array_like (m, m)
        Input weight, symmetric positive definite [1 / input unit^2].
    N : array_like (n, m), optional
        Cross weight (default 0).
    bound : float
        Largest accepted relative residual (default :data:`RESIDUAL_BOUND`).

    Returns
    -------
    K : ndarray (m, n)
        Gain of ``u = -K x`` [input unit / state unit].
    X : ndarray (n, n)
        Stabilising solution of the CARE (symmetric).
    residual : float
        Relative residual (module docstring), <= ``bound``.

    Raises
    ------
    ConfigurationError
        Inconsistent sizes, non-symmetric weights or R not positive definite.
    RiccatiError
        No stabilising solution (the pair is not stabilisable, or (Q, A) has
        unobservable modes on the imaginary axis), or the residual exceeds
        ``bound``.
    """
    A, B, Q, R, N = _check(A, B, Q, R, N)
    bound = Arg.real("lqr_gain: bound", bound, low=0.0, low_open=True, high=1.0)
    try:
        X = solve_continuous_are(A, B, Q, R, s=N, balanced=True)
    except (LinAlgError, ValueError) as exc:
        raise RiccatiError(f"lqr_gain: no stabilising Riccati solution ({exc}); is (A, B) stabilisable and "
                           "(Q, A) free of unobservable modes on the imaginary axis?") from None
    X = (X + X.T) / 2
    res = care_residual(A, B, Q, R, X, N)
    for _ in range(NEWTON_STEPS):
        if res <= bound * 1e-3:
            break
        K = np.linalg.solve(R, B.T @ X + N.T)
        Acl = A - B @ K
        try:
            # Acl' X + X Acl + Q + K' R K - N K - K' N' = 0 (fixed point: the CARE)
            X_new = solve_continuous_lyapunov(Acl.T, -(Q + K.T @ R @ K - N @ K - K.T @ N.T))
        except (LinAlgError, ValueError):
            break
        X_new = (X_new + X_new.T) / 2
        res_new = care_residual(A, B, Q, R, X_new, N)
        if not res_new < res:
            break
        X, res = X_new, res_new
    if not np.isfinite(res) or res > bound:
        raise RiccatiError(f"lqr_gain: the Riccati solution has relative residual {res:.3g}, above the bound "
                           f"{bound:.1g}; the model is too badly scaled or close to unstabilisable", residual=res)
    K = np.linalg.solve(R, B.T @ X + N.T)
    if np.any(np.linalg.eigvals(A - B @ K).real >= 0):
        raise RiccatiError("lqr_gain: the Riccati solution does not stabilise A - B K (the pair is not "
                           "stabilisable)", residual=res)
    return K, X, res
