//! The whole wind range, cut-in to cut-out, under every law: the controller
//! (torque and pitch) against a one-mass test turbine with the built-in C_P
//! surface `C_P(λ, β)`, `J_T dω/dt = T_a(ω, v, β) - K_T ω - T_g`, co-simulated
//! as an FMI master would (Jacobi, inputs held over a communication step).
//!
//! The steady operating points are checked against expectations computed
//! here from the surface alone (root finding on `C_P`, nothing from the
//! controller): the optimal curve below rated, the constant-power transition
//! and the pitch that holds rated speed and power above rated.

use crate::controller::{AdaptationLaw, ControlLaw, Controller};
use crate::Params;
use numerics::{integrate, OdeSystem, Tolerances};
use std::f64::consts::PI;

const RHO: f64 = 1.225;
const RADIUS: f64 = 21.65;
const J_T: f64 = 3.9e5;
const K_T: f64 = 400.0;
const LAMBDA_OPT: f64 = aero::LAMBDA_OPT;
const P_RATED: f64 = 600e3;
const OMEGA_RATED: f64 = 41.7 * PI / 30.0;

const LAWS: [ControlLaw; 4] = [
    ControlLaw::IndirectSpeedControl,
    ControlLaw::AdaptiveHsspfc,
    ControlLaw::TsrTrackingPi,
    ControlLaw::ReducedGainKOmega2,
];

fn aero_power(omega: f64, v: f64, beta: f64) -> f64 {
    0.5 * RHO * PI * RADIUS * RADIUS * aero::cp(omega * RADIUS / v, beta) * v.powi(3)
}

/// The test turbine with wind, generator torque and pitch held over a step.
struct HeldTurbine {
    v: f64,
    t_g: f64,
    beta: f64,
}

impl OdeSystem<1> for HeldTurbine {
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        let omega = y[0].max(1e-3);
        let t_a = aero_power(omega, self.v, self.beta) / omega;
        dy[0] = (t_a - K_T * y[0] - self.t_g) / J_T;
    }
}

/// One communication point.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    omega: f64,
    t_g: f64,
    beta: f64,
    j_t_hat: f64,
    k_t_hat: f64,
    /// The law's torque command [N.m] (output `u`).
    u: f64,
}

impl Sample {
    /// Generator (electrical, lossless) power [W].
    fn power(&self) -> f64 {
        self.t_g * self.omega
    }
}

/// Co-simulates `t_end` s at step `h` from rotor speed `omega_start`; returns
/// the samples and the controller at the end.
fn simulate(
    params: Params,
    wind: &dyn Fn(f64) -> f64,
    omega_start: f64,
    t_end: f64,
    h: f64,
) -> (Vec<Sample>, Controller) {
    simulate_from(params, wind, wind(0.0), omega_start, t_end, h)
}

fn params(law: ControlLaw) -> Params {
    Params {
        law: law.code(),
        ..Params::default()
    }
}

/// A root of `f` in `[lo, hi]` (`f(lo)`, `f(hi)` of opposite sign) by [`numerics::bisect`].
fn bisect(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let f_lo = f(lo);
    assert!(f_lo * f(hi) <= 0.0, "no sign change in [{lo}, {hi}]");
    if f_lo > 0.0 {
        numerics::bisect(f, lo, hi, 100)
    } else {
        numerics::bisect(f, hi, lo, 100)
    }
}

/// The expected steady operating point `(ω, β, P_gen)` at constant wind `v`
/// from the C_P surface alone, for a law whose region-2 torque is
/// `K ω² - K_T ω` (ISC: K = K_opt; law 4: K = K_reduction K_opt) or that
/// tracks λ_opt (laws 2, 3: `k_curve = None`), under the rated-power ceiling
/// and the pitch loop at ω_rated.
fn expected_operating_point(v: f64, k_curve: Option<f64>) -> (f64, f64, f64) {
    // Region 2: the law's own equilibrium at fine pitch.
    let omega_2 = match k_curve {
        None => LAMBDA_OPT * v / RADIUS,
        // T_a(ω) = K ω²: ω from the side at or above λ_opt.
        Some(k) => bisect(
            |w| aero_power(w, v, 0.0) / w - k * w * w,
            LAMBDA_OPT * v / RADIUS * 0.999,
            3.0 * LAMBDA_OPT * v / RADIUS,
        ),
    };
    let p_2 = aero_power(omega_2, v, 0.0) - K_T * omega_2 * omega_2;
    if p_2 <= P_RATED && omega_2 <= OMEGA_RATED {
        return (omega_2, 0.0, p_2);
    }
    // Constant power at fine pitch, below rated speed (region 2½).
    let excess = |w: f64| aero_power(w, v, 0.0) - K_T * w * w - P_RATED;
    if excess(OMEGA_RATED) < 0.0 {
        let omega = bisect(excess, omega_2.min(OMEGA_RATED), OMEGA_RATED);
        return (omega, 0.0, P_RATED);
    }
    // Region 3: rated speed and power, the pitch that sheds the rest.
    let beta = bisect(
        |b| aero_power(OMEGA_RATED, v, b) - K_T * OMEGA_RATED * OMEGA_RATED - P_RATED,
        0.0,
        60f64.to_radians(),
    );
    (OMEGA_RATED, beta, P_RATED)
}

