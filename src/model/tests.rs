//! Tests of the chassis against analytic results.

use super::*;

const KMH: f64 = 1.0 / 3.6;

/// Runs a constant-input step long enough that every transient has died out: exact
/// zero-order hold makes one step of 200 s land on the steady state to rounding.
fn steady_state(params: Params, inputs: Inputs) -> Chassis {
    let mut c = Chassis::new(params);
    c.step(inputs, 200.0).unwrap();
    c
}

#[test]
fn steady_yaw_rate_gain_is_the_understeer_formula() {
    for locked in [false, true] {
        let p = Params { pack_locked: locked, ..Params::default() };
        let (l, k) = (p.wheelbase(), p.understeer_gradient());
        for vx in [5.0, 60.0 * KMH, 100.0 * KMH, 150.0 * KMH] {
            let c = steady_state(p, Inputs { delta: 0.01, vx });
            let gain = c.yaw_rate() / 0.01;
            let expected = vx / (l * (1.0 + k * vx * vx));
            assert!((gain / expected - 1.0).abs() < 1e-10, "locked={locked} vx={vx}: {gain} vs {expected}");
            // In a steady turn the pack does not move relative to the body.
            assert!(c.pack_angle().abs() < 1e-12 && c.pack_rate().abs() < 1e-12);
        }
    }
}

#[test]
fn steady_lateral_acceleration_is_centripetal() {
    let p = Params::default();
    let inputs = Inputs { delta: 0.02, vx: 30.0 };
    let mut c = steady_state(p, inputs);
    let ay = c.lateral_acceleration(inputs).unwrap();
    assert!((ay / (inputs.vx * c.yaw_rate()) - 1.0).abs() < 1e-10);
    // And the axle forces carry it: Fyf + Fyr = m ay.
    let total = c.front_lateral_force(inputs) + c.rear_lateral_force(inputs);
    assert!((total / (p.m * ay) - 1.0).abs() < 1e-10);
}

