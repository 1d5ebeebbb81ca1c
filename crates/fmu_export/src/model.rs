//! What an FMU crate provides: its generated variable table and its physics.

use crate::state::{StateError, StateReader, StateWriter};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    /// Held as an `i32` within the range of its items; read and written with
    /// FMI 2.0's Integer functions and FMI 3.0's Int64 functions.
    Enumeration,
}

/// The standard's vocabulary, declared once in `fmi2_abi`.
pub use fmi2_abi::{Causality, Variability};

/// One row of an FMU's variable table, generated from its XML.
#[derive(Clone, Copy, Debug)]
pub struct VarInfo {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    /// The XML's `min` and `max` of a Real or Integer (an Integer's as the
    /// exact f64); none for Booleans and Strings. A parameter outside them is
    /// refused when it is set (`Instance::set_real`, `Instance::set_integer`).
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Whether `min` / `max` are strict (the XML's `fmu_export` `Bounds`
    /// annotation, `minExclusive="true"` / `maxExclusive="true"`).
    pub min_exclusive: bool,
    pub max_exclusive: bool,
}

impl VarInfo {
    /// A variable without unit and without `min` or `max`, for hand-written
    /// tables (the generated ones set every field).
    pub const fn new(
        name: &'static str,
        vr: u32,
        ty: VarType,
        causality: Causality,
        variability: Variability,
    ) -> VarInfo {
        VarInfo {
            name,
            vr,
            ty,
            causality,
            variability,
            unit: "",
            min: None,
            max: None,
            min_exclusive: false,
            max_exclusive: false,
        }
    }

    /// Why the export layer refuses `value` for this variable, if it does: a
    /// Real parameter or input that is not finite, or a value outside the
    /// XML's `min` and `max` (strict where marked). No allocation for a value
    /// it accepts.
    pub fn out_of_range(&self, value: f64) -> Option<String> {
        use crate::file_param::number as n;
        let finite_required = self.ty == VarType::Real
            && matches!(self.causality, Causality::Parameter | Causality::Input);
        let below = self
            .min
            .filter(|lo| value < *lo || (self.min_exclusive && value == *lo));
        let above = self
            .max
            .filter(|hi| value > *hi || (self.max_exclusive && value == *hi));
        let bounded = self.min.is_some() || self.max.is_some();
        let not_finite = !value.is_finite() && (finite_required || (value.is_nan() && bounded));
        if below.is_none() && above.is_none() && !not_finite {
            return None;
        }
        let unit = match self.unit {
            "" | "1" => String::new(),
            u => format!(" {u}"),
        };
        let range = match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!(
                "; it must be in {}{}, {}{}{unit}",
                if self.min_exclusive { "(" } else { "[" },
                n(lo),
                n(hi),
                if self.max_exclusive { ")" } else { "]" },
            ),
            (Some(lo), None) if self.min_exclusive => format!("; it must be above {}{unit}", n(lo)),
            (Some(lo), None) => format!("; it must be at least {}{unit}", n(lo)),
            (None, Some(hi)) if self.max_exclusive => format!("; it must be below {}{unit}", n(hi)),
            (None, Some(hi)) => format!("; it must be at most {}{unit}", n(hi)),
            (None, None) => String::new(),
        };
        let why = match (below, above) {
            _ if value.is_nan() => format!("is not a number{range}"),
            _ if not_finite && below.is_none() && above.is_none() => {
                format!("is not a finite number{range}")
            }
            (Some(lo), _) if self.min_exclusive && value == lo => {
                format!("is at its minimum {}{unit}, which it must exceed", n(lo))
            }
            (Some(lo), _) => format!("is below its minimum {}{unit}", n(lo)),
            (_, Some(hi)) if self.max_exclusive && value == hi => {
                format!(
                    "is at its maximum {}{unit}, which it must stay below",
                    n(hi)
                )
            }
            (_, Some(hi)) => format!("is above its maximum {}{unit}", n(hi)),
            (None, None) => format!("is not a finite number{range}"),
        };
        Some(format!(
            "{} = {} {why} (modelDescription)",
            self.name,
            n(value)
        ))
    }
}

/// The generated variable storage of an FMU (see `fmu_codegen`).
pub trait VarTable: Clone + Default + Send + 'static {
    const MODEL_IDENTIFIER: &'static str;
    const GUID: &'static str;
    /// Hash of the variable layout (names, types, value references in XML
    /// order), generated by `fmu_codegen`; serialized FMU states carry it and a
    /// state of another layout is refused. 0 for a hand-written table.
    const LAYOUT_HASH: u64 = 0;
    /// The log categories; by default the four every FMU of this project declares.
    const LOG_CATEGORIES: &'static [&'static str] = &[
        "logStatusError",
        "logStatusWarning",
        "logEvents",
        "logCalls",
    ];
    fn variables() -> &'static [VarInfo];
    /// The variable of value reference `vr`; by default the `vr`-th of
    /// [`VarTable::variables`] (value references numbered from 0 in order).
    fn info(vr: u32) -> Option<&'static VarInfo> {
        Self::variables().get(vr as usize)
    }
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn set_real(&mut self, vr: u32, value: f64) -> bool;
    // A table without variables of a type keeps the defaults: none to get or set.
    fn get_integer(&self, _vr: u32) -> Option<i32> {
        None
    }
    fn set_integer(&mut self, _vr: u32, _value: i32) -> bool {
        false
    }
    fn get_boolean(&self, _vr: u32) -> Option<bool> {
        None
    }
    fn set_boolean(&mut self, _vr: u32, _value: bool) -> bool {
        false
    }
    fn get_string(&self, _vr: u32) -> Option<&str> {
        None
    }
    fn set_string(&mut self, _vr: u32, _value: &str) -> bool {
        false
    }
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

