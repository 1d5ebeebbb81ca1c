//! `cosim`: run, check or inspect FMI 2.0 Co-Simulation setups (see the library docs).

use std::{io::Write, path::PathBuf, process::ExitCode};

use clap::{Parser, Subcommand};
use cosim::{ArchiveModel, CsvRecorder, ModelDescription, Plan, Recorder, System};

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
        /// Give up when one macro step (every FMU's doStep), or the initialization, takes
        /// longer than this many seconds of wall time: the rows so far are saved, the
        /// extracted FMUs removed, and the master exits with status 3 (a hung FMU is not
        /// waited for).
        #[arg(long, value_name = "SECONDS")]
        timeout: Option<f64>,
        /// Run the FMUs in a child process: if one crashes (a segmentation fault, an
        /// abort) the master survives it, writes every row received so far, removes the
        /// extracted FMUs and reports the signal (exit status 4).
        #[arg(long)]
        isolate: bool,
        /// (The child of --isolate.) Write the rows to standard output, flushed row by
        /// row, instead of the description's output file.
        #[arg(long, hide = true)]
        rows_to_stdout: bool,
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
fn exit_without_library_destructors(code: i32) -> ! {
    extern "C" {
        /// The C library's `_exit` (POSIX; also in the Windows C runtime).
        fn _exit(status: std::ffi::c_int) -> !;
    }
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: ends the process; nothing of it is used afterwards, and everything it wrote
    // is flushed above (the CSV is flushed and closed by System::run).
    unsafe { _exit(code) }
}

mod isolate;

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
            timeout,
            isolate,
            rows_to_stdout,
        } => {
            if let Some(t) = timeout {
                if !(t.is_finite() && t > 0.0) {
                    eprintln!("cosim: --timeout {t}: must be a positive number of seconds");
                    return ExitCode::FAILURE;
                }
            }
            if isolate {
                let mut child_args = Vec::new();
                for (on, flag) in [
                    (quiet, "--quiet"),
                    (explain, "--explain"),
                    (timing, "--timing"),
                ] {
                    if on {
                        child_args.push(flag.to_owned());
                    }
                }
                if let Some(t) = timeout {
                    child_args.extend(["--timeout".to_owned(), t.to_string()]);
                }
                let code = isolate::supervise(&description, &child_args, quiet);
                return ExitCode::from(u8::try_from(code).unwrap_or(1));
            }
            let options = RunOptions {
                quiet,
                explain,
                timing,
                timeout,
                rows_to_stdout,
            };
            let code = run(&description, &options);
            exit_without_library_destructors(code)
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
    for u in &md.unsupported {
        let _ = writeln!(s, "not exchanged: {}: {}", esc(&u.name), esc(&u.why));
    }
    // Ignore a closed pipe (`cosim info x.fmu | head`).
    let _ = std::io::stdout().lock().write_all(s.as_bytes());
}

/// Status of `cosim run`: 0 done, 1 refused or failed (the rows so far are saved), 3 timed out
/// (see `--timeout`), 130 interrupted by SIGINT or SIGTERM (the rows so far are saved).
/// The flags of `cosim run`.
struct RunOptions {
    quiet: bool,
    explain: bool,
    timing: bool,
    timeout: Option<f64>,
    rows_to_stdout: bool,
}

