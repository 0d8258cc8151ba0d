"""Low speed and standstill (model-spec section 6 and the contract's low-speed rule): finite,
continuous outputs for every vx >= 0, no yaw or lateral drift at standstill."""

from __future__ import annotations

import math

import numpy as np
import pytest

import reference
from cases import CONFIGURATIONS, assert_signals_match

OUTPUTS = list(reference.REAL_OUTPUTS)
RTOL = 1e-9


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_standstill_with_steer_does_not_move(driver, chassis):
    """vx = 0 and delta = 0.1 rad for 2 s from rest: everything finite, no yaw rate and no
    lateral velocity appear (a standing vehicle does not yaw because its wheels are steered)."""
    p = CONFIGURATIONS[chassis]
    h, n = 0.01, 200
    driver.initialise(p.start_values(), delta=0.1, vx=0.0)
    got = driver.run(h, np.full(n, 0.1), np.zeros(n), OUTPUTS)
    for name, values in got.items():
        assert np.all(np.isfinite(values)), name
    assert np.all(np.abs(got["yawRate"]) <= 1e-12)
    assert np.all(np.abs(got["vy"]) <= 1e-12)
    expected = reference.simulate(p, np.arange(n + 1) * h, 0.1, 0.0)
    assert_signals_match(got, expected, RTOL)


def test_speed_sweep_through_low_speed_follows_the_reference(driver):
    """vx sweeping 0 -> 2 m/s (through vxLow = 0.5 m/s) with a steer sine: finite outputs,
    equal to the reference's regularised model, and continuous in time (no jump at vxLow)."""
    p = CONFIGURATIONS["oscillatable-offsets"]
    h, n = 0.005, 1200
    t = np.arange(n) * h
    vx = 2.0 * t / t[-1]
    delta = 0.1 * np.sin(2 * math.pi * 0.5 * t)
    driver.initialise(p.start_values(), delta=delta[0], vx=vx[0])
    got = driver.run(h, delta, vx, OUTPUTS)
    for name, values in got.items():
        assert np.all(np.isfinite(values)), name
    expected = reference.simulate(p, np.arange(n + 1) * h, delta, vx)
    assert_signals_match(got, expected, RTOL)
    # Continuity in time: no step-to-step change larger than a few times the typical one.
    for name in ("yawRate", "vy", "ay", "alphaFront", "FyRear"):
        jumps = np.abs(np.diff(got[name]))
        assert jumps.max() <= 20 * np.median(jumps) + 1e-12, name


def test_outputs_are_continuous_in_vx_across_vx_low(driver):
    """Direct feed-through at one state: vx just below and just above vxLow give outputs that
    differ by no more than the size of the change (no switch between two models)."""
    p = CONFIGURATIONS["oscillatable"]
    h, n = 0.01, 100
    driver.initialise(p.start_values(), delta=0.05, vx=1.0)
    driver.run(h, np.full(n, 0.05), np.full(n, 1.0), ["yawRate"])
    values = {}
    for vx in (p.vxLow * (1 - 1e-7), p.vxLow, p.vxLow * (1 + 1e-7)):
        driver.set_inputs(0.05, vx)
        values[vx] = driver.get(OUTPUTS)
    below, at, above = values.values()
    scale = np.maximum(np.abs(at), 1e-12)
    assert np.all(np.abs(below - at) <= 1e-5 * scale)
    assert np.all(np.abs(above - at) <= 1e-5 * scale)


def test_motion_decays_when_the_vehicle_stops(driver):
    """Turning at 10 m/s, braking to standstill in 2 s, then 5 s at rest with the wheels still
    steered: yaw rate, lateral velocity and pack motion die out, as in the reference."""
    p = CONFIGURATIONS["oscillatable"]
    h = 0.01
    t = np.arange(800) * h
    vx = np.clip(10.0 * (1 - (t - 1.0) / 2.0), 0.0, 10.0)
    delta = np.full(t.size, 0.05)
    driver.initialise(p.start_values(), delta=delta[0], vx=vx[0])
    got = driver.run(h, delta, vx, OUTPUTS)
    expected = reference.simulate(p, np.arange(t.size + 1) * h, delta, vx)
    assert_signals_match(got, expected, RTOL)
    assert np.abs(got["yawRate"][100]) > 0.05  # it was turning
    for name in ("yawRate", "vy", "packRate", "packAngle"):
        assert abs(got[name][-1]) < 1e-3 * np.max(np.abs(got[name])), name
