//! The chassis as an FMU model: the variable table's quantities read from and written to
//! the model, input checks, and the validity monitors that tell the user when the linear
//! model is pushed beyond what it can claim.
#![forbid(unsafe_code)]

use crate::model::linear::{PSIB, R, RB, VY};
use crate::model::nonlinear::dynamics::{NonlinearModel, GRAVITY};
use crate::model::nonlinear::integrator::{is_possible_history, FRESH_HISTORY};
use crate::model::nonlinear::{
    pose_rate, Dual, NonlinearChassis, NonlinearError, NonlinearInputs, NonlinearParams, NonlinearState, Outputs,
    ALPHA_F, ALPHA_R, AY_LT, DEFAULT_TOLERANCE, NU, NX, PSI, TABLE7_FIT_ROAD_MU, X, Y,
};
use crate::model::{Chassis, Gradient, Inputs, ModelError, Params};
use crate::variables::{Quantity, DYNAMICS_LINEAR, DYNAMICS_NONLINEAR, TABLE, UNITS};
use fmu_export::fields::{finite, RealFields};
use fmu_export::{ByteReader, DefaultExperiment, FmuError, FmuModel, FmuResult, Notice, Table, Unit, Value};

/// How long a value must stay back within its limit before an excursion counts as over [s of
/// simulated time]: a value chattering around the limit is one excursion, not one per step.
const QUIET_TIME: f64 = 0.1;

/// Edge detector for one validity limit, so a long excursion logs one line, not one a step,
/// and a value that chatters around the limit does not flood the log.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Excursion {
    /// Beyond the limit at the last communication point: the output flag.
    active: bool,
    /// In an excursion that was reported and has not been reported over.
    reported: bool,
    /// Since when the value has been back within the limit, during a reported excursion.
    within_since: Option<f64>,
}

impl Excursion {
    /// Model Exchange: whether `update` at `t` would change the flag or give a notice, so
    /// that the boundary raises a step event for it.
    fn pending(&self, t: f64, beyond: bool) -> bool {
        beyond != self.active
            || match (self.reported, beyond, self.within_since) {
                (true, false, None) => true,
                (true, false, Some(since)) => t - since >= QUIET_TIME,
                _ => false,
            }
    }

    /// After reading a serialized state, which keeps only the flag.
    fn from_flag(active: bool) -> Self {
        Excursion { active, reported: active, within_since: None }
    }

    /// Updates the state at time `t`; returns the notice to give on entering an excursion,
    /// or once the value has been back within the limit for QUIET_TIME (`leaving` gets the
    /// time it came back).
    fn update(
        &mut self,
        t: f64,
        beyond: bool,
        entering: impl FnOnce() -> String,
        leaving: impl FnOnce(f64) -> String,
    ) -> Option<Notice> {
        self.active = beyond;
        match (self.reported, beyond) {
            (false, true) => {
                self.reported = true;
                self.within_since = None;
                Some(Notice::Warning(entering()))
            }
            (true, true) => {
                self.within_since = None;
                None
            }
            (true, false) => {
                let since = *self.within_since.get_or_insert(t);
                if t - since >= QUIET_TIME {
                    self.reported = false;
                    self.within_since = None;
                    Some(Notice::Event(leaving(since)))
                } else {
                    None
                }
            }
            (false, false) => None,
        }
    }
}

/// The structural parameter `dynamics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dynamics {
    Linear,
    Nonlinear,
}

#[derive(Debug, Clone)]
pub struct ChassisFmu {
    /// The linear model. Its parameters are the FMU's in both modes; its state is the FMU's
    /// first four states in the linear mode only.
    chassis: Chassis,
    /// The nonlinear model; its state is the FMU's whole state in the nonlinear mode.
    nonlinear: NonlinearChassis,
    /// The nonlinear mode's own parameters, as set.
    nl: NonlinearParams,
    /// `nonlinear` was built from other parameters than those set: rebuilt before use.
    nonlinear_stale: bool,
    dynamics: Dynamics,
    inputs: Inputs,
    mu: f64,
    /// Linear mode: the pose [X, Y, psi], and the nonlinear mode's three lag states, which
    /// the linear mode holds constant.
    pose: [f64; 3],
    held_lags: [f64; 3],
    /// x0, y0, yaw0.
    pose0: [f64; 3],
    /// The last nonlinear dual pass with its point and direction: fmi2GetDirectionalDerivative
    /// asks for its unknowns one by one with the same seed, and one pass answers them all.
    last_direction: Option<Box<Direction>>,
    stroke: Excursion,
    linear_range: Excursion,
    /// The actuator torque the master asks for, before the limit [N m]; what both models
    /// apply is `Params::applied_pack_torque` of it.
    pack_torque: f64,
    torque_limit: Excursion,
    /// The warning that a torque on a locked pack does nothing has been given.
    locked_torque_warned: bool,
    /// [drawn, returned]: the integrals of max(P, 0) and max(-P, 0) of the actuator power P
    /// [J], summed over communication steps, in Model Exchange over completed integrator steps.
    energy: [f64; 2],
    /// Model Exchange: the actuator at the last completed integrator step (or the start), from
    /// where the next one's energies are summed.
    energy_point: Option<ActuatorPoint>,
    /// fmi2SetupExperiment's start time, where Model Exchange's first energy interval begins.
    start_time: f64,
}

/// The actuator at one instant: time, pack angle, pack rate and applied torque.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ActuatorPoint {
    t: f64,
    psi_b: f64,
    r_b: f64,
    tau: f64,
}

/// The energies [drawn, returned] of an interval over which the applied torque went from
/// `a.tau` to `b.tau` and the pack from (a.psi_b, a.r_b) to (b.psi_b, b.r_b).
///
/// The net work is tau (psi_b,1 - psi_b,0) with the torque held (co-simulation): exact, since
/// psi_b is the integral of r_b and the step's end state is exact in the linear mode, to
/// tolerance in the nonlinear one; with a torque that changed (Model Exchange) the mean torque
/// stands in. While the power tau r_b keeps its sign at both ends the work is all drawn or all
/// returned. When the sign changes, the power is taken as linear over the interval: its
/// triangle after the crossing is one part and the net work's remainder the other, so drawn
/// minus returned stays the net work and only the split errs, by O(h^2) per crossing (two per
/// pack oscillation).
fn step_energies(a: ActuatorPoint, b: ActuatorPoint) -> [f64; 2] {
    let h = b.t - a.t;
    let work = 0.5 * (a.tau + b.tau) * (b.psi_b - a.psi_b);
    let (p0, p1) = (a.tau * a.r_b, b.tau * b.r_b);
    if !((p0 > 0.0 && p1 < 0.0) || (p0 < 0.0 && p1 > 0.0)) {
        return [work.max(0.0), (-work).max(0.0)];
    }
    let after = 0.5 * p1 * (h - h * p0 / (p0 - p1));
    if after < 0.0 {
        let drawn = (work - after).max(0.0);
        [drawn, drawn - work]
    } else {
        let returned = (after - work).max(0.0);
        [returned + work, returned]
    }
}

