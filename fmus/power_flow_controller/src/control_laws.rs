//! The controller's laws as small pure functions (paper Sec. III).
//!
//! Notation (all on the rotor, low-speed, shaft):
//! - `omega`     rotor speed ω [rad/s]
//! - `omega_ref` speed reference ω_ref = λ_opt v̂ / R [rad/s]
//! - `domega_ref_dt` its time derivative [rad/s²]
//! - `e = omega - omega_ref` speed tracking error [rad/s]
//! - torques in [N.m], inertias in [kg.m²], damping in [N.m.s/rad]
//!
//! The one-mass plant these laws are designed for is Eq. (1):
//! `J_T dω/dt = T_a - K_T ω - T_g`, with the aerodynamic torque written
//! `T_a = M ω²` in Sec. III.
//!
//! Sign check of the adaptive law (done here once, relied on by the tests):
//! with `u = M ω² - K̂_T ω - Ĵ_T dω_ref/dt + K_D e` applied as `T_g` and
//! `T_a = M ω²`, Eq. (1) gives
//! `J_T de/dt = (K̂_T - K_T) ω + (Ĵ_T - J_T) dω_ref/dt - K_D e`.
//! With `H = ½ J_T e² + ½ (Ĵ_T - J_T)²/γ1 + ½ (K̂_T - K_T)²/γ2` (Eq. 2),
//! `dH/dt = e J_T de/dt + (Ĵ_T - J_T) dĴ_T/dt / γ1 + (K̂_T - K_T) dK̂_T/dt / γ2`,
//! and the update laws `dĴ_T/dt = -γ1 (dω_ref/dt) e`, `dK̂_T/dt = -γ2 ω e`
//! cancel the cross terms, leaving `dH/dt = -K_D e²` (Eqs. 3-4).

use std::f64::consts::PI;

/// Law 1, Indirect Speed Control (Sec. III, first equation) [N.m]:
/// `T_g = K_opt ω² - K_T ω`.
///
/// - `k_opt` optimal-mode gain [N.m.s²/rad²]
/// - `k_t` drive-train damping the law compensates [N.m.s/rad]
/// - `omega` rotor speed [rad/s]
pub fn isc_torque(k_opt: f64, k_t: f64, omega: f64) -> f64 {
    k_opt * omega * omega - k_t * omega
}

/// Law 2, adaptive Hamiltonian surface shaping power flow control
/// (Sec. III, `u = u_REF + Δu`) [N.m]:
/// `u = M ω² - K̂_T ω - Ĵ_T dω_ref/dt + K_D (ω - ω_ref)`.
///
/// - `aero_torque_estimate` the controller's `M ω²` [N.m]
/// - `k_t_hat` estimated damping K̂_T [N.m.s/rad]
/// - `inertia_feedforward` the term Ĵ_T dω_ref/dt [N.m] (the controller bounds it
///   under its braking limits)
/// - `k_d` derivative (tracking) gain K_D [N.m.s/rad]
pub fn hsspfc_torque(
    aero_torque_estimate: f64,
    k_t_hat: f64,
    inertia_feedforward: f64,
    k_d: f64,
    omega: f64,
    omega_ref: f64,
) -> f64 {
    aero_torque_estimate - k_t_hat * omega - inertia_feedforward + k_d * (omega - omega_ref)
}

/// Inertia adaptation rate (Sec. III, update laws) [kg.m²/s]:
/// `dĴ_T/dt = -γ1 (dω_ref/dt) e` with the tracking error `e = ω - ω_ref`
/// [rad/s] (or the part of it the robust law adapts on).
///
/// - `gamma_1` adaptation gain γ1 [kg.m².s²/rad² per s, i.e. (kg.m²/s)/(rad²/s³)]
pub fn inertia_adaptation_rate(gamma_1: f64, domega_ref_dt: f64, e: f64) -> f64 {
    -gamma_1 * domega_ref_dt * e
}

/// Damping adaptation rate (Sec. III, update laws) [N.m.s/rad per s]:
/// `dK̂_T/dt = -γ2 ω e` with the tracking error `e = ω - ω_ref` [rad/s].
///
/// - `gamma_2` adaptation gain γ2 [(N.m.s/rad per s)/(rad²/s²)]
pub fn damping_adaptation_rate(gamma_2: f64, omega: f64, e: f64) -> f64 {
    -gamma_2 * omega * e
}

