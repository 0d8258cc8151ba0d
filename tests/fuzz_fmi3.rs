//! Call-sequence fuzzing of the FMI 3.0 C ABI, Co-Simulation and Model Exchange instances
//! alike: proptest drives arbitrary sequences of 3.0 calls (through the function table an
//! importer has, `exports3::FUNCTIONS3`), with good and bad arguments, in any order, and
//! checks every status against the FMI 3.0 state machines as `fmu_export::testing::oracle`
//! writes them from the standard (not from `fmu-export/src/fmi3/phase.rs`).
//!
//! Checked after every call: nothing panics or aborts, no fmi3Fatal (no panic hook here); a
//! call the standard does not allow in the instance's state returns fmi3Error; an allowed
//! call returns what the oracle expects of its arguments (fmi3OK or fmi3Warning for a
//! well-formed call on physical values, fmi3Error for a malformed one, any status where the
//! model may refuse); every status but fmi3OK is explained by a log line of that status
//! (section 2.3.1: "If a function does not return fmi3OK, it must provide the reason by
//! calling logMessage at least once with this status"; warnings and discards only while
//! their categories are on), no line has a status above the call's, every line has a
//! declared category and reaches this instance's environment only (the 3.0 logger has no
//! instance name: the environment is how an importer tells instances apart); every Float64
//! handed out with fmi3OK or fmi3Warning is finite; the continuous states read back what was
//! last set, through FMU states.
//!
//! FUZZ_CASES bounds the number of cases (default 3000, about 3 s), FUZZ_SEED fixes the seed.

mod common;

use common::{described_vr, vr, LogLine, DERIVATIVES, NX, STATES};
use fmi_sys::fmi3::*;
use fmu_export::testing::fmi3::{Fmu3, Kind, DISCARD, ERROR, FATAL, OK, WARNING};
use fmu_export::testing::oracle::Version::Fmi3;
use fmu_export::testing::oracle::{Call, Settable, State as St};
use fmu_export::Interface;
use oscillatable_pack_chassis::exports3::FUNCTIONS3;
use oscillatable_pack_chassis::ExportedModel;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::ptr;

macro_rules! call {
    ($func:ident $(, $arg:expr)*) => {{
        // SAFETY: the fuzzer passes a live instance or NULL, arrays of the lengths it passes
        // (or NULL with length 0), and writable outputs or NULL.
        unsafe { (FUNCTIONS3.$func.expect(stringify!($func)))($($arg),*) }
    }};
}

/// A settable (or not) Float64 of the chassis, by what the standard's rules distinguish.
#[derive(Debug, Clone, Copy)]
enum Var {
    Delta,
    Vx,
    Mu,
    /// Tunable parameters.
    Kb,
    PackStrokeMax,
    /// A fixed parameter.
    Mass,
    /// An output: never settable.
    YawRate,
}

impl Var {
    fn name(self) -> &'static str {
        match self {
            Var::Delta => "delta",
            Var::Vx => "vx",
            Var::Mu => "mu",
            Var::Kb => "Kb",
            Var::PackStrokeMax => "packStrokeMax",
            Var::Mass => "m",
            Var::YawRate => "yawRate",
        }
    }

    fn kind(self) -> Option<Settable> {
        match self {
            Var::Delta | Var::Vx | Var::Mu => Some(Settable::Input),
            Var::Kb | Var::PackStrokeMax => Some(Settable::TunableParameter),
            Var::Mass => Some(Settable::FixedParameter),
            Var::YawRate => None,
        }
    }

    /// Whether the model spec (sections 2 and 3) refuses `x` for this variable in every
    /// state, and whether `x` is within the paper's vehicle (a run on such values computes).
    fn judge(self, x: f64) -> (bool, bool) {
        if !x.is_finite() {
            return (true, false);
        }
        match self {
            Var::Delta => (false, x.abs() <= 0.3),
            Var::Vx => (x < 0.0, (0.0..=60.0).contains(&x)),
            Var::Mu => (!(x > 0.0 && x <= 2.0), (0.05..=2.0).contains(&x)),
            Var::Kb => (false, (500.0..=5000.0).contains(&x)),
            Var::PackStrokeMax => (false, (0.05..=0.5).contains(&x)),
            Var::Mass => (false, (800.0..=3000.0).contains(&x)),
            Var::YawRate => (false, false),
        }
    }
}

