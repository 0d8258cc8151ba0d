//! Call sequences over the steering generator FMU's C ABI with arbitrary arguments (see calls.rs).
#![no_main]

mod args;
mod calls;
mod driver;

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use steering_generator::exports::FUNCTIONS;
use steering_generator::ExportedModel;

static FMU: LazyLock<driver::Fmu> = LazyLock::new(|| driver::Fmu::describe::<ExportedModel>(&FUNCTIONS, None, &[]));

fuzz_target!(|ops: Vec<driver::Op>| {
    driver::Driver::new(&FMU).run(&ops);
});
