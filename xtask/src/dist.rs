//! `cargo xtask dist` (issue 13): the FMU binaries of the other desktop platforms, built on
//! this x86_64 Linux machine, and the FMUs that carry all of them.
//!
//! Per platform: `build_libraries` (the cdylibs of the FMUs → their paths), `universal_dylib` (the
//! two macOS builds in one file) and `add_binaries` (put them into a packaged FMU). `dist` and
//! `test_platforms` chain them for the FMUs of the workspace; main.rs only dispatches.
//!
//! Toolchains: a target whose std rustup has installed (a user's own machine) is built with
//! rustup's cargo as usual. Otherwise std is built from Debian's rust-web-src with Debian's
//! rustc 1.96 (`-Zbuild-std`), because rustup cannot download other targets here and the
//! sources of std must match the compiler exactly (rustup's rustc is 1.95).

use std::collections::HashSet;
use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use super::{output, root, run, run_in, Result};

/// How the final link of a platform is made.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Linker {
    /// A Debian cross gcc: MinGW-w64's with its Windows import libraries, or aarch64's with
    /// Debian's cross glibc (for the test programs only, see `aarch64_test_platform`).
    Gcc(&'static str),
    /// cargo-zigbuild's `zig cc`: the target triple gets this suffix (a glibc version).
    Zig(&'static str),
}

/// One binary of the FMU.
#[derive(Clone, Copy, Debug)]
pub struct Platform {
    pub triple: &'static str,
    /// The folder under binaries/ of the FMU, and the file ending there.
    pub folder: &'static str,
    pub extension: &'static str,
    linker: Linker,
    /// MACOSX_DEPLOYMENT_TARGET: without it, zig's link stamps the newest macOS as minimum.
    macos: Option<&'static str>,
}

pub const WIN64: Platform = Platform {
    triple: "x86_64-pc-windows-gnu",
    folder: "win64",
    extension: "dll",
    linker: Linker::Gcc("x86_64-w64-mingw32-gcc"),
    macos: None,
};

/// glibc 2.17 as for linux64: the first glibc with aarch64 support, the oldest Rust's std
/// supports, and what zig can link against.
pub const LINUX_AARCH64: Platform = Platform {
    triple: "aarch64-unknown-linux-gnu",
    folder: AARCH64_LINUX_FOLDER,
    extension: "so",
    linker: Linker::Zig(".2.17"),
    macos: None,
};

/// FMI 2.0 names no aarch64 Linux folder (its platforms are win32/64, linux32/64,
/// darwin32/64). The FMI 3 platform tuple is what the Reference FMUs build script and fmpy's
/// `supported_platforms` use for it; see the README's platform table.
pub const AARCH64_LINUX_FOLDER: &str = "aarch64-linux";

/// 10.12 is the oldest macOS that Rust's std supports for x86_64; 11.0 is the first for arm64.
pub const DARWIN_X86_64: Platform = Platform {
    triple: "x86_64-apple-darwin",
    folder: "darwin64",
    extension: "dylib",
    linker: Linker::Zig(""),
    macos: Some("10.12"),
};
pub const DARWIN_ARM64: Platform = Platform {
    triple: "aarch64-apple-darwin",
    folder: "darwin64",
    extension: "dylib",
    linker: Linker::Zig(""),
    macos: Some("11.0"),
};

/// The Cargo profile of a platform build: `release` (fat LTO, one codegen unit) for what
/// `dist` ships, the workspace's `tests` profile for the test command, whose libraries are
/// tested, never shipped (the same optimization level; Cargo.toml says why not LTO).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Profile {
    Release,
    Tests,
}

impl Profile {
    fn name(self) -> &'static str {
        match self {
            Profile::Release => "release",
            Profile::Tests => super::TEST_PROFILE,
        }
    }
}

/// The environment variable set for the links of this module only (the linker is then this
/// binary): it names the variable holding the real linker. main.rs dispatches to `link_shim`.
pub const DIST_LINK_SHIM: &str = "XTASK_DIST_LINK_SHIM_FOR";
/// The Mach-O install names the shim gives the dylibs (`@rpath/<Model>.dylib`), one line
/// `<output file name> <install name>` per library of the cargo run: chosen per link, not in
/// RUSTFLAGS, which would make cargo rebuild std for each package.
const INSTALL_NAMES: &str = "XTASK_DIST_INSTALL_NAMES";

/// The link shim's variables for Mach-O: ld64.lld, and zig's folder of libSystem.tbd.
const LD64_VAR: &str = "XTASK_DIST_LD64";
const DARWIN_LIBC_VAR: &str = "XTASK_DIST_DARWIN_LIBC";

/// LLVM's Mach-O linker (Debian's lld-14 installs it as ld64.lld-14).
fn ld64_lld() -> Result<String> {
    ["ld64.lld", "ld64.lld-14", "/usr/lib/llvm-14/bin/ld64.lld"]
        .into_iter()
        .find(|l| Command::new(l).arg("--version").output().is_ok_and(|o| o.status.success()))
        .map(str::to_owned)
        .ok_or_else(|| "no ld64.lld (Debian package lld-14)".to_owned())
}

