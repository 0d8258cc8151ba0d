//! FMI 2.0 and 3.0 FMU (Co-Simulation and Model Exchange) of an electric-vehicle chassis
//! whose battery pack swings in yaw.
//!
//! `model` is the chassis and knows nothing of FMI; `fmu_export` (the FMI layer of this
//! workspace) is the generic FMI 2.0 and 3.0 boundary; `variables` is the one table that connects them;
//! `chassis_fmu` adapts one to the other; the one `export_fmu!` line below is the C API.

pub mod chassis_fmu;
pub mod model;
pub mod variables;

pub use fmu_export;

/// The model this library exports.
pub type ExportedModel = chassis_fmu::ChassisFmu;

fmu_export::export_fmu!(ExportedModel);

/// With the `panic-hook` feature, a steer angle of exactly this value panics inside the
/// model, to test that no panic crosses the C boundary.
#[cfg(feature = "panic-hook")]
pub const PANIC_TRIGGER_DELTA: f64 = 1234.5;

/// The complete modelDescription.xml of this FMU.
pub fn model_description() -> String {
    fmu_export::fmi2::description::model_description::<ExportedModel>()
}

/// The C header of the exported functions, as cbindgen generated it from `export_fmu!`.
pub const C_HEADER: &str = include_str!(concat!(env!("OUT_DIR"), "/OscillatablePackChassis.h"));
