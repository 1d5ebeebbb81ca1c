//! Runs of the OmibUpfc FMU through the importer and the master.

mod common;

use common::{lit, omib_fmu, write_description};
use cosim::{Causality, Fmu, System, VarType};

fn delta_s() -> f64 {
    (1.1f64 / (1.075 / 0.85)).asin()
}

fn single(dir: &std::path::Path, stop: f64, step: f64, output: bool) -> std::path::PathBuf {
    let out = if output {
        "output = \"results/run.csv\"\n"
    } else {
        ""
    };
    write_description(
        dir,
        "single.toml",
        &format!(
            r#"
[experiment]
stop = {stop:?}
step = {step:?}
{out}
[[fmu]]
name = "grid"
path = {}

[record]
signals = ["grid.delta", "grid.ddelta", "grid.P_e", "grid.synchronism_lost"]
"#,
            lit(&omib_fmu())
        ),
    )
}

#[test]
fn a_loads_lists_and_settles_at_delta_s() {
    let fmu = Fmu::load(&omib_fmu(), "grid", false).expect("loads through the importer");
    let md = &fmu.model;
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.cs_model_identifier.as_deref(), Some("OmibUpfc"));
    let p_m = md.variable("P_m").unwrap();
    assert_eq!(p_m.causality, Causality::Input);
    assert_eq!(p_m.var_type, VarType::Real);
    assert_eq!(p_m.unit.as_deref(), Some("pu"));
    let delta = md.variable("delta").unwrap();
    assert_eq!(delta.causality, Causality::Output);
    assert_eq!(delta.unit.as_deref(), Some("rad"));
    assert_eq!(
        md.variable("feedforward").unwrap().var_type,
        VarType::Boolean
    );
    assert!(md.variables.len() >= 30);
    drop(fmu);

    let dir = tempfile::tempdir().unwrap();
    let desc = single(dir.path(), 10.0, 0.001, true);
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let summary = system.run(&mut |_| {}).unwrap();
    assert_eq!(summary.steps, 10_000);
    assert_eq!(summary.do_steps, 10_000);
    let t = &summary.table;
    assert_eq!(t.columns[0], "time");
    assert_eq!(t.n_rows(), 10_001);
    assert_eq!(t.row(0)[1], 1.8, "starts at the faulted delta_start");
    assert!((t.last("time").unwrap() - 10.0).abs() < 1e-12);
    let d = t.last("grid.delta").unwrap();
    assert!(
        (d - delta_s()).abs() < 1e-3,
        "delta(10 s) = {d}, delta_s = {}",
        delta_s()
    );
    // The CSV round-trips exactly.
    let csv = std::fs::read_to_string(dir.path().join("results/run.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,grid.delta,grid.ddelta,grid.P_e,grid.synchronism_lost"
    );
    let values: Vec<f64> = csv
        .lines()
        .skip(1)
        .flat_map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(values, t.data);
}

