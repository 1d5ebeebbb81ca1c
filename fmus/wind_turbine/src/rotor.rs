//! Aerodynamic torque and power of the rotor (paper Section II).
//!
//! `P_a = 1/2 rho pi R^2 C_P(lambda, beta) v^3`, `lambda = omega_r R / v`,
//! `T_a = P_a / omega_r = 1/2 rho pi R^3 C_Q(lambda, beta) v^2` with
//! `C_Q = C_P / lambda`. (The paper prints `T_a = (1/rho) pi R^3 C_T v^2`; the
//! `1/rho` is a typo for `1/2 rho`, as the power relation above shows.)
//!
//! The torque is always computed in the `C_Q` form, which stays finite at
//! `omega_r = 0` (standstill: finite starting torque). Below [`V_MIN`] the
//! tip-speed ratio is evaluated at `v = V_MIN` while the `v^2` factor uses the
//! true wind speed, so `T_a` goes continuously to zero with the wind and no
//! `lambda = omega R / 0` is ever formed. Negative wind speeds are taken as zero,
//! negative rotor speeds as zero when forming `lambda`.

use crate::cp_table::CpTable;
use std::f64::consts::PI;
use std::sync::Arc;

/// Wind speed \[m/s\] below which the tip-speed ratio is frozen at `omega_r R / V_MIN`.
pub const V_MIN: f64 = 0.1;

/// Rotor radius of the CART \[m\]: paper Table I, rotor diameter 43.3 m.
pub const CART_RADIUS: f64 = 21.65;

/// Air density \[kg/m^3\]: the usual sea-level default (the CART site in
/// Colorado, near 1850 m, is nearer 1.0).
pub const AIR_DENSITY: f64 = 1.225;

/// Below this tip-speed ratio a table's torque coefficient is held (see [`CpSource::coefficients`]).
const TABLE_LAMBDA_FLOOR: f64 = 1e-3;

/// Where the power coefficient comes from.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum CpSource {
    /// The built-in analytic CART surface of the `aero` crate.
    #[default]
    Analytic,
    /// A ROSCO performance table loaded by [`crate::cp_table::load_cp_table`],
    /// shared between the clones (FMU states) of an instance.
    Table(Arc<CpTable>),
}

impl CpSource {
    /// `(C_P, C_Q)` at tip-speed ratio `lambda` \[-\] and pitch `beta_rad` \[rad\],
    /// consistent (`C_P = C_Q lambda`) and finite for every `lambda >= 0`.
    ///
    /// For a table, `C_Q = C_P / lambda` down to the table's smallest TSR
    /// (or 1e-3 if that is zero); below it the torque coefficient, not C_P, is
    /// held at its edge value, so the starting torque at standstill is finite,
    /// and `C_P = C_Q lambda` goes to zero there. Above the largest TSR the edge
    /// C_P is held.
    pub fn coefficients(&self, lambda: f64, beta_rad: f64) -> (f64, f64) {
        let lambda = if lambda.is_nan() {
            0.0
        } else {
            lambda.max(0.0)
        };
        match self {
            Self::Analytic => aero::cp_cq(lambda, beta_rad),
            Self::Table(table) => {
                let lambda_floor = table.tsr()[0].max(TABLE_LAMBDA_FLOOR);
                if lambda >= lambda_floor {
                    let c_p = table.cp(lambda, beta_rad);
                    (c_p, c_p / lambda)
                } else {
                    let c_q = table.cp(lambda_floor, beta_rad) / lambda_floor;
                    (c_q * lambda, c_q)
                }
            }
        }
    }
}

/// The aerodynamic operating point of the rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroPoint {
    /// Tip-speed ratio `omega_r R / max(v, V_MIN)` \[-\].
    pub lambda: f64,
    /// Power coefficient \[-\].
    pub c_p: f64,
    /// Torque coefficient `C_P / lambda` \[-\].
    pub c_q: f64,
    /// Aerodynamic torque on the low-speed shaft \[N.m\].
    pub t_aero: f64,
    /// Aerodynamic power captured, `T_a omega_r` \[W\].
    pub p_aero: f64,
}

/// Rotor geometry, air and C_P surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotor {
    /// Rotor radius R \[m\].
    pub radius: f64,
    /// Air density rho \[kg/m^3\].
    pub rho: f64,
    /// C_P(lambda, beta).
    pub cp_source: CpSource,
}

impl Default for Rotor {
    /// The CART rotor at sea-level density with the built-in C_P surface.
    fn default() -> Self {
        Self {
            radius: CART_RADIUS,
            rho: AIR_DENSITY,
            cp_source: CpSource::Analytic,
        }
    }
}

impl Rotor {
    /// Operating point at rotor speed `omega_r` \[rad/s\], wind speed `v` \[m/s\]
    /// and pitch `beta_rad` \[rad\]. Never NaN for finite parameters.
    pub fn aero(&self, omega_r: f64, v: f64, beta_rad: f64) -> AeroPoint {
        let v = if v.is_nan() { 0.0 } else { v.max(0.0) };
        let omega = if omega_r.is_nan() {
            0.0
        } else {
            omega_r.max(0.0)
        };
        let lambda = omega * self.radius / v.max(V_MIN);
        let (c_p, c_q) = self.cp_source.coefficients(lambda, beta_rad);
        let t_aero = 0.5 * self.rho * PI * self.radius.powi(3) * c_q * v * v;
        AeroPoint {
            lambda,
            c_p,
            c_q,
            t_aero,
            p_aero: t_aero * omega,
        }
    }

    /// Aerodynamic torque \[N.m\] (see [`Rotor::aero`]).
    pub fn torque(&self, omega_r: f64, v: f64, beta_rad: f64) -> f64 {
        self.aero(omega_r, v, beta_rad).t_aero
    }

    /// Bound on |dT_a/domega_r| \[N.m.s/rad\] at wind speed `v` and pitch
    /// `beta_rad`, from the built-in surface's bound on |dC_Q/dlambda|:
    /// `1/2 rho pi R^4 v |C_Q'|` (the `v^2 / max(v, V_MIN)` of the torque is at
    /// most `v`). `None` for a table.
    pub fn torque_slope_bound(&self, v: f64, beta_rad: f64) -> Option<f64> {
        match self.cp_source {
            CpSource::Analytic => {
                let slope = if beta_rad.abs() <= aero::LOW_PITCH_RAD {
                    aero::CQ_SLOPE_BOUND_LOW_PITCH
                } else {
                    aero::CQ_SLOPE_BOUND
                };
                Some(0.5 * self.rho * PI * self.radius.powi(4) * v.max(0.0) * slope)
            }
            CpSource::Table(_) => None,
        }
    }

    /// dT_a/domega_r \[N.m.s/rad\] by a central difference (one-sided at zero speed).
    pub fn dtorque_domega(&self, omega_r: f64, v: f64, beta_rad: f64) -> f64 {
        let h = 1e-6 * omega_r.abs().max(1.0);
        let lo = (omega_r - h).max(0.0);
        let hi = omega_r.max(0.0) + h;
        (self.torque(hi, v, beta_rad) - self.torque(lo, v, beta_rad)) / (hi - lo)
    }

    /// ISC gain K_opt ([`aero::optimal_mode_gain`]) \[N.m.s^2/rad^2\] of the
    /// built-in surface for this rotor's radius and density.
    pub fn k_opt(&self) -> f64 {
        aero::k_opt(self.rho, self.radius)
    }
}
