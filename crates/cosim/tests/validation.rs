//! Every class of description problem is reported, all together, with its location.

mod common;

use std::{io::Write, path::Path};

use common::{lit, omib_fmu, write_description};
use cosim::{Plan, Problem, System};

/// A zip with only a modelDescription.xml.
fn fake_fmu(dir: &Path, name: &str, xml: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.finish().unwrap();
    p
}

fn find<'a>(problems: &'a [Problem], needle: &str) -> &'a Problem {
    problems
        .iter()
        .find(|p| p.to_string().contains(needle))
        .unwrap_or_else(|| panic!("no problem containing {needle:?} in:\n{problems:#?}"))
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn e_every_problem_class_is_reported_with_its_location() {
    let dir = tempfile::tempdir().unwrap();
    let fmi3 = fake_fmu(
        dir.path(),
        "v3.fmu",
        r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="x"><CoSimulation modelIdentifier="M"/><ModelVariables/><ModelStructure/></fmiModelDescription>"#,
    );
    let me = fake_fmu(
        dir.path(),
        "me.fmu",
        r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" modelName="M" guid="x"><ModelExchange modelIdentifier="M"/><ModelVariables/><ModelStructure/></fmiModelDescription>"#,
    );
    let nobin = fake_fmu(
        dir.path(),
        "nobin.fmu",
        r#"<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" modelName="M" guid="x"><CoSimulation modelIdentifier="M"/><ModelVariables/><ModelStructure/></fmiModelDescription>"#,
    );
    let fmu = lit(&omib_fmu());
    let text = format!(
        r#"[experiment]
stop = 1.0
step = 0.01

[[fmu]]
name = "a"
path = {fmu}
[fmu.parameters]
K_Pe = 2.0
K_Px = 1.0
delta = 0.5
feedforward = 1.0

[[fmu]]
name = "b"
path = {fmu}

[[fmu]]
name = "gone"
path = "does/not/exist.fmu"

[[fmu]]
name = "v3"
path = {}

[[fmu]]
name = "me"
path = {}

[[fmu]]
name = "nobin"
path = {}

[[connection]]
from = "a.P_e"
to = "c.P_m"

[[connection]]
from = "a.delt"
to = "b.P_m"

[[connection]]
from = "a.P_e"
to = "b.delta"

[[connection]]
from = "a.P_m"
to = "b.P_m"

[[connection]]
from = "a.synchronism_lost"
to = "b.P_m"

[[connection]]
from = "a.delta"
to = "b.P_m"

[[connection]]
from = "a.P_e"
to = "b.P_m"

[[connection]]
from = "a.delta"
to = "b.P_m"
gain = 1.0

[record]
signals = ["a.delta", "b.Pe", "a.P_e"]
"#,
        lit(&fmi3),
        lit(&me),
        lit(&nobin)
    );
    let desc = write_description(dir.path(), "bad.toml", &text);
    let problems = Plan::from_file(&desc).unwrap_err();
    for p in &problems {
        eprintln!("{p}");
        assert_eq!(p.file, desc);
        assert!(p.line.is_some(), "{p}");
    }

    let p = find(&problems, "FMU file not found");
    assert!(p.entry.contains("[[fmu]] #3 \"gone\""));
    assert_eq!(p.line, Some(line_of(&text, "does/not/exist.fmu")));
    // An FMI 3.0 description is read by the FMI 3.0 schema, which this one breaks.
    find(
        &problems,
        "exactly one variable must have causality=\"independent\" (0 do)",
    );
    find(
        &problems,
        "not a Co-Simulation FMU (no <CoSimulation> element; it is Model Exchange only)",
    );
    find(
        &problems,
        "no binary for this platform (binaries/linux64/M.so is missing)",
    );

    let p = find(&problems, "unknown FMU \"c\"");
    assert!(p.entry.starts_with("[[connection]] #1"));
    assert!(p.to_string().contains("did you mean \"a\", \"b\""), "{p}");
    assert_eq!(p.line, Some(line_of(&text, "to = \"c.P_m\"")));

    let p = find(&problems, "FMU \"a\" has no variable \"delt\"");
    assert!(p.message.contains("did you mean \"delta\""), "{p}");
    assert!(p.entry.starts_with("[[connection]] #2"));

    let p = find(
        &problems,
        "`to` must be an input; \"b.delta\" has causality output",
    );
    assert!(p.entry.starts_with("[[connection]] #3"));
    let p = find(
        &problems,
        "`from` must be an output; \"a.P_m\" has causality input",
    );
    assert!(p.entry.starts_with("[[connection]] #4"));
    let p = find(
        &problems,
        "type mismatch: \"a.synchronism_lost\" is Boolean but \"b.P_m\" is Real",
    );
    assert!(p.entry.starts_with("[[connection]] #5"));
    let p = find(
        &problems,
        "unit mismatch: \"a.delta\" is in \"rad\" but \"b.P_m\" is in \"pu\"",
    );
    assert!(p.entry.starts_with("[[connection]] #6"));
    // #7 is the first valid connection into b.P_m; #8 (with a gain, so no unit problem)
    // connects it a second time.
    let p = find(
        &problems,
        "input \"b.P_m\" is already connected by [[connection]] #7",
    );
    assert!(p.entry.starts_with("[[connection]] #8"));
    assert!(!problems
        .iter()
        .any(|p| p.entry.starts_with("[[connection]] #7")));

    let p = find(&problems, "parameter \"K_Px\": no such variable");
    assert!(p.message.contains("did you mean \"K_Pe\""), "{p}");
    assert!(p.entry.contains("[[fmu]] #1 \"a\""));
    assert_eq!(p.line, Some(line_of(&text, "K_Px")));
    find(
        &problems,
        "\"delta\" is not a parameter (its causality is output)",
    );
    let p = find(
        &problems,
        "parameter \"feedforward\" is Boolean but the value given is a TOML float",
    );
    assert_eq!(p.line, Some(line_of(&text, "feedforward = 1.0")));

    let p = find(&problems, "signal: FMU \"b\" has no variable \"Pe\"");
    assert!(p.message.contains("did you mean \"P_e\""), "{p}");
    assert_eq!(p.entry, "[record]");

    assert_eq!(problems.len(), 16, "{problems:#?}");

    // `System::from_file` reports the same problems, and loads nothing.
    assert_eq!(System::from_file(&desc).err().unwrap(), problems);
}

