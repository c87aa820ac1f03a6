"""Issue 13.5: every bad vehicle file gives a VehicleFileError naming the key and the reason,
within a second, or is a valid vehicle; structure limits are documented and enforced."""

import copy
import math
import os
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core.errors import RDAError, VehicleFileError
from rda_core.vehicles import schema
from rda_core.vehicles.schema import BOUNDS, MAX_DEPTH, MAX_ENTRIES, MAX_FILE_BYTES, MAX_THRUSTERS, parse

ROOT = Path(__file__).resolve().parents[2]
BASE = tomllib.loads(rda.vehicles.builtin_path("rrc_rov2").read_text())
SETTINGS = settings(max_examples=int(os.environ.get("RDA_HYPOTHESIS_EXAMPLES", 60)), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _data(**changes):
    """RRC ROV II's file dict with dotted keys changed."""
    data = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        *tables, key = dotted.split("__")
        d = data
        for t in tables:
            d = d.setdefault(t, {})
        d[key] = value
    return data


def _loads(data):
    return rda.vehicles.loads(tomli_w.dumps(data))


def _check_usable(vehicle):
    """A valid vehicle evaluates its model without any error from generated code."""
    x = np.asarray(vehicle.default_state(), dtype=float)
    u = np.zeros(len(vehicle.input_names))
    dx = vehicle.derivative(0.0, x, u)
    assert np.all(np.isfinite(dx))
    nu = np.full(6, 0.5)
    assert np.all(np.isfinite(vehicle.nu_dot(x[6:12], nu, np.ones(6))))


# ----------------------------------------------------------------------------- the tester's findings

def test_nested_toml_arrays_are_a_vehicle_file_error_not_recursion():
    with pytest.raises(VehicleFileError, match="nest too deeply"):
        rda.vehicles.loads("schema_version = 1\na = " + "[" * 5000 + "]" * 5000)


def test_moderately_nested_arrays_name_the_key():
    with pytest.raises(VehicleFileError) as err:
        rda.vehicles.loads("a = " + "[" * 50 + "]" * 50)
    assert err.value.key.startswith("a[0]")
    assert f"deeper than {MAX_DEPTH} levels" in str(err.value)


def test_nested_python_dict_and_cycles_are_refused_without_recursion():
    data = _data()
    deep = cur = {}
    for _ in range(5000):
        cur["x"] = {}
        cur = cur["x"]
    data["design"] = deep
    with pytest.raises(VehicleFileError, match="nest deeper"):
        parse(data)
    cyclic = []
    cyclic.append(cyclic)
    with pytest.raises(VehicleFileError, match="nest deeper"):
        parse(_data(design__loop=cyclic))


def test_5000_thrusters_are_refused_with_the_documented_maximum():
    n = 5000
    T = np.random.default_rng(0).normal(size=(6, n)).tolist()
    t0 = time.perf_counter()
    with pytest.raises(VehicleFileError) as err:
        _loads(_data(thrusters={"T": T, "max_force": 10.0}))
    assert time.perf_counter() - t0 < 1.0
    assert err.value.key == "thrusters.T"
    assert f"at most {MAX_THRUSTERS} thrusters, got 5000" in str(err.value)
    pos = [[0.1 * i, 0.0, 0.0] for i in range(n)]
    with pytest.raises(VehicleFileError, match=f"at most {MAX_THRUSTERS} thrusters") as err:
        _loads(_data(thrusters={"position": pos, "direction": [[1, 0, 0]] * n, "max_force": 10.0}))
    assert err.value.key == "thrusters.position"


def test_64_thrusters_are_a_working_vehicle():
    T = (np.random.default_rng(1).normal(size=(6, MAX_THRUSTERS)) * 0.5).tolist()
    rov = _loads(_data(thrusters={"T": T, "max_force": 50.0}))
    assert rov.n_thrusters == MAX_THRUSTERS
    _check_usable(rov)
    res = rda.simulate(rov, 1.0, inputs=np.full(MAX_THRUSTERS, 1.0))
    assert np.all(np.isfinite(res.eta))


@pytest.mark.parametrize("key, value", [
    ("rigid_body__r_G", [0.0, 0.0, 1e200]),   # was NameError 'inf' in generated code
    ("rigid_body__mass", 1e300),
    ("hydrostatics__W", 1e300),               # was a hang in simulate
    ("hydrostatics__B", 1e300),
    ("damping__X_u", -1e308),                 # was LinAlgError
    ("damping__X_uu", -1e308),
    ("added_mass__Z_wdot", -1e300),
    ("rigid_body__Ixx", 1e300),
    ("thrusters__max_force", 1e300),
    ("environment__rho", 1e300),
    ("environment__g", 1e-300),
    ("rigid_body__mass", 1e-300),
    ("thrusters__time_constant", 1e-300),
])
def test_magnitudes_no_vehicle_has_are_refused_with_the_bound(key, value):
    table, name = key.split("__")
    t0 = time.perf_counter()
    with pytest.raises(VehicleFileError) as err:
        _loads(_data(**{key: value}))
    assert time.perf_counter() - t0 < 1.0
    assert err.value.key == f"{table}.{name}"
    bound = BOUNDS[(table, name)]
    assert "magnitude no vehicle has" in str(err.value)
    assert f"{bound.high:g}" in str(err.value) or f"{bound.low:g}" in str(err.value)


def test_w_1e300_no_longer_reaches_the_simulation():
    with pytest.raises(VehicleFileError, match=r"hydrostatics\.W: 1e\+300 N is a magnitude no vehicle has"):
        _loads(_data(hydrostatics__W=1e300))


@pytest.mark.parametrize("key, value", [
    ("rigid_body__mass", "113.2"), ("rigid_body__mass", True), ("rigid_body__Ixx", False),
    ("hydrostatics__W", "1110.5"), ("damping__X_u", True), ("environment__rho", "1024"),
    ("thrusters__max_force", True), ("thrusters__time_constant", "0.02"),
    ("rigid_body__r_G", ["0", 0, 0]), ("rigid_body__r_G", [True, 0.0, 0.0]), ("hydrostatics__r_B", [0, 0, False]),
    ("thrusters__max_force", [80.0, "80", 80.0, 80.0]), ("thrusters__max_force", [80.0, True, 80.0, 80.0]),
])
def test_strings_and_booleans_are_not_numbers(key, value):
    table, name = key.split("__")
    with pytest.raises(VehicleFileError) as err:
        _loads(_data(**{key: value}))
    assert err.value.key == f"{table}.{name}"
    assert "number" in err.value.reason


def test_thrust_matrix_with_strings_or_booleans_is_refused():
    T = copy.deepcopy(BASE["thrusters"]["T"])
    T[0][0] = "1.0"
    with pytest.raises(VehicleFileError, match=r"thrusters\.T: must contain only numbers, got str"):
        _loads(_data(thrusters__T=T))
    T[0][0] = True
    with pytest.raises(VehicleFileError, match=r"thrusters\.T: must contain only numbers, got bool"):
        _loads(_data(thrusters__T=T))


def test_schema_version_true_is_not_1():
    with pytest.raises(VehicleFileError, match="schema_version: must be 1"):
        _loads(_data(schema_version=True))


@pytest.mark.parametrize("key, value", [("name", "RRC ROV v1.2"), ("thrusters__names", ["T.1", "T2", "T3", "T4"])])
def test_names_with_a_dot_are_refused_before_linearisation(key, value):
    # python-control rejects '.' in system and signal names: the file is refused on load, by key.
    with pytest.raises(VehicleFileError) as err:
        _loads(_data(**{key: value}))
    assert err.value.key == key.replace("__", ".")
    assert "'.'" in err.value.reason


def test_name_without_a_dot_linearises():
    rov = _loads(_data(name="RRC ROV v1_2 (copy)"))
    lin = rda.linearize(rov)
    assert lin.sys.nstates > 0


def test_multi_line_and_overlong_names_are_refused():
    with pytest.raises(VehicleFileError, match="name: must be one line"):
        _loads(_data(name="a\nb"))
    with pytest.raises(VehicleFileError, match="name: at most 200 characters"):
        _loads(_data(name="x" * 201))


def test_ill_conditioned_mass_matrix_is_refused():
    data = _data(rigid_body__Ixx=1e-9, rigid_body__Iyy=1e-9, rigid_body__Izz=1e-9, rigid_body__Ixy=0.0,
                 rigid_body__Ixz=0.0, rigid_body__Iyz=0.0, added_mass={})
    data["rigid_body"]["mass"] = 1e7
    with pytest.raises(VehicleFileError, match="ill-conditioned") as err:
        _loads(data)
    assert err.value.key == "rigid_body"


def test_too_many_entries_are_refused():
    with pytest.raises(VehicleFileError, match=f"more than {MAX_ENTRIES:,}".replace(",", "")):
        parse(_data(design__big=list(range(MAX_ENTRIES + 1))))


# ----------------------------------------------------------------------------- bounded reads

def test_load_dev_zero_is_refused_at_once():
    t0 = time.perf_counter()
    with pytest.raises(VehicleFileError, match="not a regular file"):
        rda.vehicles.load("/dev/zero")
    assert time.perf_counter() - t0 < 1.0


def test_load_directory_and_fifo_are_refused(tmp_path):
    with pytest.raises(VehicleFileError, match="directory"):
        rda.vehicles.load(tmp_path)
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    t0 = time.perf_counter()
    with pytest.raises(VehicleFileError, match="FIFO"):
        rda.vehicles.load(fifo)
    assert time.perf_counter() - t0 < 1.0


def test_oversized_file_is_refused_without_reading_it_all(tmp_path, monkeypatch):
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(50 * MAX_FILE_BYTES)            # sparse: 50 MiB of zeros
    reads = []
    real_read = os.read
    monkeypatch.setattr(os, "read", lambda fd, n: reads.append(n) or real_read(fd, n))
    with pytest.raises(VehicleFileError, match="larger than the 1.0 MiB"):
        rda.vehicles.load(big)
    assert sum(reads) <= MAX_FILE_BYTES + 1


def test_file_at_the_limit_is_read(tmp_path):
    text = tomli_w.dumps(BASE)
    path = tmp_path / "padded.toml"
    path.write_text(text + "#" * (MAX_FILE_BYTES - len(text.encode()) - 1) + "\n")
    assert path.stat().st_size == MAX_FILE_BYTES
    assert rda.vehicles.load(path).name == BASE["name"]


def test_loads_refuses_oversized_text_and_bad_bytes():
    with pytest.raises(VehicleFileError, match="larger than"):
        rda.vehicles.loads("#" * (MAX_FILE_BYTES + 1))
    with pytest.raises(VehicleFileError, match="not UTF-8"):
        rda.vehicles.loads(b"name = '\xff'")
    assert rda.vehicles.loads(tomli_w.dumps(BASE).encode()).name == BASE["name"]
    with pytest.raises(VehicleFileError, match="str or bytes"):
        rda.vehicles.loads(12)


@pytest.mark.parametrize("arg", [None, 3.5, ["rrc_rov2"], "", "x\0y.toml", "/no/such/file.toml"])
def test_load_bad_names_and_paths(arg):
    with pytest.raises(VehicleFileError):
        rda.vehicles.load(arg)


@pytest.mark.parametrize("options, key", [({"U0": "4"}, "options.U0"), ({"U0": True}, "options.U0"),
                                          ({"colour": 1}, "options.colour"), ({"U0": -1.0}, "options")])
def test_python_vehicle_options_are_checked(options, key):
    with pytest.raises(VehicleFileError) as err:
        rda.vehicles.load("dsrv", **options)
    assert err.value.key == key


# ----------------------------------------------------------------------------- documentation

def test_readme_states_the_limits():
    readme = (ROOT / "README.md").read_text()
    listed = readme.split("<!-- limits-list:start -->\n", 1)[1].split("\n<!-- limits-list:end -->", 1)[0]
    assert listed == schema.limits_markdown()
    for number in ("1,048,576", str(MAX_DEPTH), f"{MAX_ENTRIES:,}", str(MAX_THRUSTERS)):
        assert number in listed


def test_every_bound_is_shown_in_the_schema_table():
    table = schema.schema_markdown()
    for (tab, key), bound in BOUNDS.items():
        assert key in schema.SCHEMA[tab]
        row = next(r for r in table.splitlines() if r.startswith(f"| {tab} | `{key}` |"))
        assert row.endswith(f"| {bound.text()} |")


# ----------------------------------------------------------------------------- property-based

def _toml_values():
    """Anything a TOML file can hold, weighted towards the awkward."""
    scalars = st.one_of(
        st.booleans(), st.integers(-10**20, 10**20), st.text(max_size=8),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324, 1.7976931348623157e308]),
        st.sampled_from(["1.5", "true", "", "CG", "u"]))
    return st.recursive(scalars, lambda inner: st.lists(inner, max_size=7) | st.dictionaries(
        st.text(max_size=4), inner, max_size=3), max_leaves=12)


