//! Tests of the nonlinear chassis, each against a reference it does not share code with: the
//! linear model, closed-form kinematics, Newton-Euler balances, central differences.

use super::*;
use crate::model::{continuous_system, Chassis, Inputs, Params};
use std::f64::consts::PI;

const KMH: f64 = 1.0 / 3.6;
const DEG: f64 = PI / 180.0;
const G: f64 = dynamics::GRAVITY;

fn chassis(p: Params, nl: NonlinearParams) -> NonlinearChassis {
    NonlinearChassis::new(p, nl, DEFAULT_TOLERANCE).unwrap()
}

fn inputs(delta: f64, vx: f64, mu: f64) -> NonlinearInputs {
    NonlinearInputs { delta, vx, mu }
}

/// Runs with inputs held for `duration` in steps of `h`, returning the outputs after each step.
fn run(
    c: &mut NonlinearChassis,
    u: impl Fn(f64) -> NonlinearInputs,
    h: f64,
    duration: f64,
) -> Vec<(f64, Outputs<f64>)> {
    let n = (duration / h).round() as usize;
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            c.step(u(t), h).unwrap();
            ((k + 1) as f64 * h, c.outputs(u(t)))
        })
        .collect()
}

#[test]
fn small_slip_steady_state_is_the_linear_models() {
    for locked in [false, true] {
        let p = Params { pack_locked: locked, ..Params::default() };
        let u = inputs(0.1 * DEG, 100.0 * KMH, 1.0);
        let mut c = chassis(p, NonlinearParams::default());
        c.step(u, 40.0).unwrap();
        let nl = c.outputs(u);
        let li = Inputs { delta: u.delta, vx: u.vx };
        let mut lin = Chassis::new(p);
        lin.step(li, 200.0).unwrap();
        let pairs = [
            ("yaw rate", nl.yaw_rate, lin.yaw_rate()),
            ("sideslip", nl.sideslip, lin.sideslip(u.vx)),
            ("ay", nl.lateral_acceleration, lin.lateral_acceleration(li).unwrap()),
        ];
        for (name, a, b) in pairs {
            assert!((a / b - 1.0).abs() < 0.01, "locked={locked} {name}: nonlinear {a} vs linear {b}");
        }
    }
}

#[test]
fn straight_running_follows_the_heading() {
    let mut c = chassis(Params::default(), NonlinearParams::default());
    let psi0 = 0.3;
    c.set_state(NonlinearModel::straight_running([5.0, -2.0, psi0]));
    run(&mut c, |_| inputs(0.0, 20.0, 1.0), 0.01, 5.0);
    let x = c.state();
    assert!((x[X] - (5.0 + 100.0 * psi0.cos())).abs() < 1e-9, "X {}", x[X]);
    assert!((x[Y] - (-2.0 + 100.0 * psi0.sin())).abs() < 1e-9, "Y {}", x[Y]);
    assert!((x[PSI] - psi0).abs() < 1e-15 && x[VY] == 0.0 && x[R] == 0.0);
}

#[test]
fn steady_turn_is_a_circle_of_radius_speed_over_yaw_rate() {
    let u = inputs(2.0 * DEG, 60.0 * KMH, 1.0);
    let mut c = chassis(Params::default(), NonlinearParams::default());
    c.step(u, 30.0).unwrap();
    let x0 = *c.state();
    let (vy, r) = (x0[VY], x0[R]);
    let speed = (u.vx * u.vx + vy * vy).sqrt();
    let radius = speed / r;
    let course = x0[PSI] + vy.atan2(u.vx);
    let centre = (x0[X] - radius * course.sin(), x0[Y] + radius * course.cos());
    for k in 1..=8 {
        c.step(u, 0.5).unwrap();
        let x = c.state();
        let d = ((x[X] - centre.0).powi(2) + (x[Y] - centre.1).powi(2)).sqrt();
        assert!((d / radius - 1.0).abs() < 1e-7, "distance {d} vs radius {radius}");
        assert!((x[PSI] - x0[PSI] - r * 0.5 * k as f64).abs() < 1e-7);
    }
}

