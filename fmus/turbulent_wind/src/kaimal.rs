//! IEC 61400-1 Ed. 3 Normal Turbulence Model (NTM), longitudinal component at
//! hub height, with the Kaimal spectrum (IEC 61400-1 Ed. 3, Sec. 6.3.1.3 and
//! Annex B; J. C. Kaimal et al., Q. J. R. Meteorol. Soc. 98 (1972) 563).
//!
//! Synthesis follows TurbSim / pyconturb: a sum of cosines at the
//! frequencies `f_k = k / T` of the record with deterministic amplitudes
//! `sqrt(2 S(f_k) df)` and uniform random phases, evaluated on the time grid
//! by one inverse FFT.

use crate::record::{mean_and_std, WindRecord};
use fmu_export::memory::{try_collect, try_vec, try_with_capacity};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Default synthesis time step \[s\] (20 Hz, Nyquist 10 Hz).
pub const DEFAULT_DT: f64 = 0.05;

/// Largest number of grid points a synthesis may use: 2^22 = 4,194,304
/// (58.25 h of record at the default 0.05 s step). The synthesis needs about
/// 70 bytes per point for a grid the FFT factorises well and up to about
/// 230 bytes per point for one it does not (a large prime factor), so at most
/// about 1 GB. Keeps a mistyped `T_record` or `dt_synthesis` from exhausting
/// the host's memory; the record repeats periodically beyond `T_record`, so a
/// longer run does not need a longer record. Every large buffer is allocated
/// fallibly: below this cap, too little memory is an error, not an abort.
pub const MAX_POINTS: usize = 1 << 22;

/// Smallest number of grid points a synthesis may use.
pub const MIN_POINTS: usize = 4;

/// NTM standard deviation of the longitudinal wind at hub height [m/s]:
/// `sigma_1 = I_ref (0.75 V_hub + 5.6)` (IEC 61400-1 Ed. 3, Eq. 11),
/// with `v_hub` [m/s] and `i_ref` the reference turbulence intensity
/// (0.16 class A, 0.14 B, 0.12 C).
pub fn sigma_1(v_hub: f64, i_ref: f64) -> f64 {
    i_ref * (0.75 * v_hub + 5.6)
}

/// Kaimal integral length of the longitudinal component \[m\]:
/// `L_1 = 8.1 Lambda_1` with the turbulence scale parameter
/// `Lambda_1 = 0.7 z_hub` for `z_hub < 60 m`, else 42 m
/// (IEC 61400-1 Ed. 3, Eq. 5 and Table B.1). `z_hub` in m.
pub fn kaimal_length(z_hub: f64) -> f64 {
    let lambda_1 = if z_hub < 60.0 { 0.7 * z_hub } else { 42.0 };
    8.1 * lambda_1
}

/// One-sided Kaimal power spectral density [m^2/s^2/Hz] at frequency `f`
/// \[Hz\] for standard deviation `sigma` [m/s], integral length `length` \[m\]
/// and mean speed `v_hub` [m/s] (IEC 61400-1 Ed. 3, Eq. B.14):
/// `f S(f) / sigma^2 = (4 f L/V) / (1 + 6 f L/V)^(5/3)`.
/// It integrates to `sigma^2` over `f > 0`; zero for `f < 0`.
pub fn kaimal_spectrum(f: f64, sigma: f64, length: f64, v_hub: f64) -> f64 {
    if f < 0.0 {
        return 0.0;
    }
    let time_scale = length / v_hub; // L/V [s]
    sigma * sigma * 4.0 * time_scale / (1.0 + 6.0 * f * time_scale).powf(5.0 / 3.0)
}

/// IEC 61400-1 (Ed. 3, Annex B, Eq. B.16) coherence of the longitudinal
/// wind between two points `r` \[m\] apart at frequency `f` \[Hz\]:
/// `exp(-12 sqrt((f r / V_hub)² + (0.12 r / L_c)²))`, `L_c` the Kaimal
/// length (as [`kaimal_length`]).
pub fn iec_coherence(f: f64, r: f64, v_hub: f64, length: f64) -> f64 {
    (-12.0 * ((f * r / v_hub).powi(2) + (0.12 * r / length).powi(2)).sqrt()).exp()
}

/// Probability density \[1/m\] of the distance `d` between two points drawn
/// uniformly on a disk of radius `radius`: `4d/(π R²) (acos(u) - u √(1 - u²))`,
/// `u = d/(2R)`, on `[0, 2R]`.
pub fn disk_distance_density(d: f64, radius: f64) -> f64 {
    let u = d / (2.0 * radius);
    if !(0.0..=1.0).contains(&u) {
        return 0.0;
    }
    4.0 * d / (PI * radius * radius) * (u.acos() - u * (1.0 - u * u).sqrt())
}

/// Intervals of the Simpson rule of [`rotor_admittance`] (even).
const ADMITTANCE_INTERVALS: usize = 128;

