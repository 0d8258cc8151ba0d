//! FMI 2.0 Co-Simulation FMU of a steering signal generator, to drive the
//! OscillatablePackChassis FMU of this workspace (or any FMU with a steer-angle input) in a
//! system simulation.
//!
//! `signal` is the signal and knows nothing of FMI; `fmi2` (the `fmi2-export` crate of this
//! workspace) is the generic FMI 2.0 boundary; `variables` is the table that connects them;
//! `generator_fmu` adapts one to the other; `exports` is the C API.

pub mod generator_fmu;
pub mod signal;
pub mod variables;

pub use fmi2_export as fmi2;

/// The model that `exports` exports from this library.
pub type ExportedModel = generator_fmu::GeneratorFmu;

/// The FMI 2.0 functions, shared by every FMU of this workspace.
#[path = "../../fmi2-export/src/exports.rs"]
pub mod exports;

/// The complete modelDescription.xml of this FMU.
pub fn model_description() -> String {
    fmi2::description::model_description::<ExportedModel>()
}

/// documentation/index.html of the FMU: the signal's formula and the variable table.
pub fn documentation_html() -> String {
    use fmi2::{FmuModel, Type};
    let escape = |s: &str| s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let mut start = ExportedModel::new();
    let rows: String = variables::VARIABLES
        .iter()
        .map(|v| {
            let unit = match v.ty {
                Type::Real { unit, .. } => unit,
                Type::Boolean => "",
            };
            let start = if v.is_settable() {
                match start.get(v.key) {
                    Ok(fmi2::Value::Real(x)) => format!("{x:?}"),
                    _ => String::new(),
                }
            } else {
                String::new()
            };
            format!(
                "<tr><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                v.vr,
                v.name,
                v.causality,
                unit,
                start,
                escape(v.description)
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>SteeringGenerator</title></head>\n<body>\n\
         <h1>SteeringGenerator</h1>\n<p>{}</p>\n<pre>{}</pre>\n\
         <table border=\"1\">\n<tr><th>vr</th><th>name</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n{rows}</table>\n\
         </body>\n</html>\n",
        escape(ExportedModel::DESCRIPTION),
        escape(
            "tau = t - startTime; every term is 0 for tau < 0\n\
             delta = offset + stepAmplitude + rampAmplitude min(tau / rampDuration, 1)\n\
             \x20     + sineAmplitude sin(2 pi sineFrequency tau) + chirpAmplitude sin(phi(tau))\n\
             phi = 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)) for tau <= T, then 2 pi ((f0 + f1) T / 2 + f1 (tau - T))\n\
             (f0, f1, T: chirpStartFrequency, chirpEndFrequency, chirpDuration)"
        )
    )
}
