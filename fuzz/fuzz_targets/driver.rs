//! FMI 2.0's side of the call-sequence driver (calls.rs) of `calls_chassis` and
//! `calls_generator`: the FMI 2.0 calls that libFuzzer's bytes become, through the FMU's table
//! of function pointers (exactly the C ABI a master uses), in any order and in any phase:
//! instantiation with every argument wrong, fmi2SetupExperiment, the four value types, the
//! status functions, the input and output derivatives, and Model Exchange's calls.
//!
//! Besides what calls.rs checks of every call: every fmi2Error of an instance with a logger
//! is explained by an error line naming the instance, and no line names another.

use std::ffi::CString;
use std::ptr;

use crate::args::{
    name_choice, null_or, state_op, Count, Gets, Logging, Reals, SetStates, SetTime, Start, StateCall, Steps, Strings,
    Time, Vector, Vr, F,
};
use crate::calls::{self, call, Inst, Side, Status};
use fmi_sys::fmi2::*;
use fmu_export::fmi2::functions::Functions;
use fmu_export::testing::oracle::{Version, ERROR, OK, WARNING};
use fmu_export::testing::{callbacks, event_info, Log};
use fmu_export::Interface;
use libfuzzer_sys::arbitrary::{self, Arbitrary};

pub type Fmu = calls::Fmu<Functions>;
pub type Driver<'a> = calls::Driver<'a, V2>;

#[derive(Arbitrary, Debug)]
pub enum Op {
    Instantiate {
        slot: u8,
        kind: u8,
        guid: u8,
        name: u8,
        location: u8,
        callbacks: u8,
        logging: bool,
    },
    Free(u8),
    SetDebugLogging(Logging),
    Setup(Start),
    EnterInit(u8),
    ExitInit(u8),
    Terminate(u8),
    Reset(u8),
    /// Setup from 0, initialization: the quick way into a running simulation.
    Initialize(u8),
    GetReal {
        slot: u8,
        vrs: Vec<Vr>,
        count: Count,
        null_vrs: bool,
        null_values: bool,
    },
    SetReal(Reals),
    GetInteger(Gets),
    SetInteger {
        slot: u8,
        values: Vec<(Vr, i32)>,
        count: Count,
    },
    GetBoolean(Gets),
    SetBoolean {
        slot: u8,
        values: Vec<(Vr, i32)>,
        count: Count,
    },
    GetString(Gets),
    SetString(Strings),
    DoStep {
        slot: u8,
        current: Time,
        h: F,
    },
    Run(Steps),
    GetStatus {
        slot: u8,
        which: u8,
        kind: u32,
        null: bool,
    },
    CancelStep(u8),
    InputDerivatives {
        slot: u8,
        values: Vec<(Vr, i32, F)>,
        count: Count,
        get: bool,
    },
    Directional {
        slot: u8,
        unknowns: Vec<Vr>,
        knowns: Vec<(Vr, F)>,
        count: Count,
    },
    State(StateCall),
    EnterEventMode(u8),
    NewDiscreteStates {
        slot: u8,
        null: bool,
    },
    EnterContinuousTimeMode(u8),
    CompletedIntegratorStep {
        slot: u8,
        prior: bool,
        null: bool,
    },
    SetTime(SetTime),
    SetStates(SetStates),
    GetVector(Vector),
}

/// What a 2.0 instance keeps of its logger.
pub struct Logged {
    name: String,
    /// Whether the importer gave a logger: then every fmi2Error must be logged.
    logged: bool,
    log: Box<Log>,
}

/// FMI 2.0, as the driver drives it.
pub struct V2;

impl Side for V2 {
    const VERSION: Version = Version::Fmi2;
    type Functions = Functions;
    type Op = Op;
    type Own = Logged;

    fn set_string(d: &Driver<'_>, slot: u8, vrs: *mut u32, n: usize, values: *mut fmi2String) -> Status {
        // SAFETY: a live instance or NULL, arrays of at least `n` or NULL.
        unsafe { (d.fmu.f.set_string.expect("set_string"))(d.c(slot), vrs, n, values) }
    }

