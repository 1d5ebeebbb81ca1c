//! Physics and layer tests of WindTurbine, run on the Rust model and on
//! `fmu_export::Instance` without FFI.

use super::*;
#[cfg(unix)]
use fmu_export::testing::mkfifo;
use fmu_export::testing::within_10_s;
use fmu_export::{Instance, Logger, MachineState, SilentReport, Standalone, Status, VarTable};
use std::f64::consts::PI;
use std::path::Path;

/// Counts this thread's allocations, to show that a step does not touch the heap.
#[global_allocator]
static GLOBAL: fmu_export::testing::CountingAlloc = fmu_export::testing::CountingAlloc;

use fmu_export::testing::TempDir;

const TABLE_NAME: &str = "Cp_Ct_Cq.CART_analytic.txt";

fn resources() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn shipped_table_text() -> String {
    std::fs::read_to_string(resources().join(TABLE_NAME)).unwrap()
}

fn env_with(resource_dir: Option<PathBuf>) -> Environment {
    Environment {
        instance_name: "test".into(),
        resource_dir,
        ..Environment::default()
    }
}

type Turbine = Standalone<WindTurbine>;

fn try_model(env: &Environment, f: impl FnOnce(&mut Vars)) -> Result<Turbine, String> {
    let mut v = Vars::default();
    f(&mut v);
    let mut m = Turbine::new(v, env);
    m.initialize(env, &mut SilentReport::default())?;
    Ok(m)
}

fn model(f: impl FnOnce(&mut Vars)) -> Turbine {
    try_model(&Environment::default(), f).expect("valid parameters")
}

/// Runs `t_end` seconds in communication steps `h` from the model's current time `t0`.
fn run(m: &mut Turbine, t0: f64, t_end: f64, h: f64, mut each: impl FnMut(f64, &Vars)) {
    let mut rep = SilentReport::default();
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = t0 + k as f64 * h;
        m.do_step(t, h, &mut rep).unwrap();
        each(t + h, m.vars());
    }
}

/// Aerodynamic torque written out from the paper (Sec. II, with 1/2 rho):
/// `T_a = 1/2 rho pi R^3 C_Q(lambda, beta) v^2`, independent of the FMU's rotor code.
fn t_aero(omega: f64, v: f64) -> f64 {
    let (rho, r) = (1.225, 21.65f64);
    0.5 * rho * PI * r.powi(3) * aero::cq(omega * r / v, 0.0) * v * v
}

fn isc_torque(omega: f64) -> f64 {
    aero::k_opt(1.225, 21.65) * omega * omega - 400.0 * omega
}

#[test]
fn start_values_are_the_cart_and_the_isc_point_at_7_mps() {
    let v = Vars::default();
    let omega_opt = 7.7 * 7.0 / 21.65;
    assert!(
        (v.T_g - isc_torque(omega_opt)).abs() < 0.01,
        "T_g start {}",
        v.T_g
    );
    assert_eq!(
        (v.R, v.rho, v.J_T, v.K_T, v.n_g, v.P_base),
        (21.65, 1.225, 3.9e5, 400.0, 43.165, 600e3)
    );
    let two = TwoMassParams::default();
    assert_eq!(
        (v.J_g, v.K_g, v.k_s, v.c_s),
        (two.j_g, two.k_g, two.k_s, two.c_s)
    );
    let m = model(|_| {});
    assert!(
        (m.vars.C_Pmax - 0.480_011_903).abs() < 1e-9,
        "{}",
        m.vars.C_Pmax
    );
    assert_eq!(m.vars.lambda_opt, 7.7);
    assert!((m.vars.K_opt - 9623.33).abs() < 0.01, "{}", m.vars.K_opt);
    assert_eq!(m.vars.omega_r, 2.0);
    assert_eq!(m.vars.omega_g, 2.0 * 43.165);
}

