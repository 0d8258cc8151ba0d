//! The layer on a toy model with a variable of every FMI 2.0 type, exported through
//! `export_fmu!` into this test binary: the boundary tests every FMU runs, and what only a
//! model with Integer, Enumeration and String variables, resources, warnings, discarded
//! steps and a panic can show.

use std::ffi::{CStr, CString};
use std::path::Path;
use std::ptr;

use fmi_sys::fmi2::*;
use fmu_export::testing::boundary::{Fmu, Subject, ERROR, FATAL, OK, WARNING};
use fmu_export::{
    ByteReader, Causality, DefaultExperiment, Enumeration, FmuError, FmuModel, FmuResult, Item, Notice, Table, Type,
    Unit, Value, Variability, Variable,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Key {
    Gain,
    Count,
    Mode,
    Label,
    Enabled,
    Input,
    Output,
    Steps,
    Resources,
}

static MODE: Enumeration = Enumeration {
    name: "Mode",
    description: "How the output follows the input",
    items: &[
        Item { name: "hold", value: 1, description: "output = input" },
        Item { name: "scale", value: 2, description: "output = gain input" },
        Item { name: "explode", value: 7, description: "a step panics inside the model" },
    ],
};

const fn row(
    vr: u32,
    name: &'static str,
    ty: Type,
    causality: Causality,
    variability: Variability,
    key: Key,
) -> Variable<Key> {
    Variable { vr, name, ty, causality, variability, description: name, depends_on: &[], key }
}

static VARIABLES: [Variable<Key>; 9] = [
    row(1, "gain", Type::real("1", None), Causality::Parameter, Variability::Tunable, Key::Gain),
    row(
        2,
        "count",
        Type::Integer { min: Some(0), max: Some(10) },
        Causality::Parameter,
        Variability::Fixed,
        Key::Count,
    ),
    row(3, "mode", Type::Enumeration(&MODE), Causality::Parameter, Variability::Fixed, Key::Mode),
    row(4, "label", Type::String, Causality::Parameter, Variability::Fixed, Key::Label),
    row(5, "enabled", Type::Boolean, Causality::Parameter, Variability::Fixed, Key::Enabled),
    row(6, "u", Type::real("1", None), Causality::Input, Variability::Continuous, Key::Input),
    Variable {
        depends_on: &["u", "gain", "mode"],
        ..row(7, "y", Type::real("1", None), Causality::Output, Variability::Continuous, Key::Output)
    },
    row(8, "steps", Type::Integer { min: None, max: None }, Causality::Output, Variability::Discrete, Key::Steps),
    row(9, "resources", Type::String, Causality::Output, Variability::Fixed, Key::Resources),
];
static TABLE: Table<Key> = Table::new(&VARIABLES, &[]);
static UNITS: [Unit; 1] = [Unit { name: "1", base: [0; 8], display: &[] }];

/// Input -1 makes a step impossible (Discard); input above 100 a warning.
#[derive(Debug, Clone, PartialEq)]
struct Toy {
    gain: f64,
    count: i32,
    mode: i32,
    label: String,
    enabled: bool,
    u: f64,
    steps: i32,
    resources: String,
}

impl FmuModel for Toy {
    type Key = Key;
    const MODEL_NAME: &'static str = "Toy";
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const DESCRIPTION: &'static str = "A model with a variable of every type";
    const VERSION: &'static str = "1";

    const TABLE: &'static Table<Key> = &TABLE;
    const UNITS: &'static [Unit] = &UNITS;
    fn default_experiment() -> DefaultExperiment {
        DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 }
    }
    fn new() -> Self {
        Toy {
            gain: 2.0,
            count: 3,
            mode: 2,
            label: "toy".into(),
            enabled: true,
            u: 0.0,
            steps: 0,
            resources: String::new(),
        }
    }
    fn set_resources(&mut self, dir: &Path) {
        self.resources = dir.display().to_string();
    }
    fn get(&mut self, key: Key) -> FmuResult<Value> {
        Ok(match key {
            Key::Gain => Value::Real(self.gain),
            Key::Count => Value::Integer(self.count),
            Key::Mode => Value::Integer(self.mode),
            Key::Label => Value::String(self.label.clone()),
            Key::Enabled => Value::Boolean(self.enabled),
            Key::Input => Value::Real(self.u),
            Key::Output => Value::Real(if self.mode == 1 { self.u } else { self.gain * self.u }),
            Key::Steps => Value::Integer(self.steps),
            Key::Resources => Value::String(self.resources.clone()),
        })
    }
    fn set(&mut self, key: Key, value: Value) -> FmuResult {
        let finite = |x: f64| if x.is_finite() { Ok(x) } else { Err(FmuError::error(format!("{x} is not finite"))) };
        match (key, value) {
            (Key::Gain, Value::Real(x)) => self.gain = finite(x)?,
            (Key::Count, Value::Integer(i)) => self.count = i,
            (Key::Mode, Value::Integer(i)) => self.mode = i,
            (Key::Label, Value::String(s)) => self.label = s,
            (Key::Enabled, Value::Boolean(b)) => self.enabled = b,
            (Key::Input, Value::Real(x)) => {
                self.u = finite(x)?;
                if x > 100.0 {
                    return Err(FmuError::warning(format!("u = {x} is unusually large")));
                }
            }
            (k, v) => return Err(format!("{k:?} cannot take {v:?}").into()),
        }
        Ok(())
    }
    fn validate(&self) -> FmuResult {
        if self.gain < 0.0 {
            Err("gain must not be negative".into())
        } else {
            Ok(())
        }
    }
    fn do_step(&mut self, _time: f64, _h: f64, _notify: &mut dyn FnMut(Notice)) -> FmuResult {
        if self.mode == 7 {
            panic!("the toy explodes as asked");
        }
        if self.u == -1.0 {
            return Err(FmuError::discard("u = -1: this step cannot be taken"));
        }
        self.steps += 1;
        Ok(())
    }
    fn write_internal_state(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.steps.to_le_bytes());
    }
    fn read_internal_state(&mut self, bytes: &mut ByteReader) -> FmuResult {
        self.steps = bytes.i32()?;
        Ok(())
    }
}

