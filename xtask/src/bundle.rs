//! `cargo xtask bundle`: one release build of every FMU crate, then one
//! `target/fmu/<Id>.fmu` each with its modelDescription.xml, binary,
//! documentation (generated tables and figures from a reference run) and
//! reference results under `extra/` (FMI-LS-REF layout).

use crate::env::{cargo, run, step};
use crate::env::{root, Result};
use crate::platforms::{self, Platform, Platforms};
use crate::svg;
use crate::table::Table;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

pub use fmu_codegen::discover::FmuCrate;

/// Where `cargo xtask bundle` writes an FMU crate's archives.
pub trait Archives {
    /// `target/fmu/<Id>.fmu` (FMI 2.0).
    fn fmu(&self) -> PathBuf;
    /// `target/fmu/<Id>-fmi3.fmu`: the same library and resources with the FMI
    /// 3.0 modelDescription generated from the same XML.
    fn fmu3(&self) -> PathBuf;
}

impl Archives for FmuCrate {
    fn fmu(&self) -> PathBuf {
        root()
            .join("target/fmu")
            .join(format!("{}.fmu", self.model_identifier))
    }
    fn fmu3(&self) -> PathBuf {
        root()
            .join("target/fmu")
            .join(format!("{}-fmi3.fmu", self.model_identifier))
    }
}

/// The workspace's FMU crates (`fmu_codegen::discover`).
pub fn fmu_crates() -> Result<Vec<FmuCrate>> {
    fmu_codegen::discover::fmu_crates(&root())
}

/// Builds the FMUs and the co-simulation master (which runs the reference experiments).
pub fn build_release(crates: &[FmuCrate]) -> Result<()> {
    step("release build of the FMUs and the cosim master");
    let mut cmd = Command::new(cargo());
    cmd.args(["build", "--release"]).current_dir(root());
    for c in crates {
        cmd.args(["-p", &c.crate_name]);
    }
    cmd.args(["-p", "cosim"]);
    run(&mut cmd)
}

pub fn cosim_bin() -> PathBuf {
    root().join("target/release/cosim")
}

/// Builds the host master and the FMUs for `platforms`, then writes every `.fmu`.
pub fn bundle_all(platforms: Platforms) -> Result<Vec<FmuCrate>> {
    let crates = fmu_crates()?;
    build_release(&crates)?;
    if platforms == Platforms::All {
        platforms::build_cross(&crates)?;
    }
    std::fs::create_dir_all(root().join("target/fmu")).map_err(|e| e.to_string())?;
    // TurbulentWind first: the stimulus experiments of the others play their input tables
    // through it (wind-file playback).
    let mut order: Vec<&FmuCrate> = crates.iter().collect();
    order.sort_by_key(|c| c.model_identifier != STIMULUS_SOURCE);
    for c in order {
        bundle_one(c, platforms)?;
    }
    Ok(crates)
}

/// The binaries of one FMU, as archive entries.
fn binaries(c: &FmuCrate, platforms: Platforms) -> Result<Vec<Entry>> {
    let wanted: &[Platform] = match platforms {
        Platforms::All => &platforms::ALL,
        Platforms::HostOnly => &[Platform::Linux64],
    };
    wanted
        .iter()
        .map(|p| {
            Ok(Entry {
                name: p.archive_name(&c.model_identifier),
                data: read(&p.built_file(c, platforms))?,
            })
        })
        .collect()
}

/// The binaries of one FMU's FMI 3.0 archive, under the platform tuples.
fn binaries_fmi3(c: &FmuCrate, platforms: Platforms) -> Result<Vec<Entry>> {
    let wanted: &[Platform] = match platforms {
        Platforms::All => &platforms::ALL,
        Platforms::HostOnly => &[Platform::Linux64],
    };
    let mut out = Vec::new();
    for p in wanted {
        for (tuple, file) in p.fmi3_binaries(c, platforms) {
            out.push(Entry {
                name: format!("binaries/{tuple}/{}.{}", c.model_identifier, p.extension()),
                data: read(&file)?,
            });
        }
    }
    Ok(out)
}

