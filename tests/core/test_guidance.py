"""Pipeline tracking (issue 16): path geometry exact, LOS/ILOS law, tracking with two controllers, seabed."""

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rda_core as rda
from rda_core import jit
from rda_core.guidance.los import LAW

G = rda.guidance


@cache
def _rov():
    return rda.vehicles.load("rrc_rov2")


# ---------------------------------------------------------------------- geometry
def test_circle_arc_exact():
    R, ang, lead = 20.0, math.pi / 2, 10.0
    pipe = G.Pipeline.arc(R, ang, depth=5.0, lead_in=lead)
    assert pipe.length == pytest.approx(lead + R * ang, rel=1e-15, abs=0)
    s = np.linspace(lead, pipe.length, 50)
    np.testing.assert_allclose(pipe.curvature(s), 1.0 / R, rtol=1e-12)
    np.testing.assert_allclose(pipe.curvature(np.linspace(0, lead - 1e-9, 5)), 0.0, atol=1e-15)
    # the arc's points are R from the centre (lead, R) and the tangent turns by the arc angle
    np.testing.assert_allclose(np.linalg.norm(pipe.position(s)[:, :2] - [lead, R], axis=1), R, rtol=1e-13)
    np.testing.assert_allclose(pipe.azimuth(s), (s - lead) / R, atol=1e-13)
    # projection of points off the arc: arc length and cross-track errors exact (outside a right turn: left, < 0)
    a = np.linspace(0.05, 1.5, 9)
    for r in (R + 3.0, R - 2.5):
        q = np.column_stack([lead + r * np.sin(a), R - r * np.cos(a), np.full_like(a, 6.5)])
        pr = pipe.project(q)
        np.testing.assert_allclose(pr.s, lead + R * a, atol=1e-9)
        np.testing.assert_allclose(pr.cross, -(r - R), atol=1e-9)
        np.testing.assert_allclose(pr.vertical, 1.5, atol=1e-12)
        np.testing.assert_allclose(pr.along, 0.0, atol=1e-12)


def test_waypoint_path_length_and_fillet():
    R = 5.0
    pipe = G.Pipeline.from_waypoints([(0, 0, 10), (50, 0, 10), (80, 30, 12)], radius=R)
    H2 = math.hypot(30, 30)
    d = R * math.tan(math.pi / 8)                # tangent length of the 45 deg corner
    dz_arc = 2.0 * d / H2                        # depth change over the arc (linear along the second leg)
    expected = (50 - d) + math.hypot(R * math.pi / 4, dz_arc) + math.hypot(H2 - d, 2.0 - dz_arc)
    assert pipe.length == pytest.approx(expected, rel=1e-14)
    s = np.linspace(0, pipe.length, 4001)
    k = pipe.curvature(s)
    helix = R / (R ** 2 + (dz_arc / (math.pi / 4)) ** 2)      # curvature of the gently descending arc
    assert k.max() == pytest.approx(helix, rel=1e-12)
    assert np.count_nonzero(k > 0) == pytest.approx(4001 * (R * math.pi / 4) / pipe.length, abs=3)
    chi = np.unwrap(pipe.azimuth(s))
    assert np.max(np.abs(np.diff(chi))) < 1.01 * (s[1] - s[0]) / R      # the heading of the path is continuous
    assert chi[-1] == pytest.approx(math.pi / 4, abs=1e-14)
    np.testing.assert_allclose(pipe.position([0, pipe.length]), [[0, 0, 10], [80, 30, 12]], atol=1e-12)


def test_spline_arc_length_parametrised():
    line = G.Pipeline.from_spline([(0, 0, 5), (10, 10, 5), (20, 20, 5), (30, 30, 5)])
    assert line.length == pytest.approx(30 * math.sqrt(2), rel=1e-12)
    R = 15.0
    a = np.linspace(0, math.pi, 41)
    circle = G.Pipeline.from_spline(np.column_stack([R * np.sin(a), R - R * np.cos(a), np.full_like(a, 3.0)]))
    assert circle.length == pytest.approx(R * math.pi, rel=1e-5)
    s = np.linspace(0.2 * circle.length, 0.8 * circle.length, 30)     # away from the natural ends
    np.testing.assert_allclose(circle.curvature(s), 1 / R, rtol=1e-3)
    # equal steps in s are equal arc lengths: a fine chord sum between two parameters matches
    fine = circle.position(np.linspace(s[3], s[4], 2001))
    assert np.sum(np.linalg.norm(np.diff(fine, axis=0), axis=1)) == pytest.approx(s[4] - s[3], rel=1e-8)


