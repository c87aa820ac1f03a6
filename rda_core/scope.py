"""Scope utilities (the paper's Section 3.6): Euler transformation, six-DOF comparison, output scope.

Body <-> earth (NED) transformation of any run's velocities and forces, from
the run's attitude eta and the kinematics of :mod:`rda_core.kinematics`
(Fossen 2021, eqs. 2.18-2.41)::

    eta' = J(eta) nu            velocities_to_earth / velocities_to_body (J^-1: R^T and T(Theta)^-1)
    f_n  = R(Theta) f_b         forces_to_earth / forces_to_body (forces and moments as NED vectors)

The six-DOF comparison of several runs, from results or from CSV files
written by :meth:`SimulationResult.to_csv`::

    cmp = rda.scope.compare([res_a, "run_b.csv"], dofs=("x", "z", "psi"))
    cmp.t, cmp.values["z"], cmp.differences["z"], cmp.metrics[1]["z"], cmp.table()

and :func:`signal`, a run's signal in another unit (:mod:`rda_core.units`).
"""

import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rda_core import kinematics as K
from rda_core import units as U
from rda_core.control.metrics import step_metrics
from rda_core.errors import ConfigurationError, UnknownSignalError
from rda_core.names import ETA_NAMES, NU_NAMES


# ---------------------------------------------------------------------- body <-> earth
def _eta_of(source):
    eta = source.eta if hasattr(source, "eta") else source
    eta = np.atleast_2d(np.asarray(eta, dtype=float))
    if eta.shape[1] != 6:
        raise ConfigurationError(f"eta must be (n, 6) [m, rad], got shape {eta.shape}")
    return eta


def _pairs(eta, vec, name):
    vec = np.atleast_2d(np.asarray(vec, dtype=float))
    if vec.shape != eta.shape:
        raise ConfigurationError(f"{name} must be (n, 6) like eta {eta.shape}, got {vec.shape}")
    return vec


def _R(eta):
    return np.array([K.Rzyx(*e[3:6]) for e in eta])


def _T(eta):
    return np.array([K.Tzyx(e[3], e[4]) for e in eta])


def velocities_to_earth(run, nu=None):
    """``eta' = J(eta) nu`` (n, 6): NED velocities [m/s] and Euler-angle rates [rad/s] of a run.

    ``run`` is a result (its eta and nu) or an eta array (n, 6) with ``nu``.
    Raises :class:`~rda_core.SingularityError` at theta = +-90 deg.
    """
    eta = _eta_of(run)
    nu = _pairs(eta, run.nu if nu is None else nu, "nu")
    out = np.empty_like(nu)
    out[:, :3] = np.einsum("kij,kj->ki", _R(eta), nu[:, :3])
    out[:, 3:] = np.einsum("kij,kj->ki", _T(eta), nu[:, 3:])
    return out


def velocities_to_body(eta, eta_dot):
    """``nu = J(eta)^-1 eta'`` (n, 6): the inverse of :func:`velocities_to_earth`."""
    eta = _eta_of(eta)
    ed = _pairs(eta, eta_dot, "eta_dot")
    out = np.empty_like(ed)
    out[:, :3] = np.einsum("kji,kj->ki", _R(eta), ed[:, :3])
    out[:, 3:] = np.linalg.solve(_T(eta), ed[:, 3:, None])[..., 0]
    return out


def forces_to_earth(run, tau=None):
    """Body forces and moments (n, 6) [N, N m] as NED vectors ``[R F, R M]`` (default: the run's tau)."""
    eta = _eta_of(run)
    tau = _pairs(eta, run.tau if tau is None else tau, "tau")
    R = _R(eta)
    return np.concatenate([np.einsum("kij,kj->ki", R, tau[:, :3]), np.einsum("kij,kj->ki", R, tau[:, 3:])], 1)


def forces_to_body(eta, tau_ned):
    """NED forces and moments (n, 6) in body axes ``[R^T F, R^T M]``: the inverse of :func:`forces_to_earth`."""
    eta = _eta_of(eta)
    f = _pairs(eta, tau_ned, "tau_ned")
    R = _R(eta)
    return np.concatenate([np.einsum("kji,kj->ki", R, f[:, :3]), np.einsum("kji,kj->ki", R, f[:, 3:])], 1)


