//! `cargo xtask <task>`: the project's commands.
//!
//! - `bundle`: release-build every FMU crate for linux64, win64 and darwin64 and write
//!   `target/fmu/<Id>.fmu` (`--host-only`: linux64 from the host build only)
//! - `test`:   install what the tests need, bundle, run the Rust and Python tests
//! - `paper`:  install, bundle (host only; `--all-platforms`: all three), run the paper's
//!   study, write `results/`
//! - `dist`:   bundle, then `dist/`: the FMUs, the SSP, the master's wheel, the
//!   `hsspfc-fmus` wheel, checksums, licenses, README (`--host-only` as for bundle)
//! - `grid`:   the grid studies (the wind plant in ANDES grids), write `results/grid/`
//! - `fuzz`:   the libFuzzer targets of `fuzz/` (cargo-fuzz), `[seconds]` each

#![forbid(unsafe_code)]

mod bundle;
mod dist;
mod doc_figures;
mod env;
mod grid;
mod paper;
mod platforms;
mod svg;
mod sweep;
mod table;

use std::path::PathBuf;
use std::process::ExitCode;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

pub type Result<T> = std::result::Result<T, String>;

fn usage() -> &'static str {
    "usage: cargo xtask <bundle | test | paper | dist | grid | bench | fuzz [seconds]>\n\
     \n  bundle   release-build the FMUs (linux64, win64, darwin64) and write target/fmu/<Id>.fmu\
     \n           --host-only: linux64 from the host build only (quick, for development)\
     \n  test     install test dependencies, bundle, run Rust and Python tests\
     \n  paper    install, bundle for this host, run the paper's study and write results/\
     \n           --all-platforms: bundle linux64, win64 and darwin64 first, as bundle does\
     \n  dist     bundle, then dist/: the FMUs, the SSP, the wheels (master, hsspfc-fmus),\
     \n           SHA256SUMS, licenses, README; --host-only as for bundle\
     \n  grid     the grid studies (ANDES, storage) into results/grid/ (--quick: short runs; --storage-only: the storage sizing alone)\
     \n  bench    bundle, then the Rust master's benchmark and the SciPy run side by side\
     \n  fuzz     run each fuzz target of fuzz/ for [seconds] (default 20); fails on a crash"
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("bundle") => platforms::Platforms::from_args(&args[1..]).and_then(|p| {
            env::ensure_system_packages()?;
            bundle::bundle_all(p).map(|_| ())
        }),
        Some("test") => test(&args[1..]),
        Some("paper") => paper::paper(&args[1..]),
        Some("dist") => dist::dist(&args[1..]),
        Some("sweep") => sweep::sweep(&args[1..]),
        Some("grid") => grid::grid(&args[1..]),
        Some("bench") => bench(),
        Some("fuzz") => match args.get(1).map(|s| s.parse::<u64>()) {
            None => fuzz(20),
            Some(Ok(s)) => fuzz(s),
            Some(Err(_)) => Err(format!("fuzz: {:?} is not a number of seconds", args[1])),
        },
        Some("-h") | Some("--help") | None => {
            println!("{}", usage());
            return ExitCode::SUCCESS;
        }
        Some(other) => Err(format!("unknown task {other:?}\n{}", usage())),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn test(extra: &[String]) -> Result<()> {
    env::ensure_system_packages()?;
    let py = env::ensure_venv()?;
    bundle::bundle_all(platforms::Platforms::All)?;
    platforms::windows_master()?;
    sweep::install_cosim_py(&py)?;
    env::step("Rust tests (cargo test --workspace --release)");
    env::run(
        std::process::Command::new(env::cargo())
            .args(["test", "--workspace", "--release"])
            .current_dir(root()),
    )?;
    env::step("Python tests (pytest tests/)");
    let mut cmd = std::process::Command::new(&py);
    cmd.args(["-m", "pytest", "tests", "-q", "-rs"])
        .args(extra)
        .current_dir(root());
    env::run(&mut cmd)?;
    fuzz(15)?;
    println!("xtask: all tests passed");
    Ok(())
}

fn bench() -> Result<()> {
    env::ensure_system_packages()?;
    let py = env::ensure_venv()?;
    bundle::bundle_all(platforms::Platforms::All)?;
    env::step("Rust master benchmark (cargo bench -p cosim)");
    env::run(
        std::process::Command::new(env::cargo())
            .args(["bench", "-p", "cosim", "--bench", "fmus"])
            .current_dir(root()),
    )?;
    env::step("SciPy solve_ivp of the same OMIB + UPFC run, side by side");
    env::run(std::process::Command::new(&py).arg(root().join("examples/bench_scipy.py")))
}

