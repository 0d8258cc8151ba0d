//! The FMI 3.0 side of the one place where C meets Rust. The panic catch, the state-machine
//! check, the log line of a failure, the pointer checks and the FMU-state code are the 2.0
//! guard's (`guard::run` and its helpers); here are only what 3.0 does differently: its
//! logger, its instantiate functions, its status type, its value types (an Enumeration
//! travels as an Int64) and the array lengths every 3.0 array call carries.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi_sys::fmi3::*;

use super::description::{event_indicator_vrs, time_vr};
use super::phase::Func3;
use crate::core::error::{FmuResult, Severity};
use crate::core::instance::{Instance, LogSink, LogStatus};
use crate::core::logger::Category;
use crate::core::model::output_derivative_order;
use crate::core::model::{FmuModel, Interface};
use crate::core::phase::Phase;
use crate::core::table::{Type, Value, Wire};
use crate::ffi::{c_text, fmu_state, out, run, slice, slice_mut, state_vector, text, StateVector};

/// The importer's logger, its intermediate-update callback (Co-Simulation, if it gave one)
/// and their environment, kept from instantiation.
pub struct CLogger3 {
    env: fmi3InstanceEnvironment,
    callback: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    intermediate_update: fmi3IntermediateUpdateCallback,
}

fn status_of(severity: Severity) -> fmi3Status {
    match severity {
        Severity::Warning => fmi3Status_fmi3Warning,
        Severity::Discard => fmi3Status_fmi3Discard,
        Severity::Error => fmi3Status_fmi3Error,
        Severity::Fatal => fmi3Status_fmi3Fatal,
    }
}

impl LogSink for CLogger3 {
    // fmi3LogMessageCallback takes the message as it is, not as a printf format.
    const PRINTF_FORMAT: bool = false;
    const NOTICES_AS_INFORMATION: bool = true;

    fn log(&self, _instance_name: &str, status: LogStatus, category: Category, message: &str) {
        let (cat, msg) = (c_text(category.name()), c_text(message));
        let status = match status {
            LogStatus::Ok => fmi3Status_fmi3OK,
            LogStatus::Warning => fmi3Status_fmi3Warning,
            LogStatus::Discard => fmi3Status_fmi3Discard,
            LogStatus::Error => fmi3Status_fmi3Error,
            LogStatus::Fatal => fmi3Status_fmi3Fatal,
        };
        // SAFETY: the importer gave us this callback for exactly this use; the strings live
        // until it returns.
        unsafe { (self.callback)(self.env, status, cat.as_ptr(), msg.as_ptr()) }
    }

    /// FMI 3.0 section 4.2.1 (Intermediate Update Mode), at the end of an accepted internal
    /// step: this FMU has no intermediate variables (it refuses requiredIntermediateVariables)
    /// and no early return, so the importer may neither get nor set, and its answer to
    /// earlyReturnRequested is not read.
    fn intermediate_update(&self, time: f64) {
        let Some(update) = self.intermediate_update else { return };
        let (mut early_return_requested, mut early_return_time) = (false, time);
        // SAFETY: the importer gave us this callback for exactly this use; the two outputs
        // live until it returns.
        unsafe {
            update(self.env, time, false, false, true, false, &mut early_return_requested, &mut early_return_time)
        }
    }
}

pub type CInstance3<M> = Instance<M, CLogger3>;

/// The 3.0 functions that carry values, by the types they accept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire3 {
    Float64,
    Int32,
    /// The Enumerations: FMI 3.0 section 2.4.7.6 gets and sets them with fmi3GetInt64/fmi3SetInt64.
    Int64,
    Boolean,
    String,
}

impl Wire for Wire3 {
    fn name(self) -> &'static str {
        match self {
            Wire3::Float64 => "Float64",
            Wire3::Int32 => "Int32",
            Wire3::Int64 => "Int64 (Enumeration)",
            Wire3::Boolean => "Boolean",
            Wire3::String => "String",
        }
    }

    fn carries(self, ty: &Type) -> bool {
        matches!(
            (self, ty),
            (Wire3::Float64, Type::Real { .. })
                | (Wire3::Int32, Type::Integer { .. })
                | (Wire3::Int64, Type::Enumeration(_))
                | (Wire3::Boolean, Type::Boolean)
                | (Wire3::String, Type::String)
        )
    }
}