#[derive(Debug, Clone)]
enum Op {
    EnterInit {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    ExitInit,
    Terminate,
    Reset,
    /// fmi3SetDebugLogging with no category, a declared one, or an unknown one.
    SetDebugLogging {
        on: bool,
        category: Option<u8>,
    },
    SetFloat64 {
        var: Var,
        value: f64,
    },
    /// fmi3SetInt64 of the Enumeration `dynamics` (fixed): 1 linear, 2 nonlinear.
    SetDynamics(i64),
    /// fmi3GetFloat64 of outputs, time and the event indicators, maybe an unknown value
    /// reference or nValues != nValueReferences.
    GetFloat64 {
        unknown: bool,
        wrong_count: bool,
    },
    /// fmi3GetInt64 of `dynamics`, fmi3GetBoolean of `packLocked`, or fmi3GetString of
    /// `dynamics` (the wrong type).
    GetOthers(u8),
    /// A function of a type or a capability this FMU does not have.
    Refused(u8),
    DoStep {
        now: bool,
        t: f64,
        h: f64,
    },
    /// Set delta, fmi3DoStep at the FMU's time, `steps` times.
    Run {
        steps: u8,
        h: f64,
        delta: f64,
    },
    EnterEventMode,
    UpdateDiscreteStates {
        null: bool,
    },
    EnterContinuousTimeMode,
    EnterStepMode,
    CompletedIntegratorStep {
        null: bool,
    },
    SetTime(f64),
    SetStates {
        n: usize,
        x: [f64; NX],
    },
    /// States, derivatives, event indicators or nominals, with a length.
    GetVector {
        which: u8,
        n: usize,
    },
    GetNumber {
        indicators: bool,
        null: bool,
    },
    Derivative {
        adjoint: bool,
        wrong_len: bool,
    },
    OutputDerivatives {
        order: i32,
    },
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    /// Serialize the held state and read it back, maybe with one byte changed.
    Serialization {
        flip: Option<(u16, u8)>,
    },
    /// A call with a NULL instance.
    Null(u8),
    /// fmi3Reset and the calls that reach Step Mode or Continuous-Time Mode.
    Restart {
        nonlinear: bool,
    },
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -0.3..0.3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => -1e6..1e6f64,
        1 => Just(1e300),
    ]
}

fn var() -> impl Strategy<Value = Var> {
    prop::sample::select(vec![Var::Delta, Var::Vx, Var::Mu, Var::Kb, Var::PackStrokeMax, Var::Mass, Var::YawRate])
}

/// A value near what `var` takes, or a bad one.
fn value_of(v: Var) -> BoxedStrategy<f64> {
    let good = match v {
        Var::Delta | Var::YawRate => -0.3..0.3f64,
        Var::Vx => 0.0..60.0f64,
        Var::Mu => 0.05..2.0f64,
        Var::Kb => 500.0..5000.0f64,
        Var::PackStrokeMax => 0.05..0.5f64,
        Var::Mass => 800.0..3000.0f64,
    };
    prop_oneof![6 => good, 1 => Just(-1.0), 1 => Just(0.0), 2 => real()].boxed()
}

