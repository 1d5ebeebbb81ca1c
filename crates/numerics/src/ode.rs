//! Adaptive integration over one communication step: L-stable, linearly
//! implicit (Rosenbrock) where the step is stiff, explicit where it is not.
//!
//! The FMUs have closed loops that are stiff at some communication steps (the
//! OMIB with K_De = 1 has a real pole near -880 1/s) while masters may pick any
//! step: an L-stable linearly implicit method with error control is accurate
//! for small steps and stable for large ones, at one Jacobian and one small LU
//! factorisation of `I - h γ J` per step. Where the step lies well inside the
//! stability region of an explicit pair (the study's 10 ms for all our FMUs at
//! their defaults) that work buys nothing, and [`integrate`] takes the explicit
//! Dormand–Prince 5(4) pair ([`crate::dopri`]) instead; see [`integrate`] for
//! the choice, made per call from the Jacobian's spectral radius or a bound
//! the system supplies ([`OdeSystem::spectral_radius_hint`]).
//!
//! The Rosenbrock method is [`Method::Rodas4`]: the 6-stage, order 4(3), L-stable and
//! stiffly accurate RODAS method of Hairer & Wanner. [`Method::Rodas3`]
//! (Sandu et al., 4 stages, order 3(2)) and the former default
//! [`Method::Ode23s`] (Shampine & Reichelt's order 2(3) pair) stay available
//! through [`integrate_with`] (and [`integrate_ode23s`]).
//!
//! The RODAS methods are written in the transformed form of Hairer & Wanner,
//! *Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996,
//! Sect. IV.7 (stage variables `u_i = h Σ_j γ_ij k_j`, which avoids
//! matrix-vector products with `J`): with `W = I/(h γ) - J`, `J = df/dy(t, y0)`,
//!
//! ```text
//! W u_i = f(t + α_i h, y0 + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j + h γ_i df/dt
//! y1    = y0 + Σ m_i u_i,        err = Σ e_i u_i
//! ```
//!
//! (implemented with `I - h γ J` and the right-hand side scaled by `h γ`).
//! `df/dt` is a forward difference in `t`, evaluated once per step, unless
//! the system declares itself autonomous ([`OdeSystem::is_autonomous`]), when
//! it is zero and skipped.

use crate::linalg::Lu;

/// A system `dy/dt = f(t, y)` with `N` states.
pub trait OdeSystem<const N: usize> {
    /// Writes `f(t, y)` into `dy`.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);

    /// Whether `f` does not depend on `t` (inputs held over the call to
    /// [`integrate`] and no explicit time dependence): then `df/dt = 0` and the
    /// integrator skips its forward difference, one right-hand side per step.
    /// Override to `true` only if [`OdeSystem::rhs`] ignores `t`.
    #[inline]
    fn is_autonomous(&self) -> bool {
        false
    }

    /// How many of the last states are quadratures, `q_k' = g_k(t, y)`, on which
    /// no component of `f` depends (their columns of the Jacobian are zero). The
    /// iteration matrix is then block lower triangular and only its leading
    /// `N - quadratures()` block is factorised; the quadratures take the same
    /// stages as the other states (the result is that of the full system).
    #[inline]
    fn quadratures(&self) -> usize {
        0
    }

    /// A cheap estimate of the spectral radius of the Jacobian at `(t, y)`
    /// [1/s], for [`integrate`]'s choice of method only, when the system knows
    /// its time scales better than a Jacobian costs. `None` (the default): the
    /// Jacobian's, by power iteration.
    #[inline]
    fn spectral_radius_hint(&self, _t: f64, _y: &[f64; N]) -> Option<f64> {
        None
    }

    /// Writes the Jacobian `df/dy` (row i = d f_i / d y_j). The default uses
    /// forward differences; override with the analytic one where it is cheap.
    fn jacobian(&self, t: f64, y: &[f64; N], f0: &[f64; N], jac: &mut [[f64; N]; N]) {
        let mut yp = *y;
        let mut fp = [0.0; N];
        for j in 0..N {
            // Hairer & Wanner's increment (rodas.f): sqrt(eps * max(1e-5, |y_j|)).
            // It keeps the rounding error of the quotient small when y_j is near 0,
            // which the 4th-order method notices: its order conditions beyond the
            // first assume the exact Jacobian.
            let dyj = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
            yp[j] = y[j] + dyj;
            self.rhs(t, &yp, &mut fp);
            yp[j] = y[j];
            for i in 0..N {
                jac[i][j] = (fp[i] - f0[i]) / dyj;
            }
        }
    }
}

