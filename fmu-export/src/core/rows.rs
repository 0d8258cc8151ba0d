//! The `const fn`s a model's variable table is written with, one argument per column, so
//! that each row of a `static` table reads like a line of the table (and every FMU's rows
//! read alike): `at_least(parameter(100, "m", "kg", None, Q::M, "Mass"), 0.0)`.
#![forbid(unsafe_code)]

use crate::core::table::{Causality, Type, Variability, Variable};

/// A Real without bounds.
// One argument per column of the table.
#[allow(clippy::too_many_arguments)]
pub const fn real<K: Copy>(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
    causality: Causality,
    variability: Variability,
    key: K,
    depends_on: &'static [&'static str],
    description: &'static str,
) -> Variable<K> {
    Variable { vr, name, ty: Type::real(unit, display_unit), causality, variability, description, depends_on, key }
}

/// A fixed Real parameter: set before initialization, constant during the run.
pub const fn parameter<K: Copy>(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
    key: K,
    description: &'static str,
) -> Variable<K> {
    real(vr, name, unit, display_unit, Causality::Parameter, Variability::Fixed, key, &[], description)
}

/// The same row with the type `ty`: a Boolean, an Enumeration, a String.
pub const fn typed<K: Copy>(mut v: Variable<K>, ty: Type) -> Variable<K> {
    v.ty = ty;
    v
}

/// A Real with a lower bound that importers can enforce in their parameter dialogs.
pub const fn at_least<K: Copy>(mut v: Variable<K>, min: f64) -> Variable<K> {
    if let Type::Real { unit, display_unit, max, .. } = v.ty {
        v.ty = Type::Real { unit, display_unit, min: Some(min), max };
    }
    v
}

/// A Real with both bounds.
pub const fn between<K: Copy>(mut v: Variable<K>, min: f64, max: f64) -> Variable<K> {
    if let Type::Real { unit, display_unit, .. } = v.ty {
        v.ty = Type::Real { unit, display_unit, min: Some(min), max: Some(max) };
    }
    v
}