/// Largest relative tolerance an FMU's internal integration accepts (exclusive).
pub const MAX_RELATIVE_TOLERANCE: f64 = 0.1;

impl Environment {
    /// The relative tolerance of a model's internal integration: the master's
    /// from fmi2SetupExperiment when it gave one, else the model's `tolerance`
    /// parameter (whose XML range is the same). It must lie in (0, 0.1).
    pub fn relative_tolerance(&self, parameter: f64) -> Result<f64, String> {
        let rtol = self.tolerance.unwrap_or(parameter);
        if rtol > 0.0 && rtol < MAX_RELATIVE_TOLERANCE {
            return Ok(rtol);
        }
        let from = if self.tolerance.is_some() {
            "from fmi2SetupExperiment "
        } else {
            ""
        };
        Err(format!(
            "tolerance {} {from}must lie in (0, {MAX_RELATIVE_TOLERANCE})",
            crate::file_param::number(rtol)
        ))
    }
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

/// What a model's hook returns: done, or the reason it refused (the call then
/// returns fmi2Error / fmi3Error with it).
pub type Outcome = Result<(), String>;

/// An FMU's physics over the variables the export layer owns.
///
/// The layer keeps the variables (`Vars`, generated from the XML), the state
/// machine, argument and range checks, logging and FMU states; a model keeps
/// only what it derives from the parameters (tables, schedules, a wind
/// record) and its dynamic [`Model::State`], and answers these hooks with
/// plain safe Rust. Everything but `Vars` and `State` has a default, so a
/// stateless model writes one hook:
///
/// ```ignore
/// impl Model for Gain {
///     type Vars = Vars;
///     type State = ();
///     fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn Report) {
///         v.y = v.k * v.u;
///     }
/// }
/// ```
///
/// Before a hook runs, the layer has refused every Real parameter and input
/// that is not finite, and every value outside its XML `min`/`max` (strict
/// where the XML's `Bounds` annotation says so). A model checks only the
/// relations between parameters.
pub trait Model: Clone + Default + Send + 'static {
    type Vars: VarTable;
    /// The dynamic state beyond the variables (integrator states, held inputs,
    /// discrete modes, the integrator's step-size guess): what an FMU state
    /// saves besides the variables.
    type State: ModelState;

    /// Derives what the model needs from the parameters and checks their
    /// relations. Called at every initialization (possibly several times in
    /// initialization mode: a model may keep what it derived from unchanged
    /// parameters) and when a saved FMU state is restored.
    fn prepare(&mut self, _vars: &Self::Vars, _env: &Environment) -> Outcome {
        Ok(())
    }

    /// After [`Model::prepare`]: the initial state from the parameters and
    /// inputs, and the outputs. Must be idempotent. An error refuses the run.
    fn start(
        &mut self,
        vars: &mut Self::Vars,
        _env: &Environment,
        report: &mut dyn Report,
    ) -> Outcome {
        self.update_outputs(vars, report);
        Ok(())
    }

    /// Recomputes the outputs after the master changed inputs or tunable parameters.
    fn update_outputs(&mut self, _vars: &mut Self::Vars, _report: &mut dyn Report) {}

    /// Advances the state over `[t, t + h]` and leaves the outputs at `t + h`.
    /// On error the state and the variables must be left as they were.
    fn do_step(
        &mut self,
        vars: &mut Self::Vars,
        _t: f64,
        _h: f64,
        report: &mut dyn Report,
    ) -> Outcome {
        self.update_outputs(vars, report);
        Ok(())
    }

    /// The dynamic state, for an FMU state.
    fn state(&self) -> Self::State {
        Self::State::default()
    }

    /// Takes a saved dynamic state back, after [`Model::prepare`] from the
    /// saved variables. A state from a forged buffer is refused with the reason.
    fn set_state(&mut self, _vars: &Self::Vars, _state: Self::State) -> Outcome {
        Ok(())
    }
}

/// A model's dynamic state: plain data, written to and read from a serialized
/// FMU state. Implemented for `()`, numbers, flags, arrays, tuples and
/// options of these; [`model_state!`](crate::model_state) implements it for a struct.
pub trait ModelState: Copy + Default + Send + 'static {
    fn save(&self, w: &mut StateWriter);
    fn load(r: &mut StateReader) -> Result<Self, StateError>;
}