fn k_curve(law: ControlLaw) -> Option<f64> {
    let k_opt = crate::params::effective_k_opt(&Params::default());
    match law {
        ControlLaw::IndirectSpeedControl => Some(k_opt),
        ControlLaw::ReducedGainKOmega2 => Some(Params::default().K_reduction * k_opt),
        _ => None,
    }
}

#[test]
fn steady_operating_points_from_3_to_25_m_s_match_the_cp_surface_under_every_law() {
    // 240 s at constant wind from the expected speed (the pitch starts at the
    // schedule's steady pitch), mean over the last 40 s. Bounds: power 0.5 %
    // of rated, pitch 0.3 deg, speed 1 % (region-2 equilibria of Kω² laws
    // are approached slowly, at the ISC pole 3 K ω/J_T).
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for law in LAWS {
        for v in (3..=25).map(f64::from) {
            let (omega_e, beta_e, p_e) = expected_operating_point(v, k_curve(law));
            // From 10 % below the expected speed (5 % above at rated speed).
            let omega_0 = if omega_e < OMEGA_RATED {
                0.9 * omega_e
            } else {
                1.05 * omega_e
            };
            let (run, c) = simulate(params(law), &|_| v, omega_0, 240.0, 0.02);
            let tail: Vec<_> = run.iter().filter(|s| s.t >= 200.0).collect();
            let mean = |f: &dyn Fn(&Sample) -> f64| {
                tail.iter().map(|s| f(s)).sum::<f64>() / tail.len() as f64
            };
            let (omega, beta, p) = (mean(&|s| s.omega), mean(&|s| s.beta), mean(&|s| s.power()));
            let (dp, db, dw) = (
                (p - p_e).abs() / P_RATED,
                (beta - beta_e).abs().to_degrees(),
                (omega / omega_e - 1.0).abs(),
            );
            worst = (worst.0.max(dp), worst.1.max(db), worst.2.max(dw));
            assert!(
                dp < 5e-3 && db < 0.3 && dw < 0.01,
                "{law:?} at {v} m/s: P {:.1} kW vs {:.1}, beta {:.2} vs {:.2} deg, omega {omega:.4} vs {omega_e:.4}",
                p / 1e3,
                p_e / 1e3,
                beta.to_degrees(),
                beta_e.to_degrees()
            );
            // Within the ratings at every sample, and never stopped or NaN.
            for s in &run {
                assert!(s.power().is_finite() && s.beta.is_finite());
                assert!(
                    s.power() <= P_RATED * 1.005,
                    "{law:?} {v} m/s t {}: {}",
                    s.t,
                    s.power()
                );
                assert!(s.omega <= OMEGA_RATED * 1.06 && s.omega > 0.5 * omega_e.min(OMEGA_RATED));
            }
            assert_eq!(c.discrete_state().times.zero_power, 0.0, "{law:?} {v}");
        }
    }
    eprintln!(
        "worst: power {:.2e} of rated, pitch {:.3} deg, speed {:.2e}",
        worst.0, worst.1, worst.2
    );
}

/// Deterministic turbulent wind: the IEC 61400-1 Kaimal spectrum of the
/// longitudinal component (class A, `I_ref = 0.16`, hub height 36.6 m,
/// length scale 8.1 × 0.7 z_hub) as a sum of sinusoids at `k / T` Hz up to
/// `f_max`, phases from a fixed LCG; sampled on a grid of step `h`.
struct KaimalWind {
    h: f64,
    samples: Vec<f64>,
}

