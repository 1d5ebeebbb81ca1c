//! The TOML description file: parsing, and validation of everything that can be checked
//! before any FMU is loaded. Every problem is collected with its location.

use std::{
    collections::{BTreeMap, HashMap},
    fmt,
    ops::Range,
    path::{Path, PathBuf},
};

use serde::Deserialize;
use toml::Spanned;

use crate::model::{
    escape_control, suggest, Causality, ModelDescription, VarType, Variability, Variable,
};

/// One problem found in a description file, with its location.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The description file.
    pub file: PathBuf,
    /// 1-based line in the description file, where known.
    pub line: Option<usize>,
    /// Which entry: `[experiment]`, `[[fmu]] #2 "grid"`, `[[connection]] #1`, `[record]`.
    pub entry: String,
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Names come from description files and FMUs: no terminal escape codes pass.
        write!(f, "{}", escape_control(&self.file.display().to_string()))?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if !self.entry.is_empty() {
            write!(f, ": {}", escape_control(&self.entry))?;
        }
        write!(f, ": {}", escape_control(&self.message))
    }
}

/// A value to set on a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDescription {
    experiment: Spanned<RawExperiment>,
    #[serde(default)]
    fmu: Vec<Spanned<RawFmu>>,
    #[serde(default)]
    connection: Vec<Spanned<RawConnection>>,
    #[serde(default)]
    record: Option<Spanned<RawRecord>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExperiment {
    #[serde(default)]
    start: f64,
    stop: f64,
    step: f64,
    #[serde(default)]
    tolerance: Option<f64>,
    #[serde(default)]
    output: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFmu {
    name: Spanned<String>,
    path: Spanned<String>,
    /// Instantiate with `loggingOn = true` (the FMU's debug messages are forwarded to `log`).
    #[serde(default)]
    logging: bool,
    #[serde(default)]
    parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConnection {
    from: Spanned<String>,
    to: Spanned<String>,
    #[serde(default)]
    gain: Option<f64>,
    #[serde(default)]
    offset: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRecord {
    #[serde(default)]
    signals: Vec<Spanned<String>>,
}

/// The experiment: fixed communication step from `start` to `stop`.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub tolerance: Option<f64>,
    /// CSV output, resolved against the description file's folder.
    pub output: Option<PathBuf>,
}

impl Experiment {
    /// Number of macro steps: `round((stop - start) / step)`; the last communication point is
    /// `start + n * step`.
    pub fn n_steps(&self) -> u64 {
        ((self.stop - self.start) / self.step).round().max(0.0) as u64
    }
}

/// The most macro steps an experiment may have: `(stop - start) / step` at most 10⁹.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// The most memory the recorded table may take: rows × columns × 8 bytes (rows = steps + 1,
/// columns = `time` + the recorded signals) at most 4 GiB. The `cosim` binary streams rows
/// to the CSV and holds none of them, but the budget is checked for every run alike, so that
/// a description `cosim check` accepts runs in [`crate::System::run`] too (and the CSV stays
/// within about 24 bytes per value of that).
pub const MAX_TABLE_BYTES: u64 = 4 << 30;

/// The largest description file read: 16 MiB (a description is a few KiB; `/dev/zero` or a
/// mistyped data file is not one).
pub const MAX_DESCRIPTION_BYTES: u64 = 16 << 20;

/// The text of a description (or study) file, read safely whatever the path names: only a
/// regular file is read (a FIFO, a device or a folder is refused, and the file is opened
/// without blocking, so a FIFO with no writer does not hang the caller), at most `limit`
/// bytes (checked on the open file, then while reading), and it must be UTF-8 (the first
/// bad byte is named with its 1-based line). `what` names the file in the messages, e.g.
/// "description file". Shared by the `cosim` binary and the Python package.
pub fn read_text_file(path: &Path, what: &str, limit: u64) -> Result<String, String> {
    use std::io::Read;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK: opening a FIFO for reading does not wait for a writer.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options
        .open(path)
        .map_err(|e| format!("cannot read the {what}: {e}"))?;
    let meta = file
        .metadata()
        .map_err(|e| format!("cannot read the {what}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("the {what} is not a regular file"));
    }
    if meta.len() > limit {
        return Err(format!(
            "the {what} has {} bytes, more than the limit of {limit}",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read the {what}: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "the {what} has more than the limit of {limit} bytes"
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        format!(
            "line {line}: the {what} is not UTF-8 (byte 0x{:02x} at offset {at})",
            bytes[at]
        )
    })
}

/// Why `start`, `stop`, `step` (finite, `stop > start`, `step > 0`) with `columns` recorded
/// columns cannot run: more than [`MAX_STEPS`] steps, not a whole number of steps (to 10⁻⁶
/// of the count, and at most 10⁻³ of one step), or a table over [`MAX_TABLE_BYTES`].
pub fn step_count_problem(start: f64, stop: f64, step: f64, columns: usize) -> Option<String> {
    let n = (stop - start) / step;
    // Also catches an overflow to infinity (stop = 1e300, step = 1e-300).
    if !(n.is_finite() && n <= MAX_STEPS as f64 + 0.5) {
        return Some(format!(
            "(stop - start) / step = {n:e} macro steps, more than the limit of {MAX_STEPS:e}"
        ));
    }
    let tolerance = (1e-6 * n.max(1.0)).min(1e-3);
    if (n - n.round()).abs() > tolerance {
        return Some(format!(
            "stop - start = {} is not a whole number of steps of {step}",
            stop - start
        ));
    }
    let rows = n.round() as u64 + 1;
    let bytes = rows.saturating_mul(columns as u64).saturating_mul(8);
    if bytes > MAX_TABLE_BYTES {
        return Some(format!(
            "the recorded table would take {rows} rows × {columns} columns × 8 bytes = {:.1} GiB, \
             more than the budget of {} GiB: record fewer signals, or use a longer step or a \
             shorter run",
            bytes as f64 / (1u64 << 30) as f64,
            MAX_TABLE_BYTES >> 30
        ));
    }
    None
}

/// Why `tolerance` cannot be passed to `fmi2SetupExperiment`: it must be positive and
/// finite (FMUs refuse 0, a negative value, NaN and infinity there).
pub fn tolerance_problem(tolerance: f64) -> Option<String> {
    (!(tolerance.is_finite() && tolerance > 0.0))
        .then(|| format!("tolerance = {tolerance} must be a positive finite number"))
}

/// Why `value` may not be set on `var`: a Real, Integer or Enumeration outside the XML's
/// `min` and `max` (from the variable or its declared type), or NaN while either bound is
/// given, as an FMU refuses it in `fmi2SetReal`/`fmi2SetInteger`.
pub fn bound_problem(var: &Variable, value: &Value) -> Option<String> {
    let x = match value {
        Value::Real(x) => *x,
        Value::Integer(i) => f64::from(*i),
        Value::Boolean(_) | Value::String(_) => return None,
    };
    let unit = match var.unit.as_deref() {
        None | Some("") | Some("1") => String::new(),
        Some(u) => format!(" {u}"),
    };
    let name = &var.name;
    let shown = match value {
        Value::Integer(i) => i.to_string(),
        _ => x.to_string(),
    };
    let why = match (var.min, var.max) {
        (Some(lo), _) if x < lo => format!("is below its minimum {lo}{unit}"),
        (_, Some(hi)) if x > hi => format!("is above its maximum {hi}{unit}"),
        (Some(lo), Some(hi)) if x.is_nan() => {
            format!("is not a number; it must be in [{lo}, {hi}]{unit}")
        }
        (Some(lo), None) if x.is_nan() => {
            format!("is not a number; it must be at least {lo}{unit}")
        }
        (None, Some(hi)) if x.is_nan() => format!("is not a number; it must be at most {hi}{unit}"),
        _ => return None,
    };
    Some(format!(
        "parameter \"{name}\" = {shown} {why} (the FMU's modelDescription.xml)"
    ))
}

/// `path` with its folder resolved (symlinks, `..`) as far as it exists, for comparing paths
/// that may not exist yet.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            resolved(dir).join(name)
        }
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_owned()),
    }
}

