//! The importer side of the boundary tests, shared by the tests of every FMU of the
//! workspace: a logger that records each message of its instance, as a master's would show it.
//! Compiled only with the `testing` feature, which only dev-dependencies enable.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use fmi_sys::fmi2::*;

use crate::core::model::FmuModel;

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
    // SAFETY: `env` is the componentEnvironment of `callbacks`, a `Log` that outlives the
    // instance; the FMU passes NULL or NUL-terminated strings that live during this call.
    let (log, line) = unsafe {
        let line = LogLine {
            instance: logged_text(name),
            status: status as fmi2Status,
            category: logged_text(category),
            message: logged_text(message),
        };
        (&*(env as *const Log), line)
    };
    log.lock().unwrap_or_else(|p| p.into_inner()).push(line);
}

/// A string the FMU passed to a logger, as the log keeps it.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string that lives during the call.
pub(crate) unsafe fn logged_text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".to_owned()
    } else {
        // SAFETY: the caller's.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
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

/// What an importer reads of an FMU's identity and sizes from its modelDescription.xml.
#[derive(Debug, Clone)]
pub struct Declared {
    /// The GUID (2.0), which is also the instantiation token (3.0).
    pub token: CString,
    pub states: usize,
    pub event_indicators: usize,
}

impl Declared {
    pub fn of<M: FmuModel>() -> Declared {
        Declared {
            token: CString::new(crate::fmi2::description::guid::<M>()).expect("a GUID has no NUL"),
            states: M::table().states.len(),
            event_indicators: M::EVENT_INDICATORS,
        }
    }
}

/// An fmi2EventInfo with every flag down, for fmi2NewDiscreteStates to fill in.
pub fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    }
}

/// Silences the message of the panic that the FMU crates' `panic-hook` feature provokes on
/// purpose (a test expects it); every other panic still prints.
pub fn quiet_provoked_panics() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let text = info.payload().downcast_ref::<&str>().copied().unwrap_or("");
        if !text.contains("provoked by the panic-hook feature") {
            default(info);
        }
    }));
}

/// The Reals at the edges of f64 that every fuzzer passes: NaN, the infinities, the signed
/// zeros, the largest, the smallest normal and the smallest subnormal, and +-1e300.
pub const EXTREME_REALS: [f64; 11] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MAX,
    -f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
    1e300,
    -1e300,
];

/// `EXTREME_REALS` followed by `more`, a fuzzer's own special values; `M` is their sum.
pub const fn with_extreme_reals<const N: usize, const M: usize>(more: [f64; N]) -> [f64; M] {
    assert!(M == EXTREME_REALS.len() + N, "M is the length of both");
    let mut out = [0.0; M];
    let mut i = 0;
    while i < M {
        out[i] = if i < EXTREME_REALS.len() { EXTREME_REALS[i] } else { more[i - EXTREME_REALS.len()] };
        i += 1;
    }
    out
}

/// FNV-1a, 64 bits: the checksum that ends a serialized FMU state (core/snapshot.rs
/// documents the format), for tests that forge one.
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

pub mod boundary;
pub mod fmi3;
pub mod forge;
pub mod oracle;
