//! Stepping a loaded [`System`] from outside: what an external engine (a grid simulator,
//! a HELICS federate, a user's own loop) needs to drive the co-simulation one
//! communication step at a time.
//!
//! ```no_run
//! use cosim::{Stepper, System, Value};
//! let system = System::from_file("examples/wind_turbine_grid.toml").unwrap();
//! let mut s = Stepper::new(system);
//! s.initialize().unwrap();
//! while s.time().unwrap() < 10.0 {
//!     s.set("turbine.v", Value::Real(8.0)).unwrap();   // held until released
//!     s.step(0.01).unwrap();
//!     let p = s.get("turbine.P_e").unwrap();
//! }
//! s.terminate().unwrap();
//! ```
//!
//! The semantics are [`System::run`]'s: [`Stepper::initialize`] does what `run` does
//! before its first macro step (reset if run before, parameters, fmi2SetupExperiment with
//! the plan's start and stop, initialization in declaration order, the first row), and
//! [`Stepper::step`] with the plan's step is one of `run`'s macro steps: the FMUs visited
//! in declaration order, each one's connected inputs set from the latest outputs, then
//! fmi2DoStep, then its outputs read. The communication points are `start + k * step`
//! computed as `run` computes them, so stepping a whole experiment with the plan's step
//! records bit for bit `run`'s table. A step of another size is allowed (the FMUs must
//! accept it); the points after it are counted from where it ended.
//!
//! [`Stepper::set`] holds an input at a value: a connected input is no longer taken from
//! its connection, a free one is set before each of its FMU's steps. Either way this is
//! what a connection from a constant source declared before that FMU gives: the value
//! reaches the FMU before its next fmi2DoStep (and, when set before
//! [`Stepper::initialize`], in initialization mode). [`Stepper::release`] gives a
//! connected input back to its connection (a free one keeps the last value, as an FMU
//! keeps any input). The held values last until [`Stepper::terminate`] or a failure.

use std::ffi::CString;

use super::{fmi_err, Error, Link, MemoryRecorder, Recorder, System, Table};
use crate::description::{Value, VarRef};
use crate::import::Status;
use crate::model::{Causality, VarType};

/// Why a stepping call was refused or failed.
#[derive(Debug)]
pub enum StepError {
    /// A name that is no variable, or a variable that cannot take the call (not an input,
    /// a value of the wrong type); the message names the FMU and the variable.
    Name(String),
    /// The call does not fit the stepper's state (stepping before `initialize`, a step
    /// past the stop time, a step that is not positive and finite).
    State(String),
    /// An FMI call failed (the FMUs are then terminated as [`System::run_with`] leaves
    /// them); the stepper must be initialized again.
    Fmi(Error),
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::Name(m) | StepError::State(m) => f.write_str(m),
            StepError::Fmi(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for StepError {}

impl From<Error> for StepError {
    fn from(e: Error) -> Self {
        StepError::Fmi(e)
    }
}

/// Where a held input's value goes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    /// A connected input: its slot in the FMU's input buffer (overwritten after the
    /// connection's propagation).
    Real(usize),
    Int(usize),
    Bool(usize),
    /// A free input: set with its own fmi2Set* call before each step.
    Free(u32, VarType),
}

#[derive(Clone, Debug)]
struct Held {
    at: VarRef,
    target: Target,
    value: Value,
}

/// The state of a run being stepped.
struct Running {
    time: f64,
    /// The communication point the plan-step count `k` counts from.
    anchor: f64,
    k: u64,
    stop: f64,
    recorder: MemoryRecorder,
}

/// A [`System`] stepped from outside (see the module docs).
pub struct Stepper {
    system: System,
    held: Vec<Held>,
    running: Option<Running>,
}

impl Stepper {
    /// A stepper over a loaded system (nothing is called on the FMUs yet).
    pub fn new(system: System) -> Stepper {
        Stepper {
            system,
            held: Vec::new(),
            running: None,
        }
    }

    /// The system (its plan, its FMUs).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Give the system back (a run being stepped is terminated first, errors ignored).
    pub fn into_system(mut self) -> System {
        let _ = self.terminate();
        self.system
    }

    /// The current communication point, once initialized.
    pub fn time(&self) -> Option<f64> {
        self.running.as_ref().map(|r| r.time)
    }

    /// True between [`Stepper::initialize`] and [`Stepper::terminate`] (or a failure).
    pub fn is_running(&self) -> bool {
        self.running.is_some()
    }

