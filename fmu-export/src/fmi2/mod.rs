//! The FMI 2.0 front end over the core: `phase` (the 2.0 call rules over the shared phases),
//! `guard` (the 2.0 C side: its logger, fmi2Instantiate, status and value types),
//! `functions` (the 2.0 function table), `description` (modelDescription.xml 2.0 and the
//! GUID) and the `export_fmu2!` macro that `export_fmu!` calls.

pub mod description;
mod exports;
pub mod functions;
pub mod guard;
pub mod phase;