/// Debian's compiler and cargo (rustc-web, cargo-web): at these paths, because rustup's proxies
/// come first on PATH.
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
const DEBIAN_CARGO: &str = "/usr/bin/cargo";

fn target_dir() -> PathBuf {
    root().join(std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| "target".into()))
}

/// Installs the cross toolchains (a no-op when they are there).
pub fn cross_toolchain() -> Result {
    run(Command::new("bash").arg("scripts/cross-toolchain.sh"))
}

/// Whether rustup has the std of `triple` (then it is used, and no std is built).
fn rustup_has(triple: &str) -> bool {
    Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).lines().any(|l| l.trim() == triple))
}

/// A cargo command for `platform` (or `program`, a cargo wrapper): rustup's when it has the
/// target, Debian's otherwise.
fn cargo_for(platform: &Platform, program: Option<&Path>) -> Command {
    let rustup = rustup_has(platform.triple);
    let mut cmd = match program {
        Some(p) => Command::new(p),
        None if rustup => super::cargo(),
        None => Command::new(DEBIAN_CARGO),
    };
    if !rustup {
        // cargo-zigbuild runs `cargo` and `rustc` from PATH: Debian's first.
        let path = std::env::var("PATH").unwrap_or_default();
        cmd.env("PATH", format!("/usr/bin:{path}"))
            .env("RUSTC", DEBIAN_RUSTC)
            // -Zbuild-std is unstable; Debian's stable compiler allows it with this.
            .env("RUSTC_BOOTSTRAP", "1");
    }
    cmd
}

/// The std that is built when rustup has none for the target. With `test` on the platforms
/// that run here, also for the FMU's library, which does not need it: a different set of std
/// crates gives every dependency of the workspace a different hash, so the test programs would
/// compile them all a second time (measured for win64: nalgebra, simba, quick-xml... rebuilt;
/// std itself was reused). macOS has no test programs, so its std is built without.
fn build_std_args(platform: &Platform) -> Vec<String> {
    if rustup_has(platform.triple) {
        return Vec::new();
    }
    let crates = if platform.macos.is_some() { "std,panic_unwind" } else { "std,panic_unwind,test" };
    vec![format!("-Zbuild-std={crates}")]
}

fn env_name(triple: &str) -> String {
    triple.to_uppercase().replace('-', "_")
}

/// The settings every build of `platform` needs, for `cargo build` and `cargo test` alike.
fn configure(cmd: &mut Command, platform: &Platform, profile: Profile) -> Result {
    let target = env_name(platform.triple);
    let exe = std::env::current_exe().map_err(|e| format!("cannot find the xtask binary: {e}"))?;
    match platform.linker {
        Linker::Gcc(gcc) => {
            // bindgen (fmi-sys) parses the C headers for the target with libclang, which does
            // not find the compiler headers (mm_malloc.h for MinGW) of a cross target: gcc's own.
            let include = output(Command::new(gcc).arg("-print-file-name=include"))?;
            cmd.env(
                format!("BINDGEN_EXTRA_CLANG_ARGS_{}", platform.triple.replace('-', "_")),
                format!("-isystem {}", String::from_utf8_lossy(&include).trim()),
            )
            .env(format!("CARGO_TARGET_{target}_LINKER"), &exe)
            .env(DIST_LINK_SHIM, "XTASK_DIST_GCC")
            .env("XTASK_DIST_GCC", gcc);
        }
        Linker::Zig(_) => {
            let (zig, _) = zig()?;
            cmd.env("CARGO_ZIGBUILD_ZIG_PATH", &zig).env(format!("CARGO_TARGET_{target}_LINKER"), &exe);
            let real = format!("CC_{}", platform.triple.replace('-', "_"));
            if platform.macos.is_some() {
                // zig's Mach-O linker refuses -exported_symbols_list (and every other way to
                // limit the exports), so every Rust symbol of the dylib would be exported: LLVM's
                // ld64.lld links instead, against the libSystem stubs that zig ships.
                let darwin_libc = Path::new(&zig).with_file_name("lib").join("libc/darwin");
                cmd.env(DIST_LINK_SHIM, LD64_VAR)
                    .env(LD64_VAR, ld64_lld()?)
                    .env(DARWIN_LIBC_VAR, darwin_libc)
                    // Debian's rustc has no rust-objcopy, which stripping on Apple targets
                    // runs. In the target's flags, not the profile's `strip`: that applies to
                    // the host's build scripts and proc macros too, which were then compiled
                    // once more (bindgen, syn, serde_derive...) for the darwin builds alone.
                    .env(format!("CARGO_TARGET_{target}_RUSTFLAGS"), darwin_flags(profile));
            } else {
                // ELF: main.rs's shim, exactly as for the linux64 binary.
                cmd.env(super::LINK_SHIM, real);
            }
        }
    }
    if let Some(version) = platform.macos {
        cmd.env("MACOSX_DEPLOYMENT_TARGET", version);
    }
    Ok(())
}

