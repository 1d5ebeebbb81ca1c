//! Logging through the master's callback, only for enabled categories.

use crate::ffi::*;
use crate::Status;
use std::ffi::CString;

pub struct Logger {
    callbacks: Option<fmi2CallbackFunctions>,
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
            callbacks,
            instance_name: CString::new(instance_name.replace('\0', " ")).unwrap_or_default(),
            categories,
            enabled,
            calls_index: categories.iter().position(|c| *c == "logCalls"),
        }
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
        let Some(cb) = self.callbacks else { return };
        let Some(logger) = cb.logger else { return };
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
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
}
