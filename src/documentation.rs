//! documentation/index.html of the FMU, generated from the variable table so that the
//! documented names, units and start values are the ones the binary has.

use crate::fmi2::{Causality, FmuModel, Type, Value, Variability};
use crate::variables::VARIABLES;
use crate::ExportedModel;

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

/// The cells of the variable table, one row a variable: vr, name, causality, variability,
/// unit, display unit, start value, description.
fn variable_cells() -> Vec<[String; 8]> {
    let mut model = ExportedModel::new();
    VARIABLES
        .iter()
        .map(|v| {
            let (unit, display) = match v.ty {
                Type::Real { unit, display_unit, .. } => (unit, display_unit.unwrap_or("")),
                Type::Boolean => ("", ""),
            };
            let start = if v.is_settable() {
                match model.get(v.key).expect("start values can be read") {
                    Value::Real(x) => format!("{x}"),
                    Value::Boolean(b) => format!("{b}"),
                }
            } else {
                String::new()
            };
            [
                v.vr.to_string(),
                v.name.to_owned(),
                causality(v.causality).to_owned(),
                variability(v.variability).to_owned(),
                unit.to_owned(),
                display.to_owned(),
                start,
                v.description.to_owned(),
            ]
        })
        .collect()
}

fn variable_rows() -> String {
    variable_cells()
        .iter()
        .map(|c| {
            let [vr, name, rest @ ..] = c.clone().map(|s| escape(&s));
            format!("<tr><td>{vr}</td><td><code>{name}</code></td><td>{}</td></tr>\n", rest.join("</td><td>"))
        })
        .collect()
}

/// The variable table in Markdown, for the README (kept in step by `cargo xtask fmu` and a test).
pub fn variables_markdown() -> String {
    let mut md = String::from(
        "| vr | name | causality | variability | unit | display unit | start | description |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in variable_cells() {
        let [vr, name, rest @ ..] = c.map(|s| s.replace('|', "\\|"));
        md.push_str(&format!("| {vr} | `{name}` | {} |\n", rest.join(" | ")));
    }
    md
}

pub fn index_html() -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>OscillatablePackChassis</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:.2em .5em;vertical-align:top}}
pre{{background:#f4f4f4;padding:.6em}}</style></head>
<body>
<h1>OscillatablePackChassis {version}</h1>
<p>An FMI 2.0 Co-Simulation FMU of an electric vehicle whose battery pack is not bolted to the
body but hangs on a vertical bearing, held by two spring-dampers, so it can swing in yaw by a few
degrees. Part of the pack's yaw inertia then no longer resists a turn-in: the car reaches a wider
yaw-rate bandwidth (45-degree phase lag at about 2.05 Hz instead of 1.75 Hz at 100 km/h) with less
overshoot, with the same battery. Setting <code>packLocked</code> to true gives the conventional
chassis with the same mass, inertia and tyres, for comparison.</p>
<p>Model: M. Tian, Q. Hu, B. Gao, H. Ding, H. Chen, <i>Design and Handling Dynamic Analysis of
Electric Vehicle Chassis with Yaw Direction Oscillatable Battery Pack</i>, DEStech Transactions on
Environment, Energy and Earth Science (ICEEE 2018), doi:10.12783/dteees/iceee2018/27850. The
equations below are the paper's linear 3-DOF model, re-derived and with its printed typos
corrected.</p>

<h2>Equations</h2>
<p>State x = [vy, r, r_b, psi_b] (lateral velocity at O, yaw rate, pack rate and angle relative to
the body), inputs front wheel steer angle delta and speed vx, held over each communication step.
O is the centre of mass of the vehicle without the pack; the pack bearing is e1 ahead of O and the
pack's centre of mass e2 ahead of the bearing; e = e1 + e2.</p>
<pre>
P dx/dt = Q x + R delta

P = | m        mb e              mb e2             0 |
    | mb e     Iz + mb e^2       Izb + mb e e2     0 |
    | mb e2    Izb + mb e e2     Izb + mb e2^2     0 |
    | 0        0                 0                 1 |

Q = | -(Caf+Car)/vx        -(a Caf - b Car)/vx - m vx          0     0   |
    | -(a Caf - b Car)/vx  -(a^2 Caf + b^2 Car)/vx - mb e vx   0     0   |
    | 0                    -mb e2 vx                          -Cb   -Kb  |
    | 0                    0                                   1     0   |

R = [ Caf, a Caf, 0, 0 ]^T
</pre>
<p>The fixed chassis keeps the upper-left 2x2 blocks (the classical single-track model).
Each communication step is integrated exactly: x(t+h) = Ad x(t) + Bd delta with
[Ad Bd; 0 1] = exp([A B; 0 0] h), A = P<sup>-1</sup>Q, B = P<sup>-1</sup>R. Results at a
communication point therefore do not depend on the step size. Outputs: sideslip = atan2(vy, vx),
ay = dvy/dt + vx r (with the inputs set since the last step: direct feed-through), pack moment
Kb psi_b + Cb r_b, axle slip angles and forces.</p>

<h2>Range of validity</h2>
<ul>
<li><b>Linear tyres</b>: credible for small slip angles, lateral acceleration below about
4 m/s<sup>2</sup> on a dry road. Beyond <code>ayLinearMax</code> the output
<code>linearRangeExceeded</code> is true and one warning per excursion is logged.</li>
<li><b>Pack stroke</b>: <code>packStrokeMax</code> is a design limit, not a mechanism: beyond it
<code>packStrokeExceeded</code> is true and one warning per excursion is logged; the motion is
not changed.</li>
<li><b>Low speed</b>: the equations divide by vx. Below <code>vxLow</code> (0.5 m/s) the tyre slip
is divided by vxLow instead, and the steering enters as vx delta / vxLow: the tyres then pull the
motion towards the kinematic single-track solution r = vx delta / l. At standstill the steering has
no effect and any motion decays: a standing car with steered wheels neither yaws nor slides.
Sideslip is reported against max(vx, vxLow). Above vxLow the model is exactly the one above.</li>
<li>Negative speed (reversing) and non-finite inputs are refused with fmi2Error and a logged
reason; unphysical parameters (non-positive masses or inertias, mb &gt;= m, Izb &gt;= Iz,
non-positive wheelbase or cornering stiffness, negative Kb or Cb) are refused when initialization
ends, or when a tunable parameter is set.</li>
</ul>

<h2>Variables</h2>
<p>SI units throughout; display units (deg, km/h, N.m/deg, ...) are declared for tools.</p>
<table>
<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>display unit</th><th>start</th><th>description</th></tr>
{rows}</table>

<h2>Capabilities</h2>
<p>Co-Simulation and Model Exchange in one FMU. Co-Simulation: variable communication step
size, exact steps. Model Exchange: four continuous states (vy, yawRate, packRate, packAngle,
with derivatives der(...)), no event indicators and no time events; a validity flag that changes
raises a step event from fmi2CompletedIntegratorStep. Directional derivatives are exact, from the
model's matrices: unknowns are the Real outputs and the state derivatives, knowns the inputs (and
the states in Model Exchange); with respect to vx at exactly vx = vxLow the derivative from above.
FMU state get, set and serialize (versioned, checked format); any number of independent
instances in one process, on any threads; fmi2Reset. Log
categories: logEvents, logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal,
logAll. Errors are always logged.</p>
</body>
</html>
"#,
        version = env!("CARGO_PKG_VERSION"),
        rows = variable_rows()
    )
}
