//! FMU snapshots (what fmi2GetFMUstate hands out) and their serialized form.
//!
//! Serialized layout, little endian, version 4:
//! magic "FMI2STAT" | version u16 | hash of the GUID u64 | phase u8 | time f64 |
//! start time f64 | has stop time u8 | stop time f64 |
//! count u32 | each settable variable in table order: carrier u8 and value |
//! internal length u32 | the model's internal state |
//! FNV-1a-64 checksum of everything before it.
//! A value is an f64 (Real), an i32 (Integer, Enumeration), a u8 0 or 1 (Boolean) or a u32
//! length and UTF-8 bytes (String).
//!
//! The GUID hash refuses a snapshot of another model or another version of this one; the
//! checksum refuses truncated or corrupted bytes. Neither proves the content sane: a blob
//! with a recomputed checksum can say anything. So the settable variables are given back
//! through the model's `set`, exactly as fmi2SetXXX would give them, and a snapshot of a
//! running or terminated simulation must pass the model's `validate`, as
//! fmi2ExitInitializationMode did before it.
#![forbid(unsafe_code)]

use crate::core::bytes::ByteReader;
use crate::core::error::{FmuError, FmuResult, Severity};
use crate::core::model::FmuModel;
use crate::core::phase::Phase;
use crate::core::table::{check_range, Carrier, Table, Type, Value};
use crate::core::time::time_tolerance;

const MAGIC: &[u8; 8] = b"FMI2STAT";
/// 4: the chassis's internal state carries its integrator's tolerance and its pack actuator's
/// limit flag, locked-pack warning and energies. A model's internal
/// state has no version of its own, so a change of any model's layout is a new format, and
/// the blobs of the earlier one are refused with the version in the reason.
pub const FORMAT_VERSION: u16 = 4;

/// Everything needed to put an instance back where it was.
#[derive(Debug, Clone)]
pub struct Snapshot<M> {
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub model: M,
}

fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

fn carrier_tag(c: Carrier) -> u8 {
    match c {
        Carrier::Real => 0,
        Carrier::Integer => 1,
        Carrier::Boolean => 2,
        Carrier::String => 3,
    }
}

fn write_value(out: &mut Vec<u8>, value: &Value) {
    out.push(carrier_tag(value.carrier()));
    match value {
        Value::Real(x) => out.extend_from_slice(&x.to_le_bytes()),
        Value::Integer(i) => out.extend_from_slice(&i.to_le_bytes()),
        Value::Boolean(b) => out.push(*b as u8),
        Value::String(s) => {
            out.extend_from_slice(&(s.len() as u32).to_le_bytes());
            out.extend_from_slice(s.as_bytes());
        }
    }
}

fn read_value(r: &mut ByteReader, ty: &Type) -> FmuResult<Value> {
    let carrier = ty.carrier();
    if r.u8()? != carrier_tag(carrier) {
        return Err(FmuError::error(format!("the serialized state does not hold a {} here", carrier.name())));
    }
    Ok(match carrier {
        Carrier::Real => Value::Real(r.f64()?),
        Carrier::Integer => Value::Integer(r.i32()?),
        Carrier::Boolean => Value::Boolean(r.flag()?),
        Carrier::String => {
            let n = r.u32()? as usize;
            let text =
                std::str::from_utf8(r.take(n)?).map_err(|_| "the serialized state holds a String that is not UTF-8")?;
            Value::String(text.to_owned())
        }
    })
}

/// The rules fmi2SetupExperiment and fmi2DoStep keep between the times: a stop time not before
/// the start, the start time itself until initialization ends, never past the stop time in a
/// Co-Simulation step (Model Exchange's fmi2SetTime may set any finite time).
fn check_times(phase: Phase, time: f64, start: f64, stop: Option<f64>, stop_field: f64) -> FmuResult {
    let refuse = |why: String| Err(FmuError::error(format!("the serialized state's times are not possible: {why}")));
    match stop {
        None if stop_field.to_bits() != 0 => refuse(format!("a stop time of {stop_field} s that is marked undefined")),
        Some(stop) if stop < start => {
            refuse(format!("stopTime = {stop} s is before startTime = {start} s, which fmi2SetupExperiment refuses"))
        }
        _ if matches!(phase, Phase::Instantiated | Phase::InitializationMode) && time != start => refuse(format!(
            "time = {time} s in {} is not startTime = {start} s (nothing has stepped yet)",
            phase.name()
        )),
        Some(stop)
            if matches!(phase, Phase::StepComplete | Phase::StepFailed) && time > stop + time_tolerance(stop) =>
        {
            refuse(format!("time = {time} s is past stopTime = {stop} s, which fmi2DoStep never passes"))
        }
        _ => Ok(()),
    }
}

