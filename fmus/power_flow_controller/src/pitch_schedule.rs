//! Gain schedule of the above-rated PI pitch controller, computed from the
//! C_P surface as ROSCO does (Abbas et al., Wind Energ. Sci. 7, 2022,
//! Sec. 2.3): for each pitch angle β_k the steady above-rated operating point
//! (ω = ω_rated, P = P_rated) fixes the wind speed v_k, where the one-mass
//! rotor `J_T dω/dt = T_a(ω, v, β) - P_rated/ω` linearises to
//!
//! ```text
//! dδω/dt = A δω + B δβ,  A = (∂T_a/∂ω + P_rated/ω_rated²)/J_T   [1/s]
//!                         B = (∂P_a/∂β)/(ω_rated J_T)           [rad/s² per rad]
//! ```
//!
//! (the constant-power generator torque contributes `+P_rated/ω²`). With
//! `β = K_p e + K_i ∫e`, `e = ω - ω_rated`, the closed loop
//! `s² - (A + B K_p) s - B K_i` gets the chosen natural frequency ω_n and
//! damping ζ with `K_p = -(2 ζ ω_n + A)/B` [s] and `K_i = -ω_n²/B` [1]
//! (B < 0: pitching to feather sheds power). Between table points the gains
//! are interpolated linearly in the current pitch angle.

use crate::control_blocks::interpolate;
use std::f64::consts::PI;

/// Number of pitch angles in the schedule.
pub const N_SCHEDULE: usize = 46;

/// Upper end of the table [rad] (45°): beyond it the end gains are held.
const BETA_TABLE_MAX: f64 = 45.0 * PI / 180.0;

/// What the schedule is computed from (all SI).
#[derive(Clone, Copy, Debug)]
pub struct ScheduleInputs {
    pub rho: f64,
    pub radius: f64,
    pub j_t: f64,
    pub p_rated: f64,
    pub omega_rated: f64,
    pub beta_min: f64,
    pub beta_max: f64,
    /// Closed-loop natural frequency [rad/s] and damping ratio [-].
    pub omega_n: f64,
    pub zeta: f64,
    /// The rotor's C_P(λ, β) (β in rad).
    pub cp: fn(f64, f64) -> f64,
}

/// The tabulated schedule: pitch [rad], the steady wind speed at that pitch
/// [m/s], K_p [s] and K_i [1]. `len` entries are valid.
#[derive(Clone, Copy, Debug)]
pub struct PitchSchedule {
    pub beta: [f64; N_SCHEDULE],
    pub wind: [f64; N_SCHEDULE],
    pub k_p: [f64; N_SCHEDULE],
    pub k_i: [f64; N_SCHEDULE],
    pub len: usize,
}

impl ScheduleInputs {
    fn aero_power(&self, omega: f64, v: f64, beta: f64) -> f64 {
        0.5 * self.rho
            * PI
            * self.radius.powi(2)
            * (self.cp)(omega * self.radius / v, beta)
            * v.powi(3)
    }

    /// The wind speed [m/s] at which the rotor at ω_rated and pitch `beta`
    /// captures P_rated, on the branch where power rises with wind (bisection
    /// between the fine-pitch rated wind and 60 m/s); `None` if unreachable.
    pub fn rated_wind(&self, beta: f64) -> Option<f64> {
        let f = |v: f64| self.aero_power(self.omega_rated, v, beta) - self.p_rated;
        // Start low enough that the rotor at ω_rated is far above its peak λ.
        let (lo, hi) = (3.0, 60.0);
        if f(lo) >= 0.0 || f(hi) <= 0.0 {
            return None;
        }
        Some(numerics::bisect(f, hi, lo, 80))
    }

    /// `(A [1/s], B [1/s² per rad])` of the linearisation at pitch `beta`, wind `v`.
    pub fn linearisation(&self, beta: f64, v: f64) -> (f64, f64) {
        let w = self.omega_rated;
        let dw = 1e-5 * w;
        let torque = |omega: f64| self.aero_power(omega, v, beta) / omega;
        let dta_domega = (torque(w + dw) - torque(w - dw)) / (2.0 * dw);
        // One-sided in β: the surface is clamped at β = 0.
        let db = 1e-5;
        let dp_dbeta = (self.aero_power(w, v, beta + db) - self.aero_power(w, v, beta)) / db;
        let a = (dta_domega + self.p_rated / (w * w)) / self.j_t;
        let b = dp_dbeta / (w * self.j_t);
        (a, b)
    }

