//! The master reads every standard-conforming FMI 2.0 modelDescription.xml and refuses the
//! schema's violations. Variants of each bundled FMU's own model description are generated
//! with the optional attributes and elements of the schema added (namespaces, BOM, comments,
//! processing instructions, annotations in variables, unit and type definitions, vendor
//! annotations, ModelExchange next to CoSimulation, source files, derivatives, ...), packed
//! with the FMU's real binary: `check` (Plan::from_file) and `run` accept them and the run's
//! results are bit-identical to the unmodified FMU's. Negative variants are refused with the
//! file, the line, the element and the reason. Needs `cargo xtask bundle` for all five FMUs
//! (OmibUpfc is built if missing).

mod common;

use std::path::{Path, PathBuf};

use common::{
    bundled_fmu, lit, model_description_of, models, with_model_description, write_description,
};
use cosim::{ArchiveModel, Causality, ModelDescription, Plan, System, VarType};

/// One optional feature of the schema added to a model description.
struct Addition {
    name: &'static str,
    apply: fn(&str) -> String,
}

fn insert_after(xml: &str, anchor: &str, text: &str) -> String {
    let i = xml
        .find(anchor)
        .unwrap_or_else(|| panic!("{anchor:?} not found"))
        + anchor.len();
    format!("{}{text}{}", &xml[..i], &xml[i..])
}

fn insert_before(xml: &str, anchor: &str, text: &str) -> String {
    let i = xml
        .find(anchor)
        .unwrap_or_else(|| panic!("{anchor:?} not found"));
    format!("{}{text}{}", &xml[..i], &xml[i..])
}

/// The `modelIdentifier` of the `<CoSimulation>` element.
fn model_identifier(xml: &str) -> String {
    let cs = &xml[xml.find("<CoSimulation").unwrap()..];
    let start = cs.find("modelIdentifier=\"").unwrap() + "modelIdentifier=\"".len();
    cs[start..start + cs[start..].find('"').unwrap()].to_owned()
}

/// Number of `<ScalarVariable` in the text.
fn n_variables(xml: &str) -> usize {
    xml.matches("<ScalarVariable").count()
}

