//! The right-hand side dx/dt = f(x, u) of the nonlinear chassis and its outputs, generic over
//! the scalar type so that f64 simulates and a dual number differentiates the same code.

use nalgebra::SVector;

use super::dual::Scalar;
use super::params::NonlinearParams;
use super::NonlinearError;
use crate::model::Params;

/// Standard gravity (m/s2).
pub const GRAVITY: f64 = 9.80665;

/// Number of states.
pub const NX: usize = 10;

/// Indices into the state. The first four mean what they mean in the linear model.
pub const VY: usize = 0;
pub const R: usize = 1;
pub const RB: usize = 2;
pub const PSIB: usize = 3;
/// Lagged (relaxed) slip angles of the front and rear axle, rad.
pub const ALPHA_F: usize = 4;
pub const ALPHA_R: usize = 5;
/// Lateral acceleration that the lateral load transfer follows (m/s2) (see `load_transfer_lag`).
pub const AY_LT: usize = 6;
/// Pose of O on the ground [m, m, rad].
pub const X: usize = 7;
pub const Y: usize = 8;
pub const PSI: usize = 9;

/// x = [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi].
pub type NonlinearState = SVector<f64, NX>;

/// What drives the nonlinear chassis; held constant over a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearInputs {
    /// Front wheel steer angle (rad), positive to the left.
    pub delta: f64,
    /// Longitudinal speed (m/s), >= 0; held by an implied longitudinal force.
    pub vx: f64,
    /// Road friction coefficient, in (0, 2].
    pub mu: f64,
}

/// Inputs in the scalar type of the evaluation (dual numbers carry their seeds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputsOf<T> {
    pub delta: T,
    pub vx: T,
    pub mu: T,
}

impl From<NonlinearInputs> for InputsOf<f64> {
    fn from(u: NonlinearInputs) -> Self {
        InputsOf { delta: u.delta, vx: u.vx, mu: u.mu }
    }
}

/// Inputs held over a step with the trigonometry of the steer done once.
#[derive(Debug, Clone, Copy)]
pub(super) struct Held<T> {
    inputs: InputsOf<T>,
    sin_delta: T,
    cos_delta: T,
    inverse_mu: T,
    /// The actuator torque between body and pack, as applied (after its limit) [N m].
    pack_torque: T,
}

impl<T: Scalar> Held<T> {
    pub(super) fn new(inputs: InputsOf<T>) -> Self {
        Self::with_torque(inputs, T::cst(0.0))
    }

    pub(super) fn with_torque(inputs: InputsOf<T>, pack_torque: T) -> Self {
        Held {
            inputs,
            sin_delta: inputs.delta.sin(),
            cos_delta: inputs.delta.cos(),
            inverse_mu: T::cst(1.0) / inputs.mu,
            pack_torque,
        }
    }
}

/// What the derivatives and the outputs share.
struct Core<T> {
    loads: [[T; 2]; 2],
    forces: [T; 2],
    lateral: T,
    pack_moment: T,
    r_b: T,
    psi_b: T,
    accelerations: [T; 3],
}

/// Wheel order of the per-wheel outputs.
pub const FRONT_LEFT: usize = 0;
pub const FRONT_RIGHT: usize = 1;
pub const REAR_LEFT: usize = 2;
pub const REAR_RIGHT: usize = 3;

/// Everything a user reads from the chassis at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs<T> {
    pub yaw_rate: T,
    pub pack_angle: T,
    pub pack_rate: T,
    pub lateral_velocity: T,
    /// atan2(vy, max(vx, vxLow)) in rad, as the linear model.
    pub sideslip: T,
    /// dvy/dt + vx r at O (m/s2), with the inputs that hold now (direct feed-through).
    pub lateral_acceleration: T,
    /// Wheel loads in N, order FL, FR, RL, RR; never negative.
    pub wheel_loads: [T; 4],
    /// The lagged slip angles in rad, front then rear (positive cornering stiffness convention).
    pub slip_angles: [T; 2],
    /// Axle lateral forces in N, front (in the wheel plane) then rear.
    pub axle_forces: [T; 2],
    /// Moment of springs, dampers and end stop on the body, positive as Kb psi_b [N m].
    pub pack_moment: T,
    /// The pack touches its end stop.
    pub stop_contact: bool,
    /// X, Y of O in m and heading psi in rad.
    pub pose: [T; 3],
}

