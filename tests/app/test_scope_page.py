"""Scope page: runs (simulated here or uploaded CSVs) -> rda.scope.compare and the body <-> earth transforms shown;
hostile CSVs give a message and keep the runs."""

import asyncio
import math

import numpy as np
import pytest

import rda_core as rda
from rda_app.components import pipeline_scope as ps
from rda_app.pages.scope import ScopePage


@pytest.fixture
def scope():
    return ScopePage()


SETPOINT = (1.0, 0.0, 1.0, 0.0, 0.0, math.radians(30.0))


def core(controller, t_final=20.0, setpoint=SETPOINT):
    rov = rda.vehicles.load("rrc_rov2")
    return rda.simulate(rov, t_final, controller=rda.control.CONTROLLERS[controller].default_for(rov),
                        setpoint=list(setpoint))


def add(scope, controller):
    scope.controller.value = controller
    scope.inputs["t_final"].value = 20.0
    asyncio.run(scope.add_run())
    assert scope.add_job.state == "done", scope.add_job.message.text


def test_compare_two_session_runs_is_the_cores(scope):
    add(scope, "NonlinearPID")
    add(scope, "PIDSlidingMode")
    upload_text = core("SlidingMode").to_csv()
    assert asyncio.run(scope.check_upload(upload_text, "sliding.csv"))
    assert [lab.split(" on ")[0] for lab, _ in scope.runs[:2]] == ["NonlinearPID", "PIDSlidingMode"]
    assert scope.runs[2][0] == "sliding.csv" and "added" in scope.upload_message.text
    scope.dofs.value = ["x", "psi"]
    scope.reference.value = 1
    scope.frame_run.value = 2
    asyncio.run(scope.compare())
    assert scope.compare_job.state == "done", scope.compare_job.message.text
    out = scope.result
    a, b, c = core("NonlinearPID"), core("PIDSlidingMode"), core("SlidingMode")
    cmp = rda.scope.compare([a, b, c], dofs=("x", "psi"), reference=1, t=np.asarray(out["t"]))
    np.testing.assert_allclose(out["values"]["x"], cmp.values["x"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(out["values"]["psi"], np.degrees(cmp.values["psi"]), rtol=1e-9, atol=1e-7)
    np.testing.assert_allclose(out["differences"]["x"][0], a_minus_b := cmp.differences["x"][0], atol=1e-9)
    assert np.max(np.abs(a_minus_b)) > 1e-3            # the runs differ: the difference plot is not trivial
    assert out["units"] == {"x": "m", "psi": "deg"}
    row = next(r for r in out["metrics"] if r["dof"] == "x" and r["run"].startswith("NonlinearPID"))
    assert row["max_diff"] == pytest.approx(cmp.difference_metrics[0]["x"]["max"], rel=1e-9)
    # the page shows it: one overlay and one difference plot per DOF, the metrics, the frames
    assert len(scope.plots.objects) == 4 and 'data-dof="psi"' in scope.metrics.object
    # body <-> earth of the uploaded run: the core's transforms, and a round trip at rounding level
    f = out["frames"]
    assert f["label"] == "sliding.csv" and f["samples"] == len(c.t)
    k = np.round(np.linspace(0, len(c.t) - 1, len(f["t"]))).astype(int)
    np.testing.assert_allclose(f["velocity"]["earth"], rda.scope.velocities_to_earth(c)[k, :3], atol=1e-9)
    np.testing.assert_allclose(f["force"]["earth"], rda.scope.forces_to_earth(c)[k, :3], atol=1e-7)
    assert f["velocity"]["round_trip"] < 1e-12 and f["force"]["round_trip"] < 1e-9
    assert not scope.download.disabled and scope.comparisons == 1


@pytest.mark.parametrize("name, text, match", [
    ("<img src=x onerror=alert(1)>.csv", "t [s],x [m]\n0,1\n1,2\n", "no eta columns"),
    ("garbage.csv", "hello\n\x00\x01\n1,2\n", "is not 'name [unit]'"),
    ("short.csv", "t [s]\n", "at least 2 rows"),
    ("nan.csv", "t [s],x [m],y [m],z [m],phi [rad],theta [rad],psi [rad]\n0,0,0,0,0,0,0\n1,nan,0,0,0,0,0\n",
     "not finite"),
    ("back.csv", "t [s],x [m],y [m],z [m],phi [rad],theta [rad],psi [rad]\n1,0,0,0,0,0,0\n0,1,0,0,0,0,0\n",
     "increasing"),
])
def test_hostile_csv_gives_a_message_and_keeps_the_runs(scope, name, text, match):
    good = core("NonlinearPID", t_final=5.0).to_csv()
    assert asyncio.run(scope.check_upload(good, "good.csv"))
    assert not asyncio.run(scope.check_upload(text, name))
    assert match in scope.upload_message.text and scope.upload_message.kind == "danger"
    assert [lab for lab, _ in scope.runs] == ["good.csv"]
    assert "<img" not in scope.runs_pane.object and "<img" not in scope.upload_message.pane.object


def test_compare_refuses_nothing_to_compare_and_bad_fields(scope):
    asyncio.run(scope.compare())
    assert scope.compare_job.state == "failed" and "Add at least one run" in scope.compare_job.message.text
    scope.inputs["t_final"].value = 1e9
    asyncio.run(scope.add_run())
    assert "Duration [s]: must be between 1 and 600" in scope.add_job.message.text and scope.runs == []
    with pytest.raises(rda.RDAError, match="do not overlap"):
        early, late = core("NonlinearPID", t_final=2.0).to_csv(), core("NonlinearPID", t_final=2.0).to_csv()
        late = "\n".join([late.splitlines()[0]] + [",".join([repr(float(r.split(",")[0]) + 10.0)] + r.split(",")[1:])
                                                   for r in late.splitlines()[1:]]) + "\n"
        next(ps.compare_job([("a", early), ("b", late)], ("x",)))
