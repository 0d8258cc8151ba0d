"""Paper Table 5 (model-spec section 5) reproduced THROUGH the FMU, for both chassis at
100 km/h: sine dwell and a constant-steer run via FMU2Slave (demo/chassis_demo/frequency_response.py, whose
method is validated on the analytic reference in test_frequency_response_method.py)."""

from __future__ import annotations

import pytest

from cases import assert_table5_is_the_linear_models, assert_table5_meets_the_paper, table5_of_both_chassis


@pytest.fixture(scope="module")
def measured_table5(chassis_fmu):
    """Indicators of both chassis, measured once per module (the measurement is the costly part)."""
    return table5_of_both_chassis(lambda: chassis_fmu.driver(logging_on=False))


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_fmu_reproduces_paper_table5(measured_table5, chassis):
    assert_table5_meets_the_paper(measured_table5, chassis, "FMU")


@pytest.mark.parametrize("chassis", ["oscillatable", "fixed"])
def test_fmu_response_equals_the_linear_models(measured_table5, chassis):
    """Much tighter than the paper's rounding: the FMU's response is the linear model's (the
    bounds are the measurement's own accuracy, shown on the reference stand-in)."""
    assert_table5_is_the_linear_models(measured_table5, chassis, "FMU")
