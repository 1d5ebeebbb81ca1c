//! An FMU that fails part-way (tests/data/stair.c, built here with the host's C compiler):
//! fmi2Discard and fmi2Fatal from fmi2DoStep at t = 0.5. The rows so far are kept, the
//! FMUs are terminated as the FMI 2.0 standard allows, and no call reaches an FMU after
//! fmi2Fatal (fmi2FreeInstance included). An FMU that crashes its process (abort, a
//! segmentation fault) takes the master down (its crash guard keeps the rows in
//! `<output>.partial`) unless it runs with `--isolate`, which saves
//! the rows and removes the extracted FMUs. Linux only (the archive has binaries/linux64).
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use std::{
    io::Write,
    path::{Path, PathBuf},
    process::Command,
};

use common::{lit, omib_fmu, write_description};
use cosim::{Error, Status, System};

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stair" guid="{stair}" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Stair"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

/// Stair.fmu failing with `status` for steps ending after t = 0.5; its marker file.
fn stair_fmu(dir: &Path, status: i32) -> Option<(PathBuf, PathBuf)> {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/stair.c");
    let marker = dir.join(format!("marker-{status}"));
    let so = dir.join(format!("Stair-{status}.so"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&so)
        .arg(format!("-DMARKER={:?}", marker.display().to_string()))
        .arg(format!("-DFAIL_STATUS={status}"))
        .arg("-DFAIL_AT=0.5")
        .arg(&source)
        .status();
    match built {
        Ok(s) if s.success() => {}
        other => {
            eprintln!(
                "skipped: {cc} could not build {}: {other:?}",
                source.display()
            );
            return None;
        }
    }
    let fmu = dir.join(format!("Stair-{status}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(XML.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/Stair.so", opts).unwrap();
    zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    Some((fmu, marker))
}

/// `stair` (failing) then `grid` (OmibUpfc), 0.1 s steps to t = 1, output `out.csv`.
fn system(dir: &Path, stair: &Path) -> System {
    let text = format!(
        "[experiment]\nstop = 1.0\nstep = 0.1\noutput = \"out.csv\"\n\n\
         [[fmu]]\nname = \"stair\"\npath = {}\n\n[[fmu]]\nname = \"grid\"\npath = {}\n\n\
         [record]\nsignals = [\"stair.y\", \"grid.delta\"]\n",
        lit(stair),
        lit(&omib_fmu())
    );
    System::from_file(write_description(dir, "stair.toml", &text)).unwrap()
}

fn marks(marker: &Path) -> Vec<String> {
    std::fs::read_to_string(marker)
        .unwrap_or_default()
        .lines()
        .map(str::to_owned)
        .collect()
}

fn csv_times(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("out.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_owned())
        .collect()
}

#[test]
fn discard_part_way_keeps_the_rows_and_terminates_every_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let Some((fmu, marker)) = stair_fmu(dir.path(), 2) else {
        return;
    };
    let mut sys = system(dir.path(), &fmu);
    let err = sys.run(&mut |_| {}).unwrap_err();
    assert!(
        matches!(&err, Error::Fmi { fmu, call: "fmi2DoStep", status: Status::Discard, time }
            if fmu == "stair" && (time - 0.5).abs() < 1e-9),
        "{err}"
    );
    // t = 0 .. 0.5: every row computed before the discarded step.
    let times = csv_times(dir.path());
    assert_eq!(times.len(), 6, "{times:?}");
    assert!(times[5].starts_with("0.5"), "{times:?}");
    // After fmi2Discard, fmi2Terminate is allowed: called on both FMUs.
    assert_eq!(marks(&marker), ["terminate"]);
    assert!(sys.fmu_mut("grid").unwrap().instance.terminate().is_err());
    drop(sys);
    assert_eq!(marks(&marker), ["terminate", "free"]);
}

#[test]
fn fatal_part_way_keeps_the_rows_and_no_call_reaches_that_fmu_again() {
    let dir = tempfile::tempdir().unwrap();
    let Some((fmu, marker)) = stair_fmu(dir.path(), 4) else {
        return;
    };
    let mut sys = system(dir.path(), &fmu);
    let err = sys.run(&mut |_| {}).unwrap_err();
    assert!(
        matches!(
            &err,
            Error::Fmi {
                status: Status::Fatal,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(csv_times(dir.path()).len(), 6);
    // The other FMU was terminated; the system refuses to run again.
    assert!(sys.fmu_mut("grid").unwrap().instance.terminate().is_err());
    let again = sys.run(&mut |_| {}).unwrap_err();
    assert!(
        matches!(&again, Error::Unusable { fmu } if fmu == "stair"),
        "{again}"
    );
    drop(sys);
    // Neither fmi2Terminate nor fmi2FreeInstance reached the FMU after fmi2Fatal.
    assert!(marks(&marker).is_empty(), "{:?}", marks(&marker));
}

#[test]
fn the_binary_reports_a_discard_with_time_and_reason_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let Some((fmu, _)) = stair_fmu(dir.path(), 2) else {
        return;
    };
    drop(system(dir.path(), &fmu));
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["run", dir.path().join("stair.toml").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("FMU \"stair\": fmi2DoStep at t = 0.5")
            && stderr.contains("fmi2Discard")
            && stderr.contains("wrote the 6 rows computed so far"),
        "{stderr}"
    );
    assert_eq!(csv_times(dir.path()).len(), 6);
}

/// `cosim run` on stair.toml with `TMPDIR` = `scratch`: (exit status, stderr).
fn run_binary(dir: &Path, scratch: &Path, extra: &[&str]) -> (Option<i32>, String) {
    std::fs::create_dir_all(scratch).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("run")
        .args(extra)
        .arg(dir.join("stair.toml"))
        .env("TMPDIR", scratch)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn entries(dir: &Path) -> usize {
    std::fs::read_dir(dir).map(|d| d.count()).unwrap_or(0)
}

fn a_crash_is_survived_with_isolate(status: i32, signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let Some((fmu, _)) = stair_fmu(dir.path(), status) else {
        return;
    };
    drop(system(dir.path(), &fmu));
    // Run directly, the crash ends the master (exit status 4, the extracted FMUs left
    // behind), but its crash guard keeps the rows computed so far in out.csv.partial.
    let direct = dir.path().join("direct");
    let (code, stderr) = run_binary(dir.path(), &direct, &[]);
    assert_eq!(code, Some(4), "{stderr}");
    assert!(!dir.path().join("out.csv").exists());
    let partial = dir.path().join("out.csv.partial");
    assert!(
        stderr.contains(signal) && stderr.contains(&format!("{}", partial.display())),
        "{stderr}"
    );
    std::fs::rename(&partial, dir.path().join("out.csv")).unwrap();
    let times = csv_times(dir.path());
    assert_eq!(times.len(), 6, "{times:?}");
    assert!(times[5].starts_with("0.5"), "{times:?}");
    std::fs::remove_file(dir.path().join("out.csv")).unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".part"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    assert!(
        entries(&direct) > 0,
        "the crash removed the extracted FMUs?"
    );
    // With --isolate the master survives, saves the rows and cleans up.
    let isolated = dir.path().join("isolated");
    let (code, stderr) = run_binary(dir.path(), &isolated, &["--isolate"]);
    assert_eq!(code, Some(4), "{stderr}");
    assert!(
        stderr.contains(signal) && stderr.contains("wrote the 6 rows received"),
        "{stderr}"
    );
    let times = csv_times(dir.path());
    assert_eq!(times.len(), 6, "{times:?}");
    assert!(times[5].starts_with("0.5"), "{times:?}");
    assert_eq!(
        entries(&isolated),
        0,
        "extracted FMUs left in {}",
        isolated.display()
    );
}

#[test]
fn a_segmentation_fault_in_an_fmu_is_survived_with_isolate() {
    a_crash_is_survived_with_isolate(101, "SIGSEGV");
}

#[test]
fn an_abort_in_an_fmu_is_survived_with_isolate() {
    a_crash_is_survived_with_isolate(100, "SIGABRT");
}

#[test]
fn isolate_writes_the_same_csv_and_reports_an_fmu_error_like_a_direct_run() {
    let dir = tempfile::tempdir().unwrap();
    let Some((fmu, _)) = stair_fmu(dir.path(), 3) else {
        return;
    };
    drop(system(dir.path(), &fmu));
    let scratch = dir.path().join("tmp");
    let (code, stderr) = run_binary(dir.path(), &scratch, &[]);
    assert_eq!(code, Some(1), "{stderr}");
    let direct = std::fs::read(dir.path().join("out.csv")).unwrap();
    std::fs::remove_file(dir.path().join("out.csv")).unwrap();
    let (code, stderr) = run_binary(dir.path(), &scratch, &["--isolate"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("fmi2Error"), "{stderr}");
    assert_eq!(std::fs::read(dir.path().join("out.csv")).unwrap(), direct);
    assert_eq!(entries(&scratch), 0);
}
