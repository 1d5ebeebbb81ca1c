//! The power-flow controller as a continuous-time system with held inputs.
//!
//! The controller has five states ([`ControllerState`], indices in [`idx`]):
//! the first-order wind estimate v̂, the low-pass state of the derivative
//! filter, the adapted estimates Ĵ_T and K̂_T, and the applied generator
//! torque T_g (an actuator state, so the torque rate limit does not depend on
//! the communication step and T_g has no direct feedthrough from ω).
//!
//! Over one communication step the inputs ω and v_meas are held constant
//! (zero-order hold) and all states are integrated with error control by
//! [`numerics::integrate`] (explicit Dormand–Prince 5(4) where the step is far
//! inside its stability region, as at the 10 ms of the study, the Rosenbrock
//! RODAS4 method otherwise), so the result depends on the communication step
//! only through that hold.
//!
//! # Signal chain (paper Sec. II-III)
//! ```text
//! v_meas ─► 1/(τ_v s + 1) ─► v̂ ─┬─► s/(τ_d s + 1) ─► dv̂/dt (filtered)
//!                                └─► 1/(τ_d s + 1) ─► v_ref   (same state)
//! ω_ref = λ_opt v_ref / R,  dω_ref/dt = (λ_opt / R) dv̂/dt (filtered)
//! u = law 1 (ISC), 2 (adaptive HSSPFC), 3 (TSR PI) or 4 (reduced-gain Kω²)
//! dT_g/dt = clamp((u_sat - T_g)/τ_g, -rate, +rate)
//! ```
//! # Operating regions and pitch (every law)
//! ```text
//! ω_ref = min(λ_opt v_ref / R, ω_rated)        (dω_ref/dt = 0 at the ceiling)
//! u_sat = clamp(u, T_floor(ω), T_ceil(ω)),  T_ceil = min(T_g_max, P_rated/ω)
//! T_floor = torque_floor_fraction K_opt ω²  (laws 2, 3 with braking_limits), else 0
//! sampled once per communication step h (module `pitch_schedule`):
//!   β_cmd = PI(ω - ω_rated; K_p(β), K_i(β)),   β ← rate-limited lag over h
//! ```
//! Region 2 tracks the C_P peak (or law 4's reduced-gain curve); on the CART
//! the optimal curve meets P_rated at 3.97 rad/s, below ω_rated, so region 2½
//! is the constant-power branch `T_g = P_rated/ω` on which the rotor speeds
//! up to ω_rated; region 3 holds P_rated and ω_rated with the pitch.
//!
//! The sampled states ([`DiscreteState`]: pitch actuator and PI integral,
//! law 3's torque integral, the excitation monitor, the time counters) are
//! updated at the start of each step from the inputs of that step and held
//! while the continuous states are integrated, as a turbine controller
//! sampled at its own rate (ROSCO's structure).
//!
//! With the parameter `consistent_reference` (the default) `v_ref` is
//! the low-pass companion of the derivative filter, i.e. v̂ delayed by τ_d, so
//! that the `dω_ref/dt` fed forward is *exactly* the derivative of the `ω_ref`
//! tracked. Only then does the Hamiltonian argument of Eqs. (2)-(4)
//! (`dH/dt = -K_D e²` with exact parameters) hold while the wind changes; with
//! `v_ref = v̂` (set `consistent_reference = false`, the literal reading of
//! "ω_ref = λ_opt v̂/R") the fed-forward derivative lags the reference by τ_d,
//! which leaves a residual `J_T e (dω_ref/dt|filtered - dω_ref/dt|true)` in dH/dt
//! and biases K̂_T under periodic wind (the tests measure it).

use crate::control_blocks::{
    at_rate_limit, dead_zone, first_order_rate, low_pass, ramp, rate_limited_lag, saturate,
    smooth_ceiling, PiController,
};
use crate::control_laws::{
    aero_torque, damping_adaptation_rate, hamiltonian, hsspfc_torque, inertia_adaptation_rate,
    isc_torque, omega_reference_by_ratio, passivity_rate,
};
use crate::frequency_support::{SampleInputs, SupportState};
pub use crate::params::{
    check, default_power_coefficient, effective_k_opt, AdaptationLaw, AeroTorqueModel, ControlLaw,
    Modes, PowerCoefficientFn, BETZ_LIMIT,
};
use crate::pitch_schedule::{PitchSchedule, ScheduleInputs};
use crate::wind_estimator::{RotorModel, WindEstimate};
use crate::Params;
use numerics::{integrate, OdeStats, OdeSystem, Tolerances};

/// Number of controller states.
pub const N_STATES: usize = 5;

/// The integrator's view of the continuous states: [`Continuous`] as an
/// array, in field order.
pub type ControllerState = [f64; N_STATES];

/// The controller's continuous states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Continuous {
    /// First-order wind-speed estimate v̂ [m/s].
    pub v_hat: f64,
    /// Low-pass state of the derivative filter, v̂ filtered by 1/(τ_d s + 1) [m/s].
    pub v_hat_lowpass: f64,
    /// Inertia estimate Ĵ_T [kg.m²].
    pub j_t_hat: f64,
    /// Damping estimate K̂_T [N.m.s/rad].
    pub k_t_hat: f64,
    /// Applied generator torque T_g [N.m] on the rotor shaft.
    pub t_g: f64,
}

impl Continuous {
    #[inline]
    pub fn from_array(y: ControllerState) -> Self {
        let [v_hat, v_hat_lowpass, j_t_hat, k_t_hat, t_g] = y;
        Self {
            v_hat,
            v_hat_lowpass,
            j_t_hat,
            k_t_hat,
            t_g,
        }
    }

    #[inline]
    pub fn to_array(self) -> ControllerState {
        [
            self.v_hat,
            self.v_hat_lowpass,
            self.j_t_hat,
            self.k_t_hat,
            self.t_g,
        ]
    }
}

fmu_export::model_state!(Continuous {
    v_hat,
    v_hat_lowpass,
    j_t_hat,
    k_t_hat,
    t_g
});

/// Law 3's torque-loop speed reference ceiling as a fraction of ω_rated
/// (see [`Controller::torque_loop_reference`]).
pub const TORQUE_LOOP_SPEED_FRACTION: f64 = 0.97;

/// The torque floor of laws 2 and 3 holds fully while ω ≥ this fraction of
/// ω_ref ([`Controller::torque_limits`]) ...
pub const FLOOR_RELEASE_START: f64 = 0.65;
/// ... and is released completely at or below this one.
pub const FLOOR_RELEASE_END: f64 = 0.5;

/// Half-width of the blend of ω_ref into its ceiling ω_rated, as a fraction
/// of ω_rated ([`smooth_ceiling`]): the feedforward of dω_ref/dt then goes
/// to zero over about 0.6 m/s of filtered wind instead of stepping.
pub const CEILING_BLEND: f64 = 0.05;

/// Pitch above `beta_min` [rad] over which the speed-tracking laws (2, 3)
/// hand the torque to the constant-power ceiling `P/ω` (1°): with the pitch
/// regulating the speed, a tracking law's `K_D (ω - ω_ref)` would fight it
/// and unload the generator in lulls (set-point separation, as ROSCO's
/// set-point smoothing does).
pub const REGION3_BLEND: f64 = 0.017453292519943295;

