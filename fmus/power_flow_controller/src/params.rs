//! The controller's parameters ([`ControllerParams`]): the FMI parameters of
//! `modelDescription/PowerFlowController.xml` as typed fields, their defaults
//! (the XML's start values) and their checks; and the switches among laws.

/// Betz limit, the largest physically possible power coefficient (16/27).
pub const BETZ_LIMIT: f64 = 16.0 / 27.0;

/// Which control law sets the generator torque (FMI parameter `law`). Every
/// law runs under the same rated-power limit and pitch loop
/// (the `controller` module docs, "Operating regions").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlLaw {
    /// 1: Indirect Speed Control baseline, `T_g = K_opt ω² - K_T ω`.
    IndirectSpeedControl = 1,
    /// 2: adaptive Hamiltonian surface shaping power flow control.
    AdaptiveHsspfc = 2,
    /// 3: ROSCO's tip-speed-ratio tracking PI torque control (Abbas et al.,
    /// Wind Energ. Sci. 7, 2022, Sec. 2.2): `T_g = K_p e + K_i ∫e`,
    /// `e = ω - ω_ref`, `ω_ref = min(λ_opt v̂/R, ω_rated)`, gains placing the
    /// poles of the rotor linearised on the optimal curve.
    TsrTrackingPi = 3,
    /// 4: `K ω² - K_T ω` with the optimally reduced gain `K = K_reduction
    /// K_opt` for turbulent wind (Johnson et al., IEEE Control Systems
    /// Magazine 26(3), 2006, Sec. "Standard control": a K below K_opt lets the
    /// rotor follow gusts sooner and captures more energy in turbulence).
    ReducedGainKOmega2 = 4,
}

impl ControlLaw {
    /// The law for an FMI Integer code (1 to 4).
    pub fn from_code(code: i32) -> Result<Self, String> {
        match code {
            1 => Ok(Self::IndirectSpeedControl),
            2 => Ok(Self::AdaptiveHsspfc),
            3 => Ok(Self::TsrTrackingPi),
            4 => Ok(Self::ReducedGainKOmega2),
            _ => Err(format!(
                "law = {code} is not a control law: use 1 (ISC), 2 (adaptive HSSPFC), 3 (TSR-tracking PI) or 4 (K w^2 with the reduced gain)"
            )),
        }
    }

    /// The FMI Integer code of the law.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// Which adaptation law law 2 uses (FMI parameter `adaptation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptationLaw {
    /// 1: the paper's gradient laws as printed (Sec. III), with only the
    /// projection onto the estimate bounds and the freeze at the torque limits.
    Paper = 1,
    /// 2 (default): the paper's laws with the standard robust modifications,
    /// σ-modification leakage toward the nominal values, a dead zone on the
    /// speed error and a persistency-of-excitation gate (see [`ControllerParams`]).
    Robust = 2,
}

impl AdaptationLaw {
    /// The law for an FMI Integer code (1 or 2).
    pub fn from_code(code: i32) -> Result<Self, String> {
        match code {
            1 => Ok(Self::Paper),
            2 => Ok(Self::Robust),
            _ => Err(format!(
                "adaptation = {code} is not an adaptation law: use 1 (the paper's) or 2 (robust)"
            )),
        }
    }

    /// The FMI Integer code.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// What the adaptive law uses for the aerodynamic torque `M ω²` it cannot
/// measure (FMI parameter `aero_torque_model`).
///
/// The default is [`AeroTorqueModel::OptimalCurve`]: it needs no wind
/// measurement in the torque path (a nacelle anemometer is noisy and does not
/// measure the rotor-effective wind, and model 2 turns every wind error into
/// torque through `v̂³`); it is exact where the controller keeps the rotor,
/// on the C_P peak (λ = λ_opt); and away from the peak its error is
/// restoring, since `T_a / (K_opt ω²) = (C_P(λ)/λ³) / (C_Pmax/λ_opt³)` falls
/// through 1 as λ rises through λ_opt: below the peak the rotor gets more
/// torque than assumed and speeds up, above it less and slows down. The
/// `K_D` term then only has to remove what is left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AeroTorqueModel {
    /// 1: `M ω² = K_opt ω²`, the aerodynamic torque on the optimal-C_P curve.
    OptimalCurve = 1,
    /// 2: `½ ρ π R² C_P(λ̂) v̂³ / ω` with `λ̂ = ω R / v̂` and the
    /// [`ControllerParams::power_coefficient`] curve.
    WindEstimate = 2,
}

