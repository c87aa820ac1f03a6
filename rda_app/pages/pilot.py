"""The Pilot page: manual mode, the vehicle piloted from the browser in real time.

Keyboard and gamepad demands (:class:`rda_app.components.pilot_input.PilotInput`)
go to the server, where :class:`rda_core.piloting.PilotSimulator` advances
this session's vehicle in ticks of 50 ms of wall-clock time, in the
session's own thread (:class:`rda_app.components.pilot_loop.TickThread`;
:class:`rda_core.piloting.RealTimeClock` says how many ticks are due and
measures the achieved real-time factor); a new demand is stepped and sent at
once, without waiting for the next tick.  The event loop only sends the
samples (at most 10 updates a second, flow-controlled by the browser's
acknowledgements) and checks that the page is still shown.  Assists: depth
hold, heading hold, station keeping on release.  Shown live: the plan view
with the pipe (straight, S-bend, or through the waypoints of an editable
table), the depth, heading and speed, and the output scope (chosen signals
against time).  The simulation runs only while the page is shown
and Start is on; it stops for good when the session ends (the tab closes).
"""

import logging
import math
import threading
import time

import panel as pn
import param
from panel.io.state import set_curdoc

import rda_core as rda
from rda_app.components import panes
from rda_app.components import pipeline_model as pm
from rda_app.components.errors import describe
from rda_app.components.pilot_input import KEY_MAP, PilotInput
from rda_app.components.pilot_loop import TickThread
from rda_app.components.pilot_plots import ROLLOVER, PilotPlots, heading_deg
from rda_app.components.text import Message, esc
from rda_app.document import with_document_lock
from rda_app.pages.pipeline import PointsTable
from rda_core.piloting import DEFAULT_TICK, Assists, PilotSimulator, RealTimeClock

#: the page's own logger at INFO: `panel serve` leaves the root logger at WARNING, and a session's
#: simulation starting and stopping belongs in the server log
LOG = logging.getLogger("rda_app.pilot")
LOG.setLevel(logging.INFO)
#: real-time multiples offered
REAL_TIME = {"0.25 x": 0.25, "0.5 x": 0.5, "1 x (real time)": 1.0, "2 x": 2.0, "5 x": 5.0, "10 x": 10.0}
CONTROLLERS = ("PID", "NonlinearPID")
#: the pipe drawn through the waypoints of the page's table (as on the Pipeline page)
WAYPOINTS = "Waypoints (table below)"
#: pipes offered: title -> factory of rda.guidance.Pipeline (None: no pipe; WAYPOINTS: from the table)
PIPES = {
    "None": None,
    "Straight, 60 m north at 2 m": lambda: rda.guidance.Pipeline.straight(60.0, depth=2.0),
    "S-bend, 60 m north, 10 m east, at 2 m": lambda: rda.guidance.Pipeline.s_bend(60.0, 10.0, depth=2.0),
    WAYPOINTS: None,
}
DEFAULT_SCOPE = ("u", "v", "w")
CURRENT_LIMIT = 2.0  # m/s
#: updates sent to the browser and not yet drawn, at most: beyond, samples wait and go in one update, so a
#: busy browser gets fresh data, never a growing queue (the simulation keeps real time regardless)
MAX_IN_FLIGHT = 2
#: period of the check that the page is still shown and a browser connected [ms] (the stepping has its thread)
WATCH_PERIOD_MS = 250
#: the readouts (text) while running: at most every READOUT_PERIOD s of wall-clock time, and when the held DOFs
#: change (Panel's sync of a parameter costs the server more than a tick's simulation)
READOUT_PERIOD = 0.2
#: the stream of ticks goes to the browser at most every PUSH_PERIOD s of wall-clock time (the samples in between
#: go with it): each update costs the server a few Bokeh messages, each serialised against the whole document;
#: a new demand's answer is sent at once regardless
PUSH_PERIOD = 0.1
KEYS_CSS = """
.rda-pilot-keys { font-size: 0.85rem; margin: 0; border-collapse: collapse; }
.rda-pilot-keys td { padding: 1px 8px 1px 0; vertical-align: top; }
.rda-pilot-keys td:first-child { white-space: nowrap; }
.rda-pilot-keys kbd { font-family: monospace; font-weight: bold; }
"""