impl KaimalWind {
    fn new(mean: f64, seed: u64, t_record: f64, h: f64, f_max: f64) -> Self {
        let sigma = 0.16 * (0.75 * mean + 5.6);
        let length = 8.1 * 0.7 * 36.6;
        let df = 1.0 / t_record;
        let n_f = (f_max / df) as usize;
        let n_t = (t_record / h).round() as usize + 1;
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut samples = vec![mean; n_t];
        for k in 1..=n_f {
            let f = k as f64 * df;
            let s = 4.0 * sigma * sigma * length
                / mean
                / (1.0 + 6.0 * f * length / mean).powf(5.0 / 3.0);
            let amplitude = (2.0 * s * df).sqrt();
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let phase = 2.0 * PI * (state >> 11) as f64 / (1u64 << 53) as f64;
            // Rotation recurrence for sin(2π f t + phase) on the grid.
            let (s_step, c_step) = (2.0 * PI * f * h).sin_cos();
            let (mut s_now, mut c_now) = phase.sin_cos();
            for x in samples.iter_mut() {
                *x += amplitude * s_now;
                (s_now, c_now) = (
                    s_now * c_step + c_now * s_step,
                    c_now * c_step - s_now * s_step,
                );
            }
        }
        for x in samples.iter_mut() {
            *x = x.max(0.5);
        }
        Self { h, samples }
    }

    /// From a recorded wind file: `time,v` CSV with one header line.
    fn from_csv(path: &str) -> Self {
        let text = std::fs::read_to_string(path).expect("wind file");
        let rows: Vec<(f64, f64)> = text
            .lines()
            .skip(1)
            .map(|l| {
                let mut it = l.split(',').map(|x| x.parse::<f64>().unwrap());
                (it.next().unwrap(), it.next().unwrap())
            })
            .collect();
        Self {
            h: rows[1].0 - rows[0].0,
            samples: rows.iter().map(|r| r.1).collect(),
        }
    }

    fn at(&self, t: f64) -> f64 {
        let k = ((t / self.h).round() as usize).min(self.samples.len() - 1);
        self.samples[k]
    }

    fn duration(&self) -> f64 {
        (self.samples.len() - 1) as f64 * self.h
    }
}

/// Statistics of a turbulent run after `t_skip`.
#[derive(Debug)]
struct RunStats {
    mean_power: f64,
    max_power: f64,
    max_omega: f64,
    max_beta_deg: f64,
    j_range: (f64, f64),
    k_range: (f64, f64),
    zero_power_time: f64,
    min_omega: f64,
}

fn stats(run: &[Sample], c: &Controller, t_skip: f64) -> RunStats {
    let tail: Vec<_> = run.iter().filter(|s| s.t >= t_skip).collect();
    let n = tail.len() as f64;
    let fold = |f: &dyn Fn(&Sample) -> f64, init: f64, g: fn(f64, f64) -> f64| {
        tail.iter().map(|s| f(s)).fold(init, g)
    };
    RunStats {
        mean_power: tail.iter().map(|s| s.power()).sum::<f64>() / n,
        max_power: fold(&|s| s.power(), 0.0, f64::max),
        max_omega: fold(&|s| s.omega, 0.0, f64::max),
        min_omega: fold(&|s| s.omega, f64::INFINITY, f64::min),
        max_beta_deg: fold(&|s| s.beta.to_degrees(), 0.0, f64::max),
        j_range: (
            run.iter().map(|s| s.j_t_hat).fold(f64::INFINITY, f64::min) / J_T,
            run.iter().map(|s| s.j_t_hat).fold(0.0, f64::max) / J_T,
        ),
        k_range: (
            run.iter().map(|s| s.k_t_hat).fold(f64::INFINITY, f64::min) / K_T,
            run.iter().map(|s| s.k_t_hat).fold(0.0, f64::max) / K_T,
        ),
        zero_power_time: c.discrete_state().times.zero_power,
    }
}

