//! `cosim run --isolate`: the FMUs run in a child process (this binary again, with
//! `--rows-to-stdout`), so that an FMU that crashes the process it lives in cannot take
//! the master down with it.
//!
//! The child streams its CSV rows through a pipe, flushed row by row; the master writes
//! every complete row it receives to a temporary file beside the output and renames it
//! into place when the child is gone, however it ended. The child extracts its FMUs into a
//! scratch folder the master owns, removed afterwards even when the child was killed.
//! SIGINT and SIGTERM reach both processes; the child saves its rows as it does when run
//! directly, and the master keeps reading until the pipe closes.

use std::{
    ffi::OsString,
    io::{BufRead, BufReader, Write},
    path::Path,
    process::{Command, ExitStatus, Stdio},
};

/// Exit status when the child died from a signal or could not be run.
pub const CHILD_DIED: i32 = 4;

/// Run `description` (validated by the caller, with the changes of `child_args`) in a
/// child process, writing its rows to `output`.
pub fn supervise(
    description: &Path,
    child_args: &[String],
    output: Option<std::path::PathBuf>,
    quiet: bool,
) -> i32 {
    match supervise_child(description, child_args, output.as_deref(), quiet) {
        Ok(code) => code,
        Err(message) => {
            eprintln!(
                "cosim: error: --isolate: {}",
                cosim::model::escape_control(&message)
            );
            CHILD_DIED
        }
    }
}

fn supervise_child(
    description: &Path,
    child_args: &[String],
    output: Option<&Path>,
    quiet: bool,
) -> Result<i32, String> {
    use std::sync::{atomic::AtomicBool, Arc};
    // The master itself only waits for the child: a signal must not end it first.
    let interrupted = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(signal, Arc::clone(&interrupted));
    }
    let scratch = tempfile::Builder::new()
        .prefix("cosim-isolate-")
        .tempdir()
        .map_err(|e| format!("cannot create a scratch folder: {e}"))?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let mut command = Command::new(exe);
    command
        .arg("run")
        .arg(description)
        .arg("--rows-to-stdout")
        .args(child_args.iter().map(OsString::from))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    // The child's temporary folders (the extracted FMUs) go into the scratch folder.
    for var in ["TMPDIR", "TMP", "TEMP"] {
        command.env(var, scratch.path());
    }
    let mut child = command
        .spawn()
        .map_err(|e| format!("cannot start the child process: {e}"))?;
    let pipe = child.stdout.take().ok_or("the child has no output pipe")?;

    let mut file = match output {
        Some(out) => Some(temporary_beside(out)?),
        None => None,
    };
    let mut reader = BufReader::new(pipe);
    let mut line = Vec::new();
    let (mut lines, mut last_line) = (0u64, Vec::new());
    let mut write_error = None;
    loop {
        line.clear();
        match reader.read_until(b'\n', &mut line) {
            Ok(0) => break,
            Ok(_) if line.ends_with(b"\n") => {
                if let (Some(f), None) = (&mut file, &write_error) {
                    if let Err(e) = f.write_all(&line) {
                        write_error = Some(e.to_string());
                    }
                }
                lines += 1;
                std::mem::swap(&mut last_line, &mut line);
            }
            // A row cut off by the child's end is not a row.
            Ok(_) => break,
            Err(e) => return Err(format!("reading the child's rows: {e}")),
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for the child: {e}"))?;
    let rows = lines.saturating_sub(1);
    let last_time = std::str::from_utf8(&last_line)
        .ok()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.trim().parse::<f64>().ok())
        .filter(|_| rows > 0);

    let written = match (file, output, write_error) {
        (_, _, Some(e)) => {
            eprintln!("cosim: error: writing the rows: {e}");
            None
        }
        (Some(f), Some(out), None) if rows > 0 => match f.persist(out) {
            Ok(_) => Some(out),
            Err(e) => {
                eprintln!("cosim: error: {}: {}", out.display(), e.error);
                None
            }
        },
        _ => None,
    };
    drop(scratch);
    Ok(report(status, rows, last_time, written, quiet))
}

/// A temporary file in the output's folder (created with it), renamed into place later.
fn temporary_beside(out: &Path) -> Result<tempfile::NamedTempFile, String> {
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    tempfile::Builder::new()
        .prefix(".cosim-isolate-")
        .suffix(".part")
        .tempfile_in(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))
}

/// The master's status: the child's own when it exited, [`CHILD_DIED`] when a signal ended it.
fn report(
    status: ExitStatus,
    rows: u64,
    last_time: Option<f64>,
    written: Option<&Path>,
    quiet: bool,
) -> i32 {
    if let Some(code) = status.code() {
        // The child has reported why it stopped; where its rows went is said here.
        match written {
            Some(out) if code != 0 => eprintln!(
                "cosim: --isolate: wrote the {rows} rows received (up to t = {} s) to {}",
                last_time.unwrap_or(f64::NAN),
                out.display()
            ),
            Some(out) if !quiet => eprintln!("cosim: wrote {} ({rows} rows)", out.display()),
            _ => {}
        }
        return code;
    }
    let how = signal_name(status);
    eprintln!("cosim: error: the process running the FMUs died ({how})");
    match (written, last_time) {
        (Some(out), Some(t)) => eprintln!(
            "cosim: wrote the {rows} rows received before it died (up to t = {t} s) to {}",
            out.display()
        ),
        _ => eprintln!("cosim: no row had been received; no output written"),
    }
    CHILD_DIED
}

#[cfg(unix)]
fn signal_name(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match status.signal() {
        Some(11) => "signal 11, SIGSEGV: a segmentation fault".into(),
        Some(6) => "signal 6, SIGABRT: an abort".into(),
        Some(9) => "signal 9, SIGKILL".into(),
        Some(7) => "signal 7, SIGBUS".into(),
        Some(8) => "signal 8, SIGFPE".into(),
        Some(s) => format!("signal {s}"),
        None => format!("{status}"),
    }
}

#[cfg(not(unix))]
fn signal_name(status: ExitStatus) -> String {
    format!("{status}")
}
