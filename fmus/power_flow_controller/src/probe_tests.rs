//! Cost probe (ignored by default; run with
//! `cargo test --release -p power_flow_controller probe -- --ignored --nocapture`):
//! the controller in a closed loop with a one-mass turbine under a
//! turbulent-like wind (two sinusoids plus an Ornstein-Uhlenbeck process
//! sampled at the communication step, so v_meas jumps at every step as from
//! the TurbulentWind FMU), 600 s at 10 ms. Prints the internal steps and
//! rejections per communication step and the time per controller step;
//! `PFC_PROBE_OUT=<file>` writes the trajectory for comparisons.

use crate::controller::{Controller, N_STATES};
use crate::Params;
use numerics::{integrate, OdeSystem, Tolerances};
use std::time::Instant;

const RADIUS: f64 = 21.65;

use crate::tests::HeldTurbine;

/// Deterministic turbulent-like wind sampled at the communication points.
struct Wind {
    state: u64,
    ou: f64,
}

impl Wind {
    fn normal(&mut self) -> f64 {
        // Sum of 12 uniforms minus 6 (Irwin-Hall), LCG.
        let mut s = 0.0;
        for _ in 0..12 {
            self.state = self
                .state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            s += (self.state >> 11) as f64 / (1u64 << 53) as f64;
        }
        s - 6.0
    }
    /// Advances by `h` and returns v(t + h).
    fn next(&mut self, t: f64, h: f64) -> f64 {
        use std::f64::consts::PI;
        // OU: time constant 5 s, standard deviation 0.8 m/s.
        let (tau, sigma) = (5.0, 0.8);
        let a = (-h / tau).exp();
        self.ou = a * self.ou + sigma * (1.0 - a * a).sqrt() * self.normal();
        7.0 + 0.5 * (2.0 * PI * t / 15.0).sin() + 0.3 * (2.0 * PI * t / 37.0).sin() + self.ou
    }
}

#[derive(Default, Debug)]
struct Probe {
    accepted: u64,
    rejected: u64,
    rhs: u64,
    max_accepted: u32,
    step_ns: f64,
    saturated_steps: u64,
}

fn run(params: Params, t_end: f64, h: f64, trajectory: &mut Vec<[f64; N_STATES + 1]>) -> Probe {
    let mut wind = Wind {
        state: 12345,
        ou: 0.0,
    };
    let mut v = wind.next(0.0, 0.0);
    let omega0 = aero::LAMBDA_OPT * v / RADIUS;
    let mut c = Controller::new(params, omega0, v).unwrap();
    let mut omega = [omega0];
    let mut h_plant = 0.0;
    let tol = Tolerances::new(1e-8, [1e-9]);
    let n = (t_end / h).round() as usize;
    let mut probe = Probe::default();
    let mut ns = 0u128;
    for k in 0..n {
        let t = k as f64 * h;
        c.set_inputs(omega[0], v);
        let out = c.outputs();
        if out.saturated {
            probe.saturated_steps += 1;
        }
        let plant = HeldTurbine { v, t_g: out.t_g };
        let omega_held = omega[0];
        integrate(&plant, t, t + h, &mut omega, &tol, &mut h_plant).unwrap();
        let start = Instant::now();
        let st = c.step_with_stats(t, h, omega_held, v).unwrap();
        ns += start.elapsed().as_nanos();
        probe.accepted += st.accepted as u64;
        probe.rejected += st.rejected as u64;
        probe.rhs += st.rhs_evaluations as u64;
        probe.max_accepted = probe.max_accepted.max(st.accepted);
        if std::env::var("PFC_PROBE_HIST").is_ok() {
            let o = c.outputs();
            eprintln!(
                "H {} {} {} {} {}",
                st.accepted,
                st.rejected,
                out.saturated as u8,
                o.saturated as u8,
                (out.u - out.t_g) / 0.05
            );
        }
        let mut row = [0.0; N_STATES + 1];
        row[..N_STATES].copy_from_slice(&c.state().to_array());
        row[N_STATES] = omega[0];
        trajectory.push(row);
        v = wind.next(t, h);
    }
    probe.step_ns = ns as f64 / n as f64;
    probe
}

#[test]
#[ignore]
fn probe_internal_steps_per_communication_step() {
    let h = 0.01;
    let n = 60000.0;
    for (name, params) in [
        ("default", Params::default()),
        (
            "law 1 (ISC)",
            Params {
                law: crate::controller::ControlLaw::IndirectSpeedControl.code(),
                ..Params::default()
            },
        ),
    ] {
        let mut traj = Vec::with_capacity(60000);
        let p = run(params, 600.0, h, &mut traj);
        eprintln!(
            "{name}: {:.3} accepted + {:.4} rejected internal steps / comm step (max {}), {:.2} rhs / comm step, {:.0} ns / step, {} saturated",
            p.accepted as f64 / n,
            p.rejected as f64 / n,
            p.max_accepted,
            p.rhs as f64 / n,
            p.step_ns,
            p.saturated_steps
        );
        if name == "default" {
            if let Ok(path) = std::env::var("PFC_PROBE_OUT") {
                let mut s = String::new();
                for r in &traj {
                    for x in r {
                        s.push_str(&format!("{x:e} "));
                    }
                    s.push('\n');
                }
                std::fs::write(path, s).unwrap();
            }
        }
    }
}

