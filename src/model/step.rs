//! Exact zero-order-hold discretisation: inputs are constant over a communication step, so
//! x(t + h) = Ad x(t) + Bd delta + Td tau with [Ad Bd; 0 1] = exp([A B; 0 0] h) and
//! [Ad Td; 0 1] = exp([A T; 0 0] h) for the pack's actuator torque tau.

use nalgebra::{Matrix4, Matrix5, Matrix6, Vector4};

use super::linear::{ContinuousSystem, R, VY};
use super::Inputs;

/// The discrete system for one step size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteSystem {
    pub ad: Matrix4<f64>,
    pub bd: Vector4<f64>,
    /// The held actuator torque's column; zero from `zero_order_hold`.
    pub td: Vector4<f64>,
}

/// [Ad Bd] = the first four rows of exp([A b; 0 0] h).
fn hold_column(a: &Matrix4<f64>, b: &Vector4<f64>, h: f64) -> (Matrix4<f64>, Vector4<f64>) {
    let mut aug = Matrix5::zeros();
    aug.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
    aug.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * h));
    let e = aug.exp();
    (e.fixed_view::<4, 4>(0, 0).into(), e.fixed_view::<4, 1>(0, 4).into())
}

impl DiscreteSystem {
    /// Discretises `sys` over `h` through the matrix exponential of the augmented system.
    pub fn zero_order_hold(sys: &ContinuousSystem, h: f64) -> Self {
        let (ad, bd) = hold_column(&sys.a, &sys.b, h);
        DiscreteSystem { ad, bd, td: Vector4::zeros() }
    }

    /// As `zero_order_hold`, with the torque column `t` (dx/dt = A x + B delta + t tau). Td
    /// comes from an exponential of its own rather than one 6 x 6 one with both columns: its
    /// norm would change the exponential's scaling and with it the last bits of Ad and Bd, and
    /// a run without torque must stay bit-identical to one of the chassis without actuator.
    pub fn zero_order_hold_with_torque(sys: &ContinuousSystem, t: &Vector4<f64>, h: f64) -> Self {
        let held = Self::zero_order_hold(sys, h);
        let td = if t.iter().all(|&v| v == 0.0) { Vector4::zeros() } else { hold_column(&sys.a, t, h).1 };
        DiscreteSystem { td, ..held }
    }

    pub fn apply(&self, x: &Vector4<f64>, delta: f64) -> Vector4<f64> {
        self.ad * x + self.bd * delta
    }

    /// The step with the torque `tau` held too; exactly `apply` when tau = 0.
    #[inline]
    pub fn apply_with_torque(&self, x: &Vector4<f64>, delta: f64, tau: f64) -> Vector4<f64> {
        let next = self.apply(x, delta);
        if tau == 0.0 {
            next
        } else {
            next + self.td * tau
        }
    }
}

/// The pose over one step of the linear model with the inputs held.
///
/// The heading is exact: psi(t) - psi(0) is the integral of r, and r is the exact zero-order
/// hold solution, so the integral is a row of the same matrix exponential, augmented by one
/// integrating state. The position has no closed form (it needs cos psi along the way); it is
/// Simpson's rule over the step, on the exact vy and psi at the start, the middle and the end,
/// an error of O(h^5) per step (h^4 over a run). The four dynamic states are not touched:
/// their step stays the one `DiscreteSystem` of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseHold {
    /// x(h/2) = ad_half x(0) + bd_half delta.
    ad_half: Matrix4<f64>,
    bd_half: Vector4<f64>,
    /// The integral of r over [0, tau] is heading.dot(x(0)) + heading_delta delta; tau = h, h/2.
    heading: [(Vector4<f64>, f64); 2],
    /// The actuator torque's share: x(h/2) gains td_half tau, the integrals of r over h and
    /// h/2 gain heading_torque[0] tau and heading_torque[1] tau.
    td_half: Vector4<f64>,
    heading_torque: [f64; 2],
}

