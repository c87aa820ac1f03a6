"""Least-squares identification of a DOF's linear and quadratic damping from logged runs.

Model of one body DOF (SNAME signs, ``X_u <= 0``, ``X_uu <= 0``)::

    m nu' = tau + d1 nu + d2 |nu| nu            (m = M_ii with added mass)

fitted in its **integral form** over consecutive windows ``[t_a, t_b]`` of each
run, so the logged velocity is never differentiated (no noise amplification)::

    m (nu_b - nu_a) - int tau = d1 int nu + d2 int |nu| nu      (trapezoid rule)

With ``mass=None`` the mass is a third unknown (the runs must then contain
forced motion: constant-thrust steps); free-decay runs (``tau = 0``) with a
known mass identify the damping alone.  Ordinary least squares over all
windows of all runs gives the values, their standard errors
``sqrt(diag(s^2 (X'X)^-1))`` and 95 % intervals (t distribution), and the
residuals per window [N s].  The model neglects the couplings to the other
DOFs (Coriolis, restoring): runs in surge, sway, heave or yaw of a vehicle
with ``W = B`` satisfy it; roll and pitch have a restoring moment it lacks.

Logged runs as CSV (or a DataFrame)
-----------------------------------
One header row, then one row per sample.  Columns, found by name (a unit in
``[...]`` or ``(...)`` after the name is checked, then ignored):

=============  ==========================================  =================================
column         meaning                                     units accepted
=============  ==========================================  =================================
``t``          time (also ``time``, any case)              s
``u`` ...      the DOF's velocity (``u v w p q r``)        m/s (u, v, w); rad/s (p, q, r)
``X`` ...      generalised force on it (``X Y Z K M N``)   N (X, Y, Z); N m (K, M, N)
``run``        optional: run label; rows of one run        --
               together (steps and free decays in one file)
=============  ==========================================  =================================

DOF and force names are case-sensitive (``U`` is a speed, ``u`` surge
velocity).  ``SimulationResult.to_csv`` files qualify.  A column that matches
twice (``u`` and ``u [m/s]``), a unit other than those above (``u [km/h]``),
a value that is not a finite number, or a time that does not increase is
refused with a message naming the column (and the row).
"""

import io
import math
import os
import re

import numpy as np

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError
from rda_core.names import NU_NAMES, TAU_NAMES

_LINEAR = {"u": "X_u", "v": "Y_v", "w": "Z_w", "p": "K_p", "q": "M_q", "r": "N_r"}
_QUAD = {"u": "X_uu", "v": "Y_vv", "w": "Z_ww", "p": "K_pp", "q": "M_qq", "r": "N_rr"}
#: unit spellings accepted per quantity (compared without spaces)
_UNITS = {"s": ("s", "sec"), "m/s": ("m/s", "ms^-1", "ms-1", "m.s^-1", "m.s-1"),
          "rad/s": ("rad/s", "rads^-1", "rads-1", "rad.s^-1", "rad.s-1"), "N": ("N",),
          "N m": ("Nm", "N*m", "N.m", "N\u00b7m")}
#: most rows and columns of one log
MAX_ROWS = 2_000_000
MAX_COLUMNS = 500
_LABEL = re.compile(r"^(?P<name>.*?)\s*(?:\[(?P<u1>[^\]]*)\]|\((?P<u2>[^)]*)\))?\s*$", re.DOTALL)