/// Error tolerances: a step is accepted when the RMS over components of
/// `err_i / (atol_i + rtol * max(|y_i|, |y_new_i|))` is at most one. They bound
/// the method's local error estimate per internal step. For the default
/// [`Method::Rodas4`] (and [`Method::Rodas3`]) the estimate is that of the
/// embedded lower-order solution and the higher-order one is kept, so the
/// global error over many steps is roughly proportional to `rtol`; for
/// [`Method::Ode23s`] it grows as `rtol^(2/3)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub rtol: f64,
    pub atol: [f64; N],
}

impl<const N: usize> Tolerances<N> {
    pub fn new(rtol: f64, atol: [f64; N]) -> Self {
        Self { rtol, atol }
    }
}

/// Work counters of one call to [`integrate`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OdeStats {
    pub accepted: u32,
    pub rejected: u32,
    pub rhs_evaluations: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegrationError {
    /// The step size fell below the floating-point resolution of `t`.
    StepTooSmall { t: f64 },
    /// The right-hand side returned NaN or infinity.
    NonFinite { t: f64 },
    /// `W = I - h d J` could not be factorised.
    SingularMatrix { t: f64 },
    /// More than the allowed number of internal steps.
    TooManySteps { t: f64 },
}

impl std::fmt::Display for IntegrationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::StepTooSmall { t } => write!(f, "integrator step size underflow at t = {t} s"),
            Self::NonFinite { t } => write!(f, "non-finite derivative at t = {t} s"),
            Self::SingularMatrix { t } => write!(f, "singular iteration matrix at t = {t} s"),
            Self::TooManySteps { t } => write!(f, "too many internal steps, stopped at t = {t} s"),
        }
    }
}

/// The integration scheme of [`integrate_with`].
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
    /// Explicit Dormand–Prince 5(4) ([`crate::dopri`]): no Jacobian, no
    /// linear solve, for non-stiff spans only.
    Dopri5,
    /// RODAS3 (Sandu et al. 1997): 4 stages, order 3 with an embedded order-2
    /// solution, L-stable and stiffly accurate; 2 new right-hand sides per step.
    Rodas3,
    /// `ode23s` (Shampine & Reichelt 1997): order 2 with an order-3 error
    /// estimate, L-stable; the method [`integrate`] used before RODAS.
    Ode23s,
}

const MAX_STEPS: u32 = 1_000_000;

/// Integrates `sys` from `t0` to `t1`, starting from `y` and writing the
/// result back into it only on success. `h_guess` carries the internal step
/// size from one call to the next (pass `0.0` the first time).
///
/// The method is chosen per call ([`Method::Auto`]) from the Jacobian `J` at
/// `(t0, y)` (or the system's [`OdeSystem::spectral_radius_hint`]): if its
/// spectral radius ρ (estimated by power iteration) times
/// the span is at most [`crate::dopri::EXPLICIT_STIFFNESS_LIMIT`] (1, against
/// DOPRI5's real stability boundary of about 3.3), no internal step is
/// stability-limited and the explicit Dormand–Prince 5(4) pair integrates the
/// span; otherwise RODAS4, reusing that Jacobian for its first step. Both use
/// the same error norm, tolerances and step-size control, so the choice moves
/// the cost, not the accuracy: a system that turns stiff within the span (or
/// whose ρ was underestimated) still meets the tolerance, with smaller steps.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
) -> Result<OdeStats, IntegrationError> {
    drive_auto(sys, t0, t1, y, tol, h_guess, false)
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

/// `f(t0, y)` (finite) and the Jacobian there, if already evaluated.
#[derive(Clone, Copy)]
struct Start<const N: usize> {
    f0: Option<[f64; N]>,
    jac: Option<[[f64; N]; N]>,
}

impl<const N: usize> Start<N> {
    const NOTHING: Self = Self {
        f0: None,
        jac: None,
    };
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
        // Written so that a NaN estimate counts as stiff.
        if !(rho * span <= crate::dopri::EXPLICIT_STIFFNESS_LIMIT) {
            let start = Start { f0: Some(f0), jac };
            return drive(&RODAS4, sys, t0, t1, y, tol, h_guess, start, stats);
        }
    }
    let h = if *h_guess > 0.0 {
        *h_guess
    } else {
        initial_step(y, &f0, tol, span)
    };
    let mut yc = *y;
    let h = crate::dopri::drive_explicit(sys, t0, t1, &mut yc, f0, tol, h, &mut stats)?;
    if !all_finite(&yc) {
        return Err(IntegrationError::NonFinite { t: t1 });
    }
    *y = yc;
    *h_guess = h;
    Ok(stats)
}

