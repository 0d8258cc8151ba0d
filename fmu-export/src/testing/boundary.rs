//! The boundary tests every FMU of the workspace runs: the life cycle of each interface, a
//! call-sequence fuzzer checked against the standard's state machine, refusal of NaN, many
//! instances on many threads, and flat memory over many life cycles. An FMU crate runs them
//! all with `fmu_export::boundary_tests!(MyModel);` in one of its test files.
//!
//! The oracle (`testing::oracle`) is written from FMI 2.0 sections 4.2.4 (Co-Simulation) and
//! 3.2.3 (Model Exchange), not from `phase.rs`. It takes from the model only what the model
//! declares, as a master would from modelDescription.xml: value references, causality,
//! variability and the start values; which call is allowed when, and what a call must return,
//! comes from the standard.

use std::ffi::{c_char, CStr, CString};
use std::ptr;

use fmi_sys::fmi2::*;

use super::oracle::Version::Fmi2;
use super::oracle::{self, Call, State as St};
use super::{callbacks, event_info, Declared, Log, LogLine};
use crate::core::model::{FmuModel, Interface};
use crate::core::table::{Carrier, Causality, Value, Variability};
use crate::fmi2::functions::Functions;

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// One settable variable as a master knows it from modelDescription.xml.
#[derive(Debug, Clone)]
pub struct Settable {
    pub vr: u32,
    pub name: &'static str,
    pub start: Value,
    pub causality: Causality,
    pub variability: Variability,
}

/// An FMU under test: its functions and what its model description declares.
pub struct Subject {
    pub name: &'static str,
    pub f: &'static Functions,
    pub declared: Declared,
    pub settable: Vec<Settable>,
    /// Real outputs: what a master reads after each step.
    pub outputs: Vec<u32>,
}

impl Subject {
    pub fn of<M: FmuModel>(f: &'static Functions) -> Subject {
        let table = M::table();
        let mut start = M::new();
        Subject {
            name: M::MODEL_IDENTIFIER,
            f,
            declared: Declared::of::<M>(),
            settable: table
                .variables
                .iter()
                .filter(|v| v.is_settable())
                .map(|v| Settable {
                    vr: v.vr,
                    name: v.name,
                    start: start.get(v.key).expect("a start value can be read"),
                    causality: v.causality,
                    variability: v.variability,
                })
                .collect(),
            outputs: table
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output && v.ty.carrier() == Carrier::Real)
                .map(|v| v.vr)
                .collect(),
        }
    }
}

/// One instance, freed on drop; its log is owned here and outlives it.
pub struct Fmu<'s> {
    pub s: &'s Subject,
    pub c: fmi2Component,
    pub log: Box<Log>,
    _name: CString,
}

macro_rules! call {
    ($fmu:expr, $func:ident $(, $arg:expr)*) => {{
        // SAFETY: the harness passes the pointers the FMI contract asks for: a live instance,
        // arrays of the stated lengths, writable outputs.
        unsafe { ($fmu.s.f.$func.expect(concat!("FUNCTIONS has ", stringify!($func))))($fmu.c $(, $arg)*) }
    }};
}

