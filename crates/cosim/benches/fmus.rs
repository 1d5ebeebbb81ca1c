//! Benchmark of the FMUs in the Rust master, measured in one run:
//! - the per-doStep cost of each FMU alone (600 s at 10 ms, start values) against the
//!   trivial Gain FMU built on the same export layer (the layer's own overhead),
//! - the coupled 600 s scenario TurbulentWind -> PowerFlowController <-> WindTurbine
//!   -> OmibUpfc (feedback only, so that the machine angle follows the wind), as doSteps
//!   per second and a real-time factor.
//!
//! Each figure is the best of several repetitions. Results go to stdout and to
//! `target/bench/rust.json`, which `examples/bench_scipy.py` reads to put the SciPy
//! run of the same OMIB + UPFC equations side by side.

use cosim::{Plan, System};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn fmu(id: &str) -> String {
    let p = root().join("target/fmu").join(format!("{id}.fmu"));
    if !p.exists() {
        eprintln!("{} is missing: run `cargo xtask bundle` first", p.display());
        std::process::exit(2);
    }
    p.display().to_string()
}

fn system(text: &str) -> System {
    let plan = Plan::from_str(text, &root().join("bench.toml")).unwrap_or_else(|p| {
        for x in &p {
            eprintln!("{x}");
        }
        std::process::exit(2)
    });
    System::from_plan(plan).unwrap_or_else(|p| {
        for x in &p {
            eprintln!("{x}");
        }
        std::process::exit(2)
    })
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
    format!(
        "[experiment]\nstop = {STOP:?}\nstep = {STEP:?}\n[[fmu]]\nname = \"m\"\npath = {:?}\n",
        fmu(id)
    )
}

fn coupled(step: f64) -> String {
    let p_base = (0.5 * 1.225 * std::f64::consts::PI * 21.65f64.powi(2) * 0.480011903 * 343.0
        - 400.0 * (7.7f64 * 7.0 / 21.65).powi(2))
        / 1.1;
    format!(
        r#"[experiment]
stop = {STOP:?}
step = {step:?}
[[fmu]]
name = "wind"
path = {wind:?}
[[fmu]]
name = "pfc"
path = {pfc:?}
[[fmu]]
name = "wt"
path = {wt:?}
[fmu.parameters]
P_base = {p_base:?}
omega_r_start = 2.4896
[[fmu]]
name = "omib"
path = {omib:?}
[fmu.parameters]
feedforward = false
[[connection]]
from = "wind.v"
to = "pfc.v_meas"
[[connection]]
from = "wt.omega_r"
to = "pfc.omega_r"
[[connection]]
from = "wind.v"
to = "wt.v"
[[connection]]
from = "pfc.T_g"
to = "wt.T_g"
[[connection]]
from = "wt.P_e_pu"
to = "omib.P_m"
[record]
signals = ["wind.v", "wt.omega_r", "wt.P_e_pu", "omib.delta", "omib.P_upfc"]
"#,
        wind = fmu("TurbulentWind"),
        pfc = fmu("PowerFlowController"),
        wt = fmu("WindTurbine"),
        omib = fmu("OmibUpfc"),
    )
}

fn main() {
    let reps = 5;
    let models = [
        "Gain",
        "TurbulentWind",
        "WindTurbine",
        "PowerFlowController",
        "OmibUpfc",
    ];
    let mut per_step = Vec::new();
    println!("per-doStep cost, each FMU alone, {STOP} s at {STEP} s steps, best of {reps}:");
    for id in models {
        let mut sys = system(&single(id));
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
    let mut sys = system(&coupled(STEP));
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
    let mut sys20 = system(&coupled(2.0 * STEP));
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
