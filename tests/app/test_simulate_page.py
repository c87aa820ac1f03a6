"""Simulate page: parameters -> rda_core calls -> displayed data."""

import asyncio
import math

import numpy as np
import pytest

import rda_core as rda
from rda_app.pages.simulate import CLOSED_LOOP, OPEN_LOOP
from rda_app.runner import run_simulation
from rda_app.signals import CommandSpec, command_function


def assert_displayed(page, res):
    """The plot source holds exactly the result's signals (angles in degrees)."""
    data = page.plots.source.data
    for name, unit, values in res.columns():
        expected = np.degrees(values) if unit in ("rad", "rad/s") else values
        np.testing.assert_array_equal(np.asarray(data[name]), expected, err_msg=name)


def test_defaults(page):
    assert page.picker.vehicle.name == "RRC ROV II"
    assert page.solver.method.value == rda.DEFAULT_METHOD
    assert page.solver.method.options == list(rda.METHODS)
    assert page.mode.value == OPEN_LOOP
    plant = rda.build_plant(page.picker.vehicle)
    assert page.open_loop.input_names == plant.input_names
    assert page.result is None and page.download.disabled


def test_paper_preset_displays_rda_simulate(page, paper_result, run):
    page.apply_paper_preset()
    assert page.mode.value == CLOSED_LOOP and page.note.visible
    assert "1.68 m" in page.note.object and "0.79 m" in page.note.object
    assert [w.value for w in page.pid.gains["Kp"]] == [11, 11, 9, 1]
    assert [w.value for w in page.pid.gains["Ki"]] == [2, 4, 1, 2]
    assert [w.value for w in page.pid.gains["Kd"]] == [1, 1, 2, 1]
    assert (page.solver.duration.value, page.solver.method.value, page.solver.rtol.value) == \
        (100.0, rda.DEFAULT_METHOD, 1e-3)
    run(page)
    assert not page.alert.visible, page.alert.object
    assert_displayed(page, paper_result)
    assert page.csv == paper_result.to_csv()
    assert not page.download.disabled
    assert page.download.callback().read() == paper_result.to_csv()
    # the paper's response: heave overshoot to ~1.68 m, x peak ~0.79 m
    assert max(page.plots.source.data["z"]) == pytest.approx(1.68, abs=0.01)
    assert max(page.plots.source.data["x"]) == pytest.approx(0.79, abs=0.01)
    assert page.runs == 1 and 'data-runs="1"' in page.status.object


def test_linked_time_axes_and_tooltips(page, run):
    page.apply_paper_preset()
    run(page)
    time_figs = [f for f, g in zip(page.plots.figures, page.plots.groups) if g.kind == "time"]
    assert len(time_figs) >= 5
    assert all(f.x_range is time_figs[0].x_range for f in time_figs)
    titles = [g.title for g in page.plots.groups]
    for needle in ("Position", "Attitude", "Linear velocity", "Angular velocity", "Commands",
                   "Actuator outputs", "x-y", "x-z"):
        assert any(needle in t for t in titles), needle
    attitude = page.plots.groups[titles.index("Attitude")]
    assert {s.unit for s in attitude.signals} == {"deg"}
    for fig in page.plots.figures:
        hovers = [t for t in fig.tools if type(t).__name__ == "HoverTool"]
        assert hovers
        for h in hovers:
            assert any("s" in v for _, v in h.tooltips)
            assert all("{" in v for _, v in h.tooltips)  # formatted values with units


def test_another_vehicle_rebuilds_only_the_figures_whose_signals_change(page):
    """RRC ROV II -> BlueROV2 Heavy: 4 thrusters -> 8 changes the command and actuator figures only."""
    before = dict(zip(page.plots.groups, page.plots.figures))
    page.picker.choose("bluerov2_heavy")
    groups, figures = page.plots.groups, page.plots.figures
    kept = [g.title for g, f in zip(groups, figures) if before.get(g) is f]
    assert len(figures) == len(groups) == 8
    assert len(kept) == 6 and not any("Commands" in t or "Actuator" in t for t in kept), kept
    assert [p.object for p in page.plots.layout.objects] == figures
    time_figs = [f for f, g in zip(figures, groups) if g.kind == "time"]
    assert all(f.x_range is time_figs[0].x_range for f in time_figs)
    # every line reads the one source, and every column it reads is there
    source = page.plots.source
    for fig in figures:
        for r in fig.renderers:
            assert r.data_source is source
            assert {r.glyph.x, r.glyph.y} <= source.data.keys(), (fig.title.text, r.glyph.x, r.glyph.y)
    # and back: the six figures of the unchanged groups are still the first ones
    page.picker.choose("rrc_rov2")
    assert sum(before.get(g) is f for g, f in zip(page.plots.groups, page.plots.figures)) == 6


