//! THE table of the FMU's variables. modelDescription.xml, the get/set code, the FMU-state
//! serialization and the documentation are all generated from it. Value references are
//! explicit and stable: users' models and scripts refer to them.
#![forbid(unsafe_code)]

use std::f64::consts::PI;

use fmu_export::core::rows::{at_least, between, real, typed};
use fmu_export::{Causality, ContinuousState, Enumeration, Item, Table, Type, Unit, Variability, Variable};

/// What a variable is on the model side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    // Inputs
    Delta,
    Vx,
    Mu,
    // Outputs
    YawRate,
    PackAngle,
    Sideslip,
    Ay,
    Vy,
    PackRate,
    PackMoment,
    AlphaFront,
    AlphaRear,
    FyFront,
    FyRear,
    PackStrokeExceeded,
    LinearRangeExceeded,
    PoseX,
    PoseY,
    Yaw,
    FzFrontLeft,
    FzFrontRight,
    FzRearLeft,
    FzRearRight,
    // Continuous states of the nonlinear mode that are not outputs
    AlphaFrontLag,
    AlphaRearLag,
    AyLoadTransfer,
    // Parameters
    M,
    Mb,
    Iz,
    Izb,
    A,
    B,
    Caf,
    Car,
    Kb,
    Cb,
    Lc,
    E1,
    E2,
    PackStrokeMax,
    PackLocked,
    VxLow,
    AyLinearMax,
    Dynamics,
    X0,
    Y0,
    Yaw0,
    CgHeight,
    TrackFront,
    TrackRear,
    RollStiffnessFrontShare,
    MfShapeFront,
    MfShapeRear,
    MfCurvatureFront,
    MfCurvatureRear,
    LoadSensitivity,
    RelaxationFront,
    RelaxationRear,
    LoadTransferLag,
    StopStiffness,
    StopDamping,
    StopDampingOnset,
    // Calculated parameters
    Wheelbase,
    SpringStiffness,
    DamperCoefficient,
    PackDampingRatio,
    PackNaturalFrequency,
    UndersteerGradient,
    // State derivatives (Model Exchange)
    DerVy,
    DerYawRate,
    DerPackRate,
    DerPackAngle,
    DerAlphaFrontLag,
    DerAlphaRearLag,
    DerAyLoadTransfer,
    DerX,
    DerY,
    DerYaw,
    // The pack's actuator
    PackTorque,
    PackTorqueMax,
    PackTorqueLimited,
    PackActuatorPower,
    PackEnergyDrawn,
    PackEnergyReturned,
}

use Causality::{CalculatedParameter as Calc, Input, Local, Output, Parameter};
use Quantity as Q;
use Variability::{Continuous, Discrete, Fixed, Tunable};

/// No unit: for Booleans.
const NO_UNIT: &str = "";

const DEG: Option<&str> = Some("deg");
const DEG_S: Option<&str> = Some("deg/s");

/// The continuous states (Model Exchange), in the order of the nonlinear model's state vector
/// x = [vy, r, r_b, psi_b, alpha_f, alpha_r, ay_lt, X, Y, psi], each with its derivative
/// variable. The number is the same in both modes: the linear mode uses the first four (its
/// exact model) and the pose, and holds the three lag states of the nonlinear mode constant
/// (zero derivative).
pub static STATES: [ContinuousState; 10] = [
    ContinuousState { state: "vy", derivative: "der(vy)" },
    ContinuousState { state: "yawRate", derivative: "der(yawRate)" },
    ContinuousState { state: "packRate", derivative: "der(packRate)" },
    ContinuousState { state: "packAngle", derivative: "der(packAngle)" },
    ContinuousState { state: "alphaFrontLag", derivative: "der(alphaFrontLag)" },
    ContinuousState { state: "alphaRearLag", derivative: "der(alphaRearLag)" },
    ContinuousState { state: "ayLoadTransfer", derivative: "der(ayLoadTransfer)" },
    ContinuousState { state: "x", derivative: "der(x)" },
    ContinuousState { state: "y", derivative: "der(y)" },
    ContinuousState { state: "yaw", derivative: "der(yaw)" },
];

