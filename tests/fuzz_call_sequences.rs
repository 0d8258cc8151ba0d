//! Call-sequence fuzzing of the C boundary: proptest drives the exported fmi2* functions in
//! arbitrary order with arbitrary arguments, on three instance slots (two instantiated at the
//! start, the third empty so that calls on it pass a NULL instance), and checks every
//! returned status against the FMI 2.0 co-simulation state machine (section 4.2.4) as the
//! layer's oracle writes it from the standard (`fmu_export::testing::oracle`), not from
//! `fmu-export/src/fmi2/phase.rs`, and against this file's reading of the model's rules.
//!
//! Properties checked after every call:
//! - nothing panics across the boundary and nothing aborts (the test process survives);
//! - the status is one the oracle allows for that call, state and arguments: a call that the
//!   state machine forbids, or whose arguments are wrong (NULL arrays with nvr > 0, huge nvr,
//!   unknown value references, NaN or infinite reals, negative vx, step sizes <= 0, a
//!   currentCommunicationPoint that is not the FMU's time, a step past stopTime, a FMUstate
//!   pointer that is not a live state of this instance, damaged serialized states), returns
//!   fmi2Error; a well-formed call on physical, sane values returns fmi2OK; fmi2Fatal only
//!   comes from the panic hook;
//! - every Real that comes back with fmi2OK is finite, and every settable variable reads back
//!   exactly what was last set (through set, reset, FMU states and serialization);
//! - every fmi2Error is explained by an error line in the log, no line of an OK call is an
//!   error, every line carries the instance name and a declared category, and no single call
//!   logs more than a few lines.
//!
//! Bounded by FUZZ_CASES (default 60000 cases, about a minute in release mode) and
//! FUZZ_MAX_OPS (operations per case); FUZZ_SEED fixes the random seed. The number of C calls
//! made ("executions") is printed at the end. A long run by hand:
//!     FUZZ_CASES=1000000 cargo test --release --test fuzz_call_sequences -- --nocapture
//! With `--features panic-hook` the oracle expects fmi2Fatal from a step with the trigger.
mod common;

use std::collections::BTreeMap;
use std::ffi::{c_char, CStr, CString};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use common::{callbacks, guid, LogLine, DISCARD, ERROR, FATAL, OK};
use fmi_sys::fmi2::*;
use fmu_export::testing::fnv1a_64;
use fmu_export::{Causality, Type, Variability};
use oscillatable_pack_chassis::exports::*;
use oscillatable_pack_chassis::variables::VARIABLES;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

const DEFAULT_CASES: u32 = 60_000;
const DEFAULT_MAX_OPS: usize = 120;

/// Every call of an exported fmi2* function made by this file.
static CALLS: AtomicU64 = AtomicU64::new(0);

/// (function, state before the call) -> count of each returned status: what the run reached.
static REACHED: Mutex<BTreeMap<(&'static str, &'static str), [u64; 5]>> = Mutex::new(BTreeMap::new());

fn reached(what: &'static str, st: Option<St>, status: fmi2Status) {
    let state = st.map_or("no instance (NULL)", St::name);
    REACHED.lock().unwrap().entry((what, state)).or_default()[status.min(4) as usize] += 1;
}

fn counted<T>(f: impl FnOnce() -> T) -> T {
    CALLS.fetch_add(1, Ordering::Relaxed);
    f()
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

// ------------------------------------------------------------------------------------------
// The oracle: FMI 2.0 co-simulation state machine (section 4.2.4), from the layer's oracle
// (fmu_export::testing::oracle, shared with the libFuzzer drivers and the boundary tests).
// doStep never returns fmi2Pending, so stepInProgress and stepCanceled are never entered;
// fmi2Discard (a nonlinear step the embedded integrator cannot take) leads to stepFailed.
// ------------------------------------------------------------------------------------------

use fmu_export::testing::oracle::Version::Fmi2;
use fmu_export::testing::oracle::{Call as Api, Settable, State as St};

/// Every instance of this file is a Co-Simulation slave.
const CS: fmu_export::Interface = fmu_export::Interface::CoSimulation;

/// A set of statuses, one bit per fmi2Status value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Allowed(u8);

impl Allowed {
    fn only(s: fmi2Status) -> Self {
        Allowed(1 << s)
    }
    fn ok_or_error() -> Self {
        Allowed((1 << OK) | (1 << ERROR))
    }
    fn has(self, s: fmi2Status) -> bool {
        s < 8 && self.0 & (1 << s) != 0
    }
}

fn status_name(s: fmi2Status) -> &'static str {
    const NAMES: [&str; 6] = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"];
    NAMES.get(s as usize).copied().unwrap_or("not an fmi2Status")
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Val {
    Real(f64),
    Bool(bool),
    /// An Enumeration's item value.
    Int(i32),
}

/// The items of `dynamics` as the issue names them: linear 1, nonlinear 2.
const LINEAR: i32 = 1;
const NONLINEAR: i32 = 2;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Start values of the settable variables: model-spec section 2 (the paper's vehicle), the
/// FMU's documented input start values, vxLow and ayLinearMax; for the nonlinear mode the
/// typical saloon of model-spec section 8 with the Table 7 fit (sigma_f, E_f, E_r, road mu)
/// as printed by examples/nonlinear_study.rs.
fn start_value(name: &str) -> Val {
    Val::Real(match name {
        "delta" => 0.0,
        "vx" => 100.0 / 3.6,
        "mu" => 0.8331,
        "packTorque" => 0.0,
        "packTorqueMax" => 500.0,
        "dynamics" => return Val::Int(LINEAR),
        "x0" | "y0" | "yaw0" => 0.0,
        "cgHeight" => 0.5,
        "trackFront" | "trackRear" => 1.55,
        "rollStiffnessFrontShare" => 0.6,
        "mfShapeFront" | "mfShapeRear" => 1.3,
        "mfCurvatureFront" => 0.1712,
        "mfCurvatureRear" => 0.8425,
        "loadSensitivity" => 0.3,
        "relaxationFront" => 0.9934,
        "relaxationRear" => 0.5,
        "loadTransferLag" => 0.05,
        "stopStiffness" => 5e6,
        "stopDamping" => 2.5e4,
        "stopDampingOnset" => 0.05 * DEG,
        "m" => 1570.0,
        "mb" => 597.0,
        "Iz" => 2230.0,
        "Izb" => 328.0,
        "a" => 1.25,
        "b" => 1.31,
        "Caf" => 124896.0,
        "Car" => 197736.0,
        "Kb" => 25.0 / DEG,
        "Cb" => 18.0 / DEG,
        "lc" => 1.28,
        "e1" | "e2" => 0.0,
        "packStrokeMax" => 8.0 * DEG,
        "vxLow" => 0.5,
        "ayLinearMax" => 4.0,
        "packLocked" => return Val::Bool(false),
        other => panic!("{other} is not settable"),
    })
}

fn settable(i: usize) -> bool {
    matches!(VARIABLES[i].causality, Causality::Input | Causality::Parameter)
}

fn is_real(i: usize) -> bool {
    matches!(VARIABLES[i].ty, Type::Real { .. })
}

/// The oracle's view of one instance.
#[derive(Debug, Clone)]
struct Shadow {
    st: St,
    time: f64,
    start: f64,
    stop: Option<f64>,
    /// By index into VARIABLES; None for outputs and calculated parameters.
    values: Vec<Option<Val>>,
    /// False after a forged serialized state put extreme numbers into the chassis state.
    state_sane: bool,
}

impl Shadow {
    fn new() -> Self {
        Shadow {
            st: St::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
            values: (0..VARIABLES.len()).map(|i| settable(i).then(|| start_value(VARIABLES[i].name))).collect(),
            state_sane: true,
        }
    }

    fn real(&self, name: &str) -> f64 {
        let i = VARIABLES.iter().position(|v| v.name == name).unwrap();
        match self.values[i] {
            Some(Val::Real(x)) => x,
            other => panic!("{name}: {other:?}"),
        }
    }

    /// Model-spec section 2-3: a physical vehicle (positive masses and inertias, the pack
    /// lighter than the vehicle and with less inertia, a positive wheelbase, positive
    /// cornering stiffnesses, a pack mount that does not feed energy in, positive limits).
    fn physical(&self) -> bool {
        let r = |n| self.real(n);
        r("m") > 0.0
            && r("mb") > 0.0
            && r("mb") < r("m")
            && r("Iz") > 0.0
            && r("Izb") > 0.0
            && r("Izb") < r("Iz")
            && r("a") + r("b") > 0.0
            && r("Caf") > 0.0
            && r("Car") > 0.0
            && r("Kb") >= 0.0
            && r("Cb") >= 0.0
            && r("lc") > 0.0
            && r("packStrokeMax") > 0.0
            && r("vxLow") > 0.0
            && r("ayLinearMax") > 0.0
            && r("packTorqueMax") >= 0.0
            && (!self.nonlinear() || self.nonlinear_physical())
    }

    fn nonlinear(&self) -> bool {
        let i = VARIABLES.iter().position(|v| v.name == "dynamics").unwrap();
        self.values[i] == Some(Val::Int(NONLINEAR))
    }

    /// Model-spec section 8's parameters, checked only in the nonlinear mode (the linear one
    /// never reads them): the centre of mass between the axles, a height that is not negative, positive tracks, relaxation lengths,
    /// lag and damping onset, a roll share in [0, 1], a Magic Formula whose force keeps its sign
    /// (0 < C < 2) and rises to its peak (E <= 1), a load sensitivity in [0, 1), a stop that
    /// does not pull.
    fn nonlinear_physical(&self) -> bool {
        let r = |n| self.real(n);
        // Both axles carry weight: the tyres' stiffness is normalised at the static axle loads.
        r("a") > 0.0
            && r("b") > 0.0
            && r("cgHeight") >= 0.0
            && r("trackFront") > 0.0
            && r("trackRear") > 0.0
            && (0.0..=1.0).contains(&r("rollStiffnessFrontShare"))
            && ["mfShapeFront", "mfShapeRear"].iter().all(|n| r(n) > 0.0 && r(n) < 2.0)
            && ["mfCurvatureFront", "mfCurvatureRear"].iter().all(|n| r(n) <= 1.0)
            && (0.0..1.0).contains(&r("loadSensitivity"))
            && r("relaxationFront") > 0.0
            && r("relaxationRear") > 0.0
            && r("loadTransferLag") > 0.0
            && r("stopStiffness") >= 0.0
            && r("stopDamping") >= 0.0
            && r("stopDampingOnset") > 0.0
    }

    /// A vehicle whose motion cannot grow without bound: axles either side of O, understeer
    /// (b Car > a Caf, so K_us > 0 and the single-track model is stable at every speed, the
    /// low-speed form included), the pack on its bearing over O (e1 = e2 = 0), a passive mount,
    /// and an actuator torque that a spring and a damper hold (without them a constant torque
    /// turns the pack without end). Anything else may be unstable, and a long step of an
    /// unstable vehicle overflows.
    fn stable(&self) -> bool {
        let r = |n| self.real(n);
        r("a") > 0.0
            && r("b") > 0.0
            && r("b") * r("Car") > r("a") * r("Caf")
            && r("e1") == 0.0
            && r("e2") == 0.0
            && (r("packTorque") == 0.0 || (r("Kb") > 0.0 && r("Cb") > 0.0))
    }

    /// Values within a few decades of the paper's: the model must compute with them, so a
    /// well-formed call must succeed. Outside, refusing with fmi2Error is fine too.
    fn sane(&self) -> bool {
        self.time.abs() <= 1e12
            && self.state_sane
            && VARIABLES.iter().enumerate().all(|(i, v)| match self.values[i] {
                Some(Val::Real(x)) => sane_value(v.name, x),
                _ => true,
            })
    }
}

fn sane_value(name: &str, x: f64) -> bool {
    if !x.is_finite() {
        return false;
    }
    match name {
        "delta" | "e1" | "e2" => x.abs() <= 10.0,
        // A torque of the actuator's order: a few times its default limit.
        "packTorque" => x.abs() <= 5e3,
        "vx" => (0.0..=1e3).contains(&x),
        // Where the car starts changes nothing in its dynamics.
        "x0" | "y0" | "yaw0" => x.abs() <= 1e6,
        _ => {
            let Val::Real(s) = start_value(name) else { unreachable!() };
            x == 0.0 || (x.abs() >= 0.999e-3 * s.abs() && x.abs() <= 1.001e3 * s.abs())
        }
    }
}

fn sane_step(h: f64) -> bool {
    (1e-9..=1e4).contains(&h)
}

/// The FMU's time tolerance is not in the standard; this FMU documents a relative 1e-9. The
/// oracle insists only where the answer is clear: drift below 1e-10 must be accepted, an
/// offset above 1e-8 must be refused.
enum Cmp {
    Same,
    Different,
    Unclear,
}

fn compare_time(a: f64, b: f64) -> Cmp {
    let d = (a - b).abs();
    let scale = a.abs().max(b.abs()).max(1.0);
    if d <= 1e-10 * scale {
        Cmp::Same
    } else if d > 1e-8 * scale || d.is_nan() {
        Cmp::Different
    } else {
        Cmp::Unclear
    }
}

// ------------------------------------------------------------------------------------------
// Operations: the fuzzer's vocabulary. Choices that depend on the state (which FMU state,
// the FMU's current time) are resolved when the operation runs, so shrinking keeps them
// meaningful.
// ------------------------------------------------------------------------------------------

#[cfg(feature = "panic-hook")]
const TRIGGER: f64 = oscillatable_pack_chassis::PANIC_TRIGGER_DELTA;
#[cfg(not(feature = "panic-hook"))]
const TRIGGER: f64 = f64::NAN;

const SPECIALS: [f64; 15] = fmu_export::testing::with_extreme_reals([-1.0, 1e-300, 1e6, TRIGGER]);
const SCALES: [f64; 9] = [1e-3, 0.5, 0.9, 1.0, 1.1, 2.0, 1e3, -1.0, -0.5];

#[derive(Debug, Clone, Copy)]
enum RealArg {
    Lit(f64),
    /// A multiple of the variable's start value (of 0.05 for a zero start).
    Scale(f64),
}

impl RealArg {
    fn resolve(self, var: usize) -> f64 {
        match self {
            RealArg::Lit(x) => x,
            RealArg::Scale(k) => match settable(var).then(|| start_value(VARIABLES[var].name)) {
                Some(Val::Real(s)) if s != 0.0 => k * s,
                _ => k * 0.05,
            },
        }
    }
}

fn real_arg() -> impl Strategy<Value = RealArg> {
    prop_oneof![
        3 => prop::sample::select(&SPECIALS[..]).prop_map(RealArg::Lit),
        5 => prop::sample::select(&SCALES[..]).prop_map(RealArg::Scale),
        2 => (-10.0f64..10.0).prop_map(RealArg::Lit),
        2 => (0.0f64..1.0).prop_map(RealArg::Lit),
    ]
}

/// Which variable a value reference names.
#[derive(Debug, Clone, Copy)]
enum VarRef {
    /// An input or parameter (mostly Reals).
    Settable(u8),
    /// Any row of the table.
    Any(u8),
    /// An input or a tunable parameter: settable while the simulation runs.
    Live(u8),
    /// A value reference the FMU does not have.
    Unknown(u32),
}

const UNKNOWN_VRS: [u32; 9] = [0, 4, 9, 28, 99, 136, 206, 9999, u32::MAX];

fn var_ref() -> impl Strategy<Value = VarRef> {
    prop_oneof![
        6 => any::<u8>().prop_map(VarRef::Settable),
        6 => any::<u8>().prop_map(VarRef::Live),
        4 => any::<u8>().prop_map(VarRef::Any),
        1 => prop::sample::select(&UNKNOWN_VRS[..]).prop_map(VarRef::Unknown),
    ]
}

impl VarRef {
    /// (value reference, index into VARIABLES if it is one of them).
    fn resolve(self) -> (u32, Option<usize>) {
        match self {
            VarRef::Settable(k) => {
                let idx: Vec<usize> = (0..VARIABLES.len()).filter(|&i| settable(i)).collect();
                let i = idx[k as usize % idx.len()];
                (VARIABLES[i].vr, Some(i))
            }
            VarRef::Live(k) => {
                let idx: Vec<usize> = (0..VARIABLES.len())
                    .filter(|&i| {
                        VARIABLES[i].causality == Causality::Input
                            || (settable(i) && VARIABLES[i].variability == Variability::Tunable)
                    })
                    .collect();
                let i = idx[k as usize % idx.len()];
                (VARIABLES[i].vr, Some(i))
            }
            VarRef::Any(k) => {
                let i = k as usize % VARIABLES.len();
                (VARIABLES[i].vr, Some(i))
            }
            VarRef::Unknown(vr) => (vr, VARIABLES.iter().position(|v| v.vr == vr)),
        }
    }
}

/// How the arrays of a get or set are passed.
#[derive(Debug, Clone, Copy)]
enum Arrays {
    Normal,
    NullVr,
    NullValues,
    /// nvr = 0 with NULL arrays.
    Empty,
    /// A huge nvr with NULL arrays.
    Huge(usize),
}

fn arrays() -> impl Strategy<Value = Arrays> {
    prop_oneof![
        12 => Just(Arrays::Normal),
        1 => Just(Arrays::NullVr),
        1 => Just(Arrays::NullValues),
        1 => Just(Arrays::Empty),
        1 => prop::sample::select(vec![usize::MAX, isize::MAX as usize, 1 << 40, 3]).prop_map(Arrays::Huge),
    ]
}

#[derive(Debug, Clone, Copy)]
enum Instantiation {
    Valid { logging_on: bool },
    WrongGuid,
    NullGuid,
    EmptyName,
    NullName,
    UnknownType,
    NullCallbacks,
    NoLogger,
}

#[derive(Debug, Clone)]
enum Category {
    Known(u8),
    Unknown(String),
    Null,
    NotUtf8,
}

const CATEGORIES: [&str; 6] =
    ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logAll"];

#[derive(Debug, Clone)]
enum Categories {
    None,
    NullArray(usize),
    List(Vec<Category>),
}

#[derive(Debug, Clone, Copy)]
enum Stop {
    Undefined,
    Same,
    After(f64),
    Before,
    Lit(f64),
}

#[derive(Debug, Clone, Copy)]
enum Current {
    Exact,
    /// Off by k * 1e-12 relative: a master's accumulated rounding.
    Drift(i8),
    /// Off by k * 1e-4 relative.
    Off(i8),
    Lit(f64),
}

#[derive(Debug, Clone, Copy)]
enum StepSize {
    Lit(f64),
    ToStop,
    PastStop,
}

const GOOD_H: [f64; 6] = [1e-3, 1e-2, 0.1, 1.0, 100.0, 1e-9];
const BAD_H: [f64; 9] = [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, 5e-324, f64::MAX];

/// An FMUstate pointer as the master passes it.
#[derive(Debug, Clone, Copy)]
enum StateRef {
    Null,
    /// A live state of this instance.
    Own(u8),
    /// A live state of the other instance.
    Foreign(u8),
    /// A state already freed (by fmi2FreeFMUstate or with its instance).
    Stale(u8),
    /// A pointer to memory that is not an FMU state.
    Garbage(u8),
}

fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        1 => Just(StateRef::Null),
        8 => any::<u8>().prop_map(StateRef::Own),
        1 => any::<u8>().prop_map(StateRef::Foreign),
        2 => any::<u8>().prop_map(StateRef::Stale),
        1 => any::<u8>().prop_map(StateRef::Garbage),
    ]
}

