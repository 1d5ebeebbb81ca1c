//! Loaded FMUs and the fixed-step Gauss–Seidel master loop.

use std::{
    collections::HashMap,
    ffi::CString,
    fmt,
    io::Write,
    path::{Path, PathBuf},
    sync::Arc,
    time::{Duration, Instant},
};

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
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Fmi {
                fmu,
                call,
                time,
                status,
            } => write!(f, "FMU \"{fmu}\": {call} at t = {time} returned {status}"),
            Error::Io { path, error } => write!(f, "{}: {error}", path.display()),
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
        let header: Vec<std::borrow::Cow<str>> =
            self.columns.iter().map(|c| csv_field(c)).collect();
        writeln!(w, "{}", header.join(","))?;
        for r in 0..self.n_rows() {
            for (j, x) in self.row(r).iter().enumerate() {
                if j > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{x:?}")?;
            }
            w.write_all(b"\n")?;
        }
        Ok(())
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
    /// Wall time of initialization and stepping (CSV writing excluded).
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
}

fn fmi_err<'a>(fmu: &'a str, call: &'static str, time: f64) -> impl Fn(Status) -> Error + 'a {
    move |status| Error::Fmi {
        fmu: fmu.to_owned(),
        call,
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
        })
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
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
            f.instance.reset().map_err(fmi_err(
                &f.name,
                "fmi2Reset",
                self.plan.experiment.start,
            ))?;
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
                r.map_err(fmi_err(&f.name, "fmi2Set* (parameter)", t0))?;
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
                .map_err(fmi_err(&f.name, "fmi2SetReal", t))?;
        }
        if !io.in_int_vr.is_empty() {
            f.instance
                .set_integer(&io.in_int_vr, &io.in_int)
                .map_err(fmi_err(&f.name, "fmi2SetInteger", t))?;
        }
        if !io.in_bool_vr.is_empty() {
            f.instance
                .set_boolean(&io.in_bool_vr, &io.in_bool)
                .map_err(fmi_err(&f.name, "fmi2SetBoolean", t))?;
        }
        Ok(())
    }

    #[inline]
    fn get_outputs(f: &mut Fmu, io: &mut Io, t: f64) -> Result<(), Error> {
        if !io.out_real_vr.is_empty() {
            f.instance
                .get_real(&io.out_real_vr, &mut io.out_real)
                .map_err(fmi_err(&f.name, "fmi2GetReal", t))?;
        }
        if !io.out_int_vr.is_empty() {
            f.instance
                .get_integer(&io.out_int_vr, &mut io.out_int)
                .map_err(fmi_err(&f.name, "fmi2GetInteger", t))?;
        }
        if !io.out_bool_vr.is_empty() {
            f.instance
                .get_boolean(&io.out_bool_vr, &mut io.out_bool)
                .map_err(fmi_err(&f.name, "fmi2GetBoolean", t))?;
        }
        Ok(())
    }

    fn push_row(&self, t: f64, data: &mut Vec<f64>) {
        data.push(t);
        for &(fmu, slot) in &self.record {
            let io = &self.io[fmu];
            data.push(match slot {
                Slot::Real(i) => io.out_real[i],
                Slot::Int(i) => io.out_int[i] as f64,
                Slot::Bool(i) => (io.out_bool[i] != 0) as i32 as f64,
            });
        }
    }

    /// Run the experiment: (reset if run before,) set parameters, initialize, step, terminate,
    /// write the CSV if an output is given. `progress` is called with the fraction done
    /// (0..=1) about every 1 % of the steps.
    pub fn run(&mut self, progress: &mut dyn FnMut(f64)) -> Result<RunSummary, Error> {
        let wall = Instant::now();
        if self.used {
            self.reset()?;
        }
        self.used = true;
        let e = self.plan.experiment.clone();
        let n_steps = e.n_steps();
        let stop = e.start + n_steps as f64 * e.step;
        self.set_parameters()?;
        for f in &mut self.fmus {
            f.instance
                .setup_experiment(e.tolerance, e.start, Some(stop))
                .map_err(fmi_err(&f.name, "fmi2SetupExperiment", e.start))?;
            f.instance.enter_initialization_mode().map_err(fmi_err(
                &f.name,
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
                    r.map_err(fmi_err(&f.name, "fmi2Set* (initialization)", e.start))?;
                }
            }
            Self::get_outputs(&mut self.fmus[i], &mut self.io[i], e.start)?;
        }
        for f in &mut self.fmus {
            f.instance.exit_initialization_mode().map_err(fmi_err(
                &f.name,
                "fmi2ExitInitializationMode",
                e.start,
            ))?;
        }
        for i in 0..n {
            Self::get_outputs(&mut self.fmus[i], &mut self.io[i], e.start)?;
        }

        let columns = self.columns();
        let mut data = Vec::with_capacity((n_steps as usize + 1) * columns.len());
        self.push_row(e.start, &mut data);

        let report_every = (n_steps / 100).max(1);
        let mut fmu_times = vec![Duration::ZERO; if self.timing { n } else { 0 }];
        for k in 0..n_steps {
            let t = e.start + k as f64 * e.step;
            for i in 0..n {
                Self::propagate(&mut self.io, &self.links[i], i);
                let started = self.timing.then(Instant::now);
                let f = &mut self.fmus[i];
                Self::set_inputs(f, &self.io[i], t)?;
                f.instance
                    .do_step(t, e.step, true)
                    .map_err(fmi_err(&f.name, "fmi2DoStep", t))?;
                Self::get_outputs(f, &mut self.io[i], t + e.step)?;
                if let Some(started) = started {
                    fmu_times[i] += started.elapsed();
                }
            }
            self.push_row(e.start + (k + 1) as f64 * e.step, &mut data);
            if (k + 1) % report_every == 0 {
                progress((k + 1) as f64 / n_steps as f64);
            }
        }
        for f in &mut self.fmus {
            f.instance
                .terminate()
                .map_err(fmi_err(&f.name, "fmi2Terminate", stop))?;
        }
        let wall_time = wall.elapsed();
        let table = Table { columns, data };
        if let Some(out) = &e.output {
            write_csv_file(&table, out)?;
        }
        let secs = wall_time.as_secs_f64().max(1e-12);
        let do_steps = n_steps * n as u64;
        Ok(RunSummary {
            steps: n_steps,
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

/// Write a table to a CSV file, creating its folder.
pub fn write_csv_file(table: &Table, path: &Path) -> Result<(), Error> {
    let io_err = |error| Error::Io {
        path: path.to_owned(),
        error,
    };
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io_err)?;
        }
    }
    let file = std::fs::File::create(path).map_err(io_err)?;
    let mut w = std::io::BufWriter::new(file);
    table.write_csv(&mut w).map_err(io_err)?;
    w.flush().map_err(io_err)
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
