"""The Pipeline page's model: its fields and their limits, the run it describes, and the worker job.

Nothing here imports Panel: :func:`tracking_job` runs in a worker process
(:mod:`rda_app.jobs`).  Every number comes from ``rda_core``:

* the pipe: ``rda.guidance.Pipeline.straight / s_bend / from_waypoints /
  seabed`` (:func:`build_pipe`);
* the run: ``rda.simulate(vehicle, T, controller=Cls.default_for(vehicle)``
  (SlidingMode: ``horizontal="surge"``, :func:`path_controller`),
  ``guidance=rda.guidance.LineOfSight(pipe, lookahead, speed, integral, offset=shift),
  current=rda.Current(speed, radians(direction)))`` (:func:`simulate`);
* what is shown: ``rda.guidance.cross_track_error``, ``tracking_summary``,
  ``altitude`` and ``LineOfSight.setpoints`` (:func:`output`).

A :class:`TrackingSpec` is the run in picklable form (a Pipeline holds
closures, so the worker rebuilds it from its :class:`PipeSpec`).
"""

import functools
import inspect
import math
from typing import NamedTuple

import numpy as np

import rda_core as rda
from rda_app.components.errors import InputError
from rda_app.components.view3d_data import view_data

G = rda.guidance

#: pipe kinds: label shown -> key
KINDS = {"Straight": "straight", "S-bend": "s_bend", "Waypoints": "waypoints", "Seabed profile": "seabed"}


class Field(NamedTuple):
    """A number field of the page: label, unit and the page's accepted range."""

    label: str
    unit: str
    low: float
    high: float
    default: float
    low_open: bool = False

    @property
    def title(self):
        return f"{self.label} [{self.unit}]"

    def limit(self):
        """``"> 0 and <= 100"`` / ``"between 0 and 100"``."""
        if self.low_open:
            return f"> {self.low:g} and <= {self.high:g} {self.unit}"
        return f"between {self.low:g} and {self.high:g} {self.unit}"

    def check(self, value):
        """``value`` as a float, or an :class:`InputError` naming the field and its limit."""
        if value is None or isinstance(value, bool):
            raise InputError(f"{self.title}: a number is required ({self.limit()})")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{self.title}: a number is required ({self.limit()}), got {value!r}") from None
        ok = math.isfinite(v) and (v > self.low if self.low_open else v >= self.low) and v <= self.high
        if not ok:
            raise InputError(f"{self.title}: must be {self.limit()}, got {v:g}")
        return v


#: Every number field of the page (key -> Field).  The limits are the page's: ranges a classroom run
#: makes sense in (the core accepts wider ones); a value outside is refused, never clipped.
FIELDS = {
    "length": Field("Length", "m", 0.0, 2000.0, 60.0, low_open=True),
    "depth": Field("Depth", "m", 0.0, 1000.0, 5.0),
    "heading": Field("Heading (from north)", "deg", -360.0, 360.0, 0.0),
    "offset": Field("Offset to the east", "m", -500.0, 500.0, 10.0),
    "radius": Field("Turning radius", "m", 0.0, 500.0, 5.0),
    "wp_radius": Field("Turning radius", "m", 0.0, 500.0, 5.0),
    "altitude": Field("Altitude over the seabed", "m", 0.0, 100.0, 2.0),
    "lookahead": Field("Look-ahead distance", "m", 0.0, 100.0, 3.0, low_open=True),
    "speed": Field("Speed along the pipe", "m/s", 0.0, 2.0, 0.2, low_open=True),
    "integral": Field("ILOS gain", "m/s", 0.0, 10.0, 0.5),
    "shift": Field("ILOS set-point shift", "m/s", 0.0, 10.0, 0.0),
    "current_speed": Field("Current speed", "m/s", 0.0, 2.0, 0.2),
    "current_direction": Field("Current direction", "deg", -360.0, 360.0, 90.0),
    "duration": Field("Duration", "s", 1.0, 3600.0, 300.0),
}