def _keys():
    out = [(None, k) for k in ("schema_version", "name", "description")]
    for table, keys in schema.SCHEMA.items():
        if table is None:
            continue
        out.append((table, None))
        out += [(table, k) for k in keys if k != "*"]
    return out


def _assert_valid_or_named(data, table, key, elapsed_limit=1.0):
    t0 = time.perf_counter()
    try:
        rov = rda.vehicles.loads(tomli_w.dumps(data))
    except VehicleFileError as exc:
        assert time.perf_counter() - t0 < elapsed_limit
        assert exc.key, f"error names no key: {exc}"
        assert exc.reason
        return exc
    assert time.perf_counter() - t0 < elapsed_limit
    _check_usable(rov)
    return None


@SETTINGS
@given(st.sampled_from(_keys()), _toml_values())
def test_any_value_at_any_key_is_valid_or_named(where, value):
    table, key = where
    data = copy.deepcopy(BASE)
    if table is None:
        data[key] = value
    elif key is None:
        data[table] = value
    else:
        data.setdefault(table, {})
        data[table][key] = value
    exc = _assert_valid_or_named(data, table, key)
    if exc is not None:
        # the error names the key changed, or its table (cross-key checks: inertia, M, rank)
        target = key if table is None else (table if key is None else f"{table}.{key}")
        assert exc.key.split(".")[0].split(" ")[0].split("[")[0] == target.split(".")[0] or exc.key == "added_mass", \
            (target, str(exc))


