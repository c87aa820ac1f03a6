"""Thrusters page: the plotted data are the core's th.response / th.steady_thrust; bad constants refused by name."""

import tomllib

import numpy as np
import pytest

import rda_core as rda
from rda_app.components import thrusters_model as tm
from rda_app.pages.thrusters import RESPONSE_TAB, STEADY_TAB, TRACKING_TAB, ThrustersPage


@pytest.fixture(scope="module")
def page():
    return ThrustersPage()


def core(name, parameter_set="rrc_rov2", **params):
    th = rda.thrusters.model(name).default_for(parameter_set, command="physical")
    return th.with_params(**params) if params else th


def test_step_response_is_the_cores(page):
    data = page.plots.source.data
    assert page.runs >= 1 and not page.alert.visible
    for name in ("axial_flow", "ambient_flow", "shaft", "advance_ratio", "motor_lag"):
        th = core(name)
        r = th.response(0.8 * th.input_limits[0, 1], t_final=0.5, u_a=0.0, n_points=201)
        np.testing.assert_array_equal(data["t"], r["t"])
        for key in ("T", "n", "Q", "i", "P_el", "P_shaft"):
            np.testing.assert_array_equal(data[f"{name}__{key}"], r[key], err_msg=f"{name} {key}")
    # the step reaches a real thrust (not an all-zero plot)
    assert data["ambient_flow__T"][-1] > 40.0


def test_steady_curves_are_the_cores(page):
    page.tabs.active = STEADY_TAB           # computed when its tab is shown
    by_command, by_speed = page.steady
    th = core("ambient_flow")
    lo, hi = th.input_limits[0]
    c = np.where(tm.COMMAND_FRACTIONS >= 0, tm.COMMAND_FRACTIONS * hi, -tm.COMMAND_FRACTIONS * lo)
    np.testing.assert_array_equal(page.plots.steady_command.data["ambient_flow__T"], th.steady_thrust(c, 0.0)[0])
    np.testing.assert_array_equal(by_command["ambient_flow__c"], c)
    fwd = th.steady_thrust(np.full(tm.ADVANCE_SPEEDS.shape, 0.8 * hi), tm.ADVANCE_SPEEDS)[0]
    rev = th.steady_thrust(np.full(tm.ADVANCE_SPEEDS.shape, 0.8 * lo), tm.ADVANCE_SPEEDS)[0]
    np.testing.assert_array_equal(page.plots.steady_speed.data["ambient_flow__fwd"], fwd)
    np.testing.assert_array_equal(by_speed["ambient_flow__rev"], rev)
    # four quadrants: positive thrust ahead and astern for +command, negative for -command
    assert min(fwd) > 0 > max(rev)


def test_edit_changes_response_and_bad_value_is_refused_by_name():
    page = ThrustersPage()
    page.edit_model.value = "ambient_flow"
    page.inputs["K_T0"].value = 0.5
    th = core("ambient_flow", K_T0=0.5)
    r = th.response(0.8 * th.input_limits[0, 1], t_final=0.5, u_a=0.0, n_points=201)
    np.testing.assert_array_equal(page.plots.source.data["ambient_flow__T"], r["T"])
    shown = page.plots.source.data["ambient_flow__T"].copy()
    runs = page.runs
    # an out-of-range value: shown invalid with the core's limit, never silently changed, nothing run
    page.inputs["R"].value = -1.0
    assert page.runs == runs
    assert "R must be > 0" in page.alert.text and "ambient_flow" in page.alert.text
    assert "rda-invalid" in page.inputs["R"].css_classes
    assert page.inputs["R"].value == -1.0
    np.testing.assert_array_equal(page.plots.source.data["ambient_flow__T"], shown)
    page.inputs["w"].value = 1.5
    assert "wake fraction w must be < 1" in page.alert.text and "R must be > 0" in page.alert.text
    # fixed: it runs again, the marks and the message go
    page.inputs["R"].value = 0.5
    page.inputs["w"].value = 0.1
    assert page.runs == runs + 1 and not page.alert.visible
    assert "rda-invalid" not in page.inputs["R"].css_classes


def test_step_settings_and_t200_set():
    page = ThrustersPage()
    page.set_parameter_set("bluerov2_heavy")
    assert "first_order" not in page.model_choice.options.values()
    page.fraction.value = -50.0
    page.u_a.value = 0.6
    th = core("motor_lag", "bluerov2_heavy")
    r = th.response(0.5 * th.input_limits[0, 0], t_final=0.5, u_a=0.6, n_points=201)
    np.testing.assert_array_equal(page.plots.source.data["motor_lag__T"], r["T"])
    assert r["T"][-1] < -5.0
    page.t_final.value = -1.0
    assert "Duration" in page.alert.text


