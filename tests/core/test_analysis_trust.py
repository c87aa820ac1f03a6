"""Issue 11: trims, the accurate Riccati solve, normal rank, exact bandwidth, Gershgorin verdicts and
RDAError at singular frequencies."""

import control as ct
import numpy as np
import pytest
import scipy.linalg as sl

import rda_core as rda
from rda_core import analysis as an
from rda_core.analysis import riccati
from rda_core.errors import RiccatiError, SingularFrequencyError, TrimError


# ------------------------------------------------------------------ trims
@pytest.fixture(scope="module")
def bluerov2():
    return rda.vehicles.load("bluerov2_heavy")


@pytest.mark.parametrize("with_thrusters", [False, True])
def test_bluerov2_hover_holds_position_and_balances_weight(bluerov2, with_thrusters):
    model = rda.build_plant(bluerov2) if with_thrusters else rda.build_plant(bluerov2, actuators=None)
    lin = rda.linearize(model, trim={})
    x, u = lin.x0, lin.u0
    np.testing.assert_allclose(x[:6], 0.0, atol=1e-9)            # u v w p q r: holding position
    forces = model.actuators.static_force(u) if with_thrusters else u
    tau = bluerov2.T @ forces
    # the thrust balances the net weight W - B in heave (NED z down: thrust up is negative Z)
    assert -tau[2] == pytest.approx(bluerov2.W - bluerov2.B, rel=1e-9)
    np.testing.assert_allclose(tau, bluerov2.g(x[6:12]), atol=1e-9)
    assert lin.residual <= 1e-9
    assert lin.input_units == tuple(model.input_units)


def test_vehicle_alone_takes_forces_not_normalised_commands(bluerov2):
    # the default scenario's commands are normalised [-1, 1]; the vehicle alone takes newtons
    vehicle_only = rda.build_plant(bluerov2, actuators=None)
    lin = rda.linearize(vehicle_only)
    cmds = rda.vehicles.default_scenario(bluerov2)["inputs"]
    np.testing.assert_allclose(lin.u0, rda.build_plant(bluerov2).actuators.static_force(cmds), rtol=1e-12)
    assert lin.residual < 1e-9 and lin.input_units == ("N",) * 8


def test_surge_trim_fixes_speed_and_solves_the_rest(bluerov2):
    lin = rda.linearize(rda.build_plant(bluerov2), trim={"u": 0.5})
    assert lin.x0[0] == 0.5
    np.testing.assert_allclose(lin.x0[1:6], 0.0, atol=1e-12)
    assert lin.residual <= 1e-9
    rov = rda.vehicles.load("rrc_rov2")
    x0, u0, res = rda.find_trim(rov, {"u": 0.3})
    # surge force = linear + quadratic damping at 0.3 m/s, and the pitch it needs to balance the moment
    assert u0[0] + u0[1] == pytest.approx(252.98 * 0.3 + 423 * 0.09, rel=1e-9) and res <= 1e-9
    assert abs(x0[10]) > 1e-3


def test_unbalanced_dof_is_named_with_its_force():
    # RRC ROV II with its inclined thrusters made horizontal and 10 N negatively buoyant:
    # nothing can push in heave
    text = rda.vehicles.builtin_path("rrc_rov2").read_text()
    text = text.replace("  [0.0, 0.0, 0.7071067811865476, 0.7071067811865476],", "  [0.0, 0.0, 0.0, 0.0],")
    text = text.replace("B = 1110.5 ", "B = 1100.5 ").replace('actuated_dofs = ["u", "v", "w", "r"]',
                                                             'actuated_dofs = ["u", "v", "r"]')
    heavy = rda.vehicles.loads(text)
    with pytest.raises(TrimError, match=r"w \(heave\): \+10 N unbalanced") as info:
        rda.find_trim(heavy, {})
    assert info.value.forces == {"w": pytest.approx(10.0, rel=1e-9)}


def test_speed_out_of_reach_names_the_inputs():
    rov = rda.vehicles.load("rrc_rov2")
    with pytest.raises(TrimError, match="T1 port horizontal = 152"):
        rda.find_trim(rov, {"u": 0.6})


