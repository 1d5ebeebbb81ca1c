//! `cargo xtask dist`: everything a user needs without a Rust toolchain, in `dist/`.
//!
//! The FMUs (bundled for linux64, win64 and darwin64, or `--host-only`), the coupled system
//! as SSP, the master's wheels (`crates/cosim_py`, built by maturin: abi3, one wheel per
//! platform for every CPython >= 3.9 of it; for this host, and unless `--host-only` also
//! cross-built for Windows x86_64 and macOS universal2), the `hsspfc-fmus` wheel with the
//! FMUs as package data, `SHA256SUMS`, the licenses and a README: `packaging/make_dist.py`
//! assembles the folder beside `dist/` and swaps it in, so `dist/` holds a whole
//! distribution or the previous one.
//!
//! | wheel | built with | links |
//! |---|---|---|
//! | `cp39-abi3-manylinux_*_x86_64` or `linux_x86_64` | `maturin build` (the host) | no libpython |
//! | `cp39-abi3-win_amd64` | `maturin build --target x86_64-pc-windows-gnu`, MinGW-w64 linker | `python3.dll` (PyO3 declares its imports with `raw-dylib`: no import library needed) |
//! | `cp39-abi3-macosx_*_universal2` | `maturin build --target universal2-apple-darwin --zig` | no libpython (`-undefined dynamic_lookup`) |
//!
//! The Windows and macOS wheels are checked structurally (`tests/test_wheels.py`): no
//! Windows or macOS Python runs here.

use crate::bundle;
use crate::env::{self, run, step};
use crate::env::{root, Result};
use crate::platforms::{self, Platforms};
use std::process::Command;

pub fn dist(args: &[String]) -> Result<()> {
    let wanted = Platforms::from_args(args)?;
    env::ensure_system_packages()?;
    let py = env::ensure_venv()?;
    bundle::bundle_all(wanted)?;
    let work = root().join("target/dist-work");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(work.join("wheels")).map_err(|e| format!("{}: {e}", work.display()))?;
    step("the coupled system as SSP (examples/ssp/make_ssp.py)");
    let ssp = work.join("coupled.ssp");
    run(Command::new(&py)
        .arg(root().join("examples/ssp/make_ssp.py"))
        .arg(&ssp))?;
    step("the master's wheel for this host (maturin build --release, crates/cosim_py)");
    let venv_bin = py.parent().ok_or("the venv's python has no folder")?;
    let maturin = || {
        let mut cmd = Command::new(venv_bin.join("maturin"));
        cmd.args(["build", "--release", "--quiet", "-m"])
            .arg(root().join("crates/cosim_py/Cargo.toml"))
            .arg("-o")
            .arg(work.join("wheels"))
            .current_dir(root());
        cmd
    };
    run(maturin().arg("--interpreter").arg(&py))?;
    if wanted == Platforms::All {
        platforms::ensure_cross_tools()?;
        step("the master's wheel for Windows x86_64 (maturin build --target x86_64-pc-windows-gnu, MinGW-w64 linker)");
        // abi3 needs no Windows interpreter: PyO3 names python3.dll in its `raw-dylib`
        // imports. The flags are the win64 FMUs' build's, so the two share their dependencies.
        run(maturin()
            .args(["--target", platforms::WINDOWS_TARGET])
            .env(
                "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER",
                platforms::MINGW_GCC,
            )
            .env("RUSTFLAGS", platforms::remap_path_flags()))?;
        step("the master's wheel for macOS universal2 (maturin build --target universal2-apple-darwin --zig)");
        run(maturin()
            .args(["--target", "universal2-apple-darwin", "--zig"])
            .env("PATH", platforms::venv_path())
            .env("RUSTFLAGS", platforms::remap_path_flags()))?;
    }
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
