//! `Stepper`: a description stepped from Python, one communication step at a time
//! ([`cosim::Stepper`]): what an external engine (ANDES, HELICS, a user's loop) drives.
//! The Python class `hsspfc_cosim.Simulator` delegates its stepping methods to it.

use std::path::PathBuf;
use std::sync::{Mutex, TryLockError};

use cosim::{Plan, StepError, System, Value};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::{convert, overridden, overrides, problems_message, signals};

fn step_err(e: StepError) -> PyErr {
    match e {
        StepError::Name(m) => PyValueError::new_err(m),
        StepError::State(m) => PyRuntimeError::new_err(m),
        StepError::Fmi(e) => PyRuntimeError::new_err(format!("the co-simulation failed: {e}")),
    }
}

/// Stepper(description): the description's FMUs loaded on first use and stepped from
/// outside. See `hsspfc_cosim.Simulator` for the methods.
#[pyclass(name = "Stepper", module = "hsspfc_cosim._hsspfc_cosim")]
pub struct Stepper {
    base: Plan,
    inner: Mutex<Option<cosim::Stepper>>,
}

impl Stepper {
    /// Run `f` on the loaded stepper (loading it from the base plan if needed), with the
    /// interpreter released; one thread at a time.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut cosim::Stepper) -> PyResult<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut guard = match self.inner.try_lock() {
                Ok(g) => g,
                Err(TryLockError::Poisoned(p)) => p.into_inner(),
                Err(TryLockError::WouldBlock) => {
                    return Err(PyRuntimeError::new_err(
                        "this Simulator is stepping in another thread",
                    ))
                }
            };
            let stepper = match &mut *guard {
                Some(s) => s,
                None => {
                    let system = System::from_plan(self.base.clone())
                        .map_err(|p| PyValueError::new_err(problems_message(&p)))?;
                    guard.insert(cosim::Stepper::new(system))
                }
            };
            f(stepper)
        })
    }
}

#[pymethods]
impl Stepper {
    #[new]
    fn new(py: Python<'_>, description: PathBuf) -> PyResult<Self> {
        let base = py
            .detach(move || Plan::from_file(&description))
            .map_err(|p| PyValueError::new_err(problems_message(&p)))?;
        Ok(Stepper {
            base,
            inner: Mutex::new(None),
        })
    }

    /// initialize(parameters=None, stop=None): start a run (a run being stepped is
    /// terminated first).
    #[pyo3(signature = (parameters=None, stop=None))]
    fn initialize(
        &self,
        py: Python<'_>,
        parameters: Option<&Bound<'_, PyDict>>,
        stop: Option<f64>,
    ) -> PyResult<()> {
        let overrides = overrides(parameters)?;
        let plan = overridden(self.base.clone(), &overrides, stop)
            .map_err(|p| PyValueError::new_err(problems_message(&p)))?;
        self.with(py, move |s| {
            if s.is_running() {
                s.terminate().map_err(step_err)?;
            }
            s.replan(plan).map_err(step_err)?;
            s.initialize().map_err(step_err)
        })
    }

    /// set(name, value): hold an input at a value.
    fn set(&self, py: Python<'_>, name: String, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let (value, _) = convert(&name, value)?;
        self.with(py, move |s| s.set(&name, value).map_err(step_err))
    }

    /// release(name): a held input back to its connection.
    fn release(&self, py: Python<'_>, name: String) -> PyResult<()> {
        self.with(py, move |s| s.release(&name).map_err(step_err))
    }

    /// get(name) -> float | int | bool | str
    fn get<'py>(&self, py: Python<'py>, name: String) -> PyResult<Bound<'py, PyAny>> {
        let value = self.with(py, move |s| s.get(&name).map_err(step_err))?;
        Ok(match value {
            Value::Real(x) => x.into_pyobject(py)?.into_any(),
            Value::Integer(i) => i.into_pyobject(py)?.into_any(),
            Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
            Value::String(s) => PyString::new(py, &s).into_any(),
        })
    }

    /// step(h): one communication step of h seconds.
    fn step(&self, py: Python<'_>, h: f64) -> PyResult<()> {
        self.with(py, move |s| s.step(h).map_err(step_err))
    }

    /// step_until(t): steps of the description's size until t.
    fn step_until(&self, py: Python<'_>, t: f64) -> PyResult<()> {
        self.with(py, move |s| s.step_until(t).map_err(step_err))
    }

    /// The current time [s], None before initialize().
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<Option<f64>> {
        self.with(py, |s| Ok(s.time()))
    }

    /// The stop time [s] the FMUs were (or will be) set up with.
    #[getter]
    fn stop(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(s.stop()))
    }

    /// The description's communication step [s].
    #[getter]
    fn step_size(&self) -> f64 {
        self.base.experiment.step
    }

    /// The rows recorded since initialize(), as run() gives its signals (a copy).
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let table = self.with(py, |s| {
            s.table()
                .cloned()
                .ok_or_else(|| PyRuntimeError::new_err("signals(): not initialized"))
        })?;
        signals(py, table)
    }

    /// terminate() -> signals: end the run (fmi2Terminate), the held inputs released.
    fn terminate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let table = self.with(py, |s| s.terminate().map_err(step_err))?;
        signals(py, table)
    }
}
