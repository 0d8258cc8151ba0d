//! FMI 3.0's side of the call-sequence driver (calls.rs) of `calls_fmi3`: the FMI 3.0 calls
//! that libFuzzer's bytes become, through the FMU's `FUNCTIONS3` (the table an importer has
//! after loading a 3.0 binary), on instances of both interfaces, in any order: instantiation
//! with every argument wrong, every value type, the functions of features the FMU does not
//! have, and the calls of Model Exchange and Co-Simulation.
//!
//! Besides what calls.rs checks of every call: every fmi3Error is explained by an error line,
//! no line has a status above the call's, lines reach only the calling instance's environment
//! (the 3.0 logger has no instance name), and an instance is made only from arguments the FMU
//! can honour.

use std::ptr;

use crate::args::{
    name_choice, null_or, state_op, Count, Gets, Logging, Reals, SetStates, SetTime, Start, StateCall, Steps, Strings,
    Time, Vector, Vr, F,
};
use crate::calls::{self, call, Inst, Side, Status};
use fmi_sys::fmi3::*;
use fmu_export::fmi3::functions::Functions3;
use fmu_export::testing::fmi3::{record, record_intermediate_update, Env3};
use fmu_export::testing::oracle::{Version, ERROR, OK, WARNING};
use fmu_export::{FmuModel, Interface};
use libfuzzer_sys::arbitrary::{self, Arbitrary};

pub type Fmu = calls::Fmu<Functions3>;
pub type Driver<'a> = calls::Driver<'a, V3>;

/// What the driver knows of `M`'s 3.0 FMU: its table's variables and the 3.0 description's
/// own Float64s, time and the event indicators.
pub fn fmu<M: FmuModel>(f: &'static Functions3, input: Option<&str>) -> Fmu {
    let time = fmu_export::fmi3::description::time_vr::<M>();
    let mut more = vec![time];
    more.extend(fmu_export::fmi3::description::event_indicator_vrs::<M>());
    Fmu { time: Some(time), ..Fmu::describe::<M>(f, input, &more) }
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
    SetDebugLogging(Logging),
    EnterInit(Start),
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
    SetFloat64(Reals),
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
    GetString(Gets),
    SetString(Strings),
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
    Run(Steps),
    UpdateDiscreteStates {
        slot: u8,
        null: u8,
    },
    CompletedIntegratorStep {
        slot: u8,
        null: bool,
    },
    SetTime(SetTime),
    SetStates(SetStates),
    GetVector(Vector),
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
    State(StateCall),
}

/// FMI 3.0, as the driver drives it.
pub struct V3;

impl Side for V3 {
    const VERSION: Version = Version::Fmi3;
    type Functions = Functions3;
    type Op = Op;
    /// The 3.0 logger has no instance name: its environment is how lines reach an instance.
    type Own = Box<Env3>;

    fn set_string(d: &Driver<'_>, slot: u8, vrs: *mut u32, n: usize, values: *mut fmi3String) -> Status {
        // SAFETY: a live instance or NULL, arrays of at least `n` or NULL.
        unsafe { (d.fmu.f.set_string.expect("set_string"))(d.c(slot), vrs, n, values, n) }
    }

    fn check_log(slots: &mut [Option<Inst<V3>>; 3], i: usize, what: &str, status: Status) {
        for (k, other) in slots.iter().enumerate().filter(|(k, _)| *k != i) {
            if let Some(o) = other {
                let log = o.own.log.lock().unwrap_or_else(|p| p.into_inner());
                assert!(log.is_empty(), "{what} on slot {i}: a line reached slot {k}'s environment: {log:?}");
            }
        }
        let Some(inst) = slots[i].as_mut() else { return };
        let mut log = inst.own.log.lock().unwrap_or_else(|p| p.into_inner());
        if status == ERROR {
            assert!(
                log.iter().any(|l| l.status == ERROR && !l.message.is_empty()),
                "{what}: fmi3Error without an error line: {log:?}"
            );
        }
        assert!(log.iter().all(|l| l.status <= status), "{what} returned {status} but logged above it: {log:?}");
        log.clear();
    }