/// Where fmi2GetFMUstate and fmi2DeSerializeFMUstate write.
#[derive(Debug, Clone, Copy)]
enum Target {
    /// *FMUstate == NULL: a new state.
    New,
    /// *FMUstate is the given pointer: overwrite it.
    Into(StateRef),
    /// FMUstate itself is NULL.
    NullPtr,
}

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![
        5 => Just(Target::New),
        3 => state_ref().prop_map(Target::Into),
        1 => Just(Target::NullPtr),
    ]
}

#[derive(Debug, Clone, Copy)]
enum Buffer {
    Exact,
    Larger(u8),
    Smaller(u8),
    Null,
}

/// Serialized bytes given to fmi2DeSerializeFMUstate.
#[derive(Debug, Clone)]
enum Bytes {
    /// One that an earlier fmi2SerializeFMUstate wrote, unchanged.
    Pool(u8),
    Truncated(u8, u16),
    Extended(u8, Vec<u8>),
    /// One byte changed, checksum left as it was.
    Flipped(u8, u16, u8),
    /// One byte changed and the checksum recomputed: the content is checked, not just the
    /// envelope.
    Forged(u8, u16, u8),
    /// A Real field of the model part replaced, checksum recomputed.
    ForgedReal(u8, u8, f64),
    Random(Vec<u8>),
    NullWithSize(usize),
}

fn bytes() -> impl Strategy<Value = Bytes> {
    prop_oneof![
        4 => any::<u8>().prop_map(Bytes::Pool),
        1 => (any::<u8>(), any::<u16>()).prop_map(|(p, n)| Bytes::Truncated(p, n)),
        1 => (any::<u8>(), prop::collection::vec(any::<u8>(), 1..9)).prop_map(|(p, v)| Bytes::Extended(p, v)),
        1 => (any::<u8>(), any::<u16>(), 1u8..=255).prop_map(|(p, i, x)| Bytes::Flipped(p, i, x)),
        3 => (any::<u8>(), any::<u16>(), prop::sample::select(vec![0u8, 1, 2, 5, 0x7f, 0x80, 0xff])).prop_map(|(p, i, x)| Bytes::Forged(p, i, x)),
        3 => (any::<u8>(), any::<u8>(), prop::sample::select(&SPECIALS[..])).prop_map(|(p, i, x)| Bytes::ForgedReal(p, i, x)),
        1 => prop::collection::vec(any::<u8>(), 0..300).prop_map(Bytes::Random),
        1 => prop::sample::select(vec![1usize, 100, usize::MAX]).prop_map(Bytes::NullWithSize),
    ]
}

#[derive(Debug, Clone)]
enum Op {
    Instantiate(u8, Instantiation),
    Free(u8),
    TypesPlatformAndVersion,
    SetDebugLogging(u8, bool, Categories),
    Setup(u8, Option<f64>, f64, Stop),
    EnterInit(u8),
    ExitInit(u8),
    /// Setup from 0 without stop time, enter and exit initialization: three calls.
    Initialize(u8),
    /// fmi2Reset, then as Initialize, with a stop time or not: four calls.
    /// Reset, set up and initialize again, in the nonlinear mode if the flag says so.
    Restart(u8, bool, bool),
    /// fmi2SetInteger on `dynamics`.
    SetDynamics(u8, i32),
    Terminate(u8),
    Reset(u8),
    SetReal(u8, Vec<(VarRef, RealArg)>, Arrays),
    GetReal(u8, Vec<VarRef>, Arrays),
    /// fmi2GetReal of every output and calculated parameter.
    GetAllReals(u8),
    SetBoolean(u8, Vec<(VarRef, i32)>, Arrays),
    GetBoolean(u8, Vec<VarRef>, Arrays),
    /// fmi2Get/SetInteger/String: this FMU has no such variables.
    OtherType(u8, u8, Vec<u32>, Arrays),
    DoStep(u8, Current, StepSize, bool),
    /// n steps at the FMU's time with a steer input set before each, and a yaw rate read.
    Run(u8, u16, u8, RealArg),
    GetStatus(u8, u8, u32, bool),
    Unsupported(u8, u8),
    /// delta = 1234.5: with the panic-hook feature the next step panics inside the model.
    ArmPanic(u8),
    GetFmuState(u8, Target),
    SetFmuState(u8, StateRef),
    FreeFmuState(u8, Option<StateRef>),
    SerializedSize(u8, StateRef, bool),
    Serialize(u8, StateRef, Buffer),
    Deserialize(u8, Bytes, Target),
}

