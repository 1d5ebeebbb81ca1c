//! Build-time generator of an FMU's variable table.
//!
//! `modelDescription/<Name>.xml` is the single source of truth for an FMU's
//! variables. An FMU crate's `build.rs` calls [`generate`], which parses the
//! XML and writes `$OUT_DIR/variables.rs` with
//! - `vr::<name>` value-reference constants (using a variable the XML lacks is
//!   a compile error),
//! - a `Vars` struct holding every variable under its own name, with the XML's
//!   start values as `Default`,
//! - the static `VARIABLES` table (with the `min` and `max` of each Real and
//!   Integer, which the export layer enforces on parameters) and an
//!   `fmu_export::VarTable` impl (get/set by value reference, state save/load),
//! - `MODEL_IDENTIFIER`, `GUID`, the log categories and `LAYOUT_HASH`, a hash
//!   of the variable layout (see [`layout_hash`]) that serialized FMU states
//!   carry, so that a state written by a build with other variables is refused.
//!
//! It also checks what a master relies on and a hand-edited XML easily gets
//! wrong: unique names and value references, start values on inputs and
//! parameters within their `min` and `max`, every output listed in `<ModelStructure>` with a correct index,
//! and the log categories the export layer uses.

#![forbid(unsafe_code)]

pub mod fmi3;

pub use fmi2_schema::{Causality, Variability};

#[cfg(any(feature = "discover", test))]
pub mod discover;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

/// Log categories the shared export layer logs under; each XML must declare them.
pub const REQUIRED_LOG_CATEGORIES: [&str; 4] = [
    "logStatusError",
    "logStatusWarning",
    "logEvents",
    "logCalls",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Debug)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<String>,
    pub ty: Ty,
    pub start: Option<String>,
    /// `min` and `max` of a Real or Integer (an Integer's as the exact f64).
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Whether `min` and `max` are strict bounds: the project's one convention for
    /// them is the annotation
    /// `<Annotations><Tool name="fmu_export"><Bounds minExclusive="true"/></Tool></Annotations>`
    /// (and `maxExclusive`), which generic tools ignore and the export layer enforces.
    pub min_exclusive: bool,
    pub max_exclusive: bool,
    /// For an Enumeration (held as an Integer): its type and items.
    pub enumeration: Option<Enumeration>,
    pub unit: Option<String>,
    pub description: Option<String>,
}

#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    pub model_name: String,
    pub guid: String,
    pub model_identifier: String,
    pub log_categories: Vec<String>,
    pub variables: Vec<ScalarVariable>,
    /// 1-based indices listed under `<ModelStructure><Outputs>`.
    pub output_indices: Vec<usize>,
    pub initial_unknown_indices: Vec<usize>,
    pub units: BTreeSet<String>,
}

/// Parses a modelDescription.xml text with the FMI 2.0 schema reader
/// (`fmi2_schema`, the master's) and checks the project's conventions.
pub fn parse(xml: &str) -> Result<ModelDescription, String> {
    let schema = fmi2_schema::ModelDescription::from_xml(xml)?;
    let mut variables = Vec::with_capacity(schema.variables.len());
    for v in &schema.variables {
        let ty = match v.var_type {
            fmi2_schema::VarType::Real => Ty::Real,
            fmi2_schema::VarType::Integer => Ty::Integer,
            fmi2_schema::VarType::Boolean => Ty::Boolean,
            fmi2_schema::VarType::String => Ty::String,
            // Held as an Integer (FMI 2.0 reads and writes it with fmi2GetInteger
            // and fmi2SetInteger), within the range of its items.
            fmi2_schema::VarType::Enumeration => Ty::Integer,
        };
        let enumeration = match v.var_type {
            fmi2_schema::VarType::Enumeration => Some(enumeration_of(v)?),
            _ => None,
        };
        let (min, max) = match &enumeration {
            Some(e) => (
                v.min.or(e.items.first().map(|i| i.value as f64)),
                v.max.or(e.items.last().map(|i| i.value as f64)),
            ),
            None => (v.min, v.max),
        };
        for (what, bound) in [("min", v.min), ("max", v.max)] {
            if bound.is_some_and(|x| !x.is_finite()) {
                return Err(format!("{}: {what} is not a finite number", v.name));
            }
        }
        let (min_exclusive, max_exclusive) = exclusive_bounds(v)?;
        variables.push(ScalarVariable {
            min_exclusive,
            max_exclusive,
            name: v.name.clone(),
            value_reference: v.value_reference,
            causality: v.causality,
            variability: v.variability,
            initial: v.initial.clone(),
            ty,
            start: v.start.clone(),
            min,
            max,
            unit: v.unit.clone(),
            description: v.description.clone(),
            enumeration,
        });
    }
    let md = ModelDescription {
        model_name: schema.model_name,
        guid: schema.guid,
        model_identifier: schema.cs_model_identifier.unwrap_or_default(),
        log_categories: schema.log_categories,
        variables,
        output_indices: schema.outputs,
        initial_unknown_indices: schema.initial_unknowns,
        units: schema.unit_names.into_iter().collect(),
    };
    check(&md)?;
    Ok(md)
}

