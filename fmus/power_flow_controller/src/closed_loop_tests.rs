//! Closed-loop tests: the controller against a one-mass test turbine,
//! Eq. (1) `J_T dω/dt = T_a - K_T ω - T_g`, co-simulated as an FMI master
//! would (Jacobi, both sides hold their inputs over a communication step).

use crate::control_laws::aero_torque;
use crate::controller::{AeroTorqueModel, ControlLaw, Controller, ControllerOutputs};
use crate::params::{check, default_power_coefficient};
use crate::Params;
use numerics::{integrate, OdeSystem, Tolerances};

const RHO: f64 = 1.225;
const RADIUS: f64 = 21.65;
const LAMBDA_OPT: f64 = aero::LAMBDA_OPT;
const J_T: f64 = 3.9e5;
const K_T: f64 = 400.0;

/// The test turbine's C_P(λ): the built-in CART surface at fine pitch
/// (peak 0.480 at λ = 7.7).
fn test_cp(lambda: f64) -> f64 {
    aero::cp(lambda, 0.0)
}

/// How the test turbine makes its aerodynamic torque.
#[derive(Clone, Copy)]
enum PlantAero {
    /// `T_a = K_opt ω²`, exactly the controller's `M ω²` of model 1.
    OptimalCurve { k_opt: f64 },
    /// `T_a = ½ ρ π R² C_P(λ) v³ / ω` with [`test_cp`].
    CpCurve,
}

#[derive(Clone, Copy)]
struct Turbine {
    j_t: f64,
    k_t: f64,
    aero: PlantAero,
}

impl Turbine {
    fn matched() -> Self {
        Self {
            j_t: J_T,
            k_t: K_T,
            aero: PlantAero::OptimalCurve {
                k_opt: aero::optimal_mode_gain(RHO, RADIUS, aero::cp_max(), LAMBDA_OPT),
            },
        }
    }
    fn with_cp_curve() -> Self {
        Self {
            j_t: J_T,
            k_t: K_T,
            aero: PlantAero::CpCurve,
        }
    }
    fn aero_torque(&self, omega: f64, v: f64) -> f64 {
        match self.aero {
            PlantAero::OptimalCurve { k_opt } => k_opt * omega * omega,
            PlantAero::CpCurve => {
                aero_torque(RHO, RADIUS, test_cp(omega * RADIUS / v), v, omega, 0.1)
            }
        }
    }
}

/// The turbine with its inputs held over a communication step.
struct HeldTurbine {
    turbine: Turbine,
    v: f64,
    t_g: f64,
}

impl OdeSystem<1> for HeldTurbine {
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        let tb = &self.turbine;
        dy[0] = (tb.aero_torque(y[0], self.v) - tb.k_t * y[0] - self.t_g) / tb.j_t;
    }
}

/// One communication point.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    omega: f64,
    v: f64,
    out: ControllerOutputs,
}

impl Sample {
    fn lambda(&self) -> f64 {
        self.omega * RADIUS / self.v
    }
}

/// Co-simulates `t_end` seconds at communication step `h`; one sample per
/// communication point including both ends.
fn simulate(
    params: Params,
    turbine: Turbine,
    wind: &dyn Fn(f64) -> f64,
    omega_start: f64,
    t_end: f64,
    h: f64,
) -> Vec<Sample> {
    let mut controller = Controller::new(params, omega_start, wind(0.0)).expect("valid parameters");
    let mut omega = [omega_start];
    let mut h_plant = 0.0;
    let tol = Tolerances::new(1e-8, [1e-9]);
    let n = (t_end / h).round() as usize;
    let mut samples = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * h;
        let v = wind(t);
        controller.set_inputs(omega[0], v);
        let out = controller.outputs();
        samples.push(Sample {
            t,
            omega: omega[0],
            v,
            out,
        });
        if k == n {
            break;
        }
        let plant = HeldTurbine {
            turbine,
            v,
            t_g: out.t_g,
        };
        let before = (omega[0], h_plant);
        if let Err(e) = integrate(&plant, t, t + h, &mut omega, &tol, &mut h_plant) {
            panic!("{e} {before:?} v {v} tg {}", out.t_g);
        }
        controller.step(t, h, samples[k].omega, v).unwrap();
    }
    samples
}

