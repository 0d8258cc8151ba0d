//! What the C functions of both FMI versions share: the one place of the panic catch and the
//! pointer checks. [`CSide`] is what a front end tells about its version (status type,
//! logger, the names its standard gives the arrays); every function here is generic over it,
//! so the functions the two versions have alike are written once, and each front end's
//! `guard` holds only what its version does differently. Nothing here names a version's C
//! types: the exports macros pass them in as the generic parameters.

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr;

use crate::core::error::{FmuResult, Severity};
use crate::core::instance::{Instance, LogSink, LogStatus};
use crate::core::logger::Category;
use crate::core::model::{FmuModel, Interface};
use crate::core::phase::{Call, Version};
use crate::core::snapshot::Snapshot;
use crate::core::table::{Value, Wire};

/// A status of either version: both standards number their statuses alike (OK 0, Warning
/// 1, Discard 2, Error 3, Fatal 4) in one C type, and each front end proves it of its own
/// constants, so the functions here return one status for both.
pub type Status = std::ffi::c_uint;

impl LogStatus {
    pub const fn status(self) -> Status {
        self as Status
    }
}

/// Whether a version's status constants, from OK to Fatal, are the numbers of [`LogStatus`].
pub const fn numbered_as_log_status(statuses: &[Status; 5]) -> bool {
    let order = [LogStatus::Ok, LogStatus::Warning, LogStatus::Discard, LogStatus::Error, LogStatus::Fatal];
    let mut i = 0;
    while i < order.len() {
        if statuses[i] != order[i].status() {
            return false;
        }
        i += 1;
    }
    true
}

fn status_of(severity: Severity) -> Status {
    match severity {
        Severity::Warning => LogStatus::Warning,
        Severity::Discard => LogStatus::Discard,
        Severity::Error => LogStatus::Error,
        Severity::Fatal => LogStatus::Fatal,
    }
    .status()
}

/// The names a version's standard gives the arguments of the array functions, for the log.
#[derive(Debug, Clone, Copy)]
pub struct ArgumentNames {
    pub value_references: &'static str,
    pub values: &'static str,
    pub continuous_states: &'static str,
    /// A derivative's unknowns, knowns, seed and sensitivity.
    pub derivative_arrays: [&'static str; 4],
    /// The function that tells the size of a serialized FMU state.
    pub serialized_size: &'static str,
}

/// One FMI version's C side, as the functions of this module need it: its call rules (the
/// [`Version`] it is), its logger, and the words its standard uses.
pub trait CSide: Version {
    type Sink: LogSink;
    const NAMES: ArgumentNames;
}

/// An instance of `M` as version `C` makes it.
pub type CInstance<M, C> = Instance<M, <C as CSide>::Sink>;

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

/// Runs `body` on the instance behind `c`: null check, state-machine check, panic catch,
/// the log line of a failure and the status, in one place for every function of both
/// versions. NULL is an error (there is no instance to log it to); a panic is fatal.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate`] for `M` and `C`, not yet freed.
pub unsafe fn call<M: FmuModel, C: CSide>(
    c: *mut c_void,
    call: Call,
    body: impl FnOnce(&mut CInstance<M, C>) -> FmuResult,
) -> Status {
    if c.is_null() {
        return status_of(Severity::Error);
    }
    // SAFETY: the caller promises that a non-NULL `c` is a live instance of this model, and
    // the master calls one function of an instance at a time (FMI 2.0 section 2.1.4, FMI
    // 3.0 section 2.1.3).
    let inst = unsafe { &mut *(c as *mut CInstance<M, C>) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        inst.trace(|| format!("{} in state {}", C::name(call), C::phase_name(inst.phase())));
        inst.check_allowed::<C>(call)?;
        body(inst)
    }));
    let severity = match outcome {
        Ok(Ok(())) => return LogStatus::Ok.status(),
        Ok(Err(problem)) => {
            let _ = catch_unwind(AssertUnwindSafe(|| inst.report::<C>(call, &problem)));
            problem.severity
        }
        Err(payload) => {
            let reason = panic_text(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fail_fatally::<C>(call, &reason)));
            Severity::Fatal
        }
    };
    status_of(severity)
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
pub unsafe fn text<'a>(p: *const c_char, what: &str) -> FmuResult<&'a str> {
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

/// What the importer asked for at instantiation, after its version's own checks: the
/// interface (or why its argument names none), the GUID or token it has, and a reason its
/// version's other arguments give to refuse.
pub struct Request<'a> {
    /// The instantiate function, for the log.
    pub function: &'a str,
    pub interface: Result<Interface, String>,
    pub token: *const c_char,
    /// The standard's name of the token argument: fmuGUID, instantiationToken.
    pub token_name: &'a str,
    pub logging_on: bool,
    pub refusal: Option<String>,
}

