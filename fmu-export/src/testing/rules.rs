//! The FMI 2.0 state machines as the standard's tables mark them (section 3.2.3 for Model
//! Exchange, 4.2.4 for Co-Simulation), written from the standard and not from the layer's
//! own table (phase.rs), so that the fuzzers that use them test that table: the one oracle of
//! which call is allowed in which state and where a call leads, for the proptest fuzzers
//! (tests/fuzz_call_sequences.rs, tests/fuzz_model_exchange.rs), the boundary tests
//! (`testing::boundary`) and the libFuzzer driver (fuzz/fuzz_targets/driver.rs).
//!
//! States an FMU of this layer never enters are left out: a synchronous slave never returns
//! fmi2Pending, so stepInProgress and stepCanceled do not occur; fmi2Discard of fmi2DoStep
//! leads to stepFailed.

use fmi_sys::fmi2::*;

use crate::core::model::Interface;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    /// Co-Simulation's slaveInitialized with no failed step.
    StepComplete,
    /// Co-Simulation: the last fmi2DoStep returned fmi2Discard.
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

impl State {
    /// The name the layer's log lines give the state.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepFailed => "StepFailed",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

/// A row of the standard's tables: a function, or a group of functions with the same marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    /// fmi2GetReal/Integer/Boolean/String.
    Get,
    /// fmi2SetReal/Integer/Boolean/String, for some variable (`settable` says which).
    Set,
    /// fmi2Get/Set/FreeFMUstate, fmi2SerializedFMUstateSize, fmi2(De)SerializeFMUstate.
    FmuState,
    GetDirectionalDerivative,
    // Co-Simulation only.
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    /// fmi2GetStatus and fmi2GetReal/Integer/Boolean/StringStatus.
    GetStatus,
    // Model Exchange only.
    SetTime,
    SetContinuousStates,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    /// fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates.
    GetModelVector,
    GetNominalsOfContinuousStates,
}

impl Call {
    /// The row of the C function `name` ("fmi2DoStep"); None for a function the tables do
    /// not constrain (fmi2GetVersion, fmi2Instantiate, fmi2FreeInstance) or an unknown name.
    pub fn of_function(name: &str) -> Option<Call> {
        Some(match name.strip_prefix("fmi2")? {
            "SetDebugLogging" => Call::SetDebugLogging,
            "SetupExperiment" => Call::SetupExperiment,
            "EnterInitializationMode" => Call::EnterInitializationMode,
            "ExitInitializationMode" => Call::ExitInitializationMode,
            "Terminate" => Call::Terminate,
            "Reset" => Call::Reset,
            "GetReal" | "GetInteger" | "GetBoolean" | "GetString" | "GetInteger/Boolean" => Call::Get,
            "SetReal" | "SetInteger" | "SetBoolean" | "SetString" | "SetInteger/Boolean" => Call::Set,
            "GetFMUstate"
            | "SetFMUstate"
            | "FreeFMUstate"
            | "SerializedFMUstateSize"
            | "SerializeFMUstate"
            | "DeSerializeFMUstate" => Call::FmuState,
            "GetDirectionalDerivative" => Call::GetDirectionalDerivative,
            "SetRealInputDerivatives" => Call::SetRealInputDerivatives,
            "GetRealOutputDerivatives" => Call::GetRealOutputDerivatives,
            "DoStep" => Call::DoStep,
            "CancelStep" => Call::CancelStep,
            "GetStatus" | "GetRealStatus" | "GetIntegerStatus" | "GetBooleanStatus" | "GetStringStatus"
            | "GetXXXStatus" => Call::GetStatus,
            "SetTime" => Call::SetTime,
            "SetContinuousStates" => Call::SetContinuousStates,
            "EnterEventMode" => Call::EnterEventMode,
            "NewDiscreteStates" => Call::NewDiscreteStates,
            "EnterContinuousTimeMode" => Call::EnterContinuousTimeMode,
            "CompletedIntegratorStep" => Call::CompletedIntegratorStep,
            "GetDerivatives" | "GetEventIndicators" | "GetContinuousStates" => Call::GetModelVector,
            "GetNominalsOfContinuousStates" => Call::GetNominalsOfContinuousStates,
            _ => return None,
        })
    }
}

/// The kinds of settable variable the tables' footnotes distinguish.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Settable {
    Input,
    TunableParameter,
    /// A fixed parameter (or an initial value: set before initialization ends only).
    FixedParameter,
}