def test_table_is_computed_once(monkeypatch):
    """A pipeline does not change: its table (and the curvature scan that sets its spacing) is made once."""
    pipe = G.Pipeline.from_waypoints([(0, 0, 10), (50, 0, 10), (80, 30, 12)], radius=5.0)
    calls = []
    curvature = pipe.curvature
    monkeypatch.setattr(pipe, "curvature", lambda s: calls.append(len(s)) or curvature(s))
    first = pipe.table()
    assert calls == [2001] and first[0] <= math.sqrt(8 * 1e-4 * 5.0) + 1e-12    # chords within 0.1 mm on R = 5 m
    pipe.project([(10.0, 1.0, 10.0), (60.0, 5.0, 11.0)])
    assert pipe.table() is first and calls == [2001]


def test_projection_follows_a_hairpin_that_comes_close_to_itself():
    # the two legs are 4 m apart: 2.1 m right of the first leg is 1.9 m from the return leg
    pipe = G.Pipeline.from_waypoints([(0, 0, 5), (30, 0, 5), (30, 4, 5), (0, 4, 5)], radius=2.0)
    x = np.linspace(0, 20, 201)
    y = np.minimum(x / 5.0, 1.0) * 2.1
    pts = np.column_stack([x, y, np.full_like(x, 5.0)])
    tracked = pipe.project(pts, track=True)
    np.testing.assert_allclose(tracked.s, x, atol=1e-9)
    np.testing.assert_allclose(tracked.cross, y, atol=1e-9)
    nearest = pipe.project(pts[-1:])
    assert nearest.distance[0] == pytest.approx(1.9, abs=1e-9) and nearest.s[0] > 30.0


@pytest.mark.parametrize("args, match", [
    (([(0, 0, 5), (10, 0, 5), (10, 10, 5)], 20.0), "does not fit between waypoints 0 and 1"),
    (([(0, 0, 5), (0, 0, 8)], 1.0), "waypoints 0 and 1 have the same horizontal position"),
    (([(0, 0, 5)], 1.0), "at least 2 points"),
    (([(0, 0, 5), (10, 0, 5), (0, 0, 5)], 1.0), "turns back"),
])
def test_bad_waypoints_are_named(args, match):
    with pytest.raises(rda.ConfigurationError, match=match):
        G.Pipeline.from_waypoints(*args)


# ---------------------------------------------------------------------- the law
def _law_once(los, xg, xv, u=None):
    law = jit.law_function(LAW)
    dx, y = np.empty(3), np.empty(6)
    law(0.0, np.asarray(xg, dtype=float), np.zeros(6) if u is None else np.asarray(u, dtype=float),
        np.asarray(xv, dtype=float), los.parameters(), dx, y)
    return dx, y


def test_los_law_values():
    pipe = G.Pipeline.straight(50, depth=10.0)
    los = G.LineOfSight(pipe, lookahead=3.0, speed=0.3, integral=0.5)
    xv = np.zeros(12)
    xv[6:9] = [20.0, 1.0, 10.5]                       # 1 m right of the pipe, 0.5 m below
    dx, y = _law_once(los, [20.4, 0.2, -0.1], xv)
    e, ev = 1.0, 0.5
    assert y[5] == pytest.approx(-math.atan((e + 0.5 * 0.2) / 3.0), abs=1e-12)       # ILOS heading
    assert dx[1] == pytest.approx(3.0 * e / (9.0 + (e + 0.5 * 0.2) ** 2), abs=1e-12)
    assert dx[2] == pytest.approx(3.0 * ev / (9.0 + (ev + 0.5 * -0.1) ** 2), abs=1e-12)
    assert dx[0] == pytest.approx(0.3, abs=1e-15)                                     # lead 0.4 m < lead/2
    np.testing.assert_allclose(y[:3], [20.4, 0.0, 10.0 + 0.5 * 0.1], atol=1e-12)
    # the set point waits when it leads the vehicle: lead 2.25 m of 3 -> half speed; >= 3 m -> stopped
    assert _law_once(los, [22.25, 0, 0], xv)[0][0] == pytest.approx(0.15, abs=1e-12)
    assert _law_once(los, [23.5, 0, 0], xv)[0][0] == 0.0
    # plain LOS, and the plant's set point is an offset
    plain = G.LineOfSight(pipe, lookahead=2.0, speed=0.3)
    dx, y = _law_once(plain, [20, 5.0, 0], xv, u=[0, 0, 0, 0, 0, 0.1])
    assert y[5] == pytest.approx(-math.atan(1.0 / 2.0) + 0.1, abs=1e-12) and dx[1] == 0.0 and dx[2] == 0.0


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.sampled_from([1, 257]))
def test_law_single_state_matches_block_batch(seed, n):
    rng = np.random.default_rng(seed)
    pipe = _curved()
    los = G.LineOfSight(pipe, lookahead=float(rng.uniform(1, 5)), speed=0.3, integral=float(rng.uniform(0, 1)),
                        offset=float(rng.uniform(0, 0.5)))
    p = los.parameters()
    X = np.column_stack([rng.uniform(0, pipe.length, n), rng.normal(size=n), rng.normal(size=n)])
    XV = rng.normal(size=(n, 12))
    XV[:, 6:9] = pipe.position(X[:, 0]) + rng.normal(scale=2.0, size=(n, 3))
    U = rng.normal(scale=0.1, size=(n, 6))
    DX, Y = np.full((n, 3), np.nan), np.full((n, 6), np.nan)
    jit.block_batch(LAW)(0.0, X, U, XV, p[None], DX, Y)
    law = jit.law_function(LAW)
    DX1, Y1 = np.full((n, 3), np.nan), np.full((n, 6), np.nan)
    for k in range(n):
        law(0.0, X[k], U[k], XV[k], p, DX1[k], Y1[k])
    assert np.all(np.isfinite(DX1)) and np.all(np.isfinite(Y1))
    np.testing.assert_allclose(DX, DX1, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Y, Y1, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(Y1).max()))


