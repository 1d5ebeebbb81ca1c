//! Hub-height wind files for playback.
//!
//! Two formats, chosen by the file extension:
//!
//! * `.csv` (any case): **CSV `time,speed`** — fields separated by commas,
//!   semicolons or whitespace; `#` starts a comment (whole line or trailing);
//!   blank lines are ignored; the first content line may be a single header
//!   of non-numeric text. Columns beyond the second are ignored.
//! * anything else: **OpenFAST InflowWind uniform wind file** (`WindType = 2`,
//!   the "hub-height" file): lines starting with `!` (or `#`) are comments,
//!   blank lines are ignored, and each data row holds whitespace-separated
//!   columns `Time \[s\]`, `Wind Speed [m/s]` (horizontal, at hub height),
//!   `Wind Dir`, `Vert Speed`, `Horiz Shear`, `Pwr Law Vert Shear`,
//!   `Lin Vert Shear`, `Gust Speed` and, in newer files, `Upflow`. Only the
//!   first two columns are used (and required).
//!
//! The samples become a held [`WindRecord`]: PCHIP playback between samples,
//! the first / last speed held before / after the file's time span.

use crate::record::WindRecord;
use fmu_export::excerpt;
use fmu_export::file_param::{number, MAX_FIELDS_PER_LINE};
use fmu_export::memory::try_with_capacity;
use std::fmt;
use std::path::{Path, PathBuf};

/// Why a wind file could not be loaded: `path:line: reason` (1-based line,
/// left out when the problem is not on one line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WindFileError {
    /// The file that was being read.
    pub path: PathBuf,
    /// 1-based line number of the offending line, if there is one.
    pub line: Option<usize>,
    /// What is wrong, in words.
    pub reason: String,
}

impl fmt::Display for WindFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = fmu_export::shown_path(&self.path);
        match self.line {
            Some(line) => write!(f, "{path}:{line}: {}", self.reason),
            None => write!(f, "{path}: {}", self.reason),
        }
    }
}

impl std::error::Error for WindFileError {}

/// The two supported layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Csv,
    InflowWind,
}

impl Format {
    fn for_path(path: &Path) -> Self {
        let is_csv = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if is_csv {
            Format::Csv
        } else {
            Format::InflowWind
        }
    }

    fn name(self) -> &'static str {
        match self {
            Format::Csv => "CSV time,speed file",
            Format::InflowWind => "InflowWind uniform wind file",
        }
    }
}

/// Loads a hub-height wind file (format by extension, see the module
/// documentation) into a held [`WindRecord`].
///
/// The file is read with [`fmu_export::read_text_file`]: a regular file of at
/// most 64 MiB ([`fmu_export::file_param::MAX_FILE_BYTES`]), lines of at most
/// 64 KiB, no NUL bytes, UTF-8; a FIFO, a device or a folder is refused
/// without being read. Refuses, with the 1-based line where there is one: a
/// missing or unreadable file (with the OS error), no data or fewer than 2
/// samples, more than [`MAX_SAMPLES`] samples, fewer than 2 or more than
/// 4096 columns, non-numeric time or speed, NaN or infinite values, a
/// negative speed, and times that are not strictly increasing. An error
/// quotes the file only after its first data row (a file that has none may
/// not be a wind file at all), and then a short escaped excerpt.
pub fn load_wind_file(path: &Path) -> Result<WindRecord, WindFileError> {
    let text = fmu_export::read_text_file(path).map_err(|e| read_error(e, path))?;
    parse_wind_file(&text, path)
}

/// Why the text of the wind file at `path` could not be read, as
/// [`load_wind_file`] words it.
pub fn read_error(e: fmu_export::FileError, path: &Path) -> WindFileError {
    WindFileError {
        path: path.to_path_buf(),
        line: e.line,
        reason: e.reason,
    }
}

