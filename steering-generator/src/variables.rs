//! THE table of the generator's variables: modelDescription.xml, get/set and the FMU-state
//! serialization are generated from it. Value references are explicit and stable. `delta`
//! has value reference 1 like the chassis's input it is meant to drive.
#![forbid(unsafe_code)]

use std::f64::consts::PI;

use fmu_export::core::rows::{at_least, parameter, real};
use fmu_export::{Causality, Table, Unit, Variability, Variable};
use Causality::Output;
use Variability::Continuous;

/// What a variable is on the model side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Delta,
    Offset,
    StartTime,
    StepAmplitude,
    RampAmplitude,
    RampDuration,
    SineAmplitude,
    SineFrequency,
    ChirpAmplitude,
    ChirpStartFrequency,
    ChirpEndFrequency,
    ChirpDuration,
    SineWithDwellAmplitude,
    SineWithDwellFrequency,
    DwellTime,
    SteeringRatio,
    SteeringWheelAngle,
}

use Quantity as Q;

const DEG: Option<&str> = Some("deg");

/// An angle parameter, in rad and shown in deg. Every parameter is fixed, so the signal is
/// one function of time from start to end.
const fn angle(vr: u32, name: &'static str, key: Quantity, description: &'static str) -> Variable<Quantity> {
    parameter(vr, name, "rad", DEG, key, description)
}

/// What `delta` is computed from at initialization: every parameter (it has no input).
const ALL_PARAMETERS: &[&str] = &[
    "offset",
    "startTime",
    "stepAmplitude",
    "rampAmplitude",
    "rampDuration",
    "sineAmplitude",
    "sineFrequency",
    "chirpAmplitude",
    "chirpStartFrequency",
    "chirpEndFrequency",
    "chirpDuration",
    "sineWithDwellAmplitude",
    "sineWithDwellFrequency",
    "dwellTime",
    "steeringRatio",
];

// One row per line, like a table.
#[rustfmt::skip]
pub static VARIABLES: [Variable<Quantity>; 17] = [
    real(1, "delta", "rad", DEG, Output, Continuous, Q::Delta, ALL_PARAMETERS, "Front wheel steer angle, positive to the left: offset + step + ramp + sine + sweep + sine with dwell, each from startTime; \
                                                                             at a communication point t exactly its value at t"),
    real(2, "steeringWheelAngle", "rad", DEG, Output, Continuous, Q::SteeringWheelAngle, ALL_PARAMETERS, "Steering-wheel angle that turns the front wheels by delta: delta steeringRatio"),
    angle(100, "offset", Q::Offset, "Constant added for all time, before startTime too"),
    parameter(101, "startTime", "s", None, Q::StartTime, "Time at which the step, ramp, sine and sweep begin (each is 0 before)"),
    angle(102, "stepAmplitude", Q::StepAmplitude, "Step: this value from startTime on (0: no step)"),
    angle(103, "rampAmplitude", Q::RampAmplitude, "Ramp: rises linearly from 0 at startTime to this value at startTime + rampDuration, then holds (0: no ramp)"),
    at_least(parameter(104, "rampDuration", "s", None, Q::RampDuration, "Ramp: time to reach rampAmplitude (> 0); the steer rate is rampAmplitude / rampDuration"), 0.0),
    angle(105, "sineAmplitude", Q::SineAmplitude, "Sine: sineAmplitude sin(2 pi sineFrequency (t - startTime)) from startTime on (0: no sine)"),
    at_least(parameter(106, "sineFrequency", "Hz", None, Q::SineFrequency, "Sine: frequency"), 0.0),
    angle(107, "chirpAmplitude", Q::ChirpAmplitude, "Linear sine sweep: amplitude (0: no sweep)"),
    at_least(parameter(108, "chirpStartFrequency", "Hz", None, Q::ChirpStartFrequency, "Linear sine sweep: frequency at startTime"), 0.0),
    at_least(parameter(109, "chirpEndFrequency", "Hz", None, Q::ChirpEndFrequency, "Linear sine sweep: frequency reached at startTime + chirpDuration and held afterwards"), 0.0),
    at_least(parameter(110, "chirpDuration", "s", None, Q::ChirpDuration, "Linear sine sweep: time in which the frequency runs from chirpStartFrequency to chirpEndFrequency (> 0)"), 0.0),
    angle(111, "sineWithDwellAmplitude", Q::SineWithDwellAmplitude, "Sine with dwell (FMVSS 126, UN R140, ISO 19365): steering-wheel angle amplitude; delta's is this / steeringRatio. \
                                                                      Up to this at a quarter period, down to minus this at three quarters, held for dwellTime, back to 0 at 1 / sineWithDwellFrequency + dwellTime after startTime (0: none)"),
    at_least(parameter(112, "sineWithDwellFrequency", "Hz", None, Q::SineWithDwellFrequency, "Sine with dwell: frequency (> 0; the standard's 0.7 Hz)"), 0.0),
    at_least(parameter(113, "dwellTime", "s", None, Q::DwellTime, "Sine with dwell: time the second peak is held (the standard's 0.5 s)"), 0.0),
    at_least(parameter(114, "steeringRatio", "1", None, Q::SteeringRatio, "Steering-wheel angle over front wheel steer angle (> 0); the PathFollower driver's default"), 0.0),
];

/// The generator has no continuous states: Co-Simulation only.
pub static TABLE: Table<Quantity> = Table::new(&VARIABLES, &[]);

const RAD_TO_DEG: f64 = 180.0 / PI;

/// SI units with their exponents of kg, m, s, A, K, mol, cd, rad, and display units.
pub static UNITS: [Unit; 4] = [
    Unit { name: "rad", base: [0, 0, 0, 0, 0, 0, 0, 1], display: &[("deg", RAD_TO_DEG)] },
    Unit { name: "s", base: [0, 0, 1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "Hz", base: [0, 0, -1, 0, 0, 0, 0, 0], display: &[] },
    Unit { name: "1", base: [0, 0, 0, 0, 0, 0, 0, 0], display: &[] },
];
