//! `cargo xtask sweep [--quick] [--scheduler tcp://host:port] [--study file.toml] [--bench]`:
//! a study's scenario grid on dask.distributed (the `study/` package), through the Rust
//! master installed as the Python package `hsspfc_cosim` (`crates/cosim_py`).

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use crate::platforms::Platforms;
use std::path::Path;
use std::process::Command;

/// The FMUs a sweep couples (`target/fmu/<Id>.fmu`).
const SWEPT_FMUS: [&str; 4] = [
    "TurbulentWind",
    "PowerFlowController",
    "WindTurbine",
    "OmibUpfc",
];

/// Builds `crates/cosim_py` with maturin (release, the shared target folder) and installs
/// it into the venv of `py`; maturin comes from `tests/requirements.txt`.
pub fn install_cosim_py(py: &Path) -> Result<()> {
    step("the Rust master as a Python package (pip install ./crates/cosim_py, maturin)");
    let venv_bin = py.parent().ok_or("the venv's python has no folder")?;
    let path = std::env::join_paths(std::iter::once(venv_bin.to_path_buf()).chain(
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
    ))
    .map_err(|e| e.to_string())?;
    run(Command::new(py)
        .args(["-m", "pip", "install", "-q", "--no-build-isolation"])
        .arg(root().join("crates/cosim_py"))
        .env("PATH", path)
        .current_dir(root()))
}

/// The FMUs a sweep needs, bundled for the host only if one is missing (an existing
/// bundle, of any platforms, is used as it is: `cargo xtask bundle` refreshes it).
fn ensure_fmus() -> Result<()> {
    let dir = root().join("target/fmu");
    if SWEPT_FMUS
        .iter()
        .all(|id| dir.join(format!("{id}.fmu")).exists())
    {
        return Ok(());
    }
    env::ensure_system_packages()?;
    bundle::bundle_all(Platforms::HostOnly).map(|_| ())
}

/// `cargo xtask sweep ...`: venv, FMUs, package, then `python -m study sweep ...`
/// (or `python -m study bench ...` with `--bench`, which also needs the `cosim` binary).
pub fn sweep(args: &[String]) -> Result<()> {
    let py = env::ensure_venv()?;
    ensure_fmus()?;
    install_cosim_py(&py)?;
    let bench = args.iter().any(|a| a == "--bench");
    let rest: Vec<&String> = args.iter().filter(|a| *a != "--bench").collect();
    if bench {
        step("the cosim binary (cargo build --release -p cosim)");
        run(Command::new(env::cargo())
            .args(["build", "--release", "-p", "cosim"])
            .current_dir(root()))?;
    }
    let task = if bench { "bench" } else { "sweep" };
    step(&format!("python -m study {task}"));
    run(Command::new(&py)
        .args(["-m", "study", task])
        .args(rest)
        .env("PYTHONPATH", root())
        .current_dir(root()))
}
