"""The Analysis page: choices -> rda_core calls -> displayed figures and exports."""

import asyncio
import json

import numpy as np
import pytest

import rda_core as rda
from rda_app.components import analysis_plots as ap
from rda_app.pages.analysis import AnalysisPage, compute


def _bokeh_models(page):
    from bokeh.model import Model
    from bokeh.models import ColumnDataSource
    sources = []
    for obj in page.body.select():
        model = getattr(obj, "object", None)
        if isinstance(model, Model):
            sources += list(model.select({"type": ColumnDataSource}))
    return sources


@pytest.mark.parametrize("name", rda.vehicles.available())
def test_dashboard_for_every_vehicle(name):
    page = AnalysisPage()
    page.picker.choose(name)
    asyncio.run(page.run())
    assert not page.alert.visible, page.alert.object
    d = page.dashboard
    assert d is not None and page.runs == 1
    # the pole-zero map shows exactly the core's poles
    lin = rda.linearize(rda.build_plant(page.picker.vehicle))
    poles = np.sort_complex(np.linalg.eigvals(lin.sys.A))
    np.testing.assert_allclose(np.sort_complex([m.pole for m in d.modes] +
                                               [m.pole.conjugate() for m in d.modes if m.pole.imag > 0]), poles,
                               atol=1e-9)
    assert len(_bokeh_models(page)) >= 3
    html = page.report_html()
    assert html.startswith("<!DOCTYPE html>") and "Bokeh" in html and "cdn.bokeh.org" not in html


def test_rrc_plants_and_operating_points():
    rov = rda.vehicles.load("rrc_rov2")
    d, _ = compute(rov, "allocation", "default", 0.0)
    assert d.sys.input_labels == ["X_d", "Y_d", "Z_d", "N_d"]
    assert all(b.row_dominant for b in d.gershgorin)  # allocation decouples the DOFs
    d, _ = compute(rov, "pid", "default", 0.0)
    assert d.sys.input_labels == ["x_d", "y_d", "z_d", "psi_d"] and all(m.stable for m in d.modes)
    d, _ = compute(rov, "thrusters", "surge", 0.3)
    assert d.x0[0] == pytest.approx(0.3)
    doc = json.loads(d.to_json())
    assert doc["A"]["rows"][0] == "u" and len(doc["A"]["values"]) == 16


def test_bad_operating_point_shows_message_and_keeps_dashboard():
    page = AnalysisPage()
    asyncio.run(page.run())
    first = page.dashboard
    page.point.value = "surge"
    page.speed.value = 3.0  # far beyond the thrusters
    asyncio.run(page.run())
    assert page.alert.visible and "Analysis: no trim found" in page.alert.object
    assert page.dashboard is first


@pytest.mark.parametrize("name", ["dsrv", "nps_auv"])
def test_fin_vehicles_offer_only_their_own_plant_and_points(name):
    page = AnalysisPage()
    page.picker.choose(name)
    plants = list(page.plant.options.values())
    assert plants == ["vehicle"]
    points = set(page.point.options.values())
    assert "hover" not in points and "default" in points
    assert ("surge" in points) == (name == "nps_auv")   # the DSRV has no surge state


def test_rov_plants_and_points_follow_the_vehicle():
    page = AnalysisPage()
    page.picker.choose("rrc_rov2")
    assert set(page.plant.options.values()) == {"thrusters", "allocation", "vehicle", "pid"}
    page.plant.value = "pid"
    assert list(page.point.options.values()) == ["default"]   # a closed loop sits at its set point
    page.plant.value = "thrusters"
    assert set(page.point.options.values()) == {"default", "hover", "surge"}
    page.point.value = "hover"
    page.picker.choose("dsrv")
    assert page.plant.value == "vehicle" and page.point.value == "default"


def test_nps_auv_dashboard_names_the_bow_plane_dependency():
    page = AnalysisPage()
    page.picker.choose("nps_auv")
    asyncio.run(page.run())
    assert not page.alert.visible, page.alert.object
    d = page.dashboard
    assert d.normal_rank.rank == 4
    notes = ap.notes_html(d)
    assert "normal rank 4" in notes and "delta_bp_c and delta_bs_c act only as their sum" in notes
    ranks = ap.ranks_table(d).set_index("quantity")["value"]
    assert ranks["normal rank of G(s)"].startswith("4 of 5") and ranks["condition number (lowest omega)"] == \
        "infinite (rank deficient)"
    assert "Condition number: infinite" in ap.condition_html(d)
    assert set(ap.zeros_table(d)["kind"]) <= {"transmission (reduced model)", "decoupling"}
    html = page.report_html()
    assert "act only as their sum" in html


def test_dsrv_ranks_table_names_the_uncontrollable_x():
    page = AnalysisPage()
    page.picker.choose("dsrv")
    asyncio.run(page.run())
    ranks = ap.ranks_table(page.dashboard).set_index("quantity")["value"]
    assert ranks["controllable (staircase)"] == "4 of 5"
    assert ranks["uncontrollable modes"].split(":")[1].strip().startswith("x ")