#[test]
fn lateral_acceleration_saturates_at_the_friction_limit() {
    let mu = 0.5;
    let mut steady = Vec::new();
    for delta_deg in [1.0, 2.0, 4.0, 8.0, 15.0] {
        let u = inputs(delta_deg * DEG, 60.0 * KMH, mu);
        let mut c = chassis(Params { pack_locked: true, ..Params::default() }, NonlinearParams::default());
        let record = run(&mut c, |_| u, 0.01, 15.0);
        // Four wheels each carry at most mu Fz, and the loads add up to m g: at no instant can
        // the car exceed mu g.
        let peak = record.iter().map(|(_, y)| y.lateral_acceleration.abs()).fold(0.0, f64::max);
        assert!(peak <= mu * G * (1.0 + 1e-9), "delta {delta_deg} deg: |ay| reached {peak}");
        steady.push(record.last().unwrap().1.lateral_acceleration);
    }
    assert!(steady[0] < 0.8 * mu * G, "small steer is below the limit: {steady:?}");
    assert!(steady.iter().cloned().fold(0.0, f64::max) > 0.9 * mu * G, "large steer reaches the limit: {steady:?}");
    // Past the peak more steer buys no more lateral acceleration.
    assert!(steady[4] <= steady[3] * 1.01, "{steady:?}");
}

fn soft_pack() -> Params {
    Params { kb: 5.0 / DEG, cb: 2.0 / DEG, ..Params::default() }
}

fn pack_peak(nl: NonlinearParams) -> f64 {
    let mut c = chassis(soft_pack(), nl);
    let u = |t: f64| inputs(if t < 0.2 { 0.0 } else { 6.0 * DEG }, 40.0 * KMH, 1.0);
    run(&mut c, u, 0.005, 4.0).iter().map(|(_, y)| y.pack_angle.abs()).fold(0.0, f64::max)
}

#[test]
fn end_stop_holds_the_pack_near_its_stroke() {
    let stroke = Params::default().pack_stroke_max;
    let free = pack_peak(NonlinearParams { stop_stiffness: 0.0, stop_damping: 0.0, ..NonlinearParams::default() });
    assert!(free > 1.5 * stroke, "the test needs a step that overruns the stroke: {} deg", free / DEG);
    let stopped = pack_peak(NonlinearParams::default());
    assert!(stopped > stroke && stopped < stroke + 0.5 * DEG, "peak {} deg", stopped / DEG);
}

#[test]
fn stop_moment_acts_only_past_the_stroke() {
    let p = soft_pack();
    let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
    let u = inputs(0.0, 20.0, 1.0);
    for (psi_b, r_b) in [
        (0.0, 0.3),
        (0.9 * p.pack_stroke_max, 0.5),
        (-0.999 * p.pack_stroke_max, -0.2),
        (1.02 * p.pack_stroke_max, 0.1),
        (-1.03 * p.pack_stroke_max, 0.4),
    ] {
        let mut x = NonlinearState::zeros();
        x[PSIB] = psi_b;
        x[RB] = r_b;
        let y = model.outputs(&x, &u);
        let mounts = p.kb * psi_b + p.cb * r_b;
        let inside = psi_b.abs() <= p.pack_stroke_max;
        assert_eq!(y.stop_contact, !inside);
        let indicators = model.event_indicators(&x);
        assert_eq!(indicators.iter().all(|&z| z > 0.0), inside);
        if inside {
            assert_eq!(y.pack_moment, mounts);
        } else {
            // Restoring: pushes the pack back towards the stroke.
            let extra = y.pack_moment - mounts;
            assert!(extra * psi_b > 0.0 && extra.abs() > 1e3, "psi_b {psi_b}: stop moment {extra}");
        }
    }
}

