"""The equivalent-inertia search of the demonstration (chassis_demo.equivalent_inertia) through the
FMU, against the paper's Figure 9(a): 390 kg m2 less inertia for the fixed chassis.

Why the linear model gives 382 and not 390 kg m2: the paper rounded the oscillatable chassis's
45-degree frequency, 2.0416 Hz in the linear model, up to 2.05 Hz (Table 5), and reduced Iz until
the fixed chassis reached 2.05 Hz; aiming at 2.05 Hz the same search lands on 391 kg m2 (tested
below). Either way the answer is within 40 kg m2 of the paper's.
"""

from __future__ import annotations

import pytest
from scipy.optimize import brentq

import reference
from cases import SPEED_100
from chassis_demo import equivalent_inertia
from chassis_demo.paper import FIGURE9, TABLE5


@pytest.fixture(scope="module")
def target():
    """The oscillatable chassis's 45-degree frequency (linear model; the FMU's is tested equal to
    it within 0.002 Hz in test_fmu_frequency_response.py)."""
    return reference.table5_indicators(reference.Params(), SPEED_100)["f_45deg_Hz"]


def reference_Iz(f45):
    """Independent answer: the analytic phase of the reference's fixed chassis, Brent over Iz."""
    def residual(iz):
        p = reference.Params(packLocked=True, Iz=iz)
        return float(reference.phase_deg(reference.frequency_response(p, SPEED_100, f45))) + 45.0
    return brentq(residual, 1200.0, 2230.0, xtol=1e-9)


def test_search_lands_within_40_kg_m2_of_the_papers_390(driver, target):
    found = equivalent_inertia.search(driver, target, SPEED_100)
    assert abs(found.reduction - FIGURE9["reduction"]) <= 40.0, found.reduction
    assert found.Iz_equivalent == pytest.approx(reference_Iz(target), abs=1.0)
    assert len(found.iterates) <= 12
    check = equivalent_inertia.check(driver, found.Iz_equivalent, SPEED_100)
    assert check["f_45deg_Hz"] == pytest.approx(target, abs=0.002)
    assert check["gain_fr_dB"] == pytest.approx(FIGURE9["gain_fr_to_dB"], abs=0.06)


def test_with_the_papers_rounded_target_the_reduction_is_390(driver):
    found = equivalent_inertia.search(driver, TABLE5["oscillatable"]["f_45deg_Hz"], SPEED_100)
    assert found.reduction == pytest.approx(FIGURE9["reduction"], abs=5.0)