fn slot() -> impl Strategy<Value = u8> {
    prop_oneof![12 => Just(0u8), 6 => Just(1u8), 1 => Just(2u8)]
}

fn op() -> impl Strategy<Value = Op> {
    let instantiation = prop_oneof![
        8 => any::<bool>().prop_map(|logging_on| Instantiation::Valid { logging_on }),
        1 => Just(Instantiation::WrongGuid),
        1 => Just(Instantiation::NullGuid),
        1 => Just(Instantiation::EmptyName),
        1 => Just(Instantiation::NullName),
        1 => Just(Instantiation::UnknownType),
        1 => Just(Instantiation::NullCallbacks),
        1 => Just(Instantiation::NoLogger),
    ];
    let category = prop_oneof![
        6 => any::<u8>().prop_map(Category::Known),
        1 => "[a-z%]{0,12}".prop_map(Category::Unknown),
        1 => Just(Category::Null),
        1 => Just(Category::NotUtf8),
    ];
    let categories = prop_oneof![
        2 => Just(Categories::None),
        1 => prop::sample::select(vec![1usize, 7, usize::MAX]).prop_map(Categories::NullArray),
        4 => prop::collection::vec(category, 1..4).prop_map(Categories::List),
    ];
    let start =
        prop::sample::select(vec![0.0, 0.0, 1.5, -10.0, 1e9, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
    let tolerance = prop::option::of(prop::sample::select(vec![1e-6, 0.0, -1.0, f64::NAN]));
    let stop = prop_oneof![
        4 => Just(Stop::Undefined),
        1 => Just(Stop::Same),
        3 => prop::sample::select(vec![0.05, 1.0, 100.0]).prop_map(Stop::After),
        1 => Just(Stop::Before),
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]).prop_map(Stop::Lit),
    ];
    let current = prop_oneof![
        12 => Just(Current::Exact),
        2 => (-5i8..=5).prop_map(Current::Drift),
        1 => prop::sample::select(vec![-3i8, -1, 1, 7]).prop_map(Current::Off),
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, -1.0, 1e300]).prop_map(Current::Lit),
    ];
    let step_size = prop_oneof![
        8 => prop::sample::select(&GOOD_H[..]).prop_map(StepSize::Lit),
        3 => prop::sample::select(&BAD_H[..]).prop_map(StepSize::Lit),
        1 => Just(StepSize::ToStop),
        1 => Just(StepSize::PastStop),
    ];
    let buffer = prop_oneof![
        6 => Just(Buffer::Exact),
        1 => (1u8..=64).prop_map(Buffer::Larger),
        1 => any::<u8>().prop_map(Buffer::Smaller),
        1 => Just(Buffer::Null),
    ];
    let status_kind = prop::sample::select(vec![0u32, 1, 2, 2, 3, 3, 99, u32::MAX]);
    let bool_value = prop::sample::select(vec![0i32, 1, 1, 0, 2, -1]);
    prop_oneof![
        3 => (slot(), instantiation).prop_map(|(s, i)| Op::Instantiate(s, i)),
        1 => slot().prop_map(Op::Free),
        1 => Just(Op::TypesPlatformAndVersion),
        2 => (slot(), any::<bool>(), categories).prop_map(|(s, on, c)| Op::SetDebugLogging(s, on, c)),
        2 => (slot(), tolerance, start, stop).prop_map(|(s, t, a, b)| Op::Setup(s, t, a, b)),
        2 => slot().prop_map(Op::EnterInit),
        2 => slot().prop_map(Op::ExitInit),
        4 => slot().prop_map(Op::Initialize),
        8 => (slot(), prop::bool::weighted(0.3), prop::bool::weighted(0.4)).prop_map(|(s, stop, nl)| Op::Restart(s, stop, nl)),
        2 => (slot(), prop::sample::select(vec![LINEAR, NONLINEAR, NONLINEAR, 0, 3, -1])).prop_map(|(s, v)| Op::SetDynamics(s, v)),
        2 => slot().prop_map(Op::Terminate),
        3 => slot().prop_map(Op::Reset),
        10 => (slot(), prop::collection::vec((var_ref(), real_arg()), 0..4), arrays()).prop_map(|(s, v, a)| Op::SetReal(s, v, a)),
        5 => (slot(), prop::collection::vec(var_ref(), 0..6), arrays()).prop_map(|(s, v, a)| Op::GetReal(s, v, a)),
        5 => slot().prop_map(Op::GetAllReals),
        2 => (slot(), prop::collection::vec((var_ref(), bool_value), 0..3), arrays()).prop_map(|(s, v, a)| Op::SetBoolean(s, v, a)),
        2 => (slot(), prop::collection::vec(var_ref(), 0..4), arrays()).prop_map(|(s, v, a)| Op::GetBoolean(s, v, a)),
        1 => (slot(), 0u8..4, prop::collection::vec(prop::sample::select(vec![0u32, 1, 2, 100, 9999]), 0..3), arrays()).prop_map(|(s, w, v, a)| Op::OtherType(s, w, v, a)),
        12 => (slot(), current, step_size, any::<bool>()).prop_map(|(s, c, h, n)| Op::DoStep(s, c, h, n)),
        4 => (slot(), 1u16..300, 0u8..4, real_arg()).prop_map(|(s, n, h, d)| Op::Run(s, n, h, d)),
        2 => (slot(), 0u8..5, status_kind, any::<bool>()).prop_map(|(s, w, k, n)| Op::GetStatus(s, w, k, n)),
        1 => (slot(), 0u8..4).prop_map(|(s, w)| Op::Unsupported(s, w)),
        1 => slot().prop_map(Op::ArmPanic),
        5 => (slot(), target()).prop_map(|(s, t)| Op::GetFmuState(s, t)),
        4 => (slot(), state_ref()).prop_map(|(s, r)| Op::SetFmuState(s, r)),
        3 => (slot(), prop::option::weighted(0.9, state_ref())).prop_map(|(s, r)| Op::FreeFmuState(s, r)),
        2 => (slot(), state_ref(), prop::bool::weighted(0.1)).prop_map(|(s, r, n)| Op::SerializedSize(s, r, n)),
        4 => (slot(), state_ref(), buffer).prop_map(|(s, r, b)| Op::Serialize(s, r, b)),
        5 => (slot(), bytes(), target()).prop_map(|(s, b, t)| Op::Deserialize(s, b, t)),
    ]
}

// ------------------------------------------------------------------------------------------
// The serialized-state layout as fmu-export/src/core/snapshot.rs documents it (format 4), decoded
// independently, so the oracle knows whether bytes (forged ones included) describe a valid state.
// ------------------------------------------------------------------------------------------

fn with_checksum(mut body: Vec<u8>) -> Vec<u8> {
    let c = fnv1a_64(&body);
    body.extend_from_slice(&c.to_le_bytes());
    body
}

/// Offset of the variables in a serialized state: magic 8, version (u16) 2, GUID hash 8, phase 1,
/// time 8, start 8, has-stop 1, stop 8, variable count 4.
const VALUES_AT: usize = 8 + 2 + 8 + 1 + 8 + 8 + 1 + 8 + 4;
/// The carrier tags of the format: Real 0, Integer (and Enumeration) 1, Boolean 2 (the chassis
/// has no String).
const TAG_REAL: u8 = 0;
const TAG_INTEGER: u8 = 1;
const TAG_BOOLEAN: u8 = 2;

fn is_enumeration(i: usize) -> bool {
    matches!(VARIABLES[i].ty, Type::Enumeration(_))
}

