//! The importer side of the boundary tests, shared by the tests of every FMU of the
//! workspace: a logger that records each message of its instance, as a master's would show it.
//! Compiled only with the `testing` feature, which only dev-dependencies enable.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use fmi_sys::fmi2::*;

/// One message the FMU sent to the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// What an instance's logger has recorded; its address is the componentEnvironment.
pub type Log = Mutex<Vec<LogLine>>;

extern "C" {
    // capture_logger.c: formats the message as printf would, then calls fmu_test_log_sink.
    fn fmu_test_capture_logger(
        env: *mut c_void,
        name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// Called by the C shim with the formatted message; `env` is the instance's `Log`.
#[no_mangle]
extern "C" fn fmu_test_log_sink(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes NULL or NUL-terminated strings that live during this call.
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_owned()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the componentEnvironment of `callbacks`, a `Log` that outlives the instance.
    let log = unsafe { &*(env as *const Log) };
    let line = LogLine {
        instance: text(name),
        status: status as fmi2Status,
        category: text(category),
        message: text(message),
    };
    log.lock().unwrap_or_else(|p| p.into_inner()).push(line);
}

/// The callbacks an importer passes, with the recording logger and `log` as its
/// componentEnvironment; `log` must outlive every instance made with them.
pub fn callbacks(log: *const Log) -> fmi2CallbackFunctions {
    // SAFETY: the shim's signature is fmi2CallbackLogger's with C's own types for the
    // typedefs (fmi2ComponentEnvironment is void*, fmi2String const char*, fmi2Status an enum
    // of C int size), so the two function pointer types have the same ABI.
    let logger = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...),
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(fmu_test_capture_logger)
    };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *mut c_void,
    }
}

pub mod boundary;
pub mod fmi3;
pub mod forge;
pub mod rules;
pub mod rules3;
