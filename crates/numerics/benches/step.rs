//! Cost of one communication step of [`numerics::integrate`] on a non-stiff
//! and a stiff test system: `cargo bench -p numerics --bench step`.
//!
//! Each system is integrated over 1 s in communication steps of 10 ms (100
//! calls, the internal step size carried from call to call as an FMU does);
//! the best of several repetitions is printed in ns per call, so a busy
//! machine inflates the numbers less than a mean would. A number after `--`
//! sets the runs per repetition (default 2000).

use numerics::{integrate, OdeSystem, Tolerances};
use std::hint::black_box;
use std::time::Instant;

/// Damped oscillator `x'' + 2 ζ ω x' + ω² x = 0`, ω = 2π·3 rad/s, ζ = 0.05:
/// its spectral radius ω as the hint, `ρ h ≈ 0.19` per 10 ms step, so
/// [`integrate`] takes DOPRI5.
struct Oscillator;
impl OdeSystem<2> for Oscillator {
    fn is_autonomous(&self) -> bool {
        true
    }
    fn spectral_radius_hint(&self, _t: f64, _y: &[f64; 2]) -> Option<f64> {
        Some(2.0 * std::f64::consts::PI * 3.0)
    }
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        let (w, z) = (2.0 * std::f64::consts::PI * 3.0, 0.05);
        dy[0] = y[1];
        dy[1] = -w * w * y[0] - 2.0 * z * w * y[1];
    }
}

/// A pendulum with a fast damping pole near -880 1/s and an input `u` [1/s²],
/// plus the quadrature `q' = δ²`: `ρ h ≈ 8.8` per 10 ms step, so
/// [`integrate`] takes RODAS4 (forward-difference Jacobian, leading 2x2 LU).
struct StiffPendulum {
    u: f64,
}
impl OdeSystem<3> for StiffPendulum {
    fn is_autonomous(&self) -> bool {
        true
    }
    fn quadratures(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        dy[0] = y[1];
        dy[1] = self.u - 1000.0 * y[0].sin() - 880.0 * y[1];
        dy[2] = y[0] * y[0];
    }
}

const CALLS: usize = 100;
const DT: f64 = 0.01;

/// One 1 s run of `CALLS` communication steps; the final state.
fn run<const N: usize, S: OdeSystem<N>>(sys: &S, y0: [f64; N], tol: &Tolerances<N>) -> [f64; N] {
    let (mut y, mut h) = (y0, 0.0);
    for k in 0..CALLS {
        let t0 = k as f64 * DT;
        integrate(black_box(sys), t0, t0 + DT, &mut y, tol, &mut h).expect("integration failed");
    }
    y
}

/// Best over `repeats` of the mean time per call [ns] of `runs` runs.
fn best_ns_per_call<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    y0: [f64; N],
    tol: &Tolerances<N>,
    runs: usize,
    repeats: usize,
) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let start = Instant::now();
        for _ in 0..runs {
            black_box(run(sys, black_box(y0), tol));
        }
        let ns = start.elapsed().as_nanos() as f64 / (runs * CALLS) as f64;
        best = best.min(ns);
    }
    best
}

fn main() {
    // Runs per repetition: the first numeric argument, 2000 by default (fewer
    // to count instructions under valgrind).
    let runs = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2_000);
    let repeats = 7;
    let tol2 = Tolerances::new(1e-6, [1e-8; 2]);
    let tol3 = Tolerances::new(1e-6, [1e-8; 3]);
    let ns = best_ns_per_call(&Oscillator, [1.0, 0.0], &tol2, runs, repeats);
    println!("non-stiff oscillator (DOPRI5): {ns:8.1} ns per communication step");
    let sys = StiffPendulum { u: 300.0 };
    let ns = best_ns_per_call(&sys, [0.5, 0.0, 0.0], &tol3, runs, repeats);
    println!("stiff pendulum (RODAS4):       {ns:8.1} ns per communication step");
}
