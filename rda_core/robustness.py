"""Robustness analysis: Monte Carlo over model uncertainty, and worst-case corners.

Uncertainty model (``bounds``; each value a relative half-width, or
``{"abs": value}`` for an absolute one)::

    "M"   entries of M_RB (one mass/inertia factor) and the diagonal of M_A
    "D"   every non-zero entry of D_lin and D_quad
    "g"   the restoring lever r_B - r_G (one factor); "buoyancy" is an
          absolute net-buoyancy offset [N] (W - B changes by it)
    "C"   the paper's state-dependent bound (a, b): an unmodelled Coriolis /
          damping force with |Delta_i| <= a ||L|| + b, L = [eta - eta_d, eta']
          (the RDA paper, section 3).  We read it as a generalised force
          per DOF [N, N m] with that magnitude: Delta = s (a ||L|| + b), s a
          constant per sample, uniform in [-1, 1]^6 (Monte Carlo) or a corner
          (+-1, worst case); it enters eq. (1) as ``M nu' = tau - ... - Delta``.
Perturbations are independent per entry by default (``per_matrix=True``: one
common factor per group).  The Coriolis matrix of a perturbed M follows from
M (skew-symmetric parametrisation), so "M" perturbs C(nu) as well.

Batched evaluation
------------------
All samples' closed loops (vehicle + thrusters + controller) are integrated
by the compiled batched integrator of :mod:`rda_core.batch_simulation`
(fixed-step ETDRK4, exact on the thruster lag or on a propeller model's
current loop, samples in parallel), over the same laws a single run
evaluates, with the vehicle's own thruster model and thruster controller.
Each sample can be re-run on its own with :func:`sample_vehicle` and
``rda.simulate`` (adaptive LSODA): the tests check that positions and
angles agree to 1e-3 m / 1e-3 rad with the default step (see
:func:`simulate_batch`; RRC ROV II with +-20 % M and +-30 % D: about 0.077 s);
a divergence is reported, never silent; pass a smaller ``dt``
for stiffer loops.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rda_core import arguments as A
from rda_core.batch_simulation import (
    BatchResult,
    batch_plant,
    sample_vehicle,
    simulate_batch,
    stable_step,
)
from rda_core.control import _base as B
from rda_core.control.metrics import step_metrics_batch
from rda_core.errors import ConfigurationError
from rda_core.vehicles.batch import VehicleBatch

GROUPS = ("M", "D", "g", "C", "buoyancy")
#: most samples of one run (memory for 1e7 perturbed models would exceed any machine)
MAX_SAMPLES = 10_000_000
DEFAULT_BOUNDS = {"M": 0.2, "D": 0.3, "g": 0.1, "C": (0.001, 0.001)}


# ---------------------------------------------------------------------- sampling
def _half_width(spec, nominal):
    if isinstance(spec, dict):
        if set(spec) != {"abs"}:
            raise ConfigurationError(f"a bound is a relative number or {{'abs': value}}, got {spec}")
        return np.broadcast_to(np.asarray(spec["abs"], dtype=float), np.shape(nominal)), True
    return np.broadcast_to(np.asarray(spec, dtype=float), np.shape(nominal)), False


def _perturb(nominal, spec, u):
    """nominal perturbed by the unit draws u in [-1, 1] (same shape or broadcastable)."""
    hw, absolute = _half_width(spec, nominal)
    nominal = np.asarray(nominal, dtype=float)
    if absolute:
        return nominal + hw * u * (nominal != 0)
    return nominal * (1.0 + hw * u)


@dataclass
class Samples:
    """Perturbed parameter sets (N of them) and the batch that evaluates them."""

    batch: VehicleBatch
    coriolis: np.ndarray          # (N, 6) sign/scale s of the state-dependent term
    coriolis_bound: tuple         # (a, b)
    vehicle: object

    def __len__(self):
        return len(self.batch)

    def subset(self, start, stop):
        """Samples ``start .. stop - 1`` (the same parameter sets, no new draw)."""
        b = self.batch
        part = VehicleBatch(M=b.M[start:stop], D_lin=b.D_lin[start:stop], D_quad=b.D_quad[start:stop],
                            W=b.W[start:stop], B=b.B[start:stop], r_G=b.r_G[start:stop], r_B=b.r_B[start:stop])
        return Samples(batch=part, coriolis=self.coriolis[start:stop], coriolis_bound=self.coriolis_bound,
                       vehicle=self.vehicle)

    def parameters(self, setpoint):
        """Rows (N, n_p) of the uncertain vehicle law's parameters for a constant ``setpoint`` (6,)."""
        n = len(self)
        a, b = self.coriolis_bound
        extra = [np.full((n, 1), a), np.full((n, 1), b), self.coriolis,
                 np.broadcast_to(np.asarray(setpoint, dtype=float).reshape(6), (n, 6))]
        return np.ascontiguousarray(np.concatenate([self.batch.parameters(self.vehicle.T)] + extra, axis=1))


