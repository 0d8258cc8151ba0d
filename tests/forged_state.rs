//! Forged serialized FMU states of the chassis: genuine states of both modes with one field
//! of the model's part, a mode field, a parameter or an input changed and the checksum
//! recomputed. Each must be refused with fmi2Error and its reason logged, the instance left as
//! it was (`fmu_export::testing::forge::assert_refused`), exactly where fmi2SetReal,
//! fmi2SetInteger, fmi2ExitInitializationMode or the model's own workings would never have
//! let the value in; a value they would let in is accepted (the controls). The boundary's own
//! fields are forged for every FMU by `boundary_forged_states_are_refused` (tests/boundary.rs).
//!
//! The model's part, as `ChassisFmu::write_internal_state` lays it out: the ten states of the
//! state vector [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi] (f64), the flags
//! packStrokeExceeded and linearRangeExceeded (u8), and the embedded integrator's step-size
//! history: whether it has a next step size (u8), that step size (f64, 0 without one) and the
//! last error norm of its PI controller (f64; Hairer-Norsett-Wanner's DOPRI5 keeps it in
//! [1e-4, 1]: an accepted step has a norm of at most 1, remembered as at least 1e-4), then its
//! relative tolerance (f64; fmi2SetupExperiment leaves 1e-9 or the master's, positive and
//! clamped to at most 1e-2); then the pack actuator's: the flag packTorqueLimited and whether the
//! locked-pack warning was given (u8), whether Model Exchange's energy point is set (u8), the
//! energies drawn and returned (f64, never negative) and the point: time, pack angle, pack rate
//! and applied torque (f64; all 0 without it).
use fmu_export::testing::boundary::{Fmu, Subject, OK};
use fmu_export::testing::forge::{assert_accepted, assert_refused, forge, reseal, Layout};
use fmu_export::Value;
use oscillatable_pack_chassis::exports::FUNCTIONS;
use oscillatable_pack_chassis::ExportedModel;

const STATES: usize = 10;
const STROKE_FLAG: usize = 8 * STATES;
const RANGE_FLAG: usize = STROKE_FLAG + 1;
const HAS_NEXT: usize = RANGE_FLAG + 1;
const NEXT: usize = HAS_NEXT + 1;
const ERROR_NORM: usize = NEXT + 8;
const TOLERANCE: usize = ERROR_NORM + 8;
const TORQUE_FLAG: usize = TOLERANCE + 8;
const LOCKED_WARNED: usize = TORQUE_FLAG + 1;
const HAS_POINT: usize = LOCKED_WARNED + 1;
const ENERGY: [usize; 2] = [HAS_POINT + 1, HAS_POINT + 9];
const POINT_TIME: usize = ENERGY[1] + 8;
const POINT_TORQUE: usize = POINT_TIME + 24;
const END: usize = POINT_TORQUE + 8;
/// x, y, yaw in the state vector.
const POSE: [usize; 3] = [7, 8, 9];

fn subject() -> Subject {
    Subject::of::<ExportedModel>(&FUNCTIONS)
}

fn vr(s: &Subject, name: &str) -> u32 {
    s.settable.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{name}")).vr
}

fn le(x: f64) -> Vec<u8> {
    x.to_le_bytes().to_vec()
}

/// An instance set up from 0 with `values` set in initialization mode; stepped 300 ms with a
/// steer of 2 degrees if `run`, otherwise left in initialization mode.
fn instance<'s>(s: &'s Subject, values: &[(&str, Value)], run: bool) -> Fmu<'s> {
    let f = Fmu::cs(s, "forged-chassis");
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter_init(), OK);
    for (name, value) in values {
        assert_eq!(f.set(vr(s, name), value), OK, "{name}: {:?}", f.errors());
    }
    if run {
        assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
        assert_eq!(f.set_real(vr(s, "delta"), 2f64.to_radians()), OK);
        f.run(0.0, 1e-3, 300);
    }
    f
}

/// A genuine serialized state of `f` and its layout.
fn blob(s: &Subject, f: &Fmu) -> (Vec<u8>, Layout) {
    let state = f.get_state();
    let bytes = f.serialized(state);
    let layout = Layout::of(s, &bytes);
    (bytes, layout)
}

const NONLINEAR: (&str, Value) = ("dynamics", Value::Integer(2));

