"""The tuning study of the PathFollower driver's default parameters (issue 12: one set for every
run and both chassis, tuned once on the FIXED chassis at 100 km/h and written down).

    .venv/bin/python demo/tune_driver.py [--fmu fmus/OscillatablePackChassis.fmu]
                                         [--driver-fmu fmus/PathFollower.fmu]

The one case: the fixed chassis (packLocked = true), nonlinear mode, mu 0.8, ISO 3888-1 at
100 km/h (b = 1.8 m, 4.7 m long), in the demo's own closed loop (chassis_demo.lane_change, 1 ms
steps). Nothing else is run: not the oscillatable chassis, no other speed, friction or course.

What is varied: the law's one weight (path-follower/README.md, "Control law"), steeringWeight,
the LQ preview control's cost of the hands' rate against the squared lateral error. The driver's
internal model is not tuned: it is the fixed chassis's nominal linear single-track model
(docs/model-spec.md), set once in the driver's defaults. previewTime (4 s) is not varied: it is
the horizon over which the LQ gains have decayed (chosen from the gains, path-follower/README.md),
not a gain of the law; previewDistanceMin (1 m) has no effect at 100 km/h. The hands stay
human: neuromuscularLag 0.1 s (McRuer's neuromuscular lag),
steeringRateMax 800 deg/s (a fast test driver's), and steeringRatio is the car's.

Objective, fixed before the grid was run: maximise the least coneClearance up to the exit line
(the footprint's smallest distance to any cone; negative is the depth of a touch), among the
STABLE sets: |sideslip| < 10 deg (the demo's pass rule) over the whole record, which runs to 30 m
past the exit line, and the car settled back on the exit lane's centre line at the record's end
(|lateralError| < SETTLED m): a set that passes the cones but leaves the car swinging is no driver.

The reference line is the driver FMU's own (path-follower/src/line.rs: the smoothest line whose
footprint keeps lineMargin = 0.1 m from every cone); its design comes from the course's geometry
(path-follower/README.md, "Courses"), not from this study.

A coarse grid, then a finer one around the coarse grid's best; the tables and the chosen set are
printed. The chosen set is what path-follower/src/driver.rs DEFAULT holds.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chassis_demo import lane_change as lc
from chassis_demo.driver import ChassisFmu
from chassis_demo.paper import CHASSIS, DEG, KMH
from chassis_demo.report import table

REPO_ROOT = Path(__file__).resolve().parents[1]
SPEED = 100 * KMH
MU = 0.8
SETTLED = 0.1  # m: |lateralError| at the record's end (30 m past the exit line)
COARSE = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0)  # steeringWeight
FINE_FACTOR = 10 ** (1 / 8)  # the fine grid: the coarse best times FINE_FACTOR^(-3..3)
HANDS = {"neuromuscularLag": 0.1, "steeringRateMax": 800 * DEG}


@dataclass
class Trial:
    weight: float
    clearance: float  # m, least up to the exit line
    where: float  # m from the entry line: x of O at the least clearance
    sideslip_max: float  # rad, whole record
    lateral_error_end: float  # m
    steering_pp: float  # rad, whole record

    @property
    def stable(self) -> bool:
        return self.sideslip_max < lc.SIDESLIP_LIMIT and abs(self.lateral_error_end) < SETTLED

    def key(self) -> tuple:
        return (self.stable, self.clearance)

    def row(self) -> list:
        return [f"{self.weight:.4g}", f"{self.clearance:+.3f}", f"{self.where:.1f}",
                f"{math.degrees(self.sideslip_max):.2f}", f"{self.lateral_error_end:+.3f}",
                f"{math.degrees(self.steering_pp):.1f}", "yes" if self.stable else "no"]


HEADERS = ["steeringWeight", "least cone clearance [m]", "at x [m]", "peak |sideslip| [deg]",
           "lateralError at end [m]", "steering wheel p-p [deg]", "stable"]


def trial(loop: lc.ClosedLoop, course_length: float, weight: float) -> Trial:
    r = loop.run(SPEED, {**CHASSIS["fixed"], **lc.NONLINEAR, "mu": MU},
                 {"course": lc.COURSES["iso3888_1"], "steeringWeight": weight, **HANDS}, stop_early=False)
    on_course = r["x"] <= r["entry"] + course_length
    i = int(np.argmin(r["coneClearance"][on_course]))
    return Trial(weight, float(r["coneClearance"][on_course][i]),
                 float(r["x"][on_course][i] - r["entry"]),
                 float(np.max(np.abs(r["sideslip"]))), float(r["lateralError"][-1]),
                 lc.peak_to_peak(r, "steeringWheelAngle"))


def study(loop: lc.ClosedLoop, course_length: float, log=print) -> tuple[list[Trial], list[Trial], Trial]:
    """(coarse grid, fine grid, chosen set)."""
    def grid(times):
        out = []
        for t in times:
            out.append(trial(loop, course_length, t))
            log(f"  steeringWeight {t:.4g}: clearance {out[-1].clearance:+.3f} m"
                f"{'' if out[-1].stable else ', unstable'}", flush=True)
        return out

    coarse = grid(COARSE)
    best = max(coarse, key=Trial.key)
    done = {t.weight for t in coarse}
    fine_weights = [float(f"{best.weight * FINE_FACTOR ** i:.4g}") for i in range(-3, 4)]
    fine = grid([w for w in fine_weights if w not in done])
    return coarse, fine, max(coarse + fine, key=Trial.key)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", type=Path, default=REPO_ROOT / "fmus" / "OscillatablePackChassis.fmu")
    parser.add_argument("--driver-fmu", type=Path, default=lc.DEFAULT_DRIVER_FMU)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="tune-driver-") as unzip_dir:
        chassis = ChassisFmu(args.fmu, unzip_dir=unzip_dir).driver(logging_on=True)
        loop = lc.ClosedLoop(chassis, ChassisFmu(args.driver_fmu, unzip_dir=Path(unzip_dir) / "driver"))
        course_length = float(np.max(lc.cones("iso3888_1", 1.8)[:, 0]))
        try:
            print(f"Fixed chassis, nonlinear mode, mu {MU:g}, ISO 3888-1 at {SPEED / KMH:.0f} km/h; hands: "
                  f"neuromuscularLag {HANDS['neuromuscularLag']:g} s, steeringRateMax "
                  f"{math.degrees(HANDS['steeringRateMax']):.0f} deg/s")
            coarse, fine, chosen = study(loop, course_length)
        finally:
            loop.close()
            chassis.close()
    by_key = sorted(coarse, key=Trial.key, reverse=True)
    print("\nCoarse grid (best first):")
    print(table(HEADERS, [t.row() for t in by_key], "rrrrrrl"))
    print(f"\nFine grid around steeringWeight {by_key[0].weight:g} (best first):")
    print(table(HEADERS, [t.row() for t in sorted(fine, key=Trial.key, reverse=True)], "rrrrrrl"))
    print(f"\nChosen: steeringWeight {chosen.weight:.4g} "
          f"(least cone clearance {chosen.clearance:+.3f} m, {'stable' if chosen.stable else 'UNSTABLE'}).")
    print(f"Finished in {time.perf_counter() - started:.0f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