/// Add attributes to each start tag `<tag ` (also `<tag>`/`<tag/>`) that lacks them.
fn add_attributes(xml: &str, tag: &str, attrs: &[(&str, &str)]) -> String {
    let mut out = String::with_capacity(xml.len() * 2);
    let mut rest = xml;
    let open = format!("<{tag}");
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        if !after.starts_with([' ', '>', '/', '\n', '\t', '\r']) {
            out.push_str(&rest[..i + open.len()]);
            rest = after;
            continue;
        }
        let end = after.find('>').unwrap();
        let body = &after[..end];
        out.push_str(&rest[..i + open.len()]);
        for (k, v) in attrs {
            if !body.contains(&format!(" {k}=")) && !body.contains(&format!("\n{k}=")) {
                out.push_str(&format!(" {k}=\"{v}\""));
            }
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

const ADDITIONS: &[Addition] = &[
    Addition {
        name: "BOM, comments and processing instructions",
        apply: |xml| {
            let xml = insert_after(
                xml,
                "?>",
                "\n<!-- a comment before the root -->\n<?vendor-tool some data?>",
            );
            let xml = insert_after(
                &xml,
                "<ModelVariables>",
                "<!-- inside ModelVariables --><?pi x?>",
            );
            let xml = insert_after(&xml, "<ModelStructure>", "\n<!-- a comment -->");
            format!("\u{feff}{xml}")
        },
    },
    Addition {
        name: "namespaces and schema location on the root",
        apply: |xml| {
            insert_after(
                xml,
                "<fmiModelDescription",
                " xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" \
                 xsi:noNamespaceSchemaLocation=\"http://fmi-standard.org/downloads/fmi2ModelDescription.xsd\" \
                 xmlns:vendor=\"urn:example:vendor\" vendor:extra=\"anything\"",
            )
        },
    },
    Addition {
        name: "every optional root attribute",
        apply: |xml| {
            add_attributes(
                xml,
                "fmiModelDescription",
                &[
                    ("description", "d"),
                    ("author", "a"),
                    ("version", "1"),
                    ("copyright", "c &amp; c &#169;"),
                    ("license", "l"),
                    ("generationTool", "g"),
                    ("generationDateAndTime", "2024-05-01T12:00:00Z"),
                    ("variableNamingConvention", "structured"),
                    ("numberOfEventIndicators", "0"),
                ],
            )
        },
    },
    Addition {
        name: "ModelExchange alongside CoSimulation, SourceFiles, every interface attribute",
        apply: |xml| {
            let id = model_identifier(xml);
            let xml = add_attributes(
                xml,
                "CoSimulation",
                &[
                    ("needsExecutionTool", "false"),
                    ("canHandleVariableCommunicationStepSize", "true"),
                    ("canInterpolateInputs", "false"),
                    ("maxOutputDerivativeOrder", "0"),
                    ("canRunAsynchronuously", "false"),
                    ("canBeInstantiatedOnlyOncePerProcess", "false"),
                    ("canNotUseMemoryManagementFunctions", "false"),
                    ("providesDirectionalDerivative", "false"),
                ],
            );
            // <CoSimulation .../> gets a <SourceFiles> child.
            let cs = xml.find("<CoSimulation").unwrap();
            let close = cs + xml[cs..].find("/>").unwrap();
            let xml = format!(
                "{}><SourceFiles><File name=\"src/lib.rs\"/><File name=\"src/model.rs\"/></SourceFiles></CoSimulation>{}",
                &xml[..close],
                &xml[close + 2..]
            );
            insert_before(
                &xml,
                "<CoSimulation",
                &format!(
                    "<ModelExchange modelIdentifier=\"{id}\" needsExecutionTool=\"false\" \
                     completedIntegratorStepNotNeeded=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
                     canNotUseMemoryManagementFunctions=\"false\" canGetAndSetFMUstate=\"false\" \
                     canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\">\
                     <SourceFiles><File name=\"me.c\"/></SourceFiles></ModelExchange>\n  "
                ),
            )
        },
    },
    Addition {
        name: "units with BaseUnit and DisplayUnit",
        apply: |xml| {
            insert_after(
                xml,
                "<UnitDefinitions>",
                "<Unit name=\"cosim_test_speed\"><BaseUnit kg=\"0\" m=\"1\" s=\"-1\" A=\"0\" K=\"0\" mol=\"0\" cd=\"0\" rad=\"0\" factor=\"1\" offset=\"0\"/>\
                 <DisplayUnit name=\"km/h\" factor=\"3.6\" offset=\"0\"/><DisplayUnit name=\"mph\" factor=\"2.2369\"/></Unit>\
                 <Unit name=\"cosim_test_none\"/>",
            )
        },
    },
    Addition {
        name: "TypeDefinitions, declaredType, Enumeration items and new variables",
        apply: |xml| {
            let n = n_variables(xml);
            // Into the FMU's own <TypeDefinitions> (its Enumerations) when it has them.
            let xml = if xml.contains("<TypeDefinitions>") {
                xml.replacen("<TypeDefinitions>", "<TypeDefinitions>\u{0}", 1)
            } else {
                insert_after(
                    xml,
                    "</UnitDefinitions>",
                    "<TypeDefinitions>\u{0}</TypeDefinitions>",
                )
            };
            let xml = xml.replacen(
                "\u{0}",
                "\
                 <SimpleType name=\"cosim_test.Speed\" description=\"a speed\"><Real quantity=\"Velocity\" unit=\"cosim_test_speed\" displayUnit=\"km/h\" relativeQuantity=\"false\" min=\"-1e3\" max=\"1E3\" nominal=\"10\" unbounded=\"false\"/></SimpleType>\
                 <SimpleType name=\"cosim_test.Count\"><Integer quantity=\"Count\" min=\"0\" max=\"100\"/></SimpleType>\
                 <SimpleType name=\"cosim_test.Flag\"><Boolean/></SimpleType>\
                 <SimpleType name=\"cosim_test.Text\"><String/></SimpleType>\
                 <SimpleType name=\"cosim_test.Mode\"><Enumeration quantity=\"Mode\"><Item name=\"off\" value=\"0\" description=\"off\"/><Item name=\"on\" value=\"1\"/></Enumeration></SimpleType>",
                1,
            );
            // New variables at the end, so the indices in <ModelStructure> keep their meaning;
            // value references far from the FMU's own (the master never touches them).
            let vars = format!(
                "<ScalarVariable name=\"cosim_test.x\" valueReference=\"4000001\" causality=\"local\" variability=\"continuous\" initial=\"exact\" description=\"a state\">\
                 <Real declaredType=\"cosim_test.Speed\" start=\"1.5\" reinit=\"false\"/></ScalarVariable>\
                 <ScalarVariable name=\"cosim_test.der(x)\" valueReference=\"4000002\" causality=\"local\" variability=\"continuous\" initial=\"calculated\">\
                 <Real derivative=\"{}\" unit=\"cosim_test_speed\" nominal=\"1\" unbounded=\"true\"/></ScalarVariable>\
                 <ScalarVariable name=\"cosim_test.n\" valueReference=\"4000003\" causality=\"local\" variability=\"discrete\" initial=\"exact\"><Integer declaredType=\"cosim_test.Count\" start=\"3\" min=\"0\" max=\"5\"/></ScalarVariable>\
                 <ScalarVariable name=\"cosim_test.b\" valueReference=\"4000004\" causality=\"local\" variability=\"discrete\" initial=\"exact\"><Boolean declaredType=\"cosim_test.Flag\" start=\"true\"/></ScalarVariable>\
                 <ScalarVariable name=\"cosim_test.s\" valueReference=\"4000005\" causality=\"local\" variability=\"discrete\" initial=\"exact\"><String declaredType=\"cosim_test.Text\" start=\"a &lt;b&gt;\"/></ScalarVariable>\
                 <ScalarVariable name=\"cosim_test.mode\" valueReference=\"4000006\" causality=\"local\" variability=\"discrete\" initial=\"exact\"><Enumeration declaredType=\"cosim_test.Mode\" quantity=\"Mode\" min=\"0\" max=\"1\" start=\"1\"/></ScalarVariable>\n",
                n + 1
            );
            let xml = insert_before(&xml, "</ModelVariables>", &vars);
            // The derivative in <ModelStructure>, between Outputs and InitialUnknowns.
            let derivatives = format!(
                "<Derivatives><Unknown index=\"{}\" dependencies=\"{}\" dependenciesKind=\"dependent\"/></Derivatives>",
                n + 2,
                n + 1
            );
            if xml.contains("<InitialUnknowns>") {
                insert_before(&xml, "<InitialUnknowns>", &derivatives)
            } else {
                insert_before(&xml, "</ModelStructure>", &derivatives)
            }
        },
    },
    Addition {
        name: "Annotations inside every ScalarVariable, canHandleMultipleSetPerTimeInstant",
        apply: |xml| {
            // A variable with its own annotations (the project's strict bounds) gets
            // the tools added to them: a ScalarVariable holds one <Annotations>.
            const TOOLS: &str = "<Tool name=\"org.example.tool\"><anything a=\"1\"><nested>text &amp; more</nested><x:y xmlns:x=\"urn:x\"/></anything></Tool>\
                 <Tool name=\"second\"/>";
            let xml = xml
                .replace("</Annotations></ScalarVariable>", "\u{0}")
                .replace(
                    "</ScalarVariable>",
                    &format!("<Annotations>{TOOLS}</Annotations></ScalarVariable>"),
                )
                .replace('\u{0}', &format!("{TOOLS}</Annotations></ScalarVariable>"));
            add_attributes(
                &xml,
                "ScalarVariable",
                &[("canHandleMultipleSetPerTimeInstant", "true")],
            )
        },
    },
    Addition {
        name: "optional attributes of Real, Integer and DefaultExperiment",
        apply: |xml| {
            let xml = add_attributes(
                xml,
                "Real",
                &[
                    ("quantity", "Q"),
                    ("relativeQuantity", "false"),
                    ("unbounded", "false"),
                ],
            );
            let xml = add_attributes(&xml, "Integer", &[("quantity", "N")]);
            add_attributes(&xml, "DefaultExperiment", &[("startTime", "0")])
        },
    },
    Addition {
        name: "VendorAnnotations",
        apply: |xml| {
            insert_before(
                xml,
                "<ModelVariables>",
                "<VendorAnnotations><Tool name=\"org.example\"><settings><s k=\"v\"/></settings></Tool><Tool name=\"other\"/></VendorAnnotations>\n  ",
            )
        },
    },
];

/// Every addition applied in turn.
fn all_additions(xml: &str) -> String {
    ADDITIONS.iter().fold(xml.to_owned(), |x, a| (a.apply)(&x))
}

/// A description running `fmu` alone for 100 steps of its default step, recording every
/// non-String output.
fn run_description(dir: &Path, file: &str, fmu: &Path, md: &ModelDescription) -> PathBuf {
    let step = md.default_step.unwrap_or(0.01);
    let signals: Vec<String> = md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.var_type != VarType::String)
        .map(|v| format!("{:?}", format!("m.{}", v.name)))
        .collect();
    write_description(
        dir,
        file,
        &format!(
            "[experiment]\nstop = {:?}\nstep = {step:?}\n\n[[fmu]]\nname = \"m\"\npath = {}\n\n[record]\nsignals = [{}]\n",
            100.0 * step,
            lit(fmu),
            signals.join(", ")
        ),
    )
}

/// `check` and `run` of `fmu`: the recorded table.
fn check_and_run(dir: &Path, tag: &str, fmu: &Path) -> cosim::Table {
    let md = ModelDescription::from_fmu(fmu)
        .unwrap_or_else(|e| panic!("{tag}: info refuses it: {e}"))
        .0;
    let desc = run_description(dir, &format!("{tag}.toml"), fmu, &md);
    let plan = Plan::from_file(&desc).unwrap_or_else(|p| panic!("{tag}: check refuses it: {p:#?}"));
    let mut system =
        System::from_plan(plan).unwrap_or_else(|p| panic!("{tag}: run refuses it: {p:#?}"));
    system
        .run(&mut |_| {})
        .unwrap_or_else(|e| panic!("{tag}: the run fails: {e}"))
        .table
}

#[test]
fn every_optional_schema_feature_is_accepted_and_changes_no_result() {
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for model in &models() {
        let Some(original) = bundled_fmu(model) else {
            continue;
        };
        let xml = model_description_of(&original);
        let reference = check_and_run(dir.path(), &format!("{model}-original"), &original);
        assert!(
            reference.n_rows() == 101,
            "{model}: {} rows",
            reference.n_rows()
        );
        let mut variants: Vec<(String, String)> =
            vec![("all additions".into(), all_additions(&xml))];
        if model == "OmibUpfc" {
            variants.extend(
                ADDITIONS
                    .iter()
                    .map(|a| (a.name.to_owned(), (a.apply)(&xml))),
            );
        }
        for (k, (name, variant)) in variants.iter().enumerate() {
            assert_ne!(variant, &xml);
            let fmu = with_model_description(
                &original,
                &dir.path().join(format!("{model}-variant{k}.fmu")),
                variant.as_bytes(),
            );
            let tag = format!("{model}-variant{k}");
            let table = check_and_run(dir.path(), &tag, &fmu);
            assert_eq!(table.columns, reference.columns, "{model}, {name}");
            let same = table
                .data
                .iter()
                .zip(&reference.data)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(
                same && table.data.len() == reference.data.len(),
                "{model}, {name}: results differ"
            );
            checked += 1;
        }
        // What the reader keeps of the additions.
        let md = ModelDescription::from_xml(&all_additions(&xml)).unwrap();
        let x = md.variable("cosim_test.x").unwrap();
        assert_eq!(
            x.unit.as_deref(),
            Some("cosim_test_speed"),
            "unit from the declaredType"
        );
        assert_eq!(
            md.variable("cosim_test.s").unwrap().start.as_deref(),
            Some("a <b>")
        );
        assert_eq!(
            md.variable("cosim_test.mode").unwrap().var_type,
            VarType::Enumeration
        );
        assert!(md.has_model_exchange && md.cs_model_identifier.is_some());
    }
    println!("{checked} variants checked and run bit-identical to their originals");
    assert!(checked > ADDITIONS.len(), "too few FMUs bundled");
}

/// A schema violation applied to OmibUpfc's model description, and what the error must say.
struct Violation {
    what: &'static str,
    apply: fn(&str) -> String,
    /// The element named in the error, as `<Name`.
    element: &'static str,
    reason: &'static str,
    /// A text whose line the error must name (in the modified XML).
    line_of: Option<&'static str>,
}

fn first_variable_with(xml: &str, f: impl Fn(&str) -> String) -> String {
    let start = xml.find("<ScalarVariable").unwrap();
    let end = start + xml[start..].find('>').unwrap();
    format!("{}{}{}", &xml[..start], f(&xml[start..end]), &xml[end..])
}

const VIOLATIONS: &[Violation] = &[
    Violation {
        what: "an attribute the schema does not have on a ScalarVariable",
        apply: |x| {
            first_variable_with(x, |t| {
                t.replacen(" name=\"", " cosim_test_marker=\"1\" name=\"", 1)
            })
        },
        element: "<ScalarVariable",
        reason: "attribute \"cosim_test_marker\" is not in the FMI 2.0 schema",
        line_of: Some("cosim_test_marker"),
    },
    Violation {
        what: "a ScalarVariable without name",
        apply: |x| first_variable_with(x, |t| t.replacen(" name=\"", " v:name=\"", 1)),
        element: "<ScalarVariable",
        reason: "the required attribute name is missing",
        line_of: Some("v:name="),
    },
    Violation {
        what: "a ScalarVariable without valueReference",
        apply: |x| {
            first_variable_with(x, |t| {
                t.replacen(" valueReference=\"", " v:valueReference=\"", 1)
            })
        },
        element: "<ScalarVariable name=",
        reason: "the required attribute valueReference is missing",
        line_of: None,
    },
    Violation {
        what: "a bad causality",
        apply: |x| {
            first_variable_with(x, |t| {
                t.replacen(" causality=\"", " causality=\"inbound", 1)
            })
        },
        element: "<ScalarVariable name=",
        reason: "not one of parameter, calculatedParameter, input, output, local, independent",
        line_of: None,
    },
    Violation {
        what: "a bad variability",
        apply: |x| {
            first_variable_with(x, |t| {
                t.replacen(" variability=\"", " variability=\"sometimes", 1)
            })
        },
        element: "<ScalarVariable",
        reason: "variability=",
        line_of: None,
    },
    Violation {
        what: "a bad initial",
        apply: |x| x.replacen(" initial=\"", " initial=\"maybe", 1),
        element: "<ScalarVariable",
        reason: "initial=",
        line_of: None,
    },
    Violation {
        what: "a ScalarVariable without type element",
        apply: |x| {
            x.replacen("<ModelVariables>", "<ModelVariables><ScalarVariable name=\"typeless\" valueReference=\"4000009\"></ScalarVariable>", 1)
        },
        element: "<ScalarVariable name=\"typeless\"",
        reason: "no type element",
        line_of: Some("typeless"),
    },
    Violation {
        what: "fmiVersion 2.1",
        apply: |x| x.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"2.1\"", 1),
        element: "<fmiModelDescription",
        reason: "only FMI 2.0 and 3.0 are supported",
        line_of: None,
    },
    Violation {
        what: "no fmiVersion",
        apply: |x| x.replacen("fmiVersion=\"2.0\"", "", 1),
        element: "<fmiModelDescription",
        reason: "the required attribute fmiVersion is missing",
        line_of: None,
    },
    Violation {
        what: "no modelName",
        apply: |x| x.replacen(" modelName=\"", " v:modelName=\"", 1),
        element: "<fmiModelDescription",
        reason: "modelName is missing",
        line_of: None,
    },
    Violation {
        what: "no guid",
        apply: |x| x.replacen(" guid=\"", " v:guid=\"", 1),
        element: "<fmiModelDescription",
        reason: "guid is missing",
        line_of: None,
    },
    Violation {
        what: "a duplicate variable name",
        apply: |x| {
            let dup = "<ScalarVariable name=\"cosim_dup\" valueReference=\"4000010\"><Real/></ScalarVariable>\n";
            x.replacen(
                "</ModelVariables>",
                &format!(
                    "{dup}{}</ModelVariables>",
                    dup.replace("4000010", "4000011")
                ),
                1,
            )
        },
        element: "<ScalarVariable name=\"cosim_dup\"",
        reason: "duplicate variable name",
        line_of: None,
    },
    Violation {
        what: "an unknown element in ModelVariables",
        apply: |x| {
            x.replacen(
                "<ModelVariables>",
                "<ModelVariables>\n<Variable name=\"v\"/>",
                1,
            )
        },
        element: "<Variable",
        reason: "element not allowed inside <ModelVariables>",
        line_of: Some("<Variable name"),
    },
    Violation {
        what: "a negative valueReference",
        apply: |x| {
            first_variable_with(x, |t| {
                let i = t.find("valueReference=\"").unwrap() + "valueReference=\"".len();
                let j = i + t[i..].find('"').unwrap();
                format!("{}-1{}", &t[..i], &t[j..])
            })
        },
        element: "<ScalarVariable",
        reason: "not an unsigned 32-bit integer",
        line_of: None,
    },
    Violation {
        what: "a Boolean start that is not a boolean",
        apply: |x| {
            x.replacen("</ModelVariables>", "<ScalarVariable name=\"flag\" valueReference=\"4000012\" variability=\"discrete\"><Boolean start=\"yes\"/></ScalarVariable></ModelVariables>", 1)
        },
        element: "<Boolean",
        reason: "not a boolean",
        line_of: None,
    },
    Violation {
        what: "an Enumeration without declaredType",
        apply: |x| {
            x.replacen("</ModelVariables>", "<ScalarVariable name=\"e\" valueReference=\"4000013\" variability=\"discrete\"><Enumeration start=\"1\"/></ScalarVariable></ModelVariables>", 1)
        },
        element: "<Enumeration",
        reason: "declaredType is missing",
        line_of: None,
    },
    Violation {
        what: "an unknown declaredType",
        apply: |x| {
            x.replacen("</ModelVariables>", "<ScalarVariable name=\"r\" valueReference=\"4000014\"><Real declaredType=\"Nowhere\"/></ScalarVariable></ModelVariables>", 1)
        },
        element: "<Real",
        reason: "declaredType \"Nowhere\" is not a SimpleType",
        line_of: None,
    },
    Violation {
        what: "an Unknown index outside the variables",
        apply: |x| x.replacen("<Outputs>", "<Outputs><Unknown index=\"100000\"/>", 1),
        element: "<Unknown",
        reason: "index 100000 is not a variable",
        line_of: None,
    },
    Violation {
        what: "elements out of the schema's order",
        apply: |x| {
            let s = x.find("<DefaultExperiment").unwrap();
            let e = s + x[s..].find("/>").unwrap() + 2;
            let de = &x[s..e];
            x.replacen(de, "", 1).replacen(
                "</ModelVariables>",
                &format!("</ModelVariables>{de}"),
                1,
            )
        },
        element: "<DefaultExperiment",
        reason: "out of order",
        line_of: None,
    },
    Violation {
        what: "no ModelStructure",
        apply: |x| {
            let s = x.find("<ModelStructure>").unwrap();
            let e = x.find("</ModelStructure>").unwrap() + "</ModelStructure>".len();
            format!("{}{}", &x[..s], &x[e..])
        },
        element: "<fmiModelDescription",
        reason: "<ModelStructure> is missing",
        line_of: None,
    },
    Violation {
        what: "an unknown attribute on CoSimulation",
        apply: |x| x.replacen("<CoSimulation", "<CoSimulation canDoMagic=\"true\"", 1),
        element: "<CoSimulation",
        reason: "attribute \"canDoMagic\" is not in the FMI 2.0 schema",
        line_of: None,
    },
    Violation {
        what: "a Tool without name",
        apply: |x| {
            x.replacen(
                "</ScalarVariable>",
                "<Annotations><Tool/></Annotations></ScalarVariable>",
                1,
            )
        },
        element: "<Tool",
        reason: "the required attribute name is missing",
        line_of: None,
    },
    Violation {
        what: "not well-formed XML",
        apply: |x| x.replacen("</ModelVariables>", "<ScalarVariable></ModelVariables>", 1),
        element: "",
        reason: "not well-formed XML",
        line_of: None,
    },
];

