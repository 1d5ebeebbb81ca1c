//! FMU-level tests: the controller through the `fmu_export::Model` trait and
//! the `fmu_export::Instance` state machine (no FFI), against an in-test
//! one-mass turbine where a plant is needed.

use super::*;
use crate::control_laws::aero_torque;
use fmu_export::{Instance, Logger, MachineState, SilentReport, Standalone, Status, VarTable};
use numerics::{integrate, OdeSystem, Tolerances};

const RHO: f64 = 1.225;
const RADIUS: f64 = 21.65;
const LAMBDA_OPT: f64 = 7.7;
/// The WindTurbine FMU's CART values.
const J_T: f64 = 3.9e5;
const K_T: f64 = 400.0;

fn omega_opt(v: f64) -> f64 {
    LAMBDA_OPT * v / RADIUS
}

/// The in-test turbine, Eq. (1) `J_T dω/dt = T_a - K_T ω - T_g`, with the
/// built-in CART C_P curve at fine pitch and its inputs held over a step.
pub(crate) struct HeldTurbine {
    pub(crate) v: f64,
    pub(crate) t_g: f64,
}

impl OdeSystem<1> for HeldTurbine {
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        let omega = y[0];
        let cp = aero::cp(omega * RADIUS / self.v, 0.0);
        let t_a = aero_torque(RHO, RADIUS, cp, self.v, omega, 0.1);
        dy[0] = (t_a - K_T * omega - self.t_g) / J_T;
    }
}

fn model(f: impl FnOnce(&mut Vars)) -> Standalone<PowerFlowController> {
    let mut v = Vars::default();
    f(&mut v);
    let mut m = Standalone::<PowerFlowController>::new(v, &Environment::default());
    m.initialize(&Environment::default(), &mut SilentReport::default())
        .expect("valid parameters");
    m
}

type Pfc = Instance<PowerFlowController>;

fn instance() -> Pfc {
    Instance::new(
        Environment::default(),
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    )
}

/// An instance in StepComplete at t = 0 with the given Real parameters and
/// start inputs (and `law`).
fn started(law: i32, reals: &[(u32, f64)], omega: f64, v: f64) -> Pfc {
    started_with_adaptation(law, 2, reals, omega, v)
}

/// [`started`] with the `adaptation` law (1 = the paper's, 2 = robust).
fn started_with_adaptation(
    law: i32,
    adaptation: i32,
    reals: &[(u32, f64)],
    omega: f64,
    v: f64,
) -> Pfc {
    let mut i = instance();
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.set_integer(&[vr::law], &[law]), Status::Ok);
    assert_eq!(i.set_integer(&[vr::adaptation], &[adaptation]), Status::Ok);
    for (r, x) in reals {
        assert_eq!(i.set_real(&[*r], &[*x]), Status::Ok);
    }
    assert_eq!(
        i.set_real(&[vr::omega_r, vr::v_meas], &[omega, v]),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

/// What the master reads at one communication point.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    omega: f64,
    v: f64,
    t_g: f64,
    u: f64,
    omega_error: f64,
    domega_ref_dt: f64,
    j_t_hat: f64,
    k_t_hat: f64,
    k_opt: f64,
    saturated: bool,
}

fn read(i: &mut Pfc, t: f64, omega: f64, v: f64) -> Sample {
    let mut y = [0.0; 7];
    let s = i.get_real(
        &[
            vr::T_g,
            vr::u,
            vr::omega_error,
            vr::domega_ref_dt,
            vr::J_T_hat,
            vr::K_T_hat,
            vr::K_opt_used,
        ],
        &mut y,
    );
    assert_eq!(s, Status::Ok);
    let mut b = [false];
    assert_eq!(i.get_boolean(&[vr::saturated], &mut b), Status::Ok);
    Sample {
        t,
        omega,
        v,
        t_g: y[0],
        u: y[1],
        omega_error: y[2],
        domega_ref_dt: y[3],
        j_t_hat: y[4],
        k_t_hat: y[5],
        k_opt: y[6],
        saturated: b[0],
    }
}