/// Parameter sets and points for the derivative tests: cornering, past the friction limit, in
/// stop contact, with pack offsets, locked, below vxLow.
fn derivative_cases() -> Vec<(Params, NonlinearInputs, NonlinearState)> {
    let base = Params::default();
    let offsets = Params { e1: 0.2, e2: -0.07, ..base };
    let state = |v: [f64; NX]| NonlinearState::from(v);
    vec![
        (base, inputs(0.03, 25.0, 1.0), state([0.4, 0.2, -0.1, 0.03, -0.02, -0.015, 4.0, 10.0, 3.0, 0.4])),
        (base, inputs(0.1, 20.0, 0.6), state([-1.5, 0.6, 0.3, -0.05, -0.25, -0.3, 6.5, 0.0, 0.0, 1.2])),
        (
            base,
            inputs(0.05, 11.0, 0.9),
            state([0.7, 0.5, 0.3, base.pack_stroke_max + 0.002, -0.05, -0.04, 7.0, 2.0, 1.0, 0.2]),
        ),
        (offsets, inputs(-0.04, 30.0, 1.2), state([0.3, -0.3, 0.4, 0.12, 0.03, 0.02, -5.0, 0.0, 0.0, -0.7])),
        (
            Params { pack_locked: true, ..offsets },
            inputs(0.02, 18.0, 0.8),
            state([0.2, 0.1, 0.0, 0.0, -0.01, -0.02, 2.0, 0.0, 0.0, 0.0]),
        ),
        (base, inputs(0.3, 0.3, 1.0), state([0.05, 0.1, 0.02, 0.01, 0.02, 0.01, 0.5, 0.0, 0.0, 0.0])),
    ]
}

#[test]
fn dual_derivatives_match_central_differences() {
    for (p, u, x) in derivative_cases() {
        let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
        let (jx, ju) = model.jacobian(&x, &u);
        let f = |x: &NonlinearState, u: &NonlinearInputs| model.derivatives(x, u);
        for j in 0..NX + NU {
            let h = 1e-6 * if j < NX { x[j].abs().max(1.0) } else { 1.0 };
            let (mut xp, mut xm, mut up, mut um) = (x, x, u, u);
            match j {
                j if j < NX => {
                    xp[j] += h;
                    xm[j] -= h;
                }
                j if j == NX => {
                    up.delta += h;
                    um.delta -= h;
                }
                j if j == NX + 1 => {
                    up.vx += h;
                    um.vx -= h;
                }
                _ => {
                    up.mu += h;
                    um.mu -= h;
                }
            }
            let numeric = (f(&xp, &up) - f(&xm, &um)) / (2.0 * h);
            let exact = if j < NX { jx.column(j).into_owned() } else { ju.column(j - NX).into_owned() };
            for i in 0..NX {
                let scale = numeric[i].abs().max(exact[i].abs()).max(1e-3);
                assert!(
                    (exact[i] - numeric[i]).abs() < 1e-5 * scale,
                    "{u:?} d f{i} / d{j}: dual {} vs central difference {}",
                    exact[i],
                    numeric[i]
                );
            }
        }
        // Outputs along a mixed direction.
        let dx = NonlinearState::from_fn(|i, _| 0.3 + 0.1 * i as f64);
        let du = [0.2, 0.7, -0.4];
        let (_, dual) = model.directional_derivative(&x, &u, &dx, du);
        let h = 1e-7;
        let shifted =
            |s: f64| model.outputs(&(x + dx * s), &inputs(u.delta + s * du[0], u.vx + s * du[1], u.mu + s * du[2]));
        let (yp, ym) = (shifted(h), shifted(-h));
        let pairs = [
            ("ay", dual.lateral_acceleration, yp.lateral_acceleration, ym.lateral_acceleration),
            ("sideslip", dual.sideslip, yp.sideslip, ym.sideslip),
            ("front force", dual.axle_forces[0], yp.axle_forces[0], ym.axle_forces[0]),
            ("rear force", dual.axle_forces[1], yp.axle_forces[1], ym.axle_forces[1]),
            ("load FL", dual.wheel_loads[0], yp.wheel_loads[0], ym.wheel_loads[0]),
            ("load RR", dual.wheel_loads[3], yp.wheel_loads[3], ym.wheel_loads[3]),
            ("pack moment", dual.pack_moment, yp.pack_moment, ym.pack_moment),
        ];
        for (name, d, plus, minus) in pairs {
            let numeric = (plus - minus) / (2.0 * h);
            let scale = numeric.abs().max(1e-3);
            assert!((d.eps[0] - numeric).abs() < 1e-5 * scale, "{u:?} {name}: dual {} vs {numeric}", d.eps[0]);
        }
    }
}

