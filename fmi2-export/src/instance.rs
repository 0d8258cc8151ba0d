//! One FMU instance in safe Rust: the state machine of FMI 2.0 co-simulation, time keeping,
//! variable access by value reference and logging. `guard` turns C calls into calls here.

use std::collections::HashMap;

use crate::logger::{escape_percent, Category, LogFilter};
use crate::state::Snapshot;
use crate::{Causality, FmuModel, Notice, Type, Value, Variability, Variable};

/// Where the instance is in the FMI 2.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    /// "slaveInitialized" with no step failed: doStep may be called.
    StepComplete,
    Terminated,
    /// A call returned fmi2Error: only getters, FMU states, reset and free remain.
    Error,
    /// A call returned fmi2Fatal: only free remains.
    Fatal,
}

impl Phase {
    const fn bit(self) -> u8 {
        1 << self as u8
    }

    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
        }
    }

    pub(crate) fn from_u8(v: u8) -> Option<Phase> {
        [Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete, Phase::Terminated, Phase::Error]
            .into_iter()
            .find(|p| *p as u8 == v)
    }
}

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
}

const fn phases(list: &[Phase]) -> u8 {
    let mut mask = 0;
    let mut i = 0;
    while i < list.len() {
        mask |= list[i].bit();
        i += 1;
    }
    mask
}

use Phase::{Error as Err_, Fatal, InitializationMode as Init, Instantiated as Inst, StepComplete as Step, Terminated as Term};

/// The states in which each function may be called (FMI 2.0, section 4.2.4). fmi2Reset
/// after fmi2Error is allowed since FMI 2.0.2; fmi2Terminate after fmi2Error is not.
const ALLOWED: [(Func, &str, u8); 20] = [
    (Func::SetDebugLogging, "fmi2SetDebugLogging", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::SetupExperiment, "fmi2SetupExperiment", phases(&[Inst])),
    (Func::EnterInitializationMode, "fmi2EnterInitializationMode", phases(&[Inst])),
    (Func::ExitInitializationMode, "fmi2ExitInitializationMode", phases(&[Init])),
    (Func::Terminate, "fmi2Terminate", phases(&[Step])),
    (Func::Reset, "fmi2Reset", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::FreeInstance, "fmi2FreeInstance", phases(&[Inst, Init, Step, Term, Err_, Fatal])),
    (Func::GetValues, "fmi2GetXXX", phases(&[Init, Step, Term, Err_])),
    (Func::SetValues, "fmi2SetXXX", phases(&[Inst, Init, Step])),
    (Func::GetFmuState, "fmi2GetFMUstate", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::SetFmuState, "fmi2SetFMUstate", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::FreeFmuState, "fmi2FreeFMUstate", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::SerializeFmuState, "fmi2SerializeFMUstate", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::DeserializeFmuState, "fmi2DeSerializeFMUstate", phases(&[Inst, Init, Step, Term, Err_])),
    (Func::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", phases(&[Init, Step, Term, Err_])),
    (Func::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", phases(&[Inst, Init, Step])),
    (Func::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", phases(&[Step, Term, Err_])),
    (Func::DoStep, "fmi2DoStep", phases(&[Step])),
    (Func::CancelStep, "fmi2CancelStep", 0),
    (Func::GetStatus, "fmi2GetXXXStatus", phases(&[Step, Term])),
];

impl Func {
    fn entry(self) -> &'static (Func, &'static str, u8) {
        ALLOWED.iter().find(|e| e.0 == self).expect("every Func has a row")
    }

    pub fn name(self) -> &'static str {
        self.entry().1
    }

    pub fn allowed_in(self, phase: Phase) -> bool {
        self.entry().2 & phase.bit() != 0
    }
}

/// What a successful call returns; failures are `Err(reason)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
}

