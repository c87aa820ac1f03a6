"""Controller tuning by simulation-based optimisation: ``rda.tuning.tune``.

The tuner varies a controller's gains (those its class declares in ``GAINS``,
in log space within their declared bounds: gains stay positive and relative
steps are what matter; each candidate is built with ``with_gains``, so the
constructor validates it), simulates each candidate on one or several
models (robust tuning) and minimises

    J = mean (or max) over models of  sum_dof  ITAE_dof / (s_dof t_f^2 / 2)
        + w_effort * effort_normalised / t_f
        + penalty * (constraint violations)

with ``s_dof`` the step size (or band scale, :mod:`rda_core.control.metrics`)
and constraint violations, each relative to its limit::

    overshoot_dof > max_overshoot           (100 (os - max) / max) ...
    settling_dof  > max_settling            (settling beyond t_f counts as 2 t_f)
    saturation_fraction > max_saturation    (time with a command beyond its limits)

Methods: derivative-free ``"Nelder-Mead"`` (default) and ``"Powell"``,
gradient-based ``"L-BFGS-B"`` (finite-difference gradients, bounded), and the
seeded global ``"differential_evolution"``.  Every simulation is a
deterministic adaptive run, so a tuning is reproducible; ``seed`` fixes the
random parts (differential evolution's population, the initial simplex
jitter).  ``progress(evaluations, best_objective)`` is called after every
evaluation; setting the ``cancel`` event stops the search and returns the best
gains found so far (``result.cancelled`` is True).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from rda_core.control.metrics import response_metrics
from rda_core.errors import ConfigurationError, SimulationCancelled, SimulationError
from rda_core.names import ETA_NAMES
from rda_core.simulation import simulate

METHODS = ("Nelder-Mead", "Powell", "L-BFGS-B", "differential_evolution")
LOG_BOUNDS = (math.log(1e-3), math.log(1e5))


class _Stop(Exception):
    pass


@dataclass
class TuneResult:
    """What :func:`tune` returns.

    Attributes
    ----------
    controller : the tuned controller
    initial, final : dict   ``{"objective", "metrics" (per model), "violation"}``
    n_evaluations : int
    cancelled : bool
    constraints_met : bool  every constraint holds on every model for the tuned gains
    history : list of float  best objective after each evaluation
    message : str
    """

    controller: object
    initial: dict
    final: dict
    n_evaluations: int
    cancelled: bool
    constraints_met: bool
    history: list = field(default_factory=list)
    message: str = ""

    def report(self, dofs=("x", "y", "z", "psi")):
        """Text: the starting gains' metrics against the tuned gains' (first model)."""
        lines = [f"objective {self.initial['objective']:.4g} -> {self.final['objective']:.4g} "
                 f"({self.n_evaluations} evaluations; constraints met: {self.constraints_met})",
                 f"{'dof':5s} {'overshoot % (start -> tuned)':>30s} {'settling s (start -> tuned)':>30s}"]
        m0, m1 = self.initial["metrics"][0], self.final["metrics"][0]
        for d in dofs:
            if m0 is None or m1 is None:
                break
            lines.append(f"{d:5s} {m0[d]['overshoot']:14.3g} -> {m1[d]['overshoot']:<12.3g} "
                         f"{m0[d]['settling_time']:14.3g} -> {m1[d]['settling_time']:<12.3g}")
        return "\n".join(lines)


def tunable_gains(controller):
    """The gains :func:`tune` searches by default: those of the class's ``GAINS`` marked ``tunable``."""
    return tuple(g.name for g in getattr(type(controller), "GAINS", ()) if g.tunable)


def _gains(controller, parameters):
    """The :class:`~rda_core.control._base.Gain` declarations to tune (from the class's ``GAINS``)."""
    declared = {g.name: g for g in getattr(type(controller), "GAINS", ())}
    names = tuple(parameters) if parameters is not None else tunable_gains(controller)
    if not names:
        raise ConfigurationError(f"tune: {type(controller).__name__} declares no tunable gains")
    unknown = [n for n in names if n not in declared]
    if unknown:
        raise ConfigurationError(f"tune: {type(controller).__name__} has no gain {unknown[0]!r}; its gains are "
                                 f"{tuple(declared)}")
    return tuple(declared[n] for n in names)