fmu_export::export_fmu!(Toy);
fmu_export::boundary_tests!(Toy, exports::FUNCTIONS);

fn subject() -> Subject {
    Subject::of::<Toy>(&exports::FUNCTIONS)
}

fn vr(name: &str) -> u32 {
    VARIABLES.iter().find(|v| v.name == name).unwrap().vr
}

#[test]
fn integers_and_enumerations_keep_to_their_range() {
    let s = subject();
    let f = Fmu::cs(&s, "ranges");
    assert_eq!(f.set(vr("count"), &Value::Integer(10)), OK);
    f.initialize_keeping(&["count"]);
    assert_eq!(f.get(vr("count"), &Value::Integer(0)), (OK, Value::Integer(10)));
    assert_eq!(f.reset(), OK);
    assert_eq!(f.set(vr("count"), &Value::Integer(11)), ERROR, "above max");
    assert!(f.errors().last().unwrap().contains("outside 0..10"), "{:?}", f.errors());
    assert_eq!(f.reset(), OK);
    assert_eq!(f.set(vr("count"), &Value::Integer(-1)), ERROR, "below min");
    assert_eq!(f.reset(), OK);
    assert_eq!(f.set(vr("mode"), &Value::Integer(1)), OK);
    assert_eq!(f.set(vr("mode"), &Value::Integer(3)), ERROR, "3 is no item of Mode");
    assert!(f.errors().last().unwrap().contains("hold (1), scale (2), explode (7)"), "{:?}", f.errors());
    assert_eq!(f.reset(), OK);
    assert_eq!(f.enter_init(), OK);
    assert_eq!(f.get(vr("count"), &Value::Integer(0)), (OK, Value::Integer(3)), "reset gives the start back");
    // An Enumeration travels as an Integer, not as a Real.
    assert_eq!(f.set_real(vr("mode"), 1.0), ERROR);
}

