//! The FMU's cost as a co-simulation master sees it: the built shared library is loaded with
//! dlopen and every fmi2 function is resolved by name, as fmpy or any importer does; nothing
//! is called through Rust. Run with `cargo bench --bench c_abi`; the table at the end is the
//! one in the README's performance section.
//!
//! The library measured is the cdylib that `cargo bench` builds with the rlib (in
//! target/release/deps; `cargo bench` does not copy it to target/release), or
//! target/release's if that is newer; when neither is newer than src/, the bench runs
//! `cargo build --release --lib` first, so it never measures a stale build. Set
//! `FMU_BENCH_LIB=/path/to/binary.so` to measure another build of this FMU instead.
//!
//! Every figure is also given as a ratio to a bare 4x4 matrix-vector update (the arithmetic
//! floor of one step of this model), measured in the same run. Each benchmark is measured
//! twice: by criterion (its statistics, and its comparison with the previous run), and
//! interleaved with the bare update in ~50 us batches, 1000 rounds, the ratio taken per
//! round. The table printed at the end comes from the interleaved rounds: on a shared
//! 2-core machine another process's load hits both sides of a round alike, so the ratios
//! hold where criterion's back-to-back figures drift. A filter argument selects benchmarks
//! as criterion's does (`cargo bench --bench c_abi -- 'do_step|bare'`).

use std::ffi::CString;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

use criterion::Criterion;
use fmi_sys::fmi2::*;
use fmu_export::testing::Log;
use libloading::Library;
use nalgebra::{Matrix4, Vector4};
use oscillatable_pack_chassis::variables::{STATES, VARIABLES};
use oscillatable_pack_chassis::ExportedModel;

const OK: fmi2Status = fmi2Status_fmi2OK;
const GROUP: &str = "c_abi";

// ---------------------------------------------------------------------------------------
// The importer's side: the library, its symbols and a logger.
// ---------------------------------------------------------------------------------------

/// The function type inside fmi-sys's `Option<unsafe extern "C" fn ...>` typedefs.
trait FnOf {
    type F: Copy;
}
impl<F: Copy> FnOf for Option<F> {
    type F = F;
}
type Fp<T> = <T as FnOf>::F;

/// The fmi2 functions the bench calls, resolved by name from the loaded library.
struct Api {
    instantiate: Fp<fmi2InstantiateTYPE>,
    free_instance: Fp<fmi2FreeInstanceTYPE>,
    setup_experiment: Fp<fmi2SetupExperimentTYPE>,
    enter_init: Fp<fmi2EnterInitializationModeTYPE>,
    exit_init: Fp<fmi2ExitInitializationModeTYPE>,
    set_real: Fp<fmi2SetRealTYPE>,
    set_integer: Fp<fmi2SetIntegerTYPE>,
    get_real: Fp<fmi2GetRealTYPE>,
    do_step: Fp<fmi2DoStepTYPE>,
    get_state: Fp<fmi2GetFMUstateTYPE>,
    set_state: Fp<fmi2SetFMUstateTYPE>,
    free_state: Fp<fmi2FreeFMUstateTYPE>,
    get_version: Fp<fmi2GetVersionTYPE>,
    new_discrete_states: Fp<fmi2NewDiscreteStatesTYPE>,
    enter_continuous_time: Fp<fmi2EnterContinuousTimeModeTYPE>,
    set_time: Fp<fmi2SetTimeTYPE>,
    set_states: Fp<fmi2SetContinuousStatesTYPE>,
    get_derivatives: Fp<fmi2GetDerivativesTYPE>,
    directional: Fp<fmi2GetDirectionalDerivativeTYPE>,
    _lib: Library,
}

/// Resolves one symbol, panicking with its name if the library lacks it.
macro_rules! sym {
    ($lib:expr, $name:ident, $ty:ty) => {{
        let s: libloading::Symbol<$ty> = unsafe { $lib.get(concat!(stringify!($name), "\0").as_bytes()) }
            .unwrap_or_else(|e| panic!("the FMU does not export {}: {e}", stringify!($name)));
        (*s).expect("a resolved symbol is not NULL")
    }};
}

