"""The PathFollower driver FMU under fmpy: validation, short Co-Simulation and Model Exchange
runs against a closed-form reference written here, a bad path file refused with an error status
and a logged reason, a relative path file found in the FMU's resources folder.

FMU: $DRIVER_FMU_PATH, default fmus/PathFollower.fmu (built by `cargo xtask fmu`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp
from scipy.linalg import expm, solve_discrete_are
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error
from fmpy.validation import validate_fmu

from chassis_demo.driver import _LOG_SINKS, CALLBACKS, ChassisFmu

REPO_ROOT = Path(__file__).resolve().parents[2]
V = 100.0 / 3.6
# The documented defaults (README, driver section): the law's preview, weight and sampling, and the hands.
PREVIEW_TIME, PREVIEW_MIN, STEERING_WEIGHT, LQ_STEP = 4.0, 1.0, 0.1334, 0.02
RATIO, RATE_MAX, LAG = 16.9, math.radians(800.0), 0.1
# The driver's internal model: the fixed chassis's nominal linear values (docs/model-spec.md).
M, IZ, A, B, CAF, CAR = 1570.0, 2230.0, 1.25, 1.31, 124896.0, 197736.0


@pytest.fixture(scope="session")
def driver_fmu(driver_fmu_file, tmp_path_factory):
    return ChassisFmu(driver_fmu_file, unzip_dir=tmp_path_factory.mktemp("driver"))


def test_fmpy_validates_with_no_problem(driver_fmu_file):
    assert validate_fmu(str(driver_fmu_file)) == []


def straight_line_law(offset: float, vx: float) -> tuple[float, float]:
    """(alpha, beta) of the LQ preview command u = alpha + beta delta (front wheel angle) on the
    straight reference line y = 0 (the ISO course's entry lane, extended before the entry
    line), the car at y = offset heading along +x with no yaw rate nor lateral velocity: every
    previewed point is at Y = -offset. A second implementation of the README's law: the model
    sampled by the exact matrix exponential (scipy), not Runge-Kutta, the DARE by scipy's
    solver, not by Riccati iteration."""
    vd = max(vx, 1.0)
    vs = max(vd, 5.0)
    f = np.array([
        [0.0, vd, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, -(CAF + CAR) / (M * vs), -(A * CAF - B * CAR) / (M * vs) - vd, CAF / M],
        [0.0, 0.0, -(A * CAF - B * CAR) / (IZ * vs), -(A * A * CAF + B * B * CAR) / (IZ * vs), A * CAF / IZ],
        [0.0, 0.0, 0.0, 0.0, -1.0 / LAG],
    ])
    g = np.array([0.0, 0.0, 0.0, 0.0, 1.0 / LAG])
    # Van Loan: expm of [[F, g], [0, 0]] h holds exp(F h) and int_0^h exp(F s) g ds.
    big = np.zeros((6, 6))
    big[:5, :5], big[:5, 5] = f, g
    e = expm(big * LQ_STEP)
    a, b = e[:5, :5], e[:5, 5:6]
    # The cost weighs the hands' rate v = u - delta: z+ = (A + B e_delta') z + B v.
    a_v = a + b @ np.eye(5)[4:5]
    q = np.diag([1.0, 0.0, 0.0, 0.0, 0.0])
    p = solve_discrete_are(a_v, b, q, np.array([[STEERING_WEIGHT]]))
    s = STEERING_WEIGHT + (b.T @ p @ b).item()
    k = (b.T @ p @ a_v / s).ravel()
    closed = a_v - b @ k[None, :]
    n = round(max(PREVIEW_TIME, PREVIEW_MIN / vd) / LQ_STEP)
    v = np.eye(5)[0]
    preview = []
    for _ in range(n):
        preview.append((b.ravel() @ v) / s)
        v = closed.T @ v
    # u = v + delta = -k z + delta + sum_j preview_j w_j, z = (0, 0, 0, 0, delta), w_j = -offset.
    return -offset * sum(preview), 1.0 - k[4]


def lag_with_rate_limit(u: float, t: np.ndarray, start: float = 0.0) -> np.ndarray:
    """sw(t) from `start` for d sw/dt = clamp((u - sw)/LAG, +-RATE_MAX) with u held: a ramp,
    then exponential."""
    band = RATE_MAX * LAG
    e = u - start
    ramp = max(abs(e) - band, 0.0) / RATE_MAX
    return np.where(
        t <= ramp,
        start + math.copysign(RATE_MAX, e) * t,
        u - math.copysign(min(abs(e), band), e) * np.exp(-(t - ramp) / LAG),
    )


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("offset", [0.5, -3.0])  # 3 m: the command exceeds the rate limit's band
def test_short_run_matches_the_closed_form(driver_fmu_file, fmi_type, offset):
    # 200 m before the entry line: the 4 s preview (111 m) stays on the straight for the run.
    start = {"x": -200.0, "y": offset, "yaw": 0.0, "vx": V, "yawRate": 0.0}
    r = simulate_fmu(
        str(driver_fmu_file),
        fmi_type=fmi_type,
        stop_time=0.5,
        step_size=1e-3,
        output_interval=1e-3,
        start_values=start,
        output=["steeringWheelAngle", "delta", "lateralError", "headingError", "coneClearance", "courseDone"],
    )
    alpha, beta = straight_line_law(offset, V)
    # The wheel's command is steeringRatio (alpha + beta delta) = RATIO alpha + beta sw.
    if fmi_type == "CoSimulation":
        # The command is held over each step from the angle at its start, the angle advanced
        # over it in closed form.
        expected = np.zeros_like(r["time"])
        for k in range(1, len(expected)):
            u = RATIO * alpha + beta * expected[k - 1]
            expected[k] = lag_with_rate_limit(u, np.array([1e-3]), start=expected[k - 1])[0]
        # The FMU integrates its internal model by Runge-Kutta at half its fastest time constant,
        # this reference by the matrix exponential: they agree to about 1e-6 of the command.
        tol = 1e-5 * np.max(np.abs(expected))
    else:
        sol = solve_ivp(lambda _t, sw: np.clip((RATIO * alpha + (beta - 1.0) * sw) / LAG, -RATE_MAX, RATE_MAX),
                        (0.0, r["time"][-1]), [0.0], t_eval=r["time"], rtol=1e-10, atol=1e-12, max_step=1e-3)
        expected = sol.y[0]
        tol = 1e-4 * np.max(np.abs(expected))
    assert np.max(np.abs(expected)) > 0.05, "the wheel turns"
    np.testing.assert_allclose(r["steeringWheelAngle"], expected, rtol=0, atol=tol)
    np.testing.assert_allclose(r["delta"], r["steeringWheelAngle"] / RATIO, rtol=1e-12)
    np.testing.assert_allclose(r["lateralError"], offset, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["headingError"], 0.0, atol=1e-12)
    # 200 m before the entry line, the nearest cone is the entry's own, (0, +-(1.1 b + 0.25)/2).
    half_lane = (1.1 * 1.8 + 0.25) / 2
    nearest = math.hypot(200.0 - 4.7 / 2, max(abs(offset - math.copysign(half_lane, offset)) - 0.9, 0.0))
    np.testing.assert_allclose(r["coneClearance"], nearest, rtol=1e-12)
    assert not r["courseDone"].any()


def run_initialisation(driver_fmu, start: dict[str, object]):
    """Instantiate with a recording logger, set start values, leave initialization mode."""
    slave = driver_fmu.new_slave()
    log: list = []
    _LOG_SINKS[slave.instanceName] = log
    slave.instantiate(callbacks=CALLBACKS, loggingOn=True)
    vr = {name: v.value_reference for name, v in driver_fmu.variables.items()}
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in start.items():
        if isinstance(value, str):
            slave.setString([vr[name]], [value])
        else:
            slave.setInteger([vr[name]], [value])
    try:
        slave.exitInitializationMode()
        return slave, vr, log, None
    except FMICallException as e:
        return slave, vr, log, e


@pytest.mark.parametrize("content, reason", [
    (None, "cannot read"),
    ("", "no points"),
    ("x,y\n0,0\n", "at least 2 points"),
    ("x,y\n0,0\n1,abc\n", "line 3"),
    ("x,y\n0,0\nnan,1\n", "line 3"),
    ("x,y\n0,0\n0,0\n5,0\n", "line 3"),
])
def test_a_bad_path_file_fails_initialization_with_the_reason(driver_fmu, tmp_path, content, reason):
    file = tmp_path / "path.csv"
    if content is not None:
        file.write_text(content)
    slave, _, log, error = run_initialisation(driver_fmu, {"course": 3, "pathFile": str(file)})
    try:
        assert error is not None, "a bad path file must fail fmi2ExitInitializationMode"
        assert error.status == fmi2Error and error.function == "fmi2ExitInitializationMode"
        messages = [r.message for r in log if r.status >= fmi2Error]
        assert any(reason in m and "path file" in m for m in messages), messages
    finally:
        slave.freeInstance()


def test_a_relative_path_file_is_read_from_the_resources_folder(driver_fmu):
    slave, vr, log, error = run_initialisation(driver_fmu, {"course": 3, "pathFile": "example_path.csv"})
    try:
        assert error is None, [r.message for r in log]
        # The example's arc length, from its points here.
        points = np.loadtxt(REPO_ROOT / "path-follower" / "resources" / "example_path.csv", delimiter=",", skiprows=1)
        length = np.hypot(*np.diff(points, axis=0).T).sum()
        assert slave.getReal([vr["courseLength"]])[0] == pytest.approx(length, rel=1e-12)
        assert slave.getReal([vr["coneClearance"]])[0] == 1000.0, "no cones on a path file"
        slave.setReal([vr["x"], vr["y"]], [10.0, -0.25])
        assert slave.getReal([vr["lateralError"]])[0] == pytest.approx(-0.25, abs=1e-12)
    finally:
        slave.freeInstance()


def test_an_internal_model_too_stiff_to_predict_is_an_error_not_a_nan(driver_fmu):
    # A neuromuscular lag of a nanosecond: the preview's Runge-Kutta steps are capped, so the
    # prediction overflows; the step must say so with fmi2Error and a reason, and no NaN may
    # come out of the outputs read before.
    slave, vr, log, error = run_initialisation(driver_fmu, {"course": 1})
    try:
        assert error is None, [r.message for r in log]
        slave.reset()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([vr["neuromuscularLag"], vr["vx"], vr["y"]], [1e-9, 20.0, 0.5])
        slave.exitInitializationMode()
        with pytest.raises(FMICallException) as raised:
            slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert raised.value.status == fmi2Error
        messages = [r.message for r in log if r.status >= fmi2Error]
        assert any("did not stay finite" in m for m in messages), messages
    finally:
        slave.freeInstance()
