//! The call-sequence driver of `calls_fmi3`: libFuzzer's bytes become a sequence of FMI 3.0
//! calls (through the FMU's `FUNCTIONS3`, the table an importer has after loading a 3.0
//! binary) on three instance slots of both interfaces, with the arguments of args.rs: value
//! references known and unknown, counts that match, are 0 or are larger than the arrays (with
//! NULL arrays only), NaN and the infinities, NULL pointers, FMU states NULL, foreign, freed
//! or not states at all, serialized bytes mutated with and without a recomputed checksum,
//! instantiation with every argument wrong, calls in any order.
//!
//! It checks what must hold whatever the arguments: nothing panics (libFuzzer's panic hook
//! aborts even inside the boundary's catch_unwind), no status is fmi3Fatal (no panic hook in
//! this build) or not a status; every fmi3Error is explained by an error line, no line has a
//! status above the call's, and lines reach only the calling instance's environment (the 3.0
//! logger has no instance name); every Float64 handed out with fmi3OK or fmi3Warning is
//! finite; an instance is made only from arguments the FMU can honour; and, from the FMI 3.0
//! state machines as `fmu_export::testing::rules3` gives them (the proptest fuzzer's oracle
//! too), a call the standard does not allow in the instance's state returns fmi3Error. The
//! driver follows each instance's state through the statuses; after fmi3SetFMUState it no
//! longer knows it (the snapshot's state) until fmi3Reset or a new instance.
#![allow(clippy::missing_safety_doc)]

use std::ffi::CString;
use std::ptr;

use crate::args::{
    name_choice, null_or, state_op, states_arg, time_arg, vector_arg, Budget, Count, StateArg, StateCalls, StateNames,
    StateOp, StatePtr, States, Time, Vr, F,
};
use fmu_export::fmi3::functions::Functions3;
use fmu_export::testing::fmi3::{record, record_intermediate_update, Env3};
use fmu_export::testing::rules3::{self, Call, State};
use fmu_export::{FmuModel, Interface};
use fmi_sys::fmi3::*;
use libfuzzer_sys::arbitrary::{self, Arbitrary};

const OK: fmi3Status = fmi3Status_fmi3OK;
const WARNING: fmi3Status = fmi3Status_fmi3Warning;
const ERROR: fmi3Status = fmi3Status_fmi3Error;
const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

/// What the target knows of its FMU, as an importer knows it from modelDescription.xml.
pub struct Fmu3 {
    pub f: &'static Functions3,
    pub token: CString,
    pub vrs: Vec<u32>,
    pub time_vr: u32,
    pub input: Option<u32>,
    pub states: usize,
    pub event_indicators: usize,
}

