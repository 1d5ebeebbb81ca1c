//! The OMIB + UPFC swing dynamics of paper Section IV, in per unit.
//!
//! Swing equation with the UPFC, Eq. (12):
//!   J δ'' = −B δ' + P_m − P_ec [(1 + u_e1) sin δ − u_e2 cos δ]
//! Nonlinear PID laws, Eq. (13), with Δ = δ − δ_s and z = ∫Δ dt:
//!   u_e1 = K_Pe cos δ_s + K_De sin δ δ' + K_Ie sin δ z
//!   u_e2 = K_Pe sin δ_s − K_De cos δ δ' − K_Ie cos δ z
//! Feedforward, Eq. (16), with r = (P_mref − P_m)/P_max:
//!   u_e1 −= r sin δ,  u_e2 += r cos δ
//! Since u_e1 sin δ − u_e2 cos δ = K_Pe sin(δ − δ_s) + K_De δ' + K_Ie z − r,
//! the closed loop is
//!   J δ'' = −(B + P_ec K_De) δ' + P_m − P_ec sin δ − P_ec K_Pe sin(δ − δ_s)
//!           − P_ec K_Ie z + P_ec r.
//! With the feedforward (P_ec = P_max) the last term cancels P_m − P_mref.
//!
//! Power bookkeeping (our reading of Eq. 10 and Fig. 9): the machine delivers
//! P_gen = P_ec [(1 + u_e1) sin δ − u_e2 cos δ]; the UPFC's storage takes
//! P_ec (u_e1 sin δ − u_e2 cos δ) of it, so it *injects*
//! P_upfc = −P_ec (u_e1 sin δ − u_e2 cos δ), and the bus receives
//! P_e = P_gen + P_upfc = P_ec sin δ.

use numerics::OdeSystem;
use std::f64::consts::PI;

/// Number of integrated states: δ, δ', z, E_upfc, W_diss, W_int.
pub const N_STATES: usize = 6;

/// User-facing parameters (Appendix defaults are in the XML).
#[derive(Clone, Copy, Debug)]
pub struct OmibInputs {
    pub p_mref: f64,
    pub h_inertia: f64,
    pub f_0: f64,
    pub e_prime: f64,
    pub v_inf: f64,
    pub x_l: f64,
    pub b_damping: f64,
    pub k_pe: f64,
    pub k_de: f64,
    pub k_ie: f64,
    pub feedback: bool,
    pub feedforward: bool,
}

/// Checked parameters with the derived quantities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OmibParams {
    /// J = 2H/ω0 [pu.s²/rad]
    pub j: f64,
    /// B [pu.s/rad]
    pub b: f64,
    /// P_ec = P_max = E'V/x_L [pu]
    pub p_max: f64,
    pub p_mref: f64,
    /// δ_s = asin(P_mref/P_max) [rad]
    pub delta_s: f64,
    /// sin δ_s and cos δ_s, kept so the right-hand side needs one `sin_cos` [-]
    pub sin_delta_s: f64,
    pub cos_delta_s: f64,
    /// Closed-loop unstable equilibrium above δ_s [rad]
    pub delta_u: f64,
    /// [`OmibParams::spectral_radius_bound`] for these gains [1/s]
    pub eigenvalue_bound: f64,
    pub k_pe: f64,
    pub k_de: f64,
    pub k_ie: f64,
    pub feedback: bool,
    pub feedforward: bool,
}

impl OmibParams {
    pub fn new(i: OmibInputs) -> Result<Self, String> {
        // The XML's ranges hold (the export layer refuses anything else): H, f_0,
        // x_L, E', V > 0, B >= 0, all finite. Only the relations are checked here.
        let (h, f0, x_l, e, v, b) = (i.h_inertia, i.f_0, i.x_l, i.e_prime, i.v_inf, i.b_damping);
        let omega_0 = 2.0 * PI * f0;
        let p_max = e * v / x_l;
        if i.p_mref.abs() >= p_max {
            return Err(format!(
                "P_mref = {} pu is not below P_max = E'V/x_L = {p_max:.6} pu: the machine has no equilibrium",
                i.p_mref
            ));
        }
        let mut p = Self {
            j: 2.0 * h / omega_0,
            b,
            p_max,
            p_mref: i.p_mref,
            delta_s: (i.p_mref / p_max).asin(),
            sin_delta_s: 0.0,
            cos_delta_s: 0.0,
            delta_u: 0.0,
            eigenvalue_bound: 0.0,
            k_pe: 0.0,
            k_de: 0.0,
            k_ie: 0.0,
            feedback: i.feedback,
            feedforward: i.feedforward,
        };
        (p.sin_delta_s, p.cos_delta_s) = p.delta_s.sin_cos();
        p.set_gains(i.k_pe, i.k_de, i.k_ie)?;
        Ok(p)
    }