/// Decodes a serialized state into the oracle's Shadow, or None for bytes it must refuse.
fn decode(bytes: &[u8], genuine_header: &[u8]) -> Option<Shadow> {
    if bytes.len() < VALUES_AT + 8 || bytes[..18] != genuine_header[..18] {
        return None;
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a_64(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return None;
    }
    let f = |at: usize| f64::from_le_bytes(body[at..at + 8].try_into().unwrap());
    let st = match body[18] {
        0 => St::Instantiated,
        1 => St::InitializationMode,
        2 => St::StepMode,
        3 => St::Terminated,
        4 => St::Error,
        8 => St::StepFailed,
        _ => return None,
    };
    let (time, start, has_stop, stop) = (f(19), f(27), body[35], f(36));
    if has_stop > 1 || !time.is_finite() || !start.is_finite() || !stop.is_finite() {
        return None;
    }
    // What fmi2SetupExperiment and fmi2DoStep keep: an undefined stop time is written as 0, a
    // stop time is not before the start, the time is the start time until initialization
    // ends, and a step never ends past the stop time (by more than the FMU's documented
    // relative 1e-9).
    let before_start = matches!(st, St::Instantiated | St::InitializationMode);
    if (has_stop == 0 && stop.to_bits() != 0)
        || (has_stop == 1 && stop < start)
        || (before_start && time != start)
        || (matches!(st, St::StepMode | St::StepFailed) && has_stop == 1 && time > stop + 1e-9 * stop.abs().max(1.0))
    {
        return None;
    }
    let count = u32::from_le_bytes(body[44..48].try_into().unwrap()) as usize;
    if count != (0..VARIABLES.len()).filter(|&i| settable(i)).count() {
        return None;
    }
    let mut shadow = Shadow {
        st,
        time,
        start,
        stop: (has_stop == 1).then_some(stop),
        values: Shadow::new().values,
        state_sane: true,
    };
    let mut at = VALUES_AT;
    for i in (0..VARIABLES.len()).filter(|&i| settable(i)) {
        let tag = *body.get(at)?;
        at += 1;
        if is_real(i) {
            let x = *body.get(at..at + 8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).as_ref()?;
            let name = VARIABLES[i].name;
            if tag != TAG_REAL
                || !x.is_finite()
                || (name == "vx" && x < 0.0)
                || (name == "mu" && !(x > 0.0 && x <= 2.0))
            {
                return None;
            }
            shadow.values[i] = Some(Val::Real(x));
            at += 8;
        } else if is_enumeration(i) {
            let k = i32::from_le_bytes(body.get(at..at + 4)?.try_into().unwrap());
            if tag != TAG_INTEGER || !(k == LINEAR || k == NONLINEAR) {
                return None;
            }
            shadow.values[i] = Some(Val::Int(k));
            at += 4;
        } else {
            if tag != TAG_BOOLEAN {
                return None;
            }
            shadow.values[i] = Some(Val::Bool(match body.get(at)? {
                0 => false,
                1 => true,
                _ => return None,
            }));
            at += 1;
        }
    }
    // The model's own part: its length, the 10 states of the nonlinear state vector (in both
    // modes), the 2 validity flags, and the integrator's history: a flag whether it has a
    // next step size, that step size (0 without one, positive with one) and the last error
    // norm (positive); then the integrator's relative tolerance.
    let internal = u32::from_le_bytes(body.get(at..at + 4)?.try_into().unwrap()) as usize;
    at += 4;
    if body.len() - at != internal {
        return None;
    }
    let mut states = [0.0; STATE_COUNT];
    for x in states.iter_mut() {
        *x = f64::from_le_bytes(body.get(at..at + 8)?.try_into().unwrap());
        if !x.is_finite() {
            return None;
        }
        shadow.state_sane &= x.abs() <= 1e6;
        at += 8;
    }
    let (stroke, range) = (*body.get(at)?, *body.get(at + 1)?);
    if stroke > 1 || range > 1 {
        return None;
    }
    at += 2;
    // The error norm of DOPRI5's PI controller lies in [1e-4, 1] (accepted steps have norms
    // up to 1, remembered as at least 1e-4, the start value); a next step size is positive.
    let has_next = *body.get(at)?;
    let next = f64::from_le_bytes(body.get(at + 1..at + 9)?.try_into().unwrap());
    let error = f64::from_le_bytes(body.get(at + 9..at + 17)?.try_into().unwrap());
    let fresh = has_next == 0 && error == 1e-4;
    // fmi2SetupExperiment leaves the default 1e-9 or the master's, positive and at most 1e-2.
    let tolerance = f64::from_le_bytes(body.get(at + 17..at + 25)?.try_into().unwrap());
    if !(5e-324..=1e-2).contains(&tolerance)
        || has_next > 1
        || !next.is_finite()
        || !(1e-4..=1.0).contains(&error)
        || (has_next == 1 && next <= 0.0)
        || (has_next == 0 && next.to_bits() != 0)
    {
        return None;
    }
    at += 25;
    // The actuator: its limit flag, whether a torque on a locked pack was warned of, a flag
    // whether Model Exchange's energy point is set, the energies drawn and returned
    // (integrals of a non-negative power) and the point (time, pack angle and rate, applied
    // torque; all 0 without its flag). The torque is one the actuator applies: within
    // packTorqueMax, 0 on a locked pack. The point may lie after the state's time: Model
    // Exchange's fmi2SetTime may set an earlier time.
    let (limited, warned, has_point) = (*body.get(at)?, *body.get(at + 1)?, *body.get(at + 2)?);
    let mut actuator = [0.0; 6];
    for (k, v) in actuator.iter_mut().enumerate() {
        *v = f64::from_le_bytes(body.get(at + 3 + 8 * k..at + 11 + 8 * k)?.try_into().unwrap());
    }
    at += 3 + 8 * 6;
    let [drawn, returned, point_t, point_psi, point_rate, point_tau] = actuator;
    let locked_pack =
        shadow.values[VARIABLES.iter().position(|v| v.name == "packLocked").unwrap()] == Some(Val::Bool(true));
    if limited > 1
        || warned > 1
        || has_point > 1
        || actuator.iter().any(|v| !v.is_finite())
        || drawn < 0.0
        || returned < 0.0
        || (has_point == 1 && point_tau.abs() > shadow.real("packTorqueMax"))
        || (locked_pack && (point_tau != 0.0 || limited == 1 || drawn != 0.0 || returned != 0.0))
        || (has_point == 0 && [point_t, point_psi, point_rate, point_tau] != [0.0; 4])
        || (before_start && (limited == 1 || warned == 1 || has_point == 1 || drawn != 0.0 || returned != 0.0))
    {
        return None;
    }
    // The fixed mode fields rule out: an integrator history in the linear mode (it never
    // integrates), linearRangeExceeded in the nonlinear mode (never raised there), a locked
    // pack beyond its stroke. Before initialization ends nothing has moved: the state is at
    // rest at (x0, y0, yaw0), no flag, no history.
    let locked = shadow.values[VARIABLES.iter().position(|v| v.name == "packLocked").unwrap()] == Some(Val::Bool(true));
    let pose0 = [shadow.real("x0"), shadow.real("y0"), shadow.real("yaw0")];
    let at_rest = states[..7].iter().all(|x| *x == 0.0) && states[7..] == pose0;
    if (!shadow.nonlinear() && !fresh)
        || (shadow.nonlinear() && range == 1)
        || (locked && stroke == 1)
        || (before_start && !(at_rest && stroke == 0 && range == 0 && fresh))
    {
        return None;
    }
    // A state of a running (or terminated) simulation carries a vehicle that was validated:
    // one that is not physical cannot have been serialized, so it is forged and refused. (In
    // the error state it may be unphysical: a failed fmi2ExitInitializationMode leads there.)
    let initialized = matches!(st, St::StepMode | St::StepFailed | St::Terminated);
    (at == body.len() && (!initialized || shadow.physical())).then_some(shadow)
}

/// Number of states in the model's part of a snapshot.
const STATE_COUNT: usize = 10;

/// Byte offsets of the Real fields: settable Reals (each after its tag), then the states and
/// the integrator's step size and error norm.
fn real_field_offsets() -> Vec<usize> {
    let mut at = VALUES_AT;
    let mut out = Vec::new();
    for i in (0..VARIABLES.len()).filter(|&i| settable(i)) {
        at += 1;
        if is_real(i) {
            out.push(at);
            at += 8;
        } else if is_enumeration(i) {
            at += 4;
        } else {
            at += 1;
        }
    }
    at += 4;
    out.extend((0..STATE_COUNT).map(|k| at + 8 * k));
    at += 8 * STATE_COUNT + 2 + 1;
    out.extend([at, at + 8, at + 16]);
    out
}

// ------------------------------------------------------------------------------------------
// The harness: two instance slots, the FMU states handed out, serialized bytes.
// ------------------------------------------------------------------------------------------

struct Inst {
    c: fmi2Component,
    id: u64,
    name: CString,
    log: Box<Mutex<Vec<LogLine>>>,
    shadow: Shadow,
}

struct StateEntry {
    ptr: fmi2FMUstate,
    owner: u64,
    live: bool,
    shadow: Shadow,
}

struct Harness {
    slots: [Option<Inst>; 3],
    next_id: u64,
    states: Vec<StateEntry>,
    pool: Vec<(Vec<u8>, Shadow)>,
    genuine_header: Option<Vec<u8>>,
    garbage: Vec<Box<[u64; 512]>>,
    /// Logs of failed instantiations, kept until the case ends.
    // Boxed: each log's address is an instance's componentEnvironment, so it must not move.
    #[allow(clippy::vec_box)]
    refused_logs: Vec<Box<Mutex<Vec<LogLine>>>>,
}

type Outcome = Result<(), TestCaseError>;

/// The value references of `vars`, resolved to table entries, and how the call passes its
/// arrays: the count it claims and which arrays are NULL.
/// What `lay_out` gives: (value reference, table index) per variable, the value references,
/// the count the call claims, whether the vr array and whether the value array are NULL.
type Layout = (Vec<(u32, Option<usize>)>, Vec<u32>, usize, bool, bool);

fn lay_out(vars: &[VarRef], arrays: Arrays) -> Layout {
    let resolved: Vec<(u32, Option<usize>)> = vars.iter().map(|r| r.resolve()).collect();
    let vrs: Vec<u32> = resolved.iter().map(|x| x.0).collect();
    let (n, null_vr, null_values) = match arrays {
        Arrays::Normal => (vrs.len(), false, false),
        Arrays::NullVr => (vrs.len(), true, false),
        Arrays::NullValues => (vrs.len(), false, true),
        Arrays::Empty => (0, true, true),
        Arrays::Huge(n) => (n, true, true),
    };
    (resolved, vrs, n, null_vr, null_values)
}

macro_rules! ensure {
    ($cond:expr, $($fmt:tt)*) => {
        if !$cond {
            return Err(TestCaseError::fail(format!($($fmt)*)));
        }
    };
}

/// What a pointer given as an FMUstate is, for the instance `me`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Null,
    Own(usize),
    Invalid,
}

impl Harness {
    fn new() -> Self {
        Harness {
            slots: [None, None, None],
            next_id: 1,
            states: Vec::new(),
            pool: Vec::new(),
            genuine_header: None,
            garbage: vec![Box::new([0; 512]), Box::new([u64::MAX; 512]), Box::new([0x5354_4154_454f_4b21; 512])],
            refused_logs: Vec::new(),
        }
    }

    fn c(&self, slot: u8) -> fmi2Component {
        self.slots[slot as usize].as_ref().map_or(ptr::null_mut(), |i| i.c)
    }

    fn id(&self, slot: u8) -> u64 {
        self.slots[slot as usize].as_ref().map_or(0, |i| i.id)
    }

    fn resolve_state(&self, slot: u8, r: StateRef) -> fmi2FMUstate {
        let me = self.id(slot);
        let pick = |f: &dyn Fn(&StateEntry) -> bool, k: u8| {
            let v: Vec<_> = self.states.iter().filter(|e| f(e)).collect();
            if v.is_empty() {
                ptr::null_mut()
            } else {
                v[k as usize % v.len()].ptr
            }
        };
        match r {
            StateRef::Null => ptr::null_mut(),
            StateRef::Own(k) => pick(&|e| e.live && e.owner == me, k),
            StateRef::Foreign(k) => pick(&|e| e.live && e.owner != me, k),
            StateRef::Stale(k) => pick(&|e| !e.live, k),
            StateRef::Garbage(k) => self.garbage[k as usize % self.garbage.len()].as_ptr() as fmi2FMUstate,
        }
    }

    /// A pointer is a state of `me` only if it is live and `me` handed it out; a stale
    /// pointer whose address was reused for a new state of `me` is that new state.
    fn kind(&self, slot: u8, p: fmi2FMUstate) -> Kind {
        if p.is_null() {
            return Kind::Null;
        }
        let me = self.id(slot);
        match self.states.iter().position(|e| e.live && e.ptr == p) {
            Some(i) if self.states[i].owner == me => Kind::Own(i),
            _ => Kind::Invalid,
        }
    }

    fn add_state(&mut self, p: fmi2FMUstate, owner: u64, shadow: Shadow) {
        // The allocator may reuse the address of a freed state.
        self.states.retain(|e| e.ptr != p || e.live);
        self.states.push(StateEntry { ptr: p, owner, live: true, shadow });
    }

    /// Runs one exported call on `slot` and checks its status and log against `allowed`.
    fn check(
        &mut self,
        slot: u8,
        what: &'static str,
        allowed: Allowed,
        call: impl FnOnce(fmi2Component) -> fmi2Status,
    ) -> Result<fmi2Status, TestCaseError> {
        let c = self.c(slot);
        let before = self.slots[slot as usize].as_ref().map_or(0, |i| i.log.lock().unwrap().len());
        let status = counted(|| call(c));
        let Some(inst) = self.slots[slot as usize].as_mut() else {
            // A NULL instance: nothing to log to, and only fmi2Error makes sense.
            reached(what, None, status);
            ensure!(status == ERROR, "{what} on a NULL instance returned {}", status_name(status));
            return Ok(status);
        };
        let st = inst.shadow.st;
        reached(what, Some(st), status);
        ensure!(
            allowed.has(status),
            "{what} in state {st:?} returned {}, the oracle allows {allowed:?} (bits: OK=1 Warning=2 Discard=4 Error=8 Fatal=16)\nlog: {:?}",
            status_name(status),
            &inst.log.lock().unwrap()[before..]
        );
        let log = inst.log.lock().unwrap();
        let new = &log[before..];
        let name = inst.name.to_str().unwrap();
        ensure!(new.len() <= 4, "{what} logged {} lines: {new:?}", new.len());
        for l in new {
            ensure!(l.instance == name, "{what}: log line for {:?}, not {name:?}", l.instance);
            ensure!(CATEGORIES.contains(&l.category.as_str()), "{what}: undeclared category {:?}", l.category);
            ensure!(!l.message.is_empty(), "{what}: empty log message");
            ensure!(l.status <= FATAL, "{what}: log status {}", l.status);
        }
        match status {
            ERROR => ensure!(
                new.iter().any(|l| l.status == ERROR && l.category == "logStatusError"),
                "{what} returned fmi2Error without logging why: {new:?}"
            ),
            FATAL => ensure!(
                new.iter().any(|l| l.status == FATAL && l.category == "logStatusFatal"),
                "{what} returned fmi2Fatal without logging why: {new:?}"
            ),
            _ => ensure!(
                new.iter().all(|l| l.status < ERROR),
                "{what} returned {} but logged an error: {new:?}",
                status_name(status)
            ),
        }
        drop(log);
        inst.shadow.st = Fmi2.after(CS, Fmi2.call(what), Some(st), status).expect("a known state stays known");
        Ok(status)
    }