_magnitude = st.one_of(
    st.floats(min_value=-1e303, max_value=1e303, allow_nan=False),
    st.sampled_from([0.0, 1e-300, 1e-12, 1e12, 1e16, 1e300, -1e300]),
    st.floats(min_value=-1000, max_value=1000),
)


@SETTINGS
@given(mass=_magnitude, inertia=st.lists(_magnitude, min_size=6, max_size=6),
       W=_magnitude, B=_magnitude, r=st.lists(_magnitude, min_size=6, max_size=6),
       damping=st.lists(_magnitude, min_size=12, max_size=12), added=st.lists(_magnitude, min_size=6, max_size=6),
       n=st.integers(1, MAX_THRUSTERS + 8), scale=_magnitude, max_force=_magnitude, seed=st.integers(0, 2**16))
def test_generated_vehicle_files_are_valid_or_named(mass, inertia, W, B, r, damping, added, n, scale, max_force,
                                                    seed):
    T = np.random.default_rng(seed).normal(size=(6, n))
    data = {
        "schema_version": 1, "name": "generated",
        "rigid_body": {"mass": mass, "r_G": r[:3], **dict(zip(("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"), inertia))},
        "hydrostatics": {"W": W, "B": B, "r_B": r[3:]},
        "added_mass": dict(zip(schema.ADDED_MASS_KEYS, added)),
        "damping": dict(zip(schema.LINEAR_DAMPING_KEYS + schema.QUADRATIC_DAMPING_KEYS, damping)),
        "thrusters": {"T": (T * scale).tolist(), "max_force": max_force, "actuated_dofs": ["u"]},
    }
    _assert_valid_or_named(data, None, None)


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-3, 1e8), st.floats(0.1, 1e3), st.floats(0.5, 2.0), st.integers(1, MAX_THRUSTERS))
def test_vehicles_within_the_bounds_load_and_evaluate(mass, size, buoyancy, n):
    inertia = mass * size ** 2 / 6
    data = {"schema_version": 1, "name": "in bounds",
            "rigid_body": {"mass": mass, "Ixx": inertia, "Iyy": inertia, "Izz": inertia},
            "hydrostatics": {"B": mass * 9.81 * buoyancy, "r_B": [0.0, 0.0, -0.1 * size]},
            "damping": {k: -mass for k in schema.LINEAR_DAMPING_KEYS},
            "thrusters": {"position": [[size * math.cos(i), size * math.sin(i), 0.1 * size * (i % 3 - 1)]
                                       for i in range(n)],
                          "direction": [[math.cos(2 * i), math.sin(2 * i), 0.3 * (i % 2)] for i in range(n)],
                          "max_force": 1e3, "actuated_dofs": ["u"]}}
    assert _assert_valid_or_named(data, None, None) is None


@SETTINGS
@given(st.text(max_size=300))
def test_arbitrary_text_is_a_vehicle_file_error(text):
    with pytest.raises(VehicleFileError):
        rda.vehicles.loads(text)


def test_all_errors_are_rda_errors():
    assert issubclass(VehicleFileError, RDAError)
