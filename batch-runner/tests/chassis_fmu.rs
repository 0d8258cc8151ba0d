//! The runner on a real FMU: the chassis of this repository ($FMU_PATH, by default
//! fmus/OscillatablePackChassis.fmu from `cargo xtask fmu`; a missing FMU fails the tests).
//! The bit-for-bit comparison with fmpy is in tests/python/test_batch_runner.py; here: the
//! runner's own promises (reuse through fmi2Reset changes nothing, threads change nothing,
//! one case's failure stays its own, bad input is an error and not a crash).

mod common;

use std::sync::Arc;

use common::{chassis_path, packaged_fmu, VX};
use fmi_batch_runner::{Case, Error, Fmu, Plan, Reduced, Reduction, Runner, Signal, Value};

fn chassis() -> Arc<Fmu> {
    Arc::new(Fmu::open(chassis_path()).expect("the chassis FMU opens"))
}

/// A step steer of `amplitude` rad with the pack mount (kb, cb), 3 s at 1 ms.
fn step_steer(kb: f64, cb: f64, amplitude: f64, locked: bool) -> Case {
    common::step_steer(kb, cb, amplitude, locked, 3000)
}

fn traces_plan() -> Plan {
    Plan {
        outputs: vec!["yawRate".into(), "packAngle".into(), "sideslip".into()],
        after_init: vec!["packNaturalFrequency".into(), "packDampingRatio".into()],
        reductions: vec![
            Reduction::PeakAbs("packAngle".into()),
            Reduction::Final("yawRate".into()),
            Reduction::Step { variable: "yawRate".into(), time_zero: 0.55, steady: None, level: 0.9, band: 0.05 },
        ],
        traces: true,
        ..Plan::default()
    }
}

fn cases() -> Vec<Case> {
    vec![
        step_steer(1432.0, 1031.0, 0.03, false),
        step_steer(500.0, 200.0, 0.02, false),
        step_steer(1432.0, 1031.0, 0.03, true),
        step_steer(3000.0, 50.0, -0.01, false),
    ]
}

fn ok(result: &fmi_batch_runner::CaseResult) -> &fmi_batch_runner::CaseOutput {
    result.outcome.as_ref().unwrap_or_else(|e| panic!("case failed: {e}"))
}

#[test]
fn reuse_and_threads_change_no_bit() {
    let fmu = chassis();
    let plan = traces_plan();
    // Each case on a fresh instance: the reference.
    let fresh: Vec<_> =
        cases().into_iter().map(|c| Runner::new(fmu.clone(), 1).run(&plan, &[c]).unwrap().remove(0)).collect();
    // All cases, twice over, on one reused instance, and on two threads.
    let mut twice = cases();
    twice.extend(cases());
    let mut one = Runner::new(fmu.clone(), 1);
    let serial = one.run(&plan, &twice).unwrap();
    assert_eq!(one.instances_created(), 1);
    let mut two = Runner::new(fmu.clone(), 2);
    let parallel = two.run(&plan, &twice).unwrap();
    assert!(two.instances_created() <= 2);
    for (k, reference) in fresh.iter().enumerate() {
        let want = ok(reference);
        assert_eq!(want.time.len(), 3001);
        for got in [&serial[k], &serial[k + 4], &parallel[k], &parallel[k + 4]] {
            assert_eq!(ok(got), want, "case {k}");
        }
    }
    // The cases differ from one another (the comparison above is not vacuous), and the locked
    // pack does not move.
    assert_ne!(ok(&fresh[0]).traces[0], ok(&fresh[1]).traces[0]);
    assert!(ok(&fresh[2]).traces[1].iter().all(|&x| x == 0.0));
    assert!(ok(&fresh[0]).traces[1].iter().any(|&x| x != 0.0));
}

#[test]
fn reductions_are_those_of_the_traces() {
    let fmu = chassis();
    let results = Runner::new(fmu.clone(), 1).run(&traces_plan(), &cases()).unwrap();
    for r in &results {
        let o = ok(r);
        let (t, yaw, pack) = (&o.time, &o.traces[0], &o.traces[1]);
        let Ok(Reduced::Peak(p, _)) = &o.reductions[0] else { panic!("{:?}", o.reductions[0]) };
        let largest = pack.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert_eq!(pack[p.index].abs(), largest);
        assert!(p.value >= largest && p.value <= largest * (1.0 + 1e-3) + 1e-300);
        assert_eq!(o.reductions[1], Ok(Reduced::Value(*yaw.last().unwrap())));
        let Ok(Reduced::Step(s, _)) = &o.reductions[2] else { panic!("{:?}", o.reductions[2]) };
        assert_eq!(s.steady, *yaw.last().unwrap());
        // The response time is where the yaw rate passes 90 % of its steady value.
        let k = t.iter().position(|&x| x >= s.response_time + 0.55).unwrap();
        assert!(yaw[k - 1] / s.steady < 0.9 && yaw[k] / s.steady >= 0.9 - 1e-9);
        assert!(o.after_init[0] > 0.0 && o.after_init[0].is_finite());
    }
}

