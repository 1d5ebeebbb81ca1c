//! `cosim`: run, check or inspect FMI 2.0 Co-Simulation setups (see the library docs).

use std::{io::Write, path::PathBuf, process::ExitCode};

use clap::{Parser, Subcommand};
use cosim::{ModelDescription, Plan, System};

#[derive(Parser)]
#[command(
    name = "cosim",
    version,
    about = "Fixed-step FMI 2.0 Co-Simulation master",
    after_help = "Log level: COSIM_LOG=error|warn|info|debug|trace (default info)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a description file, load its FMUs and run it.
    Run {
        description: PathBuf,
        /// No progress line and no summary.
        #[arg(long)]
        quiet: bool,
        /// Print how the FMUs are stepped and where loops are broken, then run.
        #[arg(long)]
        explain: bool,
        /// Report the wall time each FMU takes in the step loop (adds two clock
        /// reads per doStep).
        #[arg(long)]
        timing: bool,
    },
    /// Validate a description file only (nothing is loaded or run).
    Check {
        description: PathBuf,
        /// Print how the FMUs would be stepped and where loops are broken.
        #[arg(long)]
        explain: bool,
    },
    /// List an FMU's variables.
    Info { fmu: PathBuf },
}

struct StderrLogger {
    level: log::LevelFilter,
}

impl log::Log for StderrLogger {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= self.level
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            let mut e = std::io::stderr().lock();
            let _ = writeln!(e, "[{} {}] {}", r.level(), r.target(), r.args());
        }
    }
    fn flush(&self) {}
}

fn init_logger() {
    let level = std::env::var("COSIM_LOG")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(log::LevelFilter::Info);
    let logger = Box::leak(Box::new(StderrLogger { level }));
    if log::set_logger(logger).is_ok() {
        log::set_max_level(level);
    }
}

/// Exit once every FMU has been freed and every output flushed, without running the exit-time
/// destructors of the FMU libraries still mapped (a library may refuse to be unloaded): some
/// run code there that crashes a finished run, e.g. PythonFMU's FMUs finalize their embedded
/// Python interpreter on a thread at exit, which crashes now and then with scipy loaded.
fn exit_without_library_destructors(success: bool) -> ! {
    extern "C" {
        /// The C library's `_exit` (POSIX; also in the Windows C runtime).
        fn _exit(status: std::ffi::c_int) -> !;
    }
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: ends the process; nothing of it is used afterwards, and everything it wrote
    // is flushed above (the CSV is flushed and closed by System::run).
    unsafe { _exit(if success { 0 } else { 1 }) }
}

fn print_problems(problems: &[cosim::Problem]) {
    eprintln!("{} problem(s):", problems.len());
    for p in problems {
        eprintln!("  {p}");
    }
}

