//! `hsspfc_cosim._hsspfc_cosim`: the `cosim` master in-process for Python.
//!
//! One function, [`run`]: read and validate a description file, apply parameter and
//! stop-time overrides ([`cosim::Plan::with_overrides`]), load the FMUs and step them with
//! the Python interpreter released (other Python threads, such as a dask worker's
//! heartbeat, run meanwhile), and hand back the recorded table as numpy float64 arrays.
//! The values are the `cosim` binary's: the same library computes them, and the binary's
//! CSV writes each `f64` in a form that parses back to the same bits.
//!
//! While a run steps, the interpreter is taken back every 0.1 s ([`watch`]): Ctrl-C in
//! the main thread and the progress callback stop the run within a macro step, and the
//! rows so far come with the exception (`.signals`). The FMUs' log messages go to Python's
//! `logging` (logger `hsspfc_cosim.fmu.<instance>`), and those of warning level and above
//! are in the text of a failed run's exception. A Simulator checks before every run that
//! its FMU archives are the files its plan was read from ([`identity`]).

mod identity;
mod watch;

mod stepping;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use cosim::import::logger::Message;
use cosim::{Plan, Problem, RunSummary, System, Table, Value, VarType};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PySlice, PyString, PyTuple};

/// A run's table and statistics, with the wall time [s] of validation (reading the
/// description and the FMUs' model descriptions) and of loading (extracting the
/// archives, loading their libraries, instantiating) before the run and of freeing the
/// instances and their extracted archives after it.
struct Timed {
    summary: RunSummary,
    /// The recorded table (taken out of the summary).
    table: Table,
    validate_time: f64,
    load_time: f64,
    free_time: f64,
    /// `(unit, description)` of each column of the table.
    meta: Vec<(String, String)>,
}

/// The rows a stopped run recorded, with each column's `(unit, description)`.
type Rows = (Table, Vec<(String, String)>);

/// Why a run gave no (complete) table: the description (or an override) has problems,
/// the co-simulation itself failed, or a Python exception (Ctrl-C, the progress
/// callback's) stopped it; the rows recorded so far come along.
enum Failure {
    Problems(String),
    Run {
        message: String,
        rows: Option<Box<Rows>>,
        error: Option<PyErr>,
    },
}

impl Failure {
    fn run(message: String) -> Failure {
        Failure::Run {
            message,
            rows: None,
            error: None,
        }
    }

    /// The Python exception; the rows so far as its `signals` attribute (and their units
    /// and descriptions as `meta`).
    fn into_pyerr(self, py: Python<'_>) -> PyErr {
        match self {
            Failure::Problems(m) => PyValueError::new_err(m),
            Failure::Run {
                message,
                rows,
                error,
            } => {
                let err = error.unwrap_or_else(|| PyRuntimeError::new_err(message));
                if let Some(rows) = rows {
                    let (table, meta) = *rows;
                    let value = err.value(py);
                    let _ =
                        meta_dict(py, &table.columns, &meta).and_then(|m| value.setattr("meta", m));
                    let _ = signals(py, table).and_then(|s| value.setattr("signals", s));
                }
                err
            }
        }
    }
}

/// A problem list as one message, one problem a line.
fn problems_message(problems: &[Problem]) -> String {
    let lines: Vec<String> = problems.iter().map(|p| format!("  {p}")).collect();
    format!("{} problem(s):\n{}", problems.len(), lines.join("\n"))
}

/// A numpy scalar or 0-d array as the Python scalar it holds (`.item()`); anything else
/// as it is. A numpy array of another shape is refused.
fn python_scalar<'py>(name: &str, value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let ty = value.get_type();
    let module = ty.module().map(|m| m.to_string()).unwrap_or_default();
    if module != "numpy" && !module.starts_with("numpy.") {
        return Ok(value.clone());
    }
    if let Ok(ndim) = value.getattr("ndim").and_then(|n| n.extract::<usize>()) {
        if ndim != 0 {
            return Err(PyTypeError::new_err(format!(
                "parameter {name:?}: a value must be a scalar, not a numpy array of shape {}",
                value.getattr("shape")?.repr()?
            )));
        }
    }
    value.call_method0("item")
}