/// Co-simulates the instance with the in-test turbine as a Jacobi master
/// would: at each communication point set the inputs, read the outputs,
/// then advance both sides with the other's values held. `before_step` may
/// change tunables at a communication point.
fn cosim(
    i: &mut Pfc,
    wind: &dyn Fn(f64) -> f64,
    omega_start: f64,
    t_end: f64,
    h: f64,
    before_step: &mut dyn FnMut(f64, &mut Pfc),
) -> Vec<Sample> {
    let mut omega = [omega_start];
    let mut h_plant = 0.0;
    let tol = Tolerances::new(1e-8, [1e-9]);
    let n = (t_end / h).round() as usize;
    let mut samples = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * h;
        let v = wind(t);
        assert_eq!(
            i.set_real(&[vr::omega_r, vr::v_meas], &[omega[0], v]),
            Status::Ok
        );
        let s = read(i, t, omega[0], v);
        samples.push(s);
        if k == n {
            break;
        }
        before_step(t, i);
        let plant = HeldTurbine { v, t_g: s.t_g };
        integrate(&plant, t, t + h, &mut omega, &tol, &mut h_plant).unwrap();
        assert_eq!(i.do_step(t, h), Status::Ok, "step at t = {t}");
    }
    samples
}

fn no_change(_: f64, _: &mut Pfc) {}

/// Wind 6 m/s, ramp at 0.1 m/s² to 9 m/s (t = 20 … 50 s), then 9 m/s.
fn ramp_wind(t: f64) -> f64 {
    6.0 + 0.1 * (t - 20.0).clamp(0.0, 30.0)
}

/// Two sinusoids about 7 m/s that never saturate the torque (see
/// closed_loop_tests::sinusoidal_wind).
fn sinusoidal_wind(t: f64) -> f64 {
    use std::f64::consts::PI;
    7.0 + 0.5 * (2.0 * PI * t / 15.0).sin() + 0.3 * (2.0 * PI * t / 37.0).sin()
}

fn max_abs_error(run: &[Sample]) -> f64 {
    run.iter().map(|s| s.omega_error.abs()).fold(0.0, f64::max)
}

#[test]
fn the_start_values_are_valid_and_those_of_the_test_turbine() {
    let p = Params::default();
    assert_eq!((p.J_T, p.K_T, p.T_g_max), (J_T, K_T, 162e3));
    // The inputs start on the 7 m/s optimum.
    let v = Vars::default();
    assert!((v.omega_r - omega_opt(7.0)).abs() < 1e-12);
    assert_eq!(v.v_meas, 7.0);
}

