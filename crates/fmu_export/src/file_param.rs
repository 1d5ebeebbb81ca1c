//! File-valued parameters (a wind file, a C_P table): where they resolve and
//! how they are read.
//!
//! * [`resolve_resource_file`]: an absolute path as given, a relative one
//!   against the FMU's unpacked `resources/` folder.
//! * [`read_text_file`]: the only way an FMU reads such a file. It opens
//!   regular files only (a FIFO, a device such as `/dev/zero`, a socket or a
//!   folder is refused before and after opening, and the open itself cannot
//!   block on a FIFO), refuses files above [`MAX_FILE_BYTES`], reads through
//!   a limit so that a file growing while it is read cannot exceed it, takes
//!   its buffer with `try_reserve` so that a failed allocation is an error
//!   and not an abort of the host, and refuses NUL bytes, lines longer than
//!   [`MAX_LINE_BYTES`] and text that is not UTF-8.
//! * [`excerpt`]: what an error message may quote of a file: at most
//!   [`EXCERPT_CHARS`] characters, everything but printable ASCII escaped.

use crate::memory::alloc_error;
use std::fs::{File, FileType, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest file a file parameter may name: 64 MiB.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// Longest line of a text table: 64 KiB.
pub const MAX_LINE_BYTES: usize = 64 << 10;
/// Most fields (columns) a parser accepts on one line.
pub const MAX_FIELDS_PER_LINE: usize = 4096;
/// Most characters of file content an error message quotes.
pub const EXCERPT_CHARS: usize = 40;

/// Resolves a file-valued parameter: an absolute path as given, a relative one
/// against the FMU's unpacked `resources/` folder (the master's fmuResourceLocation).
pub fn resolve_resource_file(
    parameter: &str,
    value: &str,
    resource_dir: Option<&Path>,
) -> Result<PathBuf, String> {
    let path = Path::new(value);
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    match resource_dir {
        Some(dir) => Ok(dir.join(path)),
        None => Err(format!(
            "parameter {parameter} {} is a relative path, but the master gave no usable \
             resource location to resolve it against; give an absolute path",
            excerpt(value)
        )),
    }
}

/// Limits of [`read_text_file`]; the defaults are the documented constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TextLimits {
    pub max_bytes: u64,
    pub max_line_bytes: usize,
}

impl Default for TextLimits {
    fn default() -> Self {
        Self {
            max_bytes: MAX_FILE_BYTES,
            max_line_bytes: MAX_LINE_BYTES,
        }
    }
}

/// Why [`read_text_file`] refused a file. `reason` does not name the path
/// (the caller does) and never quotes the file's content.
#[derive(Debug)]
pub struct FileError {
    /// 1-based line, when the problem is on one line.
    pub line: Option<usize>,
    pub reason: String,
    /// The OS error, when the file could not be opened or read.
    pub io: Option<std::io::Error>,
}

impl FileError {
    fn new(reason: String) -> Self {
        Self {
            line: None,
            reason,
            io: None,
        }
    }
    fn at(line: usize, reason: String) -> Self {
        Self {
            line: Some(line),
            reason,
            io: None,
        }
    }
    fn io(what: &str, e: std::io::Error) -> Self {
        Self {
            line: None,
            reason: format!("{what}: {e}"),
            io: Some(e),
        }
    }
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.reason),
            None => f.write_str(&self.reason),
        }
    }
}

impl std::error::Error for FileError {}

/// What a non-regular file is, in words.
fn kind(t: &FileType) -> &'static str {
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Bytes in words: `1610612736 bytes (1.5 GiB)`.
fn size_text(n: u64) -> String {
    const MIB: f64 = (1u64 << 20) as f64;
    if n >= 1 << 30 {
        format!("{n} bytes ({:.1} GiB)", n as f64 / (MIB * 1024.0))
    } else if n >= 1 << 20 {
        format!("{n} bytes ({:.1} MiB)", n as f64 / MIB)
    } else {
        format!("{n} bytes")
    }
}

