//! The get and set of a model's Real variables that live in fields of its own (a parameter,
//! a memory): one refusal text for every FMU of the workspace. A model maps a key to its
//! field (`fn field(&mut self, key) -> Option<&mut f64>`) and hands the result here.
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

/// Sets `key`'s field to `value`, for `FmuModel::set`: a finite Real, into a field that exists.
pub fn set_real<K: Debug>(key: K, field: Option<&mut f64>, value: Value) -> FmuResult {
    let Value::Real(x) = value else {
        return Err(format!("{key:?} cannot take {value:?}").into());
    };
    let x = finite(&format!("{key:?}"), x)?;
    *field.ok_or_else(|| format!("{key:?} is not settable"))? = x;
    Ok(())
}
