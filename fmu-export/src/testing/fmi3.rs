//! The importer side of the FMI 3.0 tests: an instance driven through a `Functions3` table
//! as an importer would, with a logger that records what the FMU says. The 3.0 logger is not
//! variadic, so it is plain Rust.

use std::ffi::{CStr, CString};
use std::ptr;

use fmi_sys::fmi3::*;

use super::{logged_text, Log, LogLine};
use crate::fmi3::functions::Functions3;

pub const OK: fmi3Status = fmi3Status_fmi3OK;
pub const WARNING: fmi3Status = fmi3Status_fmi3Warning;
pub const DISCARD: fmi3Status = fmi3Status_fmi3Discard;
pub const ERROR: fmi3Status = fmi3Status_fmi3Error;
pub const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

/// fmi3LogMessageCallback into the `Log` that `env` is.
pub unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: `env` is the Env3 an `Fmu3` owns, which outlives its instance; the FMU passes
    // NULL or NUL-terminated strings that live during this call.
    let (env, category, message) = unsafe { (&*(env as *const Env3), logged_text(category), logged_text(message)) };
    let line = LogLine { instance: String::new(), status, category, message };
    env.log.lock().unwrap_or_else(|p| p.into_inner()).push(line);
}

/// One call of fmi3IntermediateUpdateCallback, as the FMU made it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntermediateUpdate {
    pub time: f64,
    pub variable_set_requested: bool,
    pub variable_get_allowed: bool,
    pub step_finished: bool,
    pub can_return_early: bool,
}

/// fmi3IntermediateUpdateCallback into the `Env3` that `env` is; never asks for an early return.
pub unsafe extern "C" fn record_intermediate_update(
    env: fmi3InstanceEnvironment,
    time: fmi3Float64,
    variable_set_requested: fmi3Boolean,
    variable_get_allowed: fmi3Boolean,
    step_finished: fmi3Boolean,
    can_return_early: fmi3Boolean,
    early_return_requested: *mut fmi3Boolean,
    _early_return_time: *mut fmi3Float64,
) {
    // SAFETY: as in `record`; the FMU passes a writable earlyReturnRequested.
    let env = unsafe { &*(env as *const Env3) };
    let update =
        IntermediateUpdate { time, variable_set_requested, variable_get_allowed, step_finished, can_return_early };
    env.updates.lock().unwrap_or_else(|p| p.into_inner()).push(update);
    if !early_return_requested.is_null() {
        // SAFETY: not NULL, and the FMU's to write during this call.
        unsafe { *early_return_requested = false };
    }
}

/// What the importer's callbacks record: the log and the intermediate updates.
#[derive(Default)]
pub struct Env3 {
    pub log: Log,
    pub updates: std::sync::Mutex<Vec<IntermediateUpdate>>,
}

/// One 3.0 instance, freed on drop; what its callbacks record is owned here and outlives it.
pub struct Fmu3 {
    pub f: &'static Functions3,
    pub c: fmi3Instance,
    pub env: Box<Env3>,
}

macro_rules! call3 {
    ($fmu:expr, $func:ident $(, $arg:expr)*) => {{
        // SAFETY: the harness passes the pointers the FMI contract asks for: a live instance,
        // arrays of the stated lengths, writable outputs.
        unsafe { ($fmu.f.$func.expect(concat!("FUNCTIONS3 has ", stringify!($func))))($fmu.c $(, $arg)*) }
    }};
}

/// Whether to instantiate for Co-Simulation or Model Exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

impl Fmu3 {
    /// Instantiates with logging on; Err(log) if the FMU refuses, with what it logged.
    pub fn new(f: &'static Functions3, token: &str, name: &str, kind: Kind) -> Result<Fmu3, Vec<LogLine>> {
        Fmu3::with(f, token, name, kind, false)
    }

    /// As `new`, with Co-Simulation's eventModeUsed.
    pub fn with(
        f: &'static Functions3,
        token: &str,
        name: &str,
        kind: Kind,
        event_mode_used: bool,
    ) -> Result<Fmu3, Vec<LogLine>> {
        Fmu3::instantiate(f, token, name, kind, event_mode_used, false)
    }

