"""Batched closed-loop integration of many parameter sets (the engine of :mod:`rda_core.robustness`).

The batched simulation is another integrator over the plant's batched kernel
(:mod:`rda_core.jit`): every sample's closed loop (vehicle + thrusters +
controller) is integrated by a compiled fixed-step scheme, the samples in
parallel.  The scheme is Cox & Matthews' ETDRK4, which integrates exactly the
diagonal linear part the blocks declare (``stiff_rates``: the first-order
thruster lag -1/T_c; a propeller model's motor -R/L, flow damping -d_f0/m_f,
motor lag -1/tau_m; and, from a thruster controller, the rate its loop adds
on a thruster state, :func:`exact_rates`: the current loop's -K_ci/L) and is
classical RK4 on every other state, so the step is limited by the vehicle's
own modes, not by the 0.02 s lag or the ~3,000 1/s current loop.  The
controller's loops and, with propeller thrusters, the shaft and flow dynamics
left to RK4 limit it too: :func:`stable_step` takes the largest step that is
stable on the plant's linearisation at rest (and at full command).

:class:`UncertainVehicle` is one perturbed parameter set as a vehicle block
(the law :func:`rda_core.laws.vehicle.uncertain_matrix_vehicle`); it is what
both the batched run and a sample's own adaptive ``rda.simulate`` run
evaluate.
"""

from __future__ import annotations

import math

import numpy as np

from rda_core.errors import ConfigurationError, SimulationCancelled, SimulationError, UnknownSignalError
from rda_core.jit import etdrk4_coefficients
from rda_core.names import ETA_NAMES, NU_NAMES

#: |state| above this is reported as divergence (as :mod:`rda_core.simulation`)
DIVERGENCE_LIMIT = 1e8


class UncertainVehicle:
    """A matrix vehicle with perturbed parameters and the paper's unmodelled force bound.

    Parameters
    ----------
    nominal : MatrixVehicle
        Names, thrusters, limits and actuators come from it.
    parameters : ndarray (n_p,)
        The uncertain law's parameter vector: the matrix vehicle's, then
        ``[a, b, s (6), eta_d (6)]`` (see :func:`rda_core.laws.vehicle.uncertain_matrix_vehicle`).
    label : str
    matrices : dict, optional
        ``M, D_lin, D_quad, W, B, r_G, r_B`` of this parameter set (what a
        controller bound to it designs on); default the nominal's.
    """

    law = "rda_core.laws.vehicle:uncertain_matrix_vehicle"
    disturbance_port = True

    def __init__(self, nominal, parameters, label="sample", matrices=None):
        self._nominal = nominal
        self._p = np.ascontiguousarray(parameters, dtype=float)
        self._p.setflags(write=False)
        self.name = f"{getattr(nominal, 'name', 'vehicle')} {label}"
        for attr in ("state_names", "state_units", "input_names", "input_units", "input_limits", "T",
                     "actuated_dofs", "default_atol", "output_names", "output_units"):
            setattr(self, attr, getattr(nominal, attr))
        mats = matrices or {k: getattr(nominal, k) for k in ("M", "D_lin", "D_quad", "W", "B", "r_G", "r_B")}
        for key, value in mats.items():
            setattr(self, key, value)
        self.stiff_rates = getattr(nominal, "stiff_rates", None)

    def default_thruster_controller(self):
        """The nominal vehicle's thruster controller (its file's ``[thrusters] controller``), or None."""
        make = getattr(self._nominal, "default_thruster_controller", None)
        return make() if make is not None else None

    def g(self, eta):
        """Restoring forces g(eta) [N, N m] of this parameter set."""
        from rda_core.jit import cached_function
        restoring = cached_function("rda_core.laws.vehicle:restoring", "W, B, r_G, r_B, phi, theta")
        return np.array(restoring(float(self.W), float(self.B), np.asarray(self.r_G, dtype=float),
                                  np.asarray(self.r_B, dtype=float), float(eta[3]), float(eta[4])))

    def parameters(self, current=None):
        if current is not None and not current.is_zero:
            raise ConfigurationError("perturbed samples have no ocean current")
        return self._p

    def default_state(self):
        return self._nominal.default_state()

    def default_actuators(self):
        return self._nominal.default_actuators()


