//! The FMU's log messages to the `log` crate.
//!
//! The variadic `fmi2CallbackLogger` is csrc/logger.c: it formats the message with
//! `vsnprintf` into a bounded buffer and calls [`cosim_fmi2_log_forward`] here. Every argument
//! an FMU passes is checked: any of the pointers may be NULL, the status may be any integer,
//! the text may be any bytes. Control characters (terminal escape codes included) are
//! escaped. No panic leaves [`cosim_fmi2_log_forward`].

use std::ffi::{c_char, c_int, c_void};

use crate::model::escape_control;

/// The C type of `fmi2CallbackLogger`.
pub type LoggerCallback = fmi2_abi::fmi2CallbackLogger;

extern "C" {
    /// csrc/logger.c
    fn cosim_fmi2_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: fmi2_abi::fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    /// Size of csrc/logger.c's message buffer, terminating NUL included.
    fn cosim_fmi2_log_buffer_bytes() -> usize;
}

/// The logger callback given to every instance (also for tests that call it directly).
pub fn logger_callback() -> LoggerCallback {
    cosim_fmi2_logger
}

/// Longest formatted message forwarded, in bytes; longer ones are cut and marked.
pub fn max_message_bytes() -> usize {
    // SAFETY: a C function without arguments returning a constant.
    unsafe { cosim_fmi2_log_buffer_bytes() }.saturating_sub(1)
}

/// The `fmi3LogMessageCallback` given to every FMI 3.0 instance: the message is a
/// complete string (no format), read up to [`max_message_bytes`] and forwarded as
/// FMI 2.0's formatted ones are. No panic leaves it.
///
/// # Safety
/// As [`cosim_fmi2_log_forward`]; `message` is NULL or NUL-terminated.
pub unsafe extern "C" fn fmi3_log_message(
    environment: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let limit = max_message_bytes();
    let mut length = 0usize;
    if !message.is_null() {
        // SAFETY: a C string: we stop at its NUL or at the limit.
        while length < limit && unsafe { *message.add(length) } != 0 {
            length += 1;
        }
    }
    // SAFETY: if the loop stopped at the limit, the byte there is readable (not yet the NUL
    // or the NUL itself, which the string has past it).
    let truncated = !message.is_null() && length == limit && unsafe { *message.add(length) } != 0;
    // SAFETY: the arguments as the caller received them; `length` bytes are readable.
    unsafe {
        cosim_fmi2_log_forward(
            environment,
            std::ptr::null(),
            status,
            category,
            message,
            length,
            truncated as c_int,
        )
    }
}

/// Longest instance name or category read from the FMU's pointers.
const MAX_NAME_BYTES: usize = 256;

/// How many of an instance's latest messages [`Environment`] keeps for
/// [`crate::Instance::take_messages`]; older ones are dropped (and counted).
pub const KEPT_MESSAGES: usize = 64;

/// One message an FMU logged, as forwarded to the `log` crate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// The instance name (the `log` target).
    pub instance: String,
    pub level: log::Level,
    /// `[category] (note) text`, control characters escaped.
    pub text: String,
}

/// What `componentEnvironment` points to: the instance's name (the `log` target) and its
/// latest [`KEPT_MESSAGES`] messages, so that a program without a `log` logger (the Python
/// package) can still tell why a call failed.
pub struct Environment {
    pub instance_name: String,
    kept: std::sync::Mutex<Kept>,
}

#[derive(Default)]
struct Kept {
    messages: std::collections::VecDeque<Message>,
    dropped: u64,
}

impl Environment {
    pub fn new(instance_name: &str) -> Environment {
        Environment {
            instance_name: instance_name.to_owned(),
            kept: std::sync::Mutex::new(Kept::default()),
        }
    }

    fn keep(&self, message: Message) {
        let mut kept = self.kept.lock().unwrap_or_else(|p| p.into_inner());
        if kept.messages.len() == KEPT_MESSAGES {
            kept.messages.pop_front();
            kept.dropped += 1;
        }
        kept.messages.push_back(message);
    }