impl Api {
    fn load(path: &Path) -> Api {
        // SAFETY: loading our own FMU binary; its initialisers are Rust's std only.
        let lib = unsafe { Library::new(path) }.unwrap_or_else(|e| panic!("cannot dlopen {}: {e}", path.display()));
        Api {
            instantiate: sym!(lib, fmi2Instantiate, fmi2InstantiateTYPE),
            free_instance: sym!(lib, fmi2FreeInstance, fmi2FreeInstanceTYPE),
            setup_experiment: sym!(lib, fmi2SetupExperiment, fmi2SetupExperimentTYPE),
            enter_init: sym!(lib, fmi2EnterInitializationMode, fmi2EnterInitializationModeTYPE),
            exit_init: sym!(lib, fmi2ExitInitializationMode, fmi2ExitInitializationModeTYPE),
            set_real: sym!(lib, fmi2SetReal, fmi2SetRealTYPE),
            set_integer: sym!(lib, fmi2SetInteger, fmi2SetIntegerTYPE),
            get_real: sym!(lib, fmi2GetReal, fmi2GetRealTYPE),
            do_step: sym!(lib, fmi2DoStep, fmi2DoStepTYPE),
            get_state: sym!(lib, fmi2GetFMUstate, fmi2GetFMUstateTYPE),
            set_state: sym!(lib, fmi2SetFMUstate, fmi2SetFMUstateTYPE),
            free_state: sym!(lib, fmi2FreeFMUstate, fmi2FreeFMUstateTYPE),
            get_version: sym!(lib, fmi2GetVersion, fmi2GetVersionTYPE),
            new_discrete_states: sym!(lib, fmi2NewDiscreteStates, fmi2NewDiscreteStatesTYPE),
            enter_continuous_time: sym!(lib, fmi2EnterContinuousTimeMode, fmi2EnterContinuousTimeModeTYPE),
            set_time: sym!(lib, fmi2SetTime, fmi2SetTimeTYPE),
            set_states: sym!(lib, fmi2SetContinuousStates, fmi2SetContinuousStatesTYPE),
            get_derivatives: sym!(lib, fmi2GetDerivatives, fmi2GetDerivativesTYPE),
            directional: sym!(lib, fmi2GetDirectionalDerivative, fmi2GetDirectionalDerivativeTYPE),
            _lib: lib,
        }
    }
}

/// What the FMU logged during the whole run (instances run with logging off, so only errors,
/// which are always logged): a benchmark that provoked one measured an error path.
static LOG: Log = Mutex::new(Vec::new());

fn callbacks() -> fmi2CallbackFunctions {
    fmu_export::testing::callbacks(&LOG)
}

fn vr(name: &str) -> fmi2ValueReference {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

#[cold]
#[inline(never)]
fn failed(what: &str, s: fmi2Status) -> ! {
    panic!("{what} returned status {s}")
}

#[inline(always)]
fn check(what: &str, s: fmi2Status) {
    if s != OK {
        failed(what, s)
    }
}

/// What fmi2Instantiate needs, kept alive for the whole run.
struct Setup {
    name: CString,
    guid: CString,
    resources: CString,
    callbacks: fmi2CallbackFunctions,
}

impl Setup {
    fn new() -> Setup {
        Setup {
            name: CString::new("bench").unwrap(),
            guid: CString::new(fmu_export::fmi2::description::guid::<ExportedModel>()).unwrap(),
            resources: CString::new("file:///tmp").unwrap(),
            callbacks: callbacks(),
        }
    }
}

/// One instance, freed on drop.
struct Instance<'a> {
    api: &'a Api,
    c: fmi2Component,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) }
    }
}

