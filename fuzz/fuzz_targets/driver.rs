//! The call-sequence driver shared by `calls_chassis` and `calls_generator`: libFuzzer's bytes
//! become a sequence of FMI 2.0 calls (through the FMU's table of function pointers, exactly
//! the C ABI a master uses) on three instance slots, with arbitrary arguments: value
//! references known and unknown, counts that match, are 0, are larger than the arrays (with
//! NULL arrays only: a master that lies about a non-NULL array's length is outside any
//! contract), NaN and the infinities, NULL pointers, FMU states that are NULL, foreign, freed
//! or not states at all, serialized bytes mutated with and without a recomputed checksum,
//! calls in any order and in any phase.
//!
//! It checks what must hold whatever the arguments: nothing panics (libFuzzer's panic hook
//! aborts even inside the boundary's catch_unwind), no status is fmi2Fatal (the fuzz build
//! has no panic hook) or not a status at all, every fmi2Error of an instance with a logger is
//! explained by an error line naming the instance, and every Real handed out with fmi2OK or
//! fmi2Warning is finite; and, from the state machines of the standard as the layer's testing
//! rules give them (`fmu_export::testing::rules`, the proptest fuzzer's oracle too), that a
//! call the standard does not allow in the instance's state returns fmi2Error. The driver
//! follows each instance's state through the statuses; after fmi2SetFMUstate it no longer
//! knows it (the snapshot's state) until fmi2Reset or a new instance.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CString};
use std::ptr;

use crate::args::{
    name_choice, null_or, state_op, states_arg, time_arg, vector_arg, Budget, Count, StateArg, StateCalls, StateNames,
    StateOp, StatePtr, States, Time, Vr, F,
};
use fmu_export::fmi2::functions::Functions;
use fmu_export::testing::rules::{self, Call, State};
use fmu_export::testing::{callbacks, Log};
use fmu_export::{FmuModel, Interface};
use fmi_sys::fmi2::*;
use libfuzzer_sys::arbitrary::{self, Arbitrary};

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// What the target knows of its FMU, as a master knows it from modelDescription.xml.
pub struct Fmu {
    pub f: &'static Functions,
    pub guid: CString,
    pub vrs: Vec<u32>,
    /// The Real input a run of steps sets before each step, if the FMU has one.
    pub input: Option<u32>,
    pub states: usize,
    pub event_indicators: usize,
}

impl Fmu {
    pub fn of<M: FmuModel>(f: &'static Functions, input: Option<&str>) -> Fmu {
        let table = M::table();
        Fmu {
            f,
            guid: CString::new(fmu_export::fmi2::description::guid::<M>()).unwrap(),
            vrs: table.variables.iter().map(|v| v.vr).collect(),
            input: input.map(|name| table.variables.iter().find(|v| v.name == name).expect("the input").vr),
            states: table.states.len(),
            event_indicators: M::EVENT_INDICATORS,
        }
    }
}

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
    SetDebugLogging {
        slot: u8,
        on: bool,
        categories: Vec<u8>,
        count: Count,
    },
    Setup {
        slot: u8,
        tolerance: Option<F>,
        start: F,
        stop: Option<F>,
    },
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
    SetReal {
        slot: u8,
        values: Vec<(Vr, F)>,
        count: Count,
        null_vrs: bool,
        null_values: bool,
    },
    GetInteger {
        slot: u8,
        vrs: Vec<Vr>,
        count: Count,
    },
    SetInteger {
        slot: u8,
        values: Vec<(Vr, i32)>,
        count: Count,
    },
    GetBoolean {
        slot: u8,
        vrs: Vec<Vr>,
        count: Count,
    },
    SetBoolean {
        slot: u8,
        values: Vec<(Vr, i32)>,
        count: Count,
    },
    GetString {
        slot: u8,
        vrs: Vec<Vr>,
        count: Count,
    },
    SetString {
        slot: u8,
        values: Vec<(Vr, Option<Vec<u8>>)>,
        count: Count,
    },
    DoStep {
        slot: u8,
        current: Time,
        h: F,
    },
    Run {
        slot: u8,
        steps: u8,
        h: F,
        delta: F,
    },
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
    State {
        slot: u8,
        op: StateOp,
    },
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
    SetTime {
        slot: u8,
        t: Time,
    },
    SetStates {
        slot: u8,
        values: Vec<F>,
        count: Count,
    },
    GetVector {
        slot: u8,
        which: u8,
        count: Count,
        null: bool,
    },
}

