//! What an FMU crate provides: its generated variable table and its physics.

use crate::state::{StateError, StateReader, StateWriter};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// One row of an FMU's variable table, generated from its XML.
#[derive(Clone, Copy, Debug)]
pub struct VarInfo {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
}

/// The generated variable storage of an FMU (see `fmu_build`).
pub trait VarTable: Clone + Default + Send + 'static {
    const MODEL_IDENTIFIER: &'static str;
    const GUID: &'static str;
    const LOG_CATEGORIES: &'static [&'static str];
    fn variables() -> &'static [VarInfo];
    fn info(vr: u32) -> Option<&'static VarInfo>;
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn set_real(&mut self, vr: u32, value: f64) -> bool;
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn set_integer(&mut self, vr: u32, value: i32) -> bool;
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> bool;
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_string(&mut self, vr: u32, value: &str) -> bool;
    fn save(&self, w: &mut StateWriter);
    fn load(&mut self, r: &mut StateReader) -> Result<(), StateError>;
}

/// Where the FMU runs: what fmi2Instantiate and fmi2SetupExperiment told it.
#[derive(Clone, Debug, Default)]
pub struct Environment {
    pub instance_name: String,
    /// The unpacked `resources/` folder, when the master gave a usable file URI.
    pub resource_dir: Option<PathBuf>,
    /// The master's tolerance from fmi2SetupExperiment, if it defined one.
    pub tolerance: Option<f64>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

/// Kept here for the paths that named it in this module.
pub use crate::file_param::resolve_resource_file;

/// Channel for a model to report non-fatal conditions while it runs.
pub trait Report {
    /// A warning: logged under `logStatusWarning`, the call returns fmi2Warning.
    fn warning(&mut self, message: &str);
    /// An event worth a line under `logEvents` (off unless the master enables it).
    fn event(&mut self, message: &str);
    /// Whether `event` would be logged; lets models skip formatting.
    fn events_enabled(&self) -> bool;
}

/// An FMU's physics. The export layer owns the state machine, argument checks,
/// logging, value-reference dispatch and FMU-state handling; a model only
/// answers these calls, with plain safe Rust.
pub trait Model: Clone + Send + 'static {
    type Vars: VarTable;

    /// A model holding the given variables (their start values on instantiate and reset).
    fn new(vars: Self::Vars, env: &Environment) -> Self;
    fn vars(&self) -> &Self::Vars;
    fn vars_mut(&mut self) -> &mut Self::Vars;

    /// Checks the parameters, sets the initial state from them and computes the
    /// outputs. Called (possibly several times) in initialization mode and at
    /// fmi2ExitInitializationMode; must be idempotent. An error refuses the run.
    fn initialize(&mut self, env: &Environment, report: &mut dyn Report) -> Result<(), String>;

    /// Recomputes the outputs after the master changed inputs or tunable parameters.
    fn update_outputs(&mut self, report: &mut dyn Report);

    /// Advances the state over `[t, t + h]` and leaves the outputs at `t + h`.
    /// On error the state must be left as it was before the call.
    fn do_step(&mut self, t: f64, h: f64, report: &mut dyn Report) -> Result<(), String>;

    /// Writes the internal state beyond the variables (integrator states, flags).
    fn save_state(&self, w: &mut StateWriter);
    /// Reads what `save_state` wrote.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError>;
}
