//! Forged serialized FMU states: genuine bytes with one field changed and the checksum
//! recomputed, so that the checks behind the checksum are what refuses them. The layout is
//! read from the format that `snapshot.rs` documents (format 3), not from its code:
//!
//! magic "FMI2STAT" 8 | version u16 | GUID hash u64 | phase u8 | time f64 | start time f64 |
//! has stop time u8 | stop time f64 | count u32 | per settable variable a carrier tag u8 and
//! its value | internal length u32 | the model's part | FNV-1a-64 of everything before.
//!
//! A refused state must leave the instance as it was: `assert_refused` checks the FMUstate it
//! was read into, every settable value and output, and that the instance goes on from there.

// FMUstate pointers go to the FMU, which looks them up among its live states and never reads
// one it did not hand out: passing any pointer is safe.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use std::ptr;

use fmi_sys::fmi2::*;

use super::boundary::{Fmu, Subject, ERROR, OK};
use super::fnv1a_64;
use crate::core::table::Value;

/// `body` (a state without its checksum, or with a stale one cut off) with a new checksum.
pub fn reseal(mut body: Vec<u8>) -> Vec<u8> {
    let sum = fnv1a_64(&body);
    body.extend_from_slice(&sum.to_le_bytes());
    body
}

/// The serialized state `bytes` with `with` written at `at` and the checksum recomputed.
pub fn forge(bytes: &[u8], at: usize, with: &[u8]) -> Vec<u8> {
    let mut body = bytes[..bytes.len() - 8].to_vec();
    body[at..at + with.len()].copy_from_slice(with);
    reseal(body)
}

/// Where each field of one serialized state sits.
#[derive(Debug, Clone)]
pub struct Layout {
    pub phase: usize,
    pub time: usize,
    pub start_time: usize,
    pub has_stop: usize,
    pub stop_time: usize,
    pub count: usize,
    /// Per settable variable, in table order: its name, the offset of its carrier tag (the
    /// value follows it) and its start value (which says its carrier).
    pub values: Vec<(&'static str, usize, Value)>,
    pub internal_length: usize,
    /// The first byte of the model's part.
    pub internal: usize,
    /// The first byte of the checksum.
    pub checksum: usize,
}

impl Layout {
    pub fn of(s: &Subject, bytes: &[u8]) -> Layout {
        let mut at = 8 + 2 + 8;
        let mut next = |n: usize| {
            at += n;
            at - n
        };
        let (phase, time, start_time, has_stop, stop_time, count) =
            (next(1), next(8), next(8), next(1), next(8), next(4));
        let mut values = Vec::new();
        let mut at = count + 4;
        for v in &s.settable {
            values.push((v.name, at, v.start.clone()));
            at += 1 + match v.start {
                Value::Real(_) => 8,
                Value::Integer(_) => 4,
                Value::Boolean(_) => 1,
                Value::String(_) => 4 + u32::from_le_bytes(bytes[at + 1..at + 5].try_into().unwrap()) as usize,
            };
        }
        let internal_length = at;
        let internal = at + 4;
        let checksum = internal + u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(checksum + 8, bytes.len(), "{}: the layout does not add up to the serialized state", s.name);
        Layout { phase, time, start_time, has_stop, stop_time, count, values, internal_length, internal, checksum }
    }

    /// The offset of `name`'s value (after its tag).
    pub fn value(&self, name: &str) -> usize {
        self.values.iter().find(|v| v.0 == name).unwrap_or_else(|| panic!("{name} is not settable")).1 + 1
    }
}

impl Fmu<'_> {
    pub fn clear_log(&self) {
        self.log.lock().unwrap_or_else(|p| p.into_inner()).clear();
    }

    /// fmi2GetFMUstate into a new FMUstate.
    pub fn get_state(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = ptr::null_mut();
        // SAFETY: a live instance and a writable FMUstate slot.
        let status = unsafe { (self.s.f.get_fmu_state.expect("get_fmu_state"))(self.c, &mut state) };
        assert_eq!(status, OK, "{}: fmi2GetFMUstate: {:?}", self.s.name, self.errors());
        state
    }

    /// The serialized bytes of `state`.
    pub fn serialized(&self, state: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: a live instance and state, a writable size, then a buffer of that size.
        let bytes = unsafe {
            assert_eq!((self.s.f.serialized_fmu_state_size.expect("size"))(self.c, state, &mut size), OK);
            let mut bytes = vec![0 as fmi2Byte; size];
            assert_eq!((self.s.f.serialize_fmu_state.expect("serialize"))(self.c, state, bytes.as_mut_ptr(), size), OK);
            bytes
        };
        bytes.into_iter().map(|b| b as u8).collect()
    }

    /// fmi2DeSerializeFMUstate of `bytes` into `*state` (a new FMUstate if it is NULL).
    pub fn deserialize(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
        let bytes: Vec<fmi2Byte> = bytes.iter().map(|&b| b as fmi2Byte).collect();
        // SAFETY: `size` bytes and a writable FMUstate slot.
        unsafe { (self.s.f.deserialize_fmu_state.expect("deserialize"))(self.c, bytes.as_ptr(), bytes.len(), state) }
    }

    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live instance; the FMU looks the state up before using it.
        unsafe { (self.s.f.set_fmu_state.expect("set_fmu_state"))(self.c, state) }
    }

    /// What a master can read: every settable value and every Real output, with its status.
    fn readings(&self) -> Vec<(fmi2Status, String)> {
        let settable = self.s.settable.iter().map(|v| {
            let (s, value) = self.get(v.vr, &v.start);
            (s, format!("{value:?}"))
        });
        let outputs = self.s.outputs.iter().map(|&vr| {
            let (s, y) = self.get_reals(&[vr]);
            (s, format!("{:x}", y[0].to_bits()))
        });
        settable.chain(outputs).collect()
    }
}

