//! What the controller derives from its parameters (the generated
//! [`Params`], named as in `modelDescription/PowerFlowController.xml`): the
//! decoded mode switches, the relations between parameters, the optimal-mode
//! gain in use.

use crate::Params;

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
    /// speed error and a persistency-of-excitation gate (`sigma`, `dead_zone`, `pe_threshold`).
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
    /// controller's power coefficient curve ([`default_power_coefficient`] in the FMU).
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

/// The mode switches of the parameters, decoded from their Integer codes
/// (`law`, `aero_torque_model`, `adaptation`, `frequency_support`,
/// `wind_estimator`): what the controller matches on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes {
    pub law: ControlLaw,
    pub aero_torque_model: AeroTorqueModel,
    pub adaptation: AdaptationLaw,
    pub frequency_support: bool,
    pub wind_estimator: bool,
}

impl Modes {
    /// The modes of `p`; a code that is no mode is refused with the choices.
    pub fn of(p: &Params) -> Result<Self, String> {
        Ok(Self {
            law: ControlLaw::from_code(p.law)?,
            aero_torque_model: AeroTorqueModel::from_code(p.aero_torque_model)?,
            adaptation: AdaptationLaw::from_code(p.adaptation)?,
            frequency_support: match p.frequency_support {
                0 => false,
                1 => true,
                code => {
                    return Err(format!(
                        "frequency_support = {code} is not a mode: use 0 (off) or 1 (inertia, droop and LFSM-O)"
                    ))
                }
            },
            wind_estimator: match p.wind_estimator {
                0 => false,
                1 => true,
                code => {
                    return Err(format!(
                        "wind_estimator = {code} is not a mode: use 0 (the measured v_meas) or 1 (the I&I estimate)"
                    ))
                }
            },
        })
    }
}

/// Checks the relations between parameters (the XML's ranges, finite,
/// `min`, `max`, strict where marked, which the export layer enforces, hold
/// already) and decodes the modes. With `aero_torque_model = 2` the power
/// coefficient curve must stay within Betz's limit at `lambda_opt`.
pub fn check(p: &Params, power_coefficient: PowerCoefficientFn) -> Result<Modes, String> {
    let modes = Modes::of(p)?;
    if p.beta_min >= p.beta_max {
        return Err(format!(
            "beta_min = {} rad must lie below beta_max = {} rad",
            p.beta_min, p.beta_max
        ));
    }
    let bounds = [
        ("J_T_hat", p.J_T_hat_min, p.J_T_hat_start, p.J_T_hat_max),
        ("K_T_hat", p.K_T_hat_min, p.K_T_hat_start, p.K_T_hat_max),
    ];
    for (name, min, start, max) in bounds {
        if !(min <= start && start <= max) {
            return Err(format!(
                "{name}_min <= {name}_start <= {name}_max is violated: {min} <= {start} <= {max}"
            ));
        }
    }
    if modes.aero_torque_model == AeroTorqueModel::WindEstimate {
        let cp = power_coefficient(p.lambda_opt);
        if !(cp.is_finite() && (0.0..=BETZ_LIMIT).contains(&cp)) {
            return Err(format!(
                "the power coefficient curve gives C_p({}) = {cp}, outside [0, 16/27]",
                p.lambda_opt
            ));
        }
    }
    Ok(modes)
}

/// The optimal-mode gain in use [N.m.s²/rad²]: `K_opt` if positive, else
/// [`aero::optimal_mode_gain`] of `rho`, `R`, `C_p_max`, `lambda_opt`.
pub fn effective_k_opt(p: &Params) -> f64 {
    if p.K_opt > 0.0 {
        p.K_opt
    } else {
        aero::optimal_mode_gain(p.rho, p.R, p.C_p_max, p.lambda_opt)
    }
}
