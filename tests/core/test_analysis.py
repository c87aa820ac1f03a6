"""Linearisation and linear MIMO analysis on hand-computable systems and the library vehicles."""

import math

import control as ct
import numpy as np
import pytest

import rda_core as rda
from rda_core import analysis as an


def test_diagonal_system_measures():
    # G = diag(2/(s+1), 5/(s+3)): no coupling at all
    sys = ct.ss(np.diag([-1.0, -3.0]), np.diag([2.0, 5.0]), np.eye(2), np.zeros((2, 2)))
    omega = np.array([0.1, 1.0, 10.0])
    _, bands = an.gershgorin_bands(sys, omega)
    for b in bands:
        np.testing.assert_array_equal(b.row_radius, 0)
        np.testing.assert_array_equal(b.column_radius, 0)
        assert b.row_dominant and b.column_dominant and b.excludes_minus_one
    _, L = an.rga(sys, omega)
    np.testing.assert_allclose(L, np.broadcast_to(np.eye(2), L.shape), atol=1e-12)
    cn = an.condition_number(sys, omega)
    g1, g2 = np.abs(2 / (1j * omega + 1)), np.abs(5 / (1j * omega + 3))
    np.testing.assert_allclose(cn.gamma, np.maximum(g1, g2) / np.minimum(g1, g2))
    assert cn.dc == pytest.approx(2.0 / (5 / 3))


def test_two_by_two_coupled_radii_and_rga_by_hand():
    # G(s) = [[1/(s+1), 0.5/(s+1)], [0.2/(s+2), 1/(s+2)]]
    G = ct.tf([[[1], [0.5]], [[0.2], [1]]], [[[1, 1], [1, 1]], [[1, 2], [1, 2]]])
    sys = ct.ss(G)
    w = 1.0
    _, bands = an.gershgorin_bands(sys, [w])
    s = 1j * w
    g11, g12, g21, _g22 = 1 / (s + 1), 0.5 / (s + 1), 0.2 / (s + 2), 1 / (s + 2)
    assert bands[0].centres[0] == pytest.approx(g11)
    assert bands[0].row_radius[0] == pytest.approx(abs(g12))
    assert bands[0].column_radius[0] == pytest.approx(abs(g21))
    assert bands[1].row_radius[0] == pytest.approx(abs(g21))
    # RGA: lambda_11 = 1 / (1 - g12 g21 / (g11 g22)) = 1 / (1 - 0.1) for this G (frequency independent)
    _, L = an.rga(sys, [0.1, w, 10.0])
    np.testing.assert_allclose(L[:, 0, 0], 1 / 0.9, rtol=1e-9)
    np.testing.assert_allclose(L[:, 0, 1], 1 - 1 / 0.9, rtol=1e-9)


def test_known_transmission_zero_at_four():
    # G = [[s-1, 4], [4.5, 2(s-1)]] / (s+2): det = 2((s-1)^2 - 9)/(s+2)^2 -> zero at s = 4
    # (its other root, s = -2, cancels a pole of the minimal realisation)
    G = ct.tf([[[1, -1], [4]], [[4.5], [2, -2]]], [[[1, 2], [1, 2]], [[1, 2], [1, 2]]])
    z = an.transmission_zeros(ct.ss(G))
    assert z.transmission.size == 1
    assert z.transmission[0] == pytest.approx(4.0, abs=1e-8)


def test_uncontrollable_and_unobservable_modes_are_named():
    A = np.diag([-1.0, -2.0, -3.0])
    B = np.array([[1.0], [0.0], [1.0]])   # mode -2 is not driven
    C = np.array([[1.0, 1.0, 0.0]])       # mode -3 is not seen
    sys = ct.ss(A, B, C, [[0.0]], states=["a", "b", "c"])
    c = an.controllability(sys)
    assert not c.full_rank and c.rank == 2
    assert len(c.failing) == 1 and c.failing[0][0] == pytest.approx(-2.0) and c.failing[0][1] == ("b",)
    o = an.observability(sys)
    assert o.rank == 2 and o.failing[0][0] == pytest.approx(-3.0) and o.failing[0][1] == ("c",)
    z = an.transmission_zeros(sys)
    assert z.minimal_order == 1
    np.testing.assert_allclose(np.sort(z.decoupling.real), [-3.0, -2.0], atol=1e-6)
    # the Gramian of the stable part is singular along the uncontrollable direction
    assert c.gramian_singular_values[-1] < 1e-12 * c.gramian_singular_values[0]


