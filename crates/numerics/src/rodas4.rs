//! The coefficients of RODAS4 ([`RODAS4`]), the Rosenbrock method
//! [`crate::integrate`] takes where a step is stiff.

use crate::rosenbrock::RosenbrockTableau;

/// RODAS, the 6-stage order 4(3) method of E. Hairer and G. Wanner, *Solving
/// Ordinary Differential Equations II*, 2nd ed., Springer 1996, Sect. VI.4,
/// with the coefficient table of subroutine `RODCOE`, METH = 1, of their code
/// `rodas.f` (transformed form: A_ij, C_ij, γ = 0.25, c_i = α_i, d_i = γ_i; the
/// same table is `Rodas4` in A. Sandu's KPP/FATODE Rosenbrock integrators).
/// The stage-6 row of `a` and the weights `m` are A_5j, as in `rodas.f`.
/// L-stable, stiffly accurate:
/// stage 6's argument is the embedded 3rd-order solution `y + Σ_{j≤5} a_6j u_j`
/// and `y1 = that + u_6`, so the error estimate is `u_6`.
pub(crate) const RODAS4: RosenbrockTableau<6> = {
    const A51: f64 = 1.221224509226641;
    const A52: f64 = 6.019134481288629;
    const A53: f64 = 12.53708332932087;
    const A54: f64 = -0.687886036105895;
    RosenbrockTableau {
        gamma: 0.25,
        a: [
            [0.0; 6],
            [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
            [
                3.314825187068521,
                2.896124015972201,
                0.9986419139977817,
                0.0,
                0.0,
                0.0,
            ],
            [A51, A52, A53, A54, 0.0, 0.0],
            [A51, A52, A53, A54, 1.0, 0.0],
        ],
        c: [
            [0.0; 6],
            [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
            [
                -0.1073529058151375,
                -9.594562251023355,
                -20.47028614809616,
                0.0,
                0.0,
                0.0,
            ],
            [
                7.496443313967647,
                -10.24680431464352,
                -33.99990352819905,
                11.7089089320616,
                0.0,
                0.0,
            ],
            [
                8.083246795921522,
                -7.981132988064893,
                -31.52159432874371,
                16.31930543123136,
                -6.058818238834054,
                0.0,
            ],
        ],
        alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
        gamma_t: [0.25, -0.1043, 0.1035, -0.03620000000000023, 0.0, 0.0],
        m: [A51, A52, A53, A54, 1.0, 1.0],
        e: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        err_order: 4,
    }
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::Lu;
    use crate::rosenbrock::{iteration_matrix, step, time_derivative, StepOut};
    use crate::system::OdeSystem;
    use crate::test_systems::{slope, Decay, Oscillator};

    /// `n` steps of size `(t1 - t0) / n` without error control.
    fn fixed_steps<const N: usize, S: OdeSystem<N>>(
        sys: &S,
        t0: f64,
        t1: f64,
        n: usize,
        mut y: [f64; N],
    ) -> [f64; N] {
        let h = (t1 - t0) / n as f64;
        let mut f0 = [0.0; N];
        sys.rhs(t0, &y, &mut f0);
        let mut out = StepOut::new();
        for k in 0..n {
            let t = t0 + k as f64 * h;
            let mut jac = [[0.0; N]; N];
            sys.jacobian(t, &y, &f0, &mut jac);
            let tdot = time_derivative(sys, t, &y, &f0);
            let lu = Lu::factor(iteration_matrix(h * RODAS4.gamma, &jac)).unwrap();
            step(
                &RODAS4,
                sys,
                t,
                &y,
                &f0,
                Some(&tdot),
                &lu,
                h,
                true,
                &mut out,
            );
            y = out.y;
            f0 = out.f;
        }
        y
    }

    /// Global errors at t = 1 on the decay and at t = 2 on the damped
    /// oscillator for n = 10..320 fixed steps: the measured orders (slopes of
    /// log error against log h) are 4 ± 0.3.
    #[test]
    fn rodas4_converges_with_order_4() {
        let ns = [10usize, 20, 40, 80, 160, 320];
        let hs: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
        let e_decay: Vec<f64> = ns
            .iter()
            .map(|&n| (fixed_steps(&Decay(3.0), 0.0, 1.0, n, [1.0])[0] - (-3.0f64).exp()).abs())
            .collect();
        let osc = Oscillator::new(2.0 * std::f64::consts::PI, 0.1);
        let t = 2.0;
        let (x, v) = osc.exact(t);
        let e_osc: Vec<f64> = ns
            .iter()
            .map(|&n| {
                let y = fixed_steps(&osc, 0.0, t, 2 * n, [1.0, 0.0]);
                (y[0] - x).hypot((y[1] - v) / osc.w)
            })
            .collect();
        eprintln!("decay errors {e_decay:?}\noscillator errors {e_osc:?}");
        let (p_decay, p_osc) = (slope(&hs, &e_decay), slope(&hs, &e_osc));
        eprintln!("RODAS4 orders: decay {p_decay:.3}, oscillator {p_osc:.3}");
        assert!((p_decay - 4.0).abs() < 0.3, "decay: {p_decay}");
        assert!((p_osc - 4.0).abs() < 0.3, "oscillator: {p_osc}");
    }

    /// The embedded error estimate of one step from the same state scales as
    /// h^4.
    #[test]
    fn the_error_estimate_has_local_order_4() {
        let estimate = |h: f64| {
            let sys = Oscillator::new(2.0 * std::f64::consts::PI, 0.1);
            let y = [1.0, 0.3];
            let mut f0 = [0.0; 2];
            sys.rhs(0.0, &y, &mut f0);
            let mut jac = [[0.0; 2]; 2];
            sys.jacobian(0.0, &y, &f0, &mut jac);
            let tdot = time_derivative(&sys, 0.0, &y, &f0);
            let lu = Lu::factor(iteration_matrix(h * RODAS4.gamma, &jac)).unwrap();
            let mut out = StepOut::new();
            step(
                &RODAS4,
                &sys,
                0.0,
                &y,
                &f0,
                Some(&tdot),
                &lu,
                h,
                true,
                &mut out,
            );
            out.err[0].hypot(out.err[1])
        };
        let hs = [0.02, 0.01, 0.005, 0.0025];
        let p = slope(&hs, &hs.map(estimate));
        eprintln!("RODAS4: local order of the error estimate {p:.3}");
        assert!((p - 4.0).abs() < 0.3, "{p}");
    }

    /// A-stability in the limit: on y' = λ y with h λ → -∞ one step returns
    /// (about) zero, the stability function R(∞) = 0 of an L-stable method.
    #[test]
    fn one_step_damps_an_infinitely_stiff_mode() {
        let (lambda, h) = (-1e12, 1.0);
        let sys = Decay(-lambda);
        let (y, f0) = ([1.0], [lambda]);
        let lu = Lu::factor(iteration_matrix(h * RODAS4.gamma, &[[lambda]])).unwrap();
        let mut out = StepOut::new();
        step(&RODAS4, &sys, 0.0, &y, &f0, None, &lu, h, false, &mut out);
        assert!(out.y[0].abs() < 1e-9, "R(h λ) = {}", out.y[0]);
    }
}
