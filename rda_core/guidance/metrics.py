"""Tracking metrics of a run along a :class:`~rda_core.guidance.Pipeline`.

Definitions
-----------
cross-track error e(t) [m]
    Horizontal distance of the vehicle from its closest point on the path,
    > 0 to the right of the direction of travel; the vertical error e_v(t)
    [m], > 0 below the path; the total ``sqrt(e^2 + e_v^2)`` (closest points
    followed along the run, :meth:`Pipeline.project` with ``track=True``).
tracking window
    From the start to the time to complete (the end of the run if the path
    is not completed): after completion the vehicle holds the end point and
    the errors are no longer tracking errors.
settling time [s]
    The first time after which the total error stays within ``band`` [m]
    until the end of the tracking window.
RMS and max
    Over the tracking window after the settling time (trapezoidal time
    average for the RMS).
time to complete [s]
    The first time the vehicle is within ``radius`` [m] of the path's end point.
energy [J]
    ``E = int sum_i |tau_i nu_i| dt``: the mechanical power of the thrusters'
    generalised force on the vehicle, each DOF counted positive whether it
    drives or brakes (a vehicle braking against a current spends energy too);
    the thrust impulse ``int sum_j |F_j| dt`` [N s] is reported beside it.
"""

import math
from dataclasses import dataclass

import numpy as np

from rda_core.errors import ConfigurationError


def _trapz(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


@dataclass(frozen=True)
class TrackingErrors:
    """Errors of a run along a path (arrays over the result's times).

    Attributes: ``t`` [s], ``s`` arc length of the closest point [m],
    ``cross``, ``vertical``, ``along``, ``total`` [m].
    """

    t: np.ndarray
    s: np.ndarray
    cross: np.ndarray
    vertical: np.ndarray
    along: np.ndarray
    total: np.ndarray


def _positions(res):
    try:
        return np.column_stack([res["x"], res["y"], res["z"]]), np.asarray(res.t, dtype=float)
    except Exception as exc:
        raise ConfigurationError(f"the run has no NED positions x, y, z: {exc}") from None


def cross_track_error(pipe, res):
    """The cross-track (and vertical, along-track) errors of a run along ``pipe``: :class:`TrackingErrors`."""
    p, t = _positions(res)
    pr = pipe.project(p, track=True)
    return TrackingErrors(t=t, s=pr.s, cross=pr.cross, vertical=pr.vertical, along=pr.along,
                          total=np.hypot(pr.cross, pr.vertical))


def settling_time(t, err, band):
    """First time after which |err| stays within band (inf if it ends outside)."""
    outside = np.abs(err) > band
    if not outside.any():
        return float(t[0])
    if outside[-1]:
        return math.inf
    return float(t[np.nonzero(outside)[0][-1] + 1])


def time_to_complete(pipe, res, radius=0.5):
    """The first time [s] the vehicle is within ``radius`` [m] of the path's end (inf if never)."""
    p, t = _positions(res)
    d = np.linalg.norm(p - pipe.position(pipe.length)[0], axis=1)
    hit = np.nonzero(d <= radius)[0]
    return float(t[hit[0]]) if hit.size else math.inf


def energy(res):
    """``(E [J], thrust impulse [N s])`` of a run (module docstring)."""
    if res.tau is None:
        raise ConfigurationError("energy needs a run of a matrix vehicle (its tau)")
    t = np.asarray(res.t, dtype=float)
    E = _trapz(np.abs(res.tau * res.nu).sum(1), t)
    return E, _trapz(np.abs(res.forces).sum(1), t)


def altitude(pipe, res):
    """Altitude over the seabed [m] along a run of a :meth:`Pipeline.seabed` path: depth(x) - z."""
    if pipe.seabed_depth is None:
        raise ConfigurationError("altitude needs a seabed profile (Pipeline.seabed)")
    return pipe.seabed_depth(res["x"]) - res["z"]


def tracking_summary(pipe, res, band=0.1, radius=0.5, t_settle=None):
    """Summary of a run along ``pipe`` (definitions in the module docstring).

    Parameters
    ----------
    band : float  settling band of the total error [m]
    radius : float  end-point radius of the completion time [m]
    t_settle : float, optional  measure from this time instead of the settling time [s]

    Returns
    -------
    dict
        ``settling_time``, ``rms_cross``, ``max_cross``, ``rms_vertical``,
        ``max_vertical``, ``rms_total``, ``max_total`` (after settling),
        ``time_to_complete``, ``energy``, ``thrust_impulse``, ``distance``
        (travelled, horizontal and vertical [m]), ``mean_speed`` [m/s] (to
        completion or the end of the run).
    """
    e = cross_track_error(pipe, res)
    t = e.t
    t_done = time_to_complete(pipe, res, radius)
    w = t <= t_done
    ts = settling_time(t[w], e.total[w], band) if t_settle is None else float(t_settle)
    m = w & (t >= ts)
    out = {"settling_time": ts}
    for key, arr in (("cross", e.cross), ("vertical", e.vertical), ("total", e.total)):
        if m.sum() >= 2:
            out[f"rms_{key}"] = math.sqrt(_trapz(arr[m] ** 2, t[m]) / (t[m][-1] - t[m][0]))
            out[f"max_{key}"] = float(np.max(np.abs(arr[m])))
        else:
            out[f"rms_{key}"] = out[f"max_{key}"] = math.nan
    out["time_to_complete"] = t_done
    out["energy"], out["thrust_impulse"] = energy(res)
    p, _ = _positions(res)
    dist = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    out["distance"] = dist
    t_end = out["time_to_complete"] if math.isfinite(out["time_to_complete"]) else float(t[-1])
    k = int(np.searchsorted(t, t_end, side="right"))
    out["mean_speed"] = float(np.sum(np.linalg.norm(np.diff(p[:k], axis=0), axis=1))) / t_end if t_end > 0 else 0.0
    return out


__all__ = ["TrackingErrors", "cross_track_error", "tracking_summary", "time_to_complete", "energy", "altitude",
           "settling_time"]