/// fmi2Instantiate through fmi2ExitInitializationMode, logging off, from t = 0, no stop time.
fn initialized<'a>(api: &'a Api, setup: &Setup, delta: f64) -> Instance<'a> {
    initialized_as(api, setup, delta, fmi2Type_fmi2CoSimulation, LINEAR)
}

/// The items of the `dynamics` enumeration.
const LINEAR: i32 = 1;
const NONLINEAR: i32 = 2;
/// Continuous states in either mode.
const NX: usize = 10;

/// A Model Exchange instance through its first event iteration, in Continuous-Time Mode.
fn continuous_time<'a>(api: &'a Api, setup: &Setup, delta: f64, dynamics: i32) -> Instance<'a> {
    let f = initialized_as(api, setup, delta, fmi2Type_fmi2ModelExchange, dynamics);
    unsafe {
        let mut info: fmi2EventInfo = std::mem::zeroed();
        check("fmi2NewDiscreteStates", (api.new_discrete_states)(f.c, &mut info));
        check("fmi2EnterContinuousTimeMode", (api.enter_continuous_time)(f.c));
    }
    f
}

fn initialized_as<'a>(api: &'a Api, setup: &Setup, delta: f64, fmu_type: fmi2Type, dynamics: i32) -> Instance<'a> {
    unsafe {
        let c = (api.instantiate)(
            setup.name.as_ptr(),
            fmu_type,
            setup.guid.as_ptr(),
            setup.resources.as_ptr(),
            &setup.callbacks,
            0,
            0,
        );
        if c.is_null() {
            panic!("fmi2Instantiate returned NULL (see the FMU log above: a stale library?)");
        }
        let inst = Instance { api, c };
        check("fmi2SetupExperiment", (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0));
        check("fmi2EnterInitializationMode", (api.enter_init)(c));
        check("fmi2SetReal", (api.set_real)(c, &vr("delta"), 1, &delta));
        check("fmi2SetInteger", (api.set_integer)(c, &vr("dynamics"), 1, &dynamics));
        check("fmi2ExitInitializationMode", (api.exit_init)(c));
        inst
    }
}

// ---------------------------------------------------------------------------------------
// Finding and building the library.
// ---------------------------------------------------------------------------------------

/// The target directory this bench binary was built in: <target>/release/deps/c_abi-HASH.
fn target_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(dir);
    }
    let exe = std::env::current_exe().expect("the bench knows its own path");
    exe.ancestors()
        .nth(3)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// The newest modification time of the library's sources (src/ and build.rs).
fn newest_source() -> SystemTime {
    fn walk(dir: &Path, newest: &mut SystemTime) {
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, newest);
            } else if let Ok(t) = entry.metadata().and_then(|m| m.modified()) {
                *newest = (*newest).max(t);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut newest =
        std::fs::metadata(root.join("build.rs")).and_then(|m| m.modified()).unwrap_or(SystemTime::UNIX_EPOCH);
    walk(&root.join("src"), &mut newest);
    newest
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// The library to measure: FMU_BENCH_LIB if set; else the cdylib that `cargo bench` has just
/// built next to the rlib this bench links (target/release/deps: same rustc run, same
/// flags as `cargo build --release`), or target/release's; if neither is newer than the
/// sources, `cargo build --release --lib` first.
fn library(target: &Path) -> PathBuf {
    if let Some(p) = std::env::var_os("FMU_BENCH_LIB") {
        return PathBuf::from(p);
    }
    let name = format!("{}oscillatable_pack_chassis{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    let release = target.join("release");
    // <target>/<profile>/deps/c_abi-HASH: the deps folder this bench was built into
    // (release for `cargo bench`, debug for `cargo test --benches`).
    let deps = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| release.join("deps"));
    let sources = newest_source();
    let fresh = [deps.join(&name), release.join(&name)]
        .into_iter()
        .filter_map(|p| Some((modified(&p)?, p)))
        .filter(|(t, _)| *t >= sources)
        .max_by_key(|(t, _)| *t);
    if let Some((_, p)) = fresh {
        return p;
    }
    let lib = release.join(&name);
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    eprintln!("c_abi bench: no {name} newer than the sources: cargo build --release --lib");
    let status = Command::new(&cargo)
        .args(["build", "--release", "--lib", "--target-dir"])
        .arg(target)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => panic!("`cargo build --release --lib` failed ({s}): cannot measure {}", lib.display()),
        Err(e) => {
            panic!("cannot run cargo to build {}: {e}; build it with `cargo build --release --lib`", lib.display())
        }
    }
    assert!(lib.exists(), "`cargo build --release --lib` did not produce {}", lib.display());
    lib
}

