"""Build an SSP 1.0 file in which the SteeringGenerator FMU steers the OscillatablePackChassis FMU.

    .venv/bin/python ssp/make_ssp.py                      # ssp/SteeringStepChassis.ssp
    .venv/bin/python ssp/make_ssp.py --manoeuvre sine -o /tmp/SteeringSineChassis.ssp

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
* DefaultExperiment gives start and stop time; SSP 1.0 has no step size, so the step is the
  OSP annotation osp:FixedStepAlgorithm baseStepSize that libcosim reads (run_ssp.py reads it for
  fmpy too). libcosim reads elements by their prefixes (ssd:, ssc:, ssv:, osp:) rather than by
  namespace, so those prefixes are used exactly.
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

STEERING = "SteeringGenerator"
CHASSIS = "OscillatablePackChassis"

DEG = math.pi / 180.0

# The chassis outputs the SSD exposes as connectors (recorded by both masters), with units.
CHASSIS_OUTPUTS = {"yawRate": "rad/s", "packAngle": "rad", "sideslip": "rad", "ay": "m/s2", "vy": "m/s"}
UNITS = {  # name: SI base-unit exponents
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


def fmu_paths() -> tuple[Path, Path]:
    """(SteeringGenerator FMU, chassis FMU) from the environment or fmus/."""
    steering = Path(os.environ.get("STEERING_FMU_PATH", REPO_ROOT / "fmus" / "SteeringGenerator.fmu"))
    chassis = Path(os.environ.get("FMU_PATH", REPO_ROOT / "fmus" / "OscillatablePackChassis.fmu"))
    return steering, chassis


def _real(x: float) -> str:
    return repr(float(x))  # shortest text that reads back as the same double


def _parameter_set(name: str, values: dict[str, float], indent: str) -> str:
    lines = [f'{indent}<ssv:ParameterSet version="1.0" name={quoteattr(name)}>', f"{indent}  <ssv:Parameters>"]
    for key, value in values.items():
        lines.append(f'{indent}    <ssv:Parameter name={quoteattr(key)}><ssv:Real value="{_real(value)}"/></ssv:Parameter>')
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


def system_structure(e: Experiment) -> str:
    """The SystemStructure.ssd of experiment `e`."""
    outputs = "\n".join(
        f'          <ssd:Connector name="{n}" kind="output"><ssc:Real unit="{u}"/></ssd:Connector>'
        for n, u in CHASSIS_OUTPUTS.items()
    )
    units = "\n".join(
        f'    <ssc:Unit name="{n}"><ssc:BaseUnit {" ".join(f"{k}={quoteattr(str(v))}" for k, v in base.items())}/></ssc:Unit>'
        for n, base in UNITS.items()
    )
    chassis_values = {"vx": e.vx, **e.chassis}
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by ssp/make_ssp.py: do not edit, change the script. -->
<ssd:SystemStructureDescription version="1.0" name={quoteattr(e.name)}
    xmlns:ssd="{NS_SSD}"
    xmlns:ssc="{NS_SSC}"
    xmlns:ssv="{NS_SSV}"
    xmlns:osp="{NS_OSP}"
    generationTool="oscillatable-pack-chassis ssp/make_ssp.py">
  <ssd:System name={quoteattr(e.name)} description={quoteattr(e.description)}>
    <ssd:Elements>
      <ssd:Component name="{STEERING}" source="resources/{STEERING}.fmu" implementation="CoSimulation">
        <ssd:Connectors>
          <ssd:Connector name="delta" kind="output"><ssc:Real unit="rad"/></ssd:Connector>
        </ssd:Connectors>
{_binding("steering", e.steering)}      </ssd:Component>
      <ssd:Component name="{CHASSIS}" source="resources/{CHASSIS}.fmu" implementation="CoSimulation">
        <ssd:Connectors>
          <ssd:Connector name="delta" kind="input"><ssc:Real unit="rad"/></ssd:Connector>
{outputs}
        </ssd:Connectors>
{_binding("chassis", chassis_values)}      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="{STEERING}" startConnector="delta" endElement="{CHASSIS}" endConnector="delta"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:Units>
{units}
  </ssd:Units>
  <ssd:DefaultExperiment startTime="{_real(e.start_time)}" stopTime="{_real(e.stop_time)}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm>
          <osp:FixedStepAlgorithm baseStepSize="{_real(e.step_size)}"/>
        </osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def write_ssp(e: Experiment, output: Path, steering_fmu: Path, chassis_fmu: Path) -> Path:
    """Zips the SSD of `e` with both FMUs into `output`; fails clearly if an FMU is missing."""
    for fmu, how in ((steering_fmu, "STEERING_FMU_PATH"), (chassis_fmu, "FMU_PATH")):
        if not Path(fmu).is_file():
            raise FileNotFoundError(
                f"FMU not found at {fmu}: build it first (see ssp/README.md), or set {how} to it"
            )
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    partial = output.with_name(output.name + ".partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(e))
        z.write(steering_fmu, f"resources/{STEERING}.fmu")
        z.write(chassis_fmu, f"resources/{CHASSIS}.fmu")
    partial.replace(output)  # a reader never sees half an archive
    return output


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--manoeuvre", choices=sorted(MANOEUVRES), default="step")
    parser.add_argument("-o", "--output", type=Path, help=f"default: {DEFAULT_OUTPUT.relative_to(REPO_ROOT)} for step")
    args = parser.parse_args(argv)
    experiment = MANOEUVRES[args.manoeuvre]
    output = args.output or (DEFAULT_OUTPUT if args.manoeuvre == "step" else DEFAULT_OUTPUT.with_name(experiment.name + ".ssp"))
    try:
        path = write_ssp(experiment, output, *fmu_paths())
    except FileNotFoundError as e:
        print(f"make_ssp: {e}", file=sys.stderr)
        return 1
    print(f"make_ssp: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