def sample_vehicle(samples, k, setpoint):
    """Sample ``k`` as a vehicle block, for ``rda.simulate`` (constant ``setpoint``: the C term uses it)."""
    bt = samples.batch
    mats = {"M": bt.M[k], "D_lin": bt.D_lin[k], "D_quad": bt.D_quad[k], "W": float(bt.W[k]), "B": float(bt.B[k]),
            "r_G": bt.r_G[k], "r_B": bt.r_B[k]}
    return UncertainVehicle(samples.vehicle, samples.parameters(setpoint)[k], f"sample {k}", mats)


class BatchResult:
    """What :func:`simulate_batch` returns.

    Attributes
    ----------
    t : ndarray (n_t,)  [s]
    x : ndarray (N, n_t, n_states)  ``x[sample, time, state]``
    state_names, state_units : tuple of str
    saturation_time : ndarray (N,)  [s] time with a command beyond its limits
    wall_time : float  [s]

    ``res["z"]`` is the (N, n_t) signal of a state; :meth:`sample` gives one
    sample's trajectory; :meth:`to_csv` writes a long-format table.
    """

    def __init__(self, t, x, state_names, state_units, saturation_time, wall_time):
        self.t, self.x = t, x
        self.state_names, self.state_units = tuple(state_names), tuple(state_units)
        self.saturation_time = saturation_time
        self.wall_time = wall_time
        self._index = {n: i for i, n in enumerate(self.state_names)}

    def __len__(self):
        return self.x.shape[0]

    def __repr__(self):
        return (f"<BatchResult {len(self)} samples x {len(self.t)} times to t = {self.t[-1]:g} s, "
                f"{self.wall_time * 1e3:.0f} ms>")

    def __getitem__(self, name):
        if name not in self._index:
            raise UnknownSignalError(f"no state {name!r}; available: {', '.join(self.state_names)}")
        return self.x[:, :, self._index[name]]

    def units(self, name):
        """Unit of a state."""
        return self.state_units[self._index[name]]

    @property
    def eta(self):
        """(N, n_t, 6) positions and Euler angles [m, rad]."""
        return self.x[:, :, [self._index[n] for n in ETA_NAMES]]

    @property
    def nu(self):
        """(N, n_t, 6) body velocities [m/s, rad/s]."""
        return self.x[:, :, [self._index[n] for n in NU_NAMES]]

    def sample(self, k):
        """Sample k's states (n_t, n_states)."""
        return self.x[k]

    def to_csv(self, path=None):
        """Long-format CSV (``sample, t [s], state [unit], ...``); returned as text when ``path`` is None."""
        header = ",".join(["sample", "t [s]"] + [f"{n} [{u}]" for n, u in zip(self.state_names, self.state_units)])
        lines = [header]
        for k in range(len(self)):
            for j, tj in enumerate(self.t):
                lines.append(",".join([str(k), repr(float(tj))] + [repr(float(v)) for v in self.x[k, j]]))
        text = "\n".join(lines) + "\n"
        from rda_core.simulation import text_or_file
        return text_or_file(text, path)


def _default_step(samples, lam, plant, setpoint):
    """The batched step [s]: RK4 must be stable on what the exact linear part ``lam`` leaves.

    The vehicle's linear damping rates -diag(M^-1 D_lin) of the nominal model
    are in ``lam``; a sample's own rates differ from them by its perturbation,
    and that residual (plus the thrusters' lag if it is not in ``lam``) must
    stay inside RK4's stability interval (2.78 / rate); 2 / rate keeps a margin.
    The step is also at most 0.1 s (0.04 s without an exact thruster lag):
    the controllers' own fast loops (a sliding-mode boundary layer) need it
    for the stated 1e-3 agreement with adaptive single runs.  Then at most :func:`stable_step`
    (stable on the plant's linearisation; with propeller thrusters at most 0.04 s).
    """
    nv = len(plant.vehicle.state_names)
    Minv, D = samples.batch.Minv, samples.batch.D_lin
    rates = np.einsum("nij,nji->ni", Minv, D)                       # diag(M^-1 D) per sample
    residual = float(np.max(np.abs(rates + lam[None, :6]))) if nv >= 6 else float(np.max(rates))
    unhandled = np.abs(plant.stiff_rates[nv:]) == 0
    fastest = max(residual, 1e-9)
    step = min(0.1, 2.0 / fastest) if not unhandled.all() or not len(unhandled) else min(0.04, 2.0 / fastest)
    return stable_step(plant, setpoint, step)


