//! Prints one of the files generated from the variable table, for the packaging:
//! `model-description` (modelDescription.xml) or `documentation` (documentation/index.html).
use std::process::ExitCode;

fn main() -> ExitCode {
    let text = match std::env::args().nth(1).as_deref() {
        Some("model-description") => steering_generator::model_description(),
        Some("documentation") => steering_generator::documentation_html(),
        _ => {
            eprintln!("usage: steering-fmu-files model-description | documentation");
            return ExitCode::FAILURE;
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
