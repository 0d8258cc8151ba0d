//! The FMI 3.0 state machines as the standard's "Allowed Function Calls" lists give them
//! (section 2.3 for the common states, 3.2 for Model Exchange's Continuous-Time Mode, 4.2 for
//! Co-Simulation's Step Mode), written from the standard's text and not from the layer's own
//! table (fmi3/phase.rs), so that the fuzzers that use them test that table: the one oracle of
//! which 3.0 call is allowed in which state and where a call leads, beside the 2.0 one
//! (`rules`), for the proptest fuzzer (tests/fuzz_fmi3.rs) and the libFuzzer driver
//! (fuzz/fuzz_targets/driver3.rs).
//!
//! How the text is read here:
//! - A function is allowed in a state if the state, or a super state it is in, lists it:
//!   FMU State Setable (every state) lists fmi3SetDebugLogging, fmi3Reset, fmi3FreeInstance
//!   and the six FMU-state functions; Initialized (Event, Continuous-Time and Step Mode)
//!   lists fmi3GetNominalsOfContinuousStates and fmi3Terminate.
//! - "If any function called in super state FMU State Setable returns fmi3Error, the FMU
//!   enters state Terminated" (2.3.1): there is no error state of its own; fmi3Fatal leaves
//!   the state machine, and only fmi3FreeInstance remains.
//! - fmi3Discard: "the FMU is in the same state as before the call" (2.2.3).
//! - Instantiated's table of equations names fmi3Get{VariableType} ("get variable start
//!   values") although its list of allowed calls does not: taken as allowed, so the FMU may
//!   serve it or refuse it with a logged error.
//! - What the FMUs of this layer declare: hasEventMode = false (Co-Simulation never enters
//!   Event Mode: the FMU refuses eventModeUsed), no clocks, no structural parameters, no
//!   Scheduled Execution, no early return. Their functions are allowed where the standard
//!   lists them (the FMU refuses them there with a logged error); Configuration Mode and
//!   Intermediate Update Mode are never entered.
//! - Step Mode's "fmi3Get{VariableType} is not allowed after fmi3Set{VariableType} without
//!   fmi3DoStep in between" is a duty of the importer that lets an FMU skip double
//!   buffering, not a state; an FMU that computes outputs on request may serve it, so it is
//!   not a mark here.

use fmi_sys::fmi3::*;

pub use super::rules::Settable;
use crate::core::model::Interface;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    EventMode,
    /// Co-Simulation.
    StepMode,
    /// Model Exchange.
    ContinuousTimeMode,
    /// After fmi3Terminate, or after any fmi3Error.
    Terminated,
    /// After fmi3Fatal: only fmi3FreeInstance.
    Fatal,
}

/// A function, or a group of functions with the same marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    Reset,
    /// fmi3Get/Set/FreeFMUState, fmi3SerializedFMUStateSize, fmi3(De)SerializeFMUState.
    FmuState,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    /// fmi3Get{VariableType}, every type.
    Get,
    /// fmi3Set{VariableType}, for some variable (`settable` says which).
    Set,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    /// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies.
    VariableDependencies,
    EnterConfigurationMode,
    ExitConfigurationMode,
    /// fmi3GetClock, fmi3SetClock and the interval and shift functions.
    Clocks,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterEventMode,
    // Model Exchange only.
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators.
    GetModelVector,
    GetNominalsOfContinuousStates,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    GetNumber,
    // Co-Simulation only.
    EnterStepMode,
    DoStep,
    GetOutputDerivatives,
    /// Scheduled Execution only.
    ActivateModelPartition,
}

