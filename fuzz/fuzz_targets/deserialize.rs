//! fmi2DeSerializeFMUstate of the chassis on arbitrary bytes. The first byte chooses how the
//! rest is given: with bit 0 set, the rest is a state's body and its checksum is computed
//! here (so mutations reach the checks behind the checksum, which libFuzzer would otherwise
//! almost never pass); with bit 1 set, the bytes are read into an FMUstate the instance
//! already holds rather than into a new one. Seeds: fuzz/seeds/deserialize (make_seeds.rs).
//!
//! Checked: the status is fmi2OK or fmi2Error; an fmi2Error is logged and leaves the FMUstate
//! it was read into as it was; a state that is accepted serializes back to exactly the bytes
//! it was read from (the format has one way to write each state, so anything else was not
//! written by the FMU), can be set (unless it is of Model Exchange), and then steps or
//! integrates with finite outputs or refuses with a logged reason.
#![no_main]

use std::ptr;

use fmi_sys::fmi2::*;
use fmu_export::testing::{callbacks, fnv1a_64, Log};
use fmu_export::FmuModel;
use libfuzzer_sys::fuzz_target;
use oscillatable_pack_chassis::exports::*;
use oscillatable_pack_chassis::ExportedModel;

const OK: fmi2Status = fmi2Status_fmi2OK;
const WARNING: fmi2Status = fmi2Status_fmi2Warning;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

struct Instance {
    c: fmi2Component,
    log: Box<Log>,
}

impl Instance {
    fn new(kind: fmi2Type) -> Instance {
        let log = Box::new(Log::default());
        let cb = callbacks(&*log);
        let guid = std::ffi::CString::new(fmu_export::fmi2::description::guid::<ExportedModel>()).unwrap();
        // SAFETY: valid strings and callbacks; the log outlives the instance.
        let c = unsafe { fmi2Instantiate(c"fuzz".as_ptr(), kind, guid.as_ptr(), c"file:///tmp".as_ptr(), &cb, 0, 1) };
        assert!(!c.is_null());
        Instance { c, log }
    }

    fn take_errors(&self) -> usize {
        let mut log = self.log.lock().unwrap_or_else(|p| p.into_inner());
        let n = log.iter().filter(|l| l.status >= ERROR).count();
        log.clear();
        n
    }

    fn serialized(&self, state: fmi2FMUstate) -> Vec<fmi2Byte> {
        let mut size = 0;
        // SAFETY: a live instance and state; a buffer of the size asked for.
        unsafe {
            assert_eq!(fmi2SerializedFMUstateSize(self.c, state, &mut size), OK);
            let mut out = vec![0; size];
            assert_eq!(fmi2SerializeFMUstate(self.c, state, out.as_mut_ptr(), size), OK);
            out
        }
    }

    /// Every Real output and state: finite when the call says fmi2OK.
    fn check_outputs(&self) {
        let vrs: Vec<u32> = ExportedModel::table().variables.iter().map(|v| v.vr).collect();
        for vr in vrs {
            let mut x = f64::NAN;
            // SAFETY: one value reference, one output.
            let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) };
            assert!(s != OK || x.is_finite(), "value reference {vr} = {x} with fmi2OK");
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let mut bytes: Vec<fmi2Byte> = rest.iter().map(|&b| b as fmi2Byte).collect();
    if mode & 1 == 1 {
        let sum = fnv1a_64(rest);
        bytes.extend(sum.to_le_bytes().map(|b| b as fmi2Byte));
    }
    let cs = Instance::new(fmi2Type_fmi2CoSimulation);
    // SAFETY: a live instance; the calls of a master initializing it.
    unsafe {
        assert_eq!(fmi2SetupExperiment(cs.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(cs.c), OK);
        assert_eq!(fmi2ExitInitializationMode(cs.c), OK);
    }
    let mut held: fmi2FMUstate = ptr::null_mut();
    // SAFETY: a writable FMUstate slot.
    assert_eq!(unsafe { fmi2GetFMUstate(cs.c, &mut held) }, OK);
    let before = cs.serialized(held);
    cs.take_errors();
    let mut slot = if mode & 2 == 2 { held } else { ptr::null_mut() };
    // SAFETY: `bytes.len()` bytes and a writable FMUstate slot.
    let s = unsafe { fmi2DeSerializeFMUstate(cs.c, bytes.as_ptr(), bytes.len(), &mut slot) };
    assert!(s == OK || s == ERROR, "fmi2DeSerializeFMUstate returned {s}");
    if s == ERROR {
        assert!(cs.take_errors() > 0, "fmi2Error without a logged reason");
        assert_eq!(cs.serialized(held), before, "a refused state changed the FMUstate it was read into");
        return;
    }
    assert_eq!(cs.serialized(slot), bytes, "an accepted state does not serialize back to its bytes");
    // The phase byte: after magic 8, version 2 and the GUID hash 8. Model Exchange states
    // (Event Mode 6, Continuous-Time Mode 7) are set into a Model Exchange instance.
    let me = matches!(rest.get(18), Some(6 | 7));
    let target = if me { Instance::new(fmi2Type_fmi2ModelExchange) } else { cs };
    let mut state = if me { ptr::null_mut() } else { slot };
    if me {
        // SAFETY: as above, into the Model Exchange instance.
        assert_eq!(unsafe { fmi2DeSerializeFMUstate(target.c, bytes.as_ptr(), bytes.len(), &mut state) }, OK);
    }
    // SAFETY: a live state of this instance.
    let s = unsafe { fmi2SetFMUstate(target.c, state) };
    assert_eq!(s, OK, "an accepted state of its own interface cannot be set: {:?}", target.log.lock().unwrap());
    target.check_outputs();
    let mut t = 0.0;
    // SAFETY: a live instance; the calls a master makes next, each allowed or refused.
    let s = unsafe {
        if fmi2GetRealStatus(target.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) == OK {
            let s = fmi2DoStep(target.c, t, 1e-3, 1);
            assert!([OK, WARNING, DISCARD, ERROR].contains(&s), "fmi2DoStep returned {s}");
            s
        } else {
            let mut dx = [0.0; 10];
            let s = fmi2GetDerivatives(target.c, dx.as_mut_ptr(), dx.len());
            assert!(s != OK || dx.iter().all(|d| d.is_finite()), "derivatives {dx:?} with fmi2OK");
            s
        }
    };
    assert!(s != ERROR || target.take_errors() > 0, "fmi2Error without a logged reason");
    target.check_outputs();
});
