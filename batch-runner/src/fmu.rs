//! An FMU file: extracted to a folder of its own, its model description read (the variables'
//! names, value references, types, causality and start values), its binary loaded once.

use std::collections::HashMap;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::ffi::{Api, Instance};
use crate::Error;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VariableType {
    pub fn name(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
            VariableType::String => "String",
            VariableType::Enumeration => "Enumeration",
        }
    }
}

/// One ScalarVariable of the model description.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub kind: VariableType,
    pub causality: String,
    pub variability: String,
    /// The start attribute as written in the XML, if any.
    pub start: Option<String>,
}

/// What the runner needs of modelDescription.xml.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    /// CoSimulation's modelIdentifier: the binary's file name without extension.
    pub model_identifier: String,
    pub can_handle_variable_step_size: bool,
    pub variables: Vec<Variable>,
}

fn attributes(element: &BytesStart) -> Result<HashMap<String, String>, Error> {
    let mut out = HashMap::new();
    for a in element.attributes() {
        let a = a.map_err(|e| Error::ModelDescription(format!("bad attribute: {e}")))?;
        let value = a.unescape_value().map_err(|e| Error::ModelDescription(format!("bad attribute value: {e}")))?;
        out.insert(String::from_utf8_lossy(a.key.as_ref()).into_owned(), value.into_owned());
    }
    Ok(out)
}

fn required(attrs: &HashMap<String, String>, element: &str, name: &str) -> Result<String, Error> {
    attrs.get(name).cloned().ok_or_else(|| Error::ModelDescription(format!("<{element}> has no {name} attribute")))
}

