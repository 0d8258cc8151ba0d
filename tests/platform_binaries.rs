//! The binaries of every platform in an FMU from `cargo xtask dist` (issue 13), read from the
//! files as each platform's loader reads them: the exports are exactly the standard's fmi2
//! functions (PE export table, ELF .dynsym, Mach-O symbol table), the dependencies are the
//! platform's system libraries only, and the binary is for the right machine and OS version.
//! The macOS binary cannot run here, so these checks are all there is for it.
//!
//! And the numbers: platform-tests/src/fmu_driver.rs through the win64 and aarch64 binaries
//! (run under wine and qemu) agrees with the linux64 binary to 1e-12 relative.
//!
//! Ignored in a plain `cargo test`, whose FMU has the linux64 binary only: `cargo xtask
//! test-platforms` (a step of `cargo xtask test`) builds every FMU's binaries of every platform
//! and runs these with `--include-ignored` on each FMU. DIST_FMU (default
//! fmus/OscillatablePackChassis.fmu) and DIST_MODEL_IDENTIFIER choose the FMU;
//! PLATFORM_NUMBERS is the folder of the driver's outputs for it, one `<platform>.txt` each.

#[path = "support/packaged_fmu.rs"]
#[allow(dead_code)] // its nm-based export check is linux64's; this file reads the exports itself
mod packaged_fmu;

use std::path::PathBuf;

use object::macho;
use object::read::macho::{FatArch, LoadCommandVariant, MachHeader, MachOFatFile32, MachOFile64};
use object::{Architecture, Object, ObjectSymbol};
use packaged_fmu::STANDARD_FUNCTIONS;

fn fmu() -> PathBuf {
    std::env::var_os("DIST_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmus/OscillatablePackChassis.fmu"))
}

fn identifier() -> String {
    std::env::var("DIST_MODEL_IDENTIFIER").unwrap_or_else(|_| "OscillatablePackChassis".into())
}

/// The binary of `folder` in the FMU under test.
fn binary(folder: &str, extension: &str) -> Vec<u8> {
    packaged_fmu::entry(&fmu(), &format!("binaries/{folder}/{}.{extension}", identifier()))
}

fn sorted(mut names: Vec<String>) -> Vec<String> {
    names.sort();
    names
}

fn standard() -> Vec<String> {
    sorted(STANDARD_FUNCTIONS.iter().map(|s| s.to_string()).collect())
}

/// The platform folders; aarch64 Linux in the FMI 3 platform tuple folder (see the README).
const AARCH64_LINUX: &str = "aarch64-linux";

#[test]
#[ignore = "needs the FMU of cargo xtask dist"]
fn every_platform_is_packaged() {
    for (folder, extension) in [("linux64", "so"), ("win64", "dll"), ("darwin64", "dylib"), (AARCH64_LINUX, "so")] {
        assert!(!binary(folder, extension).is_empty(), "{folder} is empty");
    }
}

// ----------------------------------------------------------------------------------------
// win64: PE
// ----------------------------------------------------------------------------------------

/// DLLs of every Windows since 10 (bcryptprimitives.dll: ProcessPrng, imported by Rust's std;
/// api-ms-win-core-synch: WaitOnAddress): no MinGW runtime (libgcc_s, libwinpthread), which a
/// user's machine does not have.
const WINDOWS_SYSTEM_DLLS: [&str; 8] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "advapi32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

#[test]
#[ignore = "needs the FMU of cargo xtask dist"]
fn win64_exports_exactly_the_standard_functions_and_imports_only_windows_dlls() {
    let data = binary("win64", "dll");
    let file = object::read::pe::PeFile64::parse(&*data).expect("a PE32+ file");
    assert_eq!(file.architecture(), Architecture::X86_64);
    let exports = file.exports().expect("a readable export table");
    // An export by ordinal only cannot be found by name: it shows up as a mismatch.
    let names = sorted(
        exports
            .map(|e| match e.expect("an export").name() {
                object::read::NameOrOrdinal::Name(name) => String::from_utf8_lossy(name).into_owned(),
                object::read::NameOrOrdinal::Ordinal(n) => format!("(ordinal {n})"),
            })
            .collect(),
    );
    assert_eq!(names, standard(), "the PE export table");
    let mut dlls: Vec<String> = file
        .imports()
        .expect("a readable import table")
        .map(|i| String::from_utf8_lossy(i.expect("an import").library()).to_ascii_lowercase())
        .collect();
    dlls.sort();
    dlls.dedup();
    println!("win64 imports from {dlls:?}");
    let foreign: Vec<&String> = dlls.iter().filter(|d| !WINDOWS_SYSTEM_DLLS.contains(&d.as_str())).collect();
    assert!(foreign.is_empty(), "the DLL needs DLLs a Windows machine does not have: {foreign:?}");
}

