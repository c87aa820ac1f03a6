"""Batched closed-loop integration of many parameter sets (the engine of :mod:`rda_core.robustness`).

The batched simulation is another integrator over the plant's batched kernel
(:mod:`rda_core.jit`): every sample's closed loop (vehicle + thrusters +
controller) is integrated by a compiled fixed-step scheme, the samples in
parallel.  The scheme is Cox & Matthews' ETDRK4, which integrates exactly the
diagonal linear part the blocks declare (``stiff_rates``: the first-order
thruster lag -1/T_c) and is classical RK4 on every other state, so the step
is limited by the vehicle's own modes, not by the 0.02 s lag.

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
from rda_core.model import Plant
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


def _default_step(samples, lam, plant):
    """The batched step [s]: RK4 must be stable on what the exact linear part ``lam`` leaves.

    The vehicle's linear damping rates -diag(M^-1 D_lin) of the nominal model
    are in ``lam``; a sample's own rates differ from them by its perturbation,
    and that residual (plus the thrusters' lag if it is not in ``lam``) must
    stay inside RK4's stability interval (2.78 / rate); 2 / rate keeps a margin.
    The step is also at most 0.1 s (0.04 s without an exact thruster lag):
    the controllers' own fast loops (a sliding-mode boundary layer) need it
    for the stated 1e-3 agreement with adaptive single runs.
    """
    nv = len(plant.vehicle.state_names)
    Minv, D = samples.batch.Minv, samples.batch.D_lin
    rates = np.einsum("nij,nji->ni", Minv, D)                       # diag(M^-1 D) per sample
    residual = float(np.max(np.abs(rates + lam[None, :6]))) if nv >= 6 else float(np.max(rates))
    unhandled = np.abs(plant.stiff_rates[nv:]) == 0
    fastest = max(residual, 1e-9)
    return min(0.1, 2.0 / fastest) if not unhandled.all() or not len(unhandled) else min(0.04, 2.0 / fastest)


def simulate_batch(samples, controller, t_final: float, setpoint, dt: float | None = None, n_points: int = 201,
                   actuators="default", cancel=None, progress=None) -> BatchResult:
    """Integrate every sample's closed loop (compiled fixed-step ETDRK4, samples in parallel).

    ``dt=None``: ``min(0.1 s, 2 / max(D_lin,ii / M_ii))`` over all samples with
    a stiff linear part declared (the fastest damping mode, RRC ROV II's
    roll, inside RK4's stability interval of 2.78), ``min(0.04 s, ...)``
    otherwise.  The step is shortened so that it divides the output interval.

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
    acts = veh.default_actuators() if actuators == "default" else actuators
    eta_d = np.asarray(setpoint, dtype=float).reshape(6)
    P = samples.parameters(eta_d)
    plant = Plant(UncertainVehicle(veh, P[0]), actuators=acts, controller=controller)
    if dt is None:
        dt = _default_step(samples, plant.stiff_rates, plant)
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
    coef = etdrk4_coefficients(plant.stiff_rates, interval / m)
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


__all__ = ["simulate_batch", "integrate_rows", "sample_vehicle", "BatchResult", "UncertainVehicle"]