impl ModelDescription {
    pub fn parse(xml: &str) -> Result<ModelDescription, Error> {
        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription {
            fmi_version: String::new(),
            model_name: String::new(),
            guid: String::new(),
            model_identifier: String::new(),
            can_handle_variable_step_size: false,
            variables: Vec::new(),
        };
        let mut seen_root = false;
        let mut co_simulation = false;
        // The ScalarVariable being read: its attributes wait for the type element inside it.
        let mut open: Option<HashMap<String, String>> = None;
        loop {
            let event =
                reader.read_event().map_err(|e| Error::ModelDescription(format!("not well-formed XML: {e}")))?;
            let (element, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) if e.name().as_ref() == b"ScalarVariable" && open.is_some() => {
                    let attrs = open.take().unwrap_or_default();
                    return Err(Error::ModelDescription(format!(
                        "ScalarVariable {:?} has no type element",
                        attrs.get("name").map(String::as_str).unwrap_or("?")
                    )));
                }
                Event::Eof => break,
                _ => continue,
            };
            match element.name().as_ref() {
                b"fmiModelDescription" => {
                    let attrs = attributes(element)?;
                    md.fmi_version = required(&attrs, "fmiModelDescription", "fmiVersion")?;
                    md.guid = required(&attrs, "fmiModelDescription", "guid")?;
                    md.model_name = attrs.get("modelName").cloned().unwrap_or_default();
                    seen_root = true;
                }
                b"CoSimulation" => {
                    let attrs = attributes(element)?;
                    md.model_identifier = required(&attrs, "CoSimulation", "modelIdentifier")?;
                    md.can_handle_variable_step_size =
                        attrs.get("canHandleVariableCommunicationStepSize").is_some_and(|v| v == "true");
                    co_simulation = true;
                }
                b"ScalarVariable" if !empty => open = Some(attributes(element)?),
                kind @ (b"Real" | b"Integer" | b"Boolean" | b"String" | b"Enumeration") if open.is_some() => {
                    let sv = open.take().expect("checked");
                    let kind = match kind {
                        b"Real" => VariableType::Real,
                        b"Integer" => VariableType::Integer,
                        b"Boolean" => VariableType::Boolean,
                        b"String" => VariableType::String,
                        _ => VariableType::Enumeration,
                    };
                    let name = required(&sv, "ScalarVariable", "name")?;
                    let vr = required(&sv, "ScalarVariable", "valueReference")?;
                    let value_reference = vr.parse().map_err(|_| {
                        Error::ModelDescription(format!("{name}: valueReference {vr:?} is not an unsigned integer"))
                    })?;
                    md.variables.push(Variable {
                        name,
                        value_reference,
                        kind,
                        causality: sv.get("causality").cloned().unwrap_or_else(|| "local".into()),
                        variability: sv.get("variability").cloned().unwrap_or_else(|| "continuous".into()),
                        start: attributes(element)?.remove("start"),
                    });
                    if !empty {
                        // Skip to the type element's end (Enumeration items, etc.).
                        reader
                            .read_to_end(element.name())
                            .map_err(|e| Error::ModelDescription(format!("not well-formed XML: {e}")))?;
                    }
                }
                _ => {}
            }
        }
        if !seen_root {
            return Err(Error::ModelDescription("no <fmiModelDescription> element".into()));
        }
        if !md.fmi_version.starts_with("2.") {
            return Err(Error::ModelDescription(format!(
                "fmiVersion is {:?}: this runner imports FMI 2.0 FMUs only",
                md.fmi_version
            )));
        }
        if !co_simulation {
            return Err(Error::NotCoSimulation);
        }
        Ok(md)
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// The folder of binaries/ for this platform (FMI 2.0 section 2.4) and the library suffix.
fn platform() -> (&'static str, &'static str) {
    if cfg!(target_os = "windows") {
        (if cfg!(target_pointer_width = "64") { "win64" } else { "win32" }, "dll")
    } else if cfg!(target_os = "macos") {
        ("darwin64", "dylib")
    } else {
        (if cfg!(target_pointer_width = "64") { "linux64" } else { "linux32" }, "so")
    }
}

/// Percent-encodes what a file URI path may not hold literally (RFC 3986 pchar, plus '/').
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~!$&'()*+,;=:@".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// An extracted FMU, ready to instantiate. The extraction folder is removed on drop.
pub struct Fmu {
    pub model_description: ModelDescription,
    api: Arc<Api>,
    folder: PathBuf,
    resource_uri: String,
    by_name: HashMap<String, usize>,
}

static EXTRACTIONS: AtomicUsize = AtomicUsize::new(0);

fn archive_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Archive(format!("{}: {e}", path.display()))
}