def test_exports():
    page = ThrustersPage()
    page.edit_model.value = "ambient_flow"
    page.inputs["D"].value = 0.11
    text = page.csv_text()
    head = text.splitlines()[0].split(",")
    assert head[0] == "t [s]" and "ambient_flow T [N]" in head and "ambient_flow P_el [W]" in head
    col = head.index("ambient_flow T [N]")
    values = np.array([float(line.split(",")[col]) for line in text.splitlines()[1:]])
    np.testing.assert_array_equal(values, page.plots.source.data["ambient_flow__T"])
    doc = tomllib.loads(page.toml_text())
    assert doc["thruster"]["model"] == "ambient_flow" and doc["thruster"]["parameter_set"] == "rrc_rov2"
    assert doc["parameters"]["D"] == 0.11 and doc["edited"] == {"D": 0.11}
    assert doc["units"]["R"] == "ohm"
    # the exported set rebuilds the same model
    th = rda.thrusters.model("ambient_flow", **doc["parameters"])
    assert th.params == core("ambient_flow", D=0.11).params


# ---------------------------------------------------------------------- controllers, input shapes, tracking
def test_controller_run_is_the_cores_with_axial_flow_and_demand():
    page = ThrustersPage()
    page.drive.value = "shaft_speed"
    assert not page.alert.visible and page.demand.visible and not page.fraction.visible
    data = page.plots.source.data
    for name in ("axial_flow", "ambient_flow", "shaft", "advance_ratio", "motor_lag"):
        th = core(name)
        ctrl = rda.thrusters.controller("shaft_speed", thrusters=th)
        r = th.response(40.0, t_final=0.5, u_a=0.0, n_points=201, controller=ctrl)
        for key in ("T", "n", "Q", "i", "P_el", "command"):
            np.testing.assert_array_equal(data[f"{name}__{key}"], r[key], err_msg=f"{name} {key}")
    th = core("axial_flow")
    r = th.response(40.0, t_final=0.5, u_a=0.0, n_points=201,
                    controller=rda.thrusters.controller("shaft_speed", thrusters=th))
    np.testing.assert_array_equal(data["axial_flow__u_p"], r["u_p"])
    assert "ambient_flow__u_p" not in data
    # the thrust figure draws the demand (dashed) and an axial-flow figure is added
    names = {r.name for pane in page.plots.response_pane.objects for r in pane.object.renderers}
    assert {"axial_flow__command", "axial_flow__u_p"} <= names
    # torque control: motor_lag has no motor torque - the core's message, the others run
    page.drive.value = "torque"
    assert "motor_lag" in page.drive_note.text and "needs a motor torque" in page.drive_note.text
    assert "motor_lag__T" not in page.plots.source.data and "shaft__T" in page.plots.source.data
    # a thrust demand beyond the controllers' thrust range: refused with the limit
    runs = page.runs
    page.demand.value = 500.0
    assert page.runs == runs and "Thrust demand" in page.alert.text and "77.6" in page.alert.text
    assert "rda-invalid" in page.demand.css_classes


