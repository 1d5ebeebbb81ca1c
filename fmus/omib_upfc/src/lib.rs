//! OmibUpfc: one machine on an infinite bus with a UPFC and energy storage,
//! paper Section IV and Appendix, as an FMI 2.0 Co-Simulation FMU.
//!
//! The equations are in [`swing`]; this file maps them onto the FMU's
//! variables (generated from `modelDescription/OmibUpfc.xml`).

#![forbid(unsafe_code)]

pub mod swing;

use fmu_export::{Environment, Model, Outcome, Report};
use numerics::{integrate, Tolerances};
use swing::{OmibParams, SwingSystem, N_STATES};

fmu_export::variables!();

/// The swing system's integrator state: [delta, ddelta, int_delta, E_upfc,
/// W_diss, W_int] and the step-size guess.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub y: [f64; N_STATES],
    pub h_internal: f64,
}

fmu_export::model_state!(State { y, h_internal });

#[derive(Clone, Debug, Default)]
pub struct OmibUpfc {
    params: Option<OmibParams>,
    rtol: f64,
    s: State,
}

fn params_from_vars(v: &Vars) -> Result<OmibParams, String> {
    OmibParams::new(swing::OmibInputs {
        p_mref: v.P_mref,
        h_inertia: v.H_inertia,
        f_0: v.f_0,
        e_prime: v.E_prime,
        v_inf: v.V_inf,
        x_l: v.x_L,
        b_damping: v.B_damping,
        k_pe: v.K_Pe,
        k_de: v.K_De,
        k_ie: v.K_Ie,
        feedback: v.feedback,
        feedforward: v.feedforward,
    })
}

fn write_outputs(v: &mut Vars, p: OmibParams, y: &[f64; N_STATES]) {
    let sys = SwingSystem::new(p, v.P_m, y[0]);
    let o = sys.outputs(y);
    [v.delta, v.ddelta, v.int_delta, v.E_upfc, v.W_diss, v.W_int] = *y;
    v.P_e = o.p_bus;
    v.P_gen = o.p_gen;
    v.u_e1 = o.u_e1;
    v.u_e2 = o.u_e2;
    v.P_upfc = o.p_upfc;
    v.H = o.h_static;
    v.H_total = o.h_total;
    v.P_diss = o.p_diss;
    v.P_int = o.p_int;
    v.dynamic_condition = v.W_diss + v.W_int >= -1e-12;
    v.J = p.j;
    v.P_max = p.p_max;
    v.delta_s = p.delta_s;
    v.delta_u = p.delta_u;
}

impl OmibUpfc {
    /// The parameters with the tunable gains the master may have changed since.
    fn params(&mut self, v: &Vars) -> Result<OmibParams, String> {
        let p = self.params.as_mut().ok_or("the model is not initialized")?;
        p.set_gains(v.K_Pe, v.K_De, v.K_Ie)?;
        Ok(*p)
    }
}

impl Model for OmibUpfc {
    type Vars = Vars;
    type State = State;

    fn prepare(&mut self, v: &Vars, env: &Environment) -> Outcome {
        let rtol = env.relative_tolerance(v.tolerance)?;
        self.params = Some(params_from_vars(v)?);
        self.rtol = rtol;
        Ok(())
    }

    fn start(&mut self, v: &mut Vars, _: &Environment, report: &mut dyn Report) -> Outcome {
        let p = self.params(v)?;
        self.s = State {
            y: [v.delta_start, v.ddelta_start, 0.0, 0.0, 0.0, 0.0],
            h_internal: 0.0,
        };
        v.synchronism_lost = false;
        if report.events_enabled() {
            report.event(&format!(
                "P_max = {:.6} pu, delta_s = {:.6} rad, delta_u = {:.6} rad, J = {:.6e}",
                p.p_max, p.delta_s, p.delta_u, p.j
            ));
        }
        write_outputs(v, p, &self.s.y);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Vars, report: &mut dyn Report) {
        match self.params(v) {
            Ok(p) => write_outputs(v, p, &self.s.y),
            Err(e) => report.warning(&e),
        }
    }

    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        let p = self.params(v)?;
        let sys = SwingSystem::new(p, v.P_m, self.s.y[0]);
        let tol = Tolerances::new(self.rtol, sys.p.state_scales().map(|s| s * self.rtol));
        let mut s = self.s;
        integrate(&sys, t, t + h, &mut s.y, &tol, &mut s.h_internal).map_err(|e| e.to_string())?;
        self.s = s;
        let delta = s.y[0];
        if !v.synchronism_lost && !sys.p.in_synchronous_region(delta) {
            v.synchronism_lost = true;
            report.warning(&format!(
                "loss of synchronism at t = {:.6} s: delta = {delta:.4} rad left ({:.4}, {:.4}) rad",
                t + h,
                sys.p.delta_u - 2.0 * std::f64::consts::PI,
                sys.p.delta_u
            ));
        }
        write_outputs(v, p, &s.y);
        Ok(())
    }

    fn state(&self) -> State {
        self.s
    }
    fn set_state(&mut self, _: &Vars, s: State) -> Outcome {
        if !(s.y.iter().all(|x| x.is_finite()) && s.h_internal.is_finite() && s.h_internal >= 0.0) {
            return Err(format!("the saved swing state is not finite: {s:?}"));
        }
        self.s = s;
        Ok(())
    }
}

fmu_export::export_fmi2!(OmibUpfc);

#[cfg(test)]
mod probe_tests;
#[cfg(test)]
mod tests;