def sample(vehicle, n_samples: int, bounds: dict | None = None, seed: int | None = None, per_matrix: bool = False,
           corners: np.ndarray | None = None, first: int = 0) -> Samples:
    """Draw perturbed models.

    Every sample has its own random stream, ``numpy.random.default_rng([seed, k])`` for
    sample k, so sample k is the same whatever the number of samples drawn with it: a sweep
    split into chunks (:mod:`rda_core.executors`) draws exactly the samples of one run.

    Parameters
    ----------
    vehicle : MatrixVehicle
    n_samples : int
    bounds : dict, optional  (module docstring; default :data:`DEFAULT_BOUNDS`)
    seed : int, optional
        None draws a fresh seed from the operating system.
    per_matrix : bool  one factor per group instead of per entry
    corners : ndarray (N, 5), optional
        Explicit unit draws in [-1, 1] per group (M, D, g, C, buoyancy),
        with ``per_matrix`` semantics (used by :func:`worst_case`).
    first : int
        Index of the first sample (samples ``first .. first + n_samples - 1``).
    """
    B.require_matrix_vehicle(vehicle, "robustness")
    bounds = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    unknown = [k for k in bounds if k not in GROUPS]
    if unknown:
        raise ConfigurationError(f"unknown bound groups {unknown}; use {GROUPS}")
    n = A.count("n_samples", n_samples, 1, MAX_SAMPLES) if corners is None else len(corners)
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**63)
    seed = A.count("seed", seed, 0, 2**63 - 1)
    streams = [np.random.default_rng([seed, first + k]) for k in range(n)] if corners is None else []

    def draw(key, shape):
        if corners is not None:
            val = corners[:, GROUPS.index(key)].reshape((n,) + (1,) * len(shape))
            return np.broadcast_to(val, (n,) + shape)
        if per_matrix:
            one = np.array([g.uniform(-1, 1, size=(1,) * len(shape)) for g in streams])
            return np.broadcast_to(one, (n,) + shape)
        return np.array([g.uniform(-1, 1, size=shape) for g in streams])

    M_RB, M_A = np.asarray(vehicle.M_RB), np.asarray(vehicle.M_A)
    zero = {"M": 0.0, "D": 0.0, "g": 0.0}
    uM = draw("M", (1, 1)) if "M" in bounds else np.zeros((n, 1, 1))
    uA = draw("M", (6,)) if "M" in bounds else np.zeros((n, 6))
    M_rb = _perturb(M_RB[None], bounds.get("M", zero["M"]), uM)
    ma = _perturb(np.diag(M_A)[None], bounds.get("M", 0.0), uA)
    M = M_rb + M_A[None] - np.diag(np.diag(M_A))[None] + ma[:, :, None] * np.eye(6)[None]
    M = 0.5 * (M + M.transpose(0, 2, 1))
    if np.any(np.linalg.eigvalsh(M)[:, 0] <= 0):
        raise ConfigurationError("the mass bounds make some M not positive definite; reduce bounds['M']")
    uD = draw("D", (6, 6)) if "D" in bounds else np.zeros((n, 6, 6))
    D_lin = _perturb(np.asarray(vehicle.D_lin)[None], bounds.get("D", 0.0), uD)
    D_quad = _perturb(np.asarray(vehicle.D_quad)[None], bounds.get("D", 0.0), uD[:, 0, :])
    ug = draw("g", (1,)) if "g" in bounds else np.zeros((n, 1))
    bg = _perturb((np.asarray(vehicle.r_B) - np.asarray(vehicle.r_G))[None], bounds.get("g", 0.0), ug)
    r_G = np.broadcast_to(np.asarray(vehicle.r_G, dtype=float), (n, 3))
    Bv = np.full(n, float(vehicle.B))
    if "buoyancy" in bounds:
        ub = draw("buoyancy", (1,))[:, 0]
        hw, _ = _half_width(bounds["buoyancy"] if not isinstance(bounds["buoyancy"], dict)
                            else bounds["buoyancy"]["abs"], 1.0)
        Bv = Bv + float(hw) * ub
    batch = VehicleBatch(M=M, D_lin=D_lin, D_quad=D_quad, W=np.full(n, float(vehicle.W)), B=Bv,
                         r_G=r_G, r_B=r_G + bg)
    cb = tuple(float(v) for v in bounds.get("C", (0.0, 0.0)))
    if len(cb) != 2 or min(cb) < 0:
        raise ConfigurationError("bounds['C'] must be (a, b) >= 0: |Delta| <= a ||L|| + b")
    s = draw("C", (6,)) if "C" in bounds else np.zeros((n, 6))
    return Samples(batch=batch, coriolis=np.array(s, dtype=float), coriolis_bound=cb, vehicle=vehicle)


