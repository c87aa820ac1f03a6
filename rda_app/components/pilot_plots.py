"""The Pilot page's live figures: the plan view and the output scope.

Plan view: as a chart (east, NED y, across; north, NED x, up; metres, equal
scales) with the pipe, the vehicle's trail (source ``rda-pilot-track``,
streamed with rollover) and the vehicle (a dot and a line along its bow,
(east, north) = (sin psi, cos psi), source ``rda-pilot-vehicle``).  Output scope: the chosen signals against time
(source ``rda-pilot-scope``, the chosen signals streamed with rollover; a line
each; the last samples of every signal are kept on the server, so a new choice
starts with its history).  Angles are shown in degrees.  Every change to a
model already on the page goes through :func:`rda_app.document.with_document_lock`
(the page calls these methods under it).
"""

import math
from collections import deque

from bokeh.models import ColumnDataSource
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

import rda_core as rda
from rda_app.components.plots import anchor_ranges

TOOLS = "pan,wheel_zoom,box_zoom,reset,save"
#: samples kept on the plan view and the scope (at 20 ticks per second: 100 s)
ROLLOVER = 2000
TRACK_COLUMNS = ("t", "north", "east", "depth", "seq")
#: length of the vehicle's bow line on the plan view [m]
BOW = 1.5
#: smallest span of the plan view's axes [m]
PLAN_SPAN = 20.0


def display_unit(unit):
    """The unit a signal is shown in (radians as degrees)."""
    return {"rad": "deg", "rad/s": "deg/s"}.get(unit, unit)


def display_value(value, unit):
    """``value`` [unit] in :func:`display_unit` (exact conversion, rda.units)."""
    shown = display_unit(unit)
    if shown == unit:
        return value
    return rda.units.convert(value, unit, shown)


class PilotPlots:
    """The figures of the page and their sources (one instance per page).

    Parameters
    ----------
    signals : dict
        ``{name: unit}`` of the run's signals (the scope's columns).
    """

    def __init__(self, signals):
        self.pipe = ColumnDataSource({"north": [], "east": []}, name="rda-pilot-pipe")
        self.track = ColumnDataSource({k: [] for k in TRACK_COLUMNS}, name="rda-pilot-track")
        self.vehicle = ColumnDataSource(self._vehicle(0.0, 0.0, 0.0, 0), name="rda-pilot-vehicle")
        self.plan = figure(title="Plan view", height=420, sizing_mode="stretch_width", match_aspect=True,
                           x_axis_label="east, y [m]", y_axis_label="north, x [m]", tools=TOOLS)
        self.plan.line("east", "north", source=self.pipe, color="#8c564b", line_width=4, alpha=0.6,
                       legend_label="pipe")
        track = self.plan.line("east", "north", source=self.track, color="#1f77b4", line_width=2,
                               legend_label="track")
        boat = self.plan.scatter("east", "north", source=self.vehicle, marker="circle", size=12, color="#d62728",
                                 legend_label="vehicle (line: bow)")
        self.plan.segment("east", "north", "bow_east", "bow_north", source=self.vehicle, color="#d62728",
                          line_width=3)
        # the view follows the vehicle and its track (the pipe may reach beyond it), at least 20 m across
        for axis in (self.plan.x_range, self.plan.y_range):
            axis.renderers = [track, boat]
            axis.min_interval = PLAN_SPAN
        self.plan.legend[0].location = "top_left"
        self.plan.legend[0].background_fill_alpha = 0.6
        self.scope_fig = figure(title="Output scope", height=300, sizing_mode="stretch_width",
                                x_axis_label="t [s]", tools=TOOLS)
        anchor_ranges(self.scope_fig)
        self.set_signals(signals)

    def set_signals(self, signals):
        """New run (another vehicle): the run's signals ``{name: unit}``, the history emptied."""
        self.units = dict(signals)
        self.history = deque(maxlen=ROLLOVER)      # (t, {name: value}) of the last samples, every signal
        self.shown = []
        if getattr(self, "scope", None) is None:
            self.scope = ColumnDataSource({"t": []}, name="rda-pilot-scope")
        self._drop_lines()                         # no line may look for a column that is gone
        self.scope.data = {"t": []}

    def _drop_lines(self):
        self.scope_fig.renderers = [r for r in self.scope_fig.renderers if r.name == "rda-range-anchor"]
        for legend in self.scope_fig.legend:
            legend.items = []

    def _columns(self, samples):
        return {"t": [t for t, _ in samples],
                **{k: [display_value(v[k], self.units[k]) for _, v in samples] for k in self.shown}}

    def show_signals(self, names):
        """Draw a line per name in ``names`` (names of the run's signals), in the order given.

        The scope's source holds only the signals shown (a stream of every
        signal at every update would cost the server more than the rest of a
        tick); a new choice starts from the history of the last samples.
        """
        # the old lines go first, then the columns are replaced (one source), then the new lines come:
        # no line ever looks for a column that is not there
        self._drop_lines()
        self.shown = list(names)
        self.scope.data = self._columns(self.history)
        for i, name in enumerate(self.shown):
            label = f"{name} [{display_unit(self.units[name])}]"
            self.scope_fig.line("t", name, source=self.scope, color=Category10_10[i % 10], line_width=2,
                                legend_label=label, name=name)
        if self.scope_fig.legend:
            self.scope_fig.legend[0].location = "top_left"
            self.scope_fig.legend[0].background_fill_alpha = 0.6
            self.scope_fig.legend[0].label_text_font_size = "9pt"

    def set_pipe(self, pipe):
        if pipe is None:
            self.pipe.data = {"north": [], "east": []}
            return
        _, pts = pipe.sample(300)
        self.pipe.data = {"north": pts[:, 0].tolist(), "east": pts[:, 1].tolist()}

    def clear(self):
        self.track.data = {k: [] for k in TRACK_COLUMNS}
        self.history.clear()
        self.scope.data = {k: [] for k in self.scope.data}

    @staticmethod
    def _vehicle(north, east, psi, frame):
        """The vehicle's row: position, the end of its bow line (BOW m along the heading), the update number."""
        return {"north": [north], "east": [east], "bow_north": [north + BOW * math.cos(psi)],
                "bow_east": [east + BOW * math.sin(psi)], "psi": [psi], "frame": [frame]}

    def push(self, samples, frame):
        """Stream samples ``[(t, values, seq), ...]`` (``values`` ``{name: value}`` in SI units) as one update.

        ``frame`` numbers the update (the vehicle source's ``frame`` column; the
        browser acknowledges the frames it has drawn).
        """
        t = [s[0] for s in samples]
        rows = [s[1] for s in samples]
        self.track.stream({"t": t, "north": [v["x"] for v in rows], "east": [v["y"] for v in rows],
                           "depth": [v["z"] for v in rows], "seq": [s[2] for s in samples]}, rollover=ROLLOVER)
        last = rows[-1]
        self.vehicle.data = self._vehicle(last["x"], last["y"], last["psi"], frame)
        new = [(s[0], s[1]) for s in samples]
        self.history.extend(new)
        self.scope.stream(self._columns(new), rollover=ROLLOVER)


def heading_deg(psi):
    """Heading [deg] in [0, 360) from psi [rad]."""
    return rda.units.convert(psi, "rad", "deg") % 360.0 if math.isfinite(psi) else psi
