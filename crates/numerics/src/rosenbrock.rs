//! Linearly implicit (Rosenbrock) methods: the form of their coefficient
//! table ([`RosenbrockTableau`]), one step, and the adaptive driver over one
//! call. The coefficients of the method in use are in the `rodas4` module.
//!
//! The methods are written in the transformed form of E. Hairer and
//! G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed.,
//! Springer 1996, Sect. IV.7 (stage variables `u_i = h Σ_j γ_ij k_j`, which
//! avoids matrix-vector products with `J`): with `W = I/(h γ) - J`,
//! `J = df/dy(t, y0)`,
//!
//! ```text
//! W u_i = f(t + α_i h, y0 + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j + h γ_i df/dt
//! y1    = y0 + Σ m_i u_i,        err = Σ e_i u_i
//! ```
//!
//! (implemented with `I - h γ J` and the right-hand side scaled by `h γ`).
//! `df/dt` is a forward difference in `t`, evaluated once per step, unless
//! the system declares itself autonomous ([`OdeSystem::is_autonomous`]), when
//! it is zero and skipped. One Jacobian and one LU factorisation per step,
//! kept over rejected steps.

use crate::control::{
    accept_factor, all_finite, error_norm, first_step, next_step, proposal_after_accept,
    step_after_reject,
};
use crate::linalg::Lu;
use crate::system::{IntegrationError, OdeStats, OdeSystem, Tolerances};

/// A Rosenbrock method with `S` stages in the transformed form (module docs):
/// `a` and `c` strictly lower triangular (row = stage).
pub(crate) struct RosenbrockTableau<const S: usize> {
    /// The diagonal `γ`: the iteration matrix is `I - h γ J`.
    pub gamma: f64,
    pub a: [[f64; S]; S],
    pub c: [[f64; S]; S],
    /// The abscissae `α_i`: stage `i` evaluates `f` at `t + α_i h`.
    pub alpha: [f64; S],
    /// `γ_i = Σ_j γ_ij`, the weights of `h df/dt`.
    pub gamma_t: [f64; S],
    /// Weights of the solution kept, `y1 = y0 + Σ m_i u_i`.
    pub m: [f64; S],
    /// Weights of the error estimate, `err = Σ e_i u_i`.
    pub e: [f64; S],
    /// Order `q` of the error estimate (`err ~ h^q`): the lower of the two
    /// orders plus one, for the step-size controller.
    pub err_order: i32,
}

/// The result of one step.
pub(crate) struct StepOut<const N: usize> {
    pub y: [f64; N],
    pub err: [f64; N],
    /// `f(t + h, y)`, if asked for.
    pub f: [f64; N],
}

impl<const N: usize> StepOut<N> {
    pub fn new() -> Self {
        Self {
            y: [0.0; N],
            err: [0.0; N],
            f: [0.0; N],
        }
    }
}

/// What the caller has already evaluated at `(t0, y)`: `f` (finite) and the
/// Jacobian; their cost is then in the driver's starting `stats`.
#[derive(Clone, Copy)]
pub(crate) struct Start<const N: usize> {
    pub f0: Option<[f64; N]>,
    pub jac: Option<[[f64; N]; N]>,
}

impl<const N: usize> Start<N> {
    pub const NOTHING: Self = Self {
        f0: None,
        jac: None,
    };
}

/// One step of `tab` of size `h` from `(t, y)` with `f0 = f(t, y)`,
/// `tdot = df/dt` (`None`: zero, the system is autonomous) and `lu` the
/// factors of `I - h γ J`. Writes the new state, the error estimate (in units
/// of y) and, if `need_f`, `f(t + h, y_new)`; returns the number of
/// right-hand side evaluations.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn step<const N: usize, const ST: usize, S: OdeSystem<N>>(
    tab: &RosenbrockTableau<ST>,
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    tdot: Option<&[f64; N]>,
    lu: &Lu<N>,
    h: f64,
    need_f: bool,
    out: &mut StepOut<N>,
) -> u32 {
    let hg = h * tab.gamma;
    let mut u = [[0.0; N]; ST];
    let mut f = *f0;
    let mut evals = 0;
    for i in 0..ST {
        if i > 0 {
            let mut yi = *y;
            for (j, uj) in u.iter().enumerate().take(i) {
                let a = tab.a[i][j];
                if a != 0.0 {
                    for k in 0..N {
                        yi[k] += a * uj[k];
                    }
                }
            }
            sys.rhs(t + tab.alpha[i] * h, &yi, &mut f);
            evals += 1;
        }
        // (I - h γ J) u_i = h γ (f_i + h γ_i df/dt) + γ Σ c_ij u_j
        let mut r = [0.0; N];
        match tdot {
            Some(tdot) => {
                let ht = h * tab.gamma_t[i];
                for k in 0..N {
                    r[k] = hg * (f[k] + ht * tdot[k]);
                }
            }
            None => {
                for k in 0..N {
                    r[k] = hg * f[k];
                }
            }
        }
        for (j, uj) in u.iter().enumerate().take(i) {
            let c = tab.gamma * tab.c[i][j];
            if c != 0.0 {
                for k in 0..N {
                    r[k] += c * uj[k];
                }
            }
        }
        u[i] = lu.solve(&r);
    }
    out.y = *y;
    out.err = [0.0; N];
    for (i, ui) in u.iter().enumerate() {
        let (m, e) = (tab.m[i], tab.e[i]);
        for k in 0..N {
            out.y[k] += m * ui[k];
            out.err[k] += e * ui[k];
        }
    }
    if !need_f {
        return evals;
    }
    sys.rhs(t + h, &out.y, &mut out.f);
    evals + 1
}

