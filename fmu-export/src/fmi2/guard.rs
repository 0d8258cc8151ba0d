//! The FMI 2.0 C side over the shared one (`ffi`): the importer's variadic logger,
//! fmi2Instantiate's arguments, fmi2SetupExperiment, fmi2DoStep, the status queries and
//! fmi2NewDiscreteStates, which have no 3.0 twin of the same shape. Every other exported
//! function goes straight to `ffi`'s generic one with [`Fmi2`] as the version.

use std::ffi::c_char;
use std::ptr;

use fmi_sys::fmi2::*;

use crate::core::error::FmuError;
use crate::core::instance::{LogSink, LogStatus};
use crate::core::logger::Category;
use crate::core::model::{FmuModel, Interface};
use crate::core::phase::Call;
use crate::ffi::{c_text, out, text, ArgumentNames, CSide, Request};
use crate::fmi2::phase::Fmi2;

/// The importer's logger and its environment, copied at instantiation because the
/// standard does not promise that the callback struct outlives the call.
pub struct CLogger {
    env: fmi2ComponentEnvironment,
    callback: unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
}

impl LogSink for CLogger {
    fn log(&self, instance_name: &str, status: LogStatus, category: Category, message: &str) {
        let (name, cat, msg) = (c_text(instance_name), c_text(category.name()), c_text(message));
        let status = status.status();
        // SAFETY: the importer gave us this callback for exactly this use; the strings live
        // until it returns. '%' was escaped by the instance, so the message is a valid format.
        unsafe { (self.callback)(self.env, name.as_ptr(), status, cat.as_ptr(), msg.as_ptr()) }
    }
}

impl CSide for Fmi2 {
    type Sink = CLogger;
    const NAMES: ArgumentNames = ArgumentNames {
        value_references: "vr",
        values: "value",
        continuous_states: "x",
        derivative_arrays: ["vUnknown_ref", "vKnown_ref", "dvKnown", "dvUnknown"],
        serialized_size: "fmi2SerializedFMUstateSize",
    };
}

// The numbering `ffi::Status` takes for both versions, proved of this version's constants.
const _: () = assert!(crate::ffi::numbered_as_log_status(&[
    fmi2Status_fmi2OK,
    fmi2Status_fmi2Warning,
    fmi2Status_fmi2Discard,
    fmi2Status_fmi2Error,
    fmi2Status_fmi2Fatal
]));

/// `ffi::call` for 2.0.
///
/// # Safety
/// As `ffi::call`.
unsafe fn call<M: FmuModel>(
    c: fmi2Component,
    func: Call,
    body: impl FnOnce(&mut crate::ffi::CInstance<M, Fmi2>) -> crate::core::error::FmuResult,
) -> fmi2Status {
    // SAFETY: the caller's promise, passed on.
    unsafe { crate::ffi::call::<M, Fmi2>(c, func, body) }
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
    // Without a logger there is no one to tell why we refuse, nor to tell anything later.
    // SAFETY: NULL or the importer's callback struct, valid during this call.
    let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
    let Some(callback) = functions.logger else { return ptr::null_mut() };
    let logger = CLogger { env: functions.componentEnvironment, callback };
    let interface = match fmu_type {
        t if t == fmi2Type_fmi2CoSimulation => Ok(Interface::CoSimulation),
        t if t == fmi2Type_fmi2ModelExchange => Ok(Interface::ModelExchange),
        t => Err(format!("fmuType {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)")),
    };
    let request = Request {
        function: "fmi2Instantiate",
        interface,
        token: guid,
        token_name: "fmuGUID",
        logging_on: logging_on != 0,
        refusal: None,
    };
    // A model that needs its resources says so when it misses them; one that does not must
    // not fail because a master passed an odd location, so this is only a warning.
    let resources = |logger: &CLogger, shown_name: &str| {
        // SAFETY: NULL or the importer's NUL-terminated location.
        match unsafe { text(resource_location, "fmuResourceLocation") }.map(crate::core::resources::folder) {
            Ok(Ok(dir)) => Some(dir),
            Ok(Err(why)) => {
                logger.log(shown_name, LogStatus::Warning, Category::StatusWarning, &format!("fmi2Instantiate: {why}"));
                None
            }
            Err(_) => None,
        }
    };
    // SAFETY: the importer's strings, valid as the contract says.
    unsafe { crate::ffi::instantiate::<M, Fmi2>(logger, name, super::description::guid::<M>(), request, resources) }
}

// SAFETY (every block below): the pointers are the master's, valid as the FMI function's
// contract says, which the caller of the function promises.

/// # Safety
/// As `ffi::call`.
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tol_defined: fmi2Boolean,
    tol: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Call::SetupExperiment, |i| {
            i.setup_experiment((tol_defined != 0).then_some(tol), start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// # Safety
/// As `ffi::call`.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    current: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { call::<M>(c, Call::DoStep, |i| i.do_step(current, h)) }
}

/// The status kinds a synchronous slave has no value for: fmi2Discard, as FMI 2.0 section
/// 4.2.3 says for "status not available".
fn not_available(kind: fmi2StatusKind) -> FmuError {
    FmuError::discard(format!("status kind {kind} is not available: this slave steps synchronously"))
}

/// # Safety
/// As `ffi::call`; `value` points to writable memory.
pub unsafe fn get_real_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call::<M>(c, Call::GetStatus, |i| {
            if kind != fmi2StatusKind_fmi2LastSuccessfulTime {
                return Err(not_available(kind));
            }
            *out(value, "value")? = i.last_successful_time();
            Ok(())
        })
    }
}

/// # Safety
/// As `ffi::call`; `value` points to writable memory.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Call::GetStatus, |_| {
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
/// As `ffi::call`.
pub unsafe fn no_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind) -> fmi2Status {
    unsafe { call::<M>(c, Call::GetStatus, |_| Err(not_available(kind))) }
}

/// # Safety
/// As `ffi::call`; `info` is NULL or writable.
pub unsafe fn new_discrete_states<M: FmuModel>(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        call::<M>(c, Call::UpdateDiscreteStates, |i| {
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