// ---------------------------------------------------------------------------------------
// The benchmarks.
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy)]
enum Target {
    None,
    /// At most this many times the bare update.
    Ratio(f64),
    /// At most this many nanoseconds.
    Nanos(f64),
}

/// The paired measurement of one benchmark: per round, ns per call of the benchmark and of
/// the bare update measured right before or after it.
struct Paired {
    id: &'static str,
    what: &'static str,
    target: Target,
    rounds: Vec<(f64, f64)>,
}

/// How each benchmark is measured twice: by criterion (its own statistics and its
/// comparison with the previous run), and interleaved with the bare update in short
/// batches, so that the ratios hold even while other processes load the machine.
struct Runner<'c> {
    criterion: &'c mut Criterion,
    filter: Option<String>,
    smoke_test: bool,
    rounds: usize,
    results: Vec<Paired>,
}

/// The floor: the model's discrete update x = Ad x + Bd u, with Ad, Bd and the state read
/// from memory and x written back at every step, as in the FMU (black_box keeps the
/// optimiser from holding them in registers or folding the steps together).
struct Bare {
    ad: Matrix4<f64>,
    bd: Vector4<f64>,
    x: Vector4<f64>,
}

impl Bare {
    fn new() -> Bare {
        Bare {
            ad: Matrix4::from_fn(|i, j| if i == j { 0.99 } else { 1e-3 * (i + 2 * j) as f64 }),
            bd: Vector4::new(1e-3, 2e-3, 3e-3, 4e-3),
            x: Vector4::zeros(),
        }
    }

    #[inline(always)]
    fn update(&mut self) {
        let (ad, bd, x) = black_box((&self.ad, &self.bd, &mut self.x));
        *x = ad * *x + bd * black_box(DELTA);
    }
}

/// ns per call of `n` calls of `op`; `flush` runs after them, untimed.
#[inline(always)]
fn time_batch(n: usize, op: &mut impl FnMut(), flush: &mut impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        op();
    }
    let ns = t.elapsed().as_nanos() as f64 / n as f64;
    flush();
    ns
}

/// Calls per batch so that one batch lasts about `BATCH_NS` (at most `max`).
fn batch_size(op: &mut impl FnMut(), flush: &mut impl FnMut(), max: usize) -> usize {
    const BATCH_NS: f64 = 50_000.0;
    let per_call = (0..5).map(|_| time_batch(max.min(16), op, flush)).fold(f64::INFINITY, f64::min);
    ((BATCH_NS / per_call.max(0.1)) as usize).clamp(1, max)
}