/// The structural parameter that chooses the equations.
pub static DYNAMICS: Enumeration = Enumeration {
    name: "Dynamics",
    description: "Which equations the chassis follows",
    items: &[
        Item { name: "linear", value: 1, description: "The paper's linear single-track model with the pack (exact zero-order hold in co-simulation)" },
        Item { name: "nonlinear", value: 2, description: "Large-angle kinematics, Magic Formula tyres with friction mu and load transfer, tyre lag, the pack's end stop (model-spec section 8)" },
    ],
};

/// Value of the `linear` item of DYNAMICS.
pub const DYNAMICS_LINEAR: i32 = 1;
/// Value of the `nonlinear` item of DYNAMICS.
pub const DYNAMICS_NONLINEAR: i32 = 2;

/// The variables and states, checked when this crate compiles.
pub static TABLE: Table<Quantity> = Table::new(&VARIABLES, &STATES);

/// What the axle slip angles and forces are computed from (linear mode: the kinematic slip;
/// nonlinear mode: the lagged slip state and the Magic Formula).
const FRONT_SLIP: &[&str] = &["vy", "yawRate", "delta", "vx", "a", "vxLow", "alphaFrontLag", "dynamics"];
const REAR_SLIP: &[&str] = &["vy", "yawRate", "vx", "b", "vxLow", "alphaRearLag", "dynamics"];
/// The parameters that only the nonlinear mode reads.
macro_rules! nonlinear_only {
    ($($extra:literal),*) => {
        &[$($extra,)* "dynamics", "mu", "alphaFrontLag", "alphaRearLag", "ayLoadTransfer", "cgHeight", "trackFront", "trackRear",
          "rollStiffnessFrontShare", "mfShapeFront", "mfShapeRear", "mfCurvatureFront", "mfCurvatureRear", "loadSensitivity",
          "stopStiffness", "stopDamping", "stopDampingOnset", "packStrokeMax"]
    };
}
const FRONT_FORCE: &[&str] = nonlinear_only!("vy", "yawRate", "delta", "vx", "a", "Caf", "vxLow", "m", "b");
const REAR_FORCE: &[&str] = nonlinear_only!("vy", "yawRate", "vx", "b", "Car", "vxLow", "m", "a", "Caf");
/// What dvy/dt, dr/dt and dr_b/dt are computed from (the whole model), with `$extra` more.
macro_rules! whole_model {
    ($($extra:literal),*) => {
        nonlinear_only!("vy", "yawRate", "packRate", "packAngle", "delta", "vx", "m", "mb", "Iz", "Izb", "a", "b", "Caf",
                        "Car", "Kb", "Cb", "e1", "e2", "packLocked", "vxLow", "packTorque", "packTorqueMax" $(, $extra)*)
    };
}
/// Everything dvy/dt, dr/dt and dr_b/dt are computed from: the whole model.
const WHOLE_MODEL: &[&str] = whole_model!();
/// ay and what makes it too large.
const LINEAR_RANGE: &[&str] = whole_model!("ayLinearMax");
/// The wheel loads: static in the linear mode, with the lagged transfer in the nonlinear one.
const WHEEL_LOAD: &[&str] =
    &["ayLoadTransfer", "dynamics", "m", "a", "b", "cgHeight", "trackFront", "trackRear", "rollStiffnessFrontShare"];
/// The lag states' rates.
const FRONT_LAG: &[&str] =
    &["vy", "yawRate", "delta", "vx", "a", "vxLow", "alphaFrontLag", "relaxationFront", "dynamics"];
const REAR_LAG: &[&str] = &["vy", "yawRate", "vx", "b", "vxLow", "alphaRearLag", "relaxationRear", "dynamics"];
const TRANSFER_LAG: &[&str] = nonlinear_only!("delta", "vx", "m", "a", "b", "Caf", "Car", "vxLow", "loadTransferLag");
/// The actuator's power tau r_b, tau the command clipped to the limit (0 when locked).
const ACTUATOR_POWER: &[&str] = &["packRate", "packTorque", "packTorqueMax", "packLocked"];
/// The pose's rates, from the velocities and the heading.
const POSE_RATE: &[&str] = &["vx", "vy", "yaw"];

