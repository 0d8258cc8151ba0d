"""The pack design of the demonstration (chassis_demo.pack_design) through the FMU: the
calculated parameters against the paper's Section 4 digits, and the Table 4 map."""

from __future__ import annotations

import math

import pytest

import reference
from chassis_demo import iso7401, pack_design, step_steer
from chassis_demo.paper import CHASSIS, DEG, PACK_STROKE_DEG, SECTION4, TABLE4


def test_kb_cb_and_damping_ratio_to_the_papers_digits(driver):
    calc = pack_design.calculated_parameters(driver, CHASSIS["oscillatable"])
    assert round(calc["springStiffness"], 2) == SECTION4["kb_N_per_m"]  # 437.13 N/m
    assert round(calc["damperCoefficient"], 2) == SECTION4["cb_Ns_per_m"]  # 314.74 N s/m
    assert round(calc["packDampingRatio"], 2) == SECTION4["damping_ratio"]  # 0.75
    assert calc["Kb"] * DEG == pytest.approx(SECTION4["Kb_Nm_per_deg"], rel=1e-12)
    assert calc["Cb"] * DEG == pytest.approx(SECTION4["Cb_Nms_per_deg"], rel=1e-12)


@pytest.fixture(scope="module")
def pack_map(chassis_fmu):
    driver = chassis_fmu.driver()
    try:
        return pack_design.pack_map(driver)
    finally:
        driver.close()


def test_only_the_unheld_pack_is_unbounded(pack_map):
    unbounded = [(c.Kb, c.Cb) for row in pack_map.cells for c in row if c.unbounded]
    assert unbounded == [(0.0, 0.0)]


def test_the_peak_falls_as_kb_or_cb_rises_as_in_table4(pack_map):
    assert pack_design.falls_along_rows_and_columns(pack_map.peaks_deg().tolist())
    assert pack_design.falls_along_rows_and_columns(TABLE4)


def test_the_fmus_stroke_warning_marks_exactly_the_cells_beyond_8_degrees(pack_map):
    for row in pack_map.cells:
        for c in row:
            if not c.unbounded:
                assert c.stroke_warning == (c.peak_deg > PACK_STROKE_DEG), c


def test_kb_zero_column_is_the_closed_form_izb_r_over_cb(pack_map):
    """With Kb = 0 the pack equation integrates to psi_b = -Izb r_ss / Cb (see pack_design)."""
    m = step_steer.TABLE3_MANOEUVRE
    r_ss = m.ay_target / m.vx
    for i, cb in enumerate(pack_map.cb_deg):
        if cb > 0:
            expected = math.degrees(328.0 * r_ss / (cb / DEG))
            assert pack_map.cells[i][0].peak_deg == pytest.approx(expected, rel=1e-4)


def test_design_point_peak_equals_the_independent_reference(pack_map):
    """The FMU's peak at Kb = 25 N m/deg, Cb = 18 N m s/deg against reference.simulate of the
    same held input, the peak found alike (parabola through the largest of the 5 ms samples)."""
    m = step_steer.TABLE3_MANOEUVRE
    t, delta = m.steer(pack_map.amplitude)
    out = reference.simulate(reference.Params(), t, delta, m.vx)
    _, peak = iso7401.peak_magnitude(t, out["packAngle"])
    assert pack_map.design.peak_deg == pytest.approx(math.degrees(peak), rel=1e-8)
    assert pack_map.design.stroke_warning == (pack_map.design.peak_deg > PACK_STROKE_DEG)
