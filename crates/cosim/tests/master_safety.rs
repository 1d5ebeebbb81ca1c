//! The master under careless input: bounded step counts, results kept on failure and on
//! signals, outputs that never overwrite inputs, relative file parameters, `--timeout`.

mod common;

use std::{
    path::{Path, PathBuf},
    process::Command,
    sync::atomic::AtomicBool,
    time::{Duration, Instant},
};

use common::{bundled_fmu, lit, omib_fmu, write_description};
use cosim::{CsvRecorder, MemoryRecorder, Plan, Problem, Recorder, System, Value};

fn cosim_bin() -> &'static str {
    env!("CARGO_BIN_EXE_cosim")
}

fn refused(path: &Path) -> Vec<Problem> {
    match Plan::from_file(path) {
        Ok(_) => panic!("{} was accepted", path.display()),
        Err(p) => p,
    }
}

fn has(problems: &[Problem], needle: &str) -> bool {
    problems.iter().any(|p| p.to_string().contains(needle))
}

fn omib_description(dir: &Path, name: &str, experiment: &str) -> PathBuf {
    let text = format!(
        "[experiment]\n{experiment}\n\n[[fmu]]\nname = \"grid\"\npath = {}\n\n[record]\nsignals = [\"grid.delta\"]\n",
        lit(&omib_fmu())
    );
    write_description(dir, name, &text)
}

/// The `.part` files a run may leave next to its output (none after any run).
fn part_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".part"))
        .collect()
}

#[test]
fn step_counts_are_bounded_in_validation() {
    let dir = tempfile::tempdir().unwrap();
    for (experiment, needle) in [
        // Overflows to an infinite count, which a whole-number check alone lets pass.
        ("stop = 1e300\nstep = 1e-300", "more than the limit of 1e9"),
        ("stop = 1e12\nstep = 1.0", "more than the limit of 1e9"),
        // 10⁹ steps × 2 columns × 8 bytes = 16 GB.
        ("stop = 1e7\nstep = 0.01", "more than the budget of 4 GiB"),
        // Used to pass: 10⁻⁶ of 10⁶ steps is a whole step.
        (
            "stop = 1000000.5\nstep = 1.0",
            "not a whole number of steps",
        ),
    ] {
        let path = omib_description(dir.path(), "steps.toml", experiment);
        let problems = refused(&path);
        assert!(
            problems
                .iter()
                .any(|p| p.file == path && p.entry == "[experiment]" && p.message.contains(needle)),
            "{experiment}: {problems:#?}"
        );
        // `cosim check` says so too.
        let out = Command::new(cosim_bin())
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{experiment}: check said OK");
        assert!(String::from_utf8_lossy(&out.stderr).contains(needle));
    }
    // Within the limits, and the same checks for a stop override.
    let path = omib_description(dir.path(), "ok.toml", "stop = 1.0\nstep = 0.01");
    let plan = Plan::from_file(&path).unwrap();
    let problems = plan.clone().with_overrides(&[], Some(1e300)).unwrap_err();
    assert!(has(&problems, "override stop") && has(&problems, "limit of 1e9"));
    let problems = plan.with_overrides(&[], Some(5e6)).unwrap_err();
    assert!(has(&problems, "budget of 4 GiB"), "{problems:#?}");
}

/// Gain `a` feeds itself with gain 10¹⁰⁰: its input overflows to infinity at t = 0.3 and
/// its doStep returns fmi2Error; `b` follows `a`.
fn failing_description(dir: &Path, output: &str) -> Option<PathBuf> {
    let gain = bundled_fmu("Gain")?;
    let text = format!(
        r#"[experiment]
stop = 1.0
step = 0.1
output = "{output}"

[[fmu]]
name = "a"
path = {g}

[[fmu]]
name = "b"
path = {g}

[[connection]]
from = "a.y"
to = "a.u"
gain = 1e100
offset = 1.0

[[connection]]
from = "a.y"
to = "b.u"

[record]
signals = ["a.y", "b.y"]
"#,
        g = lit(&gain)
    );
    Some(write_description(dir, "fail.toml", &text))
}

