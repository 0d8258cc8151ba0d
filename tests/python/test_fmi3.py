"""The FMI 3.0 FMUs (fmus/fmi3/, built by `cargo xtask fmu`) through fmpy, a second
implementation of an FMI 3.0 importer: validation, Co-Simulation and Model Exchange, and the
same numbers as the FMI 2.0 FMUs of the same model.

$FMU3_PATH and $STEERING_FMU3_PATH override the defaults; a missing FMU fails (never skips).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]


def _path(env: str, default: str) -> Path:
    path = Path(os.environ.get(env, ROOT / default))
    assert path.is_file(), f"{path} is missing: run `cargo xtask fmu` first"
    return path


def _fmu_fixture(env: str, default: str):
    return pytest.fixture(scope="module")(lambda: _path(env, default))


chassis3 = _fmu_fixture("FMU3_PATH", "fmus/fmi3/OscillatablePackChassis.fmu")
chassis2 = _fmu_fixture("FMU_PATH", "fmus/OscillatablePackChassis.fmu")
steering3 = _fmu_fixture("STEERING_FMU3_PATH", "fmus/fmi3/SteeringGenerator.fmu")
steering2 = _fmu_fixture("STEERING_FMU_PATH", "fmus/SteeringGenerator.fmu")


def test_fmpy_validates_both_fmi3_fmus_with_no_problem(chassis3, steering3):
    for fmu in (chassis3, steering3):
        assert validate_fmu(str(fmu)) == [], fmu


def test_the_fmi3_description_declares_what_the_binary_offers(chassis2, chassis3):
    md = read_model_description(str(chassis3))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    # fmpy's objects do not carry the derivative flags: read them from the file itself.
    import zipfile
    from xml.etree import ElementTree

    root = ElementTree.fromstring(zipfile.ZipFile(chassis3).read("modelDescription.xml"))
    for interface in ("CoSimulation", "ModelExchange"):
        flags = root.find(interface).attrib
        for flag in ("providesDirectionalDerivatives", "providesAdjointDerivatives", "canGetAndSetFMUState",
                     "canSerializeFMUState"):
            assert flags[flag] == "true", (interface, flag)
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["delta"].type == "Float64" and by_name["delta"].unit == "rad"
    assert by_name["delta"].displayUnit == "deg"
    assert by_name["dynamics"].type == "Enumeration"
    assert by_name["packStrokeExceeded"].type == "Boolean"
    assert len(md.derivatives) == 10 and len(md.eventIndicators) == 2
    # The same model: the token is the 2.0 FMU's GUID.
    assert md.instantiationToken == read_model_description(str(chassis2)).guid


def _steer_input(stop: float) -> np.ndarray:
    t = np.linspace(0.0, stop, 401)
    delta = np.radians(4.0) * np.sin(np.pi * t)
    return np.array(list(zip(t, delta)), dtype=[("time", np.float64), ("delta", np.float64)])


OUTPUTS = ["yawRate", "packAngle", "ay", "sideslip", "vy", "FyFront", "FyRear", "x", "y", "yaw"]


def _on_each(fmus, **experiment) -> list:
    """One experiment on each FMU: the runs differ only in the FMU (its FMI version)."""
    return [simulate_fmu(str(fmu), **experiment) for fmu in fmus]


def _steered_on_each(fmus, dynamics: int, stop: float, **interface) -> list:
    return _on_each(fmus, stop_time=stop, output_interval=0.01, input=_steer_input(stop),
                    start_values={"dynamics": dynamics, "vx": 25.0}, output=OUTPUTS, **interface)


@pytest.mark.parametrize("dynamics", [1, 2], ids=["linear", "nonlinear"])
def test_co_simulation_outputs_are_bit_identical_to_the_fmi2_fmu(chassis2, chassis3, dynamics):
    runs = _steered_on_each((chassis2, chassis3), dynamics, 4.0, fmi_type="CoSimulation")
    for name in OUTPUTS:
        assert np.array_equal(runs[0][name], runs[1][name]), name
    assert np.max(np.abs(runs[0]["yawRate"])) > 0.05, "the car turned"


@pytest.mark.parametrize("dynamics", [1, 2], ids=["linear", "nonlinear"])
def test_model_exchange_agrees_with_the_fmi2_fmu_under_the_same_solver(chassis2, chassis3, dynamics):
    runs = _steered_on_each((chassis2, chassis3), dynamics, 3.0, fmi_type="ModelExchange", solver="CVode",
                            relative_tolerance=1e-8)
    for name in OUTPUTS:
        scale = max(np.max(np.abs(runs[0][name])), 1e-12)
        assert np.max(np.abs(runs[0][name] - runs[1][name])) <= 1e-9 * scale, name


def test_co_simulation_against_model_exchange_of_the_fmi3_fmu(chassis3):
    # Two interfaces, two integrators (the exact zero-order hold of the linear mode against
    # CVODE), one model: they agree to the solver's tolerance.
    common = dict(stop_time=3.0, output_interval=0.01, start_values={"vx": 25.0}, output=["yawRate"])
    step = np.array([(0.0, 0.0), (0.5, 0.0), (0.5, np.radians(2.0)), (3.0, np.radians(2.0))],
                    dtype=[("time", np.float64), ("delta", np.float64)])
    cs = simulate_fmu(str(chassis3), fmi_type="CoSimulation", input=step, **common)
    me = simulate_fmu(str(chassis3), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-9,
                      input=step, **common)
    # ME's result has extra rows at events; compare at the communication points.
    late = cs["time"] > 1.0
    me_at_cs = np.interp(cs["time"][late], me["time"], me["yawRate"])
    assert np.max(np.abs(cs["yawRate"][late] - me_at_cs)) < 1e-5 * np.max(np.abs(cs["yawRate"]))


def test_steering_generator_outputs_are_bit_identical_to_the_fmi2_fmu(steering2, steering3):
    start = {"sineAmplitude": 0.05, "sineFrequency": 0.7, "stepAmplitude": 0.01}
    runs = _on_each((steering2, steering3), fmi_type="CoSimulation", stop_time=5.0, output_interval=0.001,
                    start_values=start, output=["delta"])
    assert np.array_equal(runs[0]["delta"], runs[1]["delta"])
    t = runs[1]["time"]
    after = t >= 0.5
    expected = 0.01 + 0.05 * np.sin(2 * np.pi * 0.7 * (t[after] - 0.5))
    assert np.max(np.abs(runs[1]["delta"][after] - expected)) < 1e-12, "the signal, as its formula says"
