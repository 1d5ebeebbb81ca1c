//! Reader and smooth interpolant for ROSCO rotor-performance tables
//! (`Cp_Ct_Cq.<turbine>.txt`, as written by the ROSCO toolbox's
//! `write_rotor_performance` and read by its `load_from_txt`).
//!
//! # Format
//! ```text
//! # ----- Rotor performance tables for the <turbine> wind turbine -----
//! # Pitch angle vector - x axis (matrix columns) (deg)
//! -1.0   -0.5   0.0   0.5
//! # TSR vector - y axis (matrix rows) (-)
//! 3.0    3.5    4.0
//! # Wind speed vector - z axis (m/s)
//! 11.4
//!
//! # Power coefficient
//!
//! <one row per TSR, one column per pitch angle>
//!
//! # Thrust coefficient
//! <same shape>
//! # Torque coefficient
//! <same shape>
//! ```
//! Sections are recognised by their `#` header (case-insensitive: "pitch
//! angle", "tsr", "wind speed", "power coef", "thrust coef", "torque coef");
//! other `#` lines and blank lines are ignored. Pitch angles are in degrees in
//! the file and radians in the API. The pitch and TSR vectors must be one line
//! each, strictly increasing, finite; TSR must be non-negative, with at least
//! two values (pitch may have one, for fixed-pitch rotors). The power
//! coefficient matrix is required; thrust and torque matrices, if present, must
//! have the same shape (they are kept but not used for the dynamics).
//!
//! # Interpolation
//! [`CpTable::cp`] is the tensor-product bicubic spline through the table
//! (piecewise bicubic Hermite patches whose node derivatives come from 1-D
//! not-a-knot cubic splines along each axis, the default end condition of
//! MATLAB's `spline` and SciPy's `CubicSpline`). It is C2 inside the table (so no
//! kinks for an integrator's step-size control) and reproduces every table
//! entry exactly. Outside the table's range each coordinate is clamped to it,
//! i.e. the edge value is held (the slope across the edge becomes zero).

use fmu_export::excerpt;
use fmu_export::file_param::{number, MAX_FIELDS_PER_LINE};
use fmu_export::memory::{alloc_error, try_vec};
use std::fmt;
use std::path::{Path, PathBuf};

/// A tabulated power-coefficient surface `C_P(lambda, beta)`.
#[derive(Clone, Debug, PartialEq)]
pub struct CpTable {
    /// Tip-speed ratios of the rows \[-\], strictly increasing.
    tsr: Vec<f64>,
    /// Pitch angles of the columns \[rad\], strictly increasing.
    pitch_rad: Vec<f64>,
    /// Wind speeds the table was computed at \[m/s\] (informative only).
    wind_speeds: Vec<f64>,
    /// C_P, row-major: `cp[i_tsr * n_pitch + j_pitch]`.
    cp: Vec<f64>,
    /// dC_P/dlambda at the nodes.
    dcp_dtsr: Vec<f64>,
    /// dC_P/dbeta \[1/rad\] at the nodes.
    dcp_dpitch: Vec<f64>,
    /// d2C_P/(dlambda dbeta) at the nodes.
    dcp_cross: Vec<f64>,
    /// Thrust coefficient matrix, if the file had one (same layout as `cp`).
    ct: Option<Vec<f64>>,
    /// Torque coefficient matrix, if the file had one (same layout as `cp`).
    cq: Option<Vec<f64>>,
}

/// Why a Cp table was refused. Displays as `path:line: reason` (line 1-based;
/// `path: reason` when the failure concerns the whole file, e.g. it cannot be read).
#[derive(Debug)]
pub struct CpTableError {
    /// The file (or the origin name given to [`parse_cp_table`]).
    pub path: PathBuf,
    /// 1-based line number, or 0 for the whole file.
    pub line: usize,
    /// What is wrong.
    pub reason: String,
    /// The OS error, when the file could not be read.
    pub io: Option<std::io::Error>,
}

impl fmt::Display for CpTableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = fmu_export::shown_path(&self.path);
        if self.line == 0 {
            write!(f, "{path}: {}", self.reason)
        } else {
            write!(f, "{path}:{}: {}", self.line, self.reason)
        }
    }
}

impl std::error::Error for CpTableError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.io.as_ref().map(|e| e as _)
    }
}

/// Most entries (TSR values times pitch angles) of a table: 2^20, e.g. 1024
/// by 1024; a ROSCO table has a few thousand.
pub const MAX_TABLE_ENTRIES: usize = 1 << 20;

/// Reads a ROSCO `Cp_Ct_Cq.<turbine>.txt` file (see the module docs for the format).
///
/// The file is read with [`fmu_export::read_text_file`]: a regular file of at
/// most 64 MiB, lines of at most 64 KiB, no NUL bytes, UTF-8; a FIFO, a
/// device or a folder is refused without being read. A line holds at most
/// 4096 numbers and the table at most [`MAX_TABLE_ENTRIES`] entries. An error
/// quotes at most a short escaped excerpt of an entry.
pub fn load_cp_table(path: impl AsRef<Path>) -> Result<CpTable, CpTableError> {
    let path = path.as_ref();
    match fmu_export::read_text_file(path) {
        Ok(text) => parse_cp_table(&text, path),
        Err(e) => Err(read_error(e, path)),
    }
}

