"""Build an SSP 1.0 file in which the SteeringGenerator FMU, or the PathFollower driver FMU in a
closed loop, steers the OscillatablePackChassis FMU.

    .venv/bin/python ssp/make_ssp.py                      # ssp/SteeringStepChassis.ssp
    .venv/bin/python ssp/make_ssp.py --manoeuvre sine -o sine.ssp   # ./sine.ssp
    .venv/bin/python ssp/make_ssp.py --manoeuvre lane-change   # ssp/DriverLaneChangeChassis.ssp

The .ssp is a zip of SystemStructure.ssd and resources/*.fmu. The FMUs are build products
(fmus/, not in git), so the .ssp is too: this script is what the repository keeps. It takes the
FMUs from $STEERING_FMU_PATH and $FMU_PATH, by default fmus/SteeringGenerator.fmu and
fmus/OscillatablePackChassis.fmu.

What the SSD says, and why it is written this way for the two masters that read it:

* Connection SteeringGenerator.delta -> OscillatablePackChassis.delta.
* The generator's parameters and the chassis's speed vx are ParameterBindings with inline
  ssv:ParameterSets. libcosim applies them to parameters and inputs (vx is an input with a
  constant value). fmpy.ssp reads them but does not apply them: run_ssp.py passes them to it.
* vx is deliberately not a Connector: fmpy.ssp sets every input connector of a component before
  each step, unconnected ones to 0.0, which would stop the car.
* Every Component carries type="application/x-fmu-sharedlibrary", SSP 1.0's default written
  out: OpenModelica's OMSimulator skips a Component without it (and then fails on the
  connection), where libcosim and fmpy.ssp apply the default.
* DefaultExperiment gives start and stop time; SSP 1.0 has no step size, so the step is the
  OSP annotation osp:FixedStepAlgorithm baseStepSize that libcosim reads (run_ssp.py reads it for
  fmpy too).
* The System carries OMSimulator's annotation (type org.openmodelica, oms:FixedStepMaster
  "oms-ma" with the same step), last in the System as the schema orders it: SSP 1.0 cannot say
  whether a system is weakly or strongly coupled, and OMSimulator refuses to import a system
  without it ("[NewSystem] internal error", its issues 1094 and 1318). libcosim and fmpy.ssp
  ignore it. No annotation inside a Component: OMSimulator rejects one there.
* libcosim reads elements by their prefixes (ssd:, ssc:, ssv:, osp:) rather than by namespace,
  and OMSimulator its own by the prefix oms:, so those prefixes are used exactly.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = REPO_ROOT / "ssp" / "SteeringStepChassis.ssp"

NS_SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
NS_SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NS_SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS_OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
# The namespace OMSimulator writes for its own annotations (its oms:snapshot and SSD exports).
NS_OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"

# SSP 1.0 makes this the default of a Component's type, and libcosim and fmpy.ssp read it so;
# OMSimulator skips a Component without the attribute. Written out, all three agree.
FMU_TYPE = "application/x-fmu-sharedlibrary"

STEERING = "SteeringGenerator"
CHASSIS = "OscillatablePackChassis"
DRIVER = "PathFollower"

DEG = math.pi / 180.0

# The chassis outputs the SSD exposes as connectors (recorded by both masters), with units.
CHASSIS_OUTPUTS = {"yawRate": "rad/s", "packAngle": "rad", "sideslip": "rad", "ay": "m/s2", "vy": "m/s"}
# The closed loop: the chassis's pose, yaw rate and lateral velocity (the state of the driver's
# internal model) go to the driver, its steer comes back.
POSE = {"x": "m", "y": "m", "yaw": "rad", "yawRate": "rad/s", "vy": "m/s"}
LANE_CHANGE_CHASSIS_OUTPUTS = {**POSE, "sideslip": "rad", "ay": "m/s2", "packAngle": "rad"}
DRIVER_OUTPUTS = {"delta": "rad", "steeringWheelAngle": "rad", "lateralError": "m", "headingError": "rad",
                  "coneClearance": "m"}
UNITS = {  # name: SI base-unit exponents
    "m": {"m": 1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
}


@dataclass
class Experiment:
    """One system run: generator parameters (SI units), chassis speed and the time grid."""

    name: str
    steering: dict[str, float]
    vx: float = 80.0 / 3.6
    start_time: float = 0.0
    stop_time: float = 5.0
    step_size: float = 1e-3
    description: str = ""
    chassis: dict[str, float] = field(default_factory=dict)


MANOEUVRES = {
    "step": Experiment(
        name="SteeringStepChassis",
        steering={"stepAmplitude": 1.0 * DEG, "startTime": 0.5},
        description="Step of 1 deg front wheel steer angle at 0.5 s, 80 km/h",
    ),
    "sine": Experiment(
        name="SteeringSineChassis",
        steering={"sineAmplitude": 1.0 * DEG, "sineFrequency": 0.5, "startTime": 0.5},
        description="Sine of 1 deg front wheel steer angle at 0.5 Hz from 0.5 s, 80 km/h",
    ),
}


@dataclass
class LaneChange:
    """One closed-loop run: the driver follows an ISO course with the chassis in the nonlinear
    mode. `vx` (and the chassis's `mu`) are inputs held by ParameterBindings, not connectors
    (fmpy.ssp would set an unconnected input connector to 0.0 each step)."""

    name: str
    vx: float
    chassis: dict = field(default_factory=dict)
    driver: dict = field(default_factory=dict)
    start_time: float = 0.0
    stop_time: float = 8.0
    step_size: float = 1e-3
    description: str = ""


LANE_CHANGE = LaneChange(
    name="DriverLaneChangeChassis",
    vx=100.0 / 3.6,
    # dynamics = nonlinear (Enumeration item 2); mu as in the paper's Section 5.3.
    chassis={"dynamics": 2, "mu": 0.8, "packLocked": False},
    # The car starts 20 m before the entry line at the origin of the ground frame, so the pose
    # that fmpy.ssp's connectors start with (all 0.0) is the true initial pose.
    driver={"course": 1, "courseStartX": 20.0},
    description="ISO 3888-1 double lane change at 100 km/h, mu 0.8: PathFollower steers the oscillatable chassis",
)


def fmu_paths() -> tuple[Path, Path]:
    """(SteeringGenerator FMU, chassis FMU) from the environment or fmus/."""
    steering = Path(os.environ.get("STEERING_FMU_PATH", REPO_ROOT / "fmus" / "SteeringGenerator.fmu"))
    chassis = Path(os.environ.get("FMU_PATH", REPO_ROOT / "fmus" / "OscillatablePackChassis.fmu"))
    return steering, chassis


def driver_fmu_path() -> Path:
    """The PathFollower FMU from $DRIVER_FMU_PATH or fmus/."""
    return Path(os.environ.get("DRIVER_FMU_PATH", REPO_ROOT / "fmus" / f"{DRIVER}.fmu"))


def _real(x: float) -> str:
    return repr(float(x))  # shortest text that reads back as the same double


def _value(value) -> str:
    """An ssv value element: Boolean, Integer (also for FMI Enumerations: libcosim and fmpy set
    them as integers) or Real, by the Python type."""
    if isinstance(value, bool):
        return f'<ssv:Boolean value="{str(value).lower()}"/>'
    if isinstance(value, int):
        return f'<ssv:Integer value="{value}"/>'
    return f'<ssv:Real value="{_real(value)}"/>'


def _parameter_set(name: str, values: dict, indent: str) -> str:
    lines = [f'{indent}<ssv:ParameterSet version="1.0" name={quoteattr(name)}>', f"{indent}  <ssv:Parameters>"]
    for key, value in values.items():
        lines.append(f'{indent}    <ssv:Parameter name={quoteattr(key)}>{_value(value)}</ssv:Parameter>')
    lines += [f"{indent}  </ssv:Parameters>", f"{indent}</ssv:ParameterSet>"]
    return "\n".join(lines)


def _binding(name: str, values: dict[str, float]) -> str:
    return (
        "        <ssd:ParameterBindings>\n"
        "          <ssd:ParameterBinding>\n"
        "            <ssd:ParameterValues>\n"
        f"{_parameter_set(name, values, ' ' * 14)}\n"
        "            </ssd:ParameterValues>\n"
        "          </ssd:ParameterBinding>\n"
        "        </ssd:ParameterBindings>\n"
    )


def _connectors(kinds: dict[str, str], units: dict[str, str]) -> str:
    """Connector lines of a component: {name: kind} with the unit of each name."""
    return "\n".join(
        f'          <ssd:Connector name="{n}" kind="{k}"><ssc:Real unit="{units[n]}"/></ssd:Connector>'
        for n, k in kinds.items()
    )


def _component(name: str, connectors: str, binding_name: str, values: dict) -> str:
    return (
        f'      <ssd:Component name="{name}" type="{FMU_TYPE}" source="resources/{name}.fmu" implementation="CoSimulation">\n'
        "        <ssd:Connectors>\n"
        f"{connectors}\n"
        "        </ssd:Connectors>\n"
        f"{_binding(binding_name, values)}      </ssd:Component>"
    )


def _document(name: str, description: str, components: list[str], connections: list[tuple[str, str, str, str]],
              start_time: float, stop_time: float, step_size: float) -> str:
    """The whole SSD around its components and connections (start element, connector, end
    element, connector)."""
    units = "\n".join(
        f'    <ssc:Unit name="{n}"><ssc:BaseUnit {" ".join(f"{k}={quoteattr(str(v))}" for k, v in base.items())}/></ssc:Unit>'
        for n, base in UNITS.items()
    )
    elements = "\n".join(components)
    lines = "\n".join(
        f'      <ssd:Connection startElement="{a}" startConnector="{ac}" endElement="{b}" endConnector="{bc}"/>'
        for a, ac, b, bc in connections
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by ssp/make_ssp.py: do not edit, change the script. -->
<ssd:SystemStructureDescription version="1.0" name={quoteattr(name)}
    xmlns:ssd="{NS_SSD}"
    xmlns:ssc="{NS_SSC}"
    xmlns:ssv="{NS_SSV}"
    xmlns:osp="{NS_OSP}"
    xmlns:oms="{NS_OMS}"
    generationTool="oscillatable-pack-chassis ssp/make_ssp.py">
  <ssd:System name={quoteattr(name)} description={quoteattr(description)}>
    <ssd:Elements>
{elements}
    </ssd:Elements>
    <ssd:Connections>
{lines}
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{_real(step_size)}" absoluteTolerance="0.0001" relativeTolerance="0.0001"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:Units>
{units}
  </ssd:Units>
  <ssd:DefaultExperiment startTime="{_real(start_time)}" stopTime="{_real(stop_time)}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm>
          <osp:FixedStepAlgorithm baseStepSize="{_real(step_size)}"/>
        </osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def system_structure(e: Experiment | LaneChange) -> str:
    """The SystemStructure.ssd of experiment `e`."""
    if isinstance(e, LaneChange):
        chassis_kinds = {"delta": "input", **{n: "output" for n in LANE_CHANGE_CHASSIS_OUTPUTS}}
        driver_kinds = {**{n: "input" for n in POSE}, **{n: "output" for n in DRIVER_OUTPUTS}}
        units = {**LANE_CHANGE_CHASSIS_OUTPUTS, **DRIVER_OUTPUTS}
        components = [
            _component(DRIVER, _connectors(driver_kinds, units), "driver", {"vx": e.vx, **e.driver}),
            _component(CHASSIS, _connectors(chassis_kinds, units), "chassis", {"vx": e.vx, **e.chassis}),
        ]
        connections = [(CHASSIS, n, DRIVER, n) for n in POSE] + [(DRIVER, "delta", CHASSIS, "delta")]
    else:
        units = {"delta": "rad", **CHASSIS_OUTPUTS}
        components = [
            _component(STEERING, _connectors({"delta": "output"}, units), "steering", e.steering),
            _component(CHASSIS, _connectors({"delta": "input", **{n: "output" for n in CHASSIS_OUTPUTS}}, units),
                       "chassis", {"vx": e.vx, **e.chassis}),
        ]
        connections = [(STEERING, "delta", CHASSIS, "delta")]
    return _document(e.name, e.description, components, connections, e.start_time, e.stop_time, e.step_size)


def write_ssp(e: Experiment | LaneChange, output: Path, steering_fmu: Path, chassis_fmu: Path) -> Path:
    """Zips the SSD of `e` with both FMUs into `output` (`steering_fmu` is the driver's for a
    LaneChange); fails clearly if an FMU is missing."""
    first = DRIVER if isinstance(e, LaneChange) else STEERING
    how_first = "DRIVER_FMU_PATH" if isinstance(e, LaneChange) else "STEERING_FMU_PATH"
    for fmu, how in ((steering_fmu, how_first), (chassis_fmu, "FMU_PATH")):
        if not Path(fmu).is_file():
            raise FileNotFoundError(
                f"FMU not found at {fmu}: build it first (see ssp/README.md), or set {how} to it"
            )
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    partial = output.with_name(output.name + ".partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(e))
        z.write(steering_fmu, f"resources/{first}.fmu")
        z.write(chassis_fmu, f"resources/{CHASSIS}.fmu")
    partial.replace(output)  # a reader never sees half an archive
    return output


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--manoeuvre", choices=sorted(MANOEUVRES) + ["lane-change"], default="step")
    parser.add_argument("-o", "--output", type=Path, help=f"default: {DEFAULT_OUTPUT.relative_to(REPO_ROOT)} for step")
    args = parser.parse_args(argv)
    experiment = LANE_CHANGE if args.manoeuvre == "lane-change" else MANOEUVRES[args.manoeuvre]
    output = args.output or (DEFAULT_OUTPUT if args.manoeuvre == "step" else DEFAULT_OUTPUT.with_name(experiment.name + ".ssp"))
    steering, chassis = fmu_paths()
    try:
        path = write_ssp(experiment, output, driver_fmu_path() if args.manoeuvre == "lane-change" else steering, chassis)
    except FileNotFoundError as e:
        print(f"make_ssp: {e}", file=sys.stderr)
        return 1
    print(f"make_ssp: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
