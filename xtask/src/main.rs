//! Project commands: `cargo xtask fmu | test | demo`. See the README.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

mod dist;

/// An FMU of the workspace: a crate whose library is the FMU binary, with a
/// `<package>-files` program that prints the files generated from its variable table.
struct Fmu {
    package: &'static str,
    /// Its model identifier, the name of the binary in the FMU (checked against the model's).
    identifier: &'static str,
    /// The crate's folder: its committed modelDescription/ and its resources/ are there.
    dir: &'static str,
    /// Where the committed copy of its C header goes, if it has one.
    header: Option<&'static str>,
    /// Whether the README's variable table is this FMU's.
    readme_table: bool,
}

/// Every FMU of the workspace, the chassis first: `demo` and the tests default to it.
const FMUS: [Fmu; 3] = [
    Fmu {
        package: "oscillatable-pack-chassis",
        identifier: "OscillatablePackChassis",
        dir: ".",
        header: Some("include/OscillatablePackChassis.h"),
        readme_table: true,
    },
    // The steering signal generator of the SSP in ssp/.
    Fmu {
        package: "steering-generator",
        identifier: "SteeringGenerator",
        dir: "steering-generator",
        header: None,
        readme_table: false,
    },
    // The path-following driver of the lane changes; its resources/ holds an example path.
    Fmu {
        package: "path-follower",
        identifier: "PathFollower",
        dir: "path-follower",
        header: None,
        readme_table: false,
    },
];

impl Fmu {
    fn library(&self) -> String {
        format!("lib{}.so", self.package.replace('-', "_"))
    }

    /// A file its `<package>-files` program prints.
    fn file(&self, what: &str) -> Result<Vec<u8>> {
        let bin = format!("{}-files", self.package);
        output(cargo().args([
            "run",
            "--quiet",
            "--profile",
            TEST_PROFILE,
            "-p",
            self.package,
            "--bin",
            &bin,
            "--",
            what,
        ]))
    }

    /// The model identifier, checked against what the model itself says.
    fn identifier(&self) -> Result<&'static str> {
        let told = String::from_utf8_lossy(&self.file("model-identifier")?).into_owned();
        if told == self.identifier {
            Ok(self.identifier)
        } else {
            Err(format!("{}: xtask's FMUS says {}, the model says {told}", self.package, self.identifier))
        }
    }
}

type Result<T = ()> = std::result::Result<T, String>;

/// The Cargo profile of the test programs and of the `<package>-files` programs: release
/// optimization without the shipped FMU's fat LTO (Cargo.toml says why).
const TEST_PROFILE: &str = "tests";

fn root() -> PathBuf {
    // `cargo xtask` (cargo run) sets the variable at run time too: a target directory copied
    // from another checkout reuses this binary, whose compile-time path is the other checkout.
    let manifest_dir =
        std::env::var_os("CARGO_MANIFEST_DIR").map_or_else(|| env!("CARGO_MANIFEST_DIR").into(), PathBuf::from);
    manifest_dir.parent().expect("xtask/ is inside the repository").to_path_buf()
}

/// Runs a command in the repository root, failing with its name when it fails.
fn run(cmd: &mut Command) -> Result {
    run_in(&root(), cmd)
}

fn run_in(dir: &Path, cmd: &mut Command) -> Result {
    let shown = format!("{cmd:?}");
    let status = cmd.current_dir(dir).status().map_err(|e| format!("cannot start {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed with {status}"))
    }
}

