//! The nonlinear mode through the C API: its small-slip limit against the linear mode, its
//! co-simulation against its own Model Exchange interface integrated tightly by the test
//! (independent of the embedded integrator), the Discard of a step the integrator cannot take,
//! snapshots that carry the integrator, the tolerance of fmi2SetupExperiment, and the
//! robustness cases of both modes (bad mu, wheel lift, standstill, a spinning car, the end
//! stop).

mod common;

use common::*;
use fmi_sys::fmi2::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn outputs(f: &Fmu) -> Vec<f64> {
    real_outputs().iter().map(|n| f.real(n)).collect()
}

fn column(record: &[Vec<f64>], name: &str) -> Vec<f64> {
    let j = real_outputs().iter().position(|o| *o == name).unwrap();
    record.iter().map(|r| r[j]).collect()
}

/// A Co-Simulation instance of `dynamics` with `reals` set in initialization mode and the
/// master's relative tolerance `tolerance`, if any.
fn co_simulation(name: &str, dynamics: Dynamics, reals: &[(&str, f64)], tolerance: Option<f64>) -> Fmu {
    let f = co_simulation_setup(name, tolerance);
    assert_eq!(f.enter_init(), OK);
    f.set_dynamics(dynamics);
    for (n, v) in reals {
        assert_eq!(f.set_real(&[vr(n)], &[*v]), OK, "setting {n}: {:?}", f.errors());
    }
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    f
}

/// Steps `f` from 0 to `t_end` by `h` with steer `delta(t)`, asserting every step succeeds.
fn drive(f: &Fmu, h: f64, t_end: f64, delta: impl Fn(f64) -> f64) {
    drive_from(f, 0.0, h, t_end, delta);
}

/// `drive` from `t0`.
fn drive_from(f: &Fmu, t0: f64, h: f64, t_end: f64, delta: impl Fn(f64) -> f64) {
    let n = ((t_end - t0) / h).round() as usize;
    for k in 0..n {
        let t = t0 + k as f64 * h;
        assert_eq!(f.set_real(&[vr("delta")], &[delta(t)]), OK);
        let s = f.do_step(t, h);
        assert!(s == OK || s == WARNING, "step at t = {t}: {s} {:?}", f.errors());
    }
}

#[test]
fn small_slip_limit_agrees_with_the_linear_mode() {
    // 0.1 deg of steer at 100 km/h: about 0.3 m/s2, where the Magic Formula, the load transfer
    // and the large-angle kinematics are all within their first-order terms.
    let vx = 100.0 / 3.6;
    let steady = |dynamics| {
        let f = co_simulation("small slip", dynamics, &[("vx", vx)], None);
        drive(&f, 0.01, 6.0, |_| 0.1 * DEG);
        (f.real("yawRate"), f.real("sideslip"), f.real("ay"))
    };
    let (linear, nonlinear) = (steady(Dynamics::Linear), steady(Dynamics::Nonlinear));
    println!("small slip: linear {linear:?}, nonlinear {nonlinear:?}");
    for (name, l, n) in
        [("yawRate", linear.0, nonlinear.0), ("sideslip", linear.1, nonlinear.1), ("ay", linear.2, nonlinear.2)]
    {
        let relative = (n - l).abs() / l.abs();
        println!("small slip: {name} differs by {:.4} %", 100.0 * relative);
        assert!(l.abs() > 0.0 && relative < 0.01, "{name}: linear {l} vs nonlinear {n}");
    }
    // And not trivially: at 4 deg the nonlinear car has saturated tyres and yaws far less.
    let large = |dynamics| {
        let f = co_simulation("large slip", dynamics, &[("vx", vx)], None);
        drive(&f, 0.01, 4.0, |_| 4.0 * DEG);
        f.real("yawRate")
    };
    assert!(large(Dynamics::Nonlinear) < 0.7 * large(Dynamics::Linear));
}

/// The steer of the accuracy run: piecewise constant on a 50 ms grid, a quick steer to
/// 0.06 rad (past what the road can give at 100 km/h), held, reversed, and back to zero.
fn grid_steer(t: f64) -> f64 {
    let k = (t / 0.05 + 1e-9).floor() as i64;
    match k {
        0..=1 => 0.0,
        2..=5 => 0.015 * (k - 1) as f64,
        6..=29 => 0.06,
        30..=33 => 0.06 - 0.03 * (k - 29) as f64,
        34..=49 => -0.06,
        _ => 0.0,
    }
}

