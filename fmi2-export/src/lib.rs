//! A generic FMI 2.0 boundary. Any model that implements [`FmuModel`] gets the C API, the
//! state machine, logging, FMU states and a modelDescription.xml generated from its variable
//! table.
//!
//! The C API is `src/exports.rs`. It is not a module of this crate: an FMU crate compiles it
//! as a module of its own, after defining `pub type ExportedModel` at its root:
//!
//! ```ignore
//! pub type ExportedModel = MyModel;
//! #[path = "../../fmi2-export/src/exports.rs"]
//! pub mod exports;
//! ```
//!
//! so that every FMU built on this layer exports exactly the same 44 functions, each one line
//! into [`guard`].

pub mod description;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod state;

pub use instance::{Instance, Phase};

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    /// Neither set nor meant for connections: the state derivatives of Model Exchange.
    Local,
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// The FMI type of a variable, with what only that type has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Type {
    /// A Real in SI `unit`; `display_unit` is one that `FmuModel::units` declares for it.
    Real { unit: &'static str, display_unit: Option<&'static str>, min: Option<f64> },
    Boolean,
}

/// One row of a model's variable table: everything modelDescription.xml says about a
/// variable, and the key by which the model reads or writes it. Start values are not in the
/// table: they are read from a fresh model, so the XML cannot disagree with the code.
#[derive(Debug, Clone, Copy)]
pub struct Variable<K: 'static> {
    pub vr: u32,
    pub name: &'static str,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    pub description: &'static str,
    /// Names of the inputs, parameters and continuous states this output, state derivative or
    /// calculated parameter is computed from. In step and continuous-time mode the inputs and
    /// states among them count (ModelStructure/Outputs and Derivatives); at initialization
    /// the inputs and parameters (ModelStructure/InitialUnknowns).
    pub depends_on: &'static [&'static str],
    pub key: K,
}

impl<K> Variable<K> {
    /// Whether the master may give this variable a value (a start value, an input, a parameter).
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }
}

/// A unit in UnitDefinitions: SI base-unit exponents and the display units derived from it.
#[derive(Debug, Clone, Copy)]
pub struct Unit {
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub base: [i8; 8],
    /// (name, factor): display value = factor * value.
    pub display: &'static [(&'static str, f64)],
}

/// FMI's DefaultExperiment.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A value of a variable, tagged with its FMI type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Boolean(bool),
}

/// What a model asks the boundary to tell the user during a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Notice {
    /// Something the user must know, such as leaving the model's range of validity.
    Warning(String),
    /// Something that happened, such as returning into the range of validity.
    Event(String),
}

/// Which FMI interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

/// A model as the FMI boundary sees it. It never sees pointers or fmi2 types.
///
/// Co-Simulation is the required part. A model with continuous states also offers Model
/// Exchange by naming them in `STATES` and implementing the state methods; one whose
/// directional derivatives are exact sets `PROVIDES_DIRECTIONAL_DERIVATIVE`.
pub trait FmuModel: Clone + 'static {
    /// Identifies a variable for `get` and `set`.
    type Key: Copy + std::fmt::Debug + 'static;

    const MODEL_NAME: &'static str;
    const MODEL_IDENTIFIER: &'static str;
    const DESCRIPTION: &'static str;
    const VERSION: &'static str;

    fn variables() -> &'static [Variable<Self::Key>];
    fn units() -> &'static [Unit];
    fn default_experiment() -> DefaultExperiment;
    /// The GUID: a hash of the model description, cached by the implementor.
    fn guid() -> &'static str;

    /// The model with every start value.
    fn new() -> Self;
    /// The current value of a variable.
    fn get(&mut self, key: Self::Key) -> Result<Value, String>;
    /// Sets a variable; refuses a value that can never be valid (NaN, negative speed).
    fn set(&mut self, key: Self::Key, value: Value) -> Result<(), String>;
    /// The experiment starts at `start_time` (fmi2SetupExperiment), for a model whose outputs
    /// depend on time; others ignore it.
    fn set_start_time(&mut self, _start_time: f64) {}

    /// Checks the whole parameter set; called when initialization ends and after a tunable
    /// parameter changes during the simulation.
    fn validate(&self) -> Result<(), String>;
    /// Advances from `time` by `h` with the inputs held, reporting notices through `notify`.
    fn do_step(&mut self, time: f64, h: f64, notify: &mut dyn FnMut(Notice)) -> Result<(), String>;

    /// Appends the model's complete state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds a model from what `serialize` wrote; refuses anything else.
    fn deserialize(bytes: &[u8]) -> Result<Self, String>;

    /// Model Exchange: the continuous states in the order of the state vector, each as
    /// (name of the state variable, name of its derivative variable). Empty: no Model
    /// Exchange interface.
    const STATES: &'static [(&'static str, &'static str)] = &[];

    /// The continuous state vector, `STATES.len()` values.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Sets the continuous state vector; refuses non-finite values.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }

    /// The state derivatives at the current state, inputs and parameters.
    fn derivatives(&mut self, _dx: &mut [f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }

    /// Orders of magnitude of the states, for the importer's error control.
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.fill(1.0);
    }

    /// Model Exchange: whether a discrete output would change at `time` if the discrete
    /// state were updated now; the boundary then asks for a step event.
    fn discrete_update_pending(&mut self, _time: f64) -> bool {
        false
    }

    /// Model Exchange: updates the discrete outputs at an event at `time`.
    fn update_discrete(&mut self, _time: f64, _notify: &mut dyn FnMut(Notice)) {}

    /// Whether `directional_derivative` gives exact partial derivatives.
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// The sum over j of d(unknown)/d(knowns[j]) seed[j] at the current point. The boundary
    /// passes only unknowns that are Real outputs or state derivatives, and knowns that are
    /// Real inputs or (in Model Exchange) continuous states.
    fn directional_derivative(&mut self, _unknown: Self::Key, _knowns: &[Self::Key], _seed: &[f64]) -> Result<f64, String> {
        Err("this model provides no directional derivatives".into())
    }
}

/// The position of the variable named `name` in a model's table.
pub fn position<M: FmuModel>(name: &str) -> Option<usize> {
    M::variables().iter().position(|v| v.name == name)
}
