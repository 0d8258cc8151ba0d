//! Which FMI 2.0 function may be called in which phase: the state machines of FMI 2.0
//! section 4.2.4 (Co-Simulation) and 3.2.3 (Model Exchange), one rule per function.
#![forbid(unsafe_code)]

use crate::core::phase::{phases, Call, Only, Phase, Rule, Version};

use Phase::{
    ContinuousTimeMode as Cont, Error as Err_, EventMode as Event, Fatal, InitializationMode as Init,
    Instantiated as Inst, StepComplete as Step, StepFailed as Failed, Terminated as Term,
};

/// The phases in which each function may be called: FMI 2.0 section 4.2.4 for Co-Simulation
/// (Step, Failed), section 3.2.3 for Model Exchange (Event, Cont); an instance only ever
/// reaches the phases of its own interface. fmi2Reset after fmi2Error is allowed since FMI
/// 2.0.2; fmi2Terminate after fmi2Error is not. The last column marks the functions of one
/// interface only: both interfaces reach Instantiated, InitializationMode, Terminated and
/// Error, so a Co-Simulation function allowed there (the status queries in Terminated) is
/// refused on a Model Exchange instance by its mark, not by its phases.
#[rustfmt::skip]
const ALLOWED: [(Call, Rule); 30] = [
    (Call::SetDebugLogging, Rule::new("fmi2SetDebugLogging", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SetupExperiment, Rule::new("fmi2SetupExperiment", phases(&[Inst]), Only::Both)),
    (Call::EnterInitializationMode, Rule::new("fmi2EnterInitializationMode", phases(&[Inst]), Only::Both)),
    (Call::ExitInitializationMode, Rule::new("fmi2ExitInitializationMode", phases(&[Init]), Only::Both)),
    (Call::Terminate, Rule::new("fmi2Terminate", phases(&[Step, Failed, Event, Cont]), Only::Both)),
    (Call::Reset, Rule::new("fmi2Reset", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::FreeInstance, Rule::new("fmi2FreeInstance", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_, Fatal]), Only::Both)),
    (Call::GetValues, Rule::new("fmi2GetXXX", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SetValues, Rule::new("fmi2SetXXX", phases(&[Inst, Init, Step, Event, Cont]), Only::Both)),
    (Call::GetFmuState, Rule::new("fmi2GetFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SetFmuState, Rule::new("fmi2SetFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::FreeFmuState, Rule::new("fmi2FreeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SerializeFmuState, Rule::new("fmi2SerializeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::DeserializeFmuState, Rule::new("fmi2DeSerializeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::GetDirectionalDerivative, Rule::new("fmi2GetDirectionalDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Call::SetInputDerivatives, Rule::new("fmi2SetRealInputDerivatives", phases(&[Inst, Init, Step]), Only::CoSimulation)),
    (Call::GetOutputDerivatives, Rule::new("fmi2GetRealOutputDerivatives", phases(&[Step, Failed, Term, Err_]), Only::CoSimulation)),
    (Call::DoStep, Rule::new("fmi2DoStep", phases(&[Step]), Only::CoSimulation)),
    (Call::CancelStep, Rule::new("fmi2CancelStep", 0, Only::CoSimulation)),
    (Call::GetStatus, Rule::new("fmi2GetXXXStatus", phases(&[Step, Failed, Term]), Only::CoSimulation)),
    (Call::EnterEventMode, Rule::new("fmi2EnterEventMode", phases(&[Event, Cont]), Only::ModelExchange)),
    (Call::UpdateDiscreteStates, Rule::new("fmi2NewDiscreteStates", phases(&[Event]), Only::ModelExchange)),
    (Call::EnterContinuousTimeMode, Rule::new("fmi2EnterContinuousTimeMode", phases(&[Event]), Only::ModelExchange)),
    (Call::CompletedIntegratorStep, Rule::new("fmi2CompletedIntegratorStep", phases(&[Cont]), Only::ModelExchange)),
    (Call::SetTime, Rule::new("fmi2SetTime", phases(&[Event, Cont]), Only::ModelExchange)),
    (Call::SetContinuousStates, Rule::new("fmi2SetContinuousStates", phases(&[Cont]), Only::ModelExchange)),
    (Call::GetDerivatives, Rule::new("fmi2GetDerivatives", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Call::GetEventIndicators, Rule::new("fmi2GetEventIndicators", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Call::GetContinuousStates, Rule::new("fmi2GetContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Call::GetNominals, Rule::new("fmi2GetNominalsOfContinuousStates", phases(&[Inst, Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
];

/// FMI 2.0, whose functions' rules are the table above.
#[derive(Debug, Clone, Copy)]
pub struct Fmi2;

impl Version for Fmi2 {
    const RULES: &'static [(Call, Rule)] = &ALLOWED;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_table_matches_the_standard_on_key_points() {
        assert!(Fmi2::allowed_in(Call::DoStep, Phase::StepComplete));
        assert!(!Fmi2::allowed_in(Call::DoStep, Phase::InitializationMode));
        assert!(!Fmi2::allowed_in(Call::Terminate, Phase::Error));
        assert!(Fmi2::allowed_in(Call::Reset, Phase::Error));
        assert!(!Fmi2::allowed_in(Call::Reset, Phase::Fatal));
        assert!(Fmi2::allowed_in(Call::FreeInstance, Phase::Fatal));
        assert!(!Fmi2::allowed_in(Call::GetValues, Phase::Instantiated));
        assert!(Fmi2::allowed_in(Call::SetValues, Phase::Instantiated));
        assert!(!Fmi2::allowed_in(Call::SetValues, Phase::Terminated));
        for phase in [Inst, Init, Step, Term, Err_, Fatal, Failed] {
            assert!(!Fmi2::allowed_in(Call::CancelStep, phase), "no asynchronous steps, nothing to cancel");
        }
        // After a discarded step: no new step and no inputs until the master restores a
        // snapshot, resets or terminates.
        assert!(!Fmi2::allowed_in(Call::DoStep, Failed) && !Fmi2::allowed_in(Call::SetValues, Failed));
        assert!(Fmi2::interface_mismatch(Call::GetStatus, crate::core::model::Interface::ModelExchange).is_some());
        assert!(
            Fmi2::allowed_in(Call::SetFmuState, Failed)
                && Fmi2::allowed_in(Call::GetStatus, Failed)
                && Fmi2::allowed_in(Call::Terminate, Failed)
        );
    }

    #[test]
    fn every_func_has_exactly_one_row() {
        assert!(crate::core::phase::one_row_each(&ALLOWED));
    }
}