/// The documentation's section on the binaries this archive carries, each
/// with its line from `how_built(folder)`.
fn platforms_section(entries: &[Entry], how_built: impl Fn(&str) -> &'static str) -> String {
    let mut h = String::from(
        "<h2 id=\"platforms\">Platforms</h2>\n<table class=\"vars\">\n<tr><th>binary</th><th>size</th><th>built and tested</th></tr>\n",
    );
    for e in entries {
        let Some(folder) = e
            .name
            .strip_prefix("binaries/")
            .and_then(|r| r.split('/').next())
        else {
            continue;
        };
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{} kB</td><td>{}</td></tr>\n",
            html_escape(&e.name),
            e.data.len() / 1024,
            html_escape(how_built(folder))
        ));
    }
    h.push_str("</table>\n");
    h
}

fn fmi2_how_built(folder: &str) -> &'static str {
    platforms::ALL
        .iter()
        .find(|p| p.folder() == folder)
        .map_or("", |p| p.how_built())
}

/// The documentation with the platform section of `entries` before `</body>`.
fn with_platforms(
    doc: &str,
    entries: &[Entry],
    how_built: impl Fn(&str) -> &'static str,
) -> String {
    let section = platforms_section(entries, how_built);
    match doc.rfind("</body>") {
        Some(i) => format!("{}{section}{}", &doc[..i], &doc[i..]),
        None => format!("{doc}{section}"),
    }
}

#[derive(Clone)]
struct Entry {
    name: String,
    data: Vec<u8>,
}

/// Writes the archive to a temporary file beside `path` and renames it into place: a
/// reader of `path` (a sweep, a test) sees the old archive or the new one, never a part.
fn write_zip(path: &Path, entries: &[Entry]) -> Result<()> {
    write_atomically(path, |f| {
        let mut z = zip::ZipWriter::new(f);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(0o644);
        for e in entries {
            z.start_file(e.name.as_str(), opts)
                .map_err(|e| e.to_string())?;
            z.write_all(&e.data).map_err(|e| e.to_string())?;
        }
        z.finish().map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// Runs `write` on a temporary file in `path`'s folder (`.<name>.<pid>.part`), flushes it
/// to disk and renames it to `path`; on failure the temporary file is removed and `path`
/// is left as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> Result<()>,
) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = dir.join(format!(".{name}.{}.part", std::process::id()));
    let result = std::fs::File::create(&temp)
        .map_err(|e| format!("{}: {e}", temp.display()))
        .and_then(|mut f| {
            write(&mut f)?;
            f.sync_all().map_err(|e| format!("{}: {e}", temp.display()))
        })
        .and_then(|()| {
            std::fs::rename(&temp, path).map_err(|e| format!("{}: {e}", path.display()))
        });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

fn read(p: &Path) -> Result<Vec<u8>> {
    std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))
}

fn resources(c: &FmuCrate) -> Result<Vec<Entry>> {
    let dir = c.dir.join("resources");
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(&dir) {
        let mut files: Vec<_> = rd
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        for f in files {
            out.push(Entry {
                name: format!("resources/{}", f.file_name().unwrap().to_string_lossy()),
                data: read(&f)?,
            });
        }
    }
    Ok(out)
}