    /// The stop time the FMUs were set up with (the plan's).
    pub fn stop(&self) -> f64 {
        self.running
            .as_ref()
            .map(|r| r.stop)
            .unwrap_or_else(|| self.plan_stop())
    }

    fn plan_stop(&self) -> f64 {
        let e = &self.system.plan.experiment;
        e.start + e.n_steps() as f64 * e.step
    }

    /// The rows recorded so far (the plan's `[record]` signals, `time` first): the row of
    /// the start and one after every step.
    pub fn table(&self) -> Option<&Table> {
        self.running.as_ref().map(|r| &r.recorder.table)
    }

    /// Replace the plan (parameters, stop time) for the next [`Stepper::initialize`], as
    /// [`System::replan`]; refused while a run is being stepped.
    pub fn replan(&mut self, plan: crate::Plan) -> Result<(), StepError> {
        if self.running.is_some() {
            return Err(StepError::State(
                "a run is being stepped: terminate() it before changing the plan".into(),
            ));
        }
        self.system.replan(plan).map_err(StepError::State)
    }

    /// `fmu.variable` to its reference, or an error naming what is missing.
    fn resolve(&self, name: &str) -> Result<VarRef, StepError> {
        let plan = &self.system.plan;
        let Some((fmu_name, var_name)) = name.split_once('.') else {
            return Err(StepError::Name(format!(
                "\"{name}\": a variable is named \"<fmu>.<variable>\""
            )));
        };
        let Some(fmu) = plan.fmus.iter().position(|f| f.name == fmu_name) else {
            let names: Vec<&str> = plan.fmus.iter().map(|f| f.name.as_str()).collect();
            return Err(StepError::Name(format!(
                "\"{name}\": no FMU \"{fmu_name}\" (the FMUs: {})",
                names.join(", ")
            )));
        };
        let model = &plan.fmus[fmu].model;
        let Some(var) = model.variables.iter().position(|v| v.name == var_name) else {
            let close = model.suggest(var_name);
            let hint = if close.is_empty() {
                String::new()
            } else {
                let list: Vec<String> = close.iter().map(|c| format!("\"{c}\"")).collect();
                format!(" (did you mean {}?)", list.join(", "))
            };
            return Err(StepError::Name(format!(
                "\"{name}\": FMU \"{fmu_name}\" ({}) has no variable \"{var_name}\"{hint}",
                model.model_name
            )));
        };
        Ok(VarRef { fmu, var })
    }

    /// Hold the input `name` (`"<fmu>.<variable>"`) at `value` from now on (see the module
    /// docs). An `Integer` value is accepted for a Real input. Refused for anything but an
    /// input, or a value of another type.
    pub fn set(&mut self, name: &str, value: Value) -> Result<(), StepError> {
        let at = self.resolve(name)?;
        let plan = &self.system.plan;
        let spec = &plan.fmus[at.fmu];
        let var = &spec.model.variables[at.var];
        if var.causality != Causality::Input {
            return Err(StepError::Name(format!(
                "\"{name}\": variable \"{}\" of FMU \"{}\" ({}) is not an input (causality {}); \
                 parameters are given before initialize()",
                var.name, spec.name, spec.model.model_name, var.causality
            )));
        }
        let value = match (var.var_type, value) {
            (VarType::Real, Value::Real(x)) => Value::Real(x),
            (VarType::Real, Value::Integer(i)) => Value::Real(f64::from(i)),
            (VarType::Integer | VarType::Enumeration, Value::Integer(i)) => Value::Integer(i),
            (VarType::Boolean, Value::Boolean(b)) => Value::Boolean(b),
            (VarType::String, Value::String(s)) if !s.contains('\0') => Value::String(s),
            (t, v) => {
                return Err(StepError::Name(format!(
                    "\"{name}\": input \"{}\" of FMU \"{}\" is {t}, the value given is {v:?}",
                    var.name, spec.name
                )))
            }
        };
        if let Some(h) = self.held.iter_mut().find(|h| h.at == at) {
            h.value = value;
            return Ok(());
        }
        // The link of a connected input: links[fmu] lists the FMU's incoming connections
        // in the plan's order.
        let connection = plan
            .connections
            .iter()
            .filter(|c| c.to.fmu == at.fmu)
            .position(|c| c.to == at);
        let target = match connection {
            Some(j) => match self.system.links[at.fmu][j] {
                Link::Real { to, .. } => Target::Real(to),
                Link::Int { to, .. } => Target::Int(to),
                Link::Bool { to, .. } => Target::Bool(to),
            },
            None => Target::Free(var.value_reference, var.var_type),
        };
        self.held.push(Held { at, target, value });
        Ok(())
    }

