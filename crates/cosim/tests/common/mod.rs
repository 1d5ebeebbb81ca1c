//! Locate (or build) the OmibUpfc FMU for the tests.
#![allow(dead_code)]

use std::{
    io::Write,
    path::{Path, PathBuf},
    process::Command,
    sync::OnceLock,
};

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap()
        .to_owned()
}

/// `target/fmu/OmibUpfc.fmu` if the bundler made it, else one built here: the cdylib is
/// built with cargo into a separate target directory (no lock against the running `cargo
/// test`) and zipped with `modelDescription/OmibUpfc.xml`. `COSIM_TEST_BUILD_FMU=1` forces
/// the build even when the bundle exists.
pub fn omib_fmu() -> PathBuf {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let root = workspace_root();
        let bundled = root.join("target/fmu/OmibUpfc.fmu");
        if bundled.exists() && std::env::var_os("COSIM_TEST_BUILD_FMU").is_none() {
            return bundled;
        }
        let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        let target_dir = tmp.join("fmu-build");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .current_dir(&root)
            .args(["build", "--release", "--offline", "-p", "omib_upfc"])
            .env("CARGO_TARGET_DIR", &target_dir)
            .status()
            .expect("running cargo build -p omib_upfc");
        assert!(status.success(), "cargo build -p omib_upfc failed");
        let so = target_dir.join("release/libomib_upfc.so");
        let xml = root.join("modelDescription/OmibUpfc.xml");
        // Unique name per process, then rename: test binaries may run concurrently.
        let out = tmp.join("OmibUpfc.fmu");
        let part = tmp.join(format!("OmibUpfc.fmu.{}", std::process::id()));
        {
            let file = std::fs::File::create(&part).unwrap();
            let mut zip = zip::ZipWriter::new(file);
            let opts = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated);
            zip.start_file("modelDescription.xml", opts).unwrap();
            zip.write_all(&std::fs::read(&xml).unwrap()).unwrap();
            zip.start_file("binaries/linux64/OmibUpfc.so", opts)
                .unwrap();
            zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
            zip.finish().unwrap();
        }
        std::fs::rename(&part, &out).unwrap();
        out
    })
    .clone()
}

/// Write a description file into `dir` and return its path.
pub fn write_description(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// TOML string literal of a path.
pub fn lit(p: &Path) -> String {
    format!("{:?}", p.display().to_string())
}

/// `target/fmu/<model>.fmu` if it has been bundled (`cargo xtask bundle`), else `None`
/// with a message (OmibUpfc is built if needed).
pub fn bundled_fmu(model: &str) -> Option<PathBuf> {
    if model == "OmibUpfc" {
        return Some(omib_fmu());
    }
    let p = workspace_root().join(format!("target/fmu/{model}.fmu"));
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "skipped {model}: {} is missing (run `cargo xtask bundle`)",
            p.display()
        );
        None
    }
}

/// Every entry of an archive: (name, bytes).
pub fn read_entries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut e = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).unwrap();
            (e.name().to_owned(), bytes)
        })
        .collect()
}

/// Write an archive of `entries` (deflated).
pub fn write_fmu(path: &Path, entries: &[(String, Vec<u8>)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// A copy of `fmu` at `path` with its modelDescription.xml replaced by `xml`.
pub fn with_model_description(fmu: &Path, path: &Path, xml: &[u8]) -> PathBuf {
    let entries: Vec<(String, Vec<u8>)> = read_entries(fmu)
        .into_iter()
        .map(|(n, b)| {
            if n == "modelDescription.xml" {
                (n, xml.to_vec())
            } else {
                (n, b)
            }
        })
        .collect();
    write_fmu(path, &entries);
    path.to_owned()
}

/// The modelDescription.xml inside an archive, as text.
pub fn model_description_of(fmu: &Path) -> String {
    let entries = read_entries(fmu);
    let (_, xml) = entries
        .iter()
        .find(|(n, _)| n == "modelDescription.xml")
        .expect("modelDescription.xml in the archive");
    String::from_utf8(xml.clone()).unwrap()
}

/// Every FMU of the project, sorted (`fmu_codegen::discover`, as xtask finds them).
pub fn models() -> Vec<String> {
    let mut ids: Vec<String> = fmu_codegen::discover::fmu_crates(&workspace_root())
        .expect("the FMU crates")
        .into_iter()
        .map(|c| c.model_identifier)
        .collect();
    ids.sort();
    assert!(ids.len() >= 5, "fmus/ holds {ids:?}");
    ids
}
