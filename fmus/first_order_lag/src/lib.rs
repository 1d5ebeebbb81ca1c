//! FirstOrderLag: T dy/dt = u - y, with u held over each communication step.

#![forbid(unsafe_code)]

use fmu_export::{Environment, Model, Outcome, Report};

fmu_export::variables!();

/// The output after `h` [s] of the lag with time constant `t` [s] from `y`
/// toward the held input `u`: the exact solution, for any step.
pub fn lag_step(y: f64, u: f64, t: f64, h: f64) -> f64 {
    u + (y - u) * (-h / t).exp()
}

#[derive(Clone, Debug, Default)]
pub struct FirstOrderLag;

impl Model for FirstOrderLag {
    type Vars = Vars;
    /// The output y is the state, and the variables are saved by the export layer.
    type State = ();

    fn start(&mut self, v: &mut Vars, _: &Environment, _: &mut dyn Report) -> Outcome {
        v.y = v.y_start;
        Ok(())
    }
    /// The output has no direct feedthrough: a new input acts over the next step.
    fn update_outputs(&mut self, _: &mut Vars, _: &mut dyn Report) {}
    fn do_step(&mut self, v: &mut Vars, _t: f64, h: f64, _: &mut dyn Report) -> Outcome {
        v.y = lag_step(v.y, v.u, v.T, h);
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
    fn a_non_finite_input_and_a_zero_time_constant_are_refused_when_set() {
        let mut i = Instance::<FirstOrderLag>::new(
            Environment::default(),
            Logger::new(None, "t", variables::LOG_CATEGORIES, false),
        );
        i.enter_initialization_mode();
        assert_eq!(i.set_real(&[vr::u], &[f64::NAN]), Status::Error);
        assert_eq!(
            i.set_real(&[vr::T], &[0.0]),
            Status::Error,
            "T > 0 is strict"
        );
        assert_eq!(i.set_real(&[vr::T], &[1e-9]), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
    }
}
