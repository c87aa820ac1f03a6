"""The paper's PID example against an independent, plainly written computation.

The reference right-hand side below is written from the paper's numbers and
the paper's PID (section 3.5, as RDA defines it) with numpy matrices only (no rda_core code): eq. (1) with
diagonal M_A, C from the skew-symmetric parametrisation of M, diagonal linear +
quadratic damping, eq. (11) restoring, eq. (2) thrusters behind the lag
0.97/(0.02 s + 1), and the PID with derivative on the measurement and
pseudo-inverse allocation.  It is integrated with DOP853 at rtol 1e-10.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rda_core as rda

SETPOINT = [0.5, 0, 1, 0, 0, 0]
KP, KI, KD = [11, 11, 9, 1], [2, 4, 1, 2], [1, 1, 2, 1]


def _skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _reference_rhs():
    m = 113.2
    I = np.array([[6.1, 0.00016, 0.185], [0.00016, 5.98, -0.0006], [0.185, -0.0006, 9.59]])
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[3:, 3:] = I
    M += np.diag([0.6, 107, 107, 0.0023, 6.23, 6.23])
    Minv = np.linalg.inv(M)
    Dl = np.array([252.98, 1029.51, 1029.51, 97.78, 142.22, 71.11])
    Dq = np.array([423, 747, 735, 99, 126, 62])
    W = B = 1110.5
    zB = -0.048
    a, b, g, d, e = 0.017, math.pi / 4, 0.31, 0.293, 0.016
    T = np.array([[1, 1, 0, 0], [0, 0, math.sin(b), -math.sin(b)], [0, 0, math.cos(b), math.cos(b)],
                  [0, 0, -d, d], [-e, -e, -a * math.cos(b), -a * math.cos(b)],
                  [g, -g, a * math.sin(b), -a * math.sin(b)]])
    Tp = np.linalg.pinv(T)
    eta_d = np.array(SETPOINT, dtype=float)

    def J(eta):
        ph, th, ps = eta[3:]
        c, s = np.cos, np.sin
        R = np.array([[c(ps) * c(th), -s(ps) * c(ph) + c(ps) * s(th) * s(ph), s(ps) * s(ph) + c(ps) * c(ph) * s(th)],
                      [s(ps) * c(th), c(ps) * c(ph) + s(ph) * s(th) * s(ps), -c(ps) * s(ph) + s(th) * s(ps) * c(ph)],
                      [-s(th), c(th) * s(ph), c(th) * c(ph)]])
        Tt = np.array([[1, s(ph) * np.tan(th), c(ph) * np.tan(th)], [0, c(ph), -s(ph)],
                       [0, s(ph) / c(th), c(ph) / c(th)]])
        return R, Tt

    def rhs(t, x):
        nu, eta, F, xi = x[:6], x[6:12], x[12:16], x[16:20]
        R, Tt = J(eta)
        eta_dot = np.concatenate([R @ nu[:3], Tt @ nu[3:]])
        sel = [0, 1, 2, 5]
        err = eta_d[sel] - eta[sel]
        err[3] = (err[3] + math.pi) % (2 * math.pi) - math.pi
        f = np.array(KP) * err + np.array(KI) * xi - np.array(KD) * eta_dot[sel]
        tau_d = np.concatenate([R.T @ f[:3], [0, 0, f[3]]])
        cmd = Tp @ tau_d
        F_dot = (0.97 * cmd - F) / 0.02
        p1 = M[:3] @ nu
        p2 = M[3:] @ nu
        C = np.zeros((6, 6))
        C[:3, 3:] = -_skew(p1)
        C[3:, :3] = -_skew(p1)
        C[3:, 3:] = -_skew(p2)
        D = np.diag(Dl + Dq * np.abs(nu))
        ph, th = eta[3], eta[4]
        gv = np.array([0, 0, 0, -zB * B * np.cos(th) * np.sin(ph), -zB * B * np.sin(th), 0.0]) + \
            (W - B) * np.array([np.sin(th), -np.cos(th) * np.sin(ph), -np.cos(th) * np.cos(ph), 0, 0, 0])
        nu_dot = Minv @ (T @ F - C @ nu - D @ nu - gv)
        return np.concatenate([nu_dot, eta_dot, F_dot, err])
    return rhs


@pytest.fixture(scope="module")
def reference():
    t = np.linspace(0, 100, 1001)
    sol = solve_ivp(_reference_rhs(), (0, 100), np.zeros(20), method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t)
    return {n: sol.y[i] for i, n in ((6, "x"), (8, "z"))}


def _paper_run(**kw):
    rov = rda.vehicles.load("rrc_rov2")
    pid = rda.control.PID(Kp=KP, Ki=KI, Kd=KD, dofs=("x", "y", "z", "psi"))
    return rda.simulate(rov, t_final=kw.pop("t_final", 100.0), controller=pid, setpoint=SETPOINT, **kw)


@pytest.mark.parametrize("method", [rda.DEFAULT_METHOD, "RK45"])
def test_paper_example_matches_independent_reference(reference, method):
    res = _paper_run(method=method, rtol=1e-3)
    for name in ("x", "z"):
        ref = reference[name]
        assert res[name][-1] == pytest.approx(ref[-1], rel=0.01)
        assert res[name].max() == pytest.approx(ref.max(), rel=0.01)
    # what the response shows (README): heave overshoots by about two thirds and has not settled
    assert 1.6 < reference["z"].max() < 1.75
    assert abs(reference["z"][-1] - 1.0) > 0.3


def test_paper_example_settles_by_1500_s():
    res = _paper_run(t_final=1500.0)
    assert abs(res["x"][-1] - 0.5) < 0.01
    assert abs(res["z"][-1] - 1.0) < 0.01
    for name in ("y", "phi", "theta", "psi"):
        assert np.abs(res[name]).max() < 0.05


def test_paper_example_is_bit_identical_across_runs():
    a, b = _paper_run(), _paper_run()
    assert np.array_equal(a.x, b.x)
    assert a.to_csv() == b.to_csv()


def test_pid_internals_are_plant_states():
    res = _paper_run()
    assert res.state_names[-4:] == ("xi_x", "xi_y", "xi_z", "xi_psi")
    # xi' = e: the integral of the z error from the trajectory itself
    err = 1.0 - res["z"]
    integral = np.concatenate([[0], np.cumsum(0.5 * (err[1:] + err[:-1]) * np.diff(res.t))])
    np.testing.assert_allclose(res["xi_z"], integral, atol=2e-3)
    # commands are recomputed from accepted states: at t = 0 only the proportional term acts
    rov = res.plant.vehicle
    expected = np.linalg.pinv(rov.T) @ np.array([11 * 0.5, 0, 9 * 1.0, 0, 0, 0])
    np.testing.assert_allclose(res.commands[0], expected, rtol=1e-12)
    assert np.abs(res.commands).max() < 80  # the paper's example never saturates the 80 N thrusters