/// Makes an instance, or NULL with the reason in the log: the checks both versions make at
/// instantiation, in one order. `resources` reads the version's resource argument once the
/// instance is otherwise accepted, and may warn through the logger it is given.
///
/// # Safety
/// `name` and `request.token` are NULL or NUL-terminated strings valid during the call.
pub unsafe fn instantiate<M: FmuModel, C: CSide>(
    logger: C::Sink,
    name: *const c_char,
    guid: &'static str,
    request: Request,
    resources: impl FnOnce(&C::Sink, &str) -> Option<PathBuf>,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or the importer's NUL-terminated strings, by the caller's promise.
        let shown_name = unsafe { text(name, "instanceName") }.unwrap_or("");
        let refuse = |why: String| {
            logger.log(shown_name, LogStatus::Error, Category::StatusError, &format!("{}: {why}", request.function));
            ptr::null_mut()
        };
        if shown_name.is_empty() {
            return refuse("instanceName must be a non-empty UTF-8 string".into());
        }
        if let Some(why) = request.refusal {
            return refuse(why);
        }
        let interface = match request.interface {
            Ok(Interface::ModelExchange) if M::table().states.is_empty() => {
                return refuse(format!(
                    "{} is a Co-Simulation FMU only; it has no Model Exchange interface",
                    M::MODEL_NAME
                ))
            }
            Ok(interface) => interface,
            Err(why) => return refuse(why),
        };
        match unsafe { text(request.token, request.token_name) } {
            Ok(g) if g == guid => {}
            Ok(g) => {
                return refuse(format!(
                    "{} {g} does not match this binary's {guid}: the modelDescription.xml belongs to another build",
                    request.token_name
                ))
            }
            Err(e) => return refuse(e.message),
        }
        let resources = resources(&logger, shown_name);
        let instance = CInstance::<M, C>::new(shown_name, guid, interface, logger, request.logging_on, resources);
        Box::into_raw(Box::new(instance)) as *mut c_void
    }));
    made.unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` is NULL or an instance not yet freed; it is invalid afterwards.
pub unsafe fn free_instance<M: FmuModel, C: CSide>(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once, by the contract.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut CInstance<M, C>) })));
}

// SAFETY (every block of the functions below): the pointers are the master's, valid as the
// FMI function's contract says, which the caller of the function promises; `call` checks
// the instance and the slice helpers check each array.

/// # Safety
/// As `call`; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<M: FmuModel, C: CSide>(
    c: *mut c_void,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::SetDebugLogging, |i| {
            let names = slice(categories, n, "categories")?
                .iter()
                .map(|&p| text(p, "a category name"))
                .collect::<FmuResult<Vec<_>>>()?;
            i.set_debug_logging(on, &names)
        })
    }
}

/// A call that takes nothing but the instance.
///
/// # Safety
/// As `call`.
pub unsafe fn simple<M: FmuModel, C: CSide>(c: *mut c_void, which: Call) -> Status {
    unsafe {
        call::<M, C>(c, which, |i| match which {
            Call::EnterInitializationMode => i.enter_initialization_mode(),
            Call::ExitInitializationMode => i.exit_initialization_mode(),
            Call::Terminate => i.terminate(),
            Call::Reset => i.reset(),
            Call::EnterEventMode => i.enter_event_mode(),
            Call::EnterContinuousTimeMode => i.enter_continuous_time_mode(),
            Call::EnterStepMode => Err("this FMU has no Event Mode in Co-Simulation".into()),
            other => Err(format!("{other:?} is not a simple call").into()),
        })
    }
}

/// A function this FMU has but refuses: a type it has no variables of, or a capability
/// whose flag is false in modelDescription.xml.
///
/// # Safety
/// As `call`.
pub unsafe fn refused<M: FmuModel, C: CSide>(c: *mut c_void, which: Call, why: &'static str) -> Status {
    unsafe { call::<M, C>(c, which, |_| Err(why.into())) }
}

/// FMI 3.0 says every array's length twice; this FMU's variables are scalars, so they agree
/// (in 2.0 the two are one argument).
pub fn check_lengths(n_vr: usize, n_values: usize) -> FmuResult {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(format!("nValues = {n_values}, but nValueReferences = {n_vr}: every variable of this FMU is a scalar")
            .into())
    }
}

/// The value array of a getter or setter as the C call gives it: the value references and
/// the values (`P` is `*const T` for a setter, `*mut T` for a getter), with both lengths
/// (FMI 2.0 gives one, so its front end passes it twice).
#[derive(Debug, Clone, Copy)]
pub struct Values<P> {
    vr: *const u32,
    n_vr: usize,
    values: P,
    n_values: usize,
}

impl<P> Values<P> {
    pub fn new(vr: *const u32, n_vr: usize, values: P, n_values: usize) -> Self {
        Values { vr, n_vr, values, n_values }
    }

    /// # Safety
    /// `vr` holds `n_vr` elements that outlive `'a`.
    unsafe fn references<'a, C: CSide>(&self) -> FmuResult<&'a [u32]> {
        check_lengths(self.n_vr, self.n_values)?;
        unsafe { slice(self.vr, self.n_vr, C::NAMES.value_references) }
    }
}