    fn shadow(&self, slot: u8) -> Option<&Shadow> {
        self.slots[slot as usize].as_ref().map(|i| &i.shadow)
    }

    fn shadow_mut(&mut self, slot: u8) -> &mut Shadow {
        &mut self.slots[slot as usize].as_mut().unwrap().shadow
    }

    /// fmi2Error if the state machine forbids `api` now (the only answer then).
    fn gate(&self, slot: u8, api: Api) -> Option<Allowed> {
        let s = self.shadow(slot)?;
        if s.st == St::Fatal {
            // After fmi2Fatal nothing but fmi2FreeInstance is defined; the FMU must still not
            // crash, and must not pretend success.
            return Some(Allowed((1 << ERROR) | (1 << FATAL)));
        }
        (!Fmi2.allowed(CS, api, s.st)).then(|| Allowed::only(ERROR))
    }

    fn free(&mut self, slot: u8) {
        if let Some(inst) = self.slots[slot as usize].take() {
            counted(|| unsafe { fmi2FreeInstance(inst.c) });
            // The FMU frees the states the master did not (FMI 2.0 section 2.1.5).
            for e in self.states.iter_mut().filter(|e| e.owner == inst.id) {
                e.live = false;
            }
        }
    }

    fn finish(&mut self) {
        for s in 0..3 {
            self.free(s);
        }
    }