# ---------------------------------------------------------------------- results
@dataclass
class MonteCarloResult:
    """What :func:`monte_carlo` returns.

    Attributes
    ----------
    t : ndarray (n_t,)  [s]
    x : ndarray (N, n_t, n_states)   every sample's plant states
    state_names : tuple of str
    setpoint : ndarray (6,)
    samples : Samples
    saturation_time : ndarray (N,)  [s]
    metrics : dict  dof -> {"overshoot", "settling_time", "steady_state_error"}: arrays (N,)
    specs : dict  the specifications judged (``max_overshoot`` [%], ``max_settling`` [s],
        ``max_saturation`` [fraction])
    passed : ndarray (N,) of bool
    nominal : SimulationResult or None  the nominal model's own adaptive run
    wall_time : float  [s] of the batched integration
    """

    t: np.ndarray
    x: np.ndarray
    state_names: tuple
    setpoint: np.ndarray
    samples: Samples
    saturation_time: np.ndarray
    metrics: dict
    specs: dict
    passed: np.ndarray
    nominal: object = None
    wall_time: float = 0.0
    dofs: tuple = field(default=("x", "y", "z", "psi"))

    def __getitem__(self, name):
        """Signal ``name`` of every sample, (N, n_t)."""
        return self.x[:, :, self.state_names.index(name)]

    @property
    def pass_rate(self):
        return float(np.mean(self.passed))

    def envelope(self, name, percentiles=(5, 50, 95)):
        """``{"min", "max", "p5", "p50", "p95"}`` of signal ``name`` over the samples, each (n_t,)."""
        y = self[name]
        env = {"min": y.min(0), "max": y.max(0)}
        for p in percentiles:
            env[f"p{p:g}"] = np.percentile(y, p, axis=0)
        return env


def _judge(t, X, names, eta_d, dofs, sat, specs, t_final):
    metrics = {}
    passed = np.ones(X.shape[0], dtype=bool)
    steps = {d: abs(eta_d[B.ETA_NAMES.index(d)]) for d in dofs}
    scale_t = max([v for d, v in steps.items() if d in ("x", "y", "z") and v > 0] or [1.0])
    scale_r = max([v for d, v in steps.items() if d in ("phi", "theta", "psi") and v > 0] or [1.0])
    for d in dofs:
        y = X[:, :, names.index(d)]
        r = eta_d[B.ETA_NAMES.index(d)]
        sc = scale_t if d in ("x", "y", "z") else scale_r
        ms = step_metrics_batch(t, y, r, sc)
        metrics[d] = {key: ms[key] for key in ("overshoot", "settling_time", "steady_state_error", "IAE")}
        if specs.get("max_overshoot") is not None:
            passed &= metrics[d]["overshoot"] <= specs["max_overshoot"]
        if specs.get("max_settling") is not None:
            passed &= metrics[d]["settling_time"] <= specs["max_settling"]
    if specs.get("max_saturation") is not None:
        passed &= sat / t_final <= specs["max_saturation"]
    return metrics, passed


