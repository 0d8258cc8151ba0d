//! The FMI 3.0 C API of the chassis, driven as an importer would through the function table
//! the 3.0 binary exports (`exports3::FUNCTIONS3`), beside the 2.0 API of the same library:
//! the life cycle of both interfaces, the state-machine rules of FMI 3.0 sections 3.2 and
//! 4.2, FMU states, bad input, threads, and the same numbers as the 2.0 FMU, bit for bit.

mod common;

use common::*;
use fmu_export::testing::fmi3::{Fmu3, Kind, ERROR, OK};
use oscillatable_pack_chassis::exports3::FUNCTIONS3;
use oscillatable_pack_chassis::ExportedModel;

fn token() -> String {
    fmu_export::fmi2::description::guid::<ExportedModel>().to_owned()
}

fn cs(name: &str) -> Fmu3 {
    Fmu3::new(&FUNCTIONS3, &token(), name, Kind::CoSimulation).unwrap_or_else(|log| panic!("refused: {log:?}"))
}

fn me(name: &str) -> Fmu3 {
    Fmu3::new(&FUNCTIONS3, &token(), name, Kind::ModelExchange).unwrap_or_else(|log| panic!("refused: {log:?}"))
}

fn errors(f: &Fmu3) -> Vec<String> {
    f.lines().into_iter().filter(|l| l.status >= ERROR).map(|l| l.message).collect()
}

fn outputs() -> Vec<u32> {
    real_outputs().iter().map(|n| vr(n)).collect()
}

/// A steer that crosses zero and saturates the nonlinear tyres: a 6 deg sine at 0.5 Hz.
fn steer(t: f64) -> f64 {
    6f64.to_radians() * (std::f64::consts::PI * t).sin()
}

/// Every Real output after each step, through 2.0 and through 3.0, same inputs and steps.
fn both_runs(dynamics: Dynamics, steps: usize, h: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let vrs = outputs();
    let two = Fmu::new("two");
    assert_eq!(two.setup(0.0, None), OK);
    assert_eq!(two.enter_init(), OK);
    two.set_dynamics(dynamics);
    assert_eq!(two.set_real(&[vr("vx")], &[25.0]), OK);
    assert_eq!(two.exit_init(), OK, "{:?}", two.errors());
    let three = cs("three");
    assert_eq!(three.enter_init(0.0, None), OK);
    assert_eq!(three.set_i64(vr("dynamics"), dynamics as i64), OK, "{:?}", errors(&three));
    assert_eq!(three.set_f64(vr("vx"), 25.0), OK);
    assert_eq!(three.exit_init(), OK, "{:?}", errors(&three));
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for k in 0..steps {
        let t = k as f64 * h;
        assert_eq!(two.set_real(&[vr("delta")], &[steer(t)]), OK);
        assert_eq!(three.set_f64(vr("delta"), steer(t)), OK);
        assert_eq!(two.do_step(t, h), OK, "{:?}", two.errors());
        let (s, last) = three.step(t, h);
        assert_eq!(s, OK, "{:?}", errors(&three));
        assert_eq!(last, t + h, "lastSuccessfulTime is where the step ended");
        a.push(two.get_real(&vrs).1);
        let (s, y) = three.get_f64s(&vrs);
        assert_eq!(s, OK);
        b.push(y);
    }
    (a, b)
}

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter().map(|r| r.iter().map(|x| x.to_bits()).collect()).collect()
}

#[test]
fn co_simulation_outputs_are_bit_identical_to_the_2_0_fmu_in_both_modes() {
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let (two, three) = both_runs(dynamics, 400, 0.01);
        assert_eq!(bits(&two), bits(&three), "{dynamics:?}");
        // Not a trivial agreement: the car turned.
        let yaw_rate = real_outputs().iter().position(|n| *n == "yawRate").unwrap();
        assert!(two.iter().map(|r| r[yaw_rate].abs()).fold(0.0, f64::max) > 0.05, "{dynamics:?}");
    }
}