    fn run(&mut self, op: &Op) -> Outcome {
        match op.clone() {
            Op::Instantiate(slot, how) => self.instantiate(slot, how),
            Op::Free(slot) => {
                if self.slots[slot as usize].is_none() {
                    counted(|| unsafe { fmi2FreeInstance(ptr::null_mut()) });
                }
                self.free(slot);
                Ok(())
            }
            Op::TypesPlatformAndVersion => {
                let tp = counted(|| unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) });
                let v = counted(|| unsafe { CStr::from_ptr(fmi2GetVersion()) });
                ensure!(tp.to_bytes() == b"default" && v.to_bytes() == b"2.0", "{tp:?} {v:?}");
                Ok(())
            }
            Op::SetDebugLogging(slot, on, cats) => self.set_debug_logging(slot, on, cats),
            Op::Setup(slot, tol, start, stop) => self.setup(slot, tol, start, stop),
            Op::EnterInit(slot) => self.enter_init(slot),
            Op::ExitInit(slot) => self.exit_init(slot),
            Op::Initialize(slot) => {
                self.setup(slot, None, 0.0, Stop::Undefined)?;
                self.enter_init(slot)?;
                self.exit_init(slot)
            }
            Op::Restart(slot, with_stop, nonlinear) => {
                self.run(&Op::Reset(slot))?;
                self.setup(slot, None, 0.0, if with_stop { Stop::After(1.0) } else { Stop::Undefined })?;
                self.enter_init(slot)?;
                if nonlinear {
                    self.run(&Op::SetDynamics(slot, NONLINEAR))?;
                }
                self.exit_init(slot)
            }
            Op::SetDynamics(slot, value) => {
                let i = VARIABLES.iter().position(|v| v.name == "dynamics").unwrap();
                let vrs = [VARIABLES[i].vr];
                let values = [value as fmi2Integer];
                self.set_common(
                    slot,
                    "fmi2SetInteger",
                    &[(Some(i), Val::Int(value))],
                    Arrays::Normal,
                    1,
                    |c, n, vr_ptr, _| unsafe { fmi2SetInteger(c, vr_ptr(&vrs), n, values.as_ptr()) },
                )
            }
            Op::Terminate(slot) => {
                let allowed = self.gate(slot, Api::Terminate).unwrap_or(Allowed::only(OK));
                self.check(slot, "fmi2Terminate", allowed, |c| unsafe { fmi2Terminate(c) })?;
                Ok(())
            }
            Op::Reset(slot) => {
                let allowed = self.gate(slot, Api::Reset).unwrap_or(Allowed::only(OK));
                if self.check(slot, "fmi2Reset", allowed, |c| unsafe { fmi2Reset(c) })? == OK {
                    *self.shadow_mut(slot) = Shadow::new();
                }
                Ok(())
            }
            Op::SetReal(slot, items, arrays) => self.set_real(slot, items, arrays),
            Op::GetReal(slot, vars, arrays) => self.get_real(slot, vars, arrays),
            Op::GetAllReals(slot) => {
                let vars = (0..VARIABLES.len())
                    .filter(|&i| !settable(i) && is_real(i))
                    .map(|i| VarRef::Any(i as u8))
                    .collect();
                self.get_real(slot, vars, Arrays::Normal)
            }
            Op::SetBoolean(slot, items, arrays) => self.set_boolean(slot, items, arrays),
            Op::GetBoolean(slot, vars, arrays) => self.get_boolean(slot, vars, arrays),
            Op::OtherType(slot, which, vrs, arrays) => self.other_type(slot, which, vrs, arrays),
            Op::DoStep(slot, current, h, nsp) => self.do_step(slot, current, h, nsp),
            Op::Run(slot, n, h, delta) => {
                let h = [1e-3, 1e-2, 0.05, 0.5][h as usize];
                for k in 0..n {
                    if self.shadow(slot).is_none_or(|s| s.st != St::StepMode) {
                        break;
                    }
                    let d = match delta {
                        RealArg::Lit(x) => x * (k as f64 * 0.1).sin(),
                        other => other.resolve(0),
                    };
                    let delta_var = VARIABLES.iter().position(|v| v.name == "delta").unwrap();
                    self.set_real(slot, vec![(VarRef::Any(delta_var as u8), RealArg::Lit(d))], Arrays::Normal)?;
                    self.do_step(slot, Current::Exact, StepSize::Lit(h), true)?;
                    let yaw = VARIABLES.iter().position(|v| v.name == "yawRate").unwrap();
                    self.get_real(slot, vec![VarRef::Any(yaw as u8)], Arrays::Normal)?;
                }
                Ok(())
            }
            Op::GetStatus(slot, which, kind, null) => self.get_status(slot, which, kind, null),
            Op::ArmPanic(slot) => {
                let delta = VARIABLES.iter().position(|v| v.name == "delta").unwrap();
                self.set_real(slot, vec![(VarRef::Any(delta as u8), RealArg::Lit(1234.5))], Arrays::Normal)
            }
            Op::Unsupported(slot, which) => {
                // The capability flags say these are not provided: fmi2Error wherever called.
                let api = [
                    Api::GetDirectionalDerivative,
                    Api::SetRealInputDerivatives,
                    Api::GetRealOutputDerivatives,
                    Api::CancelStep,
                ][which as usize % 4];
                let allowed = self.gate(slot, api).unwrap_or(Allowed::only(ERROR));
                let mut buf = [0.0f64; 4];
                let vr = [VARIABLES[2].vr; 2];
                let order = [1 as fmi2Integer; 2];
                match which {
                    0 => self.check(slot, "fmi2GetDirectionalDerivative", allowed, |c| unsafe {
                        fmi2GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, buf.as_ptr(), buf.as_mut_ptr())
                    })?,
                    1 => self.check(slot, "fmi2SetRealInputDerivatives", allowed, |c| unsafe {
                        fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), buf.as_ptr())
                    })?,
                    2 => self.check(slot, "fmi2GetRealOutputDerivatives", allowed, |c| unsafe {
                        fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), buf.as_mut_ptr())
                    })?,
                    _ => self.check(slot, "fmi2CancelStep", allowed, |c| unsafe { fmi2CancelStep(c) })?,
                };
                Ok(())
            }
            Op::GetFmuState(slot, target) => self.get_fmu_state(slot, target),
            Op::SetFmuState(slot, r) => self.set_fmu_state(slot, r),
            Op::FreeFmuState(slot, r) => self.free_fmu_state(slot, r),
            Op::SerializedSize(slot, r, null) => {
                let p = self.resolve_state(slot, r);
                let kind = self.kind(slot, p);
                let allowed = self.gate(slot, Api::FmuState).unwrap_or(match (kind, null) {
                    (Kind::Own(_), false) => Allowed::only(OK),
                    _ => Allowed::only(ERROR),
                });
                let mut size = usize::MAX;
                let size_ptr: *mut usize = if null { ptr::null_mut() } else { &mut size };
                if self.check(slot, "fmi2SerializedFMUstateSize", allowed, |c| unsafe {
                    fmi2SerializedFMUstateSize(c, p, size_ptr)
                })? == OK
                {
                    ensure!((VALUES_AT + 8..10_000).contains(&size), "serialized size {size}");
                }
                Ok(())
            }
            Op::Serialize(slot, r, buffer) => self.serialize(slot, r, buffer),
            Op::Deserialize(slot, b, target) => self.deserialize(slot, b, target),
        }
    }

    fn instantiate(&mut self, slot: u8, how: Instantiation) -> Outcome {
        self.free(slot);
        let log = Box::new(Mutex::new(Vec::new()));
        let cb = callbacks(&*log);
        let no_logger = fmi2CallbackFunctions { logger: None, ..cb };
        let id = self.next_id;
        self.next_id += 1;
        // '%' and non-ASCII in the name: the logger must get it back as it was.
        let name = CString::new(format!("fuzz%s%n-\u{e9}-{id}")).unwrap();
        let good_guid = guid();
        let wrong_guid = c"{00000000-0000-0000-0000-000000000000}";
        let (mut n, mut g, mut t, mut f): (*const c_char, *const c_char, fmi2Type, *const fmi2CallbackFunctions) =
            (name.as_ptr(), good_guid.as_ptr(), fmi2Type_fmi2CoSimulation, &cb);
        let mut logging_on = 1;
        match how {
            Instantiation::Valid { logging_on: on } => logging_on = on as fmi2Boolean,
            Instantiation::WrongGuid => g = wrong_guid.as_ptr(),
            Instantiation::NullGuid => g = ptr::null(),
            Instantiation::EmptyName => n = c"".as_ptr(),
            Instantiation::NullName => n = ptr::null(),
            Instantiation::UnknownType => t = 7,
            Instantiation::NullCallbacks => f = ptr::null(),
            Instantiation::NoLogger => f = &no_logger,
        }
        let c = counted(|| unsafe {
            fmi2Instantiate(n, t, g, c"file:///nonexistent/resources".as_ptr(), f, 0, logging_on)
        });
        let lines = log.lock().unwrap().clone();
        match how {
            Instantiation::Valid { .. } => {
                ensure!(!c.is_null(), "a valid fmi2Instantiate returned NULL: {lines:?}");
                ensure!(lines.iter().all(|l| l.status < ERROR), "{lines:?}");
                self.slots[slot as usize] = Some(Inst { c, id, name, log, shadow: Shadow::new() });
            }
            Instantiation::NullCallbacks | Instantiation::NoLogger => {
                ensure!(c.is_null(), "{how:?} was accepted");
                self.refused_logs.push(log);
            }
            _ => {
                ensure!(c.is_null(), "{how:?} was accepted");
                ensure!(
                    lines.len() == 1 && lines[0].status == ERROR && lines[0].category == "logStatusError",
                    "{how:?}: {lines:?}"
                );
                self.refused_logs.push(log);
            }
        }
        Ok(())
    }

    fn set_debug_logging(&mut self, slot: u8, on: bool, cats: Categories) -> Outcome {
        let owned: Vec<CString> =
            vec![CString::new("logNothing%d").unwrap(), CString::new(vec![0xffu8, 0xfe, b'x']).unwrap()];
        let mut unknown = Vec::new();
        let (ptrs, n, valid): (Vec<*const c_char>, usize, bool) = match &cats {
            Categories::None => (vec![], 0, true),
            Categories::NullArray(n) => (vec![], *n, false),
            Categories::List(list) => {
                let mut valid = true;
                let mut ptrs = Vec::new();
                for c in list {
                    match c {
                        Category::Known(k) => ptrs.push(CATEGORIES_C[*k as usize % 6].as_ptr()),
                        Category::Unknown(s) => {
                            valid &= CATEGORIES.contains(&s.as_str());
                            unknown.push(CString::new(s.as_str()).unwrap());
                            ptrs.push(unknown.last().unwrap().as_ptr());
                        }
                        Category::Null => {
                            valid = false;
                            ptrs.push(ptr::null());
                        }
                        Category::NotUtf8 => {
                            valid = false;
                            ptrs.push(owned[1].as_ptr());
                        }
                    }
                }
                let n = ptrs.len();
                (ptrs, n, valid)
            }
        };
        let array =
            if matches!(cats, Categories::NullArray(_)) || ptrs.is_empty() { ptr::null() } else { ptrs.as_ptr() };
        let allowed = self.gate(slot, Api::SetDebugLogging).unwrap_or(Allowed::only(if valid { OK } else { ERROR }));
        self.check(slot, "fmi2SetDebugLogging", allowed, |c| unsafe {
            fmi2SetDebugLogging(c, on as fmi2Boolean, n, array)
        })?;
        drop(unknown);
        Ok(())
    }

    fn setup(&mut self, slot: u8, tol: Option<f64>, start: f64, stop: Stop) -> Outcome {
        let stop = match stop {
            Stop::Undefined => None,
            Stop::Same => Some(start),
            Stop::After(d) => Some(start + d),
            Stop::Before => Some(start - 1.0),
            Stop::Lit(x) => Some(x),
        };
        let valid = start.is_finite() && stop.is_none_or(|s| s >= start);
        let tolerance_doubt = tol.is_some_and(|t| t.is_nan() || t <= 0.0);
        let allowed = self.gate(slot, Api::SetupExperiment).unwrap_or(match (valid, tolerance_doubt) {
            (false, _) => Allowed::only(ERROR),
            // A tolerance that is not positive may be refused or ignored: the FMU does not
            // use it.
            (true, true) => Allowed::ok_or_error(),
            (true, false) => Allowed::only(OK),
        });
        let status = self.check(slot, "fmi2SetupExperiment", allowed, |c| unsafe {
            fmi2SetupExperiment(
                c,
                tol.is_some() as fmi2Boolean,
                tol.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        })?;
        if status == OK {
            let s = self.shadow_mut(slot);
            // A stop time of +inf is no stop time.
            (s.time, s.start, s.stop) = (start, start, stop.filter(|x| x.is_finite()));
        }
        Ok(())
    }

    fn enter_init(&mut self, slot: u8) -> Outcome {
        let allowed = self.gate(slot, Api::EnterInitializationMode).unwrap_or(Allowed::only(OK));
        if self.check(slot, "fmi2EnterInitializationMode", allowed, |c| unsafe { fmi2EnterInitializationMode(c) })?
            == OK
        {
            let s = self.shadow_mut(slot);
            s.time = s.start;
        }
        Ok(())
    }

    fn exit_init(&mut self, slot: u8) -> Outcome {
        let allowed = self
            .gate(slot, Api::ExitInitializationMode)
            .unwrap_or_else(|| Allowed::only(if self.shadow(slot).is_some_and(|s| s.physical()) { OK } else { ERROR }));
        self.check(slot, "fmi2ExitInitializationMode", allowed, |c| unsafe { fmi2ExitInitializationMode(c) })?;
        Ok(())
    }

    /// Applies `items` to a copy of the shadow as the standard and model-spec say, stopping at
    /// the first refused one: the expected status and the values afterwards.
    fn predict_set(s: &Shadow, items: &[(Option<usize>, Val)]) -> (fmi2Status, Shadow) {
        let mut after = s.clone();
        for &(var, value) in items {
            let Some(i) = var else { return (ERROR, after) };
            let v = &VARIABLES[i];
            let type_ok = matches!(
                (&v.ty, value),
                (Type::Real { .. }, Val::Real(_)) | (Type::Boolean, Val::Bool(_)) | (Type::Enumeration(_), Val::Int(_))
            );
            let settable_now = Settable::of(v.causality, v.variability).is_some_and(|k| Fmi2.settable(CS, k, s.st));
            let value_ok = match value {
                Val::Real(x) => {
                    x.is_finite() && !(v.name == "vx" && x < 0.0) && !(v.name == "mu" && !(x > 0.0 && x <= 2.0))
                }
                Val::Bool(_) => true,
                Val::Int(k) => k == LINEAR || k == NONLINEAR,
            };
            if !(type_ok && settable_now && value_ok) {
                return (ERROR, after);
            }
            let previous = after.values[i];
            after.values[i] = Some(value);
            // A tunable parameter changed during the simulation must leave a physical vehicle.
            if s.st == St::StepMode && v.causality == Causality::Parameter && !after.physical() {
                after.values[i] = previous;
                return (ERROR, after);
            }
        }
        (OK, after)
    }

    fn set_real(&mut self, slot: u8, items: Vec<(VarRef, RealArg)>, arrays: Arrays) -> Outcome {
        let resolved: Vec<(u32, Option<usize>, f64)> = items
            .iter()
            .map(|(r, a)| {
                let (vr, i) = r.resolve();
                (vr, i, a.resolve(i.unwrap_or(0)))
            })
            .collect();
        let vrs: Vec<u32> = resolved.iter().map(|x| x.0).collect();
        let values: Vec<f64> = resolved.iter().map(|x| x.2).collect();
        let plan: Vec<(Option<usize>, Val)> = resolved.iter().map(|x| (x.1, Val::Real(x.2))).collect();
        self.set_common(slot, "fmi2SetReal", &plan, arrays, vrs.len(), |c, n, vr_ptr, use_values| unsafe {
            fmi2SetReal(c, vr_ptr(&vrs), n, if use_values { values.as_ptr() } else { ptr::null() })
        })
    }

    fn set_boolean(&mut self, slot: u8, items: Vec<(VarRef, i32)>, arrays: Arrays) -> Outcome {
        let resolved: Vec<(u32, Option<usize>, i32)> =
            items.iter().map(|(r, b)| (r.resolve().0, r.resolve().1, *b)).collect();
        let vrs: Vec<u32> = resolved.iter().map(|x| x.0).collect();
        let values: Vec<fmi2Boolean> = resolved.iter().map(|x| x.2).collect();
        // fmi2Boolean: 0 is false, anything else true.
        let plan: Vec<(Option<usize>, Val)> = resolved.iter().map(|x| (x.1, Val::Bool(x.2 != 0))).collect();
        self.set_common(slot, "fmi2SetBoolean", &plan, arrays, vrs.len(), |c, n, vr_ptr, use_values| unsafe {
            fmi2SetBoolean(c, vr_ptr(&vrs), n, if use_values { values.as_ptr() } else { ptr::null() })
        })
    }

    fn set_common(
        &mut self,
        slot: u8,
        what: &'static str,
        plan: &[(Option<usize>, Val)],
        arrays: Arrays,
        len: usize,
        call: impl FnOnce(fmi2Component, usize, &dyn Fn(&[u32]) -> *const u32, bool) -> fmi2Status,
    ) -> Outcome {
        let (n, null_vr, use_values) = match arrays {
            Arrays::Normal => (len, false, true),
            Arrays::NullVr => (len, true, true),
            Arrays::NullValues => (len, false, false),
            Arrays::Empty => (0, true, false),
            Arrays::Huge(n) => (n, true, false),
        };
        let broken_arrays = n > 0 && (null_vr || !use_values);
        let gated = self.gate(slot, Api::Set);
        let prediction = match (gated, self.shadow(slot)) {
            (None, Some(s)) if broken_arrays => Some((ERROR, s.clone())),
            (None, Some(s)) => Some(Self::predict_set(s, &plan[..n.min(plan.len())])),
            _ => None,
        };
        let allowed = gated.or(prediction.as_ref().map(|p| Allowed::only(p.0))).unwrap_or(Allowed::only(ERROR));
        let vr_ptr = move |v: &[u32]| if null_vr || v.is_empty() { ptr::null() } else { v.as_ptr() };
        let status = self.check(slot, what, allowed, |c| call(c, n, &vr_ptr, use_values))?;
        // The values the FMU holds now: those set before the first refused element.
        if let Some((expected, after)) = prediction {
            if status == expected {
                let s = self.shadow_mut(slot);
                s.values = after.values;
            }
        }
        Ok(())
    }

    fn expect_output(s: &Shadow, i: usize) -> Allowed {
        let well_posed = s.physical() && s.sane();
        let name = VARIABLES[i].name;
        // Cb / (2 sqrt(Kb Izb)) has no value for a mount without a spring.
        let undefined = name == "packDampingRatio" && s.real("Kb") == 0.0;
        match (well_posed, undefined) {
            (true, false) => Allowed::only(OK),
            (true, true) => Allowed::only(ERROR),
            (false, _) => Allowed::ok_or_error(),
        }
    }

    fn get_real(&mut self, slot: u8, vars: Vec<VarRef>, arrays: Arrays) -> Outcome {
        let (resolved, vrs, n, null_vr, null_values) = lay_out(&vars, arrays);
        let resolved = &resolved[..n.min(resolved.len())];
        let mut allowed = Allowed::only(OK);
        if let Some(s) = self.shadow(slot) {
            if n > 0 && (null_vr || null_values) {
                allowed = Allowed::only(ERROR);
            } else {
                for (_, i) in resolved {
                    match i {
                        Some(i) if is_real(*i) => {
                            if !settable(*i) {
                                let e = Self::expect_output(s, *i);
                                if e == Allowed::only(ERROR) {
                                    allowed = e;
                                    break;
                                }
                                if e != Allowed::only(OK) {
                                    allowed = Allowed::ok_or_error();
                                }
                            }
                        }
                        _ => {
                            allowed = Allowed::only(ERROR);
                            break;
                        }
                    }
                }
            }
        }
        let allowed = self.gate(slot, Api::Get).unwrap_or(allowed);
        let mut out = vec![f64::from_bits(0x7ff8_dead_beef_0000); vrs.len()];
        let vr_ptr = if null_vr || vrs.is_empty() { ptr::null() } else { vrs.as_ptr() };
        let out_ptr = if null_values || out.is_empty() { ptr::null_mut() } else { out.as_mut_ptr() };
        let status = self.check(slot, "fmi2GetReal", allowed, |c| unsafe { fmi2GetReal(c, vr_ptr, n, out_ptr) })?;
        if status == OK {
            let s = self.shadow(slot).unwrap();
            for (k, (_, i)) in resolved.iter().enumerate() {
                let i = i.unwrap();
                ensure!(out[k].is_finite(), "fmi2GetReal({}) returned {} with fmi2OK", VARIABLES[i].name, out[k]);
                if let Some(Val::Real(x)) = s.values[i] {
                    let same = out[k] == x || ((out[k] - x) / x).abs() < 4e-16;
                    ensure!(same, "{} reads {} but was set to {x}", VARIABLES[i].name, out[k]);
                }
            }
        }
        Ok(())
    }

    fn get_boolean(&mut self, slot: u8, vars: Vec<VarRef>, arrays: Arrays) -> Outcome {
        let (resolved, vrs, n, null_vr, null_values) = lay_out(&vars, arrays);
        let resolved = &resolved[..n.min(resolved.len())];
        let all_boolean = resolved.iter().all(|(_, i)| i.is_some_and(|i| matches!(VARIABLES[i].ty, Type::Boolean)));
        let allowed = self
            .gate(slot, Api::Get)
            .unwrap_or(Allowed::only(if (n > 0 && (null_vr || null_values)) || !all_boolean { ERROR } else { OK }));
        let mut out = vec![-7 as fmi2Boolean; vrs.len()];
        let vr_ptr = if null_vr || vrs.is_empty() { ptr::null() } else { vrs.as_ptr() };
        let out_ptr = if null_values || out.is_empty() { ptr::null_mut() } else { out.as_mut_ptr() };
        let status =
            self.check(slot, "fmi2GetBoolean", allowed, |c| unsafe { fmi2GetBoolean(c, vr_ptr, n, out_ptr) })?;
        if status == OK {
            let s = self.shadow(slot).unwrap();
            for (k, (_, i)) in resolved.iter().enumerate() {
                ensure!(out[k] == 0 || out[k] == 1, "fmi2GetBoolean gave {}", out[k]);
                if let Some(Val::Bool(b)) = s.values[i.unwrap()] {
                    ensure!((out[k] == 1) == b, "{} reads {} but was set to {b}", VARIABLES[i.unwrap()].name, out[k]);
                }
            }
        }
        Ok(())
    }

    fn other_type(&mut self, slot: u8, which: u8, vrs: Vec<u32>, arrays: Arrays) -> Outcome {
        let (n, null_vr) = match arrays {
            Arrays::Normal | Arrays::NullValues => (vrs.len(), false),
            Arrays::NullVr => (vrs.len(), true),
            Arrays::Empty => (0, true),
            Arrays::Huge(n) => (n, true),
        };
        let api = if which % 2 == 0 { Api::Get } else { Api::Set };
        let allowed = self.gate(slot, api).unwrap_or(Allowed::only(if n == 0 { OK } else { ERROR }));
        let vr_ptr = if null_vr || vrs.is_empty() { ptr::null() } else { vrs.as_ptr() };
        let mut ints = vec![0 as fmi2Integer; vrs.len().max(1)];
        let mut strs = vec![ptr::null::<c_char>(); vrs.len().max(1)];
        match which {
            0 => self.check(slot, "fmi2GetInteger", allowed, |c| unsafe {
                fmi2GetInteger(c, vr_ptr, n, ints.as_mut_ptr())
            })?,
            1 => {
                self.check(slot, "fmi2SetInteger", allowed, |c| unsafe { fmi2SetInteger(c, vr_ptr, n, ints.as_ptr()) })?
            }
            2 => self
                .check(slot, "fmi2GetString", allowed, |c| unsafe { fmi2GetString(c, vr_ptr, n, strs.as_mut_ptr()) })?,
            _ => {
                self.check(slot, "fmi2SetString", allowed, |c| unsafe { fmi2SetString(c, vr_ptr, n, strs.as_ptr()) })?
            }
        };
        Ok(())
    }

    fn do_step(&mut self, slot: u8, current: Current, h: StepSize, no_set_prior: bool) -> Outcome {
        let Some(s) = self.shadow(slot).cloned() else {
            self.check(slot, "fmi2DoStep", Allowed::only(ERROR), |c| unsafe { fmi2DoStep(c, 0.0, 0.01, 1) })?;
            return Ok(());
        };
        let t = s.time;
        let current = match current {
            Current::Exact => t,
            Current::Drift(k) => t + k as f64 * 1e-12 * t.abs().max(1.0),
            Current::Off(k) => t + k as f64 * 1e-4 * t.abs().max(1.0),
            Current::Lit(x) => x,
        };
        let h = match h {
            StepSize::Lit(h) => h,
            StepSize::ToStop => s.stop.map_or(0.01, |stop| stop - t),
            StepSize::PastStop => s.stop.map_or(0.01, |stop| stop - t + 1.0),
        };
        let mut allowed = Allowed::only(OK);
        let mut certain = true;
        if !(h > 0.0 && h.is_finite()) {
            allowed = Allowed::only(ERROR);
        } else {
            match compare_time(current, t) {
                Cmp::Different => allowed = Allowed::only(ERROR),
                Cmp::Unclear => certain = false,
                Cmp::Same => {}
            }
            let end = current + h;
            if allowed != Allowed::only(ERROR) {
                if !end.is_finite() {
                    // The step would end at a time that is not a number.
                    allowed = Allowed::only(ERROR);
                } else if let Some(stop) = s.stop {
                    if end > stop {
                        match compare_time(end, stop) {
                            Cmp::Different => allowed = Allowed::only(ERROR),
                            Cmp::Unclear => certain = false,
                            Cmp::Same => {}
                        }
                    }
                }
            }
            if allowed != Allowed::only(ERROR) {
                if cfg!(feature = "panic-hook") && s.real("delta") == TRIGGER {
                    allowed = if certain { Allowed::only(FATAL) } else { Allowed((1 << FATAL) | (1 << ERROR)) };
                } else if !(certain && s.physical() && s.sane() && s.stable() && sane_step(h)) {
                    allowed = Allowed::ok_or_error();
                }
                // The embedded integrator may find a step it cannot take (a stiff end stop of
                // extreme parameters, a huge step): fmi2Discard, and the instance stays put.
                if s.nonlinear() {
                    allowed = Allowed(allowed.0 | (1 << DISCARD));
                }
            }
        }
        let allowed = self.gate(slot, Api::DoStep).unwrap_or(allowed);
        let status = self.check(slot, "fmi2DoStep", allowed, |c| unsafe {
            fmi2DoStep(c, current, h, no_set_prior as fmi2Boolean)
        })?;
        if status == OK {
            let extreme = !(s.physical() && s.sane() && s.stable() && sane_step(h));
            let s = self.shadow_mut(slot);
            s.time = current + h;
            // Extreme inputs leave an extreme (finite) state behind them.
            s.state_sane &= !extreme;
        }
        Ok(())
    }

    fn get_status(&mut self, slot: u8, which: u8, kind: u32, null: bool) -> Outcome {
        let t = self.shadow(slot).map(|s| s.time);
        // fmi2LastSuccessfulTime and fmi2Terminated are the statuses a synchronous slave has;
        // the others are "not available": fmi2Discard.
        let supported = matches!((which, kind), (1, 2) | (3, 3));
        let allowed = self.gate(slot, Api::GetStatus).unwrap_or(Allowed::only(match (supported, null) {
            (true, false) => OK,
            (true, true) => ERROR,
            (false, _) => DISCARD,
        }));
        let mut real = f64::NAN;
        let mut status_value: fmi2Status = 77;
        let mut int: fmi2Integer = 77;
        let mut boolean: fmi2Boolean = 77;
        let mut string: fmi2String = ptr::null();
        let kind = kind as fmi2StatusKind;
        // fmi2Get(XXX)Status of `value`'s type, into `value` or NULL.
        macro_rules! get {
            ($func:ident, $value:ident) => {
                self.check(slot, stringify!($func), allowed, |c| unsafe {
                    $func(c, kind, if null { ptr::null_mut() } else { &mut $value })
                })?
            };
        }
        let status = match which {
            0 => get!(fmi2GetStatus, status_value),
            1 => get!(fmi2GetRealStatus, real),
            2 => get!(fmi2GetIntegerStatus, int),
            3 => get!(fmi2GetBooleanStatus, boolean),
            _ => get!(fmi2GetStringStatus, string),
        };
        if status == OK && which == 1 {
            ensure!(Some(real) == t, "fmi2LastSuccessfulTime = {real}, the FMU's time is {t:?}");
        }
        if status == OK && which == 3 {
            ensure!(boolean == 0, "fmi2Terminated = {boolean}");
        }
        Ok(())
    }

    /// What a call that writes `*FMUstate` may return: it needs the pointer to the cell, and
    /// a cell that holds NULL or a state of this instance.
    fn writes_state(&self, slot: u8, null_ptr: bool, kind: Kind) -> Allowed {
        self.gate(slot, Api::FmuState).unwrap_or(Allowed::only(match (null_ptr, kind) {
            (true, _) | (_, Kind::Invalid) => ERROR,
            _ => OK,
        }))
    }

    fn get_fmu_state(&mut self, slot: u8, target: Target) -> Outcome {
        let mut cell: fmi2FMUstate = match target {
            Target::Into(r) => self.resolve_state(slot, r),
            _ => ptr::null_mut(),
        };
        let kind = self.kind(slot, cell);
        let null_ptr = matches!(target, Target::NullPtr);
        let allowed = self.writes_state(slot, null_ptr, kind);
        let before = cell;
        let status = self.check(slot, "fmi2GetFMUstate", allowed, |c| unsafe {
            fmi2GetFMUstate(c, if null_ptr { ptr::null_mut() } else { &mut cell })
        })?;
        let shadow = if status == OK { Some(self.shadow(slot).unwrap().clone()) } else { None };
        self.record_state("fmi2GetFMUstate", slot, kind, cell, before, shadow)
    }

    /// Checks what fmi2GetFMUstate or fmi2DeSerializeFMUstate did to `*FMUstate` (`before` ->
    /// `cell`) and records the state the FMU now holds; `shadow` is what it holds, None when
    /// the call failed.
    fn record_state(
        &mut self,
        what: &str,
        slot: u8,
        kind: Kind,
        cell: fmi2FMUstate,
        before: fmi2FMUstate,
        shadow: Option<Shadow>,
    ) -> Result<(), TestCaseError> {
        let Some(shadow) = shadow else {
            ensure!(cell == before, "a failed {what} changed *FMUstate");
            return Ok(());
        };
        match kind {
            Kind::Own(i) => {
                ensure!(cell == before, "{what} into an existing state moved it");
                self.states[i].shadow = shadow;
            }
            _ => {
                ensure!(!cell.is_null(), "{what} returned OK and NULL");
                let id = self.id(slot);
                self.add_state(cell, id, shadow);
            }
        }
        Ok(())
    }

    fn set_fmu_state(&mut self, slot: u8, r: StateRef) -> Outcome {
        let p = self.resolve_state(slot, r);
        let kind = self.kind(slot, p);
        let allowed = self.gate(slot, Api::FmuState).unwrap_or(Allowed::only(if matches!(kind, Kind::Own(_)) {
            OK
        } else {
            ERROR
        }));
        if self.check(slot, "fmi2SetFMUstate", allowed, |c| unsafe { fmi2SetFMUstate(c, p) })? == OK {
            let Kind::Own(i) = kind else { unreachable!() };
            *self.shadow_mut(slot) = self.states[i].shadow.clone();
        }
        Ok(())
    }

    fn free_fmu_state(&mut self, slot: u8, r: Option<StateRef>) -> Outcome {
        let mut cell = r.map_or(ptr::null_mut(), |r| self.resolve_state(slot, r));
        let kind = self.kind(slot, cell);
        let null_ptr = r.is_none();
        let allowed = self.writes_state(slot, null_ptr, kind);
        let before = cell;
        let status = self.check(slot, "fmi2FreeFMUstate", allowed, |c| unsafe {
            fmi2FreeFMUstate(c, if null_ptr { ptr::null_mut() } else { &mut cell })
        })?;
        if status == OK {
            ensure!(cell.is_null(), "fmi2FreeFMUstate left *FMUstate = {cell:?}");
            if let Kind::Own(i) = kind {
                self.states[i].live = false;
            }
        } else {
            ensure!(cell == before, "a failed fmi2FreeFMUstate changed *FMUstate");
        }
        Ok(())
    }

    fn serialize(&mut self, slot: u8, r: StateRef, buffer: Buffer) -> Outcome {
        let p = self.resolve_state(slot, r);
        let kind = self.kind(slot, p);
        // The size comes from the FMU itself, as a master gets it.
        let mut needed = 0usize;
        if let Kind::Own(_) = kind {
            if self.gate(slot, Api::FmuState).is_none() {
                let allowed = Allowed::only(OK);
                self.check(slot, "fmi2SerializedFMUstateSize", allowed, |c| unsafe {
                    fmi2SerializedFMUstateSize(c, p, &mut needed)
                })?;
            }
        }
        let size = match buffer {
            Buffer::Exact => needed,
            Buffer::Larger(k) => needed + k as usize,
            Buffer::Smaller(k) => needed.saturating_sub(1 + k as usize % needed.max(1)),
            Buffer::Null => needed,
        };
        let null = matches!(buffer, Buffer::Null);
        let fits = !null && size >= needed && needed > 0;
        let allowed = self
            .gate(slot, Api::FmuState)
            .unwrap_or(Allowed::only(if matches!(kind, Kind::Own(_)) && fits { OK } else { ERROR }));
        let mut buf = vec![0x55 as fmi2Byte; size.max(1)];
        let status = self.check(slot, "fmi2SerializeFMUstate", allowed, |c| unsafe {
            fmi2SerializeFMUstate(c, p, if null { ptr::null_mut() } else { buf.as_mut_ptr() }, size)
        })?;
        if status == OK {
            let Kind::Own(i) = kind else { unreachable!() };
            let bytes: Vec<u8> = buf[..needed].iter().map(|&b| b as u8).collect();
            ensure!(
                buf[needed..size].iter().all(|&b| b == 0x55),
                "fmi2SerializeFMUstate wrote past the serialized size"
            );
            let header = self.genuine_header.get_or_insert_with(|| bytes[..VALUES_AT].to_vec()).clone();
            let decoded = decode(&bytes, &header);
            ensure!(decoded.is_some(), "the oracle cannot read a genuine serialized state");
            let entry = &self.states[i].shadow;
            let d = decoded.unwrap();
            ensure!(
                d.st == entry.st
                    && d.time == entry.time
                    && d.start == entry.start
                    && d.stop == entry.stop
                    && d.values == entry.values,
                "the serialized state is not the state that was taken:\n{d:?}\n{entry:?}"
            );
            let shadow = entry.clone();
            self.pool.push((bytes, shadow));
        }
        Ok(())
    }

    fn deserialize(&mut self, slot: u8, b: Bytes, target: Target) -> Outcome {
        let pick = |k: u8| -> Option<(Vec<u8>, Shadow)> {
            (!self.pool.is_empty()).then(|| self.pool[k as usize % self.pool.len()].clone())
        };
        let mut null_with = None;
        let data: Vec<u8> = match b {
            Bytes::Pool(k) => pick(k).map(|p| p.0).unwrap_or_default(),
            Bytes::Truncated(k, n) => pick(k)
                .map(|(mut v, _)| {
                    let keep = n as usize % v.len().max(1);
                    v.truncate(keep);
                    v
                })
                .unwrap_or_default(),
            Bytes::Extended(k, tail) => pick(k)
                .map(|(mut v, _)| {
                    v.extend(tail);
                    v
                })
                .unwrap_or_default(),
            Bytes::Flipped(k, i, x) => pick(k)
                .map(|(mut v, _)| {
                    let n = v.len();
                    v[i as usize % n] ^= x;
                    v
                })
                .unwrap_or_default(),
            Bytes::Forged(k, i, x) => pick(k)
                .map(|(mut v, _)| {
                    v.truncate(v.len() - 8);
                    let n = v.len();
                    v[i as usize % n] = x;
                    with_checksum(v)
                })
                .unwrap_or_default(),
            Bytes::ForgedReal(k, field, x) => pick(k)
                .map(|(mut v, _)| {
                    v.truncate(v.len() - 8);
                    let offsets = real_field_offsets();
                    let at = offsets[field as usize % offsets.len()];
                    v[at..at + 8].copy_from_slice(&x.to_le_bytes());
                    with_checksum(v)
                })
                .unwrap_or_default(),
            Bytes::Random(v) => v,
            Bytes::NullWithSize(n) => {
                null_with = Some(n);
                Vec::new()
            }
        };
        let decoded = match (&self.genuine_header, null_with) {
            (Some(h), None) => decode(&data, h),
            _ => None,
        };
        let mut cell: fmi2FMUstate = match target {
            Target::Into(r) => self.resolve_state(slot, r),
            _ => ptr::null_mut(),
        };
        let kind = self.kind(slot, cell);
        let null_ptr = matches!(target, Target::NullPtr);
        let ok = decoded.is_some() && !null_ptr && kind != Kind::Invalid;
        let allowed = self.gate(slot, Api::FmuState).unwrap_or(Allowed::only(if ok { OK } else { ERROR }));
        let (bytes_ptr, size) = match null_with {
            Some(n) => (ptr::null(), n),
            None => (data.as_ptr() as *const fmi2Byte, data.len()),
        };
        let before = cell;
        let status = self.check(slot, "fmi2DeSerializeFMUstate", allowed, |c| unsafe {
            fmi2DeSerializeFMUstate(c, bytes_ptr, size, if null_ptr { ptr::null_mut() } else { &mut cell })
        })?;
        let shadow = if status == OK { Some(decoded.unwrap()) } else { None };
        self.record_state("fmi2DeSerializeFMUstate", slot, kind, cell, before, shadow)
    }
}