fn run(description: &std::path::Path, options: &RunOptions) -> i32 {
    let RunOptions {
        quiet,
        explain,
        timing,
        timeout,
        rows_to_stdout,
    } = *options;
    use std::sync::{atomic::AtomicBool, Arc};
    // The one piece of global state: a flag set by the handler and read before every step.
    // A second signal while the flag is set ends the process at once (exit status 1).
    let interrupt = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        #[cfg(not(windows))]
        let _ = signal_hook::flag::register_conditional_shutdown(signal, 1, Arc::clone(&interrupt));
        if let Err(e) = signal_hook::flag::register(signal, Arc::clone(&interrupt)) {
            eprintln!("cosim: cannot handle signal {signal}: {e}");
        }
    }
    let mut system = match System::from_file(description) {
        Ok(s) => s,
        Err(p) => {
            print_problems(&p);
            return 1;
        }
    };
    if explain {
        // Standard output carries the rows in the child of --isolate.
        let text = format!("{}\n{}", cosim::EXPLANATION, system.explain());
        if rows_to_stdout {
            eprintln!("{text}");
        } else {
            println!("{text}");
        }
    }
    system.set_timing(timing);
    let e = system.plan().experiment.clone();
    let csv = match &e.output {
        _ if rows_to_stdout => None,
        Some(out) => match CsvRecorder::create(out) {
            Ok(c) => Some(c),
            Err(err) => {
                eprintln!(
                    "cosim: error: {}",
                    cosim::model::escape_control(&err.to_string())
                );
                return 1;
            }
        },
        None => None,
    };
    let watch = Arc::new(watchdog::Watch::new());
    let mut recorder = Rows {
        csv,
        stdout: rows_to_stdout.then(std::io::stdout),
        rows: 0,
        last_time: None,
        watch: Arc::clone(&watch),
    };
    if let Some(seconds) = timeout {
        if let Some(c) = &mut recorder.csv {
            c.set_flush_each_row(true);
        }
        let folders = system
            .fmus()
            .iter()
            .map(|f| f.extracted_dir().to_owned())
            .collect();
        let files = recorder
            .csv
            .as_ref()
            .map(|c| (c.temp_path().to_owned(), c.path().to_owned()));
        watchdog::start(Arc::clone(&watch), seconds, files, folders);
    }
    let started = std::time::Instant::now();
    let mut next = 0.1;
    let mut last_print = 0.0;
    let mut progress = |frac: f64| {
        // Every 10 %, and every 10 s of wall time, once the run has taken more than half
        // a second.
        let wall = started.elapsed().as_secs_f64();
        let due = frac + 1e-12 >= next || wall - last_print >= 10.0;
        if !quiet && due && wall > 0.5 {
            eprintln!(
                "cosim: {:5.1} %  t = {} s  ({:.1} s wall)",
                frac * 100.0,
                e.start + frac * (e.stop - e.start),
                wall
            );
            last_print = wall;
        }
        while next <= frac + 1e-12 {
            next += 0.1;
        }
    };
    let result = system.run_with(&mut recorder, &mut progress, Some(&interrupt));
    watch.finish();
    let Rows {
        csv,
        rows,
        last_time,
        ..
    } = recorder;
    let written = match csv {
        Some(c) if rows > 0 => match c.commit() {
            Ok(path) => Some(path),
            Err(err) => {
                eprintln!(
                    "cosim: error: {}",
                    cosim::model::escape_control(&err.to_string())
                );
                drop(system);
                return 1;
            }
        },
        _ => None,
    };
    let code = match result {
        Ok(s) => {
            if !quiet {
                if let Some(o) = &written {
                    eprintln!("cosim: wrote {} ({rows} rows)", o.display());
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
                let text = timing_table(&s, times);
                if rows_to_stdout {
                    eprint!("{text}");
                } else {
                    print!("{text}");
                }
            }
            0
        }
        Err(err) => {
            let interrupted = matches!(err, cosim::Error::Interrupted { .. });
            eprintln!(
                "cosim: error: {}",
                cosim::model::escape_control(&err.to_string())
            );
            match (&written, last_time) {
                _ if rows_to_stdout => eprintln!(
                    "cosim: the run stopped after {rows} rows (sent to the supervising master)"
                ),
                (Some(o), Some(t)) => eprintln!(
                    "cosim: the run stopped; wrote the {rows} rows computed so far (t = {} to {t} s) to {}",
                    e.start,
                    o.display()
                ),
                _ if e.output.is_none() => eprintln!(
                    "cosim: the run stopped after {rows} rows (no output file is given)"
                ),
                _ => eprintln!(
                    "cosim: the run stopped before any row was recorded; no output written"
                ),
            }
            if interrupted {
                130
            } else {
                1
            }
        }
    };
    // Every instance is freed and every extracted folder removed here.
    drop(system);
    code
}

fn timing_table(s: &cosim::RunSummary, times: &[(String, std::time::Duration)]) -> String {
    use std::fmt::Write as _;
    let total = s.wall_time.as_secs_f64();
    let per_step = 1e9 / s.steps.max(1) as f64;
    let mut in_fmus = 0.0;
    let mut t = String::from(
        "FMU                    wall [ms]  share   per doStep [ns]  (set + doStep + get)\n",
    );
    for (name, d) in times {
        let d = d.as_secs_f64();
        in_fmus += d;
        let _ = writeln!(
            t,
            "{name:<20} {:>11.1} {:>6.1} % {:>12.0}",
            d * 1e3,
            100.0 * d / total,
            d * per_step
        );
    }
    let _ = writeln!(
        t,
        "{:<20} {:>11.1} {:>6.1} %  (initialization, links, recording, clock reads)",
        "master and rest",
        (total - in_fmus) * 1e3,
        100.0 * (total - in_fmus) / total
    );
    t
}

/// The binary's recorder: rows streamed to the CSV (if an output is given), counted, and a
/// heartbeat for the watchdog.
struct Rows {
    csv: Option<CsvRecorder>,
    /// The child of --isolate: rows to the supervising master, flushed one by one.
    stdout: Option<std::io::Stdout>,
    rows: u64,
    last_time: Option<f64>,
    watch: std::sync::Arc<watchdog::Watch>,
}

