//! The analytic C_P(lambda, beta) surface of the 2-bladed NREL CART.
//!
//! # Form
//! Heier / Slootweg exponential fit (see the crate docs for the sources), with
//! `beta` converted to degrees inside and the tip-speed ratio scaled by
//! [`LAMBDA_SCALE`] so the peak at fine pitch is at [`LAMBDA_OPT`] `= 7.7`:
//!
//! ```text
//! F(lambda_m, beta) = c1 (c2 x - c3 beta - c4) exp(-c5 x) + c6 lambda_m,
//! x = 1/lambda_i = 1/(lambda_m + 0.08 beta) - 0.035/(beta^3 + 1)
//! (c1..c6) = (0.5176, 116, 0.4, 5, 21, 0.0068)
//! ```
//!
//! # Edge behaviour (every input gives a finite value, never NaN)
//! * `lambda -> 0`: at `beta = 0` the denominator `lambda_m + 0.08 beta`
//!   vanishes and `x -> +inf`; the exponential term tends to zero faster than
//!   `x` grows, so it is taken as exactly zero once `exp(-c5 x)` underflows.
//!   At `beta > 0` the fit leaves a small spurious `C_P(0, beta) != 0`, which
//!   would make `C_Q = C_P/lambda` infinite at standstill although `P = T omega`
//!   forces `C_P(0) = 0`. That residual is removed smoothly:
//!   `C_P = F(lambda_m) - F_exp(0, beta) exp(-lambda_m / LAMBDA_DECAY)` with
//!   `LAMBDA_DECAY = 1`. At `beta = 0` the residual is exactly zero (the
//!   peak is untouched); at `beta <= 10 deg` it is below 1e-9.
//! * The torque coefficient [`cq`] `= C_P / lambda` has the finite limit
//!   `LAMBDA_SCALE * dC_P/dlambda_m (0)` at `lambda = 0` (`0.0068 * LAMBDA_SCALE`
//!   at fine pitch), so a rotor at standstill feels a finite starting torque.
//! * High tip-speed ratio: the fit goes strongly negative beyond about
//!   `lambda = 12` (about -0.45 at twice `lambda_opt`) and, far out, turns up
//!   again and becomes positive near `lambda_m = 1400`, which is unphysical.
//!   Negative values are therefore compressed smoothly (C2 at zero) into
//!   `(-CP_BRAKING_LIMIT, 0]` by `-m tanh(-C_P/m)`, `m = 0.2`: a rotor
//!   spinning fast in light wind is braked by the air, moderately. The model
//!   tip-speed ratio is capped at `LAMBDA_M_CAP = 100`, where the compressed
//!   value is already `-0.2` to machine precision, so the cap adds no kink.
//! * Negative `lambda` is treated as 0, pitch is clamped to `[0, 90] deg`
//!   (the fit is singular at `beta = -1 deg`), NaN inputs are treated as 0.
//!
//! Note: through the `0.035/(beta^3 + 1)` term the surface changes quickly
//! with pitch between 0 and about 2 deg at high tip-speed ratio (e.g.
//! C_P(12, 0) = 0.11 but C_P(12, 1 deg) = 0.33); tables written from it need
//! pitch steps of a fraction of a degree there.
//!
//! The fit is validated only for about `beta in [0, 30] deg`, `lambda in [2, 13]`;
//! elsewhere it is a smooth finite continuation for numerical robustness.

use std::f64::consts::PI;

/// Optimal tip-speed ratio of the CART at fine pitch (paper Table I).
pub const LAMBDA_OPT: f64 = 7.7;

/// Tip-speed ratio at which the unscaled Heier/Slootweg curve peaks at
/// `beta = 0` (root of dF/dlambda, computed to 40 digits with mpmath and
/// re-checked by the unit tests).
const LAMBDA_M_PEAK: f64 = 8.100_117_238_319_016;