#[test]
fn the_public_variables_exist_with_their_causality_and_unit() {
    // The names users wire by.
    use fmu_export::Causality::*;
    let expect = [
        ("omega_r", Input, "rad/s"),
        ("v_meas", Input, "m/s"),
        ("law", Parameter, ""),
        ("K_D", Parameter, "N.m.s/rad"),
        ("gamma_1", Parameter, "kg.m2.s2/rad2"),
        ("gamma_2", Parameter, "N.m.s2/rad3"),
        ("tau_v", Parameter, "s"),
        ("tau_d", Parameter, "s"),
        ("T_g_max", Parameter, "N.m"),
        ("T_g", Output, "N.m"),
        ("omega_ref", Output, "rad/s"),
        ("domega_ref_dt", Output, "rad/s2"),
        ("v_hat", Output, "m/s"),
        ("J_T_hat", Output, "kg.m2"),
        ("K_T_hat", Output, "N.m.s/rad"),
        ("H", Output, "J"),
        ("dH_dt", Output, "W"),
        ("K_opt_used", CalculatedParameter, "N.m.s2/rad2"),
        ("beta", Output, "rad"),
        ("P_rated", Parameter, "W"),
        ("omega_rated", Parameter, "rad/s"),
        ("beta_min", Parameter, "rad"),
        ("beta_max", Parameter, "rad"),
        ("beta_rate_max", Parameter, "rad/s"),
    ];
    for (name, causality, unit) in expect {
        let info = Vars::variables()
            .iter()
            .find(|i| i.name == name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(info.causality, causality, "{name}");
        assert_eq!(info.unit, unit, "{name}");
    }
}

#[test]
fn isc_steady_state_torque_is_k_opt_omega_squared_minus_k_t_omega() {
    // The ISC loop's pole at 7 m/s is 3 K_opt ω / J_T ≈ 0.18 1/s: 150 s is
    // 27 time constants, what is left is integration error.
    for start in [0.8, 1.2] {
        let mut i = started(1, &[], start * omega_opt(7.0), 7.0);
        let run = cosim(
            &mut i,
            &|_| 7.0,
            start * omega_opt(7.0),
            150.0,
            0.05,
            &mut no_change,
        );
        let last = run.last().unwrap();
        let w = last.omega;
        let isc = last.k_opt * w * w - K_T * w;
        // u follows the input just set (direct feedthrough) exactly; T_g,
        // the actuator state, has converged onto it.
        assert!((last.u - isc).abs() < 1e-9 * isc, "u {} vs {isc}", last.u);
        assert!(
            (last.t_g - isc).abs() < 1e-6 * isc,
            "start {start}: T_g {} vs K_opt w^2 - K_T w = {isc}",
            last.t_g
        );
        let lambda = w * RADIUS / 7.0;
        assert!((lambda - LAMBDA_OPT).abs() < 1e-3, "lambda {lambda}");
        // Law 1 does not adapt.
        assert!(run.iter().all(|s| s.j_t_hat == J_T && s.k_t_hat == K_T));
    }
}

/// `u` against the HSSPFC law written out with the FMU's outputs.
fn hsspfc_u(s: &Sample, k_d: f64) -> f64 {
    let w = s.omega;
    s.k_opt * w * w - s.k_t_hat * w - s.j_t_hat * s.domega_ref_dt + k_d * s.omega_error
}

#[test]
fn a_law_change_to_2_gives_hsspfc_behaviour() {
    // ISC throughout the ramp (the baseline) ... The tracking bound below is
    // derived for the estimator of closed_loop_tests' ramp test, tau_v = 1 s.
    let w0 = omega_opt(6.0);
    let fast_estimator = [(vr::tau_v, 1.0)];
    let mut isc = started(1, &fast_estimator, w0, 6.0);
    let isc_run = cosim(&mut isc, &ramp_wind, w0, 80.0, 0.01, &mut no_change);
    let isc_error = max_abs_error(&isc_run);
    // ... against ISC until the ramp starts, then law 2 (tunable) from t = 20 s.
    // (The paper's adaptation law: the robust one's dead zone of 0.02 rad/s
    // would hold the estimates through this well-tracked ramp.)
    let mut switched = started_with_adaptation(1, 1, &fast_estimator, w0, 6.0);
    let mut switch = |t: f64, i: &mut Pfc| {
        if (t - 20.0).abs() < 1e-9 {
            assert_eq!(i.set_integer(&[vr::law], &[2]), Status::Ok);
        }
    };
    let run = cosim(&mut switched, &ramp_wind, w0, 80.0, 0.01, &mut switch);
    let (before, after): (Vec<Sample>, Vec<Sample>) = run.iter().partition(|s| s.t < 20.0 - 1e-9);
    // Before the switch it is ISC; after, u is the HSSPFC law.
    for s in &before {
        let isc_u = s.k_opt * s.omega * s.omega - K_T * s.omega;
        assert!((s.u - isc_u).abs() < 1e-9 * isc_u.abs().max(1.0));
    }
    for s in after.iter().skip(1) {
        let expected = hsspfc_u(s, 2.5e5);
        assert!(
            (s.u - expected).abs() < 1e-9 * expected.abs().max(1.0),
            "t = {}: u {} vs {expected}",
            s.t,
            s.u
        );
    }
    // Bumpless: T_g never jumps by more than the rate limit allows.
    for pair in run.windows(2) {
        assert!((pair[1].t_g - pair[0].t_g).abs() <= 100e3 * 0.01 * (1.0 + 1e-9));
    }
    // HSSPFC tracks the ramp (closed_loop_tests: < 0.02 rad/s), ISC lags
    // it by its 5.5 s pole; the estimates start to move only under law 2.
    let hss_error = max_abs_error(&after);
    eprintln!("ramp: max |e| after the switch {hss_error:.4} rad/s, ISC {isc_error:.4} rad/s");
    assert!(hss_error < 0.02, "HSSPFC max |e| = {hss_error}");
    assert!(
        isc_error > 5.0 * hss_error,
        "ISC {isc_error} vs {hss_error}"
    );
    assert!(before.iter().all(|s| s.j_t_hat == J_T));
    assert!(after.last().unwrap().j_t_hat != J_T);

    // A fresh instance at law 2 (the default) tracks the same way.
    let mut fresh = started(2, &fast_estimator, w0, 6.0);
    let run = cosim(&mut fresh, &ramp_wind, w0, 80.0, 0.01, &mut no_change);
    assert!(max_abs_error(&run) < 0.02);
}

#[test]
fn a_tunable_gain_change_takes_effect_at_the_next_step() {
    // (The paper's adaptation: the robust one's dead zone of 0.1 rad/s would
    // hold K_T_hat at this error.)
    let (w, v, h) = (omega_opt(7.0) + 0.1, 7.0, 0.01);
    let mut a = started_with_adaptation(2, 1, &[], w, v);
    let mut b = started_with_adaptation(2, 1, &[], w, v);
    for k in 0..50 {
        assert_eq!(a.do_step(k as f64 * h, h), Status::Ok);
        assert_eq!(b.do_step(k as f64 * h, h), Status::Ok);
    }
    let t = 50.0 * h;
    let sa = read(&mut a, t, w, v);
    let reference = *b.model().controller().unwrap();
    // The new gains are visible at once in the feedthrough output u ...
    assert_eq!(
        b.set_real(&[vr::K_D, vr::gamma_1, vr::gamma_2], &[5e5, 8e5, 400.0]),
        Status::Ok
    );
    let sb = read(&mut b, t, w, v);
    let du = sb.u - sa.u;
    assert!(
        (du - 2.5e5 * sa.omega_error).abs() < 1e-9 * du.abs(),
        "u moved by {du}, expected dK_D e = {}",
        2.5e5 * sa.omega_error
    );
    assert_eq!(sb.t_g, sa.t_g, "T_g is a state: no jump");
    // ... and the next step integrates with them, bit-exactly as the
    // controller stepped directly with the new gains.
    assert_eq!(a.do_step(t, h), Status::Ok);
    assert_eq!(b.do_step(t, h), Status::Ok);
    let mut direct = reference;
    direct
        .set_tunables(ControlLaw::AdaptiveHsspfc, 5e5, 8e5, 400.0)
        .unwrap();
    direct.step(t, h, w, v).unwrap();
    assert_eq!(b.model().controller().unwrap().state(), direct.state());
    let (na, nb) = (read(&mut a, t + h, w, v), read(&mut b, t + h, w, v));
    // (Constant wind: dω_ref/dt = 0, so J_T_hat does not move with either γ1.)
    assert!(
        nb.t_g != na.t_g && nb.k_t_hat != na.k_t_hat,
        "{na:?} {nb:?}"
    );
    assert_eq!(nb.j_t_hat, na.j_t_hat);
    // Fixed parameters cannot change after initialization.
    assert_eq!(b.set_real(&[vr::tau_v], &[2.0]), Status::Error);
    assert_eq!(b.set_real(&[vr::K_T], &[2.0]), Status::Error);
    assert_eq!(b.set_integer(&[vr::aero_torque_model], &[2]), Status::Error);
    // A tunable below the XML's minimum is refused when set and keeps its value.
    assert_eq!(b.set_real(&[vr::K_D], &[-1.0]), Status::Error);
    assert_eq!(b.vars().K_D, 5e5);
    // K_D > 0 is a strict bound of the XML: 0 is refused when set too, and
    // the controller steps on with the previous gain.
    let before = *b.model().controller().unwrap();
    assert_eq!(b.set_real(&[vr::K_D], &[0.0]), Status::Error);
    assert_eq!(b.vars().K_D, 5e5);
    assert_eq!(b.model().controller().unwrap().state(), before.state());
    assert_eq!(b.do_step(t + h, h), Status::Ok);
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    type Edit = fn(&mut Vars);
    let cases: [(&str, Edit); 17] = [
        ("law", |v| v.law = 5),
        ("adaptation", |v| v.adaptation = 3),
        ("beta_min", |v| v.beta_min = v.beta_max),
        ("tau_beta", |v| v.tau_beta = 0.0),
        ("torque_floor_fraction", |v| v.torque_floor_fraction = 1.0),
        ("P_rated", |v| v.P_rated = -1.0),
        ("law", |v| v.law = 0),
        ("aero_torque_model", |v| v.aero_torque_model = 5),
        ("tau_v", |v| v.tau_v = 0.0),
        ("tau_v", |v| v.tau_v = -1.0),
        ("tau_v", |v| v.tau_v = f64::NAN),
        ("K_D", |v| v.K_D = f64::NAN),
        ("rho", |v| v.rho = f64::NAN),
        ("tolerance", |v| v.tolerance = 0.0),
        ("C_p_max", |v| v.C_p_max = 0.7),
        ("J_T_hat", |v| v.J_T_hat_start = 1e7),
        ("omega_r", |v| v.omega_r = f64::NAN),
    ];
    for (needle, edit) in cases {
        let mut v = Vars::default();
        edit(&mut v);
        let mut m = Standalone::<PowerFlowController>::new(v.clone(), &Environment::default());
        let e = m
            .initialize(&Environment::default(), &mut SilentReport::default())
            .unwrap_err();
        assert!(e.contains(needle), "{needle}: {e}");
        assert!(m.model.controller().is_none());
    }
    // Through the state machine: a law outside the XML's [1, 4] is refused when
    // set; a value the model refuses makes exit refuse, the instance in Error.
    let mut i = instance();
    i.enter_initialization_mode();
    assert_eq!(i.set_integer(&[vr::law], &[5]), Status::Error);
    assert_eq!(i.vars().law, Vars::default().law);
    assert_eq!(
        i.set_real(&[vr::tau_beta], &[0.0]),
        Status::Error,
        "tau_beta > 0 is strict"
    );
    assert_eq!(
        i.set_real(&[vr::beta_min], &[Vars::default().beta_max]),
        Status::Ok
    );
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr::T_g], &mut out), Status::Error);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.machine_state(), MachineState::Error);
}

