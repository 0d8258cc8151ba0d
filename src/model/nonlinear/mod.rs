//! The nonlinear mode of the chassis (model-spec section 8): large-angle kinematics, four
//! Magic Formula wheels with friction and load-sensitive cornering stiffness, lateral load
//! transfer, tyre relaxation, the pack's end stop, the full (not linearised) pack equations and
//! the pose. Nothing here knows about FMI.
//!
//! Entry points: [`NonlinearChassis`] (model + state + integrator: `new(params, nl, tolerance)`,
//! `step(inputs, h)`, `outputs(inputs)`, `derivatives(inputs)`, `event_indicators()`,
//! `jacobian(inputs)`, `directional_derivative(inputs, dx, du)`), or [`NonlinearModel`] for the
//! pure functions of (x, u) that a Model Exchange wrapper needs; [`pose_rate`] for either mode.
//!
//! Design choices, and why:
//!
//! - **State** x = [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi] ([`dynamics`]); the
//!   first four mean what they mean in the linear model.
//! - **Algebraic loop** ay -> load transfer -> tyre forces -> ay: *broken by a documented lag*.
//!   The load transfer follows the lateral acceleration of the tyre forces,
//!   (Fyf cos delta + Fyr) / m, through a first-order lag `load_transfer_lag` (state ay_lt),
//!   standing in for the roll dynamics a single-track model does not carry (a real car
//!   transfers load through roll, so some lag is physical). No iteration, exact in steady state,
//!   smooth, and the right-hand side stays one pass (4 Magic Formula wheels per evaluation).
//! - **Wheel-load clamp**: the transfer is clamped smoothly to +-(static wheel load) with
//!   sqrt-based soft max/min of width 2 % of the static wheel load, so loads stay strictly
//!   positive and C-infinity (an error-controlled integrator loses order at a kink) and the axle
//!   keeps its total load when a wheel lifts.
//! - **Low speed**: slip angles are atan2(v_lateral, max(v_longitudinal, vxLow)) in each wheel's
//!   frame and the tyre lag rate uses max(vx, vxLow), as the linear model's `slip_speed`. A car
//!   at rest with steered wheels has no wheel lateral velocity, hence no slip, no force, no yaw.
//! - **Magic Formula** with K(Fz) = K0 (Fz/Fz0)(1 - eps (Fz/Fz0 - 1)), K0 = Caf/2 or Car/2 at the
//!   static wheel load Fz0, so each axle has Table 2's stiffness at its static load; then
//!   B = K / (C mu Fz) has the load cancel and stays finite when a wheel lifts.
//! - **End stop**: spring `stop_stiffness` past the stroke plus a damper engaging over
//!   `stop_damping_onset` of penetration (continuous moment at contact), never pulling.
//! - **Integrator**: Dormand-Prince 5(4), FSAL (also across calls when state and inputs are
//!   unchanged), PI step control, error per state scaled by rtol (|x_i| + nominal_i) in the RMS
//!   norm. A step that crosses either end of the stroke is cut to end just past the contact
//!   (`OdeSystem::switching`): the end stop's moment has a kink there, which the error estimate
//!   of a step straddling it sees only in part. Default rtol [`DEFAULT_TOLERANCE`] = 1e-9 (the
//!   FMU's too): the acceptance asks for independence of the communication step to 1e-6 of each
//!   output's range, through an end-stop contact and past the friction limit. Measured on such
//!   a step steer against the same integrator at 1e-12 (test
//!   `result_does_not_depend_on_the_communication_step`), steps of 0.5 to 50 ms differ by up to
//!   2.7e-6 of the range at rtol 1e-8 (too far) and 4.1e-7 at 1e-9; against an independent
//!   reference, see `TOLERANCE_DEFAULT` in the FMU. A 1 ms communication step of steady
//!   cornering is one internal step (six right-hand sides) at every tolerance from 1e-8 to
//!   1e-11, so a tighter default costs only coarse communication steps and transients.

pub mod dual;
pub mod dynamics;
pub mod integrator;
pub mod params;

use nalgebra::SMatrix;

pub use dual::{Dual, Scalar};
pub use dynamics::{
    pose_rate, InputsOf, NonlinearInputs, NonlinearModel, NonlinearState, Outputs, ALPHA_F, ALPHA_R, AY_LT, NX, PSI,
    PSIB, R, RB, VY, X, Y,
};
pub use integrator::{Dopri5, OdeSystem, Statistics, StepFailure};
pub use params::{NonlinearParams, TABLE7_FIT_ROAD_MU};

use crate::model::Params;

/// Default relative tolerance of the embedded integrator (see the module docs).
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// Number of inputs [delta, vx, mu], the columns of the input Jacobian.
pub const NU: usize = 3;