impl Recorder for Rows {
    fn begin(&mut self, columns: &[String], rows: u64) -> Result<(), cosim::Error> {
        if let Some(out) = &mut self.stdout {
            let mut out = out.lock();
            cosim::write_csv_header(&mut out, columns)
                .and_then(|()| out.flush())
                .map_err(stdout_error)?;
        }
        match &mut self.csv {
            Some(c) => c.begin(columns, rows),
            None => Ok(()),
        }
    }
    fn row(&mut self, values: &[f64]) -> Result<(), cosim::Error> {
        // Held while the row is written: a watchdog that has expired saves the file under it.
        let _gate = self.watch.gate();
        if self.watch.expired() {
            return Err(cosim::Error::Interrupted {
                time: values.first().copied().unwrap_or(f64::NAN),
            });
        }
        if let Some(c) = &mut self.csv {
            c.row(values)?;
        }
        if let Some(out) = &mut self.stdout {
            let mut out = out.lock();
            cosim::write_csv_row(&mut out, values)
                .and_then(|()| out.flush())
                .map_err(stdout_error)?;
        }
        self.rows += 1;
        self.last_time = values.first().copied();
        self.watch
            .beat(self.rows, self.last_time.unwrap_or(f64::NAN));
        Ok(())
    }
}

fn stdout_error(error: std::io::Error) -> cosim::Error {
    cosim::Error::Io {
        path: "<standard output>".into(),
        error,
    }
}

/// `--timeout`: a thread that ends the process when no row has been recorded for too long.
mod watchdog {
    use std::{
        path::PathBuf,
        sync::{
            atomic::{AtomicBool, AtomicU64, Ordering},
            Arc, Mutex, MutexGuard,
        },
        time::{Duration, Instant},
    };

    /// Shared with the step loop: when the last row was recorded, how many, at what time.
    pub struct Watch {
        origin: Instant,
        last_beat_ns: AtomicU64,
        rows: AtomicU64,
        last_time: AtomicU64,
        done: AtomicBool,
        expired: AtomicBool,
        gate: Mutex<()>,
    }

    impl Watch {
        pub fn new() -> Watch {
            Watch {
                origin: Instant::now(),
                last_beat_ns: AtomicU64::new(0),
                rows: AtomicU64::new(0),
                last_time: AtomicU64::new(f64::NAN.to_bits()),
                done: AtomicBool::new(false),
                expired: AtomicBool::new(false),
                gate: Mutex::new(()),
            }
        }

        fn now_ns(&self) -> u64 {
            u64::try_from(self.origin.elapsed().as_nanos()).unwrap_or(u64::MAX)
        }

        pub fn beat(&self, rows: u64, time: f64) {
            self.rows.store(rows, Ordering::Relaxed);
            self.last_time.store(time.to_bits(), Ordering::Relaxed);
            self.last_beat_ns.store(self.now_ns(), Ordering::Release);
        }

        /// Held while a row is written.
        pub fn gate(&self) -> MutexGuard<'_, ()> {
            self.gate.lock().unwrap_or_else(|e| e.into_inner())
        }

        pub fn expired(&self) -> bool {
            self.expired.load(Ordering::Acquire)
        }

        pub fn finish(&self) {
            self.done.store(true, Ordering::Release);
        }
    }

    /// Watch `watch`; after `seconds` without a row: rename `files` (the CSV's temporary
    /// file, flushed after every row, and its final path) into place, remove the extracted
    /// FMU `folders`, and exit with status 3.
    pub fn start(
        watch: Arc<Watch>,
        seconds: f64,
        files: Option<(PathBuf, PathBuf)>,
        folders: Vec<PathBuf>,
    ) {
        let limit = Duration::from_secs_f64(seconds.min(1e9));
        let poll = (limit / 10).clamp(Duration::from_millis(1), Duration::from_millis(100));
        let spawned = std::thread::Builder::new()
            .name("cosim-watchdog".into())
            .spawn(move || loop {
                std::thread::sleep(poll);
                if watch.done.load(Ordering::Acquire) {
                    return;
                }
                let last = watch.last_beat_ns.load(Ordering::Acquire);
                let idle = Duration::from_nanos(watch.now_ns().saturating_sub(last));
                if idle < limit {
                    continue;
                }
                // No row is being written from here on.
                let _gate = watch.gate();
                watch.expired.store(true, Ordering::Release);
                let rows = watch.rows.load(Ordering::Relaxed);
                let t = f64::from_bits(watch.last_time.load(Ordering::Relaxed));
                eprintln!(
                    "cosim: error: timeout: no macro step finished within {seconds} s of wall time \
                     (the last recorded row is t = {t} s); an FMU is hung or too slow"
                );
                match &files {
                    Some((temp, path)) if rows > 0 => match std::fs::rename(temp, path) {
                        Ok(()) => eprintln!(
                            "cosim: wrote the {rows} rows computed so far to {}",
                            path.display()
                        ),
                        Err(e) => eprintln!("cosim: cannot save {}: {e}", path.display()),
                    },
                    Some((temp, _)) => {
                        let _ = std::fs::remove_file(temp);
                        eprintln!("cosim: no row was recorded; no output written");
                    }
                    None => {}
                }
                for f in &folders {
                    let _ = std::fs::remove_dir_all(f);
                }
                super::exit_without_library_destructors(3);
            });
        if let Err(e) = spawned {
            eprintln!("cosim: cannot start the --timeout watchdog: {e}");
        }
    }
}