/// The record of a wind file's `text` (read from `path`, which also picks the
/// format): the parsing half of [`load_wind_file`].
pub fn parse_wind_file(text: &str, path: &Path) -> Result<WindRecord, WindFileError> {
    let error = |line: Option<usize>, reason: String| WindFileError {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let format = Format::for_path(path);
    let (times, speeds) =
        parse_samples(text, format).map_err(|(line, reason)| error(line, reason))?;
    WindRecord::held_samples(times, speeds).map_err(|reason| error(None, reason))
}

/// Most samples a wind file may hold: 2^22 (58 h at 20 Hz), as many as the
/// largest synthesised record ([`crate::kaimal::MAX_POINTS`]).
pub const MAX_SAMPLES: usize = 1 << 22;

/// Plausibility bounds of a hub-height wind record; beyond them the file is not
/// one (and the playback's slopes would overflow).
const MAX_WIND_SPEED: f64 = 200.0; // m/s
const MIN_TIME_STEP: f64 = 1e-6; // s
const MAX_TIME: f64 = 1e12; // s

/// A parse failure: optional 1-based line and reason.
type ParseError = (Option<usize>, String);

/// Parses the text of a wind file into sample times \[s\] and speeds [m/s],
/// validating every row.
fn parse_samples(text: &str, format: Format) -> Result<(Vec<f64>, Vec<f64>), ParseError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // Every sample is a line: reserve for them up front, fallibly.
    let rows = text.lines().count().min(MAX_SAMPLES);
    let mut times =
        try_with_capacity("the wind file's sample times", rows).map_err(|e| (None, e))?;
    let mut speeds = try_with_capacity("the wind file's speeds", rows).map_err(|e| (None, e))?;
    let mut previous_line = 0;
    let mut seen_content = false;
    for (index, raw_line) in text.lines().enumerate() {
        let line_number = index + 1;
        let content = match format {
            Format::Csv => raw_line.split('#').next().unwrap_or("").trim(),
            Format::InflowWind => raw_line.trim(),
        };
        if content.is_empty() || (format == Format::InflowWind && content.starts_with(['!', '#'])) {
            continue;
        }
        let first_content = !seen_content;
        seen_content = true;
        let fields = split_fields(content, format);
        let fail = |reason: String| Err((Some(line_number), reason));
        if fields.len() > MAX_FIELDS_PER_LINE {
            return fail(format!(
                "more than {MAX_FIELDS_PER_LINE} columns: not a wind file"
            ));
        }
        if format == Format::Csv && first_content && is_header(&fields) {
            continue;
        }
        // Quote the file only once it has shown to be a wind file.
        let quote = !times.is_empty();
        if fields.len() < 2 {
            return fail(format!(
                "expected at least 2 columns (time, wind speed), found {}{}{}",
                fields.len(),
                shown(content, quote),
                separator_hint(content, format)
            ));
        }
        if times.len() == MAX_SAMPLES {
            return fail(format!(
                "more than {MAX_SAMPLES} samples: beyond the longest wind record this FMU plays back"
            ));
        }
        let time = parse_number(fields[0], "time", content, format, quote)
            .map_err(|r| (Some(line_number), r))?;
        let speed = parse_number(fields[1], "wind speed", content, format, quote)
            .map_err(|r| (Some(line_number), r))?;
        // Numbers in messages, short (1e-300 as such, not 300 digits).
        let (ts, vs) = (number(time), number(speed));
        if speed < 0.0 {
            return fail(format!("wind speed {vs} m/s is negative"));
        }
        if speed > MAX_WIND_SPEED {
            return fail(format!(
                "wind speed {vs} m/s is above {MAX_WIND_SPEED} m/s: not a wind speed"
            ));
        }
        if time.abs() > MAX_TIME {
            return fail(format!("time {ts} s is beyond ±{MAX_TIME:e} s"));
        }
        if let Some(&last) = times.last() {
            let last = number(last);
            if time <= times[times.len() - 1] {
                return fail(format!(
                    "time {ts} s is not after the previous sample's {last} s (line {previous_line}); \
                     times must be strictly increasing"
                ));
            }
            if time - times[times.len() - 1] < MIN_TIME_STEP {
                return fail(format!(
                    "time {ts} s follows the previous sample's {last} s (line {previous_line}) by less \
                     than {MIN_TIME_STEP:e} s"
                ));
            }
        }
        times.push(time);
        speeds.push(speed);
        previous_line = line_number;
    }
    match times.len() {
        0 => Err((
            None,
            format!("no data rows found in this {}", format.name()),
        )),
        1 => Err((
            Some(previous_line),
            "only 1 data sample; need at least 2 (time, wind speed) rows".to_string(),
        )),
        _ => Ok((times, speeds)),
    }
}

