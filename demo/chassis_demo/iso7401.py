"""Step-steer indicators of ISO 7401 (lateral transient response), as model-spec section 5 and
the paper's Table 7 use them, computed from sampled time histories.

Definitions:
- time zero: the instant the steering input reaches 50 % of its ramp (`time_zero`);
- response time: from time zero until the response first reaches 90 % of its steady state;
- peak response time: from time zero until the response's peak;
- overshoot: (peak - steady) / steady;
- settling time: from time zero until the response enters, for the last time, the band of
  +-5 % around its steady state;
- peak sideslip: the largest |beta| (`peak_magnitude`).

Samples are interpolated, so the indicators do not snap to the sample grid: crossings of a
level linearly between the two samples that bracket it, the peak by the parabola through the
largest sample and its neighbours. Responses of either sign are handled (normalised by the
steady state).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RESPONSE_LEVEL = 0.9  # fraction of the steady state that defines the response time
SETTLING_BAND = 0.05  # half-width of the settling band, relative to the steady state


def time_zero(ramp_start: float, ramp_duration: float) -> float:
    """ISO 7401 time zero: 50 % of a steering ramp that starts at `ramp_start` [s]."""
    return ramp_start + 0.5 * ramp_duration


@dataclass(frozen=True)
class StepIndicators:
    """ISO 7401 indicators of one response; times are measured from time zero [s]."""

    steady: float  # steady-state value (signal units)
    peak: float  # peak value (signal units, same sign as `steady`)
    response_time: float
    peak_time: float
    settling_time: float

    @property
    def overshoot(self) -> float:
        """(peak - steady) / steady, a fraction (0.1 = 10 %)."""
        return (self.peak - self.steady) / self.steady


def _crossing(t: np.ndarray, y: np.ndarray, i: int, level: float) -> float:
    """Time where y crosses `level` between samples i and i + 1 (linear interpolation)."""
    y0, y1 = y[i], y[i + 1]
    if y1 == y0:
        return float(t[i])
    return float(t[i] + (level - y0) / (y1 - y0) * (t[i + 1] - t[i]))


def _parabolic_peak(t: np.ndarray, y: np.ndarray, i: int) -> tuple[float, float]:
    """(time, value) of the vertex of the parabola through samples i-1, i, i+1 (uniform or not);
    the sample itself at either end of the record."""
    if i == 0 or i == y.size - 1:
        return float(t[i]), float(y[i])
    x = t[i - 1:i + 2] - t[i]
    c2, c1, c0 = np.polyfit(x, y[i - 1:i + 2], 2)
    if c2 >= 0.0:  # not a maximum (flat top): keep the sample
        return float(t[i]), float(y[i])
    dt = -c1 / (2.0 * c2)
    return float(t[i] + dt), float(c0 + c1 * dt + c2 * dt * dt)


def step_indicators(t, y, t0: float, steady: float | None = None,
                    level: float = RESPONSE_LEVEL, band: float = SETTLING_BAND) -> StepIndicators:
    """ISO 7401 indicators of the step response y(t) [any unit] with time zero t0 [s].

    `steady` is the steady-state value; by default the last sample (the record must then be long
    enough to have settled). The record must start before the response leaves zero and end
    inside the settling band.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1 or t.size < 3:
        raise ValueError("t and y must be 1-D arrays of the same length (at least 3 samples)")
    steady = float(y[-1]) if steady is None else float(steady)
    if steady == 0.0:
        raise ValueError("the steady state is zero: no step to measure")
    s = y / steady  # normalised: rises from 0 towards 1

    above = np.nonzero(s >= level)[0]
    if above.size == 0:
        raise ValueError(f"the response never reaches {level:.0%} of its steady state")
    i = int(above[0])
    if i == 0:
        raise ValueError("the response is already past the response level at the first sample")
    t_response = _crossing(t, s, i - 1, level)

    t_peak, s_peak = _parabolic_peak(t, s, int(np.argmax(s)))

    outside = np.nonzero(np.abs(s - 1.0) > band)[0]
    if outside.size == 0:
        raise ValueError("the response never leaves the settling band: no step to measure")
    j = int(outside[-1])
    if j == s.size - 1:
        raise ValueError("the response has not settled into the band by the end of the record")
    boundary = 1.0 + band if s[j] > 1.0 else 1.0 - band
    t_settle = _crossing(t, s, j, boundary)

    return StepIndicators(steady=steady, peak=s_peak * steady, response_time=t_response - t0,
                          peak_time=t_peak - t0, settling_time=t_settle - t0)


def peak_magnitude(t, y) -> tuple[float, float]:
    """(time [s], value) of the largest |y| (parabolic refinement); value is |y|max >= 0."""
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(y, dtype=float))
    return _parabolic_peak(t, a, int(np.argmax(a)))
