//! The FMI 3.0 C side over the shared one (`ffi`): the importer's logger and its
//! intermediate-update callback, the three instantiate functions, fmi3EnterInitializationMode
//! (2.0's setup and enter in one), the Float64 variables 3.0 declares beyond the table (time,
//! the event indicators), Enumerations as Int64, fmi3DoStep's outputs, the discrete-state
//! update and the output derivatives. Every other exported function goes straight to `ffi`'s
//! generic one with [`Fmi3`] as the version.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi_sys::fmi3::*;

use super::description::{event_indicator_vrs, time_vr};
use crate::core::error::{FmuResult, Severity};
use crate::core::instance::{LogSink, LogStatus};
use crate::core::logger::Category;
use crate::core::model::{output_derivative_order, FmuModel, Interface};
use crate::core::phase::{Call, Phase};
use crate::core::table::{Type, Value, Wire};
use crate::ffi::{
    c_text, check_lengths, out, slice, slice_mut, text, ArgumentNames, CInstance, CSide, Request, Values,
};
use crate::fmi3::phase::Fmi3;

/// The importer's logger, its intermediate-update callback (Co-Simulation, if it gave one)
/// and their environment, kept from instantiation.
pub struct CLogger3 {
    env: fmi3InstanceEnvironment,
    callback: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    intermediate_update: fmi3IntermediateUpdateCallback,
}

impl LogSink for CLogger3 {
    // fmi3LogMessageCallback takes the message as it is, not as a printf format.
    const PRINTF_FORMAT: bool = false;
    const NOTICES_AS_INFORMATION: bool = true;

    fn log(&self, _instance_name: &str, status: LogStatus, category: Category, message: &str) {
        let (cat, msg) = (c_text(category.name()), c_text(message));
        let status = status.status();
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

impl CSide for Fmi3 {
    type Sink = CLogger3;
    const NAMES: ArgumentNames = ArgumentNames {
        value_references: "valueReferences",
        values: "values",
        continuous_states: "continuousStates",
        derivative_arrays: ["unknowns", "knowns", "seed", "sensitivity"],
        serialized_size: "fmi3SerializedFMUStateSize",
    };
}

// The numbering `ffi::Status` takes for both versions, proved of this version's constants.
const _: () = assert!(crate::ffi::numbered_as_log_status(&[
    fmi3Status_fmi3OK,
    fmi3Status_fmi3Warning,
    fmi3Status_fmi3Discard,
    fmi3Status_fmi3Error,
    fmi3Status_fmi3Fatal
]));

type CInstance3<M> = CInstance<M, Fmi3>;

/// `ffi::call` for 3.0.
///
/// # Safety
/// As `ffi::call`.
unsafe fn call<M: FmuModel>(
    c: fmi3Instance,
    func: Call,
    body: impl FnOnce(&mut CInstance3<M>) -> FmuResult,
) -> fmi3Status {
    // SAFETY: the caller's promise, passed on.
    unsafe { crate::ffi::call::<M, Fmi3>(c, func, body) }
}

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
    // Without a logger there is no one to tell why we refuse, nor to tell anything later.
    let Some(callback) = log else { return ptr::null_mut() };
    let logger = CLogger3 { env, callback, intermediate_update };
    let function = match interface {
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
    };
    let request =
        Request { function, interface: Ok(interface), token, token_name: "instantiationToken", logging_on, refusal };
    // FMI 3.0 passes the resources folder as a native path, not a URI; NULL means none.
    let resources = |_: &CLogger3, _: &str| {
        // SAFETY: NULL or the importer's NUL-terminated path.
        unsafe { text(resource_path, "resourcePath") }.ok().filter(|p| !p.is_empty()).map(std::path::PathBuf::from)
    };
    // SAFETY: the importer's strings, valid as the contract says.
    unsafe { crate::ffi::instantiate::<M, Fmi3>(logger, name, super::description::token::<M>(), request, resources) }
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
    unsafe { instantiate::<M>(Interface::ModelExchange, name, token, resource_path, logging_on, env, log, None, None) }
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
        let update = intermediate_update;
        instantiate::<M>(Interface::CoSimulation, name, token, resource_path, logging_on, env, log, update, refusal)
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

// SAFETY (every block below): the pointers are the master's, valid as the FMI function's
// contract says, which the caller of the function promises.

/// fmi3EnterInitializationMode: 2.0's fmi2SetupExperiment and fmi2EnterInitializationMode in one.
///
/// # Safety
/// As `ffi::call`.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    tol_defined: fmi3Boolean,
    tol: fmi3Float64,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Call::EnterInitializationMode, |i| {
            // A clamped tolerance is a warning: initialization is entered all the same.
            let setup = i.setup_experiment(tol_defined.then_some(tol), start, stop_defined.then_some(stop));
            if setup.as_ref().is_err_and(|e| e.severity != Severity::Warning) {
                return setup;
            }
            i.enter_initialization_mode().and(setup)
        })
    }
}

/// The getters of Float64, Int32, Int64 and Boolean.
///
/// # Safety
/// As `ffi::call`; the arrays of `values` hold what their lengths say.
pub unsafe fn get<M: FmuModel, T>(
    c: fmi3Instance,
    wire: Wire3,
    values: Values<*mut T>,
    unwrap: impl Fn(Value) -> Option<T>,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Call::GetValues, |i| {
            let (vr, out) = values.write::<Fmi3>()?;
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

/// An Enumeration item's value as the table holds it.
pub fn enumeration_value(x: i64) -> FmuResult<Value> {
    i32::try_from(x).map(Value::Integer).map_err(|_| format!("{x} is not the value of any item").into())
}

/// # Safety
/// As `ffi::call`; the four outputs are NULL or writable.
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
        call::<M>(c, Call::DoStep, |i| {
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
/// As `ffi::call`; the six outputs are NULL or writable.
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
        call::<M>(c, Call::UpdateDiscreteStates, |i| {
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

/// fmi3GetNumberOfContinuousStates or (`indicators`) fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// As `ffi::call`; `n` is NULL or writable.
pub unsafe fn get_number<M: FmuModel>(c: fmi3Instance, indicators: bool, n: *mut usize) -> fmi3Status {
    let func = if indicators { Call::GetNumberOfEventIndicators } else { Call::GetNumberOfContinuousStates };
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
/// As `ffi::call`; `vr` and `orders` hold `n_vr` elements and `out` `n_values`.
pub unsafe fn get_output_derivatives<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    orders: *const fmi3Int32,
    out: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        call::<M>(c, Call::GetOutputDerivatives, |i| {
            check_lengths(n_vr, n_values)?;
            let vr = slice(vr, n_vr, Fmi3::NAMES.value_references)?;
            let (orders, out) = (slice(orders, n_vr, "orders")?, slice_mut(out, n_values, Fmi3::NAMES.values)?);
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