impl Runner<'_> {
    fn selected(&self, id: &str) -> bool {
        // Criterion takes the filter as a regex; alternatives (a|b) of plain names are enough here.
        let full = format!("{GROUP}/{id}");
        self.filter.as_deref().is_none_or(|f| {
            f.split('|').any(|part| {
                let core = part.trim_start_matches('^').trim_end_matches('$');
                match (part.starts_with('^'), part.ends_with('$')) {
                    (true, true) => full == core,
                    (true, false) => full.starts_with(core),
                    (false, true) => full.ends_with(core),
                    (false, false) => full.contains(core),
                }
            })
        })
    }

    /// Measures `op`, one call as a master makes it; `flush` runs untimed after each batch
    /// (it frees what the calls made), and a batch is at most `max_batch` calls.
    fn bench(
        &mut self,
        id: &'static str,
        what: &'static str,
        target: Target,
        max_batch: usize,
        mut op: impl FnMut(),
        mut flush: impl FnMut(),
    ) {
        if !self.selected(id) {
            return;
        }
        self.criterion.benchmark_group(GROUP).bench_function(id, |b| {
            b.iter_custom(|iters| {
                let (mut total, mut done) = (Duration::ZERO, 0);
                while done < iters {
                    let n = (iters - done).min(max_batch as u64);
                    let t = Instant::now();
                    for _ in 0..n {
                        op();
                    }
                    total += t.elapsed();
                    flush();
                    done += n;
                }
                total
            })
        });
        if self.smoke_test {
            return;
        }
        let mut bare = Bare::new();
        let mut bare_op = || bare.update();
        let mut nothing = || {};
        let n_op = batch_size(&mut op, &mut flush, max_batch);
        let n_bare = batch_size(&mut bare_op, &mut nothing, 1 << 20);
        let rounds = (0..self.rounds)
            .map(|r| {
                // Alternate which goes first, so neither always follows the other.
                if r % 2 == 0 {
                    let b = time_batch(n_bare, &mut bare_op, &mut nothing);
                    (time_batch(n_op, &mut op, &mut flush), b)
                } else {
                    let x = time_batch(n_op, &mut op, &mut flush);
                    (x, time_batch(n_bare, &mut bare_op, &mut nothing))
                }
            })
            .collect();
        self.results.push(Paired { id, what, target, rounds });
    }
}

const DELTA: f64 = 0.01;
const VX: f64 = 100.0 / 3.6;

/// fmi2DoStep of `f` by `h`, its inputs held, one call a measured operation.
fn held_steps(r: &mut Runner, api: &Api, f: &Instance, id: &'static str, what: &'static str, target: Target, h: f64) {
    let mut t = 0.0;
    r.bench(
        id,
        what,
        target,
        1 << 20,
        || {
            check("fmi2DoStep", unsafe { (api.do_step)(f.c, t, h, 1) });
            t += h;
        },
        || {},
    );
}