/// The target flags of a macOS build. The test command's are built only for the Mach-O checks
/// (no Mac runs them), which read what the link makes: exports, load commands, install name,
/// minimum macOS, signature, none of which the optimization level changes. So they are not
/// optimized (opt-level 0, the later flag wins over the profile's 3): the two triples' std,
/// dependencies and FMUs then cost 329 s user + 25 s sys cold instead of 653 s + 30 s
/// (measured, TESTING.md, Other platforms). `dist` ships `release`, optimized as ever.
fn darwin_flags(profile: Profile) -> &'static str {
    match profile {
        Profile::Release => "-Cstrip=none",
        Profile::Tests => "-Cstrip=none -Copt-level=0",
    }
}

/// The zig of the pinned ziglang wheel and cargo-zigbuild, both in .venv-build.
fn zig() -> Result<(String, PathBuf)> {
    let python = PathBuf::from(
        String::from_utf8_lossy(&output(Command::new("bash").args(["scripts/python-env.sh", "build"]))?).trim(),
    );
    let zig = output(
        Command::new(&python)
            .args(["-c", "import pathlib, ziglang; print(pathlib.Path(ziglang.__file__).with_name('zig'))"]),
    )?;
    let zigbuild = python.parent().expect("the venv's bin/").join("cargo-zigbuild");
    Ok((String::from_utf8_lossy(&zig).trim().to_owned(), zigbuild))
}

/// The cargo of a build for `platform`: cargo-zigbuild for the zig-linked ones.
fn cargo_build(platform: &Platform, subcommand: &str, profile: Profile) -> Result<Command> {
    let program = match platform.linker {
        Linker::Zig(_) => Some(zig()?.1),
        Linker::Gcc(_) => None,
    };
    let mut cmd = cargo_for(platform, program.as_deref());
    let suffix = match platform.linker {
        Linker::Zig(suffix) => suffix,
        Linker::Gcc(_) => "",
    };
    cmd.arg(subcommand)
        .args(build_std_args(platform))
        .args(["--profile", profile.name(), "--target", &format!("{}{suffix}", platform.triple)])
        .arg("--manifest-path")
        .arg(root().join("Cargo.toml"))
        .arg("--target-dir")
        .arg(target_dir());
    configure(&mut cmd, platform, profile)?;
    Ok(cmd)
}

/// Runs a build: from xtask/ for zig (see main.rs's portable_library: zig names headers below
/// the working directory relatively, which bindgen then cannot find).
fn run_build(cmd: &mut Command) -> Result {
    run_in(&root().join("xtask"), cmd)
}

/// Builds the cdylibs of `fmus` (package, model identifier) for `platform` in one cargo run
/// (the small crates compile beside the chassis on the second core) and returns their paths,
/// in order. The model identifier is a dylib's install name.
pub fn build_libraries(fmus: &[(&str, &str)], platform: &Platform, profile: Profile) -> Result<Vec<PathBuf>> {
    let names: Vec<(String, &str)> =
        fmus.iter().map(|&(package, identifier)| (file_name(package, platform), identifier)).collect();
    println!(
        "xtask: building {} for {} ({})",
        fmus.iter().map(|f| f.0).collect::<Vec<_>>().join(", "),
        platform.triple,
        profile.name()
    );
    let mut cmd = cargo_build(platform, "build", profile)?;
    for (package, _) in fmus {
        cmd.args(["-p", package]);
    }
    let install_names: Vec<String> =
        names.iter().map(|(file, identifier)| format!("{file} @rpath/{identifier}.dylib")).collect();
    cmd.arg("--lib").env(INSTALL_NAMES, install_names.join("\n"));
    run_build(&mut cmd)?;
    let dir = target_dir().join(platform.triple).join(profile.name());
    names
        .into_iter()
        .map(|(file, _)| {
            let path = dir.join(file);
            if path.is_file() {
                Ok(path)
            } else {
                Err(format!("the build left no {}", path.display()))
            }
        })
        .collect()
}

/// The file name of `package`'s cdylib for `platform`.
fn file_name(package: &str, platform: &Platform) -> String {
    let lib = package.replace('-', "_");
    match platform.extension {
        "dll" => format!("{lib}.dll"),
        ext => format!("lib{lib}.{ext}"),
    }
}

