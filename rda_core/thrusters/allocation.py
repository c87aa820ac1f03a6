"""Thrust allocation: from a desired generalised force tau_d to thruster forces.

Methods (Fossen 2021, section 11.2):

``"pinv"``
    Moore-Penrose pseudo-inverse of T (the original toolbox): f = T^+ tau_d,
    the least-squares solution over all six DOFs.
``"weighted"``
    More thrusters than DOFs (T T' invertible): minimum-effort
    ``T^+ = W^-1 T' (T W^-1 T')^-1`` with thruster weights W.
    Fewer thrusters than DOFs: weighted least squares
    ``T^+ = (T' Q T)^-1 T' Q`` with DOF weights Q.
``"actuated"``
    Exact on the actuated rows: ``f = (T_a)^+ tau_d[a]`` with T_a the rows of
    the actuated DOFs (square: its inverse).
``"bounded"``
    Bounded least squares within the thruster limits
    (:func:`scipy.optimize.lsq_linear`), for when limits must be honoured.
"""

import numpy as np

from rda_core.errors import ConfigurationError
from rda_core.vehicles.schema import DOF_NAMES

METHODS = ("pinv", "weighted", "actuated", "bounded")


class Allocator:
    """Maps tau_d (6,) [N, N m] to thruster forces f (n,) [N].

    Parameters
    ----------
    T : array_like (6, n)
    method : {"pinv", "weighted", "actuated", "bounded"}
    weights : array_like, optional
        Thruster weights (n,) when n >= 6, DOF weights (6,) when n < 6
        (``"weighted"`` only).
    dofs : sequence of str, optional
        Actuated body DOFs for ``"actuated"`` (e.g. ``("u", "v", "w", "r")``).
    limits : array_like (n, 2), optional
        Force bounds for ``"bounded"``.

    Attributes
    ----------
    matrix : ndarray (n, 6) or None
        The linear allocation matrix (None for ``"bounded"``).
    """

    def __init__(self, T, method="pinv", weights=None, dofs=None, limits=None):
        T = np.asarray(T, dtype=float)
        if T.ndim != 2 or T.shape[0] != 6:
            raise ConfigurationError(f"T must be 6 x n, got shape {T.shape}")
        if method not in METHODS:
            raise ConfigurationError(f"unknown allocation method {method!r}; choose from {METHODS}")
        self.T = T
        self.method = method
        self.limits = None if limits is None else np.asarray(limits, dtype=float)
        n = T.shape[1]
        if method == "pinv":
            self.matrix = np.linalg.pinv(T)
        elif method == "weighted":
            self.matrix = _weighted(T, weights)
        elif method == "actuated":
            if not dofs:
                raise ConfigurationError("method 'actuated' needs the actuated dofs")
            idx = [DOF_NAMES.index(d) for d in dofs]
            rows = T[idx, :]
            if np.linalg.matrix_rank(rows) < len(idx):
                raise ConfigurationError(f"T's rows {list(dofs)} are rank deficient")
            M = np.zeros((n, 6))
            M[:, idx] = np.linalg.pinv(rows)
            self.matrix = M
        else:
            if self.limits is None:
                raise ConfigurationError("method 'bounded' needs thruster limits")
            self.matrix = None

    def __call__(self, tau_d):
        """Thruster forces for ``tau_d`` (6,) [N, N m]."""
        tau_d = np.asarray(tau_d, dtype=float)
        if self.matrix is not None:
            return self.matrix @ tau_d
        from scipy.optimize import lsq_linear  # deferred: scipy.optimize costs ~0.3 s to import
        res = lsq_linear(self.T, tau_d, bounds=(self.limits[:, 0], self.limits[:, 1]))
        return res.x


def _weighted(T, weights):
    n = T.shape[1]
    if n >= 6:
        w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
        if w.shape != (n,) or np.any(w <= 0):
            raise ConfigurationError(f"thruster weights must be {n} positive numbers")
        Winv = np.diag(1.0 / w)
        return Winv @ T.T @ np.linalg.inv(T @ Winv @ T.T)
    q = np.ones(6) if weights is None else np.asarray(weights, dtype=float)
    if q.shape != (6,) or np.any(q < 0):
        raise ConfigurationError("DOF weights must be 6 non-negative numbers")
    Q = np.diag(q)
    return np.linalg.solve(T.T @ Q @ T, T.T @ Q)
