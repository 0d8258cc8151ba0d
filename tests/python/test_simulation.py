"""FMU outputs against the independent reference (reference.py) while simulating.

Tolerance 1e-9 relative, with an absolute floor of 1e-9 times the signal's peak: both sides
step the same exact zero-order-hold solution, so only rounding separates them.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

import reference
from cases import CONFIGURATIONS, KMH, SPEED_100, assert_signals_match, manoeuvre

RTOL = 1e-9
OUTPUTS = list(reference.REAL_OUTPUTS)


def grid(n: int, h: float) -> np.ndarray:
    return np.arange(n + 1) * h


def test_fmu_follows_the_reference_through_a_manoeuvre(driver, configuration):
    """Steer steps and sines with speed ramping 60 -> 120 km/h, all Real outputs, both chassis,
    with and without pivot offsets (e1 = 0.15 m, e2 = -0.05 m)."""
    h = 0.01
    delta, vx = manoeuvre(h, 8.0)
    driver.initialise(configuration.start_values(), delta=delta[0], vx=vx[0])
    got = driver.run(h, delta, vx, OUTPUTS)
    expected = reference.simulate(configuration, grid(delta.size, h), delta, vx)
    assert_signals_match(got, expected, RTOL)
    assert np.max(np.abs(expected["yawRate"])) > 0.05  # the manoeuvre really excites the model


def test_simulate_fmu_with_input_table_and_start_values(fmu_file):
    """fmpy's standard co-simulation driver: input table (time, delta, vx), parameter start
    values. The table has one row per communication point, so the inputs fmpy samples at the
    start of each step are exactly the table's values, held over the step."""
    p = CONFIGURATIONS["oscillatable-offsets"].replace(Kb=30.0 / reference.DEG, Cb=12.0 / reference.DEG)
    h = 0.02
    delta, vx = manoeuvre(h, 6.0)
    n = delta.size
    table = np.zeros(n + 1, dtype=[("time", np.float64), ("delta", np.float64), ("vx", np.float64)])
    table["time"] = grid(n, h)
    table["delta"] = np.append(delta, delta[-1])
    table["vx"] = np.append(vx, vx[-1])
    result = simulate_fmu(
        str(fmu_file), fmi_type="CoSimulation", start_time=0.0, stop_time=n * h, output_interval=h,
        input=table, output=OUTPUTS, start_values={k: v for k, v in p.start_values().items()
                                                   if k in ("Kb", "Cb", "e1", "e2", "packLocked")},
    )
    assert result["time"].size == n + 1
    np.testing.assert_allclose(result["time"], grid(n, h), rtol=1e-12, atol=1e-12)
    expected = reference.simulate(p, grid(n, h), delta, vx)
    assert_signals_match({k: result[k] for k in OUTPUTS}, expected, RTOL)


@pytest.mark.parametrize("params", [
    reference.Params(),
    reference.Params(Kb=40.0 / reference.DEG, Cb=9.0 / reference.DEG, lc=1.1, Izb=250.0, a=1.4, b=1.2,
                     m=1800.0, Caf=100000.0, Car=150000.0),
], ids=["paper", "changed"])
def test_calculated_parameters(driver, params):
    """l, springStiffness, damperCoefficient, packDampingRatio, packNaturalFrequency and
    understeerGradient follow the parameters that are set (model-spec section 2)."""
    driver.initialise(params.start_values())
    got = driver.get(reference.CALCULATED_PARAMETERS)
    expected = [getattr(params, n) for n in reference.CALCULATED_PARAMETERS]
    np.testing.assert_allclose(got, expected, rtol=1e-12)


@pytest.mark.parametrize("chassis", ["oscillatable-offsets", "fixed"])
def test_direct_feed_through_without_a_step(driver, chassis):
    """After setReal(delta) (or vx) and no doStep, ay and the slip angles and forces already
    answer the new input, exactly as the reference computes them from the unchanged state."""
    p = CONFIGURATIONS[chassis]
    h, n = 0.01, 100
    delta, vx = np.full(n, 0.01), np.full(n, SPEED_100)
    driver.initialise(p.start_values(), delta=delta[0], vx=vx[0])
    driver.run(h, delta, vx, ["ay"])
    stepper = reference.ZohStepper(p)
    for k in range(n):
        stepper.step(delta[k], vx[k], h)

    ay_before = driver.get(["ay"])[0]
    driver.set_inputs(0.03, SPEED_100)
    got = dict(zip(OUTPUTS, driver.get(OUTPUTS)))
    expected = stepper.outputs(0.03, SPEED_100)
    assert abs(got["ay"] - ay_before) > 1.0  # a 0.02 rad steer change moves ay by Caf/m*0.02 ~ 1.6 m/s2
    assert_signals_match({k: [v] for k, v in got.items()}, {k: [expected[k]] for k in OUTPUTS}, RTOL)

    driver.set_inputs(0.03, 20.0)  # and a new speed, still without a step
    got = dict(zip(OUTPUTS, driver.get(OUTPUTS)))
    expected = stepper.outputs(0.03, 20.0)
    assert_signals_match({k: [v] for k, v in got.items()}, {k: [expected[k]] for k in OUTPUTS}, RTOL)


