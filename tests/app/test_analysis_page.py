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




#: script in markup form, in the vehicle's name and in its thruster names (the inputs of the analysed plant)
HOSTILE_NAME = "<img src=x onerror=alert(1)> ROV <script>alert(2)</script>"
HOSTILE_THRUSTERS = ["<img src=x onerror=alert(3)>", "<script>alert(4)</script>", "T3 <b>bold</b>", "T4 & co"]
#: what must never be markup in the report: every tag the payloads carry
TAGS = ("<img", "<script", "<b>bold")


def _hostile_rrc():
    text = rda.vehicles.builtin_path("rrc_rov2").read_text(encoding="utf-8")
    old_names = 'names = ["T1 port horizontal", "T2 starboard horizontal", "T3 inclined", "T4 inclined"]'
    assert 'name = "RRC ROV II"' in text and old_names in text
    text = text.replace('name = "RRC ROV II"', f"name = {json.dumps(HOSTILE_NAME)}", 1)
    return text.replace(old_names, f"names = {json.dumps(HOSTILE_THRUSTERS)}", 1)


def _strings(node, model=None):
    """Every (Bokeh model name, attribute, string) of a serialised Bokeh document."""
    if isinstance(node, dict):
        model = node.get("name", model) if node.get("type") == "object" else model
        for key, value in node.items():
            if isinstance(value, str):
                yield model, key, value
            else:
                yield from ((m, k if k != "attributes" else key, v) for m, k, v in _strings(value, model))
    elif isinstance(node, list):
        for value in node:
            yield from _strings(value, model)


def _report_parts(report):
    """(the report's HTML outside its script blocks, [markup of every Bokeh Div], [every other string
    of the embedded documents])."""
    import html
    import re
    blocks = re.findall(r'<script type="application/json"[^>]*>(.*?)</script>', report, flags=re.S)
    assert blocks, "no embedded Bokeh document"
    divs, others = [], []
    for block in blocks:
        for model, key, value in _strings(json.loads(html.unescape(block))):
            (divs if (model, key) == ("Div", "text") else others).append(value)
    outside = re.sub(r"<script\b.*?</script>", "", report, flags=re.S)
    return outside, divs, others


def test_report_escapes_the_vehicle_and_thruster_names():
    """A vehicle file's name and thruster names are data: in the HTML report (title, status, notes,
    tables) they are only ever escaped text, never tags; figure titles, axis factors and hover data
    (drawn as text by BokehJS) carry them as they are."""
    import html
    page = AnalysisPage()
    assert asyncio.run(page.picker.check_upload(_hostile_rrc(), "hostile.toml"))
    assert page.picker.vehicle.name == HOSTILE_NAME
    asyncio.run(page.run())
    assert not page.alert.visible, page.alert.object
    assert page.dashboard is not None and page.runs == 1
    inputs = page.dashboard.sys.input_labels
    hostile_inputs = [n for n in inputs if any(tag in n for tag in TAGS)]
    assert hostile_inputs, inputs  # the thruster names reached the analysed plant's input names
    outside, divs, others = _report_parts(page.report_html())
    assert not any(tag in outside for tag in TAGS)
    markup = "".join(divs)
    assert not any(tag in markup for tag in TAGS), [t for t in TAGS if t in markup]
    # present, escaped: the title, and every hostile input name in the status line and the tables
    assert f"<h1>RDA analysis: {html.escape(HOSTILE_NAME)}</h1>" in markup
    for name in hostile_inputs:
        assert html.escape(name) in markup, name
    assert any(name in s for s in others for name in hostile_inputs)  # the figures show the names as text
    assert not any(tag in page.status.object for tag in TAGS)