    fn check_log(slots: &mut [Option<Inst<V2>>; 3], i: usize, what: &str, status: Status) {
        let Some(inst) = slots[i].as_mut() else { return };
        let own = &inst.own;
        let mut log = own.log.lock().unwrap_or_else(|p| p.into_inner());
        if own.logged && status == ERROR {
            assert!(
                log.iter().any(|l| l.status == ERROR && l.instance == own.name && !l.message.is_empty()),
                "{what}: fmi2Error without an error line of {}: {log:?}",
                own.name
            );
        }
        assert!(log.iter().all(|l| l.instance == own.name), "{what}: a line of another instance: {log:?}");
        log.clear();
    }

    fn set_reals(d: &Driver<'_>, slot: u8, vrs: *const u32, n: usize, values: *const f64) -> Status {
        // SAFETY: a live instance or NULL, arrays of at least `n` or NULL.
        unsafe { (d.fmu.f.set_real.expect("set_real"))(d.c(slot), vrs, n, values) }
    }

    fn do_step(d: &mut Driver<'_>, slot: u8, t: f64, h: f64, _nulls: u8) {
        // SAFETY: a live instance or NULL.
        let s = unsafe { (d.fmu.f.do_step.expect("do_step"))(d.c(slot), t, h, 1) };
        if s == OK || s == WARNING {
            if let Some(inst) = d.inst(slot) {
                inst.time = t + h;
            }
        }
        d.check(slot, "fmi2DoStep", s, &[]);
    }

