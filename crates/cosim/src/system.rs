//! Loaded FMUs and the fixed-step Gauss–Seidel master loop.

use std::{
    collections::HashMap,
    ffi::CString,
    fmt,
    io::Write,
    path::{Path, PathBuf},
    sync::{
        atomic::{AtomicBool, Ordering},
        Arc,
    },
    time::{Duration, Instant},
};

pub mod stepping;

use crate::{
    description::{Plan, Problem, Value, VarRef},
    import::{Instance, Library, Status},
    model::{ModelDescription, VarType},
};

/// A run-time error: which FMU failed in which call at which time.
#[derive(Debug)]
pub enum Error {
    /// An FMI call returned Discard, Error or Fatal (the FMU's logger has been forwarded to
    /// the `log` crate with the reason).
    Fmi {
        fmu: String,
        call: &'static str,
        time: f64,
        status: Status,
    },
    /// Writing the CSV failed.
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The interrupt flag given to [`System::run_with`] was set (SIGINT, SIGTERM in the
    /// `cosim` binary); the macro step from `time` was not taken.
    Interrupted { time: f64 },
    /// The recorded table does not fit in memory.
    OutOfMemory { bytes: u64 },
    /// An earlier call returned fmi2Fatal: the system cannot run again.
    Unusable { fmu: String },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Fmi {
                fmu,
                call,
                time,
                status,
            } => {
                // The status in the call's standard: fmi3Error for an fmi3 function.
                let status = status.to_string();
                let status = match call.starts_with("fmi3") {
                    true => status.replacen("fmi2", "fmi3", 1),
                    false => status,
                };
                write!(f, "FMU \"{fmu}\": {call} at t = {time} returned {status}")
            }
            Error::Io { path, error } => write!(f, "{}: {error}", path.display()),
            Error::Interrupted { time } => write!(f, "interrupted at t = {time}"),
            Error::OutOfMemory { bytes } => {
                write!(f, "cannot allocate {bytes} bytes for the recorded table")
            }
            Error::Unusable { fmu } => write!(
                f,
                "FMU \"{fmu}\" returned fmi2Fatal earlier: no further call is allowed"
            ),
        }
    }
}

impl std::error::Error for Error {}

/// One FMU loaded through [`crate::import`] and instantiated for Co-Simulation.
pub struct Fmu {
    pub name: String,
    pub model: ModelDescription,
    /// The instance; it keeps its [`Library`] (and the extracted folder) alive.
    pub instance: Instance,
}

impl Fmu {
    /// Extract, load and instantiate an FMU (`instance_name` is passed to fmi2Instantiate).
    pub fn load(path: &Path, instance_name: &str, logging_on: bool) -> Result<Fmu, String> {
        Self::instantiate(&Library::load(path)?, instance_name, logging_on)
    }

    /// A new instance of an already loaded FMU.
    pub fn instantiate(
        library: &Arc<Library>,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<Fmu, String> {
        let instance = library.instantiate(instance_name, false, logging_on)?;
        Ok(Fmu {
            name: instance_name.to_owned(),
            model: library.model().clone(),
            instance,
        })
    }

    /// Path of the extracted FMU on disk.
    pub fn extracted_dir(&self) -> &Path {
        self.instance.library().extracted_dir()
    }
}

/// The recorded signals, row-major, in memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// `time` followed by `<fmu>.<var>` for each recorded signal.
    pub columns: Vec<String>,
    /// Row-major values, `columns.len()` per row.
    pub data: Vec<f64>,
}

impl Table {
    pub fn n_rows(&self) -> usize {
        if self.columns.is_empty() {
            0
        } else {
            self.data.len() / self.columns.len()
        }
    }

    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.columns.len();
        &self.data[i * n..(i + 1) * n]
    }

    /// A column by name (`time` or `<fmu>.<var>`).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        let n = self.columns.len();
        Some(self.data.iter().skip(j).step_by(n).copied().collect())
    }

    /// The last value of a column.
    pub fn last(&self, name: &str) -> Option<f64> {
        let j = self.columns.iter().position(|c| c == name)?;
        let r = self.n_rows().checked_sub(1)?;
        Some(self.row(r)[j])
    }

    /// Write as CSV with full precision (shortest representation that round-trips).
    pub fn write_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        write_csv_header(w, &self.columns)?;
        for r in 0..self.n_rows() {
            write_csv_row(w, self.row(r))?;
        }
        Ok(())
    }
}

/// The CSV header line: `time` and the recorded columns, quoted where RFC 4180 needs it.
pub fn write_csv_header(w: &mut impl Write, columns: &[String]) -> std::io::Result<()> {
    let header: Vec<std::borrow::Cow<str>> = columns.iter().map(|c| csv_field(c)).collect();
    writeln!(w, "{}", header.join(","))
}

