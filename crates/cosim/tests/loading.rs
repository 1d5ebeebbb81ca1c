//! Loading FMUs: hostile and careless archives are refused by `check` and `run` alike with a
//! clear message (symlinks, `..`, a modelIdentifier that is a path, a library without the
//! FMI functions), an archive is extracted once per System and only in part, its temporary
//! folder is removed, and the small master items of hardening round two (CSV header
//! quoting, control characters in `info` and errors, NUL in an FMU name, 64 KiB names).

mod common;

use std::{io::Write, path::Path, process::Command};

use common::{bundled_fmu, lit, model_description_of, read_entries, write_description, write_fmu};
use cosim::{Plan, System, Table};

fn single(dir: &Path, fmu: &Path) -> std::path::PathBuf {
    write_description(
        dir,
        "single.toml",
        &format!(
            "[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"m\"\npath = {}\n",
            lit(fmu)
        ),
    )
}

/// `check` (Plan::from_file) and `run` (System::from_file) both refuse the archive; the
/// message names the archive and contains `reason`.
fn refused_by_check_and_run(dir: &Path, fmu: &Path, reason: &str) -> String {
    let desc = single(dir, fmu);
    let check = Plan::from_file(&desc).expect_err("check refuses it");
    let run = System::from_file(&desc).err().expect("run refuses it");
    assert_eq!(check, run, "check and run disagree");
    let message = check[0].to_string();
    assert!(message.contains(&fmu.display().to_string()), "{message}");
    assert!(message.contains(reason), "no {reason:?} in: {message}");
    message
}

fn gain() -> std::path::PathBuf {
    bundled_fmu("Gain").unwrap_or_else(common::omib_fmu)
}

#[test]
fn a_symlink_entry_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("link.fmu");
    {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        let opts = zip::write::SimpleFileOptions::default();
        for (name, bytes) in read_entries(&gain()) {
            zip.start_file(name.as_str(), opts).unwrap();
            zip.write_all(&bytes).unwrap();
        }
        zip.add_symlink("resources/etc", "/etc", opts).unwrap();
        zip.finish().unwrap();
    }
    refused_by_check_and_run(
        dir.path(),
        &path,
        "the entry \"resources/etc\" is a symbolic link",
    );
}

#[test]
fn entries_with_dot_dot_or_absolute_paths_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (k, evil) in [
        "resources/../../evil.txt",
        "/tmp/evil.txt",
        "resources\\..\\..\\evil.txt",
    ]
    .into_iter()
    .enumerate()
    {
        let mut entries = read_entries(&gain());
        entries.push((evil.to_owned(), b"x".to_vec()));
        let path = dir.path().join(format!("evil{k}.fmu"));
        write_fmu(&path, &entries);
        let m = refused_by_check_and_run(dir.path(), &path, "refused: the entry");
        assert!(m.contains("contains ..") || m.contains("absolute"), "{m}");
    }
}

#[test]
fn a_model_identifier_that_is_not_a_c_identifier_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let original = gain();
    let xml = model_description_of(&original);
    let id = {
        let i = xml.find("modelIdentifier=\"").unwrap() + 17;
        xml[i..i + xml[i..].find('"').unwrap()].to_owned()
    };
    for (k, bad) in [
        "/usr/lib/x86_64-linux-gnu/libz",
        "../../../../tmp/x",
        "a-b",
        "1abc",
    ]
    .into_iter()
    .enumerate()
    {
        let mut entries = read_entries(&original);
        for (name, bytes) in &mut entries {
            if name == "modelDescription.xml" {
                *bytes = xml
                    .replace(
                        &format!("modelIdentifier=\"{id}\""),
                        &format!("modelIdentifier=\"{bad}\""),
                    )
                    .into_bytes();
            }
        }
        let path = dir.path().join(format!("id{k}.fmu"));
        write_fmu(&path, &entries);
        refused_by_check_and_run(dir.path(), &path, "is not a C identifier");
    }
}

