//! GridConverter: the grid-side converter of a converter-fed wind plant, as
//! an RMS (phasor) grid model sees it. One turbine's electrical power in; the
//! plant of `N_turbines` out, as active and reactive power on the system base
//! and as active and reactive current on the plant rating.
//!
//! ```text
//! p_avail = max(P_e, 0)/S_n                       (pu of the rating, one turbine = the plant)
//! normal (V_t ≥ V_frt):  I_p = min(p_avail, p_lim)/V,  |I_p| ≤ I_max           (active priority)
//!                        I_q = q_cmd/V,  |I_q| ≤ √(I_max² - I_p²)
//! dip (V_t < V_frt):     I_q = I_q,pre + k_frt (V_pre - V_t),  |I_q| ≤ I_max   (reactive priority)
//!                        I_p = min(p_avail/V, √(I_max² - I_q²))
//! after a dip:           p_lim rises from the dip's power at P_recovery_rate
//! P_plant = V I_p N S_n,  Q_plant = V I_q N S_n,  P_inj = P_plant/S_base, Q_inj = Q_plant/S_base
//! P_chopper = N max(P_e, 0) - P_plant ≥ 0,  E_chopper = ∫ P_chopper dt
//! ```
//!
//! The converter's current control is taken as fast against the
//! communication step (an RMS model's usual assumption); its states are the
//! active-power recovery limit, the pre-dip voltage and reactive current, the
//! frequency measurement and the chopper energy.

#![forbid(unsafe_code)]

use fmu_export::{Environment, Model, Outcome, Report};

fmu_export::variables!();

/// Voltage [pu] below which currents are computed as at this voltage: the
/// power command divided by a vanishing voltage would ask infinite current.
pub const V_FLOOR: f64 = 0.01;

/// The reactive-power command [pu of the rating] of `q_mode` (before the
/// current limit): 0 = `Q_ref` converted from S_base, 1 = constant power
/// factor on the active power `p` [pu], 2 = Q(V) droop.
pub fn reactive_command(v: &Vars, p: f64, plant_rating: f64) -> f64 {
    match v.q_mode {
        1 => {
            let pf = v.power_factor;
            pf.signum() * p * (1.0 - pf * pf).max(0.0).sqrt() / pf.abs()
        }
        2 => (v.V_ref - v.V_t) / v.Q_V_droop,
        _ => v.Q_ref * v.S_base / plant_rating,
    }
}

/// The converter's currents `(I_p, I_q)` [pu of the rating].
///
/// Normal operation gives the active current priority; a dip (`dip` =
/// `Some(extra reactive current)`) the reactive current.
pub fn currents(p_cmd: f64, q_cmd: f64, v: f64, i_max: f64, dip: Option<f64>) -> (f64, f64) {
    let v = v.max(V_FLOOR);
    match dip {
        None => {
            let i_p = (p_cmd / v).min(i_max);
            let i_q_max = (i_max * i_max - i_p * i_p).max(0.0).sqrt();
            (i_p, (q_cmd / v).clamp(-i_q_max, i_q_max))
        }
        Some(i_q) => {
            let i_q = i_q.clamp(-i_max, i_max);
            let i_p_max = (i_max * i_max - i_q * i_q).max(0.0).sqrt();
            ((p_cmd / v).min(i_p_max), i_q)
        }
    }
}

/// The converter's state beyond the variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Active-power limit after a dip [pu of the rating]; infinite when none applies.
    p_limit: f64,
    /// Voltage [pu] and reactive current [pu] at the last step before the dip.
    v_pre: f64,
    i_q_pre: f64,
    /// Whether the last step was in a dip (for the events).
    in_dip: bool,
}

impl Default for State {
    fn default() -> Self {
        Self {
            p_limit: f64::INFINITY,
            v_pre: 1.0,
            i_q_pre: 0.0,
            in_dip: false,
        }
    }
}

fmu_export::model_state!(State {
    p_limit,
    v_pre,
    i_q_pre,
    in_dip
});

#[derive(Clone, Debug, Default)]
pub struct GridConverter {
    s: State,
}

fn plant_rating(v: &Vars) -> f64 {
    f64::from(v.N_turbines) * v.S_n
}