fn op() -> impl Strategy<Value = Op> {
    let time = prop_oneof![4 => 0.0..10.0f64, 1 => real()];
    prop_oneof![
        2 => (prop::option::of(prop_oneof![Just(1e-6), Just(0.0), Just(f64::NAN)]), prop_oneof![4 => Just(0.0), 1 => real()], prop::option::weighted(0.3, prop_oneof![Just(10.0), Just(-1.0), Just(f64::INFINITY)]))
            .prop_map(|(tolerance, start, stop)| Op::EnterInit { tolerance, start, stop }),
        2 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => (any::<bool>(), prop::option::of(0u8..8)).prop_map(|(on, category)| Op::SetDebugLogging { on, category }),
        6 => var().prop_flat_map(|v| value_of(v).prop_map(move |value| Op::SetFloat64 { var: v, value })),
        1 => prop::sample::select(vec![1i64, 2, 2, 0, 3, 1 << 40]).prop_map(Op::SetDynamics),
        4 => (prop::bool::weighted(0.1), prop::bool::weighted(0.1)).prop_map(|(unknown, wrong_count)| Op::GetFloat64 { unknown, wrong_count }),
        1 => (0u8..3).prop_map(Op::GetOthers),
        2 => any::<u8>().prop_map(Op::Refused),
        3 => (prop::bool::weighted(0.8), real(), prop_oneof![6 => 1e-3..0.1f64, 1 => Just(0.0), 1 => Just(-0.01), 1 => real()])
            .prop_map(|(now, t, h)| Op::DoStep { now, t, h }),
        2 => (1u8..30, 1e-3..0.05f64, -0.1..0.1f64).prop_map(|(steps, h, delta)| Op::Run { steps, h, delta }),
        2 => Just(Op::EnterEventMode),
        2 => prop::bool::weighted(0.1).prop_map(|null| Op::UpdateDiscreteStates { null }),
        2 => Just(Op::EnterContinuousTimeMode),
        1 => Just(Op::EnterStepMode),
        2 => prop::bool::weighted(0.1).prop_map(|null| Op::CompletedIntegratorStep { null }),
        2 => time.prop_map(Op::SetTime),
        3 => (prop_oneof![6 => Just(NX), 1 => Just(4usize), 1 => Just(0usize)], prop_oneof![6 => prop::array::uniform10(-0.3..0.3f64), 1 => prop::array::uniform10(real())])
            .prop_map(|(n, x)| Op::SetStates { n, x }),
        3 => (0u8..4, prop_oneof![6 => Just(usize::MAX), 1 => Just(1usize), 1 => Just(0usize)]).prop_map(|(which, n)| Op::GetVector { which, n }),
        1 => (any::<bool>(), prop::bool::weighted(0.1)).prop_map(|(indicators, null)| Op::GetNumber { indicators, null }),
        1 => (any::<bool>(), prop::bool::weighted(0.2)).prop_map(|(adjoint, wrong_len)| Op::Derivative { adjoint, wrong_len }),
        1 => prop_oneof![4 => Just(1), 1 => Just(2), 1 => Just(0)].prop_map(|order| Op::OutputDerivatives { order }),
        1 => Just(Op::GetFmuState),
        1 => Just(Op::SetFmuState),
        1 => Just(Op::FreeFmuState),
        1 => prop::option::weighted(0.3, (any::<u16>(), any::<u8>())).prop_map(|flip| Op::Serialization { flip }),
        1 => any::<u8>().prop_map(Op::Null),
        8 => any::<bool>().prop_map(|nonlinear| Op::Restart { nonlinear }),
    ]
}

/// What the oracle expects of an allowed call.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// fmi3OK or fmi3Warning.
    Ok,
    Error,
    /// Any status but fmi3Fatal: the model may refuse these values.
    Any,
}

/// What the oracle knows of the instance.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    st: St,
    /// The FMU's time: where the next fmi3DoStep begins.
    time: f64,
    /// The continuous states last set, while nothing else moved them.
    x: Option<[f64; NX]>,
    /// Every value accepted so far is within the paper's vehicle: the model computes.
    sane: bool,
    /// Whether the warning and discard categories are on (loggingOn at instantiation).
    logging_all: bool,
    /// The stopTime of fmi3EnterInitializationMode.
    stop: Option<f64>,
}

impl Shadow {
    fn new() -> Self {
        Shadow { st: St::Instantiated, time: 0.0, x: None, sane: true, logging_all: true, stop: None }
    }
}

/// Calls made in each state before the call, and how many returned fmi3OK.
static REACHED: std::sync::Mutex<[(u64, u64); 9]> = std::sync::Mutex::new([(0, 0); 9]);

/// The value references an importer reads from the committed modelDescription.xml.
struct Vrs {
    time: u32,
    indicators: [u32; 2],
    outputs: Vec<u32>,
    inputs: Vec<u32>,
    states: Vec<u32>,
    derivatives: Vec<u32>,
}

impl Vrs {
    fn read() -> Vrs {
        Vrs {
            time: described_vr("time"),
            indicators: [described_vr("eventIndicator[1]"), described_vr("eventIndicator[2]")],
            outputs: ["yawRate", "sideslip", "ay", "packAngle", "FyFront"].iter().map(|n| vr(n)).collect(),
            inputs: ["delta", "vx", "mu"].iter().map(|n| vr(n)).collect(),
            states: STATES.iter().map(|n| vr(n)).collect(),
            derivatives: DERIVATIVES.iter().map(|n| vr(n)).collect(),
        }
    }
}

struct Run<'a> {
    f: Fmu3,
    /// A second instance that is never called: no line of `f` may reach its environment.
    bystander: Fmu3,
    interface: Interface,
    shadow: Shadow,
    saved: Option<(fmi3FMUState, Shadow)>,
    vrs: &'a Vrs,
}