impl<'s> Fmu<'s> {
    /// Instantiates for `kind` with logging on; None if the FMU refuses.
    pub fn new(s: &'s Subject, name: &str, kind: fmi2Type) -> Option<Fmu<'s>> {
        let log = Box::new(Log::default());
        let cb = callbacks(&*log);
        let name = CString::new(name).expect("no NUL");
        let location = c"file:///opt/fmu-export-boundary/resources";
        // SAFETY: valid C strings and callbacks that live during the call; the log outlives the instance.
        let c = unsafe {
            (s.f.instantiate.expect("FUNCTIONS has instantiate"))(
                name.as_ptr(),
                kind,
                s.declared.token.as_ptr(),
                location.as_ptr(),
                &cb,
                0,
                1,
            )
        };
        (!c.is_null()).then(|| Fmu { s, c, log, _name: name })
    }

    pub fn cs(s: &'s Subject, name: &str) -> Fmu<'s> {
        Fmu::new(s, name, fmi2Type_fmi2CoSimulation)
            .unwrap_or_else(|| panic!("{}: fmi2Instantiate refused Co-Simulation", s.name))
    }

    pub fn setup(&self, start: f64) -> fmi2Status {
        call!(self, setup_experiment, 0, 0.0, start, 0, 0.0)
    }

    pub fn enter_init(&self) -> fmi2Status {
        call!(self, enter_initialization_mode)
    }

    pub fn exit_init(&self) -> fmi2Status {
        call!(self, exit_initialization_mode)
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        call!(self, do_step, t, h, 1)
    }

    pub fn terminate(&self) -> fmi2Status {
        call!(self, terminate)
    }

    pub fn reset(&self) -> fmi2Status {
        call!(self, reset)
    }

    pub fn set_real(&self, vr: u32, x: f64) -> fmi2Status {
        call!(self, set_real, &vr, 1, &x)
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = call!(self, get_real, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
        (s, out)
    }

    /// Sets a variable to `value` through the function of its type.
    pub fn set(&self, vr: u32, value: &Value) -> fmi2Status {
        match value {
            Value::Real(x) => self.set_real(vr, *x),
            Value::Integer(i) => call!(self, set_integer, &vr, 1, i),
            Value::Boolean(b) => call!(self, set_boolean, &vr, 1, &(*b as fmi2Boolean)),
            Value::String(text) => {
                let text = CString::new(text.as_str()).expect("no NUL");
                call!(self, set_string, &vr, 1, &text.as_ptr())
            }
        }
    }

    /// Reads a variable back through the function of the type of `like`.
    pub fn get(&self, vr: u32, like: &Value) -> (fmi2Status, Value) {
        match like {
            Value::Real(_) => {
                let (s, v) = self.get_reals(&[vr]);
                (s, Value::Real(v[0]))
            }
            Value::Integer(_) => {
                let mut i: fmi2Integer = 0;
                (call!(self, get_integer, &vr, 1, &mut i), Value::Integer(i))
            }
            Value::Boolean(_) => {
                let mut b: fmi2Boolean = -1;
                (call!(self, get_boolean, &vr, 1, &mut b), Value::Boolean(b != 0))
            }
            Value::String(_) => {
                let mut p: fmi2String = ptr::null();
                let s = call!(self, get_string, &vr, 1, &mut p);
                // SAFETY: with fmi2OK the FMU wrote a NUL-terminated string that stays valid
                // until its next fmi2GetString.
                let text = if s == OK && !p.is_null() {
                    unsafe { CStr::from_ptr(p as *const c_char) }.to_string_lossy().into_owned()
                } else {
                    String::new()
                };
                (s, Value::String(text))
            }
        }
    }

    pub fn lines(&self) -> Vec<LogLine> {
        self.log.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    pub fn errors(&self) -> Vec<String> {
        self.lines().into_iter().filter(|l| l.status >= ERROR).map(|l| l.message).collect()
    }

    /// Setup from 0, start values written back, initialization entered and left.
    pub fn initialize(&self) {
        assert_eq!(self.setup(0.0), OK, "{}: fmi2SetupExperiment {:?}", self.s.name, self.errors());
        assert_eq!(self.enter_init(), OK, "{}: fmi2EnterInitializationMode {:?}", self.s.name, self.errors());
        for v in &self.s.settable {
            assert_eq!(
                self.set(v.vr, &v.start),
                OK,
                "{}: setting {} to its start value {:?}: {:?}",
                self.s.name,
                v.name,
                v.start,
                self.errors()
            );
        }
        assert_eq!(self.exit_init(), OK, "{}: fmi2ExitInitializationMode {:?}", self.s.name, self.errors());
    }

    /// `n` steps of `h` from `t0`, each followed by reading every Real output; their sum.
    pub fn run(&self, t0: f64, h: f64, n: usize) -> f64 {
        let mut sum = 0.0;
        for k in 0..n {
            let t = t0 + k as f64 * h;
            assert_eq!(self.step(t, h), OK, "{}: fmi2DoStep at {t}: {:?}", self.s.name, self.errors());
            let (s, y) = self.get_reals(&self.s.outputs);
            assert_eq!(s, OK, "{}: fmi2GetReal of the outputs: {:?}", self.s.name, self.errors());
            assert!(y.iter().all(|v| v.is_finite()), "{}: an output is not finite after a step: {y:?}", self.s.name);
            sum += y.iter().sum::<f64>();
        }
        sum
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.s.f.free_instance.expect("FUNCTIONS has free_instance"))(self.c) }
    }
}

/// Co-Simulation from instantiation to free, twice over a reset, with identical results;
/// Model Exchange through its first integrator step, where the model has states.
pub fn life_cycle(s: &Subject) {
    let f = Fmu::cs(s, "life-cycle");
    f.initialize();
    let first = f.run(0.0, 1e-3, 200);
    assert_eq!(f.terminate(), OK);
    assert_eq!(f.reset(), OK, "fmi2Reset after fmi2Terminate");
    f.initialize();
    let again = f.run(0.0, 1e-3, 200);
    assert_eq!(
        first.to_bits(),
        again.to_bits(),
        "{}: fmi2Reset did not give back the start: {first} then {again}",
        s.name
    );
    assert!(f.errors().is_empty(), "{}: {:?}", s.name, f.errors());
    if s.declared.states == 0 {
        assert!(Fmu::new(s, "me", fmi2Type_fmi2ModelExchange).is_none(), "{}: no states, so no Model Exchange", s.name);
        return;
    }
    let me = Fmu::new(s, "model-exchange", fmi2Type_fmi2ModelExchange).expect("Model Exchange is offered");
    me.initialize();
    let mut info = event_info();
    assert_eq!(call!(me, new_discrete_states, &mut info), OK);
    assert_eq!(call!(me, enter_continuous_time_mode), OK);
    let (mut x, mut dx) = (vec![f64::NAN; s.declared.states], vec![f64::NAN; s.declared.states]);
    assert_eq!(call!(me, get_continuous_states, x.as_mut_ptr(), s.declared.states), OK);
    assert_eq!(call!(me, get_derivatives, dx.as_mut_ptr(), s.declared.states), OK, "{:?}", me.errors());
    assert!(x.iter().chain(&dx).all(|v| v.is_finite()), "{}: states {x:?}, derivatives {dx:?}", s.name);
    let mut z = vec![f64::NAN; s.declared.event_indicators];
    assert_eq!(call!(me, get_event_indicators, z.as_mut_ptr(), s.declared.event_indicators), OK);
    assert!(z.iter().all(|v| v.is_finite()));
    // One explicit Euler step, as the simplest importer would take it.
    let h = 1e-3;
    let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
    assert_eq!(call!(me, set_time, h), OK);
    assert_eq!(call!(me, set_continuous_states, next.as_ptr(), s.declared.states), OK);
    let (mut enter, mut stop) = (-1 as fmi2Boolean, -1 as fmi2Boolean);
    assert_eq!(call!(me, completed_integrator_step, 1, &mut enter, &mut stop), OK);
    assert!(stop == 0 && (enter == 0 || enter == 1));
    assert_eq!(me.terminate(), OK);
    assert!(me.errors().is_empty(), "{}: {:?}", s.name, me.errors());
}

/// Every settable Real refuses NaN and the infinities with fmi2Error and a logged reason,
/// and keeps its value.
pub fn non_finite_reals_are_refused(s: &Subject) {
    for v in s.settable.iter().filter(|v| matches!(v.start, Value::Real(_))) {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let f = Fmu::cs(s, "nan");
            assert_eq!(f.set_real(v.vr, bad), ERROR, "{}: {} = {bad} must be refused", s.name, v.name);
            assert!(!f.errors().is_empty(), "{}: refusing {} = {bad} logs why", s.name, v.name);
            assert_eq!(f.reset(), OK, "fmi2Reset after fmi2Error");
            f.initialize();
            assert_eq!(f.get(v.vr, &v.start), (OK, v.start.clone()), "{}: {} keeps its value", s.name, v.name);
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Op {
    Setup,
    EnterInit,
    ExitInit,
    Step,
    Terminate,
    Reset,
    GetOutputs,
    /// Set the k-th settable variable to its start value.
    SetStart(usize),
    /// fmi2GetFMUstate, then at once fmi2SetFMUstate and fmi2FreeFMUstate.
    StateRoundTrip,
    /// fmi2GetReal with a NULL value array: always an error.
    NullArray,
}

/// What the standard says a call returns in phase `st`, and the phase after it (the shared
/// rules of `testing::oracle`); a call that is not allowed returns fmi2Error and leaves the
/// instance in the error state.
fn oracle(s: &Subject, op: Op, st: St) -> (fmi2Status, St) {
    let cs = Interface::CoSimulation;
    let call = match op {
        Op::Setup => Call::SetupExperiment,
        Op::EnterInit => Call::EnterInitializationMode,
        Op::ExitInit => Call::ExitInitializationMode,
        Op::Step => Call::DoStep,
        Op::Terminate => Call::Terminate,
        Op::Reset => Call::Reset,
        Op::GetOutputs | Op::NullArray => Call::Get,
        Op::SetStart(_) => Call::Set,
        Op::StateRoundTrip => Call::FmuState,
    };
    let allowed = match op {
        Op::NullArray => false,
        Op::SetStart(k) => {
            let v = &s.settable[k];
            oracle::Settable::of(v.causality, v.variability).is_some_and(|kind| Fmi2.settable(cs, kind, st))
        }
        _ => Fmi2.allowed(cs, call, st),
    };
    let status = if allowed { OK } else { ERROR };
    (status, Fmi2.after(cs, Some(call), Some(st), status).expect("a known state stays known"))
}

/// A small, seeded generator: the same seed gives the same cases on every machine.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n as u64) as usize
    }
}

/// `cases` random call sequences of up to `ops` calls, each status checked against the
/// oracle; every fmi2Error is explained by a logged error, and every Real read with fmi2OK is
/// finite. Returns the number of calls made.
pub fn call_sequences(s: &Subject, cases: usize, ops: usize, seed: u64) -> u64 {
    let mut rng = Rng(seed | 1);
    let mut calls = 0;
    for case in 0..cases {
        let f = Fmu::cs(s, "fuzz");
        let (mut st, mut time) = (St::Instantiated, 0.0);
        for i in 0..1 + rng.below(ops) {
            let op = match rng.below(10) {
                0 => Op::Setup,
                1 => Op::EnterInit,
                2 => Op::ExitInit,
                3 | 4 => Op::Step,
                5 => Op::Terminate,
                6 if rng.below(4) == 0 => Op::Reset,
                6 => Op::GetOutputs,
                7 if !s.settable.is_empty() => Op::SetStart(rng.below(s.settable.len())),
                8 => Op::StateRoundTrip,
                9 if rng.below(8) == 0 => Op::NullArray,
                _ => Op::GetOutputs,
            };
            let (expected, next) = oracle(s, op, st);
            let lines_before = f.lines().len();
            let status = match op {
                Op::Setup => f.setup(0.0),
                Op::EnterInit => f.enter_init(),
                Op::ExitInit => f.exit_init(),
                Op::Step => f.step(time, 1e-3),
                Op::Terminate => f.terminate(),
                Op::Reset => f.reset(),
                Op::GetOutputs => {
                    let (status, y) = f.get_reals(&s.outputs);
                    assert!(
                        status != OK || y.iter().all(|v| v.is_finite()),
                        "{}: case {case}: non-finite output {y:?} with fmi2OK",
                        s.name
                    );
                    status
                }
                Op::SetStart(k) => f.set(s.settable[k].vr, &s.settable[k].start),
                Op::StateRoundTrip => {
                    let mut state: fmi2FMUstate = ptr::null_mut();
                    let got = call!(f, get_fmu_state, &mut state);
                    if got == OK {
                        assert_eq!(
                            call!(f, set_fmu_state, state),
                            OK,
                            "{}: case {case}: restoring a snapshot just taken",
                            s.name
                        );
                        assert_eq!(call!(f, free_fmu_state, &mut state), OK);
                    }
                    got
                }
                Op::NullArray => call!(f, get_real, s.outputs.as_ptr(), s.outputs.len().max(1), ptr::null_mut()),
            };
            calls += 1;
            assert_eq!(
                status, expected,
                "{}: case {case} (seed {seed}), call {i}: {op:?} in {st:?} returned {status}, the standard says {expected}; log {:?}",
                s.name,
                f.lines()
            );
            if status >= ERROR {
                assert!(
                    f.lines()[lines_before..].iter().any(|l| l.status >= ERROR),
                    "{}: {op:?} failed without saying why",
                    s.name
                );
            }
            if matches!(op, Op::Step) && status == OK {
                time += 1e-3;
            }
            if matches!(op, Op::Reset | Op::Setup) && status == OK {
                time = 0.0;
            }
            st = next;
        }
    }
    calls
}

/// `threads` threads, each with its own instances, run the same life cycle at once and get
/// what one thread alone gets.
pub fn instances_on_threads(s: &Subject, threads: usize) {
    let alone = {
        let f = Fmu::cs(s, "alone");
        f.initialize();
        f.run(0.0, 1e-3, 500)
    };
    std::thread::scope(|scope| {
        let runs: Vec<_> = (0..threads)
            .map(|k| {
                scope.spawn(move || {
                    let f = Fmu::cs(s, &format!("thread-{k}"));
                    f.initialize();
                    f.run(0.0, 1e-3, 500)
                })
            })
            .collect();
        for r in runs {
            assert_eq!(
                r.join().expect("no thread panics").to_bits(),
                alone.to_bits(),
                "{}: a thread got other numbers",
                s.name
            );
        }
    });
}

/// The bytes the process's allocator has handed out and not taken back, in every malloc arena
/// (glibc's mallinfo2). Not resident memory: freed pages stay resident, so a small leak would
/// fill them unseen until it outgrew them.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn heap_bytes_in_use() -> Option<u64> {
    // SAFETY: mallinfo2 only reads the allocator's counters.
    let info = unsafe { libc::mallinfo2() };
    Some((info.uordblks + info.hblkhd) as u64)
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn heap_bytes_in_use() -> Option<u64> {
    None
}

/// `cycles` full life cycles with a snapshot each, after a warm-up: the heap in use grows by
/// less than `slack` bytes, so nothing is kept per instance after it is freed. The count is the
/// whole process's, so the test program runs this test again alone (`test` is its name) in a
/// child process: the other tests of the binary would allocate and free on other threads
/// meanwhile, and a free there hides a leak here.
pub fn memory_stays_flat(s: &Subject, test: &str, cycles: usize, slack: u64) {
    const ALONE: &str = "FMI2_EXPORT_MEMORY_TEST_ALONE";
    // Without the allocator's counters (not glibc) there is nothing to measure, alone or not.
    if heap_bytes_in_use().is_none() {
        return;
    }
    if std::env::var_os(ALONE).is_none() {
        let exe = std::env::current_exe().expect("the test program's path");
        let out = std::process::Command::new(exe)
            .args([test, "--exact", "--test-threads=1", "--nocapture"])
            .env(ALONE, "1")
            .output()
            .expect("the test program runs again");
        let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        // A name that matches no test passes with "0 passed".
        assert!(out.status.success() && text.contains("1 passed"), "{}: {test} alone:\n{text}", s.name);
        return;
    }
    let cycle = || {
        let f = Fmu::cs(s, "memory");
        f.initialize();
        f.run(0.0, 1e-3, 20);
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(call!(f, get_fmu_state, &mut state), OK);
        // Left for fmi2FreeInstance to free, as a careless master would.
    };
    for _ in 0..cycles / 10 {
        cycle();
    }
    let before = heap_bytes_in_use().expect("checked above");
    for _ in 0..cycles {
        cycle();
    }
    let after = heap_bytes_in_use().expect("checked above");
    assert!(
        after < before + slack,
        "{}: the heap in use grew from {before} to {after} bytes over {cycles} life cycles",
        s.name
    );
}

/// Defines the boundary tests of `$model` (whose crate called `export_fmu!`) as `#[test]`
/// functions of the calling test file.
#[macro_export]
macro_rules! boundary_tests {
    ($model:ty, $functions:expr) => {
        fn boundary_subject() -> $crate::testing::boundary::Subject {
            $crate::testing::boundary::Subject::of::<$model>(&$functions)
        }

        #[test]
        fn boundary_life_cycle_of_each_interface() {
            $crate::testing::boundary::life_cycle(&boundary_subject());
        }

        #[test]
        fn boundary_non_finite_reals_are_refused() {
            $crate::testing::boundary::non_finite_reals_are_refused(&boundary_subject());
        }

        #[test]
        fn boundary_call_sequences_follow_the_state_machine() {
            let cases = std::env::var("BOUNDARY_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
            let calls = $crate::testing::boundary::call_sequences(&boundary_subject(), cases, 40, 20261215);
            println!("{calls} calls in {cases} cases");
        }

        #[test]
        fn boundary_sixteen_instances_on_sixteen_threads() {
            $crate::testing::boundary::instances_on_threads(&boundary_subject(), 16);
        }

        #[test]
        fn boundary_forged_states_are_refused() {
            $crate::testing::forge::forged_boundary_fields_are_refused(&boundary_subject());
        }

        #[test]
        fn boundary_memory_stays_flat() {
            // The name libtest gives this function: its module path without the crate's name.
            let name = match module_path!().split_once("::") {
                Some((_, module)) => format!("{module}::boundary_memory_stays_flat"),
                None => "boundary_memory_stays_flat".to_owned(),
            };
            $crate::testing::boundary::memory_stays_flat(&boundary_subject(), &name, 2000, 16 << 10);
        }
    };
}
