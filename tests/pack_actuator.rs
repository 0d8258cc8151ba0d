//! The pack's actuator through the C API: packTorque between body and pack, its limit and flag,
//! its power and energies, in both modes. A run that never sets the torque and one that sets
//! it to zero are bit-identical; a locked pack ignores the torque with one warning; a NaN or
//! infinite torque is refused and changes nothing; the exact directional derivatives in the
//! torque match central differences; Model Exchange integrated by a Runge-Kutta of the test
//! lands where the co-simulation steps land.

mod common;

use common::*;

fn co_simulation(name: &str, nonlinear: bool, reals: &[(&str, f64)], locked: bool) -> Fmu {
    let f = Fmu::new(name);
    assert_eq!(f.setup(0.0, None), OK);
    assert_eq!(f.enter_init(), OK);
    if nonlinear {
        f.set_dynamics(Dynamics::Nonlinear);
    }
    assert_eq!(f.set_boolean(&[vr("packLocked")], &[locked]), OK);
    for (n, v) in reals {
        assert_eq!(f.set_real(&[vr(n)], &[*v]), OK, "{n}: {:?}", f.errors());
    }
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    f
}

/// Every Real output's bits.
fn output_bits(f: &Fmu) -> Vec<u64> {
    real_outputs().iter().map(|n| f.real(n).to_bits()).collect()
}

fn warnings(f: &Fmu, needle: &str) -> usize {
    f.lines().iter().filter(|l| l.status == WARNING && l.message.contains(needle)).count()
}

/// A step steer with a wobble, so every state moves.
fn steer(t: f64) -> f64 {
    0.02 * (1.0 - (-5.0 * t).exp()) + 0.004 * (7.0 * t).sin()
}

#[test]
fn a_zero_torque_is_bit_identical_to_none() {
    for (nonlinear, locked) in [(false, false), (true, false), (false, true)] {
        let reals = [("vx", 25.0)];
        let (plain, zero) =
            (co_simulation("plain", nonlinear, &reals, locked), co_simulation("zero", nonlinear, &reals, locked));
        for k in 0..400 {
            let t = k as f64 * 5e-3;
            for f in [&plain, &zero] {
                assert_eq!(f.set_real(&[vr("delta")], &[steer(t)]), OK);
            }
            assert_eq!(zero.set_real(&[vr("packTorque")], &[0.0]), OK);
            assert_eq!(plain.do_step(t, 5e-3), OK);
            assert_eq!(zero.do_step(t, 5e-3), OK);
            assert_eq!(output_bits(&plain), output_bits(&zero), "nonlinear {nonlinear}, locked {locked}, step {k}");
        }
        assert!(locked || plain.real("packAngle") != 0.0, "the pack moved");
        assert_eq!((zero.real("packEnergyDrawn"), zero.real("packEnergyReturned")), (0.0, 0.0));
    }
}

#[test]
fn a_torque_beyond_the_limit_is_clipped_flagged_and_warned_of_once_per_excursion() {
    for nonlinear in [false, true] {
        let clipped = co_simulation("clipped", nonlinear, &[("vx", 20.0), ("packTorque", 800.0)], false);
        let at_limit = co_simulation("at limit", nonlinear, &[("vx", 20.0), ("packTorque", 500.0)], false);
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            assert_eq!(clipped.do_step(t, 1e-3), OK);
            assert_eq!(at_limit.do_step(t, 1e-3), OK);
        }
        assert!(clipped.boolean("packTorqueLimited") && !at_limit.boolean("packTorqueLimited"));
        assert_eq!(clipped.real("packAngle").to_bits(), at_limit.real("packAngle").to_bits(), "800 acts as 500");
        assert_eq!(warnings(&clipped, "beyond packTorqueMax"), 1);
        assert_eq!(warnings(&at_limit, "packTorqueMax"), 0);
        // Back within for longer than the quiet time, then beyond again: a second warning.
        assert_eq!(clipped.set_real(&[vr("packTorque")], &[-100.0]), OK);
        for k in 100..400 {
            assert_eq!(clipped.do_step(k as f64 * 1e-3, 1e-3), OK);
        }
        assert!(!clipped.boolean("packTorqueLimited"));
        assert_eq!(clipped.set_real(&[vr("packTorque")], &[-900.0]), OK);
        assert_eq!(clipped.do_step(0.4, 1e-3), OK);
        assert!(clipped.boolean("packTorqueLimited"));
        assert_eq!(warnings(&clipped, "beyond packTorqueMax"), 2, "{:?}", clipped.lines());
        // The limit is tunable: raised above the command, it no longer clips.
        assert_eq!(clipped.set_real(&[vr("packTorqueMax")], &[1000.0]), OK, "{:?}", clipped.errors());
        assert_eq!(clipped.do_step(0.401, 1e-3), OK);
        assert!(!clipped.boolean("packTorqueLimited"));
    }
}

