//! Project commands: `cargo xtask fmu | test | demo`. See the README.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const MODEL_IDENTIFIER: &str = "OscillatablePackChassis";
const CRATE: &str = "oscillatable-pack-chassis";

type Result<T = ()> = std::result::Result<T, String>;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask/ is inside the repository").to_path_buf()
}

/// Runs a command in the repository root, failing with its name when it fails.
fn run(cmd: &mut Command) -> Result {
    let shown = format!("{cmd:?}");
    let status = cmd.current_dir(root()).status().map_err(|e| format!("cannot start {shown}: {e}"))?;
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

/// Writes `content` to `path` only when it differs, so an unchanged file keeps its time stamp.
fn write_if_changed(path: &Path, content: &[u8]) -> Result {
    if fs::read(path).ok().as_deref() == Some(content) {
        return Ok(());
    }
    fs::create_dir_all(path.parent().expect("a file in a folder")).map_err(|e| e.to_string())?;
    fs::write(path, content).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("xtask: refreshed {}", path.strip_prefix(root()).unwrap_or(path).display());
    Ok(())
}

fn fmu_file(what: &str) -> Result<Vec<u8>> {
    output(cargo().args(["run", "--quiet", "--release", "-p", CRATE, "--bin", "fmu-files", "--", what]))
}

/// Builds the release library and zips it with its model description and documentation.
fn fmu() -> Result<PathBuf> {
    bootstrap()?;
    run(cargo().args(["build", "--release", "-p", CRATE, "--lib"]))?;
    let root = root();
    let description = fmu_file("model-description")?;
    write_if_changed(&root.join("modelDescription/modelDescription.xml"), &description)?;
    write_if_changed(&root.join(format!("include/{MODEL_IDENTIFIER}.h")), &fmu_file("header")?)?;
    let documentation = fmu_file("documentation")?;
    let library = fs::read(root.join("target/release/liboscillatable_pack_chassis.so"))
        .map_err(|e| format!("the release library is missing: {e}"))?;

    let path = root.join(format!("fmus/{MODEL_IDENTIFIER}.fmu"));
    fs::create_dir_all(path.parent().expect("fmus/")).map_err(|e| e.to_string())?;
    // Written beside and renamed, so a reader never sees a half-written FMU.
    let partial = path.with_extension("fmu.partial");
    let file = fs::File::create(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), &description),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &library),
        ("documentation/index.html".into(), &documentation),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    fs::rename(&partial, &path).map_err(|e| e.to_string())?;
    println!("xtask: wrote {}", path.strip_prefix(&root).unwrap_or(&path).display());
    Ok(path)
}

/// Every test: Rust unit and integration tests, then the Python tests through fmpy.
fn test() -> Result {
    let fmu = fmu()?;
    let python = python()?;
    run(cargo().args(["test", "--workspace", "--release"]).env("FMU_PATH", &fmu))?;
    run(Command::new(&python).args(["-m", "pytest", "-q", "tests/python"]).env("FMU_PATH", &fmu))
}

/// The paper reproduced through the FMU (issue 3 builds it out).
fn demo(args: &[String]) -> Result {
    let fmu = fmu()?;
    let python = python()?;
    run(Command::new(&python).arg("demo/reproduce_paper.py").arg("--fmu").arg(&fmu).args(args))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmu") => fmu().map(|_| ()),
        Some("test") => test(),
        Some("demo") => demo(&args[1..]),
        _ => Err("usage: cargo xtask fmu | test | demo [options]\n  \
                  fmu   build fmus/OscillatablePackChassis.fmu\n  \
                  test  build the FMU and run every test (Rust and Python)\n  \
                  demo  build the FMU and reproduce the paper's tables and figures through it"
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