def default_step(vehicle, bounds: dict | None, actuators="default", controller=None, setpoint=None) -> float:
    """The batched step [s] for a Monte Carlo over ``bounds``: the same for every chunk of a run.

    The nominal linear damping rates ``r_i = (M^-1 D_lin)_ii`` are integrated exactly
    (:mod:`rda_core.batch_simulation`); a sample's own rates differ from them by at most
    ``r_i ((1 + h_D) / (1 - h_M) - 1)`` for relative half-widths h_D, h_M of D and M,
    and that residual must stay inside RK4's stability interval (2 / residual keeps a
    margin); at most 0.1 s (0.04 s without an exactly integrated thruster lag).
    With ``controller`` (and ``setpoint``, eta_d [m, rad]), also at most
    :func:`rda_core.batch_simulation.stable_step`: stable on the nominal closed loop's
    linearisation (the controller's loops, and the shaft, flow and thruster-controller
    dynamics of propeller thrusters, which the exact part leaves).
    """
    bounds = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    rates = np.abs(np.diag(np.asarray(vehicle.Minv) @ np.asarray(vehicle.D_lin)))
    hD, _ = _half_width(bounds.get("D", 0.0) if not isinstance(bounds.get("D"), dict) else 0.5, 1.0)
    hM, _ = _half_width(bounds.get("M", 0.0) if not isinstance(bounds.get("M"), dict) else 0.5, 1.0)
    residual = float(rates.max()) * ((1 + float(hD)) / max(1e-3, 1 - float(hM)) - 1)
    acts = vehicle.default_actuators() if actuators == "default" else actuators
    exact_lag = acts is None or getattr(acts, "stiff_rates", None) is not None
    cap = 0.1 if exact_lag else 0.04
    step = min(cap, 2.0 / residual) if residual > 0 else cap
    if controller is None:
        return step
    eta_d = np.zeros(6) if setpoint is None else np.asarray(setpoint, dtype=float)
    return stable_step(batch_plant(vehicle, controller, actuators), eta_d, step)


def _mc_chunk(task):
    """One chunk of a Monte Carlo (module level: picklable for process pools and Dask)."""
    (vehicle, controller, t_final, eta_d, bounds, seed, per_matrix, start, stop, dt, n_points, specs, dofs,
     keep, drawn) = task
    # in this process the parent's draw is reused; a remote worker draws its own samples (the same ones)
    samples = drawn if drawn is not None else sample(vehicle, stop - start, bounds, seed, per_matrix, first=start)
    br = simulate_batch(samples, controller, t_final, eta_d, dt, n_points)
    metrics, passed = _judge(br.t, br.x, br.state_names, eta_d, dofs, br.saturation_time, specs, t_final)
    idx = [br.state_names.index(d) for d in dofs]
    return {"start": start, "stop": stop, "t": br.t, "names": br.state_names, "x": br.x if keep else None,
            "traj": br.x[:, :, idx], "saturation_time": br.saturation_time, "metrics": metrics, "passed": passed,
            "wall_time": br.wall_time}


def _chunk_columns(res, dofs):
    cols = {"sample": np.arange(res["start"], res["stop"]), "saturation_time": res["saturation_time"],
            "passed": res["passed"]}
    for d in dofs:
        for key, val in res["metrics"][d].items():
            cols[f"{d}.{key}"] = val
        cols[f"traj.{d}"] = res["traj"][:, :, dofs.index(d)]
    return cols