/// Splits a content line into fields: whitespace for InflowWind; commas or
/// semicolons (if present, each field trimmed) else whitespace for CSV.
/// At most `MAX_FIELDS_PER_LINE + 1` fields are split off (one more tells
/// the line has too many).
fn split_fields(content: &str, format: Format) -> Vec<&str> {
    let most = MAX_FIELDS_PER_LINE + 1;
    if format == Format::Csv && content.contains([',', ';']) {
        content
            .split([',', ';'])
            .map(str::trim)
            .take(most)
            .collect()
    } else {
        content.split_whitespace().take(most).collect()
    }
}

/// What an error shows of a line: a short escaped excerpt once the file has
/// yielded a data row, else only its length.
fn shown(content: &str, quote: bool) -> String {
    if quote {
        format!(" in {}", excerpt(content))
    } else {
        format!(
            " in a line of {} characters (not shown: the file has no data row before it)",
            content.chars().count()
        )
    }
}

/// A CSV header: no field parses as a number.
fn is_header(fields: &[&str]) -> bool {
    fields.iter().all(|f| f.parse::<f64>().is_err())
}

fn separator_hint(content: &str, format: Format) -> &'static str {
    match format {
        Format::InflowWind if content.contains([',', ';']) => {
            " (InflowWind files are whitespace-separated; give CSV files a .csv extension)"
        }
        Format::Csv if content.starts_with('!') => {
            " (this looks like an InflowWind comment; InflowWind files must not have a .csv extension)"
        }
        _ => "",
    }
}