#[test]
fn strings_are_copied_in_and_stay_valid_until_the_next_call() {
    let s = subject();
    let f = Fmu::cs(&s, "strings");
    let text = CString::new("a label with 100% and ünïcode").unwrap();
    let (vr_label, vr_res) = (vr("label"), vr("resources"));
    // SAFETY: valid arrays and strings; the FMU copies the string during the call.
    assert_eq!(unsafe { exports::fmi2SetString(f.c, &vr_label, 1, &text.as_ptr()) }, OK);
    drop(text);
    f.initialize_keeping(&["label"]);
    let mut out = [ptr::null(); 2];
    // SAFETY: as above; `out` has room for two pointers.
    assert_eq!(unsafe { exports::fmi2GetString(f.c, [vr_label, vr_res].as_ptr(), 2, out.as_mut_ptr()) }, OK);
    // SAFETY: fmi2OK: two NUL-terminated strings owned by the instance.
    let read = |p| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned();
    assert_eq!(read(out[0]), "a label with 100% and ünïcode");
    assert_eq!(read(out[1]), "/opt/fmu-export-boundary/resources", "the resource location, decoded");
    // SAFETY: a NULL string is refused, not read.
    assert_eq!(unsafe { exports::fmi2SetString(f.c, &vr_label, 1, &ptr::null()) }, ERROR);
}

trait KeepStarts {
    fn initialize_keeping(&self, keep: &[&str]);
}

impl KeepStarts for Fmu<'_> {
    /// As `initialize`, without writing the start values of `keep` over what was set.
    fn initialize_keeping(&self, keep: &[&str]) {
        assert_eq!(self.setup(0.0), OK);
        assert_eq!(self.enter_init(), OK);
        for v in self.s.settable.iter().filter(|v| !keep.contains(&v.name)) {
            assert_eq!(self.set(v.vr, &v.start), OK);
        }
        assert_eq!(self.exit_init(), OK, "{:?}", self.errors());
    }
}

#[test]
fn a_warning_is_returned_and_logged_and_the_value_taken() {
    let s = subject();
    let f = Fmu::cs(&s, "warning");
    f.initialize();
    assert_eq!(f.set_real(vr("u"), 500.0), WARNING);
    let last = f.lines().pop().unwrap();
    assert_eq!((last.status, last.category.as_str()), (WARNING, "logStatusWarning"));
    assert!(last.message.contains("unusually large"));
    assert_eq!(f.get(vr("y"), &Value::Real(0.0)), (OK, Value::Real(1000.0)), "the value was taken");
    assert_eq!(f.step(0.0, 0.1), OK, "a warning leaves the instance running");
}

#[test]
fn a_discarded_step_leaves_the_instance_where_the_step_began() {
    let s = subject();
    let f = Fmu::cs(&s, "discard");
    f.initialize();
    assert_eq!(f.step(0.0, 0.1), OK);
    let mut good: fmi2FMUstate = ptr::null_mut();
    // SAFETY: a live instance and a writable slot.
    assert_eq!(unsafe { exports::fmi2GetFMUstate(f.c, &mut good) }, OK);
    assert_eq!(f.set_real(vr("u"), -1.0), OK);
    assert_eq!(f.step(0.1, 0.1), fmi2Status_fmi2Discard);
    let mut last = f64::NAN;
    // SAFETY: as above.
    assert_eq!(unsafe { exports::fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut last) }, OK);
    assert_eq!(last, 0.1, "the last successful time is where the discarded step began");
    assert_eq!(f.get(vr("steps"), &Value::Integer(0)), (OK, Value::Integer(1)), "the model did not advance");
    assert_eq!(f.step(0.1, 0.05), ERROR, "no further step after a discarded one (FMI 2.0 stepFailed)");
    // Rolled back to the snapshot before the failed step, the master can go on.
    // SAFETY: `good` is a live snapshot of this instance.
    assert_eq!(unsafe { exports::fmi2SetFMUstate(f.c, good) }, OK);
    assert_eq!(f.set_real(vr("u"), 0.5), OK);
    assert_eq!(f.step(0.1, 0.05), OK, "{:?}", f.errors());
    assert_eq!(f.get(vr("steps"), &Value::Integer(0)), (OK, Value::Integer(2)));
}

