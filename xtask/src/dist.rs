//! `cargo xtask dist`: everything a user needs without a Rust toolchain, in `dist/`.
//!
//! The FMUs (bundled for linux64, win64 and darwin64, or `--host-only`), the coupled system
//! as SSP, the master's wheel (`crates/cosim_py`, built by maturin: abi3, one wheel for
//! every CPython >= 3.9 on this platform), the `hsspfc-fmus` wheel with the FMUs as package
//! data, `SHA256SUMS`, the licenses and a README: `packaging/make_dist.py` assembles the
//! folder beside `dist/` and swaps it in, so `dist/` holds a whole distribution or the
//! previous one.

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use crate::platforms::Platforms;
use std::process::Command;

pub fn dist(args: &[String]) -> Result<()> {
    let platforms = Platforms::from_args(args)?;
    env::ensure_system_packages()?;
    let py = env::ensure_venv()?;
    bundle::bundle_all(platforms)?;
    let work = root().join("target/dist-work");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(work.join("wheels")).map_err(|e| format!("{}: {e}", work.display()))?;
    step("the coupled system as SSP (examples/ssp/make_ssp.py)");
    let ssp = work.join("coupled.ssp");
    run(Command::new(&py)
        .arg(root().join("examples/ssp/make_ssp.py"))
        .arg(&ssp))?;
    step("the master's wheel (maturin build --release, crates/cosim_py)");
    let venv_bin = py.parent().ok_or("the venv's python has no folder")?;
    run(Command::new(venv_bin.join("maturin"))
        .args(["build", "--release", "--quiet", "-m"])
        .arg(root().join("crates/cosim_py/Cargo.toml"))
        .arg("-o")
        .arg(work.join("wheels"))
        .arg("--interpreter")
        .arg(&py)
        .current_dir(root()))?;
    let mut wheels: Vec<_> = std::fs::read_dir(work.join("wheels"))
        .map_err(|e| e.to_string())?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "whl"))
        .collect();
    wheels.sort();
    if wheels.is_empty() {
        return Err("maturin wrote no wheel".into());
    }
    step("dist/: FMUs, SSP, wheels, SHA256SUMS, licenses, README (packaging/make_dist.py)");
    let mut cmd = Command::new(&py);
    cmd.arg(root().join("packaging/make_dist.py"))
        .arg(root().join("dist"))
        .arg("--fmu-dir")
        .arg(root().join("target/fmu"))
        .arg("--ssp")
        .arg(&ssp);
    for w in &wheels {
        cmd.arg("--wheel").arg(w);
    }
    run(&mut cmd)
}