#[test]
fn pack_equations_satisfy_newton_euler_with_offsets() {
    let p = Params { e1: 0.3, e2: 0.15, ..Params::default() };
    let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
    let (vx, vy, r, rb, psib) = (15.0, 1.2, 0.4, -0.7, 0.5);
    let (lateral, yaw, pack) = (3000.0, -1500.0, 200.0);
    let [dvy, dr, drb] = model.accelerations(vx, vy, r, rb, psib, lateral, yaw, pack);
    let (s, c) = psib.sin_cos();
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let perp = |a: [f64; 2]| [-a[1], a[0]];
    // Pack centre relative to O in body axes and its derivatives relative to the body.
    let rho = [p.e1 + p.e2 * c, p.e2 * s];
    let rho_dot = [-p.e2 * s * rb, p.e2 * c * rb];
    let rho_ddot = [-p.e2 * s * drb - p.e2 * c * rb * rb, p.e2 * c * drb - p.e2 * s * rb * rb];
    let a_o = [-r * vy, dvy + r * vx];
    let (j_dot, j_rho) = (perp(rho_dot), perp(rho));
    let a_pack: [f64; 2] =
        std::array::from_fn(|k| a_o[k] + rho_ddot[k] + 2.0 * r * j_dot[k] + dr * j_rho[k] - r * r * rho[k]);
    let mv = p.m - p.mb;
    let scale = 3000.0;
    assert!((mv * a_o[1] + p.mb * a_pack[1] - lateral).abs() < 1e-9 * scale, "lateral balance");
    let yaw_balance = (p.iz - p.izb) * dr + p.izb * (dr + drb) + p.mb * cross(rho, a_pack);
    assert!((yaw_balance - yaw).abs() < 1e-9 * scale, "yaw about O: {yaw_balance} vs {yaw}");
    let arm = [rho[0] - p.e1, rho[1]];
    let pack_balance = p.izb * (dr + drb) + p.mb * cross(arm, a_pack);
    assert!((pack_balance - pack).abs() < 1e-9 * scale, "pack about its bearing: {pack_balance} vs {pack}");
}

#[test]
fn linearisation_at_the_origin_is_the_linear_model_with_offsets() {
    for p in [Params { e1: 0.2, e2: -0.07, ..Params::default() }, Params { e1: -0.4, e2: 0.3, ..Params::default() }] {
        let vx = 20.0;
        let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
        let u = inputs(0.0, vx, 1.0);
        let (jx, ju) = model.jacobian(&NonlinearState::zeros(), &u);
        // With the tyre lag removed (slip = its kinematic value) the chain rule through the slip
        // gives the linear model's A and B.
        let ud = InputsOf { delta: Dual::<3>::variable(0.0, 2), vx: Dual::cst(vx), mu: Dual::cst(1.0) };
        let slip = model.kinematic_slip(Dual::variable(0.0, 0), Dual::variable(0.0, 1), &ud);
        let linear = continuous_system(&p, vx).unwrap();
        for i in 0..4 {
            let through_slip = |k: usize| jx[(i, ALPHA_F)] * slip[0].eps[k] + jx[(i, ALPHA_R)] * slip[1].eps[k];
            let mut a_row = [jx[(i, VY)], jx[(i, R)], jx[(i, RB)], jx[(i, PSIB)]];
            a_row[0] += through_slip(0);
            a_row[1] += through_slip(1);
            let b = ju[(i, 0)] + through_slip(2);
            for (j, got) in a_row.iter().enumerate() {
                let expected = linear.a[(i, j)];
                assert!((got - expected).abs() < 1e-9 * expected.abs().max(1.0), "A[{i},{j}] {got} vs {expected}");
            }
            assert!((b - linear.b[i]).abs() < 1e-9 * linear.b[i].abs().max(1.0), "B[{i}] {b} vs {}", linear.b[i]);
        }
    }
}

