"""Yaw-rate frequency response r/delta measured THROUGH the FMU (or anything driven alike).

Reusable by the tests and the demonstration. Everything here works on a `ChassisDriver`
(fmu_driver.py), so the same code runs on the real FMU and on a Python stand-in.

Method: sine dwell. The steer input delta = A sin(w t) is applied at constant speed, held over
each communication step of size h (FMI co-simulation: zero-order hold). After the transients
have decayed, the yaw rate is sampled on the communication grid over whole periods and a
least-squares fit of c0 + c1 sin(w t) + c2 cos(w t) gives H = (c1 + j c2) / A.

Why the input is sampled at mid-step: holding a sample taken at the start of each step delays
the input by h/2 (a phase error of w h / 2, 0.18 deg at 1 Hz with h = 1 ms). Holding the sample
taken at t_k + h/2 instead makes the staircase's fundamental exactly A sinc(w h / 2) sin(w t),
i.e. in phase with the ideal sine and only scaled, so we divide by sinc(w h / 2). What remains
is the staircase's harmonics near k/h, which the sampling of the output on the same grid aliases
back onto w. For this model that error is about 1.1 w h^2 relative in gain and as many radians
in phase (w in rad/s, h in s; measured on the analytic model: 3e-6 / 0.0002 deg at 0.1 Hz,
3e-5 / 0.0015 deg at 1 Hz, 6e-5 / 0.0025 deg at 2 Hz with h = 2 ms), hence `max_step` = 2 ms:
some 50 times inside paper Table 5's tolerances.

Transients: the slowest mode of the oscillatable chassis at 100 km/h decays at 1.54 1/s, so
10 s of settling leaves ~2e-7 of it; the fit is repeated over the preceding window of the same
length and the two must agree (`SineDwell.consistency`), which proves the decay rather than
assuming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, minimize_scalar

YAW_RATE = "yawRate"


@dataclass(frozen=True)
class SineDwell:
    """Settings of one sine-dwell measurement."""

    amplitude: float = 0.005  # steer amplitude [rad]; small: the model is linear anyway
    settle_time: float = 10.0  # time before the first fit window [s]
    periods: int = 1  # whole periods per fit window
    samples_per_period: int = 200  # minimum communication steps per period
    max_step: float = 0.002  # largest communication step [s], see the module docstring
    consistency: float = 1e-6  # max relative change of H between the last two windows


@dataclass(frozen=True)
class StaticGain:
    """Settings of the 0 Hz measurement: a long run with constant steer."""

    delta: float = 0.005  # [rad]
    duration: float = 15.0  # [s]
    step: float = 0.01  # [s]
    settled_window: float = 1.0  # the yaw rate must be constant over this last span [s]
    consistency: float = 1e-7  # max relative change of r over that window


def sine_dwell(driver, f_hz: float, vx: float, start_values: dict,
               settings: SineDwell = SineDwell()) -> complex:
    """r/delta [1/s] at f_hz measured through `driver` at constant speed vx [m/s]."""
    w = 2.0 * math.pi * f_hz
    n_per_period = max(settings.samples_per_period, math.ceil(1.0 / (f_hz * settings.max_step)))
    h = 1.0 / (f_hz * n_per_period)
    n_window = settings.periods * n_per_period
    n_settle = math.ceil(settings.settle_time * f_hz) * n_per_period
    n_steps = n_settle + 2 * n_window

    t = np.arange(n_steps + 1) * h
    delta = settings.amplitude * np.sin(w * (t[:-1] + h / 2.0))  # mid-step samples, see above
    driver.initialise(start_values, delta=delta[0], vx=vx)
    r = driver.run(h, delta, vx, [YAW_RATE], start_time=0.0)[YAW_RATE]

    zoh_gain = math.sin(w * h / 2.0) / (w * h / 2.0)

    def fit(first: int) -> complex:
        idx = slice(first, first + n_window)
        basis = np.column_stack([np.sin(w * t[idx]), np.cos(w * t[idx]), np.ones(n_window)])
        (c_sin, c_cos, _), *_ = np.linalg.lstsq(basis, r[idx], rcond=None)
        return complex(c_sin, c_cos) / (settings.amplitude * zoh_gain)

    previous, last = fit(n_settle), fit(n_settle + n_window)
    change = abs(last - previous) / abs(last)
    if not change <= settings.consistency:
        raise RuntimeError(
            f"sine dwell at {f_hz} Hz has not settled: H changed by {change:.3g} (relative) "
            f"between the last two windows; raise settle_time"
        )
    return last


def static_gain(driver, vx: float, start_values: dict, settings: StaticGain = StaticGain()) -> float:
    """Steady-state r/delta [1/s] from a long constant-steer run."""
    n = round(settings.duration / settings.step)
    driver.initialise(start_values, delta=settings.delta, vx=vx)
    r = driver.run(settings.step, np.full(n, settings.delta), vx, [YAW_RATE], start_time=0.0)[YAW_RATE]
    tail = r[-round(settings.settled_window / settings.step):]
    spread = (tail.max() - tail.min()) / abs(tail[-1])
    if not spread <= settings.consistency:
        raise RuntimeError(f"constant-steer run has not settled: spread {spread:.3g} over the last window")
    return r[-1] / settings.delta


def gain_db(h: complex) -> float:
    return 20.0 * math.log10(abs(h))


def phase_deg(h: complex) -> float:
    return math.degrees(math.atan2(h.imag, h.real))


@dataclass
class YawRateResponse:
    """Memoised sine-dwell measurements of one configuration (driver, speed, parameters)."""

    driver: object
    vx: float
    start_values: dict
    settings: SineDwell = SineDwell()
    measured: dict = field(default_factory=dict)  # f_hz -> H

    def __call__(self, f_hz: float) -> complex:
        f_hz = float(f_hz)
        if f_hz not in self.measured:
            self.measured[f_hz] = sine_dwell(self.driver, f_hz, self.vx, self.start_values, self.settings)
        return self.measured[f_hz]

    def resonance(self, bracket=(0.4, 2.0), xatol: float = 0.004) -> tuple[float, float]:
        """(f_r [Hz], gain at f_r [dB]): maximum of |r/delta| by bounded Brent search
        (golden section with parabolic steps)."""
        result = minimize_scalar(lambda f: -gain_db(self(f)), bounds=bracket, method="bounded",
                                 options={"xatol": xatol})
        return float(result.x), -float(result.fun)

    def phase_crossing(self, phase: float = -45.0, bracket=(1.0, 4.0), xtol: float = 1e-3) -> float:
        """Frequency [Hz] where the phase of r/delta reaches `phase` [deg] (Brent root finding)."""
        return float(brentq(lambda f: phase_deg(self(f)) - phase, *bracket, xtol=xtol))


def table5_indicators(driver, vx: float, start_values: dict,
                      settings: SineDwell = SineDwell(),
                      static: StaticGain = StaticGain()) -> dict:
    """The six indicators of the paper's Table 5 (model-spec section 5), measured via `driver`."""
    response = YawRateResponse(driver, vx, start_values, settings)
    f_r, gain_fr = response.resonance()
    return {
        "gain_0Hz_dB": gain_db(static_gain(driver, vx, start_values, static)),
        "f_r_Hz": f_r,
        "gain_fr_dB": gain_fr,
        "phase_0.1Hz_deg": phase_deg(response(0.1)),
        "phase_1Hz_deg": phase_deg(response(1.0)),
        "f_45deg_Hz": response.phase_crossing(-45.0),
        "evaluations": len(response.measured),
    }