/// Measurement probe (ignored): `PFC_WIND_CSV=<time,v csv>` runs every law
/// (and law 2 non-adaptive and literal) over the recorded wind and prints
/// mean power, extremes, estimate ranges and the zero-power time.
#[test]
#[ignore]
fn probe_recorded_wind() {
    let path = std::env::var("PFC_WIND_CSV").expect("PFC_WIND_CSV");
    let wind = KaimalWind::from_csv(&path);
    let t_end = std::env::var("PFC_T_END")
        .map(|s| s.parse().unwrap())
        .unwrap_or(wind.duration());
    let omega0 = LAMBDA_OPT * 7.0 / RADIUS;
    let mut cases: Vec<(String, Params)> = LAWS
        .iter()
        .map(|&l| (format!("{l:?}"), params(l)))
        .collect();
    cases.push((
        "HSSPFC non-adaptive".into(),
        Params {
            gamma_1: 0.0,
            gamma_2: 0.0,
            ..params(ControlLaw::AdaptiveHsspfc)
        },
    ));
    cases.push((
        "HSSPFC paper adaptation".into(),
        Params {
            adaptation: AdaptationLaw::Paper.code(),
            ..params(ControlLaw::AdaptiveHsspfc)
        },
    ));
    cases.push((
        "HSSPFC literal".into(),
        Params {
            adaptation: AdaptationLaw::Paper.code(),
            braking_limits: false,
            ..params(ControlLaw::AdaptiveHsspfc)
        },
    ));
    if let Ok(extra) = std::env::var("PFC_SWEEP") {
        // e.g. "sigma=0.001,0.003;dead_zone=0.01"
        for item in extra.split(';') {
            let (name, values) = item.split_once('=').unwrap();
            for v in values.split(',') {
                let x: f64 = v.parse().unwrap();
                let mut p = params(ControlLaw::AdaptiveHsspfc);
                match name {
                    "sigma" => p.sigma = x,
                    "dead_zone" => p.dead_zone = x,
                    "pe_threshold" => p.pe_threshold = x,
                    "gamma_1" => p.gamma_1 = x,
                    "gamma_2" => p.gamma_2 = x,
                    "K_reduction" => {
                        p.law = ControlLaw::ReducedGainKOmega2.code();
                        p.K_reduction = x
                    }
                    "floor" => p.torque_floor_fraction = x,
                    "ff" => p.feedforward_max = x,
                    _ => panic!("{name}"),
                }
                cases.push((format!("{name}={x}"), p));
            }
        }
    }
    for (name, p) in cases {
        let (run, c) = simulate(p, &|t| wind.at(t), omega0, t_end, 0.01);
        let s = stats(&run, &c, 60.0);
        eprintln!(
            "{name:26} P {:7.2} kW  max P {:6.1} kW  w [{:.3}, {:.3}]  beta max {:5.2}  J [{:.3}, {:.3}]  K [{:.3}, {:.3}]  zero-power {:.2} s  frozen {:.0} s  floor {:.1} s  ff {:.1} s",
            s.mean_power / 1e3, s.max_power / 1e3, s.min_omega, s.max_omega, s.max_beta_deg,
            s.j_range.0, s.j_range.1, s.k_range.0, s.k_range.1, s.zero_power_time,
            c.discrete_state().times.adaptation_frozen,
            c.discrete_state().times.at_torque_floor,
            c.discrete_state().times.at_feedforward_limit,
        );
    }
}

/// Mean wind speeds of the turbulent envelope [m/s].
const TURBULENT_MEANS: [f64; 8] = [4.0, 7.0, 10.0, 11.5, 13.0, 16.0, 20.0, 25.0];

#[test]
fn turbulent_wind_from_4_to_25_m_s_stays_within_rated_power_and_speed_under_every_law() {
    // 600 s of class-A Kaimal turbulence at each mean, every law. Bounds:
    // speed peak within 10 % of rated; mean power within 2 % of rated where
    // the wind stays above rated (means of 16 m/s and up); instantaneous
    // power within 2 % of rated (the torque actuator's 50 ms lag against a
    // falling speed); the rotor never stalls (ω above a quarter of the
    // optimal speed at the mean wind); never NaN; no zero-power time.
    for mean in TURBULENT_MEANS {
        let wind = KaimalWind::new(mean, 1, 600.0, 0.02, 1.0);
        for law in LAWS {
            let omega_0 = (LAMBDA_OPT * mean / RADIUS).min(OMEGA_RATED);
            let (run, c) = simulate(params(law), &|t| wind.at(t), omega_0, 600.0, 0.02);
            let s = stats(&run, &c, 60.0);
            eprintln!(
                "{mean:5.1} m/s {law:?}: P {:.1} kW (max {:.1}), w [{:.3}, {:.3}], beta max {:.1} deg",
                s.mean_power / 1e3, s.max_power / 1e3, s.min_omega, s.max_omega, s.max_beta_deg
            );
            assert!(run
                .iter()
                .all(|x| x.power().is_finite() && x.beta.is_finite()));
            assert!(
                s.max_omega <= 1.10 * OMEGA_RATED,
                "{mean} {law:?}: {}",
                s.max_omega
            );
            assert!(
                s.max_power <= 1.02 * P_RATED,
                "{mean} {law:?}: {}",
                s.max_power
            );
            assert!(
                s.min_omega > 0.25 * omega_0,
                "{mean} {law:?}: {}",
                s.min_omega
            );
            if mean >= 16.0 {
                assert!(
                    (s.mean_power / P_RATED - 1.0).abs() < 0.02,
                    "{mean} {law:?}: {}",
                    s.mean_power
                );
            }
            assert_eq!(s.zero_power_time, 0.0, "{mean} {law:?}");
        }
    }
}

