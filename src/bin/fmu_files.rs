//! Prints one of the files generated from the variable table, for `cargo xtask fmu`:
//! `model-description`, `documentation` (documentation/index.html), `header` (the C header)
//! or `variables-markdown` (the README's variable table).
use std::process::ExitCode;

fn main() -> ExitCode {
    let text = match std::env::args().nth(1).as_deref() {
        Some("model-description") => oscillatable_pack_chassis::model_description(),
        Some("documentation") => oscillatable_pack_chassis::documentation::index_html(),
        Some("header") => oscillatable_pack_chassis::C_HEADER.to_owned(),
        Some("variables-markdown") => oscillatable_pack_chassis::documentation::variables_markdown(),
        _ => {
            eprintln!("usage: fmu-files model-description | documentation | header | variables-markdown");
            return ExitCode::FAILURE;
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
