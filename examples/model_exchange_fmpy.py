"""Model Exchange with fmpy: fmpy's CVode integrates the chassis's derivatives, as a Modelica
tool's solver would, and the result is set beside the exact co-simulation steps.

    .venv/bin/python examples/model_exchange_fmpy.py [--fmu fmus/OscillatablePackChassis.fmu]

Prints the largest difference per output over a 1-degree step steer at 100 km/h for both
chassis; with --plot PNG also draws the yaw rates.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

FMU = Path(__file__).resolve().parents[1] / "fmus" / "OscillatablePackChassis.fmu"
OUTPUTS = ["yawRate", "packAngle", "sideslip", "ay"]


def run(fmu: Path, locked: bool, interface: str, stop: float = 3.0, h: float = 0.005) -> np.ndarray:
    """1 degree of front steer from t = 0 at 100 km/h, sampled every h."""
    start = {"packLocked": locked, "delta": np.radians(1.0), "vx": 100 / 3.6}
    common = dict(stop_time=stop, output_interval=h, start_values=start, output=OUTPUTS)
    if interface == "ModelExchange":
        return simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, **common)
    return simulate_fmu(str(fmu), fmi_type="CoSimulation", step_size=h, **common)


def compare(fmu: Path) -> dict:
    """{chassis: {output: max |ME - CS| / max |CS|}}."""
    result = {}
    for locked in (False, True):
        me, cs = run(fmu, locked, "ModelExchange"), run(fmu, locked, "CoSimulation")
        result["fixed" if locked else "oscillatable"] = {
            n: float(np.max(np.abs(me[n] - cs[n])) / max(np.max(np.abs(cs[n])), 1e-300)) for n in OUTPUTS
        }
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--fmu", type=Path, default=FMU)
    parser.add_argument("--plot", type=Path, help="write a PNG of the yaw rates")
    args = parser.parse_args()
    for chassis, errors in compare(args.fmu).items():
        shown = ", ".join(f"{n} {e:.1e}" for n, e in errors.items() if np.isfinite(e))
        print(f"{chassis:13s} Model Exchange (CVode) vs Co-Simulation, max relative difference: {shown}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for locked in (False, True):
            me = run(args.fmu, locked, "ModelExchange")
            ax.plot(me["time"], np.degrees(me["yawRate"]), label=("fixed" if locked else "oscillatable") + " (ME, CVode)")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("yaw rate [deg/s]")
        ax.legend()
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