#[test]
#[ignore]
fn probe_turbulent_pitch() {
    let env = |k: &str, d: f64| std::env::var(k).map(|s| s.parse().unwrap()).unwrap_or(d);
    for mean in [11.5, 13.0, 16.0, 20.0, 25.0] {
        let wind = KaimalWind::new(mean, 1, 600.0, 0.02, 1.0);
        for law in [ControlLaw::IndirectSpeedControl, ControlLaw::AdaptiveHsspfc] {
            let p = Params {
                pitch_omega_n: env("WN", 0.6),
                pitch_zeta: env("ZETA", 0.7),
                beta_rate_max: env("RATE", 10.0).to_radians(),
                tau_beta: env("TAU", 0.1),
                ..params(law)
            };
            let omega_0 = (LAMBDA_OPT * mean / RADIUS).min(OMEGA_RATED);
            let (run, c) = simulate(p, &|t| wind.at(t), omega_0, 600.0, 0.02);
            let s = stats(&run, &c, 60.0);
            eprintln!(
                "{mean:5.1} m/s {law:?}: P {:.1} kW (max {:.1}), w max {:.3} ({:.1} %), beta max {:.1} deg, rate-limited {:.0} s",
                s.mean_power / 1e3, s.max_power / 1e3, s.max_omega, (s.max_omega / OMEGA_RATED - 1.0) * 100.0, s.max_beta_deg,
                c.discrete_state().times.at_pitch_rate_limit
            );
        }
    }
}

#[test]
fn estimates_stay_within_30_percent_over_an_hour_of_turbulent_wind() {
    // 1 h of 7 m/s class-A turbulence (the paper's mean wind), three seeds,
    // the default robust adaptation: Ĵ_T and K̂_T within ±30 % of the plant's
    // values throughout (the projection bounds are ±50 %, so they do not
    // make this true). The paper's adaptation law drifts out of that band in
    // the same wind (Ĵ_T to its floor), which shows the test can fail; the
    // adaptive law delivers at least the non-adaptive one's energy (within
    // 0.05 %).
    for seed in 1..=3 {
        let wind = KaimalWind::new(7.0, seed, 3600.0, 0.05, 1.0);
        let omega_0 = LAMBDA_OPT * 7.0 / RADIUS;
        let run_with = |p: Params| {
            let (run, c) = simulate(p, &|t| wind.at(t), omega_0, 3600.0, 0.05);
            stats(&run, &c, 60.0)
        };
        let robust = run_with(params(ControlLaw::AdaptiveHsspfc));
        let paper = run_with(Params {
            adaptation: AdaptationLaw::Paper.code(),
            ..params(ControlLaw::AdaptiveHsspfc)
        });
        let fixed = run_with(Params {
            gamma_1: 0.0,
            gamma_2: 0.0,
            ..params(ControlLaw::AdaptiveHsspfc)
        });
        eprintln!(
            "seed {seed}: robust J [{:.3}, {:.3}] K [{:.3}, {:.3}] P {:.2} kW; paper J [{:.3}, {:.3}] K [{:.3}, {:.3}] P {:.2} kW; non-adaptive P {:.2} kW",
            robust.j_range.0, robust.j_range.1, robust.k_range.0, robust.k_range.1, robust.mean_power / 1e3,
            paper.j_range.0, paper.j_range.1, paper.k_range.0, paper.k_range.1, paper.mean_power / 1e3,
            fixed.mean_power / 1e3
        );
        for (lo, hi) in [robust.j_range, robust.k_range] {
            assert!(lo > 0.7 && hi < 1.3, "seed {seed}: [{lo}, {hi}]");
        }
        assert!(paper.j_range.0 < 0.7 || paper.k_range.0 < 0.7 || paper.k_range.1 > 1.3);
        assert!(robust.mean_power > fixed.mean_power * (1.0 - 5e-4));
    }
}

#[test]
fn no_zero_power_windows_in_turbulent_wind_unless_the_literal_law_is_asked_for() {
    // 600 s of 7 m/s turbulence, seeds 1-3. With the braking limits (the
    // default) no law leaves the generator at zero torque while the rotor
    // turns above cut-in speed; the paper's literal law does, for seconds,
    // over-braking the rotor in the lulls (−Ĵ_T dω_ref/dt unbounded).
    let mut literal_zero = 0.0;
    for seed in 1..=3 {
        let wind = KaimalWind::new(7.0, seed, 600.0, 0.02, 1.0);
        let omega_0 = LAMBDA_OPT * 7.0 / RADIUS;
        for law in LAWS {
            let (_, c) = simulate(params(law), &|t| wind.at(t), omega_0, 600.0, 0.02);
            let d = c.discrete_state();
            assert_eq!(d.times.zero_power, 0.0, "seed {seed} {law:?}");
        }
        let literal = Params {
            adaptation: AdaptationLaw::Paper.code(),
            braking_limits: false,
            ..params(ControlLaw::AdaptiveHsspfc)
        };
        let (_, c) = simulate(literal, &|t| wind.at(t), omega_0, 600.0, 0.02);
        literal_zero += c.discrete_state().times.zero_power;
    }
    eprintln!("literal law: {literal_zero:.2} s at zero power over 3 x 600 s");
    assert!(literal_zero > 1.0, "{literal_zero}");
}

