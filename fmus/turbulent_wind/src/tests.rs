//! Layer tests of TurbulentWind, run on the Rust model and on
//! `fmu_export::Instance` without FFI.

use super::*;
#[cfg(unix)]
use fmu_export::testing::mkfifo;
use fmu_export::testing::within_10_s;
use fmu_export::{
    Instance, Logger, MachineState, SilentReport, Standalone, StateError, Status, VarTable,
};

/// Counts this thread's allocations, to show that a step does not touch the heap.
#[global_allocator]
static GLOBAL: fmu_export::testing::CountingAlloc = fmu_export::testing::CountingAlloc;

use fmu_export::testing::TempDir;

const WIND_CSV: &str = "time,speed\n0.0,6.0\n0.5,7.5\n1.2,7.0\n2.0,9.0\n3.0,8.0\n";

fn env_with(resource_dir: Option<PathBuf>, stop: Option<f64>) -> Environment {
    Environment {
        instance_name: "test".into(),
        resource_dir,
        stop_time: stop,
        ..Environment::default()
    }
}

type Wind = Standalone<TurbulentWind>;

fn try_model(env: &Environment, f: impl FnOnce(&mut Vars)) -> Result<Wind, String> {
    let mut v = Vars::default();
    f(&mut v);
    let mut m = Wind::new(v, env);
    m.initialize(env, &mut SilentReport::default())?;
    Ok(m)
}

fn model(f: impl FnOnce(&mut Vars)) -> Wind {
    try_model(&Environment::default(), f).expect("valid parameters")
}

fn reference(seed: u64) -> WindRecord {
    kaimal::synthesize(&NtmParams {
        seed,
        ..NtmParams::default()
    })
    .unwrap()
}

fn instance(env: Environment) -> Instance<TurbulentWind> {
    Instance::new(
        env,
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    )
}

/// Runs an instance from 0 with step `h` for `steps` steps; returns (t, v, dv_dt).
fn run_instance(i: &mut Instance<TurbulentWind>, h: f64, steps: usize) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = i.time();
        assert_eq!(i.do_step(t, h), Status::Ok, "step {k} from {t}");
        let mut y = [0.0; 2];
        assert_eq!(i.get_real(&[vr::v, vr::dv_dt], &mut y), Status::Ok);
        out.push((i.time(), y[0], y[1]));
    }
    out
}

