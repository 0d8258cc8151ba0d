"""System co-simulation: the SteeringGenerator FMU steers the OscillatablePackChassis FMU
through an SSP (ssp/make_ssp.py), run by two real masters, libcosim (libcosimpy) and fmpy.ssp,
and compared with the chassis run alone under fmpy with the steering computed here in closed
form.

The comparison accounts exactly for what a fixed-step Jacobi master does (ssp/run_ssp.py): in
the macro step [t_k, t_k + h_k] the chassis steps with the generator's output at t_k, held; the
value f(t_k + h_k) that the generator computes in that same macro step reaches the chassis one
step later. So the standalone reference sets delta = f(t_k) before doStep(t_k, h_k), on the very
time grid the master used (libcosim: integer nanoseconds, t_k = k h_ns / 1e9 and h_k = t_(k+1) -
t_k; fmpy.ssp: t_(k+1) = t_k + h accumulated in floating point). For the first step, libcosim
has propagated f(t_0) during initialization, while fmpy.ssp starts every connector at 0.0. With
that, both sides do the same floating-point operations, and they agree to 1e-12; the same
comparison without the one-step delay, or with the other master's first input, fails by orders of
magnitude more, which the tests check too.

FMUs: $FMU_PATH (default fmus/OscillatablePackChassis.fmu) and $STEERING_FMU_PATH (default
fmus/SteeringGenerator.fmu). A missing FMU fails the tests that need it, with a message.
"""

from __future__ import annotations

import dataclasses
import math
import re
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from lxml import etree

REPO_ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO_ROOT / "ssp"))

import make_ssp  # noqa: E402
import run_ssp  # noqa: E402

TOL = 1e-12
DEG = math.pi / 180.0
OUTPUTS = list(make_ssp.CHASSIS_OUTPUTS)


# --------------------------------------------------------------------------------------------
# FMUs
# --------------------------------------------------------------------------------------------


class Slave:
    """One FMU2Slave instance of an extracted FMU, by variable name."""

    def __init__(self, fmu: Path, unzip_dir: Path, name: str):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(unzip_dir),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def start(self, start_time: float, values: dict[str, float]) -> None:
        self.fmu.setupExperiment(startTime=start_time)
        if values:
            self.fmu.setReal([self.vr[n] for n in values], list(values.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, names: list[str]) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


@pytest.fixture(scope="session")
def chassis_dir(fmu_file, tmp_path_factory) -> Path:
    return Path(extract(str(fmu_file), unzipdir=tmp_path_factory.mktemp("chassis")))


@pytest.fixture(scope="session")
def steering_dir(steering_fmu_file, tmp_path_factory) -> Path:
    return Path(extract(str(steering_fmu_file), unzipdir=tmp_path_factory.mktemp("steering")))


@pytest.fixture(scope="session")
def steering_defaults(steering_fmu_file) -> dict[str, float]:
    """The generator's parameter start values, as its model description declares them."""
    md = read_model_description(str(steering_fmu_file))
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}


# --------------------------------------------------------------------------------------------
# The steering signal in closed form, written from the FMU's documented formula
# --------------------------------------------------------------------------------------------


def steering(p: dict[str, float], t: float) -> float:
    """delta(t) of SteeringGenerator for parameters p (all of them, SI units)."""
    tau = t - p["startTime"]
    delta = p["offset"]
    # The step counts as reached within 1e-9 max(1, |startTime|) before it (documented).
    if tau >= -1e-9 * max(1.0, abs(p["startTime"])):
        delta += p["stepAmplitude"]
    if tau > 0.0:
        delta += p["rampAmplitude"] * min(tau / p["rampDuration"], 1.0)
        delta += p["sineAmplitude"] * math.sin(2.0 * math.pi * p["sineFrequency"] * tau)
        f0, f1, d = p["chirpStartFrequency"], p["chirpEndFrequency"], p["chirpDuration"]
        if tau <= d:
            cycles = f0 * tau + (f1 - f0) * tau * tau / (2.0 * d)
        else:
            cycles = (f0 + f1) * d / 2.0 + f1 * (tau - d)
        delta += p["chirpAmplitude"] * math.sin(2.0 * math.pi * cycles)
        # Sine with dwell: a sine of period P to three quarters, the trough held for D, the
        # last quarter, then 0; its amplitude is a steering-wheel angle.
        f, dwell = p["sineWithDwellFrequency"], p["dwellTime"]
        period = 1.0 / f
        if tau < 0.75 * period:
            shape = math.sin(2.0 * math.pi * f * tau)
        elif tau < 0.75 * period + dwell:
            shape = -1.0
        elif tau < period + dwell:
            shape = math.sin(2.0 * math.pi * f * (tau - dwell))
        else:
            shape = 0.0
        delta += p["sineWithDwellAmplitude"] / p["steeringRatio"] * shape
    return delta


