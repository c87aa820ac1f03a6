"""Response metrics per DOF from a :class:`~rda_core.simulation.SimulationResult`.

Definitions (y the response, r the reference, e = r - y; A = r(t_end) - y(0)
the step size):

rise time [s]
    time from 10 % to 90 % of A (first crossings); NaN for a zero step.
overshoot [%]
    ``100 max(0, max((y - r_end) sign A)) / |A|``.
settling time [s]
    2 % settling: the last time ``|y - r_end| > 0.02 |A|`` (0 if never
    outside; inf if still outside at the end).
steady-state error [m, rad]
    ``r_end - y_end``.
IAE, ISE, ITAE
    ``int |e| dt``, ``int e^2 dt``, ``int t |e| dt`` (trapezoidal rule).

A DOF whose reference does not move (A = 0, e.g. y and psi in the paper's
scenario) has no step to normalise by: its overshoot and settling are then
measured against a *band scale* ``s``: overshoot = ``100 max|y - r_end| / s``,
settling = last time ``|y - r_end| > 0.02 s``.  By default ``s`` is the
largest step among the DOFs of the same kind in the same run (translations
x, y, z share one scale, rotations phi, theta, psi another), or 1 m / 1 rad
when no DOF of that kind moves: in the paper's scenario y is held within
10 % of the 1 m heave step and psi within 0.1 rad.

Actuators: ``effort`` ``int sum_i |c_i| dt`` [command unit s],
``effort_normalised`` ``int sum_i (c_i / c_max,i)^2 dt`` [s],
``saturation_time`` [s] the time during which any command is beyond its
limits (commands are reported before saturation), ``saturation_fraction``
that time over the duration, and ``saturation_time_per_input`` (n,).
"""

import math

import numpy as np

from rda_core.control._base import ETA_NAMES

_KIND = {"x": "t", "y": "t", "z": "t", "phi": "r", "theta": "r", "psi": "r"}


def _trapz(y, t):
    """Trapezoidal integral along the last axis."""
    if len(t) < 2:
        return np.zeros(y.shape[:-1])
    return np.sum(0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t), axis=-1)


def step_metrics(t, y, r, scale=None, band=0.02):
    """Metrics of one response.

    Parameters
    ----------
    t : ndarray (n,)  [s]
    y : ndarray (n,)  response
    r : float or ndarray (n,)  reference
    scale : float, optional
        Band scale for a zero step (see the module docstring); default 1.
    band : float
        Settling band as a fraction (0.02: 2 %).

    Returns
    -------
    dict
        ``rise_time, overshoot, settling_time, steady_state_error, IAE, ISE, ITAE``.
    """
    batch = step_metrics_batch(t, np.asarray(y, dtype=float)[None, :], r, scale, band)
    return {k: float(v[0]) for k, v in batch.items()}


def step_metrics_batch(t, Y, r, scale=None, band=0.02):
    """:func:`step_metrics` of many responses at once (the same definitions).

    Parameters
    ----------
    t : ndarray (n,)  [s]
    Y : ndarray (N, n)  responses
    r : float or ndarray (n,)  reference, common to all responses
    scale, band : see :func:`step_metrics`

    Returns
    -------
    dict of ndarray (N,)
    """
    t = np.asarray(t, dtype=float)
    Y = np.asarray(Y, dtype=float)
    r = np.broadcast_to(np.asarray(r, dtype=float), Y.shape[-1:])
    r_end = float(r[-1])
    A = r_end - Y[:, 0]
    e = r[None, :] - Y
    out = {"IAE": _trapz(np.abs(e), t), "ISE": _trapz(e * e, t), "ITAE": _trapz(t * np.abs(e), t),
           "steady_state_error": r_end - Y[:, -1]}
    dev = Y - r_end
    step = np.abs(A) > 1e-12
    safe_A = np.where(step, A, 1.0)
    frac = (Y - Y[:, :1]) / safe_A[:, None]

    def first(mask):
        hit = mask.any(axis=1)
        return np.where(hit, t[np.argmax(mask, axis=1)], np.nan), hit
    t10, h10 = first(frac >= 0.1)
    t90, h90 = first(frac >= 0.9)
    rise = np.where(h10 & h90, t90 - t10, math.inf)
    over_step = 100.0 * np.maximum(0.0, np.max(dev * np.sign(safe_A)[:, None], axis=1)) / np.abs(safe_A)
    size0 = 1.0 if scale is None else float(scale)
    over_zero = 100.0 * np.max(np.abs(dev), axis=1) / size0
    out["rise_time"] = np.where(step, rise, math.nan)
    out["overshoot"] = np.where(step, over_step, over_zero)
    size = np.where(step, np.abs(safe_A), size0)
    outside = np.abs(dev) > band * size[:, None]
    last = Y.shape[1] - 1 - np.argmax(outside[:, ::-1], axis=1)            # last index outside the band
    after = np.minimum(last + 1, Y.shape[1] - 1)
    settle = np.where(outside[:, -1], math.inf, t[after])
    out["settling_time"] = np.where(outside.any(axis=1), settle, 0.0)
    return out


