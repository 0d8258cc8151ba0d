//! The oscillatable-pack chassis as a dynamical system. Nothing here knows about FMI.
#![forbid(unsafe_code)]

pub mod jacobian;
pub mod linear;
pub mod nonlinear;
pub mod params;
pub mod step;

use nalgebra::{SVector, Vector4};

pub use jacobian::Gradient;
pub use linear::{continuous_system, continuous_system_speed_slope, mass_matrix, torque_input, ContinuousSystem};
pub use params::Params;
pub use step::{DiscreteSystem, PoseHold};

use linear::{PSIB, R, RB, VY};

/// x = [vy, r, r_b, psi_b]: lateral velocity at O, yaw rate, pack rate, pack angle.
pub type State = SVector<f64, 4>;

/// What drives the chassis; held constant over a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Front wheel steer angle [rad], positive to the left.
    pub delta: f64,
    /// Longitudinal speed [m/s], >= 0.
    pub vx: f64,
}

/// Why the model cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The mass matrix is not positive definite: the parameters were not validated.
    SingularMassMatrix,
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::SingularMassMatrix => {
                write!(f, "the mass matrix is not positive definite: check m, mb, Iz, Izb, e1, e2")
            }
        }
    }
}

/// The chassis: parameters, state and the matrices derived from them.
///
/// The continuous and discrete systems are cached because a co-simulation master steps
/// millions of times with the same speed and step size; they are rebuilt only when vx, the
/// step size or a parameter changes.
#[derive(Debug, Clone)]
pub struct Chassis {
    params: Params,
    x: State,
    continuous: Option<(f64, ContinuousSystem)>,
    discrete: Option<(f64, f64, DiscreteSystem)>,
    /// dA/dvx and dB/dvx: a solver asks for the Jacobian many times at one speed.
    speed_slope: Option<(f64, ContinuousSystem)>,
    /// The pose's step for (vx, h), cached as the discrete system is.
    pose_hold: Option<(f64, f64, PoseHold)>,
    /// [psi, sin psi, cos psi] at the end of the last pose step.
    pose_trig: [f64; 3],
    /// The actuator torque between body and pack [N m], held like the inputs: the torque the
    /// actuator applies, after its limit (see `Params::applied_pack_torque`).
    pack_torque: f64,
    /// T of dx/dt = A x + B delta + T tau (`linear::torque_input`), for the parameters.
    torque_column: Option<Vector4<f64>>,
}

impl Chassis {
    /// A chassis running straight: every state zero.
    pub fn new(params: Params) -> Self {
        Chassis {
            params,
            x: State::zeros(),
            continuous: None,
            discrete: None,
            speed_slope: None,
            pose_hold: None,
            pose_trig: [f64::NAN; 3],
            pack_torque: 0.0,
            torque_column: None,
        }
    }

    /// The torque the actuator applies from now on, held until set again [N m], positive
    /// turning the pack to the left (+z) relative to the body; the body takes the reaction.
    /// It must already be within the limit (the caller clips, see
    /// `Params::applied_pack_torque`); a locked pack ignores it.
    pub fn set_pack_torque(&mut self, tau: f64) {
        self.pack_torque = tau;
    }

    pub fn pack_torque(&self) -> f64 {
        self.pack_torque
    }

    /// T of dx/dt = A x + B delta + T tau, from the cache while the parameters hold.
    pub fn torque_column(&mut self) -> Result<Vector4<f64>, ModelError> {
        if let Some(t) = self.torque_column {
            return Ok(t);
        }
        let t = linear::torque_input(&self.params).ok_or(ModelError::SingularMassMatrix)?;
        self.torque_column = Some(t);
        Ok(t)
    }

    /// The torque's share of dx/dt: T tau, exactly zero (and not computed) without torque.
    fn torque_rate(&mut self) -> Result<Option<Vector4<f64>>, ModelError> {
        if self.pack_torque == 0.0 {
            return Ok(None);
        }
        Ok(Some(self.torque_column()? * self.pack_torque))
    }