# --------------------------------------------------------------------------------------------
# Time grids of the two masters, and the chassis alone on such a grid
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Grid:
    """Communication points t_0 ... t_N and the step sizes h_0 ... h_(N-1) a master passes to
    doStep(t_k, h_k)."""

    t: np.ndarray
    h: np.ndarray


def libcosim_grid(start: float, stop: float, h: float) -> Grid:
    """libcosim counts integer nanoseconds: t_k = (start + k h) [ns] / 1e9, and passes the step
    as h_k = t_(k+1) - t_k in double (cosim::to_double_duration)."""
    h_ns = round(h * run_ssp.NANOSECONDS)
    start_ns = round(start * run_ssp.NANOSECONDS)
    n = (round(stop * run_ssp.NANOSECONDS) - start_ns) // h_ns
    t = np.array([(start_ns + k * h_ns) / run_ssp.NANOSECONDS for k in range(n + 1)])
    return Grid(t, np.diff(t))


def fmpy_ssp_grid(start: float, stop: float, h: float) -> Grid:
    """fmpy.ssp: `while time < stop: doStep(time, h); time += h`, the same h every step."""
    times = [start]
    while times[-1] < stop:
        times.append(times[-1] + h)
    return Grid(np.array(times), np.full(len(times) - 1, h))


def standalone(chassis_dir: Path, fmu_file: Path, grid: Grid, delta: np.ndarray, vx: float) -> dict:
    """The chassis alone: delta[k] set before doStep(t_k, h_k); outputs read after each step,
    at t_1 ... t_N."""
    slave = Slave(fmu_file, chassis_dir, "chassis-alone")
    try:
        slave.start(grid.t[0], {"vx": vx})
        rows = np.empty((grid.h.size, len(OUTPUTS)))
        vr_delta = [slave.vr["delta"]]
        for k, h in enumerate(grid.h):
            slave.fmu.setReal(vr_delta, [delta[k]])
            slave.fmu.doStep(currentCommunicationPoint=grid.t[k], communicationStepSize=h)
            rows[k] = slave.get(OUTPUTS)
    finally:
        slave.close()
    return {"time": grid.t[1:], **{n: rows[:, i] for i, n in enumerate(OUTPUTS)}}


def max_difference(a: dict, b: dict) -> float:
    """Largest |difference| of the chassis outputs; a master's result names them by path."""
    assert a["time"].size == b["time"].size, (a["time"].size, b["time"].size)

    def series(r: dict, n: str) -> np.ndarray:
        return r[n] if n in r else r[f"{make_ssp.CHASSIS}.{n}"]

    return max(float(np.max(np.abs(series(a, n) - series(b, n)))) for n in OUTPUTS)


# --------------------------------------------------------------------------------------------
# Experiments
# --------------------------------------------------------------------------------------------

STEP = make_ssp.MANOEUVRES["step"]
SINE = make_ssp.MANOEUVRES["sine"]
# An offset makes f(t_0) != 0, so the first step tells the masters' initializations apart.
OFFSET_SINE = dataclasses.replace(
    SINE, name="SteeringOffsetSineChassis", steering={**SINE.steering, "offset": 0.5 * DEG}, stop_time=2.0
)
EXPERIMENTS = {"step": STEP, "sine": SINE}


@pytest.fixture(scope="session")
def build_ssp(steering_fmu_file, fmu_file, tmp_path_factory):
    """Builds (once) the SSP of an experiment from the FMUs under test."""
    built: dict[str, Path] = {}

    def build(e: make_ssp.Experiment) -> Path:
        if e.name not in built:
            out = tmp_path_factory.mktemp("ssp") / f"{e.name}.ssp"
            built[e.name] = make_ssp.write_ssp(e, out, steering_fmu_file, fmu_file)
        return built[e.name]

    return build


