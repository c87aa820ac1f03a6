"""What the Controller tuner computes, as plain functions (rda_core calls only, no UI).

* :func:`gains_of`, :func:`build_controller` (from
  :mod:`rda_app.components.controllers`): the slider gains read from the
  class's ``GAINS``, and ``controller.with_gains`` with the values checked
  against each gain's bounds (a bad gain is reported with the field named);
* :func:`response`: one closed-loop run and its metrics
  (``rda.simulate`` and ``rda.control.metrics.response_metrics``);
* :func:`response_job` (the live response, from a :class:`ResponseSpec`),
  :func:`csv_job` (its CSV, when the download is clicked), :func:`tune_job`,
  :func:`monte_carlo_job`, :func:`worst_case_job`: generator targets for
  :class:`rda_app.jobs.Job` (they run in a worker process and yield
  picklable results).

numpy is used only to reshape results into plot columns (angles to degrees).
"""

import math
import time
from typing import NamedTuple

import numpy as np

import rda_core as rda
from rda_app.components import controllers
from rda_app.components.errors import InputError
from rda_core.control.metrics import response_metrics

#: plotted and scored DOFs
DOFS = ("x", "y", "z", "psi")
ETA = ("x", "y", "z", "phi", "theta", "psi")
#: the paper's scenario (its gains are rda.control.PAPER_GAINS)
PAPER_SETPOINT = (0.5, 0.0, 1.0, 0.0, 0.0, 0.0)
PAPER_T_FINAL = 100.0
#: metrics columns of the table: (key in response_metrics, label)
METRIC_COLUMNS = (("rise_time", "rise [s]"), ("settling_time", "2 % settling [s]"), ("overshoot", "overshoot [%]"),
                  ("steady_state_error", "sse [m, rad]"), ("IAE", "IAE"), ("ISE", "ISE"), ("ITAE", "ITAE"))
#: the table's header cells (the labels above, broken over lines to fit beside the controls)
METRIC_HEADERS = {"rise [s]": "rise<br>[s]", "2 % settling [s]": "2 % settling<br>[s]",
                  "overshoot [%]": "over&shy;shoot<br>[%]", "sse [m, rad]": "sse<br>[m, rad]"}
ACTUATOR_COLUMNS = (("effort", "effort [cmd s]"), ("saturation_time", "time in saturation [s]"))

gain_dofs = controllers.gain_dofs
gains_of = controllers.gains_of
build_controller = controllers.build
start_controller = controllers.start


def paper_pid():
    """The paper's PID (``rda.control.PAPER_GAINS``: Kp = [11, 11, 9, 1], Ki = [2, 4, 1, 2], Kd = [1, 1, 2, 1])."""
    return rda.control.PID.paper()


def is_paper_pid(name, gains):
    """True when ``gains`` are the paper's PID gains."""
    return name == "PID" and all(tuple(gains.get(k, ())) == tuple(v) for k, v in rda.control.PAPER_GAINS.items())


def scored_dofs(result_or_names):
    names = getattr(result_or_names, "state_names", result_or_names)
    return tuple(d for d in DOFS if d in names)


class Response(NamedTuple):
    """One run as the page shows it (picklable: it comes back from a worker process).

    Attributes
    ----------
    data : dict
        Plot columns (:func:`plot_columns`).
    metrics : dict
        ``rda.control.metrics.response_metrics`` of the scored DOFs.
    seconds : float
        Wall time of the simulation and its metrics [s].
    samples : int
        Output samples of the run.
    t_end : float
        Its last time [s].
    """

    data: dict
    metrics: dict
    seconds: float
    samples: int
    t_end: float

    @property
    def dofs(self):
        """The scored DOFs (the metrics table's rows)."""
        return tuple(d for d in self.metrics if d != "actuators")


def plot_columns(t, signals, setpoint):
    """Plot columns ``t, x, y, z, psi`` (psi in degrees) and ``*_d``; a missing DOF is NaN."""
    t = np.asarray(t, dtype=float)
    data = {"t": t}
    sp = np.broadcast_to(np.asarray(setpoint, dtype=float), (len(t), 6))
    for d in DOFS:
        y = signals.get(d)
        y = np.full(len(t), np.nan) if y is None else np.asarray(y, dtype=float)
        r = sp[:, ETA.index(d)]
        if d == "psi":
            y, r = np.degrees(y), np.degrees(r)
        data[d] = y
        data[f"{d}_d"] = np.array(r, dtype=float)
    return data


