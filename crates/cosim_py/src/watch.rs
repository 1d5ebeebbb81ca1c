//! What runs between macro steps while the interpreter is released: Ctrl-C and the
//! progress callback.
//!
//! [`Watched`] records the rows in memory ([`MemoryRecorder`]) and, at most every
//! [`CHECK_EVERY`] of wall time, takes the interpreter back for a moment: in the main thread
//! it runs Python's signal handlers (`PyErr_CheckSignals`, so Ctrl-C raises
//! KeyboardInterrupt there), and it calls the progress callback with the fraction done.
//! An exception from either sets the interrupt flag the master checks before every macro
//! step, so the run stops within one step and the rows so far are kept.

use std::{
    sync::atomic::{AtomicBool, Ordering},
    time::{Duration, Instant},
};

use cosim::{Error, MemoryRecorder, Recorder};
use pyo3::prelude::*;

/// How often signals are checked and the progress callback called (well within the 0.5 s
/// a Ctrl-C may take).
pub const CHECK_EVERY: Duration = Duration::from_millis(100);

pub struct Watched<'a> {
    pub memory: MemoryRecorder,
    /// Check signals (only the main thread receives them).
    signals: bool,
    progress: Option<&'a Py<PyAny>>,
    interrupt: &'a AtomicBool,
    /// The exception that stopped the run (KeyboardInterrupt, or the callback's).
    pub error: Option<PyErr>,
    total: u64,
    rows: u64,
    last: Instant,
}

impl<'a> Watched<'a> {
    pub fn new(signals: bool, progress: Option<&'a Py<PyAny>>, interrupt: &'a AtomicBool) -> Self {
        Watched {
            memory: MemoryRecorder::default(),
            signals,
            progress,
            interrupt,
            error: None,
            total: 0,
            rows: 0,
            last: Instant::now(),
        }
    }

    fn fraction(&self) -> f64 {
        if self.total <= 1 {
            1.0
        } else {
            (self.rows.saturating_sub(1)) as f64 / (self.total - 1) as f64
        }
    }

    /// Check signals and report progress now (with the interpreter taken back).
    pub fn check(&mut self) {
        if self.error.is_some() || (!self.signals && self.progress.is_none()) {
            return;
        }
        let fraction = self.fraction();
        let (signals, progress) = (self.signals, self.progress);
        let result = Python::attach(|py| -> PyResult<()> {
            if signals {
                py.check_signals()?;
            }
            if let Some(callback) = progress {
                callback.call1(py, (fraction,))?;
            }
            Ok(())
        });
        if let Err(e) = result {
            self.error = Some(e);
            self.interrupt.store(true, Ordering::Relaxed);
        }
    }

    /// The progress callback once more at the end of a complete run (fraction 1).
    pub fn finish(&mut self) {
        if self.error.is_none() && self.progress.is_some() {
            self.rows = self.total;
            let signals = std::mem::replace(&mut self.signals, false);
            self.check();
            self.signals = signals;
        }
    }
}

impl Recorder for Watched<'_> {
    fn begin(&mut self, columns: &[String], rows: u64) -> Result<(), Error> {
        self.total = rows;
        self.rows = 0;
        self.memory.begin(columns, rows)
    }

    fn row(&mut self, values: &[f64]) -> Result<(), Error> {
        self.memory.row(values)?;
        self.rows += 1;
        if self.last.elapsed() >= CHECK_EVERY {
            self.last = Instant::now();
            self.check();
        }
        Ok(())
    }
}