# ---------------------------------------------------------------------- tracking
@cache
def _curved():
    return G.Pipeline.from_waypoints([(0, 0, 10), (50, 0, 10), (80, 30, 12)], radius=5.0)


@cache
def _run(case, controller):
    rov = _rov()
    ctrl = rda.control.CONTROLLERS[controller].default_for(rov)
    if case == "straight_current":
        pipe = G.Pipeline.straight(60, depth=5.0)
        los = G.LineOfSight(pipe, lookahead=3.0, speed=0.2, integral=0.5)
        res = rda.simulate(rov, 360, controller=ctrl, guidance=los, current=rda.Current(0.2, 1.57))
    else:
        pipe = _curved()
        los = G.LineOfSight(pipe, lookahead=3.0, speed=0.3, integral=0.5)
        res = rda.simulate(rov, 420, controller=los.guide(ctrl))
    return pipe, los, res


@pytest.mark.parametrize("controller", ["NonlinearPID", "PIDSlidingMode"])
@pytest.mark.parametrize("case", ["straight_current", "curved"])
def test_cross_track_error_converges(case, controller):
    pipe, los, res = _run(case, controller)
    m = G.tracking_summary(pipe, res, band=0.1)
    assert m["settling_time"] < 250.0
    assert m["rms_cross"] <= 0.05 and m["rms_vertical"] <= 0.05
    assert m["max_total"] <= 0.1
    assert m["time_to_complete"] < (330.0 if case == "straight_current" else 380.0)
    e = G.cross_track_error(pipe, res)
    late = (e.t > m["settling_time"]) & (e.t < m["time_to_complete"])
    assert np.sqrt(np.mean(e.cross[late] ** 2)) <= 0.05
    assert m["energy"] > 0 and m["thrust_impulse"] > 0
    if case == "straight_current":
        # ILOS crabs into the current (it flows towards the east: the bow turns west, psi < 0)
        assert res["psi"][np.searchsorted(res.t, 150.0)] < -0.3
        assert abs(e.cross[np.searchsorted(res.t, 250.0)]) < 0.01


@cache
def _run_sliding_mode(case):
    """Plain SlidingMode (no integral action): the ILOS integral also shifts the position set point (``offset``)."""
    rov = _rov()
    ctrl = rda.control.SlidingMode.default_for(rov, horizontal="surge")
    if case == "straight_current":
        pipe, speed, current = G.Pipeline.straight(60, depth=5.0), 0.2, rda.Current(0.2, 1.57)
    else:
        pipe, speed, current = _curved(), 0.3, None
    los = G.LineOfSight(pipe, lookahead=3.0, speed=speed, integral=0.5, offset=0.5)
    # its reference velocity is limited (heave: v_max = 0.05 m/s), so it dives slower than the PIDs: the run
    # lasts the dive to the pipe's start at v_max, the pipe at the guidance's speed, and a minute for transients
    i = ctrl.dofs.index("z")
    t_final = float(pipe.position([0.0])[0, 2]) / ctrl.v_max[i] + pipe.length / speed + 60.0
    return pipe, ctrl, t_final, rda.simulate(rov, t_final, controller=ctrl, guidance=los, current=current)