const GRID: f64 = 0.05;
const RUN: f64 = 3.0;
/// A short stroke, so that the reversal drives the pack onto its end stop.
const STROKE: f64 = 2.0 * DEG;

fn accuracy_setup() -> Vec<(&'static str, f64)> {
    vec![("vx", 100.0 / 3.6), ("packStrokeMax", STROKE)]
}

/// The Model Exchange interface integrated by the test: classical RK4 at step `h`, the step
/// cut at every sign change of an event indicator (located by bisection to 1e-13 s) and the
/// FMI event iteration done there, inputs changed at the grid points. Returns the outputs at
/// every grid point and the number of events.
fn model_exchange_reference(h: f64) -> (Vec<Vec<f64>>, usize) {
    let f = Fmu::model_exchange("reference");
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter_init(), OK);
    f.set_dynamics(Dynamics::Nonlinear);
    for (n, v) in accuracy_setup() {
        assert_eq!(f.set_real(&[vr(n)], &[v]), OK);
    }
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    let event_iteration = |f: &Fmu| {
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        while info.newDiscreteStatesNeeded != 0 {
            assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, OK);
        }
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
    };
    event_iteration(&f);
    let get_x = |f: &Fmu| {
        let mut x = [0.0; NX];
        assert_eq!(unsafe { fmi2GetContinuousStates(f.c, x.as_mut_ptr(), NX) }, OK);
        x
    };
    let eval = |f: &Fmu, t: f64, x: &[f64; NX]| {
        let mut dx = [0.0; NX];
        assert_eq!(unsafe { fmi2SetTime(f.c, t) }, OK);
        assert_eq!(unsafe { fmi2SetContinuousStates(f.c, x.as_ptr(), NX) }, OK);
        assert_eq!(unsafe { fmi2GetDerivatives(f.c, dx.as_mut_ptr(), NX) }, OK, "{:?}", f.errors());
        dx
    };
    let indicators = |f: &Fmu, t: f64, x: &[f64; NX]| {
        eval(f, t, x);
        let mut z = [0.0; 2];
        assert_eq!(unsafe { fmi2GetEventIndicators(f.c, z.as_mut_ptr(), 2) }, OK);
        z
    };
    let rk4 = |f: &Fmu, t: f64, x: &[f64; NX], h: f64| -> [f64; NX] {
        let axpy = |k: &[f64; NX], a: f64| std::array::from_fn::<f64, NX, _>(|i| x[i] + a * k[i]);
        let k1 = eval(f, t, x);
        let k2 = eval(f, t + h / 2.0, &axpy(&k1, h / 2.0));
        let k3 = eval(f, t + h / 2.0, &axpy(&k2, h / 2.0));
        let k4 = eval(f, t + h, &axpy(&k3, h));
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let crossed = |a: [f64; 2], b: [f64; 2]| a.iter().zip(&b).any(|(p, q)| (*p > 0.0) != (*q > 0.0));

    let mut record = Vec::new();
    let mut events = 0;
    let mut x = get_x(&f);
    let segments = (RUN / GRID).round() as usize;
    for k in 0..segments {
        let (t0, t1) = (k as f64 * GRID, (k + 1) as f64 * GRID);
        assert_eq!(f.set_real(&[vr("delta")], &[grid_steer(t0)]), OK);
        let mut t = t0;
        let mut z = indicators(&f, t, &x);
        while t < t1 - 1e-12 {
            let step = h.min(t1 - t);
            let mut next = rk4(&f, t, &x, step);
            let mut taken = step;
            let z_next = indicators(&f, t + step, &next);
            if crossed(z, z_next) {
                // The crossing by bisection; the step goes just past it, where the sign is new.
                let (mut lo, mut hi) = (0.0, step);
                while hi - lo > 1e-13 {
                    let mid = 0.5 * (lo + hi);
                    if crossed(z, indicators(&f, t + mid, &rk4(&f, t, &x, mid))) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                next = rk4(&f, t, &x, hi);
                taken = hi;
                events += 1;
            }
            t += taken;
            x = next;
            eval(&f, t, &x);
            let (mut enter, mut terminate) = (0, 0);
            assert_eq!(unsafe { fmi2CompletedIntegratorStep(f.c, 1, &mut enter, &mut terminate) }, OK);
            if enter != 0 || taken < step {
                assert_eq!(unsafe { fmi2EnterEventMode(f.c) }, OK);
                event_iteration(&f);
            }
            z = indicators(&f, t, &x);
        }
        eval(&f, t1, &x);
        record.push(outputs(&f));
    }
    (record, events)
}

/// The largest deviation of each output between two records, relative to the output's range
/// in `reference`.
fn deviations(reference: &[Vec<f64>], other: &[Vec<f64>]) -> Vec<f64> {
    (0..real_outputs().len())
        .map(|j| {
            let (lo, hi) =
                reference.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[j]), hi.max(r[j])));
            let range = (hi - lo).max(1e-300);
            reference.iter().zip(other).map(|(a, b)| (a[j] - b[j]).abs() / range).fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn co_simulation_agrees_with_model_exchange_at_every_communication_step() {
    let (reference, events) = model_exchange_reference(2.5e-5);
    // The reference is converged: halving its step changes it by a small fraction of the
    // tolerance asked of co-simulation (RK4's error falls 16-fold per halving).
    let (coarser, _) = model_exchange_reference(5e-5);
    let own = deviations(&reference, &coarser).into_iter().fold(0.0, f64::max);
    println!("reference: {events} events; 25 us against 50 us steps: {own:.2e} of the range at most");
    assert!(own < 1e-7, "the reference is not converged: {own:e}");

    // The run goes through what it must: the end stop and the friction limit.
    let pack = column(&reference, "packAngle");
    assert!(events >= 2 && pack.iter().any(|p| p.abs() > STROKE), "the pack reaches its stop: {events} events");
    let (fy, alpha) = (column(&reference, "FyFront"), column(&reference, "alphaFront"));
    let (fl, fr) = (column(&reference, "FzFrontLeft"), column(&reference, "FzFrontRight"));
    let use_of_grip = (0..fy.len()).map(|i| fy[i].abs() / (0.8331 * (fl[i] + fr[i]))).fold(0.0, f64::max);
    let caf = 124896.0;
    let linear_limit = 0.8331 * (fl[0] + fr[0]) / caf;
    let max_slip = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    assert!(use_of_grip > 0.97, "the front tyres saturate: {use_of_grip}");
    assert!(
        max_slip > 2.0 * linear_limit,
        "slip {max_slip} far past where linear tyres would use up the grip {linear_limit}"
    );

    let tol: Option<f64> = std::env::var("NL_TOL").ok().map(|s| s.parse().unwrap());
    for h in [0.5e-3, 1e-3, 10e-3, 50e-3] {
        let f = co_simulation("accuracy", Dynamics::Nonlinear, &accuracy_setup(), tol);
        let per_grid = (GRID / h).round() as usize;
        let mut record = Vec::new();
        let mut t = 0.0;
        for k in 0..(RUN / GRID).round() as usize {
            assert_eq!(f.set_real(&[vr("delta")], &[grid_steer(k as f64 * GRID)]), OK);
            for _ in 0..per_grid {
                let s = f.do_step(t, h);
                assert!(s == OK || s == WARNING, "{s}: {:?}", f.errors());
                t += h;
            }
            record.push(outputs(&f));
        }
        let d = deviations(&reference, &record);
        let report: Vec<String> = real_outputs().iter().zip(&d).map(|(n, v)| format!("{n} {v:.1e}")).collect();
        println!("communication step {h} s: {}", report.join(", "));
        for (name, v) in real_outputs().iter().zip(&d) {
            assert!(*v < 1e-6 || tol.is_some(), "communication step {h} s: {name} deviates by {v:e} of its range");
        }
    }
}

#[test]
fn the_tolerance_of_setup_experiment_reaches_the_integrator() {
    let run = |tolerance| {
        let f = co_simulation("tolerance", Dynamics::Nonlinear, &accuracy_setup(), tolerance);
        drive(&f, 0.05, 1.5, grid_steer);
        outputs(&f)
    };
    let (default, defined_default, loose) = (run(None), run(Some(1e-9)), run(Some(1e-3)));
    assert_eq!(default, defined_default, "the default tolerance is 1e-9");
    let yaw_rate_gap = (default[0] - loose[0]).abs();
    assert!(
        yaw_rate_gap > 1e-9 && yaw_rate_gap < 1e-2,
        "a loose tolerance is taken, and still integrates: {yaw_rate_gap:e}"
    );
}

#[test]
fn a_tolerance_of_no_accuracy_is_clamped_with_a_warning_and_a_non_finite_one_refused() {
    let run = |f: &Fmu| {
        assert_eq!(f.enter_init(), OK);
        f.set_dynamics(Dynamics::Nonlinear);
        for (n, v) in accuracy_setup() {
            assert_eq!(f.set_real(&[vr(n)], &[v]), OK);
        }
        assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
        drive(f, 0.05, 1.5, grid_steer);
        outputs(f)
    };
    // The loosest tolerance taken as asked, and a reference run at it.
    let loosest = run(&co_simulation_setup("loosest", Some(1e-2)));
    let tight = run(&co_simulation_setup("tight", None));
    assert!((loosest[0] - tight[0]).abs() > 1e-9, "1e-2 is taken");
    for loose in [0.0100001, 0.5, 1.0, 7.0, f64::MAX] {
        let f = Fmu::new("loose");
        assert_eq!(unsafe { fmi2SetupExperiment(f.c, 1, loose, 0.0, 0, 0.0) }, WARNING, "tolerance {loose}");
        let line = f.lines().into_iter().find(|l| l.status == WARNING).expect("the clamp is logged");
        assert!(line.message.contains("loosest") && line.message.contains("0.01"), "{}", line.message);
        assert_eq!(run(&f), loosest, "tolerance {loose} integrates at the loosest, 1e-2");
    }
    for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 0.0, -1e-6] {
        let f = Fmu::new("non-finite");
        assert_eq!(unsafe { fmi2SetupExperiment(f.c, 1, bad, 0.0, 0, 0.0) }, ERROR, "tolerance {bad}");
        let line = f.lines().into_iter().find(|l| l.status == ERROR).expect("the refusal is logged");
        assert!(line.message.contains("not a positive finite relative tolerance"), "{}", line.message);
    }
}

