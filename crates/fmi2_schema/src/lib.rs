//! The one reader of FMI 2.0 `modelDescription.xml`: the master's (`cosim info`, `check`
//! and `run`) and the FMUs' build-time generator's (`fmu_codegen`).
//!
//! It accepts every element and attribute of the FMI 2.0 schema (`fmi2ModelDescription.xsd`
//! and the files it includes), attributes of other namespaces (`xmlns:xsi`,
//! `xsi:noNamespaceSchemaLocation`, ...), a UTF-8 byte order mark, comments, processing
//! instructions and any content inside `<Tool>` annotations. It refuses what the schema
//! refuses — a missing required attribute, an unknown element or attribute, a value that is
//! not of its type or not one of its enumeration, elements out of the schema's order — and
//! what the standard's text forbids and a master relies on: duplicate variable names, a
//! `declaredType` that does not exist or has another type, indices in `<ModelStructure>` or
//! `derivative` outside the variable list. Each error names the line, the element and the
//! reason.
//!
//! Only what a master and the generator need is kept (variables by name with value
//! reference, type, causality, variability, unit, start, min, max and description; the
//! capability flags of `<CoSimulation>`; `<DefaultExperiment>`; the unit and log
//! category names; the indices of `<ModelStructure>`).

#![forbid(unsafe_code)]

use std::{collections::HashMap, fmt};

mod fmi3;

use quick_xml::{
    events::{BytesStart, Event},
    Reader,
};

/// The type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    fn from_tag(tag: &str) -> Option<Self> {
        Some(match tag {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        })
    }
}

/// A variable's causality and variability: the standard's vocabulary, declared
/// once (in `fmi2_abi`) for the schema reader, the code generator and the
/// export layer.
pub use fmi2_abi::{Causality, Variability};

const CAUSALITIES: &[&str] = Causality::NAMES;
const VARIABILITIES: &[&str] = Variability::NAMES;

/// One `<ScalarVariable>`.
#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial` attribute as written (`exact`, `approx`, `calculated`), if any.
    pub initial: Option<String>,
    /// Declared unit (from the variable, else from its `declaredType`).
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    /// Start value as written in the XML.
    pub start: Option<String>,
    /// `min` and `max` of a Real, Integer or Enumeration (from the variable, else
    /// from its `declaredType`; an Integer's as the exact f64).
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: Option<String>,
    /// The elements inside the variable's `<Annotations><Tool>` entries, as written.
    pub annotations: Vec<ToolAnnotation>,
    /// An Enumeration's `declaredType` and that type's items, in the XML's order.
    pub declared_type: Option<String>,
    pub items: Vec<EnumItem>,
}

/// One `<Item>` of an Enumeration type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EnumItem {
    pub name: String,
    pub value: i64,
    pub description: Option<String>,
}

/// One element inside a `<Tool name="...">` annotation of a variable: the tool's
/// name, the element's name and its attributes (what a tool reads of its own
/// annotations; nested content is not kept).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ToolAnnotation {
    pub tool: String,
    pub element: String,
    pub attributes: Vec<(String, String)>,
}

impl Variable {
    /// The value of `attribute` on an element `element` of tool `tool`'s annotations.
    pub fn annotation(&self, tool: &str, element: &str, attribute: &str) -> Option<&str> {
        self.annotations
            .iter()
            .filter(|a| a.tool == tool && a.element == element)
            .flat_map(|a| &a.attributes)
            .find(|(k, _)| k == attribute)
            .map(|(_, v)| v.as_str())
    }
}

/// The model description of an FMI 2.0 FMU (the subset a co-simulation master uses).
#[derive(Debug, Clone, Default)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    /// `modelIdentifier` of the `<CoSimulation>` element; `None`: no Co-Simulation interface.
    pub cs_model_identifier: Option<String>,
    /// `true` if a `<ModelExchange>` element is present.
    pub has_model_exchange: bool,
    pub can_handle_variable_step: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    /// `canBeInstantiatedOnlyOncePerProcess` of `<CoSimulation>`.
    pub can_be_instantiated_only_once_per_process: bool,
    pub default_start: Option<f64>,
    pub default_stop: Option<f64>,
    pub default_step: Option<f64>,
    pub default_tolerance: Option<f64>,
    /// The names of `<UnitDefinitions>`, in order.
    pub unit_names: Vec<String>,
    /// The names of `<LogCategories>`, in order.
    pub log_categories: Vec<String>,
    pub variables: Vec<Variable>,
    /// 1-based variable indices of `<ModelStructure>`'s `<Outputs>` and
    /// `<InitialUnknowns>`, in order.
    pub outputs: Vec<usize>,
    pub initial_unknowns: Vec<usize>,
    /// FMI 3.0 variables a master exchanging Float64, Int32, Boolean and String
    /// scalars cannot use (other types, arrays, structural parameters): checked
    /// against the schema, then kept out of `variables` with the reason.
    pub unsupported: Vec<Unsupported>,
    by_name: HashMap<String, usize>,
}

/// A variable of the model description that is not in `variables`, and why.
#[derive(Debug, Clone)]
pub struct Unsupported {
    pub name: String,
    pub why: String,
}