def _chunk_from_columns(cols, dofs, start, stop):
    return {"start": start, "stop": stop, "x": None, "names": None,
            "traj": np.stack([cols[f"traj.{d}"] for d in dofs], axis=2),
            "saturation_time": cols["saturation_time"], "passed": cols["passed"].astype(bool),
            "metrics": {d: {k.split(".", 1)[1]: cols[k] for k in cols if k.startswith(f"{d}.")} for d in dofs},
            "wall_time": 0.0}


def _partial(res):
    """What ``on_chunk`` receives of a chunk's result."""
    return {"start": res["start"], "stop": res["stop"], "metrics": res["metrics"], "passed": res["passed"],
            "saturation_time": res["saturation_time"]}


def failure_rate(n_failed: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """The failure rate of ``n`` samples of which ``n_failed`` failed, and its confidence interval.

    The exact (Clopper-Pearson) interval of a binomial proportion
    (``scipy.stats.binomtest(...).proportion_ci(method="exact")``; Clopper & Pearson,
    Biometrika 26 (1934) 404-413): it holds at least ``confidence`` for every true rate,
    also with no failure seen (0 of 3,000 gives [0, 0.12 %] at 95 %).

    Returns
    -------
    (rate, low, high) : fractions in [0, 1]
    """
    from scipy.stats import binomtest
    n = A.count("n", n, 1, 10**12)
    n_failed = A.count("n_failed", n_failed, 0, n)
    confidence = A.real("confidence", confidence, low=0.0, high=1.0, low_open=True)
    if confidence >= 1.0:
        raise ConfigurationError(f"confidence must be below 1, got {confidence}")
    ci = binomtest(n_failed, n).proportion_ci(confidence_level=confidence, method="exact")
    return n_failed / n, float(ci.low), float(ci.high)


def monte_carlo(vehicle, controller, t_final: float = 100.0, n_samples: int = 100, bounds: dict | None = None,
                seed: int | None = 0, *,
                setpoint=(0.5, 0, 1, 0, 0, 0), per_matrix=False, specs=None, dofs=("x", "y", "z", "psi"),
                dt=None, n_points=201, nominal=True, cancel=None, progress=None, executor=None,
                chunk_size: int | None = None, store=None, on_chunk=None) -> MonteCarloResult:
    """Monte Carlo of the closed loop over perturbed models, batched, in chunks on any executor.

    Parameters
    ----------
    vehicle : MatrixVehicle
    controller : controller block (its law is the nominal design; a model-based
        controller keeps the model it was designed on)
    t_final : float  [s]
    n_samples : int
    bounds : dict, optional  (module docstring)
    seed : int
        Sample k draws from ``default_rng([seed, k])``: the same samples whatever
        the executor and the chunking.
    setpoint : array_like (6,)  constant eta_d [m, rad]
    per_matrix : bool
    specs : dict, optional  ``max_overshoot`` [%], ``max_settling`` [s], ``max_saturation`` [-];
        default 10 %, 60 s, no saturation limit
    dofs : sequence of str  judged DOFs
    dt : float  batched step [s]; default :func:`default_step` (the same for every chunk)
    n_points : int  output times
    nominal : bool  also run the unperturbed model alone (adaptive ``rda.simulate``)
    cancel : threading.Event, optional
    progress : callable, optional  ``progress(fraction)``
    executor : None, concurrent.futures.Executor or dask.distributed.Client
        Where the chunks run (:mod:`rda_core.executors`); None: in this process.
    chunk_size : int, optional
        Samples per chunk; default 500 in this process (progress and cancel
        between chunks), about four chunks per worker otherwise.
    store : str or Path, optional
        Directory to stream every finished chunk to (Parquet) and to resume from;
        the result then holds the judged DOFs' trajectories only
        (``state_names == dofs``).
    on_chunk : callable, optional
        ``on_chunk(part)`` as each chunk finishes (in the order they finish; chunks
        resumed from ``store`` first), with ``part`` a dict of ``start``, ``stop`` (its
        samples), ``metrics`` (dof -> metric -> (stop - start,)), ``passed`` and
        ``saturation_time``: partial results while the sweep runs.

    Returns
    -------
    MonteCarloResult
    """
    import time

    from rda_core import executors as E
    from rda_core.simulation import simulate
    specs = {"max_overshoot": 10.0, "max_settling": 60.0, "max_saturation": None, **(specs or {})}
    dofs = tuple(dofs)
    eta_d = A.array("setpoint", setpoint, shape=(6,))
    n = A.count("n_samples", n_samples, 1, MAX_SAMPLES)
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**63)
    samples = sample(vehicle, n, bounds, seed, per_matrix)          # validates everything, once
    dt = default_step(vehicle, bounds, controller=controller, setpoint=eta_d) if dt is None else \
        A.real("dt", dt, low=0.0, low_open=True, unit="s")
    if chunk_size is None:   # in this process: chunks of 500 so that progress and cancel are honoured
        chunk_size = min(n, 500) if executor is None else E.default_chunk_size(n, executor)
    spans = E.chunks(n, chunk_size)
    keep = store is None
    bnd = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    tasks = [(vehicle, controller, float(t_final), eta_d, bnd, seed, per_matrix, a, b, dt, n_points, specs, dofs, keep,
              samples.subset(a, b) if executor is None else None) for a, b in spans]
    st = None
    if store is not None:
        manifest = {"kind": "monte_carlo", "vehicle": getattr(vehicle, "name", ""),
                    "vehicle_parameters": np.asarray(vehicle.parameters()).tolist(), "controller": repr(controller),
                    "t_final": float(t_final), "n_samples": n, "bounds": bnd, "seed": seed,
                    "per_matrix": bool(per_matrix), "setpoint": eta_d.tolist(), "dt": dt, "n_points": int(n_points),
                    "chunk_size": int(chunk_size), "specs": specs, "dofs": list(dofs)}
        st = E.Store(store, manifest)
    todo = [i for i, (a, b) in enumerate(spans) if st is None or not st.has(a, b)]

    def keep_chunk(i, res):
        if st is not None:
            st.write(res["start"], res["stop"], _chunk_columns(res, dofs))
        if on_chunk is not None:
            on_chunk(_partial(res))

    if on_chunk is not None:
        for i, (a, b) in enumerate(spans):
            if i not in todo:
                on_chunk(_partial(_chunk_from_columns(st.read(a, b), dofs, a, b)))

    start = time.perf_counter()
    ran = E.run_chunks(_mc_chunk, [tasks[i] for i in todo], executor, progress, cancel,
                       on_result=lambda j, res: keep_chunk(todo[j], res))
    wall = time.perf_counter() - start
    parts = [None] * len(spans)
    for i, res in zip(todo, ran):
        parts[i] = res
    for i, (a, b) in enumerate(spans):
        if parts[i] is None:
            parts[i] = _chunk_from_columns(st.read(a, b), dofs, a, b)
    t = np.linspace(0.0, float(t_final), int(n_points))
    if keep:
        X, names = np.concatenate([p["x"] for p in parts]), parts[0]["names"]
    else:
        X, names = np.concatenate([p["traj"] for p in parts]), dofs
    sat = np.concatenate([p["saturation_time"] for p in parts])
    passed = np.concatenate([p["passed"] for p in parts])
    metrics = {d: {k: np.concatenate([p["metrics"][d][k] for p in parts]) for k in parts[0]["metrics"][d]}
               for d in dofs}
    nom = simulate(vehicle, t_final, controller=controller, setpoint=eta_d, t_eval=t) if nominal else None
    return MonteCarloResult(t=t, x=X, state_names=tuple(names), setpoint=eta_d, samples=samples,
                            saturation_time=sat, metrics=metrics, specs=specs, passed=passed, nominal=nom,
                            wall_time=wall, dofs=dofs)


