//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a [`Model`].
//! Safe Rust; `api.rs` converts the C arguments and calls these methods.

use crate::logger::Logger;
use crate::model::{
    Causality, Environment, Model, Report, VarInfo, VarTable, VarType, Variability,
};
use crate::state::{self, StateError, StateReader, StateWriter};
use crate::Status;
use std::ffi::{c_char, CString};

/// The states of the FMI 2.0 CS state machine (stepInProgress never occurs:
/// fmi2DoStep always completes synchronously).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum MachineState {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepFailed = 8,
    StepCanceled = 16,
    Terminated = 32,
    Error = 64,
    Fatal = 128,
}

impl MachineState {
    fn from_u8(b: u8) -> Option<Self> {
        use MachineState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .into_iter()
        .find(|s| *s as u8 == b)
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::InitializationMode => "InitializationMode",
            Self::StepComplete => "StepComplete",
            Self::StepFailed => "StepFailed",
            Self::StepCanceled => "StepCanceled",
            Self::Terminated => "Terminated",
            Self::Error => "Error",
            Self::Fatal => "Fatal",
        }
    }
}

/// Sets of states in which a function may be called (FMI 2.0, section 4.2.4).
pub mod allowed {
    use super::MachineState::*;
    const fn m(s: super::MachineState) -> u8 {
        s as u8
    }
    pub const INSTANTIATED: u8 = m(Instantiated);
    pub const INIT: u8 = m(InitializationMode);
    pub const STEP_COMPLETE: u8 = m(StepComplete);
    pub const SLAVE: u8 = m(StepComplete) | m(StepFailed) | m(StepCanceled);
    /// Getters: initialization mode onwards, including Terminated and Error.
    pub const GET: u8 = INIT | SLAVE | m(Terminated) | m(Error);
    /// Setters: before and during initialization, and between steps.
    pub const SET: u8 = INSTANTIATED | INIT | STEP_COMPLETE;
    /// fmi2Reset, fmi2FreeInstance, fmi2SetDebugLogging, the FMU-state functions.
    pub const ANY_BUT_FATAL: u8 = INSTANTIATED | GET;
    pub const TERMINATE: u8 = SLAVE;
    pub const STATUS: u8 = SLAVE | m(Terminated);
    /// fmi2GetRealOutputDerivatives: after initialization only.
    pub const AFTER_INIT: u8 = SLAVE | m(Terminated) | m(Error);
}

/// Everything a saved FMU state must restore.
#[derive(Clone)]
pub struct Core<M: Model> {
    /// The FMU's variables, owned by the layer.
    pub vars: M::Vars,
    /// What the model derived from the parameters, and its dynamic state.
    pub model: M,
    /// Whether `model` was prepared from `vars` (at the last initialization).
    pub prepared: bool,
    pub time: f64,
    pub state: MachineState,
    pub outputs_stale: bool,
    pub env: Environment,
}

impl<M: Model> Core<M> {
    /// A freshly instantiated FMU in `env`: the variables at their starts.
    fn instantiated(env: Environment) -> Self {
        Core {
            vars: M::Vars::default(),
            model: M::default(),
            prepared: false,
            time: env.start_time,
            state: MachineState::Instantiated,
            outputs_stale: true,
            env,
        }
    }
}

/// Whether the model was prepared and started in `state` (an error state may
/// come from either side of initialization).
fn past_initialization(state: MachineState) -> bool {
    use MachineState::*;
    matches!(state, StepComplete | StepFailed | StepCanceled | Terminated)
}

impl<M: Model> Core<M> {
    /// Prepares the model from the variables and starts it.
    fn initialize(&mut self, report: &mut dyn Report) -> Result<(), String> {
        self.prepared = false;
        self.model.prepare(&self.vars, &self.env)?;
        self.model.start(&mut self.vars, &self.env, report)?;
        self.prepared = true;
        Ok(())
    }
}

/// An FMU state handed to the master by fmi2GetFMUstate. `repr(C)` with the tag
/// first: the tag is read before anything else to refuse another model's state,
/// so its offset must not depend on the model.
#[repr(C)]
pub struct Snapshot<M: Model> {
    tag: u64,
    core: Core<M>,
}

/// The GUID and the variable layout: two builds of one FMU with different
/// variables, loaded in one process, do not take each other's states either.
fn model_tag<M: Model>() -> u64 {
    let v = <M::Vars as VarTable>::GUID.as_bytes();
    state::fnv1a(v) ^ <M::Vars as VarTable>::LAYOUT_HASH
}

