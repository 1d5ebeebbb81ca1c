//! Hardening of the bundled FMUs through the master's importer and the master:
//! memory over many instantiate/free cycles (RSS and valgrind), threads, and
//! long and extreme runs. Needs `cargo xtask bundle` (target/fmu/*.fmu); an FMU
//! whose bundle is missing is skipped with a message (OmibUpfc is built if needed).
//!
//! The RSS and valgrind measurements run in a child process (this test binary
//! again, with the ignored `child_instance_cycles` test selected) so that the
//! other tests' threads do not disturb the process's resident memory.

mod common;

use common::{bundled_fmu as fmu_path, lit, models, omib_fmu, write_description};
use cosim::{Fmu, Library, System};
use std::{
    process::Command,
    sync::Arc,
    sync::{Mutex, Once},
    time::Instant,
};

/// Log records of level Warn and Error: (level, instance name, message); Info is counted.
struct Capture {
    records: Mutex<Vec<(log::Level, String, String)>>,
}
static CAPTURE: Capture = Capture {
    records: Mutex::new(Vec::new()),
};
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.level() <= log::Level::Warn {
            self.records.lock().unwrap().push((
                r.level(),
                r.target().to_owned(),
                r.args().to_string(),
            ));
        }
    }
    fn flush(&self) {}
}
fn capture_logs() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        log::set_logger(&CAPTURE).expect("no other logger in this test binary");
        log::set_max_level(log::LevelFilter::Trace);
    });
}
fn logged(target: &str) -> Vec<(log::Level, String)> {
    CAPTURE
        .records
        .lock()
        .unwrap()
        .iter()
        .filter(|(_, t, _)| t == target)
        .map(|(l, _, m)| (*l, m.clone()))
        .collect()
}

fn default_step(fmu: &Fmu) -> f64 {
    fmu.model.default_step.unwrap_or(0.01)
}

