//! One FMU instance in safe Rust: the state machines of FMI 2.0 Co-Simulation and Model
//! Exchange, time keeping, variable access by value reference, directional derivatives,
//! FMU snapshots and logging. `guard` turns C calls into calls here.
#![forbid(unsafe_code)]

use std::collections::HashMap;
use std::ffi::CString;
use std::path::PathBuf;

use crate::core::error::{FmuError, FmuResult, Severity};
use crate::core::logger::{escape_percent, Category, LogFilter};
use crate::core::model::{FmuModel, Interface, Notice};
use crate::core::phase::{Call, Phase, Version};
use crate::core::snapshot::Snapshot;
use crate::core::table::{check_range, Carrier, Causality, Value, Variability, Variable, Wire};
use crate::core::time::time_tolerance;

/// Receives the instance's log lines; `guard` implements it over the importer's C logger.
pub trait LogSink {
    /// Whether the message is a printf format (FMI 2.0's variadic logger), in which a
    /// literal '%' must be doubled; FMI 3.0's logger takes the message as it is.
    const PRINTF_FORMAT: bool = true;
    /// Whether the model's warnings (leaving its range of validity) go out as information.
    /// FMI 3.0 (section 2.3.1): a log line's status must not exceed the status of the call
    /// that logs it, and these come during calls that return OK; their category
    /// (logStatusWarning) still says what they are. FMI 2.0 has no such rule.
    const NOTICES_AS_INFORMATION: bool = false;
    fn log(&self, instance_name: &str, status: LogStatus, category: Category, message: &str);
    /// An internal step of the model ended at `time` (FMI 3.0's intermediate update); only
    /// the 3.0 sink has someone to tell.
    fn intermediate_update(&self, _time: f64) {}
}

/// The status of a log line; its order is that of each version's status constants, which
/// the C sides index by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogStatus {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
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

/// Combines the outcome of one element of an array call with the earlier ones: a warning
/// does not stop the call, and the call reports the first one.
fn keep_warning(first: &mut Option<FmuError>, outcome: FmuResult) -> FmuResult {
    match outcome {
        Err(e) if e.severity == Severity::Warning => {
            first.get_or_insert(e);
            Ok(())
        }
        other => other,
    }
}

fn warning_or_ok(first: Option<FmuError>) -> FmuResult {
    first.map_or(Ok(()), Err)
}

pub struct Instance<M: FmuModel, S: LogSink> {
    name: String,
    guid: &'static str,
    interface: Interface,
    sink: S,
    filter: LogFilter,
    pub(crate) phase: Phase,
    pub(crate) model: M,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// The FMU's resources folder, if the importer gave a usable location.
    resources: Option<PathBuf>,
    /// Table index + 1 by value reference, 0 for none: O(1) access on the step path.
    index_by_vr: Box<[u16]>,
    /// The FMU snapshots handed to the master and not yet freed, by address. The instance
    /// owns them: a pointer from the master is looked up here before it is used, so a stale,
    /// foreign or made-up FMUstate is refused without being read, and fmi2FreeInstance frees
    /// the snapshots the master did not ("frees all the allocated memory", FMI 2.0 2.1.5).
    snapshots: HashMap<usize, Box<Snapshot<M>>>,
    /// The strings of the last fmi2GetString, which the master may read until the next call.
    strings: Vec<CString>,
    /// The keys of the last fmi2GetDirectionalDerivative's knowns, kept so that a solver's
    /// Jacobian calls do not allocate once the buffer has grown.
    known_keys: Vec<M::Key>,
}

