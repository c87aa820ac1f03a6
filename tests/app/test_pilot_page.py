"""Pilot page: demands -> the session's simulator -> live sources and readouts; cleanup when the session ends."""

import types

import numpy as np
import pytest

import rda_core as rda
from rda_app.pages.pilot import PIPES, PilotPage


@pytest.fixture
def page():
    p = PilotPage()
    p.__panel__()
    return p


def ticks(page, n, t0=1000.0):
    """Run the page's loop as its periodic callback would, ``n`` ticks of wall-clock time."""
    for k in range(n):
        page.advance(t0 + page.clock.tick * (k + 0.5))


def test_offers_thruster_vehicles_and_starts_paused(page):
    assert set(page.vehicle.options.values()) == {"rrc_rov2", "bluerov2_heavy"}
    assert not page.running and page.sim.t == 0.0
    assert page.advance(1000.0) == 0                       # paused: nothing runs
    assert page.sim.assists.depth_hold and page.sim.assists.heading_hold and page.sim.assists.station_keeping
    assert list(page.scope_choice.options) == list(page.sim.signal_names())


def test_keys_move_the_vehicle_and_the_sources_follow(page):
    page.set_running(True)
    page.input.command = [1, 1.0, 0.0, 0.0, 0.0]              # what the browser sends: [seq, demands]
    assert page.sim.demand.tolist() == [1.0, 0.0, 0.0, 0.0] and page.input.seq == 1
    ticks(page, 40)
    assert page.sim.t == pytest.approx(2.0)
    track = page.plots.track.data
    assert len(track["t"]) == 40 and track["seq"][-1] == 1
    assert track["north"][-1] == pytest.approx(page.sim.eta[0]) and track["north"][-1] > 0.3
    scope = page.plots.scope.data
    assert list(scope) == ["t", "u", "v", "w"]                 # the signals shown, nothing else sent
    assert scope["u"][-1] == pytest.approx(page.sim.nu[0]) and len(scope["u"]) == 40
    assert abs(page.plots.history[-1][1]["psi"]) < 1e-5        # every signal kept on the server
    readout = page.input.readout
    assert readout["ticks"] == 40 and readout["t"] == page.sim.t and readout["running"]
    assert dict(readout["rows"])["depth z"] == f"{page.sim.eta[2]:.2f} m"
    page.input.param.update(demand=[0.0, 0.0, 0.0, 0.0], seq=2)
    ticks(page, 2, t0=1010.0)
    assert set(page.sim.held) == {"x", "y", "z", "psi"}
    assert page.input.readout["held"].startswith("x=")


def test_scope_draws_the_chosen_signals_in_display_units(page):
    page.scope_choice.value = ["psi", "X"]
    lines = [r for r in page.plots.scope_fig.renderers if r.name != "rda-range-anchor"]
    assert [r.name for r in lines] == ["psi", "X"]
    assert [i.label.value for i in page.plots.scope_fig.legend[0].items] == ["psi [deg]", "X [N]"]
    page.set_running(True)
    page.input.param.update(demand=[0.0, 0.0, 0.0, 1.0], seq=1)
    ticks(page, 20)
    assert page.plots.scope.data["psi"][-1] == pytest.approx(np.degrees(page.sim.eta[5]))
    page.scope_choice.value = ["r"]                             # a new choice starts with its history
    assert page.plots.scope.data["r"] == pytest.approx([np.degrees(v["r"]) for _, v in page.plots.history])
    assert len(page.plots.scope.data["r"]) == 20


def test_assists_real_time_and_reset(page):
    page.station.value = False
    assert not page.sim.assists.station_keeping
    page.real_time.value = 5.0
    assert page.sim.tick_sim == pytest.approx(0.25)
    page.set_running(True)
    ticks(page, 4)
    assert page.sim.t == pytest.approx(1.0)
    page.reset()
    assert page.sim.t == 0.0 and not page.running and page.plots.track.data["t"] == []


def test_bad_input_is_named_and_the_run_kept(page):
    page.set_running(True)
    ticks(page, 4)
    before = page.sim
    page.current_speed.value = 9.0
    assert "Current must be within [0, 2]" in page.message.text and page.sim is before
    page.input.param.update(demand=[0.0, 3.0, 0.0, 0.0], seq=1)
    assert "demand sway must be within [-1, 1]" in page.message.text
    assert page.sim.demand.tolist() == [0.0, 0.0, 0.0, 0.0]
    page.current_speed.value = 0.2
    assert page.message.visible is False and page.sim is not before and page.sim.t == 0.0


def test_vehicle_and_pipe_choice_rebuild_the_run(page):
    page.pipe.value = "None"
    assert page.sim.pipeline is None and "cross_track" not in page.sim.signal_names()
    assert page.plots.pipe.data["north"] == []
    page.pipe.value = list(PIPES)[2]
    assert len(page.plots.pipe.data["north"]) == 300
    page.vehicle.value = "bluerov2_heavy"
    assert page.sim.vehicle.name == "BlueROV2 Heavy" and "V_T8" in page.plots.units


def test_session_end_stops_the_simulation_for_good(page):
    stopped = []
    page.set_running(True)
    page._callback = types.SimpleNamespace(stop=lambda: stopped.append(True))
    ticks(page, 3)
    page._session_destroyed(types.SimpleNamespace(id="s1"))
    assert stopped == [True] and page.stopped and not page.running and page._callback is None
    page.set_running(True)
    assert not page.running and page.advance(2000.0) == 0