@dataclass
class WorstCaseResult:
    """What :func:`worst_case` returns.

    Attributes
    ----------
    corners : ndarray (K, 5)  unit draws per group (M, D, g, C, buoyancy) of every corner
    scores : ndarray (K,)  the criterion per corner (larger = worse)
    worst : int  index of the worst corner
    monte_carlo : MonteCarloResult  all corners (batched)
    run : SimulationResult  the worst corner's own adaptive run
    """

    corners: np.ndarray
    scores: np.ndarray
    worst: int
    monte_carlo: MonteCarloResult
    run: object


def worst_case(vehicle, controller, t_final=100.0, bounds=None, *, setpoint=(0.5, 0, 1, 0, 0, 0),
               criterion="overshoot", dofs=("x", "y", "z", "psi"), specs=None, dt=None, n_points=201,
               executor=None, chunk_size=None, progress=None, cancel=None, on_chunk=None):
    """Evaluate every corner of the bounds (one factor per group, +-1) and re-run the worst.

    The paper's "only the maximum value (worst-case perturbation) is used":
    with G groups in ``bounds`` there are 2^G corners (the C term's sign
    vector is all +1 or all -1).  ``criterion``: ``"overshoot"`` (largest
    overshoot over ``dofs``), ``"settling_time"``, or ``"IAE"`` (sum).
    ``executor``, ``chunk_size``, ``progress``, ``cancel`` and ``on_chunk`` are those of
    :func:`monte_carlo` (default: all corners in one batch in this process).
    """
    from rda_core import executors as E
    from rda_core.simulation import simulate
    if criterion not in ("overshoot", "settling_time", "IAE"):
        raise ConfigurationError(f"criterion must be 'overshoot', 'settling_time' or 'IAE', got {criterion!r}")
    bounds = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    groups = [g for g in GROUPS if g in bounds]
    K = 2 ** len(groups)
    corners = np.zeros((K, len(GROUPS)))
    for k in range(K):
        for j, g in enumerate(groups):
            corners[k, GROUPS.index(g)] = 1.0 if (k >> j) & 1 else -1.0
    samples = sample(vehicle, K, bounds, corners=corners)
    eta_d = A.array("setpoint", setpoint, shape=(6,))
    dofs = tuple(dofs)
    specs = {"max_overshoot": 10.0, "max_settling": 60.0, "max_saturation": None, **(specs or {})}
    dt = default_step(vehicle, bounds, controller=controller, setpoint=eta_d) if dt is None else \
        A.real("dt", dt, low=0.0, low_open=True, unit="s")
    spans = E.chunks(K, K if chunk_size is None else chunk_size)
    # the corners are explicit draws: every chunk carries its own (a remote worker cannot redraw them)
    tasks = [(vehicle, controller, float(t_final), eta_d, bounds, 0, True, a, b, dt, n_points, specs, dofs, True,
              samples.subset(a, b)) for a, b in spans]
    parts = E.run_chunks(_mc_chunk, tasks, executor, progress, cancel,
                         on_result=None if on_chunk is None else (lambda i, res: on_chunk(_partial(res))))
    t, X, names = parts[0]["t"], np.concatenate([p["x"] for p in parts]), parts[0]["names"]
    sat = np.concatenate([p["saturation_time"] for p in parts])
    passed = np.concatenate([p["passed"] for p in parts])
    metrics = {d: {k: np.concatenate([p["metrics"][d][k] for p in parts]) for k in parts[0]["metrics"][d]}
               for d in dofs}
    if criterion == "IAE":
        scores = np.sum([metrics[d]["IAE"] for d in dofs], axis=0)
    else:
        scores = np.max([metrics[d][criterion] for d in dofs], axis=0)
    worst = int(np.argmax(scores))
    mc = MonteCarloResult(t=t, x=X, state_names=names, setpoint=eta_d, samples=samples, saturation_time=sat,
                          metrics=metrics, specs=specs, passed=passed, dofs=dofs)
    run = simulate(sample_vehicle(samples, worst, eta_d), t_final, controller=controller, setpoint=eta_d,
                   t_eval=t)
    return WorstCaseResult(corners=corners, scores=scores, worst=worst, monte_carlo=mc, run=run)


__all__ = ["monte_carlo", "worst_case", "failure_rate",
           "sample", "sample_vehicle", "simulate_batch", "BatchResult", "MonteCarloResult",
           "WorstCaseResult", "Samples", "DEFAULT_BOUNDS", "GROUPS"]