fn initialized(
    env: Environment,
    set: impl FnOnce(&mut Instance<TurbulentWind>),
) -> Instance<TurbulentWind> {
    let mut i = instance(env.clone());
    assert_eq!(
        i.setup_experiment(None, env.start_time, env.stop_time),
        Status::Ok
    );
    set(&mut i);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

#[test]
fn interface_names_units_and_defaults() {
    let expect = [
        ("V_hub", "m/s"),
        ("z_hub", "m"),
        ("I_ref", "1"),
        ("seed", ""),
        ("T_record", "s"),
        ("dt_synthesis", "s"),
        ("wind_file", ""),
        ("v", "m/s"),
        ("dv_dt", "m/s2"),
        ("sigma_1", "m/s"),
        ("L_1", "m"),
    ];
    let vars = <Vars as VarTable>::variables();
    for (name, unit) in expect {
        let info = vars.iter().find(|i| i.name == name).expect(name);
        assert_eq!(info.unit, unit, "{name}");
    }
    let d = Vars::default();
    assert_eq!(
        (
            d.V_hub,
            d.z_hub,
            d.I_ref,
            d.seed,
            d.T_record,
            d.dt_synthesis
        ),
        (7.0, 36.6, 0.16, 1, 600.0, 0.05)
    );
    assert_eq!(d.wind_file, "");
    let m = model(|_| {});
    assert!((m.vars.sigma_1 - 1.736).abs() < 1e-12);
    assert!((m.vars.L_1 - 8.1 * 0.7 * 36.6).abs() < 1e-9);
}

#[test]
fn outputs_equal_the_record_at_every_communication_step() {
    let record = reference(1);
    for h in [0.01, 0.05, 0.37] {
        let mut i = initialized(env_with(None, Some(600.0)), |_| {});
        let mut y = [0.0; 2];
        assert_eq!(i.get_real(&[vr::v, vr::dv_dt], &mut y), Status::Ok);
        assert_eq!(y, [record.eval(0.0).0, record.eval(0.0).1], "at the start");
        let steps = (30.0 / h) as usize;
        for (t, v, dv) in run_instance(&mut i, h, steps) {
            let (rv, rdv) = record.eval(t);
            assert_eq!(v.to_bits(), rv.to_bits(), "h = {h}, t = {t}");
            assert_eq!(dv.to_bits(), rdv.to_bits(), "h = {h}, t = {t}");
        }
    }
    // A start time other than 0 starts the outputs there.
    let mut env = env_with(None, Some(100.0));
    env.start_time = 42.5;
    let mut i = initialized(env, |_| {});
    let mut y = [0.0; 2];
    assert_eq!(i.get_real(&[vr::v, vr::dv_dt], &mut y), Status::Ok);
    assert_eq!(y[0], record.eval(42.5).0);
    assert_eq!(i.do_step(42.5, 0.1), Status::Ok);
    assert_eq!(i.get_real(&[vr::v], &mut y[..1]), Status::Ok);
    assert_eq!(y[0], record.eval(42.6).0);
}

#[test]
fn same_seed_gives_the_same_series_and_seeds_differ() {
    let series = |seed: i32| {
        let mut i = initialized(env_with(None, None), |i| {
            assert_eq!(i.set_integer(&[vr::seed], &[seed]), Status::Ok);
        });
        run_instance(&mut i, 0.05, 2000)
            .into_iter()
            .map(|(_, v, dv)| (v.to_bits(), dv.to_bits()))
            .collect::<Vec<_>>()
    };
    let a = series(7);
    assert_eq!(a, series(7), "same seed, same bits");
    let b = series(8);
    let differing = a.iter().zip(&b).filter(|(x, y)| x.0 != y.0).count();
    assert!(differing > 1900, "seeds 7 and 8 too similar: {differing}");
    // The seed is the unsigned one of the synthesis: seed 7 is NtmParams seed 7.
    let record = reference(7);
    let mut i = initialized(env_with(None, None), |i| {
        assert_eq!(i.set_integer(&[vr::seed], &[7]), Status::Ok);
    });
    for (t, v, _) in run_instance(&mut i, 0.05, 200) {
        assert_eq!(v.to_bits(), record.eval(t).0.to_bits(), "t = {t}");
    }
}

#[test]
fn v_and_dv_dt_are_consistent() {
    // Central differences of the outputs at a fine communication step. v is
    // a cubic between the synthesis grid points (every 0.05 s): there the
    // central difference is exact up to h^2 v''' / 6 (v''' of a piece reaches
    // ~1e4 m/s^4 on this 20 Hz record: a few 1e-5); across a grid point,
    // where v is C1 but v'' jumps, its error is O(h |jump of v''|).
    let h = 1e-4;
    let dt = 0.05;
    let mut i = initialized(env_with(None, None), |_| {});
    let out = run_instance(&mut i, h, 30_000);
    let (mut worst_inside, mut worst_across): (f64, f64) = (0.0, 0.0);
    for w in out.windows(3) {
        let central = (w[2].1 - w[0].1) / (w[2].0 - w[0].0);
        let dv = w[1].2;
        let err = (dv - central).abs() / (1.0 + dv.abs());
        if (w[0].0 / dt).floor() == (w[2].0 / dt).floor() {
            worst_inside = worst_inside.max(err);
        } else {
            worst_across = worst_across.max(err);
        }
    }
    println!("central difference: {worst_inside:.2e} inside pieces, {worst_across:.2e} across grid points");
    assert!(
        worst_inside < 2e-4,
        "dv_dt vs central difference: {worst_inside}"
    );
    assert!(worst_across < 1e-2, "across grid points: {worst_across}");
    // And the trapezoid integral of dv_dt returns v.
    let integral: f64 = out.windows(2).map(|w| 0.5 * h * (w[0].2 + w[1].2)).sum();
    let dv_total = out[out.len() - 1].1 - out[0].1;
    assert!(
        (integral - dv_total).abs() < 1e-5,
        "{integral} vs {dv_total}"
    );
}

#[test]
fn plays_back_a_wind_file_resolved_against_the_resources() {
    let dir = TempDir::new("playback");
    let path = dir.write("wind.csv", WIND_CSV);
    let expected = wind_file::load_wind_file(&path).unwrap();
    let env = env_with(Some(dir.0.clone()), Some(3.0));
    let mut i = initialized(env.clone(), |i| {
        assert_eq!(i.set_string(&[vr::wind_file], &["wind.csv"]), Status::Ok);
    });
    let out = run_instance(&mut i, 0.01, 300);
    for (t, v, dv) in &out {
        let (rv, rdv) = expected.eval(*t);
        assert_eq!(
            (v.to_bits(), dv.to_bits()),
            (rv.to_bits(), rdv.to_bits()),
            "t = {t}"
        );
    }
    let (_, v_end, _) = out[out.len() - 1];
    assert!((v_end - 8.0).abs() < 1e-12);
    // Through the Model directly: an absolute path is used as it is, and
    // beyond the file the last speed is held with dv_dt = 0 (with a warning).
    let env = env_with(None, Some(10.0));
    let mut m = Wind::new(
        Vars {
            wind_file: path.display().to_string(),
            ..Vars::default()
        },
        &env,
    );
    let mut rep = SilentReport::default();
    m.initialize(&env, &mut rep).unwrap();
    assert_eq!((m.vars.v, m.vars.dv_dt), (6.0, 0.0));
    assert_eq!(rep.warnings.len(), 1, "{:?}", rep.warnings);
    assert!(rep.warnings[0].contains("held"), "{:?}", rep.warnings);
    m.do_step(0.0, 1.0, &mut rep).unwrap();
    assert_eq!(m.vars.v, expected.eval(1.0).0);
    m.do_step(1.0, 7.0, &mut rep).unwrap();
    assert_eq!((m.vars.v, m.vars.dv_dt), (8.0, 0.0));
    // The InflowWind format is picked by the extension.
    let wnd = dir.write(
        "hub.wnd",
        "! Time Wind Dir Vert Shear PLExp LinShear Gust\n0 5 0 0 0 0.2 0 0\n10 7 0 0 0 0.2 0 0\n",
    );
    let m = try_model(&env, |v| v.wind_file = wnd.display().to_string()).unwrap();
    assert_eq!(m.vars.v, 5.0);
}

#[test]
fn missing_or_malformed_files_are_refused_with_file_and_line() {
    let dir = TempDir::new("refused");
    let env = env_with(Some(dir.0.clone()), None);
    let refuse = |file: &str| try_model(&env, |v| v.wind_file = file.into()).unwrap_err();

    let e = refuse("absent.csv");
    assert!(
        e.contains("absent.csv") && e.contains("cannot read file"),
        "{e}"
    );
    assert!(
        e.contains(&dir.0.display().to_string()),
        "resolved path in {e}"
    );

    dir.write("bad.csv", "time,speed\n0,7\n1,fast\n2,8\n");
    let e = refuse("bad.csv");
    assert!(
        e.contains("bad.csv:3:") && e.contains("not a number"),
        "{e}"
    );

    dir.write("unsorted.csv", "0,7\n2,8\n1,9\n");
    let e = refuse("unsorted.csv");
    assert!(
        e.contains("unsorted.csv:3:") && e.contains("strictly increasing"),
        "{e}"
    );

    // A relative path without a resource location cannot be resolved.
    let e = try_model(&env_with(None, None), |v| v.wind_file = "wind.csv".into()).unwrap_err();
    assert!(e.contains("wind_file") && e.contains("relative"), "{e}");

    // Through the layer: exitInitializationMode fails and the instance is in Error.
    let mut i = instance(env.clone());
    assert_eq!(i.set_string(&[vr::wind_file], &["bad.csv"]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.machine_state(), MachineState::Error);
}

#[test]
fn invalid_parameters_are_refused_with_their_name() {
    type Mistake = (&'static str, fn(&mut Vars));
    let cases: [Mistake; 13] = [
        ("V_hub", |v| v.V_hub = 0.0),
        ("V_hub", |v| v.V_hub = -3.0),
        ("V_hub", |v| v.V_hub = f64::NAN),
        ("z_hub", |v| v.z_hub = 0.0),
        ("I_ref", |v| v.I_ref = -0.1),
        ("I_ref", |v| v.I_ref = f64::NAN),
        ("seed", |v| v.seed = -1),
        ("seed", |v| v.seed = i32::MIN),
        ("T_record", |v| v.T_record = 0.0),
        ("T_record", |v| v.T_record = -600.0),
        ("T_record", |v| v.T_record = f64::INFINITY),
        ("dt_synthesis", |v| v.dt_synthesis = 0.0),
        ("dt_synthesis", |v| {
            v.T_record = 1e9;
            v.dt_synthesis = 1e-3
        }),
    ];
    for (needle, f) in cases {
        let e = try_model(&Environment::default(), f).unwrap_err();
        assert!(e.contains(needle), "{needle}: {e}");
    }
    // Through the layer, a value out of the XML's range is refused when set
    // (the strict bounds included), and one the XML allows is accepted.
    let mut i = instance(Environment::default());
    for (r, bad) in [
        (vr::V_hub, 0.0),
        (vr::V_hub, f64::NAN),
        (vr::z_hub, 0.0),
        (vr::I_ref, -0.1),
        (vr::T_record, 0.0),
        (vr::T_record, f64::INFINITY),
        (vr::dt_synthesis, 0.0),
        (vr::rotor_diameter, -1.0),
    ] {
        assert_eq!(i.set_real(&[r], &[bad]), Status::Error, "vr {r} = {bad}");
    }
    assert_eq!(i.set_integer(&[vr::seed], &[-1]), Status::Error);
    assert_eq!(
        i.set_real(&[vr::I_ref, vr::rotor_diameter], &[0.0, 0.0]),
        Status::Ok
    );
    assert_eq!(i.set_integer(&[vr::seed], &[0]), Status::Ok);
    // Seed 0 and the largest Integer are valid.
    model(|v| v.seed = 0);
    model(|v| v.seed = i32::MAX);
    // I_ref = 0: a constant V_hub.
    let m = model(|v| v.I_ref = 0.0);
    assert_eq!((m.vars.v, m.vars.dv_dt), (7.0, 0.0));
}

#[test]
fn a_run_longer_than_the_record_warns_once() {
    let env = env_with(None, Some(1000.0));
    let mut m = Wind::new(Vars::default(), &env);
    let mut rep = SilentReport::default();
    m.initialize(&env, &mut rep).unwrap();
    m.initialize(&env, &mut rep).unwrap();
    assert_eq!(rep.warnings.len(), 1, "{:?}", rep.warnings);
    assert!(rep.warnings[0].contains("periodic"), "{:?}", rep.warnings);
    // The record does repeat with period T_record.
    m.do_step(0.0, 700.0, &mut rep).unwrap();
    assert_eq!(m.vars.v, reference(1).eval(100.0).0);
    // Through the layer the warning is the status of exitInitializationMode.
    let mut i = instance(env.clone());
    i.setup_experiment(None, 0.0, Some(1000.0));
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Warning);
    // Within the record: no warning.
    let mut rep = SilentReport::default();
    let env = env_with(None, Some(600.0));
    Wind::new(Vars::default(), &env)
        .initialize(&env, &mut rep)
        .unwrap();
    assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
}

#[test]
fn a_state_holds_no_record_and_a_played_wind_file_must_be_unchanged() {
    // (The round trip itself is tested for every FMU in crates/cosim/tests/every_fmu.rs.)
    let dir = TempDir::new("state");
    dir.write("wind.csv", WIND_CSV);
    for file in ["", "wind.csv"] {
        // (The file covers 3 s: no stop time, so no warning on holding its end.)
        let stop = file.is_empty().then_some(600.0);
        let env = env_with(Some(dir.0.clone()), stop);
        let mut i = initialized(env.clone(), |i| {
            assert_eq!(i.set_string(&[vr::wind_file], &[file]), Status::Ok);
            assert_eq!(i.set_integer(&[vr::seed], &[3]), Status::Ok);
        });
        run_instance(&mut i, 0.037, 40);
        let bytes = Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap());
        assert!(
            bytes.len() < 1000,
            "the state holds no record: {} bytes",
            bytes.len()
        );
        let a = run_instance(&mut i, 0.037, 60);
        // A fresh instance rebuilds the record from the restored variables.
        let mut fresh = instance(env.clone());
        let restored = fresh.deserialize(&bytes).unwrap();
        assert_eq!(fresh.set_fmu_state(&restored), Status::Ok);
        assert_eq!(
            run_instance(&mut fresh, 0.037, 60),
            a,
            "deserialized, file {file:?}"
        );
        if !file.is_empty() {
            // A wind file changed or gone since the state was saved is refused.
            dir.write("wind.csv", "0,5\n1,6\n");
            assert!(fresh.deserialize(&bytes).is_err(), "changed file");
            std::fs::remove_file(dir.0.join("wind.csv")).unwrap();
            assert!(fresh.deserialize(&bytes).is_err(), "missing file");
        }
    }
}

#[test]
fn a_restore_reports_why_the_record_cannot_be_rebuilt() {
    let dir = TempDir::new("load");
    let path = dir.write("wind.csv", WIND_CSV);
    let env = env_with(None, None);
    let i = initialized(env.clone(), |i| {
        let file = path.display().to_string();
        assert_eq!(i.set_string(&[vr::wind_file], &[file.as_str()]), Status::Ok);
    });
    let bytes = Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    std::fs::write(&path, "0,7\n1,x\n").unwrap();
    assert!(i.deserialize(&bytes).is_err());
    // The reason is the one of initialization: the layer restores the
    // variables and prepares the model from them.
    let e = TurbulentWind::default()
        .prepare(i.vars(), &env)
        .unwrap_err();
    assert!(e.contains("wind.csv:2:"), "{e}");
    // A file that still parses but holds other text is refused by its stamp.
    std::fs::write(&path, "0,5\n1,6\n").unwrap();
    let mut m = TurbulentWind::default();
    m.prepare(i.vars(), &env).unwrap();
    let e = m.set_state(i.vars(), i.model().state()).unwrap_err();
    assert!(
        e.contains("wind_file") && e.contains("has changed since the FMU state was saved"),
        "{e}"
    );
}

#[test]
fn cloning_shares_the_record() {
    let record = |m: &Wind| Arc::clone(&m.model.synthesis.as_ref().unwrap().1);
    let m = model(|_| {});
    let c = m.clone();
    assert!(Arc::ptr_eq(&record(&m), &record(&c)));
    // Re-initializing with unchanged parameters keeps the record too.
    let mut m2 = m.clone();
    m2.initialize(&Environment::default(), &mut SilentReport::default())
        .unwrap();
    assert!(Arc::ptr_eq(&record(&m), &record(&m2)));
    // And so does playing a file meanwhile, and a wind file's data is shared.
    let dir = TempDir::new("share");
    let path = dir.write("wind.csv", WIND_CSV);
    m2.vars.wind_file = path.display().to_string();
    m2.initialize(&Environment::default(), &mut SilentReport::default())
        .unwrap();
    let c2 = m2.clone();
    assert!(Arc::ptr_eq(
        m2.model.file.shared().unwrap(),
        c2.model.file.shared().unwrap()
    ));
    m2.vars.wind_file.clear();
    m2.initialize(&Environment::default(), &mut SilentReport::default())
        .unwrap();
    assert!(Arc::ptr_eq(&record(&m), &record(&m2)));
    assert!(m2.model.file.get().is_none());
}

#[test]
fn playing_a_wind_file_back_does_not_allocate() {
    // (The generated wind, at the start values, is tested through the C API for
    // every FMU in crates/cosim/tests/every_fmu.rs.)
    let dir = TempDir::new("alloc");
    let path = dir.write("wind.csv", WIND_CSV);
    let mut m = model(|v| v.wind_file = path.display().to_string());
    let mut rep = SilentReport::default();
    m.do_step(0.0, 0.01, &mut rep).unwrap();
    let before = fmu_export::testing::allocations();
    for k in 1..1000 {
        m.do_step(k as f64 * 0.01, 0.01, &mut rep).unwrap();
        m.update_outputs(&mut rep);
    }
    assert_eq!(
        fmu_export::testing::allocations(),
        before,
        "a step playing the file back allocated"
    );
}

#[test]
fn a_state_taken_after_an_invalid_parameter_in_initialization_mode_restores() {
    let mut i = instance(Environment::default());
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr::v], &mut out), Status::Ok);
    // At the XML's strict min 0 it is refused when set.
    assert_eq!(i.set_real(&[vr::V_hub], &[0.0]), Status::Error);
    // A record length the XML allows and the model refuses (too many points).
    assert_eq!(i.set_real(&[vr::T_record], &[1e9]), Status::Ok);
    let snap = i.get_fmu_state().unwrap();
    let restored = i
        .deserialize(&Instance::<TurbulentWind>::serialize(&snap))
        .expect("restores");
    assert_eq!(i.set_fmu_state(&restored), Status::Ok);
    assert_eq!(
        i.exit_initialization_mode(),
        Status::Error,
        "the record of too many points is refused"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_as_wind_file_fails_initialization_at_once() {
    let dir = TempDir::new("fifo");
    mkfifo(&dir.0.join("wind.csv"));
    let env = env_with(Some(dir.0.clone()), None);
    let (status, state) = within_10_s(move || {
        let mut i = instance(env);
        assert_eq!(i.set_string(&[vr::wind_file], &["wind.csv"]), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        (i.exit_initialization_mode(), i.machine_state())
    });
    assert_eq!((status, state), (Status::Error, MachineState::Error));
    let e = try_model(&env_with(Some(dir.0.clone()), None), |v| {
        v.wind_file = "wind.csv".into()
    })
    .unwrap_err();
    assert!(
        e.contains("wind_file refused") && e.contains("FIFO") && e.contains("wind.csv"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn devices_and_folders_as_wind_file_are_refused_unread() {
    for file in ["/dev/zero", "/dev/urandom", "/dev/null", "/"] {
        let e = within_10_s(move || {
            try_model(&Environment::default(), |v| v.wind_file = file.into()).unwrap_err()
        });
        assert!(e.contains("not a regular file"), "{file}: {e}");
    }
}

#[test]
fn a_wind_file_above_the_size_limit_is_refused() {
    let dir = TempDir::new("big");
    let f = std::fs::File::create(dir.0.join("big.csv")).unwrap();
    f.set_len(3 << 29).unwrap(); // 1.5 GiB, sparse
    drop(f);
    let env = env_with(Some(dir.0.clone()), None);
    let e = within_10_s(move || try_model(&env, |v| v.wind_file = "big.csv".into()).unwrap_err());
    assert!(
        e.contains("big.csv") && e.contains("above the limit of"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn etc_passwd_as_wind_file_is_not_quoted_in_the_error() {
    let Ok(text) = std::fs::read_to_string("/etc/passwd") else {
        return;
    };
    let e = try_model(&Environment::default(), |v| {
        v.wind_file = "/etc/passwd".into()
    })
    .unwrap_err();
    assert!(e.contains("/etc/passwd:1:"), "{e}");
    for line in text.lines().filter(|l| !l.is_empty()) {
        assert!(!e.contains(line), "{e:?} quotes {line:?}");
        let user = line.split(':').next().unwrap_or("");
        assert!(user.len() < 4 || !e.contains(&format!("{user}:")), "{e:?}");
    }
}

#[test]
fn a_huge_record_is_refused_or_an_error_never_an_abort() {
    // The audit's record: 1e6 s at 0.06 s (16.7 million points, 3.3 GB) was
    // accepted; it is above the documented cap now.
    let e = try_model(&Environment::default(), |v| {
        v.T_record = 1e6;
        v.dt_synthesis = 0.06;
    })
    .unwrap_err();
    assert!(
        e.contains("T_record") && e.contains("at most 4194304"),
        "{e}"
    );
    // Under the cap, on a host short of memory (every allocation above 16 MB
    // fails): fmi2Error with the reason, not an abort of the process.
    let mut i = instance(Environment::default());
    assert_eq!(
        i.set_real(&[vr::T_record, vr::dt_synthesis], &[1e5, 0.025]),
        Status::Ok
    );
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let status =
        fmu_export::testing::with_allocation_limit(16 << 20, || i.exit_initialization_mode());
    assert_eq!(status, Status::Error);
    assert_eq!(i.machine_state(), MachineState::Error);
    let e = fmu_export::testing::with_allocation_limit(16 << 20, || {
        try_model(&Environment::default(), |v| {
            v.T_record = 1e5;
            v.dt_synthesis = 0.025;
        })
        .unwrap_err()
    });
    assert!(
        e.contains("T_record = 100000 s")
            && e.contains("cannot allocate")
            && e.contains("out of memory"),
        "{e}"
    );
    // The same record builds when the memory is there.
    let m = try_model(&Environment::default(), |v| {
        v.T_record = 1e5;
        v.dt_synthesis = 0.025;
    })
    .unwrap();
    assert_eq!(m.model.record().unwrap().len(), 4_000_000);
}

#[test]
fn a_long_wind_file_is_an_error_when_memory_is_short() {
    let dir = TempDir::new("long");
    let text: String = (0..200_000).map(|k| format!("{k},7\n")).collect();
    dir.write("long.csv", &text);
    let env = env_with(Some(dir.0.clone()), None);
    let e = fmu_export::testing::with_allocation_limit(1 << 20, || {
        try_model(&env, |v| v.wind_file = "long.csv".into()).unwrap_err()
    });
    assert!(
        e.contains("long.csv") && e.contains("cannot allocate"),
        "{e}"
    );
    let m = try_model(&env, |v| v.wind_file = "long.csv".into()).unwrap();
    assert_eq!(m.model.record().unwrap().len(), 200_000);
}

/// Replaces every occurrence of `from` in the payload of `bytes` by `to` (of
/// the same length) and frames it again with a valid checksum, as a forger
/// would: the checksum has no key.
fn forge(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let payload = fmu_export::state::unframe(Vars::GUID, Vars::LAYOUT_HASH, bytes).unwrap();
    let mut p = payload.to_vec();
    edit(&mut p);
    fmu_export::state::frame(Vars::GUID, Vars::LAYOUT_HASH, &p)
}

fn replace_all(p: &mut [u8], from: &[u8], to: &[u8]) -> usize {
    assert_eq!(from.len(), to.len());
    let mut n = 0;
    let mut i = 0;
    while i + from.len() <= p.len() {
        if &p[i..i + from.len()] == from {
            p[i..i + from.len()].copy_from_slice(to);
            n += 1;
            i += from.len();
        } else {
            i += 1;
        }
    }
    n
}

/// A serialized state of a run playing back `dir/<name>`.
fn state_playing(dir: &TempDir, name: &str) -> Vec<u8> {
    dir.write(name, WIND_CSV);
    let mut i = initialized(env_with(Some(dir.0.clone()), None), |i| {
        assert_eq!(i.set_string(&[vr::wind_file], &[name]), Status::Ok);
    });
    run_instance(&mut i, 0.1, 5);
    Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap())
}

#[cfg(unix)]
#[test]
fn a_forged_state_naming_a_fifo_or_a_device_is_refused_at_once() {
    let dir = TempDir::new("forged");
    let bytes = state_playing(&dir, "windx.csv");
    mkfifo(&dir.0.join("fifox.csv"));
    for target in ["fifox.csv", "/dev/zero"] {
        let forged = forge(&bytes, |p| {
            assert_eq!(
                replace_all(p, b"windx.csv", target.as_bytes()),
                1,
                "the variable"
            );
        });
        let env = env_with(Some(dir.0.clone()), None);
        let refused = within_10_s(move || instance(env).deserialize(&forged).is_err());
        assert!(refused, "{target}");
    }
    // The reason is the check of initialization, which the restore runs.
    let v = Vars {
        wind_file: "/dev/zero".into(),
        ..Vars::default()
    };
    let e = TurbulentWind::default()
        .prepare(&v, &env_with(Some(dir.0.clone()), None))
        .unwrap_err();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file"),
        "{e}"
    );
    // The genuine state restores, in a fresh instance.
    assert!(instance(env_with(Some(dir.0.clone()), None))
        .deserialize(&bytes)
        .is_ok());
}

#[test]
fn a_restored_time_that_is_not_finite_is_refused() {
    let dir = TempDir::new("nan");
    let bytes = state_playing(&dir, "wind.csv");
    let fresh = instance(env_with(Some(dir.0.clone()), None));
    assert!(fresh.deserialize(&bytes).is_ok());
    // The layer's time is the payload's first number.
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        let forged = forge(&bytes, |p| p[..8].copy_from_slice(&bad.to_le_bytes()));
        assert!(fresh.deserialize(&forged).is_err(), "time {bad}");
    }
    // Restored synthesis parameters are checked as at initialization.
    let i = initialized(env_with(None, None), |i| {
        assert_eq!(i.set_real(&[vr::T_record], &[60.0]), Status::Ok);
    });
    let bytes = Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    let forged = forge(&bytes, |p| {
        assert_eq!(
            replace_all(p, &60f64.to_le_bytes(), &1e12f64.to_le_bytes()),
            1
        );
    });
    assert!(i.deserialize(&forged).is_err());
    let v = Vars {
        T_record: 1e12,
        ..Vars::default()
    };
    let e = TurbulentWind::default()
        .prepare(&v, &Environment::default())
        .unwrap_err();
    assert!(e.contains("too many"), "{e}");
}

#[test]
fn a_state_of_another_variable_layout_is_refused_with_the_reason() {
    let dir = TempDir::new("layout");
    let bytes = state_playing(&dir, "wind.csv");
    let payload = fmu_export::state::unframe(Vars::GUID, Vars::LAYOUT_HASH, &bytes).unwrap();
    let other = fmu_export::state::frame(Vars::GUID, Vars::LAYOUT_HASH ^ 1, payload);
    let fresh = instance(env_with(Some(dir.0.clone()), None));
    assert_eq!(fresh.deserialize(&other).err(), Some(Status::Error));
    let e = fmu_export::state::unframe(Vars::GUID, Vars::LAYOUT_HASH, &other).unwrap_err();
    assert_eq!(
        e,
        StateError::Layout(Vars::LAYOUT_HASH ^ 1, Vars::LAYOUT_HASH)
    );
    assert!(e.to_string().contains("another variable layout"), "{e}");
    assert_ne!(Vars::LAYOUT_HASH, 0, "generated from the modelDescription");
}

#[test]
fn a_state_past_initialization_with_invalid_parameters_is_refused() {
    let i = initialized(env_with(None, None), |i| {
        assert_eq!(i.set_real(&[vr::V_hub], &[7.25]), Status::Ok);
    });
    let bytes = Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    for bad in [0.0, -1.0, f64::NAN] {
        // V_hub is in the variables only: the record is rebuilt from them.
        let forged = forge(&bytes, |p| {
            let at = p
                .windows(8)
                .position(|w| w == 7.25f64.to_le_bytes())
                .unwrap();
            p[at..at + 8].copy_from_slice(&f64::to_le_bytes(bad));
        });
        assert_eq!(
            i.deserialize(&forged).err(),
            Some(Status::Error),
            "V_hub = {bad}"
        );
    }
}

#[test]
fn a_state_with_the_experiments_that_setup_accepts_restores() {
    // fmi2SetupExperiment accepts an infinite stopTime: its states restore.
    for stop in [None, Some(f64::INFINITY), Some(0.0), Some(1e3)] {
        let mut i = instance(Environment::default());
        assert_eq!(i.setup_experiment(Some(1e-4), 0.0, stop), Status::Ok);
        let bytes = Instance::<TurbulentWind>::serialize(&i.get_fmu_state().unwrap());
        assert!(i.deserialize(&bytes).is_ok(), "stop {stop:?}");
    }
}