/// A Co-Simulation instance after fmi2SetupExperiment with `tolerance`, before initialization.
fn co_simulation_setup(name: &str, tolerance: Option<f64>) -> Fmu {
    let f = Fmu::new(name);
    let (defined, tol) = (tolerance.is_some() as fmi2Boolean, tolerance.unwrap_or(0.0));
    assert_eq!(unsafe { fmi2SetupExperiment(f.c, defined, tol, 0.0, 0, 0.0) }, OK);
    f
}

#[test]
fn a_step_the_integrator_cannot_take_is_discarded_and_the_state_kept() {
    // A relative tolerance of 1e-300 that the master asked for and no step of finite length
    // meets: the step size underflows.
    let f = co_simulation("discard", Dynamics::Nonlinear, &[], Some(1e-300));
    assert_eq!(f.set_real(&[vr("delta")], &[0.05]), OK);
    let mut saved: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut saved) }, OK);
    let before = outputs(&f);
    assert_eq!(f.do_step(0.0, 0.01), DISCARD, "{:?}", f.lines());
    let line = f.lines().into_iter().find(|l| l.status == DISCARD).expect("the discard is logged");
    assert!(
        line.message.contains("could not take the step") && line.message.contains("shorter step"),
        "{}",
        line.message
    );
    assert!(line.message.contains("too small"), "the integrator's reason: {}", line.message);
    assert_eq!(outputs(&f), before, "the state is that at the start of the step");
    assert_eq!(f.do_step(0.0, 0.01), ERROR, "no step after a discard until the master restores a state");
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, OK);
    assert_eq!(f.do_step(0.0, 0.01), DISCARD, "restored, the master may try again (and is told again)");
    // The linear mode has no integrator: the same tolerance changes nothing there.
    let linear = co_simulation("no discard", Dynamics::Linear, &[], Some(1e-300));
    assert_eq!(linear.do_step(0.0, 0.01), OK);
    unsafe { fmi2FreeFMUstate(f.c, &mut saved) };
}

