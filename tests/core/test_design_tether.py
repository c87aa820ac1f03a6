"""Tether BVP: closed forms, vertical tether, zero offset, slack, current, sweep and fit."""

import numpy as np
import pytest

from rda_core.design import (
    FittedTetherForce,
    Tether,
    TetherSlackError,
    elastic_catenary,
    fit_polynomial,
    solve_tether,
    tether_force,
    tether_sweep,
)
from rda_core.errors import DesignError

W = 1.0      # N/m, as in the toolbox


def toolbox_tether(EA=None):
    t = Tether.from_material(300.0, 0.014, 200e9, W)
    return t if EA is None else Tether(300.0, 0.014, EA, W)


def test_bvp_approaches_inextensible_catenary_as_EA_grows():
    end = (30.0, 0.0, 280.0)
    H_inf, V0_inf = elastic_catenary(Tether(300.0, 0.014, np.inf, W), 30.0, 280.0)
    errors = []
    for EA in (1e3, 1e4, 1e5, 1e7):
        sol = solve_tether(Tether(300.0, 0.014, EA, W), end)
        errors.append(abs(-sol.force[0] - H_inf) / H_inf)
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 1e-4
    # independent property of the inextensible catenary: T_top - T_end = w * depth
    sol = solve_tether(Tether(300.0, 0.014, 1e9, W), end)
    assert np.linalg.norm(sol.top_force) - np.linalg.norm(sol.force) == pytest.approx(W * 280.0, rel=1e-5)


def test_bvp_matches_elastic_closed_form():
    t = toolbox_tether()
    sol = solve_tether(t, (20.0, 0.0, 295.0))
    H, V0 = elastic_catenary(t, 20.0, 295.0)
    assert -sol.force[0] == pytest.approx(H, rel=1e-5)
    assert -sol.force[2] == pytest.approx(V0 - W * t.length, rel=1e-4, abs=1e-3)


def test_vertical_tether_tension_is_weight_below():
    t = Tether(100.0, 0.01, 1e6, 2.0)
    T_end = 50.0
    depth = t.length + (T_end * t.length + 0.5 * t.weight * t.length ** 2) / t.EA
    sol = solve_tether(t, (0.0, 0.0, depth))
    np.testing.assert_allclose(sol.force, [0, 0, -T_end], atol=1e-6)      # pulls the vehicle up
    np.testing.assert_allclose(sol.tension, T_end + t.weight * (t.length - sol.s), rtol=1e-7)
    assert sol.top_force[2] == pytest.approx(T_end + t.weight * t.length)


def test_zero_offset_zero_current_gives_zero_horizontal_force():
    t = toolbox_tether()
    tau, sol = tether_force(t, 0.0, 300.5, attachment=(0.1, 0.0, -0.2))
    assert sol.horizontal_force == pytest.approx(0.0, abs=1e-9)
    assert abs(tau[0]) < 1e-9 and abs(tau[1]) < 1e-9 and tau[2] < 0
    np.testing.assert_allclose(tau[3:], np.cross([0.1, 0.0, -0.2], tau[:3]), atol=1e-9)


def test_slack_configurations_are_reported():
    t = toolbox_tether()
    with pytest.raises(TetherSlackError, match="slack"):
        solve_tether(t, (0.0, 0.0, 250.0))                   # vertical and longer than the depth
    with pytest.raises(TetherSlackError):
        solve_tether(t, (1.0, 0.0, 290.0))                   # 10 m of excess folded up beneath the vehicle


def test_still_water_equilibrium_of_the_whole_cable():
    t = toolbox_tether()
    sol = solve_tether(t, (15.0, 5.0, 296.0))
    np.testing.assert_allclose(sol.top_force + sol.force, [0, 0, W * t.length], atol=1e-6)
    assert sol.force[0] < 0 and sol.force[1] < 0               # pulled back towards the top


def test_current_drags_cable_downstream_and_is_bounded():
    t = toolbox_tether()
    V = 0.3
    still = solve_tether(t, (20.0, 0.0, 295.0))
    cross = solve_tether(t, (20.0, 0.0, 295.0), current=(V, np.pi / 2))
    total_drag = cross.top_force + cross.force - np.array([0, 0, W * t.length])
    assert total_drag[1] > 0
    assert total_drag[1] <= 0.5 * t.rho * t.diameter * t.Cn * V * V * t.length * 1.01
    assert cross.force[1] > still.force[1] + 1.0                # the vehicle is pushed downstream


def test_sweep_fit_and_equation():
    t = toolbox_tether()
    offsets = np.linspace(0.0, 22.0, 12)              # sagging: the chord stays below 300 m
    sweep = tether_sweep(t, offsets, 299.0)
    assert sweep.status[0] == "slack" and np.isnan(sweep.horizontal[0])
    assert sweep.ok.sum() >= 10
    h = sweep.horizontal[sweep.ok]
    assert np.all(np.diff(h) < 0)                              # pulls back harder further out
    fit = fit_polynomial(sweep.offsets, sweep.horizontal, 3)
    assert fit.r2 > 0.99 and fit.residuals.size == sweep.ok.sum()
    assert fit.equation().startswith("F = ")


def test_polynomial_fit_recovers_exact_polynomial():
    x = np.linspace(0, 9, 10)
    y = 2.0 - 0.5 * x + 0.25 * x ** 2
    fit = fit_polynomial(x, y, 2)
    np.testing.assert_allclose(fit.coefficients, [2.0, -0.5, 0.25], atol=1e-10)
    assert fit.r2 == pytest.approx(1.0)
    assert fit.equation(digits=3) == "F = 2 - 0.5 x + 0.25 x^2"
    with pytest.raises(DesignError, match="fit.degree"):
        fit_polynomial(x[:2], y[:2], 2)


def test_fitted_tether_force_as_disturbance():
    t = toolbox_tether()
    sweep = tether_sweep(t, np.linspace(10.0, 22.0, 13), 299.0)
    force = FittedTetherForce(fit_polynomial(sweep.offsets, sweep.horizontal, 4),
                              fit_polynomial(sweep.offsets, sweep.vertical, 4), attachment=(0.2, 0.0, 0.0))
    ref, _ = tether_force(t, 20.0, 299.0, bearing=np.pi / 2, attachment=(0.2, 0.0, 0.0), attitude=(0, 0, np.pi / 2))
    tau = force([0.0, 19.8, 299.0, 0.0, 0.0, np.pi / 2])        # heading east, attachment 20 m east
    np.testing.assert_allclose(tau, ref, rtol=1e-2, atol=1e-3)
    assert tau[0] < 0                                          # body x points east, away from the top


def test_invalid_tether_inputs():
    with pytest.raises(DesignError, match="tether.EA"):
        Tether(100.0, 0.01, -1.0, 1.0)
    with pytest.raises(DesignError, match="tether.length"):
        Tether(float("nan"), 0.01, 1e6, 1.0)
    with pytest.raises(DesignError, match="tether.offsets"):
        tether_sweep(toolbox_tether(), [-1.0], 299.0)
