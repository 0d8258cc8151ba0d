//! FMU states (fmi2GetFMUstate and friends) and their serialized form.
//!
//! Serialized layout, little endian, version 1:
//! magic "FMI2STAT" | version u16 | hash of the GUID u64 | phase u8 | time f64 |
//! start time f64 | has stop time u8 | stop time f64 | model length u32 | model bytes |
//! FNV-1a-64 checksum of everything before it.
//! The GUID hash refuses a state of another model or another version of this one; the
//! checksum refuses truncated or corrupted bytes before any of them is trusted.

use crate::instance::Phase;
use crate::FmuModel;

const MAGIC: &[u8; 8] = b"FMI2STAT";
pub const FORMAT_VERSION: u16 = 1;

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

/// Reads fixed-size fields from a byte slice, failing on truncation.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("the serialized state is truncated".into());
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self.take(N)?.try_into().expect("take returned N bytes"))
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array()?))
    }
}

impl<M: FmuModel> Snapshot<M> {
    pub fn new(phase: Phase, time: f64, start_time: f64, stop_time: Option<f64>, model: M) -> Self {
        Snapshot { phase, time, start_time, stop_time, model }
    }



    pub fn serialize(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(256);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&fnv1a_64(M::guid().as_bytes()).to_le_bytes());
        out.push(self.phase as u8);
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.start_time.to_le_bytes());
        out.push(self.stop_time.is_some() as u8);
        out.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        let mut model = Vec::new();
        self.model.serialize(&mut model);
        out.extend_from_slice(&(model.len() as u32).to_le_bytes());
        out.extend_from_slice(&model);
        let checksum = fnv1a_64(&out);
        out.extend_from_slice(&checksum.to_le_bytes());
        out
    }

    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err("these bytes are not a serialized FMU state of this FMU".into());
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv1a_64(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err("the serialized state is corrupted or truncated (checksum mismatch)".into());
        }
        let mut r = Reader { bytes: &body[MAGIC.len()..] };
        let version = u16::from_le_bytes(r.array()?);
        if version != FORMAT_VERSION {
            return Err(format!("serialized state format {version} is not supported (this FMU reads {FORMAT_VERSION})"));
        }
        if u64::from_le_bytes(r.array()?) != fnv1a_64(M::guid().as_bytes()) {
            return Err("the serialized state comes from another model or another version of this FMU".into());
        }
        let phase = Phase::from_u8(r.u8()?).ok_or("the serialized state has an invalid instance state")?;
        let (time, start_time) = (r.f64()?, r.f64()?);
        let has_stop = r.u8()?;
        let stop = r.f64()?;
        if has_stop > 1 || !time.is_finite() || !start_time.is_finite() || !stop.is_finite() {
            return Err("the serialized state has invalid times".into());
        }
        let len = u32::from_le_bytes(r.array()?) as usize;
        let model = M::deserialize(r.take(len)?)?;
        if !r.bytes.is_empty() {
            return Err("the serialized state has trailing bytes".into());
        }
        Ok(Snapshot::new(phase, time, start_time, (has_stop == 1).then_some(stop), model))
    }
}
