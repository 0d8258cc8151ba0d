//! One FMU instance in safe Rust: the state machines of FMI 2.0 Co-Simulation and Model
//! Exchange, time keeping, variable access by value reference, directional derivatives and
//! logging. `guard` turns C calls into calls here.

use std::collections::HashMap;

use crate::logger::{escape_percent, Category, LogFilter};
use crate::state::Snapshot;
use crate::{Causality, FmuModel, Interface, Notice, Type, Value, Variability, Variable};

/// Where the instance is in the FMI 2.0 state machine of its interface. The discriminants
/// are stored in serialized FMU states: new phases go at the end.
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
    /// Model Exchange: discrete states and tunable parameters may change.
    EventMode,
    /// Model Exchange: the importer's solver integrates the continuous states.
    ContinuousTimeMode,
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
            Phase::EventMode => "EventMode",
            Phase::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }

    pub(crate) fn from_u8(v: u8) -> Option<Phase> {
        [
            Phase::Instantiated,
            Phase::InitializationMode,
            Phase::StepComplete,
            Phase::Terminated,
            Phase::Error,
            Phase::EventMode,
            Phase::ContinuousTimeMode,
        ]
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

const fn phases(list: &[Phase]) -> u8 {
    let mut mask = 0;
    let mut i = 0;
    while i < list.len() {
        mask |= list[i].bit();
        i += 1;
    }
    mask
}

use Phase::{
    ContinuousTimeMode as Cont, Error as Err_, EventMode as Event, Fatal, InitializationMode as Init, Instantiated as Inst,
    StepComplete as Step, Terminated as Term,
};

/// The states in which each function may be called: FMI 2.0 section 4.2.4 for Co-Simulation
/// (Step), section 3.2.3 for Model Exchange (Event, Cont); an instance only ever reaches the
/// phases of its own interface. fmi2Reset after fmi2Error is allowed since FMI 2.0.2;
/// fmi2Terminate after fmi2Error is not. The last column marks the Model Exchange functions.
const ALLOWED: [(Func, &str, u8, bool); 30] = [
    (Func::SetDebugLogging, "fmi2SetDebugLogging", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::SetupExperiment, "fmi2SetupExperiment", phases(&[Inst]), false),
    (Func::EnterInitializationMode, "fmi2EnterInitializationMode", phases(&[Inst]), false),
    (Func::ExitInitializationMode, "fmi2ExitInitializationMode", phases(&[Init]), false),
    (Func::Terminate, "fmi2Terminate", phases(&[Step, Event, Cont]), false),
    (Func::Reset, "fmi2Reset", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::FreeInstance, "fmi2FreeInstance", phases(&[Inst, Init, Step, Event, Cont, Term, Err_, Fatal]), false),
    (Func::GetValues, "fmi2GetXXX", phases(&[Init, Step, Event, Cont, Term, Err_]), false),
    (Func::SetValues, "fmi2SetXXX", phases(&[Inst, Init, Step, Event, Cont]), false),
    (Func::GetFmuState, "fmi2GetFMUstate", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::SetFmuState, "fmi2SetFMUstate", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::FreeFmuState, "fmi2FreeFMUstate", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::SerializeFmuState, "fmi2SerializeFMUstate", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::DeserializeFmuState, "fmi2DeSerializeFMUstate", phases(&[Inst, Init, Step, Event, Cont, Term, Err_]), false),
    (Func::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", phases(&[Init, Step, Event, Cont, Term, Err_]), false),
    (Func::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", phases(&[Inst, Init, Step]), false),
    (Func::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", phases(&[Step, Term, Err_]), false),
    (Func::DoStep, "fmi2DoStep", phases(&[Step]), false),
    (Func::CancelStep, "fmi2CancelStep", 0, false),
    (Func::GetStatus, "fmi2GetXXXStatus", phases(&[Step, Term]), false),
    (Func::EnterEventMode, "fmi2EnterEventMode", phases(&[Event, Cont]), true),
    (Func::NewDiscreteStates, "fmi2NewDiscreteStates", phases(&[Event]), true),
    (Func::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", phases(&[Event]), true),
    (Func::CompletedIntegratorStep, "fmi2CompletedIntegratorStep", phases(&[Cont]), true),
    (Func::SetTime, "fmi2SetTime", phases(&[Event, Cont]), true),
    (Func::SetContinuousStates, "fmi2SetContinuousStates", phases(&[Cont]), true),
    (Func::GetDerivatives, "fmi2GetDerivatives", phases(&[Init, Event, Cont, Term, Err_]), true),
    (Func::GetEventIndicators, "fmi2GetEventIndicators", phases(&[Init, Event, Cont, Term, Err_]), true),
    (Func::GetContinuousStates, "fmi2GetContinuousStates", phases(&[Init, Event, Cont, Term, Err_]), true),
    (Func::GetNominals, "fmi2GetNominalsOfContinuousStates", phases(&[Inst, Init, Event, Cont, Term, Err_]), true),
];

impl Func {
    fn entry(self) -> &'static (Func, &'static str, u8, bool) {
        ALLOWED.iter().find(|e| e.0 == self).expect("every Func has a row")
    }

    pub fn name(self) -> &'static str {
        self.entry().1
    }

    pub fn allowed_in(self, phase: Phase) -> bool {
        self.entry().2 & phase.bit() != 0
    }

    pub fn model_exchange_only(self) -> bool {
        self.entry().3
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

/// What Model Exchange's fmi2NewDiscreteStates reports back.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// Matches any Real variable in `typed_variable`.
pub(crate) const ANY_REAL: Type = Type::Real { unit: "", display_unit: None, min: None };

pub struct Instance<M: FmuModel, S: LogSink> {
    name: String,
    interface: Interface,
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
    pub fn new(name: &str, interface: Interface, sink: S, logging_on: bool) -> Self {
        let vars = M::variables();
        let max_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut index_by_vr = vec![0u16; max_vr + 1].into_boxed_slice();
        for (i, v) in vars.iter().enumerate() {
            index_by_vr[v.vr as usize] = (i + 1) as u16;
        }
        Instance {
            name: name.to_owned(),
            interface,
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

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Checks the state machine before `func` runs.
    pub fn check_allowed(&self, func: Func) -> Result<(), String> {
        if func.model_exchange_only() && self.interface != Interface::ModelExchange {
            Err(format!("{} is a Model Exchange function; this instance is a Co-Simulation slave", func.name()))
        } else if func.allowed_in(self.phase) {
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
        self.model.set_start_time(start);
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
        self.phase = match self.interface {
            Interface::CoSimulation => Phase::StepComplete,
            Interface::ModelExchange => Phase::EventMode,
        };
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
            let tunable_change =
                matches!(self.phase, Phase::StepComplete | Phase::EventMode) && v.causality == Causality::Parameter;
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
            (Causality::Parameter, Phase::StepComplete | Phase::EventMode) => v.variability == Variability::Tunable,
            _ => false,
        };
        if ok {
            Ok(())
        } else if v.variability == Variability::Tunable && self.phase == Phase::ContinuousTimeMode {
            Err(format!("{} is a tunable parameter: it can change in Event Mode, not in Continuous-Time Mode", v.name))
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
        model.do_step(current, h, &mut |n| deliver(sink, filter, name, n))?;
        self.time = current + h;
        Ok(Status::Ok)
    }

    pub fn set_time(&mut self, t: f64) -> Result<Status, String> {
        if !t.is_finite() {
            return Err(format!("time = {t} is not finite"));
        }
        self.time = t;
        Ok(Status::Ok)
    }

    pub fn enter_event_mode(&mut self) -> Result<Status, String> {
        self.phase = Phase::EventMode;
        Ok(Status::Ok)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Result<Status, String> {
        self.phase = Phase::ContinuousTimeMode;
        Ok(Status::Ok)
    }

    /// One event iteration: the model has no state events and no time events, and its
    /// discrete outputs settle in one update.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, String> {
        let (model, sink, filter, name) = (&mut self.model, &self.sink, &self.filter, &self.name);
        model.update_discrete(self.time, &mut |n| deliver(sink, filter, name, n));
        Ok(EventInfo::default())
    }

    /// Whether the importer must enter Event Mode: a step event when a discrete output
    /// (a validity flag) would change.
    pub fn completed_integrator_step(&mut self) -> Result<bool, String> {
        Ok(self.model.discrete_update_pending(self.time))
    }

    fn check_state_count(n: usize) -> Result<(), String> {
        if n == M::STATES.len() {
            Ok(())
        } else {
            Err(format!("nx = {n}, but the model has {} continuous states", M::STATES.len()))
        }
    }

    pub fn continuous_states(&self, x: &mut [f64]) -> Result<Status, String> {
        Self::check_state_count(x.len())?;
        self.model.continuous_states(x);
        Ok(Status::Ok)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<Status, String> {
        Self::check_state_count(x.len())?;
        if let Some((i, xi)) = x.iter().enumerate().find(|(_, xi)| !xi.is_finite()) {
            return Err(format!("{} = {xi} is not finite; the states keep their values", M::STATES[i].0));
        }
        self.model.set_continuous_states(x).map(|()| Status::Ok)
    }

    pub fn derivatives(&mut self, dx: &mut [f64]) -> Result<Status, String> {
        Self::check_state_count(dx.len())?;
        self.model.derivatives(dx)?;
        if let Some((i, d)) = dx.iter().enumerate().find(|(_, d)| !d.is_finite()) {
            return Err(format!("{} = {d}: the derivatives have no finite value at this state and these inputs", M::STATES[i].1));
        }
        Ok(Status::Ok)
    }

    pub fn nominals(&self, nominal: &mut [f64]) -> Result<Status, String> {
        Self::check_state_count(nominal.len())?;
        self.model.nominals(nominal);
        Ok(Status::Ok)
    }

    /// The model has no event indicators (numberOfEventIndicators = 0).
    pub fn event_indicators(&self, indicators: &mut [f64]) -> Result<Status, String> {
        if indicators.is_empty() {
            Ok(Status::Ok)
        } else {
            Err(format!("ni = {}, but the model has no event indicators", indicators.len()))
        }
    }

    fn is_state(name: &str) -> bool {
        M::STATES.iter().any(|s| s.0 == name)
    }

    fn is_derivative(name: &str) -> bool {
        M::STATES.iter().any(|s| s.1 == name)
    }

    /// dvUnknown = J dvKnown, with J the partial derivatives of the unknowns (Real outputs and
    /// state derivatives) in the knowns (Real inputs, and the continuous states in Model
    /// Exchange) at the current point (FMI 2.0 section 2.1.9).
    pub fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> Result<Status, String> {
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
            return Err("providesDirectionalDerivative is false for this FMU".into());
        }
        let mut keys = Vec::with_capacity(knowns.len());
        for (vr, s) in knowns.iter().zip(seed) {
            let v = self.typed_variable(*vr, &ANY_REAL)?;
            let known = v.causality == Causality::Input || (self.interface == Interface::ModelExchange && Self::is_state(v.name));
            if !known {
                return Err(format!(
                    "{} is not a known: knowns are the inputs{}",
                    v.name,
                    if self.interface == Interface::ModelExchange { " and the continuous states" } else { "" }
                ));
            }
            if !s.is_finite() {
                return Err(format!("the seed of {} is {s}, not a finite number", v.name));
            }
            keys.push(v.key);
        }
        for (vr, o) in unknowns.iter().zip(out.iter_mut()) {
            let v = self.typed_variable(*vr, &ANY_REAL)?;
            if !(v.causality == Causality::Output || Self::is_derivative(v.name)) {
                return Err(format!("{} is not an unknown: unknowns are the outputs and the state derivatives", v.name));
            }
            let d = self.model.directional_derivative(v.key, &keys, seed).map_err(|e| format!("{}: {e}", v.name))?;
            if !d.is_finite() {
                return Err(format!("the derivative of {} is {d}: it has no finite value at this point", v.name));
            }
            *o = d;
        }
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
        let of_other_interface = match self.interface {
            Interface::CoSimulation => matches!(s.phase, Phase::EventMode | Phase::ContinuousTimeMode),
            Interface::ModelExchange => s.phase == Phase::StepComplete,
        };
        if of_other_interface {
            return Err(format!("the FMU state is in {}, a state of the other FMI interface", s.phase.name()));
        }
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

/// Gives a model's notice to the importer's logger, if its category is on.
fn deliver<S: LogSink>(sink: &S, filter: &LogFilter, name: &str, n: Notice) {
    let (status, category, text) = match n {
        Notice::Warning(t) => (LogStatus::Warning, Category::StatusWarning, t),
        Notice::Event(t) => (LogStatus::Ok, Category::Events, t),
    };
    if filter.passes(category) {
        sink.log(name, status, category, &escape_percent(&text));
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
        for (f, _, _, _) in ALLOWED.iter() {
            assert_eq!(ALLOWED.iter().filter(|e| e.0 == *f).count(), 1, "{f:?}");
        }
    }
}
