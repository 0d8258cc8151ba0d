"""The nonlinear mode's co-simulation against its own Model Exchange interface under CVode.

Issue 11's acceptance: with the inputs (delta, vx, mu) piecewise constant on a 50 ms grid, CS
runs at communication steps of 0.5, 1, 10 and 50 ms agree with the ME interface of the same FMU
under CVode at rtol 1e-10 to within 1e-6 of each Real output's range (max - min over the run),
through an end-stop contact of the pack and past the friction limit; packLocked both ways.

The ME reference is a loop written here on fmpy's FMU2Model and SUNDIALS CVode (BDF, dense
Newton, root finding on the FMU's event indicators), not `simulate_fmu`: fmpy's loop lets CVode
step past an input discontinuity and interpolate back, and its root function applies the
interpolated input table, so the held input would not change exactly at the grid point. Here
CVode is re-initialised at every grid point with the new inputs set in Event Mode, its stop time
is the next grid point (it never integrates across one), the absolute tolerance is set per state
(tighter than fmpy's rtol x nominal), and the state events of the end stop go through the FMI
event iteration. That CVode is what integrates is checked on its own counters (steps, right-hand
sides, roots found) and by a loose-tolerance run that must differ from the tight one.

Measured (this FMU, CS at its default tolerance 1e-9): worst 2.0e-8 of a range with the pack free
(packAngle, 10 ms), 6.8e-9 locked (vy). That is mostly CVode's own error at rtol 1e-10: CVode at
rtol 1e-10 against 1e-11 differs by 1.9e-8 and 6.7e-9, and the CS runs against CVode at rtol
1e-11 were within 1.4e-8 (pack free) and 6.3e-10 (locked).
"""

from __future__ import annotations

import time
from ctypes import byref, c_int, c_long, c_void_p

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.sundials import CVodeSolver
from fmpy.sundials.cvode import CV_NORMAL, CV_ROOT_RETURN, CVode, CVodeSVtolerances
from fmpy.sundials.libraries import sundials_cvode
from fmpy.sundials.nvector_serial import N_VNew_Serial, NV_DATA_S
from fmpy.sundials.sundials_types import realtype

# fmpy binds only part of CVode's API: the stop time and the counters come from the same library.
_set_stop_time = sundials_cvode.CVodeSetStopTime
_set_stop_time.argtypes, _set_stop_time.restype = [c_void_p, realtype], c_int
_counters = {name: getattr(sundials_cvode, f"CVodeGetNum{name}") for name in ("Steps", "RhsEvals", "GEvals")}
for _f in _counters.values():
    _f.argtypes, _f.restype = [c_void_p, c_void_p], c_int
CV_TSTOP_RETURN = 1  # cvode.h; fmpy's binding leaves it out

GRID = 0.05  # s: the inputs change here, and only here
SAMPLE = 0.01  # s: the outputs are compared here (at the grid points only for 50 ms steps)
DEG = np.pi / 180.0
G = 9.80665
NONLINEAR = 2
RTOL = 1e-10
# Absolute tolerance per state [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi]: about
# rtol times each state's scale in this run, so no state is integrated looser than rtol asks.
ATOL = RTOL * np.array([0.1, 0.01, 0.01, 0.001, 0.001, 0.001, 0.1, 1.0, 1.0, 0.01])
COMMUNICATION_STEPS = (0.5e-3, 1e-3, 10e-3, 50e-3)
# The paper's car swings its pack by about 5 deg in this run, inside its 8 deg stroke: a stroke
# of 3 deg (a tunable parameter, the physics unchanged) puts the reversal onto the end stop.
STROKE = 3.0 * DEG


def schedule():
    """(delta rad, vx m/s, mu) for each 50 ms segment of the 4 s run: a quick steer past what
    the road gives at 100 km/h, held; the road turns slippery and back, the speed steps down and
    up mid-turn; a reversal that throws the pack onto its end stop; then straight ahead."""
    rows = []
    for k in range(80):
        if k < 2:
            delta = 0.0
        elif k < 6:
            delta = 0.02 * (k - 1)
        elif k < 34:
            delta = 0.08
        elif k < 38:
            delta = 0.08 - 0.04 * (k - 33)
        elif k < 60:
            delta = -0.08
        else:
            delta = 0.0
        vx = 100 / 3.6 if k < 20 else 90 / 3.6 if k < 45 else 105 / 3.6
        mu = 0.5 if 12 <= k < 24 else 0.8331
        rows.append((delta, vx, mu))
    return rows


