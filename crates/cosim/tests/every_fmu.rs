//! Properties every FMU of the project has, tested once for all of them
//! through the C API: each `modelDescription/<Id>.xml` names an FMU, whose
//! crate (the `fmus/*` with `[package.metadata.fmu] model-identifier = "<Id>"`)
//! is built here with `--cfg fmu_export_count_allocations` (its binary counts
//! its allocations), packed with its XML and resources, and loaded by the
//! master's importer.
//!
//! Each FMU runs at its start values and, once per value, with each Integer
//! parameter of a small declared range (a choice of model, law or drive train)
//! set to that value.
//!
//! - No FMI call of a step allocates: fmi2SetReal, fmi2SetInteger,
//!   fmi2SetBoolean of every input, fmi2DoStep, fmi2GetReal, fmi2GetInteger,
//!   fmi2GetBoolean of every output, counted inside the FMU's binary; and the
//!   same of their FMI 3.0 counterparts (fmi3SetFloat64, ..., fmi3DoStep), with
//!   the same binary packed with the FMI 3.0 modelDescription `fmu_codegen`
//!   generates.
//! - An FMU state round-trips bit for bit: got and set back, and serialized
//!   and deserialized into a fresh instance, the run continues identically;
//!   corrupted, truncated and other FMUs' states are refused.

mod common;

use common::{models, workspace_root};
use cosim::{Causality, Instance, Library, VarType, Variable};
use std::{
    collections::BTreeMap,
    io::Write,
    path::{Path, PathBuf},
    process::Command,
    sync::{Arc, OnceLock},
};

/// The crate directory and package name of each model identifier
/// (`fmu_codegen::discover`, as xtask finds them).
fn crates() -> BTreeMap<String, (PathBuf, String)> {
    fmu_codegen::discover::fmu_crates(&workspace_root())
        .unwrap()
        .into_iter()
        .map(|c| (c.model_identifier, (c.dir, c.crate_name)))
        .collect()
}

/// `<Id>.fmu` of every FMU, built once per test binary with counted allocations.
fn fmus() -> &'static BTreeMap<String, PathBuf> {
    static FMUS: OnceLock<BTreeMap<String, PathBuf>> = OnceLock::new();
    FMUS.get_or_init(|| {
        let crates = crates();
        let ids = models();
        for id in &ids {
            assert!(crates.contains_key(id), "no crate in fmus/ builds {id}");
        }
        let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        let target_dir = tmp.join("fmu-count-allocations");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut build = Command::new(cargo);
        build
            .current_dir(workspace_root())
            .args(["build", "--offline"])
            .env("CARGO_TARGET_DIR", &target_dir)
            .env("RUSTFLAGS", "--cfg fmu_export_count_allocations")
            .env_remove("CARGO_ENCODED_RUSTFLAGS");
        for id in &ids {
            build.args(["-p", &crates[id].1]);
        }
        let status = build.status().expect("running cargo build");
        assert!(status.success(), "cargo build of the FMUs failed");
        ids.iter()
            .map(|id| {
                let (dir, package) = &crates[id];
                let lib = format!(
                    "{}{package}{}",
                    std::env::consts::DLL_PREFIX,
                    std::env::consts::DLL_SUFFIX
                );
                let binary = target_dir.join("debug").join(lib);
                let fmu = pack(&tmp, id, &binary, &dir.join("resources"), false);
                pack(&tmp, id, &binary, &dir.join("resources"), true);
                (id.clone(), fmu)
            })
            .collect()
    })
}

/// The FMI 3.0 twins of [`fmus`]: the same binaries, the generated FMI 3.0 description.
fn fmus3() -> BTreeMap<String, PathBuf> {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    fmus()
        .keys()
        .map(|id| (id.clone(), tmp.join(format!("{id}.counted-fmi3.fmu"))))
        .collect()
}

/// An `.fmu` of the XML (or the FMI 3.0 one generated from it), the binary and the
/// crate's resources (if any).
fn pack(tmp: &Path, id: &str, binary: &Path, resources: &Path, fmi3: bool) -> PathBuf {
    let platform = if fmi3 {
        cosim::import::PLATFORM_TUPLE
    } else {
        cosim::import::PLATFORM_FOLDER
    }
    .expect("a platform the FMUs are built for");
    let suffix = if fmi3 { "counted-fmi3" } else { "counted" };
    let out = tmp.join(format!("{id}.{suffix}.fmu"));
    let part = tmp.join(format!("{id}.{suffix}.fmu.{}", std::process::id()));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&part).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    let mut add = |name: String, bytes: Vec<u8>| {
        zip.start_file(name, opts).unwrap();
        zip.write_all(&bytes).unwrap();
    };
    let xml = workspace_root().join(format!("modelDescription/{id}.xml"));
    let xml = std::fs::read_to_string(xml).unwrap();
    let xml = if fmi3 {
        fmu_codegen::fmi3::model_description(&xml).unwrap()
    } else {
        xml
    };
    add("modelDescription.xml".into(), xml.into_bytes());
    add(
        format!("binaries/{platform}/{id}{}", std::env::consts::DLL_SUFFIX),
        std::fs::read(binary).unwrap(),
    );
    if let Ok(entries) = std::fs::read_dir(resources) {
        for e in entries.flatten().filter(|e| e.path().is_file()) {
            let name = e.file_name().to_string_lossy().into_owned();
            add(
                format!("resources/{name}"),
                std::fs::read(e.path()).unwrap(),
            );
        }
    }
    zip.finish().unwrap();
    std::fs::rename(&part, &out).unwrap();
    out
}

