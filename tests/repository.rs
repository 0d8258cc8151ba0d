//! The repository as a reader meets it: no tracked text file names a path of the machine it
//! was written on, and every relative link and anchor of the tracked Markdown files and of
//! each packaged FMU's documentation/index.html leads somewhere.

use std::collections::{BTreeSet, HashMap};
use std::path::{Component, Path, PathBuf};
use std::process::Command;

#[allow(dead_code)]
#[path = "support/packaged_fmu.rs"]
mod packaged_fmu;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The files git tracks, relative to the workspace root.
fn tracked() -> Vec<PathBuf> {
    let out =
        Command::new("git").args(["ls-files", "-z"]).current_dir(root()).output().expect("git runs in the workspace");
    assert!(out.status.success(), "git ls-files: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
        .split(|&b| b == 0)
        .filter(|p| !p.is_empty())
        .map(|p| PathBuf::from(String::from_utf8_lossy(p).as_ref()))
        .collect()
}

/// The file as text, or None for a binary (a NUL byte or not UTF-8).
fn text_of(relative: &Path) -> Option<String> {
    let bytes = std::fs::read(root().join(relative)).ok()?;
    if bytes.contains(&0) {
        return None;
    }
    String::from_utf8(bytes).ok()
}

// ---------------------------------------------------------------------------------------
// Paths of a machine
// ---------------------------------------------------------------------------------------

/// Top-level folders every Unix-like system has, which a document may name (a package's
/// files, a device, a scratch folder), and the placeholders of examples (`/path/to/x`):
/// anything else under / is a path of one machine.
const SYSTEM_FOLDERS: [&str; 14] =
    ["usr", "etc", "bin", "sbin", "lib", "lib64", "opt", "dev", "proc", "sys", "var", "tmp", "path", "nonexistent"];

fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-' | '+' | '/')
}

/// The absolute paths in `text` that name a place of one machine: a path whose first folder
/// is neither a system folder nor one of the repository's own (`concat!(env!(..), "/src/x")`
/// continues a path given elsewhere). A slash that continues a word, a number, a URL or
/// another path (km/h, 1/s, https://host/a, a/b, <target>/release) starts none.
fn machine_paths(text: &str, own: &BTreeSet<String>) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut found = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts = chars[i] == '/'
            && (i == 0
                || !(chars[i - 1].is_alphanumeric()
                    || matches!(
                        chars[i - 1],
                        '_' | '.' | '~' | ':' | '/' | '-' | '$' | '}' | '%' | '\\' | '*' | ')' | '>'
                    )));
        if !starts {
            i += 1;
            continue;
        }
        let end = (i + 1..chars.len()).find(|&j| !is_path_char(chars[j])).unwrap_or(chars.len());
        let path: String = chars[i..end].iter().collect();
        i = end;
        let mut parts = path[1..].split('/');
        let first = parts.next().unwrap_or("");
        let rest: Vec<&str> = parts.filter(|p| !p.is_empty()).collect();
        let named = !first.is_empty() && first.chars().next().is_some_and(|c| c.is_ascii_alphabetic());
        if !named || SYSTEM_FOLDERS.contains(&first) || own.contains(first) {
            continue;
        }
        // One folder name alone is a path only where it is a machine's (a home, a mount);
        // elsewhere it is a unit or an alternative ("N m /rad", "and/or").
        let machine_root = matches!(first, "home" | "root" | "work" | "mnt" | "Users" | "media" | "srv" | "scratch");
        if !rest.is_empty() || machine_root {
            found.push(path);
        }
    }
    found
}

#[test]
fn the_path_finder_tells_machine_paths_from_units_urls_and_system_files() {
    let own: BTreeSet<String> = ["src".to_owned()].into();
    let hits = |t: &str| machine_paths(t, &own);
    // Spelled in two pieces, so that this file itself names no such path.
    let home = format!("/{}/main/README.md", "work");
    assert_eq!(hits(&format!("see {home}")), [home.as_str()]);
    assert_eq!(hits("\"/home/ci/.cargo\" and (/root)"), ["/home/ci/.cargo", "/root"]);
    assert_eq!(hits("logs in /data/logs/run.log"), ["/data/logs/run.log"]);
    assert!(hits("file:///opt/x, /opt/a b, /path/to/lib.so, concat!(d, \"/src/x.rs\")").is_empty());
    assert!(hits("/usr/bin/time -v, /etc/os-release, /dev/null").is_empty());
    assert!(hits("100 km/h, 25 N m/deg, 1/s, a/b, https://host/a/b, x // y, a / b, <t>/release/x").is_empty());
    assert!(hits("${HOME}/x and ~/y and $CARGO_HOME/bin").is_empty());
}

