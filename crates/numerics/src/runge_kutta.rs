//! Explicit embedded Runge–Kutta pairs with the first-same-as-last property:
//! the form of their coefficient table ([`ExplicitTableau`]), one step, and
//! the adaptive driver over one call. The coefficients of the pair in use are
//! in the `dopri5` module.
//!
//! With stages `k_1 = f(t, y0)` and
//!
//! ```text
//! k_i = f(t + c_i h, y0 + h Σ_{j<i} a_ij k_j),   i = 2..S,
//! ```
//!
//! the last stage's argument is the solution kept (`a_Sj = b_j`, `c_S = 1`),
//! so `k_S = f(t + h, y1)` starts the next step, and the error estimate is
//! `err = h Σ_i e_i k_i` with `e = b - b̂`, `b̂` the embedded weights. No
//! Jacobian and no linear solve: `S - 1` new right-hand sides per step.

use crate::control::{
    accept_factor, all_finite, error_norm, next_step, proposal_after_accept, step_after_reject,
};
use crate::system::{IntegrationError, OdeStats, OdeSystem, Tolerances};

/// An explicit first-same-as-last pair with `S` stages (module docs): `a`
/// strictly lower triangular (row = stage), its last row the weights of the
/// solution kept.
pub(crate) struct ExplicitTableau<const S: usize> {
    pub c: [f64; S],
    pub a: [[f64; S]; S],
    /// The weights of the solution kept minus those of the embedded one.
    pub e: [f64; S],
    /// Order `q` of the error estimate (`err ~ h^q`), for the step-size
    /// controller.
    pub err_order: i32,
}

/// One step of `tab` from `(t, y)` with `f0 = f(t, y)`: the new state, its
/// derivative (the last stage) and the error estimate.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn step<const N: usize, const ST: usize, S: OdeSystem<N>>(
    tab: &ExplicitTableau<ST>,
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], [f64; N]) {
    let mut k = [[0.0; N]; ST];
    k[0] = *f0;
    let mut yi = *y;
    for i in 1..ST {
        yi = *y;
        for j in 0..i {
            let a = tab.a[i][j];
            if a != 0.0 {
                let ha = h * a;
                for n in 0..N {
                    yi[n] += ha * k[j][n];
                }
            }
        }
        sys.rhs(t + tab.c[i] * h, &yi, &mut k[i]);
    }
    let mut err = [0.0; N];
    for (i, ki) in k.iter().enumerate() {
        let e = tab.e[i];
        if e != 0.0 {
            let he = h * e;
            for n in 0..N {
                err[n] += he * ki[n];
            }
        }
    }
    (yi, k[ST - 1], err)
}

/// Integrates `sys` with `tab` from `t0` to `t1` starting with the step `h`,
/// `f0 = f(t0, y)` already evaluated (and finite); the new state in `y`, the
/// proposal for the next call returned. Inlined, so that the coefficients
/// of `tab` are constants where it is called with a `const` table.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn drive<const N: usize, const ST: usize, S: OdeSystem<N>>(
    tab: &ExplicitTableau<ST>,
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
    let q = tab.err_order;
    let (mut t, mut yc, mut f0, mut h) = (t0, *y, f0, h);
    while let Some((h_step, last)) = next_step(t, t1, span, h, stats)? {
        let (y_new, f_new, err) = step(tab, sys, t, &yc, &f0, h_step);
        stats.rhs_evaluations += ST as u32 - 1;
        let e = error_norm(&err, &yc, &y_new, tol);
        let finite = all_finite(&y_new) && all_finite(&f_new) && e.is_finite();
        if finite && e <= 1.0 {
            t = if last { t1 } else { t + h_step };
            yc = y_new;
            f0 = f_new;
            stats.accepted += 1;
            h = proposal_after_accept(h, h_step, accept_factor(e, q));
        } else {
            stats.rejected += 1;
            h = step_after_reject(h_step, e, finite, q);
        }
    }
    *y = yc;
    Ok(h)
}