impl Call {
    /// The row of the C function `name` ("fmi3DoStep"); None for a function the state
    /// machines do not constrain (fmi3GetVersion, the instantiate functions,
    /// fmi3FreeInstance) or an unknown name.
    pub fn of_function(name: &str) -> Option<Call> {
        let rest = name.strip_prefix("fmi3")?;
        const TYPES: [&str; 14] = [
            "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean",
            "String", "Binary", "Clock",
        ];
        let typed = |prefix: &str| rest.strip_prefix(prefix).is_some_and(|t| TYPES.contains(&t));
        Some(match rest {
            "GetClock" | "SetClock" => Call::Clocks,
            _ if typed("Get") => Call::Get,
            _ if typed("Set") => Call::Set,
            "SetDebugLogging" => Call::SetDebugLogging,
            "Reset" => Call::Reset,
            "GetFMUState"
            | "SetFMUState"
            | "FreeFMUState"
            | "SerializedFMUStateSize"
            | "SerializeFMUState"
            | "DeserializeFMUState" => Call::FmuState,
            "EnterInitializationMode" => Call::EnterInitializationMode,
            "ExitInitializationMode" => Call::ExitInitializationMode,
            "Terminate" => Call::Terminate,
            "GetDirectionalDerivative" => Call::GetDirectionalDerivative,
            "GetAdjointDerivative" => Call::GetAdjointDerivative,
            "GetNumberOfVariableDependencies" | "GetVariableDependencies" => Call::VariableDependencies,
            "EnterConfigurationMode" => Call::EnterConfigurationMode,
            "ExitConfigurationMode" => Call::ExitConfigurationMode,
            "GetIntervalDecimal"
            | "GetIntervalFraction"
            | "GetShiftDecimal"
            | "GetShiftFraction"
            | "SetIntervalDecimal"
            | "SetIntervalFraction"
            | "SetShiftDecimal"
            | "SetShiftFraction" => Call::Clocks,
            "EvaluateDiscreteStates" => Call::EvaluateDiscreteStates,
            "UpdateDiscreteStates" => Call::UpdateDiscreteStates,
            "EnterEventMode" => Call::EnterEventMode,
            "EnterContinuousTimeMode" => Call::EnterContinuousTimeMode,
            "CompletedIntegratorStep" => Call::CompletedIntegratorStep,
            "SetTime" => Call::SetTime,
            "SetContinuousStates" => Call::SetContinuousStates,
            "GetContinuousStates" | "GetContinuousStateDerivatives" | "GetEventIndicators" => Call::GetModelVector,
            "GetNominalsOfContinuousStates" => Call::GetNominalsOfContinuousStates,
            "GetNumberOfContinuousStates" | "GetNumberOfEventIndicators" => Call::GetNumber,
            "EnterStepMode" => Call::EnterStepMode,
            "DoStep" => Call::DoStep,
            "GetOutputDerivatives" => Call::GetOutputDerivatives,
            "ActivateModelPartition" => Call::ActivateModelPartition,
            _ => return None,
        })
    }
}

/// Whether the standard allows `call` on an instance of `interface` in `state`.
pub fn allowed(interface: Interface, call: Call, state: State) -> bool {
    use State::*;
    if state == Fatal {
        return false;
    }
    let (me, cs) = (interface == Interface::ModelExchange, interface == Interface::CoSimulation);
    // The super state Initialized.
    let initialized = matches!(state, EventMode | StepMode | ContinuousTimeMode);
    match call {
        Call::SetDebugLogging | Call::Reset | Call::FmuState => true,
        Call::EnterInitializationMode => state == Instantiated,
        Call::ExitInitializationMode => state == InitializationMode,
        Call::Terminate => initialized,
        // Instantiated included: see the reading of its table above.
        Call::Get => true,
        Call::Set => matches!(state, Instantiated | InitializationMode | EventMode | StepMode | ContinuousTimeMode),
        Call::GetDirectionalDerivative | Call::GetAdjointDerivative => state != Instantiated,
        Call::VariableDependencies => matches!(state, ContinuousTimeMode | StepMode),
        Call::EnterConfigurationMode => matches!(state, Instantiated | EventMode | StepMode),
        // Only in Configuration and Reconfiguration Mode, which are never entered here.
        Call::ExitConfigurationMode => false,
        Call::Clocks => matches!(state, InitializationMode | EventMode),
        Call::EvaluateDiscreteStates | Call::UpdateDiscreteStates => state == EventMode,
        // Co-Simulation's fmi3EnterEventMode needs eventModeUsed, which this FMU refuses.
        Call::EnterEventMode => me && state == ContinuousTimeMode,
        Call::EnterContinuousTimeMode => me && state == EventMode,
        Call::CompletedIntegratorStep | Call::SetContinuousStates => me && state == ContinuousTimeMode,
        // Section 3.2 lists it in Continuous-Time Mode only; the Reference FMUs also in Event
        // Mode, and this layer follows them (fmi3/phase.rs says why).
        Call::SetTime => me && matches!(state, EventMode | ContinuousTimeMode),
        Call::GetModelVector => me && matches!(state, InitializationMode | EventMode | ContinuousTimeMode | Terminated),
        Call::GetNominalsOfContinuousStates => me && (initialized || matches!(state, InitializationMode | Terminated)),
        // Section 2.3 lists them in Instantiated and Event Mode; the Reference FMUs answer in
        // any state, and this layer follows them (fmi3/phase.rs says why).
        Call::GetNumber => me && state != Fatal,
        Call::EnterStepMode => cs && state == EventMode,
        Call::DoStep => cs && state == StepMode,
        Call::GetOutputDerivatives => cs && matches!(state, StepMode | Terminated),
        Call::ActivateModelPartition => false,
    }
}