/// Receives the instance's log lines; `guard` implements it over the importer's C logger.
pub trait LogSink {
    fn log(&self, instance_name: &str, status: LogStatus, category: Category, message: &str);
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogStatus {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Tolerance for comparing the master's currentCommunicationPoint with the FMU's time:
/// masters accumulate floating-point time, so an exact comparison would fail them.
fn time_tolerance(time: f64) -> f64 {
    1e-9 * time.abs().max(1.0)
}

pub struct Instance<M: FmuModel, S: LogSink> {
    name: String,
    sink: S,
    filter: LogFilter,
    pub(crate) phase: Phase,
    pub(crate) model: M,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// Table index + 1 by value reference, 0 for none: O(1) access on the step path.
    index_by_vr: Box<[u16]>,
    /// The FMU states handed to the master and not yet freed, by address. The instance owns
    /// them: a pointer from the master is looked up here before it is used, so a stale,
    /// foreign or made-up FMUstate is refused without being read, and fmi2FreeInstance frees
    /// the states the master did not ("frees all the allocated memory", FMI 2.0 2.1.5).
    states: HashMap<usize, Box<Snapshot<M>>>,
}

impl<M: FmuModel, S: LogSink> Instance<M, S> {
    pub fn new(name: &str, sink: S, logging_on: bool) -> Self {
        let vars = M::variables();
        let max_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut index_by_vr = vec![0u16; max_vr + 1].into_boxed_slice();
        for (i, v) in vars.iter().enumerate() {
            index_by_vr[v.vr as usize] = (i + 1) as u16;
        }
        Instance {
            name: name.to_owned(),
            sink,
            filter: LogFilter::new(logging_on),
            phase: Phase::Instantiated,
            model: M::new(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            index_by_vr,
            states: HashMap::new(),
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn log(&self, status: LogStatus, category: Category, message: &str) {
        if self.filter.passes(category) {
            self.sink.log(&self.name, status, category, &escape_percent(message));
        }
    }

    /// Checks the state machine before `func` runs.
    pub fn check_allowed(&self, func: Func) -> Result<(), String> {
        if func.allowed_in(self.phase) {
            Ok(())
        } else {
            Err(format!("{} is not allowed in state {}", func.name(), self.phase.name()))
        }
    }

    /// Records a failed call: the instance is in the error state until reset.
    pub fn fail(&mut self, func: Func, reason: &str) {
        self.log(LogStatus::Error, Category::StatusError, &format!("{}: {reason}", func.name()));
        if self.phase != Phase::Fatal {
            self.phase = Phase::Error;
        }
    }

    /// Records a panic caught at the boundary: the instance can only be freed.
    pub fn fail_fatally(&mut self, func: Func, reason: &str) {
        self.phase = Phase::Fatal;
        self.log(LogStatus::Fatal, Category::StatusFatal, &format!("{}: internal error: {reason}", func.name()));
    }

    pub fn trace(&self, what: impl FnOnce() -> String) {
        if self.filter.passes(Category::All) {
            self.log(LogStatus::Ok, Category::All, &what());
        }
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<Status, String> {
        self.filter.set(logging_on, categories).map(|()| Status::Ok)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<Status, String> {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("stopTime = {stop} is before startTime = {start}"));
            }
        }
        self.start_time = start;
        self.time = start;
        // stopTime = +inf is no stop time; kept as such, a state with it serializes and reads back.
        self.stop_time = stop.filter(|s| s.is_finite());
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<Status, String> {
        self.time = self.start_time;
        self.phase = Phase::InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<Status, String> {
        self.model.validate().map_err(|e| format!("the parameters are not physical: {e}"))?;
        self.phase = Phase::StepComplete;
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> Result<Status, String> {
        self.phase = Phase::Terminated;
        Ok(Status::Ok)
    }

    /// Back to the state right after fmi2Instantiate, start values included.
    pub fn reset(&mut self) -> Result<Status, String> {
        self.model = M::new();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.phase = Phase::Instantiated;
        Ok(Status::Ok)
    }

    // Inlined into every fmi2GetXXX and fmi2SetXXX, with the messages formatted out of line.
    #[inline]
    fn variable(&self, vr: u32) -> Result<&'static Variable<M::Key>, String> {
        match self.index_by_vr.get(vr as usize) {
            Some(&i) if i > 0 => Ok(&M::variables()[i as usize - 1]),
            _ => Err(unknown_vr(vr)),
        }
    }

    #[inline]
    fn typed_variable(&self, vr: u32, want: &Type) -> Result<&'static Variable<M::Key>, String> {
        let v = self.variable(vr)?;
        if std::mem::discriminant(&v.ty) == std::mem::discriminant(want) {
            Ok(v)
        } else {
            Err(wrong_type(vr, v.name, want))
        }
    }

    /// Reads `vrs` into `values` through `unwrap`, which takes the model's value apart.
    pub fn get<T>(&mut self, want: Type, vrs: &[u32], values: &mut [T], unwrap: impl Fn(Value) -> Option<T>) -> Result<Status, String> {
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = self.typed_variable(*vr, &want)?;
            let value = self.model.get(v.key).map_err(|e| format!("{}: {e}", v.name))?;
            *out = unwrap(value).ok_or_else(|| format!("{} has no {} value", v.name, type_name(&want)))?;
        }
        Ok(Status::Ok)
    }

    /// Writes `values` to `vrs`, honouring causality and variability in the current phase.
    pub fn set<T: Copy>(&mut self, want: Type, vrs: &[u32], values: &[T], wrap: impl Fn(T) -> Value) -> Result<Status, String> {
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = self.typed_variable(*vr, &want)?;
            self.check_settable(v)?;
            let tunable_change = self.phase == Phase::StepComplete && v.causality == Causality::Parameter;
            let previous = if tunable_change { Some(self.model.get(v.key)?) } else { None };
            self.model.set(v.key, wrap(*value)).map_err(|e| format!("{}: {e}", v.name))?;
            if let Some(previous) = previous {
                // A tunable parameter changes the running model: refuse, and keep the old
                // value, rather than step with an unphysical vehicle.
                if let Err(e) = self.model.validate() {
                    self.model.set(v.key, previous)?;
                    return Err(format!("{} refused: {e}", v.name));
                }
            }
        }
        Ok(Status::Ok)
    }

    fn check_settable(&self, v: &Variable<M::Key>) -> Result<(), String> {
        let ok = match (v.causality, self.phase) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Phase::Instantiated | Phase::InitializationMode) => true,
            (Causality::Parameter, Phase::StepComplete) => v.variability == Variability::Tunable,
            _ => false,
        };
        if ok {
            Ok(())
        } else if v.is_settable() {
            Err(format!("{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode", v.name))
        } else {
            Err(format!("{} cannot be set: its causality is {:?}", v.name, v.causality))
        }
    }

    pub fn do_step(&mut self, current: f64, h: f64) -> Result<Status, String> {
        // Positive and finite, written as h <= MAX: LLVM turns `h > 0.0 && h.is_finite()` into
        // a floating-point class test that x86-64 expands to some twenty integer instructions.
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(format!("communicationStepSize = {h} must be positive and finite"));
        }
        let tol = time_tolerance(self.time);
        let offset = (current - self.time).abs();
        if offset.is_nan() || offset > tol {
            return Err(format!(
                "currentCommunicationPoint = {current} is not the FMU's time {} (a master must start each step where the last one ended)",
                self.time
            ));
        }
        if !(current + h).is_finite() {
            return Err(format!("the step from {current} by {h} would end at a time that is not a finite number"));
        }
        if let Some(stop) = self.stop_time {
            if current + h > stop + time_tolerance(stop) {
                return Err(format!("the step from {current} by {h} passes the stopTime {stop} set in fmi2SetupExperiment"));
            }
        }
        let (model, sink, filter, name) = (&mut self.model, &self.sink, &self.filter, &self.name);
        let mut notify = |n: Notice| {
            let (status, category, text) = match n {
                Notice::Warning(t) => (LogStatus::Warning, Category::StatusWarning, t),
                Notice::Event(t) => (LogStatus::Ok, Category::Events, t),
            };
            if filter.passes(category) {
                sink.log(name, status, category, &escape_percent(&text));
            }
        };
        model.do_step(current, h, &mut notify)?;
        self.time = current + h;
        Ok(Status::Ok)
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot::new(self.phase, self.time, self.start_time, self.stop_time, self.model.clone())
    }

