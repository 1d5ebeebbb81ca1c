//! Descriptions other than the TOML file: an SSP 1.0 archive (`.ssp`) and a single FMU
//! (`.fmu`). Each is turned into the equivalent TOML description and validated by
//! [`Plan::from_str`], so that every check of a description file applies to it alike.
//!
//! **A single FMU** runs from its `<DefaultExperiment>` (start, else 0; stop, else 1 s; step
//! size, else (stop - start) / 500), as `fmpy simulate` does, and records every output that
//! is not a String.
//!
//! **An SSP archive** is read from its `SystemStructure.ssd`: the components of the
//! top-level system (each an FMU under `resources/` in the archive, instantiated with the
//! component's name, stepped in the order of the `<ssd:Elements>`), their
//! `<ssd:ParameterBindings>` with inline `<ssd:ParameterValues>`/`<ssv:ParameterSet>`, the
//! `<ssd:Connections>` (with an optional `<ssc:LinearTransformation factor offset>`), and
//! the `<ssd:DefaultExperiment startTime stopTime>` with the step size of the OSP annotation
//! `<osp:FixedStepAlgorithm baseStepSize>` (libcosim's). The output connectors of every
//! component are recorded. A binding of a connected input is the start value of something
//! the master sets from its source at initialization anyway, and is skipped; a binding of an
//! unconnected input is skipped with a warning (the master sets parameters only). Not
//! supported, and refused by name: nested systems, system-level connectors, parameter
//! bindings read from a separate `.ssv` file, and components that are not FMUs. The FMUs are
//! extracted into a temporary folder that lives as long as the returned [`Source`].

use std::{
    collections::HashSet,
    io::Read,
    path::{Path, PathBuf},
};

use crate::{import::Archive, Causality, Plan, Problem, VarType};

/// The largest `SystemStructure.ssd` read (bytes).
pub const MAX_SSD_BYTES: u64 = 64 << 20;
/// The largest FMU extracted from an SSP archive (bytes).
pub const MAX_FMU_BYTES: u64 = 4 << 30;

/// What kind of description a path names, by its extension (case-insensitive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Toml,
    Ssp,
    Fmu,
}

impl Kind {
    pub fn of(path: &Path) -> Kind {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("ssp") => Kind::Ssp,
            Some("fmu") => Kind::Fmu,
            _ => Kind::Toml,
        }
    }
}

/// Experiment values given on the command line; each replaces the description's own.
#[derive(Debug, Clone, Copy, Default)]
pub struct ExperimentOverride {
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
}

/// A validated plan, and the folder holding the FMUs extracted from an SSP archive (removed
/// when this is dropped).
#[derive(Debug)]
pub struct Source {
    pub plan: Plan,
    pub kind: Kind,
    _scratch: Option<tempfile::TempDir>,
}

/// Read and validate the description at `path`, whatever its kind; `overrides` replace the
/// experiment's start, stop and step (checked as the file's own values are).
pub fn load(path: &Path, overrides: ExperimentOverride) -> Result<Source, Vec<Problem>> {
    let kind = Kind::of(path);
    let (plan, scratch) = match kind {
        Kind::Toml => (apply_experiment(Plan::from_file(path)?, overrides)?, None),
        Kind::Fmu => (from_fmu(path, overrides)?, None),
        Kind::Ssp => {
            let (plan, dir) = from_ssp(path, overrides)?;
            (plan, Some(dir))
        }
    };
    Ok(Source {
        plan,
        kind,
        _scratch: scratch,
    })
}

fn problem(file: &Path, entry: &str, message: impl Into<String>) -> Problem {
    Problem {
        file: file.to_owned(),
        line: None,
        entry: entry.to_owned(),
        message: message.into(),
    }
}