/// An Enumeration variable's type: its name and items, ordered by value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Enumeration {
    pub type_name: String,
    pub items: Vec<fmi2_schema::EnumItem>,
}

/// The type of an Enumeration variable. Its items must be consecutive values
/// (the export layer checks a value against the range of the items).
fn enumeration_of(v: &fmi2_schema::Variable) -> Result<Enumeration, String> {
    let type_name = v
        .declared_type
        .clone()
        .ok_or_else(|| format!("{}: an Enumeration needs its declaredType", v.name))?;
    let mut items = v.items.clone();
    items.sort_by_key(|i| i.value);
    let consecutive = items.windows(2).all(|w| w[1].value == w[0].value + 1);
    let in_i32 = items.iter().all(|i| i32::try_from(i.value).is_ok());
    if items.is_empty() || !consecutive || !in_i32 {
        return Err(format!(
            "{}: the items of {type_name} must be consecutive 32-bit values",
            v.name
        ));
    }
    Ok(Enumeration { type_name, items })
}

/// The tool name of the project's own variable annotations.
pub const ANNOTATION_TOOL: &str = "fmu_export";

/// Reads the `Bounds` annotation of `v` (see [`ScalarVariable::min_exclusive`]).
fn exclusive_bounds(v: &fmi2_schema::Variable) -> Result<(bool, bool), String> {
    let mut flags = (false, false);
    for a in v.annotations.iter().filter(|a| a.tool == ANNOTATION_TOOL) {
        if a.element != "Bounds" {
            return Err(format!(
                "{}: <Tool name=\"{ANNOTATION_TOOL}\"> knows only <Bounds>, not <{}>",
                v.name, a.element
            ));
        }
        for (key, value) in &a.attributes {
            let flag = match value.as_str() {
                "true" => true,
                "false" => false,
                other => {
                    return Err(format!(
                        "{}: <Bounds {key}=\"{other}\">: use \"true\" or \"false\"",
                        v.name
                    ))
                }
            };
            match key.as_str() {
                "minExclusive" if v.min.is_some() => flags.0 = flag,
                "maxExclusive" if v.max.is_some() => flags.1 = flag,
                "minExclusive" | "maxExclusive" => {
                    return Err(format!(
                        "{}: <Bounds {key}> needs the bound it makes strict",
                        v.name
                    ))
                }
                other => {
                    return Err(format!(
                        "{}: <Bounds> knows minExclusive and maxExclusive, not {other}",
                        v.name
                    ))
                }
            }
        }
    }
    Ok(flags)
}