/// The rotor's aerodynamic admittance `χ(f)` \[-\]: the coherence averaged
/// over every pair of points of a disk of diameter `diameter` \[m\],
/// `χ = ∫ Coh(d, f) p(d) dd`, so that the spectrum of the disk-averaged wind
/// is `χ(f) S(f)`. 1 for a point (`diameter = 0`); below 1 and falling with
/// `f` for a rotor (the eddies smaller than it average out).
pub fn rotor_admittance(f: f64, diameter: f64, v_hub: f64, length: f64) -> f64 {
    if diameter <= 0.0 {
        return 1.0;
    }
    let radius = 0.5 * diameter;
    let n = ADMITTANCE_INTERVALS;
    let step = diameter / n as f64;
    let g = |i: usize| {
        let d = i as f64 * step;
        iec_coherence(f, d, v_hub, length) * disk_distance_density(d, radius)
    };
    let inner: f64 = (1..n)
        .map(|i| if i % 2 == 1 { 4.0 * g(i) } else { 2.0 * g(i) })
        .sum();
    (g(0) + inner + g(n)) * step / 3.0
}

/// Parameters of an NTM hub-height synthesis (named as the FMU's variables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NtmParams {
    /// Mean wind speed at hub height `V_hub` [m/s].
    pub v_hub: f64,
    /// Hub height `z_hub` \[m\]; sets the Kaimal length scale.
    pub z_hub: f64,
    /// Reference turbulence intensity `I_ref` \[-\].
    pub i_ref: f64,
    /// Random seed: the same seed gives the same phases on every machine.
    pub seed: u64,
    /// Record length and period `T_record` \[s\].
    pub t_record: f64,
    /// Requested grid step \[s\]; adjusted to `t_record / n` with
    /// `n = round(t_record / dt)` so the record holds exactly one period.
    pub dt: f64,
    /// `rotor_diameter` \[m\]: 0 = the wind at the hub point; `D > 0` = the
    /// rotor-effective wind, averaged over a disk of diameter D
    /// ([`rotor_admittance`]).
    pub rotor_diameter: f64,
}

impl Default for NtmParams {
    /// The paper's case: IEC NTM class A (I_ref 0.16) at 7 m/s, 36.6 m hub,
    /// 600 s record, seed 1, 0.05 s grid.
    fn default() -> Self {
        Self {
            v_hub: 7.0,
            z_hub: 36.6,
            i_ref: 0.16,
            seed: 1,
            t_record: 600.0,
            dt: DEFAULT_DT,
            rotor_diameter: 0.0,
        }
    }
}

impl NtmParams {
    /// Checks the parameters and returns the number of grid points
    /// `n = round(t_record / dt)`.
    pub fn validate(&self) -> Result<usize, String> {
        let positive = |name: &str, unit: &str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{name} must be a finite number > 0 {unit}, got {value}"
                ))
            }
        };
        positive("V_hub", "m/s", self.v_hub)?;
        positive("z_hub", "m", self.z_hub)?;
        if !(self.i_ref.is_finite() && self.i_ref >= 0.0) {
            return Err(format!(
                "I_ref must be a finite number >= 0, got {}",
                self.i_ref
            ));
        }
        positive("T_record", "s", self.t_record)?;
        positive("dt (synthesis time step)", "s", self.dt)?;
        let points = self.t_record / self.dt;
        if !(points.is_finite() && points.round() <= MAX_POINTS as f64) {
            return Err(format!(
                "T_record / dt = {} / {} = {points:.0} grid points is too many (at most {MAX_POINTS})",
                self.t_record, self.dt
            ));
        }
        let n = points.round() as usize;
        if n < MIN_POINTS {
            return Err(format!(
                "T_record / dt = {} / {} gives {n} grid points, need at least {MIN_POINTS}",
                self.t_record, self.dt
            ));
        }
        Ok(n)
    }
}

/// Uniform random phases in [0, 2 pi) for `f_1, f_2, ...`, one ChaCha8 draw
/// per frequency in increasing order. The top 53 bits of each `u64` map to a
/// uniform value in [0, 1) exactly (`(x >> 11) * 2^-53`), so the phases are
/// bit-identical on every platform.
fn phase_stream(seed: u64) -> impl Iterator<Item = f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    std::iter::repeat_with(move || {
        let unit = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        2.0 * PI * unit
    })
}

/// The first `count` phases of [`phase_stream`].
#[cfg(test)]
pub(crate) fn random_phases(seed: u64, count: usize) -> Vec<f64> {
    phase_stream(seed).take(count).collect()
}

/// Unscaled synthesis on the grid: fluctuation [m/s] and its derivative
/// [m/s^2] at `t_n = n dt`, plus the grid step \[s\].
pub(crate) struct RawSynthesis {
    pub(crate) fluctuation: Vec<f64>,
    pub(crate) derivative: Vec<f64>,
    pub(crate) dt: f64,
    /// `sum_k A_k² / 2` of the point spectrum (before the rotor admittance).
    pub(crate) point_variance: f64,
}