/// Merges the x86_64 and arm64 dylibs into one universal (fat) dylib at `out`, as the FMI 2
/// Reference FMUs ship binaries/darwin64.
pub fn universal_dylib(x86_64: &Path, arm64: &Path, out: &Path) -> Result<PathBuf> {
    let lipo = ["llvm-lipo", "llvm-lipo-14"]
        .into_iter()
        .find(|l| Command::new(l).arg("-version").output().is_ok_and(|o| o.status.success()))
        .ok_or("no llvm-lipo (Debian package llvm)")?;
    run(Command::new(lipo).arg("-create").arg(x86_64).arg(arm64).arg("-output").arg(out))?;
    Ok(out.to_path_buf())
}

/// Rewrites the FMU at `fmu` with `binaries` added (zip entry name, file), replacing entries of
/// the same name; every other entry is copied unchanged.
pub fn add_binaries(fmu: &Path, binaries: &[(String, PathBuf)]) -> Result {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", fmu.display());
    let mut source = zip::ZipArchive::new(fs::File::open(fmu).map_err(|e| err(&e))?).map_err(|e| err(&e))?;
    let partial = fmu.with_extension("fmu.partial");
    let mut zip = zip::ZipWriter::new(fs::File::create(&partial).map_err(|e| err(&e))?);
    let replaced: HashSet<&str> = binaries.iter().map(|(name, _)| name.as_str()).collect();
    for i in 0..source.len() {
        let entry = source.by_index_raw(i).map_err(|e| err(&e))?;
        if !replaced.contains(entry.name()) {
            zip.raw_copy_file(entry).map_err(|e| err(&e))?;
        }
    }
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, file) in binaries {
        let bytes = fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
        zip.start_file(name.as_str(), options).map_err(|e| err(&e))?;
        zip.write_all(&bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    fs::rename(&partial, fmu).map_err(|e| err(&e))?;
    Ok(())
}

/// The binaries of the other platforms (darwin64 too if `darwin`) for each FMU of `fmus`: (zip
/// entry, file) per FMU, in order. One build per target triple, so std is built once per
/// triple and profile.
pub fn platform_binaries(fmus: &[(&str, &str)], profile: Profile, darwin: bool) -> Result<Vec<Vec<(String, PathBuf)>>> {
    let entry = |identifier: &str, platform: &Platform| {
        format!("binaries/{}/{identifier}.{}", platform.folder, platform.extension)
    };
    let mut binaries = vec![Vec::new(); fmus.len()];
    for platform in [WIN64, LINUX_AARCH64] {
        for ((fmu, path), (_, identifier)) in
            binaries.iter_mut().zip(build_libraries(fmus, &platform, profile)?).zip(fmus)
        {
            fmu.push((entry(identifier, &platform), path));
        }
    }
    if !darwin {
        return Ok(binaries);
    }
    let x86_64 = build_libraries(fmus, &DARWIN_X86_64, profile)?;
    let arm64 = build_libraries(fmus, &DARWIN_ARM64, profile)?;
    let dir = target_dir().join("universal-apple-darwin").join(profile.name());
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    for (i, (_, identifier)) in fmus.iter().enumerate() {
        let universal = universal_dylib(&x86_64[i], &arm64[i], &dir.join(format!("{identifier}.dylib")))?;
        binaries[i].push((entry(identifier, &DARWIN_X86_64), universal));
    }
    Ok(binaries)
}

/// Adds the binaries of the other platforms (darwin64 too if `darwin`), built with `profile`,
/// to the FMUs at `paths` (one per entry of `fmus`, the linux64 ones from `cargo xtask fmu`).
fn add_platforms(fmus: &[(&str, &str)], paths: &[PathBuf], profile: Profile, darwin: bool) -> Result {
    for (fmu, binaries) in paths.iter().zip(platform_binaries(fmus, profile, darwin)?) {
        let folders: Vec<&str> = binaries.iter().filter_map(|(entry, _)| entry.split('/').nth(1)).collect();
        add_binaries(fmu, &binaries)?;
        println!("xtask: added {} to {}", folders.join(", "), fmu.display());
    }
    Ok(())
}

/// Every FMU of `fmus` (package, model identifier) in fmus/ with the binaries of every
/// platform, built for shipping (`release`).
pub fn dist(fmus: &[(&str, &str)]) -> Result {
    cross_toolchain()?;
    add_platforms(fmus, &super::fmu()?, Profile::Release, true)
}

/// `cargo xtask dist | dist-lib <package> <identifier> <triple> | test-platforms`.
pub fn command(args: &[String], fmus: &[(&str, &str)]) -> Result {
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["dist"] => dist(fmus),
        // On the FMUs that `cargo xtask fmu` (or `test`) left in fmus/: not built again, as
        // building them rebuilds every library.
        ["test-platforms"] => test_packaged(fmus),
        ["dist-lib", package, identifier, triple] => {
            let platform = [WIN64, LINUX_AARCH64, DARWIN_X86_64, DARWIN_ARM64]
                .into_iter()
                .find(|p| p.triple == triple)
                .ok_or_else(|| format!("dist-lib: no platform {triple}"))?;
            cross_toolchain()?;
            println!("{}", build_libraries(&[(package, identifier)], &platform, Profile::Release)?[0].display());
            Ok(())
        }
        _ => {
            Err("usage: cargo xtask dist | dist-lib <package> <model identifier> <target triple> | test-platforms"
                .into())
        }
    }
}