/// Refuses anything but a regular file within the size limit.
fn check_metadata(m: &Metadata, limits: &TextLimits, when: &str) -> Result<(), FileError> {
    if !m.is_file() {
        return Err(FileError::new(format!(
            "{when} {}, not a regular file; a file parameter must name a regular file",
            kind(&m.file_type())
        )));
    }
    if m.len() > limits.max_bytes {
        return Err(FileError::new(format!(
            "{when} {}, above the limit of {} for a file parameter",
            size_text(m.len()),
            size_text(limits.max_bytes)
        )));
    }
    Ok(())
}

/// Opens for reading without blocking: on unix with `O_NONBLOCK`, so that a
/// FIFO swapped in after the check cannot hang the open (for a regular file
/// the flag changes nothing), and `O_NOCTTY`, so a terminal never becomes the
/// host's controlling terminal.
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    let mut o = std::fs::OpenOptions::new();
    o.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    o.open(path)
}

/// Reads a text file named by a file parameter, within the default
/// [`TextLimits`]. See the module documentation for what is refused.
pub fn read_text_file(path: &Path) -> Result<String, FileError> {
    read_text_file_with(path, &TextLimits::default())
}

/// [`read_text_file`] with explicit limits.
pub fn read_text_file_with(path: &Path, limits: &TextLimits) -> Result<String, FileError> {
    let before = std::fs::metadata(path).map_err(|e| FileError::io("cannot read file", e))?;
    check_metadata(&before, limits, "it is")?;
    let file = open_nonblocking(path).map_err(|e| FileError::io("cannot open file", e))?;
    // The path may have been replaced between the check and the open: check
    // what was opened.
    let opened = file
        .metadata()
        .map_err(|e| FileError::io("cannot read file", e))?;
    check_metadata(&opened, limits, "the opened file is")?;
    let expected = opened.len() as usize;
    let mut buf: Vec<u8> = Vec::new();
    buf.try_reserve_exact(expected)
        .map_err(|_| FileError::new(alloc_error("the file's contents", expected)))?;
    let mut reader = file.take(limits.max_bytes + 1);
    let mut chunk = [0u8; 16 << 10];
    loop {
        let n = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(FileError::io("cannot read file", e)),
        };
        if buf.len() + n > buf.capacity() {
            let want = buf.len() + n;
            buf.try_reserve(n)
                .map_err(|_| FileError::new(alloc_error("the file's contents", want)))?;
        }
        buf.extend_from_slice(&chunk[..n]);
    }
    if buf.len() as u64 > limits.max_bytes {
        return Err(FileError::new(format!(
            "the file grew while it was read, beyond the limit of {} for a file parameter",
            size_text(limits.max_bytes)
        )));
    }
    check_text(&buf, limits.max_line_bytes)?;
    String::from_utf8(buf).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        FileError::at(line, "not valid UTF-8 text".into())
    })
}

/// Refuses NUL bytes and overlong lines (counted in bytes, without the line end).
fn check_text(bytes: &[u8], max_line: usize) -> Result<(), FileError> {
    for (k, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line.len() > max_line {
            return Err(FileError::at(
                k + 1,
                format!(
                    "the line is {} long, above the limit of {max_line} bytes per line: \
                     not a text table",
                    size_text(line.len() as u64)
                ),
            ));
        }
        if line.contains(&0) {
            return Err(FileError::at(
                k + 1,
                "the line contains a NUL byte: not a text file".into(),
            ));
        }
    }
    Ok(())
}

/// A number for an error message, short: as `{}` prints it between 1e-4
/// and 1e16 in magnitude (and 0), else in exponent form (`1e-300`, not 300
/// digits).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Longest path an error message shows, in characters.
pub const SHOWN_PATH_CHARS: usize = 256;

