//! The reader of serialized FMU states, for the boundary's own part of a snapshot and for a
//! model's internal part: the model trait names it, the snapshot uses it, and neither has to
//! know the other for it.
#![forbid(unsafe_code)]

use crate::core::error::{FmuError, FmuResult};

/// Reads fixed-size fields from bytes, failing on truncation: for the boundary's own part of
/// a snapshot and for the model's internal part.
pub struct ByteReader<'a> {
    bytes: &'a [u8],
}

impl<'a> ByteReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        ByteReader { bytes }
    }

    pub fn take(&mut self, n: usize) -> FmuResult<&'a [u8]> {
        if self.bytes.len() < n {
            return Err("the serialized state is truncated".into());
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    pub(crate) fn array<const N: usize>(&mut self) -> FmuResult<[u8; N]> {
        Ok(self.take(N)?.try_into().expect("take returned N bytes"))
    }

    pub fn u8(&mut self) -> FmuResult<u8> {
        Ok(self.array::<1>()?[0])
    }

    pub fn u32(&mut self) -> FmuResult<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    pub fn i32(&mut self) -> FmuResult<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    pub fn f64(&mut self) -> FmuResult<f64> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    /// A finite f64, for states that are never anything else.
    pub fn finite(&mut self, what: &str) -> FmuResult<f64> {
        let x = self.f64()?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(FmuError::error(format!("the serialized state's {what} is {x}, not a finite number")))
        }
    }

    /// A Boolean stored as one byte, 0 or 1 and nothing else.
    pub fn flag(&mut self) -> FmuResult<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(FmuError::error(format!("the serialized state has {b} where a Boolean (0 or 1) belongs"))),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Fails unless every byte was read.
    pub fn finish(&self, what: &str) -> FmuResult {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(FmuError::error(format!("{what} has {} trailing bytes", self.bytes.len())))
        }
    }
}
