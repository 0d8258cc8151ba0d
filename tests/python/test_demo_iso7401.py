"""The ISO 7401 indicator code (demo/chassis_demo/iso7401.py) on a signal whose indicators are
known analytically: the unit step response of an underdamped second-order system,

    y(t) = 1 - exp(-zeta wn t) / sqrt(1 - zeta^2) sin(wd t + acos zeta),   wd = wn sqrt(1 - zeta^2),

with overshoot exp(-zeta pi / sqrt(1 - zeta^2)) at the peak time pi / wd. The 90 % response time
and the 5 % settling time are found here independently of the code under test, by root finding
on the closed form: the settling time is the crossing of the band edge that follows the last
extremum outside the band (the extrema lie at n pi / wd, |y - 1| = exp(-zeta wn n pi / wd) there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from chassis_demo import iso7401


def second_order(t, zeta: float, wn: float) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    wd = wn * math.sqrt(1.0 - zeta**2)
    y = 1.0 - np.exp(-zeta * wn * t) / math.sqrt(1.0 - zeta**2) * np.sin(wd * t + math.acos(zeta))
    return np.where(t >= 0.0, y, 0.0)


def exact_indicators(zeta: float, wn: float, level: float = 0.9, band: float = 0.05) -> dict:
    wd = wn * math.sqrt(1.0 - zeta**2)
    t_peak = math.pi / wd
    y = lambda t: float(second_order(t, zeta, wn))  # noqa: E731
    t_response = brentq(lambda t: y(t) - level, 1e-9, t_peak, xtol=1e-14)
    # last extremum outside the band: n pi / wd with exp(-zeta wn n pi / wd) > band
    n_last = math.floor(math.log(1.0 / band) / (zeta * wn * math.pi / wd))
    if n_last == 0:  # never overshoots past the band: the settling is the rise into it
        t_settle = brentq(lambda t: y(t) - (1.0 - band), 1e-9, t_peak, xtol=1e-14)
    else:
        edge = 1.0 + band if n_last % 2 == 1 else 1.0 - band  # odd extrema are maxima
        t_settle = brentq(lambda t: y(t) - edge, n_last * math.pi / wd, (n_last + 1) * math.pi / wd,
                          xtol=1e-14)
    return {"response_time": t_response, "peak_time": t_peak,
            "overshoot": math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2)), "settling_time": t_settle}


@pytest.mark.parametrize("zeta, wn", [(0.3, 10.0), (0.5, 12.0), (0.65, 8.0), (0.2, 20.0), (0.8, 10.0)])
def test_indicators_of_a_sampled_second_order_step_response(zeta, wn):
    """Sampled at 1 ms from 0.2 s before the step: the interpolated indicators are within 1e-5 s
    and 1e-6 (overshoot) of the closed form; the step at t0 = 0.2 s is time zero. zeta = 0.8
    never leaves the band once in it (settling = the rise into it)."""
    t0 = 0.2
    t = np.arange(0.0, t0 + 12.0 / (zeta * wn), 0.001)
    y = second_order(t - t0, zeta, wn)
    got = iso7401.step_indicators(t, y, t0, steady=1.0)
    exact = exact_indicators(zeta, wn)
    assert got.response_time == pytest.approx(exact["response_time"], abs=1e-5)
    assert got.peak_time == pytest.approx(exact["peak_time"], abs=1e-5)
    assert got.overshoot == pytest.approx(exact["overshoot"], abs=1e-6)
    assert got.settling_time == pytest.approx(exact["settling_time"], abs=1e-5)
    assert got.steady == 1.0


def test_case_with_many_band_exits_is_really_tested():
    """The light damping case leaves the band several times (so 'last entry' matters)."""
    wd = 20.0 * math.sqrt(1 - 0.2**2)
    assert math.floor(math.log(20.0) / (0.2 * 20.0 * math.pi / wd)) >= 4


def test_negative_scaled_response_and_default_steady_state():
    """A response of the other sign and any scale (like the sideslip or a right turn) gives the
    same times and overshoot; the steady state defaults to the last sample."""
    zeta, wn, t0 = 0.5, 12.0, 0.1
    t = np.arange(0.0, 3.0, 0.001)
    y = -0.37 * second_order(t - t0, zeta, wn)
    got = iso7401.step_indicators(t, y, t0)
    exact = exact_indicators(zeta, wn)
    assert got.steady == pytest.approx(-0.37, rel=1e-7)  # 2.9 s after the step: settled to 1e-8
    assert got.peak == pytest.approx(-0.37 * (1 + exact["overshoot"]), rel=1e-6)
    assert got.overshoot == pytest.approx(exact["overshoot"], abs=1e-6)
    assert got.response_time == pytest.approx(exact["response_time"], abs=1e-5)
    assert got.settling_time == pytest.approx(exact["settling_time"], abs=1e-5)


def test_time_zero_is_half_way_through_the_ramp():
    assert iso7401.time_zero(0.5, 0.1) == pytest.approx(0.55)


def test_peak_magnitude_of_a_sampled_sine():
    """|y|max by the parabola through the largest sample: exact to O(h^3) for a smooth peak."""
    t = np.arange(0.0, 1.0, 0.01)
    t_peak, peak = iso7401.peak_magnitude(t, -2.0 * np.sin(2 * math.pi * (t - 0.123)))
    assert peak == pytest.approx(2.0, rel=1e-4)
    assert t_peak == pytest.approx(0.123 + 0.25, abs=1e-4)


def test_unsettled_and_flat_records_are_refused():
    zeta, wn = 0.2, 20.0
    t = np.arange(0.0, 0.05 + math.pi / (wn * math.sqrt(1 - zeta**2)), 0.001)  # ends at the peak
    y = second_order(t - 0.05, zeta, wn)
    with pytest.raises(ValueError, match="not settled"):
        iso7401.step_indicators(t, y, 0.05, steady=1.0)
    with pytest.raises(ValueError, match="zero"):
        iso7401.step_indicators(t, np.zeros_like(t), 0.05)
