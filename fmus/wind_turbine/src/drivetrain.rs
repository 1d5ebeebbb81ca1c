//! Drive-train dynamics: the one-mass model of paper Eq. (1) and the two-mass
//! model of Section II (Fig. 2), as [`numerics::OdeSystem`]s with their inputs
//! (wind speed, generator torque, pitch) held constant over a step.
//!
//! One-mass, Eq. (1): `J_T domega_r/dt = T_a - K_T omega_r - T_g`, with `T_g` the
//! generator torque referred to the rotor (low-speed) shaft.
//!
//! Two-mass, Section II, every quantity on its own shaft (SI):
//! ```text
//! J_r domega_r/dt = T_a - K_r omega_r - T_ls
//! J_g domega_g/dt = T_ls / n_g - K_g omega_g - T_em,   T_em = T_g / n_g
//! dtheta/dt       = omega_r - omega_g / n_g            (shaft twist, low-speed side)
//! T_ls            = k_s theta + c_s (omega_r - omega_g / n_g)
//! ```
//! (The paper's `T_ls` line swaps the names of the stiffness and damping
//! constants; here `k_s` is the torsional stiffness \[N.m/rad\] and `c_s` the
//! torsional damping \[N.m.s/rad\].) A perfectly stiff shaft gives Eq. (1) with
//! `J_T = J_r + n_g^2 J_g`, `K_T = K_r + n_g^2 K_g`, `T_g = n_g T_em`.
//!
//! Speeds never go negative: while the net torque on an inertia is negative,
//! its deceleration is scaled by `min(1, speed / width)` over a narrow
//! standstill ramp ([`STANDSTILL_SPEED`] on the rotor shaft, `n_g` times it on
//! the generator shaft), so a braked rotor comes smoothly to rest and is held
//! there (as by a brake or static friction) instead of reversing. The ramp keeps
//! the right-hand side continuous: a hard switch at zero speed would make the
//! step-size control chase the switching point in ever smaller steps.
//! [`OneMass::advance`] / [`TwoMass::advance`] also clamp the speeds to `>= 0`
//! after integrating.

use crate::rotor::Rotor;
use numerics::{integrate, IntegrationError, OdeStats, OdeSystem, Tolerances};

/// Gearbox ratio of the CART (paper Table I).
pub const CART_GEAR_RATIO: f64 = 43.165;

/// Total rotor-side inertia `J_T` of the 2-bladed CART \[kg.m^2\]: the order used
/// by published studies of the 2-bladed CART, generator included.
pub const CART_J_T: f64 = 3.9e5;

/// Generator inertia on the high-speed shaft \[kg.m^2\] (CART: about
/// 46 kg.m^2, i.e. `n_g^2 J_g = 8.57e4 kg.m^2` referred to the rotor).
pub const CART_J_G: f64 = 46.0;

/// Total viscous friction `K_T` referred to the rotor shaft \[N.m.s/rad\].
///
/// Assumption (no published CART value found): 400 N.m.s/rad dissipates
/// `K_T omega^2 = 2.5 kW` at the 7 m/s optimal-TSR point (omega_r = 2.49 rad/s,
/// about 1.7 % of the 148 kW captured) and 7.6 kW at the 41.7 rpm rated speed
/// (1.3 % of 600 kW): the order of bearing and gearbox viscous losses.
pub const CART_K_T: f64 = 400.0;

/// Generator-side viscous friction `K_g` \[N.m.s/rad\]. Assumption: all of
/// [`CART_K_T`] is lumped on the rotor shaft (`K_r = K_T`), as no split is published.
pub const CART_K_G: f64 = 0.0;

/// Low-speed-shaft torsional stiffness `k_s` \[N.m/rad\].
///
/// Assumption (no public CART drive-train stiffness was found): chosen so that
/// the free-free drive-train mode `sqrt(k_s (1/J_r + 1/(n_g^2 J_g))) / (2 pi)`
/// is 3.0 Hz (3.015 Hz) with the inertias above, the few-hertz order typical of drive
/// trains of this size.
pub const CART_K_S: f64 = 2.4e7;

