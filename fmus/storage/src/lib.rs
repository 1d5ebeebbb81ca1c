//! Storage: energy storage at the wind plant's bus, dispatching the paper's
//! feedforward P_mref - P_wind (Eq. (16)) or a requested power within its
//! power limit, its state-of-charge limits and its efficiency.
//!
//! The physics is [`storage`] (plain Rust, its own unit tests); this file only
//! maps the variables of `modelDescription/Storage.xml` in and out of it.

#![forbid(unsafe_code)]

pub mod storage;

use fmu_export::{Environment, Model, Outcome, Report};
use storage::Limits;

fmu_export::variables!();

/// The power asked of the storage from the inputs [W]; none while it is off.
fn demand(v: &Vars) -> f64 {
    if v.enabled {
        storage::request(v.mode, v.P_wind, v.P_mref, v.P_request)
    } else {
        0.0
    }
}

/// The outputs of the state `s` for the held inputs; `p_mean` the last step's mean power.
fn write_outputs(v: &mut Vars, p: &Params, s: &storage::Storage, p_mean: f64) -> Limits {
    let demand = demand(v);
    let (power, limits) = s.power(p, demand);
    v.P_demand = demand;
    v.P_storage = power;
    v.P_bus = v.P_wind + power;
    v.P_unserved = demand - power;
    v.P_mean = p_mean;
    v.SoC = s.soc(p);
    v.E_stored = s.energy;
    v.E_delivered = s.delivered;
    v.E_discharged = s.discharged;
    v.E_charged = s.charged;
    v.E_loss = s.loss;
    v.E_unserved = s.unserved;
    v.power_limited = limits.power;
    v.empty = limits.empty;
    v.full = limits.full;
    limits
}

/// The storage's energy and counters (its whole state beyond the variables).
#[derive(Clone, Debug, Default)]
pub struct Storage {
    s: storage::Storage,
}

fmu_export::model_state!(storage::Storage {
    energy,
    delivered,
    discharged,
    charged,
    loss,
    unserved
});

impl Model for Storage {
    type Vars = Vars;
    type State = storage::Storage;

    fn prepare(&mut self, v: &Vars, _env: &Environment) -> Outcome {
        Params::of(v).check()
    }

    fn start(&mut self, v: &mut Vars, _: &Environment, _: &mut dyn Report) -> Outcome {
        let p = Params::of(v);
        self.s = storage::Storage::new(&p);
        let (power, _) = self.s.power(&p, demand(v));
        write_outputs(v, &p, &self.s, power);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn Report) {
        let p_mean = v.P_mean;
        write_outputs(v, &Params::of(v), &self.s, p_mean);
    }

    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        let p = Params::of(v);
        let was_limited = v.power_limited;
        let out = self.s.step(&p, demand(v), h);
        let limits = write_outputs(v, &p, &self.s, out.mean_power);
        if report.events_enabled() {
            if let Some(dt) = out.limit_reached_after {
                let what = if out.power > 0.0 {
                    "empty (soc_min)"
                } else {
                    "full (soc_max)"
                };
                report.event(&format!("t = {:.6} s: the storage is {what}", t + dt));
            }
            if limits.power != was_limited {
                report.event(&format!(
                    "t = {:.6} s: the power limit {} to bind (P_demand = {} W)",
                    t + h,
                    if limits.power { "begins" } else { "ceases" },
                    v.P_demand
                ));
            }
        }
        Ok(())
    }

    fn state(&self) -> storage::Storage {
        self.s
    }

    fn set_state(&mut self, v: &Vars, s: storage::Storage) -> Outcome {
        s.check(&Params::of(v))?;
        self.s = s;
        Ok(())
    }
}

