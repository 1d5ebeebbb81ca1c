//! The public entry points, [`integrate`] and [`integrate_with`], and the
//! per-call choice of method ([`Method`]): DOPRI5 ([`crate::dopri5`]) where
//! the call's span lies well inside its stability region, RODAS4
//! ([`crate::rodas4`]) otherwise.
//!
//! The FMUs have closed loops that are stiff at some communication steps (the
//! OMIB with K_De = 1 has a real pole near -880 1/s) while masters may pick any
//! step: an L-stable linearly implicit method with error control is accurate
//! for small steps and stable for large ones, at one Jacobian and one small LU
//! factorisation of `I - h γ J` per step. Where the step lies well inside the
//! stability region of an explicit pair (the study's 10 ms for all the FMUs at
//! their defaults) that work buys nothing, and the explicit pair integrates
//! the span instead. The choice is made per call from the Jacobian's spectral
//! radius or a bound the system supplies ([`OdeSystem::spectral_radius_hint`]).

use crate::control::{all_finite, first_step};
use crate::dopri5::DOPRI5;
use crate::rodas4::RODAS4;
use crate::rosenbrock::{self, Start};
use crate::runge_kutta;
use crate::system::{IntegrationError, OdeStats, OdeSystem, Tolerances};

/// [`integrate`] takes DOPRI5 only where a bound on `ρ h` (ρ the spectral
/// radius of the Jacobian) over the whole call is at most this, against
/// DOPRI5's real stability boundary of about 3.3.
pub const EXPLICIT_STIFFNESS_LIMIT: f64 = 1.0;

/// The integration method of [`integrate_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Per call: [`Method::Dopri5`] where the span lies well inside its
    /// stability region, [`Method::Rodas4`] otherwise. The default of
    /// [`integrate`].
    #[default]
    Auto,
    /// RODAS (Hairer & Wanner): 6 stages, order 4 with an embedded order-3
    /// solution, L-stable and stiffly accurate.
    Rodas4,
    /// Explicit Dormand–Prince 5(4): no Jacobian, no linear solve, for
    /// non-stiff spans only.
    Dopri5,
}

/// Integrates `sys` from `t0` to `t1`, starting from `y` and writing the
/// result back into it only on success. `h_guess` carries the internal step
/// size from one call to the next (pass `0.0` the first time).
///
/// The method is chosen per call ([`Method::Auto`]) from the Jacobian `J` at
/// `(t0, y)` (or the system's [`OdeSystem::spectral_radius_hint`]): if its
/// spectral radius ρ (estimated by power iteration) times the span is at most
/// [`EXPLICIT_STIFFNESS_LIMIT`] (1, against DOPRI5's real stability boundary
/// of about 3.3), no internal step is stability-limited and the explicit
/// Dormand–Prince 5(4) pair integrates the span; otherwise RODAS4, reusing
/// that Jacobian for its first step. Both use the same error norm, tolerances
/// and step-size control, so the choice moves the cost, not the accuracy: a
/// system that turns stiff within the span (or whose ρ was underestimated)
/// still meets the tolerance, with smaller steps.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
) -> Result<OdeStats, IntegrationError> {
    integrate_with(Method::Auto, sys, t0, t1, y, tol, h_guess)
}

/// [`integrate`] with a chosen [`Method`]. The step-size control, the
/// handling of `t1` and `h_guess` and the errors are the same for all.
pub fn integrate_with<const N: usize, S: OdeSystem<N>>(
    method: Method,
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
) -> Result<OdeStats, IntegrationError> {
    match method {
        Method::Auto => drive_auto(sys, t0, t1, y, tol, h_guess, false),
        Method::Dopri5 => drive_auto(sys, t0, t1, y, tol, h_guess, true),
        Method::Rodas4 => {
            let fresh = OdeStats::default();
            rosenbrock::drive(&RODAS4, sys, t0, t1, y, tol, h_guess, Start::NOTHING, fresh)
        }
    }
}