/// Elements nested deeper than this (outside `<Tool>` content, which is skipped) are refused;
/// the schema's deepest element is at depth 5.
const MAX_DEPTH: usize = 16;

/// Longest excerpt of a value or name quoted in an error message.
const MAX_QUOTED_CHARS: usize = 80;

/// `s` made safe to print on a terminal: control characters (C0, DEL, C1, so also terminal
/// escape sequences) become `\u{..}` escapes, `\n` `\r` `\t` become `\n` `\r` `\t`. Nothing
/// else changes.
pub fn escape_control(s: &str) -> std::borrow::Cow<'_, str> {
    if !s.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// `s` quoted for an error message: control characters escaped, at most
/// 80 characters (then `...`).
pub fn quote(s: &str) -> String {
    let mut excerpt: String = s.chars().take(MAX_QUOTED_CHARS).collect();
    if excerpt.len() < s.len() {
        excerpt.push_str("...");
    }
    format!("\"{}\"", escape_control(&excerpt))
}

/// A message of the XML parser for an error: control characters escaped, at most 200
/// characters (it may quote names from the document).
fn parser_message(e: impl fmt::Display) -> String {
    let text = e.to_string();
    let mut short: String = text.chars().take(200).collect();
    if short.len() < text.len() {
        short.push_str("...");
    }
    escape_control(&short).into_owned()
}

/// One element of the document (the content of `<Tool>` is not kept).
struct Element {
    name: String,
    /// Attributes without a namespace prefix (prefixed ones and `xmlns` are dropped).
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
    /// Byte offset of the `<` of its start tag.
    offset: usize,
}

impl Element {
    fn get(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The type an attribute's value must have (XML Schema built-in types and the FMI enums).
#[derive(Clone, Copy)]
enum Kind {
    /// xs:string, xs:normalizedString, xs:dateTime (kept as text).
    Text,
    Boolean,
    Int,
    UnsignedInt,
    Double,
    OneOf(&'static [&'static str]),
    /// A whitespace-separated list of xs:unsignedInt.
    UnsignedInts,
    /// A whitespace-separated list of enumeration values.
    ListOf(&'static [&'static str]),
    /// An integer in [lo, hi] (FMI 3.0's Int8 ... UInt64, xs:long, xs:unsignedLong).
    Integer(i128, i128),
    /// A whitespace-separated list of such integers (an FMI 3.0 start value).
    Integers(i128, i128),
    /// A whitespace-separated list of xs:double (an FMI 3.0 start value).
    Doubles,
    /// A whitespace-separated list of xs:boolean (an FMI 3.0 start value).
    Booleans,
}

/// An attribute an element may have.
struct Attr {
    name: &'static str,
    kind: Kind,
    required: bool,
}

const fn opt(name: &'static str, kind: Kind) -> Attr {
    Attr {
        name,
        kind,
        required: false,
    }
}

const fn req(name: &'static str, kind: Kind) -> Attr {
    Attr {
        name,
        kind,
        required: true,
    }
}

use Kind::{Boolean, Double, Int, Text, UnsignedInt};

const ROOT_ATTRS: &[Attr] = &[
    req("fmiVersion", Text),
    req("modelName", Text),
    req("guid", Text),
    opt("description", Text),
    opt("author", Text),
    opt("version", Text),
    opt("copyright", Text),
    opt("license", Text),
    opt("generationTool", Text),
    opt("generationDateAndTime", Text),
    opt(
        "variableNamingConvention",
        Kind::OneOf(&["flat", "structured"]),
    ),
    opt("numberOfEventIndicators", UnsignedInt),
];

const ME_ATTRS: &[Attr] = &[
    req("modelIdentifier", Text),
    opt("needsExecutionTool", Boolean),
    opt("completedIntegratorStepNotNeeded", Boolean),
    opt("canBeInstantiatedOnlyOncePerProcess", Boolean),
    opt("canNotUseMemoryManagementFunctions", Boolean),
    opt("canGetAndSetFMUstate", Boolean),
    opt("canSerializeFMUstate", Boolean),
    opt("providesDirectionalDerivative", Boolean),
];

const CS_ATTRS: &[Attr] = &[
    req("modelIdentifier", Text),
    opt("needsExecutionTool", Boolean),
    opt("canHandleVariableCommunicationStepSize", Boolean),
    opt("canInterpolateInputs", Boolean),
    opt("maxOutputDerivativeOrder", UnsignedInt),
    opt("canRunAsynchronuously", Boolean),
    opt("canBeInstantiatedOnlyOncePerProcess", Boolean),
    opt("canNotUseMemoryManagementFunctions", Boolean),
    opt("canGetAndSetFMUstate", Boolean),
    opt("canSerializeFMUstate", Boolean),
    opt("providesDirectionalDerivative", Boolean),
];

const BASE_UNIT_ATTRS: &[Attr] = &[
    opt("kg", Int),
    opt("m", Int),
    opt("s", Int),
    opt("A", Int),
    opt("K", Int),
    opt("mol", Int),
    opt("cd", Int),
    opt("rad", Int),
    opt("factor", Double),
    opt("offset", Double),
];