/// A call's outcome: the row it belongs to, its status, the Float64 it handed out.
struct Outcome {
    call: Call,
    status: fmi3Status,
    reals: Vec<f64>,
}

impl Run<'_> {
    fn new(interface: Interface, vrs: &Vrs) -> Run<'_> {
        let token = fmu_export::fmi2::description::guid::<ExportedModel>();
        let kind = match interface {
            Interface::CoSimulation => Kind::CoSimulation,
            Interface::ModelExchange => Kind::ModelExchange,
        };
        let make = |name| Fmu3::new(&FUNCTIONS3, token, name, kind).expect("instantiated");
        Run { f: make("fuzz3 %d ü"), bystander: make("bystander"), interface, shadow: Shadow::new(), saved: None, vrs }
    }

    fn me(&self) -> bool {
        self.interface == Interface::ModelExchange
    }

    /// Calls the FMU for `op`; the oracle's expectation for it if it is allowed.
    fn call(&mut self, op: &Op) -> (Outcome, Expect) {
        let c = self.f.c;
        let s = self.shadow;
        let ok_if = |good: bool| if good { Expect::Ok } else { Expect::Error };
        let computes = |e: bool| {
            if !e {
                Expect::Error
            } else if s.sane {
                Expect::Ok
            } else {
                Expect::Any
            }
        };
        let mut reals = Vec::new();
        let (call, status, expect) = match op {
            Op::EnterInit { tolerance, start, stop } => {
                let status = call!(
                    enter_initialization_mode,
                    c,
                    tolerance.is_some(),
                    tolerance.unwrap_or(0.0),
                    *start,
                    stop.is_some(),
                    stop.unwrap_or(0.0)
                );
                let good = start.is_finite()
                    && tolerance.is_none_or(|t| t > 0.0 && t.is_finite())
                    && stop.is_none_or(|t| t >= *start);
                (Call::EnterInitializationMode, status, ok_if(good))
            }
            Op::ExitInit => (Call::ExitInitializationMode, call!(exit_initialization_mode, c), computes(true)),
            Op::Terminate => (Call::Terminate, call!(terminate, c), Expect::Ok),
            Op::Reset => (Call::Reset, call!(reset, c), Expect::Ok),
            Op::SetDebugLogging { on, category } => {
                let names = [c"logEvents", c"logStatusWarning", c"logStatusDiscard", c"logStatusError", c"logAll"];
                let picked = category.map(|k| names.get(k as usize).map_or(c"logNothing%s".as_ptr(), |n| n.as_ptr()));
                let list: Vec<fmi3String> = picked.into_iter().collect();
                let status = call!(set_debug_logging, c, *on, list.len(), list.as_ptr());
                (Call::SetDebugLogging, status, ok_if(category.is_none_or(|k| (k as usize) < names.len())))
            }
            Op::SetFloat64 { var, value } => {
                let r = vr(var.name());
                let status = call!(set_float64, c, &r, 1, value, 1);
                let (refused, sane) = var.judge(*value);
                let kind = var.kind().filter(|k| Fmi3.settable(self.interface, *k, s.st));
                let expect = match kind {
                    None => Expect::Error,
                    Some(_) if refused => Expect::Error,
                    // Any finite input is taken; a parameter far from the vehicle may be
                    // refused once the model runs (it keeps the value it has).
                    Some(Settable::Input) => Expect::Ok,
                    Some(_) if sane => Expect::Ok,
                    Some(_) => Expect::Any,
                };
                (Call::Set, status, expect)
            }
            Op::SetDynamics(d) => {
                let r = vr("dynamics");
                let status = call!(set_int64, c, &r, 1, d, 1);
                let settable = Fmi3.settable(self.interface, Settable::FixedParameter, s.st);
                (Call::Set, status, ok_if(settable && (*d == 1 || *d == 2)))
            }
            Op::GetFloat64 { unknown, wrong_count } => {
                let mut vrs: Vec<u32> = self.vrs.outputs.iter().chain(&self.vrs.inputs).copied().collect();
                vrs.push(self.vrs.time);
                if self.me() {
                    vrs.extend(self.vrs.indicators);
                }
                if *unknown {
                    vrs.push(99_999);
                }
                let n = vrs.len() + *wrong_count as usize;
                reals = vec![f64::NAN; n];
                let status = call!(get_float64, c, vrs.as_ptr(), vrs.len(), reals.as_mut_ptr(), n);
                let expect = if *unknown || *wrong_count {
                    Expect::Error
                } else if s.st == St::Instantiated {
                    Expect::Any
                } else {
                    computes(true)
                };
                (Call::Get, status, expect)
            }
            Op::GetOthers(k) => {
                let (d, locked) = (vr("dynamics"), vr("packLocked"));
                let (mut i, mut b, mut p) = (0i64, false, ptr::null());
                let status = match k {
                    0 => call!(get_int64, c, &d, 1, &mut i, 1),
                    1 => call!(get_boolean, c, &locked, 1, &mut b, 1),
                    _ => call!(get_string, c, &d, 1, &mut p, 1),
                };
                let expect = match k {
                    2 => Expect::Error,
                    _ if s.st == St::Instantiated => Expect::Any,
                    _ => Expect::Ok,
                };
                if status == OK && *k == 0 {
                    assert!(i == 1 || i == 2, "dynamics reads {i}: not an item");
                }
                (Call::Get, status, expect)
            }
            Op::Refused(k) => {
                let (mut x32, mut u) = (0f32, 0usize);
                let r = vr("delta");
                let status = match k % 6 {
                    0 => (Call::Get, call!(get_float32, c, &r, 1, &mut x32, 1)),
                    1 => (Call::Set, call!(set_uint16, c, &r, 1, &7u16, 1)),
                    2 => (Call::EnterConfigurationMode, call!(enter_configuration_mode, c)),
                    3 => (Call::EvaluateDiscreteStates, call!(evaluate_discrete_states, c)),
                    4 => (Call::VariableDependencies, call!(get_number_of_variable_dependencies, c, r, &mut u)),
                    _ => (Call::Clocks, call!(get_clock, c, &r, 1, &mut false)),
                };
                (status.0, status.1, Expect::Error)
            }
            Op::DoStep { now, t, h } => {
                let t = if *now { s.time } else { *t };
                let (status, last) = self.step(t, *h);
                reals.push(last);
                let off = (t - s.time).abs();
                let past_stop = s.stop.is_some_and(|stop| t + h > stop);
                let expect = if !h.is_finite() || *h <= 0.0 || off.is_nan() || off > 1e-3 {
                    Expect::Error
                } else if off == 0.0 && *h <= 0.1 && s.sane && !past_stop {
                    Expect::Ok
                } else {
                    Expect::Any
                };
                (Call::DoStep, status, expect)
            }
            Op::EnterEventMode => (Call::EnterEventMode, call!(enter_event_mode, c), Expect::Ok),
            Op::UpdateDiscreteStates { null } => {
                let mut flags = [false; 5];
                let mut next = 0.0;
                let status = if *null {
                    call!(
                        update_discrete_states,
                        c,
                        ptr::null_mut(),
                        ptr::null_mut(),
                        ptr::null_mut(),
                        ptr::null_mut(),
                        ptr::null_mut(),
                        ptr::null_mut()
                    )
                } else {
                    let [a, b, d, e, g] = &mut flags;
                    call!(update_discrete_states, c, a, b, d, e, g, &mut next)
                };
                if flags[4] {
                    reals.push(next);
                }
                (Call::UpdateDiscreteStates, status, ok_if(!null))
            }
            Op::EnterContinuousTimeMode => {
                (Call::EnterContinuousTimeMode, call!(enter_continuous_time_mode, c), Expect::Ok)
            }
            // Reached from Event Mode only, which a Co-Simulation instance of this FMU never enters.
            Op::EnterStepMode => (Call::EnterStepMode, call!(enter_step_mode, c), Expect::Error),
            Op::CompletedIntegratorStep { null } => {
                let (mut enter, mut terminate) = (false, false);
                let status = if *null {
                    call!(completed_integrator_step, c, true, ptr::null_mut(), ptr::null_mut())
                } else {
                    call!(completed_integrator_step, c, true, &mut enter, &mut terminate)
                };
                (Call::CompletedIntegratorStep, status, computes(!null))
            }
            Op::SetTime(t) => (Call::SetTime, call!(set_time, c, *t), ok_if(t.is_finite())),
            Op::SetStates { n, x } => {
                let status = call!(set_continuous_states, c, x.as_ptr(), *n);
                (Call::SetContinuousStates, status, ok_if(*n == NX && x.iter().all(|v| v.is_finite())))
            }
            Op::GetVector { which, n } => {
                let expected = if *which == 2 { 2 } else { NX };
                let n = if *n == usize::MAX { expected } else { *n };
                reals = vec![f64::NAN; n];
                let p = reals.as_mut_ptr();
                let status = match which {
                    0 => call!(get_continuous_states, c, p, n),
                    1 => call!(get_continuous_state_derivatives, c, p, n),
                    2 => call!(get_event_indicators, c, p, n),
                    _ => call!(get_nominals_of_continuous_states, c, p, n),
                };
                // The derivatives need a model that computes; the rest are values the FMU holds.
                let expect = match which {
                    1 => computes(n == expected),
                    _ => ok_if(n == expected),
                };
                let call = if *which == 3 { Call::GetNominalsOfContinuousStates } else { Call::GetModelVector };
                (call, status, expect)
            }
            Op::GetNumber { indicators, null } => {
                let mut n = usize::MAX;
                let out = if *null { ptr::null_mut() } else { &mut n as *mut usize };
                let status = if *indicators {
                    call!(get_number_of_event_indicators, c, out)
                } else {
                    call!(get_number_of_continuous_states, c, out)
                };
                if status == OK {
                    let want = if *indicators { 2 } else { NX };
                    assert_eq!(n, want, "the counts of modelDescription.xml");
                }
                (Call::GetNumber, status, ok_if(!null))
            }
            Op::Derivative { adjoint, wrong_len } => {
                let (unknowns, knowns): (Vec<u32>, Vec<u32>) = if self.me() {
                    (
                        self.vrs.derivatives.iter().chain(&self.vrs.outputs).copied().collect(),
                        self.vrs.states.iter().chain(&self.vrs.inputs[..1]).copied().collect(),
                    )
                } else {
                    (self.vrs.outputs.clone(), self.vrs.inputs.clone())
                };
                let (n_seed, n_out) =
                    if *adjoint { (unknowns.len(), knowns.len()) } else { (knowns.len(), unknowns.len()) };
                let seed = vec![0.5; n_seed];
                reals = vec![f64::NAN; n_out];
                let n_given = n_seed + *wrong_len as usize;
                let seed_arg = if *wrong_len { vec![0.5; n_given] } else { seed };
                let f =
                    if *adjoint { FUNCTIONS3.get_adjoint_derivative } else { FUNCTIONS3.get_directional_derivative };
                // SAFETY: arrays of the lengths passed, a live instance.
                let status = unsafe {
                    (f.expect("derivative"))(
                        c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed_arg.as_ptr(),
                        n_given,
                        reals.as_mut_ptr(),
                        n_out,
                    )
                };
                let call = if *adjoint { Call::GetAdjointDerivative } else { Call::GetDirectionalDerivative };
                (call, status, computes(!wrong_len))
            }
            Op::OutputDerivatives { order } => {
                let vrs = &self.vrs.outputs;
                let orders = vec![*order; vrs.len()];
                reals = vec![f64::NAN; vrs.len()];
                let status = call!(
                    get_output_derivatives,
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    reals.as_mut_ptr(),
                    vrs.len()
                );
                (Call::GetOutputDerivatives, status, computes(*order == 1))
            }
            Op::GetFmuState => {
                let mut state = self.saved.map_or(ptr::null_mut(), |(p, _)| p);
                let status = call!(get_fmu_state, c, &mut state);
                if status == OK {
                    self.saved = Some((state, s));
                }
                (Call::FmuState, status, Expect::Ok)
            }
            Op::SetFmuState => {
                let status = call!(set_fmu_state, c, self.saved.map_or(ptr::null_mut(), |(p, _)| p));
                (Call::FmuState, status, ok_if(self.saved.is_some()))
            }
            Op::FreeFmuState => {
                let held = self.saved.is_some();
                let mut state = self.saved.map_or(ptr::null_mut(), |(p, _)| p);
                let status = call!(free_fmu_state, c, &mut state);
                if status == OK {
                    self.saved = None;
                }
                // Freeing NULL is "ignored" by the standard's word; it may also be refused.
                (Call::FmuState, status, if held { Expect::Ok } else { Expect::Any })
            }
            Op::Serialization { flip } => {
                let held = self.saved.map_or(ptr::null_mut(), |(p, _)| p);
                let (status, mut bytes) = self.f.serialize(held);
                let mut expect = ok_if(self.saved.is_some());
                let status = if status == OK {
                    if let Some((at, b)) = flip {
                        let k = *at as usize % bytes.len();
                        if bytes[k] != *b {
                            bytes[k] = *b;
                            expect = Expect::Error;
                        }
                    }
                    let mut fresh = ptr::null_mut();
                    let status = self.f.deserialize(&bytes, &mut fresh);
                    if status == OK {
                        let mut again = fresh;
                        let freed = call!(free_fmu_state, c, &mut again);
                        assert_eq!((freed, again), (OK, ptr::null_mut()), "a deserialized state frees");
                    }
                    status
                } else {
                    status
                };
                (Call::FmuState, status, expect)
            }
            Op::Null(k) => {
                let status = match k % 4 {
                    0 => call!(do_step, ptr::null_mut(), 0.0, 0.01, true, &mut false, &mut false, &mut false, &mut 0.0),
                    1 => call!(enter_initialization_mode, ptr::null_mut(), false, 0.0, 0.0, false, 0.0),
                    2 => call!(set_time, ptr::null_mut(), 0.0),
                    _ => call!(reset, ptr::null_mut()),
                };
                // No instance, no state machine: only the status to check.
                return (Outcome { call: Call::Reset, status, reals }, Expect::Error);
            }
            Op::Run { .. } | Op::Restart { .. } => unreachable!("expanded by apply"),
        };
        (Outcome { call, status, reals }, expect)
    }

    /// fmi3DoStep; its status and lastSuccessfulTime.
    fn step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let status = call!(do_step, self.f.c, t, h, false, &mut event, &mut terminate, &mut early, &mut last);
        if status == OK || status == WARNING {
            assert!(!event && !terminate && !early, "no Event Mode, no termination, no early return was allowed");
            assert!(last >= t && last <= t + h, "lastSuccessfulTime {last} outside [{t}, {}]", t + h);
        }
        (status, last)
    }

    /// The shadow after a call with this status (the rows' transitions from the rules,
    /// the values from the call's arguments).
    fn follow(&mut self, op: &Op, call: Call, status: fmi3Status, reals: &[f64]) {
        let before = self.shadow;
        let passed = status == OK || status == WARNING;
        if passed {
            let s = &mut self.shadow;
            match op {
                Op::EnterInit { start, stop, .. } => {
                    s.time = *start;
                    s.stop = *stop;
                    s.sane &= start.abs() <= 1e6;
                }
                Op::Reset => *s = Shadow { logging_all: s.logging_all, ..Shadow::new() },
                Op::SetFloat64 { var, value } => s.sane &= var.judge(*value).1,
                Op::DoStep { .. } => {
                    s.time = reals[0];
                    s.x = None;
                }
                Op::SetStates { x, .. } => {
                    s.x = Some(*x);
                    s.sane &= x.iter().all(|v| v.abs() <= 0.3);
                }
                Op::SetDebugLogging { on, category: None } => s.logging_all = *on,
                Op::SetDebugLogging { on: false, category: Some(_) } => s.logging_all = false,
                Op::SetFmuState => {
                    let (_, saved) = self.saved.expect("a held state was set");
                    *s = Shadow { logging_all: s.logging_all && saved.logging_all, ..saved };
                    return;
                }
                Op::ExitInit | Op::UpdateDiscreteStates { .. } => s.x = None,
                _ => {}
            }
        }
        self.shadow.st = Fmi3.after(self.interface, Some(call), Some(before.st), status).expect("a known state");
    }

    fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        match op {
            Op::Run { steps, h, delta } => {
                for _ in 0..*steps {
                    self.apply(&Op::SetFloat64 { var: Var::Delta, value: *delta })?;
                    self.apply(&Op::DoStep { now: true, t: 0.0, h: *h })?;
                }
                return Ok(());
            }
            Op::Restart { nonlinear } => {
                let mut ops = vec![Op::Reset, Op::EnterInit { tolerance: None, start: 0.0, stop: None }];
                if *nonlinear {
                    ops.push(Op::SetDynamics(2));
                }
                ops.push(Op::SetFloat64 { var: Var::Vx, value: 25.0 });
                ops.push(Op::ExitInit);
                if self.me() {
                    ops.extend([Op::UpdateDiscreteStates { null: false }, Op::EnterContinuousTimeMode]);
                }
                return ops.iter().try_for_each(|o| self.apply(o));
            }
            _ => {}
        }
        self.f.env.log.lock().expect("not poisoned").clear();
        let before = self.shadow;
        let (outcome, expect) = self.call(op);
        let Outcome { call, status, reals } = outcome;
        let lines: Vec<LogLine> = self.f.lines();
        if let Op::Null(_) = op {
            prop_assert!(status == ERROR && lines.is_empty(), "{op:?}: {status}, {lines:?}");
            return Ok(());
        }
        let allowed = Fmi3.allowed(self.interface, call, before.st);
        {
            let reached = &mut REACHED.lock().unwrap()[before.st as usize];
            reached.0 += 1;
            reached.1 += (status == OK) as u64;
        }
        let context = || {
            format!(
                "{op:?} ({call:?}) on a {:?} instance in {:?}: status {status}; log {lines:?}",
                self.interface, before.st
            )
        };
        prop_assert!(status < FATAL, "{}: fmi3Fatal or no status at all", context());
        let passed = status == OK || status == WARNING;
        match (allowed, expect) {
            (false, _) | (true, Expect::Error) => prop_assert!(status == ERROR, "{}: expected fmi3Error", context()),
            (true, Expect::Ok) => prop_assert!(passed, "{}: expected fmi3OK", context()),
            (true, Expect::Any) => {}
        }
        // Section 2.3.1 of the standard: the reason, with this status, and no line above it.
        let needs_line = status == ERROR || (status != OK && before.logging_all);
        prop_assert!(
            !needs_line || lines.iter().any(|l| l.status == status && !l.message.is_empty()),
            "{}: no log line of that status",
            context()
        );
        prop_assert!(lines.iter().all(|l| l.status <= status), "{}: a log line above the status", context());
        let declared = |c: &str| fmu_export::core::logger::CATEGORIES.iter().any(|k| k.name == c);
        prop_assert!(lines.iter().all(|l| declared(&l.category)), "{}: an undeclared category", context());
        prop_assert!(self.bystander.lines().is_empty(), "{}: a line reached another instance", context());
        if passed {
            prop_assert!(reals.iter().all(|x| x.is_finite()), "{}: Float64 {reals:?}", context());
        }
        if let (Op::GetVector { which: 0, .. }, true, Some(x)) = (op, passed, before.x) {
            prop_assert!(reals == x, "{}: states read {reals:?}, last set {x:?}", context());
        }
        if status == DISCARD {
            prop_assert!(matches!(op, Op::DoStep { .. }), "{}: fmi3Discard from a call that never discards", context());
        }
        self.follow(op, call, status, &reals);
        Ok(())
    }
}