fn settable<M: FmuModel>() -> impl Iterator<Item = &'static crate::core::table::Variable<M::Key>> {
    let table: &'static Table<M::Key> = M::table();
    table.variables.iter().filter(|v| v.is_settable())
}

impl<M: FmuModel> Snapshot<M> {
    pub fn new(phase: Phase, time: f64, start_time: f64, stop_time: Option<f64>, model: M) -> Self {
        Snapshot { phase, time, start_time, stop_time, model }
    }

    /// The bytes of this snapshot of the build whose GUID is `guid`.
    pub fn serialize(&self, guid: &str) -> FmuResult<Vec<u8>> {
        let mut out = Vec::with_capacity(512);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&fnv1a_64(guid.as_bytes()).to_le_bytes());
        out.push(self.phase as u8);
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.start_time.to_le_bytes());
        out.push(self.stop_time.is_some() as u8);
        out.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        // `get` needs a mutable model (it may refresh a cache); the snapshot itself stays as it is.
        let mut model = self.model.clone();
        out.extend_from_slice(&(settable::<M>().count() as u32).to_le_bytes());
        for v in settable::<M>() {
            write_value(&mut out, &model.get(v.key).map_err(|e| e.of(v.name))?);
        }
        let mut internal = Vec::new();
        self.model.write_internal_state(&mut internal);
        out.extend_from_slice(&(internal.len() as u32).to_le_bytes());
        out.extend_from_slice(&internal);
        let checksum = fnv1a_64(&out);
        out.extend_from_slice(&checksum.to_le_bytes());
        Ok(out)
    }

    /// The snapshot that `serialize` wrote as `bytes` on the build whose GUID is `guid`.
    pub fn deserialize(bytes: &[u8], guid: &str) -> FmuResult<Self> {
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err("these bytes are not a serialized FMU state of this FMU".into());
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv1a_64(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err("the serialized state is corrupted or truncated (checksum mismatch)".into());
        }
        let mut r = ByteReader::new(&body[MAGIC.len()..]);
        let version = u16::from_le_bytes(r.array()?);
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state format {version} is not supported (this FMU reads {FORMAT_VERSION})"
            )
            .into());
        }
        if u64::from_le_bytes(r.array()?) != fnv1a_64(guid.as_bytes()) {
            return Err("the serialized state comes from another model or another version of this FMU".into());
        }
        let phase = Phase::from_u8(r.u8()?).ok_or("the serialized state has an invalid instance state")?;
        let (time, start_time) = (r.f64()?, r.f64()?);
        let has_stop = r.u8()?;
        let stop = r.f64()?;
        if has_stop > 1 || !time.is_finite() || !start_time.is_finite() || !stop.is_finite() {
            return Err("the serialized state has invalid times".into());
        }
        let stop_time = (has_stop == 1).then_some(stop);
        check_times(phase, time, start_time, stop_time, stop)?;
        let count = r.u32()? as usize;
        if count != settable::<M>().count() {
            return Err(format!("the serialized state holds {count} variables, not {}", settable::<M>().count()).into());
        }
        let mut model = M::new();
        for v in settable::<M>() {
            let value = read_value(&mut r, &v.ty).map_err(|e| e.of(v.name))?;
            check_range(v, &value)?;
            match model.set(v.key, value) {
                // A warning said the value was taken.
                Ok(()) => {}
                Err(e) if e.severity == Severity::Warning => {}
                Err(e) => return Err(FmuError::error(e.of(v.name).after("the serialized state's ").message)),
            }
        }
        let len = r.u32()? as usize;
        let mut internal = ByteReader::new(r.take(len)?);
        model.read_internal_state(&mut internal)?;
        internal.finish("the model part of the serialized state")?;
        r.finish("the serialized state")?;
        // The phases that only a validated parameter set reaches; the error state is not one
        // of them (a failed fmi2ExitInitializationMode leads there).
        let validated = matches!(
            phase,
            Phase::StepComplete | Phase::StepFailed | Phase::EventMode | Phase::ContinuousTimeMode | Phase::Terminated
        );
        if validated {
            model.validate().map_err(|e| e.after("the serialized state's parameters are not physical: "))?;
        }
        let before_start = matches!(phase, Phase::Instantiated | Phase::InitializationMode);
        model
            .check_restored(time, before_start)
            .map_err(|e| e.after("the serialized state is not one a run could leave: "))?;
        Ok(Snapshot::new(phase, time, start_time, stop_time, model))
    }
}
