//! Gain: y = k u, with no state. The whole of an FMU on the shared layer:
//! the variables come from `modelDescription/Gain.xml`, the FMI glue from
//! `fmu_export`; this file is the physics.

#![forbid(unsafe_code)]

use fmu_export::{Environment, Model, Report, StateError, StateReader, StateWriter};

mod variables {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use variables::{vr, Vars};

#[derive(Clone, Debug)]
pub struct Gain {
    v: Vars,
}

impl Model for Gain {
    type Vars = Vars;

    fn new(v: Vars, _env: &Environment) -> Self {
        Self { v }
    }
    fn vars(&self) -> &Vars {
        &self.v
    }
    fn vars_mut(&mut self) -> &mut Vars {
        &mut self.v
    }
    fn initialize(&mut self, _env: &Environment, _report: &mut dyn Report) -> Result<(), String> {
        if !self.v.k.is_finite() {
            return Err(format!("parameter k = {} must be finite", self.v.k));
        }
        if !self.v.u.is_finite() {
            return Err(format!("input u = {} must be finite", self.v.u));
        }
        self.update_outputs(_report);
        Ok(())
    }
    fn update_outputs(&mut self, _report: &mut dyn Report) {
        self.v.y = self.v.k * self.v.u;
    }
    fn do_step(&mut self, _t: f64, _h: f64, report: &mut dyn Report) -> Result<(), String> {
        if !self.v.u.is_finite() {
            return Err(format!("input u = {} is not finite", self.v.u));
        }
        self.update_outputs(report);
        Ok(())
    }
    fn save_state(&self, _w: &mut StateWriter) {}
    fn load_state(&mut self, _r: &mut StateReader) -> Result<(), StateError> {
        Ok(())
    }
}

fmu_export::export_fmi2!(Gain);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::{Instance, Logger, Status};

    #[test]
    fn output_is_k_times_u_and_follows_the_input_directly() {
        let mut i = Instance::<Gain>::new(
            Environment::default(),
            Logger::new(None, "t", variables::LOG_CATEGORIES, false),
        );
        assert_eq!(i.set_real(&[vr::k], &[3.0]), Status::Ok);
        i.enter_initialization_mode();
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        assert_eq!(i.set_real(&[vr::u], &[2.0]), Status::Ok);
        let mut y = [0.0];
        assert_eq!(i.get_real(&[vr::y], &mut y), Status::Ok);
        assert_eq!(y[0], 6.0, "direct feedthrough before any step");
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        assert_eq!(
            i.set_real(&[vr::k], &[1.0]),
            Status::Error,
            "k is fixed after initialization"
        );
    }
}