/// [`integrate`] with the former method, the Rosenbrock 2(3) pair `ode23s`
/// (Shampine & Reichelt, SIAM J. Sci. Comput. 18(1), 1997).
pub fn integrate_ode23s<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerances<N>,
    h_guess: &mut f64,
) -> Result<OdeStats, IntegrationError> {
    let fresh = OdeStats::default();
    drive(&Ode23s, sys, t0, t1, y, tol, h_guess, Start::NOTHING, fresh)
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
    let fresh = OdeStats::default();
    match method {
        Method::Auto => drive_auto(sys, t0, t1, y, tol, h_guess, false),
        Method::Dopri5 => drive_auto(sys, t0, t1, y, tol, h_guess, true),
        Method::Rodas4 => drive(&RODAS4, sys, t0, t1, y, tol, h_guess, Start::NOTHING, fresh),
        Method::Rodas3 => drive(&RODAS3, sys, t0, t1, y, tol, h_guess, Start::NOTHING, fresh),
        Method::Ode23s => drive(&Ode23s, sys, t0, t1, y, tol, h_guess, Start::NOTHING, fresh),
    }
}

/// One linearly implicit scheme: its diagonal `γ` (the iteration matrix is
/// `I - h γ J`), the order `q` of its error estimate (`err ~ h^q`), and one step.
trait Scheme<const N: usize> {
    fn gamma(&self) -> f64;
    /// The order `q` of the error estimate (`err ~ h^q`), for the step-size
    /// controller ([`accept_factor`], [`reject_factor`]).
    fn error_order(&self) -> i32;
    /// One step of size `h` from `(t, y)` with `f0 = f(t, y)`, `tdot = df/dt`
    /// (`None`: zero, the system is autonomous) and `lu` the factors of
    /// `I - h γ J`. Writes the new state, the error
    /// estimate (in units of y) and, if `need_f` (or the scheme needs it for its
    /// estimate), `f(t + h, y_new)`; returns the number of right-hand side
    /// evaluations.
    #[allow(clippy::too_many_arguments)]
    fn step<S: OdeSystem<N>>(
        &self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
        tdot: Option<&[f64; N]>,
        lu: &Lu<N>,
        h: f64,
        need_f: bool,
        out: &mut StepOut<N>,
    ) -> u32;
}

struct StepOut<const N: usize> {
    y: [f64; N],
    err: [f64; N],
    f: [f64; N],
}

impl<const N: usize> StepOut<N> {
    fn new() -> Self {
        Self {
            y: [0.0; N],
            err: [0.0; N],
            f: [0.0; N],
        }
    }
}

/// A Rosenbrock tableau with `S` stages in the W-transformed form (module
/// docs): `a` and `c` strictly lower triangular (row = stage).
struct Tableau<const S: usize> {
    gamma: f64,
    a: [[f64; S]; S],
    c: [[f64; S]; S],
    alpha: [f64; S],
    /// `γ_i = Σ_j γ_ij`, the weights of `h df/dt`.
    gamma_t: [f64; S],
    m: [f64; S],
    e: [f64; S],
    /// Whether stage `i` needs a new `f`; if not it reuses that of stage `i-1`
    /// (its abscissa and argument coincide with it).
    new_f: [bool; S],
    /// Order `q` of the error estimate: the lower of the two orders plus one
    /// (3 or 4, see [`Scheme::error_order`]).
    err_order: i32,
}

