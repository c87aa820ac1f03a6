"""The 3-D view in a real browser (Pipeline page): the trajectory drawn is the run's, the vehicle is posed by its
attitude, the time slider moves it, nothing is loaded from the internet (three.js from ``static/vendor/``).

Uses the shared ``open_app`` fixture (fails on console errors/warnings and external requests); waits for events
(the view's ``data-serial`` / ``data-index``), never fixed sleeps.
"""

import math

import numpy as np
import pytest
from test_pipeline_ui import enter, wait_frames, wait_pipe_length, wait_runs
from test_pipeline_ui import pipeline as pipeline_page
from waiting import EVENT_TIMEOUT_MS

import rda_core as rda
from rda_app.components.view3d_data import shown_indices

pytestmark = pytest.mark.browser
G = rda.guidance

#: NED -> three.js (X east, Y up, Z south): the proper rotation the view draws with
P = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])

READ = """el => { const v = el.rdaView; const a = Array.from(v.track.geometry.attributes.position.array);
  const m = v.vehicle.matrix.elements;   // column-major
  return {track: a, origin: v.origin, index: v.index(), matrix: Array.from(m), ready: v.ready,
          pipe: Array.from(v.pipe.geometry.attributes.position.array),
          svg: el.querySelectorAll('svg path').length}; }"""


def ned(flat, origin):
    """Positions of a three.js line back in NED (north, east, down)."""
    X = np.asarray(flat, dtype=float).reshape(-1, 3)
    return np.column_stack([-X[:, 2] + origin[0], X[:, 0] + origin[1], -X[:, 1] + origin[2]])


pipeline = pipeline_page


def test_view3d_draws_the_runs_trajectory_and_attitude(pipeline):
    page = pipeline
    enter(page, "length", 20)
    wait_pipe_length(page, 20.0)
    enter(page, "duration", 100)
    page.locator(".rda-pipeline-run button").first.click()
    wait_runs(page, 1)
    view = page.locator(".rda-view3d[data-serial='1']")
    view.wait_for(timeout=EVENT_TIMEOUT_MS)
    wait_frames(page)
    got = view.evaluate(READ)
    rov = rda.vehicles.load("rrc_rov2")
    pipe = G.Pipeline.straight(20.0, depth=5.0)
    los = G.LineOfSight(pipe, lookahead=3.0, speed=0.2, integral=0.5)      # the page's defaults
    res = rda.simulate(rov, 100.0, controller=rda.control.NonlinearPID.default_for(rov), guidance=los,
                       current=rda.Current(0.2, math.radians(90.0)))
    k = shown_indices(len(res.t))
    assert got["ready"] and int(view.get_attribute("data-points")) == len(k) == len(res.t)   # 100 s: all shown
    # the trajectory's points are the run's (float32 geometry relative to the drawing's centre)
    np.testing.assert_allclose(ned(got["track"], got["origin"]), res.eta[k, :3], rtol=0, atol=2e-5)
    _, pts = pipe.sample(200)
    np.testing.assert_allclose(ned(got["pipe"], got["origin"])[[0, -1]], pts[[0, -1]], atol=2e-5)
    # depth is drawn downwards: the pipe (5 m deep) is below the start at the surface on three.js's Y axis
    assert ned(got["pipe"], got["origin"])[0, 2] > ned(got["track"], got["origin"])[0, 2]
    assert got["svg"] > 0
    # the slider poses the vehicle at a sample: position and attitude are the run's there (P R(phi, theta, psi))
    i = len(res.t) // 2
    view.locator(".rda-view3d-time").fill(str(i))
    page.locator(f".rda-view3d[data-index='{i}']").wait_for(timeout=EVENT_TIMEOUT_MS)
    got = view.evaluate(READ)
    M = np.asarray(got["matrix"]).reshape(4, 4).T
    phi, theta, psi = res.eta[i, 3:]
    np.testing.assert_allclose(M[:3, :3], P @ rda.kinematics.Rzyx(phi, theta, psi), atol=1e-6)
    np.testing.assert_allclose(ned(M[:3, 3], got["origin"])[0], res.eta[i, :3], atol=2e-5)
    assert abs(psi) > 0.2          # the cross current made the vehicle crab: the check above is not trivial
    assert f"{res.t[i]:.1f} s" in view.locator(".rda-view3d-clock").inner_text()
    # Play advances the vehicle along the run
    view.locator(".rda-view3d-play").click()
    page.locator(f".rda-view3d:not([data-index='{i}'])").wait_for(timeout=EVENT_TIMEOUT_MS)
    view.locator(".rda-view3d-play").click()