#[test]
fn schema_violations_are_refused_with_file_line_element_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let original = bundled_fmu("OmibUpfc").unwrap();
    let xml = model_description_of(&original);
    for (k, v) in VIOLATIONS.iter().enumerate() {
        let bad = (v.apply)(&xml);
        assert_ne!(bad, xml, "{}: the mutation changed nothing", v.what);
        let fmu = with_model_description(
            &original,
            &dir.path().join(format!("bad{k}.fmu")),
            bad.as_bytes(),
        );
        let desc = run_description(
            dir.path(),
            &format!("bad{k}.toml"),
            &original,
            &ModelDescription::from_fmu(&original).unwrap().0,
        );
        let text = std::fs::read_to_string(&desc)
            .unwrap()
            .replace(&lit(&original), &lit(&fmu));
        std::fs::write(&desc, text).unwrap();
        for (who, problems) in [
            ("check", Plan::from_file(&desc).err()),
            ("run", System::from_file(&desc).err()),
        ] {
            let problems = problems.unwrap_or_else(|| panic!("{}: {who} accepts it", v.what));
            assert_eq!(problems.len(), 1, "{}: {problems:#?}", v.what);
            let message = problems[0].to_string();
            if who == "check" {
                println!("{}: {message}", v.what);
            }
            assert!(
                message.contains(&format!("bad{k}.fmu: modelDescription.xml: line ")),
                "{}: {message}",
                v.what
            );
            assert!(
                message.contains(v.element),
                "{}: no {} in: {message}",
                v.what,
                v.element
            );
            assert!(
                message.contains(v.reason),
                "{}: no {:?} in: {message}",
                v.what,
                v.reason
            );
            if let Some(marker) = v.line_of {
                let line = bad[..bad.find(marker).unwrap()].matches('\n').count() + 1;
                assert!(
                    message.contains(&format!("line {line}: ")),
                    "{}: not line {line}: {message}",
                    v.what
                );
            }
        }
        // `info` reads through the same parser.
        let info = ModelDescription::from_fmu(&fmu)
            .err()
            .unwrap_or_else(|| panic!("{}: info accepts it", v.what));
        assert!(info.contains(v.reason), "{}: {info}", v.what);
    }
}
