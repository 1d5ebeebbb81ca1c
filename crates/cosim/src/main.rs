//! `cosim`: run, check or inspect FMI 2.0 Co-Simulation setups (see the library docs).

use std::{
    io::Write,
    path::{Path, PathBuf},
    process::ExitCode,
};

use clap::{Args, Parser, Subcommand};
use cosim::{
    source::{ExperimentOverride, Kind, Source},
    ArchiveModel, CsvRecorder, ModelDescription, Plan, Problem, Recorder, System, Value, VarType,
};

/// The description format, printed by `cosim format`.
const FORMAT: &str = include_str!("../doc/description.md");

#[derive(Parser)]
#[command(
    name = "cosim",
    version,
    about = "Fixed-step FMI 2.0 Co-Simulation master",
    long_about = "Fixed-step FMI 2.0 Co-Simulation master.\n\n\
        A description is a TOML file (the FMUs, their parameters, the connections, the \
        experiment and the recorded signals), an SSP archive (.ssp: SystemStructure.ssd and \
        the FMUs under resources/) or a single FMU (.fmu, run from its default experiment).",
    after_help = "The description format: `cosim format` prints it (also \
        crates/cosim/doc/description.md in the sources).\n\
        Examples:\n  \
        cosim run examples/wind_turbine_grid.toml --stop 60 --output run.csv\n  \
        cosim run results/coupled.ssp --set pfc.law=1 --interval 10 --output isc.csv\n  \
        cosim run target/fmu/Gain.fmu --stop 1\n  \
        cosim info target/fmu/WindTurbine.fmu\n\
        Log: the master's and the FMUs' messages go to stderr as `[LEVEL target] message`, \
        the target being the FMU's instance name (or `cosim`). COSIM_LOG, or RUST_LOG without \
        it, filters them in env_logger's syntax: a level (error, warn, info, debug, trace, \
        off) or a default and levels per target, e.g. COSIM_LOG=warn or \
        COSIM_LOG=warn,wt=debug (default: info)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What `run` and `check` read, and the changes given on the command line.
