"""Thrusters page: the plotted data are the core's th.response / th.steady_thrust; bad constants refused by name."""

import tomllib

import numpy as np
import pytest

import rda_core as rda
from rda_app.components import thrusters_model as tm
from rda_app.pages.thrusters import ThrustersPage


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
    by_command, by_speed = page.steady
    th = core("ambient_flow")
    lo, hi = th.input_limits[0]
    c = np.where(tm.COMMAND_FRACTIONS >= 0, tm.COMMAND_FRACTIONS * hi, -tm.COMMAND_FRACTIONS * lo)
    np.testing.assert_array_equal(page.plots.steady_command.data["ambient_flow__T"], th.steady_thrust(c, 0.0)[0])
    np.testing.assert_array_equal(by_command["ambient_flow__c"], c)
    fwd = [th.steady_thrust(0.8 * hi, float(v))[0] for v in tm.ADVANCE_SPEEDS]
    rev = [th.steady_thrust(0.8 * lo, float(v))[0] for v in tm.ADVANCE_SPEEDS]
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