/// Generator torque [N.m] at or below which the generator counts as
/// delivering nothing (the zero-power time).
pub const ZERO_TORQUE: f64 = 100.0;

/// The sampled states (updated once per communication step, as a turbine
/// controller sampled at its own rate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscreteState {
    /// Pitch actuator position β [rad] (the output `beta`).
    pub beta: f64,
    /// Pitch command β_cmd [rad] of the PI controller.
    pub beta_cmd: f64,
    /// Integral part of the pitch PI controller [rad].
    pub pitch_integral: f64,
    /// Integral part of law 3's torque PI controller [N.m].
    pub torque_integral: f64,
    /// Excitation monitor: low-pass mean square of dω_ref/dt [rad²/s⁴].
    pub excitation: f64,
    /// The time counters (outputs `time_*`).
    pub times: TimeCounters,
}

/// Time [s] spent in each limit (the outputs `time_*`, in their XML order).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeCounters {
    /// With T_g ≤ [`ZERO_TORQUE`] while ω > ω_cut_in.
    pub zero_power: f64,
    /// With u at or below the torque floor (law 2's braking limit, or 0).
    pub at_torque_floor: f64,
    /// With u at or above the rated-power ceiling P_rated/ω.
    pub at_power_limit: f64,
    /// With u at or above T_g_max (below the power ceiling).
    pub at_torque_max: f64,
    /// At the torque rate limit.
    pub at_torque_rate_limit: f64,
    /// With the inertia feedforward at its bound.
    pub at_feedforward_limit: f64,
    /// With the pitch actuator at its rate limit.
    pub at_pitch_rate_limit: f64,
    /// With the adaptation frozen by the excitation monitor (law 2).
    pub adaptation_frozen: f64,
}

impl TimeCounters {
    pub fn to_array(self) -> [f64; 8] {
        [
            self.zero_power,
            self.at_torque_floor,
            self.at_power_limit,
            self.at_torque_max,
            self.at_torque_rate_limit,
            self.at_feedforward_limit,
            self.at_pitch_rate_limit,
            self.adaptation_frozen,
        ]
    }
}

impl DiscreteState {
    fn is_finite(&self) -> bool {
        [
            self.beta,
            self.beta_cmd,
            self.pitch_integral,
            self.torque_integral,
            self.excitation,
        ]
        .iter()
        .chain(self.times.to_array().iter())
        .all(|x| x.is_finite())
    }
}

fmu_export::model_state!(TimeCounters {
    zero_power,
    at_torque_floor,
    at_power_limit,
    at_torque_max,
    at_torque_rate_limit,
    at_feedforward_limit,
    at_pitch_rate_limit,
    adaptation_frozen
});
fmu_export::model_state!(DiscreteState {
    beta,
    beta_cmd,
    pitch_integral,
    torque_integral,
    excitation,
    times
});

/// Rotor speed floor [rad/s] below which the wind-based torque estimate
/// (`aero_torque_model = 2`) stops dividing by ω.
const OMEGA_FLOOR: f64 = 0.1;

/// Wind speed [m/s] below which the wind-based torque estimate is zero.
const V_FLOOR: f64 = 1e-3;

/// Width of the adaptation freeze ramp inside the torque limits, as a
/// fraction of T_g_max (1.6 kN.m by default).
const FREEZE_TORQUE_MARGIN: f64 = 0.01;

/// Width of the adaptation freeze ramp below the rate limit, as a fraction
/// of T_g_rate_max.
const FREEZE_RATE_MARGIN: f64 = 0.1;

/// Width of the projection ramp at the estimate bounds, as a fraction of the
/// range (max - min).
const PROJECTION_MARGIN: f64 = 1e-3;

/// Absolute tolerances per unit of relative tolerance, per state in its unit
/// (m/s, m/s, kg.m², N.m.s/rad, N.m): at rtol 1e-6 they are
/// [1e-6, 1e-6, 1e-2, 1e-5, 1e-2], i.e. far below any resolved effect.
const ATOL_PER_RTOL: [f64; N_STATES] = [1.0, 1.0, 1e4, 10.0, 1e4];

fn tolerances(rtol: f64) -> Tolerances<N_STATES> {
    Tolerances::new(rtol, ATOL_PER_RTOL.map(|a| a * rtol))
}

/// The controller's outputs at the current time and held inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerOutputs {
    /// `T_g`: applied generator torque [N.m] (the actuator state).
    pub t_g: f64,
    /// `u`: the law's unsaturated torque command [N.m].
    pub u: f64,
    /// `omega_ref`: speed reference [rad/s].
    pub omega_ref: f64,
    /// `domega_ref_dt`: the reference acceleration fed forward [rad/s²].
    pub domega_ref_dt: f64,
    /// `omega_error`: ω - ω_ref [rad/s].
    pub omega_error: f64,
    /// `v_hat`: first-order wind estimate [m/s].
    pub v_hat: f64,
    /// `dv_hat_dt`: its filtered derivative [m/s²].
    pub dv_hat_dt: f64,
    /// `J_T_hat`: inertia estimate [kg.m²].
    pub j_t_hat: f64,
    /// `K_T_hat`: damping estimate [N.m.s/rad].
    pub k_t_hat: f64,
    /// `aero_torque_estimate`: the `M ω²` the law uses [N.m].
    pub aero_torque_estimate: f64,
    /// `H`: the Hamiltonian of Eq. (2) [J], with the nominal J_T, K_T as the
    /// true values.
    pub hamiltonian: f64,
    /// `dH_dt`: dH/dt [W] along the controller's model of the plant
    /// (`J_T dω/dt = M ω² - K_T ω - T_g`, nominal J_T, K_T, the applied T_g);
    /// it equals `passivity_rate` when the model is exact, T_g = u, the
    /// adaptation runs and the reference derivative is consistent.
    pub hamiltonian_rate: f64,
    /// `passivity_rate`: `-K_D (ω - ω_ref)²` [W], Eq. (4).
    pub passivity_rate: f64,
    /// `saturated`: u is outside [T_g floor, ceiling] or the rate limit is active;
    /// the adaptation is frozen meanwhile (it is ramped down over the last
    /// 1 % of the torque range and 10 % of the rate limit before that).
    pub saturated: bool,
    /// `beta`: pitch actuator position [rad].
    pub beta: f64,
    /// `beta_cmd`: pitch command of the PI controller [rad].
    pub beta_cmd: f64,
    /// `K_p_pitch` [s], `K_i_pitch` [1]: the scheduled pitch gains at `beta`.
    pub k_p_pitch: f64,
    pub k_i_pitch: f64,
    /// `excitation_rms`: the monitor's RMS of dω_ref/dt [rad/s²].
    pub excitation_rms: f64,
    /// `adaptation_gate`: the excitation gate in [0, 1].
    pub adaptation_gate: f64,
    /// The time counters [s].
    pub times: TimeCounters,
    /// `rocof`: the filtered rate of change of the grid frequency [Hz/s].
    pub rocof: f64,
    /// `P_support`: power the frequency support adds to the law's [W].
    pub p_support: f64,
    /// `support_phase`: the inertial response's phase code.
    pub support_phase: i32,
    /// `P_cap`: the power ceiling in use [W].
    pub p_cap: f64,
    /// `E_support`: energy the frequency support has added [J].
    pub e_support: f64,
    /// `v_est`: the I&I wind-speed estimate [m/s] (held at its start without `wind_estimator`).
    pub v_est: f64,
}

