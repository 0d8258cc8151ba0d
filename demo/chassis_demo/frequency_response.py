"""Yaw-rate frequency response r/delta measured THROUGH the FMU (or anything driven alike).

Part of the demonstration's library (demo/chassis_demo); the tests in tests/python import it
from here. Everything here works on a `ChassisDriver` (driver.py), so the same code runs on the
real FMU and on a Python stand-in.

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
from collections.abc import Callable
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
    progress: Callable[[int], None] | None = None  # called with the count after each measurement

    def __call__(self, f_hz: float) -> complex:
        f_hz = float(f_hz)
        if f_hz not in self.measured:
            self.measured[f_hz] = sine_dwell(self.driver, f_hz, self.vx, self.start_values, self.settings)
            if self.progress:
                self.progress(len(self.measured))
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
                      static: StaticGain = StaticGain(), progress=None) -> dict:
    """The six indicators of the paper's Table 5 (model-spec section 5), measured via `driver`.
    `progress(n)` is called after the n-th sine dwell."""
    response = YawRateResponse(driver, vx, start_values, settings, progress=progress)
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


# --------------------------------------------------------------------------------------------
# The whole Bode plot in one run: a multisine.
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Multisine:
    """Settings of a multisine sweep: harmonics k f0 of one period T = 1/f0, summed.

    Each component, sampled at mid-step and held, behaves exactly as a sine dwell does (see the
    module docstring): the staircase's fundamental at f_k is A_k sinc(w_k h / 2) times the ideal
    sine, and its images near n/h +- f_k alias back onto f_k alone when the output is sampled on
    the same grid, so the components do not leak into each other and each has the sine dwell's
    accuracy (measured on the analytic model at h = 2 ms: relative error 1.1 w h^2 up to 1 Hz and
    2.2 w h^2 at 4 Hz, 3e-4 at 5 Hz). The output is analysed over whole periods by the DFT at the
    harmonics; two consecutive periods must agree (`consistency`), which proves that the
    transient has gone. One run of 3 x 20 s stands in for some 35 sine dwells.
    """

    f0: float = 0.05  # fundamental [Hz]: the lowest frequency and the spacing of the grid
    f_max: float = 5.0  # highest frequency [Hz]
    points: int = 48  # log-spaced harmonics requested (integers, duplicates merged)
    include: tuple = (0.1, 1.0)  # frequencies [Hz] always on the grid (Table 5's phases)
    rms: float = 0.005  # rms steer [rad]; small (the model is linear anyway)
    step: float = 0.002  # communication step [s], as SineDwell.max_step
    settle_periods: int = 1  # periods before the two analysed ones
    consistency: float = 1e-6  # max relative change of H between the two analysed periods

    def harmonics(self) -> np.ndarray:
        k_max = round(self.f_max / self.f0)
        k = np.round(np.logspace(0.0, math.log10(k_max), self.points)).astype(int)
        extra = [round(f / self.f0) for f in self.include]
        return np.unique(np.concatenate([k, extra]))


def multisine_response(driver, vx: float, start_values: dict,
                       settings: Multisine = Multisine()) -> tuple[np.ndarray, np.ndarray]:
    """(f [Hz], r/delta [1/s] complex) at the harmonics of `settings`, from one run at speed vx."""
    k = settings.harmonics()
    n_period = round(1.0 / (settings.f0 * settings.step))
    h = 1.0 / (settings.f0 * n_period)  # exactly n_period steps per period
    if 2 * k.max() >= n_period:
        raise ValueError("the step is too large for the highest harmonic")
    f = k * settings.f0
    w = 2.0 * math.pi * f
    amplitude = settings.rms * math.sqrt(2.0 / k.size)  # equal amplitudes
    phases = -math.pi * np.arange(k.size) * (np.arange(k.size) + 1) / k.size  # Schroeder: low crest factor
    n_steps = (settings.settle_periods + 2) * n_period
    t = np.arange(n_steps + 1) * h
    mid = t[:-1] + h / 2.0
    delta = amplitude * np.cos(np.outer(mid, w) + phases).sum(axis=1)
    driver.initialise(start_values, delta=delta[0], vx=vx)
    r = driver.run(h, delta, vx, [YAW_RATE], start_time=0.0)[YAW_RATE]

    # Input actually seen at f: A sinc(w h / 2) exp(j phase); output by DFT over one period.
    applied = amplitude * np.sin(w * h / 2.0) / (w * h / 2.0) * np.exp(1j * phases)

    def analyse(period: int) -> np.ndarray:
        idx = slice(period * n_period, (period + 1) * n_period)
        basis = np.exp(-1j * np.outer(w, t[idx]))
        return (2.0 / n_period) * (basis @ r[idx]) / applied

    previous, last = analyse(settings.settle_periods), analyse(settings.settle_periods + 1)
    change = np.max(np.abs(last - previous) / np.abs(last))
    if not change <= settings.consistency:
        raise RuntimeError(f"multisine response has not settled: H changed by {change:.3g} "
                           "(relative) between the two analysed periods; raise settle_periods")
    return f, last