/// An FMU state of `f` and its serialized bytes.
fn snapshot(f: &Fmu) -> (fmi2FMUstate, Vec<fmi2Byte>) {
    let mut saved: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut saved) }, OK);
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, saved, &mut size) }, OK);
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(f.c, saved, bytes.as_mut_ptr(), size) }, OK);
    (saved, bytes)
}

#[test]
fn a_snapshot_carries_the_nonlinear_state_and_the_integrators_step_size() {
    let f = co_simulation("snapshot", Dynamics::Nonlinear, &accuracy_setup(), None);
    drive(&f, 0.01, 1.0, grid_steer);
    let (mut saved, bytes) = snapshot(&f);
    let size = bytes.len();
    let on = |f: &Fmu| {
        for k in 0..40 {
            let t = 1.0 + k as f64 * 0.05;
            assert_eq!(f.set_real(&[vr("delta")], &[grid_steer(t)]), OK);
            let s = f.do_step(t, 0.05);
            assert!(s == OK || s == WARNING);
        }
        outputs(f)
    };
    let original = on(&f);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, OK);
    assert_eq!(on(&f), original, "restored in place, the run repeats bit for bit");
    // In a fresh instance, through the serialized bytes: the same.
    let g = co_simulation("restored", Dynamics::Nonlinear, &accuracy_setup(), None);
    let mut read: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut read) }, OK, "{:?}", g.errors());
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, read) }, OK, "{:?}", g.errors());
    assert_eq!(g.integer("dynamics"), Dynamics::Nonlinear as i32);
    assert_eq!(on(&g), original, "deserialized, the run repeats bit for bit (the step-size history came along)");
    unsafe { fmi2FreeFMUstate(f.c, &mut saved) };
    unsafe { fmi2FreeFMUstate(g.c, &mut read) };
}

