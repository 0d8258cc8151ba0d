//! Call-sequence fuzzing of the Model Exchange interface: proptest drives arbitrary sequences
//! of the functions a Modelica tool's solver calls, with good and bad arguments, and checks
//! every status against the FMI 2.0 Model Exchange state machine (section 3.2.3) as the
//! layer's oracle writes it from the standard (`fmu_export::testing::oracle`), not from
//! `fmu-export/src/fmi2/phase.rs`.
//!
//! Checked after every call: nothing panics or aborts; the status is the oracle's (fmi2OK for
//! a well-formed call in a state that allows it, fmi2Error otherwise, and the instance is in
//! the error state from then on); every Real returned with fmi2OK is finite; the continuous
//! states read back exactly what was last set (through reset and FMU states); every fmi2Error
//! is explained by an error line in the log.
//!
//! FUZZ_CASES bounds the number of cases (default 20000), FUZZ_SEED fixes the seed.

mod common;

use common::{Fmu, LogLine, ERROR, NX, OK};
use fmi_sys::fmi2::*;
use fmu_export::testing::event_info;
use fmu_export::testing::oracle::Version::Fmi2;
use fmu_export::testing::oracle::{Call, Settable, State as St};
use oscillatable_pack_chassis::exports::*;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
/// The states of section 3.2.3 (a sequence without the panic hook reaches all but Fatal).
use St::*;

const ME: fmu_export::Interface = fmu_export::Interface::ModelExchange;

#[derive(Debug, Clone)]
enum Op {
    Setup,
    EnterInit,
    ExitInit,
    SetInput {
        vx: bool,
        value: f64,
    },
    SetKb(f64),
    SetTime(f64),
    SetStates {
        nx: usize,
        x: [f64; NX],
    },
    /// fmi2SetInteger(dynamics): linear 1, nonlinear 2 (fixed: before initialization ends).
    SetDynamics(i32),
    /// The road friction, refused outside (0, 2].
    SetMu(f64),
    GetStates(usize),
    GetDerivatives(usize),
    GetNominals(usize),
    GetEventIndicators(usize),
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    GetOutputs,
    GetDirectionalDerivative,
    DoStep,
    Terminate,
    Reset,
    GetFmuState,
    SetFmuState,
    /// fmi2Reset, then the calls that reach Continuous-Time Mode: keeps sequences out of the
    /// error state so that the deep states are fuzzed too.
    Restart,
    /// As Restart, in the nonlinear mode.
    RestartNonlinear,
}

/// What a well-behaved importer calls from Instantiated to Continuous-Time Mode.
const TO_CONTINUOUS_TIME: [Op; 5] =
    [Op::Setup, Op::EnterInit, Op::ExitInit, Op::NewDiscreteStates, Op::EnterContinuousTimeMode];

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -0.3..0.3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => -1e6..1e6f64,
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => Just(Op::Setup),
        1 => Just(Op::EnterInit),
        1 => Just(Op::ExitInit),
        1 => (any::<bool>(), prop_oneof![4 => 0.0..60.0f64, 1 => Just(-1.0), 1 => Just(f64::NAN)])
            .prop_map(|(vx, value)| Op::SetInput { vx, value: if vx { value } else { value / 100.0 } }),
        1 => prop_oneof![3 => 500.0..5000.0f64, 1 => Just(-10.0), 1 => Just(f64::NAN)].prop_map(Op::SetKb),
        1 => prop_oneof![4 => 0.0..10.0f64, 1 => Just(f64::INFINITY)].prop_map(Op::SetTime),
        4 => (prop_oneof![6 => Just(NX), 1 => Just(4usize)], prop::array::uniform10(real()))
            .prop_map(|(nx, x)| Op::SetStates { nx, x }),
        1 => prop_oneof![4 => Just(NX), 1 => Just(4usize)].prop_map(Op::GetStates),
        3 => prop_oneof![4 => Just(NX), 1 => Just(0usize)].prop_map(Op::GetDerivatives),
        1 => prop_oneof![4 => Just(NX), 1 => Just(2usize)].prop_map(Op::GetNominals),
        1 => prop_oneof![4 => Just(2usize), 1 => Just(1usize)].prop_map(Op::GetEventIndicators),
        1 => prop::sample::select(vec![1, 2, 2, 0, 3]).prop_map(Op::SetDynamics),
        1 => prop_oneof![4 => 0.05..2.0f64, 1 => Just(0.0), 1 => Just(2.5), 1 => Just(f64::NAN)].prop_map(Op::SetMu),
        2 => Just(Op::EnterEventMode),
        2 => Just(Op::NewDiscreteStates),
        2 => Just(Op::EnterContinuousTimeMode),
        3 => Just(Op::CompletedIntegratorStep),
        2 => Just(Op::GetOutputs),
        1 => Just(Op::GetDirectionalDerivative),
        1 => Just(Op::DoStep),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => Just(Op::GetFmuState),
        1 => Just(Op::SetFmuState),
        3 => Just(Op::Restart),
        2 => Just(Op::RestartNonlinear),
    ]
}