def exact_rates(plant) -> np.ndarray:
    """The diagonal linear rates [1/s] ETDRK4 integrates exactly: the blocks' ``stiff_rates``, with a drive's.

    A thruster controller closing a loop around a thruster state adds to that state's
    rate (``actuator_stiff_rates``: the current loop's ``-K_ci / L`` on top of the
    motor's ``-R / L``).  When a limit of the loop is active the state's true rate is
    smaller (the clipped loop adds nothing): the exact part ``lam`` then exceeds it by
    ``c`` and the explicit remainder carries ``+c``; ETDRK4 stays stable for any step as
    long as ``c < |lam|`` (its stiff limit iterates ``x -> (c / |lam|) x + ...``), which
    holds because the loop's rate adds to the motor's.
    """
    lam = np.array(plant.stiff_rates, dtype=float)
    add = getattr(plant.drive, "actuator_stiff_rates", None)
    if add is not None:
        lam[plant.slices[1]] += np.asarray(add, dtype=float)
    return lam


#: the margin kept below the stability limit of the actuators' step (that of the damping rule: 2 / 2.78)
STEP_MARGIN = 2.0 / 2.78
#: the largest batched step [s] with propeller thrusters (see :func:`stable_step`)
PROPELLER_CAP = 0.04
#: ratio between the candidate steps of :func:`stable_step`
_STEP_RATIO = 0.8


def step_matrix(J, lam, h: float) -> np.ndarray:
    """One ETDRK4 step of the linear system ``x' = J x`` with the exact part ``diag(lam)``: ``x_1 = S x_0``.

    The scheme of :func:`integrate_rows` (Cox & Matthews' stages, with ``N(x) = (J - diag(lam)) x``)
    written as matrices; its spectral radius against that of the exact ``e^(h J)`` tells whether the
    step is stable on that linearisation.
    """
    J = np.asarray(J, dtype=float)
    E, E2, Q, f1, f2, f3, _ = etdrk4_coefficients(lam, h)
    B = J - np.diag(lam)
    QB = Q[:, None] * B
    A = np.diag(E2) + QB                                    # a = E2 x + Q N(x)
    Bm = np.diag(E2) + QB @ A                               # b = E2 x + Q N(a)
    C = E2[:, None] * A + QB @ (2.0 * Bm - np.eye(len(lam)))    # c = E2 a + Q (2 N(b) - N(x))
    return np.diag(E) + f1[:, None] * B + 2.0 * f2[:, None] * (B @ A + B @ Bm) + f3[:, None] * (B @ C)


def propeller_parts(actuators) -> list:
    """The propeller thruster blocks with states among ``actuators`` (its parts when side by side)."""
    from rda_core.thrusters.propellers import PropellerThrusters
    parts = getattr(actuators, "parts", (actuators,)) if actuators is not None else ()
    return [b for b in parts if isinstance(b, PropellerThrusters) and len(b.state_names)]


def is_stable(J, lam, h: float) -> bool:
    """Whether one ETDRK4 step (:func:`step_matrix`) on ``x' = J x`` grows no mode faster than the exact flow.

    Its spectral radius must be at most ``max(1, e^(h max Re lambda(J))) + 1e-6``: a closed loop
    that is itself unstable at that state may grow as fast as it does, no faster (1e-6: above the
    rounding of the eigenvalues of a matrix with entries of 10^4 1/s, far below a real instability).
    """
    from scipy.linalg import eigvals
    growth = float(np.max(np.real(eigvals(J))))
    return float(np.max(np.abs(eigvals(step_matrix(J, lam, h))))) <= max(1.0, math.exp(growth * h)) + 1e-6


def probe_states(plant) -> list[np.ndarray]:
    """States at which :func:`stable_step` linearises the plant: the initial state, and the same with
    every propeller thruster at its steady state for its lowest and its highest command.

    The shaft and flow laws are quadratic in the shaft speed and the axial flow (``Q ~ n|n|``,
    ``d_f |u_p| u_p``, the blade forces ~ V_r^2), so their rates grow with speed and are largest
    at full command; at rest (the initial state) they vanish.
    """
    x0 = np.asarray(plant.default_state(), dtype=float)
    acts = plant.actuators
    props = propeller_parts(acts)
    if not props:
        return [x0]
    out = [x0]
    for side in (0, 1):
        xa = []
        for b in getattr(acts, "parts", (acts,)):
            if any(b is q for q in props):
                lim = np.asarray(b.input_limits, dtype=float)
                xa.append(np.tile(np.asarray(b.steady_state(float(lim[0, side])), dtype=float), len(b.names)))
            else:
                xa.append(np.asarray(b.initial_state(), dtype=float))
        x = x0.copy()
        x[plant.slices[1]] = np.concatenate(xa)
        out.append(x)
    return out