fn output(cmd: &mut Command) -> Result<Vec<u8>> {
    let shown = format!("{cmd:?}");
    let out = cmd.current_dir(root()).output().map_err(|e| format!("cannot start {shown}: {e}"))?;
    if out.status.success() {
        Ok(out.stdout)
    } else {
        Err(format!("{shown} failed:\n{}", String::from_utf8_lossy(&out.stderr)))
    }
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn bootstrap() -> Result {
    run(Command::new("bash").arg("scripts/bootstrap-debian.sh"))
}

/// The virtual environment's python, created or refreshed from tests/python/requirements.txt.
fn python() -> Result<PathBuf> {
    let out = output(Command::new("bash").arg("scripts/python-env.sh"))?;
    Ok(PathBuf::from(String::from_utf8_lossy(&out).trim()))
}

/// The committed generated files this run of xtask has rewritten because they differed from
/// what the code generates.
static REFRESHED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Writes `content` to `path` only when it differs, so an unchanged file keeps its time stamp.
fn write_if_changed(path: &Path, content: &[u8]) -> Result {
    if fs::read(path).ok().as_deref() == Some(content) {
        return Ok(());
    }
    REFRESHED.lock().unwrap_or_else(|e| e.into_inner()).push(path.to_path_buf());
    fs::create_dir_all(path.parent().expect("a file in a folder")).map_err(|e| e.to_string())?;
    fs::write(path, content).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("xtask: refreshed {}", path.strip_prefix(root()).unwrap_or(path).display());
    Ok(())
}

const TABLE_BEGIN: &str = "<!-- variables:begin (generated by cargo xtask fmu) -->\n";
const TABLE_END: &str = "<!-- variables:end -->";

/// Puts the variable table generated from the code between the README's markers.
fn refresh_readme_table(table: &[u8]) -> Result {
    let path = root().join("README.md");
    let readme = fs::read_to_string(&path).map_err(|e| format!("README.md: {e}"))?;
    let (Some(begin), Some(end)) = (readme.find(TABLE_BEGIN), readme.find(TABLE_END)) else {
        return Err("README.md lacks the variable table markers".into());
    };
    let updated = format!("{}{}{}{}", &readme[..begin], TABLE_BEGIN, String::from_utf8_lossy(table), &readme[end..]);
    write_if_changed(&path, updated.as_bytes())
}

/// The Rust target of the shipped linux64 binary, and the glibc it is linked against: 2.17
/// (CentOS 7, 2014) is the oldest Rust's std supports, so the FMU loads on any x86_64 Linux
/// since then instead of needing the build machine's glibc.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu";
const PORTABLE_GLIBC: &str = "2.17";

/// Builds the cdylib of `package` for glibc 2.17 with cargo-zigbuild (zig from the pinned
/// .venv-build) and returns the path of its `library` (`lib<name>.so`). The build goes to
/// `<target dir>/x86_64-unknown-linux-gnu/release`, apart from the host builds of `cargo test`,
/// which stay as they are.
fn portable_library(package: &str, library: &str, version: FmiVersion) -> Result<PathBuf> {
    let python = PathBuf::from(
        String::from_utf8_lossy(&output(Command::new("bash").args(["scripts/python-env.sh", "build"]))?).trim(),
    );
    let zigbuild = python.parent().expect("the venv's bin/").join("cargo-zigbuild");
    // The zig of the pinned ziglang wheel, not whichever zig is first on PATH.
    let zig = output(
        Command::new(&python)
            .args(["-c", "import pathlib, ziglang; print(pathlib.Path(ziglang.__file__).with_name('zig'))"]),
    )?;
    let linker_var = format!("CARGO_TARGET_{}_LINKER", PORTABLE_TARGET.to_uppercase().replace('-', "_"));
    let exe = std::env::current_exe().map_err(|e| format!("cannot find the xtask binary: {e}"))?;
    let root = root();
    let target = root.join(std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| "target".into()));
    // Run from xtask/, not from the root: zig names its headers relative to the working
    // directory when they are below it (.venv-build is), and cargo-zigbuild hands those names
    // to bindgen (fmi-sys), which runs elsewhere and then finds no stddef.h. Still inside the
    // repository, so cargo reads the same configuration; manifest and target dir are absolute.
    run_in(
        &root.join("xtask"),
        Command::new(&zigbuild)
            .args([
                "build",
                "--release",
                "-p",
                package,
                "--lib",
                "--target",
                &format!("{PORTABLE_TARGET}.{PORTABLE_GLIBC}"),
            ])
            .args(version.cargo_features())
            .arg("--manifest-path")
            .arg(root.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(&target)
            .env("CARGO_ZIGBUILD_ZIG_PATH", String::from_utf8_lossy(&zig).trim())
            // This binary links, as a shim in front of cargo-zigbuild's `zig cc` (see link_shim).
            .env(&linker_var, exe)
            .env(LINK_SHIM, format!("CC_{}", PORTABLE_TARGET.replace('-', "_"))),
    )?;
    let path = target.join(PORTABLE_TARGET).join("release").join(library);
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("cargo-zigbuild left no {}", path.display()))
    }
}

