"""The data of the 3-D view (:mod:`rda_app.components.view3d`): plain lists, no Panel (built in worker processes).

A long run is decimated for display: at most :data:`MAX_POINTS` of its samples
are drawn (every k-th and the last), at their exact values; the data says how
many of how many (``note``, ``samples``, ``indices``).
"""

import numpy as np

#: Most samples of a run drawn (the trajectory and the vehicle's poses).
MAX_POINTS = 2000
#: Water density used for the body's size [kg/m^3] (sea water; the size is only a drawing).
RHO_DRAWING = 1025.0
#: Body proportions length : width : height.
PROPORTIONS = (1.0, 0.6, 0.5)


def shown_indices(n, limit=MAX_POINTS):
    """Indices of the samples drawn: all when ``n <= limit``, else every k-th (k = ceil(n / limit)) and the last."""
    if n <= limit:
        return np.arange(n)
    step = -(-n // (limit - 1))
    return np.unique(np.append(np.arange(0, n, step), n - 1))


def body_size(mass):
    """(L, W, H) [m] of a box of volume ``mass / RHO_DRAWING`` in :data:`PROPORTIONS`."""
    a, b, c = PROPORTIONS
    scale = (float(mass) / RHO_DRAWING / (a * b * c)) ** (1.0 / 3.0)
    return [a * scale, b * scale, c * scale]


def view_data(t, eta, pipe=None, mass=100.0, limit=MAX_POINTS):
    """The view's data (plain lists) from a run's time [s] and eta (n, 6) [m, rad].

    Parameters
    ----------
    t : array (n,)
    eta : array (n, 6)
        x north, y east, z down [m]; phi, theta, psi [rad].
    pipe : array (m, 3), optional
        The pipe's points (north, east, depth) [m].
    mass : float
        The vehicle's mass [kg] (sets the drawn body's size).
    limit : int
        Most samples drawn.
    """
    t = np.asarray(t, dtype=float)
    eta = np.asarray(eta, dtype=float).reshape(len(t), 6)
    finite = np.flatnonzero(np.isfinite(t) & np.all(np.isfinite(eta), axis=1))
    k = finite[shown_indices(len(finite), limit)]
    P = np.empty((0, 3)) if pipe is None else np.asarray(pipe, dtype=float).reshape(-1, 3)
    P = P[np.all(np.isfinite(P), axis=1)]
    note = (f"All {len(t)} samples shown." if len(k) == len(t) else
            f"Decimated for display: {len(k)} of {len(t)} samples shown (every {k[1] - k[0]}-th and the last), "
            f"at their exact values." if len(finite) == len(t) else
            f"{len(t) - len(finite)} of {len(t)} samples are not finite numbers and are not drawn; "
            f"{len(k)} shown.")
    cols = {name: eta[k, i].tolist() for i, name in enumerate(("north", "east", "depth", "phi", "theta", "psi"))}
    return {"t": t[k].tolist(), **cols, "samples": int(len(t)), "indices": k.tolist(),
            "pipe": {"north": P[:, 0].tolist(), "east": P[:, 1].tolist(), "depth": P[:, 2].tolist()},
            "body": body_size(mass), "note": note}


__all__ = ["view_data", "shown_indices", "body_size", "MAX_POINTS", "RHO_DRAWING", "PROPORTIONS"]
