//! The FMI 3.0 modelDescription generated from each FMU's XML, read by two independent
//! readers: fmi2_schema's strict FMI 3.0 reader (the master's) and rust-fmi's
//! `fmi-schema`. Both must see the same model: token, interface, variables (name, value
//! reference, causality, variability), the independent `time`, and the outputs.

use fmi_schema::fmi3::Fmi3ModelDescription;
use fmi_schema::traits::FmiModelDescription;
use std::path::PathBuf;

/// `Parameter` -> `parameter`: fmi-schema's enum names as the XML spells them.
fn xml_name(debug: String) -> String {
    let mut c = debug.chars();
    c.next()
        .map(|f| f.to_lowercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

/// `xml` without the attributes `key="..."` (each preceded by a space).
fn without_attribute(xml: &str, key: &str) -> String {
    let pattern = format!(" {key}=\"");
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(i) = rest.find(&pattern) {
        out.push_str(&rest[..i]);
        let after = &rest[i + pattern.len()..];
        rest = after.find('"').map_or("", |j| &after[j + 1..]);
    }
    out.push_str(rest);
    out
}

fn sources() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription");
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let id = name.strip_suffix(".xml")?.to_owned();
            Some((id, std::fs::read_to_string(e.path()).unwrap()))
        })
        .collect();
    out.sort();
    assert!(out.len() >= 5, "{} XMLs in modelDescription/", out.len());
    out
}

#[test]
fn both_readers_see_the_same_fmi3_model() {
    for (id, fmi2) in sources() {
        let xml = fmu_codegen::fmi3::model_description(&fmi2).unwrap();
        let ours = fmi2_schema::ModelDescription::from_xml(&xml)
            .unwrap_or_else(|e| panic!("{id}: fmi2_schema: {e}"));
        // fmi-schema 0.8 refuses the Float64 attributes unit, displayUnit, nominal,
        // relativeQuantity and unbounded, which fmi3AttributeGroups.xsd allows (fmpy's
        // validate_fmu accepts the documents): it reads them without those.
        let stripped = [
            "unit",
            "displayUnit",
            "nominal",
            "relativeQuantity",
            "unbounded",
        ]
        .iter()
        .fold(xml.clone(), |x, key| without_attribute(&x, key));
        // Nor the element content of tool annotations, which fmi3Annotation.xsd
        // allows (xs:any): the project's strict-bound annotations go.
        let stripped = without_annotations(&stripped);
        assert!(
            !stripped.contains(" unit=\"") && xml.contains(" unit=\""),
            "{id}"
        );
        let theirs = Fmi3ModelDescription::deserialize(&stripped)
            .unwrap_or_else(|e| panic!("{id}: fmi-schema: {e:?}"));
        assert_eq!(theirs.fmi_version, "3.0");
        assert_eq!(theirs.instantiation_token, ours.guid, "{id}");
        let cs = theirs
            .co_simulation
            .as_ref()
            .expect("a CoSimulation interface");
        assert_eq!(
            Some(cs.model_identifier.clone()),
            ours.cs_model_identifier,
            "{id}"
        );
        // fmi-schema 0.8 lists no Enumeration variables among its model variables.
        let mut a: Vec<(String, u32, String, String)> = ours
            .variables
            .iter()
            .filter(|v| v.var_type != fmi2_schema::VarType::Enumeration)
            .map(|v| {
                (
                    v.name.clone(),
                    v.value_reference,
                    v.causality.to_string(),
                    v.variability.to_string(),
                )
            })
            .collect();
        let mut b: Vec<(String, u32, String, String)> = theirs
            .model_variables
            .iter_abstract()
            .map(|v| {
                (
                    v.name().to_owned(),
                    v.value_reference(),
                    xml_name(format!("{:?}", v.causality())),
                    xml_name(format!("{:?}", v.variability())),
                )
            })
            .collect();
        a.sort();
        b.sort();
        assert_eq!(a, b, "{id}: the variables differ between the readers");
        assert!(
            a.iter().any(|v| v.0 == "time" && v.2 == "independent"),
            "{id}"
        );
        let outputs_ours: Vec<u32> = ours
            .outputs
            .iter()
            .map(|&i| ours.variables[i - 1].value_reference)
            .collect();
        let outputs_theirs: Vec<u32> = theirs
            .model_structure
            .outputs()
            .map(|u| u.value_reference)
            .collect();
        assert_eq!(outputs_ours, outputs_theirs, "{id}: outputs");
        assert!(!outputs_ours.is_empty(), "{id}");
    }
}

/// `xml` without its `<Annotations>...</Annotations>` blocks.
fn without_annotations(xml: &str) -> String {
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(start) = rest.find("<Annotations>") {
        out.push_str(&rest[..start]);
        let end = rest[start..]
            .find("</Annotations>")
            .expect("a closed <Annotations>");
        rest = &rest[start + end + "</Annotations>".len()..];
    }
    out.push_str(rest);
    out
}
