//! Exact zero-order-hold discretisation: inputs are constant over a communication step, so
//! x(t + h) = Ad x(t) + Bd delta with [Ad Bd; 0 1] = exp([A B; 0 0] h).

use nalgebra::{Matrix4, Matrix5, Vector4};

use super::linear::ContinuousSystem;

/// The discrete system for one step size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteSystem {
    pub ad: Matrix4<f64>,
    pub bd: Vector4<f64>,
}

impl DiscreteSystem {
    /// Discretises `sys` over `h` through the matrix exponential of the augmented system.
    pub fn zero_order_hold(sys: &ContinuousSystem, h: f64) -> Self {
        let mut aug = Matrix5::zeros();
        aug.fixed_view_mut::<4, 4>(0, 0).copy_from(&(sys.a * h));
        aug.fixed_view_mut::<4, 1>(0, 4).copy_from(&(sys.b * h));
        let e = aug.exp();
        DiscreteSystem { ad: e.fixed_view::<4, 4>(0, 0).into(), bd: e.fixed_view::<4, 1>(0, 4).into() }
    }

    pub fn apply(&self, x: &Vector4<f64>, delta: f64) -> Vector4<f64> {
        self.ad * x + self.bd * delta
    }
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