/// `forged` read into `held`, an FMUstate of `f`, must be refused with fmi2Error and a logged
/// reason that contains `reason`; `held`, every value the master can read and what the
/// instance does next must be as before.
pub fn assert_refused(f: &Fmu, held: fmi2FMUstate, forged: &[u8], reason: &str) {
    let (before, readings) = (f.serialized(held), f.readings());
    f.clear_log();
    let mut slot = held;
    assert_eq!(f.deserialize(forged, &mut slot), ERROR, "{}: a state with {reason} must be refused", f.s.name);
    let errors = f.errors();
    assert!(
        errors.iter().any(|e| e.contains("fmi2DeSerializeFMUstate") && e.contains(reason)),
        "{}: the refusal must say \"{reason}\", it logged {errors:?}",
        f.s.name
    );
    assert_eq!(slot, held, "{}: the FMUstate pointer is kept", f.s.name);
    assert_eq!(f.serialized(held), before, "{}: the FMUstate read into is kept ({reason})", f.s.name);
    // fmi2Error puts the instance in the error state, where everything stays readable.
    assert_eq!(f.readings(), readings, "{}: the instance keeps its values ({reason})", f.s.name);
    assert_eq!(f.set_state(held), OK, "{}: the instance goes on from its FMUstate: {:?}", f.s.name, f.errors());
    f.clear_log();
}

/// `bytes` read into a new FMUstate must be accepted: the control that shows a forgery is
/// refused for its field, not for the way it was made.
pub fn assert_accepted(f: &Fmu, bytes: &[u8], what: &str) {
    let mut slot: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.deserialize(bytes, &mut slot), OK, "{}: {what} must be accepted: {:?}", f.s.name, f.errors());
    assert_eq!(f.serialized(slot), bytes, "{}: {what} reads back as it was written", f.s.name);
    // SAFETY: a live FMUstate of this instance, freed once.
    assert_eq!(unsafe { (f.s.f.free_fmu_state.expect("free"))(f.c, &mut slot) }, OK);
}

/// Every field the boundary itself stores, forged one at a time in a genuine state of a
/// running simulation (with a stop time) and of one not yet initialized: each is refused with
/// its reason, and the instance keeps its state.
pub fn forged_boundary_fields_are_refused(s: &Subject) {
    let f = Fmu::cs(s, "forged");
    // SAFETY: a live instance in the Instantiated phase.
    assert_eq!(unsafe { (s.f.setup_experiment.expect("setup"))(f.c, 0, 0.0, 0.5, 1, 2.0) }, OK);
    let before_start = f.get_state();
    let early = f.serialized(before_start);
    assert_eq!(f.enter_init(), OK);
    for v in &s.settable {
        assert_eq!(f.set(v.vr, &v.start), OK, "{}: {} {:?}", s.name, v.name, f.errors());
    }
    assert_eq!(f.exit_init(), OK, "{:?}", f.errors());
    f.run(0.5, 1e-3, 10);
    let held = f.get_state();
    let running = f.serialized(held);
    let (l, e) = (Layout::of(s, &running), Layout::of(s, &early));
    let time = f64::from_le_bytes(running[l.time..l.time + 8].try_into().unwrap());
    assert!((time - 0.51).abs() < 1e-12, "{}: the running state is at t = {time}", s.name);

    let f64s = |x: f64| x.to_le_bytes().to_vec();
    let mut cases: Vec<(Vec<u8>, String)> = vec![
        (forge(&running, l.phase, &[5]), "invalid instance state".into()),
        (forge(&running, l.phase, &[9]), "invalid instance state".into()),
        (forge(&running, l.time, &f64s(f64::NAN)), "invalid times".into()),
        (forge(&running, l.time, &f64s(2.5)), "past stopTime".into()),
        (forge(&running, l.start_time, &f64s(f64::INFINITY)), "invalid times".into()),
        (forge(&running, l.has_stop, &[2]), "invalid times".into()),
        (forge(&running, l.stop_time, &f64s(f64::NAN)), "invalid times".into()),
        (forge(&running, l.stop_time, &f64s(0.25)), "is before startTime".into()),
        (forge(&running, l.has_stop, &[0]), "marked undefined".into()),
        (forge(&early, e.time, &f64s(0.75)), "is not startTime".into()),
        (forge(&running, l.count, &(s.settable.len() as u32 + 1).to_le_bytes()), "variables".into()),
        (forge(&running, l.internal_length, &((l.checksum - l.internal) as u32 - 1).to_le_bytes()), "truncated".into()),
    ];
    // One byte more inside the model's part than it writes.
    let mut longer = running[..l.checksum].to_vec();
    longer[l.internal_length..l.internal].copy_from_slice(&((l.checksum - l.internal) as u32 + 1).to_le_bytes());
    longer.push(0);
    cases.push((reseal(longer), "trailing bytes".into()));
    for (name, at, start) in &l.values {
        cases.push((forge(&running, *at, &[7]), format!("{name}: the serialized state does not hold")));
        match start {
            Value::Real(_) => {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    cases.push((forge(&running, at + 1, &f64s(bad)), name.to_string()));
                }
            }
            Value::Boolean(_) => cases.push((forge(&running, at + 1, &[2]), "where a Boolean".into())),
            _ => {}
        }
    }
    for (forged, reason) in &cases {
        assert_refused(&f, held, forged, reason);
    }
    assert_accepted(&f, &reseal(running[..l.checksum].to_vec()), "the genuine running state, resealed");
    assert_accepted(&f, &early, "the genuine state before initialization");
}
