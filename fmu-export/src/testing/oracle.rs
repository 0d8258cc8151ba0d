//! The one oracle of the FMI call rules, for both versions: which call the standard allows in
//! which state, which variable may be set when, and where a call leads. The boundary tests
//! (`testing::boundary`), the proptest fuzzers (tests/fuzz_call_sequences.rs,
//! tests/fuzz_model_exchange.rs, tests/fuzz_fmi3.rs) and the libFuzzer driver
//! (fuzz/fuzz_targets/calls.rs) all ask it.
//!
//! It is written from the standard's text and not from the layer's own tables
//! (fmi2/phase.rs, fmi3/phase.rs): it is what tests them, so it must not share their
//! mistakes. One table serves both versions, with a column for each where they differ: FMI
//! 2.0's tables of sections 3.2.3 (Model Exchange) and 4.2.4 (Co-Simulation), FMI 3.0's
//! "Allowed Function Calls" of sections 2.3, 3.2 and 4.2. The states and rows are the union
//! of the two versions'; a version never reaches the states, and never calls the rows, that
//! are not its own.
//!
//! FMI 2.0 states an FMU of this layer never enters are left out: a synchronous slave never
//! returns fmi2Pending, so stepInProgress and stepCanceled do not occur; fmi2Discard of
//! fmi2DoStep leads to stepFailed.
//!
//! How FMI 3.0's text is read here (sections 2.3, 3.2 and 4.2 list the allowed calls of each
//! state):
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

use crate::core::model::Interface;
use crate::core::table::{Causality, Variability};

// Both headers number their statuses alike (fmi2Pending aside), so one set serves both; a
// test below holds them to the headers.
pub const OK: u32 = 0;
pub const WARNING: u32 = 1;
pub const DISCARD: u32 = 2;
pub const ERROR: u32 = 3;
pub const FATAL: u32 = 4;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    /// Co-Simulation between steps: 2.0's slaveInitialized with no failed step (stepComplete),
    /// 3.0's Step Mode.
    StepMode,
    /// 2.0 Co-Simulation: the last fmi2DoStep returned fmi2Discard.
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    /// After fmiXTerminate; in 3.0 also after any fmi3Error.
    Terminated,
    /// 2.0: after any fmi2Error.
    Error,
    /// After fmiXFatal: only fmiXFreeInstance remains.
    Fatal,
}

impl State {
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepMode => "StepMode",
            State::StepFailed => "StepFailed",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }
}

/// A row of the rules: a function, or a group of functions with the same marks, of either
/// version.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    // Both versions, in every state but Fatal.
    Reset,
    SetDebugLogging,
    /// fmiXGet/Set/FreeFMUstate, fmiXSerializedFMUstateSize, fmiX(De)SerializeFMUstate.
    FmuState,
    // Both versions.
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    /// fmiXSet of any type, for some variable (`settable` says which).
    Set,
    /// fmiXGet of any type.
    Get,
    GetDirectionalDerivative,
    DoStep,
    EnterEventMode,
    EnterContinuousTimeMode,
    SetTime,
    SetContinuousStates,
    CompletedIntegratorStep,
    /// fmiXGetContinuousStates, fmi2GetDerivatives or fmi3GetContinuousStateDerivatives,
    /// fmiXGetEventIndicators.
    GetModelVector,
    GetNominalsOfContinuousStates,
    // FMI 2.0 only.
    SetupExperiment,
    CancelStep,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    /// fmi2GetStatus and fmi2GetReal/Integer/Boolean/StringStatus.
    GetStatus,
    NewDiscreteStates,
    // FMI 3.0 only.
    GetAdjointDerivative,
    /// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies.
    VariableDependencies,
    EnterConfigurationMode,
    ExitConfigurationMode,
    /// fmi3GetClock, fmi3SetClock and the interval and shift functions.
    Clocks,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    /// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    GetNumber,
    EnterStepMode,
    GetOutputDerivatives,
    /// Scheduled Execution only.
    ActivateModelPartition,
}

/// The kinds of settable variable the standard's restrictions on fmiXSet distinguish.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Settable {
    Input,
    TunableParameter,
    /// A fixed parameter (or an initial value: set before initialization ends only).
    FixedParameter,
}

