//! Physics and layer tests of OmibUpfc, run on the Rust model without FFI.

use super::*;
use fmu_export::{Instance, Logger, SilentReport, Standalone, Status};
use std::f64::consts::PI;

fn model(f: impl FnOnce(&mut Vars)) -> Standalone<OmibUpfc> {
    let mut v = Vars::default();
    f(&mut v);
    let mut m = Standalone::<OmibUpfc>::new(v, &Environment::default());
    m.initialize(&Environment::default(), &mut SilentReport::default())
        .expect("valid parameters");
    m
}

fn run(m: &mut Standalone<OmibUpfc>, t_end: f64, h: f64, mut each: impl FnMut(f64, &Vars)) {
    let mut rep = SilentReport::default();
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        m.do_step(t, h, &mut rep).unwrap();
        each(t + h, m.vars());
    }
}

const P_MAX: f64 = 1.075 * 1.0 / 0.85;

#[test]
fn stable_equilibrium_is_asin_of_the_power_ratio() {
    let m = model(|_| {});
    let ds = (1.1f64 / P_MAX).asin();
    assert!((m.vars.delta_s - ds).abs() < 1e-15);
    assert!((m.vars.delta_s - 1.0547).abs() < 1e-4, "{}", m.vars.delta_s);
    assert!((m.vars.P_max - 1.2647).abs() < 1e-4);
    // Without feedback the unstable equilibrium is pi - delta_s.
    let m0 = model(|v| v.feedback = false);
    assert!((m0.vars.delta_u - (PI - ds)).abs() < 1e-9);
    // The PID law widens the stable region.
    assert!(m.vars.delta_u > m0.vars.delta_u);
}

/// Frequency and decay of a small oscillation against the linearised
/// J s^2 + c s + k with c = B + P K_De and k = P (cos ds + K_Pe).
fn check_small_signal(feedback: bool) {
    let mut m = model(|v| {
        v.feedback = feedback;
        v.K_Ie = 0.0;
        v.delta_start = (1.1f64 / P_MAX).asin() + 0.01;
    });
    let p = m.model.params.unwrap();
    let (j, c, k) = (p.j, p.total_damping(), p.synchronizing_coefficient());
    let sigma = c / (2.0 * j);
    let omega_d = (k / j - sigma * sigma).sqrt();
    let ds = p.delta_s;
    let (mut crossings, mut peaks) = (Vec::new(), Vec::new());
    let mut prev = (0.0, m.vars.delta - ds, m.vars.ddelta);
    run(&mut m, 3.0, 1e-4, |t, v| {
        let x = v.delta - ds;
        if prev.1 < -1e-12 && x >= 0.0 {
            crossings.push(prev.0 + (t - prev.0) * (-prev.1) / (x - prev.1));
        }
        if prev.2 > 0.0 && v.ddelta <= 0.0 {
            peaks.push(x);
        }
        prev = (t, x, v.ddelta);
    });
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let f_sim = 1.0 / period;
    let f_lin = omega_d / (2.0 * PI);
    assert!((f_sim - f_lin).abs() < 2e-3 * f_lin, "f {f_sim} vs {f_lin}");
    let decay = (peaks[0] / peaks[1]).ln() / period;
    assert!(
        (decay - sigma).abs() < 0.02 * sigma,
        "decay {decay} vs {sigma}"
    );
    if !feedback {
        assert!(
            (f_lin - 3.3).abs() < 0.05,
            "the uncontrolled mode is about 3.3 Hz: {f_lin}"
        );
    }
}

#[test]
fn small_signal_mode_without_feedback_matches_linearisation() {
    check_small_signal(false);
}

#[test]
fn small_signal_mode_with_pid_feedback_matches_linearisation() {
    check_small_signal(true);
}

