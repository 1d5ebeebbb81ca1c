//! The master's loading path on fuzzed input: the first byte picks the mode.
//! 0: `cosim::ModelDescription::from_bytes` (the one reader of modelDescription.xml);
//! 1: `cosim::import::Archive::open` and `check_loadable` on the input written as an .fmu;
//! 2: the input as modelDescription.xml inside an otherwise valid archive;
//! 3: `cosim::Plan::from_str` on the input as a description file (in an empty folder).
//! Never panics; errors are short (an excerpt at most) and contain no raw control
//! characters; a parsed description has unique variable names.
#![no_main]

use std::io::Write;

use libfuzzer_sys::fuzz_target;

fn temp_dir() -> &'static std::path::Path {
    static DIR: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().expect("a temporary folder"))
        .path()
}

fn check_error(e: &str, input_len: usize) {
    assert!(
        !e.chars().any(|c| c.is_control() && c != '\n'),
        "raw control characters: {e:?}"
    );
    assert!(
        e.len() < 2_000 + input_len.min(200),
        "a long error: {} bytes",
        e.len()
    );
}

fn archive_with_model_description(xml: &[u8]) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(xml).unwrap();
    zip.start_file("binaries/linux64/M.so", opts).unwrap();
    zip.finish().unwrap().into_inner()
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, input)) = data.split_first() else {
        return;
    };
    match mode % 4 {
        0 => match cosim::ModelDescription::from_bytes(input) {
            Ok(md) => {
                let mut names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
                names.sort_unstable();
                assert!(
                    names.windows(2).all(|w| w[0] != w[1]),
                    "duplicate names accepted"
                );
                for v in &md.variables {
                    assert!(md.variable(&v.name).is_some());
                }
            }
            Err(e) => check_error(&e, input.len()),
        },
        1 | 2 => {
            let bytes = if mode % 4 == 1 {
                input.to_vec()
            } else {
                archive_with_model_description(input)
            };
            let path = temp_dir().join(format!("fuzz-{}.fmu", std::process::id()));
            std::fs::write(&path, bytes).unwrap();
            match cosim::import::Archive::open(&path) {
                Ok(mut archive) => {
                    if let Err(e) = archive.check_loadable() {
                        check_error(&e, input.len());
                    }
                }
                Err(e) => check_error(&e, input.len()),
            }
        }
        _ => {
            let Ok(text) = std::str::from_utf8(input) else {
                return;
            };
            // Paths in it resolve inside an empty folder; absolute ones are skipped so that
            // the fuzzer cannot open devices or FIFOs of the machine.
            if text.contains("/dev") || text.contains("/proc") || text.contains("/sys") {
                return;
            }
            if let Err(problems) = cosim::Plan::from_str(text, &temp_dir().join("fuzz.toml")) {
                for p in problems {
                    check_error(&p.to_string(), input.len());
                }
            }
        }
    }
});
