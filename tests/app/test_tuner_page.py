"""Controller tuner page: sliders -> rda_core calls -> displayed data, metrics, tune, robustness, export."""

import asyncio
import json
import math
import time
import tomllib

import numpy as np
import pytest

import rda_core as rda
from rda_app import jobs
from rda_app.components import tuner_model as tm
from rda_app.pages.tuner import TunerPage
from rda_core.control.metrics import response_metrics

PAPER = [0.5, 0, 1, 0, 0, 0]


@pytest.fixture
def page():
    p = TunerPage()
    p.apply_paper_preset()
    return p


def assert_shows(page, res):
    """The response source holds exactly ``res``'s x, y, z, psi (deg) and set points."""
    data = page.plots.source.data
    np.testing.assert_array_equal(data["t"], res.t)
    for d in ("x", "y", "z"):
        np.testing.assert_array_equal(data[d], res[d], err_msg=d)
    np.testing.assert_array_equal(data["psi"], np.degrees(res["psi"]))
    np.testing.assert_array_equal(data["z_d"], res.inputs[:, 2])


def assert_metrics_table(page, res):
    """The table rows are rda.control.metrics.response_metrics of the same run."""
    expected = response_metrics(res, ("x", "y", "z", "psi"))
    rows, act = tm.metrics_rows(page.response.metrics)
    assert [r[0] for r in rows] == ["x", "y", "z", "psi"]
    for r in rows:
        for (key, _), value in zip(tm.METRIC_COLUMNS, r[1:]):
            want = expected[r[0]][key]
            assert (value == want) or (math.isnan(value) and math.isnan(want)), (r[0], key)
    assert act["effort"] == expected["actuators"]["effort"]
    assert act["saturation_time"] == expected["actuators"]["saturation_time"]
    html = page.metrics_pane.object
    for _, label in tm.METRIC_COLUMNS:
        assert label in html
    assert "time in saturation" in html and "effort" in html


def test_registered_page():
    from rda_app.pages import PAGES, find
    assert find("tuner").title == "Controller tuner"
    slugs = [p.slug for p in PAGES]
    assert slugs.index("designer") < slugs.index("tuner") < slugs.index("about") == len(slugs) - 1


def test_default_start_is_default_for():
    p = TunerPage()
    rov = p.picker.vehicle
    start = rda.control.PID.default_for(rov)
    assert p.kind.value == "PID"
    assert p.gains.gains() == tm.gains_of(start)
    assert p.response is not None and not p.alert.visible
    res = rda.simulate(rov, 100.0, controller=start, setpoint=PAPER)
    assert_shows(p, res)


def test_paper_preset_and_metrics(page):
    assert page.picker.key == "rrc_rov2" and page.kind.value == "PID" and page.note.visible
    assert page.gains.gains() == {k: list(v) for k, v in rda.control.PAPER_GAINS.items()}
    assert page.setpoint() == PAPER and page.duration.value == 100.0
    res = rda.simulate(page.picker.vehicle, 100.0, controller=rda.control.PID.paper(), setpoint=PAPER)
    assert_shows(page, res)
    assert_metrics_table(page, res)
    assert max(page.plots.source.data["z"]) == pytest.approx(1.68, abs=0.01)
    assert page.response.metrics["z"]["overshoot"] > 60


