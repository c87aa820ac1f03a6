"""The two evaluators of the coefficient and quaternion vehicle laws agree.

For each law (NPS AUV II, DSRV with and without the stern-plane lag, the
quaternion matrix vehicle): the single-state law and the batched evaluator
:func:`rda_core.jit.block_batch` give the same derivatives and outputs, to
1e-12 relative, on random states, inputs and perturbed parameter sets, for
N = 1 and N = 1000 rows (inputs and parameters either per row or one row
broadcast to all).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core import jit
from rda_core.vehicles.dsrv import DSRV
from rda_core.vehicles.nps_auv import NPSAUV

SETTINGS = settings(max_examples=30, deadline=None)


@pytest.fixture(scope="module")
def nps():
    return NPSAUV()


@pytest.fixture(scope="module")
def quat():
    return rda.vehicles.QuaternionVehicle(rda.vehicles.load("rrc_rov2"), gain=7.5)


def _nps_rows(rng, n, scale):
    X = rng.normal(size=(n, 17)) * 0.3 * scale
    X[:, 0] += rng.uniform(-0.5, 2.5, n)
    X[:, 9:12] = rng.uniform(-1.2, 1.2, (n, 3))
    X[:, 16] = rng.uniform(-1600, 1600, n)
    U = rng.normal(size=(n, 5)) * 0.4 * scale
    U[:, 4] = rng.uniform(-2000, 2000, n)
    return X, U


def _dsrv_rows(nx):
    def rows(rng, n, scale):
        X = rng.normal(size=(n, nx)) * scale
        X[:, 4] = rng.uniform(-1.2, 1.2, n)
        return X, rng.normal(size=(n, 1)) * 0.6 * scale
    return rows


def _quat_rows(n_thrusters):
    def rows(rng, n, scale):
        X = rng.normal(size=(n, 13)) * scale
        X[:, 9:13] = rng.normal(size=(n, 4))
        U = rng.normal(size=(n, n_thrusters + 6)) * 30 * scale
        return X, U
    return rows


def _check(law, p0, rows, seed, scale, n, broadcast, fixed=(), ny=6):
    """Compare batch(t, X, U, X, P, DX, Y) with the law row by row."""
    rng = np.random.default_rng(seed)
    X, U = rows(rng, n, scale)
    n_p = 1 if broadcast else n
    P = np.tile(np.asarray(p0, dtype=float), (n_p, 1))
    factor = 1.0 + 0.1 * rng.uniform(-1, 1, P.shape)
    factor[:, list(fixed)] = 1.0            # structural entries (counts) are not parameters to perturb
    P *= factor
    if broadcast:
        U = U[:1].copy()
    t = float(rng.uniform(0, 100))
    nx = X.shape[1]
    DX, Y = np.full((n, nx), -7.0), np.full((n, ny), -7.0)
    jit.block_batch(law)(t, X, U, X, P, DX, Y)
    single = jit.law_function(law)
    dx, y = np.empty(nx), np.empty(ny)
    for k in range(n):
        x = X[k].copy()
        single(t, x, U[0 if broadcast else k].copy(), x, P[0 if broadcast else k].copy(), dx, y)
        assert np.all(np.isfinite(dx))
        np.testing.assert_allclose(DX[k], dx, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(Y[k], y, rtol=1e-12, atol=1e-300)


cases = dict(seed=st.integers(0, 2 ** 32 - 1), scale=st.floats(0.01, 3.0),
             n=st.sampled_from((1, 1000)), broadcast=st.booleans())


@SETTINGS
@given(current=st.tuples(st.floats(0.0, 1.5), st.floats(-math.pi, math.pi)), **cases)
def test_nps_auv_batch_matches_law(nps, current, seed, scale, n, broadcast):
    p0 = nps.parameters(rda.Current(*current))
    _check(nps.law, p0, _nps_rows, seed, scale, n, broadcast)


@SETTINGS
@given(lag=st.sampled_from((None, 0.4)), **cases)
def test_dsrv_batch_matches_law(lag, seed, scale, n, broadcast):
    v = DSRV(stern_plane_time_constant=lag)
    _check(v.law, v.parameters(), _dsrv_rows(len(v.state_names)), seed, scale, n, broadcast, ny=0)


@SETTINGS
@given(current=st.tuples(st.floats(0.0, 1.5), st.floats(-math.pi, math.pi)), **cases)
def test_quaternion_vehicle_batch_matches_law(quat, current, seed, scale, n, broadcast):
    from rda_core.laws.vehicle import N_T
    p0 = quat.parameters(rda.Current(*current))
    _check(quat.law, p0, _quat_rows(quat.n_thrusters), seed, scale, n, broadcast, fixed=(N_T,))


# ----------------------------------------------------------------------------- protocol

@pytest.mark.parametrize("make", (NPSAUV, DSRV, lambda: DSRV(stern_plane_time_constant=0.3),
                                  lambda: rda.vehicles.QuaternionVehicle(rda.vehicles.load("rrc_rov2"))))
def test_block_protocol(make):
    v = make()
    p = v.parameters()
    assert isinstance(p, np.ndarray) and p.dtype == np.float64 and p.ndim == 1
    assert len(v.output_names) == len(v.output_units)
    assert isinstance(v.disturbance_port, bool)
    n_in = len(v.input_names) + (6 if v.disturbance_port else 0)
    x = np.asarray(v.default_state(), dtype=float)
    dx, y = np.empty(len(x)), np.empty(len(v.output_names))
    jit.law_function(v.law)(0.0, x, np.zeros(n_in), x, p, dx, y)
    np.testing.assert_array_equal(dx, v.derivative(0.0, x, np.zeros(len(v.input_names))))


def test_nps_forces_are_the_law_output(nps):
    x = nps.default_state()
    x[1:6] = [0.1, -0.05, 0.01, 0.02, -0.03]
    tau = nps.forces(x)
    np.testing.assert_allclose(nps.derivative(0, x, np.zeros(5))[:6], nps.Minv @ tau, rtol=1e-12, atol=1e-15)


def test_nps_singular_attitude_gives_nan(nps):
    x = nps.default_state()
    x[10] = math.pi / 2
    d = nps.derivative(0.0, x, np.zeros(5))
    assert np.all(np.isfinite(d[:6])) and np.isnan(d[9:12]).any()


def test_quaternion_zero_quaternion_is_nan_in_the_law(quat):
    x = quat.default_state()
    x[9] = 0.0
    dx, y = np.empty(13), np.empty(6)
    jit.law_function(quat.law)(0.0, x, np.zeros(quat.n_thrusters + 6), x, quat.parameters(), dx, y)
    assert np.isnan(dx).all()
    with pytest.raises(ValueError):
        quat.derivative(0.0, x, np.zeros(quat.n_thrusters))


def test_dsrv_parameters_reject_current():
    with pytest.raises(rda.ConfigurationError):
        DSRV().parameters(rda.Current(0.5, 0.0))
    assert DSRV().parameters(rda.Current(0.0, 0.0)).shape == (16,)
