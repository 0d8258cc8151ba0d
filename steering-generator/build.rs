//! Link arguments of the FMU binary.

fn main() {
    // fmi-sys links a small C logger (callback_log) that would otherwise be exported from the
    // FMU next to the fmi2 functions: keep every symbol from static archives local.
    println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
    println!("cargo:rerun-if-changed=build.rs");
}