/// The paper's controller as printed (Sec. III): its adaptation laws without
/// the robust modifications, the torque clamped at 0 only, and rated power
/// and speed out of reach, so that the tests of the paper's equations see
/// none of the operating-region limits; wide estimate bounds ([0.2, 5] J_T,
/// [0, 10] K_T) so that the convergence tests can start far off.
fn paper_literal() -> Params {
    Params {
        adaptation: crate::controller::AdaptationLaw::Paper.code(),
        braking_limits: false,
        P_rated: 1e12,
        omega_rated: 1e3,
        J_T_hat_min: 0.2 * J_T,
        J_T_hat_max: 5.0 * J_T,
        K_T_hat_min: 0.0,
        K_T_hat_max: 10.0 * K_T,
        ..Params::default()
    }
}

fn omega_opt(v: f64) -> f64 {
    LAMBDA_OPT * v / RADIUS
}

#[test]
fn isc_steady_state_at_constant_wind_sits_on_the_cp_peak() {
    // The ISC loop's pole at 7 m/s is 3 K_opt ω / J_T ≈ 0.18 1/s (5.5 s):
    // 150 s is 27 time constants, so what is left is integration error.
    let params = Params {
        law: ControlLaw::IndirectSpeedControl.code(),
        ..paper_literal()
    };
    for start in [0.7, 1.3] {
        let run = simulate(
            params,
            Turbine::with_cp_curve(),
            &|_| 7.0,
            start * omega_opt(7.0),
            150.0,
            0.01,
        );
        let last = run.last().unwrap();
        assert!(
            (last.lambda() - LAMBDA_OPT).abs() < 1e-3,
            "start {start}: lambda = {}",
            last.lambda()
        );
    }
}

/// Wind 6 m/s, ramp at 0.1 m/s² to 9 m/s (t = 20 … 50 s), then 9 m/s.
fn ramp_wind(t: f64) -> f64 {
    6.0 + 0.1 * (t - 20.0).clamp(0.0, 30.0)
}

fn max_abs_error(run: &[Sample]) -> f64 {
    run.iter()
        .map(|s| s.out.omega_error.abs())
        .fold(0.0, f64::max)
}

#[test]
fn hsspfc_tracks_the_reference_through_a_wind_ramp() {
    // Plant with a real C_P curve, controller with its default M ω² = K_opt ω²
    // (model 1). During the ramp ω_ref follows the estimate, which lags the
    // wind by τ_v + τ_d = 1.25 s, i.e. 0.125 m/s at 0.1 m/s². The rotor then
    // runs at λ ≈ 7.7 (1 - 0.125/7.5) ≈ 7.57, where T_a exceeds K_opt ω² by
    // about 3 (Δλ/λ) + (C_P curvature) ≈ 5 %, some 3 kN.m at 8 m/s: the
    // tracking loop holds that with e ≈ 3e3 / K_D = 0.012 rad/s. Bound: 0.02
    // rad/s (under 1 % of ω), with margin for the filter start-up transients.
    // (The lag, hence the error, scales with τ_v + τ_d: this derivation uses
    // τ_v = 1 s; the default 4 s gives about 3.4 times more.)
    let params = Params {
        tau_v: 1.0,
        ..paper_literal()
    };
    let run = simulate(
        params,
        Turbine::with_cp_curve(),
        &ramp_wind,
        omega_opt(6.0),
        80.0,
        0.01,
    );
    let hss_error = max_abs_error(&run);
    assert!(
        hss_error < 0.02,
        "HSSPFC max |omega - omega_ref| = {hss_error} rad/s"
    );
    // At the end (constant 9 m/s for 30 s) the rotor is back on the peak.
    let last = run.last().unwrap();
    assert!(
        (last.lambda() - LAMBDA_OPT).abs() < 0.02,
        "final lambda = {}",
        last.lambda()
    );

    // ISC, the baseline, on the same ramp: its 5.5 s pole lags the ramp by
    // up to 5.5 s × dω_ref/dt = 5.5 × 0.036 ≈ 0.2 rad/s (measured 0.15).
    let isc = Params {
        law: ControlLaw::IndirectSpeedControl.code(),
        tau_v: 1.0,
        ..paper_literal()
    };
    let isc_run = simulate(
        isc,
        Turbine::with_cp_curve(),
        &ramp_wind,
        omega_opt(6.0),
        80.0,
        0.01,
    );
    let isc_error = max_abs_error(&isc_run);
    eprintln!("ramp: max |e| HSSPFC {hss_error:.4} rad/s, ISC {isc_error:.4} rad/s");
    assert!(
        isc_error > 5.0 * hss_error,
        "ISC {isc_error} vs HSSPFC {hss_error}"
    );
}

