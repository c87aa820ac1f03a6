"""From a design to a vehicle file that loads and simulates; the [design] table round-trips."""

import tomllib

import numpy as np
import pytest
import tomli_w

import rda_core as rda
from rda_core.design import Component, build_vehicle, calculate, design_from_dict, rrc_rov2_design, vehicle_toml
from rda_core.errors import DesignError


@pytest.fixture(scope="module")
def design():
    return rrc_rov2_design()


def test_vehicle_file_loads_with_the_derived_values(design):
    res = calculate(design)
    rov = rda.vehicles.loads(tomli_w.dumps(build_vehicle(design, res)))
    p = rov.params
    assert p.mass == pytest.approx(res.mass.mass)
    np.testing.assert_allclose(p.I_g, res.mass.inertia, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(p.r_G, res.mass.cg, atol=1e-12)
    np.testing.assert_allclose(p.r_B, res.hydro.cb, atol=1e-12)
    assert p.W == pytest.approx(p.B)
    np.testing.assert_allclose(p.M_A, res.M_A, atol=1e-12)
    np.testing.assert_allclose(p.D_quad, res.D_quad)
    np.testing.assert_allclose(np.diag(p.D_lin), res.D_lin)
    assert p.rho == 1024.0


def test_generated_vehicle_simulates(design):
    rov = rda.vehicles.loads(vehicle_toml(design))
    result = rda.simulate(rov, 2.0)
    assert np.all(np.isfinite(result.x)) and abs(result["z"][-1]) < 0.05     # neutral: stays put


def test_design_table_round_trips(design):
    data = tomllib.loads(vehicle_toml(design))
    again = design_from_dict(data["design"], name=data["name"], thrusters=data["thrusters"])
    assert again.components == design.components
    np.testing.assert_allclose(calculate(again).M_A, calculate(design).M_A)
    assert again.damping_method == "scaled" and again.scale_lengths == design.scale_lengths


def test_toolbox_diagonal_rule_writes_diagonal_keys(design):
    data = build_vehicle(design.replace(added_mass_rule="toolbox"))
    assert data["added_mass"]["Y_vdot"] == pytest.approx(-107.53, abs=0.01)
    assert "matrix" not in data["added_mass"]


def test_missing_thrusters_or_buoyancy_is_an_error(design):
    with pytest.raises(DesignError, match="thrusters"):
        build_vehicle(design.replace(thrusters=None))
    flooded = design.replace(components=(Component("frame", "box", (1, 1, 1), mass=10.0, flooded=True),),
                             damping_method="strips")
    with pytest.raises(DesignError, match="volume"):
        build_vehicle(flooded)