fn bundle_one(c: &FmuCrate, platforms: Platforms) -> Result<()> {
    step(&format!("bundling {}", c.fmu().display()));
    let xml_text = std::fs::read_to_string(&c.xml).map_err(|e| e.to_string())?;
    let md = fmu_codegen::parse(&xml_text).map_err(|e| format!("{}: {e}", &c.xml.display()))?;
    let fmi3_xml = fmu_codegen::fmi3::model_description(&xml_text)
        .map_err(|e| format!("{}: FMI 3.0 modelDescription: {e}", &c.xml.display()))?;
    let mut entries = vec![Entry {
        name: "modelDescription.xml".into(),
        data: xml_text.clone().into_bytes(),
    }];
    entries.extend(binaries(c, platforms)?);
    // What both archives carry beside their modelDescription and binaries.
    let mut shared = resources(c)?;
    // A first archive without documentation, beside the reference experiment (not at
    // target/fmu, where readers would see it), runs the reference experiment.
    let ref_work = root()
        .join("target/fmu/reference")
        .join(&c.model_identifier);
    std::fs::create_dir_all(&ref_work).map_err(|e| e.to_string())?;
    let first = ref_work.join(format!("{}.fmu", c.model_identifier));
    let first_entries: Vec<Entry> = entries.iter().chain(&shared).cloned().collect();
    write_zip(&first, &first_entries)?;
    let reference = reference_run(c, &md, &first)?;
    let (start, stop, step_size) = default_experiment(&xml_text);
    let ref_dir = "extra/org.fmi-standard.fmi-ls-ref";
    shared.push(Entry {
        name: format!("{ref_dir}/fmi-ls-manifest.xml"),
        data: ls_ref_manifest(
            &c.model_identifier,
            stimulus_inputs(&c.model_identifier).is_some(),
        )
        .into_bytes(),
    });
    shared.push(Entry {
        name: format!("{ref_dir}/{}_ref.csv", c.model_identifier),
        data: reference.csv.clone().into_bytes(),
    });
    shared.push(Entry {
        name: format!("{ref_dir}/{}_ref.opt", c.model_identifier),
        data: format!(
            "StartTime,    {start}\nStopTime,     {stop}\nStepSize,     {step_size}\nRelTol,       1e-6\nOutputInterval, {step_size}\n"
        )
        .into_bytes(),
    });
    let stimulus = match stimulus_inputs(&c.model_identifier) {
        Some(inputs) => {
            let run = stimulus_run(c, &md, &first, &inputs)?;
            shared.push(Entry {
                name: format!("{ref_dir}/{}_stimulus_ref.csv", c.model_identifier),
                data: run.outputs.into_bytes(),
            });
            shared.push(Entry {
                name: format!("{ref_dir}/{}_stimulus_in.csv", c.model_identifier),
                data: run.inputs.into_bytes(),
            });
            Some(run.table)
        }
        None => None,
    };
    let doc = documentation(c, &md, stimulus.as_ref().unwrap_or(&reference))?;
    entries.extend(shared.iter().cloned());
    entries.push(Entry {
        name: "documentation/index.html".into(),
        data: with_platforms(&doc, &entries, fmi2_how_built).into_bytes(),
    });
    write_zip(&c.fmu(), &entries)?;
    println!(
        "xtask: wrote {} ({} files)",
        c.fmu().display(),
        entries.len()
    );

    let mut entries3 = vec![Entry {
        name: "modelDescription.xml".into(),
        data: fmi3_xml.into_bytes(),
    }];
    entries3.extend(binaries_fmi3(c, platforms)?);
    entries3.extend(shared);
    entries3.push(Entry {
        name: "documentation/index.html".into(),
        data: with_platforms(&doc, &entries3, Platform::fmi3_how_built).into_bytes(),
    });
    write_zip(&c.fmu3(), &entries3)?;
    println!(
        "xtask: wrote {} ({} files)",
        c.fmu3().display(),
        entries3.len()
    );
    Ok(())
}

/// The FMI-LS-REF manifest (modelica/fmi-ls-ref, schema
/// `fmi3LayeredStandardReferenceManifest.xsd`): root `fmiReferences` with the layered
/// standard's fixed name and description, one `<Related>` per file (sources relative to the
/// manifest's folder).
pub fn ls_ref_manifest(id: &str, stimulus: bool) -> String {
    let mut related = vec![
        (
            "text/plain",
            format!("{id}_ref.opt"),
            "experiment/smoke-test",
            format!("Reference experiment of {id}: start, stop, step size, tolerance and output interval (the FMU's DefaultExperiment, every variable at its start value)"),
        ),
        (
            "text/csv",
            format!("{id}_ref.csv"),
            "result",
            format!("Outputs of {id} in the reference experiment, computed by the project's co-simulation master (cosim)"),
        ),
        (
            "text/html",
            "../../documentation/index.html".to_owned(),
            "document",
            format!("Documentation of {id}: equations, variables, reference plots, platforms"),
        ),
    ];
    if stimulus {
        related.push((
            "text/csv",
            format!("{id}_stimulus_in.csv"),
            "experiment/validation",
            format!("Stimulus experiment of {id}: its inputs over time (columns time and the input names, one row per communication point of the default experiment; apply the row of t for the step from t, as fmpy's input= does), every other variable at its start value"),
        ));
        related.push((
            "text/csv",
            format!("{id}_stimulus_ref.csv"),
            "result",
            format!("Outputs of {id} in the stimulus experiment, computed by the project's co-simulation master (cosim)"),
        ));
    }
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiReferences\n  xmlns:fmi-ls=\"http://fmi-standard.org/fmi-ls-manifest\"\n  fmi-ls:fmi-ls-name=\"org.fmi-standard.fmi-ls-ref\"\n  fmi-ls:fmi-ls-version=\"1.0.0-alpha.1\"\n  fmi-ls:fmi-ls-description=\"Layered Standard providing information on related files included in an FMU.\">\n",
    );
    for (mime, source, role, description) in related {
        x.push_str(&format!(
            "  <Related type=\"{mime}\" source=\"{}\" role=\"{role}\" description=\"{}\"/>\n",
            html_escape(&source),
            html_escape(&description)
        ));
    }
    x.push_str("</fmiReferences>\n");
    x
}