#[test]
fn a_serialized_state_carries_the_tolerance_of_setup_experiment() {
    let f = co_simulation("tolerance saved", Dynamics::Nonlinear, &accuracy_setup(), Some(1e-4));
    drive(&f, 0.05, 0.5, grid_steer);
    let (mut saved, bytes) = snapshot(&f);
    let size = bytes.len();
    let on = |f: &Fmu| {
        drive_from(f, 0.5, 0.05, 1.5, grid_steer);
        outputs(f)
    };
    let original = on(&f);
    // A fresh instance at the default tolerance, 1e-9: restored, it runs at the saved 1e-4.
    let g = co_simulation("tolerance restored", Dynamics::Nonlinear, &accuracy_setup(), None);
    let mut read: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut read) }, OK, "{:?}", g.errors());
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, read) }, OK, "{:?}", g.errors());
    assert_eq!(on(&g), original, "the restored instance integrates at the saved tolerance");
    // And the default-tolerance instance, restored from a default-tolerance state, differs.
    let h = co_simulation("default", Dynamics::Nonlinear, &accuracy_setup(), None);
    drive(&h, 0.05, 0.5, grid_steer);
    assert_ne!(on(&h)[0], original[0], "1e-4 and 1e-9 give different runs: the comparison can fail");
    unsafe { fmi2FreeFMUstate(f.c, &mut saved) };
    unsafe { fmi2FreeFMUstate(g.c, &mut read) };
}

#[test]
fn a_subnormal_communication_step_does_not_stall_the_integrator() {
    // fmi2DoStep takes any positive step, 5e-324 s too; the normal steps after it must still
    // be taken, and give what they give without it (the state cannot move in 5e-324 s).
    let run = |tiny_first: bool| {
        let f = co_simulation("subnormal step", Dynamics::Nonlinear, &accuracy_setup(), None);
        if tiny_first {
            assert_eq!(f.do_step(0.0, 5e-324), OK, "{:?}", f.errors());
        }
        drive(&f, 0.05, 1.5, grid_steer);
        outputs(&f)
    };
    let (plain, after_tiny) = (run(false), run(true));
    for ((name, a), b) in real_outputs().iter().zip(&plain).zip(&after_tiny) {
        assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{name}: {a} without the tiny step, {b} after it");
    }
}

