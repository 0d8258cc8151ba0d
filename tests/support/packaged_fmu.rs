// What the tests of every FMU of the workspace check in a packaged FMU: its files, and that
// its binary exports the 44 functions (75 for the FMI 3.0 binary) of the FMI 2.0 standard's headers (the common ones,
// Co-Simulation's and Model Exchange's, as fmi2Functions.h declares them; written from the
// standard, not from exports.rs).

#[rustfmt::skip]
pub const STANDARD_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
    // Model Exchange
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode", "fmi2CompletedIntegratorStep",
    "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The 75 functions of fmi3Functions.h (FMI 3.0.x): what a 3.0 binary exports, all of them
/// (an importer may look up any), and nothing else.
#[rustfmt::skip]
pub const STANDARD_FUNCTIONS_3: [&str; 75] = [
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution", "fmi3FreeInstance", "fmi3EnterInitializationMode", "fmi3ExitInitializationMode",
    "fmi3EnterEventMode", "fmi3Terminate", "fmi3Reset", "fmi3GetFloat32", "fmi3GetFloat64", "fmi3GetInt8",
    "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16", "fmi3GetInt32", "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64",
    "fmi3GetBoolean", "fmi3GetString", "fmi3GetBinary", "fmi3GetClock", "fmi3SetFloat32", "fmi3SetFloat64",
    "fmi3SetInt8", "fmi3SetUInt8", "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetInt32", "fmi3SetUInt32", "fmi3SetInt64",
    "fmi3SetUInt64", "fmi3SetBoolean", "fmi3SetString", "fmi3SetBinary", "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies", "fmi3GetFMUState", "fmi3SetFMUState",
    "fmi3FreeFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState", "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode", "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction", "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates",
    // Model Exchange
    "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates",
    // Co-Simulation
    "fmi3EnterStepMode", "fmi3GetOutputDerivatives", "fmi3DoStep",
    // Scheduled Execution
    "fmi3ActivateModelPartition",
];

/// Reads the file `name` of the packaged FMU at `fmu`.
pub fn entry(fmu: &std::path::Path, name: &str) -> Vec<u8> {
    let file = std::fs::File::open(fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
    let mut archive = zip::ZipArchive::new(file).expect("the FMU is a zip archive");
    let mut entry = archive.by_name(name).unwrap_or_else(|_| panic!("the FMU has no {name}"));
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
    bytes
}

/// Asserts that the shared library `so` (its bytes) exports exactly the standard's functions,
/// as `nm -D` lists its defined dynamic symbols: no fmi-sys logger, no Rust symbol.
pub fn assert_exports_exactly_the_standard_functions(so: &[u8]) {
    assert_exports_exactly(so, &STANDARD_FUNCTIONS);
}

/// As `assert_exports_exactly_the_standard_functions`, for the FMI 3.0 binary.
pub fn assert_exports_exactly_the_fmi3_functions(so: &[u8]) {
    assert_exports_exactly(so, &STANDARD_FUNCTIONS_3);
}

fn assert_exports_exactly(so: &[u8], functions: &[&str]) {
    let path = std::env::temp_dir().join(format!("fmu-exports-{}-{:p}.so", std::process::id(), so));
    std::fs::write(&path, so).unwrap();
    let out = std::process::Command::new("nm").args(["-D", "--defined-only", "--format=posix"]).arg(&path).output();
    std::fs::remove_file(&path).ok();
    let out = out.expect("nm runs (binutils, installed with gcc)");
    assert!(out.status.success(), "nm failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut exported: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect();
    exported.sort();
    let mut expected: Vec<String> = functions.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(exported, expected);
}

/// The FMI 3.0 files of the FMU `identifier` whose committed description is below
/// `crate_dir` and whose packaged FMU is below `root` (the workspace): the committed
/// description is the one `M` generates, and fmus/fmi3/<identifier>.fmu holds that description
/// and a binary exporting exactly the 75 fmi3 functions.
#[allow(dead_code)] // platform_binaries.rs includes this file too
pub fn assert_fmi3_files_are_current<M: fmu_export::FmuModel>(
    crate_dir: &std::path::Path,
    root: &std::path::Path,
    identifier: &str,
) {
    let generated = fmu_export::fmi3::description::model_description::<M>();
    let committed = crate_dir.join("modelDescription/fmi3/modelDescription.xml");
    assert!(
        std::fs::read_to_string(&committed).unwrap_or_default() == generated,
        "{} is out of date: run `cargo xtask fmu` and commit it",
        committed.display()
    );
    let fmu = root.join(format!("fmus/fmi3/{identifier}.fmu"));
    assert!(fmu.exists(), "{} is missing: run `cargo xtask fmu`", fmu.display());
    assert!(entry(&fmu, "modelDescription.xml") == generated.as_bytes(), "{} is stale", fmu.display());
    assert_exports_exactly_the_fmi3_functions(&entry(&fmu, &format!("binaries/x86_64-linux/{identifier}.so")));
}

/// The tests every FMU of the workspace has for its generated and packaged files, for the
/// crate `$model` (its `model_description()`, `variables::VARIABLES` and `ExportedModel`) whose
/// FMU is fmus/<$identifier>.fmu of the workspace at `$root`, or the file `$env` names.
/// Defines `fmu_entry(name)` for the crate's own further checks.
#[allow(unused_macros)] // platform_binaries.rs includes this file too
macro_rules! packaged_fmu_tests {
    (model: $model:ident, identifier: $identifier:literal, env: $env:literal, root: $root:expr $(,)?) => {
        fn crate_dir() -> &'static std::path::Path {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        }

        fn fmu_entry(name: &str) -> Vec<u8> {
            let path = std::env::var_os($env)
                .map(std::path::PathBuf::from)
                .unwrap_or_else(|| std::path::Path::new($root).join(concat!("fmus/", $identifier, ".fmu")));
            assert!(path.exists(), "{} is missing: run `cargo xtask fmu` first", path.display());
            packaged_fmu::entry(&path, name)
        }

        #[test]
        fn committed_model_description_is_the_generated_one() {
            let path = crate_dir().join("modelDescription/modelDescription.xml");
            let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                committed == $model::model_description(),
                "{} is out of date: run `cargo xtask fmu` and commit it",
                path.display()
            );
        }

        #[test]
        fn fmi3_files_are_current() {
            packaged_fmu::assert_fmi3_files_are_current::<$model::ExportedModel>(
                crate_dir(),
                std::path::Path::new($root),
                $identifier,
            );
        }

        #[test]
        fn packaged_fmu_holds_the_current_description_and_documentation() {
            let description = String::from_utf8(fmu_entry("modelDescription.xml")).unwrap();
            assert!(
                description == $model::model_description(),
                concat!("the packaged ", $identifier, ".fmu is stale: run `cargo xtask fmu`")
            );
            let html = String::from_utf8(fmu_entry("documentation/index.html")).unwrap();
            for v in $model::variables::VARIABLES.iter() {
                assert!(html.contains(&format!("<code>{}</code>", v.name)), "documentation lacks {}", v.name);
            }
        }

        #[test]
        fn packaged_binary_exports_exactly_the_standard_functions() {
            // The fmi-sys logger would be exported too without the link shim of cargo xtask fmu.
            packaged_fmu::assert_exports_exactly_the_standard_functions(&fmu_entry(concat!(
                "binaries/linux64/",
                $identifier,
                ".so"
            )));
        }
    };
}