/// One CSV row, each value in the shortest form that parses back to the same `f64`.
pub fn write_csv_row(w: &mut impl Write, row: &[f64]) -> std::io::Result<()> {
    for (j, x) in row.iter().enumerate() {
        if j > 0 {
            w.write_all(b",")?;
        }
        write!(w, "{x:?}")?;
    }
    w.write_all(b"\n")
}

/// Where the rows of a run go: [`MemoryRecorder`] (a [`Table`], what [`System::run`] uses)
/// or [`CsvRecorder`] (streamed to a CSV file, what the `cosim` binary uses).
pub trait Recorder {
    /// Called once per run before the first row: the column names and the number of rows a
    /// complete run records.
    fn begin(&mut self, columns: &[String], rows: u64) -> Result<(), Error>;
    /// One row: the time, then the recorded signals.
    fn row(&mut self, values: &[f64]) -> Result<(), Error>;
}

/// Keeps the rows in a [`Table`] (allocated once, up front, or [`Error::OutOfMemory`]).
#[derive(Debug, Default)]
pub struct MemoryRecorder {
    pub table: Table,
}

impl Recorder for MemoryRecorder {
    fn begin(&mut self, columns: &[String], rows: u64) -> Result<(), Error> {
        let values = rows.saturating_mul(columns.len() as u64);
        let bytes = values.saturating_mul(8);
        self.table = Table {
            columns: columns.to_vec(),
            data: Vec::new(),
        };
        usize::try_from(values)
            .ok()
            .and_then(|v| self.table.data.try_reserve_exact(v).ok())
            .ok_or(Error::OutOfMemory { bytes })
    }
    fn row(&mut self, values: &[f64]) -> Result<(), Error> {
        self.table.data.extend_from_slice(values);
        Ok(())
    }
}

/// Streams rows to a CSV file: they are written to a temporary file in the output's folder
/// (`.<name>.<pid>.part`, created with its folder by [`CsvRecorder::create`]), which
/// [`CsvRecorder::commit`] renames into place. Until then an earlier file at the output is
/// untouched; dropped without a commit, the temporary file is removed.
///
/// Rows are buffered whole and written to the temporary file at least every
/// [`CsvRecorder::FLUSH_INTERVAL`] and every [`CsvRecorder::FLUSH_BYTES`], so the file
/// always ends with a complete row, and a process killed part-way leaves at most a second
/// of rows unwritten. [`CsvRecorder::guard_crashes`] keeps even those when an FMU crashes
/// the process (see [`crate::crash`]).
pub struct CsvRecorder {
    path: PathBuf,
    temp: PathBuf,
    file: Option<std::fs::File>,
    /// Whole rows not yet written to `file`.
    buffer: Vec<u8>,
    last_flush: Instant,
    rows: u64,
    last_time: Option<f64>,
    flush_each_row: bool,
    guard: Option<&'static crate::crash::Guard>,
}

impl CsvRecorder {
    /// Rows are written to the temporary file at least this often.
    pub const FLUSH_INTERVAL: Duration = Duration::from_secs(1);
    /// ... and whenever this many bytes of rows are buffered.
    pub const FLUSH_BYTES: usize = 64 << 10;