/// Why the nonlinear chassis cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum NonlinearError {
    /// The parameters do not describe a physical vehicle; every problem found.
    InvalidParameters(Vec<String>),
    /// Inputs outside what the model takes.
    InvalidInputs { delta: f64, vx: f64, mu: f64 },
    /// The integrator could not complete the step; the state is that before the step.
    StepFailed { reason: StepFailure },
}

impl std::fmt::Display for NonlinearError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NonlinearError::InvalidParameters(problems) => write!(f, "invalid parameters: {}", problems.join("; ")),
            NonlinearError::InvalidInputs { delta, vx, mu } => write!(
                f,
                "inputs delta = {delta} rad, vx = {vx} m/s, mu = {mu}: need finite delta, vx >= 0 and mu in (0, 2]"
            ),
            NonlinearError::StepFailed { reason } => {
                write!(f, "the nonlinear chassis could not take the step: {reason}")
            }
        }
    }
}

impl std::error::Error for NonlinearError {}

/// The error scale of each state next to rtol |x_i|: what a change of "one unit" means.
fn nominal_scales() -> NonlinearState {
    NonlinearState::from([1.0, 0.5, 1.0, 0.1, 0.05, 0.05, 5.0, 10.0, 10.0, 1.0])
}

/// The model with its inputs held: the ODE the integrator steps.
struct HeldInputs<'a> {
    model: &'a NonlinearModel,
    inputs: NonlinearInputs,
    pack_torque: f64,
    held: dynamics::Held<f64>,
    on_accept: &'a dyn Fn(f64),
}

impl OdeSystem<NX> for HeldInputs<'_> {
    #[inline]
    fn key(&self) -> [f64; 4] {
        [self.inputs.delta, self.inputs.vx, self.inputs.mu, self.pack_torque]
    }

    #[inline]
    fn rhs(&self, x: &NonlinearState) -> NonlinearState {
        self.model.derivatives_held(x, &self.held)
    }

    fn accepted(&self, t: f64) {
        (self.on_accept)(t)
    }

    /// Zero at either end of the stroke, where the end stop's moment has its kink.
    #[inline]
    fn switching(&self, x: &NonlinearState) -> f64 {
        let [upper, lower] = self.model.event_indicators(x);
        upper * lower
    }
}

/// The nonlinear chassis: model, state and integrator, stepped over communication steps.
#[derive(Debug, Clone)]
pub struct NonlinearChassis {
    model: NonlinearModel,
    x: NonlinearState,
    integrator: Dopri5<NX>,
    /// The actuator torque between body and pack, as applied, held like the inputs [N m].
    pack_torque: f64,
}