/// Scale from the physical tip-speed ratio to the fit's: `lambda_m = LAMBDA_SCALE * lambda`.
/// Equals `8.1001172383190161 / 7.7 = 1.0519632777037683`.
pub const LAMBDA_SCALE: f64 = LAMBDA_M_PEAK / LAMBDA_OPT;

/// Magnitude bound of negative (braking) C_P: values are compressed into
/// `(-CP_BRAKING_LIMIT, 0]`.
pub const CP_BRAKING_LIMIT: f64 = 0.2;

const C1: f64 = 0.5176;
const C2: f64 = 116.0;
const C3: f64 = 0.4;
const C4: f64 = 5.0;
const C5: f64 = 21.0;
const C6: f64 = 0.0068;
/// Decay constant (in model tip-speed ratio) of the residual removal at lambda -> 0.
const LAMBDA_DECAY: f64 = 1.0;
/// Cap on the model tip-speed ratio (see the module docs).
const LAMBDA_M_CAP: f64 = 100.0;
/// Above this `x = 1/lambda_i`, `exp(-C5 x)` is below 1e-310: the term is zero.
const X_UNDERFLOW: f64 = 34.0;
/// Below this tip-speed ratio [`cq`] returns its limit instead of `C_P/lambda`.
const LAMBDA_CQ_LIMIT: f64 = 1e-6;
/// Pitch range of the fit, degrees.
const BETA_MAX_DEG: f64 = 90.0;

/// Pitch in radians to the clamped degrees the fit uses.
fn beta_degrees(beta_rad: f64) -> f64 {
    if beta_rad.is_nan() {
        return 0.0;
    }
    beta_rad.to_degrees().clamp(0.0, BETA_MAX_DEG)
}

/// `x = 1/lambda_i`, or `None` when it is so large that the exponential term
/// vanishes (including the singular point `lambda_m + 0.08 beta = 0`).
fn inverse_lambda_i(lambda_m: f64, beta_deg: f64) -> Option<f64> {
    let denom = lambda_m + 0.08 * beta_deg;
    if denom <= 0.0 {
        return None;
    }
    // At fine pitch 0.035 / (0^3 + 1) is 0.035 exactly: no division on the hot path.
    let pitch_term = if beta_deg == 0.0 {
        0.035
    } else {
        0.035 / (beta_deg.powi(3) + 1.0)
    };
    let x = 1.0 / denom - pitch_term;
    (x <= X_UNDERFLOW).then_some(x)
}

/// The exponential term `c1 (c2 x - c3 beta - c4) exp(-c5 x)`.
fn exp_term(lambda_m: f64, beta_deg: f64) -> f64 {
    match inverse_lambda_i(lambda_m, beta_deg) {
        Some(x) => C1 * (C2 * x - C3 * beta_deg - C4) * (-C5 * x).exp(),
        None => 0.0,
    }
}

/// d(exp_term)/d(lambda_m).
fn exp_term_slope(lambda_m: f64, beta_deg: f64) -> f64 {
    match inverse_lambda_i(lambda_m, beta_deg) {
        Some(x) => {
            let denom = lambda_m + 0.08 * beta_deg;
            let dx = -1.0 / (denom * denom);
            C1 * (-C5 * x).exp() * (C2 - C5 * (C2 * x - C3 * beta_deg - C4)) * dx
        }
        None => 0.0,
    }
}

/// The fit with the `lambda = 0` residual removed, before the braking compression.
fn raw_cp(lambda_m: f64, beta_deg: f64) -> f64 {
    let residual = exp_term(0.0, beta_deg);
    let cp = exp_term(lambda_m, beta_deg) + C6 * lambda_m;
    if residual == 0.0 {
        // Fine pitch: nothing to remove (and no exponential to evaluate).
        cp
    } else {
        cp - residual * (-lambda_m / LAMBDA_DECAY).exp()
    }
}

/// Smooth compression of negative values into `(-CP_BRAKING_LIMIT, 0]`; identity for `c >= 0`.
fn compress_braking(c: f64) -> f64 {
    if c >= 0.0 {
        c
    } else {
        -CP_BRAKING_LIMIT * (-c / CP_BRAKING_LIMIT).tanh()
    }
}