#[test]
fn b_reset_and_rerun_is_identical() {
    let dir = tempfile::tempdir().unwrap();
    let desc = single(dir.path(), 2.0, 0.01, false);
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let first = system.run(&mut |_| {}).unwrap().table;
    let second = system.run(&mut |_| {}).unwrap().table; // resets first
    assert_eq!(first.data.len(), 201 * 5);
    assert!(first
        .data
        .iter()
        .zip(&second.data)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    system.reset().unwrap();
    let third = system.run(&mut |_| {}).unwrap().table;
    assert_eq!(first, third);
}

#[test]
fn b2_timing_reports_each_fmu_and_changes_no_result() {
    let dir = tempfile::tempdir().unwrap();
    let desc = single(dir.path(), 2.0, 0.01, false);
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let plain = system.run(&mut |_| {}).unwrap();
    assert!(plain.fmu_times.is_none(), "timing is off by default");
    system.set_timing(true);
    let timed = system.run(&mut |_| {}).unwrap();
    assert_eq!(plain.table, timed.table, "timing must not change the run");
    let times = timed.fmu_times.expect("per-FMU times");
    assert_eq!(times.len(), 1);
    assert_eq!(times[0].0, "grid");
    assert!(times[0].1 > std::time::Duration::ZERO);
    assert!(
        times[0].1 <= timed.wall_time,
        "{times:?} vs {:?}",
        timed.wall_time
    );
}

/// Step `n` times from time `t0`, recording delta/ddelta bit patterns.
fn trajectory(fmu: &mut Fmu, t0: f64, h: f64, n: usize) -> Vec<u64> {
    let vrs = [
        fmu.model.variable("delta").unwrap().value_reference,
        fmu.model.variable("ddelta").unwrap().value_reference,
        fmu.model.variable("H").unwrap().value_reference,
    ];
    let mut v = [0.0; 3];
    let mut out = Vec::new();
    for k in 0..n {
        fmu.instance
            .do_step(t0 + k as f64 * h, h, true)
            .expect("doStep");
        fmu.instance.get_real(&vrs, &mut v).unwrap();
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    out
}

fn initialized(name: &str) -> Fmu {
    let mut fmu = Fmu::load(&omib_fmu(), name, false).unwrap();
    fmu.instance.setup_experiment(None, 0.0, None).unwrap();
    fmu.instance.enter_initialization_mode().unwrap();
    fmu.instance.exit_initialization_mode().unwrap();
    fmu
}

#[test]
fn c_fmu_state_get_set_serialize_round_trips() {
    let h = 0.01;
    let mut fmu = initialized("grid");
    assert!(fmu.model.can_get_and_set_fmu_state && fmu.model.can_serialize_fmu_state);
    let _ = trajectory(&mut fmu, 0.0, h, 50); // t = 0.5
    let state = fmu.instance.get_fmu_state().unwrap();
    let bytes = fmu.instance.serialize_fmu_state(&state).unwrap();
    let reference = trajectory(&mut fmu, 0.5, h, 100);

    // Restore the saved state in the same instance.
    fmu.instance.set_fmu_state(&state).ok().unwrap();
    assert_eq!(trajectory(&mut fmu, 0.5, h, 100), reference);

    // Deserialize into the same instance.
    let restored = fmu.instance.deserialize_fmu_state(&bytes).unwrap();
    fmu.instance.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(trajectory(&mut fmu, 0.5, h, 100), reference);
    let again = fmu.instance.get_fmu_state().unwrap();
    assert_eq!(
        fmu.instance.serialize_fmu_state(&again).unwrap().len(),
        bytes.len()
    );

    // Deserialize into a fresh instance of a separately extracted FMU.
    let mut other = initialized("other");
    let s = other.instance.deserialize_fmu_state(&bytes).unwrap();
    other.instance.set_fmu_state(&s).ok().unwrap();
    assert_eq!(trajectory(&mut other, 0.5, h, 100), reference);

    // Bad bytes are rejected, not a crash.
    let mut bad = bytes.clone();
    bad.truncate(bad.len() / 2);
    assert!(other.instance.deserialize_fmu_state(&bad).is_err());
}

#[test]
fn f_two_instances_through_a_gain() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = lit(&omib_fmu());
    // "a" feeds its electrical power into "b" (with feedforward on); "b" feeds "a" back
    // (a backward edge: one step of delay).
    let desc = write_description(
        dir.path(),
        "two.toml",
        &format!(
            r#"
[experiment]
stop = 5.0
step = 0.001
output = "two.csv"

[[fmu]]
name = "a"
path = {fmu}

[[fmu]]
name = "b"
path = {fmu}
[fmu.parameters]
feedforward = true
delta_start = 1.0

[[connection]]
from = "a.P_e"
to = "b.P_m"
gain = 1.0
offset = 0.0

[[connection]]
from = "b.P_e"
to = "a.P_m"
gain = 0.5
offset = 0.55

[record]
signals = ["a.delta", "b.delta", "a.P_e", "b.P_e", "b.u_e1"]
"#
        ),
    );
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let explain = system.explain();
    assert!(
        explain.contains("set b.P_m = a.P_e: its value at t+h"),
        "{explain}"
    );
    assert!(
        explain.contains("set a.P_m = b.P_e * 0.5 + 0.55: its value at t: the source steps later"),
        "{explain}"
    );
    let s = system.run(&mut |_| {}).unwrap();
    assert_eq!(s.do_steps, 2 * 5000);
    let t = &s.table;
    assert!(t.data.iter().all(|x| x.is_finite()));
    assert_eq!(t.row(0)[2], 1.0, "b starts from its delta_start parameter");
    assert!(dir.path().join("two.csv").exists());
    // b's feedforward is active: its control signal moves.
    let u = t.column("b.u_e1").unwrap();
    assert!(u.iter().any(|&x| x != 0.0));
}