impl<T> Values<*const T> {
    /// The value references and the values to set, checked.
    ///
    /// # Safety
    /// Both arrays hold the number of elements their lengths say, and outlive `'a`.
    pub unsafe fn read<'a, C: CSide>(&self) -> FmuResult<(&'a [u32], &'a [T])> {
        unsafe { Ok((self.references::<C>()?, slice(self.values, self.n_values, C::NAMES.values)?)) }
    }
}

impl<T> Values<*mut T> {
    /// The value references and the slots to fill, checked.
    ///
    /// # Safety
    /// Both arrays hold the number of elements their lengths say, the slots are writable
    /// and unaliased, and both outlive `'a`.
    pub unsafe fn write<'a, C: CSide>(&self) -> FmuResult<(&'a [u32], &'a mut [T])> {
        unsafe { Ok((self.references::<C>()?, slice_mut(self.values, self.n_values, C::NAMES.values)?)) }
    }
}

/// The getters of every type but String: `unwrap` takes the C value out of a table value.
///
/// # Safety
/// As `call`; the arrays of `values` hold what their lengths say.
pub unsafe fn get<M: FmuModel, C: CSide, T>(
    c: *mut c_void,
    wire: impl Wire,
    values: Values<*mut T>,
    unwrap: impl Fn(Value) -> Option<T>,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::GetValues, |i| {
            let (vr, out) = values.write::<C>()?;
            i.get(wire, vr, out, unwrap)
        })
    }
}

/// The setters of every type: `wrap` makes the table value of a C value.
///
/// # Safety
/// As `call`; the arrays of `values` hold what their lengths say.
pub unsafe fn set<M: FmuModel, C: CSide, T: Copy>(
    c: *mut c_void,
    wire: impl Wire,
    values: Values<*const T>,
    wrap: impl Fn(T) -> FmuResult<Value>,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::SetValues, |i| {
            let (vr, given) = values.read::<C>()?;
            i.set(wire, vr, given, wrap)
        })
    }
}

