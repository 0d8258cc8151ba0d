//! Test harness: an importer written against the C ABI of the exported fmi2 functions,
//! with a logger that records every message of its instance. Tests call the `extern "C"`
//! functions exactly as a master does, with raw pointers, so they reach every error path.
//!
//! One file for the host's tests (tests/common/mod.rs re-exports it) and for the C-ABI tests of
//! platform-tests/, which are compiled for win64 and aarch64 too: so it needs nothing beyond
//! the chassis, fmi-sys and the layer's testing harness (no proptest, no files of the
//! repository), which is what keeps those cross builds small.
#![allow(dead_code)]

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Mutex;

use fmi_sys::fmi2::*;
pub use fmu_export::testing::{callbacks, LogLine};
pub use oscillatable_pack_chassis::exports::*;
use oscillatable_pack_chassis::variables::VARIABLES;
use oscillatable_pack_chassis::ExportedModel;

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// The items of the `dynamics` enumeration, written down here rather than read from the code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dynamics {
    Linear = 1,
    Nonlinear = 2,
}

/// The continuous states in the order of the state vector (modelDescription's Derivatives).
pub const STATES: [&str; 10] =
    ["vy", "yawRate", "packRate", "packAngle", "alphaFrontLag", "alphaRearLag", "ayLoadTransfer", "x", "y", "yaw"];
pub const DERIVATIVES: [&str; 10] = [
    "der(vy)",
    "der(yawRate)",
    "der(packRate)",
    "der(packAngle)",
    "der(alphaFrontLag)",
    "der(alphaRearLag)",
    "der(ayLoadTransfer)",
    "der(x)",
    "der(y)",
    "der(yaw)",
];
pub const NX: usize = 10;

/// Every Real output of the FMU, by name, in table order: what "every output" means in a test.
pub fn real_outputs() -> Vec<&'static str> {
    use fmu_export::{Carrier, Causality};
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty.carrier() == Carrier::Real)
        .map(|v| v.name)
        .collect()
}

/// Value reference of a variable by name, from the FMU's table.
pub fn vr(name: &str) -> fmi2ValueReference {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

pub fn guid() -> CString {
    CString::new(fmu_export::fmi2::description::guid::<ExportedModel>()).unwrap()
}

/// fmi2Instantiate of the chassis as a master calls it: its GUID, resources at file:///tmp,
/// visible off. NULL if the FMU refused.
///
/// # Safety
/// The logger environment of `cb` must stay valid until the instance is freed.
pub unsafe fn instantiate(
    name: &CStr,
    fmu_type: fmi2Type,
    cb: &fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    fmi2Instantiate(name.as_ptr(), fmu_type, guid().as_ptr(), c"file:///tmp".as_ptr(), cb, 0, logging_on as fmi2Boolean)
}

/// One instance, freed on drop. Its log outlives nothing: it is boxed and owned here.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Mutex<Vec<LogLine>>>,
    pub name: CString,
}

impl Fmu {
    /// Instantiates with logging on; panics if instantiation fails.
    pub fn new(name: &str) -> Fmu {
        Fmu::try_new(name, true).unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"))
    }

    /// Instantiates for Co-Simulation; on failure returns what was logged.
    pub fn try_new(name: &str, logging_on: bool) -> Result<Fmu, Vec<LogLine>> {
        Fmu::try_new_as(name, fmi2Type_fmi2CoSimulation, logging_on)
    }

    /// Instantiates for Model Exchange, logging on; panics if instantiation fails.
    pub fn model_exchange(name: &str) -> Fmu {
        Fmu::try_new_as(name, fmi2Type_fmi2ModelExchange, true)
            .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"))
    }