impl AeroTorqueModel {
    /// The model for an FMI Integer code (1 or 2).
    pub fn from_code(code: i32) -> Result<Self, String> {
        match code {
            1 => Ok(Self::OptimalCurve),
            2 => Ok(Self::WindEstimate),
            _ => Err(format!(
                "aero_torque_model = {code} is not a model: use 1 (K_opt w^2, optimal curve) or 2 (from the wind estimate)"
            )),
        }
    }

    /// The FMI Integer code of the model.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// Power coefficient C_P(λ) at fine pitch used by `aero_torque_model = 2`
/// (a plain function pointer so the parameters stay `Copy` and step never
/// allocates).
pub type PowerCoefficientFn = fn(f64) -> f64;

/// Default C_P(λ) of the controller's wind-based torque estimate: the
/// turbine's built-in CART surface ([`aero::cp`]) at fine pitch, so that
/// model 2 and the `WindTurbine` FMU agree by default.
pub fn default_power_coefficient(lambda: f64) -> f64 {
    aero::cp(lambda, 0.0)
}

/// The controller's parameters. Field names follow the FMI variable names
/// users wire by, in snake case. Defaults: the start values of the XML
/// ([`ControllerParams::from_start_values`]).
#[derive(Clone, Copy, Debug)]
pub struct ControllerParams {
    /// `law`: 1 = ISC baseline, 2 = adaptive HSSPFC (default).
    pub law: ControlLaw,
    /// `aero_torque_model`: what stands for `M ω²` in law 2.
    pub aero_torque_model: AeroTorqueModel,
    /// `consistent_reference`: build ω_ref from the derivative filter's
    /// low-pass state so dω_ref/dt is its exact derivative (see module docs).
    pub consistent_reference: bool,
    /// `rho`: air density [kg/m³].
    pub rho: f64,
    /// `R`: rotor radius [m].
    pub radius: f64,
    /// `lambda_opt`: optimal tip-speed ratio [-].
    pub lambda_opt: f64,
    /// `C_p_max`: peak power coefficient [-] (for K_opt).
    pub cp_max: f64,
    /// `K_opt`: optimal-mode gain [N.m.s²/rad²]; 0 = compute it from `rho`,
    /// `R`, `C_p_max`, `lambda_opt` ([`aero::optimal_mode_gain`]).
    pub k_opt: f64,
    /// C_P(λ) at fine pitch for `aero_torque_model = 2`.
    pub power_coefficient: PowerCoefficientFn,
    /// `J_T`: nominal rotor-side inertia [kg.m²] (H's reference value).
    pub j_t: f64,
    /// `K_T`: nominal drive-train damping [N.m.s/rad] (used by ISC, and H's
    /// reference value).
    pub k_t: f64,
    /// `J_T_hat_start`: initial inertia estimate [kg.m²].
    pub j_t_hat_start: f64,
    /// `K_T_hat_start`: initial damping estimate [N.m.s/rad].
    pub k_t_hat_start: f64,
    /// `J_T_hat_min`, `J_T_hat_max`: projection bounds of Ĵ_T [kg.m²].
    pub j_t_hat_min: f64,
    pub j_t_hat_max: f64,
    /// `K_T_hat_min`, `K_T_hat_max`: projection bounds of K̂_T [N.m.s/rad].
    pub k_t_hat_min: f64,
    pub k_t_hat_max: f64,
    /// `K_D`: tracking gain [N.m.s/rad].
    pub k_d: f64,
    /// `gamma_1`: inertia adaptation gain [(kg.m²/s)/(rad²/s³)]; 0 = off.
    pub gamma_1: f64,
    /// `gamma_2`: damping adaptation gain [(N.m.s/rad/s)/(rad²/s²)]; 0 = off.
    pub gamma_2: f64,
    /// `tau_v`: wind estimator time constant [s].
    pub tau_v: f64,
    /// `tau_d`: derivative filter time constant [s].
    pub tau_d: f64,
    /// `tau_g`: generator torque actuator time constant [s].
    pub tau_g: f64,
    /// `T_g_max`: generator torque limit [N.m] on the rotor shaft.
    pub t_g_max: f64,
    /// `T_g_rate_max`: generator torque rate limit [N.m/s].
    pub t_g_rate_max: f64,
    /// `tolerance`: relative tolerance of the internal Rosenbrock RODAS4
    /// integration [-], in (0, 0.1).
    pub rtol: f64,