@dataclasses.dataclass
class Case:
    experiment: make_ssp.Experiment
    params: dict[str, float]
    grid: Grid

    def samples(self, shift: int = 0, first: float | None = None) -> np.ndarray:
        """f at the grid's points, held over each step: u_k = f(t_(k+shift)); `first`
        replaces u_0."""
        t = self.grid.t
        u = np.array([steering(self.params, t[min(k + shift, t.size - 1)]) for k in range(t.size - 1)])
        if first is not None:
            u[0] = first
        return u


def case(e: make_ssp.Experiment, defaults: dict, grid_of) -> Case:
    return Case(e, {**defaults, **e.steering}, grid_of(e.start_time, e.stop_time, e.step_size))


def assert_omsimulator_reads(root) -> None:
    """What OMSimulator's SSD import needs, read from its sources (src/OMSimulatorLib: System,
    ComponentFMUCS, Values; it cannot be run here): a System-level annotation of type
    org.openmodelica naming its fixed-step master, without which the import stops with
    "[NewSystem] internal error" (its issues 1094, 1318); the Component type written out as
    the FMU type (it skips a Component without one); no Annotations inside a Component (an import error there); parameter values
    only as ssv:Real, ssv:Integer, ssv:Boolean or ssv:String; plain identifiers as names (a
    hyphen is refused, its issue 751)."""
    from fmpy.ssp import ssd as fmpy_ssd

    ns = {**fmpy_ssd.ns, "oms": make_ssp.NS_OMS}
    system = root.find("ssd:System", namespaces=ns)
    assert system[-1].tag == f"{{{ns['ssd']}}}Annotations", "the System's annotation comes last"
    annotation = system.find("ssd:Annotations/ssc:Annotation", namespaces=ns)
    assert annotation.get("type") == "org.openmodelica"
    master = annotation.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", namespaces=ns)
    assert master.get("description") == "oms-ma"
    osp_step = root.find(".//osp:FixedStepAlgorithm", namespaces={"osp": make_ssp.NS_OSP}).get("baseStepSize")
    assert float(master.get("stepSize")) == float(osp_step), "both masters step alike"
    components = root.findall(".//ssd:Component", namespaces=ns)
    assert [c.get("type") for c in components] == ["application/x-fmu-sharedlibrary"] * len(components)
    assert all(c.find("ssd:Annotations", namespaces=ns) is None for c in components)
    values = root.findall(".//ssv:Parameter/*", namespaces=ns)
    assert values and {etree.QName(v).localname for v in values} <= {"Real", "Integer", "Boolean", "String"}
    names = [root.get("name"), system.get("name")] + [c.get("name") for c in components]
    assert all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", n) for n in names), names


# --------------------------------------------------------------------------------------------
# Tests
# --------------------------------------------------------------------------------------------


def test_ssd_is_valid_ssp_1_0(build_ssp):
    """The SSD validates against the SSP 1.0 schema that fmpy ships, its inline parameter sets
    against SystemStructureParameterValues.xsd, and it uses the SSP 1.0 namespaces."""
    from fmpy.ssp import ssd as fmpy_ssd

    ssp = build_ssp(STEP)
    with zipfile.ZipFile(ssp) as z:
        names = sorted(z.namelist())
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    assert names == ["SystemStructure.ssd", "resources/OscillatablePackChassis.fmu", "resources/SteeringGenerator.fmu"]
    assert root.nsmap["ssd"] == "http://ssp-standard.org/SSP1/SystemStructureDescription"
    assert root.nsmap["ssc"] == "http://ssp-standard.org/SSP1/SystemStructureCommon"
    assert root.nsmap["ssv"] == "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    assert root.get("version") == "1.0"
    fmpy_ssd.validate_tree(root, "SystemStructureDescription.xsd")
    assert len(root.findall(".//ssd:Component", namespaces=fmpy_ssd.ns)) == 2
    assert_omsimulator_reads(root)
    sets = root.findall(".//ssv:ParameterSet", namespaces=fmpy_ssd.ns)
    assert len(sets) == 2
    for s in sets:
        fmpy_ssd.validate_tree(s, "SystemStructureParameterValues.xsd")
    connection = root.find(".//ssd:Connection", namespaces=fmpy_ssd.ns)
    assert dict(connection.attrib) == {
        "startElement": "SteeringGenerator",
        "startConnector": "delta",
        "endElement": "OscillatablePackChassis",
        "endConnector": "delta",
    }
    setup = run_ssp.read_setup(ssp)
    assert (setup.start_time, setup.stop_time, setup.step_size) == (0.0, 5.0, 1e-3)
    assert setup.parameters["OscillatablePackChassis"] == {"vx": pytest.approx(80 / 3.6, rel=1e-15)}
    assert "vx" not in dict(setup.connectors["OscillatablePackChassis"]), "fmpy.ssp would set it to 0 each step"