/// Calls made in each state before the call, and how many of them returned fmi2OK: shows
/// that a run reaches the deep states.
static REACHED: std::sync::Mutex<[(u64, u64); 9]> = std::sync::Mutex::new([(0, 0); 9]);

/// What the oracle knows of the instance.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    st: St,
    x: [f64; NX],
    kb_physical: bool,
    /// dynamics = nonlinear: its model is built from the parameters, and refuses to compute
    /// with unphysical ones (the linear model's matrices exist for any Kb).
    nonlinear: bool,
}

impl Shadow {
    fn new() -> Self {
        Shadow { st: Instantiated, x: [0.0; NX], kb_physical: true, nonlinear: false }
    }
}

/// The value references of the states, in the order of the state vector: vy, yawRate,
/// packRate, packAngle, alphaFrontLag, alphaRearLag, ayLoadTransfer, x, y, yaw.
const STATES: [u32; NX] = [14, 10, 15, 11, 40, 41, 42, 21, 22, 23];

fn vr(name: &str) -> u32 {
    common::vr(name)
}

/// The row of the standard's table that `op` calls.
fn row(op: &Op) -> Call {
    match op {
        Op::Setup => Call::SetupExperiment,
        Op::EnterInit => Call::EnterInitializationMode,
        Op::ExitInit => Call::ExitInitializationMode,
        Op::SetInput { .. } | Op::SetMu(_) | Op::SetKb(_) | Op::SetDynamics(_) => Call::Set,
        Op::SetTime(_) => Call::SetTime,
        Op::SetStates { .. } => Call::SetContinuousStates,
        Op::GetStates(_) | Op::GetDerivatives(_) | Op::GetEventIndicators(_) => Call::GetModelVector,
        Op::GetOutputs => Call::Get,
        Op::GetDirectionalDerivative => Call::GetDirectionalDerivative,
        Op::GetNominals(_) => Call::GetNominalsOfContinuousStates,
        Op::EnterEventMode => Call::EnterEventMode,
        Op::NewDiscreteStates => Call::NewDiscreteStates,
        Op::EnterContinuousTimeMode => Call::EnterContinuousTimeMode,
        Op::CompletedIntegratorStep => Call::CompletedIntegratorStep,
        Op::DoStep => Call::DoStep,
        Op::Terminate => Call::Terminate,
        Op::Reset => Call::Reset,
        Op::GetFmuState | Op::SetFmuState => Call::FmuState,
        Op::Restart | Op::RestartNonlinear => unreachable!("expanded by apply"),
    }
}

/// One step of the oracle: whether `op` is allowed in `st` (section 3.2.3's table and the
/// footnotes of fmi2SetXXX, from the layer's oracle).
fn allowed(op: &Op, st: St) -> bool {
    // vx, delta and mu are inputs, Kb a tunable parameter, dynamics a fixed one.
    let kind = match op {
        Op::SetInput { .. } | Op::SetMu(_) => Some(Settable::Input),
        Op::SetKb(_) => Some(Settable::TunableParameter),
        Op::SetDynamics(_) => Some(Settable::FixedParameter),
        _ => None,
    };
    match kind {
        Some(kind) => Fmi2.settable(ME, kind, st),
        None => Fmi2.allowed(ME, row(op), st),
    }
}

struct Run {
    f: Fmu,
    shadow: Shadow,
    saved: Option<(fmi2FMUstate, Shadow)>,
}