/// Low-speed-shaft torsional damping `c_s` \[N.m.s/rad\]. Assumption: about 2 %
/// of critical damping of the drive-train mode.
pub const CART_C_S: f64 = 5.0e4;

/// Inputs held constant over one integration step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Inputs {
    /// Rotor-effective wind speed v \[m/s\].
    pub v: f64,
    /// Generator torque referred to the rotor shaft T_g \[N.m\].
    pub t_g: f64,
    /// Blade pitch beta \[rad\].
    pub beta: f64,
}

/// Width of the standstill ramp of the rotor (low-speed) shaft \[rad/s\]
/// (0.01 rpm): below it a negative net torque decelerates the rotor in
/// proportion to its speed, so it comes to rest without reversing.
pub const STANDSTILL_SPEED: f64 = 1e-3;

/// The factor `s` of the standstill ramp of width `width` and `ds/dspeed`:
/// 1 for a non-negative net torque, else `clamp(speed / width, 0, 1)`.
fn standstill_factor(speed: f64, net_torque: f64, width: f64) -> (f64, f64) {
    if net_torque >= 0.0 || speed >= width {
        (1.0, 0.0)
    } else if speed <= 0.0 {
        (0.0, 0.0)
    } else {
        (speed / width, 1.0 / width)
    }
}

/// Acceleration `s net / inertia` with the standstill factor `s` (see
/// [`standstill_factor`]): zero at standstill under a negative net torque.
fn guarded_acceleration(speed: f64, net_torque: f64, inertia: f64, width: f64) -> f64 {
    standstill_factor(speed, net_torque, width).0 * net_torque / inertia
}

/// Replaces NaN and negative speeds by zero.
fn clamp_speed(speed: &mut f64) {
    if speed.is_nan() || *speed < 0.0 {
        *speed = 0.0;
    }
}

/// Parameters of the one-mass drive train, Eq. (1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneMassParams {
    /// Total inertia referred to the rotor shaft J_T \[kg.m^2\].
    pub j_t: f64,
    /// Total viscous friction referred to the rotor shaft K_T \[N.m.s/rad\].
    pub k_t: f64,
}

impl Default for OneMassParams {
    /// The CART values [`CART_J_T`], [`CART_K_T`].
    fn default() -> Self {
        Self {
            j_t: CART_J_T,
            k_t: CART_K_T,
        }
    }
}

/// The one-mass turbine of Eq. (1); state `[omega_r]` \[rad/s\].
#[derive(Clone, Copy, Debug)]
pub struct OneMass<'a> {
    /// Aerodynamics.
    pub rotor: &'a Rotor,
    /// Inertia and friction.
    pub params: OneMassParams,
    /// Inputs held over the step.
    pub inputs: Inputs,
}

impl OneMass<'_> {
    /// Net torque `T_a - K_T omega_r - T_g` \[N.m\] at rotor speed `omega_r` \[rad/s\].
    pub fn net_torque(&self, omega_r: f64) -> f64 {
        let t_aero = self.rotor.torque(omega_r, self.inputs.v, self.inputs.beta);
        t_aero - self.params.k_t * omega_r - self.inputs.t_g
    }

    /// `domega_r/dt` \[rad/s^2\] of Eq. (1), zero when stopped and pushed backwards
    /// (with the standstill ramp below [`STANDSTILL_SPEED`]).
    pub fn acceleration(&self, omega_r: f64) -> f64 {
        guarded_acceleration(
            omega_r,
            self.net_torque(omega_r),
            self.params.j_t,
            STANDSTILL_SPEED,
        )
    }

    /// Integrates from `t0` to `t1` \[s\] and clamps `omega_r >= 0` (see
    /// [`numerics::integrate`] for `h_guess`). The state is left unchanged on error.
    pub fn advance(
        &self,
        t0: f64,
        t1: f64,
        y: &mut [f64; 1],
        tol: &Tolerances<1>,
        h_guess: &mut f64,
    ) -> Result<OdeStats, IntegrationError> {
        let stats = integrate(self, t0, t1, y, tol, h_guess)?;
        clamp_speed(&mut y[0]);
        Ok(stats)
    }
}

