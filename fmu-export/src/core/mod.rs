//! The version-neutral core: everything an FMU is whichever FMI version a master speaks.
//! A model implements [`model::FmuModel`] over its [`table::Table`]; an [`instance::Instance`]
//! runs it through the shared phases ([`phase`]), keeps its time ([`time`]), values and FMU
//! snapshots ([`snapshot`], read with [`bytes`]); [`xml`] writes the parts of
//! modelDescription.xml both versions share, [`documentation`] the FMU's page; [`logger`],
//! [`resources`], [`error`] and [`fields`] serve them all; a model writes its table's rows
//! with [`rows`]. Safe Rust only: no module here touches a pointer or knows a version's C
//! types.
#![forbid(unsafe_code)]

pub mod bytes;
pub mod documentation;
pub mod error;
pub mod fields;
pub mod instance;
pub mod logger;
pub mod model;
pub mod phase;
pub mod resources;
pub mod rows;
pub mod snapshot;
pub mod table;
pub mod time;
pub(crate) mod xml;
