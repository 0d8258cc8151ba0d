"""The SteeringGenerator FMU steering the OscillatablePackChassis FMU, co-simulated by libcosim
(the Open Simulation Platform's master, through libcosimpy) from an SSP.

    .venv/bin/python examples/cosimulation_libcosim.py                  # 1 deg steer step
    .venv/bin/python examples/cosimulation_libcosim.py --manoeuvre sine
    .venv/bin/python examples/cosimulation_libcosim.py --ssp my.ssp --plot out/my.png

Without --ssp it builds ssp/<name>.ssp with ssp/make_ssp.py from fmus/SteeringGenerator.fmu and
fmus/OscillatablePackChassis.fmu (or $STEERING_FMU_PATH and $FMU_PATH). It prints the response
every 0.25 s and a few indicators, and writes a plot (default out/cosimulation_libcosim.png).
See ssp/README.md.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO_ROOT / "ssp"))

import make_ssp  # noqa: E402
import run_ssp  # noqa: E402

DEG = 180.0 / math.pi
CHASSIS = make_ssp.CHASSIS
STEERING = make_ssp.STEERING


def plot(result: dict, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    rows = [
        (f"{STEERING}.delta", DEG, "steer angle delta [deg]"),
        (f"{CHASSIS}.yawRate", DEG, "yaw rate [deg/s]"),
        (f"{CHASSIS}.packAngle", DEG, "pack angle [deg]"),
        (f"{CHASSIS}.ay", 1.0, "lateral acceleration ay [m/s2]"),
    ]
    for ax, (name, scale, label) in zip(axes, rows):
        ax.plot(t, result[name] * scale)
        ax.set_ylabel(label)
        ax.grid(True)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--manoeuvre", choices=sorted(make_ssp.MANOEUVRES), default="step")
    parser.add_argument("--ssp", type=Path, help="an existing SSP (default: build ssp/<name>.ssp from fmus/)")
    parser.add_argument("--plot", type=Path, default=REPO_ROOT / "out" / "cosimulation_libcosim.png")
    parser.add_argument("--no-plot", action="store_true")
    args = parser.parse_args(argv)

    ssp = args.ssp
    if ssp is None:
        experiment = make_ssp.MANOEUVRES[args.manoeuvre]
        try:
            ssp = make_ssp.write_ssp(
                experiment, REPO_ROOT / "ssp" / f"{experiment.name}.ssp", *make_ssp.fmu_paths()
            )
        except FileNotFoundError as e:
            print(f"cosimulation_libcosim: {e}", file=sys.stderr)
            return 1
    setup = run_ssp.read_setup(ssp)
    print(f"{ssp}: t = {setup.start_time} .. {setup.stop_time} s, step {setup.step_size} s, libcosim fixed-step master")
    for component, values in setup.parameters.items():
        print(f"  {component}: " + ", ".join(f"{n} = {v:.6g}" for n, v in values.items()))

    result = run_ssp.run_libcosim(ssp)
    t = result["time"]
    r = result[f"{CHASSIS}.yawRate"]
    print()
    print("    t [s]  delta [deg]  yawRate [deg/s]  packAngle [deg]  sideslip [deg]  ay [m/s2]")
    every = max(1, round(0.25 / setup.step_size))
    for k in range(every - 1, t.size, every):
        print(
            f"{t[k]:9.3f}  {result[f'{STEERING}.delta'][k] * DEG:11.4f}  {r[k] * DEG:15.4f}  "
            f"{result[f'{CHASSIS}.packAngle'][k] * DEG:15.5f}  {result[f'{CHASSIS}.sideslip'][k] * DEG:14.4f}  "
            f"{result[f'{CHASSIS}.ay'][k]:9.4f}"
        )
    peak = int(np.argmax(np.abs(r)))
    pack = np.abs(result[f"{CHASSIS}.packAngle"])
    print()
    print(f"peak yaw rate {r[peak] * DEG:.4f} deg/s at t = {t[peak]:.3f} s; at the end {r[-1] * DEG:.4f} deg/s")
    print(f"peak |pack angle| {pack.max() * DEG:.5f} deg at t = {t[int(np.argmax(pack))]:.3f} s")

    if not args.no_plot:
        plot(result, f"{Path(ssp).name} in libcosim", args.plot)
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