#: reference shapes of the live response
REFERENCES = {"Step set point": "step", "Smooth third-order model": "smooth", "Ramp (over 20 s)": "ramp"}


def reference(setpoint, kind, omega=0.2):
    """The set point as given ("step"), or a per-DOF reference function of rda_core's references.

    ``"smooth"``: omega^3 / (s + omega)^3 step responses (omega [rad/s]);
    ``"ramp"``: each DOF ramps to its set point over 20 s.
    """
    refs = rda.control.references
    if kind == "step":
        return list(setpoint)
    if kind == "smooth":
        if omega is None or not omega > 0:
            raise InputError(f"reference omega: must be > 0 rad/s, got {omega}")
        return refs.combine(**{n: refs.smooth(v, float(omega)) for n, v in zip(ETA, setpoint) if v})
    if kind == "ramp":
        return refs.combine(**{n: refs.ramp(v / 20.0, duration=20.0) for n, v in zip(ETA, setpoint) if v})
    raise InputError(f"reference shape: unknown {kind!r}")


def simulate(vehicle, controller, t_final, setpoint, cancel=None):
    """Simulate the closed loop and compute its metrics: ``(Response, SimulationResult)``."""
    start = time.perf_counter()
    res = rda.simulate(vehicle, float(t_final), controller=controller,
                       setpoint=setpoint if callable(setpoint) else list(setpoint), cancel=cancel)
    metrics = response_metrics(res, scored_dofs(res))
    data = plot_columns(res.t, {d: res[d] for d in DOFS if d in res.state_names}, res.inputs)
    return Response(data, metrics, time.perf_counter() - start, len(res.t), float(res.t[-1])), res


def response(vehicle, controller, t_final, setpoint):
    """The :class:`Response` of one closed-loop run (the numbers the page shows)."""
    return simulate(vehicle, controller, t_final, setpoint)[0]


class ResponseSpec(NamedTuple):
    """Picklable arguments of the live response: the vehicle's source, the controller the sliders
    describe (``controllers.for_worker``), the duration [s], the set point [m, rad] and the
    reference shape (:data:`REFERENCES`, ``omega`` [rad/s] for "smooth")."""

    vehicle: object          # rda_app.runner.VehicleSource
    controller: object
    t_final: float
    setpoint: tuple
    shape: str = "step"
    omega: float = 0.2


def _run_spec(spec, cancel=None):
    return simulate(spec.vehicle.load(), spec.controller, spec.t_final,
                    reference(spec.setpoint, spec.shape, spec.omega), cancel=cancel)


def response_job(spec, report=None, cancel=None):
    """Worker: the :class:`Response` of ``spec`` (:func:`simulate`).  Its CSV, which takes
    longer to write than the run takes, is made only when asked for (:func:`csv_job`)."""
    yield _run_spec(spec, cancel)[0]


def response_csv(spec, cancel=None):
    """The CSV (``SimulationResult.to_csv()``) of the run ``spec`` describes (the run is repeated:
    the same settings give the same run)."""
    return _run_spec(spec, cancel)[1].to_csv()


def csv_job(spec, report=None, cancel=None):
    """Worker: :func:`response_csv` of ``spec``."""
    yield response_csv(spec, cancel)


def metrics_rows(metrics):
    """The metrics table as rows ``[dof, value per METRIC_COLUMNS]`` and the actuator figures."""
    rows = [[d] + [float(metrics[d][k]) for k, _ in METRIC_COLUMNS] for d in metrics if d != "actuators"]
    act = metrics.get("actuators", {})
    return rows, {k: float(act[k]) for k, _ in ACTUATOR_COLUMNS if k in act}


# ---------------------------------------------------------------------- worker-process jobs
class TuneSpec(NamedTuple):
    """Picklable arguments of an auto-tune (the vehicle is reloaded in the worker)."""

    vehicle: object          # rda_app.runner.VehicleSource
    controller: str          # class name
    gains: dict              # start gains
    t_final: float
    setpoint: tuple
    method: str = "Nelder-Mead"
    max_evaluations: int = 350
    seed: int = 0