/// The FMI version of an FMU file: 2.0 is the default and what every tool imports; 3.0 is the
/// same model and table through the FMI 3.0 C API (the FMU crate's feature `fmi3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    fn cargo_features(self) -> &'static [&'static str] {
        match self {
            FmiVersion::Fmi2 => &[],
            FmiVersion::Fmi3 => &["--features", "fmi3"],
        }
    }

    /// `<package>-files`'s name of a generated file of this version.
    fn file(self, what: &str) -> String {
        match self {
            FmiVersion::Fmi2 => what.to_owned(),
            FmiVersion::Fmi3 => format!("{what}-fmi3"),
        }
    }

    /// The FMU file, the committed model description and the binary's folder in the FMU
    /// (FMI 3.0 section 2.5.1.1 names platforms by architecture and OS).
    fn fmu(self, identifier: &str) -> String {
        match self {
            FmiVersion::Fmi2 => format!("fmus/{identifier}.fmu"),
            FmiVersion::Fmi3 => format!("fmus/fmi3/{identifier}.fmu"),
        }
    }

    fn description(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "modelDescription/modelDescription.xml",
            FmiVersion::Fmi3 => "modelDescription/fmi3/modelDescription.xml",
        }
    }

    fn binaries(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "binaries/linux64",
            FmiVersion::Fmi3 => "binaries/x86_64-linux",
        }
    }
}

/// Set for the zig build only: this binary is then the linker, and the variable names the one
/// holding the real linker (cargo-zigbuild's `zig cc` wrapper, in `CC_<target>`).
const LINK_SHIM: &str = "XTASK_LINK_SHIM_FOR";

/// The linker shim of the zig build. `zig cc` refuses `-Wl,--exclude-libs,ALL`, which build.rs
/// passes so that the `#[no_mangle]` function `callback_log` of the fmi-sys rlib is not exported
/// next to the fmi2 functions (rustc lists every `#[no_mangle]` function of the crate graph in
/// the version script of a cdylib). The shim does what the flag does with rustc's version
/// script: a symbol defined in a static archive (rlib or .a) on the command line is dropped
/// from its `global:` list, so that `local: *` hides it, and the flag is left out. Every other
/// argument reaches `zig cc` unchanged.
fn link_shim(real_var: &std::ffi::OsStr) -> Result<ExitCode> {
    let real =
        std::env::var_os(real_var).ok_or_else(|| format!("link shim: {} is not set", real_var.to_string_lossy()))?;
    let mut responses = false;
    let mut args = Vec::new();
    for arg in std::env::args_os().skip(1) {
        let arg = arg.into_string().map_err(|a| format!("link shim: argument {a:?} is not UTF-8"))?;
        // rustc falls back to a response file when the command line is too long.
        match arg.strip_prefix('@').map(fs::read_to_string) {
            Some(Ok(text)) => {
                responses = true;
                args.extend(text.lines().map(unescape_response_line));
            }
            _ => args.push(arg),
        }
    }
    let exclude = |a: &str| matches!(a, "-Wl,--exclude-libs,ALL" | "-Wl,--exclude-libs=ALL");
    if let Some(other) = args.iter().find(|a| a.contains("--exclude-libs") && !exclude(a)) {
        return Err(format!("link shim: only --exclude-libs ALL is supported, not {other}"));
    }
    // Whenever rustc links a cdylib (it then passes a version script), not only when the flag
    // is there: cargo-zigbuild may pass rustflags of its own, which replace the workspace's,
    // and an FMU must never export callback_log. Build scripts have no version script.
    if let Some(script) = args.iter().position(|a| a.starts_with("-Wl,--version-script=")) {
        let in_archives = archive_symbols(&args)?;
        let path = PathBuf::from(&args[script]["-Wl,--version-script=".len()..]);
        let text = fs::read_to_string(&path).map_err(|e| format!("link shim: {}: {e}", path.display()))?;
        let mut in_global = false;
        let mut kept = String::new();
        for line in text.lines() {
            match line.trim() {
                "global:" => in_global = true,
                "local:" => in_global = false,
                symbol if in_global && symbol.strip_suffix(';').is_some_and(|s| in_archives.contains(s)) => continue,
                _ => {}
            }
            kept.push_str(line);
            kept.push('\n');
        }
        let filtered = path.with_extension("exclude-libs");
        fs::write(&filtered, kept).map_err(|e| format!("link shim: {}: {e}", filtered.display()))?;
        args[script] = format!("-Wl,--version-script={}", filtered.display());
    }
    args.retain(|a| !exclude(a));
    run_linker(&real, &args, responses)
}

