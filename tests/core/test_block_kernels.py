"""The two evaluators of the matrix-vehicle and thruster laws agree, and the plant's do too.

For the matrix vehicle (RRC ROV II and BlueROV2 Heavy, with currents), the
uncertain matrix vehicle of the robustness analysis, first-order and
thrust-curve thrusters: the single-state law (a disk-cached entry point of the
one definition) and the batched evaluator :func:`rda_core.jit.block_batch`
agree to 1e-12 relative on random states, inputs and perturbed parameter
sets, for N = 1 and N = 1000 (per-row or broadcast parameters).  The same for
whole plants: ``Plant.kernel`` against ``Plant.batch_kernel``.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core import jit, robustness
from rda_core.batch_simulation import UncertainVehicle

SETTINGS = settings(max_examples=30, deadline=None)
TOL = 1e-12


def _close(a, b):
    scale = np.maximum(np.abs(a), np.abs(b))
    return np.all(np.abs(a - b) <= TOL * np.maximum(scale, 1e-300) + 1e-300)


def _check(law, X, U, XV, P, n_x, n_y):
    """Batched evaluation of all rows against the single-state law row by row."""
    n = X.shape[0]
    DX, Y = np.empty((n, n_x)), np.empty((n, n_y))
    jit.block_batch(law)(0.0, X, U, XV, P, DX, Y)
    single = jit.law_function(law)
    for k in range(n):
        dx, y = np.empty(n_x), np.empty(n_y)
        p = P[k] if P.shape[0] > 1 else P[0]
        single(0.0, X[k], U[k], XV[k], p, dx, y)
        assert _close(dx, DX[k]), (k, dx, DX[k])
        assert _close(y, Y[k]), (k, y, Y[k])


def _vehicle_rows(rng, n, n_in):
    X = rng.normal(size=(n, 12)) * 0.5
    X[:, 9:12] = rng.uniform(-1.3, 1.3, (n, 3))
    U = rng.normal(size=(n, n_in + 6)) * 40
    return X, U


@pytest.fixture(scope="module")
def vehicles():
    return {name: rda.vehicles.load(name) for name in ("rrc_rov2", "bluerov2_heavy")}


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([1, 1000]), per_row=st.booleans(),
       name=st.sampled_from(["rrc_rov2", "bluerov2_heavy"]), speed=st.floats(0, 1.5))
def test_matrix_vehicle_single_and_batched_agree(vehicles, seed, n, per_row, name, speed):
    rng = np.random.default_rng(seed)
    veh = vehicles[name]
    X, U = _vehicle_rows(rng, n, veh.n_thrusters)
    p = np.array(veh.parameters(rda.Current(speed, rng.uniform(-3, 3), rng.uniform(-0.1, 0.1))))
    if per_row:
        P = np.tile(p, (n, 1))
        P[:, :150] *= 1 + 0.1 * rng.uniform(-1, 1, (n, 150))   # masses, damping, W and B perturbed
    else:
        P = p[None]
    _check(veh.law, X, U, X, P, 12, 6)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([1, 1000]))
def test_uncertain_vehicle_single_and_batched_agree(vehicles, seed, n):
    rng = np.random.default_rng(seed)
    veh = vehicles["rrc_rov2"]
    samples = robustness.sample(veh, n, {"M": 0.2, "D": 0.3, "g": 0.1, "C": (0.01, 0.5)}, seed=seed % 1000)
    P = samples.parameters(rng.normal(size=6))
    X, U = _vehicle_rows(rng, n, veh.n_thrusters)
    _check(UncertainVehicle.law, X, U, X, P, 12, 6)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([1, 1000]))
def test_thrusters_single_and_batched_agree(vehicles, seed, n):
    rng = np.random.default_rng(seed)
    for veh in vehicles.values():
        act = veh.default_actuators()
        m, nx = len(act.input_names), len(act.state_names)
        X = rng.normal(size=(n, nx)) * 20
        U = rng.normal(size=(n, m)) * act.input_limits[:, 1]
        XV = rng.normal(size=(n, 12))
        _check(act.law, X, U, XV, np.array(act.parameters())[None], nx, m)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.sampled_from([1, 1000]))
def test_plant_single_and_batched_kernels_agree(vehicles, seed, n):
    rng = np.random.default_rng(seed)
    veh = vehicles["rrc_rov2"]
    plant = rda.build_plant(veh, controller=rda.control.NonlinearPID.default_for(veh))
    X = np.tile(plant.default_state(), (n, 1)) + rng.normal(size=(n, len(plant.state_names))) * 0.2
    R = rng.normal(size=(n, 6))
    DX = plant.batch_kernel()(0.0, X, R)
    f = plant.kernel()
    for k in range(n):
        assert _close(f(0.0, X[k], R[k]), DX[k])


def _restoring(W, B, r_G, r_B, eta):
    """g(eta) written independently from Fossen (2021, eq. 4.6): forces of W at r_G and B at r_B."""
    from rda_core.kinematics import Rzyx
    R = Rzyx(eta[3], eta[4], eta[5])
    f_W = R.T @ np.array([0, 0, W])           # weight, down in NED, in body axes
    f_B = R.T @ np.array([0, 0, -B])          # buoyancy, up
    return -np.concatenate([f_W + f_B, np.cross(r_G, f_W) + np.cross(r_B, f_B)])


def test_batch_of_vehicles_is_the_law(vehicles):
    """VehicleBatch.nu_dot (batched) equals each vehicle's own nu_dot (single) for perturbed copies."""
    veh = vehicles["rrc_rov2"]
    batch = rda.vehicles.VehicleBatch.perturbed(veh, 50, seed=3)
    rng = np.random.default_rng(4)
    eta, nu, tau = rng.normal(size=(50, 6)), rng.normal(size=(50, 6)), rng.normal(size=(50, 6)) * 30
    got = batch.nu_dot(eta, nu, tau)
    for k in range(50):
        M, Dl, Dq = batch.M[k], batch.D_lin[k], batch.D_quad[k]
        C = rda.vehicles.matrix.coriolis_matrix(M, nu[k])
        g = _restoring(batch.W[k], batch.B[k], batch.r_G[k], batch.r_B[k], eta[k])
        ref = np.linalg.solve(M, tau[k] - C @ nu[k] - Dl @ nu[k] - Dq * np.abs(nu[k]) * nu[k] - g)
        np.testing.assert_allclose(got[k], ref, rtol=1e-9, atol=1e-12)