#[test]
fn failure_part_way_keeps_the_rows_and_terminates_the_other_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = failing_description(dir.path(), "fail.csv") else {
        return;
    };
    let csv = dir.path().join("fail.csv");
    std::fs::write(&csv, "previous results\n").unwrap();
    let mut system = System::from_file(&path).unwrap();
    let err = system.run(&mut |_| {}).unwrap_err();
    let message = err.to_string();
    // The loop's value overflows to infinity, which the FMU refuses when it is set.
    assert!(
        message.contains("\"a\"")
            && message.contains("fmi2SetReal")
            && message.contains("fmi2Error"),
        "{message}"
    );
    // Rows at t = 0, 0.1, 0.2, 0.3: all computed before the failing step.
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,a.y,b.y");
    assert_eq!(lines.len(), 5, "{text}");
    assert!(lines[4].starts_with("0.30000000000000004,"), "{text}");
    assert!(part_files(dir.path()).is_empty());
    // `b` was terminated (a second fmi2Terminate is refused); `a`, which returned
    // fmi2Error, was not.
    let b = system.fmu_mut("b").unwrap();
    assert!(b.instance.terminate().is_err(), "b was not terminated");
}

#[test]
fn failure_part_way_in_the_binary_saves_the_rows_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = failing_description(dir.path(), "out/fail.csv") else {
        return;
    };
    let out = Command::new(cosim_bin())
        .args(["run", path.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("wrote the 4 rows computed so far")
            && stderr.contains("0.30000000000000004"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(dir.path().join("out/fail.csv")).unwrap();
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(part_files(&dir.path().join("out")).is_empty());
}

#[test]
fn an_interrupt_flag_stops_the_run_with_the_rows_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let path = omib_description(dir.path(), "int.toml", "stop = 1.0\nstep = 0.01");
    let mut system = System::from_file(&path).unwrap();
    let flag = AtomicBool::new(true);
    let mut memory = MemoryRecorder::default();
    let err = system
        .run_with(&mut memory, &mut |_| {}, Some(&flag))
        .unwrap_err();
    assert!(
        matches!(err, cosim::Error::Interrupted { time } if time == 0.0),
        "{err}"
    );
    assert_eq!(memory.table.n_rows(), 1);
    // The FMU was terminated: the system runs again (after fmi2Reset) to the end.
    let summary = system.run(&mut |_| {}).unwrap();
    assert_eq!(summary.table.n_rows(), 101);
}

/// A 10⁸-step run of OmibUpfc (minutes), stopped by SIGINT or SIGTERM once rows are on disk.
#[cfg(unix)]
fn signal_stops_the_binary(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let path = omib_description(
        dir.path(),
        "long.toml",
        "stop = 1e6\nstep = 0.01\noutput = \"long.csv\"",
    );
    let csv = dir.path().join("long.csv");
    std::fs::write(&csv, "previous results\n").unwrap();
    let child = Command::new(cosim_bin())
        .args(["run", path.to_str().unwrap()])
        .env("TMPDIR", &tmp)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file holds some rows.
    let started = Instant::now();
    loop {
        let size: u64 = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
            .filter_map(|e| e.metadata().ok())
            .map(|m| m.len())
            .sum();
        if size > 100_000 {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no rows written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // The previous results stay in place while the run writes.
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "previous results\n");
    let ok = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t ="), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time,grid.delta\n0.0,"), "{}", &text[..40]);
    assert!(text.ends_with('\n'));
    let rows = text.lines().count() - 1;
    assert!(rows > 1000, "{rows} rows");
    assert!(
        stderr.contains(&format!("wrote the {rows} rows computed so far")),
        "{stderr}"
    );
    assert!(part_files(dir.path()).is_empty());
    // The extracted FMU was removed.
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().flatten().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[cfg(unix)]
#[test]
fn sigint_saves_the_rows_so_far_and_removes_the_extracted_fmus() {
    signal_stops_the_binary("-INT");
}

#[cfg(unix)]
#[test]
fn sigterm_saves_the_rows_so_far_and_removes_the_extracted_fmus() {
    signal_stops_the_binary("-TERM");
}

#[test]
fn the_streamed_csv_equals_the_in_memory_table_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let path = omib_description(
        dir.path(),
        "same.toml",
        "stop = 2.0\nstep = 0.01\noutput = \"binary.csv\"",
    );
    let out = Command::new(cosim_bin())
        .args(["run", "--quiet", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let streamed = std::fs::read(dir.path().join("binary.csv")).unwrap();
    let mut system = System::from_file(&path).unwrap();
    let summary = system.run(&mut |_| {}).unwrap();
    assert_eq!(summary.table.n_rows(), 201);
    let mut in_memory = Vec::new();
    summary.table.write_csv(&mut in_memory).unwrap();
    assert_eq!(streamed, in_memory);
    // System::run wrote the same file (through its temporary file).
    assert_eq!(
        std::fs::read(dir.path().join("binary.csv")).unwrap(),
        in_memory
    );
    // A second run through a MemoryRecorder gives the same table.
    let mut memory = MemoryRecorder::default();
    system.run_with(&mut memory, &mut |_| {}, None).unwrap();
    assert_eq!(memory.table, summary.table);
}

#[test]
fn an_uncommitted_csv_leaves_the_previous_file_intact() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("r.csv");
    std::fs::write(&csv, "previous results\n").unwrap();
    {
        let mut rec = CsvRecorder::create(&csv).unwrap();
        rec.begin(&["time".into(), "x".into()], 3).unwrap();
        rec.row(&[0.0, 1.0]).unwrap();
        assert!(rec.temp_path().exists());
        // Dropped without commit: a write that did not finish.
    }
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "previous results\n");
    assert!(part_files(dir.path()).is_empty());
    let mut rec = CsvRecorder::create(&csv).unwrap();
    rec.begin(&["time".into(), "x".into()], 1).unwrap();
    rec.row(&[0.0, 1.5]).unwrap();
    rec.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "time,x\n0.0,1.5\n");
    assert!(part_files(dir.path()).is_empty());
}

