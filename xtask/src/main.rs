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
mod check;
mod dist;
mod doc_figures;
mod env;
mod grid;
mod paper;
mod platforms;
mod svg;
mod sweep;
mod table;

use std::process::ExitCode;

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
        Some("test") => check::test(&args[1..]),
        Some("paper") => paper::paper(&args[1..]),
        Some("dist") => dist::dist(&args[1..]),
        Some("sweep") => sweep::sweep(&args[1..]),
        Some("grid") => grid::grid(&args[1..]),
        Some("bench") => check::bench(),
        Some("fuzz") => match args.get(1).map(|s| s.parse::<u64>()) {
            None => check::fuzz(20),
            Some(Ok(s)) => check::fuzz(s),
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