/// `guard::run` with the 3.0 status.
///
/// # Safety
/// `c` is NULL or a pointer returned by this module's instantiate for `M`, not yet freed.
pub unsafe fn call<M: FmuModel>(
    c: fmi3Instance,
    func: Func3,
    body: impl FnOnce(&mut CInstance3<M>) -> FmuResult,
) -> fmi3Status {
    // SAFETY: the caller's promise, passed on.
    match unsafe { run::<M, CLogger3, Func3>(c, func, body) } {
        Ok(()) => fmi3Status_fmi3OK,
        Err(severity) => status_of(severity),
    }
}

pub fn version() -> *const std::ffi::c_char {
    c"3.0".as_ptr()
}

/// What the instantiate functions share; `refusal` is a reason the interface's own
/// arguments give to refuse, checked after the logger can say it.
///
/// # Safety
/// Every pointer is NULL or valid as the fmi3InstantiateXXX contract says.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: FmuModel>(
    function: &str,
    interface: Interface,
    name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    intermediate_update: fmi3IntermediateUpdateCallback,
    refusal: Option<String>,
) -> fmi3Instance {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // Without a logger there is no one to tell why we refuse, nor to tell anything later.
        let Some(callback) = log else { return ptr::null_mut() };
        let logger = CLogger3 { env, callback, intermediate_update };
        // SAFETY: NULL or the importer's NUL-terminated strings, valid during this call.
        let shown_name = unsafe { text(name, "instanceName") }.unwrap_or("");
        let refuse = |why: String| {
            logger.log(shown_name, LogStatus::Error, Category::StatusError, &format!("{function}: {why}"));
            ptr::null_mut()
        };
        if shown_name.is_empty() {
            return refuse("instanceName must be a non-empty UTF-8 string".into());
        }
        if let Some(why) = refusal {
            return refuse(why);
        }
        if interface == Interface::ModelExchange && M::table().states.is_empty() {
            return refuse(format!(
                "{} is a Co-Simulation FMU only; it has no Model Exchange interface",
                M::MODEL_NAME
            ));
        }
        let expected = super::description::token::<M>();
        match unsafe { text(token, "instantiationToken") } {
            Ok(g) if g == expected => {}
            Ok(g) => {
                return refuse(format!(
                    "instantiationToken {g} does not match this binary's {expected}: the modelDescription.xml belongs to another build"
                ))
            }
            Err(e) => return refuse(e.message),
        }
        // FMI 3.0 passes the resources folder as a native path, not a URI; NULL means none.
        let resources =
            unsafe { text(resource_path, "resourcePath") }.ok().filter(|p| !p.is_empty()).map(std::path::PathBuf::from);
        let instance = CInstance3::<M>::new(shown_name, expected, interface, logger, logging_on, resources);
        Box::into_raw(Box::new(instance)) as fmi3Instance
    }));
    made.unwrap_or(ptr::null_mut())
}

/// # Safety
/// Every pointer is NULL or valid as fmi3InstantiateModelExchange's contract says.
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
    name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            name,
            token,
            resource_path,
            logging_on,
            env,
            log,
            None,
            None,
        )
    }
}

/// # Safety
/// Every pointer is NULL or valid as fmi3InstantiateCoSimulation's contract says.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: FmuModel>(
    name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // Early return is only a permission: refusing to use it needs no refusal.
    let refusal = if event_mode_used {
        Some("eventModeUsed is true, but this FMU has no Event Mode in Co-Simulation (hasEventMode is false)".into())
    } else if n_required_intermediate > 0 {
        Some(format!(
            "{n_required_intermediate} requiredIntermediateVariables: this FMU offers no intermediate variable access"
        ))
    } else {
        None
    };
    unsafe {
        instantiate::<M>(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            name,
            token,
            resource_path,
            logging_on,
            env,
            log,
            intermediate_update,
            refusal,
        )
    }
}