/// The outputs from the held inputs and the state.
fn compute(v: &mut Vars, s: &State) {
    let rating = plant_rating(v);
    let p_avail = v.P_e.max(0.0) / v.S_n;
    let p_cmd = p_avail.min(s.p_limit);
    let dip = v.V_t < v.V_frt;
    let q_cmd = reactive_command(v, p_cmd, rating);
    let extra = dip.then_some(s.i_q_pre + v.k_frt * (s.v_pre - v.V_t));
    let (i_p, i_q) = currents(p_cmd, q_cmd, v.V_t, v.I_max, extra);
    let (p, q) = (v.V_t * i_p, v.V_t * i_q);
    v.I_p = i_p;
    v.I_q = i_q;
    v.P_plant = p * rating;
    v.Q_plant = q * rating;
    v.P_inj = v.P_plant / v.S_base;
    v.Q_inj = v.Q_plant / v.S_base;
    v.P_chopper = (f64::from(v.N_turbines) * v.P_e.max(0.0) - v.P_plant).max(0.0);
    v.P_limit = s.p_limit.min(v.V_t * v.I_max) * v.S_n;
    v.frt_active = dip;
}

impl Model for GridConverter {
    type Vars = Vars;
    type State = State;

    fn prepare(&mut self, v: &Vars, _env: &Environment) -> Outcome {
        if v.q_mode == 1 && v.power_factor.abs() < 0.1 {
            return Err(format!(
                "parameter power_factor = {} is too small for q_mode 1: |power_factor| must be at least 0.1",
                v.power_factor
            ));
        }
        Ok(())
    }

    fn start(&mut self, v: &mut Vars, _: &Environment, _: &mut dyn Report) -> Outcome {
        self.s = State {
            v_pre: v.V_t.max(v.V_frt),
            ..State::default()
        };
        v.f_meas = v.f_grid;
        v.E_chopper = 0.0;
        compute(v, &self.s);
        self.s.i_q_pre = v.I_q;
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn Report) {
        compute(v, &self.s);
    }

    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        compute(v, &self.s);
        v.E_chopper += v.P_chopper * h;
        v.f_meas = v.f_grid + (v.f_meas - v.f_grid) * (-h / v.T_pll).exp();
        let dip = v.frt_active;
        let s = &mut self.s;
        if dip {
            // Recovery starts from the power delivered in the dip.
            s.p_limit = v.V_t * v.I_p;
        } else {
            if s.p_limit.is_finite() {
                s.p_limit += v.P_recovery_rate * h;
                if s.p_limit >= v.V_t * v.I_max {
                    s.p_limit = f64::INFINITY;
                    if report.events_enabled() {
                        report.event(&format!("t = {:.6} s: active power recovered", t + h));
                    }
                }
            }
            s.v_pre = v.V_t;
            s.i_q_pre = v.I_q;
        }
        if dip != s.in_dip && report.events_enabled() {
            report.event(&format!(
                "t = {t:.6} s: voltage dip {} (V_t = {:.4} pu)",
                if dip { "begins" } else { "ends" },
                v.V_t
            ));
        }
        s.in_dip = dip;
        compute(v, &self.s);
        Ok(())
    }

    fn state(&self) -> State {
        self.s
    }
    fn set_state(&mut self, _: &Vars, s: State) -> Outcome {
        if s.p_limit.is_nan() || !s.v_pre.is_finite() || !s.i_q_pre.is_finite() {
            return Err(format!("saved converter state is not finite: {s:?}"));
        }
        self.s = s;
        Ok(())
    }
}

