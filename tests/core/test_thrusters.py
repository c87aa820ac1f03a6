"""Thrust allocation and the first-order thruster block."""

import numpy as np
import pytest

import rda_core as rda
from rda_core.thrusters import Allocator, FirstOrderThrusters


def test_pinv_allocation_is_least_squares(rov):
    alloc = Allocator(rov.T, "pinv")
    tau_d = np.array([30.0, -10.0, 20.0, 0.0, 0.0, 5.0])
    f = alloc(tau_d)
    # normal equations of min |T f - tau_d|: T' (T f - tau_d) = 0
    np.testing.assert_allclose(rov.T.T @ (rov.T @ f - tau_d), 0, atol=1e-10)
    np.testing.assert_allclose(alloc.matrix, np.linalg.pinv(rov.T))


def test_actuated_allocation_is_exact_on_actuated_rows(rov):
    alloc = Allocator(rov.T, "actuated", dofs=rov.actuated_dofs)
    tau_d = np.array([30.0, -10.0, 20.0, 3.0, -2.0, 5.0])
    f = alloc(tau_d)
    idx = [0, 1, 2, 5]
    np.testing.assert_allclose((rov.T @ f)[idx], tau_d[idx], atol=1e-10)
    # pinv trades the actuated rows against the unactuated roll/pitch residual
    f_p = Allocator(rov.T, "pinv")(tau_d)
    assert np.abs((rov.T @ f_p)[idx] - tau_d[idx]).max() > 1e-3


def test_weighted_allocation_overactuated_minimum_effort():
    rng = np.random.default_rng(2)
    T = rng.normal(size=(6, 8))
    w = np.array([1, 1, 1, 1, 4, 4, 4, 4.0])
    alloc = Allocator(T, "weighted", weights=w)
    tau = rng.normal(size=6)
    f = alloc(tau)
    np.testing.assert_allclose(T @ f, tau, atol=1e-10)
    # any other exact solution f + n (n in the null space of T) costs more: f' W f minimal
    null = np.linalg.svd(T)[2][6:].T
    for k in range(null.shape[1]):
        g = f + 0.1 * null[:, k]
        assert g @ np.diag(w) @ g > f @ np.diag(w) @ f


def test_weighted_allocation_underactuated_dof_weights(rov):
    q = np.array([1, 1, 1, 0, 0, 1.0])  # ignore roll and pitch residuals
    f = Allocator(rov.T, "weighted", weights=q)(np.array([30.0, -10.0, 20.0, 3.0, -2.0, 5.0]))
    np.testing.assert_allclose((rov.T @ f)[[0, 1, 2, 5]], [30.0, -10.0, 20.0, 5.0], atol=1e-10)


def test_bounded_allocation_respects_limits(rov):
    limits = np.array([[-80.0, 80.0]] * 4)
    f = Allocator(rov.T, "bounded", limits=limits)(np.array([500.0, 0, 0, 0, 0, 0]))
    assert np.all(np.abs(f) <= 80.0 + 1e-9)
    assert f[0] == pytest.approx(80.0) and f[1] == pytest.approx(80.0)


def test_allocation_errors(rov):
    with pytest.raises(rda.ConfigurationError, match="unknown allocation"):
        Allocator(rov.T, "magic")
    with pytest.raises(rda.ConfigurationError, match="6 x n"):
        Allocator(np.ones((3, 4)))
    with pytest.raises(rda.ConfigurationError, match="rank deficient"):
        Allocator(rov.T, "actuated", dofs=("u", "v", "w", "p", "r"))


def test_first_order_thruster_step_response():
    th = FirstOrderThrusters(["A"], time_constant=0.02, gain=0.97, limits=[[-10, 10]])
    from rda_core.jit import law_function
    law = law_function(th.law)

    def step(F, c):
        dF, out = np.empty(1), np.empty(1)
        law(0.0, np.array(F, dtype=float), np.array(c, dtype=float), np.zeros(12), th.parameters(), dF, out)
        return dF.tolist(), out.tolist()
    dF, out = step([0.0], [5.0])
    assert dF == [pytest.approx(0.97 * 5.0 / 0.02)] and out == [0.0]
    dF, _ = step([0.0], [50.0])  # saturated command
    assert dF == [pytest.approx(0.97 * 10.0 / 0.02)]
    with pytest.raises(ValueError, match="time_constant"):
        FirstOrderThrusters(["A"], time_constant=0.0, gain=1.0, limits=[[-1, 1]])
