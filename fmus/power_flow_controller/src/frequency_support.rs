//! Grid-frequency support and the power reference: what the plant does for
//! the grid beyond tracking the wind.
//!
//! Sampled once per communication step (as the pitch loop), with the grid
//! frequency `f` [Hz] and the power reference `P_ref` [W] held over the step:
//!
//! ```text
//! f ──► df/dt filter 1/(τ_f s + 1) (exact for a ramp) ──► RoCoF
//! RoCoF ──► ΔP_in = -K_inertia P_rated RoCoF / f_n  (|ΔP_in| ≤ dP_support_max P_rated)
//! f ──► droop with dead band: ΔP_fsm = -P_rated dz(f - f_n, f_deadband) / (droop f_n)
//! f ──► LFSM-O above f_n + f_lfsm_o:  P ≤ P_thr - P_rated (f - f_n - f_lfsm_o) / (droop_lfsm_o f_n)
//! P_cap = min(P_rated, P_ref + ΔP_fsm, LFSM-O limit)          (the torque ceiling P_cap/ω)
//! ```
//!
//! The inertial response is a small state machine ([`Phase`]), in the manner
//! of GE's WindINERTIA (Miller, Clark, Shao, "Frequency responsive wind plant
//! controls", IEEE PES GM 2011): from when the frequency falls until it is
//! back within the droop's dead band the power command is held at the power
//! before the event plus ΔP_in ≥ 0 (the speed-tracking law is set aside, or it
//! would take the extra torque back as the rotor slows), for at most
//! `t_support_max`; then the power ramps down at `recovery_rate` to
//! the speed-tracking law's, never below the pre-event power less
//! `recovery_dip_max`, so that the rotor re-accelerates without a second
//! frequency dip larger than that step.
//!
//! Grid-code sources: Commission Regulation (EU) 2016/631 (RfG), Art. 13(2)
//! (LFSM-O: threshold 50.2–50.5 Hz, droop 2–12 %) and Art. 15(2)(d) (FSM:
//! dead band 0–500 mHz, droop 2–12 %); Art. 21(2) (synthetic inertia of power
//! park modules, left to the TSO).
//!
//! With `frequency_support = 0` (the default) only `P_ref` acts, and with
//! `P_ref = P_rated` the controller is bit for bit the paper's.

use crate::control_blocks::{dead_zone, saturate};
use crate::Params;

/// The inertial response's phase (FMI output `support_phase`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// 0: no inertial support; a rising frequency may still lower the power.
    Idle = 0,
    /// 1: the power is held at the pre-event power plus ΔP_in.
    Inertia = 1,
    /// 2: the power ramps back to the speed-tracking law's.
    Recovery = 2,
}

impl Phase {
    pub fn code(self) -> i32 {
        self as i32
    }
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::Idle),
            1 => Some(Self::Inertia),
            2 => Some(Self::Recovery),
            _ => None,
        }
    }
}

/// Inertial support starts when ΔP_in exceeds, and ends when it falls
/// below, this fraction of P_rated: the filtered RoCoF decays exponentially
/// and would never reach zero.
pub const INERTIA_THRESHOLD: f64 = 0.002;

/// Longest recovery [s]; then the tracking law takes over whatever the rotor
/// speed (the wind may have dropped meanwhile).
pub const RECOVERY_TIME_MAX: f64 = 120.0;

/// How the torque command is formed from the law's `u_sat` [N.m] over a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TorqueCommand {
    /// `u_sat + dp/ω`: the law's torque plus `dp` [W] (0 when idle).
    Add(f64),
    /// `max(u_sat, p/ω)`: the law's torque, not below the power `p` [W]
    /// (inertial support and recovery).
    Floor(f64),
}

impl TorqueCommand {
    /// The torque command [N.m] at rotor speed `omega` (> 0) from the law's
    /// saturated torque `u_sat`, before the actuator's limits.
    #[inline]
    pub fn torque(self, u_sat: f64, omega: f64) -> f64 {
        match self {
            Self::Add(dp) => u_sat + dp / omega,
            Self::Floor(p) => u_sat.max(p / omega),
        }
    }

    /// Whether the command is the law's own torque (the adaptation runs only then).
    #[inline]
    pub fn is_law(self) -> bool {
        matches!(self, Self::Add(dp) if dp == 0.0)
    }
}