#[test]
fn a_torque_on_a_locked_pack_does_nothing_and_says_so_once() {
    let reals = [("vx", 20.0), ("delta", 0.01)];
    let torque = co_simulation("locked", false, &reals, true);
    let none = co_simulation("locked, none", false, &reals, true);
    assert_eq!(torque.set_real(&[vr("packTorque")], &[300.0]), OK);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        assert_eq!(torque.do_step(t, 1e-3), OK);
        assert_eq!(none.do_step(t, 1e-3), OK);
    }
    assert_eq!(output_bits(&torque), output_bits(&none));
    assert_eq!(warnings(&torque, "locked pack"), 1, "{:?}", torque.lines());
    assert_eq!(torque.real("packActuatorPower"), 0.0);
}

#[test]
fn a_non_finite_torque_is_refused_and_changes_nothing() {
    for nonlinear in [false, true] {
        let f = co_simulation("nan", nonlinear, &[("vx", 20.0), ("packTorque", 120.0)], false);
        assert_eq!(f.do_step(0.0, 1e-2), OK);
        let before = output_bits(&f);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(f.set_real(&[vr("packTorque")], &[bad]), ERROR);
            assert_eq!(f.real("packTorque"), 120.0, "the torque keeps its value");
            assert_eq!(output_bits(&f), before, "nothing moved");
        }
        assert!(f.errors().iter().any(|e| e.contains("not a finite number")), "{:?}", f.errors());
    }
}

#[test]
fn power_is_torque_times_pack_rate_and_the_energies_sum_to_the_work() {
    // Constant torque: drawn - returned is tau (psi_b(t) - psi_b(0)); the pack swings past
    // tau / Kb and back, so both are positive, and settles there (time constant
    // 1 / (zeta omega) = 0.64 s on a still body).
    for nonlinear in [false, true] {
        let tau = 150.0;
        let f = co_simulation("energy", nonlinear, &[("vx", 27.0), ("packTorque", tau)], false);
        let mut drawn_by_rate = 0.0;
        for k in 0..10_000 {
            let p0 = f.real("packActuatorPower");
            assert_eq!(f.do_step(k as f64 * 1e-3, 1e-3), OK);
            let p1 = f.real("packActuatorPower");
            assert_eq!(p1.to_bits(), (tau * f.real("packRate")).to_bits());
            drawn_by_rate += 0.5e-3 * (p0.max(0.0) + p1.max(0.0));
        }
        let (drawn, returned) = (f.real("packEnergyDrawn"), f.real("packEnergyReturned"));
        let work = tau * f.real("packAngle");
        assert!(((drawn - returned) - work).abs() < 1e-12 * drawn, "{drawn} - {returned} vs {work}");
        assert!(returned > 0.0 && drawn > returned, "{drawn} {returned}");
        // The trapezoid rule of max(P, 0) at the communication points agrees to its own error.
        eprintln!("nonlinear {nonlinear}: drawn {drawn} J, returned {returned} J, trapezoid {drawn_by_rate} J");
        assert!((drawn - drawn_by_rate).abs() < 1e-4 * drawn, "{drawn} vs trapezoid {drawn_by_rate}");
        // The pack settles at tau / Kb, and the spring holds the torque.
        let kb = f.real("Kb");
        assert!((f.real("packAngle") - tau / kb).abs() < 1e-3 * tau / kb, "{} vs {}", f.real("packAngle"), tau / kb);
    }
}

fn directional(f: &Fmu, unknowns: &[&str], known: &str) -> Vec<f64> {
    let u: Vec<_> = unknowns.iter().map(|n| vr(n)).collect();
    let k = [vr(known)];
    let mut out = vec![f64::NAN; u.len()];
    let s = unsafe {
        fmi2GetDirectionalDerivative(f.c, u.as_ptr(), u.len(), k.as_ptr(), 1, [1.0].as_ptr(), out.as_mut_ptr())
    };
    assert_eq!(s, OK, "{:?}", f.errors());
    out
}

#[test]
fn directional_derivatives_in_the_torque_match_central_differences() {
    // Model Exchange, where the state derivatives are unknowns too; both modes, with offsets,
    // within the limit and clipped (where the derivative is zero).
    let unknowns =
        ["der(vy)", "der(yawRate)", "der(packRate)", "der(packAngle)", "ay", "packActuatorPower", "packMoment"];
    for (nonlinear, tau) in [(false, 120.0), (true, 120.0), (false, 700.0), (true, -700.0)] {
        let f = Fmu::model_exchange("jacobian");
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        if nonlinear {
            f.set_dynamics(Dynamics::Nonlinear);
        }
        for (n, v) in [("vx", 18.0), ("delta", 0.02), ("e1", 0.2), ("e2", -0.07), ("packTorque", tau)] {
            assert_eq!(f.set_real(&[vr(n)], &[v]), OK);
        }
        assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(f.c) }, OK);
        let x = [0.4, 0.15, -0.08, 0.03, 0.02, -0.01, 1.5, 3.0, -2.0, 0.7];
        assert_eq!(unsafe { fmi2SetContinuousStates(f.c, x.as_ptr(), NX) }, OK);
        let exact = directional(&f, &unknowns, "packTorque");
        let h = 1e-3;
        let read = |t: f64| {
            assert_eq!(f.set_real(&[vr("packTorque")], &[t]), OK);
            unknowns.iter().map(|n| f.real(n)).collect::<Vec<_>>()
        };
        let (up, down) = (read(tau + h), read(tau - h));
        assert_central_difference(&exact, (&up, &down, h), (1e-6, 1e-6), |i| {
            format!("{nonlinear} {tau}: d {}/d packTorque", unknowns[i])
        });
        let clipped = tau.abs() > 500.0;
        assert_eq!(exact[2] == 0.0, clipped, "the pack's acceleration feels the torque unless it is clipped");
    }
}