/// Power coefficient `C_P(lambda, beta)` of the built-in CART surface.
///
/// `lambda` is the tip-speed ratio `omega_r R / v` \[-\], `beta_rad` the blade
/// pitch \[rad\]. Finite for every input (see the module docs for the edges).
pub fn cp(lambda: f64, beta_rad: f64) -> f64 {
    let lambda = if lambda.is_nan() {
        0.0
    } else {
        lambda.max(0.0)
    };
    let lambda_m = (LAMBDA_SCALE * lambda).min(LAMBDA_M_CAP);
    compress_braking(raw_cp(lambda_m, beta_degrees(beta_rad)))
}

/// Torque coefficient `C_Q = C_P / lambda` \[-\], with its finite limit at
/// `lambda -> 0` (`LAMBDA_SCALE * dC_P/dlambda_m` at zero, since `C_P(0) = 0`).
///
/// Aerodynamic torque is `T_a = 1/2 rho pi R^3 C_Q v^2`.
pub fn cq(lambda: f64, beta_rad: f64) -> f64 {
    let lambda = if lambda.is_nan() {
        0.0
    } else {
        lambda.max(0.0)
    };
    if lambda >= LAMBDA_CQ_LIMIT {
        return cp(lambda, beta_rad) / lambda;
    }
    let beta_deg = beta_degrees(beta_rad);
    // raw_cp(0) = 0 and compress_braking'(0) = 1, so dC_P/dlambda = LAMBDA_SCALE * raw_cp'(0).
    let slope_m = exp_term_slope(0.0, beta_deg) + C6 + exp_term(0.0, beta_deg) / LAMBDA_DECAY;
    LAMBDA_SCALE * slope_m
}

/// `(C_P, C_Q)` of [`cp`] and [`cq`] from one evaluation of the surface.
pub fn cp_cq(lambda: f64, beta_rad: f64) -> (f64, f64) {
    let lambda = if lambda.is_nan() {
        0.0
    } else {
        lambda.max(0.0)
    };
    let c_p = cp(lambda, beta_rad);
    if lambda >= LAMBDA_CQ_LIMIT {
        (c_p, c_p / lambda)
    } else {
        (c_p, cq(lambda, beta_rad))
    }
}

/// Bounds on |dC_Q/dlambda| \[-\] over all `lambda >= 0`: for pitch up to
/// [`LOW_PITCH_RAD`] (the largest slope, 0.022, is at lambda = 3.7 at fine
/// pitch) and for any pitch (the residual removal dominates near standstill at
/// high pitch, slope 2.0 at 90 deg); checked by a scan in the tests. They bound
/// dT_a/domega = 1/2 rho pi R^4 v C_Q' for a stiffness estimate.
pub const CQ_SLOPE_BOUND_LOW_PITCH: f64 = 0.03;
pub const CQ_SLOPE_BOUND: f64 = 2.5;
/// Pitch \[rad\] up to which [`CQ_SLOPE_BOUND_LOW_PITCH`] holds (5 deg).
pub const LOW_PITCH_RAD: f64 = 5.0 * PI / 180.0;

/// Peak power coefficient at fine pitch, `C_P(LAMBDA_OPT, 0) = 0.480011903`.
pub fn cp_max() -> f64 {
    cp(LAMBDA_OPT, 0.0)
}

/// Optimal-mode gain \[N.m.s^2/rad^2\] of a rotor whose C_P curve peaks at
/// `cp_max` \[-\] at the tip-speed ratio `lambda_opt` \[-\]:
/// `K_opt = 1/2 rho pi R^5 C_Pmax / lambda_opt^3`, with `rho` the air density
/// \[kg/m^3\] and `radius` the rotor radius R \[m\]. `K_opt omega^2` is the
/// aerodynamic torque on the C_P peak (lambda = lambda_opt), so the baseline
/// indirect speed control `T_g = K_opt omega^2 - K_T omega` holds the steady
/// state of Eq. (1) there.
pub fn optimal_mode_gain(rho: f64, radius: f64, cp_max: f64, lambda_opt: f64) -> f64 {
    0.5 * rho * PI * radius.powi(5) * cp_max / lambda_opt.powi(3)
}