/// The sampled state of the support loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportState {
    /// Low-pass state of the df/dt filter [Hz].
    pub f_lowpass: f64,
    /// The frequency at the last sample [Hz] and its time [s].
    pub f_last: f64,
    pub t_last: f64,
    /// Filtered rate of change of frequency [Hz/s].
    pub rocof: f64,
    pub phase: Phase,
    /// Time in the present phase [s].
    pub phase_time: f64,
    /// Power before the inertial support began [W].
    pub p_before: f64,
    /// Power delivered when the inertial support ended [W].
    pub p_release: f64,
    /// The tracking law's power when the frequency crossed the LFSM-O
    /// threshold [W] (delivered less the support's share); NaN below it.
    pub p_threshold: f64,
    /// The power ceiling [W] and the torque command held over the step.
    pub p_cap: f64,
    pub command: TorqueCommand,
    /// Power the support adds to the law's [W] at the sample (output `P_support`).
    pub p_support: f64,
    /// Energy the support has added [J] (output `E_support`).
    pub energy: f64,
    /// The tracking law's power at the last sample [W].
    pub p_law: f64,
}

impl SupportState {
    /// At rest at time `t` with frequency `f` [Hz] and the power ceiling
    /// `min(P_rated, P_ref)` [W].
    pub fn new(t: f64, f: f64, p_rated: f64, p_ref: f64) -> Self {
        Self {
            f_lowpass: f,
            f_last: f,
            t_last: t,
            rocof: 0.0,
            phase: Phase::Idle,
            phase_time: 0.0,
            p_before: 0.0,
            p_release: 0.0,
            p_threshold: f64::NAN,
            p_cap: power_cap(p_rated, p_ref),
            command: TorqueCommand::Add(0.0),
            p_support: 0.0,
            energy: 0.0,
            p_law: 0.0,
        }
    }

    /// The state as numbers (for an FMU state), with [`SupportState::from_array`].
    pub fn to_array(&self) -> [f64; 15] {
        let (kind, value) = match self.command {
            TorqueCommand::Add(x) => (0.0, x),
            TorqueCommand::Floor(x) => (2.0, x),
        };
        [
            self.f_lowpass,
            self.f_last,
            self.t_last,
            self.rocof,
            f64::from(self.phase.code()),
            self.phase_time,
            self.p_before,
            self.p_release,
            self.p_threshold,
            self.p_cap,
            kind,
            value,
            self.p_support,
            self.energy,
            self.p_law,
        ]
    }

    pub fn from_array(a: [f64; 15]) -> Result<Self, String> {
        let phase = Phase::from_code(a[4] as i32)
            .filter(|_| a[4].fract() == 0.0)
            .ok_or_else(|| format!("saved support phase {} is not 0, 1 or 2", a[4]))?;
        let command = match a[10] {
            0.0 => TorqueCommand::Add(a[11]),
            2.0 => TorqueCommand::Floor(a[11]),
            k => return Err(format!("saved torque command kind {k} is not 0 or 2")),
        };
        let finite = a
            .iter()
            .enumerate()
            .all(|(i, x)| x.is_finite() || (i == 8 && x.is_nan()));
        if !finite {
            return Err(format!("saved support state is not finite: {a:?}"));
        }
        Ok(Self {
            f_lowpass: a[0],
            f_last: a[1],
            t_last: a[2],
            rocof: a[3],
            phase,
            phase_time: a[5],
            p_before: a[6],
            p_release: a[7],
            p_threshold: a[8],
            p_cap: a[9],
            command,
            p_support: a[12],
            energy: a[13],
            p_law: a[14],
        })
    }
}

/// The power ceiling without frequency support [W]: `P_ref` below `P_rated`.
#[inline]
pub fn power_cap(p_rated: f64, p_ref: f64) -> f64 {
    p_rated.min(p_ref).max(0.0)
}

/// Exact response over `dt` [s] of the low pass `dx/dt = (f - x)/τ` to a
/// frequency moving linearly from `f0` to `f1` [Hz] (a first-order hold of
/// the samples): for a ramp of slope `a` the filtered rate `(f - x)/τ` then
/// settles at exactly `a`, whatever the communication step.
pub fn rocof_lowpass(x: f64, f0: f64, f1: f64, tau: f64, dt: f64) -> f64 {
    if dt <= 0.0 {
        return x;
    }
    let slope = (f1 - f0) / dt;
    let e = (-dt / tau).exp();
    // Particular solution f - slope τ, plus the decaying homogeneous part.
    (f1 - slope * tau) + (x - (f0 - slope * tau)) * e
}

