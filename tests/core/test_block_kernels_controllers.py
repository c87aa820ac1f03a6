"""Controller laws written once (rda_core.laws): single-state law == batched evaluator; validated,
immutable controllers (GAINS, with_gains, applies_to)."""

from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core import jit
from rda_core.control import CONTROLLERS, Allocation

ALL = dict(CONTROLLERS, Allocation=Allocation)
CASES = [(name, veh) for name in ALL for veh in ("rrc_rov2", "bluerov2_heavy")] + [("LQR", "dsrv")]


@cache
def _vehicle(name):
    return rda.vehicles.load(name)


@cache
def _bound(name, vehicle_name):
    veh = _vehicle(vehicle_name)
    ok, why = ALL[name].applies_to(veh)
    assert ok, why
    ctl = ALL[name].default_for(veh)
    acts = veh.default_actuators()
    return ctl.bind(veh, acts)


def _random_inputs(rng, bound, n_vehicle, n):
    nc, n_sp = len(bound.state_names), len(bound.setpoint_names)
    X = rng.normal(size=(n, nc))
    XV = rng.normal(size=(n, n_vehicle)) * 0.5
    U = rng.normal(size=(n, n_sp))
    if n_vehicle == 12:
        XV[:, 6:9] *= 4.0                                     # positions [m]
        XV[:, 9:11] = rng.uniform(-1.2, 1.2, size=(n, 2))     # roll, pitch away from +-90 deg
        XV[:, 11] = rng.uniform(-np.pi, np.pi, n)
    if n_sp == 6:
        U[:, :3] *= 3.0
        U[:, 3:] = rng.uniform(-np.pi, np.pi, size=(n, 3))
    else:
        U *= 50.0                                             # force demands [N, N m]
    return X, U, XV


@pytest.mark.parametrize("n", [1, 1000])
@pytest.mark.parametrize("name,vehicle", CASES)
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_single_law_matches_batched_evaluator(name, vehicle, n, seed):
    bound = _bound(name, vehicle)
    law, batch = jit.law_function(bound.law), jit.block_batch(bound.law)
    nv = len(_vehicle(vehicle).state_names)
    X, U, XV = _random_inputs(np.random.default_rng(seed), bound, nv, n)
    p = bound.parameters()
    nc, ny = len(bound.state_names), len(bound.output_names)
    DX, Y = np.full((n, nc), np.nan), np.full((n, ny), np.nan)
    batch(0.0, X, U, XV, p[None], DX, Y)
    DX1, Y1 = np.full((n, nc), np.nan), np.full((n, ny), np.nan)
    for k in range(n):
        law(0.0, X[k], U[k], XV[k], p, DX1[k], Y1[k])
    assert np.all(np.isfinite(Y1)) and np.all(np.isfinite(DX1))
    np.testing.assert_allclose(DX, DX1, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(DX1).max(initial=0)))
    np.testing.assert_allclose(Y, Y1, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(Y1).max(initial=0)))


def test_rows_of_one_broadcast():
    """A single set point and parameter row serve every sample."""
    bound = _bound("SlidingMode", "rrc_rov2")
    batch = jit.block_batch(bound.law)
    rng = np.random.default_rng(0)
    X, U, XV = _random_inputs(rng, bound, 12, 50)
    ny = len(bound.output_names)
    Y, Yb = np.empty((50, ny)), np.empty((50, ny))
    batch(0.0, X, U[:1], XV, bound.parameters()[None], np.empty((50, 0)), Y)
    batch(0.0, X, np.repeat(U[:1], 50, 0), XV, np.repeat(bound.parameters()[None], 50, 0), np.empty((50, 0)), Yb)
    assert np.array_equal(Y, Yb)


# ---------------------------------------------------------------------- validation, immutability
def _gain_cases():
    rov = _vehicle("rrc_rov2")
    for name in ("PID", "NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading"):
        ctl = CONTROLLERS[name].default_for(rov)
        for g in CONTROLLERS[name].GAINS:
            yield pytest.param(ctl, g.name, id=f"{name}.{g.name}")


@pytest.mark.parametrize("ctl,gain", list(_gain_cases()))
def test_bad_gains_raise_naming_the_gain(ctl, gain):
    good = np.atleast_1d(np.asarray(getattr(ctl, gain), dtype=float))
    good = np.where(np.isfinite(good), good, 1.0)
    args = ctl.arguments
    for bad in (np.append(good, 1.0), -good - 1.0, np.where(np.arange(good.size) == 0, np.nan, good)):
        with pytest.raises(rda.ConfigurationError, match=gain):
            type(ctl)(**{**args, gain: bad})
        with pytest.raises(rda.ConfigurationError, match=gain):
            ctl.with_gains(**{gain: bad})


