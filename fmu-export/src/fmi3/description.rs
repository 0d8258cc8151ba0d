//! modelDescription.xml of FMI 3.0, from the same table as the 2.0 one: the variables as
//! typed elements (Float64, Int32, Boolean, String, Enumeration) with their attributes, value
//! references instead of indices in ModelStructure, the event indicators as variables. The
//! instantiationToken is the 2.0 GUID: both files describe one model and one binary's
//! checks, and an FMU state serialized by one version reads back in the other.
#![forbid(unsafe_code)]

use serde::Serialize;

use crate::core::model::FmuModel;
use crate::core::table::{Causality, Value};
use crate::core::xml::*;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription3 {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    token: &'static str,
    #[serde(flatten)]
    about: About,
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    model_exchange: Option<ModelExchange3>,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation3,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    type_definitions: Option<TypeDefinitions3>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables3,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure3,
}

/// The attributes both interfaces share.
#[derive(Serialize)]
struct Common {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    directional: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    adjoint: bool,
}

#[derive(Serialize)]
struct ModelExchange3 {
    #[serde(flatten)]
    common: Common,
    /// A validity flag changes at a step event that fmi3CompletedIntegratorStep raises.
    #[serde(rename = "@needsCompletedIntegratorStep")]
    needs_completed_integrator_step: bool,
}

#[derive(Serialize)]
struct CoSimulation3 {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@hasEventMode")]
    has_event_mode: bool,
    /// Left out where false (the default), so FMUs without internal steps read as before.
    #[serde(rename = "@providesIntermediateUpdate", skip_serializing_if = "std::ops::Not::not")]
    intermediate_update: bool,
}

#[derive(Serialize)]
struct TypeDefinitions3 {
    #[serde(rename = "EnumerationType")]
    types: Vec<EnumerationType>,
}

#[derive(Serialize)]
struct EnumerationType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "Item")]
    items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct ModelVariables3 {
    #[serde(rename = "$value")]
    variables: Vec<Variable3>,
}

#[derive(Serialize)]
struct StartXml {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Serialize)]
enum Variable3 {
    Float64 {
        #[serde(flatten)]
        head: VariableHead,
        #[serde(flatten)]
        attributes: RealAttributes,
    },
    Int32 {
        #[serde(flatten)]
        head: VariableHead,
        #[serde(flatten)]
        attributes: IntegerAttributes,
    },
    Boolean {
        #[serde(flatten)]
        head: VariableHead,
        #[serde(flatten)]
        attributes: BooleanAttributes,
    },
    /// A String's start value is an element in FMI 3.0 (strings may be arrays).
    String {
        #[serde(flatten)]
        head: VariableHead,
        #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
        start: Option<StartXml>,
    },
    Enumeration {
        #[serde(flatten)]
        head: VariableHead,
        #[serde(flatten)]
        attributes: EnumerationAttributes,
    },
}

#[derive(Serialize)]
struct ModelStructure3 {
    #[serde(rename = "$value")]
    unknowns: Vec<Unknown3>,
}