/// Number of cosines in the sum for an `n`-point grid: `k = 1 .. ceil(n/2) - 1`.
/// For even `n` the Nyquist term `k = n/2` is left out: on the grid it is a
/// real `(-1)^n` sequence whose derivative is not defined by its samples,
/// and the Kaimal spectrum carries negligible energy there (at 10 Hz,
/// `S` is ~1e-4 of its value at 0.1 Hz).
pub(crate) fn frequency_count(n: usize) -> usize {
    n.div_ceil(2) - 1
}

/// A bound of the complex numbers rustfft's plan of an `n`-point transform
/// holds: its twiddle factors, about `n`, when every prime factor of `n` has
/// a butterfly of its own (at most 31); for a larger prime factor, Bluestein's
/// algorithm adds an inner transform of up to `4 n` points, its multiplier
/// and, while planning, their transforms. For a prime `n` near
/// [`MAX_POINTS`] under a limited address space, checking for 6 `n` still let
/// the planner abort, 10 `n` left no margin, 12 `n` (768 MiB) does; for
/// `n = 2^22`, 2 `n` refuses only where the planner would abort.
fn fft_plan_points(n: usize) -> usize {
    let mut m = n;
    let mut largest = 1;
    let mut p = 2;
    while p * p <= m {
        while m.is_multiple_of(p) {
            largest = p;
            m /= p;
        }
        p += 1;
    }
    largest = largest.max(m);
    if largest <= 31 {
        2 * n
    } else {
        12 * n
    }
}

/// `v'(t_n) = sum_k A_k cos(2 pi f_k t_n + phi_k)` and its exact time
/// derivative, both by inverse FFT, for validated parameters. Every buffer
/// of the grid's size is allocated fallibly (the FFT's own plan excepted).
pub(crate) fn synthesize_raw(p: &NtmParams, n: usize) -> Result<RawSynthesis, String> {
    let dt = p.t_record / n as f64;
    let df = 1.0 / p.t_record;
    let sigma = sigma_1(p.v_hub, p.i_ref);
    let length = kaimal_length(p.z_hub);
    let count = frequency_count(n);

    // rustfft's inverse transform is x_n = sum_k X_k exp(+i 2 pi k n / N)
    // (unnormalised). With X_k = A_k/2 e^{i phi_k} and X_{N-k} = conj(X_k),
    // x_n = sum_k A_k cos(2 pi f_k t_n + phi_k). The derivative multiplies
    // X_k by i 2 pi f_k (and X_{N-k} by -i 2 pi f_k, keeping it Hermitian).
    let zero = Complex64::new(0.0, 0.0);
    let mut values = try_vec("the synthesis' spectrum", zero, n)?;
    let mut slopes = try_vec("the synthesis' derivative spectrum", zero, n)?;
    let mut point_variance = 0.0;
    for (index, phase) in phase_stream(p.seed).take(count).enumerate() {
        let k = index + 1;
        let f = k as f64 * df;
        let mut amplitude = (2.0 * kaimal_spectrum(f, sigma, length, p.v_hub) * df).sqrt();
        point_variance += 0.5 * amplitude * amplitude;
        if p.rotor_diameter > 0.0 {
            amplitude *= rotor_admittance(f, p.rotor_diameter, p.v_hub, length).sqrt();
        }
        let half = Complex64::from_polar(0.5 * amplitude, phase);
        let omega = 2.0 * PI * f;
        values[k] = half;
        values[n - k] = half.conj();
        slopes[k] = half * Complex64::new(0.0, omega);
        slopes[n - k] = slopes[k].conj();
    }
    // The FFT's plan (twiddle factors, and for a grid with a large prime
    // factor the padded inner transform of Bluestein's algorithm) is
    // allocated by rustfft, infallibly: first make sure that much memory can
    // be had, then release it for the planner. (Its work space is ours.)
    drop(try_with_capacity::<Complex64>(
        "the FFT's plan",
        fft_plan_points(n),
    )?);
    let inverse = FftPlanner::<f64>::new().plan_fft_inverse(n);
    let mut scratch = try_vec(
        "the FFT's work space",
        zero,
        inverse.get_inplace_scratch_len(),
    )?;
    inverse.process_with_scratch(&mut values, &mut scratch);
    inverse.process_with_scratch(&mut slopes, &mut scratch);
    drop(scratch);
    let fluctuation = try_collect("the wind record's speeds", values.iter().map(|c| c.re))?;
    drop(values);
    let derivative = try_collect("the wind record's slopes", slopes.iter().map(|c| c.re))?;
    Ok(RawSynthesis {
        fluctuation,
        derivative,
        dt,
        point_variance,
    })
}

