//! Explicit Dormand–Prince 5(4) with the step-size control of [`crate::ode`].
//!
//! J. R. Dormand and P. J. Prince, "A family of embedded Runge-Kutta
//! formulae", J. Comput. Appl. Math. 6(1), 1980, 19-26 (the `DOPRI5` table of
//! Hairer, Nørsett & Wanner, *Solving ODEs I*, Sect. II.5): 7 stages, the last
//! at the new point (first same as last), 5th-order solution kept, 4th-order
//! embedded for the error estimate. No Jacobian and no linear solve: where a
//! step lies well inside its stability region it costs a third of a RODAS4
//! step. [`crate::integrate`] picks it only there (see its docs).

use crate::ode::{
    accept_factor, all_finite, error_norm, next_step, proposal_after_accept, reject_factor,
    IntegrationError, OdeStats, OdeSystem, Tolerances,
};

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    // The 5th-order weights: stage 7 is evaluated at the new solution.
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Real stability boundary of DOPRI5 is about -3.3; [`crate::integrate`] uses
/// it only where a bound on `h |λ|` over the whole call is at most this.
pub const EXPLICIT_STIFFNESS_LIMIT: f64 = 1.0;

/// One step from `(t, y)` with `f0 = f(t, y)`: the new state, its derivative
/// (stage 7) and the error estimate.
#[allow(clippy::needless_range_loop)]
fn step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], [f64; N]) {
    let mut k = [[0.0; N]; 7];
    k[0] = *f0;
    let mut yi = *y;
    for i in 1..7 {
        yi = *y;
        for j in 0..i {
            let a = A[i][j];
            if a != 0.0 {
                let ha = h * a;
                for n in 0..N {
                    yi[n] += ha * k[j][n];
                }
            }
        }
        sys.rhs(t + C[i] * h, &yi, &mut k[i]);
    }
    let mut err = [0.0; N];
    for (i, ki) in k.iter().enumerate() {
        let e = E[i];
        if e != 0.0 {
            let he = h * e;
            for n in 0..N {
                err[n] += he * ki[n];
            }
        }
    }
    (yi, k[6], err)
}

/// The adaptive driver of the explicit method; same contract as
/// [`crate::integrate`], `f0 = f(t0, y)` already evaluated (and finite).
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive_explicit<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    f0: [f64; N],
    tol: &Tolerances<N>,
    h: f64,
    stats: &mut OdeStats,
) -> Result<f64, IntegrationError> {
    let span = t1 - t0;
    let (mut t, mut yc, mut f0, mut h) = (t0, *y, f0, h);
    while let Some((h_step, last)) = next_step(t, t1, span, h, stats)? {
        let (y_new, f_new, err) = step(sys, t, &yc, &f0, h_step);
        stats.rhs_evaluations += 6;
        let e = error_norm(&err, &yc, &y_new, tol);
        let finite = all_finite(&y_new) && all_finite(&f_new) && e.is_finite();
        if finite && e <= 1.0 {
            t = if last { t1 } else { t + h_step };
            yc = y_new;
            f0 = f_new;
            stats.accepted += 1;
            h = proposal_after_accept(h, h_step, accept_factor(e, 5));
        } else {
            stats.rejected += 1;
            h = h_step * if finite { reject_factor(e, 5) } else { 0.1 };
        }
    }
    *y = yc;
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{integrate, integrate_with, Method};

    /// y'' = -y as a system; exact solution (cos t, -sin t).
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            *dy = [y[1], -y[0]];
        }
    }

    struct Decay(f64);
    impl OdeSystem<1> for Decay {
        fn is_autonomous(&self) -> bool {
            true
        }
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = -self.0 * y[0];
        }
        fn jacobian(&self, _t: f64, _y: &[f64; 1], _f: &[f64; 1], jac: &mut [[f64; 1]; 1]) {
            jac[0][0] = -self.0;
        }
    }

    fn fixed_steps(n: usize) -> f64 {
        let h = 2.0 / n as f64;
        let mut y = [1.0, 0.0];
        for k in 0..n {
            let t = k as f64 * h;
            let mut f0 = [0.0; 2];
            Oscillator.rhs(t, &y, &mut f0);
            y = step(&Oscillator, t, &y, &f0, h).0;
        }
        ((y[0] - 2f64.cos()).powi(2) + (y[1] + 2f64.sin()).powi(2)).sqrt()
    }

    #[test]
    fn dopri5_converges_with_order_5() {
        let (e1, e2) = (fixed_steps(20), fixed_steps(40));
        let order = (e1 / e2).log2();
        assert!((order - 5.0).abs() < 0.3, "order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn the_error_estimate_has_local_order_5() {
        // err = h (b - b*) . k is O(h^5) for the 4th-order embedded solution.
        let est = |h: f64| {
            let y = [1.0, 0.0];
            let mut f0 = [0.0; 2];
            Oscillator.rhs(0.0, &y, &mut f0);
            let e = step(&Oscillator, 0.0, &y, &f0, h).2;
            (e[0] * e[0] + e[1] * e[1]).sqrt()
        };
        let order = (est(0.2) / est(0.1)).log2();
        assert!((order - 5.0).abs() < 0.3, "local order {order}");
    }

    #[test]
    fn integrate_takes_the_explicit_pair_only_where_it_is_stable() {
        let tol = crate::Tolerances::new(1e-8, [1e-10]);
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
