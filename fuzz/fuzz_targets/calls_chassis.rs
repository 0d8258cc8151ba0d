//! Call sequences over the chassis FMU's C ABI with arbitrary arguments (see calls.rs).
#![no_main]

mod args;
mod calls;
mod driver;

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use oscillatable_pack_chassis::exports::FUNCTIONS;
use oscillatable_pack_chassis::ExportedModel;

static FMU: LazyLock<driver::Fmu> =
    LazyLock::new(|| driver::Fmu::describe::<ExportedModel>(&FUNCTIONS, Some("delta"), &[]));

fuzz_target!(|ops: Vec<driver::Op>| {
    driver::Driver::new(&FMU).run(&ops);
});
