"""The closed loop of the PathFollower driver FMU and the chassis FMU (nonlinear mode): the SSP
of ssp/make_ssp.py in libcosim and in fmpy.ssp against the demo's own Jacobi loop
(demo/chassis_demo/lane_change.py) on each master's time grid, and the pass rule on synthetic
records.

The loop in the demo and the two masters must make the same calls with the same numbers: the
chassis steps over [t_k, t_k + h_k] with the driver's delta at t_k, the driver with the
chassis's pose at t_k. The same comparison with the driver's steer taken one step later
(no delay) fails, which the test checks too, so agreement is not vacuous."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from chassis_demo import lane_change
from chassis_demo.driver import ChassisFmu
from chassis_demo.paper import DEG

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "ssp"))

import make_ssp  # noqa: E402
import run_ssp  # noqa: E402
from test_cosimulation import assert_omsimulator_reads, fmpy_ssp_grid, libcosim_grid  # noqa: E402

SHORT = dataclasses.replace(make_ssp.LANE_CHANGE, name="DriverLaneChangeShort", stop_time=3.0)
# libcosim (libcosimpy 0.0.x) lists no FMI Enumeration variable ("No such variable:
# PathFollower:course") and so cannot set the chassis's `dynamics`: it runs the system in the
# default (linear) mode on the default course. Its comparison uses the system it can run.
SHORT_LIBCOSIM = dataclasses.replace(
    SHORT, name="DriverLaneChangeShortLinear",
    chassis={k: v for k, v in SHORT.chassis.items() if k != "dynamics"},
    driver={k: v for k, v in SHORT.driver.items() if k != "course"})
COMPARED = ("x", "y", "yaw", "yawRate", "sideslip")


def test_verdict_rules():
    ok = np.full(10, 0.5)
    calm = np.full(10, 2.0 * DEG)
    assert lane_change.verdict(ok, calm, True).passed
    assert not lane_change.verdict(ok, calm, False).passed, "the exit line must be reached"
    touched = ok.copy()
    touched[4] = 0.0
    assert "cone" in lane_change.verdict(touched, calm, True).reason
    spun = calm.copy()
    spun[3] = -11.0 * DEG
    assert "unstable" in lane_change.verdict(ok, spun, True).reason
    assert "unstable" in lane_change.verdict(touched, spun, True).reason, "the first failure is the reason"


@pytest.fixture(scope="module")
def lane_change_ssp(driver_fmu_file, fmu_file, tmp_path_factory):
    return make_ssp.write_ssp(SHORT, tmp_path_factory.mktemp("ssp") / "lane.ssp", driver_fmu_file, fmu_file)


@pytest.fixture(scope="module")
def lane_change_ssp_linear(driver_fmu_file, fmu_file, tmp_path_factory):
    return make_ssp.write_ssp(SHORT_LIBCOSIM, tmp_path_factory.mktemp("ssp") / "lane.ssp", driver_fmu_file, fmu_file)


@pytest.fixture(scope="module")
def loop(driver_fmu_file, chassis_fmu, tmp_path_factory):
    closed = lane_change.ClosedLoop(chassis_fmu.driver(), ChassisFmu(driver_fmu_file, unzip_dir=tmp_path_factory.mktemp("d")))
    yield closed
    closed.close()
    closed.chassis.close()


def reference(loop, grid, e, gauss_seidel: bool = False) -> dict:
    return loop.run(e.vx, e.chassis, e.driver, grid=grid.t, gauss_seidel=gauss_seidel)


def difference(master: dict, ours: dict) -> float:
    worst = 0.0
    for name in COMPARED:
        path = f"{make_ssp.CHASSIS}.{name}"
        worst = max(worst, float(np.max(np.abs(master[path] - ours[name][1:]))))
    return worst


def test_lane_change_ssd_is_valid_ssp_1_0(lane_change_ssp):
    import zipfile

    from fmpy.ssp import ssd as fmpy_ssd
    from lxml import etree

    with zipfile.ZipFile(lane_change_ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    fmpy_ssd.validate_tree(root, "SystemStructureDescription.xsd")
    for s in root.findall(".//ssv:ParameterSet", namespaces=fmpy_ssd.ns):
        fmpy_ssd.validate_tree(s, "SystemStructureParameterValues.xsd")
    assert len(root.findall(".//ssd:Component", namespaces=fmpy_ssd.ns)) == 2
    assert_omsimulator_reads(root)
    setup = run_ssp.read_setup(lane_change_ssp)
    assert setup.parameters["OscillatablePackChassis"]["dynamics"] == 2
    assert setup.parameters["PathFollower"]["course"] == 1


@pytest.mark.parametrize("master", ["libcosim", "fmpy.ssp"])
def test_masters_equal_the_demo_loop(master, lane_change_ssp, lane_change_ssp_linear, loop):
    run, grid_of, ssp, e = {"libcosim": (run_ssp.run_libcosim, libcosim_grid, lane_change_ssp_linear, SHORT_LIBCOSIM),
                            "fmpy.ssp": (run_ssp.run_fmpy_ssp, fmpy_ssp_grid, lane_change_ssp, SHORT)}[master]
    got = run(ssp)
    grid = grid_of(e.start_time, e.stop_time, e.step_size)
    np.testing.assert_array_equal(got["time"], grid.t[1:])
    ours = reference(loop, grid, e)
    d = difference(got, ours)
    print(f"{master} vs the demo's loop: max |difference| = {d:.3g}")
    # libcosim: 0 (the same calls with the same numbers). fmpy.ssp: 6e-12 m in x of some 80 m
    # (1e-13 relative), it sets each input connector by a call of its own.
    assert d <= 1e-10
    assert np.max(np.abs(got[f"{make_ssp.CHASSIS}.y"])) > 0.5, "the car really changes lanes"
    assert difference(got, reference(loop, grid, e, gauss_seidel=True)) > 1e-6, "without the delay it differs"


def test_libcosim_cannot_set_an_enumeration_by_any_route(lane_change_ssp, fmu_file):
    """Why libcosim runs the linear system: libcosim (libcosimpy 0.0.6) drops every FMI 2.0
    Enumeration variable from the model description it reads (fmi/v2/fmu.cpp: "Enumeration
    variable type not supported ... will be ignored"), and each of its setters resolves the
    value reference in that description. So neither the SSD's binding (an ssv:Integer, as
    written) nor an initial value or an override by value reference reaches `dynamics`. When
    a libcosim release sets Enumerations, this test fails and SHORT_LIBCOSIM can go."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    # From the SSD, libcosim loads the system but warns "SSP parameter set chassis: Invalid
    # system structure: No such variable: OscillatablePackChassis:dynamics" and the slave has
    # no such variable.
    from_ssd = CosimExecution.from_ssp_file(str(lane_change_ssp))
    chassis = from_ssd.slave_index_from_instance_name(make_ssp.CHASSIS)
    assert "dynamics" not in {v.name.decode() for v in from_ssd.slave_variables(chassis)}
    execution = CosimExecution.from_step_size(step_size=1_000_000)
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_file), instance_name="chassis"))
    dynamics = {v.name: v.valueReference for v in read_model_description(str(fmu_file)).modelVariables}["dynamics"]
    assert "dynamics" not in {v.name.decode() for v in execution.slave_variables(index)}
    assert not execution.integer_initial_value(index, dynamics, 2)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    assert not override.slave_integer_values(index, [dynamics], [2])
    # The route itself works, for a variable libcosim lists:
    mu = {v.name.decode(): v.reference for v in execution.slave_variables(index)}["mu"]
    assert execution.real_initial_value(index, mu, 0.8)