#[test]
fn e_toml_errors_and_experiment_problems() {
    let dir = tempfile::tempdir().unwrap();
    let text = "[experiment]\nstop = 1.0\nstep = 0.01\n\n[[fmu]]\nname = \"a\"\npaht = \"x.fmu\"\n";
    let desc = write_description(dir.path(), "typo.toml", text);
    let p = Plan::from_file(&desc).unwrap_err();
    assert_eq!(p.len(), 1);
    assert!(p[0].message.contains("paht"), "{}", p[0]);
    assert!(p[0].line.is_some());

    let text = "[experiment]\nstop = 1.0\nstep = 0.3\n";
    let desc = write_description(dir.path(), "steps.toml", text);
    let p = Plan::from_file(&desc).unwrap_err();
    assert!(
        p[0].message.contains("not a whole number of steps"),
        "{}",
        p[0]
    );
    assert_eq!(p[0].entry, "[experiment]");

    let desc = dir.path().join("missing.toml");
    let p = Plan::from_file(&desc).unwrap_err();
    assert!(p[0].message.contains("cannot read"));
}

#[test]
fn e_cli_check_exits_non_zero_and_lists_problems() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "[experiment]\nstop = 1.0\nstep = 0.01\n[[fmu]]\nname = \"a\"\npath = {}\n[record]\nsignals = [\"a.nope\", \"b.x\"]\n",
        lit(&omib_fmu())
    );
    let desc = write_description(dir.path(), "cli.toml", &text);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["check", desc.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("2 problem(s)"), "{err}");
    assert!(
        err.contains("cli.toml:8: [record]: signal: FMU \"a\" has no variable \"nope\""),
        "{err}"
    );
    assert!(err.contains("unknown FMU \"b\""), "{err}");
}