    /// Sets the PID gains of Eq. (13) and the unstable equilibrium they imply.
    pub fn set_gains(&mut self, k_pe: f64, k_de: f64, k_ie: f64) -> Result<(), String> {
        if (k_pe, k_de, k_ie) == (self.k_pe, self.k_de, self.k_ie) && self.delta_u != 0.0 {
            return Ok(()); // unchanged: skip the bisection for delta_u (called before every step)
        }
        // Finite and >= 0 by the XML's ranges.
        (self.k_pe, self.k_de, self.k_ie) = (k_pe, k_de, k_ie);
        self.delta_u = self.unstable_equilibrium();
        self.eigenvalue_bound = self.spectral_radius_bound();
        Ok(())
    }

    fn fb(&self) -> f64 {
        if self.feedback {
            1.0
        } else {
            0.0
        }
    }

    /// Static torque balance g(δ) = P_ec sin δ + fb P_ec K_Pe sin(δ − δ_s) − P_mref;
    /// its root in (δ_s, δ_s + π) is the unstable equilibrium (π − δ_s without feedback).
    fn unstable_equilibrium(&self) -> f64 {
        let g = |d: f64| {
            self.p_max * d.sin() + self.fb() * self.p_max * self.k_pe * (d - self.delta_s).sin()
                - self.p_mref
        };
        numerics::bisect(g, self.delta_s + 1e-9, self.delta_s + PI, 200)
    }

    /// Between two adjacent unstable equilibria the machine is still in step.
    pub fn in_synchronous_region(&self, delta: f64) -> bool {
        delta < self.delta_u && delta > self.delta_u - 2.0 * PI
    }

    /// Small-signal stiffness of the closed loop at δ_s [pu/rad].
    pub fn synchronizing_coefficient(&self) -> f64 {
        self.p_max * (self.cos_delta_s + self.fb() * self.k_pe)
    }

    /// Small-signal natural frequency ω_n = sqrt(K_s/J) of the closed loop [rad/s].
    pub fn natural_frequency(&self) -> f64 {
        (self.synchronizing_coefficient() / self.j).sqrt()
    }

    /// The scales the integrator's absolute tolerances are taken on (times its
    /// relative tolerance): 1 rad for δ; for δ' the speed deviation of a 1 rad
    /// swing at the natural frequency, ω_n rad/s; for z = ∫Δδ dt 1/ω_n rad.s;
    /// 1 pu.s for the energies. On these scales an error weighs the same in
    /// every state (ω_n is 36 rad/s at the Appendix values).
    pub fn state_scales(&self) -> [f64; N_STATES] {
        let w = self.natural_frequency();
        [1.0, w, 1.0 / w, 1.0, 1.0, 1.0]
    }

    /// Bound on the eigenvalues of the (δ, δ', z) Jacobian at any δ [1/s]: its
    /// characteristic polynomial is λ³ + (D/J) λ² + (K(δ)/J) λ + fb P_ec K_Ie/J
    /// with |K(δ)| ≤ P_ec (1 + fb K_Pe), and by Cauchy's bound every root lies
    /// within the positive root R of x³ − |a2| x² − |a1| x − |a0| (found by
    /// Newton's method from Fujiwara's bound, which is above it). 68 1/s at the
    /// Appendix values against |λ| ≈ 36 1/s.
    pub fn spectral_radius_bound(&self) -> f64 {
        let a2 = self.total_damping() / self.j;
        let a1 = self.p_max * (1.0 + self.fb() * self.k_pe) / self.j;
        let a0 = self.fb() * self.p_max * self.k_ie / self.j;
        let mut x = 2.0 * a2.max(a1.sqrt()).max((0.5 * a0).cbrt());
        if !(x > 0.0 && x.is_finite()) {
            return x.abs();
        }
        // The Cauchy polynomial is convex above its positive root: Newton from above
        // decreases monotonically onto it.
        for _ in 0..8 {
            let f = ((x - a2) * x - a1) * x - a0;
            let df = (3.0 * x - 2.0 * a2) * x - a1;
            if !(df > 0.0) {
                break;
            }
            let next = x - f / df;
            if !(next < x) {
                break;
            }
            x = next;
        }
        x
    }

    /// Total damping B + P_ec K_De [pu.s/rad].
    pub fn total_damping(&self) -> f64 {
        self.b + self.fb() * self.p_max * self.k_de
    }
}

