"""The native batch runner (batch-runner/, the module fmi_batch_runner) against fmpy.

Reference: the same cases through the demo's fmpy driver (ChassisDriver, a fresh FMU2Slave
instance per case, the ISO 7401 functions of chassis_demo.iso7401 on its traces). The runner
runs them as one batch on 2 threads, instances reused through fmi2Reset. Traces, start-value
echoes and crossings must be bit-identical; the parabolic peaks agree to rounding (numpy's
polyfit is a least-squares SVD, the port solves the 3 x 3 system exactly). Then the sweep's
rows through both engines, bad input, and a second FMU (the workspace's steering generator).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import fmi_batch_runner
from cases import CONFIGURATIONS, manoeuvre
from chassis_demo import iso7401, step_steer, sweep
from chassis_demo.paper import DEG

OUTPUTS = ("yawRate", "packAngle", "sideslip", "ay", "vy", "packRate", "packMoment", "alphaFront", "alphaRear",
           "FyFront", "FyRear")
ECHOES = ("packDampingRatio", "packNaturalFrequency", "understeerGradient", "l")
# Parabolic peaks: polyfit against the exact parabola. The peak's value is well conditioned; its
# time is not where the peak is flat (the vertex of a nearly straight parabola moves with any
# rounding, numpy's or the port's), so it is compared to a millionth of the sampling step.
PEAK_REL = 1e-12
PEAK_TIME_ABS = 1e-6 * step_steer.TABLE6_MANOEUVRE.step


@pytest.fixture(scope="module")
def runner(fmu_file, tmp_path_factory):
    return fmi_batch_runner.Runner(str(fmu_file), threads=2, extract_dir=str(tmp_path_factory.mktemp("native")))


def step_steer_case(m: step_steer.StepSteer, start_values: dict, amplitude: float) -> dict:
    t, delta = m.steer(amplitude)
    return {"start_values": start_values, "inputs": {"delta": (t[:-1], delta), "vx": m.vx},
            "stop_time": float(t[-1]), "step_size": m.step}


def sample_cases():
    """(name, native case, fmpy run) pairs: step steers of both chassis and several mounts, in
    both dynamics modes, and
    the demanding manoeuvre of the simulation tests (steer steps and sines, a speed ramp: every
    input changes every step)."""
    m = step_steer.TABLE6_MANOEUVRE
    out = []
    for locked in (False, True):
        for kb, cb, amplitude in ((25.0, 18.0, 0.035), (5.0, 2.0, 0.02), (0.0, 10.0, -0.03), (80.0, 0.0, 0.01)):
            values = {"packLocked": locked, "Kb": kb / DEG, "Cb": cb / DEG}

            def fmpy_run(driver, values=values, amplitude=amplitude):
                r = step_steer.run(driver, m, values, amplitude)
                return r.t, r.signals

            out.append((f"step locked={locked} Kb={kb} Cb={cb}", step_steer_case(m, values, amplitude), fmpy_run))
        # The nonlinear mode (an Enumeration start value), past the friction limit: the
        # embedded integrator's internal steps must come out the same through both engines.
        values = {"packLocked": locked, "dynamics": 2}

        def fmpy_nonlinear(driver, values=values):
            r = step_steer.run(driver, m, values, 0.06)
            return r.t, r.signals

        out.append((f"nonlinear step locked={locked}", step_steer_case(m, values, 0.06), fmpy_nonlinear))
    for name in ("oscillatable-offsets", "fixed"):
        h, duration = 0.002, 8.0
        delta, vx = manoeuvre(h, duration)
        start = CONFIGURATIONS[name].start_values()
        t = np.arange(delta.size) * h

        def fmpy_run(driver, start=start, delta=delta, vx=vx, h=h):
            driver.initialise(start, delta=delta[0], vx=vx[0])
            return np.arange(delta.size + 1) * h, driver.run(h, delta, vx, list(OUTPUTS), start_time=0.0)

        case = {"start_values": start, "inputs": {"delta": (t, delta), "vx": (t, vx)},
                "stop_time": delta.size * h, "step_size": h}
        out.append((f"manoeuvre {name}", case, fmpy_run))
    return out


def test_traces_and_echoes_are_bit_identical_to_fmpy(runner, new_driver):
    cases = sample_cases()
    results = runner.run([c for _, c, _ in cases], outputs=list(OUTPUTS), after_init=list(ECHOES), traces=True)
    assert runner.instances_created <= 2  # reused through fmi2Reset, not one per case
    traces = []
    for (name, case, fmpy_run), r in zip(cases, results, strict=True):
        assert r["ok"], (name, r["error"])
        driver = new_driver()
        t, signals = fmpy_run(driver)
        assert np.array_equal(r["time"], t), name
        for output in signals:
            assert np.array_equal(r["traces"][output], signals[output]), (name, output)
        driver.initialise(case["start_values"])
        for echo in ECHOES:
            try:
                expected = float(driver.get([echo])[0])
            except Exception:  # refused by the FMU: no finite value (packDampingRatio at Kb = 0)
                assert echo in r["refused"] and math.isnan(r["after_init"][echo]), (name, echo)
                driver.initialise(case["start_values"])  # leaves the Error state
            else:
                assert r["after_init"][echo] == expected, (name, echo)
        traces.append(r["traces"]["yawRate"])
    # The cases differ: an identity of the wrong pairs would have failed.
    assert len({tr.tobytes() for tr in traces}) == len(traces)
    assert any(r["refused"] for r in results) and not all(r["refused"] for r in results)


def test_reductions_are_iso7401_on_the_same_samples(runner):
    """The port against chassis_demo.iso7401 on the traces the runner returns; a response that
    has not settled gives the Python's ValueError text for its case alone."""
    m = step_steer.TABLE6_MANOEUVRE
    cases = [c for _, c, _ in sample_cases()[:8]]
    short = step_steer_case(step_steer.StepSteer(vx=m.vx, ay_target=6.0, duration=0.6), {"Kb": 5.0 / DEG}, 0.03)
    cases.append(short)
    reductions = [{"kind": "step", "variable": "yawRate", "time_zero": m.time_zero},
                  {"kind": "step", "variable": "yawRate", "time_zero": m.time_zero, "steady": 0.05, "level": 0.8,
                   "band": 0.1, "name": "given"},
                  {"kind": "peak_abs", "variable": "sideslip"}, {"kind": "peak", "variable": "packAngle"},
                  {"kind": "final", "variable": "yawRate"}, {"kind": "tail", "variable": "ay", "samples": 50}]
    results = runner.run(cases, outputs=["yawRate", "sideslip", "packAngle", "ay"], reductions=reductions, traces=True)
    checked = 0
    for r in results:
        t, tr = r["time"], r["traces"]
        red = r["reductions"]
        for key, steady, level, band in (("step:yawRate", None, 0.9, 0.05), ("given", 0.05, 0.8, 0.1)):
            try:
                want = iso7401.step_indicators(t, tr["yawRate"], m.time_zero, steady=steady, level=level, band=band)
            except ValueError as exc:
                assert red[key] == {"error": str(exc)}
                continue
            got = red[key]
            assert (got["steady"], got["response_time"], got["settling_time"]) == \
                (want.steady, want.response_time, want.settling_time)  # crossings: exact
            assert got["peak"] == pytest.approx(want.peak, rel=PEAK_REL)
            assert got["peak_time"] == pytest.approx(want.peak_time, rel=0.0, abs=PEAK_TIME_ABS)
            assert got["overshoot"] == pytest.approx(want.overshoot, rel=1e-9)
            checked += 1
        when, value = iso7401.peak_magnitude(t, tr["sideslip"])
        assert red["peak_abs:sideslip"]["time"] == pytest.approx(when, rel=0.0, abs=PEAK_TIME_ABS)
        assert red["peak_abs:sideslip"]["value"] == pytest.approx(value, rel=PEAK_REL)
        assert red["peak_abs:sideslip"]["index"] == int(np.argmax(np.abs(tr["sideslip"])))
        # The samples around the peak: iso7401's fit on them is its fit on the whole record.
        for key, trace in (("peak_abs:sideslip", tr["sideslip"]), ("peak:packAngle", tr["packAngle"])):
            around, i = red[key]["around"], red[key]["index"]
            assert np.array_equal(around["y"], trace[around["first"]:around["first"] + around["y"].size])
            assert np.array_equal(around["t"], t[around["first"]:around["first"] + around["t"].size])
            assert around["first"] <= i < around["first"] + around["y"].size
        i = int(np.argmax(tr["packAngle"]))
        when, value = iso7401._parabolic_peak(t, tr["packAngle"], i)
        assert red["peak:packAngle"]["index"] == i
        assert red["peak:packAngle"]["time"] == pytest.approx(when, rel=0.0, abs=PEAK_TIME_ABS)
        assert red["peak:packAngle"]["value"] == pytest.approx(value, rel=PEAK_REL)
        assert red["final:yawRate"] == tr["yawRate"][-1]
        tail = tr["ay"][-50:]
        assert red["tail:ay"] == {"min": tail.min(), "max": tail.max(), "last": tail[-1]}
    assert checked >= 8
    assert "not settled" in results[-1]["reductions"]["given"]["error"]  # the Python said so too