/// A damped oscillator as an ODE, x = [position, velocity], x'' + 2 zeta w x' + w^2 x = 0.
struct Oscillator {
    w: f64,
    zeta: f64,
}

impl OdeSystem<2> for Oscillator {
    fn key(&self) -> [f64; 4] {
        [self.w, self.zeta, 0.0, 0.0]
    }
    fn rhs(&self, x: &nalgebra::SVector<f64, 2>) -> nalgebra::SVector<f64, 2> {
        nalgebra::SVector::<f64, 2>::new(x[1], -2.0 * self.zeta * self.w * x[1] - self.w * self.w * x[0])
    }
}

#[test]
fn integrator_meets_its_tolerance_on_a_damped_oscillator() {
    let (w, zeta) = (2.0 * PI * 1.5, 0.1);
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let mut errors = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        let mut ode = Dopri5::new(rtol, nalgebra::SVector::<f64, 2>::new(1.0, w));
        let mut x = nalgebra::SVector::<f64, 2>::new(1.0, 0.0);
        let mut worst: f64 = 0.0;
        for k in 1..=300 {
            ode.advance(&Oscillator { w, zeta }, &mut x, 0.01).unwrap();
            worst = worst.max((x[0] - exact(k as f64 * 0.01)).abs());
        }
        assert!(worst < 100.0 * rtol, "rtol {rtol}: error {worst}");
        errors.push(worst);
    }
    assert!(errors[2] < errors[1] && errors[1] < errors[0], "{errors:?}");
}

#[test]
fn a_subnormal_first_span_leaves_no_step_size_that_later_spans_underflow_on() {
    // fmi2DoStep accepts h = 5e-324: the first step is the span itself, and its successor is
    // proposed at ten times that, far below the underflow limit of any normal span.
    let (w, zeta) = (2.0 * PI * 1.5, 0.1);
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin());
    let rtol = 1e-8;
    let mut ode = Dopri5::new(rtol, nalgebra::SVector::<f64, 2>::new(1.0, w));
    let mut x = nalgebra::SVector::<f64, 2>::new(1.0, 0.0);
    ode.advance(&Oscillator { w, zeta }, &mut x, 5e-324).unwrap();
    let mut worst: f64 = 0.0;
    for k in 1..=300 {
        ode.advance(&Oscillator { w, zeta }, &mut x, 0.01).unwrap_or_else(|e| panic!("span {k}: {e}"));
        worst = worst.max((x[0] - exact(k as f64 * 0.01)).abs());
    }
    assert!(worst < 100.0 * rtol, "error {worst}");
}

/// A ball that flies at speed -1 from x = 1 onto a stiff, undamped floor at x = 0 and bounces
/// back, x'' = k max(-x, 0); the kink at contact is given to the integrator as its switching
/// function (or not).
struct Bounce {
    k: f64,
    located: bool,
}

impl OdeSystem<2> for Bounce {
    fn key(&self) -> [f64; 4] {
        [self.k, 0.0, 0.0, 0.0]
    }
    fn rhs(&self, x: &nalgebra::SVector<f64, 2>) -> nalgebra::SVector<f64, 2> {
        nalgebra::SVector::<f64, 2>::new(x[1], self.k * (-x[0]).max(0.0))
    }
    fn switching(&self, x: &nalgebra::SVector<f64, 2>) -> f64 {
        if self.located {
            x[0]
        } else {
            1.0
        }
    }
}