fn benches(r: &mut Runner, api: &Api, setup: &Setup) {
    // (5) The bare update itself, as a benchmark of its own.
    let mut bare = Bare::new();
    r.bench(
        "bare_update",
        "(5) bare x = Ad x + Bd u (nalgebra, in the bench)",
        Target::None,
        1 << 20,
        || bare.update(),
        || {},
    );

    r.bench(
        "call_floor",
        "fmi2GetVersion through dlsym (one C call, nothing done)",
        Target::None,
        1 << 20,
        || unsafe {
            black_box((api.get_version)());
        },
        || {},
    );
    // sideslip = atan2(vy, vx): the one transcendental function of a master cycle.
    r.bench(
        "atan2",
        "libm atan2 alone (the sideslip output is one)",
        Target::None,
        1 << 20,
        || {
            black_box(black_box(0.0123f64).atan2(black_box(VX)));
        },
        || {},
    );

    // (1) fmi2DoStep with constant inputs.
    for (id, what, h) in [
        ("do_step_1ms", "(1) fmi2DoStep, constant inputs, h = 1 ms", 1e-3),
        ("do_step_10ms", "(1) fmi2DoStep, constant inputs, h = 10 ms", 1e-2),
    ] {
        held_steps(r, api, &initialized(api, setup, DELTA), id, what, Target::Ratio(2.5), h);
    }

    // (2) One master cycle: both inputs in, one step, the four headline outputs out.
    {
        let f = initialized(api, setup, DELTA);
        let inputs = [vr("delta"), vr("vx")];
        let outputs = [vr("yawRate"), vr("packAngle"), vr("sideslip"), vr("ay")];
        let steer: Vec<f64> =
            (0..1000).map(|k| DELTA * (2.0 * std::f64::consts::PI * k as f64 / 1000.0).sin()).collect();
        let (mut t, mut k, h) = (0.0, 0, 1e-3);
        let mut y = [0.0; 4];
        r.bench(
            "master_cycle",
            "(2) SetReal(delta, vx) + DoStep + GetReal(4 outputs)",
            Target::Ratio(4.0),
            1 << 20,
            || unsafe {
                let u = [steer[k], VX];
                check("fmi2SetReal", (api.set_real)(f.c, inputs.as_ptr(), 2, u.as_ptr()));
                check("fmi2DoStep", (api.do_step)(f.c, t, h, 1));
                check("fmi2GetReal", (api.get_real)(f.c, outputs.as_ptr(), 4, y.as_mut_ptr()));
                black_box(&y);
                t += h;
                k = if k + 1 == steer.len() { 0 } else { k + 1 };
            },
            || {},
        );
    }

    // (3) vx new at every step: the continuous and the discrete system are rebuilt each time.
    {
        let f = initialized(api, setup, DELTA);
        let speeds: Vec<f64> = (0..1000).map(|k| 20.0 + 0.01 * k as f64).collect();
        let (mut t, mut k, h, vx) = (0.0, 0, 1e-3, vr("vx"));
        r.bench(
            "vx_changes",
            "(3) SetReal(vx) + DoStep, vx new at every step",
            Target::Nanos(2000.0),
            1 << 20,
            || unsafe {
                check("fmi2SetReal", (api.set_real)(f.c, &vx, 1, &speeds[k]));
                check("fmi2DoStep", (api.do_step)(f.c, t, h, 1));
                t += h;
                k = if k + 1 == speeds.len() { 0 } else { k + 1 };
            },
            || {},
        );
    }

    // (7) The nonlinear mode: the embedded integrator inside fmi2DoStep, at its default tolerance.
    held_steps(
        r,
        api,
        &initialized_as(api, setup, DELTA, fmi2Type_fmi2CoSimulation, NONLINEAR),
        "nonlinear_do_step_1ms",
        "(7) nonlinear fmi2DoStep, constant inputs, h = 1 ms",
        Target::Nanos(1000.0),
        1e-3,
    );

    // (6) What a Modelica tool's solver calls: one right-hand side, and the full Jacobian of
    // the 10 derivatives in the 10 states and the inputs (delta, vx, mu), in either mode.
    for (dynamics, rhs, jacobian, what_rhs, what_jacobian) in [
        (
            LINEAR,
            "me_rhs",
            "me_jacobian_full",
            "(6) ME: SetTime + SetContinuousStates + GetDerivatives",
            "(6) ME: full 10x13 Jacobian, 13 fmi2GetDirectionalDerivative calls",
        ),
        (
            NONLINEAR,
            "nonlinear_me_rhs",
            "nonlinear_me_jacobian",
            "(7) nonlinear ME: SetTime + SetContinuousStates + GetDerivatives",
            "(7) nonlinear ME: full 10x13 Jacobian, 13 fmi2GetDirectionalDerivative calls",
        ),
    ] {
        let f = continuous_time(api, setup, DELTA, dynamics);
        let mut x = [0.0; NX];
        (x[0], x[1], x[2], x[3], x[4], x[5], x[6]) = (0.1, 0.05, -0.02, 0.01, 0.005, 0.003, 0.5);
        let (mut t, mut dx) = (0.0, [0.0; NX]);
        r.bench(
            rhs,
            what_rhs,
            Target::None,
            1 << 20,
            || unsafe {
                check("fmi2SetTime", (api.set_time)(f.c, t));
                check("fmi2SetContinuousStates", (api.set_states)(f.c, x.as_ptr(), NX));
                check("fmi2GetDerivatives", (api.get_derivatives)(f.c, dx.as_mut_ptr(), NX));
                x[0] = black_box(dx[0]) * 1e-6 + 0.1;
                t += 1e-6;
            },
            || {},
        );
        // The bench measures speed, not the description: the model's own state table serves.
        let derivatives: Vec<fmi2ValueReference> = STATES.iter().map(|s| vr(s.derivative)).collect();
        let knowns: Vec<fmi2ValueReference> =
            STATES.iter().map(|s| s.state).chain(["delta", "vx", "mu"]).map(vr).collect();
        if dynamics == LINEAR {
            // Today's figure, for comparison with earlier runs: the 4 dynamic states'
            // derivatives in those states and the two inputs.
            let mut column = [0.0; 4];
            let knowns = &knowns[..4].iter().chain(&knowns[10..12]).copied().collect::<Vec<_>>();
            r.bench(
                "me_jacobian",
                "(6) ME: 4x6 Jacobian of the dynamic states, 6 fmi2GetDirectionalDerivative calls",
                Target::None,
                1 << 16,
                || unsafe {
                    for k in knowns {
                        check(
                            "fmi2GetDirectionalDerivative",
                            (api.directional)(f.c, derivatives.as_ptr(), 4, k, 1, &1.0, column.as_mut_ptr()),
                        );
                        black_box(&column);
                    }
                },
                || {},
            );
        }
        let mut column = [0.0; NX];
        r.bench(
            jacobian,
            what_jacobian,
            Target::None,
            1 << 16,
            || unsafe {
                for k in &knowns {
                    check(
                        "fmi2GetDirectionalDerivative",
                        (api.directional)(f.c, derivatives.as_ptr(), NX, k, 1, &1.0, column.as_mut_ptr()),
                    );
                    black_box(&column);
                }
            },
            || {},
        );
    }

    // (4) Set-up costs. The instances are freed after each batch, untimed.
    {
        let mut made: Vec<Instance> = Vec::with_capacity(64);
        let made = std::cell::RefCell::new(&mut made);
        r.bench(
            "instantiate_to_init",
            "(4) fmi2Instantiate .. fmi2ExitInitializationMode",
            Target::None,
            64,
            || {
                let f = initialized(api, setup, DELTA);
                made.borrow_mut().push(f);
            },
            || made.borrow_mut().clear(),
        );
    }
    {
        let f = initialized(api, setup, DELTA);
        for k in 0..100 {
            check("fmi2DoStep", unsafe { (api.do_step)(f.c, k as f64 * 1e-3, 1e-3, 1) });
        }
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        check("fmi2GetFMUstate", unsafe { (api.get_state)(f.c, &mut state) });
        let slot = std::cell::Cell::new(state);
        r.bench(
            "get_fmu_state",
            "(4) fmi2GetFMUstate into an existing state",
            Target::None,
            1 << 20,
            || {
                let mut s = slot.get();
                check("fmi2GetFMUstate", unsafe { (api.get_state)(f.c, &mut s) });
                slot.set(s);
            },
            || {},
        );
        r.bench(
            "set_fmu_state",
            "(4) fmi2SetFMUstate",
            Target::None,
            1 << 20,
            || {
                check("fmi2SetFMUstate", unsafe { (api.set_state)(f.c, slot.get()) });
            },
            || {},
        );
        let mut s = slot.get();
        check("fmi2FreeFMUstate", unsafe { (api.free_state)(f.c, &mut s) });
    }
}

