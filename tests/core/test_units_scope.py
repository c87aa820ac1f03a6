"""Units exact to their definitions; scope: body <-> earth transforms, six-DOF comparison, CSV runs."""

import math
from fractions import Fraction
from functools import cache

import numpy as np
import pytest

import rda_core as rda

U = rda.units


# ---------------------------------------------------------------------- units
@pytest.mark.parametrize("value, a, b, expected", [
    (3.0, "knot", "m/s", 3 * 1852 / 3600),
    (1852.0, "m/s", "knot", 3600.0),
    (10.0, "ft", "m", 3.048),
    (1.0, "m", "ft", float(Fraction(1) / Fraction("0.3048"))),
    (90.0, "deg", "rad", math.pi / 2),
    (math.pi, "rad", "deg", 180.0),
    (60.0, "rpm", "rad/s", 2 * math.pi),
    (1.0, "Hz", "rad/s", 2 * math.pi),
    (120.0, "rpm", "Hz", 2.0),
    (1.0, "bar", "Pa", 1e5),
    (2.5, "kN", "N", 2500.0),
    (1.0, "kgf", "N", 9.80665),
    (1.0, "lbf", "N", 4.4482216152605),
    (1.0, "psi", "Pa", float(Fraction("4.4482216152605") / Fraction("0.0254") ** 2)),
    (1.0, "atm", "bar", 1.01325),
    (1.0, "hp", "W", float(550 * Fraction("0.3048") * Fraction("4.4482216152605"))),
])
def test_conversions_exact(value, a, b, expected):
    assert U.convert(value, a, b) == expected


def test_depth_pressure_rho_g_h():
    assert U.convert(10.0, "m", "Pa", rho=1000.0) == 10.0 * 1000.0 * 9.80665
    assert U.convert(10.0, "m", "bar") == float(Fraction(10) * 1025 * Fraction("9.80665") / 10 ** 5)
    assert U.convert(U.convert(123.4, "m", "bar", rho=1030, g=9.81), "bar", "m", rho=1030, g=9.81) == \
        pytest.approx(123.4, rel=1e-15)
    with pytest.raises(rda.ConfigurationError, match="rho"):
        U.convert(1.0, "m", "bar", rho=-1)
    with pytest.raises(rda.ConfigurationError, match="depth"):
        U.convert(1.0, "m", "ft", rho=1000)


def test_arrays_and_aliases():
    v = np.array([0.0, 1.0, 2.5])
    np.testing.assert_allclose(U.convert(v, "kn", "m/s"), v * 1852 / 3600, rtol=1e-15)
    assert U.convert(1.0, "kts", "knot") == 1.0
    assert U.dimension("rpm") == "angular speed"


@pytest.mark.parametrize("a, b, match", [
    ("furlong", "m", "unknown unit 'furlong'"),
    ("m", "parsec", "unknown unit 'parsec'"),
    ("knot", "bar", "cannot convert 'knot' \\(speed\\) to 'bar' \\(pressure\\)"),
    ("N", "kg", "cannot convert 'N' \\(force\\) to 'kg' \\(mass\\)"),
])
def test_unknown_and_incompatible_units_named(a, b, match):
    with pytest.raises(rda.ConfigurationError, match=match):
        U.convert(1.0, a, b)


# ---------------------------------------------------------------------- body <-> earth
@cache
def _runs():
    rov = rda.vehicles.load("rrc_rov2")
    a = rda.simulate(rov, 60.0, controller=rda.control.PID.paper(), setpoint=[0.5, 0, 1, 0, 0, 0.8])
    b = rda.simulate(rov, 60.0, controller=rda.control.NonlinearPID.default_for(rov), setpoint=[0.5, 0, 1, 0, 0, 0.8])
    return a, b