/// H along a free response from a speed error at constant wind.
#[derive(Debug)]
struct FreeResponseCheck {
    /// Worst rise of H over one step, relative to H(0).
    worst_rise: f64,
    /// Worst relative gap between dH/dt (finite difference of H) and
    /// -K_D e², where |e| is at least 5 % of e(0) (near e = 0 the ratio of
    /// two vanishing numbers means nothing).
    worst_passivity_gap: f64,
    /// Relative gap between H(end) - H(0) and ∫ -K_D e² dt.
    integrated_passivity_gap: f64,
    /// Worst relative gap between the output dH/dt and the finite difference.
    worst_output_gap: f64,
}

fn free_response_hamiltonian(params: Params, turbine: Turbine) -> FreeResponseCheck {
    let (v, h, e0) = (7.0, 0.001, 0.2);
    let run = simulate(params, turbine, &|_| v, omega_opt(v) + e0, 15.0, h);
    let h0 = run[0].out.hamiltonian;
    assert!(h0 > 0.0);
    let mut check = FreeResponseCheck {
        worst_rise: 0.0,
        worst_passivity_gap: 0.0,
        integrated_passivity_gap: 0.0,
        worst_output_gap: 0.0,
    };
    let mut dissipated = 0.0;
    for pair in run.windows(2) {
        let (a, b) = (&pair[0].out, &pair[1].out);
        let fd = (b.hamiltonian - a.hamiltonian) / h;
        let mid_passivity = 0.5 * (a.passivity_rate + b.passivity_rate);
        let mid_output = 0.5 * (a.hamiltonian_rate + b.hamiltonian_rate);
        dissipated += mid_passivity * h;
        check.worst_rise = check.worst_rise.max((b.hamiltonian - a.hamiltonian) / h0);
        if a.omega_error.abs() > 0.05 * e0 {
            check.worst_passivity_gap = check
                .worst_passivity_gap
                .max((fd - mid_passivity).abs() / mid_passivity.abs());
            check.worst_output_gap = check
                .worst_output_gap
                .max((fd - mid_output).abs() / mid_output.abs());
        }
    }
    let last = run.last().unwrap();
    check.integrated_passivity_gap =
        ((last.out.hamiltonian - h0) - dissipated).abs() / dissipated.abs();
    // The fast part of the error dies out; what is left is the slow mode in
    // which K̂_T (moved by ≈ γ2 ω ∫e dt ≈ -170 N.m.s/rad during the transient)
    // returns at ≈ γ2 ω²/K_D ≈ 1/200 s, holding e ≈ K̃_T ω / K_D ≈ -1.5e-3.
    assert!(
        last.out.omega_error.abs() < 0.02 * e0,
        "e = {}",
        last.out.omega_error
    );
    assert!(
        last.out.hamiltonian < 0.05 * h0,
        "H did not decay: {} of {h0}",
        last.out.hamiltonian
    );
    check
}

#[test]
fn hamiltonian_is_non_increasing_and_dh_dt_is_minus_kd_e_squared() {
    // Exact parameters, T_a = the controller's M ω², e(0) = 0.2 rad/s.
    // Tolerances:
    // - H may rise by at most 1e-9 H(0) in a step (integration error only).
    // - dH/dt = -K_D e² + e (u - T_g): the actuator lag leaves
    //   u - T_g ≈ τ_g du/dt with du/dt ≈ (2 K_opt ω + K_D) de/dt, i.e. a
    //   relative gap τ_g (2 K_opt ω + K_D) / J_T ≈ 0.05 × 2.9e5 / 3.9e5 ≈ 4 %
    //   (it adds dissipation: e de/dt < 0). Bound 6 %, pointwise while
    //   |e| > 5 % of e(0), and for the integral over the whole response.
    // - The output dH/dt against the finite difference of H: 1 ms steps,
    //   trapezoidal comparison; bound 1 %.
    let cases = [
        (
            "model 1, plant T_a = K_opt w^2",
            paper_literal(),
            Turbine::matched(),
        ),
        (
            // The controller's C_P curve, default_power_coefficient, is test_cp.
            "model 2, plant T_a from the same C_P curve",
            Params {
                aero_torque_model: AeroTorqueModel::WindEstimate.code(),
                ..paper_literal()
            },
            Turbine::with_cp_curve(),
        ),
    ];
    for (name, params, turbine) in cases {
        let c = free_response_hamiltonian(params, turbine);
        eprintln!("{name}: {c:?}");
        assert!(
            c.worst_rise <= 1e-9,
            "{name}: H rose by {} H(0) in one step",
            c.worst_rise
        );
        assert!(
            c.worst_passivity_gap < 0.06,
            "{name}: dH/dt vs -K_D e^2: {}",
            c.worst_passivity_gap
        );
        assert!(
            c.integrated_passivity_gap < 0.06,
            "{name}: integrated: {}",
            c.integrated_passivity_gap
        );
        assert!(
            c.worst_output_gap < 0.01,
            "{name}: output dH/dt vs finite difference {}",
            c.worst_output_gap
        );
    }
}