pub static VARIABLES: [Variable<Quantity>; 84] = [
    real(1, "delta", "rad", DEG, Input, Continuous, Q::Delta, &[], "Front wheel steer angle, positive to the left"),
    at_least(real(2, "vx", "m/s", Some("km/h"), Input, Continuous, Q::Vx, &[], "Longitudinal speed, forward (>= 0)"), 0.0),
    between(real(3, "mu", "1", None, Input, Continuous, Q::Mu, &[], "Road friction coefficient, in (0, 2]; start: the road of the calibrated step steer (Table 7 fit). The linear mode ignores it"), 0.0, 2.0),
    real(10, "yawRate", "rad/s", DEG_S, Output, Continuous, Q::YawRate, &["yawRate"], "Yaw rate r of the body, positive turning left"),
    real(11, "packAngle", "rad", DEG, Output, Continuous, Q::PackAngle, &["packAngle"], "Pack yaw angle psi_b relative to the body"),
    real(12, "sideslip", "rad", DEG, Output, Continuous, Q::Sideslip, &["vy", "vx", "vxLow"], "Sideslip angle at O, atan2(vy, vx) (vx taken as at least vxLow)"),
    real(13, "ay", "m/s2", Some("g"), Output, Continuous, Q::Ay, WHOLE_MODEL, "Lateral acceleration at O, dvy/dt + vx r"),
    real(14, "vy", "m/s", None, Output, Continuous, Q::Vy, &["vy"], "Lateral velocity of O in the body frame"),
    real(15, "packRate", "rad/s", DEG_S, Output, Continuous, Q::PackRate, &["packRate"], "Pack yaw rate r_b relative to the body"),
    real(16, "packMoment", "N.m", None, Output, Continuous, Q::PackMoment, &["packRate", "packAngle", "Kb", "Cb", "packLocked"], "Moment of the pack's spring-dampers on the body, Kb psi_b + Cb r_b (0 when locked)"),
    real(17, "alphaFront", "rad", DEG, Output, Continuous, Q::AlphaFront, FRONT_SLIP, "Front axle slip angle, (vy + a r)/vx - delta; nonlinear mode: the lagged slip alphaFrontLag"),
    real(18, "alphaRear", "rad", DEG, Output, Continuous, Q::AlphaRear, REAR_SLIP, "Rear axle slip angle, (vy - b r)/vx; nonlinear mode: the lagged slip alphaRearLag"),
    real(19, "FyFront", "N", None, Output, Continuous, Q::FyFront, FRONT_FORCE, "Front axle lateral force, -Caf alphaFront; nonlinear mode: the two wheels' Magic Formula forces, in the wheel plane"),
    real(20, "FyRear", "N", None, Output, Continuous, Q::FyRear, REAR_FORCE, "Rear axle lateral force, -Car alphaRear; nonlinear mode: the two wheels' Magic Formula forces"),
    typed(real(30, "packStrokeExceeded", NO_UNIT, None, Output, Discrete, Q::PackStrokeExceeded, &["packAngle", "packStrokeMax", "packLocked"], "True while |packAngle| > packStrokeMax at the communication point: the pack would hit its cavity (nonlinear mode: it is on its end stop)"), Type::Boolean),
    typed(real(31, "linearRangeExceeded", NO_UNIT, None, Output, Discrete, Q::LinearRangeExceeded, LINEAR_RANGE, "True while |ay| > ayLinearMax at the communication point: linear tyres are no longer credible (never raised in the nonlinear mode, whose tyres saturate)"), Type::Boolean),
    real(21, "x", "m", None, Output, Continuous, Q::PoseX, &["x"], "Position X of O on the ground (both modes), dX/dt = vx cos(yaw) - vy sin(yaw); starts at x0"),
    real(22, "y", "m", None, Output, Continuous, Q::PoseY, &["y"], "Position Y of O on the ground (both modes), dY/dt = vx sin(yaw) + vy cos(yaw); starts at y0"),
    real(23, "yaw", "rad", DEG, Output, Continuous, Q::Yaw, &["yaw"], "Heading psi of the body on the ground (both modes), dpsi/dt = yawRate; starts at yaw0"),
    real(24, "FzFrontLeft", "N", None, Output, Continuous, Q::FzFrontLeft, WHEEL_LOAD, "Normal load of the front left wheel: static in the linear mode; with the lagged lateral load transfer (never negative) in the nonlinear mode"),
    real(25, "FzFrontRight", "N", None, Output, Continuous, Q::FzFrontRight, WHEEL_LOAD, "Normal load of the front right wheel, as FzFrontLeft"),
    real(26, "FzRearLeft", "N", None, Output, Continuous, Q::FzRearLeft, WHEEL_LOAD, "Normal load of the rear left wheel, as FzFrontLeft"),
    real(27, "FzRearRight", "N", None, Output, Continuous, Q::FzRearRight, WHEEL_LOAD, "Normal load of the rear right wheel, as FzFrontLeft"),
    real(40, "alphaFrontLag", "rad", DEG, Local, Continuous, Q::AlphaFrontLag, &["alphaFrontLag"], "Nonlinear mode: front slip angle behind the tyre relaxation (a state); held constant in the linear mode"),
    real(41, "alphaRearLag", "rad", DEG, Local, Continuous, Q::AlphaRearLag, &["alphaRearLag"], "Nonlinear mode: rear slip angle behind the tyre relaxation (a state); held constant in the linear mode"),
    real(42, "ayLoadTransfer", "m/s2", Some("g"), Local, Continuous, Q::AyLoadTransfer, &["ayLoadTransfer"], "Nonlinear mode: the lateral acceleration the load transfer follows, behind loadTransferLag (a state); held constant in the linear mode"),
    at_least(real(100, "m", "kg", None, Parameter, Fixed, Q::M, &[], "Total vehicle mass, pack included"), 0.0),
    at_least(real(101, "mb", "kg", None, Parameter, Fixed, Q::Mb, &[], "Battery pack mass"), 0.0),
    at_least(real(102, "Iz", "kg.m2", None, Parameter, Fixed, Q::Iz, &[], "Yaw inertia of the body about O plus the pack's own yaw inertia about its centre"), 0.0),
    at_least(real(103, "Izb", "kg.m2", None, Parameter, Fixed, Q::Izb, &[], "Yaw inertia of the pack about its own centre of mass"), 0.0),
    real(104, "a", "m", None, Parameter, Fixed, Q::A, &[], "Distance from O (centre of mass without the pack) to the front axle"),
    real(105, "b", "m", None, Parameter, Fixed, Q::B, &[], "Distance from O to the rear axle"),
    at_least(real(106, "Caf", "N/rad", Some("N/deg"), Parameter, Fixed, Q::Caf, &[], "Front axle cornering stiffness (positive)"), 0.0),
    at_least(real(107, "Car", "N/rad", Some("N/deg"), Parameter, Fixed, Q::Car, &[], "Rear axle cornering stiffness (positive)"), 0.0),
    at_least(real(108, "Kb", "N.m/rad", Some("N.m/deg"), Parameter, Tunable, Q::Kb, &[], "Rotation stiffness of the pack mount"), 0.0),
    at_least(real(109, "Cb", "N.m.s/rad", Some("N.m.s/deg"), Parameter, Tunable, Q::Cb, &[], "Rotation damping of the pack mount"), 0.0),
    at_least(real(110, "lc", "m", None, Parameter, Fixed, Q::Lc, &[], "Moment arm of the two linear spring-damper sets"), 0.0),
    real(111, "e1", "m", None, Parameter, Fixed, Q::E1, &[], "Pack bearing Orb ahead of O along the body x axis"),
    real(112, "e2", "m", None, Parameter, Fixed, Q::E2, &[], "Pack centre of mass ahead of Orb along the pack x axis"),
    at_least(real(113, "packStrokeMax", "rad", DEG, Parameter, Tunable, Q::PackStrokeMax, &[], "Pack stroke: free angle in the cavity, a design limit that raises packStrokeExceeded"), 0.0),
    typed(real(114, "packLocked", NO_UNIT, None, Parameter, Fixed, Q::PackLocked, &[], "True: pack bolted to the body, the conventional fixed-pack chassis"), Type::Boolean),
    at_least(real(115, "vxLow", "m/s", Some("km/h"), Parameter, Fixed, Q::VxLow, &[], "Low-speed regularisation: below it, tyre slip is divided by vxLow instead of vx"), 0.0),
    at_least(real(116, "ayLinearMax", "m/s2", Some("g"), Parameter, Tunable, Q::AyLinearMax, &[], "Lateral acceleration above which the linear tyre model is reported as out of range"), 0.0),
    typed(real(117, "dynamics", NO_UNIT, None, Parameter, Fixed, Q::Dynamics, &[], "Which equations: linear (the paper's model, exact) or nonlinear (section 8 of the model spec: Magic Formula tyres, load transfer, tyre lag, end stop)"), Type::Enumeration(&DYNAMICS)),
    real(118, "x0", "m", None, Parameter, Fixed, Q::X0, &[], "Initial position X of O on the ground"),
    real(119, "y0", "m", None, Parameter, Fixed, Q::Y0, &[], "Initial position Y of O on the ground"),
    real(120, "yaw0", "rad", DEG, Parameter, Fixed, Q::Yaw0, &[], "Initial heading on the ground"),
    between(real(121, "cgHeight", "m", None, Parameter, Fixed, Q::CgHeight, &[], "Nonlinear mode: height of the centre of mass (0.50 m: Gillespie, Fundamentals of Vehicle Dynamics, cars 0.5-0.6 m; an underfloor pack sits low)"), 0.0, 2.0),
    between(real(122, "trackFront", "m", None, Parameter, Fixed, Q::TrackFront, &[], "Nonlinear mode: front track width (1.55 m: Milliken and Milliken, Race Car Vehicle Dynamics ch. 18, saloons 1.45-1.6 m)"), 0.1, 5.0),
    between(real(123, "trackRear", "m", None, Parameter, Fixed, Q::TrackRear, &[], "Nonlinear mode: rear track width (1.55 m, as trackFront)"), 0.1, 5.0),
    between(real(124, "rollStiffnessFrontShare", "1", None, Parameter, Fixed, Q::RollStiffnessFrontShare, &[], "Nonlinear mode: front axle's share of the roll stiffness, splitting the lateral load transfer (0.6: RCVD ch. 18, road cars 0.55-0.65)"), 0.0, 1.0),
    between(real(125, "mfShapeFront", "1", None, Parameter, Fixed, Q::MfShapeFront, &[], "Nonlinear mode: Magic Formula shape factor C of the front tyres (1.3: Pacejka, Tire and Vehicle Dynamics 3rd ed. ch. 4)"), 0.0, 2.0),
    between(real(126, "mfShapeRear", "1", None, Parameter, Fixed, Q::MfShapeRear, &[], "Nonlinear mode: Magic Formula shape factor C of the rear tyres (1.3, as mfShapeFront)"), 0.0, 2.0),
    between(real(127, "mfCurvatureFront", "1", None, Parameter, Fixed, Q::MfCurvatureFront, &[], "Nonlinear mode: Magic Formula curvature factor E of the front tyres, <= 1 (0.1712: fitted to the fixed chassis's Table 7 column, bounds [-2, 1])"), -10.0, 1.0),
    between(real(128, "mfCurvatureRear", "1", None, Parameter, Fixed, Q::MfCurvatureRear, &[], "Nonlinear mode: Magic Formula curvature factor E of the rear tyres, <= 1 (0.8425: fitted as mfCurvatureFront)"), -10.0, 1.0),
    between(real(129, "loadSensitivity", "1", None, Parameter, Fixed, Q::LoadSensitivity, &[], "Nonlinear mode: degression eps of the cornering stiffness with load, K = K0 (Fz/Fz0)(1 - eps (Fz/Fz0 - 1)) (0.3: Pacejka 3rd ed. ch. 4; Gillespie fig. 6.5)"), 0.0, 1.0),
    between(real(130, "relaxationFront", "m", None, Parameter, Fixed, Q::RelaxationFront, &[], "Nonlinear mode: lateral relaxation length of the front tyres (0.9934 m: fitted to the fixed chassis's Table 7 column, bounds [0.2, 1] m; stands in for the steering compliance too)"), 1e-3, 10.0),
    between(real(131, "relaxationRear", "m", None, Parameter, Fixed, Q::RelaxationRear, &[], "Nonlinear mode: lateral relaxation length of the rear tyres (0.5 m: Pacejka 3rd ed. ch. 7, 0.3-0.7 m for car tyres)"), 1e-3, 10.0),
    between(real(132, "loadTransferLag", "s", None, Parameter, Fixed, Q::LoadTransferLag, &[], "Nonlinear mode: time constant of the lateral load transfer behind the tyre forces' lateral acceleration, standing in for the roll dynamics (0.05 s: roll mode 1.5-2 Hz, damping 0.3-0.5; Gillespie ch. 7)"), 1e-4, 10.0),
    at_least(real(133, "stopStiffness", "N.m/rad", Some("N.m/deg"), Parameter, Fixed, Q::StopStiffness, &[], "Nonlinear mode: rotational stiffness of the pack's end stop past packStrokeMax (5e6: the pack rings at about 20 Hz on it, a stiff rubber bump stop)"), 0.0),
    at_least(real(134, "stopDamping", "N.m.s/rad", Some("N.m.s/deg"), Parameter, Fixed, Q::StopDamping, &[], "Nonlinear mode: rotational damping of the end stop at full engagement (2.5e4: damping ratio about 0.3 on the stop)"), 0.0),
    between(real(135, "stopDampingOnset", "rad", DEG, Parameter, Fixed, Q::StopDampingOnset, &[], "Nonlinear mode: penetration over which the stop's damping engages, keeping the stop moment continuous at contact (0.05 deg)"), 1e-9, 0.1),
    real(200, "l", "m", None, Calc, Fixed, Q::Wheelbase, &["a", "b"], "Wheelbase a + b"),
    real(201, "springStiffness", "N/m", None, Calc, Tunable, Q::SpringStiffness, &["Kb", "lc"], "Stiffness kb of each linear spring, Kb / (2 lc^2)"),
    real(202, "damperCoefficient", "N.s/m", None, Calc, Tunable, Q::DamperCoefficient, &["Cb", "lc"], "Coefficient cb of each linear damper, Cb / (2 lc^2)"),
    real(203, "packDampingRatio", "1", None, Calc, Tunable, Q::PackDampingRatio, &["Kb", "Cb", "Izb"], "Damping ratio of the pack on a still body, Cb / (2 sqrt(Kb Izb))"),
    real(204, "packNaturalFrequency", "Hz", None, Calc, Tunable, Q::PackNaturalFrequency, &["Kb", "Izb"], "Undamped natural frequency of the pack on a still body, sqrt(Kb/Izb) / (2 pi)"),
    real(205, "understeerGradient", "s2/m2", None, Calc, Fixed, Q::UndersteerGradient, &["m", "a", "b", "Caf", "Car"], "Understeer gradient m/l^2 (b/Caf - a/Car); steady yaw gain vx / (l (1 + K vx^2))"),
    real(50, "der(vy)", "m/s2", None, Local, Continuous, Q::DerVy, WHOLE_MODEL, "Time derivative of vy (Model Exchange state derivative)"),
    real(51, "der(yawRate)", "rad/s2", Some("deg/s2"), Local, Continuous, Q::DerYawRate, WHOLE_MODEL, "Yaw acceleration of the body (Model Exchange state derivative)"),
    real(52, "der(packRate)", "rad/s2", Some("deg/s2"), Local, Continuous, Q::DerPackRate, WHOLE_MODEL, "Yaw acceleration of the pack relative to the body (Model Exchange state derivative)"),
    real(53, "der(packAngle)", "rad/s", DEG_S, Local, Continuous, Q::DerPackAngle, &["packRate"], "Time derivative of packAngle, equal to packRate (Model Exchange state derivative)"),
    real(54, "der(alphaFrontLag)", "rad/s", DEG_S, Local, Continuous, Q::DerAlphaFrontLag, FRONT_LAG, "Time derivative of alphaFrontLag: (kinematic slip - alphaFrontLag) vx / relaxationFront; 0 in the linear mode"),
    real(55, "der(alphaRearLag)", "rad/s", DEG_S, Local, Continuous, Q::DerAlphaRearLag, REAR_LAG, "Time derivative of alphaRearLag; 0 in the linear mode"),
    real(56, "der(ayLoadTransfer)", "m/s3", None, Local, Continuous, Q::DerAyLoadTransfer, TRANSFER_LAG, "Time derivative of ayLoadTransfer; 0 in the linear mode"),
    real(57, "der(x)", "m/s", None, Local, Continuous, Q::DerX, POSE_RATE, "Time derivative of x"),
    real(58, "der(y)", "m/s", None, Local, Continuous, Q::DerY, POSE_RATE, "Time derivative of y"),
    real(59, "der(yaw)", "rad/s", DEG_S, Local, Continuous, Q::DerYaw, &["yawRate"], "Time derivative of yaw, equal to yawRate"),
    real(4, "packTorque", "N.m", None, Input, Continuous, Q::PackTorque, &[], "Actuator torque between body and pack, on the pack about +z (turning it to the left relative to the body), the reaction on the body; clipped to packTorqueMax, ignored when the pack is locked"),
    at_least(real(136, "packTorqueMax", "N.m", None, Parameter, Tunable, Q::PackTorqueMax, &[], "Largest torque the pack's actuator applies; a larger packTorque is clipped to it and raises packTorqueLimited (500 N.m by default: 2.5 times the spring moment at the 8 deg stroke)"), 0.0),
    typed(real(32, "packTorqueLimited", NO_UNIT, None, Output, Discrete, Q::PackTorqueLimited, &["packTorque", "packTorqueMax", "packLocked"], "True while |packTorque| > packTorqueMax at the communication point: the actuator applies packTorqueMax with packTorque's sign"), Type::Boolean),
    real(33, "packActuatorPower", "W", None, Output, Continuous, Q::PackActuatorPower, ACTUATOR_POWER, "Mechanical power of the actuator, applied torque times packRate: positive while it drives the pack, negative while the pack drives it (electrical losses left out)"),
    real(34, "packEnergyDrawn", "J", None, Output, Continuous, Q::PackEnergyDrawn, &[], "Energy the actuator has put into the pack since the start, the integral of max(packActuatorPower, 0), summed over communication steps (Model Exchange: completed integrator steps)"),
    real(35, "packEnergyReturned", "J", None, Output, Continuous, Q::PackEnergyReturned, &[], "Energy the pack has given back to the actuator since the start, the integral of max(-packActuatorPower, 0), summed as packEnergyDrawn"),
];