fn execute(me: bool, ops: &[Op], vrs: &Vrs) -> Result<(), TestCaseError> {
    let interface = if me { Interface::ModelExchange } else { Interface::CoSimulation };
    let mut run = Run::new(interface, vrs);
    for op in ops {
        run.apply(op)?;
    }
    Ok(())
}

#[test]
fn arbitrary_fmi3_call_sequences_follow_the_standard() {
    let (mut runner, seed) = common::fuzz_runner(3000);
    let cases = runner.config().cases;
    let vrs = Vrs::read();
    let started = std::time::Instant::now();
    // Half the cases start running (Step Mode or Continuous-Time Mode), as an importer's calls do.
    let sequence =
        (any::<bool>(), any::<bool>(), prop::collection::vec(op(), 1..60)).prop_map(|(me, start_running, ops)| {
            let ops = if start_running { [vec![Op::Restart { nonlinear: false }], ops].concat() } else { ops };
            (me, ops)
        });
    let result = runner.run(&sequence, |(me, ops)| execute(me, &ops, &vrs));
    let reached = *REACHED.lock().unwrap();
    let calls: u64 = reached.iter().map(|r| r.0).sum();
    println!("fuzz_fmi3: seed {seed}, {cases} cases, {calls} C calls in {:.1} s", started.elapsed().as_secs_f64());
    for st in
        [St::Instantiated, St::InitializationMode, St::EventMode, St::StepMode, St::ContinuousTimeMode, St::Terminated]
    {
        let (calls, ok) = reached[st as usize];
        println!("  {st:?}: {calls} calls, {ok} fmi3OK");
    }
    if let Err(e) = result {
        panic!("seed {seed} (rerun with FUZZ_SEED={seed}): {e}");
    }
}