/// Whether the standard allows `call` on an instance of `interface` in `state` (an "x" of
/// its table). Fatal allows nothing here (fmi2FreeInstance is outside the rows).
pub fn allowed(interface: Interface, call: Call, state: State) -> bool {
    use State::*;
    if state == Fatal {
        return false;
    }
    let cs = interface == Interface::CoSimulation;
    match call {
        Call::SetDebugLogging | Call::Reset | Call::FmuState => true,
        Call::SetupExperiment | Call::EnterInitializationMode => state == Instantiated,
        Call::ExitInitializationMode => state == InitializationMode,
        Call::Terminate if cs => matches!(state, StepComplete | StepFailed),
        Call::Terminate => matches!(state, EventMode | ContinuousTimeMode),
        Call::Get | Call::GetDirectionalDerivative => state != Instantiated,
        Call::Set => match interface {
            Interface::CoSimulation => matches!(state, Instantiated | InitializationMode | StepComplete),
            Interface::ModelExchange => {
                matches!(state, Instantiated | InitializationMode | EventMode | ContinuousTimeMode)
            }
        },
        Call::SetRealInputDerivatives => cs && matches!(state, Instantiated | InitializationMode | StepComplete),
        Call::GetRealOutputDerivatives => cs && matches!(state, StepComplete | StepFailed | Terminated | Error),
        Call::DoStep => cs && state == StepComplete,
        // Only in stepInProgress, which a synchronous slave never enters.
        Call::CancelStep => false,
        Call::GetStatus => cs && matches!(state, StepComplete | StepFailed | Terminated),
        Call::SetTime => !cs && matches!(state, EventMode | ContinuousTimeMode),
        Call::SetContinuousStates | Call::CompletedIntegratorStep => !cs && state == ContinuousTimeMode,
        Call::EnterEventMode => !cs && matches!(state, EventMode | ContinuousTimeMode),
        Call::NewDiscreteStates | Call::EnterContinuousTimeMode => !cs && state == EventMode,
        Call::GetModelVector => !cs && state != Instantiated,
        Call::GetNominalsOfContinuousStates => !cs,
    }
}

/// Whether a variable of kind `kind` may be set in `state` (the footnotes of fmi2SetXXX).
pub fn settable(interface: Interface, kind: Settable, state: State) -> bool {
    use State::*;
    match (kind, state) {
        (_, Instantiated | InitializationMode) => true,
        (Settable::Input, StepComplete) => interface == Interface::CoSimulation,
        (Settable::Input, EventMode | ContinuousTimeMode) => interface == Interface::ModelExchange,
        (Settable::TunableParameter, StepComplete) => interface == Interface::CoSimulation,
        (Settable::TunableParameter, EventMode) => interface == Interface::ModelExchange,
        _ => false,
    }
}

/// The state after `call` (None: a call the tables do not constrain) returned `status` in
/// `state`; None when the caller cannot know it: after fmi2SetFMUstate, the state of the
/// snapshot, and after any call from a state that was not known. A call that is not allowed
/// must have returned fmi2Error, which leads to the error state like every fmi2Error.
pub fn after(interface: Interface, call: Option<Call>, state: Option<State>, status: fmi2Status) -> Option<State> {
    use State::*;
    if status == fmi2Status_fmi2Fatal || state == Some(Fatal) {
        return Some(Fatal);
    }
    if status == fmi2Status_fmi2Error {
        return Some(Error);
    }
    let (state, call) = match (state, call) {
        (_, Some(Call::Reset)) => return Some(Instantiated),
        (Some(s), Some(c)) => (s, c),
        (s, None) => return s,
        (None, Some(_)) => return None,
    };
    Some(match call {
        Call::EnterInitializationMode => InitializationMode,
        Call::ExitInitializationMode if interface == Interface::CoSimulation => StepComplete,
        Call::ExitInitializationMode => EventMode,
        Call::Terminate => Terminated,
        Call::DoStep if status == fmi2Status_fmi2Discard => StepFailed,
        Call::DoStep => StepComplete,
        Call::EnterEventMode => EventMode,
        Call::EnterContinuousTimeMode => ContinuousTimeMode,
        // Which of the FMU-state functions it was, the row does not say: the caller that
        // restored a snapshot passes None for the state.
        _ => state,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_call_of_the_standard_has_a_row_and_unknown_names_none() {
        for name in ["fmi2DoStep", "fmi2GetReal", "fmi2DeSerializeFMUstate", "fmi2GetNominalsOfContinuousStates"] {
            assert!(Call::of_function(name).is_some(), "{name}");
        }
        assert_eq!(Call::of_function("fmi2Instantiate"), None);
        assert_eq!(Call::of_function("DoStep"), None);
    }

    #[test]
    fn marks_of_the_tables_on_key_points() {
        let (cs, me) = (Interface::CoSimulation, Interface::ModelExchange);
        assert!(allowed(cs, Call::DoStep, State::StepComplete));
        assert!(!allowed(cs, Call::DoStep, State::StepFailed));
        assert!(!allowed(me, Call::DoStep, State::EventMode));
        assert!(allowed(me, Call::SetContinuousStates, State::ContinuousTimeMode));
        assert!(!allowed(cs, Call::SetContinuousStates, State::StepComplete));
        assert!(allowed(cs, Call::Reset, State::Error) && !allowed(cs, Call::Reset, State::Fatal));
        assert!(!settable(cs, Settable::FixedParameter, State::StepComplete));
        assert!(settable(me, Settable::TunableParameter, State::EventMode));
        assert!(!settable(me, Settable::TunableParameter, State::ContinuousTimeMode));
        assert_eq!(
            after(cs, Some(Call::DoStep), Some(State::StepComplete), fmi2Status_fmi2Discard),
            Some(State::StepFailed)
        );
        assert_eq!(
            after(me, Some(Call::ExitInitializationMode), Some(State::InitializationMode), 0),
            Some(State::EventMode)
        );
        assert_eq!(after(cs, Some(Call::Reset), None, 0), Some(State::Instantiated));
        assert_eq!(after(cs, Some(Call::Get), None, 0), None);
    }
}