/// Why `output` may not be written: it is the description file, one of the FMUs, or a
/// folder; or its folder (the nearest one that exists, when it is to be created) is not a
/// folder or not writable (a temporary file is created there and removed).
pub fn output_problem(output: &Path, description: &Path, fmus: &[&Path]) -> Option<String> {
    let shown = output.display();
    if output.is_dir() {
        return Some(format!("output {shown} is a folder"));
    }
    let target = resolved(output);
    if target == resolved(description) {
        return Some(format!("output {shown} is the description file itself"));
    }
    if let Some(f) = fmus.iter().find(|f| resolved(f) == target) {
        return Some(format!(
            "output {shown} is the FMU {} of this description",
            f.display()
        ));
    }
    let mut dir = target.parent().map(Path::to_owned);
    while let Some(d) = dir {
        if d.exists() {
            if !d.is_dir() {
                return Some(format!("output {shown}: {} is not a folder", d.display()));
            }
            return match tempfile::Builder::new()
                .prefix(".cosim-write-check")
                .tempfile_in(&d)
            {
                Ok(_) => None,
                Err(e) => Some(format!(
                    "output {shown}: cannot write in {}: {e}",
                    d.display()
                )),
            };
        }
        dir = d.parent().map(Path::to_owned);
    }
    None
}