/// The Hamiltonian of Eq. (2) [J]:
/// `H = ½ J_T e² + ½ (Ĵ_T - J_T)²/γ1 + ½ (K̂_T - K_T)²/γ2`.
///
/// `j_t`, `k_t` are the (nominal) true plant values, the estimates' targets.
/// A non-positive gain drops its term (that estimate is not adapted).
#[allow(clippy::too_many_arguments)]
pub fn hamiltonian(
    j_t: f64,
    k_t: f64,
    j_t_hat: f64,
    k_t_hat: f64,
    gamma_1: f64,
    gamma_2: f64,
    omega: f64,
    omega_ref: f64,
) -> f64 {
    let e = omega - omega_ref;
    let mut h = 0.5 * j_t * e * e;
    if gamma_1 > 0.0 {
        h += 0.5 * (j_t_hat - j_t).powi(2) / gamma_1;
    }
    if gamma_2 > 0.0 {
        h += 0.5 * (k_t_hat - k_t).powi(2) / gamma_2;
    }
    h
}

/// The passivity rate of Eq. (4) with the cross terms cancelled [W]:
/// `dH/dt = -K_D (ω - ω_ref)²`.
pub fn passivity_rate(k_d: f64, omega: f64, omega_ref: f64) -> f64 {
    let e = omega - omega_ref;
    -k_d * e * e
}

/// Speed reference of optimal tip-speed tracking [rad/s]: `ω_ref = λ_opt v / R`.
pub fn omega_reference(lambda_opt: f64, radius: f64, wind_speed: f64) -> f64 {
    lambda_opt * wind_speed / radius
}

/// [`omega_reference`] given `λ_opt/R` [1/m] computed once: one multiplication
/// per evaluation (see the controller's `Reciprocals`). Linear in the wind
/// speed, so it maps dv/dt to dω_ref/dt as well.
pub fn omega_reference_by_ratio(lambda_over_radius: f64, wind_speed: f64) -> f64 {
    lambda_over_radius * wind_speed
}

/// Aerodynamic torque from a wind speed and a power coefficient [N.m]:
/// `T_a = P_a / ω = ½ ρ π R² C_P v³ / ω` (Sec. II).
///
/// The rotor speed is floored at `omega_floor` [rad/s] (> 0) so a stopped
/// rotor gives a large but finite torque rather than a division by zero.
pub fn aero_torque(
    rho: f64,
    radius: f64,
    cp: f64,
    wind_speed: f64,
    omega: f64,
    omega_floor: f64,
) -> f64 {
    0.5 * rho * PI * radius * radius * cp * wind_speed.powi(3) / omega.max(omega_floor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_opt_puts_the_aerodynamic_torque_on_the_peak() {
        let (rho, r, cp, lam) = (1.225, 21.65, 0.45, 7.7);
        let k = aero::optimal_mode_gain(rho, r, cp, lam);
        let v = 7.0;
        let omega = lam * v / r;
        let t_a = aero_torque(rho, r, cp, v, omega, 1e-3);
        assert!((k * omega * omega - t_a).abs() < 1e-9 * t_a);
    }

    #[test]
    fn omega_reference_by_ratio_is_the_plain_law_to_rounding() {
        let (lambda, r) = (7.7, 21.65);
        for v in [3.0, 7.0, 11.15, 25.0, -0.4] {
            let plain = omega_reference(lambda, r, v);
            let fast = omega_reference_by_ratio(lambda / r, v);
            assert!(
                (fast - plain).abs() <= 4.0 * f64::EPSILON * plain.abs(),
                "{fast} vs {plain}"
            );
        }
    }

    #[test]
    fn isc_and_hsspfc_agree_when_tracking_on_the_curve_at_steady_wind() {
        let (k, kt, omega) = (9000.0, 300.0, 2.5);
        let isc = isc_torque(k, kt, omega);
        let hss = hsspfc_torque(k * omega * omega, kt, 0.0, 2.5e5, omega, omega);
        assert_eq!(isc, hss);
    }

    #[test]
    fn update_laws_cancel_the_cross_terms_of_dh_dt() {
        // Exact dH/dt along J de/dt = (K̂-K) ω + (Ĵ-J) dω_ref/dt - K_D e.
        let (j, k, jh, kh, g1, g2, kd) = (3.9e5, 300.0, 3.0e5, 500.0, 4e5, 400.0, 2.5e5);
        let (omega, omega_ref, dref) = (2.6, 2.4, 0.07);
        let e = omega - omega_ref;
        let j_de = (kh - k) * omega + (jh - j) * dref - kd * e;
        let djh = inertia_adaptation_rate(g1, dref, e);
        let dkh = damping_adaptation_rate(g2, omega, e);
        let dh = e * j_de + (jh - j) * djh / g1 + (kh - k) * dkh / g2;
        let expected = passivity_rate(kd, omega, omega_ref);
        assert!(
            (dh - expected).abs() < 1e-9 * expected.abs(),
            "{dh} vs {expected}"
        );
        assert!(hamiltonian(j, k, jh, kh, g1, g2, omega, omega_ref) > 0.0);
    }
}