impl Run {
    /// Calls the FMU; returns the status and any Reals it returned.
    fn call(&mut self, op: &Op) -> (fmi2Status, Vec<f64>) {
        let c = self.f.c;
        let mut reals = Vec::new();
        let status = unsafe {
            match op {
                Op::Setup => fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                Op::EnterInit => fmi2EnterInitializationMode(c),
                Op::ExitInit => fmi2ExitInitializationMode(c),
                Op::SetInput { vx, value } => fmi2SetReal(c, &vr(if *vx { "vx" } else { "delta" }), 1, value),
                Op::SetKb(k) => fmi2SetReal(c, &vr("Kb"), 1, k),
                Op::SetDynamics(d) => fmi2SetInteger(c, &vr("dynamics"), 1, d),
                Op::SetMu(mu) => fmi2SetReal(c, &vr("mu"), 1, mu),
                Op::SetTime(t) => fmi2SetTime(c, *t),
                Op::SetStates { nx, x } => fmi2SetContinuousStates(c, x.as_ptr(), *nx),
                Op::GetStates(n) | Op::GetDerivatives(n) | Op::GetNominals(n) | Op::GetEventIndicators(n) => {
                    reals = vec![f64::NAN; *n];
                    let p = reals.as_mut_ptr();
                    match op {
                        Op::GetStates(_) => fmi2GetContinuousStates(c, p, *n),
                        Op::GetDerivatives(_) => fmi2GetDerivatives(c, p, *n),
                        Op::GetNominals(_) => fmi2GetNominalsOfContinuousStates(c, p, *n),
                        _ => fmi2GetEventIndicators(c, p, *n),
                    }
                }
                Op::EnterEventMode => fmi2EnterEventMode(c),
                Op::NewDiscreteStates => {
                    let mut info = event_info();
                    fmi2NewDiscreteStates(c, &mut info)
                }
                Op::EnterContinuousTimeMode => fmi2EnterContinuousTimeMode(c),
                Op::CompletedIntegratorStep => {
                    let (mut enter, mut terminate) = (0, 0);
                    fmi2CompletedIntegratorStep(c, 1, &mut enter, &mut terminate)
                }
                Op::GetOutputs => {
                    let vrs = [vr("yawRate"), vr("sideslip"), vr("ay"), vr("der(packRate)"), vr("FyFront")];
                    reals = vec![f64::NAN; vrs.len()];
                    fmi2GetReal(c, vrs.as_ptr(), vrs.len(), reals.as_mut_ptr())
                }
                Op::GetDirectionalDerivative => {
                    let (u, k, seed) = ([vr("der(yawRate)"), vr("ay")], [vr("vy"), vr("delta")], [1.0, 0.5]);
                    reals = vec![f64::NAN; 2];
                    fmi2GetDirectionalDerivative(c, u.as_ptr(), 2, k.as_ptr(), 2, seed.as_ptr(), reals.as_mut_ptr())
                }
                Op::DoStep => fmi2DoStep(c, 0.0, 0.01, 1),
                Op::Terminate => fmi2Terminate(c),
                Op::Reset => fmi2Reset(c),
                Op::GetFmuState => {
                    let mut s = self.saved.map_or(std::ptr::null_mut(), |(s, _)| s);
                    let status = fmi2GetFMUstate(c, &mut s);
                    if status == OK {
                        self.saved = Some((s, self.shadow));
                    }
                    status
                }
                Op::SetFmuState => fmi2SetFMUstate(c, self.saved.map_or(std::ptr::null_mut(), |(s, _)| s)),
                Op::Restart | Op::RestartNonlinear => unreachable!("expanded by apply"),
            }
        };
        (status, reals)
    }

    /// The oracle's status for a call that is allowed in the current state, and its effect on
    /// what the instance holds (where it leads, the oracle's `after` says).
    fn expect(&mut self, op: &Op) -> fmi2Status {
        let s = &mut self.shadow;
        let ok = match op {
            Op::Setup => true,
            Op::EnterInit => true,
            Op::ExitInit => s.kb_physical,
            Op::SetInput { vx, value } => value.is_finite() && (!vx || *value >= 0.0),
            Op::SetKb(k) => {
                if !k.is_finite() {
                    false
                } else if s.st == EventMode {
                    // A running model refuses an unphysical tunable value and keeps the old one.
                    *k >= 0.0
                } else {
                    s.kb_physical = *k >= 0.0;
                    true
                }
            }
            Op::SetTime(t) => t.is_finite(),
            Op::SetStates { nx, x } => {
                let good = *nx == NX && x.iter().all(|v| v.is_finite());
                if good {
                    s.x = *x;
                }
                good
            }
            Op::GetStates(n) | Op::GetNominals(n) => *n == NX,
            Op::GetDerivatives(n) => *n == NX && (s.kb_physical || !s.nonlinear),
            Op::GetEventIndicators(n) => *n == 2,
            Op::SetDynamics(d) => {
                if *d == 1 || *d == 2 {
                    s.nonlinear = *d == 2;
                }
                *d == 1 || *d == 2
            }
            Op::SetMu(mu) => *mu > 0.0 && *mu <= 2.0,
            Op::EnterEventMode | Op::EnterContinuousTimeMode => true,
            Op::NewDiscreteStates | Op::CompletedIntegratorStep => true,
            Op::GetOutputs | Op::GetDirectionalDerivative => s.kb_physical || !s.nonlinear,
            Op::DoStep => false,
            Op::Terminate => true,
            Op::Reset => {
                *s = Shadow::new();
                true
            }
            Op::GetFmuState => true,
            Op::Restart | Op::RestartNonlinear => unreachable!("expanded by apply"),
            Op::SetFmuState => match self.saved {
                Some((_, saved)) => {
                    *s = saved;
                    true
                }
                None => false,
            },
        };
        if ok {
            OK
        } else {
            ERROR
        }
    }

    fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        if let Op::Restart = op {
            return std::iter::once(&Op::Reset).chain(TO_CONTINUOUS_TIME.iter()).try_for_each(|o| self.apply(o));
        }
        if let Op::RestartNonlinear = op {
            let [setup, enter, rest @ ..] = &TO_CONTINUOUS_TIME;
            return [&Op::Reset, setup, enter, &Op::SetDynamics(2)]
                .into_iter()
                .chain(rest.iter())
                .try_for_each(|o| self.apply(o));
        }
        self.f.clear_log();
        let before = self.shadow;
        let expected = if allowed(op, before.st) { self.expect(op) } else { ERROR };
        let (status, reals) = self.call(op);
        let lines: Vec<LogLine> = self.f.lines();
        let reached = &mut REACHED.lock().unwrap()[before.st as usize];
        reached.0 += 1;
        reached.1 += (status == OK) as u64;
        prop_assert!(
            status == expected,
            "{op:?} in {:?}: status {status}, expected {expected}; log {lines:?}",
            before.st
        );
        // From the state `expect` left: a restored snapshot's, or the one before the call.
        self.shadow.st = Fmi2.after(ME, Some(row(op)), Some(self.shadow.st), status).expect("a known state");
        if status == ERROR {
            prop_assert!(lines.iter().any(|l| l.status == ERROR), "{op:?}: fmi2Error without a logged reason");
            return Ok(());
        }
        prop_assert!(lines.iter().all(|l| l.status < ERROR), "{op:?} OK but logged an error: {lines:?}");
        prop_assert!(reals.iter().all(|v| v.is_finite()), "{op:?} returned {reals:?}");
        if let Op::GetStates(_) = op {
            prop_assert!(reals == self.shadow.x, "states read {reals:?}, last set {:?}", self.shadow.x);
        }
        Ok(())
    }
}

fn execute(ops: &[Op]) -> Result<(), TestCaseError> {
    let mut run = Run { f: Fmu::model_exchange("fuzz-me"), shadow: Shadow::new(), saved: None };
    for op in ops {
        run.apply(op)?;
    }
    // The state vector and the state variables are one thing.
    if !matches!(run.shadow.st, Instantiated) {
        let (s, x) = run.f.get_real(&STATES);
        prop_assert!(s == OK && x == run.shadow.x, "state variables {x:?} vs states {:?}", run.shadow.x);
    }
    Ok(())
}

#[test]
fn arbitrary_model_exchange_sequences_follow_the_standard() {
    let (mut runner, seed) = common::fuzz_runner(20_000);
    let cases = runner.config().cases;
    let started = std::time::Instant::now();
    // Half the cases start in Continuous-Time Mode, as a solver's calls do.
    let sequence = (any::<bool>(), prop::collection::vec(op(), 1..80)).prop_map(|(start_running, ops)| {
        if start_running {
            [vec![Op::Restart], ops].concat()
        } else {
            ops
        }
    });
    let result = runner.run(&sequence, |ops| execute(&ops));
    println!("fuzz_model_exchange: seed {seed}, {cases} cases in {:.1} s", started.elapsed().as_secs_f64());
    let states = [Instantiated, InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error];
    let reached = *REACHED.lock().unwrap();
    for st in states {
        let (calls, ok) = reached[st as usize];
        println!("  {st:?}: {calls} calls, {ok} fmi2OK");
    }
    if let Err(e) = result {
        panic!("seed {seed} (rerun with FUZZ_SEED={seed}): {e}");
    }
}