/// Relative tolerance of the embedded integrator when fmi2SetupExperiment defines none: the
/// model's own default, the loosest decade that keeps the FMU's promise (results independent of
/// the communication step to 1e-6 of each output's range, through end-stop contacts). The
/// integrator ends a step at each contact, so the error follows the tolerance: on
/// tests/nonlinear.rs's run (a 2 deg stroke hit hard) the worst output, packMoment, was 3.1e-6
/// of its range off at 1e-8, 3.1e-7 at 1e-9, 3.1e-8 at 1e-10 and 3.6e-9 at 1e-11. Without the
/// location it was 1.1e-5 at 1e-9, which is why the default was 1e-11 before; 1e-11 now only
/// costs right-hand sides (2.1 times those of 1e-9 on that run at 50 ms steps).
pub const TOLERANCE_DEFAULT: f64 = DEFAULT_TOLERANCE;

/// The loosest relative tolerance the embedded integrator takes. A master's tolerance of 1
/// or more asks for no accuracy at all, and Dopri5's error estimate only bounds the error of
/// a step that changes each state by a small fraction of its scale: looser tolerances are
/// clamped to this one, with a warning. A tighter one than the integrator can meet is taken
/// as asked; the step it cannot take is discarded with the reason.
pub const TOLERANCE_LOOSEST: f64 = 1e-2;

/// The tolerance the integrator runs at for the master's `tolerance` (positive and finite,
/// as the boundary passes it), and the warning when it is not the one asked for.
fn integrator_tolerance(tolerance: Option<f64>) -> (f64, Option<FmuError>) {
    match tolerance {
        None => (TOLERANCE_DEFAULT, None),
        Some(t) if t > TOLERANCE_LOOSEST => (
            TOLERANCE_LOOSEST,
            Some(FmuError::warning(format!(
                "tolerance = {t} is looser than the embedded integrator's loosest relative tolerance, \
                 {TOLERANCE_LOOSEST}: it integrates at {TOLERANCE_LOOSEST}"
            ))),
        ),
        Some(t) => (t, None),
    }
}

/// Positions of the lag states in the state vector, as the linear mode holds them.
const LAGS: [usize; 3] = [ALPHA_F, ALPHA_R, AY_LT];
const POSE: [usize; 3] = [X, Y, PSI];

/// The nonlinear mode's own parameters.
impl RealFields<Quantity> for NonlinearParams {
    fn real_field(&mut self, q: Quantity) -> Option<&mut f64> {
        Some(match q {
            Quantity::CgHeight => &mut self.cg_height,
            Quantity::TrackFront => &mut self.track_front,
            Quantity::TrackRear => &mut self.track_rear,
            Quantity::RollStiffnessFrontShare => &mut self.roll_stiffness_front_share,
            Quantity::MfShapeFront => &mut self.mf_shape[0],
            Quantity::MfShapeRear => &mut self.mf_shape[1],
            Quantity::MfCurvatureFront => &mut self.mf_curvature[0],
            Quantity::MfCurvatureRear => &mut self.mf_curvature[1],
            Quantity::LoadSensitivity => &mut self.load_sensitivity,
            Quantity::RelaxationFront => &mut self.relaxation_front,
            Quantity::RelaxationRear => &mut self.relaxation_rear,
            Quantity::LoadTransferLag => &mut self.load_transfer_lag,
            Quantity::StopStiffness => &mut self.stop_stiffness,
            Quantity::StopDamping => &mut self.stop_damping,
            Quantity::StopDampingOnset => &mut self.stop_damping_onset,
            _ => return None,
        })
    }
}

/// A nonlinear dual pass: at (x, u) in the direction (dx, du), the derivatives' and the
/// outputs' directional derivatives.
#[derive(Debug, Clone)]
struct Direction {
    point: (NonlinearState, NonlinearInputs, f64),
    seed: (NonlinearState, [f64; NU], f64),
    result: ([Dual<1>; NX], Outputs<Dual<1>>),
}

/// Which of [X, Y, psi] an initial-pose parameter sets.
fn pose_slot(q: Quantity) -> usize {
    match q {
        Quantity::X0 => 0,
        Quantity::Y0 => 1,
        _ => 2,
    }
}

/// Where a continuous state of the table sits in the state vector.
fn state_index(q: Quantity) -> Option<usize> {
    Some(match q {
        Quantity::Vy => VY,
        Quantity::YawRate => R,
        Quantity::PackRate => RB,
        Quantity::PackAngle => PSIB,
        Quantity::AlphaFrontLag => ALPHA_F,
        Quantity::AlphaRearLag => ALPHA_R,
        Quantity::AyLoadTransfer => AY_LT,
        Quantity::PoseX => X,
        Quantity::PoseY => Y,
        Quantity::Yaw => PSI,
        _ => return None,
    })
}

/// Where a state derivative of the table sits in the derivative vector.
fn derivative_index(q: Quantity) -> Option<usize> {
    Some(match q {
        Quantity::DerVy => VY,
        Quantity::DerYawRate => R,
        Quantity::DerPackRate => RB,
        Quantity::DerPackAngle => PSIB,
        Quantity::DerAlphaFrontLag => ALPHA_F,
        Quantity::DerAlphaRearLag => ALPHA_R,
        Quantity::DerAyLoadTransfer => AY_LT,
        Quantity::DerX => X,
        Quantity::DerY => Y,
        Quantity::DerYaw => PSI,
        _ => return None,
    })
}