#[test]
fn model_exchange_life_cycle_gives_the_2_0_derivatives_and_indicators_bit_for_bit() {
    let f = me("me");
    assert_eq!(f.number_of_states(), (OK, NX));
    assert_eq!(f.number_of_event_indicators(), (OK, 2));
    assert_eq!(f.enter_init(0.0, Some(10.0)), OK);
    assert_eq!(f.set_i64(vr("dynamics"), Dynamics::Nonlinear as i64), OK);
    assert_eq!(f.exit_init(), OK, "{:?}", errors(&f));
    assert_eq!(f.settle_events_then_continuous(), OK, "{:?}", errors(&f));
    let two = Fmu::model_exchange("me2");
    assert_eq!(two.setup(0.0, Some(10.0)), OK);
    assert_eq!(two.enter_init(), OK);
    two.set_dynamics(Dynamics::Nonlinear);
    assert_eq!(two.exit_init(), OK);
    unsafe {
        let mut info = std::mem::zeroed();
        assert_eq!(fmi2NewDiscreteStates(two.c, &mut info), OK);
        assert_eq!(fmi2EnterContinuousTimeMode(two.c), OK);
    }
    // A point away from rest: a steer, and states the solver might propose.
    let x: Vec<f64> = (0..NX).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    assert_eq!(f.set_time(0.5), OK);
    assert_eq!(f.set_f64(vr("delta"), 0.05), OK);
    assert_eq!(f.set_states(&x), OK, "{:?}", errors(&f));
    assert_eq!(two.set_real(&[vr("delta")], &[0.05]), OK);
    let mut dx2 = vec![f64::NAN; NX];
    let mut z2 = vec![f64::NAN; 2];
    unsafe {
        assert_eq!(fmi2SetTime(two.c, 0.5), OK);
        assert_eq!(fmi2SetContinuousStates(two.c, x.as_ptr(), NX), OK);
        assert_eq!(fmi2GetDerivatives(two.c, dx2.as_mut_ptr(), NX), OK);
        assert_eq!(fmi2GetEventIndicators(two.c, z2.as_mut_ptr(), 2), OK);
    }
    let (s, dx3) = f.derivatives(NX);
    assert_eq!(s, OK);
    assert_eq!(
        dx3.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        dx2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert!(dx3.iter().any(|d| d.abs() > 1e-3), "the point is not an equilibrium");
    let (s, z3) = f.event_indicators(2);
    assert_eq!((s, z3), (OK, z2));
    assert_eq!(f.states(NX), (OK, x));
    assert_eq!(f.completed_integrator_step().0, OK);
    // Wrong lengths are refused with the reason.
    assert_eq!(f.derivatives(NX - 1).0, ERROR);
    assert!(f.logged_error("nx = 9, but the model has 10"), "{:?}", errors(&f));
}

#[test]
fn the_3_0_state_machine_is_enforced_with_the_reason_logged() {
    let f = cs("rules");
    assert_eq!(f.step(0.0, 0.01).0, ERROR);
    assert!(f.logged_error("fmi3DoStep is not allowed in state Instantiated"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK, "reset leaves the error state");
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.exit_init(), OK);
    // Model Exchange functions on a Co-Simulation instance.
    assert_eq!(f.set_time(1.0), ERROR);
    assert!(f.logged_error("fmi3SetTime is a Model Exchange function"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.exit_init(), OK);
    assert_eq!(f.enter_init(0.0, None), ERROR, "once only");
    assert!(f.logged_error("fmi3EnterInitializationMode is not allowed in state StepMode"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.exit_init(), OK);
    assert_eq!(f.step(0.0, 0.01), (OK, 0.01));
    assert_eq!(f.terminate(), OK);
    assert_eq!(f.set_f64(vr("delta"), 0.1), ERROR, "no inputs after fmi3Terminate");
    // The refused set put the instance in the error state: getters remain, fmi3Terminate not.
    assert_eq!(f.get_f64s(&[vr("yawRate")]).0, OK);
    assert_eq!(f.terminate(), ERROR);
    assert!(f.logged_error("fmi3Terminate is not allowed in state Error"), "{:?}", errors(&f));
    // Co-Simulation functions on a Model Exchange instance.
    let m = me("rules-me");
    assert_eq!(m.enter_init(0.0, None), OK);
    assert_eq!(m.exit_init(), OK);
    assert_eq!(m.step(0.0, 0.01).0, ERROR);
    assert!(m.logged_error("fmi3DoStep is a Co-Simulation function"), "{:?}", errors(&m));
}

#[test]
fn instantiation_refuses_what_this_fmu_cannot_be_with_a_log_line() {
    let refused = |r: Result<Fmu3, Vec<_>>| r.err().expect("must be refused");
    let log = refused(Fmu3::new(&FUNCTIONS3, "{not-the-token}", "x", Kind::CoSimulation));
    assert!(log.iter().any(|l| l.message.contains("instantiationToken {not-the-token} does not match")), "{log:?}");
    let log = refused(Fmu3::with(&FUNCTIONS3, &token(), "x", Kind::CoSimulation, true));
    assert!(log.iter().any(|l| l.message.contains("hasEventMode is false")), "{log:?}");
    let log = refused(Fmu3::new(&FUNCTIONS3, &token(), "", Kind::ModelExchange));
    assert!(log.iter().any(|l| l.message.contains("non-empty")), "{log:?}");
    // Scheduled Execution: NULL and the reason.
    let lines = Box::new(fmu_export::testing::Log::default());
    let c = unsafe {
        (FUNCTIONS3.instantiate_scheduled_execution.unwrap())(
            c"se".as_ptr(),
            std::ffi::CString::new(token()).unwrap().as_ptr(),
            std::ptr::null(),
            false,
            true,
            &*lines as *const _ as *mut _,
            Some(fmu_export::testing::fmi3::record),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(lines.lock().unwrap().iter().any(|l| l.message.contains("no Scheduled Execution interface")));
    let version = unsafe { std::ffi::CStr::from_ptr((FUNCTIONS3.get_version.unwrap())()) };
    assert_eq!(version.to_str().unwrap(), "3.0");
}

#[test]
fn bad_values_and_types_are_refused_with_an_error_never_a_crash() {
    let f = cs("bad");
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.set_f64(vr("delta"), f64::NAN), ERROR);
    assert!(errors(&f).iter().any(|e| e.contains("delta")), "{:?}", errors(&f));
    let f = cs("bad-types");
    assert_eq!(f.enter_init(0.0, None), OK);
    // An enumeration travels as Int64 in FMI 3.0, not as Int32.
    let mut i = 0i32;
    let s = unsafe { (FUNCTIONS3.get_int32.unwrap())(f.c, &vr("dynamics"), 1, &mut i, 1) };
    assert_eq!(s, ERROR);
    assert!(f.logged_error("not a Int32"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.get_i64(vr("dynamics")), (OK, Dynamics::Linear as i64));
    assert_eq!(f.set_i64(vr("dynamics"), 3), ERROR, "no such item");
    assert!(f.logged_error("3 is not an item of Dynamics"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.set_i64(vr("dynamics"), 1 << 40), ERROR, "beyond any item and any i32");
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    // Types without variables.
    let mut x = 0f32;
    assert_eq!(unsafe { (FUNCTIONS3.get_float32.unwrap())(f.c, &vr("delta"), 1, &mut x, 1) }, ERROR);
    assert!(f.logged_error("fmi3GetFloat32: this FMU has no Float32 variables"), "{:?}", errors(&f));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(0.0, None), OK);
    // nValues must match nValueReferences: every variable is a scalar.
    let mut two = [0.0; 2];
    assert_eq!(unsafe { (FUNCTIONS3.get_float64.unwrap())(f.c, &vr("delta"), 1, two.as_mut_ptr(), 2) }, ERROR);
    assert!(f.logged_error("nValues = 2, but nValueReferences = 1"), "{:?}", errors(&f));
    // NULL instance and NULL outputs.
    assert_eq!(unsafe { (FUNCTIONS3.terminate.unwrap())(std::ptr::null_mut()) }, ERROR);
    let g = cs("null-out");
    assert_eq!(g.enter_init(0.0, None), OK);
    assert_eq!(g.exit_init(), OK);
    let s = unsafe { (FUNCTIONS3.do_step.unwrap())(g.c, 0.0, 0.01, true, null(), null(), null(), null()) };
    assert_eq!(s, ERROR);
    assert!(g.logged_error("eventHandlingNeeded is NULL"), "{:?}", errors(&g));
    // A '%' reaches the 3.0 logger as it is (no printf format there).
    let h = cs("percent%d");
    let categories = [c"logNothing%s".as_ptr()];
    assert_eq!(unsafe { (FUNCTIONS3.set_debug_logging.unwrap())(h.c, true, 1, categories.as_ptr()) }, ERROR);
    assert!(h.logged_error("\"logNothing%s\""), "{:?}", errors(&h));
}

#[test]
fn fmu_states_round_trip_through_get_set_and_serialization() {
    let f = cs("state");
    let vrs = outputs();
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.set_i64(vr("dynamics"), Dynamics::Nonlinear as i64), OK);
    assert_eq!(f.exit_init(), OK);
    let run = |from: usize| {
        (from..from + 50)
            .map(|k| {
                let t = k as f64 * 0.01;
                assert_eq!(f.set_f64(vr("delta"), steer(t)), OK);
                assert_eq!(f.step(t, 0.01).0, OK);
                f.get_f64s(&vrs).1
            })
            .collect::<Vec<_>>()
    };
    run(0);
    let mut state = std::ptr::null_mut();
    assert_eq!(f.get_fmu_state(&mut state), OK);
    let (s, bytes) = f.serialize(state);
    assert_eq!(s, OK);
    let first = run(50);
    assert_eq!(f.set_fmu_state(state), OK);
    assert_eq!(bits(&run(50)), bits(&first), "set FMU state");
    let mut restored = std::ptr::null_mut();
    assert_eq!(f.deserialize(&bytes, &mut restored), OK, "{:?}", errors(&f));
    assert_eq!(f.set_fmu_state(restored), OK);
    assert_eq!(bits(&run(50)), bits(&first), "deserialized FMU state");
    assert_eq!(f.free_fmu_state(&mut state), OK);
    assert!(state.is_null());
    assert_eq!(f.set_fmu_state(restored), OK);
    assert_eq!(f.free_fmu_state(&mut restored), OK);
    // A corrupted blob is refused.
    let mut broken = bytes.clone();
    broken[20] ^= 0xff;
    let mut none = std::ptr::null_mut();
    assert_eq!(f.deserialize(&broken, &mut none), ERROR);
    assert!(f.logged_error("checksum"), "{:?}", errors(&f));
}

#[test]
fn adjoint_derivatives_are_the_transpose_of_the_directional_ones() {
    // u . (J v) = (J^T u) . v for any u, v: the identity that defines the adjoint, checked
    // with seeds unrelated to the model, in Co-Simulation (outputs in inputs) and Model
    // Exchange (derivatives and outputs in states and inputs).
    let check = |f: &Fmu3, unknowns: &[u32], knowns: &[u32]| {
        let v: Vec<f64> = (0..knowns.len()).map(|j| 0.3 + 0.7 * ((j * 7 % 5) as f64) - 1.1).collect();
        let u: Vec<f64> = (0..unknowns.len()).map(|i| 1.0 - 0.25 * ((i * 3 % 7) as f64)).collect();
        let (s, jv) = f.derivative(false, unknowns, knowns, &v);
        assert_eq!(s, OK, "{:?}", errors(f));
        let (s, jtu) = f.derivative(true, unknowns, knowns, &u);
        assert_eq!(s, OK, "{:?}", errors(f));
        let left: f64 = u.iter().zip(&jv).map(|(a, b)| a * b).sum();
        let right: f64 = jtu.iter().zip(&v).map(|(a, b)| a * b).sum();
        let scale = u.iter().zip(&jv).map(|(a, b)| (a * b).abs()).sum::<f64>().max(1e-300);
        assert!((left - right).abs() <= 1e-12 * scale, "{left} vs {right}");
        assert!(jv.iter().any(|d| d.abs() > 1e-6), "a Jacobian that is not zero");
    };
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let f = cs("adjoint-cs");
        assert_eq!(f.enter_init(0.0, None), OK);
        assert_eq!(f.set_i64(vr("dynamics"), dynamics as i64), OK);
        assert_eq!(f.exit_init(), OK);
        assert_eq!(f.set_f64(vr("delta"), 0.03), OK);
        assert_eq!(f.step(0.0, 0.2).0, OK);
        let inputs = [vr("delta"), vr("vx"), vr("mu")];
        check(&f, &outputs(), &inputs);
        let m = me("adjoint-me");
        assert_eq!(m.enter_init(0.0, None), OK);
        assert_eq!(m.set_i64(vr("dynamics"), dynamics as i64), OK);
        assert_eq!(m.exit_init(), OK);
        assert_eq!(m.settle_events_then_continuous(), OK);
        let x: Vec<f64> = (0..NX).map(|i| 0.02 * (i as f64 + 1.0)).collect();
        assert_eq!(m.set_states(&x), OK);
        assert_eq!(m.set_f64(vr("delta"), 0.04), OK);
        let states: Vec<u32> = STATES.iter().map(|n| vr(n)).collect();
        let mut knowns = states.clone();
        knowns.push(vr("delta"));
        let mut unknowns: Vec<u32> = DERIVATIVES.iter().map(|n| vr(n)).collect();
        unknowns.extend(outputs());
        check(&m, &unknowns, &knowns);
        // Lengths that do not match the arrays are refused.
        let (s, _) = {
            let mut out = [0.0; 1];
            let s = unsafe {
                (FUNCTIONS3.get_adjoint_derivative.unwrap())(
                    m.c,
                    states.as_ptr(),
                    1,
                    knowns.as_ptr(),
                    1,
                    [1.0, 2.0].as_ptr(),
                    2,
                    out.as_mut_ptr(),
                    1,
                )
            };
            (s, out)
        };
        assert_eq!(s, ERROR);
        assert!(m.logged_error("nSeed = 2"), "{:?}", errors(&m));
    }
}

#[test]
fn instances_on_many_threads_give_the_single_thread_numbers() {
    let run = |dynamics: Dynamics| {
        let f = cs("thread");
        assert_eq!(f.enter_init(0.0, None), OK);
        assert_eq!(f.set_i64(vr("dynamics"), dynamics as i64), OK);
        assert_eq!(f.exit_init(), OK);
        (0..200)
            .map(|k| {
                let t = k as f64 * 0.01;
                assert_eq!(f.set_f64(vr("delta"), steer(t)), OK);
                assert_eq!(f.step(t, 0.01).0, OK);
                f.get_f64s(&[vr("yawRate")]).1[0].to_bits()
            })
            .collect::<Vec<_>>()
    };
    let reference = [run(Dynamics::Linear), run(Dynamics::Nonlinear)];
    let threads: Vec<_> = (0..8)
        .map(|i| std::thread::spawn(move || (i % 2, run([Dynamics::Linear, Dynamics::Nonlinear][i % 2]))))
        .collect();
    for t in threads {
        let (which, got) = t.join().expect("no panic");
        assert_eq!(got, reference[which]);
    }
}

#[test]
fn strings_and_booleans_read_back() {
    let f = cs("types");
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.exit_init(), OK);
    assert_eq!(f.get_bool(vr("packStrokeExceeded")), (OK, false));
}

/// A panic inside the model comes back through the 3.0 C API as fmi3Fatal with the reason
/// logged; the instance then refuses everything but fmi3FreeInstance, and another instance
/// goes on. Only with the `panic-hook` feature:
///     cargo test --release --features panic-hook --test fmi3_c_abi
#[cfg(feature = "panic-hook")]
#[test]
fn a_panic_in_the_model_is_fatal_for_its_instance_only() {
    use fmu_export::testing::fmi3::FATAL;
    fmu_export::testing::quiet_provoked_panics();
    let (f, other) = (cs("panics"), cs("lives on"));
    for g in [&f, &other] {
        assert_eq!(g.enter_init(0.0, None), OK);
        assert_eq!(g.exit_init(), OK);
    }
    assert_eq!(f.set_f64(vr("delta"), oscillatable_pack_chassis::PANIC_TRIGGER_DELTA), OK);
    assert_eq!(f.step(0.0, 0.01).0, FATAL);
    assert!(f.lines().iter().any(|l| l.status == FATAL && l.message.contains("internal error")), "{:?}", f.lines());
    assert_eq!(f.reset(), ERROR, "only fmi3FreeInstance remains");
    assert_eq!(other.step(0.0, 0.01), (OK, 0.01));
}

/// A Co-Simulation instance of `dynamics` at 25 m/s, initialized.
fn running(f: &Fmu3, dynamics: Dynamics) {
    assert_eq!(f.enter_init(0.0, None), OK);
    assert_eq!(f.set_i64(vr("dynamics"), dynamics as i64), OK);
    assert_eq!(f.set_f64(vr("vx"), 25.0), OK);
    assert_eq!(f.exit_init(), OK, "{:?}", errors(f));
}

#[test]
fn intermediate_updates_report_each_internal_step_of_the_nonlinear_integrator() {
    let h = 0.05;
    let watched = Fmu3::with_intermediate_update(&FUNCTIONS3, &token(), "watched").expect("instantiated");
    let plain = cs("plain");
    for dynamics in [Dynamics::Nonlinear, Dynamics::Linear] {
        for f in [&watched, &plain] {
            assert_eq!(f.reset(), OK);
            running(f, dynamics);
        }
        let mut counts = Vec::new();
        for k in 0..40 {
            let t = k as f64 * h;
            for f in [&watched, &plain] {
                assert_eq!(f.set_f64(vr("delta"), steer(t)), OK);
                assert_eq!(f.step(t, h), (OK, t + h), "{:?}", errors(f));
            }
            let updates = watched.take_updates();
            counts.push(updates.len());
            // FMI 3.0 section 4.2.1: t <= intermediateUpdateTime <= t + h, never decreasing after
            // a finished step; no intermediate variables here, so neither get nor set, and no
            // early return.
            for (u, next) in updates.iter().zip(updates.iter().skip(1)) {
                assert!(u.time < next.time, "{dynamics:?} at {t}: {updates:?}");
            }
            for u in &updates {
                assert!(u.time > t && u.time <= t + h, "{dynamics:?}: {u:?} outside ({t}, {}]", t + h);
                assert!(u.step_finished && !u.variable_set_requested && !u.variable_get_allowed && !u.can_return_early);
            }
            if let Some(u) = updates.last() {
                assert_eq!(u.time, t + h, "the last internal step ends the communication step");
            }
            // The callback changes nothing: the same outputs as an instance without one.
            assert_eq!(bits(&[watched.get_f64s(&outputs()).1]), bits(&[plain.get_f64s(&outputs()).1]));
        }
        assert!(plain.take_updates().is_empty(), "no callback, no calls");
        match dynamics {
            // The error-controlled integrator takes internal steps; the counts are its own.
            Dynamics::Nonlinear => assert!(counts.iter().all(|&n| n >= 2), "{counts:?}"),
            // The exact matrix exponential has no internal steps.
            Dynamics::Linear => assert!(counts.iter().all(|&n| n == 0), "{counts:?}"),
        }
        println!("{dynamics:?}: internal steps per 50 ms step {:?}", counts);
    }
}

#[test]
fn output_derivatives_agree_with_finite_differences_of_the_outputs() {
    let vrs = outputs();
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let f = cs("derivatives");
        running(&f, dynamics);
        // A turning car away from rest.
        for k in 0..30 {
            let t = k as f64 * 0.01;
            assert_eq!(f.set_f64(vr("delta"), steer(t + 0.3)), OK);
            assert_eq!(f.step(t, 0.01).0, OK);
        }
        let (t, h) = (0.3, 1e-4);
        let (y0, d0) = (f.get_f64s(&vrs).1, f.output_derivatives(&vrs, 1));
        assert_eq!(d0.0, OK, "{:?}", errors(&f));
        assert_eq!(f.step(t, h).0, OK);
        let (y1, d1) = (f.get_f64s(&vrs).1, f.output_derivatives(&vrs, 1).1);
        let mut worst = (0.0, "");
        for (i, name) in real_outputs().iter().enumerate() {
            // The trapezoidal rule: (y1 - y0) / h = (d0 + d1) / 2 + O(h^2).
            let fd = (y1[i] - y0[i]) / h;
            let mean = 0.5 * (d0.1[i] + d1[i]);
            let scale = d0.1[i].abs().max(d1[i].abs()).max(1e-6 * y0[i].abs()).max(1e-9);
            let rel = (fd - mean).abs() / scale;
            if rel > worst.0 {
                worst = (rel, name);
            }
            assert!(rel < 1e-5, "{dynamics:?} {name}: finite difference {fd}, exact {mean}, relative {rel:e}");
        }
        println!("{dynamics:?}: worst relative difference {:e} ({})", worst.0, worst.1);
        // Order 2 is not offered; an input is not an output.
        assert_eq!(f.output_derivatives(&vrs[..1], 2).0, ERROR);
        assert!(f.logged_error("maxOutputDerivativeOrder is 1"), "{:?}", errors(&f));
        assert_eq!(f.reset(), OK);
        running(&f, dynamics);
        assert_eq!(f.output_derivatives(&[vr("delta")], 1).0, ERROR);
        assert!(f.logged_error("is not a Float64 output"), "{:?}", errors(&f));
    }
}

#[test]
fn time_and_event_indicators_read_back_through_get_float64() {
    let (time, z1, z2) = (described_vr("time"), described_vr("eventIndicator[1]"), described_vr("eventIndicator[2]"));
    let f = cs("time");
    running(&f, Dynamics::Nonlinear);
    for k in 0..20 {
        assert_eq!(f.set_f64(vr("delta"), steer(k as f64 * 0.02)), OK);
        assert_eq!(f.step(k as f64 * 0.02, 0.02).0, OK);
    }
    let (s, v) = f.get_f64s(&[z1, vr("packAngle"), time, z2, vr("packStrokeMax")]);
    assert_eq!(s, OK, "{:?}", errors(&f));
    assert_eq!(v[2], 20.0 * 0.02, "time is where the last step ended");
    // model spec section 8: the indicators are packStrokeMax - packAngle and packAngle + packStrokeMax.
    assert_eq!((v[0], v[3]), (v[4] - v[1], v[1] + v[4]));
    assert!(v[1].abs() > 1e-4, "the pack swings");
    // In Model Exchange they are the values fmi3GetEventIndicators gives, bit for bit.
    let m = me("indicators");
    assert_eq!(m.enter_init(0.0, None), OK);
    assert_eq!(m.exit_init(), OK);
    assert_eq!(m.settle_events_then_continuous(), OK);
    let x: Vec<f64> = (0..NX).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    assert_eq!(m.set_time(0.25), OK);
    assert_eq!(m.set_states(&x), OK);
    let (s, z) = m.event_indicators(2);
    assert_eq!(s, OK);
    assert_eq!(m.get_f64s(&[z1, z2, time]), (OK, vec![z[0], z[1], 0.25]));
    // Still refused: a value reference nobody declared.
    assert_eq!(m.get_f64s(&[z2 + 100]).0, ERROR);
}

#[test]
fn after_a_discarded_step_the_instance_stays_in_step_mode_where_the_step_began() {
    let f = cs("discard");
    running(&f, Dynamics::Nonlinear);
    let reference = cs("reference");
    running(&reference, Dynamics::Nonlinear);
    for g in [&f, &reference] {
        assert_eq!(g.set_f64(vr("delta"), 0.05), OK);
        assert_eq!(g.step(0.0, 0.1), (OK, 0.1));
    }
    let before = f.get_f64s(&outputs()).1;
    // 10^5 s in one step is more internal steps than the integrator allows: fmi3Discard.
    let (s, last) = f.step(0.1, 1e5);
    assert_eq!(s, fmu_export::testing::fmi3::DISCARD, "{:?}", errors(&f));
    assert_eq!(last, 0.1, "lastSuccessfulTime: where the discarded step began");
    assert_eq!(f.get_f64s(&outputs()).1, before, "the FMU is in the same state as before the call");
    // FMI 3.0: the importer may try again with other arguments: inputs and a smaller step.
    for g in [&f, &reference] {
        assert_eq!(g.set_f64(vr("delta"), 0.02), OK, "{:?}", errors(g));
        assert_eq!(g.step(0.1, 0.05), (OK, 0.1 + 0.05), "{:?}", errors(g));
    }
    // Bit for bit: the failed attempt left nothing behind, not even in the step-size control.
    assert_eq!(bits(&[f.get_f64s(&outputs()).1]), bits(&[reference.get_f64s(&outputs()).1]));
    assert_eq!(f.terminate(), OK);
}

/// Found by tests/fuzz_fmi3.rs: fmi3GetNominalsOfContinuousStates, which FMI 2.0 allows in
/// Instantiated, is not listed there in 3.0 (section 2.3), nor by the Reference FMUs. The
/// counts and fmi3SetTime stay where the Reference FMUs answer them (every state; Event and
/// Continuous-Time Mode), beyond section 2.3's and 3.2's lists: see fmi3/phase.rs.
#[test]
fn calls_the_3_0_states_do_not_list_are_refused() {
    let m = me("not-listed");
    let mut x = vec![0.0; NX];
    let nominals = |f: &Fmu3, x: &mut Vec<f64>| unsafe {
        (FUNCTIONS3.get_nominals_of_continuous_states.unwrap())(f.c, x.as_mut_ptr(), NX)
    };
    assert_eq!(nominals(&m, &mut x), ERROR, "nominals in Instantiated");
    assert!(m.logged_error("not allowed in state Instantiated"), "{:?}", errors(&m));
    assert_eq!(m.reset(), OK);
    assert_eq!(m.number_of_states(), (OK, NX), "the counts in Instantiated");
    assert_eq!(m.enter_init(0.0, None), OK);
    assert_eq!(nominals(&m, &mut x), OK, "nominals in Initialization Mode");
    assert_eq!(m.number_of_states(), (OK, NX), "the counts in Initialization Mode");
    assert_eq!(m.exit_init(), OK);
    assert_eq!(m.number_of_states(), (OK, NX), "the counts in Event Mode");
    assert_eq!(m.set_time(0.0), OK, "fmi3SetTime in Event Mode");
}

/// Found by tests/fuzz_fmi3.rs: "status must be less or equal to the status returned by the
/// function that called logMessage" (section 2.3): the model's warning of leaving the linear
/// tyres' range, during a step that returns fmi3OK, goes out with fmi3OK.
#[test]
fn a_model_warning_during_an_ok_step_is_logged_as_information() {
    let f = cs("warns");
    running(&f, Dynamics::Linear);
    assert_eq!(f.set_f64(vr("delta"), 0.1), OK);
    for k in 0..50 {
        assert_eq!(f.step(k as f64 * 0.01, 0.01).0, OK);
    }
    let lines = f.lines();
    assert!(lines.iter().any(|l| l.category == "logStatusWarning" && l.message.contains("ayLinearMax")), "{lines:?}");
    assert!(lines.iter().all(|l| l.status == OK), "{lines:?}");
}