/// `test_platforms` on the FMUs in fmus/.
fn test_packaged(fmus: &[(&str, &str)]) -> Result {
    let packaged: Vec<PathBuf> = fmus.iter().map(|(_, id)| root().join(format!("fmus/{id}.fmu"))).collect();
    match packaged.iter().find(|p| !p.is_file()) {
        Some(missing) => Err(format!("no {}: run cargo xtask fmu first", missing.display())),
        None => test_platforms(fmus, &packaged),
    }
}

/// Runs aarch64 Linux programs on this machine: qemu, with the program started by the dynamic
/// loader of Debian's cross glibc (libc6-arm64-cross) and its libraries, so that no path is
/// translated: `qemu -L /usr/aarch64-linux-gnu` was seen to hang with the Rust test programs
/// (issue 13), and libc6:arm64 at / would need `dpkg --add-architecture arm64`, which
/// upgrades the host's libc6.
pub const AARCH64_RUNNER: &str =
    "qemu-aarch64-static /usr/aarch64-linux-gnu/lib/ld-linux-aarch64.so.1 --library-path /usr/aarch64-linux-gnu/lib";

/// wine64 with a prefix of its own (in the target directory, not ~/.wine) and the test shim
/// for bcryptprimitives.dll on its DLL path (see tests/support/wine/bcryptprimitives.c).
fn wine(cmd: &mut Command) -> Result {
    let dir = target_dir().join("wine");
    let shim = dir.join("bcryptprimitives.dll");
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    run(Command::new("x86_64-w64-mingw32-gcc")
        .args(["-shared", "-O2", "-o"])
        .arg(&shim)
        .arg(root().join("tests/support/wine/bcryptprimitives.c"))
        .arg(root().join("tests/support/wine/bcryptprimitives.def"))
        .arg("-ladvapi32"))?;
    cmd.env("WINEPREFIX", dir.join("prefix"))
        .env("WINEPATH", &dir)
        .env("WINEDEBUG", "-all")
        .env("WINEDLLOVERRIDES", "bcryptprimitives=n");
    Ok(())
}

const WINE: &str = "/usr/lib/wine/wine64";

/// The crate of what every runnable platform runs: the C-ABI tests and the driver.
pub const PLATFORM_TESTS: &str = "platform-tests";
/// Its driver: any FMU's binary through the C ABI, its outputs printed for comparison.
const DRIVER: &str = "fmu_driver";

/// What the driver does with each FMU (by model identifier): its scenarios, as
/// platform-tests/src/fmu_driver.rs reads them. Each moves the outputs through their range
/// (the generator: every signal at once; the path follower: a weaving vehicle at 20 m/s), so
/// that a platform's arithmetic that differs shows in the numbers.
fn driver_scenarios(identifier: &str) -> Result<&'static [&'static str]> {
    Ok(match identifier {
        "OscillatablePackChassis" => &[
            // A 0.02 rad step at 0.5 s, 4 s in all: the transient and the steady state.
            "--scenario",
            "step",
            "400",
            "delta=step:0.02:0.5",
            // A 0.01 rad sine of 0.7 Hz for 6 s: the pack's resonance region.
            "--scenario",
            "sine",
            "600",
            "delta=sine:0.01:0.7",
        ],
        "SteeringGenerator" => &[
            "--scenario",
            "signals",
            "600",
            "stepAmplitude=0.02",
            "rampAmplitude=0.01",
            "sineAmplitude=0.01",
            "sineFrequency=0.7",
            "chirpAmplitude=0.005",
            "chirpDuration=4",
            "sineWithDwellAmplitude=1.5",
        ],
        "PathFollower" => &[
            "--scenario",
            "weave",
            "600",
            "x=ramp:20",
            "vx=20",
            "y=sine:0.3:0.5",
            "yaw=sine:0.02:0.5",
            "yawRate=sine:0.06:0.5",
        ],
        other => return Err(format!("dist.rs's driver_scenarios has no scenario for the FMU {other}")),
    })
}