#[test]
fn integrator_cuts_its_steps_at_a_kink_it_is_told_of() {
    // Contact from t = 1 to 1 + pi / sqrt(k) (half a period on the spring), then flight at +1:
    // x(t) = t - 1 - pi / sqrt(k) afterwards, exactly.
    let k = 1e4;
    let contact = PI / k.sqrt();
    let run = |located: bool, rtol: f64| {
        let mut ode = Dopri5::new(rtol, nalgebra::SVector::<f64, 2>::new(1.0, 1.0));
        let mut x = nalgebra::SVector::<f64, 2>::new(1.0, -1.0);
        for _ in 0..30 {
            ode.advance(&Bounce { k, located }, &mut x, 0.1).unwrap();
        }
        ((x[0] - (3.0 - 1.0 - contact)).abs().max((x[1] - 1.0).abs()), ode.statistics())
    };
    let (located, with) = run(true, 1e-9);
    let (straddled, without) = run(false, 1e-9);
    println!("bounce at rtol 1e-9: error {located:e} located ({with:?}), {straddled:e} straddled ({without:?})");
    assert!(located < 1e-7, "located: {located:e}");
    assert!(located < 0.1 * straddled, "the location is what makes it accurate: {located:e} vs {straddled:e}");
}

/// dx/dt = x^2 from x = 1 blows up at t = 1.
struct Blowup;

impl OdeSystem<1> for Blowup {
    fn key(&self) -> [f64; 4] {
        [0.0; 4]
    }
    fn rhs(&self, x: &nalgebra::SVector<f64, 1>) -> nalgebra::SVector<f64, 1> {
        x.component_mul(x)
    }
}

#[test]
fn integrator_reports_a_step_it_cannot_take_and_keeps_the_state() {
    let mut ode = Dopri5::new(1e-8, nalgebra::SVector::<f64, 1>::new(1.0));
    ode.set_max_steps(10_000);
    let mut x = nalgebra::SVector::<f64, 1>::new(1.0);
    let err = ode.advance(&Blowup, &mut x, 2.0).unwrap_err();
    assert_eq!(x[0], 1.0, "state unchanged after {err}");
    assert!(!err.to_string().is_empty());
}

/// Step steer (a held step at t = 0.5 s, so every communication grid sees the same input) and
/// the outputs on a 50 ms grid.
fn step_steer_record(p: Params, u_final: NonlinearInputs, h: f64, tolerance: f64) -> Vec<[f64; 6]> {
    let mut c = NonlinearChassis::new(p, NonlinearParams::default(), tolerance).unwrap();
    let per_sample = (0.05 / h).round() as usize;
    let u = |t: f64| if t < 0.5 - 1e-12 { NonlinearInputs { delta: 0.0, ..u_final } } else { u_final };
    let mut out = Vec::new();
    for k in 0..(4.0 / h).round() as usize {
        let t = k as f64 * h;
        c.step(u(t), h).unwrap();
        if (k + 1) % per_sample == 0 {
            let y = c.outputs(u(t));
            out.push([y.yaw_rate, y.sideslip, y.lateral_acceleration, y.pack_angle, y.pose[0], y.pose[1]]);
        }
    }
    out
}

#[test]
fn result_does_not_depend_on_the_communication_step() {
    let cases = [
        (Params::default(), inputs(2.0 * DEG, 100.0 * KMH, 1.0)),
        // Through an end-stop contact and past the friction limit.
        (soft_pack(), inputs(8.0 * DEG, 40.0 * KMH, 0.8)),
    ];
    for (p, u) in cases {
        // The reference: a much tighter tolerance on the coarsest grid.
        let reference = step_steer_record(p, u, 0.05, 1e-12);
        for h in [0.0005, 0.001, 0.01, 0.05] {
            let record = step_steer_record(p, u, h, DEFAULT_TOLERANCE);
            for s in 0..6 {
                let signal = || reference.iter().map(|v| v[s]);
                let range = signal().fold(f64::MIN, f64::max) - signal().fold(f64::MAX, f64::min);
                let diff = reference.iter().zip(&record).map(|(a, b)| (a[s] - b[s]).abs()).fold(0.0, f64::max);
                assert!(diff <= 1e-6 * range, "{u:?} h {h} signal {s}: difference {diff} over range {range}");
            }
        }
    }
    let stroke = soft_pack().pack_stroke_max;
    let record = step_steer_record(soft_pack(), inputs(8.0 * DEG, 40.0 * KMH, 0.8), 0.05, DEFAULT_TOLERANCE);
    assert!(record.iter().any(|v| v[3].abs() > stroke), "the second case must reach the stop");
    assert!(record.iter().any(|v| v[2].abs() > 0.75 * 0.8 * G), "and run near the friction limit");
}