def test_results_do_not_depend_on_the_communication_step(new_driver):
    """5 s with inputs piecewise constant on a 100 ms grid, run with 1 ms, 10 ms and 100 ms
    steps: the values at the common 100 ms instants agree to 1e-10 (exact ZOH stepping)."""
    p = CONFIGURATIONS["oscillatable-offsets"]
    coarse = 0.1
    j = np.arange(50)
    delta_coarse = 0.02 * np.sin(0.7 * j) + 0.01 * (j >= 20)
    vx_coarse = (60.0 + 1.2 * j) * KMH
    runs = {}
    for h in (0.001, 0.01, 0.1):
        per = round(coarse / h)
        driver = new_driver()
        driver.initialise(p.start_values(), delta=delta_coarse[0], vx=vx_coarse[0])
        out = driver.run(h, np.repeat(delta_coarse, per), np.repeat(vx_coarse, per), OUTPUTS)
        runs[h] = {k: v[::per] for k, v in out.items()}
    for h in (0.001, 0.01):
        assert_signals_match(runs[h], runs[0.1], 1e-10, context=f"h = {h} s vs 0.1 s")


def test_tunable_parameters_change_mid_run(driver):
    """Kb and Cb set between steps (they are tunable) act from the next step on, as in the
    reference; calculated parameters that depend on them follow."""
    p0 = CONFIGURATIONS["oscillatable"]
    p1 = p0.replace(Kb=10.0 / reference.DEG, Cb=30.0 / reference.DEG)
    h = 0.01
    delta, vx = manoeuvre(h, 6.0)
    half = delta.size // 2
    driver.initialise(p0.start_values(), delta=delta[0], vx=vx[0])
    first = driver.run(h, delta[:half], vx[:half], OUTPUTS)
    driver.set_values({"Kb": p1.Kb, "Cb": p1.Cb})
    second = driver.run(h, delta[half:], vx[half:], OUTPUTS)
    np.testing.assert_allclose(driver.get(["springStiffness", "packDampingRatio"]),
                               [p1.springStiffness, p1.packDampingRatio], rtol=1e-12)

    stepper = reference.ZohStepper(p0)
    expected = []
    for k in range(delta.size):
        if k == half:
            stepper.set_params(p1)
        stepper.step(delta[k], vx[k], h)
        expected.append(stepper.outputs(delta[k], vx[k]))
    got = {k: np.concatenate([first[k][1:], second[k][1:]]) for k in OUTPUTS}
    assert_signals_match(got, {k: np.array([e[k] for e in expected]) for k in OUTPUTS}, RTOL)


def test_pack_stroke_flag_and_warning(driver):
    """|psi_b| > packStrokeMax sets packStrokeExceeded and logs a warning; nothing else
    changes (the pack angle still follows the linear reference). packStrokeMax is tunable:
    lowered from 8 deg to 1 deg mid-run, the flag follows the new limit at once."""
    p = CONFIGURATIONS["oscillatable"]
    h, n = 0.005, 600
    lowered = p.replace(packStrokeMax=1.0 * reference.DEG)
    delta = np.where(np.arange(n) * h < 0.2, 0.0, 0.12)  # sharp step steer: psi_b peaks near 9 deg
    driver.initialise(p.start_values(), delta=0.0, vx=SPEED_100)
    stepper = reference.ZohStepper(p)
    flags, expected_flags = [], []
    for k in range(n):
        if k == n // 2:
            driver.set_values({"packStrokeMax": lowered.packStrokeMax})
            stepper.set_params(lowered)
        driver.step(delta[k], SPEED_100, h, t=k * h)
        stepper.step(delta[k], SPEED_100, h)
        expected = stepper.outputs(delta[k], SPEED_100)
        assert driver.get(["packAngle"])[0] == pytest.approx(expected["packAngle"], rel=RTOL, abs=1e-12)
        margin = abs(abs(expected["packAngle"]) - stepper.p.packStrokeMax)
        if margin > 1e-9 * stepper.p.packStrokeMax:  # not ambiguous within rounding
            flags.append(driver.get_bool(["packStrokeExceeded"])[0])
            expected_flags.append(expected["packStrokeExceeded"])
    assert flags == expected_flags, (
        f"packStrokeExceeded differs from |psi_b| > packStrokeMax at "
        f"{sum(f != e for f, e in zip(flags, expected_flags))} of {len(flags)} steps")
    assert any(expected_flags[: n // 2]) and any(expected_flags[n // 2:]) and not all(expected_flags)
    warnings = [r for r in driver.log if r.status_name == "Warning" and "pack" in r.message.lower()]
    assert warnings, f"no warning about the pack logged when the stroke was exceeded; log: {driver.log}"
