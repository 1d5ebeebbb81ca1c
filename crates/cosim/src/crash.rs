//! The crash guard of an in-process run: a segmentation fault, a bus error, an abort (or an
//! illegal instruction or arithmetic trap) inside an FMU ends the process, but the rows
//! already computed are kept.
//!
//! [`CsvRecorder::guard_crashes`](crate::CsvRecorder::guard_crashes) installs handlers for
//! SIGSEGV, SIGBUS, SIGABRT, SIGILL and SIGFPE. The handler does only what is
//! async-signal-safe: it `write`s the rows still in the recorder's buffer (whole rows only)
//! to the recorder's temporary file, `rename`s that file to `<output>.partial`, `write`s
//! one line to stderr saying so, and ends the process with `_exit(4)` (the exit status
//! `cosim run --isolate` gives a crashed child). All it needs (the file descriptor, the
//! buffer, the two paths as C strings, the messages) is prepared before the run; the
//! buffer never moves while guarded (its capacity is reserved up front).
//!
//! This is the one piece of process-global state of the library, as a signal handler
//! needs: the guard of the (single) guarded recorder, published through an atomic pointer.
//! The guard is intentionally leaked when the recorder ends (a few hundred bytes per run),
//! so that a handler running on another thread never reads freed memory. Unix only; on
//! other platforms guarding does nothing.

use std::{
    ffi::CString,
    path::Path,
    sync::atomic::{AtomicPtr, AtomicUsize, Ordering},
};

/// What the handler reads: all prepared before the run.
pub(crate) struct Guard {
    fd: i32,
    /// The recorder's row buffer: `len` bytes of whole rows not yet written.
    buffer: *const u8,
    pub(crate) len: AtomicUsize,
    temp: CString,
    partial: CString,
    /// One message per handled signal, `(signal, line)`.
    messages: Vec<(i32, Vec<u8>)>,
}

/// The guard of the running recorder, or null.
static ACTIVE: AtomicPtr<Guard> = AtomicPtr::new(std::ptr::null_mut());

#[cfg(unix)]
const SIGNALS: [(i32, &str); 5] = [
    (libc::SIGSEGV, "SIGSEGV (segmentation fault)"),
    (libc::SIGBUS, "SIGBUS (bus error)"),
    (libc::SIGABRT, "SIGABRT (abort)"),
    (libc::SIGILL, "SIGILL (illegal instruction)"),
    (libc::SIGFPE, "SIGFPE (arithmetic trap)"),
];

/// The path of the partial output of `output`: `<output>.partial`.
pub fn partial_path(output: &Path) -> std::path::PathBuf {
    let mut name = output.as_os_str().to_owned();
    name.push(".partial");
    name.into()
}

/// Publish a guard for the recorder writing `temp` (open as `fd`) whose row buffer starts
/// at `buffer`, and install the handlers (once per process). Returns the guard, which the
/// recorder updates (`len`) and ends with [`end`].
#[cfg(unix)]
pub(crate) fn begin(
    fd: i32,
    buffer: *const u8,
    temp: &Path,
    output: &Path,
) -> Result<&'static Guard, String> {
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes())
            .map_err(|_| format!("{}: the path contains NUL", p.display()))
    };
    let partial = partial_path(output);
    let messages = SIGNALS
        .iter()
        .map(|&(signal, name)| {
            let line = format!(
                "cosim: error: signal {name} inside the co-simulation (a crash in an FMU?); \
                 the rows computed so far are in {}\n",
                partial.display()
            );
            (signal, line.into_bytes())
        })
        .collect();
    let guard: &'static Guard = Box::leak(Box::new(Guard {
        fd,
        buffer,
        len: AtomicUsize::new(0),
        temp: c(temp)?,
        partial: c(&partial)?,
        messages,
    }));
    install();
    let previous = ACTIVE.swap(guard as *const Guard as *mut Guard, Ordering::SeqCst);
    if !previous.is_null() {
        // Another recorder was guarded: the latest one wins (the binary has one).
        log::warn!(target: "cosim", "a second recorder is guarded; the first is not any more");
    }
    Ok(guard)
}

#[cfg(not(unix))]
pub(crate) fn begin(
    _fd: i32,
    _buffer: *const u8,
    _temp: &Path,
    _output: &Path,
) -> Result<&'static Guard, String> {
    Err("crash guarding needs a Unix system".into())
}

/// Stop guarding with `guard` (if it is still the active one).
pub(crate) fn end(guard: &'static Guard) {
    let _ = ACTIVE.compare_exchange(
        guard as *const Guard as *mut Guard,
        std::ptr::null_mut(),
        Ordering::SeqCst,
        Ordering::SeqCst,
    );
}

#[cfg(unix)]
fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        for &(signal, _) in &SIGNALS {
            // SAFETY: a zeroed sigaction is valid; the handler is async-signal-safe (see
            // on_crash); SA_ONSTACK lets it run on the alternate stack Rust's runtime
            // installs, so a stack overflow in an FMU is handled too.
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_crash as extern "C" fn(libc::c_int) as usize;
                action.sa_flags = libc::SA_ONSTACK;
                libc::sigemptyset(&mut action.sa_mask);
                libc::sigaction(signal, &action, std::ptr::null_mut());
            }
        }
    });
}

/// The handler: only async-signal-safe calls (write, rename, signal, raise, _exit).
#[cfg(unix)]
extern "C" fn on_crash(signal: libc::c_int) {
    let guard = ACTIVE.swap(std::ptr::null_mut(), Ordering::SeqCst);
    // SAFETY: a published guard is leaked, never freed: valid for the process's life. The
    // buffer holds `len` initialized bytes and does not move while guarded.
    unsafe {
        if guard.is_null() {
            // Not guarding: the default action (the signal ends the process as before).
            libc::signal(signal, libc::SIG_DFL);
            libc::raise(signal);
            return;
        }
        let g = &*guard;
        let len = g.len.load(Ordering::Acquire);
        let mut written = 0;
        while written < len {
            let n = libc::write(g.fd, g.buffer.add(written).cast(), len - written);
            if n <= 0 {
                break;
            }
            written += n as usize;
        }
        libc::rename(g.temp.as_ptr(), g.partial.as_ptr());
        if let Some((_, line)) = g.messages.iter().find(|(s, _)| *s == signal) {
            libc::write(2, line.as_ptr().cast(), line.len());
        }
        libc::_exit(4);
    }
}