fn default_experiment(xml: &str) -> (f64, f64, f64) {
    let attr = |name: &str, def: f64| {
        xml.find("<DefaultExperiment")
            .and_then(|i| {
                let tag = &xml[i..i + xml[i..].find('>').unwrap_or(0)];
                let k = tag.find(&format!("{name}=\""))? + name.len() + 2;
                tag[k..].split('"').next()?.parse().ok()
            })
            .unwrap_or(def)
    };
    (
        attr("startTime", 0.0),
        attr("stopTime", 1.0),
        attr("stepSize", 1e-2),
    )
}

/// Runs the FMU alone with its start values over its DefaultExperiment, recording every
/// Real output, through the project's co-simulation master.
fn reference_run(c: &FmuCrate, md: &fmu_codegen::ModelDescription, fmu: &Path) -> Result<Table> {
    let xml = std::fs::read_to_string(&c.xml).map_err(|e| e.to_string())?;
    let (start, stop, step_size) = default_experiment(&xml);
    let dir = root()
        .join("target/fmu/reference")
        .join(&c.model_identifier);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let outputs: Vec<String> = md
        .variables
        .iter()
        .filter(|v| v.causality == fmu_codegen::Causality::Output && v.ty == fmu_codegen::Ty::Real)
        .map(|v| format!("\"m.{}\"", v.name))
        .collect();
    let desc = format!(
        "# Reference experiment of {id}, written by cargo xtask bundle\n[experiment]\nstart = {start:?}\nstop = {stop:?}\nstep = {step_size:?}\noutput = \"{id}_ref.csv\"\n\n[[fmu]]\nname = \"m\"\npath = {fmu:?}\n\n[record]\nsignals = [{sig}]\n",
        id = c.model_identifier,
        fmu = fmu.display().to_string(),
        sig = outputs.join(", ")
    );
    let desc_path = dir.join("reference.toml");
    std::fs::write(&desc_path, desc).map_err(|e| e.to_string())?;
    run(Command::new(cosim_bin())
        .args(["run", "--quiet"])
        .arg(&desc_path))?;
    let csv_path = dir.join(format!("{}_ref.csv", c.model_identifier));
    let csv =
        std::fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    // Column names in the archive are the FMU's own variable names.
    let csv = csv.replacen("m.", "", usize::MAX);
    Table::parse(csv)
}

/// The FMU whose wind-file playback (monotone PCHIP between the table's points) plays the
/// stimulus tables.
const STIMULUS_SOURCE: &str = "TurbulentWind";