/// Everything the right-hand side and the outputs need, evaluated once.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    omega_ref: f64,
    domega_ref_dt: f64,
    /// The exact time derivative of `omega_ref` (differs from
    /// `domega_ref_dt` only without the consistent reference).
    domega_ref_dt_exact: f64,
    dv_hat_dt_filtered: f64,
    aero_torque_estimate: f64,
    u: f64,
    /// The law's own command, before the region-3 hand-over (the start torque).
    u_law: f64,
    /// `u` within the torque limits (before the frequency support).
    u_sat: f64,
    saturated: bool,
    rate_limited: bool,
    feedforward_limited: bool,
    t_lower: f64,
    t_upper: f64,
    derivative: Continuous,
}

/// What the controller takes besides its [`Params`]: the relative
/// tolerance of its integration (the master's, or `tolerance`) and the C_P(λ)
/// of `aero_torque_model = 2`.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    pub rtol: f64,
    pub power_coefficient: PowerCoefficientFn,
}

impl Setup {
    /// The parameter `tolerance` and [`default_power_coefficient`].
    pub fn of(p: &Params) -> Self {
        Self {
            rtol: p.tolerance,
            power_coefficient: default_power_coefficient,
        }
    }
}

/// The power-flow controller: parameters, what is derived from them, states,
/// held inputs and the integrator's step-size memory. `Copy`.
#[derive(Clone, Copy, Debug)]
pub struct Controller {
    params: Params,
    /// The decoded mode switches of `params`.
    modes: Modes,
    setup: Setup,
    reciprocals: Reciprocals,
    k_opt: f64,
    state: Continuous,
    /// The sampled (once per communication step) states: pitch loop, law 3's
    /// integral, the excitation monitor and the time counters.
    discrete: DiscreteState,
    /// The pitch gain schedule, computed from the parameters.
    schedule: PitchSchedule,
    omega: f64,
    v_meas: f64,
    /// The held grid inputs: frequency [Hz] and power reference [W].
    f_grid: f64,
    p_ref: f64,
    /// The frequency support's sampled state.
    support: SupportState,
    /// The wind-speed estimator's sampled state.
    estimate: WindEstimate,
    time: f64,
    h_guess: f64,
}

/// The divisions of the right-hand side, done once per parameter set (it
/// runs seven times per step; the crate's docs/benchmarks.md has what that saves). The
/// blocks take them as arguments
/// ([`first_order_rate`], [`ramp`], [`omega_reference_by_ratio`]), and their
/// tests compare them with the plain forms.
#[derive(Clone, Copy, Debug)]
struct Reciprocals {
    /// 1/τ_v, 1/τ_d, 1/τ_g [1/s]
    inv_tau_v: f64,
    inv_tau_d: f64,
    inv_tau_g: f64,
    /// λ_opt/R [1/m]
    lambda_over_radius: f64,
    /// 1 over the widths of the adaptation freeze ramps [1/N.m], [s/N.m]
    inv_torque_margin: f64,
    inv_rate_margin: f64,
}

impl Reciprocals {
    fn of(p: &Params) -> Self {
        Self {
            inv_tau_v: 1.0 / p.tau_v,
            inv_tau_d: 1.0 / p.tau_d,
            inv_tau_g: 1.0 / p.tau_g,
            lambda_over_radius: p.lambda_opt / p.R,
            inv_torque_margin: 1.0 / (FREEZE_TORQUE_MARGIN * p.T_g_max),
            inv_rate_margin: 1.0 / (FREEZE_RATE_MARGIN * p.T_g_rate_max),
        }
    }
}

impl Controller {
    /// [`Controller::with_setup`] with [`Setup::of`] the parameters.
    pub fn new(params: Params, omega_start: f64, v_start: f64) -> Result<Self, String> {
        Self::with_setup(params, Setup::of(&params), omega_start, v_start)
    }

    /// Checks the relations of `params` and starts in equilibrium with the
    /// given inputs: v̂ = v_meas with zero derivative, the estimates at their
    /// start values and T_g at the law's saturated command (no start-up
    /// torque step).
    pub fn with_setup(
        params: Params,
        setup: Setup,
        omega_start: f64,
        v_start: f64,
    ) -> Result<Self, String> {
        let mut controller = Self {
            params,
            modes: check(&params, setup.power_coefficient)?,
            setup,
            reciprocals: Reciprocals::of(&params),
            k_opt: effective_k_opt(&params),
            state: Continuous::default(),
            discrete: DiscreteState::default(),
            schedule: pitch_schedule(&params)?,
            omega: 0.0,
            v_meas: 0.0,
            f_grid: params.f_n,
            p_ref: params.P_rated,
            support: SupportState::new(0.0, params.f_n, params.P_rated, params.P_rated),
            estimate: WindEstimate::new(v_start, omega_start, params.gamma_wse),
            time: 0.0,
            h_guess: 0.0,
        };
        controller.reinitialize(0.0, omega_start, v_start)?;
        Ok(controller)
    }

    /// Restarts at time `t` as [`Controller::new`] does, keeping the
    /// parameters. Leaves the controller unchanged on bad inputs. The pitch
    /// starts at the steady pitch of the wind `v_meas` (fine pitch below
    /// rated), law 3's integral at the torque that holds the rotor, the
    /// excitation monitor at its threshold's (half-open gate) and the time
    /// counters at zero.
    pub fn reinitialize(&mut self, t: f64, omega: f64, v_meas: f64) -> Result<(), String> {
        finite_inputs(t, omega, v_meas)?;
        let p = self.params;
        self.support = SupportState::new(t, self.f_grid, p.P_rated, self.p_ref);
        self.estimate = WindEstimate::new(v_meas, omega, p.gamma_wse);
        let mut state = Continuous {
            v_hat: v_meas,
            v_hat_lowpass: v_meas,
            j_t_hat: p.J_T_hat_start,
            k_t_hat: p.K_T_hat_start,
            t_g: 0.0,
        };
        let beta = saturate(self.schedule.steady_pitch(v_meas), p.beta_min, p.beta_max);
        self.discrete = DiscreteState {
            beta,
            beta_cmd: beta,
            pitch_integral: beta,
            excitation: (1.5 * p.pe_threshold).powi(2),
            ..DiscreteState::default()
        };
        let omega_ref_start = smooth_ceiling(
            omega_reference_by_ratio(self.reciprocals.lambda_over_radius, v_meas),
            p.omega_rated,
            CEILING_BLEND * p.omega_rated,
        )
        .0;
        let (lower, upper) = self.torque_limits(omega, omega_ref_start);
        // Law 3 in equilibrium: its integral carries the optimal-curve torque.
        self.discrete.torque_integral =
            saturate(isc_torque(self.k_opt, p.K_T, omega), lower, upper);
        let eval = self.evaluate(&state, omega, v_meas);
        // The law's own command: the region-3 hand-over, which may ask the full
        // power ceiling at once, acts through the actuator from the first step
        // (so a start whose speed input is not yet the rotor's cannot ask more).
        state.t_g = saturate(eval.u_law, eval.t_lower, eval.t_upper);
        if !state.to_array().iter().all(|s| s.is_finite()) {
            return Err(format!("initial state is not finite: {state:?}"));
        }
        self.state = state;
        self.omega = omega;
        self.v_meas = v_meas;
        self.time = t;
        self.h_guess = 0.0;
        Ok(())
    }

