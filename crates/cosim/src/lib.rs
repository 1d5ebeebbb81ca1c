//! # cosim: a fixed-step FMI 2.0 Co-Simulation master
//!
//! Loads any FMI 2.0 Co-Simulation `.fmu` through its own importer ([`import`]), wires FMUs
//! from a TOML description file, steps them with a fixed communication step and records
//! chosen signals to CSV (and to an in-memory [`Table`]).
//!
//! ```no_run
//! let mut system = cosim::System::from_file("examples/wind_turbine_grid.toml").map_err(|problems| {
//!     for p in &problems { eprintln!("{p}"); }
//! }).unwrap();
//! let summary = system.run(&mut |_fraction| {}).unwrap();
//! println!("{summary}; delta(end) = {:?}", summary.table.last("grid.delta"));
//! ```
//!
//! ## The description file
//!
//! ```toml
//! [experiment]
//! start = 0.0              # optional, default 0
//! stop = 10.0
//! step = 0.01              # fixed communication step; (stop - start) / step must be whole
//! tolerance = 1e-6         # optional, passed to fmi2SetupExperiment
//! output = "results/run.csv"   # optional; relative to the description file's folder
//!                              # (its folder is created if needed)
//!
//! [[fmu]]                  # stepping order = declaration order
//! name = "grid"            # instance name; no '.' in it
//! path = "../target/fmu/OmibUpfc.fmu"   # relative to the description file
//! logging = false          # optional: instantiate with loggingOn = true
//! [fmu.parameters]         # causality="parameter" only; Real, Integer, Boolean, String
//! feedforward = true
//! K_Pe = 1.0
//! # wind_file = "data/wind.csv"  # a file parameter: see "File parameters" below
//!
//! [[connection]]
//! from = "turbine.P_e_pu"  # an output
//! to = "grid.P_m"          # an input, connected at most once
//! gain = 1.0               # optional: to = gain * from + offset (Real only)
//! offset = 0.0             # optional
//!
//! [record]
//! signals = ["grid.delta", "grid.P_e"]   # any non-String variable
//! ```
//!
//! The CSV has the header `time,<fmu>.<var>,...`, one row at `start` (after initialization)
//! and one after every macro step; values are written in the shortest form that parses back
//! to the same `f64`. Booleans are recorded as 0/1.
//!
//! ## File parameters
//!
//! A String parameter whose value is a relative path naming an existing regular file
//! relative to the description file's folder (`wind_file = "data/wind.csv"` next to
//! `study.toml`) is passed to the FMU as that file's absolute path, whatever the working
//! folder. Any other String (empty, absolute, or a relative name with no such file next to
//! the description) is passed unchanged; the project's FMUs resolve a relative file name
//! against their own `resources` folder (e.g. the C_P table WindTurbine ships). The same
//! rule applies to [`Plan::with_overrides`].
//!
//! ## Limits
//!
//! An experiment has at most [`description::MAX_STEPS`] (10⁹) macro steps; `(stop - start)
//! / step` must be whole to 10⁻⁶ of the count and at most 10⁻³ of one step (a ratio that
//! overflows, e.g. `stop = 1e300, step = 1e-300`, is refused); and the recorded table,
//! (steps + 1) rows × (1 + recorded signals) columns × 8 bytes, must fit
//! [`description::MAX_TABLE_BYTES`] (4 GiB). `cosim check` and `cosim run` refuse anything
//! beyond, with the file and `[experiment]`; [`Plan::with_overrides`] checks a new `stop`
//! the same way.
//!
//! ## Outputs
//!
//! Refused in validation, before anything is loaded or stepped: an `output` that resolves
//! (through symlinks and `..`) to the description file, to one of its `.fmu` files, or to a
//! folder; and one whose folder (the nearest existing one, if it is to be created) is not a
//! folder or not writable (a temporary file is created there and removed). Rows go through a
//! [`Recorder`]: [`System::run`] keeps them in a [`Table`] ([`MemoryRecorder`]) and writes
//! the CSV at the end; the `cosim` binary streams them ([`CsvRecorder`]) and holds none.
//! Either way the CSV is written to a temporary file `.<name>.<pid>.<n>.part` in the
//! output's folder and renamed into place at the end, so an earlier file at the output stays
//! whole until the new one is complete.
//!
//! ## Failures and signals
//!
//! Nothing computed is lost. When an FMI call returns fmi2Discard, fmi2Error or fmi2Fatal
//! part-way, the rows up to the last complete macro step are written to the output (renamed
//! into place as above), fmi2Terminate is called on the FMUs the FMI 2.0 standard allows
//! (not on the one that returned fmi2Error or fmi2Fatal), every instance is freed when the
//! system is dropped except one that returned fmi2Fatal (no call at all reaches it), and the
//! error names the FMU, the call, the time and the status. [`System::run_with`] takes an
//! interrupt flag checked before every macro step; the `cosim` binary sets it on SIGINT and
//! SIGTERM (a second signal ends the process at once), so a signal ends the run the same
//! way, and the run returns normally: the extracted FMUs' temporary folders are removed.
//! In-process crashes keep the rows too: the binary guards its [`CsvRecorder`]
//! ([`CsvRecorder::guard_crashes`], see [`crash`]), which writes the rows still buffered and
//! renames its temporary file to `<output>.partial` on SIGSEGV, SIGBUS, SIGABRT, SIGILL or
//! SIGFPE, and exits with status 4; rows reach the temporary file whole, at least every
//! second, so even a SIGKILL costs at most a second of them.
//! `cosim run` exits with 0 (done), 1 (refused or failed), 3 (`--timeout`: a macro step or
//! the initialization took longer than the given wall time; the rows so far are saved, the
//! extracted folders removed, and the hung FMU is not waited for), 4 (`--isolate`: the
//! child process running the FMUs died from a signal, a segmentation fault or an abort in
//! an FMU; the master saves every row it had received and removes the child's extracted
//! FMUs) or 130 (interrupted), and prints the time and the reason, the rows saved and
//! where, on stderr. It reports progress
//! on stderr every 10 % and at least every 10 s once a run takes longer than half a second.
//!
//! ## Validation
//!
//! A description file is read only if it is a regular file (opened without blocking, so a
//! FIFO is refused, not waited on), of at most [`description::MAX_DESCRIPTION_BYTES`]
//! (16 MiB), and UTF-8 (the first bad byte is named with its line):
//! [`description::read_text_file`].
//!
//! [`System::from_file`] (and [`Plan::from_file`], which loads nothing) check everything before
//! anything runs and return *all* [`Problem`]s, each with the file, the entry
//! (`[[fmu]] #2 "grid"`, `[[connection]] #1 (a.y -> b.u)`, `[record]`) and the line: missing FMU
//! file; a model description the FMI 2.0 schema refuses (with its line, element and reason,
//! see [`model`]); an archive [`import::Archive`] refuses (symlinks, `..` or absolute entries,
//! a modelDescription.xml over 64 MiB, over 4 GiB to extract, a `modelIdentifier` that is
//! not a C identifier); not Co-Simulation; no binary for this platform; unknown FMU in a
//! connection; unknown variable (with close names suggested); `to` not an input; `from` not an
//! output; type mismatch; unit mismatch when no `gain` is given (declared units must be equal;
//! a side without a unit is accepted); an input connected twice; a parameter that does not
//! exist, is not `causality="parameter"`, or whose TOML value has the wrong type; a
//! parameter outside the XML's `min`/`max` ([`description::bound_problem`]); a `tolerance`
//! that is not positive and finite; a record signal that does not exist; unknown keys in
//! the file. `cosim check` runs every one of these, as `cosim run` does before loading.
//!
//! ## SSP archives and single FMUs
//!
//! [`source::load`] reads an `.ssp` archive or a single `.fmu` as the equivalent TOML
//! description, validated alike (see [`source`]). The `cosim` binary takes any of the three,
//! with `--set`, `--start`, `--stop`, `--step`, `--output` and `--interval`; `cosim format`
//! prints the description format (`doc/description.md`).
//!
//! ## Stepping and algebraic loops
//!
#![doc = include_str!("explain.md")]
//!
//! ## Loading
//!
//! [`import`] extracts each archive once per [`System`] (several `[[fmu]]` entries of one
//! archive share the extraction and the loaded library, each with its own instance), only
//! `modelDescription.xml`, `binaries/<platform>/` and `resources/`, into a temporary folder
//! removed when the system is dropped. All 34 FMI 2.0 Co-Simulation functions must be
//! present (the missing ones are named). `fmuResourceLocation` is the `file:` URI of the
//! extracted `resources` folder. An FMU declaring `canBeInstantiatedOnlyOncePerProcess`
//! gets one instance. PythonFMU FMUs need libpython loaded first
//! (`LD_PRELOAD=libpython3.X.so.1.0 cosim run ...`).
//!
//! ## Hot loop
//!
//! Value references are resolved once; each FMU has fixed input and output buffers. Per FMU
//! and macro step there is at most one `fmi2SetReal`/`Integer`/`Boolean` for all its connected
//! inputs, one `fmi2DoStep`, and one `fmi2GetReal`/`Integer`/`Boolean` for everything needed
//! from it (outputs feeding connections and recorded signals). The recorded table is
//! preallocated (with `try_reserve`: a table that does not fit in memory is an
//! [`Error::OutOfMemory`], not an abort); nothing is allocated per step.
//!
//! ## Logging
//!
//! FMU log messages arrive through the importer's logger callback ([`import::logger`]) and
//! are forwarded to the [`log`] crate, with the instance name as target (fmi2OK and
//! fmi2Pending → info, fmi2Warning, fmi2Discard and unknown values → warn,
//! fmi2Error/fmi2Fatal → error); messages are cut at 4 KiB and control characters escaped. The `cosim` binary prints them on stderr through
//! env_logger (`COSIM_LOG` or `RUST_LOG` filters them, per target too; default `info`).

pub mod crash;
pub mod description;
pub mod import;
pub mod source;
/// The FMI 2.0 modelDescription reader (the crate `fmi2_schema`).
pub use fmi2_schema as model;
pub mod system;

pub use description::{ConnectionSpec, Experiment, FmuSpec, Plan, Problem, Value, VarRef};
pub use import::ArchiveModel;
pub use import::{FmuState, Instance, Library, Status};
pub use model::{Causality, ModelDescription, VarType, Variability, Variable};
pub use system::stepping::{StepError, Stepper};
pub use system::{
    csv_field, explain_plan, write_csv_file, write_csv_header, write_csv_row, CsvRecorder, Error,
    Fmu, MemoryRecorder, Recorder, RunSummary, System, Table,
};

/// How the master steps and where feedback loops are broken (the text `cosim --explain`
/// prints before the schedule of a particular description).
pub const EXPLANATION: &str = include_str!("explain.md");
