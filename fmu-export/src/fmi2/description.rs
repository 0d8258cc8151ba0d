//! modelDescription.xml written from a model's variable table, and the GUID derived from it.
#![forbid(unsafe_code)]

use std::any::TypeId;
use std::sync::Mutex;

use serde::Serialize;

use crate::core::model::FmuModel;
use crate::core::table::{Causality, Enumeration};
use crate::core::xml::*;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(flatten)]
    about: About,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    model_exchange: Option<ModelExchange>,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

/// The attributes both interfaces start with.
#[derive(Serialize)]
struct Identity {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
}

/// The attributes both interfaces end with.
#[derive(Serialize)]
struct Capabilities {
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct ModelExchange {
    #[serde(flatten)]
    identity: Identity,
    #[serde(rename = "@completedIntegratorStepNotNeeded")]
    completed_integrator_step_not_needed: bool,
    #[serde(flatten)]
    capabilities: Capabilities,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(flatten)]
    identity: Identity,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    run_asynchronously: bool,
    #[serde(flatten)]
    capabilities: Capabilities,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

#[derive(Serialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "Enumeration")]
    enumeration: EnumerationXml,
}

#[derive(Serialize)]
struct EnumerationXml {
    #[serde(rename = "Item")]
    items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(flatten)]
    head: VariableHead,
    #[serde(rename = "$value")]
    ty: TypeXml,
}

#[derive(Serialize)]
enum TypeXml {
    Real {
        #[serde(flatten)]
        attributes: RealAttributes,
    },
    Integer {
        #[serde(flatten)]
        attributes: IntegerAttributes,
    },
    Boolean {
        #[serde(flatten)]
        attributes: BooleanAttributes,
    },
    String {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Enumeration {
        #[serde(flatten)]
        attributes: EnumerationAttributes,
    },
}

impl From<Typed> for TypeXml {
    fn from(t: Typed) -> TypeXml {
        match t {
            Typed::Real(attributes) => TypeXml::Real { attributes },
            Typed::Integer(attributes) => TypeXml::Integer { attributes },
            Typed::Enumeration(attributes) => TypeXml::Enumeration { attributes },
            Typed::Boolean(attributes) => TypeXml::Boolean { attributes },
            Typed::String(start) => TypeXml::String { start },
        }
    }
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "Derivatives", skip_serializing_if = "Option::is_none")]
    derivatives: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: u32,
    #[serde(rename = "@dependencies")]
    dependencies: String,
}

/// 1-based ScalarVariable index of a variable named in a `depends_on` list or a state.
fn index_of<M: FmuModel>(name: &str) -> u32 {
    position_of::<M>(name) as u32 + 1
}

fn identity<M: FmuModel>() -> Identity {
    Identity { model_identifier: M::MODEL_IDENTIFIER, needs_execution_tool: false }
}

fn capabilities<M: FmuModel>() -> Capabilities {
    Capabilities {
        once_per_process: false,
        no_memory_management: true,
        get_set_state: true,
        serialize_state: true,
        directional_derivative: M::PROVIDES_DIRECTIONAL_DERIVATIVE,
    }
}

fn simple_type(e: &'static Enumeration) -> SimpleType {
    SimpleType { name: e.name, description: e.description, enumeration: EnumerationXml { items: items(e) } }
}

fn document<M: FmuModel>(guid: &str) -> ModelDescription<'_> {
    let table = M::table();
    let mut start_model = M::new();
    let variables = table
        .variables
        .iter()
        .map(|v| {
            let start = v.is_settable().then(|| start_model.get(v.key).expect("a start value can always be read"));
            let mut ty = typed(&v.ty, start, v.name);
            if let Typed::Real(attributes) = &mut ty {
                attributes.derivative =
                    table.states.iter().find(|s| s.derivative == v.name).map(|s| index_of::<M>(s.state));
            }
            ScalarVariable { head: VariableHead::of(v), ty: ty.into() }
        })
        .collect();
    let depends = |names: &[&str], keep: fn(Known) -> bool| dependencies::<M>(names, keep, index_of::<M>);
    let unknowns = |filter: &dyn Fn(Causality) -> bool, keep: fn(Known) -> bool| Unknowns {
        unknowns: table
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| filter(v.causality))
            .map(|(i, v)| Unknown { index: i as u32 + 1, dependencies: depends(v.depends_on, keep) })
            .collect(),
    };
    let has_states = !table.states.is_empty();
    let enumerations = table.enumerations();
    ModelDescription {
        fmi_version: "2.0",
        model_name: M::MODEL_NAME,
        guid,
        about: about::<M>(),
        event_indicators: M::EVENT_INDICATORS as u32,
        model_exchange: has_states.then(|| ModelExchange {
            identity: identity::<M>(),
            // Needed: a validity flag changes at a step event that it raises.
            completed_integrator_step_not_needed: false,
            capabilities: capabilities::<M>(),
        }),
        co_simulation: CoSimulation {
            identity: identity::<M>(),
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            run_asynchronously: false,
            capabilities: capabilities::<M>(),
        },
        unit_definitions: unit_definitions::<M>(),
        type_definitions: (!enumerations.is_empty())
            .then(|| TypeDefinitions { types: enumerations.into_iter().map(simple_type).collect() }),
        log_categories: log_categories("fmi2"),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: unknowns(&|c| c == Causality::Output, run_time),
            derivatives: has_states.then(|| Unknowns {
                unknowns: table
                    .states
                    .iter()
                    .map(|s| {
                        let index = index_of::<M>(s.derivative);
                        let v = &table.variables[index as usize - 1];
                        Unknown { index, dependencies: depends(v.depends_on, run_time) }
                    })
                    .collect(),
            }),
            initial_unknowns: unknowns(
                &|c| matches!(c, Causality::Output | Causality::CalculatedParameter | Causality::Local),
                initial,
            ),
        },
    }
}

fn serialize(doc: &ModelDescription) -> String {
    xml(doc)
}

/// 128-bit FNV-1a: a stable hash with no dependency, enough to tell interfaces apart.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ b as u128).wrapping_mul(PRIME))
}

/// The GUID of a model: a hash of its model description with the GUID left empty, so it
/// changes whenever a variable, unit, start value or capability changes. Computed once per
/// model type and kept: fmi2Instantiate and every snapshot ask for it.
pub fn guid<M: FmuModel>() -> &'static str {
    // A static in a generic function is shared by every model, hence the list by type (a
    // process holds one FMU or two: a list is faster than a map, and a leak checker sees its
    // entries as reachable).
    static GUIDS: Mutex<Vec<(TypeId, &'static str)>> = Mutex::new(Vec::new());
    let mut guids = GUIDS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, g)) = guids.iter().find(|(t, _)| *t == TypeId::of::<M>()) {
        return g;
    }
    let h = fnv1a_128(serialize(&document::<M>("")).as_bytes());
    let hex = format!("{h:032x}");
    let g: &'static str = Box::leak(
        format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
            .into_boxed_str(),
    );
    guids.push((TypeId::of::<M>(), g));
    g
}

/// The complete modelDescription.xml of a model.
pub fn model_description<M: FmuModel>() -> String {
    serialize(&document::<M>(guid::<M>()))
}