    fn restored(d: &mut Driver<'_>, slot: u8) {
        let mut t = f64::NAN;
        let get = d.fmu.f.get_real_status.expect("fmi2GetRealStatus");
        // SAFETY: a live instance or NULL, and a writable Real.
        let s = unsafe { get(d.c(slot), fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        d.restored_time(slot, "fmi2GetRealStatus", s, t);
    }

    fn op(d: &mut Driver<'_>, op: &Op) {
        let f = d.fmu.f;
        match op {
            Op::Instantiate { slot, kind, guid, name, location, callbacks: cb, logging } => {
                d.release(*slot);
                d.made += 1;
                let choice = name_choice(*name);
                let name = format!("fuzz-{}", d.made);
                let c_name = CString::new(name.clone()).unwrap();
                let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
                let log = Box::new(Log::default());
                let functions = callbacks(&*log);
                let no_logger = fmi2CallbackFunctions { logger: None, ..functions };
                let kinds = [fmi2Type_fmi2CoSimulation, fmi2Type_fmi2ModelExchange, 7];
                let c = call!(
                    f,
                    instantiate,
                    match choice {
                        0 => c_name.as_ptr(),
                        1 => c"".as_ptr(),
                        _ => ptr::null(),
                    },
                    kinds[*kind as usize % 3],
                    match guid % 4 {
                        0 | 1 => d.fmu.declared.token.as_ptr(),
                        2 => wrong.as_ptr(),
                        _ => ptr::null(),
                    },
                    match location % 3 {
                        0 => c"file:///tmp".as_ptr(),
                        1 => c"http://nowhere/%zz".as_ptr(),
                        _ => ptr::null(),
                    },
                    match cb % 4 {
                        0 | 1 => &functions,
                        2 => &no_logger,
                        _ => ptr::null(),
                    },
                    0,
                    *logging as fmi2Boolean
                );
                if !c.is_null() {
                    let named = if choice == 0 { name } else { String::new() };
                    let logged = cb % 4 < 2;
                    let interface = if *kind % 3 == 1 { Interface::ModelExchange } else { Interface::CoSimulation };
                    d.put(*slot, Some(Inst::new(c, interface, Logged { name: named, logged, log })));
                }
            }
            Op::Free(slot) => d.free(*slot),
            Op::SetDebugLogging(Logging { slot, on, categories, count }) => {
                let names = [c"logEvents", c"logStatusWarning", c"logStatusError", c"logAll", c"nonsense", c"\xff\xfe"];
                let mut ptrs: Vec<fmi2String> = categories
                    .iter()
                    .map(|k| if *k as usize % 8 >= names.len() { ptr::null() } else { names[*k as usize % 8].as_ptr() })
                    .collect();
                let (n, null) = count.of(ptrs.len());
                let s = call!(f, set_debug_logging, d.c(*slot), *on as fmi2Boolean, n, null_or(null, &mut ptrs));
                d.check(*slot, "fmi2SetDebugLogging", s, &[]);
            }
            Op::Setup(Start { slot, tolerance, start, stop }) => {
                let s = call!(
                    f,
                    setup_experiment,
                    d.c(*slot),
                    tolerance.is_some() as fmi2Boolean,
                    tolerance.map_or(0.0, F::get),
                    start.get(),
                    stop.is_some() as fmi2Boolean,
                    stop.map_or(0.0, F::get)
                );
                if s == OK {
                    if let Some(inst) = d.inst(*slot) {
                        inst.time = start.get();
                    }
                }
                d.check(*slot, "fmi2SetupExperiment", s, &[]);
            }
            Op::EnterInit(slot) => {
                d.simple(*slot, "fmi2EnterInitializationMode", f.enter_initialization_mode);
            }
            Op::ExitInit(slot) => {
                d.simple(*slot, "fmi2ExitInitializationMode", f.exit_initialization_mode);
            }
            Op::Terminate(slot) => {
                d.simple(*slot, "fmi2Terminate", f.terminate);
            }
            Op::Reset(slot) => {
                if let Some(inst) = d.inst(*slot) {
                    inst.time = 0.0;
                }
                d.simple(*slot, "fmi2Reset", f.reset);
            }
            Op::Initialize(slot) => {
                let c = d.c(*slot);
                let s = call!(f, setup_experiment, c, 0, 0.0, 0.0, 0, 0.0);
                if s == OK {
                    if let Some(inst) = d.inst(*slot) {
                        inst.time = 0.0;
                    }
                }
                d.check(*slot, "fmi2SetupExperiment", s, &[]);
                let s = call!(f, enter_initialization_mode, c);
                d.check(*slot, "fmi2EnterInitializationMode", s, &[]);
                let s = call!(f, exit_initialization_mode, c);
                d.check(*slot, "fmi2ExitInitializationMode", s, &[]);
            }
            Op::GetReal { slot, vrs, count, null_vrs, null_values } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0.0; v.len().max(n.min(8))];
                let s = call!(
                    f,
                    get_real,
                    d.c(*slot),
                    null_or(null || *null_vrs, &mut v),
                    n,
                    null_or(null || *null_values, &mut out)
                );
                let handed = if null || *null_values { &[][..] } else { &out[..n.min(out.len())] };
                d.check(*slot, "fmi2GetReal", s, handed);
            }
            Op::SetReal(reals) => d.set_reals(reals),
            Op::GetInteger(Gets { slot, vrs, count }) | Op::GetBoolean(Gets { slot, vrs, count }) => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0 as fmi2Integer; v.len()];
                let s = if matches!(op, Op::GetInteger(_)) {
                    call!(f, get_integer, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out))
                } else {
                    call!(f, get_boolean, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out))
                };
                d.check(*slot, "fmi2GetInteger/Boolean", s, &[]);
            }
            Op::SetInteger { slot, values, count } | Op::SetBoolean { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| d.vr(*r)).collect();
                let mut x: Vec<fmi2Integer> = values.iter().map(|(_, x)| *x).collect();
                let (n, null) = count.of(v.len());
                let s = if matches!(op, Op::SetInteger { .. }) {
                    call!(f, set_integer, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x))
                } else {
                    call!(f, set_boolean, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x))
                };
                d.check(*slot, "fmi2SetInteger/Boolean", s, &[]);
            }
            Op::GetString(Gets { slot, vrs, count }) => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out: Vec<fmi2String> = vec![ptr::null(); v.len()];
                let s = call!(f, get_string, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out));
                d.check(*slot, "fmi2GetString", s, &[]);
            }
            Op::SetString(Strings { slot, values, count }) => d.set_strings(*slot, values, *count),
            Op::DoStep { slot, current, h } => d.step(*slot, *current, h.get(), 0),
            Op::Run(Steps { slot, steps, h, input: delta }) => d.run_steps(*slot, *steps, *h, *delta),
            Op::GetStatus { slot, which, kind, null } => {
                let c = d.c(*slot);
                let (mut status, mut real, mut int, mut b, mut text) =
                    (0 as fmi2Status, 0.0, 0 as fmi2Integer, 0 as fmi2Boolean, ptr::null());
                let s = match which % 5 {
                    0 => {
                        call!(
                            f,
                            get_status,
                            c,
                            *kind as fmi2StatusKind,
                            if *null { ptr::null_mut() } else { &mut status }
                        )
                    }
                    1 => call!(
                        f,
                        get_real_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut real }
                    ),
                    2 => call!(
                        f,
                        get_integer_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut int }
                    ),
                    3 => call!(
                        f,
                        get_boolean_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut b }
                    ),
                    _ => call!(
                        f,
                        get_string_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut text }
                    ),
                };
                let handed = [real];
                d.check(*slot, "fmi2GetXXXStatus", s, if which % 5 == 1 { &handed[..] } else { &[] });
            }
            Op::CancelStep(slot) => {
                d.simple(*slot, "fmi2CancelStep", f.cancel_step);
            }
            Op::InputDerivatives { slot, values, count, get } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _, _)| d.vr(*r)).collect();
                let mut orders: Vec<fmi2Integer> = values.iter().map(|(_, k, _)| *k).collect();
                let mut x: Vec<f64> = values.iter().map(|(_, _, x)| x.get()).collect();
                let (n, null) = count.of(v.len());
                let c = d.c(*slot);
                let s = if *get {
                    call!(
                        f,
                        get_real_output_derivatives,
                        c,
                        null_or(null, &mut v),
                        n,
                        null_or(null, &mut orders),
                        null_or(null, &mut x)
                    )
                } else {
                    call!(
                        f,
                        set_real_input_derivatives,
                        c,
                        null_or(null, &mut v),
                        n,
                        null_or(null, &mut orders),
                        null_or(null, &mut x)
                    )
                };
                d.check(*slot, "fmi2Set/GetReal(In|Out)putDerivatives", s, &[]);
            }
            Op::Directional { slot, unknowns, knowns, count } => {
                let mut u: Vec<u32> = unknowns.iter().map(|r| d.vr(*r)).collect();
                let mut k: Vec<u32> = knowns.iter().map(|(r, _)| d.vr(*r)).collect();
                let mut seed: Vec<f64> = knowns.iter().map(|(_, x)| x.get()).collect();
                let (nk, null) = count.of(k.len());
                let mut out = vec![0.0; u.len()];
                let s = call!(
                    f,
                    get_directional_derivative,
                    d.c(*slot),
                    u.as_mut_ptr(),
                    u.len(),
                    null_or(null, &mut k),
                    nk,
                    null_or(null, &mut seed),
                    out.as_mut_ptr()
                );
                d.check(*slot, "fmi2GetDirectionalDerivative", s, &out);
            }
            Op::State(StateCall { slot, op }) => state_op(d, *slot, op),
            Op::EnterEventMode(slot) => {
                d.simple(*slot, "fmi2EnterEventMode", f.enter_event_mode);
            }
            Op::NewDiscreteStates { slot, null } => {
                let mut info = event_info();
                let s = call!(f, new_discrete_states, d.c(*slot), if *null { ptr::null_mut() } else { &mut info });
                d.check(*slot, "fmi2NewDiscreteStates", s, &[]);
            }
            Op::EnterContinuousTimeMode(slot) => {
                d.simple(*slot, "fmi2EnterContinuousTimeMode", f.enter_continuous_time_mode);
            }
            Op::CompletedIntegratorStep { slot, prior, null } => {
                let (mut enter, mut stop) = (0 as fmi2Boolean, 0 as fmi2Boolean);
                let s = if *null {
                    call!(
                        f,
                        completed_integrator_step,
                        d.c(*slot),
                        *prior as fmi2Boolean,
                        ptr::null_mut(),
                        ptr::null_mut()
                    )
                } else {
                    call!(f, completed_integrator_step, d.c(*slot), *prior as fmi2Boolean, &mut enter, &mut stop)
                };
                d.check(*slot, "fmi2CompletedIntegratorStep", s, &[]);
            }
            Op::SetTime(SetTime { slot, t }) => d.set_time(*slot, *t),
            Op::SetStates(SetStates { slot, values, count }) => d.set_states(*slot, values, *count),
            Op::GetVector(Vector { slot, which, count, null }) => d.get_vector(*slot, *which, *count, *null),
        }
    }
}
