"""Pipeline page: fields -> rda_core calls -> plotted trajectory, errors and metrics; bad fields named."""

import asyncio
import math

import numpy as np
import pytest

import rda_core as rda
from rda_app.components import pipeline_model as pm
from rda_app.components.view3d_data import MAX_POINTS, view_data
from rda_app.pages.pipeline import PipelinePage

G = rda.guidance


@pytest.fixture
def page():
    return PipelinePage()


def set_fields(page, **values):
    for key, value in values.items():
        page.inputs[key].value = value


def run(page):
    asyncio.run(page.run())


def core_run(vehicle, controller, pipe, t_final, lookahead, speed, integral, current_speed, direction_deg):
    """The same run, written directly against the core (README "Pipeline tracking")."""
    rov = rda.vehicles.load(vehicle)
    los = G.LineOfSight(pipe, lookahead=lookahead, speed=speed, integral=integral)
    current = rda.Current(current_speed, math.radians(direction_deg)) if current_speed > 0 else None
    res = rda.simulate(rov, t_final, controller=rda.control.CONTROLLERS[controller].default_for(rov),
                       guidance=los, current=current)
    return los, res


def test_offers_matrix_vehicles_and_applicable_controllers(page):
    offered = set(page.vehicle.options.values())
    assert offered == {"rrc_rov2", "bluerov2_heavy"}         # DSRV and the NPS AUV have no thruster matrix
    assert "DSRV" in page.vehicle_note.object and "NPS AUV" in page.vehicle_note.object
    for name in offered:
        page.vehicle.value = name
        rov = rda.vehicles.load(name)
        assert page.controller.options == [n for n, c in rda.control.CONTROLLERS.items() if c.applies_to(rov)[0]]
    assert page.controller.value == "NonlinearPID"
    assert page.problems == {}
    # the plan view: east across, north up, metres
    assert page.plots.plan.xaxis[0].axis_label == "east, y [m]"
    assert page.plots.plan.yaxis[0].axis_label == "north, x [m]"


@pytest.mark.parametrize("kind", ["Straight", "S-bend", "Waypoints", "Seabed profile"])
def test_pipe_drawn_is_the_cores(page, kind):
    page.kind.value = kind
    assert page.problems == {}
    expected = {"Straight": lambda: G.Pipeline.straight(60.0, depth=5.0, heading=0.0),
                "S-bend": lambda: G.Pipeline.s_bend(60.0, 10.0, depth=5.0, radius=5.0),
                "Waypoints": lambda: G.Pipeline.from_waypoints(pm.DEFAULT_WAYPOINTS, radius=5.0),
                "Seabed profile": lambda: G.Pipeline.seabed(*np.array(pm.DEFAULT_SEABED).T, altitude=2.0)}[kind]()
    _, P = expected.sample(max(200, min(2000, int(expected.length * 4))))
    data = page.plots.pipe.data
    np.testing.assert_array_equal(data["north"], P[:, 0])
    np.testing.assert_array_equal(data["east"], P[:, 1])
    np.testing.assert_array_equal(data["depth"], P[:, 2])
    assert f'data-length="{expected.length!r}"' in page.pipe_note.object