#[test]
fn model_exchange_lands_where_co_simulation_lands_with_a_torque() {
    // A torque that changes each 10 ms (held over each communication step in co-simulation, set
    // at the same instants in Model Exchange, at an event), integrated by RK4 in 1 ms steps.
    for nonlinear in [false, true] {
        let reals = [("vx", 25.0), ("delta", 0.01)];
        let torque = |k: usize| 300.0 * ((k / 10) as f64 * 0.1).sin();
        let cs = co_simulation("cs", nonlinear, &reals, false);
        let me = Fmu::model_exchange("me");
        assert_eq!(me.setup(0.0, None), OK);
        assert_eq!(me.enter_init(), OK);
        if nonlinear {
            me.set_dynamics(Dynamics::Nonlinear);
        }
        for (n, v) in reals {
            assert_eq!(me.set_real(&[vr(n)], &[v]), OK);
        }
        assert_eq!(me.exit_init(), OK);
        assert_eq!(unsafe { fmi2EnterContinuousTimeMode(me.c) }, OK);
        let h = 1e-3;
        let derivatives = |t: f64, x: &[f64; NX]| {
            let mut dx = [0.0; NX];
            assert_eq!(unsafe { fmi2SetTime(me.c, t) }, OK);
            assert_eq!(unsafe { fmi2SetContinuousStates(me.c, x.as_ptr(), NX) }, OK);
            assert_eq!(unsafe { fmi2GetDerivatives(me.c, dx.as_mut_ptr(), NX) }, OK);
            dx
        };
        let mut x = [0.0; NX];
        assert_eq!(unsafe { fmi2GetContinuousStates(me.c, x.as_mut_ptr(), NX) }, OK);
        for k in 0..2000 {
            let t = k as f64 * h;
            assert_eq!(cs.set_real(&[vr("packTorque")], &[torque(k)]), OK);
            assert_eq!(cs.do_step(t, h), OK);
            assert_eq!(me.set_real(&[vr("packTorque")], &[torque(k)]), OK);
            let axpy = |k: &[f64; NX], a: f64| std::array::from_fn::<f64, NX, _>(|i| x[i] + a * k[i]);
            let k1 = derivatives(t, &x);
            let k2 = derivatives(t + h / 2.0, &axpy(&k1, h / 2.0));
            let k3 = derivatives(t + h / 2.0, &axpy(&k2, h / 2.0));
            let k4 = derivatives(t + h, &axpy(&k3, h));
            x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
            assert_eq!(unsafe { fmi2SetTime(me.c, t + h) }, OK);
            assert_eq!(unsafe { fmi2SetContinuousStates(me.c, x.as_ptr(), NX) }, OK);
            let (mut enter, mut terminate) = (0, 0);
            assert_eq!(unsafe { fmi2CompletedIntegratorStep(me.c, 1, &mut enter, &mut terminate) }, OK);
        }
        // RK4 at 1 ms against the exact step (linear) or Dopri5 at 1e-9 (nonlinear, whose tyre
        // lag of sigma / vx = 40 ms is what RK4's step resolves least).
        let (states, energies) = if nonlinear { (1e-6, 1e-5) } else { (1e-8, 1e-6) };
        for name in ["packAngle", "packRate", "yawRate", "vy", "packActuatorPower"] {
            let (a, b) = (me.real(name), cs.real(name));
            assert!(
                (a - b).abs() < states * b.abs().max(1e-3),
                "{nonlinear}: {name} Model Exchange {a} vs Co-Simulation {b}"
            );
        }
        for name in ["packEnergyDrawn", "packEnergyReturned"] {
            let (a, b) = (me.real(name), cs.real(name));
            eprintln!("{nonlinear}: {name} Model Exchange {a} J vs Co-Simulation {b} J: {:.2e}", (a - b) / b);
            assert!(
                b > 0.0 && (a - b).abs() < energies * b,
                "{nonlinear}: {name} Model Exchange {a} vs Co-Simulation {b}"
            );
        }
    }
}
