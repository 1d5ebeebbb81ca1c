//! `hsspfc_cosim._hsspfc_cosim`: the `cosim` master in-process for Python.
//!
//! One function, [`run`]: read and validate a description file, apply parameter and
//! stop-time overrides ([`cosim::Plan::with_overrides`]), load the FMUs and step them with
//! the Python interpreter released (other Python threads, such as a dask worker's
//! heartbeat, run meanwhile), and hand back the recorded table as numpy float64 arrays.
//! The values are the `cosim` binary's: the same library computes them, and the binary's
//! CSV writes each `f64` in a form that parses back to the same bits.

mod stepping;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use cosim::{Plan, Problem, RunSummary, System, Table, Value};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PySlice, PyString};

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
}

/// Why a run gave no table: the description (or an override) has problems, or the
/// co-simulation itself failed.
enum Failure {
    Problems(String),
    Run(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Problems(m) => PyValueError::new_err(m),
            Failure::Run(m) => PyRuntimeError::new_err(m),
        }
    }
}

/// A problem list as one message, one problem a line.
fn problems_message(problems: &[Problem]) -> String {
    let lines: Vec<String> = problems.iter().map(|p| format!("  {p}")).collect();
    format!("{} problem(s):\n{}", problems.len(), lines.join("\n"))
}

