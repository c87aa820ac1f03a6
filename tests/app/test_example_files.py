"""The example vehicle files in examples/ load with rda.vehicles.load and run in the app."""

from pathlib import Path

import pytest

import rda_core as rda

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_bluerov2_standard_loads_with_its_sources():
    rov = rda.vehicles.load(EXAMPLES / "bluerov2_standard.toml")
    assert rov.name == "BlueROV2 (standard, 6 thrusters)"
    assert len(rov.input_names) == 6 and rov.T.shape == (6, 6)
    assert tuple(rov.actuated_dofs) == ("u", "v", "w", "p", "r")
    provenance = rov.params.data["provenance"]
    assert "Wu" in provenance["source"] and "von Benzon" in provenance["thruster_source"]
    assert rov.M[0, 0] == pytest.approx(11.5 + 5.5)


def test_bluerov2_standard_closed_loop_reaches_set_point():
    rov = rda.vehicles.load(EXAMPLES / "bluerov2_standard.toml")
    pid = rda.control.PID.default_for(rov)
    assert pid.dofs == ("x", "y", "z", "phi", "psi")     # pitch is not actuated
    res = rda.simulate(rov, 60.0, controller=pid, setpoint=[0.5, 0, 1, 0, 0, 0.3])
    assert res["x"][-1] == pytest.approx(0.5, abs=0.01) and res["z"][-1] == pytest.approx(1.0, abs=0.01)
    assert res["psi"][-1] == pytest.approx(0.3, abs=0.01)


def test_bluerov2_standard_uploads_on_simulate(page, run):
    text = (EXAMPLES / "bluerov2_standard.toml").read_text(encoding="utf-8")
    assert page.picker.load_text(text, "bluerov2_standard.toml")
    assert page.picker.vehicle.name == "BlueROV2 (standard, 6 thrusters)"
    assert "PID" in page.pid.kind.options
    run(page)
    assert not page.alert.visible, page.alert.object