/// The documentation's closed-loop poles at the default gains (K_Ie = 5 included):
/// −22.2 ± 25.4j and −3.85 1/s, the roots of
/// J s³ + (B + P_ec K_De) s² + P_ec (cos δs + K_Pe) s + P_ec K_Ie.
#[test]
fn documented_closed_loop_poles_at_the_default_gains() {
    let mut m = model(|v| v.delta_start = (1.1f64 / P_MAX).asin() + 1e-3);
    let p = m.model.params.unwrap();
    let coefficients = [
        p.j,
        p.total_damping(),
        p.synchronizing_coefficient(),
        p.p_max * p.k_ie,
    ];
    // |polynomial(root)| relative to the size of its terms at that root.
    let residual = |re: f64, im: f64| {
        let (mut a, mut b, mut size) = (0.0f64, 0.0f64, 0.0f64);
        for c in coefficients {
            (a, b) = (a * re - b * im + c, a * im + b * re);
            size = size * (re * re + im * im).sqrt() + c.abs();
        }
        (a * a + b * b).sqrt() / size
    };
    assert!(
        residual(-22.177, 25.407) < 1e-4,
        "{}",
        residual(-22.177, 25.407)
    );
    assert!(residual(-3.8507, 0.0) < 1e-4, "{}", residual(-3.8507, 0.0));
    let omega_n = (22.177f64.powi(2) + 25.407f64.powi(2)).sqrt();
    assert!((omega_n / (2.0 * PI) - 5.37).abs() < 0.005);
    // The nonlinear model from a small offset: once the oscillatory mode (22 1/s) has
    // died out, the deviation decays with the integral pole alone.
    let ds = p.delta_s;
    let mut samples = Vec::new();
    run(&mut m, 2.0, 1e-3, |t, v| {
        if (t - 1.5).abs() < 5e-4 || (t - 2.0).abs() < 5e-4 {
            samples.push(v.delta - ds);
        }
    });
    let decay = (samples[0] / samples[1]).ln() / 0.5;
    assert!((decay - 3.8507).abs() < 0.01, "integral pole {decay} 1/s");
}

#[test]
fn energy_function_is_non_increasing_under_pd_feedback() {
    let mut m = model(|v| {
        v.K_Ie = 0.0;
        v.delta_start = 2.2;
        v.ddelta_start = 3.0;
    });
    let mut h_prev = m.vars.H_total;
    let h0 = m.vars.H;
    run(&mut m, 5.0, 1e-3, |t, v| {
        assert!(
            v.H_total <= h_prev + 1e-9,
            "H_total rose at t = {t}: {} > {h_prev}",
            v.H_total
        );
        // dH/dt = -P_diss: the decrease equals the dissipated work.
        h_prev = v.H_total;
    });
    let p = m.model.params.unwrap();
    let initial_total = 0.5 * p.j * 9.0 + p.p_max * (p.delta_s.cos() - 2.2f64.cos())
        - p.p_mref * (2.2 - p.delta_s)
        + p.p_max * p.k_pe * (1.0 - (2.2 - p.delta_s).cos());
    assert!(
        ((initial_total - m.vars.H_total) - m.vars.W_diss).abs() < 1e-5 * m.vars.W_diss,
        "energy balance"
    );
    assert!(
        m.vars.H < 1e-6 * h0,
        "the Hamiltonian (14) decays to zero: {} of {h0}",
        m.vars.H
    );
}

#[test]
fn returns_to_delta_s_from_a_faulted_start() {
    let mut m = model(|_| {});
    let ds = m.vars.delta_s;
    run(&mut m, 10.0, 1e-2, |_, _| {});
    assert!(
        (m.vars.delta - ds).abs() < 1e-4,
        "delta {} vs {ds}",
        m.vars.delta
    );
    assert!(m.vars.ddelta.abs() < 1e-3);
    assert!(!m.vars.synchronism_lost);
    assert!(m.vars.dynamic_condition);
    // The integral action brings the steady-state UPFC power back to zero.
    assert!(m.vars.P_upfc.abs() < 1e-3, "P_upfc {}", m.vars.P_upfc);
}

#[test]
fn feedforward_cancels_a_varying_input() {
    let mut m = model(|v| {
        v.feedforward = true;
        v.delta_start = (1.1f64 / P_MAX).asin();
    });
    let mut rep = SilentReport::default();
    let ds = m.vars.delta_s;
    let h = 0.01;
    for k in 0..500 {
        let t = k as f64 * h;
        m.vars.P_m = 1.1 + 0.2 * (1.3 * t).sin();
        m.do_step(t, h, &mut rep).unwrap();
        assert!(
            (m.vars.delta - ds).abs() < 1e-9,
            "delta moved: {}",
            m.vars.delta - ds
        );
        assert!((m.vars.P_e - 1.1).abs() < 1e-8, "the bus sees P_mref");
        // The storage takes the wind's excess: P_gen = P_m, P_upfc = P_mref - P_m.
        let expected = 1.1 - m.vars.P_m;
        assert!(
            (m.vars.P_upfc - expected).abs() < 1e-9,
            "{} vs {expected}",
            m.vars.P_upfc
        );
    }
}

