//! The packaged linux64 binary loads on old distributions, not only on the machine that built
//! it: linked against glibc 2.17 (`cargo xtask fmu` builds it with cargo-zigbuild), it needs no
//! glibc symbol version newer than 2.17, no library beyond glibc's own and libgcc_s, and
//! neither text relocations nor a run-time search path. Read from the ELF file itself (dynamic
//! section and symbol versions), as the dynamic loader of the old system would.
//!
//! The binary is the one inside FMU_PATH (default fmus/OscillatablePackChassis.fmu);
//! `PORTABLE_SO=/path/to/lib.so` checks another one, e.g. a plain `cargo build --release`
//! library, which needs GLIBC_2.34 and fails.

use std::collections::BTreeMap;
use std::path::PathBuf;

use object::elf;
use object::read::elf::{FileHeader, Sym};
use object::Endianness;

type Elf = elf::FileHeader64<Endianness>;

/// The newest glibc symbol version the binary may need: glibc 2.17 (CentOS 7, 2014).
const GLIBC_MAX: (u32, u32) = (2, 17);

/// The libraries every glibc system has: glibc's own (the dynamic loader for `__tls_get_addr`)
/// and the unwinder of gcc.
const ALLOWED_NEEDED: [&str; 6] =
    ["libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "libgcc_s.so.1", "ld-linux-x86-64.so.2"];

const ENTRY: &str = "binaries/linux64/OscillatablePackChassis.so";

/// The binary under test, and where it came from.
fn binary() -> (String, Vec<u8>) {
    if let Some(path) = std::env::var_os("PORTABLE_SO") {
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("PORTABLE_SO={}: {e}", path.to_string_lossy()));
        return (path.to_string_lossy().into_owned(), bytes);
    }
    let fmu = std::env::var_os("FMU_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmus/OscillatablePackChassis.fmu"));
    assert!(fmu.exists(), "{} is missing: run `cargo xtask fmu` first", fmu.display());
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).expect("the FMU is a zip archive");
    let mut entry = archive.by_name(ENTRY).unwrap_or_else(|_| panic!("{} has no {ENTRY}", fmu.display()));
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
    (format!("{}:{ENTRY}", fmu.display()), bytes)
}

/// What the dynamic loader reads of the binary.
#[derive(Debug, Default)]
struct Dynamic {
    needed: Vec<String>,
    rpath: Vec<String>,
    runpath: Vec<String>,
    textrel: bool,
    /// Every symbol version the binary requires, with its library and the undefined symbols
    /// that ask for it (none for a version that is required but no symbol uses).
    versions: BTreeMap<(String, String), Vec<String>>,
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn read(data: &[u8]) -> Dynamic {
    let header = Elf::parse(data).expect("an ELF64 file");
    let endian = header.endian().expect("a known byte order");
    assert_eq!(header.e_type(endian), elf::ET_DYN, "a shared object");
    assert_eq!(header.e_machine(endian), elf::EM_X86_64, "an x86_64 binary");
    let sections = header.sections(endian, data).expect("readable section headers");
    let mut dynamic = Dynamic::default();

    let table = sections.dynamic_table(endian, data).expect("a readable dynamic section");
    for d in table.iter() {
        let string = || text(table.string(d).expect("a dynamic string"));
        match d.tag {
            elf::DT_NEEDED => dynamic.needed.push(string()),
            elf::DT_RPATH => dynamic.rpath.push(string()),
            elf::DT_RUNPATH => dynamic.runpath.push(string()),
            elf::DT_TEXTREL => dynamic.textrel = true,
            elf::DT_FLAGS if d.val & elf::DF_TEXTREL.0 != 0 => dynamic.textrel = true,
            _ => {}
        }
    }

    if let Some((mut needs, link)) = sections.gnu_verneed(endian, data).expect("a readable SHT_GNU_VERNEED") {
        let strings = sections.strings(endian, data, link).expect("the version strings");
        while let Some((need, mut auxes)) = needs.next().expect("a version need") {
            let file = text(need.file(endian, strings).expect("a library name"));
            while let Some(aux) = auxes.next().expect("a version") {
                dynamic
                    .versions
                    .entry((file.clone(), text(aux.name(endian, strings).expect("a version name"))))
                    .or_default();
            }
        }
    }
    if let Some(versions) = sections.versions(endian, data).expect("a readable symbol version table") {
        let symbols = sections.symbols(endian, data, elf::SHT_DYNSYM).expect("a readable .dynsym");
        for (index, symbol) in symbols.enumerate() {
            if !symbol.is_undefined(endian) {
                continue;
            }
            let version =
                versions.version(versions.version_index(endian, index).index()).expect("a valid version index");
            if let Some(version) = version {
                let file = version.file().map(text).unwrap_or_default();
                let name = text(symbol.name(endian, symbols.strings()).expect("a symbol name"));
                dynamic.versions.entry((file, text(version.name()))).or_default().push(name);
            }
        }
    }
    dynamic
}

/// `GLIBC_2.3.4` as (2, 3); `None` for a version glibc does not number, such as GLIBC_PRIVATE.
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let mut parts = name.strip_prefix("GLIBC_")?.split('.');
    Some((parts.next()?.parse().ok()?, parts.next()?.parse().ok()?))
}