    /// The parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The mode switches in use.
    pub fn modes(&self) -> &Modes {
        &self.modes
    }

    /// Changes the parameters that may change between steps: the law and the
    /// gains K_D, γ1, γ2. They take effect from the next step (and in
    /// [`Controller::outputs`] at once); the states carry over, so a law
    /// switch is bumpless through the actuator state T_g and its rate limit.
    /// None of them enters a relation between parameters, so any set the
    /// export layer accepts is taken.
    pub fn set_tunables(
        &mut self,
        law: ControlLaw,
        k_d: f64,
        gamma_1: f64,
        gamma_2: f64,
    ) -> Result<(), String> {
        let p = &self.params;
        if self.modes.law == law
            && p.K_D.to_bits() == k_d.to_bits()
            && p.gamma_1.to_bits() == gamma_1.to_bits()
            && p.gamma_2.to_bits() == gamma_2.to_bits()
        {
            return Ok(());
        }
        if law == ControlLaw::TsrTrackingPi && self.modes.law != law {
            // Bumpless into law 3: the integral takes the applied torque less
            // the proportional part.
            let eval = self.evaluate(&self.state, self.omega, self.wind_input());
            let omega_ref_vs = self.torque_loop_reference(eval.omega_ref);
            let (k_p, _) = self.torque_pi_gains(omega_ref_vs);
            self.discrete.torque_integral = self.state.t_g - k_p * (self.omega - omega_ref_vs);
        }
        self.modes.law = law;
        self.params.law = law.code();
        self.params.K_D = k_d;
        self.params.gamma_1 = gamma_1;
        self.params.gamma_2 = gamma_2;
        Ok(())
    }

    /// The integrator's step-size memory [s] (part of an FMU state).
    pub fn step_size_guess(&self) -> f64 {
        self.h_guess
    }

    /// The held inputs (ω [rad/s], v_meas [m/s]).
    pub fn inputs(&self) -> (f64, f64) {
        (self.omega, self.v_meas)
    }