def test_open_loop_step_and_sine(page, run):
    specs = (CommandSpec("step", 20.0, 2.0), CommandSpec("constant", 20.0),
             CommandSpec("sine", 5.0, frequency=0.2), CommandSpec("constant", -3.0))
    page.open_loop.set_specs(specs)
    page.solver.set(30.0, "RK45", 1e-4)
    assert page.open_loop.specs() == specs
    run(page)
    assert not page.alert.visible, page.alert.object
    res = rda.simulate(rda.vehicles.load("rrc_rov2"), 30.0, inputs=command_function(specs), method="RK45",
                       rtol=1e-4)
    assert_displayed(page, res)
    c = page.plots.source.data["c_T1"]
    t = page.plots.source.data["t"]
    assert c[t < 2.0].max() == 0.0 and c[t >= 2.0].min() == 20.0
    np.testing.assert_allclose(page.plots.source.data["c_T3"], 5.0 * np.sin(2 * math.pi * 0.2 * t))


def test_command_signals():
    assert CommandSpec("constant", 3.0)(10.0) == 3.0
    assert CommandSpec("step", 3.0, 1.0)(0.999) == 0.0 and CommandSpec("step", 3.0, 1.0)(1.0) == 3.0
    assert CommandSpec("sine", 2.0, frequency=0.25)(1.0) == pytest.approx(2.0)
    assert command_function([CommandSpec("constant", 1.0), CommandSpec("step", 2.0, 0.5)])(1.0) == [1.0, 2.0]


@pytest.mark.parametrize("edit, field", [
    (lambda p: setattr(p.pid.gains["Kp"][2], "value", -1.0), "Kp z [N/m]: must be >= 0.001"),
    (lambda p: setattr(p.pid.gains["Kd"][0], "value", None), "Kd x"),
    (lambda p: setattr(p.pid.setpoint_widgets[2], "value", None), "z_d"),
    (lambda p: setattr(p.solver.duration, "value", -5.0), "Duration"),
    (lambda p: setattr(p.solver.rtol, "value", 0.0), "rtol"),
    (lambda p: setattr(p.solver.duration, "value", None), "Duration"),
])
def test_bad_input_names_field_and_keeps_results(page, edit, field, run):
    page.apply_paper_preset()
    run(page)
    before = dict(page.plots.source.data)
    result, csv = page.result, page.csv
    edit(page)
    run(page)
    assert page.alert.visible and page.alert.alert_type == "danger"
    assert field in page.alert.object
    assert "Traceback" not in page.alert.object
    assert page.result is result and page.csv == csv
    assert page.plots.source.data.keys() == before.keys()
    assert all(np.array_equal(page.plots.source.data[k], before[k]) for k in before)


def test_bad_open_loop_value(page, run):
    page.open_loop.rows[1].value.value = None
    run(page)
    assert page.alert.visible and "c_T2 value" in page.alert.object


def test_cancel_keeps_previous_state(page):
    """Cancel stops a long run; the page is usable again and shows why."""
    page.apply_paper_preset()
    page.solver.set(3000.0, "RK4", 1e-3)  # ~30 s of work: cancelled long before

    async def go():
        task = asyncio.ensure_future(page.run())
        while page._job is None or page._job.fraction < 0.005:
            await asyncio.sleep(0.05)
        assert page.running and page.run_button.disabled and not page.cancel_button.disabled
        page.cancel()
        await task
    asyncio.run(go())
    assert page.alert.visible and "Cancelled" in page.alert.object
    assert page.result is None and not page.running
    assert not page.run_button.disabled and page.cancel_button.disabled


def test_progress_reaches_one(page, run):
    seen = []
    page.progress.param.watch(lambda e: seen.append(e.new), "value")
    page.solver.set(60.0, "RK4", 1e-3)
    run(page)
    assert seen[-1] == 100
    assert page.progress.value == 100


@pytest.mark.parametrize("name", rda.vehicles.available())
def test_every_library_vehicle_runs_60_s(page, name, run):
    """Issue 4: each vehicle runs its default scenario on the Simulate page; the inputs adapt."""
    page.picker.choose(name)
    vehicle = page.picker.vehicle
    plant = rda.build_plant(vehicle)
    assert page.open_loop.input_names == tuple(plant.input_names)
    labels = [r.label.object for r in page.open_loop.rows]
    shown = {"rad": "deg", "rad/s": "deg/s"}
    assert all(f"[{shown.get(u, u)}]" in lab for lab, u in zip(labels, plant.input_units))
    sc = rda.vehicles.default_scenario(vehicle)
    assert [s.value for s in page.open_loop.specs()] == sc["inputs"].tolist()
    assert page.solver.duration.value == sc["t_final"] == 60.0
    assert sc["description"] in page.scenario_note.object
    run(page)
    assert not page.alert.visible, page.alert.object
    res = rda.simulate(vehicle, sc["t_final"], x0=sc["x0"], inputs=sc["inputs"])
    assert_displayed(page, res)
    assert page.csv == res.to_csv()