fn check(md: &ModelDescription) -> Result<(), String> {
    if md.model_identifier.is_empty() {
        return Err("no <CoSimulation modelIdentifier=...>".into());
    }
    for cat in REQUIRED_LOG_CATEGORIES {
        if !md.log_categories.iter().any(|c| c == cat) {
            return Err(format!("<LogCategories> must declare {cat}"));
        }
    }
    let mut names = BTreeSet::new();
    let mut vrs = BTreeSet::new();
    for v in &md.variables {
        if !names.insert(&v.name) {
            return Err(format!("duplicate variable name {}", v.name));
        }
        if !vrs.insert(v.value_reference) {
            return Err(format!(
                "{}: value reference {} used twice",
                v.name, v.value_reference
            ));
        }
        if !is_rust_ident(&v.name) {
            return Err(format!("{}: names must be plain identifiers", v.name));
        }
        let needs_start = matches!(v.causality, Causality::Input | Causality::Parameter);
        if needs_start && v.start.is_none() {
            return Err(format!(
                "{}: inputs and parameters need a start value",
                v.name
            ));
        }
        if let Some(u) = &v.unit {
            if !md.units.contains(u) {
                return Err(format!("{}: unit {u} is not in <UnitDefinitions>", v.name));
            }
        }
        if v.description.as_deref().unwrap_or("").is_empty() {
            return Err(format!("{}: every variable needs a description", v.name));
        }
        if let (Some(min), Some(max)) = (v.min, v.max) {
            if !(min <= max) {
                return Err(format!("{}: min {min} is above max {max}", v.name));
            }
        }
        if let Some(start) = v.start.as_deref() {
            if matches!(v.ty, Ty::Real | Ty::Integer) {
                let x: f64 = start
                    .parse()
                    .map_err(|e| format!("{}: start: {e}", v.name))?;
                let below = v
                    .min
                    .is_some_and(|min| !(x > min || (x == min && !v.min_exclusive)));
                let above = v
                    .max
                    .is_some_and(|max| !(x < max || (x == max && !v.max_exclusive)));
                if below || above {
                    return Err(format!(
                        "{}: start {start} lies outside [min, max] = [{}, {}]",
                        v.name,
                        v.min.map_or("-inf".into(), |m| m.to_string()),
                        v.max.map_or("inf".into(), |m| m.to_string())
                    ));
                }
            }
        }
        if v.ty == Ty::Real && v.unit.is_none() {
            return Err(format!(
                "{}: every Real needs a unit (use \"1\" when dimensionless)",
                v.name
            ));
        }
    }
    let outputs: Vec<usize> = md
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    if outputs != md.output_indices {
        return Err(format!(
            "<ModelStructure><Outputs> must list the outputs' 1-based indices in order: expected {outputs:?}, found {:?}",
            md.output_indices
        ));
    }
    let initial: Vec<usize> = md
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && v.initial.as_deref() != Some("exact"))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| i + 1)
        .collect();
    if initial != md.initial_unknown_indices {
        return Err(format!(
            "<ModelStructure><InitialUnknowns> must list, in order, the indices {initial:?}; found {:?}",
            md.initial_unknown_indices
        ));
    }
    Ok(())
}

fn is_rust_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
        && !matches!(
            s,
            "type" | "fn" | "struct" | "impl" | "match" | "move" | "ref" | "self" | "use"
        )
}

fn rust_type(t: Ty) -> &'static str {
    match t {
        Ty::Real => "f64",
        Ty::Integer => "i32",
        Ty::Boolean => "bool",
        Ty::String => "String",
    }
}

fn default_expr(v: &ScalarVariable) -> Result<String, String> {
    let s = v.start.as_deref();
    Ok(match v.ty {
        Ty::Real => {
            let x: f64 = s
                .unwrap_or("0")
                .parse()
                .map_err(|e| format!("{}: start: {e}", v.name))?;
            format!("{x:?}")
        }
        Ty::Integer => {
            let x: i32 = s
                .unwrap_or("0")
                .parse()
                .map_err(|e| format!("{}: start: {e}", v.name))?;
            format!("{x}")
        }
        Ty::Boolean => match s.unwrap_or("false") {
            "true" | "1" => "true".into(),
            "false" | "0" => "false".into(),
            o => return Err(format!("{}: Boolean start {o}", v.name)),
        },
        Ty::String => format!("String::from({:?})", s.unwrap_or("")),
    })
}

/// One struct field of the generated code: `pub <name>: <type>,` with the
/// description, the unit and `kind` as its doc.
fn field(w: &mut String, v: &ScalarVariable, kind: &str) {
    let doc = format!(
        "{} [{}] ({kind})",
        v.description.as_deref().unwrap_or(""),
        v.unit.as_deref().unwrap_or("-"),
    );
    let (name, ty) = (&v.name, rust_type(v.ty));
    writeln!(w, "    #[doc = {doc:?}]\n    pub {name}: {ty},").unwrap();
}

