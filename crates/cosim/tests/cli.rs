//! The `cosim` command line: .fmu and .ssp descriptions, --set/--start/--stop/--step,
//! --output and --interval, a run without output, `check` making every check of `run`
//! before loading, `info` and `format`.

mod common;

use common::{bundled_fmu, lit, workspace_root, write_description};
use std::{path::Path, process::Command};

fn cosim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
}

fn output(cmd: &mut Command) -> (bool, String, String) {
    let out = cmd.output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The CSV at `path`: header and rows of text fields.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(csv: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<f64> {
    let i = csv.0.iter().position(|c| c == name).unwrap();
    csv.1.iter().map(|r| r[i].parse().unwrap()).collect()
}

/// The project's coupled description, its FMU paths made absolute, in `dir`.
fn coupled_description(dir: &Path, extra_experiment: &str) -> Option<std::path::PathBuf> {
    for m in ["TurbulentWind", "PowerFlowController", "WindTurbine"] {
        bundled_fmu(m)?;
    }
    let text = std::fs::read_to_string(workspace_root().join("examples/wind_turbine_grid.toml"))
        .unwrap()
        .replace(
            "\"../target/fmu/",
            &format!("\"{}/target/fmu/", workspace_root().display()),
        )
        .replace("step = 0.01\n", &format!("step = 0.01\n{extra_experiment}"));
    Some(write_description(dir, "coupled.toml", &text))
}

#[test]
fn a_single_fmu_runs_from_its_default_experiment_with_set_and_stop() {
    let Some(gain) = bundled_fmu("Gain") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // No --output: <name>_out.csv in the current folder, as fmpy writes.
    let (ok, _, err) = output(
        cosim()
            .args(["run", "--stop", "0.5", "--set", "Gain.k=3"])
            .arg(&gain)
            .current_dir(dir.path()),
    );
    assert!(ok, "{err}");
    let table = csv(&dir.path().join("Gain_out.csv"));
    assert_eq!(table.0, ["time", "Gain.y"]);
    // Gain's DefaultExperiment step is 0.01 s: 50 steps, 51 rows; y = k u with u = 1.
    let t = column(&table, "time");
    assert_eq!(t.len(), 51);
    assert_eq!(*t.last().unwrap(), 0.5);
    assert!(column(&table, "Gain.y").iter().all(|&y| y == 3.0));
    assert!(err.contains("Gain_out.csv"), "{err}");
}

#[test]
fn set_values_are_read_as_the_parameters_type_and_checked_against_the_xml() {
    let Some(gain) = bundled_fmu("Gain") else {
        return;
    };
    let (ok, _, err) = output(
        cosim()
            .args([
                "check",
                "--set",
                "Gain.k=two",
                "--set",
                "Gain.nope=1",
                "--set",
            ])
            .arg("Gain.u=1")
            .arg(&gain),
    );
    assert!(!ok);
    assert!(
        err.contains("Gain.k is a Real: \"two\" is not a number"),
        "{err}"
    );
    assert!(err.contains("has no variable \"nope\""), "{err}");
    assert!(
        err.contains("\"Gain.u\"") && err.contains("not a settable parameter"),
        "{err}"
    );
    let Some(pfc) = bundled_fmu("PowerFlowController") else {
        return;
    };
    // law is an Integer in [1, 4] (modelDescription/PowerFlowController.xml).
    let (ok, _, err) = output(
        cosim()
            .args(["check", "--set", "PowerFlowController.law=5"])
            .arg(&pfc),
    );
    assert!(!ok);
    assert!(err.contains("\"law\" = 5 is above its maximum 4"), "{err}");
    let (ok, _, err) = output(
        cosim()
            .args(["check", "--set", "PowerFlowController.law=1.5"])
            .arg(&pfc),
    );
    assert!(!ok);
    assert!(err.contains("is an Integer"), "{err}");
    let (ok, out, err) = output(
        cosim()
            .args(["check", "--set", "PowerFlowController.law=4"])
            .arg(&pfc),
    );
    assert!(ok, "{err}");
    assert!(out.contains("OK"), "{out}");
}

#[test]
fn check_refuses_what_run_refuses_tolerance_min_max() {
    let Some(wind) = bundled_fmu("TurbulentWind") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for tolerance in ["0.0", "-1.0", "nan", "inf"] {
        let desc = write_description(
            dir.path(),
            "t.toml",
            &format!(
                "[experiment]\nstop = 1.0\nstep = 0.01\ntolerance = {tolerance}\n[[fmu]]\nname = \"w\"\npath = {}\n",
                lit(&wind)
            ),
        );
        for command in ["check", "run"] {
            let (ok, _, err) = output(cosim().arg(command).arg(&desc));
            assert!(!ok, "{command} accepted tolerance = {tolerance}");
            assert!(
                err.contains("t.toml:1: [experiment]: tolerance")
                    && err.contains("positive finite"),
                "{command} {tolerance}: {err}"
            );
        }
    }
    // V_hub has min = 0 m/s in the XML; I_ref too.
    let desc = write_description(
        dir.path(),
        "b.toml",
        &format!(
            "[experiment]\nstop = 1.0\nstep = 0.01\n[[fmu]]\nname = \"w\"\npath = {}\n[fmu.parameters]\nV_hub = -3\nI_ref = nan\nseed = 2\n",
            lit(&wind)
        ),
    );
    let (ok, _, err) = output(cosim().arg("check").arg(&desc));
    assert!(!ok);
    assert!(err.contains("2 problem(s)"), "{err}");
    assert!(
        err.contains(
            "b.toml:8: [[fmu]] #1 \"w\": parameter \"V_hub\" = -3 is below its minimum 0 m/s"
        ),
        "{err}"
    );
    assert!(
        err.contains("b.toml:9:") && err.contains("\"I_ref\" = NaN is not a number"),
        "{err}"
    );
}

#[test]
fn a_toml_run_without_output_says_nothing_was_saved_and_output_and_interval_apply() {
    let dir = tempfile::tempdir().unwrap();
    let Some(desc) = coupled_description(dir.path(), "") else {
        return;
    };
    let (ok, _, err) = output(
        cosim()
            .args(["run", "--stop", "0.2"])
            .arg(&desc)
            .current_dir(dir.path()),
    );
    assert!(ok, "{err}");
    assert!(
        err.contains("the 21 rows computed were not saved: add --output FILE"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a file was written"
    );

    let all = dir.path().join("all.csv");
    let (ok, _, err) = output(
        cosim()
            .args(["run", "--quiet", "--stop", "0.2", "-o"])
            .arg(&all)
            .arg(&desc),
    );
    assert!(ok, "{err}");
    let every = dir.path().join("every7.csv");
    let (ok, _, err) = output(
        cosim()
            .args([
                "run",
                "--quiet",
                "--stop",
                "0.2",
                "--interval",
                "7",
                "--output",
            ])
            .arg(&every)
            .arg(&desc),
    );
    assert!(ok, "{err}");
    let (all, every) = (csv(&all), csv(&every));
    assert_eq!(all.1.len(), 21);
    // Rows 0, 7, 14 and the last (20): the same text as in the full run.
    let kept: Vec<&Vec<String>> = [0, 7, 14, 20].iter().map(|&i| &all.1[i]).collect();
    assert_eq!(every.1.iter().collect::<Vec<_>>(), kept);
    let (ok, _, err) = output(cosim().args(["run", "--interval", "0"]).arg(&desc));
    assert!(!ok && err.contains("--interval 0"), "{err}");
    // --start/--step are checked as the file's own values are.
    let (ok, _, err) = output(
        cosim()
            .args(["check", "--step", "0.03", "--stop", "1"])
            .arg(&desc),
    );
    assert!(
        !ok && err.contains("not a whole number of steps of 0.03"),
        "{err}"
    );
}

#[test]
fn an_ssp_archive_gives_the_toml_descriptions_results_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let Some(desc) = coupled_description(dir.path(), "") else {
        return;
    };
    let ssp = dir.path().join("coupled.ssp");
    let out = Command::new("python3")
        .arg(workspace_root().join("examples/ssp/make_ssp.py"))
        .arg(&ssp)
        .arg("--fmu-dir")
        .arg(workspace_root().join("target/fmu"))
        .args(["--stop", "3", "--no-input-starts"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (ok, _, err) = output(
        cosim()
            .args(["run", "--quiet", "-o", "ssp.csv"])
            .arg(&ssp)
            .current_dir(dir.path()),
    );
    assert!(ok, "{err}");
    let (ok, _, err) = output(
        cosim()
            .args(["run", "--quiet", "--stop", "3", "-o", "toml.csv"])
            .arg(&desc)
            .current_dir(dir.path()),
    );
    assert!(ok, "{err}");
    let (a, b) = (
        csv(&dir.path().join("ssp.csv")),
        csv(&dir.path().join("toml.csv")),
    );
    assert_eq!(a.1.len(), 301);
    let common: Vec<&String> = a.0.iter().filter(|c| b.0.contains(c)).collect();
    // The SSP records the components' output connectors (make_ssp.py's SHOWN and connected).
    for c in [
        "wt.omega_r",
        "pfc.T_g",
        "grid.delta",
        "grid.E_upfc",
        "wind.v",
    ] {
        assert!(common.iter().any(|x| *x == c), "{c} not in {common:?}");
    }
    for c in common {
        let (ia, ib) = (
            a.0.iter().position(|x| x == c).unwrap(),
            b.0.iter().position(|x| x == c).unwrap(),
        );
        for (ra, rb) in a.1.iter().zip(&b.1) {
            assert_eq!(ra[ia], rb[ib], "{c} at t = {}", ra[0]);
        }
    }
    // The archive's parameters can be changed like any description's.
    let (ok, _, err) = output(cosim().args(["check", "--set", "pfc.law=0"]).arg(&ssp));
    assert!(!ok && err.contains("below its minimum 1"), "{err}");
}

#[test]
fn info_prints_clean_values_and_format_is_reachable_from_help() {
    let Some(wt) = bundled_fmu("WindTurbine") else {
        return;
    };
    let (ok, out, err) = output(cosim().arg("info").arg(&wt));
    assert!(ok, "{err}");
    assert!(!out.contains("Some(") && !out.contains("None"), "{out}");
    assert!(
        out.contains("default run   start 0 s, stop 120 s, step 0.01 s"),
        "{out}"
    );
    // R: min="0" in the XML, start 21.65 m.
    let r = out.lines().find(|l| l.starts_with("R ")).unwrap();
    let fields: Vec<&str> = r.split_whitespace().collect();
    assert_eq!(
        &fields[..8],
        ["R", "3", "parameter", "fixed", "Real", "m", "21.65", "0"],
        "{r}"
    );
    assert!(
        out.lines().all(|l| l.chars().count() < 260),
        "a line is not shortened"
    );
    let (_, full, _) = output(cosim().args(["info", "--full"]).arg(&wt));
    assert!(full.len() > out.len());

    let (_, help, _) = output(cosim().arg("--help"));
    assert!(help.contains("cosim format"), "{help}");
    let (ok, format, _) = output(cosim().arg("format"));
    assert!(ok);
    for needle in [
        "[experiment]",
        "[[connection]]",
        "SSP archives",
        "--interval",
        "DefaultExperiment",
    ] {
        assert!(format.contains(needle), "{needle}");
    }
}

#[test]
fn cosim_log_and_rust_log_filter_the_fmus_messages_by_level_and_instance() {
    let dir = tempfile::tempdir().unwrap();
    let desc = write_description(
        dir.path(),
        "logging.toml",
        &format!(
            "[experiment]\nstop = 0.02\nstep = 0.01\n\n[[fmu]]\nname = \"grid\"\npath = {}\nlogging = true\n",
            lit(&common::omib_fmu())
        ),
    );
    // The lines of instance `grid` at info level on stderr, with these variables set.
    let grid_lines = |vars: &[(&str, &str)]| {
        let mut cmd = cosim();
        cmd.args(["run", "--quiet"])
            .arg(&desc)
            .env_remove("COSIM_LOG")
            .env_remove("RUST_LOG");
        for (k, v) in vars {
            cmd.env(k, v);
        }
        let (ok, _, err) = output(&mut cmd);
        assert!(ok, "{vars:?}: {err}");
        err.lines()
            .filter(|l| l.starts_with("[INFO grid] "))
            .count()
    };
    let all = grid_lines(&[]);
    assert!(
        all > 0,
        "loggingOn = true logged nothing at the default level"
    );
    assert_eq!(grid_lines(&[("COSIM_LOG", "warn")]), 0);
    assert_eq!(grid_lines(&[("COSIM_LOG", "warn,grid=info")]), all);
    assert_eq!(grid_lines(&[("COSIM_LOG", "info,grid=off")]), 0);
    assert_eq!(grid_lines(&[("RUST_LOG", "error")]), 0);
    // COSIM_LOG wins over RUST_LOG.
    assert_eq!(
        grid_lines(&[("COSIM_LOG", "info"), ("RUST_LOG", "off")]),
        all
    );
}