    /// Create the temporary file next to `path` (and the folder, if needed).
    pub fn create(path: &Path) -> Result<CsvRecorder, Error> {
        let io_err = |error| Error::Io {
            path: path.to_owned(),
            error,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(io_err)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let mut attempt = 0u32;
        loop {
            let temp = dir.join(format!(".{name}.{}.{attempt}.part", std::process::id()));
            match std::fs::File::create_new(&temp) {
                Ok(file) => {
                    return Ok(CsvRecorder {
                        path: path.to_owned(),
                        temp,
                        file: Some(file),
                        buffer: Vec::with_capacity(2 * Self::FLUSH_BYTES),
                        last_flush: Instant::now(),
                        rows: 0,
                        last_time: None,
                        flush_each_row: false,
                        guard: None,
                    })
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                    attempt += 1
                }
                Err(e) => return Err(io_err(e)),
            }
        }
    }

    /// Keep the rows if an FMU crashes the process (SIGSEGV, SIGBUS, SIGABRT, SIGILL,
    /// SIGFPE) while this recorder is in use: the handler writes the buffered rows, renames
    /// the temporary file to `<output>.partial`, says so on stderr and exits with status 4
    /// (see [`crate::crash`]). For a process that runs one co-simulation at a time, such as
    /// the `cosim` binary; the guard ends with the recorder.
    pub fn guard_crashes(&mut self) -> Result<(), Error> {
        #[cfg(unix)]
        {
            use std::os::fd::AsRawFd;
            let Some(file) = &self.file else {
                return Ok(());
            };
            let guard = crate::crash::begin(
                file.as_raw_fd(),
                self.buffer.as_ptr(),
                &self.temp,
                &self.path,
            )
            .map_err(|e| Error::Io {
                path: self.path.clone(),
                error: std::io::Error::other(e),
            })?;
            self.guard = Some(guard);
        }
        Ok(())
    }

    /// Flush every row to the temporary file at once (for a watchdog that may have to
    /// commit from another thread, see [`CsvRecorder::temp_path`]).
    pub fn set_flush_each_row(&mut self, on: bool) {
        self.flush_each_row = on;
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary file the rows are written to.
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Time of the last row written.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    fn io_err(&self, error: std::io::Error) -> Error {
        Error::Io {
            path: self.path.clone(),
            error,
        }
    }

    /// Write the buffered rows to the temporary file.
    fn flush(&mut self) -> std::io::Result<()> {
        let Some(file) = self.file.as_mut() else {
            return Err(std::io::Error::other("already committed"));
        };
        file.write_all(&self.buffer)?;
        if let Some(g) = self.guard {
            g.len.store(0, Ordering::Release);
        }
        self.buffer.clear();
        self.last_flush = Instant::now();
        Ok(())
    }

    fn unguard(&mut self) {
        if let Some(g) = self.guard.take() {
            crate::crash::end(g);
        }
    }

    /// Flush, close and rename the temporary file into place.
    pub fn commit(mut self) -> Result<PathBuf, Error> {
        let flushed = self.flush();
        self.unguard();
        if let Err(e) = flushed {
            let _ = std::fs::remove_file(&self.temp);
            self.file = None;
            return Err(self.io_err(e));
        }
        // Closed here (a process killed later leaves a complete file).
        drop(self.file.take());
        if let Err(e) = std::fs::rename(&self.temp, &self.path) {
            let _ = std::fs::remove_file(&self.temp);
            return Err(self.io_err(e));
        }
        Ok(self.path.clone())
    }
}

impl Recorder for CsvRecorder {
    fn begin(&mut self, columns: &[String], _rows: u64) -> Result<(), Error> {
        let r = write_csv_header(&mut self.buffer, columns).and_then(|()| self.flush());
        r.map_err(|e| self.io_err(e))
    }
    fn row(&mut self, values: &[f64]) -> Result<(), Error> {
        if self.file.is_none() {
            return Err(self.io_err(std::io::Error::other("already committed")));
        }
        let before = self.buffer.as_ptr();
        write_csv_row(&mut self.buffer, values).map_err(|e| self.io_err(e))?;
        if let Some(g) = self.guard {
            if self.buffer.as_ptr() != before {
                // The buffer grew and moved: stop guarding rather than let the handler read
                // the old one (rows are then flushed as usual, no longer on a crash).
                self.unguard();
                log::warn!(target: "cosim", "rows longer than the CSV buffer: the crash guard is off");
            } else {
                g.len.store(self.buffer.len(), Ordering::Release);
            }
        }
        self.rows += 1;
        self.last_time = values.first().copied();
        if self.flush_each_row
            || self.buffer.len() >= Self::FLUSH_BYTES
            || self.last_flush.elapsed() >= Self::FLUSH_INTERVAL
        {
            self.flush().map_err(|e| self.io_err(e))?;
        }
        Ok(())
    }
}

impl Drop for CsvRecorder {
    fn drop(&mut self) {
        self.unguard();
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// A CSV field per RFC 4180: quoted (with `"` doubled) if it holds a comma, a quote or a
/// line break.
pub fn csv_field(field: &str) -> std::borrow::Cow<'_, str> {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\"")).into()
    } else {
        field.into()
    }
}

/// What a run did and how fast.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Macro (communication) steps.
    pub steps: u64,
    /// fmi2DoStep calls (steps × FMUs).
    pub do_steps: u64,
    /// Wall time of initialization and stepping (with [`System::run`], writing the CSV is
    /// excluded; with [`System::run_with`], the recorder's work is included).
    pub wall_time: Duration,
    pub do_steps_per_second: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
    pub simulated_time: f64,
    /// The CSV written, if an output was given.
    pub output: Option<PathBuf>,
    pub table: Table,
    /// With [`System::set_timing`]: wall time per FMU in the step loop (its
    /// fmi2SetXXX, fmi2DoStep and fmi2GetXXX calls), in declaration order.
    pub fmu_times: Option<Vec<(String, Duration)>>,
}

impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} steps, {} doSteps in {:.3} s wall: {:.0} doSteps/s, real-time factor {:.1}",
            self.steps,
            self.do_steps,
            self.wall_time.as_secs_f64(),
            self.do_steps_per_second,
            self.real_time_factor
        )
    }
}

/// Where a recorded column's value lives.
#[derive(Clone, Copy)]
enum Slot {
    Real(usize),
    Int(usize),
    Bool(usize),
}