#[test]
fn a_failing_case_is_reported_and_the_batch_goes_on() {
    let fmu = chassis();
    let plan = traces_plan();
    let mut bad_mass = step_steer(1432.0, 1031.0, 0.03, false);
    bad_mass.start_values.push(("m".into(), Value::Real(-1.0)));
    let mut reversing = step_steer(1432.0, 1031.0, 0.03, false);
    reversing.inputs[1] = Signal::new("vx", vec![0.0, 1.0], vec![VX, -1.0]);
    let mut unknown = step_steer(1432.0, 1031.0, 0.03, false);
    unknown.start_values.push(("noSuchParameter".into(), Value::Real(1.0)));
    let mut wrong_type = step_steer(1432.0, 1031.0, 0.03, false);
    wrong_type.start_values.push(("packLocked".into(), Value::Real(1.0)));
    let mut bad_stop = step_steer(1432.0, 1031.0, 0.03, false);
    bad_stop.stop_time = 1.0005;
    let good = step_steer(500.0, 200.0, 0.02, false);

    let batch =
        [good.clone(), bad_mass, good.clone(), reversing, good.clone(), unknown, wrong_type, bad_stop, good.clone()];
    let mut runner = Runner::new(fmu.clone(), 1);
    let results = runner.run(&plan, &batch).unwrap();
    let reference = Runner::new(fmu.clone(), 1).run(&plan, &[good]).unwrap().remove(0);
    for k in [0, 2, 4, 8] {
        assert_eq!(results[k].outcome, reference.outcome, "good case {k} after a failed one");
    }
    match &results[1].outcome {
        Err(Error::Call { function: "fmi2ExitInitializationMode", status: 3, messages, .. }) => {
            assert!(!messages.is_empty(), "the FMU's reason goes with the error");
        }
        other => panic!("negative mass: {other:?}"),
    }
    match &results[3].outcome {
        Err(Error::Call { status: 3, time: Some(t), .. }) => assert_eq!(*t, 1.0),
        other => panic!("negative speed: {other:?}"),
    }
    assert_eq!(results[5].outcome, Err(Error::UnknownVariable("noSuchParameter".into())));
    assert!(matches!(&results[6].outcome, Err(Error::WrongType { expected: "Real", actual: "Boolean", .. })));
    assert!(matches!(&results[7].outcome, Err(Error::InvalidInput(m)) if m.contains("whole number of steps")));
    // A fresh instance after each FMU error, none for the errors found before any call.
    assert_eq!(runner.instances_created(), 3);
    assert!(results[1].outcome.as_ref().unwrap_err().to_string().contains("fmi2Error"));
}

#[test]
fn a_refused_read_after_initialisation_is_nan_and_the_case_goes_on() {
    let fmu = chassis();
    // Kb = 0: the pack's natural frequency is 0 and the FMU refuses its damping ratio.
    let results = Runner::new(fmu.clone(), 1)
        .run(&traces_plan(), &[step_steer(0.0, 500.0, 0.02, false), cases().remove(0)])
        .unwrap();
    let o = ok(&results[0]);
    assert!(o.after_init[0] == 0.0 && o.after_init[1].is_nan(), "{:?}", o.after_init);
    assert_eq!(o.refused, ["packDampingRatio"]);
    assert!(ok(&results[1]).refused.is_empty());
    assert_eq!(o.traces[0].len(), 3001);
    assert!(results[0].log.iter().any(|r| r.status == 3), "the refusal is logged");
    let reference = Runner::new(fmu.clone(), 1).run(&traces_plan(), &[cases().remove(0)]).unwrap().remove(0);
    assert_eq!(results[1].outcome, reference.outcome, "the reset after a refusal leaves no trace");
}

#[test]
fn the_fmus_warnings_reach_the_case_log() {
    let fmu = chassis();
    // A soft, undamped mount and a large steer: the pack passes its stroke.
    let results = Runner::new(fmu.clone(), 1).run(&traces_plan(), &[step_steer(100.0, 10.0, 0.05, false)]).unwrap();
    assert!(
        results[0].log.iter().any(|r| r.status == 1 && r.message.contains("beyond the stroke")),
        "{:?}",
        results[0].log
    );
}

#[test]
fn a_plan_that_does_not_fit_the_fmu_is_refused_whole() {
    let fmu = chassis();
    let mut runner = Runner::new(fmu.clone(), 2);
    let plan = Plan { outputs: vec!["yawRat".into()], ..Plan::default() };
    assert_eq!(runner.run(&plan, &cases()), Err(Error::UnknownVariable("yawRat".into())));
    let plan = Plan { reductions: vec![Reduction::Final("packLocked".into())], ..Plan::default() };
    assert!(matches!(runner.run(&plan, &cases()), Err(Error::WrongType { .. })));
}