static CATEGORIES_C: [&CStr; 6] =
    [c"logEvents", c"logStatusWarning", c"logStatusDiscard", c"logStatusError", c"logStatusFatal", c"logAll"];

fn execute(ops: &[Op]) -> Outcome {
    let mut h = Harness::new();
    // Two instances from the start (slot 2 stays empty until instantiated: calls on it pass
    // a NULL instance).
    h.instantiate(0, Instantiation::Valid { logging_on: true })?;
    h.instantiate(1, Instantiation::Valid { logging_on: false })?;
    let result = ops
        .iter()
        .enumerate()
        .try_for_each(|(k, op)| h.run(op).map_err(|e| TestCaseError::fail(format!("operation {k} {op:?}: {e}"))));
    h.finish();
    result
}

#[test]
fn arbitrary_call_sequences_never_crash_and_follow_the_standard() {
    fmu_export::testing::quiet_provoked_panics();
    let cases = env_or("FUZZ_CASES", DEFAULT_CASES);
    let max_ops = env_or("FUZZ_MAX_OPS", DEFAULT_MAX_OPS);
    let seed: u64 = env_or("FUZZ_SEED", rand_seed());
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 20_000, ..Config::default() };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes(seed));
    let mut runner = TestRunner::new_with_rng(config, rng);
    let started = std::time::Instant::now();
    let calls_before = CALLS.load(Ordering::Relaxed);
    let result = runner.run(&prop::collection::vec(op(), 1..max_ops), |ops| execute(&ops));
    let calls = CALLS.load(Ordering::Relaxed) - calls_before;
    println!(
        "fuzz_call_sequences: seed {seed}, {cases} cases of up to {max_ops} operations, {calls} C calls in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    println!(
        "{:<30} {:<20} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "function", "state before", "OK", "Warning", "Discard", "Error", "Fatal"
    );
    for ((f, st), n) in REACHED.lock().unwrap().iter() {
        println!("{f:<30} {st:<20} {:>9} {:>9} {:>9} {:>9} {:>9}", n[0], n[1], n[2], n[3], n[4]);
    }
    if let Err(e) = result {
        panic!("seed {seed} (rerun with FUZZ_SEED={seed}): {e}");
    }
}