/// Why the text of the table at `path` could not be read, as [`load_cp_table`] words it.
pub fn read_error(e: fmu_export::FileError, path: &Path) -> CpTableError {
    CpTableError {
        path: path.to_path_buf(),
        line: e.line.unwrap_or(0),
        reason: if e.io.is_some() {
            format!("cannot read the Cp table: {}", e.reason)
        } else {
            e.reason
        },
        io: e.io,
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Section {
    Pitch,
    Tsr,
    Wind,
    Cp,
    Ct,
    Cq,
}

impl Section {
    /// Bounds past which a value is not a rotor's performance data (and would make
    /// the spline's arithmetic overflow): coefficients within ±100, axes within ±1e6.
    fn plausible_magnitude(self) -> f64 {
        match self {
            Section::Cp | Section::Ct | Section::Cq => 100.0,
            Section::Pitch | Section::Tsr | Section::Wind => 1e6,
        }
    }

    fn from_header(comment: &str) -> Option<Self> {
        let c = comment.to_ascii_lowercase();
        if c.contains("pitch angle") {
            Some(Self::Pitch)
        } else if c.contains("tsr")
            || c.contains("tip speed ratio")
            || c.contains("tip-speed ratio")
        {
            Some(Self::Tsr)
        } else if c.contains("wind speed") {
            Some(Self::Wind)
        } else if c.contains("power coef") {
            Some(Self::Cp)
        } else if c.contains("thrust coef") {
            Some(Self::Ct)
        } else if c.contains("torque coef") {
            Some(Self::Cq)
        } else {
            None
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Pitch => "pitch angle vector",
            Self::Tsr => "TSR vector",
            Self::Wind => "wind speed vector",
            Self::Cp => "power coefficient matrix",
            Self::Ct => "thrust coefficient matrix",
            Self::Cq => "torque coefficient matrix",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Parses the text of a ROSCO Cp table; `origin` names it in error messages.
pub fn parse_cp_table(text: &str, origin: &Path) -> Result<CpTable, CpTableError> {
    let fail = |line: usize, reason: String| CpTableError {
        path: origin.to_path_buf(),
        line,
        reason,
        io: None,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // Per section: its values and the number of data lines seen.
    let mut data: [Vec<f64>; 6] = Default::default();
    let mut rows = [0usize; 6];
    let mut header_line = [0usize; 6];
    let mut current: Option<Section> = None;
    let mut last_line = 0;

    // Checks that a finished matrix section has one row per TSR.
    let close = |sec: Option<Section>, rows: &[usize; 6], n_tsr: usize, at: usize| match sec {
        Some(s @ (Section::Cp | Section::Ct | Section::Cq)) if rows[s.index()] != n_tsr => {
            Err(fail(
                at,
                format!(
                    "the {} has {} rows, expected {} (one per TSR value)",
                    s.name(),
                    rows[s.index()],
                    n_tsr
                ),
            ))
        }
        _ => Ok(()),
    };

    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        last_line = line_no;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(sec) = Section::from_header(comment) {
                close(current, &rows, data[Section::Tsr.index()].len(), line_no)?;
                if header_line[sec.index()] != 0 {
                    return Err(fail(
                        line_no,
                        format!(
                            "second {} header (first at line {})",
                            sec.name(),
                            header_line[sec.index()]
                        ),
                    ));
                }
                header_line[sec.index()] = line_no;
                current = Some(sec);
            }
            continue;
        }
        let Some(sec) = current else {
            return Err(fail(line_no, "numbers before any section header".into()));
        };
        let mut values = Vec::new();
        for token in line.split_whitespace() {
            if values.len() == MAX_FIELDS_PER_LINE {
                return Err(fail(
                    line_no,
                    format!(
                        "more than {MAX_FIELDS_PER_LINE} entries on one line of the {}",
                        sec.name()
                    ),
                ));
            }
            match token.parse::<f64>() {
                Ok(v) if v.is_finite() && v.abs() > sec.plausible_magnitude() => {
                    return Err(fail(
                        line_no,
                        format!(
                            "implausible entry {} in the {} (beyond ±{:e})",
                            excerpt(token),
                            sec.name(),
                            sec.plausible_magnitude()
                        ),
                    ))
                }
                Ok(v) if v.is_finite() => values.push(v),
                Ok(_) => {
                    return Err(fail(
                        line_no,
                        format!("non-finite entry {} in the {}", excerpt(token), sec.name()),
                    ))
                }
                Err(_) => {
                    return Err(fail(
                        line_no,
                        format!("non-numeric entry {} in the {}", excerpt(token), sec.name()),
                    ))
                }
            }
        }
        let i = sec.index();
        match sec {
            Section::Pitch | Section::Tsr | Section::Wind => {
                if rows[i] > 0 {
                    return Err(fail(
                        line_no,
                        format!("the {} must be a single line", sec.name()),
                    ));
                }
                if sec != Section::Wind {
                    check_axis(&values, sec).map_err(|r| fail(line_no, r))?;
                }
            }
            Section::Cp | Section::Ct | Section::Cq => {
                let n_pitch = data[Section::Pitch.index()].len();
                let n_tsr = data[Section::Tsr.index()].len();
                if n_pitch == 0 || n_tsr == 0 {
                    return Err(fail(
                        line_no,
                        format!(
                            "the {} comes before the pitch angle and TSR vectors",
                            sec.name()
                        ),
                    ));
                }
                if n_pitch.saturating_mul(n_tsr) > MAX_TABLE_ENTRIES {
                    return Err(fail(
                        line_no,
                        format!(
                            "{n_tsr} TSR values by {n_pitch} pitch angles are more than \
                             {MAX_TABLE_ENTRIES} table entries"
                        ),
                    ));
                }
                if values.len() != n_pitch {
                    return Err(fail(
                        line_no,
                        format!(
                            "row of the {} has {} values, expected {} (one per pitch angle)",
                            sec.name(),
                            values.len(),
                            n_pitch
                        ),
                    ));
                }
                if rows[i] == n_tsr {
                    return Err(fail(
                        line_no,
                        format!(
                            "the {} has more than {} rows (one per TSR value)",
                            sec.name(),
                            n_tsr
                        ),
                    ));
                }
            }
        }
        rows[i] += 1;
        data[i].try_reserve(values.len()).map_err(|_| {
            fail(
                line_no,
                alloc_error(
                    &format!("the {}", sec.name()),
                    (data[i].len() + values.len()) * 8,
                ),
            )
        })?;
        data[i].extend_from_slice(&values);
    }
    let eof = last_line.max(1);
    close(current, &rows, data[Section::Tsr.index()].len(), eof)?;
    for sec in [Section::Pitch, Section::Tsr, Section::Cp] {
        if rows[sec.index()] == 0 {
            return Err(fail(eof, format!("no {} found", sec.name())));
        }
    }
    let [pitch_deg, tsr, wind, cp, ct, cq] = data;
    let pitch_rad = pitch_deg.iter().map(|d| d.to_radians()).collect();
    let opt = |v: Vec<f64>| (!v.is_empty()).then_some(v);
    CpTable::build(tsr, pitch_rad, wind, cp, opt(ct), opt(cq)).map_err(|e| fail(0, e))
}

/// Validates an axis vector; returns the reason on failure.
fn check_axis(values: &[f64], sec: Section) -> Result<(), String> {
    let min_len = if sec == Section::Tsr { 2 } else { 1 };
    if values.len() < min_len {
        return Err(format!(
            "the {} needs at least {} values, found {}",
            sec.name(),
            min_len,
            values.len()
        ));
    }
    if let Some(w) = values.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!(
            "the {} is not strictly increasing ({} then {})",
            sec.name(),
            number(values[w]),
            number(values[w + 1])
        ));
    }
    if let Some(w) = values.windows(2).position(|w| w[1] - w[0] < 1e-6) {
        return Err(format!(
            "the {} has a spacing below 1e-6 ({} then {})",
            sec.name(),
            number(values[w]),
            number(values[w + 1])
        ));
    }
    if sec == Section::Tsr && values[0] < 0.0 {
        return Err(format!(
            "negative tip-speed ratio {} in the TSR vector",
            number(values[0])
        ));
    }
    Ok(())
}

/// Slopes at the nodes of the not-a-knot cubic spline through `(x[k], f(k))`
/// (the end condition of MATLAB's `spline` and SciPy's `CubicSpline`: the
/// third derivative is continuous at the second and last-but-one nodes). Two
/// nodes give the straight line, three the parabola, one a zero slope.
fn spline_slopes(x: &[f64], f: impl Fn(usize) -> f64) -> Vec<f64> {
    let n = x.len();
    match n {
        0 => return Vec::new(),
        1 => return vec![0.0],
        2 => {
            let s = (f(1) - f(0)) / (x[1] - x[0]);
            return vec![s, s];
        }
        _ => {}
    }
    let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let secant: Vec<f64> = (0..n - 1).map(|k| (f(k + 1) - f(k)) / dx[k]).collect();
    if n == 3 {
        // The parabola through the three points.
        let curv = (secant[1] - secant[0]) / (x[2] - x[0]);
        return vec![
            secant[0] - curv * dx[0],
            secant[0] + curv * dx[0],
            secant[1] + curv * dx[1],
        ];
    }
    // Tridiagonal system in the slopes: sub[k] d[k-1] + diag[k] d[k] + sup[k] d[k+1] = rhs[k].
    let (mut sub, mut diag, mut sup, mut rhs) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let d0 = x[2] - x[0];
    diag[0] = dx[1];
    sup[0] = d0;
    rhs[0] = ((dx[0] + 2.0 * d0) * dx[1] * secant[0] + dx[0] * dx[0] * secant[1]) / d0;
    for k in 1..n - 1 {
        sub[k] = dx[k];
        diag[k] = 2.0 * (dx[k - 1] + dx[k]);
        sup[k] = dx[k - 1];
        rhs[k] = 3.0 * (dx[k] * secant[k - 1] + dx[k - 1] * secant[k]);
    }
    let dn = x[n - 1] - x[n - 3];
    sub[n - 1] = dn;
    diag[n - 1] = dx[n - 3];
    rhs[n - 1] = (dx[n - 2] * dx[n - 2] * secant[n - 3]
        + (2.0 * dn + dx[n - 2]) * dx[n - 3] * secant[n - 2])
        / dn;
    // Thomas algorithm; the pivots stay positive for increasing nodes
    // (the second one is dx[0] + dx[1]).
    for k in 1..n {
        let w = sub[k] / diag[k - 1];
        diag[k] -= w * sup[k - 1];
        rhs[k] -= w * rhs[k - 1];
    }
    let mut slopes = vec![0.0; n];
    slopes[n - 1] = rhs[n - 1] / diag[n - 1];
    for k in (0..n - 1).rev() {
        slopes[k] = (rhs[k] - sup[k] * slopes[k + 1]) / diag[k];
    }
    slopes
}

/// Cubic Hermite interpolation on `[0, 1]` with end values `f0, f1`, slopes
/// `d0, d1` per unit of the original axis, cell width `h`.
fn hermite(f0: f64, f1: f64, d0: f64, d1: f64, h: f64, t: f64) -> f64 {
    let t2 = t * t;
    let t3 = t2 * t;
    (2.0 * t3 - 3.0 * t2 + 1.0) * f0
        + (t3 - 2.0 * t2 + t) * h * d0
        + (3.0 * t2 - 2.0 * t3) * f1
        + (t3 - t2) * h * d1
}

/// The cell `(i0, i1, t, h)` of `x` clamped into the axis.
fn locate(axis: &[f64], x: f64) -> (usize, usize, f64, f64) {
    let n = axis.len();
    if n < 2 {
        return (0, 0, 0.0, 0.0);
    }
    let x = if x.is_nan() {
        axis[0]
    } else {
        x.clamp(axis[0], axis[n - 1])
    };
    let i0 = axis
        .partition_point(|&a| a <= x)
        .saturating_sub(1)
        .min(n - 2);
    let h = axis[i0 + 1] - axis[i0];
    (i0, i0 + 1, ((x - axis[i0]) / h).clamp(0.0, 1.0), h)
}

impl CpTable {
    /// Builds a table from validated axes and a row-major C_P matrix.
    fn build(
        tsr: Vec<f64>,
        pitch_rad: Vec<f64>,
        wind_speeds: Vec<f64>,
        cp: Vec<f64>,
        ct: Option<Vec<f64>>,
        cq: Option<Vec<f64>>,
    ) -> Result<Self, String> {
        let (n_tsr, n_pitch) = (tsr.len(), pitch_rad.len());
        let at = |m: &[f64], i: usize, j: usize| m[i * n_pitch + j];
        let mut dcp_dtsr = try_vec("the C_P table's slopes", 0.0, cp.len())?;
        let mut dcp_dpitch = try_vec("the C_P table's slopes", 0.0, cp.len())?;
        let mut dcp_cross = try_vec("the C_P table's slopes", 0.0, cp.len())?;
        for i in 0..n_tsr {
            let s = spline_slopes(&pitch_rad, |j| at(&cp, i, j));
            dcp_dpitch[i * n_pitch..(i + 1) * n_pitch].copy_from_slice(&s);
        }
        for j in 0..n_pitch {
            let s = spline_slopes(&tsr, |i| at(&cp, i, j));
            let c = spline_slopes(&tsr, |i| at(&dcp_dpitch, i, j));
            for i in 0..n_tsr {
                dcp_dtsr[i * n_pitch + j] = s[i];
                dcp_cross[i * n_pitch + j] = c[i];
            }
        }
        Ok(Self {
            tsr,
            pitch_rad,
            wind_speeds,
            cp,
            dcp_dtsr,
            dcp_dpitch,
            dcp_cross,
            ct,
            cq,
        })
    }

    /// A table from a grid: tip-speed ratios `tsr` (strictly increasing, >= 0,
    /// at least two), pitch angles `pitch_rad` \[rad\] (strictly increasing, at
    /// least one) and `cp[i_tsr][j_pitch]`. Returns the reason when the grid is invalid.
    pub fn from_grid(tsr: &[f64], pitch_rad: &[f64], cp: &[Vec<f64>]) -> Result<Self, String> {
        let all_finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !all_finite(tsr) || !all_finite(pitch_rad) {
            return Err("non-finite axis value".into());
        }
        check_axis(tsr, Section::Tsr)?;
        check_axis(pitch_rad, Section::Pitch)?;
        if cp.len() != tsr.len()
            || cp
                .iter()
                .any(|r| r.len() != pitch_rad.len() || !all_finite(r))
        {
            return Err(format!(
                "C_P must be {} finite rows of {} values",
                tsr.len(),
                pitch_rad.len()
            ));
        }
        if tsr.len().saturating_mul(pitch_rad.len()) > MAX_TABLE_ENTRIES {
            return Err(format!(
                "{} TSR values by {} pitch angles are more than {MAX_TABLE_ENTRIES} table entries",
                tsr.len(),
                pitch_rad.len()
            ));
        }
        Self::build(
            tsr.to_vec(),
            pitch_rad.to_vec(),
            Vec::new(),
            cp.concat(),
            None,
            None,
        )
    }

    /// Power coefficient at tip-speed ratio `lambda` \[-\] and pitch `beta_rad`
    /// \[rad\]: the bicubic spline through the table, with the edge value
    /// held outside its range (NaN coordinates are taken as the lowest node).
    pub fn cp(&self, lambda: f64, beta_rad: f64) -> f64 {
        let n_pitch = self.pitch_rad.len();
        let (i0, i1, tx, hx) = locate(&self.tsr, lambda);
        let (j0, j1, ty, hy) = locate(&self.pitch_rad, beta_rad);
        let k = |i: usize, j: usize| i * n_pitch + j;
        // Along pitch at the two TSR nodes: the value and its lambda-slope.
        let along_pitch = |i: usize| {
            let value = hermite(
                self.cp[k(i, j0)],
                self.cp[k(i, j1)],
                self.dcp_dpitch[k(i, j0)],
                self.dcp_dpitch[k(i, j1)],
                hy,
                ty,
            );
            let slope = hermite(
                self.dcp_dtsr[k(i, j0)],
                self.dcp_dtsr[k(i, j1)],
                self.dcp_cross[k(i, j0)],
                self.dcp_cross[k(i, j1)],
                hy,
                ty,
            );
            (value, slope)
        };
        let (f0, d0) = along_pitch(i0);
        let (f1, d1) = along_pitch(i1);
        hermite(f0, f1, d0, d1, hx, tx)
    }

    /// Tip-speed ratios of the rows \[-\].
    pub fn tsr(&self) -> &[f64] {
        &self.tsr
    }

    /// Pitch angles of the columns \[rad\].
    pub fn pitch_rad(&self) -> &[f64] {
        &self.pitch_rad
    }

    /// Wind speeds listed in the file \[m/s\] (informative only).
    pub fn wind_speeds(&self) -> &[f64] {
        &self.wind_speeds
    }

    /// The tabulated C_P at row `i_tsr`, column `j_pitch`, if in range.
    pub fn node(&self, i_tsr: usize, j_pitch: usize) -> Option<f64> {
        (i_tsr < self.tsr.len() && j_pitch < self.pitch_rad.len())
            .then(|| self.cp[i_tsr * self.pitch_rad.len() + j_pitch])
    }

    /// Writes the table in the ROSCO format (6 decimals, as the ROSCO toolbox
    /// does). Thrust and torque matrices are written only when the table has them.
    pub fn to_rosco_string(&self, title: &str) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let n_pitch = self.pitch_rad.len();
        let row = |s: &mut String, v: &[f64], prec: usize| {
            for x in v {
                let _ = write!(s, "{x:.prec$}   ");
            }
            s.push('\n');
        };
        let _ = writeln!(
            s,
            "# ----- Rotor performance tables for the {title} wind turbine -----"
        );
        s.push_str("# Pitch angle vector - x axis (matrix columns) (deg)\n");
        let deg: Vec<f64> = self.pitch_rad.iter().map(|r| r.to_degrees()).collect();
        row(&mut s, &deg, 4);
        s.push_str("# TSR vector - y axis (matrix rows) (-)\n");
        row(&mut s, &self.tsr, 4);
        if !self.wind_speeds.is_empty() {
            s.push_str("# Wind speed vector - z axis (m/s)\n");
            row(&mut s, &self.wind_speeds, 4);
        }
        let matrices = [
            ("Power", Some(&self.cp)),
            ("Thrust", self.ct.as_ref()),
            ("Torque", self.cq.as_ref()),
        ];
        for (name, m) in matrices {
            if let Some(m) = m {
                let _ = write!(s, "\n# {name} coefficient\n\n");
                for r in m.chunks(n_pitch) {
                    row(&mut s, r, 6);
                }
            }
        }
        s
    }

    /// Attaches thrust and torque matrices (row-major, same shape as C_P); used
    /// when writing a complete ROSCO file. Returns `None` on a shape mismatch.
    pub fn with_ct_cq(mut self, ct: Vec<f64>, cq: Vec<f64>, wind_speeds: Vec<f64>) -> Option<Self> {
        if ct.len() != self.cp.len() || cq.len() != self.cp.len() {
            return None;
        }
        self.ct = Some(ct);
        self.cq = Some(cq);
        self.wind_speeds = wind_speeds;
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHIPPED: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/Cp_Ct_Cq.CART_analytic.txt"
    );

    /// Axial induction `a` of an actuator disc with power coefficient `c_p`
    /// (`C_P = 4 a (1 - a)^2`, bisection on `[-0.5, 1/3]`); illustrative Ct only.
    fn induction(c_p: f64) -> f64 {
        numerics::bisect(
            |a| c_p - 4.0 * a * (1.0 - a) * (1.0 - a),
            -0.5,
            1.0 / 3.0,
            80,
        )
    }

    /// The shipped test table, written from the analytic surface of the `aero` crate.
    fn analytic_table() -> CpTable {
        let tsr: Vec<f64> = (2..=32).map(|k| 0.5 * k as f64).collect();
        // Fine pitch steps near zero, where the Heier surface changes quickly with pitch.
        let pitch_deg = [
            0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0,
            15.0, 20.0, 25.0, 30.0,
        ];
        let pitch_rad: Vec<f64> = pitch_deg.iter().map(|d: &f64| d.to_radians()).collect();
        let round6 = |x: f64| (x * 1e6).round() / 1e6;
        let cp: Vec<Vec<f64>> = tsr
            .iter()
            .map(|&l| pitch_rad.iter().map(|&b| round6(aero::cp(l, b))).collect())
            .collect();
        let flat = cp.concat();
        let ct = flat
            .iter()
            .map(|&c| round6(4.0 * induction(c) * (1.0 - induction(c))))
            .collect();
        let cq = flat
            .iter()
            .enumerate()
            .map(|(k, &c)| round6(c / tsr[k / pitch_rad.len()]))
            .collect();
        CpTable::from_grid(&tsr, &pitch_rad, &cp)
            .unwrap()
            .with_ct_cq(ct, cq, vec![7.0])
            .unwrap()
    }

    fn analytic_text() -> String {
        analytic_table().to_rosco_string("CART (analytic Heier/Slootweg surface of the aero crate, Ct from actuator-disc theory)")
    }

    /// Rewrites the shipped table: `cargo test -p wind_turbine -- --ignored regenerate`.
    #[test]
    #[ignore]
    fn regenerate_shipped_table() {
        std::fs::create_dir_all(Path::new(SHIPPED).parent().unwrap()).unwrap();
        std::fs::write(SHIPPED, analytic_text()).unwrap();
    }

    #[test]
    fn shipped_table_is_the_generator_output_and_round_trips() {
        let text = std::fs::read_to_string(SHIPPED).unwrap();
        assert_eq!(text, analytic_text(), "regenerate the shipped table");
        let table = load_cp_table(SHIPPED).unwrap();
        assert_eq!(table.tsr().len(), 31);
        assert_eq!(table.pitch_rad().len(), 20);
        assert_eq!(table.wind_speeds(), &[7.0]);
        // Writing what was read gives the same file.
        let again = parse_cp_table(&table.to_rosco_string("x"), Path::new("mem")).unwrap();
        assert_eq!(again.tsr(), table.tsr());
        for (a, b) in again.pitch_rad().iter().zip(table.pitch_rad()) {
            assert!((a - b).abs() < 1e-15);
        }
        assert_eq!(again.cp, table.cp);
        assert_eq!(again.ct, table.ct);
        assert_eq!(again.cq, table.cq);
    }

    #[test]
    fn interpolant_reproduces_nodes_and_the_analytic_surface() {
        let table = load_cp_table(SHIPPED).unwrap();
        for (i, &l) in table.tsr().iter().enumerate() {
            for (j, &b) in table.pitch_rad().iter().enumerate() {
                let node = table.node(i, j).unwrap();
                assert_eq!(table.cp(l, b), node, "node ({i}, {j})");
                assert!((node - aero::cp(l, b)).abs() <= 5e-7 + 1e-12);
            }
        }
        // Between nodes, in the operating region, the spline follows the surface.
        let (mut worst, mut at) = (0.0, (0.0, 0.0));
        for k in 0..=400 {
            let l = 4.0 + k as f64 * 0.02;
            for bd in [0.0, 0.7, 2.5, 7.0, 13.0] {
                let b = f64::to_radians(bd);
                let e = (table.cp(l, b) - aero::cp(l, b)).abs();
                if e > worst {
                    worst = e;
                    at = (l, bd);
                }
            }
        }
        assert!(worst < 2.5e-3, "max interpolation error {worst} at {at:?}");
    }

    #[test]
    fn interpolant_is_c1_across_nodes() {
        let table = load_cp_table(SHIPPED).unwrap();
        let h = 1e-6;
        // Across the TSR node 7.5 and the pitch node 4 deg, at off-node other coordinates.
        let b = f64::to_radians(2.3);
        let (l0, c0) = (7.5, table.cp(7.5, b));
        let left = (c0 - table.cp(l0 - h, b)) / h;
        let right = (table.cp(l0 + h, b) - c0) / h;
        assert!(
            (left - right).abs() < 1e-4,
            "lambda slopes {left} vs {right}"
        );
        let b0 = f64::to_radians(4.0);
        let c0 = table.cp(6.3, b0);
        let left = (c0 - table.cp(6.3, b0 - h)) / h;
        let right = (table.cp(6.3, b0 + h) - c0) / h;
        assert!(
            (left - right).abs() < 1e-3,
            "pitch slopes {left} vs {right}"
        );
        // Slope continuity along lambda on a fine scan (no cell-boundary jumps).
        let mut prev: Option<f64> = None;
        for k in 0..2980 {
            let l = 1.01 + k as f64 * 0.005;
            let s = (table.cp(l + h, b) - table.cp(l - h, b)) / (2.0 * h);
            if let Some(p) = prev {
                assert!(
                    (s - p).abs() < 2e-3,
                    "slope jump near lambda {l}: {p} -> {s}"
                );
            }
            prev = Some(s);
        }
    }

    #[test]
    fn edge_values_are_held_outside_the_table() {
        let table = load_cp_table(SHIPPED).unwrap();
        assert_eq!(table.cp(0.2, 0.0), table.cp(1.0, 0.0));
        assert_eq!(table.cp(1e6, 0.0), table.cp(16.0, 0.0));
        assert_eq!(table.cp(7.0, 1.0), table.cp(7.0, f64::to_radians(30.0)));
        assert_eq!(table.cp(7.0, -0.1), table.cp(7.0, 0.0));
        assert!(table.cp(f64::NAN, f64::NAN).is_finite());
    }

    const GOOD: &str = "\
# ----- Rotor performance tables for a test wind turbine -----
# Pitch angle vector - x axis (matrix columns) (deg)
0.0   5.0   10.0
# TSR vector - y axis (matrix rows) (-)
2.0   6.0
# Wind speed vector - z axis (m/s)
7.0

# Power coefficient

0.10   0.08   0.05
0.45   0.30   0.10

# Thrust coefficient

0.3   0.2   0.1
0.8   0.6   0.3

# Torque coefficient

0.050   0.040   0.025
0.075   0.050   0.017
";

    fn refusal(text: &str) -> CpTableError {
        parse_cp_table(text, Path::new("t.txt")).expect_err("must be refused")
    }

    #[test]
    fn the_good_sample_parses() {
        let t = parse_cp_table(GOOD, Path::new("t.txt")).unwrap();
        assert_eq!(t.tsr(), &[2.0, 6.0]);
        assert_eq!(t.node(1, 0), Some(0.45));
        assert!((t.pitch_rad()[2] - 10f64.to_radians()).abs() < 1e-15);
        // CRLF line ends and a BOM are accepted.
        let crlf = format!("\u{feff}{}", GOOD.replace('\n', "\r\n"));
        assert_eq!(parse_cp_table(&crlf, Path::new("t.txt")).unwrap(), t);
    }

    #[test]
    fn each_refusal_reports_its_line() {
        let cases: [(String, usize, &str); 13] = [
            (
                GOOD.replace("0.45   0.30   0.10", "0.45   0.30"),
                12,
                "has 2 values, expected 3",
            ),
            (
                GOOD.replace("0.45   0.30   0.10\n", ""),
                13,
                "power coefficient matrix has 1 rows, expected 2",
            ),
            (
                GOOD.replace("0.45   0.30   0.10\n", "0.45   0.30   0.10\n0.1 0.1 0.1\n"),
                13,
                "more than 2 rows",
            ),
            (
                GOOD.replace("0.30   0.10\n", "0.3O   0.10\n"),
                12,
                "non-numeric entry \"0.3O\"",
            ),
            (
                GOOD.replace("0.8   0.6", "0.8   NaN"),
                17,
                "non-finite entry \"NaN\"",
            ),
            (
                GOOD.replace("0.30   0.10\n", "1.7e308   0.10\n"),
                12,
                "implausible entry \"1.7e308\"",
            ),
            (
                GOOD.replace("2.0   6.0", "2.0   2.0000000001"),
                5,
                "spacing below 1e-6",
            ),
            (
                GOOD.replace("0.0   5.0   10.0", "0.0   5.0   5.0"),
                3,
                "pitch angle vector is not strictly increasing",
            ),
            (
                GOOD.replace("2.0   6.0", "6.0   2.0"),
                5,
                "TSR vector is not strictly increasing",
            ),
            (
                format!("0.1 0.2\n{GOOD}"),
                1,
                "numbers before any section header",
            ),
            (
                GOOD.replace("# Power coefficient", "# (no header)"),
                11,
                "wind speed vector must be a single line",
            ),
            (
                GOOD.lines().take(8).collect::<Vec<_>>().join("\n"),
                7,
                "no power coefficient matrix",
            ),
            (
                GOOD.replace("0.017\n", "0.017\n0.1 0.2 0.3\n"),
                23,
                "torque coefficient matrix has more than 2 rows",
            ),
        ];
        for (text, line, reason) in cases {
            let e = refusal(&text);
            let shown = e.to_string();
            assert_eq!(e.line, line, "{shown}");
            assert!(shown.starts_with(&format!("t.txt:{line}: ")), "{shown}");
            assert!(shown.contains(reason), "{shown} lacks '{reason}'");
        }
    }

    #[test]
    fn missing_file_reports_the_os_error() {
        let e = load_cp_table("/nonexistent/dir/Cp_Ct_Cq.none.txt").unwrap_err();
        assert_eq!(e.line, 0);
        assert_eq!(
            e.io.as_ref().map(|io| io.kind()),
            Some(std::io::ErrorKind::NotFound)
        );
        let shown = e.to_string();
        assert!(
            shown.starts_with("/nonexistent/dir/Cp_Ct_Cq.none.txt: cannot read"),
            "{shown}"
        );
        assert!(std::error::Error::source(&e).is_some());
    }

    #[test]
    fn from_grid_refuses_bad_grids() {
        assert!(CpTable::from_grid(&[1.0], &[0.0], &[vec![0.1]]).is_err());
        assert!(CpTable::from_grid(&[1.0, 1.0], &[0.0], &[vec![0.1], vec![0.2]]).is_err());
        assert!(CpTable::from_grid(&[1.0, 2.0], &[0.0], &[vec![0.1], vec![f64::NAN]]).is_err());
        assert!(CpTable::from_grid(&[1.0, 2.0], &[0.0, 0.1], &[vec![0.1], vec![0.2]]).is_err());
        // A single pitch column is allowed (fixed-pitch rotor) and constant in pitch.
        let t = CpTable::from_grid(&[1.0, 2.0, 3.0], &[0.0], &[vec![0.1], vec![0.3], vec![0.2]])
            .unwrap();
        assert_eq!(t.cp(2.0, 0.3), 0.3);
    }

    /// Loads `path` on another thread; fails (instead of hanging) after 10 s.
    fn load_within_10_s(path: &Path) -> Result<CpTable, CpTableError> {
        let p = path.to_path_buf();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(load_cp_table(&p));
        });
        rx.recv_timeout(std::time::Duration::from_secs(10))
            .expect("loading the C_P table hung for 10 s")
    }

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("cp_table_test_{}_{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_at_once() {
        let d = temp_dir("fifo");
        let p = d.join("Cp_Ct_Cq.fifo.txt");
        assert!(std::process::Command::new("mkfifo")
            .arg(&p)
            .status()
            .unwrap()
            .success());
        let e = load_within_10_s(&p).unwrap_err();
        let _ = std::fs::remove_dir_all(&d);
        assert!(
            e.reason.contains("FIFO (named pipe), not a regular file"),
            "{e}"
        );
        assert!(e.to_string().starts_with(&p.display().to_string()), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_folders_are_refused_unread() {
        for p in ["/dev/zero", "/dev/urandom", "/"] {
            let e = load_within_10_s(Path::new(p)).unwrap_err();
            assert!(e.reason.contains("not a regular file"), "{p}: {e}");
        }
    }

    #[test]
    fn a_file_above_the_size_limit_and_a_nul_line_are_refused() {
        let d = temp_dir("big");
        let p = d.join("Cp_Ct_Cq.big.txt");
        // 256 MiB of NUL bytes in one line, sparse.
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(256 << 20).unwrap();
        drop(f);
        let e = load_within_10_s(&p).unwrap_err();
        assert!(e.reason.contains("above the limit of"), "{e}");
        assert!(e.to_string().len() < 300, "{e}");
        // A long line under the size limit, and a NUL byte.
        std::fs::write(&p, [GOOD.as_bytes(), &vec![0u8; 1 << 20]].concat()).unwrap();
        let e = load_within_10_s(&p).unwrap_err();
        assert!(e.reason.contains("per line"), "{e}");
        assert!(e.to_string().len() < 300, "{e}");
        std::fs::write(&p, GOOD.replace("0.30", "0.3\0")).unwrap();
        let e = load_within_10_s(&p).unwrap_err();
        assert!(e.reason.contains("NUL byte") && e.line > 0, "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[cfg(unix)]
    #[test]
    fn etc_passwd_is_not_quoted() {
        let Ok(text) = std::fs::read_to_string("/etc/passwd") else {
            return;
        };
        let e = load_within_10_s(Path::new("/etc/passwd"))
            .unwrap_err()
            .to_string();
        for line in text.lines().filter(|l| !l.is_empty()) {
            assert!(!e.contains(line), "{e:?} quotes {line:?}");
        }
    }

    #[test]
    fn entries_are_quoted_short_and_escaped() {
        let long = format!("{}\x1b[2J", "7".repeat(20) + &"x".repeat(10_000));
        let e = refusal(&GOOD.replace("0.30   0.10\n", &format!("{long}   0.10\n")));
        assert!(e.reason.len() < 200, "{e}");
        assert!(!e.reason.contains('\x1b'), "{e:?}");
        let e = refusal(&GOOD.replace("2.0   6.0", &"1 ".repeat(5000)));
        assert!(e.reason.contains("more than 4096 entries"), "{e}");
    }

    #[test]
    fn a_table_above_the_entry_limit_is_refused() {
        let axis = |n: usize| (0..n).map(|k| format!("{k} ")).collect::<String>();
        let text = format!(
            "# Pitch angle vector\n{}\n# TSR vector\n{}\n# Power coefficient\n0\n",
            axis(4000),
            axis(4000)
        );
        let e = refusal(&text);
        assert!(e.reason.contains("more than 1048576 table entries"), "{e}");
    }
}