/// The typed view of the parameters: `Params`, every variable of causality
/// `parameter` under its XML name, read from `Vars` by `Params::of` (what a
/// model's derived data keeps instead of a hand-written mirror). `Copy` when
/// no parameter is a String.
fn render_params(w: &mut String, md: &ModelDescription) {
    let params: Vec<&ScalarVariable> = md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .collect();
    let copy = if params.iter().any(|v| v.ty == Ty::String) {
        ""
    } else {
        ", Copy"
    };
    writeln!(
        w,
        "/// The parameters of the FMU, named exactly as in the XML.\n#[derive(Clone{copy}, Debug, PartialEq)]\n#[allow(non_snake_case, dead_code)]\npub struct Params {{"
    )
    .unwrap();
    for v in &params {
        field(w, v, &v.variability.to_string());
    }
    writeln!(w, "}}").unwrap();
    writeln!(
        w,
        "#[allow(dead_code)]\nimpl Params {{\n    /// The parameters' present values.\n    pub fn of(v: &Vars) -> Self {{\n        Self {{"
    )
    .unwrap();
    for v in &params {
        let clone = if v.ty == Ty::String { ".clone()" } else { "" };
        writeln!(w, "            {0}: v.{0}{clone},", v.name).unwrap();
    }
    writeln!(w, "        }}\n    }}\n}}").unwrap();
    writeln!(
        w,
        "impl Default for Params {{\n    /// The start values of the XML.\n    fn default() -> Self {{\n        Self::of(&Vars::default())\n    }}\n}}"
    )
    .unwrap();
}

/// FNV-1a 64 of the variable layout: for every variable in the order of the
/// XML (the order the generated state save and load follow), its name, type
/// and value reference. Descriptions, units and start values do not enter it.
pub fn layout_hash(md: &ModelDescription) -> u64 {
    let mut h = Fnv1a::new();
    let mut feed = |bytes: &[u8]| h.write(bytes);
    feed(&(md.variables.len() as u64).to_le_bytes());
    for v in &md.variables {
        feed(&(v.name.len() as u64).to_le_bytes());
        feed(v.name.as_bytes());
        let ty: u8 = match v.ty {
            Ty::Real => 1,
            Ty::Integer => 2,
            Ty::Boolean => 3,
            Ty::String => 4,
        };
        feed(&[ty]);
        feed(&v.value_reference.to_le_bytes());
    }
    h.finish()
}

/// FNV-1a 64 fed in pieces: `fmu_export::Fnv1a`, which hashes the GUID and
/// states at run time, restated here because a build script that used the
/// export layer would build it a second time, for the host (the tests check
/// that the two agree).
struct Fnv1a(u64);