#[test]
fn no_tracked_text_names_a_path_of_a_build_machine() {
    let files = tracked();
    let own: BTreeSet<String> = files
        .iter()
        .filter_map(|f| f.components().next().filter(|_| f.components().count() > 1))
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let mut offenders = Vec::new();
    // .gitignore's leading slash anchors a pattern at the repository's root; this file's own
    // examples are the finder's tests.
    let exempt = |f: &&PathBuf| f.file_name().is_some_and(|n| n == ".gitignore") || *f == Path::new(file!());
    for file in files.iter().filter(|f| !exempt(f)) {
        let Some(text) = text_of(file) else { continue };
        for (n, line) in text.lines().enumerate() {
            for path in machine_paths(line, &own) {
                offenders.push(format!("{}:{}: {path}", file.display(), n + 1));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "paths of one machine in tracked files (name them relative to the repository, or describe them):\n{}",
        offenders.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// Links and anchors
// ---------------------------------------------------------------------------------------

/// `text` without fenced code blocks and inline code, where a link is an example, not a link.
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            out.push('\n');
            continue;
        }
        if !fenced {
            let mut in_code = false;
            out.extend(line.chars().filter(|&c| {
                if c == '`' {
                    in_code = !in_code;
                }
                !in_code && c != '`'
            }));
        }
        out.push('\n');
    }
    out
}

/// The targets of the Markdown links and images of `text`, inline (`[a](t)`, `![a](t)`) and
/// by reference (`[a]: t`), and of its HTML attributes `href` and `src`.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while let Some(k) = text[i..].find("](") {
        let start = i + k + 2;
        let mut depth = 1;
        let mut end = start;
        while end < bytes.len() && depth > 0 {
            match bytes[end] {
                b'(' => depth += 1,
                b')' => depth -= 1,
                b'\n' => break,
                _ => {}
            }
            end += 1;
        }
        if depth == 0 {
            let inside = &text[start..end - 1];
            if let Some(target) = inside.split_whitespace().next() {
                targets.push(target.trim_matches(|c| c == '<' || c == '>').to_owned());
            }
        }
        i = start;
    }
    for line in text.lines() {
        let t = line.trim_start();
        if let (true, Some(k)) = (t.starts_with('['), t.find("]: ")) {
            if let Some(target) = t[k + 3..].split_whitespace().next() {
                targets.push(target.to_owned());
            }
        }
    }
    targets.extend(attribute_values(text, &["href", "src"]));
    targets
}

/// The values of the HTML attributes `names` (double-quoted) in `text`.
fn attribute_values(text: &str, names: &[&str]) -> Vec<String> {
    let mut values = Vec::new();
    for name in names {
        let key = format!("{name}=\"");
        let mut i = 0;
        while let Some(k) = text[i..].find(&key) {
            let start = i + k + key.len();
            let before = text[..i + k].chars().last();
            let Some(len) = text[start..].find('"') else { break };
            if before.is_none_or(|c| c.is_whitespace()) {
                values.push(text[start..start + len].to_owned());
            }
            i = start + len;
        }
    }
    values
}

fn is_external(target: &str) -> bool {
    target.contains("://") || target.starts_with("mailto:") || target.starts_with("data:")
}

/// GitHub's anchor of a heading: lower case, inline markup and punctuation other than `-`
/// and `_` dropped, spaces as hyphens.
fn slug(heading: &str) -> String {
    let mut plain = String::new();
    let mut rest = heading;
    // A link in a heading keeps its text only.
    while let Some(open) = rest.find('[') {
        plain.push_str(&rest[..open]);
        match (rest[open..].find("]("), rest[open..].find(')')) {
            (Some(close), Some(paren)) if close < paren => {
                plain.push_str(&rest[open + 1..open + close]);
                rest = &rest[open + paren + 1..];
            }
            _ => {
                plain.push('[');
                rest = &rest[open + 1..];
            }
        }
    }
    plain.push_str(rest);
    plain
        .trim()
        .to_lowercase()
        .chars()
        .filter(|&c| c.is_alphanumeric() || c == ' ' || c == '-' || c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors a Markdown or HTML file offers: its headings' slugs (a repeated one with -1,
/// -2, ... as GitHub numbers them) and its explicit `id` and `name` attributes.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out: BTreeSet<String> = attribute_values(text, &["id", "name"]).into_iter().collect();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if fenced || hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(line[hashes..].trim().trim_end_matches('#').replace('`', "").as_str());
        let n = seen.entry(base.clone()).or_insert(0);
        out.insert(if *n == 0 { base.clone() } else { format!("{base}-{n}") });
        *n += 1;
    }
    out
}