/// Pre-resolved value references and value buffers of one FMU.
#[derive(Default)]
struct Io {
    in_real_vr: Vec<u32>,
    in_real: Vec<f64>,
    in_int_vr: Vec<u32>,
    in_int: Vec<i32>,
    in_bool_vr: Vec<u32>,
    in_bool: Vec<i32>,
    /// Everything read after each doStep: outputs feeding connections and recorded signals.
    out_real_vr: Vec<u32>,
    out_real: Vec<f64>,
    out_int_vr: Vec<u32>,
    out_int: Vec<i32>,
    out_bool_vr: Vec<u32>,
    out_bool: Vec<i32>,
}

/// A connection resolved to buffer slots.
#[derive(Clone, Copy)]
enum Link {
    /// (source FMU, its out_real index) → destination in_real index; gain, offset.
    Real {
        src: usize,
        from: usize,
        to: usize,
        gain: f64,
        offset: f64,
    },
    Int {
        src: usize,
        from: usize,
        to: usize,
    },
    Bool {
        src: usize,
        from: usize,
        to: usize,
    },
}

/// A validated, loaded co-simulation: FMUs, connections, recorded signals.
pub struct System {
    plan: Plan,
    fmus: Vec<Fmu>,
    io: Vec<Io>,
    /// Incoming links per destination FMU.
    links: Vec<Vec<Link>>,
    record: Vec<(usize, Slot)>,
    used: bool,
    timing: bool,
    /// The row being recorded.
    row: Vec<f64>,
}

/// The error of `fmu`'s `call` (named as FMI 2.0 does; an FMI 3.0 FMU's error names the
/// FMI 3.0 function).
/// The error of a failed call, for `map_err`: nothing is allocated unless the
/// call failed (the step loop builds one for every call).
fn fmi_err<'a>(fmu: &'a Fmu, call: &'static str, time: f64) -> impl Fn(Status) -> Error + 'a {
    move |status| Error::Fmi {
        fmu: fmu.name.clone(),
        call: fmu.instance.call_name(call),
        time,
        status,
    }
}

fn slot_of(io: &mut Io, vr: u32, t: VarType) -> Slot {
    fn find(vrs: &mut Vec<u32>, vals_len: &mut usize, vr: u32) -> usize {
        if let Some(i) = vrs.iter().position(|&v| v == vr) {
            i
        } else {
            vrs.push(vr);
            *vals_len += 1;
            vrs.len() - 1
        }
    }
    match t {
        VarType::Real => {
            let mut n = io.out_real.len();
            let i = find(&mut io.out_real_vr, &mut n, vr);
            io.out_real.resize(n, 0.0);
            Slot::Real(i)
        }
        VarType::Integer | VarType::Enumeration => {
            let mut n = io.out_int.len();
            let i = find(&mut io.out_int_vr, &mut n, vr);
            io.out_int.resize(n, 0);
            Slot::Int(i)
        }
        VarType::Boolean => {
            let mut n = io.out_bool.len();
            let i = find(&mut io.out_bool_vr, &mut n, vr);
            io.out_bool.resize(n, 0);
            Slot::Bool(i)
        }
        VarType::String => unreachable!("validated: no String signals"),
    }
}

impl System {
    /// Read, validate and load a description file. All problems are returned together.
    pub fn from_file(path: impl AsRef<Path>) -> Result<System, Vec<Problem>> {
        let plan = Plan::from_file(path)?;
        Self::from_plan(plan)
    }

