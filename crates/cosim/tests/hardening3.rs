//! Hardening, round three (issue 23), the master's side: description files are read
//! safely whatever the path names (a FIFO, a device, a huge file, bytes that are not
//! UTF-8), and a run's CSV always ends with a whole row.
#![cfg(unix)]

use std::{path::Path, sync::mpsc, time::Duration};

use cosim::{description::MAX_DESCRIPTION_BYTES, Plan, Recorder};

/// `Plan::from_file(path)`'s single problem message, in a thread: a read that blocks
/// fails the test (after 20 s) instead of hanging it.
fn read_problem(path: &Path) -> String {
    let (tx, rx) = mpsc::channel();
    let owned = path.to_owned();
    std::thread::spawn(move || {
        let _ = tx.send(Plan::from_file(&owned).map(|_| ()));
    });
    let problems = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("reading the description blocked")
        .expect_err("the description was accepted");
    assert_eq!(problems.len(), 1, "{problems:?}");
    problems[0].message.clone()
}

#[test]
fn a_fifo_as_description_is_refused_without_waiting_for_a_writer() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("d.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid C string.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    assert_eq!(
        read_problem(&fifo),
        "the description file is not a regular file"
    );
}

#[test]
fn a_device_or_a_folder_as_description_is_refused_without_reading_it() {
    assert_eq!(
        read_problem(Path::new("/dev/zero")),
        "the description file is not a regular file"
    );
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        read_problem(dir.path()),
        "the description file is not a regular file"
    );
}

#[test]
fn a_description_over_the_size_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(MAX_DESCRIPTION_BYTES + 1).unwrap();
    assert_eq!(
        read_problem(&big),
        format!(
            "the description file has {} bytes, more than the limit of {MAX_DESCRIPTION_BYTES}",
            MAX_DESCRIPTION_BYTES + 1
        )
    );
}

#[test]
fn a_description_that_is_not_utf8_is_named_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("latin1.toml");
    std::fs::write(&path, b"[experiment]\nstop = 1.0\n# caf\xe9\nstep = 0.1\n").unwrap();
    assert_eq!(
        read_problem(&path),
        "line 3: the description file is not UTF-8 (byte 0xe9 at offset 29)"
    );
}

#[test]
fn the_csv_on_disk_ends_with_a_whole_row_while_the_run_goes_on() {
    // Rows are flushed whole: the temporary file never ends mid-row, whatever the
    // buffer size, and holds every row once more than FLUSH_BYTES were recorded.
    let dir = tempfile::tempdir().unwrap();
    let mut csv = cosim::CsvRecorder::create(&dir.path().join("out.csv")).unwrap();
    let columns: Vec<String> = ["time", "a", "b"].iter().map(|s| s.to_string()).collect();
    csv.begin(&columns, 100_000).unwrap();
    let mut checked = 0;
    for i in 0..20_000u32 {
        let t = f64::from(i) * 0.1;
        csv.row(&[t, t.sin() / 3.0, -1.0 / (t + 0.7)]).unwrap();
        if i % 997 == 0 {
            let text = std::fs::read_to_string(csv.temp_path()).unwrap();
            assert!(text.ends_with('\n'), "row {i}: the file ends mid-row");
            for line in text.lines().skip(1) {
                assert_eq!(line.split(',').count(), 3, "{line}");
            }
            checked += 1;
        }
    }
    let text = std::fs::read_to_string(csv.temp_path()).unwrap();
    assert!(
        text.lines().count() > 1000,
        "nothing flushed after 20,000 rows"
    );
    let done = csv.commit().unwrap();
    assert_eq!(
        std::fs::read_to_string(done).unwrap().lines().count(),
        20_001
    );
    assert!(checked > 10);
}
