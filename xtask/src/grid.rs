//! `cargo xtask grid [--quick]`: the grid studies (study/grid: the wind plant coupled
//! with ANDES's Kundur two-area and IEEE 39-bus systems step by step, storage at the wind
//! bus), written to `results/grid/` (summary.md, figures with their CSV files).

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use crate::platforms::Platforms;
use crate::sweep::install_cosim_py;
use std::process::Command;

/// The FMUs the wind plant and its storage need; GridConverter joins them when the build has it.
const PLANT_FMUS: [&str; 4] = [
    "TurbulentWind",
    "PowerFlowController",
    "WindTurbine",
    "Storage",
];

pub fn grid(args: &[String]) -> Result<()> {
    for a in args {
        if a != "--quick" && a != "--storage-only" {
            return Err(format!(
                "grid: unknown option {a:?} (usage: cargo xtask grid [--quick] [--storage-only])"
            ));
        }
    }
    // --storage-only: the storage sizing alone, its section of results/grid/summary.md replaced.
    let args: Vec<String> = args
        .iter()
        .map(|a| {
            if a == "--storage-only" {
                "--part=storage".to_string()
            } else {
                a.clone()
            }
        })
        .collect();
    let started = std::time::Instant::now();
    let py = env::ensure_venv()?;
    let dir = root().join("target/fmu");
    if !PLANT_FMUS
        .iter()
        .all(|id| dir.join(format!("{id}.fmu")).exists())
    {
        env::ensure_system_packages()?;
        bundle::bundle_all(Platforms::HostOnly)?;
    }
    install_cosim_py(&py)?;
    let out = root().join("results/grid");
    step("the grid studies (python -m study.grid.report results/grid)");
    run(Command::new(&py)
        .args(["-m", "study.grid.report"])
        .arg(&out)
        .args(&args)
        .current_dir(root()))?;
    println!(
        "\nxtask: grid studies in {} ({:.0} s)",
        out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