def _pack(controller, gains):
    return np.concatenate([np.atleast_1d(np.asarray(getattr(controller, g.name), dtype=float)) for g in gains])


def _log_bounds(controller, gains):
    """Per-value log bounds: each gain's declared [lower, upper] within :data:`LOG_BOUNDS`."""
    lo, hi = [], []
    for g in gains:
        size = np.atleast_1d(np.asarray(getattr(controller, g.name))).size
        lo += [max(math.log(g.lower), LOG_BOUNDS[0]) if g.lower > 0 else LOG_BOUNDS[0]] * size
        hi += [min(math.log(g.upper), LOG_BOUNDS[1]) if math.isfinite(g.upper) else LOG_BOUNDS[1]] * size
    return np.array(lo), np.array(hi)


def _unpack(controller, gains, values):
    """A new controller with the tuned values, validated by its constructor (``with_gains``)."""
    new, k = {}, 0
    for g in gains:
        old = getattr(controller, g.name)
        size = np.atleast_1d(np.asarray(old)).size
        v = np.clip(np.asarray(values[k:k + size], dtype=float), g.lower, g.upper)   # exp(log(b)) may pass b
        k += size
        new[g.name] = float(v[0]) if np.ndim(old) == 0 else v
    return controller.with_gains(**new)


def _scenarios(setpoint):
    """One set point (6 numbers or a callable) or a list of them (several scenarios)."""
    if callable(setpoint):
        return [setpoint]
    if len(setpoint) and (callable(setpoint[0]) or np.ndim(setpoint[0]) == 1):
        return list(setpoint)
    return [setpoint]


def _model_parts(controller, model, t_final, setpoint, dofs, constraints, effort_weight, rtol):
    """``(cost, violation, metrics)`` of one controller on one model (metrics None when the run failed)."""
    try:
        res = simulate(model, t_final, controller=controller, setpoint=setpoint, rtol=rtol)
    except SimulationError:
        return 1e6, 1e3, None
    m = response_metrics(res, dofs)
    sp = res.inputs[-1]
    cost, viol = 0.0, 0.0
    for d in dofs:
        md = m[d]
        size = abs(sp[ETA_NAMES.index(d)] - res[d][0])
        size = size if size > 1e-12 else 1.0
        cost += md["ITAE"] / (size * t_final * t_final / 2.0)
        mo = constraints.get("max_overshoot")
        if mo is not None and md["overshoot"] > mo:
            viol += (md["overshoot"] - mo) / mo
        ms = constraints.get("max_settling")
        if ms is not None:
            ts = md["settling_time"] if math.isfinite(md["settling_time"]) else 2.0 * t_final
            if ts > ms:
                viol += (ts - ms) / ms
    act = m["actuators"]
    cost += effort_weight * act["effort_normalised"] / t_final
    msat = constraints.get("max_saturation")
    if msat is not None and act["saturation_fraction"] > msat:
        viol += (act["saturation_fraction"] - msat) / max(msat, 0.01)
    return cost, viol, m


def _evaluate_chunk(task):
    """Models ``start:stop`` of one scenario (module level: picklable for process pools and Dask)."""
    controller, models, setpoint, t_final, dofs, constraints, effort_weight, rtol = task
    return [_model_parts(controller, model, t_final, setpoint, dofs, constraints, effort_weight, rtol)
            for model in models]


def evaluate(controller, models, t_final, setpoint, dofs, constraints, effort_weight=0.0, rtol=1e-4,
             executor=None, chunk_size=None, cancel=None):
    """Objective parts of one controller on every model (see the module docstring).

    The models of every scenario are split into chunks of ``chunk_size`` that run on
    ``executor`` (:func:`rda_core.executors.run_chunks`); each model's run is a deterministic
    adaptive simulation and the parts are combined in model order, so the result is the same
    whatever the executor and the chunking.

    Returns
    -------
    dict  ``{"cost", "violation", "metrics": [per model and scenario]}``
    """
    from rda_core import executors as E
    scenarios = _scenarios(setpoint)
    models = list(models)
    size = len(models) if chunk_size is None else chunk_size
    spans = E.chunks(len(models), size)
    tasks = [(controller, models[a:b], sp, t_final, tuple(dofs), constraints, effort_weight, rtol)
             for sp in scenarios for a, b in spans]
    parts = E.run_chunks(_evaluate_chunk, tasks, executor, cancel=cancel)
    agg = max if constraints.get("robust", "mean") == "max" else (lambda v: float(np.mean(v)))
    cost = violation = 0.0
    metrics = []
    for i in range(len(scenarios)):
        rows = [row for part in parts[i * len(spans):(i + 1) * len(spans)] for row in part]
        cost += agg([r[0] for r in rows])
        violation += agg([r[1] for r in rows])
        metrics += [r[2] for r in rows]
    return {"cost": float(cost), "violation": float(violation), "metrics": metrics}