/// A Python parameter value as a [`Value`]; bool is checked before int (bool is an int).
fn to_value(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Value> {
    if value.is_instance_of::<PyBool>() {
        Ok(Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        let i: i64 = value.extract()?;
        i32::try_from(i).map(Value::Integer).map_err(|_| {
            PyValueError::new_err(format!(
                "parameter {name:?}: {i} does not fit a 32-bit Integer"
            ))
        })
    } else if value.is_instance_of::<PyFloat>() {
        Ok(Value::Real(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(Value::String(value.extract()?))
    } else {
        Err(PyTypeError::new_err(format!(
            "parameter {name:?}: a value must be float, int, bool or str, not {}",
            value.get_type().name()?
        )))
    }
}

/// The overrides dict as `(name, value)` pairs in a stable (sorted) order.
fn overrides(parameters: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Value)>> {
    let mut sorted = BTreeMap::new();
    if let Some(dict) = parameters {
        for (k, v) in dict.iter() {
            let name: String = k.extract().map_err(|_| {
                PyTypeError::new_err("parameter names must be str \"<fmu>.<param>\"")
            })?;
            let value = to_value(&name, &v)?;
            sorted.insert(name, value);
        }
    }
    Ok(sorted.into_iter().collect())
}

/// Validate, load and run; no Python object is touched (runs without the interpreter).
fn simulate(
    description: PathBuf,
    parameters: Vec<(String, Value)>,
    stop: Option<f64>,
) -> Result<Timed, Failure> {
    let started = Instant::now();
    let problems = |p: Vec<Problem>| Failure::Problems(problems_message(&p));
    let mut plan = Plan::from_file(&description)
        .and_then(|plan| plan.with_overrides(&parameters, stop))
        .map_err(problems)?;
    // The signals come back as arrays: no CSV is written.
    plan.experiment.output = None;
    let validate_time = started.elapsed().as_secs_f64();
    let mut system = System::from_plan(plan).map_err(problems)?;
    let load_time = started.elapsed().as_secs_f64() - validate_time;
    let summary = system
        .run(&mut |_fraction| {})
        .map_err(|e| Failure::Run(format!("the co-simulation failed: {e}")))?;
    let freeing = Instant::now();
    drop(system);
    let free_time = freeing.elapsed().as_secs_f64();
    let mut summary = summary;
    let table = std::mem::take(&mut summary.table);
    Ok(Timed {
        summary,
        table,
        validate_time,
        load_time,
        free_time,
    })
}

/// [`simulate`] on a system kept loaded between runs: the description's plan is read
/// once, the FMUs are loaded on the first run and reset (fmi2Reset) for each later one
/// ([`System::replan`]). A failed run drops the system; the next run loads it again.
fn simulate_again(
    base: &Plan,
    loaded: &mut Option<System>,
    parameters: Vec<(String, Value)>,
    stop: Option<f64>,
) -> Result<Timed, Failure> {
    let started = Instant::now();
    let problems = |p: Vec<Problem>| Failure::Problems(problems_message(&p));
    let mut plan = base
        .clone()
        .with_overrides(&parameters, stop)
        .map_err(problems)?;
    plan.experiment.output = None;
    let validate_time = started.elapsed().as_secs_f64();
    let system = match loaded {
        Some(system) => {
            system.replan(plan).map_err(Failure::Run)?;
            system
        }
        None => loaded.insert(System::from_plan(plan).map_err(problems)?),
    };
    let load_time = started.elapsed().as_secs_f64() - validate_time;
    match system.run(&mut |_fraction| {}) {
        Ok(mut summary) => {
            let table = std::mem::take(&mut summary.table);
            Ok(Timed {
                summary,
                table,
                validate_time,
                load_time,
                free_time: 0.0,
            })
        }
        Err(e) => {
            *loaded = None;
            Err(Failure::Run(format!("the co-simulation failed: {e}")))
        }
    }
}

/// Simulator(description): a description read once, its FMUs loaded on the first run
/// and kept: `run(parameters=None, stop=None)` as the module's `run`, without the
/// per-run validation, extraction and loading (each run starts with fmi2Reset). One
/// thread at a time: concurrent calls on one Simulator raise RuntimeError.
#[pyclass(name = "Simulator", module = "hsspfc_cosim._hsspfc_cosim")]
struct Simulator {
    base: Plan,
    /// The loaded system; the lock also keeps a second thread out while one runs.
    loaded: std::sync::Mutex<Option<System>>,
}

#[pymethods]
impl Simulator {
    #[new]
    fn new(py: Python<'_>, description: PathBuf) -> PyResult<Self> {
        let base = py
            .detach(move || Plan::from_file(&description))
            .map_err(|p| Failure::Problems(problems_message(&p)))?;
        Ok(Simulator {
            base,
            loaded: std::sync::Mutex::new(None),
        })
    }

    #[pyo3(signature = (parameters=None, stop=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        parameters: Option<&Bound<'py, PyDict>>,
        stop: Option<f64>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let overrides = overrides(parameters)?;
        let timed = py.detach(move || {
            let mut loaded = match self.loaded.try_lock() {
                Ok(guard) => guard,
                Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
                Err(std::sync::TryLockError::WouldBlock) => {
                    return Err(Failure::Run(
                        "this Simulator is running in another thread".into(),
                    ))
                }
            };
            simulate_again(&self.base, &mut loaded, overrides, stop)
        })?;
        let stats = stats(py, &timed)?;
        Ok((signals(py, timed.table)?, stats))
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

/// run(description, parameters=None, stop=None) -> (signals, stats)
///
/// The Python wrapper `hsspfc_cosim.run` turns the pair into a `Result`. Raises
/// ValueError for a description with problems (all of them, one a line) and
/// RuntimeError for a failed run.
#[pyfunction]
#[pyo3(signature = (description, parameters=None, stop=None))]
fn run<'py>(
    py: Python<'py>,
    description: PathBuf,
    parameters: Option<&Bound<'py, PyDict>>,
    stop: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let overrides = overrides(parameters)?;
    // Loading and stepping run detached from the interpreter (PyO3's `allow_threads`).
    let timed = py.detach(move || simulate(description, overrides, stop))?;
    let stats = stats(py, &timed)?;
    Ok((signals(py, timed.table)?, stats))
}

#[pymodule]
fn _hsspfc_cosim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_class::<Simulator>()?;
    m.add_class::<stepping::Stepper>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