    /// Stop holding `name`: a connected input takes its connection's value again from the
    /// next step. Refused for a name that is not held.
    pub fn release(&mut self, name: &str) -> Result<(), StepError> {
        let at = self.resolve(name)?;
        let before = self.held.len();
        self.held.retain(|h| h.at != at);
        if self.held.len() == before {
            return Err(StepError::Name(format!("\"{name}\" is not held by set()")));
        }
        Ok(())
    }

    /// The current value of any variable `"<fmu>.<variable>"` (fmi2Get* on its FMU), or
    /// `"time"`. Needs an initialized run.
    pub fn get(&mut self, name: &str) -> Result<Value, StepError> {
        let Some(running) = &self.running else {
            return Err(StepError::State(format!(
                "get(\"{name}\"): not initialized (call initialize() first)"
            )));
        };
        if name == "time" {
            return Ok(Value::Real(running.time));
        }
        let t = running.time;
        let at = self.resolve(name)?;
        let plan = &self.system.plan;
        let var = &plan.fmus[at.fmu].model.variables[at.var];
        let vr = [var.value_reference];
        let f = &mut self.system.fmus[at.fmu];
        let fail = |status: Status| {
            StepError::Fmi(Error::Fmi {
                fmu: f.name.clone(),
                call: "fmi2Get* (get)",
                time: t,
                status,
            })
        };
        Ok(match var.var_type {
            VarType::Real => {
                let mut x = [0.0];
                f.instance.get_real(&vr, &mut x).map_err(fail)?;
                Value::Real(x[0])
            }
            VarType::Integer | VarType::Enumeration => {
                let mut x = [0];
                f.instance.get_integer(&vr, &mut x).map_err(fail)?;
                Value::Integer(x[0])
            }
            VarType::Boolean => {
                let mut x = [0];
                f.instance.get_boolean(&vr, &mut x).map_err(fail)?;
                Value::Boolean(x[0] != 0)
            }
            VarType::String => {
                let s = f.instance.get_string(&vr).map_err(fail)?;
                Value::String(s.into_iter().next().unwrap_or_default())
            }
        })
    }

    /// Start a run: what [`System::run`] does before its first macro step, with the held
    /// inputs applied in initialization mode. A run being stepped is terminated first.
    pub fn initialize(&mut self) -> Result<(), StepError> {
        if self.running.is_some() {
            self.terminate_fmus()?;
            self.running = None;
        }
        if let Some(f) = self.system.fmus.iter().find(|f| f.instance.is_fatal()) {
            return Err(StepError::Fmi(Error::Unusable {
                fmu: f.name.clone(),
            }));
        }
        let mut initialized = false;
        match self.initialize_inner(&mut initialized) {
            Ok(running) => {
                self.running = Some(running);
                Ok(())
            }
            Err(e) => {
                self.after_failure(&e, initialized);
                Err(StepError::Fmi(e))
            }
        }
    }