@pytest.mark.parametrize("case", ["straight_current", "curved"])
def test_sliding_mode_tracks_with_the_integral_los(case):
    """SlidingMode holds a 0.2 m/s cross current: its horizontal NED channels share the surge speed limit (the
    heading turns the surge axis into the current), and the ILOS integral gives the integral action it lacks.
    With the sway speed limit on y (the default, for set points) it drifts off the pipe."""
    pipe, ctrl, t_final, res = _run_sliding_mode(case)
    ix, iy = ctrl.dofs.index("x"), ctrl.dofs.index("y")
    assert ctrl.v_max[ix] == ctrl.v_max[iy] > 0.2            # at least the current's speed
    m = G.tracking_summary(pipe, res, band=0.1)
    assert m["time_to_complete"] < t_final and m["settling_time"] < m["time_to_complete"]
    assert m["rms_cross"] <= 0.05 and m["rms_vertical"] <= 0.05 and m["max_total"] <= 0.1
    if case == "straight_current":
        assert res["psi"][np.searchsorted(res.t, m["settling_time"])] < -0.3        # crabbing into the current
        axes = rda.control.SlidingMode.default_for(_rov())
        los = G.LineOfSight(pipe, lookahead=3.0, speed=0.2, integral=0.5, offset=0.5)
        drift = rda.simulate(_rov(), 200.0, controller=axes, guidance=los, current=rda.Current(0.2, 1.57))
        assert np.abs(G.cross_track_error(pipe, drift).cross[-50:]).min() > 1.0


def test_setpoints_follow_the_path():
    pipe, los, res = _run("curved", "NonlinearPID")
    sp = los.setpoints(res)
    s = res["s_los"]
    P = pipe.position(s)             # (clipped to the path's end, as the law does)
    # horizontal set point: the path point at the progress s; depth: shifted by the vertical ILOS term
    np.testing.assert_allclose(sp[:, :2], P[:, :2], atol=2e-4)
    np.testing.assert_allclose(sp[:, 2], P[:, 2] - 0.5 * res["zint_los"], atol=2e-4)
    assert np.all(np.diff(s) >= -1e-4) and pipe.length <= s[-1] <= pipe.length + 0.01    # solver's dense output
    late = res.t > 250.0
    assert np.max(np.abs(sp[late, 2] - P[late, 2])) < 0.05


def test_seabed_profile_followed_at_altitude():
    rov = _rov()
    xs = np.linspace(0, 60, 7)
    bed = 12.0 + 1.5 * np.sin(xs / 10.0)
    pipe = G.Pipeline.seabed(xs, bed, altitude=2.0)
    los = G.LineOfSight(pipe, lookahead=3.0, speed=0.25, integral=0.5)
    x0 = np.zeros(12)
    x0[8] = float(bed[0] - 2.0)
    res = rda.simulate(rov, 300, x0=x0, controller=los.guide(rda.control.NonlinearPID.default_for(rov)))
    alt = G.altitude(pipe, res)
    done = G.time_to_complete(pipe, res)
    assert done < 300.0
    m = (res.t > 30.0) & (res.t < done)
    assert np.sqrt(np.mean((alt[m] - 2.0) ** 2)) <= 0.05
    assert np.max(np.abs(alt[m] - 2.0)) <= 0.1


def test_energy_definition():
    pipe, los, res = _run("curved", "PIDSlidingMode")
    E, impulse = G.energy(res)
    p = np.abs(res.tau * res.nu).sum(1)
    assert E == pytest.approx(float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(res.t))), rel=1e-12)
    assert impulse == pytest.approx(float(np.sum(0.5 * (np.abs(res.forces).sum(1)[1:] + np.abs(res.forces).sum(1)[:-1])
                                                 * np.diff(res.t))), rel=1e-12)


def test_bad_guidance_arguments():
    pipe = G.Pipeline.straight(10)
    with pytest.raises(rda.ConfigurationError, match="lookahead"):
        G.LineOfSight(pipe, lookahead=0.0)
    with pytest.raises(rda.ConfigurationError, match="speed"):
        G.LineOfSight(pipe, speed=-1)
    with pytest.raises(rda.ConfigurationError, match="Pipeline"):
        G.LineOfSight([(0, 0, 0), (1, 0, 0)])


