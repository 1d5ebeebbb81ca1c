//! FirstOrderLag: T dy/dt = u - y, with u held over each communication step.

#![forbid(unsafe_code)]

use fmu_export::{Environment, Model, Report, StateError, StateReader, StateWriter};

mod variables {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use variables::{vr, Vars};

/// The output after `h` [s] of the lag with time constant `t` [s] from `y`
/// toward the held input `u`: the exact solution, for any step.
pub fn lag_step(y: f64, u: f64, t: f64, h: f64) -> f64 {
    u + (y - u) * (-h / t).exp()
}

#[derive(Clone, Debug)]
pub struct FirstOrderLag {
    v: Vars,
}

impl Model for FirstOrderLag {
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
        if !(self.v.T > 0.0 && self.v.T.is_finite()) {
            return Err(format!(
                "parameter T = {} s must be positive and finite",
                self.v.T
            ));
        }
        if !self.v.y_start.is_finite() {
            return Err(format!(
                "parameter y_start = {} must be finite",
                self.v.y_start
            ));
        }
        if !self.v.u.is_finite() {
            return Err(format!("input u = {} must be finite", self.v.u));
        }
        self.v.y = self.v.y_start;
        Ok(())
    }
    /// The output has no direct feedthrough: a new input acts over the next step.
    fn update_outputs(&mut self, _report: &mut dyn Report) {}
    fn do_step(&mut self, _t: f64, h: f64, _report: &mut dyn Report) -> Result<(), String> {
        if !self.v.u.is_finite() {
            return Err(format!("input u = {} is not finite", self.v.u));
        }
        self.v.y = lag_step(self.v.y, self.v.u, self.v.T, h);
        Ok(())
    }
    /// The output y is the state, and the variables are saved by the export layer.
    fn save_state(&self, _w: &mut StateWriter) {}
    fn load_state(&mut self, _r: &mut StateReader) -> Result<(), StateError> {
        Ok(())
    }
}

fmu_export::export_fmi2!(FirstOrderLag);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_step_reaches_one_minus_one_over_e_after_one_time_constant() {
        let (t, h) = (0.5, 0.001);
        let mut y = 0.0;
        for _ in 0..500 {
            y = lag_step(y, 1.0, t, h);
        }
        assert!((y - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{y}");
        // The same point in one step of 0.5 s: exact for any step size.
        assert!((lag_step(0.0, 1.0, t, 0.5) - y).abs() < 1e-12);
    }
}

#[cfg(test)]
mod init_tests {
    use super::*;
    use fmu_export::{Instance, Logger, Status};

    #[test]
    fn a_non_finite_input_is_refused_at_the_end_of_initialization() {
        let mut i = Instance::<FirstOrderLag>::new(
            Environment::default(),
            Logger::new(None, "t", variables::LOG_CATEGORIES, false),
        );
        i.enter_initialization_mode();
        assert_eq!(i.set_real(&[vr::u], &[f64::NAN]), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Error);
    }
}
