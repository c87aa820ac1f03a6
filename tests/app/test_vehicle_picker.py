"""Vehicle choice and upload: validation errors beside the upload, adapting inputs."""

import math

import numpy as np
import panel as pn

import rda_core as rda
from rda_app.components.commands import OpenLoopEditor
from rda_app.components.vehicle_picker import VehiclePicker
from rda_app.results import plant_units, plot_data, plot_groups


def test_library_choices():
    picker = VehiclePicker()
    assert list(picker.select.options.values()) == rda.vehicles.available()
    assert "RRC ROV II (rrc_rov2)" in picker.select.options  # display names, key beside them
    assert picker.vehicle.name == "RRC ROV II"
    assert "Provenance" in picker.info.object and "Chin, Lau, Low, Seet" in picker.info.object


def test_bad_upload_names_key_and_keeps_vehicle(bad_mass_toml):
    picker = VehiclePicker()
    before = picker.vehicle
    assert not picker.load_text(bad_mass_toml, "bad.toml")
    assert picker.alert.visible
    assert "rigid_body.mass" in picker.alert.object and "must be > 0" in picker.alert.object
    assert "bad.toml" in picker.alert.object
    assert picker.vehicle is before


def test_not_toml_and_not_utf8():
    picker = VehiclePicker()
    assert not picker.load_text("this is = = not toml", "x.toml")
    assert "not valid TOML" in picker.alert.object
    # the browser refuses a file that is not UTF-8 (or too large) and says why
    picker.upload.refused = {"serial": 1, "filename": "binary.toml", "size": 6, "reason": "not UTF-8 text"}
    assert picker.alert.visible and "UTF-8" in picker.alert.object and "binary.toml" in picker.alert.object
    assert picker.vehicle.name == "RRC ROV II"


def test_good_upload_is_used_and_rerun_in_worker(page, run):
    text = rda.vehicles.builtin_path("rrc_rov2").read_text(encoding="utf-8")
    text = text.replace('name = "RRC ROV II"', 'name = "My heavier ROV"').replace("mass = 113.2", "mass = 150.0")
    assert page.picker.load_text(text, "mine.toml")
    assert not page.picker.alert.visible
    assert page.picker.vehicle.name == "My heavier ROV"
    assert page.picker.select.value == "mine.toml (uploaded)"
    page.open_loop.rows[0].value.value = 30.0
    page.solver.set(20.0, rda.DEFAULT_METHOD, 1e-3)
    run(page)
    assert not page.alert.visible, page.alert.object
    res = rda.simulate(rda.vehicles.loads(text), 20.0, inputs=[30.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(page.plots.source.data["u"], res["u"])
    assert "My heavier ROV" in page.status.object
    # a later bad upload keeps the uploaded vehicle
    bad = text.replace("mass = 150.0", "mass = -1")
    assert not page.picker.load_text(bad, "bad.toml")
    assert page.picker.vehicle.name == "My heavier ROV"


def test_a_second_upload_switches_to_it_once():
    """The upload replaces the previous one in the list: the Select must not fall back to its
    first library vehicle (loaded, and every page redrawn for it) on the way."""
    text = rda.vehicles.builtin_path("rrc_rov2").read_text(encoding="utf-8")
    picker = VehiclePicker()
    pn.panel(picker).get_root()  # a rendered Select (as in a session) resets a value not in its options
    assert picker.load_text(text.replace('name = "RRC ROV II"', 'name = "First"'), "first.toml")
    used = []
    picker.param.watch(lambda e: used.append(e.new.name), "vehicle")
    assert picker.load_text(text.replace('name = "RRC ROV II"', 'name = "Second"'), "second.toml")
    assert used == ["Second"]
    assert picker.select.value == "second.toml (uploaded)"
    assert [v for v in picker.select.options.values() if v.endswith("(uploaded)")] == ["second.toml (uploaded)"]


class Glider:
    """A model of the rda_core protocol unlike any ROV: two states, two odd inputs."""

    name = "test glider"
    description = "1-D test model"
    state_names = ("u", "x")
    state_units = ("m/s", "m")
    input_names = ("ballast", "fin")
    input_units = ("kg", "rad")
    input_limits = np.array([[-2.0, 2.0], [-0.3, 0.3]])

    def default_state(self):
        return np.zeros(2)

    def derivative(self, t, x, u):
        return np.array([-0.5 * x[0] + u[0] + 0.1 * u[1], x[0]])


def test_open_loop_editor_adapts_to_any_vehicle():
    glider = Glider()
    editor = OpenLoopEditor(vehicle=glider)
    assert editor.input_names == ("ballast", "fin")
    assert "[kg]" in editor.rows[0].label.object and "-2 to 2" in editor.rows[0].label.object
    # the fin (rad in the core) is entered in degrees, its limits converted
    assert editor.rows[1].unit == "deg"
    assert (editor.rows[1].value.start, editor.rows[1].value.end) == (math.degrees(-0.3), math.degrees(0.3))
    editor.vehicle = rda.vehicles.load("rrc_rov2")
    assert editor.input_names == ("c_T1", "c_T2", "c_T3", "c_T4")


def test_plots_adapt_to_any_vehicle():
    glider = Glider()
    res = rda.simulate(glider, 5.0, inputs=[1.0, 0.1])
    data, units, groups = plot_data(res)
    titles = [g.title for g in groups]
    assert titles == ["Position", "Linear velocity", "Commands [kg]", "Commands [deg]"]  # one axis per unit
    assert units["fin"] == "deg"
    plant = rda.build_plant(glider)
    assert plot_groups(plant, plant_units(plant)) == groups