/// Persistently exciting wind: two sinusoids about 7 m/s, gentle enough
/// that the torque never saturates (peak J_T dω_ref/dt ≈ 36 kN.m, below the
/// ≈ 44 kN.m aerodynamic torque at the lowest wind), since the freeze during
/// saturation leaves an error transient that the adaptation misreads.
fn sinusoidal_wind(t: f64) -> f64 {
    use std::f64::consts::PI;
    7.0 + 0.5 * (2.0 * PI * t / 15.0).sin() + 0.3 * (2.0 * PI * t / 37.0).sin()
}

#[test]
fn estimates_converge_to_the_true_values_under_persistent_excitation() {
    // Plant T_a = K_opt ω² (the controller's M ω²), so J_T, K_T are the only
    // unknowns; start 50 % low on J_T and 3× high on K_T. Expected rates:
    // K̃ decays at γ2 ω²/K_D ≈ 1/57 s; J̃ at γ1 <(dω_ref/dt)²>/K_D with
    // <(dω_ref/dt)²> ≈ 1.6e-3 rad²/s⁴ here, ≈ 1/400 s (measured ≈ 1/250 s):
    // 1200 s leaves under 2 % of J̃(0), the bound. K_T's whole effect is
    // K_T ω ≈ 1.0 kN.m, so small torque residuals (actuator lag, hold) move
    // K̂_T by several %: bound 10 %.
    // (Derived for τ_v = 1 s: a slower estimator smooths dω_ref/dt and with it
    // the excitation of J̃.)
    let params = Params {
        J_T_hat_start: 0.5 * J_T,
        K_T_hat_start: 3.0 * K_T,
        tau_v: 1.0,
        ..paper_literal()
    };
    let run = simulate(
        params,
        Turbine::matched(),
        &sinusoidal_wind,
        omega_opt(7.0),
        1200.0,
        0.1,
    );
    assert!(
        run.iter().all(|s| !s.out.saturated),
        "the excitation must not saturate the torque"
    );
    for s in run.iter().step_by(2000) {
        let o = s.out;
        eprintln!(
            "t = {:6.0}: J_hat/J = {:.4}, K_hat/K = {:.4}, H = {:.1}",
            s.t,
            o.j_t_hat / J_T,
            o.k_t_hat / K_T,
            o.hamiltonian
        );
    }
    let last = run.last().unwrap().out;
    let j_error = (last.j_t_hat / J_T - 1.0).abs();
    assert!(j_error < 0.02, "J_hat/J = {}", last.j_t_hat / J_T);
    assert!(
        (last.k_t_hat / K_T - 1.0).abs() < 0.10,
        "K_hat/K = {}",
        last.k_t_hat / K_T
    );
    // H (which holds the estimate errors) fell by two orders of magnitude.
    assert!(last.hamiltonian < 1e-2 * run[0].out.hamiltonian);

    // With ω_ref built from v̂ itself (not the filter's low-pass state) the
    // fed-forward dω_ref/dt lags the reference by τ_d, and J_hat is biased
    // (measured ≈ +5 % and still drifting at 1200 s).
    let literal = Params {
        consistent_reference: false,
        ..params
    };
    let run = simulate(
        literal,
        Turbine::matched(),
        &sinusoidal_wind,
        omega_opt(7.0),
        1200.0,
        0.1,
    );
    let literal_j_error = (run.last().unwrap().out.j_t_hat / J_T - 1.0).abs();
    eprintln!("J_hat error: consistent reference {j_error:.4}, literal v_hat reference {literal_j_error:.4}");
    assert!(literal_j_error > 3.0 * j_error);
}