def test_one_case_failing_leaves_the_others_alone(runner):
    good = sample_cases()[0][1]
    bad_mass = {**good, "start_values": {**good["start_values"], "m": -1.0}}
    reversing = {**good, "inputs": {"delta": good["inputs"]["delta"], "vx": (np.array([0.0, 2.0]), np.array([20.0, -1.0]))}}
    unknown = {**good, "start_values": {"noSuchParameter": 1.0}}
    wrong_type = {**good, "start_values": {"packLocked": "yes"}}
    results = runner.run([good, bad_mass, good, reversing, unknown, wrong_type, good], outputs=["yawRate"], traces=True)
    assert [r["ok"] for r in results] == [True, False, True, False, False, False, True]
    assert [r["error_kind"] for r in results] == [None, "fmi2Error", None, "fmi2Error", "UnknownVariable", "WrongType", None]
    assert "must be positive" in results[1]["error"]  # the FMU's own reason, from its logger
    assert "at t = 2 " in results[3]["error"] and "negative" in results[3]["error"]
    assert "noSuchParameter" in results[4]["error"]
    for k in (2, 6):
        assert np.array_equal(results[k]["traces"]["yawRate"], results[0]["traces"]["yawRate"])


def test_bad_input_is_a_clear_error_not_a_crash(runner, tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.fmu"):
        fmi_batch_runner.Runner(str(tmp_path / "missing.fmu"))
    (tmp_path / "not.fmu").write_bytes(b"not a zip")
    with pytest.raises(RuntimeError, match="not.fmu"):
        fmi_batch_runner.Runner(str(tmp_path / "not.fmu"))
    with pytest.raises(KeyError, match="yawRat"):
        runner.run([{}], outputs=["yawRat"])
    with pytest.raises(ValueError, match="not Real"):
        runner.run([{}], reductions=[{"kind": "final", "variable": "packLocked"}])
    with pytest.raises(ValueError, match='unknown key "stop"'):
        runner.run([{"stop": 1.0}])
    with pytest.raises(ValueError, match='reduction kind "mean"'):
        runner.run([{}], reductions=[{"kind": "mean", "variable": "ay"}])
    with pytest.raises(TypeError, match="times, values"):
        runner.run([{"inputs": {"delta": [0.0, 1.0]}}])
    r = runner.run([{"stop_time": 1.0, "step_size": 0.3}, {"inputs": {"delta": (np.array([1.0, 0.0]), np.ones(2))}}])
    assert [x["error_kind"] for x in r] == ["InvalidInput", "InvalidInput"]
    assert "whole number of steps" in r[0]["error"] and "ascending" in r[1]["error"]
    assert runner.variables["Kb"]["type"] == "Real" and runner.variables["packLocked"]["type"] == "Boolean"


def rows_differ(a: dict, b: dict) -> dict:
    """{column: (a, b)} of the values that are not the same bits (NaN equal to NaN)."""
    out = {}
    for k in a:
        if k == "error":
            continue
        x, y = float(a[k]), float(b[k])
        if not (x == y or (math.isnan(x) and math.isnan(y))):
            out[k] = (x, y)
    return out


def test_sweep_rows_native_equal_fmpy(fmu_file):
    """A 4 x 3 grid with Kb = 0 and Cb = 0 (unbounded pack, refused damping ratio, a steer for
    a mount without damping) and 4 Monte Carlo vehicles, serial, through both engines: every
    value the same bits (the sweep refines the runner's peaks with iso7401's own fit), the same
    failed groups."""
    sets = sweep.Grid.linear((0.0, 100.0), 4, (0.0, 30.0), 3).parameter_sets() + sweep.MonteCarlo(4, 7).parameter_sets()
    groups = ("pack", "step")
    native = sweep.run_serial(sets, groups, fmu_file, engine="native", threads=2, batch_size=5)
    fmpy = sweep.run_serial(sets, groups, fmu_file, engine="fmpy")
    exact = 0
    for k, (a, b) in enumerate(zip(native.rows, fmpy.rows, strict=True)):
        assert list(a) == list(b)
        assert rows_differ(a, b) == {}, k
        assert sweep.failed_groups(a["error"]) == sweep.failed_groups(b["error"]), (a["error"], b["error"])
        exact += len(a) - 1
    assert any(r["pack_unbounded"] == 1 for r in native.rows)
    assert any(math.isnan(r["packDampingRatio"]) for r in native.rows)
    assert native.workers[next(iter(native.workers))]["instances"] <= 2
    assert exact == len(sets) * (len(native.rows[0]) - 1)


def test_sweep_native_freq_group_stays_on_fmpy(fmu_file):
    sets = sweep.MonteCarlo(1, 3).parameter_sets()
    native = sweep.run_serial(sets, ("step", "freq"), fmu_file, engine="native", threads=1)
    fmpy = sweep.run_serial(sets, ("step", "freq"), fmu_file, engine="fmpy")
    assert rows_differ(native.rows[0], fmpy.rows[0]) == {}
    assert math.isfinite(native.rows[0]["f_45deg_Hz"]) and native.rows[0]["f_45deg_Hz"] == fmpy.rows[0]["f_45deg_Hz"]


def test_native_batches_are_larger():
    assert sweep.auto_batch_size(2000, 2, ("pack", "step"), engine="native") == 250  # 4 tasks per thread
    assert sweep.auto_batch_size(2000, 2, ("pack", "step"), engine="fmpy") == 17
    with pytest.raises(ValueError, match="engine"):
        sweep.new_worker("matlab", b"")


def test_another_fmu_bit_identical_to_fmpy(steering_fmu_file, tmp_path):
    """The steering generator of this workspace: other variables, no inputs; its trace through
    the runner against an FMU2Slave stepped by hand."""
    path = str(steering_fmu_file)
    start = {"sineAmplitude": 0.01, "sineFrequency": 1.7, "rampAmplitude": 0.02, "startTime": 0.2}
    h, n = 0.004, 500
    runner = fmi_batch_runner.Runner(path, threads=2)
    cases = [{"start_values": {**start, "chirpAmplitude": c}, "stop_time": n * h, "step_size": h} for c in (0.0, 0.003)]
    results = runner.run(cases, outputs=["delta"], traces=True)

    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(path, unzipdir=tmp_path)
    for case, r in zip(cases, results, strict=True):
        assert r["ok"], r["error"]
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="reference")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        names = list(case["start_values"])
        slave.setReal([vr[k] for k in names], [case["start_values"][k] for k in names])
        slave.exitInitializationMode()
        trace = [slave.getReal([vr["delta"]])[0]]
        for k in range(n):
            slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            trace.append(slave.getReal([vr["delta"]])[0])
        slave.freeInstance()
        assert np.array_equal(r["traces"]["delta"], np.array(trace))
        assert np.array_equal(r["time"], np.arange(n + 1) * h)
    assert not np.array_equal(results[0]["traces"]["delta"], results[1]["traces"]["delta"])
