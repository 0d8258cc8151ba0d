//! THE table of the driver's variables: modelDescription.xml, get/set, the FMU-state
//! serialization and the documentation are generated from it. Value references are explicit
//! and stable. The inputs carry the names of the chassis's outputs they are connected to.
#![forbid(unsafe_code)]

use std::f64::consts::PI;

use fmu_export::core::rows::{at_least, parameter, real, typed};
use fmu_export::{Causality, ContinuousState, Enumeration, Item, Table, Type, Unit, Variability, Variable};

/// What a variable is on the model side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    // Inputs
    X,
    Y,
    Yaw,
    Vx,
    Vy,
    YawRate,
    // Outputs
    Delta,
    SteeringWheelAngle,
    LateralError,
    HeadingError,
    ConeClearance,
    CourseDone,
    // State derivative (Model Exchange)
    DerSteeringWheelAngle,
    // Parameters
    Course,
    PathFile,
    VehicleWidth,
    VehicleLength,
    CourseStartX,
    LineMargin,
    PreviewTime,
    SteeringWeight,
    PreviewDistanceMin,
    SteeringRatio,
    SteeringRateMax,
    NeuromuscularLag,
    ModelMass,
    ModelYawInertia,
    ModelFrontAxleDistance,
    ModelRearAxleDistance,
    ModelCorneringStiffnessFront,
    ModelCorneringStiffnessRear,
    // Calculated parameter
    CourseLength,
}

use Causality::{CalculatedParameter as Calc, Input, Local, Output, Parameter};
use Quantity as Q;
use Variability::{Continuous, Discrete, Fixed};

const DEG: Option<&str> = Some("deg");
const DEG_S: Option<&str> = Some("deg/s");

/// The course the driver follows.
pub static COURSE: Enumeration = Enumeration {
    name: "Course",
    description: "The path the driver follows",
    items: &[
        Item {
            name: "iso3888_1",
            value: 1,
            description: "ISO 3888-1 double lane change (125 m), lane widths from vehicleWidth",
        },
        Item {
            name: "iso3888_2",
            value: 2,
            description: "ISO 3888-2 obstacle avoidance (61 m), lane widths from vehicleWidth",
        },
        Item { name: "file", value: 3, description: "The polyline of pathFile, in ground coordinates; no cones" },
    ],
};

/// Values of COURSE's items.
pub const COURSE_ISO3888_1: i32 = 1;
pub const COURSE_ISO3888_2: i32 = 2;
pub const COURSE_FILE: i32 = 3;

/// What the path is made of.
const PATH: &[&str] = &["course", "pathFile", "vehicleWidth", "vehicleLength", "courseStartX", "lineMargin"];
/// What the steering command is computed from.
macro_rules! command {
    ($($extra:literal),*) => {
        &[$($extra,)* "x", "y", "yaw", "vx", "vy", "yawRate", "steeringWheelAngle", "course", "pathFile", "vehicleWidth",
          "vehicleLength", "courseStartX", "lineMargin", "previewTime", "steeringWeight", "previewDistanceMin", "steeringRatio", "steeringRateMax",
          "neuromuscularLag", "modelMass", "modelYawInertia", "modelFrontAxleDistance", "modelRearAxleDistance",
          "modelCorneringStiffnessFront", "modelCorneringStiffnessRear"]
    };
}

/// The continuous state: the steering-wheel angle, behind the lag and the rate limit.
pub static STATES: [ContinuousState; 1] =
    [ContinuousState { state: "steeringWheelAngle", derivative: "der(steeringWheelAngle)" }];