#[test]
fn outputs_that_would_overwrite_inputs_are_refused_before_stepping() {
    let dir = tempfile::tempdir().unwrap();
    let fmu_copy = dir.path().join("grid.fmu");
    std::fs::copy(omib_fmu(), &fmu_copy).unwrap();
    let fmu_bytes = std::fs::read(&fmu_copy).unwrap();
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    std::fs::write(dir.path().join("plain"), "a file").unwrap();
    for (output, needle) in [
        ("self.toml", "is the description file itself"),
        ("./sub/../self.toml", "is the description file itself"),
        ("grid.fmu", "is the FMU"),
        ("folder", "is a folder"),
        ("plain/x.csv", "is not a folder"),
    ] {
        if output.contains("sub") {
            std::fs::create_dir_all(dir.path().join("sub")).unwrap();
        }
        let text = format!(
            "[experiment]\nstop = 0.1\nstep = 0.01\noutput = \"{output}\"\n\n[[fmu]]\nname = \"grid\"\npath = \"grid.fmu\"\n\n[record]\nsignals = [\"grid.delta\"]\n"
        );
        let path = write_description(dir.path(), "self.toml", &text);
        let problems = refused(&path);
        assert!(
            problems
                .iter()
                .any(|p| p.entry == "[experiment]" && p.message.contains(needle)),
            "{output}: {problems:#?}"
        );
        // The binary refuses it before anything runs, and nothing is overwritten.
        let out = Command::new(cosim_bin())
            .args(["run", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        assert_eq!(std::fs::read(&fmu_copy).unwrap(), fmu_bytes);
        assert!(dir.path().join("folder").is_dir());
    }
    assert!(part_files(dir.path()).is_empty());
}

#[cfg(unix)]
#[test]
fn an_unwritable_output_folder_is_refused_before_stepping() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    // Root writes anywhere: nothing to check then.
    let writable = tempfile::tempfile_in(&locked).is_ok();
    let path = omib_description(
        dir.path(),
        "locked.toml",
        "stop = 0.1\nstep = 0.01\noutput = \"locked/sub/r.csv\"",
    );
    let result = Plan::from_file(&path);
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    if writable {
        assert!(result.is_ok());
    } else {
        let problems = result.unwrap_err();
        assert!(has(&problems, "cannot write in"), "{problems:#?}");
    }
    assert!(std::fs::read_dir(&locked).unwrap().next().is_none());
}

#[test]
fn relative_file_parameters_resolve_against_the_description_folder() {
    let Some(wind) = bundled_fmu("TurbulentWind") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("data")).unwrap();
    std::fs::write(
        dir.path().join("data/wind.csv"),
        "time,speed\n0,8.0\n10,8.0\n",
    )
    .unwrap();
    let text = format!(
        "[experiment]\nstop = 1.0\nstep = 0.1\n\n[[fmu]]\nname = \"wind\"\npath = {}\n[fmu.parameters]\nwind_file = \"data/wind.csv\"\n\n[record]\nsignals = [\"wind.v\"]\n",
        lit(&wind)
    );
    let path = write_description(dir.path(), "w.toml", &text);
    let plan = Plan::from_file(&path).unwrap();
    let expected = std::path::absolute(dir.path().join("data/wind.csv")).unwrap();
    let value = &plan.fmus[0].parameters[0].1;
    assert_eq!(
        value,
        &Value::String(expected.to_str().unwrap().to_owned()),
        "resolved against the description's folder"
    );
    // Run from another working folder: the FMU plays the file back.
    let mut system = System::from_plan(plan.clone()).unwrap();
    let summary = system.run(&mut |_| {}).unwrap();
    assert_eq!(summary.table.last("wind.v"), Some(8.0));
    // A name with no such file next to the description goes to the FMU unchanged (it
    // resolves it against its resources folder); an override follows the same rule.
    let plan = plan
        .with_overrides(
            &[(
                "wind.wind_file".into(),
                Value::String("nothing_here.csv".into()),
            )],
            None,
        )
        .unwrap();
    assert_eq!(
        plan.fmus[0].parameters[0].1,
        Value::String("nothing_here.csv".into())
    );
}