#[test]
fn outputs_follow_equation_10_and_13() {
    let mut m = model(|v| v.feedforward = true);
    m.vars.P_m = 0.9;
    run(&mut m, 0.3, 0.01, |_, _| {});
    let v = &m.vars;
    let (s, c) = v.delta.sin_cos();
    let ds = v.delta_s;
    let u1 = v.K_Pe * ds.cos() + v.K_De * s * v.ddelta + v.K_Ie * s * v.int_delta
        - (1.1 - 0.9) / P_MAX * s;
    let u2 = v.K_Pe * ds.sin() - v.K_De * c * v.ddelta - v.K_Ie * c * v.int_delta
        + (1.1 - 0.9) / P_MAX * c;
    assert!((v.u_e1 - u1).abs() < 1e-12 && (v.u_e2 - u2).abs() < 1e-12);
    let p_gen = P_MAX * ((1.0 + u1) * s - u2 * c);
    assert!((v.P_gen - p_gen).abs() < 1e-12);
    assert!((v.P_e - (v.P_gen + v.P_upfc)).abs() < 1e-12);
}

#[test]
fn power_balance_closes_over_a_transient() {
    // d/dt (J ddelta^2 / 2) = ddelta (P_m - P_gen) - B ddelta^2, and E_upfc is the
    // integral of P_upfc: both checked against a trapezoid on a fine grid.
    let mut m = model(|v| v.feedforward = true);
    m.vars.P_m = 1.0;
    let p = m.model.params.unwrap();
    let rate = |v: &Vars| v.ddelta * (v.P_m - v.P_gen) - p.b * v.ddelta.powi(2);
    m.update_outputs(&mut SilentReport::default());
    let mut prev = (rate(&m.vars), m.vars.P_upfc);
    let (mut work, mut e_upfc) = (0.0, 0.0);
    let ke0 = 0.5 * p.j * m.vars.ddelta.powi(2);
    let h = 1e-4;
    run(&mut m, 2.0, h, |_, v| {
        let now = (rate(v), v.P_upfc);
        work += 0.5 * h * (now.0 + prev.0);
        e_upfc += 0.5 * h * (now.1 + prev.1);
        prev = now;
    });
    let dke = 0.5 * p.j * m.vars.ddelta.powi(2) - ke0;
    let scale = work.abs().max(dke.abs()).max(1e-3);
    // Kinetic energy goes from 0 up and back: compare against the work over the run.
    assert!((dke - work).abs() < 1e-3 * scale + 1e-6, "{dke} vs {work}");
    assert!(
        (e_upfc - m.vars.E_upfc).abs() < 1e-4 * m.vars.E_upfc.abs().max(1e-3),
        "{e_upfc} vs {}",
        m.vars.E_upfc
    );
}

#[test]
fn stiff_gain_is_stable_and_accurate_at_every_communication_step() {
    let stiff = |v: &mut Vars| v.K_De = 1.0;
    let p = model(stiff).model.params.unwrap();
    let pole = p.total_damping() / p.j;
    assert!(
        (pole - 880.0).abs() < 5.0,
        "fast pole about 880 1/s: {pole}"
    );
    let mut reference = model(stiff);
    run(&mut reference, 4.0, 1e-4, |_, _| {});
    for h in [1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0] {
        let mut m = model(stiff);
        run(&mut m, 4.0, h, |_, v| {
            assert!(v.delta.is_finite() && v.ddelta.is_finite())
        });
        let err = (m.vars.delta - reference.vars.delta).abs();
        assert!(err < 1e-4, "h = {h}: delta differs by {err}");
    }
}

