//! The scalar types the right-hand side is written over: `f64` for simulation and a
//! forward-mode dual number for exact derivatives from the same code.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the model needs of a number. Comparisons (`re`) look at the value only, so a branch
/// taken by the value is the branch whose derivative the dual carries.
pub trait Scalar:
    Copy
    + std::fmt::Debug
    + PartialEq
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    fn cst(v: f64) -> Self;
    fn re(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn atan(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn sqrt(self) -> Self;

    /// max(self, floor) with the derivative of the larger one.
    fn max_f64(self, floor: f64) -> Self {
        if self.re() >= floor {
            self
        } else {
            Self::cst(floor)
        }
    }
}

impl Scalar for f64 {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// A value and its derivatives in N directions: f(x + sum eps_i e_i) to first order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize> {
    pub re: f64,
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The independent variable number `i` with value `re`.
    pub fn variable(re: f64, i: usize) -> Self {
        let mut eps = [0.0; N];
        eps[i] = 1.0;
        Dual { re, eps }
    }

    /// A value with the given derivatives (a seed direction).
    pub fn seeded(re: f64, eps: [f64; N]) -> Self {
        Dual { re, eps }
    }

    /// The chain rule for a function with value `f` and slope `df` at self.
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut eps = self.eps;
        for e in &mut eps {
            *e *= df;
        }
        Dual { re: f, eps }
    }

    /// The result `re` of a binary operation on self and `o`, its derivative in each direction
    /// `rule(self's, o's)` in that direction.
    #[inline(always)]
    fn combine(self, o: Self, re: f64, rule: impl Fn(f64, f64) -> f64) -> Self {
        let mut eps = self.eps;
        for (e, b) in eps.iter_mut().zip(o.eps) {
            *e = rule(*e, b);
        }
        Dual { re, eps }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.combine(o, self.re + o.re, |a, b| a + b)
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    // The product rule, d(uv) = v du + u dv, adds.
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn mul(self, o: Self) -> Self {
        self.combine(o, self.re * o.re, |a, b| a * o.re + self.re * b)
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        self.combine(o, q, |a, b| (a - q * b) * inv)
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.chain(-self.re, -1.0)
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Dual { re: self.re + o, eps: self.eps }
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: f64) -> Self {
        Dual { re: self.re - o, eps: self.eps }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        self.chain(self.re * o, o)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        self.chain(self.re / o, 1.0 / o)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    fn cst(v: f64) -> Self {
        Dual { re: v, eps: [0.0; N] }
    }
    fn re(self) -> f64 {
        self.re
    }
    fn sin(self) -> Self {
        self.chain(self.re.sin(), self.re.cos())
    }
    fn cos(self) -> Self {
        self.chain(self.re.cos(), -self.re.sin())
    }
    fn atan(self) -> Self {
        self.chain(self.re.atan(), 1.0 / (1.0 + self.re * self.re))
    }
    fn atan2(self, x: Self) -> Self {
        let n = self.re * self.re + x.re * x.re;
        let (dy, dx) = if n > 0.0 { (x.re / n, -self.re / n) } else { (0.0, 0.0) };
        self.combine(x, self.re.atan2(x.re), |a, b| a * dy + b * dx)
    }
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.chain(s, 0.5 / s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(f: impl Fn(Dual<1>) -> Dual<1>, g: impl Fn(f64) -> f64, x: f64) {
        let d = f(Dual::variable(x, 0));
        let h = 1e-6;
        let fd = (g(x + h) - g(x - h)) / (2.0 * h);
        assert!((d.re - g(x)).abs() < 1e-14 * g(x).abs().max(1.0));
        assert!((d.eps[0] - fd).abs() < 1e-7 * fd.abs().max(1.0), "{} vs {fd}", d.eps[0]);
    }

    #[test]
    fn elementary_functions_have_their_derivatives() {
        for x in [-1.7, 0.3, 2.2] {
            check(|d| d.sin() * d.cos() / (d * d + 1.0), |x| x.sin() * x.cos() / (x * x + 1.0), x);
            check(|d| (d * 3.0).atan() - d / 2.0, |x| (3.0 * x).atan() - x / 2.0, x);
            check(|d| (d * d + 0.5).sqrt(), |x| (x * x + 0.5).sqrt(), x);
            check(|d| d.atan2(Dual::cst(0.4) - d), |x| x.atan2(0.4 - x), x);
            check(|d| Dual::cst(0.7).atan2(d), |x| 0.7f64.atan2(x), x);
        }
    }
}
