//! The resource location of fmi2Instantiate: a `file:` URI of the unzipped FMU's resources
//! folder (FMI 2.0 section 2.1.5), percent-encoded, with or without an authority.
#![forbid(unsafe_code)]

use std::path::PathBuf;

/// The folder a resource location names. `file:///a/b%20c`, `file:/a/b` and
/// `file://localhost/a/b` are understood; another authority (a remote host) or scheme is
/// refused with the reason, as is an escape that is not valid UTF-8.
pub fn folder(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .or_else(|| uri.strip_prefix("FILE:"))
        .ok_or_else(|| format!("the resource location {uri:?} is not a file: URI"))?;
    let path = match rest.strip_prefix("//") {
        Some(with_authority) => {
            let slash = with_authority.find('/').unwrap_or(with_authority.len());
            let (authority, path) = with_authority.split_at(slash);
            if !(authority.is_empty() || authority.eq_ignore_ascii_case("localhost")) {
                return Err(format!(
                    "the resource location {uri:?} names the host {authority:?}; only local files can be read"
                ));
            }
            path
        }
        None => rest,
    };
    let decoded =
        percent_decode(path).ok_or_else(|| format!("the resource location {uri:?} has an invalid %-escape"))?;
    Ok(PathBuf::from(windows_drive(&decoded).unwrap_or(decoded)))
}

/// `/C:/dir` is the Windows path `C:/dir`.
fn windows_drive(path: &str) -> Option<String> {
    let b = path.as_bytes();
    (cfg!(windows) && b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':')
        .then(|| path[1..].to_owned())
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forms_importers_pass_are_decoded() {
        assert_eq!(folder("file:///opt/fmu/resources").unwrap(), PathBuf::from("/opt/fmu/resources"));
        assert_eq!(folder("file:/opt/fmu/resources/").unwrap(), PathBuf::from("/opt/fmu/resources/"));
        assert_eq!(folder("file://localhost/opt/a").unwrap(), PathBuf::from("/opt/a"));
        assert_eq!(folder("file:///opt/my%20fmu/r%C3%A9sources").unwrap(), PathBuf::from("/opt/my fmu/résources"));
        assert_eq!(folder("file:///opt/100%25").unwrap(), PathBuf::from("/opt/100%"));
    }

    #[test]
    fn what_cannot_be_read_is_refused_with_the_reason() {
        assert!(folder("http://example.org/r").unwrap_err().contains("not a file: URI"));
        assert!(folder("file://server/share/r").unwrap_err().contains("host"));
        assert!(folder("file:///opt/%zz").unwrap_err().contains("%-escape"));
        assert!(folder("file:///opt/%2").unwrap_err().contains("%-escape"));
        assert!(folder("file:///opt/%ff").unwrap_err().contains("%-escape"), "not UTF-8");
        assert!(folder("/opt/plain/path").is_err());
    }
}