// ----------------------------------------------------------------------------------------
// aarch64 Linux: ELF
// ----------------------------------------------------------------------------------------

const AARCH64_ALLOWED_NEEDED: [&str; 6] =
    ["libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "libgcc_s.so.1", "ld-linux-aarch64.so.1"];

#[test]
#[ignore = "needs the FMU of cargo xtask dist"]
fn aarch64_exports_exactly_the_standard_functions_and_needs_glibc_2_17_at_most() {
    use object::elf;
    use object::read::elf::{FileHeader, Sym};
    let data = binary(AARCH64_LINUX, "so");
    let header = elf::FileHeader64::<object::Endianness>::parse(&*data).expect("an ELF64 file");
    let endian = header.endian().unwrap();
    assert_eq!(header.e_machine(endian), elf::EM_AARCH64, "an aarch64 binary");
    let sections = header.sections(endian, &*data).unwrap();

    let symbols = sections.symbols(endian, &*data, elf::SHT_DYNSYM).expect("a .dynsym");
    let exported = symbols
        .iter()
        .filter(|s| !s.is_undefined(endian) && s.st_bind() == elf::STB_GLOBAL && s.st_type() == elf::STT_FUNC)
        .map(|s| String::from_utf8_lossy(s.name(endian, symbols.strings()).unwrap()).into_owned())
        .collect();
    assert_eq!(sorted(exported), standard(), ".dynsym's defined global functions");

    let table = sections.dynamic_table(endian, &*data).expect("a dynamic section");
    let needed: Vec<String> = table
        .iter()
        .filter(|d| d.tag == elf::DT_NEEDED)
        .map(|d| String::from_utf8_lossy(table.string(d).unwrap()).into_owned())
        .collect();
    println!("aarch64 NEEDED {needed:?}");
    assert!(needed.iter().all(|n| AARCH64_ALLOWED_NEEDED.contains(&n.as_str())), "NEEDED {needed:?}");

    // Every version the loader must find is listed in SHT_GNU_VERNEED.
    let mut versions = Vec::new();
    if let Some((mut needs, link)) = sections.gnu_verneed(endian, &*data).unwrap() {
        let strings = sections.strings(endian, &*data, link).unwrap();
        while let Some((_, mut auxes)) = needs.next().unwrap() {
            while let Some(aux) = auxes.next().unwrap() {
                versions.push(String::from_utf8_lossy(aux.name(endian, strings).unwrap()).into_owned());
            }
        }
    }
    let glibc: Vec<(u32, u32)> = versions
        .iter()
        .filter_map(|v| {
            let mut parts = v.strip_prefix("GLIBC_")?.split('.');
            Some((parts.next()?.parse().ok()?, parts.next()?.parse().ok()?))
        })
        .collect();
    println!("aarch64 symbol versions {versions:?}");
    assert!(!glibc.is_empty(), "no GLIBC_ version at all: not linked against glibc?");
    assert!(glibc.iter().all(|&v| v <= (2, 17)), "needs a glibc newer than 2.17: {versions:?}");
}

// ----------------------------------------------------------------------------------------
// darwin64: one universal Mach-O of x86_64 and arm64
// ----------------------------------------------------------------------------------------

/// What the macOS loader reads of one architecture of the dylib.
#[derive(Debug, Default)]
struct MachO {
    install_name: String,
    dylibs: Vec<String>,
    min_os: Option<(u16, u8)>,
    signed: bool,
    exports: Vec<String>,
}

fn macho(data: &[u8]) -> MachO {
    let file = MachOFile64::<object::Endianness>::parse(data).expect("a 64-bit Mach-O");
    assert_eq!(file.macho_header().filetype(file.endian()), macho::MH_DYLIB, "a dylib");
    let endian = file.endian();
    let mut out = MachO::default();
    let mut commands = file.macho_load_commands().unwrap();
    while let Some(command) = commands.next().unwrap() {
        let string = |name| String::from_utf8_lossy(command.string(endian, name).unwrap()).into_owned();
        match command.variant().unwrap() {
            LoadCommandVariant::IdDylib(d) => out.install_name = string(d.dylib.name),
            LoadCommandVariant::Dylib(d) => out.dylibs.push(string(d.dylib.name)),
            LoadCommandVariant::BuildVersion(b, _) => {
                let v = b.minos.get(endian);
                out.min_os = Some((v.major(), v.minor()));
            }
            LoadCommandVariant::VersionMin(v) => {
                let v = v.version.get(endian);
                out.min_os = Some((v.major(), v.minor()));
            }
            LoadCommandVariant::LinkeditData(_) if command.cmd() == macho::LC_CODE_SIGNATURE => out.signed = true,
            _ => {}
        }
    }
    // Mach-O prefixes C names with an underscore.
    out.exports = sorted(
        file.symbols()
            .filter(|s| s.is_global() && s.is_definition())
            .map(|s| s.name().unwrap().trim_start_matches('_').to_owned())
            .collect(),
    );
    out
}

#[test]
#[ignore = "needs the FMU of cargo xtask dist"]
fn darwin64_is_universal_and_each_half_loads_on_its_oldest_macos() {
    let data = binary("darwin64", "dylib");
    let fat = MachOFatFile32::parse(&*data).expect("a universal (fat) Mach-O");
    let mut architectures = Vec::new();
    for arch in fat.arches() {
        let (architecture, min) = match arch.architecture() {
            Architecture::X86_64 => ("x86_64", (10, 12)),
            Architecture::Aarch64 => ("arm64", (11, 0)),
            other => panic!("an unexpected architecture {other:?} in the universal dylib"),
        };
        architectures.push(architecture);
        let m = macho(arch.data(&*data).unwrap());
        println!("darwin64 {architecture}: {m:?}");
        assert_eq!(m.exports, standard(), "{architecture}: the exported symbols");
        assert_eq!(m.install_name, format!("@rpath/{}.dylib", identifier()), "{architecture}: LC_ID_DYLIB");
        assert_eq!(m.dylibs, ["/usr/lib/libSystem.B.dylib"], "{architecture}: dependencies beyond libSystem");
        assert_eq!(m.min_os, Some(min), "{architecture}: the minimum macOS");
        // macOS on Apple Silicon refuses to map unsigned code; the linker's ad-hoc signature
        // is enough for a library that is not notarised.
        assert!(m.signed || architecture == "x86_64", "{architecture}: no LC_CODE_SIGNATURE");
    }
    architectures.sort();
    assert_eq!(architectures, ["arm64", "x86_64"]);
}

// ----------------------------------------------------------------------------------------
// The numbers of every runnable platform against linux64
// ----------------------------------------------------------------------------------------

/// The relative agreement required: far above the last bit (2.2e-16) of the outputs, far
/// below any difference the model could show (an output that is off by one step of a
/// different integrator differs at 1e-6 and more). Different libm implementations (glibc
/// aarch64, msvcrt) of sin/exp may differ in the last bit.
const RELATIVE: f64 = 1e-12;

fn numbers(platform: &str) -> Vec<(String, Vec<f64>)> {
    let dir =
        PathBuf::from(std::env::var_os("PLATFORM_NUMBERS").expect("PLATFORM_NUMBERS: run cargo xtask test-platforms"));
    let path = dir.join(format!("{platform}.txt"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let mut fields = l.split_whitespace();
            let scenario = fields.next().expect("a scenario").to_owned();
            (scenario, fields.map(|v| v.parse().unwrap_or_else(|e| panic!("{v}: {e}"))).collect())
        })
        .collect()
}

#[test]
#[ignore = "needs cargo xtask test-platforms"]
fn driver_outputs_agree_with_linux64_on_every_runnable_platform() {
    let reference = numbers("linux64");
    // Outputs that never move would agree with those of any binary that loads.
    assert!(!reference.is_empty(), "linux64: no communication points");
    let moves = |c: usize| reference.iter().any(|(_, v)| v[c] != reference[0].1[c]);
    assert!((0..reference[0].1.len()).any(moves), "linux64: no output moves in any scenario");
    for platform in ["win64", AARCH64_LINUX] {
        let other = numbers(platform);
        assert_eq!(other.len(), reference.len(), "{platform}: a different number of communication points");
        let (mut worst, mut identical, mut count) = (0.0f64, 0usize, 0usize);
        for ((s, a), (t, b)) in reference.iter().zip(&other) {
            assert_eq!(s, t);
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(b) {
                assert!(x.is_finite() && y.is_finite(), "{platform}: {x} vs {y}");
                let scale = x.abs().max(y.abs());
                let relative = if scale == 0.0 { 0.0 } else { (x - y).abs() / scale };
                assert!(relative <= RELATIVE, "{platform} {s}: {y} against linux64's {x}, relative {relative:e}");
                worst = worst.max(relative);
                identical += (x.to_bits() == y.to_bits()) as usize;
                count += 1;
            }
        }
        println!(
            "{} {platform}: {count} numbers, {identical} bit-identical to linux64, largest relative difference {worst:e}",
            identifier()
        );
    }
}
