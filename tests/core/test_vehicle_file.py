"""Vehicle TOML files: every invalid input gives its own message naming the key."""

import copy

import numpy as np
import pytest
import tomli_w

import rda_core as rda


def _set(data, dotted, value):
    *tables, key = dotted.split(".")
    d = data
    for t in tables:
        d = d.setdefault(t, {})
    if value is _DELETE:
        del d[key]
    else:
        d[key] = value


_DELETE = object()

CASES = [
    ("rigid_body.mass", -1.0, "rigid_body.mass: must be > 0"),
    ("rigid_body.mass", 0, "rigid_body.mass: must be > 0"),
    ("rigid_body.mass", "heavy", "rigid_body.mass: must be a number"),
    ("rigid_body.mass", _DELETE, "rigid_body.mass: required key is missing"),
    ("rigid_body.Izz", 20.0, "triangle inequality"),
    ("rigid_body.Ixz", -8.0, "not positive-definite"),
    ("rigid_body.r_G", [0, 0], "rigid_body.r_G: must have shape (3,)"),
    ("rigid_body.inertia_about", "CB", "rigid_body.inertia_about"),
    ("rigid_body.colour", "yellow", "rigid_body.colour: unknown key"),
    ("added_mass.Z_wdot", 107.0, "added_mass.Z_wdot: must be <= 0"),
    ("damping.X_u", 252.98, "damping.X_u: must be <= 0"),
    ("damping.N_rr", 62.0, "damping.N_rr: must be <= 0"),
    ("damping.X_uu", float("nan"), "damping.X_uu: must be finite"),
    ("thrusters.T", [[1, 0], [0, 1]], "thrusters.T: must have shape (6, n)"),
    ("thrusters.max_force", -5.0, "thrusters.max_force: must be > 0"),
    ("thrusters.names", ["a", "b"], "thrusters.names: must be a list of 4"),
    ("thrusters.actuated_dofs", ["u", "v", "w", "p", "r"], "thrusters.actuated_dofs"),
    ("thrusters.time_constant", 0.0, "thrusters.time_constant: must be > 0"),
    ("hydrostatics.volume", 0.1, "hydrostatics: give exactly one of B"),
    ("schema_version", 2, "schema_version: must be 1"),
    ("name", "", "name: required"),
    ("colour", "yellow", "colour: unknown key"),
]


@pytest.mark.parametrize("key, value, message", CASES, ids=[c[0] + "=" + repr(c[1])[:12] for c in CASES])
def test_invalid_file_names_key_and_reason(rov_data, key, value, message):
    data = copy.deepcopy(rov_data)
    _set(data, key, value)
    text = tomli_w.dumps(data) if not _has_nan(value) else None
    with pytest.raises(rda.VehicleFileError) as err:
        if text is None:
            from rda_core.vehicles.schema import parse
            parse(data)
        else:
            rda.vehicles.loads(text)
    assert message in str(err.value)


def _has_nan(v):
    return isinstance(v, float) and v != v


def test_toml_syntax_error_is_reported():
    with pytest.raises(rda.VehicleFileError, match="not valid TOML"):
        rda.vehicles.loads("schema_version = 1\nname = 'x\n")


def test_unknown_vehicle_name_lists_available():
    with pytest.raises(rda.VehicleFileError, match="rrc_rov2"):
        rda.vehicles.load("no_such_rov")


def test_provenance_and_design_tables_are_free_form(rov_data):
    rov_data["design"] = {"components": [{"kind": "cylinder", "length": 0.9}]}
    rov_data["provenance"]["doi"] = "10.0000/example"
    veh = rda.vehicles.loads(tomli_w.dumps(rov_data))
    assert veh.params.data["design"]["components"][0]["length"] == 0.9


def test_save_load_round_trip(rov, tmp_path):
    path = tmp_path / "copy.toml"
    rda.vehicles.save(rov, path)
    again = rda.vehicles.load(path)
    for attr in ("M", "D_lin", "D_quad", "T", "r_B", "input_limits"):
        assert (getattr(again, attr) == getattr(rov, attr)).all()
    assert rda.vehicles.dumps(again) == rda.vehicles.dumps(rov)