// ---------------------------------------------------------------------------------------
// The summary table.
// ---------------------------------------------------------------------------------------

/// Median, 25th and 75th percentiles, and the 5th: what the rounds least disturbed by other
/// processes (or by the other hyperthread of the host's core) give.
fn quartiles(mut v: Vec<f64>) -> (f64, f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.25), q(0.75), q(0.05))
}

fn json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// Criterion's median and its 95% confidence interval, if it measured `id` in this run.
fn criterion_median(out: &Path, id: &str, since: SystemTime) -> Option<(f64, f64, f64)> {
    let path = out.join(GROUP).join(id).join("new").join("estimates.json");
    if modified(&path)? < since {
        return None;
    }
    let med = json(&path)?["median"].clone();
    let ci = &med["confidence_interval"];
    Some((med["point_estimate"].as_f64()?, ci["lower_bound"].as_f64()?, ci["upper_bound"].as_f64()?))
}

fn ns(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    }
}

fn summary(results: &[Paired], out: &Path, since: SystemTime, lib: &Path) {
    if results.is_empty() {
        return;
    }
    println!();
    println!("Library: {}", lib.display());
    println!(
        "Each benchmark interleaved with the bare update in ~50 us batches, {} rounds: median, p25..p75 and p5 \
         of the rounds; the ratio is taken per round. Criterion's median and its 95% CI for comparison.",
        results[0].rounds.len()
    );
    println!();
    println!("| benchmark | median [ns] | p25..p75 [ns] | p5 [ns] | x bare update, median (p25..p75) | x bare, p5 | criterion median [95% CI] [ns] | target | met |");
    println!("|---|---:|---:|---:|---:|---:|---:|---|---|");
    for p in results {
        let (med, q1, q3, q05) = quartiles(p.rounds.iter().map(|r| r.0).collect());
        let (ratio, r1, r3, r05) = quartiles(p.rounds.iter().map(|r| r.0 / r.1).collect());
        let crit = criterion_median(out, p.id, since)
            .map(|(m, lo, hi)| format!("{} [{}..{}]", ns(m), ns(lo), ns(hi)))
            .unwrap_or_else(|| "-".into());
        let (target, met) = match p.target {
            Target::None => (String::new(), ""),
            Target::Ratio(t) => (format!("<= {t}x"), if ratio <= t { "yes" } else { "NO" }),
            Target::Nanos(t) => (format!("<= {} us", t / 1000.0), if med <= t { "yes" } else { "NO" }),
        };
        println!(
            "| {} | {} | {}..{} | {} | {:.2} ({:.2}..{:.2}) | {:.2} | {} | {} | {} |",
            p.what,
            ns(med),
            ns(q1),
            ns(q3),
            ns(q05),
            ratio,
            r1,
            r3,
            r05,
            crit,
            target,
            met
        );
    }
    let (bare, b1, b3, _) = quartiles(results.iter().flat_map(|p| p.rounds.iter().map(|r| r.1)).collect());
    println!();
    println!("The bare update over all rounds: median {} ns (p25..p75 {}..{} ns).", ns(bare), ns(b1), ns(b3));
    println!();
}