/// The FMI status of a nonlinear step that failed: a step the integrator cannot take is one a
/// master may retry shorter (Discard); anything else is an error of the set-up.
fn step_error(e: NonlinearError, time: f64, h: f64) -> FmuError {
    match e {
        NonlinearError::StepFailed { .. } => FmuError::discard(format!(
            "the step from t = {time} s by {h} s: {e}; the state is kept as at the start of the step (a shorter step may succeed)"
        )),
        other => FmuError::error(other.to_string()),
    }
}

/// The parameters of both modes, the linear model's.
impl RealFields<Quantity> for Params {
    fn real_field(&mut self, q: Quantity) -> Option<&mut f64> {
        Some(match q {
            Quantity::M => &mut self.m,
            Quantity::Mb => &mut self.mb,
            Quantity::Iz => &mut self.iz,
            Quantity::Izb => &mut self.izb,
            Quantity::A => &mut self.a,
            Quantity::B => &mut self.b,
            Quantity::Caf => &mut self.caf,
            Quantity::Car => &mut self.car,
            Quantity::Kb => &mut self.kb,
            Quantity::Cb => &mut self.cb,
            Quantity::Lc => &mut self.lc,
            Quantity::E1 => &mut self.e1,
            Quantity::E2 => &mut self.e2,
            Quantity::PackStrokeMax => &mut self.pack_stroke_max,
            Quantity::VxLow => &mut self.vx_low,
            Quantity::AyLinearMax => &mut self.ay_linear_max,
            Quantity::PackTorqueMax => &mut self.pack_torque_max,
            _ => return None,
        })
    }
}

const RAD_TO_DEG: f64 = 180.0 / std::f64::consts::PI;

/// A model error is an FMI error: the model cannot go on with these parameters.
impl From<ModelError> for FmuError {
    fn from(e: ModelError) -> Self {
        FmuError::error(e.to_string())
    }
}

impl ChassisFmu {
    /// Inputs and parameters: what the master sets, read without touching the model.
    fn settable_value(&self, q: Quantity) -> Option<Value> {
        let mut p = *self.chassis.params();
        let mut nl = self.nl;
        match q {
            Quantity::Delta => Some(Value::Real(self.inputs.delta)),
            Quantity::Vx => Some(Value::Real(self.inputs.vx)),
            Quantity::Mu => Some(Value::Real(self.mu)),
            Quantity::PackTorque => Some(Value::Real(self.pack_torque)),
            Quantity::PackLocked => Some(Value::Boolean(p.pack_locked)),
            Quantity::Dynamics => Some(Value::Integer(match self.dynamics {
                Dynamics::Linear => DYNAMICS_LINEAR,
                Dynamics::Nonlinear => DYNAMICS_NONLINEAR,
            })),
            Quantity::X0 | Quantity::Y0 | Quantity::Yaw0 => Some(Value::Real(self.pose0[pose_slot(q)])),
            _ => p.real_field(q).or_else(|| nl.real_field(q)).map(|x| Value::Real(*x)),
        }
    }

    fn nl_inputs(&self) -> NonlinearInputs {
        NonlinearInputs { delta: self.inputs.delta, vx: self.inputs.vx, mu: self.mu }
    }

    /// The nonlinear chassis with the parameters as set; refused while they are not valid.
    fn nonlinear(&mut self) -> FmuResult<&mut NonlinearChassis> {
        if self.nonlinear_stale {
            self.nonlinear
                .set_parameters(*self.chassis.params(), self.nl)
                .map_err(|e| FmuError::error(e.to_string()))?;
            self.nonlinear_stale = false;
        }
        Ok(&mut self.nonlinear)
    }

    /// The whole state vector [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi] of
    /// either mode.
    fn state(&self) -> NonlinearState {
        match self.dynamics {
            Dynamics::Nonlinear => *self.nonlinear.state(),
            Dynamics::Linear => {
                let mut x = NonlinearState::zeros();
                x.fixed_rows_mut::<4>(0).copy_from(self.chassis.state());
                LAGS.iter().zip(self.held_lags).for_each(|(&i, v)| x[i] = v);
                POSE.iter().zip(self.pose).for_each(|(&i, v)| x[i] = v);
                x
            }
        }
    }

    fn set_state(&mut self, x: &NonlinearState) {
        match self.dynamics {
            Dynamics::Nonlinear => self.nonlinear.set_state(*x),
            Dynamics::Linear => {
                self.chassis.set_state(x.fixed_rows::<4>(0).into());
                self.held_lags = LAGS.map(|i| x[i]);
                self.pose = POSE.map(|i| x[i]);
            }
        }
    }

    /// The torque the actuator applies for the command and the parameters, and whether the
    /// limit clips it.
    fn applied_torque(&self) -> (f64, bool) {
        self.chassis.params().applied_pack_torque(self.pack_torque)
    }

    /// d(applied torque)/d(command): 1 within the limit, 0 where it clips or the pack is locked.
    fn torque_slope(&self) -> f64 {
        let (_, limited) = self.applied_torque();
        if limited || self.chassis.params().pack_locked {
            0.0
        } else {
            1.0
        }
    }

    /// Hands the applied torque to both models, after the command or a parameter changed.
    /// Model Exchange's energy interval from the last completed step then runs at this torque:
    /// a master sets its inputs at the start of the interval it integrates them over.
    fn apply_torque(&mut self) {
        let (tau, _) = self.applied_torque();
        self.chassis.set_pack_torque(tau);
        self.nonlinear.set_pack_torque(tau);
        if let Some(point) = &mut self.energy_point {
            point.tau = tau;
        }
    }

    /// The actuator's mechanical power tau r_b [W] (positive: the actuator drives the pack).
    fn actuator_power(&self) -> f64 {
        self.applied_torque().0 * self.state()[RB]
    }

    fn actuator_point(&self, t: f64) -> ActuatorPoint {
        let x = self.state();
        ActuatorPoint { t, psi_b: x[PSIB], r_b: x[RB], tau: self.applied_torque().0 }
    }

    /// Adds the energies from `before` to now, `t` (see `step_energies`).
    fn add_energies(&mut self, before: ActuatorPoint, t: f64) {
        let after = self.actuator_point(t);
        if before.tau == 0.0 && after.tau == 0.0 {
            return;
        }
        let [drawn, returned] = step_energies(before, after);
        self.energy[0] += drawn;
        self.energy[1] += returned;
    }