/// Scheduled Execution is not offered: NULL, and the reason to the logger if there is one.
///
/// # Safety
/// `name` is NULL or a C string; `log` is NULL or the importer's logger.
pub unsafe fn instantiate_scheduled_execution<M: FmuModel>(
    name: fmi3String,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(callback) = log {
            let why =
                format!("fmi3InstantiateScheduledExecution: {} has no Scheduled Execution interface", M::MODEL_NAME);
            // SAFETY: NULL or a C string, valid during this call.
            let shown = unsafe { text(name, "instanceName") }.unwrap_or("");
            CLogger3 { env, callback, intermediate_update: None }.log(
                shown,
                LogStatus::Error,
                Category::StatusError,
                &why,
            );
        }
    }));
    ptr::null_mut()
}

/// # Safety
/// `c` is NULL or an instance not yet freed; it is invalid afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once, by the contract.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut CInstance3<M>) })));
}

/// # Safety
/// As `call`; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY (all blocks of this file below): the pointers are the master's, valid as the
    // FMI function's contract says, which the caller of this function promises.
    unsafe {
        call::<M>(c, Func3::SetDebugLogging, |i| {
            let names = slice(categories, n, "categories")?
                .iter()
                .map(|&p| text(p, "a category name"))
                .collect::<FmuResult<Vec<_>>>()?;
            i.set_debug_logging(on, &names)
        })
    }
}

/// fmi3EnterInitializationMode: 2.0's fmi2SetupExperiment and fmi2EnterInitializationMode in one.
///
/// # Safety
/// As `call`.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    tol_defined: fmi3Boolean,
    tol: fmi3Float64,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Func3::EnterInitializationMode, |i| {
            // A clamped tolerance is a warning: initialization is entered all the same.
            let setup = i.setup_experiment(tol_defined.then_some(tol), start, stop_defined.then_some(stop));
            if setup.as_ref().is_err_and(|e| e.severity != Severity::Warning) {
                return setup;
            }
            i.enter_initialization_mode().and(setup)
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn simple<M: FmuModel>(c: fmi3Instance, func: Func3) -> fmi3Status {
    unsafe {
        call::<M>(c, func, |i| match func {
            Func3::ExitInitializationMode => i.exit_initialization_mode(),
            Func3::Terminate => i.terminate(),
            Func3::Reset => i.reset(),
            Func3::EnterEventMode => i.enter_event_mode(),
            Func3::EnterContinuousTimeMode => i.enter_continuous_time_mode(),
            Func3::EnterStepMode => Err("this FMU has no Event Mode in Co-Simulation".into()),
            other => Err(format!("{other:?} is not a simple call").into()),
        })
    }
}

/// A function whose type or capability this FMU does not have.
///
/// # Safety
/// As `call`.
pub unsafe fn refused<M: FmuModel>(c: fmi3Instance, name: &'static str, why: &'static str) -> fmi3Status {
    unsafe { call::<M>(c, Func3::Refused(name), |_| Err(why.into())) }
}

/// Every 3.0 array of values says its length twice; this FMU's variables are scalars.
fn check_lengths(n_vr: usize, n_values: usize) -> FmuResult {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(format!("nValues = {n_values}, but nValueReferences = {n_vr}: every variable of this FMU is a scalar")
            .into())
    }
}

/// What every getter and setter shares: the state-machine check, the two lengths, the value
/// references; `access` does the rest with them.
///
/// # Safety
/// As `call`; `vr` holds `n_vr` elements.
unsafe fn values<M: FmuModel>(
    c: fmi3Instance,
    func: Func3,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    n_values: usize,
    access: impl FnOnce(&mut CInstance3<M>, &[fmi3ValueReference]) -> FmuResult,
) -> fmi3Status {
    unsafe {
        call::<M>(c, func, |i| {
            check_lengths(n_vr, n_values)?;
            access(i, slice(vr, n_vr, "valueReferences")?)
        })
    }
}