def test_guidance_needs_a_controller():
    rov = rda.vehicles.load("rrc_rov2")
    los = rda.guidance.LineOfSight(rda.guidance.Pipeline.straight(20.0), lookahead=3.0, speed=0.2)
    with pytest.raises(rda.ConfigurationError, match="needs a controller"):
        rda.simulate(rov, 10.0, guidance=los)


# ---------------------------------------------------------------------- the issue's API example
@cache
def _issue_example(controller, integral):
    """The issue's example: the curved pipe from the surface, 0.2 m/s current towards the east, 400 s."""
    rov = _rov()
    ctrl = {"SlidingMode": rda.control.SlidingMode.default_for, "NonlinearPID": rda.control.NonlinearPID.default_for}
    los = G.LineOfSight(_curved(), lookahead=3.0, speed=0.3, integral=integral)
    return rda.simulate(rov, 400, controller=ctrl[controller](rov), guidance=los, current=rda.Current(0.2, 1.57))


def _least_los_error(rov, speed, current, lookahead):
    """Smallest cross-track error [m] at which a plain LOS can hold a straight leg against a cross current.

    On the leg the water flows past the vehicle at (speed, -current) in path axes.  With the bow turned
    beta into the current the body sway speed is v_r = speed sin(beta) - current cos(beta), whose drag
    D_lin v + D_quad v^2 no thrust beyond the sway authority can balance: |v_r| <= v_lim, hence beta >=
    atan2(current, speed) - asin(v_lim / |flow|).  Plain LOS turns the bow only through atan(e / Delta),
    so e >= Delta tan(beta_min) (necessary: surge thrust shares the thrusters, so the real bound is larger).
    """
    auth = rda.control._base.SaturatingAllocation(rov, rov.default_actuators()).dof_authority()[1]
    dl, dq = float(rov.D_lin[1, 1]), float(rov.D_quad[1])
    v_lim = (-dl + math.sqrt(dl * dl + 4 * dq * auth)) / (2 * dq)
    assert dl * current + dq * current ** 2 > 2 * auth          # on the pipe, bow along it: hopeless (236 vs 110 N)
    beta = math.atan2(current, speed) - math.asin(v_lim / math.hypot(speed, current))
    return lookahead * math.tan(beta)


@pytest.mark.parametrize("controller", ["SlidingMode", "NonlinearPID"])
def test_issue_example_with_plain_los_cannot_reach_the_pipe(controller):
    """Plain LOS gives no crab angle on the pipe, and the RRC ROV II's sway thrust cannot hold the current there:
    for any controller the vehicle stays at least Delta tan(beta_min) (about 1 m) off the pipe."""
    e_min = _least_los_error(_rov(), 0.3, 0.2, 3.0)
    assert 0.5 < e_min < 3.0
    res = _issue_example(controller, 0.0)
    e = G.cross_track_error(_curved(), res)
    assert np.all(np.abs(e.cross[res.t > 100.0]) > e_min)
    assert G.time_to_complete(_curved(), res) == math.inf


def test_issue_example_with_ilos_tracks():
    """The same example with ILOS (integral = 0.5 m/s) and a controller with integral action tracks, in the 400 s."""
    res = _issue_example("NonlinearPID", 0.5)
    m = G.tracking_summary(_curved(), res, band=0.1)
    assert m["rms_cross"] <= 0.05 and m["rms_vertical"] <= 0.05
    assert m["settling_time"] < m["time_to_complete"] < 400.0


def test_issue_example_sliding_mode_with_ilos_stalls_outside_the_integration_band():
    """README's known limit: SlidingMode (surge speed on x and y, ILOS with offset) does not reach the issue's pipe
    from the surface: it hangs beyond the ILOS integration band (2 b = 3 m), where the integral does not run."""
    rov = _rov()
    los = G.LineOfSight(_curved(), lookahead=3.0, speed=0.3, integral=0.5, offset=0.5)
    res = rda.simulate(rov, 600, controller=rda.control.SlidingMode.default_for(rov, horizontal="surge"),
                       guidance=los, current=rda.Current(0.2, 1.57))
    e = G.cross_track_error(_curved(), res)
    late = res.t > 300.0
    assert np.all(e.cross[late] > 2 * los.band) and np.ptp(e.cross[late]) < 0.5     # parked, not converging
    assert np.all(res["s_los"] < 1.0)                                                  # the set point waits
