"""Parameter grids: every combination of vehicle scalings, controllers, currents and set points.

``rda.sweep.grid(rov, ctrl, 100, scales={"damping": [0.7, 1, 1.3]}, controllers=[...],
currents=[...], setpoints=[...])`` runs the Cartesian product of the lists as rows of
one batched integration of the plant structure (:func:`rda_core.batch_simulation.integrate_rows`):
each row has its own vehicle parameters (scaled masses, damping, restoring lever, the
current), its own controller parameters (the controllers must share one law and its sizes,
e.g. ``ctrl.with_gains(...)`` variants) and its own set point.  Chunks of rows run on any
executor (:mod:`rda_core.executors`); the rows do not interact, so the result is the same
whatever the executor and chunking.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from rda_core import arguments as A
from rda_core.errors import ConfigurationError
from rda_core.names import ETA_NAMES

#: scalable groups of a matrix vehicle and what each scales
SCALES = {"mass": "M_RB and M_A", "added_mass": "M_A", "damping": "D_lin and D_quad",
          "restoring": "the lever r_B - r_G"}
#: most rows of one grid
MAX_POINTS = 1_000_000


@dataclass
class GridResult:
    """What :func:`grid` returns.

    Attributes
    ----------
    points : list of dict
        Per row: the scale factors, the controller's index, the current and the set point.
    t : ndarray (n_t,)  [s]
    x : ndarray (N, n_t, len(dofs))  the judged DOFs' trajectories
    dofs : tuple of str
    metrics : dict  dof -> {"overshoot", "settling_time", "steady_state_error", "IAE"}: arrays (N,)
    saturation_time : ndarray (N,)  [s]
    passed : ndarray (N,) of bool  every row against ``specs``
    specs : dict  ``max_overshoot`` [%], ``max_settling`` [s], ``max_saturation`` [-] (None: not judged)
    """

    points: list
    t: np.ndarray
    x: np.ndarray
    dofs: tuple
    metrics: dict
    saturation_time: np.ndarray
    passed: np.ndarray = None
    specs: dict = None

    def __len__(self):
        return len(self.points)

    def table(self, key="overshoot"):
        """Rows ``(point, {dof: metric})`` for one metric."""
        return [(p, {d: float(self.metrics[d][key][i]) for d in self.dofs}) for i, p in enumerate(self.points)]


def _vehicle_row(vehicle, scale, current):
    """The uncertain-vehicle law's parameters for one grid point (scalings, a current, no C bound).

    The layout is the matrix vehicle's (:mod:`rda_core.laws.vehicle`), with M_RB and M_A kept
    apart so that a current acts through the relative velocity exactly as in ``rda.simulate``.
    """
    from rda_core.laws import vehicle as L
    p = np.array(vehicle.parameters(current), dtype=float)
    fm, fa, fd = scale.get("mass", 1.0), scale.get("added_mass", 1.0), scale.get("damping", 1.0)
    M_RB = p[L.M_RB:L.M_RB + 36] * fm
    M_A = p[L.M_A:L.M_A + 36] * fm * fa
    p[L.M_RB:L.M_RB + 36], p[L.M_A:L.M_A + 36] = M_RB, M_A
    p[L.MINV:L.MINV + 36] = np.linalg.inv((M_RB + M_A).reshape(6, 6)).ravel()
    p[L.D_LIN:L.D_LIN + 36] *= fd
    p[L.D_QUAD:L.D_QUAD + 6] *= fd
    r_G = p[L.R_G:L.R_G + 3]
    p[L.R_B:L.R_B + 3] = r_G + (p[L.R_B:L.R_B + 3] - r_G) * scale.get("restoring", 1.0)
    return np.concatenate([p, np.zeros(14)])          # a = b = 0, s = 0, eta_d unused


def _scale_axes(scales):
    """``scales`` (group -> factors) checked: unknown groups and factors outside (0, 10] are refused."""
    scales = dict(scales or {})
    unknown = [k for k in scales if k not in SCALES]
    if unknown:
        raise ConfigurationError(f"scales: unknown group {unknown[0]!r}; choose from {', '.join(SCALES)}")
    axes = {k: [A.real(f"scales[{k!r}]", v, low=0.0, low_open=True, high=10.0) for v in vals]
            for k, vals in scales.items()}
    return axes


def scaled_vehicle(vehicle, scale, current=None):
    """The vehicle with one grid point's scalings (``{group: factor}``, :data:`SCALES`) as a vehicle block.

    Its law is the uncertain matrix vehicle's with no unmodelled force; its matrices
    (``M``, ``D_lin``, ``D_quad``, ``r_B``) are the scaled ones, which a model-based
    controller bound to it designs on.
    """
    from rda_core.batch_simulation import UncertainVehicle
    fm, fa, fd = scale.get("mass", 1.0), scale.get("added_mass", 1.0), scale.get("damping", 1.0)
    r_G = np.asarray(vehicle.r_G, dtype=float)
    mats = {"M": np.asarray(vehicle.M_RB) * fm + np.asarray(vehicle.M_A) * fm * fa,
            "D_lin": np.asarray(vehicle.D_lin) * fd, "D_quad": np.asarray(vehicle.D_quad) * fd,
            "W": float(vehicle.W), "B": float(vehicle.B), "r_G": r_G,
            "r_B": r_G + (np.asarray(vehicle.r_B, dtype=float) - r_G) * scale.get("restoring", 1.0)}
    label = ", ".join(f"{k} x{v:g}" for k, v in scale.items()) or "nominal"
    return UncertainVehicle(vehicle, _vehicle_row(vehicle, scale, current), label, mats)


def scaled_vehicles(vehicle, scales):
    """Every combination of ``scales`` (group -> list of factors [-]) as a vehicle (:func:`scaled_vehicle`).

    A grid of models for robust tuning: ``rda.tuning.tune(..., models=scaled_vehicles(rov,
    {"mass": [0.8, 1.2], "damping": [0.7, 1.3]}))``.
    """
    from rda_core.control import _base as B
    B.require_matrix_vehicle(vehicle, "rda.sweep.scaled_vehicles")
    axes = _scale_axes(scales)
    n = int(np.prod([len(v) for v in axes.values()]))
    if n > MAX_POINTS:
        raise ConfigurationError(f"scales: {n:,} combinations, more than {MAX_POINTS:,}; split them")
    return [scaled_vehicle(vehicle, dict(zip(axes, combo))) for combo in itertools.product(*axes.values())]


def _grid_chunk(task):
    """Rows ``start:stop`` of a grid (module level: picklable for process pools and Dask)."""
    from rda_core.batch_simulation import UncertainVehicle, batch_plant, integrate_rows
    from rda_core.robustness import _judge
    (vehicle, controllers, rows, t_final, dt, n_points, dofs, specs, start, stop) = task
    PV = np.array([_vehicle_row(vehicle, p["scale"], p["current"]) for p in rows])
    plants = {i: batch_plant(UncertainVehicle(vehicle, PV[0]), c) for i, c in enumerate(controllers)}
    plant = plants[0]
    _, pa, pd, _ = plant.parameters()
    PC = np.array([plants[p["controller"]].controller.parameters() for p in rows])
    R = np.array([p["setpoint"] for p in rows], dtype=float)
    br = integrate_rows(plant, (PV, pa, pd, PC), R, t_final, dt, n_points)
    idx = [br.state_names.index(d) for d in dofs]
    metrics = {d: {} for d in dofs}
    passed = np.ones(len(rows), dtype=bool)
    for k, p in enumerate(rows):            # each row is judged against its own set point
        m, ok = _judge(br.t, br.x[k:k + 1], br.state_names, np.asarray(p["setpoint"]), dofs,
                       br.saturation_time[k:k + 1], specs, t_final)
        passed[k] = ok[0]
        for d in dofs:
            for key, val in m[d].items():
                metrics[d].setdefault(key, []).append(float(val[0]))
    return {"start": start, "stop": stop, "x": br.x[:, :, idx], "t": br.t, "sat": br.saturation_time,
            "passed": passed,
            "metrics": {d: {k: np.array(v) for k, v in m.items()} for d, m in metrics.items()}}


def grid(vehicle, controller, t_final: float = 100.0, *, scales: dict | None = None, controllers: list | None = None,
         currents: list | None = None, setpoints: list | None = None,
         dofs=("x", "y", "z", "psi"), n_points=201, dt=None, executor=None, chunk_size=None, progress=None,
         cancel=None, specs=None, on_chunk=None):
    """Run every combination of the given lists as rows of one batched integration.

    Parameters
    ----------
    vehicle : MatrixVehicle
    controller : controller
        The design; used alone when ``controllers`` is None.
    t_final : float  [s]
    scales : dict, optional
        Group (:data:`SCALES`) -> list of factors [-] on the nominal vehicle.
    controllers : list of controllers, optional
        Variants sharing one law and its sizes (``controller.with_gains(...)``).
    currents : list of Current or None, optional
    setpoints : list of array_like (6,), optional  [m, rad]; default the paper's (0.5, 0, 1, 0, 0, 0)
    dofs : sequence of str  judged and returned DOFs
    n_points : int
    dt : float, optional  [s]; default :func:`rda_core.robustness.default_step` of the scale range
    executor, chunk_size, progress, cancel : see :func:`rda_core.robustness.monte_carlo`
    specs : dict, optional
        ``max_overshoot`` [%], ``max_settling`` [s], ``max_saturation`` [-] that
        ``passed`` judges (default none: every row passes).
    on_chunk : callable, optional
        ``on_chunk(part)`` as each chunk finishes: ``start``, ``stop`` (its rows),
        ``metrics`` (dof -> metric -> (stop - start,)), ``passed``, ``saturation_time``.

    Returns
    -------
    GridResult
    """
    from rda_core import executors as E
    from rda_core.control import _base as B
    from rda_core.robustness import default_step
    B.require_matrix_vehicle(vehicle, "rda.sweep.grid")
    axes = _scale_axes(scales)
    ctrls = list(controllers) if controllers is not None else [controller]
    if not ctrls:
        raise ConfigurationError("controllers must hold at least one controller")
    from rda_core.batch_simulation import batch_plant
    laws = {batch_plant(vehicle, c).controller.law for c in ctrls}
    if len(laws) != 1:
        raise ConfigurationError("controllers of one grid must share one law (use controller.with_gains(...))")
    curs = list(currents) if currents is not None else [None]
    sps = [A.array("setpoints", s, shape=(6,)).tolist() for s in (setpoints or [(0.5, 0, 1, 0, 0, 0)])]
    dofs = tuple(dofs)
    bad = [d for d in dofs if d not in ETA_NAMES]
    if bad:
        raise ConfigurationError(f"dofs: {bad[0]!r} is not one of {ETA_NAMES}")
    keys = list(axes)
    combos = itertools.product(*(axes[k] for k in keys), range(len(ctrls)), range(len(curs)), range(len(sps)))
    points = []
    for combo in combos:
        *factors, ic, iu, isp = combo
        points.append({"scale": dict(zip(keys, factors)), "controller": ic, "current": curs[iu],
                       "setpoint": sps[isp]})
        if len(points) > MAX_POINTS:
            raise ConfigurationError(f"the grid has more than {MAX_POINTS:,} points; split it")
    if dt is None:
        spread = {"M": max(abs(f - 1) for f in axes.get("mass", [1.0])),
                  "D": max(abs(f - 1) for f in axes.get("damping", [1.0]))}
        dt = default_step(vehicle, spread, controller=ctrls[0], setpoint=sps[0])
    n = len(points)
    chunk_size = (n if executor is None else E.default_chunk_size(n, executor)) if chunk_size is None else chunk_size
    spans = E.chunks(n, chunk_size)
    specs = {"max_overshoot": None, "max_settling": None, "max_saturation": None, **(specs or {})}
    tasks = [(vehicle, ctrls, points[a:b], float(t_final), dt, n_points, dofs, specs, a, b) for a, b in spans]

    def partial(i, part):
        if on_chunk is not None:
            on_chunk({"start": part["start"], "stop": part["stop"], "metrics": part["metrics"],
                      "passed": part["passed"], "saturation_time": part["sat"]})
    parts = E.run_chunks(_grid_chunk, tasks, executor, progress, cancel, on_result=partial)
    metrics = {d: {k: np.concatenate([p["metrics"][d][k] for p in parts]) for k in parts[0]["metrics"][d]}
               for d in dofs}
    return GridResult(points=points, t=parts[0]["t"], x=np.concatenate([p["x"] for p in parts]), dofs=dofs,
                      metrics=metrics, saturation_time=np.concatenate([p["sat"] for p in parts]),
                      passed=np.concatenate([p["passed"] for p in parts]), specs=specs)


__all__ = ["grid", "GridResult", "SCALES", "scaled_vehicle", "scaled_vehicles"]
