//! Prints a file generated from the variable table, for `cargo xtask fmu` (which runs
//! `<package>-files` of every FMU package).
fn main() -> std::process::ExitCode {
    fmu_export::files::main::<steering_generator::ExportedModel>()
}
