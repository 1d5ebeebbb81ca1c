//! The master imports FMI 3.0 Co-Simulation FMUs through the same loader: each FMU's
//! FMI 3.0 twin (`target/fmu/<Id>-fmi3.fmu`, written by `cargo xtask bundle`) runs its
//! default experiment to results bit for bit equal to the FMI 2.0 archive's, its FMU
//! state round-trips through serialization, and an FMI 3.0 archive without a function
//! the master calls is refused by name.

mod common;

use std::path::{Path, PathBuf};

use cosim::import::{ArchiveModel, Library, FMI3_CS_REQUIRED};
use cosim::model::{ModelDescription, VarType};
use cosim::system::System;

fn bundled(name: &str) -> PathBuf {
    let p = common::workspace_root().join("target/fmu").join(name);
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask bundle --host-only` first",
        p.display()
    );
    p
}

/// A description running `fmu` alone over its default experiment, recording every Real
/// output.
fn description(dir: &Path, tag: &str, fmu: &Path, md: &ModelDescription) -> PathBuf {
    let outputs: Vec<String> = md
        .outputs
        .iter()
        .map(|&i| &md.variables[i - 1])
        .filter(|v| v.var_type == VarType::Real)
        .map(|v| format!("\"m.{}\"", v.name))
        .collect();
    let text = format!(
        "[experiment]\nstart = {:?}\nstop = {:?}\nstep = {:?}\n\n[[fmu]]\nname = \"m\"\npath = {:?}\n\n[record]\nsignals = [{}]\n",
        md.default_start.unwrap_or(0.0),
        md.default_stop.unwrap_or(1.0),
        md.default_step.unwrap_or(0.01),
        fmu.display().to_string(),
        outputs.join(", ")
    );
    let path = dir.join(format!("{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_fmi3_twin_runs_to_the_fmi2_results_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    for id in common::models() {
        let fmu2 = bundled(&format!("{id}.fmu"));
        let fmu3 = bundled(&format!("{id}-fmi3.fmu"));
        let (md2, _) = ModelDescription::from_fmu(&fmu2).unwrap();
        let (md3, _) = ModelDescription::from_fmu(&fmu3).unwrap();
        assert_eq!(
            (md2.fmi_version.as_str(), md3.fmi_version.as_str()),
            ("2.0", "3.0")
        );
        assert_eq!(
            md3.guid, md2.guid,
            "{id}: the instantiation token is the guid"
        );
        assert!(md3.unsupported.is_empty(), "{id}: {:?}", md3.unsupported);
        let mut tables = Vec::new();
        for (tag, fmu) in [("fmi2", &fmu2), ("fmi3", &fmu3)] {
            let desc = description(dir.path(), &format!("{id}-{tag}"), fmu, &md2);
            let mut system =
                System::from_file(&desc).unwrap_or_else(|p| panic!("{id} {tag}: {p:?}"));
            let summary = system
                .run(&mut |_| {})
                .unwrap_or_else(|e| panic!("{id} {tag}: {e}"));
            tables.push(summary.table);
        }
        let (t2, t3) = (&tables[0], &tables[1]);
        assert!(t2.n_rows() > 10, "{id}: {} rows", t2.n_rows());
        assert_eq!(t3.columns, t2.columns, "{id}");
        let bits =
            |t: &cosim::system::Table| t.data.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(t3),
            bits(t2),
            "{id}: the FMI 3.0 run differs from the FMI 2.0 one"
        );
        // Not two empty runs: the outputs hold non-zero values.
        assert!(
            t2.data.iter().skip(t2.columns.len()).any(|&x| x != 0.0),
            "{id}"
        );
    }
}

#[test]
fn an_fmi3_state_restores_in_another_instance_and_time_is_readable() {
    let library = Library::load(&bundled("WindTurbine-fmi3.fmu")).unwrap();
    assert_eq!(library.fmi_version(), "3.0");
    let md = library.model().clone();
    let time = md
        .variable("time")
        .expect("FMI 3.0's independent variable")
        .value_reference;
    let outputs: Vec<u32> = md
        .outputs
        .iter()
        .map(|&i| &md.variables[i - 1])
        .filter(|v| v.var_type == VarType::Real)
        .map(|v| v.value_reference)
        .collect();
    let h = md.default_step.unwrap();
    let start = |name: &str| {
        let mut i = library.instantiate(name, false, false).unwrap();
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    };
    let mut a = start("a");
    let mut t = 0.0;
    for _ in 0..20 {
        a.do_step(t, h, true).unwrap();
        t += h;
    }
    let mut now = [0.0];
    a.get_real(&[time], &mut now).unwrap();
    assert_eq!(now[0], t);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let mut ahead = vec![0.0; outputs.len()];
    let mut later = Vec::new();
    for k in 0..10 {
        a.do_step(t + k as f64 * h, h, true).unwrap();
        a.get_real(&outputs, &mut ahead).unwrap();
        later.push(ahead.clone());
    }
    let mut b = start("b");
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    let mut replay = Vec::new();
    let mut values = vec![0.0; outputs.len()];
    for k in 0..10 {
        b.do_step(t + k as f64 * h, h, true).unwrap();
        b.get_real(&outputs, &mut values).unwrap();
        replay.push(values.clone());
    }
    assert_eq!(replay, later);
    // A step from another time than the FMU's is refused by the FMU.
    assert!(b.do_step(0.0, h, true).is_err());
}

#[test]
fn an_fmi3_archive_without_fmi3_do_step_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    // The FMI 3.0 description over a library exporting only FMI 2.0's functions.
    let fmu3 = bundled("Gain-fmi3.fmu");
    let xml = common::model_description_of(&fmu3);
    // libm stands for a library without the FMI 3.0 functions (the project's binaries
    // export both sets).
    let path = dir.path().join("NoFmi3.fmu");
    let libc = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
    ]
    .into_iter()
    .find(|p| Path::new(p).exists());
    let Some(libc) = libc else {
        eprintln!("skipped: no libm.so.6 to stand for a library without the FMI 3.0 functions");
        return;
    };
    common::write_fmu(
        &path,
        &[
            ("modelDescription.xml".to_string(), xml.into_bytes()),
            (
                "binaries/x86_64-linux/Gain.so".to_string(),
                std::fs::read(libc).unwrap(),
            ),
        ],
    );
    let e = Library::load(&path).err().expect("refused");
    assert!(
        e.contains(&format!(
            "lacks {} of the {}",
            FMI3_CS_REQUIRED.len(),
            FMI3_CS_REQUIRED.len()
        )) && e.contains("fmi3DoStep"),
        "{e}"
    );
}

#[test]
fn an_fmi3_fmus_failure_names_the_fmi3_call_and_status() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = bundled("FirstOrderLag-fmi3.fmu");
    let desc = dir.path().join("bad.toml");
    std::fs::write(
        &desc,
        format!(
            "[experiment]\nstart = 0.0\nstop = 1.0\nstep = 0.01\n\n[[fmu]]\nname = \"g\"\npath = {:?}\nparameters = {{ T = 0.0 }}\n",
            fmu.display().to_string()
        ),
    )
    .unwrap();
    // T = 0 is within the XML's min 0, so the description passes, but the bound is
    // strict (the fmu_export Bounds annotation): the FMU refuses it when it is set.
    let mut system = System::from_file(&desc).unwrap();
    let e = system.run(&mut |_| {}).unwrap_err().to_string();
    assert_eq!(
        e,
        "FMU \"g\": fmi3Set* (parameter) at t = 0 returned fmi3Error"
    );
}
