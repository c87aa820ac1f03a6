"""What the Sweeps page computes, as plain functions (rda_core calls only, no UI).

* :class:`SweepSpec`: everything the page collected, picklable;
* :func:`check_size`: sizes refused up front, with the reason (:data:`LIMITS`);
* :func:`sweep_job`: the generator target of the page's job (:class:`rda_app.jobs.Job`):
  it runs ``rda.robustness.monte_carlo``, ``rda.robustness.worst_case`` or
  ``rda.sweep.grid`` in its worker process, in chunks, and yields each chunk's
  metric values and pass/fail as the chunk finishes, then a summary.

Where the chunks run
--------------------
``RDA_DASK_SCHEDULER`` (e.g. ``tcp://scheduler:8786``) set: on that Dask cluster; the job's
worker process is the cluster's client, so Cancel (or the tab closing) cancels the
pending chunks across the cluster.  Unset: in the job's own worker process, one chunk
after the other, from the server's bounded pool (:mod:`rda_app.jobs`).  The app does not
start a ``LocalCluster`` of its own: a job's worker is a daemon process, which may not
start processes, and a per-server cluster would hold two more processes competing with
the pool for the same CPUs (measured on this 2-core machine: 2.3 s to start one with
two workers, and another 0.4 s before a worker has imported rda_core).
"""

import os
import queue
import threading
from typing import NamedTuple

import numpy as np

import rda_core as rda
from rda_app.components import controllers
from rda_app.components.errors import InputError

#: environment variable naming the Dask scheduler the sweeps run on
SCHEDULER_ENV = "RDA_DASK_SCHEDULER"
KINDS = {"Monte Carlo": "monte_carlo", "Worst case (corners)": "worst_case", "Parameter grid": "grid"}
METRICS = {"overshoot [%]": "overshoot", "2 % settling time [s]": "settling_time", "IAE": "IAE"}
DOFS = ("x", "y", "z", "psi")
#: the paper's scenario
SETPOINT = (0.5, 0.0, 1.0, 0.0, 0.0, 0.0)
#: the uncertainty groups offered (relative half-widths, :data:`rda_core.robustness.DEFAULT_BOUNDS`)
BOUND_GROUPS = {"M": "mass and added mass", "D": "damping", "g": "restoring lever"}
#: the scale groups a grid offers (rda.sweep.SCALES)
GRID_GROUPS = ("mass", "damping")
#: Largest sweep per job: samples (or grid points), and samples x simulated seconds.  In this
#: server's pool one process integrates about 12,000 sample-seconds per second on this machine
#: (benchmarks/bench_sweep.py), so the local budget is a few minutes of one worker.
LIMITS = {"local": {"samples": 20_000, "sample_seconds": 2.0e6},
          "dask": {"samples": 1_000_000, "sample_seconds": 1.0e8}}
#: samples per chunk in this server's pool (progress, partial results and cancel between chunks)
LOCAL_CHUNK = 250


def scheduler_address():
    """The configured Dask scheduler (``RDA_DASK_SCHEDULER``), or "" to run in the server's pool."""
    return os.environ.get(SCHEDULER_ENV, "").strip()


class SweepSpec(NamedTuple):
    """Picklable arguments of one sweep (the vehicle is reloaded in the worker)."""

    vehicle: object              # rda_app.runner.VehicleSource
    controller: str              # class name; its default_for(vehicle) gains
    kind: str                    # a value of KINDS
    t_final: float
    n_samples: int = 500
    seed: int = 0
    bounds: dict = None          # group -> relative half-width
    scales: dict = None          # grid: group -> factors
    dof: str = "z"
    metric: str = "overshoot"
    max_overshoot: float = 10.0
    max_settling: float = 60.0
    scheduler: str = ""
    setpoint: tuple = SETPOINT

    @property
    def size(self):
        """Samples, corners or grid points of the sweep."""
        if self.kind == "worst_case":
            return 2 ** len(self.bounds or {})
        if self.kind == "grid":
            return int(np.prod([len(v) for v in (self.scales or {}).values()] or [1]))
        return int(self.n_samples)


