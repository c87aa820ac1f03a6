"""Issue 13.5 for the parameter calculator: every bad component, design option or tether
input is a DesignError naming the field (and the component) and the reason, within a second,
or a valid input whose results are finite."""

import math
import os
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rda_core as rda
import rda_core.design as rd
from rda_core.design import _checks
from rda_core.errors import ConfigurationError, DesignError, RDAError

SETTINGS = settings(max_examples=int(os.environ.get("RDA_HYPOTHESIS_EXAMPLES", 60)), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _cyl(**kw):
    args = dict(name="hull", shape="cylinder", size=(1.0, 0.2), mass=10.0, position=(0.0, 0.0, 0.0))
    args.update(kw)
    return rd.Component(**args)


# ----------------------------------------------------------------------------- strings and booleans

@pytest.mark.parametrize("kwargs, field", [
    (dict(mass="10"), "mass"), (dict(mass=True), "mass"),
    (dict(size=("1.0", 0.2)), "length"), (dict(size=(1.0, True)), "diameter"),
    (dict(position=("0", 0, 0)), "position"), (dict(position=(0, False, 0)), "position"),
    (dict(mass=None, density="1000"), "density"), (dict(Cd="1.2"), "Cd"), (dict(Cd=True), "Cd"),
    (dict(Cd_axial=False), "Cd_axial"), (dict(axis=("1", 0, 0)), "axis"), (dict(axis=True), "axis"),
    (dict(flooded="yes"), "flooded"), (dict(flooded=1), "flooded"), (dict(hydrodynamic=0), "hydrodynamic"),
    (dict(shape=["box"]), "shape"), (dict(size="1.0"), "size"),
])
def test_component_strings_and_booleans_are_not_numbers(kwargs, field):
    with pytest.raises(DesignError) as err:
        _cyl(**kwargs)
    assert err.value.field == field
    assert err.value.component == "hull"
    assert f"component 'hull'.{field}:" in str(err.value)


def test_cad_entry_strings_are_refused():
    with pytest.raises(DesignError) as err:
        rd.Component("cad", "cad", mass=5.0, inertia=(1, 1, "1", 0, 0, 0))
    assert err.value.field == "inertia.Izz"
    with pytest.raises(DesignError) as err:
        rd.Component("cad", "cad", mass=5.0, inertia=(1, 1, 1, 0, 0, 0), volume="0.1")
    assert err.value.field == "volume"


@pytest.mark.parametrize("kwargs, field", [
    (dict(mass=1e300), "mass"), (dict(size=(1e300, 0.2)), "length"), (dict(position=(0, 0, 1e200)), "position"),
    (dict(mass=None, density=1e300), "density"), (dict(Cd=1e300), "Cd"),
])
def test_component_magnitudes_no_vehicle_has(kwargs, field):
    t0 = time.perf_counter()
    with pytest.raises(DesignError) as err:
        _cyl(**kwargs)
    assert time.perf_counter() - t0 < 1.0
    assert err.value.field == field
    assert "magnitude no vehicle has" in err.value.reason


@pytest.mark.parametrize("kwargs, field", [
    (dict(g="9.81"), "g"), (dict(g=True), "g"), (dict(g=1e300), "g"), (dict(water="1025"), "water"),
    (dict(water=True), "water"), (dict(water=1e300), "water"), (dict(added_mass_rule=1), "added_mass_rule"),
    (dict(added_mass_full="yes"), "added_mass_full"), (dict(axial="both"), "axial"),
    (dict(toolbox_surge="0.6"), "toolbox_surge"), (dict(linear_speeds=(0.5,) * 5), "linear_speeds"),
    (dict(linear_speeds=("0.5",) * 6), "linear_speeds"), (dict(scale_lengths=(1, 1, True)), "scale_lengths"),
    (dict(reference={"mass": 10}), "reference.lengths"), (dict(description=3), "description"),
    (dict(thrusters=[1, 2]), "thrusters"), (dict(name="v1.2"), "name"), (dict(name=""), "name"),
    (dict(damping_method=None), "damping_method"), (dict(components=[]), "components"),
    (dict(components="hull"), "components"),
])
def test_design_options_are_checked(kwargs, field):
    args = dict(name="d", components=(_cyl(),))
    args.update(kwargs)
    with pytest.raises(DesignError) as err:
        rd.Design(**args)
    assert err.value.field == field


def test_design_from_dict_with_junk_is_a_design_error():
    for table in ("x", {"components": "hull"}, {"components": [{"name": "a", "shape": "box", "size": 3}]},
                  {"components": [{"name": "a"}]}, {"components": [{"name": "a", "shape": "point", "mass": 1,
                                                                     "colour": "red"}]},
                  {"components": [{"name": "a", "shape": "point", "mass": 1}], "linear_speeds": 5},
                  {"components": [{"name": "a", "shape": "point", "mass": 1}], "reference": 5}):
        with pytest.raises(DesignError):
            rd.design_from_dict(table)


@pytest.mark.parametrize("kwargs, field", [
    (dict(length="300"), "tether.length"), (dict(length=True), "tether.length"),
    (dict(EA=True), "tether.EA"), (dict(weight=1e300), "tether.weight"), (dict(Cn="1.2"), "tether.Cn"),
    (dict(rho=1e-300), "tether.rho"), (dict(diameter=float("nan")), "tether.diameter"),
])
def test_tether_inputs_are_checked(kwargs, field):
    args = dict(length=300.0, diameter=0.014, EA=3e7, weight=1.0)
    args.update(kwargs)
    with pytest.raises(DesignError) as err:
        rd.Tether(**args)
    assert err.value.field == field


def test_inextensible_tether_is_still_valid():
    assert rd.Tether(300.0, 0.014, np.inf, 1.0).EA == np.inf


@pytest.mark.parametrize("kwargs, field", [
    (dict(offset="15"), "tether.offset"), (dict(offset=1e300), "tether.offset"), (dict(depth=True), "tether.depth"),
    (dict(current=(0.3,)), "tether.current"), (dict(current=("0.3", 0)), "tether.current"),
    (dict(current=(1e300, 0)), "tether.current"), (dict(nodes=1e9), "tether.nodes"),
    (dict(tol=-1.0), "tether.tol"), (dict(attitude=(0, 0, "1")), "tether.attitude"),
])
def test_tether_force_arguments_are_checked(kwargs, field):
    tether = rd.Tether.from_material(300.0, 0.014, 200e9, 1.0)
    args = dict(offset=15.0, depth=299.0)
    args.update(kwargs)
    t0 = time.perf_counter()
    with pytest.raises(DesignError) as err:
        rd.tether_force(tether, **args)
    assert time.perf_counter() - t0 < 1.0
    assert err.value.field == field


def test_sweep_and_fit_arguments_are_checked():
    tether = rd.Tether.from_material(300.0, 0.014, 200e9, 1.0)
    for offsets in ("2,6", [2.0, "6"], [2.0, True], [], [1e300], list(range(10000))):
        with pytest.raises(DesignError) as err:
            rd.tether_sweep(tether, offsets, 299.0)
        assert err.value.field == "tether.offsets"
    for degree in (True, 2.0, -1, 10**6):
        with pytest.raises(DesignError, match="fit.degree"):
            rd.fit_polynomial([0, 1, 2, 3], [0, 1, 4, 9], degree)
    with pytest.raises(DesignError, match="fit.x"):
        rd.fit_polynomial(["0", 1, 2], [0, 1, 4], 1)
    assert rd.fit_polynomial([0, 1, 2, float("nan")], [0, 1, 4, 5], 2).r2 == pytest.approx(1.0)


@pytest.mark.parametrize("args", [("1", 0.0), (True, 0.0), (0.5, "1.57"), (-1.0, 0.0), (1e300, 0.0),
                                  (0.5, float("nan")), (0.5, 1e300)])
def test_current_is_a_configuration_error(args):
    with pytest.raises(ConfigurationError, match=r"Current\.(speed|direction)"):
        rda.Current(*args)


def test_current_from_degrees_checks_its_argument():
    with pytest.raises(ConfigurationError, match="Current.direction"):
        rda.Current.from_degrees(0.5, "90")
    assert rda.Current.from_degrees(0.5, 90).direction == pytest.approx(math.pi / 2)


# ----------------------------------------------------------------------------- property-based

_junk = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.text(max_size=5),
                  st.floats(allow_nan=True, allow_infinity=True),
                  st.sampled_from([0.0, -1.0, 1e-300, 1e300, -1e300, "1.0", "x", "y", "z"]),
                  st.lists(st.one_of(st.floats(allow_nan=True), st.text(max_size=2), st.booleans()), max_size=4))