#[test]
fn estimates_stay_bounded_and_frozen_while_the_torque_saturates() {
    // (Derived for τ_v = 1 s: a slower estimator smooths dω_ref/dt and with it
    // the excitation of J̃.)
    let params = Params {
        J_T_hat_start: 0.5 * J_T,
        K_T_hat_start: 3.0 * K_T,
        tau_v: 1.0,
        ..paper_literal()
    };
    let p = params;

    // 1) Steady 20 m/s with the rotor on the optimal λ: K_opt ω² ≈ 490 kN.m ≫
    // T_g_max, so u > T_g_max throughout and the rotor runs away (there is no
    // pitch control here) while the speed error grows to several rad/s. The
    // estimates, wrong from the start, must not move at all, and T_g stays at
    // the limit.
    let run = simulate(
        params,
        Turbine::with_cp_curve(),
        &|_| 20.0,
        omega_opt(20.0),
        60.0,
        0.01,
    );
    for s in &run {
        let o = &s.out;
        assert!(o.saturated && o.u > p.T_g_max, "t = {}: u = {}", s.t, o.u);
        assert_eq!(o.j_t_hat, p.J_T_hat_start);
        assert_eq!(o.k_t_hat, p.K_T_hat_start);
        assert_eq!(o.t_g, p.T_g_max);
    }
    let last = run.last().unwrap();
    eprintln!(
        "saturation at 20 m/s: omega 60 s {:.2} rad/s, e {:.2} rad/s",
        last.omega, last.out.omega_error
    );
    assert!(
        last.out.omega_error > 1.0,
        "the test must produce a large error: {}",
        last.out.omega_error
    );

    // 2) A gust from 7 to 20 m/s at t = 5 s (the rotor first stalls at low λ
    // with T_g at 0, then speeds up into the upper limit): every limit holds
    // at every communication point.
    let gust = |t: f64| if t < 5.0 { 7.0 } else { 20.0 };
    let run = simulate(
        params,
        Turbine::with_cp_curve(),
        &gust,
        omega_opt(7.0),
        120.0,
        0.01,
    );
    let saturated_fraction =
        run.iter().filter(|s| s.out.saturated).count() as f64 / run.len() as f64;
    for s in &run {
        let o = &s.out;
        assert!(
            (p.J_T_hat_min..=p.J_T_hat_max).contains(&o.j_t_hat),
            "J_hat {}",
            o.j_t_hat
        );
        assert!(
            (p.K_T_hat_min..=p.K_T_hat_max).contains(&o.k_t_hat),
            "K_hat {}",
            o.k_t_hat
        );
        assert!((0.0..=p.T_g_max).contains(&o.t_g), "T_g {}", o.t_g);
    }
    let o = run.last().unwrap().out;
    eprintln!(
        "gust: saturated {:.0} % of the time, final J_hat/J {:.4} (start 0.5), K_hat/K {:.4} (start 3)",
        100.0 * saturated_fraction,
        o.j_t_hat / J_T,
        o.k_t_hat / K_T
    );
    assert!(saturated_fraction > 0.8);
}

#[test]
fn one_long_step_equals_many_short_ones_for_held_inputs() {
    // With the inputs held, the communication step only cuts the internal
    // integration: 1 × 1 s and 1000 × 1 ms must agree to the integrator's
    // tolerance: the global error grows as rtol^(2/3) ≈ 2e-5 for rtol 1e-7
    // (numerics::ode docs), and the rate limit, active at the start after the
    // input jump, releases at a kink inside the step. Bound 1e-4 relative.
    let params = Params {
        J_T_hat_start: 0.7 * J_T,
        ..paper_literal()
    };
    let mut long = Controller::new(params, 2.4, 6.0).unwrap();
    let mut short = long;
    long.step(0.0, 1.0, 2.7, 8.0).unwrap();
    for k in 0..1000 {
        short.step(k as f64 * 1e-3, 1e-3, 2.7, 8.0).unwrap();
    }
    for i in 0..crate::controller::N_STATES {
        let (a, b) = (long.state().to_array()[i], short.state().to_array()[i]);
        assert!(
            (a - b).abs() <= 1e-4 * a.abs().max(1.0),
            "state {i}: {a} vs {b}"
        );
    }
    assert!((short.time() - 1.0).abs() < 1e-12);
}

