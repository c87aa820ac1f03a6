"""Controllability/observability ranks against SLICOT's staircase (slycot.ab01nd) and python-control's
minreal, on hand-made systems with repeated eigenvalues and on every library plant."""

import control as ct
import numpy as np
import pytest
import slycot

import rda_core as rda
from rda_core import analysis as an
from rda_core.analysis.structure import STAIRCASE_TOL, balance


def _plants():
    out = []
    for name in rda.vehicles.available():
        v = rda.vehicles.load(name)
        for kind in an.plant_kinds(v):
            out.append((name, kind))
    return out


PLANTS = _plants()


@pytest.fixture(scope="module")
def linearizations():
    cache = {}
    for name, kind in PLANTS:
        v = rda.vehicles.load(name)
        cache[(name, kind)] = rda.linearize(an.build_analysis_plant(v, kind))
    return cache


def _reference(sys, tol=STAIRCASE_TOL):
    """Ranks straight from slycot.ab01nd on the TB01ID-balanced model, and minreal's order."""
    A, B, C = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C))
    n = A.shape[0]
    _, Ab, Bb, Cb, _ = slycot.tb01id(n, B.shape[1], C.shape[0], 0.0, A.copy(), B.copy(), C.copy(), job="A")
    nc = slycot.ab01nd(n, B.shape[1], Ab.copy(), Bb.copy(), tol=tol)[2]
    no = slycot.ab01nd(n, C.shape[0], Ab.T.copy(), Cb.T.copy(), tol=tol)[2]
    return nc, no, ct.minreal(sys, tol=tol, verbose=False).nstates


def test_the_library_has_the_closed_loop_and_fin_plants():
    kinds = dict.fromkeys(rda.vehicles.available())
    for name in kinds:
        kinds[name] = set(an.plant_kinds(rda.vehicles.load(name)))
    assert "pid" in kinds["rrc_rov2"] and "thrusters" in kinds["bluerov2_heavy"]
    assert kinds["dsrv"] == {"vehicle"} and kinds["nps_auv"] == {"vehicle"}


@pytest.mark.parametrize("name,kind", PLANTS)
def test_ranks_agree_with_ab01nd_and_minreal(linearizations, name, kind):
    lin = linearizations[(name, kind)]
    c, o = an.controllability(lin), an.observability(lin)
    nc, no, nmin = _reference(lin.sys)
    assert (c.rank, o.rank) == (nc, no)
    assert an.minimal_order(lin) == nmin == an.transmission_zeros(lin).minimal_order
    # the decision is not a coin toss: a decade either side gives the same ranks
    assert c.rank_is_robust and o.rank_is_robust
    # every lost state is accounted for by a named mode
    assert sum(m.algebraic for m in c.failing) == c.n - c.rank
    assert sum(m.algebraic for m in o.failing) == o.n - o.rank
    for m in c.failing + o.failing:
        assert m.states and m.combinations and m.pbh_ratio < STAIRCASE_TOL and 1 <= m.geometric <= m.algebraic


def test_known_library_ranks(linearizations):
    # DSRV: only x is uncontrollable (x' does not depend on w, q, theta or the plane at level flight)
    c = an.controllability(linearizations[("dsrv", "vehicle")])
    assert (c.rank, c.n) == (4, 5)
    assert [m.states for m in c.failing] == [("x",)] and abs(c.failing[0].eigenvalue) < 1e-12
    # BlueROV2 Heavy with its 8 thrusters: fully controllable; 2 force combinations of the 8 thrusters
    # (the null space of T) x 3 states of each thruster's dynamics are unobservable from the 6 outputs
    lin = linearizations[("bluerov2_heavy", "thrusters")]
    assert an.controllability(lin).rank == 36
    o = an.observability(lin)
    assert o.rank == 30 and all(s.startswith("F_T") for m in o.failing for s in m.states)
    # RRC ROV II: controllable and observable with and without thrusters, and in closed loop
    for kind in ("vehicle", "thrusters", "pid"):
        lin = linearizations[("rrc_rov2", kind)]
        assert an.controllability(lin).full_rank and an.observability(lin).full_rank