#[test]
fn steady_state_matches_an_independent_torque_balance() {
    for (wind, frac) in [(6.0, 0.8), (8.0, 0.9), (10.0, 0.7)] {
        let omega_of = |lambda: f64| lambda * wind / 21.65;
        let t_g = frac * isc_torque(omega_of(7.7));
        let balance = |w: f64| t_aero(w, wind) - 400.0 * w - t_g;
        // The stable root, right of the C_Q peak.
        let (lo, hi) = (omega_of(7.7), omega_of(14.0));
        assert!(balance(lo) > 0.0 && balance(hi) < 0.0, "no bracket");
        let omega_star = numerics::bisect(balance, lo, hi, 200);
        let mut m = model(|v| {
            v.v = wind;
            v.T_g = t_g;
            v.omega_r_start = omega_of(7.0);
            v.tolerance = 1e-8;
        });
        run(&mut m, 0.0, 300.0, 0.05, |_, v| assert!(v.omega_r >= 0.0));
        let v = &m.vars;
        assert!(
            (v.omega_r - omega_star).abs() < 1e-6 * omega_star,
            "v = {wind}: {} vs {omega_star}",
            v.omega_r
        );
        // The outputs are the balance's terms.
        assert!((v.T_a - (400.0 * v.omega_r + t_g)).abs() < 1e-4 * t_g);
        let p_formula = 0.5 * 1.225 * PI * 21.65f64.powi(2) * v.C_p * wind.powi(3);
        assert!((v.P_aero - p_formula).abs() < 1e-9 * p_formula);
        assert!((v.lambda - v.omega_r * 21.65 / wind).abs() < 1e-12);
        assert!((v.P_e - t_g * v.omega_r).abs() < 1e-9 * v.P_e);
        assert!((v.P_e_pu - v.P_e / 600e3).abs() < 1e-15);
        assert_eq!(v.shaft_torque, t_g);
        assert!((v.omega_g - 43.165 * v.omega_r).abs() < 1e-12);
    }
}

#[test]
fn the_isc_start_torque_settles_at_lambda_opt() {
    // Start values: constant T_g = ISC torque at 7 m/s, rotor from 2.0 rad/s.
    let mut m = model(|_| {});
    let mut prev = m.vars.omega_r;
    run(&mut m, 0.0, 120.0, 0.01, |t, v| {
        assert!(v.omega_r >= prev - 1e-12, "monotone approach, t = {t}");
        prev = v.omega_r;
    });
    // The linearised time constant J_T / (K_T + T_a / omega) is about 16 s.
    assert!(
        (m.vars.lambda - 7.7).abs() < 5e-3,
        "lambda {}",
        m.vars.lambda
    );
    run(&mut m, 120.0, 280.0, 0.1, |_, _| {});
    assert!(
        (m.vars.lambda - 7.7).abs() < 1e-5,
        "lambda {}",
        m.vars.lambda
    );
    assert!((m.vars.C_p - m.vars.C_Pmax).abs() < 1e-9);
    // A master closing the ISC loop T_g = K_opt omega^2 - K_T omega every step.
    for omega0 in [1.0, 4.0] {
        let mut m = model(|v| v.omega_r_start = omega0);
        let mut rep = SilentReport::default();
        for k in 0..6000 {
            m.vars.T_g = m.vars.K_opt * m.vars.omega_r.powi(2) - m.vars.K_T * m.vars.omega_r;
            m.do_step(k as f64 * 0.05, 0.05, &mut rep).unwrap();
        }
        assert!(
            (m.vars.lambda - 7.7).abs() < 1e-4,
            "from {omega0}: lambda {}",
            m.vars.lambda
        );
        assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
    }
}

#[test]
fn two_mass_with_a_stiff_shaft_follows_the_one_mass_model() {
    let setup = |v: &mut Vars| {
        v.T_g = 30e3;
        v.omega_r_start = 1.5;
        v.tolerance = 1e-8;
    };
    let mut one = model(setup);
    let mut two = model(|v| {
        setup(v);
        v.drive_train = 2;
        v.K_g = 0.05;
        v.k_s = 1e9;
        let p = TwoMassParams::from_one_mass(
            OneMassParams {
                j_t: v.J_T,
                k_t: v.K_T,
            },
            v.n_g,
            v.J_g,
            v.K_g,
            v.k_s,
            0.0,
        );
        // 70 % of critical damping of the (about 20 Hz) shaft mode.
        v.c_s = 2.0 * 0.7 * p.drive_train_mode() / (1.0 / p.j_r + 1.0 / (p.n_g * p.n_g * p.j_g));
    });
    let mut worst: f64 = 0.0;
    let mut rep = SilentReport::default();
    for k in 0..600 {
        let t = k as f64 * 0.05;
        one.do_step(t, 0.05, &mut rep).unwrap();
        two.do_step(t, 0.05, &mut rep).unwrap();
        worst = worst.max((one.vars.omega_r - two.vars.omega_r).abs() / one.vars.omega_r);
        assert!(
            (two.vars.omega_g / two.vars.n_g - two.vars.omega_r).abs() < 1e-4 * two.vars.omega_r
        );
    }
    assert!(
        one.vars.omega_r > 3.0,
        "the rotor accelerated: {}",
        one.vars.omega_r
    );
    assert!(worst < 1e-4, "max relative difference {worst}");
    assert!((one.vars.P_e - two.vars.P_e).abs() < 1e-3 * one.vars.P_e);
    // The shaft carries T_g plus the generator's friction and share of the rigid acceleration.
    let n2 = two.vars.n_g.powi(2);
    let accel = (one.vars.T_a - 400.0 * one.vars.omega_r - 30e3) / 3.9e5;
    let expected = 30e3 + n2 * 0.05 * one.vars.omega_r + n2 * 46.0 * accel;
    assert!(
        (two.vars.shaft_torque - expected).abs() < 1e-3 * expected,
        "{} vs {expected}",
        two.vars.shaft_torque
    );
}