#[test]
fn a_library_without_the_fmi_functions_is_reported_not_a_panic() {
    let Some(folder) = cosim::import::PLATFORM_FOLDER else {
        return;
    };
    // Any shared library that is not an FMU: the test binary's own libc/libz.
    let candidates = [
        "/lib/x86_64-linux-gnu/libz.so.1",
        "/usr/lib/x86_64-linux-gnu/libz.so.1",
        "/lib/x86_64-linux-gnu/libm.so.6",
    ];
    let Some(other) = candidates.iter().map(Path::new).find(|p| p.exists()) else {
        eprintln!("skipped: no system library to stand in for an FMU binary");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let original = gain();
    let binary_name = format!("binaries/{folder}/");
    let entries: Vec<(String, Vec<u8>)> = read_entries(&original)
        .into_iter()
        .map(|(n, b)| {
            if n.starts_with(&binary_name) {
                (n, std::fs::read(other).unwrap())
            } else {
                (n, b)
            }
        })
        .collect();
    let path = dir.path().join("nofunctions.fmu");
    write_fmu(&path, &entries);
    let desc = single(dir.path(), &path);
    // `check` cannot know (it does not load libraries); `run` says which are missing.
    Plan::from_file(&desc).expect("the archive itself is fine");
    let problems = System::from_file(&desc).err().expect("run refuses it");
    let m = problems[0].to_string();
    assert!(
        m.contains("lacks 34 of the 34 FMI 2.0 Co-Simulation functions"),
        "{m}"
    );
    for f in cosim::import::FMI2_CS_FUNCTIONS {
        assert!(m.contains(f), "{f} not named: {m}");
    }
}

#[test]
fn one_extraction_per_archive_only_what_is_needed_removed_afterwards() {
    let dir = tempfile::tempdir().unwrap();
    let mut entries = read_entries(&gain());
    entries.push(("resources/data.txt".into(), b"data".to_vec()));
    entries.push(("documentation/big.html".into(), vec![b'x'; 100_000]));
    entries.push(("binaries/otherplatform/x.so".into(), vec![0; 1000]));
    entries.push(("sources/model.c".into(), b"int x;".to_vec()));
    let path = dir.path().join("g.fmu");
    write_fmu(&path, &entries);
    let other = dir.path().join("copy.fmu");
    std::fs::copy(&path, &other).unwrap();
    let desc = write_description(
        dir.path(),
        "three.toml",
        &format!(
            "[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"a\"\npath = {p}\n\n[[fmu]]\nname = \"b\"\npath = \"./g.fmu\"\n\n[[fmu]]\nname = \"c\"\npath = {o}\n",
            p = lit(&path),
            o = lit(&other)
        ),
    );
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let dirs: Vec<std::path::PathBuf> = system
        .fmus()
        .iter()
        .map(|f| f.extracted_dir().to_owned())
        .collect();
    assert_eq!(dirs[0], dirs[1], "the same archive is extracted once");
    assert_ne!(dirs[0], dirs[2], "another archive has its own folder");
    let extracted = &dirs[0];
    assert!(extracted.join("modelDescription.xml").exists());
    assert_eq!(
        std::fs::read(extracted.join("resources/data.txt")).unwrap(),
        b"data"
    );
    assert!(!extracted.join("documentation").exists());
    assert!(!extracted.join("sources").exists());
    assert!(!extracted.join("binaries/otherplatform").exists());
    // Each entry still has its own instance: both run.
    system.run(&mut |_| {}).unwrap();
    // The resources folder is passed as a file URI.
    let uri = system.fmus()[0]
        .instance
        .library()
        .resource_uri()
        .to_owned();
    assert!(uri.starts_with("file:///"), "{uri}");
    assert!(uri.ends_with("/resources"), "{uri}");
    drop(system);
    for d in &dirs {
        assert!(!d.exists(), "{} is left behind", d.display());
    }
}

#[test]
fn can_be_instantiated_only_once_per_process_refuses_a_second_instance() {
    let dir = tempfile::tempdir().unwrap();
    let original = gain();
    let xml = model_description_of(&original).replace(
        "canBeInstantiatedOnlyOncePerProcess=\"false\"",
        "canBeInstantiatedOnlyOncePerProcess=\"true\"",
    );
    assert!(xml.contains("canBeInstantiatedOnlyOncePerProcess=\"true\""));
    let path =
        common::with_model_description(&original, &dir.path().join("once.fmu"), xml.as_bytes());
    let desc = write_description(
        dir.path(),
        "twice.toml",
        &format!(
            "[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"a\"\npath = {p}\n\n[[fmu]]\nname = \"b\"\npath = {p}\n",
            p = lit(&path)
        ),
    );
    let problems = System::from_file(&desc)
        .err()
        .expect("the second instance is refused");
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].entry.contains("#2 \"b\""), "{}", problems[0]);
    assert!(
        problems[0]
            .message
            .contains("canBeInstantiatedOnlyOncePerProcess"),
        "{}",
        problems[0]
    );
    // One instance is fine.
    let one = single(dir.path(), &path);
    System::from_file(&one)
        .unwrap_or_else(|p| panic!("{p:#?}"))
        .run(&mut |_| {})
        .unwrap();
}