/// A Python str as a Rust String; a str that is not valid Unicode (a lone surrogate, as
/// `surrogateescape` makes of undecodable bytes) is refused by name.
fn text_of(what: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    value.extract::<String>().map_err(|_| {
        PyValueError::new_err(format!(
            "{what}: the string is not valid Unicode (it holds a lone surrogate, e.g. from \
             bytes decoded with surrogateescape); encode it or pass a clean str"
        ))
    })
}

/// A Python parameter value as a [`Value`], and whether it was an int too large for a
/// 32-bit Integer (then a Real of it, which only a Real parameter takes). bool is checked
/// before int (bool is an int); numpy scalars and 0-d arrays count as their Python values.
fn convert(name: &str, value: &Bound<'_, PyAny>) -> PyResult<(Value, bool)> {
    let value = &python_scalar(name, value)?;
    if value.is_instance_of::<PyBool>() {
        Ok((Value::Boolean(value.extract()?), false))
    } else if value.is_instance_of::<PyInt>() {
        match value.extract::<i32>() {
            Ok(i) => Ok((Value::Integer(i), false)),
            Err(_) => {
                let x: f64 = value.extract().map_err(|_| {
                    PyValueError::new_err(format!(
                        "parameter {name:?}: {} is too large for a Real or a 32-bit Integer",
                        value.repr().map(|r| r.to_string()).unwrap_or_default()
                    ))
                })?;
                Ok((Value::Real(x), true))
            }
        }
    } else if value.is_instance_of::<PyFloat>() {
        Ok((Value::Real(value.extract()?), false))
    } else if value.is_instance_of::<PyString>() {
        Ok((
            Value::String(text_of(&format!("parameter {name:?}"), value)?),
            false,
        ))
    } else {
        Err(PyTypeError::new_err(format!(
            "parameter {name:?}: a value must be float, int, bool or str (or a numpy scalar), not {}",
            value.get_type().name()?
        )))
    }
}

/// The overrides of one run: `(name, value)` pairs in a stable (sorted) order, and the
/// names given an int too large for a 32-bit Integer (with the int's text).
struct Overrides {
    pairs: Vec<(String, Value)>,
    big_ints: Vec<(String, String)>,
}

/// The overrides dict, converted.
fn overrides(parameters: Option<&Bound<'_, PyDict>>) -> PyResult<Overrides> {
    let mut sorted = BTreeMap::new();
    let mut big_ints = Vec::new();
    if let Some(dict) = parameters {
        for (k, v) in dict.iter() {
            if !k.is_instance_of::<PyString>() {
                return Err(PyTypeError::new_err(
                    "parameter names must be str \"<fmu>.<param>\"",
                ));
            }
            let name = text_of("a parameter name", &k)?;
            let (value, big) = convert(&name, &v)?;
            if big {
                big_ints.push((name.clone(), v.str()?.to_string()));
            }
            sorted.insert(name, value);
        }
    }
    Ok(Overrides {
        pairs: sorted.into_iter().collect(),
        big_ints,
    })
}

/// `plan` with the overrides applied ([`Plan::with_overrides`]); an int too large for a
/// 32-bit Integer given to a parameter that is not a Real is refused as such.
fn overridden(plan: Plan, o: &Overrides, stop: Option<f64>) -> Result<Plan, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut refused = Vec::new();
    for (name, text) in &o.big_ints {
        let var_type = name.split_once('.').and_then(|(f, v)| {
            let fmu = plan.fmus.iter().find(|s| s.name == f)?;
            fmu.model.variables.iter().find(|x| x.name == v)
        });
        if let Some(var) = var_type.filter(|x| x.var_type != VarType::Real) {
            problems.push(Problem {
                file: plan.file.clone(),
                line: None,
                entry: format!("override \"{name}\""),
                message: format!(
                    "{text} does not fit the {} parameter (32-bit)",
                    var.var_type
                ),
            });
            refused.push(name.as_str());
        }
    }
    let pairs: Vec<(String, Value)> = o
        .pairs
        .iter()
        .filter(|(n, _)| !refused.contains(&n.as_str()))
        .cloned()
        .collect();
    match plan.with_overrides(&pairs, stop) {
        Ok(plan) if problems.is_empty() => Ok(plan),
        Ok(_) => Err(problems),
        Err(more) => {
            problems.extend(more);
            Err(problems)
        }
    }
}