/// [`optimal_mode_gain`] of the built-in surface (peak [`cp_max`] at
/// [`LAMBDA_OPT`]) \[N.m.s^2/rad^2\], with `rho` the air density \[kg/m^3\]
/// and `radius` the rotor radius \[m\].
pub fn k_opt(rho: f64, radius: f64) -> f64 {
    optimal_mode_gain(rho, radius, cp_max(), LAMBDA_OPT)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central-difference dC_P/dlambda.
    fn dcp(lambda: f64, beta: f64, h: f64) -> f64 {
        (cp(lambda + h, beta) - cp(lambda - h, beta)) / (2.0 * h)
    }

    #[test]
    fn torque_coefficient_slope_bounds_hold() {
        let slope = |l: f64, b: f64| ((cq(l + 1e-6, b) - cq(l, b)) / 1e-6).abs();
        let mut low: f64 = 0.0;
        for ib in 0..=100 {
            let b = LOW_PITCH_RAD * ib as f64 / 100.0;
            for i in 0..30_000 {
                low = low.max(slope(i as f64 * 0.002, b));
            }
        }
        assert!(low < CQ_SLOPE_BOUND_LOW_PITCH, "{low}");
        assert!(low > 0.5 * CQ_SLOPE_BOUND_LOW_PITCH, "bound loose: {low}");
        let mut any: f64 = 0.0;
        for ib in 0..=90 {
            let b = (ib as f64).to_radians();
            for i in 0..6_000 {
                any = any.max(slope(i as f64 * 0.01, b));
            }
        }
        assert!(any < CQ_SLOPE_BOUND && any > 1.5, "{any}");
    }

    #[test]
    fn cp_cq_is_cp_and_cq_from_one_evaluation() {
        for beta in [0.0, 0.01, 0.1, 0.5] {
            for lambda in [
                0.0,
                1e-9,
                1e-6,
                0.3,
                2.0,
                7.7,
                12.0,
                40.0,
                150.0,
                -1.0,
                f64::NAN,
            ] {
                assert_eq!(
                    cp_cq(lambda, beta),
                    (cp(lambda, beta), cq(lambda, beta)),
                    "lambda {lambda}, beta {beta}"
                );
            }
        }
    }

    #[test]
    fn peak_at_fine_pitch_is_at_lambda_opt() {
        // Bisection on the sign of the derivative, independent of LAMBDA_M_PEAK.
        let slope = |lambda: f64| dcp(lambda, 0.0, 1e-5);
        let (lo, hi) = (5.0, 10.0);
        assert!(slope(lo) > 0.0 && slope(hi) < 0.0);
        let lambda_peak = numerics::bisect(slope, lo, hi, 60);
        assert!(
            (lambda_peak - LAMBDA_OPT).abs() < 1e-6,
            "peak at {lambda_peak}"
        );
        // Documented C_Pmax, and it is a maximum over a coarse scan too.
        assert!(
            (cp_max() - 0.480_011_903).abs() < 1e-9,
            "C_Pmax = {}",
            cp_max()
        );
        for k in 0..=3000 {
            let lambda = k as f64 * 0.01;
            assert!(
                cp(lambda, 0.0) <= cp_max() + 1e-15,
                "C_P({lambda}) above the peak"
            );
        }
    }

    #[test]
    fn lambda_scale_matches_the_unscaled_peak() {
        // The unscaled fit's own derivative vanishes at LAMBDA_M_PEAK.
        let f = |lm: f64| raw_cp(lm, 0.0);
        let h = 1e-5;
        let slope = (f(LAMBDA_M_PEAK + h) - f(LAMBDA_M_PEAK - h)) / (2.0 * h);
        assert!(slope.abs() < 1e-10, "slope {slope}");
        assert!((LAMBDA_SCALE - 1.051_963_277_703_768_3).abs() < 1e-15);
    }

    #[test]
    fn finite_and_smooth_on_a_dense_grid() {
        let betas_deg = [0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 45.0, 90.0];
        for &bd in &betas_deg {
            let beta = f64::to_radians(bd);
            let mut prev_slope: Option<f64> = None;
            let h = 1e-4;
            let mut lambda = 0.0;
            while lambda < 40.0 {
                let c = cp(lambda, beta);
                let q = cq(lambda, beta);
                assert!(c.is_finite() && q.is_finite(), "beta {bd}: lambda {lambda}");
                assert!(
                    (-CP_BRAKING_LIMIT..0.5).contains(&c),
                    "C_P({lambda}, {bd}) = {c}"
                );
                // C1: the one-sided slopes agree (no kinks), and slopes change gradually.
                if lambda > h {
                    let left = (c - cp(lambda - h, beta)) / h;
                    let right = (cp(lambda + h, beta) - c) / h;
                    assert!((left - right).abs() < 1e-3, "kink at {lambda}, beta {bd}");
                    if let Some(p) = prev_slope {
                        assert!(
                            (right - p).abs() < 0.05,
                            "slope jump at {lambda}, beta {bd}: {p} -> {right}"
                        );
                    }
                    prev_slope = Some(right);
                }
                lambda += 0.01;
            }
            for lambda in [
                0.0,
                1e-300,
                1e-12,
                1e-7,
                1e-3,
                50.0,
                99.0,
                1e3,
                1e6,
                1e300,
                f64::INFINITY,
            ] {
                let (c, q) = (cp(lambda, beta), cq(lambda, beta));
                assert!(
                    c.is_finite() && q.is_finite(),
                    "lambda {lambda}, beta {bd}: {c} {q}"
                );
            }
        }
        // Very high TSR: braking, bounded, and it never turns positive again.
        for lambda in [20.0, 100.0, 1e3, 1e4, 1e8] {
            let c = cp(lambda, 0.0);
            assert!(
                c < -0.19 && c > -CP_BRAKING_LIMIT - 1e-12,
                "C_P({lambda}) = {c}"
            );
        }
        assert!(cp(f64::NAN, f64::NAN).is_finite() && cq(f64::NAN, 0.0).is_finite());
        assert!(cp(-3.0, -0.5).is_finite());
    }

    #[test]
    fn cp_vanishes_at_standstill_and_cq_has_its_limit() {
        for bd in [0.0, 5.0, 20.0, 30.0, 60.0] {
            let beta = f64::to_radians(bd);
            assert!(
                cp(0.0, beta).abs() < 1e-15,
                "C_P(0, {bd}) = {}",
                cp(0.0, beta)
            );
            // C_Q is continuous across the switch to its limit.
            let limit = cq(0.0, beta);
            let near = cq(2e-6, beta);
            assert!(
                (limit - near).abs() < 1e-4 * limit.abs().max(1e-3),
                "{bd}: {limit} vs {near}"
            );
        }
        assert!((cq(0.0, 0.0) - C6 * LAMBDA_SCALE).abs() < 1e-15);
        // C_Q = C_P / lambda away from zero.
        assert!((cq(7.7, 0.0) - cp_max() / 7.7).abs() < 1e-15);
    }

    #[test]
    fn k_opt_of_the_cart() {
        let k = k_opt(1.225, 21.65);
        let expected = 0.5 * 1.225 * PI * 21.65f64.powi(5) * 0.480_011_903 / 7.7f64.powi(3);
        assert!((k / expected - 1.0).abs() < 1e-9);
        // 9623.33 N.m.s^2/rad^2 for the CART at sea-level density.
        assert!((k - 9623.33).abs() < 0.01, "{k}");
    }
}