/// A path for an error message: control characters (a terminal escape in a
/// file name or a forged parameter) escaped, at most [`SHOWN_PATH_CHARS`]
/// characters, `...` when cut.
pub fn shown_path(path: &Path) -> String {
    let text = path.to_string_lossy();
    let mut out = String::with_capacity(text.len().min(SHOWN_PATH_CHARS + 8));
    for (i, c) in text.chars().enumerate() {
        if i == SHOWN_PATH_CHARS {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A short, quoted, escaped excerpt of file content for an error message: at
/// most [`EXCERPT_CHARS`] characters, followed by `...` when cut; anything
/// but printable ASCII (control characters, terminal escapes, non-ASCII
/// text) is written as an escape such as `\0`, `\n` or `\u{1b}`.
pub fn excerpt(s: &str) -> String {
    let mut out = String::with_capacity(EXCERPT_CHARS + 8);
    out.push('"');
    for (i, c) in s.chars().enumerate() {
        if i == EXCERPT_CHARS {
            out.push_str("\"...");
            return out;
        }
        if c == ' ' || (c.is_ascii_graphic() && c != '"' && c != '\\') {
            out.push(c);
        } else {
            out.extend(c.escape_default());
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    struct Dir(PathBuf);
    impl Dir {
        fn new() -> Self {
            static N: AtomicUsize = AtomicUsize::new(0);
            let p = std::env::temp_dir().join(format!(
                "fmu_export_file_param_{}_{}",
                std::process::id(),
                N.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&p).unwrap();
            Dir(p)
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Runs `f` on another thread and fails (instead of hanging) after 10 s.
    fn within_10_s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(Duration::from_secs(10))
            .expect("the call hung for 10 s")
    }

    fn refused(path: &Path) -> FileError {
        let p = path.to_path_buf();
        within_10_s(move || read_text_file(&p)).expect_err("the file should be refused")
    }

    #[test]
    fn reads_a_small_text_file() {
        let d = Dir::new();
        let p = d.0.join("t.csv");
        std::fs::write(&p, "0,1\r\n1,2\n").unwrap();
        assert_eq!(read_text_file(&p).unwrap(), "0,1\r\n1,2\n");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let d = Dir::new();
        let p = d.0.join("fifo.csv");
        let st = std::process::Command::new("mkfifo")
            .arg(&p)
            .status()
            .unwrap();
        assert!(st.success());
        let e = refused(&p);
        assert!(
            e.reason.contains("FIFO") && e.reason.contains("not a regular file"),
            "{e}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn the_open_itself_cannot_block_on_a_fifo() {
        let d = Dir::new();
        let p = d.0.join("fifo");
        let st = std::process::Command::new("mkfifo")
            .arg(&p)
            .status()
            .unwrap();
        assert!(st.success());
        // Past the first check (a swap after it): the open returns at once,
        // and the check of the opened handle refuses it.
        let f = within_10_s(move || open_nonblocking(&p).map(|f| f.metadata().unwrap()));
        let m = f.expect("a non-blocking open of a FIFO succeeds");
        let e = check_metadata(&m, &TextLimits::default(), "the opened file is").unwrap_err();
        assert!(e.reason.starts_with("the opened file is a FIFO"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused() {
        for dev in ["/dev/zero", "/dev/urandom", "/dev/null"] {
            let e = refused(Path::new(dev));
            assert!(
                e.reason.contains("a character device, not a regular file"),
                "{dev}: {e}"
            );
        }
    }

    #[test]
    fn a_folder_is_refused() {
        let d = Dir::new();
        let e = refused(&d.0);
        assert!(e.reason.contains("a folder, not a regular file"), "{e}");
    }

    #[test]
    fn a_file_above_the_limit_is_refused_unread() {
        let d = Dir::new();
        let p = d.0.join("big.csv");
        // Sparse: 1.5 GiB of size, no blocks.
        let f = File::create(&p).unwrap();
        f.set_len(3 << 29).unwrap();
        drop(f);
        let e = refused(&p);
        assert!(
            e.reason.contains(
                "1610612736 bytes (1.5 GiB), above the limit of 67108864 bytes (64.0 MiB)"
            ),
            "{e}"
        );
    }

    #[test]
    fn the_size_limit_is_checked_before_reading() {
        let d = Dir::new();
        let p = d.0.join("small.csv");
        std::fs::write(&p, "0 1\n".repeat(100)).unwrap();
        let limits = |max_bytes| TextLimits {
            max_bytes,
            max_line_bytes: 100,
        };
        assert!(read_text_file_with(&p, &limits(400)).is_ok());
        let e = read_text_file_with(&p, &limits(399)).unwrap_err();
        assert!(
            e.reason
                .starts_with("it is 400 bytes, above the limit of 399 bytes"),
            "{e}"
        );
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn content_beyond_the_size_the_file_claims_is_read_through_the_limit() {
        // A file whose size says 0 and whose content is longer (as a file that
        // grows while it is read): the read stops one byte past the limit.
        let p = Path::new("/proc/self/status");
        assert_eq!(std::fs::metadata(p).unwrap().len(), 0);
        let limits = TextLimits {
            max_bytes: 64,
            max_line_bytes: 1000,
        };
        let e = read_text_file_with(p, &limits).unwrap_err();
        assert!(
            e.reason
                .contains("grew while it was read, beyond the limit of 64 bytes"),
            "{e}"
        );
        assert!(read_text_file(p).unwrap().contains("Name:"));
    }

    #[test]
    fn a_long_line_and_nul_bytes_are_refused_without_their_content() {
        let d = Dir::new();
        let p = d.0.join("nul.csv");
        std::fs::write(&p, [&b"0 1\n"[..], &vec![0u8; 1 << 20], b"\n"].concat()).unwrap();
        let e = refused(&p);
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.reason.contains("1048576 bytes (1.0 MiB) long"), "{e}");
        assert!(e.to_string().len() < 200, "{e}");
        std::fs::write(&p, b"0 1\n1\x002\n").unwrap();
        let e = refused(&p);
        assert_eq!(e.line, Some(2));
        assert!(e.reason.contains("NUL byte"), "{e}");
    }

    #[test]
    fn non_utf8_text_is_refused_with_its_line() {
        let d = Dir::new();
        let p = d.0.join("latin1.csv");
        std::fs::write(&p, b"0 1\n\n caf\xe9\n").unwrap();
        let e = refused(&p);
        assert_eq!(e.line, Some(3));
        assert!(e.reason.contains("UTF-8"));
    }

    #[test]
    fn a_missing_file_gives_the_os_error() {
        let e = refused(Path::new("/nonexistent/wind.csv"));
        assert!(e.reason.starts_with("cannot read file: "), "{e}");
        assert!(e.io.is_some());
    }

    #[test]
    fn excerpts_are_short_and_escaped() {
        assert_eq!(excerpt("fast"), "\"fast\"");
        assert_eq!(excerpt("a\0b\x1b[2J\"\\"), r#""a\u{0}b\u{1b}[2J\"\\""#);
        assert_eq!(excerpt("caf\u{e9}\t"), r#""caf\u{e9}\t""#);
        let long = "x".repeat(1000);
        let e = excerpt(&long);
        assert_eq!(e, format!("\"{}\"...", "x".repeat(EXCERPT_CHARS)));
        let nul = "\0".repeat(1 << 20);
        assert!(excerpt(&nul).len() < 10 * EXCERPT_CHARS);
    }

    #[test]
    fn numbers_are_shown_short() {
        assert_eq!(number(1.0), "1");
        assert_eq!(number(-0.5), "-0.5");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(-1.7e308), "-1.7e308");
        assert_eq!(number(123456.25), "123456.25");
    }

    #[test]
    fn paths_are_shown_escaped_and_bounded() {
        assert_eq!(
            shown_path(Path::new("/data/wind \u{e9}.csv")),
            "/data/wind \u{e9}.csv"
        );
        assert_eq!(shown_path(Path::new("/a\x1b[2J\n")), "/a\\u{1b}[2J\\n");
        let long = "/".to_owned() + &"x".repeat(100_000);
        assert_eq!(shown_path(Path::new(&long)).len(), SHOWN_PATH_CHARS + 3);
    }

    #[test]
    fn relative_paths_resolve_against_the_resources_folder() {
        let r = Path::new("/fmu/resources");
        assert_eq!(
            resolve_resource_file("wind_file", "w.csv", Some(r)).unwrap(),
            r.join("w.csv")
        );
        assert_eq!(
            resolve_resource_file("wind_file", "/data/w.csv", Some(r)).unwrap(),
            Path::new("/data/w.csv")
        );
        let e = resolve_resource_file("wind_file", "w.csv", None).unwrap_err();
        assert!(
            e.contains("parameter wind_file \"w.csv\" is a relative path"),
            "{e}"
        );
    }
}