impl OdeSystem<1> for OneMass<'_> {
    /// The inputs are held over the step and `rhs` ignores `t`.
    fn is_autonomous(&self) -> bool {
        true
    }

    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = self.acceleration(y[0]);
    }

    /// (K_T + max |dT_a/dω|)/J_T from the surface's slope bound, away from the
    /// standstill ramp (there, and for tables, the Jacobian's).
    fn spectral_radius_hint(&self, _t: f64, y: &[f64; 1]) -> Option<f64> {
        if !(y[0] > STANDSTILL_SPEED) {
            return None;
        }
        let slope = self
            .rotor
            .torque_slope_bound(self.inputs.v, self.inputs.beta)?;
        Some((self.params.k_t + slope) / self.params.j_t)
    }

    fn jacobian(&self, _t: f64, y: &[f64; 1], _f0: &[f64; 1], jac: &mut [[f64; 1]; 1]) {
        let net = self.net_torque(y[0]);
        let (s, ds) = standstill_factor(y[0], net, STANDSTILL_SPEED);
        let dt_aero = self
            .rotor
            .dtorque_domega(y[0], self.inputs.v, self.inputs.beta);
        jac[0][0] = (s * (dt_aero - self.params.k_t) + ds * net) / self.params.j_t;
    }
}

/// Parameters of the two-mass drive train, each on its own shaft (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoMassParams {
    /// Rotor inertia J_r \[kg.m^2\], low-speed shaft.
    pub j_r: f64,
    /// Rotor external damping K_r \[N.m.s/rad\], low-speed shaft.
    pub k_r: f64,
    /// Generator inertia J_g \[kg.m^2\], high-speed shaft.
    pub j_g: f64,
    /// Generator external damping K_g \[N.m.s/rad\], high-speed shaft.
    pub k_g: f64,
    /// Shaft torsional stiffness k_s \[N.m/rad\], low-speed shaft.
    pub k_s: f64,
    /// Shaft torsional damping c_s \[N.m.s/rad\], low-speed shaft.
    pub c_s: f64,
    /// Gearbox ratio n_g = omega_g / omega_ls \[-\].
    pub n_g: f64,
}

impl Default for TwoMassParams {
    /// The CART: `J_r = J_T - n_g^2 J_g = 3.043e5 kg.m^2`, `K_r = K_T - n_g^2 K_g`,
    /// with [`CART_J_T`], [`CART_J_G`], [`CART_K_T`], [`CART_K_G`], [`CART_K_S`],
    /// [`CART_C_S`], [`CART_GEAR_RATIO`].
    fn default() -> Self {
        Self::from_one_mass(
            OneMassParams::default(),
            CART_GEAR_RATIO,
            CART_J_G,
            CART_K_G,
            CART_K_S,
            CART_C_S,
        )
    }
}

impl TwoMassParams {
    /// The two-mass split of a one-mass model: `J_r = J_T - n_g^2 J_g`,
    /// `K_r = K_T - n_g^2 K_g`, so the stiff limit reproduces `one`.
    pub fn from_one_mass(
        one: OneMassParams,
        n_g: f64,
        j_g: f64,
        k_g: f64,
        k_s: f64,
        c_s: f64,
    ) -> Self {
        let n2 = n_g * n_g;
        Self {
            j_r: one.j_t - n2 * j_g,
            k_r: one.k_t - n2 * k_g,
            j_g,
            k_g,
            k_s,
            c_s,
            n_g,
        }
    }

    /// The equivalent one-mass parameters `J_T = J_r + n_g^2 J_g`, `K_T = K_r + n_g^2 K_g`.
    pub fn one_mass(&self) -> OneMassParams {
        let n2 = self.n_g * self.n_g;
        OneMassParams {
            j_t: self.j_r + n2 * self.j_g,
            k_t: self.k_r + n2 * self.k_g,
        }
    }

    /// Undamped drive-train (shaft torsion) mode, `sqrt(k_s (1/J_r + 1/(n_g^2 J_g)))` \[rad/s\].
    pub fn drive_train_mode(&self) -> f64 {
        (self.k_s * (1.0 / self.j_r + 1.0 / (self.n_g * self.n_g * self.j_g))).sqrt()
    }

