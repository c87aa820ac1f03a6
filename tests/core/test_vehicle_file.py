"""Vehicle TOML files: every invalid input gives its own message naming the key."""

import copy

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
