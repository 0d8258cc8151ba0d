"""The FMU-driving and frequency-response code, checked on a pure-Python stand-in of the FMU
(reference_slave.ReferenceSlave) whose exact answers are known: no FMU needed.

If these pass and the same measurement through the FMU misses paper Table 5, the FMU is wrong,
not the measurement.
"""

from __future__ import annotations

import numpy as np
import pytest

import chassis_demo.frequency_response as fr
import reference
from cases import (CONFIGURATIONS, MEASUREMENT_ACCURACY, SPEED_100, assert_signals_match,
                   indicator_deviations, manoeuvre)
from chassis_demo.driver import ChassisDriver
from reference_slave import VARIABLES, ReferenceSlave


@pytest.fixture
def stand_in():
    return ChassisDriver(ReferenceSlave(), VARIABLES)


def test_driver_run_follows_the_co_simulation_output_convention(stand_in):
    """ChassisDriver.run gives y_0 = g(x_0, u_0), y_k+1 = g(x_k+1, u_k): what reference.simulate
    computes (ay and the slip angles carry the direct feed-through of the held input)."""
    p = CONFIGURATIONS["oscillatable-offsets"]
    h = 0.01
    delta, vx = manoeuvre(h, 3.0)
    stand_in.initialise(p.start_values(), delta=delta[0], vx=vx[0])
    got = stand_in.run(h, delta, vx, reference.REAL_OUTPUTS)
    expected = reference.simulate(p, np.arange(delta.size + 1) * h, delta, vx)
    assert_signals_match(got, expected, rtol=1e-12, names=reference.REAL_OUTPUTS)
    assert stand_in.slave.steps == delta.size


@pytest.mark.parametrize("f_hz", [0.1, 1.0, 2.0])
def test_sine_dwell_measures_the_analytic_response(stand_in, f_hz):
    p = CONFIGURATIONS["oscillatable"]
    measured = fr.sine_dwell(stand_in, f_hz, SPEED_100, p.start_values())
    exact = reference.frequency_response(p, SPEED_100, f_hz)
    # The residual error (aliasing of the held input's harmonics, see the module docstring)
    # stays far inside Table 5's tolerances (0.06 dB, 0.02 deg at 0.1 Hz).
    assert abs(measured / exact - 1) < 1e-4
    assert fr.phase_deg(measured) == pytest.approx(fr.phase_deg(exact), abs=0.005)


def test_sine_dwell_refuses_an_unsettled_measurement(stand_in):
    """The consistency check is live: 0.5 s of settling is far too little at 100 km/h."""
    with pytest.raises(RuntimeError, match="not settled"):
        fr.sine_dwell(stand_in, 1.0, SPEED_100, {}, fr.SineDwell(settle_time=0.5))


def test_static_gain_is_the_analytic_zero_frequency_gain(stand_in):
    p = CONFIGURATIONS["fixed"]
    measured = fr.static_gain(stand_in, SPEED_100, p.start_values())
    assert measured == pytest.approx(reference.frequency_response(p, SPEED_100, 0.0).real, rel=1e-8)


def test_table5_indicators_through_the_driver_match_the_analytic_ones(stand_in):
    """Resonance search and 45-degree crossing, on the harder (flat-peaked) oscillatable chassis."""
    p = CONFIGURATIONS["oscillatable"]
    measured = fr.table5_indicators(stand_in, SPEED_100, p.start_values())
    exact = reference.table5_indicators(p, SPEED_100)
    off = indicator_deviations(measured, exact, MEASUREMENT_ACCURACY)
    assert not off, f"(measured, analytic): {off}"
    assert measured["evaluations"] <= 25  # the search stays cheap enough for the FMU suite