/// Forward-difference `df/dt` at `(t, y)` (inputs are held over a step, so it
/// is usually zero, but the methods stay exact for explicit t-dependence).
pub(crate) fn time_derivative<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
) -> [f64; N] {
    let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
    let mut ft = [0.0; N];
    sys.rhs(t + dt, y, &mut ft);
    let mut tdot = [0.0; N];
    for i in 0..N {
        tdot[i] = (ft[i] - f0[i]) / dt;
    }
    tdot
}

/// `I - g J`.
#[inline]
pub(crate) fn iteration_matrix<const N: usize>(g: f64, jac: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut w = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            w[i][j] = if i == j { 1.0 } else { 0.0 } - g * jac[i][j];
        }
    }
    w
}

/// Integrates `sys` with `tab` from `t0` to `t1`; the contract of
/// [`crate::integrate`]. `start`: what the caller has already evaluated at
/// `(t0, y)`, its cost counted in `stats`. Inlined, so that the
/// coefficients of `tab` are constants where it is called with a `const`
/// table.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn drive<const N: usize, const ST: usize, S: OdeSystem<N>>(
    tab: &RosenbrockTableau<ST>,
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
    start: Start<N>,
    mut stats: OdeStats,
) -> Result<OdeStats, IntegrationError> {
    let span = t1 - t0;
    if span <= 0.0 {
        return Ok(stats);
    }
    let mut t = t0;
    let mut yc = *y;
    let mut jac = start.jac.unwrap_or([[0.0; N]; N]);
    let mut jac_fresh = start.jac.is_some();
    let mut f0 = match start.f0 {
        Some(f) => f,
        None => {
            let mut f = [0.0; N];
            sys.rhs(t, &yc, &mut f);
            stats.rhs_evaluations += 1;
            if !all_finite(&f) {
                return Err(IntegrationError::NonFinite { t });
            }
            f
        }
    };
    let mut h = first_step(*h_guess, &yc, &f0, tol, span);
    let autonomous = sys.is_autonomous();
    let quadratures = sys.quadratures().min(N);
    let mut tdot = [0.0; N];
    if jac_fresh && !autonomous {
        tdot = time_derivative(sys, t, &yc, &f0);
        stats.rhs_evaluations += 1;
    }
    let mut out = StepOut::new();
    let q = tab.err_order;
    while let Some((h_step, last)) = next_step(t, t1, span, h, &stats)? {
        if !jac_fresh {
            // Jacobian and df/dt at (t, yc): kept over rejected steps.
            sys.jacobian(t, &yc, &f0, &mut jac);
            stats.rhs_evaluations += N as u32;
            if !autonomous {
                tdot = time_derivative(sys, t, &yc, &f0);
                stats.rhs_evaluations += 1;
            }
            jac_fresh = true;
        }
        let w = iteration_matrix(h_step * tab.gamma, &jac);
        let Some(lu) = Lu::factor_leading(w, N - quadratures) else {
            h *= 0.25;
            stats.rejected += 1;
            if !all_finite(jac.as_flattened()) {
                return Err(IntegrationError::SingularMatrix { t });
            }
            continue;
        };
        let td = if autonomous { None } else { Some(&tdot) };
        // The last step of the call needs no f at its end: the next call starts with
        // new inputs and evaluates its own. (A state at which f is not finite then
        // shows at the start of the next call, which returns NonFinite unchanged.)
        let need_f = !last;
        stats.rhs_evaluations += step(tab, sys, t, &yc, &f0, td, &lu, h_step, need_f, &mut out);
        let err = error_norm(&out.err, &yc, &out.y, tol);
        let finite = all_finite(&out.y) && (!need_f || all_finite(&out.f)) && err.is_finite();
        if finite && err <= 1.0 {
            t = if last { t1 } else { t + h_step };
            yc = out.y;
            f0 = out.f;
            jac_fresh = false;
            stats.accepted += 1;
            h = proposal_after_accept(h, h_step, accept_factor(err, q));
        } else {
            stats.rejected += 1;
            h = step_after_reject(h_step, err, finite, q);
            // A rejected step re-evaluates the Jacobian only if it was not fresh.
        }
    }
    if !all_finite(&yc) {
        return Err(IntegrationError::NonFinite { t });
    }
    *y = yc;
    *h_guess = h;
    Ok(stats)
}