    /// Whether the torque limit clips the command, and whether a torque is asked of a locked
    /// pack and has not been warned of.
    fn torque_conditions(&self) -> (bool, bool) {
        let locked_torque = self.chassis.params().pack_locked && self.pack_torque != 0.0 && !self.locked_torque_warned;
        (self.applied_torque().1, locked_torque)
    }

    fn pack_angle(&self) -> f64 {
        match self.dynamics {
            Dynamics::Nonlinear => self.nonlinear.state()[PSIB],
            Dynamics::Linear => self.chassis.pack_angle(),
        }
    }

    fn beyond_stroke(&self) -> bool {
        let p = self.chassis.params();
        !p.pack_locked && self.pack_angle().abs() > p.pack_stroke_max
    }

    /// The lateral acceleration in the mode's model, and whether it counts against the linear
    /// tyre range (only in the linear mode: the nonlinear tyres saturate by themselves).
    fn lateral_acceleration(&mut self) -> FmuResult<(f64, bool)> {
        let inputs = self.nl_inputs();
        match self.dynamics {
            Dynamics::Linear => Ok((self.chassis.lateral_acceleration(self.inputs)?, true)),
            Dynamics::Nonlinear => Ok((self.nonlinear()?.outputs(inputs).lateral_acceleration, false)),
        }
    }

    /// Updates both validity monitors at time `t`, where the lateral acceleration is `ay`.
    fn monitor(&mut self, t: f64, ay: f64, counts: bool, notify: &mut dyn FnMut(Notice)) {
        let beyond_stroke = self.beyond_stroke();
        let psi = self.pack_angle();
        let consequence = match self.dynamics {
            Dynamics::Linear => "the pack would hit its cavity (the linear model goes on)",
            Dynamics::Nonlinear => "the pack is on its end stop",
        };
        // A reference, not a copy: copying the whole parameter set was a memcpy on every step.
        let p = self.chassis.params();
        let stroke_notice = self.stroke.update(
            t,
            beyond_stroke,
            || {
                format!(
                    "t = {t:.6} s: packAngle = {:.3} deg is beyond the stroke packStrokeMax = {:.3} deg; {consequence}",
                    psi * RAD_TO_DEG,
                    p.pack_stroke_max * RAD_TO_DEG
                )
            },
            |since| format!("t = {t:.6} s: packAngle has been back within the stroke since t = {since:.6} s"),
        );
        let range_notice = self.linear_range.update(
            t,
            counts && ay.abs() > p.ay_linear_max,
            || {
                format!(
                    "t = {t:.6} s: |ay| = {:.3} m/s2 exceeds ayLinearMax = {:.3} m/s2; linear tyres overestimate the grip from here on",
                    ay.abs(),
                    p.ay_linear_max
                )
            },
            |since| format!("t = {t:.6} s: |ay| has been back within the linear tyre range since t = {since:.6} s"),
        );
        let (limited, locked_torque) = self.torque_conditions();
        let (tau, max) = (self.pack_torque, p.pack_torque_max);
        let torque_notice = self.torque_limit.update(
            t,
            limited,
            || {
                format!(
                    "t = {t:.6} s: packTorque = {tau:.3} N.m is beyond packTorqueMax = {max:.3} N.m; the actuator applies {:.3} N.m",
                    max.copysign(tau)
                )
            },
            |since| format!("t = {t:.6} s: packTorque has been back within packTorqueMax since t = {since:.6} s"),
        );
        let locked_notice = locked_torque.then(|| {
            Notice::Warning(format!(
                "t = {t:.6} s: packTorque = {tau:.3} N.m acts on a locked pack (packLocked = true): it does nothing"
            ))
        });
        self.locked_torque_warned |= locked_torque;
        stroke_notice.into_iter().chain(range_notice).chain(torque_notice).chain(locked_notice).for_each(notify);
    }

    /// The partial derivatives of an output or a state derivative.
    fn gradient(&mut self, q: Quantity) -> FmuResult<Gradient> {
        let (c, i) = (&mut self.chassis, self.inputs);
        let (caf, car) = (c.params().caf, c.params().car);
        let of_derivative = |c: &mut Chassis, k| c.derivative_gradient(k, i);
        Ok(match q {
            Quantity::Vy => Gradient::of_state(VY),
            Quantity::YawRate => Gradient::of_state(R),
            Quantity::PackRate => Gradient::of_state(RB),
            Quantity::PackAngle => Gradient::of_state(PSIB),
            Quantity::Sideslip => c.sideslip_gradient(i),
            Quantity::Ay => c.lateral_acceleration_gradient(i)?,
            Quantity::PackMoment => c.pack_moment_gradient(),
            Quantity::PackActuatorPower => c.pack_actuator_power_gradient(),
            Quantity::AlphaFront => c.front_slip_gradient(i),
            Quantity::AlphaRear => c.rear_slip_gradient(i),
            Quantity::FyFront => c.front_slip_gradient(i) * -caf,
            Quantity::FyRear => c.rear_slip_gradient(i) * -car,
            Quantity::DerVy => of_derivative(c, VY)?,
            Quantity::DerYawRate => of_derivative(c, R)?,
            Quantity::DerPackRate => of_derivative(c, RB)?,
            Quantity::DerPackAngle => of_derivative(c, PSIB)?,
            other => return Err(format!("{other:?} has no partial derivatives").into()),
        })
    }

    /// Linear mode: d(unknown) in the direction (dx, du), du = [delta, vx, mu], from the linear
    /// model's exact gradients; the pose's rates through the same dual numbers as the
    /// nonlinear mode. The lag states and mu enter nothing in this mode.
    fn linear_directional(&mut self, q: Quantity, dx: &NonlinearState, du: [f64; NU], dtau: f64) -> FmuResult<f64> {
        if let Some(i) = state_index(q) {
            return Ok(dx[i]);
        }
        match q {
            Quantity::DerX | Quantity::DerY | Quantity::DerYaw => {
                let x = self.state();
                let rate = pose_rate(
                    Dual::seeded(self.inputs.vx, [du[1]]),
                    Dual::seeded(x[VY], [dx[VY]]),
                    Dual::seeded(x[R], [dx[R]]),
                    Dual::seeded(x[PSI], [dx[PSI]]),
                );
                Ok(rate[derivative_index(q).expect("a pose rate") - X].eps[0])
            }
            Quantity::DerAlphaFrontLag
            | Quantity::DerAlphaRearLag
            | Quantity::DerAyLoadTransfer
            | Quantity::FzFrontLeft
            | Quantity::FzFrontRight
            | Quantity::FzRearLeft
            | Quantity::FzRearRight => Ok(0.0),
            _ => {
                let g = self.gradient(q)?;
                Ok(g.x.dot(&dx.fixed_rows::<4>(0)) + g.delta * du[0] + g.vx * du[1] + g.pack_torque * dtau)
            }
        }
    }

