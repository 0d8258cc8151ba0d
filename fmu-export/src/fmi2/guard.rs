//! The one place where C meets Rust: null checks, pointer-to-slice conversion, the call into
//! the importer's logger, and `call`, which checks the state machine, catches every panic and
//! maps `Result` to `fmi2Status`. Every exported function is one line into a function here.

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi_sys::fmi2::*;

use crate::core::error::{FmuError, FmuResult, Severity};
use crate::core::instance::{Instance, LogSink, LogStatus};
use crate::core::logger::Category;
use crate::core::model::{FmuModel, Interface};
use crate::core::phase::ApiFunction;
use crate::core::table::{Carrier, Value};
use crate::ffi::{c_text, fmu_state, out, run, slice, slice_mut, state_vector, text, StateVector};
use crate::fmi2::phase::Func;

/// The importer's logger and its environment, copied at instantiation because the
/// standard does not promise that the callback struct outlives the call.
pub struct CLogger {
    env: fmi2ComponentEnvironment,
    callback: unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
}

impl LogSink for CLogger {
    fn log(&self, instance_name: &str, status: LogStatus, category: Category, message: &str) {
        let (name, cat, msg) = (c_text(instance_name), c_text(category.name()), c_text(message));
        let status = match status {
            LogStatus::Ok => fmi2Status_fmi2OK,
            LogStatus::Warning => fmi2Status_fmi2Warning,
            LogStatus::Discard => fmi2Status_fmi2Discard,
            LogStatus::Error => fmi2Status_fmi2Error,
            LogStatus::Fatal => fmi2Status_fmi2Fatal,
        };
        // SAFETY: the importer gave us this callback for exactly this use; the strings live
        // until it returns. '%' was escaped by the instance, so the message is a valid format.
        unsafe { (self.callback)(self.env, name.as_ptr(), status, cat.as_ptr(), msg.as_ptr()) }
    }
}

pub type CInstance<M> = Instance<M, CLogger>;

fn status_of(severity: Severity) -> fmi2Status {
    match severity {
        Severity::Warning => fmi2Status_fmi2Warning,
        Severity::Discard => fmi2Status_fmi2Discard,
        Severity::Error => fmi2Status_fmi2Error,
        Severity::Fatal => fmi2Status_fmi2Fatal,
    }
}

/// Runs `body` on the instance behind `c`: null check, state-machine check, panic catch,
/// the log line of a failure and the status mapping, in one place for every function.
///
/// # Safety
/// `c` is NULL or a pointer returned by `instantiate::<M>` and not yet freed.
pub unsafe fn call<M: FmuModel>(
    c: fmi2Component,
    func: Func,
    body: impl FnOnce(&mut CInstance<M>) -> FmuResult,
) -> fmi2Status {
    // SAFETY: the caller's promise, passed on.
    match unsafe { run::<M, CLogger, Func>(c, func, body) } {
        Ok(()) => fmi2Status_fmi2OK,
        Err(severity) => status_of(severity),
    }
}

pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Every pointer is NULL or valid as fmi2Instantiate's contract says.
pub unsafe fn instantiate<M: FmuModel>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // Without a logger there is no one to tell why we refuse, nor to tell anything later.
        // SAFETY: NULL or the importer's callback struct, valid during this call.
        let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
        let Some(callback) = functions.logger else { return ptr::null_mut() };
        let logger = CLogger { env: functions.componentEnvironment, callback };
        // SAFETY: NULL or the importer's NUL-terminated instance name.
        let shown_name = unsafe { text(name, "instanceName") }.unwrap_or("");
        let refuse = |why: String| {
            logger.log(shown_name, LogStatus::Error, Category::StatusError, &format!("fmi2Instantiate: {why}"));
            ptr::null_mut()
        };
        if shown_name.is_empty() {
            return refuse("instanceName must be a non-empty UTF-8 string".into());
        }
        let interface = match fmu_type {
            t if t == fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            t if t == fmi2Type_fmi2ModelExchange && !M::table().states.is_empty() => Interface::ModelExchange,
            t if t == fmi2Type_fmi2ModelExchange => {
                return refuse(format!(
                    "{} is a Co-Simulation FMU only; it has no Model Exchange interface",
                    M::MODEL_NAME
                ))
            }
            t => return refuse(format!("fmuType {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)")),
        };
        let expected = super::description::guid::<M>();
        // SAFETY: NULL or the importer's NUL-terminated GUID.
        match unsafe { text(guid, "fmuGUID") } {
            Ok(g) if g == expected => {}
            Ok(g) => {
                return refuse(format!(
                    "fmuGUID {g} does not match this binary's {expected}: the modelDescription.xml belongs to another build"
                ))
            }
            Err(e) => return refuse(e.message),
        }
        // A model that needs its resources says so when it misses them; one that does not
        // must not fail because a master passed an odd location, so this is only a warning.
        // SAFETY: NULL or the importer's NUL-terminated location.
        let resources = match unsafe { text(resource_location, "fmuResourceLocation") }
            .map(crate::core::resources::folder)
        {
            Ok(Ok(dir)) => Some(dir),
            Ok(Err(why)) => {
                logger.log(shown_name, LogStatus::Warning, Category::StatusWarning, &format!("fmi2Instantiate: {why}"));
                None
            }
            Err(_) => None,
        };
        let instance = CInstance::<M>::new(shown_name, expected, interface, logger, logging_on != 0, resources);
        Box::into_raw(Box::new(instance)) as fmi2Component
    }));
    made.unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` is NULL or an instance not yet freed; it is invalid afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once, by the contract.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut CInstance<M>) })));
}

/// # Safety
/// As `call`; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY (all blocks of this file below): the pointers are the master's, valid as the
    // FMI function's contract says, which the caller of this function promises.
    unsafe {
        call::<M>(c, Func::SetDebugLogging, |i| {
            let names = slice(categories, n, "categories")?
                .iter()
                .map(|&p| text(p, "a category name"))
                .collect::<FmuResult<Vec<_>>>()?;
            i.set_debug_logging(on != 0, &names)
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tol_defined: fmi2Boolean,
    tol: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SetupExperiment, |i| {
            i.setup_experiment((tol_defined != 0).then_some(tol), start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn simple<M: FmuModel>(c: fmi2Component, func: Func) -> fmi2Status {
    unsafe {
        call::<M>(c, func, |i| match func {
            Func::EnterInitializationMode => i.enter_initialization_mode(),
            Func::ExitInitializationMode => i.exit_initialization_mode(),
            Func::Terminate => i.terminate(),
            Func::Reset => i.reset(),
            Func::EnterEventMode => i.enter_event_mode(),
            Func::EnterContinuousTimeMode => i.enter_continuous_time_mode(),
            other => Err(format!("{} is not a simple call", other.name()).into()),
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetValues, |i| {
            i.get(Carrier::Real, slice(vr, n, "vr")?, slice_mut(value, n, "value")?, |v| match v {
                Value::Real(x) => Some(x),
                _ => None,
            })
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetValues, |i| {
            i.get(Carrier::Integer, slice(vr, n, "vr")?, slice_mut(value, n, "value")?, |v| match v {
                Value::Integer(x) => Some(x as fmi2Integer),
                _ => None,
            })
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetValues, |i| {
            i.get(Carrier::Boolean, slice(vr, n, "vr")?, slice_mut(value, n, "value")?, |v| match v {
                Value::Boolean(b) => Some(b as fmi2Boolean),
                _ => None,
            })
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements. The strings written to `value` stay valid
/// until the next fmi2GetString on this instance, or until it is freed.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetValues, |i| {
            let (vr, value) = (slice(vr, n, "vr")?, slice_mut(value, n, "value")?);
            for (slot, s) in value.iter_mut().zip(i.get_strings(vr)?) {
                *slot = s.as_ptr();
            }
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SetValues, |i| {
            i.set(Carrier::Real, slice(vr, n, "vr")?, slice(value, n, "value")?, |x| Ok(Value::Real(x)))
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SetValues, |i| {
            i.set(Carrier::Integer, slice(vr, n, "vr")?, slice(value, n, "value")?, |x: fmi2Integer| {
                Ok(Value::Integer(x))
            })
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SetValues, |i| {
            i.set(Carrier::Boolean, slice(vr, n, "vr")?, slice(value, n, "value")?, |b: fmi2Boolean| {
                Ok(Value::Boolean(b != 0))
            })
        })
    }
}

/// # Safety
/// As `call`; `vr` and `value` hold `n` elements, each NULL or a NUL-terminated string.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SetValues, |i| {
            i.set(Carrier::String, slice(vr, n, "vr")?, slice(value, n, "value")?, |p: fmi2String| {
                Ok(Value::String(text(p, "the string")?.to_owned()))
            })
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    current: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { call::<M>(c, Func::DoStep, |i| i.do_step(current, h)) }
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMUstate pointer.
pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { call::<M>(c, Func::GetFmuState, |i| fmu_state::get(i, state)) }
}

/// # Safety
/// As `call`. `state` is only compared with the instance's live snapshots, never read.
pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { call::<M>(c, Func::SetFmuState, |i| i.restore_snapshot_at(state as usize)) }
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMUstate pointer, which is invalid afterwards.
pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { call::<M>(c, Func::FreeFmuState, |i| fmu_state::free(i, state)) }
}

/// # Safety
/// As `call`; `size` is NULL or writable.
pub unsafe fn serialized_size<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    unsafe { call::<M>(c, Func::SerializeFmuState, |i| fmu_state::size(i, state, size)) }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes.
pub unsafe fn serialize<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::SerializeFmuState, |i| {
            fmu_state::serialize(i, state, bytes as *mut u8, size, "fmi2SerializedFMUstateSize")
        })
    }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes; `state` is NULL or points to an FMUstate pointer.
pub unsafe fn deserialize<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe { call::<M>(c, Func::DeserializeFmuState, |i| fmu_state::deserialize(i, bytes as *const u8, size, state)) }
}

/// A function whose capability flag is false in modelDescription.xml.
///
/// # Safety
/// As `call`.
pub unsafe fn unsupported<M: FmuModel>(c: fmi2Component, func: Func, why: &'static str) -> fmi2Status {
    unsafe { call::<M>(c, func, |_| Err(why.into())) }
}

/// The status kinds a synchronous slave has no value for: fmi2Discard, as FMI 2.0 section
/// 4.2.3 says for "status not available".
fn not_available(kind: fmi2StatusKind) -> FmuError {
    FmuError::discard(format!("status kind {kind} is not available: this slave steps synchronously"))
}

/// # Safety
/// As `call`; `value` points to writable memory.
pub unsafe fn get_real_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetStatus, |i| {
            if kind != fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err(not_available(kind));
            }
            *out(value, "value")? = i.last_successful_time();
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `value` points to writable memory.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetStatus, |_| {
            if kind != fmi2StatusKind_fmi2Terminated {
                return Err(not_available(kind));
            }
            // The slave never asks to end the simulation early.
            *out(value, "value")? = fmi2False as fmi2Boolean;
            Ok(())
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn no_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    unsafe { call::<M>(c, Func::GetStatus, |_| Err(not_available(kind))) }
}

/// # Safety
/// As `call`; the arrays hold `n_unknown`, `n_known`, `n_known` and `n_unknown` elements.
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknown: usize,
    knowns: *const fmi2ValueReference,
    n_known: usize,
    seed: *const fmi2Real,
    dv: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::GetDirectionalDerivative, |i| {
            let (unknowns, dv) = (slice(unknowns, n_unknown, "vUnknown_ref")?, slice_mut(dv, n_unknown, "dvUnknown")?);
            let (knowns, seed) = (slice(knowns, n_known, "vKnown_ref")?, slice(seed, n_known, "dvKnown")?);
            i.directional_derivative(unknowns, knowns, seed, dv)
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn set_time<M: FmuModel>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { call::<M>(c, Func::SetTime, |i| i.set_time(time)) }
}

/// # Safety
/// As `call`; `info` is NULL or writable.
pub unsafe fn new_discrete_states<M: FmuModel>(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::NewDiscreteStates, |i| {
            let info = out(info, "fmi2eventInfo")?;
            let e = i.new_discrete_states()?;
            let flag = |b: bool| if b { fmi2True } else { fmi2False } as fmi2Boolean;
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: flag(e.new_discrete_states_needed),
                terminateSimulation: flag(e.terminate_simulation),
                nominalsOfContinuousStatesChanged: flag(e.nominals_changed),
                valuesOfContinuousStatesChanged: flag(e.states_changed),
                nextEventTimeDefined: flag(e.next_event_time.is_some()),
                nextEventTime: e.next_event_time.unwrap_or(0.0),
            };
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; both flags are NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Func::CompletedIntegratorStep, |i| {
            let (enter, terminate) = (out(enter_event_mode, "enterEventMode")?, out(terminate, "terminateSimulation")?);
            *enter = i.completed_integrator_step()? as fmi2Boolean;
            *terminate = fmi2False as fmi2Boolean;
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `x` holds `nx` elements.
pub unsafe fn set_continuous_states<M: FmuModel>(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    unsafe { call::<M>(c, Func::SetContinuousStates, |i| i.set_continuous_states(slice(x, nx, "x")?)) }
}

/// # Safety
/// As `call`; `values` holds `n` elements.
pub unsafe fn get_state_vector<M: FmuModel>(
    c: fmi2Component,
    which: StateVector,
    values: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    let func = match which {
        StateVector::States => Func::GetContinuousStates,
        StateVector::Derivatives => Func::GetDerivatives,
        StateVector::Nominals => Func::GetNominals,
        StateVector::EventIndicators => Func::GetEventIndicators,
    };
    unsafe { call::<M>(c, func, |i| state_vector(i, which, values, n)) }
}
