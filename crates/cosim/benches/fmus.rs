//! Benchmark of the FMUs in the Rust master, measured in one run:
//! - the per-doStep cost of each FMU alone (600 s at 10 ms, start values) against the
//!   trivial Gain FMU built on the same export layer (the layer's own overhead): every FMU
//!   with a `modelDescription/<Id>.xml`,
//! - the coupled 600 s scenario TurbulentWind -> PowerFlowController <-> WindTurbine
//!   -> OmibUpfc of `examples/wind_turbine_grid.toml` (written from `study/coupling.py`),
//!   with the UPFC on feedback only, so that the machine angle follows the wind, as
//!   doSteps per second and a real-time factor.
//!
//! Each figure is the best of several repetitions. Results go to stdout and to
//! `target/bench/rust.json`, which `examples/bench_scipy.py` reads to put the SciPy
//! run of the same OMIB + UPFC equations side by side.
//!
//! With `BENCH_BASELINE=<folder of .fmu files>` (for example a copy of
//! `target/fmu` from an earlier build), each FMU alone and the coupled scenario
//! are also run from that folder, interleaved with the current ones run by run,
//! and the bench prints the ratio current / baseline of the best times.
//!
//! With `REFERENCE_FEEDTHROUGH=<Feedthrough.fmu>` (the Modelica Reference FMU,
//! built as FMI 2.0 from its source), the bench compares the export layer with
//! it: two Gains chained (y -> u) against two Feedthroughs chained
//! (Float64_continuous_output -> Float64_continuous_input), each step a get,
//! a set and two doSteps in this master, interleaved run by run.

use cosim::{Plan, Problem, System, Value};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// The coupled system's description (FMU paths relative to it: `../target/fmu/<Id>.fmu`).
const COUPLED: &str = "examples/wind_turbine_grid.toml";

/// The signals the coupled runs record: `examples/bench_scipy.py` reads `wt.P_e_pu`.
const RECORDED: [&str; 5] = [
    "wind.v",
    "wt.omega_r",
    "wt.P_e_pu",
    "grid.delta",
    "grid.P_upfc",
];

fn fmu(id: &str) -> String {
    fmu_in(&root().join("target/fmu"), id)
}

fn fmu_in(dir: &Path, id: &str) -> String {
    let p = dir.join(format!("{id}.fmu"));
    if !p.exists() {
        eprintln!("{} is missing: run `cargo xtask bundle` first", p.display());
        std::process::exit(2);
    }
    p.display().to_string()
}

