//! FMI 2.0 and 3.0 Co-Simulation FMU of a steering signal generator, to drive the
//! OscillatablePackChassis FMU of this workspace (or any FMU with a steer-angle input) in a
//! system simulation.
//!
//! `signal` is the signal and knows nothing of FMI; `fmu_export` (the FMI layer of this
//! workspace) is the generic FMI 2.0 and 3.0 boundary; `variables` is the table that connects them;
//! `generator_fmu` adapts one to the other; the one `export_fmu!` line below is the C API.

pub mod generator_fmu;
pub mod signal;
pub mod variables;

pub use fmu_export;

/// The model this library exports.
pub type ExportedModel = generator_fmu::GeneratorFmu;

fmu_export::export_fmu!(ExportedModel);

/// The complete modelDescription.xml of this FMU.
pub fn model_description() -> String {
    fmu_export::fmi2::description::model_description::<ExportedModel>()
}