#[test]
fn the_excitation_monitor_freezes_the_adaptation_in_steady_wind() {
    // 120 s of constant wind (dω_ref/dt = 0: nothing to identify Ĵ_T from)
    // closes the gate; a 0.3 rad/s speed error then moves neither estimate,
    // while the paper's law reads it as a damping error at once.
    let (v, omega) = (7.0, LAMBDA_OPT * 7.0 / RADIUS);
    let run = |adaptation| {
        let p = Params {
            adaptation: AdaptationLaw::code(adaptation),
            ..params(ControlLaw::AdaptiveHsspfc)
        };
        let mut c = Controller::new(p, omega, v).unwrap();
        for k in 0..1200 {
            c.step(k as f64 * 0.1, 0.1, omega, v).unwrap();
        }
        let before = c.outputs();
        for k in 1200..1300 {
            c.step(k as f64 * 0.1, 0.1, omega + 0.3, v).unwrap();
        }
        (
            before,
            c.outputs(),
            c.discrete_state().times.adaptation_frozen,
        )
    };
    let (before, after, frozen) = run(AdaptationLaw::Robust);
    assert_eq!(before.adaptation_gate, 0.0);
    assert!(frozen > 50.0, "{frozen}");
    assert_eq!(
        (after.j_t_hat, after.k_t_hat),
        (before.j_t_hat, before.k_t_hat)
    );
    let (before, after, _) = run(AdaptationLaw::Paper);
    assert_eq!(before.adaptation_gate, 1.0);
    assert!(
        after.k_t_hat < before.k_t_hat - 10.0,
        "{} {}",
        after.k_t_hat,
        before.k_t_hat
    );
}

/// The largest change [N.m] of the law's command `u` between communication points.
fn largest_command_step(run: &[Sample]) -> f64 {
    run.windows(2)
        .map(|w| (w[1].u - w[0].u).abs())
        .fold(0.0, f64::max)
}

#[test]
fn above_rated_the_tracking_laws_hold_rated_power_in_turbulence() {
    // 600 s of class-A turbulence about 25 m/s at 10 ms: with the pitch
    // regulating the speed, laws 2 and 3 hand the torque to P_rated/ω, so the
    // generator is not unloaded in the lulls (before, law 2 dipped to 444 kW).
    let wind = KaimalWind::new(25.0, 1, 600.0, 0.01, 1.0);
    for law in [ControlLaw::AdaptiveHsspfc, ControlLaw::TsrTrackingPi] {
        let (run, _) = simulate(params(law), &|t| wind.at(t), OMEGA_RATED, 600.0, 0.01);
        let lowest = run
            .iter()
            .filter(|s| s.t >= 60.0)
            .map(Sample::power)
            .fold(f64::INFINITY, f64::min);
        eprintln!("25 m/s {law:?}: min P {:.1} kW", lowest / 1e3);
        assert!(lowest >= 0.95 * P_RATED, "{law:?}: {lowest}");
    }
}

#[test]
fn the_hsspfc_command_never_steps_where_the_reference_meets_its_ceiling() {
    // The inertia feedforward -J_T_hat dω_ref/dt goes to zero over the C¹
    // ceiling's blend instead of in one step (before: up to 39.9 kN.m per
    // 10 ms at 12 m/s). Bound: 5 kN.m per 10 ms step, at 12 m/s in
    // turbulence and through a 14 -> 10 m/s wind step.
    let wind = KaimalWind::new(12.0, 1, 600.0, 0.01, 1.0);
    let p = params(ControlLaw::AdaptiveHsspfc);
    let omega_0 = (LAMBDA_OPT * 12.0 / RADIUS).min(OMEGA_RATED);
    let (run, _) = simulate(p, &|t| wind.at(t), omega_0, 600.0, 0.01);
    let turbulent = largest_command_step(&run[100..]);
    let (run, _) = simulate(
        p,
        &|t| if t < 60.0 { 14.0 } else { 10.0 },
        OMEGA_RATED,
        180.0,
        0.01,
    );
    let stepped = largest_command_step(&run[100..]);
    eprintln!("largest command step: {turbulent:.0} N.m (12 m/s), {stepped:.0} N.m (14 -> 10 m/s)");
    assert!(turbulent <= 5e3, "{turbulent}");
    assert!(stepped <= 5e3, "{stepped}");
}