    // ---- Operating regions (every law)
    /// `P_rated`: rated power [W]; the torque ceiling is `P_rated/ω` above it.
    pub p_rated: f64,
    /// `omega_rated`: rated rotor speed [rad/s], the pitch loop's set point
    /// and the ceiling of ω_ref.
    pub omega_rated: f64,
    /// `omega_cut_in`: rotor speed [rad/s] above which the generator is
    /// expected to deliver power (for the zero-power time only).
    pub omega_cut_in: f64,
    /// `K_reduction`: law 4's gain as a fraction of K_opt [-].
    pub k_reduction: f64,
    /// `vs_omega_n`, `vs_zeta`: law 3's torque-loop natural frequency [rad/s]
    /// and damping ratio [-].
    pub vs_omega_n: f64,
    pub vs_zeta: f64,

    // ---- Pitch
    /// `beta_min`, `beta_max`: pitch position limits [rad].
    pub beta_min: f64,
    pub beta_max: f64,
    /// `beta_rate_max`: pitch rate limit [rad/s].
    pub beta_rate_max: f64,
    /// `tau_beta`: pitch actuator time constant [s].
    pub tau_beta: f64,
    /// `pitch_omega_n`, `pitch_zeta`: design natural frequency [rad/s] and
    /// damping ratio [-] of the scheduled pitch loop.
    pub pitch_omega_n: f64,
    pub pitch_zeta: f64,

    // ---- Over-braking limits of law 2
    /// `braking_limits`: bound the feedforward and the torque floor (true),
    /// or the paper's literal law, torque only clamped at 0 (false).
    pub braking_limits: bool,
    /// `feedforward_max`: bound on |Ĵ_T dω_ref/dt| [N.m].
    pub feedforward_max: f64,
    /// `torque_floor_fraction`: law 2's torque floor as a fraction of the
    /// optimal-curve torque `K_opt ω²` [-].
    pub torque_floor_fraction: f64,

    // ---- Robust adaptation of law 2
    /// `adaptation`: the paper's laws (1) or the robust ones (2).
    pub adaptation: AdaptationLaw,
    /// `sigma`: σ-modification leakage rate [1/s] toward J_T, K_T.
    pub sigma: f64,
    /// `dead_zone`: half-width of the speed-error dead zone [rad/s].
    pub dead_zone: f64,
    /// `pe_time_constant`: averaging time of the excitation monitor [s].
    pub pe_time_constant: f64,
    /// `pe_threshold`: RMS dω_ref/dt below which the adaptation freezes
    /// (fully open at twice it) [rad/s²].
    pub pe_threshold: f64,
    /// The frequency support (`frequency_support`, `f_n`, `K_inertia`, ...;
    /// module `frequency_support`).
    pub support: crate::frequency_support::SupportParams,
    /// The wind-speed estimator (`wind_estimator`, `gamma_wse`; module `wind_estimator`).
    pub estimator: crate::wind_estimator::EstimatorParams,
}

impl ControllerParams {
    /// Checks the relations between parameters; the XML's ranges (finite,
    /// `min`, `max`, strict where marked), which the export layer enforces,
    /// hold already.
    pub fn validate(&self) -> Result<(), String> {
        if self.beta_min >= self.beta_max {
            return Err(format!(
                "beta_min = {} rad must lie below beta_max = {} rad",
                self.beta_min, self.beta_max
            ));
        }
        let bounds = [
            (
                "J_T_hat",
                self.j_t_hat_min,
                self.j_t_hat_start,
                self.j_t_hat_max,
            ),
            (
                "K_T_hat",
                self.k_t_hat_min,
                self.k_t_hat_start,
                self.k_t_hat_max,
            ),
        ];
        for (name, min, start, max) in bounds {
            if !(min <= start && start <= max) {
                return Err(format!(
                    "{name}_min <= {name}_start <= {name}_max is violated: {min} <= {start} <= {max}"
                ));
            }
        }
        if self.aero_torque_model == AeroTorqueModel::WindEstimate {
            let cp = (self.power_coefficient)(self.lambda_opt);
            if !(cp.is_finite() && (0.0..=BETZ_LIMIT).contains(&cp)) {
                return Err(format!(
                    "the power coefficient curve gives C_p({}) = {cp}, outside [0, 16/27]",
                    self.lambda_opt
                ));
            }
        }
        Ok(())
    }

    /// The optimal-mode gain in use [N.m.s²/rad²]: the user's `K_opt` if
    /// positive, else [`aero::optimal_mode_gain`] of `rho`, `R`, `C_p_max`,
    /// `lambda_opt`.
    pub fn effective_k_opt(&self) -> f64 {
        if self.k_opt > 0.0 {
            self.k_opt
        } else {
            aero::optimal_mode_gain(self.rho, self.radius, self.cp_max, self.lambda_opt)
        }
    }
}
