//! Prints a file generated from the variable table, for `cargo xtask fmu` (which runs
//! `<package>-files` of every FMU package); `header` is this FMU's C header.
fn main() -> std::process::ExitCode {
    use oscillatable_pack_chassis::{ExportedModel, C_HEADER};
    fmu_export::files::main_with::<ExportedModel>(&[("header", C_HEADER)])
}