/// Whether a variable of kind `kind` may be set in `state` (the restrictions of each
/// state's fmi3Set{VariableType}).
pub fn settable(interface: Interface, kind: Settable, state: State) -> bool {
    use State::*;
    match (kind, state) {
        (_, Instantiated | InitializationMode) => true,
        (Settable::Input, EventMode | ContinuousTimeMode) => interface == Interface::ModelExchange,
        (Settable::Input | Settable::TunableParameter, StepMode) => interface == Interface::CoSimulation,
        (Settable::TunableParameter, EventMode) => interface == Interface::ModelExchange,
        _ => false,
    }
}

/// The state after `call` (None: a call the state machines do not constrain) returned
/// `status` in `state`; None when the caller cannot know it: after fmi3SetFMUState (the
/// snapshot's state: the caller that restored one knows it) and after any call from a state
/// that was not known.
pub fn after(interface: Interface, call: Option<Call>, state: Option<State>, status: fmi3Status) -> Option<State> {
    use State::*;
    if status == fmi3Status_fmi3Fatal || state == Some(Fatal) {
        return Some(Fatal);
    }
    if status == fmi3Status_fmi3Error {
        return Some(Terminated);
    }
    if status == fmi3Status_fmi3Discard {
        return state;
    }
    let (state, call) = match (state, call) {
        (_, Some(Call::Reset)) => return Some(Instantiated),
        (Some(s), Some(c)) => (s, c),
        (s, None) => return s,
        (None, Some(_)) => return None,
    };
    Some(match call {
        Call::EnterInitializationMode => InitializationMode,
        // eventModeUsed is false: Co-Simulation goes to Step Mode.
        Call::ExitInitializationMode if interface == Interface::CoSimulation => StepMode,
        Call::ExitInitializationMode => EventMode,
        Call::Terminate => Terminated,
        Call::EnterEventMode => EventMode,
        Call::EnterContinuousTimeMode => ContinuousTimeMode,
        Call::EnterStepMode => StepMode,
        _ => state,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_map_to_rows() {
        assert_eq!(Call::of_function("fmi3GetFloat64"), Some(Call::Get));
        assert_eq!(Call::of_function("fmi3SetBinary"), Some(Call::Set));
        assert_eq!(Call::of_function("fmi3GetClock"), Some(Call::Clocks));
        assert_eq!(Call::of_function("fmi3GetNumberOfEventIndicators"), Some(Call::GetNumber));
        assert_eq!(Call::of_function("fmi3GetNumberOfVariableDependencies"), Some(Call::VariableDependencies));
        assert_eq!(Call::of_function("fmi3GetFloat65"), None);
        assert_eq!(Call::of_function("fmi3InstantiateCoSimulation"), None);
        assert_eq!(Call::of_function("fmi2DoStep"), None);
    }

    #[test]
    fn marks_on_key_points() {
        let (cs, me) = (Interface::CoSimulation, Interface::ModelExchange);
        assert!(allowed(cs, Call::DoStep, State::StepMode) && !allowed(cs, Call::DoStep, State::Terminated));
        assert!(allowed(me, Call::SetTime, State::ContinuousTimeMode));
        // As the Reference FMUs: fmi3SetTime in Event Mode too; unlike FMI 2.0, no
        // fmi3EnterEventMode in Event Mode.
        assert!(allowed(me, Call::SetTime, State::EventMode) && !allowed(me, Call::EnterEventMode, State::EventMode));
        assert!(!allowed(me, Call::GetNominalsOfContinuousStates, State::Instantiated));
        assert!(allowed(me, Call::GetNumber, State::Instantiated) && allowed(me, Call::GetNumber, State::Terminated));
        assert!(!allowed(cs, Call::GetNumber, State::Instantiated));
        assert!(allowed(cs, Call::GetOutputDerivatives, State::Terminated));
        assert!(!allowed(cs, Call::Terminate, State::Terminated) && allowed(cs, Call::Reset, State::Terminated));
        assert!(!allowed(cs, Call::Reset, State::Fatal));
        assert!(settable(cs, Settable::TunableParameter, State::StepMode));
        assert!(!settable(me, Settable::TunableParameter, State::ContinuousTimeMode));
        assert!(!settable(cs, Settable::FixedParameter, State::StepMode));
        assert_eq!(
            after(me, Some(Call::ExitInitializationMode), Some(State::InitializationMode), 0),
            Some(State::EventMode)
        );
        assert_eq!(after(cs, Some(Call::DoStep), Some(State::StepMode), fmi3Status_fmi3Error), Some(State::Terminated));
        assert_eq!(after(cs, Some(Call::DoStep), Some(State::StepMode), fmi3Status_fmi3Discard), Some(State::StepMode));
        assert_eq!(after(cs, Some(Call::Reset), None, 0), Some(State::Instantiated));
    }
}