#[test]
fn a_vanishingly_short_communication_step_is_taken() {
    let mut c = chassis(Params::default(), NonlinearParams::default());
    let u = inputs(2.0 * DEG, 25.0, 1.0);
    c.step(u, 1.0).unwrap();
    let x = *c.state();
    c.step(u, 1e-16).unwrap();
    assert!((c.state() - x).amax() < 1e-14, "{}", c.state() - x);
}

#[test]
fn integrator_keeps_its_step_size_and_first_derivative_between_calls() {
    let mut c = chassis(Params::default(), NonlinearParams::default());
    let u = inputs(2.0 * DEG, 25.0, 1.0);
    c.step(u, 5.0).unwrap();
    let h = c.integrator().next_step_size().unwrap();
    assert!(h > 1e-3, "a settled turn allows long steps: {h}");
    let before = c.integrator().statistics();
    c.step(u, 0.001).unwrap();
    let after = c.integrator().statistics();
    // One internal step of six new evaluations: the first stage came from the last call.
    assert_eq!((after.accepted - before.accepted, after.evaluations - before.evaluations), (1, 6));
}

#[test]
fn standstill_with_steered_wheels_neither_yaws_nor_slides() {
    let mut c = chassis(Params::default(), NonlinearParams::default());
    let u = inputs(0.5, 0.0, 1.0);
    assert!(c.derivatives(u).iter().all(|&v| v == 0.0), "{}", c.derivatives(u));
    run(&mut c, |_| u, 0.01, 2.0);
    assert!(c.state().iter().all(|&v| v == 0.0), "{}", c.state());
}

#[test]
fn a_spinning_or_sliding_car_stays_finite() {
    for (vx, vy, r) in [(20.0, 10.0, 3.0), (0.0, 2.0, 1.0), (0.2, -5.0, -4.0)] {
        let mut c = chassis(Params::default(), NonlinearParams::default());
        let mut x = NonlinearState::zeros();
        x[VY] = vy;
        x[R] = r;
        c.set_state(x);
        let record = run(&mut c, |_| inputs(0.2, vx, 1.0), 0.01, 5.0);
        for (_, y) in &record {
            assert!(y.lateral_acceleration.is_finite() && y.sideslip.is_finite() && y.yaw_rate.is_finite());
        }
        assert!(c.state().iter().all(|v| v.is_finite()), "{}", c.state());
        if vx == 0.0 {
            // Tyre forces only oppose the sliding at rest.
            assert!(c.state()[VY].abs() < vy.abs() && c.state()[R].abs() < r.abs());
        }
    }
}

#[test]
fn wheel_lift_gives_non_negative_loads_that_add_up() {
    let p = Params::default();
    let nl = NonlinearParams { cg_height: 2.0, ..NonlinearParams::default() };
    let model = NonlinearModel::new(p, nl).unwrap();
    for ay in [0.0, 3.0, 9.0, -15.0, 40.0, 1e4] {
        let mut x = NonlinearState::zeros();
        x[AY_LT] = ay;
        x[ALPHA_F] = -0.1;
        let y = model.outputs(&x, &inputs(0.05, 20.0, 1.0));
        assert!(y.wheel_loads.iter().all(|&f| f.is_finite() && f > 0.0), "ay {ay}: {:?}", y.wheel_loads);
        let total: f64 = y.wheel_loads.iter().sum();
        assert!((total / (p.m * G) - 1.0).abs() < 1e-12, "ay {ay}: total {total}");
        assert!(y.axle_forces.iter().all(|f| f.is_finite()) && y.lateral_acceleration.is_finite());
        if ay == 0.0 {
            let front = p.m * G * p.b / p.wheelbase() / 2.0;
            assert!((y.wheel_loads[0] / front - 1.0).abs() < 1e-12);
        }
        if ay >= 40.0 {
            assert!(y.wheel_loads[0] < 0.01 * y.wheel_loads[1], "inner wheel lifts: {:?}", y.wheel_loads);
        }
    }
}