    fn initialize_inner(&mut self, initialized: &mut bool) -> Result<Running, Error> {
        let sys = &mut self.system;
        if sys.used {
            sys.reset()?;
        }
        sys.used = true;
        let e = sys.plan.experiment.clone();
        let stop = e.start + e.n_steps() as f64 * e.step;
        let mut recorder = MemoryRecorder::default();
        recorder.begin(&sys.columns(), 1)?;
        sys.set_parameters()?;
        for f in &mut sys.fmus {
            f.instance
                .setup_experiment(e.tolerance, e.start, Some(stop))
                .map_err(fmi_err(f, "fmi2SetupExperiment", e.start))?;
            f.instance.enter_initialization_mode().map_err(fmi_err(
                f,
                "fmi2EnterInitializationMode",
                e.start,
            ))?;
        }
        let n = sys.fmus.len();
        for i in 0..n {
            let earlier: Vec<Link> = sys.links[i]
                .iter()
                .copied()
                .filter(|l| match *l {
                    Link::Real { src, .. } | Link::Int { src, .. } | Link::Bool { src, .. } => {
                        src < i
                    }
                })
                .collect();
            if !earlier.is_empty() {
                System::propagate(&mut sys.io, &earlier, i);
                let io = &sys.io[i];
                let f = &mut sys.fmus[i];
                for l in &earlier {
                    // A held input is set below instead.
                    let target = match *l {
                        Link::Real { to, .. } => Target::Real(to),
                        Link::Int { to, .. } => Target::Int(to),
                        Link::Bool { to, .. } => Target::Bool(to),
                    };
                    if self
                        .held
                        .iter()
                        .any(|h| h.at.fmu == i && h.target == target)
                    {
                        continue;
                    }
                    let r = match *l {
                        Link::Real { to, .. } => f
                            .instance
                            .set_real(&io.in_real_vr[to..=to], &io.in_real[to..=to]),
                        Link::Int { to, .. } => f
                            .instance
                            .set_integer(&io.in_int_vr[to..=to], &io.in_int[to..=to]),
                        Link::Bool { to, .. } => f
                            .instance
                            .set_boolean(&io.in_bool_vr[to..=to], &io.in_bool[to..=to]),
                    };
                    r.map_err(fmi_err(f, "fmi2Set* (initialization)", e.start))?;
                }
            }
            set_held_now(sys, &self.held, i, e.start)?;
            System::get_outputs(&mut sys.fmus[i], &mut sys.io[i], e.start)?;
        }
        for f in &mut sys.fmus {
            f.instance.exit_initialization_mode().map_err(fmi_err(
                f,
                "fmi2ExitInitializationMode",
                e.start,
            ))?;
        }
        *initialized = true;
        for i in 0..n {
            System::get_outputs(&mut sys.fmus[i], &mut sys.io[i], e.start)?;
        }
        sys.push_row(e.start, &mut recorder)?;
        Ok(Running {
            time: e.start,
            anchor: e.start,
            k: 0,
            stop,
            recorder,
        })
    }

    /// One macro step of `h` seconds from the current time (see the module docs).
    pub fn step(&mut self, h: f64) -> Result<(), StepError> {
        let plan_step = self.system.plan.experiment.step;
        let Some(running) = &self.running else {
            return Err(StepError::State(
                "step(): not initialized (call initialize() first)".into(),
            ));
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::State(format!(
                "step({h}): the step must be positive and finite"
            )));
        }
        let t = running.time;
        let (anchor, k, next) = if h == plan_step {
            let k = running.k + 1;
            (running.anchor, k, running.anchor + k as f64 * plan_step)
        } else {
            (t + h, 0, t + h)
        };
        if next > running.stop + 1e-9 * plan_step {
            return Err(StepError::State(format!(
                "step({h}) at t = {t} would pass the stop time {} the FMUs were set up with \
                 (give a later stop to the run)",
                running.stop
            )));
        }
        if let Err(e) = self.step_inner(t, h, next) {
            self.after_failure(&e, true);
            return Err(StepError::Fmi(e));
        }
        let running = self.running.as_mut().expect("checked above");
        running.time = next;
        running.anchor = anchor;
        running.k = k;
        Ok(())
    }

    fn step_inner(&mut self, t: f64, h: f64, next: f64) -> Result<(), Error> {
        let sys = &mut self.system;
        let n = sys.fmus.len();
        for i in 0..n {
            System::propagate(&mut sys.io, &sys.links[i], i);
            for held in self.held.iter().filter(|h| h.at.fmu == i) {
                let io = &mut sys.io[i];
                match (held.target, &held.value) {
                    (Target::Real(to), Value::Real(x)) => io.in_real[to] = *x,
                    (Target::Int(to), Value::Integer(x)) => io.in_int[to] = *x,
                    (Target::Bool(to), Value::Boolean(x)) => io.in_bool[to] = *x as i32,
                    _ => {}
                }
            }
            let f = &mut sys.fmus[i];
            System::set_inputs(f, &sys.io[i], t)?;
            set_held_free(f, &self.held, i, t)?;
            f.instance
                .do_step(t, h, true)
                .map_err(fmi_err(f, "fmi2DoStep", t))?;
            System::get_outputs(f, &mut sys.io[i], next)?;
        }
        let running = self.running.as_mut().expect("stepping a running system");
        sys.push_row(next, &mut running.recorder)
    }

    /// Steps of the plan's size until `t` (the last one shorter if `t` is not a
    /// communication point of the plan's grid).
    pub fn step_until(&mut self, t: f64) -> Result<(), StepError> {
        self.step_until_at_most(t, usize::MAX).map(|_| ())
    }

