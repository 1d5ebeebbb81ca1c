//! The physics of the storage, in plain safe Rust: no FMI types, so that the
//! adapter in `lib.rs` only maps variables in and out.
//!
//! ```text
//! P_request = P_mref - P_wind                  (mode 0: the paper's feedforward, Eq. (16))
//!           = P_request input                  (mode 1)
//! P_cmd     = clamp(P_request, -P_max, P_max)  (+ = discharge, into the grid)
//! P         = 0 when empty (E = E_lo) and P_cmd > 0, or full (E = E_hi) and P_cmd < 0; else P_cmd
//! dE/dt     = -P / eta   (P > 0, discharging: the grid gets eta of what leaves the store)
//!           = -eta P     (P < 0, charging: the store keeps eta of what the grid gives)
//! E_lo = soc_min E_max,  E_hi = soc_max E_max,  SoC = E / E_max
//! ```
//!
//! With the request held over a step, E is linear in time until it reaches
//! E_lo or E_hi, then constant (the power drops to 0): [`Storage::step`]
//! integrates this exactly, including a limit reached inside the step.

/// The storage's parameters: the FMU's, under their XML names (E_max [J],
/// P_max [W] both ways, soc_start, soc_min and soc_max [1], the one-way
/// efficiency eta [1]), within the XML's ranges.
pub use crate::Params;

impl Params {
    /// A clear reason for every parameter set the equations cannot run with.
    /// A clear reason for every relation between the parameters the equations
    /// cannot run with (each value's own range is the XML's).
    pub fn check(&self) -> Result<(), String> {
        if !(self.soc_min < self.soc_max) {
            return Err(format!(
                "parameters soc_min = {} and soc_max = {} must satisfy soc_min < soc_max",
                self.soc_min, self.soc_max
            ));
        }
        if !(self.soc_min <= self.soc_start && self.soc_start <= self.soc_max) {
            return Err(format!(
                "parameter soc_start = {} must lie within [soc_min, soc_max] = [{}, {}]",
                self.soc_start, self.soc_min, self.soc_max
            ));
        }
        Ok(())
    }

    /// The lowest energy the storage is emptied to [J].
    pub fn e_lo(&self) -> f64 {
        self.soc_min * self.E_max
    }
    /// The highest energy the storage is filled to [J].
    pub fn e_hi(&self) -> f64 {
        self.soc_max * self.E_max
    }
}

/// The power the storage is asked for [W, + to the grid]: mode 0 the paper's
/// feedforward (16), P_mref - P_wind, so that wind and storage together give
/// P_mref; mode 1 the request itself.
pub fn request(mode: i32, p_wind: f64, p_mref: f64, p_request: f64) -> f64 {
    if mode == 1 {
        p_request
    } else {
        p_mref - p_wind
    }
}

/// What limits the storage's power at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// |P_request| > P_max: the power limit binds.
    pub power: bool,
    /// At E_lo (it cannot discharge further).
    pub empty: bool,
    /// At E_hi (it cannot charge further).
    pub full: bool,
}

/// The storage's state: its energy and the energies counted since the start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Storage {
    /// Energy stored [J].
    pub energy: f64,
    /// Net energy delivered to the grid, ∫ P dt [J].
    pub delivered: f64,
    /// Energy delivered to the grid while discharging, ∫ max(P, 0) dt [J].
    pub discharged: f64,
    /// Energy taken from the grid while charging, ∫ max(-P, 0) dt [J].
    pub charged: f64,
    /// Energy lost to the efficiency both ways [J].
    pub loss: f64,
    /// Energy asked for and not given (power limit, empty, full), ∫ |P_request - P| dt [J].
    pub unserved: f64,
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    /// The power over the part of the step before a limit was reached [W].
    pub power: f64,
    /// The mean power over the step, (delivered energy) / h [W].
    pub mean_power: f64,
    /// When the SoC limit was reached, from the start of the step [s], if inside it.
    pub limit_reached_after: Option<f64>,
}

impl Storage {
    /// The storage at its start: E = soc_start E_max, nothing counted.
    pub fn new(p: &Params) -> Self {
        Self {
            energy: p.soc_start * p.E_max,
            delivered: 0.0,
            discharged: 0.0,
            charged: 0.0,
            loss: 0.0,
            unserved: 0.0,
        }
    }

    /// State of charge [1].
    pub fn soc(&self, p: &Params) -> f64 {
        self.energy / p.E_max
    }