#[test]
fn every_state_and_flag_of_the_model_part_is_checked() {
    let s = subject();
    let f = instance(&s, &[], true);
    let held = f.get_state();
    let nonlinear = instance(&s, &[NONLINEAR], true);
    for (mode, bytes) in [("linear", blob(&s, &f)), ("nonlinear", blob(&s, &nonlinear))] {
        let (b, l) = bytes;
        let at = |k: usize| l.internal + k;
        for k in 0..STATES {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert_refused(&f, held, &forge(&b, at(8 * k), &le(bad)), "chassis state");
            }
            // A finite state is one fmi2SetContinuousStates could have set: accepted.
            assert_accepted(&f, &forge(&b, at(8 * k), &le(1e-3 * (k + 1) as f64)), &format!("{mode} state {k}"));
        }
        for flag in [STROKE_FLAG, RANGE_FLAG, HAS_NEXT, TORQUE_FLAG, LOCKED_WARNED, HAS_POINT] {
            assert_refused(&f, held, &forge(&b, at(flag), &[2]), "where a Boolean");
        }
        assert_accepted(&f, &reseal(b[..l.checksum].to_vec()), &format!("the genuine {mode} state"));
    }
}

#[test]
fn the_integrator_history_is_one_a_step_could_leave() {
    let s = subject();
    let f = instance(&s, &[NONLINEAR], true);
    let held = f.get_state();
    let (b, l) = blob(&s, &f);
    let at = |k: usize| l.internal + k;
    assert_eq!(b[at(HAS_NEXT)], 1, "a nonlinear run that stepped has a next step size");
    for next in [-1e-3, 0.0, -0.0] {
        assert_refused(&f, held, &forge(&b, at(NEXT), &le(next)), "integrator history");
    }
    for next in [f64::NAN, f64::INFINITY] {
        assert_refused(&f, held, &forge(&b, at(NEXT), &le(next)), "integrator step size");
    }
    // No next step size, but one written.
    assert_refused(&f, held, &forge(&b, at(HAS_NEXT), &[0]), "integrator history");
    for norm in [0.0, -0.5, 5e-5, 1.5] {
        assert_refused(&f, held, &forge(&b, at(ERROR_NORM), &le(norm)), "integrator history");
    }
    assert_refused(&f, held, &forge(&b, at(ERROR_NORM), &le(f64::NAN)), "integrator error norm");
    for (next, norm) in [(0.0123, 0.5), (1e-9, 1e-4), (2.0, 1.0)] {
        let forged = forge(&forge(&b, at(NEXT), &le(next)), at(ERROR_NORM), &le(norm));
        assert_accepted(&f, &forged, &format!("the history ({next} s, {norm})"));
    }
    let mut fresh = forge(&b, at(HAS_NEXT), &[0]);
    fresh = forge(&forge(&fresh, at(NEXT), &le(0.0)), at(ERROR_NORM), &le(1e-4));
    assert_accepted(&f, &fresh, "no history at all (as after fmi2Reset)");
}

#[test]
fn the_integrator_tolerance_is_one_setup_experiment_could_leave() {
    let s = subject();
    for values in [vec![], vec![NONLINEAR]] {
        let f = instance(&s, &values, true);
        let held = f.get_state();
        let (b, l) = blob(&s, &f);
        let at = l.internal + TOLERANCE;
        assert_eq!(b[at..at + 8], le(1e-9), "the default tolerance, where the model part says");
        assert_eq!(l.internal + END, l.checksum, "the actuator's point is the model part's last field");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_refused(&f, held, &forge(&b, at, &le(bad)), "integrator tolerance");
        }
        for bad in [0.0, -0.0, -1e-6, 0.0100001, 0.5, 1.0, 1e300] {
            assert_refused(&f, held, &forge(&b, at, &le(bad)), "not one fmi2SetupExperiment leaves");
        }
        for good in [5e-324, 1e-300, 1e-6, 1e-2] {
            assert_accepted(&f, &forge(&b, at, &le(good)), &format!("tolerance {good}"));
        }
    }
}

