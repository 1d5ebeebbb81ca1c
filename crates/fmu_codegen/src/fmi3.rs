//! The FMI 3.0 modelDescription of an FMU, generated from its FMI 2.0 source
//! `modelDescription/<Name>.xml`: one XML source for both archives.
//!
//! The source is first read by `fmi2_schema`'s strict reader. The FMI 3.0
//! document then keeps its units, log categories, default experiment and
//! variables with their causality, variability, initial, start, min, max,
//! unit and description, with these changes the FMI 3.0 standard makes:
//! - `fmiVersion="3.0"`, the `guid` becomes the `instantiationToken`;
//! - Real, Integer, Boolean and String become Float64, Int32, Boolean and
//!   String (a String's start is a `<Start value=".."/>` element);
//! - the `<CoSimulation>` flags take their FMI 3.0 names and the export
//!   layer's answers (`hasEventMode="false"`, no intermediate update);
//! - the independent variable `time` (FMI 3.0 requires exactly one) is added
//!   with the value reference one past the largest, which the export layer's
//!   `fmi3GetFloat64` answers with the FMU's time;
//! - `<ModelStructure>` names variables by value reference: `<Output>`,
//!   `<ContinuousStateDerivative>` and `<InitialUnknown>` elements, the
//!   latter also for every calculated parameter, as FMI 3.0 asks.
//!
//! - an FMI 2.0 `<SimpleType>` with an `<Enumeration>` becomes an FMI 3.0
//!   `<EnumerationType>` with the same items, and an Enumeration variable an
//!   `<Enumeration declaredType="..">` (read and written with fmi3GetInt64 and
//!   fmi3SetInt64).
//!
//! What the project's XMLs do not use and FMI 3.0 spells differently (other
//! `<SimpleType>`s, `<VendorAnnotations>`, Model Exchange) is refused with a
//! named error rather than translated approximately.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// One element of the source, without comments and text.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
}

fn element(start: &BytesStart) -> Result<Element, String> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in start.attributes() {
        let a = a.map_err(|e| format!("<{name}>: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|e| format!("<{name}> {key}: {e}"))?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
    })
}