@pytest.mark.parametrize(
    "parameters",
    [
        {"stepAmplitude": 2 * DEG, "startTime": 0.3, "offset": -0.1 * DEG},
        {"rampAmplitude": 3 * DEG, "rampDuration": 0.25, "startTime": 0.2},
        {"sineAmplitude": 1.5 * DEG, "sineFrequency": 1.7, "startTime": 0.1},
        {"chirpAmplitude": DEG, "chirpStartFrequency": 0.2, "chirpEndFrequency": 6.0, "chirpDuration": 1.5, "startTime": 0.05},
        {"stepAmplitude": DEG, "sineAmplitude": 0.2 * DEG, "chirpAmplitude": 0.1 * DEG, "rampAmplitude": -DEG},
        {"sineWithDwellAmplitude": 90 * DEG, "startTime": 0.4},
        {"sineWithDwellAmplitude": -60 * DEG, "sineWithDwellFrequency": 1.1, "dwellTime": 0.3, "steeringRatio": 12.0},
    ],
    ids=["step", "ramp", "sine", "chirp", "sum", "sine-with-dwell", "sine-with-dwell-own"],
)
def test_generator_output_is_the_closed_form_at_each_communication_point(
    steering_fmu_file, steering_dir, steering_defaults, parameters
):
    """The packaged generator, stepped by 1 ms and then 7 ms (variable steps): delta read after
    each step is f(t) at that communication point, to rounding."""
    p = {**steering_defaults, **parameters}
    slave = Slave(steering_fmu_file, steering_dir, "generator")
    try:
        slave.start(0.0, parameters)
        assert slave.get(["delta"])[0] == pytest.approx(steering(p, 0.0), abs=1e-15)
        t, worst, values = 0.0, 0.0, []
        for k in range(1200):
            h = 1e-3 if k < 600 else 7e-3
            slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            got, wheel = slave.get(["delta", "steeringWheelAngle"])
            values.append(got)
            worst = max(worst, abs(got - steering(p, t)), abs(wheel - steering(p, t) * p["steeringRatio"]))
    finally:
        slave.close()
    assert worst <= 1e-15, worst
    assert np.ptp(values) > 0.5 * DEG  # the signal moved


@pytest.mark.parametrize("start_time", [0.0, 0.7, 2.0])
def test_generator_starts_from_the_experiment_start_time(steering_fmu_file, steering_dir, steering_defaults, start_time):
    """An experiment that starts at t0 (fmi2SetupExperiment) reads f(t0) during initialization
    and after its first step f(t0 + h): a step at 1 s is off before it and on from it."""
    parameters = {"stepAmplitude": DEG, "startTime": 1.0, "sineAmplitude": 0.3 * DEG, "sineFrequency": 0.5}
    p = {**steering_defaults, **parameters}
    slave = Slave(steering_fmu_file, steering_dir, "late start")
    try:
        slave.start(start_time, parameters)
        assert slave.get(["delta"])[0] == pytest.approx(steering(p, start_time), abs=1e-15)
        slave.fmu.doStep(currentCommunicationPoint=start_time, communicationStepSize=0.01)
        assert slave.get(["delta"])[0] == pytest.approx(steering(p, start_time + 0.01), abs=1e-15)
    finally:
        slave.close()
    assert (steering(p, start_time) != 0.0) == (start_time >= 1.0)


# Each master with its time grid and the first input its chassis steps with: libcosim propagates
# f(t_0) during initialization, so u_0 stays f(t_0) (None); fmpy.ssp's connectors start at 0.0.
MASTERS = {
    "libcosim": (run_ssp.run_libcosim, libcosim_grid, None),
    "fmpy.ssp": (run_ssp.run_fmpy_ssp, fmpy_ssp_grid, 0.0),
}