fn main() -> ExitCode {
    init_logger();
    let cli = Cli::parse();
    match cli.command {
        Command::Check {
            description,
            explain,
        } => match Plan::from_file(&description) {
            Ok(plan) => {
                if explain {
                    println!("{}", cosim::EXPLANATION);
                    println!("{}", cosim::explain_plan(&plan));
                }
                println!(
                    "{}: OK ({} FMUs, {} connections, {} recorded signals)",
                    description.display(),
                    plan.fmus.len(),
                    plan.connections.len(),
                    plan.record.len()
                );
                ExitCode::SUCCESS
            }
            Err(p) => {
                print_problems(&p);
                ExitCode::FAILURE
            }
        },
        Command::Run {
            description,
            quiet,
            explain,
            timing,
        } => {
            let mut system = match System::from_file(&description) {
                Ok(s) => s,
                Err(p) => {
                    print_problems(&p);
                    // Libraries of the FMUs that did load may still be mapped.
                    exit_without_library_destructors(false);
                }
            };
            if explain {
                println!("{}", cosim::EXPLANATION);
                println!("{}", system.explain());
            }
            system.set_timing(timing);
            let e = system.plan().experiment.clone();
            let mut next = 0.1;
            let started = std::time::Instant::now();
            let mut progress = |frac: f64| {
                // Every 10 %, once the run has taken more than half a second.
                if !quiet && frac + 1e-12 >= next {
                    if started.elapsed().as_secs_f64() > 0.5 {
                        eprintln!(
                            "cosim: {:3.0} %  t = {} s  ({:.1} s wall)",
                            frac * 100.0,
                            e.start + frac * (e.stop - e.start),
                            started.elapsed().as_secs_f64()
                        );
                    }
                    while next <= frac + 1e-12 {
                        next += 0.1;
                    }
                }
            };
            let result = system.run(&mut progress);
            let success = match result {
                Ok(s) => {
                    if !quiet {
                        if let Some(o) = &s.output {
                            eprintln!("cosim: wrote {} ({} rows)", o.display(), s.table.n_rows());
                        }
                        eprintln!(
                            "cosim: wall time {:.3} s, {} doSteps, {:.0} doSteps/s, real-time factor {:.1}",
                            s.wall_time.as_secs_f64(),
                            s.do_steps,
                            s.do_steps_per_second,
                            s.real_time_factor
                        );
                    }
                    if let Some(times) = &s.fmu_times {
                        let total = s.wall_time.as_secs_f64();
                        let per_step = 1e9 / s.steps.max(1) as f64;
                        let mut in_fmus = 0.0;
                        println!("FMU                    wall [ms]  share   per doStep [ns]  (set + doStep + get)");
                        for (name, d) in times {
                            let d = d.as_secs_f64();
                            in_fmus += d;
                            println!(
                                "{name:<20} {:>11.1} {:>6.1} % {:>12.0}",
                                d * 1e3,
                                100.0 * d / total,
                                d * per_step
                            );
                        }
                        println!(
                            "{:<20} {:>11.1} {:>6.1} %  (initialization, links, recording, clock reads)",
                            "master and rest",
                            (total - in_fmus) * 1e3,
                            100.0 * (total - in_fmus) / total
                        );
                    }
                    true
                }
                Err(err) => {
                    eprintln!(
                        "cosim: error: {}",
                        cosim::model::escape_control(&err.to_string())
                    );
                    false
                }
            };
            // Every instance is freed and every extracted folder removed here.
            drop(system);
            exit_without_library_destructors(success)
        }
        Command::Info { fmu } => match ModelDescription::from_fmu(&fmu) {
            Ok((md, _)) => {
                print_info(&md);
                ExitCode::SUCCESS
            }
            Err(msg) => {
                eprintln!(
                    "{}",
                    cosim::model::escape_control(&format!("{}: {msg}", fmu.display()))
                );
                ExitCode::FAILURE
            }
        },
    }
}

/// Longest name column in `info`; longer names overflow it (a name may be 64 KiB or more).
const INFO_NAME_COLUMN: usize = 40;

fn print_info(md: &ModelDescription) {
    use cosim::model::escape_control as esc;
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "model      {}", esc(&md.model_name));
    let _ = writeln!(s, "fmiVersion {}", esc(&md.fmi_version));
    let _ = writeln!(s, "guid       {}", esc(&md.guid));
    if let Some(d) = &md.description {
        let _ = writeln!(s, "about      {}", esc(d));
    }
    let _ = match &md.cs_model_identifier {
        Some(id) => writeln!(
            s,
            "CoSimulation modelIdentifier={} variableStep={} getSetState={} serializeState={}",
            esc(id),
            md.can_handle_variable_step,
            md.can_get_and_set_fmu_state,
            md.can_serialize_fmu_state
        ),
        None => writeln!(s, "no CoSimulation interface"),
    };
    if md.default_stop.is_some() || md.default_step.is_some() {
        let _ = writeln!(
            s,
            "DefaultExperiment start={:?} stop={:?} step={:?} tolerance={:?}",
            md.default_start, md.default_stop, md.default_step, md.default_tolerance
        );
    }
    let w = md
        .variables
        .iter()
        .map(|v| esc(&v.name).chars().count())
        .max()
        .unwrap_or(4)
        .clamp(4, INFO_NAME_COLUMN);
    let _ = writeln!(
        s,
        "\n{:<w$}  {:>5}  {:<19}  {:<11}  {:<11}  {:<10}  {:<12}  description",
        "name", "vr", "causality", "variability", "type", "unit", "start"
    );
    for v in &md.variables {
        let _ = writeln!(
            s,
            "{:<w$}  {:>5}  {:<19}  {:<11}  {:<11}  {:<10}  {:<12}  {}",
            esc(&v.name),
            v.value_reference,
            v.causality.to_string(),
            v.variability.to_string(),
            v.var_type.to_string(),
            esc(v.unit.as_deref().unwrap_or("")),
            esc(v.start.as_deref().unwrap_or("")),
            esc(v.description.as_deref().unwrap_or(""))
        );
    }
    // Ignore a closed pipe (`cosim info x.fmu | head`).
    let _ = std::io::stdout().lock().write_all(s.as_bytes());
}