    /// A Co-Simulation instance given an intermediate-update callback, which records into
    /// `updates()`.
    pub fn with_intermediate_update(f: &'static Functions3, token: &str, name: &str) -> Result<Fmu3, Vec<LogLine>> {
        Fmu3::instantiate(f, token, name, Kind::CoSimulation, false, true)
    }

    fn instantiate(
        f: &'static Functions3,
        token: &str,
        name: &str,
        kind: Kind,
        event_mode_used: bool,
        intermediate_update: bool,
    ) -> Result<Fmu3, Vec<LogLine>> {
        let env_box = Box::new(Env3::default());
        let env = &*env_box as *const Env3 as fmi3InstanceEnvironment;
        let (name, token) = (CString::new(name).expect("no NUL"), CString::new(token).expect("no NUL"));
        let resources = c"/opt/fmi3-boundary/resources/";
        // SAFETY: valid C strings and a logger that live during the call; the log outlives the instance.
        let c = unsafe {
            match kind {
                Kind::CoSimulation => (f.instantiate_co_simulation.expect("has it"))(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    true,
                    event_mode_used,
                    false,
                    ptr::null(),
                    0,
                    env,
                    Some(record),
                    if intermediate_update { Some(record_intermediate_update) } else { None },
                ),
                Kind::ModelExchange => (f.instantiate_model_exchange.expect("has it"))(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    true,
                    env,
                    Some(record),
                ),
            }
        };
        if c.is_null() {
            Err(env_box.log.lock().expect("not poisoned").clone())
        } else {
            Ok(Fmu3 { f, c, env: env_box })
        }
    }