impl Settable {
    /// The kind of a variable as modelDescription.xml declares it; None for one that is never
    /// settable (an output, a calculated parameter, a local).
    pub fn of(causality: Causality, variability: Variability) -> Option<Settable> {
        match (causality, variability) {
            (Causality::Input, _) => Some(Settable::Input),
            (Causality::Parameter, Variability::Tunable) => Some(Settable::TunableParameter),
            (Causality::Parameter, _) => Some(Settable::FixedParameter),
            _ => None,
        }
    }
}

impl Version {
    /// The row of the C function `name` of this version; None for a function the state
    /// machines do not constrain (fmiXGetVersion, the instantiation functions,
    /// fmiXFreeInstance), a function of the other version or an unknown name.
    pub fn call(self, name: &str) -> Option<Call> {
        match self {
            Version::Fmi2 => row2(name),
            Version::Fmi3 => row3(name),
        }
    }

    /// Whether the standard allows `call` on an instance of `interface` in `state`.
    pub fn allowed(self, interface: Interface, call: Call, state: State) -> bool {
        use State::*;
        if state == Fatal {
            return false;
        }
        let (v2, v3) = (self == Version::Fmi2, self == Version::Fmi3);
        let (cs, me) = (interface == Interface::CoSimulation, interface == Interface::ModelExchange);
        // 3.0's super state Initialized.
        let initialized = matches!(state, EventMode | StepMode | ContinuousTimeMode);
        match call {
            Call::Reset | Call::SetDebugLogging | Call::FmuState => true,
            Call::EnterInitializationMode => state == Instantiated,
            Call::ExitInitializationMode => state == InitializationMode,
            Call::Terminate if v3 => initialized,
            Call::Terminate if cs => matches!(state, StepMode | StepFailed),
            Call::Terminate => matches!(state, EventMode | ContinuousTimeMode),
            // 3.0's Instantiated included: see the reading of its table above.
            Call::Get => v3 || state != Instantiated,
            Call::Set if v3 => {
                matches!(state, Instantiated | InitializationMode | EventMode | StepMode | ContinuousTimeMode)
            }
            Call::Set if cs => matches!(state, Instantiated | InitializationMode | StepMode),
            Call::Set => matches!(state, Instantiated | InitializationMode | EventMode | ContinuousTimeMode),
            Call::GetDirectionalDerivative => state != Instantiated,
            Call::DoStep => cs && state == StepMode,
            // Co-Simulation's fmi3EnterEventMode needs eventModeUsed, which this FMU refuses;
            // unlike 2.0, 3.0 has no fmi3EnterEventMode in Event Mode.
            Call::EnterEventMode if v3 => me && state == ContinuousTimeMode,
            Call::EnterEventMode => me && matches!(state, EventMode | ContinuousTimeMode),
            Call::EnterContinuousTimeMode => me && state == EventMode,
            // 3.0's section 3.2 lists it in Continuous-Time Mode only; the Reference FMUs also
            // in Event Mode, and this layer follows them (fmi3/phase.rs says why).
            Call::SetTime => me && matches!(state, EventMode | ContinuousTimeMode),
            Call::SetContinuousStates | Call::CompletedIntegratorStep => me && state == ContinuousTimeMode,
            Call::GetModelVector if v3 => {
                me && matches!(state, InitializationMode | EventMode | ContinuousTimeMode | Terminated)
            }
            Call::GetModelVector => me && state != Instantiated,
            // Unlike 2.0, not in 3.0's Instantiated: section 2.3 does not list it there.
            Call::GetNominalsOfContinuousStates if v3 => {
                me && (initialized || matches!(state, InitializationMode | Terminated))
            }
            Call::GetNominalsOfContinuousStates => me,
            Call::SetupExperiment => v2 && state == Instantiated,
            // Only in stepInProgress, which a synchronous slave never enters.
            Call::CancelStep => false,
            Call::SetRealInputDerivatives => v2 && cs && matches!(state, Instantiated | InitializationMode | StepMode),
            Call::GetRealOutputDerivatives => v2 && cs && matches!(state, StepMode | StepFailed | Terminated | Error),
            Call::GetStatus => v2 && cs && matches!(state, StepMode | StepFailed | Terminated),
            Call::NewDiscreteStates => v2 && me && state == EventMode,
            Call::GetAdjointDerivative => v3 && state != Instantiated,
            Call::VariableDependencies => v3 && matches!(state, ContinuousTimeMode | StepMode),
            Call::EnterConfigurationMode => v3 && matches!(state, Instantiated | EventMode | StepMode),
            // Only in Configuration and Reconfiguration Mode, which are never entered here.
            Call::ExitConfigurationMode => false,
            Call::Clocks => v3 && matches!(state, InitializationMode | EventMode),
            Call::EvaluateDiscreteStates | Call::UpdateDiscreteStates => v3 && state == EventMode,
            // Section 2.3 lists them in Instantiated and Event Mode; the Reference FMUs answer in
            // any state, and this layer follows them (fmi3/phase.rs says why).
            Call::GetNumber => v3 && me,
            Call::EnterStepMode => v3 && cs && state == EventMode,
            Call::GetOutputDerivatives => v3 && cs && matches!(state, StepMode | Terminated),
            Call::ActivateModelPartition => false,
        }
    }