/// A String parameter's value as passed to the FMU: a relative path naming an existing
/// regular file next to the description file (`base` is its folder) becomes that file's
/// absolute path; anything else is passed unchanged (an FMU resolves a relative path
/// against its own resources folder).
fn resolve_file_parameter(base: &Path, value: &str) -> String {
    let p = Path::new(value);
    if value.is_empty() || !p.is_relative() {
        return value.to_owned();
    }
    let candidate = base.join(p);
    if candidate.is_file() {
        if let Ok(abs) = std::path::absolute(&candidate) {
            if let Some(s) = abs.to_str() {
                return s.to_owned();
            }
        }
    }
    value.to_owned()
}

/// A validated `[[fmu]]` entry.
#[derive(Debug, Clone)]
pub struct FmuSpec {
    pub name: String,
    pub path: PathBuf,
    pub logging: bool,
    pub model: ModelDescription,
    /// (index into `model.variables`, value)
    pub parameters: Vec<(usize, Value)>,
}

/// A reference to one variable of one FMU: (FMU index, variable index).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VarRef {
    pub fmu: usize,
    pub var: usize,
}

/// A validated `[[connection]]`: `to = gain * from + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionSpec {
    pub from: VarRef,
    pub to: VarRef,
    pub gain: f64,
    pub offset: f64,
    pub var_type: VarType,
}

/// A validated description: what [`crate::System`] is built from.
#[derive(Debug, Clone)]
pub struct Plan {
    pub file: PathBuf,
    pub experiment: Experiment,
    pub fmus: Vec<FmuSpec>,
    pub connections: Vec<ConnectionSpec>,
    pub record: Vec<VarRef>,
}

impl Plan {
    /// `fmu.var` name of a variable reference.
    pub fn qualified(&self, r: VarRef) -> String {
        format!(
            "{}.{}",
            self.fmus[r.fmu].name, self.fmus[r.fmu].model.variables[r.var].name
        )
    }

    pub fn variable(&self, r: VarRef) -> &Variable {
        &self.fmus[r.fmu].model.variables[r.var]
    }