# ------------------------------------------------------------------ Riccati
def _lqr_problems():
    """(name, A, B, Q, R) of the LQR design of every library vehicle, captured from LQR.default_for."""
    out = []
    captured = []
    real = riccati.lqr_gain
    real_ct = ct.lqr

    def record(A, B, Q, R, *args, **kw):
        captured.append(tuple(np.array(M, dtype=float) for M in (A, B, Q, R)))
        return real(A, B, Q, R, *args, **kw)

    def record_ct(A, B, Q, R, *args, **kw):
        captured.append(tuple(np.array(M, dtype=float) for M in (A, B, Q, R)))
        return real_ct(A, B, Q, R, *args, **kw)

    riccati.lqr_gain, ct.lqr = record, record_ct
    try:
        for name in rda.vehicles.available():
            n0 = len(captured)
            rda.control.LQR.default_for(rda.vehicles.load(name))
            assert len(captured) > n0, f"LQR.default_for({name}) solved no Riccati equation"
            out.append((name,) + captured[-1])
    finally:
        riccati.lqr_gain, ct.lqr = real, real_ct
    return out


@pytest.fixture(scope="module")
def lqr_problems():
    return _lqr_problems()


def test_lqr_gain_matches_scipy_on_every_vehicle(lqr_problems):
    assert {p[0] for p in lqr_problems} == set(rda.vehicles.available())
    for name, A, B, Q, R in lqr_problems:
        K, X, res = an.lqr_gain(A, B, Q, R)
        Xs = sl.solve_continuous_are(A, B, Q, R)
        Ks = np.linalg.solve(R, B.T @ Xs)
        assert np.abs(K - Ks).max() <= 1e-6 * np.abs(Ks).max(), name
        assert res <= 1e-9 and res == pytest.approx(riccati.care_residual(A, B, Q, R, X)), name
        np.testing.assert_allclose(X, X.T, atol=1e-12 * np.abs(X).max())
        assert np.all(np.linalg.eigvals(A - B @ K).real < 0), name


def test_lqr_gain_by_hand_and_cross_term():
    # x' = u, J = int x^2 + u^2: X = 1, K = 1
    K, X, res = an.lqr_gain([[0.0]], [[1.0]], [[1.0]], [[1.0]])
    assert K[0, 0] == pytest.approx(1.0, abs=1e-12) and res < 1e-14
    # with a cross term N: X from scipy's own CARE with s=N, K = R^-1 (B' X + N')
    A, B, Q, R, N = np.array([[-1.0]]), np.array([[2.0]]), np.array([[3.0]]), np.array([[0.5]]), np.array([[0.4]])
    K, X, res = an.lqr_gain(A, B, Q, R, N)
    Xs = sl.solve_continuous_are(A, B, Q, R, s=N)
    assert X[0, 0] == pytest.approx(Xs[0, 0], rel=1e-12) and K[0, 0] == pytest.approx((2 * Xs[0, 0] + 0.4) / 0.5)


