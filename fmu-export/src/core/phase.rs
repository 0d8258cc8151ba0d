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

/// A function of one FMI version's C API as the instance checks it; the version gives its
/// rule, the rest follows from it.
pub trait ApiFunction: Copy {
    fn rule(self) -> Rule;

    fn name(self) -> &'static str {
        self.rule().name
    }

    fn allowed_in(self, phase: Phase) -> bool {
        self.rule().phases & phase.bit() != 0
    }

    /// Why this function cannot be called on an instance of `interface`, if it cannot.
    fn interface_mismatch(self, interface: Interface) -> Option<String> {
        self.rule().only.mismatch(self.name(), interface)
    }

    /// The phase as this version's standard names it.
    fn phase_name(phase: Phase) -> &'static str {
        phase.name()
    }
}

/// The rule of `func` in a version's table, which holds one row per function.
pub fn rule_of<F: PartialEq + std::fmt::Debug>(table: &[(F, Rule)], func: F) -> Rule {
    table.iter().find(|(f, _)| *f == func).map(|(_, r)| *r).unwrap_or_else(|| panic!("{func:?} has no row"))
}

/// Whether every function of a version's table has exactly one row (its test asks).
pub fn one_row_each<F: PartialEq>(table: &[(F, Rule)]) -> bool {
    table.iter().all(|(f, _)| table.iter().filter(|(g, _)| g == f).count() == 1)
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