impl<M: FmuModel, S: LogSink> Instance<M, S> {
    /// A new instance of the build whose GUID is `guid` (the front end checked the
    /// importer's against it), which its serialized snapshots carry.
    pub fn new(
        name: &str,
        guid: &'static str,
        interface: Interface,
        sink: S,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Self {
        let vars = M::table().variables;
        let max_vr = vars.iter().map(|v| v.vr).max().unwrap_or(0) as usize;
        let mut index_by_vr = vec![0u16; max_vr + 1].into_boxed_slice();
        for (i, v) in vars.iter().enumerate() {
            index_by_vr[v.vr as usize] = (i + 1) as u16;
        }
        let mut instance = Instance {
            name: name.to_owned(),
            guid,
            interface,
            sink,
            filter: LogFilter::new(logging_on),
            phase: Phase::Instantiated,
            model: M::new(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            resources,
            index_by_vr,
            snapshots: HashMap::new(),
            strings: Vec::new(),
            known_keys: Vec::new(),
        };
        instance.give_resources();
        instance
    }

    fn give_resources(&mut self) {
        if let Some(dir) = &self.resources {
            self.model.set_resources(dir);
        }
    }

    pub fn guid(&self) -> &'static str {
        self.guid
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn log(&self, status: LogStatus, category: Category, message: &str) {
        if self.filter.passes(category) {
            self.sink.log(&self.name, status, category, &formatted::<S>(message));
        }
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Checks the state machine before `call` runs.
    pub fn check_allowed<V: Version>(&self, call: Call) -> FmuResult {
        if let Some(why) = V::interface_mismatch(call, self.interface) {
            Err(why.into())
        } else if V::allowed_in(call, self.phase) {
            Ok(())
        } else {
            Err(format!("{} is not allowed in state {}", V::name(call), V::phase_name(self.phase)).into())
        }
    }

    /// Reports a call that did not fully succeed, and moves to the phase its severity
    /// demands: the one place where a severity becomes a log line and a phase.
    pub fn report<V: Version>(&mut self, call: Call, problem: &FmuError) {
        let (status, category) = match problem.severity {
            Severity::Warning => (LogStatus::Warning, Category::StatusWarning),
            Severity::Discard => (LogStatus::Discard, Category::StatusDiscard),
            Severity::Error => (LogStatus::Error, Category::StatusError),
            Severity::Fatal => (LogStatus::Fatal, Category::StatusFatal),
        };
        self.log(status, category, &format!("{}: {}", V::name(call), problem.message));
        match problem.severity {
            Severity::Warning | Severity::Discard => {}
            Severity::Error if self.phase != Phase::Fatal => self.phase = Phase::Error,
            Severity::Error => {}
            Severity::Fatal => self.phase = Phase::Fatal,
        }
    }

    /// Records a panic caught at the boundary: the instance can only be freed.
    pub fn fail_fatally<V: Version>(&mut self, call: Call, reason: &str) {
        self.report::<V>(call, &FmuError::fatal(format!("internal error: {reason}")));
    }

    pub fn trace(&self, what: impl FnOnce() -> String) {
        if self.filter.passes(Category::All) {
            self.log(LogStatus::Ok, Category::All, &what());
        }
    }

    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> FmuResult {
        self.filter.set(logging_on, categories).map_err(FmuError::error)
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> FmuResult {
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not finite").into());
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("stopTime = {stop} is before startTime = {start}").into());
            }
        }
        // Only what no solver could use is refused (an infinite tolerance asks for no error
        // control at all); a model clamps a tolerance it finds too loose or too tight for its
        // own integrator, with a warning.
        if let Some(tol) = tolerance.filter(|t| !(*t > 0.0 && *t <= f64::MAX)) {
            return Err(format!("tolerance = {tol} is not a positive finite relative tolerance").into());
        }
        let outcome = self.model.setup_experiment(start, tolerance);
        if outcome.as_ref().is_err_and(|e| e.severity != Severity::Warning) {
            return outcome;
        }
        self.start_time = start;
        self.time = start;
        // stopTime = +inf is no stop time; kept as such, a snapshot with it serializes and reads back.
        self.stop_time = stop.filter(|s| s.is_finite());
        outcome
    }

    pub fn enter_initialization_mode(&mut self) -> FmuResult {
        self.time = self.start_time;
        self.phase = Phase::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> FmuResult {
        self.model.validate().map_err(|e| e.after("the parameters are not physical: "))?;
        self.model.initialize()?;
        self.phase = match self.interface {
            Interface::CoSimulation => Phase::StepComplete,
            Interface::ModelExchange => Phase::EventMode,
        };
        Ok(())
    }

    pub fn terminate(&mut self) -> FmuResult {
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Back to the state right after fmi2Instantiate, start values included.
    pub fn reset(&mut self) -> FmuResult {
        self.model = M::new();
        self.give_resources();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.phase = Phase::Instantiated;
        Ok(())
    }

    // Inlined into every fmi2GetXXX and fmi2SetXXX, with the messages formatted out of line.
    #[inline]
    fn variable(&self, vr: u32, want: impl Wire) -> FmuResult<&'static Variable<M::Key>> {
        let v = match self.index_by_vr.get(vr as usize) {
            Some(&i) if i > 0 => &M::table().variables[i as usize - 1],
            _ => return Err(unknown_vr(vr)),
        };
        if want.carries(&v.ty) {
            Ok(v)
        } else {
            Err(wrong_type(vr, v.name, want))
        }
    }

    /// Reads `vrs` into `values` through `unwrap`, which takes the model's value apart.
    pub fn get<T>(
        &mut self,
        want: impl Wire,
        vrs: &[u32],
        values: &mut [T],
        unwrap: impl Fn(Value) -> Option<T>,
    ) -> FmuResult {
        let mut warning = None;
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            let v = self.variable(*vr, want)?;
            let value = match self.model.get(v.key) {
                Ok(value) => value,
                Err(e) => {
                    keep_warning(&mut warning, Err(e.of(v.name)))?;
                    continue;
                }
            };
            *out = unwrap(value).ok_or_else(|| format!("{} has no {} value", v.name, want.name()))?;
        }
        warning_or_ok(warning)
    }

    /// fmi2GetString: the strings stay owned by the instance until the next call.
    pub fn get_strings(&mut self, vrs: &[u32]) -> FmuResult<&[CString]> {
        let mut strings = Vec::with_capacity(vrs.len());
        for vr in vrs {
            let v = self.variable(*vr, Carrier::String)?;
            match self.model.get(v.key).map_err(|e| e.of(v.name))? {
                Value::String(s) => {
                    strings.push(CString::new(s.replace('\0', "\\0")).expect("NUL bytes were replaced"))
                }
                _ => return Err(format!("{} has no String value", v.name).into()),
            }
        }
        self.strings = strings;
        Ok(&self.strings)
    }

    /// Writes `values` to `vrs`, honouring causality and variability in the current phase.
    pub fn set<T: Copy>(
        &mut self,
        want: impl Wire,
        vrs: &[u32],
        values: &[T],
        wrap: impl Fn(T) -> FmuResult<Value>,
    ) -> FmuResult {
        let mut warning = None;
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = self.variable(*vr, want)?;
            let value = wrap(*value).map_err(|e| e.of(v.name))?;
            keep_warning(&mut warning, self.set_one(v, value))?;
        }
        warning_or_ok(warning)
    }