    /// Keeps `s` as a new FMU state; its address is the FMUstate the master gets.
    pub fn keep_state(&mut self, s: Snapshot<M>) -> usize {
        let boxed = Box::new(s);
        let address = &*boxed as *const Snapshot<M> as usize;
        self.states.insert(address, boxed);
        address
    }

    /// The live FMU state of this instance at `address`.
    pub fn state_mut(&mut self, address: usize) -> Result<&mut Snapshot<M>, String> {
        if address == 0 {
            return Err("FMUstate is NULL".into());
        }
        self.states.get_mut(&address).map(|b| &mut **b).ok_or_else(|| {
            format!("FMUstate {address:#x} is not a live state of this instance (freed already, or from another instance?)")
        })
    }

    /// Frees the FMU state at `address`.
    pub fn free_state(&mut self, address: usize) -> Result<(), String> {
        self.state_mut(address)?;
        self.states.remove(&address);
        Ok(())
    }

    /// Puts the instance back to the FMU state at `address`.
    pub fn restore_state(&mut self, address: usize) -> Result<Status, String> {
        let s = self.state_mut(address)?.clone();
        self.restore(&s)
    }

    pub fn restore(&mut self, s: &Snapshot<M>) -> Result<Status, String> {
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.model = s.model.clone();
        Ok(Status::Ok)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) is the one status this FMU reports.
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }
}

#[cold]
fn unknown_vr(vr: u32) -> String {
    format!("unknown value reference {vr}")
}

#[cold]
fn wrong_type(vr: u32, name: &str, want: &Type) -> String {
    format!("value reference {vr} is {name}, not a {}", type_name(want))
}

fn type_name(t: &Type) -> &'static str {
    match t {
        Type::Real { .. } => "Real",
        Type::Boolean => "Boolean",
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
        for phase in [Inst, Init, Step, Term, Err_, Fatal] {
            assert!(!Func::CancelStep.allowed_in(phase), "no asynchronous steps, nothing to cancel");
        }
    }

    #[test]
    fn every_func_has_exactly_one_row() {
        for (f, _, _) in ALLOWED.iter() {
            assert_eq!(ALLOWED.iter().filter(|e| e.0 == *f).count(), 1, "{f:?}");
        }
    }
}