# ---------------------------------------------------------------------- runs from CSV
class Run:
    """A run read back from a CSV of :meth:`SimulationResult.to_csv` (header ``name [unit]``).

    ``run["z"]``, ``run.units("z")``, ``run.t``, ``run.names``, ``run.eta``, ``run.nu``, ``run.tau``.
    """

    def __init__(self, names, units, data, label=""):
        self.names, self._units = tuple(names), tuple(units)
        self._data = np.asarray(data, dtype=float)
        self._index = {n: i for i, n in enumerate(self.names)}
        self.label = label
        if "t" not in self._index:
            raise ConfigurationError("a run needs a time column 't [s]'")
        self.t = self._data[:, self._index["t"]]

    def __getitem__(self, name):
        if name not in self._index:
            raise UnknownSignalError(f"no signal {name!r} in {self.label or 'the run'}; available: "
                                     f"{', '.join(self.names)}")
        return self._data[:, self._index[name]]

    def units(self, name):
        self[name]
        return self._units[self._index[name]]

    def _block(self, names):
        return np.column_stack([self[n] for n in names]) if all(n in self._index for n in names) else None

    @property
    def eta(self):
        return self._block(ETA_NAMES)

    @property
    def nu(self):
        return self._block(NU_NAMES)

    @property
    def tau(self):
        return self._block(("X", "Y", "Z", "K", "M", "N"))

    @property
    def state_names(self):
        return self.names


_HEADER = re.compile(r"^\s*(.*?)\s*\[(.*)\]\s*$")


def load_csv(source, label=None):
    """A :class:`Run` from a CSV path or text written by :meth:`SimulationResult.to_csv`."""
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source):
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigurationError(f"cannot read run {str(path)!r}: {exc.strerror or exc}") from None
        label = label or path.stem
    elif isinstance(source, str):
        text = source
    else:
        raise ConfigurationError(f"a CSV run is a path or CSV text, got {type(source).__name__}")
    lines = text.splitlines()
    if len(lines) < 3:
        raise ConfigurationError(f"run {label or ''!s}: a CSV needs a header and at least 2 rows")
    names, units = [], []
    for col in lines[0].split(","):
        m = _HEADER.match(col)
        if not m:
            raise ConfigurationError(f"CSV header column {col!r} is not 'name [unit]'")
        names.append(m.group(1))
        units.append(m.group(2))
    try:
        data = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise ConfigurationError(f"run {label or ''!s}: bad CSV data ({exc})") from None
    if data.shape[1] != len(names):
        raise ConfigurationError(f"CSV rows have {data.shape[1]} values, the header {len(names)} names")
    return Run(names, units, data, label or "")


def _as_run(obj, k):
    if isinstance(obj, (str, Path)):
        return load_csv(obj)
    if hasattr(obj, "t") and hasattr(obj, "__getitem__"):
        return obj
    raise ConfigurationError(f"run {k}: a SimulationResult, a scope.Run or a CSV path/text, got "
                             f"{type(obj).__name__}")


# ---------------------------------------------------------------------- output scope
def signal(run, name, unit=None):
    """``(t, values, unit)``: a signal of a run, converted to ``unit`` (:func:`rda_core.units.convert`)."""
    run = _as_run(run, 0)
    values = np.asarray(run[name], dtype=float)
    own = run.units(name)
    if unit is None or unit == own:
        return np.asarray(run.t), values, own
    return np.asarray(run.t), U.convert(values, own, unit), unit


# ---------------------------------------------------------------------- six-DOF comparison
@dataclass
class Comparison:
    """Runs resampled on one time grid (:func:`compare`).

    Attributes
    ----------
    t : ndarray (m,)  [s]
    labels : list of str
    dofs : tuple of str
    values : dict  dof -> (n_runs, m)
    differences : dict  dof -> (n_runs, m), run minus the reference run (angles wrapped to [-pi, pi))
    metrics : list of dict  per run, dof -> step metrics (:func:`rda_core.control.metrics.step_metrics`)
        against its set point ``<dof>_d`` when the run has one, else against its final value
    difference_metrics : list of dict  per run, dof -> ``{"max": max |d|, "rms": RMS of d}``
    units : dict  dof -> unit
    reference : int
    """

    t: np.ndarray
    labels: list
    dofs: tuple
    values: dict
    differences: dict
    metrics: list
    difference_metrics: list
    units: dict
    reference: int = 0
    setpoints: dict = field(default_factory=dict)

    def table(self):
        """Plain-text table: per DOF and run, overshoot, settling, IAE, max and RMS difference."""
        lines = [f"{'dof':6s} {'run':16s} {'overshoot %':>12s} {'settling s':>11s} {'IAE':>10s} "
                 f"{'max |diff|':>11s} {'RMS diff':>10s}"]
        for d in self.dofs:
            for k, lab in enumerate(self.labels):
                m, dm = self.metrics[k][d], self.difference_metrics[k][d]
                lines.append(f"{d:6s} {lab[:16]:16s} {m['overshoot']:12.4g} {m['settling_time']:11.4g} "
                             f"{m['IAE']:10.4g} {dm['max']:11.4g} {dm['rms']:10.4g}")
        return "\n".join(lines)

    def to_csv(self):
        """CSV of the resampled values and differences (header ``name [unit]``)."""
        cols = [("t", "s", self.t)]
        for d in self.dofs:
            for k, lab in enumerate(self.labels):
                cols.append((f"{d} {lab}", self.units[d], self.values[d][k]))
            for k, lab in enumerate(self.labels):
                if k != self.reference:
                    cols.append((f"{d} {lab} - {self.labels[self.reference]}", self.units[d], self.differences[d][k]))
        head = ",".join(f"{n} [{u}]" for n, u, _ in cols)
        data = np.column_stack([c for _, _, c in cols])
        return head + "\n" + "\n".join(",".join(repr(float(v)) for v in row) for row in data) + "\n"