    /// The power [W, + to the grid] the storage gives now for the request
    /// `p_request`, and what limits it.
    pub fn power(&self, p: &Params, p_request: f64) -> (f64, Limits) {
        let cmd = p_request.clamp(-p.P_max, p.P_max);
        let limits = Limits {
            power: p_request.abs() > p.P_max,
            empty: self.energy <= p.e_lo(),
            full: self.energy >= p.e_hi(),
        };
        let power = if (cmd > 0.0 && limits.empty) || (cmd < 0.0 && limits.full) {
            0.0
        } else {
            cmd
        };
        (power, limits)
    }

    /// Advances the storage over a step of `h` seconds with the request held
    /// at `p_request`: exact, E being linear in time until a SoC limit is
    /// reached and constant after it.
    pub fn step(&mut self, p: &Params, p_request: f64, h: f64) -> StepOutcome {
        let (power, _) = self.power(p, p_request);
        // The rate of change of the stored energy and the time to the limit it heads for.
        let (rate, room) = if power > 0.0 {
            (-power / p.eta, self.energy - p.e_lo())
        } else if power < 0.0 {
            (-power * p.eta, p.e_hi() - self.energy)
        } else {
            (0.0, f64::INFINITY)
        };
        let mut active = h;
        let mut limit_reached_after = None;
        if rate != 0.0 {
            let t_hit = room.max(0.0) / rate.abs();
            if t_hit < h {
                active = t_hit;
                limit_reached_after = Some(t_hit);
            }
        }
        self.energy = match limit_reached_after {
            Some(_) if power > 0.0 => p.e_lo(),
            Some(_) => p.e_hi(),
            None => (self.energy + rate * h).clamp(p.e_lo(), p.e_hi()),
        };
        let delivered = power * active;
        self.delivered += delivered;
        if power > 0.0 {
            self.discharged += delivered;
            self.loss += delivered * (1.0 / p.eta - 1.0);
        } else {
            self.charged -= delivered;
            self.loss -= delivered * (1.0 - p.eta);
        }
        self.unserved += (p_request - power).abs() * active + p_request.abs() * (h - active);
        StepOutcome {
            power,
            mean_power: delivered / h,
            limit_reached_after,
        }
    }