/// Times of the downward zero crossings of the pack angle, linearly interpolated.
fn zero_crossings(samples: &[(f64, f64)]) -> Vec<f64> {
    samples
        .windows(2)
        .filter(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
        .collect()
}

#[test]
fn pack_on_a_still_body_rings_at_its_natural_frequency_and_damping() {
    // A body so heavy it does not move isolates the pack: Izb psi'' + Cb psi' + Kb psi = 0.
    // A light damping makes several periods measurable.
    let base = Params::default();
    let p = Params { m: 1e12, iz: 1e12, cb: 0.1 * 2.0 * (base.kb * base.izb).sqrt(), ..base };
    let (zeta, fn_hz) = (p.pack_damping_ratio(), p.pack_natural_frequency());
    assert!((zeta - 0.1).abs() < 1e-12);
    let mut c = Chassis::new(p);
    c.set_state(State::new(0.0, 0.0, 0.0, 0.05));
    let h = 1e-3;
    let inputs = Inputs { delta: 0.0, vx: 20.0 };
    let mut samples = vec![(0.0, c.pack_angle())];
    let mut peaks = Vec::new();
    for k in 1..=20_000 {
        c.step(inputs, h).unwrap();
        samples.push((k as f64 * h, c.pack_angle()));
        let n = samples.len();
        if n >= 3 && samples[n - 2].1 > samples[n - 3].1 && samples[n - 2].1 >= samples[n - 1].1 {
            peaks.push(samples[n - 2].1);
        }
    }
    let crossings = zero_crossings(&samples);
    let damped_period = (crossings[3] - crossings[0]) / 3.0;
    let expected_period = 1.0 / (fn_hz * (1.0 - zeta * zeta).sqrt());
    assert!((damped_period / expected_period - 1.0).abs() < 1e-5, "{damped_period} vs {expected_period}");
    // Logarithmic decrement between successive peaks: 2 pi zeta / sqrt(1 - zeta^2).
    let decrement = (peaks[0] / peaks[1]).ln();
    let zeta_measured = decrement / (4.0 * std::f64::consts::PI.powi(2) + decrement * decrement).sqrt();
    assert!((zeta_measured - zeta).abs() < 1e-3, "{zeta_measured} vs {zeta}");
}

/// Yaw rate over 3 s after a steer step, sampled every 10 ms.
fn yaw_rate_step_response(p: Params) -> Vec<f64> {
    let mut c = Chassis::new(p);
    let inputs = Inputs { delta: 0.01, vx: 100.0 * KMH };
    (0..300)
        .map(|_| {
            c.step(inputs, 0.01).unwrap();
            c.yaw_rate()
        })
        .collect()
}

#[test]
fn stiff_pack_mount_tends_to_the_fixed_chassis() {
    let base = Params::default();
    let fixed = yaw_rate_step_response(Params { pack_locked: true, ..base });
    let peak = fixed.iter().cloned().fold(0.0, f64::max);
    let deviation = |kb: f64| {
        let cb = 2.0 * 0.75 * (kb * base.izb).sqrt();
        let osc = yaw_rate_step_response(Params { kb, cb, ..base });
        osc.iter().zip(&fixed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / peak
    };
    let (soft, stiff, stiffer) = (deviation(base.kb), deviation(1e6), deviation(1e9));
    assert!(soft > 1e-2, "the paper's soft mount should differ visibly: {soft}");
    assert!(stiff < soft && stiffer < stiff, "{soft} {stiff} {stiffer}");
    assert!(stiffer < 1e-3, "{stiffer}");
}

#[test]
fn step_size_does_not_change_the_trajectory() {
    // Inputs piecewise constant on the coarse grid, so both runs see the same hold.
    let p = Params { e1: 0.1, e2: 0.05, ..Params::default() };
    let input_at = |k: usize| Inputs { delta: 0.02 * ((k / 7) as f64).sin(), vx: 20.0 + (k % 5) as f64 };
    let mut coarse = Chassis::new(p);
    let mut fine = Chassis::new(p);
    for k in 0..50 {
        coarse.step(input_at(k), 0.1).unwrap();
        for _ in 0..100 {
            fine.step(input_at(k), 0.001).unwrap();
        }
        let scale = coarse.state().amax().max(1e-3);
        assert!((coarse.state() - fine.state()).amax() < 1e-10 * scale, "step {k}");
    }
}

#[test]
fn standstill_with_steered_wheels_does_not_move() {
    let mut c = Chassis::new(Params::default());
    let inputs = Inputs { delta: 0.3, vx: 0.0 };
    for _ in 0..1000 {
        c.step(inputs, 0.01).unwrap();
    }
    assert_eq!(*c.state(), State::zeros());
    assert_eq!(c.lateral_acceleration(inputs).unwrap(), 0.0);
    assert_eq!(c.sideslip(inputs.vx), 0.0);
}

#[test]
fn creeping_speed_approaches_the_kinematic_single_track() {
    // At walking pace the tyres hardly slip: r = vx tan(delta) / l to first order.
    let p = Params::default();
    for vx in [0.05, 0.2, 0.5, 1.0] {
        let c = steady_state(p, Inputs { delta: 0.01, vx });
        let kinematic = vx * 0.01 / p.wheelbase();
        assert!((c.yaw_rate() / kinematic - 1.0).abs() < 1e-3, "vx={vx}");
    }
}

#[test]
fn parameter_change_rebuilds_the_cached_matrices() {
    let mut c = Chassis::new(Params::default());
    let inputs = Inputs { delta: 0.01, vx: 20.0 };
    c.step(inputs, 0.01).unwrap();
    let before = *c.state();
    c.set_state(State::zeros());
    c.set_params(Params { kb: 10.0 * c.params().kb, ..*c.params() });
    c.step(inputs, 0.01).unwrap();
    assert_ne!(before, *c.state());
}

/// The linear model's matrices written out from model-spec section 3, independently of
/// `linear.rs`, with the actuator's column T = [0, 0, 1, 0]^T: dx/dt = P^-1 (Q x + R delta + T tau).
fn spec_rates(p: &Params, vx: f64) -> (nalgebra::Matrix4<f64>, nalgebra::Vector4<f64>, nalgebra::Vector4<f64>) {
    use nalgebra::{Matrix4, Vector4};
    let (m, mb, iz, izb, a, b, cf, cr, e1, e2) = (p.m, p.mb, p.iz, p.izb, p.a, p.b, p.caf, p.car, p.e1, p.e2);
    let e = e1 + e2;
    #[rustfmt::skip]
    let pm = Matrix4::new(
        m, mb * e, mb * e2, 0.0,
        mb * e, iz + mb * e * e, izb + mb * e * e2, 0.0,
        mb * e2, izb + mb * e * e2, izb + mb * e2 * e2, 0.0,
        0.0, 0.0, 0.0, 1.0,
    );
    #[rustfmt::skip]
    let q = Matrix4::new(
        -(cf + cr) / vx, -(a * cf - b * cr) / vx - m * vx, 0.0, 0.0,
        -(a * cf - b * cr) / vx, -(a * a * cf + b * b * cr) / vx - mb * e * vx, 0.0, 0.0,
        0.0, -mb * e2 * vx, -p.cb, -p.kb,
        0.0, 0.0, 1.0, 0.0,
    );
    let inv = pm.try_inverse().unwrap();
    (inv * q, inv * Vector4::new(cf, a * cf, 0.0, 0.0), inv * Vector4::new(0.0, 0.0, 1.0, 0.0))
}

#[test]
fn a_constant_pack_torque_settles_the_pack_at_tau_over_kb_and_leaves_the_body_straight() {
    // Steady state of P dx/dt = Q x + T tau with delta = 0: Q x = -T tau. The rows of vy and r
    // hold only vy and r (Q has no pack columns there) and are regular, so vy = r = 0; the
    // kinematic row gives r_b = 0; the pack row, -Kb psi_b + tau = 0, gives psi_b = tau / Kb:
    // the spring takes the torque and the body, which only feels the internal couple, goes
    // straight. The same for any e1, e2 and speed.
    for p in [Params::default(), Params { e1: 0.2, e2: -0.07, ..Params::default() }] {
        for vx in [10.0, 100.0 * KMH] {
            let tau = 120.0;
            let (a, _, t) = spec_rates(&p, vx);
            let solved = a.lu().solve(&(-t * tau)).unwrap();
            assert!((solved[3] - tau / p.kb).abs() < 1e-12 * tau / p.kb, "{solved}");
            let mut c = Chassis::new(p);
            c.set_pack_torque(tau);
            c.step(Inputs { delta: 0.0, vx }, 200.0).unwrap();
            let x = c.state();
            assert!((x[3] / (tau / p.kb) - 1.0).abs() < 1e-10, "psi_b {} vs {}", x[3], tau / p.kb);
            for i in 0..3 {
                assert!(x[i].abs() < 1e-12 && solved[i].abs() < 1e-12, "state {i}: {} / {}", x[i], solved[i]);
            }
        }
    }
}

#[test]
fn the_torque_step_is_the_exact_solution_of_the_ode() {
    // The ZOH step with torque against a fine classical RK4 of the specification's ODE.
    let p = Params { e1: 0.2, e2: -0.07, ..Params::default() };
    let (vx, delta, tau) = (25.0, 0.01, -180.0);
    let (a, b, t) = spec_rates(&p, vx);
    let f = |x: &State| a * x + b * delta + t * tau;
    let x0 = State::new(0.1, -0.05, 0.2, 0.01);
    let (fine, n) = (1e-5, 50_000);
    let mut x = x0;
    for _ in 0..n {
        let k1 = f(&x);
        let k2 = f(&(x + k1 * (fine / 2.0)));
        let k3 = f(&(x + k2 * (fine / 2.0)));
        let k4 = f(&(x + k3 * fine));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (fine / 6.0);
    }
    let mut c = Chassis::new(p);
    c.set_state(x0);
    c.set_pack_torque(tau);
    for _ in 0..10 {
        c.step(Inputs { delta, vx }, 0.05).unwrap();
    }
    let err = (c.state() - x).amax();
    eprintln!("ZOH with torque vs RK4 at 10 us over 0.5 s: {err:.2e} of {:.3}", x.amax());
    assert!(err < 1e-10 * x.amax(), "ZOH {} vs RK4 {x}: {err:e}", c.state());
    // And the derivatives are the ODE's.
    let d = c.derivatives(Inputs { delta, vx }).unwrap();
    assert!((d - f(c.state())).amax() < 1e-9 * d.amax());
}

#[test]
fn without_torque_every_step_is_bit_identical() {
    let input_at = |k: usize| Inputs { delta: 0.02 * ((k / 7) as f64).sin(), vx: 20.0 + (k % 5) as f64 };
    for p in [Params::default(), Params { e1: 0.2, e2: -0.07, ..Params::default() }] {
        let (mut plain, mut zero) = (Chassis::new(p), Chassis::new(p));
        let (mut pose_a, mut pose_b) = ([0.0; 3], [0.0; 3]);
        for k in 0..200 {
            zero.set_pack_torque(0.0);
            plain.step_with_pose(input_at(k), 0.01, &mut pose_a).unwrap();
            zero.step_with_pose(input_at(k), 0.01, &mut pose_b).unwrap();
            let bits = |c: &Chassis| c.state().map(f64::to_bits);
            assert_eq!(bits(&plain), bits(&zero));
            assert_eq!(pose_a.map(f64::to_bits), pose_b.map(f64::to_bits));
            let (ay_a, ay_b) =
                (plain.lateral_acceleration(input_at(k)).unwrap(), zero.lateral_acceleration(input_at(k)).unwrap());
            assert_eq!(ay_a.to_bits(), ay_b.to_bits());
        }
    }
}

#[test]
fn a_torque_on_a_locked_pack_does_nothing() {
    let p = Params { pack_locked: true, ..Params::default() };
    assert_eq!(p.applied_pack_torque(300.0), (0.0, false));
    let free = Params::default();
    assert_eq!(free.applied_pack_torque(300.0), (300.0, false));
    assert_eq!(free.applied_pack_torque(-800.0), (-500.0, true));
}

#[test]
fn the_pose_step_with_torque_matches_fine_steps() {
    // The heading's torque row: 20 steps of 10 ms land where 200 of 1 ms land (the heading is
    // exact, the position Simpson's rule of order h^4).
    let p = Params::default();
    let inputs = Inputs { delta: 0.0, vx: 20.0 };
    let (mut coarse, mut fine) = (Chassis::new(p), Chassis::new(p));
    coarse.set_pack_torque(250.0);
    fine.set_pack_torque(250.0);
    let (mut pc, mut pf) = ([0.0; 3], [0.0; 3]);
    for _ in 0..20 {
        coarse.step_with_pose(inputs, 1e-2, &mut pc).unwrap();
    }
    for _ in 0..200 {
        fine.step_with_pose(inputs, 1e-3, &mut pf).unwrap();
    }
    assert!(pc[2].abs() > 1e-5, "the body turns against the pack: {}", pc[2]);
    assert!((pc[2] - pf[2]).abs() < 1e-12 * pc[2].abs().max(1e-3), "{} vs {}", pc[2], pf[2]);
    assert!((pc[1] - pf[1]).abs() < 1e-9, "{} vs {}", pc[1], pf[1]);
}

#[test]
fn at_the_design_point_the_torque_turns_the_body_by_minus_tau_over_izv_and_the_pack_by_tau_over_izb() {
    // e1 = e2 = 0: Iz dr/dt + Izb dr_b/dt = 0 (the couple is internal to body plus pack) and
    // Izb (dr/dt + dr_b/dt) = tau, so dr/dt = -tau / Izv, dr_b/dt = tau Iz / (Izb Izv), and the
    // pack's absolute yaw acceleration is tau / Izb; the lateral row does not feel it.
    let p = Params::default();
    let izv = p.iz - p.izb;
    let t = torque_input(&p).unwrap();
    let expected = [0.0, -1.0 / izv, p.iz / (p.izb * izv), 0.0];
    for (i, e) in expected.iter().enumerate() {
        assert!((t[i] - e).abs() < 1e-15 * p.iz / (p.izb * izv), "T[{i}] {} vs {e}", t[i]);
    }
    assert!((t[1] + t[2] - 1.0 / p.izb).abs() < 1e-15);
    assert_eq!(torque_input(&Params { pack_locked: true, ..p }).unwrap(), nalgebra::Vector4::zeros());
}