#[test]
fn needs_no_glibc_newer_than_2_17() {
    let (what, data) = binary();
    let dynamic = read(&data);
    let glibc: Vec<_> = dynamic.versions.iter().filter(|((_, v), _)| v.starts_with("GLIBC_")).collect();
    assert!(!glibc.is_empty(), "{what} requires no GLIBC_ symbol version at all: not a glibc binary?");
    let newest = glibc.iter().filter_map(|((_, v), _)| glibc_version(v)).max().unwrap();
    let mut offending: Vec<_> =
        glibc.iter().filter(|((_, v), _)| glibc_version(v).is_none_or(|n| n > GLIBC_MAX)).collect();
    offending.sort_by_key(|((_, v), _)| glibc_version(v).unwrap_or((u32::MAX, 0)));
    let offending: Vec<String> = offending
        .iter()
        .map(|((file, v), symbols)| {
            format!("{v} ({file}): {}", if symbols.is_empty() { "no symbol".into() } else { symbols.join(", ") })
        })
        .collect();
    println!("{what}: newest glibc symbol version GLIBC_{}.{}", newest.0, newest.1);
    assert!(
        offending.is_empty(),
        "{what} needs glibc symbol versions newer than {}.{}, so it does not load on older systems:\n  {}",
        GLIBC_MAX.0,
        GLIBC_MAX.1,
        offending.join("\n  ")
    );
}

#[test]
fn needs_only_the_libraries_of_every_glibc_system() {
    let (what, data) = binary();
    let dynamic = read(&data);
    println!("{what}: NEEDED {}", dynamic.needed.join(" "));
    assert!(dynamic.needed.iter().any(|n| n == "libc.so.6"), "{what} does not link libc.so.6: {:?}", dynamic.needed);
    let extra: Vec<&String> = dynamic.needed.iter().filter(|n| !ALLOWED_NEEDED.contains(&n.as_str())).collect();
    assert!(
        extra.is_empty(),
        "{what} needs libraries an old system may not have: {extra:?} (allowed: {ALLOWED_NEEDED:?})"
    );
}

#[test]
fn has_no_text_relocations_and_no_search_path() {
    let (what, data) = binary();
    let dynamic = read(&data);
    assert!(!dynamic.textrel, "{what} has text relocations (DT_TEXTREL or DF_TEXTREL): not position-independent code");
    assert!(dynamic.rpath.is_empty(), "{what} has DT_RPATH {:?}", dynamic.rpath);
    assert!(dynamic.runpath.is_empty(), "{what} has DT_RUNPATH {:?}", dynamic.runpath);
}

#[test]
fn version_parsing() {
    assert_eq!(glibc_version("GLIBC_2.2.5"), Some((2, 2)));
    assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
    assert_eq!(glibc_version("GLIBC_2.34"), Some((2, 34)));
    assert_eq!(glibc_version("GLIBC_PRIVATE"), None);
    assert!(glibc_version("GLIBC_2.3.4") < Some(GLIBC_MAX) && glibc_version("GLIBC_2.18") > Some(GLIBC_MAX));
}