/// The model identifiers of `modelDescription/<Id>.xml`, Gain (the zero) first.
fn models() -> Vec<String> {
    let mut ids: Vec<String> = std::fs::read_dir(root().join("modelDescription"))
        .expect("modelDescription/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_owned))
        .collect();
    ids.sort_by_key(|id| (id != "Gain", id.clone()));
    assert_eq!(
        ids.first().map(String::as_str),
        Some("Gain"),
        "modelDescription/Gain.xml is missing"
    );
    ids
}

fn or_exit<T>(r: Result<T, Vec<Problem>>) -> T {
    r.unwrap_or_else(|p| {
        for x in &p {
            eprintln!("{x}");
        }
        eprintln!("(the FMUs are built by `cargo xtask bundle`)");
        std::process::exit(2)
    })
}

fn system(text: &str) -> System {
    let plan = or_exit(Plan::from_str(text, &root().join("bench.toml")));
    or_exit(System::from_plan(plan))
}

/// Best wall time (initialization and stepping) over `reps` runs, and the doSteps of one run.
fn best(sys: &mut System, reps: usize) -> (Duration, u64) {
    let mut best = Duration::MAX;
    let mut steps = 0;
    for _ in 0..reps {
        let s = sys.run(&mut |_| {}).expect("run");
        best = best.min(s.wall_time);
        steps = s.do_steps;
    }
    (best, steps)
}

const STOP: f64 = 600.0;
const STEP: f64 = 0.01;

fn single(id: &str) -> String {
    single_from(&fmu(id))
}

fn single_from(path: &str) -> String {
    format!(
        "[experiment]\nstop = {STOP:?}\nstep = {STEP:?}\n[[fmu]]\nname = \"m\"\npath = {path:?}\n"
    )
}

/// Best wall times of `a` and `b` over `reps` runs each, run alternately.
fn interleaved(a: &mut System, b: &mut System, reps: usize) -> (Duration, Duration) {
    let (mut best_a, mut best_b) = (Duration::MAX, Duration::MAX);
    for _ in 0..reps {
        best_a = best_a.min(a.run(&mut |_| {}).expect("run").wall_time);
        best_b = best_b.min(b.run(&mut |_| {}).expect("run").wall_time);
    }
    (best_a, best_b)
}

/// The ratios current / baseline, per FMU alone and for the coupled scenario.
fn compare_with(baseline: &Path, reps: usize) {
    println!(
        "current / baseline ({}), best of {reps} interleaved runs each:",
        baseline.display()
    );
    for id in models() {
        let old = baseline.join(format!("{id}.fmu"));
        if !old.exists() {
            println!("  {id:<20} (not in the baseline)");
            continue;
        }
        let mut now = system(&single(&id));
        let mut before = system(&single_from(&fmu_in(baseline, &id)));
        let (a, b) = interleaved(&mut now, &mut before, reps);
        println!(
            "  {id:<20} {:>6.3}   ({:.1} ms vs {:.1} ms)",
            a.as_secs_f64() / b.as_secs_f64(),
            a.as_secs_f64() * 1e3,
            b.as_secs_f64() * 1e3
        );
    }
    let mut now = coupled(STEP);
    let mut before = coupled_from(STEP, Some(baseline));
    let (a, b) = interleaved(&mut now, &mut before, reps);
    println!(
        "  {:<20} {:>6.3}   ({:.1} ms vs {:.1} ms)",
        "coupled 600 s",
        a.as_secs_f64() / b.as_secs_f64(),
        a.as_secs_f64() * 1e3,
        b.as_secs_f64() * 1e3
    );
}

/// The coupled system of [`COUPLED`] with the UPFC on feedback only, at a communication
/// step of `step`, recording [`RECORDED`].
fn coupled(step: f64) -> System {
    coupled_from(step, None)
}

/// [`coupled`], with the FMUs taken from `fmus` when given.
fn coupled_from(step: f64, fmus: Option<&Path>) -> System {
    let path = root().join(COUPLED);
    let plan = or_exit(Plan::from_file(&path));
    let mut plan = or_exit(plan.with_overrides(
        &[("grid.feedforward".to_owned(), Value::Boolean(false))],
        Some(STOP),
    ));
    plan.experiment.step = step;
    let record: Vec<_> = RECORDED
        .iter()
        .map(|name| {
            *plan
                .record
                .iter()
                .find(|r| plan.qualified(**r) == *name)
                .unwrap_or_else(|| panic!("{} does not record {name}", path.display()))
        })
        .collect();
    plan.record = record;
    if let Some(dir) = fmus {
        for spec in &mut plan.fmus {
            let file = spec.path.file_name().expect("an .fmu file").to_owned();
            spec.path = dir.join(file);
        }
    }
    or_exit(System::from_plan(plan))
}

/// Two instances of one FMU, the first's `out` into the second's `inp`.
fn chain(path: &str, out: &str, inp: &str) -> String {
    format!(
        "[experiment]\nstop = {STOP:?}\nstep = {STEP:?}\n\
         [[fmu]]\nname = \"a\"\npath = {path:?}\n\
         [[fmu]]\nname = \"b\"\npath = {path:?}\n\
         [[connection]]\nfrom = \"a.{out}\"\nto = \"b.{inp}\"\n"
    )
}

/// The ratio of the export layer's Gain to the C Reference FMU Feedthrough.
fn compare_with_feedthrough(feedthrough: &Path, reps: usize) {
    let mut gain = system(&chain(&fmu("Gain"), "y", "u"));
    let ft = feedthrough.display().to_string();
    let mut reference = system(&chain(
        &ft,
        "Float64_continuous_output",
        "Float64_continuous_input",
    ));
    let (a, b) = interleaved(&mut gain, &mut reference, reps);
    let steps = 2.0 * STOP / STEP;
    println!(
        "Gain / Reference FMU Feedthrough (two chained, get + set + 2 doSteps per step, best of {reps} interleaved): \
         {:.3}   ({:.0} ns vs {:.0} ns per doStep)",
        a.as_secs_f64() / b.as_secs_f64(),
        a.as_secs_f64() * 1e9 / steps,
        b.as_secs_f64() * 1e9 / steps
    );
}

fn main() {
    let reps = 5;
    if let Some(ft) = std::env::var_os("REFERENCE_FEEDTHROUGH") {
        compare_with_feedthrough(Path::new(&ft), 4 * reps);
        if std::env::var_os("BENCH_BASELINE").is_none() {
            return;
        }
    }
    if let Some(dir) = std::env::var_os("BENCH_BASELINE") {
        compare_with(Path::new(&dir), 2 * reps);
        return;
    }
    let mut per_step = Vec::new();
    println!("per-doStep cost, each FMU alone, {STOP} s at {STEP} s steps, best of {reps}:");
    for id in models() {
        let mut sys = system(&single(&id));
        let (wall, n) = best(&mut sys, reps);
        let ns = wall.as_secs_f64() * 1e9 / n as f64;
        per_step.push((id, ns, wall.as_secs_f64()));
    }
    let gain_ns = per_step[0].1;
    for (id, ns, _) in &per_step {
        println!(
            "  {id:<20} {ns:>9.0} ns/doStep   {:>6.1} x Gain",
            ns / gain_ns
        );
    }
    let mut sys = coupled(STEP);
    let (wall, n) = best(&mut sys, reps);
    // The turbine's power as the OMIB saw it: the SciPy comparison integrates the same
    // OMIB + UPFC equations driven by this record.
    let table = sys.run(&mut |_| {}).expect("run").table;
    let mut csv = Vec::new();
    table.write_csv(&mut csv).unwrap();
    std::fs::create_dir_all(root().join("target/bench")).unwrap();
    std::fs::write(root().join("target/bench/coupled.csv"), csv).unwrap();
    let w = wall.as_secs_f64();
    println!(
        "coupled scenario (wind -> controller <-> turbine -> OMIB+UPFC), {STOP} s at {STEP} s: \
         {:.1} ms wall, {n} doSteps, {:.0} doSteps/s, real-time factor {:.0}",
        w * 1e3,
        n as f64 / w,
        STOP / w
    );
    // The same scenario at a 20 ms communication step: how the cost scales with the step
    // (at 20 ms the OMIB's eigenvalue bound times the step exceeds the explicit pair's limit).
    let mut sys20 = coupled(2.0 * STEP);
    let (wall20, n20) = best(&mut sys20, reps);
    let w20 = wall20.as_secs_f64();
    println!(
        "coupled scenario at {} s: {:.1} ms wall, {n20} doSteps, real-time factor {:.0}",
        2.0 * STEP,
        w20 * 1e3,
        STOP / w20
    );
    let omib_wall = per_step.iter().find(|p| p.0 == "OmibUpfc").unwrap().2;
    let json = format!(
        "{{\n  \"stop\": {STOP}, \"step\": {STEP},\n  \"per_dostep_ns\": {{{}}},\n  \"coupled_wall_s\": {w}, \"coupled_dosteps\": {n}, \"coupled_20ms_wall_s\": {w20},\n  \"omib_alone_wall_s\": {omib_wall}\n}}\n",
        per_step.iter().map(|(id, ns, _)| format!("\"{id}\": {ns}")).collect::<Vec<_>>().join(", ")
    );
    let out = root().join("target/bench");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("rust.json"), json).unwrap();
    println!("wrote {}", out.join("rust.json").display());
}