def model_set(vehicle, models, setpoint):
    """The models of a robust tuning.

    ``models`` is None (the nominal ``vehicle`` alone), a sequence of vehicles (e.g.
    :func:`rda_core.sweep.scaled_vehicles`, a grid of scalings), or a draw of
    :func:`rda_core.robustness.sample`: each sample becomes a vehicle
    (:func:`rda_core.robustness.sample_vehicle`), whose unmodelled-force term is taken about
    ``setpoint`` (which must then be one constant set point).
    """
    from rda_core.robustness import Samples, sample_vehicle
    if models is None:
        return [vehicle]
    if isinstance(models, Samples):
        if callable(setpoint) or np.ndim(setpoint) != 1 or len(setpoint) != 6:
            raise ConfigurationError("tune: models drawn by rda.robustness.sample need one constant setpoint "
                                     "(6 numbers); build the vehicles with sample_vehicle for other scenarios")
        return [sample_vehicle(models, k, setpoint) for k in range(len(models))]
    models = list(models)
    if not models:
        raise ConfigurationError("tune: models must hold at least one model")
    return models


def tune(vehicle, controller, t_final=100.0, setpoint=(0.5, 0, 1, 0, 0, 0), *, dofs=("x", "y", "z", "psi"),
         parameters=None, method="Nelder-Mead", max_overshoot=10.0, max_settling=60.0, max_saturation=0.0,
         effort_weight=0.0, penalty=10.0, models=None, robust="mean", max_evaluations=300, seed=0,
         progress=None, cancel=None, rtol=1e-4, executor=None, chunk_size=None):
    """Tune a controller's gains for the weighted objective with constraints.

    Parameters
    ----------
    vehicle : model
        The nominal vehicle (used when ``models`` is None).
    controller : Controller
        The starting gains (any controller declaring ``GAINS``: PID,
        NonlinearPID, SlidingMode, PIDSlidingMode, CascadeHeading).  Each
        candidate is ``controller.with_gains(...)``, validated by the
        constructor; design model and options are kept.
    t_final : float  [s]
    setpoint : array_like (6,) or callable, or a list of them
        Several set points are several scenarios: their objectives and
        violations add up (e.g. the paper's scenario and one with steps in
        all four DOFs, so that gains of DOFs the paper's scenario leaves at
        rest are tuned too).
    dofs : sequence of str  DOFs scored
    parameters : sequence of str, optional
        Gains to tune, from the class's ``GAINS`` (default those marked
        ``tunable``, :func:`tunable_gains`); each is searched in log space
        within its declared ``[lower, upper]`` (and :data:`LOG_BOUNDS`).
    method : one of :data:`METHODS`
    max_overshoot : float or None  [%]
    max_settling : float or None  [s] (2 % settling)
    max_saturation : float or None  fraction of the run with a command beyond its limits
    effort_weight : float
    penalty : float  weight of the constraint violations
    models : sequence of models or Samples, optional
        Several (perturbed) vehicles: robust tuning over all of them
        (:func:`model_set`: a grid of scalings from :func:`rda_core.sweep.scaled_vehicles`,
        or a draw of :func:`rda_core.robustness.sample`).
    robust : {"mean", "max"}  how the models' objectives combine
    max_evaluations : int
    seed : int
    progress : callable, optional  ``progress(n_evaluations, best_objective)``
    cancel : threading.Event, optional
    rtol : float  of every simulation
    executor : None, concurrent.futures.Executor or dask.distributed.Client
        Where each candidate's runs on the models go, in chunks
        (:mod:`rda_core.executors`); None: in this process.  The search itself is
        sequential; every candidate's models run in parallel.  Every run is a
        deterministic adaptive simulation combined in model order, so the tuned
        gains are the same, bit for bit, whatever the executor and ``chunk_size``.
    chunk_size : int, optional
        Models per chunk (default: all models in one chunk in this process, about
        four chunks per worker of ``executor``).

    Returns
    -------
    TuneResult
    """
    if method not in METHODS:
        raise ConfigurationError(f"unknown tuning method {method!r}; choose from {METHODS}")
    if robust not in ("mean", "max"):
        raise ConfigurationError("robust must be 'mean' or 'max'")
    gains = _gains(controller, parameters)
    lo, hi = _log_bounds(controller, gains)
    from rda_core import executors as E
    models = model_set(vehicle, models, setpoint)
    if chunk_size is None and executor is not None:
        chunk_size = max(1, -(-len(models) // (4 * E.worker_count(executor))))
    cons = {"max_overshoot": max_overshoot, "max_settling": max_settling, "max_saturation": max_saturation,
            "robust": robust}
    x0 = np.clip(np.log(np.maximum(_pack(controller, gains), 1e-300)), lo, hi)
    state = {"n": 0, "best": math.inf, "best_x": x0.copy(), "history": []}

    def objective_parts(x, stop=None):
        ctl = _unpack(controller, gains, np.exp(x))
        return evaluate(ctl, models, t_final, setpoint, dofs, cons, effort_weight, rtol, executor, chunk_size,
                        stop)

    def f(x):
        if cancel is not None and cancel.is_set():
            raise _Stop()
        if state["n"] >= max_evaluations:
            raise _Stop()
        x = np.clip(x, lo, hi)
        try:
            parts = objective_parts(x, cancel)
        except SimulationCancelled:
            raise _Stop() from None
        J = parts["cost"] + penalty * parts["violation"]
        state["n"] += 1
        if J < state["best"]:
            state["best"], state["best_x"] = J, x.copy()
        state["history"].append(state["best"])
        if progress is not None:
            progress(state["n"], state["best"])
        return J

    initial = objective_parts(x0)
    initial["objective"] = initial["cost"] + penalty * initial["violation"]
    rng = np.random.default_rng(seed)
    cancelled, message = False, ""
    try:
        if method == "Nelder-Mead":
            simplex = np.vstack([x0] + [x0 + np.eye(len(x0))[i] * (1.0 + 0.1 * rng.uniform())
                                        for i in range(len(x0))])
            sol = optimize.minimize(f, x0, method="Nelder-Mead",
                                    options={"initial_simplex": simplex, "maxfev": max_evaluations,
                                             "xatol": 1e-3, "fatol": 1e-6})
        elif method == "Powell":
            sol = optimize.minimize(f, x0, method="Powell", bounds=list(zip(lo, hi)),
                                    options={"maxfev": max_evaluations, "xtol": 1e-3})
        elif method == "L-BFGS-B":
            sol = optimize.minimize(f, x0, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                                    options={"maxfun": max_evaluations, "eps": 1e-2})
        else:
            sol = optimize.differential_evolution(
                f, [(max(xi - 2.0, a), min(xi + 2.0, b)) for xi, a, b in zip(x0, lo, hi)],
                seed=seed, maxiter=max(1, max_evaluations // (15 * len(x0))),
                polish=False, x0=x0, tol=1e-6)
        message = str(sol.message)
    except _Stop:
        cancelled = cancel is not None and cancel.is_set()
        message = "cancelled" if cancelled else f"stopped after {state['n']} evaluations"
    best = _unpack(controller, gains, np.exp(state["best_x"]))
    final = objective_parts(state["best_x"])
    final["objective"] = final["cost"] + penalty * final["violation"]
    return TuneResult(controller=best, initial=initial, final=final, n_evaluations=state["n"],
                      cancelled=cancelled, constraints_met=final["violation"] == 0.0,
                      history=state["history"], message=message)


__all__ = ["tune", "evaluate", "model_set", "tunable_gains", "TuneResult", "METHODS"]