/// Synthetic inertia [W]: `-K_inertia P_rated RoCoF / f_n`, bounded by
/// `±dP_support_max P_rated`.
pub fn inertia_power(p: &Params, rocof: f64) -> f64 {
    let bound = p.dP_support_max * p.P_rated;
    saturate(-p.K_inertia * p.P_rated * rocof / p.f_n, -bound, bound)
}

/// Droop with dead band [W]: `-P_rated dz(f - f_n, f_deadband)/(droop f_n)`.
pub fn droop_power(p: &Params, f: f64) -> f64 {
    -p.P_rated * dead_zone(f - p.f_n, p.f_deadband) / (p.droop * p.f_n)
}

/// The LFSM-O power limit [W] at `f` from the power `p_threshold` [W]
/// delivered when the frequency crossed `f_n + f_lfsm_o`.
pub fn lfsm_o_limit(p: &Params, f: f64, p_threshold: f64) -> f64 {
    let excess = f - p.f_n - p.f_lfsm_o;
    p_threshold - p.P_rated * excess / (p.droop_lfsm_o * p.f_n)
}

/// What the controller knows at a sample, for [`SupportState::sample`].
#[derive(Clone, Copy, Debug)]
pub struct SampleInputs {
    /// Time [s], grid frequency [Hz], power reference [W].
    pub t: f64,
    pub f: f64,
    pub p_ref: f64,
    /// Rotor speed [rad/s].
    pub omega: f64,
    /// Power delivered now, applied torque times speed [W].
    pub p_delivered: f64,
}

impl SupportState {
    /// Step 1 of a sample: the frequency filter and the power ceiling
    /// (`P_ref` alone unless `enabled`, the parameter `frequency_support`).
    pub fn sample_cap(&mut self, s: &Params, enabled: bool, x: &SampleInputs) {
        let dt = x.t - self.t_last;
        if dt > 0.0 {
            self.f_lowpass = rocof_lowpass(self.f_lowpass, self.f_last, x.f, s.tau_rocof, dt);
        }
        self.f_last = x.f;
        self.t_last = x.t;
        self.rocof = (x.f - self.f_lowpass) / s.tau_rocof;
        if !enabled {
            self.p_cap = power_cap(s.P_rated, x.p_ref);
            return;
        }
        let mut cap = s.P_rated.min(x.p_ref + droop_power(s, x.f));
        if x.f > s.f_n + s.f_lfsm_o {
            if self.p_threshold.is_nan() {
                // The tracking law's power at the last sample: what the plant
                // gives without the support (a rising frequency has already
                // lowered the delivered power by the transient inertial response).
                self.p_threshold = self.p_law;
            }
            cap = cap.min(lfsm_o_limit(s, x.f, self.p_threshold));
        } else {
            self.p_threshold = f64::NAN;
        }
        self.p_cap = cap.max(0.0);
    }