fn rand_seed() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.as_nanos() as u64)
}

fn seed_bytes(seed: u64) -> [u8; 32] {
    let mut b = [0u8; 32];
    for (k, chunk) in b.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(&(seed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)).to_le_bytes());
    }
    b
}

// ------------------------------------------------------------------------------------------
// Directed cases: what the fuzzer found, kept as plain regression tests.
// ------------------------------------------------------------------------------------------

#[test]
fn oracle_start_values_are_the_fmus() {
    // Reading every settable Real in initialization mode compares it with the oracle's start
    // value: the two implementations agree on where they start.
    let mut h = Harness::new();
    h.instantiate(0, Instantiation::Valid { logging_on: false }).unwrap();
    h.enter_init(0).unwrap();
    let all = (0..VARIABLES.len()).filter(|&i| settable(i) && is_real(i)).map(|i| VarRef::Any(i as u8)).collect();
    h.get_real(0, all, Arrays::Normal).unwrap();
    assert_eq!(h.shadow(0).unwrap().st, St::InitializationMode);
    h.finish();
}

/// The minimal failing inputs the fuzzer found (see TESTING.md), replayed as they were shrunk.
#[test]
fn found_unvalidated_parameters_gave_inf_with_fmi2ok() {
    // Caf = 0 set before initialization, a refused call puts the instance in the Error state,
    // where getters are allowed: understeerGradient was inf with fmi2OK.
    let caf = VARIABLES.iter().position(|v| v.name == "Caf").unwrap() as u8;
    execute(&[
        Op::SetReal(0, vec![(VarRef::Any(caf), RealArg::Lit(0.0))], Arrays::Normal),
        Op::GetReal(0, vec![], Arrays::Normal),
        Op::GetAllReals(0),
    ])
    .unwrap();
    // The same in initialization mode with vxLow = 0 and vx = 0: ay, alphaFront, FyFront NaN.
    let (vx_low, vx) = (VARIABLES.iter().position(|v| v.name == "vxLow").unwrap() as u8, 1u8);
    execute(&[
        Op::Setup(0, None, 0.0, Stop::Undefined),
        Op::EnterInit(0),
        Op::SetReal(
            0,
            vec![(VarRef::Any(vx_low), RealArg::Lit(0.0)), (VarRef::Any(vx), RealArg::Lit(0.0))],
            Arrays::Normal,
        ),
        Op::GetAllReals(0),
    ])
    .unwrap();
}

#[test]
fn found_a_huge_step_gave_nan_with_fmi2ok() {
    execute(&[Op::Initialize(0), Op::DoStep(0, Current::Exact, StepSize::Lit(1e300), false), Op::GetAllReals(0)])
        .unwrap();
    execute(&[
        Op::Initialize(0),
        Op::SetReal(0, vec![(VarRef::Any(1), RealArg::Lit(1e308))], Arrays::Normal),
        Op::GetAllReals(0),
        Op::DoStep(0, Current::Exact, StepSize::Lit(0.01), false),
    ])
    .unwrap();
}

#[test]
fn found_an_infinite_stop_time_made_unreadable_states() {
    execute(&[
        Op::Setup(0, None, 0.0, Stop::Lit(f64::INFINITY)),
        Op::GetFmuState(0, Target::New),
        Op::Serialize(0, StateRef::Own(0), Buffer::Exact),
        Op::Deserialize(0, Bytes::Pool(0), Target::New),
    ])
    .unwrap();
}

#[test]
fn found_foreign_stale_and_counterfeit_fmu_states_were_used() {
    execute(&[
        Op::GetFmuState(1, Target::New),
        Op::SetFmuState(0, StateRef::Foreign(0)),
        Op::FreeFmuState(0, Some(StateRef::Foreign(0))),
    ])
    .unwrap();
    // Freed, then passed again: refused without being read (valgrind and ASan runs check it).
    execute(&[
        Op::GetFmuState(0, Target::New),
        Op::FreeFmuState(0, Some(StateRef::Own(0))),
        Op::SetFmuState(0, StateRef::Stale(0)),
        Op::FreeFmuState(0, Some(StateRef::Stale(0))),
    ])
    .unwrap();
    // Memory filled with the old "live" marker is not a state.
    execute(&[Op::SetFmuState(0, StateRef::Garbage(2)), Op::GetFmuState(0, Target::Into(StateRef::Garbage(2)))])
        .unwrap();
    // States left to fmi2FreeInstance, then the instance freed: its states are gone with it.
    execute(&[
        Op::GetFmuState(0, Target::New),
        Op::Free(0),
        Op::Instantiate(0, Instantiation::Valid { logging_on: true }),
        Op::SetFmuState(0, StateRef::Stale(0)),
    ])
    .unwrap();
}