    /// Nonlinear mode: d(unknown) in the direction (dx, du), exact, from one dual pass.
    fn nonlinear_directional(&mut self, q: Quantity, dx: &NonlinearState, du: [f64; NU], dtau: f64) -> FmuResult<f64> {
        let inputs = self.nl_inputs();
        let tau = self.applied_torque().0;
        let point = (*self.nonlinear()?.state(), inputs, tau);
        let seed = (*dx, du, dtau);
        let fresh = self.last_direction.as_ref().is_some_and(|d| d.point == point && d.seed == seed);
        if !fresh {
            let result = self.nonlinear()?.directional_derivative_with_torque(inputs, dx, du, dtau);
            // Boxed once, then overwritten in place: no allocation after the first call.
            match &mut self.last_direction {
                Some(d) => **d = Direction { point, seed, result },
                None => self.last_direction = Some(Box::new(Direction { point, seed, result })),
            }
        }
        let (f, o) = &self.last_direction.as_ref().expect("filled above").result;
        if let Some(i) = derivative_index(q) {
            return Ok(f[i].eps[0]);
        }
        if let Some(i) = state_index(q) {
            return Ok(dx[i]);
        }
        let d =
            mode_dependent_output(o, q).ok_or_else(|| FmuError::error(format!("{q:?} has no partial derivatives")))?;
        Ok(d.eps[0])
    }

    /// The nonlinear mode's value of an output that depends on the mode.
    fn nonlinear_output(&mut self, q: Quantity) -> FmuResult<f64> {
        let inputs = self.nl_inputs();
        let c = self.nonlinear()?;
        if let Some(i) = derivative_index(q) {
            return Ok(c.derivatives(inputs)[i]);
        }
        let o = c.outputs(inputs);
        Ok(mode_dependent_output(&o, q).unwrap_or_else(|| unreachable!("{q:?} is not a mode-dependent output")))
    }

    /// The linear mode's value of an output or derivative that is not one of today's.
    fn linear_wheel_load(&self, q: Quantity) -> f64 {
        // Linear tyres do not depend on load: the static loads, for a user who compares modes.
        let p = self.chassis.params();
        let l = p.wheelbase();
        match q {
            Quantity::FzFrontLeft | Quantity::FzFrontRight => 0.5 * p.m * GRAVITY * p.b / l,
            _ => 0.5 * p.m * GRAVITY * p.a / l,
        }
    }

    #[cfg(feature = "panic-hook")]
    fn provoked_panic(&self, delta: f64) {
        // Test-only: a magic steer angle panics inside the model, so the tests can prove
        // that the boundary turns it into fmi2Fatal and the host lives on.
        if delta == crate::PANIC_TRIGGER_DELTA {
            panic!("provoked by the panic-hook feature");
        }
    }
}

impl FmuModel for ChassisFmu {
    type Key = Quantity;

    const MODEL_NAME: &'static str = "OscillatablePackChassis";
    const MODEL_IDENTIFIER: &'static str = "OscillatablePackChassis";
    const DESCRIPTION: &'static str = "Single-track chassis of an electric vehicle whose battery pack swings in yaw \
        on a vertical bearing held by two spring-dampers (Tian, Hu, Gao, Ding, Chen): the paper's linear model, or \
        (dynamics = nonlinear) Magic Formula tyres with friction, load transfer, tyre lag and the pack's end stop; \
        packLocked gives the conventional chassis";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DOCUMENTATION: &'static str = include_str!("documentation.html");

    const TABLE: &'static Table<Quantity> = &TABLE;
    const UNITS: &'static [Unit] = &UNITS;

    fn default_experiment() -> DefaultExperiment {
        DefaultExperiment { start_time: 0.0, stop_time: 5.0, step_size: 1e-3 }
    }

    fn new() -> Self {
        let nl = NonlinearParams::table7_fit();
        ChassisFmu {
            chassis: Chassis::new(Params::default()),
            nonlinear: NonlinearChassis::new(Params::default(), nl, TOLERANCE_DEFAULT)
                .expect("the default parameters are valid"),
            nl,
            nonlinear_stale: false,
            dynamics: Dynamics::Linear,
            inputs: Inputs { delta: 0.0, vx: 100.0 / 3.6 },
            mu: TABLE7_FIT_ROAD_MU,
            pose: [0.0; 3],
            held_lags: [0.0; 3],
            pose0: [0.0; 3],
            last_direction: None,
            stroke: Excursion::default(),
            linear_range: Excursion::default(),
            pack_torque: 0.0,
            torque_limit: Excursion::default(),
            locked_torque_warned: false,
            energy: [0.0; 2],
            energy_point: None,
            start_time: 0.0,
        }
    }

