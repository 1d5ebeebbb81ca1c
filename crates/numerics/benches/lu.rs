//! The LU factorisation the Rosenbrock steps use ([`numerics::linalg::Lu`])
//! against nalgebra's fixed-size `SMatrix::lu`, on the sizes of the FMUs'
//! systems (3, 5 and 6 states): one factorisation and three solves, as in a
//! RODAS4 step's stages. `cargo bench -p numerics --bench lu` prints the best of
//! three rounds in ns and the ratio.

use nalgebra::{SMatrix, SVector};
use numerics::linalg::Lu;
use std::hint::black_box;
use std::time::Instant;

/// A well-conditioned matrix that changes with `k` (so nothing is hoisted).
fn matrix<const N: usize>(k: usize) -> [[f64; N]; N] {
    let mut a = [[0.0; N]; N];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = if i == j {
                1.0 + 0.3 * i as f64
            } else {
                0.01 * ((i * 7 + j * 3 + k) % 11) as f64 - 0.05
            };
        }
    }
    a
}

/// ns per factorisation and three solves: (this crate's, nalgebra's). A macro,
/// since nalgebra's LU needs a concrete size (`Const<N>: ToTypenum`).
macro_rules! measure {
    ($n:literal, $runs:expr) => {{
        let runs: usize = $runs;
        let mut acc = 0.0;
        let b = [1.0; $n];
        let start = Instant::now();
        for k in 0..runs {
            let lu = Lu::factor(black_box(matrix::<$n>(k & 15))).unwrap();
            let x = lu.solve(&lu.solve(&lu.solve(&b)));
            acc += x[0];
        }
        let own = start.elapsed().as_nanos() as f64 / runs as f64;
        let bv = SVector::<f64, $n>::from_element(1.0);
        let start = Instant::now();
        for k in 0..runs {
            let a = black_box(matrix::<$n>(k & 15));
            let lu = SMatrix::<f64, $n, $n>::from_fn(|i, j| a[i][j]).lu();
            let x = lu.solve(&bv).unwrap();
            let x = lu.solve(&x).unwrap();
            let x = lu.solve(&x).unwrap();
            acc += x[0];
        }
        let nalgebra = start.elapsed().as_nanos() as f64 / runs as f64;
        black_box(acc);
        (own, nalgebra)
    }};
}

fn main() {
    let runs = 1_000_000;
    let mut best = [(f64::MAX, f64::MAX); 3];
    for _ in 0..3 {
        for (slot, (own, nal)) in
            best.iter_mut()
                .zip([measure!(3, runs), measure!(5, runs), measure!(6, runs)])
        {
            slot.0 = slot.0.min(own);
            slot.1 = slot.1.min(nal);
        }
    }
    for (n, (own, nal)) in [3, 5, 6].into_iter().zip(best) {
        println!(
            "{n}x{n}: LU + 3 solves {own:.1} ns here, {nal:.1} ns with nalgebra ({:.2}x)",
            nal / own
        );
    }
}