/// The FMU binary's count of this thread's allocations.
struct Counter {
    _library: libloading::Library,
    allocations: unsafe extern "C" fn() -> usize,
}

impl Counter {
    fn of(library: &Library) -> Counter {
        // binaries/<folder>/<id>.so, in the layout of the archive's standard.
        let binary = cosim::ArchiveModel::binary_path(library.model()).unwrap();
        let path = library.extracted_dir().join(binary);
        // SAFETY: the library the importer already loaded (the same handle), and the
        // function a binary built with fmu_export_count_allocations exports.
        unsafe {
            let lib = libloading::Library::new(path).unwrap();
            let allocations = *lib
                .get::<unsafe extern "C" fn() -> usize>(b"fmu_export_allocations\0")
                .expect("built with --cfg fmu_export_count_allocations");
            Counter {
                _library: lib,
                allocations,
            }
        }
    }
    fn now(&self) -> usize {
        // SAFETY: a function without arguments.
        unsafe { (self.allocations)() }
    }
}

/// The start values, and each value of every Integer parameter declaring a
/// range of at most 8 values: (description, value reference and value to set).
fn configurations(library: &Library) -> Vec<(String, Option<(u32, i32)>)> {
    let mut out = vec![("start values".to_owned(), None)];
    for v in &library.model().variables {
        if v.var_type != VarType::Integer || v.causality != Causality::Parameter {
            continue;
        }
        let (Some(min), Some(max)) = (v.min, v.max) else {
            continue;
        };
        let (min, max) = (min as i32, max as i32);
        if max - min < 8 {
            for value in min..=max {
                let what = format!("{} = {value}", v.name);
                out.push((what, Some((v.value_reference, value))));
            }
        }
    }
    out
}

/// The FMU's inputs and outputs by type, with the inputs' start values.
struct Io {
    real_in: Vec<u32>,
    real_start: Vec<f64>,
    int_in: Vec<u32>,
    int_start: Vec<i32>,
    bool_in: Vec<u32>,
    bool_start: Vec<i32>,
    real_out: Vec<u32>,
    int_out: Vec<u32>,
    bool_out: Vec<u32>,
}

impl Io {
    fn of(library: &Library) -> Io {
        let vars = &library.model().variables;
        let pick = |c: Causality, t: VarType| -> Vec<&Variable> {
            vars.iter()
                .filter(|v| v.causality == c && v.var_type == t)
                .collect()
        };
        let vrs = |v: &[&Variable]| v.iter().map(|v| v.value_reference).collect();
        let start = |v: &Variable| v.start.clone().unwrap_or_else(|| "0".into());
        let (ri, ii, bi) = (
            pick(Causality::Input, VarType::Real),
            pick(Causality::Input, VarType::Integer),
            pick(Causality::Input, VarType::Boolean),
        );
        Io {
            real_in: vrs(&ri),
            real_start: ri.iter().map(|v| start(v).parse().unwrap()).collect(),
            int_in: vrs(&ii),
            int_start: ii.iter().map(|v| start(v).parse().unwrap()).collect(),
            bool_in: vrs(&bi),
            bool_start: bi.iter().map(|v| (start(v) == "true") as i32).collect(),
            real_out: vrs(&pick(Causality::Output, VarType::Real)),
            int_out: vrs(&pick(Causality::Output, VarType::Integer)),
            bool_out: vrs(&pick(Causality::Output, VarType::Boolean)),
        }
    }
}

/// Buffers for one step's calls, allocated once.
struct Step {
    real_in: Vec<f64>,
    real_out: Vec<f64>,
    int_out: Vec<i32>,
    bool_out: Vec<i32>,
}

impl Step {
    fn new(io: &Io) -> Step {
        Step {
            real_in: io.real_start.clone(),
            real_out: vec![0.0; io.real_out.len()],
            int_out: vec![0; io.int_out.len()],
            bool_out: vec![0; io.bool_out.len()],
        }
    }

