"""Linearise the chassis through its exact directional derivatives (fmpy, Model Exchange):
A = d der(x)/dx, B = d der(x)/d(delta, vx), C, D of the outputs, at any operating point; then
the yaw modes (eigenvalues) of both chassis over speed, as a controls engineer would.

    .venv/bin/python examples/linearize_fmpy.py [--fmu fmus/OscillatablePackChassis.fmu]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

FMU = Path(__file__).resolve().parents[1] / "fmus" / "OscillatablePackChassis.fmu"
STATES = ["vy", "yawRate", "packRate", "packAngle"]
INPUTS = ["delta", "vx"]
OUTPUTS = ["yawRate", "packAngle", "sideslip", "ay"]


class Linearizer:
    """One Model Exchange instance, re-initialised for each operating point."""

    def __init__(self, fmu: Path):
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.instance = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu)),
                                  modelIdentifier=md.modelExchange.modelIdentifier, instanceName="linearize")
        self.instance.instantiate()

    def close(self) -> None:
        self.instance.freeInstance()

    def matrices(self, vx: float, locked: bool, delta: float = 0.0, x=None) -> dict:
        """A, B, C, D at the state x (default: straight running) and inputs (delta, vx)."""
        f = self.instance
        f.reset()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setBoolean([self.vr["packLocked"]], [locked])
        f.setReal([self.vr["delta"], self.vr["vx"]], [delta, vx])
        f.exitInitializationMode()
        f.newDiscreteStates()
        f.enterContinuousTimeMode()
        if x is not None:
            f.setContinuousStates(np.ctypeslib.as_ctypes(np.asarray(x, dtype=float)), len(STATES))

        def jac(unknowns, knowns):
            cols = [f.getDirectionalDerivative([self.vr[u] for u in unknowns], [self.vr[k]], [1.0]) for k in knowns]
            return np.array(cols).T

        derivatives = [f"der({s})" for s in STATES]
        return {"A": jac(derivatives, STATES), "B": jac(derivatives, INPUTS),
                "C": jac(OUTPUTS, STATES), "D": jac(OUTPUTS, INPUTS)}


def yaw_modes(a: np.ndarray, locked: bool) -> list[tuple[float, float]]:
    """(natural frequency [Hz], damping ratio) of each oscillatory mode, slowest first."""
    n = 2 if locked else 4  # the fixed chassis's pack rows are identically zero
    modes = []
    for lam in np.linalg.eigvals(a[:n, :n]):
        if lam.imag > 0:
            wn = abs(lam)
            modes.append((wn / (2 * np.pi), -lam.real / wn))
    return sorted(modes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--fmu", type=Path, default=FMU)
    args = parser.parse_args()
    lin = Linearizer(args.fmu)
    try:
        print("speed     chassis       oscillatory modes (frequency Hz, damping ratio)")
        for kmh in (40, 60, 80, 100, 120):
            for locked in (False, True):
                m = lin.matrices(kmh / 3.6, locked)
                shown = "  ".join(f"{f:5.2f} Hz ζ={z:.3f}" for f, z in yaw_modes(m["A"], locked)) or "none (overdamped)"
                print(f"{kmh:3d} km/h  {'fixed' if locked else 'oscillatable':12s}  {shown}")
        m = lin.matrices(100 / 3.6, False)
        print("\nAt 100 km/h, oscillatable chassis:")
        np.set_printoptions(precision=4, suppress=False, linewidth=110)
        for k in "ABCD":
            print(f"{k} =\n{m[k]}")
    finally:
        lin.close()


if __name__ == "__main__":
    main()