def stable_step(plant, setpoint, cap: float) -> float:
    """The largest step [s] (at most ``cap``) on which ETDRK4 is stable for this plant's own dynamics.

    The exact part (:func:`exact_rates`) takes the declared diagonal rates (the thruster lag, the
    motor current and its loop, the flow damping); what is left is integrated explicitly: the
    controller's loops and, with propeller thrusters, the shaft's load and friction, the axial
    flow's quadratic damping and blade forces, the shaft-speed loop and the couplings between
    current, speed and flow.  Rule: the plant is linearised (the compiled forward-difference
    Jacobian, :func:`rda_core.jit.plant_jacobian`) at :func:`probe_states`; candidate steps
    ``cap / STEP_MARGIN * 0.8^k`` are tried from the largest, and the first on which one step
    grows no mode faster than the exact flow does at every probe (:func:`is_stable`) is kept,
    times :data:`STEP_MARGIN` (the margin of the damping rule); a step stable at ``cap /
    STEP_MARGIN`` gives ``cap``.  RRC ROV II's ``axial_flow`` thrusters under the combined
    controller: flow and shaft modes at -140 1/s at full command (RK4 alone would be stable below
    2.78 / 140 = 0.020 s), step 0.013 s.  BlueROV2 Heavy (T200 curve) under its default PID: the
    0.04 s of the damping rule is unstable at rest (one step grows a mode 3.7-fold), 0.020 s.

    With propeller thrusters the step is also at most :data:`PROPELLER_CAP`: their limits (current,
    torque, power, supply) switch the loops on and off, and across each switch a fixed step is only
    first-order accurate (measured on RRC ROV II, 30 s of the paper's scenario, ``ambient_flow``
    under power control: 1.4e-3 m from the adaptive run at 0.1 s, 1.9e-4 m at 0.05 s).  The rule
    is about stability, not accuracy: BlueROV2 Heavy's T200 set (a 5e-5 kg m^2 shaft behind a
    6,000 1/s current loop) under its default PID is stable at the rule's 0.026 s but converges only
    about linearly in the step (1.2-2.4e-2 m/rad over 20 s; 4e-4 at 0.001 s): pass ``dt`` there.
    """
    probes = probe_states(plant)
    if len(probes) > 1:
        cap = min(cap, PROPELLER_CAP)
    jac = plant.jacobian_kernel()
    r = np.asarray(setpoint, dtype=float).reshape(-1)
    lam = exact_rates(plant)
    Js = [jac(0.0, x, r) for x in probes]
    h = cap / STEP_MARGIN
    while h > 1e-6:
        if all(is_stable(J, lam, h) for J in Js):
            return min(cap, STEP_MARGIN * h)
        h *= _STEP_RATIO
    raise SimulationError("batched run: no stable step above 1 us for this plant (pass dt)")


def batch_plant(vehicle, controller, actuators="default"):
    """The plant a batched run integrates: ``rda.build_plant``'s (with the vehicle's thruster controller)."""
    from rda_core.simulation import build_plant
    return build_plant(vehicle, controller, actuators)


def simulate_batch(samples, controller, t_final: float, setpoint, dt: float | None = None, n_points: int = 201,
                   actuators="default", cancel=None, progress=None) -> BatchResult:
    """Integrate every sample's closed loop (compiled fixed-step ETDRK4, samples in parallel).

    ``dt=None``: ``min(0.1 s, 2 / max(D_lin,ii / M_ii))`` over all samples with
    a stiff linear part declared (the fastest damping mode, RRC ROV II's
    roll, inside RK4's stability interval of 2.78), ``min(0.04 s, ...)``
    otherwise; then at most :func:`stable_step` (stable on the closed loop's linearisation).  The
    step is shortened so that it divides the output interval.  The plant is
    ``rda.build_plant``'s: with the vehicle's own thruster controller when
    ``actuators="default"``.

    Parameters
    ----------
    samples : rda_core.robustness.Samples
    controller : controller
    t_final : float  [s]
    setpoint : array_like (6,)  constant eta_d [m, rad]
    dt : float, optional  [s]
    n_points : int  output times (evenly spaced)
    actuators : "default", None or actuator block
    cancel : threading.Event, optional  checked between chunks of output times
    progress : callable, optional  ``progress(fraction)``

    Returns
    -------
    BatchResult
    """
    veh = samples.vehicle
    eta_d = np.asarray(setpoint, dtype=float).reshape(6)
    P = samples.parameters(eta_d)
    plant = batch_plant(UncertainVehicle(veh, P[0]), controller, actuators)
    if dt is None:
        dt = _default_step(samples, plant.stiff_rates, plant, eta_d)
    _, pa, pd, pc = plant.parameters()
    return integrate_rows(plant, (P, pa, pd, pc), eta_d[None, :], t_final, dt, n_points, cancel, progress)