fmu_export::export_fmi2!(Storage);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::{Instance, Logger, Status};

    fn instance() -> Instance<Storage> {
        Instance::<Storage>::new(
            Environment::default(),
            Logger::new(None, "t", variables::LOG_CATEGORIES, false),
        )
    }

    fn get(i: &mut Instance<Storage>, vr: u32) -> f64 {
        let mut y = [0.0];
        assert_eq!(i.get_real(&[vr], &mut y), Status::Ok);
        y[0]
    }

    #[test]
    fn the_start_values_discharge_to_soc_min_at_the_analytic_time() {
        let mut i = instance();
        i.enter_initialization_mode();
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        // 1 MW - 400 kW asked; (0.5 - 0.1) of 1 MWh through eta = 0.95 at 600 kW: 2280 s.
        assert_eq!(get(&mut i, vr::P_storage), 600e3);
        assert_eq!(get(&mut i, vr::P_bus), 1e6);
        let mut t = 0.0;
        while t < 3600.0 - 1e-9 {
            assert_eq!(i.do_step(t, 10.0), Status::Ok);
            t += 10.0;
            if (t - 2280.0).abs() < 1e-9 {
                // The step that ends at the limit delivered the whole step.
                assert!((get(&mut i, vr::P_mean) - 600e3).abs() < 1e-6);
            }
        }
        assert!((get(&mut i, vr::SoC) - 0.1).abs() < 1e-15);
        assert_eq!(get(&mut i, vr::P_storage), 0.0);
        assert_eq!(get(&mut i, vr::P_unserved), 600e3);
        assert!((get(&mut i, vr::E_delivered) - 600e3 * 2280.0).abs() < 1e-3);
        assert!((get(&mut i, vr::E_unserved) - 600e3 * (3600.0 - 2280.0)).abs() < 1e-3);
        let mut b = [false];
        assert_eq!(i.get_boolean(&[vr::empty], &mut b), Status::Ok);
        assert!(b[0]);
    }

    #[test]
    fn mode_1_follows_the_request_input() {
        let mut i = instance();
        assert_eq!(i.set_integer(&[vr::mode], &[1]), Status::Ok);
        i.enter_initialization_mode();
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        assert_eq!(get(&mut i, vr::P_storage), 0.0);
        assert_eq!(i.set_real(&[vr::P_request], &[-2e6]), Status::Ok);
        assert_eq!(get(&mut i, vr::P_storage), -1e6, "the power limit");
        assert_eq!(i.do_step(0.0, 100.0), Status::Ok);
        let e = get(&mut i, vr::E_stored);
        assert!((e - (0.5 * 3.6e9 + 0.95 * 1e6 * 100.0)).abs() < 1e-3);
        // Switched off: nothing flows and nothing is counted.
        assert_eq!(i.set_boolean(&[vr::enabled], &[false]), Status::Ok);
        assert_eq!(get(&mut i, vr::P_storage), 0.0);
        assert_eq!(i.do_step(100.0, 100.0), Status::Ok);
        assert_eq!(get(&mut i, vr::E_stored), e);
        assert_eq!(get(&mut i, vr::E_unserved), 1e6 * 100.0);
    }

    #[test]
    fn bad_parameters_and_inputs_are_refused_with_their_name() {
        let mut i = instance();
        assert_eq!(i.set_real(&[vr::soc_min], &[0.95]), Status::Ok);
        i.enter_initialization_mode();
        assert_eq!(i.exit_initialization_mode(), Status::Error);
        let mut l = instance();
        assert_eq!(
            l.set_real(&[vr::eta], &[1.5]),
            Status::Error,
            "above the XML's max"
        );
        let mut j = instance();
        assert_eq!(
            j.set_real(&[vr::E_max], &[0.0]),
            Status::Error,
            "E_max > 0 is strict"
        );
        assert_eq!(
            j.set_integer(&[vr::mode], &[2]),
            Status::Error,
            "no such item"
        );
        let mut k = instance();
        k.enter_initialization_mode();
        assert_eq!(k.exit_initialization_mode(), Status::Ok);
        assert_eq!(k.set_real(&[vr::P_wind], &[f64::NAN]), Status::Error);
        assert_eq!(k.do_step(0.0, 1.0), Status::Ok, "with the input it had");
    }
}