#: the fields of each pipe kind (the table of points is separate)
KIND_FIELDS = {"straight": ("length", "depth", "heading"), "s_bend": ("length", "offset", "depth", "radius"),
               "waypoints": ("wp_radius",), "seabed": ("altitude",)}
TRACKING_FIELDS = ("lookahead", "speed", "integral", "shift", "current_speed", "current_direction", "duration")

#: tables of points: columns (title, low, high)
WAYPOINT_COLUMNS = (("x north [m]", -1e5, 1e5), ("y east [m]", -1e5, 1e5), ("z depth [m]", 0.0, 1000.0))
SEABED_COLUMNS = (("x north [m]", -1e5, 1e5), ("seabed depth [m]", 0.0, 1000.0))
DEFAULT_WAYPOINTS = ((0.0, 0.0, 5.0), (30.0, 0.0, 5.0), (50.0, 20.0, 6.0), (80.0, 20.0, 6.0))
DEFAULT_SEABED = ((0.0, 8.0), (15.0, 9.0), (30.0, 8.5), (45.0, 10.0), (60.0, 9.5))
MAX_POINTS = 50


def check_points(name, rows, columns):
    """The table ``rows`` as a tuple of float tuples, or an InputError naming the table, row and column."""
    rows = [tuple(r) for r in rows]
    if len(rows) < 2:
        raise InputError(f"{name}: at least 2 points are needed, got {len(rows)}")
    if len(rows) > MAX_POINTS:
        raise InputError(f"{name}: at most {MAX_POINTS} points, got {len(rows)}")
    out = []
    for i, row in enumerate(rows):
        vals = []
        for (title, lo, hi), v in zip(columns, row):
            try:
                f = float(v)
            except (TypeError, ValueError):
                f = math.nan
            if not math.isfinite(f) or f < lo or f > hi:
                raise InputError(f"{name}, point {i + 1}, {title}: must be between {lo:g} and {hi:g}, got {v}")
            vals.append(f)
        out.append(tuple(vals))
    return tuple(out)


class PipeSpec(NamedTuple):
    """A pipe in picklable form: the kind, its numbers ``{key: value}`` and its table of points."""

    kind: str
    values: tuple = ()
    points: tuple = ()

    def get(self, key):
        return dict(self.values)[key]


def build_pipe(spec):
    """The :class:`rda_core.guidance.Pipeline` of a :class:`PipeSpec` (the core's generators)."""
    v = dict(spec.values)
    if spec.kind == "straight":
        return G.Pipeline.straight(v["length"], depth=v["depth"], heading=math.radians(v["heading"]))
    if spec.kind == "s_bend":
        return G.Pipeline.s_bend(v["length"], v["offset"], depth=v["depth"], radius=v["radius"])
    if spec.kind == "waypoints":
        return G.Pipeline.from_waypoints(list(spec.points), radius=v["wp_radius"])
    if spec.kind == "seabed":
        P = np.asarray(spec.points, dtype=float)
        return G.Pipeline.seabed(P[:, 0], P[:, 1], altitude=v["altitude"])
    raise InputError(f"Pipe: unknown kind {spec.kind!r}; choose one of {', '.join(KINDS.values())}")


@functools.cache
def _library_vehicle(name):
    return rda.vehicles.load(name)


@functools.lru_cache(maxsize=1)
def vehicles():
    """``({title: name} of the library vehicles guidance applies to, {title: reason} of the others)``."""
    from rda_core.control._base import require_matrix_vehicle
    titles = rda.vehicles.titles()
    ok, why = {}, {}
    for name in rda.vehicles.available():
        title = f"{titles.get(name, name)} ({name})"
        try:
            require_matrix_vehicle(_library_vehicle(name), "pipeline tracking")
        except rda.RDAError as exc:
            why[title] = str(exc)
        else:
            ok[title] = name
    return ok, why