    /// This controller (its parameters and what is derived from them) with
    /// saved parts of an FMU state, checked to be finite and within the
    /// bounds of the parameters: a forged or foreign state is refused.
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        &self,
        state: Continuous,
        discrete: DiscreteState,
        time: f64,
        h_guess: f64,
        omega: f64,
        v_meas: f64,
        grid: (f64, f64),
        support: SupportState,
        estimate: WindEstimate,
    ) -> Result<Self, String> {
        let params = &self.params;
        finite_inputs(time, omega, v_meas)?;
        check_saved_grid_inputs(grid.0, grid.1)?;
        if !(state.to_array().iter().all(|s| s.is_finite())
            && discrete.is_finite()
            && estimate.xi.is_finite()
            && estimate.v.is_finite()
            && h_guess.is_finite()
            && h_guess >= 0.0)
        {
            return Err(format!(
                "saved controller state is not finite: {state:?}, h = {h_guess}"
            ));
        }
        let in_bounds = (params.J_T_hat_min..=params.J_T_hat_max).contains(&state.j_t_hat)
            && (params.K_T_hat_min..=params.K_T_hat_max).contains(&state.k_t_hat)
            && (0.0..=params.T_g_max).contains(&state.t_g)
            && (params.beta_min..=params.beta_max).contains(&discrete.beta);
        if !in_bounds {
            return Err(format!(
                "saved controller state {state:?} lies outside the parameter bounds"
            ));
        }
        Ok(Self {
            state,
            discrete,
            omega,
            v_meas,
            f_grid: grid.0,
            p_ref: grid.1,
            support,
            estimate,
            time,
            h_guess,
            ..*self
        })
    }

    /// Sets the held grid inputs: the frequency `f_grid` [Hz] (> 0) and the
    /// power reference `p_ref` [W] (≥ 0), as the XML's ranges hold them. They
    /// act from the next step.
    pub fn set_grid_inputs(&mut self, f_grid: f64, p_ref: f64) {
        self.f_grid = f_grid;
        self.p_ref = p_ref;
    }

    /// The held grid inputs (f_grid [Hz], P_ref [W]).
    pub fn grid_inputs(&self) -> (f64, f64) {
        (self.f_grid, self.p_ref)
    }

    /// The frequency support's state.
    pub fn support_state(&self) -> &SupportState {
        &self.support
    }

    /// The wind-speed estimator's state.
    pub fn wind_estimate(&self) -> &WindEstimate {
        &self.estimate
    }

    /// The wind the controller's estimator and laws use [m/s]: the I&I
    /// estimate with `wind_estimator`, else the measured `v_meas`.
    #[inline]
    fn wind_input(&self) -> f64 {
        if self.modes.wind_estimator {
            self.estimate.v
        } else {
            self.v_meas
        }
    }

    fn rotor_model(&self) -> RotorModel {
        let p = &self.params;
        RotorModel {
            rho: p.rho,
            radius: p.R,
            j_t: p.J_T,
            k_t: p.K_T,
            cp: aero::cp,
        }
    }

    /// The sampled states.
    pub fn discrete_state(&self) -> &DiscreteState {
        &self.discrete
    }

    /// The pitch gain schedule in use.
    pub fn schedule(&self) -> &PitchSchedule {
        &self.schedule
    }

    /// The optimal-mode gain in use [N.m.s²/rad²].
    pub fn k_opt(&self) -> f64 {
        self.k_opt
    }

    /// The current states.
    pub fn state(&self) -> &Continuous {
        &self.state
    }

    /// The controller's time [s] (end of the last step).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the held inputs without advancing time (outputs such as H and
    /// ω_ref depend directly on them; T_g does not). A step with inputs
    /// that are not finite fails and leaves the controller as it was.
    pub fn set_inputs(&mut self, omega: f64, v_meas: f64) {
        self.omega = omega;
        self.v_meas = v_meas;
    }

    /// Advances from `t` to `t + h` with `omega` [rad/s] and `v_meas` [m/s]
    /// held. On error the controller is left exactly as it was. Allocates
    /// only to build an error message.
    pub fn step(&mut self, t: f64, h: f64, omega: f64, v_meas: f64) -> Result<(), String> {
        self.step_with_stats(t, h, omega, v_meas).map(|_| ())
    }

    /// [`Controller::step`], returning the internal integrator's work
    /// counters (accepted and rejected internal steps, rhs evaluations).
    pub fn step_with_stats(
        &mut self,
        t: f64,
        h: f64,
        omega: f64,
        v_meas: f64,
    ) -> Result<OdeStats, String> {
        // The pure API's guard (the FMU's inputs are the layer's, held
        // finite): `saturate` takes NaN to a bound, so a NaN input would
        // otherwise pass as a limit.
        finite_inputs(t, omega, v_meas)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(format!(
                "no step over h = {h} s (a step needs a finite h >= 0)"
            ));
        }
        // The sampled states and the held inputs change first (the
        // integration runs on them); kept to be put back on an error.
        let before = (
            self.omega,
            self.v_meas,
            self.discrete,
            self.support,
            self.estimate,
        );
        self.omega = omega;
        self.v_meas = v_meas;
        self.sample(h);
        let mut y = self.state.to_array();
        let mut h_guess = self.h_guess;
        let tolerances = tolerances(self.setup.rtol);
        let result = integrate(&*self, t, t + h, &mut y, &tolerances, &mut h_guess);
        let finite = y.iter().all(|s| s.is_finite()) && self.discrete.is_finite();
        let stats = match result {
            Ok(stats) if finite => stats,
            failed => {
                (
                    self.omega,
                    self.v_meas,
                    self.discrete,
                    self.support,
                    self.estimate,
                ) = before;
                return Err(match failed {
                    Err(e) => format!("controller integration failed: {e}"),
                    Ok(_) => format!("controller state became non-finite: {y:?}"),
                });
            }
        };
        // Projection: the rates are projected inside the right-hand side;
        // this removes the integrator's small overshoot past a bound.
        let p = &self.params;
        let mut y = Continuous::from_array(y);
        y.j_t_hat = saturate(y.j_t_hat, p.J_T_hat_min, p.J_T_hat_max);
        y.k_t_hat = saturate(y.k_t_hat, p.K_T_hat_min, p.K_T_hat_max);
        y.t_g = saturate(y.t_g, 0.0, p.T_g_max);
        self.state = y;
        self.time = t + h;
        self.h_guess = h_guess;
        Ok(stats)
    }

    /// The sampled part of a step of length `h` [s], with the inputs of the
    /// step's start (as a turbine controller sampled at its own rate, ROSCO's
    /// structure): the time counters for `[t, t + h]` from the conditions at
    /// `t`, the excitation monitor, law 3's integral, and the pitch loop,
    /// its scheduled PI controller on `ω - ω_rated` followed by the exact
    /// rate-limited actuator over the step.
    fn sample(&mut self, h: f64) {
        let p = self.params;
        // Frequency support and the power reference: the ceiling first, then
        // the command from the law's torque under it.
        let grid = SampleInputs {
            t: self.time,
            f: self.f_grid,
            p_ref: self.p_ref,
            omega: self.omega,
            p_delivered: self.state.t_g * self.omega,
        };
        let support_on = self.modes.frequency_support;
        self.support.sample_cap(&p, support_on, &grid);
        if self.modes.wind_estimator {
            let model = self.rotor_model();
            let (t_g, beta) = (self.state.t_g, self.discrete.beta);
            self.estimate
                .sample(p.gamma_wse, &model, self.omega, t_g, beta, h);
        }
        let eval = self.evaluate(&self.state, self.omega, self.wind_input());
        let p_law = eval.u_sat * self.omega;
        self.support.sample_command(&p, support_on, &grid, p_law, h);
        let d = &mut self.discrete;
        let count = |time: &mut f64, on: bool| {
            if on {
                *time += h;
            }
        };
        let t_g = self.state.t_g;
        count(
            &mut d.times.zero_power,
            t_g <= ZERO_TORQUE && self.omega > p.omega_cut_in,
        );
        count(&mut d.times.at_torque_floor, eval.u <= eval.t_lower);
        let power_ceiling = p.P_rated / self.omega.max(OMEGA_FLOOR);
        count(&mut d.times.at_power_limit, eval.u >= power_ceiling);
        count(
            &mut d.times.at_torque_max,
            eval.u >= p.T_g_max && p.T_g_max < power_ceiling,
        );
        count(&mut d.times.at_torque_rate_limit, eval.rate_limited);
        count(&mut d.times.at_feedforward_limit, eval.feedforward_limited);

        // Excitation monitor (law 2): mean square of the regressor dω_ref/dt.
        if self.modes.law == ControlLaw::AdaptiveHsspfc {
            let gate = self.excitation_gate();
            let d = &mut self.discrete;
            count(&mut d.times.adaptation_frozen, gate <= 0.0);
            d.excitation = low_pass(
                d.excitation,
                eval.domega_ref_dt * eval.domega_ref_dt,
                p.pe_time_constant,
                h,
            );
        }

        // Law 3's torque integral, clamped to the torque limits (anti-windup).
        let omega_ref_vs = self.torque_loop_reference(eval.omega_ref);
        let (_, k_i) = self.torque_pi_gains(omega_ref_vs);
        let e = self.omega - omega_ref_vs;
        let mut torque_pi = PiController {
            integral: self.discrete.torque_integral,
        };
        torque_pi.update(e, 0.0, k_i, h, eval.t_lower, eval.t_upper);
        self.discrete.torque_integral = torque_pi.integral;

        // Pitch: gain-scheduled PI on the speed above rated, then the actuator.
        let d = &mut self.discrete;
        let beta = d.beta;
        let (k_p, k_i) = self.schedule.gains(beta);
        let integral_before = d.pitch_integral;
        let mut pitch_pi = PiController {
            integral: integral_before,
        };
        let e = self.omega - p.omega_rated;
        let mut beta_cmd = pitch_pi.update(e, k_p, k_i, h, p.beta_min, p.beta_max);
        let rate_limited = at_rate_limit(beta, beta_cmd, p.tau_beta, p.beta_rate_max);
        if rate_limited && (pitch_pi.integral - integral_before) * (beta_cmd - beta) > 0.0 {
            // Anti-windup against the rate limit (conditional integration):
            // the actuator cannot follow, so the integral does not wind on,
            // or the pitch overshoots far past its steady value once the
            // speed error reverses (a start at fine pitch in a strong wind).
            pitch_pi.integral = integral_before;
            beta_cmd = saturate(k_p * e + integral_before, p.beta_min, p.beta_max);
        }
        d.pitch_integral = pitch_pi.integral;
        d.beta_cmd = beta_cmd;
        if rate_limited {
            d.times.at_pitch_rate_limit += h;
        }
        d.beta = saturate(
            rate_limited_lag(beta, beta_cmd, p.tau_beta, p.beta_rate_max, h),
            p.beta_min,
            p.beta_max,
        );
    }

    /// The outputs at the current state and held inputs.
    pub fn outputs(&self) -> ControllerOutputs {
        let p = &self.params;
        let y = &self.state;
        let eval = self.evaluate(y, self.omega, self.wind_input());
        let (j_hat, k_hat) = (y.j_t_hat, y.k_t_hat);
        let omega = self.omega;
        let e = omega - eval.omega_ref;
        // dH/dt along J_T dω/dt = M ω² - K_T ω - T_g (the controller's model).
        let model_domega_dt = (eval.aero_torque_estimate - p.K_T * omega - y.t_g) / p.J_T;
        let mut hamiltonian_rate = e * p.J_T * (model_domega_dt - eval.domega_ref_dt_exact);
        if p.gamma_1 > 0.0 {
            hamiltonian_rate += (j_hat - p.J_T) * eval.derivative.j_t_hat / p.gamma_1;
        }
        if p.gamma_2 > 0.0 {
            hamiltonian_rate += (k_hat - p.K_T) * eval.derivative.k_t_hat / p.gamma_2;
        }
        ControllerOutputs {
            t_g: y.t_g,
            u: eval.u,
            omega_ref: eval.omega_ref,
            domega_ref_dt: eval.domega_ref_dt,
            omega_error: e,
            v_hat: y.v_hat,
            dv_hat_dt: eval.dv_hat_dt_filtered,
            j_t_hat: j_hat,
            k_t_hat: k_hat,
            aero_torque_estimate: eval.aero_torque_estimate,
            hamiltonian: hamiltonian(
                p.J_T,
                p.K_T,
                j_hat,
                k_hat,
                p.gamma_1,
                p.gamma_2,
                omega,
                eval.omega_ref,
            ),
            hamiltonian_rate,
            passivity_rate: passivity_rate(p.K_D, omega, eval.omega_ref),
            saturated: eval.saturated,
            beta: self.discrete.beta,
            beta_cmd: self.discrete.beta_cmd,
            k_p_pitch: self.schedule.gains(self.discrete.beta).0,
            k_i_pitch: self.schedule.gains(self.discrete.beta).1,
            excitation_rms: self.discrete.excitation.max(0.0).sqrt(),
            adaptation_gate: self.excitation_gate(),
            times: self.discrete.times,
            rocof: self.support.rocof,
            p_support: self.support.p_support,
            support_phase: self.support.phase.code(),
            p_cap: self.support.p_cap,
            e_support: self.support.energy,
            v_est: self.estimate.v,
        }
    }

    /// The controller's `M ω²` [N.m] (see [`AeroTorqueModel`]).
    fn aero_torque_estimate(&self, omega: f64, v_hat: f64) -> f64 {
        let p = &self.params;
        match self.modes.aero_torque_model {
            AeroTorqueModel::OptimalCurve => self.k_opt * omega * omega,
            AeroTorqueModel::WindEstimate => {
                if v_hat <= V_FLOOR {
                    return 0.0;
                }
                let lambda_hat = (omega * p.R / v_hat).max(0.0);
                let cp = (self.setup.power_coefficient)(lambda_hat);
                aero_torque(p.rho, p.R, cp, v_hat, omega, OMEGA_FLOOR)
            }
        }
    }

    /// The torque floor and ceiling [N.m] at rotor speed `omega` and speed
    /// reference `omega_ref`: the ceiling `min(T_g_max, P_rated/ω)` (constant
    /// power above rated, every law); the floor `torque_floor_fraction K_opt
    /// ω²` for the speed-tracking laws 2 and 3 with the braking limits (they
    /// unload the generator to accelerate the rotor towards ω_ref, the Kω²
    /// laws never do), else 0. Law 2's floor is released while the rotor is
    /// far below its reference (linearly from [`FLOOR_RELEASE_START`] ω_ref
    /// down to [`FLOOR_RELEASE_END`] ω_ref): there the rotor is near stall (a
    /// C_P more peaked than the controller assumes collapses at low λ, and a
    /// fixed floor would hold it there as ISC's torque curve does) and needs
    /// all the unloading it can get. Law 3 keeps its floor unreleased (a
    /// choice of this controller, not ROSCO's default).
    pub fn torque_limits(&self, omega: f64, omega_ref: f64) -> (f64, f64) {
        let p = &self.params;
        let upper = p.T_g_max.min(self.support.p_cap / omega.max(OMEGA_FLOOR));
        let lower = if tracking_law(self.modes.law) && p.braking_limits {
            let release = if self.modes.law == ControlLaw::AdaptiveHsspfc {
                saturate(
                    (omega / omega_ref.max(OMEGA_FLOOR) - FLOOR_RELEASE_END)
                        / (FLOOR_RELEASE_START - FLOOR_RELEASE_END),
                    0.0,
                    1.0,
                )
            } else {
                1.0
            };
            (release * p.torque_floor_fraction * self.k_opt * omega * omega).min(upper)
        } else {
            0.0
        };
        (lower, upper)
    }

    /// How far the pitch is into region 3, in [0, 1]: 0 at `beta_min`, 1 at
    /// [`REGION3_BLEND`] above it and beyond.
    pub fn region3_weight(&self) -> f64 {
        let p = &self.params;
        saturate((self.discrete.beta - p.beta_min) / REGION3_BLEND, 0.0, 1.0)
    }

    /// The persistency-of-excitation gate in [0, 1] from the monitor's mean
    /// square of dω_ref/dt: 0 (adaptation frozen) while its RMS is below
    /// `pe_threshold`, 1 above twice it, linear between. 1 for the paper's
    /// adaptation law or a zero threshold.
    pub fn excitation_gate(&self) -> f64 {
        let p = &self.params;
        if self.modes.adaptation == AdaptationLaw::Paper || p.pe_threshold <= 0.0 {
            return 1.0;
        }
        let rms = self.discrete.excitation.max(0.0).sqrt();
        saturate(rms / p.pe_threshold - 1.0, 0.0, 1.0)
    }

    /// Law 3's speed reference [rad/s]: ω_ref with its ceiling at
    /// [`TORQUE_LOOP_SPEED_FRACTION`] of ω_rated, ROSCO's torque-loop
    /// reference (VS_RefSpd) below the pitch loop's (PC_RefSpd). Above rated
    /// the speed then sits above the torque loop's reference, its integral
    /// winds up to the power ceiling and the turbine delivers P_rated while
    /// the pitch holds ω_rated; with both references equal the two loops
    /// would share the error and the torque integral would stop anywhere
    /// below the ceiling.
    fn torque_loop_reference(&self, omega_ref: f64) -> f64 {
        omega_ref.min(TORQUE_LOOP_SPEED_FRACTION * self.params.omega_rated)
    }

    /// Law 3's torque-loop gains `(K_p [N.m.s/rad], K_i [N.m/rad])` at the
    /// speed reference `omega_ref`: the rotor on the optimal curve linearises
    /// to `J_T dδω/dt = -K_opt ω_ref δω - δT_g` (∂T_a/∂ω = -K_opt ω at the
    /// C_P peak), so `K_p = 2 ζ ω_n J_T - K_opt ω_ref`, `K_i = ω_n² J_T` give
    /// the poles `s² + 2 ζ ω_n s + ω_n²` (ROSCO's VS PI tuning).
    pub fn torque_pi_gains(&self, omega_ref: f64) -> (f64, f64) {
        let p = &self.params;
        let k_p = (2.0 * p.vs_zeta * p.vs_omega_n * p.J_T - self.k_opt * omega_ref).max(0.0);
        (k_p, p.vs_omega_n * p.vs_omega_n * p.J_T)
    }

    /// The signal chain at the states `x` with the held inputs: the speed
    /// reference, the law's command, the torque limits, the actuator and the
    /// adaptation, with the state derivatives.
    fn evaluate(&self, x: &Continuous, omega: f64, v_meas: f64) -> Evaluation {
        let r = self.reference(x, v_meas);
        let aero_torque_estimate = self.aero_torque_estimate(omega, x.v_hat);
        let law = self.law_command(self.modes.law, omega, x, &r, aero_torque_estimate);
        let (t_lower, t_upper) = self.torque_limits(omega, r.omega_ref);
        let u = self.region3_handover(law.u, &r, t_upper);
        let actuator = self.actuator(u, x.t_g, omega, t_lower, t_upper);
        let e = omega - r.omega_ref;
        let (dj_hat, dk_hat) = self.adaptation_rates(
            e,
            omega,
            x,
            &r,
            u,
            (t_lower, t_upper),
            actuator.demanded_rate,
        );
        Evaluation {
            omega_ref: r.omega_ref,
            domega_ref_dt: r.domega_ref_dt,
            domega_ref_dt_exact: r.domega_ref_dt_exact,
            dv_hat_dt_filtered: r.dv_hat_dt_filtered,
            aero_torque_estimate,
            u,
            u_law: law.u,
            u_sat: actuator.u_sat,
            saturated: !(t_lower..=t_upper).contains(&u) || actuator.rate_limited,
            rate_limited: actuator.rate_limited,
            feedforward_limited: law.feedforward_limited,
            t_lower,
            t_upper,
            derivative: Continuous {
                v_hat: r.dv_hat_dt,
                v_hat_lowpass: r.dv_hat_dt_filtered,
                j_t_hat: dj_hat,
                k_t_hat: dk_hat,
                t_g: actuator.rate,
            },
        }
    }

    /// The wind filters and the speed reference: v̂'s rate, the derivative
    /// filter s/(τ_d s + 1) on v̂, and ω_ref = λ_opt v_ref / R under a C¹
    /// ceiling at ω_rated. Below the blend ω_ref is linear in v_ref, so its
    /// derivatives are the same map of the wind's; in it they are scaled by
    /// the ceiling's slope, and at the ceiling (region 3 tracks ω_rated)
    /// they are zero.
    fn reference(&self, x: &Continuous, v_meas: f64) -> Reference {
        let (p, r) = (&self.params, &self.reciprocals);
        let dv_hat_dt = first_order_rate(x.v_hat, v_meas, r.inv_tau_v);
        let dv_hat_dt_filtered = first_order_rate(x.v_hat_lowpass, x.v_hat, r.inv_tau_d);
        let (v_ref, dv_ref_dt_exact) = if p.consistent_reference {
            (x.v_hat_lowpass, dv_hat_dt_filtered)
        } else {
            (x.v_hat, dv_hat_dt)
        };
        let omega_ref_free = omega_reference_by_ratio(r.lambda_over_radius, v_ref);
        let (omega_ref, slope) =
            smooth_ceiling(omega_ref_free, p.omega_rated, CEILING_BLEND * p.omega_rated);
        let (domega_ref_dt, domega_ref_dt_exact) = if slope > 0.0 {
            (
                slope * omega_reference_by_ratio(r.lambda_over_radius, dv_hat_dt_filtered),
                slope * omega_reference_by_ratio(r.lambda_over_radius, dv_ref_dt_exact),
            )
        } else {
            (0.0, 0.0)
        };
        Reference {
            omega_ref,
            slope,
            domega_ref_dt,
            domega_ref_dt_exact,
            dv_hat_dt,
            dv_hat_dt_filtered,
        }
    }

    /// The torque command of the law in use, before the limits.
    fn law_command(
        &self,
        law: ControlLaw,
        omega: f64,
        x: &Continuous,
        r: &Reference,
        aero_torque_estimate: f64,
    ) -> LawCommand {
        match law {
            ControlLaw::IndirectSpeedControl => LawCommand::of(self.isc_law(omega)),
            ControlLaw::ReducedGainKOmega2 => LawCommand::of(self.reduced_gain_law(omega)),
            ControlLaw::TsrTrackingPi => LawCommand::of(self.tsr_pi_law(omega, r.omega_ref)),
            ControlLaw::AdaptiveHsspfc => self.hsspfc_law(omega, x, r, aero_torque_estimate),
        }
    }

    /// Law 1, ISC: `K_opt ω² - K_T ω`.
    fn isc_law(&self, omega: f64) -> f64 {
        isc_torque(self.k_opt, self.params.K_T, omega)
    }

    /// Law 4: `K_reduction K_opt ω² - K_T ω`.
    fn reduced_gain_law(&self, omega: f64) -> f64 {
        let p = &self.params;
        isc_torque(p.K_reduction * self.k_opt, p.K_T, omega)
    }

    /// Law 3, ROSCO's TSR-tracking PI on the torque loop's reference: the
    /// proportional part here, the integral sampled ([`Controller::sample`]).
    fn tsr_pi_law(&self, omega: f64, omega_ref: f64) -> f64 {
        let omega_ref_vs = self.torque_loop_reference(omega_ref);
        let (k_p, _) = self.torque_pi_gains(omega_ref_vs);
        k_p * (omega - omega_ref_vs) + self.discrete.torque_integral
    }

    /// Law 2, the adaptive HSSPFC, with the inertia feedforward Ĵ_T dω_ref/dt
    /// bounded unless the paper's literal law is asked for.
    fn hsspfc_law(
        &self,
        omega: f64,
        x: &Continuous,
        r: &Reference,
        aero_torque_estimate: f64,
    ) -> LawCommand {
        let p = &self.params;
        let mut feedforward = x.j_t_hat * r.domega_ref_dt;
        let mut feedforward_limited = false;
        if p.braking_limits {
            feedforward_limited = feedforward.abs() > p.feedforward_max;
            feedforward = saturate(feedforward, -p.feedforward_max, p.feedforward_max);
        }
        let u = hsspfc_torque(
            aero_torque_estimate,
            x.k_t_hat,
            feedforward,
            p.K_D,
            omega,
            r.omega_ref,
        );
        LawCommand {
            u,
            feedforward_limited,
        }
    }

    /// Region 3: with the pitch active, or the speed reference at its
    /// ceiling (the slope of the C¹ ceiling gone to 0), the tracking laws
    /// hand over to the constant-power ceiling (the pitch is held over the
    /// step); and while the reference asks for the power ceiling: its power
    /// on the optimal curve from 90 % to 100 % of P_cap (region 2½, where
    /// accelerating the rotor gives up power that the pitch then sheds). A
    /// command above the ceiling is saturated anyway and stays the law's.
    fn region3_handover(&self, u: f64, r: &Reference, t_upper: f64) -> f64 {
        let omega_ref = r.omega_ref;
        let reference_power = self.k_opt * omega_ref * omega_ref * omega_ref;
        let at_ceiling = saturate(
            (reference_power / self.support.p_cap.max(1.0) - 0.9) / 0.1,
            0.0,
            1.0,
        );
        let handover = self.region3_weight().max(1.0 - r.slope).max(at_ceiling);
        if handover > 0.0 && tracking_law(self.modes.law) && u < t_upper {
            u + handover * (t_upper - u)
        } else {
            u
        }
    }

    /// The torque limits, the frequency support's command in place of the
    /// law's while it acts, and the actuator's rate limit.
    fn actuator(&self, u: f64, t_g: f64, omega: f64, t_lower: f64, t_upper: f64) -> Actuator {
        let p = &self.params;
        let u_sat = saturate(u, t_lower, t_upper);
        let command = self.support.command;
        let u_cmd = if command.is_law() {
            u_sat
        } else {
            let omega = omega.max(OMEGA_FLOOR);
            let overload = p.P_rated * (1.0 + p.dP_support_max) / omega;
            saturate(command.torque(u_sat, omega), 0.0, p.T_g_max.min(overload))
        };
        let demanded_rate = first_order_rate(t_g, u_cmd, self.reciprocals.inv_tau_g);
        Actuator {
            u_sat,
            demanded_rate,
            rate_limited: demanded_rate.abs() > p.T_g_rate_max,
            rate: saturate(demanded_rate, -p.T_g_rate_max, p.T_g_rate_max),
        }
    }

    /// The adaptation rates `(dĴ_T/dt, dK̂_T/dt)` from the tracking error
    /// `e`: law 2's, frozen while the applied torque is not u (limits or rate
    /// limit) and projected onto the bounds. The freeze is a continuous
    /// weight (1 inside, 0 at and beyond a limit, linear over a thin margin)
    /// rather than a switch: a switch that the adaptation itself can toggle
    /// makes a discontinuous right-hand side, on which the error-controlled
    /// integrator chatters to a halt. The robust law multiplies it by the
    /// excitation gate (held over the step), and adapts on the dead-zoned
    /// error with σ-modification leakage toward the nominal values.
    #[allow(clippy::too_many_arguments)]
    fn adaptation_rates(
        &self,
        e: f64,
        omega: f64,
        x: &Continuous,
        r: &Reference,
        u: f64,
        (t_lower, t_upper): (f64, f64),
        demanded_rate: f64,
    ) -> (f64, f64) {
        let (p, inv) = (&self.params, &self.reciprocals);
        let weight = match self.modes.law {
            // The frequency support sets the torque: the law's is not applied.
            ControlLaw::AdaptiveHsspfc if self.support.command.is_law() => {
                let below_upper = ramp(t_upper - u, inv.inv_torque_margin);
                let above_lower = ramp(u - t_lower, inv.inv_torque_margin);
                let below_rate = ramp(p.T_g_rate_max - demanded_rate.abs(), inv.inv_rate_margin);
                below_upper
                    * above_lower
                    * below_rate
                    * self.excitation_gate()
                    * (1.0 - self.region3_weight())
            }
            _ => 0.0,
        };
        if !(weight > 0.0) {
            return (0.0, 0.0);
        }
        let (rate_j, rate_k) = match self.modes.adaptation {
            AdaptationLaw::Paper => (
                inertia_adaptation_rate(p.gamma_1, r.domega_ref_dt, e),
                damping_adaptation_rate(p.gamma_2, omega, e),
            ),
            AdaptationLaw::Robust => {
                let e_dz = dead_zone(e, p.dead_zone);
                (
                    inertia_adaptation_rate(p.gamma_1, r.domega_ref_dt, e_dz)
                        - p.sigma * (x.j_t_hat - p.J_T),
                    damping_adaptation_rate(p.gamma_2, omega, e_dz) - p.sigma * (x.k_t_hat - p.K_T),
                )
            }
        };
        (
            project(rate_j * weight, x.j_t_hat, p.J_T_hat_min, p.J_T_hat_max),
            project(rate_k * weight, x.k_t_hat, p.K_T_hat_min, p.K_T_hat_max),
        )
    }
}