    fn get(&mut self, q: Quantity) -> FmuResult<Value> {
        if let Some(v) = self.settable_value(q) {
            return Ok(v);
        }
        let nonlinear = self.dynamics == Dynamics::Nonlinear;
        let p = *self.chassis.params();
        let real = match q {
            Quantity::PackStrokeExceeded => return Ok(Value::Boolean(self.stroke.active)),
            Quantity::LinearRangeExceeded => return Ok(Value::Boolean(self.linear_range.active)),
            Quantity::PackTorqueLimited => return Ok(Value::Boolean(self.torque_limit.active)),
            Quantity::PackActuatorPower => self.actuator_power(),
            Quantity::PackEnergyDrawn => self.energy[0],
            Quantity::PackEnergyReturned => self.energy[1],
            Quantity::Wheelbase => p.wheelbase(),
            Quantity::SpringStiffness => p.spring_stiffness(),
            Quantity::DamperCoefficient => p.damper_coefficient(),
            Quantity::PackDampingRatio => p.pack_damping_ratio(),
            Quantity::PackNaturalFrequency => p.pack_natural_frequency(),
            Quantity::UndersteerGradient => p.understeer_gradient(),
            q if state_index(q).is_some() => self.state()[state_index(q).expect("a state")],
            q if nonlinear => self.nonlinear_output(q)?,
            Quantity::FzFrontLeft | Quantity::FzFrontRight | Quantity::FzRearLeft | Quantity::FzRearRight => {
                self.linear_wheel_load(q)
            }
            Quantity::DerAlphaFrontLag | Quantity::DerAlphaRearLag | Quantity::DerAyLoadTransfer => 0.0,
            Quantity::DerX | Quantity::DerY | Quantity::DerYaw => {
                let x = self.state();
                pose_rate(self.inputs.vx, x[VY], x[R], x[PSI])[derivative_index(q).expect("a pose rate") - X]
            }
            q => {
                let (c, i) = (&mut self.chassis, self.inputs);
                match q {
                    Quantity::Sideslip => c.sideslip(i.vx),
                    Quantity::Ay => c.lateral_acceleration(i)?,
                    Quantity::PackMoment => c.pack_moment(),
                    Quantity::AlphaFront => c.front_slip_angle(i),
                    Quantity::AlphaRear => c.rear_slip_angle(i),
                    Quantity::FyFront => c.front_lateral_force(i),
                    Quantity::FyRear => c.rear_lateral_force(i),
                    Quantity::DerVy => c.derivatives(i)?[VY],
                    Quantity::DerYawRate => c.derivatives(i)?[R],
                    Quantity::DerPackRate => c.derivatives(i)?[RB],
                    Quantity::DerPackAngle => c.derivatives(i)?[PSIB],
                    settable => unreachable!("{settable:?} was answered by settable_value"),
                }
            }
        };
        // Parameters not yet validated (initialization mode), extreme inputs or a quantity
        // without a value (packDampingRatio for Kb = 0): refuse rather than hand out NaN or inf.
        if !real.is_finite() {
            let why = match self.validate() {
                Err(problems) => format!("the parameters are not physical: {problems}"),
                Ok(()) => "it has no finite value for these parameters and inputs".to_owned(),
            };
            return Err(format!("is {real}: {why}").into());
        }
        Ok(Value::Real(real))
    }

    fn set(&mut self, q: Quantity, value: Value) -> FmuResult {
        // A parameter changes the model under the cached dual pass (inputs are in its key, so
        // setting one keeps the buffer: no allocation on a master's cycle).
        if !matches!(q, Quantity::Delta | Quantity::Vx | Quantity::Mu | Quantity::PackTorque) {
            self.last_direction = None;
        }
        match (q, value) {
            (Quantity::PackTorque, Value::Real(x)) => {
                self.pack_torque = finite("packTorque", x)?;
                self.apply_torque();
            }
            (Quantity::Delta, Value::Real(x)) => {
                self.inputs.delta = finite("delta", x)?;
            }
            (Quantity::Vx, Value::Real(x)) => {
                let x = finite("vx", x)?;
                if x < 0.0 {
                    return Err(format!(
                        "{x} m/s is negative: the model drives forward only (reversing is outside its equations)"
                    )
                    .into());
                }
                self.inputs.vx = x;
            }
            (Quantity::Mu, Value::Real(x)) => {
                let x = finite("mu", x)?;
                if !(x > 0.0 && x <= 2.0) {
                    return Err(format!(
                        "{x} is not a road friction coefficient in (0, 2] (dry asphalt about 1, ice about 0.1); mu keeps its value"
                    )
                    .into());
                }
                self.mu = x;
            }
            (Quantity::Dynamics, Value::Integer(v)) => {
                let x = self.state();
                self.dynamics = if v == DYNAMICS_NONLINEAR { Dynamics::Nonlinear } else { Dynamics::Linear };
                self.set_state(&x);
            }
            (Quantity::X0 | Quantity::Y0 | Quantity::Yaw0, Value::Real(v)) => {
                // Fixed: set before initialization only, where it is also the pose itself.
                let v = finite(&format!("{q:?}"), v)?;
                self.pose0[pose_slot(q)] = v;
                let mut x = self.state();
                x[POSE[pose_slot(q)]] = v;
                self.set_state(&x);
            }
            (Quantity::PackLocked, Value::Boolean(b)) => {
                let mut p = *self.chassis.params();
                p.pack_locked = b;
                self.chassis.set_params(p);
                self.nonlinear_stale = true;
                self.apply_torque();
            }
            (q, value) => {
                // A nonlinear parameter leaves the linear model alone: set_params would drop its
                // cached matrices.
                let mut p = *self.chassis.params();
                if p.real_field(q).is_some() {
                    p.set_field(q, value)?;
                    self.chassis.set_params(p);
                    self.apply_torque();
                } else {
                    self.nl.set_field(q, value)?;
                }
                self.nonlinear_stale = true;
            }
        }
        Ok(())
    }

    fn setup_experiment(&mut self, start_time: f64, tolerance: Option<f64>) -> FmuResult {
        self.start_time = start_time;
        let (tolerance, clamped) = integrator_tolerance(tolerance);
        self.nonlinear.integrator_mut().set_tolerance(tolerance);
        clamped.map_or(Ok(()), Err)
    }

    fn validate(&self) -> FmuResult {
        let mut problems = self.chassis.params().validate().err().unwrap_or_default();
        if self.dynamics == Dynamics::Nonlinear {
            problems.extend(self.nl.validate().err().unwrap_or_default());
            // The tyres' cornering stiffness is normalised at each axle's static load
            // (m g b / l front, m g a / l rear): an axle that carries nothing has none.
            let p = self.chassis.params();
            if !(p.a > 0.0 && p.b > 0.0) {
                problems.push(format!(
                    "a = {} m and b = {} m must both be positive in the nonlinear mode: each axle must carry part of the weight",
                    p.a, p.b
                ));
            }
        }
        fmu_export::core::error::all_of(problems)
    }

    fn initialize(&mut self) -> FmuResult {
        self.energy_point = Some(self.actuator_point(self.start_time));
        Ok(())
    }

    fn integrator_step_completed(&mut self, time: f64) {
        if let Some(before) = self.energy_point {
            self.add_energies(before, time);
        }
        self.energy_point = Some(self.actuator_point(time));
    }