    /// Read and validate a description file (read by [`read_text_file`]: a regular file of
    /// at most [`MAX_DESCRIPTION_BYTES`], UTF-8).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Plan, Vec<Problem>> {
        let path = path.as_ref();
        let text =
            read_text_file(path, "description file", MAX_DESCRIPTION_BYTES).map_err(|message| {
                vec![Problem {
                    file: path.to_owned(),
                    line: None,
                    entry: String::new(),
                    message,
                }]
            })?;
        Self::from_str(&text, path)
    }

    /// Validate description text; `path` names the file (relative paths in it are resolved
    /// against its folder).
    pub fn from_str(text: &str, path: &Path) -> Result<Plan, Vec<Problem>> {
        let mut v = Validator {
            file: path.to_owned(),
            text,
            problems: Vec::new(),
        };
        let raw: RawDescription = match toml::from_str(text) {
            Ok(r) => r,
            Err(e) => {
                let line = e.span().map(|s| v.line(s.start));
                return Err(vec![Problem {
                    file: path.to_owned(),
                    line,
                    entry: String::new(),
                    message: format!("TOML: {}", e.message()),
                }]);
            }
        };
        let plan = v.validate(raw);
        if v.problems.is_empty() {
            Ok(plan)
        } else {
            Err(v.problems)
        }
    }

    /// The plan with parameters and the stop time overridden, checked as the description
    /// file's own entries are: each `("<fmu>.<parameter>", value)` replaces that FMU's
    /// `[fmu.parameters]` entry (or adds one, set after the file's); the variable must be
    /// `causality="parameter"`, not constant, and the value of its type (an `Integer` value
    /// is accepted for a `Real` parameter; Strings may not contain NUL; a String naming a
    /// file next to the description is resolved as in the file, see the crate docs). `stop`
    /// (in seconds of simulated time) must be after `start`, a whole number of steps from it,
    /// and within the limits of [`step_count_problem`] (steps, table memory). All
    /// problems are returned, each with the entry `override "<name>"` or `override stop`
    /// and no line. Used by programs that run one description many times with changes,
    /// without writing a file per run.
    pub fn with_overrides(
        mut self,
        parameters: &[(String, Value)],
        stop: Option<f64>,
    ) -> Result<Plan, Vec<Problem>> {
        let mut problems = Vec::new();
        let base = self
            .file
            .parent()
            .map(Path::to_owned)
            .unwrap_or_else(|| PathBuf::from("."));
        let mut report = |entry: String, message: String| {
            problems.push(Problem {
                file: self.file.clone(),
                line: None,
                entry,
                message,
            })
        };
        for (name, value) in parameters {
            let entry = format!("override \"{name}\"");
            let Some((fmu_name, var_name)) = name.split_once('.') else {
                report(entry, "must be written <fmu>.<parameter>".into());
                continue;
            };
            let Some(fmu) = self.fmus.iter_mut().find(|f| f.name == fmu_name) else {
                let names: Vec<&str> = self.fmus.iter().map(|f| f.name.as_str()).collect();
                report(
                    entry,
                    format!("no FMU \"{fmu_name}\" (the FMUs: {})", names.join(", ")),
                );
                continue;
            };
            let Some(idx) = fmu.model.variables.iter().position(|v| v.name == var_name) else {
                let h = why_not(&fmu.model, var_name);
                report(
                    entry,
                    format!("FMU \"{fmu_name}\" has no variable \"{var_name}\"{h}"),
                );
                continue;
            };
            let var = &fmu.model.variables[idx];
            if var.causality != Causality::Parameter || var.variability == Variability::Constant {
                report(
                    entry,
                    format!(
                        "not a settable parameter (causality {}, variability {})",
                        var.causality, var.variability
                    ),
                );
                continue;
            }
            let converted = match (var.var_type, value) {
                (VarType::Real, Value::Real(x)) => Some(Value::Real(*x)),
                (VarType::Real, Value::Integer(i)) => Some(Value::Real(f64::from(*i))),
                (VarType::Integer | VarType::Enumeration, Value::Integer(i)) => {
                    Some(Value::Integer(*i))
                }
                (VarType::Boolean, Value::Boolean(b)) => Some(Value::Boolean(*b)),
                (VarType::String, Value::String(s)) if !s.contains('\0') => {
                    Some(Value::String(resolve_file_parameter(&base, s)))
                }
                _ => None,
            };
            let Some(converted) = converted else {
                let what = match var.var_type {
                    VarType::Enumeration => format!(
                        "an Enumeration, set as the Integer of an item ({})",
                        var.items
                            .iter()
                            .map(|i| format!("{} = {}", i.value, i.name))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    t => t.to_string(),
                };
                report(
                    entry,
                    format!("the parameter is {what} but the value given is {value:?}"),
                );
                continue;
            };
            match fmu.parameters.iter_mut().find(|(i, _)| *i == idx) {
                Some(slot) => slot.1 = converted,
                None => fmu.parameters.push((idx, converted)),
            }
        }
        if let Some(stop) = stop {
            let e = &self.experiment;
            if !(stop.is_finite() && stop > e.start) {
                report(
                    "override stop".into(),
                    format!("stop = {stop} must be after start = {}", e.start),
                );
            } else if let Some(message) =
                step_count_problem(e.start, stop, e.step, 1 + self.record.len())
            {
                report("override stop".into(), message);
            } else {
                self.experiment.stop = stop;
            }
        }
        if problems.is_empty() {
            Ok(self)
        } else {
            Err(problems)
        }
    }
}

