//! Exact partial derivatives of the state derivatives and of the outputs with respect to the
//! state and the two inputs, from the model's matrices: what an implicit solver of a Modelica
//! tool or a linearising master asks for, without the noise of finite differences.
//! The actuator torque counts among the inputs: d/dtau of the torque the actuator applies.

use super::linear::{slip_speed, PSIB, R, RB, VY};
use super::{Chassis, Inputs, ModelError, State};

/// The partial derivatives of one quantity at the current state and inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gradient {
    /// With respect to x = [vy, r, r_b, psi_b].
    pub x: State,
    pub delta: f64,
    pub vx: f64,
    /// With respect to the applied actuator torque tau.
    pub pack_torque: f64,
}

impl Gradient {
    /// A quantity that is the state component `i` itself.
    pub fn of_state(i: usize) -> Self {
        let mut x = State::zeros();
        x[i] = 1.0;
        Gradient { x, delta: 0.0, vx: 0.0, pack_torque: 0.0 }
    }
}

/// du/dvx of the slip speed u = max(vx, vxLow), from above at vx = vxLow.
fn slip_slope(vx: f64, vx_low: f64) -> f64 {
    if vx >= vx_low {
        1.0
    } else {
        0.0
    }
}

impl Chassis {
    /// Of dx_i/dt = (A x + B delta + T tau)_i: row i of A, B_i, (dA/dvx x + dB/dvx delta)_i
    /// and T_i (T does not depend on the speed).
    pub fn derivative_gradient(&mut self, i: usize, inputs: Inputs) -> Result<Gradient, ModelError> {
        let x = self.x;
        let pack_torque = self.torque_column()?[i];
        let slope = self.system_speed_slope(inputs.vx)?;
        let vx = slope.a.row(i).transpose().dot(&x) + slope.b[i] * inputs.delta;
        let sys = self.system(inputs.vx)?;
        Ok(Gradient { x: sys.a.row(i).transpose(), delta: sys.b[i], vx, pack_torque })
    }

    /// Of the actuator power tau r_b (0 when locked).
    pub fn pack_actuator_power_gradient(&self) -> Gradient {
        let mut g = Gradient::of_state(RB) * 0.0;
        if !self.params.pack_locked {
            g.x[RB] = self.pack_torque;
            g.pack_torque = self.x[RB];
        }
        g
    }

    /// Of ay = dvy/dt + vx r.
    pub fn lateral_acceleration_gradient(&mut self, inputs: Inputs) -> Result<Gradient, ModelError> {
        let mut g = self.derivative_gradient(VY, inputs)?;
        g.x[R] += inputs.vx;
        g.vx += self.x[R];
        Ok(g)
    }

    /// Of sideslip = atan2(vy, u).
    pub fn sideslip_gradient(&self, inputs: Inputs) -> Gradient {
        let (vy, u) = (self.x[VY], slip_speed(&self.params, inputs.vx));
        let n = vy * vy + u * u;
        let mut g = Gradient::of_state(VY);
        g.x[VY] = u / n;
        g.vx = -vy / n * slip_slope(inputs.vx, self.params.vx_low);
        g
    }

    /// Of alpha_f = (vy + a r - vx delta) / u.
    pub fn front_slip_gradient(&self, inputs: Inputs) -> Gradient {
        let u = slip_speed(&self.params, inputs.vx);
        let alpha = self.front_slip_angle(inputs);
        let mut x = State::zeros();
        x[VY] = 1.0 / u;
        x[R] = self.params.a / u;
        Gradient {
            x,
            delta: -inputs.vx / u,
            vx: (-inputs.delta - alpha * slip_slope(inputs.vx, self.params.vx_low)) / u,
            pack_torque: 0.0,
        }
    }

    /// Of alpha_r = (vy - b r) / u.
    pub fn rear_slip_gradient(&self, inputs: Inputs) -> Gradient {
        let u = slip_speed(&self.params, inputs.vx);
        let alpha = self.rear_slip_angle(inputs);
        let mut x = State::zeros();
        x[VY] = 1.0 / u;
        x[R] = -self.params.b / u;
        Gradient { x, delta: 0.0, vx: -alpha * slip_slope(inputs.vx, self.params.vx_low) / u, pack_torque: 0.0 }
    }