    pub fn enter_init(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        call3!(self, enter_initialization_mode, false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0))
    }

    pub fn exit_init(&self) -> fmi3Status {
        call3!(self, exit_initialization_mode)
    }

    /// fmi3DoStep; the status and lastSuccessfulTime.
    pub fn step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let s = call3!(self, do_step, t, h, true, &mut event, &mut terminate, &mut early, &mut last);
        assert!(s != OK || (!event && !terminate && !early), "no events, no termination, no early return");
        (s, last)
    }

    pub fn terminate(&self) -> fmi3Status {
        call3!(self, terminate)
    }

    pub fn reset(&self) -> fmi3Status {
        call3!(self, reset)
    }

    pub fn set_f64(&self, vr: u32, x: f64) -> fmi3Status {
        call3!(self, set_float64, &vr, 1, &x, 1)
    }

    pub fn get_f64s(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = call3!(self, get_float64, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
        (s, out)
    }

    pub fn set_i64(&self, vr: u32, x: i64) -> fmi3Status {
        call3!(self, set_int64, &vr, 1, &x, 1)
    }

    pub fn get_i64(&self, vr: u32) -> (fmi3Status, i64) {
        let mut x = i64::MIN;
        (call3!(self, get_int64, &vr, 1, &mut x, 1), x)
    }

    pub fn get_bool(&self, vr: u32) -> (fmi3Status, bool) {
        let mut b = false;
        (call3!(self, get_boolean, &vr, 1, &mut b, 1), b)
    }

    pub fn get_string(&self, vr: u32) -> (fmi3Status, String) {
        let mut p: fmi3String = ptr::null();
        let s = call3!(self, get_string, &vr, 1, &mut p, 1);
        // SAFETY: with fmi3OK the FMU wrote a string that stays valid until its next call.
        let text = if s == OK && !p.is_null() {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        } else {
            String::new()
        };
        (s, text)
    }

    pub fn get_fmu_state(&self, state: &mut fmi3FMUState) -> fmi3Status {
        call3!(self, get_fmu_state, state)
    }

    // An FMU state is an opaque handle that the FMU handed out; only the FMU reads it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_fmu_state(&self, state: fmi3FMUState) -> fmi3Status {
        call3!(self, set_fmu_state, state)
    }

    pub fn free_fmu_state(&self, state: &mut fmi3FMUState) -> fmi3Status {
        call3!(self, free_fmu_state, state)
    }

    /// The serialized bytes of `state`.
    // An FMU state is an opaque handle that the FMU handed out; only the FMU reads it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, state: fmi3FMUState) -> (fmi3Status, Vec<u8>) {
        let mut size = 0usize;
        let s = call3!(self, serialized_fmu_state_size, state, &mut size);
        if s != OK {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        (call3!(self, serialize_fmu_state, state, bytes.as_mut_ptr(), size), bytes)
    }

    pub fn deserialize(&self, bytes: &[u8], state: &mut fmi3FMUState) -> fmi3Status {
        call3!(self, deserialize_fmu_state, bytes.as_ptr(), bytes.len(), state)
    }

    /// J seed (or, `adjoint`, J^T seed) of `unknowns` in `knowns`.
    pub fn derivative(&self, adjoint: bool, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![f64::NAN; if adjoint { knowns.len() } else { unknowns.len() }];
        let f = if adjoint { self.f.get_adjoint_derivative } else { self.f.get_directional_derivative };
        // SAFETY: as call3!.
        let s = unsafe {
            (f.expect("has it"))(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    /// fmi3UpdateDiscreteStates until no further update is needed, then Continuous-Time Mode.
    pub fn settle_events_then_continuous(&self) -> fmi3Status {
        loop {
            let (mut need, mut term, mut nom, mut val, mut def, mut next) = (false, false, false, false, false, 0.0);
            let s = call3!(self, update_discrete_states, &mut need, &mut term, &mut nom, &mut val, &mut def, &mut next);
            if s != OK || !need {
                break;
            }
        }
        call3!(self, enter_continuous_time_mode)
    }

    pub fn set_time(&self, t: f64) -> fmi3Status {
        call3!(self, set_time, t)
    }

    pub fn set_states(&self, x: &[f64]) -> fmi3Status {
        call3!(self, set_continuous_states, x.as_ptr(), x.len())
    }

    pub fn states(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        (call3!(self, get_continuous_states, x.as_mut_ptr(), n), x)
    }

    pub fn derivatives(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        (call3!(self, get_continuous_state_derivatives, dx.as_mut_ptr(), n), dx)
    }

    pub fn event_indicators(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut z = vec![f64::NAN; n];
        (call3!(self, get_event_indicators, z.as_mut_ptr(), n), z)
    }

    pub fn completed_integrator_step(&self) -> (fmi3Status, bool) {
        let (mut enter, mut term) = (true, true);
        let s = call3!(self, completed_integrator_step, true, &mut enter, &mut term);
        assert!(!term, "the model never asks to terminate");
        (s, enter)
    }

    pub fn number_of_states(&self) -> (fmi3Status, usize) {
        let mut n = usize::MAX;
        (call3!(self, get_number_of_continuous_states, &mut n), n)
    }

    pub fn number_of_event_indicators(&self) -> (fmi3Status, usize) {
        let mut n = usize::MAX;
        (call3!(self, get_number_of_event_indicators, &mut n), n)
    }

    /// The recorded messages.
    pub fn lines(&self) -> Vec<LogLine> {
        self.env.log.lock().expect("not poisoned").clone()
    }

    /// The recorded intermediate updates, taken out.
    pub fn take_updates(&self) -> Vec<IntermediateUpdate> {
        std::mem::take(&mut *self.env.updates.lock().expect("not poisoned"))
    }

    /// fmi3GetOutputDerivatives of `vrs`, each of order `order`.
    pub fn output_derivatives(&self, vrs: &[u32], order: i32) -> (fmi3Status, Vec<f64>) {
        let orders = vec![order; vrs.len()];
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            call3!(self, get_output_derivatives, vrs.as_ptr(), vrs.len(), orders.as_ptr(), out.as_mut_ptr(), out.len());
        (s, out)
    }

    /// Whether some error line contains `text`.
    pub fn logged_error(&self, text: &str) -> bool {
        self.lines().iter().any(|l| l.status == ERROR && l.message.contains(text))
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { (self.f.free_instance.expect("has it"))(self.c) }
    }
}