impl Fnv1a {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= *b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// Writes the Rust source for a parsed model description.
pub fn render(md: &ModelDescription) -> Result<String, String> {
    let mut o = String::new();
    let w = &mut o;
    writeln!(
        w,
        "// Generated by fmu_codegen from modelDescription XML. Do not edit."
    )
    .unwrap();
    writeln!(
        w,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        md.model_identifier
    )
    .unwrap();
    writeln!(
        w,
        "#[allow(dead_code)]\npub const MODEL_NAME: &str = {:?};",
        md.model_name
    )
    .unwrap();
    writeln!(w, "pub const GUID: &str = {:?};", md.guid).unwrap();
    writeln!(
        w,
        "/// Hash of the variable layout (names, types, value references), in every serialized FMU state.\npub const LAYOUT_HASH: u64 = {:#018x};",
        layout_hash(md)
    )
    .unwrap();
    writeln!(
        w,
        "pub const LOG_CATEGORIES: &[&str] = &{:?};",
        md.log_categories
    )
    .unwrap();
    writeln!(w, "/// Value references, named exactly as in the XML.").unwrap();
    writeln!(
        w,
        "#[allow(non_upper_case_globals, dead_code)]\npub mod vr {{"
    )
    .unwrap();
    for v in &md.variables {
        writeln!(w, "    pub const {}: u32 = {};", v.name, v.value_reference).unwrap();
    }
    writeln!(w, "}}").unwrap();
    writeln!(
        w,
        "/// Every variable of the FMU, named exactly as in the XML."
    )
    .unwrap();
    writeln!(
        w,
        "#[derive(Clone, Debug, PartialEq)]\n#[allow(non_snake_case)]\npub struct Vars {{"
    )
    .unwrap();
    for v in &md.variables {
        field(w, v, &format!("{}, {}", v.causality, v.variability));
    }
    writeln!(w, "}}").unwrap();
    writeln!(
        w,
        "impl Default for Vars {{\n    fn default() -> Self {{\n        Self {{"
    )
    .unwrap();
    for v in &md.variables {
        writeln!(w, "            {}: {},", v.name, default_expr(v)?).unwrap();
    }
    writeln!(w, "        }}\n    }}\n}}").unwrap();
    render_params(w, md);
    writeln!(
        w,
        "pub static VARIABLES: [fmu_export::VarInfo; {}] = [",
        md.variables.len()
    )
    .unwrap();
    for v in &md.variables {
        let ty = match v.enumeration {
            Some(_) => "Enumeration".to_owned(),
            None => format!("{:?}", v.ty),
        };
        let (caus, var) = (v.causality, v.variability);
        writeln!(
            w,
            "    fmu_export::VarInfo {{ name: {:?}, vr: {}, ty: fmu_export::VarType::{ty}, causality: fmu_export::Causality::{caus:?}, variability: fmu_export::Variability::{var:?}, unit: {:?}, min: {:?}, max: {:?}, min_exclusive: {}, max_exclusive: {} }},",
            v.name,
            v.value_reference,
            v.unit.as_deref().unwrap_or(""),
            v.min,
            v.max,
            v.min_exclusive,
            v.max_exclusive
        )
        .unwrap();
    }
    writeln!(w, "];").unwrap();
    // The VarTable impl: lookups are matches on the value reference. A model without
    // variables of some type gets a match with the fallback arm alone.
    writeln!(
        w,
        "#[allow(clippy::match_single_binding)]\nimpl fmu_export::VarTable for Vars {{"
    )
    .unwrap();
    writeln!(w, "    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;\n    const GUID: &'static str = GUID;\n    const LAYOUT_HASH: u64 = LAYOUT_HASH;\n    const LOG_CATEGORIES: &'static [&'static str] = LOG_CATEGORIES;").unwrap();
    writeln!(
        w,
        "    fn variables() -> &'static [fmu_export::VarInfo] {{ &VARIABLES }}"
    )
    .unwrap();
    writeln!(
        w,
        "    fn info(vr: u32) -> Option<&'static fmu_export::VarInfo> {{\n        match vr {{"
    )
    .unwrap();
    for (i, v) in md.variables.iter().enumerate() {
        writeln!(
            w,
            "            {} => Some(&VARIABLES[{i}]),",
            v.value_reference
        )
        .unwrap();
    }
    writeln!(w, "            _ => None,\n        }}\n    }}").unwrap();
    // Per type: the getter and setter names, the value type, how a field is read
    // (a String by reference) and how a value is stored (a String copied).
    for (ty, getter, setter, value_type, by_ref, store) in [
        (Ty::Real, "get_real", "set_real", "f64", "", ""),
        (Ty::Integer, "get_integer", "set_integer", "i32", "", ""),
        (Ty::Boolean, "get_boolean", "set_boolean", "bool", "", ""),
        (
            Ty::String,
            "get_string",
            "set_string",
            "&str",
            "&",
            ".to_owned()",
        ),
    ] {
        let vs: Vec<_> = md.variables.iter().filter(|v| v.ty == ty).collect();
        writeln!(
            w,
            "    fn {getter}(&self, vr: u32) -> Option<{value_type}> {{\n        match vr {{"
        )
        .unwrap();
        for v in &vs {
            let (vr, name) = (v.value_reference, &v.name);
            writeln!(w, "            {vr} => Some({by_ref}self.{name}),").unwrap();
        }
        writeln!(w, "            _ => None,\n        }}\n    }}").unwrap();
        writeln!(w, "    #[allow(unused_variables)]\n    fn {setter}(&mut self, vr: u32, value: {value_type}) -> bool {{\n        match vr {{").unwrap();
        for v in &vs {
            let (vr, name) = (v.value_reference, &v.name);
            writeln!(
                w,
                "            {vr} => {{ self.{name} = value{store}; true }}"
            )
            .unwrap();
        }
        writeln!(w, "            _ => false,\n        }}\n    }}").unwrap();
    }
    // The StateWriter and StateReader method of each type.
    let method = |ty: Ty| match ty {
        Ty::Real => ("f64", "f64"),
        Ty::Integer => ("i32", "i32"),
        Ty::Boolean => ("bool", "bool"),
        Ty::String => ("str", "string"),
    };
    writeln!(w, "    fn save(&self, w: &mut fmu_export::StateWriter) {{").unwrap();
    for v in &md.variables {
        writeln!(w, "        w.{}(&self.{});", method(v.ty).0, v.name).unwrap();
    }
    writeln!(w, "    }}").unwrap();
    writeln!(w, "    fn load(&mut self, r: &mut fmu_export::StateReader) -> Result<(), fmu_export::StateError> {{").unwrap();
    for v in &md.variables {
        writeln!(w, "        self.{} = r.{}()?;", v.name, method(v.ty).1).unwrap();
    }
    writeln!(w, "        Ok(())\n    }}").unwrap();
    writeln!(w, "}}").unwrap();
    Ok(o)
}

/// For an FMU crate's `build.rs`: reads `modelDescription/<name>.xml` (relative
/// to the workspace root), checks it and writes `$OUT_DIR/variables.rs`.
/// Include it with `include!(concat!(env!("OUT_DIR"), "/variables.rs"));`.
pub fn generate(model_name: &str) {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR");
    let root = Path::new(&manifest).join("../..");
    let xml_path = root
        .join("modelDescription")
        .join(format!("{model_name}.xml"));
    println!("cargo:rerun-if-changed={}", xml_path.display());
    let xml = std::fs::read_to_string(&xml_path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", xml_path.display()));
    let md = parse(&xml).unwrap_or_else(|e| panic!("{}: {e}", xml_path.display()));
    if md.model_identifier != model_name {
        panic!(
            "{}: modelIdentifier {} differs from the file name",
            xml_path.display(),
            md.model_identifier
        );
    }
    let code = render(&md).unwrap_or_else(|e| panic!("{}: {e}", xml_path.display()));
    let out = Path::new(&std::env::var("OUT_DIR").expect("OUT_DIR")).join("variables.rs");
    std::fs::write(&out, code).expect("write variables.rs");
    // A Mach-O dylib records its own install name; without this it is the absolute path of
    // the build folder. `@rpath/<modelIdentifier>.dylib` is the name it has inside the FMU.
    if std::env::var("CARGO_CFG_TARGET_VENDOR").as_deref() == Ok("apple") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-install_name,@rpath/{model_name}.dylib");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1}">
  <CoSimulation modelIdentifier="M"/>
  <UnitDefinitions><Unit name="s"/></UnitDefinitions>
  <LogCategories><Category name="logStatusError"/><Category name="logStatusWarning"/><Category name="logEvents"/><Category name="logCalls"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="input" description="in"><Real start="1" unit="s"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" description="out"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="3" causality="parameter" variability="fixed" description="count"><Integer start="4"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs><InitialUnknowns><Unknown index="2"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn parses_and_renders_a_valid_description() {
        let md = parse(GOOD).unwrap();
        assert_eq!(md.variables.len(), 3);
        assert_eq!(md.variables[2].ty, Ty::Integer);
        let code = render(&md).unwrap();
        assert!(code.contains("pub const u: u32 = 1;"));
        assert!(code.contains("n: 4,"));
    }

    #[test]
    fn the_layout_hash_follows_names_types_and_value_references_only() {
        let base = layout_hash(&parse(GOOD).unwrap());
        let code = render(&parse(GOOD).unwrap()).unwrap();
        assert!(code.contains(&format!("pub const LAYOUT_HASH: u64 = {base:#018x};")));
        assert!(code.contains("const LAYOUT_HASH: u64 = LAYOUT_HASH;"));
        let same = GOOD
            .replace("description=\"in\"", "description=\"another text\"")
            .replace("<Integer start=\"4\"/>", "<Integer start=\"5\"/>");
        assert_eq!(layout_hash(&parse(&same).unwrap()), base);
        let renamed = GOOD.replace("name=\"n\"", "name=\"count\"");
        let retyped = GOOD.replace(
            "variability=\"fixed\" description=\"count\"><Integer start=\"4\"/>",
            "variability=\"fixed\" description=\"count\"><Real start=\"4\" unit=\"s\"/>",
        );
        let renumbered = GOOD.replace("valueReference=\"3\"", "valueReference=\"7\"");
        for (what, xml) in [
            ("name", renamed),
            ("type", retyped),
            ("value reference", renumbered),
        ] {
            assert_ne!(xml, GOOD, "{what}");
            assert_ne!(layout_hash(&parse(&xml).unwrap()), base, "{what}");
        }
    }

    #[test]
    fn the_build_time_fnv1a_is_that_of_the_export_layer() {
        for data in [&b""[..], b"a", b"foobar", GOOD.as_bytes()] {
            let mut h = Fnv1a::new();
            h.write(data);
            assert_eq!(h.finish(), fmu_export::fnv1a(data));
        }
        let (mut ours, mut theirs) = (Fnv1a::new(), fmu_export::Fnv1a::new());
        for piece in GOOD.as_bytes().chunks(7) {
            ours.write(piece);
            theirs.write(piece);
        }
        assert_eq!(ours.finish(), theirs.finish());
    }

    #[test]
    fn min_and_max_go_into_the_variable_table() {
        let bounded = GOOD
            .replace(
                "<Integer start=\"4\"/>",
                "<Integer start=\"4\" min=\"1\" max=\"9\"/>",
            )
            .replace(
                "<Real start=\"1\" unit=\"s\"/>",
                "<Real start=\"1\" unit=\"s\" min=\"0.5\"/>",
            );
        let md = parse(&bounded).unwrap();
        assert_eq!(
            (md.variables[2].min, md.variables[2].max),
            (Some(1.0), Some(9.0))
        );
        assert_eq!(
            (md.variables[0].min, md.variables[0].max),
            (Some(0.5), None)
        );
        let code = render(&md).unwrap();
        assert!(
            code.contains("unit: \"\", min: Some(1.0), max: Some(9.0), min_exclusive: false, max_exclusive: false }"),
            "{code}"
        );
        assert!(
            code.contains("unit: \"s\", min: Some(0.5), max: None, min_exclusive: false, max_exclusive: false }"),
            "{code}"
        );
        assert!(
            code.contains(
                "unit: \"s\", min: None, max: None, min_exclusive: false, max_exclusive: false }"
            ),
            "{code}"
        );
        assert_eq!(layout_hash(&md), layout_hash(&parse(GOOD).unwrap()));
    }

    #[test]
    fn a_bounds_annotation_makes_a_bound_strict() {
        let strict = GOOD.replace(
            "<Real start=\"1\" unit=\"s\"/></ScalarVariable>",
            "<Real start=\"1\" unit=\"s\" min=\"0\"/><Annotations><Tool name=\"fmu_export\"><Bounds minExclusive=\"true\"/></Tool></Annotations></ScalarVariable>",
        );
        let md = parse(&strict).unwrap();
        assert!(md.variables[0].min_exclusive && !md.variables[0].max_exclusive);
        assert!(render(&md)
            .unwrap()
            .contains("min: Some(0.0), max: None, min_exclusive: true"));
        // The start must satisfy the strict bound; a strict bound needs its bound.
        assert!(
            parse(&strict.replace("start=\"1\" unit=\"s\" min", "start=\"0\" unit=\"s\" min"))
                .unwrap_err()
                .contains("outside")
        );
        let unbounded = strict.replace(" min=\"0\"", "");
        assert!(parse(&unbounded).unwrap_err().contains("needs the bound"));
        let unknown = strict.replace("minExclusive", "minimumExclusive");
        assert!(parse(&unknown)
            .unwrap_err()
            .contains("knows minExclusive and maxExclusive"));
        // The FMI 3.0 description carries the annotation for its own readers.
        let fmi3 = fmi3::model_description(&strict).unwrap();
        assert!(fmi3.contains("<Annotation type=\"fmu_export\">"), "{fmi3}");
        assert!(fmi3.contains("<Bounds minExclusive=\"true\"/>"), "{fmi3}");
    }

    const WITH_ENUMERATION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{1}">
  <CoSimulation modelIdentifier="M"/>
  <UnitDefinitions><Unit name="s"/></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Mode"><Enumeration><Item name="off" value="0"/><Item name="on" value="1" description="running"/><Item name="fast" value="2"/></Enumeration></SimpleType></TypeDefinitions>
  <LogCategories><Category name="logStatusError"/><Category name="logStatusWarning"/><Category name="logEvents"/><Category name="logCalls"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed" description="mode"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" description="out"><Real unit="s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs><InitialUnknowns><Unknown index="2"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn an_enumeration_is_an_integer_within_its_items_and_an_fmi3_enumeration() {
        let md = parse(WITH_ENUMERATION).unwrap();
        let mode = &md.variables[0];
        assert_eq!(mode.ty, Ty::Integer);
        assert_eq!((mode.min, mode.max), (Some(0.0), Some(2.0)));
        let e = mode.enumeration.as_ref().unwrap();
        assert_eq!(e.type_name, "Mode");
        assert_eq!(e.items[1].name, "on");
        let code = render(&md).unwrap();
        assert!(
            code.contains("ty: fmu_export::VarType::Enumeration"),
            "{code}"
        );
        assert!(code.contains("pub mode: i32,"));
        let gap = WITH_ENUMERATION.replace("value=\"2\"", "value=\"5\"");
        assert!(parse(&gap).unwrap_err().contains("consecutive"));
        let fmi3 = fmi3::model_description(WITH_ENUMERATION).unwrap();
        assert!(fmi3.contains("<EnumerationType name=\"Mode\">"), "{fmi3}");
        assert!(
            fmi3.contains("<Item name=\"on\" value=\"1\" description=\"running\"/>"),
            "{fmi3}"
        );
        assert!(fmi3.contains("<Enumeration name=\"mode\""), "{fmi3}");
        assert!(fmi3.contains("declaredType=\"Mode\""), "{fmi3}");
        // The FMI 3.0 reader reads it back as the same enumeration.
        let back = fmi2_schema::ModelDescription::from_xml(&fmi3).unwrap();
        let v = back.variable("mode").unwrap();
        assert_eq!(v.items.len(), 3);
    }