#[test]
fn non_finite_input_is_an_error_and_leaves_the_state() {
    let mut m = model(|v| v.omega_r += 0.1);
    let mut rep = SilentReport::default();
    for k in 0..10 {
        m.do_step(k as f64 * 0.01, 0.01, &mut rep).unwrap();
    }
    let before = m.clone();
    type Edit = fn(&mut Vars);
    let cases: [(&str, Edit); 3] = [
        ("omega_r", |v| v.omega_r = f64::NAN),
        ("v_meas", |v| v.v_meas = f64::INFINITY),
        ("v_meas", |v| v.v_meas = f64::NAN),
    ];
    for (needle, edit) in cases {
        let mut m = before.clone();
        edit(m.vars_mut());
        let e = m.do_step(0.1, 0.01, &mut rep).unwrap_err();
        assert!(e.contains(needle), "{e}");
        let (c, c0) = (
            m.model.controller().unwrap(),
            before.model.controller().unwrap(),
        );
        assert_eq!(c.state(), c0.state());
        assert_eq!(c.time(), c0.time());
        assert_eq!(m.vars().T_g, before.vars().T_g);
    }
    // Through the state machine.
    let mut i = started(2, &[], omega_opt(7.0), 7.0);
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(i.set_real(&[vr::omega_r], &[f64::NAN]), Status::Error);
    assert_eq!(i.time(), 0.01);
    assert_eq!(
        i.do_step(0.01, 0.01),
        Status::Ok,
        "the refused input was not taken"
    );
}

