//! The FMUs of this workspace and the chassis's step steer, for the runner's tests and its
//! benchmark alike: the benchmark times the case the tests check.

use std::path::PathBuf;

use fmi_batch_runner::{Case, Signal, Value};

/// `file` under fmus/ (from `cargo xtask fmu`), or the path in `$env`; a missing FMU fails.
pub fn packaged_fmu(env: &str, file: &str) -> PathBuf {
    let path = std::env::var_os(env)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fmus").join(file));
    assert!(path.is_file(), "FMU not found at {}: run `cargo xtask fmu` first (or set {env})", path.display());
    path
}

/// The chassis: $FMU_PATH, by default fmus/OscillatablePackChassis.fmu.
pub fn chassis_path() -> PathBuf {
    packaged_fmu("FMU_PATH", "OscillatablePackChassis.fmu")
}

/// Speed of the step steer (the paper's 100 km/h) [m/s].
pub const VX: f64 = 100.0 / 3.6;
/// Communication step of the step steer [s].
pub const H: f64 = 1e-3;

/// The steer of the step steer at the `steps` communication points from 0: a 0.1 s ramp to
/// `amplitude` rad from 0.5 s, sampled at mid-step as demo/chassis_demo/step_steer.py holds it.
pub fn steer_ramp(amplitude: f64, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let times: Vec<f64> = (0..steps).map(|k| k as f64 * H).collect();
    let values = times.iter().map(|t| amplitude * ((t + 0.5 * H - 0.5) / 0.1).clamp(0.0, 1.0)).collect();
    (times, values)
}

/// A step steer of `amplitude` rad over `steps` steps with the pack mount (kb, cb).
pub fn step_steer(kb: f64, cb: f64, amplitude: f64, locked: bool, steps: usize) -> Case {
    let (times, values) = steer_ramp(amplitude, steps);
    Case {
        start_values: vec![
            ("Kb".into(), Value::Real(kb)),
            ("Cb".into(), Value::Real(cb)),
            ("packLocked".into(), Value::Boolean(locked)),
        ],
        inputs: vec![Signal::new("delta", times, values), Signal::constant("vx", VX)],
        stop_time: steps as f64 * H,
        step_size: H,
        ..Case::default()
    }
}
