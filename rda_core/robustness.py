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
(fixed-step ETDRK4, exact on the thruster lag, samples in parallel), over the
same laws a single run evaluates.
Each sample can be re-run on its own with :func:`sample_vehicle` and
``rda.simulate`` (adaptive LSODA): the tests check that positions and
angles agree to 1e-3 m / 1e-3 rad with the default step (see
:func:`simulate_batch`; RRC ROV II with +-20 % M and +-30 % D: about 0.077 s);
a divergence is reported, never silent; pass a smaller ``dt``
for stiffer loops.
"""

from dataclasses import dataclass, field

import numpy as np

from rda_core.batch_simulation import BatchResult, sample_vehicle, simulate_batch
from rda_core.control import _base as B
from rda_core.control.metrics import step_metrics
from rda_core.errors import ConfigurationError
from rda_core.vehicles.batch import VehicleBatch

GROUPS = ("M", "D", "g", "C", "buoyancy")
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

    def parameters(self, setpoint):
        """Rows (N, n_p) of the uncertain vehicle law's parameters for a constant ``setpoint`` (6,)."""
        n = len(self)
        a, b = self.coriolis_bound
        extra = [np.full((n, 1), a), np.full((n, 1), b), self.coriolis,
                 np.broadcast_to(np.asarray(setpoint, dtype=float).reshape(6), (n, 6))]
        return np.ascontiguousarray(np.concatenate([self.batch.parameters(self.vehicle.T)] + extra, axis=1))


def sample(vehicle, n_samples, bounds=None, seed=None, per_matrix=False, corners=None):
    """Draw perturbed models.

    Parameters
    ----------
    vehicle : MatrixVehicle
    n_samples : int
    bounds : dict, optional  (module docstring; default :data:`DEFAULT_BOUNDS`)
    seed : int, optional
    per_matrix : bool  one factor per group instead of per entry
    corners : ndarray (N, 5), optional
        Explicit unit draws in [-1, 1] per group (M, D, g, C, buoyancy),
        with ``per_matrix`` semantics (used by :func:`worst_case`).
    """
    B.require_matrix_vehicle(vehicle, "robustness")
    bounds = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    unknown = [k for k in bounds if k not in GROUPS]
    if unknown:
        raise ConfigurationError(f"unknown bound groups {unknown}; use {GROUPS}")
    rng = np.random.default_rng(seed)
    n = int(n_samples) if corners is None else len(corners)
    if n < 1:
        raise ConfigurationError("n_samples must be >= 1")

    def draw(key, shape):
        if corners is not None:
            val = corners[:, GROUPS.index(key)].reshape((n,) + (1,) * len(shape))
            return np.broadcast_to(val, (n,) + shape)
        if per_matrix:
            return np.broadcast_to(rng.uniform(-1, 1, size=(n,) + (1,) * len(shape)), (n,) + shape)
        return rng.uniform(-1, 1, size=(n,) + shape)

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
        ms = [step_metrics(t, y[k], r, sc) for k in range(y.shape[0])]
        metrics[d] = {key: np.array([m[key] for m in ms]) for key in ("overshoot", "settling_time",
                                                                    "steady_state_error", "IAE")}
        if specs.get("max_overshoot") is not None:
            passed &= metrics[d]["overshoot"] <= specs["max_overshoot"]
        if specs.get("max_settling") is not None:
            passed &= metrics[d]["settling_time"] <= specs["max_settling"]
    if specs.get("max_saturation") is not None:
        passed &= sat / t_final <= specs["max_saturation"]
    return metrics, passed


