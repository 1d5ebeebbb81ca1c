//! Cost probe (ignored by default; run with
//! `cargo test --release -p omib_upfc probe -- --ignored --nocapture`): the OMIB
//! driven by a turbulent-like P_m held over 10 ms communication steps (the
//! turbine's electrical power in the coupled study; `OMIB_PROBE_PM=<csv>` takes
//! the column `wt.P_e_pu` of a recorded run instead, e.g. `target/bench/coupled.csv`),
//! feedback only, from the faulted start. Prints the internal steps per
//! communication step, the time per doStep and the deviation of delta from a
//! tight-tolerance run.

use super::*;
use fmu_export::{SilentReport, Standalone};
use std::time::Instant;

const H: f64 = 0.01;
const N: usize = 60_000;

/// P_m per communication step: 1.1 pu plus an Ornstein-Uhlenbeck process
/// (time constant 5 s, 0.15 pu) and two slow sinusoids, or a recorded column.
fn p_m_series() -> Vec<f64> {
    if let Ok(path) = std::env::var("OMIB_PROBE_PM") {
        let text = std::fs::read_to_string(&path).expect("OMIB_PROBE_PM file");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = header
            .iter()
            .position(|h| *h == "wt.P_e_pu")
            .expect("wt.P_e_pu column");
        return lines
            .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
            .collect();
    }
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut normal = || {
        let mut s = 0.0;
        for _ in 0..12 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            s += (state >> 11) as f64 / (1u64 << 53) as f64;
        }
        s - 6.0
    };
    let a = (-H / 5.0f64).exp();
    let mut ou = 0.0;
    (0..=N)
        .map(|k| {
            let t = k as f64 * H;
            ou = a * ou + 0.15 * (1.0 - a * a).sqrt() * normal();
            1.1 + 0.05 * (2.0 * std::f64::consts::PI * t / 15.0).sin() + ou
        })
        .collect()
}

/// The OMIB without feedforward at the given integration tolerance.
fn vars_at(tolerance: f64) -> Vars {
    Vars {
        feedforward: false,
        tolerance,
        ..Vars::default()
    }
}

fn run(p_m: &[f64], tolerance: f64) -> (Vec<f64>, f64) {
    let v = vars_at(tolerance);
    let mut m = Standalone::<OmibUpfc>::new(v, &Environment::default());
    let mut rep = SilentReport::default();
    m.initialize(&Environment::default(), &mut rep).unwrap();
    let n = N.min(p_m.len() - 1);
    let mut delta = Vec::with_capacity(n);
    let start = Instant::now();
    for (k, &p) in p_m.iter().enumerate().take(n) {
        m.vars.P_m = p;
        m.do_step(k as f64 * H, H, &mut rep).unwrap();
        delta.push(m.vars.delta);
    }
    (delta, start.elapsed().as_secs_f64() * 1e9 / n as f64)
}

fn internal_steps(p_m: &[f64], tolerance: f64) -> (f64, f64, f64) {
    let v = vars_at(tolerance);
    let mut m = Standalone::<OmibUpfc>::new(v, &Environment::default());
    m.initialize(&Environment::default(), &mut SilentReport::default())
        .unwrap();
    let p = m.model.params.unwrap();
    let tol = numerics::Tolerances::new(tolerance, p.state_scales().map(|s| s * tolerance));
    let (mut y, mut h_int) = (m.model.s.y, 0.0);
    let (mut acc, mut rej, mut rhs) = (0u64, 0u64, 0u64);
    let n = N.min(p_m.len() - 1);
    for (k, &pm) in p_m.iter().take(n).enumerate() {
        let sys = SwingSystem::new(p, pm, y[0]);
        let t = k as f64 * H;
        let s = integrate(&sys, t, t + H, &mut y, &tol, &mut h_int).unwrap();
        acc += s.accepted as u64;
        rej += s.rejected as u64;
        rhs += s.rhs_evaluations as u64;
    }
    let n = n as f64;
    (acc as f64 / n, rej as f64 / n, rhs as f64 / n)
}

#[test]
#[ignore]
fn probe_cost_per_step_under_fluctuating_power() {
    let p_m = p_m_series();
    let (reference, _) = run(&p_m, 1e-11);
    for tol in [1e-4, 1e-5, 1e-6, 1e-8] {
        let mut best = f64::MAX;
        let mut delta = Vec::new();
        for _ in 0..5 {
            let (d, ns) = run(&p_m, tol);
            best = best.min(ns);
            delta = d;
        }
        let err = delta
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let (acc, rej, rhs) = internal_steps(&p_m, tol);
        println!(
            "tolerance {tol:e}: {acc:.3} accepted + {rej:.3} rejected internal steps / doStep, \
             {rhs:.2} f / doStep, {best:.0} ns / doStep, max |delta - reference| {err:.2e} rad"
        );
    }
}