/// Where a description comes from: a file, or TOML text whose relative paths are resolved
/// against `base`.
enum Source {
    File(PathBuf),
    Text { text: String, base: PathBuf },
}

impl Source {
    fn plan(&self) -> Result<Plan, Vec<Problem>> {
        match self {
            Source::File(path) => Plan::from_file(path),
            Source::Text { text, base } => {
                let name = base.join("<description>");
                if text.len() as u64 > cosim::description::MAX_DESCRIPTION_BYTES {
                    return Err(vec![Problem {
                        file: name,
                        line: None,
                        entry: String::new(),
                        message: format!(
                            "the description text has {} bytes, more than the limit of {}",
                            text.len(),
                            cosim::description::MAX_DESCRIPTION_BYTES
                        ),
                    }]);
                }
                Plan::from_str(text, &name)
            }
        }
    }
}

/// `(unit, description)` of the table's columns: `time`, then each recorded signal's
/// declared unit and description (empty where the FMU declares none).
fn column_meta(plan: &Plan) -> Vec<(String, String)> {
    std::iter::once(("s".to_owned(), "simulated time".to_owned()))
        .chain(plan.record.iter().map(|&r| {
            let v = plan.variable(r);
            (
                v.unit.clone().unwrap_or_default(),
                v.description.clone().unwrap_or_default(),
            )
        }))
        .collect()
}

/// The FMUs' messages of warning level and above, one a line, for an exception's text.
fn said(messages: &[Message]) -> String {
    let lines: Vec<String> = messages
        .iter()
        .filter(|m| m.level <= log::Level::Warn)
        .map(|m| format!("\n  {}: {}", m.instance, m.text))
        .collect();
    if lines.is_empty() {
        String::new()
    } else {
        format!("\nthe FMUs logged:{}", lines.concat())
    }
}

/// The FMUs' messages to Python's `logging`: logger `hsspfc_cosim.fmu.<instance>`, at
/// the level of the FMU's status (see `cosim::import::logger`).
fn forward_log(py: Python<'_>, messages: &[Message]) -> PyResult<()> {
    if messages.is_empty() {
        return Ok(());
    }
    let logging = py.import("logging")?;
    for m in messages {
        let level = match m.level {
            log::Level::Error => 40,
            log::Level::Warn => 30,
            log::Level::Info => 20,
            log::Level::Debug => 10,
            log::Level::Trace => 5,
        };
        let logger =
            logging.call_method1("getLogger", (format!("hsspfc_cosim.fmu.{}", m.instance),))?;
        logger.call_method1("log", (level, "%s", m.text.as_str()))?;
    }
    Ok(())
}

/// Whether this is the interpreter's main thread (the one Python's signal handlers run in).
fn in_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    let current = threading.call_method0("current_thread")?;
    let main = threading.call_method0("main_thread")?;
    Ok(current.is(&main))
}

/// Run a loaded system, watched ([`watch::Watched`]); the FMUs' messages into `messages`.
fn run_watched(
    system: &mut System,
    meta: &[(String, String)],
    signals: bool,
    progress: Option<&Py<PyAny>>,
    messages: &mut Vec<Message>,
) -> Result<(RunSummary, Table), Failure> {
    let interrupt = AtomicBool::new(false);
    let mut watched = watch::Watched::new(signals, progress, &interrupt);
    let result = system.run_with(&mut watched, &mut |_fraction| {}, Some(&interrupt));
    if result.is_ok() {
        watched.finish();
    }
    messages.extend(system.take_messages());
    let error = watched.error.take();
    let table = std::mem::take(&mut watched.memory.table);
    match result {
        Ok(summary) if error.is_none() => Ok((summary, table)),
        Ok(_) => Err(Failure::Run {
            message: String::new(),
            rows: Some(Box::new((table, meta.to_vec()))),
            error,
        }),
        Err(e) => Err(Failure::Run {
            message: format!("the co-simulation failed: {e}{}", said(messages)),
            rows: Some(Box::new((table, meta.to_vec()))),
            error,
        }),
    }
}

