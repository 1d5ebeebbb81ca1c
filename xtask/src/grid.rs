//! `cargo xtask grid [--quick]`: the grid studies (study/grid: the wind plant coupled
//! with ANDES's Kundur two-area and IEEE 39-bus systems step by step, storage at the wind
//! bus), written to `results/grid/` (summary.md, figures with their CSV files).

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use crate::platforms::Platforms;
use crate::sweep::install_cosim_py;
use std::process::Command;

/// The FMUs the wind plant needs; GridConverter joins them when the build has it.
const PLANT_FMUS: [&str; 3] = ["TurbulentWind", "PowerFlowController", "WindTurbine"];

pub fn grid(args: &[String]) -> Result<()> {
    for a in args {
        if a != "--quick" {
            return Err(format!(
                "grid: unknown option {a:?} (usage: cargo xtask grid [--quick])"
            ));
        }
    }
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
        .args(args)
        .current_dir(root()))?;
    println!(
        "\nxtask: grid studies in {} ({:.0} s)",
        out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
