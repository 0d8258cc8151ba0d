"""Step-steer manoeuvres THROUGH the FMU (paper Tables 3, 6 and 7, Figures 10-12).

A step steer here: straight running at constant speed, then the front-wheel steer angle ramps
linearly from 0 to its final value over `ramp` seconds and stays there.

The steer amplitude. The paper gives a steering-wheel angle (Table 6: 54 deg at 100 km/h;
Table 3: 180 deg at 40 km/h) but no steering ratio, and both tables are titled by the
steady-state lateral acceleration they produce (6 and 8 m/s2). The two tables do not even imply
one ratio for the linear model: its steady gain asks for 2.02 deg of road-wheel steer at
100 km/h / 6 m/s2 (54 deg / 2.02 deg = 26.7) but 10.68 deg at 40 km/h / 8 m/s2 (180 deg /
10.68 deg = 16.9), because the paper's ADAMS/Car model has nonlinear tyres and steering.
So we reproduce what the paper specifies unambiguously, the steady-state lateral acceleration:
the amplitude is target ay divided by the steady ay/delta gain, read from a long constant-steer
run through the FMU (`steady_ay_gain`). For a linear model this is exact.

Input sampling: each communication step holds the ramp's value at mid-step, which is the ramp's
mean over the step (exact on the linear parts), so the held staircase has the ramp's integral
and no half-step delay (see frequency_response.py for the same argument with sines).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import iso7401
from .paper import KMH, TABLE3, TABLE6

SIGNALS = ("yawRate", "ay", "sideslip", "packAngle", "packRate")


@dataclass(frozen=True)
class StepSteer:
    """One step-steer manoeuvre."""

    vx: float  # speed [m/s]
    ay_target: float  # steady-state lateral acceleration the steer amplitude is chosen for [m/s2]
    ramp: float = 0.1  # steering ramp [s]
    ramp_start: float = 0.5  # straight running before the ramp [s]
    duration: float = 10.0  # whole run [s]; long enough to settle (checked)
    step: float = 0.001  # communication step [s]

    @property
    def time_zero(self) -> float:
        """ISO 7401 time zero: 50 % of the steering ramp [s]."""
        return iso7401.time_zero(self.ramp_start, self.ramp)

    def steer(self, amplitude: float) -> tuple[np.ndarray, np.ndarray]:
        """(t_0..t_n, delta per step [rad]): the ramp sampled at mid-step, held over each step."""
        n = round(self.duration / self.step)
        t = np.arange(n + 1) * self.step
        mid = t[:-1] + 0.5 * self.step
        return t, amplitude * np.clip((mid - self.ramp_start) / self.ramp, 0.0, 1.0)


# Paper Table 6: 100 km/h, steady-state ay = 6 m/s2, 0.1 s steering ramp.
TABLE6_MANOEUVRE = StepSteer(vx=TABLE6["speed_kmh"] * KMH, ay_target=TABLE6["ay_steady"],
                             ramp=TABLE6["ramp_s"])
# Paper Table 3: 40 km/h, steady-state ay = 8 m/s2. The paper gives no ramp time for it; we use
# Table 6's 0.1 s. The pack's modes are slow (0.3 Hz at the design point), so its peak hardly
# depends on the ramp. Coarser step: the pack map runs it 42 times.
TABLE3_MANOEUVRE = StepSteer(vx=TABLE3["speed_kmh"] * KMH, ay_target=TABLE3["ay_steady"],
                             ramp=TABLE6["ramp_s"], duration=12.0, step=0.005)


def steady_ay_gain(driver, vx: float, start_values: dict, delta: float = 0.005,
                   duration: float = 30.0, step: float = 0.01, consistency: float = 1e-7) -> float:
    """Steady-state ay/delta [m/s2 per rad] from a long constant-steer run through `driver`.

    The lateral acceleration must be constant (relative spread <= consistency) over the last
    second, which proves the run has settled.
    """
    n = round(duration / step)
    driver.initialise(start_values, delta=delta, vx=vx)
    ay = driver.run(step, np.full(n, delta), vx, ["ay"], start_time=0.0)["ay"]
    tail = ay[-round(1.0 / step):]
    spread = (tail.max() - tail.min()) / abs(tail[-1])
    if not spread <= consistency:
        raise RuntimeError(f"constant-steer run at {vx} m/s has not settled: ay spread {spread:.3g}")
    return float(ay[-1] / delta)


@dataclass
class StepSteerRun:
    """The time histories of one step steer through the FMU (SI units) and the FMU's warnings."""

    manoeuvre: StepSteer
    amplitude: float  # final front-wheel steer [rad]
    t: np.ndarray
    delta: np.ndarray  # held steer per step (one value fewer than t)
    signals: dict  # name -> values at t
    warnings: list = field(default_factory=list)  # messages the FMU logged with status Warning

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]

    @property
    def time_zero(self) -> float:
        return self.manoeuvre.time_zero

    def steady(self, name: str, window: float = 1.0, consistency: float = 1e-6) -> float:
        """The signal's final value, after checking it is constant over the last `window` s."""
        y = self.signals[name]
        tail = y[-max(2, round(window / self.manoeuvre.step)):]
        scale = max(abs(tail[-1]), 1e-12)
        if not (tail.max() - tail.min()) / scale <= consistency:
            raise RuntimeError(f"{name} has not settled by the end of the step steer")
        return float(tail[-1])


def run(driver, manoeuvre: StepSteer, start_values: dict, amplitude: float) -> StepSteerRun:
    """The step steer with final steer `amplitude` [rad] through `driver` (a ChassisDriver)."""
    t, delta = manoeuvre.steer(amplitude)
    first_log = len(driver.log)
    driver.initialise(start_values, delta=delta[0], vx=manoeuvre.vx)
    signals = driver.run(manoeuvre.step, delta, manoeuvre.vx, SIGNALS, start_time=0.0)
    warnings = [r.message for r in driver.log[first_log:] if r.status_name == "Warning"]
    return StepSteerRun(manoeuvre, amplitude, t, delta, signals, warnings)


def run_for_target(driver, manoeuvre: StepSteer, start_values: dict) -> StepSteerRun:
    """The step steer whose steady-state lateral acceleration is `manoeuvre.ay_target`."""
    gain = steady_ay_gain(driver, manoeuvre.vx, start_values)
    return run(driver, manoeuvre, start_values, manoeuvre.ay_target / gain)


def indicators(result: StepSteerRun) -> dict:
    """The five indicators of paper Table 7 (model-spec section 5) from one run, display units:
    yaw-rate response, peak and settling times [s], yaw-rate overshoot [%], peak |sideslip| [deg]."""
    r = iso7401.step_indicators(result.t, result["yawRate"], result.time_zero,
                                steady=result.steady("yawRate"))
    _, beta_max = iso7401.peak_magnitude(result.t, result["sideslip"])
    return {
        "response_time_s": r.response_time,
        "peak_time_s": r.peak_time,
        "settling_time_s": r.settling_time,
        "overshoot_pct": 100.0 * r.overshoot,
        "peak_sideslip_deg": math.degrees(beta_max),
    }


# The ordering the paper's Table 7 shows and model-spec section 5 requires: the oscillatable
# chassis has the smaller value of every indicator.
def ordering(oscillatable: dict, fixed: dict) -> dict:
    """{indicator: True if the oscillatable chassis has the smaller value}."""
    return {k: oscillatable[k] < fixed[k] for k in oscillatable}