/// The plan with the experiment's start, stop and step replaced, checked as in the file.
pub fn apply_experiment(mut plan: Plan, o: ExperimentOverride) -> Result<Plan, Vec<Problem>> {
    if o.start.is_none() && o.stop.is_none() && o.step.is_none() {
        return Ok(plan);
    }
    let e = &mut plan.experiment;
    e.start = o.start.unwrap_or(e.start);
    e.stop = o.stop.unwrap_or(e.stop);
    e.step = o.step.unwrap_or(e.step);
    let entry = "command line (--start/--stop/--step)";
    let message = experiment_problem(e.start, e.stop, e.step, 1 + plan.record.len());
    match message {
        Some(m) => Err(vec![problem(&plan.file, entry, m)]),
        None => Ok(plan),
    }
}

fn experiment_problem(start: f64, stop: f64, step: f64, columns: usize) -> Option<String> {
    if !(step.is_finite() && step > 0.0) {
        return Some(format!("step = {step} must be positive"));
    }
    if !(start.is_finite() && stop.is_finite() && stop > start) {
        return Some(format!("stop = {stop} must be after start = {start}"));
    }
    crate::description::step_count_problem(start, stop, step, columns)
}

/// A generated description has no lines of its own: problems name the file and the entry.
fn without_lines(mut problems: Vec<Problem>) -> Vec<Problem> {
    for p in &mut problems {
        p.line = None;
    }
    problems
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}

/// An instance name from a file name: letters, digits and `_` kept, anything else `_`.
fn instance_name(stem: &str) -> String {
    let s: String = stem
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "fmu".into()
    } else {
        s
    }
}

/// A single FMU with its default experiment (see the module docs).
pub fn from_fmu(path: &Path, o: ExperimentOverride) -> Result<Plan, Vec<Problem>> {
    let model = Archive::open(path)
        .map(|a| a.model().clone())
        .map_err(|m| vec![problem(path, "", m)])?;
    let start = o.start.or(model.default_start).unwrap_or(0.0);
    let stop = o.stop.or(model.default_stop).unwrap_or(start + 1.0);
    let step = o
        .step
        .or(model.default_step)
        .unwrap_or((stop - start) / 500.0);
    let name = instance_name(
        &path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
    );
    let signals: Vec<toml::Value> = model
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type != VarType::String)
        .map(|v| toml::Value::String(format!("{name}.{}", v.name)))
        .collect();
    let mut experiment = toml::Table::new();
    experiment.insert("start".into(), start.into());
    experiment.insert("stop".into(), stop.into());
    experiment.insert("step".into(), step.into());
    if let Some(t) = model.default_tolerance {
        experiment.insert("tolerance".into(), t.into());
    }
    let mut fmu = toml::Table::new();
    fmu.insert("name".into(), name.into());
    fmu.insert(
        "path".into(),
        absolute(path).to_string_lossy().into_owned().into(),
    );
    let mut root = toml::Table::new();
    root.insert("experiment".into(), experiment.into());
    root.insert("fmu".into(), toml::Value::Array(vec![fmu.into()]));
    let mut record = toml::Table::new();
    record.insert("signals".into(), toml::Value::Array(signals));
    root.insert("record".into(), record.into());
    let text = toml::to_string(&root).map_err(|e| vec![problem(path, "", e.to_string())])?;
    Plan::from_str(&text, path).map_err(without_lines)
}

/// One `<ssd:Component>`.
#[derive(Debug, Default)]
struct Component {
    name: String,
    source: String,
    /// (name, SSV type element, value text)
    parameters: Vec<(String, String, String)>,
    /// (name, kind)
    connectors: Vec<(String, String)>,
}

#[derive(Debug)]
struct Connection {
    from: (String, String),
    to: (String, String),
    factor: Option<f64>,
    offset: Option<f64>,
}

#[derive(Debug, Default)]
struct Ssd {
    components: Vec<Component>,
    connections: Vec<Connection>,
    start: Option<f64>,
    stop: Option<f64>,
    step: Option<f64>,
}