    // Inlined into fmi2DoStep: one call frame less on the path a master takes millions of times.
    #[inline]
    fn do_step(&mut self, time: f64, h: f64, notify: &mut dyn FnMut(Notice)) -> FmuResult {
        #[cfg(feature = "panic-hook")]
        self.provoked_panic(self.inputs.delta);
        let actuator_before = self.actuator_point(time);
        if self.dynamics == Dynamics::Nonlinear {
            let inputs = self.nl_inputs();
            let c = self.nonlinear()?;
            {
                // The integrator sees its system through a shared reference.
                let notify = std::cell::RefCell::new(&mut *notify);
                let accepted = |t: f64| (notify.borrow_mut())(Notice::InternalStep(time + t));
                c.step_observed(inputs, h, &accepted).map_err(|e| step_error(e, time, h))?;
            }
            let ay = c.outputs(inputs).lateral_acceleration;
            self.add_energies(actuator_before, time + h);
            self.monitor(time + h, ay, false, notify);
            return Ok(());
        }
        let (before, pose) = (*self.chassis.state(), self.pose);
        self.chassis.step_with_pose(self.inputs, h, &mut self.pose)?;
        let ay = self.chassis.lateral_acceleration(self.inputs)?;
        if !(ay.is_finite() && self.chassis.state().iter().chain(&self.pose).all(|x| x.is_finite())) {
            // Finite but extreme inputs, parameters or step sizes overflow the matrices: keep
            // the last good state and say so, rather than step on with NaN.
            self.chassis.set_state(before);
            self.pose = pose;
            return Err(format!(
                "the step from t = {time} s by {h} s has no finite result with delta = {} rad, vx = {} m/s and these \
                 parameters: they are beyond what the model can compute; the state is kept as it was",
                self.inputs.delta, self.inputs.vx
            )
            .into());
        }
        self.add_energies(actuator_before, time + h);
        self.monitor(time + h, ay, true, notify);
        Ok(())
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.state().as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> FmuResult {
        self.set_state(&NonlinearState::from_column_slice(x));
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> FmuResult {
        if self.dynamics == Dynamics::Nonlinear {
            let inputs = self.nl_inputs();
            dx.copy_from_slice(self.nonlinear()?.derivatives(inputs).as_slice());
            return Ok(());
        }
        let d = self.chassis.derivatives(self.inputs)?;
        let x = self.state();
        dx[..4].copy_from_slice(d.as_slice());
        LAGS.iter().for_each(|&i| dx[i] = 0.0);
        let rate = pose_rate(self.inputs.vx, x[VY], x[R], x[PSI]);
        POSE.iter().zip(rate).for_each(|(&i, v)| dx[i] = v);
        Ok(())
    }

    const EVENT_INDICATORS: usize = 2;

    fn event_indicators(&mut self, z: &mut [f64]) -> FmuResult {
        // Both ends of the stroke, in both modes: in the nonlinear mode the end stop's contact,
        // in the linear mode the crossing that raises packStrokeExceeded (an event there is
        // harmless: nothing in the equations switches).
        let stroke = self.chassis.params().pack_stroke_max;
        let psi_b = self.pack_angle();
        z.copy_from_slice(&[stroke - psi_b, psi_b + stroke]);
        Ok(())
    }

    fn discrete_update_pending(&mut self, time: f64) -> bool {
        let Ok((ay, counts)) = self.lateral_acceleration() else { return false };
        let beyond_range = counts && ay.abs() > self.chassis.params().ay_linear_max;
        let (limited, locked_torque) = self.torque_conditions();
        self.stroke.pending(time, self.beyond_stroke())
            || self.linear_range.pending(time, beyond_range)
            || self.torque_limit.pending(time, limited)
            || locked_torque
    }

    fn update_discrete(&mut self, time: f64, notify: &mut dyn FnMut(Notice)) {
        if let Ok((ay, counts)) = self.lateral_acceleration() {
            self.monitor(time, ay, counts, notify);
        }
    }

    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;
    const PROVIDES_INTERMEDIATE_UPDATE: bool = true;

    fn directional_derivative(&mut self, unknown: Quantity, knowns: &[Quantity], seed: &[f64]) -> FmuResult<f64> {
        let mut dx = NonlinearState::zeros();
        let mut du = [0.0; NU];
        let mut dtau = 0.0;
        for (k, s) in knowns.iter().zip(seed) {
            match (k, state_index(*k)) {
                (_, Some(i)) => dx[i] += s,
                (Quantity::Delta, None) => du[0] += s,
                (Quantity::Vx, None) => du[1] += s,
                (Quantity::Mu, None) => du[2] += s,
                (Quantity::PackTorque, None) => dtau += s,
                (other, None) => return Err(FmuError::error(format!("{other:?} is not a known of this model"))),
            }
        }
        // The model sees the torque it applies: the command's direction through the limit.
        let dtau = dtau * self.torque_slope();
        // The actuator's quantities are the same in both modes: P = tau r_b, r_b a state.
        let power = |fmu: &Self| {
            let tau = fmu.applied_torque().0;
            (fmu.actuator_power(), dtau * fmu.state()[RB] + tau * dx[RB])
        };
        match unknown {
            // Sums over past steps: nothing at this instant moves them.
            Quantity::PackEnergyDrawn | Quantity::PackEnergyReturned => return Ok(0.0),
            Quantity::PackActuatorPower => return Ok(power(self).1),
            _ => {}
        }
        match self.dynamics {
            Dynamics::Linear => self.linear_directional(unknown, &dx, du, dtau),
            Dynamics::Nonlinear => self.nonlinear_directional(unknown, &dx, du, dtau),
        }
    }

    fn write_internal_state(&self, out: &mut Vec<u8>) {
        for x in self.state().iter() {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.push(self.stroke.active as u8);
        out.push(self.linear_range.active as u8);
        // The integrator's step-size history, so a restored run takes the steps the original
        // would have taken (bit for bit).
        let (next, previous_error) = self.nonlinear.integrator().step_size_history();
        out.push(next.is_some() as u8);
        out.extend_from_slice(&next.unwrap_or(0.0).to_le_bytes());
        out.extend_from_slice(&previous_error.to_le_bytes());
        // The tolerance of fmi2SetupExperiment: a fresh instance would otherwise integrate a
        // restored state at the default.
        out.extend_from_slice(&self.nonlinear.integrator().tolerance().to_le_bytes());
        // The actuator: its limit flag, whether a torque on a locked pack was warned of, the
        // energies and Model Exchange's point they are summed from.
        out.push(self.torque_limit.active as u8);
        out.push(self.locked_torque_warned as u8);
        let point = self.energy_point.unwrap_or(ActuatorPoint { t: 0.0, psi_b: 0.0, r_b: 0.0, tau: 0.0 });
        out.push(self.energy_point.is_some() as u8);
        for v in [self.energy[0], self.energy[1], point.t, point.psi_b, point.r_b, point.tau] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    fn read_internal_state(&mut self, bytes: &mut ByteReader) -> FmuResult {
        let mut x = NonlinearState::zeros();
        for xi in x.iter_mut() {
            *xi = bytes.finite("chassis state")?;
        }
        let stroke = Excursion::from_flag(bytes.flag()?);
        let linear_range = Excursion::from_flag(bytes.flag()?);
        let has_next = bytes.flag()?;
        let next = bytes.finite("integrator step size")?;
        let previous_error = bytes.finite("integrator error norm")?;
        let tolerance = bytes.finite("integrator tolerance")?;
        let torque_limit = Excursion::from_flag(bytes.flag()?);
        let locked_torque_warned = bytes.flag()?;
        let has_point = bytes.flag()?;
        let energy = [bytes.finite("packEnergyDrawn")?, bytes.finite("packEnergyReturned")?];
        let point = ActuatorPoint {
            t: bytes.finite("actuator point time")?,
            psi_b: bytes.finite("actuator point pack angle")?,
            r_b: bytes.finite("actuator point pack rate")?,
            tau: bytes.finite("actuator point torque")?,
        };
        if energy.iter().any(|&e| e < 0.0) {
            return Err(format!(
                "actuator energies {energy:?} J: an integral of a non-negative power cannot be negative"
            )
            .into());
        }
        let (max, locked) = (self.chassis.params().pack_torque_max, self.chassis.params().pack_locked);
        // Without its flag the point is all zero (below), whatever limit an instance not yet
        // initialized holds.
        if has_point && (point.tau.abs() > max || (locked && point.tau != 0.0)) {
            return Err(format!("the actuator point's torque {} N.m is not one the actuator applies", point.tau).into());
        }
        if !has_point && point != (ActuatorPoint { t: 0.0, psi_b: 0.0, r_b: 0.0, tau: 0.0 }) {
            return Err("an actuator point without its flag".into());
        }
        let history = (has_next.then_some(next), previous_error);
        // Without a next step size, write_internal_state writes 0.0.
        let written = has_next || next.to_bits() == 0;
        if !(written && is_possible_history(history.0, previous_error)) {
            return Err(
                format!("integrator history ({next} s, {previous_error}) is not one a step could have left").into()
            );
        }
        if !(tolerance > 0.0 && integrator_tolerance(Some(tolerance)).1.is_none()) {
            return Err(format!(
                "integrator tolerance {tolerance} is not one fmi2SetupExperiment leaves (positive, at most {TOLERANCE_LOOSEST})"
            )
            .into());
        }
        // dynamics and packLocked are fixed and already restored: what they rule out cannot
        // have been written under them.
        let nonlinear = self.dynamics == Dynamics::Nonlinear;
        if !nonlinear && history != FRESH_HISTORY {
            return Err("the integrator has a step-size history, but the linear mode never integrates".into());
        }
        if nonlinear && linear_range.active {
            return Err("linearRangeExceeded is raised in the nonlinear mode, which never raises it".into());
        }
        if self.chassis.params().pack_locked && stroke.active {
            return Err("packStrokeExceeded is raised with the pack locked, which never raises it".into());
        }
        if self.chassis.params().pack_locked && torque_limit.active {
            return Err("packTorqueLimited is raised with the pack locked, where the actuator applies nothing".into());
        }
        if self.chassis.params().pack_locked && energy != [0.0; 2] {
            return Err("the actuator has drawn or returned energy with the pack locked, where it does no work".into());
        }
        self.set_state(&x);
        self.stroke = stroke;
        self.linear_range = linear_range;
        self.torque_limit = torque_limit;
        self.locked_torque_warned = locked_torque_warned;
        self.energy = energy;
        self.energy_point = has_point.then_some(point);
        self.nonlinear.integrator_mut().set_step_size_history(history.0, previous_error);
        self.nonlinear.integrator_mut().set_tolerance(tolerance);
        Ok(())
    }

    fn check_restored(&self, _time: f64, before_start: bool) -> FmuResult {
        // The actuator's last point may lie after the snapshot's time: Model Exchange's
        // fmi2SetTime and fmi3SetTime may set any time, an earlier one included.
        if !before_start {
            return Ok(());
        }
        // Nothing moves the chassis before initialization ends: only x0, y0, yaw0 place it.
        let untouched = [
            (self.state() == NonlinearModel::straight_running(self.pose0), "the state is not at rest at x0, y0, yaw0"),
            (
                !(self.stroke.active
                    || self.linear_range.active
                    || self.torque_limit.active
                    || self.locked_torque_warned),
                "a validity flag is raised",
            ),
            (self.energy == [0.0; 2] && self.energy_point.is_none(), "the actuator has drawn or returned energy"),
            (
                self.nonlinear.integrator().step_size_history() == FRESH_HISTORY,
                "the integrator has a step-size history",
            ),
        ];
        match untouched.iter().find(|(ok, _)| !ok) {
            Some((_, why)) => Err(format!("{why}, but nothing has stepped before initialization ends").into()),
            None => Ok(()),
        }
    }
}

/// The field of the nonlinear outputs that an output variable shows, for values (f64) and for
/// their derivatives (dual numbers) alike; None for a variable that is not one of them.
fn mode_dependent_output<T: Copy>(o: &Outputs<T>, q: Quantity) -> Option<T> {
    Some(match q {
        Quantity::Sideslip => o.sideslip,
        Quantity::Ay => o.lateral_acceleration,
        Quantity::PackMoment => o.pack_moment,
        Quantity::AlphaFront => o.slip_angles[0],
        Quantity::AlphaRear => o.slip_angles[1],
        Quantity::FyFront => o.axle_forces[0],
        Quantity::FyRear => o.axle_forces[1],
        Quantity::FzFrontLeft => o.wheel_loads[0],
        Quantity::FzFrontRight => o.wheel_loads[1],
        Quantity::FzRearLeft => o.wheel_loads[2],
        Quantity::FzRearRight => o.wheel_loads[3],
        _ => return None,
    })
}
