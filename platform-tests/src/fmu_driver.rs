//! Drives any FMI 2.0 Co-Simulation binary through its C ABI (dlopen / LoadLibrary, as an
//! importer does), with the value references, types and GUID read from the FMU's
//! modelDescription.xml, and prints every output at each communication point: one line per
//! point with the scenario, the time and the outputs, every Real in Rust's shortest round-trip
//! form, so that the binaries of all platforms can be compared digit for digit. `cargo xtask
//! test-platforms` builds this once per platform, runs it under wine and qemu on each FMU of
//! the workspace, and the root crate's tests/platform_binaries.rs compares.
//!
//!     fmu_driver <binary> <modelDescription.xml> --scenario <name> <steps> [<variable>=<value> ...] ...
//!
//! A value is a number (set before initialization: a parameter or an input's start) or a
//! signal of time t set on an input before every step: `step:A:T` (0 before T, A from T on),
//! `sine:A:F` (A sin(2 pi F t)), `ramp:R` (R t). Each scenario starts a new instance.

use std::ffi::CString;

use fmi_sys::fmi2::*;
use fmu_export::testing::{callbacks, Log};
use libloading::Library;
use serde::Deserialize;

/// The communication step of every scenario.
const H: f64 = 0.01;

/// What the FMU logs (errors only: logging is off); printed on stderr, never among the numbers.
static LOG: Log = Log::new(Vec::new());

/// The part of modelDescription.xml an importer needs to call the binary.
#[derive(Deserialize)]
struct ModelDescription {
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "ModelVariables")]
    variables: ModelVariables,
}

#[derive(Deserialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    list: Vec<ScalarVariable>,
}

/// Exactly one of the type elements is present (FMI 2.0, 2.2.7).
#[derive(Deserialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    vr: fmi2ValueReference,
    #[serde(rename = "@causality", default)]
    causality: String,
    #[serde(rename = "Real")]
    real: Option<Empty>,
    #[serde(rename = "Integer")]
    integer: Option<Empty>,
    #[serde(rename = "Boolean")]
    boolean: Option<Empty>,
}

#[derive(Deserialize)]
struct Empty {}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Real,
    Integer,
    Boolean,
}

impl ScalarVariable {
    fn kind(&self) -> Option<Kind> {
        match (&self.real, &self.integer, &self.boolean) {
            (Some(_), _, _) => Some(Kind::Real),
            (_, Some(_), _) => Some(Kind::Integer),
            (_, _, Some(_)) => Some(Kind::Boolean),
            _ => None,
        }
    }
}

/// What a scenario assigns to a Real variable.
#[derive(Clone, Copy, Debug)]
enum Value {
    Constant(f64),
    Step { amplitude: f64, at: f64 },
    Sine { amplitude: f64, frequency: f64 },
    Ramp { rate: f64 },
}

impl Value {
    fn parse(text: &str) -> Value {
        let number = |s: &str| s.parse::<f64>().unwrap_or_else(|e| panic!("{text}: {s}: {e}"));
        let fields: Vec<&str> = text.split(':').collect();
        match fields[..] {
            [v] => Value::Constant(number(v)),
            ["step", a, t] => Value::Step { amplitude: number(a), at: number(t) },
            ["sine", a, f] => Value::Sine { amplitude: number(a), frequency: number(f) },
            ["ramp", r] => Value::Ramp { rate: number(r) },
            _ => panic!("{text}: not a number, step:A:T, sine:A:F or ramp:R"),
        }
    }

    fn at(self, t: f64) -> Option<f64> {
        match self {
            Value::Constant(_) => None,
            Value::Step { amplitude, at } => Some(if t >= at { amplitude } else { 0.0 }),
            Value::Sine { amplitude, frequency } => {
                Some(amplitude * (2.0 * std::f64::consts::PI * frequency * t).sin())
            }
            Value::Ramp { rate } => Some(rate * t),
        }
    }
}

struct Scenario {
    name: String,
    steps: usize,
    assignments: Vec<(fmi2ValueReference, Value)>,
}

/// The function type inside fmi-sys's `Option<unsafe extern "C" fn ...>` typedefs.
trait FnOf {
    type F: Copy;
}
impl<F: Copy> FnOf for Option<F> {
    type F = F;
}

fn sym<T: FnOf + Copy>(lib: &Library, name: &str) -> T::F {
    let s: libloading::Symbol<T> = unsafe { lib.get(format!("{name}\0").as_bytes()) }
        .unwrap_or_else(|e| panic!("the binary does not export {name}: {e}"));
    let f: Option<T::F> = unsafe { std::mem::transmute_copy(&*s) };
    f.expect("a resolved symbol is not NULL")
}

fn check(what: &str, status: fmi2Status) {
    assert_eq!(status, fmi2Status_fmi2OK, "{what} returned {status}");
}

/// The outputs of one type, read at each communication point.
struct Outputs {
    kind: Kind,
    vrs: Vec<fmi2ValueReference>,
}

