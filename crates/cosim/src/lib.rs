//! # cosim: a fixed-step FMI 2.0 Co-Simulation master
//!
//! Loads any FMI 2.0 Co-Simulation `.fmu` through its own importer ([`import`]), wires FMUs
//! from a TOML description file, steps them with a fixed communication step and records
//! chosen signals to CSV (and to an in-memory [`Table`]).
//!
//! ```no_run
//! let mut system = cosim::System::from_file("examples/omib.toml").map_err(|problems| {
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
//!
//! [[fmu]]                  # stepping order = declaration order
//! name = "grid"            # instance name; no '.' in it
//! path = "../target/fmu/OmibUpfc.fmu"   # relative to the description file
//! logging = false          # optional: instantiate with loggingOn = true
//! [fmu.parameters]         # causality="parameter" only; Real, Integer, Boolean, String
//! feedforward = true
//! K_Pe = 1.0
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
//! ## Validation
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
//! exist, is not `causality="parameter"`, or whose TOML value has the wrong type; a record
//! signal that does not exist; unknown keys in the file.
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
//! preallocated; nothing is allocated per step.
//!
//! ## Logging
//!
//! FMU log messages arrive through the importer's logger callback ([`import::logger`]) and
//! are forwarded to the [`log`] crate, with the instance name as target (fmi2OK and
//! fmi2Pending → info, fmi2Warning, fmi2Discard and unknown values → warn,
//! fmi2Error/fmi2Fatal → error); messages are cut at 4 KiB and control characters escaped. The `cosim` binary prints them on stderr (`COSIM_LOG`
//! sets the level, default `info`).

pub mod description;
pub mod import;
pub mod model;
pub mod system;

pub use description::{ConnectionSpec, Experiment, FmuSpec, Plan, Problem, Value, VarRef};
pub use import::{FmuState, Instance, Library, Status};
pub use model::{Causality, ModelDescription, VarType, Variability, Variable};
pub use system::{
    csv_field, explain_plan, write_csv_file, CsvRecorder, Error, Fmu, MemoryRecorder, Recorder,
    RunSummary, System, Table,
};

/// How the master steps and where feedback loops are broken (the text `cosim --explain`
/// prints before the schedule of a particular description).
pub const EXPLANATION: &str = include_str!("explain.md");