def actuator_metrics(t, commands, limits):
    """Effort and saturation of commands (n, m) against limits (m, 2); see the module docstring."""
    t = np.asarray(t, dtype=float)
    c = np.asarray(commands, dtype=float)
    lim = np.asarray(limits, dtype=float)
    cmax = np.maximum(np.abs(lim[:, 0]), np.abs(lim[:, 1]))
    beyond = (c < lim[:, 0] - 1e-9) | (c > lim[:, 1] + 1e-9)
    dt = np.diff(t)
    per_input = (0.5 * (beyond[1:].astype(float) + beyond[:-1].astype(float)) * dt[:, None]).sum(0)
    any_sat = (0.5 * (beyond[1:].any(1).astype(float) + beyond[:-1].any(1).astype(float)) * dt).sum()
    duration = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    return {"effort": _trapz(np.abs(c).sum(1), t),
            "effort_normalised": _trapz(((c / cmax) ** 2).sum(1), t),
            "saturation_time": float(any_sat),
            "saturation_fraction": float(any_sat) / duration if duration > 0 else 0.0,
            "saturation_time_per_input": per_input}


def response_metrics(res, dofs=("x", "y", "z", "psi"), scale=None, band=0.02):
    """Per-DOF metrics of a closed-loop result, and its actuator metrics.

    Parameters
    ----------
    res : SimulationResult
        With a controller (the set point is ``res.inputs``).
    dofs : sequence of str
    scale : dict, optional
        Band scale per DOF for zero steps (overrides the default rule).
    band : float

    Returns
    -------
    dict
        ``{dof: step_metrics(...), ..., "actuators": actuator_metrics(...)}``.
    """
    sp = res.inputs
    steps = {}
    for d in ETA_NAMES:
        if d in res.state_names:
            steps[d] = float(sp[-1, ETA_NAMES.index(d)] - res[d][0])
    default = {}
    for kind in ("t", "r"):
        sizes = [abs(a) for d, a in steps.items() if _KIND[d] == kind and abs(a) > 1e-12]
        default[kind] = max(sizes) if sizes else 1.0
    scale = dict(scale or {})
    out = {}
    for d in dofs:
        r = sp[:, ETA_NAMES.index(d)]
        out[d] = step_metrics(res.t, res[d], r, scale.get(d, default[_KIND[d]]), band)
    src = res.plant.command_source
    out["actuators"] = actuator_metrics(res.t, res.commands, src.input_limits)
    return out


def table(metrics, keys=("rise_time", "overshoot", "settling_time", "steady_state_error", "IAE", "ISE", "ITAE")):
    """A plain-text table of :func:`response_metrics` output (one row per DOF)."""
    dofs = [d for d in metrics if d != "actuators"]
    lines = ["dof   " + " ".join(f"{k:>18s}" for k in keys)]
    for d in dofs:
        lines.append(f"{d:6s}" + " ".join(f"{metrics[d][k]:18.4g}" for k in keys))
    if "actuators" in metrics:
        a = metrics["actuators"]
        lines.append(f"effort {a['effort']:.4g}, time in saturation {a['saturation_time']:.3g} s "
                     f"({100 * a['saturation_fraction']:.1f} %)")
    return "\n".join(lines)


__all__ = ["step_metrics_batch", "step_metrics", "actuator_metrics", "response_metrics", "table"]