/// The platform tests (see the README's platform table), for the FMUs at `packaged` (one per
/// entry of `fmus`, from `cargo xtask fmu`): copies of them in the target directory get the
/// other platforms' binaries, built with the `tests` profile (fmus/ stays what `cargo xtask
/// fmu` made); the C-ABI tests compiled for win64 run under wine and for aarch64 under qemu,
/// the driver runs each FMU through each runnable binary, and the binary checks run on every
/// FMU copy, darwin64's included.
pub fn test_platforms(fmus: &[(&str, &str)], packaged: &[PathBuf]) -> Result {
    cross_toolchain()?;
    let profile = Profile::Tests;
    let copies = target_dir().join("platform-fmus");
    fs::create_dir_all(&copies).map_err(|e| e.to_string())?;
    let mut paths = Vec::new();
    for fmu in packaged {
        let copy = copies.join(fmu.file_name().ok_or("an FMU path without a file name")?);
        fs::copy(fmu, &copy).map_err(|e| format!("{} to {}: {e}", fmu.display(), copy.display()))?;
        paths.push(copy);
    }
    add_platforms(fmus, &paths, profile, true)?;

    // Per FMU: its model description, its binaries as the driver loads them, its numbers.
    let extracted = target_dir().join("platform-binaries");
    let _ = fs::remove_dir_all(&extracted);
    let numbers = target_dir().join("platform-numbers");
    let _ = fs::remove_dir_all(&numbers);
    // The FMUs as (copy, model identifier).
    let tested: Vec<(&PathBuf, &str)> = paths.iter().zip(fmus.iter().map(|f| f.1)).collect();
    let entry = |(fmu, identifier): (&PathBuf, &str), name: &str| -> Result<PathBuf> {
        let mut archive =
            zip::ZipArchive::new(fs::File::open(fmu).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        archive
            .by_name(name)
            .map_err(|e| format!("{name}: {e}"))?
            .read_to_end(&mut bytes)
            .map_err(|e| e.to_string())?;
        let path = extracted.join(identifier).join(name);
        fs::create_dir_all(path.parent().expect("a folder")).map_err(|e| e.to_string())?;
        fs::write(&path, bytes).map_err(|e| e.to_string())?;
        Ok(path)
    };
    // Runs `driver` (with the runner's words before it, if any) on every FMU's binary of
    // `folder`, its output in <numbers>/<identifier>/<folder>.txt.
    let drive = |driver: &[&std::ffi::OsStr], folder: &str, ext: &str, env: &dyn Fn(&mut Command) -> Result| {
        for &fmu in &tested {
            let mut cmd = Command::new(driver[0]);
            cmd.args(&driver[1..])
                .arg(entry(fmu, &format!("binaries/{folder}/{}.{ext}", fmu.1))?)
                .arg(entry(fmu, "modelDescription.xml")?)
                .args(driver_scenarios(fmu.1)?);
            env(&mut cmd)?;
            let out = output(&mut cmd)?;
            let dir = numbers.join(fmu.1);
            fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
            fs::write(dir.join(format!("{folder}.txt")), out).map_err(|e| e.to_string())?;
        }
        Ok::<_, String>(())
    };

    // The host's programs (the driver and platform_binaries) with the features of `cargo test
    // --workspace`, so they are the ones the test command has just built: the chassis is also a
    // cdylib, whose file name does not carry its feature set, so building it with any other
    // set compiles it again (measured: twice, 76 s, with `-p` for each program). The driver is
    // the bin that platform-tests' c_abi is built with.
    let host_tests = || {
        let mut cmd = super::cargo();
        cmd.args(["test", "--workspace", "--profile", profile.name()]);
        cmd
    };
    run(host_tests().args(["--no-run", "--test", "c_abi", "--test", "platform_binaries"]))?;

    // The linux64 numbers: the driver and the FMUs' own binaries, on this machine.
    let host_driver = target_dir().join(profile.name()).join(DRIVER);
    drive(&[host_driver.as_os_str()], "linux64", "so", &|_| Ok(()))?;

    // win64 under wine, aarch64 Linux under qemu: the driver through every packaged binary,
    // then the C-ABI tests. Both from platform-tests/, whose dependencies are only what they
    // need: the root crate's dev-dependencies are never compiled for these triples. c_abi and
    // unwinding in one cargo run, both with the panic hook (c_abi never steers at its
    // trigger), so the chassis is compiled once for the tests and the driver; the packaged
    // binaries have no hook. The aarch64 test programs link against the cross glibc (not
    // zig's 2.17 stubs), whose loader the qemu runner starts.
    let hook = ["-p", PLATFORM_TESTS, "--features", "panic-hook"];
    for platform in [WIN64, aarch64_test_platform()] {
        let mut driver = cargo_build(&platform, "build", profile)?;
        driver.args(hook).args(["--bin", DRIVER]);
        run_build(&mut driver)?;
        let exe = if platform.extension == "dll" { format!("{DRIVER}.exe") } else { DRIVER.to_owned() };
        let driver = target_dir().join(platform.triple).join(profile.name()).join(exe);
        let mut words: Vec<&std::ffi::OsStr> = runner(&platform).split_whitespace().map(std::ffi::OsStr::new).collect();
        words.push(driver.as_os_str());
        drive(&words, platform.folder, platform.extension, &|cmd| emulator_env(&platform, cmd))?;

        let mut tests = cargo_build(&platform, "test", profile)?;
        tests
            .args(hook)
            .args(["--test", "c_abi", "--test", "unwinding"])
            .env(format!("CARGO_TARGET_{}_RUNNER", env_name(platform.triple)), runner(&platform));
        emulator_env(&platform, &mut tests)?;
        run_build(&mut tests)?;
    }

    // The binaries of every FMU, and its numbers of every platform against linux64: the test
    // program is the one the workspace's tests built.
    for (fmu, identifier) in tested {
        run(host_tests()
            .args(["--test", "platform_binaries", "--", "--include-ignored", "--show-output"])
            .env("DIST_FMU", fmu)
            .env("DIST_MODEL_IDENTIFIER", identifier)
            .env("PLATFORM_NUMBERS", numbers.join(identifier)))?;
    }
    Ok(())
}

/// How this machine runs a program of `platform`, as Cargo's runner: wine or qemu.
fn runner(platform: &Platform) -> &'static str {
    if platform.triple == WIN64.triple {
        WINE
    } else {
        AARCH64_RUNNER
    }
}

