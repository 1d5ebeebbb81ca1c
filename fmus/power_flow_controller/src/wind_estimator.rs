//! A rotor-effective wind-speed estimator from what a turbine controller
//! measures: rotor speed, generator torque and pitch (the immersion and
//! invariance estimator of ROSCO's WSE, Ortega et al., "Estimation of
//! rotor effective wind speed: a comparison", IEEE Trans. Control Syst.
//! Technol. 21(4), 2013):
//!
//! ```text
//! v̂ = ξ + γ ω,     dξ/dt = -(γ/J_T) (T_a(ω, v̂, β) - K_T ω - T_g)
//! ```
//!
//! With the plant `J_T dω/dt = T_a(ω, v, β) - K_T ω - T_g` the error obeys
//! `dv̂/dt = (γ/J_T) (T_a(v) - T_a(v̂))`: since the aerodynamic torque rises
//! with the wind, v̂ converges to the rotor-effective wind with the time
//! constant `J_T / (γ ∂T_a/∂v)` (about 1 s at 7 m/s for the default γ).
//! Sampled once per communication step (explicit Euler over the step, as
//! the pitch loop), with the built-in C_P surface as the model of the rotor.

/// Wind speed [m/s] below which the estimate is held: λ = ωR/v̂ would blow up.
pub const V_EST_MIN: f64 = 0.5;

/// The estimator's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindEstimate {
    /// ξ [m/s], the integrated part.
    pub xi: f64,
    /// v̂ [m/s], the estimate held over the present step.
    pub v: f64,
}

/// The rotor model the estimator inverts: `T_a(ω, v, β)` [N.m] from air
/// density [kg/m³], radius [m] and the C_P surface.
#[derive(Clone, Copy, Debug)]
pub struct RotorModel {
    pub rho: f64,
    pub radius: f64,
    pub j_t: f64,
    pub k_t: f64,
    pub cp: fn(f64, f64) -> f64,
}

impl RotorModel {
    /// Aerodynamic torque [N.m] at rotor speed `omega` (floored at 0.1 rad/s),
    /// wind `v` and pitch `beta`.
    pub fn torque(&self, omega: f64, v: f64, beta: f64) -> f64 {
        let omega = omega.max(0.1);
        let lambda = omega * self.radius / v;
        let power = 0.5
            * self.rho
            * std::f64::consts::PI
            * self.radius
            * self.radius
            * (self.cp)(lambda, beta)
            * v
            * v
            * v;
        power / omega
    }
}

impl WindEstimate {
    /// Starts at the wind `v0` [m/s] with the rotor at `omega0` [rad/s].
    pub fn new(v0: f64, omega0: f64, gamma: f64) -> Self {
        let v = v0.max(V_EST_MIN);
        Self {
            xi: v - gamma * omega0,
            v,
        }
    }

    /// The sample with the gain `gamma` [m/rad] (`gamma_wse`, v̂ per rad/s of
    /// rotor speed) at rotor speed `omega` [rad/s], applied torque `t_g` [N.m]
    /// and pitch `beta` [rad]: the estimate for the coming step of `h` [s],
    /// then ξ advanced over it.
    pub fn sample(&mut self, gamma: f64, m: &RotorModel, omega: f64, t_g: f64, beta: f64, h: f64) {
        self.v = (self.xi + gamma * omega).max(V_EST_MIN);
        let residual = m.torque(omega, self.v, beta) - m.k_t * omega - t_g;
        self.xi -= gamma / m.j_t * residual * h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> RotorModel {
        RotorModel {
            rho: 1.225,
            radius: 21.65,
            j_t: 3.9e5,
            k_t: 400.0,
            cp: aero::cp,
        }
    }

    #[test]
    fn the_estimate_converges_to_the_wind_that_drives_the_rotor() {
        // The rotor held at 2.8 rad/s in 8 m/s with the torque that balances it
        // (so that ω stays constant): the estimate, started at 5 m/s, converges.
        let m = model();
        let gamma = 15.0;
        let (omega, v, beta) = (2.8, 8.0, 0.0);
        let t_g = m.torque(omega, v, beta) - m.k_t * omega;
        let mut e = WindEstimate::new(5.0, omega, gamma);
        let mut t: f64 = 0.0;
        let mut after_2s = 0.0;
        while t < 20.0 {
            e.sample(gamma, &m, omega, t_g, beta, 0.01);
            t += 0.01;
            if (t - 2.0).abs() < 0.005 {
                after_2s = e.v;
            }
        }
        assert!((e.v - v).abs() < 1e-9, "{}", e.v);
        // Time constant J/(γ ∂T_a/∂v), about 1 s: most of the 3 m/s gap is gone in 2 s.
        assert!((v - after_2s).abs() < 0.5, "{after_2s}");
    }
}