#[derive(Args, Clone)]
struct Setup {
    /// A description: a TOML file, an SSP archive (.ssp) or an FMU (.fmu).
    description: PathBuf,
    /// Set a parameter, `<instance>.<parameter>=<value>` (repeatable); replaces the
    /// description's value. The instance of a single FMU is its file name without `.fmu`.
    #[arg(long = "set", value_name = "INST.VAR=VALUE")]
    set: Vec<String>,
    /// Start time [s] (replaces the description's).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    start: Option<f64>,
    /// Stop time [s].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    stop: Option<f64>,
    /// Communication step [s].
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    step: Option<f64>,
    /// The CSV to write (relative to the current folder); replaces the description's
    /// `output`. Without either, a TOML run writes nothing and says so, and a run of an
    /// .ssp or .fmu writes <name>_out.csv in the current folder (as fmpy does).
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a description, load its FMUs and run it.
    Run {
        #[command(flatten)]
        setup: Setup,
        /// Record every n-th macro step only (the first and the last row always).
        #[arg(long, value_name = "N", default_value_t = 1)]
        interval: u64,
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
    /// Validate a description with every check `run` makes before loading (nothing is
    /// loaded or run).
    Check {
        #[command(flatten)]
        setup: Setup,
        /// Print how the FMUs would be stepped and where loops are broken.
        #[arg(long)]
        explain: bool,
    },
    /// List an FMU's variables.
    Info {
        fmu: PathBuf,
        /// Print the descriptions in full (default: shortened to one line).
        #[arg(long)]
        full: bool,
    },
    /// Print the description file format (TOML), and how .ssp and .fmu files are read.
    Format,
}

/// The log of the master and of the FMUs (each FMU's messages under its instance name as
/// target) on stderr, one line each, `[LEVEL target] message`, without colour or time stamp.
/// `COSIM_LOG` (or, without it, `RUST_LOG`) filters in env_logger's syntax: a level
/// (`warn`), or a default and per-target levels (`warn,wt=debug`); without either, `info`.
fn init_logger() {
    let spec = std::env::var("COSIM_LOG")
        .or_else(|_| std::env::var("RUST_LOG"))
        .unwrap_or_default();
    let mut builder = env_logger::Builder::new();
    builder
        .filter_level(log::LevelFilter::Info)
        .parse_filters(&spec)
        .target(env_logger::Target::Stderr)
        .write_style(env_logger::WriteStyle::Never)
        .format(|out, r| writeln!(out, "[{} {}] {}", r.level(), r.target(), r.args()));
    // Fails only if a logger is already set, which nothing in this binary does first.
    let _ = builder.try_init();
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

/// `--set` text as a value of the parameter's type (looked up in the plan); a name the plan
/// does not have is passed on as a String, for [`Plan::with_overrides`] to name the problem.
fn set_value(plan: &Plan, name: &str, text: &str) -> Result<Value, String> {
    let var = name.split_once('.').and_then(|(f, v)| {
        plan.fmus
            .iter()
            .find(|s| s.name == f)
            .and_then(|s| s.model.variable(v))
    });
    let Some(var) = var else {
        return Ok(Value::String(text.to_owned()));
    };
    let t = text.trim();
    match var.var_type {
        VarType::Real => t
            .parse::<f64>()
            .map(Value::Real)
            .map_err(|_| format!("{name} is a Real: \"{text}\" is not a number")),
        VarType::Integer | VarType::Enumeration => match t.parse::<i64>() {
            Ok(i) => i32::try_from(i)
                .map(Value::Integer)
                .map_err(|_| format!("{name} is an Integer: {i} does not fit 32 bits")),
            Err(_) => Err(format!(
                "{name} is an Integer: \"{text}\" is not an integer"
            )),
        },
        VarType::Boolean => match t {
            "true" | "1" => Ok(Value::Boolean(true)),
            "false" | "0" => Ok(Value::Boolean(false)),
            _ => Err(format!(
                "{name} is a Boolean: \"{text}\" is not true, false, 1 or 0"
            )),
        },
        VarType::String => Ok(Value::String(text.to_owned())),
    }
}

/// The description with the command line's changes, validated: every check `run` makes
/// before it loads anything.
fn load(setup: &Setup) -> Result<Source, Vec<Problem>> {
    let overrides = ExperimentOverride {
        start: setup.start,
        stop: setup.stop,
        step: setup.step,
    };
    let mut source = cosim::source::load(&setup.description, overrides)?;
    let file = source.plan.file.clone();
    let problem = |entry: String, message: String| Problem {
        file: file.clone(),
        line: None,
        entry,
        message,
    };
    let mut problems = Vec::new();
    let mut sets = Vec::new();
    for s in &setup.set {
        let entry = format!("--set {s}");
        let Some((name, text)) = s.split_once('=') else {
            problems.push(problem(
                entry,
                "must be written <instance>.<parameter>=<value>".into(),
            ));
            continue;
        };
        match set_value(&source.plan, name.trim(), text) {
            Ok(v) => sets.push((name.trim().to_owned(), v)),
            Err(m) => problems.push(problem(entry, m)),
        }
    }
    for (name, value) in &sets {
        let (f, v) = name.split_once('.').unwrap_or_default();
        let var = source
            .plan
            .fmus
            .iter()
            .find(|s| s.name == f)
            .and_then(|s| s.model.variable(v));
        if let Some(m) = var.and_then(|var| cosim::description::bound_problem(var, value)) {
            problems.push(problem(format!("--set {name}"), m));
        }
    }
    if !sets.is_empty() {
        match source.plan.clone().with_overrides(&sets, None) {
            Ok(plan) => source.plan = plan,
            Err(more) => problems.extend(more),
        }
    }
    let output = match (&setup.output, source.kind) {
        (Some(o), _) => Some(std::path::absolute(o).unwrap_or_else(|_| o.clone())),
        (None, Kind::Toml) => None,
        (None, Kind::Ssp | Kind::Fmu) if source.plan.experiment.output.is_none() => {
            let stem = setup
                .description
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "cosim".into());
            Some(std::path::absolute(format!("{stem}_out.csv")).unwrap_or_default())
        }
        (None, _) => None,
    };
    if let Some(out) = output {
        let fmus: Vec<&Path> = source.plan.fmus.iter().map(|f| f.path.as_path()).collect();
        if let Some(m) = cosim::description::output_problem(&out, &setup.description, &fmus) {
            problems.push(problem("--output".into(), m));
        }
        source.plan.experiment.output = Some(out);
    }
    if problems.is_empty() {
        Ok(source)
    } else {
        Err(problems)
    }
}

/// The arguments that give the child of `--isolate` the same description and changes.
fn setup_args(setup: &Setup) -> Vec<String> {
    let mut args = Vec::new();
    for s in &setup.set {
        args.extend(["--set".to_owned(), s.clone()]);
    }
    for (flag, v) in [
        ("--start", setup.start),
        ("--stop", setup.stop),
        ("--step", setup.step),
    ] {
        if let Some(v) = v {
            // `{:?}` writes the shortest text that parses back to the same f64.
            args.extend([flag.to_owned(), format!("{v:?}")]);
        }
    }
    args
}

fn main() -> ExitCode {
    init_logger();
    let cli = Cli::parse();
    match cli.command {
        Command::Format => {
            let _ = std::io::stdout().lock().write_all(FORMAT.as_bytes());
            ExitCode::SUCCESS
        }
        Command::Check { setup, explain } => match load(&setup) {
            Ok(source) => {
                let plan = &source.plan;
                if explain {
                    println!("{}", cosim::EXPLANATION);
                    println!("{}", cosim::explain_plan(plan));
                }
                let output = match &plan.experiment.output {
                    Some(o) => format!(", output {}", o.display()),
                    None => ", no output file".into(),
                };
                println!(
                    "{}: OK ({} FMUs, {} connections, {} recorded signals{output})",
                    setup.description.display(),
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
            setup,
            interval,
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
            if interval == 0 {
                eprintln!("cosim: --interval 0: must be at least 1 (every step)");
                return ExitCode::FAILURE;
            }
            let source = match load(&setup) {
                Ok(s) => s,
                Err(p) => {
                    print_problems(&p);
                    return ExitCode::FAILURE;
                }
            };
            if isolate {
                let mut child_args = setup_args(&setup);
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
                child_args.extend(["--interval".to_owned(), interval.to_string()]);
                let output = source.plan.experiment.output.clone();
                drop(source);
                let code = isolate::supervise(&setup.description, &child_args, output, quiet);
                return ExitCode::from(u8::try_from(code).unwrap_or(1));
            }
            let options = RunOptions {
                quiet,
                explain,
                timing,
                timeout,
                rows_to_stdout,
                interval,
            };
            let code = run(source, &options);
            exit_without_library_destructors(code)
        }
        Command::Info { fmu, full } => match ModelDescription::from_fmu(&fmu) {
            Ok((md, _)) => {
                print_info(&md, full);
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
/// Longest description `info` prints without `--full` (characters).
const INFO_DESCRIPTION: usize = 72;

/// `text` in at most `limit` characters (cut at a word, with "...").
fn short(text: &str, limit: usize) -> String {
    let first = text;
    if first.chars().count() <= limit {
        return first.to_owned();
    }
    let cut: String = first.chars().take(limit.saturating_sub(3)).collect();
    let cut = match cut.rfind(' ') {
        Some(i) if i > limit / 2 => &cut[..i],
        _ => cut.as_str(),
    };
    format!("{}...", cut.trim_end_matches([',', ';', ':', ' ']))
}

/// A number as `info` shows it: the shortest text that reads back as the same value.
fn num(x: f64) -> String {
    format!("{x}")
}

fn print_info(md: &ModelDescription, full: bool) {
    use cosim::model::escape_control as esc;
    use std::fmt::Write as _;
    let describe = |d: &str| -> String {
        if full {
            esc(d).into_owned()
        } else {
            esc(&short(d, INFO_DESCRIPTION)).into_owned()
        }
    };
    let mut s = String::new();
    let _ = writeln!(s, "model         {}", esc(&md.model_name));
    if let Some(d) = &md.description {
        let _ = writeln!(s, "description   {}", describe(d));
    }
    let _ = writeln!(s, "FMI version   {}", esc(&md.fmi_version));
    let _ = writeln!(s, "GUID          {}", esc(&md.guid));
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    let _ = match &md.cs_model_identifier {
        Some(id) => writeln!(
            s,
            "co-simulation modelIdentifier {}; variable step {}; get/set state {}; serialize state {}",
            esc(id),
            yes_no(md.can_handle_variable_step),
            yes_no(md.can_get_and_set_fmu_state),
            yes_no(md.can_serialize_fmu_state)
        ),
        None => writeln!(s, "co-simulation no (not a Co-Simulation FMU)"),
    };
    let experiment: Vec<String> = [
        ("start", md.default_start, " s"),
        ("stop", md.default_stop, " s"),
        ("step", md.default_step, " s"),
        ("tolerance", md.default_tolerance, ""),
    ]
    .iter()
    .filter_map(|(k, v, u)| v.map(|v| format!("{k} {}{u}", num(v))))
    .collect();
    if !experiment.is_empty() {
        let _ = writeln!(s, "default run   {}", experiment.join(", "));
    }
    let w = md
        .variables
        .iter()
        .map(|v| esc(&v.name).chars().count())
        .max()
        .unwrap_or(4)
        .clamp(4, INFO_NAME_COLUMN);
    let opt = |x: Option<f64>| x.map(num).unwrap_or_default();
    let _ = writeln!(
        s,
        "\n{:<w$}  {:>5}  {:<19}  {:<11}  {:<11}  {:<10}  {:<12}  {:<10}  {:<10}  description",
        "name", "vr", "causality", "variability", "type", "unit", "start", "min", "max"
    );
    for v in &md.variables {
        let _ = writeln!(
            s,
            "{:<w$}  {:>5}  {:<19}  {:<11}  {:<11}  {:<10}  {:<12}  {:<10}  {:<10}  {}",
            esc(&v.name),
            v.value_reference,
            v.causality.to_string(),
            v.variability.to_string(),
            v.var_type.to_string(),
            esc(v.unit.as_deref().unwrap_or("")),
            esc(v.start.as_deref().unwrap_or("")),
            opt(v.min),
            opt(v.max),
            describe(v.description.as_deref().unwrap_or(""))
        );
    }
    let shortened = md
        .description
        .iter()
        .chain(md.variables.iter().filter_map(|v| v.description.as_ref()))
        .any(|d| short(d, INFO_DESCRIPTION) != *d);
    if !full && shortened {
        let _ = writeln!(
            s,
            "\n(descriptions shortened: `cosim info --full` prints them whole)"
        );
    }
    for u in &md.unsupported {
        let _ = writeln!(s, "not exchanged: {}: {}", esc(&u.name), esc(&u.why));
    }
    // Ignore a closed pipe (`cosim info x.fmu | head`).
    let _ = std::io::stdout().lock().write_all(s.as_bytes());
}

/// The flags of `cosim run`.
struct RunOptions {
    quiet: bool,
    explain: bool,
    timing: bool,
    timeout: Option<f64>,
    rows_to_stdout: bool,
    interval: u64,
}

/// Status of `cosim run`: 0 done, 1 refused or failed (the rows so far are saved), 3 timed out
/// (see `--timeout`), 130 interrupted by SIGINT or SIGTERM (the rows so far are saved).
fn run(source: Source, options: &RunOptions) -> i32 {
    let RunOptions {
        quiet,
        explain,
        timing,
        timeout,
        rows_to_stdout,
        interval,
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
    // The FMUs of an SSP archive stay extracted in `source` until the run is over.
    let mut system = match System::from_plan(source.plan.clone()) {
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
            Ok(mut c) => {
                // A crash in an FMU keeps the rows in <output>.partial (exit status 4).
                if let Err(err) = c.guard_crashes() {
                    eprintln!("cosim: warning: {err}");
                }
                Some(c)
            }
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
        interval,
        seen: 0,
        total: 0,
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
                match &written {
                    Some(o) => eprintln!("cosim: wrote {} ({rows} rows)", o.display()),
                    None if !rows_to_stdout => eprintln!(
                        "cosim: no output file is given, so the {rows} rows computed were not \
                         saved: add --output FILE (or `output = \"FILE\"` in [experiment])"
                    ),
                    None => {}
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
                    "cosim: the run stopped after {rows} rows (no output file is given: \
                     nothing was saved)"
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
    /// `--interval`: every n-th row is kept (and the last).
    interval: u64,
    /// Rows received so far, and in all (from `begin`).
    seen: u64,
    total: u64,
}

impl Recorder for Rows {
    fn begin(&mut self, columns: &[String], rows: u64) -> Result<(), cosim::Error> {
        self.total = rows;
        // Rows 0, n, 2n, ... and the last.
        let rows = rows.div_ceil(self.interval)
            + u64::from(!rows.saturating_sub(1).is_multiple_of(self.interval));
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
        let index = self.seen;
        self.seen += 1;
        if !index.is_multiple_of(self.interval) && self.seen != self.total {
            self.watch
                .beat(self.rows, values.first().copied().unwrap_or(f64::NAN));
            return Ok(());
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