fn main() {
    let target = target_dir();
    let out = target.join("criterion");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut criterion = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(2000))
        .sample_size(50)
        .output_directory(&out)
        .configure_from_args();
    let since = SystemTime::now();
    let lib = library(&target);
    eprintln!("c_abi bench: measuring {}", lib.display());
    let api = Api::load(&lib);
    let setup = Setup::new();
    let mut runner = Runner {
        criterion: &mut criterion,
        // The same filter criterion applies (a substring here).
        filter: args.iter().find(|a| !a.starts_with('-')).cloned(),
        // Without --bench (`cargo test --benches`) criterion runs each benchmark once as a
        // test; so does the interleaved measurement (not at all).
        smoke_test: args.iter().any(|a| a == "--test") || !args.iter().any(|a| a == "--bench"),
        rounds: 1000,
        results: Vec::new(),
    };
    benches(&mut runner, &api, &setup);
    let results = std::mem::take(&mut runner.results);
    criterion.final_summary();
    summary(&results, &out, since, &lib);
    let errors = LOG
        .lock()
        .unwrap()
        .iter()
        .filter(|l| l.status >= fmi2Status_fmi2Error)
        .inspect(|l| eprintln!("[FMU log] {l:?}"))
        .count();
    assert_eq!(errors, 0, "the FMU logged {errors} error(s): a benchmark measured an error path");
}