    /// Step 2 of a sample: the inertial response's phase and the torque
    /// command over the coming step of `h` [s], given the law's power
    /// `p_law` [W] (its saturated torque times ω, under the new ceiling).
    pub fn sample_command(
        &mut self,
        s: &Params,
        enabled: bool,
        x: &SampleInputs,
        p_law: f64,
        h: f64,
    ) {
        self.p_law = p_law;
        if !enabled {
            self.command = TorqueCommand::Add(0.0);
            self.p_support = 0.0;
            return;
        }
        let dp_inertia = inertia_power(s, self.rocof);
        let threshold = INERTIA_THRESHOLD * s.P_rated;
        let can_support = x.omega > s.omega_support_min;
        // The support holds while the frequency stays below the droop's dead
        // band, not only while it falls: ending it at the nadir would start the
        // speed recovery (a dip in power) while the grid is still short.
        let below_band = x.f < s.f_n - s.f_deadband;
        match self.phase {
            Phase::Idle if dp_inertia > threshold && can_support && s.t_support_max > 0.0 => {
                self.phase = Phase::Inertia;
                self.phase_time = 0.0;
                self.p_before = x.p_delivered;
            }
            Phase::Inertia
                if (dp_inertia <= threshold && !below_band)
                    || !can_support
                    // (relative slack for the sum of the step lengths)
                    || self.phase_time >= s.t_support_max * (1.0 - 1e-9) =>
            {
                self.phase = Phase::Recovery;
                self.phase_time = 0.0;
                self.p_release = x.p_delivered;
            }
            _ => {}
        }
        if self.phase == Phase::Recovery {
            let floor = (self.p_before - s.recovery_dip_max * s.P_rated)
                .max(self.p_release - s.recovery_rate * s.P_rated * self.phase_time);
            if p_law >= floor || !can_support || self.phase_time >= RECOVERY_TIME_MAX {
                self.phase = Phase::Idle;
                self.phase_time = 0.0;
            } else {
                self.command = TorqueCommand::Floor(floor);
                self.p_support = floor - p_law;
            }
        }
        match self.phase {
            Phase::Idle => {
                // A rising frequency lowers the power (the inertia's other
                // half); a falling one enters the inertial phase above.
                let dp = dp_inertia.min(0.0);
                self.command = TorqueCommand::Add(dp);
                self.p_support = dp;
            }
            Phase::Inertia => {
                // Not below the pre-event power plus the inertia, nor below what
                // the law gives under the ceiling (the droop's release of a
                // reserve acts meanwhile).
                let p = self.p_before + dp_inertia.max(0.0);
                self.command = TorqueCommand::Floor(p);
                self.p_support = (p - p_law).max(0.0);
            }
            Phase::Recovery => {}
        }
        self.phase_time += h;
        self.energy += self.p_support * h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Params {
        Params {
            P_rated: 600e3,
            f_n: 50.0,
            K_inertia: 10.0,
            tau_rocof: 0.1,
            droop: 0.05,
            f_deadband: 0.036,
            f_lfsm_o: 0.2,
            droop_lfsm_o: 0.05,
            dP_support_max: 0.1,
            t_support_max: 10.0,
            omega_support_min: 1.6,
            recovery_rate: 0.05,
            recovery_dip_max: 0.05,
            ..Params::default()
        }
    }

    #[test]
    fn the_filtered_rocof_of_a_ramp_settles_at_its_slope_for_any_step() {
        for h in [0.001, 0.01, 0.05, 0.2] {
            let (a, tau) = (-0.5, 0.1);
            let (mut x, mut f_last, mut t) = (50.0, 50.0, 0.0);
            while t < 2.0 {
                let f = 50.0 + a * (t + h);
                x = rocof_lowpass(x, f_last, f, tau, h);
                f_last = f;
                t += h;
            }
            let rocof = (f_last - x) / tau;
            // The transient decays as exp(-t/τ): e^-20 after 2 s.
            assert!((rocof - a).abs() < 1e-7, "h = {h}: {rocof}");
        }
        // And after 0.2 s from rest it has reached 1 - e^-2 of the slope.
        let (mut x, mut f_last) = (50.0, 50.0);
        for k in 1..=20 {
            let f = 50.0 - 0.5 * f64::from(k) * 0.01;
            x = rocof_lowpass(x, f_last, f, 0.1, 0.01);
            f_last = f;
        }
        let expected = -0.5 * (1.0 - (-2.0f64).exp());
        assert!(((f_last - x) / 0.1 - expected).abs() < 1e-9);
    }

    #[test]
    fn the_droop_is_zero_inside_its_dead_band_and_linear_outside() {
        let s = params();
        assert_eq!(droop_power(&s, 50.03), 0.0);
        // 0.5 Hz above: (0.5 - 0.036)/(0.05 * 50) of P_rated less.
        let dp = droop_power(&s, 50.5);
        assert!((dp + 600e3 * 0.464 / 2.5).abs() < 1e-6, "{dp}");
        assert!((droop_power(&s, 49.5) + dp).abs() < 1e-6, "symmetric");
    }

    #[test]
    fn lfsm_o_lowers_the_cap_from_the_power_at_the_threshold() {
        let s = Params {
            f_deadband: 0.5,
            ..params()
        };
        let mut st = SupportState::new(0.0, 50.0, 600e3, 600e3);
        st.p_law = 300e3;
        let mut x = SampleInputs {
            t: 0.0,
            f: 50.1,
            p_ref: 600e3,
            omega: 3.0,
            p_delivered: 300e3,
        };
        st.sample_cap(&s, true, &x);
        assert!(st.p_threshold.is_nan() && st.p_cap == 600e3);
        x.t = 1.0;
        x.f = 50.5;
        st.sample_cap(&s, true, &x);
        // 0.3 Hz beyond the threshold at 5 %: 12 % of P_rated below 300 kW.
        assert!(
            (st.p_cap - (300e3 - 0.12 * 600e3)).abs() < 1e-6,
            "{}",
            st.p_cap
        );
        // The latch holds although the law's power has dropped meanwhile.
        x.t = 2.0;
        st.p_law = 228e3;
        st.sample_cap(&s, true, &x);
        assert!((st.p_cap - 228e3).abs() < 1e-6);
        x.t = 3.0;
        x.f = 50.0;
        st.sample_cap(&s, true, &x);
        assert!(st.p_threshold.is_nan() && st.p_cap == 600e3);
    }

    #[test]
    fn the_inertial_phase_ends_after_its_time_and_recovery_never_dips_below_its_floor() {
        let s = params();
        let p_rated = 600e3;
        let mut st = SupportState::new(0.0, 50.0, p_rated, p_rated);
        st.rocof = -0.5;
        let mut x = SampleInputs {
            t: 0.0,
            f: 49.9,
            p_ref: p_rated,
            omega: 3.0,
            p_delivered: 300e3,
        };
        let h = 0.1;
        st.sample_command(&s, true, &x, 300e3, h);
        assert_eq!(st.phase, Phase::Inertia);
        // 10 s x 0.5 Hz/s / 50 Hz: 10 % of P_rated on top of 300 kW.
        assert_eq!(st.command, TorqueCommand::Floor(360e3));
        let mut steps = 1;
        while st.phase == Phase::Inertia {
            x.p_delivered = 360e3;
            st.sample_command(&s, true, &x, 250e3, h);
            steps += 1;
        }
        assert_eq!(steps, 101, "the phase lasts t_support_max = 10 s");
        let mut lowest = f64::INFINITY;
        for _ in 0..100 {
            st.sample_command(&s, true, &x, 250e3, h);
            if let TorqueCommand::Floor(p) = st.command {
                lowest = lowest.min(p);
            }
        }
        assert!((lowest - (300e3 - 0.05 * p_rated)).abs() < 1e-6, "{lowest}");
        // The law's power back above the floor ends the recovery.
        st.sample_command(&s, true, &x, 280e3, h);
        assert_eq!(st.phase, Phase::Idle);
        assert_eq!(st.command, TorqueCommand::Add(0.0));
    }

    #[test]
    fn the_support_holds_while_the_frequency_stays_low_and_ends_back_in_the_band() {
        let s = params();
        let p_rated = 600e3;
        let mut st = SupportState::new(0.0, 50.0, p_rated, p_rated);
        let mut x = SampleInputs {
            t: 0.0,
            f: 49.8,
            p_ref: p_rated,
            omega: 3.0,
            p_delivered: 300e3,
        };
        st.rocof = -0.5;
        st.sample_command(&s, true, &x, 300e3, 0.1);
        assert_eq!(st.phase, Phase::Inertia);
        // The frequency stops falling at 49.8 Hz (below the 36 mHz band): held,
        // at the pre-event power, not below it.
        st.rocof = 0.0;
        for _ in 0..20 {
            st.sample_command(&s, true, &x, 280e3, 0.1);
        }
        assert_eq!(st.phase, Phase::Inertia);
        assert_eq!(st.command, TorqueCommand::Floor(300e3));
        // Back within the band: the speed recovery begins.
        x.f = 49.99;
        st.sample_command(&s, true, &x, 280e3, 0.1);
        assert_eq!(st.phase, Phase::Recovery);
    }

    #[test]
    fn a_saved_state_round_trips_and_garbage_is_refused() {
        let mut st = SupportState::new(1.0, 60.0, 600e3, 500e3);
        st.command = TorqueCommand::Floor(123.0);
        st.phase = Phase::Recovery;
        assert_eq!(
            SupportState::from_array(st.to_array()).unwrap().to_array()[..8],
            st.to_array()[..8]
        );
        let mut bad = st.to_array();
        bad[4] = 1.5;
        assert!(SupportState::from_array(bad).is_err());
        bad = st.to_array();
        bad[0] = f64::INFINITY;
        assert!(SupportState::from_array(bad).is_err());
    }
}