/// The speed reference and the wind filters' rates at one evaluation.
#[derive(Clone, Copy, Debug)]
struct Reference {
    omega_ref: f64,
    /// d ω_ref / d(λ_opt v_ref / R): 1 below the ceiling's blend, 0 at it.
    slope: f64,
    domega_ref_dt: f64,
    domega_ref_dt_exact: f64,
    dv_hat_dt: f64,
    dv_hat_dt_filtered: f64,
}

/// A law's torque command [N.m] and whether law 2's feedforward was bounded.
#[derive(Clone, Copy, Debug)]
struct LawCommand {
    u: f64,
    feedforward_limited: bool,
}

impl LawCommand {
    fn of(u: f64) -> Self {
        Self {
            u,
            feedforward_limited: false,
        }
    }
}

/// The actuator stage: the limited command, the rate it asks and the rate applied.
#[derive(Clone, Copy, Debug)]
struct Actuator {
    u_sat: f64,
    demanded_rate: f64,
    rate_limited: bool,
    rate: f64,
}

impl OdeSystem<N_STATES> for Controller {
    /// The inputs are held over the step and `rhs` ignores `t`.
    fn is_autonomous(&self) -> bool {
        true
    }

    /// The controller's own time scales, for the integrator's choice between
    /// the explicit and the Rosenbrock method (a Jacobian costs more than the
    /// rest of a step): the filters 1/τ_v, 1/τ_d and the actuator 1/τ_g,
    /// doubled for the adaptation's coupling to T_g (a few 1/s at the
    /// defaults). A wrong guess costs time, never accuracy.
    fn spectral_radius_hint(&self, _t: f64, _y: &ControllerState) -> Option<f64> {
        let r = &self.reciprocals;
        Some(2.0 * r.inv_tau_v.max(r.inv_tau_d).max(r.inv_tau_g))
    }