def test_round_trips_random_attitudes():
    rng = np.random.default_rng(7)
    eta = np.column_stack([rng.normal(size=(500, 3)), rng.uniform(-1.4, 1.4, (500, 2)), rng.uniform(-4, 4, 500)])
    nu = rng.normal(size=(500, 6))
    S = rda.scope
    back = S.velocities_to_body(eta, S.velocities_to_earth(eta, nu))
    np.testing.assert_allclose(back, nu, rtol=0, atol=1e-12 * 20)
    tau = rng.normal(scale=100.0, size=(500, 6))
    np.testing.assert_allclose(S.forces_to_body(eta, S.forces_to_earth(eta, tau)), tau, rtol=0, atol=1e-12 * 100)
    # against rda.kinematics.J on one sample
    k = 17
    np.testing.assert_allclose(S.velocities_to_earth(eta[k:k + 1], nu[k:k + 1])[0], rda.kinematics.J(eta[k]) @ nu[k],
                               atol=1e-14)


def test_transforms_of_a_run():
    res, _ = _runs()
    S = rda.scope
    ed = S.velocities_to_earth(res)
    np.testing.assert_allclose(S.velocities_to_body(res.eta, ed), res.nu, rtol=0, atol=1e-12)
    # the NED rates are the time derivatives of the run's eta (finite differences, solver accuracy)
    deta = np.gradient(res.eta, res.t, axis=0)
    assert np.max(np.abs(deta[5:-5, [0, 2, 5]] - ed[5:-5, [0, 2, 5]])) < 5e-3
    f = S.forces_to_earth(res)
    np.testing.assert_allclose(S.forces_to_body(res.eta, f), res.tau, rtol=0, atol=1e-12 * np.abs(res.tau).max())
    np.testing.assert_allclose(np.linalg.norm(f[:, :3], axis=1), np.linalg.norm(res.tau[:, :3], axis=1), rtol=1e-13)


# ---------------------------------------------------------------------- six-DOF comparison
def test_compare_results_and_csv(tmp_path):
    a, b = _runs()
    path = tmp_path / "b.csv"
    b.to_csv(path)
    cmp = rda.scope.compare([a, b, str(path)], dofs=("x", "z", "psi"), labels=["PID", "NPID", "NPID csv"])
    assert cmp.t[0] == 0.0 and cmp.t[-1] == 60.0 and len(cmp.t) == len(a.t)
    np.testing.assert_array_equal(cmp.values["z"][2], cmp.values["z"][1])          # CSV floats round-trip exactly
    np.testing.assert_allclose(cmp.differences["z"][1], b["z"] - a["z"], atol=1e-15)
    assert cmp.difference_metrics[0]["x"]["max"] == 0.0
    from rda_core.control.metrics import step_metrics
    mz = step_metrics(a.t, a["z"], a["z_d"])
    assert cmp.metrics[0]["z"]["overshoot"] == pytest.approx(mz["overshoot"], rel=1e-12)
    assert cmp.metrics[2]["psi"] == cmp.metrics[1]["psi"]
    assert "NPID csv" in cmp.table() and cmp.to_csv().startswith("t [s],x PID [m]")


def test_compare_wraps_angle_differences():
    runs = [rda.scope.Run(["t", "psi"], ["s", "rad"], np.column_stack([[0, 1, 2], [3.1, 3.1, 3.1]])),
            rda.scope.Run(["t", "psi"], ["s", "rad"], np.column_stack([[0, 1, 2], [-3.1, -3.1, -3.1]]))]
    cmp = rda.scope.compare(runs, dofs=("psi",))
    np.testing.assert_allclose(cmp.differences["psi"][1], 2 * math.pi - 6.2, atol=1e-12)


def test_signal_in_other_units_and_bad_runs():
    a, _ = _runs()
    t, v, unit = rda.scope.signal(a, "u", "knot")
    assert unit == "knot"
    np.testing.assert_allclose(v, a["u"] * 3600 / 1852, rtol=1e-15)
    with pytest.raises(rda.ConfigurationError, match="cannot convert 'm/s'"):
        rda.scope.signal(a, "u", "bar")
    with pytest.raises(rda.ConfigurationError, match="cannot read run"):
        rda.scope.compare(["/nonexistent/run.csv"])
    with pytest.raises(rda.ConfigurationError, match="not 'name \\[unit\\]'"):
        rda.scope.load_csv("t,x\n0,1\n1,2\n")
