// What the tests of every FMU of the workspace check in its generated and packaged files
// (`generated_files_tests!`): the committed files are the generated ones, the packaged FMUs
// hold them, and each binary exports the functions of its version's standard headers: the 44
// of fmi2Functions.h (the common ones, Co-Simulation's and Model Exchange's) and the 75 of
// fmi3Functions.h, written from the standard, not from exports.rs.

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

/// The packaged FMU `default` (a path below the workspace `root`), or the file the
/// environment variable `env` names; it must exist.
pub fn packaged(env: &str, root: &str, default: &str) -> std::path::PathBuf {
    let path =
        std::env::var_os(env).map(std::path::PathBuf::from).unwrap_or_else(|| std::path::Path::new(root).join(default));
    assert!(path.exists(), "{} is missing: run `cargo xtask fmu` first", path.display());
    path
}

/// Asserts that the committed file `path` below `crate_dir` is `generated`, as `cargo xtask
/// fmu` writes it.
pub fn assert_committed_is_generated(crate_dir: &std::path::Path, path: &str, generated: &str) {
    let path = crate_dir.join(path);
    let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(committed == generated, "{} is out of date: run `cargo xtask fmu` and commit it", path.display());
}

/// Asserts that the variable table of the README at `readme`, between the line `begin` and
/// the end marker, is the one `M` generates; `refresh` says how to bring it up to date.
#[allow(dead_code)] // an FMU crate without a README table has no use for it
pub fn assert_readme_table_is_generated<M: fmu_export::FmuModel>(readme: &std::path::Path, begin: &str, refresh: &str) {
    let text = std::fs::read_to_string(readme).unwrap_or_else(|e| panic!("{}: {e}", readme.display()));
    let begin = format!("{begin}\n");
    let (start, end) =
        (text.find(&begin).expect("begin marker"), text.find("<!-- variables:end -->").expect("end marker"));
    assert!(
        text[start + begin.len()..end] == fmu_export::documentation::variables_markdown::<M>(),
        "{}'s variable table is out of date: {refresh}",
        readme.display()
    );
}

/// The tests every FMU crate of the workspace has for its generated and packaged files, for
/// the crate `$model` (its `model_description()`, `variables::VARIABLES` and `ExportedModel`):
/// the committed model descriptions of both FMI versions are the generated ones, and so are
/// those in its FMUs, fmus/<$identifier>.fmu and fmus/fmi3/<$identifier>.fmu of the workspace
/// at `$root` (or the files `$env` and `$env3` name), whose pages document every variable and
/// whose binaries export exactly the standard's functions; with `readme`, the crate's README's
/// variable table, below the marker line `begin`, is the generated one (`refresh` says how to
/// refresh it).
///
/// Defines `crate_dir()`, `fmu_entry(name)` and `fmu3_entry(name)` for the crate's own further
/// checks.
#[allow(unused_macros)] // platform_binaries.rs includes this file too
macro_rules! generated_files_tests {
    (
        model: $model:ident,
        identifier: $identifier:literal,
        env: $env:literal,
        env3: $env3:literal,
        root: $root:expr
        $(, readme: $readme:literal, begin: $begin:literal, refresh: $refresh:literal)?
        $(,)?
    ) => {
        fn crate_dir() -> &'static std::path::Path {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        }

        /// The file `name` of the packaged FMI 2.0 FMU.
        fn fmu_entry(name: &str) -> Vec<u8> {
            packaged_fmu::entry(&packaged_fmu::packaged($env, $root, concat!("fmus/", $identifier, ".fmu")), name)
        }

        /// The file `name` of the packaged FMI 3.0 FMU.
        fn fmu3_entry(name: &str) -> Vec<u8> {
            packaged_fmu::entry(&packaged_fmu::packaged($env3, $root, concat!("fmus/fmi3/", $identifier, ".fmu")), name)
        }

        fn fmi3_model_description() -> String {
            fmu_export::fmi3::description::model_description::<$model::ExportedModel>()
        }

        #[test]
        fn committed_model_description_is_the_generated_one() {
            packaged_fmu::assert_committed_is_generated(
                crate_dir(),
                "modelDescription/modelDescription.xml",
                &$model::model_description(),
            );
        }

        #[test]
        fn committed_fmi3_model_description_is_the_generated_one() {
            packaged_fmu::assert_committed_is_generated(
                crate_dir(),
                "modelDescription/fmi3/modelDescription.xml",
                &fmi3_model_description(),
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
        fn packaged_fmi3_fmu_holds_the_current_description_and_documentation() {
            let description = String::from_utf8(fmu3_entry("modelDescription.xml")).unwrap();
            assert!(
                description == fmi3_model_description(),
                concat!("the packaged fmi3/", $identifier, ".fmu is stale: run `cargo xtask fmu`")
            );
            let html = String::from_utf8(fmu3_entry("documentation/index.html")).unwrap();
            assert!(html.contains("FMI 3.0.") && !html.contains("FMI 2.0"), "the page names the file's version");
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

        #[test]
        fn packaged_fmi3_binary_exports_exactly_the_fmi3_functions() {
            packaged_fmu::assert_exports_exactly_the_fmi3_functions(&fmu3_entry(concat!(
                "binaries/x86_64-linux/",
                $identifier,
                ".so"
            )));
        }

        $(
            #[test]
            fn readme_variable_table_is_the_generated_one() {
                packaged_fmu::assert_readme_table_is_generated::<$model::ExportedModel>(
                    &crate_dir().join($readme),
                    $begin,
                    $refresh,
                );
            }
        )?
    };
}