/// A deterministic input history.
fn inputs_at(t: f64) -> (f64, f64) {
    (
        2.45 + 0.1 * (0.7 * t).sin(),
        7.0 + 0.8 * (0.4 * t).sin() + 0.3 * (1.9 * t).cos(),
    )
}

#[test]
fn closed_loop_at_1_ms_and_100_ms_communication_steps_agree() {
    // closed_loop_tests::closed_loop_result_at_1_ms_and_100_ms_communication_steps_agree
    // justifies the bounds: the hold delays each side by h/2 = 50 ms on
    // average, |Δω| ≈ 0.05 s × 0.09 rad/s² ≈ 5e-3 rad/s and
    // |ΔT_g| ≈ 0.05 s × 30 kN.m/s ≈ 1.5 kN.m; bounds twice that,
    // |Δω| < 0.01 rad/s and |ΔT_g| < 2 % of T_g_max.
    let w0 = omega_opt(7.0);
    let v0 = sinusoidal_wind(0.0);
    let mut fine_i = started(2, &[], w0, v0);
    let fine = cosim(
        &mut fine_i,
        &sinusoidal_wind,
        w0,
        120.0,
        0.001,
        &mut no_change,
    );
    let mut coarse_i = started(2, &[], w0, v0);
    let coarse = cosim(
        &mut coarse_i,
        &sinusoidal_wind,
        w0,
        120.0,
        0.1,
        &mut no_change,
    );
    let (mut d_omega, mut d_tg) = (0.0f64, 0.0f64);
    for c in &coarse {
        let f = &fine[(c.t / 0.001).round() as usize];
        assert!((f.t - c.t).abs() < 1e-9 && (f.v - c.v).abs() < 1e-12);
        d_omega = d_omega.max((f.omega - c.omega).abs());
        d_tg = d_tg.max((f.t_g - c.t_g).abs());
    }
    eprintln!("FMU 1 ms vs 100 ms: max |d omega| {d_omega:.2e} rad/s, max |d T_g| {d_tg:.1} N.m");
    assert!(fine.iter().chain(&coarse).all(|s| !s.saturated));
    assert!(d_omega < 0.01, "omega differs by {d_omega} rad/s");
    assert!(d_tg < 0.02 * 162e3, "T_g differs by {d_tg} N.m");
}

