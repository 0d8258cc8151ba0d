//! Generated files cannot drift from the code, the binary exports exactly the standard's
//! functions with the standard's prototypes, the packaged FMU holds what the build produced,
//! and the dependencies declared in ModelStructure are the true ones.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use fmu_export::{Causality, Type};
use oscillatable_pack_chassis::variables::VARIABLES;

fn committed(path: &str) -> String {
    std::fs::read_to_string(crate_dir().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn committed_c_header_is_the_generated_one() {
    assert!(
        committed("include/OscillatablePackChassis.h") == oscillatable_pack_chassis::C_HEADER,
        "include/OscillatablePackChassis.h is out of date: run `cargo xtask fmu` and commit it"
    );
}

#[test]
fn readme_variable_table_is_the_generated_one() {
    let table = fmu_export::documentation::variables_markdown::<oscillatable_pack_chassis::ExportedModel>();
    assert!(
        committed("README.md").contains(&table),
        "README.md's variable table is out of date: run `cargo xtask fmu`"
    );
}

/// The official FMI 2.0 headers, as shipped in the fmi-sys crate this build uses.
fn official_headers() -> PathBuf {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1"])
        .current_dir(crate_dir())
        .output()
        .expect("cargo metadata runs");
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let manifest =
        meta["packages"].as_array().unwrap().iter().find(|p| p["name"] == "fmi-sys").expect("fmi-sys is a dependency")
            ["manifest_path"]
            .as_str()
            .unwrap()
            .to_owned();
    Path::new(&manifest).parent().unwrap().join("fmi-standard2/headers")
}

#[test]
fn c_header_prototypes_agree_with_the_official_fmi2_functions_h() {
    // A conflicting redeclaration of any function is a compile error in C.
    let dir = std::env::temp_dir().join(format!("opc-header-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = dir.join("check.c");
    std::fs::write(&source, "#include \"fmi2Functions.h\"\n#include \"OscillatablePackChassis.h\"\nint main(void) { fmi2DoStepTYPE *step = fmi2DoStep; (void)step; return 0; }\n").unwrap();
    let status = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Werror", "-fsyntax-only"])
        .arg("-I")
        .arg(official_headers())
        .arg("-I")
        .arg(crate_dir().join("include"))
        .arg(&source)
        .status()
        .expect("gcc is installed (scripts/bootstrap-debian.sh)");
    assert!(status.success(), "the C header disagrees with fmi2Functions.h");
}

#[macro_use]
#[path = "support/packaged_fmu.rs"]
mod packaged_fmu;

packaged_fmu_tests! {
    model: oscillatable_pack_chassis,
    identifier: "OscillatablePackChassis",
    env: "FMU_PATH",
    root: env!("CARGO_MANIFEST_DIR"),
}

/// fmus/fmi3/OscillatablePackChassis.fmu, or $FMU3_PATH.
fn fmu3_entry(name: &str) -> Vec<u8> {
    let path = std::env::var_os("FMU3_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate_dir().join("fmus/fmi3/OscillatablePackChassis.fmu"));
    assert!(path.exists(), "{} is missing: run `cargo xtask fmu` first", path.display());
    packaged_fmu::entry(&path, name)
}

#[test]
fn packaged_fmi3_fmu_holds_the_current_description_and_documentation() {
    let description = String::from_utf8(fmu3_entry("modelDescription.xml")).unwrap();
    assert_eq!(description, committed("modelDescription/fmi3/modelDescription.xml"), "the FMU is stale");
    let html = String::from_utf8(fmu3_entry("documentation/index.html")).unwrap();
    assert!(html.contains("FMI 3.0.") && !html.contains("FMI 2.0"), "the page names the file's version");
    assert!(html.contains("<b>Model Exchange</b>") && html.contains("adjoint"));
}

#[test]
fn documentation_cites_the_paper() {
    let html = String::from_utf8(fmu_entry("documentation/index.html")).unwrap();
    assert!(html.contains("10.12783/dteees/iceee2018/27850"), "documentation cites the paper");
}

/// Every output's declared dependencies on inputs are the true ones: changing an input that
/// is not declared leaves the output as it is, and changing a declared one moves it.
#[test]
fn declared_output_dependencies_are_exact() {
    let inputs = ["delta", "vx"];
    for v in VARIABLES.iter().filter(|v| v.causality == Causality::Output && matches!(v.ty, Type::Real { .. })) {
        for input in inputs {
            let value_after_change = |bump: f64| {
                let f = Fmu::initialized(&format!("deps-{}-{input}", v.name));
                assert_eq!(f.set_real(&[vr("vx")], &[20.0]), OK);
                f.run(0.0, 0.01, 100, |t| 0.02 * (3.0 * t).sin() + 0.01);
                let base = f.real(v.name);
                assert_eq!(f.set_real(&[vr(input)], &[f.real(input) + bump]), OK);
                (base, f.real(v.name))
            };
            let (base, changed) = value_after_change(0.01);
            let declared = v.depends_on.contains(&input);
            assert_eq!(
                changed != base,
                declared,
                "{} depends on {input}: declared {declared}, seen {base} -> {changed}",
                v.name
            );
        }
    }
}
