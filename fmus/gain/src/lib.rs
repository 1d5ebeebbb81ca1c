//! Gain: y = k u. The whole of an FMU: the variables come from
//! `modelDescription/Gain.xml`, the FMI glue from `fmu_export`.

#![forbid(unsafe_code)]

fmu_export::variables!();

#[derive(Clone, Debug, Default)]
pub struct Gain;

impl fmu_export::Model for Gain {
    type Vars = Vars;
    type State = ();
    fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn fmu_export::Report) {
        v.y = v.k * v.u;
    }
}

fmu_export::export_fmi2!(Gain);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::{Environment, Instance, Logger, Status};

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
