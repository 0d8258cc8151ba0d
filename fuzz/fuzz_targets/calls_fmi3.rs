//! Call sequences over the chassis FMU's FMI 3.0 C ABI with arbitrary arguments, both
//! interfaces (see calls.rs and driver3.rs).
#![no_main]

mod args;
mod calls;
mod driver3;

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use oscillatable_pack_chassis::exports3::FUNCTIONS3;
use oscillatable_pack_chassis::ExportedModel;

static FMU: LazyLock<driver3::Fmu> = LazyLock::new(|| driver3::fmu::<ExportedModel>(&FUNCTIONS3, Some("delta")));

fuzz_target!(|ops: Vec<driver3::Op>| {
    driver3::Driver::new(&FMU).run(&ops);
});