/// exp of z = [x, u, integral of r] with dz/dt = [A x + b u, 0, r] over `tau`.
fn heading_hold(a: &Matrix4<f64>, b: &Vector4<f64>, tau: f64) -> Matrix6<f64> {
    let mut aug = Matrix6::zeros();
    aug.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * tau));
    aug.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * tau));
    aug[(5, R)] = tau;
    aug.exp()
}

impl PoseHold {
    pub fn new(sys: &ContinuousSystem, h: f64) -> Self {
        let (full, half) = (heading_hold(&sys.a, &sys.b, h), heading_hold(&sys.a, &sys.b, 0.5 * h));
        let heading = |e: &Matrix6<f64>| (Vector4::new(e[(5, 0)], e[(5, 1)], e[(5, 2)], e[(5, 3)]), e[(5, 4)]);
        PoseHold {
            ad_half: half.fixed_view::<4, 4>(0, 0).into(),
            bd_half: half.fixed_view::<4, 1>(0, 4).into(),
            heading: [heading(&full), heading(&half)],
            td_half: Vector4::zeros(),
            heading_torque: [0.0; 2],
        }
    }

    /// As `new`, with the torque column `t`, from exponentials of their own (see
    /// `DiscreteSystem::zero_order_hold_with_torque`).
    pub fn with_torque(sys: &ContinuousSystem, t: &Vector4<f64>, h: f64) -> Self {
        let hold = Self::new(sys, h);
        if t.iter().all(|&v| v == 0.0) {
            return hold;
        }
        let (full, half) = (heading_hold(&sys.a, t, h), heading_hold(&sys.a, t, 0.5 * h));
        PoseHold { td_half: half.fixed_view::<4, 1>(0, 4).into(), heading_torque: [full[(5, 4)], half[(5, 4)]], ..hold }
    }

    /// The pose [X, Y, psi] after the step from `x0` to `x1` (the exact end state) with `inputs`
    /// and the actuator torque `tau` held over the step (tau = 0 costs nothing more).
    /// `trig` = [psi, sin psi, cos psi] of the last call's end, reused when the heading is
    /// still that one, so that a step costs no transcendental function in the usual case.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &self,
        pose: [f64; 3],
        trig: &mut [f64; 3],
        x0: &Vector4<f64>,
        x1: &Vector4<f64>,
        inputs: Inputs,
        tau: f64,
        h: f64,
    ) -> [f64; 3] {
        let Inputs { delta, vx } = inputs;
        let turned = |(row, d): &(Vector4<f64>, f64), torque: f64| {
            let r = row.dot(x0) + d * delta;
            if tau == 0.0 {
                r
            } else {
                r + torque * tau
            }
        };
        let (half, full) =
            (turned(&self.heading[1], self.heading_torque[1]), turned(&self.heading[0], self.heading_torque[0]));
        if trig[0] != pose[2] {
            let (s, c) = pose[2].sin_cos();
            *trig = [pose[2], s, c];
        }
        let (s0, c0) = (trig[1], trig[2]);
        let rotated = |d: f64| {
            let (sd, cd) = small_sin_cos(d);
            (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
        };
        let (sm, cm) = rotated(half);
        let (s1, c1) = rotated(full);
        let mid = self.ad_half * x0 + self.bd_half * delta;
        let mid = if tau == 0.0 { mid } else { mid + self.td_half * tau };
        // dX/dt = vx cos psi - vy sin psi, dY/dt = vx sin psi + vy cos psi (as pose_rate).
        let rate = |vy: f64, s: f64, c: f64| [vx * c - vy * s, vx * s + vy * c];
        let (r0, rm, r1) = (rate(x0[VY], s0, c0), rate(mid[VY], sm, cm), rate(x1[VY], s1, c1));
        let w = h * (1.0 / 6.0);
        let psi = pose[2] + full;
        *trig = [psi, s1, c1];
        [pose[0] + w * (r0[0] + 4.0 * rm[0] + r1[0]), pose[1] + w * (r0[1] + 4.0 * rm[1] + r1[1]), psi]
    }
}