def _rebuild(source, name, gains):
    vehicle = source.load()
    return vehicle, build_controller(start_controller(vehicle, name), gains)


def tune_job(spec, report=None, cancel=None):
    """Run ``rda.tuning.tune`` and yield a summary dict (gains, objectives, evaluations)."""
    vehicle, ctl = _rebuild(spec.vehicle, spec.controller, spec.gains)

    def progress(n, best):
        if report is not None:
            report(min(1.0, n / max(1, spec.max_evaluations)))
    out = rda.tuning.tune(vehicle, ctl, float(spec.t_final), list(spec.setpoint),
                          dofs=scored_dofs(vehicle.state_names), method=spec.method,
                          max_evaluations=int(spec.max_evaluations), seed=int(spec.seed),
                          progress=progress, cancel=cancel)
    yield {"gains": gains_of(out.controller), "initial": float(out.initial["objective"]),
           "final": float(out.final["objective"]), "n_evaluations": int(out.n_evaluations),
           "cancelled": bool(out.cancelled), "constraints_met": bool(out.constraints_met),
           "message": out.message, "report": out.report(scored_dofs(vehicle.state_names))}


class RobustSpec(NamedTuple):
    """Picklable arguments of a Monte Carlo or worst-case run."""

    vehicle: object
    controller: str
    gains: dict
    t_final: float
    setpoint: tuple
    bounds: dict
    n_samples: int = 200
    seed: int = 0


def envelope_columns(mc, nominal=None):
    """Envelope plot columns: ``t``, ``{dof}_min``, ``{dof}_max``, ``{dof}_nom`` (psi in degrees)."""
    data = {"t": np.asarray(mc.t, dtype=float)}
    for d in DOFS:
        k = 180.0 / math.pi if d == "psi" else 1.0
        if d in mc.state_names:
            env = mc.envelope(d, percentiles=())
            data[f"{d}_min"], data[f"{d}_max"] = env["min"] * k, env["max"] * k
        else:
            data[f"{d}_min"] = data[f"{d}_max"] = np.full(len(mc.t), np.nan)
        nom = nominal if nominal is not None else None
        data[f"{d}_nom"] = (np.asarray(nom[d], dtype=float) * k if nom is not None and d in nom.state_names
                            else np.full(len(mc.t), np.nan))
    return data


def monte_carlo_job(spec, report=None, cancel=None):
    """``rda.robustness.monte_carlo``: yield the envelope columns and the pass rate."""
    vehicle, ctl = _rebuild(spec.vehicle, spec.controller, spec.gains)
    mc = rda.robustness.monte_carlo(vehicle, ctl, float(spec.t_final), int(spec.n_samples), spec.bounds,
                                    int(spec.seed), setpoint=list(spec.setpoint),
                                    dofs=scored_dofs(vehicle.state_names), cancel=cancel, progress=report)
    yield {"data": envelope_columns(mc, mc.nominal), "pass_rate": mc.pass_rate, "n": len(mc.passed),
           "passed": int(np.sum(mc.passed)), "specs": dict(mc.specs), "wall_time": float(mc.wall_time)}


def worst_case_job(spec, report=None, cancel=None):
    """``rda.robustness.worst_case``: yield the worst corner's run as plot columns."""
    vehicle, ctl = _rebuild(spec.vehicle, spec.controller, spec.gains)
    bounds = {k: v for k, v in spec.bounds.items()}
    wc = rda.robustness.worst_case(vehicle, ctl, float(spec.t_final), bounds, setpoint=list(spec.setpoint),
                                   dofs=scored_dofs(vehicle.state_names))
    run = wc.run
    groups = [g for g in rda.robustness.GROUPS if g in bounds]
    corner = {g: float(wc.corners[wc.worst, rda.robustness.GROUPS.index(g)]) for g in groups}
    yield {"data": {"t": np.asarray(run.t, dtype=float),
                    **{f"{d}_worst": (np.asarray(run[d], dtype=float) * (180.0 / math.pi if d == "psi" else 1.0)
                                      if d in run.state_names else np.full(len(run.t), np.nan)) for d in DOFS}},
           "score": float(wc.scores[wc.worst]), "corner": corner, "n_corners": len(wc.scores),
           "passed": bool(wc.monte_carlo.passed[wc.worst])}
