//! The parts of modelDescription.xml that FMI 2.0 and 3.0 write alike, from the same table:
//! units, enumeration items, log categories, the default experiment, a variable's typed
//! attributes and the names of causality, variability and initial. Each version's writer
//! (`description`, `fmi3::description`) arranges them in its own elements.
#![forbid(unsafe_code)]

use serde::Serialize;

use crate::core::logger::CATEGORIES;
use crate::core::model::FmuModel;
use crate::core::table::{Causality, Enumeration, Type, Value, Variability, Variable};

#[derive(Serialize)]
pub(crate) struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
    #[serde(rename = "DisplayUnit")]
    display: Vec<DisplayUnit>,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i8,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i8,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i8,
    #[serde(rename = "@A", skip_serializing_if = "is_zero")]
    a: i8,
    #[serde(rename = "@K", skip_serializing_if = "is_zero")]
    k: i8,
    #[serde(rename = "@mol", skip_serializing_if = "is_zero")]
    mol: i8,
    #[serde(rename = "@cd", skip_serializing_if = "is_zero")]
    cd: i8,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i8,
}

fn is_zero(v: &i8) -> bool {
    *v == 0
}

#[derive(Serialize)]
struct DisplayUnit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: String,
}

/// An Enumeration's item: `<Item>` inside 2.0's SimpleType/Enumeration and 3.0's EnumerationType.
#[derive(Serialize)]
pub(crate) struct VariableHead {
    #[serde(rename = "@name")]
    pub(crate) name: String,
    #[serde(rename = "@valueReference")]
    pub(crate) vr: u32,
    #[serde(rename = "@description")]
    pub(crate) description: &'static str,
    #[serde(rename = "@causality")]
    pub(crate) causality: &'static str,
    #[serde(rename = "@variability")]
    pub(crate) variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    pub(crate) initial: Option<&'static str>,
}

impl VariableHead {
    /// The head of a variable of the table, by its own name.
    pub(crate) fn of<K>(v: &Variable<K>) -> VariableHead {
        VariableHead {
            name: v.name.to_owned(),
            vr: v.vr,
            description: v.description,
            causality: causality_name(v.causality),
            variability: variability_name(v.variability),
            initial: initial_of(v.causality),
        }
    }
}

#[derive(Serialize)]
pub(crate) struct ItemXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: &'static str,
}

pub(crate) fn items(e: &Enumeration) -> Vec<ItemXml> {
    e.items.iter().map(|i| ItemXml { name: i.name, value: i.value, description: i.description }).collect()
}

#[derive(Serialize)]
pub(crate) struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: String,
}

#[derive(Serialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: String,
    #[serde(rename = "@stopTime")]
    stop_time: String,
    #[serde(rename = "@stepSize")]
    step_size: String,
}

/// A Real's attributes after the common ones, in the order both versions write them.
#[derive(Serialize)]
pub(crate) struct RealAttributes {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    pub unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    /// The state this variable is the derivative of: its 1-based index in 2.0, its value
    /// reference in 3.0.
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    pub derivative: Option<u32>,
}

#[derive(Serialize)]
pub(crate) struct IntegerAttributes {
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<i32>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<i32>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i32>,
}

#[derive(Serialize)]
pub(crate) struct EnumerationAttributes {
    #[serde(rename = "@declaredType")]
    declared_type: &'static str,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i32>,
}

#[derive(Serialize)]
pub(crate) struct BooleanAttributes {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<bool>,
}

/// A variable's type with its attributes and start value; a String's start alone, since 2.0
/// writes it as an attribute and 3.0 as an element.
pub(crate) enum Typed {
    Real(RealAttributes),
    Integer(IntegerAttributes),
    Enumeration(EnumerationAttributes),
    Boolean(BooleanAttributes),
    String(Option<String>),
}

fn mismatch(name: &str) -> ! {
    panic!("{name}: its start value is not of its type")
}

/// The typed attributes of a variable of type `ty` with the start value `start`; `derivative`
/// stays to the caller, who knows how its version names the state.
pub(crate) fn typed(ty: &Type, start: Option<Value>, name: &str) -> Typed {
    match *ty {
        Type::Real { unit, display_unit, min, max } => Typed::Real(RealAttributes {
            unit: Some(unit),
            display_unit,
            min: min.map(real),
            max: max.map(real),
            start: start.map(|s| match s {
                Value::Real(x) => real(x),
                _ => mismatch(name),
            }),
            derivative: None,
        }),
        Type::Integer { min, max } => Typed::Integer(IntegerAttributes {
            min,
            max,
            start: start.map(|s| match s {
                Value::Integer(i) => i,
                _ => mismatch(name),
            }),
        }),
        Type::Enumeration(e) => Typed::Enumeration(EnumerationAttributes {
            declared_type: e.name,
            start: start.map(|s| match s {
                Value::Integer(i) => i,
                _ => mismatch(name),
            }),
        }),
        Type::Boolean => Typed::Boolean(BooleanAttributes {
            start: start.map(|s| match s {
                Value::Boolean(b) => b,
                _ => mismatch(name),
            }),
        }),
        Type::String => Typed::String(start.map(|s| match s {
            Value::String(text) => text,
            _ => mismatch(name),
        })),
    }
}