def test_ramp_and_sine_are_the_cores_and_bad_values_are_refused_by_name():
    page = ThrustersPage()
    page.shape.value = "ramp"
    page.rate.value = 200.0          # %/s: 80 % reached at 0.4 s
    th = core("ambient_flow")
    hi = float(th.input_limits[0, 1])
    r = th.response(lambda t: hi * min(2.0 * t, 0.8), t_final=0.5, u_a=0.0, n_points=201)
    np.testing.assert_allclose(page.plots.source.data["ambient_flow__T"], r["T"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(page.plots.source.data["ambient_flow__command"], r["command"], rtol=1e-12)
    # a bad ramp rate: named with its limit, marked, nothing run, the plot kept
    runs, shown = page.runs, page.plots.source.data["ambient_flow__T"].copy()
    page.rate.value = -10.0
    assert page.runs == runs and "Ramp rate" in page.alert.text and "above 0" in page.alert.text
    assert "rda-invalid" in page.rate.css_classes and 'data-refused="1"' in page.status.object
    np.testing.assert_array_equal(page.plots.source.data["ambient_flow__T"], shown)
    page.rate.value = 100.0
    assert page.runs == runs + 1 and not page.alert.visible and "rda-invalid" not in page.rate.css_classes
    # a sine thrust demand through the power controller
    page.drive.value = "power"
    page.shape.value = "sine"
    page.amplitude.value = 10.0
    page.frequency.value = 2.0
    ctrl = rda.thrusters.controller("power", thrusters=th)
    r = th.response(lambda t: 40.0 + 10.0 * np.sin(2 * np.pi * 2.0 * t), t_final=0.5, u_a=0.0, n_points=201,
                    controller=ctrl)
    np.testing.assert_allclose(page.plots.source.data["ambient_flow__T"], r["T"], rtol=1e-8, atol=1e-8)
    page.amplitude.value = 50.0      # 40 + 50 N is beyond the thrust range
    assert "Sine amplitude" in page.alert.text and "rda-invalid" in page.amplitude.css_classes
    page.amplitude.value = 10.0
    page.frequency.value = 100.0
    assert "Sine frequency" in page.alert.text and "20 Hz" in page.alert.text


def test_hidden_tabs_are_computed_when_shown_for_the_settings_on_screen():
    """Opening the page runs the response only; a tab shown runs its own numbers, once per settings."""
    page = ThrustersPage()
    assert page.runs == 1 and page.steady is None and page.tracking is None
    page.tabs.active = STEADY_TAB
    first = page.steady
    assert first is not None and page.tracking is None
    page.tabs.active = RESPONSE_TAB
    page.tabs.active = STEADY_TAB
    assert page.steady is first and page.runs == 1         # same settings: neither recomputed
    # other models and back while the tab is hidden: new, empty steady figures each time, so the curves
    # are computed again when the tab is shown (the same settings as before, on new figures)
    page.tabs.active = RESPONSE_TAB
    chosen = list(page.model_choice.value)
    page.model_choice.value = ["shaft"]
    page.model_choice.value = chosen
    assert page.steady is first and page.runs == 3 and page.plots.steady_command.data["frac"] == []
    page.tabs.active = STEADY_TAB
    assert page.steady is not first and page.runs == 3
    np.testing.assert_array_equal(page.plots.steady_command.data["shaft__T"], page.steady[0]["shaft__T"])
    page.tabs.active = TRACKING_TAB
    assert page.tracking is not None


def test_thrust_tracking_table_is_the_cores():
    page = ThrustersPage()
    page.tabs.active = TRACKING_TAB          # computed when its tab is shown
    rows = page.tracking["rows"]
    th = core("axial_flow")
    got = {(r["mode"], r["u_a"]): r for r in rows}
    assert set(got) == {(m, u) for m in rda.thrusters.CONTROLLERS for u in (0.0, 1.0)}
    for mode in rda.thrusters.CONTROLLERS:
        ctrl = rda.thrusters.controller(mode, thrusters=th)
        for u_a in (0.0, 1.0):
            r = th.response(40.0, t_final=0.5, u_a=u_a, n_points=201, controller=ctrl)
            after = r["t"] > 0
            assert got[mode, u_a]["P_el_mean"] == np.mean(r["P_el"])
            assert got[mode, u_a]["T_rms_error"] == np.sqrt(np.mean((r["T"][after] - r["command"][after]) ** 2))
    assert 'class="rda-table rda-thr-tracking"' in page.track_table.object
    # motor_lag: the modes it has no controller for carry the core's reason
    page.track_model.value = "motor_lag"
    notes = {r["mode"]: r["note"] for r in page.tracking["rows"]}
    assert notes["shaft_speed"] == "" and "needs a motor torque" in notes["torque"]
    # a bad demand: named with the model's thrust range, the table kept
    kept = page.tracking
    page.track_demand.value = 1000.0
    assert "Tracking thrust demand" in page.track_alert.text and page.tracking is kept
    assert "rda-invalid" in page.track_demand.css_classes


def test_use_on_vehicle_hands_the_model_to_simulate_which_runs_it(run):
    from rda_app.pages.simulate import CLOSED_LOOP
    from rda_app.shell import AppShell
    shell = AppShell(page="thrusters")
    thr = shell.page_object("thrusters")
    thr.edit_model.value = "ambient_flow"
    thr.drive.value = "combined"
    thr.set_param("ambient_flow", "J", 1.0e-3)
    thr.use_on_vehicle()
    assert shell.page == "simulate" and not thr.alert.visible
    sim = shell.page_object("simulate")
    veh = sim.picker.vehicle
    assert sim.picker.select.value.endswith("(uploaded)") and "Ambient flow" in veh.name
    shown, bad = tm.check(thr.base("ambient_flow"), thr.edits["ambient_flow"])
    acts, drive = veh.default_actuators(), veh.default_thruster_controller()
    assert not bad and acts.params == shown.params and acts.params["J"] == 1.0e-3
    assert drive.mode == "combined"
    sim.mode.value = CLOSED_LOOP
    sim.pid.set_paper_gains()
    sim.pid.set_setpoint([0.5, 0.0, 1.0, 0.0, 0.0, 0.0])
    sim.solver.set(10.0, rda.DEFAULT_METHOD, 1e-3)
    run(sim)
    assert not sim.alert.visible, sim.alert.object
    res = rda.simulate(veh, 10.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0], rtol=1e-3)
    data = sim.plots.source.data
    np.testing.assert_allclose(data["x"], res["x"], rtol=1e-9, atol=1e-12)
    assert data["x"][-1] > 0.05


def test_use_on_vehicle_refuses_a_drive_the_model_cannot_take():
    page = ThrustersPage()
    got = []
    page.param.watch(lambda e: got.append(e.new), "handoff")
    page.edit_model.value = "motor_lag"
    page.drive.value = "torque"
    page.use_on_vehicle()
    assert not got and page.alert.visible and "motor torque" in page.alert.object
    page.drive.value = "open_loop"            # open loop: handed off, with the note that it takes volts
    page.use_on_vehicle()
    assert got and page.use_note.visible and "thruster controller" in page.use_note.object
