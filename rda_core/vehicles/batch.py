"""Many parameter sets of the matrix vehicle at once.

For Monte Carlo runs and parameter sweeps: N perturbed copies of a matrix
vehicle are held as stacked arrays, and :meth:`VehicleBatch.parameters`
packs them as rows of the law's parameter vector
(:mod:`rda_core.laws.vehicle`).  :meth:`VehicleBatch.nu_dot` is the batched
evaluator of that one law (a compiled parallel loop over the rows).  No ocean
current in this version.
"""

import numpy as np

from rda_core.errors import ConfigurationError


class VehicleBatch:
    """N matrix vehicles evaluated together.

    Parameters
    ----------
    M : ndarray (N, 6, 6)   total mass matrices (SPD)
    D_lin : ndarray (N, 6, 6)
    D_quad : ndarray (N, 6)
    W, B : ndarray (N,)      [N]
    r_G, r_B : ndarray (N, 3)  [m]
    """

    def __init__(self, M, D_lin, D_quad, W, B, r_G, r_B):
        self.M = np.asarray(M, dtype=float)
        n = self.M.shape[0]
        self.Minv = np.linalg.inv(self.M)
        self.D_lin = np.asarray(D_lin, dtype=float).reshape(n, 6, 6)
        self.D_quad = np.asarray(D_quad, dtype=float).reshape(n, 6)
        self.W = np.asarray(W, dtype=float).reshape(n)
        self.B = np.asarray(B, dtype=float).reshape(n)
        self.r_G = np.asarray(r_G, dtype=float).reshape(n, 3)
        self.r_B = np.asarray(r_B, dtype=float).reshape(n, 3)

    def __len__(self):
        return self.M.shape[0]

    @classmethod
    def from_vehicles(cls, vehicles):
        """Stack a list of :class:`MatrixVehicle`."""
        if not vehicles:
            raise ConfigurationError("VehicleBatch needs at least one vehicle")
        return cls(M=[v.M for v in vehicles], D_lin=[v.D_lin for v in vehicles],
                   D_quad=[v.D_quad for v in vehicles], W=[v.W for v in vehicles],
                   B=[v.B for v in vehicles], r_G=[v.r_G for v in vehicles], r_B=[v.r_B for v in vehicles])

    @classmethod
    def perturbed(cls, vehicle, n, rel=None, seed=None):
        """N copies of ``vehicle`` with independent uniform relative perturbations.

        Parameters
        ----------
        vehicle : MatrixVehicle
        n : int
        rel : dict, optional
            Half-widths of the relative perturbation per group:
            ``"mass"`` (scales M_RB), ``"added_mass"`` (each diagonal entry of
            M_A), ``"damping"`` (each entry of D_lin and D_quad),
            ``"restoring"`` (BG: scales r_B - r_G).  Default 10 % each.
        seed : int, optional
        """
        rel = {"mass": 0.1, "added_mass": 0.1, "damping": 0.1, "restoring": 0.1, **(rel or {})}
        for key, val in rel.items():
            if key not in ("mass", "added_mass", "damping", "restoring") or not 0 <= val < 1:
                raise ConfigurationError(f"rel[{key!r}] must be one of the groups and in [0, 1), got {val}")
        rng = np.random.default_rng(seed)

        def factor(*shape, key):
            return 1.0 + rel[key] * rng.uniform(-1.0, 1.0, size=(n, *shape))

        M_A = vehicle.M_A[None, :, :] * np.ones((n, 1, 1))
        idx = np.arange(6)
        M_A[:, idx, idx] *= factor(6, key="added_mass")
        M = vehicle.M_RB[None] * factor(1, 1, key="mass") + M_A
        D_lin = vehicle.D_lin[None] * factor(6, 6, key="damping")
        D_quad = vehicle.D_quad[None] * factor(6, key="damping")
        bg = (vehicle.r_B - vehicle.r_G)[None] * factor(1, key="restoring")
        r_G = np.broadcast_to(vehicle.r_G, (n, 3))
        return cls(M=M, D_lin=D_lin, D_quad=D_quad, W=np.full(n, vehicle.W), B=np.full(n, vehicle.B),
                   r_G=r_G, r_B=r_G + bg)

    def parameters(self, T=None):
        """Rows (N, n_p) of the matrix vehicle law's parameter vector.

        The total M stands in for M_RB (M_A = 0): without a current eq. (1)
        only sees M = M_RB + M_A, and C(nu) is linear in M.

        Parameters
        ----------
        T : ndarray (6, n), optional
            Thruster matrix; default none (forces enter as tau directly).
        """
        n = len(self)
        T = np.zeros((6, 0)) if T is None else np.asarray(T, dtype=float)
        rows = [self.M.reshape(n, 36), np.zeros((n, 36)), self.Minv.reshape(n, 36), self.D_lin.reshape(n, 36),
                self.D_quad, self.W[:, None], self.B[:, None], self.r_G, self.r_B, np.zeros((n, 3)),
                np.full((n, 1), T.shape[1]), np.broadcast_to(T.ravel(), (n, T.size))]
        return np.ascontiguousarray(np.concatenate(rows, axis=1))

    def nu_dot(self, eta, nu, tau):
        """Eq. (1) solved for nu' of every vehicle (the batched evaluator of the law).

        Parameters
        ----------
        eta, nu, tau : ndarray (N, 6) or (6,)
            Broadcast over the batch.  [m, rad], [m/s, rad/s], [N, N m].

        Returns
        -------
        ndarray (N, 6)  [m/s^2, rad/s^2]
        """
        from rda_core.jit import block_batch
        n = len(self)
        if not hasattr(self, "_P"):
            self._P = self.parameters()
        X = np.concatenate([np.broadcast_to(np.asarray(nu, dtype=float), (n, 6)),
                            np.broadcast_to(np.asarray(eta, dtype=float), (n, 6))], axis=1)
        U = np.ascontiguousarray(np.broadcast_to(np.asarray(tau, dtype=float), (n, 6)))
        DX, Y = np.empty((n, 12)), np.empty((n, 6))
        block_batch("rda_core.laws.vehicle:matrix_vehicle")(0.0, X, U, X, self._P, DX, Y)
        return DX[:, :6]