#[test]
fn a_state_of_the_format_before_the_tolerance_is_refused_by_its_version() {
    let s = subject();
    let f = instance(&s, &[NONLINEAR], true);
    let held = f.get_state();
    let (b, l) = blob(&s, &f);
    // Format 2 had no tolerance and no actuator: its blob is this one without them, with
    // version 2; format 3 had no actuator.
    for (version, end) in [(2u16, TOLERANCE), (3, TORQUE_FLAG)] {
        let mut old = b[..l.internal + end].to_vec();
        old[8..10].copy_from_slice(&version.to_le_bytes());
        let length = u32::from_le_bytes(old[l.internal_length..l.internal].try_into().unwrap()) - (END - end) as u32;
        old[l.internal_length..l.internal].copy_from_slice(&length.to_le_bytes());
        assert_refused(&f, held, &reseal(old), &format!("format {version} is not supported (this FMU reads 4)"));
    }
}

#[test]
fn the_actuator_fields_are_ones_a_run_could_leave() {
    let s = subject();
    let torque = ("packTorque", Value::Real(800.0));
    for values in [vec![torque.clone()], vec![torque.clone(), NONLINEAR]] {
        let f = instance(&s, &values, true);
        let held = f.get_state();
        let (b, l) = blob(&s, &f);
        let at = |k: usize| l.internal + k;
        assert_eq!(b[at(TORQUE_FLAG)], 1, "800 N.m is beyond the default limit of 500 N.m");
        let drawn = f64::from_le_bytes(b[at(ENERGY[0])..at(ENERGY[0]) + 8].try_into().unwrap());
        assert!(drawn > 0.0, "the actuator drove the pack: {drawn} J");
        for k in ENERGY {
            assert_refused(&f, held, &forge(&b, at(k), &le(-1e-9)), "cannot be negative");
            assert_refused(&f, held, &forge(&b, at(k), &le(f64::NAN)), "packEnergy");
            assert_accepted(&f, &forge(&b, at(k), &le(3.5)), "a positive energy");
        }
        // Initialization sets Model Exchange's point at the start; co-simulation never moves it.
        assert_eq!(b[at(HAS_POINT)], 1);
        assert_refused(&f, held, &forge(&b, at(HAS_POINT), &[0]), "without its flag");
        let with_point = forge(&b, at(POINT_TIME), &le(0.1));
        assert_accepted(&f, &with_point, "a point at 0.1 s");
        assert_refused(&f, held, &forge(&with_point, at(POINT_TORQUE), &le(600.0)), "not one the actuator applies");
        // Model Exchange's fmi2SetTime may go back in time, so a point after the snapshot's
        // time is one a run can leave.
        assert_accepted(&f, &forge(&with_point, at(POINT_TIME), &le(1.0)), "a point after the snapshot's time");
    }
    // A locked pack never limits, draws nor returns.
    let locked = instance(&s, &[("packLocked", Value::Boolean(true)), torque], true);
    let held = locked.get_state();
    let (k, kl) = blob(&s, &locked);
    assert_eq!(k[kl.internal + LOCKED_WARNED], 1, "the torque on a locked pack was warned of");
    assert_refused(&locked, held, &forge(&k, kl.internal + TORQUE_FLAG, &[1]), "packTorqueLimited");
    assert_refused(&locked, held, &forge(&k, kl.internal + ENERGY[0], &le(1.0)), "with the pack locked");
}

#[test]
fn what_the_fixed_mode_fields_rule_out_is_refused() {
    let s = subject();
    let linear = instance(&s, &[], true);
    let held = linear.get_state();
    let (b, l) = blob(&s, &linear);
    let at = |k: usize| l.internal + k;
    // The linear mode never runs the integrator.
    let with_history = forge(&forge(&b, at(HAS_NEXT), &[1]), at(NEXT), &le(1e-3));
    assert_refused(&linear, held, &with_history, "the linear mode never integrates");
    assert_refused(&linear, held, &forge(&b, at(ERROR_NORM), &le(0.5)), "the linear mode never integrates");
    // The nonlinear mode never raises linearRangeExceeded; a locked pack never leaves its stroke.
    let nonlinear = instance(&s, &[NONLINEAR], true);
    let (n, nl) = blob(&s, &nonlinear);
    assert_refused(&linear, held, &forge(&n, nl.internal + RANGE_FLAG, &[1]), "linearRangeExceeded");
    let locked = instance(&s, &[("packLocked", Value::Boolean(true))], true);
    let (k, kl) = blob(&s, &locked);
    assert_refused(&linear, held, &forge(&k, kl.internal + STROKE_FLAG, &[1]), "packStrokeExceeded");
    // Where both could be raised, they are accepted.
    assert_accepted(&linear, &forge(&b, at(RANGE_FLAG), &[1 - b[at(RANGE_FLAG)]]), "linearRangeExceeded, linear");
    assert_accepted(&linear, &forge(&n, nl.internal + STROKE_FLAG, &[1]), "packStrokeExceeded, free pack");
    // dynamics is an Enumeration of two items.
    for bad in [0i32, 3, -1] {
        assert_refused(&linear, held, &forge(&b, l.value("dynamics"), &bad.to_le_bytes()), "not an item");
    }
}

