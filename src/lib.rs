//! FMI 2.0 Co-Simulation FMU of an electric-vehicle chassis whose battery pack swings in yaw.
//!
//! `model` is the chassis and knows nothing of FMI; `fmi2` (the `fmi2-export` crate of this
//! workspace) is a generic FMI 2.0 boundary; `variables` is the one table that connects them;
//! `chassis_fmu` adapts one to the other; `exports` is the C API.

pub mod chassis_fmu;
pub mod model;
pub mod variables;

pub use fmi2_export as fmi2;

/// The model that `exports` exports from this library.
pub type ExportedModel = chassis_fmu::ChassisFmu;

/// The FMI 2.0 functions, shared by every FMU of this workspace.
#[path = "../fmi2-export/src/exports.rs"]
pub mod exports;

/// With the `panic-hook` feature, a steer angle of exactly this value panics inside the
/// model, to test that no panic crosses the C boundary.
#[cfg(feature = "panic-hook")]
pub const PANIC_TRIGGER_DELTA: f64 = 1234.5;

/// The complete modelDescription.xml of this FMU.
pub fn model_description() -> String {
    fmi2::description::model_description::<ExportedModel>()
}

pub mod documentation;

/// The C header of the exported functions, as cbindgen generated it from `exports`.
pub const C_HEADER: &str = include_str!(concat!(env!("OUT_DIR"), "/OscillatablePackChassis.h"));