/// The getters of Float64, Int32, Int64 and Boolean.
///
/// # Safety
/// As `call`; `vr` holds `n_vr` elements and `values` `n_values`.
pub unsafe fn get<M: FmuModel, T>(
    c: fmi3Instance,
    wire: Wire3,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    out: *mut T,
    n_values: usize,
    unwrap: impl Fn(Value) -> Option<T>,
) -> fmi3Status {
    unsafe {
        values::<M>(c, Func3::GetValues, vr, n_vr, n_values, |i, vr| {
            let out = slice_mut(out, n_values, "values")?;
            if wire == Wire3::Float64 && vr.iter().any(|&r| is_beyond_table::<M>(r)) {
                get_with_time_and_indicators(i, vr, out, unwrap)
            } else {
                i.get(wire, vr, out, unwrap)
            }
        })
    }
}

/// Whether `vr` is one of the Float64 variables FMI 3.0 declares beside the table's.
fn is_beyond_table<M: FmuModel>(vr: u32) -> bool {
    vr == time_vr::<M>() || event_indicator_vrs::<M>().any(|e| e == vr)
}

/// fmi3GetFloat64 of an array that holds `time` or an event indicator: FMI 3.0 section
/// 2.4.7.4 (Get values of all variables) and 2.4.7.5 (independent: its value can be
/// inquired) allow both, in every phase that allows getting values.
fn get_with_time_and_indicators<M: FmuModel, T>(
    i: &mut CInstance3<M>,
    vrs: &[fmi3ValueReference],
    out: &mut [T],
    unwrap: impl Fn(Value) -> Option<T>,
) -> FmuResult {
    let mut indicators = vec![0.0; M::EVENT_INDICATORS];
    if vrs.iter().any(|&r| r != time_vr::<M>() && is_beyond_table::<M>(r)) {
        i.event_indicators(&mut indicators)?;
    }
    let mut warning = None;
    for (k, (&r, slot)) in vrs.iter().zip(out.iter_mut()).enumerate() {
        let x = if r == time_vr::<M>() {
            i.time()
        } else if let Some(e) = event_indicator_vrs::<M>().position(|e| e == r) {
            indicators[e]
        } else {
            match i.get(Wire3::Float64, &vrs[k..=k], std::slice::from_mut(slot), &unwrap) {
                Ok(()) => continue,
                Err(e) if e.severity == Severity::Warning => {
                    warning.get_or_insert(e);
                    continue;
                }
                Err(e) => return Err(e),
            }
        };
        *slot = unwrap(Value::Real(x)).ok_or("a Float64 getter takes Float64 values")?;
    }
    warning.map_or(Ok(()), Err)
}

/// The setters of every type.
///
/// # Safety
/// As `call`; `vr` holds `n_vr` elements and `values` `n_values`.
pub unsafe fn set<M: FmuModel, T: Copy>(
    c: fmi3Instance,
    wire: Wire3,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    given: *const T,
    n_values: usize,
    wrap: impl Fn(T) -> FmuResult<Value>,
) -> fmi3Status {
    unsafe {
        values::<M>(c, Func3::SetValues, vr, n_vr, n_values, |i, vr| {
            i.set(wire, vr, slice(given, n_values, "values")?, wrap)
        })
    }
}

/// An Enumeration item's value as the table holds it.
pub fn enumeration_value(x: i64) -> FmuResult<Value> {
    i32::try_from(x).map(Value::Integer).map_err(|_| format!("{x} is not the value of any item").into())
}

/// # Safety
/// As `call`; the strings written stay valid until the next fmi3GetString or fmi3FreeInstance.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    out: *mut fmi3String,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        values::<M>(c, Func3::GetValues, vr, n_vr, n_values, |i, vr| {
            let out = slice_mut(out, n_values, "values")?;
            for (slot, s) in out.iter_mut().zip(i.get_strings(vr)?) {
                *slot = s.as_ptr();
            }
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; each string is NULL or NUL-terminated.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    given: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        set::<M, fmi3String>(c, Wire3::String, vr, n_vr, given, n_values, |p| {
            Ok(Value::String(text(p, "the string")?.to_owned()))
        })
    }
}