def test_siso_singular_value_is_gain_and_bandwidth():
    sys = ct.ss(ct.tf([4.0], [1.0, 2.0]))  # 4/(s+2): DC gain 2, -3 dB at 2 rad/s
    omega = np.logspace(-2, 2, 50)
    sv = an.singular_values(sys, omega)
    np.testing.assert_allclose(sv.sigma[:, 0], np.abs(4 / (1j * omega + 2)))
    np.testing.assert_allclose(sv.db[:, 0], 20 * np.log10(np.abs(4 / (1j * omega + 2))))
    bw = an.bandwidth(sys, np.logspace(-2, 2, 2000))
    assert bw.kind == "sigma_min_3db" and bw.omega_b == pytest.approx(2.0, rel=1e-3)
    # an integrator k/s crosses 0 dB at omega = k
    bw = an.bandwidth(ct.ss(ct.tf([0.05], [1.0, 0.0])), np.logspace(-1, 1, 100))
    assert bw.kind == "crossover" and bw.omega_b == pytest.approx(0.05, rel=1e-3)


def test_modes_damping_and_marginal_flags():
    sys = ct.ss(ct.tf([1.0], [1.0, 0.4, 4.0, 0.0]))  # s (s^2 + 0.4 s + 4): wn 2, zeta 0.1, integrator
    ms = an.modes(sys)
    assert len(ms) == 2
    assert ms[0].marginal and ms[0].pole == 0
    assert ms[1].wn == pytest.approx(2.0) and ms[1].zeta == pytest.approx(0.1) and ms[1].stable


def test_balanced_reduction_keeps_integrators_and_bounds_error():
    G = ct.tf([1.0], [1.0, 0.0]) * ct.tf([1.0], [1.0, 1.0]) * ct.tf([1.0, 50.0], [1.0, 60.0])
    sys = ct.ss(G)
    red = an.balanced_reduction(sys, 2)
    assert red.n_unstable == 1 and red.sys.nstates == 2
    assert np.any(np.abs(red.sys.poles()) < 1e-8)  # the integrator survives
    w = np.logspace(-1, 2, 30)
    err = np.abs(an.frequency_response(sys, w) - an.frequency_response(red.sys, w)).max()
    assert err <= red.error_bound + 1e-9
    with pytest.raises(rda.ConfigurationError, match="order"):
        an.balanced_reduction(sys, 0)


def test_dsrv_linearised_about_u0_matches_hand_calculation():
    dsrv = rda.vehicles.load("dsrv")
    lin = rda.linearize(dsrv, outputs=["theta"])
    # by hand: E [w q theta]' = F [w q theta] + G delta with the Healey (1992) coefficients as in MSS DSRV.m
    m, Iy = 0.036391, 0.001925
    Zwd, Zqd, Mwd, Mqd = -0.031545, -0.000130, -0.000146, -0.001573
    Zw, Zq, Mw, Mq = -0.043938, -0.017455, 0.011175, -0.01131
    U0 = 4.11
    Mth = -0.156276 / U0 ** 2
    Zd, Md = 0.027695, -0.012797
    E = np.array([[m - Zwd, -Zqd, 0], [-Mwd, Iy - Mqd, 0], [0, 0, 1]])
    F = np.array([[Zw, Zq, 0], [Mw, Mq, Mth], [0, 1, 0]])
    expected = np.linalg.eigvals(np.linalg.solve(E, F))
    poles = np.linalg.eigvals(lin.sys.A)
    # x and z are pure integrators of the linearised kinematics: two poles at 0
    nonzero = np.sort_complex(poles[np.abs(poles) > 1e-9])
    np.testing.assert_allclose(nonzero, np.sort_complex(expected), rtol=1e-6)
    assert np.sum(np.abs(poles) < 1e-9) == 2
    # theta/delta numerator by Cramer's rule: s (m11 Md - m21 Zd) - (Zw Md - Zd Mw)
    m11, m21 = m - Zwd, -Mwd
    zero = (Zw * Md - Zd * Mw) / (m11 * Md - m21 * Zd)
    z = an.transmission_zeros(lin)
    assert z.transmission.size == 1
    assert z.transmission[0].real == pytest.approx(zero, rel=1e-6)


@pytest.fixture(scope="module")
def rrc_with_thrusters():
    rov = rda.vehicles.load("rrc_rov2")
    return rov, rda.linearize(rda.build_plant(rov))