/// Checks a restored time and experiment as fmi2SetupExperiment and
/// fmi2DoStep would have: finite start, positive finite tolerance, stop not
/// before start, and the time finite and within [start, stop].
fn check_restored_time(time: f64, env: &Environment) -> Result<(), String> {
    use crate::file_param::number as n;
    let start = env.start_time;
    if !start.is_finite() {
        return Err(format!("startTime {} is not finite", n(start)));
    }
    if let Some(t) = env.tolerance {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!("tolerance {} must be positive and finite", n(t)));
        }
    }
    if let Some(stop) = env.stop_time {
        if !(stop >= start) {
            return Err(format!(
                "stopTime {} is before startTime {}",
                n(stop),
                n(start)
            ));
        }
    }
    if !time.is_finite() {
        return Err(format!("time {} is not finite", n(time)));
    }
    let slack = |x: f64| 1e-9 * x.abs().max(1.0);
    if time < start - slack(start) {
        return Err(format!("time {} is before startTime {}", n(time), n(start)));
    }
    if let Some(stop) = env.stop_time {
        if time > stop + slack(stop) {
            return Err(format!("time {} is after stopTime {}", n(time), n(stop)));
        }
    }
    Ok(())
}

/// The value reference the FMI 3.0 modelDescription gives the independent
/// variable `time`: one past the largest of the table.
pub fn independent_value_reference<V: VarTable>() -> u32 {
    V::variables()
        .iter()
        .map(|v| v.vr.saturating_add(1))
        .max()
        .unwrap_or(0)
}

pub use crate::model::parameter_out_of_range;

/// Which standard's functions drive an instance: the names its messages give.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Api {
    Fmi2,
    Fmi3,
}

impl Api {
    /// The name under which this standard calls `fmi2_name`'s operation (the
    /// state machine's methods are written with the FMI 2.0 names).
    pub fn name(self, fmi2_name: &str) -> std::borrow::Cow<'_, str> {
        if self == Api::Fmi2 {
            return fmi2_name.into();
        }
        let renamed = match fmi2_name {
            "fmi2Instantiate" => "fmi3InstantiateCoSimulation",
            "fmi2SetupExperiment" => "fmi3EnterInitializationMode",
            "fmi2GetReal" => "fmi3GetFloat64",
            "fmi2SetReal" => "fmi3SetFloat64",
            "fmi2GetInteger" => "fmi3GetInt32",
            "fmi2SetInteger" => "fmi3SetInt32",
            "fmi2GetFMUstate" => "fmi3GetFMUState",
            "fmi2SetFMUstate" => "fmi3SetFMUState",
            "fmi2FreeFMUstate" => "fmi3FreeFMUState",
            "fmi2SerializedFMUstateSize" => "fmi3SerializedFMUStateSize",
            "fmi2SerializeFMUstate" => "fmi3SerializeFMUState",
            "fmi2DeSerializeFMUstate" => "fmi3DeserializeFMUState",
            other => match other.strip_prefix("fmi2") {
                Some(rest) => return format!("fmi3{rest}").into(),
                None => other,
            },
        };
        renamed.into()
    }
}

pub struct Instance<M: Model> {
    core: Core<M>,
    api: Api,
    /// The value reference of FMI 3.0's independent variable `time` (one past
    /// the largest of the table, as the generated FMI 3.0 modelDescription
    /// numbers it); none for FMI 2.0, which has no such variable.
    independent_vr: Option<u32>,
    pub(crate) logger: Logger,
    /// fmi2GetString results, valid until the next call.
    strings: Vec<CString>,
}

struct Reporter<'a> {
    logger: &'a Logger,
    status: Status,
}

impl Report for Reporter<'_> {
    fn warning(&mut self, message: &str) {
        self.status = self.status.max(Status::Warning);
        self.logger
            .log(Status::Warning, "logStatusWarning", message);
    }
    fn event(&mut self, message: &str) {
        self.logger.log(Status::Ok, "logEvents", message);
    }
    fn events_enabled(&self) -> bool {
        self.logger.enabled("logEvents")
    }
}

fn settable(info: &VarInfo, st: MachineState) -> bool {
    use Causality::*;
    match st {
        MachineState::Instantiated | MachineState::InitializationMode => {
            info.variability != Variability::Constant && matches!(info.causality, Parameter | Input)
        }
        MachineState::StepComplete => {
            info.causality == Input
                || (info.causality == Parameter && info.variability == Variability::Tunable)
        }
        _ => false,
    }
}

impl<M: Model> Instance<M> {
    pub fn new(env: Environment, logger: Logger) -> Self {
        Self::with_api(env, logger, Api::Fmi2)
    }

    /// An instance driven through `api`'s functions.
    pub fn with_api(env: Environment, logger: Logger, api: Api) -> Self {
        Self {
            core: Core::instantiated(env),
            api,
            independent_vr: (api == Api::Fmi3).then(independent_value_reference::<M::Vars>),
            logger,
            strings: Vec::new(),
        }
    }