#[test]
fn closed_loop_result_at_1_ms_and_100_ms_communication_steps_agree() {
    // The only difference is the hold: each side sees the other's output up
    // to h old, on average a delay of h/2 = 50 ms at 100 ms (5 % of the 1 s
    // estimator lag, 3 % of the 1.6 s tracking time constant). A delay δ
    // shifts a signal by about δ × its rate: ω moves at up to 0.09 rad/s²
    // here, so |Δω| ≈ 0.05 × 0.09 ≈ 5e-3 rad/s; T_g at up to ≈ 30 kN.m/s,
    // so |ΔT_g| ≈ 1.5 kN.m. Bounds, twice that: |Δω| < 0.01 rad/s (0.4 % of
    // ω) and |ΔT_g| < 2 % of T_g_max (3.2 kN.m).
    let params = paper_literal();
    let fine = simulate(
        params,
        Turbine::with_cp_curve(),
        &sinusoidal_wind,
        omega_opt(7.0),
        120.0,
        0.001,
    );
    let coarse = simulate(
        params,
        Turbine::with_cp_curve(),
        &sinusoidal_wind,
        omega_opt(7.0),
        120.0,
        0.1,
    );
    let (mut d_omega, mut d_tg, mut d_j) = (0.0f64, 0.0f64, 0.0f64);
    for c in &coarse {
        let f = &fine[(c.t / 0.001).round() as usize];
        assert!((f.t - c.t).abs() < 1e-9);
        d_omega = d_omega.max((f.omega - c.omega).abs());
        d_tg = d_tg.max((f.out.t_g - c.out.t_g).abs());
        d_j = d_j.max((f.out.j_t_hat - c.out.j_t_hat).abs());
    }
    eprintln!("1 ms vs 100 ms: max |d omega| {d_omega:.2e} rad/s, max |d T_g| {d_tg:.1} N.m, max |d J_hat| {d_j:.1}");
    assert!(d_omega < 0.01, "omega differs by {d_omega} rad/s");
    assert!(d_tg < 0.02 * params.T_g_max, "T_g differs by {d_tg} N.m");
}

#[test]
fn validate_refuses_bad_parameters() {
    let good = paper_literal();
    assert!(check(&good, default_power_coefficient).is_ok());
    type Edit = fn(&mut Params);
    // The ranges of single parameters are the XML's, enforced by the export
    // layer (tests::invalid_parameters_are_refused_by_name); these are relations.
    let bad: [(&str, Edit); 4] = [
        ("J_T_hat", |p| p.J_T_hat_start = 10.0 * J_T),
        ("K_T_hat", |p| p.K_T_hat_min = 2.0 * p.K_T_hat_max),
        ("beta_min", |p| p.beta_min = p.beta_max),
        ("beta_min", |p| p.beta_min = p.beta_max + 0.1),
    ];
    for (name, edit) in bad {
        let mut p = good;
        edit(&mut p);
        let msg = check(&p, default_power_coefficient).expect_err(name);
        assert!(msg.contains(name), "message for {name}: {msg}");
        assert!(Controller::new(p, 2.0, 7.0).is_err());
    }
    assert!(ControlLaw::from_code(5).is_err());
    assert!(AeroTorqueModel::from_code(0).is_err());
    assert_eq!(
        ControlLaw::from_code(2).unwrap(),
        ControlLaw::AdaptiveHsspfc
    );
}

#[test]
fn bad_inputs_are_refused_and_leave_the_state_unchanged() {
    let mut c = Controller::new(paper_literal(), 2.5, 7.0).unwrap();
    c.step(0.0, 0.5, 2.6, 7.5).unwrap();
    let before = *c.state();
    let time = c.time();
    assert!(c.step(time, 0.01, f64::NAN, 7.0).is_err());
    assert!(c.step(time, 0.01, 2.5, f64::INFINITY).is_err());
    assert!(c.step(time, -0.01, 2.5, 7.0).is_err());
    assert!(c.step(f64::NAN, 0.01, 2.5, 7.0).is_err());
    assert_eq!(*c.state(), before);
    assert_eq!(c.time(), time);
    assert!(c.outputs().t_g.is_finite());
    // A zero-length step is a no-op on the states.
    c.step(time, 0.0, 2.5, 7.0).unwrap();
    assert_eq!(*c.state(), before);
}

#[test]
fn starts_in_equilibrium_without_a_torque_step() {
    let c = Controller::new(paper_literal(), omega_opt(7.0), 7.0).unwrap();
    let o = c.outputs();
    assert_eq!(o.t_g, o.u.clamp(0.0, 162e3));
    assert!(o.omega_error.abs() < 1e-12 && o.domega_ref_dt == 0.0 && !o.saturated);
    assert_eq!(c.state().v_hat, 7.0);
}
