//! The instance phase: where an instance is in the state machine of its interface, shared by
//! both FMI versions, and the form of a version's call rules: one [`Rule`] per function,
//! which [`ApiFunction`] reads. Each front end writes only its own table (`fmi2::phase`,
//! `fmi3::phase`); the lookup, the phase masks and the interface check are here, once.
#![forbid(unsafe_code)]

use crate::core::model::Interface;

/// When one function of a version's C API may be called: its name for the log, the phases
/// it is allowed in (a mask of [`Phase::bit`]) and the interface it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rule {
    pub name: &'static str,
    pub phases: u16,
    pub only: Only,
}

impl Rule {
    pub const fn new(name: &'static str, phases: u16, only: Only) -> Rule {
        Rule { name, phases, only }
    }
}

/// The functions of either version's C API that need an instance, by what they do. A
/// version's table ([`Version::RULES`]) says which of them it has, under which name, and in
/// which phases; the same call under two names (fmi2NewDiscreteStates,
/// fmi3UpdateDiscreteStates) is one `Call`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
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
    GetAdjointDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    EnterEventMode,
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
    /// A function the FMU has but refuses, by its name: a type it has no variables of, or a
    /// capability whose flag is false in modelDescription.xml. Allowed wherever the
    /// instance lives, so that the refusal says why.
    Refused(&'static str),
}

/// An FMI version's call rules, which the instance checks before each call.
pub trait Version: 'static {
    /// One row per function of this version that needs an instance.
    const RULES: &'static [(Call, Rule)];

    fn rule(call: Call) -> Rule {
        match call {
            Call::Refused(name) => Rule::new(name, LIVE, Only::Both),
            call => rule_of(Self::RULES, call),
        }
    }

    fn name(call: Call) -> &'static str {
        Self::rule(call).name
    }

    fn allowed_in(call: Call, phase: Phase) -> bool {
        Self::rule(call).phases & phase.bit() != 0
    }

    /// Why `call` cannot be made on an instance of `interface`, if it cannot.
    fn interface_mismatch(call: Call, interface: Interface) -> Option<String> {
        Self::rule(call).only.mismatch(Self::name(call), interface)
    }

    /// The phase as this version's standard names it.
    fn phase_name(phase: Phase) -> &'static str {
        phase.name()
    }
}

/// The rule of `call` in a version's table. A front end only makes the calls of its own
/// version, so a missing row is a bug of the layer.
fn rule_of(table: &[(Call, Rule)], call: Call) -> Rule {
    table.iter().find(|(c, _)| *c == call).map(|(_, r)| *r).unwrap_or_else(|| panic!("{call:?} has no row"))
}

/// Whether every call of a version's table has exactly one row (its test asks).
pub fn one_row_each(table: &[(Call, Rule)]) -> bool {
    table.iter().all(|(c, _)| table.iter().filter(|(d, _)| d == c).count() == 1)
}

/// Where the instance is in the FMI 2.0 state machine of its interface. The discriminants
/// are stored in serialized FMU snapshots: new phases go at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    /// "slaveInitialized" with no step failed: doStep may be called.
    StepComplete,
    Terminated,
    /// A call returned fmi2Error: only getters, FMU snapshots, reset and free remain.
    Error,
    /// A call returned fmi2Fatal: only free remains.
    Fatal,
    /// Model Exchange: discrete states and tunable parameters may change.
    EventMode,
    /// Model Exchange: the importer's solver integrates the continuous states.
    ContinuousTimeMode,
    /// Co-Simulation: the last doStep returned fmi2Discard. The instance is where the step
    /// began; the master reads the status, restores a snapshot, terminates or resets.
    StepFailed,
}

/// Every phase, in the order of the discriminants.
const PHASES: [Phase; 9] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::StepFailed,
];

impl Phase {
    pub const fn bit(self) -> u16 {
        1 << self as u16
    }

    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
            Phase::EventMode => "EventMode",
            Phase::ContinuousTimeMode => "ContinuousTimeMode",
            Phase::StepFailed => "StepFailed",
        }
    }

    /// The phase a serialized snapshot names; Fatal is never stored, so it is refused.
    pub fn from_u8(v: u8) -> Option<Phase> {
        PHASES.into_iter().filter(|p| *p != Phase::Fatal).find(|p| *p as u8 == v)
    }
}

/// Which interface a function belongs to, in the tables of both versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Only {
    Both,
    ModelExchange,
    CoSimulation,
}

impl Only {
    /// Why the function `name` cannot be called on an instance of `interface`, if it cannot.
    pub fn mismatch(self, name: &str, interface: Interface) -> Option<String> {
        let (belongs, instance) = match (self, interface) {
            (Only::ModelExchange, Interface::CoSimulation) => ("Model Exchange", "Co-Simulation"),
            (Only::CoSimulation, Interface::ModelExchange) => ("Co-Simulation", "Model Exchange"),
            _ => return None,
        };
        Some(format!("{name} is a {belongs} function; this instance was instantiated for {instance}"))
    }
}

/// Every phase but Fatal, where only freeing the instance remains.
pub const LIVE: u16 = phases(&[
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
]);

/// The bit mask of a list of phases, for the tables of both versions.
pub const fn phases(list: &[Phase]) -> u16 {
    let mut mask = 0;
    let mut i = 0;
    while i < list.len() {
        mask |= list[i].bit();
        i += 1;
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_phases_read_back_and_fatal_is_never_read() {
        for p in PHASES.into_iter().filter(|p| *p != Phase::Fatal) {
            assert_eq!(Phase::from_u8(p as u8), Some(p));
        }
        assert_eq!(Phase::from_u8(Phase::Fatal as u8), None);
        assert_eq!(Phase::from_u8(PHASES.len() as u8), None);
    }
}