/// The environment the runner of `platform` needs: wine's prefix and DLL shim.
fn emulator_env(platform: &Platform, cmd: &mut Command) -> Result {
    if platform.triple == WIN64.triple {
        wine(cmd)?;
    }
    Ok(())
}

/// aarch64 Linux for the test programs: plain cargo with Debian's cross gcc as linker (its
/// glibc is what the qemu runner provides), not zig.
fn aarch64_test_platform() -> Platform {
    Platform { linker: Linker::Gcc("aarch64-linux-gnu-gcc"), ..LINUX_AARCH64 }
}

/// The link shim of the PE and Mach-O builds: what main.rs's shim does for ELF, for the export
/// lists of these formats. rustc lists every `#[no_mangle]` function of the crate graph as an
/// export of a cdylib, also fmi-sys's `callback_log`; `-Wl,--exclude-libs,ALL` (build.rs) hides
/// it in ELF only (GNU ld does not apply it to a .def file; ld64 does not know it). So the
/// symbols that static archives on the command line define are dropped from the export list:
/// the `.def` file (PE) or the `-exported_symbols_list` (Mach-O). Mach-O also gets its install
/// name here.
pub fn link_shim(real_var: &std::ffi::OsStr) -> Result<ExitCode> {
    let real =
        std::env::var_os(real_var).ok_or_else(|| format!("link shim: {} is not set", real_var.to_string_lossy()))?;
    let mut args = Vec::new();
    let mut responses = false;
    for arg in std::env::args_os().skip(1) {
        let arg = arg.into_string().map_err(|a| format!("link shim: argument {a:?} is not UTF-8"))?;
        match arg.strip_prefix('@').map(fs::read_to_string) {
            Some(Ok(text)) => {
                responses = true;
                args.extend(text.lines().map(super::unescape_response_line));
            }
            _ => args.push(arg),
        }
    }
    let in_archives = archive_symbols(&args)?;
    // XTASK_DIST_LINK_LOG=<file>: the link command and the archive symbols as the shim saw them
    // (and <file>.after: as it passes them on), for when an export list comes out wrong.
    if let Some(log) = std::env::var_os("XTASK_DIST_LINK_LOG") {
        let mut names: Vec<&String> = in_archives.iter().collect();
        names.sort();
        let _ = fs::write(log, format!("{args:#?}\n{names:#?}\n"));
    }
    let macho = args.iter().position(|a| a.contains("-exported_symbols_list"));
    // rustc passes the .def file as `-Wl,<file>`.
    let def_file = |a: &String| a.strip_prefix("-Wl,").unwrap_or(a).to_owned();
    let def = args.iter().position(|a| a.ends_with(".def") && Path::new(&def_file(a)).is_file());
    if let Some(i) = macho {
        // `-Wl,-exported_symbols_list,<file>`, or the file in the next argument (`-Wl,<file>`).
        let (at, prefix, file) = match args[i].split_once("-exported_symbols_list,") {
            Some((p, f)) => (i, format!("{p}-exported_symbols_list,"), f.to_owned()),
            None => {
                let next = args.get(i + 1).ok_or("link shim: -exported_symbols_list without a file")?;
                let (p, f) =
                    next.split_once("-Wl,").map_or((String::new(), next.clone()), |(_, f)| ("-Wl,".into(), f.into()));
                (i + 1, p, f)
            }
        };
        args[at] = format!("{prefix}{}", filter_list(Path::new(&file), &in_archives, "exported")?);
        args = ld64_args(&args)?;
    } else if let Some(i) = def {
        let prefix = if args[i].starts_with("-Wl,") { "-Wl," } else { "" };
        args[i] = format!("{prefix}{}", filter_list(Path::new(&def_file(&args[i])), &in_archives, "def")?);
    }
    if let Some(log) = std::env::var_os("XTASK_DIST_LINK_LOG") {
        let lists: Vec<String> = args
            .iter()
            .filter(|a| a.contains(".filtered."))
            .filter_map(|a| fs::read_to_string(a.strip_prefix("-Wl,").unwrap_or(a)).ok())
            .collect();
        let _ = fs::write(Path::new(&log).with_extension("after"), format!("{args:#?}\n{lists:#?}\n"));
    }
    // A response file only where rustc used one: cargo-zigbuild's `zig cc` wrapper rewrites the
    // arguments that zig's linker lacks (such as -exported_symbols_list) only on its command line.
    super::run_linker(&real, &args, responses)
}