#[test]
fn default_two_mass_starts_without_a_torsional_transient_and_settles() {
    let mut two = model(|v| v.drive_train = 2);
    let p = TwoMassParams::default();
    // The initial twist carries T_g plus the generator's share of the acceleration.
    let one = model(|_| {});
    let accel = (one.vars.T_a - 400.0 * 2.0 - one.vars.T_g) / 3.9e5;
    let expected = 43.165f64.powi(2) * 46.0 * accel + one.vars.T_g;
    assert!((two.vars.shaft_torque - expected).abs() < 1e-9 * expected);
    let mut worst_slip: f64 = 0.0;
    run(&mut two, 0.0, 120.0, 0.01, |_, v| {
        worst_slip = worst_slip.max((v.omega_g / p.n_g - v.omega_r).abs());
    });
    assert!(worst_slip < 1e-4, "shaft slip {worst_slip} rad/s");
    run(&mut two, 120.0, 280.0, 0.1, |_, _| {});
    assert!(
        (two.vars.lambda - 7.7).abs() < 1e-5,
        "lambda {}",
        two.vars.lambda
    );
}

#[test]
fn a_relative_table_path_is_resolved_against_the_resources_folder() {
    let env = env_with(Some(resources()));
    let m = try_model(&env, |v| v.cp_table = TABLE_NAME.into()).unwrap();
    // The table of the analytic surface: nearly the same peak.
    assert!(
        (m.vars.C_Pmax - 0.480_011_903).abs() < 1e-5,
        "{}",
        m.vars.C_Pmax
    );
    assert!(
        (m.vars.lambda_opt - 7.7).abs() < 0.02,
        "{}",
        m.vars.lambda_opt
    );
    assert!((m.vars.K_opt - 9623.33).abs() < 0.01 * 9623.33);
    // And nearly the same operating point as the built-in surface.
    let mut tab = m;
    let mut ana = model(|_| {});
    run(&mut tab, 0.0, 120.0, 0.05, |_, _| {});
    run(&mut ana, 0.0, 120.0, 0.05, |_, _| {});
    assert!((tab.vars.omega_r - ana.vars.omega_r).abs() < 1e-3 * ana.vars.omega_r);
    // Through the FMI layer: a String parameter set before initialization.
    let mut i = Instance::<WindTurbine>::new(
        env.clone(),
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    );
    assert_eq!(i.set_string(&[vr::cp_table], &[TABLE_NAME]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let mut out = [0.0];
    i.get_real(&[vr::C_Pmax], &mut out);
    assert_eq!(out[0], tab.vars.C_Pmax);
    // Without a resources folder a relative path is refused, naming the parameter.
    let e = try_model(&env_with(None), |v| v.cp_table = TABLE_NAME.into()).unwrap_err();
    assert!(e.contains("cp_table") && e.contains("relative"), "{e}");
    // An absolute path needs none.
    let abs = resources().join(TABLE_NAME);
    let m = try_model(&env_with(None), |v| v.cp_table = abs.display().to_string()).unwrap();
    assert_eq!(m.vars.C_Pmax, tab.vars.C_Pmax);
    // A missing file names the resolved path.
    let e = try_model(&env, |v| v.cp_table = "missing.txt".into()).unwrap_err();
    assert!(
        e.contains("missing.txt") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn a_malformed_table_is_refused_with_file_and_line() {
    let dir = TempDir::new("malformed");
    // Drop one value from the 14th C_P row (TSR 7.5): line 10 + 14 = 24.
    let text = shipped_table_text();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let row = 9 + 14;
    let cut = lines[row].trim_end().rfind(' ').unwrap();
    lines[row].truncate(cut);
    let path = dir.write("bad.txt", &lines.join("\n"));
    let env = env_with(Some(dir.0.clone()));
    let e = try_model(&env, |v| v.cp_table = "bad.txt".into()).unwrap_err();
    let at = format!("{}:{}: ", path.display(), row + 1);
    assert!(e.contains("cp_table") && e.contains(&at), "{e}");
    assert!(e.contains("has 19 values, expected 20"), "{e}");
    // Through the FMI layer the run is refused at fmi2ExitInitializationMode.
    let mut i = Instance::<WindTurbine>::new(
        env,
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    );
    i.set_string(&[vr::cp_table], &["bad.txt"]);
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.machine_state(), MachineState::Error);
}

#[test]
fn zero_wind_stops_the_rotor_with_one_warning_per_episode() {
    for drive_train in [1, 2] {
        let mut m = model(|v| {
            v.v = 0.0;
            v.drive_train = drive_train;
        });
        let mut rep = SilentReport::default();
        for k in 0..2000 {
            m.do_step(k as f64 * 0.05, 0.05, &mut rep).unwrap();
            let v = &m.vars;
            assert!(v.omega_r >= 0.0 && v.omega_g >= 0.0, "negative speed");
            for x in [
                v.omega_r,
                v.omega_g,
                v.T_a,
                v.lambda,
                v.C_p,
                v.P_aero,
                v.P_e,
                v.P_e_pu,
                v.shaft_torque,
            ] {
                assert!(x.is_finite(), "non-finite output at step {k}");
            }
        }
        assert!(
            m.vars.omega_r < 1e-12,
            "drive_train {drive_train}: held at standstill, {}",
            m.vars.omega_r
        );
        assert_eq!(m.vars.T_a, 0.0);
        assert!(m.vars.P_aero.abs() < 1e-9);
        let low = rep
            .warnings
            .iter()
            .filter(|w| w.contains("wind speed"))
            .count();
        let stall = rep
            .warnings
            .iter()
            .filter(|w| w.contains("stalled"))
            .count();
        assert_eq!((low, stall), (1, 1), "{:?}", rep.warnings);
    }
    // Episodes: a lull, wind, a second lull warn twice.
    let mut m = model(|_| {});
    let mut rep = SilentReport::default();
    for (k, wind) in [0.05, 0.05, 7.0, 7.0, -1.0, 0.1, 7.0]
        .into_iter()
        .enumerate()
    {
        m.vars.v = wind;
        m.do_step(k as f64 * 0.1, 0.1, &mut rep).unwrap();
        assert!(m.vars.lambda.is_finite() && m.vars.T_a.is_finite());
    }
    assert_eq!(rep.warnings.len(), 2, "{:?}", rep.warnings);
    assert!(
        rep.warnings[0].contains("v = 0.05 m/s"),
        "{}",
        rep.warnings[0]
    );
    assert!(
        rep.warnings[1].contains("v = -1 m/s"),
        "{}",
        rep.warnings[1]
    );
}

#[test]
fn the_rotor_speed_never_goes_negative() {
    // A braking torque far above the aerodynamic one, in wind and with a table.
    let env = env_with(Some(resources()));
    for (drive_train, table) in [(1, ""), (2, ""), (1, TABLE_NAME)] {
        let mut m = try_model(&env, |v| {
            v.T_g = 150e3;
            v.drive_train = drive_train;
            v.cp_table = table.into();
        })
        .unwrap();
        let mut rep = SilentReport::default();
        for k in 0..1000 {
            m.do_step(k as f64 * 0.02, 0.02, &mut rep).unwrap();
            assert!(m.vars.omega_r >= 0.0 && m.vars.omega_g >= 0.0);
        }
        assert!(m.vars.omega_r < 1e-12, "{}", m.vars.omega_r);
        // Standstill in wind: a finite starting torque, no NaN from lambda = 0.
        assert!(m.vars.T_a > 0.0 && m.vars.lambda < 1e-9 && m.vars.C_p.abs() < 1e-9);
        assert_eq!(rep.warnings.len(), 1, "{:?}", rep.warnings);
        assert!(rep.warnings[0].contains("stalled"));
        // Releasing the brake lets it start again.
        m.vars.T_g = 0.0;
        m.do_step(20.0, 1.0, &mut rep).unwrap();
        assert!(m.vars.omega_r > 0.0);
    }
}

#[test]
fn non_finite_inputs_are_refused_when_set_and_leave_the_state() {
    // Through the layer: refused by fmi2SetReal, the instance steps on.
    let mut i = instance(Environment::default());
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    let before = i.model().state();
    for (r, bad) in [
        (vr::v, f64::NAN),
        (vr::v, f64::INFINITY),
        (vr::T_g, f64::NEG_INFINITY),
        (vr::beta, f64::NAN),
    ] {
        assert_eq!(i.set_real(&[r], &[bad]), Status::Error, "vr {r} = {bad}");
        assert_eq!(i.machine_state(), MachineState::StepComplete);
        assert_eq!(i.model().state(), before);
    }
    let mut out = [0.0; 2];
    assert_eq!(i.get_real(&[vr::v, vr::T_g], &mut out), Status::Ok);
    assert_eq!(
        out,
        [7.0, Vars::default().T_g],
        "the inputs kept their values"
    );
    assert_eq!(i.do_step(0.1, 0.1), Status::Ok);
    // Without a master (Standalone checks at the step what the layer checks
    // when the value is set): an error, and the state left as it was.
    let mut m = model(|_| {});
    run(&mut m, 0.0, 0.1, 0.01, |_, _| {});
    let before = m.clone();
    for (name, set) in [
        ("v", (|v: &mut Vars| v.v = f64::NAN) as fn(&mut Vars)),
        ("v", |v| v.v = f64::INFINITY),
        ("T_g", |v| v.T_g = f64::NEG_INFINITY),
        ("beta", |v| v.beta = f64::NAN),
    ] {
        m = before.clone();
        set(&mut m.vars);
        let e = m
            .do_step(0.1, 0.01, &mut SilentReport::default())
            .unwrap_err();
        assert!(e.starts_with(&format!("{name} = ")), "{e}");
        assert_eq!(m.model.s, before.model.s);
        assert_eq!(m.vars.omega_r, before.vars.omega_r);
    }
    // Refused already at initialization.
    let e = try_model(&Environment::default(), |v| v.T_g = f64::NAN).unwrap_err();
    assert!(e.starts_with("T_g = NaN"), "{e}");
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    type Mistake = (&'static str, fn(&mut Vars));
    // The XML's ranges, as the layer words them; then the relations.
    let cases: [Mistake; 22] = [
        ("R = 0 ", |v| v.R = 0.0),
        ("R = NaN ", |v| v.R = f64::NAN),
        ("rho = -1.225 ", |v| v.rho = -1.225),
        ("J_T = 0 ", |v| v.J_T = 0.0),
        ("K_T = -1 ", |v| v.K_T = -1.0),
        ("K_T = NaN ", |v| v.K_T = f64::NAN),
        ("n_g = 0 ", |v| v.n_g = 0.0),
        ("omega_r_start = -0.1 ", |v| v.omega_r_start = -0.1),
        ("omega_r_start = inf ", |v| v.omega_r_start = f64::INFINITY),
        ("P_base = 0 ", |v| v.P_base = 0.0),
        ("drive_train = 3 ", |v| v.drive_train = 3),
        ("drive_train = 0 ", |v| v.drive_train = 0),
        ("J_g = 0 ", |v| v.J_g = 0.0),
        ("K_g = -1 ", |v| v.K_g = -1.0),
        ("k_s = 0 ", |v| v.k_s = 0.0),
        ("c_s = NaN ", |v| v.c_s = f64::NAN),
        ("eta_gen = 1.5 ", |v| v.eta_gen = 1.5),
        ("eta_gen = 0 ", |v| v.eta_gen = 0.0),
        ("tolerance = 0 ", |v| v.tolerance = 0.0),
        ("tolerance = 0.1 ", |v| v.tolerance = 0.1),
        ("J_r = J_T - n_g^2 J_g", |v| {
            v.drive_train = 2;
            v.J_g = 300.0
        }),
        ("K_r = K_T - n_g^2 K_g", |v| {
            v.drive_train = 2;
            v.K_g = 1.0
        }),
    ];
    for (needle, f) in cases {
        let e = try_model(&Environment::default(), f).unwrap_err();
        assert!(e.contains(needle), "{e} lacks {needle}");
    }
    // Through the layer the same values are refused when set, each with its
    // bound in the message; the bounds themselves where they are not strict.
    let mut i = instance(Environment::default());
    for (name, bad) in [
        ("R", 0.0),
        ("rho", f64::NAN),
        ("J_T", 0.0),
        ("K_T", -1.0),
        ("n_g", 0.0),
        ("omega_r_start", -0.1),
        ("P_base", 0.0),
        ("J_g", 0.0),
        ("K_g", f64::INFINITY),
        ("k_s", 0.0),
        ("c_s", -1.0),
        ("eta_gen", 0.0),
        ("tolerance", 0.1),
    ] {
        let info = Vars::variables().iter().find(|i| i.name == name).unwrap();
        assert_eq!(
            i.set_real(&[info.vr], &[bad]),
            Status::Error,
            "{name} = {bad}"
        );
        assert!(info.out_of_range(bad).is_some_and(|e| e.starts_with(name)));
    }
    assert_eq!(i.set_integer(&[vr::drive_train], &[3]), Status::Error);
    assert_eq!(
        i.set_real(
            &[vr::K_T, vr::omega_r_start, vr::K_g, vr::c_s, vr::eta_gen],
            &[0.0, 0.0, 0.0, 0.0, 1.0]
        ),
        Status::Ok
    );
    // The two-mass-only parameters are checked in the one-mass model too, but
    // their consistency with J_T and K_T only when they are used.
    assert!(try_model(&Environment::default(), |v| v.J_g = 300.0).is_ok());
}

#[test]
fn generator_efficiency_scales_the_delivered_power() {
    let m = model(|v| v.eta_gen = 0.95);
    assert!((m.vars.P_e - 0.95 * m.vars.T_g * m.vars.omega_r).abs() < 1e-9 * m.vars.P_e);
    assert_eq!(m.vars.P_e_pu, m.vars.P_e / 600e3);
}

fn instance(env: Environment) -> Instance<WindTurbine> {
    Instance::new(
        env,
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    )
}

#[test]
fn a_state_with_a_cp_table_file_needs_the_same_table() {
    // (The round trip itself is tested for every FMU in crates/cosim/tests/every_fmu.rs.)
    let dir = TempDir::new("state");
    dir.write(TABLE_NAME, &shipped_table_text());
    let mut i = instance(env_with(Some(dir.0.clone())));
    i.set_string(&[vr::cp_table], &[TABLE_NAME]);
    i.enter_initialization_mode();
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    for k in 0..37 {
        assert_eq!(i.do_step(k as f64 * 0.01, 0.01), Status::Ok);
    }
    let bytes = Instance::<WindTurbine>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    // A table changed on disk since the state was saved is refused.
    let changed = shipped_table_text().replacen("0.478982", "0.478983", 1);
    assert_ne!(changed, shipped_table_text());
    dir.write(TABLE_NAME, &changed);
    assert!(i.deserialize(&bytes).is_err());
    dir.write(TABLE_NAME, &shipped_table_text());
    assert!(i.deserialize(&bytes).is_ok());
}

#[test]
fn cloned_states_share_the_table() {
    let m = try_model(&env_with(Some(resources())), |v| {
        v.cp_table = TABLE_NAME.into()
    })
    .unwrap();
    let c = m.clone();
    let (a, b) = (
        m.model.table.shared().unwrap(),
        c.model.table.shared().unwrap(),
    );
    assert!(Arc::ptr_eq(a, b));
    let (CpSource::Table(x), CpSource::Table(y)) =
        (&m.model.rotor.cp_source, &c.model.rotor.cp_source)
    else {
        panic!("the rotor has no table")
    };
    assert!(Arc::ptr_eq(x, y) && Arc::ptr_eq(x, &a.table));
}

#[test]
fn a_step_with_a_cp_table_file_does_not_allocate() {
    // (The built-in surface, with either drive train, is tested through the C
    // API for every FMU in crates/cosim/tests/every_fmu.rs.)
    let env = env_with(Some(resources()));
    for drive_train in [1, 2] {
        let mut m = try_model(&env, |v| {
            v.drive_train = drive_train;
            v.cp_table = TABLE_NAME.into();
        })
        .unwrap();
        let mut rep = SilentReport::default();
        m.do_step(0.0, 0.01, &mut rep).unwrap();
        let before = fmu_export::testing::allocations();
        for k in 1..1000 {
            m.vars.v = 7.0 + (0.01 * k as f64).sin();
            m.do_step(k as f64 * 0.01, 0.01, &mut rep).unwrap();
            m.update_outputs(&mut rep);
        }
        assert_eq!(
            fmu_export::testing::allocations(),
            before,
            "a step with the table allocated (drive_train {drive_train})"
        );
    }
}

#[test]
fn state_machine_and_initial_unknowns() {
    let mut i = instance(Environment::default());
    let mut out = [0.0; 3];
    assert_eq!(i.get_real(&[vr::omega_r], &mut out[..1]), Status::Error);
    assert_eq!(i.setup_experiment(Some(1e-7), 0.0, Some(120.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(
        i.get_real(&[vr::C_Pmax, vr::K_opt, vr::omega_r], &mut out),
        Status::Ok
    );
    assert!((out[0] - 0.480_011_903).abs() < 1e-9 && (out[1] - 9623.33).abs() < 0.01);
    assert_eq!(out[2], 2.0);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.model().rtol, 1e-7, "the master's tolerance wins");
    assert_eq!(
        i.set_real(&[vr::J_T], &[1.0]),
        Status::Error,
        "fixed parameter"
    );
    assert_eq!(
        i.set_real(&[vr::omega_r], &[1.0]),
        Status::Error,
        "an output"
    );
    assert_eq!(i.set_real(&[vr::T_g], &[40e3]), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    // A lull gives fmi2Warning once, then Ok.
    i.set_real(&[vr::v], &[0.0]);
    assert_eq!(i.do_step(0.01, 0.01), Status::Warning);
    assert_eq!(i.do_step(0.02, 0.01), Status::Ok);
    // A NaN input is refused when set: fmi2Error, and the instance steps on.
    assert_eq!(i.set_real(&[vr::v], &[f64::NAN]), Status::Error);
    assert_eq!(i.do_step(0.03, 0.01), Status::Ok);
    assert_eq!(i.machine_state(), MachineState::StepComplete);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.vars(), &Vars::default());
}

#[test]
fn the_shipped_resource_is_the_tested_table() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(TABLE_NAME);
    assert_eq!(shipped_table_text(), std::fs::read_to_string(data).unwrap());
}

#[test]
fn a_state_taken_after_an_invalid_parameter_in_initialization_mode_restores() {
    // Outputs read in initialization mode build the rotor; a parameter then set to
    // an invalid value must not make the state taken afterwards unrestorable.
    let mut i = instance(Environment::default());
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr::omega_r], &mut out), Status::Ok);
    // At the XML's strict min 0 it is refused when set.
    assert_eq!(i.set_real(&[vr::R], &[0.0]), Status::Error);
    // Values the XML allows and the model refuses: no rotor inertia left.
    assert_eq!(i.set_integer(&[vr::drive_train], &[2]), Status::Ok);
    assert_eq!(i.set_real(&[vr::J_g], &[300.0]), Status::Ok);
    let snap = i.get_fmu_state().unwrap();
    let restored = i
        .deserialize(&Instance::<WindTurbine>::serialize(&snap))
        .expect("restores");
    assert_eq!(i.set_fmu_state(&restored), Status::Ok);
    assert_eq!(
        i.exit_initialization_mode(),
        Status::Error,
        "the generator inertia above J_T is refused"
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_as_cp_table_fails_initialization_at_once() {
    let dir = TempDir::new("fifo");
    let fifo = dir.0.join("Cp.txt");
    mkfifo(&fifo);
    let env = env_with(Some(dir.0.clone()));
    let (status, state) = within_10_s(move || {
        let mut i = instance(env);
        assert_eq!(i.set_string(&[vr::cp_table], &["Cp.txt"]), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        (i.exit_initialization_mode(), i.machine_state())
    });
    assert_eq!((status, state), (Status::Error, MachineState::Error));
    for table in ["Cp.txt", "/dev/zero", "/dev/urandom"] {
        let env = env_with(Some(dir.0.clone()));
        let e = within_10_s(move || try_model(&env, |v| v.cp_table = table.into()).unwrap_err());
        assert!(
            e.contains("parameter cp_table refused") && e.contains("not a regular file"),
            "{table}: {e}"
        );
    }
}

/// The payload of `bytes` edited and framed again with a valid checksum, as a
/// forger would: the checksum has no key.
fn forge(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let payload = fmu_export::state::unframe(Vars::GUID, Vars::LAYOUT_HASH, bytes).unwrap();
    let mut p = payload.to_vec();
    edit(&mut p);
    fmu_export::state::frame(Vars::GUID, Vars::LAYOUT_HASH, &p)
}

#[test]
fn restored_values_are_checked_as_at_initialization() {
    // rtol = 2e-5 from fmi2SetupExperiment: the payload holds it once, with
    // the experiment (the model derives its tolerance from it again).
    let mut i = instance(Environment::default());
    assert_eq!(i.setup_experiment(Some(2e-5), 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    let bytes = Instance::<WindTurbine>::serialize(&i.get_fmu_state().unwrap());
    let restored = i.deserialize(&bytes).unwrap();
    assert_eq!(restored_rtol(&mut i, &restored), 2e-5);
    let tol = 2e-5f64.to_le_bytes();
    assert_eq!(bytes.windows(8).filter(|w| *w == tol).count(), 1);
    // -1, 0 and NaN as fmi2SetupExperiment checks them, 0.5 as initialization.
    for bad in [-1.0, 0.0, f64::NAN, 0.5] {
        let forged = forge(&bytes, |p| {
            let at = p.windows(8).position(|w| w == tol).unwrap();
            p[at..at + 8].copy_from_slice(&f64::to_le_bytes(bad));
        });
        assert_eq!(
            i.deserialize(&forged).err(),
            Some(Status::Error),
            "rtol {bad}"
        );
    }
    let forged = forge(&bytes, |p| p[..8].copy_from_slice(&f64::NAN.to_le_bytes()));
    assert!(i.deserialize(&forged).is_err(), "time NaN");
    // The model's reasons.
    let env = Environment {
        tolerance: Some(-1.0),
        ..Environment::default()
    };
    let e = WindTurbine::default()
        .prepare(&Vars::default(), &env)
        .unwrap_err();
    assert!(e.contains("tolerance -1"), "{e}");
    let m = model(|_| {});
    for (edit, reason) in [
        (
            (|s: &mut State| s.y[0] = f64::NAN) as fn(&mut State),
            "non-finite",
        ),
        (|s| s.y[2] = f64::INFINITY, "non-finite"),
        (|s| s.y[0] = -1.0, "negative"),
        (|s| s.h_internal = f64::INFINITY, "step inf"),
        (|s| s.h_internal = -1.0, "step -1"),
    ] {
        let mut bad = m.model.state();
        edit(&mut bad);
        let mut fresh = WindTurbine::default();
        fresh.prepare(&m.vars, &m.env).unwrap();
        let e = fresh.set_state(&m.vars, bad).unwrap_err();
        assert!(e.contains(reason), "{e}");
    }
    let mut fresh = WindTurbine::default();
    fresh.prepare(&m.vars, &m.env).unwrap();
    assert_eq!(fresh.set_state(&m.vars, m.model.state()), Ok(()));
}

/// The integrator tolerance of the model in a restored state.
fn restored_rtol(
    i: &mut Instance<WindTurbine>,
    snap: &fmu_export::instance::Snapshot<WindTurbine>,
) -> f64 {
    assert_eq!(i.set_fmu_state(snap), Status::Ok);
    i.model().rtol
}

#[cfg(unix)]
#[test]
fn a_forged_state_naming_a_fifo_as_cp_table_is_refused_at_once() {
    let dir = TempDir::new("forged");
    dir.write("Cp.txt", &shipped_table_text());
    mkfifo(&dir.0.join("Fi.txt"));
    let env = env_with(Some(dir.0.clone()));
    let mut i = instance(env.clone());
    assert_eq!(i.set_string(&[vr::cp_table], &["Cp.txt"]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let bytes = Instance::<WindTurbine>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    let forged = forge(&bytes, |p| {
        let mut n = 0;
        while let Some(at) = p.windows(6).position(|w| w == b"Cp.txt") {
            p[at..at + 6].copy_from_slice(b"Fi.txt");
            n += 1;
        }
        assert_eq!(n, 1, "the variable");
    });
    let refused = within_10_s(move || instance(env).deserialize(&forged).is_err());
    assert!(refused);
}

#[test]
fn a_state_past_initialization_with_invalid_parameters_is_refused() {
    let mut i = instance(Environment::default());
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    let bytes = Instance::<WindTurbine>::serialize(&i.get_fmu_state().unwrap());
    assert!(i.deserialize(&bytes).is_ok());
    // The gearbox ratio is in the variables only: the rotor is rebuilt from them.
    let n_g = Vars::default().n_g.to_le_bytes();
    for bad in [0.0, -1.0, f64::NAN] {
        let forged = forge(&bytes, |p| {
            let at = p.windows(8).position(|w| w == n_g).unwrap();
            p[at..at + 8].copy_from_slice(&f64::to_le_bytes(bad));
        });
        assert_eq!(
            i.deserialize(&forged).err(),
            Some(Status::Error),
            "n_g = {bad}"
        );
    }
}