def test_lqr_gain_validated():
    ctl = CONTROLLERS["LQR"].default_for(_vehicle("rrc_rov2"))
    K = np.array(ctl.K)
    for bad in (K[:, :-1], np.where(np.eye(*K.shape, dtype=bool), np.nan, K)):
        with pytest.raises(rda.ConfigurationError, match="LQR.K"):
            rda.control.LQR(bad, ctl.design)
    with pytest.raises(rda.ConfigurationError, match="aw_time"):
        rda.control.LQR(K, ctl.design, aw_time=-1.0)


@pytest.mark.parametrize("name", ["PID", "NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading"])
def test_with_gains_returns_a_new_validated_controller(name):
    rov = _vehicle("rrc_rov2")
    ctl = CONTROLLERS[name].default_for(rov)
    gain = CONTROLLERS[name].GAINS[0].name
    before = np.array(getattr(ctl, gain), dtype=float)
    new = ctl.with_gains(**{gain: before * 2.0})
    assert type(new) is type(ctl) and new is not ctl
    np.testing.assert_array_equal(getattr(ctl, gain), before)            # the original is unchanged
    np.testing.assert_array_equal(getattr(new, gain), before * 2.0)
    assert getattr(new, "model", None) is getattr(ctl, "model", None)    # the design model is kept
    with pytest.raises(AttributeError, match="immutable"):
        setattr(ctl, gain, before * 3.0)
    arr = getattr(ctl, gain)
    if isinstance(arr, np.ndarray):
        with pytest.raises(ValueError):
            arr[0] = 0.0                                                 # read-only arrays
    with pytest.raises(rda.ConfigurationError, match="no gain"):
        ctl.with_gains(bogus=1.0)
    # the new gains reach the law's parameters
    assert not np.array_equal(ctl.bind(rov, rov.default_actuators()).parameters(),
                              new.bind(rov, rov.default_actuators()).parameters())


def test_gains_declared_with_units_and_bounds():
    for cls in CONTROLLERS.values():
        for g in cls.GAINS:
            assert len(g.unit) == 2 and all(isinstance(u, str) and u for u in g.unit)
            assert 0 <= g.lower < g.upper
    assert rda.control.PID.GAINS[0].unit_for("psi") == "N m/rad"


def test_applies_to():
    rov, blue, dsrv = (_vehicle(n) for n in ("rrc_rov2", "bluerov2_heavy", "dsrv"))
    for name, cls in ALL.items():
        assert cls.applies_to(rov) == (True, ""), name
        assert cls.applies_to(blue) == (True, ""), name
        ok, why = cls.applies_to(dsrv)
        assert ok == (name == "LQR"), name
        if not ok:
            assert why and ("LQR" in why or "thruster matrix" in why)


def test_paper_gains_defined_once():
    pid = rda.control.PID.paper()
    for k, v in rda.control.PAPER_GAINS.items():
        np.testing.assert_array_equal(getattr(pid, k), v)


def test_bounded_allocation_matches_scipy_bvls():
    """The cascade's active-set bounded least squares reaches scipy's optimum (weighted residual)."""
    from scipy.optimize import lsq_linear

    from rda_core.laws.cascade import box_qp
    veh = _vehicle("bluerov2_heavy")
    bound = CONTROLLERS["CascadeHeading"].default_for(veh).bind(veh, veh.default_actuators())
    alloc = rda.control._base.SaturatingAllocation(veh, veh.default_actuators())
    lo, hi = alloc.cmap.f_min, alloc.cmap.f_max
    act = veh.actuated_dofs
    rows = [rda.names.NU_NAMES.index(d) for d in act]
    auth = alloc.dof_authority()[rows]
    W = np.array([(10.0 if d in ("p", "q") else 1.0) for d in act]) / auth
    A = np.asarray(veh.T)[rows] * W[:, None]
    H = A.T @ A
    H = H + 1e-10 * np.trace(H) / H.shape[0] * np.eye(H.shape[0])
    rng = np.random.default_rng(1)
    for _ in range(50):
        b = W * rng.normal(size=len(rows)) * auth * rng.uniform(0.1, 3.0)
        f = np.empty(A.shape[1])
        box_qp(H, A.T @ b, lo, hi, f)
        ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls").x
        assert np.all(f >= lo - 1e-9) and np.all(f <= hi + 1e-9)
        r, r_ref = np.linalg.norm(A @ f - b), np.linalg.norm(A @ ref - b)
        assert r <= r_ref + 1e-6 * max(1.0, np.linalg.norm(b))
    assert bound.law == "rda_core.laws.cascade:cascade"