/// Co-simulates as [`simulate`] with the controller started for the wind
/// `v_start` (fine pitch below rated) while the turbine meets `wind`.
fn simulate_from(
    params: Params,
    wind: &dyn Fn(f64) -> f64,
    v_start: f64,
    omega_start: f64,
    t_end: f64,
    h: f64,
) -> (Vec<Sample>, Controller) {
    let mut c = Controller::new(params, omega_start, v_start).expect("valid parameters");
    let mut omega = [omega_start];
    let mut h_plant = 0.0;
    let tol = Tolerances::new(1e-8, [1e-9]);
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 * h;
        let v = wind(t);
        c.set_inputs(omega[0], v);
        let o = c.outputs();
        out.push(Sample {
            t,
            omega: omega[0],
            t_g: o.t_g,
            beta: o.beta,
            j_t_hat: o.j_t_hat,
            k_t_hat: o.k_t_hat,
            u: o.u,
        });
        if k == n {
            break;
        }
        let plant = HeldTurbine {
            v,
            t_g: o.t_g,
            beta: o.beta,
        };
        integrate(&plant, t, t + h, &mut omega, &tol, &mut h_plant).expect("turbine step");
        c.step(t, h, out[k].omega, v).expect("controller step");
    }
    (out, c)
}

#[test]
fn starts_from_fine_pitch_at_rated_speed_in_strong_winds_settle_without_stalling() {
    // The controller started for 3 m/s (fine pitch) while the rotor meets a
    // steady 12 to 25 m/s: the pitch integral winds against the 18 deg/s rate
    // limit unless it is held (before: 20 and 25 m/s overshot past 40-60 deg,
    // stalled the rotor and cycled for as long as the run lasted). Bounds:
    // within 1 % of rated speed and power from 60 s on, never below half the
    // rated speed, above 1.10 omega_rated only in the first 20 s.
    for law in LAWS {
        for v in [12.0, 15.0, 20.0, 25.0] {
            let (run, _) = simulate_from(params(law), &|_| v, 3.0, OMEGA_RATED, 150.0, 0.01);
            let late = run.iter().filter(|s| s.t >= 60.0);
            for s in late {
                assert!(
                    (s.omega / OMEGA_RATED - 1.0).abs() < 0.01,
                    "{law:?} {v}: {s:?}"
                );
                assert!(
                    (s.power() / P_RATED - 1.0).abs() < 0.01,
                    "{law:?} {v}: {s:?}"
                );
            }
            assert!(
                run.iter().all(|s| s.omega > 0.5 * OMEGA_RATED),
                "{law:?} {v}"
            );
            assert!(
                run.iter()
                    .filter(|s| s.t > 20.0)
                    .all(|s| s.omega <= 1.10 * OMEGA_RATED),
                "{law:?} {v}"
            );
        }
    }
}

#[test]
#[ignore = "probe: prints the start from fine pitch in strong winds"]
fn probe_start_from_fine_pitch() {
    for law in LAWS {
        for v in [12.0, 15.0, 20.0, 25.0] {
            let (run, _) = simulate_from(params(law), &|_| v, 3.0, OMEGA_RATED, 300.0, 0.01);
            let max_w = run.iter().map(|s| s.omega).fold(0.0, f64::max);
            let min_w_late = run
                .iter()
                .filter(|s| s.t > 60.0)
                .map(|s| s.omega)
                .fold(f64::INFINITY, f64::min);
            let max_w_late = run
                .iter()
                .filter(|s| s.t > 60.0)
                .map(|s| s.omega)
                .fold(0.0, f64::max);
            let max_b = run.iter().map(|s| s.beta).fold(0.0, f64::max).to_degrees();
            let p_late = run
                .iter()
                .filter(|s| s.t > 60.0)
                .map(Sample::power)
                .fold(f64::INFINITY, f64::min);
            eprintln!("{law:?} {v}: max w {max_w:.3}, after 60 s w [{min_w_late:.3}, {max_w_late:.3}], min P {:.0} kW, max beta {max_b:.1}", p_late / 1e3);
        }
    }
}

