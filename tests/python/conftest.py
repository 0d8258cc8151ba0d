"""Shared fixtures and comparison helpers of the Python verification suite.

The FMU under test is $FMU_PATH, by default fmus/OscillatablePackChassis.fmu (built by
`cargo xtask fmu`). A missing FMU makes every test that needs it fail (never skip).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The FMU driver and the measurements live in the demonstration's library, demo/chassis_demo.
sys.path.insert(0, str(ROOT / "demo"))

import reference  # noqa: E402
from cases import CONFIGURATIONS  # noqa: E402
from chassis_demo.driver import ChassisFmu, fmu_path  # noqa: E402


class FmuMissing(Exception):
    """The FMU under test does not exist."""


def _existing_fmu(path: Path, what: str, remedy: str) -> Path:
    if not path.is_file():
        raise FmuMissing(f"{what} not found at {path}: {remedy}")
    return path


def _companion_fmu(env: str, model: str, remedy: str) -> Path:
    return _existing_fmu(Path(os.environ.get(env, ROOT / "fmus" / f"{model}.fmu")), f"{model} FMU", remedy)


@pytest.fixture(scope="session")
def fmu_file():
    remedy = "run `cargo xtask fmu` from the repository root first (or set FMU_PATH to the FMU to test)."
    return _existing_fmu(fmu_path(), "FMU", remedy)


@pytest.fixture(scope="session")
def steering_fmu_file():
    return _companion_fmu("STEERING_FMU_PATH", "SteeringGenerator",
                          "build it first (ssp/README.md says how), or set STEERING_FMU_PATH to it.")


@pytest.fixture(scope="session")
def driver_fmu_file():
    return _companion_fmu("DRIVER_FMU_PATH", "PathFollower", "run `cargo xtask fmu` first, or set DRIVER_FMU_PATH to it.")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A missing FMU is the test's failure, not a fixture error and never a skip: report it
    as a failed test with the message alone."""
    outcome = yield
    report = outcome.get_result()
    if report.when == "setup" and call.excinfo is not None and call.excinfo.errisinstance(FmuMissing):
        report.when = "call"
        report.longrepr = str(call.excinfo.value)


@pytest.fixture(scope="session")
def chassis_fmu(fmu_file, tmp_path_factory):
    """The FMU, extracted once for the whole session."""
    return ChassisFmu(fmu_file, unzip_dir=tmp_path_factory.mktemp("fmu"))


@pytest.fixture(scope="session")
def model_description(chassis_fmu):
    return chassis_fmu.model_description


@pytest.fixture
def new_driver(chassis_fmu):
    """Factory of fresh FMU instances (ChassisDriver), freed at the end of the test."""
    drivers = []

    def make(logging_on: bool = True):
        driver = chassis_fmu.driver(logging_on=logging_on)
        drivers.append(driver)
        return driver

    yield make
    for driver in drivers:
        driver.close()


@pytest.fixture
def driver(new_driver):
    """One fresh FMU instance."""
    return new_driver()


@pytest.fixture(params=list(CONFIGURATIONS), ids=list(CONFIGURATIONS))
def configuration(request) -> reference.Params:
    return CONFIGURATIONS[request.param]