const DISPLAY_UNIT_ATTRS: &[Attr] = &[
    req("name", Text),
    opt("factor", Double),
    opt("offset", Double),
];

const NAME_ONLY: &[Attr] = &[req("name", Text)];
const NAME_AND_DESCRIPTION: &[Attr] = &[req("name", Text), opt("description", Text)];
const NO_ATTRS: &[Attr] = &[];

const DEFAULT_EXPERIMENT_ATTRS: &[Attr] = &[
    opt("startTime", Double),
    opt("stopTime", Double),
    opt("tolerance", Double),
    opt("stepSize", Double),
];

const SCALAR_VARIABLE_ATTRS: &[Attr] = &[
    req("name", Text),
    req("valueReference", UnsignedInt),
    opt("description", Text),
    opt("causality", Kind::OneOf(CAUSALITIES)),
    opt("variability", Kind::OneOf(VARIABILITIES)),
    opt("initial", Kind::OneOf(&["exact", "approx", "calculated"])),
    opt("canHandleMultipleSetPerTimeInstant", Boolean),
];

/// The attributes of a type element: in a `<SimpleType>` (`in_variable = false`) or a
/// `<ScalarVariable>` (which adds `declaredType`, `start` and for Real `derivative`, `reinit`).
fn type_attrs(var_type: VarType, in_variable: bool) -> Vec<Attr> {
    let mut attrs = match var_type {
        VarType::Real => vec![
            opt("quantity", Text),
            opt("unit", Text),
            opt("displayUnit", Text),
            opt("relativeQuantity", Boolean),
            opt("min", Double),
            opt("max", Double),
            opt("nominal", Double),
            opt("unbounded", Boolean),
        ],
        VarType::Integer => vec![opt("quantity", Text), opt("min", Int), opt("max", Int)],
        VarType::Boolean | VarType::String => vec![],
        VarType::Enumeration if in_variable => {
            vec![opt("quantity", Text), opt("min", Int), opt("max", Int)]
        }
        VarType::Enumeration => vec![opt("quantity", Text)],
    };
    if in_variable {
        // Enumeration variables must name their type (fmi2ScalarVariable.xsd).
        attrs.push(Attr {
            name: "declaredType",
            kind: Text,
            required: var_type == VarType::Enumeration,
        });
        attrs.push(opt(
            "start",
            match var_type {
                VarType::Real => Double,
                VarType::Integer | VarType::Enumeration => Int,
                VarType::Boolean => Boolean,
                VarType::String => Text,
            },
        ));
        if var_type == VarType::Real {
            attrs.push(opt("derivative", UnsignedInt));
            attrs.push(opt("reinit", Boolean));
        }
    }
    attrs
}

const UNKNOWN_ATTRS: &[Attr] = &[
    req("index", UnsignedInt),
    opt("dependencies", Kind::UnsignedInts),
    opt(
        "dependenciesKind",
        Kind::ListOf(&["dependent", "constant", "fixed", "tunable", "discrete"]),
    ),
];

/// The children of `<fmiModelDescription>`, in the order the schema's sequence requires.
const ROOT_CHILDREN: &[&str] = &[
    "ModelExchange",
    "CoSimulation",
    "UnitDefinitions",
    "TypeDefinitions",
    "LogCategories",
    "DefaultExperiment",
    "VendorAnnotations",
    "ModelVariables",
    "ModelStructure",
];