/// The cargo-fuzz (libFuzzer) targets, run by [`fuzz`]: the `[[bin]]`s of
/// `fuzz/Cargo.toml` under `fuzz_targets/` (the seeds generator is not one).
fn fuzz_targets(dir: &std::path::Path) -> Result<Vec<String>> {
    let path = dir.join("Cargo.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let manifest: toml::Table = text
        .parse()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let bins = manifest
        .get("bin")
        .and_then(|b| b.as_array())
        .ok_or_else(|| format!("{}: no [[bin]] targets", path.display()))?;
    Ok(bins
        .iter()
        .filter(|b| {
            b.get("path")
                .and_then(|p| p.as_str())
                .is_some_and(|p| p.starts_with("fuzz_targets/"))
        })
        .filter_map(|b| b.get("name").and_then(|n| n.as_str()).map(str::to_owned))
        .collect())
}

/// Installs cargo-fuzz if missing, builds the targets (nightly flags on the
/// stable toolchain through RUSTC_BOOTSTRAP), writes the seed corpora and runs
/// every target for `seconds`. Fails if one crashed: its input is kept in
/// `fuzz/artifacts/<target>/` (rerun: `cargo fuzz run <target> <file>`).
fn fuzz(seconds: u64) -> Result<()> {
    use std::process::{Command, Stdio};
    let dir = root().join("fuzz");
    let installed = Command::new(env::cargo())
        .args(["fuzz", "--version"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !installed {
        env::step("install cargo-fuzz (cargo install cargo-fuzz --locked)");
        env::run(Command::new(env::cargo()).args(["install", "cargo-fuzz", "--locked"]))?;
    }
    env::step("build the fuzz targets (cargo fuzz build) and write the seed corpora");
    env::run(
        Command::new(env::cargo())
            .args(["fuzz", "build"])
            .env("RUSTC_BOOTSTRAP", "1")
            .current_dir(&dir),
    )?;
    // cargo fuzz builds for the host triple: fuzz/target/<triple>/release/seeds.
    let seeds = std::fs::read_dir(dir.join("target"))
        .map_err(|e| format!("fuzz/target: {e}"))?
        .flatten()
        .map(|e| e.path().join("release/seeds"))
        .find(|p| p.exists())
        .ok_or("the seeds generator was not built")?;
    env::run(Command::new(seeds).arg(dir.join("corpus")))?;
    let targets = fuzz_targets(&dir)?;
    let mut crashed = Vec::new();
    for t in &targets {
        env::step(&format!("fuzz {t} for {seconds} s"));
        // New inputs go to corpus/<t>; regressions/<t> holds the reproducers
        // of past findings, run first.
        // A target without generated seeds starts from an empty corpus.
        let corpus = dir.join("corpus").join(t);
        std::fs::create_dir_all(&corpus).map_err(|e| format!("{}: {e}", corpus.display()))?;
        let mut cmd = Command::new(env::cargo());
        cmd.args(["fuzz", "run", t]).arg(&corpus);
        let regressions = dir.join("regressions").join(t);
        if regressions.is_dir() {
            cmd.arg(regressions);
        }
        let r = env::run(
            cmd.arg("--")
                .arg(format!("-max_total_time={seconds}"))
                // An input that runs this long is a finding too (a hang).
                .arg("-timeout=60")
                .env("RUSTC_BOOTSTRAP", "1")
                .current_dir(&dir),
        );
        if r.is_err() {
            crashed.push(t);
        }
    }
    if crashed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "fuzz targets {crashed:?} crashed: reproducers in fuzz/artifacts/<target>/"
        ))
    }
}

#[cfg(test)]
mod fuzz_target_tests {
    #[test]
    fn the_fuzz_targets_are_the_bins_under_fuzz_targets_and_each_has_its_source() {
        let dir = crate::root().join("fuzz");
        let targets = super::fuzz_targets(&dir).unwrap();
        assert!(targets.len() >= 6, "{targets:?}");
        assert!(!targets.iter().any(|t| t == "seeds"), "{targets:?}");
        for t in &targets {
            let src = dir.join("fuzz_targets").join(format!("{t}.rs"));
            assert!(src.exists(), "{}", src.display());
        }
    }
}