def test_double_integrator_pair_one_input():
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    B = np.array([[0.0], [1.0], [0.0], [1.0]])
    sys = ct.ss(A, B, np.eye(4), np.zeros((4, 1)), states=["x1", "v1", "x2", "v2"])
    c = an.controllability(sys)
    assert (c.rank, c.n) == (2, 4) == (_reference(sys)[0], 4)
    (m,) = c.failing
    # a 2-state Jordan chain at 0 lost, but only one PBH direction (geometric multiplicity 1)
    assert m.algebraic == 2 and m.geometric == 1 and abs(m.eigenvalue) < 1e-12
    assert set(m.combinations) == {"x1 - x2", "v1 - v2"}
    assert m.pbh_ratio < 1e-15


def test_jordan_block_controllable_from_its_last_state_only():
    J = -2.0 * np.eye(3) + np.diag([1.0, 1.0], 1)
    names = ["a", "b", "c"]
    last = an.controllability(ct.ss(J, [[0.0], [0.0], [1.0]], np.eye(3), np.zeros((3, 1)), states=names))
    assert last.full_rank and last.rank == 3
    first = an.controllability(ct.ss(J, [[1.0], [0.0], [0.0]], np.eye(3), np.zeros((3, 1)), states=names))
    assert first.rank == 1 == _reference(ct.ss(J, [[1.0], [0.0], [0.0]], np.eye(3), np.zeros((3, 1))))[0]
    (m,) = first.failing
    assert m.algebraic == 2 and m.geometric == 1 and m.eigenvalue == pytest.approx(-2.0)
    assert set(m.states) == {"b", "c"}
    # observed from its first state only: the dual
    o = an.observability(ct.ss(J, np.eye(3), [[1.0, 0.0, 0.0]], np.zeros((1, 3)), states=names))
    assert o.full_rank
    o = an.observability(ct.ss(J, np.eye(3), [[0.0, 0.0, 1.0]], np.zeros((1, 3)), states=names))
    assert o.rank == 1 and o.failing[0].algebraic == 2


def test_repeated_copies_one_controllable():
    # two identical first-order lags driven by the same input: their difference is uncontrollable
    sys = ct.ss(-50.0 * np.eye(2), [[1.0], [1.0]], np.eye(2), np.zeros((2, 1)), states=["F", "F_copy"])
    c = an.controllability(sys)
    assert c.rank == 1 and c.failing[0].combinations == ("F - F_copy",)
    assert c.failing[0].eigenvalue == pytest.approx(-50.0)


def test_scaling_does_not_change_the_rank():
    # a controllable chain with states in wildly different units (1e-6 .. 1e6)
    A = np.diag([-1.0, -2.0, -3.0]) + np.diag([1.0, 1.0], 1)
    B = np.array([[0.0], [0.0], [1.0]])
    T = np.diag([1e-6, 1.0, 1e6])
    sys = ct.ss(np.linalg.solve(T, A @ T), np.linalg.solve(T, B), np.eye(3) @ T, np.zeros((3, 1)))
    assert an.controllability(sys).rank == 3 and an.observability(sys).rank == 3


def test_balance_is_a_similarity():
    rng = np.random.default_rng(0)
    A, B, C = rng.normal(size=(4, 4)) * [1, 1e3, 1e-3, 1], rng.normal(size=(4, 2)), rng.normal(size=(1, 4))
    Ab, Bb, Cb, d = balance(A, B, C)
    np.testing.assert_allclose(Ab, A * d[None, :] / d[:, None], rtol=1e-12)
    np.testing.assert_allclose(Bb, B / d[:, None], rtol=1e-12)
    np.testing.assert_allclose(Cb, C * d[None, :], rtol=1e-12)