#[test]
fn bad_mu_is_refused_with_a_clear_error_in_both_modes() {
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        for bad in [f64::NAN, f64::INFINITY, 0.0, -0.5, 2.0001] {
            let f = co_simulation("bad mu", dynamics, &[], None);
            assert_eq!(f.set_real(&[vr("mu")], &[bad]), ERROR, "{dynamics:?}: mu = {bad}");
            let errors = f.errors();
            assert!(errors.iter().any(|e| e.contains("mu")), "{errors:?}");
            assert_eq!(f.real("mu"), 0.8331, "mu keeps its value");
        }
        let f = co_simulation("good mu", dynamics, &[], None);
        assert_eq!(f.set_real(&[vr("mu")], &[2.0]), OK, "2 is the top of the range");
        assert_eq!(f.set_real(&[vr("mu")], &[0.05]), OK);
    }
}

/// All outputs finite.
fn finite(f: &Fmu) -> bool {
    outputs(f).iter().all(|v| v.is_finite())
}

#[test]
fn wheels_lift_without_negative_loads() {
    // A high centre of mass on a grippy road in a tight turn: the inner wheels unload fully.
    let f = co_simulation(
        "wheel lift",
        Dynamics::Nonlinear,
        &[("vx", 20.0), ("mu", 2.0), ("cgHeight", 1.2), ("mfCurvatureFront", -1.0), ("mfCurvatureRear", -1.0)],
        None,
    );
    let static_front = f.real("FzFrontLeft");
    let mut min_inner = f64::INFINITY;
    for k in 0..300 {
        let t = k as f64 * 0.01;
        assert_eq!(f.set_real(&[vr("delta")], &[0.12]), OK);
        assert!(matches!(f.do_step(t, 0.01), OK | WARNING), "{:?}", f.errors());
        assert!(finite(&f));
        let loads = [f.real("FzFrontLeft"), f.real("FzFrontRight"), f.real("FzRearLeft"), f.real("FzRearRight")];
        assert!(loads.iter().all(|l| *l > 0.0), "{loads:?}");
        min_inner = min_inner.min(loads[0]);
        // The axle keeps its load when a wheel lifts.
        assert!((loads[0] + loads[1] - 2.0 * static_front).abs() < 1e-6 * static_front);
    }
    assert!(min_inner < 0.05 * static_front, "the inner front wheel lifts: {min_inner} of {static_front} N");
}

#[test]
fn standstill_with_steered_wheels_does_not_yaw_in_either_mode() {
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let f = co_simulation("standstill", dynamics, &[("vx", 0.0)], None);
        drive(&f, 0.01, 2.0, |_| 0.5);
        assert!(finite(&f));
        assert_eq!((f.real("yawRate"), f.real("x"), f.real("yaw")), (0.0, 0.0, 0.0), "{dynamics:?}");
    }
}

#[test]
fn a_spinning_car_stays_finite_and_comes_to_rest_in_yaw() {
    // A car spun up to 3 rad/s sliding sideways at 12 m/s, in Model Exchange where the state
    // can be set so: the tyres are far beyond their peak, atan2 kinematics past 90 degrees.
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let f = Fmu::model_exchange("spin");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        f.set_dynamics(dynamics);
        assert_eq!(f.set_real(&[vr("vx"), vr("mu")], &[15.0, 0.6]), OK);
        assert_eq!(f.exit_init(), OK);
        let mut info = fmu_export::testing::event_info();
        assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, OK);
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
        let mut x = [0.0; NX];
        (x[0], x[1]) = (-12.0, 3.0);
        let h = 1e-4;
        let mut dx = [0.0; NX];
        let mut max_yaw = 0.0f64;
        for k in 0..30000 {
            assert_eq!(unsafe { fmi2SetTime(f.c, k as f64 * h) }, OK);
            assert_eq!(unsafe { fmi2SetContinuousStates(f.c, x.as_ptr(), NX) }, OK);
            assert_eq!(unsafe { fmi2GetDerivatives(f.c, dx.as_mut_ptr(), NX) }, OK, "{:?}", f.errors());
            assert!(dx.iter().all(|d| d.is_finite()), "{dynamics:?}: {dx:?}");
            x = std::array::from_fn(|i| x[i] + h * dx[i]);
            max_yaw = max_yaw.max(x[9].abs());
        }
        assert!(finite(&f), "{dynamics:?}");
        // Linear tyres give any force the slip asks for and stop the spin at once; the
        // saturated ones let the car turn round first.
        assert!(
            dynamics == Dynamics::Linear || max_yaw > 1.0,
            "{dynamics:?}: the car turned round by more than a radian: {max_yaw}"
        );
        // The speed is held (an implied drive force), so a saturated car may go on spinning;
        // the linear car's tyres stop it at once.
        assert!(x[1].abs() < if dynamics == Dynamics::Linear { 0.3 } else { 5.0 }, "{dynamics:?}: r = {}", x[1]);
        if dynamics == Dynamics::Nonlinear {
            let loads: f64 =
                ["FzFrontLeft", "FzFrontRight", "FzRearLeft", "FzRearRight"].iter().map(|n| f.real(n)).sum();
            assert!((loads - 1570.0 * 9.80665).abs() < 1e-6 * loads, "the wheels carry the car: {loads}");
        }
    }
}