def test_rrc_with_thrusters_poles_zeros_ranks(rrc_with_thrusters):
    rov, lin = rrc_with_thrusters
    sys = lin.sys
    assert sys.nstates == 16 and sys.input_labels == ["c_T1", "c_T2", "c_T3", "c_T4"]
    assert sys.output_labels == ["x", "y", "z", "psi"]
    ms = an.modes(sys)
    # four integrators: x, y, z, psi (no restoring force in position or heading)
    marginal = [m for m in ms if m.marginal]
    assert sorted(m.states[0] for m in marginal) == ["psi", "x", "y", "z"]
    # four thruster lags at -1/0.02 s
    lags = [m for m in ms if m.pole.real == pytest.approx(-50.0)]
    assert len(lags) == 4
    # surge mode: -X_u / (m - X_udot)
    assert any(m.pole.real == pytest.approx(-252.98 / 113.8, rel=1e-6) for m in ms)
    # roll and pitch: overdamped pairs from (I - K_pdot) s^2 + K_p s + W BG (products of inertia couple a little)
    for i in (3, 4):
        roots = np.roots([rov.M[i, i], rov.D_lin[i, i], 1110.5 * 0.048])
        for r in roots:
            assert any(abs(m.pole - r) < 0.02 * abs(r) for m in ms)
    # roll/pitch are controllable: the inclined thrusters' roll moment (delta) and the
    # thrusters' pitch lever arms (epsilon, alpha) drive them, so the PBH test passes in full
    assert an.controllability(sys).full_rank
    # and observable from x, y, z, psi: pitch tilts the surge and heave directions
    assert an.observability(sys).full_rank
    z = an.transmission_zeros(sys)
    assert z.minimal_order == 16 and z.decoupling.size == 0
    # four stable transmission zeros near the roll/pitch poles: those modes barely reach the outputs
    assert z.transmission.size == 4 and np.all(z.transmission.real < 0)


def test_rrc_coupling_discs_and_condition_number(rrc_with_thrusters):
    rov, lin = rrc_with_thrusters
    cd = an.coupling_discs(rov)
    assert cd.centres.shape == (20, 6)
    # diagonal entries are the damping rates -(D_ii)/M_ii at low speed
    assert cd.centres[0, 0] == pytest.approx(-(252.98 + 423 * 0.01) / 113.8, rel=1e-3)
    assert np.all(cd.radii[-1] >= cd.radii[0])  # coupling grows with speed
    cn = an.condition_number(lin)
    assert cn.dc is None  # integrators: infinite DC gain
    assert np.all(cn.gamma >= 1)


def test_input_sweep_roll_pitch_settle(rrc_with_thrusters):
    rov, _ = rrc_with_thrusters
    sweep = an.input_sweep(rov, amplitudes=[5.0, 35.0, 70.0], t_final=60.0)
    # differential thrust on the horizontal pair yaws the vehicle; roll and pitch stay small and settle
    assert np.all(sweep.peak_roll < math.radians(5)) and np.all(sweep.peak_pitch < math.radians(5))
    assert np.all(sweep.final_rate < 1e-3)
    assert sweep.peak_pitch[2] > sweep.peak_pitch[0]


def test_trim_at_speed_and_out_of_reach():
    rov = rda.vehicles.load("rrc_rov2")
    x0, u0, res = rda.find_trim(rov, {"u": 0.3})
    F = 252.98 * 0.3 + 423 * 0.09
    assert u0[0] + u0[1] == pytest.approx(F, rel=1e-6) and res < 1e-8
    with pytest.raises(rda.RDAError, match="no trim"):
        rda.find_trim(rov, {"u": 0.6})  # needs 304 N of surge force: beyond two 80 N thrusters
    lin = rda.linearize(rov, trim={"u": 0.3})
    # surge pole at speed: -(X_u + 2 X_u|u| u0) / (m - X_udot)
    assert any(abs(p - (-(252.98 + 2 * 423 * 0.3) / 113.8)) < 1e-6 for p in lin.sys.poles())


def test_closed_loop_linearisation_takes_setpoint(rrc_with_thrusters):
    rov, _ = rrc_with_thrusters
    cl = rda.Plant(rov, rov.default_actuators(), rda.control.PID.paper())
    lin = rda.linearize(cl)
    assert lin.sys.input_labels == ["x_d", "y_d", "z_d", "psi_d"]
    poles = lin.sys.poles()
    assert np.all(poles.real < 0)
    # the lightly damped heave pair: period about 207 s
    heave = min((p for p in poles if p.imag > 0), key=lambda p: abs(p.imag - 2 * math.pi / 207))
    assert 2 * math.pi / heave.imag == pytest.approx(207, rel=0.03)
    G0 = an.dc_gain(lin)
    np.testing.assert_allclose(G0, np.eye(4), atol=1e-6)  # integral action: unit DC gain
