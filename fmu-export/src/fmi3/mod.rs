//! The FMI 3.0 front end over the core: `phase` (the 3.0 call rules over the shared phases),
//! `guard` (the 3.0 C side: its logger, instantiate functions, status and value types, the
//! array lengths every 3.0 call carries), `functions` (the 3.0 function table),
//! `description` (modelDescription.xml 3.0) and the `export_fmu3!` macro that `export_fmu!`
//! calls. What makes it 3.0 is only the C API and the XML; the model, its numbers and its
//! checks are the core's.

pub mod description;
mod exports;
pub mod functions;
pub mod guard;
pub mod phase;
