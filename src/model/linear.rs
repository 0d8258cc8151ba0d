//! The linear equations of motion P dx/dt = Q x + R delta (model-spec section 3), solved for
//! dx/dt = A x + B delta, with the low-speed regularisation of model-spec section 6.

use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

use super::params::Params;

/// Indices into the state x = [vy, r, r_b, psi_b].
pub const VY: usize = 0;
pub const R: usize = 1;
pub const RB: usize = 2;
pub const PSIB: usize = 3;

/// dx/dt = A x + B delta for one longitudinal speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousSystem {
    pub a: Matrix4<f64>,
    pub b: Vector4<f64>,
}

/// The speed that divides the tyre slip: vx itself above `vx_low`, `vx_low` below it.
/// Keeps the equations finite at standstill; the dynamic model is untouched above `vx_low`.
pub fn slip_speed(p: &Params, vx: f64) -> f64 {
    vx.max(p.vx_low)
}

/// The symmetric mass matrix P (model-spec section 3), always for the oscillatable chassis.
pub fn mass_matrix(p: &Params) -> Matrix4<f64> {
    let e = p.e1 + p.e2;
    let (mb, e2) = (p.mb, p.e2);
    Matrix4::new(
        p.m,
        mb * e,
        mb * e2,
        0.0, //
        mb * e,
        p.iz + mb * e * e,
        p.izb + mb * e * e2,
        0.0, //
        mb * e2,
        p.izb + mb * e * e2,
        p.izb + mb * e2 * e2,
        0.0, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// The slip speed u = max(vx, vxLow) and du/dvx. At vx = vxLow the derivative from above is
/// taken (1): the regularisation is inactive from there on.
fn slip_speed_and_slope(p: &Params, vx: f64) -> (f64, f64) {
    if vx >= p.vx_low {
        (vx, 1.0)
    } else {
        (p.vx_low, 0.0)
    }
}

/// Q = tyre / u + gyro vx + mount and R = steer vx / u of model-spec section 3, split by how
/// each part depends on the speed, so that Q, R and their derivatives in vx are one formula.
struct SpeedTerms {
    tyre: Matrix4<f64>,
    gyro: Matrix4<f64>,
    mount: Matrix4<f64>,
    steer: Vector4<f64>,
}

fn speed_terms(p: &Params) -> SpeedTerms {
    let e = p.e1 + p.e2;
    let (caf, car, a, b) = (p.caf, p.car, p.a, p.b);
    let yaw_cross = -(a * caf - b * car);
    #[rustfmt::skip]
    let tyre = Matrix4::new(
        -(caf + car), yaw_cross, 0.0, 0.0,
        yaw_cross, -(a * a * caf + b * b * car), 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
    );
    #[rustfmt::skip]
    let gyro = Matrix4::new(
        0.0, -p.m, 0.0, 0.0,
        0.0, -p.mb * e, 0.0, 0.0,
        0.0, -p.mb * p.e2, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
    );
    #[rustfmt::skip]
    let mount = Matrix4::new(
        0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, -p.cb, -p.kb,
        0.0, 0.0, 1.0, 0.0,
    );
    SpeedTerms { tyre, gyro, mount, steer: Vector4::new(caf, a * caf, 0.0, 0.0) }
}

/// Q and R of model-spec section 3 at speed `vx`.
///
/// Below `vx_low` the tyre terms use `slip_speed` in the denominator and the steering enters
/// scaled by vx / slip_speed, i.e. alpha_f = (vy + a r - vx delta) / u: the tyres relax the
/// motion towards the kinematic single-track solution r = vx delta / l, which vanishes at
/// standstill, so a standing car with steered wheels neither yaws nor slides.
fn stiffness_and_input(p: &Params, vx: f64) -> (Matrix4<f64>, Vector4<f64>) {
    let t = speed_terms(p);
    let u = slip_speed(p, vx);
    (t.tyre / u + t.gyro * vx + t.mount, t.steer * (vx / u))
}

/// dQ/dvx and dR/dvx.
fn stiffness_and_input_speed_slope(p: &Params, vx: f64) -> (Matrix4<f64>, Vector4<f64>) {
    let t = speed_terms(p);
    let (u, du) = slip_speed_and_slope(p, vx);
    (-t.tyre * (du / (u * u)) + t.gyro, t.steer * (1.0 / u - vx * du / (u * u)))
}

/// Solves P [A B] = [Q R]; the fixed chassis keeps the 4-vector state with zero pack rows.
fn solve(p: &Params, q: &Matrix4<f64>, r: &Vector4<f64>) -> Option<ContinuousSystem> {
    let pm = mass_matrix(p);
    if p.pack_locked {
        let p2: Matrix2<f64> = pm.fixed_view::<2, 2>(0, 0).into();
        let q2: Matrix2<f64> = q.fixed_view::<2, 2>(0, 0).into();
        let r2 = Vector2::new(r[0], r[1]);
        let chol = p2.cholesky()?;
        let (a2, b2) = (chol.solve(&q2), chol.solve(&r2));
        let mut a = Matrix4::zeros();
        a.fixed_view_mut::<2, 2>(0, 0).copy_from(&a2);
        let b = Vector4::new(b2[0], b2[1], 0.0, 0.0);
        Some(ContinuousSystem { a, b })
    } else {
        let chol = pm.cholesky()?;
        Some(ContinuousSystem { a: chol.solve(q), b: chol.solve(r) })
    }
}

/// The column of P^-1 through which the actuator torque tau between body and pack drives the
/// state: dx/dt = A x + B delta + T tau with P T = [0, 0, 1, 0]^T.
///
/// Why the generalised force is (0, 0, tau, 0) for any offsets e1, e2: tau turns the pack
/// about +z and -tau turns the body, a pure couple, so it does no work on any translation and
/// its virtual work is tau d(psi + psi_b) - tau d(psi) = tau d(psi_b). Only the pack's row
/// (the generalised force of psi_b) receives it; the yaw row of body plus pack does not, as
/// the spring-dampers' moment Kb psi_b + Cb r_b, internal in the same way, enters only that
/// row of Q. The speed does not enter T (P does not depend on it). A locked pack has no psi_b:
/// the torque is internal to one rigid body and T = 0.
pub fn torque_input(p: &Params) -> Option<Vector4<f64>> {
    if p.pack_locked {
        return Some(Vector4::zeros());
    }
    Some(mass_matrix(p).cholesky()?.solve(&Vector4::new(0.0, 0.0, 1.0, 0.0)))
}

/// A and B at speed `vx`, or `None` when P is not positive definite (parameters that
/// `Params::validate` refuses).
///
/// The fixed chassis keeps the 4-vector state with zero pack rows, so both chassis share one
/// stepping code path and the pack outputs are exactly zero when locked.
pub fn continuous_system(p: &Params, vx: f64) -> Option<ContinuousSystem> {
    let (q, r) = stiffness_and_input(p, vx);
    solve(p, &q, &r)
}

/// dA/dvx and dB/dvx at speed `vx` (P does not depend on the speed), for exact partial
/// derivatives with respect to the speed input. At vx = vxLow it is the derivative from above.
pub fn continuous_system_speed_slope(p: &Params, vx: f64) -> Option<ContinuousSystem> {
    let (q, r) = stiffness_and_input_speed_slope(p, vx);
    solve(p, &q, &r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset_vehicle() -> Params {
        Params { e1: 0.2, e2: -0.07, ..Params::default() }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        for p in [Params::default(), offset_vehicle(), Params { e1: -1.0, e2: 0.6, ..Params::default() }] {
            let pm = mass_matrix(&p);
            assert_eq!(pm, pm.transpose());
            let eig = pm.symmetric_eigenvalues();
            assert!(eig.iter().all(|&l| l > 0.0), "eigenvalues {eig}");
        }
    }

    #[test]
    fn design_point_reduces_to_the_papers_equations_21_22() {
        // With e1 = e2 = 0 the rows read m (dvy/dt + vx r) = Fyf + Fyr,
        // Iz dr/dt + Izb drb/dt = a Fyf - b Fyr, Izb (dr/dt + drb/dt) + Cb rb + Kb psib = 0.
        let p = Params::default();
        let vx = 20.0;
        let sys = continuous_system(&p, vx).unwrap();
        let x = Vector4::new(0.3, 0.1, -0.05, 0.02);
        let delta = 0.03;
        let dx = sys.a * x + sys.b * delta;
        let fyf = -p.caf * ((x[VY] + p.a * x[R]) / vx - delta);
        let fyr = -p.car * ((x[VY] - p.b * x[R]) / vx);
        let scale = fyf.abs() + fyr.abs();
        assert!((p.m * (dx[VY] + vx * x[R]) - (fyf + fyr)).abs() < 1e-12 * scale);
        assert!((p.iz * dx[R] + p.izb * dx[RB] - (p.a * fyf - p.b * fyr)).abs() < 1e-12 * scale);
        assert!((p.izb * (dx[R] + dx[RB]) + p.cb * x[RB] + p.kb * x[PSIB]).abs() < 1e-12 * scale);
        assert_eq!(dx[PSIB], x[RB]);
    }

    #[test]
    fn locked_pack_is_the_bicycle_model() {
        let p = Params { pack_locked: true, ..Params::default() };
        let vx = 25.0;
        let sys = continuous_system(&p, vx).unwrap();
        let (m, iz, a, b, cf, cr) = (p.m, p.iz, p.a, p.b, p.caf, p.car);
        // Textbook single-track model with positive cornering stiffnesses.
        let expected_a = [
            [-(cf + cr) / (m * vx), -(a * cf - b * cr) / (m * vx) - vx],
            [-(a * cf - b * cr) / (iz * vx), -(a * a * cf + b * b * cr) / (iz * vx)],
        ];
        for (i, row) in expected_a.iter().enumerate() {
            for (j, expected) in row.iter().enumerate() {
                assert!((sys.a[(i, j)] - expected).abs() < 1e-12 * expected.abs().max(1.0));
            }
        }
        assert!((sys.b[0] - cf / m).abs() < 1e-12 * cf / m);
        assert!((sys.b[1] - a * cf / iz).abs() < 1e-12 * a * cf / iz);
        assert!(sys.a.fixed_rows::<2>(2).iter().all(|&v| v == 0.0));
        assert_eq!((sys.b[2], sys.b[3]), (0.0, 0.0));
    }

    #[test]
    fn low_speed_regularisation_is_continuous_and_inactive_above_vx_low() {
        let p = Params::default();
        let below = continuous_system(&p, p.vx_low * (1.0 - 1e-9)).unwrap();
        let at = continuous_system(&p, p.vx_low).unwrap();
        assert!((below.a - at.a).amax() < 1e-6 * at.a.amax());
        assert!((below.b - at.b).amax() < 1e-6 * at.b.amax());
        // At standstill the steering has no effect.
        let still = continuous_system(&p, 0.0).unwrap();
        assert_eq!(still.b, Vector4::zeros());
        assert!(still.a.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn speed_slope_is_the_derivative_of_the_system() {
        for p in [Params::default(), offset_vehicle(), Params { pack_locked: true, ..Params::default() }] {
            for vx in [0.2, 3.0, 27.8, 60.0] {
                let h = 1e-5 * vx;
                let (up, down) = (continuous_system(&p, vx + h).unwrap(), continuous_system(&p, vx - h).unwrap());
                let slope = continuous_system_speed_slope(&p, vx).unwrap();
                let da = (up.a - down.a) / (2.0 * h);
                let db = (up.b - down.b) / (2.0 * h);
                assert!((slope.a - da).amax() < 1e-6 * da.amax().max(1.0), "vx {vx}: {} vs {da}", slope.a);
                assert!((slope.b - db).amax() < 1e-6 * db.amax().max(1.0), "vx {vx}: {} vs {db}", slope.b);
            }
        }
    }
}
