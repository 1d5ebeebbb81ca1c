//! PowerFlowController: the wind turbine's generator-torque and pitch
//! controller from cut-in to cut-out, as an FMI 2.0 Co-Simulation FMU. Torque
//! laws: paper Sec. III's Indirect Speed Control (law 1, the baseline) and
//! adaptive Hamiltonian surface shaping power flow controller (law 2), ROSCO's
//! TSR-tracking PI (law 3) and K ω² with the reduced gain (law 4); all under a
//! rated-power ceiling with a gain-scheduled PI pitch loop above rated.
//!
//! - [`control_laws`]: the laws as small pure functions with units.
//! - [`control_blocks`]: saturation, dead zone, rate-limited actuator, PI
//!   controller, low pass, interpolation.
//! - [`pitch_schedule`]: the pitch gains from dP/dβ of the C_P surface.
//! - [`controller`]: parameters, states and the held-input step that
//!   integrates the controller over one communication step.
//! - this file: maps the controller onto the FMU's variables (generated from
//!   `modelDescription/PowerFlowController.xml`) for the shared export layer.

#![forbid(unsafe_code)]

pub mod control_blocks;
pub mod control_laws;
pub mod controller;
pub mod frequency_support;
pub mod params;
pub mod pitch_schedule;
pub mod wind_estimator;

use controller::{default_power_coefficient, ControlLaw, Controller, Setup};
use fmu_export::{Environment, Model, Outcome, Report};
use frequency_support::SupportState;

fmu_export::variables!();

/// The FMU model: once prepared, the controller.
#[derive(Clone, Debug, Default)]
pub struct PowerFlowController {
    controller: Option<Controller>,
}

/// The controller's dynamic state in an FMU state: its continuous and sampled
/// states, time, integrator step guess, held inputs, the frequency support's
/// and the wind estimator's states.
#[derive(Clone, Copy, Debug, Default)]
pub struct State {
    x: controller::Continuous,
    discrete: controller::DiscreteState,
    time: f64,
    h_guess: f64,
    omega: f64,
    v_meas: f64,
    f_grid: f64,
    p_ref: f64,
    support: [f64; 15],
    estimate: (f64, f64),
}

fmu_export::model_state!(State {
    x,
    discrete,
    time,
    h_guess,
    omega,
    v_meas,
    f_grid,
    p_ref,
    support,
    estimate
});

impl PowerFlowController {
    /// The controller, once initialized.
    pub fn controller(&self) -> Option<&Controller> {
        self.controller.as_ref()
    }

    /// Applies the tunable parameters (law, K_D, gamma_1, gamma_2) the master
    /// may have changed since the last step. No allocation unless refused.
    fn apply_tunables(v: &Vars, c: &mut Controller) -> Result<(), String> {
        c.set_tunables(ControlLaw::from_code(v.law)?, v.K_D, v.gamma_1, v.gamma_2)
    }

    fn write_outputs(&self, v: &mut Vars) {
        let Some(c) = self.controller.as_ref() else {
            return;
        };
        let o = c.outputs();
        v.T_g = o.t_g;
        v.omega_ref = o.omega_ref;
        v.domega_ref_dt = o.domega_ref_dt;
        v.v_hat = o.v_hat;
        v.dv_hat_dt = o.dv_hat_dt;
        v.J_T_hat = o.j_t_hat;
        v.K_T_hat = o.k_t_hat;
        v.H = o.hamiltonian;
        v.dH_dt = o.hamiltonian_rate;
        v.passivity_rate = o.passivity_rate;
        v.omega_error = o.omega_error;
        v.u = o.u;
        v.T_a_hat = o.aero_torque_estimate;
        v.saturated = o.saturated;
        v.beta = o.beta;
        v.beta_cmd = o.beta_cmd;
        v.K_p_pitch = o.k_p_pitch;
        v.K_i_pitch = o.k_i_pitch;
        v.excitation_rms = o.excitation_rms;
        v.adaptation_gate = o.adaptation_gate;
        v.time_zero_power = o.times.zero_power;
        v.time_at_torque_floor = o.times.at_torque_floor;
        v.time_at_power_limit = o.times.at_power_limit;
        v.time_at_torque_max = o.times.at_torque_max;
        v.time_at_torque_rate_limit = o.times.at_torque_rate_limit;
        v.time_at_feedforward_limit = o.times.at_feedforward_limit;
        v.time_at_pitch_rate_limit = o.times.at_pitch_rate_limit;
        v.time_adaptation_frozen = o.times.adaptation_frozen;
        v.K_opt_used = c.k_opt();
        v.rocof = o.rocof;
        v.P_support = o.p_support;
        v.support_phase = o.support_phase;
        v.P_cap = o.p_cap;
        v.E_support = o.e_support;
        v.v_est = o.v_est;
    }
}

impl Model for PowerFlowController {
    type Vars = Vars;
    type State = State;