fn real_outputs(fmu: &Fmu) -> Vec<u32> {
    fmu.model
        .variables
        .iter()
        .filter(|v| v.causality == cosim::Causality::Output && v.var_type == cosim::VarType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// Resident set size of this process in kB (VmRSS of /proc/self/status).
fn rss_kb() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

/// instantiate, setup, initialize, 10 doSteps, free: `n` times on one import.
fn cycles(library: &Arc<Library>, n: usize, h: f64) {
    for k in 0..n {
        let mut inst = library
            .instantiate(&format!("cycle{}", k % 7), false, false)
            .expect("fmi2Instantiate");
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for s in 0..10 {
            inst.do_step(s as f64 * h, h, true).unwrap();
        }
        drop(inst);
    }
}

/// The child side of the RSS and valgrind tests: HARDENING_MODELS (comma separated),
/// HARDENING_CYCLES, HARDENING_WARMUP. Prints `RSS <model> <cycles> <warm kB> <end kB> <s>`.
#[test]
#[ignore = "run by memory_cycles_* in a child process"]
fn child_instance_cycles() {
    let models = std::env::var("HARDENING_MODELS").unwrap_or_else(|_| "Gain".into());
    let n: usize = std::env::var("HARDENING_CYCLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let warm: usize = std::env::var("HARDENING_WARMUP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    for model in models.split(',') {
        let Some(path) = fmu_path(model) else {
            continue;
        };
        let import = Library::load(&path).unwrap();
        let h = Fmu::load(&path, "probe", false)
            .map(|f| default_step(&f))
            .unwrap();
        cycles(&import, warm, h);
        let before = rss_kb();
        let t = Instant::now();
        cycles(&import, n, h);
        let after = rss_kb();
        println!(
            "RSS {model} {n} {before} {after} {:.3}",
            t.elapsed().as_secs_f64()
        );
        drop(import);
    }
}

fn child(models: &str, n: usize, warm: usize, valgrind: bool) -> std::process::Output {
    let exe = std::env::current_exe().unwrap();
    let mut cmd = if valgrind {
        let mut c = Command::new("valgrind");
        c.args([
            "--tool=memcheck",
            "--leak-check=full",
            "--show-leak-kinds=definite",
            "--errors-for-leak-kinds=definite",
            "--num-callers=30",
        ])
        .arg(&exe);
        c
    } else {
        Command::new(&exe)
    };
    cmd.args([
        "--exact",
        "child_instance_cycles",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
    ])
    .env("HARDENING_MODELS", models)
    .env("HARDENING_CYCLES", n.to_string())
    .env("HARDENING_WARMUP", warm.to_string());
    cmd.output().expect("running the child test process")
}

/// 10,000 instantiate/setup/init/10 steps/free cycles of each FMU in one process:
/// resident memory after the last cycle within 2 MB of that after 1,000 warm-up cycles.
#[test]
fn memory_cycles_10000_per_fmu_do_not_grow_rss() {
    const BOUND_KB: i64 = 2048;
    let models: Vec<String> = models()
        .into_iter()
        .filter(|m| fmu_path(m).is_some())
        .collect();
    let out = child(&models.join(","), 10_000, 1_000, false);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "child failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let mut seen = 0;
    // the harness may print "test child_instance_cycles ... " on the first line
    for line in stdout
        .lines()
        .filter_map(|l| l.find("RSS ").map(|i| &l[i..]))
    {
        let f: Vec<&str> = line.split_whitespace().collect();
        let (model, before, after): (&str, i64, i64) =
            (f[1], f[3].parse().unwrap(), f[4].parse().unwrap());
        println!(
            "{model}: 10000 cycles in {} s, RSS {before} kB -> {after} kB (growth {} kB, bound {BOUND_KB} kB)",
            f[5],
            after - before
        );
        assert!(
            after - before < BOUND_KB,
            "{model}: RSS grew by {} kB over 10,000 cycles",
            after - before
        );
        seen += 1;
    }
    assert_eq!(seen, models.len(), "{stdout}");
}

/// 200 cycles of OmibUpfc under valgrind memcheck: "definitely lost" is 0 bytes.
#[test]
fn memory_cycles_under_valgrind_lose_nothing() {
    if Command::new("valgrind").arg("--version").output().is_err() {
        eprintln!("skipped: valgrind is not installed");
        return;
    }
    let t = Instant::now();
    let out = child("OmibUpfc", 200, 0, true);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{}\n{stderr}", out.status);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("RSS OmibUpfc 200"),
        "the child did not run its cycles"
    );
    // "definitely lost: 0 bytes in 0 blocks", or no leak summary at all when every block was freed
    let lost: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("definitely lost:"))
        .collect();
    let freed = stderr.contains("All heap blocks were freed");
    assert!(freed || !lost.is_empty(), "no leak summary:\n{stderr}");
    for l in &lost {
        assert!(l.contains("definitely lost: 0 bytes"), "{l}\n{stderr}");
    }
    let errors = stderr
        .lines()
        .find(|l| l.contains("ERROR SUMMARY"))
        .unwrap_or("");
    println!(
        "valgrind, 200 OmibUpfc cycles in {:.1} s: {} | {}",
        t.elapsed().as_secs_f64(),
        lost.first()
            .map(|l| l.trim())
            .unwrap_or("all heap blocks freed"),
        errors.trim()
    );
    assert!(errors.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
}

/// Run `n` steps at the default step size, all Real outputs as bit patterns.
fn run_bits(path: &std::path::Path, name: &str, n: usize) -> Vec<u64> {
    let mut fmu = Fmu::load(path, name, false).unwrap();
    let h = default_step(&fmu);
    let vrs = real_outputs(&fmu);
    let mut v = vec![0.0; vrs.len()];
    fmu.instance.setup_experiment(None, 0.0, None).unwrap();
    fmu.instance.enter_initialization_mode().unwrap();
    fmu.instance.exit_initialization_mode().unwrap();
    let mut out = Vec::with_capacity(n * vrs.len());
    for k in 0..n {
        fmu.instance.do_step(k as f64 * h, h, true).unwrap();
        fmu.instance.get_real(&vrs, &mut v).unwrap();
        out.extend(v.iter().map(|x| x.to_bits()));
    }
    out
}

/// 8 threads, each with its own instance (and its own extracted copy), give results
/// bit-identical to a single thread.
#[test]
fn eight_threads_agree_bit_for_bit_with_one() {
    for model in &models() {
        let Some(path) = fmu_path(model) else {
            continue;
        };
        let n = 500;
        let single = run_bits(&path, "single", n);
        let results: Vec<Vec<u64>> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..8)
                .map(|k| {
                    let p = path.clone();
                    s.spawn(move || run_bits(&p, &format!("thread{k}"), n))
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (k, r) in results.iter().enumerate() {
            assert!(
                r == &single,
                "{model}: thread {k} differs from the single-thread run"
            );
        }
    }
}

/// OmibUpfc, 24 h of simulated time at 10 ms (8.64 M doSteps), P_m = P_mref, feedback on:
/// delta settles at delta_s and stays there, nothing is NaN, and
/// H_total(0) - H_total(end) = W_diss + W_int (Eq. 15 integrated) to 2e-5 relative
/// at the default tolerance 1e-6 (measured 8e-6; how it shrinks with the tolerance is
/// `omib_energy_balance_converges_with_the_tolerance`).
#[test]
fn omib_24_hours_at_10_ms_no_drift_and_energy_balance() {
    let mut fmu = Fmu::load(&omib_fmu(), "day", false).unwrap();
    let var = |f: &Fmu, n: &str| f.model.variable(n).unwrap().value_reference;
    let names = [
        "delta", "ddelta", "H_total", "W_diss", "W_int", "E_upfc", "delta_s", "P_m", "P_mref",
    ];
    let vrs: Vec<u32> = names.iter().map(|n| var(&fmu, n)).collect();
    let lost = [var(&fmu, "synchronism_lost")];
    let h = 0.01;
    let n: u64 = 8_640_000;
    let stop = n as f64 * h;
    fmu.instance
        .setup_experiment(None, 0.0, Some(stop))
        .unwrap();
    fmu.instance.enter_initialization_mode().unwrap();
    fmu.instance.exit_initialization_mode().unwrap();
    let mut v = vec![0.0; vrs.len()];
    fmu.instance.get_real(&vrs, &mut v).unwrap();
    assert_eq!(v[7], v[8], "P_m starts at P_mref");
    let h0 = v[2];
    let delta_s = v[6];
    let t = Instant::now();
    let (mut max_dev_late, mut at_1h) = (0.0f64, None);
    for k in 0..n {
        let tk = k as f64 * h;
        fmu.instance
            .do_step(tk, h, true)
            .unwrap_or_else(|e| panic!("doStep at t = {tk}: {e:?}"));
        if (k + 1) % 1000 == 0 {
            fmu.instance.get_real(&vrs, &mut v).unwrap();
            assert!(
                v.iter().all(|x| x.is_finite()),
                "non-finite output at t = {}: {v:?}",
                tk + h
            );
            let t_now = (k + 1) as f64 * h;
            if t_now >= 3600.0 {
                max_dev_late = max_dev_late.max((v[0] - delta_s).abs());
                if at_1h.is_none() {
                    at_1h = Some(v.clone());
                }
            }
        }
    }
    let wall = t.elapsed().as_secs_f64();
    fmu.instance.get_real(&vrs, &mut v).unwrap();
    let mut b = [0];
    fmu.instance.get_boolean(&lost, &mut b).unwrap();
    let one_h = at_1h.unwrap();
    let released = h0 - v[2];
    let work = v[3] + v[4];
    let balance = (released - work).abs() / released.abs();
    println!(
        "OmibUpfc 24 h at 10 ms: {n} doSteps in {wall:.1} s ({:.2} us/doStep); |delta - delta_s| <= {max_dev_late:.3e} rad \
         after 1 h, at 24 h {:.3e} rad, ddelta {:.3e} rad/s; drift 1 h -> 24 h: delta {:.3e}, H_total {:.3e}, \
         W_diss {:.3e}, W_int {:.3e}, E_upfc {:.3e}; H_total(0) - H_total(end) = {released:.12} vs W_diss + W_int = \
         {work:.12} (relative {balance:.3e})",
        wall / n as f64 * 1e6,
        (v[0] - delta_s).abs(),
        v[1],
        v[0] - one_h[0],
        v[2] - one_h[2],
        v[3] - one_h[3],
        v[4] - one_h[4],
        v[5] - one_h[5],
    );
    assert_eq!(b[0], 0, "synchronism_lost");
    assert!(
        max_dev_late < 1e-9,
        "delta strays from delta_s: {max_dev_late}"
    );
    assert!(v[1].abs() < 1e-9, "ddelta = {}", v[1]);
    for (i, name) in [
        (0, "delta"),
        (2, "H_total"),
        (3, "W_diss"),
        (4, "W_int"),
        (5, "E_upfc"),
    ] {
        assert!(
            (v[i] - one_h[i]).abs() < 1e-9,
            "{name} drifts from 1 h to 24 h: {} -> {}",
            one_h[i],
            v[i]
        );
    }
    assert!(
        balance < 2e-5,
        "energy balance off by {balance:.3e} (relative)"
    );
}

/// The faulted start's energy balance H_total(0) - H_total(t) = W_diss + W_int over
/// 20 s: its error is the integration's, so it shrinks with the tolerance set by
/// fmi2SetupExperiment (a bookkeeping error would not).
#[test]
fn omib_energy_balance_converges_with_the_tolerance() {
    let balance = |tol: f64| {
        let mut fmu = Fmu::load(&omib_fmu(), "balance", false).unwrap();
        let var = |f: &Fmu, n: &str| f.model.variable(n).unwrap().value_reference;
        let vrs: Vec<u32> = ["H_total", "W_diss", "W_int"]
            .iter()
            .map(|n| var(&fmu, n))
            .collect();
        let h = 0.01;
        fmu.instance
            .setup_experiment(Some(tol), 0.0, Some(20.0))
            .unwrap();
        fmu.instance.enter_initialization_mode().unwrap();
        fmu.instance.exit_initialization_mode().unwrap();
        let mut v = vec![0.0; 3];
        fmu.instance.get_real(&vrs, &mut v).unwrap();
        let h0 = v[0];
        for k in 0..2000 {
            fmu.instance.do_step(k as f64 * h, h, true).unwrap();
        }
        fmu.instance.get_real(&vrs, &mut v).unwrap();
        ((h0 - v[0]) - (v[1] + v[2])).abs() / (h0 - v[0]).abs()
    };
    let (b6, b9) = (balance(1e-6), balance(1e-9));
    println!("energy balance error over 20 s: {b6:.3e} at tolerance 1e-6, {b9:.3e} at 1e-9");
    assert!(b6 < 2e-5, "{b6:e}");
    assert!(b9 < 1e-8, "{b9:e}");
    assert!(b9 < 0.01 * b6, "no convergence: {b6:e} -> {b9:e}");
}

/// WindTurbine with the indirect speed control (PowerFlowController law 1) at constant
/// winds from 0 to 30 m/s (a Gain FMU with k = v holds the wind): 120 s each, no NaN,
/// omega_r >= 0, no error; at (near) zero wind warnings are logged, not errors.
#[test]
fn wind_turbine_with_isc_at_constant_winds() {
    capture_logs();
    let (Some(wt), Some(pfc), Some(gain)) = (
        fmu_path("WindTurbine"),
        fmu_path("PowerFlowController"),
        fmu_path("Gain"),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for (i, v) in [0.0, 0.05, 3.0, 7.0, 12.0, 20.0, 30.0]
        .into_iter()
        .enumerate()
    {
        let wt_name = format!("wt{i}");
        let desc = write_description(
            dir.path(),
            &format!("wind{i}.toml"),
            &format!(
                r#"
[experiment]
stop = 120.0
step = 0.01

[[fmu]]
name = "wind{i}"
path = {gain}
[fmu.parameters]
k = {v:?}

[[fmu]]
name = "pfc{i}"
path = {pfc}
logging = true
[fmu.parameters]
law = 1

[[fmu]]
name = "{wt_name}"
path = {wt}
logging = true

[[connection]]
from = "wind{i}.y"
to = "{wt_name}.v"
gain = 1.0
[[connection]]
from = "wind{i}.y"
to = "pfc{i}.v_meas"
gain = 1.0
[[connection]]
from = "{wt_name}.omega_r"
to = "pfc{i}.omega_r"
[[connection]]
from = "pfc{i}.T_g"
to = "{wt_name}.T_g"

[record]
signals = ["{wt_name}.omega_r", "{wt_name}.P_e", "{wt_name}.T_a", "pfc{i}.T_g", "{wt_name}.v"]
"#,
                gain = lit(&gain),
                pfc = lit(&pfc),
                wt = lit(&wt),
            ),
        );
        let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
        let s = system
            .run(&mut |_| {})
            .unwrap_or_else(|e| panic!("v = {v} m/s: {e}"));
        assert_eq!(s.steps, 12_000);
        let t = &s.table;
        assert!(
            t.data.iter().all(|x| x.is_finite()),
            "v = {v}: a non-finite value"
        );
        let omega = t.column(&format!("{wt_name}.omega_r")).unwrap();
        let min = omega.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(min >= 0.0, "v = {v}: omega_r went down to {min}");
        assert_eq!(t.last(&format!("{wt_name}.v")).unwrap(), v);
        let logs: Vec<_> = [wt_name.clone(), format!("pfc{i}")]
            .iter()
            .flat_map(|n| logged(n))
            .collect();
        let errors: Vec<_> = logs
            .iter()
            .filter(|(l, _)| *l == log::Level::Error)
            .collect();
        assert!(errors.is_empty(), "v = {v}: errors logged: {errors:?}");
        let warnings = logs.iter().filter(|(l, _)| *l == log::Level::Warn).count();
        println!(
            "v = {v:>5} m/s: omega_r {:.4} .. {:.4} rad/s (end {:.4}), P_e(end) = {:.1} W, {warnings} warnings",
            min,
            omega.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            omega.last().unwrap(),
            t.last(&format!("{wt_name}.P_e")).unwrap()
        );
        if v < 0.1 {
            assert!(warnings > 0, "v = {v}: no warning logged");
            assert!(
                logs.iter()
                    .any(|(l, m)| *l == log::Level::Warn && m.contains("wind speed")),
                "v = {v}: no low-wind warning: {logs:?}"
            );
        }
    }
}

/// OmibUpfc past the stability boundary (feedback off, delta_start = 2.5, ddelta_start = 5):
/// synchronism_lost becomes true, a warning says so, nothing is NaN, the run completes.
#[test]
fn omib_beyond_the_stability_boundary_loses_synchronism_cleanly() {
    capture_logs();
    let dir = tempfile::tempdir().unwrap();
    let desc = write_description(
        dir.path(),
        "unstable.toml",
        &format!(
            r#"
[experiment]
stop = 20.0
step = 0.001

[[fmu]]
name = "slip"
path = {}
logging = true
[fmu.parameters]
feedback = false
delta_start = 2.5
ddelta_start = 5.0

[record]
signals = ["slip.delta", "slip.ddelta", "slip.P_e", "slip.H_total", "slip.synchronism_lost"]
"#,
            lit(&omib_fmu())
        ),
    );
    let mut system = System::from_file(&desc).unwrap_or_else(|p| panic!("{p:#?}"));
    let s = system.run(&mut |_| {}).expect("the run completes");
    assert_eq!(s.steps, 20_000);
    let t = &s.table;
    assert!(t.data.iter().all(|x| x.is_finite()));
    assert_eq!(t.row(0)[5], 0.0, "in step at the start");
    assert_eq!(t.last("slip.synchronism_lost"), Some(1.0));
    let d = t.column("slip.delta").unwrap();
    let logs = logged("slip");
    let warnings: Vec<_> = logs
        .iter()
        .filter(|(l, _)| *l == log::Level::Warn)
        .collect();
    assert!(
        warnings
            .iter()
            .any(|(_, m)| m.contains("loss of synchronism")),
        "{logs:?}"
    );
    assert_eq!(warnings.len(), 1, "warned once, not per step: {warnings:?}");
    assert!(
        !logs.iter().any(|(l, _)| *l == log::Level::Error),
        "{logs:?}"
    );
    println!(
        "unstable OMIB: delta {:.3} -> {:.3} rad in 20 s; {}",
        d[0],
        d.last().unwrap(),
        warnings[0].1
    );
}
