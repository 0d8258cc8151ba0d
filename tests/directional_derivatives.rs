//! fmi2GetDirectionalDerivative against central finite differences taken through the same C
//! API (set a known, read the unknowns), for Model Exchange (knowns: states and inputs) and
//! Co-Simulation (knowns: inputs), on the oscillatable and the fixed chassis, above and below
//! the low-speed regularisation, in both modes (the nonlinear one also through an end-stop
//! contact, past the friction limit and with a wheel lifting); and the refusals of what is not
//! a known or an unknown.

mod common;

use common::*;
use fmi_sys::fmi2::*;

fn directional(f: &Fmu, unknowns: &[&str], knowns: &[&str], seed: &[f64]) -> (fmi2Status, Vec<f64>) {
    let u: Vec<_> = unknowns.iter().map(|n| vr(n)).collect();
    let k: Vec<_> = knowns.iter().map(|n| vr(n)).collect();
    let mut out = vec![f64::NAN; u.len()];
    let s = unsafe {
        fmi2GetDirectionalDerivative(f.c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seed.as_ptr(), out.as_mut_ptr())
    };
    (s, out)
}

fn states(f: &Fmu) -> [f64; NX] {
    let mut x = [0.0; NX];
    assert_eq!(unsafe { fmi2GetContinuousStates(f.c, x.as_mut_ptr(), NX) }, OK);
    x
}

fn set_states(f: &Fmu, x: &[f64; NX]) {
    assert_eq!(unsafe { fmi2SetContinuousStates(f.c, x.as_ptr(), NX) }, OK);
}

/// Sets a known (a state or an input) to `value`.
fn set_known(f: &Fmu, model_exchange: bool, name: &str, value: f64) {
    match STATES.iter().position(|s| *s == name) {
        Some(i) if model_exchange => {
            let mut x = states(f);
            x[i] = value;
            set_states(f, &x);
        }
        _ => assert_eq!(f.set_real(&[vr(name)], &[value]), OK, "{:?}", f.errors()),
    }
}

/// Checks every column of the Jacobian of `unknowns` in `knowns`, and one combined seed.
fn check_against_differences(f: &Fmu, model_exchange: bool, unknowns: &[&str], knowns: &[&str], case: &str) {
    let read = |f: &Fmu| unknowns.iter().map(|n| f.real(n)).collect::<Vec<_>>();
    let mut columns = Vec::new();
    for (j, known) in knowns.iter().enumerate() {
        let mut seed = vec![0.0; knowns.len()];
        seed[j] = 1.0;
        let (s, exact) = directional(f, unknowns, knowns, &seed);
        assert_eq!(s, OK, "{case}: {:?}", f.errors());
        let x0 = f.real(known);
        let h = 1e-6 * x0.abs().max(1.0);
        set_known(f, model_exchange, known, x0 + h);
        let up = read(f);
        set_known(f, model_exchange, known, x0 - h);
        let down = read(f);
        set_known(f, model_exchange, known, x0);
        assert_central_difference(&exact, (&up, &down, h), (2e-5, 1e-4), |i| {
            format!("{case}: d {} / d {known}", unknowns[i])
        });
        columns.push(exact);
    }
    // Directional means linear in the seed: J s is the sum of the columns, weighted.
    let seed: Vec<f64> = (0..knowns.len()).map(|j| 0.5 - 0.3 * j as f64).collect();
    let (s, combined) = directional(f, unknowns, knowns, &seed);
    assert_eq!(s, OK);
    for (i, c) in combined.iter().enumerate() {
        let expected: f64 = columns.iter().zip(&seed).map(|(col, s)| col[i] * s).sum();
        assert!(
            (c - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "{case}: {} combined {c} vs {expected}",
            unknowns[i]
        );
    }
}

const CASES: [(&str, f64, bool, f64, f64); 4] = [
    // (case, vx, packLocked, e1, e2)
    ("oscillatable at 72 km/h", 20.0, false, 0.0, 0.0),
    ("offset pack", 14.0, false, 0.2, -0.07),
    ("fixed pack", 30.0, true, 0.0, 0.0),
    ("creeping below vxLow", 0.3, false, 0.0, 0.0),
];

/// States away from zero, so that every product term shows: [vy, r, r_b, psi_b] as the
/// linear model has them, then lagged slips, transferred ay, pose.
const STATE_POINT: [f64; NX] = [0.4, 0.15, -0.08, 0.03, 0.02, -0.01, 1.5, 3.0, -2.0, 0.7];

/// Nonlinear points where the tyres and the stop are in their nonlinear regions: (case,
/// states, delta, vx, mu).
const NONLINEAR_POINTS: [(&str, [f64; NX], f64, f64, f64); 4] = [
    ("nonlinear, small slip", STATE_POINT, 0.03, 20.0, 0.8331),
    // 0.16 rad of front slip on mu 0.5: past the peak of the Magic Formula.
    ("nonlinear, past the friction limit", [0.4, 0.3, -0.2, 0.05, 0.16, 0.1, 4.0, 0.0, 0.0, -1.2], 0.1, 25.0, 0.5),
    // psi_b 0.15 rad beyond the 8 deg stroke, moving out: spring and damper of the stop.
    ("nonlinear, on the end stop", [0.2, 0.2, 0.3, 0.15, 0.02, 0.01, 2.0, 0.0, 0.0, 0.3], 0.02, 28.0, 1.0),
    // 14 m/s2 of transfer lifts the inner wheels: the smooth clamp of the wheel loads.
    ("nonlinear, wheel lift", [0.5, 0.4, 0.0, 0.0, 0.05, 0.04, 14.0, 0.0, 0.0, 0.0], 0.05, 25.0, 1.6),
];

/// A Model Exchange instance of `dynamics` in continuous-time mode at the given inputs.
fn continuous_time(case: &str, dynamics: Dynamics, reals: &[(&str, f64)], locked: bool) -> Fmu {
    let f = Fmu::model_exchange(case);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter_init(), OK);
    f.set_dynamics(dynamics);
    for (n, v) in reals {
        assert_eq!(f.set_real(&[vr(n)], &[*v]), OK, "{n}");
    }
    assert_eq!(f.set_boolean(&[vr("packLocked")], &[locked]), OK);
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    let mut info = fmu_export::testing::event_info();
    assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, OK);
    assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
    f
}

