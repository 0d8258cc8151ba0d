//! Which FMI 3.0 function may be called in which phase: the state machines of FMI 3.0
//! section 3.2 (Model Exchange) and 4.2 (Co-Simulation) over the phases both versions share
//! (`Phase::StepComplete` is 3.0's Step Mode). This FMU declares no Event Mode in
//! Co-Simulation (hasEventMode is false), no clocks, no configuration mode.
#![forbid(unsafe_code)]

use crate::core::phase::{phases, Call, Only, Phase, Rule, Version, LIVE};

use Phase::{
    ContinuousTimeMode as Cont, Error as Err_, EventMode as Event, Fatal, InitializationMode as Init,
    Instantiated as Inst, StepComplete as Step, StepFailed as Failed, Terminated as Term,
};

/// The phases of each function, after the state-machine figures of FMI 3.0 sections 3.2 and
/// 4.2. A discarded fmi3DoStep leaves the instance in Step Mode where the step began (the
/// guard takes it out of 2.0's StepFailed), so every Step Mode call stays allowed.
#[rustfmt::skip]
const ALLOWED: [(Call, Rule); 30] = [
    (Call::SetDebugLogging, Rule::new("fmi3SetDebugLogging", LIVE, Only::Both)),
    (Call::FreeInstance, Rule::new("fmi3FreeInstance", LIVE | phases(&[Fatal]), Only::Both)),
    (Call::EnterInitializationMode, Rule::new("fmi3EnterInitializationMode", phases(&[Inst]), Only::Both)),
    (Call::ExitInitializationMode, Rule::new("fmi3ExitInitializationMode", phases(&[Init]), Only::Both)),
    (Call::EnterEventMode, Rule::new("fmi3EnterEventMode", phases(&[Cont]), Only::ModelExchange)),
    (Call::Terminate, Rule::new("fmi3Terminate", phases(&[Step, Failed, Event, Cont]), Only::Both)),
    (Call::Reset, Rule::new("fmi3Reset", LIVE, Only::Both)),
    (Call::GetValues, Rule::new("fmi3GetXXX", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SetValues, Rule::new("fmi3SetXXX", phases(&[Inst, Init, Step, Event, Cont]), Only::Both)),
    (Call::GetFmuState, Rule::new("fmi3GetFMUState", LIVE, Only::Both)),
    (Call::SetFmuState, Rule::new("fmi3SetFMUState", LIVE, Only::Both)),
    (Call::FreeFmuState, Rule::new("fmi3FreeFMUState", LIVE, Only::Both)),
    (Call::SerializeFmuState, Rule::new("fmi3SerializeFMUState", LIVE, Only::Both)),
    (Call::DeserializeFmuState, Rule::new("fmi3DeserializeFMUState", LIVE, Only::Both)),
    (Call::GetDirectionalDerivative, Rule::new("fmi3GetDirectionalDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::GetAdjointDerivative, Rule::new("fmi3GetAdjointDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::UpdateDiscreteStates, Rule::new("fmi3UpdateDiscreteStates", phases(&[Event]), Only::ModelExchange)),
    (Call::EnterContinuousTimeMode, Rule::new("fmi3EnterContinuousTimeMode", phases(&[Event]), Only::ModelExchange)),
    (Call::CompletedIntegratorStep, Rule::new("fmi3CompletedIntegratorStep", phases(&[Cont]), Only::ModelExchange)),
    // Event Mode as well as Continuous-Time Mode, although section 3.2 lists it in the latter
    // only: the Reference FMUs of the standard's project accept it in both, so masters tested
    // against them may call it there, and a refusal would end their run (an fmi3Error leads
    // to Terminated). Setting the time an event is handled at changes nothing here.
    (Call::SetTime, Rule::new("fmi3SetTime", phases(&[Event, Cont]), Only::ModelExchange)),
    (Call::SetContinuousStates, Rule::new("fmi3SetContinuousStates", phases(&[Cont]), Only::ModelExchange)),
    (Call::GetDerivatives, Rule::new("fmi3GetContinuousStateDerivatives", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Call::GetEventIndicators, Rule::new("fmi3GetEventIndicators", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Call::GetContinuousStates, Rule::new("fmi3GetContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    // Unlike 2.0, not in Instantiated: section 2.3 does not list it there.
    (Call::GetNominals, Rule::new("fmi3GetNominalsOfContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    // In every state, as the Reference FMUs answer them, although section 2.3 lists them in
    // Instantiated and Event Mode only: importers ask after initialization (the fmi crate
    // 0.8 in Continuous-Time Mode, tests/fmi3_import.rs), and the numbers never change.
    (Call::GetNumberOfEventIndicators, Rule::new("fmi3GetNumberOfEventIndicators", LIVE, Only::ModelExchange)),
    (Call::GetNumberOfContinuousStates, Rule::new("fmi3GetNumberOfContinuousStates", LIVE, Only::ModelExchange)),
    // Step Mode is entered from Event Mode only when the importer uses Co-Simulation's Event
    // Mode, which this FMU refuses at instantiation (hasEventMode is false).
    (Call::EnterStepMode, Rule::new("fmi3EnterStepMode", phases(&[Event]), Only::CoSimulation)),
    (Call::DoStep, Rule::new("fmi3DoStep", phases(&[Step]), Only::CoSimulation)),
    (Call::GetOutputDerivatives, Rule::new("fmi3GetOutputDerivatives", phases(&[Step, Term, Err_]), Only::CoSimulation)),
];

/// FMI 3.0, whose functions' rules are the table above.
#[derive(Debug, Clone, Copy)]
pub struct Fmi3;

impl Version for Fmi3 {
    const RULES: &'static [(Call, Rule)] = &ALLOWED;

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
        assert!(Fmi3::allowed_in(Call::DoStep, Step) && !Fmi3::allowed_in(Call::DoStep, Init));
        assert!(
            Fmi3::allowed_in(Call::EnterInitializationMode, Inst)
                && !Fmi3::allowed_in(Call::EnterInitializationMode, Term)
        );
        assert!(Fmi3::allowed_in(Call::Reset, Err_) && !Fmi3::allowed_in(Call::Reset, Fatal));
        assert!(Fmi3::allowed_in(Call::FreeInstance, Fatal));
        assert!(!Fmi3::allowed_in(Call::SetValues, Term) && !Fmi3::allowed_in(Call::GetValues, Inst));
        assert!(
            Fmi3::allowed_in(Call::Refused("fmi3GetFloat32"), Step) && !Fmi3::allowed_in(Call::Refused("x"), Fatal)
        );
        assert!(Fmi3::interface_mismatch(Call::DoStep, Interface::ModelExchange).is_some());
        assert!(Fmi3::interface_mismatch(Call::SetTime, Interface::CoSimulation).is_some());
        assert!(Fmi3::interface_mismatch(Call::GetValues, Interface::ModelExchange).is_none());
    }
}
