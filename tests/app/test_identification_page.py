"""Identification page: the plotted sweep is rda.identification.frequency_response's; bad settings named."""

import asyncio

import numpy as np
import pytest

import rda_core as rda
from rda_app.pages.identification import BODE, IdentificationPage

SHORT = {"w_min": 0.1, "w_max": 1.0, "n_w": 3, "settle": 1, "cycles": 2}


def short_page(**changes):
    page = IdentificationPage()
    for name, value in {**SHORT, **changes}.items():
        getattr(page, name).value = value
    return page


def test_sweep_points_are_the_cores():
    page = short_page()
    assert page.input.value == "c_T1" and page.output.value == "u"
    asyncio.run(page.run())
    assert page.runs == 1 and not page.alert.visible, page.alert.text
    fra = rda.identification.frequency_response(
        rda.vehicles.load("rrc_rov2"), input="c_T1", output="u", omega=np.logspace(-1, 0, 3), amplitude=5.0,
        settle_cycles=1, cycles=2, noise=0.0, seed=0)
    data = page.source.data
    assert page.source.name == BODE
    np.testing.assert_allclose(data["w"], fra.omega, rtol=1e-15)
    np.testing.assert_allclose(data["re_m"] + 1j * np.asarray(data["im_m"]), fra.response, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(data["gm"], 20 * np.log10(np.abs(fra.response)), rtol=1e-9)
    np.testing.assert_allclose(data["pm"], np.degrees(np.unwrap(np.angle(fra.response))), rtol=1e-9, atol=1e-9)
    cmp = rda.identification.compare_with_linear(fra)
    np.testing.assert_allclose(data["gl"], 20 * np.log10(np.abs(cmp.model)), rtol=1e-12)
    assert 'data-runs="1"' in page.status.object and "c_T1" in page.status.object
    # a second sweep replaces the data of the same source (the browser's plot updates in place)
    page.noise.value = 1e-3
    asyncio.run(page.run())
    assert page.runs == 2 and page.source.name == BODE


@pytest.mark.parametrize("field, value, words", [
    ("n_w", 0, "Frequencies: must be between 1 and 200"),
    ("amplitude", 0.0, "Amplitude (input unit): must be > 0"),
    ("cycles", 0, "Measured cycles: must be between 1 and 1000"),
    ("w_min", 5.0, "Lowest frequency [rad/s]: must be below the highest"),
    ("noise", -1.0, "Output noise (std, output unit): must be between 0"),
    ("w_max", None, "Highest frequency [rad/s]: give a value"),
    ("amplitude", 1e300, "Amplitude (input unit): must be between 0 and 1e+07, got 1e+300"),
    ("trace_point", 9, "Correlator traces of point (1 = lowest frequency): must be between 1 and 3"),
])
def test_bad_settings_are_named_and_nothing_runs(field, value, words):
    page = short_page(**{field: value})
    asyncio.run(page.run())
    assert page.runs == 0 and not page.running
    assert words in page.alert.text, page.alert.text
    assert page.source.data["w"] == []


# ----------------------------------------------------------------------------- distortion, repeats, fit
def test_saturation_shows_its_describing_function_and_the_fit():
    page = short_page(saturation=2.0, repeats=3, noise=1e-4, n_poles=1, trace_point=2)
    asyncio.run(page.run())
    assert page.runs == 1 and not page.alert.visible, page.alert.text
    N = rda.identification.saturation_df(5.0, 2.0)
    assert f"N(A) = {N:.4g}" in page.notes.object
    data = page.source.data
    # the dashed line is N(A) times the model, and it is shown
    np.testing.assert_allclose(data["gp"], data["gl"] + 20 * np.log10(N), atol=1e-9)
    assert page._renderers["gp"].visible and page._renderers["gf"].visible
    assert np.all(np.asarray(data["ghi"]) > np.asarray(data["gm"]))         # 95 % bars from the 3 seeds
    phase_ci = np.asarray(page.part["phase_ci95"])
    np.testing.assert_allclose(np.asarray(data["phi"]) - data["pm"], phase_ci, rtol=1e-9)
    assert np.all(phase_ci > 0)
    assert np.all(np.isfinite(data["gf"])) and "Fitted transfer function" in page.notes.object
    # the points and the traces (point 2's, the first seed's) are the core's
    fra = rda.identification.frequency_response(
        rda.vehicles.load("rrc_rov2"), input="c_T1", output="u", omega=np.logspace(-1, 0, 3), amplitude=5.0,
        settle_cycles=1, cycles=2, noise=1e-4, seed=0, saturation=2.0, repeats=3, trace_point=1)
    np.testing.assert_allclose(data["re_m"] + 1j * np.asarray(data["im_m"]), fra.response, rtol=1e-9, atol=1e-12)
    tr = page.trace_source.data
    np.testing.assert_allclose(tr["R"], fra.trace().R, rtol=1e-9, atol=1e-12)
    assert tr["R"][-1] == pytest.approx(fra.samples[0, 1].real, abs=1e-12)
    assert tr["I"][-1] == pytest.approx(fra.samples[0, 1].imag, abs=1e-12)
    csv = page._csv().getvalue()
    assert csv.startswith("omega [rad/s],") and "fit gain [dB]" in csv.splitlines()[0]
    assert len(csv.strip().splitlines()) == 1 + SHORT["n_w"]
    # measured input: the describing function is divided out, the dashed line hidden
    saturated = np.asarray(data["gm"])
    page.measured_input.value = True
    asyncio.run(page.run())
    assert page.runs == 2 and not page._renderers["gp"].visible and "divides its describing" in page.notes.object
    np.testing.assert_allclose(page.source.data["gm"] - saturated, -20 * np.log10(N), atol=0.2)


# ----------------------------------------------------------------------------- damping fit
def _fit(panel):
    asyncio.run(panel.fit())
    return panel


def test_damping_fit_of_simulated_runs_recovers_the_vehicles_values():
    page = IdentificationPage()
    panel = page.damping
    panel.dof.value = "u"
    _fit(panel)
    assert panel.fits == 1 and not panel.job.message.visible, panel.job.message.text
    rows = {r["coefficient"]: r for r in panel.part["rows"]}
    assert set(rows) == {"X_u", "X_uu", "mass"}
    for name, true in (("X_u", -252.98), ("X_uu", -423.0), ("mass", 113.8)):
        assert rows[name]["true"] == true
        assert rows[name]["value"] == pytest.approx(true, rel=0.01)
        assert rows[name]["ci95 low"] < rows[name]["value"] < rows[name]["ci95 high"]
    src = panel.residual_source.data
    assert panel.residual_source.name == "rda-ident-residuals" and len(src["residual"]) == panel.part["windows"]
    assert set(src["run"]) == {0, 1, 2, 3}            # three steps and a free decay
    fit_csv = panel._fit_csv().getvalue()
    assert fit_csv.splitlines()[0].startswith("coefficient,value,std,ci95 low,ci95 high,true")
    log_csv = panel._log_csv().getvalue()
    assert log_csv.splitlines()[0] == "run,t [s],u [m/s],X [N]"
    # the simulated runs, uploaded back with the vehicle's mass, give the same damping
    panel.source_select.value = "upload"
    panel.upload.upload = {"serial": 1, "filename": "runs.csv", "size": len(log_csv), "text": log_csv}
    panel.mass_mode.value = "vehicle"
    _fit(panel)
    assert panel.fits == 2, panel.job.message.text
    rows = {r["coefficient"]: r for r in panel.part["rows"]}
    assert set(rows) == {"X_u", "X_uu"}
    assert rows["X_u"]["value"] == pytest.approx(-252.98, rel=0.01)
    assert "runs.csv" in panel.summary.object


HOSTILE = {
    "binary.csv": ("\x00\x01\x02\x03PK" * 100, "no column 't'"),
    "nan.csv": ("t,u,X\n0,0,1\n0.1,nan,1\n0.2,0.1,1\n", "column 'u', row 2"),
    "script.csv": ("t,<script>alert(1)</script>,X\n0,0,1\n", "no column 'u'"),
    "units.csv": ("t [s],u [km/h],X [N]\n0,0,1\n", "unit 'km/h'"),
    "twice.csv": ("t,u,u [m/s],X\n0,0,0,1\n", "both name 'u'"),
    "empty.csv": ("", "cannot read"),
}


@pytest.mark.parametrize("name", list(HOSTILE))
def test_hostile_uploads_get_a_message(name):
    text, words = HOSTILE[name]
    page = IdentificationPage()
    panel = page.damping
    panel.source_select.value = "upload"
    panel.upload.upload = {"serial": 1, "filename": f"<b>{name}</b>", "size": len(text), "text": text}
    assert "&lt;b&gt;" in panel.upload_status.pane.object             # the file name is shown as text
    _fit(panel)
    assert panel.fits == 0
    message = panel.job.message
    assert message.visible and words in message.text and "internal error" not in message.text, message.text
    assert "<script>" not in message.pane.object and "<b>" not in message.pane.object


def test_huge_upload_and_bad_settings_are_refused_before_any_work():
    page = IdentificationPage()
    panel = page.damping
    panel.source_select.value = "upload"
    huge = "t,u,X\n" + "0,0,0\n" * 60_000
    panel.upload.upload = {"serial": 1, "filename": "huge.csv", "size": len(huge), "text": huge}
    assert "too large" in panel.upload_status.text
    _fit(panel)
    assert "upload a file first" in panel.job.message.text
    panel.source_select.value = "simulation"
    panel.forces.value = "10, ten"
    _fit(panel)
    assert "item 2 ('ten') is not a number" in panel.job.message.text and panel.fits == 0
    panel.forces.value = ""
    panel.dt.value = 2.0
    _fit(panel)
    assert "Sampling interval [s]: must be between" in panel.job.message.text and panel.fits == 0


def test_plant_choice_offers_its_inputs():
    page = IdentificationPage()
    page.plant.value = "vehicle"
    assert page.input.options == list(rda.vehicles.load("rrc_rov2").input_names)
    page.plant.value = "pid"
    assert page.input.value == "x_d" and "xi_x" in page.output.options and not page.alert.visible
    assert page.spec().plant == "pid"
    page.plant.value = "thrusters"
    assert page.input.value == "c_T1"


def test_cancel_keeps_the_previous_results():
    page = short_page(n_w=3)
    asyncio.run(page.run())
    assert page.runs == 1
    before = dict(page.source.data)
    page.w_min.value, page.n_w.value, page.settle.value, page.cycles.value = 0.01, 20, 5, 10   # seconds of work

    first = page._job

    async def scenario():
        task = asyncio.ensure_future(page.run())
        while not task.done() and (page._job is first or page._job.fraction <= 0.0):
            await asyncio.sleep(0.02)                   # until the worker reports progress (an event)
        assert not task.done() and page.running and not page.cancel_button.disabled
        page.cancel()
        await task
    asyncio.run(scenario())
    assert page.runs == 1 and not page.running and page.cancel_button.disabled
    assert page.alert.visible and "Cancelled" in page.alert.text and "previous results are kept" in page.alert.text
    np.testing.assert_array_equal(page.source.data["gm"], before["gm"])


def test_two_sessions_keep_their_own_uploads_and_results():
    one, two = IdentificationPage(), IdentificationPage()
    one.damping.source_select.value = "upload"
    one.damping.upload.upload = {"serial": 1, "filename": "mine.csv", "size": 10, "text": "t,u,X\n"}
    assert one.damping._filename == "mine.csv" and two.damping._filename == ""
    assert two.damping.source_select.value == "simulation"
    assert one.source is not two.source and one.damping.residual_source is not two.damping.residual_source