    /// Damping ratio of the drive-train mode from the shaft damping alone \[-\].
    pub fn drive_train_damping_ratio(&self) -> f64 {
        let inv_j = 1.0 / self.j_r + 1.0 / (self.n_g * self.n_g * self.j_g);
        self.c_s * inv_j / (2.0 * self.drive_train_mode())
    }
}

/// The two-mass turbine; state `[omega_r [rad/s], omega_g [rad/s], theta [rad]]`
/// with `theta` the shaft twist on the low-speed side.
#[derive(Clone, Copy, Debug)]
pub struct TwoMass<'a> {
    /// Aerodynamics.
    pub rotor: &'a Rotor,
    /// Inertias, dampings, shaft and gearbox.
    pub params: TwoMassParams,
    /// Inputs held over the step (`t_g` on the rotor shaft, as for [`OneMass`]).
    pub inputs: Inputs,
}

impl TwoMass<'_> {
    /// Low-speed shaft torque `T_ls = k_s theta + c_s (omega_r - omega_g / n_g)` \[N.m\].
    pub fn shaft_torque(&self, y: &[f64; 3]) -> f64 {
        let p = &self.params;
        p.k_s * y[2] + p.c_s * (y[0] - y[1] / p.n_g)
    }

    /// Net torques on the rotor (low-speed shaft) and generator (high-speed shaft) \[N.m\].
    fn net_torques(&self, y: &[f64; 3]) -> (f64, f64) {
        let p = &self.params;
        let t_ls = self.shaft_torque(y);
        let t_aero = self.rotor.torque(y[0], self.inputs.v, self.inputs.beta);
        let t_em = self.inputs.t_g / p.n_g;
        (
            t_aero - p.k_r * y[0] - t_ls,
            t_ls / p.n_g - p.k_g * y[1] - t_em,
        )
    }

    /// Integrates from `t0` to `t1` \[s\] and clamps both speeds to `>= 0`.
    /// The state is left unchanged on error.
    pub fn advance(
        &self,
        t0: f64,
        t1: f64,
        y: &mut [f64; 3],
        tol: &Tolerances<3>,
        h_guess: &mut f64,
    ) -> Result<OdeStats, IntegrationError> {
        let stats = integrate(self, t0, t1, y, tol, h_guess)?;
        clamp_speed(&mut y[0]);
        clamp_speed(&mut y[1]);
        Ok(stats)
    }
}