fn run(lib: &Library, guid: &str, outputs: &[Outputs], scenario: &Scenario) {
    let instantiate = sym::<fmi2InstantiateTYPE>(lib, "fmi2Instantiate");
    let setup = sym::<fmi2SetupExperimentTYPE>(lib, "fmi2SetupExperiment");
    let enter = sym::<fmi2EnterInitializationModeTYPE>(lib, "fmi2EnterInitializationMode");
    let exit = sym::<fmi2ExitInitializationModeTYPE>(lib, "fmi2ExitInitializationMode");
    let set_real = sym::<fmi2SetRealTYPE>(lib, "fmi2SetReal");
    let get_real = sym::<fmi2GetRealTYPE>(lib, "fmi2GetReal");
    let get_integer = sym::<fmi2GetIntegerTYPE>(lib, "fmi2GetInteger");
    let get_boolean = sym::<fmi2GetBooleanTYPE>(lib, "fmi2GetBoolean");
    let do_step = sym::<fmi2DoStepTYPE>(lib, "fmi2DoStep");
    let terminate = sym::<fmi2TerminateTYPE>(lib, "fmi2Terminate");
    let free = sym::<fmi2FreeInstanceTYPE>(lib, "fmi2FreeInstance");
    let callbacks = callbacks(&LOG);
    let name = CString::new(scenario.name.as_str()).unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        let c = instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "fmi2Instantiate returned NULL");
        // Signals of time are inputs, set before each step; their value at 0 is the start.
        let set = |t: Option<f64>| {
            for &(vr, value) in &scenario.assignments {
                let v = match (t, value) {
                    (None, Value::Constant(v)) => v,
                    (None, signal) => signal.at(0.0).expect("a signal"),
                    (Some(t), signal) => match signal.at(t) {
                        Some(v) => v,
                        None => continue,
                    },
                };
                check("fmi2SetReal", set_real(c, &vr, 1, &v));
            }
        };
        check("fmi2SetupExperiment", setup(c, 0, 0.0, 0.0, 0, 0.0));
        set(None);
        check("fmi2EnterInitializationMode", enter(c));
        check("fmi2ExitInitializationMode", exit(c));
        for k in 0..scenario.steps {
            let t = k as f64 * H;
            set(Some(t));
            check("fmi2DoStep", do_step(c, t, H, 1));
            let mut numbers = Vec::new();
            for o in outputs {
                let n = o.vrs.len();
                match o.kind {
                    Kind::Real => {
                        let mut v = vec![0.0; n];
                        check("fmi2GetReal", get_real(c, o.vrs.as_ptr(), n, v.as_mut_ptr()));
                        numbers.extend(v.iter().map(|v| format!("{v:e}")));
                    }
                    Kind::Integer => {
                        let mut v = vec![0; n];
                        check("fmi2GetInteger", get_integer(c, o.vrs.as_ptr(), n, v.as_mut_ptr()));
                        numbers.extend(v.iter().map(|v| v.to_string()));
                    }
                    Kind::Boolean => {
                        let mut v = vec![0; n];
                        check("fmi2GetBoolean", get_boolean(c, o.vrs.as_ptr(), n, v.as_mut_ptr()));
                        numbers.extend(v.iter().map(|v| v.to_string()));
                    }
                }
            }
            println!("{} {:e} {}", scenario.name, t + H, numbers.join(" "));
        }
        check("fmi2Terminate", terminate(c));
        free(c);
    }
    for line in LOG.lock().unwrap().iter() {
        eprintln!("[FMU log] {line:?}");
    }
}

/// The scenarios of the command line after the binary and the model description.
fn scenarios(args: &[String], variables: &[ScalarVariable]) -> Vec<Scenario> {
    let mut out: Vec<Scenario> = Vec::new();
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        if arg == "--scenario" {
            let name = args.next().expect("--scenario <name> <steps>").clone();
            let steps = args.next().and_then(|s| s.parse().ok()).expect("--scenario <name> <steps>");
            out.push(Scenario { name, steps, assignments: Vec::new() });
            continue;
        }
        let (name, value) = arg.split_once('=').unwrap_or_else(|| panic!("{arg}: not <variable>=<value>"));
        let variable = variables.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"));
        assert_eq!(variable.kind(), Some(Kind::Real), "{name}: only Real variables are set");
        let value = Value::parse(value);
        if !matches!(value, Value::Constant(_)) {
            assert_eq!(variable.causality, "input", "{name}: a signal of time needs an input");
        }
        out.last_mut().expect("--scenario before the first assignment").assignments.push((variable.vr, value));
    }
    assert!(!out.is_empty(), "no --scenario");
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, description, rest @ ..] = &args[..] else {
        panic!(
            "usage: fmu_driver <binary> <modelDescription.xml> --scenario <name> <steps> [<variable>=<value> ...] ..."
        )
    };
    let text = std::fs::read_to_string(description).unwrap_or_else(|e| panic!("{description}: {e}"));
    let md: ModelDescription = quick_xml::de::from_str(&text).unwrap_or_else(|e| panic!("{description}: {e}"));
    let scenarios = scenarios(rest, &md.variables.list);
    let outputs: Vec<&ScalarVariable> = md.variables.list.iter().filter(|v| v.causality == "output").collect();
    let by_kind: Vec<Outputs> = [Kind::Real, Kind::Integer, Kind::Boolean]
        .into_iter()
        .map(|kind| Outputs { kind, vrs: outputs.iter().filter(|v| v.kind() == Some(kind)).map(|v| v.vr).collect() })
        .filter(|o| !o.vrs.is_empty())
        .collect();
    let names: Vec<&str> = by_kind
        .iter()
        .flat_map(|o| outputs.iter().filter(move |v| v.kind() == Some(o.kind)).map(|v| v.name.as_str()))
        .collect();
    // SAFETY: loading the FMU binary under test; its initialisers are Rust's std only.
    let lib = unsafe { Library::new(path) }.unwrap_or_else(|e| panic!("cannot load {path}: {e}"));
    println!("# scenario t {}", names.join(" "));
    for scenario in &scenarios {
        run(&lib, &md.guid, &by_kind, scenario);
    }
}