/// Synthesises an IEC 61400-1 NTM hub-height longitudinal wind record.
///
/// * Grid: `n = round(T_record / dt)` points `t_j = j T_record / n`
///   (the step is adjusted so the record spans exactly one period).
/// * Fluctuation: `sum_k A_k cos(2 pi f_k t + phi_k)`, `f_k = k / T_record`,
///   `A_k = sqrt(2 S(f_k) df)` with the Kaimal `S` of [`kaimal_spectrum`]
///   (`sigma_1`, `L_1 = kaimal_length(z_hub)`), phases from
///   [`ChaCha8Rng`] seeded with `seed` (see `random_phases`); evaluated by
///   inverse FFT. The nodal time derivative is the exact derivative of the
///   same sum (spectral differentiation).
/// * Rescaling: the fluctuation and its derivative are multiplied by one
///   factor so that the realised standard deviation of the nodes equals
///   `sigma_1` exactly, as IEC 61400-1 asks of the NTM and as TurbSim's
///   `ScaleIEC` option does. Because the amplitudes are deterministic and
///   the grid covers one full period, the unscaled variance is
///   `sum_k A_k^2 / 2` whatever the phases, so the factor does not depend on
///   the seed: it restores the variance lost by truncating the spectrum
///   below `df/2` and above the Nyquist frequency (for the paper's case,
///   ~10 % of `sigma_1^2`, a factor ~1.053 on amplitudes).
/// * Mean: `V_hub` (no zero-frequency term).
///
/// The record is periodic with period `T_record`: evaluated beyond it, it
/// wraps around, smoothly in value and derivative.
pub fn synthesize(p: &NtmParams) -> Result<WindRecord, String> {
    let n = p.validate()?;
    let mut raw = synthesize_raw(p, n)?;
    let target_sigma = sigma_1(p.v_hub, p.i_ref);
    let (_, realised_sigma) = if p.rotor_diameter > 0.0 {
        // The rotor-effective wind keeps the point spectrum's truncation
        // factor: its variance is what the admittance leaves of sigma_1².
        (0.0, raw.point_variance.sqrt())
    } else {
        mean_and_std(&raw.fluctuation)
    };
    let scale = if realised_sigma > 0.0 {
        target_sigma / realised_sigma
    } else {
        0.0 // I_ref = 0: no turbulence, a constant V_hub.
    };
    // In place: the fluctuation becomes the speeds, its derivative the slopes.
    for x in &mut raw.fluctuation {
        *x = p.v_hub + scale * *x;
    }
    for x in &mut raw.derivative {
        *x *= scale;
    }
    WindRecord::periodic_uniform(0.0, raw.dt, raw.fluctuation, raw.derivative)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_case(seed: u64) -> NtmParams {
        NtmParams {
            seed,
            ..NtmParams::default()
        }
    }

    #[test]
    fn the_disk_distance_density_integrates_to_one_with_the_known_mean() {
        // Mean distance of two uniform points of a disk: 128 R / (45 pi).
        let radius = 21.65;
        let n = 200_000;
        let h = 2.0 * radius / n as f64;
        let (mut total, mut mean) = (0.0, 0.0);
        for i in 0..n {
            let d = (i as f64 + 0.5) * h;
            let p = disk_distance_density(d, radius);
            total += p * h;
            mean += d * p * h;
        }
        assert!((total - 1.0).abs() < 1e-8, "{total}");
        assert!((mean - 128.0 * radius / (45.0 * PI)).abs() < 1e-6, "{mean}");
    }

    #[test]
    fn the_rotor_admittance_is_one_for_a_point_and_falls_with_frequency() {
        let (v, length) = (7.0, kaimal_length(36.6));
        assert_eq!(rotor_admittance(0.3, 0.0, v, length), 1.0);
        let chi: Vec<f64> = [0.0, 0.01, 0.05, 0.2, 1.0]
            .iter()
            .map(|f| rotor_admittance(*f, 43.3, v, length))
            .collect();
        assert!(chi.windows(2).all(|w| w[1] < w[0]), "{chi:?}");
        // At f = 0 only the length-scale term decays: exp(-1.44 d / L_c)
        // averaged over the disk, just below 1 for a rotor much smaller than L_c.
        assert!(chi[0] < 1.0 && chi[0] > 0.8, "{chi:?}");
        assert!(chi[4] < 0.05, "a 1 Hz eddy averages out over 43 m: {chi:?}");
    }

    #[test]
    fn the_rotor_effective_wind_has_the_admittance_weighted_variance() {
        let point = NtmParams::default();
        let rotor = NtmParams {
            rotor_diameter: 43.3,
            ..point
        };
        let n = point.validate().unwrap();
        let df = 1.0 / point.t_record;
        let (sigma, length) = (sigma_1(7.0, 0.16), kaimal_length(36.6));
        let (mut all, mut kept) = (0.0, 0.0);
        for k in 1..=frequency_count(n) {
            let f = k as f64 * df;
            let s = kaimal_spectrum(f, sigma, length, 7.0);
            all += s;
            kept += s * rotor_admittance(f, 43.3, 7.0, length);
        }
        let expected = sigma * (kept / all).sqrt();
        let (_, got) = mean_and_std(synthesize(&rotor).unwrap().node_speeds());
        assert!((got / expected - 1.0).abs() < 1e-9, "{got} vs {expected}");
        // The point wind is unchanged by the new parameter (bit for bit).
        let before = synthesize(&point).unwrap();
        assert!((mean_and_std(before.node_speeds()).1 - sigma).abs() < 1e-12);
        assert!(got < 0.95 * sigma);
    }

    #[test]
    fn sigma_and_length_follow_iec() {
        // 0.16 (0.75 * 7 + 5.6) = 0.16 * 10.85
        assert!((sigma_1(7.0, 0.16) - 1.736).abs() < 1e-12);
        assert!((sigma_1(15.0, 0.12) - 0.12 * 16.85).abs() < 1e-12);
        // z < 60 m: 8.1 * 0.7 * 36.6; z >= 60 m: 8.1 * 42.
        assert!((kaimal_length(36.6) - 207.522).abs() < 1e-9);
        assert!((kaimal_length(60.0) - 340.2).abs() < 1e-9);
        assert!((kaimal_length(90.0) - 340.2).abs() < 1e-9);
    }

    #[test]
    fn kaimal_spectrum_matches_formula_and_integrates_to_sigma_squared() {
        let (sigma, length, v) = (1.736, 207.522, 7.0);
        let a = length / v;
        for f in [0.001f64, 0.01, 0.1, 1.0, 10.0] {
            let reduced = 4.0 * f * a / (1.0 + 6.0 * f * a).powf(5.0 / 3.0);
            let s = kaimal_spectrum(f, sigma, length, v);
            assert!((f * s / (sigma * sigma) - reduced).abs() < 1e-14);
        }
        assert_eq!(kaimal_spectrum(-1.0, sigma, length, v), 0.0);
        // Integral over log-spaced f from 1e-7 to 1e5 Hz (trapezoid in ln f
        // of f S(f)); analytic tail beyond 1e5 Hz is (6 a 1e5)^(-2/3) ~ 1e-5.
        let steps = 20_000;
        let (lo, hi) = (1e-7f64.ln(), 1e5f64.ln());
        let h = (hi - lo) / steps as f64;
        let integrand = |x: f64| {
            let f = x.exp();
            f * kaimal_spectrum(f, sigma, length, v)
        };
        let mut integral = 0.5 * (integrand(lo) + integrand(hi));
        for i in 1..steps {
            integral += integrand(lo + i as f64 * h);
        }
        integral *= h;
        let ratio = integral / (sigma * sigma);
        assert!((ratio - 1.0).abs() < 1e-4, "integral / sigma^2 = {ratio}");
    }

    #[test]
    fn the_fft_plan_check_follows_the_grid_size_factors() {
        assert_eq!(fft_plan_points(12_000), 24_000);
        assert_eq!(fft_plan_points(1 << 22), 2 << 22);
        assert_eq!(fft_plan_points(31 * 1024), 2 * 31 * 1024);
        // 4194301 is prime: Bluestein's algorithm.
        assert_eq!(fft_plan_points(4_194_301), 12 * 4_194_301);
        assert_eq!(fft_plan_points(37 * 4), 12 * 37 * 4);
    }

    #[test]
    fn parameters_are_validated_with_named_errors() {
        let base = NtmParams::default();
        let cases: [(NtmParams, &str); 9] = [
            (NtmParams { v_hub: 0.0, ..base }, "V_hub"),
            (
                NtmParams {
                    v_hub: f64::NAN,
                    ..base
                },
                "V_hub",
            ),
            (
                NtmParams {
                    z_hub: -1.0,
                    ..base
                },
                "z_hub",
            ),
            (
                NtmParams {
                    i_ref: -0.1,
                    ..base
                },
                "I_ref",
            ),
            (
                NtmParams {
                    i_ref: f64::INFINITY,
                    ..base
                },
                "I_ref",
            ),
            (
                NtmParams {
                    t_record: 0.0,
                    ..base
                },
                "T_record",
            ),
            (NtmParams { dt: 0.0, ..base }, "dt"),
            (
                NtmParams {
                    t_record: 1e9,
                    dt: 1e-3,
                    ..base
                },
                "too many",
            ),
            (
                NtmParams {
                    t_record: 0.1,
                    ..base
                },
                "at least",
            ),
        ];
        for (params, expected) in cases {
            let err = synthesize(&params).unwrap_err();
            assert!(err.contains(expected), "{params:?}: {err}");
        }
        assert_eq!(base.validate(), Ok(12_000));
    }

    #[test]
    fn zero_turbulence_gives_constant_wind() {
        let record = synthesize(&NtmParams {
            i_ref: 0.0,
            ..NtmParams::default()
        })
        .unwrap();
        assert!(record.node_speeds().iter().all(|&v| v == 7.0));
        assert!(record.node_slopes().iter().all(|&d| d == 0.0));
    }

    #[test]
    fn phases_are_uniform_in_zero_two_pi() {
        let phases = random_phases(7, 100_000);
        assert!(phases.iter().all(|&p| (0.0..2.0 * PI).contains(&p)));
        let mean = phases.iter().sum::<f64>() / phases.len() as f64;
        // Uniform on [0, 2 pi): std of the mean = 2 pi / sqrt(12 * 1e5) ~ 0.0057.
        assert!((mean - PI).abs() < 0.03, "mean phase {mean}");
    }

    #[test]
    fn fft_synthesis_equals_explicit_sum_of_cosines() {
        // Catches sign, indexing and derivative conventions of the FFT path.
        for n in [32usize, 33] {
            let p = NtmParams {
                t_record: 16.0,
                dt: 16.0 / n as f64,
                seed: 5,
                ..NtmParams::default()
            };
            let raw = synthesize_raw(&p, n).unwrap();
            let df = 1.0 / p.t_record;
            let sigma = sigma_1(p.v_hub, p.i_ref);
            let length = kaimal_length(p.z_hub);
            let phases = random_phases(p.seed, frequency_count(n));
            for j in 0..n {
                let t = j as f64 * raw.dt;
                let (mut v, mut dv) = (0.0, 0.0);
                for (index, phase) in phases.iter().enumerate() {
                    let f = (index + 1) as f64 * df;
                    let a = (2.0 * kaimal_spectrum(f, sigma, length, p.v_hub) * df).sqrt();
                    let arg = 2.0 * PI * f * t + phase;
                    v += a * arg.cos();
                    dv -= a * 2.0 * PI * f * arg.sin();
                }
                assert!((raw.fluctuation[j] - v).abs() < 1e-12, "n {n} node {j}");
                assert!((raw.derivative[j] - dv).abs() < 1e-11, "n {n} node {j}");
            }
        }
    }

    #[test]
    fn unscaled_variance_is_the_discrete_spectrum_sum_and_the_rescale_is_small() {
        // The unscaled record's variance is sum_k A_k^2 / 2 = sum_k S(f_k) df
        // (Parseval), independent of the seed; the rescale to sigma_1 only
        // restores the truncated tails. A wrong amplitude convention (e.g.
        // a lost factor 2) would show up here even though `synthesize`
        // rescales it away.
        let p = NtmParams::default();
        let n = p.validate().unwrap();
        let df = 1.0 / p.t_record;
        let sigma = sigma_1(p.v_hub, p.i_ref);
        let length = kaimal_length(p.z_hub);
        let discrete: f64 = (1..=frequency_count(n))
            .map(|k| kaimal_spectrum(k as f64 * df, sigma, length, p.v_hub) * df)
            .sum();
        for seed in [1, 2, 3] {
            let raw = synthesize_raw(&NtmParams { seed, ..p }, n).unwrap();
            let (mean, std) = mean_and_std(&raw.fluctuation);
            assert!(mean.abs() < 1e-12);
            assert!((std * std / discrete - 1.0).abs() < 1e-10);
        }
        let captured = discrete / (sigma * sigma);
        // Measured 0.902: lost below df/2 ~ 1 - (1 + 3 df L/V)^(-2/3) = 8.8 %,
        // above 10 Hz (1 + 60 L/V)^(-2/3) ~ 0.8 %, plus the discretisation.
        assert!(
            (0.88..0.93).contains(&captured),
            "captured variance fraction {captured}"
        );
    }

    #[test]
    fn mean_and_sigma_are_exact_across_seeds() {
        let target = sigma_1(7.0, 0.16);
        for seed in 1..=20 {
            let record = synthesize(&paper_case(seed)).unwrap();
            assert_eq!(record.len(), 12_000);
            assert!((record.duration() - 600.0).abs() < 1e-9);
            let (mean, std) = record.mean_and_std();
            assert!((mean - 7.0).abs() < 1e-12, "seed {seed}: mean {mean}");
            assert!((std - target).abs() < 1e-12, "seed {seed}: std {std}");
            // The interpolant between nodes has (almost) the same statistics.
            let fine: Vec<f64> = (0..60_000)
                .map(|i| record.eval(i as f64 * 0.01).0)
                .collect();
            let (fine_mean, fine_std) = mean_and_std(&fine);
            assert!((fine_mean - 7.0).abs() < 1e-3, "seed {seed}");
            assert!((fine_std / target - 1.0).abs() < 2e-3, "seed {seed}");
        }
    }

    #[test]
    fn synthesis_is_deterministic_per_seed_and_seeds_differ() {
        let a = synthesize(&paper_case(1)).unwrap();
        let b = synthesize(&paper_case(1)).unwrap();
        assert_eq!(a, b, "same seed must give a bit-identical record");
        let bits =
            |r: &WindRecord| -> Vec<u64> { r.node_speeds().iter().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&a), bits(&b));
        let c = synthesize(&paper_case(2)).unwrap();
        let differing = a
            .node_speeds()
            .iter()
            .zip(c.node_speeds())
            .filter(|(x, y)| (*x - *y).abs() > 1e-6)
            .count();
        assert!(differing > 11_000, "seeds 1 and 2 too similar: {differing}");
    }

    #[test]
    fn golden_first_samples_seed_1() {
        // Pinned from this implementation (paper case, seed 1). A change of
        // the RNG, its mapping to phases, the FFT convention, the amplitude
        // formula or the rescale changes these. The phases are exact on
        // every platform; the samples may differ in the last bits because
        // rustfft picks SIMD kernels by CPU, hence the 1e-12 tolerance.
        const SPEEDS: [f64; 5] = [
            6.402223115001758,
            6.034276395914436,
            6.208259105709545,
            6.060730118300309,
            5.968736779235128,
        ];
        const SLOPES: [f64; 5] = [
            -8.042911603046303,
            1.1156139135826053e-1,
            7.953370781256546e-1,
            -3.170081879550697,
            -1.909881122720166,
        ];
        let phases = random_phases(1, 3);
        let phase_bits: Vec<u64> = phases.iter().map(|p| p.to_bits()).collect();
        assert_eq!(
            phase_bits,
            [
                4612876977353113587,
                4602724447292149450,
                4615622835906669942
            ]
        );
        let record = synthesize(&paper_case(1)).unwrap();
        for i in 0..5 {
            assert!(
                (record.node_speeds()[i] - SPEEDS[i]).abs() < 1e-12,
                "v[{i}]"
            );
            // Slopes are ~5x larger and sum high-frequency terms: 1e-11.
            assert!(
                (record.node_slopes()[i] - SLOPES[i]).abs() < 1e-11,
                "dv_dt[{i}]"
            );
        }
    }

    /// One-sided Welch PSD [m^2/s^2/Hz] of `x` sampled at `dt` \[s\]: Hann
    /// segments of `segment` points, 50 % overlap, mean removed per segment.
    /// Returns (frequency step \[Hz\], PSD per bin k = 0..segment/2, segments).
    fn welch(x: &[f64], dt: f64, segment: usize) -> (Vec<f64>, usize) {
        let window: Vec<f64> = (0..segment)
            .map(|i| 0.5 * (1.0 - (2.0 * PI * i as f64 / segment as f64).cos()))
            .collect();
        let window_power: f64 = window.iter().map(|w| w * w).sum();
        let fft = FftPlanner::<f64>::new().plan_fft_forward(segment);
        let mut psd = vec![0.0; segment / 2 + 1];
        let mut count = 0;
        let mut start = 0;
        let mut buffer = vec![Complex64::new(0.0, 0.0); segment];
        while start + segment <= x.len() {
            let chunk = &x[start..start + segment];
            let mean = chunk.iter().sum::<f64>() / segment as f64;
            for (b, (v, w)) in buffer.iter_mut().zip(chunk.iter().zip(&window)) {
                *b = Complex64::new((v - mean) * w, 0.0);
            }
            fft.process(&mut buffer);
            for (k, p) in psd.iter_mut().enumerate() {
                let one_sided = if k == 0 || 2 * k == segment { 1.0 } else { 2.0 };
                *p += one_sided * buffer[k].norm_sqr() * dt / window_power;
            }
            count += 1;
            start += segment / 2;
        }
        for p in &mut psd {
            *p /= count as f64;
        }
        (psd, count)
    }

    #[test]
    fn welch_spectrum_matches_kaimal_in_octave_bands() {
        // 20 seeds x 600 s; Welch segments of 2048 points (102.4 s,
        // df = 9.77 mHz), 50 % overlap -> 10 segments per record, K = 200.
        //
        // Tolerance: a band average of a Welch estimate has relative
        // standard error ~ 1 / sqrt(K_eff * B_eff), with K_eff ~ 0.9 K
        // (Hann, 50 % overlap: Welch 1967) and B_eff = bins / 1.5 (the Hann
        // window's equivalent noise bandwidth is 1.5 bins, so neighbouring
        // bins are correlated). We allow 4 standard errors plus 3 % for the
        // window's smoothing bias on the curved spectrum. The lowest band
        // (2 bins) then allows ~30 %, the 0.64-1.28 Hz band ~7 %.
        //
        // The target is the Kaimal spectrum times the synthesis's
        // (seed-independent) rescale factor, i.e. sigma_1^2 / sum_k S_k df;
        // the factor itself is checked in
        // `unscaled_variance_is_the_discrete_spectrum_sum_and_the_rescale_is_small`.
        let seeds = 20;
        let segment = 2048;
        let base = NtmParams::default();
        let n = base.validate().unwrap();
        let sigma = sigma_1(base.v_hub, base.i_ref);
        let length = kaimal_length(base.z_hub);
        let df_record = 1.0 / base.t_record;
        let discrete: f64 = (1..=frequency_count(n))
            .map(|k| kaimal_spectrum(k as f64 * df_record, sigma, length, base.v_hub) * df_record)
            .sum();
        let rescale = sigma * sigma / discrete;

        let mut average = vec![0.0; segment / 2 + 1];
        let mut segments = 0;
        for seed in 1..=seeds {
            let record = synthesize(&NtmParams { seed, ..base }).unwrap();
            let (psd, count) = welch(record.node_speeds(), base.dt, segment);
            for (a, p) in average.iter_mut().zip(&psd) {
                *a += p / seeds as f64;
            }
            segments += count;
        }
        assert_eq!(segments, 200);
        let df = 1.0 / (segment as f64 * base.dt);
        let mut band_low = 0.02;
        let mut worst_in_errors: f64 = 0.0;
        while band_low < 5.0 {
            let band_high = 2.0 * band_low;
            let bins: Vec<usize> = (1..segment / 2)
                .filter(|&k| {
                    let f = k as f64 * df;
                    f >= band_low && f < band_high
                })
                .collect();
            let estimate = bins.iter().map(|&k| average[k]).sum::<f64>() / bins.len() as f64;
            let target = bins
                .iter()
                .map(|&k| rescale * kaimal_spectrum(k as f64 * df, sigma, length, base.v_hub))
                .sum::<f64>()
                / bins.len() as f64;
            let standard_error = 1.0 / (0.9 * segments as f64 * bins.len() as f64 / 1.5).sqrt();
            let deviation = estimate / target - 1.0;
            worst_in_errors = worst_in_errors.max(deviation.abs() / standard_error);
            println!(
                "band {band_low:.3}-{band_high:.3} Hz: {} bins, estimate/target - 1 = {deviation:+.4} \
                 (standard error {standard_error:.4})",
                bins.len()
            );
            assert!(
                deviation.abs() < 4.0 * standard_error + 0.03,
                "band {band_low}-{band_high} Hz: Welch / Kaimal - 1 = {deviation}, \
                 standard error {standard_error}"
            );
            band_low = band_high;
        }
        println!("worst deviation: {worst_in_errors:.2} standard errors; rescale {rescale:.4}");
    }

    #[test]
    fn full_record_periodogram_equals_amplitudes() {
        // The record holds exactly one period, so its DFT at bin k returns
        // (scale * A_k / 2) e^{i phi_k} * N exactly: a seed-independent check
        // of the amplitude formula sqrt(2 S df), the phases and the rescale.
        let p = NtmParams::default();
        let n = p.validate().unwrap();
        let record = synthesize(&p).unwrap();
        let raw = synthesize_raw(&p, n).unwrap();
        let scale = sigma_1(p.v_hub, p.i_ref) / mean_and_std(&raw.fluctuation).1;
        let mut buffer: Vec<Complex64> = record
            .node_speeds()
            .iter()
            .map(|&v| Complex64::new(v - p.v_hub, 0.0))
            .collect();
        FftPlanner::<f64>::new()
            .plan_fft_forward(n)
            .process(&mut buffer);
        let phases = random_phases(p.seed, frequency_count(n));
        let sigma = sigma_1(p.v_hub, p.i_ref);
        let length = kaimal_length(p.z_hub);
        let df = 1.0 / p.t_record;
        for k in [1usize, 2, 10, 100, 1000, 5999] {
            let expected_amplitude =
                scale * (2.0 * kaimal_spectrum(k as f64 * df, sigma, length, p.v_hub) * df).sqrt();
            let measured = buffer[k] * (2.0 / n as f64);
            assert!(
                (measured.norm() / expected_amplitude - 1.0).abs() < 1e-9,
                "bin {k}"
            );
            let phase_error = (measured.arg() - phases[k - 1]).rem_euclid(2.0 * PI);
            assert!(phase_error.min(2.0 * PI - phase_error) < 1e-8, "bin {k}");
        }
        assert!(buffer[0].norm() < 1e-8, "no mean in the fluctuation");
        assert!(buffer[n / 2].norm() < 1e-8, "Nyquist term left out");
    }

    #[test]
    fn synthesised_record_is_periodic_and_smooth_at_the_seam() {
        let record = synthesize(&NtmParams::default()).unwrap();
        let period = 600.0;
        for t in [0.0, 0.013, 17.3, 599.99] {
            let (v, dv) = record.eval(t);
            let (v_wrapped, dv_wrapped) = record.eval(t + 3.0 * period);
            assert!((v - v_wrapped).abs() < 1e-9 && (dv - dv_wrapped).abs() < 1e-7);
        }
        let (v_before, dv_before) = record.eval(period - 1e-9);
        let (v_after, dv_after) = record.eval(period + 1e-9);
        assert!((v_before - v_after).abs() < 1e-7);
        assert!((dv_before - dv_after).abs() < 1e-5);
        // dv_dt is the derivative of v along the synthesised record too.
        let h = 1e-6;
        for i in 0..500 {
            let t = 1.2345 * i as f64;
            let central = (record.eval(t + h).0 - record.eval(t - h).0) / (2.0 * h);
            let dv = record.eval(t).1;
            assert!((dv - central).abs() < 1e-4 * (1.0 + dv.abs()), "t = {t}");
        }
    }
}
