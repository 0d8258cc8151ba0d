"""A pure-Python stand-in for the FMU: the reference model behind FMU2Slave's method names.

Lets the FMU-driving code (chassis_demo.driver.ChassisDriver, chassis_demo.frequency_response
and the rest of the demonstration's library) be tested without
the FMU, on a model whose answers are known analytically. Only the calls that code makes exist.
"""

from __future__ import annotations

import dataclasses
import itertools

import reference
from chassis_demo.driver import INPUTS, Variable

_PARAMETER_TYPES = {f.name: ("Boolean" if f.type in (bool, "bool") else "Real")
                    for f in dataclasses.fields(reference.Params)}


def _variables() -> dict:
    vr = itertools.count()
    table = {}
    for name in INPUTS:
        table[name] = Variable(name, next(vr), "Real", "input", "continuous")
    for name, kind in _PARAMETER_TYPES.items():
        table[name] = Variable(name, next(vr), kind, "parameter", "fixed")
    for name in reference.REAL_OUTPUTS:
        table[name] = Variable(name, next(vr), "Real", "output", "continuous")
    table["packStrokeExceeded"] = Variable("packStrokeExceeded", next(vr), "Boolean", "output", "discrete")
    return table


VARIABLES = _variables()
_NAME_OF = {v.value_reference: v.name for v in VARIABLES.values()}


class ReferenceSlave:
    """Reference model with FMU2Slave's life-cycle and get/set/doStep methods."""

    def __init__(self, instance_name: str = "reference"):
        self.instanceName = instance_name
        self.steps = 0  # doStep calls, for tests of the driving code

    def instantiate(self, callbacks=None, loggingOn=False):
        self.reset()

    def reset(self):
        self.values = reference.Params().start_values()
        self.values.update(delta=0.0, vx=100.0 / 3.6)
        self.stepper = None

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self.time = startTime

    def enterInitializationMode(self):
        pass

    def exitInitializationMode(self):
        params = {k: v for k, v in self.values.items() if k in _PARAMETER_TYPES}
        self.stepper = reference.ZohStepper(reference.Params(**params))

    def setReal(self, vrs, values):
        for vr, value in zip(vrs, values):
            self.values[_NAME_OF[vr]] = float(value)

    def setBoolean(self, vrs, values):
        for vr, value in zip(vrs, values):
            self.values[_NAME_OF[vr]] = bool(value)

    def _outputs(self) -> dict:
        return self.stepper.outputs(self.values["delta"], self.values["vx"])

    def getReal(self, vrs):
        out = self._outputs()
        return [float(out.get(_NAME_OF[vr], self.values.get(_NAME_OF[vr]))) for vr in vrs]

    def getBoolean(self, vrs):
        out = self._outputs()
        return [bool(out[_NAME_OF[vr]]) for vr in vrs]

    def doStep(self, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint=True):
        self.stepper.step(self.values["delta"], self.values["vx"], communicationStepSize)
        self.time = currentCommunicationPoint + communicationStepSize
        self.steps += 1

    def freeInstance(self):
        pass