    pub fn machine_state(&self) -> MachineState {
        self.core.state
    }
    pub fn time(&self) -> f64 {
        self.core.time
    }
    /// The model, as last prepared (its default before initialization).
    pub fn model(&self) -> &M {
        &self.core.model
    }
    /// The FMU's variables as the master sees them.
    pub fn vars(&self) -> &M::Vars {
        &self.core.vars
    }
    pub fn api(&self) -> Api {
        self.api
    }

    pub fn error(&self, func: &str, message: &str) -> Status {
        self.logger.log(
            Status::Error,
            "logStatusError",
            &format!("{}: {message}", self.api.name(func)),
        );
        Status::Error
    }

    fn calls(&self, f: impl FnOnce() -> String) {
        if self.logger.calls_enabled() {
            self.logger.log(Status::Ok, "logCalls", &f());
        }
    }

    /// Refuses a call in a state where the standard does not allow it.
    pub fn check(&self, func: &str, allowed: u8) -> Result<(), Status> {
        if self.core.state as u8 & allowed != 0 {
            Ok(())
        } else {
            Err(self.error(func, &format!("not allowed in state {}", self.state_name())))
        }
    }

    /// The machine state under the name its standard gives it (FMI 3.0 calls
    /// FMI 2.0's StepComplete "Step Mode").
    pub fn state_name(&self) -> &'static str {
        match (self.api, self.core.state) {
            (Api::Fmi3, MachineState::StepComplete) => "StepMode",
            (_, s) => s.name(),
        }
    }

    pub fn set_fatal(&mut self, func: &str, what: &str) {
        self.core.state = MachineState::Fatal;
        self.logger.log_always(
            Status::Fatal,
            "logStatusError",
            &format!("{}: internal error: {what}", self.api.name(func)),
        );
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.check("fmi2SetDebugLogging", allowed::ANY_BUT_FATAL) {
            return s;
        }
        match self.logger.set(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.error("fmi2SetDebugLogging", &e),
        }
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.check(F, allowed::INSTANTIATED) {
            return s;
        }
        self.calls(|| {
            format!("{F}(tolerance={tolerance:?}, startTime={start}, stopTime={stop:?})")
        });
        if !start.is_finite() {
            return self.error(F, &format!("startTime {start} is not finite"));
        }
        if let Some(t) = tolerance {
            if !(t > 0.0 && t.is_finite()) {
                return self.error(F, &format!("tolerance {t} must be positive and finite"));
            }
        }
        if let Some(s) = stop {
            if !(s >= start) {
                return self.error(F, &format!("stopTime {s} is before startTime {start}"));
            }
        }
        self.core.env.tolerance = tolerance;
        self.core.env.start_time = start;
        self.core.env.stop_time = stop;
        self.core.time = start;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2EnterInitializationMode", allowed::INSTANTIATED) {
            return s;
        }
        self.calls(|| "fmi2EnterInitializationMode".into());
        self.core.state = MachineState::InitializationMode;
        self.core.outputs_stale = true;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.check(F, allowed::INIT) {
            return s;
        }
        self.calls(|| F.into());
        let mut rep = Reporter {
            logger: &self.logger,
            status: Status::Ok,
        };
        match self.core.initialize(&mut rep) {
            Ok(()) => {
                let status = rep.status;
                self.core.state = MachineState::StepComplete;
                self.core.time = self.core.env.start_time;
                self.core.outputs_stale = false;
                status
            }
            Err(e) => {
                self.core.state = MachineState::Error;
                self.error(F, &e)
            }
        }
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Terminate", allowed::TERMINATE) {
            return s;
        }
        self.calls(|| "fmi2Terminate".into());
        self.core.state = MachineState::Terminated;
        Status::Ok
    }

    /// Back to the state right after fmi2Instantiate: start values and start time.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Reset", allowed::ANY_BUT_FATAL) {
            return s;
        }
        self.calls(|| "fmi2Reset".into());
        let env = Environment {
            instance_name: self.core.env.instance_name.clone(),
            resource_dir: self.core.env.resource_dir.clone(),
            ..Environment::default()
        };
        self.core = Core::instantiated(env);
        Status::Ok
    }

    /// Brings the outputs up to date before a getter reads them.
    fn refresh(&mut self, func: &str) -> Result<Status, Status> {
        if !self.core.outputs_stale {
            return Ok(Status::Ok);
        }
        let mut rep = Reporter {
            logger: &self.logger,
            status: Status::Ok,
        };
        if self.core.state == MachineState::InitializationMode {
            if let Err(e) = self.core.initialize(&mut rep) {
                let e = format!("outputs cannot be computed from the current parameters: {e}");
                return Err(self.error(func, &e));
            }
        } else if self.core.state == MachineState::StepComplete {
            let Core { vars, model, .. } = &mut self.core;
            model.update_outputs(vars, &mut rep);
        }
        self.core.outputs_stale = false;
        Ok(rep.status)
    }

    /// A get or set of a type this FMU has no variable of (FMI 3.0's Float32,
    /// Int8, ..., Binary, Clock): refused for every reference with what it is;
    /// no reference is no error, in a state where the call is allowed.
    pub fn refuse_absent_type(
        &self,
        func: &str,
        allowed: u8,
        vrs: &[u32],
        type_name: &str,
    ) -> Status {
        if let Err(s) = self.check(func, allowed) {
            return s;
        }
        let Some(vr) = vrs.first() else {
            return Status::Ok;
        };
        let what = match <M::Vars as VarTable>::info(*vr) {
            Some(i) => format!("value reference {vr} is {} of type {:?}", i.name, i.ty),
            None if Some(*vr) == self.independent_vr => {
                format!("value reference {vr} is time, of type Float64")
            }
            None => format!("unknown value reference {vr}"),
        };
        self.error(
            func,
            &format!("{what}, not {type_name}: this FMU has no {type_name} variables"),
        )
    }

    /// Whether a call for `requested` serves a variable of type `var`: its own
    /// type, and in FMI 2.0 an Enumeration through the Integer functions.
    fn serves(&self, requested: VarType, var: VarType) -> bool {
        requested == var
            || (self.api == Api::Fmi2
                && requested == VarType::Integer
                && var == VarType::Enumeration)
    }

    fn lookup(&self, func: &str, vr: u32, ty: VarType) -> Result<&'static VarInfo, Status> {
        match <M::Vars as VarTable>::info(vr) {
            None => Err(self.error(func, &format!("unknown value reference {vr}"))),
            Some(i) if !self.serves(ty, i.ty) => Err(self.error(
                func,
                &format!(
                    "value reference {vr} is {} of type {:?}, not {ty:?}",
                    i.name, i.ty
                ),
            )),
            Some(i) => Ok(i),
        }
    }

    fn get<T>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&M::Vars, u32) -> Option<T>,
    ) -> Status {
        if let Err(s) = self.check(func, allowed::GET) {
            return s;
        }
        let status = match self.refresh(func) {
            Ok(s) => s,
            Err(s) => return s,
        };
        // Every reference first, so that a refused call leaves `out` as it was.
        for vr in vrs {
            if ty == VarType::Real && Some(*vr) == self.independent_vr {
                continue;
            }
            if let Err(s) = self.lookup(func, *vr, ty) {
                return s;
            }
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            match read(&self.core.vars, *vr) {
                Some(v) => *o = v,
                None => {
                    return self.error(func, &format!("value reference {vr} has no {ty:?} value"))
                }
            }
        }
        status
    }

    /// Checks every value reference first, and every parameter's and input's
    /// value against its XML (finite for a Real, within `min` and `max`;
    /// `number` gives a Real's or Integer's value, `None` for other types), so
    /// that a refused call changes nothing.
    fn set<T: Copy + std::fmt::Debug>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        values: &[T],
        number: impl Fn(T) -> Option<f64>,
        write: impl Fn(&mut M::Vars, u32, T) -> bool,
    ) -> Status {
        if let Err(s) = self.check(func, allowed::SET) {
            return s;
        }
        for (vr, value) in vrs.iter().zip(values) {
            let info = match self.lookup(func, *vr, ty) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if !settable(info, self.core.state) {
                return self.error(
                    func,
                    &format!(
                        "{} ({:?}, {:?}) cannot be set in state {}",
                        info.name,
                        info.causality,
                        info.variability,
                        self.state_name()
                    ),
                );
            }
            if let Some(why) = number(*value).and_then(|x| info.out_of_range(x)) {
                return self.error(func, &why);
            }
        }
        self.calls(|| format!("{func}(vr={vrs:?}, value={values:?})"));
        for (vr, v) in vrs.iter().zip(values) {
            write(&mut self.core.vars, *vr, *v);
        }
        self.core.outputs_stale = true;
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        let (time, independent) = (self.core.time, self.independent_vr);
        self.get("fmi2GetReal", VarType::Real, vrs, out, move |v, r| {
            if Some(r) == independent {
                Some(time)
            } else {
                v.get_real(r)
            }
        })
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get("fmi2GetInteger", VarType::Integer, vrs, out, |v, r| {
            v.get_integer(r)
        })
    }
    /// FMI 3.0's fmi3GetInt64: the Enumerations.
    pub fn get_enumeration(&mut self, vrs: &[u32], out: &mut [i64]) -> Status {
        self.get("fmi3GetInt64", VarType::Enumeration, vrs, out, |v, r| {
            v.get_integer(r).map(i64::from)
        })
    }
    /// Into `bool` or the C Boolean (`api::CBoolean`).
    pub fn get_boolean<B: From<bool>>(&mut self, vrs: &[u32], out: &mut [B]) -> Status {
        self.get("fmi2GetBoolean", VarType::Boolean, vrs, out, |v, r| {
            v.get_boolean(r).map(B::from)
        })
    }
    /// Writes pointers to NUL-terminated copies that stay valid until the next call.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Status {
        const F: &str = "fmi2GetString";
        let mut values: Vec<String> = vec![String::new(); vrs.len()];
        let status = self.get(F, VarType::String, vrs, &mut values, |v, r| {
            v.get_string(r).map(str::to_owned)
        });
        if status > Status::Warning {
            return status;
        }
        self.strings = values
            .into_iter()
            .map(|s| CString::new(s.replace('\0', " ")).unwrap_or_default())
            .collect();
        for (o, s) in out.iter_mut().zip(&self.strings) {
            *o = s.as_ptr();
        }
        status
    }
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set(
            "fmi2SetReal",
            VarType::Real,
            vrs,
            values,
            Some,
            |v, r, x| v.set_real(r, x),
        )
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set(
            "fmi2SetInteger",
            VarType::Integer,
            vrs,
            values,
            |x| Some(f64::from(x)),
            |v, r, x| v.set_integer(r, x),
        )
    }
    /// FMI 3.0's fmi3SetInt64: the Enumerations, each within the range of its
    /// items (checked before it is narrowed to the `i32` that holds it).
    pub fn set_enumeration(&mut self, vrs: &[u32], values: &[i64]) -> Status {
        self.set(
            "fmi3SetInt64",
            VarType::Enumeration,
            vrs,
            values,
            |x| Some(x as f64),
            |v, r, x| v.set_integer(r, x as i32),
        )
    }
    /// From `bool` or the C Boolean (`api::CBoolean`).
    pub fn set_boolean<B>(&mut self, vrs: &[u32], values: &[B]) -> Status
    where
        B: Copy + std::fmt::Debug + Into<bool>,
    {
        self.set(
            "fmi2SetBoolean",
            VarType::Boolean,
            vrs,
            values,
            |_| None,
            |v, r, x| v.set_boolean(r, x.into()),
        )
    }
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        self.set(
            "fmi2SetString",
            VarType::String,
            vrs,
            values,
            |_| None,
            |v, r, x| v.set_string(r, x),
        )
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.check(F, allowed::STEP_COMPLETE) {
            return s;
        }
        self.calls(|| format!("{F}(currentCommunicationPoint={t}, communicationStepSize={h})"));
        if !t.is_finite() || !h.is_finite() {
            return self.error(F, &format!("non-finite arguments t = {t}, h = {h}"));
        }
        if h <= 0.0 {
            return self.error(
                F,
                &format!("communicationStepSize must be positive, got {h}"),
            );
        }
        let now = self.core.time;
        if (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return self.error(
                F,
                &format!("currentCommunicationPoint {t} differs from the FMU's time {now}"),
            );
        }
        if let Some(stop) = self.core.env.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return self.error(
                    F,
                    &format!("the step to {} goes past stopTime {stop}", t + h),
                );
            }
        }
        let mut rep = Reporter {
            logger: &self.logger,
            status: Status::Ok,
        };
        let Core { vars, model, .. } = &mut self.core;
        match model.do_step(vars, t, h, &mut rep) {
            Ok(()) => {
                let status = rep.status;
                self.core.time = t + h;
                self.core.outputs_stale = false;
                status
            }
            Err(e) => {
                self.core.state = MachineState::Error;
                self.error(F, &format!("step from t = {t} s: {e}"))
            }
        }
    }

    pub fn last_successful_time(&self) -> Result<f64, Status> {
        self.check("fmi2GetRealStatus", allowed::STATUS)?;
        Ok(self.core.time)
    }

    pub fn terminated_status(&self) -> Result<bool, Status> {
        self.check("fmi2GetBooleanStatus", allowed::STATUS)?;
        Ok(false)
    }

    pub fn get_fmu_state(&self) -> Result<Box<Snapshot<M>>, Status> {
        self.check("fmi2GetFMUstate", allowed::ANY_BUT_FATAL)?;
        Ok(Box::new(Snapshot {
            tag: model_tag::<M>(),
            core: self.core.clone(),
        }))
    }

    /// Reuses an existing snapshot's storage (fmi2GetFMUstate with *FMUstate != NULL).
    pub fn update_fmu_state(&self, snap: &mut Snapshot<M>) -> Status {
        if let Err(s) = self.check("fmi2GetFMUstate", allowed::ANY_BUT_FATAL) {
            return s;
        }
        if snap.tag != model_tag::<M>() {
            return self.error("fmi2GetFMUstate", "the FMUstate belongs to another model");
        }
        snap.core.clone_from(&self.core);
        Status::Ok
    }

    pub fn set_fmu_state(&mut self, snap: &Snapshot<M>) -> Status {
        if let Err(s) = self.check("fmi2SetFMUstate", allowed::ANY_BUT_FATAL) {
            return s;
        }
        if snap.tag != model_tag::<M>() {
            return self.error("fmi2SetFMUstate", "the FMUstate belongs to another model");
        }
        self.calls(|| format!("fmi2SetFMUstate(time={})", snap.core.time));
        self.core.clone_from(&snap.core);
        Status::Ok
    }

    pub fn check_snapshot(&self, func: &str, snap: &Snapshot<M>) -> Result<(), Status> {
        self.check(func, allowed::ANY_BUT_FATAL)?;
        if snap.tag != model_tag::<M>() {
            return Err(self.error(func, "the FMUstate belongs to another model"));
        }
        Ok(())
    }

    pub fn serialize(snap: &Snapshot<M>) -> Vec<u8> {
        let c = &snap.core;
        let mut w = StateWriter::default();
        w.f64(&c.time);
        w.u64(c.state as u8 as u64);
        w.bool(&c.outputs_stale);
        w.f64(&c.env.start_time);
        w.bool(&c.env.stop_time.is_some());
        w.f64(&c.env.stop_time.unwrap_or(0.0));
        w.bool(&c.env.tolerance.is_some());
        w.f64(&c.env.tolerance.unwrap_or(0.0));
        c.vars.save(&mut w);
        // Before initialization ends the model is prepared again anyway (at the
        // next read of an output or at fmi2ExitInitializationMode), and the
        // variables may meanwhile hold parameters it would refuse.
        let prepared = c.prepared && past_initialization(c.state);
        w.bool(&prepared);
        if prepared {
            crate::model::ModelState::save(&c.model.state(), &mut w);
        }
        state::frame(
            <M::Vars as VarTable>::GUID,
            <M::Vars as VarTable>::LAYOUT_HASH,
            &w.into_bytes(),
        )
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<Box<Snapshot<M>>, Status> {
        const F: &str = "fmi2DeSerializeFMUstate";
        self.check(F, allowed::ANY_BUT_FATAL)?;
        let parse = || -> Result<Core<M>, StateError> {
            let payload = state::unframe(
                <M::Vars as VarTable>::GUID,
                <M::Vars as VarTable>::LAYOUT_HASH,
                bytes,
            )?;
            let mut r = StateReader::new(payload);
            let time = r.f64()?;
            let st = r.u64()?;
            // fmi2GetFMUstate is refused in Fatal, so no state of ours carries it.
            let state = u8::try_from(st)
                .ok()
                .and_then(MachineState::from_u8)
                .filter(|s| *s != MachineState::Fatal)
                .ok_or_else(|| StateError::Invalid(format!("machine state {st}")))?;
            let outputs_stale = r.bool()?;
            let mut env = Environment {
                instance_name: self.core.env.instance_name.clone(),
                resource_dir: self.core.env.resource_dir.clone(),
                ..Environment::default()
            };
            env.start_time = r.f64()?;
            let has_stop = r.bool()?;
            let stop = r.f64()?;
            env.stop_time = has_stop.then_some(stop);
            let has_tol = r.bool()?;
            let tol = r.f64()?;
            env.tolerance = has_tol.then_some(tol);
            check_restored_time(time, &env).map_err(StateError::Invalid)?;
            let mut vars = M::Vars::default();
            vars.load(&mut r)?;
            // fmi2SetReal and fmi2SetInteger keep every parameter within its range.
            parameter_out_of_range(&vars).map_or(Ok(()), |why| Err(StateError::Invalid(why)))?;
            let prepared = r.bool()?;
            // Past initialization the model was prepared from these variables.
            let past_init = past_initialization(state);
            if past_init && !prepared {
                return Err(StateError::Invalid(format!(
                    "a state past initialization ({}) must carry the model's state",
                    state.name()
                )));
            }
            let mut model = M::default();
            if prepared {
                let saved = <M::State as crate::model::ModelState>::load(&mut r)?;
                model.prepare(&vars, &env).map_err(|e| {
                    StateError::Invalid(format!(
                        "a state past initialization ({}) must hold variables that \
                         initialization accepts: {e}",
                        state.name()
                    ))
                })?;
                model.set_state(&vars, saved).map_err(StateError::Invalid)?;
            }
            if !r.is_empty() {
                return Err(StateError::Invalid(
                    "unread bytes at the end of the payload".into(),
                ));
            }
            Ok(Core {
                vars,
                model,
                prepared,
                time,
                state,
                outputs_stale,
                env,
            })
        };
        match parse() {
            Ok(core) => Ok(Box::new(Snapshot {
                tag: model_tag::<M>(),
                core,
            })),
            Err(e) => Err(self.error(F, &format!("refused: {e}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parameter K_D >= 0, a fraction in [0, 1], an Integer law in [1, 4],
    /// an unbounded parameter and an input u >= 0.
    #[derive(Clone, Debug, PartialEq)]
    struct Bounded {
        k_d: f64,
        fraction: f64,
        law: i32,
        free: f64,
        u: f64,
    }

    impl Default for Bounded {
        fn default() -> Self {
            Self {
                k_d: 2.5e5,
                fraction: 0.2,
                law: 2,
                free: 1.0,
                u: 7.0,
            }
        }
    }

    const fn real(
        name: &'static str,
        vr: u32,
        causality: Causality,
        unit: &'static str,
    ) -> VarInfo {
        VarInfo {
            unit,
            ..VarInfo::new(name, vr, VarType::Real, causality, Variability::Tunable)
        }
    }

    static VARIABLES: [VarInfo; 5] = [
        VarInfo {
            min: Some(0.0),
            ..real("K_D", 0, Causality::Parameter, "N.m.s/rad")
        },
        VarInfo {
            min: Some(0.0),
            max: Some(1.0),
            ..real("fraction", 1, Causality::Parameter, "1")
        },
        VarInfo {
            ty: VarType::Integer,
            variability: Variability::Fixed,
            min: Some(1.0),
            max: Some(4.0),
            ..real("law", 2, Causality::Parameter, "")
        },
        real("free", 3, Causality::Parameter, "m"),
        VarInfo {
            variability: Variability::Continuous,
            min: Some(0.0),
            ..real("u", 4, Causality::Input, "m/s")
        },
    ];

    impl VarTable for Bounded {
        const MODEL_IDENTIFIER: &'static str = "Bounded";
        const GUID: &'static str = "{bounded}";
        fn variables() -> &'static [VarInfo] {
            &VARIABLES
        }
        fn get_real(&self, vr: u32) -> Option<f64> {
            match vr {
                0 => Some(self.k_d),
                1 => Some(self.fraction),
                3 => Some(self.free),
                4 => Some(self.u),
                _ => None,
            }
        }
        fn set_real(&mut self, vr: u32, value: f64) -> bool {
            match vr {
                0 => self.k_d = value,
                1 => self.fraction = value,
                3 => self.free = value,
                4 => self.u = value,
                _ => return false,
            }
            true
        }
        fn get_integer(&self, vr: u32) -> Option<i32> {
            (vr == 2).then_some(self.law)
        }
        fn set_integer(&mut self, vr: u32, value: i32) -> bool {
            if vr == 2 {
                self.law = value;
            }
            vr == 2
        }
        fn save(&self, w: &mut StateWriter) {
            w.f64s(&[self.k_d, self.fraction, self.free, self.u]);
            w.i32(&self.law);
        }
        fn load(&mut self, r: &mut StateReader) -> Result<(), StateError> {
            [self.k_d, self.fraction, self.free, self.u] = r.f64s()?;
            self.law = r.i32()?;
            Ok(())
        }
    }

    #[derive(Clone, Default)]
    struct Plain;

    impl Model for Plain {
        type Vars = Bounded;
        type State = ();
    }

    fn instance() -> Instance<Plain> {
        let logger = Logger::new(None, "t", Bounded::LOG_CATEGORIES, false);
        Instance::new(Environment::default(), logger)
    }

    fn vars(i: &Instance<Plain>) -> &Bounded {
        i.vars()
    }

    /// The layer's message refusing `value` for the variable of value reference `vr`.
    fn refusal(vr: usize, value: f64) -> String {
        VARIABLES[vr].out_of_range(value).unwrap()
    }

    /// Setting Real `vr` to `bad` is refused with `message` and keeps the
    /// value `kept`; the bound `edge` itself is in range.
    fn refused_then_edge_accepted(vr: u32, bad: f64, kept: f64, message: &str, edge: f64) {
        let mut i = instance();
        assert_eq!(i.set_real(&[vr], &[bad]), Status::Error);
        assert_eq!(vars(&i).get_real(vr), Some(kept));
        assert_eq!(refusal(vr as usize, bad), message);
        assert_eq!(i.set_real(&[vr], &[edge]), Status::Ok);
        assert_eq!(vars(&i).get_real(vr), Some(edge));
    }

    #[test]
    fn a_parameter_below_its_minimum_is_refused_and_keeps_its_value() {
        let message = "K_D = -1 is below its minimum 0 N.m.s/rad (modelDescription)";
        refused_then_edge_accepted(0, -1.0, 2.5e5, message, 0.0);
    }

    #[test]
    fn a_parameter_above_its_maximum_is_refused_and_keeps_its_value() {
        let message = "fraction = 1.5 is above its maximum 1 (modelDescription)";
        refused_then_edge_accepted(1, 1.5, 0.2, message, 1.0);
    }

    /// Each of `bad` set to each of `vrs` is refused and leaves every
    /// variable at its start; `messages` are the layer's words for two of them.
    fn refused_everywhere(
        vrs: &[u32],
        bad: &[f64],
        messages: [(usize, f64, &str); 2],
    ) -> Instance<Plain> {
        let mut i = instance();
        for &value in bad {
            for &vr in vrs {
                assert_eq!(i.set_real(&[vr], &[value]), Status::Error, "{value}");
            }
        }
        assert_eq!(vars(&i), &Bounded::default());
        for (vr, value, message) in messages {
            assert_eq!(refusal(vr, value), message);
        }
        i
    }

    #[test]
    fn nan_is_refused_for_a_bounded_parameter() {
        let k_d = "K_D = NaN is not a number; it must be at least 0 N.m.s/rad (modelDescription)";
        let fraction = "fraction = NaN is not a number; it must be in [0, 1] (modelDescription)";
        refused_everywhere(
            &[0, 1],
            &[f64::NAN],
            [(0, f64::NAN, k_d), (1, f64::NAN, fraction)],
        );
    }

    #[test]
    fn an_integer_parameter_is_range_checked() {
        let mut i = instance();
        for bad in [0, 5, i32::MIN, i32::MAX] {
            assert_eq!(i.set_integer(&[2], &[bad]), Status::Error, "{bad}");
            assert_eq!(vars(&i).law, 2);
        }
        assert_eq!(
            refusal(2, 5.0),
            "law = 5 is above its maximum 4 (modelDescription)"
        );
        for good in [1, 4] {
            assert_eq!(i.set_integer(&[2], &[good]), Status::Ok);
            assert_eq!(vars(&i).law, good);
        }
    }

    #[test]
    fn in_range_values_unbounded_parameters_and_inputs_are_accepted() {
        let mut i = instance();
        assert_eq!(i.set_real(&[0, 1], &[1e6, 0.5]), Status::Ok);
        assert_eq!((vars(&i).k_d, vars(&i).fraction), (1e6, 0.5));
        assert_eq!(i.set_real(&[3], &[-1e300]), Status::Ok);
        assert_eq!(vars(&i).free, -1e300);
        assert_eq!(i.set_real(&[4], &[0.0]), Status::Ok);
        assert_eq!(vars(&i).u, 0.0);
    }

    #[test]
    fn every_real_parameter_and_input_must_be_finite() {
        let free = "free = inf is not a finite number (modelDescription)";
        let u = "u = NaN is not a number; it must be at least 0 m/s (modelDescription)";
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let mut i = refused_everywhere(&[3, 4], &bad, [(3, f64::INFINITY, free), (4, f64::NAN, u)]);
        // An input outside its range is refused like a parameter.
        assert_eq!(i.set_real(&[4], &[-3.0]), Status::Error);
        assert_eq!(vars(&i).u, 7.0);
    }

    #[test]
    fn a_strict_bound_refuses_the_bound_itself() {
        let strict = VarInfo {
            min: Some(0.0),
            max: Some(1.0),
            min_exclusive: true,
            ..real("T", 9, Causality::Parameter, "s")
        };
        assert_eq!(
            strict.out_of_range(0.0).unwrap(),
            "T = 0 is at its minimum 0 s, which it must exceed (modelDescription)"
        );
        assert_eq!(strict.out_of_range(1e-300), None);
        assert_eq!(strict.out_of_range(1.0), None);
        assert_eq!(
            strict.out_of_range(f64::NAN).unwrap(),
            "T = NaN is not a number; it must be in (0, 1] s (modelDescription)"
        );
        let below = VarInfo {
            max_exclusive: true,
            min: None,
            ..strict
        };
        assert_eq!(
            below.out_of_range(1.0).unwrap(),
            "T = 1 is at its maximum 1 s, which it must stay below (modelDescription)"
        );
    }

    #[test]
    fn a_refused_call_changes_no_variable() {
        let mut i = instance();
        assert_eq!(i.set_real(&[0, 1], &[3.0, 2.0]), Status::Error);
        assert_eq!(vars(&i), &Bounded::default());
        // The same in initialization mode and, for a tunable one, between steps.
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.set_real(&[0], &[-1e-300]), Status::Error);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        assert_eq!(i.set_real(&[0], &[-0.5]), Status::Error);
        assert_eq!(vars(&i), &Bounded::default());
        assert_eq!(i.set_real(&[0], &[5.0]), Status::Ok);
        assert_eq!(vars(&i).k_d, 5.0);
    }

    #[test]
    fn a_state_with_a_parameter_out_of_range_is_refused() {
        let i = instance();
        let mut snap = i.get_fmu_state().unwrap();
        let good = Instance::<Plain>::serialize(&snap);
        assert!(i.deserialize(&good).is_ok());
        snap.core.vars.law = 9;
        let forged = Instance::<Plain>::serialize(&snap);
        assert!(i.deserialize(&forged).is_err());
        assert_eq!(
            parameter_out_of_range(&snap.core.vars).unwrap(),
            "law = 9 is above its maximum 4 (modelDescription)"
        );
    }
}
