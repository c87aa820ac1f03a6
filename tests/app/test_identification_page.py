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
])
def test_bad_settings_are_named_and_nothing_runs(field, value, words):
    page = short_page(**{field: value})
    asyncio.run(page.run())
    assert page.runs == 0 and not page.running
    assert words in page.alert.text, page.alert.text
    assert page.source.data["w"] == []
