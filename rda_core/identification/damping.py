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
residuals per window [N s].
"""

import math
import os

import numpy as np

from rda_core import arguments as Arg
from rda_core.errors import ConfigurationError
from rda_core.names import NU_NAMES, TAU_NAMES

_LINEAR = {"u": "X_u", "v": "Y_v", "w": "Z_w", "p": "K_p", "q": "M_q", "r": "N_r"}
_QUAD = {"u": "X_uu", "v": "Y_vv", "w": "Z_ww", "p": "K_pp", "q": "M_qq", "r": "N_rr"}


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
    rms : float
    n_windows : int
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def __repr__(self):
        return (f"<DampingFit {self.dof}: {self.names[0]} = {self.linear:.5g}, {self.names[1]} = {self.quadratic:.5g}, "
                f"mass {self.mass:.5g}, {self.n_windows} windows>")


def _column_map(columns):
    """Column name without its ``" [unit]"`` suffix -> original column."""
    out = {}
    for c in columns:
        name = str(c).split(" [")[0].strip()
        out.setdefault(name, c)
    return out


def _arrays(log, dof, force, time_column):
    """(t, nu, tau) of one run."""
    from rda_core.simulation import SimulationResult
    if isinstance(log, SimulationResult):
        t = np.asarray(log.t, dtype=float)
        nu = np.asarray(log[dof], dtype=float)
        if Arg.is_real(force):
            return t, nu, np.full_like(t, float(force))
        return t, nu, np.asarray(log[force], dtype=float)
    import pandas as pd
    if isinstance(log, (str, os.PathLike)):
        if not os.path.isfile(log):
            raise ConfigurationError(f"log: no such file {str(log)!r:.200}")
        try:
            log = pd.read_csv(log)
        except (ValueError, OSError, pd.errors.ParserError) as exc:
            raise ConfigurationError(f"log: cannot read {str(log)!r:.200} as CSV: {exc}") from exc
    if not isinstance(log, pd.DataFrame):
        raise ConfigurationError("log must be a SimulationResult, a pandas DataFrame, a CSV path or a list of them, "
                                 f"got {type(log).__name__}")
    cols = _column_map(log.columns)
    need = [time_column, dof] + ([] if Arg.is_real(force) else [force])
    missing = [c for c in need if c not in cols]
    if missing:
        raise ConfigurationError(f"log: no column {missing[0]!r}; the columns are {', '.join(map(str, cols))}")

    def col(name):
        values = pd.to_numeric(log[cols[name]], errors="coerce").to_numpy(dtype=float)
        if not np.all(np.isfinite(values)):
            raise ConfigurationError(f"log: column {name!r} holds values that are not finite numbers")
        return values
    t, nu = col(time_column), col(dof)
    tau = np.full_like(t, float(force)) if Arg.is_real(force) else col(force)
    return t, nu, tau


def _cumtrapz(t, f):
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])


def fit_damping(log, dof="u", *, force=None, mass=None, window=10, time_column="t"):
    """Fit linear and quadratic damping of one DOF from logged runs (see the module notes).

    Parameters
    ----------
    log : SimulationResult, pandas.DataFrame, CSV path, or a list of them (one per run)
        Columns named like ``SimulationResult.to_csv`` (``"u [m/s]"`` or ``"u"``): time, the
        DOF's velocity and the generalised force on it.
    dof : str  "u", "v", "w", "p", "q" or "r"
    force : str or float, optional
        Force column (default the DOF's tau component, ``"X"`` for ``"u"``) or a constant
        (``0.0`` for free-decay logs without a force column).
    mass : float, optional
        Known ``M_ii`` (rigid body + added mass); ``None`` fits it too.
    window : int  samples per integration window (>= 2)
    time_column : str

    Returns
    -------
    DampingFit
    """
    from scipy.stats import t as student

    if not isinstance(dof, str) or dof not in NU_NAMES:
        raise ConfigurationError(f"dof must be one of {', '.join(NU_NAMES)}, got {dof!r:.40}")
    if force is None:
        force = TAU_NAMES[NU_NAMES.index(dof)]
    elif not (isinstance(force, str) or Arg.is_real(force)):
        raise ConfigurationError(f"force must be a column name or a number, got {force!r:.40}")
    if mass is not None:
        mass = Arg.real("mass", mass, low=0.0, low_open=True)
    window = Arg.count("window", window, 1, 10 ** 9)
    runs = list(log) if isinstance(log, (list, tuple)) else [log]
    if not runs:
        raise ConfigurationError("log: give at least one run")
    rows, ys = [], []
    for run in runs:
        t, nu, tau = _arrays(run, dof, force, time_column)
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ConfigurationError("log: the time column must be increasing with at least 2 samples")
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
                      residuals=resid, rms=float(math.sqrt(np.mean(resid ** 2))), n_windows=int(X.shape[0]))


__all__ = ["fit_damping", "DampingFit"]
