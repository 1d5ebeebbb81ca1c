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
//! With [`ControllerParams::consistent_reference`] (the default) `v_ref` is
//! the low-pass companion of the derivative filter, i.e. v̂ delayed by τ_d, so
//! that the `dω_ref/dt` fed forward is *exactly* the derivative of the `ω_ref`
//! tracked. Only then does the Hamiltonian argument of Eqs. (2)-(4)
//! (`dH/dt = -K_D e²` with exact parameters) hold while the wind changes; with
//! `v_ref = v̂` (set `consistent_reference = false`, the literal reading of
//! "ω_ref = λ_opt v̂/R") the fed-forward derivative lags the reference by τ_d,
//! which leaves a residual `J_T e (dω_ref/dt|filtered - dω_ref/dt|true)` in dH/dt
//! and biases K̂_T under periodic wind (the tests measure it).

use crate::control_blocks::{
    at_rate_limit, dead_zone, first_order_rate, low_pass, ramp, rate_limited_lag, smooth_ceiling,
    PiController,
};
use crate::control_laws::{
    aero_torque, damping_adaptation_rate, hamiltonian, hsspfc_torque, inertia_adaptation_rate,
    isc_torque, omega_reference_by_ratio, passivity_rate,
};
use crate::frequency_support::{SampleInputs, SupportState};
pub use crate::params::{
    default_power_coefficient, AdaptationLaw, AeroTorqueModel, ControlLaw, ControllerParams,
    PowerCoefficientFn, BETZ_LIMIT,
};
use crate::pitch_schedule::{PitchSchedule, ScheduleInputs};
use numerics::{integrate, OdeStats, OdeSystem, Tolerances};

/// Number of controller states.
pub const N_STATES: usize = 5;

/// The controller's continuous states; see [`idx`] for the layout.
pub type ControllerState = [f64; N_STATES];

/// Indices into [`ControllerState`].
pub mod idx {
    /// First-order wind-speed estimate v̂ [m/s].
    pub const V_HAT: usize = 0;
    /// Low-pass state of the derivative filter, v̂ filtered by 1/(τ_d s + 1) [m/s].
    pub const V_HAT_LOWPASS: usize = 1;
    /// Inertia estimate Ĵ_T [kg.m²].
    pub const J_T_HAT: usize = 2;
    /// Damping estimate K̂_T [N.m.s/rad].
    pub const K_T_HAT: usize = 3;
    /// Applied generator torque T_g [N.m] on the rotor shaft.
    pub const T_G: usize = 4;
}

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

/// Number of sampled states (updated once per communication step, as a
/// turbine controller sampled at its own rate).
pub const N_DISCRETE: usize = 13;

/// The sampled states; see [`didx`].
pub type DiscreteState = [f64; N_DISCRETE];

/// Indices into [`DiscreteState`].
pub mod didx {
    /// Pitch actuator position β [rad] (the output `beta`).
    pub const BETA: usize = 0;
    /// Pitch command β_cmd [rad] of the PI controller.
    pub const BETA_CMD: usize = 1;
    /// Integral part of the pitch PI controller [rad].
    pub const PITCH_INTEGRAL: usize = 2;
    /// Integral part of law 3's torque PI controller [N.m].
    pub const TORQUE_INTEGRAL: usize = 3;
    /// Excitation monitor: low-pass mean square of dω_ref/dt [rad²/s⁴].
    pub const EXCITATION: usize = 4;
    /// Time [s] with T_g ≤ [`super::ZERO_TORQUE`] while ω > ω_cut_in.
    pub const TIME_ZERO_POWER: usize = 5;
    /// Time [s] with u at or below the torque floor (law 2's braking limit, or 0).
    pub const TIME_TORQUE_FLOOR: usize = 6;
    /// Time [s] with u at or above the rated-power ceiling P_rated/ω.
    pub const TIME_POWER_LIMIT: usize = 7;
    /// Time [s] with u at or above T_g_max (below the power ceiling).
    pub const TIME_TORQUE_MAX: usize = 8;
    /// Time [s] at the torque rate limit.
    pub const TIME_TORQUE_RATE_LIMIT: usize = 9;
    /// Time [s] with the inertia feedforward at its bound.
    pub const TIME_FEEDFORWARD_LIMIT: usize = 10;
    /// Time [s] with the pitch actuator at its rate limit.
    pub const TIME_PITCH_RATE_LIMIT: usize = 11;
    /// Time [s] with the adaptation frozen by the excitation monitor (law 2).
    pub const TIME_ADAPTATION_FROZEN: usize = 12;
}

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
    /// The time counters [s], [`didx`] `TIME_*` in order.
    pub times: [f64; 8],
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
    /// `u` within the torque limits (before the frequency support).
    u_sat: f64,
    saturated: bool,
    rate_limited: bool,
    feedforward_limited: bool,
    t_lower: f64,
    t_upper: f64,
    derivative: ControllerState,
}