/// Estimate of the spectral radius of the leading `m x m` block of `jac`
/// (with `m = N - quadratures` the other eigenvalues are zero) by power
/// iteration in the max norm: the largest growth ratio over iterations 3 to
/// 8. A row-sum (Gershgorin) bound would be useless here: the FMUs' states
/// have mixed units and one-way couplings (a wind estimate in m/s driving a
/// torque in N.m) that are huge off the diagonal but leave the eigenvalues
/// alone. The estimate only picks the cheaper method; accuracy is always the
/// error control's, whichever method runs.
fn spectral_radius_estimate<const N: usize>(jac: &[[f64; N]; N], m: usize) -> f64 {
    if m == 1 {
        let r = jac[0][0].abs();
        return if r.is_nan() { f64::INFINITY } else { r };
    }
    let mut v = [0.0; N];
    for (i, vi) in v.iter_mut().enumerate().take(m) {
        // An irregular start, unlikely to be orthogonal to the dominant eigenvector;
        // its max norm is 1, as after every normalisation below.
        *vi = 1.0 - 0.1 * i as f64;
    }
    let mut rho = 0.0f64;
    for k in 0..8 {
        let mut w = [0.0; N];
        let mut norm_w = 0.0f64;
        for i in 0..m {
            let mut s = 0.0;
            for j in 0..m {
                s += jac[i][j] * v[j];
            }
            w[i] = s;
            norm_w = norm_w.max(s.abs());
        }
        if !norm_w.is_finite() || w.iter().any(|x| x.is_nan()) {
            return f64::INFINITY;
        }
        if norm_w == 0.0 {
            break;
        }
        if k >= 2 {
            rho = rho.max(norm_w);
        }
        let r = 1.0 / norm_w;
        for (vi, wi) in v.iter_mut().zip(&w) {
            *vi = wi * r;
        }
    }
    rho
}

/// Whether a span of `span` [s] with spectral radius `rho` [1/s] is beyond
/// [`EXPLICIT_STIFFNESS_LIMIT`]; a NaN estimate counts as stiff.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
#[inline]
fn is_stiff(rho: f64, span: f64) -> bool {
    !(rho * span <= EXPLICIT_STIFFNESS_LIMIT)
}