#[test]
fn the_csv_header_is_quoted_per_rfc_4180() {
    let table = Table {
        columns: vec![
            "time".into(),
            "a.y[1,2]".into(),
            "b.say \"hi\"".into(),
            "c.plain".into(),
        ],
        data: vec![0.0, 1.0, 2.0, 3.0],
    };
    let mut out = Vec::new();
    table.write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        r#"time,"a.y[1,2]","b.say ""hi""",c.plain"#
    );
    assert_eq!(text.lines().nth(1).unwrap(), "0.0,1.0,2.0,3.0");
}

#[test]
fn an_fmu_name_with_nul_or_control_characters_is_refused_by_check() {
    let dir = tempfile::tempdir().unwrap();
    for (k, name) in ["a\\u0000b", "a\\u001b[31mred"].into_iter().enumerate() {
        let desc = write_description(
            dir.path(),
            &format!("nul{k}.toml"),
            &format!(
                "[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"{name}\"\npath = {}\n",
                lit(&gain())
            ),
        );
        let problems = Plan::from_file(&desc).expect_err("check refuses the name");
        let shown = problems[0].to_string();
        assert!(shown.contains("control character"), "{shown}");
        assert!(
            !shown.contains('\u{1b}') && !shown.contains('\0'),
            "raw control characters in {shown:?}"
        );
        assert!(System::from_file(&desc).is_err());
    }
}

/// An archive of Gain whose first variable is renamed `name`.
fn gain_with_variable_name(dir: &Path, file: &str, name: &str) -> std::path::PathBuf {
    let original = gain();
    let xml = model_description_of(&original);
    let start = xml.find("<ScalarVariable name=\"").unwrap() + 22;
    let end = start + xml[start..].find('"').unwrap();
    let old = &xml[start..end];
    // The variable and its uses in the description are renamed alike.
    let xml = format!("{}{}{}", &xml[..start], name, &xml[end..]);
    assert_ne!(old, name);
    common::with_model_description(&original, &dir.join(file), xml.as_bytes())
}

#[test]
fn info_survives_64_kib_names_and_escapes_terminal_codes() {
    let dir = tempfile::tempdir().unwrap();
    let cosim = env!("CARGO_BIN_EXE_cosim");
    let long = "v".repeat(70_000);
    let fmu = gain_with_variable_name(dir.path(), "long.fmu", &long);
    let out = Command::new(cosim).arg("info").arg(&fmu).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains(&long));

    let fmu = gain_with_variable_name(dir.path(), "escape.fmu", "u&#27;[2J&#27;]0;title&#7;");
    let out = Command::new(cosim).arg("info").arg(&fmu).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        !stdout.contains('\u{1b}') && !stdout.contains('\u{7}'),
        "raw escape codes: {stdout:?}"
    );
    assert!(
        stdout.contains("u\\u{1b}[2J\\u{1b}]0;title\\u{7}"),
        "{stdout}"
    );

    // In error messages too: an unknown variable of that name is quoted escaped.
    let desc = write_description(
        dir.path(),
        "escape.toml",
        &format!(
            "[experiment]\nstop = 0.1\nstep = 0.01\n\n[[fmu]]\nname = \"m\"\npath = {}\n\n[record]\nsignals = [\"m.\\u001b[2Jx\"]\n",
            lit(&fmu)
        ),
    );
    let out = Command::new(cosim)
        .arg("check")
        .arg(&desc)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains('\u{1b}'), "raw escape codes: {stderr:?}");
    assert!(stderr.contains("\\u{1b}[2Jx"), "{stderr}");
}