/// dX/dt, dY/dt, dpsi/dt of O on the ground from the body-frame velocities; shared by both
/// modes (the linear mode has vy and r too).
#[inline]
pub fn pose_rate<T: Scalar>(vx: T, vy: T, r: T, psi: T) -> [T; 3] {
    let (s, c) = (psi.sin(), psi.cos());
    [vx * c - vy * s, vx * s + vy * c, r]
}

/// The parameters and the constants derived from them, computed once per parameter set so
/// the right-hand side is only arithmetic on the state.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearModel {
    params: Params,
    nl: NonlinearParams,
    /// Per axle [front, rear]:
    /// static load of one wheel (N);
    wheel_load: [f64; 2],
    inverse_wheel_load: [f64; 2],
    /// load moved from the inner to the outer wheel per m/s2 of lateral acceleration [N s2/m];
    transfer: [f64; 2],
    /// width of the smooth clamp of a wheel load at zero (N);
    lift_width: [f64; 2],
    /// K0 / (C Fz0): B = this (1 - eps (Fz/Fz0 - 1)) / mu; finite at zero load [1/rad];
    stiffness_factor: [f64; 2],
    /// 1 / relaxation length [1/m].
    inverse_relaxation: [f64; 2],
}

/// Share of the static wheel load over which the wheel-load clamp at zero is rounded.
const LIFT_WIDTH_SHARE: f64 = 0.02;

