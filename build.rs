//! Generates the C header of the exported functions with cbindgen, into OUT_DIR. The
//! committed copy in include/ is compared with it by a test, so it cannot drift. Also builds
//! the C logger shim of the tests.
use std::{env, path::PathBuf};

fn main() {
    let crate_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let exports = crate_dir.join("fmi2-export/src/exports.rs");
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml is valid");
    let out = PathBuf::from(env::var("OUT_DIR").expect("set by cargo")).join("OscillatablePackChassis.h");
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(&exports)
        .generate()
        .expect("cbindgen reads fmi2-export/src/exports.rs")
        .write_to_file(&out);
    // fmi-sys defines a #[no_mangle] logger (callback_log) that would otherwise be exported
    // from the FMU next to the fmi2 functions: keep every symbol of static archives local.
    // (zig cc refuses this flag; the glibc 2.17 build does its work in xtask's link shim.)
    println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
    // The tests' C logger shim: built here, linked only by the tests that name it.
    cc::Build::new().file(crate_dir.join("tests/support/capture_logger.c")).cargo_metadata(false).compile("fmu_test_logger");
    println!("cargo:rustc-link-search=native={}", env::var("OUT_DIR").expect("set by cargo"));
    println!("cargo:rerun-if-changed=tests/support/capture_logger.c");
    println!("cargo:rerun-if-changed=fmi2-export/src/exports.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
}