/// (input name, its table of (time [s], value)) for each stimulated input.
type StimulusInputs = Vec<(&'static str, Vec<(f64, f64)>)>;

/// The inputs of a stimulus experiment and their tables (time [s], value in the input's unit),
/// for the FMUs whose start-value run shows little (a controller and a plant in equilibrium).
/// Each table starts at the input's start value, so the first row is the start-value one.
fn stimulus_inputs(id: &str) -> Option<StimulusInputs> {
    let wind_steps = |t1: f64, t2: f64, end: f64| {
        vec![
            (0.0, 7.0),
            (t1, 7.0),
            (t1 + 2.0, 9.0),
            (t2, 9.0),
            (t2 + 2.0, 6.0),
            (end, 6.0),
        ]
    };
    match id {
        // The rotor in gusts: 7 -> 9 m/s at 20 s, 9 -> 6 m/s at 60 s, at the start torque.
        "WindTurbine" => Some(vec![("v", wind_steps(20.0, 60.0, 120.0))]),
        // The controller's answer to a measured wind and rotor speed that change: 7 -> 9 ->
        // 6 m/s, the rotor speed following with a lag (2.49 -> 3.2 -> 2.1 rad/s).
        "PowerFlowController" => Some(vec![
            ("v_meas", wind_steps(10.0, 35.0, 60.0)),
            (
                "omega_r",
                vec![
                    (0.0, 2.489607390300231),
                    (12.0, 2.489607390300231),
                    (20.0, 3.2),
                    (37.0, 3.2),
                    (47.0, 2.1),
                    (60.0, 2.1),
                ],
            ),
        ]),
        // Fault ride-through: 300 kW per turbine, a dip to 0.2 pu from 1 s for 150 ms
        // (20 ms edges), then the active power's recovery ramp.
        "GridConverter" => Some(vec![(
            "V_t",
            vec![
                (0.0, 1.0),
                (1.0, 1.0),
                (1.02, 0.2),
                (1.15, 0.2),
                (1.17, 1.0),
                (5.0, 1.0),
            ],
        )]),
        _ => None,
    }
}

struct StimulusRun {
    /// `time` and the FMU's Real outputs (the `<Id>_stimulus_ref.csv`).
    outputs: String,
    /// `time` and the stimulated inputs, the value applied for the step from each row's time.
    inputs: String,
    /// Both, for the documentation's plots.
    table: Table,
}

/// The FMU under test (the archive `fmu`) over its default experiment with `inputs` played
/// by one TurbulentWind each, declared after it: the step from t gets the table's value at t.
fn stimulus_run(
    c: &FmuCrate,
    md: &fmu_codegen::ModelDescription,
    fmu: &Path,
    inputs: &StimulusInputs,
) -> Result<StimulusRun> {
    let xml = std::fs::read_to_string(&c.xml).map_err(|e| e.to_string())?;
    let (start, stop, step_size) = default_experiment(&xml);
    let dir = root()
        .join("target/fmu/reference")
        .join(&c.model_identifier);
    let source = root().join(format!("target/fmu/{STIMULUS_SOURCE}.fmu"));
    let outputs: Vec<String> = md
        .variables
        .iter()
        .filter(|v| v.causality == fmu_codegen::Causality::Output && v.ty == fmu_codegen::Ty::Real)
        .map(|v| v.name.clone())
        .collect();
    let mut desc = format!(
        "# Stimulus experiment of {id}, written by cargo xtask bundle\n[experiment]\nstart = {start:?}\nstop = {stop:?}\nstep = {step_size:?}\noutput = \"stimulus.csv\"\n\n[[fmu]]\nname = \"m\"\npath = {fmu:?}\n",
        id = c.model_identifier,
        fmu = fmu.display().to_string(),
    );
    let mut signals: Vec<String> = outputs.iter().map(|n| format!("\"m.{n}\"")).collect();
    for (input, table) in inputs {
        let file = dir.join(format!("stimulus_{input}.csv"));
        let mut csv = String::from("time,value\n");
        for (t, x) in table {
            csv.push_str(&format!("{t:?},{x:?}\n"));
        }
        std::fs::write(&file, csv).map_err(|e| format!("{}: {e}", file.display()))?;
        // gain = 1: the table is in the input's unit (TurbulentWind's output is in m/s).
        desc.push_str(&format!(
            "\n[[fmu]]\nname = \"s_{input}\"\npath = {src:?}\n[fmu.parameters]\nwind_file = {file:?}\n\n[[connection]]\nfrom = \"s_{input}.v\"\nto = \"m.{input}\"\ngain = 1.0\n",
            src = source.display().to_string(),
            file = file.display().to_string(),
        ));
        signals.push(format!("\"s_{input}.v\""));
    }
    desc.push_str(&format!("\n[record]\nsignals = [{}]\n", signals.join(", ")));
    let desc_path = dir.join("stimulus.toml");
    std::fs::write(&desc_path, desc).map_err(|e| e.to_string())?;
    run(Command::new(cosim_bin())
        .args(["run", "--quiet"])
        .arg(&desc_path))?;
    let csv_path = dir.join("stimulus.csv");
    let text =
        std::fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or("empty stimulus result")?
        .split(',')
        .collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let n_out = 1 + outputs.len();
    let pick = |cols: std::ops::Range<usize>, names: &[String]| {
        let mut s = format!("time,{}\n", names.join(","));
        for r in &rows {
            s.push_str(r[0]);
            for i in cols.clone() {
                s.push(',');
                s.push_str(r[i]);
            }
            s.push('\n');
        }
        s
    };
    if header.len() != n_out + inputs.len() {
        return Err(format!(
            "{}: unexpected columns {header:?}",
            csv_path.display()
        ));
    }
    let input_names: Vec<String> = inputs.iter().map(|(n, _)| (*n).to_owned()).collect();
    let outputs_csv = pick(1..n_out, &outputs);
    let inputs_csv = pick(n_out..n_out + inputs.len(), &input_names);
    let mut all = outputs.clone();
    all.extend(input_names);
    let table = Table::parse(pick(1..n_out + inputs.len(), &all))?;
    Ok(StimulusRun {
        outputs: outputs_csv,
        inputs: inputs_csv,
        table,
    })
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn variables_table(md: &fmu_codegen::ModelDescription) -> String {
    let mut h = String::from(
        "<table class=\"vars\">\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    for v in &md.variables {
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(&v.name),
            v.causality,
            v.variability,
            v.ty,
            html_escape(v.unit.as_deref().unwrap_or("")),
            html_escape(v.start.as_deref().unwrap_or("")),
            html_escape(v.description.as_deref().unwrap_or(""))
        ));
    }
    h.push_str("</table>\n");
    h
}

