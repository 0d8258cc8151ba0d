//! Which FMI 2.0 function may be called in which phase: the state machines of FMI 2.0
//! section 4.2.4 (Co-Simulation) and 3.2.3 (Model Exchange), one rule per function.
#![forbid(unsafe_code)]

use crate::core::phase::{phases, rule_of, ApiFunction, Only, Phase, Rule};

/// The functions of the API that need an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    FreeInstance,
    GetValues,
    SetValues,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominals,
}

use Phase::{
    ContinuousTimeMode as Cont, Error as Err_, EventMode as Event, Fatal, InitializationMode as Init,
    Instantiated as Inst, StepComplete as Step, StepFailed as Failed, Terminated as Term,
};

/// The phases in which each function may be called: FMI 2.0 section 4.2.4 for Co-Simulation
/// (Step, Failed), section 3.2.3 for Model Exchange (Event, Cont); an instance only ever
/// reaches the phases of its own interface. fmi2Reset after fmi2Error is allowed since FMI
/// 2.0.2; fmi2Terminate after fmi2Error is not. The last column marks the Model Exchange
/// functions; the Co-Simulation ones need no mark, since a Model Exchange instance never
/// reaches the phases they are allowed in.
#[rustfmt::skip]
const ALLOWED: [(Func, Rule); 30] = [
    (Func::SetDebugLogging, Rule::new("fmi2SetDebugLogging", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::SetupExperiment, Rule::new("fmi2SetupExperiment", phases(&[Inst]), Only::Both)),
    (Func::EnterInitializationMode, Rule::new("fmi2EnterInitializationMode", phases(&[Inst]), Only::Both)),
    (Func::ExitInitializationMode, Rule::new("fmi2ExitInitializationMode", phases(&[Init]), Only::Both)),
    (Func::Terminate, Rule::new("fmi2Terminate", phases(&[Step, Failed, Event, Cont]), Only::Both)),
    (Func::Reset, Rule::new("fmi2Reset", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::FreeInstance, Rule::new("fmi2FreeInstance", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_, Fatal]), Only::Both)),
    (Func::GetValues, Rule::new("fmi2GetXXX", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::SetValues, Rule::new("fmi2SetXXX", phases(&[Inst, Init, Step, Event, Cont]), Only::Both)),
    (Func::GetFmuState, Rule::new("fmi2GetFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::SetFmuState, Rule::new("fmi2SetFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::FreeFmuState, Rule::new("fmi2FreeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::SerializeFmuState, Rule::new("fmi2SerializeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::DeserializeFmuState, Rule::new("fmi2DeSerializeFMUstate", phases(&[Inst, Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::GetDirectionalDerivative, Rule::new("fmi2GetDirectionalDerivative", phases(&[Init, Step, Failed, Event, Cont, Term, Err_]), Only::Both)),
    (Func::SetRealInputDerivatives, Rule::new("fmi2SetRealInputDerivatives", phases(&[Inst, Init, Step]), Only::Both)),
    (Func::GetRealOutputDerivatives, Rule::new("fmi2GetRealOutputDerivatives", phases(&[Step, Failed, Term, Err_]), Only::Both)),
    (Func::DoStep, Rule::new("fmi2DoStep", phases(&[Step]), Only::Both)),
    (Func::CancelStep, Rule::new("fmi2CancelStep", 0, Only::Both)),
    (Func::GetStatus, Rule::new("fmi2GetXXXStatus", phases(&[Step, Failed, Term]), Only::Both)),
    (Func::EnterEventMode, Rule::new("fmi2EnterEventMode", phases(&[Event, Cont]), Only::ModelExchange)),
    (Func::NewDiscreteStates, Rule::new("fmi2NewDiscreteStates", phases(&[Event]), Only::ModelExchange)),
    (Func::EnterContinuousTimeMode, Rule::new("fmi2EnterContinuousTimeMode", phases(&[Event]), Only::ModelExchange)),
    (Func::CompletedIntegratorStep, Rule::new("fmi2CompletedIntegratorStep", phases(&[Cont]), Only::ModelExchange)),
    (Func::SetTime, Rule::new("fmi2SetTime", phases(&[Event, Cont]), Only::ModelExchange)),
    (Func::SetContinuousStates, Rule::new("fmi2SetContinuousStates", phases(&[Cont]), Only::ModelExchange)),
    (Func::GetDerivatives, Rule::new("fmi2GetDerivatives", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Func::GetEventIndicators, Rule::new("fmi2GetEventIndicators", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Func::GetContinuousStates, Rule::new("fmi2GetContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
    (Func::GetNominals, Rule::new("fmi2GetNominalsOfContinuousStates", phases(&[Inst, Init, Event, Cont, Term, Err_]), Only::ModelExchange)),
];

impl Func {
    pub fn model_exchange_only(self) -> bool {
        self.rule().only == Only::ModelExchange
    }
}

impl ApiFunction for Func {
    fn rule(self) -> Rule {
        rule_of(&ALLOWED, self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_table_matches_the_standard_on_key_points() {
        assert!(Func::DoStep.allowed_in(Phase::StepComplete));
        assert!(!Func::DoStep.allowed_in(Phase::InitializationMode));
        assert!(!Func::Terminate.allowed_in(Phase::Error));
        assert!(Func::Reset.allowed_in(Phase::Error));
        assert!(!Func::Reset.allowed_in(Phase::Fatal));
        assert!(Func::FreeInstance.allowed_in(Phase::Fatal));
        assert!(!Func::GetValues.allowed_in(Phase::Instantiated));
        assert!(Func::SetValues.allowed_in(Phase::Instantiated));
        assert!(!Func::SetValues.allowed_in(Phase::Terminated));
        for phase in [Inst, Init, Step, Term, Err_, Fatal, Failed] {
            assert!(!Func::CancelStep.allowed_in(phase), "no asynchronous steps, nothing to cancel");
        }
        // After a discarded step: no new step and no inputs until the master restores a
        // snapshot, resets or terminates.
        assert!(!Func::DoStep.allowed_in(Failed) && !Func::SetValues.allowed_in(Failed));
        assert!(
            Func::SetFmuState.allowed_in(Failed)
                && Func::GetStatus.allowed_in(Failed)
                && Func::Terminate.allowed_in(Failed)
        );
    }

    #[test]
    fn every_func_has_exactly_one_row() {
        assert!(crate::core::phase::one_row_each(&ALLOWED));
    }
}