def test_straight_run_displays_the_cores_result(page):
    set_fields(page, length=20.0, depth=3.0, duration=120.0, speed=0.3, lookahead=3.0, integral=0.5,
               current_speed=0.1, current_direction=90.0)
    run(page)
    assert page.job.state == "done", page.job.message.text
    assert page.runs == 1
    pipe = G.Pipeline.straight(20.0, depth=3.0)
    los, res = core_run("rrc_rov2", "NonlinearPID", pipe, 120.0, 3.0, 0.3, 0.5, 0.1, 90.0)
    track = page.plots.track.data
    np.testing.assert_allclose(track["t"], res.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(track["north"], res["x"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(track["east"], res["y"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(track["depth"], res["z"], rtol=1e-9, atol=1e-9)
    e = G.cross_track_error(pipe, res)
    np.testing.assert_allclose(track["cross"], e.cross, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(track["vertical"], e.vertical, rtol=1e-7, atol=1e-9)
    sp = los.setpoints(res)
    np.testing.assert_allclose(track["sp_north"], sp[:, 0], rtol=1e-9, atol=1e-9)
    summary = G.tracking_summary(pipe, res)
    shown = page.result["metrics"]
    assert shown.keys() == summary.keys()
    for key, value in summary.items():
        if math.isnan(value):
            assert math.isnan(shown[key]), key
        else:
            assert shown[key] == pytest.approx(value, rel=1e-7, abs=1e-9), key
    # the table shows every metric, the summary line the run
    for key, _, _ in pm.METRICS:
        assert f'data-key="{key}"' in page.metrics.object
    assert 'data-runs="1"' in page.summary.object
    assert math.isfinite(summary["time_to_complete"]) and summary["time_to_complete"] < 120.0
    # heading arrows start on the trajectory and point along the bow (east = sin psi, north = cos psi)
    h = page.plots.heading.data
    k = np.searchsorted(res.t, 100.0)
    assert min(abs(np.asarray(h["y_start"]) - res["x"][k])) < 1.0
    dx, dy = np.subtract(h["x_end"], h["x_start"]), np.subtract(h["y_end"], h["y_start"])
    psi = np.arctan2(dx, dy)
    idx = [int(np.argmin(abs(res["x"] - n) + abs(res["y"] - e_))) for n, e_ in zip(h["y_start"], h["x_start"])]
    np.testing.assert_allclose(np.angle(np.exp(1j * (psi - res["psi"][idx]))), 0.0, atol=1e-6)
    # the 3-D view holds the run's eta (all 1201 samples of 120 s: no decimation) and the pipe
    view = page.view3d.data
    assert page.view3d.serial == 1 and view["samples"] == len(res.t) == len(view["t"])
    for i, key in enumerate(("north", "east", "depth", "phi", "theta", "psi")):
        np.testing.assert_allclose(view[key], res.eta[:, i], rtol=1e-9, atol=1e-9)
    # CSV: the core's to_csv with the tracking errors appended
    assert not page.download.disabled
    lines = page.csv.splitlines()
    core_lines = res.to_csv().splitlines()
    assert lines[0].startswith(core_lines[0]) and lines[0].endswith("cross_track [m],vertical_error [m],"
                                                                    "along_error [m],s_closest [m]")
    assert len(lines) == len(core_lines)
    row = np.array(lines[-1].split(","), dtype=float)
    np.testing.assert_allclose(row[:len(core_lines[-1].split(","))], np.array(core_lines[-1].split(","), dtype=float),
                               rtol=1e-9, atol=1e-9)


def test_seabed_run_shows_altitude(page):
    page.kind.value = "Seabed profile"
    page.seabed.set_rows([(0.0, 6.0), (10.0, 6.5), (20.0, 6.0)])
    set_fields(page, altitude=2.0, duration=60.0, current_speed=0.0)
    run(page)
    assert page.job.state == "done", page.job.message.text
    pipe = G.Pipeline.seabed([0.0, 10.0, 20.0], [6.0, 6.5, 6.0], altitude=2.0)
    _, res = core_run("rrc_rov2", "NonlinearPID", pipe, 60.0, 3.0, 0.2, 0.5, 0.0, 90.0)
    np.testing.assert_allclose(page.plots.track.data["altitude"], G.altitude(pipe, res), rtol=1e-7, atol=1e-9)
    assert page.plots.altitude_shown
    assert page.csv.splitlines()[0].endswith("altitude [m]")


def test_bad_fields_are_named_marked_and_the_run_refused(page):
    set_fields(page, speed=0.0, lookahead=-1.0, duration=1e6, current_direction=None)
    assert set(page.problems) == {"speed", "lookahead", "duration", "current_direction"}
    text = page.check.text
    assert "Speed along the pipe [m/s]: must be > 0 and <= 2 m/s, got 0" in text
    assert "Look-ahead distance [m]: must be > 0 and <= 100 m, got -1" in text
    assert "Duration [s]: must be between 1 and 3600 s, got 1e+06" in text
    assert "Current direction [deg]: a number is required" in text
    for key in page.problems:
        assert "rda-invalid" in page.inputs[key].css_classes
    assert "rda-invalid" not in page.inputs["integral"].css_classes
    # never silently changed
    assert page.inputs["speed"].value == 0.0 and page.inputs["duration"].value == 1e6
    run(page)
    assert page.runs == 0 and page.job.job is None
    assert page.job.message.visible and "Speed along the pipe" in page.job.message.text
    # fixed: marks cleared
    set_fields(page, speed=0.2, lookahead=3.0, duration=60.0, current_direction=90.0)
    assert page.problems == {} and not page.check.visible
    assert not any("rda-invalid" in w.css_classes for w in page.inputs.values())


def test_bad_waypoints_named(page):
    page.kind.value = "Waypoints"
    page.waypoints.edit(1, 2, -4.0)
    assert page.problems == {"waypoints_table": "Waypoints, point 2, z depth [m]: must be between 0 and 1000, "
                                                "got -4.0"}
    assert "rda-invalid" in page.waypoints.table.css_classes
    page.waypoints.edit(1, 2, 5.0)
    assert page.problems == {}
    page.inputs["wp_radius"].value = 100.0     # the core's own geometry check, shown on the radius
    assert "does not fit between waypoints 0 and 1" in page.problems["wp_radius"]
    assert "rda-invalid" in page.inputs["wp_radius"].css_classes
    page.inputs["wp_radius"].value = 5.0
    page.waypoints.set_rows([(0.0, 0.0, 5.0)])
    assert "at least 2 points" in page.problems["waypoints_table"]
    page.kind.value = "Seabed profile"
    page.seabed.set_rows([(0.0, 6.0), (0.0, 7.0)])
    assert "xs must be increasing" in page.problems["seabed_table"]


def test_view3d_decimates_a_long_run_honestly():
    """1,000 s at 10 Hz: at most MAX_POINTS samples drawn, every k-th at its exact value, the last kept, said so."""
    n = 10001
    t = np.linspace(0.0, 1000.0, n)
    eta = np.column_stack([np.sin(t / 50 + j) for j in range(6)])
    data = view_data(t, eta, np.zeros((5, 3)), mass=50.0)
    k = np.asarray(data["indices"])
    assert len(data["t"]) == len(k) <= MAX_POINTS and k[0] == 0 and k[-1] == n - 1
    assert set(np.diff(k[:-1])) == {k[1]} and k[-1] - k[-2] <= k[1]
    np.testing.assert_array_equal(data["t"], t[k])
    np.testing.assert_array_equal(data["psi"], eta[k, 5])
    assert f"{len(k)} of {n} samples" in data["note"] and data["samples"] == n
    L, W, H = data["body"]
    assert L * W * H == pytest.approx(50.0 / 1025.0, rel=1e-12) and L > W > H
    assert len(view_data(t[:500], eta[:500])["t"]) == 500
    eta[7, 2] = np.nan                    # a diverged sample is not drawn, and the note says so
    bad = view_data(t[:500], eta[:500])
    assert len(bad["t"]) == 499 and 7 not in bad["indices"] and "1 of 500 samples are not finite" in bad["note"]


def test_view3d_from_any_result():
    """The 3-D view is reusable: any rda.simulate result (and a pipe) gives the same data as the page's."""
    from rda_app.components.view3d import View3D
    rov = rda.vehicles.load("rrc_rov2")
    res = rda.simulate(rov, 5.0, controller=rda.control.NonlinearPID.default_for(rov), setpoint=[1, 0, 1, 0, 0, 0.3])
    pipe = G.Pipeline.straight(10.0, depth=1.0)
    view = View3D.from_result(res, pipe)
    assert view.serial == 1 and view.data["serial"] == 1 and view.data["samples"] == len(res.t)
    np.testing.assert_array_equal(view.data["psi"], res.eta[:, 5])
    assert view.data["pipe"]["north"][-1] == pytest.approx(10.0, abs=1e-12)
    view.show(None)
    assert view.data is None and view.serial == 2


def test_sliding_mode_holds_the_cross_current_with_the_set_point_shift(page):
    """The page's SlidingMode is the path-following one (horizontal="surge"); with the ILOS set-point shift it
    holds the default 0.2 m/s cross current on the default straight pipe, as the core does."""
    page.controller.value = "SlidingMode"
    assert 'horizontal=&quot;surge&quot;' in page.controller_note.object
    set_fields(page, shift=0.5, duration=460.0)
    run(page)
    assert page.job.state == "done", page.job.message.text
    rov = rda.vehicles.load("rrc_rov2")
    pipe = G.Pipeline.straight(60.0, depth=5.0)
    los = G.LineOfSight(pipe, lookahead=3.0, speed=0.2, integral=0.5, offset=0.5)
    res = rda.simulate(rov, 460.0, controller=rda.control.SlidingMode.default_for(rov, horizontal="surge"),
                       guidance=los, current=rda.Current(0.2, math.radians(90.0)))
    np.testing.assert_allclose(page.plots.track.data["east"], res["y"], rtol=1e-9, atol=1e-9)
    m = page.result["metrics"]
    assert m["rms_cross"] <= 0.05 and m["time_to_complete"] < 460.0