impl OdeSystem<3> for TwoMass<'_> {
    /// The inputs are held over the step and `rhs` ignores `t`.
    fn is_autonomous(&self) -> bool {
        true
    }

    fn rhs(&self, _t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        let p = &self.params;
        let (net_r, net_g) = self.net_torques(y);
        dy[0] = guarded_acceleration(y[0], net_r, p.j_r, STANDSTILL_SPEED);
        dy[1] = guarded_acceleration(y[1], net_g, p.j_g, STANDSTILL_SPEED * p.n_g);
        dy[2] = y[0] - y[1] / p.n_g;
    }

    fn jacobian(&self, _t: f64, y: &[f64; 3], _f0: &[f64; 3], jac: &mut [[f64; 3]; 3]) {
        let p = &self.params;
        let (net_r, net_g) = self.net_torques(y);
        let dt_aero = self
            .rotor
            .dtorque_domega(y[0], self.inputs.v, self.inputs.beta);
        let (s_r, ds_r) = standstill_factor(y[0], net_r, STANDSTILL_SPEED);
        let (s_g, ds_g) = standstill_factor(y[1], net_g, STANDSTILL_SPEED * p.n_g);
        jac[0] = [
            (s_r * (dt_aero - p.k_r - p.c_s) + ds_r * net_r) / p.j_r,
            s_r * p.c_s / (p.n_g * p.j_r),
            -s_r * p.k_s / p.j_r,
        ];
        jac[1] = [
            s_g * p.c_s / (p.n_g * p.j_g),
            (s_g * (-p.c_s / (p.n_g * p.n_g) - p.k_g) + ds_g * net_g) / p.j_g,
            s_g * p.k_s / (p.n_g * p.j_g),
        ];
        jac[2] = [1.0, -1.0 / p.n_g, 0.0];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cp_table::load_cp_table;
    use crate::rotor::{CpSource, CART_RADIUS, V_MIN};

    const TABLE: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/Cp_Ct_Cq.CART_analytic.txt"
    );

    fn tol1() -> Tolerances<1> {
        Tolerances::new(1e-8, [1e-9])
    }

    /// Integrates a one-mass system as a master would, in 50 ms communication steps.
    fn run_one_mass(sys: &OneMass, omega0: f64, t_end: f64) -> f64 {
        let mut y = [omega0];
        let mut h = 0.0;
        let n = (t_end / 0.05).round() as usize;
        for k in 0..n {
            sys.advance(
                k as f64 * 0.05,
                (k + 1) as f64 * 0.05,
                &mut y,
                &tol1(),
                &mut h,
            )
            .unwrap();
            assert!(y[0] >= 0.0);
        }
        y[0]
    }

    #[test]
    fn aerodynamic_torque_edges_are_finite() {
        let rotor = Rotor::default();
        for v in [-3.0, 0.0, 1e-12, 0.05, V_MIN, 0.2, 7.0, 30.0] {
            for omega in [0.0, 1e-9, 2.5, 10.0] {
                let p = rotor.aero(omega, v, 0.0);
                assert!(
                    p.t_aero.is_finite() && p.p_aero.is_finite() && p.lambda.is_finite(),
                    "{v} {omega}"
                );
            }
        }
        // Zero wind: no torque; standstill in wind: finite positive starting torque (C_Q form).
        assert_eq!(rotor.torque(2.0, 0.0, 0.0), 0.0);
        let start = rotor.torque(0.0, 7.0, 0.0);
        let expected =
            0.5 * 1.225 * std::f64::consts::PI * 21.65f64.powi(3) * aero::cq(0.0, 0.0) * 49.0;
        assert!(start > 0.0 && (start - expected).abs() < 1e-9 * expected);
        // Continuous across V_MIN.
        let (a, b) = (
            rotor.torque(2.0, V_MIN * (1.0 - 1e-9), 0.0),
            rotor.torque(2.0, V_MIN, 0.0),
        );
        assert!((a - b).abs() < 1e-6 * b.abs().max(1e-3));
        // T_a omega = 1/2 rho pi R^2 C_P v^3 (P_a = omega_r T_a) in the normal range.
        let p = rotor.aero(2.49, 7.0, 0.0);
        let p_formula = 0.5 * 1.225 * std::f64::consts::PI * 21.65f64.powi(2) * p.c_p * 343.0;
        assert!((p.p_aero - p_formula).abs() < 1e-9 * p_formula);
        // A table source too, at standstill and far beyond its range.
        let tab = Rotor {
            cp_source: CpSource::Table(std::sync::Arc::new(load_cp_table(TABLE).unwrap())),
            ..Rotor::default()
        };
        for (omega, v) in [(0.0, 7.0), (0.0, 0.0), (5.0, 0.01), (100.0, 3.0)] {
            let p = tab.aero(omega, v, 0.0);
            assert!(p.t_aero.is_finite() && p.c_p.is_finite(), "{omega} {v}");
        }
    }

    #[test]
    fn defaults_are_the_cart_values() {
        let two = TwoMassParams::default();
        let n2 = CART_GEAR_RATIO * CART_GEAR_RATIO;
        assert!((two.j_r - (3.9e5 - n2 * 46.0)).abs() < 1e-6);
        assert!((two.j_r - 3.043e5).abs() < 100.0, "J_r = {}", two.j_r);
        let one = two.one_mass();
        assert!((one.j_t - CART_J_T).abs() < 1e-6 && (one.k_t - CART_K_T).abs() < 1e-9);
        let f_hz = two.drive_train_mode() / (2.0 * std::f64::consts::PI);
        assert!((f_hz - 3.0).abs() < 0.05, "drive-train mode {f_hz} Hz");
        let zeta = two.drive_train_damping_ratio();
        assert!((zeta - 0.02).abs() < 0.002, "zeta {zeta}");
    }

    #[test]
    fn steady_state_matches_the_torque_balance() {
        let analytic = Rotor::default();
        let table = Rotor {
            cp_source: CpSource::Table(std::sync::Arc::new(load_cp_table(TABLE).unwrap())),
            ..Rotor::default()
        };
        let params = OneMassParams::default();
        let (v, t_g) = (7.0, 40e3);
        let omega_of = |lambda: f64| lambda * v / CART_RADIUS;
        let mut roots = Vec::new();
        for rotor in [&analytic, &table] {
            let balance = |w: f64| rotor.torque(w, v, 0.0) - params.k_t * w - t_g;
            // The stable (upper) root, right of the C_Q peak.
            let (lo, hi) = (omega_of(7.7), omega_of(14.0));
            assert!(balance(lo) > 0.0 && balance(hi) < 0.0, "no bracket");
            let omega_star = numerics::bisect(balance, lo, hi, 200);
            let sys = OneMass {
                rotor,
                params,
                inputs: Inputs { v, t_g, beta: 0.0 },
            };
            let omega_end = run_one_mass(&sys, omega_of(7.7), 200.0);
            assert!(
                (omega_end - omega_star).abs() < 1e-6 * omega_star,
                "{omega_end} vs {omega_star}"
            );
            roots.push(omega_star);
        }
        // The table of the analytic surface gives nearly the same operating point.
        assert!((roots[0] - roots[1]).abs() < 1e-3 * roots[0], "{roots:?}");
    }

    /// Eq. (1) closed with the ISC law T_g = K_opt omega^2 - K_T omega.
    struct IscLoop<'a>(OneMass<'a>);
    impl OdeSystem<1> for IscLoop<'_> {
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            let w = y[0];
            let t_g = self.0.rotor.k_opt() * w * w - self.0.params.k_t * w;
            let sys = OneMass {
                inputs: Inputs {
                    t_g,
                    ..self.0.inputs
                },
                ..self.0
            };
            dy[0] = sys.acceleration(w);
        }
    }

    #[test]
    fn isc_settles_on_lambda_opt_at_7_mps() {
        let rotor = Rotor::default();
        let v = 7.0;
        let base = OneMass {
            rotor: &rotor,
            params: OneMassParams::default(),
            inputs: Inputs {
                v,
                t_g: 0.0,
                beta: 0.0,
            },
        };
        for omega0 in [1.0, 4.0] {
            let mut y = [omega0];
            let mut h = 0.0;
            for k in 0..3000 {
                integrate(
                    &IscLoop(base),
                    k as f64 * 0.1,
                    (k + 1) as f64 * 0.1,
                    &mut y,
                    &tol1(),
                    &mut h,
                )
                .unwrap();
            }
            let lambda = y[0] * CART_RADIUS / v;
            assert!(
                (lambda - aero::LAMBDA_OPT).abs() < 1e-6,
                "lambda = {lambda} from omega0 {omega0}"
            );
        }
    }

    #[test]
    fn stiff_two_mass_matches_one_mass() {
        let rotor = Rotor::default();
        let one = OneMassParams::default();
        // Stiff shaft (about 20 Hz), well damped, with friction split over both shafts.
        let mut two = TwoMassParams::from_one_mass(one, CART_GEAR_RATIO, CART_J_G, 0.05, 1e9, 0.0);
        two.c_s = 2.0 * 0.7 * two.drive_train_mode()
            / (1.0 / two.j_r + 1.0 / (two.n_g * two.n_g * two.j_g));
        assert!((two.one_mass().k_t - one.k_t).abs() < 1e-9 && two.k_r < one.k_t);
        let inputs = Inputs {
            v: 7.0,
            t_g: 30e3,
            beta: 0.0,
        };
        let sys1 = OneMass {
            rotor: &rotor,
            params: one,
            inputs,
        };
        let sys2 = TwoMass {
            rotor: &rotor,
            params: two,
            inputs,
        };
        let omega0 = 1.5;
        let mut y1 = [omega0];
        let mut y2 = [omega0, omega0 * CART_GEAR_RATIO, 0.0];
        let (mut h1, mut h2) = (0.0, 0.0);
        let tol3 = Tolerances::new(1e-8, [1e-9, 1e-7, 1e-12]);
        let mut worst: f64 = 0.0;
        for k in 0..600 {
            let (t0, t1) = (k as f64 * 0.05, (k + 1) as f64 * 0.05);
            sys1.advance(t0, t1, &mut y1, &tol1(), &mut h1).unwrap();
            sys2.advance(t0, t1, &mut y2, &tol3, &mut h2).unwrap();
            worst = worst.max((y1[0] - y2[0]).abs() / y1[0]);
            assert!((y2[1] / CART_GEAR_RATIO - y2[0]).abs() < 1e-4 * y2[0]);
        }
        assert!(y1[0] > 2.0 * omega0, "the rotor accelerated: {}", y1[0]);
        assert!(worst < 1e-4, "max relative difference {worst}");
    }

    #[test]
    fn free_drive_train_oscillation_has_the_predicted_frequency() {
        let rotor = Rotor::default();
        let mut params = TwoMassParams {
            c_s: 0.0,
            k_r: 0.0,
            k_g: 0.0,
            ..TwoMassParams::default()
        };
        params.c_s = 0.0;
        // No wind (T_a = 0), no generator torque: free torsion about a constant mean speed.
        let sys = TwoMass {
            rotor: &rotor,
            params,
            inputs: Inputs {
                v: 0.0,
                t_g: 0.0,
                beta: 0.0,
            },
        };
        let omega0 = 2.0;
        let mut y = [omega0, omega0 * params.n_g, 1e-4];
        let mut h = 0.0;
        let tol = Tolerances::new(1e-10, [1e-12, 1e-10, 1e-14]);
        let dt = 1e-3;
        let mut crossings = Vec::new();
        let mut prev = y[2];
        for k in 0..3000 {
            sys.advance(k as f64 * dt, (k + 1) as f64 * dt, &mut y, &tol, &mut h)
                .unwrap();
            if prev > 0.0 && y[2] <= 0.0 {
                // Linear interpolation of the downward zero crossing of the twist.
                crossings.push(k as f64 * dt + dt * prev / (prev - y[2]));
            }
            prev = y[2];
        }
        assert!(crossings.len() >= 5, "{crossings:?}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let measured = 2.0 * std::f64::consts::PI / period;
        let predicted =
            (params.k_s * (1.0 / params.j_r + 1.0 / (params.n_g * params.n_g * params.j_g))).sqrt();
        assert!(
            (measured / predicted - 1.0).abs() < 1e-3,
            "{measured} vs {predicted} rad/s"
        );
        assert!((predicted - params.drive_train_mode()).abs() < 1e-12);
    }

    #[test]
    fn rotor_speed_stays_non_negative_without_wind() {
        let rotor = Rotor::default();
        let inputs = Inputs {
            v: 0.0,
            t_g: 20e3,
            beta: 0.0,
        };
        let one = OneMass {
            rotor: &rotor,
            params: OneMassParams::default(),
            inputs,
        };
        let end = run_one_mass(&one, 2.0, 100.0);
        assert_eq!(end, 0.0);
        let two = TwoMass {
            rotor: &rotor,
            params: TwoMassParams::default(),
            inputs,
        };
        let mut y = [2.0, 2.0 * CART_GEAR_RATIO, 0.0];
        let mut h = 0.0;
        let tol = Tolerances::new(1e-6, [1e-6, 1e-4, 1e-9]);
        for k in 0..1000 {
            two.advance(k as f64 * 0.1, (k + 1) as f64 * 0.1, &mut y, &tol, &mut h)
                .unwrap();
            assert!(
                y[0] >= 0.0 && y[1] >= 0.0 && y.iter().all(|x| x.is_finite()),
                "{y:?}"
            );
        }
        assert!(y[0] < 1e-3 && y[1] < 1e-2, "{y:?}");
    }
}