    /// Mechanical power of the actuator, tau r_b [W]: positive while it drives the pack,
    /// negative while the pack drives it. The body's rate does not enter: the reaction on the
    /// body turns with the body, so the couple's power is tau (r + r_b) - tau r.
    pub fn pack_actuator_power(&self) -> f64 {
        if self.params.pack_locked {
            0.0
        } else {
            self.pack_torque * self.x[RB]
        }
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Changes parameters; the cached matrices are rebuilt on next use.
    pub fn set_params(&mut self, params: Params) {
        self.params = params;
        self.continuous = None;
        self.discrete = None;
        self.speed_slope = None;
        self.pose_hold = None;
        self.torque_column = None;
    }

    pub fn state(&self) -> &State {
        &self.x
    }

    pub fn set_state(&mut self, x: State) {
        self.x = x;
    }

    /// A and B at speed `vx`, from the cache when vx has not changed.
    #[inline]
    pub fn system(&mut self, vx: f64) -> Result<&ContinuousSystem, ModelError> {
        let fresh = matches!(self.continuous, Some((v, _)) if v == vx);
        if !fresh {
            self.rebuild_system(vx)?;
        }
        Ok(&self.continuous.as_ref().expect("filled above").1)
    }

    /// The cache miss of `system`, out of line so that the hit stays a few instructions.
    #[cold]
    #[inline(never)]
    fn rebuild_system(&mut self, vx: f64) -> Result<(), ModelError> {
        let sys = continuous_system(&self.params, vx).ok_or(ModelError::SingularMassMatrix)?;
        self.continuous = Some((vx, sys));
        Ok(())
    }

    /// dA/dvx and dB/dvx at speed `vx`, from the cache when vx has not changed.
    pub fn system_speed_slope(&mut self, vx: f64) -> Result<&ContinuousSystem, ModelError> {
        if !matches!(self.speed_slope, Some((v, _)) if v == vx) {
            let slope = continuous_system_speed_slope(&self.params, vx).ok_or(ModelError::SingularMassMatrix)?;
            self.speed_slope = Some((vx, slope));
        }
        Ok(&self.speed_slope.as_ref().expect("filled above").1)
    }

    /// dx/dt with the given inputs.
    pub fn derivatives(&mut self, inputs: Inputs) -> Result<State, ModelError> {
        let x = self.x;
        let torque = self.torque_rate()?;
        let sys = self.system(inputs.vx)?;
        let dx = sys.a * x + sys.b * inputs.delta;
        Ok(torque.map_or(dx, |t| dx + t))
    }

    /// Advances the state by `h` with the inputs held (exact zero-order hold).
    #[inline]
    pub fn step(&mut self, inputs: Inputs, h: f64) -> Result<(), ModelError> {
        let fresh = matches!(self.discrete, Some((v, hh, _)) if v == inputs.vx && hh == h);
        if !fresh {
            self.rebuild_discrete(inputs.vx, h)?;
        }
        let d = &self.discrete.as_ref().expect("filled above").2;
        self.x = d.apply_with_torque(&self.x, inputs.delta, self.pack_torque);
        Ok(())
    }

    /// The cache miss of `step` (vx, h or a parameter changed), out of line so that the
    /// step itself stays one matrix-vector product and two comparisons.
    #[cold]
    #[inline(never)]
    fn rebuild_discrete(&mut self, vx: f64, h: f64) -> Result<(), ModelError> {
        let t = self.torque_column()?;
        let sys = *self.system(vx)?;
        self.discrete = Some((vx, h, DiscreteSystem::zero_order_hold_with_torque(&sys, &t, h)));
        Ok(())
    }

    /// `step`, and the pose [X, Y, psi] on the ground carried over the same step (see
    /// [`PoseHold`]); the four states come out exactly as from `step`.
    #[inline]
    pub fn step_with_pose(&mut self, inputs: Inputs, h: f64, pose: &mut [f64; 3]) -> Result<(), ModelError> {
        let x0 = self.x;
        self.step(inputs, h)?;
        if !matches!(self.pose_hold, Some((v, hh, _)) if v == inputs.vx && hh == h) {
            self.rebuild_pose_hold(inputs.vx, h)?;
        }
        let hold = &self.pose_hold.as_ref().expect("filled above").2;
        *pose = hold.advance(*pose, &mut self.pose_trig, &x0, &self.x, inputs, self.pack_torque, h);
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn rebuild_pose_hold(&mut self, vx: f64, h: f64) -> Result<(), ModelError> {
        let t = self.torque_column()?;
        let sys = *self.system(vx)?;
        self.pose_hold = Some((vx, h, PoseHold::with_torque(&sys, &t, h)));
        Ok(())
    }

    pub fn lateral_velocity(&self) -> f64 {
        self.x[VY]
    }

    pub fn yaw_rate(&self) -> f64 {
        self.x[R]
    }

    pub fn pack_rate(&self) -> f64 {
        self.x[RB]
    }

    pub fn pack_angle(&self) -> f64 {
        self.x[PSIB]
    }

    /// Sideslip angle at O; below vxLow it is taken against vxLow, so it stays continuous
    /// and tends to zero at standstill, where it is undefined.
    pub fn sideslip(&self, vx: f64) -> f64 {
        self.x[VY].atan2(linear::slip_speed(&self.params, vx))
    }

    /// Lateral acceleration at O, ay = dvy/dt + vx r, with the inputs that hold now.
    pub fn lateral_acceleration(&mut self, inputs: Inputs) -> Result<f64, ModelError> {
        let x = self.x;
        let torque = self.torque_rate()?;
        let sys = self.system(inputs.vx)?;
        let dvy = sys.a.row(VY).transpose().dot(&x) + sys.b[VY] * inputs.delta;
        let dvy = torque.map_or(dvy, |t| dvy + t[VY]);
        Ok(dvy + inputs.vx * x[R])
    }

    /// Moment of the spring-dampers on the body, Kb psi_b + Cb r_b (paper Eq. 1).
    pub fn pack_moment(&self) -> f64 {
        if self.params.pack_locked {
            0.0
        } else {
            self.params.kb * self.x[PSIB] + self.params.cb * self.x[RB]
        }
    }

    /// Front axle slip angle, (vy + a r - vx delta) / u (positive cornering stiffness convention).
    pub fn front_slip_angle(&self, inputs: Inputs) -> f64 {
        let u = linear::slip_speed(&self.params, inputs.vx);
        (self.x[VY] + self.params.a * self.x[R] - inputs.vx * inputs.delta) / u
    }

    /// Rear axle slip angle, (vy - b r) / u.
    pub fn rear_slip_angle(&self, inputs: Inputs) -> f64 {
        let u = linear::slip_speed(&self.params, inputs.vx);
        (self.x[VY] - self.params.b * self.x[R]) / u
    }

    /// Front axle lateral force, -Caf alpha_f [N].
    pub fn front_lateral_force(&self, inputs: Inputs) -> f64 {
        -self.params.caf * self.front_slip_angle(inputs)
    }

    /// Rear axle lateral force, -Car alpha_r [N].
    pub fn rear_lateral_force(&self, inputs: Inputs) -> f64 {
        -self.params.car * self.rear_slip_angle(inputs)
    }
}

#[cfg(test)]
mod tests;
