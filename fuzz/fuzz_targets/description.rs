//! `cosim::Plan::from_str` on fuzzed description text with real FMUs next to it: two
//! archives holding the project's own OmibUpfc and Gain model descriptions (with an empty
//! binary: validation reads, never loads), so the fuzzer reaches the variable, connection,
//! parameter, record, step-count and output checks. The input is appended to `[[fmu]]`
//! entries "grid" (OmibUpfc.fmu) and "g" (Gain.fmu); its first 8 bytes, if any, are also a
//! stop override for `Plan::with_overrides`.
//! Never panics; problems hold no raw control characters; an accepted plan respects the
//! documented limits (step count, table memory) and its output is neither the description
//! nor an FMU.
#![no_main]

use std::{
    io::Write,
    path::{Path, PathBuf},
};

use libfuzzer_sys::fuzz_target;

const OMIB_XML: &str = include_str!("../../modelDescription/OmibUpfc.xml");
const GAIN_XML: &str = include_str!("../../modelDescription/Gain.xml");

struct Setup {
    _dir: tempfile::TempDir,
    description: PathBuf,
    fmus: Vec<PathBuf>,
}

fn archive(path: &Path, xml: &str, id: &str) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.start_file(format!("binaries/linux64/{id}.so"), opts)
        .unwrap();
    zip.finish().unwrap();
}

fn setup() -> &'static Setup {
    static SETUP: std::sync::OnceLock<Setup> = std::sync::OnceLock::new();
    SETUP.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let omib = dir.path().join("OmibUpfc.fmu");
        let gain = dir.path().join("Gain.fmu");
        archive(&omib, OMIB_XML, "OmibUpfc");
        archive(&gain, GAIN_XML, "Gain");
        Setup {
            description: dir.path().join("fuzz.toml"),
            fmus: vec![omib, gain],
            _dir: dir,
        }
    })
}

const PREFIX: &str = "[[fmu]]\nname = \"grid\"\npath = \"OmibUpfc.fmu\"\n\n\
                      [[fmu]]\nname = \"g\"\npath = \"Gain.fmu\"\n\n";

fn check_problems(problems: &[cosim::Problem]) {
    for p in problems {
        let s = p.to_string();
        assert!(
            !s.chars().any(|c| c.is_control() && c != '\n'),
            "raw control characters: {s:?}"
        );
    }
}

fn check_plan(plan: &cosim::Plan, s: &Setup) {
    let e = &plan.experiment;
    let n = e.n_steps();
    assert!(n <= cosim::description::MAX_STEPS, "{n} steps accepted");
    let bytes = (n + 1) * (1 + plan.record.len() as u64) * 8;
    assert!(
        bytes <= cosim::description::MAX_TABLE_BYTES,
        "{bytes} bytes accepted"
    );
    if let Some(out) = &e.output {
        let out = std::fs::canonicalize(out).unwrap_or_else(|_| out.clone());
        assert!(!out.is_dir(), "a folder accepted as output");
        for f in s.fmus.iter().chain([&s.description]) {
            assert_ne!(
                std::fs::canonicalize(f).ok().as_ref(),
                Some(&out),
                "output over an input"
            );
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // No device, FIFO or file of the machine is opened: paths stay in the temp folder.
    if text.contains("/dev")
        || text.contains("/proc")
        || text.contains("/sys")
        || text.contains("..")
    {
        return;
    }
    let s = setup();
    let full = format!("{PREFIX}{text}");
    std::fs::write(&s.description, &full).unwrap();
    match cosim::Plan::from_str(&full, &s.description) {
        Ok(plan) => {
            check_plan(&plan, s);
            if let Some(bytes) = data.get(..8) {
                let stop = f64::from_le_bytes(bytes.try_into().unwrap());
                match plan.with_overrides(&[], Some(stop)) {
                    Ok(p) => check_plan(&p, s),
                    Err(problems) => check_problems(&problems),
                }
            }
        }
        Err(problems) => check_problems(&problems),
    }
});