/// Shortest text that reads back as the same f64.
pub(crate) fn real(v: f64) -> String {
    format!("{v:?}")
}

pub(crate) fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

pub(crate) fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// FMI's `initial` for the causalities this boundary supports; inputs have none.
pub(crate) fn initial_of(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Parameter => Some("exact"),
        Causality::CalculatedParameter | Causality::Output | Causality::Local => Some("calculated"),
        Causality::Input => None,
    }
}

/// Position in the table of a variable named in a `depends_on` list or a state; the table
/// checked, when it was built, that every such name is one of its variables.
pub(crate) fn position_of<M: FmuModel>(name: &str) -> usize {
    M::table().position(name).expect("Table::new checked every name")
}

/// What a variable is as a known of ModelStructure.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Known {
    Input,
    Parameter,
    State,
    Other,
}

fn known_kind<M: FmuModel>(name: &str) -> Known {
    if M::table().is_state(name) {
        return Known::State;
    }
    match M::table().variables[position_of::<M>(name)].causality {
        Causality::Input => Known::Input,
        Causality::Parameter => Known::Parameter,
        _ => Known::Other,
    }
}

/// In step and continuous-time mode the knowns are the inputs and the states.
pub(crate) fn run_time(k: Known) -> bool {
    matches!(k, Known::Input | Known::State)
}

/// At initialization the knowns are the inputs and the parameters (the states are calculated
/// there).
pub(crate) fn initial(k: Known) -> bool {
    matches!(k, Known::Input | Known::Parameter)
}

/// A ModelStructure dependency list: the knowns among `names` that `keep` accepts, each as
/// `number` writes it (2.0: the 1-based index, 3.0: the value reference), sorted.
pub(crate) fn dependencies<M: FmuModel>(names: &[&str], keep: fn(Known) -> bool, number: fn(&str) -> u32) -> String {
    let mut numbers: Vec<u32> = names.iter().filter(|n| keep(known_kind::<M>(n))).map(|n| number(n)).collect();
    numbers.sort_unstable();
    numbers.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
}

pub(crate) fn unit_definitions<M: FmuModel>() -> UnitDefinitions {
    UnitDefinitions {
        units: M::units()
            .iter()
            .map(|u| UnitXml {
                name: u.name,
                base: BaseUnit {
                    kg: u.base[0],
                    m: u.base[1],
                    s: u.base[2],
                    a: u.base[3],
                    k: u.base[4],
                    mol: u.base[5],
                    cd: u.base[6],
                    rad: u.base[7],
                },
                display: u.display.iter().map(|&(name, f)| DisplayUnit { name, factor: real(f) }).collect(),
            })
            .collect(),
    }
}

/// LogCategories, the same in both versions but for the status names: `prefix` is "fmi2" or
/// "fmi3".
pub(crate) fn log_categories(prefix: &str) -> LogCategories {
    LogCategories {
        categories: CATEGORIES
            .iter()
            .map(|c| Category { name: c.name, description: c.description.replace("fmi2", prefix) })
            .collect(),
    }
}

pub(crate) fn default_experiment<M: FmuModel>() -> DefaultExperiment {
    let de = M::default_experiment();
    DefaultExperiment { start_time: real(de.start_time), stop_time: real(de.stop_time), step_size: real(de.step_size) }
}

/// What modelDescription.xml says of the model after its name and identity, alike in both
/// versions.
#[derive(Serialize)]
pub(crate) struct About {
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
}

pub(crate) fn about<M: FmuModel>() -> About {
    About { description: M::DESCRIPTION, version: M::VERSION, generation_tool: generation_tool(), naming: "flat" }
}

fn generation_tool() -> String {
    format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION"))
}

/// A document with the XML declaration, indented as every generated description is.
pub(crate) fn xml(doc: &impl Serialize) -> String {
    let mut body = String::new();
    // The root named here, not by the type: a root with flattened attribute groups
    // serializes as a map, which has no name of its own.
    let mut ser = quick_xml::se::Serializer::with_root(&mut body, Some("fmiModelDescription")).expect("a valid name");
    ser.indent(' ', 2);
    doc.serialize(ser).expect("the model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}