    /// Whether a restored state can be this storage's.
    pub fn check(&self, p: &Params) -> Result<(), String> {
        let counters = [
            self.delivered,
            self.discharged,
            self.charged,
            self.loss,
            self.unserved,
        ];
        if !(self.energy >= p.e_lo() && self.energy <= p.e_hi())
            || counters.iter().any(|c| !c.is_finite())
            || [self.discharged, self.charged, self.loss, self.unserved]
                .iter()
                .any(|&c| c < 0.0)
        {
            return Err(format!(
                "storage state out of range: energy {} J outside [{}, {}] J or a counter not finite or negative ({self:?})",
                self.energy,
                p.e_lo(),
                p.e_hi()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MWH: f64 = 3.6e9;

    fn params() -> Params {
        Params {
            mode: 0,
            E_max: 10.0 * MWH,
            P_max: 5e6,
            soc_start: 0.5,
            soc_min: 0.1,
            soc_max: 0.9,
            eta: 0.9,
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
    }

    #[test]
    fn the_feedforward_asks_for_what_the_wind_lacks() {
        assert_eq!(request(0, 3e6, 5e6, 99.0), 2e6);
        assert_eq!(request(0, 7e6, 5e6, 99.0), -2e6);
        assert_eq!(request(1, 7e6, 5e6, 1.5e6), 1.5e6);
    }

    #[test]
    fn discharging_takes_power_over_eta_from_the_store() {
        let p = params();
        let mut s = Storage::new(&p);
        let e0 = s.energy;
        let out = s.step(&p, 2e6, 100.0);
        assert_eq!(out.power, 2e6);
        assert_eq!(out.limit_reached_after, None);
        assert!(close(s.energy, e0 - 2e6 * 100.0 / 0.9, 1e-14));
        assert!(close(s.delivered, 2e8, 1e-14) && close(s.discharged, 2e8, 1e-14));
        assert!(close(s.loss, 2e8 * (1.0 / 0.9 - 1.0), 1e-12));
        assert_eq!(s.charged, 0.0);
    }

    #[test]
    fn charging_keeps_eta_of_what_the_grid_gives() {
        let p = params();
        let mut s = Storage::new(&p);
        let e0 = s.energy;
        let out = s.step(&p, -3e6, 50.0);
        assert_eq!(out.power, -3e6);
        assert!(close(s.energy, e0 + 0.9 * 3e6 * 50.0, 1e-14));
        assert!(close(s.charged, 1.5e8, 1e-14) && close(s.delivered, -1.5e8, 1e-14));
        assert!(close(s.loss, 0.1 * 1.5e8, 1e-12));
    }

    #[test]
    fn the_energy_balance_holds_over_any_sequence() {
        let p = params();
        let mut s = Storage::new(&p);
        let e0 = s.energy;
        // A request that swings both ways past the power limit and into both SoC limits.
        for k in 0..20_000 {
            let t = k as f64;
            let req = 8e6 * (t / 900.0).sin() + 1e6 * (t / 37.0).cos();
            s.step(&p, req, 1.0);
        }
        // What left the store is what the grid got plus the losses.
        assert!(close(e0 - s.energy, s.delivered + s.loss, 1e-9));
        assert!(close(s.delivered, s.discharged - s.charged, 1e-9));
        assert!(close(
            s.energy,
            e0 - s.discharged / p.eta + p.eta * s.charged,
            1e-9
        ));
    }

    #[test]
    fn the_soc_limit_is_reached_inside_a_step_at_the_analytic_time() {
        let p = params();
        let mut s = Storage::new(&p);
        // From SoC 0.5 to 0.1 at 4 MW: 0.4 * 10 MWh * 0.9 / 4 MW = 3240 s.
        let t_hit = 0.4 * 10.0 * MWH * 0.9 / 4e6;
        let h = 1000.0;
        let mut t = 0.0;
        let mut hit = None;
        while t < 5000.0 {
            let out = s.step(&p, 4e6, h);
            if let Some(dt) = out.limit_reached_after {
                hit = Some(t + dt);
                assert!(close(out.mean_power, 4e6 * dt / h, 1e-12));
            }
            t += h;
        }
        assert!(close(hit.unwrap(), t_hit, 1e-12), "{hit:?} vs {t_hit}");
        assert_eq!(s.energy, p.e_lo());
        assert!(close(s.delivered, 4e6 * t_hit, 1e-12));
        // Then it gives nothing, and the request counts as unserved.
        assert_eq!(
            s.power(&p, 4e6),
            (
                0.0,
                Limits {
                    power: false,
                    empty: true,
                    full: false
                }
            )
        );
        assert!(close(s.unserved, 4e6 * (5000.0 - t_hit), 1e-12));
        // But it can still charge.
        assert_eq!(s.power(&p, -1e6).0, -1e6);
    }

    #[test]
    fn the_full_limit_in_one_step_equals_many_small_ones() {
        let p = params();
        let mut one = Storage::new(&p);
        let mut many = Storage::new(&p);
        one.step(&p, -5e6, 4000.0);
        for _ in 0..4000 {
            many.step(&p, -5e6, 1.0);
        }
        assert_eq!(one.energy, p.e_hi());
        assert_eq!(many.energy, p.e_hi());
        // Charging 0.4 * 10 MWh / 0.9 at 5 MW: 3200 s.
        assert!(close(one.charged, 5e6 * 3200.0, 1e-12));
        assert!(close(many.charged, one.charged, 1e-9));
        assert!(close(many.unserved, one.unserved, 1e-9));
    }

    #[test]
    fn the_power_limit_clamps_both_ways() {
        let p = params();
        let s = Storage::new(&p);
        assert_eq!(
            s.power(&p, 9e6),
            (
                5e6,
                Limits {
                    power: true,
                    empty: false,
                    full: false
                }
            )
        );
        assert_eq!(s.power(&p, -9e6).0, -5e6);
        let mut s2 = s;
        s2.step(&p, 9e6, 10.0);
        assert!(close(s2.unserved, 4e6 * 10.0, 1e-14));
    }

    #[test]
    fn parameters_out_of_relation_get_a_reason() {
        let ok = params();
        assert_eq!(ok.check(), Ok(()));
        let cases: [(Params, &str); 3] = [
            (Params { soc_min: 0.9, ..ok }, "soc_min"),
            (
                Params {
                    soc_max: 0.05,
                    ..ok
                },
                "soc_max",
            ),
            (
                Params {
                    soc_start: 0.05,
                    ..ok
                },
                "soc_start",
            ),
        ];
        for (p, name) in cases {
            let e = p.check().unwrap_err();
            assert!(e.contains(name), "{e}");
        }
    }

    #[test]
    fn a_restored_state_outside_the_limits_is_refused() {
        let p = params();
        let mut s = Storage::new(&p);
        assert!(s.check(&p).is_ok());
        s.energy = 0.95 * p.E_max;
        assert!(s.check(&p).is_err());
        let mut s = Storage::new(&p);
        s.loss = f64::NAN;
        assert!(s.check(&p).is_err());
    }
}
