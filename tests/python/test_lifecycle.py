"""Instance life cycle: reset, FMU state save/restore/serialise, refused inputs and parameters."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

import reference
from cases import CONFIGURATIONS, SPEED_100, manoeuvre

OUTPUTS = list(reference.REAL_OUTPUTS)
H = 0.01
DELTA, VX = manoeuvre(H, 4.0)
HALF = DELTA.size // 2


def run_manoeuvre(driver, start=0, stop=DELTA.size):
    return driver.run(H, DELTA[start:stop], VX[start:stop], OUTPUTS, start_time=start * H)


def assert_identical(a: dict, b: dict):
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_reset_gives_a_bit_identical_second_run(new_driver):
    """fmi2Reset returns to the state right after instantiation, start values included: a run
    with non-default parameters, a reset, and a run with default parameters must equal a fresh
    instance's run with default parameters, bit for bit."""
    p = CONFIGURATIONS["oscillatable"]
    driver = new_driver()
    driver.initialise(p.replace(Kb=5.0, e1=0.3).start_values(), delta=DELTA[0], vx=VX[0])
    run_manoeuvre(driver)
    driver.initialise({}, delta=DELTA[0], vx=VX[0])  # reset; parameters left at their start values
    after_reset = run_manoeuvre(driver)
    driver.initialise({}, delta=DELTA[0], vx=VX[0])
    again = run_manoeuvre(driver)

    fresh = new_driver()
    fresh.initialise({}, delta=DELTA[0], vx=VX[0])
    assert_identical(after_reset, run_manoeuvre(fresh))
    assert_identical(after_reset, again)


def test_get_and_set_fmu_state_rewinds(driver):
    p = CONFIGURATIONS["oscillatable-offsets"]
    driver.initialise(p.start_values(), delta=DELTA[0], vx=VX[0])
    run_manoeuvre(driver, 0, HALF)
    state = driver.slave.getFMUstate()
    try:
        first = run_manoeuvre(driver, HALF)
        driver.slave.setFMUstate(state)
        second = run_manoeuvre(driver, HALF)
    finally:
        driver.slave.freeFMUstate(state)
    assert_identical(first, second)


def test_serialized_state_restores_in_the_same_and_in_another_instance(new_driver):
    p = CONFIGURATIONS["oscillatable-offsets"]
    driver = new_driver()
    driver.initialise(p.start_values(), delta=DELTA[0], vx=VX[0])
    run_manoeuvre(driver, 0, HALF)
    state = driver.slave.getFMUstate()
    blob = driver.slave.serializeFMUstate(state)
    driver.slave.freeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    first = run_manoeuvre(driver, HALF)

    restored = driver.slave.deSerializeFMUstate(blob)
    driver.slave.setFMUstate(restored)
    driver.slave.freeFMUstate(restored)
    assert_identical(first, run_manoeuvre(driver, HALF))

    # A second instance, initialised with default parameters, takes over the whole state:
    # parameters (the offsets) included.
    other = new_driver()
    other.initialise({}, delta=DELTA[0], vx=VX[0])
    restored = other.slave.deSerializeFMUstate(blob)
    other.slave.setFMUstate(restored)
    other.slave.freeFMUstate(restored)
    assert_identical(first, run_manoeuvre(other, HALF))


def test_corrupt_serialized_state_is_refused(driver):
    driver.initialise({}, delta=0.0, vx=SPEED_100)
    state = driver.slave.getFMUstate()
    blob = driver.slave.serializeFMUstate(state)
    driver.slave.freeFMUstate(state)
    with pytest.raises(FMICallException):
        driver.slave.deSerializeFMUstate(blob[: len(blob) // 2])


def error_records(driver):
    return [r for r in driver.log if r.status >= fmi2Error]


@pytest.mark.parametrize("name, value", [
    ("delta", math.nan), ("delta", math.inf), ("vx", math.nan), ("vx", -1.0),
])
def test_invalid_inputs_are_refused_with_an_error_and_a_message(driver, name, value):
    driver.initialise({}, delta=0.0, vx=SPEED_100)
    driver.step(0.0, SPEED_100, H)
    with pytest.raises(FMICallException) as raised:
        driver.slave.setReal([driver.vr(name)], [value])
    assert raised.value.status == fmi2Error
    records = error_records(driver)
    assert records, "the logger heard nothing"
    assert any(name in r.message for r in records), f"no message names {name}: {records}"


def test_negative_mass_is_refused_at_the_latest_by_exit_initialization_mode(driver):
    driver.enter_initialisation({}, delta=0.0, vx=SPEED_100)
    with pytest.raises(FMICallException) as raised:
        driver.set_values({"m": -1.0})
        driver.slave.exitInitializationMode()
    assert raised.value.status == fmi2Error
    assert raised.value.function in ("fmi2SetReal", "fmi2ExitInitializationMode")
    records = error_records(driver)
    assert records, "the logger heard nothing"
    assert any(re.search(r"\bm\b|mass", r.message) for r in records), f"no message names m: {records}"



@pytest.mark.parametrize("name, value", [("m", 1600.0), ("packLocked", True), ("e1", 0.1)])
def test_fixed_parameters_are_refused_after_initialisation(driver, name, value):
    """Only inputs and tunable parameters may change during the simulation (FMI 2.0 state
    machine); a fixed parameter set then must be refused, not silently taken or ignored."""
    driver.initialise({}, delta=0.0, vx=SPEED_100)
    driver.step(0.0, SPEED_100, H)
    with pytest.raises(FMICallException) as raised:
        driver.set_values({name: value})
    assert raised.value.status == fmi2Error
    assert any(name in r.message for r in error_records(driver)), driver.log


def test_accumulated_communication_time_is_accepted(driver):
    """Importers often accumulate t += h; 0.1 added 50 times is not 5.0 exactly, and the FMU
    must take such communication points as the end of the previous step."""
    driver.initialise({}, delta=0.01, vx=SPEED_100)
    t = 0.0
    for _ in range(50):
        driver.step(0.01, SPEED_100, 0.1, t=t)
        t += 0.1
    assert t != 5.0
    assert np.isfinite(driver.get(OUTPUTS)).all()


def test_two_instances_do_not_share_state(new_driver):
    """Two instances stepped alternately, with different parameters and inputs, each follow
    their own reference (no global state in the shared library)."""
    first, second = new_driver(), new_driver()
    p1, p2 = CONFIGURATIONS["oscillatable"], CONFIGURATIONS["fixed-offsets"]
    first.initialise(p1.start_values(), delta=DELTA[0], vx=VX[0])
    second.initialise(p2.start_values(), delta=-DELTA[0], vx=VX[-1])
    ref1, ref2 = reference.ZohStepper(p1), reference.ZohStepper(p2)
    for k in range(200):
        first.step(DELTA[k], VX[k], H, t=k * H)
        second.step(-DELTA[k], VX[-1], H, t=k * H)
        ref1.step(DELTA[k], VX[k], H)
        ref2.step(-DELTA[k], VX[-1], H)
    assert first.get(["yawRate"])[0] == pytest.approx(ref1.outputs(DELTA[199], VX[199])["yawRate"], rel=1e-9)
    assert second.get(["yawRate"])[0] == pytest.approx(ref2.outputs(-DELTA[199], VX[-1])["yawRate"], rel=1e-9)
