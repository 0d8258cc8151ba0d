//! The committed model descriptions cannot drift from the code, and the packaged FMUs hold
//! what the build produced and export exactly the standard's functions.

#[macro_use]
#[path = "../../tests/support/packaged_fmu.rs"]
mod packaged_fmu;

generated_files_tests! {
    model: steering_generator,
    identifier: "SteeringGenerator",
    env: "STEERING_FMU_PATH",
    env3: "STEERING_FMU3_PATH",
    root: concat!(env!("CARGO_MANIFEST_DIR"), "/.."),
}