impl Fmu {
    /// Extracts `path` into a new folder under the system's temporary directory.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, Error> {
        Fmu::open_in(path, std::env::temp_dir())
    }

    /// Extracts `path` into a new folder under `parent`.
    pub fn open_in(path: impl AsRef<Path>, parent: impl AsRef<Path>) -> Result<Fmu, Error> {
        let path = path.as_ref();
        let file =
            fs::File::open(path).map_err(|e| Error::Io(format!("cannot open the FMU {}: {e}", path.display())))?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| archive_error(path, e))?;
        let folder = parent.as_ref().join(format!(
            "fmi-batch-{}-{}",
            std::process::id(),
            EXTRACTIONS.fetch_add(1, Ordering::Relaxed)
        ));
        let result = Fmu::extract_and_load(path, &mut archive, &folder);
        if result.is_err() {
            let _ = fs::remove_dir_all(&folder);
        }
        result
    }

    fn extract_and_load(path: &Path, archive: &mut zip::ZipArchive<fs::File>, folder: &Path) -> Result<Fmu, Error> {
        fs::create_dir_all(folder).map_err(|e| Error::Io(format!("cannot create {}: {e}", folder.display())))?;
        for k in 0..archive.len() {
            let mut entry = archive.by_index(k).map_err(|e| archive_error(path, e))?;
            // enclosed_name refuses entries that would land outside the folder ("../", absolute).
            let Some(relative) = entry.enclosed_name() else {
                return Err(archive_error(path, format!("unsafe entry name {:?}", entry.name())));
            };
            let target = folder.join(relative);
            let io_error = |e: io::Error| Error::Io(format!("cannot extract {}: {e}", target.display()));
            if entry.is_dir() {
                fs::create_dir_all(&target).map_err(io_error)?;
                continue;
            }
            if let Some(parent) = target.parent() {
                fs::create_dir_all(parent).map_err(io_error)?;
            }
            let mut out = fs::File::create(&target).map_err(io_error)?;
            io::copy(&mut entry, &mut out).map_err(io_error)?;
        }
        let xml_path = folder.join("modelDescription.xml");
        let xml = fs::read_to_string(&xml_path)
            .map_err(|e| archive_error(path, format!("no readable modelDescription.xml: {e}")))?;
        let model_description = ModelDescription::parse(&xml)?;
        let (platform, suffix) = platform();
        let binary =
            folder.join("binaries").join(platform).join(format!("{}.{suffix}", model_description.model_identifier));
        if !binary.is_file() {
            return Err(archive_error(
                path,
                format!(
                    "no binary for this platform (binaries/{platform}/{}.{suffix})",
                    model_description.model_identifier
                ),
            ));
        }
        let api = Api::load(&binary)?;
        let resources = folder.join("resources");
        let by_name = model_description.variables.iter().enumerate().map(|(k, v)| (v.name.clone(), k)).collect();
        Ok(Fmu { resource_uri: file_uri(&resources), model_description, api, folder: folder.to_path_buf(), by_name })
    }

    pub fn variable(&self, name: &str) -> Result<&Variable, Error> {
        self.by_name
            .get(name)
            .map(|&k| &self.model_description.variables[k])
            .ok_or_else(|| Error::UnknownVariable(name.to_string()))
    }

    /// The variable `name`, which must be of type `kind`.
    pub fn typed(&self, name: &str, kind: VariableType) -> Result<&Variable, Error> {
        let v = self.variable(name)?;
        if v.kind != kind {
            return Err(Error::WrongType { name: name.to_string(), expected: kind.name(), actual: v.kind.name() });
        }
        Ok(v)
    }

    /// A new instance of its own, outside any runner (for single runs and measurements).
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, Error> {
        Instance::new(self.api.clone(), name, &self.model_description.guid, &self.resource_uri, logging_on)
    }

    pub fn folder(&self) -> &Path {
        &self.folder
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.folder);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="x&amp;y" valueReference="3" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="on" valueReference="7" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="8"><Enumeration declaredType="E" start="2"></Enumeration></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn reads_variables_with_types_and_starts() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!((md.guid.as_str(), md.model_identifier.as_str()), ("{g}", "M"));
        assert!(md.can_handle_variable_step_size);
        let names: Vec<_> = md.variables.iter().map(|v| (v.name.as_str(), v.value_reference, v.kind)).collect();
        assert_eq!(
            names,
            [("x&y", 3, VariableType::Real), ("on", 7, VariableType::Boolean), ("mode", 8, VariableType::Enumeration)]
        );
        assert_eq!(md.variable("on").unwrap().start.as_deref(), Some("true"));
        assert_eq!(md.variable("on").unwrap().variability, "fixed");
        assert_eq!(md.variable("x&y").unwrap().causality, "output");
    }

    #[test]
    fn refuses_fmi3_and_model_exchange_only() {
        let fmi3 = XML.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
        assert!(matches!(ModelDescription::parse(&fmi3), Err(Error::ModelDescription(m)) if m.contains("3.0")));
        let me = XML.replace("<CoSimulation", "<ModelExchange");
        assert!(matches!(ModelDescription::parse(&me), Err(Error::NotCoSimulation)));
        assert!(ModelDescription::parse("<a><b></a>").is_err());
    }

    #[test]
    fn file_uri_escapes_spaces() {
        assert_eq!(file_uri(Path::new("/opt/a b/résumé")), "file:///opt/a%20b/r%C3%A9sum%C3%A9");
    }
}