    fn set_one(&mut self, v: &'static Variable<M::Key>, value: Value) -> FmuResult {
        self.check_settable(v)?;
        check_range(v, &value)?;
        let tunable_change =
            matches!(self.phase, Phase::StepComplete | Phase::EventMode) && v.causality == Causality::Parameter;
        let previous = if tunable_change { Some(self.model.get(v.key)?) } else { None };
        let outcome = self.model.set(v.key, value).map_err(|e| e.of(v.name));
        if let Some(previous) = previous {
            // A tunable parameter changes the running model: refuse, and keep the old
            // value, rather than step with an unphysical vehicle.
            if let Err(e) = self.model.validate() {
                self.model.set(v.key, previous)?;
                return Err(e.after(&format!("{} refused: ", v.name)));
            }
        }
        outcome
    }

    fn check_settable(&self, v: &Variable<M::Key>) -> FmuResult {
        let ok = match (v.causality, self.phase) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Phase::Instantiated | Phase::InitializationMode) => true,
            (Causality::Parameter, Phase::StepComplete | Phase::EventMode) => v.variability == Variability::Tunable,
            _ => false,
        };
        if ok {
            Ok(())
        } else if v.variability == Variability::Tunable && self.phase == Phase::ContinuousTimeMode {
            Err(format!("{} is a tunable parameter: it can change in Event Mode, not in Continuous-Time Mode", v.name)
                .into())
        } else if v.is_settable() {
            Err(format!("{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode", v.name).into())
        } else {
            Err(format!("{} cannot be set: its causality is {:?}", v.name, v.causality).into())
        }
    }

    pub fn do_step(&mut self, current: f64, h: f64) -> FmuResult {
        // Positive and finite, written as h <= MAX: LLVM turns `h > 0.0 && h.is_finite()` into
        // a floating-point class test that x86-64 expands to some twenty integer instructions.
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(format!("communicationStepSize = {h} must be positive and finite").into());
        }
        let tol = time_tolerance(self.time);
        let offset = (current - self.time).abs();
        if offset.is_nan() || offset > tol {
            return Err(format!(
                "currentCommunicationPoint = {current} is not the FMU's time {} (a master must start each step where the last one ended)",
                self.time
            )
            .into());
        }
        if !(current + h).is_finite() {
            return Err(
                format!("the step from {current} by {h} would end at a time that is not a finite number").into()
            );
        }
        if let Some(stop) = self.stop_time {
            if current + h > stop + time_tolerance(stop) {
                return Err(format!(
                    "the step from {current} by {h} passes the stopTime {stop} set in fmi2SetupExperiment"
                )
                .into());
            }
        }
        let (model, sink, filter, name) = (&mut self.model, &self.sink, &self.filter, &self.name);
        let outcome = model.do_step(current, h, &mut |n| deliver(sink, filter, name, n));
        match &outcome {
            Ok(()) => self.time = current + h,
            Err(e) if e.severity == Severity::Warning => self.time = current + h,
            Err(e) if e.severity == Severity::Discard => self.phase = Phase::StepFailed,
            Err(_) => {}
        }
        outcome
    }

    pub fn set_time(&mut self, t: f64) -> FmuResult {
        if !t.is_finite() {
            return Err(format!("time = {t} is not finite").into());
        }
        self.time = t;
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> FmuResult {
        self.phase = Phase::EventMode;
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> FmuResult {
        self.phase = Phase::ContinuousTimeMode;
        Ok(())
    }

    /// One event iteration: the models of this layer have no time events, and their
    /// discrete outputs settle in one update.
    pub fn new_discrete_states(&mut self) -> FmuResult<EventInfo> {
        let (model, sink, filter, name) = (&mut self.model, &self.sink, &self.filter, &self.name);
        model.update_discrete(self.time, &mut |n| deliver(sink, filter, name, n));
        Ok(EventInfo::default())
    }

    /// Whether the importer must enter Event Mode: a step event when a discrete output
    /// (a validity flag) would change.
    pub fn completed_integrator_step(&mut self) -> FmuResult<bool> {
        self.model.integrator_step_completed(self.time);
        Ok(self.model.discrete_update_pending(self.time))
    }

    fn check_length(n: usize, expected: usize, what: &str) -> FmuResult {
        if n == expected {
            Ok(())
        } else {
            Err(format!("{what} = {n}, but the model has {expected}").into())
        }
    }

    fn state_count() -> usize {
        M::table().states.len()
    }

    pub fn continuous_states(&self, x: &mut [f64]) -> FmuResult {
        Self::check_length(x.len(), Self::state_count(), "nx")?;
        self.model.continuous_states(x);
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmuResult {
        Self::check_length(x.len(), Self::state_count(), "nx")?;
        if let Some((i, xi)) = x.iter().enumerate().find(|(_, xi)| !xi.is_finite()) {
            return Err(
                format!("{} = {xi} is not finite; the states keep their values", M::table().states[i].state).into()
            );
        }
        self.model.set_continuous_states(x)
    }

    pub fn derivatives(&mut self, dx: &mut [f64]) -> FmuResult {
        Self::check_length(dx.len(), Self::state_count(), "nx")?;
        self.model.derivatives(dx)?;
        if let Some((i, d)) = dx.iter().enumerate().find(|(_, d)| !d.is_finite()) {
            return Err(format!(
                "{} = {d}: the derivatives have no finite value at this state and these inputs",
                M::table().states[i].derivative
            )
            .into());
        }
        Ok(())
    }

    pub fn nominals(&self, nominal: &mut [f64]) -> FmuResult {
        Self::check_length(nominal.len(), Self::state_count(), "nx")?;
        self.model.nominals(nominal);
        Ok(())
    }

    pub fn event_indicators(&mut self, indicators: &mut [f64]) -> FmuResult {
        Self::check_length(indicators.len(), M::EVENT_INDICATORS, "ni")?;
        self.model.event_indicators(indicators)?;
        if let Some((i, z)) = indicators.iter().enumerate().find(|(_, z)| !z.is_finite()) {
            return Err(format!("event indicator {i} = {z} is not finite at this state and these inputs").into());
        }
        Ok(())
    }

    /// dvUnknown = J dvKnown, with J the partial derivatives of the unknowns (Real outputs and
    /// state derivatives) in the knowns (Real inputs, and the continuous states in Model
    /// Exchange) at the current point (FMI 2.0 section 2.1.9).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmuResult {
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
            return Err("providesDirectionalDerivative is false for this FMU".into());
        }
        let mut keys = std::mem::take(&mut self.known_keys);
        keys.clear();
        let result = self.directional_derivative_with(&mut keys, unknowns, knowns, seed, out);
        self.known_keys = keys;
        result
    }

    /// sensitivity = J^T seed, with J as in `directional_derivative` (FMI 3.0
    /// fmi3GetAdjointDerivative): each column of J is one exact directional derivative with a
    /// unit seed, so the adjoint is exact too and agrees with the directional derivatives.
    pub fn adjoint_derivative(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) -> FmuResult {
        if let Some((i, s)) = seed.iter().enumerate().find(|(_, s)| !s.is_finite()) {
            return Err(format!("the seed of unknown {} is {s}, not a finite number", unknowns[i]).into());
        }
        let mut unit = vec![0.0; knowns.len()];
        let mut column = vec![0.0; unknowns.len()];
        for (j, o) in out.iter_mut().enumerate() {
            unit.fill(0.0);
            unit[j] = 1.0;
            self.directional_derivative(unknowns, knowns, &unit, &mut column)?;
            *o = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        Ok(())
    }

    fn directional_derivative_with(
        &mut self,
        keys: &mut Vec<M::Key>,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmuResult {
        let table = M::table();
        for (vr, s) in knowns.iter().zip(seed) {
            let v = self.variable(*vr, Carrier::Real)?;
            let known = v.causality == Causality::Input
                || (self.interface == Interface::ModelExchange && table.is_state(v.name));
            if !known {
                return Err(format!(
                    "{} is not a known: knowns are the inputs{}",
                    v.name,
                    if self.interface == Interface::ModelExchange { " and the continuous states" } else { "" }
                )
                .into());
            }
            if !s.is_finite() {
                return Err(format!("the seed of {} is {s}, not a finite number", v.name).into());
            }
            keys.push(v.key);
        }
        for (vr, o) in unknowns.iter().zip(out.iter_mut()) {
            let v = self.variable(*vr, Carrier::Real)?;
            if !(v.causality == Causality::Output || table.is_derivative(v.name)) {
                return Err(format!(
                    "{} is not an unknown: unknowns are the outputs and the state derivatives",
                    v.name
                )
                .into());
            }
            let d = self.model.directional_derivative(v.key, keys, seed).map_err(|e| e.of(v.name))?;
            if !d.is_finite() {
                return Err(format!("the derivative of {} is {d}: it has no finite value at this point", v.name).into());
            }
            *o = d;
        }
        Ok(())
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot::new(self.phase, self.time, self.start_time, self.stop_time, self.model.clone())
    }

    /// Keeps `s` as a new FMU snapshot; its address is the FMUstate the master gets.
    pub fn keep_snapshot(&mut self, s: Snapshot<M>) -> usize {
        let boxed = Box::new(s);
        let address = &*boxed as *const Snapshot<M> as usize;
        self.snapshots.insert(address, boxed);
        address
    }

    /// The live FMU snapshot of this instance at `address`.
    pub fn snapshot_mut(&mut self, address: usize) -> FmuResult<&mut Snapshot<M>> {
        if address == 0 {
            return Err("FMUstate is NULL".into());
        }
        self.snapshots.get_mut(&address).map(|b| &mut **b).ok_or_else(|| {
            format!(
                "FMUstate {address:#x} is not a live state of this instance (freed already, or from another instance?)"
            )
            .into()
        })
    }

    /// Frees the FMU snapshot at `address`.
    pub fn free_snapshot(&mut self, address: usize) -> FmuResult {
        self.snapshot_mut(address)?;
        self.snapshots.remove(&address);
        Ok(())
    }

    /// Puts the instance back to the FMU snapshot at `address`.
    pub fn restore_snapshot_at(&mut self, address: usize) -> FmuResult {
        let s = self.snapshot_mut(address)?.clone();
        self.restore(&s)
    }

    pub fn restore(&mut self, s: &Snapshot<M>) -> FmuResult {
        let of_other_interface = match self.interface {
            Interface::CoSimulation => matches!(s.phase, Phase::EventMode | Phase::ContinuousTimeMode),
            Interface::ModelExchange => matches!(s.phase, Phase::StepComplete | Phase::StepFailed),
        };
        if of_other_interface {
            return Err(format!("the FMU state is in {}, a state of the other FMI interface", s.phase.name()).into());
        }
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.model = s.model.clone();
        self.give_resources();
        Ok(())
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime): after a discarded step, where it began.
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }
}

/// Gives a model's notice to the importer's logger, if its category is on.
fn deliver<S: LogSink>(sink: &S, filter: &LogFilter, name: &str, n: Notice) {
    let (status, category, text) = match n {
        Notice::Warning(t) if S::NOTICES_AS_INFORMATION => (LogStatus::Ok, Category::StatusWarning, t),
        Notice::Warning(t) => (LogStatus::Warning, Category::StatusWarning, t),
        Notice::Event(t) => (LogStatus::Ok, Category::Events, t),
        Notice::InternalStep(time) => return sink.intermediate_update(time),
    };
    if filter.passes(category) {
        sink.log(name, status, category, &formatted::<S>(&text));
    }
}

/// The message as the sink's logger reads it.
fn formatted<S: LogSink>(message: &str) -> std::borrow::Cow<'_, str> {
    if S::PRINTF_FORMAT {
        escape_percent(message).into()
    } else {
        message.into()
    }
}

#[cold]
fn unknown_vr(vr: u32) -> FmuError {
    FmuError::error(format!("unknown value reference {vr}"))
}

#[cold]
fn wrong_type(vr: u32, name: &str, want: impl Wire) -> FmuError {
    FmuError::error(format!("value reference {vr} is {name}, not a {}", want.name()))
}