def monte_carlo(vehicle, controller, t_final=100.0, n_samples=100, bounds=None, seed=0, *,
                setpoint=(0.5, 0, 1, 0, 0, 0), per_matrix=False, specs=None, dofs=("x", "y", "z", "psi"),
                dt=None, n_points=201, nominal=True, cancel=None, progress=None):
    """Monte Carlo of the closed loop over perturbed models, all samples in one batched integration.

    Parameters
    ----------
    vehicle : MatrixVehicle
    controller : controller block (its law is the nominal design; a model-based
        controller keeps the model it was designed on)
    t_final : float  [s]
    n_samples : int
    bounds : dict, optional  (module docstring)
    seed : int
    setpoint : array_like (6,)  constant eta_d [m, rad]
    per_matrix : bool
    specs : dict, optional  ``max_overshoot`` [%], ``max_settling`` [s], ``max_saturation`` [-];
        default 10 %, 60 s, no saturation limit
    dofs : sequence of str  judged DOFs
    dt : float  RK4 step [s]
    n_points : int  output times
    nominal : bool  also run the unperturbed model alone (adaptive ``rda.simulate``)
    cancel : threading.Event, optional
    progress : callable, optional  ``progress(fraction)``

    Returns
    -------
    MonteCarloResult
    """
    import time

    from rda_core.simulation import simulate
    specs = {"max_overshoot": 10.0, "max_settling": 60.0, "max_saturation": None, **(specs or {})}
    samples = sample(vehicle, n_samples, bounds, seed, per_matrix)
    eta_d = np.asarray(setpoint, dtype=float).reshape(6)
    start = time.perf_counter()
    br = simulate_batch(samples, controller, t_final, eta_d, dt, n_points, cancel=cancel, progress=progress)
    t, X, sat, names = br.t, br.x, br.saturation_time, br.state_names
    wall = time.perf_counter() - start
    metrics, passed = _judge(t, X, names, eta_d, dofs, sat, specs, t_final)
    nom = simulate(vehicle, t_final, controller=controller, setpoint=eta_d, t_eval=t) if nominal else None
    return MonteCarloResult(t=t, x=X, state_names=names, setpoint=eta_d, samples=samples, saturation_time=sat,
                            metrics=metrics, specs=specs, passed=passed, nominal=nom, wall_time=wall,
                            dofs=tuple(dofs))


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
               criterion="overshoot", dofs=("x", "y", "z", "psi"), specs=None, dt=None, n_points=201):
    """Evaluate every corner of the bounds (one factor per group, +-1) and re-run the worst.

    The paper's "only the maximum value (worst-case perturbation) is used":
    with G groups in ``bounds`` there are 2^G corners (the C term's sign
    vector is all +1 or all -1).  ``criterion``: ``"overshoot"`` (largest
    overshoot over ``dofs``), ``"settling_time"``, or ``"IAE"`` (sum).
    """
    from rda_core.simulation import simulate
    bounds = dict(DEFAULT_BOUNDS if bounds is None else bounds)
    groups = [g for g in GROUPS if g in bounds]
    K = 2 ** len(groups)
    corners = np.zeros((K, len(GROUPS)))
    for k in range(K):
        for j, g in enumerate(groups):
            corners[k, GROUPS.index(g)] = 1.0 if (k >> j) & 1 else -1.0
    samples = sample(vehicle, K, bounds, corners=corners)
    eta_d = np.asarray(setpoint, dtype=float).reshape(6)
    specs = {"max_overshoot": 10.0, "max_settling": 60.0, "max_saturation": None, **(specs or {})}
    br = simulate_batch(samples, controller, t_final, eta_d, dt, n_points)
    t, X, sat, names = br.t, br.x, br.saturation_time, br.state_names
    metrics, passed = _judge(t, X, names, eta_d, dofs, sat, specs, t_final)
    if criterion == "overshoot":
        scores = np.max([metrics[d]["overshoot"] for d in dofs], axis=0)
    elif criterion == "settling_time":
        scores = np.max([metrics[d]["settling_time"] for d in dofs], axis=0)
    elif criterion == "IAE":
        scores = np.sum([metrics[d]["IAE"] for d in dofs], axis=0)
    else:
        raise ConfigurationError(f"criterion must be 'overshoot', 'settling_time' or 'IAE', got {criterion!r}")
    worst = int(np.argmax(scores))
    mc = MonteCarloResult(t=t, x=X, state_names=names, setpoint=eta_d, samples=samples, saturation_time=sat,
                          metrics=metrics, specs=specs, passed=passed, dofs=tuple(dofs))
    run = simulate(sample_vehicle(samples, worst, eta_d), t_final, controller=controller, setpoint=eta_d,
                   t_eval=t)
    return WorstCaseResult(corners=corners, scores=scores, worst=worst, monte_carlo=mc, run=run)


__all__ = ["monte_carlo", "worst_case", "sample", "sample_vehicle", "simulate_batch", "BatchResult", "MonteCarloResult",
           "WorstCaseResult", "Samples", "DEFAULT_BOUNDS", "GROUPS"]