/// # Safety
/// As `call`; the strings written to the values stay valid until the next string getter on
/// this instance, or until it is freed.
pub unsafe fn get_string<M: FmuModel, C: CSide>(c: *mut c_void, values: Values<*mut *const c_char>) -> Status {
    unsafe {
        call::<M, C>(c, Call::GetValues, |i| {
            let (vr, out) = values.write::<C>()?;
            for (slot, s) in out.iter_mut().zip(i.get_strings(vr)?) {
                *slot = s.as_ptr();
            }
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; each string is NULL or NUL-terminated.
pub unsafe fn set_string<M: FmuModel, C: CSide>(
    c: *mut c_void,
    wire: impl Wire,
    values: Values<*const *const c_char>,
) -> Status {
    unsafe { set::<M, C, *const c_char>(c, wire, values, |p| Ok(Value::String(text(p, "the string")?.to_owned()))) }
}

/// Stores `s` in `*slot`: a new snapshot of the instance when `*slot` is NULL, else over the
/// instance's snapshot there, as the standard allows.
///
/// # Safety
/// `slot` is NULL or writable.
unsafe fn store<M: FmuModel, S: LogSink>(i: &mut Instance<M, S>, slot: *mut *mut c_void, s: Snapshot<M>) -> FmuResult {
    let slot = unsafe { out(slot, "FMUstate")? };
    if slot.is_null() {
        *slot = i.keep_snapshot(s) as *mut c_void;
    } else {
        *i.snapshot_mut(*slot as usize)? = s;
    }
    Ok(())
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMU state pointer.
pub unsafe fn get_fmu_state<M: FmuModel, C: CSide>(c: *mut c_void, state: *mut *mut c_void) -> Status {
    unsafe {
        call::<M, C>(c, Call::GetFmuState, |i| {
            let s = i.snapshot();
            store(i, state, s)
        })
    }
}

/// # Safety
/// As `call`. `state` is only compared with the instance's live snapshots, never read.
pub unsafe fn set_fmu_state<M: FmuModel, C: CSide>(c: *mut c_void, state: *mut c_void) -> Status {
    unsafe { call::<M, C>(c, Call::SetFmuState, |i| i.restore_snapshot_at(state as usize)) }
}

/// # Safety
/// As `call`; `state` is NULL or points to an FMU state pointer, which is invalid afterwards.
pub unsafe fn free_fmu_state<M: FmuModel, C: CSide>(c: *mut c_void, state: *mut *mut c_void) -> Status {
    unsafe {
        call::<M, C>(c, Call::FreeFmuState, |i| {
            let slot = out(state, "FMUstate")?;
            if !slot.is_null() {
                i.free_snapshot(*slot as usize)?;
                *slot = ptr::null_mut();
            }
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `size` is NULL or writable.
pub unsafe fn serialized_size<M: FmuModel, C: CSide>(c: *mut c_void, state: *mut c_void, size: *mut usize) -> Status {
    unsafe {
        call::<M, C>(c, Call::SerializeFmuState, |i| {
            let guid = i.guid();
            let n = i.snapshot_mut(state as usize)?.serialize(guid)?.len();
            *out(size, "size")? = n;
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes.
pub unsafe fn serialize<M: FmuModel, C: CSide>(
    c: *mut c_void,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::SerializeFmuState, |i| {
            let guid = i.guid();
            let data = i.snapshot_mut(state as usize)?.serialize(guid)?;
            let target = slice_mut(bytes, size, "serializedState")?;
            if target.len() < data.len() {
                return Err(format!(
                    "serializedState has {size} bytes; {} asked for {}",
                    C::NAMES.serialized_size,
                    data.len()
                )
                .into());
            }
            target[..data.len()].copy_from_slice(&data);
            Ok(())
        })
    }
}

/// # Safety
/// As `call`; `bytes` holds `size` bytes; `state` is NULL or points to an FMU state pointer.
pub unsafe fn deserialize<M: FmuModel, C: CSide>(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::DeserializeFmuState, |i| {
            let s = Snapshot::<M>::deserialize(slice(bytes, size, "serializedState")?, i.guid())?;
            store(i, state, s)
        })
    }
}

/// Directional (J seed) or adjoint (J^T seed) derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivative {
    Directional,
    Adjoint,
}

/// The lengths of a derivative call's arrays: FMI 3.0 gives the seed's and the
/// sensitivity's apart; in 2.0 they are those of the knowns and the unknowns.
#[derive(Debug, Clone, Copy)]
pub struct DerivativeLengths {
    pub unknowns: usize,
    pub knowns: usize,
    pub seed: usize,
    pub sensitivity: usize,
}

/// # Safety
/// As `call`; each array holds the number of elements `n` says.
pub unsafe fn get_derivative<M: FmuModel, C: CSide>(
    c: *mut c_void,
    which: Derivative,
    unknowns: *const u32,
    knowns: *const u32,
    seed: *const f64,
    sensitivity: *mut f64,
    n: DerivativeLengths,
) -> Status {
    let (func, seed_len, sensitivity_len) = match which {
        Derivative::Directional => (Call::GetDirectionalDerivative, n.knowns, n.unknowns),
        Derivative::Adjoint => (Call::GetAdjointDerivative, n.unknowns, n.knowns),
    };
    let [unknowns_name, knowns_name, seed_name, sensitivity_name] = C::NAMES.derivative_arrays;
    unsafe {
        call::<M, C>(c, func, |i| {
            if n.seed != seed_len || n.sensitivity != sensitivity_len {
                return Err(format!(
                    "nSeed = {} and nSensitivity = {}, but they must be {seed_len} and {sensitivity_len} (every variable of this FMU is a scalar)",
                    n.seed, n.sensitivity
                )
                .into());
            }
            let (unknowns, knowns) =
                (slice(unknowns, n.unknowns, unknowns_name)?, slice(knowns, n.knowns, knowns_name)?);
            let (seed, sensitivity) =
                (slice(seed, n.seed, seed_name)?, slice_mut(sensitivity, n.sensitivity, sensitivity_name)?);
            match which {
                Derivative::Directional => i.directional_derivative(unknowns, knowns, seed, sensitivity),
                Derivative::Adjoint => i.adjoint_derivative(unknowns, knowns, seed, sensitivity),
            }
        })
    }
}

/// # Safety
/// As `call`; both flags are NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel, C: CSide, B: From<bool>>(
    c: *mut c_void,
    enter_event_mode: *mut B,
    terminate: *mut B,
) -> Status {
    unsafe {
        call::<M, C>(c, Call::CompletedIntegratorStep, |i| {
            let (enter, terminate) = (out(enter_event_mode, "enterEventMode")?, out(terminate, "terminateSimulation")?);
            *enter = i.completed_integrator_step()?.into();
            *terminate = false.into();
            Ok(())
        })
    }
}

/// # Safety
/// As `call`.
pub unsafe fn set_time<M: FmuModel, C: CSide>(c: *mut c_void, time: f64) -> Status {
    unsafe { call::<M, C>(c, Call::SetTime, |i| i.set_time(time)) }
}

/// # Safety
/// As `call`; `x` holds `nx` elements.
pub unsafe fn set_continuous_states<M: FmuModel, C: CSide>(c: *mut c_void, x: *const f64, nx: usize) -> Status {
    unsafe {
        call::<M, C>(c, Call::SetContinuousStates, |i| {
            i.set_continuous_states(slice(x, nx, C::NAMES.continuous_states)?)
        })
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

/// # Safety
/// As `call`; `values` holds `n` elements.
pub unsafe fn get_state_vector<M: FmuModel, C: CSide>(
    c: *mut c_void,
    which: StateVector,
    values: *mut f64,
    n: usize,
) -> Status {
    let func = match which {
        StateVector::States => Call::GetContinuousStates,
        StateVector::Derivatives => Call::GetDerivatives,
        StateVector::Nominals => Call::GetNominals,
        StateVector::EventIndicators => Call::GetEventIndicators,
    };
    unsafe {
        call::<M, C>(c, func, |i| {
            let values = slice_mut(values, n, "the output array")?;
            match which {
                StateVector::States => i.continuous_states(values),
                StateVector::Derivatives => i.derivatives(values),
                StateVector::Nominals => i.nominals(values),
                StateVector::EventIndicators => i.event_indicators(values),
            }
        })
    }
}