    /// Whether a variable of kind `kind` may be set in `state`: the footnotes of fmi2SetXXX
    /// and the restrictions of each state's fmi3Set{VariableType} say the same.
    pub fn settable(self, interface: Interface, kind: Settable, state: State) -> bool {
        use Settable::*;
        let kinds: &[Settable] = match (interface, state) {
            (_, State::Instantiated | State::InitializationMode) => &[Input, TunableParameter, FixedParameter],
            (Interface::CoSimulation, State::StepMode) | (Interface::ModelExchange, State::EventMode) => {
                &[Input, TunableParameter]
            }
            (Interface::ModelExchange, State::ContinuousTimeMode) => &[Input],
            _ => &[],
        };
        kinds.contains(&kind)
    }

    /// The state after `call` (None: a call the rules do not constrain) returned `status` in
    /// `state`; None when the caller cannot know it: after a restored snapshot (the caller
    /// that restored one knows its state) and after any call from a state that was not known.
    /// A call that is not allowed must have returned fmiXError, which leads where every
    /// fmiXError leads.
    pub fn after(self, interface: Interface, call: Option<Call>, state: Option<State>, status: u32) -> Option<State> {
        use State::*;
        if status == FATAL || state == Some(Fatal) {
            return Some(Fatal);
        }
        match (self, status) {
            (Version::Fmi2, ERROR) => return Some(Error),
            // "If any function called in super state FMU State Setable returns fmi3Error, the
            // FMU enters state Terminated" (2.3.1).
            (Version::Fmi3, ERROR) => return Some(Terminated),
            // "The FMU is in the same state as before the call" (2.2.3).
            (Version::Fmi3, DISCARD) => return state,
            _ => {}
        }
        let (state, call) = match (state, call) {
            (_, Some(Call::Reset)) => return Some(Instantiated),
            (Some(s), Some(c)) => (s, c),
            (s, None) => return s,
            (None, Some(_)) => return None,
        };
        Some(match call {
            Call::EnterInitializationMode => InitializationMode,
            // 3.0: eventModeUsed is false, so Co-Simulation goes to Step Mode as in 2.0.
            Call::ExitInitializationMode if interface == Interface::CoSimulation => StepMode,
            Call::ExitInitializationMode => EventMode,
            Call::Terminate => Terminated,
            Call::DoStep if status == DISCARD => StepFailed,
            Call::DoStep | Call::EnterStepMode => StepMode,
            Call::EnterEventMode => EventMode,
            Call::EnterContinuousTimeMode => ContinuousTimeMode,
            // Which of the FMU-state functions it was, the row does not say: the caller that
            // restored a snapshot passes None for the state.
            _ => state,
        })
    }

    /// The C name of fmiXSetFMUstate: after it the state is the snapshot's.
    fn set_fmu_state(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmi2SetFMUstate",
            Version::Fmi3 => "fmi3SetFMUState",
        }
    }
}