/// Fills `fmus/<crate>/doc/index.html`: `{{VARIABLES}}`, `{{PLOT:a,b}}` (reference run),
/// `{{FIGURE:name}}` (figures the bundler knows how to draw).
fn documentation(
    c: &FmuCrate,
    md: &fmu_codegen::ModelDescription,
    reference: &Table,
) -> Result<String> {
    let template_path = c.dir.join("doc/index.html");
    let template = std::fs::read_to_string(&template_path)
        .map_err(|e| format!("{}: {e}", template_path.display()))?;
    let mut out = String::new();
    for line in template.lines() {
        let t = line.trim();
        if t == "{{VARIABLES}}" {
            out.push_str(&variables_table(md));
        } else if let Some(names) = t.strip_prefix("{{PLOT:").and_then(|r| r.strip_suffix("}}")) {
            let time = reference
                .column("time")
                .ok_or("reference result has no time column")?;
            let mut series = Vec::new();
            for n in names.split(',').map(str::trim) {
                let y = reference.column(n).ok_or(format!(
                    "{}: {{{{PLOT:{n}}}}}: no such output",
                    template_path.display()
                ))?;
                let unit = md
                    .variables
                    .iter()
                    .find(|v| v.name == n)
                    .and_then(|v| v.unit.clone())
                    .unwrap_or_default();
                series.push(svg::Series {
                    label: format!("{n} [{unit}]"),
                    x: time.to_vec(),
                    y: y.to_vec(),
                });
            }
            out.push_str(&svg::line_plot(
                &format!(
                    "Reference run of {} with its start values",
                    c.model_identifier
                ),
                "time [s]",
                "",
                &series,
            ));
        } else if let Some(name) = t
            .strip_prefix("{{FIGURE:")
            .and_then(|r| r.strip_suffix("}}"))
        {
            out.push_str(&crate::doc_figures::named_figure(name, md, reference)?);
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::write_atomically;

    #[test]
    fn an_archive_is_replaced_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("xtask-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("Model.fmu");
        std::fs::write(&path, b"old archive").unwrap();
        // A failure half-way (a build error, a full disk) leaves the old file as it was.
        let r = write_atomically(&path, |f| {
            use std::io::Write;
            f.write_all(b"half of a new").unwrap();
            // While the new file is written, the path still holds the old one.
            assert_eq!(std::fs::read(&path).unwrap(), b"old archive");
            Err("no space left".into())
        });
        assert_eq!(r, Err("no space left".to_string()));
        assert_eq!(std::fs::read(&path).unwrap(), b"old archive");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
        assert_eq!(left.len(), 1, "a temporary file was left behind");
        // A success replaces it in one rename.
        write_atomically(&path, |f| {
            use std::io::Write;
            f.write_all(b"new archive").map_err(|e| e.to_string())
        })
        .unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new archive");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