/// What one run is asked: the parameter overrides, the stop time, whether Ctrl-C is
/// watched (in the main thread only), `progress`, and where the FMUs' messages go.
struct Request<'a> {
    parameters: Overrides,
    stop: Option<f64>,
    signals: bool,
    progress: Option<&'a Py<PyAny>>,
    messages: &'a mut Vec<Message>,
}

impl Request<'_> {
    /// `plan` with the run's overrides and stop time, and without a CSV output (the
    /// signals come back as arrays), and its columns' metadata.
    fn plan(&self, plan: Plan) -> Result<(Plan, Vec<(String, String)>), Failure> {
        let mut plan = overridden(plan, &self.parameters, self.stop).map_err(problems)?;
        plan.experiment.output = None;
        let meta = column_meta(&plan);
        Ok((plan, meta))
    }

    /// Run a loaded system, watched.
    fn run(
        &mut self,
        system: &mut System,
        meta: &[(String, String)],
    ) -> Result<(RunSummary, Table), Failure> {
        run_watched(system, meta, self.signals, self.progress, self.messages)
    }
}

/// A description's problems, as the failure of a run.
fn problems(p: Vec<Problem>) -> Failure {
    Failure::Problems(problems_message(&p))
}

/// Validate, load and run, with the interpreter released (it is taken back only to check
/// signals and call `progress`, see [`watch`]).
fn simulate(source: Source, mut request: Request) -> Result<Timed, Failure> {
    let started = Instant::now();
    let (plan, meta) = request.plan(source.plan().map_err(problems)?)?;
    let validate_time = started.elapsed().as_secs_f64();
    let mut system = System::from_plan(plan).map_err(problems)?;
    let load_time = started.elapsed().as_secs_f64() - validate_time;
    let result = request.run(&mut system, &meta);
    let freeing = Instant::now();
    drop(system);
    let free_time = freeing.elapsed().as_secs_f64();
    let (summary, table) = result?;
    Ok(Timed {
        summary,
        table,
        validate_time,
        load_time,
        free_time,
        meta,
    })
}

/// [`simulate`] on a system kept loaded between runs: the description's plan is read
/// once, the FMUs are loaded on the first run and reset (fmi2Reset) for each later one
/// ([`System::replan`]). A failed run drops the system; the next run loads it again.
fn simulate_again(
    base: &Plan,
    loaded: &mut Option<System>,
    mut request: Request,
) -> Result<Timed, Failure> {
    let started = Instant::now();
    let (plan, meta) = request.plan(base.clone())?;
    let validate_time = started.elapsed().as_secs_f64();
    let system = match loaded {
        Some(system) => {
            system.replan(plan).map_err(Failure::run)?;
            system
        }
        None => loaded.insert(System::from_plan(plan).map_err(problems)?),
    };
    let load_time = started.elapsed().as_secs_f64() - validate_time;
    match request.run(system, &meta) {
        Ok((summary, table)) => Ok(Timed {
            summary,
            table,
            validate_time,
            load_time,
            free_time: 0.0,
            meta,
        }),
        Err(e) => {
            *loaded = None;
            Err(e)
        }
    }
}

/// Simulator(description): a description read once, its FMUs loaded on the first run
/// and kept: `run(parameters=None, stop=None, progress=None)` as the module's `run`,
/// without the per-run validation, extraction and loading (each run starts with
/// fmi2Reset). One thread at a time: concurrent calls on one Simulator raise
/// RuntimeError. Before each run the FMU archives are checked to be the files the plan was
/// read from (an archive replaced on disk is refused, RuntimeError).
#[pyclass(name = "Simulator", module = "hsspfc_cosim._hsspfc_cosim")]
struct Simulator {
    base: Plan,
    /// The loaded system; the lock also keeps a second thread out while one runs.
    loaded: std::sync::Mutex<Option<System>>,
    /// The FMU archives' identities when the plan was read.
    identities: Vec<identity::Identity>,
}