#[test]
fn invalid_parameters_are_refused_with_a_reason() {
    type Mistake = (&'static str, fn(&mut Vars));
    let cases: [Mistake; 6] = [
        ("H_inertia", |v| v.H_inertia = 0.0),
        ("H_inertia", |v| v.H_inertia = -1.0),
        ("no equilibrium", |v| v.P_mref = 1.3),
        ("x_L", |v| v.x_L = f64::NAN),
        ("K_De", |v| v.K_De = f64::NAN),
        ("tolerance", |v| v.tolerance = 0.0),
    ];
    for (needle, f) in cases {
        let mut v = Vars::default();
        f(&mut v);
        let mut m = Standalone::<OmibUpfc>::new(v, &Environment::default());
        let e = m
            .initialize(&Environment::default(), &mut SilentReport::default())
            .unwrap_err();
        assert!(e.contains(needle), "{e}");
    }
}

#[test]
fn non_finite_input_is_an_error_and_leaves_the_state() {
    let mut m = model(|_| {});
    run(&mut m, 0.1, 0.01, |_, _| {});
    let before = m.clone();
    for bad in [f64::NAN, f64::INFINITY] {
        m.vars.P_m = bad;
        assert!(m.do_step(0.1, 0.01, &mut SilentReport::default()).is_err());
        assert_eq!(m.model.s.y, before.model.s.y);
        assert_eq!(m.vars.delta, before.vars.delta);
    }
}

#[test]
fn a_fault_beyond_the_boundary_reports_loss_of_synchronism() {
    let mut m = model(|v| {
        v.feedback = false;
        v.delta_start = 2.5;
        v.ddelta_start = 5.0;
    });
    let mut rep = SilentReport::default();
    for k in 0..2000 {
        m.do_step(k as f64 * 0.01, 0.01, &mut rep).unwrap();
    }
    assert!(m.vars.synchronism_lost);
    assert_eq!(rep.warnings.len(), 1, "warned once: {:?}", rep.warnings);
    assert!(m.vars.delta.is_finite());
}

fn instance() -> Instance<OmibUpfc> {
    Instance::new(
        Environment::default(),
        Logger::new(None, "test", variables::LOG_CATEGORIES, false),
    )
}

#[test]
fn a_state_with_a_refused_tunable_value_still_restores() {
    // A master may set an infinite gain (tunable, within the XML's min 0); the
    // step refuses it, but a state taken meanwhile must restore, with the gains
    // that were last applied. NaN is refused when set.
    let mut i = instance();
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(i.set_real(&[vr::K_De], &[f64::NAN]), Status::Error);
    assert_eq!(i.set_real(&[vr::K_De], &[f64::INFINITY]), Status::Error);
    assert_eq!(i.set_real(&[vr::K_De], &[0.07]), Status::Ok);
    let snap = i.get_fmu_state().unwrap();
    let bytes = Instance::<OmibUpfc>::serialize(&snap);
    let restored = i.deserialize(&bytes).expect("restores");
    assert_eq!(i.set_fmu_state(&restored), Status::Ok);
    assert_eq!(i.do_step(0.01, 0.01), Status::Ok, "the new gain is used");
    let mut k = [0.0];
    assert_eq!(i.get_real(&[vr::K_De], &mut k), Status::Ok);
    assert_eq!(k[0], 0.07);
}

#[test]
fn a_state_taken_after_an_invalid_parameter_in_initialization_mode_restores() {
    // Found by the call_sequence fuzz target: outputs read in initialization mode,
    // then a fixed parameter set to an invalid value, then a state taken. A
    // negative inertia is refused when set (below the XML's min 0); zero is
    // accepted there and refused by the model.
    let mut i = instance();
    i.enter_initialization_mode();
    let mut out = [0.0];
    assert_eq!(i.get_real(&[vr::delta_s], &mut out), Status::Ok);
    assert_eq!(i.set_real(&[vr::H_inertia], &[-1.0]), Status::Error);
    assert_eq!(
        i.set_real(&[vr::H_inertia], &[0.0]),
        Status::Error,
        "H > 0 is strict"
    );
    // A value the XML allows and the model refuses (no equilibrium).
    assert_eq!(i.set_real(&[vr::P_mref], &[5.0]), Status::Ok);
    let snap = i.get_fmu_state().unwrap();
    let restored = i
        .deserialize(&Instance::<OmibUpfc>::serialize(&snap))
        .expect("restores");
    assert_eq!(i.set_fmu_state(&restored), Status::Ok);
    assert_eq!(
        i.exit_initialization_mode(),
        Status::Error,
        "the P_mref without an equilibrium is refused"
    );
}

#[test]
fn spectral_radius_bound_holds_and_is_not_loose() {
    // Eigenvalues of the (delta, delta', z) Jacobian at several angles, by the
    // companion matrix's characteristic polynomial solved numerically (bisection
    // on the modulus is not needed: compare against the largest |root| found by
    // Durand-Kerner).
    for (k_de, k_ie) in [(0.05, 5.0), (1.0, 5.0), (0.0, 0.0), (0.5, 50.0)] {
        let m = model(|v| {
            v.K_De = k_de;
            v.K_Ie = k_ie;
        });
        let p = m.model.params.unwrap();
        let bound = p.spectral_radius_bound();
        let mut worst: f64 = 0.0;
        for delta in [0.0, 0.5, p.delta_s, 2.0, 3.0] {
            let k = p.p_max * (delta.cos() + p.k_pe * (delta - p.delta_s).cos());
            let (a2, a1, a0) = (p.total_damping() / p.j, k / p.j, p.p_max * p.k_ie / p.j);
            // Durand-Kerner on x^3 + a2 x^2 + a1 x + a0.
            use std::f64::consts::PI;
            let mut r: Vec<(f64, f64)> = (0..3)
                .map(|i| {
                    let a = 0.4 + 2.0 * PI * i as f64 / 3.0;
                    (bound * a.cos(), bound * a.sin())
                })
                .collect();
            let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
            for _ in 0..500 {
                for i in 0..3 {
                    let x = r[i];
                    let x2 = mul(x, x);
                    let x3 = mul(x2, x);
                    let f = (
                        x3.0 + a2 * x2.0 + a1 * x.0 + a0,
                        x3.1 + a2 * x2.1 + a1 * x.1,
                    );
                    let mut d = (1.0, 0.0);
                    for (j, &y) in r.iter().enumerate() {
                        if j != i {
                            d = mul(d, (x.0 - y.0, x.1 - y.1));
                        }
                    }
                    let n = d.0 * d.0 + d.1 * d.1;
                    let q = ((f.0 * d.0 + f.1 * d.1) / n, (f.1 * d.0 - f.0 * d.1) / n);
                    r[i] = (x.0 - q.0, x.1 - q.1);
                }
            }
            for z in &r {
                worst = worst.max((z.0 * z.0 + z.1 * z.1).sqrt());
            }
        }
        assert!(
            worst <= bound * (1.0 + 1e-9),
            "|lambda| {worst} above the bound {bound}"
        );
        assert!(
            bound < 3.0 * worst.max(1e-3) + 1e-9,
            "bound {bound} loose against {worst}"
        );
    }
}

#[test]
fn analytic_jacobian_matches_central_differences() {
    use numerics::OdeSystem;
    for (feedback, feedforward) in [(true, true), (true, false), (false, true), (false, false)] {
        let mut m = model(|v| {
            v.feedback = feedback;
            v.feedforward = feedforward;
        });
        m.initialize(&Environment::default(), &mut SilentReport::default())
            .unwrap();
        let p = m.model.params.unwrap();
        for y in [
            [1.8, 0.3, -0.2, 0.1, 0.0, 0.0],
            [0.4, -2.0, 0.5, 0.0, 1.0, -1.0],
            [-0.7, 5.0, 0.05, 0.0, 0.0, 0.0],
        ] {
            let sys = SwingSystem::new(p, 0.9, y[0]);
            let mut f0 = [0.0; N_STATES];
            sys.rhs(0.0, &y, &mut f0);
            let mut jac = [[0.0; N_STATES]; N_STATES];
            sys.jacobian(0.0, &y, &f0, &mut jac);
            for j in 0..N_STATES {
                let h = 1e-6 * y[j].abs().max(1.0);
                let (mut yp, mut ym) = (y, y);
                yp[j] += h;
                ym[j] -= h;
                let (mut fp, mut fm) = ([0.0; N_STATES], [0.0; N_STATES]);
                sys.rhs(0.0, &yp, &mut fp);
                sys.rhs(0.0, &ym, &mut fm);
                for i in 0..N_STATES {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    let tol = 1e-6 * (1.0 + fd.abs());
                    assert!(
                        (jac[i][j] - fd).abs() <= tol,
                        "d f{i}/d y{j} at {y:?} (fb {feedback}, ff {feedforward}): {} vs {fd}",
                        jac[i][j]
                    );
                }
            }
        }
    }
}

#[test]
fn sin_cos_near_a_reference_matches_libm_to_rounding() {
    use swing::{sin_cos_near, AngleReference};
    let mut worst = 0.0f64;
    for a in [-3.0, -1.2, 0.0, 0.4, 1.05468, 1.8, 3.1] {
        let r = AngleReference::new(a);
        for k in -100..=100 {
            let x = a + 0.1 * k as f64 / 100.0;
            let (s, c) = sin_cos_near(x, &r);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        // Beyond the near range it is libm's own value.
        let x = a + 0.3;
        assert_eq!(sin_cos_near(x, &r), x.sin_cos());
    }
    assert!(worst < 5e-16, "worst deviation {worst:e}");
    let r = AngleReference::new(1.0);
    let (s, c) = sin_cos_near(f64::NAN, &r);
    assert!(s.is_nan() && c.is_nan());
}