    /// The controller of the parameters (a tolerance from
    /// fmi2SetupExperiment overrides `tolerance`), their relations checked,
    /// for the current inputs.
    fn prepare(&mut self, v: &Vars, env: &Environment) -> Outcome {
        let setup = Setup {
            rtol: env.relative_tolerance(v.tolerance)?,
            power_coefficient: default_power_coefficient,
        };
        let mut c = Controller::with_setup(Params::of(v), setup, v.omega_r, v.v_meas)?;
        c.set_grid_inputs(v.f_grid, v.P_ref);
        self.controller = Some(c);
        Ok(())
    }

    /// Starts the controller in equilibrium with the current inputs: v_hat =
    /// v_meas, zero reference derivative, estimates at their start values,
    /// T_g at the law's saturated command.
    fn start(&mut self, v: &mut Vars, env: &Environment, report: &mut dyn Report) -> Outcome {
        let c = self
            .controller
            .as_mut()
            .ok_or("the controller is not prepared")?;
        let f_n = v.f_n;
        if c.modes().frequency_support && (v.f_grid - f_n).abs() > 0.1 * f_n {
            return Err(format!(
                "f_grid = {} Hz is more than 10 % from f_n = {f_n} Hz with frequency_support on: connect f_grid to the grid's frequency (or set its start)",
                v.f_grid
            ));
        }
        c.reinitialize(env.start_time, v.omega_r, v.v_meas)?;
        self.write_outputs(v);
        if report.events_enabled() {
            report.event(&format!(
                "law {}, K_opt = {:.6e} N.m.s2/rad2, initial T_g = {:.1} N.m, omega_ref = {:.5} rad/s",
                v.law, v.K_opt_used, v.T_g, v.omega_ref
            ));
        }
        Ok(())
    }

    /// Applies changed tunables and the current inputs, so that the outputs
    /// with direct feedthrough (H, dH_dt, passivity_rate, omega_error, u,
    /// T_a_hat, saturated) follow them; T_g and the filter outputs are states.
    fn update_outputs(&mut self, v: &mut Vars, report: &mut dyn Report) {
        if let Some(c) = self.controller.as_mut() {
            if let Err(e) = Self::apply_tunables(v, c) {
                report.warning(&format!("{e}; the previous values stay in use"));
            }
            c.set_grid_inputs(v.f_grid, v.P_ref);
            c.set_inputs(v.omega_r, v.v_meas);
        }
        self.write_outputs(v);
    }

    /// Integrates the controller over `[t, t + h]` with the inputs held. On
    /// an error (a refused tunable, an integration failure) the controller's
    /// states are left as they were; the tunables and inputs taken are the
    /// variables', which the next step takes again.
    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        let c = self
            .controller
            .as_mut()
            .ok_or("the controller is not initialized")?;
        Self::apply_tunables(v, c)?;
        c.set_grid_inputs(v.f_grid, v.P_ref);
        c.step(t, h, v.omega_r, v.v_meas)?;
        let was_saturated = v.saturated;
        self.write_outputs(v);
        if was_saturated != v.saturated && report.events_enabled() {
            report.event(&format!(
                "t = {:.6} s: torque saturation {} (u = {:.1} N.m, T_g = {:.1} N.m)",
                t + h,
                if v.saturated { "begins" } else { "ends" },
                v.u,
                v.T_g
            ));
        }
        Ok(())
    }

    fn state(&self) -> State {
        let Some(c) = &self.controller else {
            return State::default();
        };
        let (omega, v_meas) = c.inputs();
        let (f_grid, p_ref) = c.grid_inputs();
        State {
            x: *c.state(),
            discrete: *c.discrete_state(),
            time: c.time(),
            h_guess: c.step_size_guess(),
            omega,
            v_meas,
            f_grid,
            p_ref,
            support: c.support_state().to_array(),
            estimate: (c.wind_estimate().xi, c.wind_estimate().v),
        }
    }

    /// The saved state on the controller prepared from the saved variables
    /// (whose tunables the next step applies, as it would have).
    fn set_state(&mut self, _v: &Vars, s: State) -> Outcome {
        let c = self
            .controller
            .as_ref()
            .ok_or("the controller is not prepared")?;
        let estimate = wind_estimator::WindEstimate {
            xi: s.estimate.0,
            v: s.estimate.1,
        };
        self.controller = Some(c.restore(
            s.x,
            s.discrete,
            s.time,
            s.h_guess,
            s.omega,
            s.v_meas,
            (s.f_grid, s.p_ref),
            SupportState::from_array(s.support)?,
            estimate,
        )?);
        Ok(())
    }
}

fmu_export::export_fmi2!(PowerFlowController);

#[cfg(test)]
mod closed_loop_tests;
#[cfg(test)]
mod envelope_tests;
#[cfg(test)]
mod probe_tests;
#[cfg(test)]
mod regression_tests;
#[cfg(test)]
mod tests;