#[test]
fn the_wind_estimator_finds_the_rotor_wind_and_law_2_runs_on_it() {
    let p = Params {
        wind_estimator: 1,
        gamma_wse: 15.0,
        ..params(ControlLaw::AdaptiveHsspfc)
    };
    // Steady 9 m/s with the estimator seeded at 5 m/s: it converges (the
    // estimator's rotor model is the test turbine's), and the rotor settles
    // on the optimal speed it implies.
    let mut c = Controller::new(p, LAMBDA_OPT * 9.0 / RADIUS, 5.0).unwrap();
    let mut omega = [LAMBDA_OPT * 9.0 / RADIUS];
    let mut h_plant = 0.0;
    let tol = Tolerances::new(1e-8, [1e-9]);
    for k in 0..12_000 {
        let t = f64::from(k) * 0.01;
        c.set_inputs(omega[0], 5.0);
        let o = c.outputs();
        let plant = HeldTurbine {
            v: 9.0,
            t_g: o.t_g,
            beta: o.beta,
        };
        integrate(&plant, t, t + 0.01, &mut omega, &tol, &mut h_plant).unwrap();
        c.step(t, 0.01, omega[0], 5.0).unwrap();
    }
    let o = c.outputs();
    assert!((o.v_est - 9.0).abs() < 1e-3, "{}", o.v_est);
    assert!(
        (omega[0] / (LAMBDA_OPT * 9.0 / RADIUS) - 1.0).abs() < 0.01,
        "{}",
        omega[0]
    );
    // In 7 m/s turbulence it follows the wind, lagging by about its second.
    let wind = KaimalWind::new(7.0, 1, 600.0, 0.01, 1.0);
    let mut c = Controller::new(p, LAMBDA_OPT * 7.0 / RADIUS, wind.at(0.0)).unwrap();
    let mut omega = [LAMBDA_OPT * 7.0 / RADIUS];
    let (mut sq, mut n, mut var) = (0.0, 0.0, 0.0);
    for k in 0..60_000 {
        let t = f64::from(k) * 0.01;
        let v = wind.at(t);
        c.set_inputs(omega[0], v);
        let o = c.outputs();
        if t > 60.0 {
            sq += (o.v_est - v).powi(2);
            var += (v - 7.0).powi(2);
            n += 1.0;
        }
        let plant = HeldTurbine {
            v,
            t_g: o.t_g,
            beta: o.beta,
        };
        integrate(&plant, t, t + 0.01, &mut omega, &tol, &mut h_plant).unwrap();
        c.step(t, 0.01, omega[0], 12.0).unwrap();
    }
    let (rms, sigma) = ((sq / n).sqrt(), (var / n).sqrt());
    eprintln!("estimator error rms {rms:.3} m/s against a wind sigma of {sigma:.3} m/s");
    assert!(rms < 0.35 * sigma, "{rms} vs {sigma}");
}

#[test]
#[ignore = "probe: ISC against HSSPFC around rated in turbulence"]
fn probe_region_two_and_a_half() {
    for mean in [11.0, 12.0, 13.0, 14.0, 16.0] {
        let mut line = format!("{mean:5.1} m/s:");
        for seed in 1..=3u64 {
            let wind = KaimalWind::new(mean, seed, 600.0, 0.01, 1.0);
            let omega_0 = (LAMBDA_OPT * mean / RADIUS).min(OMEGA_RATED);
            let mean_p = |law| {
                let (run, _) = simulate(params(law), &|t| wind.at(t), omega_0, 600.0, 0.01);
                let tail: Vec<_> = run.iter().filter(|s| s.t >= 30.0).collect();
                tail.iter().map(|s| s.power()).sum::<f64>() / tail.len() as f64
            };
            let (isc, hss) = (
                mean_p(ControlLaw::IndirectSpeedControl),
                mean_p(ControlLaw::AdaptiveHsspfc),
            );
            line += &format!("  seed {seed}: {:+.3} %", 100.0 * (hss / isc - 1.0));
        }
        eprintln!("{line}");
    }
}

#[test]
#[ignore = "probe: which part of HSSPFC costs power around rated"]
fn probe_region_two_and_a_half_variants() {
    let base = params(ControlLaw::AdaptiveHsspfc);
    let variants: Vec<(&str, Params)> = vec![
        ("base", base),
        ("K_D 5e4", Params { K_D: 5e4, ..base }),
        (
            "no feedforward",
            Params {
                feedforward_max: 1e-9,
                ..base
            },
        ),
        ("tau_v 1", Params { tau_v: 1.0, ..base }),
        (
            "no floor",
            Params {
                braking_limits: false,
                ..base
            },
        ),
    ];
    for mean in [13.0, 15.0] {
        let wind = KaimalWind::new(mean, 1, 600.0, 0.01, 1.0);
        let omega_0 = (LAMBDA_OPT * mean / RADIUS).min(OMEGA_RATED);
        let mean_p = |p| {
            let (run, _) = simulate(p, &|t| wind.at(t), omega_0, 600.0, 0.01);
            let tail: Vec<_> = run.iter().filter(|s| s.t >= 30.0).collect();
            tail.iter().map(|s| s.power()).sum::<f64>() / tail.len() as f64
        };
        let isc = mean_p(params(ControlLaw::IndirectSpeedControl));
        for (name, p) in &variants {
            eprintln!(
                "{mean} m/s {name:16}: {:+.3} %",
                100.0 * (mean_p(*p) / isc - 1.0)
            );
        }
    }
}