    /// Instantiates for `fmu_type`; on failure returns what was logged.
    pub fn try_new_as(name: &str, fmu_type: fmi2Type, logging_on: bool) -> Result<Fmu, Vec<LogLine>> {
        let log = Box::new(Mutex::new(Vec::new()));
        let cb = callbacks(&*log);
        let name = CString::new(name).unwrap();
        // The log is boxed and owned by the Fmu, which frees the instance on drop.
        let c = unsafe { instantiate(&name, fmu_type, &cb, logging_on) };
        if c.is_null() {
            Err(log.into_inner().unwrap())
        } else {
            Ok(Fmu { c, log, name })
        }
    }

    /// Instantiated, set up from t = 0 with no stop time, and initialized.
    pub fn initialized(name: &str) -> Fmu {
        Fmu::initialized_with(name, &[], &[])
    }

    /// As `initialized`, with Real and Boolean values set before initialization.
    pub fn initialized_with(name: &str, reals: &[(&str, f64)], booleans: &[(&str, bool)]) -> Fmu {
        let f = Fmu::new(name);
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, OK);
        for (n, v) in reals {
            assert_eq!(f.set_real(&[vr(n)], &[*v]), OK, "setting {n}: {:?}", f.errors());
        }
        for (n, v) in booleans {
            assert_eq!(f.set_boolean(&[vr(n)], &[*v]), OK, "setting {n}");
        }
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK, "{:?}", f.errors());
        f
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, 0, 0.0, start, stop.is_some() as fmi2Boolean, stop.unwrap_or(0.0)) }
    }

    pub fn enter_init(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    pub fn set_real(&self, vrs: &[fmi2ValueReference], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_boolean(&self, vrs: &[fmi2ValueReference], values: &[bool]) -> fmi2Status {
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        unsafe { fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }

    pub fn set_integer(&self, vrs: &[fmi2ValueReference], values: &[i32]) -> fmi2Status {
        let v: Vec<fmi2Integer> = values.iter().map(|&x| x as fmi2Integer).collect();
        unsafe { fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }

    pub fn integer(&self, name: &str) -> i32 {
        let mut out: fmi2Integer = -1;
        let s = unsafe { fmi2GetInteger(self.c, &vr(name), 1, &mut out) };
        assert_eq!(s, OK, "fmi2GetInteger({name}): {:?}", self.errors());
        out as i32
    }

    /// Chooses the equations, in initialization mode or before it.
    pub fn set_dynamics(&self, dynamics: Dynamics) {
        assert_eq!(self.set_integer(&[vr("dynamics")], &[dynamics as i32]), OK, "{:?}", self.errors());
    }

    pub fn get_real(&self, vrs: &[fmi2ValueReference]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    /// One Real by name; panics unless the call succeeds.
    pub fn real(&self, name: &str) -> f64 {
        let (s, v) = self.get_real(&[vr(name)]);
        assert_eq!(s, OK, "fmi2GetReal({name}): {:?}", self.errors());
        v[0]
    }

    pub fn boolean(&self, name: &str) -> bool {
        let mut out: fmi2Boolean = -1;
        let s = unsafe { fmi2GetBoolean(self.c, &vr(name), 1, &mut out) };
        assert_eq!(s, OK, "fmi2GetBoolean({name})");
        out != 0
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }

    /// Steps from `t0` n times by h, setting `delta` first at each step; returns the yaw rate
    /// after each step.
    pub fn run(&self, t0: f64, h: f64, n: usize, delta: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = t0 + k as f64 * h;
                assert_eq!(self.set_real(&[vr("delta")], &[delta(t)]), OK);
                assert_eq!(self.do_step(t, h), OK, "{:?}", self.errors());
                self.real("yawRate")
            })
            .collect()
    }

    pub fn lines(&self) -> Vec<LogLine> {
        self.log.lock().unwrap().clone()
    }

    pub fn errors(&self) -> Vec<String> {
        self.lines().into_iter().filter(|l| l.status >= ERROR).map(|l| l.message).collect()
    }

    pub fn clear_log(&self) {
        self.log.lock().unwrap().clear();
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// A null pointer of any type, for the error paths.
pub fn null<T>() -> *mut T {
    ptr::null_mut()
}