impl ModelState for () {
    fn save(&self, _: &mut StateWriter) {}
    fn load(_: &mut StateReader) -> Result<Self, StateError> {
        Ok(())
    }
}

impl ModelState for f64 {
    fn save(&self, w: &mut StateWriter) {
        w.f64(self)
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        r.f64()
    }
}

impl ModelState for bool {
    fn save(&self, w: &mut StateWriter) {
        w.bool(self)
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        r.bool()
    }
}

impl ModelState for i32 {
    fn save(&self, w: &mut StateWriter) {
        w.i32(self)
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        r.i32()
    }
}

impl ModelState for u64 {
    fn save(&self, w: &mut StateWriter) {
        w.u64(*self)
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        r.u64()
    }
}

impl<T: ModelState, const N: usize> ModelState for [T; N]
where
    [T; N]: Default,
{
    fn save(&self, w: &mut StateWriter) {
        self.iter().for_each(|x| x.save(w))
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        let mut a = Self::default();
        for x in a.iter_mut() {
            *x = T::load(r)?;
        }
        Ok(a)
    }
}

impl<T: ModelState> ModelState for Option<T> {
    fn save(&self, w: &mut StateWriter) {
        w.bool(&self.is_some());
        if let Some(x) = self {
            x.save(w)
        }
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        Ok(if r.bool()? { Some(T::load(r)?) } else { None })
    }
}

macro_rules! tuple_state {
    ($($t:ident),+) => {
        impl<$($t: ModelState),+> ModelState for ($($t,)+) {
            #[allow(non_snake_case)]
            fn save(&self, w: &mut StateWriter) {
                let ($($t,)+) = self;
                $($t.save(w);)+
            }
            fn load(r: &mut StateReader) -> Result<Self, StateError> {
                Ok(($($t::load(r)?,)+))
            }
        }
    };
}
tuple_state!(A, B);
tuple_state!(A, B, C);
tuple_state!(A, B, C, D);

/// Implements [`ModelState`] for a struct whose fields all implement it,
/// saving them in the order listed: `model_state!(SwingState { delta, omega });`
#[macro_export]
macro_rules! model_state {
    ($ty:ty { $($field:ident),* $(,)? }) => {
        impl $crate::ModelState for $ty {
            fn save(&self, w: &mut $crate::StateWriter) {
                $($crate::ModelState::save(&self.$field, w);)*
            }
            fn load(r: &mut $crate::StateReader) -> Result<Self, $crate::StateError> {
                Ok(Self { $($field: $crate::ModelState::load(r)?),* })
            }
        }
    };
}

/// Why a parameter or input of `vars` is refused by its XML (not finite, or
/// outside `min` and `max`), for the first that is.
pub fn parameter_out_of_range<V: VarTable>(vars: &V) -> Option<String> {
    V::variables()
        .iter()
        .filter(|i| matches!(i.causality, Causality::Parameter | Causality::Input))
        .find_map(|i| {
            let value = match i.ty {
                VarType::Real => vars.get_real(i.vr),
                VarType::Integer | VarType::Enumeration => vars.get_integer(i.vr).map(f64::from),
                VarType::Boolean | VarType::String => None,
            };
            value.and_then(|x| i.out_of_range(x))
        })
}

/// A model with its variables, run without a master: for unit tests and the
/// documentation's figures. The calls mirror the layer's (prepare and start at
/// `initialize`); the values the layer would refuse when set are refused at
/// `initialize` and `do_step`.
#[derive(Clone, Debug)]
pub struct Standalone<M: Model> {
    pub vars: M::Vars,
    pub model: M,
    pub env: Environment,
}

impl<M: Model> Standalone<M> {
    pub fn new(vars: M::Vars, env: &Environment) -> Self {
        Self {
            vars,
            model: M::default(),
            env: env.clone(),
        }
    }
    pub fn vars(&self) -> &M::Vars {
        &self.vars
    }
    pub fn vars_mut(&mut self) -> &mut M::Vars {
        &mut self.vars
    }
    pub fn model(&self) -> &M {
        &self.model
    }
    /// Prepares and starts the model (with `env` as its environment from now on).
    pub fn initialize(&mut self, env: &Environment, report: &mut dyn Report) -> Result<(), String> {
        self.env = env.clone();
        if let Some(why) = parameter_out_of_range(&self.vars) {
            return Err(why);
        }
        self.model.prepare(&self.vars, &self.env)?;
        self.model.start(&mut self.vars, &self.env, report)
    }
    pub fn update_outputs(&mut self, report: &mut dyn Report) {
        self.model.update_outputs(&mut self.vars, report)
    }
    pub fn do_step(&mut self, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        if let Some(why) = parameter_out_of_range(&self.vars) {
            return Err(why);
        }
        self.model.do_step(&mut self.vars, t, h, report)
    }
}