#[test]
fn invalid_parameters_and_inputs_are_refused_with_every_reason() {
    let nl = NonlinearParams {
        cg_height: -1.0,
        mf_shape: [2.5, 1.3],
        load_sensitivity: 1.0,
        relaxation_rear: f64::NAN,
        ..NonlinearParams::default()
    };
    let err = NonlinearChassis::new(Params { m: -1.0, ..Params::default() }, nl, 1e-8).unwrap_err();
    let text = err.to_string();
    for needle in
        ["m = -1", "cgHeight = -1", "C of the front tyres = 2.5", "loadSensitivity = 1", "relaxationRear = NaN"]
    {
        assert!(text.contains(needle), "missing {needle:?} in {text}");
    }
    let mut c = chassis(Params::default(), NonlinearParams::default());
    for u in [inputs(0.0, -1.0, 1.0), inputs(0.0, 10.0, 0.0), inputs(f64::NAN, 10.0, 1.0), inputs(0.0, 10.0, 2.5)] {
        assert!(matches!(c.step(u, 0.01), Err(NonlinearError::InvalidInputs { .. })), "{u:?}");
    }
}

#[test]
fn the_table7_fit_is_valid_and_reaches_table3() {
    let nl = NonlinearParams::table7_fit();
    assert_eq!(nl.validate(), Ok(()));
    // 8 m/s2 at 40 km/h (paper Table 3) on the fitted road: some steer reaches it.
    let best = [9.0, 10.0, 10.5, 11.0, 11.5, 12.0]
        .iter()
        .map(|d| {
            let mut c = chassis(Params { pack_locked: true, ..Params::default() }, nl);
            let u = inputs(d * DEG, 40.0 * KMH, TABLE7_FIT_ROAD_MU);
            c.step(u, 40.0).unwrap();
            c.outputs(u).lateral_acceleration
        })
        .fold(0.0, f64::max);
    assert!(best > 8.0 && best < TABLE7_FIT_ROAD_MU * G, "{best}");
}

#[test]
fn the_pack_torque_is_the_generalised_force_of_the_pack_angle() {
    // At the origin the torque's column of the nonlinear right-hand side is the linear model's
    // P^-1 [0, 0, 1, 0]^T, offsets included; along a direction the dual derivative in the
    // torque matches central differences; and with the torque at zero nothing moves a bit.
    for p in [Params::default(), Params { e1: 0.2, e2: -0.07, ..Params::default() }] {
        let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
        let u = inputs(0.0, 20.0, 1.0);
        let zero = NonlinearState::zeros();
        let h = 1.0;
        let column = (model.derivatives_with_torque(&zero, &u, h) - model.derivatives_with_torque(&zero, &u, -h)) / 2.0;
        let t = crate::model::torque_input(&p).unwrap();
        for i in 0..4 {
            assert!((column[i] - t[i]).abs() < 1e-12 * t.amax(), "T[{i}] {} vs {}", column[i], t[i]);
        }
        for i in 4..NX {
            assert_eq!(column[i], 0.0, "state {i} does not feel the torque directly");
        }
    }
    for (p, u, x) in derivative_cases() {
        let model = NonlinearModel::new(p, NonlinearParams::default()).unwrap();
        let tau = 140.0;
        let (f, _) = model.directional_derivative_with_torque(&x, &u, &NonlinearState::zeros(), [0.0; NU], (tau, 1.0));
        let h = 1e-3;
        let numeric = (model.derivatives_with_torque(&x, &u, tau + h) - model.derivatives_with_torque(&x, &u, tau - h))
            / (2.0 * h);
        for i in 0..NX {
            let scale = numeric[i].abs().max(1e-6);
            assert!(
                (f[i].eps[0] - numeric[i]).abs() < 1e-6 * scale,
                "{u:?} df{i}/dtau: {} vs {}",
                f[i].eps[0],
                numeric[i]
            );
        }
        let (with, without) = (model.derivatives_with_torque(&x, &u, 0.0), model.derivatives(&x, &u));
        assert_eq!(with.map(f64::to_bits), without.map(f64::to_bits));
    }
}
