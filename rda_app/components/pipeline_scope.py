"""The Scope page's work (no Panel; run in worker processes): runs to compare, the comparison, body <-> earth.

* :func:`run_job` simulates one run (a step to a set point under a controller's
  ``default_for`` gains) and yields its label and CSV (``SimulationResult.to_csv``);
* :func:`check_job` parses an uploaded CSV with :func:`rda.scope.load_csv` and
  yields its size (a hostile file raises an ``RDAError`` naming the file);
* :func:`compare_job` parses every run, compares the chosen DOFs with
  :func:`rda.scope.compare` (resampled on at most :data:`GRID_POINTS` times of the
  runs' overlap), and transforms one run's velocities and forces between the
  body and the NED frame (:mod:`rda_core.scope`), with the round trip's error.

Angles are shown in degrees (:func:`rda.units.convert`).
"""

import math
from typing import NamedTuple

import numpy as np

import rda_core as rda
from rda_app.components.errors import InputError

#: most runs compared at once
MAX_RUNS = 6
#: most times of the common grid of a comparison (and of the body/earth plots)
GRID_POINTS = 2000
#: most rows of an uploaded run
MAX_ROWS = 200_000
DOFS = ("x", "y", "z", "phi", "theta", "psi")
ANGLES = {"phi", "theta", "psi", "p", "q", "r"}


class RunSpec(NamedTuple):
    """One simulated run: vehicle name, controller name, set point (x, y, z [m], psi [deg]), duration [s]."""

    vehicle: str
    controller: str
    x: float
    y: float
    z: float
    psi_deg: float
    t_final: float

    def label(self):
        return (f"{self.controller} on {self.vehicle}: x {self.x:g} m, y {self.y:g} m, z {self.z:g} m, "
                f"psi {self.psi_deg:g} deg")


def run_job(spec, report=None, cancel=None):
    """Worker: simulate ``spec``; yield ``{"label", "csv"}``."""
    rov = rda.vehicles.load(spec.vehicle)
    ctrl = rda.control.CONTROLLERS[spec.controller].default_for(rov)
    res = rda.simulate(rov, spec.t_final, controller=ctrl,
                       setpoint=[spec.x, spec.y, spec.z, 0.0, 0.0, math.radians(spec.psi_deg)],
                       progress=report, cancel=cancel)
    yield {"label": spec.label(), "csv": res.to_csv()}


def _parse(label, text):
    if text.count("\n") > MAX_ROWS + 1:
        raise InputError(f"Run {label}: more than {MAX_ROWS} rows")
    try:
        run = rda.scope.load_csv(text, label=label)
    except rda.RDAError as exc:
        raise InputError(f"Run {label}: {exc}") from None
    if run.eta is None:
        raise InputError(f"Run {label}: no eta columns (x [m], y [m], z [m], phi [rad], theta [rad], psi [rad])")
    if not np.all(np.isfinite(run.t)) or np.any(np.diff(run.t) <= 0):
        raise InputError(f"Run {label}: the times 't [s]' must be finite and increasing")
    if not np.all(np.isfinite(run.eta)):
        raise InputError(f"Run {label}: eta has values that are not finite numbers")
    return run


def check_job(label, text, report=None, cancel=None):
    """Worker: parse an uploaded run; yield ``{"rows", "columns", "t_end"}``."""
    run = _parse(label, text)
    yield {"rows": int(len(run.t)), "columns": len(run.names), "t_end": float(run.t[-1])}


def _display(dof, unit, values):
    if unit == "rad" or (dof in ANGLES and unit == "rad/s"):
        to = "deg" if unit == "rad" else "deg/s"
        return to, rda.units.convert(np.asarray(values, dtype=float), unit, to)
    return unit, np.asarray(values, dtype=float)


def _grid(runs):
    t0, t1 = max(float(r.t[0]) for r in runs), min(float(r.t[-1]) for r in runs)
    if not t1 > t0:
        raise InputError(f"The runs' times do not overlap ({t0:g} s to {t1:g} s): compare runs of the same period")
    m = max(int(np.sum((r.t >= t0) & (r.t <= t1))) for r in runs)
    return np.linspace(t0, t1, max(2, min(m, GRID_POINTS)))


def _frames(run):
    """Body and NED velocities and forces of one run, and the round trips' largest errors."""
    eta, nu, tau = run.eta, run.nu, run.tau
    out = {}
    if nu is not None:
        ed = rda.scope.velocities_to_earth(eta, nu)
        back = rda.scope.velocities_to_body(eta, ed)
        out["velocity"] = {"body": nu[:, :3], "earth": ed[:, :3], "round_trip": float(np.max(np.abs(back - nu)))}
    if tau is not None:
        fn = rda.scope.forces_to_earth(eta, tau)
        back = rda.scope.forces_to_body(eta, fn)
        out["force"] = {"body": tau[:, :3], "earth": fn[:, :3], "round_trip": float(np.max(np.abs(back - tau)))}
    return out


def compare_job(runs, dofs, reference=0, frame_run=0, report=None, cancel=None):
    """Worker: compare ``runs`` ([(label, csv text)]) on ``dofs``; yield the plot data, metrics and frames."""
    if not runs:
        raise InputError("Add at least one run (simulated or uploaded) to compare")
    if len(runs) > MAX_RUNS:
        raise InputError(f"At most {MAX_RUNS} runs are compared at once, got {len(runs)}")
    unknown = [d for d in dofs if d not in DOFS]
    if not dofs or unknown:
        raise InputError(f"Choose DOFs among {', '.join(DOFS)}" + (f"; unknown: {unknown}" if unknown else ""))
    parsed = [_parse(label, text) for label, text in runs]
    grid = _grid(parsed)
    cmp = rda.scope.compare(parsed, dofs=dofs, labels=[label for label, _ in runs], t=grid, reference=reference)
    values, diffs, units = {}, {}, {}
    for d in cmp.dofs:
        units[d], v = _display(d, cmp.units[d], cmp.values[d])
        _, dd = _display(d, cmp.units[d], cmp.differences[d])
        values[d], diffs[d] = v.tolist(), dd.tolist()
    rows = []
    for d in cmp.dofs:
        for k, label in enumerate(cmp.labels):
            m, dm = cmp.metrics[k][d], cmp.difference_metrics[k][d]
            unit, (mx, rms, iae) = _display(d, cmp.units[d], [dm["max"], dm["rms"], m["IAE"]])
            rows.append({"dof": d, "run": label, "index": k, "overshoot": float(m["overshoot"]),
                         "settling_time": float(m["settling_time"]), "IAE": float(iae), "max_diff": float(mx),
                         "rms_diff": float(rms), "unit": unit})
    run = parsed[frame_run]
    k = np.unique(np.round(np.linspace(0, len(run.t) - 1, min(len(run.t), GRID_POINTS))).astype(int))
    frames = {kind: {"body": f["body"][k].tolist(), "earth": f["earth"][k].tolist(), "round_trip": f["round_trip"]}
              for kind, f in _frames(run).items()}
    yield {"t": cmp.t.tolist(), "labels": list(cmp.labels), "dofs": list(cmp.dofs), "values": values,
           "differences": diffs, "units": units, "reference": int(cmp.reference), "metrics": rows,
           "frames": {"t": run.t[k].tolist(), "label": runs[frame_run][0], "samples": int(len(run.t)), **frames},
           "csv": cmp.to_csv()}


__all__ = ["RunSpec", "run_job", "check_job", "compare_job", "MAX_RUNS", "GRID_POINTS", "DOFS"]