def test_thruster_geometry_form_builds_T():
    data = {"schema_version": 1, "name": "geometry",
            "rigid_body": {"mass": 10.0, "Ixx": 1.0, "Iyy": 1.0, "Izz": 1.0},
            "hydrostatics": {"B": 98.1},
            "thrusters": {"position": [[0.2, 0.1, 0.0], [0.0, 0.0, 0.3]],
                          "direction": [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "max_force": 10.0,
                          "actuated_dofs": ["u", "v"]}}
    veh = rda.vehicles.loads(tomli_w.dumps(data))
    # column = [d; r x d]
    assert veh.T[:, 0].tolist() == [1.0, 0.0, 0.0, 0.0, 0.0, -0.1]
    assert veh.T[:, 1].tolist() == [0.0, 1.0, 0.0, -0.3, 0.0, 0.0]
    assert veh.actuated_dofs == ("u", "v")
    del data["thrusters"]["actuated_dofs"]
    with pytest.raises(rda.VehicleFileError, match="thrusters.actuated_dofs: T has rank 2 < 6") as err:
        rda.vehicles.loads(tomli_w.dumps(data))
    # the message says which DOFs to list: the independent rows of T (u from T1, v from T2)
    assert "actuated_dofs = ['u', 'v']" in str(err.value)
    data["thrusters"]["actuated_dofs"] = ["u", "v"]
    data["thrusters"]["direction"][1] = [0.0, 0.0, 0.0]
    with pytest.raises(rda.VehicleFileError, match="thrusters.direction: thruster 2 has a zero direction"):
        rda.vehicles.loads(tomli_w.dumps(data))


def test_inertia_about_origin_uses_parallel_axis():
    base = {"schema_version": 1, "name": "p",
            "rigid_body": {"mass": 2.0, "r_G": [0.0, 0.0, 0.5], "Ixx": 1.5, "Iyy": 1.5, "Izz": 1.0,
                           "inertia_about": "origin"},
            "hydrostatics": {"B": 19.62}, "thrusters": {"T": [[1.0]] * 6, "max_force": 1.0, "actuated_dofs": ["u"]}}
    veh = rda.vehicles.loads(tomli_w.dumps(base))
    # about CG: Ixx_g = Ixx_o - m z_G^2 = 1.5 - 0.5 = 1.0
    assert veh.I_g[0, 0] == pytest.approx(1.0)
    assert veh.M_RB[3, 3] == pytest.approx(1.5)


def test_annotated_example_loads_and_equals_rrc(rov):
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "examples" / "vehicle-annotated.toml"
    veh = rda.vehicles.load(path)
    for attr in ("M", "D_lin", "D_quad", "T", "r_B", "input_limits"):
        assert (getattr(veh, attr) == getattr(rov, attr)).all()


# ----------------------------------------------------------------------------- thruster models in the file
def _propeller_data(rov_data, **keys):
    data = copy.deepcopy(rov_data)
    t = data["thrusters"]
    del t["time_constant"], t["gain"]
    t.update({"model": "ambient_flow", "controller": "combined", **keys})
    return data


MODEL_CASES = [
    ("thrusters.model", "propeller", "thrusters.model: must be one of"),
    ("thrusters.model", 3, "thrusters.model: must be one of"),
    ("thrusters.parameter_set", "nautilus", "thrusters.parameter_set: must be one of"),
    ("thrusters.form", "two_state", "thrusters.form: only for model \"shaft\""),
    ("thrusters.controller", "fuzzy", "thrusters.controller: must be one of"),
    ("thrusters.parameters", 5.0, "thrusters.parameters: must be a table"),
    ("thrusters.parameters.colour", 1.0, "thrusters.parameters.colour: model 'ambient_flow' has no parameter"),
    ("thrusters.parameters.J", "8e-4", "thrusters.parameters.J: must be a number, got str"),
    ("thrusters.parameters.J", True, "thrusters.parameters.J: must be a number, got bool"),
    ("thrusters.parameters.J", -1.0, "thrusters.parameters.J: J must be > 0"),
    ("thrusters.parameters.w", 1.0, "thrusters.parameters.w: the wake fraction w must be < 1"),
    ("thrusters.parameters.R", 1e12, "thrusters.parameters.R: 1e+12 is beyond"),
    ("thrusters.controller_parameters.Kp", -1.0, "thrusters.controller_parameters.Kp"),
    ("thrusters.controller_parameters.gain", 1.0, "thrusters.controller_parameters.gain: unknown option"),
    ("thrusters.controller_parameters.friction", 1, "thrusters.controller_parameters.friction: must be true"),
    ("thrusters.override.T9", {"model": "shaft"}, "thrusters.override.T9: no thruster is named 'T9'"),
    ("thrusters.override.T3 inclined.colour", 1, "thrusters.override.T3 inclined.colour: unknown key"),
    ("thrusters.override.T3 inclined.model", "jet", "thrusters.override.T3 inclined.model: must be one of"),
    ("thrusters.override.T3 inclined.parameters", {"C_t": "4"},
     "thrusters.override.T3 inclined.parameters.C_t: model 'ambient_flow' has no parameter"),
    ("thrusters.time_constant", 0.02, "thrusters.time_constant: belongs to the first-order lag"),
]


def _set_path(data, dotted, value):
    # thruster names hold spaces, not dots: split on the dots of the schema only
    parts = dotted.split(".")
    if parts[1] == "override" and len(parts) > 3:
        parts = parts[:2] + [parts[2]] + parts[3:]
    d = data
    for p in parts[:-1]:
        d = d.setdefault(p, {})
    d[parts[-1]] = value


@pytest.mark.parametrize("key, value, message", MODEL_CASES, ids=[c[0] + "=" + repr(c[1])[:10] for c in MODEL_CASES])
def test_thruster_model_keys_are_validated_by_name(rov_data, key, value, message):
    data = _propeller_data(rov_data)
    _set_path(data, key, value)
    with pytest.raises(rda.VehicleFileError) as err:
        rda.vehicles.loads(tomli_w.dumps(data))
    assert message in str(err.value)


def test_model_keys_need_model_and_controller_needs_physical_commands(rov_data):
    data = copy.deepcopy(rov_data)
    data["thrusters"]["controller"] = "combined"
    with pytest.raises(rda.VehicleFileError, match="thrusters.controller: needs thrusters.model"):
        rda.vehicles.loads(tomli_w.dumps(data))
    data = _propeller_data(rov_data, thrust_curve=[0.0, 60.0], command_limits=[-1.0, 1.0])
    with pytest.raises(rda.VehicleFileError, match="thrusters.controller: a thruster controller drives physical"):
        rda.vehicles.loads(tomli_w.dumps(data))
    data = _propeller_data(rov_data, model="motor_lag")
    with pytest.raises(rda.VehicleFileError, match="thrusters.model: 'combined' control needs a motor torque"):
        rda.vehicles.loads(tomli_w.dumps(data)).default_actuators()


def test_file_thruster_model_simulates_like_the_plant_built_by_hand(rov, rov_data):
    veh = rda.vehicles.loads(tomli_w.dumps(_propeller_data(rov_data)))
    th = rda.thrusters.model("ambient_flow").default_for(rov)
    ctrl = rda.thrusters.controller("combined", thrusters=th)
    pid = rda.control.PID.paper()
    a = rda.simulate(veh, 5.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], n_points=51)
    b = rda.simulate(rov, 5.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0], thrusters=th, thruster_controller=ctrl,
                     n_points=51)
    assert a.plant.state_names == b.plant.state_names and "n_T1" in a.plant.state_names
    assert (a.x == b.x).all()
    assert a["x"][-1] > 0.05                     # it moved: the comparison is not of two rests
    # the linear model holds the thrusters' states
    lin = rda.linearize(rda.build_plant(veh))
    assert {"i_T1", "n_T1"} <= set(lin.sys.state_labels)