def test_run_simulation_stages(paper_result, paper_kwargs):
    from rda_app.runner import SimulationSpec, VehicleSource
    spec = SimulationSpec(VehicleSource("rrc_rov2"), controller=rda.control.PID.paper(),
                          setpoint=tuple(paper_kwargs["setpoint"]), t_final=100.0, method=rda.DEFAULT_METHOD, rtol=1e-3)
    display, csv = list(run_simulation(spec))
    assert csv == paper_result.to_csv()
    assert display.summary["samples"] == len(paper_result.t)
    np.testing.assert_array_equal(display.data["z"], paper_result["z"])


@pytest.mark.parametrize("name", rda.vehicles.available())
def test_closed_loop_offers_what_applies(page, name):
    """Every controller that applies to the vehicle is offered, starting from its default_for gains."""
    page.picker.choose(name)
    vehicle = page.picker.vehicle
    applies = [n for n, cls in rda.control.CONTROLLERS.items() if cls.applies_to(vehicle)[0]]
    assert page.pid.kind.options == applies
    base = page.pid.base
    assert type(base).__name__ == page.pid.kind.value
    expected = type(base).default_for(vehicle)
    for g, ws in page.pid.gains.items():
        np.testing.assert_array_equal([w.value for w in ws], np.atleast_1d(getattr(expected, g)), err_msg=g)
    # set-point fields only on the DOFs the controller tracks
    tracked = [w.visible for w in page.pid.setpoint_widgets]
    assert tracked == [d in base.dofs for d in ("x", "y", "z", "phi", "theta", "psi")]


@pytest.mark.parametrize("kind", ["PID", "NonlinearPID"])
def test_bluerov2_closed_loop_reaches_set_point(page, run, kind):
    """BlueROV2 Heavy (thrust-curve thrusters) under the paper's PID law and NonlinearPID."""
    page.picker.choose("bluerov2_heavy")
    page.mode.value = CLOSED_LOOP
    page.pid.kind.value = kind
    assert type(page.pid.base).__name__ == kind and not page.alert.visible
    page.pid.set_setpoint([0.5, 0.0, 1.0, 0.0, 0.0, 0.0])
    page.solver.set(60.0, rda.DEFAULT_METHOD, 1e-3)
    run(page)
    assert not page.alert.visible, page.alert.object
    ctl = rda.control.CONTROLLERS[kind].default_for(page.picker.vehicle)
    res = rda.simulate(page.picker.vehicle, 60.0, controller=ctl, setpoint=[0.5, 0, 1, 0, 0, 0], rtol=1e-3)
    assert_displayed(page, res)
    data = page.plots.source.data
    assert data["x"][-1] == pytest.approx(0.5, abs=0.02) and data["z"][-1] == pytest.approx(1.0, abs=0.02)


def test_dsrv_lqr_has_no_x_set_point(page, run):
    page.picker.choose("dsrv")
    page.mode.value = CLOSED_LOOP
    assert page.pid.kind.options == ["LQR"] and page.pid.kind.value == "LQR"
    visible = {w.label: w.visible for w in page.pid.setpoint_widgets}
    assert visible["z_d [m]"] and not visible["x_d [m]"]
    assert page.pid.setpoint()[0] == 0.0
    page.pid.setpoint_widgets[2].value = 5.0
    page.solver.set(60.0, rda.DEFAULT_METHOD, 1e-3)
    run(page)
    assert not page.alert.visible, page.alert.object
    assert page.plots.source.data["z"][-1] == pytest.approx(5.0, abs=0.5)


def test_vehicle_change_clears_note_and_errors(page, run):
    page.apply_paper_preset()
    page.solver.duration.value = -1.0
    run(page)
    assert page.note.visible and page.alert.visible
    page.picker.choose("bluerov2_heavy")
    assert not page.note.visible and not page.alert.visible


def test_nps_auv_fins_in_degrees_rpm_own_axis(page, run):
    """Fin angles are entered and plotted in degrees (exactly radians for the core); rpm has its own plot."""
    import math
    page.picker.choose("nps_auv")
    rows = {r.input_name: r for r in page.open_loop.rows}
    rudder = rows["delta_r_c"]
    assert rudder.unit == "deg" and "[deg]" in rudder.label.object and "Value [deg]" == rudder.value.label
    rudder.value.value = 5.0
    spec = page.open_loop.specs()
    assert spec[0].value == math.radians(5.0)
    sc = rda.vehicles.default_scenario(page.picker.vehicle)
    assert spec[4].value == sc["inputs"][4]                      # rpm unchanged
    page.solver.set(20.0, rda.DEFAULT_METHOD, 1e-3)
    run(page)
    assert not page.alert.visible, page.alert.object
    groups = {g.title: {s.unit for s in g.signals} for g in page.plots.groups}
    assert groups["Commands [deg]"] == {"deg"} and groups["Commands [rpm]"] == {"rpm"}
    inputs = [math.radians(5.0)] + list(sc["inputs"][1:])
    res = rda.simulate(page.picker.vehicle, 20.0, x0=sc["x0"], inputs=inputs, rtol=1e-3)
    assert_displayed(page, res)