_FIELDS = ("shape", "size", "mass", "position", "axis", "density", "flooded", "hydrodynamic", "Cd", "Cd_axial",
           "inertia", "volume", "cb")


@SETTINGS
@given(st.sampled_from(rd.SHAPES), st.dictionaries(st.sampled_from(_FIELDS), _junk, max_size=4))
def test_any_component_is_valid_or_names_its_field(shape, changes):
    base = {"box": dict(size=(1.0, 0.5, 0.4), mass=20.0), "cylinder": dict(size=(1.0, 0.2), mass=10.0),
            "sphere": dict(size=(0.3,), mass=3.0), "point": dict(mass=2.0),
            "cad": dict(mass=5.0, inertia=(1.0, 1.0, 1.0, 0.0, 0.0, 0.0), volume=0.004)}[shape]
    args = dict(name="part", shape=shape, **base)
    args.update(changes)
    t0 = time.perf_counter()
    try:
        c = rd.Component(**args)
    except DesignError as exc:
        assert exc.component == "part"
        assert exc.field.split(".")[0] in _FIELDS + ("length", "width", "height", "diameter")
        assert exc.reason
        return
    finally:
        assert time.perf_counter() - t0 < 1.0
    assert math.isfinite(c.total_mass) and c.total_mass >= 0
    assert np.all(np.isfinite(c.inertia_own))