#[pymethods]
impl Simulator {
    #[new]
    fn new(py: Python<'_>, description: PathBuf) -> PyResult<Self> {
        let (base, identities) = py
            .detach(move || {
                let plan = Plan::from_file(&description)?;
                let identities = identity::of_plan(&plan);
                Ok((plan, identities))
            })
            .map_err(|p: Vec<Problem>| Failure::Problems(problems_message(&p)).into_pyerr(py))?;
        Ok(Simulator {
            base,
            loaded: std::sync::Mutex::new(None),
            identities,
        })
    }

    #[pyo3(signature = (parameters=None, stop=None, progress=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        parameters: Option<&Bound<'py, PyDict>>,
        stop: Option<f64>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        detached_run(py, parameters, stop, progress, |request| {
            let mut loaded = match self.loaded.try_lock() {
                Ok(guard) => guard,
                Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
                Err(std::sync::TryLockError::WouldBlock) => {
                    return Err(Failure::run(
                        "this Simulator is running in another thread".into(),
                    ))
                }
            };
            if let Some(message) = identity::changed(&self.identities) {
                *loaded = None;
                return Err(Failure::run(message));
            }
            simulate_again(&self.base, &mut loaded, request)
        })
    }
}

/// The recorded table as `{name: numpy.ndarray[float64]}`, `time` first: one
/// (rows x columns) array that takes the table's buffer over without a copy, and each
/// signal a column view of it.
fn signals<'py>(py: Python<'py>, table: Table) -> PyResult<Bound<'py, PyDict>> {
    let (n_rows, n_columns) = (table.n_rows(), table.columns.len());
    let all = PyArray1::from_vec(py, table.data).reshape([n_rows, n_columns])?;
    let dict = PyDict::new(py);
    let every_row = PySlice::full(py);
    for (j, name) in table.columns.into_iter().enumerate() {
        dict.set_item(name, all.get_item((&every_row, j))?)?;
    }
    Ok(dict)
}

/// The run statistics: macro steps, fmi2DoStep calls, wall time [s] of initialization and
/// stepping, real-time factor [1] (simulated time / wall time), simulated time [s], and
/// the wall times [s] of validation and loading before it and of freeing after it.
fn stats<'py>(py: Python<'py>, timed: &Timed) -> PyResult<Bound<'py, PyDict>> {
    let summary = &timed.summary;
    let dict = PyDict::new(py);
    dict.set_item("validate_time", timed.validate_time)?;
    dict.set_item("load_time", timed.load_time)?;
    dict.set_item("free_time", timed.free_time)?;
    dict.set_item("steps", summary.steps)?;
    dict.set_item("do_steps", summary.do_steps)?;
    dict.set_item("wall_time", summary.wall_time.as_secs_f64())?;
    dict.set_item("real_time_factor", summary.real_time_factor)?;
    dict.set_item("simulated_time", summary.simulated_time)?;
    Ok(dict)
}

/// `(signals, stats, meta)` of a complete run.
fn result_tuple<'py>(py: Python<'py>, timed: Timed) -> PyResult<Bound<'py, PyTuple>> {
    let stats = stats(py, &timed)?;
    let meta = meta_dict(py, &timed.table.columns, &timed.meta)?;
    let signals = signals(py, timed.table)?;
    PyTuple::new(py, [signals.into_any(), stats.into_any(), meta.into_any()])
}

/// `{column: (unit, description)}`.
fn meta_dict<'py>(
    py: Python<'py>,
    columns: &[String],
    meta: &[(String, String)],
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (c, (unit, description)) in columns.iter().zip(meta) {
        dict.set_item(c, (unit, description))?;
    }
    Ok(dict)
}