def thruster_vehicles():
    """``{title: name}`` of the library vehicles with a thruster matrix (pilotable)."""
    out = {}
    for name in rda.vehicles.available():
        vehicle = rda.vehicles.load(name)
        if getattr(vehicle, "T", None) is not None:
            out[getattr(vehicle, "name", name)] = name
    return out


def key_map_html():
    rows = "".join(f"<tr><td><kbd>{esc(k)}</kbd></td><td>{esc(what)}</td></tr>" for k, what in KEY_MAP)
    return f'<table class="rda-pilot-keys">{rows}</table>'


class PilotPage(pn.viewable.Viewer):
    """UI state of the Pilot page for one session.

    Attributes
    ----------
    sim : rda_core.piloting.PilotSimulator
    running : bool  Start is on
    ticks : int  ticks run in this session (all runs)
    stopped : bool  the session ended: nothing runs any more
    """

    running = param.Boolean(default=False)
    ticks = param.Integer(default=0)
    stopped = param.Boolean(default=False)

    def __init__(self, **params):
        super().__init__(**params)
        options = thruster_vehicles()
        self.vehicle = pn.widgets.Select(label="Vehicle (thruster-matrix vehicles)", options=options,
                                         value="rrc_rov2" if "rrc_rov2" in options.values() else
                                         next(iter(options.values())), sizing_mode="stretch_width")
        self.controller = pn.widgets.Select(label="Assist controller (default_for gains)", options=list(CONTROLLERS),
                                            value="PID", sizing_mode="stretch_width")
        self.depth_hold = pn.widgets.Checkbox(label="Depth hold", value=True, css_classes=["rda-pilot-depth-hold"])
        self.heading_hold = pn.widgets.Checkbox(label="Heading hold", value=True,
                                                css_classes=["rda-pilot-heading-hold"])
        self.station = pn.widgets.Checkbox(label="Station keeping on release", value=True,
                                           css_classes=["rda-pilot-station"])
        self.real_time = pn.widgets.Select(label="Real-time factor", options=REAL_TIME, value=1.0,
                                           sizing_mode="stretch_width", css_classes=["rda-pilot-real-time"])
        self.current_speed = pn.widgets.FloatInput(label="Current [m/s]", value=0.0, step=0.05, width=140)
        self.current_dir = pn.widgets.FloatInput(label="towards [deg from north]", value=90.0, step=15.0,
                                                 width=160)
        self.pipe = pn.widgets.Select(label="Pipe (shown, cross-track)", options=list(PIPES),
                                      value=list(PIPES)[1], sizing_mode="stretch_width")
        self.wp_radius = pn.widgets.FloatInput(label=pm.FIELDS["wp_radius"].title, value=pm.FIELDS["wp_radius"].default,
                                               step=0.5, width=190, css_classes=["rda-pilot-wp-radius"])
        self.waypoints = PointsTable("Waypoints", pm.WAYPOINT_COLUMNS, pm.DEFAULT_WAYPOINTS, "rda-pilot-waypoints")
        self.waypoint_box = pn.Column(
            panes.HTML("<small>Points in NED: x north, y east, z depth (down), metres; each corner is cut by an "
                         "arc of the turning radius.</small>", sizing_mode="stretch_width", margin=(0, 5)),
            self.wp_radius, self.waypoints, sizing_mode="stretch_width", visible=False)
        self.start = pn.widgets.Toggle(label="Start", value=False, color="primary",
                                       css_classes=["rda-pilot-start"], width=110)
        self.reset_button = pn.widgets.Button(label="Reset", css_classes=["rda-pilot-reset"], width=110)
        self.input = PilotInput(sizing_mode="stretch_width")
        self.message = Message(css_classes=["rda-pilot-message"])
        self.clock = RealTimeClock(DEFAULT_TICK)
        self.sim = None
        self.plots = None
        self.scope_choice = pn.widgets.MultiSelect(label="Scope signals (Ctrl+click for several)", size=6,
                                                   sizing_mode="stretch_width",
                                                   css_classes=["rda-pilot-scope-choice"])
        self._callback = None       # the watch (shown, connected) while running in a server
        self._thread = None         # the stepping thread (TickThread) while running in a server
        self._doc = None
        self._lock = threading.RLock()   # the simulator, the clock, the samples waiting (thread and event loop)
        self._seq = 0               # the demand number the simulator steps with
        self._push_queued = False
        self._pushed_at = -math.inf  # wall-clock time [s] of the last update sent from the stepping thread
        self._now = -math.inf       # wall-clock time [s] of the last tick
        self._readout_at = -math.inf
        self._readout_held = ()
        self._pending = []          # samples stepped, not sent yet
        self._frame = 0             # updates sent (the browser acknowledges those drawn: input.acked)
        doc = pn.state.curdoc
        self._flow_control = doc is not None and doc.session_context is not None
        self._build()
        self.start.param.watch(lambda e: self.set_running(e.new), "value")
        self.reset_button.on_click(lambda _: self.reset())
        for w in (self.vehicle, self.controller, self.current_speed, self.current_dir, self.pipe, self.wp_radius,
                  self.waypoints.table):
            w.param.watch(lambda e: self._rebuild(), "value")
        for w in (self.depth_hold, self.heading_hold, self.station):
            w.param.watch(lambda e: self._assists_changed(), "value")
        self.real_time.param.watch(lambda e: self._real_time_changed(), "value")
        self.input.param.watch(self._on_demand, "demand")
        self.input.on_ack(self._on_acked)
        self.scope_choice.param.watch(lambda e: self._show_scope(), "value")
        if self._flow_control:
            pn.state.on_session_destroyed(self._session_destroyed)

    # ------------------------------------------------------------------ building
    def _assists(self):
        return Assists(depth_hold=self.depth_hold.value, heading_hold=self.heading_hold.value,
                       station_keeping=self.station.value)

    def _make_sim(self):
        """A new simulator from the fields (raises RDAError for a bad one)."""
        speed = self.current_speed.value
        direction = self.current_dir.value
        for label, v, lo, hi in (("Current", speed, 0.0, CURRENT_LIMIT), ("Current direction", direction, -360, 360)):
            if v is None or not math.isfinite(v) or not lo <= v <= hi:
                raise rda.ConfigurationError(f"{label} must be within [{lo:g}, {hi:g}], got {v!r}")
        current = rda.Current(speed, math.radians(direction)) if speed > 0 else None
        vehicle = rda.vehicles.load(self.vehicle.value)
        controller = getattr(rda.control, self.controller.value)
        return PilotSimulator(vehicle, controller=controller, current=current, pipeline=self._pipeline(),
                              assists=self._assists(), real_time=self.real_time.value)

    def _pipeline(self):
        """The chosen pipe (None: no pipe); from the waypoint table, an RDAError naming a bad point or radius."""
        self.waypoint_box.visible = self.pipe.value == WAYPOINTS
        if self.pipe.value == WAYPOINTS:
            radius = pm.FIELDS["wp_radius"].check(self.wp_radius.value)
            return rda.guidance.Pipeline.from_waypoints(list(self.waypoints.points()), radius=radius)
        make_pipe = PIPES[self.pipe.value]
        return make_pipe() if make_pipe else None

    def _build(self):
        self.sim = self._make_sim()
        names = self.sim.signal_names()
        self.plots = PilotPlots(names)
        self.plots.set_pipe(self.sim.pipeline)
        self.scope_choice.options = list(names)
        self.scope_choice.value = [n for n in DEFAULT_SCOPE if n in names]
        self._show_scope()
        self.plan_pane = pn.pane.Bokeh(self.plots.plan, sizing_mode="stretch_width")
        self.scope_pane = pn.pane.Bokeh(self.plots.scope_fig, sizing_mode="stretch_width")
        self._update_readout()

    def _rebuild(self):
        """Vehicle, controller, current or pipe changed: a new run (stopped, at the start)."""
        with_document_lock(self._do_rebuild)

    def _do_rebuild(self):
        try:
            sim = self._make_sim()
        except rda.RDAError as exc:
            self.message.show(describe("Pilot settings", exc))
            return
        self.message.clear()
        self.set_running(False)
        with self._lock:
            self._pending = []
            self.sim = sim
        names = sim.signal_names()
        self.plots.set_signals(names)
        self.plots.set_pipe(sim.pipeline)
        chosen = [n for n in self.scope_choice.value if n in names]
        self.scope_choice.options = list(names)
        self.scope_choice.value = chosen
        self._show_scope()
        self._update_readout()

    def _show_scope(self):
        with_document_lock(lambda: self.plots.show_signals(list(self.scope_choice.value)))

    # ------------------------------------------------------------------ controls
    def _assists_changed(self):
        with self._lock:
            self.sim.set_assists(self._assists())
        self._update_readout()

    def _real_time_changed(self):
        with self._lock:
            self.sim.set_real_time(self.real_time.value)
            self.clock.restart(None)

    def _on_demand(self, event):
        with self._lock:
            try:
                self.sim.set_demand(event.new)
            except rda.RDAError as exc:
                self.sim.set_demand([0.0, 0.0, 0.0, 0.0])
                self.message.show(describe("Pilot input", exc))
            self._seq = self.input.seq      # the demand and its seq arrive together (PilotInput.command)
        if self._thread is not None:        # in a server: answer now, not at the next tick
            self.respond(time.perf_counter())

    def respond(self, now):
        """A new demand at wall-clock time ``now`` [s]: step it at once and show it.

        One tick is run ahead of the clock when none is due
        (:meth:`rda_core.piloting.RealTimeClock.due` ``early``), so the pilot
        sees the answer without waiting up to a tick for the next one.
        """
        return self.advance(now, early=True)

    def set_running(self, on):
        """Start or pause the simulation (in a server: the session's stepping thread and its watch)."""
        on = bool(on) and not self.stopped
        self.running = on
        if self.start.value != on:
            self.start.value = on
        self.start.label = "Pause" if on else "Start"
        if on:
            with self._lock:
                self.clock.restart(None)
            doc = pn.state.curdoc
            if self._callback is None and doc is not None and doc.session_context is not None:
                self._doc = doc
                self._callback = pn.state.add_periodic_callback(self._on_period, period=WATCH_PERIOD_MS)
                self._thread = TickThread(self._tick, self._next_due,
                                          name=f"rda-pilot-{doc.session_context.id[:12]}").start()
                LOG.info("pilot simulation running: session %s", doc.session_context.id)
        else:
            if self._thread is not None:
                self._thread.stop()
                self._thread = None
            if self._callback is not None:
                self._callback.stop()
                self._callback = None
        self._update_readout()

    def reset(self):
        """Back to the start of the run (paused), the plots emptied."""
        def do():
            self.set_running(False)
            with self._lock:
                self.sim.reset()
                self._pending = []
            self.plots.clear()
            self._update_readout()
        with_document_lock(do)

    def _session_destroyed(self, session_context):
        """The tab closed: stop for good."""
        self.stopped = True
        self.set_running(False)
        LOG.info("pilot simulation stopped: session %s ended after %d ticks", session_context.id, self.ticks)

    # ------------------------------------------------------------------ the loop
    def shown(self):
        """True while the page is on screen in its session (its plan view has a live model)."""
        return bool(self.plan_pane._models) or pn.state.curdoc is None or pn.state.curdoc.session_context is None

    def _connected(self):
        """False once no browser is connected to this session (the tab closed; Bokeh destroys it later)."""
        doc = pn.state.curdoc
        session = getattr(getattr(doc, "session_context", None), "_session", None)
        return session is None or session.connection_count > 0

    def _on_period(self):
        """The watch (event loop): pause when no browser is connected or another page is shown."""
        if not self._connected():
            self.set_running(False)
            LOG.info("pilot simulation paused: no browser connected to session %s (%d ticks)",
                     pn.state.curdoc.session_context.id, self.ticks)
        elif not self.shown():
            self.set_running(False)

    def _next_due(self):
        with self._lock:
            return self.clock.next_due()

    def _tick(self, now):
        """The stepping thread: run the ticks due and have the event loop send them (flow control)."""
        thread = self._thread
        try:
            n = self._step(now)
        except rda.RDAError as exc:
            self._from_thread(self._failed, exc)
            if thread is not None:
                thread.stop()
            return
        if (n and not self._push_queued and now - self._pushed_at >= PUSH_PERIOD - 1e-3
                and self._frame - self.input.acked < MAX_IN_FLIGHT):
            self._push_queued, self._pushed_at = True, now
            self._from_thread(self._queued_push)

    def _from_thread(self, fn, *args):
        """Run ``fn(*args)`` on the session's event loop under its lock (Bokeh's thread-safe next-tick callback)."""
        doc = self._doc
        if self.stopped or doc is None:       # the session ended while this tick ran: nobody to tell
            return

        def call():
            with set_curdoc(doc):
                fn(*args)
        doc.add_next_tick_callback(call)

    def _queued_push(self):
        self._push_queued = False
        self._show_state()

    def _failed(self, exc):
        self.set_running(False)
        self.message.show(describe("Simulation", exc))

    def _step(self, now, early=False):
        """Run the ticks due at ``now`` [s] (``early``: one ahead if none is due); keep the new sample."""
        with self._lock:
            if not self.running:
                return 0
            n = self.clock.due(now, early=early)
            if n == 0:
                return 0
            self.sim.step(n)
            self.ticks += n
            self._now = now
            self.clock.record(now, self.sim.t)
            # this sample was stepped with demand number _seq
            self._pending.append((self.sim.t, self.sim.signals(pipe_errors=False), self._seq))
            del self._pending[:-ROLLOVER]
            return n

    def advance(self, now, early=False):
        """Run the ticks due at wall-clock time ``now`` [s] and show the new state (flow control permitting).

        In a server the session's thread steps (:meth:`_tick`); this is the
        same step run on the caller's thread (a new demand, tests).
        """
        try:
            n = self._step(now, early)
        except rda.RDAError as exc:
            self._failed(exc)
            return 0
        # a new demand's answer goes at once; flow control is for the stream of ticks
        if n and (early or not self._flow_control or self._frame - self.input.acked < MAX_IN_FLIGHT):
            with_document_lock(self._show_state)
        return n

    def _on_acked(self):
        """The browser drew an update: send what waits, if anything."""
        if self._pending and self._frame - self.input.acked < MAX_IN_FLIGHT:
            with_document_lock(self._show_state)

    def _show_state(self):
        """Send the samples not shown yet as one update (flow control: at most MAX_IN_FLIGHT not yet drawn)."""
        with self._lock:
            pending, self._pending = self._pending, []
            sim = self.sim
        if not pending:
            return
        self._frame += 1
        if sim.pipeline is not None:       # one projection for the whole update
            cross, vertical = sim.pipe_errors([[v["x"], v["y"], v["z"]] for _, v, _ in pending])
            for (_, v, _), c, e in zip(pending, cross, vertical):
                v.update(cross_track=float(c), vertical_error=float(e))
        self.plots.push(pending, self._frame)
        if self._now - self._readout_at >= READOUT_PERIOD or tuple(sim.held) != self._readout_held:
            self._update_readout(pending[-1][1])

    def _update_readout(self, s=None):
        """The readouts, from the signals ``s`` of the current state (computed if not given)."""
        with self._lock:
            sim = self.sim
            s = sim.signals() if s is None else s
            t, held_at = sim.t, dict(sim.held)
            rt = self.clock.factor()
            self._readout_at, self._readout_held = self._now, tuple(held_at)
        speed = math.hypot(s["u"], s["v"])
        held = ", ".join(held_at) or "none"
        rows = [("t", f"{t:.2f} s"), ("depth z", f"{s['z']:.2f} m"),
                ("heading", f"{heading_deg(s['psi']):.1f} deg"), ("speed", f"{speed:.2f} m/s"),
                ("held", held), ("real-time factor", "-" if math.isnan(rt) else f"{rt:.2f} x "
                 f"(asked {sim.real_time:g} x)")]
        if "cross_track" in s:
            rows.insert(4, ("cross-track", f"{s['cross_track']:.2f} m"))
        # a parameter of the input component, which writes it as text into its own table: not an HTML pane
        # or a Bokeh Div, whose every change makes BokehJS lay the whole page out again
        self.input.readout = {"rows": [list(r) for r in rows], "t": t, "ticks": self.ticks,
                              "rt": None if math.isnan(rt) else rt, "running": self.running,
                              "held": " ".join(f"{k}={v!r}" for k, v in held_at.items())}

    # ------------------------------------------------------------------ layout
    def __panel__(self):
        controls = pn.Column(
            panes.Markdown("### Pilot", margin=(0, 5)),
            self.vehicle, self.controller,
            panes.Markdown("**Assists**", margin=(0, 5)), self.depth_hold, self.heading_hold, self.station,
            self.real_time, pn.Row(self.current_speed, self.current_dir), self.pipe,
            # the message above the waypoint box and the Start button, next to the fields it names: below the
            # waypoint table and the key map it was out of the window at 1280x800
            self.message, self.waypoint_box, pn.Row(self.start, self.reset_button),
            panes.HTML(key_map_html(), stylesheets=[KEYS_CSS], sizing_mode="stretch_width"),
            self.input, width=340)
        scope = pn.Column(self.scope_choice, self.scope_pane, sizing_mode="stretch_width")
        return pn.Row(controls, pn.Column(self.plan_pane, scope, sizing_mode="stretch_width"),
                      sizing_mode="stretch_width")


__all__ = ["PilotPage"]
