//! `cargo xtask paper`: the paper's study through the FMUs, written to `results/`.

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use std::process::Command;

/// Bundles, then runs `examples/paper_study.py`, which drives the Rust master through
/// every co-simulation of the study and writes `results/`.
/// The study needs the host's FMUs only: `args` `--all-platforms` (or `--all`) bundles
/// linux64, win64 and darwin64 as `cargo xtask bundle` does.
pub fn paper(args: &[String]) -> Result<()> {
    let started = std::time::Instant::now();
    let platforms = match args {
        [] => crate::platforms::Platforms::HostOnly,
        [a] if a == "--all-platforms" || a == "--all" => crate::platforms::Platforms::All,
        _ => {
            return Err(format!(
                "paper: unknown arguments {args:?} (only --all-platforms)"
            ))
        }
    };
    step("system packages and the Python environment (.venv)");
    env::ensure_system_packages()?;
    // The study's packages only (a subset of tests/requirements.txt, with the same pins).
    let py = env::ensure_venv_requirements(&root().join("study/requirements-paper.txt"))?;
    bundle::bundle_all(platforms)?;
    let build_done = started.elapsed();
    let results = root().join("results");
    step("the paper's study (examples/paper_study.py driving target/release/cosim)");
    run(Command::new(&py)
        .arg(root().join("examples/paper_study.py"))
        .arg(&results))?;
    step("the coupled system as SSP (examples/ssp/make_ssp.py -> results/coupled.ssp)");
    run(Command::new(&py)
        .arg(root().join("examples/ssp/make_ssp.py"))
        .arg(results.join("coupled.ssp")))?;
    println!(
        "\nxtask: results in {} (build and bundle {:.0} s, study {:.1} s)",
        results.display(),
        build_done.as_secs_f64(),
        (started.elapsed() - build_done).as_secs_f64()
    );
    Ok(())
}