def integrate_rows(plant, parameters: tuple, R, t_final: float, dt: float, n_points: int = 201, cancel=None,
                   progress=None) -> BatchResult:
    """Integrate one plant structure over rows of parameter sets and plant inputs (compiled ETDRK4).

    Parameters
    ----------
    plant : Plant
        Gives the structure (its kernels), the initial state and the limits.
    parameters : tuple of ndarray
        ``(PV, PA, PD, PC)``, each (N or 1, n_p): one parameter set per row, or one for all.
    R : ndarray (N or 1, n_r)
        The plant input (set point) per row, constant in time.
    t_final, dt : float  [s]
    n_points : int  output times (evenly spaced)
    cancel, progress : optional

    Returns
    -------
    BatchResult
    """
    import time

    P = [np.ascontiguousarray(np.atleast_2d(p), dtype=float) for p in parameters]
    R = np.ascontiguousarray(np.atleast_2d(R), dtype=float)
    n = max([p.shape[0] for p in P] + [R.shape[0]])
    if not (isinstance(n_points, (int, np.integer)) and n_points >= 2):
        raise ConfigurationError(f"n_points must be an integer >= 2, got {n_points!r}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigurationError(f"dt must be a positive number of seconds, got {dt}")
    t_out = np.linspace(0.0, float(t_final), int(n_points))
    interval = t_out[1] - t_out[0]
    m = max(1, math.ceil(interval / dt - 1e-9))
    coef = etdrk4_coefficients(exact_rates(plant), interval / m)
    lim = np.asarray(plant.command_source.input_limits, dtype=float)
    kern = plant.kernels().integrate_batch
    X0 = np.tile(plant.default_state(), (n, 1))
    out = np.empty((n, len(t_out), X0.shape[1]))
    sat, bad = np.zeros(n), np.full(n, -1, dtype=np.int64)
    start = time.perf_counter()
    # chunks of output times, so that cancel and progress are honoured during long runs
    chunk = max(2, (len(t_out) - 1) // 20 + 1)
    j0 = 0
    while j0 < len(t_out) - 1:
        if cancel is not None and cancel.is_set():
            raise SimulationCancelled(f"batched run cancelled at t = {t_out[j0]:.3f} s")
        j1 = min(len(t_out) - 1, j0 + chunk)
        seg = np.empty((n, j1 - j0 + 1, X0.shape[1]))
        kern(np.ascontiguousarray(t_out[j0:j1 + 1]), m, np.ascontiguousarray(out[:, j0] if j0 else X0), R,
             *P, coef, lim[:, 0].copy(), lim[:, 1].copy(), DIVERGENCE_LIMIT, seg, sat, bad)
        out[:, j0:j1 + 1] = seg
        if np.any(bad >= 0):
            k = int(np.argmax(bad >= 0))
            t_bad = float(t_out[j0 + bad[k]])
            raise SimulationError(f"batched run: row {k} diverged before t = {t_bad:.3g} s (reduce dt)", t=t_bad)
        j0 = j1
        if progress is not None:
            progress(j0 / (len(t_out) - 1))
    return BatchResult(t_out, out, plant.state_names, plant.state_units, sat, time.perf_counter() - start)


__all__ = ["simulate_batch", "integrate_rows", "sample_vehicle", "BatchResult", "UncertainVehicle", "batch_plant",
           "exact_rates", "stable_step", "step_matrix", "is_stable", "probe_states", "propeller_parts",
           "PROPELLER_CAP", "STEP_MARGIN"]