fn attr(e: &quick_xml::events::BytesStart<'_>, name: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        if a.key.local_name().as_ref() == name.as_bytes() {
            let v = a
                .unescape_value()
                .map_err(|err| format!("bad attribute value: {err}"))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn number(e: &quick_xml::events::BytesStart<'_>, name: &str) -> Result<Option<f64>, String> {
    match attr(e, name)? {
        None => Ok(None),
        Some(s) => s
            .trim()
            .parse::<f64>()
            .map(Some)
            .map_err(|_| format!("{name}=\"{s}\" is not a number")),
    }
}

/// Parse the parts of a SystemStructure.ssd the master uses.
fn parse_ssd(xml: &str) -> Result<Ssd, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut ssd = Ssd::default();
    // Element path by local name.
    let mut stack: Vec<String> = Vec::new();
    let mut parameter: Option<String> = None;
    loop {
        let position = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("XML error near byte {position}: {e}"))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(_) => {
                if stack.pop().as_deref() == Some("Parameter") {
                    parameter = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let local = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
        let parent = stack.last().map(String::as_str);
        let in_system = stack.iter().filter(|s| *s == "System").count();
        match local.as_str() {
            "System" if in_system > 0 => return Err("nested systems are not supported".into()),
            "Component" if parent == Some("Elements") => {
                let name = attr(&e, "name")?.ok_or("a Component has no name")?;
                let kind = attr(&e, "type")?;
                if let Some(k) = kind.filter(|k| k != "application/x-fmu-sharedlibrary") {
                    return Err(format!(
                        "component \"{name}\" is of type {k}: only FMUs are supported"
                    ));
                }
                let source = attr(&e, "source")?
                    .ok_or_else(|| format!("component \"{name}\" has no source"))?;
                ssd.components.push(Component {
                    name,
                    source,
                    ..Component::default()
                });
            }
            "SignalDictionaryReference" | "Element" if parent == Some("Elements") => {
                return Err(format!("<{local}> elements are not supported"));
            }
            "Connector" if parent == Some("Connectors") => {
                let name = attr(&e, "name")?.ok_or("a Connector has no name")?;
                let kind = attr(&e, "kind")?.unwrap_or_default();
                match ssd.components.last_mut() {
                    Some(c) if stack.iter().any(|s| s == "Component") => {
                        c.connectors.push((name, kind))
                    }
                    _ => {
                        return Err(format!(
                            "system-level connector \"{name}\" is not supported"
                        ))
                    }
                }
            }
            "ParameterBinding" => {
                if stack.iter().all(|s| s != "Component") {
                    return Err("system-level parameter bindings are not supported".into());
                }
                if let Some(src) = attr(&e, "source")? {
                    return Err(format!(
                        "a parameter binding read from \"{src}\" is not supported: \
                         give the values inline (<ssd:ParameterValues>)"
                    ));
                }
            }
            "Parameter" if parent == Some("Parameters") => {
                parameter = Some(attr(&e, "name")?.ok_or("a Parameter has no name")?);
            }
            "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                if parent == Some("Parameter") =>
            {
                let (Some(name), Some(c)) = (parameter.clone(), ssd.components.last_mut()) else {
                    return Err("a parameter value outside a parameter".into());
                };
                let value = attr(&e, "value")?
                    .ok_or_else(|| format!("parameter \"{name}\" has no value"))?;
                c.parameters.push((name, local.clone(), value));
            }
            "Connection" if parent == Some("Connections") => {
                let get = |k: &str| -> Result<String, String> {
                    attr(&e, k)?.ok_or_else(|| format!("a Connection has no {k}"))
                };
                let (se, sc, ee, ec) = (
                    attr(&e, "startElement")?,
                    get("startConnector")?,
                    attr(&e, "endElement")?,
                    get("endConnector")?,
                );
                let (Some(se), Some(ee)) = (se, ee) else {
                    return Err(format!(
                        "connection {sc} -> {ec}: connections to system-level connectors are not supported"
                    ));
                };
                ssd.connections.push(Connection {
                    from: (se, sc),
                    to: (ee, ec),
                    factor: None,
                    offset: None,
                });
            }
            "LinearTransformation" if parent == Some("Connection") => {
                if let Some(c) = ssd.connections.last_mut() {
                    c.factor = number(&e, "factor")?;
                    c.offset = number(&e, "offset")?;
                }
            }
            "DefaultExperiment" => {
                ssd.start = number(&e, "startTime")?;
                ssd.stop = number(&e, "stopTime")?;
            }
            "FixedStepAlgorithm" => ssd.step = number(&e, "baseStepSize")?,
            _ => {}
        }
        if !empty {
            stack.push(local);
        }
    }
    if ssd.components.is_empty() {
        return Err("the system has no components".into());
    }
    Ok(ssd)
}

/// The `source` of a component as an entry of the archive: `resources/<file>.fmu`, no
/// `..`, no absolute path.
fn entry_of(source: &str) -> Result<String, String> {
    let s = source.strip_prefix("./").unwrap_or(source);
    let ok = s.starts_with("resources/")
        && !s.contains('\\')
        && s.split('/').all(|p| !p.is_empty() && p != "." && p != "..");
    if ok {
        Ok(s.to_owned())
    } else {
        Err(format!(
            "source \"{source}\": only FMUs inside the archive, under resources/, are supported"
        ))
    }
}

/// Read `name` from the archive, at most `limit` bytes.
fn read_entry<R: Read + std::io::Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
    limit: u64,
    out: &mut dyn std::io::Write,
) -> Result<u64, String> {
    let entry = zip
        .by_name(name)
        .map_err(|e| format!("no {name} in the archive ({e})"))?;
    if entry.size() > limit {
        return Err(format!(
            "{name} is {} bytes, more than the limit of {limit}",
            entry.size()
        ));
    }
    let mut limited = entry.take(limit + 1);
    let n = std::io::copy(&mut limited, out).map_err(|e| format!("reading {name}: {e}"))?;
    if n > limit {
        return Err(format!("{name} is more than {limit} bytes"));
    }
    Ok(n)
}