#[test]
#[ignore]
fn probe_micro_costs() {
    use numerics::linalg::Lu;
    let params = Params::default();
    let c = Controller::new(params, 2.5, 7.0).unwrap();
    let y = c.state().to_array();
    let n = 1_000_000;
    let mut acc = 0.0;
    let t0 = Instant::now();
    for k in 0..n {
        let mut yy = y;
        yy[4] += k as f64 * 1e-6;
        let mut dy = [0.0; N_STATES];
        c.rhs(0.0, std::hint::black_box(&yy), &mut dy);
        acc += dy[4];
    }
    let rhs_ns = t0.elapsed().as_nanos() as f64 / n as f64;
    let t0 = Instant::now();
    for k in 0..n {
        let mut yy = y;
        yy[4] += k as f64 * 1e-6;
        let mut j = [[0.0; N_STATES]; N_STATES];
        let mut f0 = [0.0; N_STATES];
        c.rhs(0.0, &yy, &mut f0);
        c.jacobian(0.0, std::hint::black_box(&yy), &f0, &mut j);
        acc += j[4][4];
    }
    let jac_ns = t0.elapsed().as_nanos() as f64 / n as f64;
    let mut jac = [[0.0; N_STATES]; N_STATES];
    let mut f0 = [0.0; N_STATES];
    c.rhs(0.0, &y, &mut f0);
    c.jacobian(0.0, &y, &f0, &mut jac);
    let t0 = Instant::now();
    for k in 0..n {
        let mut w = [[0.0; N_STATES]; N_STATES];
        let hd = 1e-3 + k as f64 * 1e-12;
        for i in 0..N_STATES {
            for j in 0..N_STATES {
                w[i][j] = if i == j { 1.0 } else { 0.0 } - hd * jac[i][j];
            }
        }
        let lu = Lu::factor(std::hint::black_box(w)).unwrap();
        let x = lu.solve(&y);
        let x = lu.solve(&x);
        let x = lu.solve(&x);
        acc += x[0];
    }
    let lu_ns = t0.elapsed().as_nanos() as f64 / n as f64;
    let t0 = Instant::now();
    let mut e = 0.3f64;
    for _ in 0..n {
        e = 0.3 + 1e-9 * std::hint::black_box(e).powf(-1.0 / 3.0);
    }
    let pow_ns = t0.elapsed().as_nanos() as f64 / n as f64;
    let t0 = Instant::now();
    for k in 0..n {
        let mut cc = c;
        cc.step(0.0, 0.01, 2.5 + 1e-9 * k as f64, 7.0).unwrap();
        acc += cc.state().t_g;
    }
    let step_ns = t0.elapsed().as_nanos() as f64 / n as f64;
    eprintln!("rhs {rhs_ns:.1} ns, jacobian {jac_ns:.1} ns, LU + 3 solves {lu_ns:.1} ns, powf {pow_ns:.1} ns, one step at constant inputs from equilibrium {step_ns:.1} ns ({acc:e} {e})");
}

#[test]
#[ignore]
fn probe_tolerance_effect() {
    let n = 60000.0;
    let mut reference = Vec::with_capacity(60000);
    run(
        Params {
            tolerance: 1e-10,
            ..Params::default()
        },
        600.0,
        0.01,
        &mut reference,
    );
    for rtol in [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
        let mut traj = Vec::with_capacity(60000);
        let p = run(
            Params {
                tolerance: rtol,
                ..Params::default()
            },
            600.0,
            0.01,
            &mut traj,
        );
        let mut d = [0.0f64; N_STATES + 1];
        for (a, b) in traj.iter().zip(&reference) {
            for i in 0..=N_STATES {
                d[i] = d[i].max((a[i] - b[i]).abs());
            }
        }
        eprintln!(
            "rtol {rtol:.0e}: {:.3} acc + {:.3} rej / comm step, {:.0} ns/step; max |diff| vs rtol 1e-10: v_hat {:.1e}, v_lp {:.1e}, J_hat {:.1e}, K_hat {:.1e}, T_g {:.1e} N.m, omega {:.1e} rad/s",
            p.accepted as f64 / n, p.rejected as f64 / n, p.step_ns, d[0], d[1], d[2], d[3], d[4], d[5]
        );
    }
}