const RAD_TO_DEG: f64 = 180.0 / PI;
const DEG_TO_RAD: f64 = PI / 180.0;
const STANDARD_GRAVITY: f64 = 9.80665;

/// SI units with their exponents of kg, m, s, A, K, mol, cd, rad, and display units.
pub static UNITS: [Unit; 22] = [
    Unit { name: "1", base: [0, 0, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "rad", base: [0, 0, 0, 0, 0, 0, 0, 1], display: &[("deg", RAD_TO_DEG)] },
    Unit { name: "rad/s", base: [0, 0, -1, 0, 0, 0, 0, 1], display: &[("deg/s", RAD_TO_DEG)] },
    Unit { name: "rad/s2", base: [0, 0, -2, 0, 0, 0, 0, 1], display: &[("deg/s2", RAD_TO_DEG)] },
    Unit { name: "m/s", base: [0, 1, -1, 0, 0, 0, 0, 0], display: &[("km/h", 3.6)] },
    Unit { name: "m/s2", base: [0, 1, -2, 0, 0, 0, 0, 0], display: &[("g", 1.0 / STANDARD_GRAVITY)] },
    Unit { name: "kg", base: [1, 0, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "kg.m2", base: [1, 2, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "m", base: [0, 1, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "N", base: [1, 1, -2, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "N.m", base: [1, 2, -2, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "N/rad", base: [1, 1, -2, 0, 0, 0, 0, -1], display: &[("N/deg", DEG_TO_RAD)] },
    Unit { name: "N.m/rad", base: [1, 2, -2, 0, 0, 0, 0, -1], display: &[("N.m/deg", DEG_TO_RAD)] },
    Unit { name: "N.m.s/rad", base: [1, 2, -1, 0, 0, 0, 0, -1], display: &[("N.m.s/deg", DEG_TO_RAD)] },
    Unit { name: "N/m", base: [1, 0, -2, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "N.s/m", base: [1, 0, -1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "Hz", base: [0, 0, -1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "s2/m2", base: [0, -2, 2, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "s", base: [0, 0, 1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "m/s3", base: [0, 1, -3, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "W", base: [1, 2, -3, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "J", base: [1, 2, -2, 0, 0, 0, 0, 0], display: &[] },
];