impl NonlinearModel {
    /// Checks both parameter sets and derives the constants.
    pub fn new(params: Params, nl: NonlinearParams) -> Result<Self, NonlinearError> {
        let mut problems = params.validate().err().unwrap_or_default();
        problems.extend(nl.validate().err().unwrap_or_default());
        if !problems.is_empty() {
            return Err(NonlinearError::InvalidParameters(problems));
        }
        let l = params.wheelbase();
        let axle_load = [params.m * GRAVITY * params.b / l, params.m * GRAVITY * params.a / l];
        let wheel_load = axle_load.map(|f| 0.5 * f);
        let roll_moment = params.m * nl.cg_height;
        let share = nl.roll_stiffness_front_share;
        let transfer = [share * roll_moment / nl.track_front, (1.0 - share) * roll_moment / nl.track_rear];
        let wheel_stiffness = [0.5 * params.caf, 0.5 * params.car];
        let stiffness_factor = [0, 1].map(|i| wheel_stiffness[i] / (nl.mf_shape[i] * wheel_load[i]));
        Ok(NonlinearModel {
            params,
            nl,
            wheel_load,
            inverse_wheel_load: wheel_load.map(|f| 1.0 / f),
            transfer,
            lift_width: wheel_load.map(|f| LIFT_WIDTH_SHARE * f),
            stiffness_factor,
            inverse_relaxation: [1.0 / nl.relaxation_front, 1.0 / nl.relaxation_rear],
        })
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn nonlinear_params(&self) -> &NonlinearParams {
        &self.nl
    }

    /// The speed that divides slip and sets the tyre lag: max(vx, vxLow), as the linear model.
    #[inline]
    fn slip_speed<T: Scalar>(&self, vx: T) -> T {
        vx.max_f64(self.params.vx_low)
    }

    /// The slip angles the tyres relax towards, from the velocities of the axles.
    ///
    /// The front slip is taken in the wheel's own frame, atan2(v_lateral, v_longitudinal), which
    /// equals atan2(vy + a r, vx) - delta while the wheel rolls forward; a regularised
    /// longitudinal speed max(., vxLow) keeps it finite at standstill, where a steered wheel of a
    /// car at rest has zero lateral velocity and hence no slip (no yaw from steering alone).
    #[inline]
    pub fn kinematic_slip<T: Scalar>(&self, vy: T, r: T, u: &InputsOf<T>) -> [T; 2] {
        self.kinematic_slip_held(vy, r, &Held::new(*u))
    }

    #[inline]
    fn kinematic_slip_held<T: Scalar>(&self, vy: T, r: T, held: &Held<T>) -> [T; 2] {
        let (sd, cd, vx) = (held.sin_delta, held.cos_delta, held.inputs.vx);
        let front_lateral = vy + r * self.params.a;
        let wheel_longitudinal = vx * cd + front_lateral * sd;
        let wheel_lateral = front_lateral * cd - vx * sd;
        let front = wheel_lateral.atan2(self.slip_speed(wheel_longitudinal));
        let rear = (vy - r * self.params.b).atan2(self.slip_speed(vx));
        [front, rear]
    }

    /// The two wheel loads of an axle [left, right] for a lateral acceleration `ay` (> 0 to the
    /// left loads the right wheel).
    ///
    /// The transfer s itself is clamped smoothly to +-(static wheel load F0),
    /// s_c = s - soft_pos(s - F0) + soft_pos(-s - F0): a wheel that lifts carries (almost)
    /// nothing, the axle keeps its total load exactly, and the loads stay C-infinity in ay for
    /// the integrator. The roll moment that a lifted axle cannot carry is dropped (roll-over is
    /// not modelled). Both loads stay strictly positive; at s = 0 they are exactly F0.
    #[inline]
    fn axle_loads<T: Scalar>(&self, axle: usize, ay: T) -> [T; 2] {
        let static_load = self.wheel_load[axle];
        let shift = ay * self.transfer[axle];
        let w2 = self.lift_width[axle] * self.lift_width[axle];
        // left = soft_pos(F0 - s) - soft_pos(-F0 - s) with soft_pos(z) = (z + sqrt(z^2 + w^2)) / 2,
        // right likewise mirrored; the four roots pair up into two.
        let unloaded = -shift + static_load;
        let loaded = shift + static_load;
        let half_difference = ((unloaded * unloaded + w2).sqrt() - (loaded * loaded + w2).sqrt()) * 0.5;
        [half_difference + static_load, -half_difference + static_load]
    }

    /// Magic Formula lateral force of one wheel of `axle` at slip `alpha` and load `fz`.
    ///
    /// With K(Fz) = K0 (Fz/Fz0)(1 - eps (Fz/Fz0 - 1)) and D = mu Fz, B = K / (C D) has the load
    /// cancel, so it is computed without dividing by a load that may approach zero.
    #[inline]
    fn wheel_force<T: Scalar>(&self, axle: usize, alpha: T, fz: T, held: &Held<T>) -> T {
        let eps = self.nl.load_sensitivity;
        let (c, e) = (self.nl.mf_shape[axle], self.nl.mf_curvature[axle]);
        let relative_load = fz * self.inverse_wheel_load[axle];
        let b = (-(relative_load - 1.0) * eps + 1.0) * held.inverse_mu * self.stiffness_factor[axle];
        let mu = held.inputs.mu;
        let ba = b * alpha;
        let phi = ba - (ba - ba.atan()) * e;
        -(mu * fz) * (phi.atan() * c).sin()
    }

    /// Restoring moment of the end stop on the pack (positive pushes psi_b down), zero inside
    /// the stroke. A spring past the stroke plus a damper that engages over
    /// `stop_damping_onset` of penetration, so the moment is continuous at contact; it never
    /// pulls (a stop only pushes).
    #[inline]
    fn stop_moment<T: Scalar>(&self, psi_b: T, r_b: T) -> T {
        let one_side = |penetration: T, rate: T| {
            if penetration.re() <= 0.0 {
                return T::cst(0.0);
            }
            let engagement = penetration / (penetration + self.nl.stop_damping_onset);
            let m = penetration * self.nl.stop_stiffness + rate * engagement * self.nl.stop_damping;
            m.max_f64(0.0)
        };
        let stroke = self.params.pack_stroke_max;
        one_side(psi_b - stroke, r_b) - one_side(-psi_b - stroke, -r_b)
    }

    /// Zero when the pack reaches either end of its stroke: [psi_b,max - psi_b, psi_b + psi_b,max],
    /// both positive inside the stroke. For a Model Exchange master's event detection.
    pub fn event_indicators(&self, x: &NonlinearState) -> [f64; 2] {
        let stroke = self.params.pack_stroke_max;
        [stroke - x[PSIB], x[PSIB] + stroke]
    }

    /// dvy/dt, dr/dt, dr_b/dt from the Lagrangian of the body (mass m - mb, inertia Izv about
    /// O) and the pack (mass mb at e1 + e2 (cos psi_b, sin psi_b) in body axes, inertia Izb),
    /// with vx held by a longitudinal force through O (it does no work on vy, r, psi_b).
    ///
    /// With generalised velocities q = (vy, r, r_b) and w = r + r_b, the pack's centre moves at
    /// (vx - w e2 sin psi_b, vy + r e1 + w e2 cos psi_b) in body axes; the equations are
    /// M(psi_b) dq/dt = forces minus the velocity terms of d/dt(dT/dq) and of the rotating frame.
    /// `lateral` and `yaw` are the tyre force and moment about O in body axes; `pack` is the
    /// generalised moment on psi_b (mounts and stop). A locked pack keeps psi_b = r_b = 0.
    #[allow(clippy::too_many_arguments)]
    pub fn accelerations<T: Scalar>(
        &self,
        vx: T,
        vy: T,
        r: T,
        r_b: T,
        psi_b: T,
        lateral: T,
        yaw: T,
        pack: T,
    ) -> [T; 3] {
        let p = &self.params;
        let (mb, e1, e2) = (p.mb, p.e1, p.e2);
        // psi_b enters only through the pack's own offset e2 (the design point has none).
        let (s, c) = if p.pack_locked || e2 == 0.0 { (T::cst(0.0), T::cst(1.0)) } else { (psi_b.sin(), psi_b.cos()) };
        let r_b = if p.pack_locked { T::cst(0.0) } else { r_b };
        let w = r + r_b;
        let pack_vx = vx - w * s * e2;
        let pack_vy = vy + r * e1 + w * c * e2;
        let along_pack = c * pack_vx + s * pack_vy;
        let momentum_x = vx * p.m - w * s * (mb * e2);

        let m11 = T::cst(p.m);
        let m12 = (c * e2 + e1) * mb;
        let m13 = c * (mb * e2);
        let m22 = (c * (2.0 * e1 * e2) + (e1 * e1 + e2 * e2)) * mb + p.iz;
        let m23 = (c * (e1 * e2) + e2 * e2) * mb + p.izb;
        let m33 = T::cst(p.izb + mb * e2 * e2);

        let f1 = lateral + w * s * r_b * (mb * e2) - r * momentum_x;
        let f2 = yaw + (along_pack * e2 + w * s * (e1 * e2)) * r_b * mb
            - (vx * (r * e1 + w * c * e2) + vy * w * s * e2) * mb;
        if p.pack_locked {
            let det = m11 * m22 - m12 * m12;
            return [(f1 * m22 - f2 * m12) / det, (m11 * f2 - m12 * f1) / det, T::cst(0.0)];
        }
        let f3 = pack - r * along_pack * (mb * e2);
        // Cramer's rule on the symmetric 3x3: cheap, and generic over the scalar.
        let c11 = m22 * m33 - m23 * m23;
        let c12 = m13 * m23 - m12 * m33;
        let c13 = m12 * m23 - m13 * m22;
        let c22 = m11 * m33 - m13 * m13;
        let c23 = m12 * m13 - m11 * m23;
        let c33 = m11 * m22 - m12 * m12;
        let inverse_det = T::cst(1.0) / (m11 * c11 + m12 * c12 + m13 * c13);
        [
            (c11 * f1 + c12 * f2 + c13 * f3) * inverse_det,
            (c12 * f1 + c22 * f2 + c23 * f3) * inverse_det,
            (c13 * f1 + c23 * f2 + c33 * f3) * inverse_det,
        ]
    }

    /// Forces, loads and accelerations at (x, u): what both the derivatives and the outputs need.
    #[inline]
    fn core<T: Scalar>(&self, x: &[T; NX], held: &Held<T>) -> Core<T> {
        let p = &self.params;
        let u = &held.inputs;
        let zero = T::cst(0.0);
        let (vy, r) = (x[VY], x[R]);
        let (r_b, psi_b) = if p.pack_locked { (zero, zero) } else { (x[RB], x[PSIB]) };
        let alpha = [x[ALPHA_F], x[ALPHA_R]];

        let loads = [self.axle_loads(0, x[AY_LT]), self.axle_loads(1, x[AY_LT])];
        let force = |axle: usize| {
            let [left, right] = loads[axle];
            self.wheel_force(axle, alpha[axle], left, held) + self.wheel_force(axle, alpha[axle], right, held)
        };
        let (front, rear) = (force(0), force(1));
        // The front force acts in the wheel plane; its longitudinal part, -Fyf sin delta, is
        // taken up by the implied force that holds vx.
        let front_lateral = front * held.cos_delta;
        let lateral = front_lateral + rear;
        let yaw = front_lateral * p.a - rear * p.b;

        let pack_moment = if p.pack_locked { zero } else { psi_b * p.kb + r_b * p.cb + self.stop_moment(psi_b, r_b) };
        // The actuator's couple is the generalised force tau of psi_b alone, for any e1, e2
        // (see `linear::torque_input`). pack_moment - 0.0 is pack_moment bit for bit (-0.0
        // included), so a run without torque is the chassis without actuator exactly.
        let accelerations =
            self.accelerations(u.vx, vy, r, r_b, psi_b, lateral, yaw, -(pack_moment - held.pack_torque));
        Core { loads, forces: [front, rear], lateral, pack_moment, r_b, psi_b, accelerations }
    }

    #[inline]
    fn derivatives_from<T: Scalar>(&self, x: &[T; NX], held: &Held<T>, core: &Core<T>) -> [T; NX] {
        let u = &held.inputs;
        let slip_speed = self.slip_speed(u.vx);
        let kinematic = self.kinematic_slip_held(x[VY], x[R], held);
        let relax = |axle: usize| (kinematic[axle] - x[ALPHA_F + axle]) * slip_speed * self.inverse_relaxation[axle];
        let pose = pose_rate(u.vx, x[VY], x[R], x[PSI]);
        let [dvy, dr, drb] = core.accelerations;
        [
            dvy,
            dr,
            drb,
            core.r_b,
            relax(0),
            relax(1),
            (core.lateral / self.params.m - x[AY_LT]) / self.nl.load_transfer_lag,
            pose[0],
            pose[1],
            pose[2],
        ]
    }

    fn outputs_from<T: Scalar>(&self, x: &[T; NX], held: &Held<T>, core: &Core<T>) -> Outputs<T> {
        let u = &held.inputs;
        Outputs {
            yaw_rate: x[R],
            pack_angle: core.psi_b,
            pack_rate: core.r_b,
            lateral_velocity: x[VY],
            sideslip: x[VY].atan2(self.slip_speed(u.vx)),
            lateral_acceleration: core.accelerations[0] + u.vx * x[R],
            wheel_loads: [core.loads[0][0], core.loads[0][1], core.loads[1][0], core.loads[1][1]],
            slip_angles: [x[ALPHA_F], x[ALPHA_R]],
            axle_forces: core.forces,
            pack_moment: core.pack_moment,
            stop_contact: core.psi_b.re().abs() > self.params.pack_stroke_max,
            pose: [x[X], x[Y], x[PSI]],
        }
    }

    /// dx/dt and the outputs at (x, u), in one pass that shares the tyre forces.
    pub fn evaluate<T: Scalar>(&self, x: &[T; NX], u: &InputsOf<T>) -> ([T; NX], Outputs<T>) {
        self.evaluate_with_torque(x, u, T::cst(0.0))
    }

    /// `evaluate` with the actuator torque `tau` [N m] between body and pack, as applied.
    pub fn evaluate_with_torque<T: Scalar>(&self, x: &[T; NX], u: &InputsOf<T>, tau: T) -> ([T; NX], Outputs<T>) {
        let held = Held::with_torque(*u, tau);
        let core = self.core(x, &held);
        (self.derivatives_from(x, &held, &core), self.outputs_from(x, &held, &core))
    }

    /// dx/dt at (x, u) in f64.
    #[inline]
    pub fn derivatives(&self, x: &NonlinearState, u: &NonlinearInputs) -> NonlinearState {
        self.derivatives_with_torque(x, u, 0.0)
    }

    /// dx/dt at (x, u) with the actuator torque `tau` [N m] as applied.
    #[inline]
    pub fn derivatives_with_torque(&self, x: &NonlinearState, u: &NonlinearInputs, tau: f64) -> NonlinearState {
        self.derivatives_held(x, &Held::with_torque(InputsOf::from(*u), tau))
    }

    /// dx/dt with the trigonometry of the held steer done once per step.
    #[inline]
    pub(super) fn derivatives_held(&self, x: &NonlinearState, held: &Held<f64>) -> NonlinearState {
        let xa = to_array(x);
        let core = self.core(&xa, held);
        NonlinearState::from(self.derivatives_from(&xa, held, &core))
    }

    /// The outputs at (x, u) in f64.
    pub fn outputs(&self, x: &NonlinearState, u: &NonlinearInputs) -> Outputs<f64> {
        self.outputs_with_torque(x, u, 0.0)
    }

    /// The outputs at (x, u) with the actuator torque `tau` [N m] as applied.
    pub fn outputs_with_torque(&self, x: &NonlinearState, u: &NonlinearInputs, tau: f64) -> Outputs<f64> {
        let held = Held::with_torque(InputsOf::from(*u), tau);
        let xa = to_array(x);
        let core = self.core(&xa, &held);
        self.outputs_from(&xa, &held, &core)
    }

    /// A state at rest in the straight-ahead running condition with the lagged quantities
    /// consistent (all zero), at pose (X, Y, psi).
    pub fn straight_running(pose: [f64; 3]) -> NonlinearState {
        let mut x = NonlinearState::zeros();
        x[X] = pose[0];
        x[Y] = pose[1];
        x[PSI] = pose[2];
        x
    }

    /// Refuses inputs the model cannot take (negative or non-finite speed, friction outside
    /// (0, 2], non-finite steer).
    pub fn check_inputs(u: &NonlinearInputs) -> Result<(), NonlinearError> {
        if !(u.delta.is_finite() && u.vx.is_finite() && u.vx >= 0.0 && u.mu > 0.0 && u.mu <= 2.0) {
            return Err(NonlinearError::InvalidInputs { delta: u.delta, vx: u.vx, mu: u.mu });
        }
        Ok(())
    }
}

#[inline(always)]
pub(crate) fn to_array(x: &NonlinearState) -> [f64; NX] {
    let mut a = [0.0; NX];
    a.copy_from_slice(x.as_slice());
    a
}