fn toml_value(typ: &str, text: &str) -> Result<toml::Value, String> {
    let t = text.trim();
    Ok(match typ {
        "Real" => toml::Value::Float(t.parse().map_err(|_| format!("\"{text}\" is not a Real"))?),
        "Integer" | "Enumeration" => toml::Value::Integer(
            t.parse()
                .map_err(|_| format!("\"{text}\" is not an Integer"))?,
        ),
        "Boolean" => toml::Value::Boolean(match t {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(format!("\"{text}\" is not a Boolean")),
        }),
        _ => toml::Value::String(text.to_owned()),
    })
}

/// An SSP archive (see the module docs); returns the plan and the folder its FMUs were
/// extracted into.
pub fn from_ssp(
    path: &Path,
    o: ExperimentOverride,
) -> Result<(Plan, tempfile::TempDir), Vec<Problem>> {
    let fail = |entry: &str, m: String| vec![problem(path, entry, m)];
    let file = std::fs::File::open(path).map_err(|e| fail("", format!("cannot open: {e}")))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| fail("", format!("not an SSP archive (a zip file): {e}")))?;
    let mut bytes = Vec::new();
    read_entry(&mut zip, "SystemStructure.ssd", MAX_SSD_BYTES, &mut bytes)
        .map_err(|m| fail("", m))?;
    let xml =
        String::from_utf8(bytes).map_err(|_| fail("SystemStructure.ssd", "is not UTF-8".into()))?;
    let ssd = parse_ssd(&xml).map_err(|m| fail("SystemStructure.ssd", m))?;
    let scratch = tempfile::Builder::new()
        .prefix("cosim-ssp-")
        .tempdir()
        .map_err(|e| fail("", format!("cannot create a temporary folder: {e}")))?;

    // Each archive entry extracted once, however many components use it.
    let mut extracted: Vec<(String, PathBuf)> = Vec::new();
    let mut problems = Vec::new();
    let mut fmus = Vec::new();
    let connected: HashSet<(&str, &str)> = ssd
        .connections
        .iter()
        .map(|c| (c.to.0.as_str(), c.to.1.as_str()))
        .collect();
    let mut signals = Vec::new();
    for (i, c) in ssd.components.iter().enumerate() {
        let entry = format!("component #{} \"{}\"", i + 1, c.name);
        let fmu_path = match entry_of(&c.source).and_then(|name| {
            if let Some((_, p)) = extracted.iter().find(|(n, _)| *n == name) {
                return Ok(p.clone());
            }
            let target = scratch.path().join(format!("{}.fmu", extracted.len()));
            let mut out = std::fs::File::create(&target)
                .map_err(|e| format!("cannot write {}: {e}", target.display()))?;
            read_entry(&mut zip, &name, MAX_FMU_BYTES, &mut out)?;
            extracted.push((name, target.clone()));
            Ok(target)
        }) {
            Ok(p) => p,
            Err(m) => {
                problems.push(problem(path, &entry, m));
                continue;
            }
        };
        let model = match Archive::open(&fmu_path) {
            Ok(a) => a.model().clone(),
            Err(m) => {
                problems.push(problem(path, &entry, format!("{}: {m}", c.source)));
                continue;
            }
        };
        let mut parameters = toml::Table::new();
        for (name, typ, text) in &c.parameters {
            let causality = model.variable(name).map(|v| v.causality);
            if causality == Some(Causality::Input) {
                if !connected.contains(&(c.name.as_str(), name.as_str())) {
                    log::warn!(
                        "{}: component \"{}\": the binding of the unconnected input \"{name}\" \
                         is skipped (the master sets parameters only)",
                        path.display(),
                        c.name
                    );
                }
                continue;
            }
            match toml_value(typ, text) {
                Ok(v) => {
                    parameters.insert(name.clone(), v);
                }
                Err(m) => {
                    problems.push(problem(path, &entry, format!("parameter \"{name}\": {m}")))
                }
            }
        }
        for (name, kind) in &c.connectors {
            let recordable = model
                .variable(name)
                .is_some_and(|v| v.var_type != VarType::String);
            if kind == "output" && recordable {
                signals.push(toml::Value::String(format!("{}.{name}", c.name)));
            }
        }
        let mut fmu = toml::Table::new();
        fmu.insert("name".into(), c.name.clone().into());
        fmu.insert(
            "path".into(),
            fmu_path.to_string_lossy().into_owned().into(),
        );
        if !parameters.is_empty() {
            fmu.insert("parameters".into(), parameters.into());
        }
        fmus.push(toml::Value::Table(fmu));
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let start = o.start.or(ssd.start).unwrap_or(0.0);
    let Some(stop) = o.stop.or(ssd.stop) else {
        return Err(fail(
            "SystemStructure.ssd",
            "no <ssd:DefaultExperiment stopTime>: give --stop".into(),
        ));
    };
    let Some(step) = o.step.or(ssd.step) else {
        return Err(fail(
            "SystemStructure.ssd",
            "no step size (<osp:FixedStepAlgorithm baseStepSize> in the DefaultExperiment's \
             annotations): give --step"
                .into(),
        ));
    };
    let mut experiment = toml::Table::new();
    experiment.insert("start".into(), start.into());
    experiment.insert("stop".into(), stop.into());
    experiment.insert("step".into(), step.into());
    let connections: Vec<toml::Value> = ssd
        .connections
        .iter()
        .map(|c| {
            let mut t = toml::Table::new();
            t.insert("from".into(), format!("{}.{}", c.from.0, c.from.1).into());
            t.insert("to".into(), format!("{}.{}", c.to.0, c.to.1).into());
            if let Some(f) = c.factor {
                t.insert("gain".into(), f.into());
            }
            if let Some(f) = c.offset {
                t.insert("offset".into(), f.into());
            }
            toml::Value::Table(t)
        })
        .collect();
    let mut root = toml::Table::new();
    root.insert("experiment".into(), experiment.into());
    root.insert("fmu".into(), toml::Value::Array(fmus));
    root.insert("connection".into(), toml::Value::Array(connections));
    let mut record = toml::Table::new();
    record.insert("signals".into(), toml::Value::Array(signals));
    root.insert("record".into(), record.into());
    let text = toml::to_string(&root).map_err(|e| fail("", e.to_string()))?;
    let plan = Plan::from_str(&text, path).map_err(without_lines)?;
    Ok((plan, scratch))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
  xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" name="s">
  <ssd:System name="system"><ssd:Elements>
    <ssd:Component name="a" source="resources/Gain.fmu">
      <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
      <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
        <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
          <ssv:Parameter name="k"><ssv:Real value="2.5"/></ssv:Parameter>
          <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
        </ssv:Parameters></ssv:ParameterSet>
      </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    </ssd:Component>
    <ssd:Component name="b" source="resources/Gain.fmu"/>
  </ssd:Elements>
  <ssd:Connections>
    <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u">
      <ssc:LinearTransformation factor="3" offset="-1"/>
    </ssd:Connection>
  </ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0.5" stopTime="2">
    <ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">
      <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.25"/></osp:Algorithm>
    </ssc:Annotation></ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"#;

    #[test]
    fn the_ssd_parts_the_master_uses_are_read() {
        let s = parse_ssd(SSD).unwrap();
        let names: Vec<_> = s.components.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(
            s.components[0].parameters,
            [
                ("k".into(), "Real".into(), "2.5".into()),
                ("on".into(), "Boolean".into(), "true".into())
            ]
        );
        assert_eq!(s.components[0].connectors, [("y".into(), "output".into())]);
        assert_eq!(s.connections.len(), 1);
        let c = &s.connections[0];
        assert_eq!((c.from.0.as_str(), c.to.1.as_str()), ("a", "u"));
        assert_eq!((c.factor, c.offset), (Some(3.0), Some(-1.0)));
        assert_eq!(
            (s.start, s.stop, s.step),
            (Some(0.5), Some(2.0), Some(0.25))
        );
    }

    #[test]
    fn unsupported_parts_are_refused_by_name() {
        let nested = SSD.replace(
            "<ssd:Component name=\"b\" source=\"resources/Gain.fmu\"/>",
            "<ssd:System name=\"inner\"/>",
        );
        assert!(parse_ssd(&nested).unwrap_err().contains("nested systems"));
        let external = SSD.replace(
            "<ssd:ParameterBinding>",
            "<ssd:ParameterBinding source=\"p.ssv\">",
        );
        assert!(parse_ssd(&external).unwrap_err().contains("p.ssv"));
        for bad in ["../x.fmu", "/abs/x.fmu", "resources/../../x.fmu", "x.fmu"] {
            assert!(entry_of(bad).is_err(), "{bad}");
        }
        assert_eq!(entry_of("./resources/G.fmu").unwrap(), "resources/G.fmu");
    }

    #[test]
    fn kinds_and_instance_names() {
        assert_eq!(Kind::of(Path::new("a/b.SSP")), Kind::Ssp);
        assert_eq!(Kind::of(Path::new("Gain.fmu")), Kind::Fmu);
        assert_eq!(Kind::of(Path::new("x.toml")), Kind::Toml);
        assert_eq!(instance_name("Wind Turbine.v2"), "Wind_Turbine_v2");
        assert_eq!(
            toml_value("Boolean", "0").unwrap(),
            toml::Value::Boolean(false)
        );
        assert!(toml_value("Integer", "1.5").is_err());
    }
}
