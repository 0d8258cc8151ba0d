//! Generates the C header of the exported functions with cbindgen, into OUT_DIR; the
//! committed copy in include/ is compared with it by a test, so it cannot drift. cbindgen
//! does not expand macros, so it reads the body of `fmu_export::export_fmu!` between its
//! `cbindgen:begin` and `cbindgen:end` markers, with the macro's `$crate` and `$model`
//! written out: the same functions every FMU of the workspace exports.
use std::{env, fs, path::PathBuf};

fn main() {
    let crate_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let out_dir = PathBuf::from(env::var("OUT_DIR").expect("set by cargo"));
    let macro_file = crate_dir.join("fmu-export/src/fmi2/exports.rs");
    let text = fs::read_to_string(&macro_file).expect("fmu-export/src/fmi2/exports.rs is readable");
    let (Some(begin), Some(end)) = (text.find("// cbindgen:begin"), text.find("// cbindgen:end")) else {
        panic!("fmu-export/src/fmi2/exports.rs lacks the cbindgen markers");
    };
    let functions = format!(
        "use fmi_sys::fmi2::*;\nuse std::ffi::c_char;\n{}",
        text[begin..end]
            .replace("$crate::", "fmu_export::")
            .replace("$model", "M")
            // The C names of the 2.0 build, which is what the header describes.
            .replace("#[cfg_attr(not(feature = \"fmi3\"), no_mangle)]", "#[no_mangle]")
    );
    let expanded = out_dir.join("exports_expanded.rs");
    fs::write(&expanded, functions).expect("OUT_DIR is writable");
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml is valid");
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(&expanded)
        .generate()
        .expect("cbindgen reads the functions of export_fmu!")
        .write_to_file(out_dir.join("OscillatablePackChassis.h"));
    println!("cargo:rerun-if-changed=fmu-export/src/fmi2/exports.rs");
    println!("cargo:rerun-if-changed=cbindgen.toml");
}