    /// Builds the schedule over `[beta_min, min(beta_max, 45°)]`.
    pub fn schedule(&self) -> PitchSchedule {
        let mut s = PitchSchedule {
            beta: [0.0; N_SCHEDULE],
            wind: [0.0; N_SCHEDULE],
            k_p: [0.0; N_SCHEDULE],
            k_i: [0.0; N_SCHEDULE],
            len: 0,
        };
        let top = self.beta_max.min(BETA_TABLE_MAX).max(self.beta_min);
        for k in 0..N_SCHEDULE {
            let beta = self.beta_min + (top - self.beta_min) * k as f64 / (N_SCHEDULE - 1) as f64;
            let Some(v) = self.rated_wind(beta) else {
                continue;
            };
            let (a, b) = self.linearisation(beta, v);
            if !(b < 0.0 && a.is_finite()) {
                continue;
            }
            let n = s.len;
            if n > 0 && beta <= s.beta[n - 1] {
                continue;
            }
            s.beta[n] = beta;
            s.wind[n] = v;
            s.k_p[n] = (-(2.0 * self.zeta * self.omega_n + a) / b).max(0.0);
            s.k_i[n] = -self.omega_n * self.omega_n / b;
            s.len += 1;
        }
        s
    }
}

impl PitchSchedule {
    /// `(K_p [s], K_i [1])` at pitch `beta` [rad].
    pub fn gains(&self, beta: f64) -> (f64, f64) {
        let n = self.len;
        (
            interpolate(&self.beta[..n], &self.k_p[..n], beta),
            interpolate(&self.beta[..n], &self.k_i[..n], beta),
        )
    }

    /// The steady pitch [rad] at wind speed `v` [m/s] above rated
    /// (`beta[0]` below), for a start in equilibrium.
    pub fn steady_pitch(&self, v: f64) -> f64 {
        let n = self.len;
        interpolate(&self.wind[..n], &self.beta[..n], v)
    }

    /// The lowest wind speed [m/s] at which the rotor at ω_rated and fine
    /// pitch captures P_rated (the start of region 3).
    pub fn rated_wind(&self) -> f64 {
        self.wind[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cart() -> ScheduleInputs {
        ScheduleInputs {
            rho: 1.225,
            radius: 21.65,
            j_t: 3.9e5,
            p_rated: 600e3,
            omega_rated: 4.3668,
            beta_min: 0.0,
            beta_max: PI / 2.0,
            omega_n: 0.6,
            zeta: 0.7,
            cp: aero::cp,
        }
    }

    #[test]
    fn schedule_places_each_pitch_at_rated_power_and_falls_with_pitch_sensitivity() {
        let inp = cart();
        let s = inp.schedule();
        assert!(s.len > 30, "{}", s.len);
        for k in 0..s.len {
            let p = inp.aero_power(inp.omega_rated, s.wind[k], s.beta[k]);
            assert!((p / 600e3 - 1.0).abs() < 1e-9);
            assert!(s.k_i[k] > 0.0 && s.k_p[k] >= 0.0);
            if s.wind[k] < 30.0 {
                // Up to 30 m/s the rotor's own damping is below the design's.
                assert!(s.k_p[k] > 0.0, "{k}");
            }
            if k > 0 {
                assert!(s.wind[k] > s.wind[k - 1], "wind rises with pitch");
            }
        }
        // |dP/dβ| grows with wind, so the gains fall (ROSCO's schedule shape).
        assert!(s.k_i[s.len - 1] < 0.3 * s.k_i[0]);
        // Rated wind at fine pitch: between the C_P-peak estimate (11.2 m/s)
        // and 12 m/s.
        assert!((11.0..12.0).contains(&s.rated_wind()), "{}", s.rated_wind());
        // 25 m/s is covered by the table.
        assert!(s.wind[s.len - 1] > 25.0);
    }

    #[test]
    fn closed_loop_poles_of_the_linearisation_are_the_design_poles() {
        let inp = cart();
        let s = inp.schedule();
        for k in [0, 10, 30] {
            let (a, b) = inp.linearisation(s.beta[k], s.wind[k]);
            // s² - (A + B K_p) s - B K_i = s² + 2 ζ ω_n s + ω_n²
            assert!(((-(a + b * s.k_p[k])) - 2.0 * 0.7 * 0.6).abs() < 1e-9);
            assert!((-b * s.k_i[k] - 0.36).abs() < 1e-9);
        }
    }
}