def test_two_pages_are_two_simulations():
    a, b = PilotPage(), PilotPage()
    a.set_running(True)
    a.input.param.update(demand=[1.0, 0.0, 0.0, 0.0], seq=1)
    ticks(a, 10)
    assert a.sim is not b.sim and b.sim.t == 0.0 and np.all(b.sim.eta == 0.0)


def test_the_bow_line_points_along_the_heading(page):
    page.set_running(True)
    page.input.param.update(demand=[0.0, 0.0, 0.0, 1.0], seq=1)    # yaw to starboard: heading grows
    ticks(page, 20)
    v = page.plots.vehicle.data
    psi = page.sim.eta[5]
    assert psi > 0.3
    d_east, d_north = v["bow_east"][0] - v["east"][0], v["bow_north"][0] - v["north"][0]
    assert d_east == pytest.approx(1.5 * np.sin(psi)) and d_north == pytest.approx(1.5 * np.cos(psi))


def test_waypoint_pipe_from_the_table(page):
    from rda_app.components import pipeline_model as pm
    from rda_app.pages.pilot import WAYPOINTS
    assert not page.waypoint_box.visible
    page.pipe.value = WAYPOINTS
    assert page.waypoint_box.visible
    want = rda.guidance.Pipeline.from_waypoints(list(pm.DEFAULT_WAYPOINTS), radius=5.0)
    assert page.sim.pipeline.length == pytest.approx(want.length, rel=1e-12)
    assert page.plots.pipe.data["north"][-1] == pytest.approx(pm.DEFAULT_WAYPOINTS[-1][0])
    page.waypoints.edit(1, 1, 12.5)                           # a point moved: a new pipe through it
    moved = page.sim
    assert moved.pipeline.length != pytest.approx(want.length)
    page.waypoints.edit(2, 2, float("nan"))                   # a bad point is named; the run is kept
    assert "Waypoints, point 3, z depth [m]" in page.message.text and page.sim is moved
    page.waypoints.edit(2, 2, 6.0)
    page.wp_radius.value = 400.0                              # a radius that does not fit between the points
    assert "Pilot settings" in page.message.text and "radius" in page.message.text and page.sim is not moved
    kept = page.sim
    page.wp_radius.value = 1e300                              # refused by the field's range, named, not clipped
    assert "Turning radius [m]: must be between 0 and 500 m, got 1e+300" in page.message.text and page.sim is kept
    page.wp_radius.value = 5.0
    assert page.message.visible is False and page.sim is not kept
    page.pipe.value = "None"
    assert not page.waypoint_box.visible and page.sim.pipeline is None


def test_a_new_demand_is_stepped_at_once_and_real_time_kept(page):
    page.set_running(True)
    ticks(page, 1)                                             # wall clock 1000.025: tick 0 run, 1 due at .075
    page.input.command = [1, 1.0, 0.0, 0.0, 0.0]
    assert page.respond(1000.03) == 1                          # tick 1 now, not at 1000.075
    track = page.plots.track.data
    assert track["seq"] == [0, 1] and page.plots.scope.data["u"][-1] > 0.0
    assert page.respond(1000.04) == 0                          # at most one tick ahead
    assert page.advance(1000.08) == 0                          # its time came: not run twice
    assert page.advance(1000.13) == 1 and page.sim.t == pytest.approx(3 * page.sim.tick_sim)


def test_readouts_at_most_five_a_second_and_at_once_when_a_hold_changes(page):
    from rda_app.pages.pilot import READOUT_PERIOD
    seen = []
    page.input.param.watch(lambda e: seen.append(e.new["ticks"]), "readout")
    page.set_running(True)
    page.input.command = [1, 1.0, 0.0, 0.0, 0.0]
    ticks(page, 40)                                            # 2 s of wall-clock time
    running = seen[1:]
    assert len(running) <= 2.0 / READOUT_PERIOD + 1 and running[0] == 1
    assert all(b - a >= READOUT_PERIOD / page.clock.tick - 1e-9 for a, b in zip(running, running[1:]))
    page.input.command = [2, 0.0, 0.0, 0.0, 0.0]               # released: station keeping holds x, y too
    ticks(page, 1, t0=1000.0 + 40 * page.clock.tick)
    assert seen[-1] == 41 and page.input.readout["held"].startswith("x=")
    page.set_running(False)                                    # paused: the readout is the state's
    assert seen[-1] == page.ticks and not page.input.readout["running"]


def test_tick_thread_runs_the_ticks_due_and_stops():
    import threading

    from rda_app.components.pilot_loop import TickThread
    calls, three = [], threading.Event()

    def on_tick(now):
        calls.append(now)
        if len(calls) == 3:
            three.set()
    thread = TickThread(on_tick, lambda: None).start()          # every tick due at once
    assert three.wait(60)
    thread.stop()
    thread.join(60)
    assert not thread.alive() and thread.stopped and calls == sorted(calls)
    failing = TickThread(lambda now: 1 / 0, lambda: None).start()   # a failure ends the thread (logged)
    failing.join(60)
    assert not failing.alive() and failing.stopped