/// The element tree of `xml` (its root).
fn tree(xml: &str) -> Result<Element, String> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("XML error at byte {}: {e}", reader.buffer_position()))?;
        match event {
            Event::Start(s) => stack.push(element(&s)?),
            Event::Empty(s) => {
                let e = element(&s)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::End(_) => {
                let e = stack.pop().ok_or("unbalanced end tag")?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    root.ok_or_else(|| "no root element".into())
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

/// ` key="value"` for each pair.
fn attrs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    pairs
        .into_iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

/// The attributes of `e` named in `keep`, renamed as given, in the source's order.
fn kept<'a>(e: &'a Element, keep: &[(&str, &'a str)]) -> Vec<(&'a str, &'a str)> {
    e.attrs
        .iter()
        .filter_map(|(k, v)| {
            keep.iter()
                .find(|(from, _)| from == k)
                .map(|(_, to)| (*to, v.as_str()))
        })
        .collect()
}

/// Refuses an attribute of `e` that neither `keep` nor `drop` names.
fn check_known(e: &Element, keep: &[(&str, &str)], drop: &[&str]) -> Result<(), String> {
    for (k, _) in &e.attrs {
        if !keep.iter().any(|(from, _)| from == k) && !drop.contains(&k.as_str()) {
            return Err(format!(
                "<{}> attribute {k}: not translated to FMI 3.0 by this generator",
                e.name
            ));
        }
    }
    Ok(())
}

const ROOT_ATTRS: &[(&str, &str)] = &[
    ("modelName", "modelName"),
    ("guid", "instantiationToken"),
    ("description", "description"),
    ("author", "author"),
    ("version", "version"),
    ("copyright", "copyright"),
    ("license", "license"),
    ("generationTool", "generationTool"),
    ("generationDateAndTime", "generationDateAndTime"),
    ("variableNamingConvention", "variableNamingConvention"),
];
/// FMI 2.0 attributes with no FMI 3.0 counterpart (namespaces, the count of
/// event indicators, FMI 2.0-only capability flags).
const ROOT_DROPPED: &[&str] = &[
    "fmiVersion",
    "numberOfEventIndicators",
    "xmlns:xsi",
    "xsi:noNamespaceSchemaLocation",
];

const CS_ATTRS: &[(&str, &str)] = &[
    ("modelIdentifier", "modelIdentifier"),
    ("needsExecutionTool", "needsExecutionTool"),
    (
        "canBeInstantiatedOnlyOncePerProcess",
        "canBeInstantiatedOnlyOncePerProcess",
    ),
    ("canGetAndSetFMUstate", "canGetAndSetFMUState"),
    ("canSerializeFMUstate", "canSerializeFMUState"),
    (
        "providesDirectionalDerivative",
        "providesDirectionalDerivatives",
    ),
    (
        "canHandleVariableCommunicationStepSize",
        "canHandleVariableCommunicationStepSize",
    ),
    ("maxOutputDerivativeOrder", "maxOutputDerivativeOrder"),
];
const CS_DROPPED: &[&str] = &[
    "canInterpolateInputs",
    "canRunAsynchronuously",
    "canNotUseMemoryManagementFunctions",
];

const VAR_ATTRS: &[(&str, &str)] = &[
    ("name", "name"),
    ("valueReference", "valueReference"),
    ("description", "description"),
    ("causality", "causality"),
    ("variability", "variability"),
    ("initial", "initial"),
    (
        "canHandleMultipleSetPerTimeInstant",
        "canHandleMultipleSetPerTimeInstant",
    ),
];

const REAL_ATTRS: &[(&str, &str)] = &[
    ("quantity", "quantity"),
    ("unit", "unit"),
    ("displayUnit", "displayUnit"),
    ("relativeQuantity", "relativeQuantity"),
    ("min", "min"),
    ("max", "max"),
    ("nominal", "nominal"),
    ("unbounded", "unbounded"),
    ("start", "start"),
    ("reinit", "reinit"),
];
const INTEGER_ATTRS: &[(&str, &str)] = &[
    ("quantity", "quantity"),
    ("min", "min"),
    ("max", "max"),
    ("start", "start"),
];
const BOOLEAN_ATTRS: &[(&str, &str)] = &[("start", "start")];
const ENUMERATION_ATTRS: &[(&str, &str)] = &[
    ("declaredType", "declaredType"),
    ("quantity", "quantity"),
    ("min", "min"),
    ("max", "max"),
    ("start", "start"),
];

/// The independent variable's name and the unit it is declared in.
pub const TIME_NAME: &str = "time";

/// The FMI 3.0 `modelDescription.xml` of the FMI 2.0 document `fmi2_xml`.
pub fn model_description(fmi2_xml: &str) -> Result<String, String> {
    let md = fmi2_schema::ModelDescription::from_xml(fmi2_xml)?;
    if md.has_model_exchange {
        return Err("<ModelExchange>: the FMI 3.0 generator writes Co-Simulation only".into());
    }
    let root = tree(fmi2_xml)?;
    check_known(&root, ROOT_ATTRS, ROOT_DROPPED)?;
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<fmiModelDescription fmiVersion=\"3.0\"{}>",
        attrs(kept(&root, ROOT_ATTRS))
    );
    let variables = root.child("ModelVariables").ok_or("no <ModelVariables>")?;
    let vrs: Vec<u32> = md.variables.iter().map(|v| v.value_reference).collect();
    let time_vr = vrs.iter().map(|v| v.saturating_add(1)).max().unwrap_or(0);
    if md.variable(TIME_NAME).is_some() {
        return Err(format!(
            "a variable is named \"{TIME_NAME}\", the name FMI 3.0's independent variable takes"
        ));
    }
    for e in &root.children {
        match e.name.as_str() {
            "CoSimulation" => {
                check_known(e, CS_ATTRS, CS_DROPPED)?;
                if let Some(c) = e.children.first() {
                    return Err(format!("<CoSimulation><{}>: not translated", c.name));
                }
                let _ = writeln!(
                    out,
                    "  <CoSimulation{} hasEventMode=\"false\" mightReturnEarlyFromDoStep=\"false\" providesIntermediateUpdate=\"false\"/>",
                    attrs(kept(e, CS_ATTRS))
                );
            }
            "UnitDefinitions" => unit_definitions(&mut out, e, &md)?,
            "TypeDefinitions" => type_definitions(&mut out, e)?,
            "LogCategories" => {
                out.push_str("  <LogCategories>\n");
                for c in &e.children {
                    let _ = writeln!(
                        out,
                        "    <Category{}/>",
                        attrs(kept(c, &[("name", "name"), ("description", "description")]))
                    );
                }
                out.push_str("  </LogCategories>\n");
            }
            "DefaultExperiment" => {
                let keep = [
                    ("startTime", "startTime"),
                    ("stopTime", "stopTime"),
                    ("tolerance", "tolerance"),
                    ("stepSize", "stepSize"),
                ];
                let _ = writeln!(out, "  <DefaultExperiment{}/>", attrs(kept(e, &keep)));
            }
            "ModelVariables" | "ModelStructure" => {}
            other => {
                return Err(format!(
                    "<{other}>: not translated to FMI 3.0 by this generator"
                ))
            }
        }
    }
    if root.child("UnitDefinitions").is_none() {
        out.push_str("  <UnitDefinitions>\n");
        out.push_str("    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\n");
        out.push_str("  </UnitDefinitions>\n");
    }
    out.push_str("  <ModelVariables>\n");
    let _ = writeln!(
        out,
        "    <Float64 name=\"{TIME_NAME}\" valueReference=\"{time_vr}\" causality=\"independent\" variability=\"continuous\" unit=\"s\" description=\"Simulation time\"/>"
    );
    for v in &variables.children {
        variable(&mut out, v, &vrs)?;
    }
    out.push_str("  </ModelVariables>\n");
    model_structure(&mut out, root.child("ModelStructure"), &md, &vrs)?;
    out.push_str("</fmiModelDescription>\n");
    Ok(out)
}

/// The units as they are (FMI 3.0 keeps `<BaseUnit>` and `<DisplayUnit>`),
/// with `s` added for `time` if the source lacks it.
fn unit_definitions(
    out: &mut String,
    e: &Element,
    md: &fmi2_schema::ModelDescription,
) -> Result<(), String> {
    out.push_str("  <UnitDefinitions>\n");
    for u in &e.children {
        let _ = write!(out, "    <Unit{}>", attrs(kept(u, &[("name", "name")])));
        for c in &u.children {
            match c.name.as_str() {
                "BaseUnit" | "DisplayUnit" => {
                    let pairs: Vec<_> = c
                        .attrs
                        .iter()
                        .map(|(k, v)| (k.as_str(), v.as_str()))
                        .collect();
                    let _ = write!(out, "<{}{}/>", c.name, attrs(pairs));
                }
                other => return Err(format!("<Unit><{other}>: not translated")),
            }
        }
        out.push_str("</Unit>\n");
    }
    if !md.unit_names.iter().any(|u| u == "s") {
        out.push_str("    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\n");
    }
    out.push_str("  </UnitDefinitions>\n");
    Ok(())
}

/// One `<ScalarVariable>` as its FMI 3.0 element.
fn variable(out: &mut String, sv: &Element, vrs: &[u32]) -> Result<(), String> {
    let name = sv.attr("name").unwrap_or("?");
    check_known(sv, VAR_ATTRS, &[])?;
    let (ty, annotations) = match sv.children.as_slice() {
        [ty] => (ty, String::new()),
        [ty, a] if a.name == "Annotations" => (ty, annotations(name, a)?),
        _ => {
            return Err(format!(
                "variable {name}: one type element (and at most one <Annotations>) expected"
            ))
        }
    };
    let (tag, keep) = match ty.name.as_str() {
        "Real" => ("Float64", REAL_ATTRS),
        "Integer" => ("Int32", INTEGER_ATTRS),
        "Boolean" => ("Boolean", BOOLEAN_ATTRS),
        "Enumeration" => ("Enumeration", ENUMERATION_ATTRS),
        "String" => ("String", &[][..]),
        other => {
            return Err(format!(
                "variable {name}: <{other}> is not translated to FMI 3.0 by this generator"
            ))
        }
    };
    let drop: &[&str] = if tag == "String" { &["start"] } else { &[] };
    let extra: &[(&str, &str)] = if tag == "Float64" {
        &[("derivative", "derivative")]
    } else {
        &[]
    };
    let known: Vec<_> = keep.iter().chain(extra).copied().collect();
    check_known(ty, &known, drop)?;
    let mut pairs = kept(sv, VAR_ATTRS);
    pairs.extend(kept(ty, keep));
    let derivative = match ty.attr("derivative") {
        Some(i) => {
            let vr = index_to_vr(i, vrs).map_err(|e| format!("variable {name}: derivative {e}"))?;
            format!(" derivative=\"{vr}\"")
        }
        None => String::new(),
    };
    let start = match (tag, ty.attr("start")) {
        ("String", Some(start)) => format!("      <Start value=\"{}\"/>\n", escape(start)),
        _ => String::new(),
    };
    if annotations.is_empty() && start.is_empty() {
        let _ = writeln!(out, "    <{tag}{}{derivative}/>", attrs(pairs));
    } else {
        let _ = writeln!(
            out,
            "    <{tag}{}{derivative}>\n{annotations}{start}    </{tag}>",
            attrs(pairs)
        );
    }
    Ok(())
}

/// A variable's `<Annotations>`: FMI 2.0's `<Tool name="t">` becomes FMI 3.0's
/// `<Annotation type="t">`, holding the same (attribute-only) elements.
fn annotations(name: &str, a: &Element) -> Result<String, String> {
    let mut out = String::from("      <Annotations>\n");
    for tool in &a.children {
        let Some(t) = tool.attr("name").filter(|_| tool.name == "Tool") else {
            return Err(format!(
                "variable {name}: <Annotations> holds <Tool name=..> elements only"
            ));
        };
        let _ = writeln!(out, "        <Annotation type=\"{}\">", escape(t));
        for el in &tool.children {
            if !el.children.is_empty() {
                return Err(format!(
                    "variable {name}: nested content in <{}> is not translated to FMI 3.0",
                    el.name
                ));
            }
            let pairs = el.attrs.iter().map(|(k, v)| (k.as_str(), v.as_str()));
            let _ = writeln!(out, "          <{}{}/>", el.name, attrs(pairs));
        }
        out.push_str("        </Annotation>\n");
    }
    out.push_str("      </Annotations>\n");
    Ok(out)
}

/// FMI 2.0's `<TypeDefinitions>` of Enumerations as FMI 3.0's
/// `<EnumerationType>`s.
fn type_definitions(out: &mut String, e: &Element) -> Result<(), String> {
    out.push_str("  <TypeDefinitions>\n");
    for st in &e.children {
        let name = st.attr("name").unwrap_or("?");
        let ([en], "SimpleType") = (st.children.as_slice(), st.name.as_str()) else {
            return Err(format!(
                "<TypeDefinitions><{}> {name}: not translated",
                st.name
            ));
        };
        if en.name != "Enumeration" {
            return Err(format!(
                "<SimpleType name=\"{name}\"><{}>: only Enumerations are translated",
                en.name
            ));
        }
        check_known(en, &[("quantity", "quantity")], &[])?;
        let mut pairs = kept(st, &[("name", "name"), ("description", "description")]);
        pairs.extend(kept(en, &[("quantity", "quantity")]));
        let _ = writeln!(out, "    <EnumerationType{}>", attrs(pairs));
        for item in &en.children {
            let keep = [
                ("name", "name"),
                ("value", "value"),
                ("description", "description"),
            ];
            check_known(item, &keep, &[])?;
            let _ = writeln!(out, "      <Item{}/>", attrs(kept(item, &keep)));
        }
        out.push_str("    </EnumerationType>\n");
    }
    out.push_str("  </TypeDefinitions>\n");
    Ok(())
}

/// The value reference of the variable a 1-based `<ModelVariables>` index names.
fn index_to_vr(index: &str, vrs: &[u32]) -> Result<u32, String> {
    let i: usize = index
        .trim()
        .parse()
        .map_err(|_| format!("index {index:?} is not a number"))?;
    i.checked_sub(1)
        .and_then(|k| vrs.get(k))
        .copied()
        .ok_or_else(|| format!("index {i} is outside the {} variables", vrs.len()))
}

fn unknown(out: &mut String, tag: &str, u: &Element, vrs: &[u32]) -> Result<(), String> {
    let vr = index_to_vr(u.attr("index").unwrap_or(""), vrs)?;
    let mut line = format!("    <{tag} valueReference=\"{vr}\"");
    if let Some(deps) = u.attr("dependencies") {
        let deps = deps
            .split_whitespace()
            .map(|d| index_to_vr(d, vrs).map(|v| v.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let _ = write!(line, " dependencies=\"{}\"", deps.join(" "));
    }
    if let Some(kinds) = u.attr("dependenciesKind") {
        let _ = write!(line, " dependenciesKind=\"{}\"", escape(kinds));
    }
    line.push_str("/>\n");
    out.push_str(&line);
    Ok(())
}

fn model_structure(
    out: &mut String,
    ms: Option<&Element>,
    md: &fmi2_schema::ModelDescription,
    vrs: &[u32],
) -> Result<(), String> {
    out.push_str("  <ModelStructure>\n");
    let section = |name: &str| -> Vec<&Element> {
        ms.and_then(|m| m.child(name))
            .map(|s| s.children.iter().collect())
            .unwrap_or_default()
    };
    for u in section("Outputs") {
        unknown(out, "Output", u, vrs)?;
    }
    for u in section("Derivatives") {
        unknown(out, "ContinuousStateDerivative", u, vrs)?;
    }
    // FMI 2.0's initial unknowns, then the calculated parameters FMI 3.0 adds,
    // in the order of the variables.
    let mut initial: BTreeMap<usize, Option<&Element>> = BTreeMap::new();
    for u in section("InitialUnknowns") {
        let i = u.attr("index").and_then(|i| i.trim().parse::<usize>().ok());
        initial.insert(i.unwrap_or(0), Some(u));
    }
    for (k, v) in md.variables.iter().enumerate() {
        if v.causality == fmi2_schema::Causality::CalculatedParameter {
            initial.entry(k + 1).or_insert(None);
        }
    }
    for (index, u) in initial {
        match u {
            Some(u) => unknown(out, "InitialUnknown", u, vrs)?,
            None => {
                let vr = index_to_vr(&index.to_string(), vrs)?;
                let _ = writeln!(out, "    <InitialUnknown valueReference=\"{vr}\"/>");
            }
        }
    }
    out.push_str("  </ModelStructure>\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAIN: &str = include_str!("../../../modelDescription/Gain.xml");

    #[test]
    fn gain_becomes_an_fmi3_document_with_time_and_value_references() {
        let x = model_description(GAIN).unwrap();
        assert!(x.contains("fmiVersion=\"3.0\""));
        assert!(x.contains("instantiationToken=\"{3a0c7d52-8e41-4b6f-a2d9-5c1e7f90b6a3}\""));
        assert!(!x.contains("guid="));
        assert!(x.contains("canGetAndSetFMUState=\"true\""));
        assert!(!x.contains("canInterpolateInputs"));
        // time takes the value reference after y's (2).
        assert!(x.contains("<Float64 name=\"time\" valueReference=\"3\" causality=\"independent\""));
        assert!(x.contains("<Float64 name=\"k\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\" description=\"Gain\" unit=\"1\" start=\"2\"/>"));
        // Outputs/Unknown index 3 (y, vr 2) depending on index 1 (u, vr 0).
        assert!(x.contains("<Output valueReference=\"2\" dependencies=\"0\"/>"));
        assert!(x.contains("<InitialUnknown valueReference=\"2\"/>"));
        assert!(x.contains("<Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>"));
    }

    #[test]
    fn a_string_start_becomes_a_start_element_and_integers_int32() {
        let src = GAIN.replace(
            "<!-- 2 --><ScalarVariable name=\"k\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\" description=\"Gain\"><Real unit=\"1\" start=\"2\"/></ScalarVariable>",
            "<ScalarVariable name=\"k\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\" description=\"File\"><String start=\"a&amp;b\"/></ScalarVariable>",
        );
        assert_ne!(src, GAIN);
        let x = model_description(&src).unwrap();
        assert!(x.contains("<String name=\"k\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\" description=\"File\">\n      <Start value=\"a&amp;b\"/>\n    </String>"), "{x}");
        let src = GAIN.replace(
            "<Real unit=\"1\" start=\"2\"/>",
            "<Integer start=\"2\" min=\"1\"/>",
        );
        let x = model_description(&src).unwrap();
        assert!(x.contains("<Int32 name=\"k\" valueReference=\"1\" causality=\"parameter\" variability=\"fixed\" description=\"Gain\" start=\"2\" min=\"1\"/>"), "{x}");
    }

    #[test]
    fn what_fmi3_spells_differently_is_refused_by_name() {
        let src = GAIN.replace(
            "<Real unit=\"1\" start=\"2\"/>",
            "<Enumeration declaredType=\"E\" start=\"1\"/>",
        );
        let e = model_description(&src).unwrap_err();
        assert!(
            e.contains("Enumeration") || e.contains("declaredType"),
            "{e}"
        );
        let src = GAIN.replace("name=\"u\"", "name=\"time\"");
        let e = model_description(&src).unwrap_err();
        assert!(e.contains("named \"time\""), "{e}");
    }

    #[test]
    fn a_calculated_parameter_becomes_an_initial_unknown() {
        let src = GAIN.replace(
            "causality=\"parameter\" variability=\"fixed\" description=\"Gain\"><Real unit=\"1\" start=\"2\"/>",
            "causality=\"calculatedParameter\" variability=\"fixed\" initial=\"calculated\" description=\"Gain\"><Real unit=\"1\"/>",
        );
        let x = model_description(&src).unwrap();
        assert!(x.contains("<InitialUnknown valueReference=\"1\"/>\n    <InitialUnknown valueReference=\"2\"/>"), "{x}");
    }
}
