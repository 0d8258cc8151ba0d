//! FMI 2.0 and 3.0 FMU of a path-following driver: it steers a car (the OscillatablePackChassis FMU
//! of this workspace, or any FMU with a pose output and a steer-angle input) through the
//! ISO 3888-1 double lane change, the ISO 3888-2 obstacle avoidance course or a path file.
//!
//! `course` (the ISO geometry and the cones), `path` (polylines, projection, the path file) and
//! `driver` (the control law, the steering states, the cone clearance) are the model and know
//! nothing of FMI; `fmu_export` (the FMI layer of this workspace) is the generic FMI 2.0
//! and 3.0 boundary; `variables` is the table that connects them; `follower_fmu` adapts one to the
//! other; the one `export_fmu!` line below is the C API.

pub mod course;
pub mod driver;
pub mod follower_fmu;
pub mod line;
pub mod lp;
pub mod path;
pub mod variables;

pub use fmu_export;

/// The model this library exports.
pub type ExportedModel = follower_fmu::FollowerFmu;

fmu_export::export_fmu!(ExportedModel);

/// The complete modelDescription.xml of this FMU.
pub fn model_description() -> String {
    fmu_export::fmi2::description::model_description::<ExportedModel>()
}
