//! The committed model description cannot drift from the code, and the packaged FMU holds
//! what the build produced and exports exactly the standard's functions.

use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn committed_model_description_is_the_generated_one() {
    let path = crate_dir().join("modelDescription/modelDescription.xml");
    let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == steering_generator::model_description(),
        "steering-generator/modelDescription/modelDescription.xml is out of date: regenerate it with \
         `cargo run -q --release -p steering-generator --bin steering-fmu-files -- model-description \
         > steering-generator/modelDescription/modelDescription.xml` and commit it"
    );
}

/// The standard's function names (the Model Exchange ones too: every FMU of the workspace
/// exports the same 44).
#[path = "../../tests/support/fmi2_functions.rs"]
mod fmi2_functions;
use fmi2_functions::STANDARD_FUNCTIONS;

/// $STEERING_FMU_PATH, else fmus/SteeringGenerator.fmu of the repository.
fn fmu_path() -> PathBuf {
    let path = std::env::var_os("STEERING_FMU_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate_dir().parent().expect("a workspace member").join("fmus/SteeringGenerator.fmu"));
    assert!(path.exists(), "{} is missing: build fmus/SteeringGenerator.fmu first (see ssp/README.md)", path.display());
    path
}

/// Reads one file of the packaged FMU.
fn fmu_entry(name: &str) -> Vec<u8> {
    let file = std::fs::File::open(fmu_path()).unwrap();
    let mut archive = zip::ZipArchive::new(file).expect("the FMU is a zip archive");
    let mut entry = archive.by_name(name).unwrap_or_else(|_| panic!("the FMU has no {name}"));
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
    bytes
}

#[test]
fn packaged_fmu_holds_the_current_description() {
    let description = String::from_utf8(fmu_entry("modelDescription.xml")).unwrap();
    assert!(description == steering_generator::model_description(), "the packaged SteeringGenerator.fmu is stale");
    let html = String::from_utf8(fmu_entry("documentation/index.html")).unwrap();
    for v in steering_generator::variables::VARIABLES.iter() {
        assert!(html.contains(&format!("<td>{}</td>", v.name)), "documentation lacks {}", v.name);
    }
}

#[test]
fn packaged_binary_exports_exactly_the_standard_functions() {
    // fmi-sys's C logger would be exported too without build.rs's --exclude-libs.
    let so = std::env::temp_dir().join(format!("steering-exports-{}.so", std::process::id()));
    std::fs::write(&so, fmu_entry("binaries/linux64/SteeringGenerator.so")).unwrap();
    let out = Command::new("nm").args(["-D", "--defined-only", "--format=posix"]).arg(&so).output().expect("nm runs");
    std::fs::remove_file(&so).ok();
    assert!(out.status.success(), "nm failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut exported: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect();
    exported.sort();
    let mut expected: Vec<String> = STANDARD_FUNCTIONS.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(exported, expected);
}