def test_lqr_gain_errors_are_rda_errors():
    with pytest.raises(RiccatiError, match="stabilis"):
        an.lqr_gain(np.diag([1.0, -1.0]), [[0.0], [1.0]], np.eye(2), [[1.0]])  # unstable, uncontrollable mode
    with pytest.raises(rda.ConfigurationError, match="positive definite"):
        an.lqr_gain([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(RiccatiError, match="above the bound"):
        an.lqr_gain([[0.0, 1.0], [-2.0, -0.3]], [[0.0], [1.0]], np.diag([3.0, 0.7]), [[0.1]], bound=1e-30)


# ------------------------------------------------------------------ rank-deficient inputs
def test_nps_auv_normal_rank_and_bow_planes():
    nps = rda.vehicles.load("nps_auv")
    lin = rda.linearize(nps)
    d = an.analyse(lin, nps)
    nr = d.normal_rank
    assert (nr.rank, nr.n_inputs) == (4, 5) and not nr.full
    (dep,) = nr.input_dependencies
    assert set(dep.names) == {"delta_bp_c", "delta_bs_c"}
    assert dep.text == "delta_bp_c and delta_bs_c act only as their sum"
    np.testing.assert_allclose(sorted(dep.coefficients[[2, 3]]), [-1.0, 1.0], atol=1e-6)
    # G(s) v = 0 for port - starboard at any s
    G = an.frequency_response(lin, [0.1, 1.0, 10.0])
    assert np.abs(G @ np.array([0, 0, 1.0, -1.0, 0])).max() < 1e-12 * np.abs(G).max()
    assert d.condition.rank_deficient and np.all(np.isinf(d.condition.gamma))
    assert np.all(np.isfinite(d.condition.reduced)) and "sum" in d.condition.explanation
    assert d.zeros.rank_deficient and "rank deficient" in d.zeros.note
    assert "normal rank 4" in d.to_json()


def test_full_rank_vehicles_have_finite_condition():
    rov = rda.vehicles.load("rrc_rov2")
    d = an.analyse(rda.linearize(rda.build_plant(rov)), rov)
    assert d.normal_rank.full and d.normal_rank.rank == 4 and not d.condition.rank_deficient
    assert np.all(np.isfinite(d.condition.gamma)) and not d.zeros.rank_deficient


def test_output_dependency_is_named():
    sys = ct.ss(np.diag([-1.0, -2.0]), np.eye(2), [[1.0, 0.0], [2.0, 0.0], [0.0, 1.0]], np.zeros((3, 2)),
                outputs=["a", "b", "c"])
    nr = an.normal_rank(sys)
    assert nr.rank == 2 and len(nr.output_dependencies) == 1
    assert set(nr.output_dependencies[0].names) == {"a", "b"}


# ------------------------------------------------------------------ bandwidth, Gershgorin, singular frequencies
def test_bandwidth_is_the_exact_crossing():
    sys = ct.ss(ct.tf([4.0], [1.0, 2.0]))  # -3 dB at exactly 2 rad/s
    bw = an.bandwidth(sys, np.logspace(-2, 2, 30))  # coarse grid: the root finder does the work
    assert bw.omega_b == pytest.approx(2.0, rel=1e-10)
    bw = an.bandwidth(ct.ss(ct.tf([0.05], [1.0, 0.0])), np.logspace(-1, 1, 7))
    assert bw.kind == "crossover" and bw.omega_b == pytest.approx(0.05, rel=1e-10)


def test_gershgorin_boundary_verdict():
    # G = [[1, 1], [0, 1]] / (s + 1): row 1's radius equals |g_11| exactly at every omega
    sys = ct.ss(-np.eye(2), [[1.0, 1.0], [0.0, 1.0]], np.eye(2), np.zeros((2, 2)))
    _, bands = an.gershgorin_bands(sys, np.logspace(-1, 1, 9))
    assert bands[0].row_verdict == "on the boundary" and not bands[0].row_dominant
    assert bands[0].worst_row_ratio == pytest.approx(1.0, abs=1e-12)
    assert bands[1].row_verdict == "dominant"
    # a ratio 1 + 1e-12 from round-off is still on the boundary, 1.01 is not dominant
    sys2 = ct.ss(-np.eye(2), [[1.0, 1.01], [0.0, 1.0]], np.eye(2), np.zeros((2, 2)))
    assert an.gershgorin_bands(sys2, [1.0])[1][0].row_verdict == "not dominant"


def test_rrc_gershgorin_verdicts_are_stated():
    rov = rda.vehicles.load("rrc_rov2")
    d = an.analyse(rda.linearize(rda.build_plant(rov)), rov)
    for b in d.gershgorin:
        assert b.verdict in ("dominant", "on the boundary", "not dominant") and b.tol == 1e-9
        if abs(b.worst_ratio - 1) <= 1e-9:
            assert b.verdict == "on the boundary"


def test_singular_frequency_raises_rda_error():
    lin = rda.linearize(rda.build_plant(rda.vehicles.load("rrc_rov2")))   # integrators in x, y, z, psi
    with pytest.raises(SingularFrequencyError, match="omega = 0") as info:
        an.rga(lin, [0.0, 1.0])
    assert isinstance(info.value, rda.RDAError) and info.value.omega == 0.0
    with pytest.raises(SingularFrequencyError):
        an.frequency_response(ct.ss(ct.tf([1.0], [1.0, 0.0, 4.0])), [2.0])  # undamped pole at 2j
    assert np.isfinite(an.rga(lin, [1e-3])[1]).all()