#[test]
fn nonlinear_model_exchange_jacobian_matches_central_differences() {
    for (case, x, delta, vx, mu) in NONLINEAR_POINTS {
        let f = continuous_time(case, Dynamics::Nonlinear, &[("vx", vx), ("delta", delta), ("mu", mu)], false);
        set_states(&f, &x);
        let unknowns: Vec<&str> = DERIVATIVES.iter().chain(real_outputs().iter()).copied().collect();
        let knowns: Vec<&str> = STATES.iter().copied().chain(["delta", "vx", "mu"]).collect();
        check_against_differences(&f, true, &unknowns, &knowns, case);
    }
    // The offset pack and the locked pack of the nonlinear equations.
    for (case, vx, locked, e1, e2) in CASES {
        let f =
            continuous_time(case, Dynamics::Nonlinear, &[("vx", vx), ("delta", 0.03), ("e1", e1), ("e2", e2)], locked);
        set_states(&f, &STATE_POINT);
        let unknowns: Vec<&str> = DERIVATIVES.iter().chain(real_outputs().iter()).copied().collect();
        let knowns: Vec<&str> = STATES.iter().copied().chain(["delta", "vx", "mu"]).collect();
        check_against_differences(&f, true, &unknowns, &knowns, &format!("nonlinear, {case}"));
    }
}

#[test]
fn nonlinear_co_simulation_jacobian_of_outputs_in_inputs_matches_central_differences() {
    let f = Fmu::new("nonlinear co-simulation");
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter_init(), OK);
    f.set_dynamics(Dynamics::Nonlinear);
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    f.run(0.0, 0.01, 50, |t| 0.02 * (4.0 * t).sin() + 0.01);
    check_against_differences(&f, false, &real_outputs(), &["delta", "vx", "mu"], "nonlinear co-simulation");
}

#[test]
fn model_exchange_jacobian_matches_central_differences() {
    for (case, vx, locked, e1, e2) in CASES {
        let f = Fmu::model_exchange(case);
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.set_real(&[vr("vx"), vr("delta"), vr("e1"), vr("e2")], &[vx, 0.03, e1, e2]), OK);
        assert_eq!(f.set_boolean(&[vr("packLocked")], &[locked]), OK);
        assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
        let mut info = fmu_export::testing::event_info();
        assert_eq!(unsafe { fmi2NewDiscreteStates(f.c, &mut info) }, OK);
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
        set_states(&f, &STATE_POINT);
        let unknowns: Vec<&str> = DERIVATIVES.iter().chain(real_outputs().iter()).copied().collect();
        // mu is a known too: the linear mode ignores it, and says so with zero partials.
        let knowns: Vec<&str> = STATES.iter().copied().chain(["delta", "vx", "mu"]).collect();
        check_against_differences(&f, true, &unknowns, &knowns, case);
    }
}

#[test]
fn co_simulation_jacobian_of_outputs_in_inputs_matches_central_differences() {
    for (case, vx, locked, e1, e2) in CASES {
        let f = Fmu::initialized_with(case, &[("vx", vx), ("e1", e1), ("e2", e2)], &[("packLocked", locked)]);
        f.run(0.0, 0.01, 50, |t| 0.02 * (4.0 * t).sin() + 0.01);
        check_against_differences(&f, false, &real_outputs(), &["delta", "vx", "mu"], case);
    }
}

#[test]
fn what_is_not_a_known_or_an_unknown_is_refused() {
    let refused = |unknowns: &[&str], knowns: &[&str], seed: &[f64], why: &str| {
        let f = Fmu::initialized("refusals");
        let (s, _) = directional(&f, unknowns, knowns, seed);
        assert_eq!(s, ERROR, "{unknowns:?} in {knowns:?}");
        assert!(f.errors().iter().any(|e| e.contains(why)), "{:?} lacks {why:?}", f.errors());
    };
    refused(&["ay"], &["Kb"], &[1.0], "Kb is not a known");
    refused(&["ay"], &["vy"], &[1.0], "vy is not a known: knowns are the inputs");
    refused(&["Kb"], &["delta"], &[1.0], "Kb is not an unknown");
    refused(&["ay"], &["delta"], &[f64::NAN], "not a finite number");
    // Booleans have no derivatives: the value reference is not a Real.
    let f = Fmu::initialized("boolean");
    let (s, _) = directional(&f, &["linearRangeExceeded"], &["delta"], &[1.0]);
    assert_eq!(s, ERROR);
    // No unknowns, no knowns: nothing to do, and no pointer is read.
    let f = Fmu::initialized("empty");
    assert_eq!(unsafe { fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null()) }, OK);
}