@pytest.mark.parametrize("master", list(MASTERS))
@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_master_equals_the_chassis_alone_fed_the_held_steering(
    master, name, build_ssp, chassis_dir, fmu_file, steering_defaults
):
    run, grid_of, first = MASTERS[master]
    e = EXPERIMENTS[name]
    c = case(e, steering_defaults, grid_of)
    got = run(build_ssp(e))
    np.testing.assert_array_equal(got["time"], c.grid.t[1:])
    expected = standalone(chassis_dir, fmu_file, c.grid, c.samples(first=first), e.vx)
    difference = max_difference(got, expected)
    print(f"{master} vs standalone, {name}: max |difference| = {difference:.3g}")
    assert difference <= TOL
    assert np.max(np.abs(got["OscillatablePackChassis.yawRate"])) > 0.02, "the steering really moves the car"
    # The generator's output recorded by the master is f at each communication point.
    assert np.max(np.abs(got["SteeringGenerator.delta"] - [steering(c.params, t) for t in c.grid.t[1:]])) <= 1e-15
    # Without the one-step delay (delta = f(t_(k+1)) over [t_k, t_(k+1)], what a Gauss-Seidel
    # master running the generator first would give) the comparison fails clearly.
    undelayed = standalone(chassis_dir, fmu_file, c.grid, c.samples(shift=1, first=first), e.vx)
    assert max_difference(got, undelayed) > 1e-5


def test_first_step_input_libcosim_propagates_f0_and_fmpy_ssp_starts_from_zero(
    build_ssp, chassis_dir, fmu_file, steering_defaults
):
    """With f(t_0) = 0.5 deg: libcosim's chassis takes its first step with f(t_0) (initial
    values are propagated through the connection during initialization), fmpy.ssp's with 0.0
    (its connectors start at 0.0). Each matches its own reference, and not the other's."""
    e = OFFSET_SINE
    ssp = build_ssp(e)
    f0 = steering({**steering_defaults, **e.steering}, e.start_time)
    assert f0 == pytest.approx(0.5 * DEG)

    lc = case(e, steering_defaults, libcosim_grid)
    got = run_ssp.run_libcosim(ssp)
    assert max_difference(got, standalone(chassis_dir, fmu_file, lc.grid, lc.samples(), e.vx)) <= TOL
    assert max_difference(got, standalone(chassis_dir, fmu_file, lc.grid, lc.samples(first=0.0), e.vx)) > 1e-7

    fp = case(e, steering_defaults, fmpy_ssp_grid)
    got = run_ssp.run_fmpy_ssp(ssp)
    assert max_difference(got, standalone(chassis_dir, fmu_file, fp.grid, fp.samples(first=0.0), e.vx)) <= TOL
    assert max_difference(got, standalone(chassis_dir, fmu_file, fp.grid, fp.samples(), e.vx)) > 1e-7


@pytest.mark.parametrize("name", list(EXPERIMENTS))
def test_libcosim_and_fmpy_ssp_agree_with_each_other(name, build_ssp):
    """Same SSP, two masters. They differ only in their time grids: fmpy.ssp's accumulated
    time drifts from libcosim's exact nanoseconds by up to 3.3e-13 s over 5000 steps, which
    moves delta by up to |d delta/dt| 3.3e-13 = 1.8e-14 rad in the sine, and ay (about 130
    m/s2 per rad of steer) by some 2e-12 m/s2: hence 1e-11 here, where each master against the
    chassis alone on its own grid agrees to 1e-12 (in fact exactly)."""
    ssp = build_ssp(EXPERIMENTS[name])
    a, b = run_ssp.run_libcosim(ssp), run_ssp.run_fmpy_ssp(ssp)
    assert np.max(np.abs(a["time"] - b["time"])) < 1e-12
    difference = max_difference(a, b)
    print(f"libcosim vs fmpy.ssp, {name}: max |difference| = {difference:.3g}")
    assert difference <= 1e-11


def test_make_ssp_command_line(steering_fmu_file, fmu_file, tmp_path, monkeypatch):
    monkeypatch.setenv("STEERING_FMU_PATH", str(steering_fmu_file))
    monkeypatch.setenv("FMU_PATH", str(fmu_file))
    out = tmp_path / "step.ssp"
    assert make_ssp.main(["-o", str(out)]) == 0
    assert run_ssp.read_setup(out).parameters["SteeringGenerator"] == STEP.steering
    monkeypatch.setenv("STEERING_FMU_PATH", str(tmp_path / "missing.fmu"))
    assert make_ssp.main(["-o", str(tmp_path / "other.ssp")]) == 1
    assert not (tmp_path / "other.ssp").exists()