    /// Of the pack moment Kb psi_b + Cb r_b (0 when locked).
    pub fn pack_moment_gradient(&self) -> Gradient {
        let mut x = State::zeros();
        if !self.params.pack_locked {
            x[PSIB] = self.params.kb;
            x[RB] = self.params.cb;
        }
        Gradient { x, delta: 0.0, vx: 0.0, pack_torque: 0.0 }
    }
}

impl std::ops::Mul<f64> for Gradient {
    type Output = Gradient;

    fn mul(self, k: f64) -> Gradient {
        Gradient { x: self.x * k, delta: self.delta * k, vx: self.vx * k, pack_torque: self.pack_torque * k }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;

    /// Central differences of `f` in each of the six knowns.
    fn numeric(c: &Chassis, inputs: Inputs, f: &dyn Fn(&mut Chassis, Inputs) -> f64) -> Gradient {
        let eval = |dx: State, dd: f64, dv: f64| {
            let mut c = c.clone();
            c.set_state(c.state() + dx);
            f(&mut c, Inputs { delta: inputs.delta + dd, vx: inputs.vx + dv })
        };
        let h = 1e-6;
        let mut g = Gradient::of_state(0) * 0.0;
        for i in 0..4 {
            let mut e = State::zeros();
            e[i] = h;
            g.x[i] = (eval(e, 0.0, 0.0) - eval(-e, 0.0, 0.0)) / (2.0 * h);
        }
        g.delta = (eval(State::zeros(), h, 0.0) - eval(State::zeros(), -h, 0.0)) / (2.0 * h);
        let hv = 1e-6 * inputs.vx.max(1.0);
        g.vx = (eval(State::zeros(), 0.0, hv) - eval(State::zeros(), 0.0, -hv)) / (2.0 * hv);
        g
    }

    fn assert_close(exact: Gradient, numeric: Gradient, what: &str) {
        let scale = exact.x.amax().max(exact.delta.abs()).max(exact.vx.abs()).max(1e-3);
        let err =
            (exact.x - numeric.x).amax().max((exact.delta - numeric.delta).abs()).max((exact.vx - numeric.vx).abs());
        assert!(err < 1e-6 * scale, "{what}: exact {exact:?} vs numeric {numeric:?}");
    }

    #[test]
    fn gradients_match_central_differences() {
        let x = State::new(0.4, 0.15, -0.08, 0.03);
        for params in [
            Params::default(),
            Params { e1: 0.2, e2: -0.07, ..Params::default() },
            Params { pack_locked: true, ..Params::default() },
        ] {
            // Below, well above and just above the low-speed regularisation.
            for vx in [0.3, 27.8, params.vx_low * 1.5] {
                let inputs = Inputs { delta: 0.02, vx };
                let mut c = Chassis::new(params);
                c.set_state(x);
                for i in 0..4 {
                    let g = c.derivative_gradient(i, inputs).unwrap();
                    assert_close(g, numeric(&c, inputs, &|c, i2| c.derivatives(i2).unwrap()[i]), &format!("dx{i}/dt"));
                }
                let g = c.lateral_acceleration_gradient(inputs).unwrap();
                assert_close(g, numeric(&c, inputs, &|c, i2| c.lateral_acceleration(i2).unwrap()), "ay");
                assert_close(c.sideslip_gradient(inputs), numeric(&c, inputs, &|c, i2| c.sideslip(i2.vx)), "sideslip");
                assert_close(
                    c.front_slip_gradient(inputs),
                    numeric(&c, inputs, &|c, i2| c.front_slip_angle(i2)),
                    "alpha_f",
                );
                assert_close(
                    c.rear_slip_gradient(inputs),
                    numeric(&c, inputs, &|c, i2| c.rear_slip_angle(i2)),
                    "alpha_r",
                );
                assert_close(c.pack_moment_gradient(), numeric(&c, inputs, &|c, _| c.pack_moment()), "pack moment");
            }
        }
    }

    #[test]
    fn a_parameter_change_refreshes_the_cached_speed_slope() {
        let inputs = Inputs { delta: 0.02, vx: 20.0 };
        let mut c = Chassis::new(Params::default());
        c.set_state(State::new(0.4, 0.15, -0.08, 0.03));
        c.derivative_gradient(0, inputs).unwrap();
        c.set_params(Params { e1: 0.3, m: 1800.0, ..Params::default() });
        let g = c.derivative_gradient(0, inputs).unwrap();
        assert_close(g, numeric(&c, inputs, &|c, i2| c.derivatives(i2).unwrap()[0]), "after set_params");
    }
}