impl Fmu3 {
    pub fn of<M: FmuModel>(f: &'static Functions3, input: Option<&str>) -> Fmu3 {
        let table = M::table();
        let mut vrs: Vec<u32> = table.variables.iter().map(|v| v.vr).collect();
        // The 3.0 description's own Float64s: time and the event indicators.
        let time_vr = fmu_export::fmi3::description::time_vr::<M>();
        vrs.push(time_vr);
        vrs.extend(fmu_export::fmi3::description::event_indicator_vrs::<M>());
        Fmu3 {
            f,
            token: CString::new(fmu_export::fmi2::description::guid::<M>()).unwrap(),
            vrs,
            time_vr,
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
        me: bool,
        token: u8,
        name: u8,
        resource: u8,
        logger: bool,
        logging: bool,
        event_mode_used: bool,
        required: u8,
        intermediate_update: bool,
    },
    InstantiateScheduled {
        logger: bool,
    },
    Free(u8),
    SetDebugLogging {
        slot: u8,
        on: bool,
        categories: Vec<u8>,
        count: Count,
    },
    EnterInit {
        slot: u8,
        tolerance: Option<F>,
        start: F,
        stop: Option<F>,
    },
    /// fmi3EnterInitializationMode at 0, fmi3ExitInitializationMode, and for Model
    /// Exchange fmi3UpdateDiscreteStates and fmi3EnterContinuousTimeMode: the quick way in.
    Initialize(u8),
    /// A call without arguments but the instance, by `which`.
    Simple {
        slot: u8,
        which: u8,
    },
    GetFloat64 {
        slot: u8,
        vrs: Vec<Vr>,
        count: Count,
        extra: u8,
        null_vrs: bool,
        null_values: bool,
    },
    SetFloat64 {
        slot: u8,
        values: Vec<(Vr, F)>,
        count: Count,
        null_vrs: bool,
        null_values: bool,
    },
    /// fmi3Get of an integer type (Int8 to UInt64) or Boolean, by `ty`.
    GetInteger {
        slot: u8,
        ty: u8,
        vrs: Vec<Vr>,
        count: Count,
    },
    SetInteger {
        slot: u8,
        ty: u8,
        values: Vec<(Vr, i64)>,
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
    /// The functions of features this FMU does not have: Float32, Binary, clocks, ...
    Refused {
        slot: u8,
        which: u8,
        vr: Vr,
    },
    DoStep {
        slot: u8,
        current: Time,
        h: F,
        nulls: u8,
    },
    Run {
        slot: u8,
        steps: u8,
        h: F,
        input: F,
    },
    UpdateDiscreteStates {
        slot: u8,
        null: u8,
    },
    CompletedIntegratorStep {
        slot: u8,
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
    GetNumber {
        slot: u8,
        indicators: bool,
        null: bool,
    },
    Derivative {
        slot: u8,
        adjoint: bool,
        unknowns: Vec<Vr>,
        knowns: Vec<Vr>,
        seed: F,
        n_seed: Count,
        n_out: Count,
    },
    OutputDerivatives {
        slot: u8,
        values: Vec<(Vr, i32)>,
        count: Count,
    },
    State {
        slot: u8,
        op: StateOp,
    },
}

struct Inst {
    c: fmi3Instance,
    env: Box<Env3>,
    time: f64,
    held: Vec<fmi3FMUState>,
    interface: Interface,
    /// Where the instance is in its state machine, if the driver knows.
    state: Option<State>,
}

pub struct Driver<'a> {
    fmu: &'a Fmu3,
    slots: [Option<Inst>; 3],
    states: States,
    budget: Budget,
}

impl<'a> Driver<'a> {
    pub fn new(fmu: &'a Fmu3) -> Self {
        Driver { fmu, slots: [None, None, None], states: States::default(), budget: Budget::default() }
    }

    fn c(&self, slot: u8) -> fmi3Instance {
        self.slots[slot as usize % 3].as_ref().map_or(ptr::null_mut(), |i| i.c)
    }

    fn inst(&mut self, slot: u8) -> Option<&mut Inst> {
        self.slots[slot as usize % 3].as_mut()
    }

    fn vr(&self, v: Vr) -> u32 {
        v.get(&self.fmu.vrs)
    }

    fn state(&self, slot: u8, s: StateArg) -> fmi3FMUState {
        let held = |k: usize| self.slots[k % 3].as_ref().map(|o| &o.held[..]);
        self.states.pick(s, held(slot as usize), held(slot as usize + 1))
    }

    /// The checks every call's outcome must pass; `what` is the C name.
    fn check(&mut self, slot: u8, what: &str, status: fmi3Status, reals: &[f64]) {
        assert!(status <= FATAL, "{what}: {status} is not an fmi3Status");
        assert_ne!(status, FATAL, "{what}: fmi3Fatal without the panic hook");
        if status == OK || status == WARNING {
            assert!(
                reals.iter().all(|x| x.is_finite()),
                "{what}: a Float64 handed out with status {status}: {reals:?}"
            );
        }
        let i = slot as usize % 3;
        for (k, other) in self.slots.iter().enumerate().filter(|(k, _)| *k != i) {
            if let Some(o) = other {
                let log = o.env.log.lock().unwrap_or_else(|p| p.into_inner());
                assert!(log.is_empty(), "{what} on slot {i}: a line reached slot {k}'s environment: {log:?}");
            }
        }
        let Some(inst) = self.slots[i].as_mut() else { return };
        let call = Call::of_function(what);
        if let (Some(c), Some(state)) = (call, inst.state) {
            assert!(
                rules3::allowed(inst.interface, c, state) || status == ERROR,
                "{what} in state {state:?} of a {:?} instance returned {status}: the standard does not allow it there",
                inst.interface
            );
        }
        inst.state = if what == "fmi3SetFMUState" && status <= WARNING {
            None
        } else {
            rules3::after(inst.interface, call, inst.state, status)
        };
        let mut log = inst.env.log.lock().unwrap_or_else(|p| p.into_inner());
        if status == ERROR {
            assert!(
                log.iter().any(|l| l.status == ERROR && !l.message.is_empty()),
                "{what}: fmi3Error without an error line: {log:?}"
            );
        }
        assert!(log.iter().all(|l| l.status <= status), "{what} returned {status} but logged above it: {log:?}");
        log.clear();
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
            Op::Instantiate {
                slot,
                me,
                token,
                name,
                resource,
                logger,
                logging,
                event_mode_used,
                required,
                intermediate_update,
            } => {
                let i = *slot as usize % 3;
                if let Some(old) = self.slots[i].take() {
                    call!(free_instance, old.c);
                    self.states.freed.extend(old.held);
                }
                let env = Box::new(Env3::default());
                let env_ptr = &*env as *const Env3 as fmi3InstanceEnvironment;
                let wrong = c"{00000000-0000-0000-0000-000000000000}";
                let c_name = match name_choice(*name) {
                    0 if *name % 2 == 0 => c"fuzz3 %s ü".as_ptr(),
                    0 => c"fuzz3".as_ptr(),
                    1 => c"".as_ptr(),
                    _ => ptr::null(),
                };
                let c_token = match token % 4 {
                    0 | 1 => self.fmu.token.as_ptr(),
                    2 => wrong.as_ptr(),
                    _ => ptr::null(),
                };
                let c_resource = match resource % 3 {
                    0 => c"/tmp/fuzz3/resources/".as_ptr(),
                    1 => c"".as_ptr(),
                    _ => ptr::null(),
                };
                let log: fmi3LogMessageCallback = if *logger { Some(record) } else { None };
                let n_required = (*required % 4) as usize;
                let required_vrs: Vec<u32> = self.fmu.vrs.iter().take(n_required).copied().collect();
                let c = if *me {
                    call!(instantiate_model_exchange, c_name, c_token, c_resource, false, *logging, env_ptr, log)
                } else {
                    let update: fmi3IntermediateUpdateCallback =
                        if *intermediate_update { Some(record_intermediate_update) } else { None };
                    call!(
                        instantiate_co_simulation,
                        c_name,
                        c_token,
                        c_resource,
                        false,
                        *logging,
                        *event_mode_used,
                        false,
                        if n_required == 0 { ptr::null() } else { required_vrs.as_ptr() },
                        n_required,
                        env_ptr,
                        log,
                        update
                    )
                };
                let proper = *logger
                    && name_choice(*name) == 0
                    && token % 4 < 2
                    && (*me || (!event_mode_used && n_required == 0));
                assert_eq!(!c.is_null(), proper, "{op:?}: instantiated {}", !c.is_null());
                if c.is_null() {
                    let lines = env.log.lock().unwrap_or_else(|p| p.into_inner());
                    assert!(!*logger || lines.iter().any(|l| l.status == ERROR), "{op:?}: refused without a reason");
                } else {
                    env.log.lock().unwrap_or_else(|p| p.into_inner()).clear();
                    let interface = if *me { Interface::ModelExchange } else { Interface::CoSimulation };
                    self.slots[i] =
                        Some(Inst { c, env, time: 0.0, held: Vec::new(), interface, state: Some(State::Instantiated) });
                }
            }
            Op::InstantiateScheduled { logger } => {
                let env = Box::new(Env3::default());
                let log: fmi3LogMessageCallback = if *logger { Some(record) } else { None };
                let c = call!(
                    instantiate_scheduled_execution,
                    c"se".as_ptr(),
                    self.fmu.token.as_ptr(),
                    ptr::null(),
                    false,
                    true,
                    &*env as *const Env3 as fmi3InstanceEnvironment,
                    log,
                    None,
                    None,
                    None
                );
                assert!(c.is_null(), "no Scheduled Execution interface");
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
                let names =
                    [c"logEvents", c"logStatusWarning", c"logStatusError", c"logAll", c"nonsense%s", c"\xff\xfe"];
                let mut ptrs: Vec<fmi3String> =
                    categories.iter().map(|k| names.get(*k as usize % 8).map_or(ptr::null(), |n| n.as_ptr())).collect();
                let (n, null) = count.of(ptrs.len());
                let s = call!(set_debug_logging, self.c(*slot), *on, n, null_or(null, &mut ptrs));
                self.check(*slot, "fmi3SetDebugLogging", s, &[]);
            }
            Op::EnterInit { slot, tolerance, start, stop } => {
                let s = call!(
                    enter_initialization_mode,
                    self.c(*slot),
                    tolerance.is_some(),
                    tolerance.map_or(0.0, F::get),
                    start.get(),
                    stop.is_some(),
                    stop.map_or(0.0, F::get)
                );
                self.began(*slot, s, start.get());
                self.check(*slot, "fmi3EnterInitializationMode", s, &[]);
            }
            Op::Initialize(slot) => {
                let c = self.c(*slot);
                let s = call!(enter_initialization_mode, c, false, 0.0, 0.0, false, 0.0);
                self.began(*slot, s, 0.0);
                self.check(*slot, "fmi3EnterInitializationMode", s, &[]);
                let s = call!(exit_initialization_mode, c);
                self.check(*slot, "fmi3ExitInitializationMode", s, &[]);
                if self.inst(*slot).is_some_and(|i| i.interface == Interface::ModelExchange) {
                    self.update_discrete_states(*slot, 0);
                    let s = call!(enter_continuous_time_mode, c);
                    self.check(*slot, "fmi3EnterContinuousTimeMode", s, &[]);
                }
            }
            Op::Simple { slot, which } => {
                let c = self.c(*slot);
                let (what, s) = match which % 7 {
                    0 => ("fmi3ExitInitializationMode", call!(exit_initialization_mode, c)),
                    1 => ("fmi3Terminate", call!(terminate, c)),
                    2 => ("fmi3Reset", call!(reset, c)),
                    3 => ("fmi3EnterEventMode", call!(enter_event_mode, c)),
                    4 => ("fmi3EnterContinuousTimeMode", call!(enter_continuous_time_mode, c)),
                    5 => ("fmi3EnterStepMode", call!(enter_step_mode, c)),
                    _ => ("fmi3EvaluateDiscreteStates", call!(evaluate_discrete_states, c)),
                };
                if what == "fmi3Reset" && s == OK {
                    if let Some(inst) = self.inst(*slot) {
                        inst.time = 0.0;
                    }
                }
                self.check(*slot, what, s, &[]);
            }
            Op::GetFloat64 { slot, vrs, count, extra, null_vrs, null_values } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                // nValues may differ from nValueReferences, never beyond the array.
                let n_values = if null { n } else { n + (*extra as usize % 3).min(1) };
                let mut out = vec![0.0; v.len().max(n_values.min(9)) + 1];
                let values = null_or(null || *null_values, &mut out);
                let s = call!(get_float64, self.c(*slot), null_or(null || *null_vrs, &mut v), n, values, n_values);
                let handed = if null || *null_values { &[][..] } else { &out[..n_values.min(out.len())] };
                self.check(*slot, "fmi3GetFloat64", s, handed);
            }
            Op::SetFloat64 { slot, values, count, null_vrs, null_values } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let mut x: Vec<f64> = values.iter().map(|(_, x)| x.get()).collect();
                let (n, null) = count.of(v.len());
                let s = call!(
                    set_float64,
                    self.c(*slot),
                    null_or(null || *null_vrs, &mut v),
                    n,
                    null_or(null || *null_values, &mut x),
                    n
                );
                self.check(*slot, "fmi3SetFloat64", s, &[]);
            }
            Op::GetInteger { slot, ty, vrs, count } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                // Room for the widest type, as bytes the FMU may write.
                let mut out = vec![0u64; v.len().max(1)];
                let (c, vp, p) = (self.c(*slot), null_or(null, &mut v), null_or(null, &mut out));
                let (what, s) = match ty % 10 {
                    0 => ("fmi3GetInt8", call!(get_int8, c, vp, n, p.cast(), n)),
                    1 => ("fmi3GetUInt8", call!(get_uint8, c, vp, n, p.cast(), n)),
                    2 => ("fmi3GetInt16", call!(get_int16, c, vp, n, p.cast(), n)),
                    3 => ("fmi3GetUInt16", call!(get_uint16, c, vp, n, p.cast(), n)),
                    4 => ("fmi3GetInt32", call!(get_int32, c, vp, n, p.cast(), n)),
                    5 => ("fmi3GetUInt32", call!(get_uint32, c, vp, n, p.cast(), n)),
                    6 => ("fmi3GetInt64", call!(get_int64, c, vp, n, p.cast(), n)),
                    7 => ("fmi3GetUInt64", call!(get_uint64, c, vp, n, p.cast(), n)),
                    8 => ("fmi3GetBoolean", call!(get_boolean, c, vp, n, p.cast(), n)),
                    _ => ("fmi3GetFloat32", call!(get_float32, c, vp, n, p.cast(), n)),
                };
                self.check(*slot, what, s, &[]);
            }
            Op::SetInteger { slot, ty, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let c = self.c(*slot);
                let vp = null_or(null, &mut v);
                macro_rules! set_as {
                    ($func:ident, $t:ty) => {{
                        let mut x: Vec<$t> = values.iter().map(|(_, x)| *x as $t).collect();
                        call!($func, c, vp, n, null_or(null, &mut x), n)
                    }};
                }
                let (what, s) = match ty % 6 {
                    0 => ("fmi3SetInt32", set_as!(set_int32, i32)),
                    1 => ("fmi3SetInt64", set_as!(set_int64, i64)),
                    2 => ("fmi3SetUInt8", set_as!(set_uint8, u8)),
                    3 => ("fmi3SetInt16", set_as!(set_int16, i16)),
                    4 => ("fmi3SetUInt64", set_as!(set_uint64, u64)),
                    _ => {
                        let mut x: Vec<bool> = values.iter().map(|(_, x)| x % 2 == 0).collect();
                        ("fmi3SetBoolean", call!(set_boolean, c, vp, n, null_or(null, &mut x), n))
                    }
                };
                self.check(*slot, what, s, &[]);
            }
            Op::GetString { slot, vrs, count } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| self.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out: Vec<fmi3String> = vec![ptr::null(); v.len()];
                let s = call!(get_string, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out), n);
                self.check(*slot, "fmi3GetString", s, &[]);
            }
            Op::SetString { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let texts: Vec<Option<CString>> = values
                    .iter()
                    .map(|(_, t)| {
                        t.as_ref().map(|b| CString::new(b.iter().map(|&c| c.max(1)).collect::<Vec<u8>>()).unwrap())
                    })
                    .collect();
                let mut x: Vec<fmi3String> =
                    texts.iter().map(|t| t.as_ref().map_or(ptr::null(), |t| t.as_ptr())).collect();
                let (n, null) = count.of(v.len());
                let s = call!(set_string, self.c(*slot), null_or(null, &mut v), n, null_or(null, &mut x), n);
                self.check(*slot, "fmi3SetString", s, &[]);
            }
            Op::Refused { slot, which, vr } => {
                let (c, r) = (self.c(*slot), self.vr(*vr));
                let (mut size, mut b, mut d) = (0usize, ptr::null::<u8>(), 0.0);
                let mut q: fmi3IntervalQualifier = 0;
                let (what, s) = match which % 10 {
                    0 => ("fmi3GetBinary", call!(get_binary, c, &r, 1, &mut size, &mut b, 1)),
                    1 => ("fmi3SetBinary", call!(set_binary, c, &r, 1, &0usize, &ptr::null(), 1)),
                    2 => ("fmi3GetClock", call!(get_clock, c, &r, 1, &mut false)),
                    3 => ("fmi3SetClock", call!(set_clock, c, &r, 1, &true)),
                    4 => ("fmi3GetIntervalDecimal", call!(get_interval_decimal, c, &r, 1, &mut d, &mut q)),
                    5 => ("fmi3SetShiftFraction", call!(set_shift_fraction, c, &r, 1, &1u64, &1u64)),
                    6 => ("fmi3EnterConfigurationMode", call!(enter_configuration_mode, c)),
                    7 => ("fmi3ExitConfigurationMode", call!(exit_configuration_mode, c)),
                    8 => (
                        "fmi3GetNumberOfVariableDependencies",
                        call!(get_number_of_variable_dependencies, c, r, &mut size),
                    ),
                    _ => ("fmi3ActivateModelPartition", call!(activate_model_partition, c, r, 0.0)),
                };
                assert_eq!(s, ERROR, "{what}: a function of a feature this FMU does not have");
                self.check(*slot, what, s, &[]);
            }
            Op::DoStep { slot, current, h, nulls } => self.step(*slot, *current, h.get(), *nulls),
            Op::Run { slot, steps, h, input } => {
                let h = match h.get() {
                    h if h > 0.0 && h <= 1.0 => h,
                    _ => 1e-3,
                };
                for _ in 0..(steps % 64) {
                    if let Some(vr) = self.fmu.input {
                        let s = call!(set_float64, self.c(*slot), &vr, 1, &input.get(), 1);
                        self.check(*slot, "fmi3SetFloat64", s, &[]);
                    }
                    self.step(*slot, Time::Now, h, 0);
                }
            }
            Op::UpdateDiscreteStates { slot, null } => self.update_discrete_states(*slot, *null),
            Op::CompletedIntegratorStep { slot, null } => {
                let (mut enter, mut stop) = (false, false);
                let s = if *null {
                    call!(completed_integrator_step, self.c(*slot), true, ptr::null_mut(), ptr::null_mut())
                } else {
                    call!(completed_integrator_step, self.c(*slot), true, &mut enter, &mut stop)
                };
                self.check(*slot, "fmi3CompletedIntegratorStep", s, &[]);
            }
            Op::SetTime { slot, t } => {
                let t = time_arg(*t, self.slots[*slot as usize % 3].as_ref().map_or(0.0, |i| i.time), 1e-3);
                let s = call!(set_time, self.c(*slot), t);
                self.check(*slot, "fmi3SetTime", s, &[]);
            }
            Op::SetStates { slot, values, count } => {
                let (mut x, n, null) = states_arg(values, *count, self.fmu.states);
                let s = call!(set_continuous_states, self.c(*slot), null_or(null, &mut x), n);
                self.check(*slot, "fmi3SetContinuousStates", s, &[]);
            }
            Op::GetVector { slot, which, count, null } => {
                let expected = if which % 4 == 2 { self.fmu.event_indicators } else { self.fmu.states };
                let (n, huge, mut out) = vector_arg(*count, expected);
                let p = null_or(*null || huge, &mut out);
                let c = self.c(*slot);
                let (what, s) = match which % 4 {
                    0 => ("fmi3GetContinuousStates", call!(get_continuous_states, c, p, n)),
                    1 => ("fmi3GetContinuousStateDerivatives", call!(get_continuous_state_derivatives, c, p, n)),
                    2 => ("fmi3GetEventIndicators", call!(get_event_indicators, c, p, n)),
                    _ => ("fmi3GetNominalsOfContinuousStates", call!(get_nominals_of_continuous_states, c, p, n)),
                };
                let handed = if *null || huge { &[][..] } else { &out[..n.min(out.len())] };
                self.check(*slot, what, s, handed);
            }
            Op::GetNumber { slot, indicators, null } => {
                let mut n = usize::MAX;
                let p = if *null { ptr::null_mut() } else { &mut n as *mut usize };
                let c = self.c(*slot);
                let (what, s, want) = if *indicators {
                    (
                        "fmi3GetNumberOfEventIndicators",
                        call!(get_number_of_event_indicators, c, p),
                        self.fmu.event_indicators,
                    )
                } else {
                    ("fmi3GetNumberOfContinuousStates", call!(get_number_of_continuous_states, c, p), self.fmu.states)
                };
                assert!(s != OK || n == want, "{what}: {n}, but modelDescription.xml says {want}");
                self.check(*slot, what, s, &[]);
            }
            Op::Derivative { slot, adjoint, unknowns, knowns, seed, n_seed, n_out } => {
                let mut u: Vec<u32> = unknowns.iter().map(|r| self.vr(*r)).collect();
                let mut k: Vec<u32> = knowns.iter().map(|r| self.vr(*r)).collect();
                let (seed_len, out_len) = if *adjoint { (u.len(), k.len()) } else { (k.len(), u.len()) };
                let (ns, null_seed) = n_seed.of(seed_len);
                let (no, null_out) = n_out.of(out_len);
                let mut seeds = vec![seed.get(); seed_len];
                let mut out = vec![0.0; out_len];
                let g = if *adjoint { f.get_adjoint_derivative } else { f.get_directional_derivative };
                // SAFETY: arrays of at least the counts passed, or NULL.
                let s = unsafe {
                    (g.expect("derivative"))(
                        self.c(*slot),
                        u.as_mut_ptr(),
                        u.len(),
                        k.as_mut_ptr(),
                        k.len(),
                        null_or(null_seed, &mut seeds),
                        ns,
                        null_or(null_out, &mut out),
                        no,
                    )
                };
                let what = if *adjoint { "fmi3GetAdjointDerivative" } else { "fmi3GetDirectionalDerivative" };
                let handed = if null_out { &[][..] } else { &out[..no.min(out.len())] };
                self.check(*slot, what, s, handed);
            }
            Op::OutputDerivatives { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
                let mut orders: Vec<i32> = values.iter().map(|(_, k)| *k).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0.0; v.len()];
                let s = call!(
                    get_output_derivatives,
                    self.c(*slot),
                    null_or(null, &mut v),
                    n,
                    null_or(null, &mut orders),
                    null_or(null, &mut out),
                    n
                );
                let handed = if null { &[][..] } else { &out[..n.min(out.len())] };
                self.check(*slot, "fmi3GetOutputDerivatives", s, handed);
            }
            Op::State { slot, op } => state_op(self, *slot, op),
        }
    }

    /// After fmi3EnterInitializationMode returned `s` with startTime `start`.
    fn began(&mut self, slot: u8, s: fmi3Status, start: f64) {
        if s == OK || s == WARNING {
            if let Some(inst) = self.inst(slot) {
                inst.time = start;
            }
        }
    }

    fn update_discrete_states(&mut self, slot: u8, null: u8) {
        let (mut a, mut b, mut c, mut d, mut e, mut next) = (false, false, false, false, false, f64::NAN);
        // `null` chooses which of the six outputs is NULL (none above 5).
        let flag = |k: u8, p: &mut bool| if null % 8 == k { ptr::null_mut() } else { p as *mut bool };
        let f = self.fmu.f;
        // SAFETY: a live instance or NULL, and writable outputs or NULL.
        let s = unsafe {
            (f.update_discrete_states.expect("update_discrete_states"))(
                self.c(slot),
                flag(0, &mut a),
                flag(1, &mut b),
                flag(2, &mut c),
                flag(3, &mut d),
                flag(4, &mut e),
                if null % 8 == 5 { ptr::null_mut() } else { &mut next },
            )
        };
        let handed = if e { vec![next] } else { Vec::new() };
        self.check(slot, "fmi3UpdateDiscreteStates", s, &handed);
    }

    fn step(&mut self, slot: u8, current: Time, h: f64, nulls: u8) {
        let now = self.slots[slot as usize % 3].as_ref().map_or(0.0, |i| i.time);
        let t = time_arg(current, now, 0.0);
        if !self.budget.admits(now, t, h) {
            return;
        }
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let null = |k: u8, p: &mut bool| if nulls % 16 == k { ptr::null_mut() } else { p as *mut bool };
        let f = self.fmu.f;
        // SAFETY: a live instance or NULL, and writable outputs or NULL.
        let s = unsafe {
            (f.do_step.expect("do_step"))(
                self.c(slot),
                t,
                h,
                false,
                null(0, &mut event),
                null(1, &mut terminate),
                null(2, &mut early),
                if nulls % 16 == 3 { ptr::null_mut() } else { &mut last },
            )
        };
        if s == OK || s == WARNING {
            assert!(!event && !terminate && !early, "fmi3DoStep: an event, termination or early return nobody allowed");
            if let Some(inst) = self.inst(slot) {
                inst.time = last;
            }
        }
        self.check(slot, "fmi3DoStep", s, &[last]);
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
        get: "fmi3GetFMUState",
        set: "fmi3SetFMUState",
        free: "fmi3FreeFMUState",
        size: "fmi3SerializedFMUStateSize",
        serialize: "fmi3SerializeFMUState",
        deserialize: "fmi3DeserializeFMUState",
    };

    fn state(&self, slot: u8, arg: StateArg) -> StatePtr {
        Driver::state(self, slot, arg)
    }

    fn states(&mut self) -> &mut States {
        &mut self.states
    }

    fn held(&mut self, slot: u8) -> Option<&mut Vec<StatePtr>> {
        self.inst(slot).map(|i| &mut i.held)
    }

    fn check(&mut self, slot: u8, what: &str, status: u32, reals: &[f64]) {
        Driver::check(self, slot, what, status, reals)
    }

    // SAFETY (every call below): a live instance or NULL, and the pointers state_op passes.
    fn get(&mut self, slot: u8, into: *mut StatePtr) -> u32 {
        unsafe { (self.fmu.f.get_fmu_state.expect("fmi3GetFMUState"))(self.c(slot), into) }
    }

    fn set(&mut self, slot: u8, state: StatePtr) -> u32 {
        unsafe { (self.fmu.f.set_fmu_state.expect("fmi3SetFMUState"))(self.c(slot), state) }
    }

    fn restored(&mut self, slot: u8) {
        let mut t = f64::NAN;
        let get = self.fmu.f.get_float64.expect("fmi3GetFloat64");
        let s = unsafe { get(self.c(slot), &self.fmu.time_vr, 1, &mut t, 1) };
        if let Some(inst) = self.inst(slot) {
            inst.time = if s == OK { t } else { f64::NAN };
        }
        self.check(slot, "fmi3GetFloat64", s, &[t]);
    }

    fn free(&mut self, slot: u8, state: *mut StatePtr) -> u32 {
        unsafe { (self.fmu.f.free_fmu_state.expect("fmi3FreeFMUState"))(self.c(slot), state) }
    }

    fn size(&mut self, slot: u8, state: StatePtr, size: *mut usize) -> u32 {
        unsafe {
            (self.fmu.f.serialized_fmu_state_size.expect("fmi3SerializedFMUStateSize"))(self.c(slot), state, size)
        }
    }

    fn serialize(&mut self, slot: u8, state: StatePtr, bytes: *mut u8, n: usize) -> u32 {
        let serialize = self.fmu.f.serialize_fmu_state.expect("fmi3SerializeFMUState");
        unsafe { serialize(self.c(slot), state, bytes, n) }
    }

    fn deserialize(&mut self, slot: u8, bytes: &[u8], into: *mut StatePtr) -> u32 {
        let deserialize = self.fmu.f.deserialize_fmu_state.expect("fmi3DeserializeFMUState");
        unsafe { deserialize(self.c(slot), bytes.as_ptr(), bytes.len(), into) }
    }
}