/// Eq. (13) plus, when enabled, the feedforward (16): (u_e1, u_e2) at an angle
/// with sine and cosine `(s, c)`.
fn upfc_controls(p: &OmibParams, (s, c): (f64, f64), ddelta: f64, z: f64, p_m: f64) -> (f64, f64) {
    let (mut u1, mut u2) = (0.0, 0.0);
    if p.feedback {
        u1 = p.k_pe * p.cos_delta_s + p.k_de * s * ddelta + p.k_ie * s * z;
        u2 = p.k_pe * p.sin_delta_s - p.k_de * c * ddelta - p.k_ie * c * z;
    }
    if p.feedforward {
        let r = (p.p_mref - p_m) / p.p_max;
        u1 -= r * s;
        u2 += r * c;
    }
    (u1, u2)
}

/// The machine's power flow at an angle with sine and cosine `(s, c)` under the
/// controls `(u_e1, u_e2)`: Eq. (12)'s electrical term
/// P_gen = P_ec [(1 + u_e1) sin δ − u_e2 cos δ], split into what reaches the bus,
/// P_ec sin δ, and what the UPFC's storage absorbs, P_ec (u_e1 sin δ − u_e2 cos δ).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PowerFlow {
    /// P_ec sin δ [pu]
    bus: f64,
    /// P_ec (u_e1 sin δ − u_e2 cos δ) [pu]
    absorbed: f64,
}

impl PowerFlow {
    fn at(p: &OmibParams, (s, c): (f64, f64), (u1, u2): (f64, f64)) -> Self {
        Self {
            bus: p.p_max * s,
            absorbed: p.p_max * (u1 * s - u2 * c),
        }
    }
    /// P_gen = P_ec [(1 + u_e1) sin δ − u_e2 cos δ] [pu]
    fn generated(&self) -> f64 {
        self.bus + self.absorbed
    }
}

/// Everything the FMU reports besides its states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingOutputs {
    pub u_e1: f64,
    pub u_e2: f64,
    pub p_gen: f64,
    pub p_upfc: f64,
    pub p_bus: f64,
    pub h_static: f64,
    pub h_total: f64,
    pub p_diss: f64,
    pub p_int: f64,
}

/// The closed loop with the input P_m held over a communication step.
#[derive(Clone, Copy, Debug)]
pub struct SwingSystem {
    pub p: OmibParams,
    pub p_m: f64,
    /// The angle at the start of the step with its sine and cosine: the
    /// right-hand side evaluates sin δ and cos δ by the angle-addition
    /// expansion around it ([`sin_cos_near`]).
    reference: AngleReference,
    /// 1/J, so the right-hand side multiplies [rad/(pu.s²)].
    inv_j: f64,
}

/// An angle [rad] with its sine and cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleReference {
    pub angle: f64,
    pub sin: f64,
    pub cos: f64,
}

impl AngleReference {
    pub fn new(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { angle, sin, cos }
    }
}

/// Below this distance from the reference [rad] the Taylor series of
/// [`sin_cos_near`] are exact to within a unit in the last place (the first
/// omitted terms, ε¹⁰/10! and ε¹¹/11!, are below 3e-17 there).
const NEAR: f64 = 0.1;

/// `(sin x, cos x)` from a nearby reference: sin(a + ε) = sin a cos ε + cos a sin ε,
/// cos(a + ε) = cos a cos ε − sin a sin ε with the series of sin ε, cos ε to
/// ε⁹, ε⁸. Within a communication step δ moves by far less than [`NEAR`], so
/// the evaluations of a step's stages cost a few multiplications each instead of
/// a libm `sin_cos`; farther away it falls back to `sin_cos`. The OMIB's
/// doStep costs about 10 % more without it (`cargo bench -p cosim --bench fmus`).
#[inline]
pub fn sin_cos_near(x: f64, r: &AngleReference) -> (f64, f64) {
    let e = x - r.angle;
    if !(e.abs() <= NEAR) {
        return x.sin_cos();
    }
    // Horner form with the reciprocals as constants (a division would not fold).
    let e2 = e * e;
    let sin_e = e
        * (1.0
            - e2 * (1.0 / 6.0)
                * (1.0
                    - e2 * (1.0 / 20.0) * (1.0 - e2 * (1.0 / 42.0) * (1.0 - e2 * (1.0 / 72.0)))));
    let cos_e = 1.0
        - e2 * 0.5
            * (1.0 - e2 * (1.0 / 12.0) * (1.0 - e2 * (1.0 / 30.0) * (1.0 - e2 * (1.0 / 56.0))));
    (r.sin * cos_e + r.cos * sin_e, r.cos * cos_e - r.sin * sin_e)
}