class DampingFit:
    """What :func:`fit_damping` returns.

    Attributes
    ----------
    dof : str
    linear, quadratic : float  d1 (``X_u``), d2 (``X_uu``) in SNAME signs (negative for damping)
    mass : float  the mass used or fitted [kg or kg m^2]
    names : tuple  e.g. ("X_u", "X_uu") (plus "mass" when fitted)
    values, std : dict  name -> value, standard error
    ci95 : dict  name -> (low, high)
    residuals : ndarray  per window [N s or N m s]
    window_time : ndarray  mid-time of each window [s]
    window_run : ndarray  index of each window's run (0 = the first run)
    runs : int
    rms : float
    n_windows : int
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return (f"<DampingFit {self.dof}: {self.names[0]} = {self.linear:.5g}, {self.names[1]} = {self.quadratic:.5g}, "
                f"mass {self.mass:.5g}, {self.n_windows} windows>")

    def rows(self, true=None):
        """The fitted values as a list of dicts: name, value, standard error, 95 % interval (and ``true``)."""
        out = []
        for n in self.names:
            row = {"coefficient": n, "value": self.values[n], "std": self.std[n], "ci95 low": self.ci95[n][0],
                   "ci95 high": self.ci95[n][1]}
            if true is not None and n in true:
                row["true"] = float(true[n])
                row["error [%]"] = 100.0 * (self.values[n] - true[n]) / abs(true[n]) if true[n] else math.nan
            out.append(row)
        return out

    def to_dataframe(self, true=None):
        import pandas as pd
        return pd.DataFrame(self.rows(true))


# ---------------------------------------------------------------------------- logs
def _quantity(dof):
    i = NU_NAMES.index(dof)
    return ("m/s", "N") if i < 3 else ("rad/s", "N m")


def _split_label(label):
    m = _LABEL.match(str(label).strip())
    unit = m.group("u1") if m.group("u1") is not None else m.group("u2")
    return m.group("name").strip(), None if unit is None else unit.strip()


def _find(columns, role, matches, unit_kind, required=True):
    """The one column whose name ``matches``; its unit checked against ``unit_kind`` (None: any)."""
    found = [(c, unit) for c in columns for name, unit in [_split_label(c)] if matches(name)]
    if not found:
        if not required:
            return None
        shown = ", ".join(repr(str(c))[:60] for c in list(columns)[:20])
        raise ConfigurationError(f"log: no column {role!r}; the columns are {shown}"
                                 + (" ..." if len(columns) > 20 else ""))
    if len(found) > 1:
        raise ConfigurationError(f"log: columns {str(found[0][0])!r:.60} and {str(found[1][0])!r:.60} both name "
                                 f"{role!r}; keep one")
    col, unit = found[0]
    if unit is not None and unit_kind is not None and unit.replace(" ", "") not in _UNITS[unit_kind]:
        raise ConfigurationError(f"log: column {str(col)!r:.60} has the unit {unit!r:.30}; {role!r} must be in "
                                 f"{unit_kind}")
    return col


def _numbers(frame, col):
    import pandas as pd
    raw = frame[col]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        raise ConfigurationError(f"log: column {str(col)!r:.60}, row {k + 1}: {str(raw.iloc[k])!r:.40} is not a "
                                 "finite number")
    return values


def read_log(source):
    """A logged run from a CSV file: a path, or the file's text (``io.StringIO``), as a DataFrame.

    Parameters
    ----------
    source : str, os.PathLike or io.StringIO
        A path, or the CSV text in a ``StringIO`` (see the module notes for the columns).

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    ConfigurationError
        Not a file, not CSV, more than :data:`MAX_ROWS` rows or :data:`MAX_COLUMNS` columns.
    """
    import pandas as pd
    what = "the uploaded text" if isinstance(source, io.StringIO) else repr(str(source))[:200]
    if not isinstance(source, io.StringIO):
        if not isinstance(source, (str, os.PathLike)) or not os.path.isfile(source):
            raise ConfigurationError(f"log: no such file {str(source)!r:.200}")
    try:
        frame = pd.read_csv(source, nrows=MAX_ROWS + 1, skipinitialspace=True, low_memory=False)
    except (ValueError, OSError, UnicodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigurationError(f"log: cannot read {what} as CSV ({reason[:200]})") from None
    if frame.shape[1] > MAX_COLUMNS:
        raise ConfigurationError(f"log: {frame.shape[1]} columns; RDA reads at most {MAX_COLUMNS}")
    if frame.shape[0] > MAX_ROWS:
        raise ConfigurationError(f"log: more than {MAX_ROWS:,} rows; RDA reads at most {MAX_ROWS:,}")
    return frame


def _runs_of(log, dof, force, time_column):
    """[(t, nu, tau), ...] of one log (a run column splits a table into runs)."""
    from rda_core.simulation import SimulationResult
    if isinstance(log, SimulationResult):
        t = np.asarray(log.t, dtype=float)
        nu = np.asarray(log[dof], dtype=float)
        tau = np.full_like(t, float(force)) if Arg.is_real(force) else np.asarray(log[force], dtype=float)
        return [(t, nu, tau)]
    import pandas as pd
    if isinstance(log, (str, os.PathLike, io.StringIO)):
        log = read_log(log)
    if not isinstance(log, pd.DataFrame):
        raise ConfigurationError("log must be a SimulationResult, a pandas DataFrame, a CSV path or a list of them, "
                                 f"got {type(log).__name__}")
    v_unit, f_unit = _quantity(dof)
    if time_column == "t":
        t_col = _find(log.columns, "t", lambda n: n.lower() in ("t", "time"), "s")
    else:
        t_col = _find(log.columns, time_column, lambda n: n == time_column, "s")
    v_col = _find(log.columns, dof, lambda n: n == dof, v_unit)
    f_col = None if Arg.is_real(force) else _find(log.columns, force, lambda n: n == force, f_unit)
    r_col = _find(log.columns, "run", lambda n: n.lower() == "run", None, required=False)
    t, nu = _numbers(log, t_col), _numbers(log, v_col)
    tau = np.full_like(t, float(force)) if f_col is None else _numbers(log, f_col)
    if r_col is None:
        return [(t, nu, tau)]
    labels = log[r_col].astype(str).to_numpy()
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    return [(t[inverse == k], nu[inverse == k], tau[inverse == k]) for k in np.argsort(first)]


def _cumtrapz(t, f):
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])


# ---------------------------------------------------------------------------- fit
def fit_damping(log, dof="u", *, force=None, mass=None, window=10, time_column="t"):
    """Fit linear and quadratic damping of one DOF from logged runs (see the module notes).

    Parameters
    ----------
    log : SimulationResult, pandas.DataFrame, CSV path, io.StringIO, or a list of them
        One or more runs: time, the DOF's velocity and the generalised force on it (the
        module notes give the CSV columns; a ``run`` column holds several runs in one table).
    dof : str  "u", "v", "w", "p", "q" or "r"
    force : str or float, optional
        Force column (default the DOF's tau component, ``"X"`` for ``"u"``) or a constant
        (``0.0`` for free-decay logs without a force column) [N or N m].
    mass : float, optional
        Known ``M_ii`` (rigid body + added mass) [kg or kg m^2]; ``None`` fits it too.
    window : int  samples per integration window (>= 1)
    time_column : str

    Returns
    -------
    DampingFit

    Raises
    ------
    ConfigurationError
        A bad argument or log (the message names the column and the row).
    """
    from scipy.stats import t as student

    if not isinstance(dof, str) or dof not in NU_NAMES:
        raise ConfigurationError(f"dof must be one of {', '.join(NU_NAMES)}, got {dof!r:.40}")
    if force is None:
        force = TAU_NAMES[NU_NAMES.index(dof)]
    elif not (isinstance(force, str) or Arg.is_real(force)):
        raise ConfigurationError(f"force must be a column name or a number, got {force!r:.40}")
    if Arg.is_real(force):
        force = Arg.real("force", force)
    if mass is not None:
        mass = Arg.real("mass", mass, low=0.0, low_open=True)
    if not isinstance(time_column, str):
        raise ConfigurationError(f"time_column must be a column name, got {time_column!r:.40}")
    window = Arg.count("window", window, 1, 10 ** 9)
    logs = list(log) if isinstance(log, (list, tuple)) else [log]
    if not logs:
        raise ConfigurationError("log: give at least one run")
    runs = [run for item in logs for run in _runs_of(item, dof, force, time_column)]
    rows, ys, mids, owners = [], [], [], []
    for k, (t, nu, tau) in enumerate(runs):
        if t.size < 2 or np.any(np.diff(t) <= 0):
            bad = "" if t.size < 2 else f" (row {int(np.argmax(np.diff(t) <= 0)) + 2} of run {k + 1})"
            raise ConfigurationError(f"log: the time column must increase, with at least 2 samples per run{bad}")
        I_nu, I_q, I_tau = _cumtrapz(t, nu), _cumtrapz(t, np.abs(nu) * nu), _cumtrapz(t, tau)
        edges = np.arange(0, t.size, window)
        if edges[-1] != t.size - 1:
            edges = np.append(edges, t.size - 1)
        a, b = edges[:-1], edges[1:]
        d_nu, d_I, d_q, d_tau = nu[b] - nu[a], I_nu[b] - I_nu[a], I_q[b] - I_q[a], I_tau[b] - I_tau[a]
        if mass is None:    # int tau = m dnu - d1 int nu - d2 int |nu| nu
            rows.append(np.column_stack([-d_I, -d_q, d_nu]))
            ys.append(d_tau)
        else:               # m dnu - int tau = d1 int nu + d2 int |nu| nu
            rows.append(np.column_stack([d_I, d_q]))
            ys.append(mass * d_nu - d_tau)
        mids.append(0.5 * (t[a] + t[b]))
        owners.append(np.full(a.size, k))
    X, y = np.vstack(rows), np.concatenate(ys)
    p = X.shape[1]
    if X.shape[0] <= p:
        raise ConfigurationError(f"log: {X.shape[0]} windows are too few for {p} unknowns (use a smaller window)")
    if mass is None and not np.any(np.abs(y) > 0):
        raise ConfigurationError("log: with mass=None the runs need forced motion (constant-thrust steps); "
                                 "free-decay runs alone identify the damping only with a known mass=")
    scale = np.maximum(np.abs(X).max(axis=0), 1e-300)
    Xs = X / scale
    if np.linalg.matrix_rank(Xs, tol=1e-10 * max(Xs.shape)) < p:
        what = "with mass=None the runs need forced motion (constant-thrust steps)" if mass is None else \
            "the runs need motion in this DOF"
        raise ConfigurationError(f"log: the data cannot separate the coefficients: {what}")
    beta_s, *_ = np.linalg.lstsq(Xs, y, rcond=None)
    beta = beta_s / scale
    resid = y - X @ beta
    dof_res = X.shape[0] - p
    s2 = float(resid @ resid) / dof_res
    cov = s2 * np.linalg.inv(Xs.T @ Xs) / np.outer(scale, scale)
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    q = float(student.ppf(0.975, dof_res))
    names = (_LINEAR[dof], _QUAD[dof]) + (("mass",) if mass is None else ())
    values = dict(zip(names, map(float, beta)))
    return DampingFit(dof=dof, linear=values[names[0]], quadratic=values[names[1]],
                      mass=values["mass"] if mass is None else mass, names=names, values=values,
                      std=dict(zip(names, map(float, std))),
                      ci95={n: (float(v - q * e), float(v + q * e)) for n, v, e in zip(names, beta, std)},
                      residuals=resid, window_time=np.concatenate(mids), window_run=np.concatenate(owners),
                      runs=len(runs), rms=float(math.sqrt(np.mean(resid ** 2))), n_windows=int(X.shape[0]))


# ---------------------------------------------------------------------------- a vehicle's runs
def vehicle_damping(vehicle, dof):
    """A matrix vehicle's own damping coefficients and ``M_ii`` of one DOF (what a fit should find).

    Returns
    -------
    dict
        ``{"X_u": ..., "X_uu": ..., "mass": ...}`` (SNAME signs: ``X_u = -D_lin[0, 0]``).

    Raises
    ------
    ConfigurationError
        ``dof`` unknown, or the vehicle has no diagonal damping matrices (``D_lin``, ``D_quad``, ``M``).
    """
    if not isinstance(dof, str) or dof not in NU_NAMES:
        raise ConfigurationError(f"dof must be one of {', '.join(NU_NAMES)}, got {dof!r:.40}")
    i = NU_NAMES.index(dof)
    try:
        d1 = -float(np.asarray(vehicle.D_lin, dtype=float)[i, i])
        d2 = -float(np.asarray(vehicle.D_quad, dtype=float).reshape(-1)[i])
        m = float(np.asarray(vehicle.M, dtype=float)[i, i])
    except (AttributeError, IndexError, TypeError, ValueError):
        raise ConfigurationError(f"vehicle: {type(vehicle).__name__} has no linear + quadratic damping per DOF "
                                 "(a matrix vehicle has D_lin, D_quad and M)") from None
    return {_LINEAR[dof]: d1, _QUAD[dof]: d2, "mass": m}


def damping_runs(vehicle, dof="u", *, forces=None, decay=None, duration=5.0, dt=0.01, noise=0.0, seed=None,
                 progress=None, cancel=None):
    """Logged runs of a vehicle for :func:`fit_damping`: constant-force steps from rest and one free decay.

    Each step applies a constant generalised force to ``dof`` alone (as an external body force,
    the thrusters idle); the free decay starts at ``nu_dof = decay`` without force.  The runs are
    :func:`rda_core.simulate` (RK4, step 5 ms), sampled every ``dt``.

    Parameters
    ----------
    vehicle : a matrix vehicle (``rda.vehicles.load``)
    dof : str  "u", "v", "w", "p", "q" or "r"
    forces : sequence of float, optional
        The steps' forces [N or N m]; default the forces that hold 0.2, 0.5 and -0.35 (m/s or
        rad/s) against the vehicle's own damping.  Empty: no steps.
    decay : float, optional
        Start velocity of the free decay [m/s or rad/s]; default 0.5; 0 or None with ``forces``
        given: no free decay.
    duration : float  length of each run [s] (0.1 .. 600)
    dt : float  sampling interval [s] (0.005 .. 1, at most duration / 10)
    noise : float  standard deviation of white noise added to the logged velocity
    seed : int or None
    progress : callable, optional  ``progress(fraction)``
    cancel : threading.Event, optional

    Returns
    -------
    pandas.DataFrame
        Columns ``run``, ``t [s]``, the velocity (``u [m/s]``) and the force (``X [N]``), the
        format :func:`fit_damping` reads from CSV.
    """
    import pandas as pd

    from rda_core.errors import SimulationCancelled
    from rda_core.simulation import simulate

    true = vehicle_damping(vehicle, dof)
    i = NU_NAMES.index(dof)
    v_unit, f_unit = _quantity(dof)
    d1, d2 = true[_LINEAR[dof]], true[_QUAD[dof]]
    if forces is None:
        forces = [-(d1 * v + d2 * abs(v) * v) for v in (0.2, 0.5, -0.35)]
        decay = 0.5 if decay is None else decay
    forces = [Arg.real(f"forces[{k}]", f, low=-1e7, high=1e7) for k, f in enumerate(Arg.array("forces", forces)
                                                                                    .reshape(-1).tolist())]
    decay = 0.0 if decay is None else Arg.real("decay", decay, low=-100.0, high=100.0)
    duration = Arg.real("duration", duration, low=0.1, high=600.0, unit="s")
    dt = Arg.real("dt", dt, low=0.005, high=min(1.0, duration / 10), unit="s")
    noise = Arg.real("noise", noise, low=0.0, high=1e3)
    progress = Arg.callback("progress", progress)
    cancel = Arg.callback("cancel", cancel, "is_set")
    plan = [(f, 0.0) for f in forces] + ([(0.0, decay)] if decay != 0 else [])
    if len(plan) < 1:
        raise ConfigurationError("forces: give at least one step force or a free decay speed")
    rng = np.random.default_rng(seed)
    n_in = len(vehicle.input_names)
    t_eval = np.arange(0.0, duration + dt / 2, dt)
    t_eval = t_eval[t_eval <= duration]
    frames = []
    for k, (f, v0) in enumerate(plan):
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"damping runs cancelled at run {k + 1} of {len(plan)}")
        tau = np.zeros(6)
        tau[i] = f
        x0 = np.array(vehicle.default_state(), dtype=float)
        x0[i] = v0
        res = simulate(vehicle, duration, x0, inputs=np.zeros(n_in), disturbance=lambda t, eta, nu, tau=tau: tau,
                       method="RK4", dt=min(0.005, dt), t_eval=t_eval)
        nu = np.asarray(res[dof], dtype=float)
        if noise > 0:
            nu = nu + noise * rng.standard_normal(nu.shape)
        frames.append(pd.DataFrame({"run": k + 1, "t [s]": res.t, f"{dof} [{v_unit}]": nu,
                                    f"{TAU_NAMES[i]} [{f_unit}]": np.asarray(res[TAU_NAMES[i]], dtype=float)}))
        if progress is not None:
            progress((k + 1) / len(plan))
    return pd.concat(frames, ignore_index=True)


__all__ = ["fit_damping", "DampingFit", "read_log", "vehicle_damping", "damping_runs"]