_size = st.floats(1e-3, 1e3)


@settings(max_examples=int(os.environ.get("RDA_HYPOTHESIS_EXAMPLES", 40)), deadline=None)
@given(st.lists(st.tuples(st.sampled_from(("box", "cylinder", "sphere")), _size, _size, _size,
                          st.floats(1.0, 1e4), st.floats(-100, 100), st.booleans()), min_size=1, max_size=6))
def test_valid_designs_calculate_finite_results_or_name_the_problem(parts):
    comps = []
    for i, (shape, a, b, c, rho, z, flooded) in enumerate(parts):
        size = {"box": (a, b, c), "cylinder": (a, b), "sphere": (a,)}[shape]
        comps.append(rd.Component(f"p{i}", shape, size, density=rho, position=(0.0, 0.0, z), flooded=flooded))
    design = rd.Design("generated", tuple(comps), thrusters={"T": np.eye(6).tolist(), "max_force": 100.0})
    t0 = time.perf_counter()
    try:
        res = rd.calculate(design)
        for arr in (res.mass.inertia, res.M_A, res.D_quad, res.D_lin, res.hydro.cb):
            assert np.all(np.isfinite(arr))
        rda.vehicles.loads(rd.vehicle_toml(design, res))
    except RDAError as exc:
        assert str(exc).split(":")[0], str(exc)
    finally:
        assert time.perf_counter() - t0 < 2.0


def test_checks_refuse_numpy_bool_and_accept_numpy_numbers():
    with pytest.raises(DesignError):
        _checks.number("x", np.bool_(True))
    assert _checks.number("x", np.float32(1.5)) == 1.5
    assert _checks.number("x", np.int64(3)) == 3.0