/// `base` joined with the relative `target`, `..` and `.` resolved; None above the root.
fn join(base: &Path, target: &str) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in base.join(target).components() {
        match c {
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    Some(out)
}

/// What is wrong with each relative link of `text` (a file at `at`, among `files`).
fn broken_links(
    at: &Path,
    text: &str,
    files: &BTreeSet<PathBuf>,
    read: &dyn Fn(&Path) -> Option<String>,
) -> Vec<String> {
    let folders: BTreeSet<PathBuf> = files.iter().flat_map(|f| f.ancestors().skip(1).map(Path::to_path_buf)).collect();
    let mut broken = Vec::new();
    for target in link_targets(&prose(text)) {
        if is_external(&target) || target.is_empty() {
            continue;
        }
        let (path, anchor) = target.split_once('#').map_or((target.as_str(), None), |(p, a)| (p, Some(a)));
        let file = if path.is_empty() {
            at.to_path_buf()
        } else {
            match join(at.parent().unwrap_or(Path::new("")), path) {
                Some(f) => f,
                None => {
                    broken.push(format!("{target}: leads above the root"));
                    continue;
                }
            }
        };
        if !files.contains(&file) && !folders.contains(&file) {
            broken.push(format!("{target}: no such file"));
            continue;
        }
        if let Some(anchor) = anchor {
            let offered = read(&file).map(|t| anchors(&t)).unwrap_or_default();
            if !offered.contains(anchor) {
                broken.push(format!("{target}: {} has no anchor #{anchor}", file.display()));
            }
        }
    }
    broken
}

#[test]
fn the_link_reader_finds_links_and_anchors_as_github_does() {
    let text = "# A `b` (c)!\n## A b c\n## A b c\n<a id=\"x\"></a>\nsee [t](../d/e.md#f \"title\"), ![i](p.png)\n`[no](link)`\n```\n[no](either)\n```\n[r]: q.md\n";
    assert_eq!(link_targets(&prose(text)), ["../d/e.md#f", "p.png", "q.md"]);
    let offered = anchors(text);
    for a in ["a-b-c", "a-b-c-1", "a-b-c-2", "x"] {
        assert!(offered.contains(a), "{a} in {offered:?}");
    }
    let files: BTreeSet<PathBuf> = ["doc/a.md", "doc/p.png", "d/e.md"].iter().map(PathBuf::from).collect();
    let read = |p: &Path| (p == Path::new("d/e.md")).then(|| "## F\n".to_owned());
    assert!(broken_links(Path::new("doc/a.md"), "[x](../d/e.md#f) [y](p.png) [z](../doc)", &files, &read).is_empty());
    assert_eq!(broken_links(Path::new("doc/a.md"), "[x](../d/e.md#g) [y](q.png)", &files, &read).len(), 2);
}

#[test]
fn every_relative_link_and_anchor_of_the_markdown_files_resolves() {
    let files: BTreeSet<PathBuf> = tracked().into_iter().collect();
    let read = |p: &Path| text_of(p);
    let mut broken = Vec::new();
    for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "md")) {
        let text = text_of(file).unwrap_or_default();
        broken.extend(broken_links(file, &text, &files, &read).into_iter().map(|b| format!("{}: {b}", file.display())));
    }
    assert!(broken.is_empty(), "links that lead nowhere:\n{}", broken.join("\n"));
}

#[test]
fn every_link_and_anchor_of_each_fmus_documentation_page_resolves() {
    let fmus = [
        ("FMU_PATH", "fmus/OscillatablePackChassis.fmu"),
        ("STEERING_FMU_PATH", "fmus/SteeringGenerator.fmu"),
        ("DRIVER_FMU_PATH", "fmus/PathFollower.fmu"),
        ("FMU3_PATH", "fmus/fmi3/OscillatablePackChassis.fmu"),
        ("STEERING_FMU3_PATH", "fmus/fmi3/SteeringGenerator.fmu"),
        ("DRIVER_FMU3_PATH", "fmus/fmi3/PathFollower.fmu"),
    ];
    let mut broken = Vec::new();
    for (env, default) in fmus {
        let fmu = packaged_fmu::packaged(env, env!("CARGO_MANIFEST_DIR"), default);
        let archive = zip::ZipArchive::new(std::fs::File::open(&fmu).expect("the FMU opens")).expect("an FMU is a zip");
        let files: BTreeSet<PathBuf> = archive.file_names().map(PathBuf::from).collect();
        let page = Path::new("documentation/index.html");
        let text = String::from_utf8(packaged_fmu::entry(&fmu, "documentation/index.html")).expect("the page is UTF-8");
        let read = |p: &Path| String::from_utf8(packaged_fmu::entry(&fmu, &p.to_string_lossy())).ok();
        broken.extend(broken_links(page, &text, &files, &read).into_iter().map(|b| format!("{}: {b}", fmu.display())));
    }
    assert!(broken.is_empty(), "links of the documentation pages that lead nowhere:\n{}", broken.join("\n"));
}