#[derive(Serialize)]
struct Dependent {
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

#[derive(Serialize)]
enum Unknown3 {
    Output(Dependent),
    ContinuousStateDerivative(Dependent),
    InitialUnknown(Dependent),
    EventIndicator(Dependent),
}

fn vr_of<M: FmuModel>(name: &str) -> u32 {
    M::table().variables[position_of::<M>(name)].vr
}

/// The value references among `names` of the knowns `keep` accepts, sorted.
fn depends<M: FmuModel>(names: &[&str], keep: fn(Known) -> bool) -> Option<String> {
    Some(dependencies::<M>(names, keep, vr_of::<M>))
}

/// The value references of the event indicators: FMI 3.0 declares them as variables, which
/// the table does not have (the model computes them in `event_indicators`), so they follow
/// its highest value reference.
pub fn event_indicator_vrs<M: FmuModel>() -> impl Iterator<Item = u32> {
    let after = vr_after::<M>();
    (0..M::EVENT_INDICATORS as u32).map(move |i| after + i)
}

/// FMI 3.0 declares time as the one independent variable; value reference 0 unless the table
/// uses it (none of this workspace's do), else the one after the indicators.
pub fn time_vr<M: FmuModel>() -> u32 {
    if M::table().variables.iter().any(|v| v.vr == 0) {
        event_indicator_vrs::<M>().last().unwrap_or(vr_after::<M>()) + 1
    } else {
        0
    }
}

/// A Float64 the table does not have (time, an event indicator): no unit, no start.
fn no_attributes() -> RealAttributes {
    RealAttributes { unit: None, display_unit: None, min: None, max: None, start: None, derivative: None }
}

/// The value reference after the table's highest.
fn vr_after<M: FmuModel>() -> u32 {
    M::table().variables.iter().map(|v| v.vr).max().unwrap_or(0) + 1
}

fn variable<M: FmuModel>(v: &crate::core::table::Variable<M::Key>, start: Option<Value>) -> Variable3 {
    let head = VariableHead::of(v);
    match typed(&v.ty, start, v.name) {
        Typed::Real(mut attributes) => {
            attributes.derivative =
                M::table().states.iter().find(|s| s.derivative == v.name).map(|s| vr_of::<M>(s.state));
            Variable3::Float64 { head, attributes }
        }
        Typed::Integer(attributes) => Variable3::Int32 { head, attributes },
        Typed::Enumeration(attributes) => Variable3::Enumeration { head, attributes },
        Typed::Boolean(attributes) => Variable3::Boolean { head, attributes },
        Typed::String(start) => Variable3::String { head, start: start.map(|value| StartXml { value }) },
    }
}

fn document<M: FmuModel>() -> ModelDescription3 {
    let table = M::table();
    let mut start_model = M::new();
    let mut variables: Vec<Variable3> = table
        .variables
        .iter()
        .map(|v| {
            let start = v.is_settable().then(|| start_model.get(v.key).expect("a start value can always be read"));
            variable::<M>(v, start)
        })
        .collect();
    let time_vr = time_vr::<M>();
    variables.insert(
        0,
        Variable3::Float64 {
            head: VariableHead {
                name: "time".to_owned(),
                vr: time_vr,
                description: "Simulation time",
                causality: "independent",
                variability: "continuous",
                initial: None,
            },
            attributes: RealAttributes {
                unit: M::units().iter().any(|u| u.name == "s").then_some("s"),
                ..no_attributes()
            },
        },
    );
    variables.extend(event_indicator_vrs::<M>().enumerate().map(|(i, vr)| Variable3::Float64 {
        head: VariableHead {
            name: format!("eventIndicator[{}]", i + 1),
            vr,
            description:
                "An event indicator of Model Exchange (fmi3GetEventIndicators; an event is where it changes sign)",
            causality: "local",
            variability: "continuous",
            initial: None,
        },
        attributes: no_attributes(),
    }));
    let mut unknowns: Vec<Unknown3> = table
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| Unknown3::Output(Dependent { vr: v.vr, dependencies: depends::<M>(v.depends_on, run_time) }))
        .collect();
    unknowns.extend(table.states.iter().map(|s| {
        let v = &table.variables[table.position(s.derivative).expect("checked")];
        Unknown3::ContinuousStateDerivative(Dependent { vr: v.vr, dependencies: depends::<M>(v.depends_on, run_time) })
    }));
    unknowns.extend(
        table
            .variables
            .iter()
            .filter(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter | Causality::Local))
            .map(|v| {
                Unknown3::InitialUnknown(Dependent { vr: v.vr, dependencies: depends::<M>(v.depends_on, initial) })
            }),
    );
    // The indicators depend on the states; the table does not say which, so no list (FMI
    // 3.0: a missing list means it may depend on all knowns).
    unknowns
        .extend(event_indicator_vrs::<M>().map(|vr| Unknown3::EventIndicator(Dependent { vr, dependencies: None })));
    let enumerations = table.enumerations();
    let has_states = !table.states.is_empty();
    let common = || Common {
        model_identifier: M::MODEL_IDENTIFIER,
        get_set_state: true,
        serialize_state: true,
        directional: M::PROVIDES_DIRECTIONAL_DERIVATIVE,
        adjoint: M::PROVIDES_DIRECTIONAL_DERIVATIVE,
    };
    ModelDescription3 {
        fmi_version: "3.0",
        model_name: M::MODEL_NAME,
        token: token::<M>(),
        about: about::<M>(),
        model_exchange: has_states.then(|| ModelExchange3 { common: common(), needs_completed_integrator_step: true }),
        co_simulation: CoSimulation3 {
            common: common(),
            variable_step: true,
            max_output_derivative_order: crate::core::model::output_derivative_order::<M>(),
            has_event_mode: false,
            intermediate_update: M::PROVIDES_INTERMEDIATE_UPDATE,
        },
        unit_definitions: unit_definitions::<M>(),
        type_definitions: (!enumerations.is_empty()).then(|| TypeDefinitions3 {
            types: enumerations
                .into_iter()
                .map(|e| EnumerationType { name: e.name, description: e.description, items: items(e) })
                .collect(),
        }),
        log_categories: log_categories("fmi3"),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables3 { variables },
        model_structure: ModelStructure3 { unknowns },
    }
}

/// The complete FMI 3.0 modelDescription.xml of a model.
pub fn model_description<M: FmuModel>() -> String {
    xml(&document::<M>())
}

/// The instantiationToken: the 2.0 GUID, so that both descriptions of one build name the
/// same build and an FMU state serialized by one version reads back in the other.
pub fn token<M: FmuModel>() -> &'static str {
    crate::fmi2::description::guid::<M>()
}