impl SwingSystem {
    /// The system over a step that starts at the angle `delta` [rad], with the
    /// input `p_m` [pu] held.
    pub fn new(p: OmibParams, p_m: f64, delta: f64) -> Self {
        Self {
            p,
            p_m,
            reference: AngleReference::new(delta),
            inv_j: 1.0 / p.j,
        }
    }
}

impl SwingSystem {
    pub fn outputs(&self, y: &[f64; N_STATES]) -> SwingOutputs {
        let p = &self.p;
        let [delta, ddelta, z, ..] = *y;
        let (s, c) = delta.sin_cos();
        let (u_e1, u_e2) = upfc_controls(p, (s, c), ddelta, z, self.p_m);
        let flow = PowerFlow::at(p, (s, c), (u_e1, u_e2));
        let d = delta - p.delta_s;
        let cos_d = d.cos();
        let kpe = p.fb() * p.k_pe;
        SwingOutputs {
            u_e1,
            u_e2,
            p_gen: flow.generated(),
            p_upfc: -flow.absorbed,
            p_bus: flow.bus,
            // Eq. (14)
            h_static: 0.5 * p.j * ddelta * ddelta + p.p_max * (1.0 + p.k_pe) * (1.0 - cos_d),
            h_total: 0.5 * p.j * ddelta * ddelta + p.p_max * (p.cos_delta_s - c) - p.p_mref * d
                + p.p_max * kpe * (1.0 - cos_d),
            // Eq. (15), both sides as rates
            p_diss: p.total_damping() * ddelta * ddelta,
            p_int: p.fb() * p.p_max * p.k_ie * z * ddelta,
        }
    }
}

impl OdeSystem<N_STATES> for SwingSystem {
    /// The inputs are held over the step and `rhs` ignores `t`.
    fn is_autonomous(&self) -> bool {
        true
    }

    /// E_upfc, W_diss and W_int are integrals that nothing depends on.
    fn quadratures(&self) -> usize {
        3
    }

    /// A bound valid at every δ, so no Jacobian is needed to choose the method.
    fn spectral_radius_hint(&self, _t: f64, _y: &[f64; N_STATES]) -> Option<f64> {
        Some(self.p.eigenvalue_bound)
    }

    fn rhs(&self, _t: f64, y: &[f64; N_STATES], dy: &mut [f64; N_STATES]) {
        let p = &self.p;
        let [delta, ddelta, z, ..] = *y;
        let sc = sin_cos_near(delta, &self.reference);
        let u = upfc_controls(p, sc, ddelta, z, self.p_m);
        let flow = PowerFlow::at(p, sc, u);
        let absorbed = flow.absorbed;
        // Eq. (12)
        let p_gen = flow.generated();
        dy[0] = ddelta;
        dy[1] = (-p.b * ddelta + self.p_m - p_gen) * self.inv_j;
        dy[2] = delta - p.delta_s;
        dy[3] = -absorbed;
        dy[4] = p.total_damping() * ddelta * ddelta;
        dy[5] = p.fb() * p.p_max * p.k_ie * z * ddelta;
    }

    fn jacobian(
        &self,
        _t: f64,
        y: &[f64; N_STATES],
        _f0: &[f64; N_STATES],
        jac: &mut [[f64; N_STATES]; N_STATES],
    ) {
        let p = &self.p;
        let [delta, ddelta, z, ..] = *y;
        let fb = p.fb();
        let (s, c) = sin_cos_near(delta, &self.reference);
        // From the identity u_e1 sin δ − u_e2 cos δ = fb [K_Pe sin(δ − δ_s) + K_De δ' + K_Ie z]
        // − ff r (module docs), with cos(δ − δ_s) expanded.
        let d_abs_d_delta = fb * p.p_max * p.k_pe * (c * p.cos_delta_s + s * p.sin_delta_s);
        let d_abs_d_ddelta = fb * p.p_max * p.k_de;
        let d_abs_dz = fb * p.p_max * p.k_ie;
        *jac = [[0.0; N_STATES]; N_STATES];
        jac[0][1] = 1.0;
        jac[1][0] = -(p.p_max * c + d_abs_d_delta) / p.j;
        jac[1][1] = -(p.b + d_abs_d_ddelta) / p.j;
        jac[1][2] = -d_abs_dz / p.j;
        jac[2][0] = 1.0;
        jac[3][0] = -d_abs_d_delta;
        jac[3][1] = -d_abs_d_ddelta;
        jac[3][2] = -d_abs_dz;
        jac[4][1] = 2.0 * p.total_damping() * ddelta;
        jac[5][1] = fb * p.p_max * p.k_ie * z;
        jac[5][2] = fb * p.p_max * p.k_ie * ddelta;
    }
}