/// The cc-driver command line that rustc writes for an Apple target, as ld64.lld's: `-Wl,`
/// unwrapped, the driver's flags in the linker's words, libc and libm dropped (they are
/// libSystem on macOS, and zig ships libSystem's stubs only), and the install name added.
fn ld64_args(args: &[String]) -> Result<Vec<String>> {
    let libc = std::env::var(DARWIN_LIBC_VAR).map_err(|_| format!("link shim: {DARWIN_LIBC_VAR} is not set"))?;
    // The SDK version stamped into LC_BUILD_VERSION: that of zig's stubs.
    let sdk = fs::read_to_string(Path::new(&libc).join("SDKSettings.json"))
        .ok()
        .and_then(|t| t.split('"').nth(3).map(str::to_owned))
        .unwrap_or_else(|| "11.0".into());
    let mut out = vec!["-L".to_owned(), libc];
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "-dynamiclib" => out.push("-dylib".into()),
            "-nodefaultlibs" | "-lc" | "-lm" => {}
            "-arch" | "-o" | "-L" => {
                out.push(arg.clone());
                out.push(iter.next().ok_or_else(|| format!("link shim: {arg} without a value"))?.clone());
            }
            a if a.starts_with("-mmacosx-version-min=") => {
                let min = &a["-mmacosx-version-min=".len()..];
                out.extend(["-platform_version".into(), "macos".into(), min.to_owned(), sdk.clone()]);
            }
            a if a.contains("--exclude-libs") => {}
            a if a.starts_with("-Wl,") => out.extend(a["-Wl,".len()..].split(',').map(str::to_owned)),
            a if a.starts_with('-') && !a.starts_with("-l") && !a.starts_with("-L") => {
                return Err(format!("link shim: no ld64 equivalent known for the driver flag {a}"));
            }
            _ => out.push(arg.clone()),
        }
    }
    let output = out.iter().position(|a| a == "-o").and_then(|i| out.get(i + 1));
    let file = output.and_then(|o| Path::new(o).file_name()).map(|f| f.to_string_lossy().into_owned());
    let names = std::env::var(INSTALL_NAMES).unwrap_or_default();
    if let Some(name) = names.lines().find_map(|l| l.strip_prefix(file.as_deref()?)?.strip_prefix(' ')) {
        out.extend(["-install_name".into(), name.to_owned()]);
    }
    Ok(out)
}

/// Writes a copy of the export list `file` without the lines that name a symbol of `drop` (the
/// list's lines are one name each; in a .def, indented and quoted, after `EXPORTS`), and
/// returns its path.
fn filter_list(file: &Path, drop: &HashSet<String>, ext: &str) -> Result<String> {
    let text = fs::read_to_string(file).map_err(|e| format!("link shim: {}: {e}", file.display()))?;
    let kept: Vec<&str> = text.lines().filter(|l| !drop.contains(l.trim().trim_matches('"'))).collect();
    let filtered = file.with_extension(format!("filtered.{ext}"));
    fs::write(&filtered, kept.join("\n") + "\n").map_err(|e| format!("link shim: {}: {e}", filtered.display()))?;
    Ok(filtered.display().to_string())
}

/// The symbols defined by the static archives (`.rlib`, `.a`) named on the link command, from
/// their symbol indexes, in any of the formats (GNU, BSD/Darwin, COFF) the `object` crate reads.
fn archive_symbols(args: &[String]) -> Result<HashSet<String>> {
    let mut symbols = HashSet::new();
    let pieces = args.iter().flat_map(|a| match a.strip_prefix("-Wl,") {
        Some(list) => list.split(',').collect::<Vec<_>>(),
        None => vec![a.as_str()],
    });
    for piece in pieces {
        if piece.starts_with('-') || !(piece.ends_with(".rlib") || piece.ends_with(".a")) || !Path::new(piece).is_file()
        {
            continue;
        }
        let data = fs::read(piece).map_err(|e| format!("link shim: {piece}: {e}"))?;
        let archive =
            object::read::archive::ArchiveFile::parse(&*data).map_err(|e| format!("link shim: {piece}: {e}"))?;
        let Some(index) = archive.symbols().map_err(|e| format!("link shim: {piece}: {e}"))? else { continue };
        for symbol in index {
            let symbol = symbol.map_err(|e| format!("link shim: {piece}: {e}"))?;
            symbols.insert(String::from_utf8_lossy(symbol.name()).into_owned());
        }
    }
    Ok(symbols)
}