#[test]
fn nothing_has_moved_before_initialization_ends() {
    let s = subject();
    let f = instance(&s, &[], true);
    let held = f.get_state();
    // A limit not yet validated (initialization refuses a negative one, but a master may set
    // it before) does not make the instance's own state unreadable: found by the call fuzzer.
    let unvalidated = ("packTorqueMax", Value::Real(-500.0));
    for values in [vec![("x0", Value::Real(3.0))], vec![("yaw0", Value::Real(0.5)), NONLINEAR], vec![unvalidated]] {
        let early = instance(&s, &values, false);
        let (b, l) = blob(&s, &early);
        let at = |k: usize| l.internal + k;
        for k in 0..STATES {
            let x = f64::from_le_bytes(b[at(8 * k)..at(8 * k) + 8].try_into().unwrap());
            if !POSE.contains(&k) {
                assert_eq!(x, 0.0, "state {k} before the start");
            }
            assert_refused(&f, held, &forge(&b, at(8 * k), &le(x + 1e-3)), "not at rest at x0, y0, yaw0");
        }
        for flag in [STROKE_FLAG, RANGE_FLAG, TORQUE_FLAG, LOCKED_WARNED] {
            assert_refused(&f, held, &forge(&b, at(flag), &[1]), "is raised");
        }
        assert_refused(&f, held, &forge(&b, at(ENERGY[0]), &le(1.0)), "drawn or returned energy");
        let with_history = forge(&forge(&b, at(HAS_NEXT), &[1]), at(NEXT), &le(1e-3));
        let nonlinear = values.contains(&NONLINEAR);
        let reason = if nonlinear { "step-size history" } else { "the linear mode never integrates" };
        assert_refused(&f, held, &with_history, reason);
        assert_accepted(&f, &b, "the genuine state before initialization");
        // x0 and its pose move together, as fmi2SetReal(x0) moves them.
        let pose = forge(&forge(&b, l.value("x0"), &le(-7.5)), at(8 * POSE[0]), &le(-7.5));
        assert_accepted(&f, &pose, "x0 = -7.5 with the pose there");
    }
}

#[test]
fn parameters_and_inputs_are_checked_as_fmi2_set_real_and_initialization_check_them() {
    let s = subject();
    let f = instance(&s, &[], true);
    let held = f.get_state();
    let (running, l) = blob(&s, &f);
    let (nl_running, nl) = blob(&s, &instance(&s, &[NONLINEAR], true));
    let early_instance = instance(&s, &[], false);
    let (early, e) = blob(&s, &early_instance);
    // Inputs: refused by fmi2SetReal in every phase.
    for (name, bad, reason) in [("vx", -1.0, "negative"), ("mu", 0.0, "road friction"), ("mu", 2.5, "road friction")] {
        assert_refused(&f, held, &forge(&running, l.value(name), &le(bad)), reason);
        assert_refused(&f, held, &forge(&early, e.value(name), &le(bad)), reason);
    }
    // Parameters: fmi2SetReal takes them before initialization ends, fmi2ExitInitializationMode
    // refuses them, so only a state of a running simulation cannot hold them.
    for (name, bad) in [("m", -1.0), ("mb", 2000.0), ("Izb", 3000.0), ("Caf", 0.0), ("lc", 0.0), ("vxLow", 0.0)] {
        assert_refused(&f, held, &forge(&running, l.value(name), &le(bad)), "not physical");
        assert_accepted(&f, &forge(&early, e.value(name), &le(bad)), &format!("{name} = {bad} before initialization"));
    }
    // The nonlinear mode's own parameters matter in that mode only.
    for (name, bad) in [("cgHeight", -0.1), ("mfShapeFront", 2.5), ("loadSensitivity", 1.0), ("relaxationRear", 0.0)] {
        assert_refused(&f, held, &forge(&nl_running, nl.value(name), &le(bad)), "not physical");
        assert_accepted(&f, &forge(&running, l.value(name), &le(bad)), &format!("{name} = {bad} in the linear mode"));
    }
}