impl NonlinearChassis {
    /// Running straight at the origin; `tolerance` is the integrator's relative tolerance.
    pub fn new(params: Params, nl: NonlinearParams, tolerance: f64) -> Result<Self, NonlinearError> {
        if !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(NonlinearError::InvalidParameters(vec![format!("tolerance = {tolerance} must lie in (0, 1)")]));
        }
        Ok(NonlinearChassis {
            model: NonlinearModel::new(params, nl)?,
            x: NonlinearModel::straight_running([0.0; 3]),
            integrator: Dopri5::new(tolerance, nominal_scales()),
            pack_torque: 0.0,
        })
    }

    pub fn model(&self) -> &NonlinearModel {
        &self.model
    }

    /// New parameters with the state and the integrator's step-size history kept (a tunable
    /// parameter changed during the simulation); refused, with nothing changed, when invalid.
    pub fn set_parameters(&mut self, params: Params, nl: NonlinearParams) -> Result<(), NonlinearError> {
        self.model = NonlinearModel::new(params, nl)?;
        self.integrator.forget_derivative();
        Ok(())
    }

    pub fn state(&self) -> &NonlinearState {
        &self.x
    }

    /// Sets the state; the integrator's step-size history is kept (its cached derivative is
    /// dropped automatically because the state differs).
    pub fn set_state(&mut self, x: NonlinearState) {
        self.x = x;
    }

    /// The torque the actuator applies from now on [N m], positive turning the pack to the
    /// left relative to the body, already within its limit; a locked pack ignores it.
    pub fn set_pack_torque(&mut self, tau: f64) {
        self.pack_torque = tau;
    }

    pub fn pack_torque(&self) -> f64 {
        self.pack_torque
    }

    pub fn integrator(&self) -> &Dopri5<NX> {
        &self.integrator
    }

    pub fn integrator_mut(&mut self) -> &mut Dopri5<NX> {
        &mut self.integrator
    }

    /// Advances the state over `h` seconds with `inputs` held. On error the state is unchanged.
    pub fn step(&mut self, inputs: NonlinearInputs, h: f64) -> Result<(), NonlinearError> {
        self.step_observed(inputs, h, &|_| {})
    }

    /// As `step`, telling `on_accept` the end of each accepted internal step, in seconds from
    /// the start of the step (an importer's intermediate update).
    pub fn step_observed(
        &mut self,
        inputs: NonlinearInputs,
        h: f64,
        on_accept: &dyn Fn(f64),
    ) -> Result<(), NonlinearError> {
        NonlinearModel::check_inputs(&inputs)?;
        let held = dynamics::Held::with_torque(InputsOf::from(inputs), self.pack_torque);
        let sys = HeldInputs { model: &self.model, inputs, pack_torque: self.pack_torque, held, on_accept };
        // A failed step leaves the state as it was; the step-size controller's memory too, so
        // that a retry computes what it would have without the failed attempt.
        let history = self.integrator.step_size_history();
        self.integrator.advance(&sys, &mut self.x, h).map_err(|reason| {
            self.integrator.set_step_size_history(history.0, history.1);
            NonlinearError::StepFailed { reason }
        })
    }

    pub fn derivatives(&self, inputs: NonlinearInputs) -> NonlinearState {
        self.model.derivatives_with_torque(&self.x, &inputs, self.pack_torque)
    }

    pub fn outputs(&self, inputs: NonlinearInputs) -> Outputs<f64> {
        self.model.outputs_with_torque(&self.x, &inputs, self.pack_torque)
    }

    /// Zero at end-stop contact, see [`NonlinearModel::event_indicators`].
    pub fn event_indicators(&self) -> [f64; 2] {
        self.model.event_indicators(&self.x)
    }

    /// df/dx and df/du with u = [delta, vx, mu], exact (forward-mode dual numbers).
    pub fn jacobian(&self, inputs: NonlinearInputs) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        self.model.jacobian(&self.x, &inputs)
    }

    /// d(f, outputs) in the direction (dx, du) at the current state and torque, exact.
    pub fn directional_derivative(
        &self,
        inputs: NonlinearInputs,
        dx: &NonlinearState,
        du: [f64; NU],
    ) -> ([Dual<1>; NX], Outputs<Dual<1>>) {
        self.directional_derivative_with_torque(inputs, dx, du, 0.0)
    }

    /// `directional_derivative` with `dtau` the direction of the applied actuator torque.
    pub fn directional_derivative_with_torque(
        &self,
        inputs: NonlinearInputs,
        dx: &NonlinearState,
        du: [f64; NU],
        dtau: f64,
    ) -> ([Dual<1>; NX], Outputs<Dual<1>>) {
        self.model.directional_derivative_with_torque(&self.x, &inputs, dx, du, (self.pack_torque, dtau))
    }
}

impl NonlinearModel {
    /// df/dx and df/du with u = [delta, vx, mu] at (x, u), from one dual evaluation.
    pub fn jacobian(&self, x: &NonlinearState, u: &NonlinearInputs) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
        const N: usize = NX + NU;
        let xd: [Dual<N>; NX] = std::array::from_fn(|i| Dual::variable(x[i], i));
        let ud = InputsOf {
            delta: Dual::variable(u.delta, NX),
            vx: Dual::variable(u.vx, NX + 1),
            mu: Dual::variable(u.mu, NX + 2),
        };
        let (f, _) = self.evaluate(&xd, &ud);
        let dfdx = SMatrix::<f64, NX, NX>::from_fn(|i, j| f[i].eps[j]);
        let dfdu = SMatrix::<f64, NX, NU>::from_fn(|i, j| f[i].eps[NX + j]);
        (dfdx, dfdu)
    }

    /// f and the outputs with their derivatives in the direction (dx, du), du = [delta, vx, mu].
    pub fn directional_derivative(
        &self,
        x: &NonlinearState,
        u: &NonlinearInputs,
        dx: &NonlinearState,
        du: [f64; NU],
    ) -> ([Dual<1>; NX], Outputs<Dual<1>>) {
        self.directional_derivative_with_torque(x, u, dx, du, (0.0, 0.0))
    }

    /// `directional_derivative` at the applied actuator torque `torque.0`, in the direction
    /// `torque.1` of it.
    pub fn directional_derivative_with_torque(
        &self,
        x: &NonlinearState,
        u: &NonlinearInputs,
        dx: &NonlinearState,
        du: [f64; NU],
        torque: (f64, f64),
    ) -> ([Dual<1>; NX], Outputs<Dual<1>>) {
        let xd: [Dual<1>; NX] = std::array::from_fn(|i| Dual::seeded(x[i], [dx[i]]));
        let ud = InputsOf {
            delta: Dual::seeded(u.delta, [du[0]]),
            vx: Dual::seeded(u.vx, [du[1]]),
            mu: Dual::seeded(u.mu, [du[2]]),
        };
        self.evaluate_with_torque(&xd, &ud, Dual::seeded(torque.0, [torque.1]))
    }
}

#[cfg(test)]
mod tests;