#[test]
fn bad_files_are_errors() {
    let dir = std::env::temp_dir().join(format!("fmi-batch-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.fmu");
    let e = Fmu::open(&missing).err().unwrap();
    assert!(matches!(&e, Error::Io(m) if m.contains("missing.fmu")), "{e}");
    let not_zip = dir.join("not_a_zip.fmu");
    std::fs::write(&not_zip, b"hello").unwrap();
    assert!(matches!(Fmu::open(&not_zip), Err(Error::Archive(_))));
    // A zip without a model description: refused, and its extraction folder removed.
    let empty = dir.join("empty.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&empty).unwrap());
    zip.start_file("documentation/index.html", zip::write::SimpleFileOptions::default()).unwrap();
    zip.finish().unwrap();
    let parent = dir.join("extract");
    std::fs::create_dir_all(&parent).unwrap();
    let e = Fmu::open_in(&empty, &parent).err().unwrap();
    assert!(matches!(&e, Error::Archive(m) if m.contains("modelDescription.xml")), "{e}");
    assert_eq!(std::fs::read_dir(&parent).unwrap().count(), 0, "no folder left behind");
    // An opened FMU's folder goes when it is dropped.
    let fmu = Fmu::open_in(chassis_path(), &parent).unwrap();
    assert!(fmu.folder().join("modelDescription.xml").is_file());
    drop(fmu);
    assert_eq!(std::fs::read_dir(&parent).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Another FMU of this workspace, which the runner knows nothing about: the steering
/// generator ($STEERING_FMU_PATH, by default fmus/SteeringGenerator.fmu), no inputs, one output.
fn steering_generator() -> Arc<Fmu> {
    let path = packaged_fmu("STEERING_FMU_PATH", "SteeringGenerator.fmu");
    Arc::new(Fmu::open(&path).expect("the steering generator opens"))
}

#[test]
fn another_fmu_a_ramp_with_analytic_indicators() {
    // delta = A (t - t_s) / T on [t_s, t_s + T], A after: the crossings of a straight line are
    // exact up to rounding, so response time 0.9 T and settling time 0.95 T after t_s.
    let fmu = steering_generator();
    assert_eq!(fmu.model_description.model_identifier, "SteeringGenerator");
    let (a, t_s, ramp) = (0.04, 0.3, 0.25);
    let case = Case {
        start_values: vec![
            ("rampAmplitude".into(), Value::Real(a)),
            ("startTime".into(), Value::Real(t_s)),
            ("rampDuration".into(), Value::Real(ramp)),
        ],
        stop_time: 1.0,
        step_size: 1e-3,
        ..Case::default()
    };
    let plan = Plan {
        outputs: vec!["delta".into()],
        reductions: vec![
            Reduction::Step { variable: "delta".into(), time_zero: t_s, steady: None, level: 0.9, band: 0.05 },
            Reduction::Peak("delta".into()),
            Reduction::Final("delta".into()),
        ],
        traces: true,
        ..Plan::default()
    };
    let results = Runner::new(fmu, 2).run(&plan, &[case.clone(), case]).unwrap();
    assert_eq!(results[0].outcome, results[1].outcome);
    let o = ok(&results[0]);
    let Ok(Reduced::Step(s, _)) = &o.reductions[0] else { panic!("{:?}", o.reductions[0]) };
    assert!((s.steady - a).abs() < 1e-15 && (s.response_time - 0.9 * ramp).abs() < 1e-12, "{s:?}");
    assert!((s.settling_time - 0.95 * ramp).abs() < 1e-12, "{s:?}");
    // The peak is the parabola through the ramp's corner (the last ramp sample and two at A),
    // as iso7401 fits it: its vertex is h/2 after the corner, A h / (8 T) above A.
    let h = 1e-3;
    assert!((s.peak_time - (ramp + h / 2.0)).abs() < 1e-9 && (s.overshoot() - h / (8.0 * ramp)).abs() < 1e-9, "{s:?}");
    let Ok(Reduced::Peak(p, _)) = &o.reductions[1] else { panic!() };
    assert!((o.time[p.index] - (t_s + ramp)).abs() < 1e-9 && (p.value - s.peak).abs() < 1e-15, "{p:?}");
    assert_eq!(o.reductions[2], Ok(Reduced::Value(a)));
    // The trace itself: 0 before the ramp, on the line during it.
    for (t, d) in o.time.iter().zip(&o.traces[0]) {
        let want = a * ((t - t_s) / ramp).clamp(0.0, 1.0);
        assert!((d - want).abs() < 1e-12, "t = {t}: {d} against {want}");
    }
}