struct Inst {
    c: fmi2Component,
    name: String,
    /// Whether the importer gave a logger: then every fmi2Error must be logged.
    logged: bool,
    log: Box<Log>,
    time: f64,
    held: Vec<fmi2FMUstate>,
    interface: Interface,
    /// Where the instance is in its state machine, if the driver knows.
    state: Option<State>,
}

pub struct Driver<'a> {
    fmu: &'a Fmu,
    slots: [Option<Inst>; 3],
    states: States,
    names: u64,
    budget: Budget,
}

impl<'a> Driver<'a> {
    pub fn new(fmu: &'a Fmu) -> Self {
        Driver { fmu, slots: [None, None, None], states: States::default(), names: 0, budget: Budget::default() }
    }

    fn c(&self, slot: u8) -> fmi2Component {
        self.slots[slot as usize % 3].as_ref().map_or(ptr::null_mut(), |i| i.c)
    }

    fn vr(&self, v: Vr) -> u32 {
        v.get(&self.fmu.vrs)
    }

    fn state(&self, slot: u8, s: StateArg) -> fmi2FMUstate {
        let held = |k: usize| self.slots[k % 3].as_ref().map(|o| &o.held[..]);
        self.states.pick(s, held(slot as usize), held(slot as usize + 1))
    }

    /// The checks every call's outcome must pass.
    fn check(&mut self, slot: u8, what: &str, status: fmi2Status, reals: &[f64]) {
        assert!(status <= FATAL, "{what}: {status} is not an fmi2Status");
        assert_ne!(status, FATAL, "{what}: fmi2Fatal without the panic hook");
        if status == OK || status == WARNING {
            assert!(reals.iter().all(|x| x.is_finite()), "{what}: a Real handed out with status {status}: {reals:?}");
        }
        if let Some(inst) = self.slots[slot as usize % 3].as_mut() {
            let call = Call::of_function(what);
            if let (Some(c), Some(state)) = (call, inst.state) {
                assert!(
                    rules::allowed(inst.interface, c, state) || status == ERROR,
                    "{what} in state {state:?} of a {:?} instance returned {status}: the standard does not allow it there",
                    inst.interface
                );
            }
            inst.state = if what == "fmi2SetFMUstate" && status <= WARNING {
                None
            } else {
                rules::after(inst.interface, call, inst.state, status)
            };
            let mut log = inst.log.lock().unwrap_or_else(|p| p.into_inner());
            if inst.logged && status == ERROR {
                assert!(
                    log.iter().any(|l| l.status == ERROR && l.instance == inst.name && !l.message.is_empty()),
                    "{what}: fmi2Error without an error line of {}: {log:?}",
                    inst.name
                );
            }
            assert!(log.iter().all(|l| l.instance == inst.name), "{what}: a line of another instance: {log:?}");
            log.clear();
        }
    }

    pub fn run(&mut self, ops: &[Op]) {
        for op in ops {
            self.op(op);
        }
    }