fn parse_bool(s: &str) -> Option<bool> {
    match s.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// xs:double: a decimal or scientific number, `INF`, `-INF`, `+INF` or `NaN`
/// (Rust's "inf", "nan", "infinity" are not XML Schema).
fn parse_double(s: &str) -> Option<f64> {
    let s = s.trim();
    match s {
        "INF" | "+INF" => return Some(f64::INFINITY),
        "-INF" => return Some(f64::NEG_INFINITY),
        "NaN" => return Some(f64::NAN),
        _ => {}
    }
    if s.bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'))
    {
        s.parse().ok()
    } else {
        None
    }
}

fn value_ok(kind: Kind, value: &str) -> Result<(), String> {
    let ok = match kind {
        Text => true,
        Boolean => parse_bool(value).is_some(),
        Int => value.trim().parse::<i32>().is_ok(),
        UnsignedInt => value.trim().parse::<u32>().is_ok(),
        Double => parse_double(value).is_some(),
        Kind::OneOf(values) => values.contains(&value.trim()),
        Kind::UnsignedInts => value.split_whitespace().all(|v| v.parse::<u32>().is_ok()),
        Kind::ListOf(values) => value.split_whitespace().all(|v| values.contains(&v)),
        Kind::Integer(lo, hi) => in_range(value.trim(), lo, hi),
        Kind::Integers(lo, hi) => value.split_whitespace().all(|v| in_range(v, lo, hi)),
        Kind::Doubles => value.split_whitespace().all(|v| parse_double(v).is_some()),
        Kind::Booleans => value.split_whitespace().all(|v| parse_bool(v).is_some()),
    };
    if ok {
        return Ok(());
    }
    Err(match kind {
        Text => "not text".into(),
        Boolean => "not a boolean (true, false, 1 or 0)".into(),
        Int => "not a 32-bit integer".into(),
        UnsignedInt => "not an unsigned 32-bit integer".into(),
        Double => "not a number".into(),
        Kind::OneOf(values) | Kind::ListOf(values) => format!("not one of {}", values.join(", ")),
        Kind::UnsignedInts => "not a list of unsigned integers".into(),
        Kind::Integer(lo, hi) => format!("not an integer in [{lo}, {hi}]"),
        Kind::Integers(lo, hi) => format!("not a list of integers in [{lo}, {hi}]"),
        Kind::Doubles => "not a list of numbers".into(),
        Kind::Booleans => "not a list of booleans".into(),
    })
}

fn in_range(v: &str, lo: i128, hi: i128) -> bool {
    v.parse::<i128>().is_ok_and(|x| (lo..=hi).contains(&x))
}

/// Build the element tree. `<Tool>` content is skipped (any XML is allowed there).
fn parse_tree(xml: &str) -> Result<Element, (usize, String)> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    // Depth inside a <Tool> element whose content is skipped (0: not inside one).
    let mut skipping = 0usize;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            (
                reader.error_position() as usize,
                format!("not well-formed XML: {}", parser_message(e)),
            )
        })?;
        let after = (reader.buffer_position() as usize).min(xml.len());
        // The `<` of this tag: the last one before its end.
        let offset = xml.as_bytes()[before.min(after)..after]
            .iter()
            .rposition(|&b| b == b'<')
            .map_or(before, |i| before + i);
        let (start, is_empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                if skipping > 0 {
                    skipping -= 1;
                    if skipping > 0 {
                        continue;
                    }
                }
                let Some(done) = stack.pop() else {
                    return Err((offset, "end tag without start tag".into()));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => root = Some(done),
                }
                continue;
            }
            Event::Decl(d) => {
                if let Some(Ok(enc)) = d.encoding() {
                    let enc = String::from_utf8_lossy(&enc).to_ascii_uppercase();
                    if enc != "UTF-8" && enc != "UTF8" {
                        return Err((
                            offset,
                            format!(
                                "encoding {} is not supported; FMI 2.0 requires UTF-8",
                                quote(&enc)
                            ),
                        ));
                    }
                }
                continue;
            }
            Event::Eof => break,
            // Text, CDATA, comments, processing instructions, DOCTYPE.
            _ => continue,
        };
        if skipping > 0 {
            // A tool's own elements directly inside <Tool> are kept with their
            // attributes (for `Variable::annotations`); deeper content is not.
            if skipping == 1 {
                if let (Some(tool), Ok(el)) = (stack.last_mut(), element_of(start, offset)) {
                    tool.children.push(el);
                }
            }
            if !is_empty {
                skipping += 1;
            }
            continue;
        }
        if root.is_some() {
            return Err((offset, "content after the root element".into()));
        }
        let element = element_of(start, offset)?;
        if stack.len() >= MAX_DEPTH {
            return Err((offset, format!("elements nested deeper than {MAX_DEPTH}")));
        }
        // FMI 2.0's <Tool> and FMI 3.0's <Annotation> may hold any XML.
        let is_tool = element.name == "Tool" || element.name == "Annotation";
        if is_empty {
            match stack.last_mut() {
                Some(parent) => parent.children.push(element),
                None => root = Some(element),
            }
        } else {
            stack.push(element);
            if is_tool {
                skipping = 1;
            }
        }
    }
    if let Some(open) = stack.last() {
        return Err((
            xml.len(),
            format!("<{}> is not closed", quote_bare(&open.name)),
        ));
    }
    root.ok_or((0, "no root element".into()))
}

fn element_of(e: &BytesStart, offset: usize) -> Result<Element, (usize, String)> {
    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| {
            (
                offset,
                format!(
                    "<{}>: bad attribute: {}",
                    quote_bare(&name),
                    parser_message(err)
                ),
            )
        })?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        // Namespace declarations and attributes of other namespaces (xsi:..., xml:...)
        // are allowed on any element by XML Schema; none carries FMI content.
        if key == "xmlns" || key.contains(':') {
            continue;
        }
        let value = a
            .unescape_value()
            .map_err(|err| {
                (
                    offset,
                    format!(
                        "<{}>: bad value of {}: {}",
                        quote_bare(&name),
                        quote_bare(&key),
                        parser_message(err)
                    ),
                )
            })?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        offset,
    })
}

/// A name for an error message without the quotes of [`quote`].
fn quote_bare(s: &str) -> String {
    let q = quote(s);
    q[1..q.len() - 1].to_owned()
}

/// Validation of the tree against the schema, with line numbers from the text.
struct Checker<'a> {
    xml: &'a str,
    /// "FMI 2.0" or "FMI 3.0": the schema the messages name.
    standard: &'static str,
}