    /// The controller's dynamics with the held inputs stored in `self`.
    fn rhs(&self, _t: f64, y: &ControllerState, dy: &mut ControllerState) {
        let x = Continuous::from_array(*y);
        *dy = self
            .evaluate(&x, self.omega, self.wind_input())
            .derivative
            .to_array();
    }
}

/// Projects an adaptation rate onto `[min, max]`: a rate pushing outwards is
/// scaled down linearly over the last [`PROJECTION_MARGIN`] of the range and
/// is zero at and beyond the bound (continuous, see the freeze above).
fn project(rate: f64, value: f64, min: f64, max: f64) -> f64 {
    let margin = PROJECTION_MARGIN * (max - min);
    if margin <= 0.0 {
        return 0.0;
    }
    if rate > 0.0 {
        rate * saturate((max - value) / margin, 0.0, 1.0)
    } else {
        rate * saturate((value - min) / margin, 0.0, 1.0)
    }
}

/// The speed-tracking laws (2 and 3), which unload the generator to follow
/// ω_ref; the K ω² laws never do.
fn tracking_law(law: ControlLaw) -> bool {
    matches!(law, ControlLaw::AdaptiveHsspfc | ControlLaw::TsrTrackingPi)
}

/// A saved grid input is a frequency above 0 and a power reference at or
/// above 0 (the XML's ranges, which the export layer holds the inputs to;
/// a restored FMU state comes from bytes it cannot check).
fn check_saved_grid_inputs(f_grid: f64, p_ref: f64) -> Result<(), String> {
    if f_grid.is_finite() && f_grid > 0.0 && p_ref.is_finite() && p_ref >= 0.0 {
        return Ok(());
    }
    Err(format!(
        "saved inputs f_grid = {f_grid} Hz, P_ref = {p_ref} W are outside their ranges"
    ))
}

