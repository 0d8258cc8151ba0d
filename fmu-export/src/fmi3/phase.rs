//! Which FMI 3.0 function may be called in which phase: the state machines of FMI 3.0
//! section 3.2 (Model Exchange) and 4.2 (Co-Simulation) over the phases both versions share
//! (`Phase::StepComplete` is 3.0's Step Mode). This FMU declares no Event Mode in
//! Co-Simulation (hasEventMode is false), no clocks, no configuration mode.
#![forbid(unsafe_code)]

use crate::core::phase::{phases, rule_of, ApiFunction, Only, Phase, Rule};

/// The FMI 3.0 functions that need an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func3 {
    SetDebugLogging,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominals,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    DoStep,
    GetOutputDerivatives,
    /// A function this FMU has but refuses, by its name: a type it has no variables of, or
    /// a capability whose flag is false in modelDescription.xml.
    Refused(&'static str),
}

use Phase::{
    ContinuousTimeMode as Cont, Error as Err_, EventMode as Event, Fatal, InitializationMode as Init,
    Instantiated as Inst, StepComplete as Step, StepFailed as Failed, Terminated as Term,
};

/// Every phase but Fatal, where only fmi3FreeInstance remains.
const LIVE: u16 = phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]);

/// The phases of each function, after the state-machine figures of FMI 3.0 sections 3.2 and
/// 4.2. A discarded fmi3DoStep leaves the instance in Step Mode where the step began (the
/// guard takes it out of 2.0's StepFailed), so every Step Mode call stays allowed.
#[rustfmt::skip]
const ALLOWED: [(Func3, Rule); 30] = [
    (Func3::SetDebugLogging, Rule::new("fmi3SetDebugLogging", LIVE, Only::Both)),
    (Func3::FreeInstance, Rule::new("fmi3FreeInstance", LIVE | phases(&[Fatal]), Only::Both)),
    (Func3::EnterInitializationMode, Rule::new("fmi3EnterInitializationMode", phases(&[Inst]), Only::Both)),
    (Func3::ExitInitializationMode, Rule::new("fmi3ExitInitializationMode", phases(&[Init]), Only::Both)),
    (Func3::EnterEventMode, Rule::new("fmi3EnterEventMode", phases(&[Cont]), Only::ModelExchange)),
    (Func3::Terminate, Rule::new("fmi3Terminate", phases(&[Step, Failed, Event, Cont]), Only::Both)),
    (Func3::Reset, Rule::new("fmi3Reset", LIVE, Only::Both)),
    (Func3::GetValues, Rule::new("fmi3GetXXX", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func3::SetValues, Rule::new("fmi3SetXXX", phases(&[Inst, Init, Step, Event, Cont]), Only::Both)),
    (Func3::GetFmuState, Rule::new("fmi3GetFMUState", LIVE, Only::Both)),
    (Func3::SetFmuState, Rule::new("fmi3SetFMUState", LIVE, Only::Both)),
    (Func3::FreeFmuState, Rule::new("fmi3FreeFMUState", LIVE, Only::Both)),
    (Func3::SerializeFmuState, Rule::new("fmi3SerializeFMUState", LIVE, Only::Both)),
    (Func3::DeserializeFmuState, Rule::new("fmi3DeserializeFMUState", LIVE, Only::Both)),
    (Func3::GetDirectionalDerivative, Rule::new("fmi3GetDirectionalDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func3::GetAdjointDerivative, Rule::new("fmi3GetAdjointDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func3::UpdateDiscreteStates, Rule::new("fmi3UpdateDiscreteStates", phases(&[Event]), Only::ModelExchange)),
    (Func3::EnterContinuousTimeMode, Rule::new("fmi3EnterContinuousTimeMode", phases(&[Event]), Only::ModelExchange)),
    (Func3::CompletedIntegratorStep, Rule::new("fmi3CompletedIntegratorStep", phases(&[Cont]), Only::ModelExchange)),
    // Event Mode as well as Continuous-Time Mode, although section 3.2 lists it in the latter
    // only: the Reference FMUs of the standard's project accept it in both, so masters tested
    // against them may call it there, and a refusal would end their run (an fmi3Error leads
    // to Terminated). Setting the time an event is handled at changes nothing here.
    (Func3::SetTime, Rule::new("fmi3SetTime", phases(&[Event, Cont]), Only::ModelExchange)),
    (Func3::SetContinuousStates, Rule::new("fmi3SetContinuousStates", phases(&[Cont]), Only::ModelExchange)),
    (Func3::GetDerivatives, Rule::new("fmi3GetContinuousStateDerivatives", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Func3::GetEventIndicators, Rule::new("fmi3GetEventIndicators", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Func3::GetContinuousStates, Rule::new("fmi3GetContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    // Unlike 2.0, not in Instantiated: section 2.3 does not list it there.
    (Func3::GetNominals, Rule::new("fmi3GetNominalsOfContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    // In every state, as the Reference FMUs answer them, although section 2.3 lists them in
    // Instantiated and Event Mode only: importers ask after initialization (the fmi crate
    // 0.8 in Continuous-Time Mode, tests/fmi3_import.rs), and the numbers never change.
    (Func3::GetNumberOfEventIndicators, Rule::new("fmi3GetNumberOfEventIndicators", LIVE, Only::ModelExchange)),
    (Func3::GetNumberOfContinuousStates, Rule::new("fmi3GetNumberOfContinuousStates", LIVE, Only::ModelExchange)),
    // Step Mode is entered from Event Mode only when the importer uses Co-Simulation's Event
    // Mode, which this FMU refuses at instantiation (hasEventMode is false).
    (Func3::EnterStepMode, Rule::new("fmi3EnterStepMode", phases(&[Event]), Only::CoSimulation)),
    (Func3::DoStep, Rule::new("fmi3DoStep", phases(&[Step]), Only::CoSimulation)),
    (Func3::GetOutputDerivatives, Rule::new("fmi3GetOutputDerivatives", phases(&[Step, Term, Err_]), Only::CoSimulation)),
];

impl ApiFunction for Func3 {
    fn rule(self) -> Rule {
        match self {
            Func3::Refused(name) => Rule::new(name, LIVE, Only::Both),
            f => rule_of(&ALLOWED, f),
        }
    }

    fn phase_name(phase: Phase) -> &'static str {
        match phase {
            Phase::StepComplete | Phase::StepFailed => "StepMode",
            other => other.name(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::model::Interface;

    #[test]
    fn every_func_has_exactly_one_row() {
        assert!(crate::core::phase::one_row_each(&ALLOWED));
    }

    #[test]
    fn key_rules_of_the_standard() {
        assert!(Func3::DoStep.allowed_in(Step) && !Func3::DoStep.allowed_in(Init));
        assert!(Func3::EnterInitializationMode.allowed_in(Inst) && !Func3::EnterInitializationMode.allowed_in(Term));
        assert!(Func3::Reset.allowed_in(Err_) && !Func3::Reset.allowed_in(Fatal));
        assert!(Func3::FreeInstance.allowed_in(Fatal));
        assert!(!Func3::SetValues.allowed_in(Term) && !Func3::GetValues.allowed_in(Inst));
        assert!(Func3::Refused("fmi3GetFloat32").allowed_in(Step) && !Func3::Refused("x").allowed_in(Fatal));
        assert!(Func3::DoStep.interface_mismatch(Interface::ModelExchange).is_some());
        assert!(Func3::SetTime.interface_mismatch(Interface::CoSimulation).is_some());
        assert!(Func3::GetValues.interface_mismatch(Interface::ModelExchange).is_none());
    }
}
