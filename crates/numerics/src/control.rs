//! Step-size control shared by both methods: the error norm, the growth and
//! reduction factors, the next step towards the end of the span, and the
//! starting step.
//!
//! The elementary controller of E. Hairer, S. P. Nørsett and G. Wanner,
//! *Solving Ordinary Differential Equations I*, 2nd ed., Springer 1993,
//! Sect. II.4 ("Automatic Step Size Control"): with `err` the scaled RMS norm
//! of the local error estimate of order `q` (`err ~ h^q`), a step is accepted when
//! `err ≤ 1`, and the next step is
//!
//! ```text
//! h_new = h · min(fac_max, max(fac_min, fac · err^(-1/q)))
//! ```
//!
//! with the safety factor `fac` = [`SAFETY`] and the limits [`MIN_GROWTH`],
//! [`MAX_GROWTH`] after an accepted step, 0.1 and 0.5 after a rejected one.

use crate::system::{IntegrationError, OdeStats, Tolerances};

/// Internal steps (accepted and rejected) allowed in one call.
const MAX_STEPS: u32 = 1_000_000;

/// Safety factor and growth limits of the step-size controller.
const SAFETY: f64 = 0.8;
const MIN_GROWTH: f64 = 0.2;
const MAX_GROWTH: f64 = 5.0;

/// RMS over components of `err_i / (atol_i + rtol max(|y_i|, |y_new_i|))`.
#[inline]
pub(crate) fn error_norm<const N: usize>(
    err: &[f64; N],
    y: &[f64; N],
    y_new: &[f64; N],
    tol: &Tolerances<N>,
) -> f64 {
    let mut err2 = 0.0;
    for i in 0..N {
        let sc = tol.atol[i] + tol.rtol * y[i].abs().max(y_new[i].abs());
        let r = err[i] / sc;
        err2 += r * r;
    }
    (err2 / N as f64).sqrt()
}

/// `err^(-1/q)` (`err > 0`), without `powf` for the orders 3 and 4.
#[inline]
fn inverse_root(err: f64, q: i32) -> f64 {
    match q {
        4 => 1.0 / err.sqrt().sqrt(),
        3 => 1.0 / err.cbrt(),
        q => err.powf(-1.0 / q as f64),
    }
}

/// Step growth after an accepted step with error norm `err` of order `q`.
#[inline]
pub(crate) fn accept_factor(err: f64, q: i32) -> f64 {
    // Below this the growth is capped anyway: no root to take.
    if err <= (SAFETY / MAX_GROWTH).powi(q) {
        MAX_GROWTH
    } else {
        (SAFETY * inverse_root(err, q)).clamp(MIN_GROWTH, MAX_GROWTH)
    }
}

/// Step reduction after a rejected step (finite `err > 1`).
#[inline]
pub(crate) fn reject_factor(err: f64, q: i32) -> f64 {
    (SAFETY * inverse_root(err, q)).clamp(0.1, 0.5)
}

/// The step after a rejection: the controller's reduction of a finite `err`,
/// a tenth of the step when the step produced NaN or infinity.
#[inline]
pub(crate) fn step_after_reject(h_step: f64, err: f64, finite: bool, q: i32) -> f64 {
    h_step * if finite { reject_factor(err, q) } else { 0.1 }
}

/// The next internal step from `t` towards `t1` with the controller's proposal
/// `h`: `None` once at `t1` (what is left is below the resolution of `t`), else
/// `(h_step, last)`, a step that would leave a sliver of the span stretched to
/// the end. Errors when the step size underflows or the step count runs out.
#[inline]
pub(crate) fn next_step(
    t: f64,
    t1: f64,
    span: f64,
    h: f64,
    stats: &OdeStats,
) -> Result<Option<(f64, bool)>, IntegrationError> {
    if stats.accepted + stats.rejected >= MAX_STEPS {
        return Err(IntegrationError::TooManySteps { t });
    }
    let remaining = t1 - t;
    if t >= t1 || remaining <= 4.0 * f64::EPSILON * t.abs().max(t1.abs()) {
        return Ok(None);
    }
    let last = h >= remaining * 0.999;
    let h_step = if last { remaining } else { h.min(remaining) };
    if h_step <= 16.0 * f64::EPSILON * t.abs().max(span) {
        return Err(IntegrationError::StepTooSmall { t });
    }
    Ok(Some((h_step, last)))
}