fmu_export::export_fmi2!(GridConverter);

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_export::{Instance, Logger, Status};

    fn instance() -> Instance<GridConverter> {
        Instance::<GridConverter>::new(
            Environment::default(),
            Logger::new(None, "t", variables::LOG_CATEGORIES, false),
        )
    }

    fn get(i: &mut Instance<GridConverter>, vr: u32) -> f64 {
        let mut y = [0.0];
        assert_eq!(i.get_real(&[vr], &mut y), Status::Ok);
        y[0]
    }

    #[test]
    fn the_active_current_has_priority_in_normal_operation() {
        // Full power at 0.95 pu asks 1.053 pu of current: Q gets the rest of 1.1.
        let (i_p, i_q) = currents(1.0, 0.5, 0.95, 1.1, None);
        assert!((i_p - 1.0 / 0.95).abs() < 1e-12);
        assert!((i_p.hypot(i_q) - 1.1).abs() < 1e-12, "{i_p} {i_q}");
    }

    #[test]
    fn a_deep_dip_gives_all_the_current_to_the_reactive_part() {
        let (i_p, i_q) = currents(0.5, 0.0, 0.2, 1.1, Some(2.0 * 0.8));
        assert_eq!((i_p, i_q), (0.0, 1.1));
        // A shallow one: k dV fits, the active current takes what is left.
        let (i_p, i_q) = currents(0.5, 0.0, 0.7, 1.1, Some(2.0 * 0.3));
        assert!((i_q - 0.6).abs() < 1e-12 && (i_p - 0.5 / 0.7).abs() < 1e-12);
    }

    #[test]
    fn a_constant_power_factor_sets_q_over_p() {
        let v = Vars {
            q_mode: 1,
            power_factor: -0.9,
            ..Vars::default()
        };
        let q = reactive_command(&v, 0.8, 1.0);
        assert!((q + 0.8 * (1.0f64 - 0.81).sqrt() / 0.9).abs() < 1e-12);
    }

    #[test]
    fn the_plant_scales_one_turbine_and_the_chopper_takes_what_the_grid_cannot() {
        let mut i = instance();
        assert_eq!(i.set_integer(&[vr::N_turbines], &[100]), Status::Ok);
        i.enter_initialization_mode();
        assert_eq!(i.set_real(&[vr::P_e], &[600e3]), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        // 100 x 600 kW = 60 MW = 0.6 pu on 100 MVA; 0.9 pu of the 66.67 MVA rating.
        assert!((get(&mut i, vr::P_inj) - 0.6).abs() < 1e-12);
        assert!((get(&mut i, vr::P_plant) - 60e6).abs() < 1e-6);
        assert_eq!(get(&mut i, vr::P_chopper), 0.0);
        // A dip to 0.2 pu for 150 ms: I_q = min(k dV, I_max) = 1.1, no active power.
        assert_eq!(i.set_real(&[vr::V_t], &[0.2]), Status::Ok);
        let mut t = 0.0;
        for _ in 0..15 {
            assert_eq!(i.do_step(t, 0.01), Status::Ok);
            t += 0.01;
        }
        assert!((get(&mut i, vr::I_q) - 1.1).abs() < 1e-12);
        assert_eq!(get(&mut i, vr::P_plant), 0.0);
        let e = get(&mut i, vr::E_chopper);
        assert!((e - 60e6 * 0.15).abs() < 1e-3, "the chopper took {e} J");
        // Back at 1 pu: P recovers at 1 pu/s of the rating, 0.9 pu in 0.9 s.
        assert_eq!(i.set_real(&[vr::V_t], &[1.0]), Status::Ok);
        let mut steps = 0;
        let mut last = 0.0;
        while get(&mut i, vr::P_plant) < 60e6 - 1e-3 {
            assert_eq!(i.do_step(t, 0.01), Status::Ok);
            t += 0.01;
            steps += 1;
            let p = get(&mut i, vr::P_plant);
            assert!(p >= last, "the recovery is monotone");
            last = p;
            assert!(steps < 200);
        }
        assert!((89..=91).contains(&steps), "{steps} steps");
    }

    #[test]
    fn bad_inputs_are_refused_with_their_name() {
        let bad = [
            (vr::V_t, f64::NAN),
            (vr::V_t, -0.1),
            (vr::f_grid, -50.0),
            (vr::f_grid, 0.0),
            (vr::P_e, f64::INFINITY),
        ];
        for (input, value) in bad {
            let mut i = instance();
            i.enter_initialization_mode();
            assert_eq!(i.exit_initialization_mode(), Status::Ok);
            assert_eq!(
                i.set_real(&[input], &[value]),
                Status::Error,
                "{input} = {value}"
            );
            assert_eq!(
                i.do_step(0.0, 0.01),
                Status::Ok,
                "the refused value was not taken"
            );
        }
        let mut j = instance();
        assert_eq!(j.set_integer(&[vr::N_turbines], &[0]), Status::Error);
    }
}