/// RODAS, the 6-stage order 4(3) method of E. Hairer and G. Wanner, *Solving
/// Ordinary Differential Equations II*, 2nd ed., Springer 1996, Sect. VI.4,
/// with the coefficient table of subroutine `RODCOE`, METH = 1, of their code
/// `rodas.f` (transformed form: A_ij, C_ij, γ = 0.25, c_i = α_i, d_i = γ_i; the
/// same table is `Rodas4` in A. Sandu's KPP/FATODE Rosenbrock integrators).
/// The stage-6 row of `a` and the weights `m` are A_5j, as in `rodas.f`.
/// L-stable, stiffly accurate:
/// stage 6's argument is the embedded 3rd-order solution `y + Σ_{j≤5} a_6j u_j`
/// and `y1 = that + u_6`, so the error estimate is `u_6`.
const RODAS4: Tableau<6> = {
    const A51: f64 = 1.221224509226641;
    const A52: f64 = 6.019134481288629;
    const A53: f64 = 12.53708332932087;
    const A54: f64 = -0.687886036105895;
    Tableau {
        gamma: 0.25,
        a: [
            [0.0; 6],
            [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
            [
                3.314825187068521,
                2.896124015972201,
                0.9986419139977817,
                0.0,
                0.0,
                0.0,
            ],
            [A51, A52, A53, A54, 0.0, 0.0],
            [A51, A52, A53, A54, 1.0, 0.0],
        ],
        c: [
            [0.0; 6],
            [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
            [
                -0.1073529058151375,
                -9.594562251023355,
                -20.47028614809616,
                0.0,
                0.0,
                0.0,
            ],
            [
                7.496443313967647,
                -10.24680431464352,
                -33.99990352819905,
                11.7089089320616,
                0.0,
                0.0,
            ],
            [
                8.083246795921522,
                -7.981132988064893,
                -31.52159432874371,
                16.31930543123136,
                -6.058818238834054,
                0.0,
            ],
        ],
        alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
        gamma_t: [0.25, -0.1043, 0.1035, -0.03620000000000023, 0.0, 0.0],
        m: [A51, A52, A53, A54, 1.0, 1.0],
        e: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        new_f: [true; 6],
        err_order: 4,
    }
};

/// RODAS3 of A. Sandu, J. G. Verwer, J. G. Blom, E. J. Spee, G. R.
/// Carmichael and F. A. Potra, "Benchmarking stiff ODE solvers for atmospheric
/// chemistry problems II: Rosenbrock solvers", Atmos. Environ. 31(20),
/// 3459-3472, 1997 (the `Rodas3` coefficients of the KPP Rosenbrock
/// integrator): 4 stages, order 3(2), γ = 1/2, L-stable and stiffly accurate
/// (stage 4's argument `y + 2 u_1 + u_3` is the embedded solution, the error
/// estimate is `u_4`). Stage 2 reuses `f(t, y)`.
const RODAS3: Tableau<4> = Tableau {
    gamma: 0.5,
    a: [
        [0.0; 4],
        [0.0, 0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0, 0.0],
        [2.0, 0.0, 1.0, 0.0],
    ],
    c: [
        [0.0; 4],
        [4.0, 0.0, 0.0, 0.0],
        [1.0, -1.0, 0.0, 0.0],
        [1.0, -1.0, -8.0 / 3.0, 0.0],
    ],
    alpha: [0.0, 0.0, 1.0, 1.0],
    gamma_t: [0.5, 1.5, 0.0, 0.0],
    m: [2.0, 0.0, 1.0, 1.0],
    e: [0.0, 0.0, 0.0, 1.0],
    new_f: [true, false, true, true],
    err_order: 3,
};

impl<const N: usize, const ST: usize> Scheme<N> for Tableau<ST> {
    #[inline]
    fn gamma(&self) -> f64 {
        self.gamma
    }

    #[inline]
    fn error_order(&self) -> i32 {
        self.err_order
    }

    #[inline(always)]
    fn step<S: OdeSystem<N>>(
        &self,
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
        let hg = h * self.gamma;
        let mut u = [[0.0; N]; ST];
        let mut f = *f0;
        let mut evals = 0;
        for i in 0..ST {
            if i > 0 && self.new_f[i] {
                let mut yi = *y;
                for (j, uj) in u.iter().enumerate().take(i) {
                    let a = self.a[i][j];
                    if a != 0.0 {
                        for k in 0..N {
                            yi[k] += a * uj[k];
                        }
                    }
                }
                sys.rhs(t + self.alpha[i] * h, &yi, &mut f);
                evals += 1;
            }
            // (I - h γ J) u_i = h γ (f_i + h γ_i df/dt) + γ Σ c_ij u_j
            let mut r = [0.0; N];
            match tdot {
                Some(tdot) => {
                    let ht = h * self.gamma_t[i];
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
                let c = self.gamma * self.c[i][j];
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
            let (m, e) = (self.m[i], self.e[i]);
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
}

/// The `ode23s` pair of Shampine & Reichelt (SIAM J. Sci. Comput. 18(1),
/// 1997), in its original (not W-transformed) form.
struct Ode23s;

const D: f64 = 1.0 / (2.0 + std::f64::consts::SQRT_2);
const E32: f64 = 6.0 + std::f64::consts::SQRT_2;

impl<const N: usize> Scheme<N> for Ode23s {
    #[inline]
    fn gamma(&self) -> f64 {
        D
    }

    #[inline]
    fn error_order(&self) -> i32 {
        3
    }

    fn step<S: OdeSystem<N>>(
        &self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
        tdot: Option<&[f64; N]>,
        lu: &Lu<N>,
        h: f64,
        _need_f: bool,
        out: &mut StepOut<N>,
    ) -> u32 {
        // The error estimate uses f(t + h, y_new): always evaluated.
        let zero = [0.0; N];
        let tdot = tdot.unwrap_or(&zero);
        let mut rhs1 = [0.0; N];
        for i in 0..N {
            rhs1[i] = f0[i] + h * D * tdot[i];
        }
        let k1 = lu.solve(&rhs1);
        let mut y1 = [0.0; N];
        for i in 0..N {
            y1[i] = y[i] + 0.5 * h * k1[i];
        }
        let mut f1 = [0.0; N];
        sys.rhs(t + 0.5 * h, &y1, &mut f1);
        let mut rhs2 = [0.0; N];
        for i in 0..N {
            rhs2[i] = f1[i] - k1[i];
        }
        let mut k2 = lu.solve(&rhs2);
        for i in 0..N {
            k2[i] += k1[i];
            out.y[i] = y[i] + h * k2[i];
        }
        sys.rhs(t + h, &out.y, &mut out.f);
        let mut rhs3 = [0.0; N];
        for i in 0..N {
            rhs3[i] = out.f[i] - E32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i]) + h * D * tdot[i];
        }
        let k3 = lu.solve(&rhs3);
        for i in 0..N {
            out.err[i] = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]);
        }
        2
    }
}

/// Forward-difference `df/dt` at `(t, y)` (inputs are held over a step, so it
/// is usually zero, but the methods stay exact for explicit t-dependence).
fn time_derivative<const N: usize, S: OdeSystem<N>>(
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
fn iteration_matrix<const N: usize>(g: f64, jac: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut w = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            w[i][j] = if i == j { 1.0 } else { 0.0 } - g * jac[i][j];
        }
    }
    w
}

/// The adaptive driver shared by all methods.
/// `start`: what the caller has already evaluated at `(t0, y)` (its cost is
/// then in `stats`).
#[allow(clippy::too_many_arguments)]
fn drive<const N: usize, S: OdeSystem<N>, M: Scheme<N>>(
    method: &M,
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
    let mut h = if *h_guess > 0.0 {
        *h_guess
    } else {
        initial_step(&yc, &f0, tol, span)
    };
    let autonomous = sys.is_autonomous();
    let quadratures = sys.quadratures().min(N);
    let mut tdot = [0.0; N];
    if jac_fresh && !autonomous {
        tdot = time_derivative(sys, t, &yc, &f0);
        stats.rhs_evaluations += 1;
    }
    let mut out = StepOut::new();
    let q = method.error_order();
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
        let w = iteration_matrix(h_step * method.gamma(), &jac);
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
        stats.rhs_evaluations += method.step(sys, t, &yc, &f0, td, &lu, h_step, need_f, &mut out);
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
            h = h_step * if finite { reject_factor(err, q) } else { 0.1 };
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

/// Hairer-Wanner style starting step: one over the scaled derivative norm,
/// limited to the span.
fn initial_step<const N: usize>(y: &[f64; N], f: &[f64; N], tol: &Tolerances<N>, span: f64) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;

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

    struct Decay(f64);
    impl OdeSystem<1> for Decay {
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = -self.0 * y[0];
        }
    }

    /// Damped oscillator x'' + 2 z w x' + w^2 x = 0.
    struct Oscillator {
        w: f64,
        z: f64,
    }
    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -self.w * self.w * y[0] - 2.0 * self.z * self.w * y[1];
        }
    }

    #[test]
    fn exponential_decay_meets_the_tolerance() {
        let mut y = [1.0];
        let mut h = 0.0;
        // RODAS4 keeps the 4th-order solution while the tolerance bounds the
        // estimate of the embedded 3rd-order one, so the global error is about
        // proportional to rtol: 4e-9 relative at 1e-8 (ode23s: 6e-6, as rtol^(2/3)).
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
        let (w, z) = (2.0 * std::f64::consts::PI * 3.0, 0.05);
        let sys = Oscillator { w, z };
        let tol = Tolerances::new(1e-9, [1e-12, 1e-12]);
        let mut y = [1.0, 0.0];
        let mut h = 0.0;
        // Many communication steps of 10 ms, as a master would call.
        for k in 0..300 {
            integrate(
                &sys,
                k as f64 * 0.01,
                (k + 1) as f64 * 0.01,
                &mut y,
                &tol,
                &mut h,
            )
            .unwrap();
        }
        let t = 3.0;
        let wd = w * (1.0 - z * z).sqrt();
        let exact = (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        assert!((y[0] - exact).abs() < 1e-6, "{} vs {exact}", y[0]);
    }

    /// `n` steps of size `(t1 - t0) / n` without error control.
    fn fixed_steps<const N: usize, S: OdeSystem<N>, M: Scheme<N>>(
        m: &M,
        sys: &S,
        t0: f64,
        t1: f64,
        n: usize,
        mut y: [f64; N],
    ) -> [f64; N] {
        let h = (t1 - t0) / n as f64;
        let mut f0 = [0.0; N];
        sys.rhs(t0, &y, &mut f0);
        let mut out = StepOut::new();
        for k in 0..n {
            let t = t0 + k as f64 * h;
            let mut jac = [[0.0; N]; N];
            sys.jacobian(t, &y, &f0, &mut jac);
            let tdot = time_derivative(sys, t, &y, &f0);
            let lu = Lu::factor(iteration_matrix(h * m.gamma(), &jac)).unwrap();
            m.step(sys, t, &y, &f0, Some(&tdot), &lu, h, true, &mut out);
            y = out.y;
            f0 = out.f;
        }
        y
    }

    /// Least-squares slope of log(err) against log(h).
    fn slope(hs: &[f64], errs: &[f64]) -> f64 {
        let n = hs.len() as f64;
        let (x, y): (Vec<f64>, Vec<f64>) =
            hs.iter().zip(errs).map(|(h, e)| (h.ln(), e.ln())).unzip();
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
        sxy / sxx
    }

    /// Global errors at t = 1 (decay) and t = 2 (oscillator) for n = 10..320 fixed steps.
    fn measured_orders<M: Scheme<1> + Scheme<2>>(m: &M) -> (f64, f64) {
        let ns = [10usize, 20, 40, 80, 160, 320];
        let hs: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
        let e_decay: Vec<f64> = ns
            .iter()
            .map(|&n| (fixed_steps(m, &Decay(3.0), 0.0, 1.0, n, [1.0])[0] - (-3.0f64).exp()).abs())
            .collect();
        let (w, z) = (2.0 * std::f64::consts::PI, 0.1);
        let osc = Oscillator { w, z };
        let t = 2.0;
        let wd = w * (1.0 - z * z).sqrt();
        let x = (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let v = -(-z * w * t).exp() * w * w / wd * (wd * t).sin();
        let e_osc: Vec<f64> = ns
            .iter()
            .map(|&n| {
                let y = fixed_steps(m, &osc, 0.0, t, 2 * n, [1.0, 0.0]);
                (y[0] - x).hypot((y[1] - v) / w)
            })
            .collect();
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|e| format!("{e:.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        eprintln!(
            "decay errors {}\noscillator errors {}",
            fmt(&e_decay),
            fmt(&e_osc)
        );
        (slope(&hs, &e_decay), slope(&hs, &e_osc))
    }

    /// The measured orders on the decay and the oscillator are `order` ± 0.3.
    fn assert_order<M: Scheme<1> + Scheme<2>>(name: &str, m: &M, order: f64) {
        let (p_decay, p_osc) = measured_orders(m);
        eprintln!("{name} orders: decay {p_decay:.3}, oscillator {p_osc:.3}");
        assert!((p_decay - order).abs() < 0.3, "{name}: {p_decay}");
        assert!((p_osc - order).abs() < 0.3, "{name}: {p_osc}");
    }

    #[test]
    fn rodas4_converges_with_order_4() {
        assert_order("RODAS4", &RODAS4, 4.0);
    }

    #[test]
    fn rodas3_converges_with_order_3() {
        assert_order("RODAS3", &RODAS3, 3.0);
    }

    #[test]
    fn ode23s_converges_with_order_2() {
        assert_order("ode23s", &Ode23s, 2.0);
    }

    /// The embedded error estimate of one step from the same state must scale
    /// as h^q (q = 4 for RODAS4, 3 for RODAS3 and ode23s).
    #[test]
    fn error_estimates_have_the_expected_local_order() {
        fn estimate<M: Scheme<2>>(m: &M, h: f64) -> f64 {
            let sys = Oscillator {
                w: 2.0 * std::f64::consts::PI,
                z: 0.1,
            };
            let y = [1.0, 0.3];
            let mut f0 = [0.0; 2];
            sys.rhs(0.0, &y, &mut f0);
            let mut jac = [[0.0; 2]; 2];
            sys.jacobian(0.0, &y, &f0, &mut jac);
            let tdot = time_derivative(&sys, 0.0, &y, &f0);
            let lu = Lu::factor(iteration_matrix(h * m.gamma(), &jac)).unwrap();
            let mut out = StepOut::new();
            m.step(&sys, 0.0, &y, &f0, Some(&tdot), &lu, h, true, &mut out);
            out.err[0].hypot(out.err[1])
        }
        let hs = [0.02, 0.01, 0.005, 0.0025];
        for (name, q, e) in [
            ("RODAS4", 4.0, hs.map(|h| estimate(&RODAS4, h))),
            ("RODAS3", 3.0, hs.map(|h| estimate(&RODAS3, h))),
            ("ode23s", 3.0, hs.map(|h| estimate(&Ode23s, h))),
        ] {
            let p = slope(&hs, &e);
            eprintln!("{name}: local order of the error estimate {p:.3}");
            assert!((p - q).abs() < 0.3, "{name}: {p}");
        }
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
        for (name, method, max_steps) in [
            ("RODAS4", Method::Rodas4, 100),
            ("RODAS3", Method::Rodas3, 250),
            ("ode23s", Method::Ode23s, 1500),
        ] {
            let mut y = [0.0];
            let mut h = 0.0;
            let tol = Tolerances::new(1e-6, [1e-9]);
            let st = integrate_with(method, &Forced, 0.0, 1.0, &mut y, &tol, &mut h).unwrap();
            eprintln!("{name}: {st:?}, error {:.2e}", y[0] - exact);
            assert!((y[0] - exact).abs() < 1e-6, "{name}: {} vs {exact}", y[0]);
            assert!(st.accepted < max_steps, "{name}: {st:?}");
        }
    }

    #[test]
    fn non_finite_rhs_is_reported_and_state_kept() {
        struct Bad;
        impl OdeSystem<1> for Bad {
            fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = if y[0] > 1.5 { f64::NAN } else { 1.0 };
            }
        }
        let mut y = [1.0];
        let mut h = 0.0;
        let tol = Tolerances::new(1e-6, [1e-9]);
        let r = integrate(&Bad, 0.0, 10.0, &mut y, &tol, &mut h);
        assert!(r.is_err());
        assert_eq!(y[0], 1.0);
    }
}
