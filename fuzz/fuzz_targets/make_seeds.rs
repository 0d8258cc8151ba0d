//! Writes the seeds of the `deserialize` target: genuine serialized states of the chassis in
//! both modes and in every phase a master can take one in (before initialization, running,
//! after a discarded step, terminated, in the error state, and Model Exchange's Event and
//! Continuous-Time Modes), each once as it is (mode byte 0) and once as a body whose checksum
//! the target recomputes (mode byte 1).
//!     cargo +nightly run --release --bin make_seeds -- seeds/deserialize
use std::ptr;

use fmi_sys::fmi2::*;
use fmu_export::testing::{callbacks, Log};
use oscillatable_pack_chassis::exports::*;
use oscillatable_pack_chassis::variables::VARIABLES;
use oscillatable_pack_chassis::ExportedModel;

const OK: fmi2Status = fmi2Status_fmi2OK;

fn vr(name: &str) -> u32 {
    VARIABLES.iter().find(|v| v.name == name).expect(name).vr
}

/// Serialized states along one life cycle of an instance of `kind` in `dynamics` (1 linear,
/// 2 nonlinear).
fn life_cycle(kind: fmi2Type, dynamics: i32) -> Vec<(String, Vec<u8>)> {
    let log = Box::new(Log::default());
    let cb = callbacks(&*log);
    let guid = std::ffi::CString::new(fmu_export::fmi2::description::guid::<ExportedModel>()).unwrap();
    let mut out = Vec::new();
    // SAFETY: the calls of a master, with valid arguments.
    unsafe {
        let c = fmi2Instantiate(c"seeds".as_ptr(), kind, guid.as_ptr(), c"file:///tmp".as_ptr(), &cb, 0, 1);
        let mut take = |what: &str| {
            let mut s: fmi2FMUstate = ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
            let mut size = 0;
            assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), OK);
            let mut bytes = vec![0 as fmi2Byte; size];
            assert_eq!(fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size), OK);
            assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
            out.push((what.to_owned(), bytes.into_iter().map(|b| b as u8).collect()));
        };
        assert_eq!(fmi2SetupExperiment(c, 1, 1e-6, 0.0, 1, 10.0), OK);
        assert_eq!(fmi2SetInteger(c, &vr("dynamics"), 1, &dynamics), OK);
        assert_eq!(fmi2SetReal(c, &vr("x0"), 1, &12.5), OK);
        take("instantiated");
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        take("initialization");
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let delta = 3f64.to_radians();
        assert_eq!(fmi2SetReal(c, &vr("delta"), 1, &delta), OK);
        if kind == fmi2Type_fmi2CoSimulation {
            for k in 0..500 {
                assert!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1) <= 1);
            }
            take("running");
            assert_eq!(fmi2Terminate(c), OK);
            take("terminated");
        } else {
            take("event");
            let mut info = std::mem::zeroed::<fmi2EventInfo>();
            assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
            assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
            let x = [0.01, 0.02, 0.003, 0.004, 0.001, 0.002, 0.5, 12.6, 0.1, 0.02];
            assert_eq!(fmi2SetTime(c, 0.1), OK);
            assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), x.len()), OK);
            take("continuous");
        }
        // The error state: a step from the wrong time.
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        fmi2DoStep(c, 5.0, 1e-3, 1);
        fmi2SetTime(c, f64::NAN);
        take("error");
        fmi2FreeInstance(c);
    }
    out
}

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "seeds/deserialize".to_owned());
    std::fs::create_dir_all(&dir).unwrap();
    for (kind, interface) in [(fmi2Type_fmi2CoSimulation, "cs"), (fmi2Type_fmi2ModelExchange, "me")] {
        for (dynamics, mode) in [(1, "linear"), (2, "nonlinear")] {
            for (phase, bytes) in life_cycle(kind, dynamics) {
                let name = format!("{dir}/{interface}-{mode}-{phase}");
                let mut raw = vec![0u8];
                raw.extend(&bytes);
                std::fs::write(format!("{name}.raw"), raw).unwrap();
                let mut body = vec![1u8];
                body.extend(&bytes[..bytes.len() - 8]);
                std::fs::write(format!("{name}.body"), body).unwrap();
            }
        }
    }
}
