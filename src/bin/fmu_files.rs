//! Prints one of the files generated from the variable table, for `cargo xtask fmu`:
//! `model-description`, `documentation` (documentation/index.html) or `header` (the C header).
use std::process::ExitCode;

fn main() -> ExitCode {
    let text = match std::env::args().nth(1).as_deref() {
        Some("model-description") => oscillatable_pack_chassis::model_description(),
        Some("documentation") => oscillatable_pack_chassis::documentation::index_html(),
        Some("header") => oscillatable_pack_chassis::C_HEADER.to_owned(),
        _ => {
            eprintln!("usage: fmu-files model-description | documentation | header");
            return ExitCode::FAILURE;
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