    /// The inputs (the Reals varied by 1 % around their start values), one
    /// step, the outputs.
    fn run(&mut self, i: &mut Instance, io: &Io, k: usize, h: f64) {
        let wave = 1.0 + 0.01 * (0.1 * k as f64).sin();
        for (x, s) in self.real_in.iter_mut().zip(&io.real_start) {
            *x = s * wave;
        }
        i.set_real(&io.real_in, &self.real_in).unwrap();
        i.set_integer(&io.int_in, &io.int_start).unwrap();
        i.set_boolean(&io.bool_in, &io.bool_start).unwrap();
        i.do_step(k as f64 * h, h, true)
            .unwrap_or_else(|e| panic!("{} at step {k}: {e}", i.name()));
        i.get_real(&io.real_out, &mut self.real_out).unwrap();
        i.get_integer(&io.int_out, &mut self.int_out).unwrap();
        i.get_boolean(&io.bool_out, &mut self.bool_out).unwrap();
    }
}

fn initialized(library: &Arc<Library>, name: &str, set: Option<(u32, i32)>) -> Instance {
    let mut i = library.instantiate(name, false, false).unwrap();
    if let Some((vr, value)) = set {
        i.set_integer(&[vr], &[value]).unwrap();
    }
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn step_size(library: &Library) -> f64 {
    library.model().default_step.unwrap_or(0.01)
}

#[test]
fn no_fmi_call_of_a_step_allocates() {
    let fmi3 = fmus3();
    for (id, fmu) in fmus().iter().chain(&fmi3) {
        let library = Library::load(fmu).unwrap();
        let counter = Counter::of(&library);
        let io = Io::of(&library);
        let h = step_size(&library);
        for (what, set) in configurations(&library) {
            let before = counter.now();
            let mut i = initialized(&library, id, set);
            assert!(
                counter.now() > before,
                "{id} (FMI {}): the counter sees the instantiation",
                library.fmi_version()
            );
            let mut step = Step::new(&io);
            for k in 0..10 {
                step.run(&mut i, &io, k, h);
            }
            let before = counter.now();
            for k in 10..510 {
                step.run(&mut i, &io, k, h);
            }
            let n = counter.now() - before;
            assert_eq!(
                n,
                0,
                "{id} (FMI {}, {what}): {n} allocations in 500 steps",
                library.fmi_version()
            );
        }
    }
}

/// The Real outputs' bits over steps `from..to`.
fn trajectory(i: &mut Instance, io: &Io, from: usize, to: usize, h: f64) -> Vec<u64> {
    let mut step = Step::new(io);
    let mut bits = Vec::new();
    for k in from..to {
        step.run(i, io, k, h);
        bits.extend(step.real_out.iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn an_fmu_state_round_trips_bit_for_bit_and_a_foreign_one_is_refused() {
    let mut states: Vec<(String, Vec<u8>)> = Vec::new();
    let mut libraries = Vec::new();
    for (id, fmu) in fmus() {
        let library = Library::load(fmu).unwrap();
        let io = Io::of(&library);
        let h = step_size(&library);
        for (what, set) in configurations(&library) {
            let mut i = initialized(&library, id, set);
            trajectory(&mut i, &io, 0, 37, h);
            let saved = i.get_fmu_state().unwrap();
            let bytes = i.serialize_fmu_state(&saved).unwrap();
            let a = trajectory(&mut i, &io, 37, 100, h);
            assert!(!a.is_empty() || io.real_out.is_empty());

            i.set_fmu_state(&saved).unwrap();
            let b = trajectory(&mut i, &io, 37, 100, h);
            assert!(a == b, "{id} ({what}): fmi2SetFMUstate");

            // As in another process: a fresh instance takes the bytes.
            let mut fresh = library.instantiate("fresh", false, false).unwrap();
            let restored = fresh.deserialize_fmu_state(&bytes).unwrap();
            fresh.set_fmu_state(&restored).unwrap();
            let c = trajectory(&mut fresh, &io, 37, 100, h);
            assert!(a == c, "{id} ({what}): fmi2DeSerializeFMUstate");

            let mut flipped = bytes.clone();
            flipped[bytes.len() / 2] ^= 1;
            assert!(
                i.deserialize_fmu_state(&flipped).is_err(),
                "{id}: a flipped bit"
            );
            let short = &bytes[..bytes.len() - 1];
            assert!(i.deserialize_fmu_state(short).is_err(), "{id}: truncated");
            assert!(
                i.deserialize_fmu_state(b"not a state").is_err(),
                "{id}: garbage"
            );
            if set.is_none() {
                states.push((id.clone(), bytes));
            }
        }
        libraries.push((id.clone(), library));
    }
    for (id, library) in &libraries {
        let mut i = initialized(library, id, None);
        for (other, bytes) in states.iter().filter(|(other, _)| other != id) {
            assert!(
                i.deserialize_fmu_state(bytes).is_err(),
                "{id} took a state of {other}"
            );
        }
    }
}