    #[test]
    fn refuses_a_start_outside_min_and_max_and_bad_bounds() {
        let outside = GOOD.replace("<Integer start=\"4\"/>", "<Integer start=\"4\" max=\"3\"/>");
        assert!(parse(&outside).unwrap_err().contains("outside [min, max]"));
        let below = GOOD.replace(
            "<Real start=\"1\" unit=\"s\"/>",
            "<Real start=\"1\" unit=\"s\" min=\"2\"/>",
        );
        assert!(parse(&below).unwrap_err().contains("outside [min, max]"));
        let crossed = GOOD.replace(
            "<Integer start=\"4\"/>",
            "<Integer start=\"4\" min=\"5\" max=\"1\"/>",
        );
        assert!(parse(&crossed).unwrap_err().contains("above max"));
        let fractional = GOOD.replace(
            "<Integer start=\"4\"/>",
            "<Integer start=\"4\" min=\"0.5\"/>",
        );
        assert!(parse(&fractional).unwrap_err().contains("min"));
        let infinite = GOOD.replace(
            "<Real start=\"1\" unit=\"s\"/>",
            "<Real start=\"1\" unit=\"s\" max=\"INF\"/>",
        );
        assert!(parse(&infinite)
            .unwrap_err()
            .contains("not a finite number"));
    }

    #[test]
    fn refuses_an_output_missing_from_model_structure() {
        let bad = GOOD.replace("<Outputs><Unknown index=\"2\"/></Outputs>", "<Outputs/>");
        assert!(parse(&bad).unwrap_err().contains("Outputs"));
    }

    #[test]
    fn refuses_duplicate_value_references_and_missing_starts() {
        let dup = GOOD.replace("valueReference=\"3\"", "valueReference=\"1\"");
        assert!(parse(&dup).unwrap_err().contains("used twice"));
        let nostart = GOOD.replace("<Real start=\"1\" unit=\"s\"/>", "<Real unit=\"s\"/>");
        assert!(parse(&nostart).unwrap_err().contains("start"));
    }

    #[test]
    fn refuses_undeclared_units_and_log_categories() {
        let unit = GOOD.replace("<Unit name=\"s\"/>", "<Unit name=\"m\"/>");
        assert!(parse(&unit).unwrap_err().contains("UnitDefinitions"));
        let cat = GOOD.replace("<Category name=\"logCalls\"/>", "");
        assert!(parse(&cat).unwrap_err().contains("logCalls"));
    }
}
