//! Logging through the master's callback, only for enabled categories.

use crate::ffi::*;
use crate::Status;
use std::ffi::CString;

/// The master's logging function: FMI 2.0's callback struct (with a printf
/// format) or FMI 3.0's message callback and instance environment.
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(fmi2CallbackFunctions),
    Fmi3 {
        callback: fmi3_abi::fmi3LogMessageCallback,
        environment: fmi3_abi::fmi3InstanceEnvironment,
    },
}

pub struct Logger {
    sink: Option<Sink>,
    instance_name: CString,
    categories: &'static [&'static str],
    enabled: Vec<bool>,
    /// Index of `logCalls` in `categories`: asked on every call, so found once.
    calls_index: Option<usize>,
}

impl Logger {
    /// Errors are logged from the start (masters rely on the reason of an
    /// fmi2Error); every category when the master asked for logging.
    pub fn new(
        callbacks: Option<fmi2CallbackFunctions>,
        instance_name: &str,
        categories: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        let enabled = categories
            .iter()
            .map(|c| logging_on || *c == "logStatusError")
            .collect();
        Self {
            sink: callbacks.map(Sink::Fmi2),
            instance_name: CString::new(instance_name.replace('\0', " ")).unwrap_or_default(),
            categories,
            enabled,
            calls_index: categories.iter().position(|c| *c == "logCalls"),
        }
    }

    /// The logger of an FMI 3.0 instance: `fmi3LogMessageCallback` with the
    /// master's instance environment (no callback: nothing is logged).
    pub fn new_fmi3(
        callback: Option<fmi3_abi::fmi3LogMessageCallback>,
        environment: fmi3_abi::fmi3InstanceEnvironment,
        instance_name: &str,
        categories: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        let mut logger = Self::new(None, instance_name, categories, logging_on);
        logger.sink = callback.map(|callback| Sink::Fmi3 {
            callback,
            environment,
        });
        logger
    }

    pub fn enabled(&self, category: &str) -> bool {
        self.categories
            .iter()
            .position(|c| *c == category)
            .map(|i| self.enabled[i])
            .unwrap_or(false)
    }

    /// Whether `logCalls` is enabled (without comparing category names).
    #[inline]
    pub fn calls_enabled(&self) -> bool {
        self.calls_index.is_some_and(|i| self.enabled[i])
    }

    /// fmi2SetDebugLogging: no categories means all of them.
    pub fn set(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled.iter_mut().for_each(|e| *e = on);
            return Ok(());
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match self.categories.iter().position(|k| k == c) {
                Some(i) => idx.push(i),
                None => {
                    return Err(format!(
                        "unknown log category \"{c}\"; this FMU declares {:?}",
                        self.categories
                    ))
                }
            }
        }
        for i in idx {
            self.enabled[i] = on;
        }
        Ok(())
    }

    pub fn log(&self, status: Status, category: &str, message: &str) {
        if !self.enabled(category) {
            return;
        }
        self.log_always(status, category, message);
    }

    /// Used before the instance exists (fmi2Instantiate failures) and for panics.
    pub fn log_always(&self, status: Status, category: &str, message: &str) {
        let Some(sink) = self.sink else { return };
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        match sink {
            Sink::Fmi2(cb) => {
                let Some(logger) = cb.logger else { return };
                // The message goes through "%s" so that a '%' in it is not read as a format.
                unsafe {
                    logger(
                        cb.componentEnvironment,
                        self.instance_name.as_ptr(),
                        status as fmi2Status,
                        cat.as_ptr(),
                        c"%s".as_ptr(),
                        msg.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 {
                callback,
                environment,
            } => unsafe {
                callback(
                    environment,
                    status as fmi3_abi::fmi3Status,
                    cat.as_ptr(),
                    msg.as_ptr(),
                );
            },
        }
    }
}
