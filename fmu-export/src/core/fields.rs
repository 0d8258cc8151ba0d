//! The get and set of a model's Real variables that live in fields of its own (a parameter,
//! an input, a memory), written once for every FMU of the workspace, whatever its key: a
//! model names the field of a key ([`RealFields::real_field`]) and reads and writes it
//! through [`RealFields::get_field`] and [`RealFields::set_field`] ([`get_real`] and
//! [`set_real`] for a field it finds otherwise), so every FMU refuses a wrong type, a
//! non-finite value and an unknown key in the same words.
#![forbid(unsafe_code)]

use std::fmt::Debug;

use crate::core::error::FmuResult;
use crate::core::table::Value;

/// `x` if it is finite; else the refusal, which says that `name` keeps its value.
pub fn finite(name: &str, x: f64) -> FmuResult<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{x} is not a finite number; {name} keeps its value").into())
    }
}

/// The value of `key`'s field, for `FmuModel::get`.
pub fn get_real<K: Debug>(key: K, field: Option<&mut f64>) -> FmuResult<Value> {
    field.map(|x| Value::Real(*x)).ok_or_else(|| format!("{key:?} has no value").into())
}

/// Sets `key`'s field to `value`, for `FmuModel::set`: a finite Real, into a field that exists;
/// refused, the field keeps its value.
pub fn set_real<K: Debug>(key: K, field: Option<&mut f64>, value: Value) -> FmuResult {
    let Value::Real(x) = value else {
        return Err(format!("{key:?} cannot take {value:?}").into());
    };
    let x = finite(&format!("{key:?}"), x)?;
    *field.ok_or_else(|| format!("{key:?} is not settable"))? = x;
    Ok(())
}

/// A model, or one of its parameter sets, whose Real variables of key `K` are fields it
/// stores as they were set.
pub trait RealFields<K: Copy + Debug> {
    /// The field of `key`; None for a key whose value is not such a field.
    fn real_field(&mut self, key: K) -> Option<&mut f64>;

    /// [`get_real`] of `key`'s field.
    fn get_field(&mut self, key: K) -> FmuResult<Value> {
        get_real(key, self.real_field(key))
    }

    /// [`set_real`] into `key`'s field.
    fn set_field(&mut self, key: K, value: Value) -> FmuResult {
        set_real(key, self.real_field(key), value)
    }
}