    fn op(&mut self, op: &Op) {
        let f = self.fmu.f;
        macro_rules! call {
            ($func:ident $(, $arg:expr)*) => {{
                // SAFETY: the driver passes a live instance or NULL, arrays of at least the
                // count it passes or NULL, and writable outputs or NULL.
                unsafe { (f.$func.expect(stringify!($func)))($($arg),*) }
            }};
        }
        match op {
            Op::Instantiate { slot, kind, guid, name, location, callbacks: cb, logging } => {
                let i = *slot as usize % 3;
                if let Some(old) = self.slots[i].take() {
                    call!(free_instance, old.c);
                    self.states.freed.extend(old.held);
                }
                self.names += 1;
                let choice = name_choice(*name);
                let name = format!("fuzz-{}", self.names);
                let c_name = CString::new(name.clone()).unwrap();
                let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
                let log = Box::new(Log::default());
                let functions = callbacks(&*log);
                let no_logger = fmi2CallbackFunctions { logger: None, ..functions };
                let kinds = [fmi2Type_fmi2CoSimulation, fmi2Type_fmi2ModelExchange, 7];
                let c = call!(
                    instantiate,
                    match choice {
                        0 => c_name.as_ptr(),
                        1 => c"".as_ptr(),
                        _ => ptr::null(),
                    },
                    kinds[*kind as usize % 3],
                    match guid % 4 {
                        0 | 1 => self.fmu.guid.as_ptr(),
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
                    self.slots[i] = Some(Inst {
                        c,
                        name: named,
                        logged,
                        log,
                        time: 0.0,
                        held: Vec::new(),
                        interface,
                        state: Some(State::Instantiated),
                    });
                }
            }
            Op::Free(slot) => {
                if let Some(old) = self.slots[*slot as usize % 3].take() {
                    call!(free_instance, old.c);
                    self.states.freed.extend(old.held);
                } else {
                    call!(free_instance, ptr::null_mut());
                }
            }
            Op::SetDebugLogging { slot, on, categories, count } => {
                let names = [c"logEvents", c"logStatusWarning", c"logStatusError", c"logAll", c"nonsense", c"\xff\xfe"];
                let mut ptrs: Vec<fmi2String> = categories
                    .iter()
                    .map(|k| if *k as usize % 8 >= names.len() { ptr::null() } else { names[*k as usize % 8].as_ptr() })
                    .collect();
                let (n, null) = count.of(ptrs.len());
                let s = call!(set_debug_logging, self.c(*slot), *on as fmi2Boolean, n, null_or(null, &mut ptrs));
                self.check(*slot, "fmi2SetDebugLogging", s, &[]);
            }
            Op::Setup { slot, tolerance, start, stop } => {
                let s = call!(
                    setup_experiment,
                    self.c(*slot),
                    tolerance.is_some() as fmi2Boolean,
                    tolerance.map_or(0.0, F::get),
                    start.get(),
                    stop.is_some() as fmi2Boolean,
                    stop.map_or(0.0, F::get)
                );
                if s == OK {
                    if let Some(inst) = self.slots[*slot as usize % 3].as_mut() {
                        inst.time = start.get();
                    }
                }
                self.check(*slot, "fmi2SetupExperiment", s, &[]);
            }
            Op::EnterInit(slot) => {
                let s = call!(enter_initialization_mode, self.c(*slot));
                self.check(*slot, "fmi2EnterInitializationMode", s, &[]);
            }
            Op::ExitInit(slot) => {
                let s = call!(exit_initialization_mode, self.c(*slot));
                self.check(*slot, "fmi2ExitInitializationMode", s, &[]);
            }
            Op::Terminate(slot) => {
                let s = call!(terminate, self.c(*slot));
                self.check(*slot, "fmi2Terminate", s, &[]);
            }
            Op::Reset(slot) => {
                let s = call!(reset, self.c(*slot));
                if let Some(inst) = self.slots[*slot as usize % 3].as_mut() {
                    inst.time = 0.0;
                }
                self.check(*slot, "fmi2Reset", s, &[]);
            }
            Op::Initialize(slot) => {
                let c = self.c(*slot);
                let s = call!(setup_experiment, c, 0, 0.0, 0.0, 0, 0.0);
                if s == OK {
                    if let Some(inst) = self.slots[*slot as usize % 3].as_mut() {
                        inst.time = 0.0;
                    }
                }
                self.check(*slot, "fmi2SetupExperiment", s, &[]);
                let s = call!(enter_initialization_mode, c);
                self.check(*slot, "fmi2EnterInitializationMode", s, &[]);
                let s = call!(exit_initialization_mode, c);
                self.check(*slot, "fmi2ExitInitializationMode", s, &[]);
            }
            Op::GetReal { slot, vrs, count, null_vrs, null_values } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0.0; v.len().max(n.min(8))];
                let s = call!(
                    get_real,
                    self.c(*slot),
                    null_or(null || *null_vrs, &mut v),
                    n,
                    null_or(null || *null_values, &mut out)
                );
                let handed = if null || *null_values { &[][..] } else { &out[..n.min(out.len())] };
                self.check(*slot, "fmi2GetReal", s, handed);
            }
            Op::SetReal { slot, values, count, null_vrs, null_values } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let mut x: Vec<f64> = values.iter().map(|(_, x)| x.get()).collect();
                let (n, null) = count.of(v.len());
                let s = call!(
                    set_real,
                    self.c(*slot),
                    null_or(null || *null_vrs, &mut v),
                    n,
                    null_or(null || *null_values, &mut x)
                );
                self.check(*slot, "fmi2SetReal", s, &[]);
            }
            Op::GetInteger { slot, vrs, count } | Op::GetBoolean { slot, vrs, count } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0 as fmi2Integer; v.len()];
                let s = if matches!(op, Op::GetInteger { .. }) {
                    call!(get_integer, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out))
                } else {
                    call!(get_boolean, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out))
                };
                self.check(*slot, "fmi2GetInteger/Boolean", s, &[]);
            }
            Op::SetInteger { slot, values, count } | Op::SetBoolean { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let mut x: Vec<fmi2Integer> = values.iter().map(|(_, x)| *x).collect();
                let (n, null) = count.of(v.len());
                let s = if matches!(op, Op::SetInteger { .. }) {
                    call!(set_integer, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x))
                } else {
                    call!(set_boolean, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x))
                };
                self.check(*slot, "fmi2SetInteger/Boolean", s, &[]);
            }
            Op::GetString { slot, vrs, count } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out: Vec<fmi2String> = vec![ptr::null(); v.len()];
                let s = call!(get_string, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out));
                self.check(*slot, "fmi2GetString", s, &[]);
            }
            Op::SetString { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let texts: Vec<Option<CString>> = values
                    .iter()
                    .map(|(_, t)| {
                        t.as_ref().map(|b| CString::new(b.iter().map(|&c| c.max(1)).collect::<Vec<u8>>()).unwrap())
                    })
                    .collect();
                let mut x: Vec<fmi2String> =
                    texts.iter().map(|t| t.as_ref().map_or(ptr::null(), |t| t.as_ptr() as *const c_char)).collect();
                let (n, null) = count.of(v.len());
                let s = call!(set_string, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x));
                self.check(*slot, "fmi2SetString", s, &[]);
            }
            Op::DoStep { slot, current, h } => self.step(*slot, *current, h.get()),
            Op::Run { slot, steps, h, delta } => {
                let h = match h.get() {
                    h if h > 0.0 && h <= 1.0 => h,
                    _ => 1e-3,
                };
                for _ in 0..(steps % 64) {
                    if let Some(vr) = self.fmu.input {
                        let s = call!(set_real, self.c(*slot), &vr, 1, &delta.get());
                        self.check(*slot, "fmi2SetReal", s, &[]);
                    }
                    self.step(*slot, Time::Now, h);
                }
            }
            Op::GetStatus { slot, which, kind, null } => {
                let c = self.c(*slot);
                let (mut status, mut real, mut int, mut b, mut text) =
                    (0 as fmi2Status, 0.0, 0 as fmi2Integer, 0 as fmi2Boolean, ptr::null());
                let s = match which % 5 {
                    0 => {
                        call!(get_status, c, *kind as fmi2StatusKind, if *null { ptr::null_mut() } else { &mut status })
                    }
                    1 => call!(
                        get_real_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut real }
                    ),
                    2 => call!(
                        get_integer_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut int }
                    ),
                    3 => call!(
                        get_boolean_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut b }
                    ),
                    _ => call!(
                        get_string_status,
                        c,
                        *kind as fmi2StatusKind,
                        if *null { ptr::null_mut() } else { &mut text }
                    ),
                };
                let handed = [real];
                self.check(*slot, "fmi2GetXXXStatus", s, if which % 5 == 1 { &handed[..] } else { &[] });
            }
            Op::CancelStep(slot) => {
                let s = call!(cancel_step, self.c(*slot));
                self.check(*slot, "fmi2CancelStep", s, &[]);
            }
            Op::InputDerivatives { slot, values, count, get } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _, _)| self.vr(*r)).collect();
                let mut orders: Vec<fmi2Integer> = values.iter().map(|(_, k, _)| *k).collect();
                let mut x: Vec<f64> = values.iter().map(|(_, _, x)| x.get()).collect();
                let (n, null) = count.of(v.len());
                let c = self.c(*slot);
                let s = if *get {
                    call!(
                        get_real_output_derivatives,
                        c,
                        null_or(null, &mut v),
                        n,
                        null_or(null, &mut orders),
                        null_or(null, &mut x)
                    )
                } else {
                    call!(
                        set_real_input_derivatives,
                        c,
                        null_or(null, &mut v),
                        n,
                        null_or(null, &mut orders),
                        null_or(null, &mut x)
                    )
                };
                self.check(*slot, "fmi2Set/GetReal(In|Out)putDerivatives", s, &[]);
            }
            Op::Directional { slot, unknowns, knowns, count } => {
                let mut u: Vec<u32> = unknowns.iter().map(|r| self.vr(*r)).collect();
                let mut k: Vec<u32> = knowns.iter().map(|(r, _)| self.vr(*r)).collect();
                let mut seed: Vec<f64> = knowns.iter().map(|(_, x)| x.get()).collect();
                let (nk, null) = count.of(k.len());
                let mut out = vec![0.0; u.len()];
                let s = call!(
                    get_directional_derivative,
                    self.c(*slot),
                    u.as_mut_ptr(),
                    u.len(),
                    null_or(null, &mut k),
                    nk,
                    null_or(null, &mut seed),
                    out.as_mut_ptr()
                );
                self.check(*slot, "fmi2GetDirectionalDerivative", s, &out);
            }
            Op::State { slot, op } => state_op(self, *slot, op),
            Op::EnterEventMode(slot) => {
                let s = call!(enter_event_mode, self.c(*slot));
                self.check(*slot, "fmi2EnterEventMode", s, &[]);
            }
            Op::NewDiscreteStates { slot, null } => {
                let mut info = fmi2EventInfo {
                    newDiscreteStatesNeeded: 0,
                    terminateSimulation: 0,
                    nominalsOfContinuousStatesChanged: 0,
                    valuesOfContinuousStatesChanged: 0,
                    nextEventTimeDefined: 0,
                    nextEventTime: 0.0,
                };
                let s = call!(new_discrete_states, self.c(*slot), if *null { ptr::null_mut() } else { &mut info });
                self.check(*slot, "fmi2NewDiscreteStates", s, &[]);
            }
            Op::EnterContinuousTimeMode(slot) => {
                let s = call!(enter_continuous_time_mode, self.c(*slot));
                self.check(*slot, "fmi2EnterContinuousTimeMode", s, &[]);
            }
            Op::CompletedIntegratorStep { slot, prior, null } => {
                let (mut enter, mut stop) = (0 as fmi2Boolean, 0 as fmi2Boolean);
                let s = if *null {
                    call!(
                        completed_integrator_step,
                        self.c(*slot),
                        *prior as fmi2Boolean,
                        ptr::null_mut(),
                        ptr::null_mut()
                    )
                } else {
                    call!(completed_integrator_step, self.c(*slot), *prior as fmi2Boolean, &mut enter, &mut stop)
                };
                self.check(*slot, "fmi2CompletedIntegratorStep", s, &[]);
            }
            Op::SetTime { slot, t } => {
                let t = time_arg(*t, self.slots[*slot as usize % 3].as_ref().map_or(0.0, |i| i.time), 1e-3);
                let s = call!(set_time, self.c(*slot), t);
                self.check(*slot, "fmi2SetTime", s, &[]);
            }
            Op::SetStates { slot, values, count } => {
                let (mut x, n, null) = states_arg(values, *count, self.fmu.states);
                let s = call!(set_continuous_states, self.c(*slot), null_or(null, &mut x), n);
                self.check(*slot, "fmi2SetContinuousStates", s, &[]);
            }
            Op::GetVector { slot, which, count, null } => {
                let expected = if which % 4 == 2 { self.fmu.event_indicators } else { self.fmu.states };
                let (n, huge, mut out) = vector_arg(*count, expected);
                let p = null_or(*null || huge, &mut out);
                let c = self.c(*slot);
                let (what, s) = match which % 4 {
                    0 => ("fmi2GetContinuousStates", call!(get_continuous_states, c, p, n)),
                    1 => ("fmi2GetDerivatives", call!(get_derivatives, c, p, n)),
                    2 => ("fmi2GetEventIndicators", call!(get_event_indicators, c, p, n)),
                    _ => ("fmi2GetNominalsOfContinuousStates", call!(get_nominals_of_continuous_states, c, p, n)),
                };
                let handed = if *null || huge { &[][..] } else { &out[..n.min(out.len())] };
                self.check(*slot, what, s, handed);
            }
        }
    }

    fn step(&mut self, slot: u8, current: Time, h: f64) {
        let now = self.slots[slot as usize % 3].as_ref().map_or(0.0, |i| i.time);
        let t = time_arg(current, now, 0.0);
        if !self.budget.admits(now, t, h) {
            return;
        }
        let f = self.fmu.f;
        // SAFETY: a live instance or NULL.
        let s = unsafe { (f.do_step.expect("do_step"))(self.c(slot), t, h, 1) };
        if s == OK || s == WARNING {
            if let Some(inst) = self.slots[slot as usize % 3].as_mut() {
                inst.time = t + h;
            }
        }
        self.check(slot, "fmi2DoStep", s, &[]);
    }
}

