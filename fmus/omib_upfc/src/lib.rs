//! OmibUpfc: one machine on an infinite bus with a UPFC and energy storage,
//! paper Section IV and Appendix, as an FMI 2.0 Co-Simulation FMU.
//!
//! The equations are in [`swing`]; this file maps them onto the FMU's
//! variables (generated from `modelDescription/OmibUpfc.xml`).

#![forbid(unsafe_code)]

pub mod swing;

use fmu_export::{Environment, Model, Report, StateError, StateReader, StateWriter};
use numerics::{integrate, Tolerances};
use swing::{OmibParams, SwingSystem, N_STATES};

mod variables {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use variables::{vr, Vars};

#[derive(Clone, Debug)]
pub struct OmibUpfc {
    v: Vars,
    params: Option<OmibParams>,
    /// [delta, ddelta, int_delta, E_upfc, W_diss, W_int]
    y: [f64; N_STATES],
    h_internal: f64,
    rtol: f64,
}

impl OmibUpfc {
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

    fn system(&self) -> Option<SwingSystem> {
        self.params
            .map(|p| SwingSystem::new(p, self.v.P_m, self.y[0]))
    }

    fn write_outputs(&mut self) {
        let Some(sys) = self.system() else { return };
        let o = sys.outputs(&self.y);
        let v = &mut self.v;
        v.delta = self.y[0];
        v.ddelta = self.y[1];
        v.int_delta = self.y[2];
        v.E_upfc = self.y[3];
        v.W_diss = self.y[4];
        v.W_int = self.y[5];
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
        v.J = sys.p.j;
        v.P_max = sys.p.p_max;
        v.delta_s = sys.p.delta_s;
        v.delta_u = sys.p.delta_u;
    }

    /// Refreshes the tunable gains between steps (the master may change them).
    fn refresh_tunables(&mut self) -> Result<(), String> {
        if let Some(p) = self.params.as_mut() {
            p.set_gains(self.v.K_Pe, self.v.K_De, self.v.K_Ie)?;
        }
        Ok(())
    }
}

impl Model for OmibUpfc {
    type Vars = Vars;

    fn new(v: Vars, _env: &Environment) -> Self {
        Self {
            v,
            params: None,
            y: [0.0; N_STATES],
            h_internal: 0.0,
            rtol: 1e-6,
        }
    }
    fn vars(&self) -> &Vars {
        &self.v
    }
    fn vars_mut(&mut self) -> &mut Vars {
        &mut self.v
    }

    fn initialize(&mut self, env: &Environment, report: &mut dyn Report) -> Result<(), String> {
        let p = Self::params_from_vars(&self.v)?;
        for (name, x) in [
            ("delta_start", self.v.delta_start),
            ("ddelta_start", self.v.ddelta_start),
        ] {
            if !x.is_finite() {
                return Err(format!("parameter {name} = {x} must be finite"));
            }
        }
        let rtol = env.tolerance.unwrap_or(self.v.tolerance);
        if !(rtol > 0.0 && rtol < 0.1) {
            return Err(format!("tolerance {rtol} must lie in (0, 0.1)"));
        }
        if !self.v.P_m.is_finite() {
            return Err(format!("input P_m = {} must be finite", self.v.P_m));
        }
        self.rtol = rtol;
        self.params = Some(p);
        self.y = [self.v.delta_start, self.v.ddelta_start, 0.0, 0.0, 0.0, 0.0];
        self.h_internal = 0.0;
        self.v.synchronism_lost = false;
        if report.events_enabled() {
            report.event(&format!(
                "P_max = {:.6} pu, delta_s = {:.6} rad, delta_u = {:.6} rad, J = {:.6e}",
                p.p_max, p.delta_s, p.delta_u, p.j
            ));
        }
        self.write_outputs();
        Ok(())
    }

    fn update_outputs(&mut self, report: &mut dyn Report) {
        if let Err(e) = self.refresh_tunables() {
            report.warning(&e);
        }
        self.write_outputs();
    }

    fn do_step(&mut self, t: f64, h: f64, report: &mut dyn Report) -> Result<(), String> {
        if !self.v.P_m.is_finite() {
            return Err(format!(
                "input P_m = {} is not finite; the state is left as it was",
                self.v.P_m
            ));
        }
        self.refresh_tunables()?;
        let sys = self.system().ok_or("the model is not initialized")?;
        let tol = Tolerances::new(self.rtol, sys.p.state_scales().map(|s| s * self.rtol));
        let mut y = self.y;
        let mut h_int = self.h_internal;
        integrate(&sys, t, t + h, &mut y, &tol, &mut h_int).map_err(|e| e.to_string())?;
        self.y = y;
        self.h_internal = h_int;
        let delta = self.y[0];
        if !self.v.synchronism_lost && !sys.p.in_synchronous_region(delta) {
            self.v.synchronism_lost = true;
            report.warning(&format!(
                "loss of synchronism at t = {:.6} s: delta = {delta:.4} rad left ({:.4}, {:.4}) rad",
                t + h,
                sys.p.delta_u - 2.0 * std::f64::consts::PI,
                sys.p.delta_u
            ));
        }
        self.write_outputs();
        Ok(())
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64s(&self.y);
        w.f64(&self.h_internal);
        w.f64(&self.rtol);
        // The checked parameters themselves, not the variables they came from: the
        // variables may hold values set after the check (a refused tunable gain, a
        // fixed parameter changed in initialization mode) that the model never used.
        w.bool(&self.params.is_some());
        if let Some(p) = &self.params {
            w.f64s(&[
                p.j, p.b, p.p_max, p.p_mref, p.delta_s, p.delta_u, p.k_pe, p.k_de, p.k_ie,
            ]);
            w.bool(&p.feedback);
            w.bool(&p.feedforward);
        }
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        self.y = r.f64s()?;
        self.h_internal = r.f64()?;
        self.rtol = r.f64()?;
        self.params = if r.bool()? {
            let [j, b, p_max, p_mref, delta_s, delta_u, k_pe, k_de, k_ie] = r.f64s::<9>()?;
            let (feedback, feedforward) = (r.bool()?, r.bool()?);
            let mut p = OmibParams {
                j,
                b,
                p_max,
                p_mref,
                delta_s,
                sin_delta_s: delta_s.sin_cos().0,
                cos_delta_s: delta_s.sin_cos().1,
                delta_u,
                eigenvalue_bound: 0.0,
                k_pe,
                k_de,
                k_ie,
                feedback,
                feedforward,
            };
            p.eigenvalue_bound = p.spectral_radius_bound();
            Some(p)
        } else {
            None
        };
        Ok(())
    }
}

fmu_export::export_fmi2!(OmibUpfc);

#[cfg(test)]
mod probe_tests;
#[cfg(test)]
mod tests;
