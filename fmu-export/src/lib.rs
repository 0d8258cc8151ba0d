//! A generic, panic-safe FMI export layer for FMI 2.0 and 3.0, Co-Simulation and Model
//! Exchange. Any model that implements [`FmuModel`] becomes an FMU with one line at the root
//! of its crate:
//!
//! ```ignore
//! fmu_export::export_fmu!(MyModel);
//! ```
//!
//! which defines every C function of the standard (see [`export_fmu!`]); the FMU crate's
//! cargo feature `fmi3` decides which version's set the binary exports.
//!
//! The dependencies run one way, from the top down:
//!
//! ```text
//! files                    the generated files, for packaging (both versions)
//! fmi2/   fmi3/            front ends: the C functions, the call rules, the description
//!   |       |              of their version; fmi3 takes the GUID from fmi2's description
//!   +-> ffi <-+            what both C sides share: panic catch, pointer checks, FMU states
//!        |
//!      core/               version-neutral and safe: model trait, table, instance, phases,
//!                          snapshots, the shared XML, documentation, logger, errors
//! ```
//!
//! `testing` (feature `testing`) sits beside the front ends: the importer side of the
//! boundary tests and the one oracle of the call rules of both versions.
//!
//! Three meanings of "state" have three names here: the instance *phase* (where it is in the
//! state machine), an FMU *snapshot* (what fmi2GetFMUstate and fmi3GetFMUState hand out)
//! and the model's *continuous states* (Model Exchange).
#![deny(unsafe_op_in_unsafe_fn)]

pub mod core;
pub mod ffi;
pub mod files;
pub mod fmi2;
pub mod fmi3;
#[cfg(feature = "testing")]
pub mod testing;

/// The C types of the official FMI 2.0 and 3.0 headers, for the functions `export_fmu!` writes.
pub use fmi_sys;

pub use crate::core::bytes::ByteReader;
pub use crate::core::error::{FmuError, FmuResult, Severity};
pub use crate::core::instance::Instance;
pub use crate::core::model::{DefaultExperiment, FmuModel, Interface, Notice};
pub use crate::core::phase::Phase;
pub use crate::core::table::{
    Carrier, Causality, ContinuousState, Enumeration, Item, Table, Type, Unit, Value, Variability, Variable,
};
pub use crate::core::{documentation, fields};