/// # Safety
/// As `call`; the four outputs are NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: FmuModel>(
    c: fmi3Instance,
    current: fmi3Float64,
    h: fmi3Float64,
    event_handling_needed: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Func3::DoStep, |i| {
            let event = out(event_handling_needed, "eventHandlingNeeded")?;
            let terminate = out(terminate, "terminateSimulation")?;
            let early = out(early_return, "earlyReturn")?;
            let last = out(last_successful_time, "lastSuccessfulTime")?;
            let outcome = i.do_step(current, h);
            (*event, *terminate, *early) = (false, false, false);
            // After a discarded step the FMU is where the step began, and in 3.0 it stays in
            // Step Mode: fmi3Discard leaves an FMU "in the same state as before the call", and
            // the importer may try again with other arguments (section 2.1.3), a smaller step
            // or other inputs. (2.0 has a stepFailed state instead, which the 2.0 side keeps.)
            if i.phase == Phase::StepFailed {
                i.phase = Phase::StepComplete;
            }
            *last = i.time();
            outcome
        })
    }
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMUState pointer.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { call::<M>(c, Func3::GetFmuState, |i| fmu_state::get(i, state)) }
}

/// # Safety
/// As `call`. `state` is only compared with the instance's live snapshots, never read.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe { call::<M>(c, Func3::SetFmuState, |i| i.restore_snapshot_at(state as usize)) }
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMUState pointer, which is invalid afterwards.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { call::<M>(c, Func3::FreeFmuState, |i| fmu_state::free(i, state)) }
}

/// # Safety
/// As `call`; `size` is NULL or writable.
pub unsafe fn serialized_size<M: FmuModel>(c: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status {
    unsafe { call::<M>(c, Func3::SerializeFmuState, |i| fmu_state::size(i, state, size)) }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes.
pub unsafe fn serialize<M: FmuModel>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Func3::SerializeFmuState, |i| {
            fmu_state::serialize(i, state, bytes, size, "fmi3SerializedFMUStateSize")
        })
    }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes; `state` is NULL or points to an FMUState pointer.
pub unsafe fn deserialize<M: FmuModel>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe { call::<M>(c, Func3::DeserializeFmuState, |i| fmu_state::deserialize(i, bytes, size, state)) }
}

/// Directional (J seed) or adjoint (J^T seed) derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivative {
    Directional,
    Adjoint,
}

/// # Safety
/// As `call`; each array holds the number of elements its length argument says.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_derivative<M: FmuModel>(
    c: fmi3Instance,
    which: Derivative,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    let (func, seed_len, sensitivity_len) = match which {
        Derivative::Directional => (Func3::GetDirectionalDerivative, n_knowns, n_unknowns),
        Derivative::Adjoint => (Func3::GetAdjointDerivative, n_unknowns, n_knowns),
    };
    unsafe {
        call::<M>(c, func, |i| {
            if n_seed != seed_len || n_sensitivity != sensitivity_len {
                return Err(format!(
                    "nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but they must be {seed_len} and {sensitivity_len} (every variable of this FMU is a scalar)"
                )
                .into());
            }
            let (unknowns, knowns) = (slice(unknowns, n_unknowns, "unknowns")?, slice(knowns, n_knowns, "knowns")?);
            let (seed, sensitivity) =
                (slice(seed, n_seed, "seed")?, slice_mut(sensitivity, n_sensitivity, "sensitivity")?);
            match which {
                Derivative::Directional => i.directional_derivative(unknowns, knowns, seed, sensitivity),
                Derivative::Adjoint => i.adjoint_derivative(unknowns, knowns, seed, sensitivity),
            }
        })
    }
}

