//! What the runner costs over the FMU's own doStep, and its throughput on 1 and 2 threads.
//!
//!     FMU_PATH=fmus/OscillatablePackChassis.fmu cargo bench -p fmi-batch-runner --bench throughput
//!
//! The case is the sweep's heaviest run: the Table 6 step steer (100 km/h, 0.1 s ramp), 10 s
//! at 1 ms = 10 000 steps, the steer held per step, yaw rate and sideslip recorded, reduced to
//! the ISO 7401 indicators and the peak sideslip. Three loops of the same case, interleaved in
//! rounds so that another process's load on this shared machine hits all three alike (the
//! ratios are taken per round, and their median printed):
//! - bare: fmi2DoStep alone, n times, through the C ABI (the FMU's own cost per step);
//! - calls: the FMU calls the runner makes, in a tight loop: per step fmi2DoStep and
//!   fmi2GetReal of the two outputs, fmi2SetReal of the steer where it changes (the 100 steps
//!   of the ramp), nothing else;
//! - runner: `Runner::run` on one thread, case set-up, input lookup, recording and reductions
//!   included.
//!
//! Then the throughput of a batch of 200 such cases on 1 and 2 threads.

use std::sync::Arc;
use std::time::Instant;

use fmi_batch_runner::{is_error, Case, Fmu, Instance, Plan, Reduction, Runner};

#[path = "../tests/common/mod.rs"]
mod common;

use common::{chassis_path, steer_ramp, step_steer, H, VX};

const STEPS: usize = 10_000;
const AMPLITUDE: f64 = 0.035;

fn case(kb: f64, cb: f64) -> Case {
    step_steer(kb, cb, AMPLITUDE, false, STEPS)
}

fn plan() -> Plan {
    Plan {
        reductions: vec![
            Reduction::Step { variable: "yawRate".into(), time_zero: 0.55, steady: None, level: 0.9, band: 0.05 },
            Reduction::PeakAbs("sideslip".into()),
        ],
        ..Plan::default()
    }
}

fn ok(status: i32) {
    assert!(!is_error(status), "FMU call failed in the benchmark");
}

/// Instantiated and initialised as the runner does it, ready to step from t = 0.
fn initialised<'i>(fmu: &Fmu, instance: &'i mut Option<Instance>) -> &'i mut Instance {
    let i = instance.get_or_insert_with(|| fmu.instantiate("bench", true).expect("instantiates"));
    ok(i.reset());
    ok(i.setup_experiment(0.0));
    ok(i.enter_initialization_mode());
    let vr = |n: &str| fmu.variable(n).unwrap().value_reference;
    ok(i.set_real(&[vr("Kb"), vr("Cb")], &[1432.0, 1031.0]));
    ok(i.set_boolean(&[vr("packLocked")], &[false]));
    ok(i.set_real(&[vr("delta"), vr("vx")], &[0.0, VX]));
    ok(i.exit_initialization_mode());
    i
}

/// Seconds for fmi2Reset and the initialisation of a case.
fn initialisation(fmu: &Fmu, instance: &mut Option<Instance>) -> f64 {
    let start = Instant::now();
    initialised(fmu, instance);
    start.elapsed().as_secs_f64()
}

/// Seconds for `STEPS` bare doSteps.
fn bare(fmu: &Fmu, instance: &mut Option<Instance>) -> f64 {
    let i = initialised(fmu, instance);
    let start = Instant::now();
    for k in 0..STEPS {
        ok(i.do_step(k as f64 * H, H));
    }
    start.elapsed().as_secs_f64()
}