    fn set_reals(d: &Driver<'_>, slot: u8, vrs: *const u32, n: usize, values: *const f64) -> Status {
        // SAFETY: a live instance or NULL, arrays of at least `n` or NULL.
        unsafe { (d.fmu.f.set_float64.expect("set_float64"))(d.c(slot), vrs, n, values, n) }
    }

    fn do_step(d: &mut Driver<'_>, slot: u8, t: f64, h: f64, nulls: u8) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let null = |k: u8, p: &mut bool| if nulls % 16 == k { ptr::null_mut() } else { p as *mut bool };
        // SAFETY: a live instance or NULL, and writable outputs or NULL.
        let s = unsafe {
            (d.fmu.f.do_step.expect("do_step"))(
                d.c(slot),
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
            if let Some(inst) = d.inst(slot) {
                inst.time = last;
            }
        }
        d.check(slot, "fmi3DoStep", s, &[last]);
    }

    fn restored(d: &mut Driver<'_>, slot: u8) {
        let mut t = f64::NAN;
        let get = d.fmu.f.get_float64.expect("fmi3GetFloat64");
        let time = d.fmu.time.expect("a 3.0 description declares time");
        // SAFETY: a live instance or NULL, one value reference and room for one value.
        let s = unsafe { get(d.c(slot), &time, 1, &mut t, 1) };
        d.restored_time(slot, "fmi3GetFloat64", s, t);
    }

    fn op(d: &mut Driver<'_>, op: &Op) {
        let f = d.fmu.f;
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
                d.release(*slot);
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
                    0 | 1 => d.fmu.declared.token.as_ptr(),
                    2 => wrong.as_ptr(),
                    _ => ptr::null(),
                };
                let c_resource = match resource % 3 {
                    0 => c"/opt/fuzz3/resources/".as_ptr(),
                    1 => c"".as_ptr(),
                    _ => ptr::null(),
                };
                let log: fmi3LogMessageCallback = if *logger { Some(record) } else { None };
                let n_required = (*required % 4) as usize;
                let required_vrs: Vec<u32> = d.fmu.vrs.iter().take(n_required).copied().collect();
                let c = if *me {
                    call!(f, instantiate_model_exchange, c_name, c_token, c_resource, false, *logging, env_ptr, log)
                } else {
                    let update: fmi3IntermediateUpdateCallback =
                        if *intermediate_update { Some(record_intermediate_update) } else { None };
                    call!(
                        f,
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
                    d.put(*slot, Some(Inst::new(c, interface, env)));
                }
            }
            Op::InstantiateScheduled { logger } => {
                let env = Box::new(Env3::default());
                let log: fmi3LogMessageCallback = if *logger { Some(record) } else { None };
                let c = call!(
                    f,
                    instantiate_scheduled_execution,
                    c"se".as_ptr(),
                    d.fmu.declared.token.as_ptr(),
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
            Op::Free(slot) => d.free(*slot),
            Op::SetDebugLogging(Logging { slot, on, categories, count }) => {
                let names =
                    [c"logEvents", c"logStatusWarning", c"logStatusError", c"logAll", c"nonsense%s", c"\xff\xfe"];
                let mut ptrs: Vec<fmi3String> =
                    categories.iter().map(|k| names.get(*k as usize % 8).map_or(ptr::null(), |n| n.as_ptr())).collect();
                let (n, null) = count.of(ptrs.len());
                let s = call!(f, set_debug_logging, d.c(*slot), *on, n, null_or(null, &mut ptrs));
                d.check(*slot, "fmi3SetDebugLogging", s, &[]);
            }
            Op::EnterInit(Start { slot, tolerance, start, stop }) => {
                let s = call!(
                    f,
                    enter_initialization_mode,
                    d.c(*slot),
                    tolerance.is_some(),
                    tolerance.map_or(0.0, F::get),
                    start.get(),
                    stop.is_some(),
                    stop.map_or(0.0, F::get)
                );
                began(d, *slot, s, start.get());
                d.check(*slot, "fmi3EnterInitializationMode", s, &[]);
            }
            Op::Initialize(slot) => {
                let c = d.c(*slot);
                let s = call!(f, enter_initialization_mode, c, false, 0.0, 0.0, false, 0.0);
                began(d, *slot, s, 0.0);
                d.check(*slot, "fmi3EnterInitializationMode", s, &[]);
                let s = call!(f, exit_initialization_mode, c);
                d.check(*slot, "fmi3ExitInitializationMode", s, &[]);
                if d.inst(*slot).is_some_and(|i| i.at.interface == Interface::ModelExchange) {
                    update_discrete_states(d, *slot, 0);
                    let s = call!(f, enter_continuous_time_mode, c);
                    d.check(*slot, "fmi3EnterContinuousTimeMode", s, &[]);
                }
            }
            Op::Simple { slot, which } => {
                let simple = [
                    ("fmi3ExitInitializationMode", f.exit_initialization_mode),
                    ("fmi3Terminate", f.terminate),
                    ("fmi3Reset", f.reset),
                    ("fmi3EnterEventMode", f.enter_event_mode),
                    ("fmi3EnterContinuousTimeMode", f.enter_continuous_time_mode),
                    ("fmi3EnterStepMode", f.enter_step_mode),
                    ("fmi3EvaluateDiscreteStates", f.evaluate_discrete_states),
                ];
                let (what, g) = simple[*which as usize % simple.len()];
                if d.simple(*slot, what, g) == OK && what == "fmi3Reset" {
                    if let Some(inst) = d.inst(*slot) {
                        inst.time = 0.0;
                    }
                }
            }
            Op::GetFloat64 { slot, vrs, count, extra, null_vrs, null_values } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                // nValues may differ from nValueReferences, never beyond the array.
                let n_values = if null { n } else { n + (*extra as usize % 3).min(1) };
                let mut out = vec![0.0; v.len().max(n_values.min(9)) + 1];
                let values = null_or(null || *null_values, &mut out);
                let s = call!(f, get_float64, d.c(*slot), null_or(null || *null_vrs, &mut v), n, values, n_values);
                let handed = if null || *null_values { &[][..] } else { &out[..n_values.min(out.len())] };
                d.check(*slot, "fmi3GetFloat64", s, handed);
            }
            Op::SetFloat64(reals) => d.set_reals(reals),
            Op::GetInteger { slot, ty, vrs, count } => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                // Room for the widest type, as bytes the FMU may write.
                let mut out = vec![0u64; v.len().max(1)];
                let (c, vp, p) = (d.c(*slot), null_or(null, &mut v), null_or(null, &mut out));
                let (what, s) = match ty % 10 {
                    0 => ("fmi3GetInt8", call!(f, get_int8, c, vp, n, p.cast(), n)),
                    1 => ("fmi3GetUInt8", call!(f, get_uint8, c, vp, n, p.cast(), n)),
                    2 => ("fmi3GetInt16", call!(f, get_int16, c, vp, n, p.cast(), n)),
                    3 => ("fmi3GetUInt16", call!(f, get_uint16, c, vp, n, p.cast(), n)),
                    4 => ("fmi3GetInt32", call!(f, get_int32, c, vp, n, p.cast(), n)),
                    5 => ("fmi3GetUInt32", call!(f, get_uint32, c, vp, n, p.cast(), n)),
                    6 => ("fmi3GetInt64", call!(f, get_int64, c, vp, n, p.cast(), n)),
                    7 => ("fmi3GetUInt64", call!(f, get_uint64, c, vp, n, p.cast(), n)),
                    8 => ("fmi3GetBoolean", call!(f, get_boolean, c, vp, n, p.cast(), n)),
                    _ => ("fmi3GetFloat32", call!(f, get_float32, c, vp, n, p.cast(), n)),
                };
                d.check(*slot, what, s, &[]);
            }
            Op::SetInteger { slot, ty, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let c = d.c(*slot);
                let vp = null_or(null, &mut v);
                macro_rules! set_as {
                    ($func:ident, $t:ty) => {{
                        let mut x: Vec<$t> = values.iter().map(|(_, x)| *x as $t).collect();
                        call!(f, $func, c, vp, n, null_or(null, &mut x), n)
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
                        ("fmi3SetBoolean", call!(f, set_boolean, c, vp, n, null_or(null, &mut x), n))
                    }
                };
                d.check(*slot, what, s, &[]);
            }
            Op::GetString(Gets { slot, vrs, count }) => {
                let mut v: Vec<u32> = vrs.iter().map(|r| d.vr(*r)).collect();
                let (n, null) = count.of(v.len());
                let mut out: Vec<fmi3String> = vec![ptr::null(); v.len()];
                let s = call!(f, get_string, d.c(*slot), null_or(null, &mut v), n, null_or(null, &mut out), n);
                d.check(*slot, "fmi3GetString", s, &[]);
            }
            Op::SetString(Strings { slot, values, count }) => d.set_strings(*slot, values, *count),
            Op::Refused { slot, which, vr } => {
                let (c, r) = (d.c(*slot), d.vr(*vr));
                let (mut size, mut b, mut interval) = (0usize, ptr::null::<u8>(), 0.0);
                let mut q: fmi3IntervalQualifier = 0;
                let (what, s) = match which % 10 {
                    0 => ("fmi3GetBinary", call!(f, get_binary, c, &r, 1, &mut size, &mut b, 1)),
                    1 => ("fmi3SetBinary", call!(f, set_binary, c, &r, 1, &0usize, &ptr::null(), 1)),
                    2 => ("fmi3GetClock", call!(f, get_clock, c, &r, 1, &mut false)),
                    3 => ("fmi3SetClock", call!(f, set_clock, c, &r, 1, &true)),
                    4 => ("fmi3GetIntervalDecimal", call!(f, get_interval_decimal, c, &r, 1, &mut interval, &mut q)),
                    5 => ("fmi3SetShiftFraction", call!(f, set_shift_fraction, c, &r, 1, &1u64, &1u64)),
                    6 => ("fmi3EnterConfigurationMode", call!(f, enter_configuration_mode, c)),
                    7 => ("fmi3ExitConfigurationMode", call!(f, exit_configuration_mode, c)),
                    8 => (
                        "fmi3GetNumberOfVariableDependencies",
                        call!(f, get_number_of_variable_dependencies, c, r, &mut size),
                    ),
                    _ => ("fmi3ActivateModelPartition", call!(f, activate_model_partition, c, r, 0.0)),
                };
                assert_eq!(s, ERROR, "{what}: a function of a feature this FMU does not have");
                d.check(*slot, what, s, &[]);
            }
            Op::DoStep { slot, current, h, nulls } => d.step(*slot, *current, h.get(), *nulls),
            Op::Run(Steps { slot, steps, h, input }) => d.run_steps(*slot, *steps, *h, *input),
            Op::UpdateDiscreteStates { slot, null } => update_discrete_states(d, *slot, *null),
            Op::CompletedIntegratorStep { slot, null } => {
                let (mut enter, mut stop) = (false, false);
                let s = if *null {
                    call!(f, completed_integrator_step, d.c(*slot), true, ptr::null_mut(), ptr::null_mut())
                } else {
                    call!(f, completed_integrator_step, d.c(*slot), true, &mut enter, &mut stop)
                };
                d.check(*slot, "fmi3CompletedIntegratorStep", s, &[]);
            }
            Op::SetTime(SetTime { slot, t }) => d.set_time(*slot, *t),
            Op::SetStates(SetStates { slot, values, count }) => d.set_states(*slot, values, *count),
            Op::GetVector(Vector { slot, which, count, null }) => d.get_vector(*slot, *which, *count, *null),
            Op::GetNumber { slot, indicators, null } => {
                let mut n = usize::MAX;
                let p = if *null { ptr::null_mut() } else { &mut n as *mut usize };
                let c = d.c(*slot);
                let (what, s, want) = if *indicators {
                    (
                        "fmi3GetNumberOfEventIndicators",
                        call!(f, get_number_of_event_indicators, c, p),
                        d.fmu.declared.event_indicators,
                    )
                } else {
                    (
                        "fmi3GetNumberOfContinuousStates",
                        call!(f, get_number_of_continuous_states, c, p),
                        d.fmu.declared.states,
                    )
                };
                assert!(s != OK || n == want, "{what}: {n}, but modelDescription.xml says {want}");
                d.check(*slot, what, s, &[]);
            }
            Op::Derivative { slot, adjoint, unknowns, knowns, seed, n_seed, n_out } => {
                let mut u: Vec<u32> = unknowns.iter().map(|r| d.vr(*r)).collect();
                let mut k: Vec<u32> = knowns.iter().map(|r| d.vr(*r)).collect();
                let (seed_len, out_len) = if *adjoint { (u.len(), k.len()) } else { (k.len(), u.len()) };
                let (ns, null_seed) = n_seed.of(seed_len);
                let (no, null_out) = n_out.of(out_len);
                let mut seeds = vec![seed.get(); seed_len];
                let mut out = vec![0.0; out_len];
                let g = if *adjoint { f.get_adjoint_derivative } else { f.get_directional_derivative };
                // SAFETY: arrays of at least the counts passed, or NULL.
                let s = unsafe {
                    (g.expect("derivative"))(
                        d.c(*slot),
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
                d.check(*slot, what, s, handed);
            }
            Op::OutputDerivatives { slot, values, count } => {
                let mut v: Vec<u32> = values.iter().map(|(r, _)| d.vr(*r)).collect();
                let mut orders: Vec<i32> = values.iter().map(|(_, k)| *k).collect();
                let (n, null) = count.of(v.len());
                let mut out = vec![0.0; v.len()];
                let s = call!(
                    f,
                    get_output_derivatives,
                    d.c(*slot),
                    null_or(null, &mut v),
                    n,
                    null_or(null, &mut orders),
                    null_or(null, &mut out),
                    n
                );
                let handed = if null { &[][..] } else { &out[..n.min(out.len())] };
                d.check(*slot, "fmi3GetOutputDerivatives", s, handed);
            }
            Op::State(StateCall { slot, op }) => state_op(d, *slot, op),
        }
    }
}

/// After fmi3EnterInitializationMode returned `s` with startTime `start`.
fn began(d: &mut Driver<'_>, slot: u8, s: fmi3Status, start: f64) {
    if s == OK || s == WARNING {
        if let Some(inst) = d.inst(slot) {
            inst.time = start;
        }
    }
}

fn update_discrete_states(d: &mut Driver<'_>, slot: u8, null: u8) {
    let (mut a, mut b, mut c, mut x, mut e, mut next) = (false, false, false, false, false, f64::NAN);
    // `null` chooses which of the six outputs is NULL (none above 5).
    let flag = |k: u8, p: &mut bool| if null % 8 == k { ptr::null_mut() } else { p as *mut bool };
    let f = d.fmu.f;
    // SAFETY: a live instance or NULL, and writable outputs or NULL.
    let s = unsafe {
        (f.update_discrete_states.expect("update_discrete_states"))(
            d.c(slot),
            flag(0, &mut a),
            flag(1, &mut b),
            flag(2, &mut c),
            flag(3, &mut x),
            flag(4, &mut e),
            if null % 8 == 5 { ptr::null_mut() } else { &mut next },
        )
    };
    let handed = if e { vec![next] } else { Vec::new() };
    d.check(slot, "fmi3UpdateDiscreteStates", s, &handed);
}
