//! What the C functions of both FMI versions share, the one place of the panic catch and the
//! pointer checks: `run` (null check, state-machine check, panic catch, the log line of a
//! failure), C arrays and strings as slices and text, and the FMU-state and Model Exchange
//! vector functions behind their checks. Each front end's `guard` maps the outcome to its
//! own status type; nothing here knows a version's C types but through generics.

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::core::error::{FmuResult, Severity};
use crate::core::instance::{Instance, LogSink};
use crate::core::model::FmuModel;
use crate::core::phase::ApiFunction;
use crate::core::snapshot::Snapshot;

/// Text without interior NUL bytes, which would silently cut a C string short.
pub fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).expect("NUL bytes were replaced")
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_owned()
    }
}

/// The version-neutral part of every call of either FMI version: null check, state-machine
/// check, panic catch and the log line of a failure; the version maps the outcome to its
/// status type. NULL is an error (there is no instance to log it to); a panic is fatal.
///
/// # Safety
/// `c` is NULL or a pointer to a live `Instance<M, S>` made by the same version's instantiate.
pub unsafe fn run<M: FmuModel, S: LogSink, F: ApiFunction>(
    c: *mut std::ffi::c_void,
    func: F,
    body: impl FnOnce(&mut Instance<M, S>) -> FmuResult,
) -> Result<(), Severity> {
    if c.is_null() {
        return Err(Severity::Error);
    }
    // SAFETY: the caller promises that a non-NULL `c` is a live instance of this model, and
    // the master calls one function of an instance at a time (FMI 2.0 section 2.1.4).
    let inst = unsafe { &mut *(c as *mut Instance<M, S>) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        inst.trace(|| format!("{} in state {}", func.name(), F::phase_name(inst.phase())));
        inst.check_allowed(func)?;
        body(inst)
    }));
    match outcome {
        Ok(Ok(())) => Ok(()),
        Ok(Err(problem)) => {
            let _ = catch_unwind(AssertUnwindSafe(|| inst.report(func, &problem)));
            Err(problem.severity)
        }
        Err(payload) => {
            let reason = panic_text(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fail_fatally(func, &reason)));
            Err(Severity::Fatal)
        }
    }
}

/// A C array as a slice; NULL is accepted only for an empty array.
///
/// # Safety
/// A non-NULL `p` points to `n` initialised elements that outlive `'a`.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> FmuResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but its length is {n}").into());
    }
    if n.checked_mul(std::mem::size_of::<T>()).is_none_or(|b| b > isize::MAX as usize) {
        return Err(format!("{what} has an impossible length {n}").into());
    }
    // SAFETY: non-NULL, a length that fits in an allocation, and the caller's promise.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// As `slice`, and the elements are writable and not aliased during `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> FmuResult<&'a mut [T]> {
    // SAFETY: the same contract, checked by `slice` first.
    unsafe { slice(p as *const T, n, what)? };
    // SAFETY: checked above; writable and unaliased by the caller's promise.
    Ok(if n == 0 { &mut [] } else { unsafe { std::slice::from_raw_parts_mut(p, n) } })
}