def compare(runs, dofs=ETA_NAMES, labels=None, t=None, reference=0, band=0.02):
    """Compare DOFs of several runs on a common time grid.

    Parameters
    ----------
    runs : sequence
        :class:`SimulationResult`, :class:`Run`, or CSV paths/texts of ``to_csv``.
    dofs : sequence of str
        Signals to compare (any signal name of the runs: ``x``, ``psi``, ``u``, ``F_T1``, ...).
    labels : sequence of str, optional
    t : array_like, optional
        The common grid [s]; default the overlap of the runs' times with as
        many points as the longest run has there.
    reference : int
        Index of the run the differences are taken against.
    band : float
        Settling band of the step metrics.
    """
    runs = [_as_run(r, k) for k, r in enumerate(runs)]
    if len(runs) < 1:
        raise ConfigurationError("compare needs at least one run")
    if not 0 <= int(reference) < len(runs):
        raise ConfigurationError(f"reference must index one of the {len(runs)} runs, got {reference}")
    labels = list(labels) if labels is not None else \
        [getattr(r, "label", "") or f"run {k + 1}" for k, r in enumerate(runs)]
    if len(labels) != len(runs):
        raise ConfigurationError(f"{len(labels)} labels for {len(runs)} runs")
    dofs = tuple(dofs)
    t0, t1 = max(float(r.t[0]) for r in runs), min(float(r.t[-1]) for r in runs)
    if t is None:
        if not t1 > t0:
            raise ConfigurationError(f"the runs' times do not overlap ({t0:g} s to {t1:g} s)")
        m = max(int(np.sum((r.t >= t0) & (r.t <= t1))) for r in runs)
        grid = np.linspace(t0, t1, max(m, 2))
    else:
        grid = np.asarray(t, dtype=float)
        if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0) or grid[0] < t0 or grid[-1] > t1:
            raise ConfigurationError(f"t must be increasing times within the runs' overlap [{t0:g}, {t1:g}] s")
    values, diffs, units, sps = {}, {}, {}, {}
    for d in dofs:
        angle = d in ETA_NAMES[3:]
        rows, srows = [], []
        for r in runs:
            y = np.asarray(r[d], dtype=float)
            rows.append(np.interp(grid, r.t, np.unwrap(y) if angle else y))
            try:
                srows.append(np.interp(grid, r.t, np.asarray(r[f"{d}_d"], dtype=float)))
            except (UnknownSignalError, KeyError):
                srows.append(None)
        units[d] = runs[0].units(d)
        values[d] = np.array(rows)
        delta = values[d] - values[d][reference]
        diffs[d] = (delta + math.pi) % (2 * math.pi) - math.pi if angle else delta
        sps[d] = srows
    metrics, dmetrics = [], []
    for k in range(len(runs)):
        mk, dk = {}, {}
        for d in dofs:
            r = sps[d][k] if sps[d][k] is not None else values[d][k][-1]
            mk[d] = step_metrics(grid, values[d][k], r, band=band)
            dd = diffs[d][k]
            dk[d] = {"max": float(np.max(np.abs(dd))), "rms": float(np.sqrt(np.mean(dd * dd)))}
        metrics.append(mk)
        dmetrics.append(dk)
    return Comparison(t=grid, labels=labels, dofs=dofs, values=values, differences=diffs, metrics=metrics,
                      difference_metrics=dmetrics, units=units, reference=int(reference), setpoints=sps)


__all__ = ["velocities_to_earth", "velocities_to_body", "forces_to_earth", "forces_to_body", "Run", "load_csv",
           "signal", "Comparison", "compare"]