/// The power-flow controller: parameters, states, held inputs and the
/// integrator's step-size memory. `Copy`, so an FMU state is a plain copy.
#[derive(Clone, Copy, Debug)]
pub struct Controller {
    params: ControllerParams,
    reciprocals: Reciprocals,
    k_opt: f64,
    state: ControllerState,
    /// The sampled (once per communication step) states: pitch loop, law 3's
    /// integral, the excitation monitor and the time counters ([`didx`]).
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
    time: f64,
    h_guess: f64,
}

/// The divisions of the right-hand side, done once per parameter set: it
/// runs seven times per step, and dividing there costs the controller about
/// 25 % per doStep (`cargo bench -p cosim --bench fmus`: 658-675 ns without,
/// 527-538 ns with). The blocks take them as arguments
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
    fn of(p: &ControllerParams) -> Self {
        Self {
            inv_tau_v: 1.0 / p.tau_v,
            inv_tau_d: 1.0 / p.tau_d,
            inv_tau_g: 1.0 / p.tau_g,
            lambda_over_radius: p.lambda_opt / p.radius,
            inv_torque_margin: 1.0 / (FREEZE_TORQUE_MARGIN * p.t_g_max),
            inv_rate_margin: 1.0 / (FREEZE_RATE_MARGIN * p.t_g_rate_max),
        }
    }
}