impl Drop for Driver<'_> {
    fn drop(&mut self) {
        for inst in self.slots.iter_mut().filter_map(Option::take) {
            // SAFETY: a live instance, freed once.
            unsafe { (self.fmu.f.free_instance.expect("free_instance"))(inst.c) };
        }
    }
}

impl StateCalls for Driver<'_> {
    const NAMES: StateNames = StateNames {
        get: "fmi2GetFMUstate",
        set: "fmi2SetFMUstate",
        free: "fmi2FreeFMUstate",
        size: "fmi2SerializedFMUstateSize",
        serialize: "fmi2SerializeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
    };

    fn state(&self, slot: u8, arg: StateArg) -> StatePtr {
        Driver::state(self, slot, arg)
    }

    fn states(&mut self) -> &mut States {
        &mut self.states
    }

    fn held(&mut self, slot: u8) -> Option<&mut Vec<StatePtr>> {
        self.slots[slot as usize % 3].as_mut().map(|i| &mut i.held)
    }

    fn check(&mut self, slot: u8, what: &str, status: u32, reals: &[f64]) {
        Driver::check(self, slot, what, status, reals)
    }

    // SAFETY (every call below): a live instance or NULL, and the pointers state_op passes.
    fn get(&mut self, slot: u8, into: *mut StatePtr) -> u32 {
        unsafe { (self.fmu.f.get_fmu_state.expect("fmi2GetFMUstate"))(self.c(slot), into) }
    }

    fn set(&mut self, slot: u8, state: StatePtr) -> u32 {
        unsafe { (self.fmu.f.set_fmu_state.expect("fmi2SetFMUstate"))(self.c(slot), state) }
    }

    fn restored(&mut self, slot: u8) {
        let mut t = f64::NAN;
        let get = self.fmu.f.get_real_status.expect("fmi2GetRealStatus");
        let s = unsafe { get(self.c(slot), fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        if let Some(inst) = self.slots[slot as usize % 3].as_mut() {
            inst.time = if s == OK { t } else { f64::NAN };
        }
        self.check(slot, "fmi2GetRealStatus", s, &[t]);
    }

    fn free(&mut self, slot: u8, state: *mut StatePtr) -> u32 {
        unsafe { (self.fmu.f.free_fmu_state.expect("fmi2FreeFMUstate"))(self.c(slot), state) }
    }

    fn size(&mut self, slot: u8, state: StatePtr, size: *mut usize) -> u32 {
        unsafe {
            (self.fmu.f.serialized_fmu_state_size.expect("fmi2SerializedFMUstateSize"))(self.c(slot), state, size)
        }
    }

    fn serialize(&mut self, slot: u8, state: StatePtr, bytes: *mut u8, n: usize) -> u32 {
        let serialize = self.fmu.f.serialize_fmu_state.expect("fmi2SerializeFMUstate");
        unsafe { serialize(self.c(slot), state, bytes.cast(), n) }
    }

    fn deserialize(&mut self, slot: u8, bytes: &[u8], into: *mut StatePtr) -> u32 {
        let deserialize = self.fmu.f.deserialize_fmu_state.expect("fmi2DeSerializeFMUstate");
        unsafe { deserialize(self.c(slot), bytes.as_ptr().cast(), bytes.len(), into) }
    }
}