/// [`Method::Auto`], or [`Method::Dopri5`] throughout with `force_explicit`.
fn drive_auto<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
    force_explicit: bool,
) -> Result<OdeStats, IntegrationError> {
    let span = t1 - t0;
    if span <= 0.0 {
        return Ok(OdeStats::default());
    }
    let mut stats = OdeStats::default();
    let mut f0 = [0.0; N];
    sys.rhs(t0, y, &mut f0);
    stats.rhs_evaluations += 1;
    if !all_finite(&f0) {
        return Err(IntegrationError::NonFinite { t: t0 });
    }
    if !force_explicit {
        let (rho, jac) = match sys.spectral_radius_hint(t0, y) {
            Some(rho) => (rho, None),
            None => {
                let mut jac = [[0.0; N]; N];
                sys.jacobian(t0, y, &f0, &mut jac);
                stats.rhs_evaluations += N as u32;
                let m = N - sys.quadratures().min(N);
                (spectral_radius_estimate(&jac, m), Some(jac))
            }
        };
        if is_stiff(rho, span) {
            let start = Start { f0: Some(f0), jac };
            return rosenbrock::drive(&RODAS4, sys, t0, t1, y, tol, h_guess, start, stats);
        }
    }
    let h = first_step(*h_guess, y, &f0, tol, span);
    let mut yc = *y;
    let h = runge_kutta::drive(&DOPRI5, sys, t0, t1, &mut yc, f0, tol, h, &mut stats)?;
    if !all_finite(&yc) {
        return Err(IntegrationError::NonFinite { t: t1 });
    }
    *y = yc;
    *h_guess = h;
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_systems::{Decay, Oscillator};

    #[test]
    fn spectral_radius_estimate_sees_eigenvalues_not_couplings() {
        // Triangular with a huge one-way coupling: eigenvalues -0.25 and -20.
        let j = [[-0.25, 0.0], [1.8e6, -20.0]];
        let rho = spectral_radius_estimate(&j, 2);
        assert!((rho - 20.0).abs() < 0.5, "{rho}");
        // Oscillator: eigenvalues ±5i.
        let j = [[0.0, 1.0], [-25.0, 0.0]];
        let rho = spectral_radius_estimate(&j, 2);
        assert!(rho > 4.0 && rho < 26.0, "{rho}");
        // A 3x3 with a dominant real eigenvalue -880 (the OMIB's fast pole).
        let j = [[0.0, 1.0, 0.0], [-1000.0, -880.0, -50.0], [1.0, 0.0, 0.0]];
        let rho = spectral_radius_estimate(&j, 3);
        assert!((rho - 879.0).abs() < 10.0, "{rho}");
        // A quadrature row and column are left out: eig of [[-3]] only.
        let j = [[-3.0, 0.0], [1e9, 0.0]];
        assert!((spectral_radius_estimate(&j, 1) - 3.0).abs() < 1e-12);
        assert!(spectral_radius_estimate(&[[f64::NAN]], 1).is_infinite());
    }

    #[test]
    fn exponential_decay_meets_the_tolerance() {
        let mut y = [1.0];
        let mut h = 0.0;
        // RODAS4 keeps the 4th-order solution while the tolerance bounds the
        // estimate of the embedded 3rd-order one, so the global error is about
        // proportional to rtol: 4e-9 relative at 1e-8.
        let tol = Tolerances::new(1e-8, [1e-14]);
        integrate(&Decay(3.0), 0.0, 2.0, &mut y, &tol, &mut h).unwrap();
        let exact = (-6.0f64).exp();
        assert!((y[0] - exact).abs() < 2e-8 * exact, "{} vs {exact}", y[0]);
        let mut y_loose = [1.0];
        let mut h = 0.0;
        let loose = Tolerances::new(1e-4, [1e-14]);
        integrate(&Decay(3.0), 0.0, 2.0, &mut y_loose, &loose, &mut h).unwrap();
        let (e_tight, e_loose) = ((y[0] - exact).abs(), (y_loose[0] - exact).abs());
        assert!(
            e_loose > 100.0 * e_tight,
            "tightening the tolerance must reduce the error"
        );
    }

    #[test]
    fn the_explicit_pair_meets_the_tolerance() {
        for rtol in [1e-6, 1e-9] {
            let tol = Tolerances::new(rtol, [rtol * 1e-3; 2]);
            let osc = Oscillator::new(1.0, 0.0);
            let (mut y, mut h) = ([1.0, 0.0], 0.0);
            integrate_with(Method::Dopri5, &osc, 0.0, 2.0, &mut y, &tol, &mut h).unwrap();
            let (x, v) = osc.exact(2.0);
            let e = (y[0] - x).hypot(y[1] - v);
            assert!(e < 10.0 * rtol, "rtol {rtol}: error {e:e}");
        }
    }

    #[test]
    fn very_stiff_decay_is_stable_in_one_long_call() {
        let mut y = [1.0];
        let mut h = 0.0;
        let tol = Tolerances::new(1e-6, [1e-9]);
        let st = integrate(&Decay(1e6), 0.0, 1.0, &mut y, &tol, &mut h).unwrap();
        assert!(y[0].abs() < 1e-8);
        assert!(st.accepted < 500, "{st:?}");
    }

    #[test]
    fn oscillator_phase_and_amplitude_after_many_periods() {
        let sys = Oscillator::new(2.0 * std::f64::consts::PI * 3.0, 0.05);
        let tol = Tolerances::new(1e-9, [1e-12, 1e-12]);
        let mut y = [1.0, 0.0];
        let mut h = 0.0;
        // Many communication steps of 10 ms, as a master would call.
        for k in 0..300 {
            let t0 = k as f64 * 0.01;
            integrate(&sys, t0, t0 + 0.01, &mut y, &tol, &mut h).unwrap();
        }
        let (exact, _) = sys.exact(3.0);
        assert!((y[0] - exact).abs() < 1e-6, "{} vs {exact}", y[0]);
    }

    #[test]
    fn stiff_forced_problem_in_one_call_with_few_steps() {
        // y' = -1e6 (y - cos t): after a 1e-6 s transient y follows
        // (l^2 cos t + l sin t) / (l^2 + 1), l = 1e6.
        struct Forced;
        impl OdeSystem<1> for Forced {
            fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = -1e6 * (y[0] - t.cos());
            }
        }
        let l = 1e6f64;
        let exact = (l * l * 1f64.cos() + l * 1f64.sin()) / (l * l + 1.0);
        let mut y = [0.0];
        let mut h = 0.0;
        let tol = Tolerances::new(1e-6, [1e-9]);
        let st = integrate_with(Method::Rodas4, &Forced, 0.0, 1.0, &mut y, &tol, &mut h).unwrap();
        eprintln!("RODAS4: {st:?}, error {:.2e}", y[0] - exact);
        assert!((y[0] - exact).abs() < 1e-6, "{} vs {exact}", y[0]);
        assert!(st.accepted < 100, "{st:?}");
    }

    #[test]
    fn non_finite_rhs_is_reported_and_state_kept() {
        struct Bad;
        impl OdeSystem<1> for Bad {
            fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = if y[0] > 1.5 { f64::NAN } else { 1.0 };
            }
        }
        let tol = Tolerances::new(1e-6, [1e-9]);
        for method in [Method::Auto, Method::Rodas4, Method::Dopri5] {
            let mut y = [1.0];
            let mut h = 0.0;
            let r = integrate_with(method, &Bad, 0.0, 10.0, &mut y, &tol, &mut h);
            assert!(r.is_err(), "{method:?}");
            assert_eq!(y[0], 1.0, "{method:?}");
        }
    }

    #[test]
    fn integrate_takes_the_explicit_pair_only_where_it_is_stable() {
        let tol = Tolerances::new(1e-8, [1e-10]);
        // Non-stiff span: |λ| h = 0.1. Explicit: 6 new f per step, one Jacobian (N = 1)
        // for the choice and the initial f.
        let (mut y, mut h) = ([1.0], 0.0);
        let s = integrate(&Decay(1.0), 0.0, 0.1, &mut y, &tol, &mut h).unwrap();
        assert_eq!(s.rhs_evaluations, 2 + 6 * (s.accepted + s.rejected));
        assert!((y[0] - (-0.1f64).exp()).abs() < 1e-9, "{}", y[0]);
        // Stiff span: |λ| h = 1e4. RODAS4 resolves the transient, then takes long
        // steps; DOPRI5 stays at its stability limit h ~ 3.3/|λ| all along.
        let (mut y, mut h) = ([1.0], 0.0);
        let s = integrate(&Decay(1000.0), 0.0, 10.0, &mut y, &tol, &mut h).unwrap();
        assert!(y[0].abs() < 1e-9, "{}", y[0]);
        let (mut y2, mut h2) = ([1.0], 0.0);
        let forced = integrate_with(
            Method::Dopri5,
            &Decay(1000.0),
            0.0,
            10.0,
            &mut y2,
            &tol,
            &mut h2,
        )
        .unwrap();
        assert!(y2[0].abs() < 1e-9, "{}", y2[0]);
        assert!(
            forced.accepted > 5 * s.accepted,
            "auto {} steps, explicit {} steps",
            s.accepted,
            forced.accepted
        );
    }
}