impl Controller {
    /// Validates `params` and starts in equilibrium with the given inputs:
    /// v̂ = v_meas with zero derivative, the estimates at their start values
    /// and T_g at the law's saturated command (no start-up torque step).
    pub fn new(params: ControllerParams, omega_start: f64, v_start: f64) -> Result<Self, String> {
        params.validate()?;
        let mut controller = Self {
            params,
            reciprocals: Reciprocals::of(&params),
            k_opt: params.effective_k_opt(),
            state: [0.0; N_STATES],
            discrete: [0.0; N_DISCRETE],
            schedule: pitch_schedule(&params)?,
            omega: 0.0,
            v_meas: 0.0,
            f_grid: params.support.f_n,
            p_ref: params.p_rated,
            support: SupportState::new(0.0, params.support.f_n, params.p_rated, params.p_rated),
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
        check_inputs(t, omega, v_meas)?;
        let p = self.params;
        self.support = SupportState::new(t, self.f_grid, p.p_rated, self.p_ref);
        let mut state = [0.0; N_STATES];
        state[idx::V_HAT] = v_meas;
        state[idx::V_HAT_LOWPASS] = v_meas;
        state[idx::J_T_HAT] = p.j_t_hat_start;
        state[idx::K_T_HAT] = p.k_t_hat_start;
        let mut discrete = [0.0; N_DISCRETE];
        let beta = self
            .schedule
            .steady_pitch(v_meas)
            .clamp(p.beta_min, p.beta_max);
        discrete[didx::BETA] = beta;
        discrete[didx::BETA_CMD] = beta;
        discrete[didx::PITCH_INTEGRAL] = beta;
        discrete[didx::EXCITATION] = (1.5 * p.pe_threshold).powi(2);
        self.discrete = discrete;
        let omega_ref_start = smooth_ceiling(
            omega_reference_by_ratio(self.reciprocals.lambda_over_radius, v_meas),
            p.omega_rated,
            CEILING_BLEND * p.omega_rated,
        )
        .0;
        let (lower, upper) = self.torque_limits(omega, omega_ref_start);
        // Law 3 in equilibrium: its integral carries the optimal-curve torque.
        self.discrete[didx::TORQUE_INTEGRAL] =
            isc_torque(self.k_opt, p.k_t, omega).clamp(lower, upper);
        let eval = self.evaluate(&state, omega, v_meas);
        state[idx::T_G] = eval.u.clamp(eval.t_lower, eval.t_upper);
        if !state.iter().all(|s| s.is_finite()) {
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
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// Changes the parameters that may change between steps: the law and the
    /// gains K_D, γ1, γ2. They take effect from the next step (and in
    /// [`Controller::outputs`] at once); the states carry over, so a law
    /// switch is bumpless through the actuator state T_g and its rate limit.
    /// Refused (controller unchanged) if the new set does not validate.
    /// Allocates only to build an error message.
    pub fn set_tunables(
        &mut self,
        law: ControlLaw,
        k_d: f64,
        gamma_1: f64,
        gamma_2: f64,
    ) -> Result<(), String> {
        let p = &self.params;
        if p.law == law
            && p.k_d.to_bits() == k_d.to_bits()
            && p.gamma_1.to_bits() == gamma_1.to_bits()
            && p.gamma_2.to_bits() == gamma_2.to_bits()
        {
            return Ok(());
        }
        let next = ControllerParams {
            law,
            k_d,
            gamma_1,
            gamma_2,
            ..*p
        };
        next.validate()?;
        if law == ControlLaw::TsrTrackingPi && p.law != law {
            // Bumpless into law 3: the integral takes the applied torque less
            // the proportional part.
            let eval = self.evaluate(&self.state, self.omega, self.v_meas);
            let omega_ref_vs = self.torque_loop_reference(eval.omega_ref);
            let (k_p, _) = self.torque_pi_gains(omega_ref_vs);
            self.discrete[didx::TORQUE_INTEGRAL] =
                self.state[idx::T_G] - k_p * (self.omega - omega_ref_vs);
        }
        self.params = next;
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

    /// Rebuilds a controller from saved parts (an FMU state): validates
    /// `params` and checks that the parts are finite and within the bounds.
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        params: ControllerParams,
        state: ControllerState,
        discrete: DiscreteState,
        time: f64,
        h_guess: f64,
        omega: f64,
        v_meas: f64,
        grid: (f64, f64),
        support: SupportState,
    ) -> Result<Self, String> {
        params.validate()?;
        check_inputs(time, omega, v_meas)?;
        check_grid_inputs(grid.0, grid.1)?;
        if !(state.iter().all(|s| s.is_finite())
            && discrete.iter().all(|s| s.is_finite())
            && h_guess.is_finite()
            && h_guess >= 0.0)
        {
            return Err(format!(
                "saved controller state is not finite: {state:?}, h = {h_guess}"
            ));
        }
        let in_bounds = (params.j_t_hat_min..=params.j_t_hat_max).contains(&state[idx::J_T_HAT])
            && (params.k_t_hat_min..=params.k_t_hat_max).contains(&state[idx::K_T_HAT])
            && (0.0..=params.t_g_max).contains(&state[idx::T_G])
            && (params.beta_min..=params.beta_max).contains(&discrete[didx::BETA]);
        if !in_bounds {
            return Err(format!(
                "saved controller state {state:?} lies outside the parameter bounds"
            ));
        }
        Ok(Self {
            params,
            reciprocals: Reciprocals::of(&params),
            k_opt: params.effective_k_opt(),
            state,
            discrete,
            schedule: pitch_schedule(&params)?,
            omega,
            v_meas,
            f_grid: grid.0,
            p_ref: grid.1,
            support,
            time,
            h_guess,
        })
    }

    /// Sets the held grid inputs: the frequency `f_grid` [Hz] (> 0) and the
    /// power reference `p_ref` [W] (≥ 0). They act from the next step.
    pub fn set_grid_inputs(&mut self, f_grid: f64, p_ref: f64) -> Result<(), String> {
        check_grid_inputs(f_grid, p_ref)?;
        self.f_grid = f_grid;
        self.p_ref = p_ref;
        Ok(())
    }

    /// The held grid inputs (f_grid [Hz], P_ref [W]).
    pub fn grid_inputs(&self) -> (f64, f64) {
        (self.f_grid, self.p_ref)
    }

    /// The frequency support's state.
    pub fn support_state(&self) -> &SupportState {
        &self.support
    }

    /// The sampled states ([`didx`]).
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
    pub fn state(&self) -> &ControllerState {
        &self.state
    }

    /// The controller's time [s] (end of the last step).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the held inputs without advancing time (outputs such as H and
    /// ω_ref depend directly on them; T_g does not).
    pub fn set_inputs(&mut self, omega: f64, v_meas: f64) -> Result<(), String> {
        check_inputs(self.time, omega, v_meas)?;
        self.omega = omega;
        self.v_meas = v_meas;
        Ok(())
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
        check_inputs(t, omega, v_meas)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(format!(
                "communication step h = {h} s must be finite and non-negative"
            ));
        }
        let mut next = *self;
        next.omega = omega;
        next.v_meas = v_meas;
        next.sample(h);
        let mut y = self.state;
        let mut h_guess = self.h_guess;
        let stats = integrate(
            &next,
            t,
            t + h,
            &mut y,
            &tolerances(self.params.rtol),
            &mut h_guess,
        )
        .map_err(|e| format!("controller integration failed: {e}"))?;
        // Projection: the rates are projected inside the right-hand side;
        // this removes the integrator's small overshoot past a bound.
        let p = &self.params;
        y[idx::J_T_HAT] = y[idx::J_T_HAT].clamp(p.j_t_hat_min, p.j_t_hat_max);
        y[idx::K_T_HAT] = y[idx::K_T_HAT].clamp(p.k_t_hat_min, p.k_t_hat_max);
        y[idx::T_G] = y[idx::T_G].clamp(0.0, p.t_g_max);
        if !y.iter().chain(next.discrete.iter()).all(|s| s.is_finite()) {
            return Err(format!("controller state became non-finite: {y:?}"));
        }
        next.state = y;
        next.time = t + h;
        next.h_guess = h_guess;
        *self = next;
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
            p_rated: p.p_rated,
            omega: self.omega,
            p_delivered: self.state[idx::T_G] * self.omega,
        };
        self.support.sample_cap(&p.support, &grid);
        let eval = self.evaluate(&self.state, self.omega, self.v_meas);
        self.support
            .sample_command(&p.support, &grid, eval.u_sat * self.omega, h);
        let d = &mut self.discrete;
        let count = |d: &mut DiscreteState, i: usize, on: bool| {
            if on {
                d[i] += h;
            }
        };
        let t_g = self.state[idx::T_G];
        count(
            d,
            didx::TIME_ZERO_POWER,
            t_g <= ZERO_TORQUE && self.omega > p.omega_cut_in,
        );
        count(d, didx::TIME_TORQUE_FLOOR, eval.u <= eval.t_lower);
        let power_ceiling = p.p_rated / self.omega.max(OMEGA_FLOOR);
        count(d, didx::TIME_POWER_LIMIT, eval.u >= power_ceiling);
        count(
            d,
            didx::TIME_TORQUE_MAX,
            eval.u >= p.t_g_max && p.t_g_max < power_ceiling,
        );
        count(d, didx::TIME_TORQUE_RATE_LIMIT, eval.rate_limited);
        count(d, didx::TIME_FEEDFORWARD_LIMIT, eval.feedforward_limited);

        // Excitation monitor (law 2): mean square of the regressor dω_ref/dt.
        if p.law == ControlLaw::AdaptiveHsspfc {
            let gate = self.excitation_gate();
            let d = &mut self.discrete;
            count(d, didx::TIME_ADAPTATION_FROZEN, gate <= 0.0);
            d[didx::EXCITATION] = low_pass(
                d[didx::EXCITATION],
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
            integral: self.discrete[didx::TORQUE_INTEGRAL],
        };
        torque_pi.update(e, 0.0, k_i, h, eval.t_lower, eval.t_upper);
        self.discrete[didx::TORQUE_INTEGRAL] = torque_pi.integral;

        // Pitch: gain-scheduled PI on the speed above rated, then the actuator.
        let d = &mut self.discrete;
        let beta = d[didx::BETA];
        let (k_p, k_i) = self.schedule.gains(beta);
        let integral_before = d[didx::PITCH_INTEGRAL];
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
            beta_cmd = (k_p * e + integral_before).clamp(p.beta_min, p.beta_max);
        }
        d[didx::PITCH_INTEGRAL] = pitch_pi.integral;
        d[didx::BETA_CMD] = beta_cmd;
        if rate_limited {
            d[didx::TIME_PITCH_RATE_LIMIT] += h;
        }
        d[didx::BETA] = rate_limited_lag(beta, beta_cmd, p.tau_beta, p.beta_rate_max, h)
            .clamp(p.beta_min, p.beta_max);
    }

    /// The outputs at the current state and held inputs.
    pub fn outputs(&self) -> ControllerOutputs {
        let p = &self.params;
        let y = &self.state;
        let eval = self.evaluate(y, self.omega, self.v_meas);
        let (j_hat, k_hat) = (y[idx::J_T_HAT], y[idx::K_T_HAT]);
        let omega = self.omega;
        let e = omega - eval.omega_ref;
        // dH/dt along J_T dω/dt = M ω² - K_T ω - T_g (the controller's model).
        let model_domega_dt = (eval.aero_torque_estimate - p.k_t * omega - y[idx::T_G]) / p.j_t;
        let mut hamiltonian_rate = e * p.j_t * (model_domega_dt - eval.domega_ref_dt_exact);
        if p.gamma_1 > 0.0 {
            hamiltonian_rate += (j_hat - p.j_t) * eval.derivative[idx::J_T_HAT] / p.gamma_1;
        }
        if p.gamma_2 > 0.0 {
            hamiltonian_rate += (k_hat - p.k_t) * eval.derivative[idx::K_T_HAT] / p.gamma_2;
        }
        ControllerOutputs {
            t_g: y[idx::T_G],
            u: eval.u,
            omega_ref: eval.omega_ref,
            domega_ref_dt: eval.domega_ref_dt,
            omega_error: e,
            v_hat: y[idx::V_HAT],
            dv_hat_dt: eval.dv_hat_dt_filtered,
            j_t_hat: j_hat,
            k_t_hat: k_hat,
            aero_torque_estimate: eval.aero_torque_estimate,
            hamiltonian: hamiltonian(
                p.j_t,
                p.k_t,
                j_hat,
                k_hat,
                p.gamma_1,
                p.gamma_2,
                omega,
                eval.omega_ref,
            ),
            hamiltonian_rate,
            passivity_rate: passivity_rate(p.k_d, omega, eval.omega_ref),
            saturated: eval.saturated,
            beta: self.discrete[didx::BETA],
            beta_cmd: self.discrete[didx::BETA_CMD],
            k_p_pitch: self.schedule.gains(self.discrete[didx::BETA]).0,
            k_i_pitch: self.schedule.gains(self.discrete[didx::BETA]).1,
            excitation_rms: self.discrete[didx::EXCITATION].max(0.0).sqrt(),
            adaptation_gate: self.excitation_gate(),
            times: std::array::from_fn(|i| self.discrete[didx::TIME_ZERO_POWER + i]),
            rocof: self.support.rocof,
            p_support: self.support.p_support,
            support_phase: self.support.phase.code(),
            p_cap: self.support.p_cap,
            e_support: self.support.energy,
        }
    }

    /// The controller's `M ω²` [N.m] (see [`AeroTorqueModel`]).
    fn aero_torque_estimate(&self, omega: f64, v_hat: f64) -> f64 {
        let p = &self.params;
        match p.aero_torque_model {
            AeroTorqueModel::OptimalCurve => self.k_opt * omega * omega,
            AeroTorqueModel::WindEstimate => {
                if v_hat <= V_FLOOR {
                    return 0.0;
                }
                let lambda_hat = (omega * p.radius / v_hat).max(0.0);
                let cp = (p.power_coefficient)(lambda_hat);
                aero_torque(p.rho, p.radius, cp, v_hat, omega, OMEGA_FLOOR)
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
        let upper = p.t_g_max.min(self.support.p_cap / omega.max(OMEGA_FLOOR));
        let lower = if tracking_law(p.law) && p.braking_limits {
            let release = if p.law == ControlLaw::AdaptiveHsspfc {
                ((omega / omega_ref.max(OMEGA_FLOOR) - FLOOR_RELEASE_END)
                    / (FLOOR_RELEASE_START - FLOOR_RELEASE_END))
                    .clamp(0.0, 1.0)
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
        ((self.discrete[didx::BETA] - p.beta_min) / REGION3_BLEND).clamp(0.0, 1.0)
    }

    /// The persistency-of-excitation gate in [0, 1] from the monitor's mean
    /// square of dω_ref/dt: 0 (adaptation frozen) while its RMS is below
    /// `pe_threshold`, 1 above twice it, linear between. 1 for the paper's
    /// adaptation law or a zero threshold.
    pub fn excitation_gate(&self) -> f64 {
        let p = &self.params;
        if p.adaptation == AdaptationLaw::Paper || p.pe_threshold <= 0.0 {
            return 1.0;
        }
        let rms = self.discrete[didx::EXCITATION].max(0.0).sqrt();
        (rms / p.pe_threshold - 1.0).clamp(0.0, 1.0)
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
        let k_p = (2.0 * p.vs_zeta * p.vs_omega_n * p.j_t - self.k_opt * omega_ref).max(0.0);
        (k_p, p.vs_omega_n * p.vs_omega_n * p.j_t)
    }

    /// Evaluates the laws and the state derivatives at `y` with held inputs.
    fn evaluate(&self, y: &ControllerState, omega: f64, v_meas: f64) -> Evaluation {
        let p = &self.params;
        let v_hat = y[idx::V_HAT];
        let v_lowpass = y[idx::V_HAT_LOWPASS];
        let (j_hat, k_hat, t_g) = (y[idx::J_T_HAT], y[idx::K_T_HAT], y[idx::T_G]);

        // Wind estimator, and the derivative filter s/(τ_d s + 1) on v̂.
        let r = &self.reciprocals;
        let dv_hat_dt = first_order_rate(v_hat, v_meas, r.inv_tau_v);
        let dv_hat_dt_filtered = first_order_rate(v_lowpass, v_hat, r.inv_tau_d);
        let (v_ref, dv_ref_dt_exact) = if p.consistent_reference {
            (v_lowpass, dv_hat_dt_filtered)
        } else {
            (v_hat, dv_hat_dt)
        };
        // ω_ref = λ_opt v_ref / R under a C¹ ceiling at ω_rated. Below the
        // blend ω_ref is linear in v_ref, so its derivatives are the same map
        // of the wind's; in it they are scaled by the ceiling's slope, and at
        // the ceiling (region 3 tracks ω_rated) they are zero.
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
        let e = omega - omega_ref;

        let (t_lower, t_upper) = self.torque_limits(omega, omega_ref);
        let aero_torque_estimate = self.aero_torque_estimate(omega, v_hat);
        let mut feedforward_limited = false;
        let u = match p.law {
            ControlLaw::IndirectSpeedControl => isc_torque(self.k_opt, p.k_t, omega),
            ControlLaw::ReducedGainKOmega2 => isc_torque(p.k_reduction * self.k_opt, p.k_t, omega),
            ControlLaw::TsrTrackingPi => {
                let omega_ref_vs = self.torque_loop_reference(omega_ref);
                let (k_p, _) = self.torque_pi_gains(omega_ref_vs);
                k_p * (omega - omega_ref_vs) + self.discrete[didx::TORQUE_INTEGRAL]
            }
            ControlLaw::AdaptiveHsspfc => {
                // The inertia feedforward Ĵ_T dω_ref/dt, bounded unless the
                // paper's literal law is asked for.
                let mut feedforward = j_hat * domega_ref_dt;
                if p.braking_limits {
                    feedforward_limited = feedforward.abs() > p.feedforward_max;
                    feedforward = feedforward.clamp(-p.feedforward_max, p.feedforward_max);
                }
                hsspfc_torque(
                    aero_torque_estimate,
                    k_hat,
                    feedforward,
                    p.k_d,
                    omega,
                    omega_ref,
                )
            }
        };
        // Region 3: with the pitch active, the tracking laws hand over to the
        // constant-power ceiling (the pitch is held over the step); a command
        // above the ceiling is saturated anyway and stays the law's.
        let region3 = self.region3_weight();
        let u = if region3 > 0.0 && tracking_law(p.law) && u < t_upper {
            u + region3 * (t_upper - u)
        } else {
            u
        };
        // Torque limits, then the actuator with its rate limit.
        let u_sat = u.clamp(t_lower, t_upper);
        let command = self.support.command;
        let u_cmd = if command.is_law() {
            u_sat
        } else {
            let omega = omega.max(OMEGA_FLOOR);
            let overload = p.p_rated * (1.0 + p.support.dp_max) / omega;
            command
                .torque(u_sat, omega)
                .clamp(0.0, p.t_g_max.min(overload))
        };
        let demanded_rate = first_order_rate(t_g, u_cmd, r.inv_tau_g);
        let rate_limited = demanded_rate.abs() > p.t_g_rate_max;
        let saturated = !(t_lower..=t_upper).contains(&u) || rate_limited;

        // Adaptation, frozen while the applied torque is not u (limits or
        // rate limit) and projected onto the bounds. The freeze is a
        // continuous weight (1 inside, 0 at and beyond a limit, linear over a
        // thin margin) rather than a switch: a switch that the adaptation
        // itself can toggle makes a discontinuous right-hand side, on which the
        // error-controlled integrator chatters to a halt. The robust law
        // multiplies it by the excitation gate (held over the step).
        let adaptation_weight = match p.law {
            // The frequency support sets the torque: the law's is not applied.
            ControlLaw::AdaptiveHsspfc if command.is_law() => {
                let below_upper = ramp(t_upper - u, r.inv_torque_margin);
                let above_lower = ramp(u - t_lower, r.inv_torque_margin);
                let below_rate = ramp(p.t_g_rate_max - demanded_rate.abs(), r.inv_rate_margin);
                below_upper * above_lower * below_rate * self.excitation_gate() * (1.0 - region3)
            }
            _ => 0.0,
        };
        let (mut dj_hat, mut dk_hat) = (0.0, 0.0);
        if adaptation_weight > 0.0 {
            let (mut rate_j, mut rate_k) = match p.adaptation {
                AdaptationLaw::Paper => (
                    inertia_adaptation_rate(p.gamma_1, domega_ref_dt, omega, omega_ref),
                    damping_adaptation_rate(p.gamma_2, omega, omega_ref),
                ),
                AdaptationLaw::Robust => {
                    // Dead zone on the error, then σ-modification leakage
                    // toward the nominal values (module docs).
                    let e_dz = dead_zone(e, p.dead_zone);
                    (
                        inertia_adaptation_rate(p.gamma_1, domega_ref_dt, e_dz, 0.0)
                            - p.sigma * (j_hat - p.j_t),
                        damping_adaptation_rate(p.gamma_2, omega, omega - e_dz)
                            - p.sigma * (k_hat - p.k_t),
                    )
                }
            };
            rate_j *= adaptation_weight;
            rate_k *= adaptation_weight;
            dj_hat = project(rate_j, j_hat, p.j_t_hat_min, p.j_t_hat_max);
            dk_hat = project(rate_k, k_hat, p.k_t_hat_min, p.k_t_hat_max);
        }

        let mut derivative = [0.0; N_STATES];
        derivative[idx::V_HAT] = dv_hat_dt;
        derivative[idx::V_HAT_LOWPASS] = dv_hat_dt_filtered;
        derivative[idx::J_T_HAT] = dj_hat;
        derivative[idx::K_T_HAT] = dk_hat;
        derivative[idx::T_G] = demanded_rate.clamp(-p.t_g_rate_max, p.t_g_rate_max);
        Evaluation {
            omega_ref,
            domega_ref_dt,
            domega_ref_dt_exact,
            dv_hat_dt_filtered,
            aero_torque_estimate,
            u,
            u_sat,
            saturated,
            rate_limited,
            feedforward_limited,
            t_lower,
            t_upper,
            derivative,
        }
    }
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
        *dy = self.evaluate(y, self.omega, self.v_meas).derivative;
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
        rate * ((max - value) / margin).clamp(0.0, 1.0)
    } else {
        rate * ((value - min) / margin).clamp(0.0, 1.0)
    }
}

/// The speed-tracking laws (2 and 3), which unload the generator to follow
/// ω_ref; the K ω² laws never do.
fn tracking_law(law: ControlLaw) -> bool {
    matches!(law, ControlLaw::AdaptiveHsspfc | ControlLaw::TsrTrackingPi)
}

fn check_grid_inputs(f_grid: f64, p_ref: f64) -> Result<(), String> {
    if !(f_grid.is_finite() && f_grid > 0.0) {
        return Err(format!(
            "input f_grid = {f_grid} Hz must be a positive, finite frequency"
        ));
    }
    if !(p_ref.is_finite() && p_ref >= 0.0) {
        return Err(format!(
            "input P_ref = {p_ref} W must be finite and non-negative"
        ));
    }
    Ok(())
}

fn check_inputs(t: f64, omega: f64, v_meas: f64) -> Result<(), String> {
    if !t.is_finite() {
        return Err(format!("time t = {t} s must be finite"));
    }
    if !omega.is_finite() {
        return Err(format!("input omega_r = {omega} rad/s must be finite"));
    }
    if !v_meas.is_finite() {
        return Err(format!("input v_meas = {v_meas} m/s must be finite"));
    }
    Ok(())
}

/// The pitch gain schedule of `p` over the built-in CART C_P surface. If no
/// pitch angle holds P_rated at ω_rated (a rating out of the rotor's reach),
/// the schedule is one point at `beta_min` with zero gains: the pitch stays
/// at fine pitch.
fn pitch_schedule(p: &ControllerParams) -> Result<PitchSchedule, String> {
    let mut s = ScheduleInputs {
        rho: p.rho,
        radius: p.radius,
        j_t: p.j_t,
        p_rated: p.p_rated,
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
