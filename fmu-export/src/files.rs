//! The files generated from a model's table, printed for packaging: each FMU crate's
//! `<package>-files` program is `fn main() -> ExitCode { fmu_export::files::main::<MyModel>() }`.
//! (One program for every FMU of a workspace cannot be linked: each FMU defines the same
//! `#[no_mangle]` fmi2 functions.)
#![forbid(unsafe_code)]

use std::process::ExitCode;

use crate::core::model::FmuModel;

/// The files by the name `cargo xtask` asks for them.
pub fn file<M: FmuModel>(what: &str) -> Option<String> {
    Some(match what {
        "model-description" => crate::fmi2::description::model_description::<M>(),
        "model-description-fmi3" => crate::fmi3::description::model_description::<M>(),
        "documentation" => crate::core::documentation::index_html::<M>(),
        "documentation-fmi3" => crate::core::documentation::index_html_fmi3::<M>(),
        "variables-markdown" => crate::core::documentation::variables_markdown::<M>(),
        "model-identifier" => M::MODEL_IDENTIFIER.to_owned(),
        _ => return None,
    })
}

/// Prints the file named by the first argument.
pub fn main<M: FmuModel>() -> ExitCode {
    main_with::<M>(&[])
}

/// As `main`, with files of the FMU's own by name (a C header its build script wrote).
pub fn main_with<M: FmuModel>(own: &[(&str, &str)]) -> ExitCode {
    let what = std::env::args().nth(1).unwrap_or_default();
    let own_file = own.iter().find(|(name, _)| *name == what).map(|(_, text)| text.to_string());
    match own_file.or_else(|| file::<M>(&what)) {
        Some(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("usage: fmu-files model-description | model-description-fmi3 | documentation | documentation-fmi3 | variables-markdown | model-identifier");
            ExitCode::FAILURE
        }
    }
}
