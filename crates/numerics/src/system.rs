//! What the integrator is given and what it returns: the system
//! `dy/dt = f(t, y)` ([`OdeSystem`]), the [`Tolerances`], the work counters
//! ([`OdeStats`]) and the [`IntegrationError`]s.

/// A system `dy/dt = f(t, y)` with `N` states.
pub trait OdeSystem<const N: usize> {
    /// Writes `f(t, y)` into `dy`.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]);

    /// Whether `f` does not depend on `t` (inputs held over the call to
    /// [`crate::integrate`] and no explicit time dependence): then `df/dt = 0`
    /// and the integrator skips its forward difference, one right-hand side
    /// per step. Override to `true` only if [`OdeSystem::rhs`] ignores `t`.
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
    /// [1/s], for [`crate::integrate`]'s choice of method only, when the system
    /// knows its time scales better than a Jacobian costs. `None` (the
    /// default): the Jacobian's, by power iteration.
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
            // The increment of Hairer & Wanner's RODAS code,
            // sqrt(eps * max(1e-5, |y_j|)): it keeps the rounding error of the
            // quotient small when y_j is near 0, which the 4th-order method
            // notices, since its order conditions beyond the first assume the
            // exact Jacobian.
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
/// the method's local error estimate per internal step. Both methods estimate
/// the error of their embedded lower-order solution and keep the higher-order
/// one, so the global error over many steps is roughly proportional to `rtol`.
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

/// Work counters of one call to [`crate::integrate`].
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
    /// The iteration matrix `I - h γ J` could not be factorised.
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