def controllers(vehicle_name):
    """``({name: class} that apply to the vehicle, {name: reason} of the others)`` (``applies_to``)."""
    vehicle = _library_vehicle(vehicle_name)
    ok, why = {}, {}
    for name, cls in rda.control.CONTROLLERS.items():
        applies, reason = cls.applies_to(vehicle)
        (ok.__setitem__(name, cls) if applies else why.__setitem__(name, reason))
    return ok, why


class TrackingSpec(NamedTuple):
    """One tracking run, picklable (the worker rebuilds vehicle, pipe, guidance and controller)."""

    vehicle: str
    controller: str
    pipe: PipeSpec
    lookahead: float
    speed: float
    integral: float
    current_speed: float
    current_direction: float     # [deg], towards, from north
    t_final: float
    shift: float = 0.0           # ILOS offset [m/s]: the integral also shifts the position set point

    def guidance(self, pipe=None):
        """``rda.guidance.LineOfSight(pipe, lookahead, speed, integral, offset=shift)``."""
        return G.LineOfSight(pipe if pipe is not None else build_pipe(self.pipe), lookahead=self.lookahead,
                             speed=self.speed, integral=self.integral, offset=self.shift)

    def current(self):
        """``rda.Current(speed, radians(direction))``, or None without current."""
        if self.current_speed <= 0:
            return None
        return rda.Current(self.current_speed, math.radians(self.current_direction))


def path_controller(cls, vehicle):
    """``cls.default_for(vehicle)``, for path following: ``horizontal="surge"`` where the class takes it
    (SlidingMode: its NED x and y channels get the surge speed limit, the bow being turned along the motion)."""
    if "horizontal" in inspect.signature(cls.default_for).parameters:
        return cls.default_for(vehicle, horizontal="surge")
    return cls.default_for(vehicle)


def simulate(spec, progress=None, cancel=None):
    """``(pipe, guidance, result)`` of a :class:`TrackingSpec`: exactly the core's calls."""
    if spec.controller not in rda.control.CONTROLLERS:
        raise InputError(f"Controller: unknown {spec.controller!r}")
    vehicle = rda.vehicles.load(spec.vehicle)
    cls = rda.control.CONTROLLERS[spec.controller]
    applies, reason = cls.applies_to(vehicle)
    if not applies:
        raise InputError(f"Controller: {reason}")
    pipe = build_pipe(spec.pipe)
    los = spec.guidance(pipe)
    res = rda.simulate(vehicle, spec.t_final, controller=path_controller(cls, vehicle), guidance=los,
                       current=spec.current(), progress=progress, cancel=cancel)
    return pipe, los, res


#: the metrics table: (key of tracking_summary, label, unit)
METRICS = (("settling_time", "Settling time (total error within 0.1 m)", "s"),
           ("rms_cross", "RMS cross-track error after settling", "m"),
           ("max_cross", "Max cross-track error after settling", "m"),
           ("rms_vertical", "RMS vertical error after settling", "m"),
           ("max_vertical", "Max vertical error after settling", "m"),
           ("rms_total", "RMS total error after settling", "m"),
           ("max_total", "Max total error after settling", "m"),
           ("time_to_complete", "Time to complete (within 0.5 m of the end)", "s"),
           ("energy", "Energy, int sum |tau_i nu_i| dt", "J"),
           ("thrust_impulse", "Thrust impulse, int sum |F_j| dt", "N s"),
           ("distance", "Distance travelled", "m"),
           ("mean_speed", "Mean speed", "m/s"))


def arrows(t, north, east, psi, n=25):
    """Heading arrows: about ``n`` samples equally spaced in time, ``(index array)``."""
    if len(t) < 2:
        return np.arange(len(t))
    marks = np.linspace(t[0], t[-1], n + 1)
    return np.unique(np.clip(np.searchsorted(t, marks), 0, len(t) - 1))


