//! documentation/index.html of an FMU and the README's variable table, generated from the
//! model's table, so that the documented names, units, start values and capabilities are the
//! ones the binary has. The model adds its own prose (`FmuModel::DOCUMENTATION`).
#![forbid(unsafe_code)]

use crate::core::logger::CATEGORIES;
use crate::core::model::FmuModel;
use crate::core::table::{Causality, Type, Unit, Value, Variability};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculated parameter",
        Causality::Local => "local (state derivative)",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// A start value as a reader wants it: SI, and in the display unit beside it where the
/// variable has one (25 N.m/deg beside 1432.39... N.m/rad).
fn start_text(ty: &Type, value: &Value, units: &[Unit]) -> String {
    match (ty, value) {
        (Type::Real { unit, display_unit: Some(display), .. }, Value::Real(x)) => {
            let factor = units
                .iter()
                .find(|u| u.name == *unit)
                .and_then(|u| u.display.iter().find(|(name, _)| name == display))
                .map(|(_, f)| *f);
            match factor {
                Some(f) if *x != 0.0 => format!("{x} ({} {display})", round_for_display(f * x)),
                _ => format!("{x}"),
            }
        }
        (Type::Enumeration(e), Value::Integer(i)) => {
            e.item(*i).map_or_else(|| i.to_string(), |item| item.name.to_owned())
        }
        (_, Value::Real(x)) => format!("{x}"),
        (_, Value::Integer(i)) => i.to_string(),
        (_, Value::Boolean(b)) => b.to_string(),
        (_, Value::String(s)) => format!("\"{s}\""),
    }
}

/// Twelve significant digits: enough to show 25 where the conversion gives 25.000000000000004.
fn round_for_display(x: f64) -> String {
    let text = format!("{:.11e}", x);
    let value: f64 = text.parse().expect("a formatted number parses");
    format!("{value}")
}

/// The cells of the variable table, one row a variable: vr, name, causality, variability,
/// unit (or type), display unit, start value, description.
fn variable_cells<M: FmuModel>() -> Vec<[String; 8]> {
    let mut model = M::new();
    M::table()
        .variables
        .iter()
        .map(|v| {
            let (unit, display) = match v.ty {
                Type::Real { unit, display_unit, .. } => (unit.to_owned(), display_unit.unwrap_or("").to_owned()),
                Type::Enumeration(e) => (format!("enumeration {}", e.name), String::new()),
                Type::Integer { .. } => ("integer".to_owned(), String::new()),
                Type::Boolean | Type::String => (String::new(), String::new()),
            };
            let start = if v.is_settable() {
                start_text(&v.ty, &model.get(v.key).expect("start values can be read"), M::units())
            } else {
                String::new()
            };
            [
                v.vr.to_string(),
                v.name.to_owned(),
                causality(v.causality).to_owned(),
                variability(v.variability).to_owned(),
                unit,
                display,
                start,
                v.description.to_owned(),
            ]
        })
        .collect()
}

/// The variable table in Markdown, for a README (kept in step by `cargo xtask fmu` and a test).
pub fn variables_markdown<M: FmuModel>() -> String {
    let mut md = String::from(
        "| vr | name | causality | variability | unit | display unit | start | description |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in variable_cells::<M>() {
        let [vr, name, rest @ ..] = c.map(|s| s.replace('|', "\\|"));
        md.push_str(&format!("| {vr} | `{name}` | {} |\n", rest.join(" | ")));
    }
    md
}

fn variable_rows<M: FmuModel>() -> String {
    variable_cells::<M>()
        .into_iter()
        .map(|c| {
            let [vr, name, rest @ ..] = c.map(|s| escape(&s));
            format!("<tr><td>{vr}</td><td><code>{name}</code></td><td>{}</td></tr>\n", rest.join("</td><td>"))
        })
        .collect()
}

/// What the FMU offers, said from the same facts the model description states, for the FMI
/// version of the file it goes into ("2.0" or "3.0").
fn capabilities<M: FmuModel>(version: &str) -> String {
    let table = M::table();
    let mut parts = vec![format!(
        "<p>FMI {version}. <b>Co-Simulation</b>: variable communication step size; inputs held over a step."
    )];
    if !table.states.is_empty() {
        let names: Vec<String> = table.states.iter().map(|s| format!("<code>{}</code>", escape(s.state))).collect();
        parts.push(format!(
            " <b>Model Exchange</b>: {} continuous states ({}), {} event indicators.",
            table.states.len(),
            names.join(", "),
            M::EVENT_INDICATORS
        ));
    } else {
        parts.push(" No Model Exchange interface.".to_owned());
    }
    if M::PROVIDES_DIRECTIONAL_DERIVATIVE && version == "3.0" {
        parts.push(" Exact directional and adjoint derivatives.".to_owned());
        if crate::core::model::output_derivative_order::<M>() > 0 {
            parts.push(
                " Co-Simulation: fmi3GetOutputDerivatives of order 1 (exact, from the directional derivatives)."
                    .to_owned(),
            );
        }
    } else if M::PROVIDES_DIRECTIONAL_DERIVATIVE {
        parts.push(" Exact directional derivatives.".to_owned());
    }
    if M::PROVIDES_INTERMEDIATE_UPDATE && version == "3.0" {
        parts.push(
            " Co-Simulation: the importer's intermediate-update callback, if it gives one, at the end of each \
             internal step the model's integrator accepts (no intermediate variables, no early return)."
                .to_owned(),
        );
    }
    let categories: Vec<&str> = CATEGORIES.iter().map(|c| c.name).collect();
    parts.push(format!(
        " FMU state get, set and serialize; any number of instances in one process, on any threads; fmi{}Reset. \
         Log categories: {}. Errors are always logged.</p>",
        &version[..1],
        categories.join(", ")
    ));
    parts.concat()
}

/// documentation/index.html of the FMI 2.0 FMU.
pub fn index_html<M: FmuModel>() -> String {
    page::<M>("2.0")
}

/// documentation/index.html of the FMI 3.0 FMU.
pub fn index_html_fmi3<M: FmuModel>() -> String {
    page::<M>("3.0")
}

/// The model's own part of the page, its FMI function names as the file's version has them:
/// the model writes the 2.0 names, the 3.0 page must not send a reader to functions its
/// binary does not have.
fn model_part<M: FmuModel>(version: &str) -> String {
    if version == "3.0" {
        M::DOCUMENTATION
            .replace("fmi2SetupExperiment", "fmi3EnterInitializationMode")
            .replace("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates")
            .replace("fmi2", "fmi3")
    } else {
        M::DOCUMENTATION.to_owned()
    }
}

fn page<M: FmuModel>(version: &str) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{name}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:.2em .5em;vertical-align:top}}
pre{{background:#f4f4f4;padding:.6em}}</style></head>
<body>
<h1>{name} {version}</h1>
<p>{description}</p>
{model_part}
<h2>Variables</h2>
<p>SI units throughout; display units are declared for tools and shown beside the start values.</p>
<table>
<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>display unit</th><th>start</th><th>description</th></tr>
{rows}</table>

<h2>Capabilities</h2>
{capabilities}
</body>
</html>
"#,
        name = escape(M::MODEL_NAME),
        version = escape(M::VERSION),
        description = escape(M::DESCRIPTION),
        model_part = model_part::<M>(version),
        rows = variable_rows::<M>(),
        capabilities = capabilities::<M>(version),
    )
}