def test_file_thruster_models_round_trip_and_override_one_thruster(rov_data, tmp_path):
    data = _propeller_data(rov_data, parameters={"J": 1.0e-3}, controller_parameters={"r": 2.0, "friction": False})
    data["thrusters"]["override"] = {"T3 inclined": {"model": "shaft", "form": "two_state",
                                                     "parameters": {"K_T0": 0.4}}}
    veh = rda.vehicles.loads(tomli_w.dumps(data))
    path = tmp_path / "props.toml"
    rda.vehicles.save(veh, path)
    again = rda.vehicles.load(path)
    assert again.params.thruster_spec == veh.params.thruster_spec
    assert rda.vehicles.dumps(again) == rda.vehicles.dumps(veh)
    acts, drive = again.default_actuators(), again.default_thruster_controller()
    assert acts.models == ("ambient_flow", "ambient_flow", "shaft", "ambient_flow")
    assert acts.parts[0].params["J"] == 1.0e-3 and acts.parts[2].params["K_T0"] == 0.4
    assert acts.parts[2].params["J"] != 1.0e-3            # the table's parameters are the table model's
    assert drive.parts[1].r == 2.0 and drive.parts[1].friction is False
    res = rda.simulate(again, 3.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0], n_points=31)
    assert len(set(res.plant.state_names)) == len(res.plant.state_names)
    # per-thruster signals: each part's own law on its states; the thrust is the vehicle's input
    sig = res.plant.actuators.signals_of(res)
    np.testing.assert_allclose(sig["T"], res.plant.outputs(res.t, res.x, res.inputs)["inputs"], rtol=1e-12,
                               atol=1e-12)
    assert np.all(np.isfinite(sig["n"])) and np.abs(sig["n"]).max() > 1.0


def test_with_model_writes_a_file_that_loads(rov):
    from rda_core.thrusters.vehicle_file import with_model
    data = with_model(rov, "axial_flow", parameters={"d_f0": 0.6}, controller="torque",
                      controller_parameters={"Q_max": 2.0})
    veh = rda.vehicles.loads(tomli_w.dumps(data))
    assert veh.default_actuators().params["d_f0"] == 0.6
    assert veh.default_thruster_controller().Q_max == 2.0
    blue = rda.vehicles.load("bluerov2_heavy")
    veh = rda.vehicles.loads(tomli_w.dumps(with_model(blue, "shaft", parameter_set="bluerov2_heavy",
                                                      controller="combined")))
    assert (veh.input_limits == blue.input_limits).all()      # the curve's force range, written out


def test_propeller_example_file_loads_and_runs():
    from pathlib import Path
    veh = rda.vehicles.load(Path(__file__).resolve().parents[2] / "examples" / "rrc_rov2_propellers.toml")
    acts = veh.default_actuators()
    assert [b.params["w"] for b in acts.parts] == [0.1, 0.1, 0.0, 0.0]
    res = rda.simulate(veh, 2.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0], n_points=21)
    assert res["x"][-1] > 0.0