#[test]
fn snapshots_carry_every_type_and_refuse_a_forged_enumeration() {
    let s = subject();
    let f = Fmu::cs(&s, "snapshot");
    assert_eq!(f.set(vr("mode"), &Value::Integer(1)), OK);
    assert_eq!(f.set(vr("label"), &Value::String("kept".into())), OK);
    assert_eq!(f.set(vr("enabled"), &Value::Boolean(false)), OK);
    f.initialize_keeping(&["mode", "label", "enabled"]);
    f.run(0.0, 0.1, 3);
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: a live instance, writable slots and a buffer of `size` bytes.
    unsafe {
        assert_eq!(exports::fmi2GetFMUstate(f.c, &mut state), OK);
        assert_eq!(exports::fmi2SerializedFMUstateSize(f.c, state, &mut size), OK);
    }
    let mut bytes = vec![0 as fmi2Byte; size];
    // SAFETY: as above.
    assert_eq!(unsafe { exports::fmi2SerializeFMUstate(f.c, state, bytes.as_mut_ptr(), size) }, OK);
    let other = Fmu::cs(&s, "restored");
    let mut restored: fmi2FMUstate = ptr::null_mut();
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            exports::fmi2DeSerializeFMUstate(other.c, bytes.as_ptr(), size, &mut restored),
            OK,
            "{:?}",
            other.errors()
        );
        assert_eq!(exports::fmi2SetFMUstate(other.c, restored), OK);
    }
    for (name, like) in [
        ("mode", Value::Integer(0)),
        ("label", Value::String(String::new())),
        ("enabled", Value::Boolean(true)),
        ("steps", Value::Integer(0)),
    ] {
        assert_eq!(other.get(vr(name), &like), f.get(vr(name), &like), "{name}");
    }
    // The mode's value is an i32 right after its tag: put 5 there (no item) and seal the blob
    // again with a correct checksum; the boundary must refuse it as fmi2SetInteger would.
    let raw: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
    let mode_at = raw.windows(5).position(|w| w == [1, 1, 0, 0, 0]).expect("the Integer 1 of mode, tagged 1") + 1;
    let mut forged = raw.clone();
    forged[mode_at..mode_at + 4].copy_from_slice(&5i32.to_le_bytes());
    let n = forged.len() - 8;
    let sum = forged[..n].iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3));
    forged[n..].copy_from_slice(&sum.to_le_bytes());
    let forged: Vec<fmi2Byte> = forged.into_iter().map(|b| b as fmi2Byte).collect();
    let mut slot: fmi2FMUstate = ptr::null_mut();
    // SAFETY: as above.
    assert_eq!(unsafe { exports::fmi2DeSerializeFMUstate(other.c, forged.as_ptr(), forged.len(), &mut slot) }, ERROR);
    assert!(other.errors().last().unwrap().contains("not an item of Mode"), "{:?}", other.errors());
}

#[test]
fn a_panic_in_the_model_is_fatal_for_that_instance_only() {
    let s = subject();
    let f = Fmu::cs(&s, "explodes");
    assert_eq!(f.set(vr("mode"), &Value::Integer(7)), OK);
    f.initialize_keeping(&["mode"]);
    assert_eq!(f.step(0.0, 0.1), FATAL);
    let last = f.lines().pop().unwrap();
    assert!(last.status == FATAL && last.message.contains("the toy explodes as asked"), "{last:?}");
    assert_eq!(f.step(0.0, 0.1), ERROR, "after fmi2Fatal only fmi2FreeInstance");
    assert_eq!(f.reset(), ERROR);
    let other = Fmu::cs(&s, "unharmed");
    other.initialize();
    assert_eq!(other.run(0.0, 0.1, 5), 0.0, "another instance lives on");
}

#[test]
fn the_model_description_declares_every_type() {
    let xml = fmu_export::fmi2::description::model_description::<Toy>();
    for needle in [
        "<TypeDefinitions>",
        "<SimpleType name=\"Mode\" description=\"How the output follows the input\">",
        "<Item name=\"explode\" value=\"7\" description=\"a step panics inside the model\"/>",
        "<Integer min=\"0\" max=\"10\" start=\"3\"/>",
        "<Enumeration declaredType=\"Mode\" start=\"2\"/>",
        "<String start=\"toy\"/>",
        "<Boolean start=\"true\"/>",
    ] {
        assert!(xml.contains(needle), "no {needle} in\n{xml}");
    }
    let html = fmu_export::documentation::index_html::<Toy>();
    assert!(
        html.contains("<td>enumeration Mode</td>") && html.contains("<td>scale</td>"),
        "the start item is shown by name"
    );
}