/// # Safety
/// As `call`; the six outputs are NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: fmi3Instance,
    needs_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_time_defined: *mut fmi3Boolean,
    next_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Func3::UpdateDiscreteStates, |i| {
            let outputs = (
                out(needs_update, "discreteStatesNeedUpdate")?,
                out(terminate, "terminateSimulation")?,
                out(nominals_changed, "nominalsOfContinuousStatesChanged")?,
                out(values_changed, "valuesOfContinuousStatesChanged")?,
                out(next_time_defined, "nextEventTimeDefined")?,
                out(next_time, "nextEventTime")?,
            );
            let e = i.new_discrete_states()?;
            *outputs.0 = e.new_discrete_states_needed;
            *outputs.1 = e.terminate_simulation;
            *outputs.2 = e.nominals_changed;
            *outputs.3 = e.states_changed;
            *outputs.4 = e.next_event_time.is_some();
            *outputs.5 = e.next_event_time.unwrap_or(0.0);
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; both flags are NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi3Instance,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Func3::CompletedIntegratorStep, |i| {
            let (enter, terminate) = (out(enter_event_mode, "enterEventMode")?, out(terminate, "terminateSimulation")?);
            *enter = i.completed_integrator_step()?;
            *terminate = false;
            Ok(())
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn set_time<M: FmuModel>(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    unsafe { call::<M>(c, Func3::SetTime, |i| i.set_time(time)) }
}

/// # Safety
/// As `call`; `x` holds `nx` elements.
pub unsafe fn set_continuous_states<M: FmuModel>(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
    unsafe { call::<M>(c, Func3::SetContinuousStates, |i| i.set_continuous_states(slice(x, nx, "continuousStates")?)) }
}

/// # Safety
/// As `call`; `values` holds `n` elements.
pub unsafe fn get_state_vector<M: FmuModel>(
    c: fmi3Instance,
    which: StateVector,
    values: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    let func = match which {
        StateVector::States => Func3::GetContinuousStates,
        StateVector::Derivatives => Func3::GetDerivatives,
        StateVector::Nominals => Func3::GetNominals,
        StateVector::EventIndicators => Func3::GetEventIndicators,
    };
    unsafe { call::<M>(c, func, |i| state_vector(i, which, values, n)) }
}

/// fmi3GetNumberOfContinuousStates or (`indicators`) fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// As `call`; `n` is NULL or writable.
pub unsafe fn get_number<M: FmuModel>(c: fmi3Instance, indicators: bool, n: *mut usize) -> fmi3Status {
    let func = if indicators { Func3::GetNumberOfEventIndicators } else { Func3::GetNumberOfContinuousStates };
    unsafe {
        call::<M>(c, func, |_| {
            *out(n, "the count")? = if indicators { M::EVENT_INDICATORS } else { M::table().states.len() };
            Ok(())
        })
    }
}

/// fmi3GetOutputDerivatives: dy/dt of Real outputs at the current time, from the exact
/// directional derivatives, dy/dt = (dy/dx) (dx/dt), the inputs held over the step as
/// Co-Simulation holds them.
///
/// # Safety
/// As `call`; `vr` and `orders` hold `n_vr` elements and `out` `n_values`.
pub unsafe fn get_output_derivatives<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    orders: *const fmi3Int32,
    out: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        values::<M>(c, Func3::GetOutputDerivatives, vr, n_vr, n_values, |i, vr| {
            let (orders, out) = (slice(orders, n_vr, "orders")?, slice_mut(out, n_values, "values")?);
            output_derivatives(i, vr, orders, out)
        })
    }
}

fn output_derivatives<M: FmuModel>(
    i: &mut CInstance3<M>,
    vrs: &[fmi3ValueReference],
    orders: &[fmi3Int32],
    out: &mut [f64],
) -> FmuResult {
    let table = M::table();
    let max = output_derivative_order::<M>();
    let mut outputs = Vec::with_capacity(vrs.len());
    for (&r, &order) in vrs.iter().zip(orders) {
        let v = table
            .variables
            .iter()
            .find(|v| {
                v.vr == r && v.causality == crate::core::table::Causality::Output && Wire3::Float64.carries(&v.ty)
            })
            .ok_or_else(|| format!("value reference {r} is not a Float64 output"))?;
        if !(1..=max as i32).contains(&order) {
            return Err(format!("{}: order {order} is not offered (maxOutputDerivativeOrder is {max})", v.name).into());
        }
        outputs.push(v.key);
    }
    let mut rates = vec![0.0; table.states.len()];
    i.derivatives(&mut rates)?;
    let states: Vec<M::Key> =
        table.states.iter().map(|s| table.variables[table.position(s.state).expect("checked")].key).collect();
    for (slot, key) in out.iter_mut().zip(outputs) {
        let d = i.model.directional_derivative(key, &states, &rates)?;
        if !d.is_finite() {
            return Err(format!("the time derivative of {key:?} is {d}: it has no finite value here").into());
        }
        *slot = d;
    }
    Ok(())
}