/// # Safety
/// A non-NULL `p` is a NUL-terminated string that outlives `'a`.
pub unsafe fn text<'a>(p: *const std::ffi::c_char, what: &str) -> FmuResult<&'a str> {
    if p.is_null() {
        return Err(format!("{what} is NULL").into());
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's promise.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| format!("{what} is not valid UTF-8").into())
}

/// # Safety
/// A non-NULL `p` is writable and unaliased during `'a`.
pub unsafe fn out<'a, T>(p: *mut T, what: &str) -> FmuResult<&'a mut T> {
    // SAFETY: `as_mut` checks NULL; the rest is the caller's promise.
    unsafe { p.as_mut() }.ok_or_else(|| format!("{what} is NULL").into())
}

/// Stores `s` in `*slot`: a new snapshot of the instance when `*slot` is NULL, else over the
/// instance's snapshot there, as the standard allows.
///
/// # Safety
/// `slot` is NULL or writable.
pub unsafe fn store<M: FmuModel, S: LogSink>(
    i: &mut Instance<M, S>,
    slot: *mut *mut std::ffi::c_void,
    s: Snapshot<M>,
) -> FmuResult {
    let slot = unsafe { out(slot, "FMUstate")? };
    if slot.is_null() {
        *slot = i.keep_snapshot(s) as *mut std::ffi::c_void;
    } else {
        *i.snapshot_mut(*slot as usize)? = s;
    }
    Ok(())
}

/// The FMU-state functions of both versions, behind their null and length checks.
pub mod fmu_state {
    use std::ffi::c_void;
    use std::ptr;

    use super::{out, slice, slice_mut, store};
    use crate::core::error::FmuResult;
    use crate::core::instance::{Instance, LogSink};
    use crate::core::model::FmuModel;
    use crate::core::snapshot::Snapshot;

    /// # Safety
    /// `state` is NULL or points to an FMUstate pointer.
    pub unsafe fn get<M: FmuModel, S: LogSink>(i: &mut Instance<M, S>, state: *mut *mut c_void) -> FmuResult {
        let s = i.snapshot();
        unsafe { store(i, state, s) }
    }

    /// # Safety
    /// `state` is NULL or points to an FMUstate pointer, which is invalid afterwards.
    pub unsafe fn free<M: FmuModel, S: LogSink>(i: &mut Instance<M, S>, state: *mut *mut c_void) -> FmuResult {
        let slot = unsafe { out(state, "FMUstate")? };
        if !slot.is_null() {
            i.free_snapshot(*slot as usize)?;
            *slot = ptr::null_mut();
        }
        Ok(())
    }

    /// # Safety
    /// `size` is NULL or writable.
    pub unsafe fn size<M: FmuModel, S: LogSink>(
        i: &mut Instance<M, S>,
        state: *mut c_void,
        size: *mut usize,
    ) -> FmuResult {
        let guid = i.guid();
        let n = i.snapshot_mut(state as usize)?.serialize(guid)?.len();
        *unsafe { out(size, "size")? } = n;
        Ok(())
    }

    /// # Safety
    /// `bytes` holds `size` bytes; `size_function` names the version's size query.
    pub unsafe fn serialize<M: FmuModel, S: LogSink>(
        i: &mut Instance<M, S>,
        state: *mut c_void,
        bytes: *mut u8,
        size: usize,
        size_function: &str,
    ) -> FmuResult {
        let guid = i.guid();
        let data = i.snapshot_mut(state as usize)?.serialize(guid)?;
        let target = unsafe { slice_mut(bytes, size, "serializedState")? };
        if target.len() < data.len() {
            return Err(format!("serializedState has {size} bytes; {size_function} asked for {}", data.len()).into());
        }
        target[..data.len()].copy_from_slice(&data);
        Ok(())
    }

    /// # Safety
    /// `bytes` holds `size` bytes; `state` is NULL or points to an FMUstate pointer.
    pub unsafe fn deserialize<M: FmuModel, S: LogSink>(
        i: &mut Instance<M, S>,
        bytes: *const u8,
        size: usize,
        state: *mut *mut c_void,
    ) -> FmuResult {
        let s = Snapshot::<M>::deserialize(unsafe { slice(bytes, size, "serializedState")? }, i.guid())?;
        unsafe { store(i, state, s) }
    }
}

/// The Model Exchange functions that fill a vector of Reals.
#[derive(Debug, Clone, Copy)]
pub enum StateVector {
    States,
    Derivatives,
    Nominals,
    EventIndicators,
}

/// Fills one of the Model Exchange vectors, for either version.
///
/// # Safety
/// `values` holds `n` writable elements.
pub unsafe fn state_vector<M: FmuModel, S: LogSink>(
    i: &mut Instance<M, S>,
    which: StateVector,
    values: *mut f64,
    n: usize,
) -> FmuResult {
    let values = unsafe { slice_mut(values, n, "the output array")? };
    match which {
        StateVector::States => i.continuous_states(values),
        StateVector::Derivatives => i.derivatives(values),
        StateVector::Nominals => i.nominals(values),
        StateVector::EventIndicators => i.event_indicators(values),
    }
}