// One row per line, like a table.
#[rustfmt::skip]
pub static VARIABLES: [Variable<Quantity>; 32] = [
    real(1, "x", "m", None, Input, Continuous, Q::X, &[], "Position X of the car's reference point O on the ground"),
    real(2, "y", "m", None, Input, Continuous, Q::Y, &[], "Position Y of O on the ground"),
    real(3, "yaw", "rad", DEG, Input, Continuous, Q::Yaw, &[], "Heading of the car on the ground, from the x axis, positive to the left"),
    real(4, "vx", "m/s", Some("km/h"), Input, Continuous, Q::Vx, &[], "Longitudinal speed (the preview distance grows with it; a negative value counts as 0)"),
    real(5, "yawRate", "rad/s", DEG_S, Input, Continuous, Q::YawRate, &[], "Yaw rate of the car, positive turning left"),
    real(6, "vy", "m/s", None, Input, Continuous, Q::Vy, &[], "Lateral velocity of O in the car's frame, positive to the left (the chassis's vy): with yawRate, the state of the driver's internal model"),
    real(10, "delta", "rad", DEG, Output, Continuous, Q::Delta, &["steeringWheelAngle", "steeringRatio"], "Front wheel steer angle, steeringWheelAngle / steeringRatio, positive to the left"),
    real(11, "steeringWheelAngle", "rad", DEG, Output, Continuous, Q::SteeringWheelAngle, &["steeringWheelAngle"], "Steering-wheel angle (a state): the law's command behind the neuromuscular lag and the rate limit; 0 at the start"),
    real(12, "lateralError", "m", None, Output, Continuous, Q::LateralError, &["x", "y", "course", "pathFile", "vehicleWidth", "vehicleLength", "courseStartX", "lineMargin"], "Signed distance of O from the reference path, positive when O is to the left of it"),
    real(13, "headingError", "rad", DEG, Output, Continuous, Q::HeadingError, &["x", "y", "yaw", "course", "pathFile", "vehicleWidth", "vehicleLength", "courseStartX", "lineMargin"], "yaw minus the path's direction at the point nearest to O, in [-pi, pi]"),
    real(14, "coneClearance", "m", None, Output, Continuous, Q::ConeClearance, &["x", "y", "yaw", "course", "vehicleWidth", "vehicleLength", "courseStartX"], "Smallest distance from the footprint (vehicleLength x vehicleWidth centred at O along yaw) to a cone of the ISO course (cones as points on the lane edges); <= 0 when a cone is touched or inside; 1000 m for course = file (no cones)"),
    typed(real(15, "courseDone", "", None, Output, Discrete, Q::CourseDone, &["x", "y", "course", "pathFile", "vehicleWidth", "vehicleLength", "courseStartX", "lineMargin"], "True when O is past the course's exit line (for a path file: past the line through its last point, across its last segment)"), Type::Boolean),
    real(16, "der(steeringWheelAngle)", "rad/s", DEG_S, Local, Continuous, Q::DerSteeringWheelAngle, command!(), "Steering-wheel rate: (command - steeringWheelAngle) / neuromuscularLag, limited to +-steeringRateMax"),
    typed(real(100, "course", "", None, Parameter, Fixed, Q::Course, &[], "The course: iso3888_1, iso3888_2 or file (pathFile)"), Type::Enumeration(&COURSE)),
    typed(real(101, "pathFile", "", None, Parameter, Fixed, Q::PathFile, &[], "For course = file: CSV of x,y in m (header optional, at least 2 points, no repeated point); a relative path is in the FMU's resources folder; read at fmi2ExitInitializationMode"), Type::String),
    at_least(parameter(102, "vehicleWidth", "m", None, Q::VehicleWidth, "Width of the car: the ISO lane widths and the footprint"), 0.0),
    at_least(parameter(103, "vehicleLength", "m", None, Q::VehicleLength, "Length of the car's footprint, centred at O (the ISO reference line keeps this footprint lineMargin from the cones)"), 0.0),
    parameter(104, "courseStartX", "m", None, Q::CourseStartX, "x of the ISO course's entry line; the course runs along +x from there, the entry lane's centre on y = 0 (not used by course = file)"),
    at_least(parameter(119, "lineMargin", "m", None, Q::LineMargin, "ISO courses: the reference line is the smoothest whose footprint (vehicleLength x vehicleWidth along the line) keeps this distance from every cone (>= 0; too large for the lanes is an error at initialization)"), 0.0),
    at_least(parameter(105, "previewTime", "s", None, Q::PreviewTime, "Preview horizon of the LQ preview control: the path's lateral position every 0.02 s of travel over it (at least previewDistanceMin / vx) enters the command, with gains from the DARE"), 0.0),
    at_least(parameter(120, "steeringWeight", "1", None, Q::SteeringWeight, "LQ preview cost: weight of the squared rate of the hands (command minus front wheel angle, rad2) against the squared lateral error (m2), per 0.02 s step (> 0)"), 0.0),
    at_least(parameter(106, "previewDistanceMin", "m", None, Q::PreviewDistanceMin, "Shortest preview distance (> 0)"), 0.0),
    at_least(parameter(109, "steeringRatio", "1", None, Q::SteeringRatio, "Steering-wheel angle per front wheel angle (> 0)"), 0.0),
    at_least(parameter(110, "steeringRateMax", "rad/s", DEG_S, Q::SteeringRateMax, "Fastest steering-wheel rate (> 0)"), 0.0),
    at_least(parameter(111, "neuromuscularLag", "s", None, Q::NeuromuscularLag, "Time constant of the first-order neuromuscular lag between command and steering-wheel angle (> 0)"), 0.0),
    at_least(parameter(113, "modelMass", "kg", None, Q::ModelMass, "The driver's internal single-track model of the car: mass (> 0)"), 0.0),
    at_least(parameter(114, "modelYawInertia", "kg.m2", None, Q::ModelYawInertia, "The driver's internal model: yaw inertia about O (> 0)"), 0.0),
    at_least(parameter(115, "modelFrontAxleDistance", "m", None, Q::ModelFrontAxleDistance, "The driver's internal model: O to the front axle (> 0)"), 0.0),
    at_least(parameter(116, "modelRearAxleDistance", "m", None, Q::ModelRearAxleDistance, "The driver's internal model: O to the rear axle (> 0)"), 0.0),
    at_least(parameter(117, "modelCorneringStiffnessFront", "N/rad", None, Q::ModelCorneringStiffnessFront, "The driver's internal model: front axle cornering stiffness (> 0)"), 0.0),
    at_least(parameter(118, "modelCorneringStiffnessRear", "N/rad", None, Q::ModelCorneringStiffnessRear, "The driver's internal model: rear axle cornering stiffness (> 0)"), 0.0),
    real(50, "courseLength", "m", None, Calc, Fixed, Q::CourseLength, PATH, "From the entry line to the exit line along x (ISO), or the arc length of the path file"),
];

/// The variables and the state, checked when this crate compiles.
pub static TABLE: Table<Quantity> = Table::new(&VARIABLES, &STATES);

const RAD_TO_DEG: f64 = 180.0 / PI;

/// SI units with their exponents of kg, m, s, A, K, mol, cd, rad, and display units.
pub static UNITS: [Unit; 9] = [
    Unit { name: "kg", base: [1, 0, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "kg.m2", base: [1, 2, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "N/rad", base: [1, 1, -2, 0, 0, 0, 0, -1], display: &[] },
    Unit { name: "1", base: [0, 0, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "m", base: [0, 1, 0, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "s", base: [0, 0, 1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "rad", base: [0, 0, 0, 0, 0, 0, 0, 1], display: &[("deg", RAD_TO_DEG)] },
    Unit { name: "rad/s", base: [0, 0, -1, 0, 0, 0, 0, 1], display: &[("deg/s", RAD_TO_DEG)] },
    Unit { name: "m/s", base: [0, 1, -1, 0, 0, 0, 0, 0], display: &[("km/h", 3.6)] },
];