    /// Load the FMUs of a validated plan.
    pub fn from_plan(plan: Plan) -> Result<System, Vec<Problem>> {
        let mut fmus = Vec::new();
        let mut problems = Vec::new();
        // One extraction and one loaded library per archive, whatever the number of
        // [[fmu]] entries naming it; each entry gets its own instance.
        let mut libraries: HashMap<PathBuf, Arc<Library>> = HashMap::new();
        for (i, spec) in plan.fmus.iter().enumerate() {
            let key = std::fs::canonicalize(&spec.path).unwrap_or_else(|_| spec.path.clone());
            let library = match libraries.get(&key) {
                Some(l) => Ok(Arc::clone(l)),
                None => Library::load(&spec.path).inspect(|l| {
                    libraries.insert(key, Arc::clone(l));
                }),
            };
            match library.and_then(|l| Fmu::instantiate(&l, &spec.name, spec.logging)) {
                Ok(f) => fmus.push(f),
                Err(message) => problems.push(Problem {
                    file: plan.file.clone(),
                    line: None,
                    entry: format!("[[fmu]] #{} \"{}\"", i + 1, spec.name),
                    message: format!("{}: {message}", spec.path.display()),
                }),
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut io: Vec<Io> = (0..fmus.len()).map(|_| Io::default()).collect();
        let mut links: Vec<Vec<Link>> = vec![Vec::new(); fmus.len()];
        for c in &plan.connections {
            let fv = plan.variable(c.from).clone();
            let tv = plan.variable(c.to).clone();
            let from = slot_of(&mut io[c.from.fmu], fv.value_reference, fv.var_type);
            let dst = &mut io[c.to.fmu];
            let link = match from {
                Slot::Real(from) => {
                    dst.in_real_vr.push(tv.value_reference);
                    dst.in_real.push(0.0);
                    Link::Real {
                        src: c.from.fmu,
                        from,
                        to: dst.in_real.len() - 1,
                        gain: c.gain,
                        offset: c.offset,
                    }
                }
                Slot::Int(from) => {
                    dst.in_int_vr.push(tv.value_reference);
                    dst.in_int.push(0);
                    Link::Int {
                        src: c.from.fmu,
                        from,
                        to: dst.in_int.len() - 1,
                    }
                }
                Slot::Bool(from) => {
                    dst.in_bool_vr.push(tv.value_reference);
                    dst.in_bool.push(0);
                    Link::Bool {
                        src: c.from.fmu,
                        from,
                        to: dst.in_bool.len() - 1,
                    }
                }
            };
            links[c.to.fmu].push(link);
        }
        let record = plan
            .record
            .iter()
            .map(|&VarRef { fmu, var }| {
                let v = &plan.fmus[fmu].model.variables[var];
                (fmu, slot_of(&mut io[fmu], v.value_reference, v.var_type))
            })
            .collect();
        Ok(System {
            plan,
            fmus,
            io,
            links,
            record,
            used: false,
            timing: false,
            row: Vec::new(),
        })
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Run this loaded system next with another plan of the same system: other parameter
    /// values, another stop time or output. The FMUs stay loaded; the next [`System::run`]
    /// resets them (fmi2Reset restores their start values) and sets the new plan's
    /// parameters, so the result is that of a system built from `plan`. Refused, leaving
    /// the current plan, when the FMUs (names, archives), connections or recorded signals
    /// differ.
    pub fn replan(&mut self, plan: Plan) -> Result<(), String> {
        let same_fmus = plan.fmus.len() == self.plan.fmus.len()
            && plan
                .fmus
                .iter()
                .zip(&self.plan.fmus)
                .all(|(a, b)| a.name == b.name && a.path == b.path && a.logging == b.logging);
        if !same_fmus {
            return Err("the new plan has other FMUs than the loaded system".into());
        }
        if plan.connections != self.plan.connections || plan.record != self.plan.record {
            return Err("the new plan has other connections or recorded signals".into());
        }
        self.plan = plan;
        Ok(())
    }

    /// The FMUs' log messages since the last call, FMU by FMU in declaration order, each
    /// FMU's oldest first (at most [`crate::import::logger::KEPT_MESSAGES`] per FMU; a
    /// line saying how many were dropped comes first where some were).
    pub fn take_messages(&self) -> Vec<crate::import::logger::Message> {
        let mut all = Vec::new();
        for f in &self.fmus {
            let (messages, dropped) = f.instance.take_messages();
            if dropped > 0 {
                all.push(crate::import::logger::Message {
                    instance: f.name.clone(),
                    level: log::Level::Info,
                    text: format!("({dropped} earlier messages dropped)"),
                });
            }
            all.extend(messages);
        }
        all
    }

    /// The loaded FMUs in declaration (= stepping) order.
    pub fn fmus(&self) -> &[Fmu] {
        &self.fmus
    }

    /// Mutable access to a loaded FMU (e.g. to save its state between runs).
    pub fn fmu_mut(&mut self, name: &str) -> Option<&mut Fmu> {
        self.fmus.iter_mut().find(|f| f.name == name)
    }

    /// Column names of the recorded table.
    pub fn columns(&self) -> Vec<String> {
        std::iter::once("time".to_string())
            .chain(self.plan.record.iter().map(|&r| self.plan.qualified(r)))
            .collect()
    }

    /// The stepping schedule of this system, in words (see the crate docs).
    pub fn explain(&self) -> String {
        explain_plan(&self.plan)
    }

    /// fmi2Reset every FMU: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<(), Error> {
        for f in &mut self.fmus {
            f.instance
                .reset()
                .map_err(fmi_err(f, "fmi2Reset", self.plan.experiment.start))?;
        }
        self.used = false;
        Ok(())
    }

    fn set_parameters(&mut self) -> Result<(), Error> {
        let t0 = self.plan.experiment.start;
        for (spec, f) in self.plan.fmus.iter().zip(&mut self.fmus) {
            for (idx, value) in &spec.parameters {
                let vr = [spec.model.variables[*idx].value_reference];
                let r = match value {
                    Value::Real(x) => f.instance.set_real(&vr, &[*x]),
                    Value::Integer(i) => f.instance.set_integer(&vr, &[*i]),
                    Value::Boolean(b) => f.instance.set_boolean(&vr, &[*b as i32]),
                    // Validation refuses NUL in strings; refused here too, never a panic.
                    Value::String(s) => match CString::new(s.as_str()) {
                        Ok(c) => f.instance.set_string(&vr, &[c]),
                        Err(_) => Err(Status::Invalid(-1)),
                    },
                };
                r.map_err(fmi_err(f, "fmi2Set* (parameter)", t0))?;
            }
        }
        Ok(())
    }

    /// Set FMU `i`'s connected inputs from the latest values of their sources.
    #[inline]
    fn propagate(io: &mut [Io], links: &[Link], i: usize) {
        for l in links {
            match *l {
                Link::Real {
                    src,
                    from,
                    to,
                    gain,
                    offset,
                } => io[i].in_real[to] = gain * io[src].out_real[from] + offset,
                Link::Int { src, from, to } => io[i].in_int[to] = io[src].out_int[from],
                Link::Bool { src, from, to } => io[i].in_bool[to] = io[src].out_bool[from],
            }
        }
    }

    #[inline]
    fn set_inputs(f: &mut Fmu, io: &Io, t: f64) -> Result<(), Error> {
        if !io.in_real_vr.is_empty() {
            f.instance
                .set_real(&io.in_real_vr, &io.in_real)
                .map_err(fmi_err(f, "fmi2SetReal", t))?;
        }
        if !io.in_int_vr.is_empty() {
            f.instance
                .set_integer(&io.in_int_vr, &io.in_int)
                .map_err(fmi_err(f, "fmi2SetInteger", t))?;
        }
        if !io.in_bool_vr.is_empty() {
            f.instance
                .set_boolean(&io.in_bool_vr, &io.in_bool)
                .map_err(fmi_err(f, "fmi2SetBoolean", t))?;
        }
        Ok(())
    }

    #[inline]
    fn get_outputs(f: &mut Fmu, io: &mut Io, t: f64) -> Result<(), Error> {
        if !io.out_real_vr.is_empty() {
            f.instance
                .get_real(&io.out_real_vr, &mut io.out_real)
                .map_err(fmi_err(f, "fmi2GetReal", t))?;
        }
        if !io.out_int_vr.is_empty() {
            f.instance
                .get_integer(&io.out_int_vr, &mut io.out_int)
                .map_err(fmi_err(f, "fmi2GetInteger", t))?;
        }
        if !io.out_bool_vr.is_empty() {
            f.instance
                .get_boolean(&io.out_bool_vr, &mut io.out_bool)
                .map_err(fmi_err(f, "fmi2GetBoolean", t))?;
        }
        Ok(())
    }

    fn push_row(&mut self, t: f64, recorder: &mut dyn Recorder) -> Result<(), Error> {
        self.row.clear();
        self.row.push(t);
        for &(fmu, slot) in &self.record {
            let io = &self.io[fmu];
            self.row.push(match slot {
                Slot::Real(i) => io.out_real[i],
                Slot::Int(i) => io.out_int[i] as f64,
                Slot::Bool(i) => (io.out_bool[i] != 0) as i32 as f64,
            });
        }
        recorder.row(&self.row)
    }

    /// Run the experiment: (reset if run before,) set parameters, initialize, step, terminate,
    /// and return the rows in [`RunSummary::table`]; the CSV is written if an output is
    /// given (through a temporary file renamed into place). `progress` is called with the
    /// fraction done (0..=1) about every 0.1 % of the steps (at least every 10,000 steps).
    ///
    /// On a failure part-way (an FMI call returning fmi2Discard, fmi2Error or fmi2Fatal)
    /// the rows computed so far are still written to the output, the FMUs are terminated as
    /// far as the FMI 2.0 standard allows (see [`System::run_with`]) and the error returned.
    pub fn run(&mut self, progress: &mut dyn FnMut(f64)) -> Result<RunSummary, Error> {
        let mut memory = MemoryRecorder::default();
        let result = self.run_with(&mut memory, progress, None);
        if let Some(out) = &self.plan.experiment.output {
            if memory.table.n_rows() > 0 {
                let written = write_csv_file(&memory.table, out);
                // A failed run reports its own error; the partial CSV is what could be saved.
                if result.is_ok() {
                    written?;
                } else if let Err(w) = written {
                    log::error!(target: "cosim", "{w}");
                }
            }
        }
        result.map(|mut summary| {
            summary.table = memory.table;
            summary
        })
    }

    /// Run the experiment as [`System::run`], with the rows going to `recorder`
    /// ([`RunSummary::table`] then has the columns and no rows, and nothing is written to
    /// the description's output: a [`CsvRecorder`] does that). `interrupt`, if given, is
    /// checked before every macro step: once set, the run stops with
    /// [`Error::Interrupted`].
    ///
    /// On any failure the rows computed so far are in `recorder`, and the FMUs are left as
    /// the FMI 2.0 standard allows: fmi2Terminate is called on every initialized FMU except
    /// one whose call returned fmi2Error or fmi2Fatal; an FMU that returned fmi2Fatal gets
    /// no further call at all (not even fmi2FreeInstance when the system is dropped), and the
    /// system then refuses to run again ([`Error::Unusable`]). The others are freed when
    /// the system is dropped.
    pub fn run_with(
        &mut self,
        recorder: &mut dyn Recorder,
        progress: &mut dyn FnMut(f64),
        interrupt: Option<&AtomicBool>,
    ) -> Result<RunSummary, Error> {
        if let Some(f) = self.fmus.iter().find(|f| f.instance.is_fatal()) {
            return Err(Error::Unusable {
                fmu: f.name.clone(),
            });
        }
        let mut initialized = false;
        let result = self.run_inner(recorder, progress, interrupt, &mut initialized);
        if let Err(error) = &result {
            let (failed, status) = match error {
                Error::Fmi { fmu, status, .. } => (Some(fmu.as_str()), Some(*status)),
                _ => (None, None),
            };
            for f in &mut self.fmus {
                let this = failed == Some(f.name.as_str());
                if this && status == Some(Status::Fatal) {
                    f.instance.mark_fatal();
                    continue;
                }
                if this && status == Some(Status::Error) {
                    continue;
                }
                if initialized {
                    if let Err(s) = f.instance.terminate() {
                        log::warn!(target: f.name.as_str(), "fmi2Terminate after the failure returned {s}");
                        if s == Status::Fatal {
                            f.instance.mark_fatal();
                        }
                    }
                }
            }
        }
        result
    }

    fn run_inner(
        &mut self,
        recorder: &mut dyn Recorder,
        progress: &mut dyn FnMut(f64),
        interrupt: Option<&AtomicBool>,
        initialized: &mut bool,
    ) -> Result<RunSummary, Error> {
        let wall = Instant::now();
        if self.used {
            self.reset()?;
        }
        self.used = true;
        let e = self.plan.experiment.clone();
        let n_steps = e.n_steps();
        let stop = e.start + n_steps as f64 * e.step;
        let columns = self.columns();
        recorder.begin(&columns, n_steps.saturating_add(1))?;
        self.set_parameters()?;
        for f in &mut self.fmus {
            f.instance
                .setup_experiment(e.tolerance, e.start, Some(stop))
                .map_err(fmi_err(f, "fmi2SetupExperiment", e.start))?;
            f.instance.enter_initialization_mode().map_err(fmi_err(
                f,
                "fmi2EnterInitializationMode",
                e.start,
            ))?;
        }
        // Initialization, in declaration order: inputs whose source comes earlier get its
        // initial output; the others keep their start values until the first step.
        let n = self.fmus.len();
        for i in 0..n {
            let earlier: Vec<Link> = self.links[i]
                .iter()
                .copied()
                .filter(|l| match *l {
                    Link::Real { src, .. } | Link::Int { src, .. } | Link::Bool { src, .. } => {
                        src < i
                    }
                })
                .collect();
            if !earlier.is_empty() {
                // Only these inputs are set now; the step loop recomputes all of them.
                Self::propagate(&mut self.io, &earlier, i);
                let io = &self.io[i];
                let f = &mut self.fmus[i];
                for l in &earlier {
                    let r = match *l {
                        Link::Real { to, .. } => f
                            .instance
                            .set_real(&io.in_real_vr[to..=to], &io.in_real[to..=to]),
                        Link::Int { to, .. } => f
                            .instance
                            .set_integer(&io.in_int_vr[to..=to], &io.in_int[to..=to]),
                        Link::Bool { to, .. } => f
                            .instance
                            .set_boolean(&io.in_bool_vr[to..=to], &io.in_bool[to..=to]),
                    };
                    r.map_err(fmi_err(f, "fmi2Set* (initialization)", e.start))?;
                }
            }
            Self::get_outputs(&mut self.fmus[i], &mut self.io[i], e.start)?;
        }
        for f in &mut self.fmus {
            f.instance.exit_initialization_mode().map_err(fmi_err(
                f,
                "fmi2ExitInitializationMode",
                e.start,
            ))?;
        }
        *initialized = true;
        for i in 0..n {
            Self::get_outputs(&mut self.fmus[i], &mut self.io[i], e.start)?;
        }

        self.push_row(e.start, recorder)?;

        let report_every = (n_steps / 1000).clamp(1, 10_000);
        let mut fmu_times = vec![Duration::ZERO; if self.timing { n } else { 0 }];
        let mut steps_done = n_steps;
        for k in 0..n_steps {
            let t = e.start + k as f64 * e.step;
            if interrupt.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
                return Err(Error::Interrupted { time: t });
            }
            // `i` indexes the FMUs, their buffers, their links and their timings at once,
            // and propagate() reads every FMU's buffers.
            #[allow(clippy::needless_range_loop)]
            for i in 0..n {
                Self::propagate(&mut self.io, &self.links[i], i);
                let started = self.timing.then(Instant::now);
                let f = &mut self.fmus[i];
                Self::set_inputs(f, &self.io[i], t)?;
                f.instance
                    .do_step(t, e.step, true)
                    .map_err(fmi_err(f, "fmi2DoStep", t))?;
                Self::get_outputs(f, &mut self.io[i], t + e.step)?;
                if let Some(started) = started {
                    fmu_times[i] += started.elapsed();
                }
            }
            self.push_row(e.start + (k + 1) as f64 * e.step, recorder)?;
            if (k + 1) % report_every == 0 {
                progress((k + 1) as f64 / n_steps as f64);
            }
            // An FMI 3.0 FMU asked to end the simulation: the run ends after this step.
            if let Some(f) = self.fmus.iter().find(|f| f.instance.terminate_requested()) {
                log::info!(
                    target: "cosim",
                    "FMU \"{}\" asked to terminate the simulation: the run ends at t = {}",
                    f.name,
                    e.start + (k + 1) as f64 * e.step
                );
                steps_done = k + 1;
                break;
            }
        }
        let stop = e.start + steps_done as f64 * e.step;
        // Every FMU is terminated; the first failure is returned.
        *initialized = false;
        let mut terminated = Ok(());
        for f in &mut self.fmus {
            if let Err(error) = f
                .instance
                .terminate()
                .map_err(fmi_err(f, "fmi2Terminate", stop))
            {
                if terminated.is_ok() {
                    terminated = Err(error);
                }
            }
        }
        terminated?;
        let wall_time = wall.elapsed();
        let table = Table {
            columns,
            data: Vec::new(),
        };
        let secs = wall_time.as_secs_f64().max(1e-12);
        let do_steps = steps_done * n as u64;
        Ok(RunSummary {
            steps: steps_done,
            do_steps,
            wall_time,
            do_steps_per_second: do_steps as f64 / secs,
            real_time_factor: (stop - e.start) / secs,
            simulated_time: stop - e.start,
            output: e.output.clone(),
            table,
            fmu_times: self.timing.then(|| {
                self.fmus
                    .iter()
                    .map(|f| f.name.clone())
                    .zip(fmu_times)
                    .collect()
            }),
        })
    }

    /// Measure the wall time each FMU takes in the step loop (two clock reads
    /// per doStep, tens of nanoseconds each, so only on request); reported in
    /// [`RunSummary::fmu_times`].
    pub fn set_timing(&mut self, on: bool) {
        self.timing = on;
    }
}

/// Write a table to a CSV file, creating its folder, through a temporary file in the same
/// folder renamed into place (see [`CsvRecorder`]).
pub fn write_csv_file(table: &Table, path: &Path) -> Result<(), Error> {
    let mut csv = CsvRecorder::create(path)?;
    csv.begin(&table.columns, table.n_rows() as u64)?;
    for r in 0..table.n_rows() {
        csv.row(table.row(r))?;
    }
    csv.commit().map(|_| ())
}

/// The schedule of a plan in words.
pub fn explain_plan(plan: &Plan) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let e = &plan.experiment;
    let _ = writeln!(
        s,
        "Fixed communication step h = {} s from t = {} to {} ({} macro steps).",
        e.step,
        e.start,
        e.stop,
        e.n_steps()
    );
    let _ = writeln!(
        s,
        "Each macro step t -> t+h visits the FMUs in declaration order (Gauss-Seidel):"
    );
    for (i, f) in plan.fmus.iter().enumerate() {
        let _ = writeln!(s, "  {}. {} ({})", i + 1, f.name, f.model.model_name);
        for c in plan.connections.iter().filter(|c| c.to.fmu == i) {
            let when = if c.from.fmu < i {
                "its value at t+h (the source has already stepped)"
            } else if c.from.fmu == i {
                "its own value at t: one step of delay"
            } else {
                "its value at t: the source steps later, so a loop is broken here with one step of delay"
            };
            let scale = if c.gain != 1.0 || c.offset != 0.0 {
                format!(" * {} + {}", c.gain, c.offset)
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "       set {} = {}{}: {}",
                plan.qualified(c.to),
                plan.qualified(c.from),
                scale,
                when
            );
        }
        let _ = writeln!(s, "       fmi2DoStep(t, h), then read its outputs");
    }
    s
}
