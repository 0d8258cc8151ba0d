"""Shared test data and comparison helpers (imported by the tests; fixtures are in conftest.py)."""

from __future__ import annotations

import math

import numpy as np

import chassis_demo.frequency_response as fr
import reference
from chassis_demo.paper import TABLE5, TABLE5_TOLERANCE  # noqa: F401 (re-exported to the tests)

KMH = 1.0 / 3.6
SPEED_100 = 100.0 * KMH

# Parameter sets used across the tests: the paper's design point and offset pivots, for the
# oscillatable and the fixed chassis.
CONFIGURATIONS = {
    "oscillatable": reference.Params(),
    "fixed": reference.Params(packLocked=True),
    "oscillatable-offsets": reference.Params(e1=0.15, e2=-0.05),
    "fixed-offsets": reference.Params(e1=0.15, e2=-0.05, packLocked=True),
}

# Paper Table 5 (model-spec section 5) and the tolerances the spec says a correct model meets,
# TABLE5 and TABLE5_TOLERANCE, are imported above from the one home of the paper's numbers,
# the demonstration's chassis_demo/paper.py (on sys.path through conftest.py).

# How closely the sine-dwell measurement (chassis_demo/frequency_response.py) reproduces the exact
# indicators of the linear model: its own accuracy, shown on the reference stand-in.
MEASUREMENT_ACCURACY = {"gain_0Hz_dB": 1e-6, "f_r_Hz": 0.005, "gain_fr_dB": 0.001,
                        "phase_0.1Hz_deg": 0.001, "phase_1Hz_deg": 0.005, "f_45deg_Hz": 0.002}


def indicator_deviations(measured: dict, target: dict, tolerance: dict) -> dict:
    """{indicator: (measured, target)} for each indicator off by more than its tolerance."""
    return {k: (measured[k], target[k]) for k, tol in tolerance.items()
            if not abs(measured[k] - target[k]) <= tol}


def table5_deviations(measured: dict, chassis: str) -> dict:
    """Indicators outside the spec's tolerance around the paper's Table 5."""
    return indicator_deviations(measured, TABLE5[chassis], TABLE5_TOLERANCE)


# The checks of a Table 5 measured through an FMU (table5_of_both_chassis), one of its chassis;
# `fmu` names the FMU in the message (the same checks serve the FMI 2.0 and the 3.0 FMU).
def assert_table5_meets_the_paper(measured: dict, chassis: str, fmu: str) -> None:
    off = table5_deviations(measured[chassis], chassis)
    assert not off, f"{chassis}: ({fmu}, paper) outside the spec's tolerance: {off}"


def assert_table5_is_the_linear_models(measured: dict, chassis: str, fmu: str) -> None:
    exact = reference.table5_indicators(CONFIGURATIONS[chassis], SPEED_100)
    off = indicator_deviations(measured[chassis], exact, MEASUREMENT_ACCURACY)
    assert not off, f"{chassis}: ({fmu}, linear model) differ: {off}"


def manoeuvre(h: float, duration: float):
    """A demanding input history on the grid t_k = k h: steer steps and sines, speed ramp.

    delta: +0.02 rad step at 0.5 s, -0.03 rad step at 2 s, plus a 0.7 Hz sine of 0.01 rad from
    3 s and a 2.3 Hz sine of 0.004 rad from 5 s; vx: 60 km/h, ramp to 120 km/h between 1 s and
    6 s. One value per step, sampled at the start of the step and held over it.
    """
    t = np.arange(round(duration / h)) * h
    delta = (0.02 * (t >= 0.5) - 0.03 * (t >= 2.0)
             + 0.01 * np.sin(2 * math.pi * 0.7 * (t - 3.0)) * (t >= 3.0)
             + 0.004 * np.sin(2 * math.pi * 2.3 * (t - 5.0)) * (t >= 5.0))
    vx = (60.0 + 60.0 * np.clip((t - 1.0) / 5.0, 0.0, 1.0)) * KMH
    return delta, vx


def assert_signals_match(actual: dict, expected: dict, rtol: float, names=None, context: str = ""):
    """Every signal equal within rtol relative, with an absolute floor of rtol * peak|expected|
    so that zero crossings do not demand the impossible. A signal that is identically zero in
    the reference must be exactly zero."""
    failures = []
    for name in names or actual:
        a, e = np.asarray(actual[name], float), np.asarray(expected[name], float)
        assert a.shape == e.shape, f"{name}: shape {a.shape} != {e.shape}"
        atol = rtol * np.max(np.abs(e))
        err = np.abs(a - e)
        bad = ~(err <= atol + rtol * np.abs(e))  # NaN counts as bad
        if bad.any():
            k = int(np.argmax(np.where(np.isnan(err), np.inf, err)))
            failures.append(f"{name}: {int(bad.sum())}/{bad.size} samples off, worst at index {k}: "
                            f"FMU {a[k]!r} vs reference {e[k]!r} (|diff| {err[k]:.3g}, "
                            f"allowed {atol + rtol * abs(e[k]):.3g})")
    assert not failures, (context + ": " if context else "") + "; ".join(failures)


def table5_of_both_chassis(make_driver):
    """The Table 5 indicators of both chassis at 100 km/h, each measured through a new driver
    from `make_driver()` (closed afterwards): the costly part of the Table 5 tests."""
    results = {}
    for chassis in ("oscillatable", "fixed"):
        driver = make_driver()
        try:
            results[chassis] = fr.table5_indicators(driver, SPEED_100, CONFIGURATIONS[chassis].start_values())
        finally:
            driver.close()
    return results