/// The FMI 2.0 row of the C function `name` ("fmi2DoStep").
fn row2(name: &str) -> Option<Call> {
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

/// The FMI 3.0 row of the C function `name` ("fmi3DoStep").
fn row3(name: &str) -> Option<Call> {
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

/// An instance's place in its version's state machine as its caller can know it from the
/// statuses alone: what the libFuzzer driver keeps per instance.
#[derive(Debug, Clone, Copy)]
pub struct Follower {
    pub version: Version,
    pub interface: Interface,
    pub state: Option<State>,
}

impl Follower {
    /// A new instance.
    pub fn new(version: Version, interface: Interface) -> Self {
        Follower { version, interface, state: Some(State::Instantiated) }
    }

    /// Checks that `function` returned fmiXError if the standard does not allow it in the
    /// known state, then follows it to its next state.
    pub fn called(&mut self, function: &str, status: u32) {
        let call = self.version.call(function);
        if let (Some(c), Some(state)) = (call, self.state) {
            assert!(
                self.version.allowed(self.interface, c, state) || status == ERROR,
                "{function} in state {state:?} of a {:?} instance returned {status}: the standard does not allow it there",
                self.interface
            );
        }
        self.state = if function == self.version.set_fmu_state() && status <= WARNING {
            None
        } else {
            self.version.after(self.interface, call, self.state, status)
        };
    }
}

#[cfg(test)]
mod tests {
    use super::Version::{Fmi2, Fmi3};
    use super::*;

    #[test]
    fn the_statuses_are_the_headers() {
        use fmi_sys::fmi2::*;
        use fmi_sys::fmi3::*;
        let fmi2 = [
            fmi2Status_fmi2OK,
            fmi2Status_fmi2Warning,
            fmi2Status_fmi2Discard,
            fmi2Status_fmi2Error,
            fmi2Status_fmi2Fatal,
        ];
        let fmi3 = [
            fmi3Status_fmi3OK,
            fmi3Status_fmi3Warning,
            fmi3Status_fmi3Discard,
            fmi3Status_fmi3Error,
            fmi3Status_fmi3Fatal,
        ];
        assert_eq!(fmi2, [OK, WARNING, DISCARD, ERROR, FATAL]);
        assert_eq!(fmi3, [OK, WARNING, DISCARD, ERROR, FATAL]);
    }

    #[test]
    fn kinds_of_settable_variables() {
        assert_eq!(Settable::of(Causality::Input, Variability::Continuous), Some(Settable::Input));
        assert_eq!(Settable::of(Causality::Parameter, Variability::Tunable), Some(Settable::TunableParameter));
        assert_eq!(Settable::of(Causality::Parameter, Variability::Fixed), Some(Settable::FixedParameter));
        assert_eq!(Settable::of(Causality::Output, Variability::Continuous), None);
    }

    #[test]
    fn a_follower_forgets_the_state_after_a_restored_snapshot_until_a_reset() {
        let mut f = Follower::new(Fmi2, Interface::CoSimulation);
        f.called("fmi2EnterInitializationMode", OK);
        assert_eq!(f.state, Some(State::InitializationMode));
        f.called("fmi2SetFMUstate", OK);
        assert_eq!(f.state, None);
        f.called("fmi2DoStep", OK);
        assert_eq!(f.state, None);
        f.called("fmi2Reset", OK);
        assert_eq!(f.state, Some(State::Instantiated));
    }

    #[test]
    #[should_panic(expected = "the standard does not allow it there")]
    fn a_follower_refuses_success_where_the_standard_forbids_the_call() {
        Follower::new(Fmi3, Interface::CoSimulation).called("fmi3DoStep", OK);
    }

    #[test]
    fn every_fmi2_call_of_the_standard_has_a_row_and_unknown_names_none() {
        for name in ["fmi2DoStep", "fmi2GetReal", "fmi2DeSerializeFMUstate", "fmi2GetNominalsOfContinuousStates"] {
            assert!(Fmi2.call(name).is_some(), "{name}");
        }
        assert_eq!(Fmi2.call("fmi2Instantiate"), None);
        assert_eq!(Fmi2.call("DoStep"), None);
    }

    #[test]
    fn fmi2_marks_on_key_points() {
        let (cs, me) = (Interface::CoSimulation, Interface::ModelExchange);
        assert!(Fmi2.allowed(cs, Call::DoStep, State::StepMode));
        assert!(!Fmi2.allowed(cs, Call::DoStep, State::StepFailed));
        assert!(!Fmi2.allowed(me, Call::DoStep, State::EventMode));
        assert!(Fmi2.allowed(me, Call::SetContinuousStates, State::ContinuousTimeMode));
        assert!(!Fmi2.allowed(cs, Call::SetContinuousStates, State::StepMode));
        assert!(Fmi2.allowed(cs, Call::Reset, State::Error) && !Fmi2.allowed(cs, Call::Reset, State::Fatal));
        assert!(!Fmi2.settable(cs, Settable::FixedParameter, State::StepMode));
        assert!(Fmi2.settable(me, Settable::TunableParameter, State::EventMode));
        assert!(!Fmi2.settable(me, Settable::TunableParameter, State::ContinuousTimeMode));
        assert_eq!(Fmi2.after(cs, Some(Call::DoStep), Some(State::StepMode), DISCARD), Some(State::StepFailed));
        assert_eq!(
            Fmi2.after(me, Some(Call::ExitInitializationMode), Some(State::InitializationMode), 0),
            Some(State::EventMode)
        );
        assert_eq!(Fmi2.after(cs, Some(Call::Reset), None, 0), Some(State::Instantiated));
        assert_eq!(Fmi2.after(cs, Some(Call::Get), None, 0), None);
    }

    #[test]
    fn fmi3_names_map_to_rows() {
        assert_eq!(Fmi3.call("fmi3GetFloat64"), Some(Call::Get));
        assert_eq!(Fmi3.call("fmi3SetBinary"), Some(Call::Set));
        assert_eq!(Fmi3.call("fmi3GetClock"), Some(Call::Clocks));
        assert_eq!(Fmi3.call("fmi3GetNumberOfEventIndicators"), Some(Call::GetNumber));
        assert_eq!(Fmi3.call("fmi3GetNumberOfVariableDependencies"), Some(Call::VariableDependencies));
        assert_eq!(Fmi3.call("fmi3GetFloat65"), None);
        assert_eq!(Fmi3.call("fmi3InstantiateCoSimulation"), None);
        assert_eq!(Fmi3.call("fmi2DoStep"), None);
    }

    #[test]
    fn fmi3_marks_on_key_points() {
        let (cs, me) = (Interface::CoSimulation, Interface::ModelExchange);
        assert!(Fmi3.allowed(cs, Call::DoStep, State::StepMode) && !Fmi3.allowed(cs, Call::DoStep, State::Terminated));
        assert!(Fmi3.allowed(me, Call::SetTime, State::ContinuousTimeMode));
        // As the Reference FMUs: fmi3SetTime in Event Mode too; unlike FMI 2.0, no
        // fmi3EnterEventMode in Event Mode.
        assert!(
            Fmi3.allowed(me, Call::SetTime, State::EventMode)
                && !Fmi3.allowed(me, Call::EnterEventMode, State::EventMode)
        );
        assert!(!Fmi3.allowed(me, Call::GetNominalsOfContinuousStates, State::Instantiated));
        assert!(
            Fmi3.allowed(me, Call::GetNumber, State::Instantiated)
                && Fmi3.allowed(me, Call::GetNumber, State::Terminated)
        );
        assert!(!Fmi3.allowed(me, Call::GetNumber, State::Fatal));
        assert!(!Fmi3.allowed(cs, Call::GetNumber, State::Instantiated));
        assert!(Fmi3.allowed(cs, Call::GetOutputDerivatives, State::Terminated));
        assert!(
            !Fmi3.allowed(cs, Call::Terminate, State::Terminated) && Fmi3.allowed(cs, Call::Reset, State::Terminated)
        );
        assert!(!Fmi3.allowed(cs, Call::Reset, State::Fatal));
        assert!(Fmi3.settable(cs, Settable::TunableParameter, State::StepMode));
        assert!(!Fmi3.settable(me, Settable::TunableParameter, State::ContinuousTimeMode));
        assert!(!Fmi3.settable(cs, Settable::FixedParameter, State::StepMode));
        assert_eq!(
            Fmi3.after(me, Some(Call::ExitInitializationMode), Some(State::InitializationMode), 0),
            Some(State::EventMode)
        );
        assert_eq!(Fmi3.after(cs, Some(Call::DoStep), Some(State::StepMode), ERROR), Some(State::Terminated));
        assert_eq!(Fmi3.after(cs, Some(Call::DoStep), Some(State::StepMode), DISCARD), Some(State::StepMode));
        assert_eq!(Fmi3.after(cs, Some(Call::Reset), None, 0), Some(State::Instantiated));
    }

    #[test]
    fn a_version_has_none_of_the_other_versions_rows() {
        assert_eq!(Fmi2.call("fmi3DoStep"), None);
        assert_eq!(Fmi3.call("fmi2SetupExperiment"), None);
        let me = Interface::ModelExchange;
        assert!(!Fmi3.allowed(me, Call::NewDiscreteStates, State::EventMode));
        assert!(!Fmi2.allowed(me, Call::UpdateDiscreteStates, State::EventMode));
        assert!(!Fmi3.allowed(Interface::CoSimulation, Call::SetupExperiment, State::Instantiated));
    }
}
