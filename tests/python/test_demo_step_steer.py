"""The step steer of the demonstration (chassis_demo.step_steer) through the FMU: paper Tables 6
and 7 at 100 km/h, and the Table 3 manoeuvre at 40 km/h used by the pack map."""

from __future__ import annotations

import numpy as np
import pytest

import reference
from cases import CONFIGURATIONS
from chassis_demo import step_steer
from chassis_demo.paper import CHASSIS, TABLE7


@pytest.fixture(scope="module")
def table6_runs(chassis_fmu):
    driver = chassis_fmu.driver()
    try:
        return {name: step_steer.run_for_target(driver, step_steer.TABLE6_MANOEUVRE, values)
                for name, values in CHASSIS.items()}
    finally:
        driver.close()


def linear_steady_ay_gain(p, vx):
    """Steady ay/delta of the reference model: ay = vx r with r from A x + B delta = 0."""
    a, b = reference.state_space(p, vx)
    return vx * float(np.linalg.solve(a, -b[:, 0])[1])


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_the_steer_amplitude_gives_the_target_lateral_acceleration(table6_runs, chassis):
    run = table6_runs[chassis]
    m = step_steer.TABLE6_MANOEUVRE
    assert run.steady("ay") == pytest.approx(6.0, rel=1e-6)
    assert run.amplitude == pytest.approx(6.0 / linear_steady_ay_gain(CONFIGURATIONS[chassis], m.vx), rel=1e-7)


def test_both_chassis_get_the_same_steer(table6_runs):
    assert table6_runs["oscillatable"].amplitude == pytest.approx(table6_runs["fixed"].amplitude, rel=1e-9)


def test_the_ramp_is_held_at_mid_step_with_the_ramps_integral(table6_runs):
    run = table6_runs["fixed"]
    m = run.manoeuvre
    assert run.delta[0] == 0.0 and run.delta[-1] == run.amplitude
    ideal_integral = run.amplitude * (m.duration - m.ramp_start - m.ramp / 2)
    assert run.delta.sum() * m.step == pytest.approx(ideal_integral, rel=1e-12)
    assert run.time_zero == pytest.approx(m.ramp_start + 0.05)


def test_the_oscillatable_chassis_wins_all_five_indicators_as_in_table7(table6_runs):
    """model-spec section 5: shorter response, peak and settling times, smaller overshoot and
    smaller peak sideslip, for the FMU as for the paper's ADAMS/Car numbers."""
    ind = {name: step_steer.indicators(run) for name, run in table6_runs.items()}
    fmu = step_steer.ordering(ind["oscillatable"], ind["fixed"])
    assert fmu == {k: True for k in TABLE7["oscillatable"]}, ind
    assert step_steer.ordering(TABLE7["oscillatable"], TABLE7["fixed"]) == fmu


def test_indicators_are_plausible_for_the_linear_model(table6_runs):
    """Sanity of magnitudes (linear tyres: quicker and less overshoot than the paper's ADAMS)."""
    for name, run in table6_runs.items():
        ind = step_steer.indicators(run)
        assert 0.05 < ind["response_time_s"] < ind["peak_time_s"] < ind["settling_time_s"] < 1.0
        assert 0.0 < ind["overshoot_pct"] < TABLE7[name]["overshoot_pct"]
        assert ind["peak_sideslip_deg"] > 0.0


def test_the_fmu_warns_that_6_m_s2_is_beyond_linear_tyres(table6_runs):
    for run in table6_runs.values():
        assert any("ayLinearMax" in w for w in run.warnings), run.warnings


def test_table3_manoeuvre_reaches_8_m_s2_at_40_km_h(driver):
    values = {"packLocked": False}
    run = step_steer.run_for_target(driver, step_steer.TABLE3_MANOEUVRE, values)
    assert run.manoeuvre.vx == pytest.approx(40 / 3.6)
    assert run.steady("ay") == pytest.approx(8.0, rel=1e-6)