def real_outputs(md):
    return [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def set_inputs(fmu, vr, row):
    fmu.setReal([vr["delta"], vr["vx"], vr["mu"]], list(row))


def initialized(instance_class, interface, unzipdir, md, locked: bool, name: str):
    """An instance of the FMU (FMU2Model or FMU2Slave of `interface`) out of Initialization Mode,
    in the nonlinear mode with the run's stroke and first inputs; and its value references."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = instance_class(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=interface.modelIdentifier,
                         instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["dynamics"]], [NONLINEAR])
    fmu.setBoolean([vr["packLocked"]], [locked])
    fmu.setReal([vr["packStrokeMax"]], [STROKE])
    set_inputs(fmu, vr, schedule()[0])
    fmu.exitInitializationMode()
    return fmu, vr


def model_exchange(fmu_file, unzipdir, md, locked: bool, rtol=RTOL, atol=ATOL):
    """Outputs every SAMPLE seconds from the ME interface under CVode, and CVode's counters."""
    outputs = [v.valueReference for v in real_outputs(md)]
    fmu, vr = initialized(FMU2Model, md.modelExchange, unzipdir, md, locked, "cvode")
    rows = schedule()

    def event_iteration():
        while True:
            needed, terminate, *_ = fmu.newDiscreteStates()
            assert not terminate
            if not needed:
                break
        fmu.enterContinuousTimeMode()

    event_iteration()

    class Held:
        """CVodeSolver's root function calls input.apply(t): the inputs stay as set in Event Mode."""

        def apply(self, *_args, **_kwargs):
            pass

    nx, nz = md.numberOfContinuousStates, md.numberOfEventIndicators
    solver = CVodeSolver(nx=nx, nz=nz, get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                         get_dx=fmu.getDerivatives, get_z=fmu.getEventIndicators,
                         get_nominals=fmu.getNominalsOfContinuousStates, set_time=fmu.setTime, input=Held(),
                         startTime=0.0, maxStep=GRID, relativeTolerance=rtol, maxNumSteps=100_000)
    abstol = N_VNew_Serial(nx, solver.sunctx)
    np.ctypeslib.as_array(NV_DATA_S(abstol), (nx,))[:] = atol
    assert CVodeSVtolerances(solver.cvode_mem, rtol, abstol) == 0

    counts = {name: 0 for name in _counters}

    def restart(t):
        # CVodeReInit zeroes CVode's counters: collect them first.
        for name, f in _counters.items():
            n = c_long(0)
            assert f(solver.cvode_mem, byref(n)) == 0
            counts[name] += n.value
        solver.reset(t)

    per_grid = round(GRID / SAMPLE)
    record = [fmu.getReal(outputs)]
    roots = 0
    t = 0.0
    for k in range(len(rows)):
        if k > 0:
            # Inputs change only here, in Event Mode, and CVode starts afresh from the new point.
            fmu.enterEventMode()
            set_inputs(fmu, vr, rows[k])
            event_iteration()
            restart(t)
        t_end = (k + 1) * GRID
        for j in range(1, per_grid + 1):
            t_out = t_end if j == per_grid else k * GRID + j * SAMPLE
            while True:
                # Set before every call: CVode drops the stop time once it has been reached.
                assert _set_stop_time(solver.cvode_mem, t_end) == 0
                tret = realtype(0.0)
                flag = CVode(solver.cvode_mem, t_out, solver.x, byref(tret), CV_NORMAL)
                assert flag >= 0, f"CVode failed ({flag}) at t = {tret.value}: {solver.error_info}"
                t = tret.value
                fmu.setTime(t)
                fmu.setContinuousStates(solver.px, nx)
                if flag != CV_ROOT_RETURN:
                    break
                # An end-stop contact: the FMI event iteration, then CVode restarts there.
                roots += 1
                step_event, terminate = fmu.completedIntegratorStep()
                assert not terminate
                fmu.enterEventMode()
                event_iteration()
                restart(t)
            assert flag in (0, CV_TSTOP_RETURN) and abs(t - t_out) < 1e-12, (flag, t, t_out)
            t = t_out
            fmu.setTime(t)
            step_event, terminate = fmu.completedIntegratorStep()
            assert not terminate
            record.append(fmu.getReal(outputs))
    restart(t)
    fmu.terminate()
    fmu.freeInstance()
    del solver
    counts["roots"] = roots
    return np.array(record), counts


def co_simulation(unzipdir, md, locked: bool, h: float):
    """Outputs every SAMPLE seconds (every GRID for steps longer than SAMPLE) from CS runs at
    communication step h with the FMU's default tolerance."""
    outputs = [v.valueReference for v in real_outputs(md)]
    fmu, vr = initialized(FMU2Slave, md.coSimulation, unzipdir, md, locked, f"cs-{h}")
    rows = schedule()
    per_grid = round(GRID / h)
    every = max(1, round(SAMPLE / h))
    record = [fmu.getReal(outputs)]
    for k, row in enumerate(rows):
        set_inputs(fmu, vr, row)
        for j in range(per_grid):
            fmu.doStep(currentCommunicationPoint=k * GRID + j * h, communicationStepSize=h)
            if (j + 1) % every == 0:
                record.append(fmu.getReal(outputs))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(record)


@pytest.fixture(scope="module")
def fmu(fmu_file, tmp_path_factory):
    from fmpy import extract

    md = read_model_description(str(fmu_file))
    return md, extract(str(fmu_file), unzipdir=str(tmp_path_factory.mktemp("accuracy")))


@pytest.mark.parametrize("locked", [False, True], ids=["oscillatable", "locked"])
def test_co_simulation_agrees_with_cvode_at_every_communication_step(fmu, fmu_file, locked):
    md, unzipdir = fmu
    began = time.perf_counter()
    names = [v.name for v in real_outputs(md)]
    reference, counts = model_exchange(fmu_file, unzipdir, md, locked)
    col = {n: reference[:, i] for i, n in enumerate(names)}
    print(f"\nCVode ({'locked' if locked else 'oscillatable'}): {counts}")

    # CVode integrated: it took many steps, and a loose tolerance gives another answer.
    assert counts["Steps"] > 1000 and counts["RhsEvals"] > counts["Steps"]
    loose, _ = model_exchange(fmu_file, unzipdir, md, locked, rtol=1e-4, atol=1e-4 * ATOL / RTOL)
    assert np.max(np.abs(loose - reference)) > 1e-6

    # The run goes where it must: past the friction limit (the lateral acceleration saturates
    # near mu g on both roads, far beyond the linear range, and the front tyres use all their
    # grip) ...
    mu = np.array([schedule()[min(int(k * SAMPLE / GRID), 79)][2] for k in range(len(reference))])
    ay = np.abs(col["ay"])
    for road in (0.5, 0.8331):
        peak = np.max(ay[mu == road])
        print(f"mu {road}: peak |ay| {peak:.3f} m/s2 = {peak / (road * G):.3f} mu g")
        assert 0.95 * road * G < peak < 1.05 * road * G
    grip = np.abs(col["FyFront"]) / (mu * (col["FzFrontLeft"] + col["FzFrontRight"]))
    assert np.max(grip) > 0.98, f"the front tyres saturate: {np.max(grip)}"
    # ... and, unless bolted, onto the pack's end stop (CVode found the contacts as roots).
    stroke = STROKE
    peak_pack = np.max(np.abs(col["packAngle"]))
    print(f"pack: peak {peak_pack / DEG:.3f} deg, stroke {stroke / DEG} deg, {counts['roots']} roots")
    if locked:
        assert peak_pack == 0.0
    else:
        assert peak_pack > stroke and counts["roots"] >= 2

    ranges = reference.max(axis=0) - reference.min(axis=0)
    worst = {}
    for h in COMMUNICATION_STEPS:
        record = co_simulation(unzipdir, md, locked, h)
        ref = reference if h <= SAMPLE else reference[:: round(GRID / SAMPLE)]
        assert record.shape == ref.shape
        deviation = np.max(np.abs(record - ref), axis=0) / np.where(ranges > 0, ranges, 1.0)
        j = int(np.argmax(deviation))
        worst[h] = (names[j], deviation[j])
        print(f"communication step {h * 1e3:g} ms: worst {names[j]} {deviation[j]:.2e} of its range; "
              + ", ".join(f"{n} {d:.1e}" for n, d in zip(names, deviation)))
    print(f"run time {time.perf_counter() - began:.1f} s")
    for h, (name, d) in worst.items():
        assert d < 1e-6, f"communication step {h} s: {name} deviates by {d:.2e} of its range"