/// The proposal after accepting a step `h_step` taken with the proposal `h` and
/// growth `fac`. A final step cut short to land on `t1` says nothing against
/// the step the controller had proposed: that proposal is kept for the next call.
#[inline]
pub(crate) fn proposal_after_accept(h: f64, h_step: f64, fac: f64) -> f64 {
    if h_step < h && fac >= 1.0 {
        h.max(h_step * fac)
    } else {
        h_step * fac
    }
}

pub(crate) fn all_finite(a: &[f64]) -> bool {
    a.iter().all(|v| v.is_finite())
}

/// The first step of a call without a carried proposal: with `d` the scaled
/// RMS norm of `f(t0, y)` (the norm of [`error_norm`] at `y`), `0.1 ·
/// min(d^(-1/3), 1/d)`, in the spirit of Hairer, Nørsett & Wanner's starting
/// step (Sect. II.4), and at most the span.
pub(crate) fn initial_step<const N: usize>(
    y: &[f64; N],
    f: &[f64; N],
    tol: &Tolerances<N>,
    span: f64,
) -> f64 {
    let mut d = 0.0;
    for i in 0..N {
        let sc = tol.atol[i] + tol.rtol * y[i].abs();
        d += (f[i] / sc).powi(2);
    }
    let d = (d / N as f64).sqrt();
    let h = if d > 1e-10 {
        0.1 * d.powf(-1.0 / 3.0).min(1.0 / d)
    } else {
        span
    };
    h.min(span).max(span * 1e-9)
}

/// The carried proposal `h_guess` if there is one, else [`initial_step`].
#[inline]
pub(crate) fn first_step<const N: usize>(
    h_guess: f64,
    y: &[f64; N],
    f: &[f64; N],
    tol: &Tolerances<N>,
    span: f64,
) -> f64 {
    if h_guess > 0.0 {
        h_guess
    } else {
        initial_step(y, f, tol, span)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_is_capped_and_follows_the_order() {
        assert_eq!(accept_factor(0.0, 4), MAX_GROWTH);
        assert_eq!(accept_factor(1e-300, 5), MAX_GROWTH);
        // err = 1 at order q: the safety factor alone.
        for q in [3, 4, 5] {
            assert!((accept_factor(1.0, q) - SAFETY).abs() < 1e-15, "{q}");
        }
        // err = 2^q halves the step before the safety factor.
        assert!((accept_factor(16.0, 4) - 0.5 * SAFETY).abs() < 1e-15);
        assert!((accept_factor(32.0, 5) - 0.5 * SAFETY).abs() < 1e-12);
        assert_eq!(accept_factor(1e12, 4), MIN_GROWTH);
        assert_eq!(reject_factor(1.0 + 1e-12, 4), 0.5);
        assert_eq!(reject_factor(1e12, 4), 0.1);
        assert_eq!(step_after_reject(1.0, f64::NAN, false, 4), 0.1);
    }

    #[test]
    fn the_last_step_lands_on_the_end_of_the_span() {
        let stats = OdeStats::default();
        assert_eq!(
            next_step(0.0, 1.0, 1.0, 0.3, &stats),
            Ok(Some((0.3, false)))
        );
        // Within 0.1 % of the end: stretched to it and marked last.
        assert_eq!(
            next_step(0.5, 1.0, 1.0, 0.4996, &stats),
            Ok(Some((0.5, true)))
        );
        assert_eq!(next_step(1.0, 1.0, 1.0, 0.3, &stats), Ok(None));
        assert!(matches!(
            next_step(0.0, 1.0, 1.0, 1e-20, &stats),
            Err(IntegrationError::StepTooSmall { .. })
        ));
        // A shortened final step keeps the larger proposal for the next call.
        assert_eq!(proposal_after_accept(0.4, 0.1, 2.0), 0.4);
        assert_eq!(proposal_after_accept(0.1, 0.1, 2.0), 0.2);
    }
}