    /// [`Stepper::step_until`], but at most `max_steps` steps; returns whether `t` is
    /// reached. The steps are those `step_until` takes, so a caller that resumes after
    /// each call (to check for Ctrl-C, say) gets the same run bit for bit.
    pub fn step_until_at_most(&mut self, t: f64, max_steps: usize) -> Result<bool, StepError> {
        let Some(running) = &self.running else {
            return Err(StepError::State(
                "step_until(): not initialized (call initialize() first)".into(),
            ));
        };
        if !t.is_finite() || t < running.time {
            return Err(StepError::State(format!(
                "step_until({t}): the time must be finite and not before the current time {}",
                running.time
            )));
        }
        let h = self.system.plan.experiment.step;
        let eps = 1e-9 * h;
        for _ in 0..max_steps {
            let r = self.running.as_ref().expect("running while stepping");
            let next = r.anchor + (r.k + 1) as f64 * h;
            if next <= t + eps {
                self.step(h)?;
            } else if t - r.time > eps {
                self.step(t - r.time)?;
            } else {
                return Ok(true);
            }
        }
        let r = self.running.as_ref().expect("running while stepping");
        Ok(t - r.time <= eps)
    }

    /// End the run: fmi2Terminate on every FMU (the first failure is returned), the held
    /// inputs released. The recorded rows are returned.
    pub fn terminate(&mut self) -> Result<Table, StepError> {
        self.held.clear();
        let Some(running) = self.running.take() else {
            return Ok(Table::default());
        };
        self.terminate_fmus()?;
        Ok(running.recorder.table)
    }

    fn terminate_fmus(&mut self) -> Result<(), StepError> {
        let stop = self.time().unwrap_or(self.system.plan.experiment.start);
        let mut terminated = Ok(());
        for f in &mut self.system.fmus {
            if let Err(error) = f
                .instance
                .terminate()
                .map_err(fmi_err(f, "fmi2Terminate", stop))
            {
                if terminated.is_ok() {
                    terminated = Err(StepError::Fmi(error));
                }
            }
        }
        terminated
    }

    /// As [`System::run_with`] leaves the FMUs after a failure.
    /// The held inputs are released: the run is over.
    fn after_failure(&mut self, error: &Error, initialized: bool) {
        self.running = None;
        self.held.clear();
        let (failed, status) = match error {
            Error::Fmi { fmu, status, .. } => (Some(fmu.as_str()), Some(*status)),
            _ => (None, None),
        };
        for f in &mut self.system.fmus {
            let this = failed == Some(f.name.as_str());
            if this && status == Some(Status::Fatal) {
                f.instance.mark_fatal();
                continue;
            }
            if this && status == Some(Status::Error) {
                continue;
            }
            if initialized {
                if let Err(s) = f.instance.terminate() {
                    log::warn!(target: f.name.as_str(), "fmi2Terminate after the failure returned {s}");
                    if s == Status::Fatal {
                        f.instance.mark_fatal();
                    }
                }
            }
        }
    }
}

/// In initialization mode: every held input of FMU `i` (connected or free) set now.
fn set_held_now(sys: &mut System, held: &[Held], i: usize, t: f64) -> Result<(), Error> {
    let vrs: Vec<(u32, &Value)> = held
        .iter()
        .filter(|h| h.at.fmu == i)
        .map(|h| {
            (
                sys.plan.fmus[i].model.variables[h.at.var].value_reference,
                &h.value,
            )
        })
        .collect();
    let f = &mut sys.fmus[i];
    for (vr, value) in vrs {
        set_one(f, vr, value, t, "fmi2Set* (initialization, held input)")?;
    }
    Ok(())
}

/// Before a step: the held free inputs of FMU `i`.
fn set_held_free(f: &mut super::Fmu, held: &[Held], i: usize, t: f64) -> Result<(), Error> {
    for h in held.iter().filter(|h| h.at.fmu == i) {
        if let Target::Free(vr, _) = h.target {
            set_one(f, vr, &h.value, t, "fmi2Set* (held input)")?;
        }
    }
    Ok(())
}

fn set_one(
    f: &mut super::Fmu,
    vr: u32,
    value: &Value,
    t: f64,
    call: &'static str,
) -> Result<(), Error> {
    let vr = [vr];
    let r = match value {
        Value::Real(x) => f.instance.set_real(&vr, &[*x]),
        Value::Integer(x) => f.instance.set_integer(&vr, &[*x]),
        Value::Boolean(b) => f.instance.set_boolean(&vr, &[*b as i32]),
        Value::String(s) => match CString::new(s.as_str()) {
            Ok(c) => f.instance.set_string(&vr, &[c]),
            Err(_) => Err(Status::Invalid(-1)),
        },
    };
    r.map_err(fmi_err(f, call, t))
}
