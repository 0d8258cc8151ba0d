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