/// Seconds for `STEPS` of doStep and get two outputs, the steer set where it changes.
fn calls(fmu: &Fmu, instance: &mut Option<Instance>, delta: &[f64]) -> f64 {
    let vr = |n: &str| fmu.variable(n).unwrap().value_reference;
    let (input, outputs) = ([vr("delta")], [vr("yawRate"), vr("sideslip")]);
    let mut y = [0.0; 2];
    let mut kept = (Vec::with_capacity(STEPS), Vec::with_capacity(STEPS));
    let i = initialised(fmu, instance);
    let start = Instant::now();
    let mut last = f64::NAN;
    for (k, d) in delta.iter().enumerate() {
        if *d != last {
            ok(i.set_real(&input, std::slice::from_ref(d)));
            last = *d;
        }
        ok(i.do_step(k as f64 * H, H));
        ok(i.get_real(&outputs, &mut y));
        kept.0.push(y[0]);
        kept.1.push(y[1]);
    }
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(kept);
    seconds
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let fmu = Arc::new(Fmu::open(chassis_path()).expect("the FMU opens"));
    let plan = plan();
    let one = [case(1432.0, 1031.0)];
    let (_, delta) = steer_ramp(AMPLITUDE, STEPS);
    let mut instance = None;
    let mut runner = Runner::new(fmu.clone(), 1);
    let rounds = 60;
    let (mut t_bare, mut t_calls, mut t_runner, mut over_bare, mut over_calls) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut t_init, mut over_case) = (vec![], vec![]);
    for round in 0..rounds + 3 {
        let i = initialisation(&fmu, &mut instance);
        let b = bare(&fmu, &mut instance);
        let c = calls(&fmu, &mut instance, &delta);
        let start = Instant::now();
        let r = runner.run(&plan, &one).expect("the plan fits");
        let w = start.elapsed().as_secs_f64();
        assert!(r[0].outcome.is_ok(), "{:?}", r[0].outcome);
        if round < 3 {
            continue; // warm-up: page faults, caches, the runner's first instance
        }
        let per_step = |s: f64| s / STEPS as f64 * 1e9;
        t_bare.push(per_step(b));
        t_calls.push(per_step(c));
        t_runner.push(per_step(w));
        t_init.push(i * 1e6);
        over_bare.push(w / b);
        over_calls.push(w / c);
        over_case.push(w / (c + i));
    }
    println!("per step, median of {rounds} interleaved rounds of one {STEPS}-step case:");
    println!("  bare fmi2DoStep                                {:8.1} ns", median(t_bare));
    println!("  the runner's FMU calls (DoStep, GetReal, SetReal) {:5.1} ns", median(t_calls));
    println!("  runner (1 thread, everything included)         {:8.1} ns", median(t_runner));
    println!("  runner / bare doStep                           {:8.2} x", median(over_bare));
    println!("  runner / its FMU calls                         {:8.2} x", median(over_calls));
    println!("per case:");
    println!("  fmi2Reset .. fmi2ExitInitializationMode        {:8.1} us", median(t_init));
    println!("  runner / its FMU calls with the initialisation {:8.2} x", median(over_case));

    let batch: Vec<Case> = (0..200).map(|k| case(200.0 + 15.0 * k as f64, 1031.0)).collect();
    let steps = (batch.len() * STEPS) as f64;
    println!();
    println!("| threads | cases | wall [s] | cases/s | steps/s | speed-up |");
    println!("|---:|---:|---:|---:|---:|---:|");
    let mut first = 0.0;
    for threads in [1, 2] {
        let mut runner = Runner::new(fmu.clone(), threads);
        runner.run(&plan, &batch[..threads]).unwrap(); // instances created outside the timing
        let walls: Vec<f64> = (0..5)
            .map(|_| {
                let start = Instant::now();
                let results = runner.run(&plan, &batch).unwrap();
                assert!(results.iter().all(|r| r.outcome.is_ok()));
                start.elapsed().as_secs_f64()
            })
            .collect();
        let wall = median(walls);
        if threads == 1 {
            first = wall;
        }
        println!(
            "| {threads} | {} | {wall:.3} | {:.0} | {:.3e} | {:.2} |",
            batch.len(),
            batch.len() as f64 / wall,
            steps / wall,
            first / wall
        );
    }
}