/// `(output index, dependency indices)` from the XML's `<Outputs>`.
fn declared_dependencies() -> Vec<(usize, Vec<usize>)> {
    let xml = include_str!("../../../modelDescription/PowerFlowController.xml");
    let outputs = xml.split("<Outputs>").nth(1).unwrap();
    let outputs = outputs.split("</Outputs>").next().unwrap();
    outputs
        .split("<Unknown ")
        .skip(1)
        .map(|u| {
            let attr = |name: &str| {
                let s = u.split(&format!("{name}=\"")).nth(1).unwrap();
                s.split('"').next().unwrap().to_owned()
            };
            let deps = attr("dependencies")
                .split_whitespace()
                .map(|d| d.parse().unwrap())
                .collect();
            (attr("index").parse().unwrap(), deps)
        })
        .collect()
}

#[test]
fn declared_output_dependencies_are_honest() {
    // Between steps, an output declared without a dependency on an input must
    // not move when that input changes; a declared one moves with it here
    // (mid-transient, adaptation running; dH_dt's v_meas dependency exists
    // only with consistent_reference = false, so that case runs too).
    let vars = Vars::variables();
    let inputs = [(1usize, vr::omega_r), (2, vr::v_meas)];
    for consistent in [true, false] {
        let mut i = instance();
        i.enter_initialization_mode();
        i.set_boolean(&[vr::consistent_reference], &[consistent]);
        i.set_real(&[vr::omega_r], &[omega_opt(7.0) + 0.1]);
        i.exit_initialization_mode();
        for k in 0..20 {
            let (_, v) = inputs_at(k as f64 * 0.05);
            i.set_real(&[vr::v_meas], &[v]);
            assert_eq!(i.do_step(k as f64 * 0.05, 0.05), Status::Ok);
        }
        let snapshot = i.get_fmu_state().unwrap();
        for (out_index, deps) in declared_dependencies() {
            let info = &vars[out_index - 1];
            let value = |i: &mut Pfc| -> f64 {
                if info.ty == fmu_export::VarType::Boolean {
                    let mut b = [false];
                    i.get_boolean(&[info.vr], &mut b);
                    b[0] as u8 as f64
                } else {
                    let mut y = [0.0];
                    i.get_real(&[info.vr], &mut y);
                    y[0]
                }
            };
            for (in_index, in_vr) in inputs {
                i.set_fmu_state(&snapshot);
                let base = value(&mut i);
                let mut x = [0.0];
                i.get_real(&[in_vr], &mut x);
                i.set_real(&[in_vr], &[x[0] * 1.05]);
                let moved = value(&mut i) != base;
                let declared = deps.contains(&in_index);
                if !declared {
                    assert!(!moved, "{} moved with input {in_index}", info.name);
                } else if info.ty != fmu_export::VarType::Boolean
                    && !(info.name == "dH_dt" && in_index == 2 && consistent)
                {
                    assert!(
                        moved,
                        "{} declared on input {in_index} but did not move",
                        info.name
                    );
                }
            }
        }
    }
}

