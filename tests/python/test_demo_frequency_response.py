"""The Bode sweep of the demonstration (chassis_demo.frequency_response.multisine_response): one
multisine run per chassis, on the pure-Python stand-in and through the FMU, against the analytic
r/delta of the independent reference. (Table 5 through the FMU, with the sine dwell the
demonstration prints, is test_fmu_frequency_response.py.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

import chassis_demo.frequency_response as fr
import reference
from cases import CONFIGURATIONS, SPEED_100
from chassis_demo.driver import ChassisDriver
from chassis_demo.paper import CHASSIS
from reference_slave import VARIABLES, ReferenceSlave

# Accuracy of the method, as that of the sine dwell (frequency_response.py): the held input's
# images alias back onto each frequency, relative error about 1.1 to 2.2 w h^2 (w in rad/s).
H = fr.Multisine().step


def assert_matches_analytic(f, measured, p):
    exact = reference.frequency_response(p, SPEED_100, f)
    w = 2 * math.pi * f
    rel = np.abs(measured / exact - 1)
    assert np.all(rel < 3.0 * w * H**2), f"worst {rel.max():.3g} at {f[np.argmax(rel / w)]} Hz"
    phase = np.abs(np.degrees(np.angle(measured / exact)))
    assert np.all(phase < np.degrees(3.0 * w * H**2))


def test_the_grid_spans_the_paper_figure_and_holds_table5_phases():
    f = fr.Multisine().harmonics() * fr.Multisine().f0
    assert f[0] == pytest.approx(0.05) and f[-1] == pytest.approx(5.0)
    assert np.any(np.isclose(f, 0.1)) and np.any(np.isclose(f, 1.0))
    assert f.size >= 30 and np.all(np.diff(f) > 0)


def test_multisine_on_the_stand_in_measures_the_analytic_response():
    p = CONFIGURATIONS["oscillatable"]
    f, h = fr.multisine_response(ChassisDriver(ReferenceSlave(), VARIABLES), SPEED_100, p.start_values())
    assert_matches_analytic(f, h, p)


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_multisine_through_the_fmu_is_the_linear_models_response(driver, chassis):
    f, h = fr.multisine_response(driver, SPEED_100, CHASSIS[chassis])
    assert_matches_analytic(f, h, CONFIGURATIONS[chassis])
    # and it agrees with the sine dwell that Table 5 uses
    dwell = fr.sine_dwell(driver, 1.0, SPEED_100, CHASSIS[chassis])
    assert abs(h[np.isclose(f, 1.0)][0] / dwell - 1) < 1e-4


def test_multisine_refuses_an_unsettled_measurement(driver):
    with pytest.raises(RuntimeError, match="not settled"):
        fr.multisine_response(driver, SPEED_100, CHASSIS["oscillatable"], fr.Multisine(settle_periods=0))
