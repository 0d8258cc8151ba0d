"""Paper Table 5 (model-spec section 5) through the FMI 3.0 FMU, fmus/fmi3/ (built by `cargo
xtask fmu`; $FMU3_PATH overrides it), by the same measurement as the 2.0 test
(test_fmu_frequency_response.py): fmpy's FMU3Slave behind the calls the demo's driver makes of
an FMU2Slave, so the method and the tolerances are the 2.0 test's."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from cases import assert_table5_is_the_linear_models, assert_table5_meets_the_paper, table5_of_both_chassis
from chassis_demo.driver import ChassisDriver, Variable

ROOT = Path(__file__).resolve().parents[2]
# FMI 3.0 names the 2.0 types the driver sorts values by.
TYPE_2_0 = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "Enumeration": "Enumeration"}


class Slave3:
    """The FMU2Slave calls ChassisDriver makes, carried out by fmpy's FMI 3.0 importer."""

    def __init__(self, slave: FMU3Slave):
        self.slave = slave
        self.instanceName = slave.instanceName
        self._start = 0.0

    def instantiate(self, callbacks=None, loggingOn=False):
        self.slave.instantiate(loggingOn=loggingOn)

    def setupExperiment(self, startTime=0.0):
        self._start = startTime

    def enterInitializationMode(self):
        self.slave.enterInitializationMode(startTime=self._start)

    def exitInitializationMode(self):
        self.slave.exitInitializationMode()

    def setReal(self, vrs, values):
        self.slave.setFloat64(vrs, values)

    def getReal(self, vrs):
        return self.slave.getFloat64(vrs)

    def setBoolean(self, vrs, values):
        self.slave.setBoolean(vrs, values)

    def getBoolean(self, vrs):
        return self.slave.getBoolean(vrs)

    def setInteger(self, vrs, values):
        # The chassis's only integer-valued variable is the Enumeration `dynamics` (Int64 in 3.0).
        self.slave.setInt64(vrs, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        self.slave.doStep(currentCommunicationPoint, communicationStepSize)

    def reset(self):
        self.slave.reset()

    def freeInstance(self):
        self.slave.freeInstance()


@pytest.fixture(scope="module")
def chassis3_drivers(tmp_path_factory):
    path = Path(os.environ.get("FMU3_PATH", ROOT / "fmus/fmi3/OscillatablePackChassis.fmu"))
    assert path.is_file(), f"{path} is missing: run `cargo xtask fmu` first"
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    unzip = extract(str(path), unzipdir=tmp_path_factory.mktemp("fmu3"))
    variables = {v.name: Variable(v.name, v.valueReference, TYPE_2_0.get(v.type, v.type), v.causality, v.variability)
                 for v in md.modelVariables}
    counter = itertools.count(1)

    def make() -> ChassisDriver:
        slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzip,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"table5-{next(counter)}")
        return ChassisDriver(Slave3(slave), variables, logging_on=False)

    return make


@pytest.fixture(scope="module")
def measured_table5_fmi3(chassis3_drivers):
    return table5_of_both_chassis(chassis3_drivers)


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_fmi3_fmu_reproduces_paper_table5(measured_table5_fmi3, chassis):
    assert_table5_meets_the_paper(measured_table5_fmi3, chassis, "FMU 3.0")


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_fmi3_fmu_response_equals_the_linear_models(measured_table5_fmi3, chassis):
    assert_table5_is_the_linear_models(measured_table5_fmi3, chassis, "FMU 3.0")