def output(pipe, los, res, errors=None):
    """What the page shows of a run: plain columns (lists of floats) and the metrics, picklable.

    ``track``: ``t``, ``north`` (NED x), ``east`` (NED y), ``depth`` (z), ``psi_deg``, ``cross``,
    ``vertical``, ``pipe_depth`` (path depth at the closest point), ``sp_north``, ``sp_east``, ``sp_depth``
    (guidance set points), ``seabed`` and ``altitude`` (NaN unless a seabed profile).
    ``pipe``: the path sampled (``north``, ``east``, ``depth``).  ``heading``: arrow samples.
    ``view``: the 3-D view's data (:func:`rda_app.components.view3d_data.view_data`: the attitude too).
    """
    t = np.asarray(res.t, dtype=float)
    north, east, z, psi = (np.asarray(res[k], dtype=float) for k in ("x", "y", "z", "psi"))
    e = G.cross_track_error(pipe, res) if errors is None else errors
    sp = los.setpoints(res)
    if pipe.seabed_depth is not None:
        alt = G.altitude(pipe, res)
        bed = pipe.seabed_depth(north)
    else:
        alt = bed = np.full(len(t), np.nan)
    track = {"t": t, "north": north, "east": east, "depth": z, "psi_deg": np.degrees(psi), "cross": e.cross,
             "vertical": e.vertical, "pipe_depth": pipe.position(e.s)[:, 2], "sp_north": sp[:, 0],
             "sp_east": sp[:, 1], "sp_depth": sp[:, 2], "seabed": bed, "altitude": alt}
    _, P = pipe.sample(max(200, min(2000, int(pipe.length * 4))))
    k = arrows(t, north, east, psi)
    summary = G.tracking_summary(pipe, res)
    return {"track": {key: np.asarray(v, dtype=float).tolist() for key, v in track.items()},
            "pipe": {"north": P[:, 0].tolist(), "east": P[:, 1].tolist(), "depth": P[:, 2].tolist()},
            "heading": {"north": north[k].tolist(), "east": east[k].tolist(), "psi": psi[k].tolist()},
            "metrics": {key: float(v) for key, v in summary.items()},
            "view": view_data(t, res.eta, P, mass=float(getattr(res.plant.vehicle, "mass", 100.0))),
            "info": {"vehicle": getattr(res.plant.vehicle, "name", ""), "samples": int(len(t)),
                     "t_end": float(t[-1]), "nfev": int(res.nfev), "wall_time": float(res.wall_time),
                     "length": float(pipe.length), "pipe": pipe.description, "seabed": pipe.seabed_depth is not None}}


def csv_text(pipe, res, errors=None):
    """``res.to_csv()`` with the tracking errors appended: ``cross_track``, ``vertical_error``,
    ``along_error``, ``s_closest`` [m] (and ``altitude`` [m] on a seabed profile).

    ``errors``: ``rda.guidance.cross_track_error(pipe, res)`` when already computed."""
    e = G.cross_track_error(pipe, res) if errors is None else errors
    cols = [("cross_track", e.cross), ("vertical_error", e.vertical), ("along_error", e.along),
            ("s_closest", e.s)]
    if pipe.seabed_depth is not None:
        cols.append(("altitude", G.altitude(pipe, res)))
    lines = res.to_csv().rstrip("\n").split("\n")
    head = lines[0] + "".join(f",{n} [m]" for n, _ in cols)
    data = np.column_stack([a for _, a in cols])
    body = [line + "".join("," + repr(float(v)) for v in row) for line, row in zip(lines[1:], data)]
    return "\n".join([head] + body) + "\n"


def tracking_job(spec, report=None, cancel=None):
    """Worker: run ``spec``; yield :func:`output` (the plots), then the CSV text."""
    pipe, los, res = simulate(spec, progress=report, cancel=cancel)
    errors = G.cross_track_error(pipe, res)
    yield output(pipe, los, res, errors)
    yield csv_text(pipe, res, errors)
