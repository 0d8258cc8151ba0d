//! With the `testing` feature, compiles the C logger shim of the test harness: the FMI logger
//! is a variadic C function, which stable Rust cannot define. Production builds compile
//! nothing here.

fn main() {
    println!("cargo:rerun-if-changed=src/testing/capture_logger.c");
    if std::env::var_os("CARGO_FEATURE_TESTING").is_some() {
        cc::Build::new().file("src/testing/capture_logger.c").compile("fmu_test_logger");
    }
}