/// One run by `simulate(request)`: the parameters read, loading and stepping detached
/// from the interpreter (PyO3's `allow_threads`), the FMUs' messages forwarded to
/// `logging` afterwards, and the result made `(signals, stats, meta)`.
fn detached_run<'py>(
    py: Python<'py>,
    parameters: Option<&Bound<'py, PyDict>>,
    stop: Option<f64>,
    progress: Option<Py<PyAny>>,
    simulate: impl FnOnce(Request) -> Result<Timed, Failure> + Send,
) -> PyResult<Bound<'py, PyTuple>> {
    let parameters = overrides(parameters)?;
    let signals = in_main_thread(py)?;
    let mut messages = Vec::new();
    let timed = py.detach(|| {
        simulate(Request {
            parameters,
            stop,
            signals,
            progress: progress.as_ref(),
            messages: &mut messages,
        })
    });
    // A failing logging handler must not hide the run's own result or error.
    let _ = forward_log(py, &messages);
    result_tuple(py, timed.map_err(|f| f.into_pyerr(py))?)
}

/// run(description, parameters=None, stop=None, progress=None) -> (signals, stats, meta)
///
/// The Python wrapper `hsspfc_cosim.run` turns the triple into a `Result`. Raises
/// ValueError for a description with problems (all of them, one a line) and
/// RuntimeError for a failed run (with the FMUs' warnings and errors in its text and the
/// rows so far as `.signals`); KeyboardInterrupt (Ctrl-C) and an exception of `progress`
/// stop the run within a macro step and carry the rows so far as `.signals` too.
#[pyfunction]
#[pyo3(signature = (description, parameters=None, stop=None, progress=None))]
fn run<'py>(
    py: Python<'py>,
    description: PathBuf,
    parameters: Option<&Bound<'py, PyDict>>,
    stop: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let source = Source::File(description);
    detached_run(py, parameters, stop, progress, |request| {
        simulate(source, request)
    })
}

/// run_text(text, base, parameters=None, stop=None, progress=None): `run` of TOML text,
/// its relative paths resolved against the folder `base`.
#[pyfunction]
#[pyo3(signature = (text, base, parameters=None, stop=None, progress=None))]
fn run_text<'py>(
    py: Python<'py>,
    text: &Bound<'py, PyAny>,
    base: PathBuf,
    parameters: Option<&Bound<'py, PyDict>>,
    stop: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let text = text_of("the description text", text)?;
    let source = Source::Text { text, base };
    detached_run(py, parameters, stop, progress, |request| {
        simulate(source, request)
    })
}

/// A Python value of a description dict as TOML.
fn toml_value(at: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let value = &python_scalar(at, value)?;
    if value.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(value.extract().map_err(|_| {
            PyValueError::new_err(format!("{at}: the int does not fit 64 bits"))
        })?))
    } else if value.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(toml::Value::String(text_of(at, value)?))
    } else if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::map::Map::new();
        for (k, v) in dict.iter() {
            if !k.is_instance_of::<PyString>() {
                return Err(PyTypeError::new_err(format!(
                    "{at}: table keys must be str"
                )));
            }
            let key = text_of(at, &k)?;
            let inner = toml_value(&format!("{at}.{key}"), &v)?;
            table.insert(key, inner);
        }
        Ok(toml::Value::Table(table))
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = value
            .try_iter()?
            .enumerate()
            .map(|(i, v)| toml_value(&format!("{at}[{i}]"), &v?))
            .collect();
        Ok(toml::Value::Array(items?))
    } else {
        Err(PyTypeError::new_err(format!(
            "{at}: a description value must be a dict, list, str, int, float or bool, not {}",
            value.get_type().name()?
        )))
    }
}

/// toml_of(dict) -> str: a description dict (the TOML file's tables as dicts, `[[fmu]]`
/// as a list of dicts) as TOML text.
#[pyfunction]
fn toml_of(description: &Bound<'_, PyDict>) -> PyResult<String> {
    match toml_value("description", description.as_any())? {
        toml::Value::Table(t) => toml::to_string(&t)
            .map_err(|e| PyValueError::new_err(format!("description: not TOML: {e}"))),
        _ => Err(PyTypeError::new_err("description: must be a dict")),
    }
}

#[pymodule]
fn _hsspfc_cosim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(run_text, m)?)?;
    m.add_function(wrap_pyfunction!(toml_of, m)?)?;
    m.add_class::<Simulator>()?;
    m.add_class::<stepping::Stepper>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