#[test]
fn initialization_mode_outputs_follow_the_start_inputs() {
    let mut i = instance();
    i.enter_initialization_mode();
    let mut y = [0.0; 3];
    assert_eq!(
        i.get_real(&[vr::T_g, vr::omega_ref, vr::K_opt_used], &mut y),
        Status::Ok
    );
    let t_g_7 = y[0];
    assert!((y[1] - omega_opt(7.0)).abs() < 1e-12);
    assert!((y[2] - 9623.328263101264).abs() < 1e-6, "K_opt {}", y[2]);
    // A different start wind and speed give a different initial equilibrium.
    i.set_real(&[vr::omega_r, vr::v_meas], &[omega_opt(8.0), 8.0]);
    i.get_real(&[vr::T_g, vr::omega_ref, vr::K_opt_used], &mut y);
    assert!(y[0] > t_g_7);
    assert!((y[1] - omega_opt(8.0)).abs() < 1e-12);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let mut b = [true];
    i.get_boolean(&[vr::saturated], &mut b);
    assert!(!b[0]);
    // Reset really restores the start values.
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.vars(), &Vars::default());
    assert!(i.model().controller().is_none());
}

#[test]
fn a_state_taken_after_an_invalid_parameter_in_initialization_mode_restores() {
    let mut i = instance();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr::T_g], &mut out), Status::Ok);
    assert_eq!(i.set_real(&[vr::tau_v], &[-1.0]), Status::Error);
    assert_eq!(
        i.set_real(&[vr::beta_min], &[Vars::default().beta_max]),
        Status::Ok
    );
    let snap = i.get_fmu_state().unwrap();
    let restored = i
        .deserialize(&Instance::<PowerFlowController>::serialize(&snap))
        .expect("restores");
    assert_eq!(i.set_fmu_state(&restored), Status::Ok);
    assert_eq!(
        i.exit_initialization_mode(),
        Status::Error,
        "beta_min = beta_max is refused"
    );
}