struct Validator<'a> {
    file: PathBuf,
    text: &'a str,
    problems: Vec<Problem>,
}

/// Why a name is not a variable the master can use: what it is (an FMI 3.0 variable of
/// a type or shape the master does not exchange), else the names close to it.
fn why_not(md: &crate::model::ModelDescription, name: &str) -> String {
    match md.unsupported_reason(name) {
        Some(why) => format!(" the master can use: it is {why}"),
        None => hint(&md.suggest(name)),
    }
}

fn hint(s: &[&str]) -> String {
    if s.is_empty() {
        String::new()
    } else {
        let list: Vec<String> = s.iter().map(|c| format!("\"{c}\"")).collect();
        format!(" (did you mean {}?)", list.join(", "))
    }
}

impl Validator<'_> {
    fn line(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    fn report(&mut self, span: Range<usize>, entry: &str, message: String) {
        let line = Some(self.line(span.start));
        self.problems.push(Problem {
            file: self.file.clone(),
            line,
            entry: entry.to_owned(),
            message,
        });
    }

    fn base(&self) -> PathBuf {
        self.file
            .parent()
            .map(Path::to_owned)
            .unwrap_or_else(|| PathBuf::from("."))
    }

    fn validate(&mut self, raw: RawDescription) -> Plan {
        let espan = raw.experiment.span();
        let columns = 1 + raw.record.as_ref().map_or(0, |r| r.get_ref().signals.len());
        let experiment = self.experiment(raw.experiment, columns);
        let mut names = HashMap::new();
        let (fmus, fmu_paths): (Vec<_>, Vec<_>) = raw
            .fmu
            .into_iter()
            .enumerate()
            .map(|(i, f)| self.fmu(i, f.into_inner(), &mut names))
            .unzip();
        let mut driven = HashMap::new();
        let connections = raw
            .connection
            .into_iter()
            .enumerate()
            .filter_map(|(i, c)| self.connection(i, c.into_inner(), &fmus, &names, &mut driven))
            .collect();
        let record = raw
            .record
            .map(|r| self.record(r.into_inner(), &fmus, &names))
            .unwrap_or_default();
        if let Some(out) = &experiment.output {
            let paths: Vec<&Path> = fmu_paths.iter().map(PathBuf::as_path).collect();
            if let Some(message) = output_problem(out, &self.file, &paths) {
                self.report(espan, "[experiment]", message);
            }
        }

        Plan {
            file: self.file.clone(),
            experiment,
            fmus: fmus.into_iter().flatten().collect(),
            connections,
            record,
        }
    }

    /// `[experiment]`: the time grid, its step count against the recorded columns.
    fn experiment(&mut self, raw: Spanned<RawExperiment>, columns: usize) -> Experiment {
        let espan = raw.span();
        let e = raw.into_inner();
        let entry = "[experiment]";
        if !(e.step.is_finite() && e.step > 0.0) {
            self.report(
                espan.clone(),
                entry,
                format!("step = {} must be positive", e.step),
            );
        }
        if !(e.start.is_finite() && e.stop.is_finite() && e.stop > e.start) {
            self.report(
                espan.clone(),
                entry,
                format!("stop = {} must be after start = {}", e.stop, e.start),
            );
        } else if e.step.is_finite() && e.step > 0.0 {
            if let Some(message) = step_count_problem(e.start, e.stop, e.step, columns) {
                self.report(espan.clone(), entry, message);
            }
        }
        if let Some(message) = e.tolerance.and_then(tolerance_problem) {
            self.report(espan.clone(), entry, message);
        }
        Experiment {
            start: e.start,
            stop: e.stop,
            step: e.step,
            tolerance: e.tolerance,
            output: e.output.map(|o| self.base().join(o)),
        }
    }

    /// The `i`-th `[[fmu]]`: its name (unique, recorded in `names`), the archive
    /// checks of loading, and its parameters. Returns the spec when the archive
    /// is usable, and the path in any case.
    fn fmu(
        &mut self,
        i: usize,
        f: RawFmu,
        names: &mut HashMap<String, usize>,
    ) -> (Option<FmuSpec>, PathBuf) {
        let name = f.name.get_ref().clone();
        let entry = format!("[[fmu]] #{} \"{}\"", i + 1, name);
        if name.is_empty() || name.contains(['.', ',']) || name.contains(char::is_control) {
            self.report(
                f.name.span(),
                &entry,
                "an FMU name must be non-empty and contain no '.', ',', NUL or other control character".into(),
            );
        }
        if let Some(&j) = names.get(&name) {
            self.report(
                f.name.span(),
                &entry,
                format!("duplicate FMU name (also [[fmu]] #{})", j + 1),
            );
        } else {
            names.insert(name.clone(), i);
        }
        let path = self.base().join(f.path.get_ref());
        let model = if !path.exists() {
            self.report(
                f.path.span(),
                &entry,
                format!("FMU file not found: {}", path.display()),
            );
            None
        } else {
            // The same archive checks as loading, short of extracting and dlopen.
            match crate::import::Archive::open(&path).and_then(|mut archive| {
                archive.check_loadable()?;
                Ok(archive.model().clone())
            }) {
                Err(msg) => {
                    self.report(f.path.span(), &entry, format!("{}: {msg}", path.display()));
                    None
                }
                Ok(md) => Some(md),
            }
        };
        let parameters = match &model {
            Some(md) => self.parameters(md, &entry, &f.parameters),
            None => Vec::new(),
        };
        let spec = model.map(|model| FmuSpec {
            name,
            path: path.clone(),
            logging: f.logging,
            model,
            parameters,
        });
        (spec, path)
    }

    /// The `i`-th `[[connection]]`: an output to an input of the same kind and unit
    /// (or a gain), each input driven once (recorded in `driven`).
    fn connection(
        &mut self,
        i: usize,
        c: RawConnection,
        fmus: &[Option<FmuSpec>],
        names: &HashMap<String, usize>,
        driven: &mut HashMap<VarRef, usize>,
    ) -> Option<ConnectionSpec> {
        let entry = format!(
            "[[connection]] #{} ({} -> {})",
            i + 1,
            c.from.get_ref(),
            c.to.get_ref()
        );
        let from = self.resolve(fmus, names, &c.from, &entry, "from");
        let to = self.resolve(fmus, names, &c.to, &entry, "to");
        let (Some(from), Some(to)) = (from, to) else {
            return None;
        };
        let fv = fmus[from.fmu].as_ref().unwrap().model.variables[from.var].clone();
        let tv = fmus[to.fmu].as_ref().unwrap().model.variables[to.var].clone();
        let mut ok = true;
        if fv.causality != Causality::Output {
            self.report(
                c.from.span(),
                &entry,
                format!(
                    "`from` must be an output; \"{}\" has causality {}",
                    c.from.get_ref(),
                    fv.causality
                ),
            );
            ok = false;
        }
        if tv.causality != Causality::Input {
            self.report(
                c.to.span(),
                &entry,
                format!(
                    "`to` must be an input; \"{}\" has causality {}",
                    c.to.get_ref(),
                    tv.causality
                ),
            );
            ok = false;
        }
        let same_kind = fv.var_type == tv.var_type
            || matches!(
                (fv.var_type, tv.var_type),
                (VarType::Integer, VarType::Enumeration) | (VarType::Enumeration, VarType::Integer)
            );
        if !same_kind {
            self.report(
                c.to.span(),
                &entry,
                format!(
                    "type mismatch: \"{}\" is {} but \"{}\" is {}",
                    c.from.get_ref(),
                    fv.var_type,
                    c.to.get_ref(),
                    tv.var_type
                ),
            );
            ok = false;
        } else if fv.var_type == VarType::String {
            self.report(
                c.to.span(),
                &entry,
                "String connections are not supported".into(),
            );
            ok = false;
        }
        let scaled = c.gain.is_some() || c.offset.is_some();
        if scaled && fv.var_type != VarType::Real {
            self.report(
                c.from.span(),
                &entry,
                format!(
                    "gain/offset apply to Real connections only, not {}",
                    fv.var_type
                ),
            );
            ok = false;
        }
        if c.gain.is_none() {
            if let (Some(fu), Some(tu)) = (&fv.unit, &tv.unit) {
                if fu != tu {
                    self.report(
                        c.to.span(),
                        &entry,
                        format!(
                            "unit mismatch: \"{}\" is in \"{fu}\" but \"{}\" is in \"{tu}\"; give a `gain` to convert",
                            c.from.get_ref(),
                            c.to.get_ref()
                        ),
                    );
                    ok = false;
                }
            }
        }
        // Only a connection that is otherwise valid claims its input.
        if ok {
            if let Some(&j) = driven.get(&to) {
                self.report(
                    c.to.span(),
                    &entry,
                    format!(
                        "input \"{}\" is already connected by [[connection]] #{}",
                        c.to.get_ref(),
                        j + 1
                    ),
                );
                ok = false;
            } else {
                driven.insert(to, i);
            }
        }
        ok.then_some(ConnectionSpec {
            from,
            to,
            gain: c.gain.unwrap_or(1.0),
            offset: c.offset.unwrap_or(0.0),
            var_type: fv.var_type,
        })
    }

    /// `[record]`: the signals, each once, none a String.
    fn record(
        &mut self,
        r: RawRecord,
        fmus: &[Option<FmuSpec>],
        names: &HashMap<String, usize>,
    ) -> Vec<VarRef> {
        let mut record = Vec::new();
        for s in r.signals {
            if let Some(vr) = self.resolve(fmus, names, &s, "[record]", "signal") {
                let v = &fmus[vr.fmu].as_ref().unwrap().model.variables[vr.var];
                if v.var_type == VarType::String {
                    self.report(
                        s.span(),
                        "[record]",
                        format!("cannot record String variable \"{}\"", s.get_ref()),
                    );
                } else if record.contains(&vr) {
                    self.report(
                        s.span(),
                        "[record]",
                        format!("signal \"{}\" is listed twice", s.get_ref()),
                    );
                } else {
                    record.push(vr);
                }
            }
        }
        record
    }

    /// Resolve `fmu.var`; reports and returns `None` on failure.
    fn resolve(
        &mut self,
        fmus: &[Option<FmuSpec>],
        names: &HashMap<String, usize>,
        s: &Spanned<String>,
        entry: &str,
        what: &str,
    ) -> Option<VarRef> {
        let Some((fname, vname)) = s.get_ref().split_once('.') else {
            self.report(
                s.span(),
                entry,
                format!(
                    "{what} \"{}\" must be written <fmu>.<variable>",
                    s.get_ref()
                ),
            );
            return None;
        };
        let Some(&fi) = names.get(fname) else {
            let h = hint(&suggest(fname, names.keys().map(String::as_str)));
            self.report(
                s.span(),
                entry,
                format!("{what}: unknown FMU \"{fname}\"{h}"),
            );
            return None;
        };
        // The FMU itself had a problem (already reported): stay quiet.
        let md = &fmus[fi].as_ref()?.model;
        match md.variable(vname) {
            Some(_) => {
                let var = md.variables.iter().position(|v| v.name == vname).unwrap();
                Some(VarRef { fmu: fi, var })
            }
            None => {
                let h = why_not(md, vname);
                self.report(
                    s.span(),
                    entry,
                    format!("{what}: FMU \"{fname}\" has no variable \"{vname}\"{h}"),
                );
                None
            }
        }
    }

    fn parameters(
        &mut self,
        md: &ModelDescription,
        entry: &str,
        params: &BTreeMap<Spanned<String>, Spanned<toml::Value>>,
    ) -> Vec<(usize, Value)> {
        let mut out = Vec::new();
        let mut sorted: Vec<_> = params.iter().collect();
        sorted.sort_by_key(|(k, _)| k.span().start);
        for (k, val) in sorted {
            let name = k.get_ref();
            let Some(idx) = md.variables.iter().position(|v| &v.name == name) else {
                let h = why_not(md, name);
                self.report(
                    k.span(),
                    entry,
                    format!("parameter \"{name}\": no such variable{h}"),
                );
                continue;
            };
            let var = &md.variables[idx];
            if var.causality != Causality::Parameter {
                self.report(
                    k.span(),
                    entry,
                    format!(
                        "\"{name}\" is not a parameter (its causality is {})",
                        var.causality
                    ),
                );
                continue;
            }
            if var.variability == Variability::Constant {
                self.report(k.span(), entry, format!("\"{name}\" is a constant"));
                continue;
            }
            let v = val.get_ref();
            let converted = match (var.var_type, v) {
                (VarType::Real, toml::Value::Float(x)) => Some(Value::Real(*x)),
                (VarType::Real, toml::Value::Integer(i)) => Some(Value::Real(*i as f64)),
                (VarType::Integer | VarType::Enumeration, toml::Value::Integer(i)) => {
                    match i32::try_from(*i) {
                        Ok(i) => Some(Value::Integer(i)),
                        Err(_) => {
                            self.report(
                                val.span(),
                                entry,
                                format!("parameter \"{name}\": {i} does not fit a 32-bit Integer"),
                            );
                            continue;
                        }
                    }
                }
                (VarType::Boolean, toml::Value::Boolean(b)) => Some(Value::Boolean(*b)),
                (VarType::String, toml::Value::String(s)) => {
                    if s.contains('\0') {
                        None
                    } else {
                        Some(Value::String(resolve_file_parameter(&self.base(), s)))
                    }
                }
                _ => None,
            };
            match converted {
                Some(c) => match bound_problem(var, &c) {
                    Some(message) => self.report(val.span(), entry, message),
                    None => out.push((idx, c)),
                },
                None => self.report(
                    val.span(),
                    entry,
                    format!(
                        "parameter \"{name}\" is {} but the value given is a TOML {}",
                        var.var_type,
                        v.type_str()
                    ),
                ),
            }
        }
        out
    }
}