/// A step, a start or a saved state has a finite time and finite inputs
/// (the FMU's inputs are held so by the export layer; the pure API and a
/// restored FMU state from bytes are not).
fn finite_inputs(t: f64, omega: f64, v_meas: f64) -> Result<(), String> {
    if t.is_finite() && omega.is_finite() && v_meas.is_finite() {
        return Ok(());
    }
    Err(format!(
        "time t = {t} s, inputs omega_r = {omega} rad/s, v_meas = {v_meas} m/s: not all finite"
    ))
}

/// The pitch gain schedule of `p` over the built-in CART C_P surface. If no
/// pitch angle holds P_rated at ω_rated (a rating out of the rotor's reach),
/// the schedule is one point at `beta_min` with zero gains: the pitch stays
/// at fine pitch.
fn pitch_schedule(p: &Params) -> Result<PitchSchedule, String> {
    let mut s = ScheduleInputs {
        rho: p.rho,
        radius: p.R,
        j_t: p.J_T,
        p_rated: p.P_rated,
        omega_rated: p.omega_rated,
        beta_min: p.beta_min,
        beta_max: p.beta_max,
        omega_n: p.pitch_omega_n,
        zeta: p.pitch_zeta,
        cp: aero::cp,
    }
    .schedule();
    if s.len == 0 {
        s.beta[0] = p.beta_min;
        s.wind[0] = f64::INFINITY;
        s.len = 1;
    }
    Ok(s)
}