def test_set_gain_updates_data_and_metrics(page):
    runs = page.runs
    t0 = time.perf_counter()
    page.gains.slider("Kp", "z").value = 20.0
    elapsed = time.perf_counter() - t0
    print(f"\ngain change -> new response data + metrics (Python level): {elapsed * 1e3:.1f} ms")
    assert page.runs == runs + 1
    pid = rda.control.PID(Kp=[11, 11, 20, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
    res = rda.simulate(page.picker.vehicle, 100.0, controller=pid, setpoint=PAPER)
    assert_shows(page, res)
    assert_metrics_table(page, res)
    # the set point is an input too
    page.setpoint_widgets[5].value = 30.0
    res = rda.simulate(page.picker.vehicle, 100.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, math.radians(30)])
    assert_shows(page, res)
    np.testing.assert_allclose(page.plots.source.data["psi_d"][-1], 30.0)


def test_bad_gain_message_keeps_results(page):
    before = dict(page.plots.source.data)
    runs = page.runs
    page.gains.slider("Kd", "x").value = -2.0
    assert page.alert.visible
    assert "Kd" in page.alert.object and ">= 0" in page.alert.object and "Traceback" not in page.alert.object
    assert page.runs == runs
    assert page.plots.source.data["z"] is before["z"]
    page.gains.slider("Kd", "x").value = 1.0
    assert not page.alert.visible and page.runs == runs + 1
    page.duration.value = 0.0
    assert page.alert.visible and "Duration" in page.alert.object


def test_pin_run(page):
    page.pin()
    pinned = np.asarray(page.plots.pinned.data["z"]).copy()
    page.gains.slider("Kp", "z").value = 30.0
    np.testing.assert_array_equal(page.plots.pinned.data["z"], pinned)
    assert not np.array_equal(page.plots.source.data["z"], pinned)
    page.unpin()
    assert len(page.plots.pinned.data["z"]) == 0


@pytest.mark.parametrize("name", ["NonlinearPID", "SlidingMode", "PIDSlidingMode", "CascadeHeading", "LQR"])
def test_every_controller_runs_on_rrc_rov2(page, name):
    page.kind.value = name
    assert not page.alert.visible, page.alert.object
    start = rda.control.CONTROLLERS[name].default_for(page.picker.vehicle)
    assert page.gains.gains() == tm.gains_of(start)
    if name != "LQR":  # same gains -> same controller -> same run
        res = rda.simulate(page.picker.vehicle, 100.0, controller=page.controller(), setpoint=PAPER)
        assert_shows(page, res)


def test_controller_that_does_not_apply(page):
    """Only controllers that apply are offered: the DSRV gets LQR, with a note why the PID went."""
    page.picker.choose("dsrv")
    assert page.kind.options == ["LQR"] and page.kind.value == "LQR"
    assert not page.alert.visible, page.alert.object
    assert not page.note.visible                         # the paper note belongs to the paper preset
    assert page.choice_note.visible
    assert "PID" in page.choice_note.object and "DSRV" in page.choice_note.object
    assert "LQR" in page.choice_note.object
    assert page.gains.sliders == {}
    assert page.tune_button.disabled
    # set point only on the DSRV's tracked depth: no x set point is kept
    visible = [w.visible for w in page.setpoint_widgets]
    assert visible == [False, False, True, False, False, False]
    assert page.setpoint()[0] == 0.0
    assert page.response is not None and page.response.data["z_d"][-1] == 1.0


@pytest.mark.parametrize("vehicle", rda.vehicles.available())
def test_every_applicable_controller_offered(vehicle):
    p = TunerPage()
    p.picker.choose(vehicle)
    v = p.picker.vehicle
    assert p.kind.options == [n for n, c in rda.control.CONTROLLERS.items() if c.applies_to(v)[0]]
    start = rda.control.CONTROLLERS[p.kind.value].default_for(v)
    assert p.gains.gains() == tm.gains_of(start)
    assert not p.alert.visible, p.alert.object


def test_gain_sliders_read_gains_declaration():
    p = TunerPage()
    p.picker.choose("bluerov2_heavy")
    for name in ("PID", "NonlinearPID", "SlidingMode", "CascadeHeading"):
        p.kind.value = name
        cls = rda.control.CONTROLLERS[name]
        shown = [g for g in cls.GAINS if g.name in p.gains.sliders]
        assert [g.name for g in shown] == list(p.gains.sliders)
        for g in shown:
            for w, d in zip(p.gains.sliders[g.name], tm.gain_dofs(p.gains.base, g.name)):
                assert w.label == f"{g.name} {d} [{g.unit_for(d)}]"
                assert g.lower <= w.start and w.end <= g.upper
        assert not p.alert.visible, (name, p.alert.object)
        assert p.response is not None and type(p.gains.base).__name__ == name


def test_auto_tune_improves_and_loads_gains(page):
    page.duration.value = 60.0
    page.max_evaluations.value = 25
    page.tune_seed.value = 4
    asyncio.run(page.auto_tune())
    assert not page.alert.visible, page.alert.object
    out = page.tune_result
    assert not out["cancelled"] and out["n_evaluations"] <= 25
    assert out["final"] < out["initial"]
    # the same as rda.tuning.tune called directly
    direct = rda.tuning.tune(page.picker.vehicle, rda.control.PID.paper(), 60.0, PAPER, max_evaluations=25, seed=4)
    assert out["gains"] == tm.gains_of(direct.controller)
    assert page.gains.gains() == out["gains"]
    res = rda.simulate(page.picker.vehicle, 60.0, controller=direct.controller, setpoint=PAPER)
    assert_shows(page, res)
    assert_metrics_table(page, res)
    assert page.compare["label"] == "paper"
    assert "paper &rarr; tuned" in page.compare_pane.object
    assert 'data-cancelled="0"' in page.tune_status.object


def test_auto_tune_cancel(page):
    page.max_evaluations.value = 5000
    before = page.gains.gains()

    async def scenario():
        task = asyncio.ensure_future(page.auto_tune())
        t0 = time.perf_counter()
        while page._tune_job is None or page._tune_job.fraction <= 0.0:
            assert time.perf_counter() - t0 < 60
            await asyncio.sleep(0.05)
        assert page.tuning and not page.tune_cancel.disabled
        page.cancel_tune()
        await task
        return time.perf_counter() - t0
    elapsed = asyncio.run(scenario())
    assert elapsed < 30
    assert page.tune_result["cancelled"] and page.tune_result["n_evaluations"] < 5000
    assert page.gains.gains() == before
    assert 'data-cancelled="1"' in page.tune_status.object
    assert not page.tuning and page.tune_cancel.disabled


def test_auto_tune_refused_for_lqr(page):
    page.kind.value = "LQR"
    assert page.tune_button.disabled
    asyncio.run(page.auto_tune())
    assert page.alert.visible and "LQR cannot be auto-tuned" in page.alert.object


def test_cascade_heading_can_be_auto_tuned(page):
    page.kind.value = "CascadeHeading"
    assert not page.tune_button.disabled
    spec = page.tune_spec()
    assert spec.controller == "CascadeHeading"
    assert rda.tuning.tunable_gains(page.gains.base) == ("Kp_psi", "Kd_psi", "K_o", "K_v")


def test_robustness_monte_carlo_and_worst_case(page):
    page.n_samples.value = 12
    page.mc_seed.value = 3
    asyncio.run(page.run_monte_carlo())
    assert not page.mc_alert.visible, page.mc_alert.object
    out = page.monte_carlo_result
    bounds = {"M": 0.2, "D": 0.3, "g": 0.1, "C": rda.robustness.DEFAULT_BOUNDS["C"]}
    mc = rda.robustness.monte_carlo(page.picker.vehicle, rda.control.PID.paper(), 100.0, 12, bounds, 3,
                                    setpoint=PAPER)
    data = page.envelope.source.data
    np.testing.assert_array_equal(data["z_min"], mc.envelope("z")["min"])
    np.testing.assert_array_equal(data["z_max"], mc.envelope("z")["max"])
    np.testing.assert_array_equal(data["z_nom"], mc.nominal["z"])
    assert out["pass_rate"] == mc.pass_rate == 0.0 and out["n"] == 12
    assert "pass rate 0.0 %" in page.mc_status.object
    asyncio.run(page.run_worst_case())
    assert not page.mc_alert.visible, page.mc_alert.object
    wc = rda.robustness.worst_case(page.picker.vehicle, rda.control.PID.paper(), 100.0, bounds, setpoint=PAPER)
    np.testing.assert_array_equal(page.envelope.worst.data["z_worst"], wc.run["z"])
    assert "Worst case of 16 corners" in page.mc_status.object
    # a bad bound: named, previous envelope kept
    page.bound_widgets["D"].value = -1.0
    asyncio.run(page.run_monte_carlo())
    assert page.mc_alert.visible and "bound D" in page.mc_alert.object
    assert page.envelope.source.data["z_min"] is data["z_min"]


def test_monte_carlo_cancel_keeps_previous(page):
    page.n_samples.value = 10000   # several seconds of work: cancelled long before the end
    page.mc_seed.value = 1

    async def scenario():
        task = asyncio.ensure_future(page.run_monte_carlo())
        t0 = time.perf_counter()
        while not page.robust_running:
            assert time.perf_counter() - t0 < 60
            await asyncio.sleep(0.05)
        page.cancel_robust()
        await task
    asyncio.run(scenario())
    assert page.mc_alert.visible and page.mc_alert.alert_type == "warning"
    assert "cancelled" in page.mc_alert.object
    assert page.monte_carlo_result is None and len(page.envelope.source.data["t"]) == 0
    assert not page.robust_running and not page.mc_button.disabled


def test_exports(page):
    doc = tomllib.loads(page._export("toml").read())
    assert doc["controller"] == "PID" and doc["vehicle"] == "rrc_rov2"
    assert doc["gains"]["Kp"] == {"x": 11.0, "y": 11.0, "z": 9.0, "psi": 1.0}
    assert doc["setpoint"] == PAPER and doc["t_final"] == 100.0
    assert json.loads(page._export("json").read()) == doc
    res = rda.simulate(page.picker.vehicle, 100.0, controller=rda.control.PID.paper(), setpoint=PAPER)
    assert page._csv().read() == res.to_csv()


def test_sessions_independent():
    a, b = TunerPage(), TunerPage()
    a.apply_paper_preset()
    a.gains.slider("Kp", "z").value = 25.0
    assert b.gains.gains() != a.gains.gains()
    assert b.plots.source is not a.plots.source


def test_smooth_reference_shapes_the_live_response():
    import numpy as np

    import rda_core as rda
    from rda_app.components import tuner_model as tm
    from rda_app.pages.tuner import TunerPage
    page = TunerPage()
    page.apply_paper_preset()
    page.reference.value = "smooth"
    page.ref_omega.value = 0.3
    page.update()
    sp = page.setpoint()
    ref = tm.reference(sp, "smooth", 0.3)
    res = rda.simulate(page.picker.vehicle, page.t_final(), controller=page.controller(), setpoint=ref)
    # the set point plotted is the smooth reference, not a step
    z_d = res.inputs[:, 2]
    assert 0.0 < z_d[10] < z_d[-1] and z_d[-1] == pytest.approx(sp[2], rel=1e-3)
    shown = page.response.data
    np.testing.assert_allclose(shown["z_d"], z_d)
    np.testing.assert_allclose(shown["z"], res["z"])
    from rda_app.components.errors import InputError
    with pytest.raises(InputError, match="omega"):
        tm.reference(sp, "smooth", 0.0)


def test_superseded_response_never_reaches_the_plots(page):
    """As in a server: each change starts a "response" job; a newer one cancels the older, whose parts are dropped."""
    from rda_app.pages.tuner import SUPERSEDED
    shown = []
    show = page.plots.show
    page.plots.show = lambda data: (shown.append(data), show(data))
    runs = page.runs
    slow = page._spec()._replace(t_final=1e5)              # still running when the newer settings come
    page.gains.slider("Kp", "z").value = 20.0
    newer = page._spec()
    assert page.runs == runs + 1 and len(shown) == 1       # (outside a server the change ran at once)
    shown.clear()

    async def scenario():
        first = asyncio.ensure_future(page._run_response(slow))
        while page._response_job is None or page._response_job.state != "running":
            await asyncio.sleep(0.01)
        old = page._response_job
        await page._run_response(newer)
        await first
        return old
    warm = [w for w in jobs.pool().warm_workers(None) if w.kind == "response"]
    before = warm[0].jobs if warm else 0
    old = asyncio.run(scenario())
    assert old.state == "cancelled" and old.reason == SUPERSEDED
    warm = [w for w in jobs.pool().warm_workers(None) if w.kind == "response"]
    assert len(warm) == 1 and warm[0].jobs == before + 2   # both ran in the one warm worker, started once
    assert len(shown) == 1 and shown[0]["t"][-1] == 100.0   # only the newer run was drawn
    assert not page.alert.visible, page.alert.object        # superseding is not an error
    pid = rda.control.PID(Kp=[11, 11, 20, 1], Ki=[2, 4, 1, 2], Kd=[1, 1, 2, 1])
    res = rda.simulate(page.picker.vehicle, 100.0, controller=pid, setpoint=PAPER)
    assert_shows(page, res)
    assert page._csv().read() == res.to_csv()              # the CSV is of the shown run (made on demand)
    # a part of an older request that arrives late is dropped too
    stale = tm.response(page.picker.vehicle, rda.control.PID.paper(), 50.0, PAPER)
    page._show_part(page._response_seq - 1, stale)
    assert len(shown) == 1 and page.plots.source.data["t"][-1] == 100.0


def test_failed_response_job_shows_a_message_and_keeps_the_plots(page):
    from rda_app.runner import VehicleSource
    before = page.plots.source.data["z"]
    spec = page._spec()._replace(vehicle=VehicleSource("no_such_vehicle"))
    asyncio.run(page._run_response(spec))
    assert page.alert.visible and "no_such_vehicle" in page.alert.object
    assert "Traceback" not in page.alert.object
    assert page.plots.source.data["z"] is before