/// sin and cos of an angle; by their Taylor series for the small turns of one step (to below
/// 1e-17 for |d| < 0.05, where the series' next terms are d^11 / 11! and d^10 / 10!).
#[inline]
fn small_sin_cos(d: f64) -> (f64, f64) {
    if d.abs() >= 0.05 {
        return d.sin_cos();
    }
    // Horner with the coefficients as constants: multiplications only, no division on the
    // step path.
    const S: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0];
    const C: [f64; 5] = [-1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0];
    let d2 = d * d;
    let sin = d + d * d2 * (S[0] + d2 * (S[1] + d2 * (S[2] + d2 * S[3])));
    let cos = 1.0 + d2 * (C[0] + d2 * (C[1] + d2 * (C[2] + d2 * (C[3] + d2 * C[4]))));
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_first_order_lag_matches_the_analytic_solution() {
        // dx/dt = -k x + k u: x(h) = x0 e^{-kh} + u (1 - e^{-kh}).
        let k = 3.7;
        let mut a = Matrix4::zeros();
        a[(0, 0)] = -k;
        let mut b = Vector4::zeros();
        b[0] = k;
        let d = DiscreteSystem::zero_order_hold(&ContinuousSystem { a, b }, 0.25);
        let x = d.apply(&Vector4::new(2.0, 0.0, 0.0, 0.0), 0.5);
        let expected = 2.0 * (-k * 0.25f64).exp() + 0.5 * (1.0 - (-k * 0.25f64).exp());
        assert!((x[0] - expected).abs() < 1e-15, "{} vs {expected}", x[0]);
    }

    #[test]
    fn pose_of_a_steady_turn_is_the_circle() {
        // r constant (A = 0, state r = w): psi = w t exactly and X, Y on the circle of radius
        // vx / w, to Simpson's error bound t h^4 max|f| / 2880 with f <= vx w^4.
        let (vx, w, h) = (20.0, 0.3, 0.1);
        let hold = PoseHold::new(&ContinuousSystem { a: Matrix4::zeros(), b: Vector4::zeros() }, h);
        let x = Vector4::new(0.0, w, 0.0, 0.0);
        let mut pose = [0.0; 3];
        let mut trig = [f64::NAN; 3];
        for _ in 0..50 {
            pose = hold.advance(pose, &mut trig, &x, &x, Inputs { delta: 0.0, vx }, 0.0, h);
        }
        let t = 50.0 * h;
        assert!((pose[2] - w * t).abs() < 1e-13, "{}", pose[2]);
        let (radius, bound) = (vx / w, t * h.powi(4) * vx * w.powi(4) / 2880.0);
        let (ex, ey) = (pose[0] - radius * (w * t).sin(), pose[1] - radius * (1.0 - (w * t).cos()));
        assert!(ex.abs() < bound && ey.abs() < bound, "{ex:e} {ey:e} against {bound:e}");
        assert!(ex.abs() > 0.1 * bound, "the bound is tight enough to catch a first-order rule: {ex:e}");
    }

    #[test]
    fn small_sin_cos_is_sin_cos() {
        for d in [0.0, 1e-9, -3e-4, 0.01, -0.0499, 0.05, 0.3, -2.0] {
            let ((s, c), (es, ec)) = (small_sin_cos(d), d.sin_cos());
            assert!(
                (s - es).abs() <= 2e-16 * es.abs().max(1e-300) + 1e-300 && (c - ec).abs() <= 2.3e-16,
                "{d}: {s} {c}"
            );
        }
    }

    #[test]
    fn undamped_oscillator_rotates_exactly() {
        // psi'' = -w^2 psi from psi = 1 at rest: psi(h) = cos(w h), psi'(h) = -w sin(w h).
        let w = 9.0;
        let mut a = Matrix4::zeros();
        a[(2, 3)] = -w * w;
        a[(3, 2)] = 1.0;
        let d = DiscreteSystem::zero_order_hold(&ContinuousSystem { a, b: Vector4::zeros() }, 0.4);
        let x = d.apply(&Vector4::new(0.0, 0.0, 0.0, 1.0), 0.0);
        assert!((x[3] - (w * 0.4f64).cos()).abs() < 1e-13);
        assert!((x[2] + w * (w * 0.4f64).sin()).abs() < 1e-12);
    }
}
