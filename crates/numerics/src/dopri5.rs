//! The coefficients of the Dormand–Prince 5(4) pair ([`DOPRI5`]), the
//! explicit method [`crate::integrate`] takes where a step is not stiff.

use crate::runge_kutta::ExplicitTableau;

/// J. R. Dormand and P. J. Prince, "A family of embedded Runge-Kutta
/// formulae", J. Comput. Appl. Math. 6(1), 1980, 19-26 (the `DOPRI5` table of
/// Hairer, Nørsett & Wanner, *Solving ODEs I*, Sect. II.5): 7 stages, the last
/// at the new point (first same as last), 5th-order solution kept, 4th-order
/// embedded for the error estimate, so `err ~ h^5`. Its real stability
/// boundary is about -3.3.
pub(crate) const DOPRI5: ExplicitTableau<7> = ExplicitTableau {
    c: [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0; 7],
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
            0.0,
        ],
        // The 5th-order weights: stage 7 is evaluated at the new solution.
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
            0.0,
        ],
    ],
    e: [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ],
    err_order: 5,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runge_kutta::step;
    use crate::system::OdeSystem;
    use crate::test_systems::{slope, Oscillator};

    /// `y'' = -y`; exact solution from (1, 0): (cos t, -sin t).
    fn harmonic() -> Oscillator {
        Oscillator::new(1.0, 0.0)
    }

    /// The global error at t = 2 after `n` fixed steps.
    fn fixed_steps(n: usize) -> f64 {
        let sys = harmonic();
        let h = 2.0 / n as f64;
        let mut y = [1.0, 0.0];
        for k in 0..n {
            let t = k as f64 * h;
            let mut f0 = [0.0; 2];
            sys.rhs(t, &y, &mut f0);
            y = step(&DOPRI5, &sys, t, &y, &f0, h).0;
        }
        (y[0] - 2f64.cos()).hypot(y[1] + 2f64.sin())
    }

    #[test]
    fn dopri5_converges_with_order_5() {
        let ns = [20usize, 40, 80];
        let hs = ns.map(|n| 2.0 / n as f64);
        let order = slope(&hs, &ns.map(fixed_steps));
        assert!((order - 5.0).abs() < 0.3, "order {order}");
    }

    #[test]
    fn the_error_estimate_has_local_order_5() {
        // err = h (b - b̂) . k is O(h^5) for the 4th-order embedded solution.
        let est = |h: f64| {
            let sys = harmonic();
            let y = [1.0, 0.0];
            let mut f0 = [0.0; 2];
            sys.rhs(0.0, &y, &mut f0);
            let e = step(&DOPRI5, &sys, 0.0, &y, &f0, h).2;
            e[0].hypot(e[1])
        };
        let order = (est(0.2) / est(0.1)).log2();
        assert!((order - 5.0).abs() < 0.3, "local order {order}");
    }

    #[test]
    fn the_last_stage_is_the_derivative_at_the_new_state() {
        let sys = harmonic();
        let (y, f0) = ([1.0, 0.0], [0.0, -1.0]);
        let (y1, f1, _) = step(&DOPRI5, &sys, 0.0, &y, &f0, 0.1);
        let mut f = [0.0; 2];
        sys.rhs(0.1, &y1, &mut f);
        assert_eq!(f1, f);
    }

    #[test]
    fn the_weights_are_consistent() {
        // Row sums of a are the abscissae; the weights of both solutions sum to 1.
        for (row, c) in DOPRI5.a.iter().zip(DOPRI5.c) {
            assert!(
                (row.iter().sum::<f64>() - c).abs() < 1e-14,
                "{row:?} vs {c}"
            );
        }
        assert!(DOPRI5.e.iter().sum::<f64>().abs() < 1e-15);
    }
}