impl Checker<'_> {
    fn line(&self, offset: usize) -> usize {
        let end = offset.min(self.xml.len());
        self.xml.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// `line N: <Element name="...">: message`.
    fn error(&self, el: &Element, message: impl fmt::Display) -> String {
        let which = el
            .get("name")
            .map(|n| format!(" name={}", quote(n)))
            .unwrap_or_default();
        format!(
            "line {}: <{}{which}>: {message}",
            self.line(el.offset),
            quote_bare(&el.name)
        )
    }

    /// The children of the root: only `order`'s, each at most once, in that order.
    fn root_children(&self, root: &Element, order: &[&str]) -> Result<(), String> {
        self.only_children(root, order)?;
        let mut last = None;
        for c in &root.children {
            let pos = order.iter().position(|n| *n == c.name);
            if pos <= last {
                return Err(self.error(
                    c,
                    format!(
                        "out of order or repeated (the schema's order is {})",
                        order.join(", ")
                    ),
                ));
            }
            last = pos;
        }
        Ok(())
    }

    /// Check the attributes of `el` against `allowed`.
    fn attrs(&self, el: &Element, allowed: &[Attr]) -> Result<(), String> {
        for (key, value) in &el.attrs {
            let Some(attr) = allowed.iter().find(|a| a.name == key) else {
                return Err(self.error(
                    el,
                    format!(
                        "attribute {} is not in the {} schema",
                        quote(key),
                        self.standard
                    ),
                ));
            };
            value_ok(attr.kind, value)
                .map_err(|why| self.error(el, format!("{key}={}: {why}", quote(value))))?;
        }
        for attr in allowed.iter().filter(|a| a.required) {
            if el.get(attr.name).is_none() {
                return Err(self.error(
                    el,
                    format!("the required attribute {} is missing", attr.name),
                ));
            }
        }
        Ok(())
    }

    /// Refuse any child of `el` whose name is not in `allowed`.
    fn only_children(&self, el: &Element, allowed: &[&str]) -> Result<(), String> {
        for c in &el.children {
            if !allowed.contains(&c.name.as_str()) {
                return Err(self.error(
                    c,
                    format!(
                        "element not allowed inside <{}>{}",
                        el.name,
                        if allowed.is_empty() {
                            String::new()
                        } else {
                            format!(" (allowed: {})", allowed.join(", "))
                        }
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Children `name` of `el`, each with attributes `attrs` and no children of its own;
    /// at least `min` of them.
    fn leaf_list(
        &self,
        el: &Element,
        name: &str,
        attrs: &[Attr],
        min: usize,
    ) -> Result<(), String> {
        self.only_children(el, &[name])?;
        if el.children.len() < min {
            return Err(self.error(el, format!("needs at least {min} <{name}> element(s)")));
        }
        for c in &el.children {
            self.attrs(c, attrs)?;
            self.only_children(c, &[])?;
        }
        Ok(())
    }

    /// `<Annotations>` / `<VendorAnnotations>`: `<Tool name="...">` elements with any content.
    fn annotations(&self, el: &Element, min: usize) -> Result<(), String> {
        self.attrs(el, NO_ATTRS)?;
        self.only_children(el, &["Tool"])?;
        if el.children.len() < min {
            return Err(self.error(el, "needs at least one <Tool> element"));
        }
        for tool in &el.children {
            self.attrs(tool, NAME_ONLY)?;
        }
        Ok(())
    }

    fn interface(&self, el: &Element, attrs: &[Attr]) -> Result<(), String> {
        self.attrs(el, attrs)?;
        self.only_children(el, &["SourceFiles"])?;
        if el.children.len() > 1 {
            return Err(self.error(&el.children[1], "more than one <SourceFiles>"));
        }
        for files in &el.children {
            self.attrs(files, NO_ATTRS)?;
            self.leaf_list(files, "File", NAME_ONLY, 1)?;
        }
        Ok(())
    }

    fn unit_definitions(&self, el: &Element) -> Result<Vec<String>, String> {
        self.attrs(el, NO_ATTRS)?;
        self.only_children(el, &["Unit"])?;
        if el.children.is_empty() {
            return Err(self.error(el, "needs at least one <Unit>"));
        }
        let mut names = Vec::new();
        for unit in &el.children {
            names.push(unit.get("name").unwrap_or_default().to_owned());
            self.attrs(unit, NAME_ONLY)?;
            self.only_children(unit, &["BaseUnit", "DisplayUnit"])?;
            let mut seen_display = false;
            let mut base_units = 0;
            for c in &unit.children {
                if c.name == "BaseUnit" {
                    base_units += 1;
                    if seen_display || base_units > 1 {
                        return Err(self.error(
                            c,
                            "at most one <BaseUnit>, before the <DisplayUnit> elements",
                        ));
                    }
                    self.attrs(c, BASE_UNIT_ATTRS)?;
                } else {
                    seen_display = true;
                    self.attrs(c, DISPLAY_UNIT_ATTRS)?;
                }
                self.only_children(c, &[])?;
            }
        }
        Ok(names)
    }

    /// The single type element of a `<SimpleType>` or `<ScalarVariable>`.
    fn type_element(&self, el: &Element, in_variable: bool) -> Result<VarType, String> {
        let var_type = VarType::from_tag(&el.name).ok_or_else(|| {
            self.error(
                el,
                "expected a type element (Real, Integer, Boolean, String or Enumeration)",
            )
        })?;
        self.attrs(el, &type_attrs(var_type, in_variable))?;
        if var_type == VarType::Enumeration && !in_variable {
            self.only_children(el, &["Item"])?;
            if el.children.is_empty() {
                return Err(self.error(el, "needs at least one <Item>"));
            }
            for item in &el.children {
                self.attrs(
                    item,
                    &[
                        req("name", Text),
                        req("value", Int),
                        opt("description", Text),
                    ],
                )?;
                self.only_children(item, &[])?;
            }
        } else {
            self.only_children(el, &[])?;
        }
        Ok(var_type)
    }

    fn type_definitions(
        &self,
        el: &Element,
        types: &mut HashMap<String, SimpleType>,
    ) -> Result<(), String> {
        self.attrs(el, NO_ATTRS)?;
        self.only_children(el, &["SimpleType"])?;
        if el.children.is_empty() {
            return Err(self.error(el, "needs at least one <SimpleType>"));
        }
        for st in &el.children {
            self.attrs(st, NAME_AND_DESCRIPTION)?;
            let [type_el] = st.children.as_slice() else {
                return Err(self.error(st, "needs exactly one type element"));
            };
            let var_type = self.type_element(type_el, false)?;
            let name = st.get("name").unwrap_or_default().to_owned();
            let unit = type_el.get("unit").map(str::to_owned);
            let (min, max) = (bound(type_el, "min"), bound(type_el, "max"));
            let items = enum_items(type_el);
            let simple = SimpleType {
                var_type,
                unit,
                min,
                max,
                items,
            };
            if types.insert(name, simple).is_some() {
                return Err(self.error(st, "duplicate SimpleType name"));
            }
        }
        Ok(())
    }

    /// Checks `<ModelStructure>`; returns the indices of its `<Outputs>` and
    /// `<InitialUnknowns>`.
    fn model_structure(
        &self,
        el: &Element,
        n_variables: usize,
    ) -> Result<(Vec<usize>, Vec<usize>), String> {
        let (mut outputs, mut initial_unknowns) = (Vec::new(), Vec::new());
        self.attrs(el, NO_ATTRS)?;
        const ORDER: &[&str] = &["Outputs", "Derivatives", "InitialUnknowns"];
        self.only_children(el, ORDER)?;
        let mut last = None;
        for list in &el.children {
            let pos = ORDER.iter().position(|o| *o == list.name);
            if pos <= last {
                return Err(self.error(
                    list,
                    "out of order or repeated (the order is Outputs, Derivatives, InitialUnknowns)",
                ));
            }
            last = pos;
            self.attrs(list, NO_ATTRS)?;
            self.leaf_list(list, "Unknown", UNKNOWN_ATTRS, 1)?;
            for unknown in &list.children {
                let in_range = |i: &str| {
                    i.parse::<usize>()
                        .is_ok_and(|i| (1..=n_variables).contains(&i))
                };
                let index = unknown.get("index").unwrap_or_default().trim();
                if !in_range(index) {
                    return Err(self.error(
                        unknown,
                        format!("index {index} is not a variable (there are {n_variables})"),
                    ));
                }
                let i: usize = index.parse().unwrap_or_default();
                match list.name.as_str() {
                    "Outputs" => outputs.push(i),
                    "InitialUnknowns" => initial_unknowns.push(i),
                    _ => {}
                }
                let dependencies: Vec<&str> = unknown
                    .get("dependencies")
                    .unwrap_or_default()
                    .split_whitespace()
                    .collect();
                if let Some(bad) = dependencies.iter().find(|d| !in_range(d)) {
                    return Err(self.error(
                        unknown,
                        format!("dependency {bad} is not a variable (there are {n_variables})"),
                    ));
                }
                if let Some(kinds) = unknown.get("dependenciesKind") {
                    let n_kinds = kinds.split_whitespace().count();
                    if n_kinds != dependencies.len() {
                        return Err(self.error(
                            unknown,
                            format!(
                                "{n_kinds} dependenciesKind for {} dependencies",
                                dependencies.len()
                            ),
                        ));
                    }
                }
            }
        }
        Ok((outputs, initial_unknowns))
    }

    fn variable(
        &self,
        sv: &Element,
        types: &HashMap<String, SimpleType>,
        n_variables: usize,
    ) -> Result<Variable, String> {
        self.attrs(sv, SCALAR_VARIABLE_ATTRS)?;
        let Some(type_el) = sv.children.first() else {
            return Err(self.error(
                sv,
                "no type element (Real, Integer, Boolean, String or Enumeration)",
            ));
        };
        let var_type = self.type_element(type_el, true)?;
        let mut tool_annotations = Vec::new();
        match &sv.children[1..] {
            [] => {}
            [annotations] if annotations.name == "Annotations" => {
                self.annotations(annotations, 1)?;
                for tool in &annotations.children {
                    for el in &tool.children {
                        tool_annotations.push(ToolAnnotation {
                            tool: tool.get("name").unwrap_or_default().to_owned(),
                            element: el.name.clone(),
                            attributes: el.attrs.clone(),
                        });
                    }
                }
            }
            [other, ..] => {
                return Err(self.error(
                    other,
                    "not allowed here: a <ScalarVariable> holds one type element and then at most one <Annotations>",
                ))
            }
        }
        let declared = match type_el.get("declaredType") {
            None => None,
            Some(t) => {
                let st = types.get(t).ok_or_else(|| {
                    self.error(
                        type_el,
                        format!("declaredType {} is not a SimpleType", quote(t)),
                    )
                })?;
                if st.var_type != var_type {
                    return Err(self.error(
                        type_el,
                        format!(
                            "declaredType {} is {}, not {var_type}",
                            quote(t),
                            st.var_type
                        ),
                    ));
                }
                Some(st)
            }
        };
        if let Some(d) = type_el.get("derivative") {
            let ok = d
                .trim()
                .parse::<usize>()
                .is_ok_and(|i| (1..=n_variables).contains(&i));
            if !ok {
                return Err(self.error(
                    type_el,
                    format!(
                        "derivative {} is not a variable (there are {n_variables})",
                        d.trim()
                    ),
                ));
            }
        }
        let attr = |k: &str| sv.get(k).map(|s| s.trim());
        Ok(Variable {
            name: sv.get("name").unwrap_or_default().to_owned(),
            value_reference: attr("valueReference")
                .and_then(|v| v.parse().ok())
                .unwrap_or_default(),
            var_type,
            causality: attr("causality")
                .and_then(Causality::parse)
                .unwrap_or(Causality::Local),
            variability: attr("variability")
                .and_then(Variability::parse)
                .unwrap_or(Variability::Continuous),
            initial: attr("initial").map(str::to_owned),
            unit: type_el
                .get("unit")
                .map(str::to_owned)
                .or_else(|| declared.and_then(|t| t.unit.clone())),
            display_unit: type_el.get("displayUnit").map(str::to_owned),
            start: type_el.get("start").map(str::to_owned),
            // An Enumeration's range defaults to its items' (FMI 2.0, 2.2.3).
            min: bound(type_el, "min")
                .or_else(|| declared.and_then(|t| t.min))
                .or_else(|| items_bound(declared, Iterator::min)),
            max: bound(type_el, "max")
                .or_else(|| declared.and_then(|t| t.max))
                .or_else(|| items_bound(declared, Iterator::max)),
            description: sv.get("description").map(str::to_owned),
            annotations: tool_annotations,
            declared_type: type_el.get("declaredType").map(str::to_owned),
            items: declared.map(|t| t.items.clone()).unwrap_or_default(),
        })
    }
}

/// The `<Item>`s of an Enumeration type element (FMI 2.0's `<Enumeration>`, FMI
/// 3.0's `<EnumerationType>`), their attributes already checked.
fn enum_items(el: &Element) -> Vec<EnumItem> {
    el.children
        .iter()
        .filter(|c| c.name == "Item")
        .map(|item| EnumItem {
            name: item.get("name").unwrap_or_default().to_owned(),
            value: item
                .get("value")
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or_default(),
            description: item.get("description").map(str::to_owned),
        })
        .collect()
}

/// The smallest or largest item value of an Enumeration type, as the exact f64.
fn items_bound(
    declared: Option<&SimpleType>,
    pick: fn(std::vec::IntoIter<i64>) -> Option<i64>,
) -> Option<f64> {
    let values: Vec<i64> = declared?.items.iter().map(|i| i.value).collect();
    pick(values.into_iter()).map(|v| v as f64)
}

/// A `min` or `max` attribute as a number (its type was checked with the element's).
fn bound(type_el: &Element, key: &str) -> Option<f64> {
    type_el.get(key).and_then(parse_double)
}

struct SimpleType {
    var_type: VarType,
    unit: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    items: Vec<EnumItem>,
}

impl ModelDescription {
    /// Parse and validate `modelDescription.xml` text (a leading byte order mark is allowed).
    /// The error names the line, the element and the reason.
    pub fn from_xml(xml: &str) -> Result<Self, String> {
        let xml = xml.strip_prefix('\u{feff}').unwrap_or(xml);
        let mut checker = Checker {
            xml,
            standard: "FMI 2.0",
        };
        let root = parse_tree(xml)
            .map_err(|(offset, message)| format!("line {}: {message}", checker.line(offset)))?;
        if root.name == "fmiModelDescription" && root.get("fmiVersion").is_some_and(fmi3::is_fmi3) {
            checker.standard = "FMI 3.0";
            return checker.model_description_fmi3(&root);
        }
        checker.model_description(&root)
    }

    /// Parse `modelDescription.xml` bytes: UTF-8 is required (FMI 2.0).
    pub fn from_bytes(xml: &[u8]) -> Result<Self, String> {
        let text = std::str::from_utf8(xml).map_err(|e| {
            let line = xml[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            format!("line {line}: not UTF-8 text")
        })?;
        Self::from_xml(text)
    }

    /// Look a variable up by its exact name.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// Why the variable `name` is not in [`ModelDescription::variables`], if the
    /// description has it under [`ModelDescription::unsupported`].
    pub fn unsupported_reason(&self, name: &str) -> Option<&str> {
        self.unsupported
            .iter()
            .find(|u| u.name == name)
            .map(|u| u.why.as_str())
    }

    /// Up to three variable names close to `name` (edit distance, case, substrings).
    pub fn suggest(&self, name: &str) -> Vec<&str> {
        suggest(name, self.variables.iter().map(|v| v.name.as_str()))
    }
}

impl Checker<'_> {
    fn model_description(&self, root: &Element) -> Result<ModelDescription, String> {
        if root.name != "fmiModelDescription" {
            return Err(self.error(root, "the root element must be <fmiModelDescription>"));
        }
        // The version first: another version's attributes are not FMI 2.0's.
        let version = root.get("fmiVersion").unwrap_or_default();
        if root.get("fmiVersion").is_some() && version != "2.0" {
            return Err(self.error(
                root,
                format!(
                    "fmiVersion is {}; only FMI 2.0 and 3.0 are supported",
                    quote(version)
                ),
            ));
        }
        self.attrs(root, ROOT_ATTRS)?;
        self.root_children(root, ROOT_CHILDREN)?;
        let child = |name: &str| root.children.iter().find(|c| c.name == name);
        let mut md = ModelDescription {
            fmi_version: version.to_owned(),
            model_name: root.get("modelName").unwrap_or_default().to_owned(),
            guid: root.get("guid").unwrap_or_default().to_owned(),
            description: root.get("description").map(str::to_owned),
            ..ModelDescription::default()
        };
        let flag = |el: &Element, key: &str| el.get(key).and_then(parse_bool).unwrap_or(false);
        if let Some(me) = child("ModelExchange") {
            self.interface(me, ME_ATTRS)?;
            md.has_model_exchange = true;
        }
        if let Some(cs) = child("CoSimulation") {
            self.interface(cs, CS_ATTRS)?;
            md.cs_model_identifier = cs.get("modelIdentifier").map(str::to_owned);
            md.can_handle_variable_step = flag(cs, "canHandleVariableCommunicationStepSize");
            md.can_get_and_set_fmu_state = flag(cs, "canGetAndSetFMUstate");
            md.can_serialize_fmu_state = flag(cs, "canSerializeFMUstate");
            md.can_be_instantiated_only_once_per_process =
                flag(cs, "canBeInstantiatedOnlyOncePerProcess");
        }
        if !md.has_model_exchange && md.cs_model_identifier.is_none() {
            return Err(self.error(
                root,
                "neither <ModelExchange> nor <CoSimulation> is present",
            ));
        }
        if let Some(units) = child("UnitDefinitions") {
            md.unit_names = self.unit_definitions(units)?;
        }
        let mut types = HashMap::new();
        if let Some(defs) = child("TypeDefinitions") {
            self.type_definitions(defs, &mut types)?;
        }
        if let Some(categories) = child("LogCategories") {
            self.attrs(categories, NO_ATTRS)?;
            self.leaf_list(categories, "Category", NAME_AND_DESCRIPTION, 1)?;
            md.log_categories = categories
                .children
                .iter()
                .map(|c| c.get("name").unwrap_or_default().to_owned())
                .collect();
        }
        if let Some(de) = child("DefaultExperiment") {
            self.attrs(de, DEFAULT_EXPERIMENT_ATTRS)?;
            self.only_children(de, &[])?;
            let num = |key: &str| de.get(key).and_then(parse_double);
            md.default_start = num("startTime");
            md.default_stop = num("stopTime");
            md.default_step = num("stepSize");
            md.default_tolerance = num("tolerance");
        }
        if let Some(vendor) = child("VendorAnnotations") {
            self.annotations(vendor, 0)?;
        }
        let Some(variables) = child("ModelVariables") else {
            return Err(self.error(root, "the required element <ModelVariables> is missing"));
        };
        self.attrs(variables, NO_ATTRS)?;
        self.only_children(variables, &["ScalarVariable"])?;
        let n_variables = variables.children.len();
        for sv in &variables.children {
            let v = self.variable(sv, &types, n_variables)?;
            if md
                .by_name
                .insert(v.name.clone(), md.variables.len())
                .is_some()
            {
                return Err(self.error(sv, "duplicate variable name"));
            }
            md.variables.push(v);
        }
        let Some(structure) = child("ModelStructure") else {
            return Err(self.error(root, "the required element <ModelStructure> is missing"));
        };
        (md.outputs, md.initial_unknowns) = self.model_structure(structure, n_variables)?;
        Ok(md)
    }
}

/// Up to three candidates close to `name`.
pub fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let lname = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = candidates
        .filter_map(|c| {
            let lc = c.to_lowercase();
            let d = levenshtein(&lname, &lc);
            let limit = (name.chars().count().max(c.chars().count()) / 3).max(1);
            if d <= limit {
                Some((d, c))
            } else if lname.len() >= 3 && (lc.contains(&lname) || lname.contains(&lc)) {
                Some((limit + 1, c))
            } else {
                None
            }
        })
        .collect();
    scored.sort();
    scored.into_iter().take(3).map(|(_, c)| c).collect()
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}