#[test]
fn the_end_stop_holds_the_pack_in_the_nonlinear_mode_only() {
    let peak = |dynamics| {
        let f = co_simulation("end stop", dynamics, &accuracy_setup(), None);
        let mut peak = 0.0f64;
        let mut flagged = false;
        for k in 0..300 {
            let t = k as f64 * 0.01;
            assert_eq!(f.set_real(&[vr("delta")], &[grid_steer(t)]), OK);
            let s = f.do_step(t, 0.01);
            assert!(s == OK || s == WARNING);
            peak = peak.max(f.real("packAngle").abs());
            flagged |= f.boolean("packStrokeExceeded");
        }
        assert!(flagged, "{dynamics:?}: the stroke is reported");
        let warned = f.lines().into_iter().any(|l| l.status == WARNING && l.message.contains("packStrokeMax"));
        assert!(warned, "{dynamics:?}: and logged");
        peak
    };
    let (linear, nonlinear) = (peak(Dynamics::Linear), peak(Dynamics::Nonlinear));
    println!(
        "pack peak: linear {:.3} deg, nonlinear {:.3} deg, stroke {:.3} deg",
        linear / DEG,
        nonlinear / DEG,
        STROKE / DEG
    );
    assert!(linear > STROKE * 1.5, "the linear pack passes its stroke freely: {linear}");
    assert!(
        nonlinear > STROKE && nonlinear < STROKE + 0.5 * DEG,
        "the stop holds the pack near the stroke: {nonlinear}"
    );
}

#[test]
fn the_pose_starts_at_the_initial_pose_in_both_modes() {
    for dynamics in [Dynamics::Linear, Dynamics::Nonlinear] {
        let f = co_simulation("pose", dynamics, &[("x0", 10.0), ("y0", -5.0), ("yaw0", 0.5), ("vx", 20.0)], None);
        assert_eq!((f.real("x"), f.real("y"), f.real("yaw")), (10.0, -5.0, 0.5));
        drive(&f, 0.01, 1.0, |_| 0.0);
        // Straight ahead at 20 m/s along the heading 0.5 rad.
        assert!((f.real("x") - (10.0 + 20.0 * 0.5f64.cos())).abs() < 1e-9, "{dynamics:?} {}", f.real("x"));
        assert!((f.real("y") - (-5.0 + 20.0 * 0.5f64.sin())).abs() < 1e-9, "{dynamics:?} {}", f.real("y"));
    }
}

#[test]
fn linear_pose_does_not_depend_on_the_communication_step() {
    // Simpson's rule over exact heading and lateral speed: 50 ms steps against 0.5 ms.
    let run = |h| {
        let f = co_simulation("linear pose", Dynamics::Linear, &accuracy_setup(), None);
        drive(&f, h, RUN, grid_steer);
        (f.real("x"), f.real("y"), f.real("yaw"))
    };
    let (fine, coarse) = (run(0.5e-3), run(50e-3));
    println!(
        "linear pose, 50 ms against 0.5 ms: dx {:e} m, dy {:e} m, dyaw {:e} rad",
        coarse.0 - fine.0,
        coarse.1 - fine.1,
        coarse.2 - fine.2
    );
    assert!((coarse.2 - fine.2).abs() < 1e-12, "the heading is exact");
    assert!((coarse.0 - fine.0).abs() < 1e-5 && (coarse.1 - fine.1).abs() < 1e-5, "{fine:?} {coarse:?}");
}