#[test]
fn timeout_saves_the_rows_so_far_and_exits_with_status_3() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let path = omib_description(
        dir.path(),
        "slow.toml",
        "stop = 1e5\nstep = 0.01\noutput = \"slow.csv\"",
    );
    // No macro step finishes within a nanosecond of the watchdog's look.
    let out = Command::new(cosim_bin())
        .args(["run", "--timeout", "1e-9", path.to_str().unwrap()])
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("timeout"), "{stderr}");
    if let Ok(text) = std::fs::read_to_string(dir.path().join("slow.csv")) {
        let rows = text.lines().count() - 1;
        assert!(text.ends_with('\n'));
        assert!(
            stderr.contains(&format!("wrote the {rows} rows computed so far")),
            "{stderr}"
        );
    } else {
        assert!(stderr.contains("no row was recorded"), "{stderr}");
    }
    assert!(part_files(dir.path()).is_empty());
    assert!(std::fs::read_dir(&tmp).unwrap().next().is_none());
}

/// examples/ssp/make_ssp.py with the FMUs copied to `dir`, or `None` without python3 or the
/// bundled FMUs.
fn make_ssp_setup(dir: &Path) -> Option<PathBuf> {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("skipped: no python3");
        return None;
    }
    for m in [
        "TurbulentWind",
        "PowerFlowController",
        "WindTurbine",
        "OmibUpfc",
    ] {
        std::fs::copy(bundled_fmu(m)?, dir.join(format!("{m}.fmu"))).unwrap();
    }
    Some(common::workspace_root().join("examples/ssp"))
}

#[test]
fn make_ssp_refuses_an_input_fmu_as_output_and_keeps_an_archive_on_failure() {
    let dir = tempfile::tempdir().unwrap();
    let Some(ssp_dir) = make_ssp_setup(dir.path()) else {
        return;
    };
    let omib = dir.path().join("OmibUpfc.fmu");
    let before = std::fs::read(&omib).unwrap();
    let out = Command::new("python3")
        .arg(ssp_dir.join("make_ssp.py"))
        .arg(&omib)
        .arg("--fmu-dir")
        .arg(dir.path())
        .arg("--no-input-starts")
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is the input FMU"));
    assert_eq!(
        std::fs::read(&omib).unwrap(),
        before,
        "the FMU was overwritten"
    );
    // A failure while writing (here: the SSD cannot be made) leaves the archive in place.
    let ssp = dir.path().join("coupled.ssp");
    std::fs::write(&ssp, "previous archive").unwrap();
    let script = format!(
        "import sys; sys.path.insert(0, {dir:?}); import make_ssp\n\
         def broken(**kw): raise RuntimeError('no SSD')\n\
         make_ssp.ssd = broken\n\
         try:\n    make_ssp.write_ssp({ssp:?}, {fmus:?}, consistent_inputs=False)\n\
         except RuntimeError:\n    sys.exit(7)\n",
        dir = ssp_dir.display().to_string(),
        ssp = ssp.display().to_string(),
        fmus = dir.path().display().to_string(),
    );
    let out = Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(7),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&ssp).unwrap(), "previous archive");
    assert!(part_files(dir.path()).is_empty());
    // And a good run replaces it.
    let out = Command::new("python3")
        .arg(ssp_dir.join("make_ssp.py"))
        .arg(&ssp)
        .arg("--fmu-dir")
        .arg(dir.path())
        .arg("--no-input-starts")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read(&ssp).unwrap().starts_with(b"PK"));
    assert!(part_files(dir.path()).is_empty());
}

#[test]
fn long_runs_report_progress() {
    let dir = tempfile::tempdir().unwrap();
    // 3·10⁶ doSteps: over a second of wall time.
    let path = omib_description(dir.path(), "progress.toml", "stop = 30000.0\nstep = 0.01");
    let out = Command::new(cosim_bin())
        .args(["run", path.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("100.0 %  t = 30000 s"), "{stderr}");
    let lines = stderr.lines().filter(|l| l.contains(" %  t = ")).count();
    assert!(lines >= 2, "{stderr}");
    // --quiet prints none.
    let out = Command::new(cosim_bin())
        .args(["run", "--quiet", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