def parse_factors(name, text):
    """``"0.8, 1, 1.2"`` -> [0.8, 1.0, 1.2]; an empty field is no axis; a bad entry names the field."""
    values = []
    for item in str(text).replace(";", ",").split(","):
        item = item.strip()
        if not item:
            continue
        try:
            v = float(item)
        except ValueError:
            raise InputError(f"{name}: {item[:30]!r} is not a number (factors separated by commas)") from None
        if not (np.isfinite(v) and 0 < v <= 10):
            raise InputError(f"{name}: factor {item[:30]} must be in (0, 10]")
        values.append(v)
    return values


def check_size(spec):
    """Refuse a sweep beyond this server's limits (:data:`LIMITS`), naming the field and the limit."""
    where = "dask" if spec.scheduler else "local"
    lim = LIMITS[where]
    n = spec.size
    hint = ("" if spec.scheduler else
            f"; set {SCHEDULER_ENV} to a Dask scheduler for larger sweeps (README, Sweeps and scale-out)")
    what = {"grid": "grid points", "worst_case": "corners"}.get(spec.kind, "samples")
    if n < 1:
        raise InputError(f"{what}: the sweep has no {what}")
    if n > lim["samples"]:
        raise InputError(f"{what}: {n:,} is more than the {lim['samples']:,} this server runs in one sweep{hint}")
    cost = n * float(spec.t_final)
    if cost > lim["sample_seconds"]:
        raise InputError(f"{what} x duration: {n:,} x {spec.t_final:g} s = {cost:.3g} sample-seconds, more than "
                         f"this server's {lim['sample_seconds']:.3g}{hint}")
    return n


#: how long a Dask scheduler may take to answer (dask.distributed retries a refused connection until then)
CONNECT_TIMEOUT = "10s"


def _connect(address):
    """A ``dask.distributed.Client`` of ``address``, or None; an unreachable scheduler is an InputError."""
    if not address:
        return None
    try:
        import distributed
    except ImportError:
        raise InputError(f"{SCHEDULER_ENV}={address!r}, but dask.distributed is not installed on this server "
                         "(pip install 'rda[scale]')") from None
    try:
        return distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"{SCHEDULER_ENV}: the Dask scheduler {address!r} did not answer ({exc})") from None


def _run(spec, vehicle, ctl, executor, report, cancel, on_chunk):
    specs = {"max_overshoot": spec.max_overshoot, "max_settling": spec.max_settling}
    dofs = tuple(d for d in DOFS if d in vehicle.state_names)
    common = dict(dofs=dofs, executor=executor, progress=report, cancel=cancel, on_chunk=on_chunk)
    chunk = None if executor is not None else LOCAL_CHUNK
    if spec.kind == "monte_carlo":
        mc = rda.robustness.monte_carlo(vehicle, ctl, float(spec.t_final), int(spec.n_samples), dict(spec.bounds),
                                        int(spec.seed), setpoint=list(spec.setpoint), specs=specs, nominal=False,
                                        n_points=101, chunk_size=chunk, **common)
        return int(np.sum(~mc.passed)), len(mc.passed)
    if spec.kind == "worst_case":
        wc = rda.robustness.worst_case(vehicle, ctl, float(spec.t_final), dict(spec.bounds),
                                       setpoint=list(spec.setpoint), specs=specs, n_points=101,
                                       chunk_size=None if executor is None else 1, **common)
        return int(np.sum(~wc.monte_carlo.passed)), len(wc.scores)
    g = rda.sweep.grid(vehicle, ctl, float(spec.t_final), scales=dict(spec.scales), setpoints=[list(spec.setpoint)],
                       specs=specs, n_points=101, chunk_size=chunk, **common)
    return int(np.sum(~g.passed)), len(g)


def _part(spec, chunk):
    """The picklable part the page receives for one chunk."""
    values = np.asarray(chunk["metrics"][spec.dof][spec.metric], dtype=float)
    return {"type": "chunk", "start": int(chunk["start"]), "stop": int(chunk["stop"]), "values": values,
            "passed": np.asarray(chunk["passed"], dtype=bool)}