/// Runs the real linker with `args`, through a response file if rustc used one (the command
/// line may be too long otherwise), and passes on its outcome: the end of every link shim.
fn run_linker(real: &std::ffi::OsStr, args: &[String], responses: bool) -> Result<ExitCode> {
    let mut cmd = Command::new(real);
    let response = std::env::temp_dir().join(format!("xtask-link-{}.rsp", std::process::id()));
    if responses {
        let escaped: Vec<String> = args.iter().map(|a| a.replace('\\', "\\\\").replace(' ', "\\ ")).collect();
        fs::write(&response, escaped.join("\n")).map_err(|e| format!("link shim: {}: {e}", response.display()))?;
        cmd.arg(format!("@{}", response.display()));
    } else {
        cmd.args(args);
    }
    let status = cmd.status().map_err(|e| format!("link shim: cannot start {}: {e}", real.to_string_lossy()));
    let _ = fs::remove_file(&response);
    Ok(if status?.success() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

/// One argument of a response file as rustc writes it: one a line, `\` escaping `\` and space.
fn unescape_response_line(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        out.push(if c == '\\' { chars.next().unwrap_or('\\') } else { c });
    }
    out
}

/// The symbols that the static archives of a link command define, read from their symbol
/// indexes: archives given by path (`.rlib`, `.a`, also inside `-Wl,`) and `-l` libraries
/// found as `lib<name>.a` (or `-l:<file>`) in the `-L` directories before any shared one.
fn archive_symbols(args: &[String]) -> Result<std::collections::HashSet<String>> {
    let mut dirs = Vec::new();
    let mut archives = Vec::new();
    let mut args_iter = args.iter();
    while let Some(arg) = args_iter.next() {
        if arg == "-L" {
            dirs.extend(args_iter.next().map(PathBuf::from));
        } else if let Some(dir) = arg.strip_prefix("-L") {
            dirs.push(PathBuf::from(dir));
        } else if let Some(name) = arg.strip_prefix("-l") {
            let names = match name.strip_prefix(':') {
                Some(file) => vec![file.to_owned()],
                None => vec![format!("lib{name}.so"), format!("lib{name}.a")],
            };
            let found = dirs.iter().flat_map(|d| names.iter().map(move |n| d.join(n))).find(|p| p.is_file());
            archives.extend(found.filter(|p| p.extension().is_some_and(|e| e == "a" || e == "rlib")));
        } else {
            let pieces: Vec<&str> = match arg.strip_prefix("-Wl,") {
                Some(list) => list.split(',').collect(),
                None => vec![arg.as_str()],
            };
            archives.extend(
                pieces
                    .into_iter()
                    .filter(|p| !p.starts_with('-') && (p.ends_with(".rlib") || p.ends_with(".a")))
                    .map(PathBuf::from)
                    .filter(|p| p.is_file()),
            );
        }
    }
    let mut symbols = std::collections::HashSet::new();
    for archive in archives {
        let data = fs::read(&archive).map_err(|e| format!("link shim: {}: {e}", archive.display()))?;
        symbols.extend(
            archive_index(&data)
                .ok_or_else(|| format!("link shim: {} has no readable symbol index", archive.display()))?,
        );
    }
    Ok(symbols)
}

/// The names in the symbol index of a System V (GNU) `ar` archive: its first member, `/` with
/// 32-bit or `/SYM64/` with 64-bit big-endian entries (a count, as many member offsets, then
/// the NUL-terminated names). An archive without an index defines nothing to a linker.
fn archive_index(data: &[u8]) -> Option<Vec<String>> {
    if !(data.starts_with(b"!<arch>\n") || data.starts_with(b"!<thin>\n")) {
        return None;
    }
    let header = data.get(8..68)?;
    let width = match std::str::from_utf8(&header[..16]).ok()?.trim_end() {
        "/" => 4,
        "/SYM64/" => 8,
        _ => return Some(Vec::new()),
    };
    let size: usize = std::str::from_utf8(&header[48..58]).ok()?.trim().parse().ok()?;
    let body = data.get(68..68 + size)?;
    let count = body.get(..width)?.iter().fold(0usize, |n, &b| n << 8 | b as usize);
    let names = body.get(width + count.checked_mul(width)?..)?;
    let names: Vec<String> =
        names.split(|&b| b == 0).take(count).map(|n| String::from_utf8_lossy(n).into_owned()).collect();
    (names.len() == count).then_some(names)
}

/// The files below `dir`, as (path relative to `dir` with `/` separators, contents), sorted.
fn files_below(dir: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let mut found = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in fs::read_dir(&d).map_err(|e| format!("{}: {e}", d.display()))? {
            let path = entry.map_err(|e| e.to_string())?.path();
            if path.is_dir() {
                pending.push(path);
            } else {
                let relative = path.strip_prefix(dir).expect("below dir").components();
                let name: Vec<String> = relative.map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
                found.push((name.join("/"), fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?));
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Zips fmus/<identifier>.fmu (or fmus/fmi3/<identifier>.fmu): model description, the linux64
/// binary, documentation/index.html and the crate's resources/ folder, if it has one.
fn write_fmu(
    fmu: &Fmu,
    version: FmiVersion,
    identifier: &str,
    description: &[u8],
    library: &[u8],
    documentation: &[u8],
) -> Result<PathBuf> {
    let root = root();
    let path = root.join(version.fmu(identifier));
    fs::create_dir_all(path.parent().expect("fmus/")).map_err(|e| e.to_string())?;
    let resources = root.join(fmu.dir).join("resources");
    let resources = if resources.is_dir() { files_below(&resources)? } else { Vec::new() };
    // Written beside and renamed, so a reader never sees a half-written FMU.
    let partial = path.with_extension("fmu.partial");
    let file = fs::File::create(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut entries: Vec<(String, &[u8])> = vec![
        ("modelDescription.xml".into(), description),
        (format!("{}/{identifier}.so", version.binaries()), library),
        ("documentation/index.html".into(), documentation),
    ];
    entries.extend(resources.iter().map(|(name, bytes)| (format!("resources/{name}"), bytes.as_slice())));
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    fs::rename(&partial, &path).map_err(|e| e.to_string())?;
    println!("xtask: wrote {}", path.strip_prefix(&root).unwrap_or(&path).display());
    Ok(path)
}

/// Builds one FMU of the workspace in both FMI versions, refreshes its committed generated
/// files and zips them; returns the 2.0 FMU, the default of every other command.
fn build_fmu(fmu: &Fmu) -> Result<PathBuf> {
    let root = root();
    if let Some(header) = fmu.header {
        write_if_changed(&root.join(header), &fmu.file("header")?)?;
    }
    if fmu.readme_table {
        refresh_readme_table(&fmu.file("variables-markdown")?)?;
    }
    let identifier = fmu.identifier()?;
    let mut written = Vec::new();
    for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        // Read at once: the build of the other version writes the same library file.
        let path = portable_library(fmu.package, &fmu.library(), version)?;
        let library = fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let description = fmu.file(&version.file("model-description"))?;
        write_if_changed(&root.join(fmu.dir).join(version.description()), &description)?;
        let documentation = fmu.file(&version.file("documentation"))?;
        written.push(write_fmu(fmu, version, identifier, &description, &library, &documentation)?);
    }
    Ok(written.swap_remove(0))
}

/// ssp/SteeringStepChassis.ssp and ssp/DriverLaneChangeChassis.ssp from the FMUs (ssp/make_ssp.py;
/// build products like them).
fn ssp() -> Result {
    let fmus = fmu()?;
    let python = python()?;
    // The steering generator's system, then the closed loop of the driver and the chassis.
    for manoeuvre in ["step", "lane-change"] {
        run(Command::new(&python)
            .args(["ssp/make_ssp.py", "--manoeuvre", manoeuvre])
            .env("FMU_PATH", &fmus[0])
            .env("STEERING_FMU_PATH", &fmus[1])
            .env("DRIVER_FMU_PATH", &fmus[2]))?;
    }
    Ok(())
}

/// Builds every FMU of the workspace into fmus/, in the order of `FMUS`.
fn fmu() -> Result<Vec<PathBuf>> {
    bootstrap()?;
    FMUS.iter().map(build_fmu).collect()
}

/// Every test: formatting and lints, Rust unit and integration tests, every FMU's binaries of
/// every platform (`test-platforms`: win64 and aarch64 Linux run under wine and qemu, darwin64
/// checked), the Python tests through fmpy, a short run of each fuzz target.
fn test() -> Result {
    // The habits first: they fail in seconds, the tests take minutes.
    run(cargo().args(["fmt", "--all", "--check"]))?;
    let fmus = fmu()?;
    // `fmu` refreshes the committed generated files, so the drift tests below would always
    // pass: a file that was stale fails the run here instead, for CI and for a developer
    // who forgot to commit it (the second run passes once it is committed).
    let refreshed = REFRESHED.lock().unwrap_or_else(|e| e.into_inner()).clone();
    if !refreshed.is_empty() {
        let names: Vec<String> =
            refreshed.iter().map(|p| p.strip_prefix(root()).unwrap_or(p).display().to_string()).collect();
        return Err(format!(
            "these committed files were out of date and have been regenerated: {}; review and commit them",
            names.join(", ")
        ));
    }
    let (fmu, steering, driver) = (&fmus[0], &fmus[1], &fmus[2]);
    let python = python()?;
    run(cargo().args(["clippy", "--workspace", "--all-targets", "--profile", TEST_PROFILE, "--", "-D", "warnings"]))?;
    run(cargo()
        .args(["test", "--workspace", "--profile", TEST_PROFILE])
        .env("FMU_PATH", fmu)
        .env("STEERING_FMU_PATH", steering)
        .env("DRIVER_FMU_PATH", driver))?;
    // Every FMU on every platform (README, Platforms): here, while the host's programs it
    // runs are those just built without the panic hook.
    let pairs = FMUS.map(|f| (f.package, f.identifier));
    dist::test_platforms(&pairs, &fmus)?;
    // The panic hook is compiled only for this run, never into the shipped FMU: the proof
    // that a panic inside the model comes back as fmi2Fatal and the host lives on. unwinding
    // is platform-tests/'s (every platform runs it), the fuzzers the chassis's own; both
    // crates' `panic-hook` turn on the chassis's.
    run(cargo()
        .args(["test", "--profile", TEST_PROFILE, "-p", FMUS[0].package, "-p", dist::PLATFORM_TESTS])
        .args(["--features", "panic-hook"])
        .args(["--test", "unwinding", "--test", "fuzz_call_sequences", "--test", "fmi3_c_abi"])
        .env("FUZZ_CASES", "20000"))?;
    run(Command::new(&python)
        .args(["-m", "pytest", "-q", "tests/python"])
        .env("FMU_PATH", fmu)
        .env("STEERING_FMU_PATH", steering)
        .env("DRIVER_FMU_PATH", driver))?;
    // A short coverage-guided run of every fuzz target: it proves that the targets build and
    // that their seeds and a few thousand mutations pass. Nearly all of its cost is the cold
    // ASan build (TESTING.md); the long runs are by hand.
    fuzz_smoke(FUZZ_SMOKE_SECONDS)
}

/// Seconds per fuzz target in `cargo xtask test`.
const FUZZ_SMOKE_SECONDS: u64 = 5;

/// The coverage-guided fuzz targets of fuzz/ (TESTING.md, "Coverage-guided fuzzing").
const FUZZ_TARGETS: [&str; 5] = ["deserialize", "calls_chassis", "calls_generator", "calls_fmi3", "path_file"];

/// Builds fuzz/ with cargo-fuzz (libFuzzer, AddressSanitizer, SanitizerCoverage, debug
/// assertions) on the stable toolchain, and runs each target for `seconds` from its committed
/// seeds; fails on the first crash, leak or ASan report (libFuzzer's exit code). The stable
/// compiler takes the sanitizer flags with RUSTC_BOOTSTRAP=1 and ships the ASan runtime. New
/// corpus entries go to the target directory, never into the repository.
fn fuzz_smoke(seconds: u64) -> Result {
    let dir = root().join("fuzz");
    if output(cargo().args(["fuzz", "--version"])).is_err() {
        run(cargo().args(["install", "cargo-fuzz", "--locked", "--version", "0.13.2"]))?;
    }
    let target_dir = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from);
    let fuzz = || {
        let mut c = cargo();
        c.arg("fuzz").env("RUSTC_BOOTSTRAP", "1").env("CARGO_TARGET_DIR", target_dir.join("fuzz"));
        c
    };
    run_in(&dir, fuzz().args(["build", "-O", "-a"]))?;
    for target in FUZZ_TARGETS {
        let corpus = target_dir.join("fuzz-corpus").join(target);
        std::fs::create_dir_all(&corpus).map_err(|e| format!("{}: {e}", corpus.display()))?;
        let seeds = dir.join("seeds").join(target);
        let mut cmd = fuzz();
        cmd.args(["run", "-O", "-a", target]).arg(&corpus);
        if seeds.is_dir() {
            cmd.arg(&seeds);
        }
        run_in(&dir, cmd.arg("--").arg(format!("-max_total_time={seconds}")).arg("-seed=1"))?;
    }
    Ok(())
}

/// The paper reproduced through the FMU.
fn demo(args: &[String]) -> Result {
    let fmus = fmu()?;
    let python = python()?;
    run(Command::new(&python)
        .arg("demo/reproduce_paper.py")
        .arg("--fmu")
        .arg(&fmus[0])
        .arg("--steering-fmu")
        .arg(&fmus[1])
        .arg("--driver-fmu")
        .arg(&fmus[2])
        .args(args))
}

fn main() -> ExitCode {
    if let Some(real_var) = std::env::var_os(LINK_SHIM) {
        return link_shim(&real_var).unwrap_or_else(|e| {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        });
    }
    if let Some(real_var) = std::env::var_os(dist::DIST_LINK_SHIM) {
        return dist::link_shim(&real_var).unwrap_or_else(|e| {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        });
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fmus = FMUS.map(|f| (f.package, f.identifier));
    let result = match args.first().map(String::as_str) {
        Some("fmu") => fmu().map(|_| ()),
        Some("ssp") => ssp(),
        Some("test") => test(),
        Some("demo") => demo(&args[1..]),
        Some("fuzz") => match args.get(1).map(|s| s.parse::<u64>()) {
            None => fuzz_smoke(20),
            Some(Ok(seconds)) => fuzz_smoke(seconds),
            Some(Err(e)) => Err(format!("cargo xtask fuzz [seconds per target]: {e}")),
        },
        Some("dist" | "dist-lib" | "test-platforms") => dist::command(&args, &fmus),
        _ => Err("usage: cargo xtask fmu | ssp | test | demo [options] | fuzz [seconds] | dist | dist-lib | test-platforms\n  \
                  fmu   build every FMU of the workspace into fmus/ (FMI 2.0: OscillatablePackChassis, SteeringGenerator, PathFollower) and fmus/fmi3/ (FMI 3.0)\n  \
                  ssp   build both FMUs and ssp/SteeringStepChassis.ssp (the generator steering the chassis)\n  \
                  test  build the FMUs and run every test (Rust, Python, every FMU's win64 and aarch64 binaries under wine and qemu, darwin64 checked)\n  \
                  demo  build the FMU and reproduce the paper's tables and figures through it\n  \
                  fuzz  build fuzz/ (stable toolchain, ASan) and run each fuzz target for [seconds] (20) from its seeds\n  \
                  dist  build both FMUs with the binaries of every platform (win64, darwin64, aarch64 Linux)\n  \
                  dist-lib <package> <model identifier> <target triple>  build one package's binary for one platform\n  \
                  test-platforms  on the FMUs in fmus/: every FMU's binary of every platform (profile tests) under wine, qemu, binary checks (a step of test)"
            .into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
