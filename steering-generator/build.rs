//! Link arguments of the FMU binary.

fn main() {
    // fmi-sys defines a #[no_mangle] logger (callback_log) that would otherwise be exported
    // from the FMU next to the fmi2 functions: keep every symbol of static archives local.
    // (zig cc refuses this flag; the glibc 2.17 build does its work in xtask's link shim.)
    println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
    println!("cargo:rerun-if-changed=build.rs");
}
