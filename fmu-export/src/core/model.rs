//! The one trait through which the boundary talks to a model. A model never sees pointers,
//! fmi2 types or the instance phase.
#![forbid(unsafe_code)]

use std::path::Path;

use crate::core::bytes::ByteReader;
use crate::core::error::FmuResult;
use crate::core::table::{Table, Unit, Value};

/// FMI's DefaultExperiment.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// What a model asks the boundary to tell the user during a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Notice {
    /// Something the user must know, such as leaving the model's range of validity.
    Warning(String),
    /// Something that happened, such as returning into the range of validity.
    Event(String),
    /// The model's own integrator accepted an internal step ending at this time, inside a
    /// step: FMI 3.0's intermediate update, for a master that asked for it.
    InternalStep(f64),
}

/// Which FMI interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

/// A model as the FMI boundary sees it.
///
/// Co-Simulation is the required part. A model with continuous states (named in its table)
/// also offers Model Exchange by implementing the state methods; one whose directional
/// derivatives are exact sets `PROVIDES_DIRECTIONAL_DERIVATIVE`.
pub trait FmuModel: Clone + 'static {
    /// Identifies a variable for `get` and `set`.
    type Key: Copy + std::fmt::Debug + 'static;

    const MODEL_NAME: &'static str;
    const MODEL_IDENTIFIER: &'static str;
    const DESCRIPTION: &'static str;
    const VERSION: &'static str;
    /// The model's own part of documentation/index.html (HTML: its equations, range of
    /// validity, sources), placed between the description and the generated variable table.
    const DOCUMENTATION: &'static str = "";

    /// The variables, which drive everything the boundary does with the model.
    const TABLE: &'static Table<Self::Key>;
    /// The units and display units the table's variables use.
    const UNITS: &'static [Unit];

    fn table() -> &'static Table<Self::Key> {
        Self::TABLE
    }

    fn units() -> &'static [Unit] {
        Self::UNITS
    }
    fn default_experiment() -> DefaultExperiment;

    /// The model with every start value.
    fn new() -> Self;
    /// The FMU's resources folder, decoded from fmi2Instantiate's location, for a model that
    /// reads files; given after `new`, at instantiation and at every reset.
    fn set_resources(&mut self, _dir: &Path) {}
    /// The current value of a variable.
    fn get(&mut self, key: Self::Key) -> FmuResult<Value>;
    /// Sets a variable; refuses a value that can never be valid (NaN, negative speed). The
    /// boundary has already checked the value's type, and an Enumeration's or Integer's range.
    fn set(&mut self, key: Self::Key, value: Value) -> FmuResult;
    /// fmi2SetupExperiment: the experiment starts at `start_time`; `tolerance` is the
    /// master's relative tolerance, if it defined one, for a model that integrates: positive
    /// and finite (the boundary refuses anything else). A model that finds it outside what
    /// its integrator can use clamps it and says so with a `Severity::Warning`, which leaves
    /// the call in effect; any other error refuses the call.
    fn setup_experiment(&mut self, _start_time: f64, _tolerance: Option<f64>) -> FmuResult {
        Ok(())
    }

    /// Checks the whole parameter set; called when initialization ends, after a tunable
    /// parameter changes during the simulation, and on a deserialized snapshot.
    fn validate(&self) -> FmuResult;
    /// Work that needs the final parameters, once they are valid (reading a file named by a
    /// parameter); called by fmi2ExitInitializationMode after `validate`.
    fn initialize(&mut self) -> FmuResult {
        Ok(())
    }
    /// Advances from `time` by `h` with the inputs held, reporting notices through `notify`.
    /// A step it cannot take is `Severity::Discard`, with the model left where the step began.
    fn do_step(&mut self, time: f64, h: f64, notify: &mut dyn FnMut(Notice)) -> FmuResult;

    /// Appends what a serialized snapshot needs beyond the settable variables, which the
    /// boundary stores itself and gives back through `set`: states, memories, flags.
    fn write_internal_state(&self, out: &mut Vec<u8>);
    /// Reads back what `write_internal_state` wrote, on a model whose settable variables are
    /// already restored; refuses anything `write_internal_state` could not have written.
    fn read_internal_state(&mut self, bytes: &mut ByteReader) -> FmuResult;
    /// Checks a model read back from a serialized snapshot against the boundary's part of it,
    /// which `read_internal_state` does not see: the snapshot's `time`, and `before_start`,
    /// true when it was taken before fmi2ExitInitializationMode (nothing has stepped yet).
    /// Refuses what no run could have left, such as a clock of its own that is not `time`.
    fn check_restored(&self, _time: f64, _before_start: bool) -> FmuResult {
        Ok(())
    }

    /// The continuous state vector, one value per continuous state of the table.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Sets the continuous state vector; the boundary has refused non-finite values.
    fn set_continuous_states(&mut self, _x: &[f64]) -> FmuResult {
        Err("this model has no continuous states".into())
    }

    /// The state derivatives at the current state, inputs and parameters.
    fn derivatives(&mut self, _dx: &mut [f64]) -> FmuResult {
        Err("this model has no continuous states".into())
    }

    /// Orders of magnitude of the states, for the importer's error control.
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.fill(1.0);
    }

    /// Model Exchange: the number of event indicators (numberOfEventIndicators).
    const EVENT_INDICATORS: usize = 0;

    /// Model Exchange: the event indicators at the current point, `EVENT_INDICATORS` values;
    /// an event is where one changes sign.
    fn event_indicators(&mut self, _z: &mut [f64]) -> FmuResult {
        Ok(())
    }

    /// Model Exchange: whether a discrete output would change at `time` if the discrete
    /// state were updated now; the boundary then asks for a step event.
    fn discrete_update_pending(&mut self, _time: f64) -> bool {
        false
    }

    /// Model Exchange: updates the discrete outputs at an event at `time`.
    fn update_discrete(&mut self, _time: f64, _notify: &mut dyn FnMut(Notice)) {}
    /// Model Exchange: the importer has completed an integrator step at `time` with the
    /// accepted state set; for what a model accumulates over accepted steps rather than carries
    /// as a continuous state. Called before `discrete_update_pending`.
    fn integrator_step_completed(&mut self, _time: f64) {}

    /// Whether `do_step` reports its internal steps (`Notice::InternalStep`): FMI 3.0's
    /// providesIntermediateUpdate.
    const PROVIDES_INTERMEDIATE_UPDATE: bool = false;

    /// Whether `directional_derivative` gives exact partial derivatives.
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// The sum over j of d(unknown)/d(knowns[j]) seed[j] at the current point. The boundary
    /// passes only unknowns that are Real outputs or state derivatives, and knowns that are
    /// Real inputs or (in Model Exchange) continuous states.
    fn directional_derivative(&mut self, _unknown: Self::Key, _knowns: &[Self::Key], _seed: &[f64]) -> FmuResult<f64> {
        Err("this model provides no directional derivatives".into())
    }
}

/// The highest order of output derivatives a Co-Simulation FMU of `M` gives (FMI 3.0's
/// fmi3GetOutputDerivatives): 1 where the model has continuous states and exact directional
/// derivatives (dy/dt = dy/dx dx/dt, the inputs held over a step), else none.
pub fn output_derivative_order<M: FmuModel>() -> u32 {
    u32::from(M::PROVIDES_DIRECTIONAL_DERIVATIVE && !M::table().states.is_empty())
}