/// Parses one numeric field, refusing text, NaN and infinities; `quote`
/// allows an excerpt of the field in the message.
fn parse_number(
    field: &str,
    what: &str,
    content: &str,
    format: Format,
    quote: bool,
) -> Result<f64, String> {
    if field.is_empty() {
        return Err(format!("{what} field is empty"));
    }
    match field.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        Ok(value) => Err(format!("{what} {} is not a finite number", number(value))),
        Err(_) if quote => Err(format!(
            "{what} {} is not a number{}",
            excerpt(field),
            separator_hint(content, format)
        )),
        Err(_) => Err(format!(
            "{what} field is not a number{}",
            separator_hint(content, format)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Continuation;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A file in the system temp directory, unique per process and test,
    /// removed on drop.
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(name: &str, contents: &[u8]) -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let unique = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = std::env::temp_dir().join(format!(
                "turbulent_wind_test_{}_{unique}_{name}",
                std::process::id()
            ));
            std::fs::write(&path, contents).expect("write temp file");
            TempFile(path)
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    const INFLOW_WIND: &str = "\
! OpenFAST InflowWind uniform wind file, written by the turbulent_wind tests
! Time  Wind    Wind   Vert.   Horiz.  Pwr.Law  Lin.Vert.  Gust   Upflow
!       Speed   Dir    Speed   Shear   Vert.Shr Shear      Speed
! (s)   (m/s)   (deg)  (m/s)   (-)     (-)      (-)        (m/s)  (deg)

  0.0   7.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
  1.0   8.5     5.0    0.1     0.0     0.2      0.0        0.0    0.0
  2.5   6.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
! a comment between rows
  4.0   6.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
";

    fn load(name: &str, contents: &str) -> Result<WindRecord, WindFileError> {
        let file = TempFile::new(name, contents.as_bytes());
        load_wind_file(&file.0)
    }

    #[test]
    fn plays_back_an_inflowwind_file() {
        let record = load("hub.wnd", INFLOW_WIND).unwrap();
        assert_eq!(record.len(), 4);
        assert_eq!(record.continuation(), Continuation::Held);
        assert_eq!(record.node_speeds(), &[7.0, 8.5, 6.0, 6.0]);
        assert_eq!(record.eval(-5.0), (7.0, 0.0));
        assert_eq!(record.eval(1.0).0, 8.5);
        assert_eq!(record.eval(10.0), (6.0, 0.0));
        // Between 1.0 and 2.5 s the speed stays within the two samples.
        for i in 0..=30 {
            let v = record.eval(1.0 + 0.05 * i as f64).0;
            assert!((6.0..=8.5).contains(&v), "{v}");
        }
        // Two columns are enough; 1-based lines count comments and blanks.
        let record = load("two_columns.dat", "! t v\n0 5\n\n10 6\n").unwrap();
        assert_eq!(record.node_speeds(), &[5.0, 6.0]);
    }

    #[test]
    fn plays_back_csv_files() {
        let comma =
            "time,speed\n# a comment\n0.0,7.0\n0.5, 7.25 # trailing comment\n1.0,7.5,extra\n";
        let record = load("wind.csv", comma).unwrap();
        assert_eq!(record.node_speeds(), &[7.0, 7.25, 7.5]);
        assert_eq!(record.node_time(2), Some(1.0));
        let semicolon = "t [s]; v [m/s]\n0;7\n1;8\n";
        assert_eq!(
            load("semi.CSV", semicolon).unwrap().node_speeds(),
            &[7.0, 8.0]
        );
        let whitespace = "0 7\n1\t8\n2 9\n";
        assert_eq!(load("ws.csv", whitespace).unwrap().len(), 3);
        let bom = "\u{feff}time,speed\n0,1\n1,2\n";
        assert_eq!(load("bom.csv", bom).unwrap().len(), 2);
    }

    /// Loads `contents`, expects an error on `line` whose reason contains
    /// every string in `reason_parts`.
    fn expect_error(name: &str, contents: &str, line: Option<usize>, reason_parts: &[&str]) {
        let err = load(name, contents).expect_err("the file should be refused");
        assert_eq!(err.line, line, "{err}");
        for part in reason_parts {
            assert!(err.reason.contains(part), "{err:?} lacks {part:?}");
        }
        let shown = err.to_string();
        let prefix = match line {
            Some(l) => format!("{}:{l}: ", err.path.display()),
            None => format!("{}: ", err.path.display()),
        };
        assert!(shown.starts_with(&prefix), "{shown}");
    }

    #[test]
    fn refuses_a_missing_file_with_the_os_error() {
        let path = std::env::temp_dir().join(format!(
            "turbulent_wind_test_{}_does_not_exist.wnd",
            std::process::id()
        ));
        let err = load_wind_file(&path).unwrap_err();
        assert_eq!(err.line, None);
        assert!(err.reason.starts_with("cannot read file: "), "{err}");
        let os_text = std::io::Error::from(std::io::ErrorKind::NotFound).to_string();
        assert!(
            err.reason.contains("No such file") || err.reason.contains(&os_text),
            "{err}"
        );
    }

    #[test]
    fn refuses_files_without_enough_data() {
        expect_error(
            "empty.wnd",
            "! only comments\n\n",
            None,
            &["no data rows", "InflowWind"],
        );
        expect_error("empty.csv", "time,speed\n", None, &["no data rows", "CSV"]);
        expect_error(
            "one.wnd",
            "! c\n0.0 7.0\n",
            Some(2),
            &["only 1 data sample"],
        );
        expect_error(
            "one_col.wnd",
            "0.0 7.0\n1.0\n",
            Some(2),
            &["at least 2 columns", "found 1"],
        );
    }

    #[test]
    fn refuses_bad_numbers_with_their_line() {
        expect_error(
            "text.wnd",
            "! c\n0 7\n1 fast\n",
            Some(3),
            &["wind speed \"fast\"", "not a number"],
        );
        expect_error(
            "time_text.wnd",
            "0 7\nx 8\n",
            Some(2),
            &["time \"x\"", "not a number"],
        );
        expect_error(
            "nan.wnd",
            "0 7\n1 NaN\n",
            Some(2),
            &["wind speed NaN", "not a finite"],
        );
        expect_error(
            "inf.csv",
            "t,v\n0,7\ninf,8\n",
            Some(3),
            &["time inf", "not a finite"],
        );
        expect_error(
            "empty_field.csv",
            "0,7\n1,\n",
            Some(2),
            &["wind speed field is empty"],
        );
        expect_error(
            "negative.csv",
            "t,v\n0,7\n1,-0.5\n",
            Some(3),
            &["-0.5 m/s is negative"],
        );
        // Values no wind record has, which would overflow the playback's slopes.
        expect_error(
            "huge_speed.csv",
            "0,7\n1,1.7e308\n",
            Some(2),
            &["not a wind speed"],
        );
        expect_error(
            "tiny_step.csv",
            "0,7\n1e-300,7\n",
            Some(2),
            &["by less than 1e-6 s"],
        );
        // A second header-like line in a CSV is an error, not a header; it
        // comes before any data row, so its text is not quoted.
        expect_error(
            "two_headers.csv",
            "t,v\nunit,unit\n0,1\n",
            Some(2),
            &["time field is not a number"],
        );
    }

    #[test]
    fn refuses_times_that_do_not_increase() {
        expect_error(
            "equal.wnd",
            "! c\n0 7\n1 8\n\n1 9\n",
            Some(5),
            &[
                "time 1 s is not after the previous sample's 1 s (line 3)",
                "strictly increasing",
            ],
        );
        expect_error(
            "back.csv",
            "0,7\n2,8\n1,9\n",
            Some(3),
            &["time 1 s", "(line 2)"],
        );
    }

    #[test]
    fn wrong_format_for_the_extension_is_explained() {
        expect_error(
            "commas.wnd",
            "0.0,7.0\n1.0,8.0\n",
            Some(1),
            &["at least 2 columns", ".csv extension"],
        );
        expect_error(
            "inflow.csv",
            INFLOW_WIND,
            Some(2),
            &["not a number", "InflowWind comment"],
        );
    }

    #[test]
    fn refuses_non_utf8_text_with_its_line() {
        let file = TempFile::new("latin1.wnd", b"0 7\n1 8\n! caf\xe9\n");
        let err = load_wind_file(&file.0).unwrap_err();
        assert_eq!(err.line, Some(3), "{err}");
        assert!(err.reason.contains("UTF-8"));
    }

    /// Runs `f` on another thread and fails (instead of hanging) after 10 s.
    fn within_10_s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(std::time::Duration::from_secs(10))
            .expect("loading the wind file hung for 10 s")
    }

    fn refused(path: &Path) -> WindFileError {
        let p = path.to_path_buf();
        within_10_s(move || load_wind_file(&p)).expect_err("the file should be refused")
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_at_once() {
        let file = TempFile::new("fifo.csv", b"");
        std::fs::remove_file(&file.0).unwrap();
        let st = std::process::Command::new("mkfifo")
            .arg(&file.0)
            .status()
            .unwrap();
        assert!(st.success());
        let err = refused(&file.0);
        assert!(
            err.reason.contains("FIFO (named pipe), not a regular file"),
            "{err}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn dev_zero_and_dev_urandom_are_refused_unread() {
        for dev in ["/dev/zero", "/dev/urandom"] {
            let err = refused(Path::new(dev));
            assert!(
                err.reason.contains("character device, not a regular file"),
                "{err}"
            );
        }
    }

    #[test]
    fn a_folder_is_refused() {
        let err = refused(&std::env::temp_dir());
        assert!(err.reason.contains("a folder, not a regular file"), "{err}");
    }

    #[test]
    fn a_file_above_the_size_limit_is_refused_unread() {
        // 1.5 GiB, sparse: no disk space, no reading.
        let file = TempFile::new("big.wnd", b"");
        std::fs::File::options()
            .write(true)
            .open(&file.0)
            .unwrap()
            .set_len(3 << 29)
            .unwrap();
        let err = refused(&file.0);
        assert!(err.reason.contains("1.5 GiB), above the limit of"), "{err}");
    }

    #[test]
    fn a_256_mb_line_of_nul_bytes_gives_a_short_message() {
        // The line of the audit, as a sparse file (a hole reads as NUL bytes).
        let file = TempFile::new("nul.csv", b"0,7\n");
        let f = std::fs::File::options().write(true).open(&file.0).unwrap();
        f.set_len(256 << 20).unwrap();
        drop(f);
        let err = refused(&file.0);
        assert!(
            err.to_string().len() < 300,
            "{} bytes",
            err.to_string().len()
        );
        // Under the size limit, the line limit and the NUL check refuse it.
        let file = TempFile::new("nul2.csv", &[&b"0,7\n"[..], &vec![0; 8 << 20]].concat());
        let err = refused(&file.0);
        assert_eq!(err.line, Some(2), "{err}");
        assert!(
            err.reason
                .contains("above the limit of 65536 bytes per line"),
            "{err}"
        );
        assert!(err.to_string().len() < 300, "{err}");
        let file = TempFile::new("nul3.csv", &[&b"0,7\n1,8\n"[..], &[0; 1000]].concat());
        let err = refused(&file.0);
        assert_eq!(err.line, Some(3), "{err}");
        assert!(err.reason.contains("NUL byte"), "{err}");
    }

    #[test]
    fn a_file_that_is_no_wind_file_is_not_quoted() {
        let passwd = "root:x:0:0:root:/root:/bin/bash\n\
                      daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n\
                      secret:x:1000:1000:Secret User,,,:/home/secret:/bin/sh\n";
        for name in ["passwd", "passwd.csv"] {
            let err = load(name, passwd).unwrap_err();
            let shown = err.to_string();
            for line in passwd.lines() {
                for part in line.split(':').filter(|p| p.len() >= 4) {
                    assert!(!shown.contains(part), "{name}: {shown:?} quotes {part:?}");
                }
            }
        }
        // The system's own file, where there is one.
        let etc = Path::new("/etc/passwd");
        if let Ok(text) = std::fs::read_to_string(etc) {
            let shown = load_wind_file(etc).unwrap_err().to_string();
            for line in text.lines() {
                let name = line.split(':').next().unwrap_or("");
                assert!(
                    name.len() < 4 || !shown.contains(name),
                    "{shown:?} quotes /etc/passwd"
                );
                assert!(line.is_empty() || !shown.contains(line), "{shown:?}");
            }
        }
    }

    #[test]
    fn quotes_after_the_first_data_row_are_short_and_escaped() {
        let long = format!("0 7\n1 {}\x1b[2J\n", "9".repeat(30) + &"x".repeat(10_000));
        let err = load("long.wnd", &long).unwrap_err();
        assert_eq!(err.line, Some(2));
        assert!(err.reason.len() < 200, "{err}");
        assert!(!err.reason.contains('\x1b'), "{err:?}");
        assert!(err.reason.contains("\"..."), "{err}");
        let err = load("fields.wnd", &format!("0 7\n{}\n", "1 ".repeat(5000))).unwrap_err();
        assert!(err.reason.contains("more than 4096 columns"), "{err}");
    }

    #[test]
    fn a_path_with_control_characters_is_shown_escaped() {
        let err = load_wind_file(Path::new("/nonexistent/\x1b[2Jwind\n.csv")).unwrap_err();
        let shown = err.to_string();
        assert!(
            !shown.contains('\x1b') && !shown.contains('\n'),
            "{shown:?}"
        );
        assert!(
            shown.starts_with("/nonexistent/\\u{1b}[2Jwind\\n.csv: "),
            "{shown}"
        );
    }
}