def sweep_job(spec, report=None, cancel=None):
    """Worker: run the sweep in chunks; yield each chunk's part as it finishes, then the summary.

    The sweep runs in a thread of this worker process (the chunks' callbacks cannot yield),
    and its chunks reach the page through a queue; an error or a cancel in the thread is
    raised here, after the chunks that finished were sent.
    """
    import time
    vehicle = spec.vehicle.load()
    ctl = controllers.start(vehicle, spec.controller)
    if spec.dof not in vehicle.state_names:
        raise InputError(f"DOF: {spec.dof!r} is not a state of {vehicle.name}")
    executor = _connect(spec.scheduler)
    parts, outcome = queue.Queue(), {}

    def body():
        try:
            outcome["counts"] = _run(spec, vehicle, ctl, executor, report, cancel,
                                     lambda chunk: parts.put(_part(spec, chunk)))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the generator below
            outcome["error"] = exc
    t0 = time.perf_counter()
    thread = threading.Thread(target=body, name="rda-sweep", daemon=True)
    thread.start()
    try:
        while thread.is_alive() or not parts.empty():
            try:
                yield parts.get(timeout=0.1)
            except queue.Empty:
                continue
    finally:
        thread.join()
        if executor is not None:
            executor.close()
    if "error" in outcome:
        raise outcome["error"]
    failed, n = outcome["counts"]
    where = f"the Dask cluster at {spec.scheduler}" if spec.scheduler else "this server's worker pool"
    yield {"type": "done", "failed": failed, "n": n, "seconds": time.perf_counter() - t0, "where": where}


def build_spec(source, vehicle, controller, kind, t_final, n_samples, seed, bounds_percent, grid_text, dof, metric,
               max_overshoot, max_settling):
    """The :class:`SweepSpec` of the page's fields, checked (every bad field raises an InputError naming it)."""
    if kind not in KINDS.values():
        raise InputError(f"Sweep: unknown kind {kind!r}")
    controllers.start(vehicle, controller)                   # the controller applies to the vehicle
    t = _number("Duration [s]", t_final, 0.0, open_low=True)
    bounds = {}
    for group, percent in bounds_percent.items():
        p = _number(f"Uncertainty of the {BOUND_GROUPS[group]} [%]", percent, 0.0, 90.0)
        if p > 0:
            bounds[group] = p / 100.0
    scales = {g: parse_factors(f"Grid: {g} factors", grid_text.get(g, "")) for g in GRID_GROUPS}
    scales = {g: v for g, v in scales.items() if v}
    if kind in ("monte_carlo", "worst_case") and not bounds:
        raise InputError("Uncertainty: every bound is 0 %; give at least one group a bound")
    if kind == "grid" and not scales:
        raise InputError("Grid: give factors for the mass or the damping (e.g. 0.8, 1, 1.2)")
    if not isinstance(n_samples, (int, np.integer)) or isinstance(n_samples, bool) or n_samples < 1:
        raise InputError(f"Samples: must be a whole number >= 1, got {n_samples!r}")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or not 0 <= seed < 2**63:
        raise InputError(f"Seed: must be a whole number from 0 to 2**63 - 1, got {seed!r}")
    if dof not in DOFS:
        raise InputError(f"DOF: unknown {dof!r}")
    if dof not in vehicle.state_names:
        raise InputError(f"DOF: {vehicle.name} has no state {dof!r}")
    if metric not in METRICS.values():
        raise InputError(f"Metric: unknown {metric!r}")
    spec = SweepSpec(vehicle=source, controller=controller, kind=kind, t_final=t, n_samples=int(n_samples),
                     seed=int(seed), bounds=bounds, scales=scales, dof=dof, metric=metric,
                     max_overshoot=_number("Overshoot limit [%]", max_overshoot, 0.0),
                     max_settling=_number("Settling limit [s]", max_settling, 0.0, open_low=True),
                     scheduler=scheduler_address())
    check_size(spec)
    return spec


def _number(name, value, low, high=None, open_low=False):
    if value is None or isinstance(value, bool):
        raise InputError(f"{name}: a number is required")
    v = float(value)
    if not np.isfinite(v) or v < low or (open_low and v == low) or (high is not None and v > high):
        rng = f"{'>' if open_low else '>='} {low:g}" + (f" and <= {high:g}" if high is not None else "")
        raise InputError(f"{name}: must be {rng}, got {value!r}")
    return v


def failure_summary(failed, n):
    """``(rate, low, high)`` [fractions] of ``failed`` of ``n`` (rda.robustness.failure_rate, 95 %)."""
    return rda.robustness.failure_rate(int(failed), int(n), 0.95)