    /// The messages kept since the last call, oldest first, and how many older ones were
    /// dropped meanwhile.
    pub fn take_messages(&self) -> (Vec<Message>, u64) {
        let mut kept = self.kept.lock().unwrap_or_else(|p| p.into_inner());
        let dropped = std::mem::take(&mut kept.dropped);
        (kept.messages.drain(..).collect(), dropped)
    }
}

/// Read a NUL-terminated string of at most `limit` bytes (then `...`); `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to readable bytes up to a NUL or `limit` bytes, whichever is first.
unsafe fn bounded_c_str(p: *const c_char, limit: usize) -> Option<String> {
    if p.is_null() {
        return None;
    }
    let mut bytes = Vec::new();
    for i in 0..=limit {
        // SAFETY: within the string (the caller's contract): we stop at its NUL.
        let b = unsafe { *p.add(i) } as u8;
        if b == 0 {
            return Some(String::from_utf8_lossy(&bytes).into_owned());
        }
        if i == limit {
            break;
        }
        bytes.push(b);
    }
    Some(format!("{}...", String::from_utf8_lossy(&bytes)))
}

/// The log level of an fmi2Status value; unknown values are warnings.
fn level_of(status: c_int) -> (log::Level, Option<String>) {
    match status {
        0 => (log::Level::Info, None),                   // fmi2OK
        1 => (log::Level::Warn, None),                   // fmi2Warning
        2 => (log::Level::Warn, Some("discard".into())), // fmi2Discard
        3 | 4 => (log::Level::Error, None),              // fmi2Error, fmi2Fatal
        5 => (log::Level::Info, Some("pending".into())), // fmi2Pending
        other => (log::Level::Warn, Some(format!("status {other}"))),
    }
}

/// Called by csrc/logger.c with the formatted message (`length` bytes, no NUL needed).
///
/// # Safety
/// `environment` is NULL or the [`Environment`] given to fmi2Instantiate; the strings are
/// NULL or NUL-terminated; `message` is NULL or `length` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn cosim_fmi2_log_forward(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    length: usize,
    truncated: c_int,
) {
    let forward = || {
        // SAFETY: the FMU passes back the componentEnvironment it was given, a live
        // Environment owned by the Instance (or NULL).
        let env = unsafe { (environment as *const Environment).as_ref() };
        let name = match env {
            Some(env) => env.instance_name.clone(),
            // SAFETY: the FMU's instanceName, NULL or a C string.
            None => unsafe { bounded_c_str(instance_name, MAX_NAME_BYTES) }
                .unwrap_or_else(|| "(unnamed FMU)".into()),
        };
        // SAFETY: NULL or a C string (the FMU's category).
        let category = unsafe { bounded_c_str(category, MAX_NAME_BYTES) };
        let text = if message.is_null() {
            "(no message)".to_owned()
        } else {
            let length = length.min(max_message_bytes());
            // SAFETY: csrc/logger.c's buffer holds `length` formatted bytes.
            let bytes = unsafe { std::slice::from_raw_parts(message as *const u8, length) };
            String::from_utf8_lossy(bytes).into_owned()
        };
        let (level, note) = level_of(status);
        let mut line = String::new();
        if let Some(c) = &category {
            line.push_str(&format!("[{}] ", escape_control(c)));
        }
        if let Some(n) = note {
            line.push_str(&format!("({n}) "));
        }
        line.push_str(&escape_control(&text));
        if truncated != 0 {
            line.push_str(" [message cut]");
        }
        let target = escape_control(&name);
        log::log!(target: &target, level, "{line}");
        if let Some(env) = env {
            env.keep(Message {
                instance: target.into_owned(),
                level,
                text: line,
            });
        }
    };
    // A panic (in a `log` implementation, say) must not unwind into the FMU's C code.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(forward));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_cover_every_status() {
        assert_eq!(level_of(0).0, log::Level::Info);
        assert_eq!(level_of(3).0, log::Level::Error);
        assert_eq!(level_of(5).1.as_deref(), Some("pending"));
        assert_eq!(level_of(-7).1.as_deref(), Some("status -7"));
    }
}
